//! Failures are clear errors that name the time and the state at fault (never printing the
//! state vector): a non-finite right-hand side, a model error (recoverable or not), a Zeno
//! execution, the step budget, invalid settings.

use hybrid_ode::{
    EventAction, EventKind, HybridSystem, InitialState, IntegrationError, IntegratorConfig,
};
use sim_core::{Bound, EvalError, Range};

use crate::problems::{BouncingBall, Robertson};
use crate::{SOLVERS, config};

/// x' = −x, except that the derivative is NaN (or the model refuses) from `t_bad_s` on.
struct BreaksAt {
    t_bad_s: f64,
    failure: Failure,
}

#[derive(Clone, Copy)]
enum Failure {
    NaN,
    Infinite,
    /// `EvalError::OutOfDomain` (recoverable) once x falls below 0.2.
    OutOfDomainBelow,
    /// `EvalError::NoSolution` (fatal) at `t_bad_s`.
    NoSolution,
}

impl HybridSystem for BreaksAt {
    fn n_states(&self) -> usize {
        1
    }
    fn rhs(&self, t_s: f64, x: &[f64], _mode: &[i32], f: &mut [f64]) -> Result<(), EvalError> {
        f[0] = -x[0];
        match self.failure {
            Failure::NaN if t_s >= self.t_bad_s => f[0] = f64::NAN,
            Failure::Infinite if t_s >= self.t_bad_s => f[0] = f64::INFINITY,
            Failure::OutOfDomainBelow if x[0] < 0.2 => {
                return Err(EvalError::OutOfDomain {
                    subsystem: "test",
                    quantity: "x",
                    value: x[0],
                    range: Range {
                        min: Bound::Inclusive(0.2),
                        max: Bound::Unbounded,
                    },
                });
            }
            Failure::NoSolution if t_s >= self.t_bad_s => {
                return Err(EvalError::NoSolution {
                    subsystem: "test",
                    quantity: "x",
                    lower: 0.0,
                    upper: 1.0,
                    reason: "no bracket".to_string(),
                });
            }
            _ => {}
        }
        Ok(())
    }
}

fn start() -> InitialState {
    InitialState {
        t_s: 0.0,
        x: vec![1.0],
        mode: vec![],
    }
}

#[test]
fn non_finite_rhs_is_an_error_at_that_time() {
    for &solver in SOLVERS {
        for failure in [Failure::NaN, Failure::Infinite] {
            let result = solver.integrate(
                &BreaksAt {
                    t_bad_s: 0.5,
                    failure,
                },
                &start(),
                1.0,
                &[],
                &config(1e-6, 1e-8, 1),
            );
            match result {
                Err(IntegrationError::NonFiniteDerivative {
                    t_s,
                    component,
                    value,
                    state,
                }) => {
                    println!("{solver:?}: non-finite derivative at t = {t_s}, state {state:?}");
                    // The backend retries ever smaller steps towards 0.5 s and gives up with the
                    // last failing trial point, which lies just after 0.5 s: within 1 ms (far
                    // below the 0.5 s a first large step would overshoot by).
                    assert!((0.5..0.501).contains(&t_s), "{solver:?}: t_s = {t_s}");
                    assert_eq!(component, 0);
                    assert!(!value.is_finite());
                    // The state is x = e^{-t} there (to the tolerance and the trial step).
                    assert!((state[0] - (-t_s).exp()).abs() < 1e-3, "{state:?}");
                }
                other => panic!("{solver:?}: expected NonFiniteDerivative, got {other:?}"),
            }
        }
    }
}

