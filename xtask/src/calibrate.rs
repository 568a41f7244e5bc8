//! `cargo xtask calibrate`: fits exactly two unknowns of the climbing robot to exactly two
//! published numbers (issue 5), and writes them into the parameter files.
//!
//! The science is the library's `coupled_sim::robot::study::calibrate`; this command supplies
//! the targets and writes the results.
//!
//! 1. **Mechanical advantage at the start of a step**, the ratio of crank length `L` to muscle
//!    moment arm `r5` (standard Hoeken proportions and `r5` kept), from the 5 kg robot no longer
//!    lifting at α0 = 36.2° (Fig. 9a, claim T9): the breakaway force balance at θ3 = 0 and the
//!    operating pressure, static friction included, is solved in closed form for `L`
//!    (`coupled_sim::robot::study::breakaway_crank_m`).
//! 2. **Braid-friction scale** `1/κ_c` (eq. 12, the "estimated ratio of the muscle's lateral
//!    self-surface contact"), from the 1 kg robot's efficiency peak at α0 = 32.6° (Fig. 9a,
//!    claim T8): for each trial `1/κ_c`, `L` follows from step 1, the 1 kg efficiency is
//!    maximised over α0 (a 0.5° scan, then golden-section search to 0.001°), and `1/κ_c` is
//!    bisected until the peak sits at 32.6°.
//!
//! The peak moves to lower angles as friction grows (measured: 34° at 0.8, 33° at 1.0, 32° at
//! 1.3), because the peak sits where the accumulator's refill time equals the contraction time
//! and the friction sets the contraction time. Everything else in the Ch. II text is validation.
//!
//! Outputs: `crank_m`, `coupler_m`, `rocker_m`, `ground_m` of `data/params/hoeken_leg.json`,
//! `friction.contact_ratio` of `data/params/table3_fam.json` (their `source` notes say so), and
//! `data/calibration.json` (targets, fitted values, what the model gives at the targets).

use coupled_sim::robot::study::{self, CalibrationTargets, PeakSearch, calibrate};
use fam_model::FamParams;
use linkage_kinematics::HoekenParams;
use serde::Serialize;
use serde::de::DeserializeOwned;
use sim_core::ParamFile;

use crate::XtaskError;
use crate::climb::{ROBOT_RTOL, Rayon, read_robot};

/// Claim T9: the 5 kg robot's efficiency reaches zero at this initial braid angle \[deg\].
const T9_ZERO_EFFICIENCY_DEG: f64 = 36.2;
/// The robot mass of T9 \[kg\].
const T9_MASS_KG: f64 = 5.0;
/// Claim T8: the 1 kg robot's efficiency peaks at this initial braid angle \[deg\].
const T8_PEAK_DEG: f64 = 32.6;
/// The robot mass of T8 \[kg\].
const T8_MASS_KG: f64 = 1.0;
/// Bracket of the friction scale searched (above 1.72 static friction alone exceeds the 36.2°
/// blocked force at 689 kPa, so no leg could break away).
const CONTACT_RATIO_BRACKET: (f64, f64) = (0.5, 1.6);
/// The search stops when the peak is this close to the target \[deg\].
const PEAK_TOLERANCE_DEG: f64 = 0.005;

/// The calibration record written to `data/calibration.json`.
#[derive(Debug, Serialize)]
struct Record {
    command: &'static str,
    targets: Targets,
    fitted: Fitted,
    achieved: Achieved,
    search: Vec<Trial>,
}

#[derive(Debug, Serialize)]
struct Targets {
    zero_efficiency_angle_5kg_deg: f64,
    peak_efficiency_angle_1kg_deg: f64,
}

#[derive(Debug, Serialize)]
struct Fitted {
    contact_ratio: f64,
    crank_m: f64,
    moment_arm_m: f64,
    crank_to_moment_arm_ratio: f64,
}

#[derive(Debug, Serialize)]
struct Achieved {
    peak_efficiency_angle_1kg_deg: f64,
    peak_efficiency_1kg: f64,
}

#[derive(Debug, Clone, Copy, Serialize)]
struct Trial {
    contact_ratio: f64,
    crank_m: f64,
    peak_angle_deg: f64,
    peak_efficiency: f64,
}

impl From<&study::Trial> for Trial {
    fn from(t: &study::Trial) -> Trial {
        Trial {
            contact_ratio: t.contact_ratio,
            crank_m: t.crank_m,
            peak_angle_deg: t.peak_angle_deg,
            peak_efficiency: t.peak_efficiency,
        }
    }
}

/// The targets of issue 5 (claims T9 and T8) and the search settings.
pub(crate) fn targets() -> Result<CalibrationTargets, XtaskError> {
    Ok(CalibrationTargets {
        zero_efficiency_angle_deg: T9_ZERO_EFFICIENCY_DEG,
        zero_efficiency_mass_kg: T9_MASS_KG,
        peak_angle_deg: T8_PEAK_DEG,
        peak_mass_kg: T8_MASS_KG,
        contact_ratio_bracket: CONTACT_RATIO_BRACKET,
        peak_tolerance_deg: PEAK_TOLERANCE_DEG,
        search: PeakSearch::new(25.0, 40.0, 0.5, 1e-3).map_err(XtaskError::model)?,
        rtol: ROBOT_RTOL,
    })
}

