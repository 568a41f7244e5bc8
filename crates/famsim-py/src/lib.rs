//! `famsim._famsim`: the native half of the Python package `famsim` (the Python half, in
//! `python/famsim/`, shapes what this returns into numpy arrays and result objects).
//!
//! Every function calls [`famsim::api`], so a scenario run, a sweep and a muscle read here are
//! the command line's, bit for bit. Arrays cross the boundary as `bytes` of little-endian
//! `f64` (row-major for tables), which numpy reads without a copy (`numpy.frombuffer`).
//!
//! Errors: bad input raises `ParameterError` (a `ValueError`) with the attributes `field` (the
//! full path, or `None`), `file`, `value` and `allowed` (when a parameter's range was broken),
//! and `message`; a valid input the model cannot run raises `SimulationError` (a
//! `RuntimeError`) with `file`, `message` (which says when and in which block), and for an
//! integration failure `time_s` and `state` (the state at fault, `block.signal`, where one is). A panic
//! inside Rust is caught and raised as `SimulationError` too, never an abort.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use fam_model::{Fam, QuasiStaticActuator, QuasiStaticRegime};
use famsim::api::{self, Format, Source};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use sim_core::EvalError;

create_exception!(
    _famsim,
    ParameterError,
    PyValueError,
    "Bad input: a missing or malformed file, an unknown field, a value out of range. \
     Attributes: field, file, value, allowed, message."
);
create_exception!(
    _famsim,
    SimulationError,
    PyRuntimeError,
    "Valid input the model cannot run (the solver or an evaluation failed), or an internal \
     error. Attributes: file, message."
);

/// How often a long call looks for Ctrl-C \[s\].
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// The Python exception for a famsim error: `ParameterError` for bad input, else
/// `SimulationError`, with the attributes of the module docs.
fn to_py(py: Python<'_>, e: &famsim::Error) -> PyErr {
    let message = e.to_string();
    let err = match e.exit_code() {
        2 => ParameterError::new_err(message.clone()),
        _ => SimulationError::new_err(message.clone()),
    };
    let (value, allowed) = e.refused_value().unzip();
    let (time_s, state) = e.failed_at();
    let instance = err.value(py);
    let set = || -> PyResult<()> {
        instance.setattr("message", &message)?;
        instance.setattr("time_s", time_s)?;
        instance.setattr("state", state)?;
        instance.setattr("file", e.file().display().to_string())?;
        instance.setattr("field", e.field_path())?;
        instance.setattr("value", value)?;
        instance.setattr("allowed", allowed)
    };
    match set() {
        Ok(()) => err,
        Err(e) => e,
    }
}

/// An evaluation error of a muscle method, as `SimulationError`.
fn eval_err(e: &EvalError) -> PyErr {
    SimulationError::new_err(e.to_string())
}

/// `f()`, with a panic caught and raised as `SimulationError`.
fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|panic| Err(panic_err(&*panic)))
}

fn panic_err(panic: &(dyn std::any::Any + Send)) -> PyErr {
    let what = panic
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown".to_owned());
    SimulationError::new_err(format!(
        "internal error (a bug in famsim; please report): {what}"
    ))
}

/// The [`Source`] of the arguments every reader takes: a path, or text with its format and the
/// folder it stands in.
fn with_source<T>(
    path: Option<&str>,
    text: Option<&str>,
    format: &str,
    base_dir: &str,
    f: impl FnOnce(&Source<'_>) -> T,
) -> PyResult<T> {
    let format = match format {
        "toml" => Format::Toml,
        "json" => Format::Json,
        other => {
            return Err(ParameterError::new_err(format!(
                "format = {other:?} is not one of: \"toml\", \"json\""
            )));
        }
    };
    match (path, text) {
        (Some(path), None) => Ok(f(&Source::File(Path::new(path)))),
        (None, Some(text)) => Ok(f(&Source::Text {
            text,
            format,
            base_dir: Path::new(base_dir),
        })),
        _ => Err(ParameterError::new_err(
            "give exactly one of a path and a text",
        )),
    }
}

/// Little-endian bytes of `values`.
fn f64_bytes<'py>(py: Python<'py>, values: impl IntoIterator<Item = f64>) -> Bound<'py, PyBytes> {
    let bytes: Vec<u8> = values.into_iter().flat_map(f64::to_le_bytes).collect();
    PyBytes::new(py, &bytes)
}

/// `bytes` of little-endian `f64` as numbers.
fn f64s(name: &str, bytes: &[u8]) -> PyResult<Vec<f64>> {
    if !bytes.len().is_multiple_of(8) {
        return Err(ParameterError::new_err(format!(
            "{name}: {} bytes is not a whole number of float64 values",
            bytes.len()
        )));
    }
    Ok(bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
        .collect())
}

