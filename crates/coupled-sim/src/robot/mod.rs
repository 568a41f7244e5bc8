//! The climbing robot of Chapter II as one coupled simulation (issue 5): the supply (DC motor,
//! pump, accumulator with bypass, line) feeds the active pair of muscles, which pull Hoeken
//! legs that lift the body, step after step.
//!
//! # Assembly
//!
//! The supply's six blocks wired as in [`crate::supply`] ([`SupplyBlocks`]), plus
//!
//! ```text
//! climber.muscle_flow ─► demand.demand_flow          (the muscles draw through the line)
//! demand.inlet_gauge_pressure ─► climber.inlet_gauge_pressure
//! slip (scenario) ─► climber.slip                    voltage (scenario) ─► motor.voltage
//! ```
//!
//! and the unwired `climb_meter` ([`ClimbMeter`]: the vent and impact losses that resets book,
//! and the gait's quiet clock).
//!
//! [`Climber`] is the active pair and the body (one degree of freedom, stick–slip friction);
//! [`Gait`] is the discrete logic (stops, stick–slip transitions, the gait rule), composed
//! with a constant `voltage` and the [`crate::components::AccumulatorLimits`]. The
//! valves are ideal and instantaneous, as in the dissertation's validation: the active muscles
//! see the line pressure, the vented pair is at zero gauge pressure and at rest.
//!
//! # Energy ledger
//!
//! [`ClimbLedger`]: electrical input = the [`SupplyLedger`] terms up to the hydraulic work
//! delivered at the muscle inlet, and that work = braid friction + leg damping + muscle
//! conversion loss (corrected against ideal force) + vent loss (spring energy released when a
//! pair vents) + impact loss (stops, claw changes) + spring energy stored + kinetic energy
//! stored + potential energy gained, each to integration error (a residual). Friction, damping
//! and conversion are the climber's power channels ([`climber::CLIMBER_CHANNELS`]), integrated
//! by [`Coupled`] as quadratures.
//!
//! # Efficiency and velocity
//!
//! System efficiency (eq. 33) `η = m g Δy / ∫ V I dt` over the run, from rest to rest; average
//! velocity `Δy / t_end`. A robot that cannot lift has `Δy = 0`, so `η = 0` (never NaN): it
//! drew energy and lifted nothing, the dissertation's reading (Fig. 9, claim T9). Eq. 33
//! ignores the stored energies; [`ClimbRun::net_efficiency`] counts them (the energy drawn is
//! the input less the rise of the gas, spring, kinetic, inductor and rotor energies). A run
//! that stopped short of its steps (the accumulator ran empty or full, or the time limit) has
//! no eq. 33 efficiency: over a part of a step it counts the accumulator's pre-charge as work
//! the pump paid for (a 1 kg robot that empties its accumulator in the first step would show
//! 0.22 against 0.01 around it).

pub mod climber;
mod derived;
pub mod gait;
pub mod meter;
pub mod study;

pub use climber::{
    BodyParams, CLIMBER_CHANNELS, CLIMBER_INPUTS, CLIMBER_OUTPUTS, CLIMBER_STATES, Climber, Drive,
};
pub use derived::SupplyOverrides;
pub use gait::{ClimbOutcome, Gait, GaitIndices, GaitParams, GaitSlots, Motion, Quiet};
pub use meter::ClimbMeter;

use dc_motor::{DcMotor, DcMotorParams};
use fam_model::{Fam, FamParams};
use hybrid_ode::{EventKind, InitialState, IntegratorConfig, Trajectory};
use hydraulics::{AccumulatorLimit, Supply, SupplyParams};
use linkage_kinematics::{HoekenLeg, HoekenParams};
use serde::{Deserialize, Serialize};
use sim_core::limits;
use sim_core::{EvalError, ParamError, ParamFile, Signal};

use crate::components::{AccumulatorLimits, Schedule};
use crate::model::{
    EndTime, Metric, MetricValue, Model, Run, RunSettings, Undefined, checked, ledger_rows,
    net_efficiency,
};
use crate::scenario::{ComposedScenario, ModeSlot, ScenarioBuilder};
use crate::supply::{SupplyBlocks, SupplyLedger};
use crate::{Assembly, AssemblyBuilder, BlockId, Coupled, SimError};

