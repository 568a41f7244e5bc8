//! Quadrature states ([`HybridSystem::n_quadratures`]): integrated outside the Newton system,
//! they must give the same integrals as when they are ordinary states (and as the closed form),
//! keep what a reset adds to them, appear in samples and events at full length, and a system
//! whose "quadratures" are read back is refused before the first step.

use hybrid_ode::{
    Crossing, EventAction, EventKind, HybridSystem, InitialState, IntegrationError, Jacobian,
};
use sim_core::EvalError;

use crate::{SOLVERS, config};

/// `ẋ = −k x`, recharged to `x = 1` whenever it falls through ½, with three running integrals:
/// `q₀ = ∫x dt`, `q₁ = ∫x² dt` and `q₂`, the number of recharges (zero derivative, +1 per reset).
///
/// Closed form from `x(0) = 1`: recharges at `t_n = n ln 2 / k`; each full segment adds
/// `(1 − ½)/k` to `q₀` and `(1 − ¼)/(2k)` to `q₁`; within a segment, after time `τ`,
/// `x = e^{−kτ}`, `q₀ += (1 − e^{−kτ})/k`, `q₁ += (1 − e^{−2kτ})/(2k)`.
struct Recharged {
    k_per_s: f64,
    /// How many of the three integrals are declared quadratures (0 or 3).
    declared: usize,
    /// Whether the Jacobian is given (otherwise finite differences).
    analytic: bool,
    /// Test of the start-up check: the derivative of `x` reads `q₀` (a false declaration).
    reads_back: bool,
    /// Test of the start-up check: the guard reads `q₂` (a false declaration).
    guard_reads_back: bool,
    /// Test of the start-up check: the Jacobian says `ẋ` depends on `q₀` (the rhs does not).
    jacobian_reads_back: bool,
}

impl Recharged {
    fn new(declared: usize, analytic: bool) -> Self {
        Recharged {
            k_per_s: 20.0,
            declared,
            analytic,
            reads_back: false,
            guard_reads_back: false,
            jacobian_reads_back: false,
        }
    }

    /// `[x, q₀, q₁, q₂]` at `t_s` from the closed form.
    fn exact(&self, t_s: f64) -> [f64; 4] {
        let k = self.k_per_s;
        let period = std::f64::consts::LN_2 / k;
        let n = (t_s / period).floor();
        let tau = t_s - n * period;
        let x = (-k * tau).exp();
        let q0 = n * 0.5 / k + (1.0 - x) / k;
        let q1 = n * 0.75 / (2.0 * k) + (1.0 - x * x) / (2.0 * k);
        [x, q0, q1, n]
    }
}

impl HybridSystem for Recharged {
    fn n_states(&self) -> usize {
        4
    }
    fn n_quadratures(&self) -> usize {
        self.declared
    }
    fn rhs(&self, _t_s: f64, x: &[f64], _mode: &[i32], f: &mut [f64]) -> Result<(), EvalError> {
        f[0] = -self.k_per_s * x[0] + if self.reads_back { 1e-3 * x[1] } else { 0.0 };
        f[1] = x[0];
        f[2] = x[0] * x[0];
        f[3] = 0.0;
        Ok(())
    }
    fn jacobian(
        &self,
        _t_s: f64,
        x: &[f64],
        _mode: &[i32],
        jac: &mut [f64],
    ) -> Result<Jacobian, EvalError> {
        if !self.analytic {
            return Ok(Jacobian::NotProvided);
        }
        jac[0] = -self.k_per_s;
        if self.reads_back || self.jacobian_reads_back {
            jac[1] = 1e-3;
        }
        jac[4] = 1.0;
        jac[8] = 2.0 * x[0];
        Ok(Jacobian::Analytic)
    }
    fn n_guards(&self) -> usize {
        1
    }
    fn guards(&self, _t_s: f64, x: &[f64], _mode: &[i32], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = x[0] - 0.5
            + if self.guard_reads_back {
                1e-3 * x[3]
            } else {
                0.0
            };
        Ok(())
    }
    fn guard_direction(&self, _guard_idx: usize, _mode: &[i32]) -> Crossing {
        Crossing::Falling
    }
    fn reset(
        &self,
        _event: EventKind,
        _t_s: f64,
        x: &mut [f64],
        _mode: &mut [i32],
    ) -> Result<EventAction, EvalError> {
        x[0] = 1.0;
        x[3] += 1.0;
        Ok(EventAction::Continue)
    }
}

