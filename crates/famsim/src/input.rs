//! Input trees: a file (module `read`) with its `include`s of parameter files resolved, where
//! each value came from ([`Origins`]), field paths (`supply.pump.displacement_m3_per_rev`) to
//! read and set values, and typed deserialization whose errors name the file and the field.
//!
//! Limits (README, "Exit codes and input limits"): each file at most [`MAX_FILE_BYTES`]; a
//! file and everything it includes at most [`MAX_TOTAL_BYTES`] read in all (a file included
//! twice counts twice) and [`MAX_INCLUDES`] includes; includes nest at most
//! [`MAX_INCLUDE_DEPTH`] deep; a cycle is refused, naming its files.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde_json::Value;

use crate::error::CliError;
use crate::read;

/// Largest input file read \[bytes\] (the largest committed parameter file has 3 kB).
pub(crate) const MAX_FILE_BYTES: u64 = 4 << 20;
/// Most bytes read for one input file and all its includes, repeats counted.
pub(crate) const MAX_TOTAL_BYTES: u64 = 16 << 20;
/// Most includes resolved for one input file, repeats counted.
pub(crate) const MAX_INCLUDES: usize = 1000;
/// Deepest include chain accepted.
pub(crate) const MAX_INCLUDE_DEPTH: usize = 8;

/// Where included files' values start in a tree (path segments), and each such file.
type Included = Vec<(Vec<String>, PathBuf)>;

/// Which file each part of a tree came from: the tree's own file, except under the paths
/// where an include put another file's values.
#[derive(Debug, Clone)]
pub(crate) struct Origins {
    /// The file that was read.
    file: PathBuf,
    /// Where an included file's values start (path segments), and that file.
    included: Included,
}

impl Origins {
    /// The file that holds the value at `path` (`a.b[0].c` or `a.b.0.c`).
    pub(crate) fn file_of(&self, path: &str) -> &Path {
        let path = segments(path);
        self.included
            .iter()
            .filter(|(at, _)| path.starts_with(at))
            .max_by_key(|(at, _)| at.len())
            .map_or(&self.file, |(_, file)| file)
    }

    /// The paths in `tree` that end in `name` (a key, or a dotted path such as
    /// `fam.geometry.initial_braid_radius_m`, as some models name a nested parameter) and whose
    /// value is the number `value`, each with the file that holds it.
    pub(crate) fn locate(&self, tree: &Value, name: &str, value: f64) -> Vec<(String, PathBuf)> {
        let tail = segments(name);
        let Some(leaf) = tail.last() else {
            return Vec::new();
        };
        let mut found = Vec::new();
        find_leaf(tree, leaf, value, "", &mut found);
        found
            .into_iter()
            .filter(|path| segments(path).ends_with(&tail))
            .map(|path| {
                let file = self.file_of(&path).to_path_buf();
                (path, file)
            })
            .collect()
    }

    /// `e` with its file changed to the one that holds its field, and a library's parameter
    /// error located in `tree` (full path, holding file; [`CliError::locate_param`]).
    pub(crate) fn relocate(&self, e: CliError, tree: &Value) -> CliError {
        match e {
            CliError::Input {
                file,
                field: Some(field),
                message,
                param,
            } if file == self.file => CliError::Input {
                file: self.file_of(&field).to_path_buf(),
                field: Some(field),
                param,
                message,
            },
            CliError::Param { .. } => e.locate_param(|name, value| self.locate(tree, name, value)),
            other => other,
        }
    }
}

fn find_leaf(node: &Value, name: &str, value: f64, at: &str, found: &mut Vec<String>) {
    match node {
        Value::Object(map) => {
            for (key, child) in map {
                let here = join(at, key);
                if key == name && child.as_f64() == Some(value) {
                    found.push(here.clone());
                }
                find_leaf(child, name, value, &here, found);
            }
        }
        Value::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                find_leaf(item, name, value, &format!("{at}[{i}]"), found);
            }
        }
        _ => {}
    }
}

/// `a.b[0].c` or `a.b.0.c` as `["a", "b", "0", "c"]`.
fn segments(path: &str) -> Vec<String> {
    path.split(['.', '[', ']'])
        .filter(|s| !s.is_empty())
        .map(str::to_owned)
        .collect()
}

