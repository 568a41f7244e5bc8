//! Loads and linkages: a hanging mass (the Ch. IV load), a linear spring, a revolute joint with
//! inertia, gravity and damping, a pulley (moment arm) through which a muscle acts on a joint,
//! and a force applied to a load from outside (`load_force`, an FMU's external load).
//!
//! Sign conventions (wires carry no sign): a muscle's `contraction` and `force` are positive
//! when it shortens and pulls; the hanging mass's `position` is its rise, so a muscle above it
//! reads `contraction = position` and its force lifts; a pulley's `direction` (+1 or −1) says
//! whether the muscle's contraction turns the joint to positive or negative angles.
//!
//! The mass and the joint have a `held` input (default 0) and a `net_force` / `net_torque`
//! output (everything acting on them but a stop): the `end_stop` component drives `held` to 1
//! while the load rests on its stop (derivatives exactly 0, so the frozen states stay bit for
//! bit, hybrid-ode's contact rule) and reads the net force to let it go.

use serde::Deserialize;
use serde_json::Value;
use sim_core::{
    EnergyAccounting, EvalError, JacobianSink, ParamError, PowerChannel, PowerFlows, Signal,
    Subsystem,
};

use super::finite_inputs;
use crate::registry::{BlockType, Built, ParamDoc, Role, parse};

/// Standard gravity \[m/s²\].
const STANDARD_GRAVITY: f64 = 9.81;

pub(crate) fn standard_gravity() -> f64 {
    STANDARD_GRAVITY
}

/// Parameters of a hanging mass.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct MassParams {
    mass_kg: f64,
    #[serde(default = "standard_gravity")]
    gravity_m_per_s2: f64,
}

/// Hanging mass.
pub(crate) const HANGING_MASS: BlockType = BlockType {
    name: "hanging_mass",
    about: "a mass hanging from the force acting on it, moving vertically (the Ch. IV load); `held` = 1 holds it still (an end_stop's rest)",
    equation: "dy/dt = v; m dv/dt = F - m g (both 0 while held); net_force = F - m g; stored energy m v^2 / 2 + m g y",
    params: &[
        ParamDoc::new("mass_kg", "kg", "(0, inf)", "m"),
        ParamDoc::new("gravity_m_per_s2", "m/s^2", "[0, inf), default 9.81", "g"),
    ],
    example: r#"{"mass_kg": 10.0}"#,
    operating_point: &[120.0, 0.0],
    defaults: &[("force", 0.0), ("held", 0.0)],
    role: Role::Internal,
    gains: &[],
    build: build_mass,
};

fn build_mass(params: &Value) -> Result<Built, ParamError> {
    let p: MassParams = parse(params)?;
    sim_core::validate::positive("mass_kg", p.mass_kg)?;
    sim_core::validate::non_negative("gravity_m_per_s2", p.gravity_m_per_s2)?;
    let mut built = Built::plain(HangingMass(p));
    // Strokes of centimetres at decimetres per second.
    built.scales = vec![1e-2, 1e-1];
    Ok(built)
}

const MASS_STATES: &[Signal] = &[Signal::new("position", "m"), Signal::new("velocity", "m/s")];
const MASS_INPUTS: &[Signal] = &[Signal::new("force", "N"), Signal::new("held", "-")];
const MASS_OUTPUTS: &[Signal] = &[
    Signal::new("position", "m"),
    Signal::new("velocity", "m/s"),
    Signal::new("net_force", "N"),
];

/// Whether a load's `held` input (its second) holds it: an end stop's rest.
fn is_held(u: &[f64]) -> bool {
    u[1] > 0.5
}

/// The hanging-mass block.
#[derive(Debug, Clone, Copy)]
struct HangingMass(MassParams);

