//! The climbing robot's discrete logic: stick–slip of the active legs, the mechanical stops,
//! and the gait rule that ends a step and starts the next.
//!
//! # Motion (mode entry [`MODE_MOTION`], a [`Motion`] code)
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
//! # Gait rule (mode entries [`MODE_QUIET`], [`MODE_STEP`])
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

use hybrid_ode::{Crossing, EventAction, EventKind};
use hydraulics::Accumulator;
use serde::{Deserialize, Serialize};
use sim_core::{EvalError, ParamError, validate};

use super::climber::{Climber, Drive};
use crate::supply::EXT_VOLTAGE;
use crate::{Assembly, BlockId, Scenario};

/// Index of the stick–slip input in the external-input vector.
pub const EXT_SLIP: usize = 1;

/// Mode entry: the [`Motion`] code.
pub const MODE_MOTION: usize = 0;
/// Mode entry: the [`Quiet`] code.
pub const MODE_QUIET: usize = 1;
/// Mode entry: steps completed so far.
pub const MODE_STEP: usize = 2;
/// Mode entry: the [`ClimbOutcome`] code (0 while running).
pub const MODE_OUTCOME: usize = 3;

/// Guard: breakaway upwards (`D − C`, rising).
pub const GUARD_BREAK_UP: usize = 0;
/// Guard: breakaway downwards (`D + C`, falling).
pub const GUARD_BREAK_DOWN: usize = 1;
/// Guard: the body velocity reaches zero while sliding.
pub const GUARD_HALT: usize = 2;
/// Guard: the upper stop.
pub const GUARD_UPPER_STOP: usize = 3;
/// Guard: the lower stop.
pub const GUARD_LOWER_STOP: usize = 4;
/// Guard: the contraction rate falls below the rest speed.
pub const GUARD_SLOW: usize = 5;
/// Guard: the contraction rate rises above the rest speed.
pub const GUARD_FAST: usize = 6;
/// Guard: the quiet clock reaches the dwell time.
pub const GUARD_DWELL: usize = 7;
/// Guard: the accumulator reaches the refill pressure.
pub const GUARD_REFILLED: usize = 8;
/// Guard: the accumulator is empty of liquid.
pub const GUARD_EMPTY: usize = 9;
/// Guard: the accumulator gas is at its minimum volume.
pub const GUARD_FULL: usize = 10;
const N_GUARDS: usize = 11;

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
    /// The stick band `δ` as a fraction of the robot's weight, `≥ 0` (a numerical choice).
    pub stick_band: f64,
}

impl GaitParams {
    /// Checks the constants.
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] naming the first constant outside its range.
    pub fn validate(&self) -> Result<(), ParamError> {
        validate::in_closed("steps", f64::from(self.steps), 1.0, f64::MAX)?;
        validate::positive("rest_speed_m_per_s", self.rest_speed_m_per_s)?;
        validate::positive("dwell_s", self.dwell_s)?;
        validate::in_closed(
            "refill_pressure_ratio",
            self.refill_pressure_ratio,
            1e-9,
            1.0,
        )?;
        validate::positive("max_duration_s", self.max_duration_s)?;
        validate::non_negative("stick_band", self.stick_band)?;
        Ok(())
    }
}

/// Where the gait finds its states in the assembly's state vector, and the block whose output
/// is the muscle pressure.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GaitIndices {
    pub theta: usize,
    pub velocity: usize,
    pub base: usize,
    pub clock: usize,
    pub gas: usize,
    pub vent_loss: usize,
    pub impact_loss: usize,
    pub demand: BlockId,
}

/// The climbing robot's [`Scenario`] ([module docs](self)).
#[derive(Debug, Clone)]
pub struct GaitScenario {
    pub(crate) climber: Climber,
    pub(crate) accumulator: Accumulator,
    pub(crate) gait: GaitParams,
    pub(crate) voltage_v: f64,
    pub(crate) operating_pressure_pa: f64,
    pub(crate) at: GaitIndices,
}

