//! Chapter III figures: the elastic-bladder muscle of the recruitment bundles (model E1), and the
//! recruitment studies of `recruitment` (`Maps`, `CaseStudy`) assembled into figures.

use fam_model::{Fam, FamParams, ForceLaw, ForceLawParams, QuasiStaticActuator};
use recruitment::{
    Bundle, BundleParams, CaseStudy, Maps, MissionSettings, OperatingEfficiency, OperatingPoint,
    SemuSizing, UnitRegime, high_threshold_unit,
};
use sim_core::{EvalError, Signal, units};

use super::inputs::{linspace, load_params};
use super::{Claim, FigureCtx, Verdict};
use crate::XtaskError;

/// Source pressure of the Chapter III bundles, 450 kPa (Figs 23, 24, 26 captions) \[Pa\].
const SOURCE_PRESSURE_PA: f64 = 450.0e3;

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

/// Strain at which the figures quote "the" lag pressure of the bundle (the Fig 25c strain;
/// the lag pressure depends on strain, the captions give one curve) [-].
const LAG_STRAIN: f64 = 0.05;

/// Parameter basis of every recruitment claim.
const RECRUITMENT_BASIS: &str = "assumed parameters (Tables 4 and 5 are missing): \
    data/params/ch3_pvr_bundle.json, ch3_case_study.json; elastic-bladder model E1 with the \
    slack-braid lag model of the recruitment crate, which departs from the reconstruction \
    note's resisting (contact-at-threshold) lag and decides the T24/T25 verdicts; nothing \
    calibrated";

/// The Chapter III PVR bundle, recorded as input `bundle`.
fn pvr_bundle(ctx: &mut FigureCtx) -> Result<Bundle, XtaskError> {
    let params: BundleParams = load_params(ctx, "bundle", "ch3_pvr_bundle.json")?;
    Ok(Bundle::new(params)?)
}

/// The SEMU of the bundle at the source pressure, with its solved geometry recorded.
fn semu(ctx: &mut FigureCtx, bundle: &Bundle) -> Result<SemuSizing, XtaskError> {
    let sizing = bundle
        .single_equivalent(SOURCE_PRESSURE_PA)
        .map_err(XtaskError::model)?;
    record_semu(ctx, &sizing)?;
    Ok(sizing)
}

/// Records the solved SEMU geometry.
fn record_semu(ctx: &mut FigureCtx, sizing: &SemuSizing) -> Result<(), XtaskError> {
    ctx.value(
        "semu_initial_braid_radius",
        "m",
        sizing.muscle.geometry.initial_braid_radius_m,
    )?;
    ctx.value(
        "semu_initial_braid_angle",
        "rad",
        sizing.muscle.geometry.initial_braid_angle_rad,
    )
}

/// Thresholds and the lag pressure at [`LAG_STRAIN`], recorded as values.
struct Pressures {
    threshold_low_pa: f64,
    threshold_high_pa: f64,
    lag_pa: f64,
}

fn pressures(ctx: &mut FigureCtx, bundle: &Bundle) -> Result<Pressures, XtaskError> {
    let th = bundle.threshold_pressures_pa();
    let out = Pressures {
        threshold_low_pa: th.iter().copied().fold(f64::INFINITY, f64::min),
        threshold_high_pa: th[high_threshold_unit(bundle)],
        lag_pa: bundle.lag_pressure_pa(LAG_STRAIN)?,
    };
    ctx.value("threshold_pressure_ltpmu", "Pa", out.threshold_low_pa)?;
    ctx.value("threshold_pressure_htpmu", "Pa", out.threshold_high_pa)?;
    ctx.value("lag_pressure_at_0p05_strain", "Pa", out.lag_pa)?;
    Ok(out)
}

