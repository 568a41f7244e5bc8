//! The event layer, independent of the backend: it drives any [`Stepper`] (diffsol's BDF and
//! ESDIRK34 in [`crate::diffsol_backend`], CVODE in `crate::cvode` behind the `cvode` feature).
//!
//! A backend's callbacks are infallible from its point of view, so the model's errors travel
//! through [`Shared`]: a failing evaluation writes NaN (or the backend's recoverable-error code)
//! and records what happened; after every step the driver looks at the record. The mode lives in
//! a `RefCell` that the callbacks read and only the driver writes, between steps.
//!
//! The rules (direction filter, reset and order-1 restart, zero-start guards, re-detection,
//! time events, Zeno) are described in the crate documentation; they are written once, here.
//!
//! The driver speaks full states (quadratures included, [`HybridSystem::n_quadratures`]); a
//! backend's Newton iteration sees only the first [`Shared::n_dynamic`] of them. Its callbacks
//! (`*_dynamic`, [`Shared::eval_quadratures`]) take those, and [`Shared`] pads them with the
//! quadratures of the last accepted step before calling the system.

use std::cell::{Cell, RefCell};
use std::collections::VecDeque;

use sim_core::EvalError;

use crate::InitialState;
use crate::config::IntegratorConfig;
use crate::error::IntegrationError;
use crate::system::{EventAction, EventKind, HybridSystem, Jacobian};
use crate::trajectory::{EventRecord, Sample, Stats, Trajectory};

/// What went wrong inside a closure, kept until the driver can report it.
#[derive(Debug, Clone)]
pub(crate) enum Pending {
    Eval {
        t_s: f64,
        state: Vec<f64>,
        source: EvalError,
    },
    NonFinite {
        t_s: f64,
        state: Vec<f64>,
        component: usize,
        value: f64,
    },
    Guard {
        t_s: f64,
        state: Vec<f64>,
        source: EvalError,
    },
}

impl Pending {
    /// Fatal records stop the run even if the backend recovered.
    pub(crate) fn is_fatal(&self) -> bool {
        match self {
            Pending::Eval { source, .. } => !matches!(source, EvalError::OutOfDomain { .. }),
            Pending::NonFinite { .. } => false,
            Pending::Guard { .. } => true,
        }
    }

    pub(crate) fn into_error(self) -> IntegrationError {
        match self {
            Pending::Eval { t_s, state, source } => IntegrationError::Rhs { t_s, state, source },
            Pending::NonFinite {
                t_s,
                state,
                component,
                value,
            } => IntegrationError::NonFiniteDerivative {
                t_s,
                component,
                value,
                state,
            },
            Pending::Guard { t_s, state, source } => IntegrationError::Guard { t_s, state, source },
        }
    }
}

/// The Jacobian (analytic) or the base point of the finite difference, for one `(t, x, mode)`.
struct JacCache {
    valid: bool,
    t_s: f64,
    generation: u64,
    x: Vec<f64>,
    /// Row-major `∂f/∂x` (analytic) or unused.
    jac: Vec<f64>,
    /// `f(t, x)` at the base point (finite differences).
    f0: Vec<f64>,
    /// Scratch for the perturbed point and its derivative.
    x_pert: Vec<f64>,
    f_pert: Vec<f64>,
    /// Scratch unit vector for a dense finite-difference Jacobian (column by column).
    unit: Vec<f64>,
}

/// Everything a backend's callbacks share with the driver.
pub(crate) struct Shared<'s> {
    pub(crate) system: &'s dyn HybridSystem,
    /// All states, quadratures included.
    pub(crate) n_states: usize,
    /// The states the backend's Newton iteration solves for: all but the quadratures, which
    /// are the last `n_states - n_dynamic`.
    pub(crate) n_dynamic: usize,
    pub(crate) n_guards: usize,
    analytic: bool,
    mode: RefCell<Vec<i32>>,
    /// Bumped at every event, so the Jacobian cache never outlives a mode.
    generation: Cell<u64>,
    pending: RefCell<Option<Pending>>,
    jac: RefCell<JacCache>,
    n_rhs_evals: Cell<usize>,
    n_jacobian_evals: Cell<usize>,
    /// `atol_j / rtol`: the smallest size of state j the finite difference assumes.
    typical_scale: Vec<f64>,
    /// A full state for the backend callbacks: their dynamic states, then the quadratures of
    /// the last accepted step. Unused without quadratures.
    padded: RefCell<Padded>,
}

/// Scratch for [`Shared`]'s padding of backend-sized vectors to full ones.
struct Padded {
    x: Vec<f64>,
    dxdt: Vec<f64>,
}

pub(crate) fn first_non_finite(values: &[f64]) -> Option<(usize, f64)> {
    values
        .iter()
        .copied()
        .enumerate()
        .find(|(_, value)| !value.is_finite())
}

impl<'s> Shared<'s> {
    fn new(
        system: &'s dyn HybridSystem,
        analytic: bool,
        start: &InitialState,
        config: &IntegratorConfig,
    ) -> Self {
        let n_states = system.n_states();
        // `check_quadratures` has run: fewer quadratures than states.
        let n_dynamic = n_states - system.n_quadratures();
        Shared {
            system,
            n_states,
            n_dynamic,
            n_guards: system.n_guards(),
            analytic,
            mode: RefCell::new(start.mode.clone()),
            generation: Cell::new(0),
            pending: RefCell::new(None),
            jac: RefCell::new(JacCache {
                valid: false,
                t_s: f64::NAN,
                generation: 0,
                x: vec![0.0; n_states],
                jac: vec![0.0; n_states * n_states],
                f0: vec![0.0; n_states],
                x_pert: vec![0.0; n_states],
                f_pert: vec![0.0; n_states],
                unit: vec![0.0; n_dynamic],
            }),
            n_rhs_evals: Cell::new(0),
            n_jacobian_evals: Cell::new(0),
            typical_scale: config.atol.iter().map(|atol| atol / config.rtol).collect(),
            padded: RefCell::new(Padded {
                x: start.x.clone(),
                dxdt: vec![0.0; n_states],
            }),
        }
    }
}

