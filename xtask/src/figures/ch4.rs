//! Chapter IV figures: a hanging load tracking a path on a SEMU or an AVR bundle, powered by
//! continuous, intermittent or variable-displacement pumping (`coupled_sim::tracking`).
//!
//! Every figure reads the same four parameter files (the Table 3 motor, `ch4_supply.json`,
//! `ch4_avr_bundle.json`, `ch4_tracking.json`). The efficiency maps (Figs 47–52) are 24
//! frequencies x 12 strain amplitudes (issue 18; they dominate the full run's time, measured in
//! docs/reproduction.md); the line figures' grids are coarser; the notes of each figure say
//! which.

use coupled_sim::tracking::analytic::{LevelLimit, MotorPumpPoint, motor_pump_point, steady_limit};
use coupled_sim::tracking::metrics::{
    BandwidthCriterion, CycleMetrics, CycleSettings, bandwidth, cycle_metrics,
};
use coupled_sim::tracking::{
    Actuator, PumpOperation, TrackedLoad, TrackingCase, TrackingModel, TrackingParams,
};
use coupled_sim::{MetricValue, Undefined};
use dc_motor::{DcMotor, DcMotorParams};
use hydraulics::SupplyParams;
use recruitment::{Bundle, BundleParams};
use sim_core::{Signal, units};

use super::heatmap;
use super::inputs::{column, linspace, load_params};
use super::status::cells;
use super::{Claim, FigureCtx, Verdict};
use crate::XtaskError;

/// Strain amplitudes (x_max / l0) of the dynamic bandwidth tables (each a bracketing and
/// bisection search) and of the quick-mode maps.
const BANDWIDTH_STRAINS: [f64; 4] = [0.05, 0.10, 0.15, 0.20];

/// Strain amplitudes of a full-resolution map: 2.5 % to 30 % every 2.5 % (12, issue 18; the
/// range of Fig. 43's strain axis, and it holds [`BANDWIDTH_STRAINS`]).
fn map_strains() -> Vec<f64> {
    (1..=12).map(|k| 0.025 * f64::from(k)).collect()
}

/// Frequencies of a full-resolution map: 24 log-spaced over the bandwidth search range of
/// `criterion` (0.05–8 Hz in ch4_tracking.json), so every bandwidth the search can find lies
/// on the map.
fn map_frequencies(criterion: &BandwidthCriterion) -> Vec<f64> {
    let (lo, hi, n) = (criterion.min_hz, criterion.max_hz, 24);
    // lo (hi/lo)^t, with the ends exactly the file's numbers (not exp(ln 0.05)).
    (0..n)
        .map(|k| match k {
            0 => lo,
            k if k == n - 1 => hi,
            k => lo * (hi / lo).powf(k as f64 / (n - 1) as f64),
        })
        .collect()
}

/// The Chapter IV inputs, read once per figure.
struct Setup {
    motor: DcMotorParams,
    supply: SupplyParams,
    bundle: BundleParams,
    case: TrackingCase,
}

fn setup(ctx: &mut FigureCtx) -> Result<Setup, XtaskError> {
    Ok(Setup {
        motor: load_params(ctx, "motor", "table3_motor.json")?,
        supply: load_params(ctx, "supply", "ch4_supply.json")?,
        bundle: load_params(ctx, "bundle", "ch4_avr_bundle.json")?,
        case: load_params(ctx, "case", "ch4_tracking.json")?,
    })
}

impl Setup {
    /// Run parameters at load `ratio`, stroke `strain × l0` and frequency `frequency_hz`.
    fn params(
        &self,
        actuator: Actuator,
        configuration: PumpOperation,
        ratio: f64,
        strain: f64,
        frequency_hz: f64,
    ) -> Result<TrackingParams, XtaskError> {
        let mut p = self
            .case
            .params(
                &self.motor,
                &self.supply,
                &self.bundle,
                actuator,
                configuration,
                ratio,
            )
            .map_err(XtaskError::model)?;
        p.load.path.amplitude_m = strain * self.length_m();
        p.load.path.frequency_hz = frequency_hz;
        Ok(p)
    }

    fn nominal(
        &self,
        actuator: Actuator,
        configuration: PumpOperation,
    ) -> Result<TrackingParams, XtaskError> {
        let path = self.case.path;
        self.params(
            actuator,
            configuration,
            self.case.nominal_load_ratio,
            path.amplitude_m / self.length_m(),
            path.frequency_hz,
        )
    }

    fn length_m(&self) -> f64 {
        self.bundle.units[0].muscle.geometry.initial_length_m
    }

    fn source_pressure_pa(&self) -> f64 {
        self.supply.relief.set_gauge_pressure_pa
    }

    /// Periodic-run settings: the case's, or one settling and one measured cycle (at most 4 for
    /// intermittent pumping) in quick mode.
    fn settings(&self, ctx: &FigureCtx) -> CycleSettings {
        ctx.resolution(
            CycleSettings {
                settle_cycles: 1,
                measure_cycles: 1,
                max_measure_cycles: 4,
                samples_per_cycle: 16,
                ..self.case.cycles
            },
            self.case.cycles,
        )
    }

    /// The bandwidth search: the case's, or bracketing only (no bisection) in quick mode.
    fn criterion(&self, ctx: &FigureCtx) -> BandwidthCriterion {
        ctx.resolution(
            BandwidthCriterion {
                rel_tol: 1.0,
                ..self.case.criterion
            },
            self.case.criterion,
        )
    }

