//! The Chapter III bundle against closed forms, fam-model's single-muscle results and the
//! issue's required behaviours (SEMU match, no fluid below threshold, continuity).

use crate::{SOURCE_PA, bundle_of, ch3_bundle, ch3_muscle, muscle};
use fam_model::{Fam, QuasiStaticRegime};
use recruitment::{Cycle, LagModel, MissionSettings, OperatingPoint, UnitRegime};

/// Relative tolerance of the SEMU match required by the issue.
const SEMU_RTOL: f64 = 1e-9;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn semu_matches_blocked_force_and_free_stroke_to_1e9() {
    let two_muscle_htpmu = bundle_of(
        vec![
            ("ltpmu", 1, ch3_muscle(1e-3)),
            ("htpmu", 2, ch3_muscle(2e-3)),
        ],
        LagModel::SlackBraid,
    );
    for bundle in [ch3_bundle(), two_muscle_htpmu] {
        let all = bundle.all_recruited();
        let semu = bundle.single_equivalent(SOURCE_PA).unwrap();
        // Recompute both sides through the public API rather than trusting the sizing report.
        let f_bundle = bundle.blocked_force_n(&all, SOURCE_PA).unwrap();
        let x_bundle = bundle.free_strain(&all, SOURCE_PA).unwrap();
        let single = Fam::new(semu.muscle.clone()).unwrap();
        let qs = single.quasi_static(QuasiStaticRegime::Static);
        let f_semu = qs.blocked_force_n(SOURCE_PA).unwrap();
        let x_semu = qs.free_strain(SOURCE_PA).unwrap();
        assert!(rel(f_semu, f_bundle) < SEMU_RTOL, "{f_semu} vs {f_bundle}");
        assert!(rel(x_semu, x_bundle) < SEMU_RTOL, "{x_semu} vs {x_bundle}");
        // Same bladder as the lowest-threshold unit, a larger braid.
        let low = &bundle.units()[bundle.lowest_threshold_unit()];
        assert!(
            semu.muscle.geometry.initial_braid_radius_m > low.geometry().initial_braid_radius_m()
        );
        assert_eq!(
            semu.muscle.force_law,
            low.muscle().params().force_law,
            "SEMU keeps the LTPMU bladder"
        );
    }
}

#[test]
fn blocked_force_follows_the_closed_form_sum_over_recruited_units() {
    // Reconstruction §1.5: F_bl = (P − P_th) π r0² (2 cot² α0 − 1) above threshold, 0 below.
    let b = ch3_bundle();
    let all = b.all_recruited();
    let r0: f64 = 0.006;
    let cot2 = 1.0 / 25.0_f64.to_radians().tan().powi(2);
    let area = std::f64::consts::PI * r0 * r0 * (2.0 * cot2 - 1.0);
    for p in [10e3, 100e3, 200e3, 300e3, SOURCE_PA] {
        let expected: f64 = b
            .threshold_pressures_pa()
            .iter()
            .map(|&p_th| (p - p_th).max(0.0) * area)
            .sum();
        let got = b.blocked_force_n(&all, p).unwrap();
        assert!(
            (got - expected).abs() <= 1e-9 * expected.max(1.0),
            "{p}: {got} vs {expected}"
        );
    }
}

#[test]
fn high_threshold_unit_draws_no_fluid_below_its_threshold() {
    let b = ch3_bundle();
    let p_th_high = b.threshold_pressures_pa()[1];
    for i in 0..=20 {
        let eps = 0.3 * i as f64 / 20.0;
        for j in 0..20 {
            let p = p_th_high * j as f64 / 20.0;
            let e = b.evaluate_pvr(eps, p).unwrap();
            assert_eq!(e.units[1].regime, UnitRegime::BelowThreshold);
            assert_eq!(e.units[1].volume_m3, 0.0);
            assert_eq!(e.units[1].force_n, 0.0);
        }
    }
}