impl Shared<'_> {
    fn record(&self, record: Pending) {
        let mut pending = self.pending.borrow_mut();
        // A fatal record is kept; otherwise the latest wins (it is closest to the failure).
        if pending.as_ref().is_some_and(Pending::is_fatal) {
            return;
        }
        *pending = Some(record);
    }

    /// Whether the recorded failure, if any, must stop the run (a backend callback then
    /// returns its unrecoverable-error code instead of asking for a smaller step).
    #[cfg_attr(not(feature = "cvode"), allow(dead_code))]
    pub(crate) fn has_fatal_pending(&self) -> bool {
        self.pending
            .borrow()
            .as_ref()
            .is_some_and(Pending::is_fatal)
    }

    /// `f(t, x)` into `dxdt`, counting; NaN-filled and recorded on failure. Returns success.
    pub(crate) fn eval_rhs(&self, t_s: f64, x: &[f64], dxdt: &mut [f64], count: bool) -> bool {
        if count {
            self.n_rhs_evals.set(self.n_rhs_evals.get() + 1);
        }
        if let Some((component, value)) = first_non_finite(x) {
            // A trial point made non-finite by an earlier failure: do not call the model, and
            // keep the record of the cause (only the first of these is recorded).
            if self.pending.borrow().is_none() {
                self.record(Pending::NonFinite {
                    t_s,
                    state: x.to_vec(),
                    component,
                    value,
                });
            }
            dxdt.fill(f64::NAN);
            return false;
        }
        let mode = self.mode.borrow();
        match self.system.rhs(t_s, x, &mode, dxdt) {
            Ok(()) => match first_non_finite(dxdt) {
                None => true,
                Some((component, value)) => {
                    self.record(Pending::NonFinite {
                        t_s,
                        state: x.to_vec(),
                        component,
                        value,
                    });
                    dxdt.fill(f64::NAN);
                    false
                }
            },
            Err(source) => {
                self.record(Pending::Eval {
                    t_s,
                    state: x.to_vec(),
                    source,
                });
                dxdt.fill(f64::NAN);
                false
            }
        }
    }

    /// Makes the cache hold the analytic Jacobian, or the finite difference's base point
    /// `f(t, x)`, at `(t, x)` in the current mode. Returns success (a failure is recorded).
    fn refresh_jacobian(&self, cache: &mut JacCache, t_s: f64, x: &[f64]) -> bool {
        let generation = self.generation.get();
        if first_non_finite(x).is_some() {
            return false;
        }
        let hit = cache.valid
            && cache.t_s.to_bits() == t_s.to_bits()
            && cache.generation == generation
            && cache.x.as_slice() == x;
        if hit {
            return true;
        }
        cache.valid = false;
        self.n_jacobian_evals.set(self.n_jacobian_evals.get() + 1);
        let ok = if self.analytic {
            cache.jac.fill(0.0);
            let mode = self.mode.borrow();
            match self.system.jacobian(t_s, x, &mode, &mut cache.jac) {
                Ok(_) => match first_non_finite(&cache.jac) {
                    None => true,
                    Some((component, value)) => {
                        self.record(Pending::NonFinite {
                            t_s,
                            state: x.to_vec(),
                            component,
                            value,
                        });
                        false
                    }
                },
                Err(source) => {
                    self.record(Pending::Eval {
                        t_s,
                        state: x.to_vec(),
                        source,
                    });
                    false
                }
            }
        } else {
            self.eval_rhs(t_s, x, &mut cache.f0, false)
        };
        if ok {
            cache.valid = true;
            cache.t_s = t_s;
            cache.generation = generation;
            cache.x.copy_from_slice(x);
        }
        ok
    }

    /// `J(t, x) v` on the dynamic states into `out`, with the cache already refreshed at the
    /// full state `(t, x)`: `v` and `out` have [`Shared::n_dynamic`] entries (the quadratures'
    /// columns are zero and their rows are not asked for).
    fn multiply(&self, cache: &mut JacCache, t_s: f64, x: &[f64], v: &[f64], out: &mut [f64]) {
        let n = self.n_states;
        if self.analytic {
            // Column by column, skipping zero entries of v: diffsol builds its dense Jacobian
            // from the n products J e_j, each of which then costs one column, not the matrix.
            out.fill(0.0);
            for (col, &v_col) in v.iter().enumerate().filter(|(_, v_col)| **v_col != 0.0) {
                for (row, out_row) in out.iter_mut().enumerate() {
                    *out_row += cache.jac[row * n + col] * v_col;
                }
            }
            return;
        }
        // Scale the step per component: no component moves by more than √ε_mach times its
        // typical size max(|x_j|, atol_j / rtol), so badly scaled states (Robertson's y2 ~ 1e-10
        // next to y1 ~ 1) are differenced accurately.
        let v_scaled = v
            .iter()
            .zip(x)
            .zip(&self.typical_scale)
            .fold(0.0_f64, |m, ((vj, xj), floor)| {
                m.max(vj.abs() / xj.abs().max(*floor))
            });
        if v_scaled == 0.0 {
            out.fill(0.0);
            return;
        }
        let eps = f64::EPSILON.sqrt() / v_scaled;
        cache.x_pert.copy_from_slice(x);
        for (xp, vi) in cache.x_pert.iter_mut().zip(v) {
            *xp += eps * vi;
        }
        if !self.eval_rhs(t_s, &cache.x_pert, &mut cache.f_pert, false) {
            out.fill(f64::NAN);
            return;
        }
        for ((o, fp), f0) in out.iter_mut().zip(&cache.f_pert).zip(&cache.f0) {
            *o = (fp - f0) / eps;
        }
    }

    /// `J(t, y) v` on the dynamic states `y` into `out`, from the cached analytic Jacobian or
    /// a directional difference (diffsol's matrix-free interface). NaN-filled on failure.
    pub(crate) fn jac_mul_dynamic(&self, t_s: f64, y: &[f64], v: &[f64], out: &mut [f64]) {
        self.with_padded(y, |x, _| {
            let mut cache = self.jac.borrow_mut();
            if !self.refresh_jacobian(&mut cache, t_s, x) {
                out.fill(f64::NAN);
                return;
            }
            self.multiply(&mut cache, t_s, x, v, out);
        });
    }

    /// The dense Jacobian of the dynamic states, `∂f_y/∂y` at `(t, y)`, into `out`,
    /// **column-major** (`out[col * n_dynamic + row]`, as CVODE's dense matrices store it): the
    /// analytic Jacobian's leading block transposed, or, without one, the directional
    /// difference of [`Shared::jac_mul_dynamic`] along each unit vector (the same step rule).
    /// Returns success; a failure is recorded.
    #[cfg_attr(not(feature = "cvode"), allow(dead_code))]
    pub(crate) fn dense_jacobian_col_major(&self, t_s: f64, y: &[f64], out: &mut [f64]) -> bool {
        self.with_padded(y, |x, _| {
            let mut cache = self.jac.borrow_mut();
            let cache = &mut *cache;
            if !self.refresh_jacobian(cache, t_s, x) {
                return false;
            }
            let (n, nd) = (self.n_states, self.n_dynamic);
            if self.analytic {
                for (col, out_col) in out.chunks_exact_mut(nd).enumerate() {
                    for (row, entry) in out_col.iter_mut().enumerate() {
                        *entry = cache.jac[row * n + col];
                    }
                }
                return true;
            }
            let mut unit = std::mem::take(&mut cache.unit);
            let mut ok = true;
            for (col, out_col) in out.chunks_exact_mut(nd).enumerate() {
                unit.fill(0.0);
                unit[col] = 1.0;
                self.multiply(cache, t_s, x, &unit, out_col);
                if first_non_finite(out_col).is_some() {
                    ok = false;
                    break;
                }
            }
            cache.unit = unit;
            ok
        })
    }

    /// Guards into `g` (one dummy constant when the system has none). Returns success; a
    /// failure (always fatal) is recorded and `g` NaN-filled.
    pub(crate) fn eval_guards(&self, t_s: f64, x: &[f64], g: &mut [f64]) -> bool {
        if self.n_guards == 0 {
            g.fill(1.0);
            return true;
        }
        let mode = self.mode.borrow();
        if let Err(source) = self.system.guards(t_s, x, &mode, g) {
            self.record(Pending::Guard {
                t_s,
                state: x.to_vec(),
                source,
            });
            g.fill(f64::NAN);
            return false;
        }
        true
    }

    pub(crate) fn take_pending(&self) -> Option<Pending> {
        self.pending.borrow_mut().take()
    }

    /// Calls `body` with the full state for the dynamic states `y` (padded with the quadratures
    /// of the last accepted step) and a full-length derivative buffer.
    fn with_padded<R>(&self, y: &[f64], body: impl FnOnce(&[f64], &mut [f64]) -> R) -> R {
        let mut padded = self.padded.borrow_mut();
        let Padded { x, dxdt } = &mut *padded;
        x[..self.n_dynamic].copy_from_slice(y);
        body(x, dxdt)
    }

    /// Records the quadratures of an accepted full state `x`, for the padding.
    pub(crate) fn note_accepted(&self, x: &[f64]) {
        let nd = self.n_dynamic;
        self.padded.borrow_mut().x[nd..].copy_from_slice(&x[nd..]);
    }

    /// The derivatives of the dynamic states `y` (the backend's right-hand side), counted; as
    /// [`Shared::eval_rhs`] otherwise.
    pub(crate) fn eval_dynamic(&self, t_s: f64, y: &[f64], dydt: &mut [f64]) -> bool {
        if self.n_dynamic == self.n_states {
            return self.eval_rhs(t_s, y, dydt, true);
        }
        self.with_padded(y, |x, dxdt| {
            let ok = self.eval_rhs(t_s, x, dxdt, true);
            dydt.copy_from_slice(&dxdt[..self.n_dynamic]);
            ok
        })
    }

    /// The derivatives of the quadratures at the dynamic states `y` (a backend's quadrature
    /// right-hand side), counted as a right-hand-side evaluation; as [`Shared::eval_rhs`]
    /// otherwise.
    pub(crate) fn eval_quadratures(&self, t_s: f64, y: &[f64], dqdt: &mut [f64]) -> bool {
        self.with_padded(y, |x, dxdt| {
            let ok = self.eval_rhs(t_s, x, dxdt, true);
            dqdt.copy_from_slice(&dxdt[self.n_dynamic..]);
            ok
        })
    }

    /// Guards at the dynamic states `y` (a backend's root function); as
    /// [`Shared::eval_guards`] otherwise.
    pub(crate) fn eval_guards_dynamic(&self, t_s: f64, y: &[f64], g: &mut [f64]) -> bool {
        if self.n_dynamic == self.n_states {
            return self.eval_guards(t_s, y, g);
        }
        self.with_padded(y, |x, _| self.eval_guards(t_s, x, g))
    }
}
fn invalid(
    name: &'static str,
    index: Option<usize>,
    value: f64,
    requirement: &'static str,
) -> IntegrationError {
    IntegrationError::InvalidSetting {
        name,
        index,
        value,
        requirement,
    }
}

