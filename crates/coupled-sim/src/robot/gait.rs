//! The climbing robot's discrete logic: stick–slip of the active legs, the mechanical stops,
//! and the gait rule that ends a step and starts the next.
//!
//! # Motion (mode slot `gait.motion`, a [`Motion`] code)
//!
//! A Karnopp stick–slip model on the body force of [`Climber::drive`]: net force `D` (muscles
//! minus springs, weight included, no friction) and static capacity `C` (`f = f_s`), with a
//! small band `δ` ([`GaitParams::stick_band`] times the weight):
//!
//! | from | guard | to |
//! |---|---|---|
//! | at lower stop, held | `D − C − δ` rises through 0 | contracting |
//! | held, at upper stop | `D + C + δ` falls through 0 | extending |
//! | contracting (extending) | `v` falls (rises) through 0 | held if `−C − δ ≤ D ≤ C + δ`, else the other way |
//! | contracting | `θ3 − θ3,max` rises through 0 | at upper stop (`v := 0`) unless `D + C + δ < 0` |
//! | extending | `θ3` falls through 0 | at lower stop (`v := 0`) unless `D − C − δ > 0` |
//!
//! Stops are inelastic: the kinetic energy they remove is booked as an impact loss. The band
//! `δ` exists for the creeping approach to equilibrium: with `f_k > f_s` the friction grows
//! with speed, the leg creeps towards `D = C` with a velocity that decays exponentially, and
//! without a band the integrator's rounding would make `v` cross zero again and again.
//!
//! # Gait rule (mode slots `gait.quiet`, `gait.step`)
//!
//! Diagonal pairs are actuated alternately; at `t = 0` the voltage is applied and pair 1 is
//! pressurised from the charged accumulator. With `v_rest`, `t_dwell` and `r` from
//! [`GaitParams`]:
//!
//! 1. The leg is *quiet* while its contraction rate is below `v_rest` (a held leg is quiet); a
//!    step starts quiet, from rest.
//! 2. A quiet leg is *settled* after `t_dwell` of uninterrupted quiet (a clock state, reset when
//!    the leg becomes quiet). A leg that accelerates past `v_rest` within `t_dwell` of the step's
//!    start, as every leg that can lift does, settles only at its contraction equilibrium.
//! 3. The step ends when the leg is settled **and** the accumulator gauge pressure is at least
//!    `r · P_op` (the seed: the cycle rate is set by the slower of contraction and refill).
//!    Then the other pair is pressurised from θ3 = 0 with its claws at the current height, and
//!    the old pair vents to the tank and springs back (massless legs: instantly). The springs'
//!    energy and the body's remaining kinetic energy are booked as vent and impact losses.
//! 4. The run stops after [`GaitParams::steps`] steps, or as soon as a step ends without any rise
//!    (the robot cannot lift: [`ClimbOutcome::CannotLift`]), or at an accumulator limit, or at
//!    [`GaitParams::max_duration_s`].

use hybrid_ode::{Crossing, EventAction};
use hydraulics::Accumulator;
use serde::{Deserialize, Serialize};
use sim_core::limits;
use sim_core::{EvalError, ParamError, validate};

use super::climber::{Climber, Drive};
use crate::scenario::{
    Component, Context, GuardId, InputId, Inputs, LocalEvent, ModeSlot, ResetContext,
    ScenarioBuilder, ScenarioError,
};
use crate::{BlockId, ExternalId};

/// How the active legs move.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Motion {
    /// Held at θ3 = 0 by the lower stop.
    AtLowerStop = 0,
    /// Sliding, muscles shortening.
    Contracting = 1,
    /// Sliding, muscles lengthening.
    Extending = 2,
    /// Held mid-stroke by static braid friction.
    Held = 3,
    /// Held at θ3,max by the upper stop.
    AtUpperStop = 4,
}

impl Motion {
    const ALL: [Motion; 5] = [
        Motion::AtLowerStop,
        Motion::Contracting,
        Motion::Extending,
        Motion::Held,
        Motion::AtUpperStop,
    ];
    /// The mode code.
    pub fn code(self) -> i32 {
        self as i32
    }
    /// The motion of a mode code (an unknown code reads as held at the lower stop).
    pub fn from_code(code: i32) -> Motion {
        Motion::ALL
            .into_iter()
            .find(|m| m.code() == code)
            .unwrap_or(Motion::AtLowerStop)
    }
    /// The stick–slip input: +1 contracting, −1 extending, 0 held.
    pub fn slip_input(self) -> f64 {
        match self {
            Motion::Contracting => 1.0,
            Motion::Extending => -1.0,
            _ => 0.0,
        }
    }
}

