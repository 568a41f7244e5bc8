//! The Chapter IV actuator as one block: a hanging mass on a SEMU or an AVR bundle of
//! identical muscles, one ideal pressure-control valve per motor unit, and the tracking
//! controller that commands the valves (reconstruction §§1.10–1.11, gaps 12–13).
//!
//! # Plant
//!
//! Strain `ε = x/l0` (contraction `x` lifts the mass), bundle force from the recruitment crate
//! (elastic-bladder model E1, slack-braid lag), so for the recruited units at one valve
//! pressure `P ≥ P_eng(ε)` (the engagement pressure, `P_th` at `ε = 0`, `P_lag(ε)` above):
//!
//! ```text
//! F(ε, P) = α(ε) (P − P_eng(ε)),   α(ε) = Σ_recruited n_i V'(ε)/l0  [m²]
//! m ẍ = F − m g,                   Q = dV/dt = α(ε) ẋ               [m³/s]
//! ```
//!
//! (`F = Σ n_i [P V'(ε) − U'(ε)]/l0` is linear in `P` while the braid bears, and vanishes at
//! `P_eng`.) The muscle fluid is incompressible and the valve is an ideal pressure control
//! (§1.11): the valve pressure is algebraic, `P = clamp(P_req, P_eng(ε), P_supply)`.
//!
//! # Controller
//!
//! Feedforward plus feedback on the raised-cosine path `x_ref = (x_max/2)(1 − cos 2πft)`:
//! `F_target = m (g + ẍ_ref + ω_c² (x_ref − x) + 2ζω_c (ẋ_ref − ẋ))` and
//! `P_req = P_eng(ε) + F_target/α(ε)` (exact inverse dynamics of the plant, so unsaturated
//! tracking error decays as a second-order system at `ω_c`). The supply pressure caps `P`
//! (the force-, flow- and pressure-limited regime); the floor `P_eng` means the valve never
//! pushes (`F ≥ 0`).
//!
//! # Valves and energy
//!
//! Contraction (`Q > 0`) fills from the supply node, extension vents to the tank at 0 Pa
//! (the routing of [`hydraulics::ValvePosition`]). Power in: `P_supply Q⁺`; dissipated:
//! fill throttling `(P_supply − P) Q⁺` plus venting `P Q⁻` (the descending load's potential
//! energy is thrown away there); stored: `½ m ẋ² + m g x + U(ε)` with `U` the recruited
//! bladders' strain energy. Since `P dV = F dx + dU`, the balance is exact.
//!
//! Power channels ([`LOAD_CHANNELS`]): the losses `fill_loss` and `vent_loss`, which sum to
//! the dissipation, and the meter `lift_work` $m g \max(\dot x, 0)$ (the useful work, the
//! potential energy gained on upstrokes), integrated by [`crate::Coupled`] as quadratures.
//!
//! Recruitment level, landing on the rest stop and lifting off are the scenario's
//! events; the level is a state of this block with zero derivative (so the block's stored
//! energy sees it), `resting` is an external input.

use super::controller::{InverseDynamics, check_identical_units, linear_force};
use recruitment::{Bundle, RecruitmentState};
use serde::{Deserialize, Serialize};
use sim_core::limits;
use sim_core::{
    Bound, EnergyAccounting, EvalError, JacobianSink, ParamError, PowerChannel, PowerFlows, Range,
    Signal, Subsystem, validate,
};
use std::f64::consts::TAU;

const NAME: &str = "tracked_load";

/// How far below the rest stop a position may be and still count as on it \[m\] (a numerical
/// setting: 1 µm, well above the landing event's location error and far below any stroke).
pub const STOP_TOLERANCE_M: f64 = 1e-6;

/// Most motor units a bundle may have here (the recruitment ladder has `2^n − 1` levels).
pub const MAX_UNITS: usize = 8;

/// Index of the position state.
pub(crate) const STATE_POSITION: usize = 0;
/// Index of the velocity state.
pub(crate) const STATE_VELOCITY: usize = 1;
/// Index of the recruitment-level state (zero derivative; changed by resets).
pub(crate) const STATE_LEVEL: usize = 2;

const STATES: &[Signal] = &[
    Signal::new("position", "m"),
    Signal::new("velocity", "m/s"),
    Signal::new("recruitment_level", "-"),
];

