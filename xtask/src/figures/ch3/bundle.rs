//! Chapter III figures of the PVR bundle and its SEMU: force against strain and pressure
//! (Figs 21, 25, 28) and the efficiency maps (Figs 26–27, drawn as heatmaps).

use recruitment::{
    BothReach, LagModel, Maps, OperatingEfficiency, OperatingPoint, high_threshold_unit,
};
use sim_core::{EvalError, Signal, units};

use super::{
    LAG_STRAIN, Pressures, READINGS, RECRUITMENT_BASIS, SOURCE_PRESSURE_PA, pressures, pvr_bundle,
    reading_name, record_semu, under,
};
use crate::XtaskError;
use crate::figures::heatmap;
use crate::figures::inputs::linspace;
use crate::figures::{Claim, FigureCtx, Verdict};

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

/// The maps of Figs 26-27 under each reading, in the order of [`READINGS`].
type PerReading = Vec<(LagModel, Maps)>;

/// The PVR bundle's pressures (recorded as values) and, under each of [`READINGS`], the bundle,
/// its SEMU (geometry recorded, suffixed by the reading) and both actuators' efficiency maps
/// over the (force, stroke) grid of Figs 26-27 ([`recruitment::Maps`]); and the parameter
/// file's reading.
fn maps(ctx: &mut FigureCtx) -> Result<(PerReading, Pressures, LagModel), XtaskError> {
    let bundle = pvr_bundle(ctx)?;
    let pr = pressures(ctx, &bundle)?;
    let n = ctx.resolution(5, 40);
    let mut out = Vec::new();
    for reading in READINGS {
        let maps = Maps::new(under(&bundle, reading)?, SOURCE_PRESSURE_PA, n)
            .map_err(XtaskError::model)?;
        record_semu(ctx, &maps.sizing, Some(reading))?;
        out.push((reading, maps));
    }
    Ok((out, pr, bundle.lag_model()))
}

/// Where a PVR operating point lies against the HTPMU, by its required pressure: below the
/// HTPMU threshold, in the lag region (from the threshold up to the HTPMU's lag pressure
/// `P_lag(ε)` at the point's strain, the same pressures under either reading; the HTPMU is
/// slack there under the slack-braid reading and resists under the contact reading), or
/// above it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Region {
    BelowThreshold,
    Lag,
    AboveLag,
}

impl Region {
    fn of(m: &Maps, p: &BothReach) -> Result<Region, XtaskError> {
        let htpmu = &m.bundle.units()[high_threshold_unit(&m.bundle)];
        let strain = p.stroke_m / m.bundle.initial_length_m();
        let pressure = p.pvr.required_pressure_pa;
        Ok(if pressure < htpmu.threshold_pressure_pa() {
            Region::BelowThreshold
        } else if pressure < htpmu.engagement_pressure_pa(strain, LagModel::SlackBraid)? {
            Region::Lag
        } else {
            Region::AboveLag
        })
    }

    /// The code written in the tables' `htpmu_region` column.
    fn code(self) -> f64 {
        match self {
            Region::BelowThreshold => 0.0,
            Region::Lag => 1.0,
            Region::AboveLag => 2.0,
        }
    }
}

