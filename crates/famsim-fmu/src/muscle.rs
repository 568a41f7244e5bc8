//! The muscle of a model-exchange FMU: its outputs as algebraic functions of its inputs (no
//! states, no event indicators), the relations famsim's `Muscle` evaluates.
//!
//! - force: the force law `F(ε, P)` (eq. 6, eqs. 9–11 or model E1), without friction, as
//!   `famsim muscle` and the Python `Muscle.force` give it;
//! - volume: `V(ε)` (eqs. 4–5, 15–16);
//! - fluid demand rate: `dV/dε · ε̇` \[m³/s\], the flow the motion draws at constant pressure;
//! - friction force: the braid friction of eqs. 12–14 at the sleeve velocity `ε̇ l0`, with the
//!   regularised sign (`BraidFriction::force`), 0 for a muscle without friction.
//!
//! A strain outside the muscle's domain or a negative pressure is an error naming the input and
//! its allowed range, never NaN.

use fam_model::{Fam, ForceLaw};

/// The four outputs at `(gauge pressure, contraction, contraction rate)`, in the order of
/// [`famsim::fmu::MUSCLE_OUTPUTS`].
///
/// # Errors
/// A message naming the input out of its range.
pub(crate) fn outputs(fam: &Fam, inputs: [f64; 3]) -> Result<[f64; 4], String> {
    let [pressure_pa, strain, rate_per_s] = inputs;
    let geometry = fam.geometry();
    let (lo, hi) = geometry.strain_domain();
    if !(strain > lo && strain < hi) {
        return Err(format!(
            "input `contraction` = {strain} is outside the muscle's strain domain ({lo}, {hi})"
        ));
    }
    if !(pressure_pa.is_finite() && pressure_pa >= 0.0) {
        return Err(format!(
            "input `gauge_pressure` = {pressure_pa} Pa is outside the allowed range [0, inf) Pa"
        ));
    }
    if !rate_per_s.is_finite() {
        return Err(format!(
            "input `contraction_rate` = {rate_per_s} 1/s is not a finite number"
        ));
    }
    let named = |e: sim_core::EvalError| {
        format!("at contraction {strain}, gauge pressure {pressure_pa} Pa: {e}")
    };
    let force = fam
        .force_law()
        .force_n(strain, pressure_pa)
        .map_err(named)?;
    let volume = geometry.volume(strain).map_err(named)?;
    let friction = match fam.friction() {
        Some(friction) => {
            let velocity = rate_per_s * geometry.initial_length_m();
            friction
                .force(geometry, strain, pressure_pa, velocity)
                .map_err(named)?
                .force_n
        }
        None => 0.0,
    };
    Ok([
        force,
        volume.volume_m3,
        volume.dvolume_dstrain_m3 * rate_per_s,
        friction,
    ])
}
