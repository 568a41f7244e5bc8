//! `cargo xtask sensitivity`: what each assumption decides (issue 20).
//!
//! For every assumption of [`assumptions::all`] and every setting in its plausible range, the
//! claims of `data/reproduction.json` are recomputed by the figure functions that record them
//! (through [`figures::evaluate`], the parameter files edited by [`figures::Edit`]s) in two
//! columns:
//!
//! - **held**: the two calibrated numbers of Ch. II (crank length, friction scale) kept;
//! - **refit**: both re-fitted to the same two targets (T9's 36.2° zero-efficiency angle at
//!   5 kg, T8's 32.6° 1 kg peak) by `coupled_sim::robot::study::calibrate` before the claims
//!   are recomputed. An assumption in no Ch. II robot file leaves the calibration unchanged,
//!   so its refit column is its held column.
//!
//! **Resolution.** Every figure runs at its `--quick` resolution unless a quick run gives
//! another verdict than the committed full-resolution data for one of its claims; those
//! figures run at full resolution. Every change is measured against the baseline at the same
//! resolution (and, for refit, against the baseline re-fitted with the same search settings),
//! and `data/sensitivity.json` lists each claim's sensitivity baseline beside the committed
//! full-resolution value.
//!
//! **Exact zeros.** A figure is re-run only if it reads a parameter file that the setting
//! edits (the files a figure reads are the inputs it records); every other figure's claims are
//! its baseline claims, so their change is exactly zero. The test
//! `claims_ignore_files_they_do_not_read` checks that this shortcut is exact: a figure run with
//! an edit to a file it does not read gives bit-identical claims.
//!
//! **Ranking.** Assumptions are ranked by the number of claims whose verdict some setting
//! flips (in either column), then by the largest relative change of a claim's model value.
//! T7 and T13 are excluded from the relative change: their model value is the round-off of an
//! identity (`|η_ideal − 1|` ≈ 1e-12).
//!
//! Outputs: `data/sensitivity.json` and the ranked table `data/figures/sensitivity.md`
//! (linked from the gallery). `--only ID` (repeatable) runs only those assumptions and writes
//! into `target/sensitivity/` instead. The wall time is printed, not stored (the files are
//! deterministic).

mod assumptions;
mod page;
#[cfg(test)]
mod tests;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use coupled_sim::robot::RobotParams;
use coupled_sim::robot::study::{CalibrationTargets, PeakSearch, calibrate};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::json;

use crate::XtaskError;
use crate::climb::{ROBOT_FILES, Rayon};
use crate::figures::{self, ClaimEntry, Edit, Figure, Verdict};
pub(crate) use assumptions::{Assumption, Kind};

/// Value of [`Report::format`].
const FORMAT: &str = "famsim-sensitivity/1";

/// Claims whose model value is the round-off of an identity: not ranked by relative change.
const ROUND_OFF_CLAIMS: [&str; 2] = ["T7", "T13"];

/// Peak search of every re-fit: a 1.5° scan over 25–40°, golden section to 0.01°.
const REFIT_SCAN_DEG: (f64, f64, f64, f64) = (25.0, 40.0, 1.5, 0.01);
/// The re-fit's bisection stops when the 1 kg peak is within this of 32.6° \[deg\].
const REFIT_PEAK_TOLERANCE_DEG: f64 = 0.02;

/// Figures kept at quick resolution although a quick verdict differs, with the reason.
const QUICK_ANYWAY: [(&str, &str); 1] = [(
    "fig52",
    "its full resolution (18 maps of 24 x 12 cells) costs about 35 s of CPU per setting, \
     some 18 min over the Ch. IV settings; T31 is therefore judged at quick resolution, where \
     its baseline gain is 3.35 (holds) against the committed 4.05 (does not hold): its changes \
     are measured against the quick baseline, and a flip of T31 means crossing the claim's \
     band at quick resolution",
)];

/// The flags of `cargo xtask sensitivity`.
#[derive(Debug, Clone, PartialEq, Eq, clap::Args)]
pub(crate) struct Cli {
    /// Only this assumption (repeatable); writes into target/sensitivity/, not data/.
    #[arg(long, value_name = "ASSUMPTION", value_parser = assumption_id)]
    pub(crate) only: Vec<String>,
    /// Reuse the settings an interrupted run finished (target/sensitivity-cache/)
    ///
    /// The cache is keyed by assumption and setting only, so resume only a run of the same
    /// code; without --resume the cache is cleared first.
    #[arg(long, verbatim_doc_comment)]
    pub(crate) resume: bool,
}

