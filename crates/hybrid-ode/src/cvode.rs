//! The CVODE backend (feature `cvode`): SUNDIALS CVODE's BDF (variable order 1–5, Newton with
//! the dense direct linear solver) as a [`Stepper`] for the same event layer as diffsol.
//!
//! CVODE reports every sign change of a guard (no `CVodeSetRootDirection`): the direction
//! filter, resets, re-detection and Zeno rules are the event layer's, exactly as for diffsol.
//! A restart after an event is `CVodeReInit` (order 1, first step estimated by CVODE as on any
//! start, capped by the step in use before the event through a one-step `CVodeSetMaxStep`).
//! After an ignored root, the root returns and the end-of-step return that CVODE still holds
//! for that step are skipped, so the BDF history is kept. The Jacobian is always the dense one
//! [`Shared`] computes (analytic, or the same finite difference as diffsol's), column-major.
//! Counters are summed over re-initialisations; right-hand-side and Jacobian evaluations are
//! counted in [`Shared`], as for diffsol. Quadratures ([`HybridSystem::n_quadratures`]) are
//! CVODES's pure quadratures (`CVodeQuadInit`, in the error test with our tolerances), so the
//! Newton system and the dense LU are the dynamic states only, as in the diffsol backend.

mod ffi;

use std::ffi::c_int;

use crate::config::IntegratorConfig;
use crate::driver::{Backend, BackendStats, Driver, Shared, StepEnd, Stepper, integrate_with};
use crate::error::{BackendFailure, IntegrationError};
use crate::system::HybridSystem;
use crate::trajectory::Trajectory;
use crate::{InitialState, Integrator};

use ffi::{Callbacks, Counters, Quadratures, Session};

/// SUNDIALS CVODE (vendored 7.1 through `sundials-sys`, linked as CVODES for its quadratures):
/// BDF orders 1–5, Newton, dense LU, the analytic Jacobian when the system provides one, pure
/// quadratures for [`HybridSystem::n_quadratures`]. It ignores
/// [`IntegratorConfig::method`](crate::IntegratorConfig): it is always CVODE's BDF.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Cvode;

impl Integrator for Cvode {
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

/// CVODE's callbacks served by the event layer's shared state.
struct SharedCallbacks<'d, 's>(&'d Shared<'s>);

impl SharedCallbacks<'_, '_> {
    /// CVODE's code for a failed evaluation: unrecoverable if the recorded error is fatal,
    /// otherwise recoverable (retry with a smaller step).
    fn failure_code(&self) -> c_int {
        if self.0.has_fatal_pending() { -1 } else { 1 }
    }
}

impl Callbacks for SharedCallbacks<'_, '_> {
    fn rhs(&self, t_s: f64, y: &[f64], ydot: &mut [f64]) -> c_int {
        if self.0.eval_dynamic(t_s, y, ydot) {
            0
        } else {
            self.failure_code()
        }
    }

    fn jacobian_col_major(&self, t_s: f64, y: &[f64], jac: &mut [f64]) -> c_int {
        if self.0.dense_jacobian_col_major(t_s, y, jac) {
            0
        } else {
            self.failure_code()
        }
    }

    fn guards(&self, t_s: f64, y: &[f64], g: &mut [f64]) -> c_int {
        if self.0.eval_guards_dynamic(t_s, y, g) {
            0
        } else {
            -1
        }
    }