    /// Motor and pump at pressure `pressure_pa` with displacement `displacement_m3_per_rev`.
    fn pump(
        &self,
        displacement_m3_per_rev: f64,
        pressure_pa: f64,
    ) -> Result<MotorPumpPoint, XtaskError> {
        let motor = DcMotor::new(self.motor.clone())?;
        Ok(motor_pump_point(
            &motor,
            self.case.voltage_v,
            displacement_m3_per_rev,
            pressure_pa,
        )?)
    }

    fn source_pump(&self) -> Result<MotorPumpPoint, XtaskError> {
        self.pump(
            self.supply.pump.displacement_m3_per_rev,
            self.source_pressure_pa(),
        )
    }
}

fn tracked_load(p: &TrackingParams) -> Result<TrackedLoad, XtaskError> {
    Ok(TrackedLoad::new(
        Bundle::new(p.actuator.clone())?,
        p.load.clone(),
    )?)
}

fn flag(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

fn label(actuator: Actuator, configuration: PumpOperation) -> String {
    let a = match actuator {
        Actuator::Semu => "semu",
        Actuator::Avr => "avr",
    };
    format!("{a}_{}", configuration.label())
}

/// Fig. 35: normalised force `F / F_bl,SEMU` against strain at the source pressure for the
/// SEMU and every AVR recruitment level.
pub(crate) fn fig35(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let s = setup(ctx)?;
    let p = s.nominal(Actuator::Avr, PumpOperation::Continuous)?;
    let avr = tracked_load(&p)?;
    let semu =
        Bundle::new(coupled_sim::tracking::semu_params(&s.bundle).map_err(XtaskError::model)?)?;
    let p_s = s.source_pressure_pa();
    let f_bl = semu.blocked_force_n(&semu.all_recruited(), p_s)?;
    let eps_max = 0.35;
    let mut columns = vec![
        Signal::new("strain", "-"),
        Signal::new("normalised_force_semu", "-"),
    ];
    let names: Vec<String> = (1..=avr.ladder().len())
        .map(|k| format!("normalised_force_avr_{k}_muscles"))
        .collect();
    let counts: Vec<u32> = avr
        .ladder()
        .iter()
        .map(|st| {
            avr.bundle()
                .units()
                .iter()
                .enumerate()
                .filter(|(i, _)| st.is_recruited(*i))
                .map(|(_, u)| u.muscle_count())
                .sum()
        })
        .collect();
    if counts.iter().enumerate().any(|(i, &c)| c as usize != i + 1) {
        return Err(XtaskError::Invalid(
            "fig35 expects a ladder of 1..n muscles (units of 1, 2, 4)".into(),
        ));
    }
    for n in &names {
        columns.push(column(n.clone(), "-"));
    }
    let mut rows = Vec::new();
    for eps in linspace(0.0, eps_max, ctx.resolution(8, 71)) {
        let mut row = vec![eps, semu.evaluate_pvr(eps, p_s)?.force_n / f_bl];
        for st in avr.ladder() {
            row.push(avr.bundle().evaluate_state(eps, st, p_s)?.force_n / f_bl);
        }
        rows.push(row);
    }
    ctx.table("force", &columns, &rows)?;
    ctx.value("semu_blocked_force", "N", f_bl)?;
    ctx.value(
        "avr_blocked_force",
        "N",
        avr.bundle()
            .blocked_force_n(&avr.bundle().all_recruited(), p_s)?,
    )?;
    ctx.value(
        "semu_free_strain",
        "-",
        semu.free_strain(&semu.all_recruited(), p_s)?,
    )?;
    ctx.value(
        "avr_free_strain",
        "-",
        avr.bundle()
            .free_strain(&avr.bundle().all_recruited(), p_s)?,
    )?;
    ctx.note(format!(
        "forces at the {:.0} kPa source pressure, normalised by the SEMU's blocked force; AVR \
         levels by recruited muscle count (units of 1, 2 and 4 muscles, unrecruited units vented); \
         the SEMU (r = sqrt(7) r0, same 0.5 mm bladder) has a slightly lower threshold than the \
         7-muscle bundle, hence a slightly larger blocked force",
        p_s / units::KPA
    ));
    Ok(())
}

/// Time response of one actuator and configuration on the nominal path (Figs 38, 39, 41, 42).
fn time_response(
    ctx: &mut FigureCtx,
    actuator: Actuator,
    configuration: PumpOperation,
) -> Result<CycleMetrics, XtaskError> {
    let s = setup(ctx)?;
    let p = s.nominal(actuator, configuration)?;
    ctx.input("scenario", &p)?;
    let model = TrackingModel::new(&p).map_err(XtaskError::model)?;
    let period = p.load.path.period_s();
    let cycles = 4.0;
    let t_end = cycles * period;
    let n = ctx.resolution(32, 400);
    let times: Vec<f64> = linspace(0.0, t_end, n + 1).collect();
    let config = model.default_config(1e-8);
    ctx.input("solver", &config)?;
    let run = model
        .run(t_end, &times, &config)
        .map_err(XtaskError::model)?;
    ctx.stats("solver", &run.trajectory.stats)?;
    let mut rows = Vec::with_capacity(run.trajectory.samples.len());
    for smp in &run.trajectory.samples {
        let pt = model.point(smp.t_s, &smp.x, &smp.mode)?;
        rows.push([
            smp.t_s,
            pt.reference_m,
            pt.position_m,
            pt.accumulator_gauge_pressure_pa,
            pt.muscle_gauge_pressure_pa,
            pt.shaft_speed_rad_per_s,
            pt.armature_current_a,
            pt.recruited_muscles,
        ]);
    }
    ctx.table(
        "response",
        &[
            Signal::new("time", "s"),
            Signal::new("reference_position", "m"),
            Signal::new("position", "m"),
            Signal::new("accumulator_gauge_pressure", "Pa"),
            Signal::new("muscle_gauge_pressure", "Pa"),
            Signal::new("speed", "rad/s"),
            Signal::new("current", "A"),
            Signal::new("recruited_muscles", "-"),
        ],
        &rows,
    )?;
    ctx.value(
        "ledger_relative_residual",
        "-",
        run.ledger.relative_residual(),
    )?;
    ctx.value("electrical_input", "J", run.ledger.electrical_input_j)?;
    ctx.value("mass", "kg", p.load.mass_kg)?;
    let m = cycle_metrics(&p, &s.settings(ctx), &s.criterion(ctx)).map_err(XtaskError::model)?;
    ctx.simulations(2);
    ctx.value("peak_tracking_error", "m", m.peak_error_m)?;
    ctx.value("rms_tracking_error", "m", m.rms_error_m)?;
    let [eta, code] = cells(m.efficiency);
    ctx.value("cycle_efficiency_status", "-", code)?;
    if eta.is_finite() {
        ctx.value("cycle_efficiency", "-", eta)?;
    }
    if let Some(net) = m.net_efficiency.defined() {
        ctx.value("net_cycle_efficiency", "-", net)?;
    }
    ctx.value(
        "electrical_energy_per_cycle",
        "J",
        m.electrical_energy_per_cycle_j,
    )?;
    ctx.value("useful_work_per_cycle", "J", m.useful_work_per_cycle_j)?;
    ctx.note(format!(
        "{} over 4 periods of the nominal path (f = {} Hz, x_max = {} m, mg/F_bl = {}), rtol \
         1e-8, from the Table 8 reading of section 2.7 (accumulator charged, motor at its steady \
         state when it runs continuously); tracking error and cycle efficiency from a separate \
         periodic run ({} settling + {} measured cycles); useful work = potential energy gained \
         on upstrokes",
        label(actuator, configuration),
        p.load.path.frequency_hz,
        p.load.path.amplitude_m,
        s.case.nominal_load_ratio,
        s.settings(ctx).settle_cycles,
        s.settings(ctx).measure_cycles,
    ));
    Ok(m)
}

/// Fig. 38: SEMU, continuous pumping, nominal path; claim T28.
pub(crate) fn fig38(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let m = time_response(ctx, Actuator::Semu, PumpOperation::Continuous)?;
    let fraction = m.peak_error_m / m.amplitude_m;
    ctx.claim(Claim {
        id: "T28",
        text: "Ch. IV example: prescribed path at f = 0.25 Hz, x_max = 0.018 m, mg/F_bl = 0.24 \
               (SEMU, continuous pump)",
        dissertation_value: Some(0.25),
        model_value: Some(m.frequency_hz),
        unit: "Hz",
        criterion: format!(
            "the SEMU with continuous pumping tracks the example path at periodic steady state: \
             peak error {:.2e} of x_max (criterion 5 %), supply sustained: {}",
            fraction, m.sustained
        ),
        verdict: Verdict::of(m.tracked),
        calibrated: false,
        basis: "pump displacement sized so the SEMU's flow limit at 0.018 m is just above \
                0.25 Hz (data/params/ch4_supply.json); bundle, motor and controller assumed \
                (Tables 6-8 missing)",
    })
}

/// Fig. 39: the AVR counterpart of Fig. 38.
pub(crate) fn fig39(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    time_response(ctx, Actuator::Avr, PumpOperation::Continuous).map(|_| ())
}

/// Fig. 41: SEMU, intermittent pumping.
pub(crate) fn fig41(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    time_response(ctx, Actuator::Semu, PumpOperation::Intermittent).map(|_| ())
}

/// Fig. 42: AVR, intermittent pumping.
pub(crate) fn fig42(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    time_response(ctx, Actuator::Avr, PumpOperation::Intermittent).map(|_| ())
}

/// The analytic limit of `actuator` at `strain` and load `ratio`.
fn analytic_at(
    s: &Setup,
    actuator: Actuator,
    ratio: f64,
    strain: f64,
    pump: &MotorPumpPoint,
) -> Result<(LevelLimit, f64, f64), XtaskError> {
    let p = s.params(actuator, PumpOperation::Continuous, ratio, strain, 0.25)?;
    let limit = steady_limit(&tracked_load(&p)?, pump)?;
    Ok((limit.best, limit.bandwidth_hz, limit.efficiency_bound))
}

/// Fig. 43: analytic bandwidth limits against strain amplitude (flow-, force- and
/// stroke-limited), mg/F_bl = 0.24; claim T29.
pub(crate) fn fig43(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let s = setup(ctx)?;
    let pump = s.source_pump()?;
    ctx.input("pump", &pump)?;
    let ratio = s.case.nominal_load_ratio;
    let strains: Vec<f64> = linspace(0.01, 0.30, ctx.resolution(4, 30)).collect();
    let rows = ctx.sweep(&strains, |&eps| {
        let (semu, semu_bw, _) = analytic_at(&s, Actuator::Semu, ratio, eps, &pump)?;
        let (avr, avr_bw, _) = analytic_at(&s, Actuator::Avr, ratio, eps, &pump)?;
        let stroke = eps * s.length_m();
        Ok([
            eps,
            semu.flow_limited_hz,
            semu.force_limited_hz,
            flag(stroke <= semu.stroke_limit_m),
            semu_bw,
            avr.flow_limited_hz,
            avr.force_limited_hz,
            flag(stroke <= avr.stroke_limit_m),
            avr_bw,
            f64::from(avr.recruited_muscles),
        ])
    })?;
    ctx.table(
        "limits",
        &[
            Signal::new("strain_amplitude", "-"),
            Signal::new("bandwidth_flow_limit_semu", "Hz"),
            Signal::new("bandwidth_force_limit_semu", "Hz"),
            Signal::new("stroke_feasible_semu", "-"),
            Signal::new("bandwidth_semu", "Hz"),
            Signal::new("bandwidth_flow_limit_avr", "Hz"),
            Signal::new("bandwidth_force_limit_avr", "Hz"),
            Signal::new("stroke_feasible_avr", "-"),
            Signal::new("bandwidth_avr", "Hz"),
            Signal::new("recruited_muscles_avr", "-"),
        ],
        &rows,
    )?;
    let l0 = s.length_m();
    let (semu, _, _) = analytic_at(&s, Actuator::Semu, ratio, 0.15, &pump)?;
    ctx.value("semu_stroke_limit_strain", "-", semu.stroke_limit_m / l0)?;
    // T29: the three loads of the study, at the nominal stroke and at 5 % strain.
    let mut feasible = 0;
    let mut nominal_feasible = 0;
    for &r in &s.case.load_ratios {
        let eps = s.case.path.amplitude_m / l0;
        let (_, bw_semu, _) = analytic_at(&s, Actuator::Semu, r, eps, &pump)?;
        let (_, bw_avr, _) = analytic_at(&s, Actuator::Avr, r, eps, &pump)?;
        ctx.value(&format!("semu_bandwidth_load_{}", tag(r)), "Hz", bw_semu)?;
        ctx.value(&format!("avr_bandwidth_load_{}", tag(r)), "Hz", bw_avr)?;
        let small = BANDWIDTH_STRAINS[0];
        let (_, small_semu, _) = analytic_at(&s, Actuator::Semu, r, small, &pump)?;
        let (_, small_avr, _) = analytic_at(&s, Actuator::Avr, r, small, &pump)?;
        if small_semu.max(small_avr) > 0.0 {
            feasible += 1;
        }
        if bw_semu.max(bw_avr) > 0.0 {
            nominal_feasible += 1;
        }
    }
    let n_loads = s.case.load_ratios.len();
    ctx.claim(Claim {
        id: "T29",
        text: "loads studied: mg/F_bl = 0.035, 0.24, 0.54",
        dissertation_value: Some(3.0),
        model_value: Some(f64::from(feasible)),
        unit: "-",
        criterion: format!(
            "the three loads of ch4_tracking.json ({:?}) are run in Figs 43-52; each is a working \
             point of the model: positive analytic bandwidth at 5 % strain \
             for the SEMU or the AVR ({feasible} of {n_loads}; model_value counts them). At the \
             nominal x_max = 0.018 m (15 %) only {nominal_feasible} of them are: the 0.54 load \
             is stroke-limited there (its largest strain at 450 kPa is below 15 %)",
            s.case.load_ratios
        ),
        verdict: Verdict::of(feasible == 3 && n_loads == 3),
        calibrated: false,
        basis: "loads from the captions; F_bl of the SEMU at 450 kPa (data/params/ch4_avr_bundle.json)",
    })?;
    ctx.note(
        "analytic steady-state limits (section 1.12) at the source pressure: flow-limited \
         frequency = steady pump flow / cycle volume of the level, force-limited = largest f whose \
         feedforward valve pressure along the path stays below the source pressure (1000 Hz means \
         never), stroke-feasible = the level holds mg at the stroke at the source pressure; the \
         AVR columns are for the level with the highest bandwidth; bandwidth 0 = stroke-limited",
    );
    Ok(())
}

fn tag(ratio: f64) -> String {
    format!("{:03.0}", ratio * 1000.0)
}

/// Fig. 44: analytic steady-state solution against dynamic simulation, SEMU, mg/F_bl = 0.24,
/// x_max = 0.018 m: cycle efficiency against frequency and the bandwidth; claim T30.
pub(crate) fn fig44(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let s = setup(ctx)?;
    let pump = s.source_pump()?;
    ctx.input("pump", &pump)?;
    let base = s.nominal(Actuator::Semu, PumpOperation::Continuous)?;
    let load = tracked_load(&base)?;
    let limit = steady_limit(&load, &pump)?;
    let w = load.weight_n() * base.load.path.amplitude_m;
    let freqs: Vec<f64> = ctx.resolution(vec![0.1, 0.25], linspace(0.05, 0.35, 7).collect());
    let (settings, criterion) = (s.settings(ctx), s.criterion(ctx));
    let confs = [PumpOperation::Continuous, PumpOperation::Intermittent];
    let points: Vec<(f64, PumpOperation)> = freqs
        .iter()
        .flat_map(|&f| confs.iter().map(move |&c| (f, c)))
        .collect();
    let metrics = ctx.sweep(&points, |&(f, c)| {
        let mut p = s.nominal(Actuator::Semu, c)?;
        p.load.path.frequency_hz = f;
        cycle_metrics(&p, &settings, &criterion).map_err(XtaskError::model)
    })?;
    let motor = DcMotor::new(s.motor.clone())?;
    let mut rows = Vec::new();
    let mut bound_ok = true;
    for (i, &f) in freqs.iter().enumerate() {
        let (mc, mi) = (&metrics[2 * i], &metrics[2 * i + 1]);
        let within = f <= limit.bandwidth_hz;
        for m in [mc, mi] {
            if m.tracked {
                let at = motor_pump_point(
                    &motor,
                    s.case.voltage_v,
                    s.supply.pump.displacement_m3_per_rev,
                    m.min_supply_pressure_pa,
                )?;
                // Tracked runs are at periodic steady state, so their efficiency is defined.
                let bound = steady_limit(&load, &at)?.efficiency_bound;
                bound_ok &= m.efficiency.defined().is_some_and(|eta| eta <= bound);
            }
        }
        let [dc, dc_code] = cells(mc.efficiency);
        let [di, di_code] = cells(mi.efficiency);
        // Above the analytic bandwidth the steady cycle needs more flow than the pump gives:
        // the analytic model has no periodic steady state there, so no efficiency.
        let analytic = |eta: f64| {
            cells(if within {
                MetricValue::Defined(eta)
            } else {
                MetricValue::Undefined(Undefined::NoPeriodicSteadyState)
            })
        };
        let [ac, ac_code] = analytic(w * f / pump.electrical_power_w);
        let [ai, ai_code] = analytic(limit.efficiency_bound);
        rows.push([
            f,
            ac,
            ai,
            dc,
            di,
            flag(mc.tracked),
            flag(mi.tracked),
            ac_code,
            ai_code,
            dc_code,
            di_code,
        ]);
    }
    ctx.table(
        "efficiency",
        &[
            Signal::new("frequency", "Hz"),
            Signal::new("efficiency_analytic_continuous", "-"),
            Signal::new("efficiency_analytic_intermittent", "-"),
            Signal::new("efficiency_dynamic_continuous", "-"),
            Signal::new("efficiency_dynamic_intermittent", "-"),
            Signal::new("tracked_continuous", "-"),
            Signal::new("tracked_intermittent", "-"),
            Signal::new("efficiency_analytic_continuous_status", "-"),
            Signal::new("efficiency_analytic_intermittent_status", "-"),
            Signal::new("efficiency_dynamic_continuous_status", "-"),
            Signal::new("efficiency_dynamic_intermittent_status", "-"),
        ],
        &rows,
    )?;
    let bws = ctx.sweep(&confs, |&c| {
        bandwidth(&s.nominal(Actuator::Semu, c)?, &settings, &criterion).map_err(XtaskError::model)
    })?;
    ctx.value("analytic_bandwidth", "Hz", limit.bandwidth_hz)?;
    ctx.value("analytic_efficiency_bound", "-", limit.efficiency_bound)?;
    ctx.value("dynamic_bandwidth_continuous", "Hz", bws[0].bandwidth_hz)?;
    ctx.value("dynamic_bandwidth_intermittent", "Hz", bws[1].bandwidth_hz)?;
    let ratio = bws[0].bandwidth_hz / limit.bandwidth_hz;
    let close = (ratio - 1.0).abs() <= 0.1;
    ctx.claim(Claim {
        id: "T30",
        text: "the analytic steady-state upper limit overlays the dynamic-simulation results",
        dissertation_value: None,
        model_value: Some(ratio),
        unit: "-",
        criterion: format!(
            "SEMU, mg/F_bl = 0.24, x_max = 0.018 m: dynamic bandwidth (continuous) / analytic \
             bandwidth = {ratio:.3} (model_value; within 10 %: {close}, bisection resolution {} \
             in frequency), intermittent {:.3} Hz vs {:.3} Hz; every tracked dynamic cycle \
             efficiency at or below eta* = eta_act eta_mp evaluated at the run's lowest \
             accumulator pressure: {bound_ok}",
            criterion.rel_tol, bws[1].bandwidth_hz, limit.bandwidth_hz
        ),
        verdict: Verdict::of(close && bound_ok),
        calibrated: false,
        basis: "assumed bundle, supply and controller (data/params/ch4_*.json); motor Table 3",
    })?;
    ctx.note(
        "analytic curves (section 1.12): continuous eta = m g x_max f / (V I_ss) with the motor \
         at the relief pressure, intermittent eta* = eta_act eta_mp (start-up neglected), both \
         up to the analytic bandwidth (0 beyond); dynamic points from periodic runs; the \
         dynamic intermittent efficiency exceeds the analytic line because the accumulator \
         delivers between 405 and 450 kPa, below the source pressure the formula assumes",
    );
    Ok(())
}

/// Fig. 45: operating limits of the SEMU and the AVR in the (strain, frequency) plane,
/// continuous pumping, mg/F_bl = 0.24: analytic boundary and dynamic bandwidth.
pub(crate) fn fig45(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let s = setup(ctx)?;
    let pump = s.source_pump()?;
    let ratio = s.case.nominal_load_ratio;
    let strains: Vec<f64> = linspace(0.01, 0.30, ctx.resolution(4, 30)).collect();
    let rows = ctx.sweep(&strains, |&eps| {
        Ok([
            eps,
            analytic_at(&s, Actuator::Semu, ratio, eps, &pump)?.1,
            analytic_at(&s, Actuator::Avr, ratio, eps, &pump)?.1,
        ])
    })?;
    ctx.table(
        "analytic",
        &[
            Signal::new("strain_amplitude", "-"),
            Signal::new("semu_bandwidth", "Hz"),
            Signal::new("avr_bandwidth", "Hz"),
        ],
        &rows,
    )?;
    let (settings, criterion) = (s.settings(ctx), s.criterion(ctx));
    let bw_strains: Vec<f64> = ctx.resolution(vec![0.10], BANDWIDTH_STRAINS.to_vec());
    let points: Vec<(f64, Actuator)> = bw_strains
        .iter()
        .flat_map(|&e| [(e, Actuator::Semu), (e, Actuator::Avr)])
        .collect();
    let bws = ctx.sweep(&points, |&(eps, a)| {
        let p = s.params(a, PumpOperation::Continuous, ratio, eps, 0.25)?;
        bandwidth(&p, &settings, &criterion).map_err(XtaskError::model)
    })?;
    let rows: Vec<[f64; 3]> = bw_strains
        .iter()
        .enumerate()
        .map(|(i, &e)| [e, bws[2 * i].bandwidth_hz, bws[2 * i + 1].bandwidth_hz])
        .collect();
    ctx.table(
        "dynamic",
        &[
            Signal::new("strain_amplitude", "-"),
            Signal::new("semu_bandwidth", "Hz"),
            Signal::new("avr_bandwidth", "Hz"),
        ],
        &rows,
    )?;
    ctx.value(
        "dynamic_runs",
        "-",
        bws.iter().map(|b| b.n_runs as f64).sum(),
    )?;
    ctx.note(
        "below each curve the path is tracked: analytic boundary (section 1.12) at the source \
         pressure, dynamic bandwidth from bracketing and bisection (5 % peak error, sustained \
         supply; quick mode brackets only); bandwidth 0 = not tracked at 0.05 Hz (stroke-limited)",
    );
    Ok(())
}

/// Fig. 46: (a) analytic bandwidth and (b) efficiency bound against pump displacement for
/// three strains, SEMU, mg/F_bl = 0.24.
pub(crate) fn fig46(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let s = setup(ctx)?;
    let ratio = s.case.nominal_load_ratio;
    let strains = [0.05, 0.10, 0.15];
    let displacements: Vec<f64> = linspace(0.1, 1.0, ctx.resolution(3, 19))
        .map(|d| d * units::CM3)
        .collect();
    let rows = ctx.sweep(&displacements, |&d| {
        let pump = s.pump(d, s.source_pressure_pa())?;
        let mut row = vec![d];
        let mut etas = Vec::new();
        for &eps in &strains {
            let (_, bw, eta) = analytic_at(&s, Actuator::Semu, ratio, eps, &pump)?;
            row.push(bw);
            etas.push(eta);
        }
        row.extend(etas);
        Ok(row)
    })?;
    let (bw_rows, eta_rows): (Vec<[f64; 4]>, Vec<[f64; 4]>) = rows
        .iter()
        .map(|r| ([r[0], r[1], r[2], r[3]], [r[0], r[4], r[5], r[6]]))
        .unzip();
    let cols = |kind: &'static [&'static str; 3], unit: &'static str| {
        let mut c = vec![Signal::new("displacement", "m^3/rev")];
        c.extend(kind.iter().map(|n| Signal::new(n, unit)));
        c
    };
    ctx.table(
        "bandwidth",
        &cols(
            &[
                "bandwidth_strain_05pct",
                "bandwidth_strain_10pct",
                "bandwidth_strain_15pct",
            ],
            "Hz",
        ),
        &bw_rows,
    )?;
    ctx.table(
        "efficiency",
        &cols(
            &[
                "efficiency_strain_05pct",
                "efficiency_strain_10pct",
                "efficiency_strain_15pct",
            ],
            "-",
        ),
        &eta_rows,
    )?;
    let best = eta_rows.iter().fold((0.0, f64::NEG_INFINITY), |a, r| {
        if r[3] > a.1 { (r[0], r[3]) } else { a }
    });
    ctx.value("best_displacement_strain_15pct", "m^3/rev", best.0)?;
    ctx.value("best_efficiency_strain_15pct", "-", best.1)?;
    ctx.note(
        "analytic (section 1.12) at the 450 kPa source pressure with the Table 3 motor at 8 V: a \
         larger displacement raises the flow limit but also the torque and current; displacement \
         swept 0.1-1 cm^3/rev around the 0.4 cm^3/rev of ch4_supply.json (the Ch. II range \
         0.01-0.1 cm^3/rev cannot supply the 7-muscle bundle); bandwidth 0 = stroke-limited",
    );
    Ok(())
}

