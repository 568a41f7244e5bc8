//! The climbing robot's mechanics as one block: the active pair of legs (two corrected muscles
//! with braid friction and return springs on Hoeken linkages) and the body they lift.
//!
//! # Model (dissertation eqs. 9–16, 23–32; reconstruction §1.8)
//!
//! The legs are massless and the active pair's two legs move together, so the robot has one
//! degree of freedom, the crank angle θ3 of the active legs. With the claws pinned to the wall
//! the body height is `y = y_b + Δy(θ3)` (`y_b`, the height at which this step started), and
//! virtual work on the massless legs gives the body's equation of motion (the reduced form of
//! eqs. 26–32):
//!
//! ```text
//! m dv/dt = n (F_m − K x − F_f − c ẋ) · dx/dy − m g,     v = dy/dt = Δy'(θ3) θ̇3
//! x = r5 sin θ3 (eq. 23),   dx/dy = r5 cos θ3 / Δy'(θ3),   ε = x / l0
//! F_m = γ_F P π r0² [a (1 − k_ε ε)² − b]                       (eq. 9, corrected force)
//! F_f = s · f(ẋ) (1/κ_c) S_con(ε) P                            (eqs. 12–14, sliding, s = ±1)
//! Q_m = n (dV/dx) ẋ                                            (eq. 16, ideal volume)
//! ```
//!
//! with `n` active legs (one muscle each), the return spring `K x` (zero at `x = 0`, never
//! compressed), an optional viscous leg damping `c` (0 by default), and `P` the muscle inlet
//! pressure (eq. 18, from the supply line). The body velocity `v` is the state rather than θ̇3
//! so that the equation needs only `Δy'` and `Δy''`.
//!
//! **Stick–slip.** The external input `slip` is `+1` (sliding, contracting), `−1` (sliding,
//! extending) or `0` (stuck: on a stop or held by static friction), decided by the gait
//! scenario from [`Climber::drive`]. While stuck `dv/dt = 0` (the stop or static friction
//! supplies whatever force holds the body) and the scenario has set `v = 0`.
//!
//! # Energy
//!
//! Stored: `E = ½ m v² + m g (y_b + Δy) + n ½ K x²` (kinetic, potential, springs). Input: the
//! hydraulic power `P Q_m`. Dissipated: braid friction `n F_f ẋ`, damping `n c ẋ²` and the
//! conversion loss of the corrected law, `n (P dV/dx − F_m) ẋ`: the work the ideal muscle would
//! have done (`P dV = F dx`, eq. 1) minus the work the corrected muscle does. The corrections
//! are empirical, not a passive model: while a pressurised muscle is stretched (`ẋ < 0`) the
//! conversion term is negative, and it is then booked as an input (so that `dissipated_w ≥ 0`
//! stays true); the net conversion is what the ledger reports.
//!
//! The block's power channels ([`CLIMBER_CHANNELS`]) name these terms: the losses
//! `friction_loss`, `damping_loss` and `conversion_loss` (the positive part of the conversion
//! term), which sum to `dissipated_w`, and the meter `conversion_gain` (its negative part, the
//! share of `input_w` that the corrected law gives back), so that the net conversion is
//! `conversion_loss − conversion_gain`. They are filled in the same evaluation as the power
//! flows, so the block is not evaluated again for its ledger.

use fam_model::{Fam, FamGeometry, ForceLaw, QuasiStaticRegime, Slip};
use linkage_kinematics::HoekenLeg;
use serde::{Deserialize, Serialize};
use sim_core::limits;
use sim_core::{
    EnergyAccounting, EvalError, JacobianSink, ParamError, PowerChannel, PowerFlows, Signal,
    Subsystem, units::STANDARD_GRAVITY, validate,
};

