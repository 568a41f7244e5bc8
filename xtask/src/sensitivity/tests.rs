//! Tests of `cargo xtask sensitivity`: the assumptions name real parameters, a claim's
//! sensitivity to a file its figure does not read is exactly zero, and the ranking.

use serde_json::json;

use super::*;
use crate::figures::test_dir;

fn figure(id: &str) -> &'static Figure {
    figures::ALL.iter().find(|f| f.id == id).unwrap()
}

fn pump_edit() -> Vec<Edit> {
    vec![Edit {
        file: "ch4_supply.json".to_owned(),
        pointer: "/pump/displacement_m3_per_rev".to_owned(),
        value: json!(8e-7),
    }]
}

#[test]
fn every_setting_edits_existing_parameters_and_changes_one() {
    for a in assumptions::all() {
        assert!(!a.settings.is_empty(), "{}", a.id);
        for s in &a.settings {
            assert!(!s.edits.is_empty(), "{} {}", a.id, s.label);
            let mut changed = false;
            for e in &s.edits {
                let before = figures::read_param_text(&e.file, &[]).unwrap();
                let after = figures::read_param_text(&e.file, std::slice::from_ref(e))
                    .unwrap_or_else(|err| panic!("{} {}: {err}", a.id, s.label));
                let old: serde_json::Value = serde_json::from_str(&before).unwrap();
                let new: serde_json::Value = serde_json::from_str(&after).unwrap();
                let at = format!("/params{}", e.pointer);
                assert_eq!(new.pointer(&at), Some(&e.value));
                changed |= old.pointer(&at) != new.pointer(&at);
            }
            assert!(changed, "{} {}: no value changes", a.id, s.label);
        }
    }
}

#[test]
fn an_edit_naming_no_parameter_is_an_error() {
    let bad = Edit {
        file: "ch4_supply.json".to_owned(),
        pointer: "/pump/no_such_field".to_owned(),
        value: json!(1.0),
    };
    let err = figures::read_param_text("ch4_supply.json", &[bad]).unwrap_err();
    assert!(err.to_string().contains("no_such_field"), "{err}");
}

#[test]
fn assumption_ids_are_unique_and_chapters_known() {
    let all = assumptions::all();
    for (i, a) in all.iter().enumerate() {
        assert!(
            a.id.bytes()
                .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_'),
            "{}",
            a.id
        );
        assert!(["II", "III", "IV"].contains(&a.chapter), "{}", a.id);
        assert!(all[..i].iter().all(|b| b.id != a.id), "{} twice", a.id);
        assert!(!a.reason.trim().is_empty() && !a.what.trim().is_empty());
    }
}

/// Ch. III and IV assumptions edit no file of the Ch. II robot, so they leave the calibration
/// (and the refit column) alone.
#[test]
fn only_chapter_two_assumptions_touch_the_robot() {
    for a in assumptions::all() {
        for s in &a.settings {
            assert_eq!(touches_robot(&s.edits), a.chapter == "II", "{}", a.id);
        }
    }
}

/// The shortcut of `Plan::claims` is exact: a figure run with an edit to a file it does not
/// read records bit-identical claims, while an edit to a file it reads moves them.
#[test]
fn claims_ignore_files_they_do_not_read() {
    let dir = test_dir("sensitivity-ignore");
    for id in ["fig07", "fig22"] {
        let base = figures::evaluate(figure(id), &dir, true, &[]).unwrap();
        assert!(!base.claims.is_empty(), "{id}");
        assert!(!base.files.contains(&"ch4_supply.json".to_owned()), "{id}");
        let edited = figures::evaluate(figure(id), &dir, true, &pump_edit()).unwrap();
        assert_eq!(base.claims, edited.claims, "{id}");
    }
    let read = vec![Edit {
        file: "ch3_fam_t3mm.json".to_owned(),
        pointer: "/force_law/youngs_modulus_pa".to_owned(),
        value: json!(2.5e6),
    }];
    let base = figures::evaluate(figure("fig22"), &dir, true, &[]).unwrap();
    let moved = figures::evaluate(figure("fig22"), &dir, true, &read).unwrap();
    assert_ne!(base.claims[0].model_value, moved.claims[0].model_value);
}

