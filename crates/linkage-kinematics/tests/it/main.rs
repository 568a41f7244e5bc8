//! Integration tests of the Hoeken leg: published kinematics, loop closure, derivatives,
//! inverse maps and validation.
#![allow(clippy::unwrap_used)]

use linkage_kinematics::{AssemblyBranch, HoekenLeg, HoekenParams, OVERTRAVEL_RAD};
use proptest::prelude::*;
use sim_core::ParamError;
use sim_core::testing::{central_difference, close};
use std::f64::consts::FRAC_PI_2;

const L: f64 = 0.02;

fn standard() -> HoekenLeg {
    HoekenLeg::new(HoekenParams::standard(L, 0.03, FRAC_PI_2)).unwrap()
}

/// Standard Hoeken kinematics tabulated in model-reconstruction.md §1.8 (an independent
/// prototype, printed to 3 decimals of L: tolerance half a unit, 5e-4 L, plus 1e-4 L).
///
/// One printed number is not met: the slope at θ3 = 0 is printed as 1.04 L/rad, but by hand
/// (C' = (0, −L); (D − B)·D' = 0 with D − B = (2.5L, 0) gives D'_x = 0; (D − C)·D' = (D − C)·C'
/// with D − C = (1.5L, 2L) gives D'_y = −L; W' = −C' + 2D' = (0, −L)) it is exactly 1 L/rad. The
/// printed rise at 15° agrees with 1.0: its secant slope 0.288/0.2618 = 1.10 is the mean of 1.0
/// and 1.18. So 1.04 looks like a one-sided difference, and the test uses the exact value.
#[test]
fn standard_leg_matches_the_tabulated_rise_and_slope() {
    let leg = standard();
    let rise = [0.0, 0.288, 0.611, 0.953, 1.301, 1.651, 2.000];
    let slope = [1.00, 1.18, 1.28, 1.32, 1.34, 1.34, 1.33];
    for (k, (dy, dy_rate)) in rise.iter().zip(slope).enumerate() {
        let angle = (15.0 * k as f64).to_radians();
        let [y, y1, _] = leg.body_rise(angle).unwrap();
        assert!((y / L - dy).abs() < 6e-4, "{angle}: {}", y / L);
        // Slopes are printed to 2 decimals; at 75° the exact 1.3349 sits on the rounding
        // boundary and was printed as 1.34, so the bound is 6e-3 rather than 5e-3.
        assert!((y1 / L - dy_rate).abs() < 6e-3, "{angle}: {}", y1 / L);
    }
}

/// At θ3 = 0 the closed form gives D = (2.5L, 2L) and W = C + 2(D − C) = (4L, 4L).
#[test]
fn rest_pose_is_the_textbook_hoeken_position() {
    let pose = standard().pose(0.0).unwrap();
    let expect = |got: [f64; 2], want: [f64; 2]| {
        assert!(
            (got[0] - want[0]).abs() < 1e-15 && (got[1] - want[1]).abs() < 1e-15,
            "{got:?}"
        );
    };
    expect(pose.crank_tip_m, [L, 0.0]);
    expect(pose.rocker_joint_m, [2.5 * L, 2.0 * L]);
    expect(pose.claw_m, [4.0 * L, 4.0 * L]);
}

/// Hoeken's claw runs on a nearly straight line: drift below 1 % of L over 90° of crank.
#[test]
fn claw_path_is_straight_to_one_percent_of_the_crank() {
    let drift = standard().straight_line_deviation_m(360).unwrap();
    assert!(drift < 0.01 * L, "{}", drift / L);
}

#[test]
fn inverse_maps_round_trip() {
    let leg = standard();
    for angle in [0.0, 0.1, 0.7, 1.2, FRAC_PI_2] {
        let [x, _] = leg.contraction(angle).unwrap();
        assert!((leg.crank_angle_from_contraction(x).unwrap() - angle).abs() < 1e-7);
        let [y, _, _] = leg.body_rise(angle).unwrap();
        assert!((leg.crank_angle_from_rise(y).unwrap() - angle).abs() < 1e-12);
    }
    assert!(leg.crank_angle_from_contraction(0.031).is_err());
    assert!(leg.crank_angle_from_rise(-1e-3).is_err());
    assert!(leg.pose(-0.01).is_err() && leg.pose(f64::NAN).is_err());
}

