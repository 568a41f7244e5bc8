//! Property tests: the virtual-work identity, ideal efficiency, every partial derivative
//! against finite differences, and exact parameter round trips.

use fam_model::{
    BladderParams, BraidFriction, ContactSurface, CorrectedForce, CorrectionParams,
    ElasticBladderForce, Fam, FamGeometry, FamParams, ForceEval, ForceLaw, ForceLawParams,
    FrictionParams, GeometryParams, IdealForce, QuasiStaticActuator, Slip, StrainEnergyKind,
};
use proptest::prelude::*;
use sim_core::testing::{central_difference, close};

/// Valid geometries: l0 in 2–50 cm, r0 in 1–20 mm, α0 in 5–54°.
fn geometries() -> impl Strategy<Value = FamGeometry> {
    (0.02..0.5_f64, 1e-3..20e-3_f64, 5.0..54.0_f64).prop_map(|(l0, r0, alpha0)| {
        FamGeometry::new(GeometryParams {
            initial_length_m: l0,
            initial_braid_radius_m: r0,
            initial_braid_angle_rad: alpha0.to_radians(),
        })
        .unwrap()
    })
}

/// A strain from a fraction: positive fractions of the ideal free strain (contraction), negative
/// ones of the extension limit `1 − 1/cos α0` (where the braid angle reaches 0).
fn strain_in(g: &FamGeometry, fraction: f64) -> f64 {
    if fraction >= 0.0 {
        fraction * g.ideal_free_strain()
    } else {
        -fraction * g.strain_domain().0
    }
}

/// Relative step 1e-6 gives central differences accurate to about 1e-9 relative for these
/// smooth laws; 1e-6 leaves room for cancellation where a derivative is small.
const FD_RTOL: f64 = 1e-6;