/// Power channels of [`TrackedLoad`]: the losses `fill_loss` $(P_{supply} - P) Q^+$ and
/// `vent_loss` $P Q^-$, and the meter `lift_work` $m g \max(\dot x, 0)$, in W.
pub const LOAD_CHANNELS: &[PowerChannel] = &[
    PowerChannel::loss("fill_loss"),
    PowerChannel::loss("vent_loss"),
    PowerChannel::meter("lift_work"),
];
/// Number of the load block's states.
pub(crate) const N_STATES: usize = STATES.len();
const INPUTS: &[Signal] = &[
    Signal::new("supply_gauge_pressure", "Pa"),
    Signal::new("resting", "-"),
];
const OUTPUTS: &[Signal] = &[Signal::new("draw", "m^3/s")];

/// The prescribed path: raised cosine of amplitude (peak-to-peak stroke) `amplitude_m` and
/// frequency `frequency_hz` (§1.10).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathParams {
    /// Stroke $x_{max}$ \[m\], `> 0`.
    pub amplitude_m: f64,
    /// Frequency $f$ \[Hz\], `> 0`.
    pub frequency_hz: f64,
}

impl PathParams {
    /// `(x_ref, ẋ_ref, ẍ_ref)` at `t_s` [m, m/s, m/s²].
    pub fn reference(&self, t_s: f64) -> (f64, f64, f64) {
        let w = TAU * self.frequency_hz;
        let half = 0.5 * self.amplitude_m;
        let (s, c) = (w * t_s).sin_cos();
        (half * (1.0 - c), half * w * s, half * w * w * c)
    }

    /// Period \[s\].
    pub fn period_s(&self) -> f64 {
        1.0 / self.frequency_hz
    }
}

/// Tracking controller and recruitment switching (assumptions, `data/params/ch4_tracking.json`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerParams {
    /// Closed-loop natural frequency of the position error $\omega_c$ [rad/s], `> 0`.
    pub natural_frequency_rad_per_s: f64,
    /// Closed-loop damping ratio $\zeta$ [-], `> 0`.
    pub damping_ratio: f64,
    /// Recruit the next level when the required pressure exceeds this fraction of the supply
    /// pressure [-], in (0, 1].
    pub recruit_up_fraction: f64,
    /// Release to the level below when its peak feedforward pressure along the whole path is
    /// below this fraction of the supply pressure [-], in (0, `recruit_up_fraction`): the
    /// hysteresis band.
    pub recruit_down_fraction: f64,
}

/// The load, actuator and controller of a tracking run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadParams {
    /// Hanging mass \[kg\], `> 0`.
    pub mass_kg: f64,
    /// Gravitational acceleration [m/s²], `> 0`.
    pub gravity_m_per_s2: f64,
    /// The path.
    pub path: PathParams,
    /// The controller.
    pub controller: ControllerParams,
}

/// Which branch of the valve clamp is active.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum ValveRegime {
    /// `P = P_req`: the path is followed (error dynamics of the controller).
    Tracking,
    /// `P = P_supply < P_req`: not enough supply pressure.
    Saturated,
    /// `P = P_eng > P_req`: the valve cannot pull; the bundle makes no force (also
    /// `P = P_supply < P_eng`: the supply cannot engage the braid).
    Floor,
}

/// The actuator at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Operating {
    /// Strain \[-\].
    pub strain: f64,
    /// $\alpha = \partial F/\partial P$ of the recruited units \[m²\].
    pub area_m2: f64,
    /// $\partial\alpha/\partial x$ \[m\].
    pub darea_dposition_m: f64,
    /// Engagement pressure $P_{eng}(\varepsilon)$ \[Pa\].
    pub engagement_pressure_pa: f64,
    /// Force the controller asks for \[N\].
    pub target_force_n: f64,
    /// Valve pressure the controller asks for \[Pa\].
    pub required_pressure_pa: f64,
    /// Valve (muscle) pressure after the clamp \[Pa\].
    pub pressure_pa: f64,
    /// The clamp branch.
    pub regime: ValveRegime,
    /// Bundle force \[N\].
    pub force_n: f64,
    /// Muscle volume rate $Q = \alpha\dot x$ [m³/s] (0 while resting).
    pub flow_m3_per_s: f64,
}

