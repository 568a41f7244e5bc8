//! Evaluation-time checks shared by the components (private).

use sim_core::{Bound, EvalError, Range};

/// `value` if finite, else [`EvalError::OutOfDomain`] with an unbounded range.
pub(crate) fn finite(
    subsystem: &'static str,
    quantity: &'static str,
    value: f64,
) -> Result<f64, EvalError> {
    finite_in(subsystem, quantity, value, Bound::Unbounded)
}

/// `value` if finite and `>= 0`, else [`EvalError::OutOfDomain`].
pub(crate) fn non_negative(
    subsystem: &'static str,
    quantity: &'static str,
    value: f64,
) -> Result<f64, EvalError> {
    finite_in(subsystem, quantity, value, Bound::Inclusive(0.0))
}

/// `value` if finite and above `min` (no upper bound), else [`EvalError::OutOfDomain`]
/// naming that range.
fn finite_in(
    subsystem: &'static str,
    quantity: &'static str,
    value: f64,
    min: Bound,
) -> Result<f64, EvalError> {
    let range = Range {
        min,
        max: Bound::Unbounded,
    };
    if value.is_finite() && range.contains(value) {
        Ok(value)
    } else {
        Err(EvalError::OutOfDomain {
            subsystem,
            quantity,
            value,
            range,
        })
    }
}