    fn quadratures(&self, t_s: f64, y: &[f64], q_dot: &mut [f64]) -> c_int {
        if self.0.eval_quadratures(t_s, y, q_dot) {
            0
        } else {
            self.failure_code()
        }
    }
}

impl Backend for Cvode {
    fn run(&self, driver: &Driver<'_, '_>) -> Result<Trajectory, IntegrationError> {
        let callbacks = SharedCallbacks(driver.shared);
        let config = driver.config;
        let start = driver.start;
        let setup = |_: ffi::SetupFailure| IntegrationError::Backend {
            t_s: start.t_s,
            failure: BackendFailure::Setup,
            state: start.x.clone(),
        };
        let nd = driver.shared.n_dynamic;
        let quadratures = (nd < start.x.len()).then(|| Quadratures {
            q0: &start.x[nd..],
            atol: &config.atol[nd..],
        });
        let mut session = Session::new(
            &callbacks,
            start.t_s,
            &start.x[..nd],
            config.rtol,
            &config.atol[..nd],
            driver.shared.n_guards,
            quadratures,
        )
        .map_err(setup)?;
        let mut initial_step = false;
        if let Some(h) = config.initial_step_s {
            session.set_init_step(h);
            initial_step = true;
        }
        session.set_min_step(config.min_step_s);
        let mut stepper = CvodeStepper {
            session,
            shared: driver.shared,
            t_end_s: driver.t_end_s,
            min_step_s: config.min_step_s,
            max_steps: config.max_steps,
            t_s: start.t_s,
            y: start.x.clone(),
            n_dynamic: nd,
            skip_until: None,
            roots: vec![0; driver.shared.n_guards],
            before_restarts: Counters::default(),
            step_capped: false,
            initial_step,
        };
        driver.drive(&mut stepper)
    }
}

/// A CVODE session as a [`Stepper`].
struct CvodeStepper<'c, 'd, 's> {
    session: Session<'c, SharedCallbacks<'d, 's>>,
    shared: &'d Shared<'s>,
    t_end_s: f64,
    min_step_s: f64,
    max_steps: usize,
    /// The end of the last step \[s\] and the full state there (quadratures last).
    t_s: f64,
    y: Vec<f64>,
    /// The states CVODE's Newton iteration solves for (the first ones of `y`).
    n_dynamic: usize,
    /// After an ignored root: the end of that step; CVODE's returns up to it are skipped.
    skip_until: Option<f64>,
    roots: Vec<c_int>,
    /// Counters of the runs before the last `CVodeReInit` (which zeroes CVODE's).
    before_restarts: Counters,
    /// A restart capped the first step with `CVodeSetMaxStep`; lifted after that step.
    step_capped: bool,
    /// The user's initial step is set; it applies to the first step only.
    initial_step: bool,
}

impl CvodeStepper<'_, '_, '_> {
    /// The full state at `t_s` within the last step into `out`: CVODE's interpolant for the
    /// dynamic states, its quadrature interpolant for the rest. Returns success.
    fn dense_output(&self, t_s: f64, out: &mut [f64]) -> bool {
        let (y, q) = out.split_at_mut(self.n_dynamic);
        self.session.dky(t_s, 0, y) == ffi::CV_SUCCESS
            && (q.is_empty() || self.session.quadrature_dky(t_s, 0, q) == ffi::CV_SUCCESS)
    }

    fn state_error(&self, failure: BackendFailure) -> IntegrationError {
        IntegrationError::Backend {
            t_s: self.t_s,
            failure,
            state: self.y.clone(),
        }
    }

    fn total(&self) -> Counters {
        let now = self.session.counters();
        let before = self.before_restarts;
        Counters {
            n_steps: before.n_steps + now.n_steps,
            n_error_test_failures: before.n_error_test_failures + now.n_error_test_failures,
            n_newton_iters: before.n_newton_iters + now.n_newton_iters,
            n_newton_failures: before.n_newton_failures + now.n_newton_failures,
            n_lin_setups: before.n_lin_setups + now.n_lin_setups,
        }
    }

    /// Records the end of a new step: time, state, one-step settings lifted, step budget.
    fn after_step(&mut self) -> Result<(), IntegrationError> {
        self.skip_until = None;
        self.t_s = self.session.current_time();
        let mut y = std::mem::take(&mut self.y);
        let ok = self.dense_output(self.t_s, &mut y);
        self.y = y;
        if !ok {
            return Err(self.state_error(BackendFailure::Interpolation));
        }
        if self.step_capped {
            self.session.set_max_step(0.0);
            self.step_capped = false;
        }
        if self.initial_step {
            self.session.set_init_step(0.0);
            self.initial_step = false;
        }
        if self.total().n_steps > self.max_steps {
            return Err(IntegrationError::StepBudgetExhausted {
                t_s: self.t_s,
                max_steps: self.max_steps,
                state: self.y.clone(),
            });
        }
        Ok(())
    }

    /// Maps a failed `CVode` return onto our errors (the driver prefers a recorded model error).
    fn step_error(&mut self, code: c_int) -> IntegrationError {
        // CVODE leaves tn and the history at the last good step.
        self.t_s = self.session.current_time();
        let mut state = self.y.clone();
        if self.dense_output(self.t_s, &mut state) {
            self.y.copy_from_slice(&state);
        }
        let t_s = self.t_s;
        match code {
            ffi::CV_ERR_FAILURE => {
                let h_s = self.session.current_step();
                if h_s.abs() <= self.min_step_s * (1.0 + 1e-12) {
                    IntegrationError::StepSizeTooSmall { t_s, h_s, state }
                } else {
                    // CVODE's default maxnef.
                    IntegrationError::ErrorTestFailures {
                        t_s,
                        n_failures: 7,
                        state,
                    }
                }
            }
            // CVODE's default maxncf.
            ffi::CV_CONV_FAILURE => IntegrationError::ConvergenceFailure {
                t_s,
                n_failures: 10,
                state,
            },
            ffi::CV_TOO_MUCH_WORK => IntegrationError::StepBudgetExhausted {
                t_s,
                max_steps: self.max_steps,
                state,
            },
            ffi::CV_LINIT_FAIL | ffi::CV_LSETUP_FAIL | ffi::CV_LSOLVE_FAIL => {
                self.state_error(BackendFailure::LinearSolver)
            }
            _ => self.state_error(BackendFailure::Unclassified),
        }
    }
}

