//! `famsim optimize` (issue 21) against the committed figure data: the optimum of the 1 kg
//! robot's braid angle is the Fig. 9 peak, the optimum over (r0, α0) lies within one cell of
//! the Fig. 19 map's maximum, a speed limit that excludes the peak holds the optimum on the
//! limit, and an infeasible problem names the constraint that cannot be met. Each runs a
//! committed spec of `data/scenarios/optimize/` (10-step robot runs, 10-45 per test).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{famsim, json, path, read_csv, root, scenarios, scratch, stderr};

/// Runs the committed spec `name` into a scratch folder; returns `optimum.json` and the
/// folder.
fn optimize(name: &str) -> (serde_json::Value, std::path::PathBuf) {
    let dir = scratch(&format!("optimize-{name}"));
    let out = dir.join("out");
    let spec = scenarios().join("optimize").join(name);
    let r = famsim(&["optimize", path(&spec), "--out", path(&out)]);
    assert!(r.status.success(), "{name}: {}", stderr(&r));
    (json(&out.join("optimum.json")), out)
}

/// The optimum's value of `variable`.
fn optimum_value(result: &serde_json::Value, variable: &str) -> f64 {
    result["optimum"]["values"][variable].as_f64().unwrap()
}

const ANGLE: &str = "fam.geometry.initial_braid_angle_rad";
const RADIUS: &str = "fam.geometry.initial_braid_radius_m";

/// Where `(x0, y0)-(x1, y1)` extended meets `(x2, y2)-(x3, y3)` extended (x only).
fn crossing(a: [f64; 4], b: [f64; 4]) -> f64 {
    let s1 = (a[3] - a[1]) / (a[2] - a[0]);
    let s2 = (b[3] - b[1]) / (b[2] - b[0]);
    (b[1] - a[1] + s1 * a[0] - s2 * b[0]) / (s1 - s2)
}

