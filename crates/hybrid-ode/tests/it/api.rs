//! The public surface: the finite-difference Jacobian fallback, object safety, samples, serde of
//! results and settings, statistics; and a check of the test problems' analytic Jacobians.

use hybrid_ode::{
    BackendKind, Diffsol, HybridSystem, InitialState, Integrator, IntegratorConfig, Jacobian,
    Method, Stats, Trajectory,
};

use crate::SOLVERS;
use crate::problems::{BouncingBall, CoulombOscillator, Relay, Robertson, VanDerPol};

/// Central-difference check of an analytic Jacobian at `x`: every entry within `1e-6` relative
/// (central differences with step 1e-6 |x| have truncation error O(1e-12) relative, and
/// rounding O(1e-10) relative, for these polynomial right-hand sides).
fn check_jacobian(system: &dyn HybridSystem, x: &[f64], mode: &[i32]) {
    let n = system.n_states();
    let mut jac = vec![0.0; n * n];
    assert_eq!(
        system.jacobian(0.0, x, mode, &mut jac).unwrap(),
        Jacobian::Analytic
    );
    for col in 0..n {
        let step = 1e-6 * x[col].abs().max(1e-3);
        let mut plus = x.to_vec();
        let mut minus = x.to_vec();
        plus[col] += step;
        minus[col] -= step;
        let (mut f_plus, mut f_minus) = (vec![0.0; n], vec![0.0; n]);
        system.rhs(0.0, &plus, mode, &mut f_plus).unwrap();
        system.rhs(0.0, &minus, mode, &mut f_minus).unwrap();
        for row in 0..n {
            let fd = (f_plus[row] - f_minus[row]) / (2.0 * step);
            let analytic = jac[row * n + col];
            let scale = analytic.abs().max(fd.abs()).max(1e-3);
            assert!(
                (fd - analytic).abs() < 1e-6 * scale,
                "J[{row}][{col}]: {analytic} vs {fd}"
            );
        }
    }
}

#[test]
fn analytic_jacobians_of_the_test_problems_match_finite_differences() {
    check_jacobian(
        &Robertson {
            analytic: true,
            with_roots: false,
        },
        &[0.9, 3e-5, 0.1],
        &[],
    );
    check_jacobian(&VanDerPol { eps: 1e-6 }, &[1.5, -0.7], &[]);
    check_jacobian(&BouncingBall { e: 0.8 }, &[0.5, -1.0], &[0]);
    check_jacobian(
        &Relay {
            tau_s: 0.1,
            y_lo: 0.3,
            y_hi: 0.7,
        },
        &[0.5],
        &[1],
    );
    let oscillator = CoulombOscillator {
        mass_kg: 1.0,
        stiffness_n_per_m: 100.0,
        coulomb_n: 1.0,
        static_n: 1.5,
    };
    check_jacobian(&oscillator, &[0.05, 0.3], &[1]);
    check_jacobian(&oscillator, &[0.05, 0.3], &[-1]);
}

#[test]
fn finite_difference_fallback_matches_analytic_jacobian() {
    for &solver in SOLVERS {
        let start = InitialState {
            t_s: 0.0,
            x: vec![1.0, 0.0, 0.0],
            mode: vec![],
        };
        let config = IntegratorConfig::new(1e-7, vec![1e-13, 1e-19, 1e-13]);
        let analytic = solver
            .integrate(
                &Robertson {
                    analytic: true,
                    with_roots: true,
                },
                &start,
                4e10,
                &[],
                &config,
            )
            .unwrap();
        let fd = solver
            .integrate(
                &Robertson {
                    analytic: false,
                    with_roots: true,
                },
                &start,
                4e10,
                &[],
                &config,
            )
            .unwrap();
        // Newton converges to the same tolerance with either Jacobian; the two solutions differ
        // by at most the global error allowance 100 rtol relative.
        for (a, b) in analytic.final_x.iter().zip(&fd.final_x) {
            assert!(
                (a - b).abs() <= 100.0 * 1e-7 * a.abs(),
                "{solver:?}: {a} vs {b}"
            );
        }
        assert_eq!(analytic.events.len(), fd.events.len());
        for (a, b) in analytic.events.iter().zip(&fd.events) {
            assert!((a.t_s - b.t_s).abs() <= 100.0 * 1e-7 * a.t_s);
        }
        assert!(fd.stats.n_jacobian_evals > 0);
        println!(
            "{solver:?}: analytic {:?}\n  finite differences {:?}",
            analytic.stats, fd.stats
        );
    }
}

