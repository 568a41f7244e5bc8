//! Project automation for famsim: `cargo xtask figures` and `cargo xtask tidy`.
//!
//! `cargo xtask` is an alias (`.cargo/config.toml`) for `cargo run --release --package xtask --`,
//! so these commands need nothing but the Rust toolchain.
//!
//! - `cargo xtask figures [--only ID]... [--quick] [--check]` regenerates the dissertation's
//!   figures as data: `data/figures/<id>/<table>.csv`, an SVG plot next to each CSV, and
//!   `data/figures/manifest.json`. See [`figures`] for the output contract and for what
//!   `--only`, `--quick` and `--check` do, and `docs/FIGURES.md` for the user-facing summary.
//! - `cargo xtask sensitivity [--only ID]...` recomputes every claim over the plausible range
//!   of every assumption ([`sensitivity`]).
//! - `cargo xtask soak [--cases N] [--seed S]` runs the energy-ledger property over random
//!   valid systems of every scenario kind ([`soak`]).
//! - `cargo xtask tidy` checks the crate layering table (style guide P2) and that every `.rs`
//!   file starts with a `//!` doc line (P12). The same checks run as `#[test]`s in
//!   `cargo test --workspace`.
//!
//! Argument parsing is std-only on purpose: every xtask build pays for its dependencies.
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

mod bench_report;
mod calibrate;
mod climb;
mod error;
mod figures;
mod fuzz;
mod sensitivity;
mod soak;
mod tidy;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

pub(crate) use error::XtaskError;

/// Usage text, printed with every usage error.
pub(crate) const USAGE: &str = "\
cargo xtask figures [--only ID]... [--quick] [--check]
    Regenerate the dissertation figures as data (CSV + SVG + manifest.json).
    --only ID   only this figure (repeatable; ID is figNN, e.g. fig08)
    --quick     cheap resolution, written to target/figures-quick/ (never to data/)
    --check     regenerate into target/figures-check/ and compare with data/figures/
cargo xtask calibrate
    Fit the leg's crank length and the braid-friction scale of the climbing robot to the
    5 kg zero-efficiency angle (36.2 deg) and the 1 kg peak-efficiency angle (32.6 deg), and
    write them into data/params/ (hoeken_leg.json, table3_fam.json) and data/calibration.json.
cargo xtask bench-report [--quick] [--no-figures] [--case NAME]...
    Compare diffsol with CVODE at matched accuracy (work-precision, in one process; builds the
    coupled-sim harness with --features cvode, which needs cmake and libclang) and time a full
    `cargo xtask figures --check`; writes data/bench/bench_report.{md,json}.
cargo xtask sensitivity [--only ASSUMPTION]... [--resume]
    For every assumed parameter and discrete reading, the change of every claim's model value
    and verdict over its plausible range, with the two Ch. II calibrated numbers held and
    re-fitted; writes data/sensitivity.json and data/figures/sensitivity.md (--only: only
    those assumptions, into target/sensitivity/; --resume: reuse the settings an interrupted
    run finished, from target/sensitivity-cache/).
cargo xtask fuzz [--cases N] [--seed S]
    Run famsim's structured mutation fuzzer (default 100000 cases, seed 2019) and report
    panics, hangs, undocumented exit codes, files touched outside --out and non-finite outputs.
cargo xtask soak [--cases N] [--seed S]
    Run N random valid systems per scenario kind (default 256; supply, robot, tracking) through
    Model::simulate and report the worst relative energy-ledger residual per kind.
cargo xtask tidy
    Check the crate layering table and the `//!` first line of every .rs file.";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: &[String]) -> Result<(), XtaskError> {
    let root = workspace_root();
    match args.split_first() {
        Some((cmd, rest)) if cmd == "figures" => {
            let cli = figures::Cli::parse(rest)?;
            figures::main(figures::ALL, &cli.into_options(&root, &target_dir(&root)))
        }
        Some((cmd, rest)) if cmd == "calibrate" => {
            if let Some(extra) = rest.first() {
                return Err(XtaskError::Usage(format!("unexpected argument `{extra}`")));
            }
            calibrate::main()
        }
        Some((cmd, rest)) if cmd == "bench-report" => {
            bench_report::main(&root, &bench_report::Cli::parse(rest)?)
        }
        Some((cmd, rest)) if cmd == "sensitivity" => {
            sensitivity::main(&root, &target_dir(&root), &sensitivity::Cli::parse(rest)?)
        }
        Some((cmd, rest)) if cmd == "fuzz" => fuzz::main(&root, rest),
        Some((cmd, rest)) if cmd == "soak" => soak::main(&soak::Cli::parse(rest)?),
        Some((cmd, rest)) if cmd == "tidy" => {
            if let Some(extra) = rest.first() {
                return Err(XtaskError::Usage(format!("unexpected argument `{extra}`")));
            }
            tidy::main(&root)
        }
        Some((cmd, _)) if cmd == "--help" || cmd == "-h" || cmd == "help" => {
            println!("{USAGE}");
            Ok(())
        }
        Some((cmd, _)) => Err(XtaskError::Usage(format!("unknown command `{cmd}`"))),
        None => Err(XtaskError::Usage("missing command".to_owned())),
    }
}

/// The workspace root (the parent of `xtask/`).
pub(crate) fn workspace_root() -> PathBuf {
    let xtask_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    xtask_dir.parent().unwrap_or(xtask_dir).to_path_buf()
}

/// Cargo's target directory: `$CARGO_TARGET_DIR` if set (relative to the root), else `target/`.
fn target_dir(root: &Path) -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(dir) if !dir.is_empty() => root.join(dir),
        _ => root.join("target"),
    }
}
