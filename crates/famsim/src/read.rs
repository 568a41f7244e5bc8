//! Reading one input file safely and strictly: only a regular file (never a device, a pipe or
//! a folder, which could block or never end), at most a given number of bytes, UTF-8; TOML or
//! JSON (by extension) into a JSON tree in which every number is finite and no key repeats.

use std::fmt;
use std::io::Read;
use std::path::Path;

use serde::de::{self, Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Value};

use crate::error::{CliError, num};

/// Reads `path` as UTF-8 text of at most `limit` bytes.
///
/// # Errors
/// [`CliError::Input`] naming `path`: missing, unreadable, not a regular file, larger than
/// `limit`, or not UTF-8.
pub(crate) fn bounded_text(path: &Path, limit: u64) -> Result<String, CliError> {
    let cannot = |e: std::io::Error| CliError::input(path, format!("cannot read the file: {e}"));
    let not_regular = || {
        CliError::input(
            path,
            "not a regular file (a folder, a device or a pipe); famsim reads only regular files",
        )
    };
    let too_large = |bytes: u64| {
        CliError::input(
            path,
            format!(
                "the file has {bytes} bytes, more than the allowed {limit} bytes (see README, \
                 \"Exit codes and input limits\")"
            ),
        )
    };
    // Checked before opening: opening a pipe for reading blocks until a writer comes.
    let meta = std::fs::metadata(path).map_err(cannot)?;
    if !meta.is_file() {
        return Err(not_regular());
    }
    if meta.len() > limit {
        return Err(too_large(meta.len()));
    }
    let file = std::fs::File::open(path).map_err(cannot)?;
    // And again on what was opened, in case the path changed in between.
    if !file.metadata().map_err(cannot)?.is_file() {
        return Err(not_regular());
    }
    let mut bytes = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(cannot)?;
    if bytes.len() as u64 > limit {
        return Err(too_large(bytes.len() as u64));
    }
    String::from_utf8(bytes).map_err(|e| {
        CliError::input(
            path,
            format!(
                "not UTF-8 text (invalid byte at {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

/// Parses `text` (the contents of `path`) as TOML or JSON by the extension of `path`.
///
/// # Errors
/// [`CliError::Input`] naming `path`: another extension, a syntax error (with line and
/// column), a repeated key, a non-finite number (TOML `nan`, `inf`; naming the field) or a
/// TOML date.
pub(crate) fn parse_text(path: &Path, text: &str) -> Result<Value, CliError> {
    match path.extension().and_then(|e| e.to_str()) {
        Some("toml") => {
            let value: toml::Value = toml::from_str(text).map_err(|e| {
                let at = e.span().map_or_else(String::new, |span| {
                    let before = &text[..span.start.min(text.len())];
                    let line = before.matches('\n').count() + 1;
                    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
                    format!(" at line {line}, column {column}")
                });
                let message = e.message().trim().replace('\n', "; ");
                CliError::input(path, format!("malformed TOML{at}: {message}"))
            })?;
            from_toml(value, "").map_err(|(field, why)| {
                if field.is_empty() {
                    CliError::input(path, why)
                } else {
                    CliError::field(path, &field, why)
                }
            })
        }
        Some("json") => {
            let mut de = serde_json::Deserializer::from_str(text);
            let tree = Strict::deserialize(&mut de)
                .and_then(|strict| de.end().map(|()| strict.0))
                .map_err(|e| CliError::input(path, format!("malformed JSON: {e}")))?;
            Ok(tree)
        }
        _ => Err(CliError::input(
            path,
            "unknown file type: expected a .toml or .json file",
        )),
    }
}

/// A TOML value as JSON, refusing what JSON cannot hold: non-finite numbers and dates.
fn from_toml(value: toml::Value, at: &str) -> Result<Value, (String, String)> {
    Ok(match value {
        toml::Value::String(s) => Value::String(s),
        toml::Value::Integer(i) => Value::from(i),
        toml::Value::Float(x) if x.is_finite() => Value::from(x),
        toml::Value::Float(x) => {
            return Err((at.to_owned(), format!("{} is not a finite number", num(x))));
        }
        toml::Value::Boolean(b) => Value::Bool(b),
        toml::Value::Datetime(d) => {
            return Err((
                at.to_owned(),
                format!("a date ({d}) is not a parameter value"),
            ));
        }
        toml::Value::Array(items) => Value::Array(
            items
                .into_iter()
                .enumerate()
                .map(|(i, item)| from_toml(item, &format!("{at}[{i}]")))
                .collect::<Result<_, _>>()?,
        ),
        toml::Value::Table(table) => {
            let mut map = Map::with_capacity(table.len());
            for (key, item) in table {
                let here = if at.is_empty() {
                    key.clone()
                } else {
                    format!("{at}.{key}")
                };
                map.insert(key, from_toml(item, &here)?);
            }
            Value::Object(map)
        }
    })
}

/// A JSON tree whose objects never repeat a key and whose numbers are finite.
struct Strict(Value);

impl<'de> Deserialize<'de> for Strict {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Strict, D::Error> {
        deserializer.deserialize_any(StrictVisitor).map(Strict)
    }
}

struct StrictVisitor;

impl<'de> Visitor<'de> for StrictVisitor {
    type Value = Value;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a JSON value")
    }

    fn visit_bool<E>(self, b: bool) -> Result<Value, E> {
        Ok(Value::Bool(b))
    }

    fn visit_i64<E>(self, i: i64) -> Result<Value, E> {
        Ok(Value::from(i))
    }

    fn visit_u64<E>(self, u: u64) -> Result<Value, E> {
        Ok(Value::from(u))
    }

    fn visit_f64<E: de::Error>(self, x: f64) -> Result<Value, E> {
        if x.is_finite() {
            Ok(Value::from(x))
        } else {
            Err(E::custom(format!("{} is not a finite number", num(x))))
        }
    }

    fn visit_str<E>(self, s: &str) -> Result<Value, E> {
        Ok(Value::String(s.to_owned()))
    }

    fn visit_string<E>(self, s: String) -> Result<Value, E> {
        Ok(Value::String(s))
    }

    fn visit_unit<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Value, A::Error> {
        let mut items = Vec::new();
        while let Some(Strict(item)) = seq.next_element()? {
            items.push(item);
        }
        Ok(Value::Array(items))
    }

    fn visit_map<A: MapAccess<'de>>(self, mut access: A) -> Result<Value, A::Error> {
        let mut map = Map::new();
        while let Some(key) = access.next_key::<String>()? {
            if map.contains_key(&key) {
                return Err(de::Error::custom(format!(
                    "duplicate key `{key}` (a repeated key would silently override the first)"
                )));
            }
            let Strict(value) = access.next_value()?;
            map.insert(key, value);
        }
        Ok(Value::Object(map))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repeated_keys_and_non_finite_numbers_are_refused() {
        let json = Path::new("x.json");
        let err = parse_text(json, r#"{"a": {"b": 1, "b": 2}}"#)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("duplicate key `b`") && err.contains("line 1"),
            "{err}"
        );
        let err = parse_text(json, r#"{"a": 1e400}"#).unwrap_err().to_string();
        assert!(err.contains("x.json: malformed JSON"), "{err}");
        assert!(parse_text(json, r#"{"a": 1} x"#).is_err());
        assert_eq!(
            parse_text(json, r#"{"a": [1, 2.5, null, "s", true]}"#).unwrap(),
            serde_json::json!({"a": [1, 2.5, null, "s", true]})
        );
        let toml = Path::new("x.toml");
        for bad in ["nan", "+nan", "-nan", "inf", "-inf", "+inf"] {
            let err = parse_text(toml, &format!("[a]\nb = [{{c = {bad}}}]\n"))
                .unwrap_err()
                .to_string();
            assert!(
                err.contains("field `a.b[0].c`") && err.contains("finite"),
                "{err}"
            );
        }
        let err = parse_text(toml, "a = 1979-05-27\n")
            .unwrap_err()
            .to_string();
        assert!(err.contains("field `a`") && err.contains("date"), "{err}");
        let err = parse_text(toml, "a = 1\na = 2\n").unwrap_err().to_string();
        assert!(err.contains("malformed TOML at line 2"), "{err}");
        assert_eq!(
            parse_text(toml, "a = 3\nb = 3.0\n").unwrap(),
            serde_json::json!({"a": 3, "b": 3.0})
        );
    }

    #[test]
    fn only_bounded_regular_files_are_read() {
        let err = bounded_text(Path::new("/dev/zero"), 1000)
            .unwrap_err()
            .to_string();
        assert!(err.contains("/dev/zero: not a regular file"), "{err}");
        let err = bounded_text(Path::new("/"), 1000).unwrap_err().to_string();
        assert!(err.contains("not a regular file"), "{err}");
        let dir = std::env::temp_dir().join(format!("famsim-read-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("big.toml");
        std::fs::write(&file, "a = 1\n".repeat(100)).unwrap();
        assert_eq!(bounded_text(&file, 600).unwrap().len(), 600);
        let err = bounded_text(&file, 599).unwrap_err().to_string();
        assert!(
            err.contains("600 bytes, more than the allowed 599"),
            "{err}"
        );
        std::fs::write(&file, [0xffu8, 0xfe]).unwrap();
        assert!(
            bounded_text(&file, 600)
                .unwrap_err()
                .to_string()
                .contains("UTF-8")
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
