//! The structured mutation fuzzer of the famsim binary (issue 19): cases built from every
//! example input of `data/`, each mutated (wrong types, non-finite and extreme numbers, missing
//! and unknown fields, truncation, repeated keys, include tricks, shard and merge misuse;
//! rows, cells, headers and columns of a measurement table), run in a folder of their own:
//!
//! - `famsim run` of the example scenarios (`data/scenarios/*.{toml,json}`) and of the system
//!   files (`data/scenarios/systems/*.toml`);
//! - `famsim system` of the example scenarios of a built-in kind (`--out` a new `.toml` or
//!   `.json` file, now and then a name famsim refuses);
//! - `famsim sweep` of the sweep specs and `famsim optimize` of the optimisation specs
//!   (`data/scenarios/optimize/*.toml`), each with its scenario written beside it (mutated one
//!   time in three);
//! - `famsim muscle` of the parameter files (`data/params/*`);
//! - `famsim fit` of the measurement tables (`data/measurements/*.csv`) with each muscle
//!   parameter file (`data/params/*_fam*.json`) as `--params` (each mutation of the table or
//!   of the parameter file) and a `--fit` list, half the time one the file's force law takes;
//! - `famsim merge` of the shards of a sweep, one case in ten.
//!
//! Each case is checked:
//!
//! - no panic, no signal, no hang (a case is killed after [`CASE_TIMEOUT`]);
//! - the exit code is one of the documented ones (0, 2, 3; 1 is an I/O failure, never
//!   expected here);
//! - nothing outside `--out` is touched (the case folder is compared before and after);
//! - nothing is written on error (`--out` absent after a non-zero exit);
//! - an error is one line starting `error: `, at most a few thousand characters;
//! - no NaN or infinity in any output (every CSV cell and every text number is finite);
//! - a `merge` that succeeds writes exactly the reference merge of the unmutated shards when
//!   no shard's table was edited, and otherwise exactly the rows of the shards given, in point
//!   order (an edit that leaves a valid table, a metric cell made another number, cannot be
//!   told from a real result: a shard's metadata carries no digest of its table).
//!
//! Cost is capped in every base so that the mutations that still run finish fast: 10 ms of
//! simulated supply, tracking or system time, one robot step of at most 5 s, sweep axes cut
//! to two values, an optimisation's start grid cut to two points a variable and its local
//! search to four evaluations. Used by `tests/fuzz/main.rs` (a short fixed-seed run) and
//! `cargo xtask fuzz --cases N` (a long one, through the same test with `FAMSIM_FUZZ_CASES`).
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{Value, json};

use crate::common::{root, snapshot};

/// A case still running after this is killed and counted as a hang.
pub(crate) const CASE_TIMEOUT: Duration = Duration::from_secs(120);

/// SplitMix64: a small, fixed, seedable generator (the results must not depend on a crate's
/// version).
pub(crate) struct Rng(u64);

impl Rng {
    pub(crate) fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    pub(crate) fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (`n > 0`).
    pub(crate) fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    pub(crate) fn chance(&mut self, p: f64) -> bool {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64 <= p
    }

    pub(crate) fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

/// What a base input is given to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Use {
    /// `famsim run`: a scenario of a built-in kind or a `kind = "system"` file.
    Run,
    /// `famsim muscle`: a parameter file.
    Muscle,
    /// `famsim sweep`: a sweep spec, its scenario written beside it.
    Sweep,
    /// `famsim optimize`: an optimisation spec, its scenario written beside it.
    Optimize,
    /// `famsim fit`: a measurement CSV, the tree the `--params` file.
    Fit,
    /// `famsim system`: a scenario of a built-in kind exported as a system file.
    System,
}

/// One unmutated input.
#[derive(Debug, Clone)]
pub(crate) struct Base {
    pub(crate) name: String,
    pub(crate) tree: Value,
    pub(crate) use_: Use,
    /// For a sweep or an optimisation: its scenario (capped, includes absolute).
    pub(crate) scenario: Option<Value>,
    /// For a fit: the measurement table.
    pub(crate) csv: Option<String>,
}

impl Base {
    fn new(name: &str, tree: Value, use_: Use) -> Base {
        Base {
            name: name.to_owned(),
            tree,
            use_,
            scenario: None,
            csv: None,
        }
    }
}

/// The text of `file` as a JSON tree (TOML or JSON by extension).
fn read_tree(file: &Path) -> Value {
    let text = std::fs::read_to_string(file).unwrap();
    if file.extension().is_some_and(|e| e == "toml") {
        let value: toml::Value = toml::from_str(&text).unwrap();
        serde_json::to_value(value).unwrap()
    } else {
        serde_json::from_str(&text).unwrap()
    }
}

/// Rewrites every `{include = "rel"}` in `tree` to an absolute path (relative to `dir`).
fn absolute_includes(tree: &mut Value, dir: &Path) {
    match tree {
        Value::Object(map) => {
            if let Some(Value::String(target)) = map.get_mut("include") {
                *target = dir.join(target.as_str()).to_string_lossy().into_owned();
            }
            for child in map.values_mut() {
                absolute_includes(child, dir);
            }
        }
        Value::Array(items) => items.iter_mut().for_each(|i| absolute_includes(i, dir)),
        _ => {}
    }
}