/// Fig. 21 (model curves only): PVR bundle and HTPMU force against strain at four staged
/// pressures: below the HTPMU threshold, between threshold and lag, at lag, above lag.
pub(crate) fn fig21(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let bundle = pvr_bundle(ctx)?;
    let pr = pressures(ctx, &bundle)?;
    let high = high_threshold_unit(&bundle);
    let stages = [
        0.5 * (pr.threshold_low_pa + pr.threshold_high_pa),
        0.5 * (pr.threshold_high_pa + pr.lag_pa),
        pr.lag_pa,
        SOURCE_PRESSURE_PA,
    ];
    let mut rows = Vec::new();
    for eps in linspace(0.0, 0.3, ctx.resolution(7, 121)) {
        let mut row = vec![eps];
        let mut htpmu = Vec::new();
        for p in stages {
            let e = bundle.evaluate_pvr(eps, p)?;
            row.push(e.force_n);
            htpmu.push(e.units[high].force_n);
        }
        row.extend(htpmu);
        rows.push(row);
    }
    ctx.table(
        "force_strain",
        &[
            Signal::new("strain", "-"),
            Signal::new("bundle_force_below_threshold", "N"),
            Signal::new("bundle_force_below_lag", "N"),
            Signal::new("bundle_force_at_lag", "N"),
            Signal::new("bundle_force_above_lag", "N"),
            Signal::new("htpmu_force_below_threshold", "N"),
            Signal::new("htpmu_force_below_lag", "N"),
            Signal::new("htpmu_force_at_lag", "N"),
            Signal::new("htpmu_force_above_lag", "N"),
        ],
        &rows,
    )?;
    for (name, p) in ["below_threshold", "below_lag", "at_lag", "above_lag"]
        .iter()
        .zip(stages)
    {
        ctx.value(&format!("stage_pressure_{name}"), "Pa", p)?;
    }
    ctx.note(
        "model curves only: the experimental curves of Fig 21 are not reproduced. Stages: \
         midway between the two thresholds; midway between the HTPMU threshold and the lag \
         pressure at 0.05 strain; that lag pressure; the 450 kPa source",
    );
    Ok(())
}

/// Fig. 25: PVR normalised force (by the blocked force at the source) (a) against strain at
/// the source pressure, the HTPMU threshold and the lag pressure; (b) against normalised
/// pressure when blocked; (c) against normalised pressure at 0.05 strain.
pub(crate) fn fig25(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let bundle = pvr_bundle(ctx)?;
    let pr = pressures(ctx, &bundle)?;
    let all = bundle.all_recruited();
    let f_bl = bundle.blocked_force_n(&all, SOURCE_PRESSURE_PA)?;
    let free = bundle.free_strain(&all, SOURCE_PRESSURE_PA)?;
    ctx.value("blocked_force_source", "N", f_bl)?;
    ctx.value("free_strain_source", "-", free)?;
    let mut rows = Vec::new();
    for eps in linspace(0.0, free, ctx.resolution(7, 121)) {
        let mut row = vec![eps];
        for p in [SOURCE_PRESSURE_PA, pr.threshold_high_pa, pr.lag_pa] {
            row.push(bundle.evaluate_pvr(eps, p)?.force_n / f_bl);
        }
        rows.push(row);
    }
    ctx.table(
        "a_force_strain",
        &[
            Signal::new("strain", "-"),
            Signal::new("normalised_force_source", "-"),
            Signal::new("normalised_force_htpmu_threshold", "-"),
            Signal::new("normalised_force_lag", "-"),
        ],
        &rows,
    )?;
    for (name, eps) in [
        ("b_force_pressure_blocked", 0.0),
        ("c_force_pressure_strain_0p05", LAG_STRAIN),
    ] {
        let mut rows = Vec::new();
        for q in linspace(0.0, 1.0, ctx.resolution(11, 181)) {
            let e = bundle.evaluate_pvr(eps, q * SOURCE_PRESSURE_PA)?;
            rows.push([q, e.force_n / f_bl]);
        }
        ctx.table(
            name,
            &[
                Signal::new("normalised_pressure", "-"),
                Signal::new("normalised_force", "-"),
            ],
            &rows,
        )?;
    }
    ctx.note(
        "the lag pressure depends on strain; the single lag curve of panel (a) uses the lag \
         pressure at 0.05 strain (panel c), where the force-pressure slope changes a second time",
    );
    Ok(())
}