impl Stepper for CvodeStepper<'_, '_, '_> {
    fn t(&self) -> f64 {
        self.t_s
    }

    fn y(&self) -> Vec<f64> {
        self.y.clone()
    }

    fn initial_derivative(&mut self) -> Vec<f64> {
        let mut dy = vec![0.0; self.y.len()];
        // A failure is recorded in `shared`, and the driver reports it.
        self.shared.eval_rhs(self.t_s, &self.y, &mut dy, true);
        dy
    }

    fn step(&mut self) -> Result<StepEnd, IntegrationError> {
        loop {
            let (code, t_ret) = self.session.one_step(self.t_end_s);
            let skipped = self.skip_until.is_some_and(|t_skip| t_ret <= t_skip);
            match code {
                ffi::CV_SUCCESS | ffi::CV_ROOT_RETURN if skipped => continue,
                ffi::CV_SUCCESS => {
                    self.after_step()?;
                    return Ok(StepEnd::Internal);
                }
                ffi::CV_TSTOP_RETURN => {
                    self.after_step()?;
                    // CVODE sets tn to tstop exactly when it reaches it.
                    self.t_s = t_ret;
                    return Ok(StepEnd::StopReached);
                }
                ffi::CV_ROOT_RETURN => {
                    self.after_step()?;
                    if self.session.root_info(&mut self.roots) != ffi::CV_SUCCESS {
                        return Err(self.state_error(BackendFailure::Unclassified));
                    }
                    let guard = self.roots.iter().position(|&r| r != 0).unwrap_or(0);
                    return Ok(StepEnd::Root { t_s: t_ret, guard });
                }
                code => return Err(self.step_error(code)),
            }
        }
    }

    fn interpolate(&self, t_s: f64) -> Result<Vec<f64>, IntegrationError> {
        let mut out = vec![0.0; self.y.len()];
        if self.dense_output(t_s, &mut out) {
            Ok(out)
        } else {
            Err(self.state_error(BackendFailure::Interpolation))
        }
    }

    fn set_stop_time(&mut self, t_s: f64) -> Result<(), IntegrationError> {
        if self.session.set_stop_time(t_s) == ffi::CV_SUCCESS {
            Ok(())
        } else {
            Err(self.state_error(BackendFailure::Setup))
        }
    }

    fn rewind(&mut self, _t_s: f64) -> Result<(), IntegrationError> {
        // CVodeReInit restarts at any time; nothing to move.
        Ok(())
    }

    fn restart(
        &mut self,
        t_s: f64,
        x: &[f64],
        _dy: &[f64],
        h_max_s: Option<f64>,
    ) -> Result<(), IntegrationError> {
        // CVodeReInit zeroes the step count, so CVODE's linear solver evaluates the Jacobian
        // afresh (in the new mode) at the first step.
        let h_old = self.session.current_step().abs();
        let h_old = h_max_s.map_or(h_old, |h_max| h_old.min(h_max));
        self.before_restarts = self.total();
        let (y, q) = x.split_at(self.n_dynamic);
        if self.session.reinit(t_s, y, q) != ffi::CV_SUCCESS {
            return Err(self.state_error(BackendFailure::Setup));
        }
        self.t_s = t_s;
        self.y.copy_from_slice(x);
        self.skip_until = None;
        // Never restart with more than the old step (see the diffsol backend): a guard that
        // restarts at zero could otherwise be crossed twice within the first step.
        if h_old.is_finite() && h_old > 0.0 {
            self.session.set_max_step(h_old);
            self.step_capped = true;
        }
        Ok(())
    }

    fn skip_rest_of_step(&mut self) {
        self.skip_until = Some(self.t_s);
    }

    fn stats(&self) -> BackendStats {
        let total = self.total();
        BackendStats {
            n_steps: total.n_steps,
            n_rejected_steps: total.n_error_test_failures,
            n_newton_iters: total.n_newton_iters,
            n_newton_failures: total.n_newton_failures,
            n_lu_factorizations: total.n_lin_setups,
        }
    }
}