/// Where the leg is in the gait's rest test.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Quiet {
    /// Moving faster than the rest speed.
    Moving = 0,
    /// Quiet; the dwell clock runs.
    Quiet = 1,
    /// Quiet for the dwell time; waiting for the accumulator.
    Settled = 2,
}

impl Quiet {
    fn from_code(code: i32) -> Quiet {
        match code {
            1 => Quiet::Quiet,
            2 => Quiet::Settled,
            _ => Quiet::Moving,
        }
    }
}

/// How a climbing run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ClimbOutcome {
    /// Still running (only inside a run).
    Running = 0,
    /// All steps done.
    Completed = 1,
    /// A step ended without rising: the muscles cannot lift the robot.
    CannotLift = 2,
    /// The accumulator ran out of liquid.
    AccumulatorEmpty = 3,
    /// The accumulator gas reached its minimum volume.
    AccumulatorFull = 4,
    /// `max_duration_s` passed first.
    Timeout = 5,
}

impl ClimbOutcome {
    pub(crate) fn from_code(code: i32) -> ClimbOutcome {
        match code {
            1 => ClimbOutcome::Completed,
            2 => ClimbOutcome::CannotLift,
            3 => ClimbOutcome::AccumulatorEmpty,
            4 => ClimbOutcome::AccumulatorFull,
            _ => ClimbOutcome::Timeout,
        }
    }
}

/// The gait rule's constants ([module docs](self)), as written in a parameter file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaitParams {
    /// Steps in a run, `≥ 1`.
    pub steps: u32,
    /// Contraction rate below which the leg is quiet, `v_rest` [m/s], `> 0`.
    pub rest_speed_m_per_s: f64,
    /// Uninterrupted quiet time that makes a leg settled, `t_dwell` \[s\], `> 0`.
    pub dwell_s: f64,
    /// Accumulator pressure that counts as refilled, as a fraction `r` of the operating
    /// pressure, in `(0, 1]`.
    pub refill_pressure_ratio: f64,
    /// Longest run \[s\], `> 0`.
    pub max_duration_s: f64,
    /// The stick band `δ` as a fraction of the robot's weight, in `[0, 1]` (a numerical choice;
    /// a band as wide as the weight would hold the body at any force).
    pub stick_band: f64,
}

impl GaitParams {
    /// Checks the constants.
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] naming the first constant outside its range.
    pub fn validate(&self) -> Result<(), ParamError> {
        validate::within("steps", f64::from(self.steps), limits::REPETITIONS)?;
        validate::within(
            "rest_speed_m_per_s",
            self.rest_speed_m_per_s,
            limits::SPEED_M_PER_S,
        )?;
        validate::within("dwell_s", self.dwell_s, limits::DURATION_S)?;
        validate::in_closed(
            "refill_pressure_ratio",
            self.refill_pressure_ratio,
            1e-9,
            1.0,
        )?;
        validate::within("max_duration_s", self.max_duration_s, limits::DURATION_S)?;
        validate::in_closed("stick_band", self.stick_band, 0.0, 1.0)?;
        Ok(())
    }
}

/// Where the gait finds its states in the assembly's state vector (global indices), and the
/// block whose output 1 is the muscle inlet pressure.
#[derive(Debug, Clone, Copy)]
pub struct GaitIndices {
    /// The climber's crank angle θ3.
    pub theta: usize,
    /// The climber's body velocity.
    pub velocity: usize,
    /// The climber's step base height.
    pub base: usize,
    /// The climb meter's quiet clock.
    pub clock: usize,
    /// The accumulator's gas volume.
    pub gas: usize,
    /// The climb meter's vent loss.
    pub vent_loss: usize,
    /// The climb meter's impact loss.
    pub impact_loss: usize,
    /// The supply line (its output 1 is the muscle inlet gauge pressure).
    pub demand: BlockId,
}

/// The gait's mode slots.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GaitSlots {
    /// The [`Motion`] code.
    pub motion: ModeSlot,
    /// The [`Quiet`] code.
    pub quiet: ModeSlot,
    /// Steps completed so far.
    pub step: ModeSlot,
    /// The [`ClimbOutcome`] code the gait decided (0 while running).
    pub outcome: ModeSlot,
}

