//! The Chapter IV scenario (issue 7): a hanging mass on a SEMU or an AVR bundle tracks a
//! prescribed path, powered by the supply's DC motor and pump through an accumulator with a
//! relief valve, in three pump configurations; with the named energy ledger, the cycle
//! metrics ([`metrics`]) and the analytic steady-state upper limit ([`analytic`]).
//!
//! Sources: Chapman (2018) Ch. IV (abstract, contents and captions of Figs 34–52 only),
//! `model-reconstruction.md` §§1.10–1.12, 2.7 and gaps 12–13; Kim & Bryant, ASME J. Dyn. Sys.
//! Meas. Control 146(3) 031005 (2024) for the variable-displacement configuration. Every
//! number the dissertation does not give is in `data/params/ch4_*.json`.
//!
//! # Assembly
//!
//! ```text
//! voltage ─► motor.voltage        motor.shaft_speed ─► pump.shaft_speed
//! pump.shaft_torque ─► motor.load_torque
//! accumulator.gauge_pressure ─► pump.pressure_rise, relief.inlet_gauge_pressure,
//!                               load.supply_gauge_pressure
//! pump.flow ─► junction.inflow    relief.relief_flow, load.draw ─► junction.outflow
//! junction.net_inflow ─► accumulator.net_inflow
//! resting ─► load.resting
//! [variable displacement: accumulator.gauge_pressure ─► compensator ─► pump.displacement_fraction]
//! ```
//!
//! `load` is the [`TrackedLoad`] (mass, bundle, one ideal pressure-control valve per motor
//! unit, the tracking controller). The supply line of eq. 18–19 is left out: its loss is below
//! 1 % of the accumulator pressure (claim T4), and it would put the line between the
//! accumulator and every valve with no effect on the comparison. The motor's losses by name,
//! the load's fill and vent losses and its lift work are the blocks' power channels, and the
//! hydraulic work drawn by the valves is the load's input power (ledger section). The blocks are
//! added and wired by the supply's own code (`SupplyBlocks::add_with`, with the load fed
//! straight from the accumulator and the pump of the configuration), and the motor, pump,
//! relief and gas terms of [`TrackingLedger`] are the supply's (`SupplyBlocks::terms`).
//!
//! # Modes and events (components)
//!
//! The scenario is composed of the supply's `accumulator_limits`, the motor voltage
//! (`voltage`, or `pressure_switch` in intermittent operation), and two components of its
//! own, `rest_stop` (mode slot `resting`: 0 moving, 1 on the rest stop) and `recruitment`.
//! Guards, all falling crossings:
//!
//! | guard | condition | reset |
//! |---|---|---|
//! | `accumulator_limits.empty`, `.full` | accumulator limits | stop the run |
//! | `pressure_switch.switch` | pressure switch (intermittent only) | toggle the motor |
//! | `rest_stop.land` | moving and `x` reaches 0 | `ẋ = 0` (inelastic stop); resting unless the bundle already pulls more than `m g` |
//! | `rest_stop.liftoff` | resting and `F > m g` | moving |
//! | `recruitment.recruit` | `P_req,k > ρ_up P_acc` | level `k + 1`: new units filled from the accumulator at once, released units vented |
//! | `recruitment.release` | `P̂_k−1 < ρ_down P_acc` | level `k − 1` |
//!
//! Recruitment is planned by inverse dynamics: `P̂_k` is the peak feedforward pressure of
//! level `k` along the whole reference path (the load exactly on it), and the run starts at
//! the smallest level with `P̂_k ≤ ρ_up P_source`. A level is added when the controller's
//! instantaneous need exceeds `ρ_up` of the supply (the supply sagged or the load lags) and
//! released only when the level below could follow the whole path with `ρ_down < ρ_up` of the
//! supply, so the ladder cannot chatter: right after a release the need is at most
//! `P̂_k−1 < ρ_down P_acc < ρ_up P_acc`. (Releasing on the instantaneous need instead would
//! recruit and release every cycle, and each recruitment at a strain inflates the new unit
//! with fluid that does no work.) The rest stop is `x = 0` (the muscles'
//! rest length; the bundle cannot extend past it).
//!
//! # Pump configurations ([`PumpOperation`])
//!
//! - **Continuous**: the motor always on at the supply voltage, the continuous relief valve
//!   bypasses the surplus (the accumulator sits in its regulation band).
//! - **Intermittent**: the pressure switch of the supply scenario (motor on below `P_low`, off
//!   above `P_high`; 0 V shorts the armature).
//! - **VariableDisplacement**: the motor always on, the pump's displacement set by a pressure
//!   compensator ([`hydraulics::PressureCompensator`]), so the delivery matches the draw with no
//!   bypass.
//!
//! Initial conditions (Table 8 is missing; §2.7): accumulator at its charge point (the source
//! pressure), mass at rest at `x = 0`; the motor at its steady state against the source
//! pressure in the continuously running configurations, at rest and switched off in the
//! intermittent one.
//!
//! # Energy ledger
//!
//! [`TrackingLedger`]: electrical input = copper + viscous + Coulomb + pump + relief + valve
//! fill throttling + vent + Δ(inductor, rotor, gas, load kinetic, load potential, bladder
//! strain energy) + event losses + residual (integration error only). Every loss is a power
//! channel of its block ([`crate::Coupled`] integrates them as quadratures): the motor's
//! ([`dc_motor::LOSS_CHANNELS`]), the relief's and the load's ([`LOAD_CHANNELS`]); the lift
//! work is the load's meter channel.

