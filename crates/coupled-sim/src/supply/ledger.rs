//! How a supply run ended and its named energy ledger.

use hybrid_ode::Trajectory;
use hydraulics::AccumulatorLimit;
use serde::{Deserialize, Serialize};

use crate::LedgerEntry;
use crate::components::AccumulatorLimits;
use crate::scenario::ModeSlot;

/// Why a supply run ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum SupplyOutcome {
    /// The run reached its end time.
    Completed,
    /// The accumulator ran out of liquid at `t_s`; the run stopped there.
    AccumulatorEmpty {
        /// When \[s\].
        t_s: f64,
    },
    /// The gas reached its minimum volume at `t_s`; the run stopped there.
    AccumulatorFull {
        /// When \[s\].
        t_s: f64,
    },
}

impl SupplyOutcome {
    /// How a run ended whose final mode carries the [`AccumulatorLimits`] slot `limit` (a
    /// limit stops the run at the trajectory's final time).
    pub(crate) fn of(trajectory: &Trajectory, limit: ModeSlot) -> SupplyOutcome {
        match AccumulatorLimits::limit(limit, &trajectory.final_mode) {
            AccumulatorLimit::Empty => SupplyOutcome::AccumulatorEmpty {
                t_s: trajectory.final_t_s,
            },
            AccumulatorLimit::Full => SupplyOutcome::AccumulatorFull {
                t_s: trajectory.final_t_s,
            },
            AccumulatorLimit::Normal => SupplyOutcome::Completed,
        }
    }
}

/// The supply's energy balance over a run, every term by name \[J\].
///
/// `electrical_input_j = copper + viscous + coulomb + pump + relief + line loss + line kinetic
/// flux + inductor + rotor + gas stored change + hydraulic work delivered + event losses +
/// residual_j`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SupplyLedger {
    /// Electrical energy into the motor $\int V I\,dt$.
    pub electrical_input_j: f64,
    /// Copper loss $\int I^2 R\,dt$.
    pub copper_loss_j: f64,
    /// Viscous friction loss $\int B_m \omega^2 dt$.
    pub viscous_loss_j: f64,
    /// Coulomb friction loss $\int \tau_c(\omega)\,\omega\,dt$.
    pub coulomb_loss_j: f64,
    /// Pump losses (0 for the ideal pump).
    pub pump_loss_j: f64,
    /// Relief (bypass) loss $\int P_{acc} Q_r\,dt$.
    pub relief_loss_j: f64,
    /// Line loss $\int \rho g h_l Q_m\,dt$ (eq. 19).
    pub line_loss_j: f64,
    /// Kinetic-energy flux into the muscle (the Bernoulli terms of eq. 18).
    pub line_kinetic_flux_j: f64,
    /// Change of the inductor's energy $\tfrac12 L I^2$.
    pub inductor_stored_change_j: f64,
    /// Change of the rotor's kinetic energy $\tfrac12 J \omega^2$.
    pub rotor_stored_change_j: f64,
    /// Change of the accumulator's stored (gas) energy.
    pub gas_stored_change_j: f64,
    /// Hydraulic work delivered at the muscle inlet $\int P_{app} Q_m\,dt$.
    pub hydraulic_work_delivered_j: f64,
    /// Energy removed by resets (0 here: no reset changes the state).
    pub event_loss_j: f64,
    /// What the terms leave unexplained (integration error).
    pub residual_j: f64,
    /// The generic per-block ledger it was built from.
    pub blocks: Vec<LedgerEntry>,
}

impl SupplyLedger {
    /// `|residual| / electrical input` (0 when nothing flowed in).
    pub fn relative_residual(&self) -> f64 {
        crate::hybrid::relative_residual(self.residual_j, self.electrical_input_j)
    }

    /// The change of the supply's stored energies (inductor, rotor, gas) \[J\].
    pub fn stored_change_j(&self) -> f64 {
        self.inductor_stored_change_j + self.rotor_stored_change_j + self.gas_stored_change_j
    }

    /// The named terms on the right-hand side of the balance, in the order of the struct.
    pub fn terms(&self) -> [(&'static str, f64); 13] {
        [
            ("copper_loss", self.copper_loss_j),
            ("viscous_loss", self.viscous_loss_j),
            ("coulomb_loss", self.coulomb_loss_j),
            ("pump_loss", self.pump_loss_j),
            ("relief_loss", self.relief_loss_j),
            ("line_loss", self.line_loss_j),
            ("line_kinetic_flux", self.line_kinetic_flux_j),
            ("inductor_stored_change", self.inductor_stored_change_j),
            ("rotor_stored_change", self.rotor_stored_change_j),
            ("gas_stored_change", self.gas_stored_change_j),
            ("hydraulic_work_delivered", self.hydraulic_work_delivered_j),
            ("event_loss", self.event_loss_j),
            ("residual", self.residual_j),
        ]
    }

    /// A plain-text report: one `name = value J` line per term.
    pub fn report(&self) -> String {
        let mut s = format!("electrical_input = {:e} J\n", self.electrical_input_j);
        for (name, v) in self.terms() {
            s.push_str(&format!("  {name} = {v:e} J\n"));
        }
        s.push_str(&format!(
            "relative residual = {:e}\n",
            self.relative_residual()
        ));
        s
    }
}

impl SupplyOutcome {
    /// Snake-case name: `completed`, `accumulator_empty`, `accumulator_full`.
    pub fn name(self) -> &'static str {
        match self {
            SupplyOutcome::Completed => "completed",
            SupplyOutcome::AccumulatorEmpty { .. } => "accumulator_empty",
            SupplyOutcome::AccumulatorFull { .. } => "accumulator_full",
        }
    }
}
