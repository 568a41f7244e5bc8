//! The robot's derived couplings ([`RobotParams::resolve`]) and studies
//! (`coupled_sim::robot::study`): every derived value against its definition, overrides,
//! named errors for bad input, the breakaway closed form against the climber's own force
//! balance, the peak search on functions with a known maximum, a study against its single
//! runs, and the calibration's bracketing and recovery of a known friction scale.

use coupled_sim::SimError;
use coupled_sim::robot::study::{
    CalibrationTargets, Knob, Merit, PeakSearch, PointMap, Sequential, Study, StudyError,
    breakaway_crank_m, calibrate, calibrated, climb_point, find_peak, peak_braid_angle,
};
use coupled_sim::robot::{Climber, RobotModel, RobotParams};
use fam_model::Fam;
use linkage_kinematics::{HoekenLeg, HoekenParams};
use sim_core::ParamError;
use sim_core::units::DEG;

use crate::robot::baseline;

/// The committed robot with `steps` steps (short runs for the tests that integrate).
fn short(steps: u32) -> RobotParams {
    let mut p = baseline();
    p.setup.gait.steps = steps;
    p
}

fn name_of(e: &ParamError) -> &'static str {
    match e {
        ParamError::OutOfRange { name, .. } | ParamError::Inconsistent { name, .. } => name,
        ParamError::Parse { .. } => "",
    }
}

/// Without overrides every derived value is its definition: `π r0²`, and `P_op` for the charge,
/// the relief and the top of the switch band, with the file's 1 % range and 0.9 band kept.
#[test]
fn resolve_derives_every_coupling_from_r0_and_the_operating_pressure() {
    let mut p = baseline();
    p.setup.overrides = Default::default();
    p.setup.operating_pressure_pa = Some(500e3);
    p.fam.geometry.initial_braid_radius_m = 4e-3;
    let r = p.resolve().unwrap();
    let s = &r.supply;
    assert!((s.line.inlet_area_m2 - std::f64::consts::PI * 16e-6).abs() < 1e-18);
    assert_eq!(s.accumulator.precharge_gauge_pressure_pa, 500e3);
    assert_eq!(s.relief.set_gauge_pressure_pa, 500e3);
    // table3_supply.json: 6.89 kPa at 689 kPa, 620.1-689 kPa.
    assert!((s.relief.regulation_range_pa - 5e3).abs() < 1e-9);
    assert_eq!(s.pressure_switch.high_gauge_pressure_pa, 500e3);
    assert!((s.pressure_switch.low_gauge_pressure_pa - 450e3).abs() < 1e-6);
    assert_eq!(r.setup.operating_pressure_pa, Some(500e3));
    assert_eq!(r.operating_pressure_pa(), 500e3);
    // Absent operating pressure: the supply file's charge pressure.
    p.setup.operating_pressure_pa = None;
    assert_eq!(p.resolve().unwrap().operating_pressure_pa(), 689e3);
}

/// A present override is used as written and leaves the other couplings derived.
#[test]
fn overrides_replace_only_what_they_name() {
    let mut p = baseline();
    // The committed setup pins the Table 3 inlet area as printed.
    assert_eq!(p.resolve().unwrap().supply.line.inlet_area_m2, 3.2674e-5);
    p.setup.operating_pressure_pa = Some(600e3);
    p.setup.overrides.relief_set_gauge_pressure_pa = Some(650e3);
    p.setup.overrides.precharge_gauge_pressure_pa = Some(550e3);
    let s = p.resolve().unwrap().supply;
    assert_eq!(s.relief.set_gauge_pressure_pa, 650e3);
    assert!((s.relief.regulation_range_pa - 6.5e3).abs() < 1e-9);
    assert_eq!(s.accumulator.precharge_gauge_pressure_pa, 550e3);
    assert_eq!(s.pressure_switch.high_gauge_pressure_pa, 600e3);
    assert_eq!(s.line.inlet_area_m2, 3.2674e-5);
}