#[test]
fn recoverable_model_error_that_persists_names_time_and_state() {
    for &solver in SOLVERS {
        let result = solver.integrate(
            &BreaksAt {
                t_bad_s: 0.0,
                failure: Failure::OutOfDomainBelow,
            },
            &start(),
            3.0,
            &[],
            &config(1e-6, 1e-8, 1),
        );
        match result {
            Err(IntegrationError::Rhs { t_s, state, source }) => {
                println!(
                    "{solver:?}: {}",
                    IntegrationError::Rhs {
                        t_s,
                        state: state.clone(),
                        source: source.clone()
                    }
                );
                // x = e^{-t} reaches 0.2 at ln 5 = 1.609 s; the last refused trial point is where
                // the computed x falls below 0.2, at ln 5 to within the global error of the run
                // (a few 1e-6 s here; allow 1 ms).
                let t_limit = 5.0_f64.ln();
                assert!((t_s - t_limit).abs() < 1e-3, "{solver:?}: t_s = {t_s}");
                assert!(state[0] < 0.2 && state[0] > 0.2 - 1e-3, "{state:?}");
                assert!(matches!(source, EvalError::OutOfDomain { .. }));
            }
            other => panic!("{solver:?}: expected Rhs, got {other:?}"),
        }
    }
}

#[test]
fn fatal_model_error_stops_at_once() {
    for &solver in SOLVERS {
        let result = solver.integrate(
            &BreaksAt {
                t_bad_s: 0.25,
                failure: Failure::NoSolution,
            },
            &start(),
            1.0,
            &[],
            &config(1e-6, 1e-8, 1),
        );
        match result {
            Err(IntegrationError::Rhs { t_s, state, source }) => {
                // The first trial point at or after 0.25 s is reported; it is within one step
                // of 0.25 s (steps are well below 0.1 s at this tolerance).
                assert!((0.25..0.35).contains(&t_s), "{solver:?}: t_s = {t_s}");
                assert_eq!(state.len(), 1);
                assert!(matches!(source, EvalError::NoSolution { .. }));
            }
            other => panic!("{solver:?}: expected Rhs, got {other:?}"),
        }
    }
}

#[test]
fn zeno_ball_is_stopped_by_the_zeno_guard() {
    // e = 0.5: impacts at t1 = 0.4515 s, then intervals 0.903 · 0.5^k s, accumulating at
    // t1 + 0.903 = 1.355 s. Integrating past that would bounce forever.
    let ball = BouncingBall { e: 0.5 };
    let accumulation_s =
        (2.0_f64 / 9.81).sqrt() + 2.0 * (2.0_f64 * 9.81).sqrt() * 0.5 / (9.81 * 0.5);
    for &solver in SOLVERS {
        let started = std::time::Instant::now();
        let result = solver.integrate(
            &ball,
            &InitialState {
                t_s: 0.0,
                x: vec![1.0, 0.0],
                mode: vec![0],
            },
            3.0,
            &[],
            &config(1e-6, 1e-8, 2),
        );
        let elapsed = started.elapsed();
        match result {
            Err(IntegrationError::Zeno {
                t_s,
                n_events,
                window_s,
                event,
                state,
            }) => {
                println!(
                    "{solver:?}: zeno at t = {t_s} (accumulation {accumulation_s}), {n_events} events in {window_s:e} s, {:?} in {elapsed:?}",
                    state
                );
                assert_eq!(event, EventKind::Guard(0));
                // A burst (more than 10 of one guard within 10 ns) or the window rule (more than
                // 100 in 1 ns), whichever comes first near the accumulation point.
                assert!(n_events > 10);
                // It stops at the accumulation point, to the event-time resolution. Flights
                // whose apex is below atol are not resolved: their impact speed is uncertain by
                // up to √(2 g atol), so each lasts up to 2√(2 atol/g) (9e-5 s) in error, and
                // those errors sum geometrically to 2√(2 atol/g)/(1 − e) = 1.8e-4 s; allow twice
                // that for the global error of the resolved flights.
                let resolution_s = 2.0 * (2.0 * 1e-8 / 9.81_f64).sqrt() / (1.0 - ball.e);
                assert!(
                    (t_s - accumulation_s).abs() < 2.0 * resolution_s,
                    "{solver:?}: t_s = {t_s}"
                );
            }
            other => panic!("{solver:?}: expected Zeno, got {other:?}"),
        }
    }
}

