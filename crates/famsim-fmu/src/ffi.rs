//! The FMI 2.0 C interface, the crate's only unsafe code: the `fmi2*` functions an importer
//! loads from `binaries/linux64/<identifier>.so`, each a thin shell over the safe `Instance`
//! (module `instance`).
//!
//! Every exported function runs its body inside [`std::panic::catch_unwind`]: a panic (a bug)
//! never unwinds into the importer's C frames (undefined behaviour); it becomes `fmi2Fatal`
//! and a logger message. Every error of the model becomes `fmi2Error` and a message through
//! the importer's logger (category `logStatusError`) naming the variable, field or time at
//! fault. Functions of FMI features this FMU does not offer (FMU state, directional
//! derivatives, integer, boolean and string variables, input derivatives) return `fmi2Error`
//! with a message saying so (README, "FMU export").
//!
//! Safety argument, shared by every `unsafe` block below unless it says more:
//! - an `fmi2Component` passed in is the pointer [`fmi2Instantiate`] returned from
//!   `Box::into_raw`, not yet given to [`fmi2FreeInstance`] (the FMI standard requires the
//!   importer to call with a live instance, and from one thread at a time per instance); it is
//!   checked for null and turned into `&mut Component` only for the duration of the call;
//! - array arguments (`vr`, `value`, of length `nvr`) point at `nvr` valid elements, as the
//!   standard requires; a null pointer is accepted only with `nvr == 0`;
//! - strings (`instanceName`, `fmuGUID`, `fmuResourceLocation`) are NUL-terminated, valid for
//!   the call; they are copied before the call returns;
//! - the logger is the importer's function with the standard's signature; it is called with
//!   the format `"%s"` and our message as its one variadic argument, so no `%` in a message is
//!   read as a conversion; every string passed stays alive across the call.
#![allow(unsafe_code)]

use std::ffi::{CStr, CString, c_char, c_int, c_uint, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

use crate::instance::Instance;

/// `fmi2OK`.
const OK: c_int = 0;
/// `fmi2Error`.
const ERROR: c_int = 3;
/// `fmi2Fatal`.
const FATAL: c_int = 4;

/// The importer's logger: `(env, instanceName, status, category, message, ...)`.
type Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    logger: Option<Logger>,
    allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    component_environment: *mut c_void,
}

/// `fmi2EventInfo`.
#[repr(C)]
pub struct EventInfo {
    new_discrete_states_needed: c_int,
    terminate_simulation: c_int,
    nominals_of_continuous_states_changed: c_int,
    values_of_continuous_states_changed: c_int,
    next_event_time_defined: c_int,
    next_event_time: f64,
}

/// An instance as the importer holds it.
struct Component {
    instance: Instance,
    name: CString,
    logger: Option<Logger>,
    environment: *mut c_void,
}

impl Component {
    /// Sends `message` to the importer's logger.
    fn log(&self, status: c_int, message: &str) {
        log_to(self.logger, self.environment, &self.name, status, message);
    }
}

fn log_to(logger: Option<Logger>, env: *mut c_void, name: &CStr, status: c_int, message: &str) {
    let Some(logger) = logger else { return };
    let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
    // SAFETY: the module's argument (the logger and its format "%s").
    unsafe {
        logger(
            env,
            name.as_ptr(),
            status,
            c"logStatusError".as_ptr(),
            c"%s".as_ptr(),
            text.as_ptr(),
        );
    }
}

/// The text of a panic's payload.
fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic".to_owned())
}

/// Runs `body` on the component `c` of the call `call`: `fmi2Error` and a logged message for
/// an `Err`, `fmi2Fatal` for a panic or a null component.
fn with(
    c: *mut c_void,
    call: &str,
    body: impl FnOnce(&mut Component) -> Result<(), String>,
) -> c_int {
    if c.is_null() {
        return FATAL;
    }
    // SAFETY: the module's argument (a live component).
    let component = unsafe { &mut *c.cast::<Component>() };
    let (status, message) = outcome(call, catch_unwind(AssertUnwindSafe(|| body(component))));
    if let Some(message) = message {
        component.log(status, &message);
    }
    status
}

/// The status and the message to log of a call's result, a panic caught as `Err(payload)`.
fn outcome(call: &str, result: std::thread::Result<Result<(), String>>) -> (c_int, Option<String>) {
    match result {
        Ok(Ok(())) => (OK, None),
        Ok(Err(message)) => (ERROR, Some(format!("{call}: {message}"))),
        Err(payload) => (
            FATAL,
            Some(format!("{call}: internal error: {}", panic_text(&*payload))),
        ),
    }
}

