"""The FMUs of `famsim fmu` in a real importer, FMPy (issue 17).

Run by .ci/run in its virtual environment (FMPy and the famsim Python package installed):
``FAMSIM_BIN=target/debug/famsim python -m pytest crates/famsim-fmu/tests``. The FMU binary
is the ``libfamsim_fmu.so`` that cargo built beside the famsim binary.
"""

import csv
import os
import pathlib
import subprocess
from ctypes import byref

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Model,
    FMU2Slave,
    calloc,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    free,
)
from fmpy.validation import validate_fmu

import famsim

ROOT = pathlib.Path(__file__).resolve().parents[3]
FAMSIM = os.environ.get("FAMSIM_BIN", str(ROOT / "target" / "debug" / "famsim"))
SUPPLY = ROOT / "data" / "scenarios" / "systems" / "supply_continuous.toml"
BUILT_IN_SUPPLY = ROOT / "data" / "scenarios" / "supply_continuous.toml"
ROBOT = ROOT / "data" / "scenarios" / "climbing_robot.toml"
MUSCLE = ROOT / "data" / "params" / "table3_fam.json"
TRACES = ["motor.shaft_speed", "motor.armature_current", "accumulator.gauge_pressure"]


def famsim_cli(*args):
    subprocess.run([FAMSIM, *map(str, args)], check=True, capture_output=True, text=True)


def trajectory(scenario, out):
    """`famsim run` of `scenario`: times and columns by signal name (units dropped)."""
    famsim_cli("run", scenario, "--out", out)
    with open(out / "trajectory.csv", newline="") as f:
        rows = list(csv.reader(f))
    data = np.array(rows[1:], dtype=float)
    return {name.split("[")[0]: data[:, k] for k, name in enumerate(rows[0])}


@pytest.fixture(scope="module")
def supply_fmu(tmp_path_factory):
    path = tmp_path_factory.mktemp("fmu") / "supply.fmu"
    famsim_cli("fmu", SUPPLY, "--out", path, "--input", "motor.voltage")
    return path


@pytest.fixture(scope="module")
def muscle_fmu(tmp_path_factory):
    path = tmp_path_factory.mktemp("fmu") / "muscle.fmu"
    famsim_cli("fmu", "--muscle", MUSCLE, "--out", path)
    return path


def test_model_descriptions_pass_fmpy_validation(supply_fmu, muscle_fmu):
    for path in (supply_fmu, muscle_fmu):
        assert validate_fmu(str(path)) == [], path
    supply = read_model_description(str(supply_fmu))
    assert supply.coSimulation is not None and supply.modelExchange is None
    causality = {v.name: v.causality for v in supply.modelVariables}
    assert causality["motor.voltage"] == "input"
    assert all(causality[name] == "output" for name in TRACES)
    units = {v.name: v.unit for v in supply.modelVariables}
    assert units["block.0.params.armature_resistance_ohm"] == "Ohm"
    muscle = read_model_description(str(muscle_fmu))
    assert muscle.modelExchange is not None and muscle.coSimulation is None
    names = [v.name for v in muscle.modelVariables if v.causality != "parameter"]
    assert names == [
        "gauge_pressure",
        "contraction",
        "contraction_rate",
        "force",
        "volume",
        "fluid_demand_rate",
        "friction_force",
    ]


def relative(a, b):
    return np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-300))


def at_run_times(result, run):
    """Rows of FMPy's `result` at the sample times of a famsim run (every second point: the
    file samples every 2 ms, the FMU communicates every 1 ms)."""
    index = np.searchsorted(result["time"], run["time"] - 1e-12)
    assert np.allclose(result["time"][index], run["time"], rtol=0, atol=1e-12)
    return index


def test_supply_co_simulation_matches_famsim_run(supply_fmu, tmp_path):
    run = trajectory(SUPPLY, tmp_path / "run")
    result = simulate_fmu(str(supply_fmu), stop_time=2.0, step_size=1e-3, output_interval=1e-3, output=TRACES)
    assert len(result) == 2001
    index = at_run_times(result, run)
    for name in TRACES:
        # The issue asks 1e-6 relative; with constant inputs the FMU integrates as the run
        # does (one integration to the stop time, sampled on the same dense output), so the
        # two agree bit for bit (measured: 0).
        assert relative(result[name][index], run[name]) < 1e-6, name


