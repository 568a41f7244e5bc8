//! Chapter III figures: the elastic-bladder muscle of the recruitment bundles (model E1), and the
//! recruitment studies of `recruitment` (`Maps`, `CaseStudy`) assembled into figures.
//!
//! [`muscle`]: one muscle (Figs 22–24); [`bundle`]: the PVR bundle, its SEMU and the maps
//! (Figs 21, 25–28); [`case_study`]: the missions (Figs 29–33). Shared here: the source
//! pressure, the bundle and its SEMU as recorded inputs, and the staged pressures.

mod bundle;
mod case_study;
mod muscle;

pub(crate) use bundle::{fig21, fig25, fig26, fig27, fig28};
pub(crate) use case_study::{fig29, fig30, fig31, fig32, fig33};
pub(crate) use muscle::{fig22, fig23, fig24};

use recruitment::{Bundle, BundleParams, SemuSizing, high_threshold_unit};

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