/// `(name, unit)` of every column.
fn columns<'py>(py: Python<'py>, columns: &[api::Column]) -> PyResult<Bound<'py, PyList>> {
    PyList::new(py, columns.iter().map(|c| (c.name.clone(), c.unit.clone())))
}

/// Runs a scenario (`famsim run` without files). Returns a dict: `kind`, `columns` (name,
/// unit), `data` (row-major bytes), `n_rows`, `main_traces`, `metrics` (name, unit, value or
/// None, reason or None), `ledger` (term, J), `blocks` (block -> its ledger and channels),
/// `outcome`, `summary_json`.
#[pyfunction]
#[pyo3(signature = (path=None, text=None, format="toml", base_dir="."))]
fn run<'py>(
    py: Python<'py>,
    path: Option<&str>,
    text: Option<&str>,
    format: &str,
    base_dir: &str,
) -> PyResult<Bound<'py, PyDict>> {
    guarded(|| {
        let result = with_source(path, text, format, base_dir, |s| {
            py.detach(|| catch_unwind(AssertUnwindSafe(|| api::run(s))))
        })?
        .map_err(|panic| panic_err(&*panic))?
        .map_err(|e| to_py(py, &e))?;
        let out = &result.output;
        let d = PyDict::new(py);
        d.set_item("kind", result.kind)?;
        d.set_item("columns", columns(py, &out.columns)?)?;
        d.set_item("data", f64_bytes(py, out.rows.iter().flatten().copied()))?;
        d.set_item("n_rows", out.rows.len())?;
        d.set_item("main_traces", out.main_traces.clone())?;
        let metrics = out.metrics.iter().map(|(name, unit, value)| {
            let reason = out.undefined.get(name).copied();
            (
                name.clone(),
                unit.clone(),
                reason.is_none().then_some(*value),
                reason,
            )
        });
        d.set_item("metrics", PyList::new(py, metrics)?)?;
        d.set_item("ledger", out.ledger.clone())?;
        d.set_item("outcome", out.outcome.clone())?;
        let blocks = PyDict::new(py);
        for entry in &out.blocks {
            let b = PyDict::new(py);
            b.set_item("input_j", entry.input_j)?;
            b.set_item("output_j", entry.output_j)?;
            b.set_item("dissipated_j", entry.dissipated_j)?;
            b.set_item("event_loss_j", entry.event_loss_j)?;
            b.set_item("stored_change_j", entry.stored_change_j)?;
            let channels = PyDict::new(py);
            for c in &entry.channels {
                channels.set_item(c.name, c.energy_j)?;
            }
            b.set_item("channels_j", channels)?;
            blocks.set_item(&entry.block, b)?;
        }
        d.set_item("blocks", blocks)?;
        d.set_item("summary_json", result.summary_json)?;
        Ok(d)
    })
}

/// Runs a sweep (`famsim sweep` without files) on `threads` threads (default: one per core),
/// without the GIL; Ctrl-C stops it within a point's run. Returns a dict: `columns` (name,
/// unit), `data` (row-major bytes, NaN where a run does not define a metric), `n_rows`.
#[pyfunction]
#[pyo3(signature = (path=None, text=None, format="toml", base_dir=".", threads=None))]
fn sweep<'py>(
    py: Python<'py>,
    path: Option<&str>,
    text: Option<&str>,
    format: &str,
    base_dir: &str,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    guarded(|| {
        let mut pool = rayon::ThreadPoolBuilder::new();
        if let Some(n) = threads {
            if n == 0 {
                return Err(ParameterError::new_err(
                    "threads = 0: give at least 1, or None for one per core",
                ));
            }
            pool = pool.num_threads(n);
        }
        let pool = pool
            .build()
            .map_err(|e| SimulationError::new_err(format!("cannot start threads: {e}")))?;
        let stop = AtomicBool::new(false);
        let keep_going = || !stop.load(Ordering::Relaxed);
        let table = with_source(path, text, format, base_dir, |s| {
            std::thread::scope(|scope| {
                let worker = scope.spawn(|| pool.install(|| api::sweep(s, &keep_going)));
                while !worker.is_finished() {
                    py.detach(|| std::thread::sleep(SIGNAL_POLL));
                    if let Err(interrupt) = py.check_signals() {
                        stop.store(true, Ordering::Relaxed);
                        py.detach(|| {
                            while !worker.is_finished() {
                                std::thread::sleep(SIGNAL_POLL);
                            }
                        });
                        return Err(interrupt);
                    }
                }
                worker
                    .join()
                    .map_err(|panic| panic_err(&*panic))?
                    .map_err(|e| to_py(py, &e))
            })
        })??;
        let d = PyDict::new(py);
        d.set_item("columns", columns(py, &table.columns)?)?;
        d.set_item("data", f64_bytes(py, table.rows.iter().flatten().copied()))?;
        d.set_item("n_rows", table.rows.len())?;
        Ok(d)
    })
}

