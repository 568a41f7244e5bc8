//! The `pvr_bundle` block against the recruitment crate it wraps: its force is the crate's PVR
//! bundle force, and the flow it draws is the crate's volume rate plus the stated liquid
//! compliance, at a grid of pressures and contractions covering every unit regime (below
//! threshold, lag, engaged); its Jacobian and power balance hold across that grid; bad
//! parameters are refused by name.

use recruitment::{Bundle, UnitRegime};
use serde_json::{Value, json};
use sim_core::testing::{check_jacobian_fd, check_power_balance};
use systems::registry;

use crate::files::data_dir;

/// The Chapter III two-unit PVR bundle's `params` (`data/params/ch3_pvr_bundle.json`).
fn bundle_params() -> Value {
    let text = std::fs::read_to_string(data_dir().join("params/ch3_pvr_bundle.json")).unwrap();
    let file: Value = serde_json::from_str(&text).unwrap();
    file["params"].clone()
}

const G: f64 = 1e-8;
const VF: f64 = 2e-5;
const BETA: f64 = 2.2e9;

fn block_params(bundle: Value) -> Value {
    json!({
        "bundle": bundle,
        "inlet_conductance_m3_per_s_per_pa": G,
        "fluid_volume_m3": VF,
        "bulk_modulus_pa": BETA,
    })
}

fn build(params: &Value) -> Result<Box<dyn sim_core::EnergyAccounting>, sim_core::ParamError> {
    let t = registry::find("pvr_bundle").unwrap();
    (t.build)(params).map(|b| b.block)
}

/// Units' pressures [Pa] and contractions [m] of the grid: the LTPMU's threshold is about
/// 29 kPa, the HTPMU's 176 kPa (the file's source note), so the grid has both below threshold,
/// one or both in lag at larger strains, and both engaged.
const PRESSURES: [f64; 7] = [1.0e4, 4.0e4, 8.0e4, 1.5e5, 2.2e5, 3.2e5, 4.5e5];
const CONTRACTIONS: [f64; 5] = [0.0015, 0.006, 0.013, 0.021, 0.029];

#[test]
fn force_and_flow_are_the_recruitment_crates_at_a_grid_of_pressures_and_contractions() {
    let params = bundle_params();
    let bundle = Bundle::new(serde_json::from_value(params.clone()).unwrap()).unwrap();
    let block = build(&block_params(params)).unwrap();
    let l0 = bundle.initial_length_m();
    let c = VF / BETA;
    let mut regimes = std::collections::BTreeSet::new();
    for &p in &PRESSURES {
        for &x in &CONTRACTIONS {
            // Port 5 kPa above the units, contracting at 2 cm/s.
            let (port, rate) = (p + 5e3, 0.02);
            let u = [port, x, rate];
            let e = bundle.evaluate_pvr(x / l0, p).unwrap();
            regimes.extend(e.units.iter().map(|u| format!("{:?}", u.regime)));
            let mut y = [0.0; 3];
            block.eval_outputs(0.0, &[p], &u, &mut y).unwrap();
            let mut d = [0.0];
            block.eval_derivatives(0.0, &[p], &u, &mut d).unwrap();
            assert_eq!(y[0], e.force_n, "force at {p} Pa, {x} m");
            assert_eq!(y[2], p);
            // The port flow through the inlet, G (P - p_b).
            let q = G * (port - p);
            assert!((y[1] - q).abs() <= 1e-15 * q, "{} vs {q}", y[1]);
            // ... is the bundle's volume rate (the crate's partials) plus the liquid's C dp/dt.
            let volume_rate =
                e.dvolume_dstrain_m3 / l0 * rate + (e.dvolume_dpressure_m3_per_pa + c) * d[0];
            // 1e-12: one division and its product again.
            assert!(
                (y[1] - volume_rate).abs() <= 1e-12 * q,
                "at {p} Pa, {x} m: flow {} vs volume rate {volume_rate}",
                y[1]
            );
        }
    }
    for r in [
        UnitRegime::BelowThreshold,
        UnitRegime::Lag,
        UnitRegime::Engaged,
    ] {
        assert!(regimes.contains(&format!("{r:?}")), "{regimes:?}");
    }
    // In the lag regime the volume depends on pressure: the state's rate is far below the
    // engaged bundle's (C only), which is the reason the block has a pressure state.
    let e = bundle.evaluate_pvr(0.029 / l0, 1.5e5).unwrap();
    assert!(e.dvolume_dpressure_m3_per_pa > 100.0 * c, "{e:?}");
}

