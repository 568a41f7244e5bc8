//! Fit a fluidic artificial muscle to your measurements: the force and strain correction
//! factors (γ_F, k_ε; dissertation eqs. 9–11), the braid friction (f_s, f_k, ẋ_s; eqs. 12–14,
//! with either contact-surface reading) and the elastic bladder (modulus, thickness, hoop
//! prestrain; reconstruction model E1), in any combination, from quasi-static rows of gauge
//! pressure, contraction and force (and contraction rate for friction).
//!
//! | step | item |
//! |---|---|
//! | read the CSV (units in the header) | [`Measurements::from_csv`] |
//! | name the parameters | [`FitParam`], [`FitParam::parse_list`] |
//! | least squares, covariance, identifiability | [`fit`] → [`Fit`] |
//! | the model and its analytic Jacobian | [`model_force_n`] (module `model`) |
//! | synthetic data from a known muscle | [`synthetic`], [`SyntheticPlan`] |
//!
//! The fit minimises `Σ (F_measured − F_model)²` (unweighted: one force noise for every row)
//! with Levenberg-Marquardt (the `levenberg-marquardt` crate) inside the validators' bounds,
//! with analytic derivatives of the force laws. At the optimum the covariance is
//! `s² (JᵀJ)⁻¹`, `s² = Σ r² / (m − n)`, and the standard errors are its diagonal's roots: the
//! linearised least-squares errors, valid when the noise is independent, of one variance and
//! small enough that the model is near-linear over a few standard errors. A Jacobian that is
//! rank-deficient (relative singular value of the column-scaled Jacobian below 1e-7) is the
//! error [`FitError::NotIdentifiable`], naming the parameters the data cannot separate: the
//! bladder's modulus and thickness, for one, enter the model only as their product.
//!
//! Library crates read no files: the caller passes CSV text and parsed parameters.
//!
//! # Example
//!
//! ```
//! use fam_model::{Fam, FamParams};
//! use muscle_fit::{FitOptions, FitParam, SyntheticPlan, fit, synthetic};
//!
//! let json = r#"{
//!   "geometry": { "initial_length_m": 0.165, "initial_braid_radius_m": 0.003225,
//!                 "initial_braid_angle_rad": 0.5235987755982988 },
//!   "force_law": { "kind": "corrected", "force_correction": 0.97, "strain_correction": 1.57 }
//! }"#;
//! let truth: FamParams = serde_json::from_str(json)?;
//! let plan = SyntheticPlan {
//!     pressures_pa: vec![200e3, 400e3, 600e3],
//!     points_per_pressure: 12,
//!     strain_fraction: 0.9,
//!     rates_m_per_s: vec![],
//!     force_noise_sd_n: 0.2,
//!     seed: 7,
//! };
//! let data = synthetic(&Fam::new(truth.clone())?, &plan)?;
//! let mut start = truth.clone();
//! start.force_law = fam_model::ForceLawParams::Ideal;
//! let options = FitOptions {
//!     parameters: FitParam::parse_list("gamma_f,k_eps")?,
//!     contact_surface: None,
//! };
//! let result = fit(&start, &data, &options)?;
//! let gamma = &result.estimates[0];
//! assert!((gamma.value - 0.97).abs() < 4.0 * gamma.standard_error);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(rustdoc::broken_intra_doc_links)]

mod data;
mod error;
mod fit;
mod model;
mod param;
mod solve;
mod synthetic;

pub use data::{MIN_ROWS, Measurement, Measurements};
pub use error::{DataError, FitError};
pub use fit::{Estimate, Fit, FitOptions, VolumeCheck, fit, prepare, with_error};
pub use model::model_force_n;
pub use param::{DEFAULT_FRICTION, FitParam};
pub use solve::{NULL_SHARE, PHI_MAX, RANK_TOLERANCE};
pub use synthetic::{Gaussian, SyntheticPlan, synthetic};