/// The PVR bundle, its pressures and SEMU (recorded as inputs and values, in this order), and
/// both actuators' efficiency maps over the (force, stroke) grid of Figs 26-27
/// ([`recruitment::Maps`]).
fn maps(ctx: &mut FigureCtx) -> Result<(Maps, Pressures), XtaskError> {
    let bundle = pvr_bundle(ctx)?;
    let pr = pressures(ctx, &bundle)?;
    let n = ctx.resolution(5, 40);
    let maps = Maps::new(bundle, SOURCE_PRESSURE_PA, n).map_err(XtaskError::model)?;
    record_semu(ctx, &maps.sizing)?;
    Ok((maps, pr))
}

fn map_rows(forces: &[f64], strokes: &[f64], map: &[Option<OperatingEfficiency>]) -> Vec<[f64; 6]> {
    let mut rows = Vec::new();
    for (i, &f) in forces.iter().enumerate() {
        for (j, &x) in strokes.iter().enumerate() {
            if let Some(e) = map[i * strokes.len() + j] {
                rows.push([
                    x,
                    f,
                    e.required_pressure_pa,
                    e.volume_m3,
                    e.throttled_efficiency,
                    e.integral_efficiency,
                ]);
            }
        }
    }
    rows
}

const MAP_COLUMNS: [(&str, &str); 6] = [
    ("stroke", "m"),
    ("force", "N"),
    ("required_pressure", "Pa"),
    ("volume", "m^3"),
    ("efficiency_throttled", "-"),
    ("efficiency_integral", "-"),
];

/// Fig. 26: actuator efficiency over force-stroke space for (a) the 2-MU PVR bundle and (b)
/// its SEMU (same blocked force and free stroke at 450 kPa). Claim T24.
pub(crate) fn fig26(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let (m, pr) = maps(ctx)?;
    let (pvr, single) = (&m.pvr, &m.single);
    let columns: Vec<Signal> = MAP_COLUMNS
        .iter()
        .map(|&(n, u)| Signal::new(n, u))
        .collect();
    ctx.table("a_pvr", &columns, &map_rows(&m.forces, &m.strokes, pvr))?;
    ctx.table("b_semu", &columns, &map_rows(&m.forces, &m.strokes, single))?;
    // T24: compare where both reach, split by the HTPMU's regime at the PVR operating point.
    let (mut below, mut below_better, mut lag, mut lag_worse) = (0, 0, 0, 0);
    for p in m.both_reach().map_err(XtaskError::model)? {
        let better = p.pvr.throttled_efficiency > p.semu.throttled_efficiency;
        match p.htpmu {
            UnitRegime::BelowThreshold => {
                below += 1;
                below_better += usize::from(better);
            }
            UnitRegime::Lag => {
                lag += 1;
                lag_worse += usize::from(!better);
            }
            UnitRegime::Engaged => {}
        }
    }
    let peak = |m: &[Option<OperatingEfficiency>]| {
        m.iter()
            .flatten()
            .map(|e| e.throttled_efficiency)
            .fold(0.0, f64::max)
    };
    ctx.value("peak_efficiency_throttled_pvr", "-", peak(pvr))?;
    ctx.value("peak_efficiency_throttled_semu", "-", peak(single))?;
    let holds = below > 0 && lag > 0 && below_better == below && lag_worse == lag;
    ctx.claim(Claim {
        id: "T24",
        text: "PVR efficiency is reduced between P_th,HTPMU and P_lag and raised in the \
               low-force/low-stroke region, compared with the SEMU (same blocked force and free \
               stroke at 450 kPa)",
        dissertation_value: None,
        model_value: Some(if lag > 0 {
            lag_worse as f64 / lag as f64
        } else {
            0.0
        }),
        unit: "-",
        criterion: format!(
            "throttled efficiency on the grid points both reach: PVR above SEMU at every point \
             where the HTPMU is below threshold ({below_better} of {below}) and below SEMU at \
             every point where it is in lag ({lag_worse} of {lag}; model_value is this \
             share); HTPMU threshold {:.0} Pa",
            pr.threshold_high_pa
        ),
        verdict: Verdict::of(holds),
        calibrated: false,
        basis: RECRUITMENT_BASIS,
    })?;
    ctx.note(
        "rows list only operating points the actuator reaches at the 450 kPa source; \
         efficiency_throttled = F x / (P_source dV), efficiency_integral = F x / int P dV",
    );
    Ok(())
}