#[test]
fn backends_are_objects_and_systems_are_trait_objects() {
    let systems: Vec<Box<dyn HybridSystem>> = vec![
        Box::new(VanDerPol { eps: 1e-3 }),
        Box::new(Robertson {
            analytic: true,
            with_roots: false,
        }),
    ];
    let backend: &dyn Integrator = &Diffsol;
    for system in &systems {
        let n = system.n_states();
        let mut x0 = vec![0.0; n];
        x0[0] = 1.0;
        let run = backend
            .integrate(
                system.as_ref(),
                &InitialState {
                    t_s: 0.0,
                    x: x0,
                    mode: vec![],
                },
                0.1,
                &[0.0, 0.05, 0.1],
                &IntegratorConfig::new(1e-6, vec![1e-8; n]),
            )
            .unwrap();
        assert_eq!(run.samples.len(), 3);
        assert_eq!(run.samples[0].x[0], 1.0);
        assert_eq!(run.final_t_s, 0.1);
        assert_eq!(run.samples[2].x, run.final_x);
    }
}

#[test]
fn samples_follow_the_dense_output() {
    struct Decay;
    impl HybridSystem for Decay {
        fn n_states(&self) -> usize {
            1
        }
        fn rhs(
            &self,
            _t: f64,
            x: &[f64],
            _m: &[i32],
            f: &mut [f64],
        ) -> Result<(), sim_core::EvalError> {
            f[0] = -x[0];
            Ok(())
        }
    }
    let times: Vec<f64> = (0..=20).map(|k| 0.1 * f64::from(k)).collect();
    for &solver in SOLVERS {
        let rtol = 1e-8;
        let run = solver
            .integrate(
                &Decay,
                &InitialState {
                    t_s: 0.0,
                    x: vec![1.0],
                    mode: vec![],
                },
                2.0,
                &times,
                &IntegratorConfig::new(rtol, vec![1e-12]),
            )
            .unwrap();
        assert_eq!(run.samples.len(), times.len());
        for sample in &run.samples {
            // Interpolated values carry the step's local error plus interpolation error; allow
            // the same 100 rtol global allowance as elsewhere.
            let exact = (-sample.t_s).exp();
            assert!(
                (sample.x[0] - exact).abs() < 100.0 * rtol * exact,
                "{solver:?} {sample:?}"
            );
        }
    }
}

#[test]
fn results_and_settings_round_trip_through_json() {
    for &solver in SOLVERS {
        let run = solver
            .integrate(
                &BouncingBall { e: 0.8 },
                &InitialState {
                    t_s: 0.0,
                    x: vec![1.0, 0.0],
                    mode: vec![0],
                },
                1.5,
                &[0.25, 1.0],
                &IntegratorConfig::new(1e-6, vec![1e-8; 2]),
            )
            .unwrap();
        let json = serde_json::to_string(&run).unwrap();
        let back: Trajectory = serde_json::from_str(&json).unwrap();
        assert_eq!(back, run);
        assert_eq!(run.stats.n_events, run.events.len());
        // Stats serialise under their field names, for figure manifests.
        let stats = serde_json::to_value(run.stats).unwrap();
        for key in [
            "n_steps",
            "n_rejected_steps",
            "n_newton_iters",
            "n_jacobian_evals",
            "n_lu_factorizations",
            "n_events",
        ] {
            assert!(stats.get(key).is_some(), "missing {key}");
        }
        let _: Stats = serde_json::from_value(stats).unwrap();

        let config = IntegratorConfig::new(1e-6, vec![1e-8; 2]).with_method(Method::Esdirk34);
        let back: IntegratorConfig =
            serde_json::from_str(&serde_json::to_string(&config).unwrap()).unwrap();
        assert_eq!(back, config);
    }
}

/// `integrate` runs the backend the configuration names: the same trajectory as calling that
/// backend directly; CVODE without the `cvode` feature is a clear error, not a silent diffsol.
#[test]
fn integrate_follows_the_configured_backend() {
    let start = InitialState {
        t_s: 0.0,
        x: vec![1.0, 0.0, 0.0],
        mode: vec![],
    };
    let robertson = Robertson {
        analytic: true,
        with_roots: false,
    };
    let config = IntegratorConfig::new(1e-6, vec![1e-8, 1e-12, 1e-8]);
    let default = hybrid_ode::integrate(&robertson, &start, 10.0, &[], &config).unwrap();
    let direct = Diffsol
        .integrate(&robertson, &start, 10.0, &[], &config)
        .unwrap();
    assert_eq!(default, direct);
    let cvode_config = config.clone().with_backend(BackendKind::Cvode);
    let result = hybrid_ode::integrate(&robertson, &start, 10.0, &[], &cvode_config);
    #[cfg(feature = "cvode")]
    {
        let cvode = hybrid_ode::Cvode
            .integrate(&robertson, &start, 10.0, &[], &config)
            .unwrap();
        assert_eq!(result.unwrap(), cvode);
        assert_ne!(cvode, direct);
    }
    #[cfg(not(feature = "cvode"))]
    assert!(matches!(
        result,
        Err(hybrid_ode::IntegrationError::BackendNotBuilt {
            backend: BackendKind::Cvode,
            feature: "cvode"
        })
    ));
}