/// The value an absolute include `file#a.b` of a committed parameter file stands for (its
/// `params`, then the fragment), its own includes made absolute; `None` for any other target
/// (never a device an earlier mutation put there).
fn resolve_include(target: &str) -> Option<Value> {
    let (file, fragment) = target.split_once('#').unwrap_or((target, ""));
    if !Path::new(file).starts_with(root().join("data")) {
        return None;
    }
    let text = std::fs::read_to_string(file).ok()?;
    let mut value: Value = serde_json::from_str(&text).ok()?;
    if let Some(p) = value.get_mut("params") {
        value = p.take();
    }
    for seg in fragment.split('.').filter(|s| !s.is_empty()) {
        value = value.get_mut(seg)?.take();
    }
    absolute_includes(&mut value, Path::new(file).parent()?);
    Some(value)
}

/// The cap of a robot's climb: one step takes 1.7 s (5 kg at 500 kPa) to 3.1 s (1 kg at
/// 689 kPa) of the example robots, 10 to 30 ms of wall time.
const ROBOT_MAX_S: f64 = 5.0;

/// Caps the simulated time of a scenario or system tree so that a case that runs is quick
/// (a robot's gait given as an include is inlined first, to cap it).
fn cap(tree: &mut Value) {
    let Some(map) = tree.as_object_mut() else {
        return;
    };
    let run = map.entry("run").or_insert_with(|| json!({}));
    if let Some(run) = run.as_object_mut() {
        if run.contains_key("t_end_s") {
            run.insert("t_end_s".into(), json!(0.01));
        }
        run.insert("sample_interval_s".into(), json!(0.002));
    }
    if let Some(gait) = tree.pointer_mut("/setup/gait") {
        if let Some(inlined) = gait
            .get("include")
            .and_then(Value::as_str)
            .and_then(resolve_include)
        {
            *gait = inlined;
        }
        if let Some(gait) = gait.as_object_mut() {
            gait.insert("steps".into(), json!(1));
            gait.insert("max_duration_s".into(), json!(ROBOT_MAX_S));
        }
    }
}

/// Caps the budget of an optimisation spec: a start grid of at most two points a variable,
/// at most four local evaluations.
fn cap_search(spec: &mut Value) {
    let search = spec
        .as_object_mut()
        .unwrap()
        .entry("search")
        .or_insert_with(|| json!({}));
    let grid = search
        .get("start_grid")
        .and_then(Value::as_u64)
        .unwrap_or(0);
    search["start_grid"] = json!(grid.min(2));
    search["max_evaluations"] = json!(4);
}

/// The scenario a spec in `dir` names (read, includes absolute, capped); the spec is made to
/// name `scenario.toml`, where each case writes it.
fn companion_scenario(spec: &mut Value, dir: &Path) -> Value {
    let file = dir.join(spec["scenario"].as_str().unwrap());
    let mut scenario = read_tree(&file);
    absolute_includes(&mut scenario, file.parent().unwrap());
    cap(&mut scenario);
    spec["scenario"] = json!("scenario.toml");
    scenario
}

/// The files of `dir` with extension `ext` (any when empty), sorted.
fn files_in(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && (ext.is_empty() || p.extension().is_some_and(|e| e == ext)))
        .collect();
    files.sort();
    files
}

fn file_name(file: &Path) -> String {
    file.file_name().unwrap().to_string_lossy().into_owned()
}

