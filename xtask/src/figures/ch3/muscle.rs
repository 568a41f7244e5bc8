//! Chapter III figures of one elastic-bladder muscle (model E1): Figs 22–24, free strain,
//! blocked force and efficiency against braid angle for four bladder thicknesses.

use fam_model::{Fam, FamParams, ForceLaw, ForceLawParams, QuasiStaticActuator};
use sim_core::{EvalError, Signal, units};

use super::SOURCE_PRESSURE_PA;
use crate::XtaskError;
use crate::figures::inputs::{linspace, load_params};
use crate::figures::{Claim, FigureCtx, Verdict};

/// The four bladder thicknesses of Figs 22–24: (table tag, parameter file).
const BLADDERS: [(&str, &str); 4] = [
    ("0p5mm", "ch3_fam_t0p5mm.json"),
    ("1mm", "ch3_fam_t1mm.json"),
    ("2mm", "ch3_fam_t2mm.json"),
    ("3mm", "ch3_fam_t3mm.json"),
];

/// Initial braid angles swept, 5–50° (the captions give no range; a muscle stops contracting
/// at 54.7°).
fn braid_angles(ctx: &FigureCtx) -> impl Iterator<Item = f64> {
    linspace(5.0 * units::DEG, 50.0 * units::DEG, ctx.resolution(10, 91))
}

/// The muscle of `params` with initial braid angle `alpha0_rad`.
fn at_angle(params: &FamParams, alpha0_rad: f64) -> Result<Fam, XtaskError> {
    let mut params = params.clone();
    params.geometry.initial_braid_angle_rad = alpha0_rad;
    Ok(Fam::new(params)?)
}

/// Free strain at `p`, or 0 where the muscle makes no net force at rest (at or below its
/// threshold pressure), so it does not contract.
fn free_strain_or_zero(fam: &Fam, p: f64) -> Result<f64, XtaskError> {
    match QuasiStaticActuator::new(fam.force_law(), None).free_strain(p) {
        Ok(eps) => Ok(eps),
        Err(EvalError::NoSolution { .. }) if fam.force_law().force_n(0.0, p)? <= 0.0 => Ok(0.0),
        Err(e) => Err(e.into()),
    }
}

/// Fig. 22: free strain against initial braid angle for bladder thicknesses 0.5, 1, 2 and 3 mm
/// (one table each), r0 = 6 mm, at pressures of 250–500 kPa.
pub(crate) fn fig22(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let pressures_kpa = [250.0, 300.0, 350.0, 400.0, 450.0, 500.0];
    let columns = [
        Signal::new("initial_braid_angle", "rad"),
        Signal::new("free_strain_250kpa", "-"),
        Signal::new("free_strain_300kpa", "-"),
        Signal::new("free_strain_350kpa", "-"),
        Signal::new("free_strain_400kpa", "-"),
        Signal::new("free_strain_450kpa", "-"),
        Signal::new("free_strain_500kpa", "-"),
    ];
    let reference_angle = 25.0 * units::DEG;
    let mut tables: Vec<Vec<Vec<f64>>> = Vec::new();
    let mut at_reference = Vec::new();
    for (tag, file) in BLADDERS {
        let params: FamParams = load_params(ctx, &format!("muscle_{tag}"), file)?;
        let mut rows = Vec::new();
        for alpha0 in braid_angles(ctx) {
            let fam = at_angle(&params, alpha0)?;
            let mut row = vec![alpha0];
            for p_kpa in pressures_kpa {
                row.push(free_strain_or_zero(&fam, p_kpa * units::KPA)?);
            }
            rows.push(row);
        }
        ctx.table(&format!("bladder_{tag}"), &columns, &rows)?;
        tables.push(rows);
        let fam = at_angle(&params, reference_angle)?;
        let reference = free_strain_or_zero(&fam, SOURCE_PRESSURE_PA)?;
        at_reference.push(reference);
        ctx.value(&format!("free_strain_450kpa_25deg_{tag}"), "-", reference)?;
        ctx.value(
            &format!("threshold_pressure_25deg_{tag}"),
            "Pa",
            fam.threshold_pressure_pa(),
        )?;
    }
    ctx.note(
        "free strain 0 means the muscle does not contract: the pressure is at or below its \
         threshold. Model E1 (thin-walled Hookean bladder, hoop prestrain 0.15), parameters \
         assumed as documented in the parameter files",
    );
    // T22: free strain never rises with thickness, at any angle and pressure of the tables.
    let mut rises = 0;
    for pair in tables.windows(2) {
        for (thin, thick) in pair[0].iter().zip(&pair[1]) {
            rises += thin[1..]
                .iter()
                .zip(&thick[1..])
                .filter(|(a, b)| b > a)
                .count();
        }
    }
    let ratio = at_reference[3] / at_reference[0];
    ctx.claim(Claim {
        id: "T22",
        text: "thicker bladders make elastic effects dominate free strain (t 0.5-3 mm, r0 6 mm, \
               250-500 kPa)",
        dissertation_value: None,
        model_value: Some(ratio),
        unit: "-",
        criterion: format!(
            "free strain does not rise with thickness at any tabulated angle and pressure \
             ({rises} rises found) and the 3 mm free strain at 450 kPa, 25 deg is below the \
             0.5 mm one (model_value is their ratio)"
        ),
        verdict: Verdict::of(rises == 0 && ratio < 1.0),
        calibrated: false,
        basis: "assumed bladder parameters (Table 4 missing): data/params/ch3_fam_t*.json, model E1",
    })?;
    Ok(())
}

