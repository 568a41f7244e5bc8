//! Metrics of a tracking run at periodic steady state: tracking error, cycle efficiency, and
//! the bandwidth found by bracketing and bisection (issue 7; reconstruction §1.12, gap 13).
//!
//! - **Periodic steady state**: the run is integrated for `settle_cycles + measure_cycles`
//!   periods; everything is measured over the last `measure_cycles` (intermittent pumping is
//!   not synchronous with the path, so several cycles are averaged).
//! - **Tracking error**: `x − x_ref` sampled `samples_per_cycle` times per measured period;
//!   the peak `|e|` and the RMS.
//! - **Cycle efficiency** `η = W_useful / E_elec` per cycle, averaged over the measured
//!   cycles. `E_elec = ∮ V I dt`; `W_useful = ∮ m g max(ẋ, 0) dt`, the potential energy
//!   gained by the load on its upstrokes (`m g x_max` for a perfectly tracked cycle), metered
//!   exactly by the load block. The potential energy returned on the downstroke is vented, so
//!   it is not counted as output. It is defined only at periodic steady state (the run
//!   completed and is sustained, below); elsewhere it is [`Undefined`] with the reason, since a
//!   draining accumulator pays part of the useful work from its charge (docs/DECISIONS.md).
//! - **Net cycle efficiency** `W_useful / (E_elec − ΔE_stored)` over the same window, with
//!   `ΔE_stored` the change of every stored energy but the load's potential energy
//!   ([`TrackingLedger::stored_change_j`](super::TrackingLedger::stored_change_j)): defined for
//!   every completed run, equal to the cycle efficiency at exact periodicity.
//! - **Sustained**: the accumulator loses at most `max_volume_deficit_fraction` of the cycle
//!   volume `V_k(x_max) − V_k(0)` per measured cycle (a pump that cannot keep up drains the
//!   accumulator cycle after cycle; a 1 L accumulator would hide that for several cycles). With intermittent pumping the energy window runs from the first to the last
//!   switch-off after settling (the accumulator is at `P_high` at both ends, so the window is
//!   exactly periodic and its cycle count need not be whole); the window is doubled (up to
//!   `max_measure_cycles`) until it holds two switch-offs, else the measured path cycles are
//!   used (a pump that never switches off did not keep up).
//! - **Tracked**: the run reaches its end (no accumulator limit, no integration failure), is
//!   sustained, and the peak error is at most `max_peak_error_fraction × x_max` (5 % by
//!   default, gap 13).
//! - **Bandwidth**: the highest frequency at which the path is tracked. From `start_hz`,
//!   doubled while tracked (or halved until tracked), then bisected geometrically until
//!   `hi/lo ≤ 1 + rel_tol`; the answer is the highest tracked frequency found. This assumes
//!   tracking fails above one frequency and holds below it.

use hybrid_ode::BackendKind;
use serde::{Deserialize, Serialize};

use super::{PumpOperation, TrackingModel, TrackingOutcome, TrackingParams};
use crate::SimError;
use crate::model::{MetricValue, Undefined, net_efficiency};
use sim_core::{ParamError, limits, validate};

/// How a periodic run is measured.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CycleSettings {
    /// Periods run before measuring.
    pub settle_cycles: usize,
    /// Periods measured (at least).
    pub measure_cycles: usize,
    /// Intermittent pumping: the measured window is doubled, up to this many periods, until it
    /// holds two switch-offs (so the energy window is a whole number of switching cycles).
    pub max_measure_cycles: usize,
    /// Error samples per measured period.
    pub samples_per_cycle: usize,
    /// Integrator relative tolerance.
    pub rtol: f64,
    /// Integrator backend (default diffsol; CVODE for the cross-check of the two).
    #[serde(default)]
    pub backend: BackendKind,
}

/// The tracking criterion and the bandwidth search.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BandwidthCriterion {
    /// Largest peak tracking error, as a fraction of the stroke, that still counts as tracked.
    pub max_peak_error_fraction: f64,
    /// Largest liquid loss of the accumulator per measured cycle, as a fraction of the cycle
    /// volume (the fluid the recruited units draw over the stroke), that still counts as
    /// periodic steady state: a supply that does not keep up drains the accumulator cycle after
    /// cycle, which a short run would hide.
    pub max_volume_deficit_fraction: f64,
    /// First frequency tried \[Hz\].
    pub start_hz: f64,
    /// Bracket limits \[Hz\]: below `min_hz` the bandwidth is reported as 0, above `max_hz` as
    /// `max_hz`.
    pub min_hz: f64,
    /// Upper bracket limit \[Hz\].
    pub max_hz: f64,
    /// Relative width at which bisection stops.
    pub rel_tol: f64,
}