/// Every base input of `data/`: the example scenarios (run, and exported with `famsim
/// system`), the system files, the sweep specs (axes cut to two values) and optimisation specs
/// (budget capped), each with its scenario, the parameter files (as `muscle` input) and the
/// measurement tables (as `fit` input, with each muscle parameter file as `--params`).
pub(crate) fn bases() -> Vec<Base> {
    let mut bases = Vec::new();
    let scenarios = root().join("data/scenarios");
    for file in files_in(&scenarios, "") {
        let name = file_name(&file);
        let mut tree = read_tree(&file);
        if name.starts_with("sweep_") {
            let scenario = companion_scenario(&mut tree, &scenarios);
            for axis in tree["grid"].as_array_mut().unwrap() {
                if let Some(values) = axis.get_mut("values").and_then(Value::as_array_mut) {
                    values.truncate(2);
                }
                if axis.get("n").is_some() {
                    axis["n"] = json!(2);
                }
            }
            bases.push(Base {
                scenario: Some(scenario),
                ..Base::new(&name, tree, Use::Sweep)
            });
        } else {
            absolute_includes(&mut tree, &scenarios);
            cap(&mut tree);
            bases.push(Base::new(&name, tree.clone(), Use::Run));
            bases.push(Base::new(&name, tree, Use::System));
        }
    }
    let systems = scenarios.join("systems");
    for file in files_in(&systems, "toml") {
        let mut tree = read_tree(&file);
        absolute_includes(&mut tree, &systems);
        cap(&mut tree);
        bases.push(Base::new(&file_name(&file), tree, Use::Run));
    }
    let optimize = scenarios.join("optimize");
    for file in files_in(&optimize, "toml") {
        let mut tree = read_tree(&file);
        let scenario = companion_scenario(&mut tree, &optimize);
        cap_search(&mut tree);
        bases.push(Base {
            scenario: Some(scenario),
            ..Base::new(&file_name(&file), tree, Use::Optimize)
        });
    }
    let params = root().join("data/params");
    for file in files_in(&params, "") {
        let mut tree = read_tree(&file);
        absolute_includes(&mut tree, &params);
        bases.push(Base::new(&file_name(&file), tree, Use::Muscle));
    }
    // Every muscle parameter file as the `--params` of every table.
    let muscles: Vec<PathBuf> = files_in(&params, "json")
        .into_iter()
        .filter(|f| file_name(f).contains("_fam"))
        .collect();
    for file in files_in(&root().join("data/measurements"), "csv") {
        let csv = std::fs::read_to_string(&file).unwrap();
        for muscle in &muscles {
            bases.push(Base {
                csv: Some(csv.clone()),
                ..Base::new(
                    &format!("{} --params {}", file_name(&file), file_name(muscle)),
                    read_tree(muscle),
                    Use::Fit,
                )
            });
        }
    }
    bases
}

/// Every path (JSON pointer) of `tree`, the root included.
fn pointers(tree: &Value, at: &str, out: &mut Vec<String>) {
    out.push(at.to_owned());
    match tree {
        Value::Object(map) => {
            for (k, v) in map {
                pointers(
                    v,
                    &format!("{at}/{}", k.replace('~', "~0").replace('/', "~1")),
                    out,
                );
            }
        }
        Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                pointers(v, &format!("{at}/{i}"), out);
            }
        }
        _ => {}
    }
}

/// Special numbers written into the text after serialization (JSON cannot hold them).
const NAN_MARK: &str = "__famsim_fuzz_nan__";
const INF_MARK: &str = "__famsim_fuzz_inf__";
const NEG_INF_MARK: &str = "__famsim_fuzz_neg_inf__";

/// A replacement for a value: extreme, non-finite, of the wrong type.
fn strange_value(rng: &mut Rng, old: &Value, case_dir: &Path) -> Value {
    let x = old.as_f64().unwrap_or(1.0);
    let choices = [
        json!(NAN_MARK),
        json!(INF_MARK),
        json!(NEG_INF_MARK),
        json!(0.0),
        json!(0),
        json!(-x),
        json!(x * 1e6),
        json!(x * 1e-6),
        json!(1e300),
        json!(-1e300),
        json!(1e-300),
        json!(5e-324),
        json!(f64::MAX),
        json!(i64::MAX),
        json!(-1),
        json!(9_007_199_254_740_993_u64),
        json!(x + 0.5),
        json!("text"),
        json!(""),
        json!(true),
        json!(null),
        json!([]),
        json!([x, x]),
        json!({}),
        json!({"unknown_field": 1.0}),
        json!({"include": "/dev/zero"}),
        json!({"include": "/dev/urandom"}),
        json!({"include": "/nonexistent/file.json"}),
        json!({"include": case_dir.join("input.toml").to_string_lossy()}),
        json!({"include": case_dir.join("input.json").to_string_lossy()}),
        json!({"include": case_dir.join("params_array.json").to_string_lossy()}),
        json!({"include": format!("{}#no.such.path", case_dir.join("params_array.json").to_string_lossy())}),
        json!({"include": 5}),
        json!({"include": "x.json", "other": 1}),
        json!("k".repeat(100_000)),
    ];
    rng.pick(&choices).clone()
}

