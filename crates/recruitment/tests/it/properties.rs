//! Properties over random valid bundles: continuity across thresholds and lag pressures, one
//! unit equals its muscle, the energy identity on quasi-static paths, partial derivatives
//! against finite differences, no fluid below threshold, and exact parameter round trips.

use crate::muscle;
use fam_model::{Fam, ForceLaw};
use proptest::prelude::*;
use recruitment::{Bundle, BundleParams, LagModel, UnitParams, UnitRegime};
use sim_core::testing::close;

/// Valid bundles: 1–3 units of 1–3 muscles sharing l0 ∈ [5, 20] cm, each with r0 ∈ [4, 10] mm,
/// t/r0 ∈ [0.03, 0.4], α0 ∈ [18, 35]°, E ∈ [0.8, 2.5] MPa and δ ∈ [0.05, 0.25] (thresholds from
/// a few kPa to a few hundred).
fn bundles(lag_model: LagModel) -> impl Strategy<Value = Bundle> {
    let unit = (
        4e-3..10e-3_f64,
        0.03..0.4_f64,
        18.0..35.0_f64,
        0.8e6..2.5e6_f64,
        0.05..0.25_f64,
        1..4_u32,
    );
    (0.05..0.2_f64, prop::collection::vec(unit, 1..4)).prop_map(move |(l0, units)| {
        Bundle::new(BundleParams {
            units: units
                .into_iter()
                .enumerate()
                .map(|(i, (r0, ratio, alpha, e, delta, n))| UnitParams {
                    name: format!("u{i}"),
                    muscle_count: n,
                    muscle: muscle(l0, r0, alpha, ratio * r0, e, delta),
                })
                .collect(),
            lag_model,
            resistive_force: None,
        })
        .unwrap()
    })
}

/// The smallest ideal free strain of the units: strains are drawn below it.
fn strain_limit(b: &Bundle) -> f64 {
    b.units()
        .iter()
        .map(|u| u.geometry().ideal_free_strain())
        .fold(f64::INFINITY, f64::min)
}

/// Force scale `P Σ n_i V_i'(0)/l0` \[N\]: the ideal force of the bundle at pressure `p`.
fn force_scale(b: &Bundle, p: f64) -> f64 {
    b.units()
        .iter()
        .map(|u| {
            let g = u.geometry();
            f64::from(u.muscle_count()) * p * g.volume(0.0).unwrap().dvolume_dstrain_m3
                / g.initial_length_m()
        })
        .sum()
}