/// Periods to settle or measure \[-\]: up to 10 000 (at the lowest path frequency of the
/// figures, 0.05 Hz, that is 55 hours of simulated time; more is a mistake, not a wish).
const CYCLE_COUNT_MAX: f64 = 1e4;

/// A count of periods or samples as a number, in `[min, CYCLE_COUNT_MAX]`.
fn count(name: &'static str, value: usize, min: f64) -> Result<(), ParamError> {
    validate::in_closed(name, value as f64, min, CYCLE_COUNT_MAX).map(|_| ())
}

impl CycleSettings {
    /// Checks every field: at least one measured period (and `max_measure_cycles` no fewer),
    /// at least two samples per period (a peak and an RMS need more than one point), the
    /// product of samples and measured periods within [`limits::SAMPLES_PER_RUN`], and the
    /// tolerance within [`limits::RTOL`].
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] or [`ParamError::Inconsistent`] naming the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        count("settle_cycles", self.settle_cycles, 0.0)?;
        count("measure_cycles", self.measure_cycles, 1.0)?;
        count("max_measure_cycles", self.max_measure_cycles, 1.0)?;
        count("samples_per_cycle", self.samples_per_cycle, 2.0)?;
        if self.max_measure_cycles < self.measure_cycles {
            return Err(ParamError::Inconsistent {
                name: "max_measure_cycles",
                value: self.max_measure_cycles as f64,
                reason: format!("must be at least measure_cycles = {}", self.measure_cycles),
            });
        }
        let samples = (self.max_measure_cycles * self.samples_per_cycle) as f64;
        if samples > limits::SAMPLES_PER_RUN.max {
            return Err(ParamError::Inconsistent {
                name: "samples_per_cycle",
                value: self.samples_per_cycle as f64,
                reason: format!(
                    "max_measure_cycles x samples_per_cycle = {samples} samples exceeds {}",
                    limits::SAMPLES_PER_RUN.max
                ),
            });
        }
        validate::within("rtol", self.rtol, limits::RTOL)?;
        Ok(())
    }
}

impl BandwidthCriterion {
    /// Checks every field: the error and deficit fractions in `(0, 1]` (a criterion of 0 can
    /// never be met, one above the whole stroke always is), the frequencies within
    /// [`limits::FREQUENCY`] with `min_hz <= start_hz <= max_hz`, and the bisection width
    /// positive (1 or more stops after bracketing, since a bracket spans a factor of 2).
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] or [`ParamError::Inconsistent`] naming the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        validate::in_closed(
            "max_peak_error_fraction",
            self.max_peak_error_fraction,
            f64::MIN_POSITIVE,
            1.0,
        )?;
        validate::in_closed(
            "max_volume_deficit_fraction",
            self.max_volume_deficit_fraction,
            f64::MIN_POSITIVE,
            1.0,
        )?;
        validate::within("min_hz", self.min_hz, limits::FREQUENCY)?;
        validate::within("max_hz", self.max_hz, limits::FREQUENCY)?;
        validate::in_closed("start_hz", self.start_hz, self.min_hz, self.max_hz)?;
        validate::positive("rel_tol", self.rel_tol)?;
        Ok(())
    }
}

/// What a periodic run measured.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CycleMetrics {
    /// Path frequency \[Hz\].
    pub frequency_hz: f64,
    /// Path stroke \[m\].
    pub amplitude_m: f64,
    /// Whether the run completed (no accumulator limit, no integration failure).
    pub completed: bool,
    /// Whether the supply kept up: the liquid the accumulator lost over the measured window
    /// is at most `max_volume_deficit_fraction` of the cycle volume per cycle.
    pub sustained: bool,
    /// Liquid lost by the accumulator per measured cycle, over the cycle volume [-].
    pub volume_deficit_fraction: f64,
    /// Lowest sampled accumulator pressure over the measured cycles \[Pa\].
    pub min_supply_pressure_pa: f64,
    /// Whether the path was tracked (completed, sustained and within the error criterion).
    pub tracked: bool,
    /// Peak `|x − x_ref|` over the measured cycles \[m\].
    pub peak_error_m: f64,
    /// RMS of `x − x_ref` over the measured cycles \[m\].
    pub rms_error_m: f64,
    /// Electrical energy per cycle \[J\].
    pub electrical_energy_per_cycle_j: f64,
    /// Useful work per cycle \[J\].
    pub useful_work_per_cycle_j: f64,
    /// Cycle efficiency [-], defined at periodic steady state only (module docs).
    pub efficiency: MetricValue,
    /// Net cycle efficiency [-], defined for every completed run (module docs).
    pub net_efficiency: MetricValue,
    /// Relative ledger residual of the whole run [-].
    pub ledger_relative_residual: f64,
    /// Integrator steps of the run.
    pub n_steps: usize,
    /// Events of the run.
    pub n_events: usize,
}

