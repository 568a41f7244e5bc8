//! Working-fluid properties (water, incompressible; dissertation §II hydraulic model).

use serde::{Deserialize, Serialize};
use sim_core::limits;
use sim_core::{ParamError, validate};

/// Properties of the working fluid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidParams {
    /// Density $\rho$ [kg/m³] (water at 20 °C: 998).
    pub density_kg_per_m3: f64,
}

/// A validated incompressible fluid. Build it with [`Fluid::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct Fluid {
    params: FluidParams,
}

impl Fluid {
    /// Validates the fluid.
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] naming `density_kg_per_m3` when it is not finite and `> 0`.
    pub fn new(params: FluidParams) -> Result<Fluid, ParamError> {
        validate::within(
            "density_kg_per_m3",
            params.density_kg_per_m3,
            limits::DENSITY_KG_PER_M3,
        )?;
        Ok(Fluid { params })
    }

    /// The validated parameters.
    pub fn params(&self) -> &FluidParams {
        &self.params
    }

    /// Density $\rho$ [kg/m³].
    pub fn density_kg_per_m3(&self) -> f64 {
        self.params.density_kg_per_m3
    }
}
