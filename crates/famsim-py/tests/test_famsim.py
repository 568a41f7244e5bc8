"""The Python package against the famsim command line and against itself.

The command line is the reference: the same scenario through ``famsim.run`` and through
``famsim run`` must give the same summary, bit for bit, and the same sweep the same table.
The binary is ``$FAMSIM_BIN`` or the checkout's ``target/debug/famsim`` (``cargo build -p
famsim`` makes it); without it these tests fail rather than skip.
"""

import csv
import json
import math
import os
import re
import signal
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

import famsim

ROOT = Path(__file__).resolve().parents[3]
SCENARIOS = ROOT / "data" / "scenarios"
PARAMS = ROOT / "data" / "params"


def is_scenario(path: Path) -> bool:
    """A scenario file names its kind (sweep and optimisation specs name a scenario instead)."""
    text = path.read_text()
    if path.suffix == ".json":
        return "kind" in json.loads(text)
    return re.search(r"^kind\s*=", text, re.MULTILINE) is not None


# Every example scenario.
EXAMPLES = sorted(p for p in SCENARIOS.rglob("*") if p.suffix in (".toml", ".json") and is_scenario(p))


def famsim_bin() -> Path:
    path = Path(os.environ.get("FAMSIM_BIN", ROOT / "target" / "debug" / "famsim"))
    assert path.is_file(), f"no famsim binary at {path}: build it with `cargo build -p famsim` or set FAMSIM_BIN"
    return path


