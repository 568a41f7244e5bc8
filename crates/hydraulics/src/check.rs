//! Evaluation-time checks shared by the components (private).

use sim_core::{Bound, EvalError, Range};

/// `value` if finite, else [`EvalError::OutOfDomain`] with an unbounded range.
pub(crate) fn finite(
    subsystem: &'static str,
    quantity: &'static str,
    value: f64,
) -> Result<f64, EvalError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(EvalError::OutOfDomain {
            subsystem,
            quantity,
            value,
            range: Range {
                min: Bound::Unbounded,
                max: Bound::Unbounded,
            },
        })
    }
}

/// `value` if finite and `>= 0`, else [`EvalError::OutOfDomain`].
pub(crate) fn non_negative(
    subsystem: &'static str,
    quantity: &'static str,
    value: f64,
) -> Result<f64, EvalError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(EvalError::OutOfDomain {
            subsystem,
            quantity,
            value,
            range: Range {
                min: Bound::Inclusive(0.0),
                max: Bound::Unbounded,
            },
        })
    }
}
