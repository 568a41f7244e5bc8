//! Chapter III figures of the PVR bundle and its SEMU: force against strain and pressure
//! (Figs 21, 25, 28) and the efficiency maps (Figs 26–27, drawn as heatmaps).

use recruitment::{Maps, OperatingEfficiency, OperatingPoint, UnitRegime, high_threshold_unit};
use sim_core::{EvalError, Signal, units};

use super::{
    LAG_STRAIN, Pressures, RECRUITMENT_BASIS, SOURCE_PRESSURE_PA, pressures, pvr_bundle,
    record_semu,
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
/// its SEMU (same blocked force and free stroke at 450 kPa). Claim T24.
pub(crate) fn fig26(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let (m, pr) = maps(ctx)?;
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
            &m,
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
    let both = m.both_reach().map_err(XtaskError::model)?;
    for p in &both {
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
    // The grid index of each point both reach (the library keeps the grid's values).
    let n = m.strokes.len();
    let mut difference = vec![f64::NAN; m.forces.len() * n];
    let mut below_threshold = vec![0.0; m.forces.len() * n];
    for p in &both {
        let i = m.forces.iter().position(|&f| f == p.force_n);
        let j = m.strokes.iter().position(|&x| x == p.stroke_m);
        if let (Some(i), Some(j)) = (i, j) {
            difference[i * n + j] = p.pvr.throttled_efficiency - p.semu.throttled_efficiency;
            below_threshold[i * n + j] = f64::from(u8::from(p.htpmu == UnitRegime::BelowThreshold));
        }
    }
    let heat = force_stroke_map(
        &m,
        "PVR bundle minus SEMU: throttled efficiency difference".into(),
        "efficiency difference [-]",
        "largest PVR advantage",
        &|k| difference[k],
        Some((
            &|k| below_threshold[k],
            "HTPMU threshold (PVR better on the low-force side)",
        )),
    );
    ctx.table_drawn(
        "difference",
        &[
            Signal::new("stroke", "m"),
            Signal::new("force", "N"),
            Signal::new("pvr_minus_semu_throttled", "-"),
            Signal::new("pvr_minus_semu_integral", "-"),
            Signal::new("htpmu_regime", "-"),
        ],
        &rows,
        |path| heatmap::render(path, &heat),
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
            Signal::new("pvr_minus_semu_throttled", "-"),
            Signal::new("pvr_minus_semu_integral", "-"),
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