pub mod analytic;
mod controller;
mod load;
mod logic;
pub mod metrics;

pub use crate::supply::PumpOperation;
pub use controller::{InverseDynamics, LinearForce, check_identical_units, linear_force};
pub use load::{
    ControllerParams, LOAD_CHANNELS, LoadParams, MAX_UNITS, Operating, PathParams,
    STOP_TOLERANCE_M, StartPlan, TrackedLoad, ValveRegime,
};
pub use logic::{LoadState, RecruitmentLadder, RestStop};

use dc_motor::{DcMotor, DcMotorParams};
use hybrid_ode::{InitialState, IntegratorConfig, Trajectory};
use hydraulics::{
    PressureCompensator, PressureCompensatorParams, Supply, SupplyParams, VariablePump,
};
use recruitment::{Bundle, BundleParams};
use serde::{Deserialize, Serialize};
use sim_core::limits;
use sim_core::{EvalError, ParamError, Signal};

use crate::model::{
    EndTime, Metric, Model, Run, RunSettings, checked, ledger_rows, net_efficiency,
};
use crate::scenario::{ComposedScenario, ScenarioBuilder};
use crate::supply::{
    Consumer, PumpKind, SupplyBlocks, SupplyLogic, SupplyOutcome, SupplySlots, residual_j,
};
use crate::{
    Assembly, AssemblyBuilder, BlockId, Coupled, ExternalId, LedgerEntry, Scenario, SimError,
};
use load::{STATE_LEVEL, STATE_POSITION, STATE_VELOCITY};

/// Everything a tracking run needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackingParams {
    /// Motor (`data/params/table3_motor.json`, Table 7 missing).
    pub motor: DcMotorParams,
    /// Pump (full displacement), accumulator, relief and switch (`data/params/ch4_supply.json`).
    pub supply: SupplyParams,
    /// The actuator: a one-unit SEMU or an AVR bundle (`data/params/ch4_semu.json`,
    /// `ch4_avr_bundle.json`).
    pub actuator: BundleParams,
    /// Load, path and controller (`data/params/ch4_tracking.json`).
    pub load: LoadParams,
    /// Supply voltage \[V\].
    pub voltage_v: f64,
    /// Pump configuration.
    pub operation: PumpOperation,
    /// The pressure compensator of [`PumpOperation::VariableDisplacement`] (required there,
    /// ignored otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub compensator: Option<PressureCompensatorParams>,
}

/// Block ids of the tracking assembly.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TrackingBlocks {
    /// DC motor.
    pub motor: BlockId,
    /// Pump (fixed or variable displacement).
    pub pump: BlockId,
    /// Accumulator.
    pub accumulator: BlockId,
    /// Relief valve.
    pub relief: BlockId,
    /// Flow junction at the accumulator node.
    pub junction: BlockId,
    /// The actuator, load, valves and controller.
    pub load: BlockId,
    /// Pressure compensator (variable displacement only).
    pub compensator: Option<BlockId>,
}

