//! The single equivalent motor unit (SEMU) of a bundle: one muscle with the bundle's blocked
//! force and free strain at the source pressure.

use crate::bundle::Bundle;
use crate::error::RecruitmentError;
use crate::params::{BundleParams, UnitParams};
use crate::solve;
use fam_model::{Fam, FamParams, ForceLaw, ForceLawParams, MAX_CONTRACTILE_BRAID_ANGLE_RAD};
use sim_core::{EvalError, ParamError};

/// Braid angles scanned for a sign change of the free-strain mismatch (about 0.25° apart).
const ANGLE_SCAN: usize = 216;

/// A sized SEMU.
#[derive(Debug, Clone, PartialEq)]
pub struct SemuSizing {
    /// The SEMU muscle (the template with the solved `r0` and `α0`).
    pub muscle: FamParams,
    /// A one-unit bundle (unit `"semu"`) of the SEMU with the source bundle's lag model and
    /// resistive option, to compare both on the same footing.
    pub bundle: Bundle,
    /// Source pressure of the match \[Pa\].
    pub source_pressure_pa: f64,
    /// The bundle's blocked force at the source pressure \[N\].
    pub target_blocked_force_n: f64,
    /// The bundle's free strain at the source pressure [-].
    pub target_free_strain: f64,
    /// The SEMU's blocked force at the source pressure \[N\].
    pub blocked_force_n: f64,
    /// The SEMU's free strain at the source pressure [-].
    pub free_strain: f64,
}

impl Bundle {
    /// The SEMU of the passive-recruitment bundle at `source_pressure_pa`, with the bladder,
    /// material and rest length of the lowest-threshold unit's muscle (reconstruction §2.5,
    /// gap 10); see [`size_semu`].
    ///
    /// # Errors
    /// As [`size_semu`].
    pub fn single_equivalent(
        &self,
        source_pressure_pa: f64,
    ) -> Result<SemuSizing, RecruitmentError> {
        let template = self.units()[self.lowest_threshold_unit()].muscle().params();
        size_semu(self, template, source_pressure_pa)
    }
}

/// Sizes a SEMU for the passive-recruitment bundle: keeps everything of `template` except the
/// initial braid radius `r0` and angle `α0`, which are solved so that
/// `F_bl,SEMU(P_s) = F_bl,bundle(P_s)` and `ε_free,SEMU(P_s) = ε_free,bundle(P_s)`.
///
/// Method: for the elastic-bladder law the blocked force is `F_bl = c₁ r0² − c₂ r0` at fixed
/// `α0` (the fluid term scales with the cross-section, the bladder term with its wall volume
/// `2π r0 l0 t`), so `r0(α0)` is the positive root of a quadratic. The free-strain mismatch
/// `ε_free(r0(α0), α0) − ε_target` is scanned over `α0` in steps of about 0.25° up to 54°, and
/// the chosen sign change is bisected to adjacent floating-point numbers.
///
/// **Which solution.** At matched blocked force the free strain rises with `α0` and then
/// falls (small angles need a small radius, where the fixed bladder wall takes a large share of
/// the work; large angles approach the braid's 54.7° limit, where no muscle contracts), so the
/// two equations usually have two exact solutions: for the Chapter III slack-braid bundle
/// `r0` 10.19 mm at `α0` 30.93° and about 5.57 mm at 19.0°; for the same bundle under
/// [`LagModel::ContactAtThreshold`](crate::LagModel::ContactAtThreshold) (free strain 0.144,
/// not 0.296) 25.5 mm at 47.2° and 2.88 mm at 10.0°. The rule takes the solution with the
/// **larger braid angle**, on the falling branch, for two physical reasons: there the braid
/// kinematics, not the bladder's elasticity, limit the free strain, as for the bundle's own
/// muscles (model E1 at 0.5 mm puts the free-strain peak near 15–20°, below their 25°); and
/// there the wall is thinnest relative to the radius (`t/r0` 0.049 against 0.090 for the slack
/// bundle, 0.020 against 0.17 for the contact one), which is where the thin-walled bladder of
/// model E1 is valid. (An earlier rule, the root nearest the template's angle, took the same
/// slack solution by 5.9° against 6.0°, and the 10° one for the contact bundle.)
///
/// # Errors
/// [`RecruitmentError::NoEquivalentMuscle`] when no braid angle gives the target free strain
/// with the matched blocked force (the reason gives the range found), or the template is not an
/// elastic-bladder muscle; [`RecruitmentError::Eval`] when the bundle itself has no free strain
/// at the source pressure.
pub fn size_semu(
    bundle: &Bundle,
    template: &FamParams,
    source_pressure_pa: f64,
) -> Result<SemuSizing, RecruitmentError> {
    let p = source_pressure_pa;
    let all = bundle.all_recruited();
    let target_force = bundle.blocked_force_n(&all, p)?;
    let target_strain = bundle.free_strain(&all, p)?;
    let ForceLawParams::ElasticBladder(bladder) = &template.force_law else {
        return Err(ParamError::Inconsistent {
            name: "force_law",
            value: 0.0,
            reason: "the SEMU template must be an elastic_bladder muscle".into(),
        }
        .into());
    };
    let thickness = bladder.thickness_m;
    let fail = |reason: String| RecruitmentError::NoEquivalentMuscle {
        thickness_m: thickness,
        blocked_force_n: target_force,
        free_strain: target_strain,
        gauge_pressure_pa: p,
        reason,
    };
    let sizer = Sizer {
        bundle,
        template,
        pressure_pa: p,
        target_force,
        thickness,
    };
    let lo_angle = 1.0_f64.to_radians();
    let hi_angle = 54.0_f64
        .to_radians()
        .min(MAX_CONTRACTILE_BRAID_ANGLE_RAD - 1e-6);
    let mut samples: Vec<(f64, Option<f64>)> = Vec::with_capacity(ANGLE_SCAN + 1);
    for i in 0..=ANGLE_SCAN {
        let alpha = lo_angle + (hi_angle - lo_angle) * i as f64 / ANGLE_SCAN as f64;
        let mismatch = sizer
            .candidate(alpha)?
            .map(|c| c.free_strain - target_strain);
        samples.push((alpha, mismatch));
    }
    // The sign change with the largest braid angle (see "Which solution" above).
    let best = samples.windows(2).rev().find_map(|w| match (w[0], w[1]) {
        ((a, Some(ga)), (b, Some(gb))) if ga.signum() != gb.signum() => Some((a, b, ga)),
        _ => None,
    });
    let Some((a, b, ga)) = best else {
        let found: Vec<f64> = samples.iter().filter_map(|s| s.1).collect();
        let reason = if found.is_empty() {
            "no braid angle gives a valid muscle with that blocked force (bladder too thick for \
             the radius, or the source below every candidate's threshold)"
                .to_owned()
        } else {
            let lo = found.iter().copied().fold(f64::INFINITY, f64::min) + target_strain;
            let hi = found.iter().copied().fold(f64::NEG_INFINITY, f64::max) + target_strain;
            format!(
                "with the blocked force matched, the free strain ranges over [{lo}, {hi}] for \
                 braid angles of 1-54 deg ({} valid candidates), which excludes the target",
                found.len()
            )
        };
        return Err(fail(reason));
    };
    let sign = ga.signum();
    let mismatch = |alpha: f64| -> Result<f64, EvalError> {
        match sizer.candidate(alpha) {
            Ok(Some(c)) => Ok(sign * (c.free_strain - target_strain)),
            Ok(None) => Err(EvalError::NoSolution {
                subsystem: "semu",
                quantity: "initial_braid_angle_rad",
                lower: a,
                upper: b,
                reason: "candidate muscle became invalid inside the bracket".into(),
            }),
            Err(RecruitmentError::Eval(e)) => Err(e),
            Err(other) => Err(EvalError::NoSolution {
                subsystem: "semu",
                quantity: "initial_braid_angle_rad",
                lower: a,
                upper: b,
                reason: other.to_string(),
            }),
        }
    };
    let alpha = solve::bisect_sign_change(mismatch, a, b)?;
    let Some(found) = sizer.candidate(alpha)? else {
        return Err(fail(format!("the candidate at {alpha} rad is invalid")));
    };
    Ok(SemuSizing {
        muscle: found.params,
        bundle: found.bundle,
        source_pressure_pa: p,
        target_blocked_force_n: target_force,
        target_free_strain: target_strain,
        blocked_force_n: found.blocked_force_n,
        free_strain: found.free_strain,
    })
}