#[test]
fn zeno_guard_limits_are_configurable() {
    for &solver in SOLVERS {
        // The same ball with a guard of 5 events per 10 ms stops much earlier, when intervals
        // fall below 2 ms: 0.903 · 0.5^k < 2e-3 from k = 9.
        let mut settings = config(1e-6, 1e-8, 2);
        settings.zeno.max_events = 5;
        settings.zeno.window_s = 1e-2;
        let result = solver.integrate(
            &BouncingBall { e: 0.5 },
            &InitialState {
                t_s: 0.0,
                x: vec![1.0, 0.0],
                mode: vec![0],
            },
            3.0,
            &[],
            &settings,
        );
        match result {
            Err(IntegrationError::Zeno {
                n_events, state, ..
            }) => {
                assert_eq!(n_events, 6);
                assert_eq!(state.len(), 2);
            }
            other => panic!("expected Zeno, got {other:?}"),
        }
    }
}

#[test]
fn step_budget_is_enforced_and_reported() {
    for &solver in SOLVERS {
        let mut settings = IntegratorConfig::new(1e-8, vec![1e-14, 1e-20, 1e-14]);
        settings.max_steps = 50;
        let result = solver.integrate(
            &Robertson {
                analytic: true,
                with_roots: false,
            },
            &InitialState {
                t_s: 0.0,
                x: vec![1.0, 0.0, 0.0],
                mode: vec![],
            },
            1e11,
            &[],
            &settings,
        );
        match result {
            Err(IntegrationError::StepBudgetExhausted {
                t_s,
                max_steps,
                state,
            }) => {
                assert_eq!(max_steps, 50);
                assert!(t_s > 0.0 && t_s < 1e11);
                assert_eq!(state.len(), 3);
            }
            other => panic!("expected StepBudgetExhausted, got {other:?}"),
        }
    }
}

#[test]
fn step_size_too_small_names_time_and_state() {
    // x' = x², x(0) = 1 blows up at t = 1.
    struct BlowUp;
    impl HybridSystem for BlowUp {
        fn n_states(&self) -> usize {
            1
        }
        fn rhs(&self, _t_s: f64, x: &[f64], _mode: &[i32], f: &mut [f64]) -> Result<(), EvalError> {
            f[0] = x[0] * x[0];
            Ok(())
        }
    }
    for &solver in SOLVERS {
        let result = solver.integrate(&BlowUp, &start(), 2.0, &[], &config(1e-6, 1e-8, 1));
        println!("{solver:?}: {result:?}");
        let (t_s, state) = match result {
            Err(IntegrationError::StepSizeTooSmall { t_s, state, .. })
            | Err(IntegrationError::ConvergenceFailure { t_s, state, .. })
            | Err(IntegrationError::ErrorTestFailures { t_s, state, .. })
            | Err(IntegrationError::NonFiniteDerivative { t_s, state, .. }) => (t_s, state),
            other => panic!("{solver:?}: expected a step failure, got {other:?}"),
        };
        // It fails near the blow-up time, with a large state.
        assert!((t_s - 1.0).abs() < 1e-2, "{solver:?}: t_s = {t_s}");
        assert!(state[0] > 100.0, "{state:?}");
    }
}

