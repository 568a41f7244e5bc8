//! Chapter III case study (Table 5 assumed): missions of the PVR bundle against its SEMU
//! (Figs 29–33).

use recruitment::{Bundle, CaseStudy, LagModel, MissionSettings, OperatingPoint, SemuSizing};
use sim_core::{EvalError, Signal};

use super::{
    READINGS, RECRUITMENT_BASIS, SOURCE_PRESSURE_PA, pvr_bundle, reading_name, record_semu, semu,
    under,
};
use crate::XtaskError;
use crate::figures::inputs::{linspace, load_params};
use crate::figures::{Claim, FigureCtx, Verdict};

/// Table 5 as assumed in `data/params/ch3_case_study.json`, recorded as input `case_study`, and
/// its three loads on `bundle` at the source pressure.
fn case_study(ctx: &mut FigureCtx, bundle: &Bundle) -> Result<(CaseStudy, [f64; 3]), XtaskError> {
    let case: CaseStudy = load_params(ctx, "case_study", "ch3_case_study.json")?;
    let loads = case
        .loads_n(bundle, SOURCE_PRESSURE_PA)
        .map_err(XtaskError::model)?;
    Ok((case, loads))
}

/// The case study under one lag reading: the parameter file's PVR bundle read that way, its
/// SEMU sized to it, Table 5's loads on it, and whether this is the parameter file's own
/// reading (the one the figure draws).
struct UnderReading {
    reading: LagModel,
    bundle: Bundle,
    sizing: SemuSizing,
    loads: [f64; 3],
    drawn: bool,
}

/// Table 5 (recorded as input `case_study`) and the case study under each of [`READINGS`],
/// the drawn reading's SEMU recorded.
fn under_readings(ctx: &mut FigureCtx) -> Result<(CaseStudy, Vec<UnderReading>), XtaskError> {
    let file_bundle = pvr_bundle(ctx)?;
    let (case, _) = case_study(ctx, &file_bundle)?;
    let mut out = Vec::new();
    for reading in READINGS {
        let bundle = under(&file_bundle, reading)?;
        let sizing = bundle
            .single_equivalent(SOURCE_PRESSURE_PA)
            .map_err(XtaskError::model)?;
        let drawn = reading == file_bundle.lag_model();
        if drawn {
            record_semu(ctx, &sizing, None)?;
        }
        let loads = case
            .loads_n(&bundle, SOURCE_PRESSURE_PA)
            .map_err(XtaskError::model)?;
        out.push(UnderReading {
            reading,
            bundle,
            sizing,
            loads,
            drawn,
        });
    }
    Ok((case, out))
}

/// Fig. 29: constant-force actuation at the three case-study loads: applied pressure and
/// fluid volume against displacement for the PVR bundle and the SEMU, drawn under the
/// parameter file's lag reading. Claim T26 under both readings.
pub(crate) fn fig29(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let (_, readings) = under_readings(ctx)?;
    for r in &readings {
        t26(ctx, r.reading, &r.bundle, &r.sizing, &r.loads, r.drawn)?;
    }
    ctx.note(
        "tables under the parameter file's lag reading; each runs to the smaller of the two \
         maximum displacements under that load",
    );
    Ok(())
}

