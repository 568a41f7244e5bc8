"""famsim: fluidic artificial muscles, their electrohydraulic supply and the robots they drive.

Run a scenario, sweep a parameter grid or evaluate a muscle from Python, with numpy arrays
instead of files. Every call goes through the same Rust code as the ``famsim`` command line,
so the numbers are the command line's, bit for bit.

>>> import famsim
>>> run = famsim.run("data/scenarios/supply_continuous.toml")   # doctest: +SKIP
>>> run["accumulator_gauge_pressure"][-1], run.units["accumulator_gauge_pressure"]  # doctest: +SKIP
>>> run.metrics["efficiency"], run.ledger["electrical_input"]  # doctest: +SKIP

Inputs (``scenario``, ``spec``, muscle ``params``) are a path (``str`` or ``os.PathLike``), a
TOML or JSON text, or a ``dict`` (the parsed file). Includes, and a sweep's ``scenario``, are
resolved relative to the file, or to ``base_dir`` for a text or a dict.

Units are SI throughout (pressures in Pa, strains as fractions). Errors:
:class:`ParameterError` (a ``ValueError``) for bad input, naming the field's full path, the
file that holds it, the value and the allowed range; :class:`SimulationError` (a
``RuntimeError``) for valid input the model cannot run, with ``time_s`` and ``state`` where
the integrator stopped.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np

from . import _famsim
from ._famsim import ParameterError, SimulationError

__version__ = "0.1.0"
__all__ = [
    "ParameterError",
    "SimulationError",
    "RunResult",
    "SweepTable",
    "Muscle",
    "FitResult",
    "OptimizeResult",
    "run",
    "sweep",
    "fit",
    "optimize",
    "kinds",
    "blocks",
]

Input = Union[str, "os.PathLike[str]", Mapping[str, Any]]
ArrayLike = Union[float, "np.typing.ArrayLike"]


def _source(value: Input, base_dir: Optional[Union[str, "os.PathLike[str]"]], default_format: str) -> Dict[str, Any]:
    """The native reader's arguments for a path, a text or a dict."""
    base = os.fspath(base_dir) if base_dir is not None else os.getcwd()
    if isinstance(value, Mapping):
        try:
            text = json.dumps(value, allow_nan=False)
        except (TypeError, ValueError) as e:
            raise ParameterError(f"the dictionary cannot be written as JSON: {e}") from None
        return {"text": text, "format": "json", "base_dir": base}
    if isinstance(value, os.PathLike):
        return {"path": os.fspath(value)}
    if not isinstance(value, str):
        raise ParameterError(
            f"expected a path, a TOML or JSON text or a dict, not {type(value).__name__}"
        )
    looks_like_text = "\n" in value or "=" in value or value.lstrip().startswith("{")
    if not looks_like_text:
        return {"path": value}
    fmt = "json" if value.lstrip().startswith("{") else "toml"
    return {"text": value, "format": fmt, "base_dir": base}


def _table(columns: List[Tuple[str, str]], data: bytes, n_rows: int) -> np.ndarray:
    return np.frombuffer(data, dtype="<f8").reshape(n_rows, len(columns))


class RunResult:
    """One scenario run: the trajectory as numpy arrays by column, with units, the metrics,
    the energy ledger and the outcome.

    ``result["time"]`` is a column; ``result.columns`` lists them in order; ``result.units``
    maps each to its unit. ``metrics`` maps a name to its value, or to ``None`` where the run
    does not define it (``undefined`` says why). ``ledger`` maps each term of the energy
    balance to joules; ``blocks`` maps each block to its own ledger (``input_j``,
    ``output_j``, ``dissipated_j``, ``event_loss_j``, ``stored_change_j``) and its power
    channels (``channels_j``: loss or meter name -> J). ``summary`` is what ``famsim run``
    writes as ``summary.json``.
    """

    def __init__(self, native: Dict[str, Any]) -> None:
        cols = native["columns"]
        self._array = _table(cols, native["data"], native["n_rows"])
        self.kind: str = native["kind"]
        self.outcome: str = native["outcome"]
        self.columns: List[str] = [name for name, _ in cols]
        self.units: Dict[str, str] = {name: unit for name, unit in cols}
        self.main_traces: List[str] = [self.columns[i] for i in native["main_traces"]]
        self.metrics: Dict[str, Optional[float]] = {m[0]: m[2] for m in native["metrics"]}
        self.metric_units: Dict[str, str] = {m[0]: m[1] for m in native["metrics"]}
        self.undefined: Dict[str, str] = {m[0]: m[3] for m in native["metrics"] if m[3] is not None}
        self.ledger: Dict[str, float] = dict(native["ledger"])
        self.blocks: Dict[str, Dict[str, Any]] = native["blocks"]
        self.summary: Dict[str, Any] = json.loads(native["summary_json"])

    def __getitem__(self, column: str) -> np.ndarray:
        try:
            return self._array[:, self.columns.index(column)]
        except ValueError:
            raise KeyError(f"no column {column!r}; columns: {', '.join(self.columns)}") from None

    def __repr__(self) -> str:
        return f"RunResult(kind={self.kind!r}, outcome={self.outcome!r}, {len(self._array)} samples, columns={self.columns})"

    @property
    def array(self) -> np.ndarray:
        """The trajectory as one read-only (samples x columns) array."""
        return self._array

    def to_pandas(self) -> Any:
        """The trajectory as a pandas DataFrame (columns named ``name[unit]``); needs pandas."""
        return _to_pandas(self._array, [f"{c}[{self.units[c]}]" for c in self.columns])