/// Applies one structural mutation to `tree`; returns its name.
fn mutate_tree(rng: &mut Rng, tree: &mut Value, case_dir: &Path) -> &'static str {
    let mut all = Vec::new();
    pointers(tree, "", &mut all);
    let at = rng.pick(&all).clone();
    match rng.below(6) {
        0 | 1 => {
            let old = tree.pointer(&at).cloned().unwrap_or(Value::Null);
            let new = strange_value(rng, &old, case_dir);
            if let Some(slot) = tree.pointer_mut(&at) {
                *slot = new;
            }
            "replace a value"
        }
        2 => {
            // Remove a field or an array item.
            if let Some((parent, key)) = at.rsplit_once('/')
                && let Some(node) = tree.pointer_mut(parent)
            {
                let key = key.replace("~1", "/").replace("~0", "~");
                match node {
                    Value::Object(map) => {
                        map.remove(&key);
                    }
                    Value::Array(items) => {
                        if let Ok(i) = key.parse::<usize>()
                            && i < items.len()
                        {
                            items.remove(i);
                        }
                    }
                    _ => {}
                }
            }
            "remove a field"
        }
        3 => {
            if let Some(Value::Object(map)) = tree.pointer_mut(&at) {
                let key = rng.pick(&["unknown_field", "t_end_ms", "include", "params", "kind"]);
                map.insert((*key).to_owned(), json!(1.0));
            }
            "add a field"
        }
        4 => {
            if let Some((parent, key)) = at.rsplit_once('/')
                && let Some(Value::Object(map)) = tree.pointer_mut(parent)
            {
                let key = key.replace("~1", "/").replace("~0", "~");
                if let Some(v) = map.remove(&key) {
                    map.insert(format!("{key}x"), v);
                }
            }
            "rename a field"
        }
        _ => {
            // Inline an include (so that the next mutations reach the included values).
            let includes: Vec<&String> = all
                .iter()
                .filter(|p| tree.pointer(p).is_some_and(|n| n.get("include").is_some()))
                .collect();
            let at = match includes.as_slice() {
                [] => at,
                some => (*rng.pick(some)).clone(),
            };
            let inlined = tree
                .pointer(&at)
                .and_then(|node| node.get("include"))
                .and_then(Value::as_str)
                .and_then(resolve_include);
            match (inlined, tree.pointer_mut(&at)) {
                (Some(value), Some(slot)) => {
                    *slot = value;
                    "inline an include"
                }
                _ => "no change",
            }
        }
    }
}

/// `tree` as TOML or JSON text, the special-number marks written in.
fn serialize(rng: &mut Rng, tree: &Value) -> (String, &'static str) {
    let toml_text = if rng.chance(0.5) {
        toml::to_string(tree).ok()
    } else {
        None
    };
    let (text, ext) = match toml_text {
        Some(text) => (
            text.replace(&format!("\"{NAN_MARK}\""), "nan")
                .replace(&format!("\"{INF_MARK}\""), "inf")
                .replace(&format!("\"{NEG_INF_MARK}\""), "-inf"),
            "toml",
        ),
        None => (
            serde_json::to_string_pretty(tree)
                .unwrap()
                .replace(&format!("\"{NAN_MARK}\""), "NaN")
                .replace(&format!("\"{INF_MARK}\""), "1e999")
                .replace(&format!("\"{NEG_INF_MARK}\""), "-1e999"),
            "json",
        ),
    };
    (text, ext)
}

/// A text mutation: truncation, a repeated key, a stray byte.
fn mutate_text(rng: &mut Rng, text: &mut String, ext: &str) -> &'static str {
    match rng.below(3) {
        0 => {
            let mut at = rng.below(text.len().max(1));
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            text.truncate(at);
            "truncate"
        }
        1 => {
            if ext == "json" {
                *text = text.replacen('{', "{\"voltage_v\": 1.0, \"voltage_v\": 2.0,", 1);
            } else {
                text.insert_str(0, "voltage_v = 1.0\nvoltage_v = 2.0\n");
            }
            "repeat a key"
        }
        _ => {
            let at = rng.below(text.len().max(1));
            let mut bytes = std::mem::take(text).into_bytes();
            if at < bytes.len() {
                bytes[at] = *rng.pick(b"{}[]=\",#\n\\0");
            }
            *text = String::from_utf8_lossy(&bytes).into_owned();
            "flip a byte"
        }
    }
}

/// What was wrong with a case.
#[derive(Debug)]
pub(crate) struct Failure {
    pub(crate) case: usize,
    pub(crate) what: String,
    pub(crate) args: Vec<String>,
    pub(crate) input: String,
}

/// Tallies of a run.
#[derive(Debug, Default)]
pub(crate) struct Tally {
    pub(crate) cases: usize,
    pub(crate) by_code: std::collections::BTreeMap<i32, usize>,
    pub(crate) by_mutation: std::collections::BTreeMap<&'static str, usize>,
    pub(crate) failures: Vec<Failure>,
    pub(crate) hangs: usize,
    pub(crate) panics: usize,
    pub(crate) nonsense: usize,
    pub(crate) slowest: Duration,
    /// By command (`run`, `fit`, ...).
    pub(crate) by_command: std::collections::BTreeMap<String, CommandTally>,
}

/// The cases of one command.
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct CommandTally {
    pub(crate) cases: usize,
    /// Those that exited 0.
    pub(crate) successes: usize,
    /// Their total time.
    pub(crate) time: Duration,
}

/// Runs `famsim args` in `cwd` with a timeout; `None` on a hang.
fn run_case(cwd: &Path, args: &[String]) -> Option<(Option<i32>, String, Duration)> {
    let start = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_famsim"))
        .args(args)
        .current_dir(cwd)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut text = String::new();
        let _ = std::io::Read::read_to_string(&mut stderr, &mut text);
        text
    });
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let text = reader.join().unwrap();
            return Some((status.code(), text, start.elapsed()));
        }
        if start.elapsed() > CASE_TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// Whether every output file of `out` (a folder, or one file) holds only finite numbers: the