/// Issue 21: from 27°, the optimiser finds the 1 kg robot's efficiency-optimal braid angle
/// within 0.1° of the peak the Fig. 9 data show. The data's grid is 0.5°, so the peak is read
/// by interpolation: the efficiency peaks at a kink (refill and contraction times cross,
/// `coupled_sim::robot::study::find_peak`), not at a smooth maximum a parabola would fit, so
/// each branch is extended as the line through its two grid points nearest the peak and the
/// peak is where the lines cross (32.58°; the golden-section search of `cargo xtask
/// figures` puts it at 32.598°).
#[test]
fn the_braid_angle_optimum_from_27_deg_is_the_fig9_peak() {
    let (result, out) = optimize("robot_alpha.toml");
    let (header, rows) = read_csv(&root().join("data/figures/fig09/efficiency.csv"));
    let col = header
        .iter()
        .position(|h| h == "efficiency_1kg[-]")
        .unwrap();
    let k = (0..rows.len())
        .max_by(|&a, &b| rows[a][col].total_cmp(&rows[b][col]))
        .unwrap();
    assert!(k >= 1 && k + 2 < rows.len(), "peak at the edge of the grid");
    let p = |i: usize| (rows[i][0], rows[i][col]);
    let left = [p(k - 1).0, p(k - 1).1, p(k).0, p(k).1];
    let right = [p(k + 1).0, p(k + 1).1, p(k + 2).0, p(k + 2).1];
    let peak = crossing(left, right);
    assert!(peak > p(k).0 && peak < p(k + 1).0, "peak {peak}");
    let found = optimum_value(&result, ANGLE).to_degrees();
    assert!(
        (found - peak).abs() < 0.1,
        "optimum {found} deg vs the Fig. 9 peak {peak} deg"
    );
    // It started at 27 deg, and its efficiency beats every grid point of the figure.
    assert!(
        (result["history"][0]["values"][ANGLE]
            .as_f64()
            .unwrap()
            .to_degrees()
            - 27.0)
            .abs()
            < 1e-9
    );
    let best = result["optimum"]["objective"].as_f64().unwrap();
    assert!(best >= rows[k][col], "{best} < {}", rows[k][col]);
    // The optimum's run is written as `famsim run` writes it, and is the optimum's run.
    let summary = json(&out.join("summary.json"));
    assert_eq!(
        summary["metrics"]["efficiency"]["value"].as_f64(),
        Some(best)
    );
    for f in [
        "trajectory.csv",
        "summary.txt",
        "traces.svg",
        "history.csv",
        "convergence.svg",
        "optimize.txt",
        ".famsim-output",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let (h, history) = read_csv(&out.join("history.csv"));
    assert_eq!(h[0], "evaluation[-]");
    assert_eq!(history.len(), result["history"].as_array().unwrap().len());
}

/// Issue 21: the optimum over (r0, α0) of the 5 kg robot at 500 kPa lies within one grid cell
/// (1° and 0.5 mm) of the maximum of the Fig. 19 map over the same bounds, and is at least as
/// efficient as every point of the map (the optimiser runs the same model as the figure).
#[test]
fn the_two_variable_optimum_lies_within_one_cell_of_the_fig19_maximum() {
    let (result, _) = optimize("robot_r0_alpha.toml");
    let (header, rows) = read_csv(&root().join("data/figures/fig19/map_5kg_500kpa.csv"));
    let radius_mm = |h: &str| -> f64 {
        h.trim_start_matches("efficiency_r0_")
            .trim_end_matches("mm[-]")
            .replace('p', ".")
            .parse()
            .unwrap()
    };
    // Each radius has its efficiency column and, beside it, its status column (issue 18).
    let efficiency_columns: Vec<usize> = (1..header.len())
        .filter(|&j| !header[j].ends_with("_status[-]"))
        .collect();
    let (mut best, mut at) = (f64::NEG_INFINITY, (0.0, 0.0));
    for row in &rows {
        for &j in &efficiency_columns {
            if row[j] > best {
                (best, at) = (row[j], (row[0], radius_mm(&header[j])));
            }
        }
    }
    let cell_deg = rows[1][0] - rows[0][0];
    let cell_mm =
        radius_mm(&header[efficiency_columns[1]]) - radius_mm(&header[efficiency_columns[0]]);
    let alpha = optimum_value(&result, ANGLE).to_degrees();
    let r0 = optimum_value(&result, RADIUS) * 1e3;
    assert!(
        (alpha - at.0).abs() <= cell_deg && (r0 - at.1).abs() <= cell_mm,
        "optimum ({r0} mm, {alpha} deg) vs the map's maximum ({} mm, {} deg)",
        at.1,
        at.0
    );
    let found = result["optimum"]["objective"].as_f64().unwrap();
    assert!(found >= best, "{found} < the map's {best}");
    assert!(result["search"]["runs"]["grid"].as_u64().unwrap() == 16);
}

/// Issue 21: with a speed limit of 7 mm/s, below the 7.8 mm/s of the efficiency peak, the
/// constrained optimum lies on the limit: its velocity is 7 mm/s within 1e-4 relative (the
/// final trust radius, 1e-4 of the 15° range, moves the velocity by 1e-5 relative) and not
/// above it by more than the feasibility tolerance (1e-6 relative), and its angle is where
/// the Fig. 9 velocity data cross 7 mm/s (linear interpolation between the 0.5° points on
/// the smooth rising branch; within 0.05°).
#[test]
fn a_speed_limit_that_excludes_the_peak_holds_the_optimum_on_it() {
    let (result, _) = optimize("robot_alpha_speed_limit.toml");
    let limit = 0.007;
    let v = result["optimum"]["constraints"][0]["value"]
        .as_f64()
        .unwrap();
    assert!((v / limit - 1.0).abs() < 1e-4, "velocity {v}");
    assert!(v <= limit * (1.0 + 1e-6), "velocity {v}");
    let (header, rows) = read_csv(&root().join("data/figures/fig09/velocity.csv"));
    let col = header
        .iter()
        .position(|h| h == "velocity_1kg[m/s]")
        .unwrap();
    let i = rows.iter().position(|r| r[col] > limit).unwrap();
    let (a, b) = (&rows[i - 1], &rows[i]);
    let cross = a[0] + (b[0] - a[0]) * (limit - a[col]) / (b[col] - a[col]);
    let found = optimum_value(&result, ANGLE).to_degrees();
    assert!(
        (found - cross).abs() < 0.05,
        "optimum {found} deg vs the crossing {cross} deg"
    );
    // The scenario is the figure's model: the start grid's 25 and 32.5 deg runs give the
    // Fig. 9 efficiencies (1e-9 relative, the figures' own --check tolerance).
    let (eh, erows) = read_csv(&root().join("data/figures/fig09/efficiency.csv"));
    let ecol = eh.iter().position(|h| h == "efficiency_1kg[-]").unwrap();
    let mut compared = 0;
    for e in result["history"].as_array().unwrap() {
        let deg = e["values"][ANGLE].as_f64().unwrap().to_degrees();
        if e["phase"] == "grid"
            && let Some(row) = erows.iter().find(|r| (r[0] - deg).abs() < 1e-9)
        {
            let f = e["objective"].as_f64().unwrap();
            assert!(
                (f - row[ecol]).abs() <= 1e-9 * row[ecol],
                "{deg} deg: {f} vs {}",
                row[ecol]
            );
            compared += 1;
        }
    }
    assert!(compared >= 2, "{compared} grid points compared");
    // The unconstrained peak (32.5 deg on the grid) is in the history and infeasible.
    let peak_infeasible = result["history"].as_array().unwrap().iter().any(|e| {
        e["infeasible"]
            .as_str()
            .is_some_and(|r| r.contains("average_velocity <= 0.007"))
    });
    assert!(peak_infeasible);
}

/// Issue 21: a problem no design within the bounds satisfies exits with status 3, names the
/// constraint that cannot be met and the closest value found, and writes nothing.
#[test]
fn an_infeasible_problem_names_the_constraint_that_cannot_be_met() {
    let dir = scratch("optimize-infeasible");
    let spec = dir.join("fast.toml");
    let scenario = scenarios().join("figures/climbing_robot_1kg.toml");
    std::fs::write(
        &spec,
        format!(
            "scenario = \"{}\"\n[[variable]]\npath = \"{ANGLE}\"\nlower = 0.5\nupper = 0.6\n\
             [objective]\nmaximize = \"efficiency\"\n[[constraint]]\nmetric = \"average_velocity\"\n\
             min = 0.02\n[search]\nstart_grid = 0\nmax_evaluations = 5\n",
            scenario.display()
        ),
    )
    .unwrap();
    let out = dir.join("out");
    let r = famsim(&["optimize", path(&spec), "--out", path(&out)]);
    assert_eq!(r.status.code(), Some(3), "{}", stderr(&r));
    let message = stderr(&r);
    assert!(
        message.contains("constraint[0] `average_velocity >= 0.02` is never met")
            && message.contains("the closest is 7.")
            && message.contains(ANGLE),
        "{message}"
    );
    assert!(!out.exists());
}

/// Bad specs exit with status 2 naming the field: no such number, an integer field, bounds
/// the wrong way round, no objective, an unknown metric (known after the first run: the
/// message lists the metrics the run reports), and nothing is written.
#[test]
fn bad_specs_name_the_field() {
    let dir = scratch("optimize-bad");
    let supply = scenarios().join("supply_continuous.toml");
    let robot = scenarios().join("climbing_robot.toml");
    let cases = [
        (
            &robot,
            "path = \"setup.gait.steps\"\nlower = 1\nupper = 20",
            "maximize = \"x\"",
            "is a whole number in the scenario",
        ),
        (
            &supply,
            "path = \"supply.nope\"\nlower = 1\nupper = 2",
            "maximize = \"x\"",
            "variable[0].path",
        ),
        (
            &supply,
            "path = \"kind\"\nlower = 1\nupper = 2",
            "maximize = \"x\"",
            "cannot be varied",
        ),
        (
            &supply,
            "path = \"voltage_v\"\nlower = 9\nupper = 8",
            "maximize = \"x\"",
            "lower < upper",
        ),
        (
            &supply,
            "path = \"voltage_v\"\nlower = 6\nupper = 8\nstart = 9",
            "maximize = \"x\"",
            "variable[0].start",
        ),
        (
            &supply,
            "path = \"voltage_v\"\nlower = 6\nupper = 8",
            "",
            "exactly one of `maximize` and `minimize`",
        ),
        (
            &supply,
            "path = \"voltage_v\"\nlower = 6\nupper = 8",
            "minimize = { a = 0.0 }",
            "non-zero weight",
        ),
        (
            &supply,
            "path = \"voltage_v\"\nlower = 6\nupper = 8",
            "maximize = \"nope\"",
            "field `objective.maximize` = \"nope\": the run reports no such metric; it reports: ",
        ),
    ];
    for (i, (scenario, variable, objective, expected)) in cases.iter().enumerate() {
        let spec = dir.join(format!("bad{i}.toml"));
        std::fs::write(
            &spec,
            format!(
                "scenario = \"{}\"\n[[variable]]\n{variable}\n[objective]\n{objective}\n\
                 [search]\nstart_grid = 0\nmax_evaluations = 3\n",
                scenario.display()
            ),
        )
        .unwrap();
        let out = dir.join(format!("out{i}"));
        let r = famsim(&["optimize", path(&spec), "--out", path(&out)]);
        let message = stderr(&r);
        assert_eq!(r.status.code(), Some(2), "case {i}: {message}");
        assert!(message.contains(expected), "case {i}: {message}");
        assert!(
            message.contains(&format!("bad{i}.toml")),
            "case {i}: {message}"
        );
        assert!(!out.exists(), "case {i}");
    }
}

/// Minimum electrical energy for a given motion (the ten steps must complete): the optimum
/// voltage is checked by independent `famsim run`s of the scenario at 0.1 V either side (a
/// copy with the voltage written in), which must each need more energy, and it needs less
/// than the figures' 8 V (the start). At 0.1 V the energy rises by about 2e-3 J of 131 J,
/// 30 times the integrator's error at rtol 1e-6 (5e-7 relative, `xtask::climb::ROBOT_RTOL`).
#[test]
fn the_least_energy_voltage_is_a_minimum_of_independent_runs() {
    let (result, _) = optimize("robot_voltage_energy.toml");
    let best = result["optimum"]["objective"].as_f64().unwrap();
    let volts = optimum_value(&result, "setup.voltage_v");
    let start = &result["history"][0];
    assert_eq!(start["values"]["setup.voltage_v"].as_f64(), Some(8.0));
    assert!(best < start["objective"].as_f64().unwrap());
    let dir = scratch("optimize-energy-check");
    let text = std::fs::read_to_string(scenarios().join("figures/climbing_robot_1kg.toml"))
        .unwrap()
        .replace("../../params", path(&root().join("data/params")));
    for v in [volts - 0.1, volts + 0.1] {
        let file = dir.join(format!("at_{v}.toml"));
        std::fs::write(
            &file,
            text.replace("voltage_v = 8.0", &format!("voltage_v = {v:?}")),
        )
        .unwrap();
        let out = dir.join(format!("out_{v}"));
        let r = famsim(&["run", path(&file), "--out", path(&out)]);
        assert!(r.status.success(), "{}", stderr(&r));
        let energy = json(&out.join("summary.json"))["metrics"]["electrical_input"]["value"]
            .as_f64()
            .unwrap();
        assert!(
            energy > best,
            "{energy} J at {v} V <= {best} J at {volts} V"
        );
    }
}

/// A refused `--out` (here `/`) is bad input before any run, as for every command.
#[test]
fn a_refused_out_is_refused_before_any_run() {
    let spec = scenarios().join("optimize/robot_r0_alpha.toml");
    let r = famsim(&["optimize", path(&spec), "--out", "/"]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("refusing --out"), "{}", stderr(&r));
}
