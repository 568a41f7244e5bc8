//! The analytic steady-state upper limit of a tracking system (reconstruction §1.12): the
//! flow-, force- and stroke-limited frequencies of a recruitment level and the efficiency
//! bound `η* = η_act × η_mp`, from the quasi-static bundle and the motor's exact steady state
//! at the source pressure — no integration.
//!
//! For level `k` of the ladder, path stroke `x_max` and frequency `f`, source pressure `P_s`:
//!
//! - cycle volume `ΔV_k = V_k(ε_max) − V_k(0)`, `ε_max = x_max/l0` (the downstroke vents);
//! - motor steady state against the pump torque `P_s D/2π` (dc-motor's exact solution):
//!   `ω_ss, I_ss`, pump flow `Q_ss = D ω_ss/2π`;
//! - **flow-limited** frequency `f_Q = Q_ss / ΔV_k` (the pump refills one cycle per period);
//! - **force-limited** frequency `f_F`: the largest `f` at which the feedforward valve
//!   pressure along the whole path, `P_eng(ε) + m (g + ẍ_ref)/α(ε)`, stays at or below `P_s`
//!   (bisection on `f`);
//! - **stroke limit** `x_F = l0 ε_F`, the largest strain at which the level holds `m g` at
//!   `P_s` (frequency independent);
//! - efficiency bound `η* = [m g x_max / (P_s ΔV_k)] × [P_s Q_ss / (V I_ss)]`, i.e. the actuator
//!   efficiency at the supply pressure times the motor-pump efficiency. Continuous operation
//!   reaches `η_cont(f) = m g x_max f / (V I_ss)` (`= η*` at `f = f_Q`); intermittent
//!   operation, start-up neglected, `η*` at every `f ≤ f_Q`; variable displacement the same
//!   product with the motor at the torque of the matched displacement.
//!
//! Useful work is `m g x_max` per cycle: the potential energy the load gains on the upstroke
//! (it is vented on the way down), the same quantity the dynamic runs meter as
//! `∫ m g max(ẋ, 0) dt`.

use serde::Serialize;
use sim_core::EvalError;

use super::load::{PathParams, TrackedLoad};
use dc_motor::DcMotor;

/// Phase samples per period where the feedforward pressure is checked.
const PATH_SAMPLES: usize = 256;
/// Bisection steps for the force-limited frequency (resolution `2^-60` of the bracket).
const BISECTION_STEPS: usize = 60;

fn no_solution(quantity: &'static str, reason: String) -> EvalError {
    EvalError::NoSolution {
        subsystem: "tracking_analytic",
        quantity,
        lower: 0.0,
        upper: f64::INFINITY,
        reason,
    }
}

/// Largest feedforward valve pressure level `level` needs along `path` (no feedback: the
/// load exactly on the path) \[Pa\].
///
/// # Errors
/// [`EvalError`] if the stroke leaves the strain domain.
pub fn peak_required_pressure_pa(
    load: &TrackedLoad,
    path: &PathParams,
    level: usize,
) -> Result<f64, EvalError> {
    let mut peak = f64::NEG_INFINITY;
    for i in 0..PATH_SAMPLES {
        let t = path.period_s() * i as f64 / PATH_SAMPLES as f64;
        peak = peak.max(load.feedforward_pressure_pa(path, t, level)?);
    }
    Ok(peak)
}

/// The analytic limits of one recruitment level for one path stroke.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LevelLimit {
    /// Ladder level.
    pub level: usize,
    /// Recruited muscles.
    pub recruited_muscles: u32,
    /// Cycle volume $\Delta V_k$ \[m³\].
    pub cycle_volume_m3: f64,
    /// Flow-limited frequency $f_Q$ \[Hz\].
    pub flow_limited_hz: f64,
    /// Force-limited frequency $f_F$ \[Hz\] (0 if even a quasi-static cycle needs more than
    /// the source pressure).
    pub force_limited_hz: f64,
    /// Stroke limit $x_F$ \[m\].
    pub stroke_limit_m: f64,
    /// Actuator efficiency at the source pressure $m g x_{max} / (P_s \Delta V_k)$ [-].
    pub actuator_efficiency: f64,
    /// Efficiency bound $\eta^* = \eta_{act}\,\eta_{mp}$ [-].
    pub efficiency_bound: f64,
}

impl LevelLimit {
    /// Analytic bandwidth: `min(f_Q, f_F)` if the stroke is feasible, else 0 \[Hz\].
    pub fn bandwidth_hz(&self, stroke_m: f64) -> f64 {
        if stroke_m > self.stroke_limit_m {
            0.0
        } else {
            self.flow_limited_hz.min(self.force_limited_hz)
        }
    }
}

/// The motor and pump at the source pressure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MotorPumpPoint {
    /// Source (relief) gauge pressure \[Pa\].
    pub source_pressure_pa: f64,
    /// Steady shaft speed [rad/s].
    pub shaft_speed_rad_per_s: f64,
    /// Steady current \[A\].
    pub armature_current_a: f64,
    /// Pump flow $Q_{ss}$ [m³/s].
    pub flow_m3_per_s: f64,
    /// Electrical power $V I_{ss}$ \[W\].
    pub electrical_power_w: f64,
    /// $\eta_{mp} = P_s Q_{ss} / (V I_{ss})$ [-].
    pub efficiency: f64,
}

