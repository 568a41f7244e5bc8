//! Integration tests of fam-model: published numbers, closed forms, properties and errors.
#![allow(clippy::unwrap_used)]

mod errors;
mod properties;
mod reference;

use fam_model::{
    BladderParams, ElasticBladderForce, FamGeometry, GeometryParams, StrainEnergyKind,
};

/// Degrees to radians.
pub(crate) fn deg(value: f64) -> f64 {
    value.to_radians()
}

/// A geometry from length, radius \[m\] and braid angle [deg].
pub(crate) fn geometry(l0: f64, r0: f64, alpha0_deg: f64) -> FamGeometry {
    FamGeometry::new(GeometryParams {
        initial_length_m: l0,
        initial_braid_radius_m: r0,
        initial_braid_angle_rad: deg(alpha0_deg),
    })
    .unwrap()
}

/// The Chapter III elastic muscle (r0 = 6 mm, l0 = 0.1 m, E = 1.5 MPa, ν = 0.5).
pub(crate) fn elastic(
    alpha0_deg: f64,
    thickness_m: f64,
    prestrain: f64,
    law: StrainEnergyKind,
) -> ElasticBladderForce {
    let bladder = BladderParams {
        thickness_m,
        youngs_modulus_pa: 1.5e6,
        poisson_ratio: 0.5,
        hoop_prestrain: prestrain,
        strain_energy: law,
    };
    ElasticBladderForce::new(
        geometry(0.10, 0.006, alpha0_deg),
        bladder.material().unwrap(),
        thickness_m,
        prestrain,
    )
    .unwrap()
}

/// The committed parameter file `data/params/<name>`.
pub(crate) fn param_file(name: &str) -> String {
    let path = format!("{}/../../data/params/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}