/// The energy balance of a tracking run, every term by name \[J\].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackingLedger {
    /// Electrical energy into the motor $\int V I\,dt$.
    pub electrical_input_j: f64,
    /// Copper loss.
    pub copper_loss_j: f64,
    /// Viscous friction loss.
    pub viscous_loss_j: f64,
    /// Coulomb friction loss.
    pub coulomb_loss_j: f64,
    /// Pump losses (0 for the ideal pump).
    pub pump_loss_j: f64,
    /// Relief (bypass) loss.
    pub relief_loss_j: f64,
    /// Valve throttling while filling, $\int (P_{acc} - P) Q^+ dt$.
    pub fill_loss_j: f64,
    /// Venting to the tank, $\int P Q^- dt$.
    pub vent_loss_j: f64,
    /// Change of the inductor's energy.
    pub inductor_stored_change_j: f64,
    /// Change of the rotor's kinetic energy.
    pub rotor_stored_change_j: f64,
    /// Change of the accumulator's stored energy.
    pub gas_stored_change_j: f64,
    /// Change of the load's kinetic energy.
    pub load_kinetic_change_j: f64,
    /// Change of the load's potential energy $m g \Delta x$.
    pub load_potential_change_j: f64,
    /// Change of the recruited bladders' strain energy.
    pub elastic_stored_change_j: f64,
    /// Energy removed by resets (landing, recruitment changes).
    pub event_loss_j: f64,
    /// What the terms leave unexplained (integration error).
    pub residual_j: f64,
    /// Hydraulic work drawn by the valves $\int P_{acc} Q^+ dt$ (not a term: it is the sum of
    /// the fill loss and the work done on the muscles).
    pub valve_work_j: f64,
    /// Useful work: the potential energy gained on upstrokes $\int m g \max(\dot x, 0)\,dt$
    /// (not a term of the balance).
    pub lift_work_j: f64,
    /// The generic per-block ledger.
    pub blocks: Vec<LedgerEntry>,
}

impl TrackingLedger {
    /// `|residual| / electrical input` (0 when nothing flowed in).
    pub fn relative_residual(&self) -> f64 {
        crate::hybrid::relative_residual(self.residual_j, self.electrical_input_j)
    }

    /// The change of every stored energy except the load's potential energy (the output):
    /// inductor, rotor, gas, load kinetic and bladder strain energy \[J\].
    pub fn stored_change_j(&self) -> f64 {
        self.inductor_stored_change_j
            + self.rotor_stored_change_j
            + self.gas_stored_change_j
            + self.load_kinetic_change_j
            + self.elastic_stored_change_j
    }

    /// The named terms of the right-hand side of the balance.
    pub fn terms(&self) -> [(&'static str, f64); 15] {
        [
            ("copper_loss", self.copper_loss_j),
            ("viscous_loss", self.viscous_loss_j),
            ("coulomb_loss", self.coulomb_loss_j),
            ("pump_loss", self.pump_loss_j),
            ("relief_loss", self.relief_loss_j),
            ("fill_loss", self.fill_loss_j),
            ("vent_loss", self.vent_loss_j),
            ("inductor_stored_change", self.inductor_stored_change_j),
            ("rotor_stored_change", self.rotor_stored_change_j),
            ("gas_stored_change", self.gas_stored_change_j),
            ("load_kinetic_change", self.load_kinetic_change_j),
            ("load_potential_change", self.load_potential_change_j),
            ("elastic_stored_change", self.elastic_stored_change_j),
            ("event_loss", self.event_loss_j),
            ("residual", self.residual_j),
        ]
    }
}

/// Why a tracking run ended: as a supply run, at its end time or at an accumulator limit,
/// which stops it.
pub type TrackingOutcome = SupplyOutcome;

/// A tracking run.
#[derive(Debug, Clone)]
pub struct TrackingRun {
    /// The coupled trajectory.
    pub trajectory: Trajectory,
    /// The energy balance over the run.
    pub ledger: TrackingLedger,
    /// How it ended.
    pub outcome: TrackingOutcome,
}

/// Signals of a tracking run at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrackingPoint {
    /// Time \[s\].
    pub t_s: f64,
    /// Reference position \[m\].
    pub reference_m: f64,
    /// Position \[m\].
    pub position_m: f64,
    /// Accumulator gauge pressure \[Pa\].
    pub accumulator_gauge_pressure_pa: f64,
    /// Valve (muscle) gauge pressure \[Pa\].
    pub muscle_gauge_pressure_pa: f64,
    /// Required valve pressure \[Pa\].
    pub required_gauge_pressure_pa: f64,
    /// Recruited muscles [-].
    pub recruited_muscles: f64,
    /// Motor voltage \[V\].
    pub voltage_v: f64,
    /// Armature current \[A\].
    pub armature_current_a: f64,
    /// Shaft speed [rad/s].
    pub shaft_speed_rad_per_s: f64,
    /// Pump flow [m³/s].
    pub pump_flow_m3_per_s: f64,
    /// Relief flow [m³/s].
    pub relief_flow_m3_per_s: f64,
    /// Valve draw from the accumulator [m³/s].
    pub draw_m3_per_s: f64,
}