/// first bad one if not.
fn nonsense_in(out: &Path) -> Option<String> {
    let files = if out.is_file() {
        vec![(out.to_path_buf(), std::fs::read(out).unwrap())]
    } else {
        snapshot(out)
    };
    for (file, bytes) in files {
        let text = String::from_utf8_lossy(&bytes);
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        if name.ends_with(".csv") {
            // A sweep's or an optimisation history's empty cell is a metric the run does not
            // define (issue 18: a climb that stopped short has no efficiency); any other cell
            // is a finite number.
            let empty_allowed = name == "sweep.csv" || name == "history.csv";
            for line in text.lines().skip(1) {
                if line.split(',').any(|c| {
                    !(c.parse::<f64>().is_ok_and(f64::is_finite) || (empty_allowed && c.is_empty()))
                }) {
                    return Some(format!("{name}: row `{line}`"));
                }
            }
        } else if [".txt", ".json", ".toml"].iter().any(|e| name.ends_with(e)) {
            let bad = text
                .split(|c: char| !(c.is_ascii_alphanumeric() || c == '.' || c == '-' || c == '+'))
                .find(|w| {
                    matches!(
                        w.to_ascii_lowercase().trim_start_matches(['-', '+']),
                        "nan" | "inf" | "infinity"
                    )
                });
            if let Some(word) = bad {
                return Some(format!("{name}: `{word}`"));
            }
        }
    }
    None
}

/// Shards of the supply displacement sweep (capped), made once, and their merge.
pub(crate) struct Shards {
    pub(crate) dirs: Vec<PathBuf>,
    pub(crate) merged_csv: Vec<u8>,
}

/// Makes the reference shards in `dir` (2 shards of the capped supply sweep).
pub(crate) fn make_shards(dir: &Path, bases: &[Base]) -> Shards {
    let base = bases
        .iter()
        .find(|b| b.name == "sweep_supply_displacement.toml")
        .unwrap();
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(
        dir.join("scenario.toml"),
        toml::to_string(base.scenario.as_ref().unwrap()).unwrap(),
    )
    .unwrap();
    let spec = dir.join("spec.toml");
    std::fs::write(&spec, toml::to_string(&base.tree).unwrap()).unwrap();
    let mut dirs = Vec::new();
    for k in 1..=2 {
        let out = dir.join(format!("shard{k}"));
        let args: Vec<String> = vec![
            "sweep".into(),
            spec.to_string_lossy().into(),
            "--shard".into(),
            format!("{k}/2"),
            "--out".into(),
            out.to_string_lossy().into(),
        ];
        let (code, err, _) = run_case(dir, &args).unwrap();
        assert_eq!(code, Some(0), "{err}");
        dirs.push(out);
    }
    let merged = dir.join("merged");
    let mut args: Vec<String> = vec![
        "merge".into(),
        "--out".into(),
        merged.to_string_lossy().into(),
    ];
    args.extend(dirs.iter().map(|d| d.to_string_lossy().into_owned()));
    let (code, err, _) = run_case(dir, &args).unwrap();
    assert_eq!(code, Some(0), "{err}");
    Shards {
        dirs,
        merged_csv: std::fs::read(merged.join("sweep.csv")).unwrap(),
    }
}

/// A case: its arguments, the input text (for the report), for a merge the table it must
/// write if it succeeds, and its `--out` (a folder, or the file `famsim system` writes).
pub(crate) struct Case {
    pub(crate) args: Vec<String>,
    pub(crate) input: String,
    pub(crate) merged: Option<Vec<u8>>,
    pub(crate) out: PathBuf,
}

