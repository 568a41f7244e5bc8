//! The two integrator backends against each other (feature `cvode`): diffsol's BDF and CVODE's
//! run the same coupled systems through the same event layer, so the quantities the figures
//! report must agree to within the integration tolerance: the climbing robot's efficiency and
//! velocity, and the Ch. IV cycle efficiency and bandwidth.

use coupled_sim::robot::RobotModel;
use coupled_sim::tracking::metrics::{CycleSettings, bandwidth, cycle_metrics};
use coupled_sim::tracking::{Actuator, PumpOperation};
use hybrid_ode::BackendKind;

/// The baseline robot's ten-step climb at rtol 1e-8: efficiency, average velocity and the
/// number of events agree. Each backend's efficiency is within about 1e-8 relative of the exact
/// value at this tolerance (docs/PERFORMANCE.md: 5e-7 at rtol 1e-6), so 1e-6 relative between
/// the two leaves a factor 50 for error growth over the 40 events.
#[test]
fn both_backends_give_the_robots_efficiency() {
    let params = crate::robot::baseline();
    let model = RobotModel::new(&params).unwrap();
    let config = model.default_config(1e-8);
    let diffsol = model.run(&[], &config).unwrap();
    let cvode = model
        .run(&[], &config.clone().with_backend(BackendKind::Cvode))
        .unwrap();
    let relative = |a: f64, b: f64| (a - b).abs() / a.abs().max(b.abs());
    let (Some(eta_d), Some(eta_c)) = (diffsol.efficiency.defined(), cvode.efficiency.defined())
    else {
        panic!("{:?} {:?}", diffsol.outcome, cvode.outcome);
    };
    assert!(eta_d > 0.0);
    assert_eq!(diffsol.outcome, cvode.outcome);
    assert_eq!(diffsol.steps.len(), cvode.steps.len());
    assert_eq!(
        diffsol.trajectory.events.len(),
        cvode.trajectory.events.len()
    );
    let efficiency = relative(eta_d, eta_c);
    let velocity = relative(
        diffsol.average_velocity_m_per_s,
        cvode.average_velocity_m_per_s,
    );
    println!("robot: efficiency differs by {efficiency:.2e}, velocity by {velocity:.2e}");
    assert!(efficiency < 1e-6, "{efficiency:e}");
    assert!(velocity < 1e-6, "{velocity:e}");
}

/// The SEMU with continuous pumping at the nominal load: the cycle efficiency at 0.25 Hz
/// agrees to 1e-4 relative (both at the figures' rtol 1e-6, over 3 settling and 2 measured
/// cycles: each backend's error is of order rtol times the periods integrated, 1e-5), and the
/// bandwidth search makes the same verdict at every frequency it tries, so the two bandwidths
/// are equal (both bisect the same bracket to the same 5 %).
#[test]
fn both_backends_give_the_ch4_efficiency_and_bandwidth() {
    let case = crate::tracking::case();
    let p = crate::tracking::params(Actuator::Semu, PumpOperation::Continuous, 0.24);
    let on = |backend| CycleSettings {
        backend,
        ..case.cycles
    };
    let diffsol = cycle_metrics(&p, &on(BackendKind::Diffsol), &case.criterion).unwrap();
    let cvode = cycle_metrics(&p, &on(BackendKind::Cvode), &case.criterion).unwrap();
    assert!(diffsol.tracked && cvode.tracked);
    let (Some(eta_d), Some(eta_c)) = (diffsol.efficiency.defined(), cvode.efficiency.defined())
    else {
        panic!("tracked runs define their cycle efficiency: {diffsol:?} {cvode:?}");
    };
    let efficiency = (eta_d - eta_c).abs() / eta_d;
    println!("Ch. IV: cycle efficiency differs by {efficiency:.2e}");
    assert!(efficiency < 1e-4, "{efficiency:e}");

    let diffsol = bandwidth(&p, &on(BackendKind::Diffsol), &case.criterion).unwrap();
    let cvode = bandwidth(&p, &on(BackendKind::Cvode), &case.criterion).unwrap();
    println!(
        "Ch. IV: bandwidth {} Hz (diffsol) and {} Hz (CVODE)",
        diffsol.bandwidth_hz, cvode.bandwidth_hz
    );
    assert!(diffsol.bandwidth_hz > 0.0);
    assert_eq!(diffsol.bandwidth_hz, cvode.bandwidth_hz);
    assert_eq!(diffsol.first_failure_hz, cvode.first_failure_hz);
}
