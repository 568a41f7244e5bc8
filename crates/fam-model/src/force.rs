//! Force laws of one muscle behind one trait: the ideal virtual-work force (eq. 6) and the
//! corrected force with force and strain correction factors (eqs. 9–11).
//!
//! The elastic-bladder law lives in [`crate::bladder`]. Every law returns the force together with
//! its partial derivatives in strain and pressure ([`ForceEval`]), because the coupled
//! simulations need them for their Jacobians.

use crate::geometry::FamGeometry;
use sim_core::limits;
use sim_core::{EvalError, ParamError, validate};

/// Axial (contraction) force of a muscle and its partial derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceEval {
    /// Contraction force $F$ \[N\], positive when the muscle pulls.
    pub force_n: f64,
    /// $\partial F/\partial\varepsilon$ \[N\] (divide by `l0` for $\partial F/\partial x$ [N/m]).
    pub dforce_dstrain_n: f64,
    /// $\partial F/\partial P$ [N/Pa = m²].
    pub dforce_dpressure_m2: f64,
}

/// A static force law `F(ε, P)` of one muscle.
///
/// `strain` is the contraction strain `ε = x/l0` [-] and `gauge_pressure_pa` the pressure in the
/// muscle above ambient \[Pa\].
pub trait ForceLaw {
    /// The sleeve geometry the law is built on.
    fn geometry(&self) -> &FamGeometry;

    /// Force and partial derivatives at `(strain, gauge_pressure_pa)`.
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] when the strain is outside the geometry's domain or the
    /// pressure is negative or not finite.
    fn evaluate(&self, strain: f64, gauge_pressure_pa: f64) -> Result<ForceEval, EvalError>;

    /// Force alone \[N\]; see [`ForceLaw::evaluate`].
    ///
    /// # Errors
    /// As [`ForceLaw::evaluate`].
    fn force_n(&self, strain: f64, gauge_pressure_pa: f64) -> Result<f64, EvalError> {
        Ok(self.evaluate(strain, gauge_pressure_pa)?.force_n)
    }
}

/// Checks a gauge pressure: finite and not negative (a braided muscle cannot push).
///
/// # Errors
/// [`EvalError::OutOfDomain`] naming `gauge_pressure_pa`.
pub fn check_pressure(gauge_pressure_pa: f64) -> Result<f64, EvalError> {
    validate::domain(
        "fam_force",
        "gauge_pressure_pa",
        gauge_pressure_pa,
        0.0,
        f64::MAX,
    )
}

/// The ideal, lossless McKibben force from virtual work `P dV = F dx` (eqs. 1, 6–8):
///
/// ```text
/// F = P π r0² [a (1 − ε)² − b],   a = 3 / tan² α0,   b = 1 / sin² α0
/// ```
///
/// It equals `P · dV/dx` exactly, so the ideal actuator efficiency is 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdealForce {
    geometry: FamGeometry,
}

impl IdealForce {
    /// The ideal law on this geometry.
    pub fn new(geometry: FamGeometry) -> IdealForce {
        IdealForce { geometry }
    }
}

impl ForceLaw for IdealForce {
    fn geometry(&self) -> &FamGeometry {
        &self.geometry
    }

    fn evaluate(&self, strain: f64, gauge_pressure_pa: f64) -> Result<ForceEval, EvalError> {
        corrected_evaluate(&self.geometry, 1.0, 1.0, strain, gauge_pressure_pa)
    }
}

/// Correction factors of the corrected force law, as written in a parameter file.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CorrectionParams {
    /// Force (blocked-force) correction factor $\gamma_F$ [-] (eq. 10; Table 3: 0.97).
    pub force_correction: f64,
    /// Strain correction factor $k_\varepsilon$ [-] (eq. 11; Table 3: 1.57).
    pub strain_correction: f64,
}

/// The corrected muscle force of Tondu's form with Meller's correction factors (eq. 9):
///
/// ```text
/// F = γ_F P π r0² [a (1 − k_ε ε)² − b]
/// γ_F = F_bl,measured / (π r0² P (a − b))                      (eq. 10)
/// k_ε = (1 − 1/(√3 cos α0)) / ε_free,measured                  (eq. 11)
/// ```
///
/// The fluid volume still follows the ideal geometry (eqs. 15–16).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CorrectedForce {
    geometry: FamGeometry,
    corrections: CorrectionParams,
}

impl CorrectedForce {
    /// The corrected law from its two factors.
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] for a factor that is not finite and positive.
    pub fn new(
        geometry: FamGeometry,
        corrections: CorrectionParams,
    ) -> Result<CorrectedForce, ParamError> {
        validate::within(
            "force_correction",
            corrections.force_correction,
            limits::RATIO,
        )?;
        validate::within(
            "strain_correction",
            corrections.strain_correction,
            limits::RATIO,
        )?;
        Ok(CorrectedForce {
            geometry,
            corrections,
        })
    }

    /// The corrected law whose blocked force and free strain at `gauge_pressure_pa` equal the
    /// measured ones (eqs. 10–11).
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] for a non-positive or non-finite measurement or pressure.
    pub fn from_measurement(
        geometry: FamGeometry,
        measured: &MeasuredPerformance,
    ) -> Result<CorrectedForce, ParamError> {
        let f_bl = validate::within("blocked_force_n", measured.blocked_force_n, limits::FORCE_N)?;
        let eps_free = validate::in_open("free_strain", measured.free_strain, 0.0, 1.0)?;
        let p = validate::within(
            "gauge_pressure_pa",
            measured.gauge_pressure_pa,
            limits::PRESSURE_PA,
        )?;
        let (a, b) = geometry.force_coefficients();
        CorrectedForce::new(
            geometry,
            CorrectionParams {
                force_correction: f_bl / (geometry.rest_area_m2() * p * (a - b)),
                strain_correction: geometry.ideal_free_strain() / eps_free,
            },
        )
    }

    /// The correction factors.
    pub fn corrections(&self) -> &CorrectionParams {
        &self.corrections
    }
}

impl ForceLaw for CorrectedForce {
    fn geometry(&self) -> &FamGeometry {
        &self.geometry
    }

    fn evaluate(&self, strain: f64, gauge_pressure_pa: f64) -> Result<ForceEval, EvalError> {
        corrected_evaluate(
            &self.geometry,
            self.corrections.force_correction,
            self.corrections.strain_correction,
            strain,
            gauge_pressure_pa,
        )
    }
}

/// A measured blocked force and free strain at one pressure, from which the correction factors
/// follow (eqs. 10–11).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasuredPerformance {
    /// Measured blocked force $F_{bl}$ \[N\].
    pub blocked_force_n: f64,
    /// Measured free strain $\varepsilon_{max}$ [-].
    pub free_strain: f64,
    /// Gauge pressure of the measurement \[Pa\].
    pub gauge_pressure_pa: f64,
}

/// `γ P π r0² [a (1 − k ε)² − b]` and its partials; the ideal law is `γ = k = 1`.
fn corrected_evaluate(
    g: &FamGeometry,
    gamma: f64,
    k: f64,
    strain: f64,
    gauge_pressure_pa: f64,
) -> Result<ForceEval, EvalError> {
    let eps = g.check_strain(strain)?;
    let p = check_pressure(gauge_pressure_pa)?;
    let (a, b) = g.force_coefficients();
    let s = 1.0 - k * eps;
    let area = gamma * g.rest_area_m2();
    let shape = a * s * s - b;
    Ok(ForceEval {
        force_n: area * p * shape,
        dforce_dstrain_n: area * p * (-2.0 * a * k * s),
        dforce_dpressure_m2: area * shape,
    })
}