#[test]
fn the_jacobian_and_power_balance_hold_in_every_regime() {
    let params = bundle_params();
    let bundle = Bundle::new(serde_json::from_value(params.clone()).unwrap()).unwrap();
    let block = build(&block_params(params)).unwrap();
    for &p in &PRESSURES {
        for &x in &CONTRACTIONS {
            let e = bundle
                .evaluate_pvr(x / bundle.initial_length_m(), p)
                .unwrap();
            let lag = e.units.iter().any(|u| u.regime == UnitRegime::Lag);
            // 1e-5 as for every block. With a unit in lag, the reference's step in the
            // contraction (1e-6 of it, ~1e-8 m) differentiates the last-bit rounding of the
            // crate's free-strain root (the lag volume does not depend on the contraction:
            // its partial is 0, the difference quotient ~1e-2 Pa/(s m) against entries ~1e2):
            // 1e-3 there. The lag units' own second partial is a central difference of the
            // crate's V_P (module docs), resolved to about 1e-7.
            let rtol = if lag { 1e-3 } else { 1e-5 };
            for &rate in &[0.02, -0.015] {
                let u = [p + 5e3, x, rate];
                check_jacobian_fd(block.as_ref(), 0.0, &[p], &u, rtol)
                    .unwrap_or_else(|e| panic!("{p} Pa, {x} m, {rate} m/s: {e}"));
                check_power_balance(block.as_ref(), 0.0, &[p], &u, 1e-6)
                    .unwrap_or_else(|e| panic!("{p} Pa, {x} m, {rate} m/s: {e}"));
            }
        }
    }
}

#[test]
fn below_zero_gauge_the_units_are_idle_and_the_block_stays_defined() {
    let block = build(&block_params(bundle_params())).unwrap();
    let (mut y, mut d) = ([0.0; 3], [0.0]);
    let u = [0.0, 0.01, 0.0];
    block.eval_outputs(0.0, &[-200.0], &u, &mut y).unwrap();
    block.eval_derivatives(0.0, &[-200.0], &u, &mut d).unwrap();
    assert_eq!(y[0], 0.0);
    // Only the liquid's compliance: dp/dt = G (0 - p) / C.
    let expect = G * 200.0 / (VF / BETA);
    assert!((d[0] - expect).abs() <= 1e-12 * expect, "{}", d[0]);
    // A contraction outside the strain domain is a named evaluation error, not NaN.
    let err = block
        .eval_outputs(0.0, &[1e5], &[1e5, -0.01, 0.0], &mut y)
        .unwrap_err();
    assert!(err.to_string().contains("strain"), "{err}");
}

#[test]
fn bad_bundle_parameters_are_refused_by_name() {
    let mut contact = bundle_params();
    contact["lag_model"] = json!("contact_at_threshold");
    let mut resistive = bundle_params();
    resistive["resistive_force"] = json!({ "stiffness_n": 100.0, "buckling_force_n": 5.0 });
    let mut corrected = bundle_params();
    corrected["units"][0]["muscle"]["force_law"] =
        json!({ "kind": "corrected", "force_correction": 0.97, "strain_correction": 1.57 });
    for (params, name) in [
        (block_params(contact), "lag_model"),
        (block_params(resistive), "resistive_force"),
        (block_params(corrected), "force_law"),
    ] {
        let err = build(&params).err().unwrap();
        assert!(err.to_string().contains(name), "{name}: {err}");
    }
    for field in [
        "inlet_conductance_m3_per_s_per_pa",
        "fluid_volume_m3",
        "bulk_modulus_pa",
    ] {
        let mut params = block_params(bundle_params());
        params[field] = json!(0.0);
        let err = build(&params).err().unwrap();
        assert!(err.to_string().contains(field), "{field}: {err}");
    }
    let mut params = block_params(bundle_params());
    params["volume"] = json!(1.0);
    let err = build(&params).err().unwrap();
    assert!(err.to_string().contains("volume"), "{err}");
}