/// `nvr` elements at `ptr` (none for `nvr == 0`).
fn slice<'a, T>(ptr: *const T, n: usize) -> Result<&'a [T], String> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err("null array".into());
    }
    // SAFETY: the module's argument (arrays of `nvr` elements).
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

fn slice_mut<'a, T>(ptr: *mut T, n: usize) -> Result<&'a mut [T], String> {
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err("null array".into());
    }
    // SAFETY: the module's argument (arrays of `nvr` elements).
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// A C string argument, copied.
fn string(ptr: *const c_char) -> Option<String> {
    if ptr.is_null() {
        return None;
    }
    // SAFETY: the module's argument (NUL-terminated strings).
    Some(
        unsafe { CStr::from_ptr(ptr) }
            .to_string_lossy()
            .into_owned(),
    )
}

/// The folder of a `file:` resource URI (`file:///a/b`, `file:/a/b`, `file://localhost/a/b`),
/// percent-decoded.
fn resource_dir(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file://localhost")
        .or_else(|| uri.strip_prefix("file://"))
        .or_else(|| uri.strip_prefix("file:"))
        .ok_or_else(|| format!("resource location `{uri}` is not a file: URI"))?;
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut k = 0;
    while k < bytes.len() {
        if bytes[k] == b'%' && k + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[k + 1..k + 3]).unwrap_or("");
            if let Ok(b) = u8::from_str_radix(hex, 16) {
                out.push(b);
                k += 3;
                continue;
            }
        }
        out.push(bytes[k]);
        k += 1;
    }
    Ok(PathBuf::from(String::from_utf8_lossy(&out).into_owned()))
}

/// `fmi2GetTypesPlatform`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2Instantiate`: reads the spec in the resources; null (and a logged message) on failure.
///
/// # Safety
/// The standard's contract: the strings are NUL-terminated or null, `functions` points at a
/// callback table that outlives the instance, or is null.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resource_location: *const c_char,
    functions: *const CallbackFunctions,
    _visible: c_int,
    _logging_on: c_int,
) -> *mut c_void {
    let result = catch_unwind(|| {
        let (logger, environment) = if functions.is_null() {
            (None, std::ptr::null_mut())
        } else {
            // SAFETY: the importer's callback table, valid for the instance's life.
            let f = unsafe { &*functions };
            (f.logger, f.component_environment)
        };
        let name = CString::new(string(instance_name).unwrap_or_default()).unwrap_or_default();
        let made = (|| {
            let guid = string(guid).ok_or("no GUID")?;
            let uri = string(resource_location).ok_or("no resource location")?;
            let dir = resource_dir(&uri)?;
            Instance::new(&dir, &guid, fmu_type == 1)
        })();
        match made {
            Ok(instance) => Box::into_raw(Box::new(Component {
                instance,
                name,
                logger,
                environment,
            }))
            .cast::<c_void>(),
            Err(message) => {
                log_to(
                    logger,
                    environment,
                    &name,
                    ERROR,
                    &format!("fmi2Instantiate: {message}"),
                );
                std::ptr::null_mut()
            }
        }
    });
    result.unwrap_or(std::ptr::null_mut())
}

/// `fmi2FreeInstance`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2FreeInstance(c: *mut c_void) {
    if c.is_null() {
        return;
    }
    // SAFETY: the module's argument; the importer gives the component back once.
    let component = unsafe { Box::from_raw(c.cast::<Component>()) };
    let _ = catch_unwind(AssertUnwindSafe(|| drop(component)));
}

/// `fmi2SetDebugLogging`: errors are always logged; nothing more is.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetDebugLogging(
    c: *mut c_void,
    _on: c_int,
    _n: usize,
    _categories: *const *const c_char,
) -> c_int {
    with(c, "fmi2SetDebugLogging", |_| Ok(()))
}

/// `fmi2SetupExperiment`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetupExperiment(
    c: *mut c_void,
    _tolerance_defined: c_int,
    _tolerance: f64,
    start: f64,
    stop_defined: c_int,
    stop: f64,
) -> c_int {
    with(c, "fmi2SetupExperiment", |comp| {
        comp.instance
            .setup_experiment(start, (stop_defined != 0).then_some(stop))
    })
}

/// `fmi2EnterInitializationMode`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2EnterInitializationMode(c: *mut c_void) -> c_int {
    with(c, "fmi2EnterInitializationMode", |comp| {
        comp.instance.enter_initialization()
    })
}

