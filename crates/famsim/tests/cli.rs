//! Integration tests of the `famsim` binary: every example scenario runs as written, shards
//! merge into the unsharded table byte for byte, and bad input exits with status 2, one message
//! naming the file and the field, and nothing written.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{edited_scenario, famsim, json, path, rejects, root, scenarios, scratch, stderr};

#[test]
fn every_example_scenario_runs_and_closes_its_ledger() {
    let dir = scratch("examples");
    let mut ran = Vec::new();
    for entry in std::fs::read_dir(scenarios()).unwrap() {
        let file = entry.unwrap().path();
        let name = file.file_name().unwrap().to_str().unwrap().to_owned();
        if name.starts_with("sweep_") || !(name.ends_with(".toml") || name.ends_with(".json")) {
            continue;
        }
        let out = dir.join(&name);
        let result = famsim(&["run", path(&file), "--out", path(&out)]);
        assert!(result.status.success(), "{name}: {}", stderr(&result));
        for f in [
            "trajectory.csv",
            "summary.json",
            "summary.txt",
            "traces.svg",
        ] {
            assert!(out.join(f).is_file(), "{name}: {f} missing");
        }
        let summary = json(&out.join("summary.json"));
        assert_eq!(summary["outcome"], "completed", "{name}");
        // Energy conservation, independent of the model's own residual bookkeeping: the
        // ledger terms add up to the electrical input within the integrator's tolerance.
        let ledger = summary["ledger_j"].as_object().unwrap();
        let input = ledger["electrical_input"].as_f64().unwrap();
        let out_terms: f64 = ledger
            .iter()
            .filter(|(k, _)| k.as_str() != "electrical_input" && k.as_str() != "residual")
            .map(|(_, v)| v.as_f64().unwrap())
            .sum();
        assert!(input > 0.0, "{name}");
        assert!(
            ((input - out_terms) / input).abs() < 1e-4,
            "{name}: {input} vs {out_terms}"
        );
        let efficiency = summary["metrics"]["efficiency"]["value"].as_f64().unwrap();
        assert!(efficiency > 0.0 && efficiency < 1.0, "{name}: {efficiency}");
        // The trajectory has the promised header and rows.
        let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
        assert!(csv.starts_with("time[s],"), "{name}");
        assert_eq!(
            csv.lines().count() - 1,
            summary["n_samples"].as_u64().unwrap() as usize
        );
        ran.push(name);
    }
    ran.sort();
    assert_eq!(
        ran,
        [
            "climbing_robot.toml",
            "supply_continuous.toml",
            "supply_intermittent.json",
            "tracking_avr_continuous.toml",
        ]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn shards_merge_into_the_unsharded_table_byte_for_byte() {
    let dir = scratch("sweep");
    let spec = scenarios().join("sweep_supply_displacement.toml");
    let whole = dir.join("whole");
    let r = famsim(&["sweep", path(&spec), "--out", path(&whole)]);
    assert!(r.status.success(), "{}", stderr(&r));
    let table = std::fs::read_to_string(whole.join("sweep.csv")).unwrap();
    assert_eq!(table.lines().count(), 1 + 3 * 2);
    assert!(
        table.starts_with("point[-],supply.pump.displacement_m3_per_rev,voltage_v,efficiency[-]")
    );
    // A larger pump at the same voltage draws more electrical energy (it works harder).
    let rows: Vec<Vec<f64>> = table
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    assert!(rows[0][4] < rows[2][4] && rows[2][4] < rows[4][4]);
    for n in [2, 4, 7] {
        let mut shard_dirs = Vec::new();
        // Shards given in reverse order: merge sorts them.
        for k in (1..=n).rev() {
            let shard = dir.join(format!("n{n}-k{k}"));
            let r = famsim(&[
                "sweep",
                path(&spec),
                "--shard",
                &format!("{k}/{n}"),
                "--out",
                path(&shard),
            ]);
            assert!(r.status.success(), "{}", stderr(&r));
            shard_dirs.push(shard);
        }
        let merged = dir.join(format!("merged-{n}"));
        let mut args = vec!["merge", "--out", path(&merged)];
        args.extend(shard_dirs.iter().map(|d| path(d)));
        let r = famsim(&args);
        assert!(r.status.success(), "{}", stderr(&r));
        for f in ["sweep.csv", "sweep.json"] {
            assert_eq!(
                std::fs::read(merged.join(f)).unwrap(),
                std::fs::read(whole.join(f)).unwrap(),
                "{n} shards: {f}"
            );
        }
        // A missing shard (the first: the list is reversed) is refused; nothing is written.
        let incomplete = dir.join(format!("incomplete-{n}"));
        let mut args = vec!["merge", "--out", path(&incomplete)];
        args.extend(shard_dirs[..n - 1].iter().map(|d| path(d)));
        let r = famsim(&args);
        assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
        assert!(
            stderr(&r).contains(&format!("shard 1/{n}")),
            "{}",
            stderr(&r)
        );
        assert!(!incomplete.exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn muscle_reports_threshold_blocked_force_and_free_strain() {
    let dir = scratch("muscle");
    let bladder = dir.join("bladder");
    let params = root().join("data/params/ch3_fam_t3mm.json");
    let r = famsim(&["muscle", path(&params), "--out", path(&bladder)]);
    assert!(r.status.success(), "{}", stderr(&r));
    let report = json(&bladder.join("muscle.json"));
    let threshold = report["threshold_pressure_pa"].as_f64().unwrap();
    // The reconstruction's Ch. III basis: about 176 kPa for the 3 mm bladder.
    assert!((threshold - 176e3).abs() < 5e3, "{threshold}");
    let csv = std::fs::read_to_string(bladder.join("force_strain.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "strain[-],force_200kpa[N],force_400kpa[N],force_600kpa[N]"
    );
    let first: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|c| c.parse().unwrap())
        .collect();
    let last: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|c| c.parse().unwrap())
        .collect();
    for (k, at) in report["pressures"].as_array().unwrap().iter().enumerate() {
        // The curve starts at the blocked force.
        let blocked = at["blocked_force_n"].as_f64().unwrap();
        assert!((first[k + 1] - blocked).abs() <= 1e-9 * blocked.abs());
    }
    // The curve of the highest pressure ends at its free strain, where the force vanishes.
    let top = &report["pressures"][2];
    assert!((last[0] - top["free_strain"].as_f64().unwrap()).abs() < 1e-12);
    assert!(last[3].abs() < 1e-6 * top["blocked_force_n"].as_f64().unwrap());

    let corrected = dir.join("corrected");
    let params = root().join("data/params/table3_fam.json");
    let r = famsim(&[
        "muscle",
        path(&params),
        "--pressure-kpa",
        "689",
        "--out",
        path(&corrected),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(json(&corrected.join("muscle.json"))["threshold_pressure_pa"].is_null());
    assert!(String::from_utf8_lossy(&r.stdout).contains("threshold pressure: none"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_names_the_file_and_field_exits_2_and_writes_nothing() {
    let dir = scratch("bad");
    let out = dir.join("out");
    let o = path(&out);

    let missing = dir.join("missing.toml");
    rejects(
        &["run", path(&missing), "--out", o],
        &out,
        &["missing.toml", "cannot read"],
    );

    let malformed = edited_scenario(&dir, "malformed.toml", |t| {
        t.replace("voltage_v = 8.0", "voltage_v = = 8")
    });
    rejects(
        &["run", path(&malformed), "--out", o],
        &out,
        &["malformed.toml", "malformed TOML", "line"],
    );

    let unknown = edited_scenario(&dir, "unknown.toml", |t| {
        t.replace("voltage_v = 8.0", "voltage_v = 8.0\nvoltage_mv = 8000.0")
    });
    rejects(
        &["run", path(&unknown), "--out", o],
        &out,
        &["unknown.toml", "voltage_mv", "unknown field"],
    );

    let nested = edited_scenario(&dir, "nested.toml", |t| {
        t.replace(
            "flow_m3_per_s = 4.0e-6",
            "flow_m3_per_s = 4.0e-6\nflow_l_per_min = 1.0",
        )
    });
    rejects(
        &["run", path(&nested), "--out", o],
        &out,
        &["nested.toml", "demand.steps[0]", "flow_l_per_min"],
    );

    // Out of range inside an included file: the JSON form with the supply table written out.
    let json_range = dir.join("range.json");
    let mut tree = json(&scenarios().join("supply_intermittent.json"));
    let supply: serde_json::Value =
        json(&root().join("data/params/table3_supply.json"))["params"].clone();
    tree["supply"] = supply;
    tree["supply"]["pump"]["displacement_m3_per_rev"] = serde_json::json!(-1.0e-8);
    tree["motor"]["include"] =
        serde_json::json!(path(&root().join("data/params/table3_motor.json")));
    std::fs::write(&json_range, tree.to_string()).unwrap();
    rejects(
        &["run", path(&json_range), "--out", o],
        &out,
        &[
            "range.json",
            "displacement_m3_per_rev",
            "= -1e-8 is outside the allowed range [",
        ],
    );

    let rtol = edited_scenario(&dir, "rtol.toml", |t| {
        t.replace("rtol = 1e-6", "rtol = 0.5")
    });
    rejects(
        &["run", path(&rtol), "--out", o],
        &out,
        &["rtol.toml", "run.rtol", "[1e-12, 1e-2]"],
    );

    // The old spelling of an enumeration is refused, naming the new one.
    let spelling = edited_scenario(&dir, "spelling.toml", |t| {
        t.replace("operation = \"continuous\"", "operation = \"Continuous\"")
    });
    rejects(
        &["run", path(&spelling), "--out", o],
        &out,
        &["spelling.toml", "operation", "Continuous", "`continuous`"],
    );

    let kind = edited_scenario(&dir, "kind.toml", |t| {
        t.replace("kind = \"supply\"", "kind = \"submarine\"")
    });
    rejects(
        &["run", path(&kind), "--out", o],
        &out,
        &["kind.toml", "submarine", "supply, climbing_robot"],
    );

    edited_scenario(&dir, "base.toml", |t| t);
    let spec = dir.join("spec.toml");
    std::fs::write(
        &spec,
        "scenario = \"base.toml\"\n[[grid]]\npath = \"supply.pump.displacment_m3_per_rev\"\nvalues = [1e-8]\n",
    )
    .unwrap();
    rejects(
        &["sweep", path(&spec), "--out", o],
        &out,
        &[
            "spec.toml",
            "grid[0].path",
            "displacment_m3_per_rev",
            "displacement_m3_per_rev",
        ],
    );
    std::fs::write(
        &spec,
        "scenario = \"base.toml\"\n[[grid]]\npath = \"voltage_v\"\nvalues = [8.0, -3.0]\n",
    )
    .unwrap();
    rejects(
        &["sweep", path(&spec), "--out", o],
        &out,
        &["sweep point 1", "voltage_v"],
    );

    let params = root().join("data/params/table3_fam.json");
    rejects(
        &["muscle", path(&params), "--pressure-kpa", "-5", "--out", o],
        &out,
        &["--pressure-kpa", "-5", "(0, 10000] kPa"],
    );

    // A directory famsim did not write is never replaced.
    let precious = dir.join("precious");
    std::fs::create_dir_all(&precious).unwrap();
    std::fs::write(precious.join("notes.txt"), "keep").unwrap();
    let good = scenarios().join("supply_continuous.toml");
    let r = famsim(&["run", path(&good), "--out", path(&precious)]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert_eq!(
        std::fs::read_to_string(precious.join("notes.txt")).unwrap(),
        "keep"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A reader that went away (`famsim blocks | head`) ends the report quietly: no panic, the
/// command's own exit status. The pipe's read end is closed before famsim starts, so every
/// write to standard output fails with a broken pipe (Rust ignores SIGPIPE, so a `println!`
/// panicked here).
#[test]
fn a_closed_standard_output_is_not_a_panic() {
    for args in [&["blocks"][..], &["blocks", "muscle"], &["kinds"]] {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let result = std::process::Command::new(env!("CARGO_BIN_EXE_famsim"))
            .args(args)
            .stdout(writer)
            .output()
            .unwrap();
        assert!(result.status.success(), "{args:?}: {}", stderr(&result));
        assert!(stderr(&result).is_empty(), "{args:?}: {}", stderr(&result));
    }
}
