//! Closed-form event problems: impact times of a bouncing ball, switching times of a relay with
//! hysteresis, reversals of a mass-spring with Coulomb friction and stiction; time events; the
//! direction filter. Event counts must not depend on the tolerance.

use hybrid_ode::{
    Crossing, EventAction, EventKind, HybridSystem, InitialState, IntegratorConfig, Jacobian,
    TimeEvent, Trajectory,
};
use sim_core::EvalError;

use crate::problems::{BouncingBall, CoulombOscillator, G_M_PER_S2, Relay};
use crate::{SOLVERS, Solver, config};

/// Bound on an event-time error derived from the tolerance: a guard value known to
/// `rtol * scale + atol` (the local error the step control promises on the state the guard
/// reads) shifts its zero by that over the guard's slope |dg/dt| at the crossing; a factor 100
/// allows for the accumulation of local errors into the global error over the run (as in the
/// reference tests).
fn event_time_bound(rtol: f64, atol: f64, scale: f64, slope: f64) -> f64 {
    100.0 * (rtol * scale + atol) / slope
}

fn event_times(run: &Trajectory) -> Vec<f64> {
    run.events.iter().map(|e| e.t_s).collect()
}

fn ball_run(solver: Solver, rtol: f64) -> Trajectory {
    solver
        .integrate(
            &BouncingBall { e: 0.8 },
            &InitialState {
                t_s: 0.0,
                x: vec![1.0, 0.0],
                mode: vec![0],
            },
            3.0,
            &[],
            &config(rtol, rtol * 1e-2, 2),
        )
        .unwrap()
}

#[test]
fn bouncing_ball_impact_times() {
    let ball = BouncingBall { e: 0.8 };
    // Impacts accumulate at t1 + 2 v1 e / (g (1 - e)) = 4.06 s; stop at 3 s, after 6 impacts.
    let expected = ball.impact_times(1.0, 3.0);
    // The last expected impact must be well inside the run, so the count is unambiguous.
    assert!(3.0 - expected[expected.len() - 1] > 0.1);
    for &solver in SOLVERS {
        let mut counts = Vec::new();
        for rtol in [1e-6, 1e-8] {
            let run = ball_run(solver, rtol);
            counts.push(run.events.len());
            let times = event_times(&run);
            assert_eq!(
                times.len(),
                expected.len(),
                "{solver:?} rtol {rtol:e}: {times:?}"
            );
            let v1 = (2.0 * G_M_PER_S2).sqrt();
            let mut max_error: f64 = 0.0;
            for (k, (got, want)) in times.iter().zip(&expected).enumerate() {
                // Guard h has slope |v| = v1 e^k at impact k; the state scale is h0 = 1 m.
                let bound = event_time_bound(rtol, rtol * 1e-2, 1.0, v1 * 0.8_f64.powi(k as i32));
                let error = (got - want).abs();
                max_error = max_error.max(error);
                assert!(
                    error < bound,
                    "{solver:?} rtol {rtol:e} impact {k}: {error:e} >= {bound:e}"
                );
            }
            println!(
                "ball {solver:?} rtol {rtol:e}: {} impacts, max |dt| {max_error:e} s, {:?}",
                times.len(),
                run.stats
            );
            // The reset really happened: the mode counts impacts, the velocity flipped.
            assert_eq!(run.final_mode, vec![expected.len() as i32]);
            let first = &run.events[0];
            assert!(first.x_before[1] < 0.0 && first.x_after[1] > 0.0);
            assert!((first.x_after[1] + 0.8 * first.x_before[1]).abs() < 1e-12);
        }
        assert_eq!(
            counts[0], counts[1],
            "{solver:?}: counts differ between tolerances"
        );
    }
}

#[test]
fn relay_switching_times() {
    let relay = Relay {
        tau_s: 0.1,
        y_lo: 0.3,
        y_hi: 0.7,
    };
    let expected = relay.switch_times(1.0);
    assert!(1.0 - expected[expected.len() - 1] > 0.01);
    for &solver in SOLVERS {
        let mut counts = Vec::new();
        for rtol in [1e-6, 1e-8] {
            let atol = rtol * 1e-2;
            let run = solver
                .integrate(
                    &relay,
                    &InitialState {
                        t_s: 0.0,
                        x: vec![0.0],
                        mode: vec![1],
                    },
                    1.0,
                    &[],
                    &config(rtol, atol, 1),
                )
                .unwrap();
            counts.push(run.events.len());
            let times = event_times(&run);
            assert_eq!(
                times.len(),
                expected.len(),
                "{solver:?} rtol {rtol:e}: {times:?}"
            );
            let mut max_error: f64 = 0.0;
            for (k, (got, want)) in times.iter().zip(&expected).enumerate() {
                // |dy/dt| at either threshold is (1 - 0.7)/τ = 0.3/τ = 3 /s; y is of order 1.
                let bound = event_time_bound(rtol, atol, 1.0, 0.3 / relay.tau_s);
                let error = (got - want).abs();
                max_error = max_error.max(error);
                assert!(
                    error < bound,
                    "{solver:?} rtol {rtol:e} switch {k}: {error:e} >= {bound:e}"
                );
            }
            // Modes alternate off, on, off, ...
            for (k, event) in run.events.iter().enumerate() {
                let (guard, new_mode) = if k % 2 == 0 { (0, 0) } else { (1, 1) };
                assert_eq!(event.event, EventKind::Guard(guard));
                assert_eq!(event.new_mode, vec![new_mode]);
            }
            println!(
                "relay {solver:?} rtol {rtol:e}: {} switches, max |dt| {max_error:e} s, {:?}",
                times.len(),
                run.stats
            );
        }
        assert_eq!(
            counts[0], counts[1],
            "{solver:?}: counts differ between tolerances"
        );
    }
}

