//! Brushed DC motor that drives the pump (dissertation eqs. 20-21).
//!
//! This crate will own the armature circuit and rotor dynamics, the steady-state solver and the
//! motor's power flows. It holds no model yet: the work is tracked by the supply issue.