/// `--only`'s value parser: `id` if it names an assumption of [`assumptions::all`].
fn assumption_id(id: &str) -> Result<String, String> {
    let known = assumptions::all();
    if known.iter().any(|a| a.id == id) {
        Ok(id.to_owned())
    } else {
        let ids: Vec<&str> = known.iter().map(|a| a.id).collect();
        Err(format!(
            "no such assumption; the assumptions are {}",
            ids.join(", ")
        ))
    }
}

/// `data/sensitivity.json`.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct Report {
    format: &'static str,
    command: &'static str,
    /// How the sensitivity's baseline compares with the committed full-resolution claims.
    resolution: Resolution,
    /// The re-fit's settings and the baseline re-fit.
    refit: RefitInfo,
    /// Assumption ids, largest effect first.
    pub(crate) ranking: Vec<Ranked>,
    /// Every assumption with its settings and their effects, in chapter order.
    pub(crate) assumptions: Vec<AssumptionResult>,
}

#[derive(Debug, Clone, Serialize)]
struct Resolution {
    rule: &'static str,
    /// Figures kept at quick resolution although a quick verdict differs, and why.
    quick_anyway: BTreeMap<String, String>,
    /// Figures evaluated at full resolution.
    full_resolution_figures: Vec<String>,
    /// Every claim: the committed (full) value and verdict beside the sensitivity baseline's.
    claims: Vec<BaselineClaim>,
}

#[derive(Debug, Clone, Serialize)]
struct BaselineClaim {
    id: String,
    figure: String,
    full_model_value: Option<f64>,
    full_verdict: Verdict,
    sensitivity_model_value: Option<f64>,
    sensitivity_verdict: Verdict,
    relative_difference: Option<f64>,
}

#[derive(Debug, Clone, Serialize)]
struct RefitInfo {
    method: &'static str,
    scan_step_deg: f64,
    golden_section_tolerance_deg: f64,
    peak_tolerance_deg: f64,
    baseline: Fitted,
}

/// The two calibrated numbers of one re-fit.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub(crate) struct Fitted {
    contact_ratio: f64,
    crank_m: f64,
}

/// One assumption's place in the ranking: its effect in both columns.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct Ranked {
    pub(crate) id: &'static str,
    /// With the calibrated numbers held.
    pub(crate) held: Effect,
    /// With them re-fitted.
    pub(crate) refit: Effect,
}

/// The largest effect of an assumption's settings in one column.
#[derive(Debug, Clone, Default, Serialize)]
pub(crate) struct Effect {
    /// Claims whose verdict a setting flips.
    pub(crate) flipped_claims: Vec<String>,
    /// Largest |relative change| of a claim's model value.
    pub(crate) largest_relative_change: f64,
    /// The claim and setting of that change.
    pub(crate) largest_at: Option<String>,
}

impl Ranked {
    /// Claims flipped in either column.
    fn flipped(&self) -> usize {
        let mut ids: Vec<&String> = self.held.flipped_claims.iter().collect();
        ids.extend(&self.refit.flipped_claims);
        ids.sort();
        ids.dedup();
        ids.len()
    }

    /// Largest relative change in either column.
    fn largest(&self) -> f64 {
        self.held
            .largest_relative_change
            .max(self.refit.largest_relative_change)
    }
}

/// One assumption's results.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct AssumptionResult {
    pub(crate) id: &'static str,
    pub(crate) chapter: &'static str,
    pub(crate) kind: Kind,
    pub(crate) assumed: &'static str,
    pub(crate) range_reason: &'static str,
    pub(crate) settings: Vec<SettingResult>,
}

/// One setting's results in both columns.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct SettingResult {
    pub(crate) value: String,
    edits: Vec<EditRecord>,
    pub(crate) held: Column,
    pub(crate) refit: Column,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct EditRecord {
    file: String,
    pointer: String,
    value: serde_json::Value,
}