struct Sizer<'a> {
    bundle: &'a Bundle,
    template: &'a FamParams,
    pressure_pa: f64,
    target_force: f64,
    thickness: f64,
}

struct Candidate {
    params: FamParams,
    bundle: Bundle,
    blocked_force_n: f64,
    free_strain: f64,
}

impl Sizer<'_> {
    /// The muscle at braid angle `alpha` whose blocked force is the target, with its free
    /// strain; `None` if no valid muscle has that blocked force at this angle.
    fn candidate(&self, alpha: f64) -> Result<Option<Candidate>, RecruitmentError> {
        let mut params = self.template.clone();
        params.geometry.initial_braid_angle_rad = alpha;
        let reference = Fam::new(params.clone())?;
        let r_ref = params.geometry.initial_braid_radius_m;
        let law = reference.force_law();
        let geometry = reference.geometry();
        let l0 = geometry.initial_length_m();
        // F_bl(r) = c1 (r/r_ref)² − c2 (r/r_ref) at this angle.
        let c1 = self.pressure_pa * geometry.volume(0.0)?.dvolume_dstrain_m3 / l0;
        let c2 = -match law {
            fam_model::FamForceLaw::ElasticBladder(e) => e.contact_force(0.0, 0.0)?.force_n,
            _ => law.force_n(0.0, 0.0)?,
        };
        if c1 <= 0.0 {
            return Ok(None);
        }
        let ratio = (c2 + (c2 * c2 + 4.0 * c1 * self.target_force).sqrt()) / (2.0 * c1);
        let r0 = ratio * r_ref;
        if !r0.is_finite() || r0 <= self.thickness {
            return Ok(None);
        }
        params.geometry.initial_braid_radius_m = r0;
        let semu = Bundle::new(BundleParams {
            units: vec![UnitParams {
                name: "semu".into(),
                muscle_count: 1,
                muscle: params.clone(),
            }],
            lag_model: self.bundle.lag_model(),
            resistive_force: self.bundle.resistive_force().copied(),
        })?;
        let all = semu.all_recruited();
        let blocked_force_n = semu.blocked_force_n(&all, self.pressure_pa)?;
        let free_strain = match semu.free_strain(&all, self.pressure_pa) {
            Ok(eps) => eps,
            Err(EvalError::NoSolution { .. }) => return Ok(None),
            Err(e) => return Err(e.into()),
        };
        Ok(Some(Candidate {
            params,
            bundle: semu,
            blocked_force_n,
            free_strain,
        }))
    }
}
