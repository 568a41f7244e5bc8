//! Assembly of subsystems into one stiff hybrid ODE, and the dissertation's scenarios.
//!
//! This crate will wire `sim-core` subsystems together and hand the result to the hybrid
//! integrator. It holds no scenario yet: the work is tracked by the supply and climbing-robot
//! issues.