/// Fig. 27: PVR − SEMU efficiency difference over the same force-stroke space, and along the
/// operating points whose PVR pressure is exactly the HTPMU threshold. Claim T25.
pub(crate) fn fig27(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let (m, pr) = maps(ctx)?;
    let (bundle, pr, sizing) = (&m.bundle, &pr, &m.sizing);
    let l0 = bundle.initial_length_m();
    let mut rows = Vec::new();
    let (mut below, mut below_better) = (0, 0);
    for p in m.both_reach().map_err(XtaskError::model)? {
        let (a, b) = (p.pvr, p.semu);
        let code = match p.htpmu {
            UnitRegime::BelowThreshold => {
                below += 1;
                below_better += usize::from(a.throttled_efficiency > b.throttled_efficiency);
                0.0
            }
            UnitRegime::Lag => 1.0,
            UnitRegime::Engaged => 2.0,
        };
        rows.push([
            p.stroke_m,
            p.force_n,
            a.throttled_efficiency - b.throttled_efficiency,
            a.integral_efficiency - b.integral_efficiency,
            code,
        ]);
    }
    ctx.table(
        "difference",
        &[
            Signal::new("stroke", "m"),
            Signal::new("force", "N"),
            Signal::new("efficiency_difference_throttled", "-"),
            Signal::new("efficiency_difference_integral", "-"),
            Signal::new("htpmu_regime", "-"),
        ],
        &rows,
    )?;
    // Along P_req,PVR = P_th,HTPMU: the load the bundle holds at that pressure at each stroke.
    let mut line = Vec::new();
    let all = bundle.all_recruited();
    let x_free = bundle.free_strain(&all, SOURCE_PRESSURE_PA)? * l0;
    for x in linspace(0.025 * x_free, 0.975 * x_free, ctx.resolution(5, 60)) {
        let force_n = bundle.evaluate_pvr(x / l0, pr.threshold_high_pa)?.force_n;
        if force_n <= 0.0 {
            continue;
        }
        let point = OperatingPoint {
            force_n,
            stroke_m: x,
        };
        let a = bundle.operating_efficiency(&all, point, SOURCE_PRESSURE_PA)?;
        let s_all = sizing.bundle.all_recruited();
        match sizing
            .bundle
            .operating_efficiency(&s_all, point, SOURCE_PRESSURE_PA)
        {
            Ok(b) => line.push([
                x,
                force_n,
                a.throttled_efficiency - b.throttled_efficiency,
                a.integral_efficiency - b.integral_efficiency,
            ]),
            Err(EvalError::NoSolution { .. }) => {}
            Err(e) => return Err(e.into()),
        }
    }
    ctx.table(
        "at_htpmu_threshold",
        &[
            Signal::new("stroke", "m"),
            Signal::new("force", "N"),
            Signal::new("efficiency_difference_throttled", "-"),
            Signal::new("efficiency_difference_integral", "-"),
        ],
        &line,
    )?;
    let worst = line.iter().map(|r| r[2].abs()).fold(0.0, f64::max);
    let least = line
        .iter()
        .map(|r| r[2].abs())
        .fold(f64::INFINITY, f64::min);
    ctx.value("max_abs_difference_at_htpmu_threshold", "-", worst)?;
    let holds = below > 0 && below_better == below && worst <= 0.01;
    ctx.claim(Claim {
        id: "T25",
        text: "PVR - SEMU efficiency difference: PVR is better below P_th,HTPM (the HTPMU uses \
               no volume) and the difference is zero at P_th,HTPM",
        dissertation_value: Some(0.0),
        model_value: Some(worst),
        unit: "-",
        criterion: format!(
            "throttled efficiency: PVR better at every grid point below the HTPMU threshold \
             ({below_better} of {below}) and |difference| <= 0.01 along the operating points \
             whose PVR pressure is the HTPMU threshold ({:.0} Pa); there |difference| ranges \
             over [{least:.4}, {worst:.4}] (model_value is the largest)",
            pr.threshold_high_pa
        ),
        verdict: Verdict::of(holds),
        calibrated: false,
        basis: RECRUITMENT_BASIS,
    })?;
    ctx.note("htpmu_regime: 0 below threshold, 1 lag (pressurised, braid slack), 2 engaged");
    Ok(())
}