/// A reader's name of an actuator and pump configuration ("SEMU, continuous pumping").
fn reader_label(actuator: Actuator, configuration: PumpOperation) -> String {
    let a = match actuator {
        Actuator::Semu => "SEMU",
        Actuator::Avr => "AVR bundle",
    };
    let c = match configuration {
        PumpOperation::Continuous => "continuous pumping",
        PumpOperation::Intermittent => "intermittent pumping",
        PumpOperation::VariableDisplacement => "variable-displacement pump",
    };
    format!("{a}, {c}")
}

/// The heatmap of a map's cycle efficiency over frequency (log axis) and strain amplitude,
/// `metrics` frequency-major: blank where undefined, the best tracked cell marked, and the
/// boundary of the tracked region (the bandwidth at map resolution) drawn over it.
fn heatmap_of(
    title: String,
    freqs: &[f64],
    strains: &[f64],
    metrics: &[CycleMetrics],
) -> heatmap::Heatmap {
    let n = strains.len();
    let grid = |f: &dyn Fn(&CycleMetrics) -> f64| -> Vec<Vec<f64>> {
        (0..n)
            .map(|j| (0..freqs.len()).map(|i| f(&metrics[i * n + j])).collect())
            .collect()
    };
    let tracked = grid(&|m| flag(m.tracked));
    heatmap::Heatmap {
        title,
        x: heatmap::Axis {
            values: freqs.to_vec(),
            label: "path frequency [Hz]".into(),
            log: true,
        },
        y: heatmap::Axis {
            values: strains.to_vec(),
            label: "strain amplitude x_max / l0 [-]".into(),
            log: false,
        },
        z_label: "cycle efficiency [-]".into(),
        z: grid(&|m| m.efficiency.defined().unwrap_or(f64::NAN)),
        optimum_among: Some(
            tracked
                .iter()
                .map(|r| r.iter().map(|&t| t == 1.0).collect())
                .collect(),
        ),
        optimum_label: "best tracked efficiency".into(),
        boundary: Some((tracked, "tracking boundary (bandwidth)".into())),
        blank_label: Some(
            "undefined: no periodic steady state, or the run did not complete".into(),
        ),
    }
}

