//! The diffsol backend: diffsol 0.19's BDF or ESDIRK34 with nalgebra's dense LU or, for a
//! large Newton system whose pattern the system declares, faer's sparse LU
//! ([`IntegratorConfig::linear_solver`]), as a [`Stepper`] for the event layer in
//! [`crate::driver`].
//!
//! diffsol's closures are infallible `Fn`s: they call [`Shared`], which writes NaN on a model
//! failure (diffsol's Newton iteration then fails and the step is retried smaller) and records
//! the failure for the driver. diffsol is matrix-free at this interface: it asks for `J v`
//! products, served from one cached dense Jacobian per `(t, x)`.
//!
//! Quadratures ([`HybridSystem::n_quadratures`]) are diffsol's integrated outputs
//! (`integrate_out`): its BDF integrates them with the same step and order after each Newton
//! solve, inside its error test (`out_rtol`, `out_atol` set to ours), so its Newton system and
//! LU are the dynamic states only. The stepper's states are `y` (dynamic) followed by `g`
//! (diffsol's name for the integrated outputs).

use std::marker::PhantomData;

use diffsol::error::OdeSolverError;
use diffsol::matrix::MatrixRef;
use diffsol::{DefaultDenseMatrix, VectorCommon, VectorRef};
use diffsol::{
    DiffsolError, FaerSparseLU, FaerSparseMat, FaerVec, LinearSolver, Matrix, NalgebraLU,
    NalgebraMat, NalgebraVec, OdeBuilder, OdeEquations, OdeEquationsImplicit, OdeSolverMethod,
    OdeSolverProblem, OdeSolverStopReason, Vector,
};

use crate::config::{IntegratorConfig, Method};
use crate::driver::{Backend, BackendStats, Driver, StepEnd, Stepper, integrate_with};
use crate::error::{BackendFailure, IntegrationError};
use crate::system::HybridSystem;
use crate::trajectory::Trajectory;
use crate::{InitialState, Integrator};

/// The default backend: diffsol 0.19 (BDF or ESDIRK34, nalgebra's dense LU or faer's sparse
/// LU by [`IntegratorConfig::linear_solver`]).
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
        integrate_with(self, system, start, t_end_s, output_times_s, config)
    }
}

impl Backend for Diffsol {
    fn run(&self, driver: &Driver<'_, '_>) -> Result<Trajectory, IntegrationError> {
        let shared = driver.shared;
        let sparse = driver
            .config
            .linear_solver
            .is_sparse(shared.n_dynamic, shared.pattern.is_some());
        shared.sparse.set(sparse);
        if sparse {
            run_with::<FaerSparseMat<f64>, FaerSparseLU<f64>>(driver)
        } else {
            run_with::<NalgebraMat<f64>, NalgebraLU<f64>>(driver)
        }
    }
}

/// The run with matrix type `M` and its LU `LS`: nalgebra's dense matrices, or faer's sparse
/// ones, whose pattern diffsol finds by probing `J v` with NaN ([`Shared::jac_mul_dynamic`]
/// answers from the declared pattern) and fills by colouring (one `J v` per group of columns
/// that share no row).
///
/// [`Shared::jac_mul_dynamic`]: crate::driver::Shared::jac_mul_dynamic
fn run_with<M, LS>(driver: &Driver<'_, '_>) -> Result<Trajectory, IntegrationError>
where
    M: Matrix<T = f64>,
    M::V: DefaultDenseMatrix<T = f64, C = M::C> + HostSlice,
    for<'b> &'b M::V: VectorRef<M::V>,
    for<'b> &'b M: MatrixRef<M>,
    LS: LinearSolver<M>,
{
    let shared = driver.shared;
    let config = driver.config;
    let start = driver.start;
    let nd = shared.n_dynamic;
    let builder = OdeBuilder::<M>::new()
        .t0(start.t_s)
        .rtol(config.rtol)
        .atol(config.atol[..nd].iter().copied())
        .rhs_implicit(
            move |y: &[f64], _p: &[f64], t: f64, dydt: &mut [f64]| {
                shared.eval_dynamic(t, y, dydt);
            },
            move |y: &[f64], _p: &[f64], t: f64, v: &[f64], jv: &mut [f64]| {
                shared.jac_mul_dynamic(t, y, v, jv);
            },
        )
        .root(
            move |y: &[f64], _p: &[f64], t: f64, g: &mut [f64]| {
                shared.eval_guards_dynamic(t, y, g);
            },
            shared.n_guards.max(1),
        )
        .init(
            |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&start.x[..nd]),
            nd,
        );
    if nd == shared.n_states {
        return solve::<_, LS>(driver, builder.build());
    }
    let with_quadratures = builder
        .out_implicit(
            move |y: &[f64], _p: &[f64], t: f64, dqdt: &mut [f64]| {
                shared.eval_quadratures(t, y, dqdt);
            },
            // diffsol differentiates the outputs only for sensitivities, which are never
            // asked for here; NaN makes any other use fail loudly instead of silently.
            |_y: &[f64], _p: &[f64], _t: f64, _v: &[f64], jv: &mut [f64]| jv.fill(f64::NAN),
            shared.n_states - nd,
        )
        .integrate_out(true)
        .out_rtol(config.rtol)
        .out_atol(config.atol[nd..].iter().copied());
    solve::<_, LS>(driver, with_quadratures.build())
}