#[test]
fn lag_unit_makes_no_force_and_inflates_to_its_own_free_strain() {
    let b = ch3_bundle();
    let htpmu = Fam::new(ch3_muscle(3e-3)).unwrap();
    let eps = 0.1;
    let p_lag = b.engagement_pressures_pa(eps).unwrap()[1];
    let p = 0.5 * (b.threshold_pressures_pa()[1] + p_lag);
    let e = b.evaluate_pvr(eps, p).unwrap();
    assert_eq!(e.units[1].regime, UnitRegime::Lag);
    assert_eq!(e.units[1].force_n, 0.0);
    // fam-model's own free strain of the 3 mm muscle at this pressure.
    let own = htpmu
        .quasi_static(QuasiStaticRegime::Static)
        .free_strain(p)
        .unwrap();
    assert!(
        (e.units[1].bladder_strain - own).abs() < 1e-12,
        "{} vs {own}",
        e.units[1].bladder_strain
    );
    let g = htpmu.geometry();
    let drawn = g.volume(own).unwrap().volume_m3 - g.volume(0.0).unwrap().volume_m3;
    assert!(rel(e.units[1].volume_m3, drawn) < 1e-9);
    assert!(e.units[1].volume_m3 > 0.0);
}

#[test]
fn pvr_free_stroke_is_the_low_threshold_units_free_stroke() {
    // With a slack braid the HTPMU stops pulling at its own free strain, so the unloaded
    // bundle contracts as far as the LTPMU alone.
    let b = ch3_bundle();
    let ltpmu = Fam::new(ch3_muscle(5e-4)).unwrap();
    let own = ltpmu
        .quasi_static(QuasiStaticRegime::Static)
        .free_strain(SOURCE_PA)
        .unwrap();
    let bundle = b.free_strain(&b.all_recruited(), SOURCE_PA).unwrap();
    assert!((bundle - own).abs() < 1e-12);
}

#[test]
fn slack_braid_is_continuous_where_contact_at_threshold_jumps() {
    // The reason for the lag-model decision: at ε = 0.05 fam-model's rule jumps at P_th.
    let eps = 0.05;
    let units = || {
        vec![
            ("ltpmu", 1, ch3_muscle(5e-4)),
            ("htpmu", 1, ch3_muscle(3e-3)),
        ]
    };
    let contact = bundle_of(units(), LagModel::ContactAtThreshold);
    let slack = bundle_of(units(), LagModel::SlackBraid);
    let p_th = slack.threshold_pressures_pa()[1];
    let (below, above) = (p_th * (1.0 - 1e-12), p_th * (1.0 + 1e-12));
    let jump = |b: &recruitment::Bundle| {
        b.evaluate_pvr(eps, above).unwrap().force_n - b.evaluate_pvr(eps, below).unwrap().force_n
    };
    assert!(
        jump(&contact) < -1.0,
        "contact rule jumps by {} N",
        jump(&contact)
    );
    assert!(
        jump(&slack).abs() < 1e-6,
        "slack braid jumps by {} N",
        jump(&slack)
    );
}

#[test]
fn units_with_equal_thresholds_recruit_together() {
    // P_th ∝ t/r0 at fixed angle and material, so (t, r0) and (2t, 2r0) share a threshold.
    let b = bundle_of(
        vec![
            ("small", 1, muscle(0.1, 0.005, 28.0, 1e-3, 1.5e6, 0.15)),
            ("large", 2, muscle(0.1, 0.010, 28.0, 2e-3, 1.5e6, 0.15)),
        ],
        LagModel::SlackBraid,
    );
    let th = b.threshold_pressures_pa();
    assert!(rel(th[0], th[1]) < 1e-12, "{th:?}");
    let p = th[0].max(th[1]);
    let before = b.evaluate_pvr(0.0, p * (1.0 - 1e-9)).unwrap();
    let after = b.evaluate_pvr(0.0, p * (1.0 + 1e-9)).unwrap();
    assert!(
        before
            .units
            .iter()
            .all(|u| u.regime == UnitRegime::BelowThreshold)
    );
    assert!(after.units.iter().all(|u| u.regime == UnitRegime::Engaged));
    assert!(after.units.iter().all(|u| u.force_n > 0.0));
}

