//! data/scenarios/systems/antagonistic_joint.toml, the new example: an antagonistic
//! pair of Table 3 muscles on a revolute joint behind two proportional pressure-control valves
//! from one Table 3 supply, PD control around a co-contraction pressure, ±20° at 0.5 Hz.
//! Reported: the tracking error over the second cycle, the ledger closure at rtol 1e-8 and
//! the cycle efficiency (mechanical work the muscles do on the joint over a cycle, over the
//! electrical energy of that cycle), computed here from the ledger and by the file's
//! `[cycle]`.

use coupled_sim::{Coupled, Model, RunSettings};
use systems::SystemModel;

use crate::files::{data_dir, scenario};

#[test]
fn the_antagonistic_joint_tracks_and_closes_its_ledger() {
    let (kind, _, params) = scenario(&data_dir().join("scenarios/systems/antagonistic_joint.toml"));
    assert_eq!(kind, "system");
    let model = SystemModel::build(&serde_json::from_value(params).unwrap()).unwrap();
    let times: Vec<f64> = (0..=800).map(|k| k as f64 * 0.005).collect();
    let run = model
        .simulate(&RunSettings {
            t_end_s: 4.0,
            output_times_s: times,
            rtol: 1e-8,
        })
        .unwrap();
    assert_eq!(run.outcome, "completed");
    // Columns: time, reference.position, joint.angle, ...
    let second: Vec<&Vec<f64>> = run.rows.iter().filter(|r| r[0] >= 2.0).collect();
    let error = second
        .iter()
        .map(|r| (r[1] - r[2]).abs())
        .fold(0.0, f64::max);
    let rms =
        (second.iter().map(|r| (r[1] - r[2]).powi(2)).sum::<f64>() / second.len() as f64).sqrt();
    let amplitude = 20f64.to_radians();
    println!(
        "tracking error over the second cycle: peak {:.2} deg, rms {:.2} deg",
        error.to_degrees(),
        rms.to_degrees()
    );
    // The PD loop follows the reference with a lag (friction of the Table 3 braid, gains set
    // for ~20 N m/rad): the peak error is a fraction of the amplitude, not a tuning target.
    assert!(
        error < 0.5 * amplitude,
        "peak error {} deg",
        error.to_degrees()
    );
    let metric = |name: &str| {
        run.metrics
            .iter()
            .find(|m| m.name == name)
            .and_then(|m| m.value.defined())
            .unwrap()
    };
    let residual = metric("ledger_relative_residual");
    println!("ledger relative residual at rtol 1e-8: {residual:e}");
    // The criterion: the ledger closes to 1e-6 of the input at rtol 1e-8.
    assert!(residual < 1e-6, "{residual:e}");
    // Cycle efficiency over the second cycle, from the ledger between t = 2 s and 4 s.
    let coupled = Coupled::new(model.assembly(), model.scenario());
    let at = |t: f64| {
        &run.trajectory
            .samples
            .iter()
            .find(|s| (s.t_s - t).abs() < 1e-9)
            .unwrap()
            .x
    };
    let cycle = coupled.ledger(at(2.0), at(4.0)).unwrap();
    let entry = |name: &str| cycle.iter().find(|e| e.block == name).unwrap();
    let (electrical, joint) = (entry("motor").input_j, entry("joint").input_j);
    let efficiency = joint / electrical;
    println!(
        "cycle: electrical {electrical:.4} J, work on the joint {joint:.4} J, efficiency {efficiency:.4e}"
    );
    assert!(electrical > 0.0 && joint > 0.0 && efficiency < 1.0);
    // The file's `[cycle]` measures the same window: its cycle efficiency is this ratio (to
    // rounding: the same two states, the same ledger), defined at periodic steady state.
    let cycle_efficiency = metric("cycle_efficiency");
    assert!(
        (cycle_efficiency - efficiency).abs() <= 1e-12 * efficiency,
        "{cycle_efficiency} vs {efficiency}"
    );
}
