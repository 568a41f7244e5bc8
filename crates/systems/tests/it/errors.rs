//! Bad system files: each mistake is its named error, naming the block, wire or component by
//! index and text and saying what was expected.

use systems::{SystemError, SystemModel};

use crate::files::definition;

/// A small valid system: a constant force on a hanging mass (a weight that holds it).
const BASE: &str = r#"
[[block]]
name = "weight"
type = "constant"
params = { value = 49.05, unit = "N" }

[[block]]
name = "mass"
type = "hanging_mass"
params = { mass_kg = 5.0 }
"#;

fn error(extra: &str) -> SystemError {
    SystemModel::new(&definition(&format!("{BASE}{extra}")))
        .err()
        .expect("the file is rejected")
}

const FORCE_WIRE: &str = "\n[[wire]]\nfrom = \"weight.value\"\nto = \"mass.force\"\n";

#[test]
fn the_base_system_builds() {
    assert!(SystemModel::new(&definition(&format!("{BASE}{FORCE_WIRE}"))).is_ok());
}

#[test]
fn an_unknown_block_type_lists_the_library() {
    let e = error("[[block]]\nname = \"x\"\ntype = \"flux_capacitor\"\n");
    assert!(
        matches!(&e, SystemError::UnknownBlockType { index: 2, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("flux_capacitor") && e.to_string().contains("hanging_mass"));
}

#[test]
fn two_blocks_with_one_name_are_rejected() {
    let e = error("[[block]]\nname = \"mass\"\ntype = \"tank\"\n");
    assert_eq!(
        e,
        SystemError::DuplicateBlock {
            index: 2,
            name: "mass".into(),
            first: 1
        }
    );
}

#[test]
fn a_bad_parameter_names_the_block_and_the_field() {
    let e =
        error("[[block]]\nname = \"m2\"\ntype = \"hanging_mass\"\nparams = { mass_kg = 0.0 }\n");
    assert!(
        matches!(&e, SystemError::BlockParams { index: 2, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("mass_kg"), "{e}");
}

#[test]
fn an_unknown_signal_names_the_wire_and_the_signals_it_could_be() {
    let e = error("[[wire]]\nfrom = \"weight.value\"\nto = \"mass.forse\"\n");
    let text = e.to_string();
    assert!(
        text.contains("wire 0") && text.contains("mass.forse") && text.contains("force [N]"),
        "{text}"
    );
    let e = error("[[wire]]\nfrom = \"wieght.value\"\nto = \"mass.force\"\n");
    assert!(e.to_string().contains("no block is named `wieght`"), "{e}");
}

#[test]
fn a_unit_mismatch_names_both_units() {
    let e = error(
        "[[block]]\nname = \"p\"\ntype = \"constant\"\nparams = { value = 1.0, unit = \"Pa\" }\n\
         [[wire]]\nfrom = \"p.value\"\nto = \"mass.force\"\n",
    );
    assert_eq!(
        e,
        SystemError::UnitMismatch {
            index: 0,
            from: "p.value".into(),
            to: "mass.force".into(),
            from_unit: "Pa",
            to_unit: "N",
        }
    );
}

#[test]
fn a_wire_into_an_output_is_rejected() {
    let e = error("[[wire]]\nfrom = \"weight.value\"\nto = \"mass.velocity\"\n");
    assert!(
        matches!(&e, SystemError::WireIntoOutput { index: 0, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("force [N]"), "{e}");
}

#[test]
fn an_input_without_a_driver_or_default_is_named() {
    let e = error(&format!(
        "{FORCE_WIRE}[[block]]\nname = \"arm\"\ntype = \"pulley\"\nparams = {{ radius_m = 0.02, direction = 1.0 }}\n"
    ));
    assert_eq!(
        e,
        SystemError::Unconnected {
            input: "arm.force".into(),
            unit: "N"
        }
    );
}

#[test]
fn an_algebraic_loop_names_the_cycle() {
    let e = error(&format!(
        "{FORCE_WIRE}[[block]]\nname = \"pd\"\ntype = \"pd_controller\"\n\
         params = {{ proportional_gain = 1.0, derivative_gain = 0.0, input_unit = \"rad\", output_unit = \"rad\" }}\n\
         [[wire]]\nfrom = \"pd.command\"\nto = \"pd.reference\"\n\
         [[wire]]\nfrom = \"pd.command\"\nto = \"pd.measured\"\n"
    ));
    let SystemError::AlgebraicLoop { cycle } = &e else {
        panic!("{e}");
    };
    assert_eq!(cycle, &vec![String::from("pd.command")]);
}

#[test]
fn an_input_driven_by_a_wire_and_a_component_is_rejected() {
    let e = error(&format!(
        "{FORCE_WIRE}[[component]]\nname = \"push\"\ntype = \"constant\"\ndrives = \"mass.force\"\nparams = {{ value = 1.0 }}\n"
    ));
    assert!(matches!(&e, SystemError::DrivenTwice { .. }), "{e}");
    assert!(
        e.to_string().contains("wire 0") && e.to_string().contains("component 0 (`push`)"),
        "{e}"
    );
}

#[test]
fn an_unknown_component_type_and_bad_component_params_are_named() {
    let e = error(&format!(
        "{FORCE_WIRE}[[component]]\nname = \"c\"\ntype = \"gearbox\"\n"
    ));
    assert!(
        matches!(&e, SystemError::UnknownComponentType { index: 0, .. }),
        "{e}"
    );
    let e = error(&format!(
        "{FORCE_WIRE}[[component]]\nname = \"limits\"\ntype = \"accumulator_limits\"\nparams = {{ accumulator = \"mass\" }}\n"
    ));
    assert!(
        e.to_string()
            .contains("is a `hanging_mass` block, expected an `accumulator`"),
        "{e}"
    );
}

#[test]
fn a_bad_recorded_signal_or_initial_state_is_named() {
    let e = error(&format!(
        "{FORCE_WIRE}[outputs]\nsignals = [\"mass.height\"]\n"
    ));
    assert!(e.to_string().contains("outputs.signals[0]"), "{e}");
    let e = SystemModel::new(&definition(&format!(
        "{}{FORCE_WIRE}",
        BASE.replace(
            "params = { mass_kg = 5.0 }",
            "params = { mass_kg = 5.0 }\ninitial = { height = 1.0 }"
        )
    )))
    .err()
    .unwrap();
    assert!(
        matches!(&e, SystemError::UnknownInitialState { index: 1, .. }),
        "{e}"
    );
}