/// Fig. 28: PVR bundle force against strain at the source pressure (with each unit's share),
/// the HTPMU threshold and the lag pressure.
pub(crate) fn fig28(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let bundle = pvr_bundle(ctx)?;
    let pr = pressures(ctx, &bundle)?;
    let high = high_threshold_unit(&bundle);
    let low = bundle.lowest_threshold_unit();
    let all = bundle.all_recruited();
    let free = bundle.free_strain(&all, SOURCE_PRESSURE_PA)?;
    let mut rows = Vec::new();
    for eps in linspace(0.0, free, ctx.resolution(7, 121)) {
        let source = bundle.evaluate_pvr(eps, SOURCE_PRESSURE_PA)?;
        rows.push([
            eps,
            source.force_n,
            source.units[low].force_n,
            source.units[high].force_n,
            bundle.evaluate_pvr(eps, pr.threshold_high_pa)?.force_n,
            bundle.evaluate_pvr(eps, pr.lag_pa)?.force_n,
        ]);
    }
    ctx.table(
        "force_strain",
        &[
            Signal::new("strain", "-"),
            Signal::new("bundle_force_source", "N"),
            Signal::new("ltpmu_force_source", "N"),
            Signal::new("htpmu_force_source", "N"),
            Signal::new("bundle_force_htpmu_threshold", "N"),
            Signal::new("bundle_force_lag", "N"),
        ],
        &rows,
    )?;
    let free_high = bundle.units()[high]
        .muscle()
        .quasi_static(fam_model::QuasiStaticRegime::Static)
        .free_strain(SOURCE_PRESSURE_PA)?;
    ctx.value("htpmu_free_strain_source", "-", free_high)?;
    ctx.note("past the HTPMU's own free strain its braid is slack (lag model): it adds no force");
    Ok(())
}

/// Table 5 as assumed in `data/params/ch3_case_study.json`, recorded as input `case_study`, and
/// its three loads on `bundle` at the source pressure.
fn case_study(ctx: &mut FigureCtx, bundle: &Bundle) -> Result<(CaseStudy, [f64; 3]), XtaskError> {
    let case: CaseStudy = load_params(ctx, "case_study", "ch3_case_study.json")?;
    let loads = case
        .loads_n(bundle, SOURCE_PRESSURE_PA)
        .map_err(XtaskError::model)?;
    Ok((case, loads))
}

