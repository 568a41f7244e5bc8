//! Chapter II figures of the fully coupled climbing robot (`coupled_sim::robot`): the traces
//! of Figs 4 and 6, efficiency against the number of steps (Fig. 7), the sensitivity studies of
//! Figs 9–11 and 13–18, the design maps of Fig. 19, and the claims T1, T2, T4–T6, T8–T12 and
//! T14–T21 (Fig. 5, the motor start-up with T3, is `ch2::fig05` on the supply alone).
//!
//! Every run uses the calibrated parameter files (`cargo xtask calibrate`: the crank length and
//! the friction scale, from T9 and the 1 kg part of T8); everything else in these figures is
//! validation.

use coupled_sim::MetricValue;
use coupled_sim::Scenario;
use coupled_sim::robot::study::{
    Knob, Merit, PeriodicStep, PointMap, Study, step_timing, with_knobs,
};
use coupled_sim::robot::{ClimbRun, RobotParams};
use sim_core::{Signal, units};

use super::heatmap;
use super::inputs::{column, linspace, load_params};
use super::status::{self, STATUS_SUFFIX, cells};
use super::{Claim, FigureCtx, Verdict};
use crate::XtaskError;
use crate::climb::{
    ROBOT_FILES, ROBOT_RTOL, climb_efficiency, climb_point, peak_braid_angle, robot_model,
    run_model,
};

/// Reads the five robot files, recording each as an input of the figure.
fn robot(ctx: &mut FigureCtx) -> Result<RobotParams, XtaskError> {
    let fam = load_params(ctx, ROBOT_FILES[0].0, ROBOT_FILES[0].1)?;
    let leg = load_params(ctx, ROBOT_FILES[1].0, ROBOT_FILES[1].1)?;
    let motor = load_params(ctx, ROBOT_FILES[2].0, ROBOT_FILES[2].1)?;
    let supply = load_params(ctx, ROBOT_FILES[3].0, ROBOT_FILES[3].1)?;
    let setup = load_params(ctx, ROBOT_FILES[4].0, ROBOT_FILES[4].1)?;
    Ok(RobotParams {
        fam,
        leg,
        motor,
        supply,
        setup,
    })
}

/// Signals of a sampled run, one row per sample.
struct Trace {
    rows: Vec<[f64; 8]>,
}

const TRACE_COLUMNS: [Signal; 8] = [
    Signal::new("time", "s"),
    Signal::new("body_height", "m"),
    Signal::new("contraction_pair_1", "m"),
    Signal::new("contraction_pair_2", "m"),
    Signal::new("accumulator_minus_operating_pressure", "Pa"),
    Signal::new("inlet_minus_accumulator_pressure", "Pa"),
    Signal::new("shaft_speed", "rad/s"),
    Signal::new("armature_current", "A"),
];

/// Runs the baseline for `steps` steps sampled every `dt_s` and extracts the trace.
fn trace(params: &RobotParams, steps: u32, dt_s: f64) -> Result<(ClimbRun, Trace), XtaskError> {
    let mut p = params.clone();
    p.setup.gait.steps = steps;
    let model = robot_model(&p, &[])?;
    // A first run finds the end time, a second samples it (runs take milliseconds).
    let end = run_model(&model, &[])?.trajectory.final_t_s;
    // The motor's start-up spike lasts about a millisecond: sample the first 10 ms every
    // 50 us, then every `dt_s`.
    let startup: Vec<f64> = (0..200).map(|k| k as f64 * 5e-5).collect();
    let n = (end / dt_s).floor() as usize;
    let times: Vec<f64> = startup
        .into_iter()
        .chain((0..=n).map(|k| k as f64 * dt_s).filter(|&t| t >= 0.01))
        .collect();
    let run = run_model(&model, &times)?;
    let (theta, _, base) = model.climber_indices();
    let (current, speed, gas) = model.supply_indices();
    let acc = hydraulics::Accumulator::new(p.supply.accumulator.clone())?;
    let op = p.operating_pressure_pa();
    let climber = model.climber();
    let mut rows = Vec::with_capacity(run.trajectory.samples.len());
    let mut ext = vec![0.0; model.assembly().n_external()];
    let n_model = model.assembly().n_states();
    for s in &run.trajectory.samples {
        let x = &s.x[..n_model];
        let step = model.gait().slots().step.get(&s.mode);
        let contraction = climber.contraction_m(x[theta]);
        let (c1, c2) = if step % 2 == 0 {
            (contraction, 0.0)
        } else {
            (0.0, contraction)
        };
        let p_acc = acc.gauge_pressure_pa(x[gas])?;
        model.scenario().external_inputs(s.t_s, &s.mode, &mut ext);
        let inlet = model
            .assembly()
            .output(s.t_s, x, &ext, model.blocks().supply.demand, 1)?;
        rows.push([
            s.t_s,
            climber.body_height_m(&x[theta..=base])?,
            c1,
            c2,
            p_acc - op,
            inlet - p_acc,
            x[speed],
            x[current],
        ]);
    }
    Ok((run, Trace { rows }))
}