/// Reads `path` (module `read`) into a JSON tree, then replaces every table of the form
/// `{ include = "file" }` by the `params` table of that parameter file
/// (`{"source": ..., "params": {...}}`, or the whole file if it has no `params`; the path is
/// relative to the including file; includes nest), or `{ include = "file#a.b" }` by the value
/// at `a.b` inside those `params`.
///
/// # Errors
/// [`CliError::Input`] naming the file at fault: unreadable, not a regular file, too large,
/// malformed, a non-finite number or a repeated key, or a bad include (not a table of one
/// string, a parameter file whose `params` is not a table, a missing `#` path, a cycle, too
/// deep, too many, too much read).
pub(crate) fn read_tree(path: &Path) -> Result<(Value, Origins), CliError> {
    read_tree_from(path, None)
}

/// [`read_tree`] of `path`, or, when `text` is given, of that text standing for the file
/// `path` (which need not exist: it names the text in messages, its extension gives the
/// format, and its folder is where includes are resolved). The text has the limits of a file.
///
/// # Errors
/// As [`read_tree`].
pub(crate) fn read_tree_from(
    path: &Path,
    text: Option<&str>,
) -> Result<(Value, Origins), CliError> {
    let mut reader = Reader {
        bytes: 0,
        includes: 0,
        chain: Vec::new(),
    };
    let (tree, included) = match text {
        None => reader.load(path)?,
        Some(text) => {
            if text.len() as u64 > MAX_FILE_BYTES {
                return Err(CliError::input(
                    path,
                    format!(
                        "{} bytes, more than the allowed {MAX_FILE_BYTES}",
                        text.len()
                    ),
                ));
            }
            reader.load_text(path, text.to_owned())?
        }
    };
    let origins = Origins {
        file: path.to_path_buf(),
        included,
    };
    Ok((tree, origins))
}

/// The budget of one [`read_tree`].
struct Reader {
    /// Bytes read so far.
    bytes: u64,
    /// Includes resolved so far.
    includes: usize,
    /// The files being read, outermost first: canonical path and path as written.
    chain: Vec<(PathBuf, PathBuf)>,
}

impl Reader {
    fn load(&mut self, path: &Path) -> Result<(Value, Included), CliError> {
        let text = read::bounded_text(path, MAX_FILE_BYTES)?;
        self.load_text(path, text)
    }

    /// Parses `text`, read from (or standing for) `path`, and resolves its includes.
    fn load_text(&mut self, path: &Path, text: String) -> Result<(Value, Included), CliError> {
        self.bytes += text.len() as u64;
        if self.bytes > MAX_TOTAL_BYTES {
            return Err(CliError::input(
                path,
                format!(
                    "the includes read more than the allowed {MAX_TOTAL_BYTES} bytes in all \
                     (a file included many times counts each time)"
                ),
            ));
        }
        let mut tree = read::parse_text(path, &text)?;
        let canonical = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
        self.chain.push((canonical, path.to_path_buf()));
        let mut included = Vec::new();
        let dir = path.parent().unwrap_or(Path::new("."));
        let result = self.resolve(&mut tree, path, dir, &mut Vec::new(), &mut included);
        self.chain.pop();
        result.map(|()| (tree, included))
    }