/// `∫P dV − l0 ∫F dε` along the straight path from `a` to `b` in (strain, pressure), split
/// where any unit changes regime (located by bisection) and integrated by 5-point
/// Gauss–Legendre on 8 sub-panels of every regime-constant piece.
fn path_residual(bundle: &Bundle, a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    let l0 = bundle.initial_length_m();
    let at = |tau: f64| (a.0 + tau * (b.0 - a.0), a.1 + tau * (b.1 - a.1));
    let regimes = |tau: f64| -> Vec<UnitRegime> {
        let (e, p) = at(tau);
        bundle
            .evaluate_pvr(e, p)
            .unwrap()
            .units
            .iter()
            .map(|u| u.regime)
            .collect()
    };
    let integrand = |tau: f64| -> (f64, f64) {
        let (e, p) = at(tau);
        let s = bundle.evaluate_pvr(e, p).unwrap();
        let (de, dp) = (b.0 - a.0, b.1 - a.1);
        let p_dv = p * (s.dvolume_dstrain_m3 * de + s.dvolume_dpressure_m3_per_pa * dp);
        (p_dv, s.force_n * l0 * de)
    };
    const NODES: [f64; 5] = [
        0.0,
        -0.538_469_310_105_683_1,
        0.538_469_310_105_683_1,
        -0.906_179_845_938_664,
        0.906_179_845_938_664,
    ];
    const WEIGHTS: [f64; 5] = [
        0.568_888_888_888_888_9,
        0.478_628_670_499_366_5,
        0.478_628_670_499_366_5,
        0.236_926_885_056_189_1,
        0.236_926_885_056_189_1,
    ];
    let smooth = |lo: f64, hi: f64| -> (f64, f64) {
        let (mut hyd, mut mech) = (0.0, 0.0);
        let w = (hi - lo) / 8.0;
        for k in 0..8 {
            let mid = lo + (k as f64 + 0.5) * w;
            for (x, wt) in NODES.iter().zip(WEIGHTS) {
                let (h, m) = integrand(mid + 0.5 * w * x);
                hyd += 0.5 * w * wt * h;
                mech += 0.5 * w * wt * m;
            }
        }
        (hyd, mech)
    };
    let (mut hyd, mut mech) = (0.0, 0.0);
    let panels = 64;
    for k in 0..panels {
        let (mut lo, hi) = (k as f64 / panels as f64, (k + 1) as f64 / panels as f64);
        // Split at every regime change inside the panel.
        while regimes(lo) != regimes(hi) {
            let start = regimes(lo);
            let (mut l, mut h) = (lo, hi);
            while h - l > 1e-15 {
                let m = 0.5 * (l + h);
                if regimes(m) == start { l = m } else { h = m }
            }
            let (dh, dm) = smooth(lo, l);
            hyd += dh;
            mech += dm;
            lo = h;
        }
        let (dh, dm) = smooth(lo, hi);
        hyd += dh;
        mech += dm;
    }
    (hyd, mech)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Bundle force and volume are continuous in pressure across every unit's threshold and
    /// engagement (lag) pressure at any strain: a step of 1e-9 relative in pressure moves them
    /// by at most 1e-6 of the force scale (a jump would be a finite fraction of it).
    #[test]
    fn force_is_continuous_in_pressure_across_thresholds(b in bundles(LagModel::SlackBraid), f in 0.0..0.9_f64) {
        let eps = f * strain_limit(&b);
        let mut breaks = b.threshold_pressures_pa();
        breaks.extend(b.engagement_pressures_pa(eps).unwrap());
        for p in breaks.into_iter().filter(|p| p.is_finite() && *p > 0.0) {
            let lo = b.evaluate_pvr(eps, p * (1.0 - 1e-9)).unwrap();
            let hi = b.evaluate_pvr(eps, p * (1.0 + 1e-9)).unwrap();
            let scale = force_scale(&b, p);
            prop_assert!((hi.force_n - lo.force_n).abs() <= 1e-6 * scale,
                "force jumps by {} N at {p} Pa, ε = {eps}", hi.force_n - lo.force_n);
            let v_scale: f64 = b.units().iter().map(|u| f64::from(u.muscle_count()) * u.geometry().volume(0.0).unwrap().volume_m3).sum();
            prop_assert!((hi.volume_m3 - lo.volume_m3).abs() <= 1e-6 * v_scale,
                "volume jumps by {} m3 at {p} Pa", hi.volume_m3 - lo.volume_m3);
        }
    }

    /// A one-unit bundle is its muscle: with fam-model's contact rule everywhere; with the
    /// slack braid at and below the muscle's free strain, and past it the force is 0 where the
    /// muscle law reports resistance.
    #[test]
    fn one_unit_bundle_behaves_like_its_muscle(b in bundles(LagModel::SlackBraid), f in 0.0..1.5_f64, q in 0.0..1.0_f64) {
        let unit_params = b.params().units[0].clone();
        let fam = Fam::new(unit_params.muscle.clone()).unwrap();
        let one = |lag_model| Bundle::new(BundleParams {
            units: vec![UnitParams { muscle_count: 1, ..unit_params.clone() }],
            lag_model,
            resistive_force: None,
        }).unwrap();
        let (slack, contact) = (one(LagModel::SlackBraid), one(LagModel::ContactAtThreshold));
        let p = q * 600e3;
        let eps = f * 0.6 * fam.geometry().ideal_free_strain();
        let muscle = fam.force_law().evaluate(eps, p).unwrap();
        let c = contact.evaluate_pvr(eps, p).unwrap();
        prop_assert_eq!(c.force_n, muscle.force_n);
        prop_assert_eq!(c.dforce_dstrain_n, muscle.dforce_dstrain_n);
        prop_assert_eq!(c.dforce_dpressure_m2, muscle.dforce_dpressure_m2);
        let s = slack.evaluate_pvr(eps, p).unwrap();
        if muscle.force_n >= 0.0 {
            prop_assert_eq!(s.force_n, muscle.force_n);
        } else {
            prop_assert_eq!(s.force_n, 0.0);
        }
        let all = slack.all_recruited();
        prop_assert_eq!(slack.blocked_force_n(&all, p).unwrap(), fam.force_law().force_n(0.0, p).unwrap());
        if let Ok(own) = fam.quasi_static(fam_model::QuasiStaticRegime::Static).free_strain(p) {
            let bundle = slack.free_strain(&all, p).unwrap();
            prop_assert!((bundle - own).abs() < 1e-12, "{} vs {}", bundle, own);
        }
    }

    /// Energy: on a quasi-static path through (strain, pressure) that crosses thresholds and lag
    /// pressures, `∫P dV = ∫F dx + ΔU` to 1e-9 of the work scale. The integrals use only the
    /// returned force, volume partials and energies (regime changes located by bisection).
    #[test]
    fn hydraulic_work_is_mechanical_work_plus_stored_energy(
        b in bundles(LagModel::SlackBraid),
        pts in prop::collection::vec((0.0..0.8_f64, 0.0..500e3_f64), 2..5),
    ) {
        let limit = strain_limit(&b);
        let pts: Vec<(f64, f64)> = pts.into_iter().map(|(f, p)| (f * limit, p)).collect();
        let (mut hyd, mut mech) = (0.0, 0.0);
        for w in pts.windows(2) {
            let (h, m) = path_residual(&b, w[0], w[1]);
            hyd += h;
            mech += m;
        }
        let first = pts.first().unwrap();
        let last = pts.last().unwrap();
        let du = b.evaluate_pvr(last.0, last.1).unwrap().elastic_energy_j
            - b.evaluate_pvr(first.0, first.1).unwrap().elastic_energy_j;
        let scale = force_scale(&b, 500e3) * b.initial_length_m() * limit;
        prop_assert!((hyd - mech - du).abs() <= 1e-9 * scale,
            "∫P dV = {hyd}, ∫F dx = {mech}, ΔU = {du}, residual {}", hyd - mech - du);
    }

    /// Partial derivatives of force and volume against central differences, away from regime
    /// boundaries (where one-sided derivatives differ by design).
    #[test]
    fn partials_match_finite_differences(b in bundles(LagModel::SlackBraid), f in 0.01..0.8_f64, q in 0.01..1.0_f64) {
        let eps = f * strain_limit(&b);
        let p = q * 500e3;
        let (he, hp) = (1e-6 * eps.max(1e-3), 1e-6 * p);
        let same = |e: f64, pp: f64| b.evaluate_pvr(e, pp).unwrap().units.iter().map(|u| u.regime).collect::<Vec<_>>();
        let here = same(eps, p);
        prop_assume!(here == same(eps + he, p) && here == same(eps - he, p)
            && here == same(eps, p + hp) && here == same(eps, p - hp));
        let at = b.evaluate_pvr(eps, p).unwrap();
        let e = |e: f64, pp: f64| b.evaluate_pvr(e, pp).unwrap();
        let dfde = (e(eps + he, p).force_n - e(eps - he, p).force_n) / (2.0 * he);
        let dfdp = (e(eps, p + hp).force_n - e(eps, p - hp).force_n) / (2.0 * hp);
        let dvde = (e(eps + he, p).volume_m3 - e(eps - he, p).volume_m3) / (2.0 * he);
        let dvdp = (e(eps, p + hp).volume_m3 - e(eps, p - hp).volume_m3) / (2.0 * hp);
        // Central differences with a 1e-6 relative step: truncation ≈ 1e-12, rounding ≈ 1e-10
        // relative; 1e-6 of the scale leaves room for cancellation.
        let fs = force_scale(&b, 500e3);
        let vs: f64 = b.units().iter().map(|u| f64::from(u.muscle_count()) * u.geometry().volume(0.0).unwrap().dvolume_dstrain_m3).sum();
        prop_assert!(close(at.dforce_dstrain_n, dfde, 1e-6, 1e-6 * fs), "dF/dε {} vs {dfde}", at.dforce_dstrain_n);
        prop_assert!(close(at.dforce_dpressure_m2, dfdp, 1e-6, 1e-6 * fs / 500e3), "dF/dP {} vs {dfdp}", at.dforce_dpressure_m2);
        prop_assert!(close(at.dvolume_dstrain_m3, dvde, 1e-6, 1e-6 * vs), "dV/dε {} vs {dvde}", at.dvolume_dstrain_m3);
        prop_assert!(close(at.dvolume_dpressure_m3_per_pa, dvdp, 1e-6, 1e-6 * vs / 500e3), "dV/dP {} vs {dvdp}", at.dvolume_dpressure_m3_per_pa);
    }

    /// Below a unit's threshold it draws no fluid and makes no force, whatever the strain.
    #[test]
    fn no_fluid_below_threshold(b in bundles(LagModel::SlackBraid), f in 0.0..0.9_f64, q in 0.0..1.0_f64) {
        let eps = f * strain_limit(&b);
        let th = b.threshold_pressures_pa();
        let p_max = th.iter().copied().fold(0.0, f64::max);
        let p = q * p_max;
        let e = b.evaluate_pvr(eps, p).unwrap();
        for (u, &p_th) in e.units.iter().zip(&th) {
            if p < p_th {
                prop_assert_eq!(u.regime, UnitRegime::BelowThreshold);
                prop_assert_eq!(u.volume_m3, 0.0);
                prop_assert_eq!(u.force_n, 0.0);
            }
        }
    }

    /// Required pressure inverts the force: `F_b(ε, P_req) = F` to 1e-9 of the load.
    #[test]
    fn required_pressure_inverts_the_force(b in bundles(LagModel::SlackBraid), f in 0.0..0.5_f64, load in 0.05..0.95_f64) {
        let all = b.all_recruited();
        let eps = f * strain_limit(&b);
        let max_force = b.evaluate_pvr(eps, 500e3).unwrap().force_n;
        prop_assume!(max_force > 0.0);
        let target = load * max_force;
        let p = b.required_pressure_pa(eps, target, &all, 500e3).unwrap();
        let got = b.evaluate_pvr(eps, p).unwrap().force_n;
        prop_assert!((got - target).abs() <= 1e-9 * target, "{got} vs {target}");
    }

    /// Any accepted parameters survive JSON exactly.
    #[test]
    fn params_round_trip_through_json(b in bundles(LagModel::SlackBraid)) {
        let json = serde_json::to_string(b.params()).unwrap();
        let back: BundleParams = serde_json::from_str(&json).unwrap();
        prop_assert_eq!(&back, b.params());
    }
}
