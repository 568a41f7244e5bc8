//! The Chapter IV tracking scenario: the actuator block against the recruitment crate's bundle
//! (force law, volume, energy identity), its partials against finite differences, exact
//! tracking below saturation with the useful work `m g x_max` per cycle, the energy ledger of
//! every actuator and pump configuration, the pressure switch at its band edges, the
//! recruitment ladder without chatter, the analytic upper limit bounding the dynamic
//! results, and named parameter errors.

use coupled_sim::tracking::analytic::{level_limits, motor_pump_point, steady_limit};
use coupled_sim::tracking::metrics::{CycleSettings, bandwidth, cycle_metrics};
use coupled_sim::tracking::{
    Actuator, PumpOperation, TrackedLoad, TrackingCase, TrackingModel, TrackingOutcome,
    TrackingParams, TrackingRun, ValveRegime, semu_params,
};
use coupled_sim::{MetricValue, SimError, Undefined};
use dc_motor::{DcMotor, DcMotorParams};
use hybrid_ode::EventKind;
use hydraulics::SupplyParams;
use recruitment::{Bundle, BundleParams};
use sim_core::{EnergyAccounting, ParamError, Subsystem};

/// The index of the load block's state `name` (from its signal table).
fn state(load: &TrackedLoad, name: &str) -> usize {
    load.states().iter().position(|s| s.name == name).unwrap()
}

const MOTOR_JSON: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/params/table3_motor.json"
));
const SUPPLY_JSON: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/params/ch4_supply.json"
));
const BUNDLE_JSON: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/params/ch4_avr_bundle.json"
));
const CASE_JSON: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/params/ch4_tracking.json"
));

/// Relative tolerance of the ledger runs (the ledger must close to 1e-6 of the input; the
/// integration error of the quadratures is about rtol times the number of periods).
const RTOL: f64 = 1e-8;

const ALL: [(Actuator, PumpOperation); 6] = [
    (Actuator::Semu, PumpOperation::Continuous),
    (Actuator::Semu, PumpOperation::Intermittent),
    (Actuator::Semu, PumpOperation::VariableDisplacement),
    (Actuator::Avr, PumpOperation::Continuous),
    (Actuator::Avr, PumpOperation::Intermittent),
    (Actuator::Avr, PumpOperation::VariableDisplacement),
];

pub(crate) fn case() -> TrackingCase {
    TrackingCase::from_json(CASE_JSON).unwrap()
}

fn bundle_params() -> BundleParams {
    sim_core::ParamFile::<BundleParams>::from_json(BUNDLE_JSON)
        .unwrap()
        .params
}

pub(crate) fn params(
    actuator: Actuator,
    configuration: PumpOperation,
    load_ratio: f64,
) -> TrackingParams {
    let motor = DcMotorParams::from_json(MOTOR_JSON).unwrap();
    let supply = SupplyParams::from_json(SUPPLY_JSON).unwrap();
    case()
        .params(
            &motor,
            &supply,
            &bundle_params(),
            actuator,
            configuration,
            load_ratio,
        )
        .unwrap()
}

fn run(p: &TrackingParams, t_end_s: f64, n_samples: usize) -> (TrackingModel, TrackingRun) {
    let model = TrackingModel::new(p).unwrap();
    let times: Vec<f64> = (0..=n_samples)
        .map(|k| t_end_s * k as f64 / n_samples as f64)
        .collect();
    let run = model
        .run(t_end_s, &times, &model.default_config(RTOL))
        .unwrap();
    (model, run)
}

fn load(p: &TrackingParams) -> TrackedLoad {
    TrackedLoad::new(Bundle::new(p.actuator.clone()).unwrap(), p.load.clone()).unwrap()
}

