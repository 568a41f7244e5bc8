//! Reading input files: TOML or JSON (by extension) into one JSON tree, `include`s of
//! parameter files, field paths (`supply.pump.displacement_m3_per_rev`) to read and set
//! values, and typed deserialization whose errors name the file and the field.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde_json::Value;

use crate::error::CliError;

/// Reads `path` as TOML (`.toml`) or JSON (`.json`) into a JSON tree, then replaces every
/// table of the form `{ include = "file" }` by the `params` object of that parameter file
/// (`{"source": ..., "params": {...}}`, path relative to the including file; includes nest),
/// or `{ include = "file#a.b" }` by the value at `a.b` inside those `params`.
///
/// # Errors
/// [`CliError::Input`] naming the file: missing or unreadable, another extension, a syntax
/// error (with line and column), or a bad include.
pub(crate) fn read_tree(path: &Path) -> Result<Value, CliError> {
    read_tree_nested(path, 0)
}

/// Deepest include chain accepted (a cycle of includes hits it).
const MAX_INCLUDE_DEPTH: usize = 8;

fn read_tree_nested(path: &Path, depth: usize) -> Result<Value, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::input(path, format!("cannot read the file: {e}")))?;
    let mut tree = match path.extension().and_then(|e| e.to_str()) {
        Some("toml") => {
            let value: toml::Value = toml::from_str(&text).map_err(|e| {
                let at = e.span().map_or_else(String::new, |span| {
                    let before = &text[..span.start.min(text.len())];
                    let line = before.matches('\n').count() + 1;
                    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
                    format!(" at line {line}, column {column}")
                });
                let message = e.message().trim().replace('\n', "; ");
                CliError::input(path, format!("malformed TOML{at}: {message}"))
            })?;
            serde_json::to_value(value)
                .map_err(|e| CliError::input(path, format!("unsupported TOML value: {e}")))?
        }
        Some("json") => serde_json::from_str(&text)
            .map_err(|e| CliError::input(path, format!("malformed JSON: {e}")))?,
        _ => {
            return Err(CliError::input(
                path,
                "unknown file type: expected a .toml or .json file",
            ));
        }
    };
    let dir = path.parent().unwrap_or(Path::new("."));
    resolve_includes(&mut tree, dir, path, depth, "")?;
    Ok(tree)
}

fn resolve_includes(
    node: &mut Value,
    dir: &Path,
    file: &Path,
    depth: usize,
    at: &str,
) -> Result<(), CliError> {
    if let Value::Object(map) = node {
        if let Some(include) = map.get("include") {
            let Some(target) = include.as_str().filter(|_| map.len() == 1) else {
                return Err(CliError::input(
                    file,
                    format!("field `{at}`: an include is a table with one key, include = \"file\""),
                ));
            };
            if depth >= MAX_INCLUDE_DEPTH {
                return Err(CliError::input(
                    file,
                    format!(
                        "field `{at}`: includes nest deeper than {MAX_INCLUDE_DEPTH} (a cycle?)"
                    ),
                ));
            }
            let (target, fragment) = target.split_once('#').unwrap_or((target, ""));
            let target: PathBuf = dir.join(target);
            let mut included = read_tree_nested(&target, depth + 1)?;
            let mut params = match included.get_mut("params") {
                Some(params) => params.take(),
                None => included,
            };
            if !fragment.is_empty() {
                params = value_at(&params, fragment)
                    .map_err(|why| {
                        CliError::input(file, format!("field `{at}`: include `#{fragment}`: {why}"))
                    })?
                    .clone();
            }
            *node = params;
            return Ok(());
        }
        for (key, child) in map.iter_mut() {
            resolve_includes(child, dir, file, depth, &join(at, key))?;
        }
    } else if let Value::Array(items) = node {
        // Arrays of tables (a system file's `[[block]]`) include too.
        for (k, child) in items.iter_mut().enumerate() {
            resolve_includes(child, dir, file, depth, &join(at, &k.to_string()))?;
        }
    }
    Ok(())
}

fn join(at: &str, key: &str) -> String {
    if at.is_empty() {
        key.to_owned()
    } else {
        format!("{at}.{key}")
    }
}

