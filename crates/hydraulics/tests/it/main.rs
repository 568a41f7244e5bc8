//! Integration tests of `hydraulics`: properties (Jacobians, power balance, JSON round trip)
//! over random valid components, closed-form references, limits and error cases.
#![allow(clippy::unwrap_used)]

mod errors;
mod junction;
mod properties;
mod reference;
mod variable_pump;

use hydraulics::{Supply, SupplyParams};

/// The Table 3 supply parameter file, as shipped in `data/params/`.
pub(crate) const TABLE3_JSON: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/params/table3_supply.json"
));

/// The literal-eq.-17 variant (gas law on gauge pressure).
pub(crate) const LITERAL_JSON: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/params/table3_supply_literal_eq17.json"
));

pub(crate) fn table3() -> Supply {
    Supply::from_json(TABLE3_JSON).unwrap()
}

pub(crate) fn table3_params() -> SupplyParams {
    SupplyParams::from_json(TABLE3_JSON).unwrap()
}