def slave(path, tmp_path, log=None):
    """An instantiated co-simulation FMU and its value references by name."""
    description = read_model_description(str(path))
    directory = extract(str(path), unzipdir=str(tmp_path / "unzipped"))
    fmu = FMU2Slave(
        guid=description.guid,
        unzipDirectory=directory,
        modelIdentifier=description.coSimulation.modelIdentifier,
        instanceName="supply",
    )
    fmu.instantiate(callbacks=None if log is None else log.callbacks)
    return fmu, {v.name: v.valueReference for v in description.modelVariables}


@pytest.mark.parametrize("stop_time", [2.0, None])
def test_uneven_steps_without_or_with_a_stop_time(supply_fmu, tmp_path, stop_time):
    run = trajectory(SUPPLY, tmp_path / "run")
    fmu, vr = slave(supply_fmu, tmp_path)
    fmu.setupExperiment(startTime=0.0, stopTime=stop_time)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    refs = [vr[name] for name in TRACES]
    values, t = [fmu.getReal(refs)], 0.0
    # Steps of 1.5 ms and 0.5 ms: every other point is off the first step's grid.
    while t < 2.0 - 1e-9:
        for h in (1.5e-3, 0.5e-3):
            fmu.doStep(t, h)
            t = round(t + h, 12)
        values.append(fmu.getReal(refs))
    values = np.array(values)
    assert len(values) == len(run["time"])
    # With a stop time the segment is integrated once more on the finer grid, to the same end
    # time: `famsim run`'s numbers (measured: equal). Without one it is integrated ahead in
    # stretches of twice its length, each ending at its own stop, so the steps near those ends
    # differ at the tolerance's level (measured 2.6e-7 against rtol 1e-6).
    bound = 1e-12 if stop_time else 1e-6
    for j, name in enumerate(TRACES):
        assert relative(values[:, j], run[name]) < bound, name
    fmu.terminate()
    fmu.freeInstance()


def test_ledger_terms_are_outputs_equal_to_famsim_runs(supply_fmu, tmp_path):
    famsim_cli("run", SUPPLY, "--out", tmp_path / "run")
    import json

    ledger = json.loads((tmp_path / "run" / "summary.json").read_text())["ledger_j"]
    terms = ["ledger.motor.input", "ledger.relief.dissipated", "ledger.accumulator.stored_change"]
    result = simulate_fmu(str(supply_fmu), stop_time=2.0, step_size=1e-3, output=terms)
    end = result[-1]
    assert end["time"] == 2.0
    # The system's energy in is the motor's electrical input; the relief's loss channel and the
    # accumulator's stored change are named terms of the run's ledger. The same integration,
    # so the same numbers (1e-9 relative: the ledger is summed in another order).
    for term, named in [
        ("ledger.motor.input", "energy_in"),
        ("ledger.relief.dissipated", "relief.relief_loss"),
        ("ledger.accumulator.stored_change", "accumulator.stored_change"),
    ]:
        assert abs(end[term] - ledger[named]) <= 1e-9 * abs(ledger[named]), (term, named)
    assert result["ledger.motor.input"][0] == 0.0


def scheduled_supply(tmp_path, edges):
    """The supply file with its voltage scheduled: 8 V, then `edges` [(time, volts)]."""
    text = SUPPLY.read_text()
    constant = 'type = "constant"\ndrives = "motor.voltage"\nparams = { value = 8.0 }'
    assert constant in text
    listed = ", ".join(f"[{float(t)!r}, {float(v)!r}]" for t, v in edges)
    text = text.replace(
        constant,
        f'type = "schedule"\ndrives = "motor.voltage"\nparams = {{ initial = 8.0, edges = [{listed}] }}',
    )
    text = text.replace('"../../params/', '"' + str(ROOT / "data" / "params") + "/")
    path = tmp_path / "supply_scheduled.toml"
    path.write_text(text)
    return path


def piecewise_constant(edges):
    """An FMPy input signal for `motor.voltage`: 8 V, then each edge (time, volts)."""
    points, value = [(0.0, 8.0)], 8.0
    for t, v in edges:
        points += [(t, value), (t, v)]
        value = v
    points.append((2.0, value))
    return np.array(points, dtype=[("time", np.float64), ("motor.voltage", np.float64)])