/// Claim T26 under `reading` (`bundle` and its SEMU under that reading), with the tables and
/// values of Fig. 29 when `drawn`.
fn t26(
    ctx: &mut FigureCtx,
    reading: LagModel,
    bundle: &Bundle,
    sizing: &SemuSizing,
    loads: &[f64; 3],
    drawn: bool,
) -> Result<(), XtaskError> {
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
        if drawn {
            ctx.value(&format!("max_displacement_pvr_load_{}", k + 1), "m", x_pvr)?;
            ctx.value(
                &format!("max_displacement_semu_load_{}", k + 1),
                "m",
                x_semu,
            )?;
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
    }
    let falls = x_max.windows(2).all(|w| w[1].0 < w[0].0 && w[1].1 < w[0].1);
    let holds = falls && semu_less_at_high && pvr_less_at_light_small && semu_less_at_light_large;
    ctx.claim_under(
        reading_name(reading),
        Claim {
            id: "T26",
            text: "maximum displacement falls as load rises; at high loads the SEMU always uses \
                   less fluid; at light loads and small displacements the PVR always uses less",
            dissertation_value: None,
            model_value: Some(x_max[0].0),
            unit: "m",
            criterion: format!(
                "max displacement falls with load for both ({falls}; PVR {:?} m, SEMU {:?} m; \
                 model_value is the PVR's at the light load); SEMU volume <= PVR volume at \
                 every displacement of the high load ({semu_less_at_high}); PVR volume < SEMU \
                 volume at the light load for displacements up to 2 % strain \
                 ({pvr_less_at_light_small}); and, since the claim limits the PVR's advantage \
                 to small displacements, SEMU volume <= PVR volume at the light load's largest \
                 displacement ({semu_less_at_light_large}); SEMU sized to this reading's bundle",
                x_max.iter().map(|x| x.0).collect::<Vec<_>>(),
                x_max.iter().map(|x| x.1).collect::<Vec<_>>()
            ),
            verdict: Verdict::of(holds),
            calibrated: false,
            basis: RECRUITMENT_BASIS,
        },
    )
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

/// Mission pairs: `((work, source energy) of the low cycle, the same of the high cycle)` for
/// the PVR's high-displacement and high-load sweeps, then the SEMU's.
type Pairs = Vec<((f64, f64), (f64, f64))>;

/// The efficiency of a mission with a share `share` of high cycles, `(low, high)` cycles.
fn mix((lo, hi): ((f64, f64), (f64, f64)), share: f64) -> f64 {
    ((1.0 - share) * lo.0 + share * hi.0) / ((1.0 - share) * lo.1 + share * hi.1)
}

/// The (low cycle, high cycle) (work, source energy) pairs of the PVR bundle (first two: the
/// high-displacement, then the high-load sweep) and its SEMU (last two), or the cycle (load,
/// strain) one of them cannot fly at the source pressure.
fn mission_pairs(
    bundle: &Bundle,
    sizing: &SemuSizing,
    case: &CaseStudy,
    loads: &[f64; 3],
) -> Result<Result<Pairs, (f64, f64)>, XtaskError> {
    let l0 = bundle.initial_length_m();
    let cycle = |b: &Bundle, load: f64, strain: f64| -> Result<Option<(f64, f64)>, XtaskError> {
        let point = OperatingPoint {
            force_n: load,
            stroke_m: strain * l0,
        };
        match b.operating_efficiency(&b.all_recruited(), point, SOURCE_PRESSURE_PA) {
            Ok(e) => Ok(Some((e.output_work_j, SOURCE_PRESSURE_PA * e.volume_m3))),
            Err(EvalError::NoSolution { .. }) => Ok(None),
            Err(e) => Err(e.into()),
        }
    };
    let low = (loads[0], case.strains[0]);
    let sweeps = [(loads[0], case.strains[2]), (loads[2], case.strains[0])];
    let mut pairs = Vec::new();
    for b in [bundle, &sizing.bundle] {
        let Some(base) = cycle(b, low.0, low.1)? else {
            return Ok(Err(low));
        };
        for &(load, strain) in &sweeps {
            let Some(high) = cycle(b, load, strain)? else {
                return Ok(Err((load, strain)));
            };
            pairs.push((base, high));
        }
    }
    Ok(Ok(pairs))
}

/// Fig. 33: mission efficiency against the percentage of cycles at the higher displacement
/// (low load) or the higher load (low displacement), PVR vs SEMU, drawn under the parameter
/// file's lag reading. Claim T27 under both readings.
pub(crate) fn fig33(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let (case, readings) = under_readings(ctx)?;
    for UnderReading {
        reading,
        bundle,
        sizing,
        loads,
        drawn,
    } in readings
    {
        match mission_pairs(&bundle, &sizing, &case, &loads)? {
            Ok(pairs) => t27(ctx, reading, &pairs, drawn)?,
            Err((load, strain)) => {
                let reach =
                    bundle.max_strain_under_load(load, &bundle.all_recruited(), SOURCE_PRESSURE_PA);
                let semu_reach = sizing.bundle.max_strain_under_load(
                    load,
                    &sizing.bundle.all_recruited(),
                    SOURCE_PRESSURE_PA,
                );
                let strain_of =
                    |r: Result<f64, EvalError>| r.map_or("none".to_owned(), |e| format!("{e:.4}"));
                if drawn {
                    return Err(XtaskError::Invalid(format!(
                        "the case-study cycle of {load} N at {strain} strain is beyond \
                         the reach of the parameter file's bundle or its SEMU"
                    )));
                }
                ctx.claim_under(
                    reading_name(reading),
                    Claim {
                        id: "T27",
                        text: T27_TEXT,
                        dissertation_value: None,
                        model_value: None,
                        unit: "%",
                        criterion: format!(
                            "not checkable under this reading with Table 5 as assumed: the \
                             case study's cycle of {load:.1} N at {strain} strain is beyond \
                             the reach of the PVR bundle or its SEMU at the 450 kPa source \
                             (the largest strain under that load is {} for the PVR bundle and \
                             {} for the SEMU, sized to this reading's bundle), so the \
                             missions cannot be flown",
                            strain_of(reach),
                            strain_of(semu_reach)
                        ),
                        verdict: Verdict::NotCheckable,
                        calibrated: false,
                        basis: RECRUITMENT_BASIS,
                    },
                )?;
            }
        }
    }
    Ok(())
}

const T27_TEXT: &str = "PVR is advantageous for systems mostly at low load and low stroke \
    that occasionally need large stroke and/or force";

/// Claim T27 under `reading` from the mission pairs, with Fig. 33's table and values when
/// `drawn`.
fn t27(
    ctx: &mut FigureCtx,
    reading: LagModel,
    pairs: &Pairs,
    drawn: bool,
) -> Result<(), XtaskError> {
    if drawn {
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
    }
    // Crossover share where the PVR stops being better, per sweep (100 if never).
    let crossover = |pvr: ((f64, f64), (f64, f64)), semu: ((f64, f64), (f64, f64))| {
        (0..=1000)
            .map(|i| i as f64 / 1000.0)
            .find(|&s| mix(pvr, s) <= mix(semu, s))
            .map_or(100.0, |s| 100.0 * s)
    };
    let cross_disp = crossover(pairs[0], pairs[2]);
    let cross_load = crossover(pairs[1], pairs[3]);
    if drawn {
        ctx.value(
            "pvr_advantage_ends_high_displacement_percent",
            "%",
            cross_disp,
        )?;
        ctx.value("pvr_advantage_ends_high_load_percent", "%", cross_load)?;
    }
    let pvr_better_at =
        |s: f64| mix(pairs[0], s) > mix(pairs[2], s) && mix(pairs[1], s) > mix(pairs[3], s);
    // "Mostly low, occasionally high": the PVR must win with few high cycles and lose its
    // advantage before high cycles are all there is, in each sweep.
    let holds =
        pvr_better_at(0.0) && pvr_better_at(0.2) && cross_disp < 100.0 && cross_load < 100.0;
    ctx.claim_under(
        reading_name(reading),
        Claim {
            id: "T27",
            text: T27_TEXT,
            dissertation_value: None,
            model_value: Some(cross_disp.min(cross_load)),
            unit: "%",
            criterion: format!(
                "throttled mission efficiency: PVR above SEMU with 0 % and 20 % (one cycle in \
                 five) high cycles in both sweeps, and its advantage ends before 100 % in each; \
                 it ends at {cross_disp} % high-displacement and {cross_load} % high-load cycles \
                 (model_value is the smaller; 100 = never); SEMU sized to this reading's bundle"
            ),
            verdict: Verdict::of(holds),
            calibrated: false,
            basis: RECRUITMENT_BASIS,
        },
    )
}