/// A muscle read from a parameter file (`famsim muscle`'s reader): element-wise methods over
/// flat float64 arrays (bytes); the Python class broadcasts and reshapes.
#[pyclass(module = "famsim._famsim", frozen)]
struct NativeMuscle {
    fam: Fam,
    file: PathBuf,
}

impl NativeMuscle {
    /// `f` at every element, the output as bytes.
    fn map<'py>(
        &self,
        py: Python<'py>,
        inputs: &[Vec<f64>],
        f: impl Fn(&Fam, &[f64]) -> Result<f64, EvalError>,
    ) -> PyResult<Bound<'py, PyBytes>> {
        let n = inputs.first().map_or(0, Vec::len);
        if inputs.iter().any(|v| v.len() != n) {
            return Err(ParameterError::new_err(
                "the arrays differ in length after broadcasting",
            ));
        }
        let mut out = Vec::with_capacity(n);
        let mut at = vec![0.0; inputs.len()];
        for i in 0..n {
            for (slot, input) in at.iter_mut().zip(inputs) {
                *slot = input[i];
            }
            out.push(f(&self.fam, &at).map_err(|e| eval_err(&e))?);
        }
        Ok(f64_bytes(py, out))
    }
}

/// The muscle at constant pressure with the named braid friction: `None` for the force law
/// alone (as `famsim muscle` reports it), `"static"` (`ẋ → 0⁺`) or `"kinetic"`.
fn actuator<'a>(fam: &'a Fam, friction: Option<&str>) -> PyResult<QuasiStaticActuator<'a>> {
    let regime = match friction {
        None => return Ok(QuasiStaticActuator::new(fam.force_law(), None)),
        Some("static") => QuasiStaticRegime::Static,
        Some("kinetic") => QuasiStaticRegime::Kinetic,
        Some(other) => {
            return Err(ParameterError::new_err(format!(
                "friction = {other:?} is not one of: None, \"static\", \"kinetic\""
            )));
        }
    };
    Ok(fam.quasi_static(regime))
}

#[pymethods]
impl NativeMuscle {
    /// Reads a muscle parameter file, or text standing for one.
    #[staticmethod]
    #[pyo3(signature = (path=None, text=None, format="json", base_dir="."))]
    fn load(
        py: Python<'_>,
        path: Option<&str>,
        text: Option<&str>,
        format: &str,
        base_dir: &str,
    ) -> PyResult<NativeMuscle> {
        guarded(|| {
            let (fam, file) = with_source(path, text, format, base_dir, |s| {
                let file = match s {
                    Source::File(p) => p.to_path_buf(),
                    Source::Text { base_dir, .. } => base_dir.to_path_buf(),
                };
                (api::muscle(s), file)
            })?;
            let fam = fam.map_err(|e| to_py(py, &e))?;
            Ok(NativeMuscle { fam, file })
        })
    }

    /// The file it was read from.
    #[getter]
    fn file(&self) -> String {
        self.file.display().to_string()
    }

    /// Threshold pressure \[Pa\]: 0 unless the force law has an elastic bladder.
    fn threshold_pressure_pa(&self) -> f64 {
        self.fam.threshold_pressure_pa()
    }

    /// Strain domain of the geometry `(min, max)` [-].
    fn strain_domain(&self) -> (f64, f64) {
        self.fam.geometry().strain_domain()
    }