class SweepTable:
    """A sweep's table: ``point``, one column per grid path, then each metric of the kind,
    one row per grid point in point order (NaN where a run does not define a metric), as
    ``famsim sweep`` writes ``sweep.csv``."""

    def __init__(self, native: Dict[str, Any]) -> None:
        cols = native["columns"]
        self._array = _table(cols, native["data"], native["n_rows"])
        self.columns: List[str] = [name for name, _ in cols]
        self.units: Dict[str, str] = {name: unit for name, unit in cols}

    def __getitem__(self, column: str) -> np.ndarray:
        try:
            return self._array[:, self.columns.index(column)]
        except ValueError:
            raise KeyError(f"no column {column!r}; columns: {', '.join(self.columns)}") from None

    def __len__(self) -> int:
        return len(self._array)

    def __repr__(self) -> str:
        return f"SweepTable({len(self)} points, columns={self.columns})"

    @property
    def array(self) -> np.ndarray:
        """The table as one read-only (points x columns) array."""
        return self._array

    def headers(self) -> List[str]:
        """The column headers of ``sweep.csv`` (``name[unit]``, a grid path bare)."""
        return [f"{c}[{self.units[c]}]" if self.units[c] else c for c in self.columns]

    def to_pandas(self) -> Any:
        """The table as a pandas DataFrame (columns as in ``sweep.csv``); needs pandas."""
        return _to_pandas(self._array, self.headers())


def _to_pandas(array: np.ndarray, headers: List[str]) -> Any:
    try:
        import pandas as pd
    except ImportError:
        raise ImportError("to_pandas() needs pandas: pip install pandas") from None
    return pd.DataFrame(np.array(array), columns=headers)


def run(scenario: Input, *, base_dir: Optional[Union[str, "os.PathLike[str]"]] = None) -> RunResult:
    """Run a scenario, as ``famsim run`` does, and return its result.

    ``scenario`` is a scenario file's path, its TOML or JSON text, or a dict of it (``kind``,
    the kind's parameters, ``[run]``); see ``famsim kinds`` and the examples in
    ``data/scenarios/``. ``base_dir`` resolves includes of a text or a dict (default: the
    current folder).

    Raises :class:`ParameterError` for bad input and :class:`SimulationError` if the model
    cannot run it. The GIL is released while the model runs.
    """
    return RunResult(_famsim.run(**_source(scenario, base_dir, "toml")))


def sweep(
    spec: Input,
    *,
    threads: Optional[int] = None,
    base_dir: Optional[Union[str, "os.PathLike[str]"]] = None,
) -> SweepTable:
    """Run a sweep spec, as ``famsim sweep`` does (the Cartesian product of its ``grid``
    axes over its ``scenario``), in parallel on ``threads`` threads (default: one per core)
    without the GIL, and return its table. Ctrl-C stops it (after the runs in flight).

    ``spec`` is a sweep file's path, its text, or a dict (``{"scenario": "file.toml",
    "grid": [{"path": ..., "values": [...]}, ...]}``, the scenario relative to ``base_dir``).
    """
    return SweepTable(_famsim.sweep(threads=threads, **_source(spec, base_dir, "toml")))