/// Body, gait and voltage of a robot: the `params` of `data/params/climbing_robot.json`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSetup {
    /// The body and the legs' springs.
    pub body: BodyParams,
    /// The gait rule.
    pub gait: GaitParams,
    /// Supply voltage \[V\] (Table 3: 8 V), applied at `t = 0` and held.
    pub voltage_v: f64,
    /// Operating pressure `P_op` \[Pa\], gauge (Table 3: 689 kPa), from which the supply's
    /// charge, relief and switch pressures follow ([`RobotParams::resolve`]); absent: the
    /// supply file's accumulator charge pressure.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub operating_pressure_pa: Option<f64>,
    /// Explicit values for what otherwise follows `r0` and `P_op` (absent: all derived).
    #[serde(default)]
    pub overrides: SupplyOverrides,
}

/// Everything a climbing run needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotParams {
    /// One muscle of a leg (`data/params/table3_fam.json`).
    pub fam: FamParams,
    /// The leg linkage (`data/params/hoeken_leg.json`).
    pub leg: HoekenParams,
    /// The motor (`data/params/table3_motor.json`).
    pub motor: DcMotorParams,
    /// Pump, accumulator, relief and line (`data/params/table3_supply.json`).
    pub supply: SupplyParams,
    /// Body, gait and voltage (`data/params/climbing_robot.json`).
    pub setup: RobotSetup,
}

impl RobotParams {
    /// Parameters from the contents of the five parameter files.
    ///
    /// # Errors
    /// [`ParamError::Parse`] naming the first file that does not parse.
    pub fn from_json(
        fam_json: &str,
        leg_json: &str,
        motor_json: &str,
        supply_json: &str,
        setup_json: &str,
    ) -> Result<RobotParams, ParamError> {
        Ok(RobotParams {
            fam: ParamFile::<FamParams>::from_json(fam_json)?.params,
            leg: ParamFile::<HoekenParams>::from_json(leg_json)?.params,
            motor: DcMotorParams::from_json(motor_json)?,
            supply: SupplyParams::from_json(supply_json)?,
            setup: ParamFile::<RobotSetup>::from_json(setup_json)?.params,
        })
    }
}

/// One completed step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepRecord {
    /// When the step began \[s\].
    pub start_s: f64,
    /// When it ended \[s\].
    pub end_s: f64,
    /// Body rise during the step \[m\].
    pub rise_m: f64,
}

/// The robot's energy balance over a run, every term by name \[J\].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClimbLedger {
    /// The supply side, from the electrical input to the hydraulic work delivered at the
    /// muscle inlets.
    pub supply: SupplyLedger,
    /// Braid friction $\int n F_f \dot x\,dt$.
    pub friction_loss_j: f64,
    /// Leg damping $\int n c \dot x^2 dt$.
    pub damping_loss_j: f64,
    /// Net conversion loss of the corrected force law $\int n (P\,dV/dx - F_m)\dot x\,dt$ (the
    /// climber's `conversion_loss` channel minus its `conversion_gain`).
    pub conversion_loss_j: f64,
    /// Spring energy released when a pair vents and springs back.
    pub vent_loss_j: f64,
    /// Kinetic energy removed at the stops and at claw changes.
    pub impact_loss_j: f64,
    /// Change of the active pair's spring energy.
    pub spring_stored_change_j: f64,
    /// Change of the body's kinetic energy.
    pub kinetic_stored_change_j: f64,
    /// Potential energy gained $m g \Delta y$.
    pub potential_gain_j: f64,
    /// What the terms leave unexplained (integration error), including the supply's residual.
    pub residual_j: f64,
}

