//! One fluidic artificial muscle (FAM, McKibben actuator): geometry, volume, force laws, braid
//! friction, elastic bladder and actuator efficiency.
//!
//! Sources: Chapman (2018), Chapters I–II, eqs. 1–16 and 34, and
//! `shared/docs/model-reconstruction.md` §§1.1–1.5, where each equation is re-derived and tagged
//! established or assumed. SI units throughout; contraction `x ≥ 0` means shortening, the
//! strain is `ε = x / l0`, and contraction force is positive.
//!
//! | piece | equations | type or function |
//! |---|---|---|
//! | sleeve geometry, volume and its derivatives | 2–5, 15–16 | [`FamGeometry`], [`FamGeometry::volume`] |
//! | ideal virtual-work force `F = P π r0² [a(1−ε)² − b]` | 1, 6–8 | [`IdealForce`] |
//! | corrected force `F = γ_F P π r0² [a(1−k_ε ε)² − b]` | 9–11 | [`CorrectedForce`] |
//! | thin-walled elastic bladder, threshold and lag pressure | model E1 (§1.5) | [`ElasticBladderForce`], [`StrainEnergy`] |
//! | braid-on-braid friction (Stribeck-like, two contact surfaces) | 12–14 | [`BraidFriction`], [`ContactSurface`] |
//! | blocked force, free strain, actuator efficiency | 34 | [`QuasiStaticActuator`] |
//!
//! Every force law implements [`ForceLaw`], which returns the force with its partial
//! derivatives in strain and pressure ([`ForceEval`]). A muscle described by a parameter file
//! (`data/params/*fam*.json`, layout [`sim_core::ParamFile`]) is a [`Fam`].
//!
//! Domain: strains strictly inside `(1 − 1/cos α0, 1)` (braid angle between 0 and 90°),
//! gauge pressures finite and not negative; outside it every evaluation returns
//! [`sim_core::EvalError`], never NaN.
//!
//! # Example
//!
//! The Table 3 muscle of the climbing robot at its 689 kPa operating pressure:
//!
//! ```
//! use fam_model::{Fam, ForceLaw, QuasiStaticRegime};
//!
//! let json = r#"{
//!   "source": "Table 3 (example)",
//!   "params": {
//!     "geometry": { "initial_length_m": 0.165, "initial_braid_radius_m": 0.003225,
//!                   "initial_braid_angle_rad": 0.5235987755982988 },
//!     "force_law": { "kind": "corrected", "force_correction": 0.97, "strain_correction": 1.57 }
//!   }
//! }"#;
//! let fam = Fam::from_json(json)?;
//! let p = 689.0e3;
//! let blocked = fam.force_law().force_n(0.0, p)?;
//! assert!((blocked - 109.2).abs() < 0.05);
//! let free = fam.quasi_static(QuasiStaticRegime::Static).free_strain(p)?;
//! assert!((free - 0.2123).abs() < 5e-5);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(rustdoc::broken_intra_doc_links)]

mod bladder;
mod force;
mod friction;
mod geometry;
mod muscle;
mod quasi_static;

pub use bladder::{
    BladderMaterial, BladderParams, ElasticBladderForce, EnergyDensity, Hookean, NeoHookean,
    StrainEnergy, StrainEnergyKind,
};
pub use force::{
    CorrectedForce, CorrectionParams, ForceEval, ForceLaw, IdealForce, MeasuredPerformance,
    check_pressure,
};
pub use friction::{
    BraidFriction, ContactSurface, FrictionEval, FrictionParams, QuasiStaticRegime, Slip,
};
pub use geometry::{FamGeometry, GeometryParams, MAX_CONTRACTILE_BRAID_ANGLE_RAD, Volume};
pub use muscle::{Fam, FamForceLaw, FamParams, ForceLawParams};
pub use quasi_static::QuasiStaticActuator;
