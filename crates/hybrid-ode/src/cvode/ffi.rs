//! The only unsafe code of the crate: a small safe wrapper over SUNDIALS CVODE (BDF, Newton,
//! dense direct linear solver, optional pure quadratures) through `sundials-sys`. The library
//! linked is CVODES, which is CVODE with quadratures (and sensitivities, unused): the same
//! `CVode*` API and BDF code.
//!
//! [`Session`] owns every SUNDIALS object of one run (context, CVODE memory, vectors, dense
//! matrix, dense linear solver) and frees them on drop. CVODE calls back into safe Rust through
//! [`Callbacks`]; the trampolines turn CVODE's `N_Vector`s into slices of the lengths fixed at
//! construction. A panic in a callback is caught (unwinding through C is undefined behaviour),
//! reported to CVODE as an unrecoverable failure, and resumed once the CVODE call returns.
//!
//! Safety argument, shared by every `unsafe` block below unless it says more:
//! - every pointer passed to SUNDIALS was returned non-null by the matching SUNDIALS
//!   constructor in [`Session::new`] and stays valid until [`Drop`] frees it (nothing frees it
//!   earlier, and `Session` is neither `Clone` nor `Copy`);
//! - CVODE's `user_data` points at the boxed [`UserData`], whose heap address does not move
//!   while the `Session` (which owns the box) lives, and which borrows the callbacks for the
//!   session's lifetime `'c`, so they outlive every call CVODE makes;
//! - CVODE calls the callbacks only from within `CVode` (made from `&mut self` methods), on this
//!   thread, with serial vectors of length `n_states` (quadrature vectors of length
//!   `n_quadratures`, a root array of length `n_guards`) that it owns and does not alias with
//!   one another during the call.
#![allow(unsafe_code)]

use std::any::Any;
use std::cell::RefCell;
use std::ffi::{c_int, c_long, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::ptr;

use sundials_sys as sys;

/// CVODE's return codes used by the safe layer.
pub(crate) use sys::{
    CV_CONV_FAILURE, CV_ERR_FAILURE, CV_LINIT_FAIL, CV_LSETUP_FAIL, CV_LSOLVE_FAIL, CV_ROOT_RETURN,
    CV_SUCCESS, CV_TOO_MUCH_WORK, CV_TSTOP_RETURN,
};

/// The model side, in safe Rust. Return codes follow CVODE: 0 success, a positive value a
/// recoverable failure (CVODE retries with a smaller step), a negative value an unrecoverable one.
pub(crate) trait Callbacks {
    /// `ydot = f(t, y)`.
    fn rhs(&self, t_s: f64, y: &[f64], ydot: &mut [f64]) -> c_int;
    /// The dense Jacobian `∂f/∂y`, column-major (`jac[col * n + row]`).
    fn jacobian_col_major(&self, t_s: f64, y: &[f64], jac: &mut [f64]) -> c_int;
    /// The guard values `g(t, y)`.
    fn guards(&self, t_s: f64, y: &[f64], g: &mut [f64]) -> c_int;
    /// The quadratures' derivatives `q̇ = f_q(t, y)` (only called with quadratures).
    fn quadratures(&self, t_s: f64, y: &[f64], q_dot: &mut [f64]) -> c_int;
}

/// Pure quadratures of a session: initial values and absolute tolerances (the relative one is
/// the states'), both of length `n_quadratures`. They take part in the error test.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Quadratures<'q> {
    pub(crate) q0: &'q [f64],
    pub(crate) atol: &'q [f64],
}

/// A SUNDIALS constructor or setting failed while setting up a session.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct SetupFailure;

/// CVODE's counters since the last (re)initialisation.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Counters {
    pub(crate) n_steps: usize,
    pub(crate) n_error_test_failures: usize,
    pub(crate) n_newton_iters: usize,
    pub(crate) n_newton_failures: usize,
    pub(crate) n_lin_setups: usize,
}

struct UserData<'c, C> {
    callbacks: &'c C,
    n_states: usize,
    n_guards: usize,
    n_quadratures: usize,
    /// A panic caught in a callback, resumed when the CVODE call returns.
    panic: RefCell<Option<Box<dyn Any + Send>>>,
}

impl<C> UserData<'_, C> {
    /// Runs a callback body, turning a panic into CVODE's unrecoverable-failure code.
    fn guarded(&self, body: impl FnOnce() -> c_int) -> c_int {
        match catch_unwind(AssertUnwindSafe(body)) {
            Ok(code) => code,
            Err(payload) => {
                self.panic.borrow_mut().get_or_insert(payload);
                -1
            }
        }
    }
}