def _flat(*arrays: ArrayLike) -> Tuple[Tuple[int, ...], List[bytes]]:
    """Broadcast ``arrays`` like numpy and return the shape and each as float64 bytes."""
    broadcast = np.broadcast_arrays(*[np.asarray(a, dtype=np.float64) for a in arrays])
    shape = broadcast[0].shape
    return shape, [np.ascontiguousarray(b, dtype="<f8").tobytes() for b in broadcast]


def _shaped(data: bytes, shape: Tuple[int, ...]) -> Union[float, np.ndarray]:
    out = np.frombuffer(data, dtype="<f8").reshape(shape)
    return float(out) if out.ndim == 0 else out


class Muscle:
    """One muscle from a parameter file (``data/params/table3_fam.json``, the same files
    ``famsim muscle`` reads): geometry, force law and braid friction.

    Every method takes numbers or arrays and broadcasts them like numpy (a scalar in gives a
    float out). Strains are contractions as fractions of the rest length, pressures gauge
    pressures in Pa. ``friction`` is ``None`` (the force law alone, as ``famsim muscle``
    reports it; the default), ``"static"`` (quasi-static braid friction as ``dx/dt -> 0+``)
    or ``"kinetic"``; a muscle without braid friction ignores it.
    """

    def __init__(self, native: Any) -> None:
        self._native = native

    @classmethod
    def from_file(cls, path: Union[str, "os.PathLike[str]"]) -> "Muscle":
        """Read a muscle parameter file (TOML or JSON, ``{"source", "params"}`` or bare)."""
        return cls(_famsim.NativeMuscle.load(path=os.fspath(path)))

    @classmethod
    def from_dict(
        cls, params: Mapping[str, Any], *, base_dir: Optional[Union[str, "os.PathLike[str]"]] = None
    ) -> "Muscle":
        """Build a muscle from a dict of a parameter file (with or without ``params``)."""
        return cls(_famsim.NativeMuscle.load(**_source(params, base_dir, "json")))

    def __repr__(self) -> str:
        return f"Muscle.from_file({self._native.file!r})"

    @property
    def threshold_pressure_pa(self) -> float:
        """Threshold pressure [Pa]: below it the muscle does not pull (0 without a bladder)."""
        return self._native.threshold_pressure_pa()

    @property
    def strain_domain(self) -> Tuple[float, float]:
        """The strains the geometry is defined for, (min, max) [-]."""
        return self._native.strain_domain()

    def force(self, strain: ArrayLike, pressure_pa: ArrayLike) -> Union[float, np.ndarray]:
        """Contraction force of the force law F(strain, P) [N], without friction."""
        shape, (e, p) = _flat(strain, pressure_pa)
        return _shaped(self._native.force_n(e, p), shape)

    def net_force(
        self, strain: ArrayLike, pressure_pa: ArrayLike, friction: Optional[str] = None
    ) -> Union[float, np.ndarray]:
        """Net force F - F_fric [N], with the braid friction ``friction`` names."""
        shape, (e, p) = _flat(strain, pressure_pa)
        return _shaped(self._native.net_force_n(e, p, friction), shape)

    def volume(self, strain: ArrayLike) -> Union[float, np.ndarray]:
        """Inner volume V(strain) [m^3]."""
        shape, (e,) = _flat(strain)
        return _shaped(self._native.volume_m3(e), shape)

    def blocked_force(self, pressure_pa: ArrayLike, friction: Optional[str] = None) -> Union[float, np.ndarray]:
        """Blocked force, the net force at rest length (strain 0) [N]."""
        shape, (p,) = _flat(pressure_pa)
        return _shaped(self._native.blocked_force_n(p, friction), shape)

    def free_strain(self, pressure_pa: ArrayLike, friction: Optional[str] = None) -> Union[float, np.ndarray]:
        """Free strain, where the net force falls to zero [-]."""
        shape, (p,) = _flat(pressure_pa)
        return _shaped(self._native.free_strain(p, friction), shape)

    def efficiency(
        self, strain: ArrayLike, pressure_pa: ArrayLike, friction: Optional[str] = None
    ) -> Union[float, np.ndarray]:
        """Quasi-static actuator efficiency of a contraction to ``strain`` at constant
        pressure (dissertation eq. 34): output work over the fluid energy P dV [-]."""
        shape, (e, p) = _flat(strain, pressure_pa)
        return _shaped(self._native.efficiency(e, p, friction), shape)


def _csv_table(text: str) -> Tuple[List[str], np.ndarray]:
    """A famsim CSV (header ``name[unit]``, an empty cell for an undefined value) as its
    headers and a float array."""
    import csv
    import io

    rows = list(csv.reader(io.StringIO(text)))
    values = [[float(x) if x else math.nan for x in row] for row in rows[1:]]
    return rows[0], np.array(values, dtype=np.float64).reshape(len(values), len(rows[0]))