/// Builds one case in the fresh folder `case_dir`: the input files and the arguments.
fn build_case(
    rng: &mut Rng,
    bases: &[Base],
    shards: &Shards,
    case_dir: &Path,
    tally: &mut Tally,
) -> Case {
    let out = case_dir.join("out");
    std::fs::write(
        case_dir.join("params_array.json"),
        r#"{"source": "fuzz", "params": [1, 2]}"#,
    )
    .unwrap();
    // One case in ten misuses shards and merge.
    if rng.chance(0.1) {
        return merge_case(rng, shards, case_dir, out, tally);
    }
    let base = rng.pick(bases);
    let mut tree = base.tree.clone();
    let mut scenario = base.scenario.clone();
    let mut csv = base.csv.clone();
    let n = 1 + rng.below(3);
    for _ in 0..n {
        // A fit's table takes half the mutations; a spec's scenario one in three.
        if let Some(csv) = csv.as_mut().filter(|_| rng.chance(0.5)) {
            let what = mutate_csv(rng, csv);
            *tally.by_mutation.entry(what).or_default() += 1;
            continue;
        }
        let target = match scenario.as_mut() {
            Some(s) if rng.chance(0.33) => s,
            _ => &mut tree,
        };
        let what = mutate_tree(rng, target, case_dir);
        *tally.by_mutation.entry(what).or_default() += 1;
    }
    let (mut text, ext) = serialize(rng, &tree);
    if rng.chance(0.15) {
        let what = mutate_text(rng, &mut text, ext);
        *tally.by_mutation.entry(what).or_default() += 1;
    }
    let input = case_dir.join(format!("input.{ext}"));
    std::fs::write(&input, &text).unwrap();
    if let Some(s) = &scenario {
        // The spec names scenario.toml; a tree TOML cannot hold (a null) is written as JSON
        // there, a malformed file, a case of its own.
        let text = toml::to_string(s)
            .unwrap_or_else(|_| serde_json::to_string(s).unwrap())
            .replace(&format!("\"{NAN_MARK}\""), "nan")
            .replace(&format!("\"{INF_MARK}\""), "inf")
            .replace(&format!("\"{NEG_INF_MARK}\""), "-inf");
        std::fs::write(case_dir.join("scenario.toml"), text).unwrap();
    }
    let input = input.to_string_lossy().into_owned();
    let command = match base.use_ {
        Use::Run => "run",
        Use::Muscle => "muscle",
        Use::Sweep => "sweep",
        Use::Optimize => "optimize",
        Use::Fit => "fit",
        Use::System => "system",
    };
    let mut args: Vec<String> = vec![command.into()];
    let mut out = out;
    match base.use_ {
        Use::Run | Use::Sweep | Use::Optimize => args.push(input),
        Use::Muscle => {
            args.push(input);
            if rng.chance(0.3) {
                let p = rng.pick(&[
                    "-5", "0", "1e300", "nan", "inf", "200,400", "689", "1e-300", "x", "",
                ]);
                args.extend(["--pressure-kpa".into(), (*p).into()]);
            }
        }
        Use::Fit => {
            let data = case_dir.join("data.csv");
            let csv = csv.unwrap();
            std::fs::write(&data, &csv).unwrap();
            text = format!("{csv}\n--params:\n{text}");
            // Half the time a list the base's force law takes, else any.
            let valid: &[&str] = match base.tree.pointer("/params/force_law/kind") {
                Some(Value::String(law)) if law == "corrected" => {
                    &["gamma_f,k_eps", "gamma_f", "k_eps"]
                }
                Some(Value::String(law)) if law == "elastic_bladder" => {
                    &["prestrain", "modulus", "thickness", "modulus,prestrain"]
                }
                _ => &[],
            };
            let fit = if !valid.is_empty() && rng.chance(0.5) {
                rng.pick(valid)
            } else {
                rng.pick(&[
                    "gamma_f,k_eps",
                    "modulus,thickness",
                    "modulus,prestrain,gamma_f",
                    "f_s,f_k",
                    "f_s,f_k,x_dot_s",
                    "gamma_f,gamma_f",
                    "gamma_f,",
                    "",
                    "x",
                    "initial_braid_angle_rad",
                ])
            };
            args.extend([
                data.to_string_lossy().into_owned(),
                "--params".into(),
                input,
                "--fit".into(),
                (*fit).into(),
            ]);
            if rng.chance(0.2) {
                let s = rng.pick(&["fibre_crossing", "lateral", "x"]);
                args.extend(["--contact-surface".into(), (*s).into()]);
            }
        }
        Use::System => {
            args.push(input);
            // A new TOML or JSON file, or (one in ten) a name famsim refuses.
            out = case_dir.join(rng.pick(&["out.toml", "out.toml", "out.json", "out.txt", "out"]));
        }
    }
    if base.use_ == Use::Sweep && rng.chance(0.3) {
        args.push("--shard".into());
        args.push(shard_text(rng));
    }
    args.push("--out".into());
    args.push(out.to_string_lossy().into_owned());
    Case {
        args,
        input: text,
        merged: None,
        out,
    }
}