/// The block's force and flow are the recruitment crate's engaged bundle: `F = Σ F_i(ε, P)`
/// and `Q = (dV/dε) ẋ / l0`, evaluated independently by `Bundle::evaluate_state`.
#[test]
fn block_force_and_flow_are_the_bundles() {
    let p = params(Actuator::Avr, PumpOperation::Continuous, 0.24);
    let l = load(&p);
    let l0 = l.bundle().initial_length_m();
    for (t, pos, vel, level) in [
        (0.3, 0.004, 0.01, 5.0),
        (1.1, 0.015, -0.02, 6.0),
        (0.0, 0.0, 0.0, 3.0),
    ] {
        let x = [pos, vel, level];
        let op = l.operate(t, &x, 450e3, false).unwrap();
        assert_eq!(op.regime, ValveRegime::Tracking);
        let e = l
            .bundle()
            .evaluate_state(pos / l0, &l.ladder()[level as usize], op.pressure_pa)
            .unwrap();
        // Tracking: the bundle force equals the controller's target (exact inverse dynamics).
        assert!(
            (e.force_n - op.force_n).abs() < 1e-9 * e.force_n.abs().max(1.0),
            "{e:?} {op:?}"
        );
        assert!((e.force_n - op.target_force_n).abs() < 1e-9 * e.force_n.abs().max(1.0));
        let q = e.dvolume_dstrain_m3 * vel / l0;
        assert!((op.flow_m3_per_s - q).abs() <= 1e-12 * q.abs().max(1e-12));
    }
}

/// `dE/dt = P_supply Q⁺ − losses` along the block's own derivative, with `E` the kinetic,
/// potential and bladder energy (virtual work `P dV = F dx + dU` of the bundle), in every
/// valve regime and while filling or venting.
#[test]
fn block_power_balance() {
    let p = params(Actuator::Avr, PumpOperation::Continuous, 0.24);
    let l = load(&p);
    for (t, x, p_s) in [
        (0.3, [0.004, 0.01, 5.0], 450e3),  // tracking, filling
        (2.5, [0.012, -0.02, 6.0], 450e3), // tracking, venting
        (0.5, [0.010, 0.02, 0.0], 200e3),  // saturated, one muscle
        (2.0, [0.017, 0.3, 6.0], 450e3),   // floor: overshoot, no force
    ] {
        let u = [p_s, 0.0];
        let mut d = [0.0; 3];
        l.eval_derivatives(t, &x, &u, &mut d).unwrap();
        // dE/dt along ẋ by central differences (E is smooth in the state: h² error).
        let energy = |s: f64| {
            let mut y = x;
            for (yi, di) in y.iter_mut().zip(&d) {
                *yi += s * di;
            }
            l.stored_energy_j(&y)
        };
        let h = 1e-5;
        let de = (energy(h) - energy(-h)) / (2.0 * h);
        // The channels: fill and vent losses sum to the dissipation (exactly: the same two
        // products), and the lift work is m g max(v, 0).
        let f = sim_core::testing::check_power_channels(&l, t, &x, &u, 1e-15).unwrap();
        let mut channels = [0.0; 3];
        l.power_flows(t, &x, &u, &mut channels).unwrap();
        assert_eq!(channels[2], l.weight_n() * x[1].max(0.0));
        assert!(f.dissipated_w >= 0.0, "{f:?}");
        let balance = f.input_w - f.output_w - f.dissipated_w;
        assert!(
            (de - balance).abs() <= 1e-6 * f.input_w.abs().max(f.dissipated_w).max(1e-3),
            "{:?}: dE/dt {de} vs {balance} ({f:?})",
            l.operate(t, &x, p_s, false).unwrap().regime
        );
    }
}

