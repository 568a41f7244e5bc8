//! [`CliError`]: every failure of the famsim command line, with its exit status.
//!
//! Bad input (a missing or malformed file, an unknown field, a value out of range, a sweep
//! over a path that does not exist) is [`CliError::Input`], exit status 2, with one message
//! naming the file, the field and what is allowed. A model that fails on valid input (the
//! integrator gives up) is [`CliError::Run`], and an output that cannot be written is
//! [`CliError::Io`], both exit status 1. Nothing is written unless the whole command succeeds.

use std::path::{Path, PathBuf};

/// Why a famsim command failed.
#[derive(Debug, thiserror::Error)]
pub(crate) enum CliError {
    /// Bad input: the file and what is wrong with it (field path and allowed range).
    #[error("{}: {message}", file.display())]
    Input {
        /// The file at fault.
        file: PathBuf,
        /// What is wrong, naming the field.
        message: String,
    },
    /// The model or solver failed on valid input.
    #[error("{}: {message}", file.display())]
    Run {
        /// The scenario or parameter file that was being run.
        file: PathBuf,
        /// What failed.
        message: String,
    },
    /// An output could not be written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}

impl CliError {
    /// Exit status: 2 for bad input, 1 otherwise.
    pub(crate) fn exit_code(&self) -> u8 {
        match self {
            CliError::Input { .. } => 2,
            CliError::Run { .. } | CliError::Io { .. } => 1,
        }
    }

    /// A [`CliError::Input`] about `file`.
    pub(crate) fn input(file: &Path, message: impl Into<String>) -> CliError {
        CliError::Input {
            file: file.to_path_buf(),
            message: message.into(),
        }
    }

    /// A [`CliError::Run`] about `file`.
    pub(crate) fn run(file: &Path, message: impl std::fmt::Display) -> CliError {
        CliError::Run {
            file: file.to_path_buf(),
            message: message.to_string(),
        }
    }

    /// A [`CliError::Io`] for `path`.
    pub(crate) fn io(path: &Path) -> impl FnOnce(std::io::Error) -> CliError + '_ {
        move |source| CliError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}