/// The claims of one column, or why it could not be computed.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum Column {
    /// The claims of every re-run figure (all others are unchanged, exactly).
    Claims {
        /// The re-fitted numbers (refit column of a Ch. II setting only).
        #[serde(skip_serializing_if = "Option::is_none")]
        fitted: Option<Fitted>,
        changes: Vec<Change>,
        /// Re-run figures that failed under the setting (their claims are not in `changes`).
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        failed_figures: Vec<FigureFailure>,
    },
    /// The calibration is unchanged (no Ch. II robot file edited): as the held column.
    SameAsHeld,
    /// The re-fit failed.
    Failed { error: String },
}

/// A figure that failed under a setting, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct FigureFailure {
    pub(crate) figure: String,
    pub(crate) error: String,
}

/// A claim's change under one setting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Change {
    pub(crate) id: String,
    pub(crate) baseline: Option<f64>,
    pub(crate) value: Option<f64>,
    pub(crate) change: Option<f64>,
    pub(crate) relative_change: Option<f64>,
    pub(crate) baseline_verdict: Verdict,
    pub(crate) verdict: Verdict,
    pub(crate) flips: bool,
}

/// A figure of the plan: its resolution and the files it reads.
#[derive(Debug, Clone)]
struct Planned {
    figure: &'static Figure,
    quick: bool,
    files: Vec<String>,
}

/// The figures that record claims, their resolution and the baseline claims.
#[derive(Debug, Clone)]
struct Plan {
    figures: Vec<Planned>,
    scratch: PathBuf,
}

impl Plan {
    /// The claims of every planned figure with `edits` applied, re-running only the figures
    /// that read an edited file (the others' claims are `base`'s); the ids of the re-run
    /// figures that succeeded, and the failures of the others.
    fn claims(&self, edits: &[Edit], base: &[ClaimEntry], tag: &str) -> Rerun {
        let dir = self.scratch.join(tag);
        let rerun: Vec<&Planned> = self
            .figures
            .iter()
            .filter(|f| edits.iter().any(|e| f.files.contains(&e.file)))
            .collect();
        let results: Vec<Result<Vec<ClaimEntry>, XtaskError>> = rerun
            .par_iter()
            .map(|f| figures::evaluate(f.figure, &dir, f.quick, edits).map(|e| e.claims))
            .collect();
        let _ = std::fs::remove_dir_all(&dir);
        let mut out = Rerun {
            claims: base
                .iter()
                .filter(|c| !rerun.iter().any(|f| f.figure.id == c.figure))
                .cloned()
                .collect(),
            rerun: Vec::new(),
            failed: Vec::new(),
        };
        for (f, r) in rerun.iter().zip(results) {
            match r {
                Ok(claims) => {
                    out.claims.extend(claims);
                    out.rerun.push(f.figure.id.to_owned());
                }
                Err(e) => out.failed.push(FigureFailure {
                    figure: f.figure.id.to_owned(),
                    error: e.to_string(),
                }),
            }
        }
        out
    }
}

/// What [`Plan::claims`] gives.
#[derive(Debug, Clone)]
struct Rerun {
    /// Every claim of the figures that ran (re-run or baseline).
    claims: Vec<ClaimEntry>,
    /// The re-run figures that succeeded.
    rerun: Vec<String>,
    /// The re-run figures that failed.
    failed: Vec<FigureFailure>,
}