/// One map of [`maps`]: its table prefix and the periodic-run metrics (frequency-major).
struct MapResult {
    name: String,
    metrics: Vec<CycleMetrics>,
}

/// Efficiency map over strain amplitude and frequency, and the dynamic bandwidth per
/// amplitude, for each `(actuator, configuration)` at load `ratio` (Figs 47–52).
fn maps(
    ctx: &mut FigureCtx,
    s: &Setup,
    runs: &[(Actuator, PumpOperation)],
    ratio: f64,
) -> Result<Vec<MapResult>, XtaskError> {
    let pump = s.source_pump()?;
    let freqs: Vec<f64> = ctx.resolution(vec![0.25], map_frequencies(&s.case.criterion));
    let strains: Vec<f64> = ctx.resolution(BANDWIDTH_STRAINS.to_vec(), map_strains());
    let (settings, criterion) = (s.settings(ctx), s.criterion(ctx));
    ctx.input("frequencies_hz", &freqs)?;
    ctx.input("strain_amplitudes", &strains)?;
    let mut out = Vec::new();
    for &(a, c) in runs {
        let name = label(a, c);
        let points: Vec<(f64, f64)> = freqs
            .iter()
            .flat_map(|&f| strains.iter().map(move |&e| (f, e)))
            .collect();
        let metrics = ctx.sweep(&points, |&(f, e)| {
            cycle_metrics(&s.params(a, c, ratio, e, f)?, &settings, &criterion)
                .map_err(XtaskError::model)
        })?;
        let columns = [
            Signal::new("frequency", "Hz"),
            Signal::new("strain_amplitude", "-"),
            Signal::new("efficiency", "-"),
            Signal::new("efficiency_status", "-"),
            Signal::new("net_efficiency", "-"),
            Signal::new("net_efficiency_status", "-"),
            Signal::new("tracked", "-"),
        ];
        let rows: Vec<Vec<f64>> = points
            .iter()
            .zip(&metrics)
            .map(|(&(f, e), m)| {
                let mut r = vec![f, e];
                r.extend(cells(m.efficiency));
                r.extend(cells(m.net_efficiency));
                r.push(flag(m.tracked));
                r
            })
            .collect();
        let map = heatmap_of(
            format!(
                "{}, mg/F_bl = {ratio}: cycle efficiency at periodic steady state",
                reader_label(a, c)
            ),
            &freqs,
            &strains,
            &metrics,
        );
        ctx.table_drawn(&format!("{name}_map"), &columns, &rows, |path| {
            heatmap::render(path, &map)
        })?;
        let bw_strains: Vec<f64> = ctx.resolution(vec![0.10], BANDWIDTH_STRAINS.to_vec());
        let bws = ctx.sweep(&bw_strains, |&e| {
            let p = s.params(a, c, ratio, e, 0.25)?;
            let analytic = steady_limit(&tracked_load(&p)?, &pump)?.bandwidth_hz;
            Ok((
                bandwidth(&p, &settings, &criterion).map_err(XtaskError::model)?,
                analytic,
            ))
        })?;
        let bw_rows: Vec<[f64; 3]> = bw_strains
            .iter()
            .zip(&bws)
            .map(|(&e, (b, an))| [e, b.bandwidth_hz, *an])
            .collect();
        ctx.table(
            &format!("{name}_bandwidth"),
            &[
                Signal::new("strain_amplitude", "-"),
                Signal::new("dynamic_bandwidth", "Hz"),
                Signal::new("analytic_bandwidth", "Hz"),
            ],
            &bw_rows,
        )?;
        let best = metrics
            .iter()
            .filter(|m| m.tracked)
            .filter_map(|m| m.efficiency.defined())
            .fold(0.0, f64::max);
        ctx.value(&format!("{name}_best_tracked_efficiency"), "-", best)?;
        out.push(MapResult { name, metrics });
    }
    ctx.note(format!(
        "mg/F_bl = {ratio}; cycle efficiency (useful work = upstroke potential energy, over \
         electrical energy) on a grid of {} strain amplitudes x {} frequencies, defined only at \
         periodic steady state (the run completes and the accumulator loses at most 1 % of the \
         cycle volume per cycle); elsewhere the cell is empty and efficiency_status says why \
         (0 = defined, 1 = no periodic steady state: the accumulator drains, so the useful work \
         is paid partly from its charge, 2 = the run did not complete); net_efficiency = useful work \
         over the electrical energy less the rise of every stored energy but the load's \
         potential energy, defined for every completed run; tracked = 1 if the peak error \
         stays within 5 % of x_max and the supply keeps up; dynamic bandwidth by bracketing \
         from 0.25 Hz and bisection to 5 % (quick mode: bracketing only, at 10 % strain only, \
         one frequency, one settling cycle), analytic bandwidth from section 1.12",
        strains.len(),
        freqs.len()
    ));
    Ok(out)
}

