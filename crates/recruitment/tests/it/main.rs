//! Integration tests of recruitment: closed-form and published-claim checks, properties over
//! random valid bundles, and errors.
#![allow(clippy::unwrap_used)]

mod errors;
mod maps;
mod properties;
mod reference;
mod semu_sizing;

use fam_model::{BladderParams, FamParams, ForceLawParams, GeometryParams, StrainEnergyKind};
use recruitment::{Bundle, BundleParams, LagModel, UnitParams};

/// Source pressure of the Chapter III bundles \[Pa\].
pub(crate) const SOURCE_PA: f64 = 450e3;

/// An elastic-bladder muscle (Hookean, ν = 0.5).
pub(crate) fn muscle(
    l0: f64,
    r0: f64,
    alpha0_deg: f64,
    thickness_m: f64,
    youngs_pa: f64,
    prestrain: f64,
) -> FamParams {
    FamParams {
        geometry: GeometryParams {
            initial_length_m: l0,
            initial_braid_radius_m: r0,
            initial_braid_angle_rad: alpha0_deg.to_radians(),
        },
        force_law: ForceLawParams::ElasticBladder(BladderParams {
            thickness_m,
            youngs_modulus_pa: youngs_pa,
            poisson_ratio: 0.5,
            hoop_prestrain: prestrain,
            strain_energy: StrainEnergyKind::Hookean,
        }),
        friction: None,
    }
}

/// The Chapter III 6 mm muscle with bladder thickness `t` \[m\].
pub(crate) fn ch3_muscle(t: f64) -> FamParams {
    muscle(0.1, 0.006, 25.0, t, 1.5e6, 0.15)
}

/// A bundle of `(name, count, muscle)` units.
pub(crate) fn bundle_of(units: Vec<(&str, u32, FamParams)>, lag_model: LagModel) -> Bundle {
    Bundle::new(BundleParams {
        units: units
            .into_iter()
            .map(|(name, muscle_count, muscle)| UnitParams {
                name: name.into(),
                muscle_count,
                muscle,
            })
            .collect(),
        lag_model,
        resistive_force: None,
    })
    .unwrap()
}

/// The committed Chapter III PVR bundle.
pub(crate) fn ch3_bundle() -> Bundle {
    let path = format!(
        "{}/../../data/params/ch3_pvr_bundle.json",
        env!("CARGO_MANIFEST_DIR")
    );
    Bundle::from_json(&std::fs::read_to_string(&path).unwrap()).unwrap()
}
