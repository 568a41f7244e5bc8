//! Bundles of fluidic artificial muscles (dissertation Chapters III and IV).
//!
//! This crate will own passive and active variable recruitment and the single equivalent motor
//! unit. It holds no model yet: the work is tracked by the recruitment issue.