impl Subsystem for HangingMass {
    fn name(&self) -> &'static str {
        "hanging_mass"
    }
    fn states(&self) -> &'static [Signal] {
        MASS_STATES
    }
    fn inputs(&self) -> &'static [Signal] {
        MASS_INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        MASS_OUTPUTS
    }
    fn initial_state(&self, x0: &mut [f64]) {
        x0.fill(0.0);
    }
    fn eval_outputs(&self, _t: f64, x: &[f64], u: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        finite_inputs("hanging_mass", MASS_INPUTS, u)?;
        y[0] = x[0];
        y[1] = x[1];
        y[2] = u[0] - self.0.mass_kg * self.0.gravity_m_per_s2;
        Ok(())
    }
    /// Exactly 0 while held (the contact rule of hybrid-ode: frozen states stay bit for bit).
    fn eval_derivatives(
        &self,
        _t: f64,
        x: &[f64],
        u: &[f64],
        d: &mut [f64],
    ) -> Result<(), EvalError> {
        finite_inputs("hanging_mass", MASS_INPUTS, u)?;
        if is_held(u) {
            d.fill(0.0);
        } else {
            d[0] = x[1];
            d[1] = u[0] / self.0.mass_kg - self.0.gravity_m_per_s2;
        }
        Ok(())
    }
    fn jacobian(
        &self,
        _t: f64,
        _x: &[f64],
        u: &[f64],
        j: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        let free = if is_held(u) { 0.0 } else { 1.0 };
        j.df_dx(0, 1, free);
        j.df_du(1, 0, free / self.0.mass_kg);
        j.df_du(1, 1, 0.0);
        j.dg_dx(0, 0, 1.0);
        j.dg_dx(1, 1, 1.0);
        j.dg_du(2, 0, 1.0);
        Ok(())
    }
}

impl EnergyAccounting for HangingMass {
    fn stored_energy_j(&self, x: &[f64]) -> f64 {
        let m = self.0.mass_kg;
        0.5 * m * x[1] * x[1] + m * self.0.gravity_m_per_s2 * x[0]
    }
    /// Input: the power of the force, `F v` (0 while held: the stop does no work).
    fn power_flows(
        &self,
        _t: f64,
        x: &[f64],
        u: &[f64],
        _c: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        Ok(PowerFlows {
            input_w: if is_held(u) { 0.0 } else { u[0] * x[1] },
            output_w: 0.0,
            dissipated_w: 0.0,
        })
    }
}

/// Parameters of a linear spring.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct SpringParams {
    stiffness_n_per_m: f64,
    #[serde(default)]
    preload_n: f64,
}

/// Linear spring.
pub(crate) const LINEAR_SPRING: BlockType = BlockType {
    name: "linear_spring",
    about: "linear spring on a moving point: its extension integrates the point's velocity, its force holds the point back",
    equation: "d(delta)/dt = v; force = -(F0 + k delta); stored energy F0 delta + k delta^2 / 2",
    params: &[
        ParamDoc::new("stiffness_n_per_m", "N/m", "[0, inf)", "k"),
        ParamDoc::new(
            "preload_n",
            "N",
            "finite, default 0",
            "F0, tension at zero extension",
        ),
    ],
    example: r#"{"stiffness_n_per_m": 2000.0, "preload_n": 5.0}"#,
    operating_point: &[0.05],
    defaults: &[],
    role: Role::Internal,
    gains: &[],
    build: |p| {
        let p: SpringParams = parse(p)?;
        sim_core::validate::non_negative("stiffness_n_per_m", p.stiffness_n_per_m)?;
        sim_core::validate::finite("preload_n", p.preload_n)?;
        let mut built = Built::plain(Spring(p));
        built.scales = vec![1e-2];
        Ok(built)
    },
};

const SPRING_STATES: &[Signal] = &[Signal::new("extension", "m")];
const SPRING_INPUTS: &[Signal] = &[Signal::new("velocity", "m/s")];
const SPRING_OUTPUTS: &[Signal] = &[Signal::new("force", "N")];