/// Position, velocity and draw partials against central differences.
#[test]
fn block_partials_match_finite_differences() {
    let p = params(Actuator::Avr, PumpOperation::Continuous, 0.24);
    let l = load(&p);
    struct Sink(Vec<(char, usize, usize, f64)>);
    impl sim_core::JacobianSink for Sink {
        fn df_dx(&mut self, r: usize, c: usize, v: f64) {
            self.0.push(('x', r, c, v));
        }
        fn df_du(&mut self, r: usize, c: usize, v: f64) {
            self.0.push(('u', r, c, v));
        }
        fn dg_dx(&mut self, r: usize, c: usize, v: f64) {
            self.0.push(('y', r, c, v));
        }
        fn dg_du(&mut self, _: usize, _: usize, _: f64) {}
    }
    for (t, x, p_s) in [
        (0.3, [0.004, 0.01, 5.0], 450e3),
        (0.5, [0.010, 0.02, 0.0], 200e3),
    ] {
        let mut sink = Sink(Vec::new());
        l.jacobian(t, &x, &[p_s, 0.0], &mut sink).unwrap();
        let eval = |x: &[f64], p: f64| {
            let mut d = [0.0; 3];
            l.eval_derivatives(t, x, &[p, 0.0], &mut d).unwrap();
            let mut y = [0.0];
            l.eval_outputs(t, x, &[p, 0.0], &mut y).unwrap();
            (d[state(&l, "velocity")], y[0])
        };
        for (kind, row, col, value) in sink.0 {
            let (h, fd) = match kind {
                'u' => {
                    let h = 1.0;
                    let (a, b) = (eval(&x, p_s + h), eval(&x, p_s - h));
                    (h, (a.0 - b.0) / (2.0 * h))
                }
                _ => {
                    let h = [1e-7, 1e-6][col];
                    let (mut xp, mut xm) = (x, x);
                    xp[col] += h;
                    xm[col] -= h;
                    let (a, b) = (eval(&xp, p_s), eval(&xm, p_s));
                    let pick = |v: (f64, f64)| if kind == 'y' { v.1 } else { v.0 };
                    if kind == 'x' && row == state(&l, "position") {
                        (h, if col == 1 { 1.0 } else { 0.0 })
                    } else {
                        (h, (pick(a) - pick(b)) / (2.0 * h))
                    }
                }
            };
            // Central differences: relative error ~h² plus rounding; 1e-5 is far above both.
            assert!(
                (value - fd).abs() <= 1e-5 * value.abs().max(fd.abs()).max(1e-12),
                "{kind} ({row},{col}): {value} vs {fd} (h {h})"
            );
        }
    }
}

/// Below saturation the path is followed exactly (the controller is the plant's inverse), and
/// the useful work metered per cycle is the closed form `m g x_max`.
#[test]
fn nominal_path_is_tracked_and_useful_work_is_m_g_xmax() {
    let c = case();
    for actuator in [Actuator::Semu, Actuator::Avr] {
        let p = params(actuator, PumpOperation::Continuous, c.nominal_load_ratio);
        let m = cycle_metrics(&p, &c.cycles, &c.criterion).unwrap();
        assert!(m.tracked && m.completed, "{m:?}");
        // The exact inverse leaves integration error only (rtol 1e-6 on a 18 mm stroke).
        assert!(m.peak_error_m < 1e-6, "{m:?}");
        let w = p.load.mass_kg * p.load.gravity_m_per_s2 * p.load.path.amplitude_m;
        assert!(
            (m.useful_work_per_cycle_j / w - 1.0).abs() < 1e-4,
            "{m:?} vs {w}"
        );
        let eta = m
            .efficiency
            .defined()
            .expect("defined at periodic steady state");
        assert!(eta > 0.0 && eta < 1.0);
        // At periodic steady state the stored energies barely change over the window: the net
        // efficiency is the same number to the allowed accumulator deficit (a fraction of the
        // cycle volume, so of the fluid's energy, itself below the electrical input).
        let net = m.net_efficiency.defined().expect("completed");
        assert!(
            (net - eta).abs() <= c.criterion.max_volume_deficit_fraction * eta,
            "{m:?}"
        );
    }
}

/// Past the supply's flow limit the accumulator drains: the measured cycles are not at
/// periodic steady state, so the cycle efficiency is undefined with that reason (the lift
/// work over the electrical input alone was 1.25 here, paid partly from the accumulator's
/// charge), while the net efficiency counts the charge drawn and stays within (0, 1).
#[test]
fn a_draining_run_has_no_cycle_efficiency_but_a_net_one() {
    let c = case();
    let mut p = params(
        Actuator::Semu,
        PumpOperation::Continuous,
        c.nominal_load_ratio,
    );
    let l0 = p.actuator.units[0].muscle.geometry.initial_length_m;
    p.load.path.amplitude_m = 0.20 * l0;
    p.load.path.frequency_hz = 0.8;
    let m = cycle_metrics(&p, &c.cycles, &c.criterion).unwrap();
    assert!(m.completed && !m.sustained, "{m:?}");
    assert_eq!(
        m.efficiency,
        MetricValue::Undefined(Undefined::NoPeriodicSteadyState)
    );
    let net = m.net_efficiency.defined().expect("a completed run");
    let gross = m.useful_work_per_cycle_j / m.electrical_energy_per_cycle_j;
    assert!(
        gross > 1.0,
        "the case no longer drains enough to show it: {gross}"
    );
    assert!(net > 0.0 && net < 1.0, "{net}");
}