impl GaitScenario {
    fn external(&self, mode: &[i32]) -> [f64; 2] {
        let mut ext = [0.0; 2];
        ext[EXT_VOLTAGE] = self.voltage_v;
        ext[EXT_SLIP] = Motion::from_code(mode[MODE_MOTION]).slip_input();
        ext
    }

    fn drive(
        &self,
        assembly: &Assembly,
        t_s: f64,
        x: &[f64],
        mode: &[i32],
    ) -> Result<Drive, EvalError> {
        let p = assembly.output(t_s, x, &self.external(mode), self.at.demand, 1)?;
        self.climber.drive(x[self.at.theta], p.max(0.0))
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
        if Quiet::from_code(mode[MODE_QUIET]) == Quiet::Moving {
            mode[MODE_QUIET] = Quiet::Quiet as i32;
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
    pub(crate) fn start_step(
        &self,
        assembly: &Assembly,
        t_s: f64,
        x: &mut [f64],
        mode: &mut [i32],
    ) -> Result<(), EvalError> {
        x[self.at.theta] = 0.0;
        x[self.at.velocity] = 0.0;
        x[self.at.clock] = 0.0;
        mode[MODE_MOTION] = Motion::AtLowerStop.code();
        mode[MODE_QUIET] = Quiet::Quiet as i32;
        let motion = self.rest_motion(self.drive(assembly, t_s, x, mode)?, Motion::AtLowerStop);
        mode[MODE_MOTION] = motion.code();
        Ok(())
    }

    /// Ends the step: vent the old pair, move the claws, start the next step or stop.
    fn end_step(
        &self,
        assembly: &Assembly,
        t_s: f64,
        x: &mut [f64],
        mode: &mut [i32],
    ) -> Result<EventAction, EvalError> {
        let theta = x[self.at.theta];
        let rise = self.climber.leg().body_rise_with_overtravel(theta)?[0];
        x[self.at.vent_loss] += self.climber.spring_energy_j(theta);
        self.halt(x);
        x[self.at.base] += rise;
        mode[MODE_STEP] += 1;
        if theta <= 0.0 {
            mode[MODE_OUTCOME] = ClimbOutcome::CannotLift as i32;
            return Ok(EventAction::Stop);
        }
        if mode[MODE_STEP] >= i32::try_from(self.gait.steps).unwrap_or(i32::MAX) {
            x[self.at.theta] = 0.0;
            mode[MODE_OUTCOME] = ClimbOutcome::Completed as i32;
            return Ok(EventAction::Stop);
        }
        self.start_step(assembly, t_s, x, mode)?;
        Ok(EventAction::Continue)
    }
}

impl Scenario for GaitScenario {
    fn initial_mode(&self) -> Vec<i32> {
        vec![
            Motion::AtLowerStop.code(),
            Quiet::Moving as i32,
            0,
            ClimbOutcome::Running as i32,
        ]
    }

    fn external_inputs(&self, _t_s: f64, mode: &[i32], external: &mut [f64]) {
        external.copy_from_slice(&self.external(mode));
    }

    fn n_guards(&self) -> usize {
        N_GUARDS
    }

    fn guards(
        &self,
        assembly: &Assembly,
        t_s: f64,
        x: &[f64],
        mode: &[i32],
        g: &mut [f64],
    ) -> Result<(), EvalError> {
        let motion = Motion::from_code(mode[MODE_MOTION]);
        let quiet = Quiet::from_code(mode[MODE_QUIET]);
        let sliding = matches!(motion, Motion::Contracting | Motion::Extending);
        // Constants for inactive guards: −1 never rises through 0, +1 never falls through it.
        g.copy_from_slice(&[-1.0, 1.0, 1.0, -1.0, 1.0, -1.0, -1.0, -1.0, -1.0, 1.0, 1.0]);
        if matches!(
            motion,
            Motion::AtLowerStop | Motion::Held | Motion::AtUpperStop
        ) {
            let drive = self.drive(assembly, t_s, x, mode)?;
            let capacity = drive.static_capacity_n + self.band_n();
            if motion != Motion::AtUpperStop {
                g[GUARD_BREAK_UP] = drive.net_force_n - capacity;
            }
            if motion != Motion::AtLowerStop {
                g[GUARD_BREAK_DOWN] = drive.net_force_n + capacity;
            }
        }
        let theta = x[self.at.theta];
        let slip = motion.slip_input();
        if sliding {
            g[GUARD_HALT] = x[self.at.velocity];
            let rate = slip * self.climber.contraction_rate_m_per_s(&x[self.at.theta..])?;
            match quiet {
                Quiet::Moving => g[GUARD_SLOW] = self.gait.rest_speed_m_per_s - rate,
                _ => g[GUARD_FAST] = rate - self.gait.rest_speed_m_per_s,
            }
        }
        if motion == Motion::Contracting {
            g[GUARD_UPPER_STOP] = theta - self.climber.leg().params().max_crank_angle_rad;
        }
        if motion == Motion::Extending {
            g[GUARD_LOWER_STOP] = theta;
        }
        if quiet == Quiet::Quiet {
            g[GUARD_DWELL] = x[self.at.clock] - self.gait.dwell_s;
        }
        if quiet == Quiet::Settled {
            g[GUARD_REFILLED] = self.refilled_margin_pa(x)?;
        }
        let v_g = x[self.at.gas];
        g[GUARD_EMPTY] = self.accumulator.empty_guard_m3(v_g);
        g[GUARD_FULL] = self.accumulator.full_guard_m3(v_g);
        Ok(())
    }

    fn guard_direction(&self, guard_idx: usize, mode: &[i32]) -> Crossing {
        match guard_idx {
            GUARD_HALT if Motion::from_code(mode[MODE_MOTION]) == Motion::Extending => {
                Crossing::Rising
            }
            GUARD_BREAK_DOWN | GUARD_HALT | GUARD_LOWER_STOP | GUARD_EMPTY | GUARD_FULL => {
                Crossing::Falling
            }
            _ => Crossing::Rising,
        }
    }

    fn reset(
        &self,
        assembly: &Assembly,
        event: EventKind,
        t_s: f64,
        x: &mut [f64],
        mode: &mut [i32],
    ) -> Result<EventAction, EvalError> {
        let EventKind::Guard(guard) = event else {
            return Ok(EventAction::Continue);
        };
        match guard {
            GUARD_BREAK_UP => mode[MODE_MOTION] = Motion::Contracting.code(),
            GUARD_BREAK_DOWN => mode[MODE_MOTION] = Motion::Extending.code(),
            GUARD_HALT => {
                let next = self.rest_motion(self.drive(assembly, t_s, x, mode)?, Motion::Held);
                if next == Motion::Held {
                    self.halt(x);
                    self.become_quiet(x, mode);
                }
                mode[MODE_MOTION] = next.code();
            }
            GUARD_UPPER_STOP | GUARD_LOWER_STOP => {
                let (stop, limit) = if guard == GUARD_UPPER_STOP {
                    (
                        Motion::AtUpperStop,
                        self.climber.leg().params().max_crank_angle_rad,
                    )
                } else {
                    (Motion::AtLowerStop, 0.0)
                };
                self.halt(x);
                x[self.at.theta] = limit;
                self.become_quiet(x, mode);
                mode[MODE_MOTION] = stop.code();
                let next = self.rest_motion(self.drive(assembly, t_s, x, mode)?, stop);
                mode[MODE_MOTION] = next.code();
            }
            GUARD_SLOW => self.become_quiet(x, mode),
            GUARD_FAST => mode[MODE_QUIET] = Quiet::Moving as i32,
            GUARD_DWELL => {
                if self.refilled_margin_pa(x)? >= 0.0 {
                    return self.end_step(assembly, t_s, x, mode);
                }
                mode[MODE_QUIET] = Quiet::Settled as i32;
            }
            GUARD_REFILLED => return self.end_step(assembly, t_s, x, mode),
            GUARD_EMPTY => {
                mode[MODE_OUTCOME] = ClimbOutcome::AccumulatorEmpty as i32;
                return Ok(EventAction::Stop);
            }
            GUARD_FULL => {
                mode[MODE_OUTCOME] = ClimbOutcome::AccumulatorFull as i32;
                return Ok(EventAction::Stop);
            }
            _ => {}
        }
        Ok(EventAction::Continue)
    }
}