/// One CVODE integration (BDF, variable order 1–5, Newton, dense LU).
pub(crate) struct Session<'c, C: Callbacks> {
    ctx: sys::SUNContext,
    mem: *mut c_void,
    /// CVODE's output vector (`yout`), also the initial value at (re)initialisation.
    y: sys::N_Vector,
    atol: sys::N_Vector,
    /// The quadratures (CVODE's `yQ`, also their initial value at re-initialisation) and their
    /// absolute tolerances; null without quadratures.
    quadratures: sys::N_Vector,
    atol_quadratures: sys::N_Vector,
    matrix: sys::SUNMatrix,
    linear_solver: sys::SUNLinearSolver,
    user: Box<UserData<'c, C>>,
}

unsafe extern "C" fn rhs_trampoline<C: Callbacks>(
    t: f64,
    y: sys::N_Vector,
    ydot: sys::N_Vector,
    user_data: *mut c_void,
) -> c_int {
    // SAFETY: see the module doc: `user_data` is our live `UserData<C>`; `y` and `ydot` are
    // distinct serial vectors of length `n_states`.
    unsafe {
        let user = &*(user_data as *const UserData<'_, C>);
        let n = user.n_states;
        let y = std::slice::from_raw_parts(sys::N_VGetArrayPointer(y), n);
        let ydot = std::slice::from_raw_parts_mut(sys::N_VGetArrayPointer(ydot), n);
        user.guarded(|| user.callbacks.rhs(t, y, ydot))
    }
}

#[allow(clippy::too_many_arguments)]
unsafe extern "C" fn jacobian_trampoline<C: Callbacks>(
    t: f64,
    y: sys::N_Vector,
    _fy: sys::N_Vector,
    jac: sys::SUNMatrix,
    user_data: *mut c_void,
    _tmp1: sys::N_Vector,
    _tmp2: sys::N_Vector,
    _tmp3: sys::N_Vector,
) -> c_int {
    // SAFETY: see the module doc; `jac` is the dense `n_states × n_states` matrix we attached,
    // whose data is one column-major array of n² reals, distinct from `y`.
    unsafe {
        let user = &*(user_data as *const UserData<'_, C>);
        let n = user.n_states;
        let y = std::slice::from_raw_parts(sys::N_VGetArrayPointer(y), n);
        let jac = std::slice::from_raw_parts_mut(sys::SUNDenseMatrix_Data(jac), n * n);
        user.guarded(|| user.callbacks.jacobian_col_major(t, y, jac))
    }
}

unsafe extern "C" fn quadratures_trampoline<C: Callbacks>(
    t: f64,
    y: sys::N_Vector,
    q_dot: sys::N_Vector,
    user_data: *mut c_void,
) -> c_int {
    // SAFETY: see the module doc; `q_dot` is a serial vector of length `n_quadratures`,
    // distinct from `y`.
    unsafe {
        let user = &*(user_data as *const UserData<'_, C>);
        let y = std::slice::from_raw_parts(sys::N_VGetArrayPointer(y), user.n_states);
        let q_dot =
            std::slice::from_raw_parts_mut(sys::N_VGetArrayPointer(q_dot), user.n_quadratures);
        user.guarded(|| user.callbacks.quadratures(t, y, q_dot))
    }
}

unsafe extern "C" fn guards_trampoline<C: Callbacks>(
    t: f64,
    y: sys::N_Vector,
    gout: *mut f64,
    user_data: *mut c_void,
) -> c_int {
    // SAFETY: see the module doc; `gout` is CVODE's array of `n_guards` reals (the count given
    // to CVodeRootInit).
    unsafe {
        let user = &*(user_data as *const UserData<'_, C>);
        let y = std::slice::from_raw_parts(sys::N_VGetArrayPointer(y), user.n_states);
        let g = std::slice::from_raw_parts_mut(gout, user.n_guards);
        user.guarded(|| user.callbacks.guards(t, y, g))
    }
}

/// A negative return code of the setup call named `_call` is a [`SetupFailure`].
fn check(_call: &'static str, code: c_int) -> Result<(), SetupFailure> {
    if code < 0 { Err(SetupFailure) } else { Ok(()) }
}

/// A null pointer from the constructor named `_call` is a [`SetupFailure`].
fn non_null<T>(_call: &'static str, pointer: *mut T) -> Result<*mut T, SetupFailure> {
    if pointer.is_null() {
        Err(SetupFailure)
    } else {
        Ok(pointer)
    }
}

impl<'c, C: Callbacks> Session<'c, C> {
    /// CVODE BDF from `(t0_s, y0)` with relative tolerance `rtol` and per-state `atol`, the
    /// dense Jacobian from `callbacks`, `n_guards` root functions (none if 0) and, if given,
    /// pure quadratures in the error test. CVODE's own error messages are silenced: failures
    /// come back as return codes.
    pub(crate) fn new(
        callbacks: &'c C,
        t0_s: f64,
        y0: &[f64],
        rtol: f64,
        atol: &[f64],
        n_guards: usize,
        quadratures: Option<Quadratures<'_>>,
    ) -> Result<Self, SetupFailure> {
        let n_states = y0.len();
        let length = sys::sunindextype::try_from(n_states).map_err(|_| SetupFailure)?;
        let n_roots = c_int::try_from(n_guards).map_err(|_| SetupFailure)?;
        let n_quadratures = quadratures.map_or(0, |q| q.q0.len());
        if quadratures.is_some_and(|q| q.atol.len() != n_quadratures || n_quadratures == 0) {
            return Err(SetupFailure);
        }
        let mut session = Session {
            ctx: ptr::null_mut(),
            mem: ptr::null_mut(),
            y: ptr::null_mut(),
            atol: ptr::null_mut(),
            quadratures: ptr::null_mut(),
            atol_quadratures: ptr::null_mut(),
            matrix: ptr::null_mut(),
            linear_solver: ptr::null_mut(),
            user: Box::new(UserData {
                callbacks,
                n_states,
                n_guards,
                n_quadratures,
                panic: RefCell::new(None),
            }),
        };
        // SAFETY: each object is created before it is used and stored in `session` at once, so
        // `Drop` frees whatever was created if a later step fails; the vectors have `n_states`
        // entries, written through the slices `N_VGetArrayPointer` returns for that length.
        unsafe {
            check(
                "SUNContext_Create",
                sys::SUNContext_Create(sys::comm_no_mpi(), &mut session.ctx),
            )?;
            check(
                "SUNContext_ClearErrHandlers",
                sys::SUNContext_ClearErrHandlers(session.ctx),
            )?;
            session.y = non_null("N_VNew_Serial", sys::N_VNew_Serial(length, session.ctx))?;
            std::slice::from_raw_parts_mut(sys::N_VGetArrayPointer(session.y), n_states)
                .copy_from_slice(y0);
            session.atol = non_null("N_VNew_Serial", sys::N_VNew_Serial(length, session.ctx))?;
            std::slice::from_raw_parts_mut(sys::N_VGetArrayPointer(session.atol), n_states)
                .copy_from_slice(atol);
            session.mem = non_null("CVodeCreate", sys::CVodeCreate(sys::CV_BDF, session.ctx))?;
            check(
                "CVodeInit",
                sys::CVodeInit(session.mem, Some(rhs_trampoline::<C>), t0_s, session.y),
            )?;
            check(
                "CVodeSVtolerances",
                sys::CVodeSVtolerances(session.mem, rtol, session.atol),
            )?;
            let user_data = &*session.user as *const UserData<'c, C> as *mut c_void;
            check(
                "CVodeSetUserData",
                sys::CVodeSetUserData(session.mem, user_data),
            )?;
            session.matrix = non_null(
                "SUNDenseMatrix",
                sys::SUNDenseMatrix(length, length, session.ctx),
            )?;
            session.linear_solver = non_null(
                "SUNLinSol_Dense",
                sys::SUNLinSol_Dense(session.y, session.matrix, session.ctx),
            )?;
            check(
                "CVodeSetLinearSolver",
                sys::CVodeSetLinearSolver(session.mem, session.linear_solver, session.matrix),
            )?;
            check(
                "CVodeSetJacFn",
                sys::CVodeSetJacFn(session.mem, Some(jacobian_trampoline::<C>)),
            )?;
            if n_roots > 0 {
                check(
                    "CVodeRootInit",
                    sys::CVodeRootInit(session.mem, n_roots, Some(guards_trampoline::<C>)),
                )?;
            }
            if let Some(quadratures) = quadratures {
                let length_q =
                    sys::sunindextype::try_from(n_quadratures).map_err(|_| SetupFailure)?;
                session.quadratures =
                    non_null("N_VNew_Serial", sys::N_VNew_Serial(length_q, session.ctx))?;
                std::slice::from_raw_parts_mut(
                    sys::N_VGetArrayPointer(session.quadratures),
                    n_quadratures,
                )
                .copy_from_slice(quadratures.q0);
                session.atol_quadratures =
                    non_null("N_VNew_Serial", sys::N_VNew_Serial(length_q, session.ctx))?;
                std::slice::from_raw_parts_mut(
                    sys::N_VGetArrayPointer(session.atol_quadratures),
                    n_quadratures,
                )
                .copy_from_slice(quadratures.atol);
                check(
                    "CVodeQuadInit",
                    sys::CVodeQuadInit(
                        session.mem,
                        Some(quadratures_trampoline::<C>),
                        session.quadratures,
                    ),
                )?;
                check(
                    "CVodeQuadSVtolerances",
                    sys::CVodeQuadSVtolerances(session.mem, rtol, session.atol_quadratures),
                )?;
                check(
                    "CVodeSetQuadErrCon",
                    sys::CVodeSetQuadErrCon(session.mem, 1),
                )?;
            }
        }
        Ok(session)
    }

    fn resume_panic(&self) {
        if let Some(payload) = self.user.panic.borrow_mut().take() {
            resume_unwind(payload);
        }
    }

    /// One internal step towards `tout_s` (`CV_ONE_STEP`): the return code and the time
    /// reached (a root, the end of the step, or the stop time). The state there is
    /// [`Session::output`].
    pub(crate) fn one_step(&mut self, tout_s: f64) -> (c_int, f64) {
        let mut t_ret = f64::NAN;
        // SAFETY: see the module doc; `t_ret` is a live local.
        let code = unsafe { sys::CVode(self.mem, tout_s, self.y, &mut t_ret, sys::CV_ONE_STEP) };
        self.resume_panic();
        (code, t_ret)
    }

    /// The `k`-th derivative of the interpolating polynomial of the last step at `t_s` into
    /// `out` (`k = 0`: the state). Valid within the last step.
    pub(crate) fn dky(&self, t_s: f64, k: c_int, out: &mut [f64]) -> c_int {
        self.with_view(out, self.user.n_states, |view| {
            // SAFETY: see the module doc; `view` is a live vector of the states' length.
            unsafe { sys::CVodeGetDky(self.mem, t_s, k, view) }
        })
    }

    /// As [`Session::dky`], for the quadratures (`out` of length `n_quadratures`).
    pub(crate) fn quadrature_dky(&self, t_s: f64, k: c_int, out: &mut [f64]) -> c_int {
        if self.quadratures.is_null() {
            return -1;
        }
        self.with_view(out, self.user.n_quadratures, |view| {
            // SAFETY: see the module doc; `view` is a live vector of the quadratures' length.
            unsafe { sys::CVodeGetQuadDky(self.mem, t_s, k, view) }
        })
    }

    /// Runs `call` on a serial vector that views `out`, which must have `n` entries.
    fn with_view(
        &self,
        out: &mut [f64],
        n: usize,
        call: impl FnOnce(sys::N_Vector) -> c_int,
    ) -> c_int {
        if out.len() != n {
            return -1;
        }
        // SAFETY: see the module doc; the wrapping vector borrows `out` (length n, checked) only
        // for this call and is destroyed before returning (N_VMake_Serial vectors do not own
        // their data, so N_VDestroy leaves `out` alone).
        unsafe {
            let length = n as sys::sunindextype;
            let view = sys::N_VMake_Serial(length, out.as_mut_ptr(), self.ctx);
            if view.is_null() {
                return -1;
            }
            let code = call(view);
            sys::N_VDestroy(view);
            code
        }
    }

    /// The end of the last internal step, `tn` \[s\].
    pub(crate) fn current_time(&self) -> f64 {
        let mut t = f64::NAN;
        // SAFETY: see the module doc; `t` is a live local.
        unsafe { sys::CVodeGetCurrentTime(self.mem, &mut t) };
        t
    }

    /// The step size CVODE will try next \[s\].
    pub(crate) fn current_step(&self) -> f64 {
        let mut h = f64::NAN;
        // SAFETY: see the module doc; `h` is a live local.
        unsafe { sys::CVodeGetCurrentStep(self.mem, &mut h) };
        h
    }

    /// `CVodeSetStopTime`.
    pub(crate) fn set_stop_time(&mut self, t_s: f64) -> c_int {
        // SAFETY: see the module doc.
        unsafe { sys::CVodeSetStopTime(self.mem, t_s) }
    }

    /// `CVodeSetInitStep` (0 lets CVODE estimate the first step).
    pub(crate) fn set_init_step(&mut self, h_s: f64) -> c_int {
        // SAFETY: see the module doc.
        unsafe { sys::CVodeSetInitStep(self.mem, h_s) }
    }

    /// `CVodeSetMinStep`.
    pub(crate) fn set_min_step(&mut self, h_s: f64) -> c_int {
        // SAFETY: see the module doc.
        unsafe { sys::CVodeSetMinStep(self.mem, h_s) }
    }

    /// `CVodeSetMaxStep` (0 removes the limit).
    pub(crate) fn set_max_step(&mut self, h_s: f64) -> c_int {
        // SAFETY: see the module doc.
        unsafe { sys::CVodeSetMaxStep(self.mem, h_s) }
    }

    /// `CVodeReInit` at `(t_s, y)` (and `CVodeQuadReInit` at `q`, the quadratures, empty
    /// without them): order 1, history and counters reset, roots re-armed.
    pub(crate) fn reinit(&mut self, t_s: f64, y: &[f64], q: &[f64]) -> c_int {
        let (n, n_q) = (self.user.n_states, self.user.n_quadratures);
        if y.len() != n || q.len() != n_q {
            return -1;
        }
        // SAFETY: see the module doc; `self.y` has `n` entries and `self.quadratures` (if not
        // null) `n_q` (both checked against the inputs).
        unsafe {
            std::slice::from_raw_parts_mut(sys::N_VGetArrayPointer(self.y), n).copy_from_slice(y);
            let code = sys::CVodeReInit(self.mem, t_s, self.y);
            if code != CV_SUCCESS || n_q == 0 {
                return code;
            }
            std::slice::from_raw_parts_mut(sys::N_VGetArrayPointer(self.quadratures), n_q)
                .copy_from_slice(q);
            sys::CVodeQuadReInit(self.mem, self.quadratures)
        }
    }

    /// Which guards have a root at the last `CV_ROOT_RETURN` (nonzero entries; the sign is the
    /// direction), into `out` of length `n_guards`.
    pub(crate) fn root_info(&self, out: &mut [c_int]) -> c_int {
        if out.len() != self.user.n_guards {
            return -1;
        }
        // SAFETY: see the module doc; `out` has `n_guards` entries (checked).
        unsafe { sys::CVodeGetRootInfo(self.mem, out.as_mut_ptr()) }
    }

    /// CVODE's counters since the last (re)initialisation.
    pub(crate) fn counters(&self) -> Counters {
        let get = |getter: unsafe extern "C" fn(*mut c_void, *mut c_long) -> c_int| {
            let mut value: c_long = 0;
            // SAFETY: see the module doc; `value` is a live local.
            unsafe { getter(self.mem, &mut value) };
            usize::try_from(value).unwrap_or(0)
        };
        Counters {
            n_steps: get(sys::CVodeGetNumSteps),
            n_error_test_failures: get(sys::CVodeGetNumErrTestFails),
            n_newton_iters: get(sys::CVodeGetNumNonlinSolvIters),
            n_newton_failures: get(sys::CVodeGetNumNonlinSolvConvFails),
            n_lin_setups: get(sys::CVodeGetNumLinSolvSetups),
        }
    }
}

impl<C: Callbacks> Drop for Session<'_, C> {
    fn drop(&mut self) {
        // SAFETY: see the module doc; each object is freed once, in the reverse order of
        // creation, and only if it was created (null pointers are skipped).
        unsafe {
            if !self.mem.is_null() {
                sys::CVodeFree(&mut self.mem);
            }
            if !self.linear_solver.is_null() {
                sys::SUNLinSolFree(self.linear_solver);
            }
            if !self.matrix.is_null() {
                sys::SUNMatDestroy(self.matrix);
            }
            if !self.atol.is_null() {
                sys::N_VDestroy(self.atol);
            }
            if !self.atol_quadratures.is_null() {
                sys::N_VDestroy(self.atol_quadratures);
            }
            if !self.quadratures.is_null() {
                sys::N_VDestroy(self.quadratures);
            }
            if !self.y.is_null() {
                sys::N_VDestroy(self.y);
            }
            if !self.ctx.is_null() {
                sys::SUNContext_Free(&mut self.ctx);
            }
        }
    }
}