/// The points both actuators of `m` reach, each with its [`Region`].
fn regions(m: &Maps) -> Result<Vec<(BothReach, Region)>, XtaskError> {
    m.both_reach()
        .map_err(XtaskError::model)?
        .into_iter()
        .map(|p| Ok((p, Region::of(m, &p)?)))
        .collect()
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

/// A heatmap over the (stroke, force) grid of `m`: stroke in mm across, force up, `z(k)` of
/// grid point `k` (force-major, NaN blank: not reached at the source pressure), the largest
/// value marked, and optionally a 0/1 flag whose boundary is drawn.
fn force_stroke_map(
    m: &Maps,
    title: String,
    z_label: &str,
    optimum_label: &str,
    z: &dyn Fn(usize) -> f64,
    boundary: Option<(&dyn Fn(usize) -> f64, &str)>,
) -> heatmap::Heatmap {
    let n = m.strokes.len();
    let grid = |f: &dyn Fn(usize) -> f64| -> Vec<Vec<f64>> {
        (0..m.forces.len())
            .map(|i| (0..n).map(|j| f(i * n + j)).collect())
            .collect()
    };
    heatmap::Heatmap {
        title,
        x: heatmap::Axis {
            values: m.strokes.iter().map(|x| x / units::MM).collect(),
            label: "stroke [mm]".into(),
            log: false,
        },
        y: heatmap::Axis {
            values: m.forces.clone(),
            label: "force [N]".into(),
            log: false,
        },
        z_label: z_label.into(),
        z: grid(z),
        optimum_among: None,
        optimum_label: optimum_label.into(),
        boundary: boundary.map(|(f, label)| (grid(f), label.to_owned())),
        blank_label: Some(format!(
            "not reached at the {:.0} kPa source",
            SOURCE_PRESSURE_PA / units::KPA
        )),
    }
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
/// its SEMU (same blocked force and free stroke at 450 kPa), drawn under the parameter file's
/// lag reading. Claim T24 under both readings.
pub(crate) fn fig26(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let (all, pr, file_reading) = maps(ctx)?;
    let Some((_, m)) = all.iter().find(|(r, _)| *r == file_reading) else {
        return Err(XtaskError::Invalid(
            "fig26: the parameter file's lag reading is not one of the readings".into(),
        ));
    };
    let (pvr, single) = (&m.pvr, &m.single);
    let columns: Vec<Signal> = MAP_COLUMNS
        .iter()
        .map(|&(n, u)| Signal::new(n, u))
        .collect();
    for (name, map, what) in [
        ("a_pvr", pvr, "(a) 2-MU PVR bundle"),
        ("b_semu", single, "(b) its SEMU"),
    ] {
        let heat = force_stroke_map(
            m,
            format!("{what}: throttled actuator efficiency F x / (P_source dV)"),
            "throttled efficiency [-]",
            "best efficiency",
            &|k| map[k].map_or(f64::NAN, |e| e.throttled_efficiency),
            None,
        );
        ctx.table_drawn(
            name,
            &columns,
            &map_rows(&m.forces, &m.strokes, map),
            |path| heatmap::render(path, &heat),
        )?;
    }
    let peak = |m: &[Option<OperatingEfficiency>]| {
        m.iter()
            .flatten()
            .map(|e| e.throttled_efficiency)
            .fold(0.0, f64::max)
    };
    ctx.value("peak_efficiency_throttled_pvr", "-", peak(pvr))?;
    ctx.value("peak_efficiency_throttled_semu", "-", peak(single))?;
    for (reading, m) in &all {
        t24(ctx, *reading, m, &pr)?;
    }
    ctx.note(format!(
        "maps drawn under the parameter file's lag reading ({}); T24 is reported under both. \
         Rows list only operating points the actuator reaches at the 450 kPa source; \
         efficiency_throttled = F x / (P_source dV), efficiency_integral = F x / int P dV",
        reading_name(file_reading)
    ));
    Ok(())
}

/// Claim T24 under `reading`: on the grid points both reach, PVR better below the HTPMU
/// threshold and worse in the lag region.
fn t24(ctx: &mut FigureCtx, reading: LagModel, m: &Maps, pr: &Pressures) -> Result<(), XtaskError> {
    let (mut below, mut below_better, mut lag, mut lag_worse) = (0, 0, 0, 0);
    for (p, region) in regions(m)? {
        let better = p.pvr.throttled_efficiency > p.semu.throttled_efficiency;
        match region {
            Region::BelowThreshold => {
                below += 1;
                below_better += usize::from(better);
            }
            Region::Lag => {
                lag += 1;
                lag_worse += usize::from(!better);
            }
            Region::AboveLag => {}
        }
    }
    let holds = below > 0 && lag > 0 && below_better == below && lag_worse == lag;
    ctx.claim_under(
        reading_name(reading),
        Claim {
            id: "T24",
            text: "PVR efficiency is reduced between P_th,HTPMU and P_lag and raised in the \
                   low-force/low-stroke region, compared with the SEMU (same blocked force and \
                   free stroke at 450 kPa)",
            dissertation_value: None,
            model_value: Some(if lag > 0 {
                lag_worse as f64 / lag as f64
            } else {
                0.0
            }),
            unit: "-",
            criterion: format!(
                "throttled efficiency on the grid points both reach, by the PVR's required \
                 pressure: PVR above SEMU at every point below the HTPMU threshold \
                 ({below_better} of {below}) and below SEMU at every point from the threshold \
                 up to the HTPMU's lag pressure at the point's strain ({lag_worse} of {lag}; \
                 model_value is this share); HTPMU threshold {:.0} Pa; SEMU sized to this \
                 reading's bundle",
                pr.threshold_high_pa
            ),
            verdict: Verdict::of(holds),
            calibrated: false,
            basis: RECRUITMENT_BASIS,
        },
    )
}

/// Relative step of the load either side of the HTPMU threshold line at which T25 compares the
/// two actuators: small enough that a continuous difference moves by about 1e-6 of its slope
/// (the differences are of order 1e-2), large enough to be resolved by the required-pressure
/// solver (adjacent floating-point numbers).
const LINE_STEP: f64 = 1e-6;

/// Fig. 27: PVR − SEMU efficiency difference over the same force-stroke space under (a) the
/// slack-braid and (b) the contact-at-threshold reading of the lag regime, and across the line
/// of operating points whose PVR pressure is the HTPMU threshold. Claim T25 under both.
pub(crate) fn fig27(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let (all, pr, _) = maps(ctx)?;
    for (panel, (reading, m)) in ["a", "b"].iter().zip(&all) {
        let name = reading_name(*reading);
        let both = regions(m)?;
        let (mut below, mut below_better) = (0, 0);
        let n = m.strokes.len();
        let mut rows = Vec::new();
        let mut difference = vec![f64::NAN; m.forces.len() * n];
        let mut below_threshold = vec![0.0; m.forces.len() * n];
        for (p, region) in &both {
            let (a, b) = (p.pvr, p.semu);
            let diff = a.throttled_efficiency - b.throttled_efficiency;
            if *region == Region::BelowThreshold {
                below += 1;
                below_better += usize::from(diff > 0.0);
            }
            rows.push([
                p.stroke_m,
                p.force_n,
                diff,
                a.integral_efficiency - b.integral_efficiency,
                region.code(),
            ]);
            // The grid index of the point (the library keeps the grid's values).
            let i = m.forces.iter().position(|&f| f == p.force_n);
            let j = m.strokes.iter().position(|&x| x == p.stroke_m);
            if let (Some(i), Some(j)) = (i, j) {
                difference[i * n + j] = diff;
                below_threshold[i * n + j] = f64::from(u8::from(*region == Region::BelowThreshold));
            }
        }
        let heat = force_stroke_map(
            m,
            format!("({panel}) {name}: PVR bundle minus SEMU, throttled efficiency difference"),
            "efficiency difference [-]",
            "largest PVR advantage",
            &|k| difference[k],
            Some((
                &|k| below_threshold[k],
                "HTPMU threshold (the HTPMU draws no fluid on the low-force side)",
            )),
        );
        ctx.table_drawn(
            &format!("{panel}_difference_{name}"),
            &[
                Signal::new("stroke", "m"),
                Signal::new("force", "N"),
                Signal::new("pvr_minus_semu_throttled", "-"),
                Signal::new("pvr_minus_semu_integral", "-"),
                Signal::new("htpmu_region", "-"),
            ],
            &rows,
            |path| heatmap::render(path, &heat),
        )?;
        let line = threshold_line(ctx, m, &pr)?;
        ctx.table(
            &format!("{panel}_at_htpmu_threshold_{name}"),
            &[
                Signal::new("stroke", "m"),
                Signal::new("force", "N"),
                Signal::new("pvr_minus_semu_throttled_below", "-"),
                Signal::new("pvr_minus_semu_throttled_above", "-"),
                Signal::new("pressure_pvr_above", "Pa"),
            ],
            &line,
        )?;
        t25(ctx, *reading, (below_better, below), &line, &pr)?;
    }
    ctx.note(
        "htpmu_region (by the PVR's required pressure): 0 below the HTPMU threshold, 1 from the \
         threshold up to the HTPMU's lag pressure at that strain (slack under slack_braid, \
         resisting under contact_at_threshold), 2 above; at_htpmu_threshold: at each stroke \
         the load the bundle holds at the HTPMU threshold with the HTPMU not yet recruited, \
         and the difference at that load times 1 -/+ 1e-6 (below/above the line)",
    );
    Ok(())
}

/// The threshold line of `m`: at each stroke both actuators reach, the load `F_line` the PVR
/// bundle holds at the HTPMU threshold before the HTPMU is recruited (the LTPMU's force at
/// `P_th,HTPMU`), the throttled difference at `F_line (1 − LINE_STEP)` and `(1 + LINE_STEP)`,
/// and the PVR's required pressure above the line: rows `[x, F_line, below, above, P_above]`.
fn threshold_line(ctx: &FigureCtx, m: &Maps, pr: &Pressures) -> Result<Vec<[f64; 5]>, XtaskError> {
    let (bundle, semu) = (&m.bundle, &m.sizing.bundle);
    let l0 = bundle.initial_length_m();
    let x_free = bundle.free_strain(&bundle.all_recruited(), SOURCE_PRESSURE_PA)? * l0;
    let mut line = Vec::new();
    'strokes: for x in linspace(0.025 * x_free, 0.975 * x_free, ctx.resolution(5, 60)) {
        let force_n = bundle
            .evaluate_pvr(x / l0, pr.threshold_high_pa.next_down())?
            .force_n;
        if force_n <= 0.0 {
            continue;
        }
        let mut row = [x, force_n, 0.0, 0.0, 0.0];
        for (k, step) in [-LINE_STEP, LINE_STEP].into_iter().enumerate() {
            let point = OperatingPoint {
                force_n: force_n * (1.0 + step),
                stroke_m: x,
            };
            let eff = |b: &recruitment::Bundle| match b.operating_efficiency(
                &b.all_recruited(),
                point,
                SOURCE_PRESSURE_PA,
            ) {
                Ok(e) => Ok(Some(e)),
                Err(EvalError::NoSolution { .. }) => Ok(None),
                Err(e) => Err(e),
            };
            let (Some(a), Some(b)) = (eff(bundle)?, eff(semu)?) else {
                continue 'strokes;
            };
            row[2 + k] = a.throttled_efficiency - b.throttled_efficiency;
            row[4] = a.required_pressure_pa;
        }
        line.push(row);
    }
    Ok(line)
}

/// Claim T25 under `reading`: PVR better at every grid point below the HTPMU threshold, and
/// the difference changing sign across the threshold line (PVR better just below, worse just
/// above, in the lag region).
fn t25(
    ctx: &mut FigureCtx,
    reading: LagModel,
    (below_better, below): (usize, usize),
    line: &[[f64; 5]],
    pr: &Pressures,
) -> Result<(), XtaskError> {
    let flips = line.iter().filter(|r| r[2] > 0.0 && r[3] < 0.0).count();
    let range = |k: usize| {
        let lo = line.iter().map(|r| r[k]).fold(f64::INFINITY, f64::min);
        let hi = line.iter().map(|r| r[k]).fold(f64::NEG_INFINITY, f64::max);
        format!("[{lo:.4}, {hi:.4}]")
    };
    let holds = below > 0 && below_better == below && !line.is_empty() && flips == line.len();
    ctx.claim_under(
        reading_name(reading),
        Claim {
            id: "T25",
            text: "PVR - SEMU efficiency difference: PVR is better below P_th,HTPM (the HTPMU \
                   uses no volume) and the difference is zero at P_th,HTPM",
            dissertation_value: None,
            model_value: Some(if line.is_empty() {
                0.0
            } else {
                flips as f64 / line.len() as f64
            }),
            unit: "-",
            criterion: format!(
                "read as a sign change of the throttled difference across the HTPMU threshold \
                 line ({:.0} Pa; docs/DECISIONS.md): PVR better at every grid point below the \
                 threshold ({below_better} of {below}), and at every stroke of the line that \
                 both reach the difference positive just below it (load 1e-6 under the load \
                 the bundle holds at the threshold) and negative just above it, in the lag \
                 region ({flips} of {} strokes; model_value is this share); just below it \
                 ranges over {}, just above over {}",
                pr.threshold_high_pa,
                line.len(),
                range(2),
                range(3)
            ),
            verdict: Verdict::of(holds),
            calibrated: false,
            basis: RECRUITMENT_BASIS,
        },
    )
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