#[test]
fn hydraulic_work_of_an_operating_point_matches_a_stieltjes_sum_along_the_path() {
    let b = ch3_bundle();
    let all = b.all_recruited();
    let point = OperatingPoint {
        force_n: 60.0,
        stroke_m: 0.012,
    };
    let op = b.operating_efficiency(&all, point, SOURCE_PA).unwrap();
    // Independent path integral: constant load, strain from 0 to x/l0, trapezoid Σ P̄ ΔV with
    // 4000 steps (second order; the kinks at regime changes cost O(h²) each, ≈ 1e-7 relative).
    let n = 4000;
    let (mut work, mut prev) = (0.0, (0.0, 0.0));
    for k in 0..=n {
        let eps = 0.12 * k as f64 / n as f64;
        let p = b
            .required_pressure_pa(eps, point.force_n, &all, SOURCE_PA)
            .unwrap();
        let v = b.evaluate_pvr(eps, p).unwrap().volume_m3;
        if k > 0 {
            work += 0.5 * (p + prev.0) * (v - prev.1);
        }
        prev = (p, v);
    }
    assert!(
        rel(op.hydraulic_work_j, work) < 1e-5,
        "{} vs {work}",
        op.hydraulic_work_j
    );
    assert!(op.integral_efficiency > op.throttled_efficiency);
    assert!(op.required_pressure_pa <= SOURCE_PA);
    let direct = point.force_n * point.stroke_m / (SOURCE_PA * op.volume_m3);
    assert!(rel(op.throttled_efficiency, direct) < 1e-14);
}

#[test]
fn inverse_dynamics_draws_the_peak_volume_each_cycle() {
    let b = ch3_bundle();
    let all = b.all_recruited();
    let cycles = [
        Cycle {
            load_n: 50.0,
            stroke_m: 0.005,
        },
        Cycle {
            load_n: 50.0,
            stroke_m: 0.015,
        },
        Cycle {
            load_n: 150.0,
            stroke_m: 0.003,
        },
    ];
    let settings = MissionSettings {
        source_pressure_pa: SOURCE_PA,
        cycle_period_s: 2.0,
        samples_per_cycle: 40,
    };
    let m = b.inverse_dynamics(&all, &cycles, &settings).unwrap();
    assert_eq!(m.history.len(), 3 * 40 + 1);
    assert_eq!(m.history.last().unwrap().time_s, 6.0);
    let total: f64 = m.cycles.iter().map(|c| c.volume_m3).sum();
    assert!(rel(m.history.last().unwrap().consumed_volume_m3, total) < 1e-12);
    for (k, c) in m.cycles.iter().enumerate() {
        // Peak of the raised cosine is mid-cycle.
        let mid = m.history[k * 40 + 20];
        assert!((mid.stroke_m - c.cycle.stroke_m).abs() < 1e-15);
        assert!(rel(mid.volume_m3, c.volume_m3) < 1e-12);
        assert!(rel(mid.pressure_pa, c.peak_pressure_pa) < 1e-12);
    }
    let work: f64 = cycles.iter().map(|c| c.load_n * c.stroke_m).sum();
    assert!(rel(m.throttled_efficiency, work / (SOURCE_PA * total)) < 1e-12);
}

#[test]
fn active_states_pressurise_only_recruited_units() {
    let b = ch3_bundle();
    let only_high = recruitment::RecruitmentState::new(vec![false, true]);
    assert_eq!(only_high.n_recruited(), 1);
    let e = b.evaluate_state(0.0, &only_high, SOURCE_PA).unwrap();
    assert_eq!(e.units[0].regime, UnitRegime::BelowThreshold);
    assert_eq!(e.units[0].volume_m3, 0.0);
    let alone = Fam::new(ch3_muscle(3e-3)).unwrap();
    let expected = fam_model::ForceLaw::force_n(alone.force_law(), 0.0, SOURCE_PA).unwrap();
    assert_eq!(e.force_n, expected);
    // The all-recruited state is passive recruitment.
    let all = b.all_recruited();
    assert_eq!(
        b.evaluate_state(0.03, &all, 2e5).unwrap(),
        b.evaluate_pvr(0.03, 2e5).unwrap()
    );
}

