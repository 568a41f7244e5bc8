//! Quasi-static actuator quantities at constant pressure: net force, blocked force, free strain
//! and the actuator efficiency of eq. 34.
//!
//! The net force is the muscle force minus the quasi-static braid friction, which opposes
//! contraction (`ẋ → 0⁺`, [`crate::QuasiStaticRegime`]):
//!
//! ```text
//! F_net(ε, P) = F_m(ε, P) − F_fric,qs(ε, P)
//! η_act(ε)    = ∫0^x F_net dx' / ∫ P dV = l0 ∫0^ε F_net dε' / (P [V(ε) − V(0)])     (eq. 34)
//! ```
//!
//! For the ideal law `F = P dV/dx`, so `η_act ≡ 1`.

use crate::force::ForceLaw;
use crate::friction::{BraidFriction, QuasiStaticRegime};
use sim_core::{Bound, EvalError, Range, validate};

/// Number of panels of the composite Gauss–Legendre rule; with 5 nodes per panel it integrates
/// polynomials up to degree 9 exactly and the smooth force laws here to about 1e-14.
const QUADRATURE_PANELS: usize = 16;
/// Relative size of the deficit's round-off: its integrand `P dV/dε − l0 F` is a difference of
/// two equal quantities for the ideal law, each good to a few ulps, summed over 80 nodes
/// (about 1e-15 of the input; 1e-12 leaves a margin and is far below any real shortfall).
const ROUND_OFF: f64 = 1e-12;
/// Subintervals scanned for the first sign change of the net force before bisection.
const ROOT_SCAN_INTERVALS: usize = 400;

/// A muscle at constant pressure, optionally with quasi-static braid friction.
#[derive(Clone, Copy)]
pub struct QuasiStaticActuator<'a> {
    law: &'a dyn ForceLaw,
    friction: Option<(&'a BraidFriction, QuasiStaticRegime)>,
}

impl<'a> QuasiStaticActuator<'a> {
    /// The actuator of `law`, with friction if `friction` is given.
    pub fn new(
        law: &'a dyn ForceLaw,
        friction: Option<(&'a BraidFriction, QuasiStaticRegime)>,
    ) -> QuasiStaticActuator<'a> {
        QuasiStaticActuator { law, friction }
    }

    /// Net contraction force `F_m − F_fric,qs` \[N\] at `strain` and `gauge_pressure_pa`.
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a strain outside the geometry's domain or a negative or
    /// non-finite pressure.
    pub fn net_force_n(&self, strain: f64, gauge_pressure_pa: f64) -> Result<f64, EvalError> {
        let force = self.law.force_n(strain, gauge_pressure_pa)?;
        let friction = match self.friction {
            Some((model, regime)) => model.quasi_static_force_n(
                self.law.geometry(),
                strain,
                gauge_pressure_pa,
                regime,
            )?,
            None => 0.0,
        };
        Ok(force - friction)
    }

    /// Blocked force `F_net(0, P)` \[N\]: the force at rest length.
    ///
    /// # Errors
    /// As [`QuasiStaticActuator::net_force_n`].
    pub fn blocked_force_n(&self, gauge_pressure_pa: f64) -> Result<f64, EvalError> {
        self.net_force_n(0.0, gauge_pressure_pa)
    }

    /// Free strain: the smallest strain `ε > 0` with `F_net(ε, P) = 0` [-], the contraction of
    /// the unloaded muscle.
    ///
    /// Scans `[0, ε_upper)` (the geometry's domain) for the first sign change and bisects it to
    /// 1e-14 in strain.
    ///
    /// # Errors
    /// [`EvalError::NoSolution`] when the net force at rest is not positive (the muscle cannot
    /// contract: below threshold, or friction larger than the force) or never vanishes;
    /// [`EvalError::OutOfDomain`] for a bad pressure.
    pub fn free_strain(&self, gauge_pressure_pa: f64) -> Result<f64, EvalError> {
        let at_rest = self.blocked_force_n(gauge_pressure_pa)?;
        let upper = self.law.geometry().strain_domain().1 - 1e-9;
        let no_solution = |reason: String| EvalError::NoSolution {
            subsystem: "fam_quasi_static",
            quantity: "free_strain",
            lower: 0.0,
            upper,
            reason,
        };
        if at_rest <= 0.0 {
            return Err(no_solution(format!(
                "net force at rest is {at_rest} N at {gauge_pressure_pa} Pa, so the muscle does not contract"
            )));
        }
        let force = |eps: f64| self.net_force_n(eps, gauge_pressure_pa);
        let mut lo = 0.0;
        for i in 1..=ROOT_SCAN_INTERVALS {
            let hi = upper * i as f64 / ROOT_SCAN_INTERVALS as f64;
            if force(hi)? <= 0.0 {
                return bisect(force, lo, hi);
            }
            lo = hi;
        }
        Err(no_solution(
            "net force stays positive over the whole strain domain".into(),
        ))
    }

    /// Output work `∫0^x F_net dx'` \[J\] of a contraction from rest to `strain`.
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a negative or out-of-domain strain or a bad pressure.
    pub fn output_work_j(&self, strain: f64, gauge_pressure_pa: f64) -> Result<f64, EvalError> {
        let end = validate::domain("fam_quasi_static", "strain", strain, 0.0, f64::MAX)?;
        let l0 = self.law.geometry().initial_length_m();
        let integral = gauss_legendre(|e| self.net_force_n(e, gauge_pressure_pa), 0.0, end)?;
        Ok(l0 * integral)
    }