/// States: crank angle of the active legs, body velocity, body height at the step's start.
pub const CLIMBER_STATES: &[Signal] = &[
    Signal::new("crank_angle", "rad"),
    Signal::new("body_velocity", "m/s"),
    Signal::new("step_base_height", "m"),
];
/// Inputs: muscle inlet gauge pressure and the stick–slip state (−1, 0, +1; read as its sign
/// beyond ±0.5).
pub const CLIMBER_INPUTS: &[Signal] = &[
    Signal::new("inlet_gauge_pressure", "Pa"),
    Signal::new("slip", "-"),
];
/// Outputs: flow into the active muscles.
pub const CLIMBER_OUTPUTS: &[Signal] = &[Signal::new("muscle_flow", "m^3/s")];
/// Power channels ([module docs](self)): braid friction, leg damping and conversion losses, and
/// the conversion gain (the negative part of the conversion term, booked as input), in W.
pub const CLIMBER_CHANNELS: &[PowerChannel] = &[
    PowerChannel::loss("friction_loss"),
    PowerChannel::loss("damping_loss"),
    PowerChannel::loss("conversion_loss"),
    PowerChannel::meter("conversion_gain"),
];

/// The robot body and what the legs share, as written in a parameter file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyParams {
    /// Robot mass $m$ \[kg\] (Table 3: 1.264 kg).
    pub mass_kg: f64,
    /// Legs actuated together, each with one muscle, sharing the whole weight (2: one
    /// diagonal pair).
    pub active_legs: u32,
    /// Return spring rate per leg $K$ \[N/m\] (Table 3: 60 N/m), zero force at `x = 0`.
    pub spring_rate_n_per_m: f64,
    /// Viscous damping per leg at the muscle $c$ [N·s/m] (not in the dissertation; 0).
    pub leg_damping_n_s_per_m: f64,
}

/// What holds the body when it is not sliding, and what would move it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    /// Net upward force on the body with the legs at rest and no friction,
    /// `n (F_m − K x) dx/dy − m g` \[N\].
    pub net_force_n: f64,
    /// Largest force static braid friction can resist, `n F_s dx/dy` \[N\] (`f = f_s`).
    pub static_capacity_n: f64,
}

/// Kinematic and force quantities at one state, shared by every evaluation.
struct Point {
    x: f64,
    xp: f64,
    rise: [f64; 3],
    ratio: f64,
    dratio: f64,
    xdot: f64,
    dxdot_dtheta: f64,
    strain: f64,
    dstrain_dtheta: f64,
}

/// The active pair and the body ([module docs](self)).
#[derive(Debug, Clone)]
pub struct Climber {
    fam: Fam,
    leg: HoekenLeg,
    body: BodyParams,
    legs: f64,
}