/// The spring block.
#[derive(Debug, Clone, Copy)]
struct Spring(SpringParams);

impl Subsystem for Spring {
    fn name(&self) -> &'static str {
        "linear_spring"
    }
    fn states(&self) -> &'static [Signal] {
        SPRING_STATES
    }
    fn inputs(&self) -> &'static [Signal] {
        SPRING_INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        SPRING_OUTPUTS
    }
    fn initial_state(&self, x0: &mut [f64]) {
        x0[0] = 0.0;
    }
    fn eval_outputs(&self, _t: f64, x: &[f64], _u: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        y[0] = -(self.0.preload_n + self.0.stiffness_n_per_m * x[0]);
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t: f64,
        _x: &[f64],
        u: &[f64],
        d: &mut [f64],
    ) -> Result<(), EvalError> {
        finite_inputs("linear_spring", SPRING_INPUTS, u)?;
        d[0] = u[0];
        Ok(())
    }
    fn jacobian(
        &self,
        _t: f64,
        _x: &[f64],
        _u: &[f64],
        j: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        j.df_du(0, 0, 1.0);
        j.dg_dx(0, 0, -self.0.stiffness_n_per_m);
        Ok(())
    }
}

impl EnergyAccounting for Spring {
    fn stored_energy_j(&self, x: &[f64]) -> f64 {
        self.0.preload_n * x[0] + 0.5 * self.0.stiffness_n_per_m * x[0] * x[0]
    }
    /// Input: the power the moving point does on the spring, `(F0 + k δ) v`.
    fn power_flows(
        &self,
        _t: f64,
        x: &[f64],
        u: &[f64],
        _c: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        Ok(PowerFlows {
            input_w: (self.0.preload_n + self.0.stiffness_n_per_m * x[0]) * u[0],
            output_w: 0.0,
            dissipated_w: 0.0,
        })
    }
}

/// Parameters of a revolute joint.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct JointParams {
    inertia_kg_m2: f64,
    damping_n_m_s_per_rad: f64,
    #[serde(default)]
    mass_kg: f64,
    #[serde(default)]
    com_distance_m: f64,
    #[serde(default = "standard_gravity")]
    gravity_m_per_s2: f64,
}

/// Revolute joint.
pub(crate) const REVOLUTE_JOINT: BlockType = BlockType {
    name: "revolute_joint",
    about: "a link on a revolute joint with inertia, viscous damping and gravity (angle 0 hanging straight down); `held` = 1 holds it still (an end_stop's rest)",
    equation: "J dw/dt = tau - b w - m g l_c sin(theta) (both derivatives 0 while held); net_torque = tau - b w - m g l_c sin(theta); stored energy J w^2 / 2 + m g l_c (1 - cos theta)",
    params: &[
        ParamDoc::new(
            "inertia_kg_m2",
            "kg*m^2",
            "(0, inf)",
            "J about the joint axis",
        ),
        ParamDoc::new("damping_n_m_s_per_rad", "N*m*s/rad", "[0, inf)", "b"),
        ParamDoc::new("mass_kg", "kg", "[0, inf), default 0", "m of the link"),
        ParamDoc::new(
            "com_distance_m",
            "m",
            "[0, inf), default 0",
            "l_c, axis to centre of mass",
        ),
        ParamDoc::new("gravity_m_per_s2", "m/s^2", "[0, inf), default 9.81", "g"),
    ],
    example: r#"{"inertia_kg_m2": 0.02, "damping_n_m_s_per_rad": 0.05, "mass_kg": 0.5, "com_distance_m": 0.15}"#,
    operating_point: &[0.4, 0.0],
    defaults: &[("torque", 0.0), ("held", 0.0)],
    role: Role::Internal,
    gains: &[],
    build: |p| {
        let p: JointParams = parse(p)?;
        sim_core::validate::positive("inertia_kg_m2", p.inertia_kg_m2)?;
        sim_core::validate::non_negative("damping_n_m_s_per_rad", p.damping_n_m_s_per_rad)?;
        sim_core::validate::non_negative("mass_kg", p.mass_kg)?;
        sim_core::validate::non_negative("com_distance_m", p.com_distance_m)?;
        sim_core::validate::non_negative("gravity_m_per_s2", p.gravity_m_per_s2)?;
        let mut built = Built::plain(Joint(p));
        built.scales = vec![1e-1, 1.0];
        Ok(built)
    },
};

