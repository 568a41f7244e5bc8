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
//! - [`PumpOperation::Intermittent`]: a [`PressureSwitchControl`] applies the supply voltage
//!   below $P_{low}$ and 0 V above $P_{high}$. 0 V means the switch shorts the armature (the
//!   voltage source reads 0), so the back-EMF brakes the rotor; the ideal pump has no check
//!   valve, and the regularised Coulomb friction lets the pressure back-drive it at a creep
//!   speed $\omega_s\,\mathrm{artanh}(\tau_p/\tau_c)$ (about −0.4 rad/s, −1.5 mm³/s, for
//!   Table 3).
//! - **Accumulator limits** ([`AccumulatorLimits`]) stop the run; it then ends with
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

use dc_motor::{DcMotor, DcMotorParams};
use hybrid_ode::{InitialState, IntegratorConfig, Trajectory};
use hydraulics::{
    AccumulatorLimit, FlowJunction, MuscleDemand, PressureCompensator, Supply, SupplyParams,
    VariablePump,
};
use serde::{Deserialize, Serialize};
use sim_core::{Bound, EnergyAccounting, EvalError, ParamError, Range, Signal};

use crate::components::{AccumulatorLimits, PressureSwitchControl, Schedule};
use crate::model::{EndTime, Metric, Model, Run, RunSettings, ledger_rows, ratio};
use crate::scenario::{ComposedScenario, ModeSlot, ScenarioBuilder, ScenarioError};
use crate::{
    Assembly, AssemblyBuilder, BlockId, Coupled, ExternalId, LedgerEntry, Scenario, SimError,
};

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
    /// ([`PressureSwitchControl`]).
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

/// One rectangular step of muscle flow: `flow_m3_per_s` from `start_s` to `end_s`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemandStep {
    /// Start \[s\], `≥ 0`.
    pub start_s: f64,
    /// End \[s\], `> start_s`.
    pub end_s: f64,
    /// Muscle flow drawn from the accumulator [m³/s], `≥ 0`.
    pub flow_m3_per_s: f64,
}

/// A prescribed muscle-flow demand: non-overlapping steps in increasing time (0 elsewhere).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemandProfile {
    /// The steps, sorted, not overlapping.
    pub steps: Vec<DemandStep>,
}

impl DemandProfile {
    /// No demand.
    pub fn none() -> DemandProfile {
        DemandProfile::default()
    }

    /// Volume `volume_m3` drawn at a constant flow over `[start_s, start_s + duration_s]`.
    pub fn single(start_s: f64, duration_s: f64, volume_m3: f64) -> DemandProfile {
        DemandProfile {
            steps: vec![DemandStep {
                start_s,
                end_s: start_s + duration_s,
                flow_m3_per_s: volume_m3 / duration_s,
            }],
        }
    }

    /// Total volume drawn \[m³\].
    pub fn volume_m3(&self) -> f64 {
        self.steps
            .iter()
            .map(|s| (s.end_s - s.start_s) * s.flow_m3_per_s)
            .sum()
    }

    /// Demand at time `t_s` (steps are closed on the left) [m³/s].
    pub fn flow_at_m3_per_s(&self, t_s: f64) -> f64 {
        self.steps
            .iter()
            .find(|s| s.start_s <= t_s && t_s < s.end_s)
            .map_or(0.0, |s| s.flow_m3_per_s)
    }

    /// Checks the steps.
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] naming `start_s`, `end_s` or `flow_m3_per_s` for a negative
    /// or non-finite number, an empty step or a step that starts before the previous one ends.
    pub fn validate(&self) -> Result<(), ParamError> {
        let mut previous_end = 0.0;
        for s in &self.steps {
            sim_core::validate::in_closed("start_s", s.start_s, previous_end, f64::MAX)?;
            sim_core::validate::finite("end_s", s.end_s)?;
            if s.end_s <= s.start_s {
                return Err(ParamError::OutOfRange {
                    name: "end_s",
                    value: s.end_s,
                    range: Range {
                        min: Bound::Exclusive(s.start_s),
                        max: Bound::Unbounded,
                    },
                });
            }
            sim_core::validate::non_negative("flow_m3_per_s", s.flow_m3_per_s)?;
            previous_end = s.end_s;
        }
        Ok(())
    }

    /// Step edges `(time, flow from then on)`, in order.
    fn edges(&self) -> Vec<(f64, f64)> {
        let mut edges: Vec<(f64, f64)> = Vec::with_capacity(2 * self.steps.len());
        for s in &self.steps {
            match edges.last_mut() {
                Some(last) if last.0 == s.start_s => last.1 = s.flow_m3_per_s,
                _ => edges.push((s.start_s, s.flow_m3_per_s)),
            }
            edges.push((s.end_s, 0.0));
        }
        edges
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

/// The block ids of the supply assembly.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SupplyBlocks {
    /// DC motor (`"motor"`).
    pub motor: BlockId,
    /// Pump (`"pump"`).
    pub pump: BlockId,
    /// Accumulator (`"accumulator"`).
    pub accumulator: BlockId,
    /// Relief valve (`"relief"`).
    pub relief: BlockId,
    /// Flow junction at the accumulator node (`"junction"`).
    pub junction: BlockId,
    /// What draws from the accumulator node (`"demand"`, the muscle demand through the supply
    /// line, unless a scenario adds another consumer).
    pub demand: BlockId,
    /// The motor's voltage input (external: the scenario drives it).
    pub voltage: ExternalId,
    /// Whether `demand` draws through the supply line (then the hydraulic work delivered is its
    /// `hydraulic_work` meter channel; without a line, the consumer's input at the accumulator
    /// pressure).
    line: bool,
}