/// Fig. 4: body height over the first climbing step (model trace; the measured curve is not in
/// the seed, so T1 and T2 are not checkable; the model's numbers are recorded).
pub(crate) fn fig04(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let p = robot(ctx)?;
    let (run, trace) = trace(&p, 1, ctx.resolution(0.02, 0.002))?;
    ctx.simulations(2);
    ctx.table(
        "step",
        &TRACE_COLUMNS[..3],
        &trace
            .rows
            .iter()
            .map(|r| [r[0], r[1], r[2]])
            .collect::<Vec<_>>(),
    )?;
    let step = run.steps.first().copied();
    let rise = step.map_or(0.0, |s| s.rise_m);
    ctx.value("step_rise", "m", rise)?;
    ctx.value("step_duration", "s", step.map_or(0.0, |s| s.end_s))?;
    let height_at = |t: f64| {
        trace
            .rows
            .iter()
            .min_by(|a, b| (a[0] - t).abs().total_cmp(&(b[0] - t).abs()))
            .map_or(0.0, |r| r[1])
    };
    let window = (height_at(0.8) - height_at(0.2)) / 0.6;
    ctx.value("average_velocity_0p2_to_0p8_s", "m/s", window)?;
    ctx.claim(Claim {
        id: "T1",
        text: "the model predicts the robot's position at the end of one step within 1.1 % of the measured value",
        dissertation_value: Some(1.1),
        model_value: Some(rise),
        unit: "m",
        criterion: "needs the measured position (not in the seed); model_value is the model's rise over step 1".to_owned(),
        verdict: Verdict::NotCheckable,
        calibrated: false,
        basis: "calibrated robot, 8 V, 689 kPa",
    })?;
    ctx.claim(Claim {
        id: "T2",
        text: "model and experiment average velocity between t = 0.2 s and 0.8 s agree within 1.5 %",
        dissertation_value: Some(1.5),
        model_value: Some(window),
        unit: "m/s",
        criterion: "needs the measured velocity (not in the seed); model_value is the model's average velocity over 0.2-0.8 s".to_owned(),
        verdict: Verdict::NotCheckable,
        calibrated: false,
        basis: "calibrated robot, 8 V, 689 kPa",
    })
}

/// Fig. 6: a three-step run: height, contraction of both pairs, accumulator pressure minus the
/// operating pressure, motor speed and current; claims T4 and T5.
pub(crate) fn fig06(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let p = robot(ctx)?;
    let (run, trace) = trace(&p, 3, ctx.resolution(0.05, 0.005))?;
    ctx.simulations(2);
    ctx.table("three_steps", &TRACE_COLUMNS, &trace.rows)?;
    let op = p.operating_pressure_pa();
    let loss = trace
        .rows
        .iter()
        .map(|r| (r[5] / (r[4] + op)).abs())
        .fold(0.0, f64::max);
    ctx.value("largest_line_loss_fraction", "-", loss)?;
    ctx.claim(Claim {
        id: "T4",
        text: "pipe and fitting losses are below 1 % of the accumulator pressure",
        dissertation_value: Some(0.01),
        model_value: Some(loss),
        unit: "-",
        criterion:
            "largest |P_inlet - P_acc| / P_acc over the three-step run (model_value) below 0.01"
                .to_owned(),
        verdict: Verdict::of(loss < 0.01),
        calibrated: false,
        basis: "k_fl = 10 (assumed; data/params/table3_supply.json)",
    })?;
    // T5 on step 2: the speed at the pressure minimum exceeds the speed when refilled, and the
    // current never comes back to the start-up spike.
    let (s2_start, s2_end) = run
        .steps
        .get(1)
        .map_or((0.0, 0.0), |s| (s.start_s, s.end_s));
    let in_step: Vec<&[f64; 8]> = trace
        .rows
        .iter()
        .filter(|r| r[0] > s2_start && r[0] < s2_end)
        .collect();
    let lowest = in_step.iter().min_by(|a, b| a[4].total_cmp(&b[4]));
    let speed_at_dip = lowest.map_or(0.0, |r| r[6]);
    let speed_refilled = in_step.last().map_or(0.0, |r| r[6]);
    let spike = trace.rows.iter().map(|r| r[7]).fold(0.0, f64::max);
    let later = trace
        .rows
        .iter()
        .filter(|r| r[0] > 0.1)
        .map(|r| r[7])
        .fold(0.0, f64::max);
    let holds = speed_at_dip > speed_refilled && later < spike;
    ctx.claim(Claim {
        id: "T5",
        text: "during a step the accumulator pressure drops, so torque falls and speed rises; during refill torque rises and speed falls; current fluctuations are smaller than the start-up spike",
        dissertation_value: None,
        model_value: Some(speed_at_dip - speed_refilled),
        unit: "rad/s",
        criterion: format!(
            "step 2: shaft speed at the pressure minimum ({speed_at_dip:.2} rad/s) above the \
             speed when refilled ({speed_refilled:.2} rad/s; model_value is the difference), and \
             the largest current after 0.1 s ({later:.3} A) below the start-up spike ({spike:.3} A)"
        ),
        verdict: Verdict::of(holds),
        calibrated: false,
        basis: "calibrated robot, 8 V, 689 kPa",
    })
}

