//! The electrohydraulic supply scenario (issue 4): DC motor, pump, relief valve, gas-charged
//! accumulator and supply line, started from rest into a prescribed muscle-flow demand, with
//! continuous or intermittent (pressure-switch) pump operation and a named energy ledger.
//!
//! It is the smallest complete system of the dissertation (Ch. II §§"Hydraulic subsystem",
//! "DC motor"; Ch. IV continuous/intermittent operation) and the template for the robot and the
//! Ch. IV actuator.
//!
//! # Assembly
//!
//! Six blocks wired by signal name ([`SupplyModel::new`]); the two external inputs are the
//! motor voltage and the muscle demand, each driven by a component of the scenario:
//!
//! ```text
//! voltage ─► motor.voltage            motor.shaft_speed ─► pump.shaft_speed
//! pump.shaft_torque ─► motor.load_torque
//! accumulator.gauge_pressure ─► pump.pressure_rise, relief.inlet_gauge_pressure,
//!                               demand.accumulator_gauge_pressure
//! pump.flow ─► junction.inflow, demand.pump_flow
//! relief.relief_flow ─► junction.outflow      demand.flow ─► junction.outflow
//! junction.net_inflow ─► accumulator.net_inflow
//! demand ─► demand.demand_flow
//! ```
//!
//! - **Sign of flows leaving the node.** Wires carry no sign, so the relief discharge and the
//!   muscle draw go into the `outflow` of a [`hydraulics::FlowJunction`], whose
//!   `net_inflow = inflow − outflow` feeds the accumulator.
//! - **Demand.** A [`DemandProfile`] of rectangular steps of muscle flow $Q_m \ge 0$ (e.g. a
//!   climbing step filling two muscles), drawn through the supply line by a
//!   [`hydraulics::MuscleDemand`]: it dissipates the line loss (eq. 19) and outputs the inlet
//!   pressure $P_{app}$ (eq. 18). The hydraulic work delivered is $\int P_{app} Q_m\,dt$; the
//!   reversible Bernoulli part of eq. 18 (kinetic-energy flux of the jet) is a separate term.
//!   The demand is piecewise constant; its step edges are time events and the active segment
//!   is part of the mode, so the integrator never steps across a discontinuity.
//! - **Named losses.** The ledger's terms are the blocks' power channels, integrated by
//!   [`Coupled`] as quadratures: the motor's copper, viscous and Coulomb losses
//!   ([`dc_motor::LOSS_CHANNELS`]), the pump's, the relief's, and the demand's line loss and
//!   its meter $P_{app} Q_m$ ([`hydraulics::DEMAND_CHANNELS`]). No block is evaluated twice for
//!   them.
//!
//! # Discrete logic (components)
//!
//! The scenario is composed of [`crate::components`]: `accumulator_limits`, then the motor
//! voltage (`voltage`, a constant, or `pressure_switch`), then `demand` (a [`Schedule`] of the
//! demand's step edges, so the integrator never steps across a discontinuity);
//! [`ComposedScenario::mode_names`] and [`ComposedScenario::guard_names`] list the result.
//!
//! - [`PumpOperation::Continuous`]: the motor is always on at the supply voltage; the
//!   continuous relief valve bypasses the surplus, so once charged the accumulator sits inside
//!   the relief's regulation range $[p_{set}, p_{set} + \Delta p_{reg}]$ (the narrow band of
//!   `table3_supply.json` rather than the ideal limit, for the stiff solver).
//! - [`PumpOperation::Intermittent`]: a [`PressureSwitchControl`](crate::components::PressureSwitchControl) applies the supply voltage
//!   below $P_{low}$ and 0 V above $P_{high}$. 0 V means the switch shorts the armature (the
//!   voltage source reads 0), so the back-EMF brakes the rotor; the ideal pump has no check
//!   valve, and the regularised Coulomb friction lets the pressure back-drive it at a creep
//!   speed $\omega_s\,\mathrm{artanh}(\tau_p/\tau_c)$ (about −0.4 rad/s, −1.5 mm³/s, for
//!   Table 3).
//! - **Accumulator limits** ([`AccumulatorLimits`](crate::components::AccumulatorLimits)) stop the run; it then ends with
//!   [`SupplyOutcome::AccumulatorEmpty`] or [`SupplyOutcome::AccumulatorFull`] and a closed
//!   ledger up to the stop, never NaN.
//!
//! # Pressures
//!
//! Gauge everywhere, the gas law in absolute pressure (`table3_supply.json`, the hydraulics
//! crate's default reading of $P_{acc,i} = 689$ kPa as gauge). The literal eq. 17 on gauge
//! numbers is `table3_supply_literal_eq17.json`; either file works here.
//!
//! # Energy ledger
//!
//! [`SupplyLedger`] over a run: electrical energy in $= $ copper $+$ viscous $+$ Coulomb losses
//! $+$ pump losses $+$ relief (bypass) loss $+$ line loss $+$ line kinetic flux $+\,\Delta$
//! (inductor, rotor, gas) stored energy $+$ hydraulic work delivered $+$ event losses
//! $+$ residual, where the residual is integration error only.