/// `fmi2ExitInitializationMode`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2ExitInitializationMode(c: *mut c_void) -> c_int {
    with(c, "fmi2ExitInitializationMode", |comp| {
        comp.instance.exit_initialization()
    })
}

/// `fmi2Terminate`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2Terminate(c: *mut c_void) -> c_int {
    with(c, "fmi2Terminate", |comp| {
        comp.instance.terminate();
        Ok(())
    })
}

/// `fmi2Reset`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2Reset(c: *mut c_void) -> c_int {
    with(c, "fmi2Reset", |comp| {
        comp.instance.reset();
        Ok(())
    })
}

/// `fmi2GetReal`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetReal(
    c: *mut c_void,
    vr: *const c_uint,
    nvr: usize,
    value: *mut f64,
) -> c_int {
    with(c, "fmi2GetReal", |comp| {
        let vr = slice(vr, nvr)?;
        let value = slice_mut(value, nvr)?;
        for (v, out) in vr.iter().zip(value.iter_mut()) {
            *out = comp.instance.get(*v)?;
        }
        Ok(())
    })
}

/// `fmi2SetReal`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetReal(
    c: *mut c_void,
    vr: *const c_uint,
    nvr: usize,
    value: *const f64,
) -> c_int {
    with(c, "fmi2SetReal", |comp| {
        let vr = slice(vr, nvr)?;
        let value = slice(value, nvr)?;
        for (v, x) in vr.iter().zip(value) {
            comp.instance.set(*v, *x)?;
        }
        Ok(())
    })
}

/// The answer of every function of a feature this FMU does not offer.
fn unsupported(c: *mut c_void, call: &str, what: &str) -> c_int {
    with(c, call, |_| Err(format!("not supported: {what}")))
}

/// `fmi2GetInteger`: there are no integer variables (none with `nvr == 0`).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetInteger(
    c: *mut c_void,
    _vr: *const c_uint,
    nvr: usize,
    _v: *mut c_int,
) -> c_int {
    none_or(c, "fmi2GetInteger", nvr)
}

/// `fmi2SetInteger`: there are no integer variables.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetInteger(
    c: *mut c_void,
    _vr: *const c_uint,
    nvr: usize,
    _v: *const c_int,
) -> c_int {
    none_or(c, "fmi2SetInteger", nvr)
}

/// `fmi2GetBoolean`: there are no boolean variables.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetBoolean(
    c: *mut c_void,
    _vr: *const c_uint,
    nvr: usize,
    _v: *mut c_int,
) -> c_int {
    none_or(c, "fmi2GetBoolean", nvr)
}

/// `fmi2SetBoolean`: there are no boolean variables.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetBoolean(
    c: *mut c_void,
    _vr: *const c_uint,
    nvr: usize,
    _v: *const c_int,
) -> c_int {
    none_or(c, "fmi2SetBoolean", nvr)
}

/// `fmi2GetString`: there are no string variables.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetString(
    c: *mut c_void,
    _vr: *const c_uint,
    nvr: usize,
    _v: *mut *const c_char,
) -> c_int {
    none_or(c, "fmi2GetString", nvr)
}

/// `fmi2SetString`: there are no string variables.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetString(
    c: *mut c_void,
    _vr: *const c_uint,
    nvr: usize,
    _v: *const *const c_char,
) -> c_int {
    none_or(c, "fmi2SetString", nvr)
}

/// OK for an empty request, else an error: the FMU has real variables only.
fn none_or(c: *mut c_void, call: &str, nvr: usize) -> c_int {
    with(c, call, |_| {
        if nvr == 0 {
            Ok(())
        } else {
            Err("this FMU has real variables only".into())
        }
    })
}

/// `fmi2GetFMUstate`: not supported.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetFMUstate(c: *mut c_void, _s: *mut *mut c_void) -> c_int {
    unsupported(c, "fmi2GetFMUstate", "FMU state")
}

/// `fmi2SetFMUstate`: not supported.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetFMUstate(c: *mut c_void, _s: *mut c_void) -> c_int {
    unsupported(c, "fmi2SetFMUstate", "FMU state")
}

/// `fmi2FreeFMUstate`: not supported.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2FreeFMUstate(c: *mut c_void, _s: *mut *mut c_void) -> c_int {
    unsupported(c, "fmi2FreeFMUstate", "FMU state")
}