fn validate(
    n_states: usize,
    start: &InitialState,
    t_end_s: f64,
    output_times_s: &[f64],
    config: &IntegratorConfig,
) -> Result<(), IntegrationError> {
    if start.x.len() != n_states {
        return Err(IntegrationError::WrongLength {
            name: "x0",
            expected: n_states,
            found: start.x.len(),
        });
    }
    if config.atol.len() != n_states {
        return Err(IntegrationError::WrongLength {
            name: "atol",
            expected: n_states,
            found: config.atol.len(),
        });
    }
    if n_states == 0 {
        return Err(invalid("n_states", None, 0.0, "at least 1"));
    }
    if let Some((idx, value)) = first_non_finite(&start.x) {
        return Err(invalid("x0", Some(idx), value, "finite"));
    }
    if !(config.rtol.is_finite() && config.rtol > 0.0 && config.rtol < 1.0) {
        return Err(invalid("rtol", None, config.rtol, "finite and in (0, 1)"));
    }
    for (idx, &atol) in config.atol.iter().enumerate() {
        if !(atol.is_finite() && atol > 0.0) {
            return Err(invalid("atol", Some(idx), atol, "finite and positive"));
        }
    }
    if !(config.min_step_s.is_finite() && config.min_step_s > 0.0) {
        return Err(invalid(
            "min_step_s",
            None,
            config.min_step_s,
            "finite and positive",
        ));
    }
    if let Some(h) = config.initial_step_s
        && !(h.is_finite() && h > 0.0)
    {
        return Err(invalid("initial_step_s", None, h, "finite and positive"));
    }
    if !(config.redetection_window_s.is_finite() && config.redetection_window_s >= 0.0) {
        return Err(invalid(
            "redetection_window_s",
            None,
            config.redetection_window_s,
            "finite and non-negative",
        ));
    }
    if !(config.zeno.window_s.is_finite() && config.zeno.window_s >= 0.0) {
        return Err(invalid(
            "zeno.window_s",
            None,
            config.zeno.window_s,
            "finite and non-negative",
        ));
    }
    if !start.t_s.is_finite() {
        return Err(invalid("t0_s", None, start.t_s, "finite"));
    }
    if !(t_end_s.is_finite() && t_end_s > start.t_s) {
        return Err(invalid("t_end_s", None, t_end_s, "finite and after t0_s"));
    }
    let mut previous = start.t_s;
    for (idx, &t) in output_times_s.iter().enumerate() {
        if !(t.is_finite() && t >= previous && t <= t_end_s) {
            return Err(invalid(
                "output_times_s",
                Some(idx),
                t,
                "non-decreasing and within [t0_s, t_end_s]",
            ));
        }
        previous = t;
    }
    Ok(())
}