/// Fig. 29: constant-force actuation at the three case-study loads: applied pressure and
/// fluid volume against displacement for the PVR bundle and the SEMU. Claim T26.
pub(crate) fn fig29(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let bundle = pvr_bundle(ctx)?;
    let sizing = semu(ctx, &bundle)?;
    let (_, loads) = case_study(ctx, &bundle)?;
    let (all, s_all) = (bundle.all_recruited(), sizing.bundle.all_recruited());
    let l0 = bundle.initial_length_m();
    let mut x_max = Vec::new();
    let mut semu_less_at_light_large = false;
    let mut semu_less_at_high = true;
    let mut pvr_less_at_light_small = true;
    for (k, &load) in loads.iter().enumerate() {
        let x_pvr = bundle.max_strain_under_load(load, &all, SOURCE_PRESSURE_PA)? * l0;
        let x_semu = sizing
            .bundle
            .max_strain_under_load(load, &s_all, SOURCE_PRESSURE_PA)?
            * l0;
        ctx.value(&format!("max_displacement_pvr_load_{}", k + 1), "m", x_pvr)?;
        ctx.value(
            &format!("max_displacement_semu_load_{}", k + 1),
            "m",
            x_semu,
        )?;
        x_max.push((x_pvr, x_semu));
        let mut rows = Vec::new();
        let n = ctx.resolution(6, 81);
        for (i, x) in linspace(0.0, x_pvr.min(x_semu), n).enumerate() {
            let x = if i + 1 == n { x * (1.0 - 1e-9) } else { x };
            let p_pvr = bundle.required_pressure_pa(x / l0, load, &all, SOURCE_PRESSURE_PA)?;
            let v_pvr = bundle.evaluate_pvr(x / l0, p_pvr)?.volume_m3;
            let p_semu =
                sizing
                    .bundle
                    .required_pressure_pa(x / l0, load, &s_all, SOURCE_PRESSURE_PA)?;
            let v_semu = sizing.bundle.evaluate_pvr(x / l0, p_semu)?.volume_m3;
            if i > 0 {
                if k == 2 {
                    semu_less_at_high &= v_semu <= v_pvr;
                }
                if k == 0 && x <= 0.02 * l0 {
                    pvr_less_at_light_small &= v_pvr < v_semu;
                }
                if k == 0 {
                    // Ends at the largest displacement of the light load.
                    semu_less_at_light_large = v_semu <= v_pvr;
                }
            }
            rows.push([x, p_pvr, v_pvr, p_semu, v_semu]);
        }
        ctx.table(
            &format!("load_{}", k + 1),
            &[
                Signal::new("displacement", "m"),
                Signal::new("pressure_pvr", "Pa"),
                Signal::new("volume_pvr", "m^3"),
                Signal::new("pressure_semu", "Pa"),
                Signal::new("volume_semu", "m^3"),
            ],
            &rows,
        )?;
        ctx.value(&format!("load_{}", k + 1), "N", load)?;
    }
    let falls = x_max.windows(2).all(|w| w[1].0 < w[0].0 && w[1].1 < w[0].1);
    let holds = falls && semu_less_at_high && pvr_less_at_light_small && semu_less_at_light_large;
    ctx.claim(Claim {
        id: "T26",
        text: "maximum displacement falls as load rises; at high loads the SEMU always uses \
               less fluid; at light loads and small displacements the PVR always uses less",
        dissertation_value: None,
        model_value: Some(x_max[0].0),
        unit: "m",
        criterion: format!(
            "max displacement falls with load for both ({falls}; PVR {:?} m, SEMU {:?} m; \
             model_value is the PVR's at the light load); SEMU volume <= PVR volume at every \
             displacement of the high load ({semu_less_at_high}); PVR volume < SEMU volume at \
             the light load for displacements up to 2 % strain ({pvr_less_at_light_small}); \
             and, since the claim limits the PVR's advantage to small displacements, SEMU volume \
             <= PVR volume at the light load's largest displacement ({semu_less_at_light_large})",
            x_max.iter().map(|x| x.0).collect::<Vec<_>>(),
            x_max.iter().map(|x| x.1).collect::<Vec<_>>()
        ),
        verdict: Verdict::of(holds),
        calibrated: false,
        basis: RECRUITMENT_BASIS,
    })?;
    ctx.note("each table runs to the smaller of the two maximum displacements under that load");
    Ok(())
}

