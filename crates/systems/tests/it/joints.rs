//! The scaling system of issue 22 (shared with `benches/scaling.rs`): `n` copies of
//! data/scenarios/systems/antagonistic_joint.toml's joint (link, two Table 3 muscles on
//! pulleys, two pressure-control valves, a reference and two PD controllers) fed by its one
//! Table 3 supply, built programmatically as a [`SystemDefinition`]. Copy `i`'s blocks are
//! named `name_i`; the supply's blocks, wires and components appear once; every copy's valves
//! draw from the one accumulator node.
//!
//! The supply's accumulator is a bank of N Table 3 accumulators in parallel (total, precharge
//! and minimum gas volumes times N, the precharge pressure unchanged): one Table 3 accumulator
//! empties within a second under 32 muscles (the pump delivers about 2 cm³/s), and with the
//! bank the accumulator pressure stays above every valve's command for the whole run at every
//! N, so each joint's motion, and the step sequence, is that of the one-joint system.

use serde_json::Value;
use systems::SystemDefinition;
use systems::definition::{OutputsDef, WireDef};

use crate::files::{data_dir, scenario};

/// The supply's blocks in the joint file (everything else belongs to the joint).
const SUPPLY: [&str; 5] = ["motor", "pump", "accumulator", "relief", "junction"];

/// The joint file's definition, includes resolved.
fn joint_file() -> SystemDefinition {
    let (_, _, tree): (String, Value, Value) =
        scenario(&data_dir().join("scenarios/systems/antagonistic_joint.toml"));
    serde_json::from_value(tree).unwrap()
}

/// `block.signal` with the block renamed for copy `i` unless it is a supply block.
fn rename(signal: &str, i: usize) -> String {
    let (block, port) = signal.split_once('.').unwrap();
    if SUPPLY.contains(&block) {
        signal.to_owned()
    } else {
        format!("{block}_{i}.{port}")
    }
}

/// `n ≥ 1` antagonistic joints on one Table 3 supply (module docs), recording each joint's
/// angle; no `[cycle]`.
pub(crate) fn n_joints(n: usize) -> SystemDefinition {
    let file = joint_file();
    let is_supply = |name: &str| SUPPLY.contains(&name);
    let mut def = file.clone();
    def.cycle = None;
    let bank = &mut def
        .blocks
        .iter_mut()
        .find(|b| b.name == "accumulator")
        .unwrap()
        .params["accumulator"];
    for volume in [
        "total_volume_m3",
        "precharge_gas_volume_m3",
        "min_gas_volume_m3",
    ] {
        bank[volume] = Value::from(bank[volume].as_f64().unwrap() * n as f64);
    }
    def.blocks.retain(|b| is_supply(&b.name));
    def.wires = file
        .wires
        .iter()
        .filter(|w| is_supply(w.from.split('.').next().unwrap()))
        .filter(|w| is_supply(w.to.split('.').next().unwrap()))
        .cloned()
        .collect();
    for i in 0..n {
        for b in file.blocks.iter().filter(|b| !is_supply(&b.name)) {
            let mut copy = b.clone();
            copy.name = format!("{}_{i}", b.name);
            def.blocks.push(copy);
        }
        for w in &file.wires {
            let (from, to) = (rename(&w.from, i), rename(&w.to, i));
            if from != w.from || to != w.to {
                def.wires.push(WireDef { from, to });
            }
        }
    }
    let angles: Vec<String> = (0..n).map(|i| format!("joint_{i}.angle")).collect();
    def.outputs = OutputsDef {
        main: Some(vec![angles[0].clone()]),
        signals: Some(angles),
    };
    def
}

/// The joints' angles over one period (2 s, every 50 ms) with `lu` at `rtol`.
fn angles(model: &systems::SystemModel, lu: hybrid_ode::LinearSolver, rtol: f64) -> Vec<Vec<f64>> {
    let coupled = coupled_sim::Coupled::new(model.assembly(), model.scenario());
    let start = model.initial_state().unwrap();
    let mut config = model.config(&coupled, rtol);
    config.linear_solver = lu;
    let times: Vec<f64> = (0..=40).map(|k| f64::from(k) * 0.05).collect();
    let trajectory = coupled_sim::simulate(&coupled, &start, 2.0, &times, &config).unwrap();
    assert_eq!(trajectory.final_t_s, 2.0);
    // The joints' states are (angle, angular speed) after the supply's three.
    trajectory
        .samples
        .iter()
        .map(|s| {
            s.x[3..model.assembly().n_states()]
                .iter()
                .step_by(2)
                .copied()
                .collect()
        })
        .collect()
}

fn max_difference(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    a.iter()
        .flatten()
        .zip(b.iter().flatten())
        .map(|(u, v)| (u - v).abs())
        .fold(0.0, f64::max)
}

#[test]
fn eight_joints_integrate_alike_with_the_dense_and_the_sparse_lu() {
    use hybrid_ode::LinearSolver;
    let model = systems::SystemModel::new(&n_joints(8)).unwrap();
    assert_eq!(model.assembly().n_states(), 3 + 2 * 8);
    let rtol = 1e-6;
    let dense = angles(&model, LinearSolver::Dense, rtol);
    let sparse = angles(&model, LinearSolver::Sparse, rtol);
    let reference = angles(&model, LinearSolver::Dense, 1e-9);
    // Every copy follows the same reference from the same start: the copies agree.
    for row in &dense {
        assert!(row.iter().all(|a| (a - row[0]).abs() <= 1e-9), "{row:?}");
    }
    let between = max_difference(&dense, &sparse);
    let error = max_difference(&dense, &reference);
    println!("8 joints: dense-sparse {between:.2e} rad, dense-reference {error:.2e} rad");
    // The two LUs differ by rounding; the Newton iterations stop within their tolerance of
    // the same step solution, so the runs part by at most the integration error (hybrid-ode's
    // `sparse` tests): bounded by the dense run's own error against rtol 1e-9, with a floor of
    // 10 rtol times the 0.35 rad amplitude.
    assert!(
        between <= error.max(10.0 * rtol * 0.35),
        "dense and sparse differ by {between:e} rad, the integration error is {error:e} rad"
    );
}

#[test]
fn the_joints_pattern_couples_each_joint_only_to_itself_and_the_supply() {
    use hybrid_ode::HybridSystem;
    let n = 4;
    let model = systems::SystemModel::new(&n_joints(n)).unwrap();
    let coupled = coupled_sim::Coupled::new(model.assembly(), model.scenario());
    let pattern = coupled.jacobian_pattern().unwrap();
    // States: motor current and speed, accumulator gas volume (0..3), then each joint's angle
    // and angular speed.
    let joint = |state: usize| (state >= 3).then(|| (state - 3) / 2);
    for &(row, col) in &pattern {
        if let (Some(a), Some(b)) = (joint(row), joint(col)) {
            assert_eq!(
                a, b,
                "joint {a}'s row {row} depends on joint {b}'s state {col}"
            );
        }
    }
    // The accumulator's derivative sees every joint (their valves draw on it), and every
    // joint's speed sees the accumulator (its valves' supply pressure).
    for i in 0..n {
        assert!(
            pattern.contains(&(2, 3 + 2 * i + 1)),
            "accumulator row, joint {i}"
        );
        assert!(
            pattern.contains(&(3 + 2 * i + 1, 2)),
            "joint {i} speed row, accumulator"
        );
    }
}