impl ClimbLedger {
    /// The named terms that add up to the electrical input: the supply's losses and stored
    /// changes, then the robot's.
    pub fn terms(&self) -> Vec<(&'static str, f64)> {
        let mut terms: Vec<(&'static str, f64)> = self
            .supply
            .terms()
            .into_iter()
            .filter(|(name, _)| *name != "hydraulic_work_delivered" && *name != "residual")
            .collect();
        terms.extend([
            ("braid_friction_loss", self.friction_loss_j),
            ("leg_damping_loss", self.damping_loss_j),
            ("muscle_conversion_loss", self.conversion_loss_j),
            ("vent_loss", self.vent_loss_j),
            ("impact_loss", self.impact_loss_j),
            ("spring_stored_change", self.spring_stored_change_j),
            ("kinetic_stored_change", self.kinetic_stored_change_j),
            ("potential_gain", self.potential_gain_j),
            ("residual", self.residual_j),
        ]);
        terms
    }

    /// The change of every stored energy except the potential energy gained (the output): the
    /// supply's, the springs' and the body's kinetic energy \[J\].
    pub fn stored_change_j(&self) -> f64 {
        self.supply.stored_change_j() + self.spring_stored_change_j + self.kinetic_stored_change_j
    }

    /// `|residual| / electrical input` (0 when nothing flowed in).
    pub fn relative_residual(&self) -> f64 {
        crate::hybrid::relative_residual(self.residual_j, self.supply.electrical_input_j)
    }
}

/// A climbing run: trajectory, steps, ledger, outcome and the two figures of merit.
#[derive(Debug, Clone)]
pub struct ClimbRun {
    /// The coupled trajectory (assembly states, then the ledger's).
    pub trajectory: Trajectory,
    /// Every completed step, in order.
    pub steps: Vec<StepRecord>,
    /// The energy balance of the run.
    pub ledger: ClimbLedger,
    /// How it ended.
    pub outcome: ClimbOutcome,
    /// System efficiency `m g Δy / ∫ V I dt` (eq. 33, from rest, stored energy ignored) [-]:
    /// defined for a climb that completed its steps or could not lift (then 0: no rise);
    /// undefined when the run stopped short (an accumulator limit or the time limit), because
    /// eq. 33 over a part of a step counts the accumulator's pre-charge as if the pump had
    /// paid for the rise, or when no electrical energy went in.
    pub efficiency: MetricValue,
    /// System efficiency net of storage `m g Δy / (∫ V I dt − ΔE_stored)`
    /// ([`ClimbLedger::stored_change_j`]) [-].
    pub net_efficiency: MetricValue,
    /// Average velocity `Δy / t_end` [m/s].
    pub average_velocity_m_per_s: f64,
    /// Total rise `Δy` \[m\].
    pub total_rise_m: f64,
}

/// The block ids of the robot assembly.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RobotBlocks {
    /// The supply's blocks.
    pub supply: SupplyBlocks,
    /// The active pair and the body (`"climber"`).
    pub climber: BlockId,
    /// Vent and impact losses booked by resets, and the quiet clock (`"climb_meter"`).
    pub meter: BlockId,
}

/// The assembled robot and its gait. Build it with [`RobotModel::new`].
pub struct RobotModel {
    assembly: Assembly,
    scenario: ComposedScenario,
    gait: Gait,
    limit: ModeSlot,
    blocks: RobotBlocks,
    motor: DcMotor,
    supply: Supply,
}

impl RobotModel {
    /// Resolves the derived couplings ([`RobotParams::resolve`]), validates every parameter
    /// and assembles the robot (see the module docs).
    ///
    /// # Errors
    /// [`SimError::Param`] naming the first invalid parameter (muscle, leg, body, gait,
    /// motor, supply, or a non-positive voltage); [`SimError::Build`] if the wiring fails.
    pub fn new(params: &RobotParams) -> Result<RobotModel, SimError> {
        let params = &params.resolve()?;
        let fam = Fam::new(params.fam.clone())?;
        let leg = HoekenLeg::new(params.leg)?;
        let climber = Climber::new(fam, leg, params.setup.body)?;
        params.setup.gait.validate()?;
        sim_core::validate::within("voltage_v", params.setup.voltage_v, limits::VOLTAGE_V)?;
        let motor = DcMotor::new(params.motor.clone())?;
        let supply = Supply::new(params.supply.clone())?;

        let mut b = AssemblyBuilder::new();
        let supply_blocks = SupplyBlocks::add(&mut b, &motor, &supply);
        let c = b.add("climber", climber.clone());
        let meter = b.add("climb_meter", ClimbMeter);
        let slip = b.external(c, "slip");
        b.connect(c, "muscle_flow", supply_blocks.demand, "demand_flow");
        b.connect(
            supply_blocks.demand,
            "inlet_gauge_pressure",
            c,
            "inlet_gauge_pressure",
        );
        let assembly = b.build()?;
        let blocks = RobotBlocks {
            supply: supply_blocks,
            climber: c,
            meter,
        };
        let at = GaitIndices {
            theta: assembly.state_index(c, 0),
            velocity: assembly.state_index(c, 1),
            base: assembly.state_index(c, 2),
            clock: assembly.state_index(meter, meter::CLOCK),
            gas: assembly.state_index(supply_blocks.accumulator, 0),
            vent_loss: assembly.state_index(meter, meter::VENT_LOSS),
            impact_loss: assembly.state_index(meter, meter::IMPACT_LOSS),
            demand: supply_blocks.demand,
        };
        // The gait's guards come first, then the limits' (the integrator's guard order).
        let mut sb = ScenarioBuilder::new(&assembly);
        let gait = Gait::add(
            &mut sb,
            "gait",
            climber,
            supply.accumulator().clone(),
            params.setup.gait,
            params.operating_pressure_pa(),
            at,
            slip,
        )?;
        Schedule::constant(
            &mut sb,
            "voltage",
            supply_blocks.voltage,
            params.setup.voltage_v,
        )?;
        let limit = AccumulatorLimits::add(
            &mut sb,
            "accumulator_limits",
            supply.accumulator().clone(),
            at.gas,
        )?;
        let scenario = sb.build()?;
        Ok(RobotModel {
            assembly,
            scenario,
            gait,
            limit,
            blocks,
            motor,
            supply,
        })
    }

