//! Helpers shared by the integration tests of the `famsim` binary: paths of the committed
//! data, scratch folders, running the binary.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The workspace root.
pub(crate) fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `data/scenarios/`.
pub(crate) fn scenarios() -> PathBuf {
    root().join("data/scenarios")
}

/// A fresh scratch directory unique to this process and `name`.
pub(crate) fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("famsim-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs the famsim binary with `args` in the workspace root.
pub(crate) fn famsim(args: &[&str]) -> Output {
    famsim_in(&root(), args)
}

/// Runs the famsim binary with `args` in the folder `cwd`.
pub(crate) fn famsim_in(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_famsim"))
        .args(args)
        .current_dir(cwd)
        .output()
        .unwrap()
}

/// `p` as a `&str`.
pub(crate) fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The standard error of `out`, as text.
pub(crate) fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The JSON file `file`.
pub(crate) fn json(file: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(file).unwrap()).unwrap()
}

/// Every file under `dir` (recursively) with its contents, sorted: a snapshot to compare.
pub(crate) fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let p = entry.unwrap().path();
            let meta = std::fs::symlink_metadata(&p).unwrap();
            if meta.is_dir() {
                files.push((p.clone(), Vec::new()));
                stack.push(p);
            } else if meta.is_file() {
                files.push((p.clone(), std::fs::read(&p).unwrap()));
            } else {
                files.push((p, b"(link or special)".to_vec()));
            }
        }
    }
    files.sort();
    files
}

/// Writes a copy of supply_continuous.toml with `edit` applied, includes made absolute.
pub(crate) fn edited_scenario(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(scenarios().join("supply_continuous.toml")).unwrap();
    let params = root().join("data/params");
    let text = text.replace("\"../params/", &format!("\"{}/", path(&params)));
    let file = dir.join(name);
    std::fs::write(&file, edit(text)).unwrap();
    file
}

/// Runs `args`, expects exit status 2 with every `needle` in the one-line message, and no
/// output directory `out`.
pub(crate) fn rejects(args: &[&str], out: &Path, needles: &[&str]) {
    let r = famsim(args);
    let message = stderr(&r);
    assert_eq!(r.status.code(), Some(2), "{args:?}: {message}");
    assert_eq!(message.trim().lines().count(), 1, "{message}");
    assert!(message.starts_with("error: "), "{message}");
    for needle in needles {
        assert!(message.contains(needle), "`{needle}` not in: {message}");
    }
    assert!(!out.exists(), "{} was written", out.display());
}

/// A committed figure CSV: header cells and rows of numbers (a status cell reads as 0 when
/// it is `defined`; the tests read only tables whose runs are all defined).
pub(crate) fn read_csv(file: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(file).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        // A status cell holds its name (`defined`, ...); it reads as 0 when defined.
        .map(|l| {
            l.split(',')
                .map(|c| {
                    if c == "defined" {
                        0.0
                    } else {
                        c.parse().unwrap()
                    }
                })
                .collect()
        })
        .collect();
    (header, rows)
}