/// The named ledger closes to 1e-6 of the electrical input for every actuator and pump
/// configuration over two periods, and each block's own balance closes.
#[test]
fn ledger_closes_for_every_configuration() {
    for (actuator, configuration) in ALL {
        let p = params(actuator, configuration, 0.24);
        let (_, r) = run(&p, 8.0, 4);
        assert_eq!(r.outcome, TrackingOutcome::Completed);
        let l = &r.ledger;
        assert!(
            l.electrical_input_j > 50.0,
            "{actuator:?} {configuration:?} {l:?}"
        );
        assert!(
            l.relative_residual() < 1e-6,
            "{actuator:?} {configuration:?}: {:?}",
            l.terms()
        );
        for e in &l.blocks {
            assert!(e.residual_j().abs() < 1e-6 * l.electrical_input_j, "{e:?}");
        }
        // Useful work is part of the potential energy metered, never more than the input.
        assert!(l.lift_work_j > 0.0 && l.lift_work_j < l.electrical_input_j);
        if configuration != PumpOperation::Continuous {
            assert!(
                l.relief_loss_j < 1e-3 * l.electrical_input_j,
                "{:?}",
                l.terms()
            );
        }
    }
}

/// Intermittent pumping switches the motor exactly at the band edges (405 and 450 kPa).
#[test]
fn pressure_switch_at_band_edges() {
    let p = params(Actuator::Semu, PumpOperation::Intermittent, 0.24);
    let (model, r) = run(&p, 12.0, 4);
    let band = &p.supply.pressure_switch;
    let switch_guard = model.scenario().guard_index("pressure_switch", "switch");
    let motor = model.slots().motor_switch.unwrap();
    let switches: Vec<_> = r
        .trajectory
        .events
        .iter()
        .filter(|e| Some(e.event) == switch_guard.map(EventKind::Guard))
        .collect();
    assert!(switches.len() >= 2, "{} switch events", switches.len());
    for e in switches {
        let pt = model.point(e.t_s, &e.x_before, &e.old_mode).unwrap();
        let edge = if motor.get(&e.new_mode) == 1 {
            band.low_gauge_pressure_pa
        } else {
            band.high_gauge_pressure_pa
        };
        assert!(
            (pt.accumulator_gauge_pressure_pa - edge).abs() < 1.0,
            "{pt:?}"
        );
    }
}

/// The AVR starts at the smallest level that can follow the path (fewer muscles at lighter
/// loads, all seven never needed at 0.035) and changes level rarely: the hysteresis keeps the
/// ladder from chattering.
#[test]
fn recruitment_follows_the_load_without_chatter() {
    let mut start = Vec::new();
    for ratio in case().load_ratios {
        let p = params(Actuator::Avr, PumpOperation::Intermittent, ratio);
        let (model, r) = run(&p, 12.0, 4);
        let level = model.initial_state().x[model.level_index()];
        let scenario = model.scenario();
        let ladder = [
            scenario.guard_index("recruitment", "recruit"),
            scenario.guard_index("recruitment", "release"),
        ];
        start.push(level);
        let changes = r
            .trajectory
            .events
            .iter()
            .filter(|e| matches!(e.event, EventKind::Guard(g) if ladder.contains(&Some(g))))
            .count();
        assert!(
            changes <= 6,
            "{changes} level changes in 3 cycles at load {ratio}"
        );
    }
    assert!(start[0] < start[1] && start[1] <= start[2], "{start:?}");
    assert!(start[0] < 6.0);
}

