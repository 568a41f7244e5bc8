//! Kinematics of the climbing robot's Hoeken-linkage leg (dissertation eqs. 23-25).
//!
//! This crate will own the four-bar position analysis, the body rise and its derivatives and
//! the muscle moment arm. It holds no model yet: the work is tracked by the climbing-robot issue.