    /// The assembly (continuous part).
    pub fn assembly(&self) -> &Assembly {
        &self.assembly
    }
    /// The discrete part: the gait, the voltage and the accumulator limits.
    pub fn scenario(&self) -> &ComposedScenario {
        &self.scenario
    }
    /// The gait component (its mode slots and constants).
    pub fn gait(&self) -> &Gait {
        &self.gait
    }
    /// The block ids.
    pub fn blocks(&self) -> RobotBlocks {
        self.blocks
    }
    /// The active pair and body.
    pub fn climber(&self) -> &Climber {
        self.gait.climber()
    }
    /// The hybrid system the integrator sees.
    pub fn coupled(&self) -> Coupled<'_, ComposedScenario> {
        Coupled::new(&self.assembly, &self.scenario)
    }

    /// Global indices of `(crank angle, body velocity, step base height)`.
    pub fn climber_indices(&self) -> (usize, usize, usize) {
        let at = self.gait.indices();
        (at.theta, at.velocity, at.base)
    }

    /// Global indices of `(armature current, shaft speed, gas volume)`.
    pub fn supply_indices(&self) -> (usize, usize, usize) {
        let s = &self.blocks.supply;
        (
            self.assembly.state_index(s.motor, 0),
            self.assembly.state_index(s.motor, 1),
            self.gait.indices().gas,
        )
    }

    /// The start of a run: motor at rest, accumulator charged, pair 1 pressurised at θ3 = 0.
    ///
    /// # Errors
    /// [`SimError::Eval`] if the first step's stick–slip decision cannot be evaluated.
    pub fn initial_state(&self) -> Result<InitialState, SimError> {
        let mut start = self.coupled().initial_state();
        let n = self.assembly.n_states();
        start.x[self.gait.indices().gas] =
            self.supply.accumulator().params().precharge_gas_volume_m3;
        self.scenario
            .start(&self.assembly, 0.0, &mut start.x[..n], &mut start.mode)?;
        Ok(start)
    }

    /// BDF with relative tolerance `rtol` and absolute tolerances `rtol` times each state's
    /// scale: 1 A, 500 rad/s, the charge gas volume, 1 rad, 0.1 m/s, 0.1 m, 1 J and 1 s (and
    /// 1 J for the ledger and channel quadratures).
    pub fn default_config(&self, rtol: f64) -> IntegratorConfig {
        let mut model = vec![rtol; self.assembly.n_states()];
        let (_, w, gas) = self.supply_indices();
        let (_, v, base) = self.climber_indices();
        model[w] = rtol * 500.0;
        model[gas] = rtol * self.supply.accumulator().params().precharge_gas_volume_m3;
        model[v] = rtol * 0.1;
        model[base] = rtol * 0.1;
        IntegratorConfig::new(rtol, self.coupled().atol(&model, rtol))
    }

    /// Runs the gait from [`RobotModel::initial_state`], sampling at `output_times_s`.
    ///
    /// # Errors
    /// [`SimError::Integration`] if the integrator fails (with the time and state), or
    /// [`SimError::Eval`] if the start or the post-processing cannot be evaluated.
    pub fn run(
        &self,
        output_times_s: &[f64],
        config: &IntegratorConfig,
    ) -> Result<ClimbRun, SimError> {
        let start = self.initial_state()?;
        let coupled = self.coupled();
        let t_end = self.gait.params().max_duration_s;
        let trajectory = crate::simulate(&coupled, &start, t_end, output_times_s, config)?;
        let outcome = if trajectory.stopped_by_event {
            match AccumulatorLimits::limit(self.limit, &trajectory.final_mode) {
                AccumulatorLimit::Empty => ClimbOutcome::AccumulatorEmpty,
                AccumulatorLimit::Full => ClimbOutcome::AccumulatorFull,
                AccumulatorLimit::Normal => {
                    ClimbOutcome::from_code(self.gait.slots().outcome.get(&trajectory.final_mode))
                }
            }
        } else {
            ClimbOutcome::Timeout
        };
        let steps = self.steps(&trajectory);
        let ledger = self.ledger(&start.x, &trajectory.final_x)?;
        let n = self.assembly.n_states();
        let climber = self.climber();
        let total_rise_m = climber
            .body_height_m(&trajectory.final_x[self.gait.indices().theta..n])?
            - climber.body_height_m(&start.x[self.gait.indices().theta..n])?;
        let input = ledger.supply.electrical_input_j;
        let efficiency = match outcome {
            _ if input <= 0.0 => MetricValue::Undefined(Undefined::NoEnergyIn),
            ClimbOutcome::Completed | ClimbOutcome::CannotLift => {
                MetricValue::Defined(climber.weight_n() * total_rise_m / input)
            }
            ClimbOutcome::Running
            | ClimbOutcome::AccumulatorEmpty
            | ClimbOutcome::AccumulatorFull
            | ClimbOutcome::Timeout => MetricValue::Undefined(Undefined::DidNotComplete),
        };
        let average_velocity_m_per_s = if trajectory.final_t_s > 0.0 {
            total_rise_m / trajectory.final_t_s
        } else {
            0.0
        };
        let net_efficiency =
            net_efficiency(ledger.potential_gain_j, input, ledger.stored_change_j());
        Ok(ClimbRun {
            trajectory,
            steps,
            ledger,
            outcome,
            efficiency,
            net_efficiency,
            average_velocity_m_per_s,
            total_rise_m,
        })
    }

    /// The completed steps of a trajectory: every event that advanced the gait's step slot.
    fn steps(&self, trajectory: &Trajectory) -> Vec<StepRecord> {
        let base = self.gait.indices().base;
        let step = self.gait.slots().step;
        let mut start_s = 0.0;
        trajectory
            .events
            .iter()
            .filter(|e| {
                matches!(e.event, EventKind::Guard(_))
                    && step.get(&e.new_mode) > step.get(&e.old_mode)
            })
            .map(|e| {
                let record = StepRecord {
                    start_s,
                    end_s: e.t_s,
                    rise_m: e.x_after[base] - e.x_before[base],
                };
                start_s = e.t_s;
                record
            })
            .collect()
    }

    /// The named ledger between two full coupled states.
    ///
    /// # Errors
    /// [`SimError::Eval`] for a state outside the leg's stroke; [`SimError::NegativeLoss`] if a
    /// loss channel integrated to a negative energy ([`Coupled::ledger`]).
    pub fn ledger(&self, x_start: &[f64], x_end: &[f64]) -> Result<ClimbLedger, SimError> {
        let entries = self.coupled().ledger(x_start, x_end)?;
        let climber = &entries[self.blocks.climber.0];
        let loss = |name: &str| crate::supply::channel_j(climber, name);
        let (friction_loss_j, damping_loss_j, conversion_loss_j) = (
            loss("friction_loss"),
            loss("damping_loss"),
            loss("conversion_loss") - loss("conversion_gain"),
        );
        let supply =
            self.blocks
                .supply
                .ledger(&self.assembly, &self.motor, entries, x_start, x_end);
        let meter = |k: usize| {
            let idx = self.assembly.state_index(self.blocks.meter, k);
            x_end[idx] - x_start[idx]
        };
        let at = self.gait.indices();
        let c = self.climber();
        let n = self.assembly.n_states();
        let height = |x: &[f64]| c.body_height_m(&x[at.theta..n]);
        let mut ledger = ClimbLedger {
            friction_loss_j,
            damping_loss_j,
            conversion_loss_j,
            vent_loss_j: meter(meter::VENT_LOSS),
            impact_loss_j: meter(meter::IMPACT_LOSS),
            spring_stored_change_j: c.spring_energy_j(x_end[at.theta])
                - c.spring_energy_j(x_start[at.theta]),
            kinetic_stored_change_j: c.kinetic_energy_j(x_end[at.velocity])
                - c.kinetic_energy_j(x_start[at.velocity]),
            potential_gain_j: c.weight_n() * (height(x_end)? - height(x_start)?),
            residual_j: 0.0,
            supply,
        };
        let explained: f64 = ledger
            .terms()
            .iter()
            .filter(|(name, _)| *name != "residual")
            .map(|(_, v)| v)
            .sum();
        ledger.residual_j = ledger.supply.electrical_input_j - explained;
        Ok(ledger)
    }
}

