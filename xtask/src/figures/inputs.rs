//! Reading the committed parameter sets of `data/params/` for figure functions.

use serde::Serialize;
use serde::de::DeserializeOwned;
use sim_core::ParamFile;

use super::FigureCtx;
use crate::XtaskError;

/// Reads `data/params/<file>`, records it in the figure's manifest as input `name` (file name,
/// source note and parameters), and returns its parameters.
///
/// # Errors
/// [`XtaskError::Io`] if the file cannot be read, [`XtaskError::Model`] with the parameter
/// error if it does not parse, or a manifest error from [`FigureCtx::input`].
pub(crate) fn load_params<T: DeserializeOwned + Serialize>(
    ctx: &mut FigureCtx,
    name: &str,
    file: &str,
) -> Result<T, XtaskError> {
    #[derive(Serialize)]
    struct Recorded<'a, T> {
        file: &'a str,
        source: &'a str,
        params: &'a T,
    }
    let path = crate::workspace_root()
        .join("data")
        .join("params")
        .join(file);
    let text = std::fs::read_to_string(&path).map_err(XtaskError::io(&path))?;
    let parsed = ParamFile::<T>::from_json(&text)?;
    ctx.input(
        name,
        &Recorded {
            file,
            source: &parsed.source,
            params: &parsed.params,
        },
    )?;
    Ok(parsed.params)
}

/// The parameter file name of an input recorded by [`load_params`] (an object with exactly
/// the keys `file`, `source` and `params`, `file` a string), else `None`.
pub(crate) fn param_file(input: &serde_json::Value) -> Option<&str> {
    let object = input.as_object()?;
    let recorded = ["file", "params", "source"];
    if object.len() != recorded.len() || !recorded.iter().all(|k| object.contains_key(*k)) {
        return None;
    }
    object.get("file")?.as_str()
}

/// `n` points evenly spaced from `start` to `end`, both included (`n ≥ 2`).
pub(crate) fn linspace(start: f64, end: f64, n: usize) -> impl Iterator<Item = f64> {
    let n = n.max(2);
    (0..n).map(move |i| start + (end - start) * i as f64 / (n - 1) as f64)
}

/// A column whose name is built at run time (one per series of a sweep).
/// [`sim_core::Signal`] names are `&'static str`, so the name is leaked: a few hundred short
/// strings per xtask process, which ends when the figures are written.
pub(crate) fn column(name: String, unit: &'static str) -> sim_core::Signal {
    sim_core::Signal::new(Box::leak(name.into_boxed_str()), unit)
}