/// The assembled tracking system and its scenario.
pub struct TrackingModel {
    assembly: Assembly,
    scenario: ComposedScenario,
    slots: SupplySlots,
    resting: crate::scenario::ModeSlot,
    voltage: ExternalId,
    load: TrackedLoad,
    gas_index: usize,
    load_index: usize,
    blocks: TrackingBlocks,
    /// The same ids as the supply's (the load in `demand`), for its ledger terms.
    wired: SupplyBlocks,
    motor: DcMotor,
    supply: Supply,
    params: TrackingParams,
    start: InitialState,
}

impl TrackingModel {
    /// Validates the parameters and assembles the system (module docs).
    ///
    /// # Errors
    /// [`SimError::Param`] for invalid motor, supply, bundle or load parameters or a
    /// non-positive voltage; [`SimError::Build`] if the wiring is rejected;
    /// [`SimError::Eval`] if the initial state cannot be evaluated (e.g. the motor stalls
    /// against the source pressure).
    pub fn new(params: &TrackingParams) -> Result<TrackingModel, SimError> {
        let motor = DcMotor::new(params.motor.clone())?;
        let supply = Supply::new(params.supply.clone())?;
        sim_core::validate::within("voltage_v", params.voltage_v, limits::VOLTAGE_V)?;
        let load = TrackedLoad::new(Bundle::new(params.actuator.clone())?, params.load.clone())?;
        let acc = supply.accumulator().clone();

        let mut b = AssemblyBuilder::new();
        let pump = match (params.operation, params.compensator) {
            (PumpOperation::VariableDisplacement, Some(c)) => PumpKind::Variable(
                VariablePump::new(params.supply.pump.clone())?,
                PressureCompensator::new(c)?,
            ),
            (PumpOperation::VariableDisplacement, None) => {
                return Err(ParamError::Inconsistent {
                    name: "compensator",
                    value: 0.0,
                    reason: "operation \"variable_displacement\" needs a pressure compensator"
                        .into(),
                }
                .into());
            }
            _ => PumpKind::Fixed,
        };
        let consumer = Consumer::direct("load", load.clone(), "supply_gauge_pressure", "draw");
        let (wired, compensator) = SupplyBlocks::add_with(&mut b, &motor, &supply, pump, consumer);
        let blocks = TrackingBlocks {
            motor: wired.motor,
            pump: wired.pump,
            accumulator: wired.accumulator,
            relief: wired.relief,
            junction: wired.junction,
            load: wired.demand,
            compensator,
        };
        let resting_input = b.external(blocks.load, "resting");
        let assembly = b.build()?;

        let gas_index = assembly.state_index(blocks.accumulator, 0);
        let load_index = assembly.state_index(blocks.load, 0);
        let p_source = acc.gauge_pressure_pa(acc.params().precharge_gas_volume_m3)?;
        let plan = load.plan(p_source)?;
        let level = plan.level;
        let initial_resting = {
            let mut s = [0.0; load::N_STATES];
            s[STATE_LEVEL] = level as f64;
            load.rests(0.0, &s, p_source)?
        };
        let continuous = !matches!(params.operation, PumpOperation::Intermittent);
        let mut sb = ScenarioBuilder::new(&assembly);
        let slots = SupplyLogic {
            supply: &supply,
            gas_index,
            voltage: wired.voltage,
            voltage_v: params.voltage_v,
            initial_gauge_pressure_pa: p_source,
        }
        .add(&mut sb, params.operation)?;
        let at = LoadState::new(load.clone(), acc.clone(), gas_index, load_index);
        let resting = RestStop::add(
            &mut sb,
            "rest_stop",
            at.clone(),
            resting_input,
            initial_resting,
        )?;
        RecruitmentLadder::add(&mut sb, "recruitment", at, plan.peak_pressure_pa)?;
        let scenario = sb.build()?;
        let mut start = Coupled::new(&assembly, &scenario).initial_state();
        start.x[gas_index] = acc.params().precharge_gas_volume_m3;
        start.x[load_index + STATE_LEVEL] = level as f64;
        if continuous {
            let torque = hydraulics::ideal_pump_torque_n_m(
                params.supply.pump.displacement_m3_per_rev,
                p_source,
            );
            let ss = motor.steady_state(params.voltage_v, torque).map_err(|e| {
                SimError::Eval(EvalError::NoSolution {
                    subsystem: "tracking",
                    quantity: "initial_motor_state",
                    lower: 0.0,
                    upper: params.voltage_v,
                    reason: e.to_string(),
                })
            })?;
            start.x[assembly.state_index(blocks.motor, 0)] = ss.armature_current_a;
            start.x[assembly.state_index(blocks.motor, 1)] = ss.shaft_speed_rad_per_s;
        }
        Ok(TrackingModel {
            assembly,
            scenario,
            slots,
            resting,
            voltage: wired.voltage,
            load,
            gas_index,
            load_index,
            blocks,
            wired,
            motor,
            supply,
            params: params.clone(),
            start,
        })
    }