impl ClimbOutcome {
    /// Snake-case name: `completed`, `cannot_lift`, `accumulator_empty`, ...
    pub fn name(self) -> &'static str {
        match self {
            ClimbOutcome::Running => "running",
            ClimbOutcome::Completed => "completed",
            ClimbOutcome::CannotLift => "cannot_lift",
            ClimbOutcome::AccumulatorEmpty => "accumulator_empty",
            ClimbOutcome::AccumulatorFull => "accumulator_full",
            ClimbOutcome::Timeout => "timeout",
        }
    }
}

const ROBOT_COLUMNS: &[Signal] = &[
    Signal::new("time", "s"),
    Signal::new("body_height", "m"),
    Signal::new("body_velocity", "m/s"),
    Signal::new("crank_angle", "rad"),
    Signal::new("armature_current", "A"),
    Signal::new("shaft_speed", "rad/s"),
    Signal::new("gas_volume", "m^3"),
];

/// The climbing robot as a [`Model`]: it runs until its gait stops it (at most
/// [`GaitParams::max_duration_s`]); metrics are the system efficiency (eq. 33; undefined if
/// the climb stopped short or no electrical energy went in, [`ClimbRun::efficiency`]), the system efficiency net of storage, the average
/// velocity, the total rise, the steps completed, the electrical input, the end time and the
/// ledger's relative residual.
impl Model for RobotModel {
    type Params = RobotParams;

