//! Writes the example measurement table `data/measurements/table3_fam_synthetic.csv`:
//! SYNTHETIC data, made by the model itself from the Table 3 muscle
//! (`data/params/table3_fam.json`: γ_F = 0.97, k_ε = 1.57) at 100–689 kPa, 13 strains per
//! pressure from rest to 95 % of the free strain, static (no contraction rate, so no braid
//! friction), with Gaussian force noise of 0.3 N (seed 2018).
//!
//! ```text
//! cargo run -p muscle-fit --example table3_synthetic > data/measurements/table3_fam_synthetic.csv
//! ```
//!
//! A test (`tests/it/example_table.rs`) checks that the committed file is what this makes.

use fam_model::Fam;
use muscle_fit::{SyntheticPlan, synthetic};

/// The Table 3 parameter file.
const TABLE3: &str = include_str!("../../../data/params/table3_fam.json");

/// The test plan of the example table.
pub(crate) fn plan() -> SyntheticPlan {
    SyntheticPlan {
        pressures_pa: vec![100e3, 250e3, 400e3, 550e3, 689e3],
        points_per_pressure: 13,
        strain_fraction: 0.95,
        rates_m_per_s: vec![],
        force_noise_sd_n: 0.3,
        seed: 2018,
    }
}

/// The example table's text: a comment saying what it is, then the CSV.
///
/// # Errors
/// A parameter or model error (none for the committed Table 3 file).
pub(crate) fn table() -> Result<String, Box<dyn std::error::Error>> {
    let fam = Fam::from_json(TABLE3)?;
    let data = synthetic(&fam, &plan())?;
    let p = plan();
    Ok(format!(
        "# SYNTHETIC measurements, not a laboratory's: made by the famsim model of the Table 3 muscle\n\
         # (data/params/table3_fam.json, gamma_F = 0.97, k_eps = 1.57) with Gaussian force noise of\n\
         # {} N (seed {}), by `cargo run -p muscle-fit --example table3_synthetic`. Static points\n\
         # (no contraction rate), gauge pressure in Pa, contraction as the strain x/l0.\n{}",
        p.force_noise_sd_n,
        p.seed,
        data.to_csv()
    ))
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    print!("{}", table()?);
    Ok(())
}