const ALL_RUNS: [(Actuator, PumpOperation); 6] = [
    (Actuator::Semu, PumpOperation::Continuous),
    (Actuator::Avr, PumpOperation::Continuous),
    (Actuator::Semu, PumpOperation::Intermittent),
    (Actuator::Avr, PumpOperation::Intermittent),
    (Actuator::Semu, PumpOperation::VariableDisplacement),
    (Actuator::Avr, PumpOperation::VariableDisplacement),
];

/// Fig. 47: SEMU, continuous, mg/F_bl = 0.24 (with the variable-displacement SEMU map, which
/// has no figure of its own in the dissertation).
pub(crate) fn fig47(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let s = setup(ctx)?;
    let ratio = s.case.nominal_load_ratio;
    maps(
        ctx,
        &s,
        &[
            (Actuator::Semu, PumpOperation::Continuous),
            (Actuator::Semu, PumpOperation::VariableDisplacement),
        ],
        ratio,
    )
    .map(|_| ())
}

/// Fig. 48: AVR, continuous, mg/F_bl = 0.24 (with the variable-displacement AVR map).
pub(crate) fn fig48(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let s = setup(ctx)?;
    let ratio = s.case.nominal_load_ratio;
    maps(
        ctx,
        &s,
        &[
            (Actuator::Avr, PumpOperation::Continuous),
            (Actuator::Avr, PumpOperation::VariableDisplacement),
        ],
        ratio,
    )
    .map(|_| ())
}

