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
    let text = read_param_text(file, ctx.edits())?;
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

/// One replacement in a parameter file (`cargo xtask sensitivity`): the value at JSON pointer
/// `pointer` (RFC 6901, `""` for the whole set) of the `params` of `data/params/<file>`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Edit {
    /// File name under `data/params/`.
    pub(crate) file: String,
    /// JSON pointer inside the file's `params`.
    pub(crate) pointer: String,
    /// The value put there.
    pub(crate) value: serde_json::Value,
}

/// The text of `data/params/<file>` with the `edits` naming that file applied (the committed
/// text itself, byte for byte, if none does).
///
/// # Errors
/// [`XtaskError::Io`] if the file cannot be read, [`XtaskError::Invalid`] if an edit's pointer
/// names no value of the file, [`XtaskError::Json`] if it is not JSON.
pub(crate) fn read_param_text(file: &str, edits: &[Edit]) -> Result<String, XtaskError> {
    let path = crate::workspace_root()
        .join("data")
        .join("params")
        .join(file);
    let text = std::fs::read_to_string(&path).map_err(XtaskError::io(&path))?;
    let mine: Vec<&Edit> = edits.iter().filter(|e| e.file == file).collect();
    if mine.is_empty() {
        return Ok(text);
    }
    let json = |source| XtaskError::Json {
        what: file.to_owned(),
        source,
    };
    let mut doc: serde_json::Value = serde_json::from_str(&text).map_err(json)?;
    for edit in mine {
        let slot = doc
            .pointer_mut(&format!("/params{}", edit.pointer))
            .ok_or_else(|| {
                XtaskError::Invalid(format!("{file}: no parameter at `{}`", edit.pointer))
            })?;
        *slot = edit.value.clone();
    }
    serde_json::to_string(&doc).map_err(json)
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
