//! The diffsol backend and the event layer that drives it.
//!
//! diffsol's closures are infallible `Fn`s, so the model's errors travel through [`Shared`]: a
//! failing evaluation writes NaN (which makes diffsol's Newton iteration fail, so the step is
//! retried smaller) and records what happened; after every `step()` the driver looks at the
//! record. The mode lives in a `RefCell` that the closures read and only the driver writes,
//! between steps.

use std::cell::{Cell, RefCell};
use std::collections::VecDeque;

use diffsol::error::OdeSolverError;
use diffsol::{
    DiffsolError, NalgebraContext, NalgebraLU, NalgebraMat, NalgebraVec, OdeBuilder, OdeEquations,
    OdeSolverMethod, OdeSolverStopReason, Vector, VectorCommon,
};
use sim_core::EvalError;

use crate::config::{IntegratorConfig, Method};
use crate::error::{BackendFailure, IntegrationError};
use crate::system::{EventAction, EventKind, HybridSystem, Jacobian};
use crate::trajectory::{EventRecord, Sample, Stats, Trajectory};
use crate::{InitialState, Integrator};

type Mat = NalgebraMat<f64>;
type Vec64 = NalgebraVec<f64>;
type Lu = NalgebraLU<f64>;

/// The default backend: diffsol 0.19 (BDF or ESDIRK34, nalgebra dense LU).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Diffsol;

impl Integrator for Diffsol {
    fn integrate(
        &self,
        system: &dyn HybridSystem,
        start: &InitialState,
        t_end_s: f64,
        output_times_s: &[f64],
        config: &IntegratorConfig,
    ) -> Result<Trajectory, IntegrationError> {
        run(system, start, t_end_s, output_times_s, config)
    }
}

/// What went wrong inside a closure, kept until the driver can report it.
#[derive(Debug, Clone)]
enum Pending {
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
    fn is_fatal(&self) -> bool {
        match self {
            Pending::Eval { source, .. } => !matches!(source, EvalError::OutOfDomain { .. }),
            Pending::NonFinite { .. } => false,
            Pending::Guard { .. } => true,
        }
    }

    fn into_error(self) -> IntegrationError {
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
}

/// Everything the diffsol closures share with the driver.
struct Shared<'s> {
    system: &'s dyn HybridSystem,
    n_states: usize,
    n_guards: usize,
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
}

