//! Integration tests of `dc-motor`: properties (Jacobian, power balance, JSON round trip) over
//! random valid motors, closed-form reference values for the Table 3 motor, and error cases.
#![allow(clippy::unwrap_used)]

mod errors;
mod properties;
mod reference;

use dc_motor::{DcMotor, DcMotorParams};

/// The Table 3 parameter file, as shipped in `data/params/`.
pub(crate) const TABLE3_JSON: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/params/table3_motor.json"
));

pub(crate) fn table3() -> DcMotor {
    DcMotor::from_json(TABLE3_JSON).unwrap()
}

pub(crate) fn table3_params() -> DcMotorParams {
    DcMotorParams::from_json(TABLE3_JSON).unwrap()
}
