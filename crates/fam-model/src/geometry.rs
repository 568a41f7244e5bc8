//! Braided-sleeve geometry: length, radius, braid angle and enclosed volume as functions of
//! contraction strain (dissertation eqs. 2–5 and 15–16).
//!
//! Inextensible fibres of length `b = l0 / cos α0` wound `n` turns give
//! `L = b cos α` and `R = b sin α / (2π n)`, hence (eqs. 2–3)
//!
//! ```text
//! cos α = (1 − ε) cos α0,      sin α = sqrt(1 − (1 − ε)² cos² α0),
//! L = l0 (1 − ε),              R = r0 sin α / sin α0,
//! ```
//!
//! with the contraction strain `ε = x / l0` (positive when the muscle shortens). The enclosed
//! volume `V = π R² L` is (eq. 4, and eq. 15 in terms of `x`)
//!
//! ```text
//! V(ε)     = π r0² l0 (1 − ε) [1 − (1 − ε)² cos² α0] / sin² α0
//! dV/dε    = π r0² l0 [3 (1 − ε)² cos² α0 − 1] / sin² α0          (eq. 5; eq. 16 is dV/dt = dV/dε · ẋ / l0)
//! d²V/dε²  = −6 π r0² l0 (1 − ε) cot² α0
//! ```
//!
//! The geometry is defined for `1 − 1/cos α0 < ε < 1` (braid angle strictly between 0 and 90°).

use serde::{Deserialize, Serialize};
use sim_core::limits;
use sim_core::{EvalError, ParamError, validate};
use std::f64::consts::PI;

/// The largest initial braid angle for which a muscle can contract, `atan(√2)` ≈ 54.7356° \[rad\].
///
/// Above it `dV/dε < 0` at rest, so pressure lengthens the muscle instead of shortening it.
pub const MAX_CONTRACTILE_BRAID_ANGLE_RAD: f64 = 0.955_316_618_124_509_3;

/// Rest geometry of a muscle's braided sleeve, as written in a parameter file (SI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeometryParams {
    /// Initial (rest) length $l_0$ \[m\].
    pub initial_length_m: f64,
    /// Initial braid radius $r_0$ \[m\].
    pub initial_braid_radius_m: f64,
    /// Initial braid angle $\alpha_0$, measured from the muscle axis \[rad\].
    pub initial_braid_angle_rad: f64,
}

/// Validated braided-sleeve geometry with its derived constants.
///
/// Invariant: `l0 > 0`, `r0 > 0`, `0 < α0 < atan(√2)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FamGeometry {
    params: GeometryParams,
    cos_alpha0: f64,
    sin_alpha0: f64,
    /// `π r0²` \[m²\].
    rest_area_m2: f64,
}

