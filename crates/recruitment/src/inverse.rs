//! Quasi-static inverse dynamics of a load and stroke history: the valve pressure and fluid
//! volume each cycle needs, and the mission efficiency.

use crate::bundle::{Bundle, RecruitmentState};
use crate::efficiency::{OperatingPoint, integral_efficiency, throttled_efficiency};
use sim_core::{EvalError, limits, validate};
use std::f64::consts::PI;

/// One cycle: lift `load_n` through `stroke_m` and lower it again.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cycle {
    /// Load $F_k$ \[N\], constant during the cycle.
    pub load_n: f64,
    /// Peak stroke $x_k$ \[m\].
    pub stroke_m: f64,
}

/// How a mission is run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MissionSettings {
    /// Source (supply) pressure $P_{source}$ \[Pa\].
    pub source_pressure_pa: f64,
    /// Duration of one cycle $T$ \[s\]; the stroke follows `x(t) = x_k (1 − cos 2πt/T)/2`.
    pub cycle_period_s: f64,
    /// Samples of the time history per cycle [-] (at least 2).
    pub samples_per_cycle: usize,
}

/// Per-cycle totals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleResult {
    /// The cycle.
    pub cycle: Cycle,
    /// Valve pressure at the top of the stroke \[Pa\].
    pub peak_pressure_pa: f64,
    /// Fluid drawn from the source in the cycle \[m³\] (vented to tank on the way down).
    pub volume_m3: f64,
    /// Useful work $F_k x_k$ \[J\].
    pub output_work_j: f64,
    /// Energy drawn from the source $P_{source} V$ \[J\].
    pub source_energy_j: f64,
    /// Hydraulic work delivered on the up-stroke $\int P\,dV$ \[J\].
    pub hydraulic_work_j: f64,
}

/// One sample of the time history.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HistorySample {
    /// Time since the start of the mission \[s\].
    pub time_s: f64,
    /// Stroke $x(t)$ \[m\].
    pub stroke_m: f64,
    /// Load \[N\].
    pub load_n: f64,
    /// Valve pressure needed \[Pa\].
    pub pressure_pa: f64,
    /// Fluid volume in the bundle above its rest volume \[m³\].
    pub volume_m3: f64,
    /// Fluid drawn from the source since the mission started \[m³\].
    pub consumed_volume_m3: f64,
}

/// A mission's cycles, time history and totals.
#[derive(Debug, Clone, PartialEq)]
pub struct Mission {
    /// Per-cycle totals, in order.
    pub cycles: Vec<CycleResult>,
    /// Time history.
    pub history: Vec<HistorySample>,
    /// Total useful work \[J\].
    pub output_work_j: f64,
    /// Total energy drawn from the source \[J\].
    pub source_energy_j: f64,
    /// Total hydraulic work delivered \[J\].
    pub hydraulic_work_j: f64,
    /// Mission throttled efficiency, total work over `P_source × total volume` [-].
    pub throttled_efficiency: f64,
    /// Mission integral efficiency, total work over total `∫P dV` [-].
    pub integral_efficiency: f64,
}

impl Bundle {
    /// Inverse dynamics of `cycles` for state `state` (quasi-static: the pressure at each
    /// instant is the one that holds the load at the current stroke).
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for settings out of range, an empty list of cycles or a stroke
    /// that is not positive;
    /// [`EvalError::NoSolution`] when the source cannot hold a cycle's load at its stroke.
    pub fn inverse_dynamics(
        &self,
        state: &RecruitmentState,
        cycles: &[Cycle],
        settings: &MissionSettings,
    ) -> Result<Mission, EvalError> {
        let period = validate::domain(
            "inverse_dynamics",
            "cycle_period_s",
            settings.cycle_period_s,
            f64::MIN_POSITIVE,
            f64::MAX,
        )?;
        // An empty mission has no efficiency (0/0): refuse it rather than return NaN.
        validate::domain(
            "inverse_dynamics",
            "number_of_cycles",
            cycles.len() as f64,
            1.0,
            f64::MAX,
        )?;
        // Two samples per cycle at least (the top and the bottom of the stroke); at most the
        // samples of a run (`limits::SAMPLES_PER_RUN`), since the history is kept.
        let n = validate::domain(
            "inverse_dynamics",
            "samples_per_cycle",
            settings.samples_per_cycle as f64,
            2.0,
            limits::SAMPLES_PER_RUN.max,
        )? as usize;
        let p_s = validate::domain(
            "inverse_dynamics",
            "source_pressure_pa",
            settings.source_pressure_pa,
            limits::PRESSURE_PA.min,
            limits::PRESSURE_PA.max,
        )?;
        let l0 = self.initial_length_m();
        let mut mission = Mission {
            cycles: Vec::with_capacity(cycles.len()),
            history: Vec::new(),
            output_work_j: 0.0,
            source_energy_j: 0.0,
            hydraulic_work_j: 0.0,
            throttled_efficiency: 0.0,
            integral_efficiency: 0.0,
        };
        let mut consumed = 0.0;
        let mut total_volume = 0.0;
        for (k, cycle) in cycles.iter().enumerate() {
            let op = self.operating_efficiency(
                state,
                OperatingPoint {
                    force_n: cycle.load_n,
                    stroke_m: cycle.stroke_m,
                },
                p_s,
            )?;
            let last = k + 1 == cycles.len();
            for j in 0..(if last { n + 1 } else { n }) {
                let tau = j as f64 / n as f64;
                let x = 0.5 * cycle.stroke_m * (1.0 - (2.0 * PI * tau).cos());
                let p = self.required_pressure_pa(x / l0, cycle.load_n, state, p_s)?;
                let volume = self.evaluate_state(x / l0, state, p)?.volume_m3;
                let drawn = if tau <= 0.5 { volume } else { op.volume_m3 };
                mission.history.push(HistorySample {
                    time_s: (k as f64 + tau) * period,
                    stroke_m: x,
                    load_n: cycle.load_n,
                    pressure_pa: p,
                    volume_m3: volume,
                    consumed_volume_m3: consumed + drawn,
                });
            }
            consumed += op.volume_m3;
            total_volume += op.volume_m3;
            mission.output_work_j += op.output_work_j;
            mission.hydraulic_work_j += op.hydraulic_work_j;
            mission.cycles.push(CycleResult {
                cycle: *cycle,
                peak_pressure_pa: op.required_pressure_pa,
                volume_m3: op.volume_m3,
                output_work_j: op.output_work_j,
                source_energy_j: p_s * op.volume_m3,
                hydraulic_work_j: op.hydraulic_work_j,
            });
        }
        mission.source_energy_j = p_s * total_volume;
        mission.throttled_efficiency =
            throttled_efficiency(mission.output_work_j, p_s, total_volume);
        mission.integral_efficiency =
            integral_efficiency(mission.output_work_j, mission.hydraulic_work_j);
        Ok(mission)
    }
}
