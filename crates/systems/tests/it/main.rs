//! Integration tests of the systems crate: every block type through the generic checks, the
//! example system files against the built-in kinds, the named errors of bad files, and the
//! compliant volume's independence of its numerical bulk modulus.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod blocks;
mod builtin;
mod bundle;
mod bundle_lift;
mod compliance;
mod controller;
mod end_stop;
mod errors;
mod files;
mod joint;
mod joints;
mod load_force;
mod reference;
mod supply;
mod tracking;