/// The pump of a supply assembly ([`SupplyBlocks::add_with`]).
#[derive(Debug, Clone)]
pub(crate) enum PumpKind {
    /// The supply's fixed-displacement pump (eq. 22).
    Fixed,
    /// A variable-displacement pump (`"pump"`) whose displacement fraction a pressure
    /// compensator (`"compensator"`, added right after it) sets from the accumulator pressure.
    Variable(VariablePump, PressureCompensator),
}

/// What draws from the accumulator node of a supply assembly, and how it is fed
/// ([`SupplyBlocks::add_with`]).
#[derive(Debug, Clone)]
pub(crate) struct Consumer<C> {
    name: &'static str,
    block: C,
    pressure_input: &'static str,
    draw_output: &'static str,
    line: bool,
}

impl Consumer<MuscleDemand> {
    /// The muscle demand through the supply line (eqs. 18–19), `"demand"`: fed the
    /// accumulator pressure and the pump flow, it meters the hydraulic work at the muscle inlet
    /// (its `hydraulic_work` channel). Its `demand_flow` input is left to the caller.
    pub(crate) fn line(supply: &Supply) -> Consumer<MuscleDemand> {
        Consumer {
            name: "demand",
            block: MuscleDemand::new(supply.line().clone()),
            pressure_input: "accumulator_gauge_pressure",
            draw_output: "flow",
            line: true,
        }
    }
}

impl<C> Consumer<C> {
    /// `block`, named `name`, fed straight from the accumulator with no supply line: its input
    /// `pressure_input` reads the accumulator pressure, its output `draw_output` is the flow it
    /// draws [m³/s], and the hydraulic work delivered is its input power (at the accumulator
    /// pressure).
    pub(crate) fn direct(
        name: &'static str,
        block: C,
        pressure_input: &'static str,
        draw_output: &'static str,
    ) -> Consumer<C> {
        Consumer {
            name,
            block,
            pressure_input,
            draw_output,
            line: false,
        }
    }
}

impl SupplyBlocks {
    /// Adds the supply's six blocks to `b` and wires them as in the module docs, except the
    /// demand's `demand_flow` input, which the caller drives (an external input here, the
    /// muscles of the climbing robot in [`crate::robot`]). The motor voltage is declared
    /// external ([`SupplyBlocks::voltage`]).
    pub(crate) fn add(b: &mut AssemblyBuilder, motor: &DcMotor, supply: &Supply) -> SupplyBlocks {
        Self::add_with(b, motor, supply, PumpKind::Fixed, Consumer::line(supply)).0
    }

