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

/// Parses `--cases N` and `--seed S`, runs the fuzz test and fails if it does.
///
/// # Errors
/// [`XtaskError::Usage`] for a bad argument, [`XtaskError::Io`] if cargo cannot be started,
/// [`XtaskError::Invalid`] if the run finds a failing case.
pub(crate) fn main(root: &Path, args: &[String]) -> Result<(), XtaskError> {
    let mut cases = DEFAULT_CASES;
    let mut seed = DEFAULT_SEED;
    let mut rest = args.iter();
    while let Some(flag) = rest.next() {
        let slot = match flag.as_str() {
            "--cases" => &mut cases,
            "--seed" => &mut seed,
            other => return Err(XtaskError::Usage(format!("unexpected argument `{other}`"))),
        };
        *slot = rest
            .next()
            .and_then(|v| v.parse().ok())
            .ok_or_else(|| XtaskError::Usage(format!("{flag} needs a whole number")))?;
    }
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
