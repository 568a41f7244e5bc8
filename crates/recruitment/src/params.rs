//! Parameter structs of a bundle, the `params` object of a `data/params/ch3_*bundle*.json` file.

use fam_model::FamParams;
use serde::{Deserialize, Serialize};

/// A bundle of motor units in mechanical parallel, as written in a parameter file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BundleParams {
    /// The motor units, in any order (recruitment order follows their threshold pressures).
    pub units: Vec<UnitParams>,
    /// How a pressurised unit held past its own free strain behaves (see [`LagModel`]).
    pub lag_model: LagModel,
    /// Resistive force of slack or unpressurised muscles compressed past their free strain
    /// (Kim, Mazzoleni & Bryant 2021 style); absent (the default) for the Chapter III model,
    /// which neglects it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resistive_force: Option<ResistiveParams>,
}

/// One motor unit: one or more identical muscles pressurised together.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UnitParams {
    /// Name of the unit (`"ltpmu"`, `"htpmu"`), unique in its bundle.
    pub name: String,
    /// Number of identical muscles in the unit [-], at least 1.
    pub muscle_count: u32,
    /// The muscle design; its force law must be `elastic_bladder` (a threshold pressure is what
    /// recruitment is made of).
    pub muscle: FamParams,
}

/// The behaviour of a unit above its threshold pressure but held by the bundle at a strain
/// beyond its own free strain (the lag regime). See the crate docs for the reasoning.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LagModel {
    /// The braid of a unit held past its free strain is slack: the unit makes no force, and its
    /// bladder inflates to the state of its own free contraction at that pressure, consuming
    /// fluid. The braid bears again once the pressure reaches the lag pressure
    /// `P_lag(ε)`. Force, fluid volume and stored energy are continuous in pressure and strain.
    /// The recommended model.
    SlackBraid,
    /// fam-model's elastic-bladder rule unchanged: the unit is in contact at and above its
    /// threshold at any strain and resists (negative force) past its free strain. Force and
    /// volume jump at the threshold when the strain is not zero; kept for comparison.
    ContactAtThreshold,
}

/// A post-buckling resistive force of a slack or unpressurised muscle compressed (contracted)
/// past its own free strain, per muscle:
/// `F_res = −min(k (ε − ε_own), F_buckle)` for `ε > ε_own`, where `ε_own` is the unit's own
/// free strain at its pressure (0 below threshold).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResistiveParams {
    /// Pre-buckling stiffness $k = -\partial F_{res}/\partial\varepsilon$ \[N\] (per unit strain).
    pub stiffness_n: f64,
    /// Post-buckling plateau force $F_{buckle}$ \[N\].
    pub buckling_force_n: f64,
}
