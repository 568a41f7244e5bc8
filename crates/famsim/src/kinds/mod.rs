//! The runners of each scenario kind (registered in `scenario::KINDS`).

pub(crate) mod robot;
pub(crate) mod supply;
pub(crate) mod tracking;

use crate::output::Column;

/// `(name, unit)` pairs as trajectory columns.
pub(crate) fn columns(spec: &[(&str, &str)]) -> Vec<Column> {
    spec.iter()
        .map(|&(name, unit)| Column::new(name, unit))
        .collect()
}

/// A ratio `numerator / denominator`, 0 when nothing went in (no NaN).
pub(crate) fn ratio(numerator: f64, denominator: f64) -> f64 {
    if denominator > 0.0 {
        numerator / denominator
    } else {
        0.0
    }
}

/// `CannotLift` → `cannot_lift`: an enum variant's `Debug` name as a snake-case outcome.
pub(crate) fn snake_case(camel: &str) -> String {
    let mut out = String::with_capacity(camel.len() + 4);
    for (i, c) in camel.chars().enumerate() {
        if c.is_ascii_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}