/// A touch-down on the rest stop at the bottom of the path (the load reaches `x = 0` by a
/// rounding-level overshoot while the bundle already pulls more than its weight) does not
/// leave it resting: the slow AVR cycle is still tracked after several touch-downs.
#[test]
fn touch_down_at_the_bottom_does_not_stick() {
    let c = case();
    let mut p = params(Actuator::Avr, PumpOperation::Continuous, 0.24);
    p.load.path.amplitude_m = 0.012;
    p.load.path.frequency_hz = 0.05;
    let m = cycle_metrics(&p, &c.cycles, &c.criterion).unwrap();
    assert!(m.tracked, "{m:?}");
    assert!(m.peak_error_m < 1e-6, "{m:?}");
}

/// The SEMU has the bundle's total cross-section (`r = √7 r0`, §1.10).
#[test]
fn semu_has_the_bundle_cross_section() {
    let b = bundle_params();
    let s = semu_params(&b).unwrap();
    let r0 = b.units[0].muscle.geometry.initial_braid_radius_m;
    let r = s.units[0].muscle.geometry.initial_braid_radius_m;
    assert!((r * r - 7.0 * r0 * r0).abs() < 1e-15);
    assert_eq!(s.units.len(), 1);
}

/// The analytic steady-state limit bounds the dynamic results from above: cycle efficiency
/// below `η* = η_act η_mp` (with the motor at the source pressure) and tracked frequencies
/// below the analytic bandwidth `min(f_Q, f_F)`.
#[test]
fn analytic_limit_bounds_the_dynamic_results() {
    let c = case();
    let motor = DcMotor::new(DcMotorParams::from_json(MOTOR_JSON).unwrap()).unwrap();
    let supply = SupplyParams::from_json(SUPPLY_JSON).unwrap();
    let pump = motor_pump_point(
        &motor,
        c.voltage_v,
        supply.pump.displacement_m3_per_rev,
        supply.relief.set_gauge_pressure_pa,
    )
    .unwrap();
    let settings = CycleSettings {
        measure_cycles: 2,
        ..c.cycles
    };
    for (actuator, configuration) in ALL {
        let p = params(actuator, configuration, 0.24);
        let limit = steady_limit(&load(&p), &pump).unwrap();
        let m = cycle_metrics(&p, &settings, &c.criterion).unwrap();
        assert!(m.tracked);
        let eta = m
            .efficiency
            .defined()
            .expect("tracked, so at periodic steady state");
        // The bound with the supply at the lowest accumulator pressure of the measured cycles:
        // the fluid is bought at that pressure or above, and η* grows as the pressure falls
        // (less motor current, faster pump, cheaper fluid).
        let floor = m.min_supply_pressure_pa;
        assert!(floor > 0.5 * p.supply.relief.set_gauge_pressure_pa);
        let at_floor = motor_pump_point(
            &motor,
            c.voltage_v,
            supply.pump.displacement_m3_per_rev,
            floor,
        )
        .unwrap();
        let bound = steady_limit(&load(&p), &at_floor).unwrap().efficiency_bound;
        assert!(
            eta <= bound,
            "{actuator:?} {configuration:?}: {eta} > {bound}",
        );
        let bw = bandwidth(&p, &settings, &c.criterion).unwrap();
        assert!(bw.bandwidth_hz > 0.0);
        // What the dynamic criterion admits beyond the steady limit, computed independently:
        // (a) the sustained-supply test lets the accumulator lose a fraction of the cycle
        //     volume per cycle; (b) the accumulator may sit below P_s down to the peak
        //     required pressure, where the motor turns faster (its exact steady state there).
        let deficit = c.criterion.max_volume_deficit_fraction;
        let l = load(&p);
        let mut path = p.load.path;
        path.frequency_hz = limit.bandwidth_hz;
        let p_low =
            coupled_sim::tracking::analytic::peak_required_pressure_pa(&l, &path, limit.best.level)
                .unwrap();
        let fast = motor_pump_point(
            &motor,
            c.voltage_v,
            supply.pump.displacement_m3_per_rev,
            p_low,
        )
        .unwrap();
        let allowance = deficit + fast.flow_m3_per_s / pump.flow_m3_per_s - 1.0;
        assert!(allowance < 0.1, "{allowance}");
        assert!(
            bw.bandwidth_hz <= limit.bandwidth_hz * (1.0 + allowance),
            "{actuator:?} {configuration:?}: {} Hz > {} Hz (allowance {allowance})",
            bw.bandwidth_hz,
            limit.bandwidth_hz
        );
        eprintln!(
            "{actuator:?} {configuration:?}: eta {eta} <= {bound}, f_bw {} Hz vs analytic {} Hz (+{allowance})",
            bw.bandwidth_hz, limit.bandwidth_hz
        );
    }
    // Flow limit by hand for the SEMU: the steady pump flow over the cycle volume.
    let p = params(Actuator::Semu, PumpOperation::Continuous, 0.24);
    let l = load(&p);
    let levels = level_limits(&l, &pump).unwrap();
    let dv = l.volume_m3(p.load.path.amplitude_m, 0.0).unwrap();
    assert!((levels[0].flow_limited_hz - pump.flow_m3_per_s / dv).abs() < 1e-12);
}