mod blocks;
mod demand;
mod ledger;
mod logic;
mod model;

pub use blocks::SupplyBlocks;
pub(crate) use blocks::{Consumer, PumpKind, channel_j, residual_j};
pub use demand::{DemandProfile, DemandStep};
pub use ledger::{SupplyLedger, SupplyOutcome};
pub(crate) use logic::SupplyLogic;
pub use logic::SupplySlots;

use dc_motor::{DcMotor, DcMotorParams};
use hybrid_ode::{InitialState, IntegratorConfig, Trajectory};
use hydraulics::{Supply, SupplyParams};
use serde::{Deserialize, Serialize};
use sim_core::limits;
use sim_core::{EvalError, ParamError};

use crate::components::Schedule;
use crate::scenario::{ComposedScenario, ScenarioBuilder};
use crate::{Assembly, AssemblyBuilder, BlockId, Coupled, ExternalId, Scenario, SimError};

/// Supply voltage of the prototype robot (Table 3) \[V\].
pub const TABLE3_VOLTAGE_V: f64 = 8.0;

/// How the pump is run, in every scenario (files spell it in snake case: `"continuous"`,
/// `"intermittent"`, `"variable_displacement"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PumpOperation {
    /// Motor always on; the relief valve bypasses the surplus flow.
    Continuous,
    /// A pressure switch turns the motor on at $P_{low}$ and off at $P_{high}$
    /// ([`PressureSwitchControl`](crate::components::PressureSwitchControl)).
    Intermittent,
    /// Motor always on; a pressure compensator sets the displacement of a variable pump
    /// (the Chapter IV tracking scenario).
    VariableDisplacement,
}

impl PumpOperation {
    /// The file spelling: `continuous`, `intermittent`, `variable_displacement`.
    pub fn label(self) -> &'static str {
        match self {
            PumpOperation::Continuous => "continuous",
            PumpOperation::Intermittent => "intermittent",
            PumpOperation::VariableDisplacement => "variable_displacement",
        }
    }
}

/// Everything a supply run needs: the two parameter files' contents, the voltage, the operation
/// and the demand.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupplyScenarioParams {
    /// Motor (`data/params/table3_motor.json`).
    pub motor: DcMotorParams,
    /// Pump, accumulator, relief, line and switch (`data/params/table3_supply.json`).
    pub supply: SupplyParams,
    /// Supply voltage applied while the motor is on \[V\] (Table 3: 8 V).
    pub voltage_v: f64,
    /// Continuous or intermittent pumping.
    pub operation: PumpOperation,
    /// The muscle-flow demand.
    pub demand: DemandProfile,
    /// Accumulator gauge pressure at `t = 0` \[Pa\]; `None`: the charge point (Table 3:
    /// 689 kPa at 50 % gas). The motor always starts from rest (`I = ω = 0`, Table 1).
    pub initial_gauge_pressure_pa: Option<f64>,
}

impl SupplyScenarioParams {
    /// Parameters from the contents of a motor and a supply parameter file, with no demand,
    /// the charge point as initial state and continuous operation at `voltage_v`.
    ///
    /// # Errors
    /// [`ParamError::Parse`] from either file.
    pub fn from_json(
        motor_json: &str,
        supply_json: &str,
        voltage_v: f64,
    ) -> Result<SupplyScenarioParams, ParamError> {
        Ok(SupplyScenarioParams {
            motor: DcMotorParams::from_json(motor_json)?,
            supply: SupplyParams::from_json(supply_json)?,
            voltage_v,
            operation: PumpOperation::Continuous,
            demand: DemandProfile::none(),
            initial_gauge_pressure_pa: None,
        })
    }
}