fn start() -> InitialState {
    InitialState {
        t_s: 0.0,
        x: vec![1.0, 0.0, 0.0, 0.0],
        mode: vec![0],
    }
}

/// Quadratures integrated outside the Newton system match the closed form, at the end, at
/// every sample (dense output) and in every event record, with an analytic Jacobian and with
/// finite differences, for every backend; and they agree with the same integrals integrated as
/// ordinary states.
#[test]
fn quadratures_match_the_closed_form_and_the_same_integrals_as_states() {
    let t_end_s = 0.4; // 11 recharges (period ln 2 / 20 = 34.7 ms)
    let outputs: Vec<f64> = (1..=16).map(|i| 0.025 * f64::from(i)).collect();
    // rtol 1e-8: the integrals are sums over 11 segments of terms of size 1/k = 0.05, each
    // exact to the local tolerance, so 1e-6 absolute leaves a margin of 10-100.
    let tol = 1e-6;
    for &solver in SOLVERS {
        for analytic in [true, false] {
            let as_states = Recharged::new(0, analytic);
            let as_quadratures = Recharged::new(3, analytic);
            let cfg = config(1e-8, 1e-10, 4);
            let reference = solver
                .integrate(&as_states, &start(), t_end_s, &outputs, &cfg)
                .unwrap();
            let run = solver
                .integrate(&as_quadratures, &start(), t_end_s, &outputs, &cfg)
                .unwrap();
            let label = format!("{solver:?}, analytic Jacobian {analytic}");
            assert_eq!(run.events.len(), 11, "{label}");
            assert_eq!(run.events.len(), reference.events.len(), "{label}");
            let exact_end = as_quadratures.exact(t_end_s);
            assert_eq!(run.final_x.len(), 4, "{label}");
            for (i, (&got, &want)) in run.final_x.iter().zip(&exact_end).enumerate() {
                assert!((got - want).abs() < tol, "{label}: x[{i}] {got} vs {want}");
                let as_state = reference.final_x[i];
                assert!(
                    (got - as_state).abs() < tol,
                    "{label}: x[{i}] {got} vs {as_state}"
                );
            }
            assert_eq!(run.samples.len(), outputs.len(), "{label}");
            for sample in &run.samples {
                let want = as_quadratures.exact(sample.t_s);
                for (i, (got, want)) in sample.x.iter().zip(&want).enumerate().skip(1) {
                    assert!(
                        (got - want).abs() < tol,
                        "{label}: sample at {} s, state {i}: {got} vs {want}",
                        sample.t_s,
                    );
                }
            }
            // Each event record holds full states, the reset's +1 on q₂ included.
            for (n, event) in run.events.iter().enumerate() {
                assert_eq!(event.x_before.len(), 4, "{label}");
                assert_eq!(event.x_before[3], n as f64, "{label}");
                assert_eq!(event.x_after[3], n as f64 + 1.0, "{label}");
                let t_exact = (n + 1) as f64 * std::f64::consts::LN_2 / 20.0;
                assert!((event.t_s - t_exact).abs() < 1e-7, "{label}: event {n}");
            }
        }
    }
}

/// A declaration the system breaks is refused before the first step, naming `n_quadratures`
/// and the state or guard that reads a quadrature back.
#[test]
fn a_false_quadrature_declaration_is_refused_at_the_start() {
    let cfg = config(1e-8, 1e-10, 4);
    let reads_back = Recharged {
        reads_back: true,
        ..Recharged::new(3, false)
    };
    let guard_reads_back = Recharged {
        guard_reads_back: true,
        ..Recharged::new(3, true)
    };
    let all = Recharged::new(4, true);
    let jacobian_only = Recharged {
        jacobian_reads_back: true,
        ..Recharged::new(3, true)
    };
    for &solver in SOLVERS {
        for (system, index) in [
            (&reads_back, Some(0)),
            (&guard_reads_back, Some(0)),
            (&all, None),
            (&jacobian_only, Some(0)),
        ] {
            let result = solver.integrate(system, &start(), 0.1, &[], &cfg);
            match result {
                Err(IntegrationError::InvalidSetting {
                    name: "n_quadratures",
                    index: found,
                    ..
                }) => assert_eq!(found, index, "{solver:?}"),
                other => panic!("{solver:?}: expected n_quadratures refused, got {other:?}"),
            }
        }
    }
}
