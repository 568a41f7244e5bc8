//! Published numbers and closed forms, each computed here independently of the crate.

use crate::{deg, elastic, geometry, param_file};
use fam_model::{
    CorrectedForce, CorrectionParams, Fam, ForceLaw, IdealForce, QuasiStaticActuator,
    QuasiStaticRegime, StrainEnergyKind,
};
use std::f64::consts::PI;

const P_OP: f64 = 689.0e3;

/// Table 3 muscle numbers of model-reconstruction.md §2.4, printed to 4 significant digits, so
/// each is checked to half a unit of its last printed digit.
#[test]
fn table3_muscle_matches_the_printed_anchors() {
    let fam = Fam::from_json(&param_file("table3_fam.json")).unwrap();
    let g = fam.geometry();
    // Independent closed forms: a = 3/tan²30° = 9, b = 1/sin²30° = 4.
    let (a, b) = g.force_coefficients();
    assert!((a - 9.0).abs() < 1e-12 && (b - 4.0).abs() < 1e-12);
    let area = PI * 0.003225_f64.powi(2);

    let ideal = IdealForce::new(*g);
    let ideal_blocked = ideal.force_n(0.0, P_OP).unwrap();
    assert!((ideal_blocked - P_OP * area * 5.0).abs() < 1e-9);
    assert!((ideal_blocked - 112.6).abs() < 0.05, "{ideal_blocked}");

    let corrected_blocked = fam.force_law().force_n(0.0, P_OP).unwrap();
    assert!(
        (corrected_blocked - 109.2).abs() < 0.05,
        "{corrected_blocked}"
    );

    // Corrected free strain (1 − 1/(√3 cos 30°)) / 1.57 = (1/3) / 1.57, without friction.
    let no_friction = QuasiStaticActuator::new(fam.force_law(), None);
    let free = no_friction.free_strain(P_OP).unwrap();
    assert!((free - 1.0 / 3.0 / 1.57).abs() < 1e-12);
    assert!((free - 0.2123).abs() < 5e-5);
    assert!((free * 0.165 * 1e3 - 35.0).abs() < 0.05);

    let v0 = g.volume(0.0).unwrap().volume_m3;
    assert!((v0 * 1e6 - 5.391).abs() < 5e-4, "{v0}");
    let dv = g.volume(free).unwrap().volume_m3 - v0;
    assert!((dv * 1e6 - 3.691).abs() < 5e-4, "{dv}");
    assert!((g.rest_lateral_area_m2() - 3.343e-3).abs() < 5e-7);
}

/// Actuator efficiency of the Table 3 muscle with γ_F and k_ε only (no friction), printed in
/// model-reconstruction.md §1.4 to 3 digits, and the closed-form integral of eq. 34:
/// `∫0^ε γ P π r0² [a (1 − kε')² − b] l0 dε' = γ P π r0² l0 [a (1 − (1 − kε)³)/(3k) − bε]`.
#[test]
fn corrected_actuator_efficiency_matches_closed_form_and_printed_values() {
    let g = geometry(0.165, 0.003225, 30.0);
    let law = CorrectedForce::new(
        g,
        CorrectionParams {
            force_correction: 0.97,
            strain_correction: 1.57,
        },
    )
    .unwrap();
    let act = QuasiStaticActuator::new(&law, None);
    let (a, b, k, gamma) = (9.0, 4.0, 1.57_f64, 0.97);
    let (l0, r0) = (0.165, 0.003225_f64);
    for (eps, printed) in [(0.05, 0.918), (0.10, 0.860), (0.15, 0.795), (0.20, 0.722)] {
        let work = gamma
            * P_OP
            * PI
            * r0
            * r0
            * l0
            * (a * (1.0 - (1.0 - k * eps).powi(3)) / (3.0 * k) - b * eps);
        let c2 = deg(30.0).cos().powi(2);
        let volume = |e: f64| PI * r0 * r0 * l0 * (1.0 - e) * (1.0 - (1.0 - e).powi(2) * c2) / 0.25;
        let closed = work / (P_OP * (volume(eps) - volume(0.0)));
        let eta = act.efficiency(eps, P_OP).unwrap();
        assert!((eta - closed).abs() < 1e-12, "{eta} vs {closed}");
        assert!(
            (eta - printed).abs() < 5e-4,
            "eps {eps}: {eta} vs printed {printed}"
        );
    }
}

