//! `load_force`, a force applied to a load from outside (an FMU's external load): a mass under a
//! constant applied force follows the closed form, and in the PVR bundle lift a force pulling
//! the mass down is work delivered out of the system, with the ledger still closing.

use coupled_sim::{Model, RunSettings};
use systems::SystemModel;

use crate::files::{data_dir, definition, scenario};

#[test]
fn a_mass_under_an_applied_force_rises_as_the_closed_form() {
    let def = definition(
        r#"
[[block]]
name = "mass"
type = "hanging_mass"
params = { mass_kg = 2.0, gravity_m_per_s2 = 9.81 }

[[block]]
name = "push"
type = "load_force"

[[wire]]
from = "push.force"
to = "mass.force"

[[wire]]
from = "mass.velocity"
to = "push.velocity"

[[component]]
name = "applied"
type = "constant"
drives = "push.applied"
params = { value = 30.0 }
"#,
    );
    let model = SystemModel::new(&def).unwrap();
    let t_end_s = 0.5;
    let run = model
        .simulate(&RunSettings {
            t_end_s,
            output_times_s: vec![0.0, t_end_s],
            rtol: 1e-10,
        })
        .unwrap();
    // y = (F/m - g) t^2 / 2 from rest at 0.
    let rise = (30.0 / 2.0 - 9.81) * t_end_s * t_end_s / 2.0;
    let column = |name: &str| model.columns().iter().position(|c| c.name == name).unwrap();
    let y = run.rows[1][column("mass.position")];
    assert!((y - rise).abs() <= 1e-9 * rise, "{y} against {rise}");
    // The force lifts the mass: the work against it, delivered, is -F y.
    let named = |name: &str| run.ledger.iter().find(|r| r.0 == name).unwrap().1;
    let delivered = named("push.delivered");
    assert!(
        (delivered + 30.0 * rise).abs() <= 1e-8 * 30.0 * rise,
        "{delivered}"
    );
}

#[test]
fn a_load_pulling_on_the_bundle_lift_is_delivered_work_and_the_ledger_closes() {
    let (_, _, mut params) = scenario(&data_dir().join("scenarios/systems/pvr_bundle_lift.toml"));
    let blocks = params["block"].as_array_mut().unwrap();
    blocks.push(serde_json::json!({"name": "load", "type": "load_force"}));
    let wires = params["wire"].as_array_mut().unwrap();
    wires.push(serde_json::json!({"from": "load.force", "to": "mass.force"}));
    wires.push(serde_json::json!({"from": "mass.velocity", "to": "load.velocity"}));
    let components = params["component"].as_array_mut().unwrap();
    components.push(serde_json::json!({
        "name": "pull", "type": "constant", "drives": "load.applied", "params": {"value": -20.0}
    }));
    let model = SystemModel::new(&serde_json::from_value(params).unwrap()).unwrap();
    let run = model
        .simulate(&RunSettings {
            t_end_s: 4.0,
            output_times_s: vec![0.0, 4.0],
            rtol: 1e-8,
        })
        .unwrap();
    let named = |name: &str| run.ledger.iter().find(|r| r.0 == name).unwrap().1;
    let rise = run.rows[1][model
        .columns()
        .iter()
        .position(|c| c.name == "mass.position")
        .unwrap()];
    assert!(rise > 1e-3, "the bundle lifts the mass: {rise} m");
    // A constant 20 N pulled down over the rise: delivered exactly 20 N x rise (to the
    // quadrature's integration error).
    let delivered = named("load.delivered");
    assert!(
        (delivered - 20.0 * rise).abs() <= 1e-6 * 20.0 * rise,
        "{delivered} J against {} J",
        20.0 * rise
    );
    let residual = run
        .metrics
        .iter()
        .find(|m| m.name == "ledger_relative_residual")
        .and_then(|m| m.value.defined())
        .unwrap();
    // As the example without the load: the ledger closes to the integration error.
    assert!(residual < 1e-6, "{residual:e}");
}