/// The gait's guards, in local numbering.
#[derive(Debug, Clone, Copy)]
struct GaitGuards {
    break_up: GuardId,
    break_down: GuardId,
    halt: GuardId,
    upper_stop: GuardId,
    lower_stop: GuardId,
    slow: GuardId,
    fast: GuardId,
    dwell: GuardId,
    refilled: GuardId,
}

/// The climbing robot's discrete logic as one [`Component`] ([module docs](self)): it drives
/// the climber's `slip` input. Stick–slip, the two stops and the gait rule share the motion
/// and quiet modes (a stop ends a slide, a halt starts the dwell), so they are one component;
/// the accumulator limits are the reusable [`crate::components::AccumulatorLimits`].
#[derive(Debug, Clone)]
pub struct Gait {
    climber: Climber,
    accumulator: Accumulator,
    gait: GaitParams,
    operating_pressure_pa: f64,
    at: GaitIndices,
    slots: GaitSlots,
    guards: GaitGuards,
    slip: InputId,
}

/// The muscle pressure at a state and mode (the muscle inlet's output, evaluated through the
/// context the gait is in).
type Pressure<'p> = &'p dyn Fn(&[f64], &[i32]) -> Result<f64, EvalError>;

impl Gait {
    /// Adds the gait as component `name`; returns a copy of it (for its [`Gait::slots`]).
    /// `operating_pressure_pa` is `P_op` of the refill rule, `slip` the climber's input it
    /// drives.
    ///
    /// # Errors
    /// A [`ScenarioError`] from the builder.
    #[allow(clippy::too_many_arguments)]
    pub fn add(
        builder: &mut ScenarioBuilder,
        name: &str,
        climber: Climber,
        accumulator: Accumulator,
        gait: GaitParams,
        operating_pressure_pa: f64,
        at: GaitIndices,
        slip: ExternalId,
    ) -> Result<Gait, ScenarioError> {
        let mut d = builder.component(name)?;
        let slots = GaitSlots {
            motion: d.mode_slot("motion", Motion::AtLowerStop.code())?,
            quiet: d.mode_slot("quiet", Quiet::Moving as i32)?,
            step: d.mode_slot("step", 0)?,
            outcome: d.mode_slot("outcome", ClimbOutcome::Running as i32)?,
        };
        let guards = GaitGuards {
            break_up: d.guard("break_up", Crossing::Rising)?,
            break_down: d.guard("break_down", Crossing::Falling)?,
            halt: d.guard("halt", Crossing::Falling)?,
            upper_stop: d.guard("upper_stop", Crossing::Rising)?,
            lower_stop: d.guard("lower_stop", Crossing::Falling)?,
            slow: d.guard("slow", Crossing::Rising)?,
            fast: d.guard("fast", Crossing::Rising)?,
            dwell: d.guard("dwell", Crossing::Rising)?,
            refilled: d.guard("refilled", Crossing::Rising)?,
        };
        let gait = Gait {
            climber,
            accumulator,
            gait,
            operating_pressure_pa,
            at,
            slots,
            guards,
            slip: d.input(slip)?,
        };
        d.finish(gait.clone());
        Ok(gait)
    }

    /// The mode slots.
    pub fn slots(&self) -> GaitSlots {
        self.slots
    }

    /// The gait constants.
    pub fn params(&self) -> &GaitParams {
        &self.gait
    }

    /// The active pair and body the gait moves.
    pub fn climber(&self) -> &Climber {
        &self.climber
    }

    /// Where it finds its states.
    pub(crate) fn indices(&self) -> &GaitIndices {
        &self.at
    }

    fn motion(&self, mode: &[i32]) -> Motion {
        Motion::from_code(self.slots.motion.get(mode))
    }

    fn drive(&self, x: &[f64], mode: &[i32], pressure: Pressure<'_>) -> Result<Drive, EvalError> {
        self.climber
            .drive(x[self.at.theta], pressure(x, mode)?.max(0.0))
    }

    fn refilled_margin_pa(&self, x: &[f64]) -> Result<f64, EvalError> {
        let p = self.accumulator.gauge_pressure_pa(x[self.at.gas])?;
        Ok(p - self.gait.refill_pressure_ratio * self.operating_pressure_pa)
    }

