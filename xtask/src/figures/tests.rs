//! Tests of the figure pipeline: the real registry in quick mode, and synthetic figures for
//! the registry checker, the output contract, `--only` and `--check`.

use super::schematics;
use super::*;
use sim_core::Signal;

fn options(root: &Path, only: &[&str], quick: bool, check: bool) -> Options {
    Cli {
        only: only.iter().map(|s| (*s).to_owned()).collect(),
        quick,
        check,
    }
    .into_options(root, &root.join("target"))
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap()
}

fn noop(_: &mut FigureCtx) -> Result<(), XtaskError> {
    Ok(())
}

/// A synthetic figure: a sine sweep, an input, a value, a note and stats.
fn sine(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    #[derive(serde::Serialize)]
    struct Settings {
        n_points: usize,
        amplitude_m: f64,
    }
    let n_points = ctx.resolution(5, 41);
    ctx.input(
        "settings",
        &Settings {
            n_points,
            amplitude_m: 0.1,
        },
    )?;
    let rows: Vec<[f64; 3]> = (0..n_points)
        .map(|i| {
            let t = i as f64 / (n_points - 1) as f64;
            [t, 0.1 * (6.0 * t).sin(), 0.1 * (6.0 * t).cos()]
        })
        .collect();
    ctx.table(
        "motion",
        &[
            Signal::new("time", "s"),
            Signal::new("position", "m"),
            Signal::new("velocity", "m"),
        ],
        &rows,
    )?;
    ctx.table(
        "single",
        &[Signal::new("x", "-"), Signal::new("y", "N")],
        &[vec![1.0, 2.0]],
    )?;
    ctx.value("peak_position", "m", 0.1)?;
    ctx.stats("solver", &serde_json::json!({ "n_steps": n_points * 3 }))?;
    ctx.note("synthetic");
    Ok(())
}

/// Like [`sine`] but with a renamed column: `--check` must notice.
fn sine_renamed(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let rows = vec![vec![0.0, 1.0, 2.0]];
    ctx.input(
        "settings",
        &serde_json::json!({ "amplitude_m": 0.1, "n_points": 41 }),
    )?;
    ctx.table(
        "motion",
        &[
            Signal::new("time", "s"),
            Signal::new("pos", "m"),
            Signal::new("velocity", "m"),
        ],
        &rows,
    )?;
    ctx.table(
        "single",
        &[Signal::new("x", "-"), Signal::new("y", "N")],
        &[vec![1.0, 2.0]],
    )?;
    ctx.value("peak_position", "m", 0.1)?;
    ctx.stats("solver", &serde_json::json!({ "n_steps": 3 }))?;
    Ok(())
}

fn line(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let n = ctx.resolution(3, 10);
    let rows: Vec<Vec<f64>> = (0..n).map(|i| vec![i as f64, 2.0 * i as f64]).collect();
    ctx.table(
        "line",
        &[Signal::new("x", "m"), Signal::new("y", "N")],
        &rows,
    )
}

/// A map with an undefined efficiency (NaN beside its status code 1, no periodic steady
/// state).
fn efficiency_map(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    ctx.table(
        "map",
        &[
            Signal::new("frequency", "Hz"),
            Signal::new("efficiency", "-"),
            Signal::new("efficiency_status", "-"),
        ],
        &[[0.1, 0.25, 0.0], [0.8, f64::NAN, 1.0]],
    )
}

fn non_finite(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    ctx.table(
        "bad",
        &[Signal::new("x", "-"), Signal::new("y", "-")],
        &[[0.0, f64::NAN]],
    )
}

const SYNTHETIC: &[Figure] = &[
    Figure {
        id: "fig04",
        caption: "Sine",
        run: sine,
    },
    Figure {
        id: "fig12",
        caption: "Line",
        run: line,
    },
];