/// Runs the calibration and writes the files.
///
/// # Errors
/// Any model, I/O or JSON error, including the library's error if the target is outside what
/// the bracket of friction scales can reach.
pub(crate) fn main() -> Result<(), XtaskError> {
    let base = read_robot()?;
    let fit = calibrate(&base, &targets()?, &mut Rayon).map_err(XtaskError::model)?;
    for t in &fit.search {
        eprintln!(
            "calibrate: 1/kappa_c = {:.6}, L = {:.4} mm: 1 kg peak at {:.4} deg",
            t.contact_ratio,
            t.crank_m * 1e3,
            t.peak_angle_deg
        );
    }
    let best = fit.best;
    let r5 = base.leg.moment_arm_m;
    write_leg(&fit.params.leg, r5)?;
    write_contact_ratio(best.contact_ratio)?;
    let record = Record {
        command: "cargo xtask calibrate",
        targets: Targets {
            zero_efficiency_angle_5kg_deg: T9_ZERO_EFFICIENCY_DEG,
            peak_efficiency_angle_1kg_deg: T8_PEAK_DEG,
        },
        fitted: Fitted {
            contact_ratio: best.contact_ratio,
            crank_m: best.crank_m,
            moment_arm_m: r5,
            crank_to_moment_arm_ratio: best.crank_m / r5,
        },
        achieved: Achieved {
            peak_efficiency_angle_1kg_deg: best.peak_angle_deg,
            peak_efficiency_1kg: best.peak_efficiency,
        },
        search: fit.search.iter().map(Trial::from).collect(),
    };
    let path = crate::workspace_root()
        .join("data")
        .join("calibration.json");
    write_json(&path, &record)?;
    eprintln!(
        "calibrate: 1/kappa_c = {:.6}, L = {:.4} mm (L/r5 = {:.4}); written to \
         data/params/hoeken_leg.json, data/params/table3_fam.json, data/calibration.json",
        best.contact_ratio,
        best.crank_m * 1e3,
        best.crank_m / r5
    );
    Ok(())
}

const CALIBRATED: &str = " CALIBRATED by `cargo xtask calibrate`";

/// Rewrites the link lengths of `hoeken_leg.json` (the calibrated standard leg).
fn write_leg(leg: &HoekenParams, moment_arm_m: f64) -> Result<(), XtaskError> {
    let crank_m = leg.crank_m;
    update_param_file::<HoekenParams>("hoeken_leg.json", |params| {
        *params = *leg;
        format!(
            "{CALIBRATED} (issue 5): crank L = {:.4} mm (L/r5 = {:.4}) so that the 5 kg robot \
             exactly fails to break away at alpha0 = {T9_ZERO_EFFICIENCY_DEG} deg and the \
             operating pressure, static braid friction included (claim T9); see \
             data/calibration.json and docs/reproduction.md.",
            crank_m * 1e3,
            crank_m / moment_arm_m
        )
    })
}

/// Rewrites `friction.contact_ratio` of `table3_fam.json`.
fn write_contact_ratio(contact_ratio: f64) -> Result<(), XtaskError> {
    update_param_file::<FamParams>("table3_fam.json", |params| {
        if let Some(f) = params.friction.as_mut() {
            f.contact_ratio = contact_ratio;
        }
        format!(
            "{CALIBRATED} (issue 5): 1/kappa_c = {contact_ratio:.6} so that the 1 kg robot's \
             efficiency peaks at alpha0 = {T8_PEAK_DEG} deg (claim T8), jointly with the leg's \
             crank length; see data/calibration.json and docs/reproduction.md."
        )
    })
}

/// Reads `data/params/<file>`, lets `edit` change its parameters and return the calibration
/// sentence, replaces any earlier calibration sentence of its `source` with it, and writes it
/// back (fields in their struct order, as committed).
fn update_param_file<T: Serialize + DeserializeOwned>(
    file: &str,
    edit: impl FnOnce(&mut T) -> String,
) -> Result<(), XtaskError> {
    let path = crate::workspace_root()
        .join("data")
        .join("params")
        .join(file);
    let text = std::fs::read_to_string(&path).map_err(XtaskError::io(&path))?;
    let mut doc = ParamFile::<T>::from_json(&text)?;
    let sentence = edit(&mut doc.params);
    let kept = doc
        .source
        .split(CALIBRATED)
        .next()
        .unwrap_or_default()
        .trim_end();
    doc.source = format!("{kept}{sentence}");
    write_json(&path, &doc)
}

fn write_json(path: &std::path::Path, value: &impl Serialize) -> Result<(), XtaskError> {
    let mut text = serde_json::to_string_pretty(value).map_err(json("output"))?;
    text.push('\n');
    std::fs::write(path, text).map_err(XtaskError::io(path))
}

fn json(what: &str) -> impl FnOnce(serde_json::Error) -> XtaskError + '_ {
    move |source| XtaskError::Json {
        what: what.to_owned(),
        source,
    }
}
