//! Integration tests of the systems crate: every block type through the generic checks, the
//! example system files against the built-in kinds, the named errors of bad files, and the
//! compliant volume's independence of its numerical bulk modulus.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod blocks;
mod compliance;
mod errors;
mod files;
mod joint;
mod reference;
mod supply;
mod tracking;