def test_voltage_step_input_matches_the_scheduled_step(supply_fmu, tmp_path):
    run = trajectory(scheduled_supply(tmp_path, [(1.0, 10.0)]), tmp_path / "run")
    signal = piecewise_constant([(1.0, 10.0)])
    result = simulate_fmu(
        str(supply_fmu), stop_time=2.0, step_size=1e-3, output_interval=1e-3, input=signal, output=TRACES
    )
    index = at_run_times(result, run)
    after = run["time"] > 1.0
    for name in TRACES:
        fmu, scheduled = result[name][index], run[name]
        # Before the step both are the constant-voltage run. At 1 s the scheduled run stops
        # its integration there (a time event) while the FMU starts a new segment from the
        # state sampled at 1 s on the dense output; both restart BDF at order 1, so they differ
        # by the integrator's local error, bounded by the run's rtol (1e-6), the issue's
        # figure. Measured: 7e-11 (current), 5e-12 (speed), 2e-14 (pressure). A step applied
        # one communication step late would differ by order 1 in the current.
        assert relative(fmu, scheduled) < 1e-6, name
    # The step is seen: 10 V drives the motor faster than 8 V would have.
    constant = trajectory(SUPPLY, tmp_path / "constant")
    assert np.min(run["motor.shaft_speed"][after][-100:] - constant["motor.shaft_speed"][after][-100:]) > 10.0


def test_an_input_changing_every_10_ms_is_as_accurate_as_the_scheduled_changes(supply_fmu, tmp_path):
    # 8 V +- 2 V at 2 Hz, held for 10 ms at a time: 199 changes, each a new segment in the
    # FMU (integrated 20 ms ahead, twice the previous one) and a time event in the run.
    edges = [(round(0.01 * k, 2), 8.0 + 2.0 * np.sin(2 * np.pi * 2.0 * 0.01 * k)) for k in range(1, 200)]
    scheduled = scheduled_supply(tmp_path, edges)
    run = trajectory(scheduled, tmp_path / "run")
    tight = tmp_path / "tight.toml"
    tight.write_text(scheduled.read_text().replace("rtol = 1e-6", "rtol = 1e-10"))
    reference = trajectory(tight, tmp_path / "reference")
    result = simulate_fmu(
        str(supply_fmu),
        stop_time=2.0,
        step_size=1e-3,
        output_interval=1e-3,
        input=piecewise_constant(edges),
        output=TRACES,
    )
    index = at_run_times(result, run)
    for name in TRACES:
        fmu = result[name][index]
        scale = np.max(np.abs(reference[name]))
        error = lambda x: np.max(np.abs(x - reference[name])) / scale
        # Each of the 199 segments ends at its look-ahead, not at the next change as the run's
        # integration does, so the two differ by the integrator's error, not by rounding:
        # against a run at rtol 1e-10 the FMU is as accurate as `famsim run` (measured: current
        # 1.85e-6 both, speed 4.07e-7 against 4.05e-7, pressure 6.7e-8 against 2.7e-9 of the
        # trace's largest value); 1.5 times the run's error plus 1e-7 bounds that.
        assert error(fmu) <= 1.5 * error(run[name]) + 1e-7, name
        assert np.max(np.abs(fmu - run[name])) / scale < 5e-6, name


class Log:
    """An FMI logger that keeps the messages (formatted by FMPy's logger proxy)."""

    def __init__(self):
        self.messages = []
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(self.log)
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        from fmpy.logging import addLoggerProxy

        addLoggerProxy(byref(self.callbacks))

    def log(self, env, name, status, category, message):
        self.messages.append((status, message.decode()))


def muscle_instance(path, tmp_path, log):
    description = read_model_description(str(path))
    directory = extract(str(path), unzipdir=str(tmp_path / "unzipped"))
    fmu = FMU2Model(
        guid=description.guid,
        unzipDirectory=directory,
        modelIdentifier=description.modelExchange.modelIdentifier,
        instanceName="muscle",
    )
    fmu.instantiate(callbacks=log.callbacks)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    vr = {v.name: v.valueReference for v in description.modelVariables}
    return fmu, vr