/// Runs `cargo xtask sensitivity`.
///
/// # Errors
/// A baseline figure or the baseline re-fit failing, or an I/O or JSON error. A setting whose
/// figures or re-fit fail is recorded as [`Column::Failed`], not an error.
pub(crate) fn main(root: &Path, target: &Path, cli: &Cli) -> Result<(), XtaskError> {
    let started = Instant::now();
    let scratch = target.join("sensitivity-scratch");
    let _ = std::fs::remove_dir_all(&scratch);
    let committed = figures::read_reproduction(&root.join("data").join("reproduction.json"))?;
    let (plan, base, resolution) = baseline(&scratch, &committed.claims)?;
    eprintln!(
        "sensitivity: baseline ({} figures with claims, full resolution for {:?}) in {:.1} s",
        plan.figures.len(),
        resolution.full_resolution_figures,
        started.elapsed().as_secs_f64()
    );
    let base_edits: Vec<Edit> = Vec::new();
    let base_fit = refit(&base_edits)?;
    let refit_edits = fitted_edits(&base_fit);
    let refit_base = plan.claims(&refit_edits, &base, "refit-baseline");
    if let Some(f) = refit_base.failed.first() {
        return Err(XtaskError::Invalid(format!(
            "the re-fitted baseline: {}: {}",
            f.figure, f.error
        )));
    }
    let refit_base = refit_base.claims;
    let chosen: Vec<Assumption> = assumptions::all()
        .into_iter()
        .filter(|a| cli.only.is_empty() || cli.only.iter().any(|id| id == a.id))
        .collect();
    let jobs: Vec<(usize, usize)> = chosen
        .iter()
        .enumerate()
        .flat_map(|(i, a)| (0..a.settings.len()).map(move |k| (i, k)))
        .collect();
    let cache = target.join("sensitivity-cache");
    if !cli.resume {
        let _ = std::fs::remove_dir_all(&cache);
    }
    std::fs::create_dir_all(&cache).map_err(XtaskError::io(&cache))?;
    let results: Vec<SettingResult> = jobs
        .par_iter()
        .map(|&(i, k)| {
            let a = &chosen[i];
            let file = cache.join(format!("{}-{k}.json", a.id));
            let cached = std::fs::read_to_string(&file)
                .ok()
                .and_then(|t| serde_json::from_str::<SettingResult>(&t).ok())
                .filter(|r| r.value == a.settings[k].label);
            let r = cached.unwrap_or_else(|| {
                let r = run_setting(&plan, &base, &refit_base, a, k);
                if let Ok(text) = serde_json::to_string(&r) {
                    let _ = std::fs::write(&file, text);
                }
                r
            });
            eprintln!(
                "sensitivity: {} = {} done ({:.0} s)",
                a.id,
                a.settings[k].label,
                started.elapsed().as_secs_f64()
            );
            r
        })
        .collect();
    let mut results = results.into_iter();
    let assumptions: Vec<AssumptionResult> = chosen
        .iter()
        .map(|a| AssumptionResult {
            id: a.id,
            chapter: a.chapter,
            kind: a.kind,
            assumed: a.what,
            range_reason: a.reason,
            settings: results.by_ref().take(a.settings.len()).collect(),
        })
        .collect();
    let report = Report {
        format: FORMAT,
        command: "cargo xtask sensitivity",
        resolution,
        refit: RefitInfo {
            method: "coupled_sim::robot::study::calibrate (xtask calibrate's targets T9 36.2 deg at 5 kg and T8 32.6 deg at 1 kg, bracket 0.5-1.6) with a coarser peak search",
            scan_step_deg: REFIT_SCAN_DEG.2,
            golden_section_tolerance_deg: REFIT_SCAN_DEG.3,
            peak_tolerance_deg: REFIT_PEAK_TOLERANCE_DEG,
            baseline: base_fit,
        },
        ranking: rank(&assumptions),
        assumptions,
    };
    let (json_path, page_path) = if cli.only.is_empty() {
        (
            root.join("data").join("sensitivity.json"),
            root.join("data").join("figures").join(page::FILE),
        )
    } else {
        let dir = target.join("sensitivity");
        std::fs::create_dir_all(&dir).map_err(XtaskError::io(&dir))?;
        (dir.join("sensitivity.json"), dir.join(page::FILE))
    };
    let mut text = serde_json::to_string_pretty(&report).map_err(|source| XtaskError::Json {
        what: "sensitivity.json".to_owned(),
        source,
    })?;
    text.push('\n');
    std::fs::write(&json_path, text).map_err(XtaskError::io(&json_path))?;
    std::fs::write(&page_path, page::render(&report)).map_err(XtaskError::io(&page_path))?;
    let _ = std::fs::remove_dir_all(&scratch);
    eprintln!(
        "sensitivity: {} assumptions, {} settings in {:.1} s wall; written to {} and {}",
        report.assumptions.len(),
        jobs.len(),
        started.elapsed().as_secs_f64(),
        json_path.display(),
        page_path.display()
    );
    Ok(())
}