/// How a backend's step ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum StepEnd {
    /// An ordinary accepted step.
    Internal,
    /// The step ended exactly at the stop time set with [`Stepper::set_stop_time`] (the stop
    /// time is then unset).
    StopReached,
    /// Some guard changed sign within the step; the earliest such root is at `t_s` on the
    /// step's dense output, for guard `guard`. [`Stepper::t`] is still the end of the step.
    Root {
        /// The located root \[s\].
        t_s: f64,
        /// Which guard.
        guard: usize,
    },
}

/// The backend's own counters, cumulative over the run (every restart included).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct BackendStats {
    pub(crate) n_steps: usize,
    pub(crate) n_rejected_steps: usize,
    pub(crate) n_newton_iters: usize,
    pub(crate) n_newton_failures: usize,
    pub(crate) n_lu_factorizations: usize,
}

/// What the event layer needs from a time-stepping backend. Errors are the backend's own
/// mapped onto [`IntegrationError`]; the driver prefers a model error recorded in [`Shared`].
pub(crate) trait Stepper {
    /// The end of the last step (the start time before any step) \[s\].
    fn t(&self) -> f64;
    /// The full state at [`Stepper::t`], quadratures included.
    fn y(&self) -> Vec<f64>;
    /// `f(t0, x0)` in the initial mode.
    fn initial_derivative(&mut self) -> Vec<f64>;
    /// One accepted step (or the report of a root found within the last one).
    fn step(&mut self) -> Result<StepEnd, IntegrationError>;
    /// The dense output of the last step at `t_s` (the full state).
    fn interpolate(&self, t_s: f64) -> Result<Vec<f64>, IntegrationError>;
    /// Stop exactly at `t_s` (a time event or the end time).
    fn set_stop_time(&mut self, t_s: f64) -> Result<(), IntegrationError>;
    /// Moves the backend back to `t_s` within the last step, before a reset at `t_s`.
    fn rewind(&mut self, t_s: f64) -> Result<(), IntegrationError>;
    /// Restarts from the full state `(t_s, x)` with derivative `dy` (in the new mode) at order
    /// 1, its step re-estimated from the new derivative and capped by the step in use before the
    /// event.
    fn restart(&mut self, t_s: f64, x: &[f64], dy: &[f64]) -> Result<(), IntegrationError>;
    /// A root in the last step was ignored: carry on from the end of that step, looking for no
    /// further roots in it (the driver has searched it already).
    fn skip_rest_of_step(&mut self);
    /// Counters so far.
    fn stats(&self) -> BackendStats;
}

/// A backend: builds its [`Stepper`] over the callbacks in [`Driver::shared`] and runs
/// [`Driver::drive`] on it.
pub(crate) trait Backend {
    fn run(&self, driver: &Driver<'_, '_>) -> Result<Trajectory, IntegrationError>;
}

/// Checks the settings, builds the shared callback state and hands it to `backend`: the one
/// entry point of every [`crate::Integrator`].
pub(crate) fn integrate_with(
    backend: &impl Backend,
    system: &dyn HybridSystem,
    start: &InitialState,
    t_end_s: f64,
    output_times_s: &[f64],
    config: &IntegratorConfig,
) -> Result<Trajectory, IntegrationError> {
    let n_states = system.n_states();
    validate(n_states, start, t_end_s, output_times_s, config)?;

    // Ask once whether the Jacobian is analytic.
    let mut probe = vec![0.0; n_states * n_states];
    let analytic = match system.jacobian(start.t_s, &start.x, &start.mode, &mut probe) {
        Ok(Jacobian::Analytic) => true,
        Ok(Jacobian::NotProvided) => false,
        Err(source) => {
            return Err(IntegrationError::Rhs {
                t_s: start.t_s,
                state: start.x.clone(),
                source,
            });
        }
    };
    check_quadratures(system, start, analytic.then_some(probe.as_slice()))?;
    let shared = Shared::new(system, analytic, start, config);
    let driver = Driver {
        shared: &shared,
        config,
        start,
        t_end_s,
        output_times_s,
    };
    backend.run(&driver)
}