/// Bad derived inputs are named errors, from `resolve` and from `RobotModel::new`.
#[test]
fn bad_couplings_are_named_errors() {
    let mut p = baseline();
    p.setup.operating_pressure_pa = Some(f64::NAN);
    assert_eq!(
        name_of(&p.resolve().unwrap_err()),
        "setup.operating_pressure_pa"
    );
    assert!(matches!(
        RobotModel::new(&p),
        Err(SimError::Param(ParamError::OutOfRange {
            name: "setup.operating_pressure_pa",
            ..
        }))
    ));
    let mut p = baseline();
    p.setup.overrides.inlet_area_m2 = Some(-1.0);
    assert_eq!(
        name_of(&p.resolve().unwrap_err()),
        "setup.overrides.inlet_area_m2"
    );
    let mut p = baseline();
    p.supply.relief.set_gauge_pressure_pa = 0.0;
    assert_eq!(
        name_of(&p.resolve().unwrap_err()),
        "supply.relief.set_gauge_pressure_pa"
    );
}

/// Each knob sets the field its path names, and rejects a value that is not positive and
/// finite with that path.
#[test]
fn knobs_set_their_path_and_reject_bad_values() {
    type Read = fn(&RobotParams) -> f64;
    let cases: [(Knob, Read); 6] = [
        (Knob::BraidAngle(0.5), |p| {
            p.fam.geometry.initial_braid_angle_rad
        }),
        (Knob::Radius(4e-3), |p| {
            p.fam.geometry.initial_braid_radius_m
        }),
        (Knob::Displacement(3e-8), |p| {
            p.supply.pump.displacement_m3_per_rev
        }),
        (Knob::Mass(2.0), |p| p.setup.body.mass_kg),
        (Knob::Pressure(7e5), |p| {
            p.setup.operating_pressure_pa.unwrap_or(0.0)
        }),
        (Knob::Voltage(6.0), |p| p.setup.voltage_v),
    ];
    for (knob, read) in cases {
        let mut p = baseline();
        knob.apply(&mut p).unwrap();
        assert_eq!(read(&p), knob.value(), "{knob:?}");
        let head = knob.path().split('.').next().unwrap();
        assert!(
            ["fam", "supply", "setup"].contains(&head),
            "{}",
            knob.path()
        );
    }
    let mut p = baseline();
    let e = Knob::Mass(f64::INFINITY).apply(&mut p).unwrap_err();
    assert_eq!(name_of(&e), "setup.body.mass_kg");
    let e = Knob::Radius(0.0).apply(&mut p).unwrap_err();
    assert_eq!(name_of(&e), "fam.geometry.initial_braid_radius_m");
}

/// The breakaway crank length makes the climber's own force balance at rest zero: net force
/// equals static capacity to rounding, for the committed robot at the T9 point and at another
/// angle, mass and operating pressure.
#[test]
fn breakaway_crank_zeroes_the_climbers_balance() {
    for (alpha_deg, mass, p_op) in [(36.2, 5.0, 689e3), (30.0, 3.0, 500e3)] {
        let mut p = baseline();
        p.setup.operating_pressure_pa = Some(p_op);
        let crank = breakaway_crank_m(&p, alpha_deg * DEG, mass).unwrap();
        p.fam.geometry.initial_braid_angle_rad = alpha_deg * DEG;
        p.setup.body.mass_kg = mass;
        p.leg = HoekenParams::standard(crank, p.leg.moment_arm_m, p.leg.max_crank_angle_rad);
        let fam = Fam::new(p.fam.clone()).unwrap();
        let climber = Climber::new(fam, HoekenLeg::new(p.leg).unwrap(), p.setup.body).unwrap();
        let drive = climber.drive(0.0, p_op).unwrap();
        let gap = drive.net_force_n - drive.static_capacity_n;
        assert!(gap.abs() < 1e-9 * climber.weight_n(), "{drive:?}");
    }
}