class FitResult:
    """What ``famsim fit`` computes: ``estimates`` (name -> value, standard error and bounds),
    ``fitted_params`` (the parameter file the command writes, as a dict: ``source`` says what
    data the values were fitted to, ``params`` reads back with ``Muscle.from_dict``),
    ``report`` (``fit.json`` as a dict), ``residuals`` (headers and array of
    ``residuals.csv``) and ``text`` (``fit.txt``)."""

    def __init__(self, files: Dict[str, str]) -> None:
        self.files = files
        self.report: Dict[str, Any] = json.loads(files["fit.json"])
        self.fitted_params: Dict[str, Any] = json.loads(files["fitted_params.json"])
        self.estimates: Dict[str, Dict[str, Any]] = {e["name"]: e for e in self.report["fit"]["estimates"]}
        self.residual_headers, self.residuals = _csv_table(files["residuals.csv"])
        self.text: str = files["fit.txt"]

    def muscle(self) -> "Muscle":
        """The fitted muscle."""
        return Muscle.from_dict(self.fitted_params)

    def __repr__(self) -> str:
        fitted = ", ".join(f"{n} = {e['value']:.6g} +- {e['standard_error']:.2g}" for n, e in self.estimates.items())
        return f"FitResult({fitted})"


class OptimizeResult:
    """What ``famsim optimize`` computes: ``optimum`` (``optimum.json`` as a dict: the design,
    its objective and constraints), ``history`` (headers and array of ``history.csv``, one
    row per run), ``summary`` (the optimum's run, ``summary.json``), ``text``
    (``optimize.txt``) and ``files`` (every file the command writes, by name)."""

    def __init__(self, files: Dict[str, str]) -> None:
        self.files = files
        self.optimum: Dict[str, Any] = json.loads(files["optimum.json"])
        self.history_headers, self.history = _csv_table(files["history.csv"])
        self.summary: Dict[str, Any] = json.loads(files["summary.json"])
        self.text: str = files["optimize.txt"]

    def __repr__(self) -> str:
        return f"OptimizeResult({len(self.history)} runs, optimum={self.optimum})"


def fit(
    data: Union[str, "os.PathLike[str]"],
    params: Union[str, "os.PathLike[str]"],
    parameters: Union[str, List[str]],
    *,
    contact_surface: Optional[str] = None,
) -> FitResult:
    """Fit a muscle's parameters to quasi-static measurements, as ``famsim fit`` does.

    ``data`` is a CSV whose header states the units (``pressure_kpa``, ``contraction``,
    ``force_n``, ...; see the README), ``params`` the muscle parameter file with the geometry
    and the start values, ``parameters`` the ones to fit (``["gamma_f", "k_eps"]`` or
    ``"gamma_f,k_eps"``: also ``f_s``, ``f_k``, ``x_dot_s``, ``modulus``, ``thickness``,
    ``prestrain``). ``contact_surface`` (``"fibre_crossing"`` or ``"lateral"``) overrides the
    file's reading of eq. 14. Raises :class:`ParameterError` for bad input and
    :class:`SimulationError` when the data cannot determine the parameters (naming them).
    """
    names = parameters if isinstance(parameters, str) else ",".join(parameters)
    files = _famsim.fit(os.fspath(data), os.fspath(params), names, contact_surface)
    return FitResult(dict(files))


def optimize(spec: Union[str, "os.PathLike[str]"]) -> OptimizeResult:
    """Find the best design for a task, as ``famsim optimize`` does: ``spec`` names a scenario,
    design variables by path with bounds, an objective and constraints (see the README and
    ``data/scenarios/optimize/``). Runs without the GIL. Raises :class:`ParameterError` for a
    bad spec and :class:`SimulationError` when no design is feasible (naming the constraints
    never met)."""
    return OptimizeResult(dict(_famsim.optimize(os.fspath(spec))))


def kinds() -> Dict[str, str]:
    """The scenario kinds: tag -> one line about it."""
    return dict(_famsim.kinds())


def blocks() -> Dict[str, Dict[str, str]]:
    """The block types of ``kind = "system"`` files: name -> about, equation, example params
    (JSON text), as ``famsim blocks`` lists them."""
    return {
        name: {"about": about, "equation": equation, "example": example}
        for name, about, equation, example in _famsim.blocks()
    }