    /// The assembly.
    pub fn assembly(&self) -> &Assembly {
        &self.assembly
    }
    /// The scenario.
    pub fn scenario(&self) -> &ComposedScenario {
        &self.scenario
    }
    /// The mode slots of the supply's logic.
    pub fn slots(&self) -> SupplySlots {
        self.slots
    }
    /// The block ids.
    pub fn blocks(&self) -> TrackingBlocks {
        self.blocks
    }
    /// The actuator block.
    pub fn load(&self) -> &TrackedLoad {
        &self.load
    }
    /// The validated motor.
    pub fn motor(&self) -> &DcMotor {
        &self.motor
    }
    /// The validated supply components.
    pub fn supply(&self) -> &Supply {
        &self.supply
    }
    /// The parameters.
    pub fn params(&self) -> &TrackingParams {
        &self.params
    }
    /// The hybrid system the integrator sees.
    pub fn coupled(&self) -> Coupled<'_, ComposedScenario> {
        Coupled::new(&self.assembly, &self.scenario)
    }
    /// The start of a run (module docs).
    pub fn initial_state(&self) -> &InitialState {
        &self.start
    }
    /// Global index of the accumulator's gas volume.
    pub fn gas_volume_index(&self) -> usize {
        self.gas_index
    }
    /// Global index of the load's position \[m\].
    pub fn position_index(&self) -> usize {
        self.load_index + STATE_POSITION
    }
    /// Global index of the load's velocity \[m/s\].
    pub fn velocity_index(&self) -> usize {
        self.load_index + STATE_VELOCITY
    }
    /// Global index of the recruitment level (changed by resets only).
    pub fn level_index(&self) -> usize {
        self.load_index + STATE_LEVEL
    }
    /// Global index of a state of the load block.
    fn load_index(&self, state: usize) -> usize {
        self.load_index + state
    }
    /// Global indices of armature current and shaft speed.
    pub fn motor_indices(&self) -> (usize, usize) {
        self.wired.motor_indices(&self.assembly)
    }

    /// BDF with relative tolerance `rtol` and absolute tolerances scaled per state (1 A,
    /// 500 rad/s, the charge gas volume, 1 mm and 10 mm/s for the load, 1 J for the ledger
    /// and channel quadratures).
    pub fn default_config(&self, rtol: f64) -> IntegratorConfig {
        let mut model = self.wired.state_scales(&self.assembly, &self.supply, rtol);
        model[self.load_index(STATE_POSITION)] = rtol * 1e-3;
        model[self.load_index(STATE_VELOCITY)] = rtol * 1e-2;
        let coupled = self.coupled();
        let mut config = IntegratorConfig::new(rtol, coupled.atol(&model, rtol));
        config.max_steps = 2_000_000;
        config
    }

    /// Integrates from the start to `t_end_s`, sampling at `output_times_s`.
    ///
    /// # Errors
    /// [`SimError::Integration`] if the integrator fails (an accumulator limit is not an
    /// error, see [`TrackingOutcome`]).
    pub fn run(
        &self,
        t_end_s: f64,
        output_times_s: &[f64],
        config: &IntegratorConfig,
    ) -> Result<TrackingRun, SimError> {
        let coupled = self.coupled();
        let trajectory = crate::simulate(&coupled, &self.start, t_end_s, output_times_s, config)?;
        let ledger = self.ledger(&self.start.x, &trajectory.final_x)?;
        let outcome = SupplyOutcome::of(&trajectory, self.slots.limit);
        Ok(TrackingRun {
            trajectory,
            ledger,
            outcome,
        })
    }

    /// The named ledger between two full coupled states.
    ///
    /// # Errors
    /// [`SimError::Eval`] if either state's strain is outside the bundle's domain;
    /// [`SimError::NegativeLoss`] if a loss channel integrated to a negative energy
    /// ([`Coupled::ledger`]).
    pub fn ledger(&self, x_start: &[f64], x_end: &[f64]) -> Result<TrackingLedger, SimError> {
        let blocks = self.coupled().ledger(x_start, x_end)?;
        let channel = |name: &str| crate::supply::channel_j(&blocks[self.blocks.load.0], name);
        let t = self.wired.terms(
            self.blocks.compensator,
            &self.assembly,
            &self.motor,
            &blocks,
            x_start,
            x_end,
        );
        let delta = |idx: usize| x_end[idx] - x_start[idx];
        let load = self.load();
        let (pos, vel, lvl) = (
            self.load_index(STATE_POSITION),
            self.load_index(STATE_VELOCITY),
            self.load_index(STATE_LEVEL),
        );
        let elastic = load.elastic_energy_j(x_end[pos], x_end[lvl])?
            - load.elastic_energy_j(x_start[pos], x_start[lvl])?;
        let mut ledger = TrackingLedger {
            electrical_input_j: t.electrical_input_j,
            copper_loss_j: t.copper_loss_j,
            viscous_loss_j: t.viscous_loss_j,
            coulomb_loss_j: t.coulomb_loss_j,
            pump_loss_j: t.pump_loss_j,
            relief_loss_j: t.relief_loss_j,
            fill_loss_j: channel("fill_loss"),
            vent_loss_j: channel("vent_loss"),
            inductor_stored_change_j: t.inductor_stored_change_j,
            rotor_stored_change_j: t.rotor_stored_change_j,
            gas_stored_change_j: t.gas_stored_change_j,
            load_kinetic_change_j: 0.5
                * load.params().mass_kg
                * (x_end[vel] * x_end[vel] - x_start[vel] * x_start[vel]),
            load_potential_change_j: load.weight_n() * delta(pos),
            elastic_stored_change_j: elastic,
            event_loss_j: t.event_loss_j,
            residual_j: 0.0,
            valve_work_j: t.metered_work_j,
            lift_work_j: channel("lift_work"),
            blocks: Vec::new(),
        };
        ledger.residual_j = residual_j(ledger.electrical_input_j, &ledger.terms());
        ledger.blocks = blocks;
        Ok(ledger)
    }

    /// The system's signals at `(t_s, x, mode)` (`x` a full coupled state).
    ///
    /// # Errors
    /// An [`EvalError`] from a block.
    pub fn point(&self, t_s: f64, x: &[f64], mode: &[i32]) -> Result<TrackingPoint, EvalError> {
        let n = self.assembly.n_states();
        let x = &x[..n];
        let mut ext = [0.0; 2];
        self.scenario.external_inputs(t_s, mode, &mut ext);
        let b = &self.blocks;
        let out = |block: BlockId, k: usize| self.assembly.output(t_s, x, &ext, block, k);
        let (i, w) = self.motor_indices();
        let p_acc = out(b.accumulator, 0)?;
        let s = &x[self.load_index..self.load_index + load::N_STATES];
        let op = self
            .load()
            .operate(t_s, s, p_acc, self.resting.get(mode) == 1)?;
        let level = s[STATE_LEVEL].round() as usize;
        let state = &self.load().ladder()[level];
        let recruited: u32 = self
            .load()
            .bundle()
            .units()
            .iter()
            .enumerate()
            .filter(|(k, _)| state.is_recruited(*k))
            .map(|(_, u)| u.muscle_count())
            .sum();
        Ok(TrackingPoint {
            t_s,
            reference_m: self.params.load.path.reference(t_s).0,
            position_m: s[STATE_POSITION],
            accumulator_gauge_pressure_pa: p_acc,
            muscle_gauge_pressure_pa: op.pressure_pa,
            required_gauge_pressure_pa: op.required_pressure_pa,
            recruited_muscles: f64::from(recruited),
            voltage_v: ext[self.voltage.0],
            armature_current_a: x[i],
            shaft_speed_rad_per_s: x[w],
            pump_flow_m3_per_s: out(b.pump, 0)?,
            relief_flow_m3_per_s: out(b.relief, 0)?,
            draw_m3_per_s: out(b.load, 0)?,
        })
    }
}