const JOINT_STATES: &[Signal] = &[
    Signal::new("angle", "rad"),
    Signal::new("angular_speed", "rad/s"),
];
const JOINT_INPUTS: &[Signal] = &[Signal::new("torque", "N*m"), Signal::new("held", "-")];
const JOINT_OUTPUTS: &[Signal] = &[
    Signal::new("angle", "rad"),
    Signal::new("angular_speed", "rad/s"),
    Signal::new("net_torque", "N*m"),
];
const DAMPING: &[PowerChannel] = &[PowerChannel::loss("damping_loss")];

/// The revolute-joint block.
#[derive(Debug, Clone, Copy)]
struct Joint(JointParams);

impl Joint {
    /// `m g l_c` \[N·m\].
    fn gravity_moment(&self) -> f64 {
        self.0.mass_kg * self.0.gravity_m_per_s2 * self.0.com_distance_m
    }

    /// `τ − b ω − m g l_c sin θ` \[N·m\].
    fn net_torque(&self, x: &[f64], u: &[f64]) -> f64 {
        u[0] - self.0.damping_n_m_s_per_rad * x[1] - self.gravity_moment() * x[0].sin()
    }
}

impl Subsystem for Joint {
    fn name(&self) -> &'static str {
        "revolute_joint"
    }
    fn states(&self) -> &'static [Signal] {
        JOINT_STATES
    }
    fn inputs(&self) -> &'static [Signal] {
        JOINT_INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        JOINT_OUTPUTS
    }
    fn initial_state(&self, x0: &mut [f64]) {
        x0.fill(0.0);
    }
    fn eval_outputs(&self, _t: f64, x: &[f64], u: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        finite_inputs("revolute_joint", JOINT_INPUTS, u)?;
        y[0] = x[0];
        y[1] = x[1];
        y[2] = self.net_torque(x, u);
        Ok(())
    }
    /// Exactly 0 while held (the contact rule of hybrid-ode: frozen states stay bit for bit).
    fn eval_derivatives(
        &self,
        _t: f64,
        x: &[f64],
        u: &[f64],
        d: &mut [f64],
    ) -> Result<(), EvalError> {
        finite_inputs("revolute_joint", JOINT_INPUTS, u)?;
        if is_held(u) {
            d.fill(0.0);
        } else {
            d[0] = x[1];
            d[1] = self.net_torque(x, u) / self.0.inertia_kg_m2;
        }
        Ok(())
    }
    fn jacobian(
        &self,
        _t: f64,
        x: &[f64],
        u: &[f64],
        j: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        let p = &self.0;
        let dtorque_dangle = -self.gravity_moment() * x[0].cos();
        let free = if is_held(u) {
            0.0
        } else {
            1.0 / p.inertia_kg_m2
        };
        j.df_dx(0, 1, if is_held(u) { 0.0 } else { 1.0 });
        j.df_dx(1, 0, free * dtorque_dangle);
        j.df_dx(1, 1, -free * p.damping_n_m_s_per_rad);
        j.df_du(1, 0, free);
        j.df_du(1, 1, 0.0);
        j.dg_dx(0, 0, 1.0);
        j.dg_dx(1, 1, 1.0);
        j.dg_dx(2, 0, dtorque_dangle);
        j.dg_dx(2, 1, -p.damping_n_m_s_per_rad);
        j.dg_du(2, 0, 1.0);
        Ok(())
    }
}