/// Runs `params` to periodic steady state and measures it (module docs).
///
/// # Errors
/// [`SimError::Param`] or [`SimError::Build`] for invalid parameters, settings or criterion.
/// An integration failure is not an error: it gives a run that did not complete.
pub fn cycle_metrics(
    params: &TrackingParams,
    settings: &CycleSettings,
    criterion: &BandwidthCriterion,
) -> Result<CycleMetrics, SimError> {
    settings.validate()?;
    criterion.validate()?;
    let intermittent = params.operation == PumpOperation::Intermittent;
    let mut s = *settings;
    loop {
        let (m, switch_offs) = periodic_run(params, &s, criterion)?;
        if !intermittent
            || switch_offs >= 2
            || !m.completed
            || s.measure_cycles >= settings.max_measure_cycles
        {
            return Ok(m);
        }
        s.measure_cycles = (2 * s.measure_cycles).min(settings.max_measure_cycles);
    }
}

/// One periodic run with `settings.measure_cycles` measured cycles; also returns the number
/// of switch-offs in the measured window.
fn periodic_run(
    params: &TrackingParams,
    settings: &CycleSettings,
    criterion: &BandwidthCriterion,
) -> Result<(CycleMetrics, usize), SimError> {
    let model = TrackingModel::new(params)?;
    let path = params.load.path;
    let period = path.period_s();
    let t_a = period * settings.settle_cycles as f64;
    let n = settings.measure_cycles * settings.samples_per_cycle;
    let t_end = t_a + period * settings.measure_cycles as f64;
    let times: Vec<f64> = (0..=n)
        .map(|k| t_a + (t_end - t_a) * k as f64 / n as f64)
        .collect();
    let config = model
        .default_config(settings.rtol)
        .with_backend(settings.backend);
    let failed = CycleMetrics {
        frequency_hz: path.frequency_hz,
        amplitude_m: path.amplitude_m,
        completed: false,
        sustained: false,
        volume_deficit_fraction: 0.0,
        min_supply_pressure_pa: 0.0,
        tracked: false,
        peak_error_m: f64::INFINITY,
        rms_error_m: f64::INFINITY,
        electrical_energy_per_cycle_j: 0.0,
        useful_work_per_cycle_j: 0.0,
        efficiency: MetricValue::Undefined(Undefined::DidNotComplete),
        net_efficiency: MetricValue::Undefined(Undefined::DidNotComplete),
        ledger_relative_residual: 0.0,
        n_steps: 0,
        n_events: 0,
    };
    let run = match model.run(t_end, &times, &config) {
        Ok(run) => run,
        Err(SimError::Integration { .. } | SimError::Eval(_)) => return Ok((failed, 0)),
        Err(e) => return Err(e),
    };
    let stats = run.trajectory.stats;
    let mut out = CycleMetrics {
        ledger_relative_residual: run.ledger.relative_residual(),
        n_steps: stats.n_steps,
        n_events: stats.n_events,
        ..failed
    };
    let samples = &run.trajectory.samples;
    if run.outcome != TrackingOutcome::Completed || samples.len() != times.len() {
        return Ok((out, 0));
    }
    let pos = model.position_index();
    let (mut peak, mut sum_sq, mut p_min) = (0.0_f64, 0.0, f64::INFINITY);
    for s in samples {
        let e = s.x[pos] - path.reference(s.t_s).0;
        peak = peak.max(e.abs());
        sum_sq += e * e;
        p_min = p_min.min(
            model
                .point(s.t_s, &s.x, &s.mode)?
                .accumulator_gauge_pressure_pa,
        );
    }
    out.min_supply_pressure_pa = p_min;
    let (first, last) = (&samples[0], &samples[samples.len() - 1]);
    // Intermittent pumping: measure the energy between the first and the last switch-off in
    // the window, where the accumulator is at P_high both times (exactly periodic).
    let switch = model
        .scenario()
        .guard_index("pressure_switch", "switch")
        .map(hybrid_ode::EventKind::Guard);
    let motor = model.slots().motor_switch;
    let offs: Vec<&hybrid_ode::EventRecord> = run
        .trajectory
        .events
        .iter()
        .filter(|e| {
            e.t_s > t_a
                && Some(e.event) == switch
                && motor.is_some_and(|m| m.get(&e.new_mode) == hydraulics::MotorSwitch::Off.code())
        })
        .collect();
    let (x_a, x_b, cycles) = match (offs.first(), offs.last()) {
        (Some(a), Some(b)) if offs.len() >= 2 => (&a.x_after, &b.x_after, (b.t_s - a.t_s) / period),
        _ => (&first.x, &last.x, settings.measure_cycles as f64),
    };
    let ledger = model.ledger(x_a, x_b)?;
    // Liquid the accumulator lost over the window, against what the pump must resupply.
    let gas = model.gas_volume_index();
    let level = x_b[model.level_index()];
    let cycle_volume = model.load().volume_m3(path.amplitude_m, level)?;
    let deficit = (x_b[gas] - x_a[gas]) / (cycles * cycle_volume);
    out.completed = true;
    out.volume_deficit_fraction = deficit;
    out.sustained = deficit <= criterion.max_volume_deficit_fraction;
    out.peak_error_m = peak;
    out.rms_error_m = (sum_sq / samples.len() as f64).sqrt();
    out.tracked = out.sustained && peak <= criterion.max_peak_error_fraction * path.amplitude_m;
    out.electrical_energy_per_cycle_j = ledger.electrical_input_j / cycles;
    out.useful_work_per_cycle_j = ledger.lift_work_j / cycles;
    out.efficiency = if !out.sustained {
        MetricValue::Undefined(Undefined::NoPeriodicSteadyState)
    } else if ledger.electrical_input_j > 0.0 {
        MetricValue::Defined(ledger.lift_work_j / ledger.electrical_input_j)
    } else {
        MetricValue::Undefined(Undefined::NoEnergyIn)
    };
    out.net_efficiency = net_efficiency(
        ledger.lift_work_j,
        ledger.electrical_input_j,
        ledger.stored_change_j(),
    );
    Ok((out, offs.len()))
}