/// How a tracking run starts ([`TrackedLoad::plan`]).
#[derive(Debug, Clone, PartialEq)]
pub struct StartPlan {
    /// Peak feedforward pressure of each ladder level along the whole path \[Pa\].
    pub peak_pressure_pa: Vec<f64>,
    /// The starting ladder level.
    pub level: usize,
}

/// The Chapter IV actuator block (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct TrackedLoad {
    bundle: Bundle,
    params: LoadParams,
    ladder: Vec<RecruitmentState>,
    controller: InverseDynamics,
}

fn bad(name: &'static str, value: f64, reason: &str) -> ParamError {
    ParamError::Inconsistent {
        name,
        value,
        reason: reason.to_owned(),
    }
}

impl TrackedLoad {
    /// Validates the load and the bundle and builds the recruitment ladder: every non-empty
    /// set of units, ordered by recruited muscle count (ties by unit order).
    ///
    /// # Errors
    /// [`ParamError`] naming the field: non-positive mass, gravity, amplitude, frequency or
    /// gains; switching fractions out of order; a bundle with more than [`MAX_UNITS`] units,
    /// with units of different muscles (the controller drives them at one pressure), with the
    /// contact-at-threshold lag model, or whose stroke `amplitude_m / l0` reaches the muscles'
    /// ideal free strain.
    pub fn new(bundle: Bundle, params: LoadParams) -> Result<TrackedLoad, ParamError> {
        let c = &params.controller;
        let controller = InverseDynamics::new(
            params.mass_kg,
            params.gravity_m_per_s2,
            c.natural_frequency_rad_per_s,
            c.damping_ratio,
        )?;
        validate::within("amplitude_m", params.path.amplitude_m, limits::LENGTH_M)?;
        validate::within("frequency_hz", params.path.frequency_hz, limits::FREQUENCY)?;
        validate::in_open(
            "recruit_up_fraction",
            c.recruit_up_fraction,
            0.0,
            1.0 + 1e-12,
        )?;
        validate::in_open(
            "recruit_down_fraction",
            c.recruit_down_fraction,
            0.0,
            c.recruit_up_fraction,
        )?;
        let units = bundle.params().units.clone();
        if units.len() > MAX_UNITS {
            return Err(bad(
                "units",
                units.len() as f64,
                "at most 8 motor units (255 recruitment levels)",
            ));
        }
        check_identical_units(&bundle)?;
        let l0 = bundle.initial_length_m();
        let free = bundle.units()[0].geometry().ideal_free_strain();
        if params.path.amplitude_m / l0 >= free {
            return Err(ParamError::OutOfRange {
                name: "amplitude_m",
                value: params.path.amplitude_m,
                range: Range {
                    min: Bound::Exclusive(0.0),
                    max: Bound::Exclusive(free * l0),
                },
            });
        }
        let n = units.len();
        let mut ladder: Vec<(u32, usize, RecruitmentState)> = (1..(1usize << n))
            .map(|mask| {
                let recruited: Vec<bool> = (0..n).map(|i| mask & (1 << i) != 0).collect();
                let count = (0..n)
                    .filter(|&i| recruited[i])
                    .map(|i| units[i].muscle_count)
                    .sum();
                (count, mask, RecruitmentState::new(recruited))
            })
            .collect();
        ladder.sort_by_key(|(count, mask, _)| (*count, *mask));
        Ok(TrackedLoad {
            bundle,
            params,
            ladder: ladder.into_iter().map(|(_, _, s)| s).collect(),
            controller,
        })
    }

    /// The bundle.
    pub fn bundle(&self) -> &Bundle {
        &self.bundle
    }
    /// The load parameters.
    pub fn params(&self) -> &LoadParams {
        &self.params
    }
    /// The recruitment ladder (level `k` is `ladder()[k]`).
    pub fn ladder(&self) -> &[RecruitmentState] {
        &self.ladder
    }
    /// Weight $m g$ \[N\].
    pub fn weight_n(&self) -> f64 {
        self.params.mass_kg * self.params.gravity_m_per_s2
    }

    fn level_index(&self, level: f64) -> Result<usize, EvalError> {
        let top = (self.ladder.len() - 1) as f64;
        let k = validate::domain(NAME, "recruitment_level", level.round(), 0.0, top)?;
        Ok(k as usize)
    }