def test_muscle_force_and_volume_equal_famsims(muscle_fmu, tmp_path):
    log = Log()
    fmu, vr = muscle_instance(muscle_fmu, tmp_path, log)
    reference = famsim.Muscle.from_file(MUSCLE)
    lo, hi = reference.strain_domain
    strains = np.linspace(max(lo, -0.05), 0.9 * hi, 13)
    pressures = np.linspace(0.0, 600e3, 7)
    inputs = [vr["gauge_pressure"], vr["contraction"], vr["contraction_rate"]]
    outputs = [vr["force"], vr["volume"]]
    for p in pressures:
        for e in strains:
            fmu.setReal(inputs, [p, e, 0.0])
            force, volume = fmu.getReal(outputs)
            # The same Rust functions compute both (fam-model's force law and geometry); 1e-12
            # relative allows for nothing but rounding.
            f_ref = reference.force(e, p)
            assert abs(force - f_ref) <= 1e-12 * max(abs(f_ref), 1.0), (p, e)
            v_ref = reference.volume(e)
            assert abs(volume - v_ref) <= 1e-12 * abs(v_ref), (p, e)
    fmu.terminate()
    fmu.freeInstance()
    assert log.messages == []


def test_out_of_range_muscle_input_is_an_fmi_error_with_a_message(muscle_fmu, tmp_path):
    log = Log()
    fmu, vr = muscle_instance(muscle_fmu, tmp_path, log)
    with pytest.raises(FMICallException, match="status 3"):
        fmu.setReal([vr["contraction"]], [2.0])
    with pytest.raises(FMICallException, match="status 3"):
        fmu.setReal([vr["gauge_pressure"]], [-1.0])
    statuses = [s for s, _ in log.messages]
    assert statuses == [3, 3]
    assert "input `contraction` = 2" in log.messages[0][1]
    assert "strain domain" in log.messages[0][1]
    assert "input `gauge_pressure` = -1" in log.messages[1][1]
    # The instance is still usable, with the last good inputs.
    fmu.setReal([vr["contraction"]], [0.1])
    (force,) = fmu.getReal([vr["force"]])
    assert np.isfinite(force)
    fmu.terminate()
    fmu.freeInstance()


def test_refused_parameter_names_the_field(supply_fmu, tmp_path):
    log = Log()
    fmu, vr = slave(supply_fmu, tmp_path, log)
    fmu.setupExperiment(startTime=0.0, stopTime=1.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr["block.0.params.armature_resistance_ohm"]], [-1.0])
    with pytest.raises(FMICallException, match="status 3"):
        fmu.exitInitializationMode()
    ((status, message),) = log.messages
    assert status == 3
    assert "armature_resistance_ohm" in message and "-1" in message
    fmu.freeInstance()


