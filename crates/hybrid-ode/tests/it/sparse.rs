//! The sparse LU ([`LinearSolver`]): a system that declares its Jacobian's pattern integrates
//! to the same result with the dense and the sparse LU, events and quadratures included; a
//! pattern that misses a non-zero of the Jacobian, or names a quadrature, is refused before the
//! first step; the automatic choice follows the crossover.

use hybrid_ode::{
    Crossing, EventAction, EventKind, HybridSystem, InitialState, IntegrationError, Jacobian,
    LinearSolver, Method,
};
use sim_core::EvalError;

use crate::{Solver, config};

/// A stiff nonlinear chain: `ẋ_i = k (x_{i−1} − 2 x_i + x_{i+1}) − x_i³` with fixed ends at
/// zero (a discretised diffusion with a cubic sink), `k` = 400 /s, and one quadrature
/// `q = ∫ Σ x_i² dt`. A guard on the middle state resets it to its half when it falls through
/// a threshold, so the runs also cross events. Its Jacobian is tridiagonal.
struct Chain {
    n: usize,
    k_per_s: f64,
    /// Test of the start-up check: the declared pattern omits the super-diagonal.
    omit_upper: bool,
    /// Test of the start-up check: the pattern names the quadrature's column.
    names_quadrature: bool,
}

impl Chain {
    fn new(n: usize) -> Chain {
        Chain {
            n,
            k_per_s: 400.0,
            omit_upper: false,
            names_quadrature: false,
        }
    }

    fn start(&self) -> InitialState {
        let mut x: Vec<f64> = (0..self.n)
            .map(|i| (std::f64::consts::PI * (i + 1) as f64 / (self.n + 1) as f64).sin())
            .collect();
        x.push(0.0);
        InitialState {
            t_s: 0.0,
            x,
            mode: vec![0],
        }
    }
}

impl HybridSystem for Chain {
    fn n_states(&self) -> usize {
        self.n + 1
    }

    fn n_quadratures(&self) -> usize {
        1
    }

    fn rhs(&self, _t_s: f64, x: &[f64], _mode: &[i32], dxdt: &mut [f64]) -> Result<(), EvalError> {
        let n = self.n;
        for i in 0..n {
            let left = if i > 0 { x[i - 1] } else { 0.0 };
            let right = if i + 1 < n { x[i + 1] } else { 0.0 };
            dxdt[i] = self.k_per_s * (left - 2.0 * x[i] + right) - x[i].powi(3);
        }
        dxdt[n] = x[..n].iter().map(|v| v * v).sum();
        Ok(())
    }

    fn jacobian(
        &self,
        _t_s: f64,
        x: &[f64],
        _mode: &[i32],
        jac: &mut [f64],
    ) -> Result<Jacobian, EvalError> {
        let (n, total) = (self.n, self.n + 1);
        for i in 0..n {
            jac[i * total + i] = -2.0 * self.k_per_s - 3.0 * x[i] * x[i];
            if i > 0 {
                jac[i * total + i - 1] = self.k_per_s;
            }
            if i + 1 < n {
                jac[i * total + i + 1] = self.k_per_s;
            }
        }
        Ok(Jacobian::Analytic)
    }

    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        let n = self.n;
        let mut entries = Vec::new();
        for i in 0..n {
            entries.push((i, i));
            if i > 0 {
                entries.push((i, i - 1));
            }
            if i + 1 < n && !self.omit_upper {
                entries.push((i, i + 1));
            }
        }
        if self.names_quadrature {
            entries.push((0, n));
        }
        Some(entries)
    }

    fn n_guards(&self) -> usize {
        1
    }

    fn guards(&self, _t_s: f64, x: &[f64], _mode: &[i32], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = x[self.n / 2] - 0.6;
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
        mode: &mut [i32],
    ) -> Result<EventAction, EvalError> {
        x[self.n / 2] *= 0.5;
        mode[0] += 1;
        Ok(EventAction::Continue)
    }
}

/// The chain to `t = 0.3 s`, sampled every 15 ms (with 40 states the slowest mode decays at
/// about 2.4 /s, the fastest at 1600 /s; the middle state falls through 0.6 once, near 0.2 s).
fn run(
    solver: Solver,
    chain: &Chain,
    lu: LinearSolver,
    rtol: f64,
) -> Result<hybrid_ode::Trajectory, IntegrationError> {
    let times: Vec<f64> = (0..=20).map(|k| f64::from(k) * 0.015).collect();
    let mut cfg = config(rtol, rtol * 1e-3, chain.n + 1);
    cfg.linear_solver = lu;
    solver.integrate(chain, &chain.start(), 0.3, &times, &cfg)
}