    /// Strain at `position_m`; positions within [`STOP_TOLERANCE_M`] below the stop count as
    /// the stop (the landing event is located only to the integrator's tolerance).
    fn strain(&self, position_m: f64) -> Result<f64, EvalError> {
        let upper = self.bundle.units()[0].geometry().ideal_free_strain();
        let pos = if (-STOP_TOLERANCE_M..0.0).contains(&position_m) {
            0.0
        } else {
            position_m
        };
        validate::domain(
            NAME,
            "strain",
            pos / self.bundle.initial_length_m(),
            0.0,
            upper,
        )
    }

    /// `(α, ∂α/∂x, P_eng)` of recruitment level `level` at `position_m`.
    fn linear_force(&self, position_m: f64, level: usize) -> Result<(f64, f64, f64), EvalError> {
        let f = linear_force(&self.bundle, &self.ladder[level], self.strain(position_m)?)?;
        Ok((f.area_m2, f.darea_dposition_m, f.engagement_pressure_pa))
    }

    /// The controller's force target at `(t, x, ẋ)` \[N\].
    fn target_force_n(&self, t_s: f64, position_m: f64, velocity_m_per_s: f64) -> f64 {
        self.controller.target_force_n(
            self.params.path.reference(t_s),
            position_m,
            velocity_m_per_s,
        )
    }

    /// Valve pressure that recruitment level `level` needs at `(t, x, ẋ)`, before the clamp
    /// \[Pa\].
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a strain outside `[0, ideal free strain)` or a bad level.
    pub fn required_pressure_pa(
        &self,
        t_s: f64,
        position_m: f64,
        velocity_m_per_s: f64,
        level: f64,
    ) -> Result<f64, EvalError> {
        let k = self.level_index(level)?;
        let (area, _, p_eng) = self.linear_force(position_m, k)?;
        Ok(p_eng + self.target_force_n(t_s, position_m, velocity_m_per_s) / area)
    }

    /// Feedforward valve pressure of level `level` with the load exactly on `path` at `t_s`
    /// (any path, not only the controller's) \[Pa\].
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a strain outside `[0, ideal free strain)`.
    pub fn feedforward_pressure_pa(
        &self,
        path: &PathParams,
        t_s: f64,
        level: usize,
    ) -> Result<f64, EvalError> {
        let (x, _, a) = path.reference(t_s);
        let (area, _, p_eng) = self.linear_force(x, level)?;
        let p = &self.params;
        Ok(p_eng + p.mass_kg * (p.gravity_m_per_s2 + a) / area)
    }

    /// The actuator at block state `x` with supply pressure `supply_gauge_pressure_pa`.
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a strain outside `[0, ideal free strain)`, a bad level,
    /// or a non-finite input. A supply pressure below the engagement pressure gives the
    /// [`ValveRegime::Floor`] with `P = P_supply` and no force; the bundle's lag-regime fluid is
    /// not modelled there (the ledger would show it as a residual), but the accumulator's
    /// empty guard stops a run long before (at 1 L, 50 % gas and 450 kPa, empty is 174 kPa;
    /// `P_eng` of the Ch. IV muscle is below 100 kPa over the stroke).
    pub fn operate(
        &self,
        t_s: f64,
        x: &[f64],
        supply_gauge_pressure_pa: f64,
        resting: bool,
    ) -> Result<Operating, EvalError> {
        let p_s = validate::domain(
            NAME,
            "supply_gauge_pressure_pa",
            supply_gauge_pressure_pa,
            f64::MIN,
            f64::MAX,
        )?;
        let (pos, vel) = (x[STATE_POSITION], x[STATE_VELOCITY]);
        validate::domain(NAME, "velocity_m_per_s", vel, f64::MIN, f64::MAX)?;
        let k = self.level_index(x[STATE_LEVEL])?;
        let (area, darea, p_eng) = self.linear_force(pos, k)?;
        let target = self.target_force_n(t_s, pos, vel);
        let p_req = p_eng + target / area;
        let (pressure, regime) = if p_s < p_eng {
            (p_s, ValveRegime::Floor)
        } else if p_req > p_s {
            (p_s, ValveRegime::Saturated)
        } else if p_req < p_eng {
            (p_eng, ValveRegime::Floor)
        } else {
            (p_req, ValveRegime::Tracking)
        };
        Ok(Operating {
            strain: self.strain(pos)?,
            area_m2: area,
            darea_dposition_m: darea,
            engagement_pressure_pa: p_eng,
            target_force_n: target,
            required_pressure_pa: p_req,
            pressure_pa: pressure,
            regime,
            force_n: area * (pressure - p_eng).max(0.0),
            flow_m3_per_s: if resting { 0.0 } else { area * vel },
        })
    }