impl EnergyAccounting for Joint {
    fn stored_energy_j(&self, x: &[f64]) -> f64 {
        0.5 * self.0.inertia_kg_m2 * x[1] * x[1] + self.gravity_moment() * (1.0 - x[0].cos())
    }
    fn power_channels(&self) -> &'static [PowerChannel] {
        DAMPING
    }
    /// Input `τ ω`, dissipated `b ω²` (both 0 while held: the stop does no work).
    fn power_flows(
        &self,
        _t: f64,
        x: &[f64],
        u: &[f64],
        c: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        let held = is_held(u);
        c[0] = if held {
            0.0
        } else {
            self.0.damping_n_m_s_per_rad * x[1] * x[1]
        };
        Ok(PowerFlows {
            input_w: if held { 0.0 } else { u[0] * x[1] },
            output_w: 0.0,
            dissipated_w: c[0],
        })
    }
}

/// Parameters of a pulley.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct PulleyParams {
    radius_m: f64,
    direction: f64,
    #[serde(default)]
    contraction_at_zero_angle_m: f64,
}

/// Pulley.
pub(crate) const PULLEY: BlockType = BlockType {
    name: "pulley",
    about: "a muscle's cable on a pulley (constant moment arm): joint angle to contraction, muscle force to joint torque",
    equation: "x = x0 + s r theta; xdot = s r w; tau = s r F (s = direction, lossless)",
    params: &[
        ParamDoc::new("radius_m", "m", "(0, inf)", "r, the moment arm"),
        ParamDoc::new(
            "direction",
            "-",
            "+1 or -1",
            "s: +1 if contracting turns the joint to positive angles",
        ),
        ParamDoc::new(
            "contraction_at_zero_angle_m",
            "m",
            "finite, default 0",
            "x0, the muscle's contraction at theta = 0 (pretension)",
        ),
    ],
    example: r#"{"radius_m": 0.02, "direction": -1.0, "contraction_at_zero_angle_m": 0.01}"#,
    operating_point: &[150.0, 0.2, 1.5],
    defaults: &[],
    role: Role::Internal,
    gains: &[],
    build: |p| {
        let p: PulleyParams = parse(p)?;
        sim_core::validate::positive("radius_m", p.radius_m)?;
        if p.direction != 1.0 && p.direction != -1.0 {
            return Err(ParamError::Inconsistent {
                name: "direction",
                value: p.direction,
                reason: "must be +1 or -1".into(),
            });
        }
        sim_core::validate::finite("contraction_at_zero_angle_m", p.contraction_at_zero_angle_m)?;
        Ok(Built::plain(Pulley(p)))
    },
};

const PULLEY_INPUTS: &[Signal] = &[
    Signal::new("force", "N"),
    Signal::new("angle", "rad"),
    Signal::new("angular_speed", "rad/s"),
];
const PULLEY_OUTPUTS: &[Signal] = &[
    Signal::new("torque", "N*m"),
    Signal::new("contraction", "m"),
    Signal::new("contraction_rate", "m/s"),
];

/// The pulley block.
#[derive(Debug, Clone, Copy)]
struct Pulley(PulleyParams);

impl Pulley {
    /// `s r` \[m\].
    fn arm(&self) -> f64 {
        self.0.direction * self.0.radius_m
    }
}