    /// Stops the leg on a stop or by friction: the kinetic energy goes to the impact loss.
    fn halt(&self, x: &mut [f64]) {
        x[self.at.impact_loss] += self.climber.kinetic_energy_j(x[self.at.velocity]);
        x[self.at.velocity] = 0.0;
    }

    /// Marks the leg quiet (starting the dwell clock) unless it already is.
    fn become_quiet(&self, x: &mut [f64], mode: &mut [i32]) {
        if Quiet::from_code(self.slots.quiet.get(mode)) == Quiet::Moving {
            self.slots.quiet.set(mode, Quiet::Quiet as i32);
            x[self.at.clock] = 0.0;
        }
    }

    /// The stick band `δ` \[N\].
    fn band_n(&self) -> f64 {
        self.gait.stick_band * self.climber.weight_n()
    }

    /// The motion a leg at rest in `at` takes up under `drive`.
    fn rest_motion(&self, drive: Drive, at: Motion) -> Motion {
        let (d, c) = (drive.net_force_n, drive.static_capacity_n + self.band_n());
        match at {
            Motion::AtLowerStop if d > c => Motion::Contracting,
            Motion::AtUpperStop if d < -c => Motion::Extending,
            Motion::Held if d > c => Motion::Contracting,
            Motion::Held if d < -c => Motion::Extending,
            other => other,
        }
    }

    /// Starts a step from θ3 = 0 at rest, quiet, in the motion the pressure allows.
    ///
    /// # Errors
    /// An [`EvalError`] from the muscle pressure or the climber.
    pub(crate) fn start_step(&self, cx: &mut ResetContext<'_>) -> Result<(), EvalError> {
        cx.x[self.at.theta] = 0.0;
        cx.x[self.at.velocity] = 0.0;
        cx.x[self.at.clock] = 0.0;
        self.slots.motion.set(cx.mode, Motion::AtLowerStop.code());
        self.slots.quiet.set(cx.mode, Quiet::Quiet as i32);
        let drive = self.drive(cx.x, cx.mode, &|x, mode| {
            cx.output_at(x, mode, self.at.demand, 1)
        })?;
        let motion = self.rest_motion(drive, Motion::AtLowerStop);
        self.slots.motion.set(cx.mode, motion.code());
        Ok(())
    }

    /// The motion a leg at rest in `at` takes up at the state and mode of `cx`.
    fn rest_motion_now(&self, cx: &ResetContext<'_>, at: Motion) -> Result<Motion, EvalError> {
        let drive = self.drive(cx.x, cx.mode, &|x, mode| {
            cx.output_at(x, mode, self.at.demand, 1)
        })?;
        Ok(self.rest_motion(drive, at))
    }

    /// Ends the step: vent the old pair, move the claws, start the next step or stop.
    fn end_step(&self, cx: &mut ResetContext<'_>) -> Result<EventAction, EvalError> {
        let theta = cx.x[self.at.theta];
        let rise = self.climber.leg().body_rise_with_overtravel(theta)?[0];
        cx.x[self.at.vent_loss] += self.climber.spring_energy_j(theta);
        self.halt(cx.x);
        cx.x[self.at.base] += rise;
        let step = self.slots.step.get(cx.mode) + 1;
        self.slots.step.set(cx.mode, step);
        if theta <= 0.0 {
            self.slots
                .outcome
                .set(cx.mode, ClimbOutcome::CannotLift as i32);
            return Ok(EventAction::Stop);
        }
        if step >= i32::try_from(self.gait.steps).unwrap_or(i32::MAX) {
            cx.x[self.at.theta] = 0.0;
            self.slots
                .outcome
                .set(cx.mode, ClimbOutcome::Completed as i32);
            return Ok(EventAction::Stop);
        }
        self.start_step(cx)?;
        Ok(EventAction::Continue)
    }
}

impl Component for Gait {
    /// The first step starts as every later one does (from θ3 = 0 at rest, in the motion the
    /// pressure allows).
    fn start(&self, cx: &mut ResetContext<'_>) -> Result<(), EvalError> {
        self.start_step(cx)
    }

    fn inputs(&self, _t_s: f64, mode: &[i32], inputs: &mut Inputs<'_>) {
        inputs.set(self.slip, self.motion(mode).slip_input());
    }