#[test]
fn a_leg_that_cannot_assemble_names_the_angle() {
    // A rocker of 1.2L cannot reach the coupler once the crank tip is far from B.
    let mut params = HoekenParams::standard(L, 0.03, 1.2);
    params.rocker_m = 1.2 * L;
    params.coupler_m = 1.2 * L;
    let err = HoekenLeg::new(params).unwrap_err();
    let ParamError::Inconsistent { name, reason, .. } = &err else {
        panic!("{err:?}");
    };
    assert_eq!(*name, "max_crank_angle_rad");
    assert!(reason.contains("crank angle"), "{reason}");
    params = HoekenParams::standard(-L, 0.03, 1.2);
    assert!(matches!(
        HoekenLeg::new(params).unwrap_err(),
        ParamError::OutOfRange {
            name: "crank_m",
            ..
        }
    ));
    params = HoekenParams::standard(L, 0.03, 2.0);
    assert!(matches!(
        HoekenLeg::new(params).unwrap_err(),
        ParamError::OutOfRange {
            name: "max_crank_angle_rad",
            ..
        }
    ));
}

#[test]
fn parameters_round_trip_and_reject_unknown_fields() {
    let params = HoekenParams::standard(L, 0.03, 1.3);
    let json = serde_json::to_string(&params).unwrap();
    let back: HoekenParams = serde_json::from_str(&json).unwrap();
    assert_eq!(back, params);
    let typo = json.replace("crank_m", "crank_mm");
    assert!(
        serde_json::from_str::<HoekenParams>(&typo)
            .unwrap_err()
            .to_string()
            .contains("crank_mm")
    );
}

/// Hoeken-like legs: proportions within ±10 % of the standard ones, either branch checked
/// only where it assembles.
fn legs() -> impl Strategy<Value = HoekenLeg> {
    (
        5e-3..0.05_f64,
        0.9..1.1_f64,
        0.9..1.1_f64,
        0.9..1.1_f64,
        1.5..2.5_f64,
    )
        .prop_filter_map("assembles", |(l, k2, k1, k4, lambda)| {
            let mut p = HoekenParams::standard(l, 1.5 * l, 1.3);
            p.coupler_m *= k2;
            p.rocker_m *= k1;
            p.ground_m *= k4;
            p.claw_ratio = lambda;
            p.branch = AssemblyBranch::Clockwise;
            HoekenLeg::new(p).ok()
        })
}

proptest! {
    /// Chapman's eq. 25 holds at every pose, to rounding (1e-12 of r²).
    #[test]
    fn loop_closure_residual_vanishes(leg in legs(), fraction in 0.0..1.0_f64) {
        let pose = leg.pose(fraction * leg.params().max_crank_angle_rad).unwrap();
        let scale = leg.params().coupler_m.powi(2);
        prop_assert!(pose.loop_closure_residual_m2().abs() < 1e-12 * scale);
        // Both circle constraints hold.
        let [dx, dy] = pose.rocker_joint_m;
        let [cx, cy] = pose.crank_tip_m;
        let p = leg.params();
        prop_assert!(((dx - cx).hypot(dy - cy) - p.coupler_m).abs() < 1e-12 * p.coupler_m);
        prop_assert!((dx.hypot(dy - p.ground_m) - p.rocker_m).abs() < 1e-12 * p.rocker_m);
    }

    /// dΔy/dθ3 and d²Δy/dθ3² match central differences of Δy and dΔy/dθ3.
    #[test]
    fn rise_derivatives_match_finite_differences(leg in legs(), fraction in 0.01..0.99_f64) {
        let angle = fraction * leg.params().max_crank_angle_rad;
        let [_, d1, d2] = leg.body_rise(angle).unwrap();
        let fd1 = central_difference(|t| leg.body_rise(t).unwrap()[0], angle, 1.0, 1e-6);
        let fd2 = central_difference(|t| leg.body_rise(t).unwrap()[1], angle, 1.0, 1e-6);
        let scale = leg.params().crank_m;
        prop_assert!(close(d1, fd1, 1e-7, 1e-7 * scale), "{d1} vs {fd1}");
        prop_assert!(close(d2, fd2, 1e-6, 1e-6 * scale), "{d2} vs {fd2}");
    }
}

