//! Reusable discrete logic ([`crate::scenario::Component`]s), each usable in any scenario over
//! an assembly that has the states and inputs it names:
//!
//! - [`AccumulatorLimits`]: stop a run when the accumulator runs empty or full;
//! - [`PressureSwitchControl`]: intermittent pumping, the motor voltage through a hysteresis
//!   pressure switch;
//! - [`Schedule`]: a piecewise-constant external input (a constant voltage, a valve schedule,
//!   a demand profile), its edges as time events.
//!
//! The scenario-specific components live with their scenario: the climbing robot's gait
//! ([`crate::robot::gait`]) and the Chapter IV rest stop and recruitment ladder
//! ([`crate::tracking`]).

mod accumulator_limits;
mod pressure_switch;
mod schedule;

pub use accumulator_limits::AccumulatorLimits;
pub use pressure_switch::PressureSwitchControl;
pub use schedule::Schedule;
