//! data/scenarios/systems/pvr_bundle_lift.toml: the Ch. III PVR bundle lifting a 20 kg mass
//! off an end stop from the Ch. IV supply through an on/off valve. Checked: the ledger closes
//! to 1e-6 of the input at the file's rtol 1e-8; the mass never passes the stop and rests on
//! it until the valve opens; it comes to rest where the recruitment crate's bundle force at
//! the final pressure equals m g (static equilibrium, solved here independently); and the
//! bundle block's inlet conductance and liquid compliance, stiff, do not change the motion.

use coupled_sim::{Model, Run};
use recruitment::{Bundle, UnitRegime};
use serde_json::Value;
use systems::SystemModel;

use crate::files::{data_dir, scenario, settings};

fn file() -> (Value, Value) {
    let (kind, run, params) = scenario(&data_dir().join("scenarios/systems/pvr_bundle_lift.toml"));
    assert_eq!(kind, "system");
    (run, params)
}

fn simulate(params: &Value, run: &Value) -> (SystemModel, Run) {
    let model = SystemModel::build(&serde_json::from_value(params.clone()).unwrap()).unwrap();
    let run = model.simulate(&settings(run)).unwrap();
    assert_eq!(run.outcome, "completed");
    (model, run)
}

fn column(model: &SystemModel, name: &str) -> usize {
    model.columns().iter().position(|c| c.name == name).unwrap()
}

/// The bundle block's `params` in the file's tree.
fn bundle_block(params: &mut Value) -> &mut Value {
    params["block"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|b| b["name"] == "bundle")
        .unwrap()
}

#[test]
fn the_bundle_lifts_the_mass_to_where_its_force_is_the_weight() {
    let (run_table, mut params) = file();
    assert_eq!(run_table["rtol"].as_f64(), Some(1e-8));
    let (model, run) = simulate(&params, &run_table);
    let (y, v, pb, held) = (
        column(&model, "mass.position"),
        column(&model, "mass.velocity"),
        column(&model, "bundle.inner_pressure"),
        column(&model, "mass.held"),
    );
    // The criterion: the ledger closes to 1e-6 of the input at rtol 1e-8.
    let residual = run
        .metrics
        .iter()
        .find(|m| m.name == "ledger_relative_residual")
        .and_then(|m| m.value.defined())
        .unwrap();
    println!("ledger relative residual {residual:e}");
    assert!(residual < 1e-6, "{residual:e}");
    // On the stop, held, until the valve opens at 0.1 s; never below it.
    for r in run.rows.iter().filter(|r| r[0] <= 0.1) {
        assert_eq!((r[y], r[v], r[held]), (0.0, 0.0, 1.0), "t = {}", r[0]);
    }
    assert!(run.rows.iter().all(|r| r[y] >= -1e-12));
    // Static equilibrium at the final pressure, from the recruitment crate: the contraction
    // x* with F_b(x*/l0, p) = m g (the bundle force falls with strain; bisection).
    let last = run.rows.last().unwrap();
    let bundle: Bundle = Bundle::new(
        serde_json::from_value(bundle_block(&mut params)["params"]["bundle"].clone()).unwrap(),
    )
    .unwrap();
    let (p_end, weight) = (last[pb], 20.0 * 9.81);
    let l0 = bundle.initial_length_m();
    let excess = |eps: f64| bundle.evaluate_pvr(eps, p_end).unwrap().force_n - weight;
    let (mut lo, mut hi) = (0.0, 0.3);
    assert!(excess(lo) > 0.0 && excess(hi) < 0.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if excess(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let x_star = 0.5 * (lo + hi) * l0;
    println!(
        "at rest at {} m, static equilibrium {x_star} m at {p_end} Pa; velocity {} m/s",
        last[y], last[v]
    );
    // At rest (the swing decayed through the valve's throttling by ~2.3 s of 4 s), so the
    // position is the equilibrium to the integration error: 1e-6 relative.
    assert!(last[v].abs() < 1e-7, "{}", last[v]);
    assert!(
        (last[y] - x_star).abs() <= 1e-6 * x_star,
        "{} vs {x_star}",
        last[y]
    );
    // Passive recruitment at work: the thick-bladder unit is pressurised but in lag (held
    // past its own free strain), so only the thin-bladder unit lifts.
    let e = bundle.evaluate_pvr(x_star / l0, p_end).unwrap();
    assert_eq!(
        (e.units[0].regime, e.units[1].regime),
        (UnitRegime::Engaged, UnitRegime::Lag)
    );
}

#[test]
fn the_bundle_blocks_stiff_inlet_and_compliance_do_not_change_the_motion() {
    let (run_table, mut params) = file();
    let (model, nominal) = simulate(&params, &run_table);
    let y = column(&model, "mass.position");
    {
        let b = &mut bundle_block(&mut params)["params"];
        b["inlet_conductance_m3_per_s_per_pa"] = Value::from(1e-7);
        b["bulk_modulus_pa"] = Value::from(2.2e10);
    }
    let (_, stiffer) = simulate(&params, &run_table);
    let stroke = nominal.rows.iter().map(|r| r[y]).fold(0.0, f64::max);
    let largest_difference = |other: &Run| {
        nominal
            .rows
            .iter()
            .zip(&other.rows)
            .map(|(a, b)| (a[y] - b[y]).abs())
            .fold(0.0, f64::max)
    };
    let worst = largest_difference(&stiffer);
    println!("largest position difference with G x 10 and beta x 10: {worst:e} m of {stroke} m");
    // The nominal inlet drops ~1 kPa of ~450 kPa at the largest flow (~1e-5 m^3/s), the
    // liquid stores C p ~1e-5 of the bundle's volume change: during the swing the positions
    // differ by about the first, 2.6e-3 of the stroke (measured); at rest not at all (the
    // equilibrium test). 1e-2 is the margin.
    assert!(worst < 1e-2 * stroke, "{worst:e}");
    // ... and the comparison can fail: a soft inlet (G / 100) lags the fill visibly.
    bundle_block(&mut params)["params"]["inlet_conductance_m3_per_s_per_pa"] = Value::from(1e-10);
    let (_, soft) = simulate(&params, &run_table);
    let soft_diff = largest_difference(&soft);
    println!("with G / 100: {soft_diff:e} m");
    assert!(soft_diff > 10.0 * worst, "{soft_diff:e} vs {worst:e}");
}