/// Bundle parameters of a SEMU: one muscle with the cross-section of the `n` muscles of a
/// bundle's first unit type, `r = √n r0`, the same bladder, braid angle and length (§1.10).
///
/// # Errors
/// [`ParamError::Inconsistent`] for a bundle with no units.
pub fn semu_params(bundle: &BundleParams) -> Result<BundleParams, ParamError> {
    let first = bundle.units.first().ok_or(ParamError::Inconsistent {
        name: "units",
        value: 0.0,
        reason: "a bundle needs at least one motor unit".into(),
    })?;
    let n: u32 = bundle.units.iter().map(|u| u.muscle_count).sum();
    let mut unit = first.clone();
    unit.name = "semu".into();
    unit.muscle_count = 1;
    unit.muscle.geometry.initial_braid_radius_m *= f64::from(n).sqrt();
    Ok(BundleParams {
        units: vec![unit],
        lag_model: bundle.lag_model,
        resistive_force: bundle.resistive_force,
    })
}

/// Which actuator lifts the load.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Actuator {
    /// One muscle with the bundle's total cross-section ([`semu_params`]).
    Semu,
    /// The AVR bundle, one valve per motor unit.
    Avr,
}

/// The Chapter IV case of `data/params/ch4_tracking.json`: path, loads, controller, pump
/// compensator and the measurement settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackingCase {
    /// Supply voltage \[V\].
    pub voltage_v: f64,
    /// Gravitational acceleration [m/s²].
    pub gravity_m_per_s2: f64,
    /// Normalised loads $m g / F_{bl,SEMU}$ studied [-].
    pub load_ratios: Vec<f64>,
    /// The load of the time responses and Figs 43–50 [-].
    pub nominal_load_ratio: f64,
    /// The nominal path.
    pub path: PathParams,
    /// The controller.
    pub controller: ControllerParams,
    /// The pressure compensator of the variable-displacement configuration.
    pub compensator: PressureCompensatorParams,
    /// Periodic-steady-state measurement.
    pub cycles: metrics::CycleSettings,
    /// Tracking criterion and bandwidth search.
    pub criterion: metrics::BandwidthCriterion,
}

