//! data/scenarios/systems/tracking_semu_continuous.toml, the Ch. IV case (SEMU, continuous
//! pump, 0.25 Hz, 18 mm, mg/F_bl = 0.24) as a system file, against the built-in `tracking`
//! kind's cycle metrics of the same case (`coupled_sim::tracking::metrics::cycle_metrics` with
//! the settings of data/params/ch4_tracking.json): the file assembles the kind's blocks,
//! wires and components, so the cycle efficiency agrees to 1e-6 relative (the issue's
//! criterion); the whole assembly agrees too.

use coupled_sim::tracking::metrics::cycle_metrics;
use coupled_sim::tracking::{Actuator, TrackingCase, TrackingModel, TrackingParams};
use coupled_sim::{MetricValue, Model, Run, Undefined};
use serde_json::Value;
use systems::SystemModel;

use crate::files::{ch4_case, data_dir, scenario, settings};

/// The case's parameters of the built-in kind and the system file's tree.
fn both() -> (TrackingParams, TrackingCase, Value, Value) {
    let (case, builtin) = ch4_case(Actuator::Semu);
    let (kind, run, system) =
        scenario(&data_dir().join("scenarios/systems/tracking_semu_continuous.toml"));
    assert_eq!(kind, "system");
    (builtin, case, run, system)
}

fn metric(run: &Run, name: &str) -> Option<f64> {
    run.metrics
        .iter()
        .find(|m| m.name == name)
        .and_then(|m| m.value.defined())
}

/// `|a − b| / |b|`.
fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn the_ch4_system_file_is_the_nominal_case() {
    let (builtin, case, run, system) = both();
    let load = &system["block"][5]["params"]["load"];
    // The file spells the mass 0.24 F_bl,SEMU / g with 17 digits; the path and controller
    // are included from the case file.
    let mass = load["mass_kg"].as_f64().unwrap();
    assert!(
        rel(mass, builtin.load.mass_kg) < 1e-15,
        "{mass} kg, the case: {:?} kg",
        builtin.load.mass_kg
    );
    assert_eq!(load["path"]["frequency_hz"], 0.25);
    assert_eq!(load["path"]["amplitude_m"], 0.018);
    assert_eq!(system["block"][5]["params"]["actuator"], "semu");
    // The run and the cycle window are the case's measurement.
    let c = &case.cycles;
    let period = 1.0 / builtin.load.path.frequency_hz;
    assert_eq!(system["cycle"]["period_s"].as_f64().unwrap(), period);
    assert_eq!(system["cycle"]["settle_cycles"], c.settle_cycles);
    assert_eq!(system["cycle"]["measure_cycles"], c.measure_cycles);
    assert_eq!(run["rtol"].as_f64().unwrap(), c.rtol);
    assert_eq!(
        run["t_end_s"].as_f64().unwrap(),
        period * (c.settle_cycles + c.measure_cycles) as f64
    );
}

#[test]
fn the_ch4_system_file_has_the_builtin_kinds_cycle_efficiency() {
    let (builtin, case, run, system) = both();
    let model = SystemModel::build(&serde_json::from_value(system).unwrap()).unwrap();
    // The same system: state and external-input sizes and the initial state agree.
    let kind = TrackingModel::new(&builtin).unwrap();
    assert_eq!(model.assembly().n_states(), kind.assembly().n_states());
    assert_eq!(model.assembly().n_external(), kind.assembly().n_external());
    let sys = model.simulate(&settings(&run)).unwrap();
    assert_eq!(sys.outcome, "completed");
    let reference = cycle_metrics(&builtin, &case.cycles, &case.criterion).unwrap();
    assert!(reference.sustained && reference.tracked, "{reference:?}");
    let expected = reference.efficiency.defined().unwrap();
    let got = metric(&sys, "cycle_efficiency").expect("defined at periodic steady state");
    println!(
        "cycle efficiency: built-in kind {expected:.12e}, system file {got:.12e}, relative difference {:e}",
        rel(got, expected)
    );
    // The criterion.
    assert!(rel(got, expected) <= 1e-6);
    // Per cycle, the same energies.
    let per_cycle_in = metric(&sys, "cycle_energy_in").unwrap();
    let per_cycle_useful = metric(&sys, "cycle_useful_work").unwrap();
    assert!(rel(per_cycle_in, reference.electrical_energy_per_cycle_j) <= 1e-6);
    assert!(rel(per_cycle_useful, reference.useful_work_per_cycle_j) <= 1e-6);
    // A tracked cycle lifts m g x_max (the reference test of the lift-work meter), to the
    // tracking error's share: the peak error is under 5 % of the stroke.
    let mgx = builtin.load.mass_kg * builtin.load.gravity_m_per_s2 * builtin.load.path.amplitude_m;
    assert!(
        rel(per_cycle_useful, mgx) < 0.05,
        "{per_cycle_useful} J vs {mgx} J"
    );
    // Net of storage agrees with the cycle efficiency to the 1 % periodicity bound.
    let net = metric(&sys, "net_cycle_efficiency").unwrap();
    assert!(rel(net, got) < 0.02, "net {net}, cycle {got}");
}