    /// [`SupplyBlocks::add`] with a choice of pump and consumer: adds motor, pump
    /// (and compensator), accumulator, relief, junction and the consumer (its id in `demand`)
    /// to `b` in this order, declares the motor voltage external ([`SupplyBlocks::voltage`])
    /// and wires them; returns the ids and the compensator's, if any.
    pub(crate) fn add_with<C: EnergyAccounting + 'static>(
        b: &mut AssemblyBuilder,
        motor: &DcMotor,
        supply: &Supply,
        pump: PumpKind,
        consumer: Consumer<C>,
    ) -> (SupplyBlocks, Option<BlockId>) {
        let m = b.add("motor", motor.clone());
        let voltage = b.external(m, "voltage");
        let (pump, compensator) = match pump {
            PumpKind::Fixed => (b.add("pump", supply.pump().clone()), None),
            PumpKind::Variable(pump, compensator) => {
                (b.add("pump", pump), Some(b.add("compensator", compensator)))
            }
        };
        let blocks = SupplyBlocks {
            motor: m,
            pump,
            accumulator: b.add("accumulator", supply.accumulator().clone()),
            relief: b.add("relief", supply.relief().clone()),
            junction: b.add("junction", FlowJunction),
            demand: b.add(consumer.name, consumer.block),
            voltage,
            line: consumer.line,
        };
        let SupplyBlocks {
            accumulator: a,
            relief,
            junction: j,
            demand: d,
            ..
        } = blocks;
        let draw = consumer.draw_output;
        b.connect(m, "shaft_speed", pump, "shaft_speed");
        b.connect(pump, "shaft_torque", m, "load_torque");
        b.connect(a, "gauge_pressure", pump, "pressure_rise");
        b.connect(a, "gauge_pressure", relief, "inlet_gauge_pressure");
        b.connect(a, "gauge_pressure", d, consumer.pressure_input);
        b.connect(pump, "flow", j, "inflow");
        if consumer.line {
            b.connect(pump, "flow", d, "pump_flow");
        }
        b.connect(relief, "relief_flow", j, "outflow");
        b.connect(d, draw, j, "outflow");
        b.connect(j, "net_inflow", a, "net_inflow");
        if let Some(c) = compensator {
            b.connect(a, "gauge_pressure", c, "gauge_pressure");
            b.connect(c, "displacement_fraction", pump, "displacement_fraction");
        }
        (blocks, compensator)
    }

    /// Global indices of the armature current and the shaft speed in `assembly`'s states.
    pub(crate) fn motor_indices(&self, assembly: &Assembly) -> (usize, usize) {
        (
            assembly.state_index(self.motor, 0),
            assembly.state_index(self.motor, 1),
        )
    }

    /// Absolute-tolerance scales of `assembly`'s states for relative tolerance `rtol`: `rtol`
    /// times 500 rad/s for the shaft speed and the charge gas volume of `supply` for the gas
    /// volume, `rtol` (1 A, ...) for every other state.
    pub(crate) fn state_scales(&self, assembly: &Assembly, supply: &Supply, rtol: f64) -> Vec<f64> {
        let mut model = vec![rtol; assembly.n_states()];
        let (_, w) = self.motor_indices(assembly);
        model[w] = rtol * 500.0;
        model[assembly.state_index(self.accumulator, 0)] =
            rtol * supply.accumulator().params().precharge_gas_volume_m3;
        model
    }

    /// The supply's own terms between two full coupled states, from the generic per-block
    /// ledger `entries` of the same run; `compensator` is the second id [`SupplyBlocks::add_with`]
    /// returned.
    pub(crate) fn terms(
        &self,
        compensator: Option<BlockId>,
        assembly: &Assembly,
        motor: &DcMotor,
        entries: &[LedgerEntry],
        x_start: &[f64],
        x_end: &[f64],
    ) -> SupplyTerms {
        let entry = |id: BlockId| &entries[id.0];
        let motor_loss = |name: &str| channel_j(entry(self.motor), name);
        let half_sq = |block: BlockId, k: usize, c: f64| {
            let idx = assembly.state_index(block, k);
            0.5 * c * (x_end[idx] * x_end[idx] - x_start[idx] * x_start[idx])
        };
        let p = motor.params();
        let ids = [self.motor, self.pump]
            .into_iter()
            .chain(compensator)
            .chain([self.accumulator, self.relief, self.junction, self.demand]);
        let consumer = entry(self.demand);
        SupplyTerms {
            electrical_input_j: entry(self.motor).input_j,
            copper_loss_j: motor_loss("copper_loss"),
            viscous_loss_j: motor_loss("viscous_loss"),
            coulomb_loss_j: motor_loss("coulomb_loss"),
            pump_loss_j: entry(self.pump).dissipated_j,
            relief_loss_j: entry(self.relief).dissipated_j,
            inductor_stored_change_j: half_sq(self.motor, 0, p.armature_inductance_h),
            rotor_stored_change_j: half_sq(self.motor, 1, p.rotor_inertia_kg_m2),
            gas_stored_change_j: entry(self.accumulator).stored_change_j,
            metered_work_j: if self.line {
                channel_j(consumer, "hydraulic_work")
            } else {
                consumer.input_j
            },
            event_loss_j: ids.map(|id| entry(id).event_loss_j).sum(),
        }
    }

    /// The named supply ledger between two full coupled states, from the generic per-block
    /// ledger `entries` of the same run.
    pub(crate) fn ledger(
        &self,
        assembly: &Assembly,
        motor: &DcMotor,
        entries: Vec<LedgerEntry>,
        x_start: &[f64],
        x_end: &[f64],
    ) -> SupplyLedger {
        let t = self.terms(None, assembly, motor, &entries, x_start, x_end);
        let demand = &entries[self.demand.0];
        let mut ledger = SupplyLedger {
            electrical_input_j: t.electrical_input_j,
            copper_loss_j: t.copper_loss_j,
            viscous_loss_j: t.viscous_loss_j,
            coulomb_loss_j: t.coulomb_loss_j,
            pump_loss_j: t.pump_loss_j,
            relief_loss_j: t.relief_loss_j,
            line_loss_j: demand.dissipated_j,
            line_kinetic_flux_j: demand.output_j - t.metered_work_j,
            inductor_stored_change_j: t.inductor_stored_change_j,
            rotor_stored_change_j: t.rotor_stored_change_j,
            gas_stored_change_j: t.gas_stored_change_j,
            hydraulic_work_delivered_j: t.metered_work_j,
            event_loss_j: t.event_loss_j,
            residual_j: 0.0,
            blocks: Vec::new(),
        };
        ledger.residual_j = residual_j(ledger.electrical_input_j, &ledger.terms());
        ledger.blocks = entries;
        ledger
    }
}

