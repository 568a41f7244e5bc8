//! Shared vocabulary of the famsim workspace.
//!
//! Every domain crate (`fam-model`, `hydraulics`, `dc-motor`, `linkage-kinematics`,
//! `recruitment`) depends on this crate and on nothing else of ours, so the pieces they have in
//! common live here and only here:
//!
//! - [`Subsystem`]: the object-safe trait of a dynamic block, `ẋ = f(t, x, u)`, `y = g(t, x, u)`,
//!   speaking `f64` slices only, so domain crates do not care which linear algebra the
//!   integrator uses (style guide P6). [`JacobianSink`] receives its partial derivatives.
//! - [`EnergyAccounting`]: the optional capability of a block that stores or converts energy;
//!   [`PowerFlows`] splits its instantaneous power into input, output and dissipation, and its
//!   [`PowerChannel`]s name the losses (and metered powers) the dissipation is made of.
//! - [`Signal`]: the name and ASCII unit of one state, input or output.
//! - [`ParamError`] (construction time, fatal) and [`EvalError`] (evaluation time, possibly
//!   recoverable by a smaller step), with the validators in [`validate`] that produce them.
//! - [`ParamFile`]: the one layout of every file in `data/params/`, `{"source": …, "params": …}`.
//! - [`units`]: the only place where non-SI numbers (degrees, kPa, psi, rpm, mm, cm³) are
//!   converted to SI.
//! - `testing` (feature `testing`): finite-difference and power-balance checks used by the
//!   property tests of every crate.
//!
//! Units: SI everywhere, unprefixed (Pa, m, m³, N, s, A, V, rad).
//!
//! # Example
//!
//! A parameter file in the shared layout, and a validator whose error names the field, its
//! value and the allowed range:
//!
//! ```
//! use serde::Deserialize;
//! use sim_core::{ParamFile, units, validate};
//!
//! #[derive(Deserialize)]
//! #[serde(deny_unknown_fields)]
//! struct Spring {
//!     stiffness_n_per_m: f64,
//! }
//!
//! let file: ParamFile<Spring> = ParamFile::from_json(
//!     r#"{ "source": "assumed: a soft return spring", "params": { "stiffness_n_per_m": -3.0 } }"#,
//! )?;
//! let error = validate::positive("stiffness_n_per_m", file.params.stiffness_n_per_m)
//!     .expect_err("a negative stiffness is refused");
//! assert!(error.to_string().contains("stiffness_n_per_m"));
//!
//! // Non-SI numbers become SI in one place.
//! assert_eq!(689.0 * units::KPA, 689_000.0);
//! # Ok::<(), sim_core::ParamError>(())
//! ```
#![warn(rustdoc::broken_intra_doc_links)]

mod error;
pub mod limits;
mod param_file;
mod subsystem;
#[cfg(feature = "testing")]
pub mod testing;
pub mod units;
pub mod validate;

pub use error::{Bound, EvalError, ParamError, Range, Readable};
pub use param_file::ParamFile;
pub use subsystem::{
    ChannelKind, EnergyAccounting, JacobianSink, PowerChannel, PowerFlows, Signal, Subsystem,
};
