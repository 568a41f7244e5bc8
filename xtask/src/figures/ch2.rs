//! Chapter II figures: the climbing robot's muscle (quasi-static actuator efficiency).

use fam_model::{Fam, FamParams, ForceLawParams, QuasiStaticActuator, QuasiStaticRegime};
use sim_core::{Signal, units};

use super::inputs::{linspace, load_params};
use super::{Claim, FigureCtx, Verdict};
use crate::XtaskError;

/// Operating pressure of the prototype robot, 689 kPa (100 psi, Table 3) [Pa].
const OPERATING_PRESSURE_PA: f64 = 689.0e3;

/// Fig. 8: quasi-static actuator efficiency (eq. 34) against contraction for initial braid angles
/// of 5–40°, ideal and non-ideal (γ_F, k_ε and static braid friction of the Table 3 muscle).
pub(crate) fn fig08(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let base: FamParams = load_params(ctx, "muscle", "table3_fam.json")?;
    let angles_deg = [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0];
    let mut variants = Vec::new();
    for alpha0_deg in angles_deg {
        let mut params = base.clone();
        params.geometry.initial_braid_angle_rad = alpha0_deg * units::DEG;
        variants.push((format!("alpha0_{alpha0_deg:02}deg"), params));
    }
    ctx.note(
        "sweep: initial braid angle; gamma_F, k_eps, friction and all other Table 3 values held \
         fixed (model-reconstruction.md gap 9)",
    );
    let trend = efficiency_curves(ctx, &variants)?;
    ctx.claim(Claim {
        id: "T7",
        text: "the ideal FAM has an actuator efficiency of 1 at every initial braid angle; in the \
               non-ideal FAM both the maximum strain and the efficiency fall as the angle grows",
        dissertation_value: None,
        model_value: Some(trend.ideal_deviation),
        unit: "-",
        criterion: format!(
            "largest |eta_ideal - 1| over all curves (model_value) below 1e-9, and the non-ideal \
             free strain and peak efficiency fall strictly from 5 to 40 deg (free strain falls: \
             {}, peak efficiency falls: {})",
            trend.free_strain_falls, trend.peak_falls
        ),
        verdict: trend.verdict(),
        calibrated: false,
        basis: "Table 3 muscle; friction constants assumed (data/params/table3_fam.json)",
    })
}

/// Fig. 12: quasi-static actuator efficiency against contraction for braid radii of
/// 1.5–6.5 mm, ideal and non-ideal (Table 3 muscle otherwise).
pub(crate) fn fig12(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let base: FamParams = load_params(ctx, "muscle", "table3_fam.json")?;
    let mut variants = Vec::new();
    for r0_mm in [1.5, 2.5, 3.5, 4.5, 5.5, 6.5] {
        let mut params = base.clone();
        params.geometry.initial_braid_radius_m = r0_mm * units::MM;
        let tag = format!("{r0_mm}").replace('.', "p");
        variants.push((format!("r0_{tag}mm"), params));
    }
    ctx.note(
        "sweep: initial braid radius; gamma_F, k_eps, friction and all other Table 3 values held \
         fixed (model-reconstruction.md gap 9)",
    );
    let trend = efficiency_curves(ctx, &variants)?;
    // The sweep runs from small to large radius, so T13's "fall as radius decreases" is a
    // rise along it: reverse the curves' order.
    let trend = Trend {
        free_strain_falls: trend.free_strain_rises,
        peak_falls: trend.peak_rises,
        ..trend
    };
    ctx.claim(Claim {
        id: "T13",
        text: "the ideal FAM has an actuator efficiency of 1 at every radius (1.5-6.5 mm); the \
               non-ideal peak strain and peak efficiency fall as the radius decreases",
        dissertation_value: None,
        model_value: Some(trend.ideal_deviation),
        unit: "-",
        criterion: format!(
            "largest |eta_ideal - 1| over all curves (model_value) below 1e-9, and the non-ideal \
             free strain and peak efficiency fall strictly from 6.5 to 1.5 mm (free strain \
             falls: {}, peak efficiency falls: {})",
            trend.free_strain_falls, trend.peak_falls
        ),
        verdict: trend.verdict(),
        calibrated: false,
        basis: "Table 3 muscle; friction constants assumed (data/params/table3_fam.json)",
    })
}