/// Inside the stroke the overtravel form is the checked form; past a stop by less than
/// `OVERTRAVEL_RAD` it still evaluates (continuing the rise smoothly), and beyond it errs.
#[test]
fn overtravel_extends_the_stroke_by_its_allowance_only() {
    let leg = standard();
    let top = leg.params().max_crank_angle_rad;
    for angle in [0.0, 0.3, top] {
        assert_eq!(
            leg.body_rise(angle).unwrap(),
            leg.body_rise_with_overtravel(angle).unwrap()
        );
    }
    let below = leg
        .body_rise_with_overtravel(-0.5 * OVERTRAVEL_RAD)
        .unwrap();
    assert!(leg.body_rise(-0.5 * OVERTRAVEL_RAD).is_err());
    // Δy(−δ) ≈ −δ Δy'(0): the rise continues through the stop with its slope (2 %: the
    // curvature term ½ δ Δy''/Δy' is about 0.6 % at δ = 0.025 rad).
    let slope0 = leg.body_rise(0.0).unwrap()[1];
    assert!(
        close(below[0], -0.5 * OVERTRAVEL_RAD * slope0, 2e-2, 0.0),
        "{below:?}"
    );
    let above = leg
        .body_rise_with_overtravel(top + 0.5 * OVERTRAVEL_RAD)
        .unwrap();
    assert!(above[0] > leg.body_rise(top).unwrap()[0]);
    assert!(
        leg.body_rise_with_overtravel(top + 1.01 * OVERTRAVEL_RAD)
            .is_err()
    );
    assert!(
        leg.body_rise_with_overtravel(-1.01 * OVERTRAVEL_RAD)
            .is_err()
    );
}

/// The committed parameter file builds a standard Hoeken leg that assembles over its 75°
/// stroke, with a body rise per step of 1.651 crank lengths (the tabulated rise at 75°) and a
/// mechanical advantage at the start of a step of dΔy/dx = L / r5 (dΔy/dθ3 = L at θ3 = 0,
/// dx/dθ3 = r5), whatever crank length `cargo xtask calibrate` wrote.
#[test]
fn committed_leg_parameters_build_the_documented_leg() {
    let path = format!(
        "{}/../../data/params/hoeken_leg.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(path).unwrap();
    let file: sim_core::ParamFile<HoekenParams> = sim_core::ParamFile::from_json(&text).unwrap();
    let p = file.params;
    let crank = p.crank_m;
    assert_eq!(
        p,
        HoekenParams::standard(crank, p.moment_arm_m, p.max_crank_angle_rad)
    );
    let leg = HoekenLeg::new(p).unwrap();
    let [rise, _, _] = leg.body_rise(75f64.to_radians()).unwrap();
    assert!((rise / crank - 1.651).abs() < 6e-4, "{}", rise / crank);
    let [_, d_rise, _] = leg.body_rise(0.0).unwrap();
    let [_, dx] = leg.contraction(0.0).unwrap();
    assert!((d_rise / dx - crank / p.moment_arm_m).abs() < 1e-12);
}

/// Issue 19: a leg of kilometre or atomic links is refused by name, not assembled.
#[test]
fn links_outside_the_physical_range_of_a_leg_are_named() {
    for crank in [1e3, 1e-300] {
        let err = HoekenLeg::new(HoekenParams::standard(crank, 0.03, FRAC_PI_2)).unwrap_err();
        assert!(
            matches!(
                err,
                ParamError::OutOfRange {
                    name: "crank_m",
                    ..
                }
            ),
            "{err}"
        );
        assert!(err.to_string().ends_with("[1e-6, 10]"), "{err}");
    }
    let err = HoekenLeg::new(HoekenParams::standard(L, 1e300, FRAC_PI_2)).unwrap_err();
    assert!(
        matches!(
            err,
            ParamError::OutOfRange {
                name: "moment_arm_m",
                ..
            }
        ),
        "{err}"
    );
}
