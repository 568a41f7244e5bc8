//! Reference solutions: Robertson and Van der Pol (Bari test set), CVODE's Robertson roots, and
//! the order of convergence in the tolerance.

use hybrid_ode::{EventKind, InitialState, IntegratorConfig};

use crate::SOLVERS;
use crate::problems::{
    ROBERTSON_CVODE_ROOT_Y1_S, ROBERTSON_CVODE_ROOT_Y3_S, ROBERTSON_REF_1E11, Robertson,
    VDPOL_REF_2, VanDerPol,
};

fn robertson_start() -> InitialState {
    InitialState {
        t_s: 0.0,
        x: vec![1.0, 0.0, 0.0],
        mode: vec![],
    }
}

/// Relative errors of the final state against a reference.
fn relative_errors(got: &[f64], reference: &[f64]) -> Vec<f64> {
    got.iter()
        .zip(reference)
        .map(|(g, r)| ((g - r) / r).abs())
        .collect()
}

fn robertson_config(rtol: f64) -> IntegratorConfig {
    // atol scaled to each component's size (y2 peaks at 3.6e-5 and ends near 8e-14), as the
    // Bari test set does (atol = 1e-6 rtol for ROBER), so every component is under relative
    // control down to its reference value.
    IntegratorConfig::new(rtol, vec![1e-6 * rtol, 1e-6 * rtol * 1e-7, 1e-6 * rtol])
}

#[test]
fn robertson_matches_bari_reference_at_1e11() {
    for &solver in SOLVERS {
        let rtol = 1e-8;
        let run = solver
            .integrate(
                &Robertson {
                    analytic: true,
                    with_roots: false,
                },
                &robertson_start(),
                1e11,
                &[],
                &robertson_config(rtol),
            )
            .unwrap();
        let errors = relative_errors(&run.final_x, &ROBERTSON_REF_1E11);
        println!(
            "robertson {solver:?} rtol {rtol:e}: relative errors {errors:?}, {:?}",
            run.stats
        );
        // The tolerance bounds the local error per step; the global error after ~10^3 steps over
        // 16 decades of time is allowed 100 rtol (two digits of accumulation), the usual
        // allowance in the Bari reports (mescd ≈ -log10(rtol) - 2 at worst).
        for (idx, error) in errors.iter().enumerate() {
            assert!(
                *error < 100.0 * rtol,
                "{solver:?} y{} relative error {error:e}",
                idx + 1
            );
        }
    }
}

#[test]
fn robertson_root_times_match_cvode() {
    for &solver in SOLVERS {
        let rtol = 1e-8;
        let run = solver
            .integrate(
                &Robertson {
                    analytic: true,
                    with_roots: true,
                },
                &robertson_start(),
                4e10,
                &[],
                &robertson_config(rtol),
            )
            .unwrap();
        let times: Vec<(EventKind, f64)> = run.events.iter().map(|e| (e.event, e.t_s)).collect();
        println!("robertson roots {solver:?}: {times:?}");
        assert_eq!(run.events.len(), 2, "{solver:?}: {times:?}");
        assert_eq!(run.events[0].event, EventKind::Guard(1));
        assert_eq!(run.events[1].event, EventKind::Guard(0));
        // CVODE's published roots come from its run at rtol 1e-4 (atol 1e-8, 1e-14, 1e-6),
        // printed to 5 digits. Our run at rtol 1e-8 is far more accurate, so the difference is
        // CVODE's own global error, which we bound by 10 times its rtol: 1e-3 relative. (Measured:
        // 4.1e-4 and 8.4e-4; the tight-tolerance roots are 0.264019 s and 2.07955e7 s, and a newer
        // CVODE release prints 2.6402e-01 and 2.0790e+07 for the same example.)
        let y3_error =
            (run.events[0].t_s - ROBERTSON_CVODE_ROOT_Y3_S).abs() / ROBERTSON_CVODE_ROOT_Y3_S;
        let y1_error =
            (run.events[1].t_s - ROBERTSON_CVODE_ROOT_Y1_S).abs() / ROBERTSON_CVODE_ROOT_Y1_S;
        println!("  relative differences to CVODE: y3 root {y3_error:e}, y1 root {y1_error:e}");
        assert!(y3_error < 1e-3, "{solver:?}: y3 root {y3_error:e}");
        assert!(y1_error < 1e-3, "{solver:?}: y1 root {y1_error:e}");
        // Self-consistency: the same roots at rtol 1e-6 agree with these to 100 × 1e-6 relative
        // (the global-error allowance used above).
        let loose = solver
            .integrate(
                &Robertson {
                    analytic: true,
                    with_roots: true,
                },
                &robertson_start(),
                4e10,
                &[],
                &robertson_config(1e-6),
            )
            .unwrap();
        assert_eq!(loose.events.len(), 2);
        for (tight_event, loose_event) in run.events.iter().zip(&loose.events) {
            let difference = (tight_event.t_s - loose_event.t_s).abs() / tight_event.t_s;
            assert!(
                difference < 1e-4,
                "{solver:?}: root moved by {difference:e} relative"
            );
        }
        // At the roots the guard values are zero to the state tolerance.
        assert!((run.events[0].x_before[2] - 0.01).abs() < 1e-8);
        assert!((run.events[1].x_before[0] - 1e-4).abs() < 1e-10);
    }
}

