//! Project automation for famsim: `cargo xtask figures`, `calibrate`, `bench-report`,
//! `sensitivity`, `fuzz`, `soak` and `tidy` (`cargo xtask --help` lists them,
//! `cargo xtask COMMAND --help` gives each one's flags).
//!
//! `cargo xtask` is an alias (`.cargo/config.toml`) for
//! `cargo run --quiet --release --package xtask --`, so these commands need nothing but the
//! Rust toolchain.
//!
//! - `cargo xtask figures [--only ID]... [--quick] [--check]` regenerates the dissertation's
//!   figures as data: `data/figures/<id>/<table>.csv`, an SVG plot next to each CSV, and
//!   `data/figures/manifest.json`. See [`figures`] for the output contract and for what
//!   `--only`, `--quick` and `--check` do, and `docs/FIGURES.md` for the user-facing summary.
//! - `cargo xtask calibrate` refits the climbing robot's two calibrated numbers ([`calibrate`]).
//! - `cargo xtask bench-report [--quick] [--no-figures] [--case NAME]...` compares diffsol
//!   with CVODE at matched accuracy ([`bench_report`]).
//! - `cargo xtask sensitivity [--only ID]... [--resume]` recomputes every claim over the
//!   plausible range of every assumption ([`sensitivity`]).
//! - `cargo xtask fuzz [--cases N] [--seed S]` is the long run of famsim's fuzzer ([`fuzz`]).
//! - `cargo xtask soak [--cases N] [--seed S]` runs the energy-ledger property over random
//!   valid systems of every scenario kind ([`soak`]).
//! - `cargo xtask tidy` checks the crate layering table (style guide P2) and that every `.rs`
//!   file starts with a `//!` doc line (P12). The same checks run as `#[test]`s in
//!   `cargo test --workspace`.
//!
//! The command line is clap's derive: [`Cli`] lists the commands, and each command's flags are
//! a struct in its module (`figures::Cli`, ...), with its help text on the fields.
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

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

pub(crate) use error::XtaskError;

/// famsim's project automation: the dissertation figures as data, and the checks around them.
#[derive(Debug, Parser)]
#[command(name = "xtask", bin_name = "cargo xtask")]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub(crate) command: Command,
}

/// The xtask commands.
#[derive(Debug, Subcommand)]
pub(crate) enum Command {
    /// Regenerate the dissertation figures as data (CSV + SVG + manifest.json)
    ///
    /// Writes data/figures/ID/TABLE.csv, an SVG plot next to each CSV,
    /// data/figures/manifest.json, data/figures/README.md (the gallery) and
    /// data/reproduction.json. docs/FIGURES.md describes the output and the modes.
    #[command(verbatim_doc_comment)]
    Figures(figures::Cli),
    /// Fit the climbing robot's crank length and braid-friction scale (Ch. II)
    ///
    /// Fits the leg's crank length and the braid-friction scale of the climbing robot to the
    /// 5 kg zero-efficiency angle (36.2 deg) and the 1 kg peak-efficiency angle (32.6 deg),
    /// and writes them into data/params/ (hoeken_leg.json, table3_fam.json) and
    /// data/calibration.json.
    #[command(verbatim_doc_comment)]
    Calibrate,
    /// Compare diffsol with CVODE at matched accuracy, and time the figures
    ///
    /// Work-precision in one process: builds the coupled-sim harness with --features cvode,
    /// which needs cmake and libclang. Also times a full `cargo xtask figures --check`.
    /// Writes data/bench/bench_report.{md,json}.
    #[command(verbatim_doc_comment)]
    BenchReport(bench_report::Cli),
    /// Recompute every claim over the plausible range of every assumption
    ///
    /// For every assumed parameter and discrete reading, the change of every claim's model
    /// value and verdict over its plausible range, with the two Ch. II calibrated numbers held
    /// and re-fitted. Writes data/sensitivity.json and data/figures/sensitivity.md.
    #[command(verbatim_doc_comment)]
    Sensitivity(sensitivity::Cli),
    /// Run famsim's structured mutation fuzzer (the long run)
    ///
    /// Reports panics, hangs, undocumented exit codes, files touched outside --out and
    /// non-finite outputs.
    #[command(verbatim_doc_comment)]
    Fuzz(fuzz::Cli),
    /// Check the energy ledger of random valid systems of every scenario kind
    ///
    /// Runs N random valid systems per scenario kind (supply, robot, tracking, system) through
    /// Model::simulate and reports the worst relative energy-ledger residual per kind.
    #[command(verbatim_doc_comment)]
    Soak(soak::Cli),
    /// Check the crate layering table and the `//!` first line of every .rs file
    Tidy,
}