/// Property of the issue: the sensitivity of a Ch. II claim to the Ch. IV pump size is exactly
/// zero, whatever the pump size.
#[test]
fn a_chapter_two_claim_does_not_depend_on_the_chapter_four_pump() {
    let dir = test_dir("sensitivity-zero");
    let mut figures_planned = Vec::new();
    let mut base = Vec::new();
    for id in ["fig07", "fig43"] {
        let e = figures::evaluate(figure(id), &dir, true, &[]).unwrap();
        figures_planned.push(Planned {
            figure: figure(id),
            quick: true,
            files: e.files,
        });
        base.extend(e.claims);
    }
    let plan = Plan {
        figures: figures_planned,
        scratch: dir,
    };
    for displacement in [1e-7, 4e-7, 1.6e-6] {
        let mut edits = pump_edit();
        edits[0].value = json!(displacement);
        let r = plan.claims(&edits, &base, "zero");
        assert!(r.failed.is_empty());
        let (claims, rerun) = (r.claims, r.rerun);
        assert_eq!(rerun, vec!["fig43".to_owned()]);
        let t6 = |cs: &[ClaimEntry]| cs.iter().find(|c| c.id == "T6").cloned().unwrap();
        assert_eq!(t6(&claims), t6(&base));
        let changes = changes(&base, &claims, &rerun);
        assert!(changes.iter().all(|c| c.id != "T6"));
        assert!(changes.iter().any(|c| c.id == "T29"));
    }
}

/// T24-T27 are reported under both lag readings (each with its SEMU), so the parameter file's
/// `lag_model` (assumption `ch3_lag_reading`) moves none of them: bit-identical claims.
#[test]
fn the_chapter_three_claims_do_not_depend_on_the_files_lag_reading() {
    let dir = test_dir("sensitivity-lag-reading");
    let edit = vec![Edit {
        file: "ch3_pvr_bundle.json".to_owned(),
        pointer: "/lag_model".to_owned(),
        value: json!("contact_at_threshold"),
    }];
    for id in ["fig26", "fig27", "fig29", "fig33"] {
        let base = figures::evaluate(figure(id), &dir, true, &[]).unwrap();
        assert!(
            base.files.contains(&"ch3_pvr_bundle.json".to_owned()),
            "{id}"
        );
        let readings: Vec<Option<&str>> =
            base.claims.iter().map(|c| c.reading.as_deref()).collect();
        assert_eq!(
            readings,
            [Some("slack_braid"), Some("contact_at_threshold")],
            "{id}"
        );
        let edited = figures::evaluate(figure(id), &dir, true, &edit).unwrap();
        assert_eq!(base.claims, edited.claims, "{id}");
    }
}

fn change(id: &str, relative: f64, flips: bool) -> Change {
    Change {
        id: id.to_owned(),
        baseline: Some(1.0),
        value: Some(1.0 + relative),
        change: Some(relative),
        relative_change: Some(relative),
        baseline_verdict: Verdict::Holds,
        verdict: if flips {
            Verdict::DoesNotHold
        } else {
            Verdict::Holds
        },
        flips,
    }
}

fn result(id: &'static str, changes: Vec<Change>) -> AssumptionResult {
    AssumptionResult {
        id,
        chapter: "II",
        kind: Kind::Parameter,
        assumed: "a",
        range_reason: "r",
        settings: vec![SettingResult {
            value: "v".to_owned(),
            edits: Vec::new(),
            held: Column::Claims {
                fitted: None,
                changes,
                failed_figures: Vec::new(),
            },
            refit: Column::SameAsHeld,
        }],
    }
}

#[test]
fn flips_rank_before_relative_changes_and_round_off_claims_do_not_count() {
    let results = vec![
        result("big", vec![change("T11", -0.5, false)]),
        result("flip", vec![change("T8", 0.01, true)]),
        result("noise", vec![change("T7", 100.0, false)]),
    ];
    let ranked = rank(&results);
    let ids: Vec<&str> = ranked.iter().map(|r| r.id).collect();
    assert_eq!(ids, ["flip", "big", "noise"]);
    assert_eq!(ranked[0].held.flipped_claims, ["T8"]);
    // The refit column of a setting that is the same as held counts as held.
    assert_eq!(ranked[0].refit.flipped_claims, ["T8"]);
    assert!((ranked[1].held.largest_relative_change - 0.5).abs() < 1e-15);
    assert_eq!(ranked[2].held.largest_relative_change, 0.0);
}

#[test]
fn cli_parses_only_and_refuses_unknown_assumptions() {
    use clap::error::ErrorKind;
    let parse = |line: &str| crate::parse_flags::<Cli>(&format!("sensitivity {line}"));
    assert_eq!(
        parse("--only gait_dwell --resume --only=friction_static_coefficient"),
        Ok(Cli {
            only: vec![
                "gait_dwell".to_owned(),
                "friction_static_coefficient".to_owned()
            ],
            resume: true,
        })
    );
    // The default: every assumption, the cache cleared first.
    assert_eq!(
        parse(""),
        Ok(Cli {
            only: Vec::new(),
            resume: false,
        })
    );
    assert_eq!(parse("--only nope"), Err(ErrorKind::ValueValidation));
    assert_eq!(parse("--only"), Err(ErrorKind::InvalidValue));
    assert_eq!(parse("--fast"), Err(ErrorKind::UnknownArgument));
}