#[test]
fn resistive_force_is_off_by_default_and_piecewise_linear_when_enabled() {
    let b = ch3_bundle();
    assert!(b.resistive_force().is_none());
    let mut params = b.params().clone();
    params.resistive_force = Some(recruitment::ResistiveParams {
        stiffness_n: 200.0,
        buckling_force_n: 5.0,
    });
    let r = recruitment::Bundle::new(params).unwrap();
    let vented = recruitment::RecruitmentState::new(vec![true, false]);
    // Vented HTPMU at 1 % strain: below the plateau, −k ε.
    let with = r.evaluate_state(0.01, &vented, 2e5).unwrap();
    let without = b.evaluate_state(0.01, &vented, 2e5).unwrap();
    assert!((with.units[1].force_n - (-200.0 * 0.01)).abs() < 1e-12);
    assert_eq!(with.units[1].dforce_dstrain_n, -200.0);
    assert_eq!(with.units[0], without.units[0]);
    // Past the buckling strain (5 N / 200 N = 2.5 %): the plateau.
    let buckled = r.evaluate_state(0.1, &vented, 2e5).unwrap();
    assert_eq!(buckled.units[1].force_n, -5.0);
    assert_eq!(buckled.units[1].dforce_dstrain_n, 0.0);
    // An engaged unit is unaffected.
    let engaged = r.evaluate_pvr(0.01, SOURCE_PA).unwrap();
    assert_eq!(engaged.units[1].regime, UnitRegime::Engaged);
    assert_eq!(
        engaged.units[1],
        b.evaluate_pvr(0.01, SOURCE_PA).unwrap().units[1]
    );
    // Lag unit at 0.1 strain: resisted past its own free strain s, −min(k (ε − s), F_b).
    let p = 0.5 * (b.threshold_pressures_pa()[1] + b.engagement_pressures_pa(0.1).unwrap()[1]);
    let lag = r.evaluate_pvr(0.1, p).unwrap().units[1];
    assert_eq!(lag.regime, UnitRegime::Lag);
    let expected = -(200.0 * (0.1 - lag.bladder_strain)).min(5.0);
    assert!((lag.force_n - expected).abs() < 1e-12);
    // ∂F/∂P of the resisting lag unit (through s(P)) against a central difference (step
    // 1e-6 relative: truncation ≈ 1e-12, so 1e-6 relative agreement is ample).
    // A plateau high enough that the lag unit stays on the linear branch.
    let mut soft = b.params().clone();
    soft.resistive_force = Some(recruitment::ResistiveParams {
        stiffness_n: 200.0,
        buckling_force_n: 1e3,
    });
    let soft = recruitment::Bundle::new(soft).unwrap();
    let at = soft.evaluate_pvr(0.1, p).unwrap().units[1];
    let h = 1e-6 * p;
    let fd = (soft.evaluate_pvr(0.1, p + h).unwrap().units[1].force_n
        - soft.evaluate_pvr(0.1, p - h).unwrap().units[1].force_n)
        / (2.0 * h);
    assert!(
        fd > 0.0,
        "resistance falls as the bladder inflates further: {fd}"
    );
    assert!(
        rel(at.dforce_dpressure_m2, fd) < 1e-6,
        "{} vs {fd}",
        at.dforce_dpressure_m2
    );
    // The efficiency then uses the path sum; it still reports a finite, smaller efficiency.
    let point = OperatingPoint {
        force_n: 40.0,
        stroke_m: 0.008,
    };
    let a = b
        .operating_efficiency(&b.all_recruited(), point, SOURCE_PA)
        .unwrap();
    let c = r
        .operating_efficiency(&r.all_recruited(), point, SOURCE_PA)
        .unwrap();
    assert!(c.integral_efficiency.is_finite() && c.integral_efficiency > 0.0);
    assert!(c.required_pressure_pa >= a.required_pressure_pa);
}

/// Past its free strain the slack bundle's force is exactly zero over an interval, so any point
/// of that flat region is a root of `F_b(ε, P) = 0`; the free strain is its lower end (issue 20):
/// the force is positive just below it and zero just above it and beyond. A root finder that
/// stopped anywhere inside the flat region fails the first assertion.
#[test]
fn free_strain_is_the_lower_end_of_the_slack_bundles_zero_force_region() {
    let bundle = ch3_bundle();
    let all = bundle.all_recruited();
    let force = |eps: f64| bundle.evaluate_state(eps, &all, SOURCE_PA).unwrap().force_n;
    let free = bundle.free_strain(&all, SOURCE_PA).unwrap();
    // 1e-12 relative: a few hundred floating-point steps, far below any physical strain scale
    // and far above the bisection's final bracket of adjacent numbers.
    assert!(
        force(free * (1.0 - 1e-12)) > 0.0,
        "force just below the free strain"
    );
    assert_eq!(
        force(free * (1.0 + 1e-12)),
        0.0,
        "force just above the free strain"
    );
    // The flat region exists (so the test can tell its lower end from any other point): the
    // force is exactly zero well past the free strain.
    for excess in [1e-6, 1e-3, 1e-2] {
        assert_eq!(force(free + excess), 0.0, "force at free strain + {excess}");
    }
}