    /// The start of a run at supply pressure `supply_gauge_pressure_pa` (module docs of
    /// [`crate::tracking`]): the peak feedforward pressure of every level along the path
    /// ([`analytic::peak_required_pressure_pa`](super::analytic::peak_required_pressure_pa))
    /// and the smallest level whose peak is at most `ρ_up` of that pressure (the top level if
    /// none is).
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] if the path leaves the strain domain.
    pub fn plan(&self, supply_gauge_pressure_pa: f64) -> Result<StartPlan, EvalError> {
        let path = self.params.path;
        let peak_pressure_pa = (0..self.ladder.len())
            .map(|k| super::analytic::peak_required_pressure_pa(self, &path, k))
            .collect::<Result<Vec<f64>, EvalError>>()?;
        let up = self.params.controller.recruit_up_fraction * supply_gauge_pressure_pa;
        let level = peak_pressure_pa
            .iter()
            .position(|&p| p <= up)
            .unwrap_or(peak_pressure_pa.len() - 1);
        Ok(StartPlan {
            peak_pressure_pa,
            level,
        })
    }

    /// Whether the load at block state `x` rests on the stop at supply pressure
    /// `supply_gauge_pressure_pa` and time `t_s`: the bundle pulls at most its weight.
    ///
    /// # Errors
    /// As [`TrackedLoad::operate`].
    pub fn rests(
        &self,
        t_s: f64,
        x: &[f64],
        supply_gauge_pressure_pa: f64,
    ) -> Result<bool, EvalError> {
        Ok(self
            .operate(t_s, x, supply_gauge_pressure_pa, false)?
            .force_n
            <= self.weight_n())
    }

    /// Fluid volume held by recruitment level `level` at `position_m`, above rest \[m³\].
    ///
    /// # Errors
    /// As [`TrackedLoad::operate`].
    pub fn volume_m3(&self, position_m: f64, level: f64) -> Result<f64, EvalError> {
        Ok(self.engaged(position_m, level)?.volume_m3)
    }

    /// Strain energy of the recruited bladders at `position_m`, above rest \[J\].
    ///
    /// # Errors
    /// As [`TrackedLoad::operate`].
    pub fn elastic_energy_j(&self, position_m: f64, level: f64) -> Result<f64, EvalError> {
        Ok(self.engaged(position_m, level)?.elastic_energy_j)
    }

    fn engaged(&self, position_m: f64, level: f64) -> Result<recruitment::BundleEval, EvalError> {
        let k = self.level_index(level)?;
        let (_, _, p_eng) = self.linear_force(position_m, k)?;
        self.bundle
            .evaluate_state(self.strain(position_m)?, &self.ladder[k], p_eng)
    }

    fn is_resting(u: &[f64]) -> bool {
        u[1] > 0.5
    }
}

