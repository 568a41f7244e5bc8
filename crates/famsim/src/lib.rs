//! `famsim`: run the dissertation's systems, or your own, from scenario files, without writing
//! Rust. The command line is [`cli`]; [`api`] is the same as function calls (for the Python
//! package and other programs).
//!
//! ```text
//! famsim run SCENARIO [--out DIR]                 one scenario: trajectory CSV, summary, plots
//! famsim muscle PARAMS [--pressure-kpa P,...]     a muscle's blocked force, free strain, threshold
//! famsim fit DATA --params PARAMS --fit NAMES      a muscle's parameters fitted to measurements
//! famsim sweep SPEC [--shard K/N] [--out DIR]     a parameter grid, in parallel, sharded for clusters
//! famsim merge --out DIR SHARD_DIR...             join the shards into the unsharded table
//! famsim optimize SPEC [--out DIR]                the best design for a task (bounded, constrained)
//! famsim fmu FILE --out NAME.fmu [--muscle]     an FMI 2.0 FMU of a system file or a muscle
//! famsim kinds                                    the scenario kinds
//! famsim blocks [TYPE]                            the block types of system files, or one in full
//! ```
//!
//! Examples are in `data/scenarios/`. Every command calls only the library crates' public
//! APIs. Bad input (missing file, malformed TOML or JSON, unknown field, value out of range,
//! a sweep over a path that does not exist, a refused `--out`) prints one message naming the
//! file and the field, exits with status 2, and writes nothing; valid input the model cannot
//! run exits with 3, an output that cannot be written with 1 (module `error`). Outputs are
//! written only when a command succeeds, and never over anything famsim did not write
//! (module `output`); inputs are read within documented limits (modules `read`, `input`).
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

/// `print!` for the command line's reports on standard output (`output::say`): a reader
/// that went away (`famsim blocks | head`) ends the report quietly instead of panicking.
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::output::say(format_args!($($arg)*))
    };
}

/// `println!` for the command line's reports on standard output (`output::say`).
macro_rules! sayln {
    ($($arg:tt)*) => {
        $crate::output::say(format_args!("{}\n", format_args!($($arg)*)))
    };
}

pub mod api;
mod blocks;
pub mod cli;
mod error;
mod export;
mod fit;
pub mod fmu;
mod input;
mod muscle;
mod optimize;
mod output;
mod plot;
mod read;
mod run;
mod runner;
mod scenario;
mod sweep;

pub use error::CliError as Error;