/// `fmi2SerializedFMUstateSize`: not supported.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SerializedFMUstateSize(
    c: *mut c_void,
    _s: *mut c_void,
    _n: *mut usize,
) -> c_int {
    unsupported(c, "fmi2SerializedFMUstateSize", "FMU state")
}

/// `fmi2SerializeFMUstate`: not supported.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SerializeFMUstate(
    c: *mut c_void,
    _s: *mut c_void,
    _b: *mut c_char,
    _n: usize,
) -> c_int {
    unsupported(c, "fmi2SerializeFMUstate", "FMU state")
}

/// `fmi2DeSerializeFMUstate`: not supported.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2DeSerializeFMUstate(
    c: *mut c_void,
    _b: *const c_char,
    _n: usize,
    _s: *mut *mut c_void,
) -> c_int {
    unsupported(c, "fmi2DeSerializeFMUstate", "FMU state")
}

/// `fmi2GetDirectionalDerivative`: not supported.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetDirectionalDerivative(
    c: *mut c_void,
    _u: *const c_uint,
    _nu: usize,
    _z: *const c_uint,
    _nz: usize,
    _dz: *const f64,
    _dv: *mut f64,
) -> c_int {
    unsupported(c, "fmi2GetDirectionalDerivative", "directional derivatives")
}

// Co-simulation.

/// `fmi2SetRealInputDerivatives`: not supported (inputs are piecewise constant).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetRealInputDerivatives(
    c: *mut c_void,
    _vr: *const c_uint,
    _nvr: usize,
    _order: *const c_int,
    _v: *const f64,
) -> c_int {
    unsupported(c, "fmi2SetRealInputDerivatives", "input derivatives")
}

/// `fmi2GetRealOutputDerivatives`: not supported.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetRealOutputDerivatives(
    c: *mut c_void,
    _vr: *const c_uint,
    _nvr: usize,
    _order: *const c_int,
    _v: *mut f64,
) -> c_int {
    unsupported(c, "fmi2GetRealOutputDerivatives", "output derivatives")
}

/// `fmi2DoStep`: integrates to `t + h` (synchronously).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2DoStep(c: *mut c_void, t: f64, h: f64, _no_prior: c_int) -> c_int {
    with(c, "fmi2DoStep", |comp| comp.instance.do_step(t, h))
}

/// `fmi2CancelStep`: steps are synchronous, there is nothing to cancel.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2CancelStep(c: *mut c_void) -> c_int {
    unsupported(c, "fmi2CancelStep", "asynchronous steps")
}

/// `fmi2GetStatus`: steps are synchronous, so always done.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetStatus(c: *mut c_void, _kind: c_int, value: *mut c_int) -> c_int {
    with(c, "fmi2GetStatus", |_| {
        let out = slice_mut(value, 1)?;
        out[0] = OK;
        Ok(())
    })
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` (kind 2) is the current time.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetRealStatus(c: *mut c_void, kind: c_int, value: *mut f64) -> c_int {
    with(c, "fmi2GetRealStatus", |comp| {
        if kind != 2 {
            return Err(format!("status kind {kind} has no real value"));
        }
        slice_mut(value, 1)?[0] = comp.instance.time_s();
        Ok(())
    })
}

/// `fmi2GetIntegerStatus`: no integer status.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetIntegerStatus(c: *mut c_void, _kind: c_int, _v: *mut c_int) -> c_int {
    unsupported(c, "fmi2GetIntegerStatus", "integer status")
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated` (kind 3) is false (the FMU never ends a run by
/// itself; a stopped run is an error).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetBooleanStatus(c: *mut c_void, kind: c_int, value: *mut c_int) -> c_int {
    with(c, "fmi2GetBooleanStatus", |_| {
        if kind != 3 {
            return Err(format!("status kind {kind} has no boolean value"));
        }
        slice_mut(value, 1)?[0] = 0;
        Ok(())
    })
}

/// `fmi2GetStringStatus`: no string status.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetStringStatus(
    c: *mut c_void,
    _kind: c_int,
    _v: *mut *const c_char,
) -> c_int {
    unsupported(c, "fmi2GetStringStatus", "string status")
}

// Model exchange (the muscle: no states, no event indicators).

/// `fmi2EnterEventMode`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2EnterEventMode(c: *mut c_void) -> c_int {
    with(c, "fmi2EnterEventMode", |_| Ok(()))
}

