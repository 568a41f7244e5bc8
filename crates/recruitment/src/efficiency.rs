//! Efficiency of a force–stroke operating point under constant-force actuation, in two named
//! forms: throttled (Chapman's, charging the constant-pressure source) and integral.

use crate::bundle::{Bundle, RecruitmentState};
use crate::params::LagModel;
use sim_core::{EvalError, validate};

/// Steps of the Stieltjes sum `Σ P̄ ΔV` used for the hydraulic work when the energy identity
/// does not apply (resistive force enabled, or [`LagModel::ContactAtThreshold`]).
const PATH_STEPS: usize = 400;

/// A load lifted through a stroke: constant force `force_n` \[N\] over contraction `stroke_m` \[m\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatingPoint {
    /// Load $F$ \[N\], constant during the stroke.
    pub force_n: f64,
    /// Stroke (contraction) $x$ \[m\].
    pub stroke_m: f64,
}

/// Energy and efficiency of one operating point, reached from rest by raising the valve
/// pressure until the bundle lifts the load and then contracting quasi-statically under it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatingEfficiency {
    /// Valve pressure at the end of the stroke $P_{req}$ \[Pa\].
    pub required_pressure_pa: f64,
    /// Fluid volume drawn from the source $\Delta V$ \[m³\] (units below threshold draw none).
    pub volume_m3: f64,
    /// Useful work $F x$ \[J\].
    pub output_work_j: f64,
    /// Elastic energy stored in the bladders at the end of the stroke $\Delta U$ \[J\].
    pub elastic_energy_j: f64,
    /// Hydraulic work delivered to the bundle, $\int P\,dV$ \[J\].
    pub hydraulic_work_j: f64,
    /// [`throttled_efficiency`]: $F x / (P_{source} \Delta V)$ [-].
    pub throttled_efficiency: f64,
    /// [`integral_efficiency`]: $\int F dx / \int P dV$ [-].
    pub integral_efficiency: f64,
}

/// Throttled-source efficiency $\eta_{thr} = F x / (P_{source}\,\Delta V)$ [-]: the source
/// delivers fluid at `source_pressure_pa` and the valve throttles it down to what the bundle
/// needs, so the throttling loss is charged (reconstruction §1.9, gap 10).
pub fn throttled_efficiency(output_work_j: f64, source_pressure_pa: f64, volume_m3: f64) -> f64 {
    output_work_j / (source_pressure_pa * volume_m3)
}

/// Integral efficiency $\eta_{int} = \int F\,dx / \int P\,dV$ [-]: useful work over the
/// hydraulic work actually delivered at the applied pressure (no throttling charged; only the
/// energy left in the bladders is lost).
pub fn integral_efficiency(output_work_j: f64, hydraulic_work_j: f64) -> f64 {
    output_work_j / hydraulic_work_j
}

impl Bundle {
    /// Energy and both efficiencies of lifting `point.force_n` through `point.stroke_m` with
    /// state `state` fed from a source at `source_pressure_pa`.
    ///
    /// The hydraulic work is `F x + ΔU` by the energy identity `∫P dV = ∫F dx + ΔU`, exact for
    /// [`LagModel::SlackBraid`] without resistive force; otherwise it is the Stieltjes sum
    /// `Σ ½(P_k + P_k+1)(V_k+1 − V_k)` over 400 steps of the constant-force path.
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a stroke that is not positive; [`EvalError::NoSolution`]
    /// when the source pressure cannot hold the load at that stroke.
    pub fn operating_efficiency(
        &self,
        state: &RecruitmentState,
        point: OperatingPoint,
        source_pressure_pa: f64,
    ) -> Result<OperatingEfficiency, EvalError> {
        let l0 = self.initial_length_m();
        let x = validate::domain(
            "bundle_efficiency",
            "stroke_m",
            point.stroke_m,
            f64::MIN_POSITIVE,
            self.strain_upper() * l0,
        )?;
        let eps = x / l0;
        let p = self.required_pressure_pa(eps, point.force_n, state, source_pressure_pa)?;
        let end = self.evaluate_state(eps, state, p)?;
        let output_work_j = point.force_n * x;
        let exact = self.lag_model() == LagModel::SlackBraid && self.resistive_force().is_none();
        let hydraulic_work_j = if exact {
            output_work_j + end.elastic_energy_j
        } else {
            let mut work = 0.0;
            let (mut p_prev, mut v_prev) = (0.0, 0.0);
            for k in 0..=PATH_STEPS {
                let e_k = eps * k as f64 / PATH_STEPS as f64;
                let p_k =
                    self.required_pressure_pa(e_k, point.force_n, state, source_pressure_pa)?;
                let v_k = self.evaluate_state(e_k, state, p_k)?.volume_m3;
                if k > 0 {
                    work += 0.5 * (p_prev + p_k) * (v_k - v_prev);
                }
                (p_prev, v_prev) = (p_k, v_k);
            }
            work
        };
        Ok(OperatingEfficiency {
            required_pressure_pa: p,
            volume_m3: end.volume_m3,
            output_work_j,
            elastic_energy_j: end.elastic_energy_j,
            hydraulic_work_j,
            throttled_efficiency: throttled_efficiency(
                output_work_j,
                source_pressure_pa,
                end.volume_m3,
            ),
            integral_efficiency: integral_efficiency(output_work_j, hydraulic_work_j),
        })
    }
}