/// Free strain of the elastic model at 450 kPa without prestrain, from the independent prototype
/// of model-reconstruction.md Appendix A.2 (3 printed digits: tolerance half a unit, plus the
/// prototype's root-finding resolution, 1e-3 in all).
#[test]
fn elastic_free_strain_matches_the_prototype_table() {
    let table = [
        (0.5e-3, [0.332, 0.331, 0.319, 0.298, 0.266, 0.221]),
        (3.0e-3, [0.070, 0.111, 0.145, 0.164, 0.163, 0.142]),
    ];
    for (t, row) in table {
        for (alpha0, printed) in [15.0, 20.0, 25.0, 30.0, 35.0, 40.0].into_iter().zip(row) {
            let law = elastic(alpha0, t, 0.0, StrainEnergyKind::Hookean);
            let free = QuasiStaticActuator::new(&law, None)
                .free_strain(450e3)
                .unwrap();
            assert!(
                (free - printed).abs() < 1e-3,
                "t {t}, alpha0 {alpha0}: {free} vs {printed}"
            );
        }
    }
}

/// Model E1 with δ = 0.2, t = 3 mm, α0 = 25°: closed-form threshold
/// `P_th = (2 t E' δ / r0) [(1+δ) cot² α0 − ν] / (2 cot² α0 − 1)` = 245 kPa, the contact force
/// at rest −134, −42, +51, +190 N at 100–450 kPa (Appendix A.2, printed to the newton), and the
/// numerical root of F(0, P) = 0 found here by bisection.
#[test]
fn elastic_threshold_closed_form_equals_numerical_root() {
    let law = elastic(25.0, 3e-3, 0.2, StrainEnergyKind::Hookean);
    let (t, r0, delta, nu) = (3e-3, 6e-3, 0.2, 0.5);
    let e_prime = 1.5e6 / (1.0 - nu * nu);
    let cot2 = 1.0 / deg(25.0).tan().powi(2);
    let closed = 2.0 * t * e_prime * delta / r0 * ((1.0 + delta) * cot2 - nu) / (2.0 * cot2 - 1.0);
    assert!((closed - 245e3).abs() < 0.5e3, "{closed}");
    assert!((law.threshold_pressure_pa() - closed).abs() < 1e-9 * closed);

    for (p, printed) in [
        (100e3, -134.0),
        (200e3, -42.0),
        (300e3, 51.0),
        (450e3, 190.0),
    ] {
        let f = law.contact_force(0.0, p).unwrap().force_n;
        assert!(
            (f - printed).abs() < 0.5 + 0.002 * printed.abs(),
            "{p}: {f}"
        );
    }
    let (mut lo, mut hi) = (0.0, 1e6);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if law.contact_force(0.0, mid).unwrap().force_n < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    assert!((0.5 * (lo + hi) - closed).abs() < 1e-6 * closed);
    // The lag pressure starts at the threshold.
    assert!((law.lag_pressure_pa(0.0).unwrap() - closed).abs() < 1e-9 * closed);
}

#[test]
fn elastic_muscle_makes_no_force_below_threshold_and_resists_in_the_lag_regime() {
    let law = elastic(25.0, 3e-3, 0.15, StrainEnergyKind::Hookean);
    let p_th = law.threshold_pressure_pa();
    assert!(p_th > 100e3 && p_th < 250e3, "{p_th}");
    for eps in [0.0, 0.05, 0.1, 0.2] {
        for p in [0.0, 0.5 * p_th, 0.999 * p_th] {
            let f = law.evaluate(eps, p).unwrap();
            assert_eq!(
                (f.force_n, f.dforce_dstrain_n, f.dforce_dpressure_m2),
                (0.0, 0.0, 0.0)
            );
        }
    }
    // Just above threshold the contact force at 5 % strain is negative: P < P_lag(0.05).
    let p = 1.01 * p_th;
    assert!(law.lag_pressure_pa(0.05).unwrap() > p);
    assert!(law.force_n(0.05, p).unwrap() < 0.0);
    assert!(law.force_n(0.0, p).unwrap() > 0.0);
}