#[test]
fn a_cycle_window_past_the_run_is_refused() {
    let (_, _, run, mut system) = both();
    system["cycle"]["measure_cycles"] = Value::from(10);
    let model = SystemModel::build(&serde_json::from_value(system).unwrap()).unwrap();
    let err = model.simulate(&settings(&run)).err().unwrap();
    assert!(err.to_string().contains("cycle.measure_cycles"), "{err}");
}

#[test]
fn a_window_whose_stores_move_has_no_cycle_efficiency() {
    // Any real run moves its stores a little over two cycles; asking that they move by at most
    // 1e-12 of the energy in leaves the cycle efficiency undefined, saying why, while the
    // efficiency net of storage stays defined.
    let (_, _, run, mut system) = both();
    system["cycle"]["max_stored_change_fraction"] = Value::from(1e-12);
    let model = SystemModel::build(&serde_json::from_value(system).unwrap()).unwrap();
    let sys = model.simulate(&settings(&run)).unwrap();
    let value = |name: &str| sys.metrics.iter().find(|m| m.name == name).unwrap().value;
    assert_eq!(
        value("cycle_efficiency"),
        MetricValue::Undefined(Undefined::NoPeriodicSteadyState)
    );
    assert!(value("net_cycle_efficiency").defined().is_some());
}

#[test]
fn a_rest_stop_drives_its_loads_rest_input_only() {
    let (_, _, _, mut system) = both();
    system["component"][2]["drives"] = Value::from("motor.voltage");
    system["component"][1]["drives"] = Value::from("load.resting");
    let err = SystemModel::new(&serde_json::from_value(system).unwrap())
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("rest_stop") && err.contains("load.resting"),
        "{err}"
    );
}

#[test]
fn the_avr_bundle_as_a_system_file_recruits_as_the_builtin_kind() {
    // The same file on the AVR bundle (`actuator = "avr"`, the same mass): the block plans
    // the starting level (`planning_gauge_pressure_pa`) and the `recruitment` component watches
    // the ladder as the built-in kind's do (at this load the run starts at level 4, five of
    // the seven muscles, and never switches).
    let (_, _, run, mut system) = both();
    system["block"][5]["params"]["actuator"] = Value::from("avr");
    let (case, builtin) = ch4_case(Actuator::Avr);
    let model = SystemModel::build(&serde_json::from_value(system).unwrap()).unwrap();
    let sys = model.simulate(&settings(&run)).unwrap();
    let reference = cycle_metrics(&builtin, &case.cycles, &case.criterion).unwrap();
    let expected = reference.efficiency.defined().unwrap();
    let got = metric(&sys, "cycle_efficiency").unwrap();
    println!("AVR cycle efficiency: built-in kind {expected:.12e}, system file {got:.12e}");
    assert!(rel(got, expected) <= 1e-6);
    // The ladder is used: the run starts above level 0 or its guards fire.
    let recruit = ["recruit", "release"].map(|g| {
        model
            .scenario()
            .guard_index("recruitment", g)
            .map(hybrid_ode::EventKind::Guard)
    });
    let switches = sys
        .trajectory
        .events
        .iter()
        .filter(|e| recruit.contains(&Some(e.event)))
        .count();
    let level = model.assembly().n_states() - 1;
    let start = sys.trajectory.samples[0].x[level];
    println!("AVR: starting level {start}, {switches} ladder switches");
    assert!(start > 0.0 || switches > 0);
}