impl Subsystem for Pulley {
    fn name(&self) -> &'static str {
        "pulley"
    }
    fn states(&self) -> &'static [Signal] {
        &[]
    }
    fn inputs(&self) -> &'static [Signal] {
        PULLEY_INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        PULLEY_OUTPUTS
    }
    fn initial_state(&self, _x0: &mut [f64]) {}
    fn eval_outputs(&self, _t: f64, _x: &[f64], u: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        finite_inputs("pulley", PULLEY_INPUTS, u)?;
        let a = self.arm();
        y[0] = a * u[0];
        y[1] = self.0.contraction_at_zero_angle_m + a * u[1];
        y[2] = a * u[2];
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t: f64,
        _x: &[f64],
        u: &[f64],
        _d: &mut [f64],
    ) -> Result<(), EvalError> {
        finite_inputs("pulley", PULLEY_INPUTS, u)
    }
    fn jacobian(
        &self,
        _t: f64,
        _x: &[f64],
        _u: &[f64],
        j: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        let a = self.arm();
        j.dg_du(0, 0, a);
        j.dg_du(1, 1, a);
        j.dg_du(2, 2, a);
        Ok(())
    }
}

impl EnergyAccounting for Pulley {
    fn stored_energy_j(&self, _x: &[f64]) -> f64 {
        0.0
    }
    /// The muscle's power `F ẋ` in, the joint's `τ ω` out: equal.
    fn power_flows(
        &self,
        _t: f64,
        _x: &[f64],
        u: &[f64],
        _c: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        let p = self.arm() * u[0] * u[2];
        Ok(PowerFlows {
            input_w: p,
            output_w: p,
            dissipated_w: 0.0,
        })
    }
}

/// A force applied to a load from outside.
pub(crate) const LOAD_FORCE: BlockType = BlockType {
    name: "load_force",
    about: "a force applied to a load from outside (a constant, a schedule or an FMU input drives `applied`): wire `force` into the load's `force` beside the muscles' and the load's velocity into `velocity`; the work done against it leaves the system, delivered",
    equation: "force = F_applied; delivered power -F v (positive while the load moves against the force; negative while the force drives it)",
    params: &[],
    example: "{}",
    // 50 N pulling down on a load rising at 0.1 m/s: 5 W delivered.
    operating_point: &[-50.0, 0.1],
    defaults: &[("applied", 0.0)],
    role: Role::Sink,
    gains: &[],
    build: |_| Ok(Built::plain(LoadForce)),
};

const LOAD_FORCE_INPUTS: &[Signal] = &[Signal::new("applied", "N"), Signal::new("velocity", "m/s")];
const LOAD_FORCE_OUTPUTS: &[Signal] = &[Signal::new("force", "N")];

/// The load-force block: passes the applied force on and books its work as delivered.
#[derive(Debug, Clone, Copy)]
struct LoadForce;

impl Subsystem for LoadForce {
    fn name(&self) -> &'static str {
        "load_force"
    }
    fn states(&self) -> &'static [Signal] {
        &[]
    }
    fn inputs(&self) -> &'static [Signal] {
        LOAD_FORCE_INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        LOAD_FORCE_OUTPUTS
    }
    fn initial_state(&self, _x0: &mut [f64]) {}
    fn eval_outputs(&self, _t: f64, _x: &[f64], u: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        finite_inputs("load_force", LOAD_FORCE_INPUTS, u)?;
        y[0] = u[0];
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t: f64,
        _x: &[f64],
        u: &[f64],
        _d: &mut [f64],
    ) -> Result<(), EvalError> {
        finite_inputs("load_force", LOAD_FORCE_INPUTS, u)
    }
    fn jacobian(
        &self,
        _t: f64,
        _x: &[f64],
        _u: &[f64],
        j: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        j.dg_du(0, 0, 1.0);
        Ok(())
    }
}

impl EnergyAccounting for LoadForce {
    fn stored_energy_j(&self, _x: &[f64]) -> f64 {
        0.0
    }
    /// In and out: `-F v`, the work the load does against the force, taken from the load
    /// (whose input counts `F v`) and delivered out of the system.
    fn power_flows(
        &self,
        _t: f64,
        _x: &[f64],
        u: &[f64],
        _c: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        let delivered = -u[0] * u[1];
        Ok(PowerFlows {
            input_w: delivered,
            output_w: delivered,
            dissipated_w: 0.0,
        })
    }
}
