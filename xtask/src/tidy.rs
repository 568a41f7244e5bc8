//! `cargo xtask tidy`: the crate layering table (style guide P2) and the `//!` rule (P12).
//!
//! Both checks also run as `#[test]`s, so `cargo test --workspace` enforces them.
//!
//! Layering rule: a workspace crate may have a path dependency (of any kind: normal, dev or
//! build) on a crate of a strictly lower layer in [`LAYERS`], or on one listed in
//! [`EXCEPTIONS`]. Hence layer-1 crates never depend on each other, nothing depends on `xtask`,
//! and a crate missing from the table is an error. External (registry) dependencies are not
//! checked here. Keep this table in sync with docs/ARCHITECTURE.md.

use std::path::Path;
use std::process::Command;

use serde::Deserialize;

use crate::XtaskError;

/// Every workspace crate and its layer.
pub(crate) const LAYERS: &[(&str, u8)] = &[
    ("sim-core", 0),
    ("fam-model", 1),
    ("hydraulics", 1),
    ("dc-motor", 1),
    ("linkage-kinematics", 1),
    ("recruitment", 1),
    // The integrator knows no physics but stands on sim-core's `EvalError`; no layer-1 crate
    // uses it (coupled-sim, layer 2, is its one client).
    ("hybrid-ode", 1),
    ("coupled-sim", 2),
    // Fits a fam-model muscle to measurements; nothing of layer 2 uses it (famsim does).
    ("muscle-fit", 2),
    ("systems", 3),
    ("famsim", 4),
    // The Python bindings wrap famsim's library (`famsim::api`), so they sit above it.
    ("famsim-py", 5),
    // The FMU binary calls famsim's library (`famsim::fmu`: the spec, its variables, the model).
    ("famsim-fmu", 5),
    // The figures run the gallery's system-file examples through famsim's library
    // (`famsim::api::run`), exactly as `famsim run` does.
    ("xtask", 5),
];

/// Allowed edges that the layer rule alone would forbid: `(dependent, dependency)`.
/// An allowed exception is one line here (and one row in docs/ARCHITECTURE.md).
pub(crate) const EXCEPTIONS: &[(&str, &str)] = &[
    // A bundle is made of muscles: recruitment sums fam-model's force laws (docs/ARCHITECTURE.md).
    ("recruitment", "fam-model"),
];

/// Directories (relative to the root) whose `.rs` files must start with `//!`.
const DOC_DIRS: &[&str] = &["crates", "xtask"];

/// Runs both checks on the workspace at `root`.
///
/// # Errors
/// [`XtaskError::Tidy`] listing every problem, [`XtaskError::Metadata`] if `cargo metadata`
/// fails.
pub(crate) fn main(root: &Path) -> Result<(), XtaskError> {
    let mut problems = check_layering(&cargo_metadata(root)?)?;
    problems.extend(check_doc_lines(root)?);
    if problems.is_empty() {
        eprintln!("tidy: layering and file docs OK");
        Ok(())
    } else {
        Err(XtaskError::Tidy(problems))
    }
}

/// The output of `cargo metadata --format-version 1 --no-deps` for the workspace at `root`.
///
/// # Errors
/// [`XtaskError::Metadata`] if cargo cannot be run or fails.
pub(crate) fn cargo_metadata(root: &Path) -> Result<String, XtaskError> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let output = Command::new(cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
            "--manifest-path",
        ])
        .arg(root.join("Cargo.toml"))
        .output()
        .map_err(|e| XtaskError::Metadata(format!("cannot run cargo: {e}")))?;
    if !output.status.success() {
        return Err(XtaskError::Metadata(
            String::from_utf8_lossy(&output.stderr).into_owned(),
        ));
    }
    String::from_utf8(output.stdout).map_err(|e| XtaskError::Metadata(e.to_string()))
}

#[derive(Deserialize)]
struct Metadata {
    packages: Vec<Package>,
}