/// Largest difference over every sample and state.
fn max_difference(a: &hybrid_ode::Trajectory, b: &hybrid_ode::Trajectory) -> f64 {
    assert_eq!(a.samples.len(), b.samples.len());
    a.samples
        .iter()
        .zip(&b.samples)
        .flat_map(|(p, q)| p.x.iter().zip(&q.x).map(|(u, v)| (u - v).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn dense_and_sparse_lu_agree_within_the_integration_error() {
    let chain = Chain::new(40);
    // Every diffsol method of SOLVERS; CVODE always factorises dense.
    for method in [Method::Bdf, Method::Esdirk34] {
        let solver = Solver::Diffsol(method);
        let rtol = 1e-6;
        let dense = run(solver, &chain, LinearSolver::Dense, rtol).unwrap();
        let sparse = run(solver, &chain, LinearSolver::Sparse, rtol).unwrap();
        let reference = run(solver, &chain, LinearSolver::Dense, 1e-10).unwrap();
        assert_eq!(dense.events.len(), 1, "{method:?}");
        assert_eq!(sparse.events.len(), 1, "{method:?}");
        let between = max_difference(&dense, &sparse);
        let error = max_difference(&dense, &reference);
        println!(
            "{method:?}: dense-sparse {between:.2e}, dense-reference {error:.2e}, steps {} / {}",
            dense.stats.n_steps, sparse.stats.n_steps
        );
        // The factorisations differ by rounding only (1e-15 relative at n = 40); the Newton
        // iterations then stop within their tolerance of the same step solution, so the runs
        // may part by a fraction of the local error per step, never by more than the
        // integration error of either against a tight reference. The bound: that error
        // itself, with a floor of 10 rtol for a run that happens to be very accurate.
        assert!(
            between <= error.max(10.0 * rtol),
            "{method:?}: dense and sparse differ by {between:e}, the integration error is {error:e}"
        );
    }
}

#[test]
fn auto_takes_the_sparse_lu_from_the_crossover_on() {
    // The choice shows in the result: the two factorisations round differently, so a run is
    // bit-identical to the forced choice its crossover selects and differs from the other.
    let chain = Chain::new(40);
    let solver = Solver::Diffsol(Method::Bdf);
    let auto = |from: usize| {
        run(
            solver,
            &chain,
            LinearSolver::Auto {
                sparse_from_states: from,
            },
            1e-6,
        )
        .unwrap()
    };
    let dense = run(solver, &chain, LinearSolver::Dense, 1e-6).unwrap();
    let sparse = run(solver, &chain, LinearSolver::Sparse, 1e-6).unwrap();
    let same = |a: &hybrid_ode::Trajectory, b: &hybrid_ode::Trajectory| {
        a.samples.iter().zip(&b.samples).all(|(p, q)| p.x == q.x)
    };
    assert!(!same(&dense, &sparse), "dense and sparse runs round alike");
    assert!(same(&auto(40), &sparse), "40 Newton states, crossover 40");
    assert!(same(&auto(41), &dense), "40 Newton states, crossover 41");
    assert_eq!(
        LinearSolver::default(),
        LinearSolver::Auto {
            sparse_from_states: hybrid_ode::SPARSE_LU_MIN_STATES
        }
    );
}

#[test]
fn a_pattern_missing_a_non_zero_or_naming_a_quadrature_is_refused() {
    let solver = Solver::Diffsol(Method::Bdf);
    let mut missing = Chain::new(10);
    missing.omit_upper = true;
    let mut quadrature = Chain::new(10);
    quadrature.names_quadrature = true;
    for (chain, what) in [(missing, "missing entry"), (quadrature, "quadrature")] {
        for lu in [LinearSolver::Dense, LinearSolver::Sparse] {
            match run(solver, &chain, lu, 1e-6) {
                Err(IntegrationError::InvalidSetting {
                    name: "jacobian_pattern",
                    ..
                }) => {}
                other => panic!("{what}, {lu:?}: expected InvalidSetting, got {other:?}"),
            }
        }
    }
}