/// A mutation of a measurement table: rows dropped, cut or repeated; a cell made non-numeric,
/// non-finite or extreme; a header renamed or its unit changed; a column duplicated or a rate
/// column added; or a text mutation. Returns its name.
fn mutate_csv(rng: &mut Rng, text: &mut String) -> &'static str {
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let Some(header) = lines.iter().position(|l| !l.starts_with('#')) else {
        return mutate_text(rng, text, "csv");
    };
    let rows = header + 1..lines.len();
    let cells = lines[header].split(',').count();
    let row = if rows.is_empty() {
        header
    } else {
        rows.start + rng.below(rows.len())
    };
    // `f` applied to column `col` of the header and every row.
    let each_line = |lines: &mut Vec<String>, f: &dyn Fn(usize, &mut Vec<String>)| {
        for (i, line) in lines.iter_mut().enumerate().skip(header) {
            let mut items: Vec<String> = line.split(',').map(str::to_owned).collect();
            f(i - header, &mut items);
            *line = items.join(",");
        }
    };
    let col = rng.below(cells);
    let what = match rng.below(9) {
        0 => {
            lines.truncate(rows.start + rng.below(6));
            "csv: drop rows"
        }
        1 => {
            let line = &mut lines[row];
            line.truncate(rng.below(line.len().max(1)));
            "csv: cut a row"
        }
        2 | 3 => {
            let cell = *rng.pick(&[
                "x", "", "NaN", "nan", "inf", "-inf", "1e999", "1e300", "-1e300", "5e-324", "0",
                "-0", "-1", "1e20", "0x10", "1e", "--1", "\"1\"", "1,2", " ",
            ]);
            let mut items: Vec<&str> = lines[row].split(',').collect();
            let at = rng.below(items.len());
            items[at] = cell;
            lines[row] = items.join(",");
            "csv: replace a cell"
        }
        4 => {
            let name = *rng.pick(&[
                "pressure",
                "pressure_bar",
                "pressure_kpa",
                "force",
                "force_kn",
                "strain",
                "length_mm",
                "contraction_mm",
                "contraction_rate_m_per_s",
                "volume_ml",
                "unknown",
                "",
            ]);
            let mut items: Vec<&str> = lines[header].split(',').collect();
            items[col] = name;
            lines[header] = items.join(",");
            "csv: rename a header"
        }
        5 => {
            each_line(&mut lines, &|_, items| {
                if let Some(c) = items.get(col).cloned() {
                    items.push(c);
                }
            });
            "csv: duplicate a column"
        }
        6 => {
            let rate = *rng.pick(&["0.01", "-0.01", "0", "1e6"]);
            each_line(&mut lines, &|i, items| {
                items.push(if i == 0 {
                    "contraction_rate_m_per_s".to_owned()
                } else {
                    format!("{rate}{}", i % 3)
                });
            });
            "csv: add a rate column"
        }
        7 => {
            let copy = lines[row].clone();
            if rng.chance(0.5) {
                lines.splice(rows.clone(), std::iter::repeat_n(copy, rows.len()));
            } else {
                lines.extend(std::iter::repeat_n(copy, 1 + rng.below(100)));
            }
            "csv: repeat a row"
        }
        _ => return mutate_text(rng, text, "csv"),
    };
    *text = lines.join("\n");
    text.push('\n');
    what
}

fn shard_text(rng: &mut Rng) -> String {
    let parts = [
        "0",
        "1",
        "2",
        "3",
        "7",
        "18446744073709551615",
        "99999999999999999999",
        "-1",
        "x",
        "",
    ];
    format!("{}/{}", rng.pick(&parts), rng.pick(&parts))
}

/// A merge of copies of the reference shards, some mutated, some missing or repeated.
fn merge_case(
    rng: &mut Rng,
    shards: &Shards,
    case_dir: &Path,
    out: PathBuf,
    tally: &mut Tally,
) -> Case {
    let mut args: Vec<String> = vec![
        "merge".into(),
        "--out".into(),
        out.to_string_lossy().into_owned(),
    ];
    let n = rng.below(4);
    let mut described = String::new();
    let mut table_edited = false;
    let mut given = Vec::new();
    for i in 0..n.max(1) {
        let from = rng.pick(&shards.dirs);
        let to = case_dir.join(format!("shard{i}"));
        std::fs::create_dir_all(&to).unwrap();
        for f in ["sweep.csv", "sweep.json", ".famsim-output"] {
            std::fs::copy(from.join(f), to.join(f)).unwrap();
        }
        if rng.chance(0.6) {
            let meta = to.join("sweep.json");
            let mut tree: Value =
                serde_json::from_str(&std::fs::read_to_string(&meta).unwrap()).unwrap();
            let what = mutate_tree(rng, &mut tree, case_dir);
            *tally.by_mutation.entry(what).or_default() += 1;
            let (mut text, _) = serialize(rng, &tree);
            // sweep.json is JSON; a TOML rendering is malformed JSON, a case of its own.
            if rng.chance(0.2) {
                let what = mutate_text(rng, &mut text, "json");
                *tally.by_mutation.entry(what).or_default() += 1;
            }
            std::fs::write(&meta, &text).unwrap();
            described.push_str(&text);
        }
        if rng.chance(0.2) {
            let csv = to.join("sweep.csv");
            let mut text = std::fs::read_to_string(&csv).unwrap();
            let what = mutate_text(rng, &mut text, "csv");
            *tally.by_mutation.entry(what).or_default() += 1;
            std::fs::write(&csv, text).unwrap();
            table_edited = true;
        }
        args.push(to.to_string_lossy().into_owned());
        given.push(to);
    }
    *tally.by_mutation.entry("merge").or_default() += 1;
    // Untouched tables merge into the reference; an edited one that is still a valid table
    // (a metric cell made another number: the shard's metadata has no digest of its table)
    // merges into exactly the rows given.
    let merged = if table_edited {
        rows_in_point_order(&given)
    } else {
        shards.merged_csv.clone()
    };
    Case {
        args,
        input: described,
        merged: Some(merged),
        out,
    }
}

