//! Integration tests of coupled-sim.
#![allow(clippy::unwrap_used)]

mod assembly;
#[cfg(feature = "cvode")]
mod backends;
mod hybrid;
mod periodic;
mod robot;
mod scenario;
mod study;
mod supply;
mod toys;
mod tracking;
