//! The built-in kinds written as system definitions (`systems::builtin`) against the kinds
//! themselves: every case runs the same blocks, wires and components in the same order, so the
//! full state at every sample (quadratures, that is the ledger, included), the events and the
//! end time agree to 1e-9 relative (each state against the largest value it takes; the
//! integrator sees the same system, so they agree to rounding, as the supply example does).

use coupled_sim::robot::{RobotModel, RobotParams};
use coupled_sim::supply::{PumpOperation, SupplyModel, SupplyScenarioParams};
use coupled_sim::tracking::{Actuator, TrackingModel, TrackingParams};
use coupled_sim::{Model, Run, RunSettings};
use hydraulics::PressureCompensatorParams;
use systems::{SystemModel, builtin};

use crate::files::{ch4_case, data_dir, scenario, settings};

/// The largest difference between two runs' states, each state relative to its scale.
fn largest_difference(a: &Run, b: &Run) -> f64 {
    let (sa, sb) = (&a.trajectory.samples, &b.trajectory.samples);
    assert_eq!(sa.len(), sb.len(), "the same samples");
    assert_eq!(
        a.trajectory.events.len(),
        b.trajectory.events.len(),
        "the same events"
    );
    let n = sa[0].x.len();
    assert_eq!(sb[0].x.len(), n, "the same states");
    let mut worst: f64 = 0.0;
    for k in 0..n {
        let scale = sa
            .iter()
            .map(|s| s.x[k].abs())
            .fold(0.0, f64::max)
            .max(1e-300);
        for (x, y) in sa.iter().zip(sb) {
            assert_eq!(x.t_s, y.t_s);
            worst = worst.max((x.x[k] - y.x[k]).abs() / scale);
        }
    }
    let t = (a.trajectory.final_t_s - b.trajectory.final_t_s).abs() / a.trajectory.final_t_s;
    worst.max(t)
}

fn compare(name: &str, builtin: &Run, system: &Run) {
    let worst = largest_difference(builtin, system);
    println!("{name}: largest relative difference {worst:e}");
    assert!(
        worst <= 1e-9,
        "{name}: largest relative difference {worst:e}"
    );
}

fn system_run(def: &systems::SystemDefinition, s: &RunSettings) -> Run {
    SystemModel::new(def).unwrap().simulate(s).unwrap()
}

#[test]
fn the_supply_kind_as_a_system_is_the_kind() {
    let (_, run, params) = scenario(&data_dir().join("scenarios/supply_continuous.toml"));
    let s = settings(&run);
    let mut p: SupplyScenarioParams = serde_json::from_value(params).unwrap();
    for operation in [PumpOperation::Continuous, PumpOperation::Intermittent] {
        p.operation = operation;
        let builtin_run = SupplyModel::build(&p).unwrap().simulate(&s).unwrap();
        let def = builtin::supply(&p).unwrap();
        compare(operation.label(), &builtin_run, &system_run(&def, &s));
    }
}

#[test]
fn the_tracking_kind_as_a_system_is_the_kind() {
    let (_, mut p) = ch4_case(Actuator::Avr);
    let s = RunSettings {
        t_end_s: 4.0,
        output_times_s: (0..=400).map(|k| f64::from(k) * 0.01).collect(),
        rtol: 1e-6,
    };
    for operation in [
        PumpOperation::Continuous,
        PumpOperation::Intermittent,
        PumpOperation::VariableDisplacement,
    ] {
        p.operation = operation;
        p.compensator = Some(PressureCompensatorParams {
            full_displacement_gauge_pressure_pa: 4.4e5,
            zero_displacement_gauge_pressure_pa: 4.6e5,
            min_fraction: 0.0,
        });
        let builtin_run = TrackingModel::build(&p).unwrap().simulate(&s).unwrap();
        let def = builtin::tracking(&p).unwrap();
        compare(operation.label(), &builtin_run, &system_run(&def, &s));
    }
}

#[test]
fn the_climbing_robot_as_a_system_is_the_kind() {
    let (_, run, params) = scenario(&data_dir().join("scenarios/climbing_robot.toml"));
    let p: RobotParams = serde_json::from_value(params).unwrap();
    let dt = run["sample_interval_s"].as_f64().unwrap();
    let t_end_s = p.setup.gait.max_duration_s;
    let s = RunSettings {
        t_end_s,
        output_times_s: (0..=(t_end_s / dt).round() as usize)
            .map(|k| (k as f64 * dt).min(t_end_s))
            .collect(),
        rtol: run["rtol"].as_f64().unwrap(),
    };
    let builtin_run = RobotModel::build(&p).unwrap().simulate(&s).unwrap();
    assert_eq!(builtin_run.outcome, "completed");
    assert!(builtin_run.trajectory.stopped_by_event);
    let system = system_run(&builtin::climbing_robot(&p).unwrap(), &s);
    compare("climbing robot", &builtin_run, &system);
    // The gait's two steps: the same step count in the gait's mode slot.
    let model = SystemModel::new(&builtin::climbing_robot(&p).unwrap()).unwrap();
    let step = model.scenario().mode_index("gait", "step").unwrap();
    assert_eq!(system.trajectory.final_mode[step], 2);
}

#[test]
fn a_variable_pump_without_compensator_is_refused() {
    let (_, mut p): (_, TrackingParams) = ch4_case(Actuator::Avr);
    p.operation = PumpOperation::VariableDisplacement;
    p.compensator = None;
    let e = builtin::tracking(&p).unwrap_err().to_string();
    assert!(e.contains("compensator"), "{e}");
}