#[derive(Deserialize)]
struct Package {
    name: String,
    dependencies: Vec<Dependency>,
}

#[derive(Deserialize)]
struct Dependency {
    /// Package name of the dependency (even when renamed).
    name: String,
    /// Set for path dependencies only.
    path: Option<String>,
    /// `null` (normal), `"dev"` or `"build"`.
    kind: Option<String>,
}

fn layer_of(name: &str) -> Option<u8> {
    LAYERS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|&(_, layer)| layer)
}

/// Every layering violation in a `cargo metadata` JSON document, one line each.
///
/// # Errors
/// [`XtaskError::Metadata`] if `json` is not cargo metadata.
pub(crate) fn check_layering(json: &str) -> Result<Vec<String>, XtaskError> {
    let metadata: Metadata =
        serde_json::from_str(json).map_err(|e| XtaskError::Metadata(e.to_string()))?;
    let mut problems = Vec::new();
    for package in &metadata.packages {
        let Some(layer) = layer_of(&package.name) else {
            problems.push(format!(
                "crate `{}` is not in the layering table (xtask/src/tidy.rs LAYERS)",
                package.name
            ));
            continue;
        };
        for dep in package.dependencies.iter().filter(|d| d.path.is_some()) {
            let kind = dep.kind.as_deref().unwrap_or("normal");
            let allowed = match layer_of(&dep.name) {
                Some(dep_layer) => {
                    dep_layer < layer
                        || EXCEPTIONS.contains(&(package.name.as_str(), dep.name.as_str()))
                }
                None => false,
            };
            if !allowed {
                let dep_layer = layer_of(&dep.name).map_or("?".to_owned(), |l| l.to_string());
                problems.push(format!(
                    "`{}` (layer {layer}) must not depend on `{}` (layer {dep_layer}, {kind} \
                     dependency); see the layering table in docs/ARCHITECTURE.md",
                    package.name, dep.name
                ));
            }
        }
    }
    Ok(problems)
}

/// Every `.rs` file under [`DOC_DIRS`] whose first line does not start with `//!`.
///
/// # Errors
/// [`XtaskError::Io`] if a directory or file cannot be read.
pub(crate) fn check_doc_lines(root: &Path) -> Result<Vec<String>, XtaskError> {
    let mut files = Vec::new();
    for dir in DOC_DIRS {
        let dir = root.join(dir);
        if dir.is_dir() {
            collect_rs_files(&dir, &mut files)?;
        }
    }
    files.sort();
    let mut problems = Vec::new();
    for file in files {
        let text = std::fs::read_to_string(&file).map_err(XtaskError::io(&file))?;
        if !text.starts_with("//!") {
            let shown = file.strip_prefix(root).unwrap_or(&file);
            problems.push(format!(
                "{}: first line must be a `//!` doc comment",
                shown.display()
            ));
        }
    }
    Ok(problems)
}