/// Friction that exceeds the blocked force, and an angle or mass out of range, are named
/// errors, not a negative or NaN length.
#[test]
fn breakaway_bad_input_is_an_error() {
    let mut p = baseline();
    if let Some(f) = p.fam.friction.as_mut() {
        f.contact_ratio = 3.0;
    }
    assert!(matches!(
        breakaway_crank_m(&p, 36.2 * DEG, 5.0),
        Err(StudyError::NoBreakaway { .. })
    ));
    let p = baseline();
    for (alpha, mass, name) in [
        (f64::NAN, 5.0, "alpha0_rad"),
        (1.6, 5.0, "alpha0_rad"),
        (0.5, -1.0, "mass_kg"),
    ] {
        match breakaway_crank_m(&p, alpha, mass) {
            Err(StudyError::Param(e)) => assert_eq!(name_of(&e), name),
            other => panic!("{alpha}, {mass}: {other:?}"),
        }
    }
}

/// The search finds the maximum of a smooth and of a kinked function with a known argmax
/// within its tolerance, in any scan order the map chooses.
#[test]
fn peak_search_finds_known_maxima() {
    /// A map that evaluates in reverse order (the library must not rely on the order).
    struct Reversed;
    impl PointMap for Reversed {
        fn map<P: Sync, R: Send>(&mut self, points: &[P], f: &(dyn Fn(&P) -> R + Sync)) -> Vec<R> {
            let mut out: Vec<R> = points.iter().rev().map(f).collect();
            out.reverse();
            out
        }
    }
    let search = PeakSearch::new(25.0, 40.0, 1.5, 1e-4).unwrap();
    for (top, f) in [
        (
            31.7,
            (|x: f64| Ok(-(x - 31.7) * (x - 31.7))) as fn(f64) -> Result<f64, StudyError>,
        ),
        (38.95, |x: f64| Ok(1.0 - (x - 38.95).abs())),
        (25.2, |x: f64| Ok(-(x - 25.2).abs())),
    ] {
        let peak = find_peak(&search, &f, &mut Reversed).unwrap();
        assert!((peak.at - top).abs() < 1e-4, "{top}: {peak:?}");
        assert!(
            (peak.value - f(top).unwrap()).abs() < 1e-4,
            "{top}: {peak:?}"
        );
        assert_eq!(search.scan_points().len(), 11);
        assert!(peak.evaluations > 11);
    }
}

/// Bad search settings and a map that drops points are named errors.
#[test]
fn peak_search_bad_input_is_an_error() {
    assert_eq!(
        name_of(&PeakSearch::new(40.0, 25.0, 1.0, 0.1).unwrap_err()),
        "hi"
    );
    assert_eq!(
        name_of(&PeakSearch::new(f64::NAN, 40.0, 1.0, 0.1).unwrap_err()),
        "lo"
    );
    assert_eq!(
        name_of(&PeakSearch::new(25.0, 40.0, 0.0, 0.1).unwrap_err()),
        "scan_step"
    );
    assert_eq!(
        name_of(&PeakSearch::new(25.0, 40.0, 1.0, -1.0).unwrap_err()),
        "tolerance"
    );
    struct Lossy;
    impl PointMap for Lossy {
        fn map<P: Sync, R: Send>(&mut self, _: &[P], _: &(dyn Fn(&P) -> R + Sync)) -> Vec<R> {
            Vec::new()
        }
    }
    let search = PeakSearch::new(25.0, 40.0, 5.0, 0.1).unwrap();
    assert!(matches!(
        find_peak(&search, &|x| Ok(x), &mut Lossy),
        Err(StudyError::MapLength {
            expected: 4,
            got: 0
        })
    ));
}