#[test]
fn invalid_settings_are_rejected_before_stepping() {
    for &solver in SOLVERS {
        let system = Robertson {
            analytic: true,
            with_roots: false,
        };
        let start = InitialState {
            t_s: 0.0,
            x: vec![1.0, 0.0, 0.0],
            mode: vec![],
        };
        let good = IntegratorConfig::new(1e-6, vec![1e-8; 3]);

        let short_atol = IntegratorConfig::new(1e-6, vec![1e-8; 2]);
        assert_eq!(
            solver.integrate(&system, &start, 1.0, &[], &short_atol),
            Err(IntegrationError::WrongLength {
                name: "atol",
                expected: 3,
                found: 2
            })
        );
        let mut negative_atol = good.clone();
        negative_atol.atol[1] = -1.0;
        assert!(matches!(
            solver.integrate(&system, &start, 1.0, &[], &negative_atol),
            Err(IntegrationError::InvalidSetting {
                name: "atol",
                index: Some(1),
                ..
            })
        ));
        let mut bad_rtol = good.clone();
        bad_rtol.rtol = f64::NAN;
        assert!(matches!(
            solver.integrate(&system, &start, 1.0, &[], &bad_rtol),
            Err(IntegrationError::InvalidSetting { name: "rtol", .. })
        ));
        assert!(matches!(
            solver.integrate(&system, &start, 0.0, &[], &good),
            Err(IntegrationError::InvalidSetting {
                name: "t_end_s",
                ..
            })
        ));
        assert!(matches!(
            solver.integrate(&system, &start, 1.0, &[0.5, 0.2], &good),
            Err(IntegrationError::InvalidSetting {
                name: "output_times_s",
                index: Some(1),
                ..
            })
        ));
        let nan_start = InitialState {
            t_s: 0.0,
            x: vec![1.0, f64::NAN, 0.0],
            mode: vec![],
        };
        assert!(matches!(
            solver.integrate(&system, &nan_start, 1.0, &[], &good),
            Err(IntegrationError::InvalidSetting {
                name: "x0",
                index: Some(1),
                ..
            })
        ));
        let short_start = InitialState {
            t_s: 0.0,
            x: vec![1.0],
            mode: vec![],
        };
        assert_eq!(
            solver.integrate(&system, &short_start, 1.0, &[], &good),
            Err(IntegrationError::WrongLength {
                name: "x0",
                expected: 3,
                found: 1
            })
        );
    }
}

#[test]
fn reset_errors_and_bad_time_events_are_reported() {
    for &solver in SOLVERS {
        struct BadReset;
        impl HybridSystem for BadReset {
            fn n_states(&self) -> usize {
                1
            }
            fn rhs(
                &self,
                _t_s: f64,
                x: &[f64],
                _mode: &[i32],
                f: &mut [f64],
            ) -> Result<(), EvalError> {
                f[0] = -x[0];
                Ok(())
            }
            fn next_time_event(&self, _t_s: f64, _mode: &[i32]) -> Option<hybrid_ode::TimeEvent> {
                Some(hybrid_ode::TimeEvent { t_s: 0.3, id: 4 })
            }
            fn reset(
                &self,
                event: EventKind,
                t_s: f64,
                x: &mut [f64],
                _mode: &mut [i32],
            ) -> Result<EventAction, EvalError> {
                let _ = (event, t_s);
                x[0] = f64::NAN;
                Ok(EventAction::Continue)
            }
        }
        // The reset writes NaN into the state: refused at the event time.
        match solver.integrate(
            &BadReset,
            &start(),
            1.0,
            &[],
            &IntegratorConfig::new(1e-6, vec![1e-8]),
        ) {
            Err(IntegrationError::NonFiniteState { t_s, component, .. }) => {
                assert_eq!(t_s, 0.3);
                assert_eq!(component, 0);
            }
            other => panic!("expected NonFiniteState, got {other:?}"),
        }
    }
}

#[test]
fn error_messages_are_lowercase_and_name_time() {
    let error = IntegrationError::StepSizeTooSmall {
        t_s: 1.5,
        h_s: 1e-15,
        state: vec![1.0, 2.0],
    };
    let message = error.to_string();
    // The state vector stays in the error, out of the message (issue 19).
    assert_eq!(message, "step size too small at t = 1.5 s (h = 1e-15 s)");
    assert_eq!(error.t_s(), Some(1.5));
    let zeno = IntegrationError::Zeno {
        t_s: 1.355,
        n_events: 101,
        window_s: 1e-9,
        event: EventKind::Guard(0),
        state: vec![0.0, 1e-9],
    };
    assert!(
        zeno.to_string()
            .starts_with("zeno guard: 101 events within 1e-9 s")
    );
}

