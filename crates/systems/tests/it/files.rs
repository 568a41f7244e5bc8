//! Reading example files for the tests: TOML into a JSON tree with `{ include = "file#a.b" }`
//! resolved the way famsim resolves it (the library itself opens no files).

use std::path::{Path, PathBuf};

use serde_json::Value;

/// The repository's `data/` directory.
pub(crate) fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data")
}

/// A scenario file's tree, includes resolved, split into its `kind`, its `run` table and the
/// kind's parameters.
pub(crate) fn scenario(path: &Path) -> (String, Value, Value) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut tree: Value =
        serde_json::to_value(toml::from_str::<toml::Value>(&text).unwrap()).unwrap();
    resolve(&mut tree, path.parent().unwrap());
    let map = tree.as_object_mut().unwrap();
    let kind = map.remove("kind").unwrap().as_str().unwrap().to_owned();
    let run = map.remove("run").unwrap();
    (kind, run, tree)
}

/// A system definition parsed from TOML text without includes.
pub(crate) fn definition(toml_text: &str) -> systems::SystemDefinition {
    let tree: Value =
        serde_json::to_value(toml::from_str::<toml::Value>(toml_text).unwrap()).unwrap();
    serde_json::from_value(tree).unwrap()
}

fn resolve(node: &mut Value, dir: &Path) {
    match node {
        Value::Object(map) => {
            if let Some(Value::String(target)) = map.get("include") {
                let (file, field) = target.split_once('#').unwrap_or((target, ""));
                let json: Value =
                    serde_json::from_str(&std::fs::read_to_string(dir.join(file)).unwrap())
                        .unwrap();
                let mut value = json["params"].clone();
                for key in field.split('.').filter(|k| !k.is_empty()) {
                    value = value[key].clone();
                }
                *node = value;
                return;
            }
            for v in map.values_mut() {
                resolve(v, dir);
            }
        }
        Value::Array(items) => items.iter_mut().for_each(|v| resolve(v, dir)),
        _ => {}
    }
}
