//! Every block type of the library through the generic tests: its example builds, its
//! documentation lists its signals, its analytic Jacobian matches central differences and its
//! power balance closes, at its initial state moved by 0.3 of each state's scale and its
//! operating point.

use sim_core::testing::{check_jacobian_fd, check_power_balance};
use systems::BLOCK_TYPES;

#[test]
fn the_library_has_at_least_eighteen_types_with_unique_names() {
    assert!(BLOCK_TYPES.len() >= 18, "{} types", BLOCK_TYPES.len());
    for (i, t) in BLOCK_TYPES.iter().enumerate() {
        assert!(
            BLOCK_TYPES[..i].iter().all(|o| o.name != t.name),
            "type `{}` twice",
            t.name
        );
    }
}

#[test]
fn every_example_builds_and_its_description_lists_every_signal_with_its_unit() {
    for t in BLOCK_TYPES {
        let built = t
            .build_example()
            .unwrap_or_else(|e| panic!("{}: {e}", t.name));
        let b = &built.block;
        let text = t.describe();
        for s in b.states().iter().chain(b.inputs()).chain(b.outputs()) {
            assert!(
                text.contains(s.name) && text.contains(&format!("[{}]", s.unit)),
                "{}: `{}` [{}] missing from\n{text}",
                t.name,
                s.name,
                s.unit
            );
        }
        assert_eq!(built.scales.len(), b.states().len(), "{}: scales", t.name);
        for (name, _) in t.defaults {
            assert!(
                b.inputs().iter().any(|s| s.name == *name),
                "{}: default for `{name}`, which is not an input",
                t.name
            );
        }
    }
}

#[test]
fn every_block_passes_the_jacobian_and_power_balance_checks() {
    for t in BLOCK_TYPES {
        let built = t.build_example().unwrap();
        let b = &built.block;
        let mut x = built.initial.clone().unwrap_or_else(|| {
            let mut x = vec![0.0; b.states().len()];
            b.initial_state(&mut x);
            x
        });
        for (xi, s) in x.iter_mut().zip(&built.scales) {
            *xi += 0.3 * s;
        }
        let u = t.operating_point;
        assert_eq!(u.len(), b.inputs().len(), "{}: operating point", t.name);
        // 1e-5: central differences with a 1e-6 relative step resolve the partials of these
        // smooth relations to about 1e-9; the margin covers the regularised square roots.
        check_jacobian_fd(b.as_ref(), 0.3, &x, u, 1e-5)
            .unwrap_or_else(|e| panic!("{}: {e}", t.name));
        // 1e-6: dE/dt is a central difference of the stored energy along the flow.
        check_power_balance(b.as_ref(), 0.3, &x, u, 1e-6)
            .unwrap_or_else(|e| panic!("{}: {e}", t.name));
    }
}

#[test]
fn a_bad_parameter_is_named_by_the_type() {
    let t = systems::registry::find("hanging_mass").unwrap();
    let err = (t.build)(&serde_json::json!({ "mass_kg": -1.0 }))
        .err()
        .unwrap();
    assert!(err.to_string().contains("mass_kg"), "{err}");
    let err = (t.build)(&serde_json::json!({ "mass": 1.0 }))
        .err()
        .unwrap();
    assert!(err.to_string().contains("mass"), "{err}");
}
