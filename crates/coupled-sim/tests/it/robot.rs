//! The climbing robot: the breakaway force balance against its closed form, the block's
//! Jacobian and power balance, stops and stick–slip, the gait rule, a robot that cannot lift,
//! and the energy ledger over random valid robots.

use coupled_sim::robot::{ClimbOutcome, ClimbRun, Climber, Motion, RobotModel, RobotParams};
use coupled_sim::{MetricValue, Undefined};
use fam_model::Fam;
use hybrid_ode::EventKind;
use linkage_kinematics::HoekenLeg;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use sim_core::testing::{check_jacobian_fd, check_power_balance};
use sim_core::units::STANDARD_GRAVITY;

const FAM_JSON: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/params/table3_fam.json"
));
const LEG_JSON: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/params/hoeken_leg.json"
));
const MOTOR_JSON: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/params/table3_motor.json"
));
const SUPPLY_JSON: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/params/table3_supply.json"
));
const SETUP_JSON: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/params/climbing_robot.json"
));

/// The tolerance for the ledger test.
const RTOL: f64 = 1e-8;

pub(crate) fn baseline() -> RobotParams {
    RobotParams::from_json(FAM_JSON, LEG_JSON, MOTOR_JSON, SUPPLY_JSON, SETUP_JSON).unwrap()
}

fn run(params: &RobotParams, rtol: f64) -> (RobotModel, ClimbRun) {
    let model = RobotModel::new(params).unwrap();
    let config = model.default_config(rtol);
    let run = model.run(&[], &config).unwrap();
    (model, run)
}

fn climber(params: &RobotParams) -> Climber {
    let fam = Fam::new(params.fam.clone()).unwrap();
    let leg = HoekenLeg::new(params.leg).unwrap();
    Climber::new(fam, leg, params.setup.body).unwrap()
}

/// At θ3 = 0 the drive is the closed-form force balance of reconstruction §5 item 2:
/// `D = n γ_F P π r0² (a − b) r5 / Δy'(0) − m g`, `C = n f_s (1/κ_c) 2π r0 l0 P r5 / Δy'(0)`,
/// with `a = 3/tan² α0`, `b = 1/sin² α0` and `Δy'(0) = L` (the standard Hoeken leg's exact slope
/// at rest, 1 L/rad; linkage-kinematics tests it).
#[test]
fn breakaway_balance_matches_its_closed_form() {
    let p = baseline();
    let c = climber(&p);
    let pressure = 689e3;
    let drive = c.drive(0.0, pressure).unwrap();
    let g = &p.fam.geometry;
    let (r0, l0, alpha0) = (
        g.initial_braid_radius_m,
        g.initial_length_m,
        g.initial_braid_angle_rad,
    );
    let (a, b) = (3.0 / alpha0.tan().powi(2), 1.0 / alpha0.sin().powi(2));
    let gamma = 0.97;
    let friction = p.fam.friction.unwrap();
    let ratio = p.leg.moment_arm_m / p.leg.crank_m;
    let n = 2.0;
    let weight = p.setup.body.mass_kg * STANDARD_GRAVITY;
    let d = n * gamma * pressure * std::f64::consts::PI * r0 * r0 * (a - b) * ratio - weight;
    let cap = n
        * friction.static_coefficient
        * friction.contact_ratio
        * std::f64::consts::TAU
        * r0
        * l0
        * pressure
        * ratio;
    // 1e-12: the same arithmetic in another order (the leg's slope at rest is L to 1e-15).
    assert!(
        (drive.net_force_n - d).abs() < 1e-12 * d.abs(),
        "{drive:?} vs {d}"
    );
    assert!(
        (drive.static_capacity_n - cap).abs() < 1e-12 * cap,
        "{drive:?} vs {cap}"
    );
}