    /// The force law's contraction force `F(ε, P)` \[N\] (no friction).
    fn force_n<'py>(
        &self,
        py: Python<'py>,
        strain: &[u8],
        pressure_pa: &[u8],
    ) -> PyResult<Bound<'py, PyBytes>> {
        let inputs = [f64s("strain", strain)?, f64s("pressure_pa", pressure_pa)?];
        self.map(py, &inputs, |fam, x| {
            fam_model::ForceLaw::force_n(fam.force_law(), x[0], x[1])
        })
    }

    /// Net force with quasi-static braid friction `F − F_fric,qs` \[N\].
    fn net_force_n<'py>(
        &self,
        py: Python<'py>,
        strain: &[u8],
        pressure_pa: &[u8],
        friction: Option<&str>,
    ) -> PyResult<Bound<'py, PyBytes>> {
        let qs = actuator(&self.fam, friction)?;
        let inputs = [f64s("strain", strain)?, f64s("pressure_pa", pressure_pa)?];
        self.map(py, &inputs, |_, x| qs.net_force_n(x[0], x[1]))
    }

    /// Volume `V(ε)` \[m³\].
    fn volume_m3<'py>(&self, py: Python<'py>, strain: &[u8]) -> PyResult<Bound<'py, PyBytes>> {
        let inputs = [f64s("strain", strain)?];
        self.map(py, &inputs, |fam, x| {
            Ok(fam.geometry().volume(x[0])?.volume_m3)
        })
    }

    /// Blocked force `F_net(0, P)` \[N\].
    fn blocked_force_n<'py>(
        &self,
        py: Python<'py>,
        pressure_pa: &[u8],
        friction: Option<&str>,
    ) -> PyResult<Bound<'py, PyBytes>> {
        let qs = actuator(&self.fam, friction)?;
        let inputs = [f64s("pressure_pa", pressure_pa)?];
        self.map(py, &inputs, |_, x| qs.blocked_force_n(x[0]))
    }

    /// Free strain: the root of `F_net(ε, P) = 0` [-].
    fn free_strain<'py>(
        &self,
        py: Python<'py>,
        pressure_pa: &[u8],
        friction: Option<&str>,
    ) -> PyResult<Bound<'py, PyBytes>> {
        let qs = actuator(&self.fam, friction)?;
        let inputs = [f64s("pressure_pa", pressure_pa)?];
        self.map(py, &inputs, |_, x| qs.free_strain(x[0]))
    }

    /// Quasi-static actuator efficiency (eq. 34) of a contraction to `ε` at `P` [-].
    fn efficiency<'py>(
        &self,
        py: Python<'py>,
        strain: &[u8],
        pressure_pa: &[u8],
        friction: Option<&str>,
    ) -> PyResult<Bound<'py, PyBytes>> {
        let qs = actuator(&self.fam, friction)?;
        let inputs = [f64s("strain", strain)?, f64s("pressure_pa", pressure_pa)?];
        self.map(py, &inputs, |_, x| qs.efficiency(x[0], x[1]))
    }
}

/// Fits a muscle to measurements (`famsim fit` without files): the files it would write, as
/// `(name, contents)`.
#[pyfunction]
#[pyo3(signature = (data, params, names, contact_surface=None))]
fn fit(
    py: Python<'_>,
    data: &str,
    params: &str,
    names: &str,
    contact_surface: Option<&str>,
) -> PyResult<Vec<(String, String)>> {
    guarded(|| {
        let surface = match contact_surface {
            None => None,
            Some("fibre_crossing") => Some(fam_model::ContactSurface::FibreCrossing),
            Some("lateral") => Some(fam_model::ContactSurface::Lateral),
            Some(other) => {
                return Err(ParameterError::new_err(format!(
                    "contact_surface = {other:?} is not one of: None, \"fibre_crossing\", \"lateral\""
                )));
            }
        };
        py.detach(|| {
            catch_unwind(AssertUnwindSafe(|| {
                api::fit(Path::new(data), Path::new(params), names, surface)
            }))
        })
        .map_err(|panic| panic_err(&*panic))?
        .map_err(|e| to_py(py, &e))
    })
}

/// Optimises a design (`famsim optimize` without files or progress bar), without the GIL:
/// the files it would write, as `(name, contents)`.
#[pyfunction]
fn optimize(py: Python<'_>, spec: &str) -> PyResult<Vec<(String, String)>> {
    guarded(|| {
        py.detach(|| catch_unwind(AssertUnwindSafe(|| api::optimize(Path::new(spec)))))
            .map_err(|panic| panic_err(&*panic))?
            .map_err(|e| to_py(py, &e))
    })
}

/// The scenario kinds: (tag, one line).
#[pyfunction]
fn kinds() -> Vec<(&'static str, &'static str)> {
    api::kinds()
}

/// The block types of system files: (name, one line, equation, example parameters as JSON).
#[pyfunction]
fn blocks() -> Vec<(&'static str, &'static str, &'static str, &'static str)> {
    systems::BLOCK_TYPES
        .iter()
        .map(|b| (b.name, b.about, b.equation, b.example))
        .collect()
}

/// Panics on purpose, with `message`: the tests check that a panic inside Rust reaches
/// Python as `SimulationError`, never as an abort.
#[pyfunction]
fn _panic_for_tests(message: &str) -> PyResult<()> {
    guarded(|| panic!("{message}"))
}

/// The native module.
#[pymodule]
fn _famsim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ParameterError", py.get_type::<ParameterError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    m.add_function(wrap_pyfunction!(optimize, m)?)?;
    m.add_function(wrap_pyfunction!(kinds, m)?)?;
    m.add_function(wrap_pyfunction!(blocks, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_tests, m)?)?;
    m.add_class::<NativeMuscle>()?;
    Ok(())
}