/// `fmi2NewDiscreteStates`: there are none; no event is ever pending.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2NewDiscreteStates(c: *mut c_void, info: *mut EventInfo) -> c_int {
    with(c, "fmi2NewDiscreteStates", |_| {
        let info = slice_mut(info, 1)?;
        info[0] = EventInfo {
            new_discrete_states_needed: 0,
            terminate_simulation: 0,
            nominals_of_continuous_states_changed: 0,
            values_of_continuous_states_changed: 0,
            next_event_time_defined: 0,
            next_event_time: 0.0,
        };
        Ok(())
    })
}

/// `fmi2EnterContinuousTimeMode`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2EnterContinuousTimeMode(c: *mut c_void) -> c_int {
    with(c, "fmi2EnterContinuousTimeMode", |_| Ok(()))
}

/// `fmi2CompletedIntegratorStep`: nothing to do, no event, no termination.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2CompletedIntegratorStep(
    c: *mut c_void,
    _no_prior: c_int,
    enter_event_mode: *mut c_int,
    terminate: *mut c_int,
) -> c_int {
    with(c, "fmi2CompletedIntegratorStep", |_| {
        slice_mut(enter_event_mode, 1)?[0] = 0;
        slice_mut(terminate, 1)?[0] = 0;
        Ok(())
    })
}

/// `fmi2SetTime`: the muscle does not depend on time.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetTime(c: *mut c_void, _t: f64) -> c_int {
    with(c, "fmi2SetTime", |_| Ok(()))
}

/// `fmi2SetContinuousStates`: there are none.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetContinuousStates(c: *mut c_void, _x: *const f64, nx: usize) -> c_int {
    none_or(c, "fmi2SetContinuousStates", nx)
}

/// `fmi2GetContinuousStates`: there are none.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetContinuousStates(c: *mut c_void, _x: *mut f64, nx: usize) -> c_int {
    none_or(c, "fmi2GetContinuousStates", nx)
}

/// `fmi2GetDerivatives`: there are none.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetDerivatives(c: *mut c_void, _dx: *mut f64, nx: usize) -> c_int {
    none_or(c, "fmi2GetDerivatives", nx)
}

/// `fmi2GetEventIndicators`: there are none.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetEventIndicators(c: *mut c_void, _z: *mut f64, ni: usize) -> c_int {
    none_or(c, "fmi2GetEventIndicators", ni)
}

/// `fmi2GetNominalsOfContinuousStates`: there are none.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: *mut c_void,
    _x: *mut f64,
    nx: usize,
) -> c_int {
    none_or(c, "fmi2GetNominalsOfContinuousStates", nx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_is_fatal_with_its_message_and_an_error_names_the_call() {
        let panicked = catch_unwind(|| -> Result<(), String> { panic!("index 7 out of range") });
        assert_eq!(
            outcome("fmi2DoStep", panicked),
            (
                FATAL,
                Some("fmi2DoStep: internal error: index 7 out of range".to_owned())
            )
        );
        let failed = Ok(Err("input `contraction` = 2".to_owned()));
        assert_eq!(
            outcome("fmi2SetReal", failed),
            (
                ERROR,
                Some("fmi2SetReal: input `contraction` = 2".to_owned())
            )
        );
        assert_eq!(outcome("fmi2Reset", Ok(Ok(()))), (OK, None));
    }

    #[test]
    fn calls_on_a_null_instance_are_fatal_not_a_crash() {
        let null = std::ptr::null_mut();
        assert_eq!(fmi2DoStep(null, 0.0, 1e-3, 1), FATAL);
        assert_eq!(
            fmi2GetReal(null, std::ptr::null(), 1, std::ptr::null_mut()),
            FATAL
        );
        assert_eq!(fmi2ExitInitializationMode(null), FATAL);
        fmi2FreeInstance(null);
    }

    #[test]
    fn instantiation_without_resources_is_null_not_a_crash() {
        // SAFETY: null or NUL-terminated strings, no callback table.
        let c = unsafe {
            fmi2Instantiate(
                c"x".as_ptr(),
                1,
                c"{guid}".as_ptr(),
                c"file:///nonexistent/resources".as_ptr(),
                std::ptr::null(),
                0,
                0,
            )
        };
        assert!(c.is_null());
    }

    #[test]
    fn resource_uris_become_folders() {
        for uri in [
            "file:///tmp/a%20b/resources",
            "file:/tmp/a%20b/resources",
            "file://localhost/tmp/a%20b/resources",
        ] {
            assert_eq!(
                resource_dir(uri).unwrap(),
                PathBuf::from("/tmp/a b/resources"),
                "{uri}"
            );
        }
        assert!(resource_dir("http://x/resources").is_err());
    }
}