/// Fig. 7: system efficiency against the number of steps; claim T6.
pub(crate) fn fig07(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let mut p = robot(ctx)?;
    let n_steps = ctx.resolution(5, 30);
    p.setup.gait.steps = n_steps;
    let model = robot_model(&p, &[])?;
    let run = run_model(&model, &[])?;
    ctx.simulations(1);
    let start = model.initial_state().map_err(XtaskError::model)?;
    let weight = p.setup.body.mass_kg * units::STANDARD_GRAVITY;
    let mut rows = Vec::new();
    let mut rise = 0.0;
    let step = model.gait().slots().step;
    let step_events = run
        .trajectory
        .events
        .iter()
        .filter(|e| step.get(&e.new_mode) > step.get(&e.old_mode));
    for (k, (e, s)) in step_events.zip(&run.steps).enumerate() {
        rise += s.rise_m;
        let input = model
            .ledger(&start.x, &e.x_after)
            .map_err(XtaskError::model)?
            .supply
            .electrical_input_j;
        rows.push([(k + 1) as f64, weight * rise / input, s.rise_m]);
    }
    ctx.table(
        "efficiency_vs_steps",
        &[
            Signal::new("steps", "-"),
            Signal::new("system_efficiency", "-"),
            Signal::new("rise_of_step", "m"),
        ],
        &rows,
    )?;
    let rises = rows.windows(2).all(|w| w[1][1] > w[0][1]);
    let rises_per_step: Vec<f64> = rows.iter().skip(1).map(|r| r[2]).collect();
    let (lo, hi) = rises_per_step
        .iter()
        .fold((f64::MAX, f64::MIN), |(lo, hi), &r| (lo.min(r), hi.max(r)));
    let spread = if hi > 0.0 { (hi - lo) / hi } else { 1.0 };
    let last = rows.last().map_or(0.0, |r| r[1]);
    ctx.claim(Claim {
        id: "T6",
        text: "efficiency rises with the number of steps as the start-up current is amortised; the output work per step is constant",
        dissertation_value: None,
        model_value: Some(last),
        unit: "-",
        criterion: format!(
            "efficiency rises at every step (rises: {rises}), and the rise of steps 2-{n_steps} \
             varies by {spread:.2e} relative (below 1e-2); model_value is the efficiency after \
             {n_steps} steps"
        ),
        verdict: Verdict::of(rises && spread < 1e-2),
        calibrated: false,
        basis: "calibrated robot, 8 V, 689 kPa",
    })
}

/// The library's studies through [`FigureCtx::sweep`] (rayon, a progress bar, the simulation
/// count).
struct CtxMap<'a>(&'a mut FigureCtx);

impl PointMap for CtxMap<'_> {
    fn map<P: Sync, R: Send>(&mut self, points: &[P], f: &(dyn Fn(&P) -> R + Sync)) -> Vec<R> {
        // `sweep` only fails with an error of `f`, and this `f` has none: the library checks
        // that every point came back.
        self.0.sweep(points, |p| Ok(f(p))).unwrap_or_default()
    }
}

/// Runs a [`Study`] of `params` at [`ROBOT_RTOL`] through `ctx`.
fn study(
    ctx: &mut FigureCtx,
    params: &RobotParams,
    xs: Vec<(f64, Knob)>,
    series: Vec<(String, Knob)>,
) -> Result<Study, XtaskError> {
    Study::run(params, xs, series, ROBOT_RTOL, &mut CtxMap(ctx)).map_err(XtaskError::model)
}

/// Writes a study's `efficiency` and `velocity` tables (x column `x`, one column per series).
fn write(study: &Study, ctx: &mut FigureCtx, x: Signal) -> Result<(), XtaskError> {
    for (table, unit, merit) in [
        ("efficiency", "-", Merit::Efficiency),
        ("velocity", "m/s", Merit::Velocity),
    ] {
        let names: Vec<String> = study
            .series()
            .iter()
            .map(|(tag, _)| format!("{table}_{tag}"))
            .collect();
        let mut columns = vec![x];
        columns.extend(names.into_iter().map(|n| column(n, unit)));
        let rows: Vec<Vec<f64>> = study
            .xs()
            .iter()
            .enumerate()
            .map(|(i, (xv, _))| {
                let mut row = vec![*xv];
                row.extend(study.points().iter().map(|s| merit.of(&s[i])));
                row
            })
            .collect();
        ctx.table(table, &columns, &rows)?;
    }
    Ok(())
}

