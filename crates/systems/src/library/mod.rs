//! The block types of the library, by domain: the supply's blocks wrapped from the domain
//! crates ([`supply`]), further hydraulic blocks ([`hydraulic`]), the muscle ([`muscle`]),
//! loads and linkages ([`mechanics`]), signal blocks ([`signals`]) and the Ch. IV actuator
//! ([`tracking`]).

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