fn first_non_finite(values: &[f64]) -> Option<(usize, f64)> {
    values
        .iter()
        .copied()
        .enumerate()
        .find(|(_, value)| !value.is_finite())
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

    /// `f(t, x)` into `dxdt`, counting; NaN-filled and recorded on failure. Returns success.
    fn eval_rhs(&self, t_s: f64, x: &[f64], dxdt: &mut [f64], count: bool) -> bool {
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

    /// `J(t, x) v` into `out`, from the cached analytic Jacobian or a directional difference.
    fn jac_mul(&self, t_s: f64, x: &[f64], v: &[f64], out: &mut [f64]) {
        let mut cache = self.jac.borrow_mut();
        let cache = &mut *cache;
        let generation = self.generation.get();
        if first_non_finite(x).is_some() {
            out.fill(f64::NAN);
            return;
        }
        let hit = cache.valid
            && cache.t_s.to_bits() == t_s.to_bits()
            && cache.generation == generation
            && cache.x.as_slice() == x;
        if !hit {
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
            if !ok {
                out.fill(f64::NAN);
                return;
            }
            cache.valid = true;
            cache.t_s = t_s;
            cache.generation = generation;
            cache.x.copy_from_slice(x);
        }
        let n = self.n_states;
        if self.analytic {
            for (row, out_row) in out.iter_mut().enumerate() {
                let jac_row = &cache.jac[row * n..(row + 1) * n];
                *out_row = jac_row.iter().zip(v).map(|(a, b)| a * b).sum();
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
        for ((xp, xi), vi) in cache.x_pert.iter_mut().zip(x).zip(v) {
            *xp = xi + eps * vi;
        }
        if !self.eval_rhs(t_s, &cache.x_pert, &mut cache.f_pert, false) {
            out.fill(f64::NAN);
            return;
        }
        for ((o, fp), f0) in out.iter_mut().zip(&cache.f_pert).zip(&cache.f0) {
            *o = (fp - f0) / eps;
        }
    }

    /// Guards into `g` (one dummy constant when the system has none).
    fn eval_guards(&self, t_s: f64, x: &[f64], g: &mut [f64]) {
        if self.n_guards == 0 {
            g.fill(1.0);
            return;
        }
        let mode = self.mode.borrow();
        if let Err(source) = self.system.guards(t_s, x, &mode, g) {
            self.record(Pending::Guard {
                t_s,
                state: x.to_vec(),
                source,
            });
            g.fill(f64::NAN);
        }
    }

    fn take_pending(&self) -> Option<Pending> {
        self.pending.borrow_mut().take()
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

fn run(
    system: &dyn HybridSystem,
    start: &InitialState,
    t_end_s: f64,
    output_times_s: &[f64],
    config: &IntegratorConfig,
) -> Result<Trajectory, IntegrationError> {
    let n_states = system.n_states();
    validate(n_states, start, t_end_s, output_times_s, config)?;
    let n_guards = system.n_guards();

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

    let shared = Shared {
        system,
        n_states,
        n_guards,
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
        }),
        n_rhs_evals: Cell::new(0),
        n_jacobian_evals: Cell::new(0),
        typical_scale: config.atol.iter().map(|atol| atol / config.rtol).collect(),
    };

    let setup_error = |shared: &Shared<'_>, error: DiffsolError| match shared.take_pending() {
        Some(pending) => pending.into_error(),
        None => backend_error(start.t_s, start.x.clone(), &error),
    };

    let shared_ref = &shared;
    let build = OdeBuilder::<Mat>::new()
        .t0(start.t_s)
        .rtol(config.rtol)
        .atol(config.atol.iter().copied())
        .rhs_implicit(
            move |x: &[f64], _p: &[f64], t: f64, y: &mut [f64]| {
                shared_ref.eval_rhs(t, x, y, true);
            },
            move |x: &[f64], _p: &[f64], t: f64, v: &[f64], y: &mut [f64]| {
                shared_ref.jac_mul(t, x, v, y);
            },
        )
        .root(
            move |x: &[f64], _p: &[f64], t: f64, g: &mut [f64]| {
                shared_ref.eval_guards(t, x, g);
            },
            n_guards.max(1),
        )
        .init(
            |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&start.x),
            n_states,
        )
        .build();
    let mut problem = build.map_err(|e| setup_error(&shared, e))?;
    problem.ode_options.max_number_timesteps = config.max_steps;
    problem.ode_options.min_timestep = config.min_step_s;

    let driver = Driver {
        shared: &shared,
        config,
        t_end_s,
        output_times_s,
    };
    match config.method {
        Method::Bdf => {
            let mut solver = problem.bdf::<Lu>().map_err(|e| setup_error(&shared, e))?;
            solver.config_mut().maximum_number_timesteps = config.max_steps;
            solver.config_mut().minimum_timestep = config.min_step_s;
            driver.drive(&mut solver)
        }
        Method::Esdirk34 => {
            let mut solver = problem
                .esdirk34::<Lu>()
                .map_err(|e| setup_error(&shared, e))?;
            solver.config_mut().maximum_number_timesteps = config.max_steps;
            solver.config_mut().minimum_timestep = config.min_step_s;
            driver.drive(&mut solver)
        }
    }
}

/// Maps a diffsol error with no pending model error onto ours.
fn backend_error(t_s: f64, state: Vec<f64>, error: &DiffsolError) -> IntegrationError {
    let failure = match error {
        DiffsolError::OdeSolverError(ode) => match ode {
            OdeSolverError::StepSizeTooSmall { time } => {
                return IntegrationError::StepSizeTooSmall {
                    t_s: *time,
                    h_s: f64::NAN,
                    state,
                };
            }
            OdeSolverError::TooManyNonlinearSolverFailures { time, num_failures } => {
                return IntegrationError::ConvergenceFailure {
                    t_s: *time,
                    n_failures: *num_failures,
                    state,
                };
            }
            OdeSolverError::TooManyErrorTestFailures { time, num_failures } => {
                return IntegrationError::ErrorTestFailures {
                    t_s: *time,
                    n_failures: *num_failures,
                    state,
                };
            }
            OdeSolverError::TooManyTimesteps { time, num_steps } => {
                return IntegrationError::StepBudgetExhausted {
                    t_s: *time,
                    max_steps: *num_steps,
                    state,
                };
            }
            OdeSolverError::InterpolationTimeAfterCurrentTime
            | OdeSolverError::InterpolationTimeOutsideCurrentStep
            | OdeSolverError::InterpolationTimeGreaterThanCurrentTime
            | OdeSolverError::InterpolationVectorWrongSize { .. } => BackendFailure::Interpolation,
            OdeSolverError::BuilderError(_)
            | OdeSolverError::StateProblemMismatch
            | OdeSolverError::ProblemNotSet
            | OdeSolverError::StateNotSet => BackendFailure::Setup,
            _ => BackendFailure::Unclassified,
        },
        DiffsolError::LaError(_) => BackendFailure::LinearSolver,
        DiffsolError::NonLinearSolverError(_) => BackendFailure::NonlinearSolver,
        _ => BackendFailure::Unclassified,
    };
    IntegrationError::Backend {
        t_s,
        failure,
        state,
    }
}

struct Driver<'d, 's> {
    shared: &'d Shared<'s>,
    config: &'d IntegratorConfig,
    t_end_s: f64,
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
    fn state_vec<'a, Eqn, S>(solver: &S) -> Vec<f64>
    where
        Eqn: OdeEquations<T = f64, V = Vec64, C = NalgebraContext> + 'a,
        S: OdeSolverMethod<'a, Eqn>,
    {
        solver.state().y.inner().as_slice().to_vec()
    }

    fn fail<'a, Eqn, S>(&self, solver: &S, error: &DiffsolError) -> IntegrationError
    where
        Eqn: OdeEquations<T = f64, V = Vec64, C = NalgebraContext> + 'a,
        S: OdeSolverMethod<'a, Eqn>,
    {
        if let Some(pending) = self.shared.take_pending() {
            return pending.into_error();
        }
        let state = solver.state();
        let mut mapped = backend_error(state.t, Self::state_vec(solver), error);
        if let IntegrationError::StepSizeTooSmall { h_s, .. } = &mut mapped {
            *h_s = state.h;
        }
        mapped
    }

    fn guards_at(&self, t_s: f64, x: &[f64], g: &mut [f64]) -> Result<(), IntegrationError> {
        self.shared.eval_guards(t_s, x, g);
        match self.shared.take_pending() {
            Some(pending) => Err(pending.into_error()),
            None => Ok(()),
        }
    }

    /// Emits the samples with output time `<= t_limit` (strictly `<` if `!inclusive`).
    fn emit_samples<'a, Eqn, S>(
        &self,
        solver: &S,
        run: &mut RunState,
        t_limit: f64,
        inclusive: bool,
    ) -> Result<(), IntegrationError>
    where
        Eqn: OdeEquations<T = f64, V = Vec64, C = NalgebraContext> + 'a,
        S: OdeSolverMethod<'a, Eqn>,
    {
        while let Some(&t) = self.output_times_s.get(run.next_output) {
            if t > t_limit || (!inclusive && t == t_limit) {
                break;
            }
            // At the current time the state itself, exactly; elsewhere the dense output.
            let x = if t == solver.state().t {
                Self::state_vec(solver)
            } else {
                solver
                    .interpolate(t)
                    .map_err(|e| self.fail(solver, &e))?
                    .inner()
                    .as_slice()
                    .to_vec()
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
    fn schedule<'a, Eqn, S>(
        &self,
        solver: &mut S,
        run: &mut RunState,
    ) -> Result<(), IntegrationError>
    where
        Eqn: OdeEquations<T = f64, V = Vec64, C = NalgebraContext> + 'a,
        S: OdeSolverMethod<'a, Eqn>,
    {
        let t_now = solver.state().t;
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
            solver
                .set_stop_time(stop)
                .map_err(|e| self.fail(solver, &e))?;
            run.stop_set = Some(stop);
        }
        Ok(())
    }

    /// Applies an accepted event at `t_s` with pre-event state `x_before`, reset result
    /// `x_after` / `new_mode`: moves the backend there, restarts it, records, checks Zeno.
    #[allow(clippy::too_many_arguments)]
    fn apply_event<'a, Eqn, S>(
        &self,
        solver: &mut S,
        run: &mut RunState,
        event: EventKind,
        t_s: f64,
        x_before: Vec<f64>,
        x_after: Vec<f64>,
        new_mode: Vec<i32>,
    ) -> Result<(), IntegrationError>
    where
        Eqn: OdeEquations<T = f64, V = Vec64, C = NalgebraContext> + 'a,
        S: OdeSolverMethod<'a, Eqn>,
    {
        if let Some((component, value)) = first_non_finite(&x_after) {
            return Err(IntegrationError::NonFiniteState {
                t_s,
                component,
                value,
            });
        }
        if solver.state().t != t_s {
            solver
                .state_mut_back(t_s)
                .map_err(|e| self.fail(solver, &e))?;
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
        {
            // Any state_mut() makes diffsol restart at order 1 and re-initialise the root finder.
            let problem = solver.problem();
            let h_old = solver.state().h;
            let order = match self.config.method {
                Method::Bdf => 1,
                Method::Esdirk34 => 3,
            };
            let mut state = solver.state_mut();
            state.y.inner_mut().as_mut_slice().copy_from_slice(&x_after);
            state.dy.inner_mut().as_mut_slice().copy_from_slice(&dy);
            // Re-estimate the first step from the new derivative (Hairer–Nørsett–Wanner II.4,
            // as CVODE does on CVodeReInit) and never restart with more than the old step. A
            // kept step can be longer than the whole next phase (a ball's next flight, say):
            // a guard that restarts at exactly zero would then be crossed twice in one step
            // and the event missed.
            state.set_step_size(1.0, &problem.atol, problem.rtol, &problem.eqn, order);
            let h_new = *state.h;
            *state.h = if h_new.is_finite() && h_new > 0.0 {
                h_new.min(h_old)
            } else {
                h_old
            };
        }
        // The step estimate evaluated f once more; a failure there only means the estimate is
        // not used (the old step was kept above), the step itself will evaluate f again.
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

    fn finish<'a, Eqn, S>(&self, solver: &S, mut run: RunState, stopped: bool) -> Trajectory
    where
        Eqn: OdeEquations<T = f64, V = Vec64, C = NalgebraContext> + 'a,
        S: OdeSolverMethod<'a, Eqn>,
    {
        let backend = solver.get_statistics();
        let stats = Stats {
            n_steps: backend.number_of_steps,
            n_rejected_steps: backend.number_of_error_test_failures,
            n_newton_iters: backend.number_of_nonlinear_solver_iterations,
            n_newton_failures: backend.number_of_nonlinear_solver_fails,
            n_jacobian_evals: self.shared.n_jacobian_evals.get(),
            n_lu_factorizations: backend.number_of_linear_solver_setups,
            n_rhs_evals: self.shared.n_rhs_evals.get(),
            n_events: run.events.len(),
            n_time_events: run.n_time_events,
            n_crossings_filtered: run.n_crossings_filtered,
            n_redetections_dropped: run.n_redetections_dropped,
        };
        let final_x = Self::state_vec(solver);
        Trajectory {
            samples: std::mem::take(&mut run.samples),
            events: std::mem::take(&mut run.events),
            final_t_s: solver.state().t,
            final_x,
            final_mode: self.shared.mode.borrow().clone(),
            stopped_by_event: stopped,
            stats,
        }
    }

    /// Guard `guard_idx` at time `t_s` on the dense output of the last step.
    fn guard_on_step<'a, Eqn, S>(
        &self,
        solver: &S,
        guard_idx: usize,
        t_s: f64,
        g: &mut [f64],
    ) -> Result<f64, IntegrationError>
    where
        Eqn: OdeEquations<T = f64, V = Vec64, C = NalgebraContext> + 'a,
        S: OdeSolverMethod<'a, Eqn>,
    {
        let x = solver
            .interpolate(t_s)
            .map_err(|e| self.fail(solver, &e))?
            .inner()
            .as_slice()
            .to_vec();
        self.guards_at(t_s, &x, g)?;
        Ok(g[guard_idx])
    }

    /// diffsol sees no crossing of a guard that starts a step at exactly zero (`g0 g1 < 0`
    /// fails), so a guard reset to zero and crossed back within the first step (a ball whose
    /// next flight is shorter than the step) would be missed. For such guards `run.zero_start`
    /// holds the sign they leave zero with; if the guard has the opposite sign at `t_limit`,
    /// locate the crossing on the dense output by bisection. Returns the earliest one.
    fn missed_zero_start_crossing<'a, Eqn, S>(
        &self,
        solver: &S,
        run: &RunState,
        t_limit: f64,
    ) -> Result<Option<(usize, f64)>, IntegrationError>
    where
        Eqn: OdeEquations<T = f64, V = Vec64, C = NalgebraContext> + 'a,
        S: OdeSolverMethod<'a, Eqn>,
    {
        if run.zero_start.iter().all(|&leave| leave == 0.0) {
            return Ok(None);
        }
        let mut g = vec![0.0; run.zero_start.len()];
        let g_limit = {
            let x = solver
                .interpolate(t_limit)
                .map_err(|e| self.fail(solver, &e))?
                .inner()
                .as_slice()
                .to_vec();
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
    fn later_crossing_in_step<'a, Eqn, S>(
        &self,
        solver: &S,
        run: &RunState,
        skip: usize,
        t_root: f64,
        g_end: &[f64],
    ) -> Result<Option<(usize, f64, f64)>, IntegrationError>
    where
        Eqn: OdeEquations<T = f64, V = Vec64, C = NalgebraContext> + 'a,
        S: OdeSolverMethod<'a, Eqn>,
    {
        let t_end = solver.state().t;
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
    fn guard_crossing<'a, Eqn, S>(
        &self,
        solver: &mut S,
        run: &mut RunState,
        guard_idx: usize,
        t_root: f64,
        g_before: f64,
    ) -> Result<Option<EventAction>, IntegrationError>
    where
        Eqn: OdeEquations<T = f64, V = Vec64, C = NalgebraContext> + 'a,
        S: OdeSolverMethod<'a, Eqn>,
    {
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
        let x_root = solver
            .interpolate(t_root)
            .map_err(|e| self.fail(solver, &e))?
            .inner()
            .as_slice()
            .to_vec();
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

    fn drive<'a, Eqn, S>(&self, solver: &mut S) -> Result<Trajectory, IntegrationError>
    where
        Eqn: OdeEquations<T = f64, V = Vec64, C = NalgebraContext> + 'a,
        S: OdeSolverMethod<'a, Eqn>,
    {
        // Building the solver evaluated f at t0; a failure there is already an error.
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
            t_step_start: solver.state().t,
            recent_events: VecDeque::new(),
            stop_set: None,
            pending_time_event: None,
            n_time_events: 0,
            n_crossings_filtered: 0,
            n_redetections_dropped: 0,
        };
        let t0 = solver.state().t;
        let x0 = Self::state_vec(solver);
        let dy0 = solver.state().dy.inner().as_slice().to_vec();
        if let Some(h) = self.config.initial_step_s {
            *solver.state_mut().h = h;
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
                    return Err(self.fail(solver, &error));
                }
            };
            let t_new = solver.state().t;
            let x_new = Self::state_vec(solver);
            if let Some((component, value)) = first_non_finite(&x_new) {
                return Err(IntegrationError::NonFiniteState {
                    t_s: t_new,
                    component,
                    value,
                });
            }
            if reason == OdeSolverStopReason::TstopReached {
                // diffsol has unset its stop time; `schedule` sets the next one.
                run.stop_set = None;
            }

            // First, a crossing diffsol cannot see (a guard that started the step at zero).
            let t_limit = match reason {
                OdeSolverStopReason::RootFound(t_root, _) => t_root,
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
                OdeSolverStopReason::InternalTimestep => {
                    self.emit_samples(solver, &mut run, t_new, true)?;
                    self.guards_at(t_new, &x_new, &mut run.g_before)?;
                }
                OdeSolverStopReason::TstopReached => {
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
                OdeSolverStopReason::RootFound(t_root, guard_idx) => {
                    self.guards_at(t_new, &x_new, &mut g_end)?;
                    let g_before = run.g_before.get(guard_idx).copied().unwrap_or(0.0);
                    match self.guard_crossing(solver, &mut run, guard_idx, t_root, g_before)? {
                        Some(EventAction::Stop) => return Ok(self.finish(solver, run, true)),
                        Some(EventAction::Continue) => {}
                        None => {
                            // Ignored. diffsol reports only the earliest root of a step, so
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
                            // Otherwise carry on from the end of the step. diffsol's root finder
                            // keeps a stale bracket start after a root, so restart it here.
                            self.emit_samples(solver, &mut run, t_new, true)?;
                            let _ = solver.state_mut();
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
