//! A famsim sweep over a derived coupling's source runs exactly the model the figures run
//! (issue 14, "Done when"): a two-axis sweep over r0 and α0 of the climbing robot at 5 kg and
//! 500 kPa equals the Fig. 19 map, and a sweep over the operating pressure equals Fig. 10,
//! value for value.
//!
//! Both sweeps take a documented subset of the committed spec's grid (the full grids are 96
//! and 186 ten-step robot runs, minutes in a test build): the corners and an interior point of
//! each axis, so every axis is exercised at three values. The tolerance is 1e-9 relative, the
//! figures' own `--check` tolerance: the sweep and the figure build the same model from the
//! same doubles, so only a different model (an underived inlet area or relief pressure moves
//! the efficiency by 1e-6 or more) can break it.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A fresh scratch directory unique to this process and `name`.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("famsim-figsweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A numeric CSV with a header: (header, rows).
fn read_csv(file: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(file).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// The values of `path`'s axis in a committed spec, picked at `indices`.
fn axis(spec: &toml::Value, path: &str, indices: &[usize]) -> Vec<f64> {
    let grid = spec["grid"].as_array().unwrap();
    let axis = grid
        .iter()
        .find(|a| a["path"].as_str() == Some(path))
        .unwrap();
    let values = axis["values"].as_array().unwrap();
    indices
        .iter()
        .map(|&i| values[i].as_float().unwrap())
        .collect()
}

/// Runs a sweep of the committed scenario `scenario` over `axes` (path, values; first axis
/// slowest) and returns the header and rows of its `sweep.csv`.
fn sweep(name: &str, scenario: &str, axes: &[(&str, Vec<f64>)]) -> (Vec<String>, Vec<Vec<f64>>) {
    let dir = scratch(name);
    let mut spec = format!(
        "scenario = {:?}\n",
        root()
            .join("data/scenarios")
            .join(scenario)
            .to_str()
            .unwrap()
    );
    for (path, values) in axes {
        let values: Vec<String> = values.iter().map(|v| format!("{v:?}")).collect();
        spec.push_str(&format!(
            "[[grid]]\npath = \"{path}\"\nvalues = [{}]\n",
            values.join(", ")
        ));
    }
    let spec_file = dir.join("spec.toml");
    std::fs::write(&spec_file, spec).unwrap();
    let out = dir.join("out");
    let result = Command::new(env!("CARGO_BIN_EXE_famsim"))
        .args([
            "sweep",
            spec_file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .current_dir(root())
        .output()
        .unwrap();
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let table = read_csv(&out.join("sweep.csv"));
    let _ = std::fs::remove_dir_all(&dir);
    table
}

fn column(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap()
}

/// `a` equals `b` within 1e-9 relative (exact zeros compare exactly: a robot that cannot lift
/// has efficiency 0 in both).
fn assert_close(a: f64, b: f64, what: &str) {
    let scale = a.abs().max(b.abs());
    assert!(
        (a - b).abs() <= 1e-9 * scale,
        "{what}: sweep {a:e} vs figure {b:e} (relative {:e})",
        (a - b).abs() / scale
    );
}

/// Fig. 19, 5 kg and 500 kPa: angles 25, 32, 40 deg (rows 0, 7, 15 of the map) x radii 2.5,
/// 3.5, 5 mm (columns 1, 3, 6); the inlet area follows r0 because the scenario has no
/// `setup.overrides.inlet_area_m2`.
#[test]
fn radius_and_angle_sweep_equals_the_fig19_map() {
    let spec: toml::Value = toml::from_str(
        &std::fs::read_to_string(root().join("data/scenarios/sweep_robot_fig19_map.toml")).unwrap(),
    )
    .unwrap();
    let (rows_i, cols_j) = ([0, 7, 15], [0, 2, 5]);
    let angles = axis(&spec, "fam.geometry.initial_braid_angle_rad", &rows_i);
    let radii = axis(&spec, "fam.geometry.initial_braid_radius_m", &cols_j);
    let (header, rows) = sweep(
        "fig19",
        "climbing_robot_map.toml",
        &[
            ("fam.geometry.initial_braid_angle_rad", angles.clone()),
            ("fam.geometry.initial_braid_radius_m", radii.clone()),
        ],
    );
    let (_, map) = read_csv(&root().join("data/figures/fig19/map_5kg_500kpa.csv"));
    let eff = column(&header, "efficiency[-]");
    assert_eq!(rows.len(), 9);
    let mut lifted = 0;
    for (a, &i) in rows_i.iter().enumerate() {
        // The map's first column is the angle in degrees.
        assert!((map[i][0].to_radians() - angles[a]).abs() < 1e-12);
        for (r, &j) in cols_j.iter().enumerate() {
            let row = &rows[a * cols_j.len() + r];
            let expected = map[i][j + 1];
            lifted += usize::from(expected > 0.0);
            assert_close(
                row[eff],
                expected,
                &format!("alpha0 row {i}, r0 column {j}"),
            );
        }
    }
    // The subset must test the physics, not only robots that cannot lift.
    assert!(lifted >= 6, "only {lifted} of 9 points lift");
}

/// Fig. 10: operating pressures 500, 700, 1000 kPa (series 0, 2, 5) x angles 25, 32.5, 40 deg
/// (rows 0, 15, 30); the accumulator charge and the relief follow `setup.operating_pressure_pa`.
#[test]
fn pressure_sweep_equals_fig10() {
    let spec: toml::Value = toml::from_str(
        &std::fs::read_to_string(root().join("data/scenarios/sweep_robot_fig10_pressure.toml"))
            .unwrap(),
    )
    .unwrap();
    let (series, rows_i) = ([0, 2, 5], [0, 15, 30]);
    let pressures = axis(&spec, "setup.operating_pressure_pa", &series);
    let angles = axis(&spec, "fam.geometry.initial_braid_angle_rad", &rows_i);
    let (header, rows) = sweep(
        "fig10",
        "climbing_robot_figures.toml",
        &[
            ("setup.operating_pressure_pa", pressures.clone()),
            ("fam.geometry.initial_braid_angle_rad", angles),
        ],
    );
    let (eff_header, efficiency) = read_csv(&root().join("data/figures/fig10/efficiency.csv"));
    let (_, velocity) = read_csv(&root().join("data/figures/fig10/velocity.csv"));
    let (eff, vel) = (
        column(&header, "efficiency[-]"),
        column(&header, "average_velocity[m/s]"),
    );
    assert_eq!(rows.len(), 9);
    for (s, &k) in series.iter().enumerate() {
        assert_eq!(
            eff_header[k + 1],
            format!("efficiency_{:.0}kpa[-]", pressures[s] / 1e3)
        );
        for (a, &i) in rows_i.iter().enumerate() {
            let row = &rows[s * rows_i.len() + a];
            let what = format!("{} kPa, row {i}", pressures[s] / 1e3);
            assert!(efficiency[i][k + 1] > 0.0, "{what}: the figure point lifts");
            assert_close(
                row[eff],
                efficiency[i][k + 1],
                &format!("efficiency {what}"),
            );
            assert_close(row[vel], velocity[i][k + 1], &format!("velocity {what}"));
        }
    }
}