/// Result of a bandwidth search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Bandwidth {
    /// Highest tracked frequency found \[Hz\] (0 if none at or above `min_hz`).
    pub bandwidth_hz: f64,
    /// Lowest untracked frequency found above it \[Hz\] (infinite if `max_hz` was tracked).
    pub first_failure_hz: f64,
    /// Metrics at the bandwidth (absent when it is 0).
    pub at_bandwidth: Option<CycleMetrics>,
    /// Periodic runs made.
    pub n_runs: usize,
}

/// Bandwidth of `params` at its path stroke (module docs); `params.load.path.frequency_hz`
/// is replaced by the search.
///
/// # Errors
/// As [`cycle_metrics`].
pub fn bandwidth(
    params: &TrackingParams,
    settings: &CycleSettings,
    criterion: &BandwidthCriterion,
) -> Result<Bandwidth, SimError> {
    let mut n_runs = 0;
    let mut eval = |f: f64| -> Result<CycleMetrics, SimError> {
        let mut p = params.clone();
        p.load.path.frequency_hz = f;
        n_runs += 1;
        cycle_metrics(&p, settings, criterion)
    };
    let mut f = criterion.start_hz;
    let mut m = eval(f)?;
    let (mut lo, mut hi): (Option<(f64, CycleMetrics)>, f64);
    if m.tracked {
        lo = Some((f, m));
        hi = f64::INFINITY;
        while f < criterion.max_hz {
            f = (2.0 * f).min(criterion.max_hz);
            m = eval(f)?;
            if m.tracked {
                lo = Some((f, m));
            } else {
                hi = f;
                break;
            }
        }
    } else {
        hi = f;
        lo = None;
        while f > criterion.min_hz {
            f = (0.5 * f).max(criterion.min_hz);
            m = eval(f)?;
            if m.tracked {
                lo = Some((f, m));
                break;
            }
            hi = f;
        }
    }
    if let Some((mut f_lo, mut m_lo)) = lo {
        while hi.is_finite() && hi / f_lo > 1.0 + criterion.rel_tol {
            let mid = (f_lo * hi).sqrt();
            let m_mid = eval(mid)?;
            if m_mid.tracked {
                f_lo = mid;
                m_lo = m_mid;
            } else {
                hi = mid;
            }
        }
        lo = Some((f_lo, m_lo));
    }
    Ok(Bandwidth {
        bandwidth_hz: lo.map_or(0.0, |(f, _)| f),
        first_failure_hz: hi,
        at_bandwidth: lo.map(|(_, m)| m),
        n_runs,
    })
}