/// The supply's own terms of a ledger \[J\] ([`SupplyBlocks::terms`]), shared by the supply,
/// robot and tracking ledgers; see [`SupplyLedger`] for each.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SupplyTerms {
    pub(crate) electrical_input_j: f64,
    pub(crate) copper_loss_j: f64,
    pub(crate) viscous_loss_j: f64,
    pub(crate) coulomb_loss_j: f64,
    pub(crate) pump_loss_j: f64,
    pub(crate) relief_loss_j: f64,
    pub(crate) inductor_stored_change_j: f64,
    pub(crate) rotor_stored_change_j: f64,
    pub(crate) gas_stored_change_j: f64,
    /// The hydraulic work delivered $\int P Q_m\,dt$, `P` the muscle-inlet pressure behind a
    /// supply line (the demand's `hydraulic_work` channel), the accumulator's without one (the
    /// consumer's input).
    pub(crate) metered_work_j: f64,
    /// The event losses of the supply's blocks (and the compensator's).
    pub(crate) event_loss_j: f64,
}

/// Channel `name` of a ledger entry \[J\]; NaN, visible in every ledger sum, if the block lacks
/// it (the supply's blocks always declare the channels read here).
pub(crate) fn channel_j(entry: &LedgerEntry, name: &str) -> f64 {
    entry.channel_j(name).unwrap_or(f64::NAN)
}

/// What `input_j` leaves unexplained by the named right-hand-side `terms` of a ledger \[J\].
pub(crate) fn residual_j(input_j: f64, terms: &[(&'static str, f64)]) -> f64 {
    let explained: f64 = terms.iter().map(|(_, v)| v).sum();
    input_j - explained
}

/// The mode slots of the supply's discrete logic ([`SupplyLogic::add`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SupplySlots {
    /// The [`AccumulatorLimits`] slot: which limit stopped the run, if any.
    pub limit: ModeSlot,
    /// The [`PressureSwitchControl`] slot (intermittent operation only).
    pub motor_switch: Option<ModeSlot>,
}

/// The supply's own discrete logic, shared by the scenarios built on it.
pub(crate) struct SupplyLogic<'s> {
    pub(crate) supply: &'s Supply,
    /// Global index of the accumulator's gas volume.
    pub(crate) gas_index: usize,
    /// The motor's voltage input.
    pub(crate) voltage: ExternalId,
    /// Supply voltage while the motor is on \[V\].
    pub(crate) voltage_v: f64,
    /// Accumulator gauge pressure at the start \[Pa\] (sets the switch's initial state).
    pub(crate) initial_gauge_pressure_pa: f64,
}