/// Writes a study's `periodic_efficiency` and `periodic_velocity` tables: the last complete
/// step at periodic steady state (`coupled_sim::robot::study::periodic_step`), one value and
/// one status column per series, beside eq. 33's whole-run `efficiency` and `velocity`.
fn write_periodic(study: &Study, ctx: &mut FigureCtx, x: Signal) -> Result<(), XtaskError> {
    type Pick = fn(&PeriodicStep) -> MetricValue;
    let tables: [(&str, &'static str, Pick); 2] = [
        ("periodic_efficiency", "-", |p| p.efficiency),
        ("periodic_velocity", "m/s", |p| p.velocity_m_per_s),
    ];
    for (table, unit, pick) in tables {
        let mut columns = vec![x];
        for (tag, _) in study.series() {
            columns.push(column(format!("{table}_{tag}"), unit));
            columns.push(column(format!("{table}_{tag}{STATUS_SUFFIX}"), "-"));
        }
        let rows: Vec<Vec<f64>> = study
            .xs()
            .iter()
            .enumerate()
            .map(|(i, (xv, _))| {
                let mut row = vec![*xv];
                row.extend(
                    study
                        .points()
                        .iter()
                        .flat_map(|s| status::cells(pick(&s[i].periodic))),
                );
                row
            })
            .collect();
        ctx.table(table, &columns, &rows)?;
    }
    ctx.note(
        "periodic_efficiency and periodic_velocity: the last complete step of each run at the \
         gait's periodic steady state (the accumulator pressure at the start of the next step \
         within 1e-3 of that at its start; coupled_sim::robot::study::periodic_step), beside \
         eq. 33's whole run from a charged accumulator at rest (efficiency, velocity), which the \
         claims are checked against (docs/reproduction.md)",
    );
    Ok(())
}

/// Writes one `step_times_<tag>` table per series: the last complete step of each run split
/// into contraction and refill time (`coupled_sim::robot::study::step_timing`), its duration,
/// electrical energy and rise, at every x where the run completes at least two steps (other
/// rows left out), and the value `refill_limited_up_to_<tag>`: the largest x of the grid below
/// which every step is refill-limited (refill time above contraction time plus the dwell).
fn write_step_times(
    ctx: &mut FigureCtx,
    params: &RobotParams,
    xs: &[(f64, Knob)],
    series: &[(String, Knob)],
    x: Signal,
    x_unit_value: &str,
) -> Result<(), XtaskError> {
    let samples = ctx.resolution(200, 2000);
    let grid: Vec<(Knob, f64, Knob)> = series
        .iter()
        .flat_map(|(_, s)| xs.iter().map(move |(xv, k)| (*s, *xv, *k)))
        .collect();
    let timings = ctx.sweep(&grid, |(s, _, k)| {
        let p_op = with_knobs(params, &[*s, *k])
            .map_err(XtaskError::model)?
            .operating_pressure_pa();
        let t = step_timing(params, &[*s, *k], ROBOT_RTOL, samples).map_err(XtaskError::model)?;
        Ok(t.map(|t| (t, p_op)))
    })?;
    let dwell = params.setup.gait.dwell_s;
    let columns = [
        x,
        Signal::new("contraction_time", "s"),
        Signal::new("refill_time", "s"),
        Signal::new("step_duration", "s"),
        Signal::new("step_electrical_energy", "J"),
        Signal::new("step_rise", "m"),
        Signal::new("step_start_over_operating_pressure", "-"),
    ];
    for (chunk, (tag, _)) in timings.chunks(xs.len()).zip(series) {
        let rows: Vec<[f64; 7]> = chunk
            .iter()
            .zip(xs)
            .filter_map(|(t, (xv, _))| {
                t.map(|(t, p_op)| {
                    [
                        *xv,
                        t.contraction_s,
                        t.refill_s,
                        t.duration_s,
                        t.electrical_input_j,
                        t.rise_m,
                        t.start_pressure_pa / p_op,
                    ]
                })
            })
            .collect();
        let limited = chunk
            .iter()
            .zip(xs)
            .take_while(|(t, _)| t.is_some_and(|(t, _)| t.refill_s > t.contraction_s + dwell))
            .last()
            .map(|(_, (xv, _))| *xv);
        if let Some(limit) = limited {
            ctx.value(&format!("refill_limited_up_to_{tag}"), x_unit_value, limit)?;
        }
        ctx.table(&format!("step_times_{tag}"), &columns, &rows)?;
    }
    ctx.note(
        "step_times_*: the last complete step of each run (issue 20, the mechanism of the \
         misses): contraction time (to the last sample where the active pair contracts faster \
         than the gait's rest speed), refill time (to the last sample where the accumulator is \
         below the refill ratio of the operating pressure), step duration (about the longer of \
         contraction + dwell and refill), electrical energy and rise of the step, and the \
         accumulator pressure at its start over the operating pressure (the series' own where \
         the series sets it); rows where the run completes fewer than two steps are left out",
    );
    Ok(())
}

/// The radius studies' robot: the line's inlet area follows r0 (`setup.overrides.inlet_area_m2`
/// dropped, so [`RobotParams::resolve`] derives `π r0²`), as in Figs 13–15 and 19.
fn inlet_follows_radius(mut params: RobotParams) -> RobotParams {
    params.setup.overrides.inlet_area_m2 = None;
    params
}

fn angle_axis(ctx: &FigureCtx) -> Vec<(f64, Knob)> {
    linspace(25.0, 40.0, ctx.resolution(4, 31))
        .map(|d| (d, Knob::BraidAngle(d * units::DEG)))
        .collect()
}
fn radius_axis(ctx: &FigureCtx) -> Vec<(f64, Knob)> {
    linspace(2.5, 5.0, ctx.resolution(4, 26))
        .map(|mm| (mm * 1e-3, Knob::Radius(mm * units::MM)))
        .collect()
}
fn displacement_axis(ctx: &FigureCtx) -> Vec<(f64, Knob)> {
    linspace(0.01, 0.1, ctx.resolution(4, 28))
        .map(|cc| (cc * 1e-6, Knob::Displacement(cc * units::CM3)))
        .collect()
}
fn masses() -> Vec<(String, Knob)> {
    let all = [1.0, 2.0, 3.0, 4.0, 5.0];
    all.iter()
        .map(|m| (format!("{m:.0}kg"), Knob::Mass(*m)))
        .collect()
}
fn pressures() -> Vec<(String, Knob)> {
    let all = [500.0, 600.0, 700.0, 800.0, 900.0, 1000.0];
    all.iter()
        .map(|k| (format!("{k:.0}kpa"), Knob::Pressure(k * units::KPA)))
        .collect()
}
fn voltages() -> Vec<(String, Knob)> {
    let all = [5.0, 6.0, 7.0, 8.0, 9.0, 10.0];
    all.iter()
        .map(|v| (format!("{v:.0}v"), Knob::Voltage(*v)))
        .collect()
}

const ANGLE: Signal = Signal::new("initial_braid_angle", "deg");
const RADIUS: Signal = Signal::new("initial_braid_radius", "m");
const DISPLACEMENT: Signal = Signal::new("pump_displacement", "m^3/rev");

/// Fig. 9: efficiency and velocity against α0 for 1–5 kg; claims T8, T9, T10, T21.
pub(crate) fn fig09(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let p = robot(ctx)?;
    let study = study(ctx, &p, angle_axis(ctx), masses())?;
    write(&study, ctx, ANGLE)?;
    write_periodic(&study, ctx, ANGLE)?;
    let ends: Vec<(String, Knob)> = masses().into_iter().step_by(4).collect();
    write_step_times(ctx, &p, study.xs(), &ends, ANGLE, "deg")?;
    let (scan, tol) = ctx.resolution((1.5, 0.1), (0.5, 0.005));
    let light = peak_braid_angle(&p, &[Knob::Mass(1.0)], scan, tol)?;
    let heavy = peak_braid_angle(&p, &[Knob::Mass(5.0)], scan, tol)?;
    ctx.simulations(light.evaluations + heavy.evaluations);
    let (peak1, peak5) = (light.at, heavy.at);
    ctx.value("peak_angle_1kg", "deg", peak1)?;
    ctx.value("peak_angle_5kg", "deg", peak5)?;
    ctx.claim(Claim {
        id: "T8",
        text: "peak system efficiency at alpha0 = 32.6 deg for 1 kg (calibration target) and 29.8 deg for 5 kg; heavier robots have higher peak efficiency",
        dissertation_value: Some(29.8),
        model_value: Some(peak5),
        unit: "deg",
        criterion: format!(
            "5 kg peak angle (model_value, golden-section search) within 0.5 deg of 29.8 deg; \
             the 1 kg peak ({peak1:.3} deg) is the calibration target 32.6 deg; heavier robot \
             has the higher peak efficiency: {}",
            study.peak_efficiency(study.series().len() - 1) > study.peak_efficiency(0)
        ),
        verdict: Verdict::of(
            (peak5 - 29.8).abs() < 0.5
                && study.peak_efficiency(study.series().len() - 1) > study.peak_efficiency(0),
        ),
        calibrated: true,
        basis: "1 kg peak calibrated (friction scale); 5 kg peak and ordering are validation",
    })?;
    // T9: the calibrated breakaway puts zero efficiency at 36.2 deg for 5 kg.
    let five_kg = Knob::Mass(5.0);
    let below = climb_point(&p, &[five_kg, Knob::BraidAngle(36.0 * units::DEG)])?;
    let above = climb_point(&p, &[five_kg, Knob::BraidAngle(36.4 * units::DEG)])?;
    ctx.simulations(2);
    ctx.claim(Claim {
        id: "T9",
        text: "the 5 kg robot drops to 0 % efficiency at alpha0 = 36.2 deg (the FAM cannot contract)",
        dissertation_value: Some(36.2),
        model_value: Some(above.efficiency),
        unit: "-",
        criterion: format!(
            "efficiency at 36.4 deg is 0 (model_value) while at 36.0 deg it is {:.2e} (> 0)",
            below.efficiency
        ),
        verdict: Verdict::of(above.efficiency == 0.0 && below.efficiency > 0.0),
        calibrated: true,
        basis: "calibration target (crank length from the breakaway balance)",
    })?;
    let n_s = study.series().len();
    let (up, pairs) = study.rises_across_series(Merit::Velocity);
    let velocity_falls = up == 0;
    let same_peak =
        (0..n_s).all(|s| study.argmax(s, Merit::Efficiency) == study.argmax(s, Merit::Velocity));
    ctx.claim(Claim {
        id: "T10",
        text: "velocity falls with mass at every alpha0; peak velocity and peak efficiency occur at the same alpha0",
        dissertation_value: None,
        model_value: None,
        unit: "-",
        criterion: format!(
            "on the sweep grid: velocity rises with mass at {up} of {pairs} (angle, mass step) \
             pairs (holds if 0); argmax of velocity equals argmax of efficiency for every mass: \
             {same_peak}"
        ),
        verdict: Verdict::of(velocity_falls && same_peak),
        calibrated: false,
        basis: "calibrated robot, 8 V, 689 kPa",
    })
}

/// Fig. 10: efficiency and velocity against α0 for 500–1000 kPa; claim T11.
pub(crate) fn fig10(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let p = robot(ctx)?;
    let study = study(ctx, &p, angle_axis(ctx), pressures())?;
    write(&study, ctx, ANGLE)?;
    write_periodic(&study, ctx, ANGLE)?;
    let (scan, tol) = ctx.resolution((1.5, 0.1), (0.5, 0.005));
    let low = peak_braid_angle(&p, &[Knob::Pressure(500.0 * units::KPA)], scan, tol)?;
    let high = peak_braid_angle(&p, &[Knob::Pressure(1000.0 * units::KPA)], scan, tol)?;
    ctx.simulations(low.evaluations + high.evaluations);
    let (lo, hi) = (low.at, high.at);
    ctx.value("peak_angle_500kpa", "deg", lo)?;
    ctx.value("peak_angle_1000kpa", "deg", hi)?;
    let best = (0..study.series().len())
        .map(|s| (study.peak_efficiency(s), s))
        .fold((f64::MIN, 0), |a, b| if b.0 > a.0 { b } else { a });
    let lowest_best = best.1 == 0;
    ctx.claim(Claim {
        id: "T11",
        text: "optimal alpha0 is 32.1 deg at 500 kPa and 32.8 deg at 1000 kPa; overall best between 32 and 33 deg; the lowest workable pressure is the most efficient",
        dissertation_value: Some(32.1),
        model_value: Some(lo),
        unit: "deg",
        criterion: format!(
            "peak angle at 500 kPa (model_value) within 0.5 deg of 32.1 and at 1000 kPa \
             ({hi:.3} deg) within 0.5 deg of 32.8; the lowest pressure has the highest peak \
             efficiency: {lowest_best}"
        ),
        verdict: Verdict::of((lo - 32.1).abs() < 0.5 && (hi - 32.8).abs() < 0.5 && lowest_best),
        calibrated: false,
        basis: "calibrated robot, 1.264 kg, 8 V",
    })
}

/// Fig. 11: efficiency and velocity against α0 for 5–10 V; claim T12.
pub(crate) fn fig11(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let p = robot(ctx)?;
    let study = study(ctx, &p, angle_axis(ctx), voltages())?;
    write(&study, ctx, ANGLE)?;
    write_periodic(&study, ctx, ANGLE)?;
    let three: Vec<(String, Knob)> = voltages()
        .into_iter()
        .filter(|(_, k)| [5.0, 8.0, 10.0].contains(&k.value()))
        .collect();
    write_step_times(ctx, &p, study.xs(), &three, ANGLE, "deg")?;
    let n_s = study.series().len();
    let eff_falls = (1..n_s).all(|s| study.peak_efficiency(s) < study.peak_efficiency(s - 1));
    let v_lo = study.points()[0][study.argmax(0, Merit::Velocity)].velocity_m_per_s;
    let v_hi = study.points()[n_s - 1][study.argmax(n_s - 1, Merit::Velocity)].velocity_m_per_s;
    let velocity_change = (v_hi - v_lo) / v_lo.max(1e-12);
    let angle_shift = (study.x(study.argmax(n_s - 1, Merit::Efficiency))
        - study.x(study.argmax(0, Merit::Efficiency)))
    .abs();
    ctx.claim(Claim {
        id: "T12",
        text: "voltage (5-10 V) strongly lowers efficiency, barely changes velocity, and hardly moves the alpha0 of peak efficiency",
        dissertation_value: None,
        model_value: Some(velocity_change),
        unit: "-",
        criterion: format!(
            "peak efficiency falls with every voltage step: {eff_falls}; peak velocity changes by \
             {velocity_change:.3} relative from 5 to 10 V (model_value; 'barely' read as below \
             0.2); the peak-efficiency angle moves by {angle_shift:.2} deg (below 1.5 deg)"
        ),
        verdict: Verdict::of(eff_falls && velocity_change.abs() < 0.2 && angle_shift < 1.5),
        calibrated: false,
        basis: "calibrated robot, 1.264 kg, 689 kPa",
    })
}

/// Fig. 13: efficiency and velocity against r0 for 1–5 kg; claim T14.
pub(crate) fn fig13(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let p = inlet_follows_radius(robot(ctx)?);
    let study = study(ctx, &p, radius_axis(ctx), masses())?;
    write(&study, ctx, RADIUS)?;
    let n_s = study.series().len();
    let optimum_rises = (1..n_s)
        .all(|s| study.argmax(s, Merit::Efficiency) >= study.argmax(s - 1, Merit::Efficiency));
    let peak_rises = (1..n_s).all(|s| study.peak_efficiency(s) > study.peak_efficiency(s - 1));
    let same_peak =
        (0..n_s).all(|s| study.argmax(s, Merit::Efficiency) == study.argmax(s, Merit::Velocity));
    ctx.claim(Claim {
        id: "T14",
        text: "radius sweep at 1-5 kg: optimal radius and peak efficiency both rise with mass; peak efficiency and peak velocity occur at the same radius",
        dissertation_value: None,
        model_value: Some(study.x(study.argmax(n_s - 1, Merit::Efficiency))),
        unit: "m",
        criterion: format!(
            "on the grid: optimal radius non-decreasing with mass: {optimum_rises}; peak \
             efficiency rising with mass: {peak_rises}; same argmax for efficiency and velocity: \
             {same_peak}; model_value is the 5 kg optimal radius"
        ),
        verdict: Verdict::of(optimum_rises && peak_rises && same_peak),
        calibrated: false,
        basis: "calibrated robot, 30 deg, 8 V, 689 kPa; line inlet area follows r0",
    })
}

/// Fig. 14: efficiency and velocity against r0 for 500–1000 kPa; claim T15.
pub(crate) fn fig14(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let p = inlet_follows_radius(robot(ctx)?);
    let study = study(ctx, &p, radius_axis(ctx), pressures())?;
    write(&study, ctx, RADIUS)?;
    let n_s = study.series().len();
    let (small, large) = (0, study.xs().len() - 1);
    let gain = |i: usize| {
        study.points()[n_s - 1][i].velocity_m_per_s - study.points()[0][i].velocity_m_per_s
    };
    let helps_small_only = gain(small) > 0.0 && gain(large).abs() < gain(small).abs();
    ctx.claim(Claim {
        id: "T15",
        text: "radius sweep at 500-1000 kPa: higher pressure helps velocity at small radii only; the lowest pressures fail to fully contract small FAMs",
        dissertation_value: None,
        model_value: Some(gain(small)),
        unit: "m/s",
        criterion: format!(
            "velocity gain from 500 to 1000 kPa at the smallest radius (model_value) positive and \
             larger than at the largest radius ({:.3e} m/s): {helps_small_only}",
            gain(large)
        ),
        verdict: Verdict::of(helps_small_only),
        calibrated: false,
        basis: "calibrated robot, 1.264 kg, 30 deg, 8 V",
    })
}

/// Fig. 15: efficiency and velocity against r0 for 5–10 V; claim T16.
pub(crate) fn fig15(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let p = inlet_follows_radius(robot(ctx)?);
    let study = study(ctx, &p, radius_axis(ctx), voltages())?;
    write(&study, ctx, RADIUS)?;
    let (up, pairs) = study.rises_across_series(Merit::Efficiency);
    ctx.claim(Claim {
        id: "T16",
        text: "radius sweep at 5-10 V: higher voltage is always less efficient",
        dissertation_value: None,
        model_value: None,
        unit: "-",
        criterion: format!(
            "efficiency rises with voltage at {up} of {pairs} (radius, voltage step) pairs of the \
             grid (holds if 0)"
        ),
        verdict: Verdict::of(up == 0),
        calibrated: false,
        basis: "calibrated robot, 1.264 kg, 30 deg, 689 kPa",
    })
}

/// Fig. 16: efficiency and velocity against pump displacement for 1–5 kg; claim T17.
pub(crate) fn fig16(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let p = robot(ctx)?;
    let study = study(ctx, &p, displacement_axis(ctx), masses())?;
    write(&study, ctx, DISPLACEMENT)?;
    write_periodic(&study, ctx, DISPLACEMENT)?;
    let last = study.xs().len() - 1;
    let interior = (0..study.series().len()).all(|s| {
        let i = study.argmax(s, Merit::Efficiency);
        i > 0 && i < last
    });
    ctx.claim(Claim {
        id: "T17",
        text: "pump displacement sweep 0.01-0.1 cm^3/rev at 1-5 kg: each mass has an efficiency-optimal displacement",
        dissertation_value: None,
        model_value: Some(study.x(study.argmax(0, Merit::Efficiency))),
        unit: "m^3/rev",
        criterion: format!(
            "the efficiency maximum of every mass lies strictly inside the swept range: \
             {interior}; model_value is the 1 kg optimum"
        ),
        verdict: Verdict::of(interior),
        calibrated: false,
        basis: "calibrated robot, 30 deg, 8 V, 689 kPa",
    })
}

/// Fig. 17: efficiency and velocity against pump displacement for 500–1000 kPa; claim T18.
pub(crate) fn fig17(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let p = robot(ctx)?;
    let study = study(ctx, &p, displacement_axis(ctx), pressures())?;
    write(&study, ctx, DISPLACEMENT)?;
    write_periodic(&study, ctx, DISPLACEMENT)?;
    let low: Vec<(String, Knob)> = pressures().into_iter().take(3).collect();
    write_step_times(ctx, &p, study.xs(), &low, DISPLACEMENT, "m^3/rev")?;
    let (up, pairs) = study.rises_across_series(Merit::Efficiency);
    ctx.claim(Claim {
        id: "T18",
        text: "displacement sweep at 500-1000 kPa: higher pressure lowers efficiency at every displacement",
        dissertation_value: None,
        model_value: None,
        unit: "-",
        criterion: format!(
            "efficiency rises with pressure at {up} of {pairs} (displacement, pressure step) \
             pairs of the grid (holds if 0)"
        ),
        verdict: Verdict::of(up == 0),
        calibrated: false,
        basis: "calibrated robot, 1.264 kg, 30 deg, 8 V",
    })
}

/// Fig. 18: efficiency and velocity against pump displacement for 5–10 V; claim T19.
pub(crate) fn fig18(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let p = robot(ctx)?;
    let study = study(ctx, &p, displacement_axis(ctx), voltages())?;
    write(&study, ctx, DISPLACEMENT)?;
    write_periodic(&study, ctx, DISPLACEMENT)?;
    let n_s = study.series().len();
    let (up, pairs) = study.rises_across_series(Merit::Efficiency);
    let spread = (0..study.xs().len())
        .map(|i| {
            let v0 = study.points()[0][i].velocity_m_per_s;
            let v1 = study.points()[n_s - 1][i].velocity_m_per_s;
            ((v1 - v0) / v0.max(1e-12)).abs()
        })
        .fold(0.0, f64::max);
    ctx.claim(Claim {
        id: "T19",
        text: "displacement sweep at 5-10 V: velocity is insensitive to voltage; higher voltage gives lower efficiency",
        dissertation_value: None,
        model_value: Some(spread),
        unit: "-",
        criterion: format!(
            "largest relative velocity change from 5 to 10 V over the displacements (model_value) \
             below 0.2, and efficiency rising with voltage at {up} of {pairs} (displacement, \
             voltage step) pairs (0 needed)"
        ),
        verdict: Verdict::of(spread < 0.2 && up == 0),
        calibrated: false,
        basis: "calibrated robot, 1.264 kg, 30 deg, 689 kPa",
    })
}

/// Fig. 19: efficiency maps over (r0, α0) for 1, 3, 5 kg at 500 and 750 kPa: heatmaps on a
/// grid of 11 radii (every 0.25 mm) x 31 angles (every 0.5°), and the dissertation's line
/// tables on every other radius and angle of it (every 0.5 mm and 1°, the grid famsim's
/// figure-sweep test reads); quick mode: 6 radii x 3 angles, one table grid; claims T20, T21.
pub(crate) fn fig19(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let p = inlet_follows_radius(robot(ctx)?);
    let angles: Vec<f64> = linspace(25.0, 40.0, ctx.resolution(3, 31)).collect();
    let radii: Vec<f64> = linspace(2.5, 5.0, ctx.resolution(6, 11)).collect();
    // The line tables take every `step`-th value, exactly the doubles of linspace(.., 16) and
    // linspace(.., 6): i·(b − a)/(n − 1) is the same division at twice the numbers.
    let step = ctx.resolution(1, 2);
    let every = |v: &[f64]| -> Vec<usize> { (0..v.len()).step_by(step).collect() };
    let (line_angles, line_radii) = (every(&angles), every(&radii));
    let mut best_at_corner = Vec::new();
    let mut corner_short = Vec::new();
    for mass in [1.0, 3.0, 5.0] {
        for kpa in [500.0, 750.0] {
            let grid: Vec<(f64, f64)> = angles
                .iter()
                .flat_map(|&a| radii.iter().map(move |&r| (a, r)))
                .collect();
            let points = ctx.sweep(&grid, |&(a, r)| {
                climb_efficiency(
                    &p,
                    &[
                        Knob::Mass(mass),
                        Knob::Pressure(kpa * units::KPA),
                        Knob::BraidAngle(a * units::DEG),
                        Knob::Radius(r * units::MM),
                    ],
                )
            })?;
            let eff = |i: usize, j: usize| points[i * radii.len() + j];
            let tags: Vec<String> = line_radii
                .iter()
                .map(|&j| format!("{:.2}", radii[j]).replace('.', "p"))
                .collect();
            let mut columns = vec![ANGLE];
            for tag in &tags {
                columns.push(column(format!("efficiency_r0_{tag}mm"), "-"));
                columns.push(column(format!("efficiency_r0_{tag}mm_status"), "-"));
            }
            let rows: Vec<Vec<f64>> = line_angles
                .iter()
                .map(|&i| {
                    let mut row = vec![angles[i]];
                    row.extend(line_radii.iter().flat_map(|&j| cells(eff(i, j))));
                    row
                })
                .collect();
            ctx.table(&format!("map_{mass:.0}kg_{kpa:.0}kpa"), &columns, &rows)?;
            let z: Vec<Vec<f64>> = (0..angles.len())
                .map(|i| {
                    (0..radii.len())
                        .map(|j| eff(i, j).defined().unwrap_or(f64::NAN))
                        .collect()
                })
                .collect();
            // A blank cell (a climb that stopped short, its accumulator empty) is not a
            // cannot-lift run, so it stays off that side of the boundary.
            let lifts = z
                .iter()
                .map(|r| {
                    r.iter()
                        .map(|&e| if e > 0.0 || e.is_nan() { 1.0 } else { 0.0 })
                        .collect()
                })
                .collect();
            let map = heatmap::Heatmap {
                title: format!(
                    "{mass:.0} kg robot at {kpa:.0} kPa: system efficiency (eq. 33) over braid \
                     radius and initial braid angle"
                ),
                x: heatmap::Axis {
                    values: radii.clone(),
                    label: "initial braid radius r0 [mm]".into(),
                    log: false,
                },
                y: heatmap::Axis {
                    values: angles.clone(),
                    label: "initial braid angle alpha0 [deg]".into(),
                    log: false,
                },
                z_label: "system efficiency [-]".into(),
                z,
                optimum_among: None,
                optimum_label: "best efficiency".into(),
                boundary: Some((lifts, "cannot-lift boundary (efficiency 0 beyond)".into())),
                blank_label: Some("climb stopped short (accumulator empty)".into()),
            };
            let heat_rows: Vec<[f64; 4]> = grid
                .iter()
                .zip(&points)
                .map(|(&(a, r), &eta)| {
                    let [value, code] = cells(eta);
                    [r, a, value, code]
                })
                .collect();
            ctx.table_drawn(
                &format!("heatmap_{mass:.0}kg_{kpa:.0}kpa"),
                &[
                    Signal::new("initial_braid_radius", "mm"),
                    ANGLE,
                    Signal::new("efficiency", "-"),
                    Signal::new("efficiency_status", "-"),
                ],
                &heat_rows,
                |path| heatmap::render(path, &map),
            )?;
            let k = points
                .iter()
                .enumerate()
                .filter_map(|(k, eta)| Some((k, eta.defined()?)))
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .map_or(0, |(k, _)| k);
            // The actuator-level optimum is the smallest angle and the largest radius.
            let corner = radii.len() - 1;
            let map_name = format!("{mass:.0} kg at {kpa:.0} kPa");
            if points[corner].defined().is_none() {
                corner_short.push(map_name);
            } else if k == corner {
                best_at_corner.push(map_name);
            }
        }
    }
    let carried = best_at_corner.len();
    let list = |maps: &[String]| {
        if maps.is_empty() {
            "none".to_owned()
        } else {
            maps.join(", ")
        }
    };
    let which = list(&best_at_corner);
    let short = format!(
        "the corner climb itself stops short (its accumulator runs empty, so it has no \
         efficiency) in {} of 6 maps: {}",
        corner_short.len(),
        list(&corner_short)
    );
    ctx.claim(Claim {
        id: "T20",
        text: "actuator-level trends (small alpha0, large r0 are better) do not carry over to system efficiency",
        dissertation_value: None,
        model_value: Some(carried as f64),
        unit: "-",
        criterion: format!(
            "number of the 6 maps whose best system efficiency sits at the actuator-level optimum \
             (smallest angle, largest radius): {carried} ({which}); {short}; holds if 0"
        ),
        verdict: Verdict::of(carried == 0),
        calibrated: false,
        basis: "calibrated robot, 8 V; grid maps",
    })?;
    ctx.claim(Claim {
        id: "T21",
        text: "higher actuator efficiency does not necessarily mean higher system efficiency",
        dissertation_value: None,
        model_value: Some(carried as f64),
        unit: "-",
        criterion: format!(
            "the actuator efficiency falls with alpha0 and rises with r0 (T7, T13), so it is \
             largest at the smallest-angle, largest-radius corner of each Fig. 19 map; holds if \
             the system efficiency peaks elsewhere in every map; it peaks at that corner in \
             {carried} of 6 maps (model_value); {short}"
        ),
        verdict: Verdict::of(carried == 0),
        calibrated: false,
        basis: "calibrated robot; Figs 8, 12 and 19",
    })
}