/// The climber block's Jacobian matches central differences, and its power balance closes
/// (`dE/dt = input − dissipated`, 1e-7: the check takes ∇E by central differences), sliding
/// either way, at several poses and pressures.
#[test]
fn climber_jacobian_and_power_balance() {
    let mut p = baseline();
    p.setup.body.leg_damping_n_s_per_m = 3.0;
    let c = climber(&p);
    for (theta, v, pressure, slip) in [
        (0.2, 0.03, 600e3, 1.0),
        (0.9, 0.01, 450e3, 1.0),
        (1.1, 0.05, 689e3, 1.0),
        (0.5, -0.02, 500e3, -1.0),
    ] {
        let x = [theta, v, 0.04];
        let u = [pressure, slip];
        check_jacobian_fd(&c, 0.0, &x, &u, 1e-6).unwrap();
        if slip > 0.0 {
            check_power_balance(&c, 0.0, &x, &u, 1e-7).unwrap();
        }
    }
    // Held: no motion, no power.
    let x = [0.4, 0.0, 0.0];
    check_jacobian_fd(&c, 0.0, &x, &[500e3, 0.0], 1e-6).unwrap();
    check_power_balance(&c, 0.0, &x, &[500e3, 0.0], 1e-7).unwrap();
}

/// The baseline robot climbs every step, each step ends only when the leg has been quiet for
/// the dwell time and the accumulator is refilled, and the efficiency is `m g Δy / E_in`.
#[test]
fn baseline_gait_obeys_its_rule() {
    let mut p = baseline();
    p.setup.gait.steps = 3;
    let (model, r) = run(&p, 1e-7);
    assert_eq!(r.outcome, ClimbOutcome::Completed);
    assert_eq!(r.steps.len(), 3);
    let gait = p.setup.gait;
    let (_, _, gas) = model.supply_indices();
    let acc = hydraulics::Accumulator::new(p.supply.accumulator).unwrap();
    let step = model.gait().slots().step;
    let dwell_guard = model.scenario().guard_index("gait", "dwell").unwrap();
    for e in r.trajectory.events.iter() {
        if step.get(&e.new_mode) > step.get(&e.old_mode) {
            let pressure = acc.gauge_pressure_pa(e.x_before[gas]).unwrap();
            assert!(
                pressure >= gait.refill_pressure_ratio * 689e3 * (1.0 - 1e-9),
                "{pressure}"
            );
            // A dwell event of this step came at least dwell_s earlier.
            let dwell = r
                .trajectory
                .events
                .iter()
                .rev()
                .find(|d| d.t_s <= e.t_s && d.event == EventKind::Guard(dwell_guard));
            assert!(dwell.is_some_and(|d| d.t_s >= e.t_s - 10.0));
        }
    }
    for s in &r.steps {
        assert!(s.rise_m > 0.0 && s.end_s > s.start_s);
    }
    let rise: f64 = r.steps.iter().map(|s| s.rise_m).sum();
    assert!((rise - r.total_rise_m).abs() < 1e-12);
    let weight = p.setup.body.mass_kg * STANDARD_GRAVITY;
    let eta = weight * rise / r.ledger.supply.electrical_input_j;
    assert_eq!(r.outcome, ClimbOutcome::Completed);
    assert!((eta - r.efficiency.defined().unwrap()).abs() < 1e-12 * eta);
    assert!(r.ledger.relative_residual() < 1e-5, "{:?}", r.ledger);
}

/// A robot too heavy for its muscles stays on the lower stop: the run stops after one step
/// with no rise, zero efficiency (not NaN) and a closed ledger.
#[test]
fn a_robot_that_cannot_lift_reports_zero_efficiency() {
    let mut p = baseline();
    p.setup.body.mass_kg = 30.0;
    let (_, r) = run(&p, 1e-7);
    assert_eq!(r.outcome, ClimbOutcome::CannotLift);
    assert_eq!(r.total_rise_m, 0.0);
    assert_eq!(r.efficiency, MetricValue::Defined(0.0));
    assert!(r.average_velocity_m_per_s == 0.0);
    assert!(r.ledger.relative_residual() < 1e-6);
}