    fn build(params: &RobotParams) -> Result<RobotModel, SimError> {
        RobotModel::new(params)
    }

    fn columns(&self) -> &'static [Signal] {
        ROBOT_COLUMNS
    }

    fn main_traces(&self) -> &'static [&'static str] {
        &[
            "body_height",
            "crank_angle",
            "armature_current",
            "gas_volume",
        ]
    }

    fn end_time(&self) -> EndTime {
        EndTime::Own {
            max_s: self.gait.params().max_duration_s,
        }
    }

    fn simulate(&self, settings: &RunSettings) -> Result<Run, SimError> {
        let run = self.run(
            &settings.output_times_s,
            &self.default_config(settings.rtol),
        )?;
        let (theta, velocity, _) = self.climber_indices();
        let (current, speed, gas) = self.supply_indices();
        let n = self.assembly.n_states();
        let rows = run
            .trajectory
            .samples
            .iter()
            .map(|s| {
                Ok(vec![
                    s.t_s,
                    self.climber().body_height_m(&s.x[theta..n])?,
                    s.x[velocity],
                    s.x[theta],
                    s.x[current],
                    s.x[speed],
                    s.x[gas],
                ])
            })
            .collect::<Result<Vec<_>, EvalError>>()?;
        let l = &run.ledger;
        let input = l.supply.electrical_input_j;
        let metrics = vec![
            Metric::with("efficiency", "-", run.efficiency),
            Metric::with("net_efficiency", "-", run.net_efficiency),
            Metric::new("average_velocity", "m/s", run.average_velocity_m_per_s),
            Metric::new("total_rise", "m", run.total_rise_m),
            Metric::new("steps", "-", run.steps.len() as f64),
            Metric::new("electrical_input", "J", input),
            Metric::new("end_time", "s", run.trajectory.final_t_s),
            Metric::new("ledger_relative_residual", "-", l.relative_residual()),
        ];
        checked(
            Run {
                rows,
                metrics,
                ledger: ledger_rows("electrical_input", input, &l.terms()),
                blocks: l.supply.blocks.clone(),
                outcome: run.outcome.name(),
                trajectory: run.trajectory,
            },
            settings.rtol,
        )
    }
}