/// How the curves of a sweep change along it, for the trend claims.
struct Trend {
    /// Largest |η_ideal − 1| over every point of every curve.
    ideal_deviation: f64,
    free_strain_falls: bool,
    free_strain_rises: bool,
    peak_falls: bool,
    peak_rises: bool,
}

impl Trend {
    fn verdict(&self) -> Verdict {
        if self.ideal_deviation < 1e-9 && self.free_strain_falls && self.peak_falls {
            Verdict::Holds
        } else {
            Verdict::DoesNotHold
        }
    }
}

/// One table per muscle variant: contraction from 0 to the non-ideal free strain, with the
/// ideal (`γ_F = k_ε = 1`, no friction) and non-ideal efficiencies; plus each curve's end
/// points and peak as values; returns the trends along the sweep.
fn efficiency_curves(
    ctx: &mut FigureCtx,
    variants: &[(String, FamParams)],
) -> Result<Trend, XtaskError> {
    let n_points = ctx.resolution(11, 101);
    let p = OPERATING_PRESSURE_PA;
    ctx.value("gauge_pressure", "Pa", p)?;
    ctx.note(
        "non-ideal: corrected force (eq. 9) minus quasi-static braid friction at x_dot -> 0+ \
         (f = f_s, model-reconstruction.md gap 8); ideal: gamma_F = k_eps = 1, no friction, \
         whose efficiency is 1 up to its free strain 1 - 1/(sqrt(3) cos alpha0)",
    );
    let columns = [
        Signal::new("contraction", "-"),
        Signal::new("efficiency_ideal", "-"),
        Signal::new("efficiency_non_ideal", "-"),
    ];
    let mut summary = Vec::new();
    let mut ideal_deviation = 0.0_f64;
    for (tag, params) in variants {
        let real = Fam::new(params.clone())?;
        let mut ideal_params = params.clone();
        ideal_params.force_law = ForceLawParams::Ideal;
        ideal_params.friction = None;
        let ideal = Fam::new(ideal_params)?;
        let ideal_act = QuasiStaticActuator::new(ideal.force_law(), None);
        let real_act = real.quasi_static(QuasiStaticRegime::Static);
        let free_real = real_act.free_strain(p)?;
        let free_ideal = ideal.geometry().ideal_free_strain();
        let mut rows = Vec::with_capacity(n_points);
        let mut peak = 0.0_f64;
        for eps in linspace(0.0, free_real, n_points) {
            let eta_real = real_act.efficiency(eps, p)?;
            peak = peak.max(eta_real);
            let eta_ideal = ideal_act.efficiency(eps, p)?;
            ideal_deviation = ideal_deviation.max((eta_ideal - 1.0).abs());
            rows.push([eps, eta_ideal, eta_real]);
        }
        ctx.table(tag, &columns, &rows)?;
        ctx.value(&format!("free_strain_non_ideal_{tag}"), "-", free_real)?;
        ctx.value(&format!("free_strain_ideal_{tag}"), "-", free_ideal)?;
        ctx.value(&format!("peak_efficiency_non_ideal_{tag}"), "-", peak)?;
        summary.push((tag.clone(), free_real, peak));
    }
    let falls = |pick: fn(&(String, f64, f64)) -> f64| {
        summary.windows(2).all(|w| pick(&w[1]) < pick(&w[0]))
    };
    let rises = |pick: fn(&(String, f64, f64)) -> f64| {
        summary.windows(2).all(|w| pick(&w[1]) > pick(&w[0]))
    };
    Ok(Trend {
        ideal_deviation,
        free_strain_falls: falls(|s| s.1),
        free_strain_rises: rises(|s| s.1),
        peak_falls: falls(|s| s.2),
        peak_rises: rises(|s| s.2),
    })
}
