//! PVR bundle ([`bundle`]), loads and linkages ([`mechanics`]), signal blocks ([`signals`]),
//! the Ch. IV actuator ([`tracking`]) and the Ch. II climbing robot ([`climbing`]).

pub(crate) mod bundle;
pub(crate) mod climbing;
pub(crate) mod hydraulic;
pub(crate) mod mechanics;
pub(crate) mod muscle;
pub(crate) mod signals;
pub(crate) mod supply;
pub(crate) mod tracking;

use sim_core::{EvalError, Signal};

/// Every input finite, or [`EvalError::OutOfDomain`] naming `block` and the first bad input.
pub(crate) fn finite_inputs(
    block: &'static str,
    inputs: &[Signal],
    u: &[f64],
) -> Result<(), EvalError> {
    for (s, &v) in inputs.iter().zip(u) {
        sim_core::validate::domain(block, s.name, v, f64::MIN, f64::MAX)?;
    }
    Ok(())
}