impl TrackingCase {
    /// Reads the `params` of a case file.
    ///
    /// # Errors
    /// [`ParamError::Parse`] for malformed JSON or unknown fields; the errors of
    /// [`CycleSettings::validate`](metrics::CycleSettings::validate) and
    /// [`BandwidthCriterion::validate`](metrics::BandwidthCriterion::validate).
    pub fn from_json(json: &str) -> Result<TrackingCase, ParamError> {
        let case = sim_core::ParamFile::<TrackingCase>::from_json(json)?.params;
        case.cycles.validate()?;
        case.criterion.validate()?;
        Ok(case)
    }

    /// Blocked force of the SEMU of `bundle` at `source_pressure_pa` \[N\].
    ///
    /// # Errors
    /// [`SimError::Param`] for an invalid bundle, [`SimError::Eval`] from the bundle.
    pub fn semu_blocked_force_n(
        bundle: &BundleParams,
        source_pressure_pa: f64,
    ) -> Result<f64, SimError> {
        let semu = Bundle::new(semu_params(bundle)?)?;
        Ok(semu.blocked_force_n(&semu.all_recruited(), source_pressure_pa)?)
    }

    /// The run parameters of `actuator` and `operation` at load `load_ratio`, with the
    /// mass `load_ratio F_bl,SEMU / g` (`F_bl` at the relief set pressure) and the nominal
    /// path.
    ///
    /// # Errors
    /// As [`TrackingCase::semu_blocked_force_n`].
    pub fn params(
        &self,
        motor: &DcMotorParams,
        supply: &SupplyParams,
        bundle: &BundleParams,
        actuator: Actuator,
        operation: PumpOperation,
        load_ratio: f64,
    ) -> Result<TrackingParams, SimError> {
        let p_source = supply.relief.set_gauge_pressure_pa;
        let f_bl = Self::semu_blocked_force_n(bundle, p_source)?;
        Ok(TrackingParams {
            motor: motor.clone(),
            supply: supply.clone(),
            actuator: match actuator {
                Actuator::Semu => semu_params(bundle)?,
                Actuator::Avr => bundle.clone(),
            },
            load: LoadParams {
                mass_kg: load_ratio * f_bl / self.gravity_m_per_s2,
                gravity_m_per_s2: self.gravity_m_per_s2,
                path: self.path,
                controller: self.controller,
            },
            voltage_v: self.voltage_v,
            operation,
            compensator: (operation == PumpOperation::VariableDisplacement)
                .then_some(self.compensator),
        })
    }
}