def cli(*args: str) -> None:
    done = subprocess.run([str(famsim_bin()), *args], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def test_the_examples_cover_every_kind():
    kinds = {famsim.run(p).kind for p in EXAMPLES}
    assert kinds == set(famsim.kinds()), kinds


@pytest.mark.parametrize("scenario", EXAMPLES, ids=lambda p: str(p.relative_to(SCENARIOS)))
def test_run_equals_the_cli_summary_bit_for_bit(scenario, tmp_path):
    out = tmp_path / "out"
    cli("run", str(scenario), "--out", str(out))
    expected = json.loads((out / "summary.json").read_text())
    result = famsim.run(scenario)
    assert result.summary == expected
    for name, entry in expected["metrics"].items():
        assert result.metrics[name] == entry["value"]
        assert result.metric_units[name] == entry["unit"]
    assert result.ledger == expected["ledger_j"]
    # Every block's ledger closes on its own: in - out - dissipated - event loss = stored.
    for name, b in result.blocks.items():
        balance = b["input_j"] - b["output_j"] - b["dissipated_j"] - b["event_loss_j"] - b["stored_change_j"]
        scale = max(abs(b["input_j"]), abs(b["output_j"]), 1e-9)
        assert abs(balance) <= 1e-3 * scale + 1e-9, (name, b)
    assert result.array.shape == (expected["n_samples"], len(result.columns))
    # The trajectory equals trajectory.csv (written with round-trip precision).
    with open(out / "trajectory.csv") as f:
        rows = list(csv.reader(f))
    assert rows[0] == [f"{c}[{result.units[c]}]" for c in result.columns]
    table = np.array([[float(x) for x in row] for row in rows[1:]])
    assert np.array_equal(table, result.array)


def test_run_accepts_a_path_a_text_and_a_dict():
    path = SCENARIOS / "supply_continuous.toml"
    from_path = famsim.run(path)
    text = path.read_text()
    from_text = famsim.run(text, base_dir=SCENARIOS)
    assert np.array_equal(from_text.array, from_path.array)
    tree = json.loads((SCENARIOS / "supply_intermittent.json").read_text())
    from_dict = famsim.run(tree, base_dir=SCENARIOS)
    assert from_dict.summary["metrics"] == famsim.run(SCENARIOS / "supply_intermittent.json").summary["metrics"]
    assert from_path["time"][0] == 0.0 and from_path.units["time"] == "s"


def test_bad_input_names_the_field_value_and_range():
    tree = json.loads((SCENARIOS / "supply_intermittent.json").read_text())
    tree["voltage_v"] = 1e12
    with pytest.raises(famsim.ParameterError) as err:
        famsim.run(tree, base_dir=SCENARIOS)
    assert isinstance(err.value, ValueError)
    assert err.value.field == "voltage_v"
    assert err.value.value == 1e12
    assert "1000" in err.value.allowed
    tree["voltage_v"] = 8.0
    tree["bogus"] = 1
    with pytest.raises(famsim.ParameterError) as err:
        famsim.run(tree, base_dir=SCENARIOS)
    assert err.value.field == "bogus" and "unknown field" in err.value.message


def test_an_included_value_is_named_by_its_full_path_and_file(tmp_path):
    fam = json.loads((PARAMS / "table3_fam.json").read_text())
    fam["params"]["geometry"]["initial_braid_radius_m"] = -1.0
    (tmp_path / "fam.json").write_text(json.dumps(fam))
    text = (SCENARIOS / "climbing_robot.toml").read_text()
    text = text.replace('fam = { include = "../params/table3_fam.json" }', 'fam = { include = "fam.json" }')
    assert 'include = "fam.json"' in text
    text = text.replace('"../params/', f'"{PARAMS}/')
    with pytest.raises(famsim.ParameterError) as err:
        famsim.run(text, base_dir=tmp_path)
    assert err.value.field == "fam.geometry.initial_braid_radius_m"
    assert err.value.file == str(tmp_path / "fam.json")
    assert err.value.value == -1.0


def test_bad_arguments_raise_parameter_error():
    with pytest.raises(famsim.ParameterError):
        famsim.run(42)
    with pytest.raises(famsim.ParameterError):
        famsim.run({"kind": "supply", "voltage_v": math.nan})
    with pytest.raises(famsim.ParameterError):
        famsim.run(SCENARIOS / "no_such_file.toml")
    with pytest.raises(famsim.ParameterError):
        famsim.sweep(SCENARIOS / "sweep_supply_displacement.toml", threads=0)


def test_a_panic_inside_rust_becomes_an_exception():
    with pytest.raises(famsim.SimulationError) as err:
        famsim._famsim._panic_for_tests("on purpose")
    assert "on purpose" in str(err.value)


def test_sweep_equals_the_cli_table(tmp_path):
    spec = SCENARIOS / "sweep_supply_displacement.toml"
    out = tmp_path / "sweep"
    cli("sweep", str(spec), "--out", str(out))
    with open(out / "sweep.csv") as f:
        rows = list(csv.reader(f))
    table = famsim.sweep(spec, threads=2)
    assert table.headers() == rows[0]
    expected = np.array([[float(x) if x else math.nan for x in row] for row in rows[1:]])
    assert np.array_equal(expected, table.array, equal_nan=True)
    assert famsim.sweep(spec, threads=1).array.tobytes() == table.array.tobytes()


def test_ctrl_c_interrupts_a_sweep():
    # 186 robot runs, minutes on one thread: SIGINT after 0.5 s must end it early.
    spec = SCENARIOS / "sweep_robot_fig10_pressure.toml"
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            famsim.sweep(spec, threads=1)
    finally:
        timer.cancel()


MUSCLES = [PARAMS / "table3_fam.json", PARAMS / "ch3_fam_t1mm.json"]


@pytest.mark.parametrize("path", MUSCLES, ids=lambda p: p.name)
def test_vectorised_muscle_methods_equal_scalar_calls(path):
    fam = famsim.Muscle.from_file(path)
    strains = np.array([0.0, 0.05, 0.1, 0.15])
    pressures = np.array([300e3, 450e3, 600e3])
    grid = fam.force(strains[:, None], pressures[None, :])
    assert grid.shape == (4, 3)
    for i, e in enumerate(strains):
        for j, p in enumerate(pressures):
            assert grid[i, j] == fam.force(float(e), float(p))
            assert fam.net_force(strains, p, "static")[i] == fam.net_force(e, p, "static")
    assert isinstance(fam.free_strain(450e3), float)
    assert list(fam.blocked_force(pressures)) == [fam.blocked_force(float(p)) for p in pressures]
    assert list(fam.free_strain(pressures)) == [fam.free_strain(float(p)) for p in pressures]
    assert list(fam.volume(strains)) == [fam.volume(float(e)) for e in strains]
    eff = fam.efficiency(np.array([0.02, 0.05]), 600e3)
    assert list(eff) == [fam.efficiency(0.02, 600e3), fam.efficiency(0.05, 600e3)]
    assert np.all((eff > 0) & (eff <= 1))
    with pytest.raises(ValueError):
        fam.force(np.zeros(3), np.zeros(4))  # shapes that do not broadcast


def test_muscle_agrees_with_the_cli_report(tmp_path):
    out = tmp_path / "muscle"
    cli("muscle", str(PARAMS / "table3_fam.json"), "--pressure-kpa", "200,400,600", "--out", str(out))
    report = json.loads((out / "muscle.json").read_text())
    fam = famsim.Muscle.from_file(PARAMS / "table3_fam.json")
    for at in report["pressures"]:
        p = at["gauge_pressure_pa"]
        assert fam.force(0.0, p) == at["blocked_force_n"]
        assert fam.blocked_force(p) == at["blocked_force_n"]
        assert fam.free_strain(p) == at["free_strain"]
        # With static braid friction the muscle is weaker: the friction opposes contraction.
        assert fam.blocked_force(p, friction="static") < at["blocked_force_n"]


def test_muscle_from_dict_and_its_errors():
    tree = json.loads((PARAMS / "table3_fam.json").read_text())
    fam = famsim.Muscle.from_dict(tree)
    assert fam.blocked_force(400e3) == famsim.Muscle.from_file(PARAMS / "table3_fam.json").blocked_force(400e3)
    tree["params"]["geometry"]["initial_braid_angle_rad"] = 2.0
    with pytest.raises(famsim.ParameterError) as err:
        famsim.Muscle.from_dict(tree)
    assert err.value.field == "params.geometry.initial_braid_angle_rad"
    with pytest.raises(famsim.SimulationError):
        fam.force(2.0, 400e3)  # a strain outside the geometry's domain
    with pytest.raises(famsim.ParameterError):
        fam.blocked_force(400e3, friction="sticky")


def test_blocks_list_the_system_file_block_types():
    blocks = famsim.blocks()
    assert "muscle" in blocks and "dc_motor" in blocks
    assert all(json.loads(b["example"]) is not None for b in blocks.values())


def test_the_fig9_example_reproduces_the_figure():
    sys.path.insert(0, str(ROOT / "examples" / "python"))
    try:
        import braid_angle_fig9
    finally:
        sys.path.pop(0)
    angles_deg, efficiency = braid_angle_fig9.efficiency_curve(angles_deg=[25.0, 32.5, 40.0])
    with open(ROOT / "data" / "figures" / "fig09" / "efficiency.csv") as f:
        rows = {float(r["initial_braid_angle[deg]"]): float(r["efficiency_1kg[-]"]) for r in csv.DictReader(f)}
    for a, eta in zip(angles_deg, efficiency):
        # The figure's own check tolerance (xtask figures --check): 1e-9 relative.
        assert eta == pytest.approx(rows[a], rel=1e-9)



MEASUREMENTS = ROOT / "data" / "measurements" / "table3_fam_synthetic.csv"


def test_fit_equals_the_cli_and_recovers_the_synthetic_truth(tmp_path):
    out = tmp_path / "fit"
    cli("fit", str(MEASUREMENTS), "--params", str(PARAMS / "table3_fam.json"), "--fit", "gamma_f,k_eps", "--out", str(out))
    result = famsim.fit(MEASUREMENTS, PARAMS / "table3_fam.json", ["gamma_f", "k_eps"])
    assert result.report == json.loads((out / "fit.json").read_text())
    assert result.fitted_params == json.loads((out / "fitted_params.json").read_text())
    # The file is synthetic: gamma_F = 0.97 and k_eps = 1.57 plus seeded noise (its header);
    # each estimate lies within 4 standard errors of the truth.
    for name, truth in (("gamma_f", 0.97), ("k_eps", 1.57)):
        e = result.estimates[name]
        assert abs(e["value"] - truth) < 4 * e["standard_error"], e
    fitted = result.muscle()
    assert fitted.blocked_force(689e3) > 0
    assert result.residuals.shape[0] > 2 and len(result.residual_headers) == result.residuals.shape[1]


def test_fit_errors_are_named():
    with pytest.raises(famsim.ParameterError) as err:
        famsim.fit(MEASUREMENTS, PARAMS / "table3_fam.json", "gamma_f,bogus")
    assert "bogus" in str(err.value)
    with pytest.raises(famsim.ParameterError):
        famsim.fit(MEASUREMENTS, PARAMS / "table3_fam.json", "gamma_f", contact_surface="sideways")


def test_optimize_equals_the_cli(tmp_path):
    spec = SCENARIOS / "optimize" / "robot_alpha.toml"
    out = tmp_path / "opt"
    cli("optimize", str(spec), "--out", str(out))
    result = famsim.optimize(spec)
    assert result.optimum == json.loads((out / "optimum.json").read_text())
    assert result.summary == json.loads((out / "summary.json").read_text())
    assert (out / "history.csv").read_text() == result.files["history.csv"]
    assert len(result.history) == result.history.shape[0] > 1
    with pytest.raises(famsim.ParameterError):
        famsim.optimize(SCENARIOS / "optimize" / "no_such_spec.toml")