    fn guards(&self, cx: &Context<'_>, g: &mut [f64]) -> Result<(), EvalError> {
        let gd = &self.guards;
        let (x, mode) = (cx.x, cx.mode);
        let motion = self.motion(mode);
        let quiet = Quiet::from_code(self.slots.quiet.get(mode));
        let sliding = matches!(motion, Motion::Contracting | Motion::Extending);
        // Constants for inactive guards: −1 never rises through 0, +1 never falls through it.
        g.copy_from_slice(&[-1.0, 1.0, 1.0, -1.0, 1.0, -1.0, -1.0, -1.0, -1.0]);
        if matches!(
            motion,
            Motion::AtLowerStop | Motion::Held | Motion::AtUpperStop
        ) {
            let drive = self.drive(x, mode, &|_, _| cx.output(self.at.demand, 1))?;
            let capacity = drive.static_capacity_n + self.band_n();
            if motion != Motion::AtUpperStop {
                g[gd.break_up.local()] = drive.net_force_n - capacity;
            }
            if motion != Motion::AtLowerStop {
                g[gd.break_down.local()] = drive.net_force_n + capacity;
            }
        }
        let theta = x[self.at.theta];
        let slip = motion.slip_input();
        if sliding {
            g[gd.halt.local()] = x[self.at.velocity];
            let rate = slip * self.climber.contraction_rate_m_per_s(&x[self.at.theta..])?;
            match quiet {
                Quiet::Moving => g[gd.slow.local()] = self.gait.rest_speed_m_per_s - rate,
                _ => g[gd.fast.local()] = rate - self.gait.rest_speed_m_per_s,
            }
        }
        if motion == Motion::Contracting {
            g[gd.upper_stop.local()] = theta - self.climber.leg().params().max_crank_angle_rad;
        }
        if motion == Motion::Extending {
            g[gd.lower_stop.local()] = theta;
        }
        if quiet == Quiet::Quiet {
            g[gd.dwell.local()] = x[self.at.clock] - self.gait.dwell_s;
        }
        if quiet == Quiet::Settled {
            g[gd.refilled.local()] = self.refilled_margin_pa(x)?;
        }
        Ok(())
    }

    fn direction(&self, guard: GuardId, mode: &[i32]) -> Option<Crossing> {
        (guard == self.guards.halt && self.motion(mode) == Motion::Extending)
            .then_some(Crossing::Rising)
    }

    fn reset(
        &self,
        event: LocalEvent,
        cx: &mut ResetContext<'_>,
    ) -> Result<EventAction, EvalError> {
        let LocalEvent::Guard(guard) = event else {
            return Ok(EventAction::Continue);
        };
        let gd = &self.guards;
        let slots = &self.slots;
        if guard == gd.break_up {
            slots.motion.set(cx.mode, Motion::Contracting.code());
        } else if guard == gd.break_down {
            slots.motion.set(cx.mode, Motion::Extending.code());
        } else if guard == gd.halt {
            let next = self.rest_motion_now(cx, Motion::Held)?;
            if next == Motion::Held {
                self.halt(cx.x);
                self.become_quiet(cx.x, cx.mode);
            }
            slots.motion.set(cx.mode, next.code());
        } else if guard == gd.upper_stop || guard == gd.lower_stop {
            let (stop, limit) = if guard == gd.upper_stop {
                (
                    Motion::AtUpperStop,
                    self.climber.leg().params().max_crank_angle_rad,
                )
            } else {
                (Motion::AtLowerStop, 0.0)
            };
            self.halt(cx.x);
            cx.x[self.at.theta] = limit;
            self.become_quiet(cx.x, cx.mode);
            slots.motion.set(cx.mode, stop.code());
            let next = self.rest_motion_now(cx, stop)?;
            slots.motion.set(cx.mode, next.code());
        } else if guard == gd.slow {
            self.become_quiet(cx.x, cx.mode);
        } else if guard == gd.fast {
            slots.quiet.set(cx.mode, Quiet::Moving as i32);
        } else if guard == gd.dwell {
            if self.refilled_margin_pa(cx.x)? >= 0.0 {
                return self.end_step(cx);
            }
            slots.quiet.set(cx.mode, Quiet::Settled as i32);
        } else if guard == gd.refilled {
            return self.end_step(cx);
        }
        Ok(EventAction::Continue)
    }
}