/// Steady state of the motor driving a pump of displacement `displacement_m3_per_rev`
/// against `pressure_pa` at `voltage_v`.
///
/// # Errors
/// [`EvalError::NoSolution`] if the motor stalls.
pub fn motor_pump_point(
    motor: &DcMotor,
    voltage_v: f64,
    displacement_m3_per_rev: f64,
    pressure_pa: f64,
) -> Result<MotorPumpPoint, EvalError> {
    let torque = hydraulics::ideal_pump_torque_n_m(displacement_m3_per_rev, pressure_pa);
    let ss = motor
        .steady_state(voltage_v, torque)
        .map_err(|e| no_solution("shaft_speed_rad_per_s", e.to_string()))?;
    let flow =
        hydraulics::ideal_pump_flow_m3_per_s(displacement_m3_per_rev, ss.shaft_speed_rad_per_s);
    Ok(MotorPumpPoint {
        source_pressure_pa: pressure_pa,
        shaft_speed_rad_per_s: ss.shaft_speed_rad_per_s,
        armature_current_a: ss.armature_current_a,
        flow_m3_per_s: flow,
        electrical_power_w: ss.electrical_power_w,
        efficiency: pressure_pa * flow / ss.electrical_power_w,
    })
}

/// The analytic limits of every level of `load` for its path stroke, with the motor and pump
/// at `pump` (module docs).
///
/// # Errors
/// [`EvalError`] if the stroke leaves the strain domain.
pub fn level_limits(
    load: &TrackedLoad,
    pump: &MotorPumpPoint,
) -> Result<Vec<LevelLimit>, EvalError> {
    let path = load.params().path;
    let x_max = path.amplitude_m;
    let p_s = pump.source_pressure_pa;
    let weight = load.weight_n();
    let bundle = load.bundle();
    let l0 = bundle.initial_length_m();
    let units = bundle.units();
    let mut out = Vec::with_capacity(load.ladder().len());
    for (level, state) in load.ladder().iter().enumerate() {
        let recruited_muscles: u32 = units
            .iter()
            .enumerate()
            .filter(|(i, _)| state.is_recruited(*i))
            .map(|(_, u)| u.muscle_count())
            .sum();
        let cycle_volume_m3 = load.volume_m3(x_max, level as f64)?;
        let stroke_limit_m = match bundle.max_strain_under_load(weight, state, p_s) {
            Ok(eps) => eps * l0,
            Err(EvalError::NoSolution { .. }) => 0.0,
            Err(e) => return Err(e),
        };
        let force_limited_hz = force_limited_hz(load, level, p_s)?;
        let actuator_efficiency = weight * x_max / (p_s * cycle_volume_m3);
        out.push(LevelLimit {
            level,
            recruited_muscles,
            cycle_volume_m3,
            flow_limited_hz: pump.flow_m3_per_s / cycle_volume_m3,
            force_limited_hz,
            stroke_limit_m,
            actuator_efficiency,
            efficiency_bound: actuator_efficiency * pump.efficiency,
        });
    }
    Ok(out)
}

/// Largest frequency at which level `level` follows the load's stroke with a feedforward
/// pressure never above `source_pressure_pa` \[Hz\]; 0 if the quasi-static cycle already
/// needs more, and the bracket's top (`1 kHz`) if it never does.
fn force_limited_hz(
    load: &TrackedLoad,
    level: usize,
    source_pressure_pa: f64,
) -> Result<f64, EvalError> {
    let stroke = load.params().path.amplitude_m;
    let need = |f: f64| -> Result<f64, EvalError> {
        let path = PathParams {
            amplitude_m: stroke,
            frequency_hz: f,
        };
        peak_required_pressure_pa(load, &path, level)
    };
    let (mut lo, mut hi) = (1e-6, 1e3);
    if need(lo)? > source_pressure_pa {
        return Ok(0.0);
    }
    if need(hi)? <= source_pressure_pa {
        return Ok(hi);
    }
    for _ in 0..BISECTION_STEPS {
        let mid = (lo * hi).sqrt();
        if need(mid)? <= source_pressure_pa {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi / lo < 1.0 + 1e-9 {
            break;
        }
    }
    Ok(lo)
}

/// Summary of the analytic limit of a load: the best level's bandwidth and the bound.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SteadyLimit {
    /// Motor and pump at the source pressure.
    pub pump: MotorPumpPoint,
    /// The level with the highest analytic bandwidth (ties: the smallest level; the top level
    /// when none can follow the stroke).
    pub best: LevelLimit,
    /// Its bandwidth \[Hz\] (0 if the stroke is infeasible for every level).
    pub bandwidth_hz: f64,
    /// Highest efficiency bound over the levels that can hold the load over the stroke [-].
    pub efficiency_bound: f64,
}

/// The analytic limit of `load` (module docs): the bandwidth over all levels and the
/// efficiency bound of the feasible levels.
///
/// # Errors
/// [`EvalError`] if the stroke leaves the strain domain; [`EvalError::NoSolution`] if the
/// motor stalls.
pub fn steady_limit(load: &TrackedLoad, pump: &MotorPumpPoint) -> Result<SteadyLimit, EvalError> {
    let levels = level_limits(load, pump)?;
    let x_max = load.params().path.amplitude_m;
    // The top level (all units) when no level can follow the stroke, else the fastest.
    let mut best = levels[levels.len() - 1];
    for l in &levels {
        if l.bandwidth_hz(x_max) > best.bandwidth_hz(x_max) {
            best = *l;
        }
    }
    let efficiency_bound = levels
        .iter()
        .filter(|l| l.stroke_limit_m >= x_max)
        .map(|l| l.efficiency_bound)
        .fold(0.0, f64::max);
    Ok(SteadyLimit {
        pump: *pump,
        best,
        bandwidth_hz: best.bandwidth_hz(x_max),
        efficiency_bound,
    })
}
