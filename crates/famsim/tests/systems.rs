//! The `system` kind and `famsim blocks` through the binary: the supply written as a system
//! file runs from the README's `famsim run` line and writes the built-in kind's numbers, the
//! library lists at least 18 block types with units, and a bad system file exits with status 2
//! naming the file and the wire, and writes nothing.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::Path;

use common::{famsim, json, root, scratch, stderr};

/// The numbers of a trajectory CSV, header dropped.
fn numbers(csv: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(|line| line.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[test]
fn the_supply_system_file_writes_the_builtin_kinds_trajectory() {
    let dir = scratch("supply");
    let (sys, builtin) = (dir.join("system"), dir.join("builtin"));
    let out = famsim(&[
        "run",
        "data/scenarios/systems/supply_continuous.toml",
        "--out",
        sys.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let out = famsim(&[
        "run",
        "data/scenarios/supply_continuous.toml",
        "--out",
        builtin.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let (a, b) = (
        numbers(&sys.join("trajectory.csv")),
        numbers(&builtin.join("trajectory.csv")),
    );
    assert_eq!(a.len(), b.len());
    // The same system integrated the same way: the written numbers agree to 1e-9 relative
    // (the library test finds them identical).
    for (ra, rb) in a.iter().zip(&b) {
        for (x, y) in ra.iter().zip(rb) {
            assert!((x - y).abs() <= 1e-9 * x.abs().max(y.abs()), "{x} vs {y}");
        }
    }
    let summary = std::fs::read_to_string(sys.join("summary.json")).unwrap();
    for term in [
        "energy_in",
        "motor.copper_loss",
        "relief.relief_loss",
        "demand.delivered",
    ] {
        assert!(summary.contains(term), "{term} missing from the ledger");
    }
}

#[test]
fn every_system_example_runs_and_closes_its_ledger() {
    let dir = scratch("examples");
    let examples = root().join("data/scenarios/systems");
    let mut ran = 0;
    for entry in std::fs::read_dir(&examples).unwrap() {
        let file = entry.unwrap().path();
        let out = dir.join(file.file_stem().unwrap());
        let result = famsim(&[
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(
            result.status.success(),
            "{}: {}",
            file.display(),
            stderr(&result)
        );
        let summary = json(&out.join("summary.json"));
        let text = summary.to_string();
        assert!(
            text.contains("ledger_relative_residual") && text.contains("energy_in"),
            "{text}"
        );
        assert!(out.join("traces.svg").exists());
        ran += 1;
    }
    assert!(ran >= 2, "{ran} examples");
}

#[test]
fn blocks_lists_the_library_and_describes_a_type() {
    let out = famsim(&["blocks"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    let first = text.lines().next().unwrap();
    let n: usize = first
        .trim_start_matches("block types (")
        .trim_end_matches("):")
        .parse()
        .unwrap();
    assert!(n >= 18, "{first}");
    assert!(
        text.contains("muscle") && text.contains("gauge_pressure [Pa]"),
        "{text}"
    );
    let out = famsim(&["blocks", "revolute_joint"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for needle in [
        "angular_speed",
        "[rad/s]",
        "torque",
        "[N*m]",
        "damping_loss",
        "inertia_kg_m2",
    ] {
        assert!(text.contains(needle), "{needle} missing:\n{text}");
    }
    let out = famsim(&["blocks", "flux_capacitor"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("not a block type"));
}

#[test]
fn kinds_lists_the_system_kind() {
    let out = famsim(&["kinds"]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("system"));
}

#[test]
fn a_bad_system_file_exits_2_naming_the_file_and_the_wire_and_writes_nothing() {
    let dir = scratch("bad");
    let text =
        std::fs::read_to_string(root().join("data/scenarios/systems/supply_continuous.toml"))
            .unwrap()
            .replace(
                "../../params/",
                &format!("{}/data/params/", root().display()),
            )
            .replace("to = \"pump.pressure_rise\"", "to = \"pump.shaft_torque\"");
    let file = dir.join("bad_system.toml");
    std::fs::write(&file, text).unwrap();
    let out_dir = dir.join("out");
    let out = famsim(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    for needle in [
        "bad_system.toml",
        "wire 2",
        "pump.shaft_torque",
        "is an output",
    ] {
        assert!(err.contains(needle), "{needle} missing: {err}");
    }
    assert!(!out_dir.exists(), "nothing is written");
}

/// The `params` of a parameter file in data/params/.
fn param_file(name: &str) -> serde_json::Value {
    json(&root().join("data/params").join(name))["params"].clone()
}

#[test]
fn the_ch4_system_file_writes_the_builtin_kinds_cycle_efficiency() {
    use coupled_sim::tracking::metrics::cycle_metrics;
    use coupled_sim::tracking::{Actuator, PumpOperation, TrackingCase};
    let dir = scratch("ch4");
    let out = dir.join("out");
    let result = famsim(&[
        "run",
        "data/scenarios/systems/tracking_semu_continuous.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(result.status.success(), "{}", stderr(&result));
    let summary = json(&out.join("summary.json"));
    let written = summary["metrics"]["cycle_efficiency"]["value"]
        .as_f64()
        .expect("defined at periodic steady state");
    // The built-in kind's measurement of the same case (data/params/ch4_tracking.json).
    let case: TrackingCase = serde_json::from_value(param_file("ch4_tracking.json")).unwrap();
    let params = case
        .params(
            &serde_json::from_value(param_file("table3_motor.json")).unwrap(),
            &serde_json::from_value(param_file("ch4_supply.json")).unwrap(),
            &serde_json::from_value(param_file("ch4_avr_bundle.json")).unwrap(),
            Actuator::Semu,
            PumpOperation::Continuous,
            case.nominal_load_ratio,
        )
        .unwrap();
    let builtin = cycle_metrics(&params, &case.cycles, &case.criterion)
        .unwrap()
        .efficiency
        .defined()
        .unwrap();
    // The criterion, 1e-6 relative; the summary prints 17 significant digits.
    assert!(
        (written - builtin).abs() <= 1e-6 * builtin,
        "written {written}, built-in {builtin}"
    );
}

#[test]
fn a_built_in_scenario_written_as_a_system_file_runs_the_same_numbers() {
    let dir = scratch("export");
    // The kind's columns compared, and how many places earlier the system file has them.
    for (scenario, columns, shift) in [
        // The supply records every column of the kind, in its order.
        ("supply_continuous", 1..10, 0),
        // The robot's first column is the body height (not a port); its next five follow.
        ("climbing_robot", 2..7, 1),
    ] {
        let file = dir.join(format!("{scenario}.toml"));
        let out = famsim(&[
            "system",
            &format!("data/scenarios/{scenario}.toml"),
            "--out",
            file.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
        let text = std::fs::read_to_string(&file).unwrap();
        assert!(text.contains("kind = \"system\""), "{text}");
        let (sys, builtin) = (dir.join(format!("{scenario}-sys")), dir.join(scenario));
        for (f, o) in [
            (file.to_str().unwrap().to_owned(), &sys),
            (format!("data/scenarios/{scenario}.toml"), &builtin),
        ] {
            let out = famsim(&["run", &f, "--out", o.to_str().unwrap()]);
            assert!(out.status.success(), "{}", stderr(&out));
        }
        let (a, b) = (
            numbers(&builtin.join("trajectory.csv")),
            numbers(&sys.join("trajectory.csv")),
        );
        assert_eq!(a.len(), b.len(), "{scenario}: the same samples");
        for (ra, rb) in a.iter().zip(&b) {
            assert_eq!(ra[0], rb[0]);
            for c in columns.clone() {
                // The same system integrated the same way: the same numbers as written.
                assert_eq!(
                    ra[c],
                    rb[c - shift],
                    "{scenario}: column {c} at t = {}",
                    ra[0]
                );
            }
        }
    }
    // Nothing is overwritten, and the extension says the format.
    let existing = dir.join("supply_continuous.toml");
    let before = std::fs::read(&existing).unwrap();
    for target in [existing.clone(), dir.join("supply.yaml")] {
        let out = famsim(&[
            "system",
            "data/scenarios/supply_continuous.toml",
            "--out",
            target.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(2));
        assert!(!dir.join("supply.yaml").exists());
    }
    assert_eq!(std::fs::read(&existing).unwrap(), before);
    // A folder that does not exist yet is made, as for every --out.
    let nested = dir.join("new/folder/supply.toml");
    let out = famsim(&[
        "system",
        "data/scenarios/supply_continuous.toml",
        "--out",
        nested.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        std::fs::read_to_string(&nested)
            .unwrap()
            .contains("kind = \"system\"")
    );
}