/// Checks [`HybridSystem::n_quadratures`]'s claim at the start: moving every quadrature by
/// `1 + |q|` changes no other state's derivative, no guard, and the analytic Jacobian
/// `jacobian` (row-major, if given) has zero quadrature columns in the dynamic rows.
fn check_quadratures(
    system: &dyn HybridSystem,
    start: &InitialState,
    jacobian: Option<&[f64]>,
) -> Result<(), IntegrationError> {
    let n = system.n_states();
    let n_quadratures = system.n_quadratures();
    if n_quadratures == 0 {
        return Ok(());
    }
    let violation = |index: usize, requirement: &'static str| {
        invalid(
            "n_quadratures",
            Some(index),
            n_quadratures as f64,
            requirement,
        )
    };
    if n_quadratures >= n {
        return Err(invalid(
            "n_quadratures",
            None,
            n_quadratures as f64,
            "less than n_states (at least one state is not a quadrature)",
        ));
    }
    let nd = n - n_quadratures;
    let rhs_error = |state: &[f64], source| IntegrationError::Rhs {
        t_s: start.t_s,
        state: state.to_vec(),
        source,
    };
    let moved: Vec<f64> = start
        .x
        .iter()
        .enumerate()
        .map(|(j, &x)| if j < nd { x } else { x + 1.0 + x.abs() })
        .collect();
    let (mut f0, mut f1) = (vec![0.0; n], vec![0.0; n]);
    system
        .rhs(start.t_s, &start.x, &start.mode, &mut f0)
        .map_err(|e| rhs_error(&start.x, e))?;
    system
        .rhs(start.t_s, &moved, &start.mode, &mut f1)
        .map_err(|e| rhs_error(&moved, e))?;
    if let Some(row) = (0..nd).find(|&i| f0[i].to_bits() != f1[i].to_bits()) {
        return Err(violation(
            row,
            "a count of last states that no other state's derivative depends on (index: the \
             first state whose derivative moved with the quadratures)",
        ));
    }
    let n_guards = system.n_guards();
    if n_guards > 0 {
        let (mut g0, mut g1) = (vec![0.0; n_guards], vec![0.0; n_guards]);
        let guard_error = |state: &[f64], source| IntegrationError::Guard {
            t_s: start.t_s,
            state: state.to_vec(),
            source,
        };
        system
            .guards(start.t_s, &start.x, &start.mode, &mut g0)
            .map_err(|e| guard_error(&start.x, e))?;
        system
            .guards(start.t_s, &moved, &start.mode, &mut g1)
            .map_err(|e| guard_error(&moved, e))?;
        if let Some(k) = (0..n_guards).find(|&k| g0[k].to_bits() != g1[k].to_bits()) {
            return Err(violation(
                k,
                "a count of last states that no guard depends on (index: the first guard that \
                 moved with the quadratures)",
            ));
        }
    }
    if let Some(jac) = jacobian
        && let Some(row) = (0..nd).find(|&r| jac[r * n + nd..(r + 1) * n].iter().any(|&a| a != 0.0))
    {
        return Err(violation(
            row,
            "a count of last states whose Jacobian columns are zero in the other states' rows \
             (index: the first row that is not)",
        ));
    }
    Ok(())
}

/// The event layer of one run.
pub(crate) struct Driver<'d, 's> {
    pub(crate) shared: &'d Shared<'s>,
    pub(crate) config: &'d IntegratorConfig,
    pub(crate) start: &'d InitialState,
    pub(crate) t_end_s: f64,
    output_times_s: &'d [f64],
}

/// Mutable bookkeeping of one run.
struct RunState {
    samples: Vec<Sample>,
    events: Vec<EventRecord>,
    next_output: usize,
    /// Guard values at the start of the current step.
    g_before: Vec<f64>,
    /// For guards exactly zero at the start of the step: the sign they leave zero with.
    zero_start: Vec<f64>,
    /// Start of the current step \[s\].
    t_step_start: f64,
    /// Recent event times, for the Zeno guard.
    recent_events: VecDeque<f64>,
    /// The stop time currently set in the backend.
    stop_set: Option<f64>,
    /// The time event that `stop_set` stands for, if it is not the end time.
    pending_time_event: Option<usize>,
    n_time_events: usize,
    n_crossings_filtered: usize,
    n_redetections_dropped: usize,
}

impl Driver<'_, '_> {
    /// A backend failure, or rather the model error recorded behind it, if any.
    pub(crate) fn prefer_pending(&self, error: IntegrationError) -> IntegrationError {
        match self.shared.take_pending() {
            Some(pending) => pending.into_error(),
            None => error,
        }
    }

    fn backend<T>(&self, result: Result<T, IntegrationError>) -> Result<T, IntegrationError> {
        result.map_err(|error| self.prefer_pending(error))
    }

    fn guards_at(&self, t_s: f64, x: &[f64], g: &mut [f64]) -> Result<(), IntegrationError> {
        self.shared.eval_guards(t_s, x, g);
        match self.shared.take_pending() {
            Some(pending) => Err(pending.into_error()),
            None => Ok(()),
        }
    }

    /// Emits the samples with output time `<= t_limit` (strictly `<` if `!inclusive`).
    fn emit_samples(
        &self,
        solver: &impl Stepper,
        run: &mut RunState,
        t_limit: f64,
        inclusive: bool,
    ) -> Result<(), IntegrationError> {
        while let Some(&t) = self.output_times_s.get(run.next_output) {
            if t > t_limit || (!inclusive && t == t_limit) {
                break;
            }
            // At the current time the state itself, exactly; elsewhere the dense output.
            let x = if t == solver.t() {
                solver.y()
            } else {
                self.backend(solver.interpolate(t))?
            };
            run.samples.push(Sample {
                t_s: t,
                x,
                mode: self.shared.mode.borrow().clone(),
            });
            run.next_output += 1;
        }
        Ok(())
    }

