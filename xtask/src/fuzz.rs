//! `cargo xtask fuzz [--cases N] [--seed S]`: the long run of famsim's structured mutation
//! fuzzer (issue 19).
//!
//! The harness lives with the famsim binary's tests (`crates/famsim/tests/fuzz/`), where the
//! short fixed-seed run of `cargo test` uses it; this command runs the same test (in the test
//! profile, whose dependencies are optimised, so it reuses the `cargo test` build) with
//! `FAMSIM_FUZZ_CASES` and `FAMSIM_FUZZ_SEED`, and prints its tally (cases, exit codes,
//! panics, hangs, non-finite outputs, the first failing cases).

use std::path::Path;
use std::process::Command;

use crate::XtaskError;

/// Cases of a run when `--cases` is not given (the long run).
const DEFAULT_CASES: u64 = 100_000;
/// Seed when `--seed` is not given (the test's own default is 19: another stream).
const DEFAULT_SEED: u64 = 2019;

/// The flags of `cargo xtask fuzz`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::Args)]
pub(crate) struct Cli {
    /// Cases of the run.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_CASES)]
    cases: u64,
    /// Seed of the cases' generator.
    #[arg(long, value_name = "S", default_value_t = DEFAULT_SEED)]
    seed: u64,
}

/// Runs the fuzz test with `cli`'s cases and seed, and fails if it does.
///
/// # Errors
/// [`XtaskError::Io`] if cargo cannot be started, [`XtaskError::Invalid`] if the run finds a
/// failing case.
pub(crate) fn main(root: &Path, cli: &Cli) -> Result<(), XtaskError> {
    let Cli { cases, seed } = *cli;
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let status = Command::new(cargo)
        .current_dir(root)
        .args([
            "test",
            "--package",
            "famsim",
            "--test",
            "fuzz",
            "--",
            "--nocapture",
        ])
        .env("FAMSIM_FUZZ_CASES", cases.to_string())
        .env("FAMSIM_FUZZ_SEED", seed.to_string())
        .status()
        .map_err(|source| XtaskError::Io {
            path: root.to_path_buf(),
            source,
        })?;
    if status.success() {
        Ok(())
    } else {
        Err(XtaskError::Invalid(format!(
            "famsim fuzz, {cases} cases from seed {seed}, failed ({status}); the failing cases \
             are printed above"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::error::ErrorKind;

    #[test]
    fn the_command_line_takes_cases_and_seed() {
        let parse = |line: &str| crate::parse_flags::<Cli>(&format!("fuzz {line}"));
        assert_eq!(parse("--seed 7 --cases 0"), Ok(Cli { cases: 0, seed: 7 }));
        // The defaults the usage states: the long run of 100000 cases from seed 2019.
        assert_eq!(
            parse(""),
            Ok(Cli {
                cases: 100_000,
                seed: 2019
            })
        );
        assert_eq!(parse("--cases many"), Err(ErrorKind::ValueValidation));
        assert_eq!(parse("--cases"), Err(ErrorKind::InvalidValue));
        assert_eq!(parse("--out x"), Err(ErrorKind::UnknownArgument));
    }
}