fn check_partials(law: &dyn Fn(f64, f64) -> ForceEval, eps: f64, p: f64) -> Result<(), String> {
    let at = law(eps, p);
    let d_eps = central_difference(|e| law(e, p).force_n, eps, 0.01, 1e-6);
    let d_p = central_difference(|q| law(eps, q).force_n, p, 1e3, 1e-6);
    let scale = at.force_n.abs().max(at.dforce_dstrain_n.abs() * 0.01);
    if !close(at.dforce_dstrain_n, d_eps, FD_RTOL, FD_RTOL * scale / 0.01) {
        return Err(format!("dF/dε {} vs fd {d_eps}", at.dforce_dstrain_n));
    }
    if !close(at.dforce_dpressure_m2, d_p, FD_RTOL, FD_RTOL * scale / p) {
        return Err(format!("dF/dP {} vs fd {d_p}", at.dforce_dpressure_m2));
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Eq. 1: the ideal force times dx equals P dV, to 1e-12 of the force scale P π r0² b.
    #[test]
    fn ideal_force_satisfies_virtual_work(g in geometries(), p in 1e3..2e6_f64, fraction in -0.9..1.2_f64) {
        let eps = strain_in(&g, fraction);
        let f = IdealForce::new(g).force_n(eps, p).unwrap();
        let dv_dx = g.volume(eps).unwrap().dvolume_dstrain_m3 / g.initial_length_m();
        let scale = p * g.rest_area_m2() * g.force_coefficients().1;
        prop_assert!((f - p * dv_dx).abs() <= 1e-12 * scale, "F {f} vs P dV/dx {}", p * dv_dx);
    }

    /// The analytic volume derivatives (eqs. 5, 16) match central differences of V itself.
    #[test]
    fn volume_derivatives_match_finite_differences(g in geometries(), fraction in -0.9..1.2_f64) {
        let eps = strain_in(&g, fraction);
        let v = g.volume(eps).unwrap();
        let fd1 = central_difference(|e| g.volume(e).unwrap().volume_m3, eps, 0.01, 1e-6);
        let fd2 = central_difference(|e| g.volume(e).unwrap().dvolume_dstrain_m3, eps, 0.01, 1e-6);
        let scale = g.volume(0.0).unwrap().volume_m3;
        prop_assert!(close(v.dvolume_dstrain_m3, fd1, FD_RTOL, FD_RTOL * scale));
        prop_assert!(close(v.d2volume_dstrain2_m3, fd2, FD_RTOL, FD_RTOL * scale));
    }

    /// Without losses all hydraulic work becomes output work: η_act = 1 (eq. 34), to the
    /// round-off of the deficit's integrand (a few ulps of `P dV/dε` each, 1e-14 in all), and
    /// never above 1 (the value a figure shows is an efficiency).
    #[test]
    fn ideal_actuator_efficiency_is_one(g in geometries(), p in 1e3..2e6_f64, fraction in 0.0..0.99_f64) {
        let law = IdealForce::new(g);
        let eta = QuasiStaticActuator::new(&law, None).efficiency(strain_in(&g, fraction), p).unwrap();
        prop_assert!((eta - 1.0).abs() < 1e-14, "{eta}");
        prop_assert!(eta <= 1.0, "{eta}");
    }

    #[test]
    fn corrected_partials_match_finite_differences(
        g in geometries(), gamma in 0.5..1.2_f64, k in 0.8..2.0_f64,
        p in 1e4..2e6_f64, fraction in -0.9..1.0_f64,
    ) {
        let law = CorrectedForce::new(g, CorrectionParams { force_correction: gamma, strain_correction: k }).unwrap();
        let eval = |e: f64, q: f64| law.evaluate(e, q).unwrap();
        prop_assert_eq!(check_partials(&eval, strain_in(&g, fraction), p), Ok(()));
    }

    #[test]
    fn elastic_partials_match_finite_differences(
        g in geometries(), t_fraction in 0.01..0.5_f64, modulus in 0.3e6..5e6_f64,
        delta in 0.0..0.4_f64, neo in any::<bool>(), p in 1e4..2e6_f64, fraction in -0.9..1.0_f64,
    ) {
        let kind = if neo { StrainEnergyKind::NeoHookean } else { StrainEnergyKind::Hookean };
        let t = t_fraction * g.initial_braid_radius_m();
        let bladder = BladderParams { thickness_m: t, youngs_modulus_pa: modulus, poisson_ratio: 0.5, hoop_prestrain: delta, strain_energy: kind };
        let law = ElasticBladderForce::new(g, bladder.material().unwrap(), t, delta).unwrap();
        let eval = |e: f64, q: f64| law.contact_force(e, q).unwrap();
        prop_assert_eq!(check_partials(&eval, strain_in(&g, fraction), p), Ok(()));
        // The threshold is where the contact force at rest vanishes.
        let p_th = law.threshold_pressure_pa();
        let at_threshold = law.contact_force(0.0, p_th).unwrap().force_n;
        prop_assert!(at_threshold.abs() <= 1e-9 * p_th.max(1.0) * g.rest_area_m2());
    }

    #[test]
    fn friction_partials_match_finite_differences(
        g in geometries(), fs in 0.0..0.2_f64, fk in 0.0..0.2_f64, lateral in any::<bool>(),
        p in 1e4..2e6_f64, fraction in -0.9..1.0_f64, v in -0.5..0.5_f64,
    ) {
        let friction = BraidFriction::new(FrictionParams {
            static_coefficient: fs, kinetic_coefficient: fk, stribeck_velocity_m_per_s: 0.15,
            contact_ratio: 1.0,
            contact_surface: if lateral { ContactSurface::Lateral } else { ContactSurface::FibreCrossing },
            sign_smoothing_velocity_m_per_s: 1e-2,
        }).unwrap();
        let eps = strain_in(&g, fraction);
        let f = friction.force(&g, eps, p, v).unwrap();
        let by_strain = central_difference(|e| friction.force(&g, e, p, v).unwrap().force_n, eps, 0.01, 1e-6);
        let by_pressure = central_difference(|q| friction.force(&g, eps, q, v).unwrap().force_n, p, 1e3, 1e-6);
        let by_velocity = central_difference(|w| friction.force(&g, eps, p, w).unwrap().force_n, v, 1e-2, 1e-6);
        let scale = friction.quasi_static_force_n(&g, eps, p, fam_model::QuasiStaticRegime::Static).unwrap().max(1e-9) + f.force_n.abs();
        prop_assert!(close(f.dforce_dstrain_n, by_strain, FD_RTOL, FD_RTOL * scale * 100.0), "{} vs {by_strain}", f.dforce_dstrain_n);
        prop_assert!(close(f.dforce_dpressure_m2, by_pressure, FD_RTOL, FD_RTOL * scale / p));
        prop_assert!(close(f.dforce_dvelocity_n_s_per_m, by_velocity, 1e-5, 1e-5 * scale / 1e-2), "{} vs {by_velocity}", f.dforce_dvelocity_n_s_per_m);
        // Friction always opposes the motion.
        prop_assert!(f.force_n * v >= 0.0);
        // The contact surface derivative matches its finite difference.
        let (_, ds) = friction.contact_surface_m2(&g, eps).unwrap();
        let ds_fd = central_difference(|e| friction.contact_surface_m2(&g, e).unwrap().0, eps, 0.01, 1e-6);
        prop_assert!(close(ds, ds_fd, FD_RTOL, FD_RTOL * g.rest_lateral_area_m2()));
    }

    /// The stick–slip sliding branch: partials match finite differences, the force opposes the
    /// slip direction, and at `ẋ → 0` it equals the static capacity (no jump at breakaway).
    #[test]
    fn sliding_friction_is_consistent(
        g in geometries(), fs in 0.0..0.2_f64, fk in 0.0..0.2_f64, contracting in any::<bool>(),
        p in 1e4..2e6_f64, fraction in -0.9..1.0_f64, speed in 1e-3..0.5_f64,
    ) {
        let friction = BraidFriction::new(FrictionParams {
            static_coefficient: fs, kinetic_coefficient: fk, stribeck_velocity_m_per_s: 0.15,
            contact_ratio: 0.7, contact_surface: ContactSurface::FibreCrossing,
            sign_smoothing_velocity_m_per_s: 1e-4,
        }).unwrap();
        let slip = if contracting { Slip::Contracting } else { Slip::Extending };
        let v = slip.sign() * speed;
        let eps = strain_in(&g, fraction);
        let f = friction.sliding_force(&g, eps, p, v, slip).unwrap();
        let force = |e: f64, q: f64, w: f64| friction.sliding_force(&g, e, q, w, slip).unwrap().force_n;
        let by_strain = central_difference(|e| force(e, p, v), eps, 0.01, 1e-6);
        let by_pressure = central_difference(|q| force(eps, q, v), p, 1e3, 1e-6);
        let by_velocity = central_difference(|w| force(eps, p, w), v, 1e-2, 1e-6);
        let capacity = friction.quasi_static_force_n(&g, eps, p, fam_model::QuasiStaticRegime::Static).unwrap();
        let scale = capacity.max(1e-9) + f.force_n.abs();
        prop_assert!(close(f.dforce_dstrain_n, by_strain, FD_RTOL, FD_RTOL * scale * 100.0));
        prop_assert!(close(f.dforce_dpressure_m2, by_pressure, FD_RTOL, FD_RTOL * scale / p));
        prop_assert!(close(f.dforce_dvelocity_n_s_per_m, by_velocity, 1e-5, 1e-5 * scale / 1e-2));
        prop_assert!(f.force_n * slip.sign() >= 0.0);
        // The regularised form is the sliding force times its sign tanh(|ẋ|/v_ε), which is not
        // exactly 1 below |ẋ| ≈ 19 v_ε (1 − tanh(10) = 4e-9 at the smallest speed drawn).
        let smooth = friction.force(&g, eps, p, v).unwrap().force_n;
        let regularised_sign = (speed / 1e-4).tanh();
        prop_assert!(close(f.force_n * regularised_sign, smooth, 1e-12, 1e-12 * scale));
        let at_rest = friction.sliding_force(&g, eps, p, 0.0, slip).unwrap().force_n;
        prop_assert!(close(at_rest * slip.sign(), capacity, 1e-12, 1e-12 * scale));
    }

    /// Any accepted parameter set survives JSON and back bit for bit (serde_json's
    /// float_roundtrip), and builds the same muscle.
    #[test]
    fn parameters_round_trip_through_json(
        l0 in 0.02..0.5_f64, r0 in 1e-3..20e-3_f64, alpha0 in 0.1..0.95_f64,
        gamma in 0.5..1.2_f64, k in 0.8..2.0_f64, fs in 0.0..0.2_f64,
    ) {
        let params = FamParams {
            geometry: GeometryParams { initial_length_m: l0, initial_braid_radius_m: r0, initial_braid_angle_rad: alpha0 },
            force_law: ForceLawParams::Corrected(CorrectionParams { force_correction: gamma, strain_correction: k }),
            friction: Some(FrictionParams {
                static_coefficient: fs, kinetic_coefficient: 0.105, stribeck_velocity_m_per_s: 0.15,
                contact_ratio: 1.0, contact_surface: ContactSurface::FibreCrossing,
                sign_smoothing_velocity_m_per_s: 1e-4,
            }),
        };
        let json = serde_json::to_string(&sim_core::ParamFile { source: "proptest".into(), params: params.clone() }).unwrap();
        let fam = Fam::from_json(&json).unwrap();
        prop_assert_eq!(fam.params(), &params);
    }
}