    /// Sets the backend's stop time to the next time event or the end time, if it changed.
    fn schedule(
        &self,
        solver: &mut impl Stepper,
        run: &mut RunState,
    ) -> Result<(), IntegrationError> {
        let t_now = solver.t();
        let next = {
            let mode = self.shared.mode.borrow();
            self.shared.system.next_time_event(t_now, &mode)
        };
        let (stop, event) = match next {
            Some(event) if event.t_s < self.t_end_s => {
                if event.t_s.is_nan() || event.t_s <= t_now {
                    return Err(IntegrationError::TimeEventNotAhead {
                        t_s: t_now,
                        event_t_s: event.t_s,
                        id: event.id,
                    });
                }
                (event.t_s, Some(event.id))
            }
            _ => (self.t_end_s, None),
        };
        run.pending_time_event = event;
        if run.stop_set != Some(stop) {
            self.backend(solver.set_stop_time(stop))?;
            run.stop_set = Some(stop);
        }
        Ok(())
    }

    /// Applies an accepted event at `t_s` with pre-event state `x_before`, reset result
    /// `x_after` / `new_mode`: moves the backend there, restarts it, records, checks Zeno.
    #[allow(clippy::too_many_arguments)]
    fn apply_event(
        &self,
        solver: &mut impl Stepper,
        run: &mut RunState,
        event: EventKind,
        t_s: f64,
        x_before: Vec<f64>,
        x_after: Vec<f64>,
        new_mode: Vec<i32>,
    ) -> Result<(), IntegrationError> {
        if let Some((component, value)) = first_non_finite(&x_after) {
            return Err(IntegrationError::NonFiniteState {
                t_s,
                component,
                value,
            });
        }
        if solver.t() != t_s {
            self.backend(solver.rewind(t_s))?;
        }
        let old_mode = self.shared.mode.replace(new_mode.clone());
        self.shared.generation.set(self.shared.generation.get() + 1);

        // dy must be recomputed in the new mode: BDF rebuilds its order-1 history from it.
        let mut dy = vec![0.0; self.shared.n_states];
        if !self.shared.eval_rhs(t_s, &x_after, &mut dy, true) {
            return Err(self
                .shared
                .take_pending()
                .map(Pending::into_error)
                .unwrap_or(IntegrationError::NonFiniteState {
                    t_s,
                    component: 0,
                    value: f64::NAN,
                }));
        }
        self.shared.note_accepted(&x_after);
        self.backend(solver.restart(t_s, &x_after, &dy))?;
        // The step estimate may have evaluated f once more; a failure there only means the
        // estimate is not used (the old step is kept), the step itself will evaluate f again.
        let _ = self.shared.take_pending();

        // Zeno guard.
        run.recent_events.push_back(t_s);
        while run
            .recent_events
            .front()
            .is_some_and(|&t0| t_s - t0 > self.config.zeno.window_s)
        {
            run.recent_events.pop_front();
        }
        if run.recent_events.len() > self.config.zeno.max_events {
            return Err(IntegrationError::Zeno {
                t_s,
                n_events: run.recent_events.len(),
                window_s: self.config.zeno.window_s,
                event,
                state: x_after,
            });
        }

        self.guards_at(t_s, &x_after, &mut run.g_before)?;
        self.set_zero_start(run, t_s, &x_after, &dy)?;
        run.events.push(EventRecord {
            t_s,
            event,
            old_mode,
            new_mode,
            x_before,
            x_after,
        });
        Ok(())
    }

    fn finish(&self, solver: &impl Stepper, mut run: RunState, stopped: bool) -> Trajectory {
        let backend = solver.stats();
        let stats = Stats {
            n_steps: backend.n_steps,
            n_rejected_steps: backend.n_rejected_steps,
            n_newton_iters: backend.n_newton_iters,
            n_newton_failures: backend.n_newton_failures,
            n_jacobian_evals: self.shared.n_jacobian_evals.get(),
            n_lu_factorizations: backend.n_lu_factorizations,
            n_rhs_evals: self.shared.n_rhs_evals.get(),
            n_events: run.events.len(),
            n_time_events: run.n_time_events,
            n_crossings_filtered: run.n_crossings_filtered,
            n_redetections_dropped: run.n_redetections_dropped,
        };
        Trajectory {
            samples: std::mem::take(&mut run.samples),
            events: std::mem::take(&mut run.events),
            final_t_s: solver.t(),
            final_x: solver.y(),
            final_mode: self.shared.mode.borrow().clone(),
            stopped_by_event: stopped,
            stats,
        }
    }

    /// Guard `guard_idx` at time `t_s` on the dense output of the last step.
    fn guard_on_step(
        &self,
        solver: &impl Stepper,
        guard_idx: usize,
        t_s: f64,
        g: &mut [f64],
    ) -> Result<f64, IntegrationError> {
        let x = self.backend(solver.interpolate(t_s))?;
        self.guards_at(t_s, &x, g)?;
        Ok(g[guard_idx])
    }