/// Sets the step budget of a built problem, builds the configured method's solver with the
/// linear solver `LS`, sets the quadratures' initial values and runs the event layer on it.
fn solve<Eqn, LS>(
    driver: &Driver<'_, '_>,
    built: Result<OdeSolverProblem<Eqn>, DiffsolError>,
) -> Result<Trajectory, IntegrationError>
where
    Eqn: OdeEquationsImplicit<T = f64>,
    Eqn::V: DefaultDenseMatrix<T = f64, C = Eqn::C> + HostSlice,
    for<'b> &'b Eqn::V: VectorRef<Eqn::V>,
    for<'b> &'b Eqn::M: MatrixRef<Eqn::M>,
    LS: LinearSolver<Eqn::M>,
{
    let config = driver.config;
    let start = driver.start;
    let nd = driver.shared.n_dynamic;
    let has_quadratures = nd < start.x.len();
    let setup_error = |error: DiffsolError| {
        driver.prefer_pending(backend_error(start.t_s, start.x.clone(), &error))
    };
    let mut problem = built.map_err(setup_error)?;
    problem.ode_options.max_number_timesteps = config.max_steps;
    problem.ode_options.min_timestep = config.min_step_s;
    // diffsol starts its integrated outputs at zero. (Any `state_mut` makes it restart at
    // order 1 with its root finder re-armed, which is where a first step is anyway.)
    let start_quadratures = |state: diffsol::StateRefMut<'_, Eqn::V>| {
        assign(state.g, &start.x[nd..]);
    };
    match config.method {
        Method::Bdf => {
            let mut solver = problem.bdf::<LS>().map_err(setup_error)?;
            solver.config_mut().maximum_number_timesteps = config.max_steps;
            solver.config_mut().minimum_timestep = config.min_step_s;
            if has_quadratures {
                start_quadratures(solver.state_mut());
            }
            driver.drive(&mut DiffsolStepper::new(solver, config, has_quadratures))
        }
        Method::Esdirk34 => {
            let mut solver = problem.esdirk34::<LS>().map_err(setup_error)?;
            solver.config_mut().maximum_number_timesteps = config.max_steps;
            solver.config_mut().minimum_timestep = config.min_step_s;
            if has_quadratures {
                start_quadratures(solver.state_mut());
            }
            driver.drive(&mut DiffsolStepper::new(solver, config, has_quadratures))
        }
    }
}

/// The host slice of a diffsol vector of one batch: read without diffsol's element-wise
/// `clone_as_vec` (an iterator copy, about 1 % of a robot climb's instructions).
trait HostSlice {
    fn host_slice(&self) -> &[f64];
}

impl HostSlice for NalgebraVec<f64> {
    fn host_slice(&self) -> &[f64] {
        self.inner().as_slice()
    }
}

impl HostSlice for FaerVec<f64> {
    fn host_slice(&self) -> &[f64] {
        self.inner().col_as_slice(0)
    }
}

/// Writes `values` into a diffsol vector (dense or the sparse path's faer vector).
fn assign<V: Vector<T = f64>>(target: &mut V, values: &[f64]) {
    let source = V::from_slice(values, target.context().clone());
    target.copy_from(&source);
}

/// A diffsol solver as a [`Stepper`].
struct DiffsolStepper<'a, Eqn, S> {
    solver: S,
    /// The order a restart begins with, for the step-size estimate (BDF 1, ESDIRK34 3).
    restart_order: usize,
    /// Whether the last states are quadratures (diffsol's integrated outputs `g`).
    has_quadratures: bool,
    _eqn: PhantomData<&'a Eqn>,
}

impl<'a, Eqn, S> DiffsolStepper<'a, Eqn, S>
where
    Eqn: OdeEquations<T = f64> + 'a,
    Eqn::V: HostSlice,
    S: OdeSolverMethod<'a, Eqn>,
{
    /// Wraps `solver`, whose step budget and minimum step are already set from `config`.
    /// With `has_quadratures` the last states are diffsol's integrated outputs `g`.
    fn new(mut solver: S, config: &IntegratorConfig, has_quadratures: bool) -> Self {
        if let Some(h) = config.initial_step_s {
            *solver.state_mut().h = h;
        }
        let restart_order = match config.method {
            Method::Bdf => 1,
            Method::Esdirk34 => 3,
        };
        Self {
            solver,
            restart_order,
            has_quadratures,
            _eqn: PhantomData,
        }
    }

    fn fail(&self, error: &DiffsolError) -> IntegrationError {
        let state = self.solver.state();
        let mut mapped = backend_error(state.t, self.y(), error);
        if let IntegrationError::StepSizeTooSmall { h_s, .. } = &mut mapped {
            *h_s = state.h;
        }
        mapped
    }
}