/// Bad parameters are named.
#[test]
fn bad_parameters_are_named() {
    let mut p = params(Actuator::Semu, PumpOperation::Continuous, 0.24);
    p.load.mass_kg = -1.0;
    assert!(matches!(
        TrackingModel::new(&p),
        Err(SimError::Param(ParamError::OutOfRange {
            name: "mass_kg",
            ..
        }))
    ));
    let mut p = params(Actuator::Semu, PumpOperation::Continuous, 0.24);
    p.load.path.amplitude_m = 0.1;
    assert!(matches!(
        TrackingModel::new(&p),
        Err(SimError::Param(ParamError::OutOfRange {
            name: "amplitude_m",
            ..
        }))
    ));
    let mut p = params(Actuator::Avr, PumpOperation::Continuous, 0.24);
    p.actuator.units[1].muscle.force_law = p.actuator.units[0].muscle.force_law.clone();
    p.actuator.units[1].muscle.geometry.initial_braid_radius_m = 0.005;
    assert!(matches!(
        TrackingModel::new(&p),
        Err(SimError::Param(ParamError::Inconsistent {
            name: "muscle",
            ..
        }))
    ));
    let l = load(&params(Actuator::Semu, PumpOperation::Continuous, 0.24));
    assert!(l.stored_energy_j(&[0.0, 0.0, 0.0]).abs() < 1e-12);
}

/// Measurement settings and the bandwidth criterion are validated before any run: a window of
/// no periods (which divided by zero into NaN sample times before), one sample per period, a
/// maximum window below the first, a start frequency outside the bracket and a criterion of 0
/// are each refused, naming the field.
#[test]
fn bad_cycle_settings_and_criterion_are_named() {
    let c = case();
    let p = params(Actuator::Semu, PumpOperation::Continuous, 0.24);
    let named = |settings: &CycleSettings, criterion| match cycle_metrics(&p, settings, criterion) {
        Err(SimError::Param(
            ParamError::OutOfRange { name, .. } | ParamError::Inconsistent { name, .. },
        )) => name,
        other => panic!("expected a named parameter error, got {other:?}"),
    };
    let with = |f: &dyn Fn(&mut CycleSettings)| {
        let mut s = c.cycles;
        f(&mut s);
        s
    };
    assert_eq!(
        named(&with(&|s| s.measure_cycles = 0), &c.criterion),
        "measure_cycles"
    );
    assert_eq!(
        named(&with(&|s| s.samples_per_cycle = 1), &c.criterion),
        "samples_per_cycle"
    );
    assert_eq!(
        named(
            &with(&|s| s.max_measure_cycles = s.measure_cycles - 1),
            &c.criterion
        ),
        "max_measure_cycles"
    );
    assert_eq!(named(&with(&|s| s.rtol = 0.0), &c.criterion), "rtol");
    let mut criterion = c.criterion;
    criterion.start_hz = 2.0 * criterion.max_hz;
    assert_eq!(named(&c.cycles, &criterion), "start_hz");
    let mut criterion = c.criterion;
    criterion.max_peak_error_fraction = 0.0;
    assert_eq!(named(&c.cycles, &criterion), "max_peak_error_fraction");
    let mut criterion = c.criterion;
    criterion.rel_tol = f64::NAN;
    assert_eq!(named(&c.cycles, &criterion), "rel_tol");
    assert!(c.cycles.validate().is_ok() && c.criterion.validate().is_ok());
}
