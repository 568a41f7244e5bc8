//! The layout shared by every parameter file in `data/params/`.
//!
//! ```json
//! { "source": "Table 3 of the dissertation; friction constants assumed, see …",
//!   "params": { …the crate's parameter struct, SI units… } }
//! ```
//!
//! The `source` note says which values come from the dissertation and which are assumptions,
//! and why. Unknown fields are rejected at both levels (the parameter structs use
//! `#[serde(deny_unknown_fields)]`), so a misspelt field is an error, not a silent default.

use crate::error::ParamError;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// A parameter set with its provenance note.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParamFile<T> {
    /// Where each value comes from (dissertation table, datasheet, or assumption and why).
    pub source: String,
    /// The parameters, in SI units.
    pub params: T,
}

impl<T: DeserializeOwned> ParamFile<T> {
    /// Parses a parameter file's JSON text.
    ///
    /// # Errors
    /// [`ParamError::Parse`] with serde's message (which names an unknown or missing field and
    /// its line and column).
    pub fn from_json(json: &str) -> Result<ParamFile<T>, ParamError> {
        serde_json::from_str(json).map_err(|e| ParamError::Parse {
            message: e.to_string(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct Spring {
        stiffness_n_per_m: f64,
    }

    #[test]
    fn reads_a_file_and_rejects_a_misspelt_field_by_name() {
        let ok: ParamFile<Spring> =
            ParamFile::from_json(r#"{"source": "test", "params": {"stiffness_n_per_m": 60.0}}"#)
                .unwrap();
        assert_eq!(ok.params.stiffness_n_per_m, 60.0);
        let err = ParamFile::<Spring>::from_json(
            r#"{"source": "test", "params": {"stiffness_n_per_mm": 60.0}}"#,
        )
        .unwrap_err();
        assert!(err.to_string().contains("stiffness_n_per_mm"), "{err}");
        let missing = ParamFile::<Spring>::from_json(r#"{"params": {"stiffness_n_per_m": 1.0}}"#);
        assert!(missing.unwrap_err().to_string().contains("source"));
    }
}