impl<'a, Eqn, S> Stepper for DiffsolStepper<'a, Eqn, S>
where
    Eqn: OdeEquations<T = f64> + 'a,
    Eqn::V: HostSlice,
    S: OdeSolverMethod<'a, Eqn>,
{
    fn t(&self) -> f64 {
        self.solver.state().t
    }

    fn y(&self) -> Vec<f64> {
        let state = self.solver.state();
        let mut y = state.y.host_slice().to_vec();
        if self.has_quadratures {
            y.extend_from_slice(state.g.host_slice());
        }
        y
    }

    fn initial_derivative(&mut self) -> Vec<f64> {
        // Building the solver evaluated f at t0 into dy (and the quadratures' into dg).
        let state = self.solver.state();
        let mut dy = state.dy.host_slice().to_vec();
        if self.has_quadratures {
            dy.extend_from_slice(state.dg.host_slice());
        }
        dy
    }

    fn step(&mut self) -> Result<StepEnd, IntegrationError> {
        match self.solver.step() {
            Ok(OdeSolverStopReason::InternalTimestep) => Ok(StepEnd::Internal),
            Ok(OdeSolverStopReason::TstopReached) => Ok(StepEnd::StopReached),
            Ok(OdeSolverStopReason::RootFound(t_s, guard)) => Ok(StepEnd::Root { t_s, guard }),
            Err(error) => Err(self.fail(&error)),
        }
    }

    fn interpolate(&self, t_s: f64) -> Result<Vec<f64>, IntegrationError> {
        let mut x = self
            .solver
            .interpolate(t_s)
            .map(|y| y.host_slice().to_vec())
            .map_err(|e| self.fail(&e))?;
        if self.has_quadratures {
            let g = self
                .solver
                .interpolate_out(t_s)
                .map_err(|e| self.fail(&e))?;
            x.extend_from_slice(g.host_slice());
        }
        Ok(x)
    }

    fn set_stop_time(&mut self, t_s: f64) -> Result<(), IntegrationError> {
        self.solver.set_stop_time(t_s).map_err(|e| self.fail(&e))
    }

    fn rewind(&mut self, t_s: f64) -> Result<(), IntegrationError> {
        match self.solver.state_mut_back(t_s) {
            Ok(()) => Ok(()),
            Err(e) => Err(self.fail(&e)),
        }
    }

    fn restart(
        &mut self,
        t_s: f64,
        x: &[f64],
        dy: &[f64],
        h_max_s: Option<f64>,
    ) -> Result<(), IntegrationError> {
        // Any state_mut() makes diffsol restart at order 1 and re-initialise the root finder.
        let problem = self.solver.problem();
        let h_old = self.solver.state().h;
        let order = self.restart_order;
        let has_quadratures = self.has_quadratures;
        let mut state = self.solver.state_mut();
        let nd = state.y.len();
        *state.t = t_s;
        assign(state.y, &x[..nd]);
        assign(state.dy, &dy[..nd]);
        if has_quadratures {
            assign(state.g, &x[nd..]);
            assign(state.dg, &dy[nd..]);
        }
        // Re-estimate the first step from the new derivative (Hairer–Nørsett–Wanner II.4, as
        // CVODE does on CVodeReInit) and never restart with more than the old step. A kept step
        // can be longer than the whole next phase (a ball's next flight, say): a guard that
        // restarts at exactly zero would then be crossed twice in one step and the event missed.
        state.set_step_size(1.0, &problem.atol, problem.rtol, &problem.eqn, order);
        let h_new = *state.h;
        let h = if h_new.is_finite() && h_new > 0.0 {
            h_new.min(h_old)
        } else {
            h_old
        };
        *state.h = h_max_s.map_or(h, |h_max| h.min(h_max));
        // diffsol keeps its Jacobian across a modified state until its schedule says otherwise,
        // so the first Newton iterations after a reset would use the old mode's couplings (a
        // stuck mass's velocity then drifts through the pressure's residual). A checkpoint
        // evaluates it afresh at the new state, in the new mode (the driver has switched it).
        let _ = self.solver.checkpoint();
        Ok(())
    }

    fn skip_rest_of_step(&mut self) {
        // diffsol's root finder keeps a stale bracket start after a root; any state_mut()
        // restarts it from the end of the step.
        let _ = self.solver.state_mut();
    }

    fn stats(&self) -> BackendStats {
        let backend = self.solver.get_statistics();
        BackendStats {
            n_steps: backend.number_of_steps,
            n_rejected_steps: backend.number_of_error_test_failures,
            n_newton_iters: backend.number_of_nonlinear_solver_iterations,
            n_newton_failures: backend.number_of_nonlinear_solver_fails,
            n_lu_factorizations: backend.number_of_linear_solver_setups,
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