    /// Actuator efficiency of eq. 34 [-]: output work over hydraulic input `P ΔV` of a
    /// contraction from rest to `strain` at constant pressure. At `strain = 0` it is the limit
    /// `F_net(0) / (P dV/dx(0))`.
    ///
    /// Evaluated as one minus the deficit, `η = 1 − ∫0^ε (P dV/dε' − l0 F_net) dε' / (P ΔV)`,
    /// which is eq. 34 rearranged: the integrand is the force the muscle falls short of the
    /// ideal (virtual-work) law by, so the ideal law's efficiency is 1 to round-off in the
    /// integrand instead of to the quadrature's error in `∫ F dx` against the exact `ΔV`
    /// (about 1e-13, which put it on both sides of 1).
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a negative or out-of-domain strain, or a pressure that is
    /// not positive (no input energy to divide by).
    pub fn efficiency(&self, strain: f64, gauge_pressure_pa: f64) -> Result<f64, EvalError> {
        let p = validate::domain(
            "fam_quasi_static",
            "gauge_pressure_pa",
            gauge_pressure_pa,
            f64::MIN_POSITIVE,
            f64::MAX,
        )?;
        let geometry = self.law.geometry();
        let l0 = geometry.initial_length_m();
        if strain == 0.0 {
            let dv_de = geometry.volume(0.0)?.dvolume_dstrain_m3;
            let deficit = p * dv_de - l0 * self.blocked_force_n(p)?;
            return efficiency_from_deficit(deficit, p * dv_de);
        }
        let end = validate::domain("fam_quasi_static", "strain", strain, 0.0, f64::MAX)?;
        let deficit = gauss_legendre(
            |e| Ok(p * geometry.volume(e)?.dvolume_dstrain_m3 - l0 * self.net_force_n(e, p)?),
            0.0,
            end,
        )?;
        let delta_v = geometry.volume(strain)?.volume_m3 - geometry.volume(0.0)?.volume_m3;
        efficiency_from_deficit(deficit, p * delta_v)
    }
}

/// `1 − deficit / input`, the efficiency of a muscle that falls short of the virtual-work law by
/// `deficit` of the hydraulic `input` (both J, or both per unit strain at rest).
///
/// A deficit within [`ROUND_OFF`] of the input below zero is the ideal law's round-off and
/// counts as none; a larger negative deficit means the force law delivers more than the
/// hydraulic work `P dV` (a force correction `γ_F > 1` or a strain correction `k_ε < 1`),
/// which no passive muscle does, so it is refused rather than shown as an efficiency above 1.
fn efficiency_from_deficit(deficit: f64, input: f64) -> Result<f64, EvalError> {
    let shortfall = deficit / input;
    if shortfall >= -ROUND_OFF {
        return Ok(1.0 - shortfall.max(0.0));
    }
    Err(EvalError::OutOfDomain {
        subsystem: "fam_quasi_static",
        quantity: "efficiency (force above the virtual-work law P dV/dx)",
        value: 1.0 - shortfall,
        range: Range {
            min: Bound::Inclusive(0.0),
            max: Bound::Inclusive(1.0),
        },
    })
}

/// Bisection of a bracket with `f(lo) > 0 ≥ f(hi)` down to 1e-14.
fn bisect(
    f: impl Fn(f64) -> Result<f64, EvalError>,
    mut lo: f64,
    mut hi: f64,
) -> Result<f64, EvalError> {
    while hi - lo > 1e-14 {
        let mid = 0.5 * (lo + hi);
        if f(mid)? > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// Composite 5-point Gauss–Legendre quadrature of `f` over `[a, b]`.
fn gauss_legendre(
    f: impl Fn(f64) -> Result<f64, EvalError>,
    a: f64,
    b: f64,
) -> Result<f64, EvalError> {
    const NODES: [f64; 5] = [
        0.0,
        -0.538_469_310_105_683_1,
        0.538_469_310_105_683_1,
        -0.906_179_845_938_664,
        0.906_179_845_938_664,
    ];
    const WEIGHTS: [f64; 5] = [
        0.568_888_888_888_888_9,
        0.478_628_670_499_366_5,
        0.478_628_670_499_366_5,
        0.236_926_885_056_189_1,
        0.236_926_885_056_189_1,
    ];
    let width = (b - a) / QUADRATURE_PANELS as f64;
    let mut sum = 0.0;
    for panel in 0..QUADRATURE_PANELS {
        let mid = a + (panel as f64 + 0.5) * width;
        for (node, weight) in NODES.iter().zip(WEIGHTS) {
            sum += weight * f(mid + 0.5 * width * node)?;
        }
    }
    Ok(0.5 * width * sum)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_is_exact_for_degree_nine() {
        let integral = gauss_legendre(|x| Ok(x.powi(9) - 3.0 * x * x), 0.0, 2.0).unwrap();
        assert!((integral - (1024.0 / 10.0 - 8.0)).abs() < 1e-12);
    }

    #[test]
    fn bisection_finds_a_simple_root() {
        let root = bisect(|x| Ok(2.0 - x * x), 0.0, 2.0).unwrap();
        assert!((root - 2.0_f64.sqrt()).abs() < 1e-13);
    }
}