/// An empty study is a named error, and a study's points are its single runs, series-major.
#[test]
fn study_runs_its_grid_and_rejects_an_empty_one() {
    let p = short(2);
    let xs = vec![
        (30.0, Knob::BraidAngle(30.0 * DEG)),
        (34.0, Knob::BraidAngle(34.0 * DEG)),
    ];
    let series = vec![
        ("1kg".to_owned(), Knob::Mass(1.0)),
        ("3kg".to_owned(), Knob::Mass(3.0)),
    ];
    assert!(matches!(
        Study::run(&p, Vec::new(), series.clone(), 1e-6, &mut Sequential),
        Err(StudyError::EmptyGrid { what: "xs" })
    ));
    assert!(matches!(
        Study::run(&p, xs.clone(), Vec::new(), 1e-6, &mut Sequential),
        Err(StudyError::EmptyGrid { what: "series" })
    ));
    assert!(matches!(
        Study::run(&p, xs.clone(), series.clone(), f64::NAN, &mut Sequential),
        Err(StudyError::Param(ParamError::OutOfRange {
            name: "rtol",
            ..
        }))
    ));
    let study = Study::run(&p, xs.clone(), series.clone(), 1e-6, &mut Sequential).unwrap();
    for (s, (_, m)) in series.iter().enumerate() {
        for (i, (_, a)) in xs.iter().enumerate() {
            let single = climb_point(&p, &[*m, *a], 1e-6).unwrap();
            assert_eq!(study.points()[s][i], single);
        }
    }
    // Heavier robots climb slower at every angle (claim T10's direction).
    assert_eq!(study.rises_across_series(Merit::Velocity), (0, 2));
    assert!(study.points()[0][study.argmax(0, Merit::Efficiency)].efficiency > 0.0);
}

/// Settings of the affordable calibration tests: 2-step runs, a coarse peak search.
fn coarse_targets(peak_angle_deg: f64) -> CalibrationTargets {
    CalibrationTargets {
        zero_efficiency_angle_deg: 36.2,
        zero_efficiency_mass_kg: 5.0,
        peak_angle_deg,
        peak_mass_kg: 1.0,
        contact_ratio_bracket: (0.7, 1.5),
        peak_tolerance_deg: 0.05,
        search: PeakSearch::new(28.0, 38.0, 2.0, 0.02).unwrap(),
        rtol: 1e-6,
    }
}

/// A target no friction scale of the bracket reaches is a named error.
#[test]
fn calibration_outside_the_bracket_is_an_error() {
    let e = calibrate(&short(2), &coarse_targets(37.9), &mut Sequential).unwrap_err();
    match e {
        StudyError::NotBracketed {
            at_low_deg,
            at_high_deg,
            ..
        } => assert!(at_low_deg > at_high_deg, "{at_low_deg} {at_high_deg}"),
        other => panic!("{other:?}"),
    }
}

/// Synthetic case: the peak angle a known friction scale gives is the target; the calibration
/// recovers that scale (the peak moves about 3 deg per unit of 1/kappa_c, so a 0.05 deg
/// tolerance on the peak is about 0.02 on the scale) and the breakaway crank length for it.
#[test]
fn calibration_recovers_a_known_friction_scale() {
    let base = short(2);
    let truth = 1.05;
    let targets = coarse_targets(30.0);
    let known = calibrated(&base, truth, &targets).unwrap();
    let peak = peak_braid_angle(
        &known,
        &[Knob::Mass(1.0)],
        &targets.search,
        targets.rtol,
        &mut Sequential,
    )
    .unwrap();
    let targets = coarse_targets(peak.at);
    let fit = calibrate(&base, &targets, &mut Sequential).unwrap();
    assert!(
        (fit.best.contact_ratio - truth).abs() < 0.03,
        "{:?}",
        fit.search
    );
    assert!((fit.best.peak_angle_deg - peak.at).abs() < targets.peak_tolerance_deg);
    let crank = breakaway_crank_m(&fit.params, 36.2 * DEG, 5.0).unwrap();
    assert!((fit.params.leg.crank_m - crank).abs() < 1e-12);
    assert!(fit.search.len() >= 3);
}