impl FamGeometry {
    /// Validates the rest geometry.
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] naming `initial_length_m`, `initial_braid_radius_m` (not
    /// finite and positive) or `initial_braid_angle_rad` (not in `(0, atan √2)`).
    pub fn new(params: GeometryParams) -> Result<FamGeometry, ParamError> {
        validate::within(
            "initial_length_m",
            params.initial_length_m,
            limits::LENGTH_M,
        )?;
        let r0 = validate::within(
            "initial_braid_radius_m",
            params.initial_braid_radius_m,
            limits::LENGTH_M,
        )?;
        let alpha0 = validate::in_open(
            "initial_braid_angle_rad",
            params.initial_braid_angle_rad,
            0.0,
            MAX_CONTRACTILE_BRAID_ANGLE_RAD,
        )?;
        Ok(FamGeometry {
            params,
            cos_alpha0: alpha0.cos(),
            sin_alpha0: alpha0.sin(),
            rest_area_m2: PI * r0 * r0,
        })
    }

    /// The parameters this geometry was built from.
    pub fn params(&self) -> &GeometryParams {
        &self.params
    }

    /// Initial length $l_0$ \[m\].
    pub fn initial_length_m(&self) -> f64 {
        self.params.initial_length_m
    }

    /// Initial braid radius $r_0$ \[m\].
    pub fn initial_braid_radius_m(&self) -> f64 {
        self.params.initial_braid_radius_m
    }

    /// Initial braid angle $\alpha_0$ \[rad\].
    pub fn initial_braid_angle_rad(&self) -> f64 {
        self.params.initial_braid_angle_rad
    }

    /// Rest cross-section $\pi r_0^2$ \[m²\], the area the ideal force law multiplies the pressure by.
    pub fn rest_area_m2(&self) -> f64 {
        self.rest_area_m2
    }

    /// Rest lateral surface $2\pi r_0 l_0$ \[m²\].
    pub fn rest_lateral_area_m2(&self) -> f64 {
        2.0 * PI * self.params.initial_braid_radius_m * self.params.initial_length_m
    }

    /// The Tondu–Lopez coefficients $a = 3/\tan^2\alpha_0$ and $b = 1/\sin^2\alpha_0$ [-] of
    /// eqs. 6–8.
    pub fn force_coefficients(&self) -> (f64, f64) {
        let b = 1.0 / (self.sin_alpha0 * self.sin_alpha0);
        let a = 3.0 * self.cos_alpha0 * self.cos_alpha0 * b;
        (a, b)
    }

    /// Strain at which the ideal muscle's force vanishes, $1 - 1/(\sqrt3\cos\alpha_0)$ [-]
    /// (braid angle 54.7°, where `dV/dε = 0`).
    pub fn ideal_free_strain(&self) -> f64 {
        1.0 - 1.0 / (3.0_f64.sqrt() * self.cos_alpha0)
    }

    /// The open strain interval `(1 − 1/cos α0, 1)` on which the geometry is defined [-].
    pub fn strain_domain(&self) -> (f64, f64) {
        (1.0 - 1.0 / self.cos_alpha0, 1.0)
    }

    /// Checks that `strain` lies strictly inside [`FamGeometry::strain_domain`].
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a strain outside the domain or NaN.
    pub fn check_strain(&self, strain: f64) -> Result<f64, EvalError> {
        let (lo, hi) = self.strain_domain();
        // The braid angle reaches 0 or 90° at the ends, where the radius or length vanishes.
        let margin = 1e-12;
        validate::domain("fam_geometry", "strain", strain, lo + margin, hi - margin)
    }

    /// Current length $L = l_0 (1-\varepsilon)$ \[m\] (eq. 2).
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a strain outside the domain.
    pub fn length_m(&self, strain: f64) -> Result<f64, EvalError> {
        let eps = self.check_strain(strain)?;
        Ok(self.params.initial_length_m * (1.0 - eps))
    }

    /// Current braid angle $\alpha = \arccos[(1-\varepsilon)\cos\alpha_0]$ \[rad\] (eq. 2).
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a strain outside the domain.
    pub fn braid_angle_rad(&self, strain: f64) -> Result<f64, EvalError> {
        let eps = self.check_strain(strain)?;
        Ok(((1.0 - eps) * self.cos_alpha0).acos())
    }

    /// Current braid radius $R = r_0 \sin\alpha / \sin\alpha_0$ \[m\] (eq. 3).
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a strain outside the domain.
    pub fn radius_m(&self, strain: f64) -> Result<f64, EvalError> {
        let eps = self.check_strain(strain)?;
        Ok(self.params.initial_braid_radius_m * self.sin_alpha(eps) / self.sin_alpha0)
    }

    /// Enclosed volume `V(ε)` and its first two strain derivatives (eqs. 4–5, 15–16).
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a strain outside the domain.
    pub fn volume(&self, strain: f64) -> Result<Volume, EvalError> {
        let eps = self.check_strain(strain)?;
        let k =
            self.rest_area_m2 * self.params.initial_length_m / (self.sin_alpha0 * self.sin_alpha0);
        let s = 1.0 - eps;
        let c2 = self.cos_alpha0 * self.cos_alpha0;
        Ok(Volume {
            volume_m3: k * s * (1.0 - s * s * c2),
            dvolume_dstrain_m3: k * (3.0 * s * s * c2 - 1.0),
            d2volume_dstrain2_m3: -6.0 * k * s * c2,
        })
    }

    /// `sin α` at a strain already checked to lie in the domain.
    pub(crate) fn sin_alpha(&self, eps: f64) -> f64 {
        let c = (1.0 - eps) * self.cos_alpha0;
        (1.0 - c * c).sqrt()
    }

    /// `cos α0`, for the sibling modules' closed forms.
    pub(crate) fn cos_alpha0(&self) -> f64 {
        self.cos_alpha0
    }

    /// `sin α0`, for the sibling modules' closed forms.
    pub(crate) fn sin_alpha0(&self) -> f64 {
        self.sin_alpha0
    }
}

/// Enclosed volume of the sleeve and its strain derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Volume {
    /// Volume $V$ \[m³\].
    pub volume_m3: f64,
    /// $dV/d\varepsilon$ \[m³\]; divide by `l0` for $dV/dx$ \[m²\].
    pub dvolume_dstrain_m3: f64,
    /// $d^2V/d\varepsilon^2$ \[m³\].
    pub d2volume_dstrain2_m3: f64,
}
