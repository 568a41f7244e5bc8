//! Stiff hybrid ODE integration (guards, resets, time events) for famsim.
//!
//! This crate will hold the integrator trait that `coupled-sim` programs against and its diffsol
//! backend. It knows no physics. Work in progress under the integrator issue.