#[test]
fn van_der_pol_matches_bari_reference() {
    for &solver in SOLVERS {
        let rtol = 1e-8;
        let run = solver
            .integrate(
                &VanDerPol { eps: 1e-6 },
                &InitialState {
                    t_s: 0.0,
                    x: vec![2.0, 0.0],
                    mode: vec![],
                },
                2.0,
                &[],
                // Bari's VDPOL setting: atol = rtol.
                &IntegratorConfig::new(rtol, vec![rtol; 2]),
            )
            .unwrap();
        let errors = relative_errors(&run.final_x, &VDPOL_REF_2);
        println!(
            "vdpol {solver:?} rtol {rtol:e}: relative errors {errors:?}, {:?}",
            run.stats
        );
        // Two relaxation jumps on [0, 2] amplify the local error; allow 1000 rtol (the Bari
        // report's RADAU5/VODE runs reach mescd ≈ -log10(rtol) - 2.5 on this problem).
        for (idx, error) in errors.iter().enumerate() {
            assert!(
                *error < 1000.0 * rtol,
                "{solver:?} y{} relative error {error:e}",
                idx + 1
            );
        }
    }
}

/// The global error should be roughly proportional to the tolerance (tolerance
/// proportionality): the slope of log(error) against log(rtol) near 1.
#[test]
fn error_falls_with_tolerance() {
    for &solver in SOLVERS {
        let tolerances = [1e-5, 1e-6, 1e-7, 1e-8, 1e-9];
        let mut log_tol = Vec::new();
        let mut log_err = Vec::new();
        for &rtol in &tolerances {
            let run = solver
                .integrate(
                    &VanDerPol { eps: 1e-6 },
                    &InitialState {
                        t_s: 0.0,
                        x: vec![2.0, 0.0],
                        mode: vec![],
                    },
                    2.0,
                    &[],
                    &IntegratorConfig::new(rtol, vec![rtol; 2]),
                )
                .unwrap();
            let error = relative_errors(&run.final_x, &VDPOL_REF_2)
                .into_iter()
                .fold(0.0, f64::max);
            println!(
                "order check {solver:?}: rtol {rtol:e} error {error:e} steps {}",
                run.stats.n_steps
            );
            log_tol.push(rtol.log10());
            log_err.push(error.log10());
        }
        // Least-squares slope of log10(error) on log10(rtol).
        let n = log_tol.len() as f64;
        let mean_t = log_tol.iter().sum::<f64>() / n;
        let mean_e = log_err.iter().sum::<f64>() / n;
        let covariance: f64 = log_tol
            .iter()
            .zip(&log_err)
            .map(|(t, e)| (t - mean_t) * (e - mean_e))
            .sum();
        let variance: f64 = log_tol.iter().map(|t| (t - mean_t).powi(2)).sum();
        let slope = covariance / variance;
        println!("order check {solver:?}: slope {slope:.3}");
        // Error control on the local error gives a global error ∝ rtol^p with p close to 1 for a
        // well-behaved controller; allow 0.6..1.4 (step-size quantisation makes single points
        // noisy, the fit over four decades is not).
        assert!((0.6..1.4).contains(&slope), "{solver:?}: slope {slope}");
        // And the tightest tolerance must be more accurate than the loosest by >= 2 decades.
        assert!(
            log_err[0] - log_err[log_err.len() - 1] > 2.0,
            "{solver:?}: {log_err:?}"
        );
    }
}
