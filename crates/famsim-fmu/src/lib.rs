//! The binary of famsim's FMI 2.0 FMUs (`famsim fmu`, README "FMU export"): a shared library
//! exporting the `fmi2*` functions, packed by `famsim fmu` as
//! `binaries/linux64/<identifier>.so` beside `modelDescription.xml` and `resources/`.
//!
//! One binary serves both FMUs: at `fmi2Instantiate` it reads `resources/famsim_fmu.json`
//! (a [`famsim::fmu::Spec`]: the file's tree, the inputs and outputs chosen) and becomes a
//! co-simulation of a system file (module `cosim`) or the model exchange of one muscle (module
//! `muscle`). Module `instance` is the FMI state machine in safe Rust; module `ffi` is the C
//! interface, the crate's only unsafe code, with its safety argument; no panic crosses it.

#![cfg_attr(test, allow(clippy::unwrap_used))]

mod cosim;
pub mod ffi;
mod instance;
mod muscle;
