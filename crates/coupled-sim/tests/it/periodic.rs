//! The gait at periodic steady state (`coupled_sim::robot::study::periodic_step`): the last
//! step's efficiency against two runs that differ by that step, its velocity against the
//! step record, periodicity, and the undefined cases.

use coupled_sim::MetricValue;
use coupled_sim::Undefined;
use coupled_sim::robot::study::{PERIODIC_PRESSURE_TOLERANCE, climb_point, periodic_step};
use coupled_sim::robot::{ClimbRun, RobotModel, RobotParams};

use crate::robot::baseline;

/// Relative tolerance of the runs; the comparisons below allow 1e-4, a hundred times the
/// efficiency error measured at this tolerance (xtask's ROBOT_RTOL note: 5e-7 at 1e-6).
const RTOL: f64 = 1e-7;

fn with_steps(steps: u32) -> RobotParams {
    let mut p = baseline();
    p.setup.gait.steps = steps;
    p
}

fn run(p: &RobotParams) -> (RobotModel, ClimbRun) {
    let model = RobotModel::new(p).unwrap();
    let run = model.run(&[], &model.default_config(RTOL)).unwrap();
    (model, run)
}

fn defined(v: MetricValue) -> f64 {
    v.defined().unwrap()
}

/// The periodic efficiency of an n-step run is the potential energy over the electrical energy
/// that the n-th step adds to the (n-1)-step run, and its velocity the last step's rise over
/// its duration.
#[test]
fn the_last_step_is_what_one_more_step_adds() {
    let (p4, p3) = (with_steps(4), with_steps(3));
    let ((model, long), (_, short)) = (run(&p4), run(&p3));
    let step = periodic_step(&model, &p4, &long).unwrap();
    let d_pot = long.ledger.potential_gain_j - short.ledger.potential_gain_j;
    let d_in = long.ledger.supply.electrical_input_j - short.ledger.supply.electrical_input_j;
    let eta = defined(step.efficiency);
    assert!(
        (eta - d_pot / d_in).abs() < 1e-4 * eta,
        "{eta} vs {}",
        d_pot / d_in
    );
    let last = long.steps.last().unwrap();
    let v = last.rise_m / (last.end_s - last.start_s);
    let got = defined(step.velocity_m_per_s);
    assert!((got - v).abs() < 1e-9 * v, "{got} vs {v}");
    let change = step.start_pressure_change.unwrap();
    assert!(change.abs() <= PERIODIC_PRESSURE_TOLERANCE, "{change}");
}

/// At periodic steady state every later step is the same: the 3rd and the 8th step agree, and
/// they beat eq. 33 over the run, whose first step also pays the motor's start-up (Fig. 7:
/// efficiency rises with the number of steps).
#[test]
fn later_steps_repeat_and_beat_the_run_from_rest() {
    let (p3, p8) = (with_steps(3), with_steps(8));
    let ((m3, r3), (m8, r8)) = (run(&p3), run(&p8));
    let e3 = defined(periodic_step(&m3, &p3, &r3).unwrap().efficiency);
    let e8 = defined(periodic_step(&m8, &p8, &r8).unwrap().efficiency);
    assert!((e3 - e8).abs() < 1e-4 * e8, "{e3} vs {e8}");
    let eq33 = defined(r8.efficiency);
    assert!(e8 > eq33, "{e8} vs eq. 33 {eq33}");
}

/// A one-step run has no step that starts after a step change: undefined, and so is a robot
/// too heavy to lift (its gait never changes step). `climb_point` carries the same step.
#[test]
fn no_repeated_step_is_undefined() {
    let p1 = with_steps(1);
    let (model, one) = run(&p1);
    let step = periodic_step(&model, &p1, &one).unwrap();
    assert_eq!(
        step.efficiency,
        MetricValue::Undefined(Undefined::DidNotComplete)
    );
    assert_eq!(step.start_pressure_change, None);
    let mut heavy = with_steps(3);
    heavy.setup.body.mass_kg = 20.0;
    let point = climb_point(&heavy, &[], RTOL).unwrap();
    assert_eq!(point.efficiency, 0.0);
    assert!(point.periodic.efficiency.defined().is_none());
    let p3 = with_steps(3);
    let (m3, r3) = run(&p3);
    assert_eq!(
        climb_point(&p3, &[], RTOL).unwrap().periodic,
        periodic_step(&m3, &p3, &r3).unwrap()
    );
}

/// The gait rule in numbers: a step lasts the longer of its contraction plus the dwell and its
/// refill (to the sampling resolution), and a lower voltage (a slower pump) lengthens the
/// refill, not the contraction, at 28° (refill-limited at 5 V) while 38° stays
/// contraction-limited at both voltages.
#[test]
fn a_step_lasts_the_longer_of_contraction_and_refill() {
    use coupled_sim::robot::study::{Knob, step_timing};
    use sim_core::units::DEG;
    let p = with_steps(3);
    let samples = 2000;
    let dwell = p.setup.gait.dwell_s;
    let at = |v: f64, deg: f64| {
        step_timing(
            &p,
            &[Knob::Voltage(v), Knob::BraidAngle(deg * DEG)],
            RTOL,
            samples,
        )
        .unwrap()
        .unwrap()
    };
    for (v, deg) in [(5.0, 28.0), (10.0, 28.0), (5.0, 38.0), (10.0, 38.0)] {
        let t = at(v, deg);
        let dt = t.duration_s / samples as f64;
        let expected = (t.contraction_s + dwell).max(t.refill_s);
        assert!(
            (t.duration_s - expected).abs() < 3.0 * dt,
            "{v} V {deg} deg: {t:?}"
        );
    }
    let (slow, fast) = (at(5.0, 28.0), at(10.0, 28.0));
    assert!(slow.refill_s > slow.contraction_s + dwell, "{slow:?}");
    assert!(slow.refill_s > 1.5 * fast.refill_s, "{slow:?} {fast:?}");
    let (slow, fast) = (at(5.0, 38.0), at(10.0, 38.0));
    assert!(slow.contraction_s + dwell > slow.refill_s, "{slow:?}");
    assert!(fast.contraction_s + dwell > fast.refill_s, "{fast:?}");
    assert!(
        step_timing(&with_steps(1), &[], RTOL, samples)
            .unwrap()
            .is_none()
    );
}
