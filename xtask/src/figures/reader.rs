//! Reader names of the snake-case column names of a table, for plot legends and axis titles:
//! `efficiency_1kg` in a panel of efficiencies is the series "1 kg", `efficiency_r0_2p50mm`
//! is "r0 = 2.50 mm", `efficiency_strain_05pct` is "5 % strain", `pressure_500kpa` "500 kPa".
//!
//! A name is split at `_`; a word that is a number with a unit suffix (`1kg`, `05pct`,
//! `2p50mm`, `900kpa`, `10v`, `30deg`; `p` is the decimal point) becomes the number and the
//! unit; every other word stays as written. The CSV keeps the snake-case names (the contract).

/// Unit suffixes a number word may carry, and how a reader writes them.
const UNITS: [(&str, &str); 6] = [
    ("kpa", "kPa"),
    ("pct", "%"),
    ("deg", "deg"),
    ("mm", "mm"),
    ("kg", "kg"),
    ("v", "V"),
];

/// Abbreviations a reader writes in capitals (the dissertation's unit and bundle names).
const ACRONYMS: [(&str, &str); 5] = [
    ("semu", "SEMU"),
    ("avr", "AVR"),
    ("pvr", "PVR"),
    ("htpmu", "HTPMU"),
    ("ltpmu", "LTPMU"),
];

/// Words that qualify the quantity after them (`strain 5 %` reads "5 % strain", `r0 2.5 mm`
/// reads "r0 = 2.5 mm").
const QUALIFIERS: [&str; 2] = ["strain", "r0"];

/// `word` as a number with its unit (`05pct` → `5 %`), if it is one.
fn quantity(word: &str) -> Option<String> {
    let (number, unit) = UNITS.iter().find_map(|(suffix, unit)| {
        let n = word.strip_suffix(suffix)?;
        Some((n, *unit))
    })?;
    let decimal = number.replacen('p', ".", 1);
    if decimal.is_empty() || !decimal.chars().all(|c| c.is_ascii_digit() || c == '.') {
        return None;
    }
    let trimmed = decimal.trim_start_matches('0');
    let value = if trimmed.is_empty() || trimmed.starts_with('.') {
        format!("0{trimmed}")
    } else {
        trimmed.to_owned()
    };
    Some(format!("{value} {unit}"))
}

/// The words of `name` for a reader (`free_strain_500kpa` → `free strain 500 kPa`).
pub(crate) fn words(name: &str) -> String {
    let words: Vec<String> = name
        .split('_')
        .filter(|w| !w.is_empty())
        .map(|w| {
            quantity(w)
                .or_else(|| {
                    ACRONYMS
                        .iter()
                        .find(|(a, _)| *a == w)
                        .map(|(_, c)| (*c).into())
                })
                .unwrap_or_else(|| w.to_owned())
        })
        .collect();
    words.join(" ")
}

/// The legend name of column `name` in a panel whose columns share the `_`-separated prefix
/// `stem`: the rest of the name for a reader, with a trailing qualifier of the stem moved
/// beside its quantity (`efficiency_strain` + `05pct` → `5 % strain`). The whole name in words
/// if the stem is the whole name or empty.
pub(crate) fn series(name: &str, stem: &str) -> String {
    let rest = if stem.is_empty() {
        None
    } else {
        name.strip_prefix(stem)
            .and_then(|r| r.strip_prefix('_'))
            .filter(|r| !r.is_empty())
    };
    let Some(rest) = rest else {
        return words(name);
    };
    let rest_words = words(rest);
    let qualifier = stem.rsplit('_').next().unwrap_or("");
    match (QUALIFIERS.contains(&qualifier), quantity(rest)) {
        (true, Some(q)) if qualifier == "r0" => format!("r0 = {q}"),
        (true, Some(q)) => format!("{q} {qualifier}"),
        _ => rest_words,
    }
}

/// The quantity a panel's stem names, without a trailing qualifier (`efficiency_strain` →
/// `efficiency`), in words.
pub(crate) fn quantity_of(stem: &str) -> String {
    let trimmed = match stem.rsplit_once('_') {
        Some((head, last)) if QUALIFIERS.contains(&last) => head,
        _ => stem,
    };
    words(trimmed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_read_as_a_reader_writes_them() {
        assert_eq!(quantity("05pct").as_deref(), Some("5 %"));
        assert_eq!(quantity("2p50mm").as_deref(), Some("2.50 mm"));
        assert_eq!(quantity("0p5mm").as_deref(), Some("0.5 mm"));
        assert_eq!(quantity("1000kpa").as_deref(), Some("1000 kPa"));
        assert_eq!(quantity("10v").as_deref(), Some("10 V"));
        assert_eq!(quantity("semu"), None);
        assert_eq!(quantity("kg"), None);
        assert_eq!(words("free_strain_500kpa"), "free strain 500 kPa");
        assert_eq!(words("pvr_minus_semu_integral"), "PVR minus SEMU integral");
        assert_eq!(series("efficiency_1kg", "efficiency"), "1 kg");
        assert_eq!(series("velocity_900kpa", "velocity"), "900 kPa");
        assert_eq!(
            series("efficiency_strain_05pct", "efficiency_strain"),
            "5 % strain"
        );
        assert_eq!(
            series("efficiency_r0_2p50mm", "efficiency_r0"),
            "r0 = 2.50 mm"
        );
        assert_eq!(series("pressure_semu", "pressure"), "SEMU");
        assert_eq!(series("current", "current"), "current");
        assert_eq!(series("tracked_continuous", ""), "tracked continuous");
        assert_eq!(quantity_of("efficiency_strain"), "efficiency");
        assert_eq!(quantity_of("normalised_force"), "normalised force");
    }
}