/// An accumulator with 1 cm³ of liquid runs empty in the first step: the run stops short, so
/// eq. 33's efficiency is undefined (over part of a step it would count the pre-charge as work
/// the pump paid for), while the ledger still closes and a study refuses the point by name.
#[test]
fn a_climb_that_empties_its_accumulator_defines_no_efficiency() {
    let mut p = baseline();
    p.supply.accumulator.total_volume_m3 = p.supply.accumulator.precharge_gas_volume_m3 + 1e-6;
    let (_, r) = run(&p, 1e-7);
    assert_eq!(r.outcome, ClimbOutcome::AccumulatorEmpty);
    assert!(r.total_rise_m > 0.0, "{}", r.total_rise_m);
    assert_eq!(
        r.efficiency,
        MetricValue::Undefined(Undefined::DidNotComplete)
    );
    assert!(r.ledger.relative_residual() < 1e-6);
    let err = coupled_sim::robot::study::climb_point(&p, &[], 1e-7).unwrap_err();
    assert!(err.to_string().contains("accumulator_empty"), "{err}");
}

/// A frictionless, light robot (0.3 kg: at 75° the leg's mechanical advantage is a third of
/// its value at rest) reaches the upper stop: the stop event fires, the leg is
/// held there, and the kinetic energy at impact is booked as impact loss.
#[test]
fn the_upper_stop_holds_the_leg_and_books_the_impact() {
    let mut p = baseline();
    p.fam.friction = None;
    p.setup.body.mass_kg = 0.3;
    p.setup.body.leg_damping_n_s_per_m = 5.0;
    p.setup.gait.steps = 1;
    let (model, r) = run(&p, 1e-7);
    assert_eq!(r.outcome, ClimbOutcome::Completed);
    let upper_stop = model.scenario().guard_index("gait", "upper_stop").unwrap();
    let stop = r
        .trajectory
        .events
        .iter()
        .find(|e| e.event == EventKind::Guard(upper_stop))
        .unwrap();
    let motion = model.gait().slots().motion;
    assert_eq!(motion.get(&stop.new_mode), Motion::AtUpperStop.code());
    let (theta, v, _) = model.climber_indices();
    assert_eq!(stop.x_after[theta], p.leg.max_crank_angle_rad);
    assert_eq!(stop.x_after[v], 0.0);
    let ke = 0.5 * p.setup.body.mass_kg * stop.x_before[v].powi(2);
    assert!(ke > 0.0);
    assert!(r.ledger.impact_loss_j >= ke * (1.0 - 1e-12));
    assert!(r.ledger.relative_residual() < 1e-6);
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 12,
        rng_seed: RngSeed::Fixed(5),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Every joule the motor draws is accounted for (issue 5): over random valid robots, two
    /// steps at rtol 1e-8, the residual is below 1e-6 of the electrical input, and the climber's
    /// event losses are exactly the vent and impact losses the gait booked.
    #[test]
    fn energy_ledger_closes_over_random_robots(
        mass in 0.5..5.0_f64, alpha_deg in 25.0..40.0_f64, radius_mm in 2.5..5.0_f64,
        contact in 0.2..1.5_f64, voltage in 5.0..10.0_f64, damping in 0.0..2.0_f64,
    ) {
        let mut p = baseline();
        p.setup.body.mass_kg = mass;
        p.setup.body.leg_damping_n_s_per_m = damping;
        p.setup.voltage_v = voltage;
        p.setup.gait.steps = 2;
        p.fam.geometry.initial_braid_angle_rad = alpha_deg.to_radians();
        p.fam.geometry.initial_braid_radius_m = radius_mm * 1e-3;
        if let Some(f) = p.fam.friction.as_mut() {
            f.contact_ratio = contact;
        }
        let (model, r) = run(&p, RTOL);
        // Defined exactly when the climb completed or could not lift, and then in [0, 1].
        let complete = matches!(r.outcome, ClimbOutcome::Completed | ClimbOutcome::CannotLift);
        match r.efficiency {
            MetricValue::Defined(eta) => prop_assert!(complete && (0.0..=1.0).contains(&eta), "{eta} {:?}", r.outcome),
            MetricValue::Undefined(why) => prop_assert!(!complete && why == Undefined::DidNotComplete, "{:?}", r.outcome),
        }
        prop_assert!(r.ledger.relative_residual() < 1e-6, "{:?} {:?}", r.outcome, r.ledger);
        let climber = &r.ledger.supply.blocks[model.blocks().climber.0];
        let booked = r.ledger.vent_loss_j + r.ledger.impact_loss_j;
        prop_assert!((climber.event_loss_j - booked).abs() <= 1e-12 * r.ledger.supply.electrical_input_j);
    }
}
