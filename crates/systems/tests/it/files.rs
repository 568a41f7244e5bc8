//! Reading example files for the tests (and the benchmark): TOML into a JSON tree with
//! `{ include = "file#a.b" }` resolved the way famsim resolves it (the library itself opens no
//! files), a file's `[run]` as run settings, and the built-in kind's parameters of the Ch. IV
//! case.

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

/// A scenario file's `[run]` table as settings: samples every `sample_interval_s` from 0 to
/// `t_end_s`, as famsim samples them.
pub(crate) fn settings(run: &Value) -> coupled_sim::RunSettings {
    let t_end_s = run["t_end_s"].as_f64().unwrap();
    let dt = run["sample_interval_s"].as_f64().unwrap();
    let n = (t_end_s / dt).round() as usize;
    coupled_sim::RunSettings {
        t_end_s,
        output_times_s: (0..=n).map(|k| (k as f64 * dt).min(t_end_s)).collect(),
        rtol: run["rtol"].as_f64().unwrap(),
    }
}

/// The `params` of a parameter file in data/params/.
pub(crate) fn param_file(name: &str) -> Value {
    let text = std::fs::read_to_string(data_dir().join("params").join(name)).unwrap();
    serde_json::from_str::<Value>(&text).unwrap()["params"].clone()
}

/// The case of data/params/ch4_tracking.json and the built-in `tracking` kind's parameters of
/// its nominal load on `actuator` with continuous pumping.
pub(crate) fn ch4_case(
    actuator: coupled_sim::tracking::Actuator,
) -> (
    coupled_sim::tracking::TrackingCase,
    coupled_sim::tracking::TrackingParams,
) {
    use coupled_sim::tracking::{PumpOperation, TrackingCase};
    let case = TrackingCase::from_json(
        &std::fs::read_to_string(data_dir().join("params/ch4_tracking.json")).unwrap(),
    )
    .unwrap();
    let params = case
        .params(
            &serde_json::from_value(param_file("table3_motor.json")).unwrap(),
            &serde_json::from_value(param_file("ch4_supply.json")).unwrap(),
            &serde_json::from_value(param_file("ch4_avr_bundle.json")).unwrap(),
            actuator,
            PumpOperation::Continuous,
            case.nominal_load_ratio,
        )
        .unwrap();
    (case, params)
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