/// Fig. 49: SEMU, intermittent, mg/F_bl = 0.24.
pub(crate) fn fig49(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let s = setup(ctx)?;
    let ratio = s.case.nominal_load_ratio;
    maps(
        ctx,
        &s,
        &[(Actuator::Semu, PumpOperation::Intermittent)],
        ratio,
    )
    .map(|_| ())
}

/// Fig. 50: AVR, intermittent, mg/F_bl = 0.24.
pub(crate) fn fig50(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let s = setup(ctx)?;
    let ratio = s.case.nominal_load_ratio;
    maps(
        ctx,
        &s,
        &[(Actuator::Avr, PumpOperation::Intermittent)],
        ratio,
    )
    .map(|_| ())
}

/// The load ratio of `case` closest to `target` (the file's list is the authority).
fn load_near(case: &TrackingCase, target: f64) -> f64 {
    case.load_ratios.iter().copied().fold(f64::NAN, |a, r| {
        if a.is_nan() || (r - target).abs() < (a - target).abs() {
            r
        } else {
            a
        }
    })
}

/// Fig. 51: every map at mg/F_bl = 0.54.
pub(crate) fn fig51(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let s = setup(ctx)?;
    let ratio = load_near(&s.case, 0.54);
    maps(ctx, &s, &ALL_RUNS, ratio).map(|_| ())
}