/// The inverse dynamics of one five-cycle mission for the PVR bundle and the SEMU: a history
/// table and a per-cycle table.
fn mission_figure(ctx: &mut FigureCtx, varying_load: bool) -> Result<(), XtaskError> {
    let bundle = pvr_bundle(ctx)?;
    let sizing = semu(ctx, &bundle)?;
    let (case, _) = case_study(ctx, &bundle)?;
    let cycles = case
        .mission(&bundle, SOURCE_PRESSURE_PA, varying_load)
        .map_err(XtaskError::model)?;
    let settings = MissionSettings {
        source_pressure_pa: SOURCE_PRESSURE_PA,
        cycle_period_s: case.cycle_period_s,
        samples_per_cycle: ctx.resolution(8, case.samples_per_cycle),
    };
    let pvr = bundle.inverse_dynamics(&bundle.all_recruited(), &cycles, &settings)?;
    let single =
        sizing
            .bundle
            .inverse_dynamics(&sizing.bundle.all_recruited(), &cycles, &settings)?;
    let rows: Vec<[f64; 7]> = pvr
        .history
        .iter()
        .zip(&single.history)
        .map(|(a, b)| {
            [
                a.time_s,
                a.stroke_m,
                a.load_n,
                a.pressure_pa,
                b.pressure_pa,
                a.consumed_volume_m3,
                b.consumed_volume_m3,
            ]
        })
        .collect();
    ctx.table(
        "history",
        &[
            Signal::new("time", "s"),
            Signal::new("displacement", "m"),
            Signal::new("load", "N"),
            Signal::new("pressure_pvr", "Pa"),
            Signal::new("pressure_semu", "Pa"),
            Signal::new("consumed_volume_pvr", "m^3"),
            Signal::new("consumed_volume_semu", "m^3"),
        ],
        &rows,
    )?;
    let rows: Vec<[f64; 7]> = pvr
        .cycles
        .iter()
        .zip(&single.cycles)
        .enumerate()
        .map(|(k, (a, b))| {
            [
                (k + 1) as f64,
                a.cycle.load_n,
                a.cycle.stroke_m,
                a.volume_m3,
                b.volume_m3,
                a.output_work_j / a.source_energy_j,
                b.output_work_j / b.source_energy_j,
            ]
        })
        .collect();
    ctx.table(
        "cycles",
        &[
            Signal::new("cycle", "-"),
            Signal::new("load", "N"),
            Signal::new("stroke", "m"),
            Signal::new("volume_pvr", "m^3"),
            Signal::new("volume_semu", "m^3"),
            Signal::new("efficiency_throttled_pvr", "-"),
            Signal::new("efficiency_throttled_semu", "-"),
        ],
        &rows,
    )?;
    ctx.value(
        "mission_efficiency_throttled_pvr",
        "-",
        pvr.throttled_efficiency,
    )?;
    ctx.value(
        "mission_efficiency_throttled_semu",
        "-",
        single.throttled_efficiency,
    )?;
    ctx.value(
        "mission_efficiency_integral_pvr",
        "-",
        pvr.integral_efficiency,
    )?;
    ctx.value(
        "mission_efficiency_integral_semu",
        "-",
        single.integral_efficiency,
    )?;
    ctx.note(
        "quasi-static inverse dynamics: fluid drawn on each up-stroke is vented on the way down",
    );
    Ok(())
}

/// Fig. 30: five cycles at the low load with varying displacement, PVR vs SEMU.
pub(crate) fn fig30(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    mission_figure(ctx, false)
}

/// Fig. 31: five cycles at the low displacement with varying load, PVR vs SEMU.
pub(crate) fn fig31(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    mission_figure(ctx, true)
}

/// Fig. 32: the case-study load and displacement points in the force-stroke plane, with the
/// PVR and SEMU reach at the source pressure.
pub(crate) fn fig32(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let bundle = pvr_bundle(ctx)?;
    let sizing = semu(ctx, &bundle)?;
    let (case, loads) = case_study(ctx, &bundle)?;
    let l0 = bundle.initial_length_m();
    let mut points = Vec::new();
    for &strain in &case.strains {
        points.push([strain * l0, loads[0]]);
    }
    for &load in &loads[1..] {
        points.push([case.strains[0] * l0, load]);
    }
    ctx.table(
        "selection_points",
        &[Signal::new("stroke", "m"), Signal::new("force", "N")],
        &points,
    )?;
    let free = bundle.free_strain(&bundle.all_recruited(), SOURCE_PRESSURE_PA)?;
    let mut rows = Vec::new();
    for eps in linspace(0.0, free, ctx.resolution(7, 121)) {
        rows.push([
            eps * l0,
            bundle.evaluate_pvr(eps, SOURCE_PRESSURE_PA)?.force_n,
            sizing.bundle.evaluate_pvr(eps, SOURCE_PRESSURE_PA)?.force_n,
        ]);
    }
    ctx.table(
        "reach_at_source",
        &[
            Signal::new("stroke", "m"),
            Signal::new("max_force_pvr", "N"),
            Signal::new("max_force_semu", "N"),
        ],
        &rows,
    )?;
    ctx.note("selection points: low load at the three strains, then the low strain at the mid and high loads (assumed Table 5)");
    Ok(())
}