impl Subsystem for TrackedLoad {
    fn name(&self) -> &'static str {
        NAME
    }
    fn states(&self) -> &'static [Signal] {
        STATES
    }
    fn inputs(&self) -> &'static [Signal] {
        INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        OUTPUTS
    }
    /// At rest on the stop, level 0 (the scenario sets the level).
    fn initial_state(&self, x0: &mut [f64]) {
        x0.fill(0.0);
    }
    fn eval_outputs(&self, t_s: f64, x: &[f64], u: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        let op = self.operate(t_s, x, u[0], Self::is_resting(u))?;
        y[0] = op.flow_m3_per_s.max(0.0);
        Ok(())
    }
    fn eval_derivatives(
        &self,
        t_s: f64,
        x: &[f64],
        u: &[f64],
        dxdt: &mut [f64],
    ) -> Result<(), EvalError> {
        let resting = Self::is_resting(u);
        let op = self.operate(t_s, x, u[0], resting)?;
        self.derivatives(&op, x, resting, dxdt);
        Ok(())
    }
    /// Exact partials of position, velocity and the draw.
    fn jacobian(
        &self,
        t_s: f64,
        x: &[f64],
        u: &[f64],
        jac: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        let resting = Self::is_resting(u);
        let op = self.operate(t_s, x, u[0], resting)?;
        let m = self.params.mass_kg;
        let (mut f_x, mut f_v, mut f_p) = (0.0, 0.0, 0.0);
        if !resting {
            match op.regime {
                ValveRegime::Tracking => {
                    let (kp, kd) = self.controller.gains();
                    f_x = -kp;
                    f_v = -kd;
                }
                ValveRegime::Saturated => {
                    let k = self.level_index(x[STATE_LEVEL])?;
                    let e =
                        self.bundle
                            .evaluate_state(op.strain, &self.ladder[k], op.pressure_pa)?;
                    f_x = e.dforce_dstrain_n / (self.bundle.initial_length_m() * m);
                    f_p = op.area_m2 / m;
                }
                ValveRegime::Floor => {}
            }
        }
        jac.df_dx(
            STATE_POSITION,
            STATE_VELOCITY,
            if resting { 0.0 } else { 1.0 },
        );
        jac.df_dx(STATE_VELOCITY, STATE_POSITION, f_x);
        jac.df_dx(STATE_VELOCITY, STATE_VELOCITY, f_v);
        jac.df_du(STATE_VELOCITY, 0, f_p);
        let filling = op.flow_m3_per_s > 0.0;
        let v = x[STATE_VELOCITY];
        jac.dg_dx(
            0,
            STATE_POSITION,
            if filling {
                op.darea_dposition_m * v
            } else {
                0.0
            },
        );
        jac.dg_dx(0, STATE_VELOCITY, if filling { op.area_m2 } else { 0.0 });
        Ok(())
    }
}

impl EnergyAccounting for TrackedLoad {
    /// $\tfrac12 m\dot x^2 + m g x + U(\varepsilon)$ \[J\]; NaN only outside the strain domain,
    /// where every evaluation of the block has already failed with an error.
    fn stored_energy_j(&self, x: &[f64]) -> f64 {
        let (pos, vel) = (x[STATE_POSITION], x[STATE_VELOCITY]);
        let elastic = self
            .elastic_energy_j(pos, x[STATE_LEVEL])
            .unwrap_or(f64::NAN);
        0.5 * self.params.mass_kg * vel * vel + self.weight_n() * pos + elastic
    }
    /// [`LOAD_CHANNELS`].
    fn power_channels(&self) -> &'static [PowerChannel] {
        LOAD_CHANNELS
    }
    fn power_flows(
        &self,
        t_s: f64,
        x: &[f64],
        u: &[f64],
        channels: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        let resting = Self::is_resting(u);
        let op = self.operate(t_s, x, u[0], resting)?;
        Ok(self.flows(&op, x, u, resting, channels))
    }
    /// One operating point (controller, valve and bundle) for both.
    fn derivatives_and_power_flows(
        &self,
        t_s: f64,
        x: &[f64],
        u: &[f64],
        dxdt: &mut [f64],
        channels: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        let resting = Self::is_resting(u);
        let op = self.operate(t_s, x, u[0], resting)?;
        self.derivatives(&op, x, resting, dxdt);
        Ok(self.flows(&op, x, u, resting, channels))
    }
}

impl TrackedLoad {
    /// `ẋ = v`, `v̇ = F/m − g` (both 0 at rest on the stop), the level constant.
    fn derivatives(&self, op: &Operating, x: &[f64], resting: bool, dxdt: &mut [f64]) {
        let p = &self.params;
        let v = if resting { 0.0 } else { x[STATE_VELOCITY] };
        dxdt[STATE_POSITION] = v;
        dxdt[STATE_VELOCITY] = if resting {
            0.0
        } else {
            op.force_n / p.mass_kg - p.gravity_m_per_s2
        };
        dxdt[STATE_LEVEL] = 0.0;
    }

    /// The power flows of [`LOAD_CHANNELS`] at one operating point.
    fn flows(
        &self,
        op: &Operating,
        x: &[f64],
        u: &[f64],
        resting: bool,
        channels: &mut [f64],
    ) -> PowerFlows {
        let q = op.flow_m3_per_s;
        let fill = (u[0] - op.pressure_pa) * q.max(0.0);
        let vent = op.pressure_pa * (-q).max(0.0);
        let v = if resting { 0.0 } else { x[STATE_VELOCITY] };
        channels.copy_from_slice(&[fill, vent, self.weight_n() * v.max(0.0)]);
        PowerFlows {
            input_w: u[0] * q.max(0.0),
            output_w: 0.0,
            dissipated_w: fill + vent,
        }
    }
}