/// Deserializes `tree` as a `T`; an error names the field path inside `file` (prefixed with
/// `prefix`, the position of `tree` in the file, if not empty).
///
/// # Errors
/// [`CliError::Input`]: unknown field, missing field, wrong type, with the field's path.
pub(crate) fn parse<T: DeserializeOwned>(
    tree: Value,
    file: &Path,
    prefix: &str,
) -> Result<T, CliError> {
    serde_path_to_error::deserialize(tree).map_err(|e| {
        let inner = e.path().to_string();
        let path = match (prefix.is_empty(), inner.as_str()) {
            (_, ".") => prefix.to_owned(),
            (true, _) => inner,
            (false, _) => format!("{prefix}.{inner}"),
        };
        let field = if path.is_empty() || path == "." {
            "top level".to_owned()
        } else {
            format!("field `{path}`")
        };
        CliError::input(file, format!("{field}: {}", e.inner()))
    })
}

/// The number at `path` (dot-separated keys, array indices as numbers) in `tree`.
///
/// # Errors
/// As [`value_at`], or saying that the value there is not a number.
pub(crate) fn number_at(tree: &Value, path: &str) -> Result<f64, String> {
    let node = value_at(tree, path)?;
    node.as_f64()
        .ok_or_else(|| format!("`{path}` is {node}, not a number"))
}

/// The value at `path` (dot-separated keys, array indices as numbers) in `tree`.
///
/// # Errors
/// A message naming the first missing segment and the fields that exist there.
pub(crate) fn value_at<'a>(tree: &'a Value, path: &str) -> Result<&'a Value, String> {
    let mut node = tree;
    let mut walked = String::new();
    for segment in path.split('.') {
        let next = match node {
            Value::Object(map) => map.get(segment),
            Value::Array(items) => segment.parse::<usize>().ok().and_then(|i| items.get(i)),
            _ => None,
        };
        let Some(next) = next else {
            let here = if walked.is_empty() {
                "the top level".to_owned()
            } else {
                format!("`{walked}`")
            };
            let fields = match node {
                Value::Object(map) => {
                    let keys: Vec<&str> = map.keys().map(String::as_str).collect();
                    format!("fields there: {}", keys.join(", "))
                }
                Value::Array(items) => format!("indices there: 0..{}", items.len()),
                _ => "it is not a table".to_owned(),
            };
            return Err(format!("no field `{segment}` under {here} ({fields})"));
        };
        walked = join(&walked, segment);
        node = next;
    }
    Ok(node)
}

/// Sets the number at `path` (which [`number_at`] has found).
pub(crate) fn set_number(tree: &mut Value, path: &str, value: f64) {
    let mut node = tree;
    for segment in path.split('.') {
        let next = match node {
            Value::Object(map) => map.get_mut(segment),
            Value::Array(items) => segment
                .parse::<usize>()
                .ok()
                .and_then(move |i| items.get_mut(i)),
            _ => None,
        };
        match next {
            Some(next) => node = next,
            None => return,
        }
    }
    *node = Value::from(value);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn includes_bring_a_files_params_or_one_table_of_them() {
        let dir = std::env::temp_dir().join(format!("famsim-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("p.json"),
            r#"{"source": "s", "params": {"a": {"b": 2.0}, "c": 3.0}}"#,
        )
        .unwrap();
        std::fs::write(
            dir.join("s.toml"),
            "whole = { include = \"p.json\" }\npart = { include = \"p.json#a\" }\n",
        )
        .unwrap();
        let tree = read_tree(&dir.join("s.toml")).unwrap();
        assert_eq!(number_at(&tree, "whole.c"), Ok(3.0));
        assert_eq!(number_at(&tree, "part.b"), Ok(2.0));
        std::fs::write(dir.join("bad.toml"), "x = { include = \"p.json#nope\" }\n").unwrap();
        let err = read_tree(&dir.join("bad.toml")).unwrap_err().to_string();
        assert!(
            err.contains("bad.toml") && err.contains("field `x`") && err.contains("nope"),
            "{err}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn paths_read_and_set_numbers_and_name_what_is_missing() {
        let mut tree = serde_json::json!({"a": {"b": [1.0, {"c": 2.5}]}, "s": "x"});
        assert_eq!(number_at(&tree, "a.b.1.c"), Ok(2.5));
        set_number(&mut tree, "a.b.0", 4.0);
        assert_eq!(number_at(&tree, "a.b.0"), Ok(4.0));
        let err = number_at(&tree, "a.d").unwrap_err();
        assert!(
            err.contains("no field `d` under `a` (fields there: b)"),
            "{err}"
        );
        assert!(number_at(&tree, "s").unwrap_err().contains("not a number"));
        assert!(
            number_at(&tree, "a.b.7")
                .unwrap_err()
                .contains("indices there: 0..2")
        );
    }
}
