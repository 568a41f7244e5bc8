//! Bad input is refused cleanly (issue 19, items 2-7): non-finite numbers and repeated keys,
//! files that are not regular or too large, include tricks, sweeps over whole-number fields,
//! shard arithmetic, hand-edited shards, messages that name the full path and the file that
//! holds the value, readably, and the documented exit codes.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::Path;

use common::{edited_scenario, famsim, path, rejects, root, scenarios, scratch, stderr};

#[test]
fn non_finite_numbers_are_refused_in_optional_and_required_fields() {
    let dir = scratch("nonfinite");
    let out = dir.join("out");
    let o = path(&out);
    for (value, field) in [
        ("nan", "initial_gauge_pressure_pa = 689000.0"),
        ("-inf", "initial_gauge_pressure_pa = 689000.0"),
        ("inf", "voltage_v = 8.0"),
        ("nan", "t_end_s = 2.0"),
    ] {
        let key = field.split(' ').next().unwrap();
        let file = edited_scenario(&dir, "nonfinite.toml", |t| {
            t.replace(field, &format!("{key} = {value}"))
        });
        rejects(
            &["run", path(&file), "--out", o],
            &out,
            &["nonfinite.toml", &format!("{key}`"), "not a finite number"],
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn repeated_json_keys_are_refused() {
    let dir = scratch("dupkey");
    let out = dir.join("out");
    let text = std::fs::read_to_string(scenarios().join("supply_intermittent.json")).unwrap();
    let params = root().join("data/params");
    let text = text
        .replace("\"../params/", &format!("\"{}/", path(&params)))
        .replacen("{", "{\"voltage_v\": 1e6,", 1);
    let file = dir.join("dup.json");
    std::fs::write(&file, text).unwrap();
    rejects(
        &["run", path(&file), "--out", path(&out)],
        &out,
        &["dup.json", "duplicate key `voltage_v`"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn only_regular_files_of_bounded_size_are_read() {
    let dir = scratch("special");
    let out = dir.join("out");
    let o = path(&out);
    let fifo = dir.join("fifo.json");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success());
    let mut specials = vec!["/dev/zero".to_owned(), "/dev/urandom".to_owned()];
    if made {
        specials.push(path(&fifo).to_owned());
    } else {
        println!("skipped the FIFO case: `mkfifo` is not available");
    }
    for special in &specials {
        let file = edited_scenario(&dir, "special.toml", |t| {
            t.replace(
                "motor = { include = ",
                &format!("motor = {{ include = \"{special}\" }}\nunused = {{ include = "),
            )
        });
        rejects(
            &["run", path(&file), "--out", o],
            &out,
            &[special, "not a regular file"],
        );
        // As the scenario itself, too.
        rejects(&["run", special, "--out", o], &out, &["not a regular file"]);
    }
    let big = dir.join("big.toml");
    std::fs::write(&big, format!("# {}\n", "x".repeat(5 << 20))).unwrap();
    rejects(
        &["run", path(&big), "--out", o],
        &out,
        &["big.toml", "more than the allowed 4194304 bytes"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn include_cycles_and_exponential_includes_are_refused_by_name() {
    let dir = scratch("includes");
    let out = dir.join("out");
    let o = path(&out);
    std::fs::create_dir(dir.join("p")).unwrap();
    // A cycle through a relative include: p/a.json includes b.json beside it.
    std::fs::write(
        dir.join("p/a.json"),
        r#"{"params": {"x": {"include": "b.json"}}}"#,
    )
    .unwrap();
    std::fs::write(
        dir.join("p/b.json"),
        r#"{"params": {"y": {"include": "a.json"}}}"#,
    )
    .unwrap();
    let file = edited_scenario(&dir, "cycle.toml", |t| {
        t.replace(
            "voltage_v = 8.0",
            "voltage_v = 8.0\nextra = { include = \"p/a.json\" }",
        )
    });
    rejects(
        &["run", path(&file), "--out", o],
        &out,
        &["include cycle", "a.json -> ", "b.json -> ", "a.json"],
    );
    // Seven small files that each include the next ten times (10^7 includes).
    for i in 0..7 {
        let body: String = (0..10)
            .map(|k| format!("\"k{k}\": {{\"include\": \"f{}.json\"}}", i + 1))
            .collect::<Vec<_>>()
            .join(", ");
        std::fs::write(
            dir.join(format!("f{i}.json")),
            format!("{{\"params\": {{{body}}}}}"),
        )
        .unwrap();
    }
    std::fs::write(dir.join("f7.json"), r#"{"params": {"z": 1.0}}"#).unwrap();
    let file = edited_scenario(&dir, "bomb.toml", |t| {
        t.replace(
            "voltage_v = 8.0",
            "voltage_v = 8.0\nextra = { include = \"f0.json\" }",
        )
    });
    rejects(
        &["run", path(&file), "--out", o],
        &out,
        &["more than the allowed 1000 includes"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn messages_name_the_full_path_and_the_included_file_readably() {
    let dir = scratch("messages");
    let out = dir.join("out");
    let o = path(&out);
    // An out-of-range value inside an included parameter file.
    let supply = root().join("data/params/table3_supply.json");
    let text = std::fs::read_to_string(&supply).unwrap();
    let mut tree: serde_json::Value = serde_json::from_str(&text).unwrap();
    tree["params"]["fluid"]["density_kg_per_m3"] = serde_json::json!(-870.5);
    std::fs::write(dir.join("my_supply.json"), tree.to_string()).unwrap();
    let file = edited_scenario(&dir, "density.toml", |t| {
        let at = t.find("supply = { include = ").unwrap();
        let end = at + t[at..].find('\n').unwrap();
        format!(
            "{}supply = {{ include = \"my_supply.json\" }}{}",
            &t[..at],
            &t[end..]
        )
    });
    rejects(
        &["run", path(&file), "--out", o],
        &out,
        &[
            "my_supply.json: field `supply.fluid.density_kg_per_m3` = -870.5",
            "allowed range",
        ],
    );
    // A model that names a nested parameter by its dotted path (the robot's inlet follows
    // fam.geometry.initial_braid_radius_m) is located too: the included file is named, not the
    // scenario (which was named before).
    let fam = root().join("data/params/table3_fam.json");
    let mut tree: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&fam).unwrap()).unwrap();
    tree["params"]["geometry"]["initial_braid_radius_m"] = serde_json::json!(-1.0);
    std::fs::write(dir.join("my_fam.json"), tree.to_string()).unwrap();
    let robot = std::fs::read_to_string(scenarios().join("climbing_robot.toml"))
        .unwrap()
        .replace("\"../params/table3_fam.json\"", "\"my_fam.json\"")
        .replace(
            "\"../params/",
            &format!("\"{}/", path(&root().join("data/params"))),
        );
    let file = dir.join("robot.toml");
    std::fs::write(&file, robot).unwrap();
    rejects(
        &["run", path(&file), "--out", o],
        &out,
        &["my_fam.json: field `fam.geometry.initial_braid_radius_m` = -1"],
    );
    // A number far out of range prints as 1e300, not as 301 digits.
    let file = edited_scenario(&dir, "long.toml", |t| {
        t.replace("t_end_s = 2.0", "t_end_s = 1e300")
    });
    let r = famsim(&["run", path(&file), "--out", o]);
    let message = stderr(&r);
    assert_eq!(r.status.code(), Some(2), "{message}");
    assert!(
        message.contains("1e300") && !message.contains("00000000"),
        "{message}"
    );
    // A key of a million characters gives a message of a few hundred.
    let key = "k".repeat(1_000_000);
    let file = edited_scenario(&dir, "key.toml", |t| {
        t.replace("voltage_v = 8.0", &format!("voltage_v = 8.0\n{key} = 1.0"))
    });
    let r = famsim(&["run", path(&file), "--out", o]);
    let message = stderr(&r);
    assert_eq!(r.status.code(), Some(2));
    assert!(message.len() < 3000, "{} characters", message.len());
    assert!(
        message.contains("unknown field") && message.contains("more characters"),
        "{message}"
    );
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_parameter_file_whose_params_is_not_a_table_is_refused() {
    let dir = scratch("params-array");
    let out = dir.join("out");
    let file = dir.join("fam.json");
    std::fs::write(&file, r#"{"source": "s", "params": [1, 2]}"#).unwrap();
    rejects(
        &["muscle", path(&file), "--out", path(&out)],
        &out,
        &["fam.json", "field `params`", "not an array"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Writes a sweep spec over the robot example (includes made absolute) into `dir`.
fn robot_spec(dir: &Path, grid: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(scenarios().join("climbing_robot.toml")).unwrap();
    let params = root().join("data/params");
    let text = text.replace("\"../params/", &format!("\"{}/", path(&params)));
    std::fs::write(dir.join("robot.toml"), text).unwrap();
    let spec = dir.join("spec.toml");
    std::fs::write(&spec, format!("scenario = \"robot.toml\"\n{grid}")).unwrap();
    spec
}

#[test]
fn whole_number_fields_are_swept_as_integers_and_refuse_fractions() {
    let dir = scratch("int-sweep");
    let out = dir.join("out");
    let spec = robot_spec(
        &dir,
        "[[grid]]\npath = \"setup.gait.steps\"\nvalues = [1]\n",
    );
    let r = famsim(&["sweep", path(&spec), "--out", path(&out)]);
    assert!(r.status.success(), "{}", stderr(&r));
    let table = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert!(table.starts_with("point[-],setup.gait.steps,"), "{table}");
    assert!(
        table.lines().nth(1).unwrap().starts_with("0e0,1e0,"),
        "{table}"
    );
    let out2 = dir.join("out2");
    let spec = robot_spec(
        &dir,
        "[[grid]]\npath = \"setup.body.active_legs\"\nvalues = [2, 2.5]\n",
    );
    rejects(
        &["sweep", path(&spec), "--out", path(&out2)],
        &out2,
        &[
            "spec.toml",
            "grid[0]",
            "setup.body.active_legs",
            "whole number",
            "2.5",
        ],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn huge_or_inverted_shards_are_refused() {
    let dir = scratch("shards");
    let out = dir.join("out");
    let spec = scenarios().join("sweep_supply_displacement.toml");
    for shard in [
        "18446744073709551615/18446744073709551615",
        "99999999999999999999/3",
        "4/3",
        "0/3",
        "1/0",
        "3",
    ] {
        let r = famsim(&["sweep", path(&spec), "--shard", shard, "--out", path(&out)]);
        assert_eq!(r.status.code(), Some(2), "{shard}: {}", stderr(&r));
        assert!(stderr(&r).contains("K/N"), "{}", stderr(&r));
        assert!(!out.exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// An edit of a shard folder.
type Edit = Box<dyn Fn(&Path)>;

/// Edits `file` (JSON) with `edit`.
fn edit_json(file: &Path, edit: impl Fn(&mut serde_json::Value)) {
    let mut tree: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(file).unwrap()).unwrap();
    edit(&mut tree);
    std::fs::write(file, tree.to_string()).unwrap();
}

#[test]
fn merge_refuses_shards_that_contradict_their_metadata() {
    let dir = scratch("merge");
    let spec = scenarios().join("sweep_supply_displacement.toml");
    let shard = |k: usize, n: usize| {
        let d = dir.join(format!("s{k}of{n}"));
        let r = famsim(&[
            "sweep",
            path(&spec),
            "--shard",
            &format!("{k}/{n}"),
            "--out",
            path(&d),
        ]);
        assert!(r.status.success(), "{}", stderr(&r));
        d
    };
    let (a, b) = (shard(1, 2), shard(2, 2));
    let out = dir.join("merged");
    let copy = |from: &Path, name: &str| {
        let to = dir.join(name);
        std::fs::create_dir_all(&to).unwrap();
        for f in ["sweep.csv", "sweep.json"] {
            std::fs::copy(from.join(f), to.join(f)).unwrap();
        }
        to
    };
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "n0",
            Box::new(|d: &Path| edit_json(&d.join("sweep.json"), |m| m["shard"]["n"] = 0.into())),
            "K/N",
        ),
        (
            "npoints",
            Box::new(|d: &Path| edit_json(&d.join("sweep.json"), |m| m["n_points"] = 4.into())),
            "n_points",
        ),
        (
            "overlap",
            Box::new(|d: &Path| {
                edit_json(&d.join("sweep.json"), |m| {
                    m["points"] = serde_json::json!([2, 6])
                })
            }),
            "slice",
        ),
        (
            "whole",
            Box::new(|d: &Path| {
                edit_json(&d.join("sweep.json"), |m| {
                    m["shard"] = serde_json::Value::Null
                })
            }),
            "whole sweep",
        ),
        (
            "row",
            Box::new(|d: &Path| {
                let csv = std::fs::read_to_string(d.join("sweep.csv")).unwrap();
                let edited: Vec<String> = csv
                    .lines()
                    .enumerate()
                    .map(|(i, l)| {
                        let mut cells: Vec<&str> = l.split(',').collect();
                        if i == 2 {
                            cells[1] = "9e9";
                        }
                        cells.join(",")
                    })
                    .collect();
                std::fs::write(d.join("sweep.csv"), edited.join("\n") + "\n").unwrap();
            }),
            "does not hold that point",
        ),
        (
            "nan",
            Box::new(|d: &Path| {
                let csv = std::fs::read_to_string(d.join("sweep.csv")).unwrap();
                let last = csv.trim_end().rsplit_once(',').unwrap().0.to_owned();
                std::fs::write(d.join("sweep.csv"), format!("{last},NaN\n")).unwrap();
            }),
            "does not hold that point",
        ),
        (
            // Cut inside the last number, which still reads as a (wrong) number.
            "cut",
            Box::new(|d: &Path| {
                let csv = std::fs::read_to_string(d.join("sweep.csv")).unwrap();
                std::fs::write(d.join("sweep.csv"), &csv[..csv.len() - 5]).unwrap();
            }),
            // Shard 2/2 of the 3 x 2 grid: a header and three rows.
            "line 4 has no line end: the table was cut short",
        ),
        (
            "spec",
            Box::new(|d: &Path| {
                edit_json(&d.join("sweep.json"), |m| m["spec"] = "other.toml".into())
            }),
            "same sweep",
        ),
    ];
    for (name, edit, needle) in cases {
        let edited = copy(&b, name);
        edit(&edited);
        rejects(
            &["merge", "--out", path(&out), path(&a), path(&edited)],
            &out,
            &[needle],
        );
    }
    // A shard given twice.
    rejects(
        &["merge", "--out", path(&out), path(&a), path(&a)],
        &out,
        &["given 2 times"],
    );
    let r = famsim(&["merge", "--out", path(&out), path(&a), path(&b)]);
    assert!(r.status.success(), "{}", stderr(&r));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn valid_input_the_model_cannot_run_exits_3_or_is_refused_as_input() {
    let dir = scratch("cannot-run");
    let out = dir.join("out");
    let file = edited_scenario(&dir, "tiny.toml", |t| {
        t.replace("t_end_s = 2.0", "t_end_s = 1e-300")
    });
    let r = famsim(&["run", path(&file), "--out", path(&out)]);
    let message = stderr(&r);
    // Exit 1 is for I/O failures only; a model failure on input is 3 (or 2 where a
    // validator refuses the value first).
    assert!(
        matches!(r.status.code(), Some(2 | 3)),
        "{:?}: {message}",
        r.status
    );
    assert_eq!(message.trim().lines().count(), 1, "{message}");
    assert!(message.len() < 2200, "{message}");
    if r.status.code() == Some(3) {
        assert!(
            message.contains("the model cannot run this input"),
            "{message}"
        );
    }
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
