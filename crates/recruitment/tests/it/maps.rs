//! The Chapter III studies: efficiency maps (grid shape, reach, the throttled efficiency
//! recomputed from its definition, the HTPMU regime of the points both reach against the
//! threshold pressure), the case study's missions, and named errors for empty or bad input.

use recruitment::{
    CaseStudy, Maps, RecruitmentError, UnitRegime, efficiency_map, high_threshold_unit,
};
use sim_core::ParamError;

use crate::{SOURCE_PA, ch3_bundle};

fn name_of(e: RecruitmentError) -> &'static str {
    match e {
        RecruitmentError::Param(
            ParamError::OutOfRange { name, .. } | ParamError::Inconsistent { name, .. },
        ) => name,
        other => panic!("not a named parameter error: {other:?}"),
    }
}

/// Force-major grid; a load above the blocked force is out of reach; every reached point's
/// throttled efficiency is `F x / (P_s V)` (its definition) and below 1.
#[test]
fn efficiency_map_covers_the_grid_and_marks_reach() {
    let bundle = ch3_bundle();
    let all = bundle.all_recruited();
    let f_bl = bundle.blocked_force_n(&all, SOURCE_PA).unwrap();
    let x_free = bundle.free_strain(&all, SOURCE_PA).unwrap() * bundle.initial_length_m();
    let forces = [0.05 * f_bl, 0.1 * f_bl, 1.2 * f_bl];
    let strokes = [0.1 * x_free, 0.3 * x_free];
    let map = efficiency_map(&bundle, &forces, &strokes, SOURCE_PA).unwrap();
    assert_eq!(map.len(), 6);
    assert!(
        map[4].is_none() && map[5].is_none(),
        "above the blocked force"
    );
    for (k, e) in map.iter().enumerate().take(4) {
        let e = e.unwrap();
        let (f, x) = (forces[k / 2], strokes[k % 2]);
        let expected = f * x / (SOURCE_PA * e.volume_m3);
        assert!((e.throttled_efficiency - expected).abs() < 1e-12 * expected);
        assert!(e.throttled_efficiency > 0.0 && e.throttled_efficiency < 1.0);
        assert!(e.required_pressure_pa <= SOURCE_PA * (1.0 + 1e-12));
    }
}

/// The Figs 26-27 grid spans 2.5-97.5 % of blocked force and free stroke; both_reach keeps only
/// points both actuators reach, and the HTPMU is below threshold exactly where the PVR's
/// required pressure is below the HTPMU's threshold pressure.
#[test]
fn maps_compare_pvr_and_semu_where_both_reach() {
    let bundle = ch3_bundle();
    let high = high_threshold_unit(&bundle);
    let th = bundle.threshold_pressures_pa();
    assert!(th.iter().all(|&p| p <= th[high]));
    let m = Maps::new(bundle, SOURCE_PA, 6).unwrap();
    let all = m.bundle.all_recruited();
    let f_bl = m.bundle.blocked_force_n(&all, SOURCE_PA).unwrap();
    assert!((m.forces[0] - 0.025 * f_bl).abs() < 1e-12 * f_bl);
    assert!((m.forces[5] - 0.975 * f_bl).abs() < 1e-12 * f_bl);
    assert_eq!(m.pvr.len(), 36);
    let both = m.both_reach().unwrap();
    let reached = m
        .pvr
        .iter()
        .zip(&m.single)
        .filter(|(a, b)| a.is_some() && b.is_some())
        .count();
    assert_eq!(both.len(), reached);
    assert!(both.len() > 5);
    let mut below = 0;
    for p in &both {
        let is_below = p.pvr.required_pressure_pa < th[high];
        assert_eq!(p.htpmu == UnitRegime::BelowThreshold, is_below, "{p:?}");
        below += usize::from(is_below);
    }
    assert!(below > 0 && below < both.len());
}

/// Empty axes, a one-point grid and a bad source pressure are named errors.
#[test]
fn maps_reject_empty_grids() {
    let bundle = ch3_bundle();
    assert_eq!(
        name_of(efficiency_map(&bundle, &[], &[0.01], SOURCE_PA).unwrap_err()),
        "forces"
    );
    assert_eq!(
        name_of(efficiency_map(&bundle, &[1.0], &[], SOURCE_PA).unwrap_err()),
        "strokes"
    );
    assert_eq!(
        name_of(efficiency_map(&bundle, &[1.0], &[0.01], f64::NAN).unwrap_err()),
        "source_pressure_pa"
    );
    assert_eq!(name_of(Maps::new(bundle, SOURCE_PA, 1).unwrap_err()), "n");
}

fn case() -> CaseStudy {
    CaseStudy {
        load_fractions_of_blocked_force: [0.15, 0.4, 0.7],
        strains: [0.02, 0.05, 0.1],
        cycle_period_s: 1.0,
        samples_per_cycle: 10,
        varying_displacement_strain_levels: vec![0, 2, 1],
        varying_load_load_levels: vec![1, 0],
    }
}

/// A mission's cycles are the case study's levels: strains at the low load, or loads at the
/// low strain, strokes as strain times the initial length.
#[test]
fn case_study_missions_follow_their_levels() {
    let bundle = ch3_bundle();
    let l0 = bundle.initial_length_m();
    let f_bl = bundle
        .blocked_force_n(&bundle.all_recruited(), SOURCE_PA)
        .unwrap();
    let c = case();
    let loads = c.loads_n(&bundle, SOURCE_PA).unwrap();
    assert!((loads[2] - 0.7 * f_bl).abs() < 1e-12 * f_bl);
    let disp = c.mission(&bundle, SOURCE_PA, false).unwrap();
    let strokes: Vec<f64> = disp.iter().map(|c| c.stroke_m / l0).collect();
    assert_eq!(strokes.len(), 3);
    for (got, want) in strokes.iter().zip([0.02, 0.1, 0.05]) {
        assert!((got - want).abs() < 1e-15);
    }
    assert!(disp.iter().all(|c| c.load_n == loads[0]));
    let load = c.mission(&bundle, SOURCE_PA, true).unwrap();
    assert_eq!(load.len(), 2);
    assert_eq!((load[0].load_n, load[1].load_n), (loads[1], loads[0]));
    assert!(load.iter().all(|c| (c.stroke_m - 0.02 * l0).abs() < 1e-15));
}

/// A level that is not 0, 1 or 2, or an empty mission, is a named error.
#[test]
fn case_study_bad_levels_are_named_errors() {
    let bundle = ch3_bundle();
    let mut c = case();
    c.varying_load_load_levels = vec![0, 3];
    assert_eq!(
        name_of(c.mission(&bundle, SOURCE_PA, true).unwrap_err()),
        "varying_load_load_levels"
    );
    c.varying_displacement_strain_levels.clear();
    assert_eq!(
        name_of(c.mission(&bundle, SOURCE_PA, false).unwrap_err()),
        "varying_displacement_strain_levels"
    );
}