/// Every registered figure runs in quick mode, and its output has the structure of the
/// committed data (`cargo xtask figures --quick --check`: tables, columns, inputs, drawings and
/// the gallery's entries; quick numbers are not compared). CI relies on this test for that
/// check rather than running the xtask binary again.
#[test]
fn all_registered_figures_run_in_quick_mode_and_match_the_committed_structure() {
    validate_registry(ALL).unwrap();
    let root = test_dir("all-quick");
    let opts = Options {
        only: Vec::new(),
        quick: true,
        check: true,
        data_dir: crate::workspace_root().join("data").join("figures"),
        quick_dir: root.join("figures-quick"),
        check_dir: root.join("figures-check"),
    };
    main(ALL, &opts).unwrap();
    let manifest = manifest::read_manifest(&root.join("figures-check/manifest.json")).unwrap();
    // The manifest sorts by id; the registry is in dissertation order, examples last.
    let ids: std::collections::BTreeSet<&str> =
        manifest.figures.keys().map(String::as_str).collect();
    let registered: std::collections::BTreeSet<&str> = ALL.iter().map(|f| f.id).collect();
    assert_eq!(ids, registered);
    for entry in manifest.figures.values() {
        assert!(!entry.tables.is_empty() || !entry.listings.is_empty());
        assert_eq!(entry.resolution, manifest::Resolution::Quick);
    }
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn registry_checker_accepts_ordered_unique_ids() {
    validate_registry(SYNTHETIC).unwrap();
    validate_registry(&[]).unwrap();
}

/// An example beyond the dissertation (`exNN`) sorts after every figure, and may not come
/// before one.
#[test]
fn examples_come_after_the_figures() {
    assert_eq!(check_id("ex01").unwrap(), EXAMPLES_FROM + 1);
    assert!(check_id("ex01").unwrap() > check_id(&format!("fig{LAST_FIGURE}")).unwrap());
    assert!(check_id("ex1").is_err() && check_id("ex00").is_err());
    let figure = |id| Figure {
        id,
        caption: "a",
        run: noop,
    };
    validate_registry(&[figure("fig52"), figure("ex01"), figure("ex02")]).unwrap();
    assert!(validate_registry(&[figure("ex01"), figure("fig52")]).is_err());
}

#[test]
fn registry_checker_rejects_bad_ids() {
    let bad = [
        Figure {
            id: "fig12",
            caption: "a",
            run: noop,
        },
        Figure {
            id: "fig12",
            caption: "b",
            run: noop,
        },
        Figure {
            id: "fig08",
            caption: "c",
            run: noop,
        },
        Figure {
            id: "fig8",
            caption: "d",
            run: noop,
        },
        Figure {
            id: "figure-3-1",
            caption: "e",
            run: noop,
        },
        Figure {
            id: "fig00",
            caption: "f",
            run: noop,
        },
        Figure {
            id: "fig53",
            caption: "g",
            run: noop,
        },
        Figure {
            id: "fig50",
            caption: " ",
            run: noop,
        },
    ];
    let Err(XtaskError::Registry(problems)) = validate_registry(&bad) else {
        panic!("registry accepted");
    };
    let expected = [
        "fig12: registered twice",
        "fig08: listed after fig12",
        "fig8: ids are `figNN`",
        "figure-3-1: ids are",
        "fig00: figure number 0",
        "fig53: figure number 53",
        "fig50: empty caption",
    ];
    assert_eq!(problems.len(), expected.len(), "{problems:?}");
    for (problem, start) in problems.iter().zip(expected) {
        assert!(
            problem.starts_with(start),
            "{problem} should start with {start}"
        );
    }
}

#[test]
fn cli_parsing() {
    use clap::error::ErrorKind;
    let parse = |line: &str| crate::parse_flags::<Cli>(&format!("figures {line}"));
    assert_eq!(
        parse("--only fig08 --quick --only=fig12 --check --only ex01"),
        Ok(Cli {
            only: vec!["fig08".into(), "fig12".into(), "ex01".into()],
            quick: true,
            check: true
        })
    );
    // The default: every figure, full resolution, into data/figures/.
    assert_eq!(
        parse(""),
        Ok(Cli {
            only: Vec::new(),
            quick: false,
            check: false
        })
    );
    assert_eq!(parse("--only"), Err(ErrorKind::InvalidValue));
    assert_eq!(parse("--only fig8"), Err(ErrorKind::ValueValidation));
    assert_eq!(parse("--only fig53"), Err(ErrorKind::ValueValidation));
    assert_eq!(parse("--fast"), Err(ErrorKind::UnknownArgument));
    assert_eq!(parse("--quick fig08"), Err(ErrorKind::UnknownArgument));
}

#[test]
fn an_unregistered_only_id_is_a_usage_error() {
    let root = test_dir("unregistered");
    let opts = options(&root, &["fig09"], true, false);
    assert!(matches!(main(SYNTHETIC, &opts), Err(XtaskError::Usage(m)) if m.contains("fig09")));
}

#[test]
fn full_run_writes_the_output_contract_deterministically() {
    let root = test_dir("contract");
    let opts = options(&root, &[], false, false);
    main(SYNTHETIC, &opts).unwrap();
    let data = root.join("data/figures");
    let csv = read(&data.join("fig04/single.csv"));
    assert_eq!(csv, "x[-],y[N]\n1e0,2e0\n");
    let motion = read(&data.join("fig04/motion.csv"));
    assert!(
        motion.starts_with("time[s],position[m],velocity[m]\n0e0,0e0,1e-1\n"),
        "{motion}"
    );
    assert_eq!(motion.lines().count(), 42);
    let svg = read(&data.join("fig04/motion.svg"));
    assert!(svg.starts_with("<svg") && svg.contains("time [s]") && svg.contains("position"));
    let manifest_text = read(&data.join("manifest.json"));
    assert!(manifest_text.ends_with("}\n"));
    assert!(
        !manifest_text.contains(root.to_string_lossy().as_ref()),
        "absolute path in manifest"
    );
    let manifest = manifest::read_manifest(&data.join("manifest.json")).unwrap();
    let entry = &manifest.figures["fig04"];
    assert_eq!(entry.caption, "Sine");
    assert_eq!(entry.resolution, manifest::Resolution::Full);
    assert_eq!(entry.tables["motion"].n_rows, 41);
    assert_eq!(entry.tables["motion"].file, "fig04/motion.csv");
    assert_eq!(entry.tables["motion"].columns[1].header(), "position[m]");
    assert_eq!(entry.inputs["settings"]["n_points"], 41);
    assert_eq!(entry.values["peak_position"].unit, "m");
    assert_eq!(entry.notes, vec!["synthetic".to_owned()]);

    // Same bytes on a second run.
    let svg_before = read(&data.join("fig12/line.svg"));
    main(SYNTHETIC, &opts).unwrap();
    assert_eq!(read(&data.join("manifest.json")), manifest_text);
    assert_eq!(read(&data.join("fig04/motion.csv")), motion);
    assert_eq!(read(&data.join("fig12/line.svg")), svg_before);
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn only_updates_only_its_entries_and_full_runs_drop_stale_figures() {
    let root = test_dir("only");
    let data = root.join("data/figures");
    main(SYNTHETIC, &options(&root, &[], false, false)).unwrap();
    // fig12 is re-registered with a different function; --only fig04 must leave it alone.
    let changed = [
        Figure {
            id: "fig04",
            caption: "Sine v2",
            run: sine,
        },
        Figure {
            id: "fig12",
            caption: "Line",
            run: sine,
        },
    ];
    main(&changed, &options(&root, &["fig04"], false, false)).unwrap();
    let manifest = manifest::read_manifest(&data.join("manifest.json")).unwrap();
    assert_eq!(manifest.figures["fig04"].caption, "Sine v2");
    assert!(manifest.figures["fig12"].tables.contains_key("line"));
    assert!(data.join("fig12/line.csv").exists());

    // A full run with fig12 unregistered removes its entry and directory.
    main(&changed[..1], &options(&root, &[], false, false)).unwrap();
    let manifest = manifest::read_manifest(&data.join("manifest.json")).unwrap();
    assert_eq!(manifest.figures.keys().collect::<Vec<_>>(), vec!["fig04"]);
    assert!(!data.join("fig12").exists());

    let err = main(SYNTHETIC, &options(&root, &["fig05"], false, false)).unwrap_err();
    assert!(err.to_string().contains("fig05"));
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn quick_output_never_touches_the_committed_data() {
    let root = test_dir("quick");
    main(SYNTHETIC, &options(&root, &[], true, false)).unwrap();
    assert!(!root.join("data").exists());
    let quick = root.join("target/figures-quick");
    assert_eq!(read(&quick.join("fig12/line.csv")).lines().count(), 4);
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn check_passes_on_unchanged_data_in_both_resolutions() {
    let root = test_dir("check-ok");
    main(SYNTHETIC, &options(&root, &[], false, false)).unwrap();
    main(SYNTHETIC, &options(&root, &[], false, true)).unwrap();
    main(SYNTHETIC, &options(&root, &[], true, true)).unwrap();
    main(SYNTHETIC, &options(&root, &["fig12"], true, true)).unwrap();
    // A number within rtol of the committed one still passes the full check.
    let path = root.join("data/figures/fig12/line.csv");
    let csv = read(&path).replace("\n9e0,", "\n9.000000000001e0,");
    std::fs::write(&path, csv).unwrap();
    main(SYNTHETIC, &options(&root, &[], false, true)).unwrap();
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn full_check_finds_changed_numbers() {
    let root = test_dir("check-numbers");
    main(SYNTHETIC, &options(&root, &[], false, false)).unwrap();
    let path = root.join("data/figures/fig12/line.csv");
    let csv = read(&path).replace("\n3e0,6e0\n", "\n3e0,6.00001e0\n");
    std::fs::write(&path, csv).unwrap();
    let Err(XtaskError::Check(diffs)) = main(SYNTHETIC, &options(&root, &[], false, true)) else {
        panic!("check passed");
    };
    assert_eq!(diffs.len(), 1, "{diffs:?}");
    assert!(
        diffs[0].starts_with("fig12: fig12/line.csv row 3 column `y[N]`"),
        "{diffs:?}"
    );
    // Quick check compares structure only, so it still passes.
    main(SYNTHETIC, &options(&root, &[], true, true)).unwrap();
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn quick_check_finds_structural_changes() {
    let root = test_dir("check-structure");
    main(SYNTHETIC, &options(&root, &[], false, false)).unwrap();
    let renamed = [
        Figure {
            id: "fig04",
            caption: "Sine",
            run: sine_renamed,
        },
        Figure {
            id: "fig12",
            caption: "Line",
            run: line,
        },
        Figure {
            id: "fig20",
            caption: "New",
            run: line,
        },
    ];
    let Err(XtaskError::Check(diffs)) = main(&renamed, &options(&root, &[], true, true)) else {
        panic!("check passed");
    };
    assert_eq!(diffs.len(), 2, "{diffs:?}");
    assert!(
        diffs[0].starts_with("fig04: table `motion` columns"),
        "{diffs:?}"
    );
    assert!(
        diffs[1].starts_with("fig20: not in data/figures/manifest.json"),
        "{diffs:?}"
    );

    // Unregistered committed figures are reported by a check of all figures.
    let Err(XtaskError::Check(diffs)) = main(&SYNTHETIC[..1], &options(&root, &[], true, true))
    else {
        panic!("check passed");
    };
    assert!(diffs[0].starts_with("fig12: in data/figures/manifest.json but not registered"));

    // A committed CSV that disagrees with the committed manifest is reported.
    std::fs::write(
        root.join("data/figures/fig12/line.csv"),
        "x[m],y[N]\n0e0,0e0\n",
    )
    .unwrap();
    std::fs::write(root.join("data/figures/fig12/extra.csv"), "x[m]\n").unwrap();
    let Err(XtaskError::Check(diffs)) = main(SYNTHETIC, &options(&root, &[], true, true)) else {
        panic!("check passed");
    };
    assert_eq!(diffs.len(), 2, "{diffs:?}");
    assert!(
        diffs[0].contains("has 1 rows, manifest says 10"),
        "{diffs:?}"
    );
    assert!(diffs[1].contains("extra.csv is not listed"), "{diffs:?}");
    std::fs::remove_dir_all(&root).unwrap();
}

/// An undefined efficiency is an empty cell that the check accepts; a doctored committed
/// efficiency above 1 fails the check at either resolution, naming the cell.
#[test]
fn check_fails_on_an_efficiency_above_one() {
    let root = test_dir("check-efficiency");
    let figures = [Figure {
        id: "fig47",
        caption: "Map",
        run: efficiency_map,
    }];
    main(&figures, &options(&root, &[], false, false)).unwrap();
    let path = root.join("data/figures/fig47/map.csv");
    let csv = read(&path);
    assert!(csv.contains("\n8e-1,,no_periodic_steady_state\n"), "{csv}");
    main(&figures, &options(&root, &[], false, true)).unwrap();
    std::fs::write(&path, csv.replace("\n1e-1,2.5e-1,", "\n1e-1,1.25e0,")).unwrap();
    for quick in [true, false] {
        let Err(XtaskError::Check(diffs)) = main(&figures, &options(&root, &[], quick, true))
        else {
            panic!("check passed with an efficiency of 1.25");
        };
        assert!(
            diffs.iter().any(|d| d.starts_with(
                "fig47: fig47/map.csv row 0 column `efficiency[-]`: 1.25e0 outside [0, 1]"
            )),
            "{diffs:?}"
        );
    }
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn figure_errors_name_the_figure() {
    let root = test_dir("errors");
    let figs = [
        Figure {
            id: "fig04",
            caption: "Sine",
            run: sine,
        },
        Figure {
            id: "fig07",
            caption: "Empty",
            run: noop,
        },
        Figure {
            id: "fig09",
            caption: "NaN",
            run: non_finite,
        },
    ];
    let Err(XtaskError::Figures(failures)) = main(&figs, &options(&root, &[], true, false)) else {
        panic!("no failure");
    };
    assert_eq!(failures.len(), 2, "{failures:?}");
    assert_eq!(failures[0], "fig07: the figure wrote no table");
    assert!(failures[1].starts_with("fig09: table `bad` row 0 column `y`: non-finite"));
    // Nothing is written to the manifest when a figure fails.
    assert!(!root.join("target/figures-quick/manifest.json").exists());
    std::fs::remove_dir_all(&root).unwrap();
}

/// A status column holds one of the codes and pairs with a column of its table; a status
/// value holds a code.
#[test]
fn status_columns_and_values_hold_codes() {
    let root = test_dir("status");
    let mut ctx = FigureCtx::new("fig49", "c", root.clone(), true);
    let cols = [
        Signal::new("efficiency", "-"),
        Signal::new("efficiency_status", "-"),
    ];
    let err = ctx.table("a", &cols, &[[f64::NAN, -1.0]]).unwrap_err();
    assert!(err.to_string().contains("-1 is not a status code"), "{err}");
    // Defined (0) beside an empty cell is refused as a non-finite value.
    let err = ctx.table("b", &cols, &[[f64::NAN, 0.0]]).unwrap_err();
    assert!(err.to_string().contains("non-finite"), "{err}");
    let err = ctx
        .table("c", &[Signal::new("x_status", "-")], &[[0.0]])
        .unwrap_err();
    assert!(err.to_string().contains("has no column `x`"), "{err}");
    ctx.table("d", &cols, &[[0.5, 0.0], [f64::NAN, 2.0]])
        .unwrap();
    assert!(ctx.value("cycle_efficiency_status", "-", 0.5).is_err());
    ctx.value("cycle_efficiency_status", "-", 3.0).unwrap();
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn sweep_keeps_point_order_counts_simulations_and_reports_the_first_error() {
    let root = test_dir("sweep");
    let mut ctx = FigureCtx::new("fig04", "c", root.clone(), true);
    let points: Vec<u64> = (0..200).collect();
    // Uneven work per point, so a parallel map finishes out of order.
    let squares = ctx
        .sweep(&points, |&i| {
            let spin = (200 - i) * 50;
            let mut acc = 0u64;
            for k in 0..spin {
                acc = acc.wrapping_add(k ^ i);
            }
            Ok((i * i, acc))
        })
        .unwrap();
    let expected: Vec<u64> = points.iter().map(|i| i * i).collect();
    assert_eq!(squares.iter().map(|s| s.0).collect::<Vec<_>>(), expected);
    let err = ctx
        .sweep(&points, |&i| {
            if i % 70 == 69 {
                Err(XtaskError::Invalid(format!("point {i} failed")))
            } else {
                Ok(i)
            }
        })
        .unwrap_err();
    assert_eq!(err.to_string(), "point 69 failed");
    let empty: Vec<u64> = ctx.sweep(&[] as &[u64], |&i| Ok(i)).unwrap();
    assert!(empty.is_empty());
    ctx.simulations(3);
    ctx.table("t", &[Signal::new("x", "-")], &[[0.0]]).unwrap();
    assert_eq!(ctx.finish().unwrap().n_simulations, 403);
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn ctx_rejects_bad_names_and_shapes() {
    let root = test_dir("ctx");
    let mut ctx = FigureCtx::new("fig04", "c", root.clone(), true);
    let cols = [Signal::new("x", "m"), Signal::new("y", "N")];
    assert!(ctx.table("Bad Name", &cols, &[[0.0, 1.0]]).is_err());
    assert!(ctx.table("t", &cols, &[vec![0.0]]).is_err());
    assert!(
        ctx.table(
            "t",
            &[Signal::new("x", "m"), Signal::new("x", "m")],
            &[[0.0, 1.0]]
        )
        .is_err()
    );
    assert!(
        ctx.table("t", &[Signal::new("x", "m s")], &[[0.0]])
            .is_err()
    );
    assert!(ctx.table("t", &cols, &[[0.0, f64::INFINITY]]).is_err());
    ctx.table("t", &cols, &[[0.0, 1.0]]).unwrap();
    assert!(ctx.table("t", &cols, &[[0.0, 1.0]]).is_err());
    ctx.input("p", &1.5).unwrap();
    assert!(ctx.input("p", &2.5).is_err());
    assert!(ctx.value("v", "N", f64::NAN).is_err());
    assert!(ctx.value("v", "", 1.0).is_err());
    assert_eq!(ctx.resolution(1, 2), 1);
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn json_comparison_tolerates_only_float_noise() {
    use serde_json::json;
    assert_eq!(
        check::json_difference(&json!({"a": [1.0, 2]}), &json!({"a": [1.0, 2]})),
        None
    );
    assert_eq!(
        check::json_difference(&json!({"a": 0.1}), &json!({"a": 0.1 + 1e-17})),
        None
    );
    assert_eq!(
        check::json_difference(&json!({"a": [1, 2]}), &json!({"a": [1, 3]})),
        Some(".a[1]".into())
    );
    assert_eq!(
        check::json_difference(&json!({"a": 1.0}), &json!({"a": 1.001})),
        Some(".a".into())
    );
    assert_eq!(
        check::json_difference(&json!({"a": "x"}), &json!({"b": "x"})),
        Some(String::new())
    );
}

fn claims_t10_t2(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    line(ctx)?;
    for id in ["T10", "T2"] {
        ctx.claim(Claim {
            id,
            text: "synthetic claim",
            dissertation_value: Some(1.0),
            model_value: Some(if ctx.quick { 0.5 } else { 1.0 }),
            unit: "-",
            criterion: "equal".to_owned(),
            verdict: Verdict::Holds,
            calibrated: false,
            basis: "none",
        })?;
    }
    Ok(())
}

fn claim_t3(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    line(ctx)?;
    ctx.claim(Claim {
        id: "T3",
        text: "another",
        dissertation_value: None,
        model_value: None,
        unit: "-",
        criterion: "not checkable here".to_owned(),
        verdict: Verdict::NotCheckable,
        calibrated: false,
        basis: "none",
    })
}

#[test]
fn claims_are_gathered_sorted_merged_by_only_and_checked() {
    let root = test_dir("claims");
    let registry = [
        Figure {
            id: "fig04",
            caption: "claims",
            run: claims_t10_t2,
        },
        Figure {
            id: "fig05",
            caption: "claim",
            run: claim_t3,
        },
    ];
    main(&registry, &options(&root, &[], false, false)).unwrap();
    let path = root.join("data/reproduction.json");
    let file = manifest::read_reproduction(&path).unwrap();
    let ids: Vec<&str> = file.claims.iter().map(|c| c.id.as_str()).collect();
    assert_eq!(ids, ["T2", "T3", "T10"], "sorted by number");
    assert_eq!(file.claims[1].figure, "fig05");
    let text = read(&path);
    assert!(text.contains("\"verdict\": \"not-checkable\""), "{text}");

    // --only keeps the other figures' claims; the file is byte-identical after a rerun.
    main(&registry, &options(&root, &["fig05"], false, false)).unwrap();
    assert_eq!(read(&path), text);
    // Quick runs never touch data/reproduction.json; quick checks ignore numbers.
    main(&registry, &options(&root, &[], true, true)).unwrap();
    main(&registry, &options(&root, &[], false, true)).unwrap();

    // A changed verdict is a difference at full resolution.
    std::fs::write(&path, text.replacen("\"holds\"", "\"does-not-hold\"", 1)).unwrap();
    let err = main(&registry, &options(&root, &[], false, true)).unwrap_err();
    assert!(err.to_string().contains("claim T2 differs"), "{err}");

    // A claim recorded by two figures is an error naming both.
    let twice = [
        Figure {
            id: "fig04",
            caption: "claims",
            run: claims_t10_t2,
        },
        Figure {
            id: "fig06",
            caption: "claims again",
            run: claims_t10_t2,
        },
    ];
    let err = main(&twice, &options(&root, &[], false, false)).unwrap_err();
    assert!(
        err.to_string().contains("already recorded by fig04"),
        "{err}"
    );
    std::fs::remove_dir_all(&root).unwrap();
}

/// A claim under two readings (recorded `second` before `first`), and one without a reading.
fn claims_under_readings(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    line(ctx)?;
    let claim = |id| Claim {
        id,
        text: "synthetic claim",
        dissertation_value: None,
        model_value: Some(1.0),
        unit: "-",
        criterion: "equal".to_owned(),
        verdict: Verdict::Holds,
        calibrated: false,
        basis: "none",
    };
    ctx.claim_under("second", claim("T5"))?;
    ctx.claim_under("first", claim("T5"))?;
    ctx.claim(claim("T4"))?;
    let again = ctx.claim_under("first", claim("T5")).unwrap_err();
    assert!(again.to_string().contains("recorded twice"), "{again}");
    assert!(ctx.claim_under(" ", claim("T6")).is_err());
    Ok(())
}

#[test]
fn a_claim_under_two_readings_is_two_entries_in_the_figures_order() {
    let root = test_dir("claim-readings");
    let registry = [Figure {
        id: "fig04",
        caption: "readings",
        run: claims_under_readings,
    }];
    main(&registry, &options(&root, &[], false, false)).unwrap();
    let file = manifest::read_reproduction(&root.join("data/reproduction.json")).unwrap();
    let keys: Vec<String> = file.claims.iter().map(ClaimEntry::key).collect();
    assert_eq!(keys, ["T4", "T5 (second)", "T5 (first)"]);
    assert_eq!(file.claims[0].reading, None);
    assert_eq!(file.claims[2].reading.as_deref(), Some("first"));
    // The full check matches claims by id and reading.
    main(&registry, &options(&root, &[], false, true)).unwrap();
    assert!(manifest::claim_order("T5 (first)") < manifest::claim_order("T10"));
    std::fs::remove_dir_all(&root).unwrap();
}

/// A synthetic figure reading a real parameter file and recording one claim per verdict.
fn gallery_claims(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let _: serde_json::Value = inputs::load_params(ctx, "muscle", "table3_fam.json")?;
    ctx.input("pressure_pa", &689e3)?;
    line(ctx)?;
    for (id, verdict, model_value) in [
        ("T1", Verdict::Holds, Some(1.0)),
        ("T2", Verdict::DoesNotHold, Some(0.1157375944)),
        ("T3", Verdict::NotCheckable, None),
    ] {
        ctx.claim(Claim {
            id,
            text: "claim | with a pipe",
            dissertation_value: Some(0.0),
            model_value,
            unit: "-",
            criterion: "synthetic".to_owned(),
            verdict,
            calibrated: id == "T1",
            basis: "none",
        })?;
    }
    Ok(())
}

const GALLERY: &[Figure] = &[
    Figure {
        id: "fig04",
        caption: "Sine",
        run: sine,
    },
    Figure {
        id: "fig12",
        caption: "Line with claims",
        run: gallery_claims,
    },
];

/// The gallery line of claim `id` in the reproduction table.
fn claim_row<'a>(gallery: &'a str, id: &str) -> &'a str {
    let start = format!("| {id} |");
    let rows: Vec<&str> = gallery.lines().filter(|l| l.starts_with(&start)).collect();
    assert_eq!(rows.len(), 1, "claim {id} rows: {rows:?}");
    rows[0]
}

#[test]
fn gallery_lists_every_figure_and_table_links_params_and_marks_misses() {
    let root = test_dir("gallery");
    main(GALLERY, &options(&root, &[], false, false)).unwrap();
    let path = root.join("data/figures/README.md");
    let gallery = read(&path);

    // Every figure, in order, with its caption; every table's plot and CSV.
    let fig04 = gallery.find("\n## fig04\n\nSine\n").expect("fig04 section");
    let fig12 = gallery
        .find("\n## fig12\n\nLine with claims\n")
        .expect("fig12 section");
    let claims = gallery
        .find("## Reproduction")
        .expect("reproduction section");
    assert!(fig04 < fig12 && fig12 < claims, "order");
    for (fig, table, n_rows) in [
        ("fig04", "motion", 41),
        ("fig04", "single", 1),
        ("fig12", "line", 10),
    ] {
        let image = format!("![{fig} {table}]({fig}/{table}.svg)");
        let csv = format!("[{table}.csv]({fig}/{table}.csv) ({n_rows} rows: ");
        assert!(gallery.contains(&image), "{image} missing:\n{gallery}");
        assert!(gallery.contains(&csv), "{csv} missing:\n{gallery}");
    }
    assert_eq!(gallery.matches("](fig").count(), 6, "3 plots + 3 CSVs");
    assert!(gallery.contains("- [fig04](#fig04): Sine\n"));

    // Parameter sets: every input name; parameter files as links to data/params.
    assert!(gallery.contains("\n- `settings`\n"), "{gallery}");
    assert!(gallery.contains("\n- `pressure_pa`\n"), "{gallery}");
    assert!(
        gallery.contains("\n- `muscle`: [table3_fam.json](../params/table3_fam.json)\n"),
        "{gallery}"
    );
    assert_eq!(gallery.matches("../params/").count(), 1);

    // The reproduction table: one row per claim, misses marked, pipes escaped.
    assert!(gallery.contains("3 claim(s); 1 hold, 1 do not hold, 1 not checkable"));
    let miss = claim_row(&gallery, "T2");
    assert_eq!(
        miss,
        "| T2 | [fig12](#fig12) | claim \\| with a pipe | 0 | 0.1157 | - | \
         **✗ does not hold** | no |"
    );
    let hit = claim_row(&gallery, "T1");
    assert!(
        hit.contains("| ✓ holds | **yes** |") && !hit.contains('✗'),
        "{hit}"
    );
    let unknown = claim_row(&gallery, "T3");
    assert!(
        unknown.contains("| 0 | – | - | – not checkable | no |"),
        "{unknown}"
    );
    assert_eq!(gallery.matches('✗').count(), 1);

    // Deterministic, no absolute paths; `--only` still lists every figure; quick runs write
    // their own gallery and leave the committed one alone.
    assert!(!gallery.contains(root.to_string_lossy().as_ref()));
    main(GALLERY, &options(&root, &[], false, false)).unwrap();
    assert_eq!(read(&path), gallery);
    main(GALLERY, &options(&root, &["fig04"], false, false)).unwrap();
    assert_eq!(read(&path), gallery);
    main(GALLERY, &options(&root, &["fig12"], true, false)).unwrap();
    assert_eq!(read(&path), gallery);
    let quick = read(&root.join("target/figures-quick/README.md"));
    assert!(quick.contains("**Quick resolution**") && quick.contains("## fig12"));
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn check_compares_the_gallery() {
    let root = test_dir("gallery-check");
    let path = root.join("data/figures/README.md");
    main(GALLERY, &options(&root, &[], false, false)).unwrap();
    let gallery = read(&path);
    main(GALLERY, &options(&root, &[], false, true)).unwrap();
    main(GALLERY, &options(&root, &[], true, true)).unwrap();
    main(GALLERY, &options(&root, &["fig04"], true, true)).unwrap();
    assert!(read(&root.join("target/figures-check/README.md")).contains("## fig04"));

    // A hand-edited gallery is stale in every mode.
    std::fs::write(&path, gallery.replace("✗ does not hold", "✓ holds")).unwrap();
    for (only, quick) in [(&[][..], false), (&[][..], true), (&["fig04"][..], true)] {
        let Err(XtaskError::Check(diffs)) = main(GALLERY, &options(&root, only, quick, true))
        else {
            panic!("check passed with a stale gallery ({only:?}, quick {quick})");
        };
        assert_eq!(diffs.len(), 1, "{diffs:?}");
        assert!(
            diffs[0].starts_with("gallery: data/figures/README.md differs from the generated"),
            "{diffs:?}"
        );
    }
    std::fs::remove_file(&path).unwrap();
    let err = main(GALLERY, &options(&root, &[], true, true)).unwrap_err();
    assert!(err.to_string().contains("README.md is missing"), "{err}");
    std::fs::write(&path, &gallery).unwrap();

    // A claim whose verdict changes: the full check also compares the regenerated gallery.
    let flipped = [
        GALLERY[0],
        Figure {
            id: "fig12",
            caption: "Line with claims",
            run: claims_t10_t2,
        },
    ];
    let Err(XtaskError::Check(diffs)) = main(&flipped, &options(&root, &[], false, true)) else {
        panic!("check passed");
    };
    assert!(
        diffs
            .iter()
            .any(|d| d.starts_with("gallery (regenerated): data/figures/README.md differs")),
        "{diffs:?}"
    );
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn gallery_numbers_and_parameter_file_inputs() {
    use serde_json::json;
    assert_eq!(gallery::number(None), "–");
    assert_eq!(gallery::number(Some(0.0)), "0");
    assert_eq!(gallery::number(Some(60.4)), "60.4");
    assert_eq!(gallery::number(Some(13.976669216513653)), "13.98");
    assert_eq!(gallery::number(Some(-0.0200786)), "-0.02008");
    assert_eq!(gallery::number(Some(12345.6)), "12346");
    assert_eq!(gallery::number(Some(2.5779378631796135e-13)), "2.578e-13");
    assert_eq!(gallery::number(Some(6.89e5)), "6.890e5");
    let recorded = json!({"file": "a.json", "source": "s", "params": {"x": 1}});
    assert_eq!(inputs::param_file(&recorded), Some("a.json"));
    assert_eq!(inputs::param_file(&json!({"file": "a.json"})), None);
    assert_eq!(inputs::param_file(&json!(1.5)), None);
}

/// A synthetic schematic: a drawing and a listing, no table.
fn schematic(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let rows = vec![vec!["a".to_owned(), ctx.resolution("b", "b").to_owned()]];
    ctx.listing("wires", &["from_block", "to_block"], &rows)?;
    ctx.drawing("wiring", |path| {
        std::fs::write(path, "<svg xmlns=\"http://www.w3.org/2000/svg\"/>\n")
            .map_err(|e| e.to_string())
    })
}

#[test]
fn listings_and_drawings_are_written_listed_checked_and_shown() {
    let root = test_dir("schematic");
    let registry = [Figure {
        id: "fig03",
        caption: "Schematic",
        run: schematic,
    }];
    main(&registry, &options(&root, &[], false, false)).unwrap();
    let data = root.join("data/figures");
    assert_eq!(
        read(&data.join("fig03/wires.csv")),
        "from_block,to_block\na,b\n"
    );
    let manifest = read(&data.join("manifest.json"));
    assert!(manifest.contains("\"listings\"") && manifest.contains("\"drawings\""));
    let gallery = read(&data.join("README.md"));
    assert!(gallery.contains("![fig03 wiring](fig03/wiring.svg)"));
    assert!(gallery.contains("[wires.csv](fig03/wires.csv) (1 rows: from_block, to_block)"));
    main(&registry, &options(&root, &[], false, true)).unwrap();
    main(&registry, &options(&root, &[], true, true)).unwrap();
    // A hand-edited listing is caught at full resolution only (names are compared exactly).
    std::fs::write(data.join("fig03/wires.csv"), "from_block,to_block\na,c\n").unwrap();
    main(&registry, &options(&root, &[], true, true)).unwrap();
    let Err(XtaskError::Check(diffs)) = main(&registry, &options(&root, &[], false, true)) else {
        panic!("edited listing passed");
    };
    assert!(
        diffs
            .iter()
            .any(|d| d.contains("listing fig03/wires.csv differs")),
        "{diffs:?}"
    );
    // Cells that would break the CSV are refused.
    let mut ctx = FigureCtx::new("fig04", "c", root.clone(), true);
    assert!(ctx.listing("l", &["a"], &[vec!["x,y".to_owned()]]).is_err());
    assert!(ctx.listing("l", &["a"], &[vec![String::new()]]).is_err());
    assert!(
        ctx.listing("l", &["a", "b"], &[vec!["x".to_owned()]])
            .is_err()
    );
    ctx.listing("l", &["a"], &[vec!["x".to_owned()]]).unwrap();
    assert!(ctx.table("l", &[Signal::new("x", "-")], &[[0.0]]).is_err());
    std::fs::remove_dir_all(&root).unwrap();
}

/// The wiring drawn for Fig. 37 is the one documented by hand in coupled_sim::tracking's
/// module doc (its assembly diagram), plus the valve inside the load block.
#[test]
fn wiring_figures_list_the_documented_tracking_wires() {
    let root = test_dir("wiring");
    let registry = [Figure {
        id: "fig37",
        caption: "Continuous",
        run: schematics::fig37,
    }];
    main(&registry, &options(&root, &[], true, false)).unwrap();
    let wires = read(&root.join("target/figures-quick/fig37/wires.csv"));
    for wire in [
        "-,voltage_source,voltage,motor,voltage,V,external",
        "-,resting_source,resting,load,resting,-,external",
        "-,motor,shaft_speed,pump,shaft_speed,rad/s,model",
        "-,pump,shaft_torque,motor,load_torque,N*m,model",
        "-,accumulator,gauge_pressure,pump,pressure_rise,Pa,model",
        "-,accumulator,gauge_pressure,relief,inlet_gauge_pressure,Pa,model",
        "-,accumulator,gauge_pressure,load,supply_gauge_pressure,Pa,model",
        "-,pump,flow,junction,inflow,m^3/s,model",
        "-,relief,relief_flow,junction,outflow,m^3/s,model",
        "-,load,draw,junction,outflow,m^3/s,model",
        "-,junction,net_inflow,accumulator,net_inflow,m^3/s,model",
        "-,valve_semu,muscle_pressure,semu (1 FAM),pressure,Pa,internal",
    ] {
        assert!(
            wires.lines().any(|l| l == wire),
            "{wire} missing from\n{wires}"
        );
    }
    std::fs::remove_dir_all(&root).unwrap();
}