/// Fig. 33: mission efficiency against the percentage of cycles at the higher displacement
/// (low load) or the higher load (low displacement), PVR vs SEMU. Claim T27.
pub(crate) fn fig33(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let bundle = pvr_bundle(ctx)?;
    let sizing = semu(ctx, &bundle)?;
    let (case, loads) = case_study(ctx, &bundle)?;
    let l0 = bundle.initial_length_m();
    // (work, source energy) of one cycle at (load, strain) for each actuator.
    let cycle = |b: &Bundle, load: f64, strain: f64| -> Result<(f64, f64), XtaskError> {
        let e = b.operating_efficiency(
            &b.all_recruited(),
            OperatingPoint {
                force_n: load,
                stroke_m: strain * l0,
            },
            SOURCE_PRESSURE_PA,
        )?;
        Ok((e.output_work_j, SOURCE_PRESSURE_PA * e.volume_m3))
    };
    let low = (loads[0], case.strains[0]);
    let sweeps = [(loads[0], case.strains[2]), (loads[2], case.strains[0])];
    let mut pairs = Vec::new();
    for b in [&bundle, &sizing.bundle] {
        let base = cycle(b, low.0, low.1)?;
        for &(load, strain) in &sweeps {
            pairs.push((base, cycle(b, load, strain)?));
        }
    }
    let mix = |(lo, hi): ((f64, f64), (f64, f64)), share: f64| {
        ((1.0 - share) * lo.0 + share * hi.0) / ((1.0 - share) * lo.1 + share * hi.1)
    };
    let mut rows = Vec::new();
    for percent in linspace(0.0, 100.0, ctx.resolution(6, 101)) {
        let s = percent / 100.0;
        rows.push([
            percent,
            mix(pairs[0], s),
            mix(pairs[2], s),
            mix(pairs[1], s),
            mix(pairs[3], s),
        ]);
    }
    ctx.table(
        "mission_efficiency",
        &[
            Signal::new("high_cycle_percentage", "%"),
            Signal::new("efficiency_pvr_high_displacement", "-"),
            Signal::new("efficiency_semu_high_displacement", "-"),
            Signal::new("efficiency_pvr_high_load", "-"),
            Signal::new("efficiency_semu_high_load", "-"),
        ],
        &rows,
    )?;
    // Crossover share where the PVR stops being better, per sweep (100 if never).
    let crossover = |pvr: ((f64, f64), (f64, f64)), semu: ((f64, f64), (f64, f64))| {
        (0..=1000)
            .map(|i| i as f64 / 1000.0)
            .find(|&s| mix(pvr, s) <= mix(semu, s))
            .map_or(100.0, |s| 100.0 * s)
    };
    let cross_disp = crossover(pairs[0], pairs[2]);
    let cross_load = crossover(pairs[1], pairs[3]);
    ctx.value(
        "pvr_advantage_ends_high_displacement_percent",
        "%",
        cross_disp,
    )?;
    ctx.value("pvr_advantage_ends_high_load_percent", "%", cross_load)?;
    let pvr_better_at =
        |s: f64| mix(pairs[0], s) > mix(pairs[2], s) && mix(pairs[1], s) > mix(pairs[3], s);
    // "Mostly low, occasionally high": the PVR must win with few high cycles and lose its
    // advantage before high cycles are all there is, in each sweep.
    let holds =
        pvr_better_at(0.0) && pvr_better_at(0.2) && cross_disp < 100.0 && cross_load < 100.0;
    ctx.claim(Claim {
        id: "T27",
        text: "PVR is advantageous for systems mostly at low load and low stroke that \
               occasionally need large stroke and/or force",
        dissertation_value: None,
        model_value: Some(cross_disp.min(cross_load)),
        unit: "%",
        criterion: format!(
            "throttled mission efficiency: PVR above SEMU with 0 % and 20 % (one cycle in five) \
             high cycles in both sweeps, and its advantage ends before 100 % in each; it ends at \
             {cross_disp} % high-displacement and {cross_load} % high-load cycles (model_value \
             is the smaller; 100 = never)"
        ),
        verdict: Verdict::of(holds),
        calibrated: false,
        basis: RECRUITMENT_BASIS,
    })?;
    Ok(())
}