/// Runs every figure quick, keeps those that record claims, re-runs at full resolution those
/// whose quick verdicts differ from `committed`, and reports the baseline's resolution.
fn baseline(
    scratch: &Path,
    committed: &[ClaimEntry],
) -> Result<(Plan, Vec<ClaimEntry>, Resolution), XtaskError> {
    let dir = scratch.join("baseline");
    let quick: Vec<Result<figures::Evaluated, XtaskError>> = figures::ALL
        .par_iter()
        .map(|f| figures::evaluate(f, &dir, true, &[]))
        .collect();
    let mut planned = Vec::new();
    let mut claims = Vec::new();
    for (f, r) in figures::ALL.iter().zip(quick) {
        let mut e = r?;
        if e.claims.is_empty() {
            continue;
        }
        let agrees = e.claims.iter().all(|c| {
            committed
                .iter()
                .any(|k| k.key() == c.key() && k.verdict == c.verdict)
        });
        let quick = agrees || QUICK_ANYWAY.iter().any(|(id, _)| *id == f.id);
        if !quick {
            e = figures::evaluate(f, &dir, false, &[])?;
        }
        planned.push(Planned {
            figure: f,
            quick,
            files: e.files,
        });
        claims.extend(e.claims);
    }
    let _ = std::fs::remove_dir_all(&dir);
    let table = committed
        .iter()
        .filter_map(|k| {
            let c = claims.iter().find(|c| c.key() == k.key())?;
            Some(BaselineClaim {
                id: k.key(),
                figure: k.figure.clone(),
                full_model_value: k.model_value,
                full_verdict: k.verdict,
                sensitivity_model_value: c.model_value,
                sensitivity_verdict: c.verdict,
                relative_difference: relative(k.model_value, c.model_value),
            })
        })
        .collect();
    let resolution = Resolution {
        rule: "every figure at its --quick resolution, except figures whose quick run gives another verdict than the committed full-resolution data for one of their claims (those at full resolution, unless listed in quick_anyway)",
        quick_anyway: QUICK_ANYWAY
            .iter()
            .map(|(id, why)| ((*id).to_owned(), (*why).to_owned()))
            .collect(),
        full_resolution_figures: planned
            .iter()
            .filter(|p| !p.quick)
            .map(|p| p.figure.id.to_owned())
            .collect(),
        claims: table,
    };
    Ok((
        Plan {
            figures: planned,
            scratch: scratch.to_path_buf(),
        },
        claims,
        resolution,
    ))
}

/// `(b - a) / |a|` where both exist and `a` is not zero.
fn relative(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) if a != 0.0 => Some((b - a) / a.abs()),
        _ => None,
    }
}

/// Whether `edits` touch a file of the Ch. II robot (and so its calibration).
fn touches_robot(edits: &[Edit]) -> bool {
    edits
        .iter()
        .any(|e| ROBOT_FILES.iter().any(|(_, f)| *f == e.file))
}

/// One setting in both columns.
fn run_setting(
    plan: &Plan,
    base: &[ClaimEntry],
    refit_base: &[ClaimEntry],
    a: &Assumption,
    k: usize,
) -> SettingResult {
    let setting = &a.settings[k];
    let tag = format!("{}-{k}", a.id);
    let held = column(plan, &setting.edits, base, &format!("{tag}-held"), None);
    let refit = if touches_robot(&setting.edits) {
        match refit(&setting.edits) {
            Ok(fit) => {
                let mut edits = setting.edits.clone();
                edits.extend(fitted_edits(&fit));
                column(plan, &edits, refit_base, &format!("{tag}-refit"), Some(fit))
            }
            Err(e) => Column::Failed {
                error: format!("re-fit: {e}"),
            },
        }
    } else {
        Column::SameAsHeld
    };
    SettingResult {
        value: setting.label.clone(),
        edits: setting
            .edits
            .iter()
            .map(|e| EditRecord {
                file: e.file.clone(),
                pointer: e.pointer.clone(),
                value: e.value.clone(),
            })
            .collect(),
        held,
        refit,
    }
}

/// The claims under `edits` against `base`: one [`Change`] per claim of a re-run figure.
fn column(
    plan: &Plan,
    edits: &[Edit],
    base: &[ClaimEntry],
    tag: &str,
    fitted: Option<Fitted>,
) -> Column {
    let r = plan.claims(edits, base, tag);
    Column::Claims {
        fitted,
        changes: changes(base, &r.claims, &r.rerun),
        failed_figures: r.failed,
    }
}