/// ẋ = −1 through the guard `x − 0.5` (falling), whose reset nudges x back up by 5e-10: a
/// careless contact that fires again 5e-10 s later, over and over, at one instant.
struct Nudged;

impl HybridSystem for Nudged {
    fn n_states(&self) -> usize {
        1
    }
    fn rhs(&self, _t_s: f64, _x: &[f64], _mode: &[i32], f: &mut [f64]) -> Result<(), EvalError> {
        f[0] = -1.0;
        Ok(())
    }
    fn n_guards(&self) -> usize {
        1
    }
    fn guards(&self, _t_s: f64, x: &[f64], _mode: &[i32], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = x[0] - 0.5;
        Ok(())
    }
    fn guard_direction(&self, _guard_idx: usize, _mode: &[i32]) -> hybrid_ode::Crossing {
        hybrid_ode::Crossing::Falling
    }
    fn reset(
        &self,
        _event: EventKind,
        _t_s: f64,
        x: &mut [f64],
        _mode: &mut [i32],
    ) -> Result<EventAction, EvalError> {
        x[0] += 5e-10;
        Ok(EventAction::Continue)
    }
}

#[test]
fn a_burst_of_one_guard_at_one_instant_is_a_zeno_error_naming_guard_and_time() {
    for &solver in SOLVERS {
        // atol 1e-12: the guard's band (1e-12) is far below the nudge, so every nudge is a
        // genuine new crossing, 5e-10 s after the last.
        let result = solver.integrate(
            &Nudged,
            &InitialState {
                t_s: 0.0,
                x: vec![1.0],
                mode: vec![],
            },
            1.0,
            &[],
            &config(1e-8, 1e-12, 1),
        );
        match result {
            Err(IntegrationError::Zeno {
                t_s,
                n_events,
                window_s,
                event,
                ..
            }) => {
                assert_eq!(event, EventKind::Guard(0), "{solver:?}");
                // The default burst limit is 10: the 11th event within the re-detection window
                // (10 ns) of the first stops the run, long before 100 events in 1 ns.
                assert_eq!(n_events, 11, "{solver:?}");
                assert_eq!(window_s, 1e-8);
                // The first crossing is at 0.5 s; ten more follow 5e-10 s apart.
                assert!(
                    (t_s - (0.5 + 10.0 * 5e-10)).abs() < 1e-9,
                    "{solver:?}: {t_s}"
                );
            }
            other => panic!("{solver:?}: expected a Zeno burst, got {other:?}"),
        }
    }
}

/// Issue 19: a failure's message names the time and the component at fault, never the state
/// vector (which stays in the error's `state` field); `t_s()` and `component()` read them.
#[test]
fn messages_name_the_time_and_component_but_never_print_the_state_vector() {
    for &solver in SOLVERS {
        for failure in [Failure::NaN, Failure::NoSolution, Failure::OutOfDomainBelow] {
            let err = solver
                .integrate(
                    &BreaksAt {
                        t_bad_s: 0.5,
                        failure,
                    },
                    &start(),
                    5.0,
                    &[],
                    &config(1e-6, 1e-8, 1),
                )
                .unwrap_err();
            let message = err.to_string();
            assert!(!message.contains("state ["), "{solver:?}: {message}");
            assert!(message.contains("at t = "), "{solver:?}: {message}");
            assert!(err.t_s().is_some_and(|t| t > 0.0), "{err:?}");
            if matches!(failure, Failure::NaN) {
                assert_eq!(err.component(), Some(0), "{err:?}");
                assert!(message.contains("component 0"), "{message}");
            }
        }
    }
}