fn main() -> ExitCode {
    let mut command = Cli::command();
    // Usage errors and --help exit here, as clap does (status 2 for an error, 0 for help).
    let matches = command.get_matches_mut();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    match run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(XtaskError::Usage(message)) => {
            usage_error(&mut command, matches.subcommand_name(), message).exit()
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(command: Command) -> Result<(), XtaskError> {
    let root = workspace_root();
    match command {
        Command::Figures(cli) => {
            figures::main(figures::ALL, &cli.into_options(&root, &target_dir(&root)))
        }
        Command::Calibrate => calibrate::main(),
        Command::BenchReport(cli) => bench_report::main(&root, &cli),
        Command::Sensitivity(cli) => sensitivity::main(&root, &target_dir(&root), &cli),
        Command::Fuzz(cli) => fuzz::main(&root, &cli),
        Command::Soak(cli) => soak::main(&cli),
        Command::Tidy => tidy::main(&root),
    }
}

/// A usage error found after parsing ([`XtaskError::Usage`], such as an `--only` id that
/// names no registered figure), as clap reports its own: with the usage line of the
/// subcommand `name` (of `cargo xtask` if `None`), exiting with status 2.
fn usage_error(command: &mut clap::Command, name: Option<&str>, message: String) -> clap::Error {
    command.build();
    let kind = clap::error::ErrorKind::InvalidValue;
    match name.and_then(|name| command.find_subcommand_mut(name)) {
        Some(sub) => sub.error(kind, message),
        None => command.error(kind, message),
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

/// Parses `cargo xtask LINE` (words split at whitespace).
#[cfg(test)]
fn parse(line: &str) -> Result<Command, clap::Error> {
    Cli::try_parse_from(std::iter::once("cargo xtask").chain(line.split_whitespace()))
        .map(|cli| cli.command)
}

/// Parses `cargo xtask LINE` and returns the flags of its command as `T`, or the kind of
/// clap's error: for the tests of each command's flags.
#[cfg(test)]
pub(crate) fn parse_flags<T: FromArgMatches>(line: &str) -> Result<T, clap::error::ErrorKind> {
    let matches = Cli::command()
        .try_get_matches_from(std::iter::once("cargo xtask").chain(line.split_whitespace()))
        .map_err(|e| e.kind())?;
    let (_, flags) = matches.subcommand().expect("a command is required");
    T::from_arg_matches(flags).map_err(|e| e.kind())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::error::ErrorKind;

    #[test]
    fn the_command_line_is_well_formed() {
        Cli::command().debug_assert();
    }

    #[test]
    fn each_command_is_reached_by_its_name() {
        assert!(matches!(parse("figures"), Ok(Command::Figures(_))));
        assert!(matches!(parse("calibrate"), Ok(Command::Calibrate)));
        assert!(matches!(parse("bench-report"), Ok(Command::BenchReport(_))));
        assert!(matches!(parse("sensitivity"), Ok(Command::Sensitivity(_))));
        assert!(matches!(parse("fuzz"), Ok(Command::Fuzz(_))));
        assert!(matches!(parse("soak"), Ok(Command::Soak(_))));
        assert!(matches!(parse("tidy"), Ok(Command::Tidy)));
    }

    #[test]
    fn usage_errors_exit_with_status_2() {
        for line in ["tidy --quick", "calibrate extra", "", "figure", "--bogus"] {
            let e = parse(line).unwrap_err();
            assert_eq!(e.exit_code(), 2, "{line}: {e}");
        }
        assert_eq!(
            parse("nope").unwrap_err().kind(),
            ErrorKind::InvalidSubcommand
        );
    }

    #[test]
    fn help_is_not_an_error() {
        for line in ["--help", "figures --help", "help soak", "soak -h"] {
            let e = parse(line).unwrap_err();
            assert_eq!(e.kind(), ErrorKind::DisplayHelp, "{line}");
            assert_eq!(e.exit_code(), 0, "{line}");
        }
    }

    #[test]
    fn a_usage_error_after_parsing_is_reported_as_clap_reports_its_own() {
        let mut command = Cli::command();
        let e = usage_error(
            &mut command,
            Some("figures"),
            "--only fig99: no such figure registered".to_owned(),
        );
        assert_eq!(e.exit_code(), 2);
        let text = e.render().to_string();
        assert!(
            text.contains("--only fig99: no such figure registered"),
            "{text}"
        );
        assert!(text.contains("Usage: cargo xtask figures"), "{text}");
    }
}