/// The change of every claim of the figures `rerun` from `base` to `claims`.
pub(crate) fn changes(base: &[ClaimEntry], claims: &[ClaimEntry], rerun: &[String]) -> Vec<Change> {
    base.iter()
        .filter(|b| rerun.contains(&b.figure))
        .filter_map(|b| {
            let c = claims.iter().find(|c| c.key() == b.key())?;
            let change = match (b.model_value, c.model_value) {
                (Some(x), Some(y)) => Some(y - x),
                _ => None,
            };
            Some(Change {
                id: b.key(),
                baseline: b.model_value,
                value: c.model_value,
                change,
                relative_change: relative(b.model_value, c.model_value),
                baseline_verdict: b.verdict,
                verdict: c.verdict,
                flips: b.verdict != c.verdict,
            })
        })
        .collect()
}

/// The robot of the committed files with `edits`, re-fitted to T9 and T8.
fn refit(edits: &[Edit]) -> Result<Fitted, XtaskError> {
    let mut texts = Vec::with_capacity(ROBOT_FILES.len());
    for (_, file) in ROBOT_FILES {
        texts.push(figures::read_param_text(file, edits)?);
    }
    let params = RobotParams::from_json(&texts[0], &texts[1], &texts[2], &texts[3], &texts[4])?;
    let (lo, hi, step, tol) = REFIT_SCAN_DEG;
    let targets = CalibrationTargets {
        search: PeakSearch::new(lo, hi, step, tol).map_err(XtaskError::model)?,
        peak_tolerance_deg: REFIT_PEAK_TOLERANCE_DEG,
        ..crate::calibrate::targets()?
    };
    let fit = calibrate(&params, &targets, &mut Rayon).map_err(XtaskError::model)?;
    Ok(Fitted {
        contact_ratio: fit.best.contact_ratio,
        crank_m: fit.params.leg.crank_m,
    })
}

/// The edits that put a re-fit into the leg and muscle files (standard Hoeken proportions, as
/// `coupled_sim::robot::study::calibrated` builds them).
fn fitted_edits(fit: &Fitted) -> Vec<Edit> {
    let leg = linkage_kinematics::HoekenParams::standard(fit.crank_m, 1.0, 1.0);
    let length = |pointer: &str, v: f64| Edit {
        file: "hoeken_leg.json".to_owned(),
        pointer: pointer.to_owned(),
        value: json!(v),
    };
    vec![
        length("/crank_m", leg.crank_m),
        length("/coupler_m", leg.coupler_m),
        length("/rocker_m", leg.rocker_m),
        length("/ground_m", leg.ground_m),
        Edit {
            file: "table3_fam.json".to_owned(),
            pointer: "/friction/contact_ratio".to_owned(),
            value: json!(fit.contact_ratio),
        },
    ]
}

/// Whether a claim's relative change counts for the ranking.
fn ranked_claim(id: &str) -> bool {
    !ROUND_OFF_CLAIMS.contains(&id)
}

/// The effect of `a`'s settings in the column `pick` chooses.
fn effect(a: &AssumptionResult, pick: fn(&SettingResult) -> &Column) -> Effect {
    let mut e = Effect::default();
    for s in &a.settings {
        let col = match pick(s) {
            Column::SameAsHeld => &s.held,
            col => col,
        };
        let Column::Claims { changes, .. } = col else {
            continue;
        };
        for c in changes {
            if c.flips && !e.flipped_claims.contains(&c.id) {
                e.flipped_claims.push(c.id.clone());
            }
            if let Some(r) = c.relative_change.filter(|_| ranked_claim(&c.id))
                && r.abs() > e.largest_relative_change
            {
                e.largest_relative_change = r.abs();
                e.largest_at = Some(format!("{} at {}", c.id, s.value));
            }
        }
    }
    e.flipped_claims.sort_by_key(|id| figures::claim_order(id));
    e
}

/// The assumptions, largest effect first (module docs).
fn rank(results: &[AssumptionResult]) -> Vec<Ranked> {
    let mut ranked: Vec<Ranked> = results
        .iter()
        .map(|a| Ranked {
            id: a.id,
            held: effect(a, |s| &s.held),
            refit: effect(a, |s| &s.refit),
        })
        .collect();
    ranked.sort_by(|a, b| {
        b.flipped()
            .cmp(&a.flipped())
            .then(b.largest().total_cmp(&a.largest()))
            .then(a.id.cmp(b.id))
    });
    ranked
}