impl SupplyLogic<'_> {
    /// Adds the accumulator limits (component `accumulator_limits`) and the motor voltage:
    /// through the pressure switch for intermittent operation (`pressure_switch`), constant
    /// otherwise (`voltage`). The limits' guards come first, then the switch's.
    ///
    /// # Errors
    /// A [`ScenarioError`] from the builder.
    pub(crate) fn add(
        &self,
        sb: &mut ScenarioBuilder,
        operation: PumpOperation,
    ) -> Result<SupplySlots, ScenarioError> {
        let acc = self.supply.accumulator();
        let limit = AccumulatorLimits::add(sb, "accumulator_limits", acc.clone(), self.gas_index)?;
        let motor_switch = match operation {
            PumpOperation::Intermittent => Some(PressureSwitchControl::add(
                sb,
                "pressure_switch",
                self.supply.pressure_switch().clone(),
                acc.clone(),
                self.gas_index,
                self.voltage,
                self.voltage_v,
                self.initial_gauge_pressure_pa,
            )?),
            PumpOperation::Continuous | PumpOperation::VariableDisplacement => {
                Schedule::constant(sb, "voltage", self.voltage, self.voltage_v)?;
                None
            }
        };
        Ok(SupplySlots {
            limit,
            motor_switch,
        })
    }
}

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
    /// [`SimError::Param`] for invalid motor, supply or demand parameters, a non-positive or
    /// non-finite voltage, or an initial pressure outside the accumulator's limits (named
    /// `initial_gauge_pressure_pa`); [`SimError::Build`] if the wiring is rejected.
    pub fn new(params: &SupplyScenarioParams) -> Result<SupplyModel, SimError> {
        let motor = DcMotor::new(params.motor.clone())?;
        let supply = Supply::new(params.supply.clone())?;
        params.demand.validate()?;
        sim_core::validate::positive("voltage_v", params.voltage_v)?;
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

const SUPPLY_COLUMNS: &[Signal] = &[
    Signal::new("time", "s"),
    Signal::new("voltage", "V"),
    Signal::new("armature_current", "A"),
    Signal::new("shaft_speed", "rad/s"),
    Signal::new("accumulator_gauge_pressure", "Pa"),
    Signal::new("gas_volume", "m^3"),
    Signal::new("pump_flow", "m^3/s"),
    Signal::new("relief_flow", "m^3/s"),
    Signal::new("demand_flow", "m^3/s"),
    Signal::new("inlet_gauge_pressure", "Pa"),
];

impl SupplyPoint {
    /// The point as a row of [`Model::columns`].
    fn row(&self) -> Vec<f64> {
        vec![
            self.t_s,
            self.voltage_v,
            self.armature_current_a,
            self.shaft_speed_rad_per_s,
            self.accumulator_gauge_pressure_pa,
            self.gas_volume_m3,
            self.pump_flow_m3_per_s,
            self.relief_flow_m3_per_s,
            self.demand_flow_m3_per_s,
            self.inlet_gauge_pressure_pa,
        ]
    }
}

/// The supply as a [`Model`]: metrics are the supply efficiency (hydraulic work delivered over
/// electrical input), the electrical input, the hydraulic work delivered, the relief loss, the
/// final accumulator pressure, the end time and the ledger's relative residual.
impl Model for SupplyModel {
    type Params = SupplyScenarioParams;

    fn build(params: &SupplyScenarioParams) -> Result<SupplyModel, SimError> {
        SupplyModel::new(params)
    }

    fn columns(&self) -> &'static [Signal] {
        SUPPLY_COLUMNS
    }

    fn main_traces(&self) -> &'static [&'static str] {
        &[
            "armature_current",
            "shaft_speed",
            "accumulator_gauge_pressure",
            "demand_flow",
        ]
    }

    fn end_time(&self) -> EndTime {
        EndTime::Given
    }

    fn simulate(&self, settings: &RunSettings) -> Result<Run, SimError> {
        let config = self.default_config(settings.rtol);
        let run = self.run(settings.t_end_s, &settings.output_times_s, &config)?;
        let tr = &run.trajectory;
        let rows = tr
            .samples
            .iter()
            .map(|s| Ok(self.point(s.t_s, &s.x, &s.mode)?.row()))
            .collect::<Result<Vec<_>, EvalError>>()?;
        let end = self.point(tr.final_t_s, &tr.final_x, &tr.final_mode)?;
        let l = &run.ledger;
        let metrics = vec![
            Metric::new(
                "efficiency",
                "-",
                ratio(l.hydraulic_work_delivered_j, l.electrical_input_j),
            ),
            Metric::new("electrical_input", "J", l.electrical_input_j),
            Metric::new(
                "hydraulic_work_delivered",
                "J",
                l.hydraulic_work_delivered_j,
            ),
            Metric::new("relief_loss", "J", l.relief_loss_j),
            Metric::new(
                "final_accumulator_gauge_pressure",
                "Pa",
                end.accumulator_gauge_pressure_pa,
            ),
            Metric::new("end_time", "s", tr.final_t_s),
            Metric::new("ledger_relative_residual", "-", l.relative_residual()),
        ];
        Ok(Run {
            rows,
            metrics,
            ledger: ledger_rows("electrical_input", l.electrical_input_j, &l.terms()),
            blocks: l.blocks.clone(),
            outcome: run.outcome.name(),
            trajectory: run.trajectory,
        })
    }
}
