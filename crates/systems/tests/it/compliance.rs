//! The decision of docs/DECISIONS.md (a muscle behind a flow-causal valve meets it through a
//! compliant `hydraulic_volume` whose bulk modulus is a numerical stiffness): results do not
//! depend on that parameter. A Table 3 muscle (without braid friction) lifts a 5 kg mass through a valve from a
//! 500 kPa source; the volume is a 0.1 cm³ hose, so the liquid it stores, `V Δp / β`, is
//! 2e-5 of the muscle's volume change at β = 2.2 GPa (water) and ten times less at 22 GPa:
//! the trajectories at the two stiffnesses agree to that order, and the ledger closes at both.

use coupled_sim::{Model, RunSettings};
use systems::SystemModel;
use systems::definition::{BlockDef, SystemDefinition};

use crate::files::{data_dir, definition};

fn system(bulk_modulus_pa: f64) -> SystemDefinition {
    let mut def = definition(&format!(
        r#"
[[block]]
name = "source"
type = "constant"
params = {{ value = 5.0e5, unit = "Pa" }}

[[block]]
name = "valve"
type = "valve"
params = {{ fluid = {{ density_kg_per_m3 = 998.0 }}, orifice = {{ discharge_coefficient = 0.7, max_area_m2 = 2.0e-7, transition_pressure_pa = 1000.0 }} }}

[[block]]
name = "hose"
type = "hydraulic_volume"
params = {{ volume_m3 = 1.0e-7, bulk_modulus_pa = {bulk_modulus_pa:e}, initial_gauge_pressure_pa = 3.1e5 }}

[[block]]
name = "load"
type = "hanging_mass"
params = {{ mass_kg = 5.0 }}

[[wire]]
from = "source.value"
to = "valve.upstream_pressure"
[[wire]]
from = "hose.gauge_pressure"
to = "valve.downstream_pressure"
[[wire]]
from = "valve.flow"
to = "hose.inflow"
[[wire]]
from = "muscle.flow"
to = "hose.outflow"
[[wire]]
from = "hose.gauge_pressure"
to = "muscle.gauge_pressure"
[[wire]]
from = "load.position"
to = "muscle.contraction"
[[wire]]
from = "load.velocity"
to = "muscle.contraction_rate"
[[wire]]
from = "muscle.force"
to = "load.force"

[ledger]
input = ["valve"]

[outputs]
signals = ["load.position", "load.velocity", "hose.gauge_pressure"]
"#
    ));
    let file = std::fs::read_to_string(data_dir().join("params/table3_fam.json")).unwrap();
    let mut file: serde_json::Value = serde_json::from_str(&file).unwrap();
    // Without braid friction: the calibrated Table 3 friction (0.1 x 500 kPa on the sleeve)
    // would hold this light load nearly still, and the test is about the hydraulic node.
    file["params"].as_object_mut().unwrap().remove("friction");
    def.blocks.push(BlockDef {
        name: "muscle".into(),
        kind: "muscle".into(),
        params: serde_json::json!({ "muscle": file["params"] }),
        initial: Default::default(),
    });
    def
}

fn run(bulk_modulus_pa: f64) -> coupled_sim::Run {
    let model = SystemModel::new(&system(bulk_modulus_pa)).unwrap();
    let times: Vec<f64> = (0..=40).map(|k| k as f64 * 0.025).collect();
    model
        .simulate(&RunSettings {
            t_end_s: 1.0,
            output_times_s: times,
            rtol: 1e-8,
        })
        .unwrap()
}

#[test]
fn the_volumes_bulk_modulus_is_numerical_only() {
    let (water, stiffer) = (run(2.2e9), run(2.2e10));
    let stroke = water.rows.iter().map(|r| r[1]).fold(f64::MIN, f64::max);
    assert!(stroke > 5e-3, "the muscle lifts the mass: {stroke} m");
    let mut worst: f64 = 0.0;
    for (a, b) in water.rows.iter().zip(&stiffer.rows) {
        worst = worst.max((a[1] - b[1]).abs() / stroke);
    }
    println!(
        "largest position difference between beta = 2.2e9 and 2.2e10 Pa: {worst:e} of the stroke"
    );
    // Stored liquid 2e-5 of the muscle's volume change (module docs); 1e-4 is the margin.
    assert!(worst < 1e-4, "{worst:e}");
    // The comparison can fail: a node as soft as an air-filled hose (β = 2.2 MPa, the stored
    // liquid then 0.02 of the muscle's volume change) moves the mass measurably differently.
    let soft = run(2.2e6);
    let soft_diff = water
        .rows
        .iter()
        .zip(&soft.rows)
        .map(|(a, b)| (a[1] - b[1]).abs() / stroke)
        .fold(0.0, f64::max);
    assert!(
        soft_diff > 10.0 * worst && soft_diff > 1e-3,
        "{soft_diff:e}"
    );
    for r in [&water, &stiffer] {
        let residual = r
            .metrics
            .iter()
            .find(|m| m.name == "ledger_relative_residual")
            .and_then(|m| m.value.defined())
            .unwrap();
        assert!(residual < 1e-6, "{residual}");
    }
}