#[test]
fn coulomb_friction_amplitude_decay_and_sticking() {
    let oscillator = CoulombOscillator {
        mass_kg: 1.0,
        stiffness_n_per_m: 100.0,
        coulomb_n: 1.0,
        static_n: 1.5,
    };
    let x0_m = 0.105;
    let expected = oscillator.reversals(x0_m);
    // 0.105 → 0.085, 0.065, 0.045, 0.025, 0.005 m: four reversals, then sticking at 0.005 m
    // because |k x| = 0.5 N <= F_s = 1.5 N.
    assert_eq!(expected.len(), 5);
    for &solver in SOLVERS {
        let mut counts = Vec::new();
        for rtol in [1e-6, 1e-8] {
            let atol = rtol * 1e-2;
            let run = solver
                .integrate(
                    &oscillator,
                    // Spring force −k x0 = −10.5 N exceeds F_s, so it starts sliding backwards.
                    &InitialState {
                        t_s: 0.0,
                        x: vec![x0_m, 0.0],
                        mode: vec![-1],
                    },
                    3.0,
                    &[
                        0.5 * std::f64::consts::PI / oscillator.omega_rad_per_s(),
                        3.0,
                    ],
                    &config(rtol, atol, 2),
                )
                .unwrap();
            counts.push(run.events.len());
            assert_eq!(
                run.events.len(),
                expected.len(),
                "{solver:?} rtol {rtol:e}: {:?}",
                event_times(&run)
            );
            let mut max_dt: f64 = 0.0;
            let mut max_dx: f64 = 0.0;
            for (k, (event, (t_want, x_want))) in run.events.iter().zip(&expected).enumerate() {
                // At a reversal |dv/dt| = |k x − s F_c|/m >= 1.5 m/s² (the last one); v scales
                // with ω x0 ≈ 1 m/s.
                let slope = (oscillator.stiffness_n_per_m * x_want.abs() + oscillator.coulomb_n)
                    .min(
                        (oscillator.stiffness_n_per_m * x_want.abs() - oscillator.coulomb_n).abs(),
                    );
                let bound = event_time_bound(rtol, atol, 1.0, slope);
                let dt = (event.t_s - t_want).abs();
                // Position at the reversal: scale x0, same 100× global allowance.
                let dx = (event.x_before[0] - x_want).abs();
                max_dt = max_dt.max(dt);
                max_dx = max_dx.max(dx);
                assert!(
                    dt < bound,
                    "{solver:?} rtol {rtol:e} reversal {k}: dt {dt:e} >= {bound:e}"
                );
                assert!(
                    dx < 100.0 * (rtol * x0_m + atol),
                    "{solver:?} reversal {k}: dx {dx:e}"
                );
            }
            // Amplitude falls by 4 F_c / k per full cycle (two reversals).
            let drop = (run.events[0].x_before[0].abs() - run.events[2].x_before[0].abs()).abs();
            assert!(
                (drop - 4.0 * oscillator.coulomb_n / oscillator.stiffness_n_per_m).abs() < 1e-4
            );
            // It sticks at the last reversal and stays there.
            let last = &run.events[run.events.len() - 1];
            assert_eq!(last.new_mode, vec![0]);
            assert_eq!(run.final_mode, vec![0]);
            assert!(run.final_x[0].abs() < oscillator.static_n / oscillator.stiffness_n_per_m);
            assert_eq!(run.final_x[0], last.x_after[0]);
            assert_eq!(run.samples[1].x, run.final_x);
            // The first sample (a quarter period in) is in the sliding mode.
            assert_eq!(run.samples[0].mode, vec![-1]);
            println!(
                "coulomb {solver:?} rtol {rtol:e}: {} reversals, max |dt| {max_dt:e} s, max |dx| {max_dx:e} m, {:?}",
                run.events.len(),
                run.stats
            );
        }
        assert_eq!(
            counts[0], counts[1],
            "{solver:?}: counts differ between tolerances"
        );
    }
}