/// Fig. 52: every map at mg/F_bl = 0.035; claim T31 (Kim & Bryant 2024).
pub(crate) fn fig52(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let s = setup(ctx)?;
    let ratio = load_near(&s.case, 0.035);
    let results = maps(ctx, &s, &ALL_RUNS, ratio)?;
    let find = |name: &str| results.iter().find(|r| r.name == name);
    let (Some(semu), Some(avr_vd)) = (find("semu_continuous"), find("avr_variable_displacement"))
    else {
        return Err(XtaskError::Invalid("fig52: maps missing".into()));
    };
    let gain = semu
        .metrics
        .iter()
        .zip(&avr_vd.metrics)
        .filter(|(a, b)| a.tracked && b.tracked)
        .filter_map(|(a, b)| Some((a.efficiency.defined()?, b.efficiency.defined()?)))
        .filter(|&(a, _)| a > 0.0)
        .map(|(a, b)| b / a - 1.0)
        .fold(f64::NEG_INFINITY, f64::max);
    // AVR with variable displacement at 16 % strain.
    let p = s.params(
        Actuator::Avr,
        PumpOperation::VariableDisplacement,
        ratio,
        0.16,
        0.25,
    )?;
    let bw = bandwidth(&p, &s.settings(ctx), &s.criterion(ctx)).map_err(XtaskError::model)?;
    ctx.simulations(bw.n_runs);
    ctx.value(
        "avr_variable_displacement_bandwidth_16pct",
        "Hz",
        bw.bandwidth_hz,
    )?;
    ctx.value("largest_relative_gain", "-", gain)?;
    let tracks = bw.bandwidth_hz > 0.5;
    let gain_close = gain.is_finite() && (0.85..=3.4).contains(&gain);
    ctx.claim(Claim {
        id: "T31",
        text: "(Kim & Bryant 2024) VR bundles track sinusoids up to 16 % strain at > 0.5 Hz; \
               efficiency rises by up to 170 % (VR with variable displacement vs SEMU with \
               constant displacement)",
        dissertation_value: Some(1.7),
        model_value: Some(gain),
        unit: "-",
        criterion: format!(
            "at mg/F_bl = {ratio}: AVR with variable displacement tracks 16 % strain up to \
             {:.3} Hz (> 0.5 Hz: {tracks}); the largest relative efficiency gain of AVR + \
             variable displacement over SEMU + continuous pumping on the map grid is {gain:.3} \
             (model_value; within a factor 2 of 1.7: {gain_close}). Not a Chapman claim: a \
             sanity target with different hardware",
            bw.bandwidth_hz
        ),
        verdict: Verdict::of(tracks && gain_close),
        calibrated: false,
        basis: "Chapter IV assumptions (data/params/ch4_*.json); the paper's hardware and \
                controller are not available (abstract only)",
    })
}