/// Signals of the supply at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SupplyPoint {
    /// Time \[s\].
    pub t_s: f64,
    /// Motor voltage \[V\].
    pub voltage_v: f64,
    /// Armature current \[A\].
    pub armature_current_a: f64,
    /// Shaft speed [rad/s].
    pub shaft_speed_rad_per_s: f64,
    /// Accumulator gauge pressure \[Pa\].
    pub accumulator_gauge_pressure_pa: f64,
    /// Accumulator gas volume \[m³\].
    pub gas_volume_m3: f64,
    /// Pump flow [m³/s].
    pub pump_flow_m3_per_s: f64,
    /// Relief flow to the tank [m³/s].
    pub relief_flow_m3_per_s: f64,
    /// Muscle demand [m³/s].
    pub demand_flow_m3_per_s: f64,
    /// Muscle inlet gauge pressure $P_{app}$ \[Pa\].
    pub inlet_gauge_pressure_pa: f64,
}

/// A supply run: the trajectory, its ledger and how it ended.
#[derive(Debug, Clone)]
pub struct SupplyRun {
    /// The coupled trajectory (states: the assembly's, then the ledger's).
    pub trajectory: Trajectory,
    /// The energy balance from the start to the end of the run.
    pub ledger: SupplyLedger,
    /// Why the run ended.
    pub outcome: SupplyOutcome,
}

/// The assembled supply and its scenario. Build it with [`SupplyModel::new`].
pub struct SupplyModel {
    assembly: Assembly,
    scenario: ComposedScenario,
    slots: SupplySlots,
    voltage: ExternalId,
    demand: ExternalId,
    blocks: SupplyBlocks,
    motor: DcMotor,
    supply: Supply,
    initial_gas_volume_m3: f64,
}

impl SupplyModel {
    /// Validates the parameters and assembles the supply (see the module docs for the wiring).
    ///
    /// # Errors
    /// [`SimError::Param`] for invalid motor, supply or demand parameters, a voltage outside
    /// [`limits::VOLTAGE_V`], or an initial pressure outside the accumulator's limits (named
    /// `initial_gauge_pressure_pa`); [`SimError::Build`] if the wiring is rejected.
    pub fn new(params: &SupplyScenarioParams) -> Result<SupplyModel, SimError> {
        let motor = DcMotor::new(params.motor.clone())?;
        let supply = Supply::new(params.supply.clone())?;
        params.demand.validate()?;
        sim_core::validate::within("voltage_v", params.voltage_v, limits::VOLTAGE_V)?;
        let acc = supply.accumulator();
        let initial_gas_volume_m3 = match params.initial_gauge_pressure_pa {
            None => acc.params().precharge_gas_volume_m3,
            Some(p) => {
                let (lo, hi) = (
                    acc.gauge_pressure_pa(acc.params().total_volume_m3)?,
                    acc.gauge_pressure_pa(acc.params().min_gas_volume_m3)?,
                );
                sim_core::validate::in_open("initial_gauge_pressure_pa", p, lo, hi)?;
                acc.gas_volume_at_m3(p)?
            }
        };
        let initial_gauge_pressure_pa = acc.gauge_pressure_pa(initial_gas_volume_m3)?;

        if params.operation == PumpOperation::VariableDisplacement {
            return Err(ParamError::Inconsistent {
                name: "operation",
                value: 0.0,
                reason: "the supply kind runs a fixed-displacement pump (\"continuous\" or \
                         \"intermittent\"); variable displacement needs the tracking kind's \
                         pressure compensator"
                    .into(),
            }
            .into());
        }

        let mut b = AssemblyBuilder::new();
        let blocks = SupplyBlocks::add(&mut b, &motor, &supply);
        let voltage = blocks.voltage;
        let demand = b.external(blocks.demand, "demand_flow");
        let assembly = b.build()?;

        let mut sb = ScenarioBuilder::new(&assembly);
        let slots = SupplyLogic {
            supply: &supply,
            gas_index: assembly.state_index(blocks.accumulator, 0),
            voltage,
            voltage_v: params.voltage_v,
            initial_gauge_pressure_pa,
        }
        .add(&mut sb, params.operation)?;
        Schedule::add(&mut sb, "demand", demand, 0.0, params.demand.edges())?;
        let scenario = sb.build()?;
        Ok(SupplyModel {
            assembly,
            scenario,
            slots,
            voltage,
            demand,
            blocks,
            motor,
            supply,
            initial_gas_volume_m3,
        })
    }