/// x'' = −x from x = 1 (x = cos t), guard x. Falling crossings at π/2 + 2kπ, rising at 3π/2 +
/// 2kπ. The reset changes nothing.
struct Cosine {
    direction: Crossing,
}

impl HybridSystem for Cosine {
    fn n_states(&self) -> usize {
        2
    }
    fn rhs(&self, _t_s: f64, x: &[f64], _mode: &[i32], f: &mut [f64]) -> Result<(), EvalError> {
        f[0] = x[1];
        f[1] = -x[0];
        Ok(())
    }
    fn n_guards(&self) -> usize {
        1
    }
    fn guards(&self, _t_s: f64, x: &[f64], _mode: &[i32], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = x[0];
        Ok(())
    }
    fn guard_direction(&self, _guard_idx: usize, _mode: &[i32]) -> Crossing {
        self.direction
    }
}

#[test]
fn direction_filter_keeps_only_the_requested_crossings() {
    use std::f64::consts::PI;
    let t_end = 10.0;
    for &solver in SOLVERS {
        for (direction, expected) in [
            (Crossing::Falling, vec![PI / 2.0, 5.0 * PI / 2.0]),
            (Crossing::Rising, vec![3.0 * PI / 2.0]),
            (
                Crossing::Either,
                vec![PI / 2.0, 3.0 * PI / 2.0, 5.0 * PI / 2.0],
            ),
        ] {
            let rtol = 1e-8;
            let run = solver
                .integrate(
                    &Cosine { direction },
                    &InitialState {
                        t_s: 0.0,
                        x: vec![1.0, 0.0],
                        mode: vec![],
                    },
                    t_end,
                    &[],
                    // This system has no analytic Jacobian: the finite-difference fallback runs.
                    &config(rtol, rtol, 2),
                )
                .unwrap();
            let times = event_times(&run);
            assert_eq!(
                times.len(),
                expected.len(),
                "{solver:?} {direction:?}: {times:?}"
            );
            for (got, want) in times.iter().zip(&expected) {
                // |dx/dt| = 1 at the crossings, x of order 1.
                assert!((got - want).abs() < event_time_bound(rtol, rtol, 1.0, 1.0));
            }
            assert_eq!(
                run.stats.n_crossings_filtered,
                3 - expected.len(),
                "{solver:?} {direction:?}"
            );
            assert!(run.stats.n_jacobian_evals > 0);
        }
    }
}

/// A valve that opens at 0.2 s and closes at 0.5 s (time events) on a leaky tank
/// τ p' = u − p: p = 1 − e^{−(t−0.2)/τ} while open, then decays.
struct TimedValve {
    tau_s: f64,
}

impl HybridSystem for TimedValve {
    fn n_states(&self) -> usize {
        1
    }
    fn rhs(&self, _t_s: f64, p: &[f64], mode: &[i32], f: &mut [f64]) -> Result<(), EvalError> {
        f[0] = (f64::from(mode[0]) - p[0]) / self.tau_s;
        Ok(())
    }
    fn jacobian(
        &self,
        _t_s: f64,
        _p: &[f64],
        _mode: &[i32],
        jac: &mut [f64],
    ) -> Result<Jacobian, EvalError> {
        jac[0] = -1.0 / self.tau_s;
        Ok(Jacobian::Analytic)
    }
    fn next_time_event(&self, t_s: f64, _mode: &[i32]) -> Option<TimeEvent> {
        [(0.2, 0), (0.5, 1)]
            .into_iter()
            .find(|&(t, _)| t > t_s)
            .map(|(t, id)| TimeEvent { t_s: t, id })
    }
    fn reset(
        &self,
        event: EventKind,
        _t_s: f64,
        _p: &mut [f64],
        mode: &mut [i32],
    ) -> Result<EventAction, EvalError> {
        mode[0] = if event == EventKind::Time(0) { 1 } else { 0 };
        Ok(EventAction::Continue)
    }
}

