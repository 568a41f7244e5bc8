//! What a backend's callbacks share with the driver: the model, the mode, the evaluation
//! counters and the record of a failure ([`Pending`]), and the padding of the backend's dynamic
//! states with the quadratures of the last accepted step.
//!
//! A backend's callbacks are infallible from its point of view, so the model's errors travel
//! through [`Shared`]: a failing evaluation writes NaN (or the backend's recoverable-error code)
//! and records what happened; after every step the driver looks at the record. The mode lives in
//! a `RefCell` that the callbacks read and only the driver writes, between steps.

use std::cell::{Cell, RefCell};

use sim_core::EvalError;

use super::jacobian::JacCache;
use crate::InitialState;
use crate::config::IntegratorConfig;
use crate::error::IntegrationError;
use crate::system::HybridSystem;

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

/// Everything a backend's callbacks share with the driver.
pub(crate) struct Shared<'s> {
    pub(crate) system: &'s dyn HybridSystem,
    /// All states, quadratures included.
    pub(crate) n_states: usize,
    /// The states the backend's Newton iteration solves for: all but the quadratures, which
    /// are the last `n_states - n_dynamic`.
    pub(crate) n_dynamic: usize,
    pub(crate) n_guards: usize,
    pub(super) analytic: bool,
    /// [`HybridSystem::jacobian_pattern`], checked, by column (each column's rows), if any.
    pub(crate) pattern: Option<Vec<Vec<usize>>>,
    /// Set by a backend that factorises sparse: its `J v` calls may be sparsity probes.
    pub(crate) sparse: Cell<bool>,
    pub(super) mode: RefCell<Vec<i32>>,
    /// Bumped at every event, so the Jacobian cache never outlives a mode.
    pub(super) generation: Cell<u64>,
    pub(super) pending: RefCell<Option<Pending>>,
    pub(super) jac: RefCell<JacCache>,
    pub(super) n_rhs_evals: Cell<usize>,
    pub(super) n_jacobian_evals: Cell<usize>,
    /// `atol_j / rtol`: the smallest size of state j the finite difference assumes.
    pub(super) typical_scale: Vec<f64>,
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
    // Every state and derivative passes through here at every evaluation: a scan without an
    // early exit first (it compiles to vector compares), the search only when it fails.
    if values.iter().fold(true, |all, v| all & v.is_finite()) {
        return None;
    }
    values
        .iter()
        .copied()
        .enumerate()
        .find(|(_, value)| !value.is_finite())
}

impl<'s> Shared<'s> {
    pub(super) fn new(
        system: &'s dyn HybridSystem,
        analytic: bool,
        pattern: Option<Vec<Vec<usize>>>,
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
            pattern,
            sparse: Cell::new(false),
            mode: RefCell::new(start.mode.clone()),
            generation: Cell::new(0),
            pending: RefCell::new(None),
            jac: RefCell::new(JacCache::new(n_states, n_dynamic)),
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
    pub(super) fn record(&self, record: Pending) {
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
    pub(super) fn with_padded<R>(
        &self,
        y: &[f64],
        body: impl FnOnce(&[f64], &mut [f64]) -> R,
    ) -> R {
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
