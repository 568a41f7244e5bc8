//! Loads and linkages: a hanging mass (the Ch. IV load), a linear spring, a revolute joint with
//! inertia, gravity and damping, and a pulley (moment arm) through which a muscle acts on a
//! joint.
//!
//! Sign conventions (wires carry no sign): a muscle's `contraction` and `force` are positive
//! when it shortens and pulls; the hanging mass's `position` is its rise, so a muscle above it
//! reads `contraction = position` and its force lifts; a pulley's `direction` (+1 or −1) says
//! whether the muscle's contraction turns the joint to positive or negative angles.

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

fn standard_gravity() -> f64 {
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
    about: "a mass hanging from the force acting on it, moving vertically (the Ch. IV load)",
    equation: "dy/dt = v; m dv/dt = F - m g; stored energy m v^2 / 2 + m g y",
    params: &[
        ParamDoc::new("mass_kg", "kg", "(0, inf)", "m"),
        ParamDoc::new("gravity_m_per_s2", "m/s^2", "[0, inf), default 9.81", "g"),
    ],
    example: r#"{"mass_kg": 10.0}"#,
    operating_point: &[120.0],
    defaults: &[("force", 0.0)],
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
const MASS_INPUTS: &[Signal] = &[Signal::new("force", "N")];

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
        MASS_STATES
    }
    fn initial_state(&self, x0: &mut [f64]) {
        x0.fill(0.0);
    }
    fn eval_outputs(&self, _t: f64, x: &[f64], _u: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        y.copy_from_slice(x);
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t: f64,
        x: &[f64],
        u: &[f64],
        d: &mut [f64],
    ) -> Result<(), EvalError> {
        finite_inputs("hanging_mass", MASS_INPUTS, u)?;
        d[0] = x[1];
        d[1] = u[0] / self.0.mass_kg - self.0.gravity_m_per_s2;
        Ok(())
    }
    fn jacobian(
        &self,
        _t: f64,
        _x: &[f64],
        _u: &[f64],
        j: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        j.df_dx(0, 1, 1.0);
        j.df_du(1, 0, 1.0 / self.0.mass_kg);
        j.dg_dx(0, 0, 1.0);
        j.dg_dx(1, 1, 1.0);
        Ok(())
    }
}

impl EnergyAccounting for HangingMass {
    fn stored_energy_j(&self, x: &[f64]) -> f64 {
        let m = self.0.mass_kg;
        0.5 * m * x[1] * x[1] + m * self.0.gravity_m_per_s2 * x[0]
    }
    /// Input: the power of the force, `F v`.
    fn power_flows(
        &self,
        _t: f64,
        x: &[f64],
        u: &[f64],
        _c: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        Ok(PowerFlows {
            input_w: u[0] * x[1],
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
    about: "a link on a revolute joint with inertia, viscous damping and gravity (angle 0 hanging straight down)",
    equation: "J dw/dt = tau - b w - m g l_c sin(theta); stored energy J w^2 / 2 + m g l_c (1 - cos theta)",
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
    operating_point: &[0.4],
    defaults: &[("torque", 0.0)],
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
const JOINT_INPUTS: &[Signal] = &[Signal::new("torque", "N*m")];
const DAMPING: &[PowerChannel] = &[PowerChannel::loss("damping_loss")];

/// The revolute-joint block.
#[derive(Debug, Clone, Copy)]
struct Joint(JointParams);

impl Joint {
    /// `m g l_c` \[N·m\].
    fn gravity_moment(&self) -> f64 {
        self.0.mass_kg * self.0.gravity_m_per_s2 * self.0.com_distance_m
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
        JOINT_STATES
    }
    fn initial_state(&self, x0: &mut [f64]) {
        x0.fill(0.0);
    }
    fn eval_outputs(&self, _t: f64, x: &[f64], _u: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        y.copy_from_slice(x);
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t: f64,
        x: &[f64],
        u: &[f64],
        d: &mut [f64],
    ) -> Result<(), EvalError> {
        finite_inputs("revolute_joint", JOINT_INPUTS, u)?;
        let p = &self.0;
        d[0] = x[1];
        d[1] = (u[0] - p.damping_n_m_s_per_rad * x[1] - self.gravity_moment() * x[0].sin())
            / p.inertia_kg_m2;
        Ok(())
    }
    fn jacobian(
        &self,
        _t: f64,
        x: &[f64],
        _u: &[f64],
        j: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        let p = &self.0;
        j.df_dx(0, 1, 1.0);
        j.df_dx(1, 0, -self.gravity_moment() * x[0].cos() / p.inertia_kg_m2);
        j.df_dx(1, 1, -p.damping_n_m_s_per_rad / p.inertia_kg_m2);
        j.df_du(1, 0, 1.0 / p.inertia_kg_m2);
        j.dg_dx(0, 0, 1.0);
        j.dg_dx(1, 1, 1.0);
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
    /// Input `τ ω`, dissipated `b ω²`.
    fn power_flows(
        &self,
        _t: f64,
        x: &[f64],
        u: &[f64],
        c: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        c[0] = self.0.damping_n_m_s_per_rad * x[1] * x[1];
        Ok(PowerFlows {
            input_w: u[0] * x[1],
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
