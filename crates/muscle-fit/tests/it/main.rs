//! Integration tests of muscle-fit: reading measurement tables, recovering known parameters
//! from synthetic data, the Table 3 muscle's printed numbers, identifiability errors and the
//! committed example table.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod data_errors;
mod example_table;
mod identifiability;
mod recovery;
mod robustness;
mod table3;

use fam_model::FamParams;

/// The Table 3 muscle's parameter file.
pub(crate) const TABLE3: &str = include_str!("../../../../data/params/table3_fam.json");
/// The Chapter III 1 mm bladder muscle's parameter file.
pub(crate) const CH3_T1MM: &str = include_str!("../../../../data/params/ch3_fam_t1mm.json");

/// The `params` of a parameter file.
pub(crate) fn params_of(file: &str) -> FamParams {
    sim_core::ParamFile::<FamParams>::from_json(file)
        .unwrap()
        .params
}