def test_step_from_the_wrong_time_is_an_error_naming_it(supply_fmu, tmp_path):
    log = Log()
    fmu, vr = slave(supply_fmu, tmp_path, log)
    fmu.setupExperiment(startTime=0.0, stopTime=1.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.doStep(0.0, 1e-3)
    with pytest.raises(FMICallException, match="status 3"):
        fmu.doStep(0.5, 1e-3)
    ((status, message),) = log.messages
    assert status == 3
    assert "t = 0.5 s" in message and "t = 0.001 s" in message
    fmu.terminate()
    fmu.freeInstance()


def test_built_in_supply_kind_fmu_matches_its_famsim_run(tmp_path):
    # The built-in `supply` kind's file, not its system-file twin: the FMU runs the kind's
    # system definition (systems::builtin), whose signals are named block.signal; the run
    # of the kind names its columns without the block.
    path = tmp_path / "supply_kind.fmu"
    famsim_cli("fmu", BUILT_IN_SUPPLY, "--out", path)
    assert validate_fmu(str(path)) == []
    names = {v.name for v in read_model_description(str(path)).modelVariables}
    assert "voltage_v" in names and "supply.pump.displacement_m3_per_rev" in names
    run = trajectory(BUILT_IN_SUPPLY, tmp_path / "run")
    result = simulate_fmu(str(path), stop_time=2.0, step_size=1e-3, output_interval=1e-3, output=TRACES)
    index = at_run_times(result, run)
    for name in TRACES:
        column = {"accumulator.gauge_pressure": "accumulator_gauge_pressure"}.get(name, name.split(".")[1])
        # The same system integrated the same way: equal to rounding (the issue asks 1e-6).
        assert relative(result[name][index], run[column]) < 1e-6, name


ROBOT_TRACES = ["climber.crank_angle", "climber.body_velocity", "motor.armature_current", "accumulator.gas_volume"]


def test_climbing_robot_fmu_matches_its_famsim_run_and_takes_its_parameters(tmp_path):
    # The first 3 s of the robot's climb (its time limit), on the run's 5 ms grid; both
    # integrate to the same end, so their steps (whose first size after each of the gait's
    # events depends on the time left) are the same.
    scenario = tmp_path / "robot_3s.toml"
    scenario.write_text(
        ROBOT.read_text()
        .replace("max_duration_s = 30.0", "max_duration_s = 3.0")
        .replace('"../params/', f'"{ROOT}/data/params/')
    )
    path = tmp_path / "robot.fmu"
    famsim_cli("fmu", scenario, "--out", path)
    assert validate_fmu(str(path)) == []
    run = trajectory(scenario, tmp_path / "run")
    result = simulate_fmu(str(path), stop_time=3.0, step_size=5e-3, output_interval=5e-3, output=ROBOT_TRACES)
    index = at_run_times(result, run)
    for name in ROBOT_TRACES:
        fmu, ran = result[name][index], run[name.split(".")[1]]
        # Against the trace's own scale (the velocity passes through 0 at every stop): the
        # same system integrated the same way, equal to rounding (the issue asks 1e-6;
        # measured: 0 for all four).
        assert np.max(np.abs(fmu - ran)) <= 1e-6 * np.max(np.abs(ran)), name
    # A parameter of the scenario, by its path: a heavier robot climbs more slowly.
    heavy = simulate_fmu(
        str(path),
        stop_time=3.0,
        step_size=5e-3,
        output_interval=5e-3,
        start_values={"setup.body.mass_kg": 2.0},
        output=ROBOT_TRACES,
    )
    assert np.max(heavy["climber.crank_angle"][:200]) < np.max(result["climber.crank_angle"][:200])


def test_climbing_robot_fmu_stepped_past_the_gaits_end_is_an_error_naming_the_time(tmp_path):
    path = tmp_path / "robot.fmu"
    famsim_cli("fmu", ROBOT, "--out", path)
    log = Log()
    fmu, _ = slave(path, tmp_path, log)
    fmu.setupExperiment(startTime=0.0, stopTime=10.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    with pytest.raises(FMICallException, match="status 3"):
        for k in range(100):
            fmu.doStep(0.1 * k, 0.1)
    ((status, message),) = log.messages
    assert status == 3 and "the run stopped at t = 5.9" in message, message
    fmu.terminate()
    fmu.freeInstance()


PUSHED_MASS = """kind = "system"

[[block]]
name = "mass"
type = "hanging_mass"
params = { mass_kg = 2.0, gravity_m_per_s2 = 9.81 }

[[block]]
name = "push"
type = "load_force"

[[wire]]
from = "push.force"
to = "mass.force"

[[wire]]
from = "mass.velocity"
to = "push.velocity"

[[component]]
name = "applied"
type = "constant"
drives = "push.applied"
params = { value = 30.0 }

[run]
t_end_s = 0.5
rtol = 1e-10
"""


def test_an_external_load_force_is_an_fmu_input(tmp_path):
    # A load_force block's applied force as the FMU input: 30 N lifting a 2 kg mass, then
    # 10 N from 0.25 s, against the closed form of the two constant-acceleration stretches.
    scenario = tmp_path / "pushed_mass.toml"
    scenario.write_text(PUSHED_MASS)
    path = tmp_path / "pushed.fmu"
    famsim_cli("fmu", scenario, "--out", path, "--input", "push.applied")
    assert validate_fmu(str(path)) == []
    # Each value given at both ends of its stretch (FMPy interpolates between points).
    signal = np.array(
        [(0.0, 30.0), (0.25, 30.0), (0.25, 10.0), (0.5, 10.0)],
        dtype=[("time", np.float64), ("push.applied", np.float64)],
    )
    result = simulate_fmu(
        str(path), stop_time=0.5, step_size=1e-3, output_interval=1e-3, input=signal, output=["mass.position"]
    )
    a1, a2 = 30.0 / 2.0 - 9.81, 10.0 / 2.0 - 9.81
    t = result["time"]
    y1, v1 = a1 * 0.25**2 / 2.0, a1 * 0.25
    expected = np.where(t <= 0.25, a1 * t**2 / 2.0, y1 + v1 * (t - 0.25) + a2 * (t - 0.25) ** 2 / 2.0)
    # rtol 1e-10 on a polynomial trajectory: the integrator's error is far below 1e-9 m.
    assert np.max(np.abs(result["mass.position"] - expected)) < 1e-9