fn collect_rs_files(dir: &Path, files: &mut Vec<std::path::PathBuf>) -> Result<(), XtaskError> {
    for entry in std::fs::read_dir(dir).map_err(XtaskError::io(dir))? {
        let path = entry.map_err(XtaskError::io(dir))?.path();
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if path.is_dir() {
            // Build output and hidden directories are not sources.
            if !(name.starts_with('.') || name == "target" || name.starts_with("target-")) {
                collect_rs_files(&path, files)?;
            }
        } else if name.ends_with(".rs") {
            files.push(path);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A dependency in a synthetic metadata document: name, is a path dependency, kind.
    type Dep<'a> = (&'a str, bool, Option<&'a str>);

    fn metadata(packages: &[(&str, &[Dep<'_>])]) -> String {
        let packages: Vec<serde_json::Value> = packages
            .iter()
            .map(|(name, deps)| {
                let deps: Vec<serde_json::Value> = deps
                    .iter()
                    .map(|&(dep, is_path, kind)| {
                        serde_json::json!({
                            "name": dep,
                            "path": if is_path { Some(format!("/ws/crates/{dep}")) } else { None },
                            "kind": kind,
                            "req": "*",
                        })
                    })
                    .collect();
                serde_json::json!({ "name": name, "version": "0.0.0", "dependencies": deps })
            })
            .collect();
        serde_json::json!({ "packages": packages, "version": 1 }).to_string()
    }

    #[test]
    fn layering_of_this_workspace() {
        let json = cargo_metadata(&crate::workspace_root()).unwrap();
        let problems = check_layering(&json).unwrap();
        assert!(
            problems.is_empty(),
            "layering violations:\n{}",
            problems.join("\n")
        );
    }

    #[test]
    fn allowed_edges_pass() {
        let json = metadata(&[
            ("sim-core", &[("serde", false, None)]),
            ("hybrid-ode", &[("sim-core", true, None)]),
            (
                "fam-model",
                &[("sim-core", true, None), ("sim-core", true, Some("dev"))],
            ),
            (
                "coupled-sim",
                &[("fam-model", true, None), ("hybrid-ode", true, None)],
            ),
            (
                "xtask",
                &[("coupled-sim", true, None), ("sim-core", true, None)],
            ),
        ]);
        assert_eq!(check_layering(&json).unwrap(), Vec::<String>::new());
    }

    #[test]
    fn sibling_domain_crates_are_rejected() {
        let json = metadata(&[("fam-model", &[("hydraulics", true, None)])]);
        let problems = check_layering(&json).unwrap();
        assert_eq!(problems.len(), 1);
        assert!(problems[0].contains("`fam-model` (layer 1) must not depend on `hydraulics`"));
    }

    #[test]
    fn upward_dev_dependencies_and_xtask_are_rejected() {
        let json = metadata(&[
            ("dc-motor", &[("coupled-sim", true, Some("dev"))]),
            ("coupled-sim", &[("xtask", true, None)]),
            ("sim-core", &[("hybrid-ode", true, None)]),
        ]);
        let problems = check_layering(&json).unwrap();
        assert_eq!(problems.len(), 3, "{problems:?}");
        assert!(problems[0].contains("dev dependency"));
    }

    #[test]
    fn unknown_crates_are_rejected() {
        let json = metadata(&[
            ("new-crate", &[]),
            ("fam-model", &[("mystery", true, None)]),
        ]);
        let problems = check_layering(&json).unwrap();
        assert_eq!(problems.len(), 2, "{problems:?}");
        assert!(problems[0].contains("not in the layering table"));
    }

    #[test]
    fn registry_dependencies_are_ignored() {
        let json = metadata(&[("sim-core", &[("hydraulics", false, None)])]);
        assert!(check_layering(&json).unwrap().is_empty());
    }

    #[test]
    fn every_rs_file_starts_with_a_doc_line() {
        let problems = check_doc_lines(&crate::workspace_root()).unwrap();
        assert!(
            problems.is_empty(),
            "files without `//!`:\n{}",
            problems.join("\n")
        );
    }

    #[test]
    fn doc_line_checker_finds_a_missing_doc_line() {
        let root = crate::figures::test_dir("tidy-doc-lines");
        let src = root.join("crates").join("demo").join("src");
        std::fs::create_dir_all(&src).unwrap();
        std::fs::write(src.join("lib.rs"), "//! Demo.\npub fn f() {}\n").unwrap();
        std::fs::write(src.join("bad.rs"), "// not a doc line\n").unwrap();
        std::fs::create_dir_all(root.join("crates").join("target")).unwrap();
        std::fs::write(root.join("crates").join("target").join("gen.rs"), "x").unwrap();
        let problems = check_doc_lines(&root).unwrap();
        std::fs::remove_dir_all(&root).unwrap();
        assert_eq!(problems.len(), 1, "{problems:?}");
        assert!(problems[0].contains("bad.rs"));
    }
}