impl Climber {
    /// Validates the body parameters and joins them to a muscle and a leg.
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] naming `mass_kg` (not positive), `active_legs` (0),
    /// `spring_rate_n_per_m` or `leg_damping_n_s_per_m` (negative or not finite).
    pub fn new(fam: Fam, leg: HoekenLeg, body: BodyParams) -> Result<Climber, ParamError> {
        validate::within("mass_kg", body.mass_kg, limits::MASS_KG)?;
        validate::within("active_legs", f64::from(body.active_legs), limits::COUNT)?;
        validate::up_to(
            "spring_rate_n_per_m",
            body.spring_rate_n_per_m,
            limits::SPRING_RATE_N_PER_M,
        )?;
        validate::up_to(
            "leg_damping_n_s_per_m",
            body.leg_damping_n_s_per_m,
            limits::DAMPING_N_S_PER_M,
        )?;
        Ok(Climber {
            fam,
            leg,
            body,
            legs: f64::from(body.active_legs),
        })
    }

    /// The muscle of each active leg.
    pub fn fam(&self) -> &Fam {
        &self.fam
    }
    /// The leg linkage.
    pub fn leg(&self) -> &HoekenLeg {
        &self.leg
    }
    /// The body parameters.
    pub fn body(&self) -> &BodyParams {
        &self.body
    }

    fn geometry(&self) -> &FamGeometry {
        self.fam.geometry()
    }

    fn point(&self, theta: f64, v: f64) -> Result<Point, EvalError> {
        let r5 = self.leg.params().moment_arm_m;
        let l0 = self.geometry().initial_length_m();
        let rise = self.leg.body_rise_with_overtravel(theta)?;
        let (s, c) = theta.sin_cos();
        let (x, xp, xpp) = (r5 * s, r5 * c, -r5 * s);
        let ratio = xp / rise[1];
        let dratio = (xpp * rise[1] - xp * rise[2]) / (rise[1] * rise[1]);
        Ok(Point {
            x,
            xp,
            rise,
            ratio,
            dratio,
            xdot: ratio * v,
            dxdot_dtheta: dratio * v,
            strain: x / l0,
            dstrain_dtheta: xp / l0,
        })
    }

    /// Body height above the start of the run, `y_b + Δy(θ3)` \[m\].
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a crank angle outside the stroke (with its overtravel).
    pub fn body_height_m(&self, x: &[f64]) -> Result<f64, EvalError> {
        Ok(x[2] + self.leg.body_rise_with_overtravel(x[0])?[0])
    }

    /// Muscle contraction `x = r5 sin θ3` \[m\] (eq. 23).
    pub fn contraction_m(&self, crank_angle_rad: f64) -> f64 {
        self.leg.params().moment_arm_m * crank_angle_rad.sin()
    }

    /// Contraction rate `ẋ` [m/s] at state `x`.
    ///
    /// # Errors
    /// As [`Climber::body_height_m`].
    pub fn contraction_rate_m_per_s(&self, x: &[f64]) -> Result<f64, EvalError> {
        Ok(self.point(x[0], x[1])?.xdot)
    }

    /// Net force and static capacity at crank angle `theta` and muscle pressure `P`, for the
    /// stick–slip decisions of the gait.
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for an angle outside the stroke or a negative pressure.
    pub fn drive(&self, theta: f64, gauge_pressure_pa: f64) -> Result<Drive, EvalError> {
        let pt = self.point(theta, 0.0)?;
        let force = self.fam.force_law().force_n(pt.strain, gauge_pressure_pa)?;
        let spring = self.body.spring_rate_n_per_m * pt.x;
        let holding = match self.fam.friction() {
            Some(f) => f.quasi_static_force_n(
                self.geometry(),
                pt.strain,
                gauge_pressure_pa,
                QuasiStaticRegime::Static,
            )?,
            None => 0.0,
        };
        Ok(Drive {
            net_force_n: self.legs * (force - spring) * pt.ratio - self.weight_n(),
            static_capacity_n: self.legs * holding * pt.ratio,
        })
    }

    /// Weight `m g` \[N\].
    pub fn weight_n(&self) -> f64 {
        self.body.mass_kg * STANDARD_GRAVITY
    }

    /// Spring energy of the active pair, `n ½ K x²` \[J\], at crank angle `theta`.
    pub fn spring_energy_j(&self, theta: f64) -> f64 {
        let x = self.contraction_m(theta);
        self.legs * 0.5 * self.body.spring_rate_n_per_m * x * x
    }

    /// Kinetic energy of the body, `½ m v²` \[J\].
    pub fn kinetic_energy_j(&self, velocity_m_per_s: f64) -> f64 {
        0.5 * self.body.mass_kg * velocity_m_per_s * velocity_m_per_s
    }

    fn slip(u: &[f64]) -> Result<Option<Slip>, EvalError> {
        let s = validate::domain("climber", "slip", u[1], f64::MIN, f64::MAX)?;
        Ok(if s > 0.5 {
            Some(Slip::Contracting)
        } else if s < -0.5 {
            Some(Slip::Extending)
        } else {
            None
        })
    }

    /// The muscle volume's slopes in contraction, `dV/dx` \[m²\] and `d²V/dx²` \[m\]
    /// (`x = l0 ε`), at strain `strain`.
    fn volume_slopes(&self, strain: f64) -> Result<(f64, f64), EvalError> {
        let l0 = self.geometry().initial_length_m();
        let vol = self.geometry().volume(strain)?;
        Ok((
            vol.dvolume_dstrain_m3 / l0,
            vol.d2volume_dstrain2_m3 / (l0 * l0),
        ))
    }

    /// Everything the block's methods need at `(x, u)`, with partials.
    fn evaluate(&self, x: &[f64], u: &[f64]) -> Result<Eval, EvalError> {
        let p = fam_model::check_pressure(u[0])?;
        let slip = Self::slip(u)?;
        let pt = self.point(x[0], x[1])?;
        let law = self.fam.force_law().evaluate(pt.strain, p)?;
        let (dvdx, d2vdx2) = self.volume_slopes(pt.strain)?;
        let friction = match (slip, self.fam.friction()) {
            (Some(s), Some(f)) => {
                Some(f.sliding_force(self.geometry(), pt.strain, p, pt.xdot, s)?)
            }
            _ => None,
        };
        Ok(Eval {
            p,
            sliding: slip.is_some(),
            law,
            friction,
            dvdx,
            d2vdx2,
            pt,
        })
    }
}

