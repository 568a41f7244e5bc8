//! A famsim sweep over a derived coupling's source runs exactly the model the figures run
//! (issue 14, "Done when"): a two-axis sweep over r0 and α0 of the climbing robot at 5 kg and
//! 500 kPa equals the Fig. 19 map, and a sweep over the operating pressure equals Fig. 10,
//! value for value.
//!
//! Both run the committed sweep specs of `data/scenarios/` over their full grids (96 and 186
//! ten-step robot runs, seconds on two cores). The tolerance is 1e-9 relative, the figures'
//! own `--check` tolerance: the sweep and the figure build the same model from the
//! same doubles, so only a different model (an underived inlet area or relief pressure moves
//! the efficiency by 1e-6 or more) can break it.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::process::Command;

use common::{read_csv, root, scratch};

/// Runs the committed sweep spec `spec` (in `data/scenarios/`) and returns the header and rows
/// of its `sweep.csv`.
fn sweep(name: &str, spec: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let dir = scratch(name);
    let out = dir.join("out");
    let spec_file = root().join("data/scenarios").join(spec);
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

/// Fig. 19, 5 kg and 500 kPa: the committed spec's full grid (16 angles x 6 radii, first axis
/// slowest); the inlet area follows r0 because the scenario has no
/// `setup.overrides.inlet_area_m2`.
#[test]
fn radius_and_angle_sweep_equals_the_fig19_map() {
    let (header, rows) = sweep("fig19", "sweep_robot_fig19_map.toml");
    let (map_header, map) = read_csv(&root().join("data/figures/fig19/map_5kg_500kpa.csv"));
    let (alpha, r0, eff) = (
        column(&header, "fam.geometry.initial_braid_angle_rad"),
        column(&header, "fam.geometry.initial_braid_radius_m"),
        column(&header, "efficiency[-]"),
    );
    // After the angle, each radius has its efficiency column and its status column.
    let n_r = (map_header.len() - 1) / 2;
    assert_eq!(rows.len(), map.len() * n_r);
    let mut lifted = 0;
    for (i, map_row) in map.iter().enumerate() {
        for j in 0..n_r {
            let row = &rows[i * n_r + j];
            // The map's first column is the angle in degrees, its headers name r0 in mm.
            assert!((map_row[0].to_radians() - row[alpha]).abs() < 1e-12);
            let mm = format!("{:.2}", row[r0] * 1e3).replace('.', "p");
            let (value, status) = (1 + 2 * j, 2 + 2 * j);
            assert_eq!(map_header[value], format!("efficiency_r0_{mm}mm[-]"));
            assert_eq!(
                map_header[status],
                format!("efficiency_r0_{mm}mm_status[-]")
            );
            // Every climb of this map completes or cannot lift, so each is defined.
            assert_eq!(map_row[status], 0.0, "alpha0 row {i}, r0 column {j}");
            lifted += usize::from(map_row[value] > 0.0);
            assert_close(
                row[eff],
                map_row[value],
                &format!("alpha0 row {i}, r0 column {j}"),
            );
        }
    }
    // The grid must test the physics, not only robots that cannot lift.
    assert!(
        lifted > rows.len() / 2,
        "only {lifted} of {} points lift",
        rows.len()
    );
}

/// Fig. 10: the committed spec's full grid (6 operating pressures x 31 angles); the
/// accumulator charge and the relief follow `setup.operating_pressure_pa`.
#[test]
fn pressure_sweep_equals_fig10() {
    let (header, rows) = sweep("fig10", "sweep_robot_fig10_pressure.toml");
    let (eff_header, efficiency) = read_csv(&root().join("data/figures/fig10/efficiency.csv"));
    let (_, velocity) = read_csv(&root().join("data/figures/fig10/velocity.csv"));
    let (p_op, alpha, eff, vel) = (
        column(&header, "setup.operating_pressure_pa"),
        column(&header, "fam.geometry.initial_braid_angle_rad"),
        column(&header, "efficiency[-]"),
        column(&header, "average_velocity[m/s]"),
    );
    let n_a = efficiency.len();
    assert_eq!(rows.len(), n_a * (eff_header.len() - 1));
    let mut lifted = 0;
    for (s, row_block) in rows.chunks(n_a).enumerate() {
        assert_eq!(
            eff_header[s + 1],
            format!("efficiency_{:.0}kpa[-]", row_block[0][p_op] / 1e3)
        );
        for (i, row) in row_block.iter().enumerate() {
            assert!((efficiency[i][0].to_radians() - row[alpha]).abs() < 1e-12);
            let what = format!("{} kPa, row {i}", row[p_op] / 1e3);
            lifted += usize::from(efficiency[i][s + 1] > 0.0);
            assert_close(
                row[eff],
                efficiency[i][s + 1],
                &format!("efficiency {what}"),
            );
            assert_close(row[vel], velocity[i][s + 1], &format!("velocity {what}"));
        }
    }
    assert!(
        lifted > rows.len() / 2,
        "only {lifted} of {} points lift",
        rows.len()
    );
}