/// The header of the first shard's `sweep.csv` and every shard's rows, ordered by point;
/// nothing (which no merge writes) if a table was cut short, without a line end at its end,
/// maybe inside its last number: such a shard must not merge.
fn rows_in_point_order(dirs: &[PathBuf]) -> Vec<u8> {
    let tables: Vec<String> = dirs
        .iter()
        .map(|d| std::fs::read_to_string(d.join("sweep.csv")).unwrap_or_default())
        .collect();
    if tables.iter().any(|t| !t.ends_with('\n')) {
        return Vec::new();
    }
    let header = tables[0].lines().next().unwrap_or_default();
    let mut rows: Vec<&str> = tables.iter().flat_map(|t| t.lines().skip(1)).collect();
    let point = |row: &str| row.split(',').next().and_then(|c| c.parse::<f64>().ok());
    rows.sort_by(|a, b| {
        point(a)
            .partial_cmp(&point(b))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let mut text = format!("{header}\n");
    for row in rows {
        text.push_str(row);
        text.push('\n');
    }
    text.into_bytes()
}

/// Runs `cases` cases from `seed` in `dir` on `threads` threads and returns the tally.
pub(crate) fn fuzz(seed: u64, cases: usize, dir: &Path, threads: usize) -> Tally {
    let bases = bases();
    let shards = make_shards(&dir.join("reference"), &bases);
    let next = std::sync::atomic::AtomicUsize::new(0);
    let tallies: Vec<Tally> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                scope.spawn(|| {
                    let mut tally = Tally::default();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        if i >= cases {
                            break;
                        }
                        one_case(seed, i, &bases, &shards, dir, &mut tally);
                    }
                    tally
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let mut total = Tally::default();
    for t in tallies {
        total.cases += t.cases;
        total.hangs += t.hangs;
        total.panics += t.panics;
        total.nonsense += t.nonsense;
        total.slowest = total.slowest.max(t.slowest);
        for (k, v) in t.by_code {
            *total.by_code.entry(k).or_default() += v;
        }
        for (k, v) in t.by_mutation {
            *total.by_mutation.entry(k).or_default() += v;
        }
        for (k, v) in t.by_command {
            let entry = total.by_command.entry(k).or_default();
            entry.cases += v.cases;
            entry.successes += v.successes;
            entry.time += v.time;
        }
        total.failures.extend(t.failures);
    }
    total.failures.sort_by_key(|f| f.case);
    total
}

fn one_case(seed: u64, i: usize, bases: &[Base], shards: &Shards, dir: &Path, tally: &mut Tally) {
    let mut rng = Rng::new(seed ^ (i as u64).wrapping_mul(0x2545_f491_4f6c_dd1d));
    let case_dir = dir.join(format!("case{i}"));
    let _ = std::fs::remove_dir_all(&case_dir);
    std::fs::create_dir_all(&case_dir).unwrap();
    let Case {
        args,
        input,
        merged,
        out,
    } = build_case(&mut rng, bases, shards, &case_dir, tally);
    let before = snapshot(&case_dir);
    tally.cases += 1;
    let fail = |tally: &mut Tally, what: String| {
        tally.failures.push(Failure {
            case: i,
            what,
            args: args.clone(),
            input: input.chars().take(400).collect(),
        });
    };
    let Some((code, stderr, elapsed)) = run_case(&case_dir, &args) else {
        tally.hangs += 1;
        fail(tally, format!("no exit within {CASE_TIMEOUT:?}"));
        return;
    };
    tally.slowest = tally.slowest.max(elapsed);
    let by_command = tally.by_command.entry(args[0].clone()).or_default();
    by_command.cases += 1;
    by_command.successes += usize::from(code == Some(0));
    by_command.time += elapsed;
    *tally.by_code.entry(code.unwrap_or(-1)).or_default() += 1;
    match code {
        Some(0 | 2 | 3) => {}
        Some(101) | None => {
            tally.panics += 1;
            fail(tally, format!("panic or signal ({code:?}): {stderr}"));
        }
        Some(c) => fail(tally, format!("undocumented exit code {c}: {stderr}")),
    }
    let mut after = snapshot(&case_dir);
    after.retain(|(p, _)| !p.starts_with(&out));
    if after != before {
        fail(tally, "files outside --out changed".to_owned());
    }
    if code == Some(0) {
        if let Some(why) = nonsense_in(&out) {
            tally.nonsense += 1;
            fail(tally, format!("non-finite output: {why}"));
        }
        if merged.is_some() && std::fs::read(out.join("sweep.csv")).ok() != merged {
            tally.nonsense += 1;
            fail(
                tally,
                "a merge succeeded with another table than the shards' rows".to_owned(),
            );
        }
    } else {
        if out.exists() {
            fail(tally, "an output was written on error".to_owned());
        }
        let lines = stderr.trim().lines().count();
        if !(stderr.starts_with("error: ") && lines == 1 && stderr.len() < 3000) {
            fail(
                tally,
                format!(
                    "not one short error line: {}",
                    stderr.chars().take(500).collect::<String>()
                ),
            );
        }
    }
    if tally.failures.last().is_none_or(|f| f.case != i) {
        let _ = std::fs::remove_dir_all(&case_dir);
    }
}