#[test]
fn time_events_hit_their_times_exactly() {
    let valve = TimedValve { tau_s: 0.05 };
    for &solver in SOLVERS {
        let rtol = 1e-8;
        let run = solver
            .integrate(
                &valve,
                &InitialState {
                    t_s: 0.0,
                    x: vec![0.0],
                    mode: vec![0],
                },
                1.0,
                &[0.1, 0.2, 0.35, 0.5, 1.0],
                &config(rtol, rtol, 1),
            )
            .unwrap();
        assert_eq!(run.events.len(), 2);
        // The backend stops exactly at a time event (set_stop_time), so the times are exact.
        assert_eq!(run.events[0].t_s, 0.2);
        assert_eq!(run.events[1].t_s, 0.5);
        assert_eq!(run.stats.n_time_events, 2);
        let p_close = 1.0 - (-0.3_f64 / 0.05).exp();
        let p_end = p_close * (-0.5_f64 / 0.05).exp();
        // Global error allowance 100 (rtol |p| + atol), as above.
        let bound = 100.0 * (rtol + rtol);
        assert!((run.events[1].x_before[0] - p_close).abs() < bound);
        assert!((run.final_x[0] - p_end).abs() < bound);
        // The sample at 0.2 s is the left limit (mode 0), at 0.35 s the valve is open.
        assert_eq!(run.samples[1].mode, vec![0]);
        assert_eq!(run.samples[2].mode, vec![1]);
        let p_mid = 1.0 - (-0.15_f64 / 0.05).exp();
        assert!((run.samples[2].x[0] - p_mid).abs() < bound);
        assert_eq!(run.samples[0].x, vec![0.0]);
    }
}

/// An event returning `Stop` ends the run there.
#[test]
fn stop_action_ends_the_run_at_the_event() {
    for &solver in SOLVERS {
        struct StopAtHalf;
        impl HybridSystem for StopAtHalf {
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
            fn n_guards(&self) -> usize {
                1
            }
            fn guards(
                &self,
                _t_s: f64,
                x: &[f64],
                _mode: &[i32],
                g: &mut [f64],
            ) -> Result<(), EvalError> {
                g[0] = x[0] - 0.5;
                Ok(())
            }
            fn reset(
                &self,
                _e: EventKind,
                _t_s: f64,
                _x: &mut [f64],
                _m: &mut [i32],
            ) -> Result<EventAction, EvalError> {
                Ok(EventAction::Stop)
            }
        }
        let run = solver
            .integrate(
                &StopAtHalf,
                &InitialState {
                    t_s: 0.0,
                    x: vec![1.0],
                    mode: vec![],
                },
                10.0,
                &[5.0],
                &IntegratorConfig::new(1e-8, vec![1e-10]),
            )
            .unwrap();
        assert!(run.stopped_by_event);
        // x = e^{-t} reaches 0.5 at ln 2; slope 0.5.
        assert!(
            (run.final_t_s - std::f64::consts::LN_2).abs()
                < event_time_bound(1e-8, 1e-10, 1.0, 0.5)
        );
        assert!(run.samples.is_empty());
    }
}

/// `ẋ = −1` from 1 with two guards whose crossings fall in the same step: guard 0 (`x − 0.5`)
/// counts only rising crossings, so its falling crossing at 0.5 s is filtered; guard 1
/// (`x − 0.499`) counts falling ones and must still fire at 0.501 s. (A review reproduced the
/// defect this pins: the filtered root used to hide every later root of the step.)
struct TwoGuards;

impl HybridSystem for TwoGuards {
    fn n_states(&self) -> usize {
        1
    }
    fn rhs(&self, _: f64, _: &[f64], _: &[i32], dxdt: &mut [f64]) -> Result<(), EvalError> {
        dxdt[0] = -1.0;
        Ok(())
    }
    fn n_guards(&self) -> usize {
        2
    }
    fn guards(&self, _: f64, x: &[f64], _: &[i32], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = x[0] - 0.5;
        g[1] = x[0] - 0.499;
        Ok(())
    }
    fn guard_direction(&self, guard_idx: usize, _: &[i32]) -> Crossing {
        if guard_idx == 0 {
            Crossing::Rising
        } else {
            Crossing::Falling
        }
    }
    fn reset(
        &self,
        _: EventKind,
        _: f64,
        _: &mut [f64],
        mode: &mut [i32],
    ) -> Result<EventAction, EvalError> {
        mode[0] += 1;
        Ok(EventAction::Continue)
    }
}

#[test]
fn a_filtered_crossing_does_not_hide_a_later_one_in_the_same_step() {
    for &solver in SOLVERS {
        for rtol in [1e-6, 1e-8] {
            let start = InitialState {
                t_s: 0.0,
                x: vec![1.0],
                mode: vec![0],
            };
            let run = solver
                .integrate(&TwoGuards, &start, 1.0, &[], &config(rtol, 1e-10, 1))
                .unwrap();
            assert_eq!(run.events.len(), 1, "{solver:?} {rtol:e}: {:?}", run.events);
            assert_eq!(run.events[0].event, EventKind::Guard(1));
            // The state is linear in time, so the located time is exact up to the bisection.
            assert!(
                (run.events[0].t_s - 0.501).abs() < 1e-9,
                "{}",
                run.events[0].t_s
            );
            assert!(run.stats.n_crossings_filtered >= 1);
        }
    }
}