/// One evaluation of the block: inputs, kinematics, force law, friction, volume slope.
struct Eval {
    p: f64,
    sliding: bool,
    law: fam_model::ForceEval,
    friction: Option<fam_model::FrictionEval>,
    dvdx: f64,
    d2vdx2: f64,
    pt: Point,
}

impl Eval {
    fn friction_n(&self) -> f64 {
        self.friction.map_or(0.0, |f| f.force_n)
    }
}

impl Subsystem for Climber {
    fn name(&self) -> &'static str {
        "climber"
    }
    fn states(&self) -> &'static [Signal] {
        CLIMBER_STATES
    }
    fn inputs(&self) -> &'static [Signal] {
        CLIMBER_INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        CLIMBER_OUTPUTS
    }
    fn initial_state(&self, x0: &mut [f64]) {
        x0.fill(0.0);
    }

    /// The demand `Q_m = n V_x ẋ` depends on the state alone: the kinematics and the volume
    /// slope, not the force law, friction or inputs (which may still be stale here: the
    /// assembly's contract).
    fn eval_outputs(
        &self,
        _t_s: f64,
        x: &[f64],
        _u: &[f64],
        y: &mut [f64],
    ) -> Result<(), EvalError> {
        let pt = self.point(x[0], x[1])?;
        let (dvdx, _) = self.volume_slopes(pt.strain)?;
        y[0] = self.legs * dvdx * pt.xdot;
        Ok(())
    }

    fn eval_derivatives(
        &self,
        _t_s: f64,
        x: &[f64],
        u: &[f64],
        dxdt: &mut [f64],
    ) -> Result<(), EvalError> {
        let e = self.evaluate(x, u)?;
        self.derivatives(&e, x, dxdt);
        Ok(())
    }

    fn jacobian(
        &self,
        _t_s: f64,
        x: &[f64],
        u: &[f64],
        jac: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        let e = self.evaluate(x, u)?;
        let pt = &e.pt;
        let (n, m, v) = (self.legs, self.body.mass_kg, x[1]);
        let (k, c) = (
            self.body.spring_rate_n_per_m,
            self.body.leg_damping_n_s_per_m,
        );
        let (ff, ff_e, ff_p, ff_v) = e.friction.map_or((0.0, 0.0, 0.0, 0.0), |f| {
            (
                f.force_n,
                f.dforce_dstrain_n,
                f.dforce_dpressure_m2,
                f.dforce_dvelocity_n_s_per_m,
            )
        });
        let de_dth = pt.dstrain_dtheta;
        let (dxd_dth, dxd_dv) = (pt.dxdot_dtheta, pt.ratio);

        // dθ/dt = v / Δy'.
        jac.df_dx(0, 0, -v * pt.rise[2] / (pt.rise[1] * pt.rise[1]));
        jac.df_dx(0, 1, 1.0 / pt.rise[1]);
        // dv/dt = n F_net r / m − g (sliding only).
        let (mut a_th, mut a_v, mut a_p) = (0.0, 0.0, 0.0);
        if e.sliding {
            let net = e.law.force_n - k * pt.x - ff - c * pt.xdot;
            let dnet_dth =
                (e.law.dforce_dstrain_n - ff_e) * de_dth - k * pt.xp - (ff_v + c) * dxd_dth;
            let dnet_dv = -(ff_v + c) * dxd_dv;
            let dnet_dp = e.law.dforce_dpressure_m2 - ff_p;
            a_th = n / m * (dnet_dth * pt.ratio + net * pt.dratio);
            a_v = n / m * dnet_dv * pt.ratio;
            a_p = n / m * dnet_dp * pt.ratio;
        }
        jac.df_dx(1, 0, a_th);
        jac.df_dx(1, 1, a_v);
        jac.df_du(1, 0, a_p);

        // Q_m = n V_x ẋ.
        let xdot = pt.xdot;
        jac.dg_dx(0, 0, n * (e.d2vdx2 * pt.xp * xdot + e.dvdx * dxd_dth));
        jac.dg_dx(0, 1, n * e.dvdx * dxd_dv);
        Ok(())
    }
}