    /// A backend sees no crossing of a guard that starts a step at exactly zero (diffsol's
    /// `g0 g1 < 0` fails), so a guard reset to zero and crossed back within the first step (a ball whose
    /// next flight is shorter than the step) would be missed. For such guards `run.zero_start`
    /// holds the sign they leave zero with; if the guard has the opposite sign at `t_limit`,
    /// locate the crossing on the dense output by bisection. Returns the earliest one.
    fn missed_zero_start_crossing(
        &self,
        solver: &impl Stepper,
        run: &RunState,
        t_limit: f64,
    ) -> Result<Option<(usize, f64)>, IntegrationError> {
        if run.zero_start.iter().all(|&leave| leave == 0.0) {
            return Ok(None);
        }
        let mut g = vec![0.0; run.zero_start.len()];
        let g_limit = {
            let x = self.backend(solver.interpolate(t_limit))?;
            self.guards_at(t_limit, &x, &mut g)?;
            g.clone()
        };
        let mut earliest: Option<(usize, f64)> = None;
        for (guard_idx, &leave) in run.zero_start.iter().enumerate() {
            if leave == 0.0 || leave * g_limit[guard_idx] >= 0.0 {
                continue;
            }
            let (mut lo, mut hi) = (run.t_step_start, t_limit);
            for _ in 0..200 {
                let tol = 4.0 * f64::EPSILON * lo.abs().max(hi.abs()).max(1.0);
                if hi - lo <= tol {
                    break;
                }
                let mid = 0.5 * (lo + hi);
                let g_mid = self.guard_on_step(solver, guard_idx, mid, &mut g)?;
                if g_mid * leave > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            if earliest.is_none_or(|(_, t)| hi < t) {
                earliest = Some((guard_idx, hi));
            }
        }
        Ok(earliest)
    }

    /// After the crossing of guard `skip` at `t_root` was filtered out: the earliest crossing,
    /// in `(t_root, t_end]` of the current step, of any other guard that changed sign over the
    /// step and whose direction accepts it, located by bisection on the dense output.
    /// Returns `(guard, time, guard value before the step)`.
    fn later_crossing_in_step(
        &self,
        solver: &impl Stepper,
        run: &RunState,
        skip: usize,
        t_root: f64,
        g_end: &[f64],
    ) -> Result<Option<(usize, f64, f64)>, IntegrationError> {
        let t_end = solver.t();
        let mut g = vec![0.0; g_end.len()];
        let mut earliest: Option<(usize, f64, f64)> = None;
        for (guard_idx, (&before, &after)) in run.g_before.iter().zip(g_end).enumerate() {
            let accepts = {
                let mode = self.shared.mode.borrow();
                self.shared
                    .system
                    .guard_direction(guard_idx, &mode)
                    .accepts(before)
            };
            if guard_idx == skip || before == 0.0 || before * after >= 0.0 || !accepts {
                continue;
            }
            let (mut lo, mut hi) = (t_root, t_end);
            for _ in 0..200 {
                let tol = 4.0 * f64::EPSILON * lo.abs().max(hi.abs()).max(1.0);
                if hi - lo <= tol {
                    break;
                }
                let mid = 0.5 * (lo + hi);
                if self.guard_on_step(solver, guard_idx, mid, &mut g)? * before > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            if earliest.is_none_or(|(_, t, _)| hi < t) {
                earliest = Some((guard_idx, hi, before));
            }
        }
        Ok(earliest)
    }

    /// Records, for every guard that is exactly zero at `t_s`, the sign it leaves zero with:
    /// `g(t + δ, x + δ ẋ)` with `g(t, x) = 0`, so the first-order change along the flow.
    fn set_zero_start(
        &self,
        run: &mut RunState,
        t_s: f64,
        x: &[f64],
        dxdt: &[f64],
    ) -> Result<(), IntegrationError> {
        run.zero_start.fill(0.0);
        run.t_step_start = t_s;
        if self.shared.n_guards == 0 || run.g_before.iter().all(|&g| g != 0.0) {
            return Ok(());
        }
        let delta = f64::EPSILON.sqrt() * t_s.abs().max(1.0);
        let x_ahead: Vec<f64> = x.iter().zip(dxdt).map(|(xi, fi)| xi + delta * fi).collect();
        let mut g_ahead = vec![0.0; run.g_before.len()];
        self.guards_at(t_s + delta, &x_ahead, &mut g_ahead)?;
        for ((leave, &g0), &ga) in run.zero_start.iter_mut().zip(&run.g_before).zip(&g_ahead) {
            if g0 == 0.0 {
                *leave = ga;
            }
        }
        Ok(())
    }

    /// Handles a crossing of guard `guard_idx` at `t_root` whose guard value before the crossing
    /// was `g_before`: the direction filter, the reset, the re-detection rule, then the event.
    /// Returns `None` when the crossing is ignored (filtered or a dropped re-detection).
    fn guard_crossing(
        &self,
        solver: &mut impl Stepper,
        run: &mut RunState,
        guard_idx: usize,
        t_root: f64,
        g_before: f64,
    ) -> Result<Option<EventAction>, IntegrationError> {
        let direction = {
            let mode = self.shared.mode.borrow();
            self.shared.system.guard_direction(guard_idx, &mode)
        };
        let is_crossing = self.shared.n_guards > 0 && g_before != 0.0;
        if !(is_crossing && direction.accepts(g_before)) {
            run.n_crossings_filtered += 1;
            return Ok(None);
        }
        let event = EventKind::Guard(guard_idx);
        let x_root = self.backend(solver.interpolate(t_root))?;
        let old_mode = self.shared.mode.borrow().clone();
        let mut x_after = x_root.clone();
        let mut new_mode = old_mode.clone();
        let action = self
            .shared
            .system
            .reset(event, t_root, &mut x_after, &mut new_mode)
            .map_err(|source| IntegrationError::Reset {
                t_s: t_root,
                event,
                state: x_root.clone(),
                source,
            })?;
        if is_redundant_redetection(
            run.events.last(),
            event,
            t_root,
            self.config.redetection_window_s,
            (&old_mode, &new_mode),
            (&x_root, &x_after),
        ) {
            run.n_redetections_dropped += 1;
            return Ok(None);
        }
        self.emit_samples(solver, run, t_root, true)?;
        self.apply_event(solver, run, event, t_root, x_root, x_after, new_mode)?;
        Ok(Some(action))
    }

    /// Runs the event layer on `solver` from the start to the end time or a stopping event.
    pub(crate) fn drive(&self, solver: &mut impl Stepper) -> Result<Trajectory, IntegrationError> {
        // Building the solver may have evaluated f at t0; a failure there is already an error.
        if let Some(pending) = self.shared.take_pending() {
            return Err(pending.into_error());
        }
        let n_roots = self.shared.n_guards.max(1);
        let mut run = RunState {
            samples: Vec::with_capacity(self.output_times_s.len()),
            events: Vec::new(),
            next_output: 0,
            g_before: vec![0.0; n_roots],
            zero_start: vec![0.0; n_roots],
            t_step_start: solver.t(),
            recent_events: VecDeque::new(),
            stop_set: None,
            pending_time_event: None,
            n_time_events: 0,
            n_crossings_filtered: 0,
            n_redetections_dropped: 0,
        };
        let t0 = solver.t();
        let x0 = solver.y();
        let dy0 = solver.initial_derivative();
        if let Some(pending) = self.shared.take_pending() {
            return Err(pending.into_error());
        }
        self.guards_at(t0, &x0, &mut run.g_before)?;
        self.set_zero_start(&mut run, t0, &x0, &dy0)?;
        // Samples at t0 are the initial state.
        while self.output_times_s.get(run.next_output) == Some(&t0) {
            run.samples.push(Sample {
                t_s: t0,
                x: x0.clone(),
                mode: self.shared.mode.borrow().clone(),
            });
            run.next_output += 1;
        }
        let mut g_end = vec![0.0; n_roots];

        loop {
            self.schedule(solver, &mut run)?;
            let reason = solver.step();
            let pending = self.shared.take_pending();
            let reason = match reason {
                Ok(reason) => {
                    if let Some(pending) = pending.filter(Pending::is_fatal) {
                        return Err(pending.into_error());
                    }
                    reason
                }
                Err(error) => {
                    if let Some(pending) = pending {
                        return Err(pending.into_error());
                    }
                    return Err(error);
                }
            };
            let t_new = solver.t();
            let x_new = solver.y();
            if let Some((component, value)) = first_non_finite(&x_new) {
                return Err(IntegrationError::NonFiniteState {
                    t_s: t_new,
                    component,
                    value,
                });
            }
            self.shared.note_accepted(&x_new);
            if reason == StepEnd::StopReached {
                // The backend has unset its stop time; `schedule` sets the next one.
                run.stop_set = None;
            }

            // First, a crossing the backend cannot see (a guard that started the step at zero).
            let t_limit = match reason {
                StepEnd::Root { t_s: t_root, .. } => t_root,
                _ => t_new,
            };
            if let Some((guard_idx, t_missed)) =
                self.missed_zero_start_crossing(solver, &run, t_limit)?
            {
                let g_before = run.zero_start[guard_idx];
                if let Some(action) =
                    self.guard_crossing(solver, &mut run, guard_idx, t_missed, g_before)?
                {
                    if action == EventAction::Stop {
                        return Ok(self.finish(solver, run, true));
                    }
                    continue;
                }
            }
            run.zero_start.fill(0.0);
            run.t_step_start = t_new;

            match reason {
                StepEnd::Internal => {
                    self.emit_samples(solver, &mut run, t_new, true)?;
                    self.guards_at(t_new, &x_new, &mut run.g_before)?;
                }
                StepEnd::StopReached => {
                    self.emit_samples(solver, &mut run, t_new, true)?;
                    match run.pending_time_event.take() {
                        None => return Ok(self.finish(solver, run, false)),
                        Some(id) => {
                            let event = EventKind::Time(id);
                            let mut x_after = x_new.clone();
                            let mut new_mode = self.shared.mode.borrow().clone();
                            let action = self
                                .shared
                                .system
                                .reset(event, t_new, &mut x_after, &mut new_mode)
                                .map_err(|source| IntegrationError::Reset {
                                    t_s: t_new,
                                    event,
                                    state: x_new.clone(),
                                    source,
                                })?;
                            run.n_time_events += 1;
                            self.apply_event(
                                solver, &mut run, event, t_new, x_new, x_after, new_mode,
                            )?;
                            if action == EventAction::Stop {
                                return Ok(self.finish(solver, run, true));
                            }
                        }
                    }
                }
                StepEnd::Root {
                    t_s: t_root,
                    guard: guard_idx,
                } => {
                    self.guards_at(t_new, &x_new, &mut g_end)?;
                    let g_before = run.g_before.get(guard_idx).copied().unwrap_or(0.0);
                    match self.guard_crossing(solver, &mut run, guard_idx, t_root, g_before)? {
                        Some(EventAction::Stop) => return Ok(self.finish(solver, run, true)),
                        Some(EventAction::Continue) => {}
                        None => {
                            // Ignored. A backend reports the earliest root of a step, so
                            // another guard may have crossed later in the same step: find the
                            // earliest such crossing whose direction counts, and apply it.
                            if let Some((other, t_other, g_other)) = self
                                .later_crossing_in_step(solver, &run, guard_idx, t_root, &g_end)?
                            {
                                match self
                                    .guard_crossing(solver, &mut run, other, t_other, g_other)?
                                {
                                    Some(EventAction::Stop) => {
                                        return Ok(self.finish(solver, run, true));
                                    }
                                    Some(EventAction::Continue) => continue,
                                    None => {}
                                }
                            }
                            // Otherwise carry on from the end of the step, which has now been
                            // searched: the backend looks for no further roots in it.
                            self.emit_samples(solver, &mut run, t_new, true)?;
                            solver.skip_rest_of_step();
                            run.g_before.copy_from_slice(&g_end);
                        }
                    }
                }
            }
        }
    }
}

/// The re-detection rule: a detection of the same guard as the previous event, within
/// `window_s` of it, whose reset changes neither the mode nor the state, is dropped.
pub(crate) fn is_redundant_redetection(
    last: Option<&EventRecord>,
    event: EventKind,
    t_s: f64,
    window_s: f64,
    (old_mode, new_mode): (&[i32], &[i32]),
    (x_root, x_after): (&[f64], &[f64]),
) -> bool {
    last.is_some_and(|last| last.event == event && (t_s - last.t_s).abs() <= window_s)
        && old_mode == new_mode
        && x_root == x_after
}

#[cfg(test)]
mod tests;
