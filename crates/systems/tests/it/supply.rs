//! data/scenarios/systems/supply_continuous.toml against the built-in `supply` kind run from
//! data/scenarios/supply_continuous.toml: the same blocks, wires and components, so the
//! trajectory and the per-block ledger agree to 1e-9 relative (the criterion; the
//! integrator sees the same system, so they agree to rounding).

use coupled_sim::supply::SupplyModel;
use coupled_sim::{Model, Run};
use systems::SystemModel;

use crate::files::{data_dir, scenario, settings};

fn runs() -> (Run, Run) {
    let (kind, run, params) = scenario(&data_dir().join("scenarios/supply_continuous.toml"));
    assert_eq!(kind, "supply");
    let builtin = SupplyModel::build(&serde_json::from_value(params).unwrap()).unwrap();
    let (kind, sys_run, params) =
        scenario(&data_dir().join("scenarios/systems/supply_continuous.toml"));
    assert_eq!(kind, "system");
    assert_eq!(run, sys_run, "the two files ask for the same run");
    let system = SystemModel::build(&serde_json::from_value(params).unwrap()).unwrap();
    let s = settings(&run);
    (builtin.simulate(&s).unwrap(), system.simulate(&s).unwrap())
}

/// `|a − b| / max(|a|, |b|, floor)`.
fn rel(a: f64, b: f64, floor: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(floor)
}

#[test]
fn the_supply_system_file_reproduces_the_builtin_kind() {
    let (builtin, system) = runs();
    assert_eq!(builtin.rows.len(), system.rows.len());
    assert_eq!(builtin.outcome, system.outcome);
    // Trajectory: every column, relative to the column's own scale (a flow that is 0 before
    // the demand starts is compared on the scale it reaches).
    let n_col = builtin.rows[0].len();
    assert_eq!(
        system.rows[0].len(),
        n_col,
        "the file records the kind's columns"
    );
    let mut worst: f64 = 0.0;
    for c in 0..n_col {
        let scale = builtin.rows.iter().map(|r| r[c].abs()).fold(0.0, f64::max);
        for (a, b) in builtin.rows.iter().zip(&system.rows) {
            worst = worst.max(rel(a[c], b[c], 1e-12 * scale.max(f64::MIN_POSITIVE)));
        }
    }
    // Ledger, per block and per channel, relative to the energy in.
    let input = builtin.ledger[0].1;
    assert!(input > 1.0, "the run does work: {input} J");
    for (a, b) in builtin.blocks.iter().zip(&system.blocks) {
        assert_eq!(a.block, b.block);
        for (x, y) in [
            (a.input_j, b.input_j),
            (a.output_j, b.output_j),
            (a.dissipated_j, b.dissipated_j),
            (a.event_loss_j, b.event_loss_j),
            (a.stored_change_j, b.stored_change_j),
        ] {
            worst = worst.max(rel(x, y, 1e-12 * input));
        }
        for (x, y) in a.channels.iter().zip(&b.channels) {
            assert_eq!(x.name, y.name);
            worst = worst.max(rel(x.energy_j, y.energy_j, 1e-12 * input));
        }
    }
    println!("largest relative difference, trajectory and ledger: {worst:e}");
    assert!(worst <= 1e-9, "largest relative difference {worst:e}");
    // The named totals: energy in is the electrical input, delivered the work at the inlet
    // plus the line's kinetic flux (the demand block's output).
    let named = |run: &Run, name: &str| run.ledger.iter().find(|r| r.0 == name).unwrap().1;
    assert!(
        rel(
            named(&builtin, "electrical_input"),
            named(&system, "energy_in"),
            0.0
        ) <= 1e-9
    );
    let delivered =
        named(&builtin, "hydraulic_work_delivered") + named(&builtin, "line_kinetic_flux");
    assert!(rel(delivered, named(&system, "demand.delivered"), 0.0) <= 1e-9);
}

#[test]
fn the_supply_system_ledger_closes() {
    let (_, system) = runs();
    let metric = |name: &str| {
        system
            .metrics
            .iter()
            .find(|m| m.name == name)
            .and_then(|m| m.value.defined())
            .unwrap()
    };
    // At rtol 1e-6 the ledger closes to the integration error of the quadratures, ~1e-6 of
    // the input; 1e-5 allows for it.
    assert!(
        metric("ledger_relative_residual") < 1e-5,
        "{}",
        metric("ledger_relative_residual")
    );
    assert!(metric("efficiency") > 0.0 && metric("efficiency") < 1.0);
}
