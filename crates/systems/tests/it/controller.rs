//! The `inverse_dynamics` block against the tracking model's own controller: at a grid of
//! times, positions and velocities its force and pressure command equal what
//! `coupled_sim::tracking::TrackedLoad` computes for its path with every unit recruited (the
//! very code, shared), its Jacobian matches central differences over that grid, and a bundle
//! it cannot drive at one pressure is refused by name.

use coupled_sim::tracking::{LoadParams, TrackedLoad};
use recruitment::{Bundle, BundleParams};
use serde_json::{Value, json};
use sim_core::testing::check_jacobian_fd;
use systems::registry;

use crate::files::data_dir;

fn params(name: &str) -> Value {
    let text = std::fs::read_to_string(data_dir().join("params").join(name)).unwrap();
    serde_json::from_str::<Value>(&text).unwrap()["params"].clone()
}

#[test]
fn the_block_commands_what_the_tracking_models_controller_commands() {
    let bundle = params("ch4_avr_bundle.json");
    let tracking = params("ch4_tracking.json");
    let mass = 6.0;
    let load: LoadParams = serde_json::from_value(json!({
        "mass_kg": mass,
        "gravity_m_per_s2": tracking["gravity_m_per_s2"],
        "path": tracking["path"],
        "controller": tracking["controller"],
    }))
    .unwrap();
    let path = load.path;
    let bundle_params: BundleParams = serde_json::from_value(bundle.clone()).unwrap();
    let tracked = TrackedLoad::new(Bundle::new(bundle_params).unwrap(), load).unwrap();
    let top = (tracked.ladder().len() - 1) as f64;
    assert_eq!(tracked.ladder()[top as usize].n_recruited(), 3);
    let block = (registry::find("inverse_dynamics").unwrap().build)(&json!({
        "bundle": bundle,
        "mass_kg": mass,
        "gravity_m_per_s2": tracking["gravity_m_per_s2"],
        "natural_frequency_rad_per_s": tracking["controller"]["natural_frequency_rad_per_s"],
        "damping_ratio": tracking["controller"]["damping_ratio"],
    }))
    .unwrap()
    .block;
    let mut n = 0;
    for t in [0.0, 0.7, 1.3, 2.2, 3.9] {
        let (xr, vr, ar) = path.reference(t);
        for x in [0.0, 0.003, 0.009, 0.017] {
            for v in [-0.03, 0.0, 0.02] {
                let u = [xr, vr, ar, x, v];
                let mut y = [0.0; 2];
                block.eval_outputs(t, &[], &u, &mut y).unwrap();
                let model = tracked.operate(t, &[x, v, top], 4.5e5, false).unwrap();
                let p_req = tracked.required_pressure_pa(t, x, v, top).unwrap();
                // The same operations in the same order: equal to the last bit.
                assert_eq!(y[0], model.target_force_n, "force at t {t}, x {x}, v {v}");
                assert_eq!(y[1], p_req, "pressure at t {t}, x {x}, v {v}");
                // 1e-5 as for every block (the engagement pressure's slope is implicit);
                // not at the stop, where the difference would step outside the strain domain.
                if x > 0.0 {
                    check_jacobian_fd(block.as_ref(), t, &[], &u, 1e-5)
                        .unwrap_or_else(|e| panic!("t {t}, x {x}, v {v}: {e}"));
                }
                n += 1;
            }
        }
    }
    assert_eq!(n, 60);
}

#[test]
fn a_bundle_of_different_muscles_is_refused_by_name() {
    let err = (registry::find("inverse_dynamics").unwrap().build)(&json!({
        "bundle": params("ch3_pvr_bundle.json"),
        "mass_kg": 1.0,
        "natural_frequency_rad_per_s": 30.0,
        "damping_ratio": 1.0,
    }))
    .err()
    .unwrap();
    assert!(err.to_string().contains("muscle"), "{err}");
    let err = (registry::find("inverse_dynamics").unwrap().build)(&json!({
        "bundle": params("ch4_avr_bundle.json"),
        "mass_kg": -1.0,
        "natural_frequency_rad_per_s": 30.0,
        "damping_ratio": 1.0,
    }))
    .err()
    .unwrap();
    assert!(err.to_string().contains("mass_kg"), "{err}");
}