impl EnergyAccounting for Climber {
    /// NaN only for a crank angle the block's own evaluations reject (outside the stroke and
    /// its overtravel), which no integrated state reaches.
    fn stored_energy_j(&self, x: &[f64]) -> f64 {
        let potential = self
            .body_height_m(x)
            .map_or(f64::NAN, |y| self.weight_n() * y);
        self.kinetic_energy_j(x[1]) + potential + self.spring_energy_j(x[0])
    }

    /// [`CLIMBER_CHANNELS`].
    fn power_channels(&self) -> &'static [PowerChannel] {
        CLIMBER_CHANNELS
    }

    fn power_flows(
        &self,
        _t_s: f64,
        x: &[f64],
        u: &[f64],
        channels: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        let e = self.evaluate(x, u)?;
        Ok(self.flows(&e, channels))
    }

    /// One evaluation of the kinematics, force law and friction for both (the ten-step
    /// climb's profile had `Climber::evaluate` three times per state).
    fn derivatives_and_power_flows(
        &self,
        _t_s: f64,
        x: &[f64],
        u: &[f64],
        dxdt: &mut [f64],
        channels: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        let e = self.evaluate(x, u)?;
        self.derivatives(&e, x, dxdt);
        Ok(self.flows(&e, channels))
    }
}

impl Climber {
    /// `θ̇3 = v / Δy'`, `v̇ = n F_net (dx/dy) / m − g` while sliding (0 while stuck), `ẏ_b = 0`.
    fn derivatives(&self, e: &Eval, x: &[f64], dxdt: &mut [f64]) {
        let pt = &e.pt;
        dxdt[0] = x[1] / pt.rise[1];
        dxdt[1] = if e.sliding {
            let net = e.law.force_n
                - self.body.spring_rate_n_per_m * pt.x
                - e.friction_n()
                - self.body.leg_damping_n_s_per_m * pt.xdot;
            self.legs * net * pt.ratio / self.body.mass_kg - STANDARD_GRAVITY
        } else {
            0.0
        };
        dxdt[2] = 0.0;
    }

    /// The power flows of [`CLIMBER_CHANNELS`] at one evaluation.
    fn flows(&self, e: &Eval, channels: &mut [f64]) -> PowerFlows {
        let (n, xdot) = (self.legs, e.pt.xdot);
        let hydraulic = e.p * n * e.dvdx * xdot;
        let conversion = n * (e.p * e.dvdx - e.law.force_n) * xdot;
        let friction = n * e.friction_n() * xdot;
        let damping = n * self.body.leg_damping_n_s_per_m * xdot * xdot;
        let (loss, gain) = (conversion.max(0.0), (-conversion).max(0.0));
        channels.copy_from_slice(&[friction, damping, loss, gain]);
        PowerFlows {
            input_w: hydraulic + gain,
            output_w: 0.0,
            dissipated_w: friction + damping + loss,
        }
    }
}