const TRACKING_COLUMNS: &[Signal] = &[
    Signal::new("time", "s"),
    Signal::new("reference_position", "m"),
    Signal::new("position", "m"),
    Signal::new("accumulator_gauge_pressure", "Pa"),
    Signal::new("muscle_gauge_pressure", "Pa"),
    Signal::new("recruited_muscles", "-"),
    Signal::new("voltage", "V"),
    Signal::new("armature_current", "A"),
    Signal::new("shaft_speed", "rad/s"),
    Signal::new("pump_flow", "m^3/s"),
    Signal::new("relief_flow", "m^3/s"),
    Signal::new("valve_draw", "m^3/s"),
];

impl TrackingPoint {
    /// The point as a row of [`Model::columns`].
    fn row(&self) -> Vec<f64> {
        vec![
            self.t_s,
            self.reference_m,
            self.position_m,
            self.accumulator_gauge_pressure_pa,
            self.muscle_gauge_pressure_pa,
            self.recruited_muscles,
            self.voltage_v,
            self.armature_current_a,
            self.shaft_speed_rad_per_s,
            self.pump_flow_m3_per_s,
            self.relief_flow_m3_per_s,
            self.draw_m3_per_s,
        ]
    }
}

/// The tracking scenario as a [`Model`], for a given time: metrics are the efficiency net of
/// storage over the whole run (lift work over the electrical input less the rise of the stored
/// energies, [`TrackingLedger::stored_change_j`]; undefined if nothing was drawn), the root-mean-square and largest
/// tracking error over the samples, the lift work, the electrical input, the end time and the
/// ledger's relative residual. The cycle efficiency at periodic steady state is
/// [`metrics::cycle_metrics`].
impl Model for TrackingModel {
    type Params = TrackingParams;

    fn build(params: &TrackingParams) -> Result<TrackingModel, SimError> {
        TrackingModel::new(params)
    }

    fn columns(&self) -> &'static [Signal] {
        TRACKING_COLUMNS
    }

    fn main_traces(&self) -> &'static [&'static str] {
        &[
            "position",
            "muscle_gauge_pressure",
            "recruited_muscles",
            "armature_current",
        ]
    }

    fn end_time(&self) -> EndTime {
        EndTime::Given
    }

    fn simulate(&self, settings: &RunSettings) -> Result<Run, SimError> {
        let config = self.default_config(settings.rtol);
        let run = self.run(settings.t_end_s, &settings.output_times_s, &config)?;
        let points = run
            .trajectory
            .samples
            .iter()
            .map(|s| self.point(s.t_s, &s.x, &s.mode))
            .collect::<Result<Vec<_>, EvalError>>()?;
        let errors: Vec<f64> = points
            .iter()
            .map(|p| p.position_m - p.reference_m)
            .collect();
        let rms_error_m = if errors.is_empty() {
            0.0
        } else {
            (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt()
        };
        let max_error_m = errors.iter().fold(0.0, |m: f64, e| m.max(e.abs()));
        let l = &run.ledger;
        let metrics = vec![
            Metric::with(
                "efficiency",
                "-",
                net_efficiency(l.lift_work_j, l.electrical_input_j, l.stored_change_j()),
            ),
            Metric::new("rms_tracking_error", "m", rms_error_m),
            Metric::new("max_tracking_error", "m", max_error_m),
            Metric::new("lift_work", "J", l.lift_work_j),
            Metric::new("electrical_input", "J", l.electrical_input_j),
            Metric::new("end_time", "s", run.trajectory.final_t_s),
            Metric::new("ledger_relative_residual", "-", l.relative_residual()),
        ];
        checked(
            Run {
                rows: points.iter().map(TrackingPoint::row).collect(),
                metrics,
                ledger: ledger_rows("electrical_input", l.electrical_input_j, &l.terms()),
                blocks: l.blocks.clone(),
                outcome: run.outcome.name(),
                trajectory: run.trajectory,
            },
            settings.rtol,
        )
    }
}
