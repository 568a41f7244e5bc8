//! The SEMU sizing rule (issue 20): the two exact solutions of the sizing equations (equal
//! blocked force and free strain at the source), found here by a route independent of
//! `size_semu` (bisection on the public bundle API, no quadratic), and the rule's choice of
//! the larger braid angle; under the contact-at-threshold reading the bundle's free strain
//! differs, and its SEMU is sized to that bundle.

use crate::{SOURCE_PA, ch3_bundle};
use fam_model::FamParams;
use recruitment::{Bundle, BundleParams, LagModel, UnitParams};

/// The Chapter III bundle under `lag_model`.
fn ch3_with(lag_model: LagModel) -> Bundle {
    Bundle::new(BundleParams {
        lag_model,
        ..ch3_bundle().params().clone()
    })
    .unwrap()
}

/// A one-muscle bundle of `template` with braid radius `r0` and angle `alpha` (None if that
/// muscle is invalid, e.g. its bladder thicker than its radius).
fn one_muscle(template: &FamParams, r0: f64, alpha: f64) -> Option<Bundle> {
    let mut muscle = template.clone();
    muscle.geometry.initial_braid_radius_m = r0;
    muscle.geometry.initial_braid_angle_rad = alpha;
    Bundle::new(BundleParams {
        units: vec![UnitParams {
            name: "candidate".into(),
            muscle_count: 1,
            muscle,
        }],
        lag_model: LagModel::SlackBraid,
        resistive_force: None,
    })
    .ok()
}

/// Bisection on `[lo, hi]` for the switch of `pred` from false to true, to adjacent numbers.
fn bisect(pred: impl Fn(f64) -> bool, mut lo: f64, mut hi: f64) -> f64 {
    while hi - lo > 4.0 * f64::EPSILON * hi.abs() {
        let mid = 0.5 * (lo + hi);
        if pred(mid) { hi = mid } else { lo = mid }
    }
    hi
}

/// The muscle at braid angle `alpha` with blocked force `force` (the blocked force is negative
/// up to some radius and rises with it beyond, so the switch of `F_bl ≥ force` is unique), and
/// its free strain at the source.
fn matched(template: &FamParams, alpha: f64, force: f64) -> Option<(f64, f64)> {
    let blocked = |r0: f64| {
        one_muscle(template, r0, alpha)
            .map(|b| b.blocked_force_n(&b.all_recruited(), SOURCE_PA).unwrap())
    };
    let thickness = 1.0005 * 5e-4;
    if blocked(0.2)? < force {
        return None;
    }
    let r0 = bisect(|r| blocked(r).is_some_and(|f| f >= force), thickness, 0.2);
    let b = one_muscle(template, r0, alpha)?;
    let free = b.free_strain(&b.all_recruited(), SOURCE_PA).ok()?;
    Some((r0, free))
}

/// Every `(r0, α0)` that matches `bundle`'s blocked force and free strain at the source, by a
/// 0.5° scan of the free-strain mismatch over 2–53° and bisection of each sign change.
fn solutions(bundle: &Bundle) -> Vec<(f64, f64)> {
    let all = bundle.all_recruited();
    let force = bundle.blocked_force_n(&all, SOURCE_PA).unwrap();
    let target = bundle.free_strain(&all, SOURCE_PA).unwrap();
    let template = bundle.units()[bundle.lowest_threshold_unit()]
        .muscle()
        .params()
        .clone();
    let mismatch = |alpha: f64| matched(&template, alpha, force).map(|(_, e)| e - target);
    let mut out = Vec::new();
    let angles: Vec<f64> = (4..=106)
        .map(|i| (0.5 * f64::from(i)).to_radians())
        .collect();
    for w in angles.windows(2) {
        let (Some(ga), Some(gb)) = (mismatch(w[0]), mismatch(w[1])) else {
            continue;
        };
        if ga.signum() != gb.signum() {
            let alpha = bisect(
                |a| mismatch(a).is_some_and(|g| g.signum() == gb.signum()),
                w[0],
                w[1],
            );
            out.push((matched(&template, alpha, force).unwrap().0, alpha));
        }
    }
    out
}

#[test]
fn the_sizing_equations_have_two_solutions_and_the_rule_takes_the_larger_braid_angle() {
    // The slack bundle's two solutions as issue 20 states them (10.19 mm / 30.93°, about
    // 5.57 mm / 19.0°), to 1 % in r0 and 0.1° in α0.
    let slack = ch3_with(LagModel::SlackBraid);
    let found = solutions(&slack);
    assert_eq!(found.len(), 2, "{found:?}");
    let [(r_small, a_small), (r_large, a_large)] = [found[0], found[1]];
    assert!((r_large / 10.19e-3 - 1.0).abs() < 0.01, "{r_large}");
    assert!(
        (a_large.to_degrees() - 30.93).abs() < 0.1,
        "{}",
        a_large.to_degrees()
    );
    assert!((r_small / 5.57e-3 - 1.0).abs() < 0.01, "{r_small}");
    assert!(
        (a_small.to_degrees() - 19.0).abs() < 0.1,
        "{}",
        a_small.to_degrees()
    );
    for bundle in [slack, ch3_with(LagModel::ContactAtThreshold)] {
        let found = solutions(&bundle);
        assert_eq!(found.len(), 2, "{:?}: {found:?}", bundle.lag_model());
        let (r_large, a_large) = found[1];
        let chosen = bundle.single_equivalent(SOURCE_PA).unwrap().muscle.geometry;
        // Both routes solve the same two equations to a few ulps of the free strain; its
        // slope in α0 at the root is of order 1, so 1e-9 relative leaves a wide margin, while
        // the other solution is more than 10° away.
        assert!(
            (chosen.initial_braid_angle_rad / a_large - 1.0).abs() < 1e-9,
            "{:?}: chosen {} deg, larger solution {} deg",
            bundle.lag_model(),
            chosen.initial_braid_angle_rad.to_degrees(),
            a_large.to_degrees()
        );
        assert!((chosen.initial_braid_radius_m / r_large - 1.0).abs() < 1e-9);
        assert!(found[1].1 - found[0].1 > 10f64.to_radians());
    }
}

#[test]
fn under_the_contact_reading_the_semu_is_sized_to_that_bundle() {
    let (slack, contact) = (
        ch3_with(LagModel::SlackBraid),
        ch3_with(LagModel::ContactAtThreshold),
    );
    let free = |b: &Bundle| b.free_strain(&b.all_recruited(), SOURCE_PA).unwrap();
    // The resisting HTPMU stops the unloaded bundle well short of the LTPMU's free strain.
    assert!(
        free(&contact) < 0.6 * free(&slack),
        "{} vs {}",
        free(&contact),
        free(&slack)
    );
    let semu = contact.single_equivalent(SOURCE_PA).unwrap();
    assert_eq!(semu.bundle.lag_model(), LagModel::ContactAtThreshold);
    let single = &semu.bundle;
    let blocked = |b: &Bundle| b.blocked_force_n(&b.all_recruited(), SOURCE_PA).unwrap();
    // 1e-9: the match tolerance of the sizing (bisection to adjacent numbers in α0).
    assert!((free(single) / free(&contact) - 1.0).abs() < 1e-9);
    assert!((blocked(single) / blocked(&contact) - 1.0).abs() < 1e-9);
    let other = slack.single_equivalent(SOURCE_PA).unwrap();
    assert!((free(&other.bundle) / free(&contact) - 1.0).abs() > 0.5);
}
