//! Chapter III figures: the elastic-bladder muscle of the recruitment bundles (model E1), and the
//! recruitment studies of `recruitment` (`Maps`, `CaseStudy`) assembled into figures.
//!
//! [`muscle`]: one muscle (Figs 22–24); [`bundle`]: the PVR bundle, its SEMU and the maps
//! (Figs 21, 25–28); [`case_study`]: the missions (Figs 29–33). Shared here: the source
//! pressure, the bundle and its SEMU as recorded inputs, the staged pressures, and the two
//! readings of the lag regime under which claims T24–T27 are each reported (issue 20).

mod bundle;
mod case_study;
mod muscle;

pub(crate) use bundle::{fig21, fig25, fig26, fig27, fig28};
pub(crate) use case_study::{fig29, fig30, fig31, fig32, fig33};
pub(crate) use muscle::{fig22, fig23, fig24};

use recruitment::{Bundle, BundleParams, LagModel, SemuSizing, high_threshold_unit};

use super::FigureCtx;
use super::inputs::load_params;
use crate::XtaskError;

/// Source pressure of the Chapter III bundles, 450 kPa (Figs 23, 24, 26 captions) \[Pa\].
const SOURCE_PRESSURE_PA: f64 = 450.0e3;

/// Strain at which the figures quote "the" lag pressure of the bundle (the Fig 25c strain;
/// the lag pressure depends on strain, the captions give one curve) [-].
const LAG_STRAIN: f64 = 0.05;

/// Parameter basis of every recruitment claim.
const RECRUITMENT_BASIS: &str = "assumed parameters (Tables 4 and 5 are missing): \
    data/params/ch3_pvr_bundle.json, ch3_case_study.json; elastic-bladder model E1; reported \
    under both readings of the lag regime (the claim's reading): slack_braid, the recruitment \
    crate's default, and contact_at_threshold, the reconstruction note's resisting lag; the \
    SEMU is sized to the bundle under the same reading; nothing calibrated";

/// The two readings of the lag regime, the recruitment crate's default first. Each Ch. III
/// claim is reported under both, whatever the parameter file's `lag_model` (which sets only
/// the drawn curves of the figures without claims and the maps drawn in Fig. 26).
const READINGS: [LagModel; 2] = [LagModel::SlackBraid, LagModel::ContactAtThreshold];

/// The name of a reading, as in the parameter files (`lag_model`).
fn reading_name(reading: LagModel) -> &'static str {
    match reading {
        LagModel::SlackBraid => "slack_braid",
        LagModel::ContactAtThreshold => "contact_at_threshold",
    }
}

/// `bundle` under `reading`: its parameters with the lag model replaced.
fn under(bundle: &Bundle, reading: LagModel) -> Result<Bundle, XtaskError> {
    Ok(Bundle::new(BundleParams {
        lag_model: reading,
        ..bundle.params().clone()
    })?)
}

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
    record_semu(ctx, &sizing, None)?;
    Ok(sizing)
}

/// Records the solved SEMU geometry (names suffixed `_<reading>` when `reading` is given).
fn record_semu(
    ctx: &mut FigureCtx,
    sizing: &SemuSizing,
    reading: Option<LagModel>,
) -> Result<(), XtaskError> {
    let suffix = reading.map_or(String::new(), |r| format!("_{}", reading_name(r)));
    ctx.value(
        &format!("semu_initial_braid_radius{suffix}"),
        "m",
        sizing.muscle.geometry.initial_braid_radius_m,
    )?;
    ctx.value(
        &format!("semu_initial_braid_angle{suffix}"),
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