#[test]
fn free_strain_falls_with_thickness_and_rises_with_pressure() {
    for law_kind in [StrainEnergyKind::Hookean, StrainEnergyKind::NeoHookean] {
        for alpha0 in [20.0, 25.0, 30.0, 35.0] {
            let mut previous = f64::INFINITY;
            for t in [0.5e-3, 1e-3, 2e-3, 3e-3] {
                let law = elastic(alpha0, t, 0.15, law_kind);
                let act = QuasiStaticActuator::new(&law, None);
                let free = act.free_strain(450e3).unwrap();
                assert!(free < previous, "{law_kind:?} alpha0 {alpha0} t {t}");
                previous = free;
                let mut below = 0.0;
                for p in [300e3, 350e3, 400e3, 450e3, 500e3] {
                    let free = act.free_strain(p).unwrap();
                    assert!(free > below, "{law_kind:?} alpha0 {alpha0} t {t} p {p}");
                    below = free;
                }
            }
        }
    }
}

/// Elastic free strain stays below the ideal free strain `1 − 1/(√3 cos α0)` (T23), and the
/// neo-Hookean law agrees with the Hookean one to first order (small strains, thin wall).
#[test]
fn elastic_free_strain_is_below_ideal_and_laws_agree_for_thin_walls() {
    for alpha0 in [20.0, 25.0, 30.0, 35.0, 40.0] {
        let ideal = 1.0 - 1.0 / (3.0_f64.sqrt() * deg(alpha0).cos());
        for t in [2e-3, 3e-3] {
            let law = elastic(alpha0, t, 0.15, StrainEnergyKind::Hookean);
            let free = QuasiStaticActuator::new(&law, None)
                .free_strain(450e3)
                .unwrap();
            assert!(free < ideal, "alpha0 {alpha0} t {t}");
        }
        // A 0.01 mm wall barely loads the braid: both laws give the ideal strain within 0.5 %
        // (the elastic deficit grows about linearly with t: about 0.3 % here, 14 % at 0.5 mm).
        for kind in [StrainEnergyKind::Hookean, StrainEnergyKind::NeoHookean] {
            let thin = elastic(alpha0, 0.01e-3, 0.0, kind);
            let free = QuasiStaticActuator::new(&thin, None)
                .free_strain(450e3)
                .unwrap();
            assert!(
                free < ideal && ideal - free < 0.005 * ideal,
                "{kind:?} {alpha0}: {free}"
            );
        }
        // At a small prestrain the two laws coincide to first order in δ: thresholds within 2δ.
        let delta = 0.01;
        let hooke = elastic(alpha0, 1e-3, delta, StrainEnergyKind::Hookean).threshold_pressure_pa();
        let neo =
            elastic(alpha0, 1e-3, delta, StrainEnergyKind::NeoHookean).threshold_pressure_pa();
        assert!(
            (hooke - neo).abs() < 2.0 * delta * hooke,
            "{alpha0}: {hooke} vs {neo}"
        );
    }
}

/// Friction lowers the free strain and the efficiency; with friction the blocked force falls by
/// exactly `f_s (1/κ_c) S_con(0) P` (S_con(0) = 2π r0 l0 for both contact readings; 1/κ_c is
/// the file's calibrated contact ratio).
#[test]
fn friction_lowers_blocked_force_by_the_static_contact_force() {
    let fam = Fam::from_json(&param_file("table3_fam.json")).unwrap();
    let with = fam.quasi_static(QuasiStaticRegime::Static);
    let without = QuasiStaticActuator::new(fam.force_law(), None);
    let ratio = fam.params().friction.unwrap().contact_ratio;
    let contact = 0.015 * ratio * 2.0 * PI * 0.003225 * 0.165 * P_OP;
    let drop = without.blocked_force_n(P_OP).unwrap() - with.blocked_force_n(P_OP).unwrap();
    assert!((drop - contact).abs() < 1e-9 * contact);
    assert!(with.free_strain(P_OP).unwrap() < without.free_strain(P_OP).unwrap());
    assert!(with.efficiency(0.1, P_OP).unwrap() < without.efficiency(0.1, P_OP).unwrap());
    // With the assumed constants f_k = 0.105 > f_s: kinetic friction f_k S P = 242 N (times
    // 1/κ_c) exceeds the 109 N blocked force, so a muscle held at the kinetic coefficient cannot contract at all.
    let kinetic = fam.quasi_static(QuasiStaticRegime::Kinetic);
    assert!(kinetic.blocked_force_n(P_OP).unwrap() < 0.0);
    assert!(matches!(
        kinetic.free_strain(P_OP),
        Err(sim_core::EvalError::NoSolution { .. })
    ));
}