    fn resolve(
        &mut self,
        node: &mut Value,
        file: &Path,
        dir: &Path,
        at: &mut Vec<String>,
        included: &mut Included,
    ) -> Result<(), CliError> {
        match node {
            Value::Object(map) if map.contains_key("include") => {
                let target = map.get("include").and_then(Value::as_str);
                let Some(target) = target.filter(|_| map.len() == 1) else {
                    return Err(CliError::field(
                        file,
                        &at.join("."),
                        "an include is a table with one key, include = \"file\"",
                    ));
                };
                let (path, fragment) = target.split_once('#').unwrap_or((target, ""));
                let path = dir.join(path);
                let (value, from) = self.include(&path, fragment, file, at)?;
                included.push((at.clone(), path));
                included.extend(
                    from.into_iter()
                        .map(|(inner, f)| ([at.as_slice(), &inner].concat(), f)),
                );
                *node = value;
            }
            Value::Object(map) => {
                for (key, child) in map.iter_mut() {
                    at.push(key.clone());
                    self.resolve(child, file, dir, at, included)?;
                    at.pop();
                }
            }
            Value::Array(items) => {
                for (i, item) in items.iter_mut().enumerate() {
                    at.push(i.to_string());
                    self.resolve(item, file, dir, at, included)?;
                    at.pop();
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// The value an include of `path#fragment` (written in `file` at `at`) stands for, and
    /// where its own includes put values, relative to it.
    fn include(
        &mut self,
        path: &Path,
        fragment: &str,
        file: &Path,
        at: &[String],
    ) -> Result<(Value, Included), CliError> {
        let field = at.join(".");
        self.includes += 1;
        if self.includes > MAX_INCLUDES {
            return Err(CliError::field(
                file,
                &field,
                format!("more than the allowed {MAX_INCLUDES} includes in all"),
            ));
        }
        if self.chain.len() > MAX_INCLUDE_DEPTH {
            return Err(CliError::field(
                file,
                &field,
                format!("includes nest deeper than the allowed {MAX_INCLUDE_DEPTH}"),
            ));
        }
        if let Ok(canonical) = std::fs::canonicalize(path)
            && let Some(start) = self.chain.iter().position(|(c, _)| *c == canonical)
        {
            let mut cycle: Vec<String> = self.chain[start..]
                .iter()
                .map(|(_, written)| written.display().to_string())
                .collect();
            cycle.push(path.display().to_string());
            return Err(CliError::field(
                file,
                &field,
                format!("include cycle: {}", cycle.join(" -> ")),
            ));
        }
        let (mut tree, from) = self.load(path)?;
        let mut prefix = Vec::new();
        if let Value::Object(map) = &mut tree
            && let Some(params) = map.get_mut("params")
        {
            if !params.is_object() {
                return Err(CliError::field(
                    path,
                    "params",
                    format!(
                        "a parameter file's `params` must be a table, not {}",
                        kind_of(params)
                    ),
                ));
            }
            prefix.push("params".to_owned());
            tree = params.take();
        }
        if !fragment.is_empty() {
            tree = value_at(&tree, fragment)
                .map_err(|why| {
                    CliError::field(file, &field, format!("include `#{fragment}`: {why}"))
                })?
                .clone();
            prefix.extend(segments(fragment));
        }
        let from = from
            .into_iter()
            .filter_map(|(inner, f)| {
                inner
                    .strip_prefix(prefix.as_slice())
                    .map(|rest| (rest.to_vec(), f))
            })
            .collect();
        Ok((tree, from))
    }
}

/// `a table`, `an array`, ...: what a JSON value is, for messages.
pub(crate) fn kind_of(value: &Value) -> &'static str {
    match value {
        Value::Null => "nothing (null)",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "a table",
    }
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
        if path.is_empty() || path == "." {
            CliError::input(file, format!("top level: {}", e.inner()))
        } else {
            CliError::field(file, &path, e.inner().to_string())
        }
    })
}

/// The number at `path` (dot-separated keys, array indices as numbers) in `tree`.
///
/// # Errors
/// As [`value_at`], or saying that the value there is not a number.
pub(crate) fn number_at(tree: &Value, path: &str) -> Result<f64, String> {
    let node = value_at(tree, path)?;
    node.as_f64()
        .ok_or_else(|| format!("`{path}` is {}, not a number", kind_of(node)))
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

/// Whether the number at `path` (which [`number_at`] has found) is written as an integer.
pub(crate) fn is_integer_at(tree: &Value, path: &str) -> bool {
    value_at(tree, path).is_ok_and(|v| v.is_i64() || v.is_u64())
}

/// Sets the number at `path` (which [`number_at`] has found), keeping its type: an integer
/// field gets `value` as an integer (the caller has checked that it is a whole number).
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
    *node = if node.is_i64() || node.is_u64() {
        // Whole and within +-2^53 (checked by the caller), so the cast is exact.
        Value::from(value as i64)
    } else {
        Value::from(value)
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("famsim-input-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn includes_bring_a_files_params_or_one_table_of_them() {
        let dir = scratch("include");
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        std::fs::write(
            dir.join("sub/p.json"),
            r#"{"source": "s", "params": {"a": {"b": 2.0}, "c": 3.0, "d": {"include": "q.toml"}}}"#,
        )
        .unwrap();
        std::fs::write(dir.join("sub/q.toml"), "e = 5\n").unwrap();
        std::fs::write(
            dir.join("s.toml"),
            "whole = { include = \"sub/p.json\" }\npart = { include = \"sub/p.json#a\" }\n",
        )
        .unwrap();
        let (tree, origins) = read_tree(&dir.join("s.toml")).unwrap();
        assert_eq!(number_at(&tree, "whole.c"), Ok(3.0));
        assert_eq!(number_at(&tree, "part.b"), Ok(2.0));
        // q.toml is found beside p.json, the file that includes it.
        assert_eq!(number_at(&tree, "whole.d.e"), Ok(5.0));
        assert!(origins.file_of("whole.d.e").ends_with("sub/q.toml"));
        assert!(origins.file_of("whole.c").ends_with("sub/p.json"));
        assert!(origins.file_of("part.b").ends_with("sub/p.json"));
        assert!(origins.file_of("other").ends_with("s.toml"));
        let found = origins.locate(&tree, "e", 5.0);
        assert_eq!(found.len(), 1);
        assert_eq!(found[0].0, "whole.d.e");
        std::fs::write(
            dir.join("bad.toml"),
            "x = { include = \"sub/p.json#nope\" }\n",
        )
        .unwrap();
        let err = read_tree(&dir.join("bad.toml")).unwrap_err().to_string();
        assert!(
            err.contains("bad.toml") && err.contains("field `x`") && err.contains("nope"),
            "{err}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn include_cycles_depth_count_and_params_type_are_refused() {
        let dir = scratch("limits");
        std::fs::write(dir.join("a.toml"), "x = { include = \"b.toml\" }\n").unwrap();
        std::fs::write(dir.join("b.toml"), "y = { include = \"a.toml\" }\n").unwrap();
        let err = read_tree(&dir.join("a.toml")).unwrap_err().to_string();
        assert!(
            err.contains("include cycle") && err.contains("b.toml ->"),
            "{err}"
        );
        // A chain deeper than the limit.
        for i in 0..=MAX_INCLUDE_DEPTH + 1 {
            std::fs::write(
                dir.join(format!("d{i}.toml")),
                format!("x = {{ include = \"d{}.toml\" }}\n", i + 1),
            )
            .unwrap();
        }
        std::fs::write(
            dir.join(format!("d{}.toml", MAX_INCLUDE_DEPTH + 2)),
            "z = 1\n",
        )
        .unwrap();
        let err = read_tree(&dir.join("d0.toml")).unwrap_err().to_string();
        assert!(err.contains("nest deeper than the allowed 8"), "{err}");
        // Seven files that each include the next ten times: 10^7 includes, refused fast.
        for i in 0..7 {
            let body: String = (0..10)
                .map(|k| format!("k{k} = {{ include = \"f{}.toml\" }}\n", i + 1))
                .collect();
            std::fs::write(dir.join(format!("f{i}.toml")), body).unwrap();
        }
        std::fs::write(dir.join("f7.toml"), "z = 1\n").unwrap();
        let err = read_tree(&dir.join("f0.toml")).unwrap_err().to_string();
        assert!(err.contains("more than the allowed 1000 includes"), "{err}");
        std::fs::write(dir.join("arr.json"), r#"{"params": [1, 2]}"#).unwrap();
        std::fs::write(dir.join("inc.toml"), "x = { include = \"arr.json\" }\n").unwrap();
        let err = read_tree(&dir.join("inc.toml")).unwrap_err().to_string();
        assert!(
            err.contains("arr.json: field `params`") && err.contains("not an array"),
            "{err}"
        );
        std::fs::write(dir.join("dev.toml"), "x = { include = \"/dev/zero\" }\n").unwrap();
        let err = read_tree(&dir.join("dev.toml")).unwrap_err().to_string();
        assert!(err.contains("/dev/zero: not a regular file"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn paths_read_and_set_numbers_keeping_integers_and_name_what_is_missing() {
        let mut tree = serde_json::json!({"a": {"b": [1.0, {"c": 2.5}]}, "s": "x", "n": 3});
        assert_eq!(number_at(&tree, "a.b.1.c"), Ok(2.5));
        set_number(&mut tree, "a.b.0", 4.0);
        assert_eq!(number_at(&tree, "a.b.0"), Ok(4.0));
        assert!(is_integer_at(&tree, "n") && !is_integer_at(&tree, "a.b.0"));
        set_number(&mut tree, "n", 7.0);
        assert_eq!(tree["n"], serde_json::json!(7));
        assert!(tree["n"].is_u64());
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