/// Fig. 23: free strain against initial braid angle at 450 kPa, r0 = 6 mm: the ideal muscle
/// against the elastic (non-ideal) muscle with 2 and 3 mm bladders.
pub(crate) fn fig23(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let thick: [FamParams; 2] = [
        load_params(ctx, "muscle_2mm", "ch3_fam_t2mm.json")?,
        load_params(ctx, "muscle_3mm", "ch3_fam_t3mm.json")?,
    ];
    let mut ideal_params = thick[0].clone();
    ideal_params.force_law = ForceLawParams::Ideal;
    let mut rows = Vec::new();
    let mut worst_ratio = 0.0_f64;
    for alpha0 in braid_angles(ctx) {
        let ideal = at_angle(&ideal_params, alpha0)?;
        let ideal_free = free_strain_or_zero(&ideal, SOURCE_PRESSURE_PA)?;
        let mut row = vec![alpha0, ideal_free];
        for params in &thick {
            let eps = free_strain_or_zero(&at_angle(params, alpha0)?, SOURCE_PRESSURE_PA)?;
            worst_ratio = worst_ratio.max(eps / ideal_free);
            row.push(eps);
        }
        rows.push(row);
    }
    ctx.table(
        "free_strain_450kpa",
        &[
            Signal::new("initial_braid_angle", "rad"),
            Signal::new("free_strain_ideal", "-"),
            Signal::new("free_strain_elastic_2mm", "-"),
            Signal::new("free_strain_elastic_3mm", "-"),
        ],
        &rows,
    )?;
    ctx.value("max_ratio_elastic_to_ideal", "-", worst_ratio)?;
    ctx.claim(Claim {
        id: "T23",
        text: "non-ideal free strain is below ideal at 450 kPa for t = 2 and 3 mm, as a function \
               of the initial braid angle",
        dissertation_value: None,
        model_value: Some(worst_ratio),
        unit: "-",
        criterion: "largest ratio of elastic to ideal free strain over the swept angles (5-50 \
                    deg) is below 1 (model_value)"
            .to_owned(),
        verdict: Verdict::of(worst_ratio < 1.0),
        calibrated: false,
        basis: "assumed bladder parameters (Table 4 missing): data/params/ch3_fam_t2mm.json, \
                ch3_fam_t3mm.json, model E1",
    })?;
    ctx.note(format!(
        "claim T23 (non-ideal free strain below ideal for t = 2 and 3 mm at every angle): {}",
        if worst_ratio < 1.0 {
            "holds"
        } else {
            "does not hold"
        }
    ));
    Ok(())
}

/// Fig. 24: blocked force against initial braid angle at 450 kPa, r0 = 6 mm, for bladder
/// thicknesses of 0.5–3 mm: `F_bl = (P − P_th) π r0² (2 cot² α0 − 1)` above threshold.
pub(crate) fn fig24(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let mut params = Vec::new();
    for (tag, file) in BLADDERS {
        params.push(load_params::<FamParams>(
            ctx,
            &format!("muscle_{tag}"),
            file,
        )?);
    }
    let columns = [
        Signal::new("initial_braid_angle", "rad"),
        Signal::new("blocked_force_0p5mm", "N"),
        Signal::new("blocked_force_1mm", "N"),
        Signal::new("blocked_force_2mm", "N"),
        Signal::new("blocked_force_3mm", "N"),
    ];
    let mut rows = Vec::new();
    for alpha0 in braid_angles(ctx) {
        let mut row = vec![alpha0];
        for p in &params {
            row.push(
                at_angle(p, alpha0)?
                    .force_law()
                    .force_n(0.0, SOURCE_PRESSURE_PA)?,
            );
        }
        rows.push(row);
    }
    ctx.table("blocked_force_450kpa", &columns, &rows)?;
    ctx.note("blocked force 0 means the pressure is at or below the muscle's threshold");
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Recruitment bundles (Figs 21, 25-33): the two-unit PVR bundle and its SEMU.
