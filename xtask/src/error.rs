//! [`XtaskError`]: every failure of xtask, each naming the figure, file or crate it concerns.

use std::path::PathBuf;

/// Why an xtask command failed.
///
/// Errors raised inside a figure function are wrapped in [`XtaskError::Figure`] by the runner,
/// so every message printed for `cargo xtask figures` starts with the figure id.
#[derive(Debug, thiserror::Error)]
pub(crate) enum XtaskError {
    /// A command line that clap accepted but the command cannot run (an `--only` id that no
    /// figure of the registry has); `main` reports it as clap reports its own usage errors.
    #[error("{0}")]
    Usage(String),
    /// A file or directory could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A JSON file could not be parsed or a value could not be serialized.
    #[error("{what}: {source}")]
    Json {
        /// File path or input name.
        what: String,
        /// The underlying error.
        source: serde_json::Error,
    },
    /// A figure function asked for something invalid (bad name, ragged table, NaN, ...).
    #[error("{0}")]
    Invalid(String),
    /// A model or solver of a library crate failed (boxed, so that any crate's error fits).
    #[error("model: {0}")]
    Model(Box<dyn std::error::Error + Send + Sync>),
    /// Rendering an SVG plot failed.
    #[error("plot {}: {message}", path.display())]
    Plot {
        /// The SVG file.
        path: PathBuf,
        /// What plotters reported.
        message: String,
    },
    /// The registry `figures::ALL` is malformed (ids not `figNN`, not unique, not in order).
    #[error("figure registry:\n  {}", .0.join("\n  "))]
    Registry(Vec<String>),
    /// An error inside the figure `id`.
    #[error("{id}: {source}")]
    Figure {
        /// Figure id (`"fig08"`).
        id: &'static str,
        /// What went wrong.
        source: Box<XtaskError>,
    },
    /// Several figures failed; each entry is already prefixed with its id.
    #[error("{} figure(s) failed:\n  {}", .0.len(), .0.join("\n  "))]
    Figures(Vec<String>),
    /// `--check` found differences between regenerated and committed data.
    #[error("figures --check found {} difference(s):\n  {}", .0.len(), .0.join("\n  "))]
    Check(Vec<String>),
    /// `cargo xtask tidy` found problems (layering, file docs).
    #[error("tidy found {} problem(s):\n  {}", .0.len(), .0.join("\n  "))]
    Tidy(Vec<String>),
    /// `cargo metadata` could not be run or understood.
    #[error("cargo metadata: {0}")]
    Metadata(String),
}

impl XtaskError {
    /// Wraps any library error (a `ParamError`, a solver error, ...) as [`XtaskError::Model`].
    ///
    /// Figure functions use it as `.map_err(XtaskError::model)?` for error types without a
    /// `From` impl here.
    pub(crate) fn model(e: impl std::error::Error + Send + Sync + 'static) -> XtaskError {
        XtaskError::Model(Box::new(e))
    }

    /// An [`XtaskError::Io`] for `path`.
    pub(crate) fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> XtaskError {
        let path = path.into();
        move |source| XtaskError::Io { path, source }
    }
}

impl From<sim_core::ParamError> for XtaskError {
    fn from(e: sim_core::ParamError) -> XtaskError {
        XtaskError::model(e)
    }
}

impl From<sim_core::EvalError> for XtaskError {
    fn from(e: sim_core::EvalError) -> XtaskError {
        XtaskError::model(e)
    }
}