    /// The assembly (continuous part).
    pub fn assembly(&self) -> &Assembly {
        &self.assembly
    }
    /// The scenario (discrete part).
    pub fn scenario(&self) -> &ComposedScenario {
        &self.scenario
    }
    /// The mode slots of the supply's logic.
    pub fn slots(&self) -> SupplySlots {
        self.slots
    }
    /// The external inputs: `(motor voltage, muscle demand)`.
    pub fn inputs(&self) -> (ExternalId, ExternalId) {
        (self.voltage, self.demand)
    }
    /// The block ids.
    pub fn blocks(&self) -> SupplyBlocks {
        self.blocks
    }
    /// The validated motor.
    pub fn motor(&self) -> &DcMotor {
        &self.motor
    }
    /// The validated supply components.
    pub fn supply(&self) -> &Supply {
        &self.supply
    }

    /// The hybrid system the integrator sees.
    pub fn coupled(&self) -> Coupled<'_, ComposedScenario> {
        Coupled::new(&self.assembly, &self.scenario)
    }

    /// Global index of the accumulator's gas volume in the state vector.
    pub fn gas_volume_index(&self) -> usize {
        self.assembly.state_index(self.blocks.accumulator, 0)
    }

    /// Global indices of the armature current and the shaft speed.
    pub fn motor_indices(&self) -> (usize, usize) {
        self.blocks.motor_indices(&self.assembly)
    }

    /// The start of a run: motor at rest, accumulator at the initial pressure, zero ledger.
    pub fn initial_state(&self) -> InitialState {
        let mut start = self.coupled().initial_state();
        start.x[self.gas_volume_index()] = self.initial_gas_volume_m3;
        start
    }

    /// BDF with relative tolerance `rtol` and absolute tolerances `rtol` times each state's
    /// scale (1 A, 500 rad/s, the charge gas volume, 1 J for the meters and the ledger).
    pub fn default_config(&self, rtol: f64) -> IntegratorConfig {
        let model = self.blocks.state_scales(&self.assembly, &self.supply, rtol);
        let coupled = self.coupled();
        IntegratorConfig::new(rtol, coupled.atol(&model, rtol))
    }

    /// Integrates from [`SupplyModel::initial_state`] to `t_end_s`, sampling at
    /// `output_times_s`, and builds the ledger of the run.
    ///
    /// # Errors
    /// [`SimError::Integration`] if the integrator fails; an accumulator limit is not an error
    /// (see [`SupplyOutcome`]); [`SimError::NegativeLoss`] as [`SupplyModel::ledger`].
    pub fn run(
        &self,
        t_end_s: f64,
        output_times_s: &[f64],
        config: &IntegratorConfig,
    ) -> Result<SupplyRun, SimError> {
        let start = self.initial_state();
        let coupled = self.coupled();
        let trajectory = crate::simulate(&coupled, &start, t_end_s, output_times_s, config)?;
        let ledger = self.ledger(&start.x, &trajectory.final_x)?;
        let outcome = SupplyOutcome::of(&trajectory, self.slots.limit);
        Ok(SupplyRun {
            trajectory,
            ledger,
            outcome,
        })
    }

    /// The named ledger between two full coupled states (assembly states, then ledger and
    /// channel states).
    ///
    /// # Errors
    /// [`SimError::NegativeLoss`] if a loss channel integrated to a negative energy
    /// ([`Coupled::ledger`]).
    pub fn ledger(&self, x_start: &[f64], x_end: &[f64]) -> Result<SupplyLedger, SimError> {
        let entries = self.coupled().ledger(x_start, x_end)?;
        Ok(self
            .blocks
            .ledger(&self.assembly, &self.motor, entries, x_start, x_end))
    }

    /// The supply's signals at `(t_s, x, mode)` (`x` a full coupled state or the assembly's).
    ///
    /// # Errors
    /// An [`EvalError`] from a block.
    pub fn point(&self, t_s: f64, x: &[f64], mode: &[i32]) -> Result<SupplyPoint, EvalError> {
        let n = self.assembly.n_states();
        let x = &x[..n];
        let mut ext = [0.0; 2];
        self.scenario.external_inputs(t_s, mode, &mut ext);
        let b = &self.blocks;
        let out = |block: BlockId, k: usize| self.assembly.output(t_s, x, &ext, block, k);
        let (i, w) = self.motor_indices();
        Ok(SupplyPoint {
            t_s,
            voltage_v: ext[self.voltage.0],
            armature_current_a: x[i],
            shaft_speed_rad_per_s: x[w],
            accumulator_gauge_pressure_pa: out(b.accumulator, 0)?,
            gas_volume_m3: x[self.gas_volume_index()],
            pump_flow_m3_per_s: out(b.pump, 0)?,
            relief_flow_m3_per_s: out(b.relief, 0)?,
            demand_flow_m3_per_s: ext[self.demand.0],
            inlet_gauge_pressure_pa: out(b.demand, 1)?,
        })
    }
}
