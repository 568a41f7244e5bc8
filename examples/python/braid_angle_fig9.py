"""Fig. 9 of the dissertation from Python: the 1 kg climbing robot's system efficiency
against the initial braid angle, from a famsim sweep.

    pip install ./crates/famsim-py matplotlib
    python examples/python/braid_angle_fig9.py            # plots efficiency vs angle

The sweep runs data/scenarios/figures/climbing_robot_figures.toml (the robot exactly as the
figures run it) with the body mass set to 1 kg, over the figure's angles (25-40 deg every
0.5 deg), in parallel. The numbers equal data/figures/fig09/efficiency.csv (`1 kg` column);
the package's tests check that on three angles.
"""

import math
from pathlib import Path
from typing import List, Optional, Sequence, Tuple

import famsim

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "data" / "scenarios" / "figures" / "climbing_robot_figures.toml"
# The figure's grid: 25 to 40 deg every 0.5 deg.
FIGURE_ANGLES_DEG = [25.0 + 0.5 * i for i in range(31)]


def efficiency_curve(
    angles_deg: Sequence[float] = FIGURE_ANGLES_DEG,
    mass_kg: float = 1.0,
    threads: Optional[int] = None,
) -> Tuple[List[float], List[float]]:
    """The robot's efficiency (eq. 33) at each initial braid angle [deg] for `mass_kg`."""
    deg = math.pi / 180.0
    spec = {
        "scenario": str(SCENARIO),
        "grid": [
            {"path": "setup.body.mass_kg", "values": [mass_kg]},
            {"path": "fam.geometry.initial_braid_angle_rad", "values": [a * deg for a in angles_deg]},
        ],
    }
    table = famsim.sweep(spec, threads=threads)
    return list(angles_deg), list(table["efficiency"])


def main() -> None:
    angles, efficiency = efficiency_curve()
    best = max(range(len(angles)), key=lambda i: efficiency[i])
    print(f"peak efficiency {efficiency[best]:.4f} at {angles[best]} deg (1 kg)")
    try:
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot")
        return
    plt.plot(angles, [100 * e for e in efficiency], marker="o", label="1 kg")
    plt.xlabel("initial braid angle [deg]")
    plt.ylabel("system efficiency [%]")
    plt.title("Fig. 9: efficiency against braid angle (famsim)")
    plt.legend()
    plt.show()


if __name__ == "__main__":
    main()
