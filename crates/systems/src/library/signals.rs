//! Signal blocks: they carry information, not power (their power flows are zero). A constant,
//! a prescribed sinusoidal trajectory and a PD controller; their units are parameters, so a
//! wire from a `rad` reference into a `m` input is still a unit mismatch.

use serde::Deserialize;
use sim_core::{
    EnergyAccounting, EvalError, JacobianSink, ParamError, PowerFlows, Signal, Subsystem,
};

use super::finite_inputs;
use crate::intern;
use crate::registry::{BlockType, Built, ParamDoc, Role, parse};

/// A unit spelled in a parameter: ASCII, no spaces, not empty.
fn unit(name: &'static str, text: &str) -> Result<&'static str, ParamError> {
    if text.is_empty() || !text.chars().all(|c| c.is_ascii_graphic()) {
        return Err(ParamError::Inconsistent {
            name,
            value: f64::NAN,
            reason: format!(
                "unit `{text}` must be ASCII without spaces, e.g. \"Pa\", \"rad\", \"m^3/s\""
            ),
        });
    }
    Ok(intern::name(text))
}

/// `unit` per second.
fn per_second(u: &str) -> &'static str {
    intern::name(&format!("{u}/s"))
}

/// The trait methods every signal block shares: no states, no energy.
macro_rules! signal_block_energy {
    ($t:ty) => {
        impl EnergyAccounting for $t {
            fn stored_energy_j(&self, _x: &[f64]) -> f64 {
                0.0
            }
            fn power_flows(
                &self,
                _t: f64,
                _x: &[f64],
                _u: &[f64],
                _c: &mut [f64],
            ) -> Result<PowerFlows, EvalError> {
                Ok(PowerFlows::default())
            }
        }
    };
}
pub(crate) use signal_block_energy;

/// Parameters of a constant.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ConstantParams {
    value: f64,
    unit: String,
}

/// Constant.
pub(crate) const CONSTANT: BlockType = BlockType {
    name: "constant",
    about: "a constant signal of a stated unit (a co-contraction pressure, a set point)",
    equation: "value = c",
    params: &[
        ParamDoc::new("value", "unit", "finite", "c"),
        ParamDoc::new("unit", "-", "ASCII unit", "its unit, e.g. \"Pa\""),
    ],
    example: r#"{"value": 2.0e5, "unit": "Pa"}"#,
    operating_point: &[],
    defaults: &[],
    role: Role::Internal,
    gains: &[],
    build: |p| {
        let p: ConstantParams = parse(p)?;
        sim_core::validate::finite("value", p.value)?;
        let outputs = intern::signals(&[Signal::new("value", unit("unit", &p.unit)?)]);
        Ok(Built::plain(Constant {
            value: p.value,
            outputs,
        }))
    },
};

/// The constant block.
#[derive(Debug, Clone, Copy)]
struct Constant {
    value: f64,
    outputs: &'static [Signal],
}

impl Subsystem for Constant {
    fn name(&self) -> &'static str {
        "constant"
    }
    fn states(&self) -> &'static [Signal] {
        &[]
    }
    fn inputs(&self) -> &'static [Signal] {
        &[]
    }
    fn outputs(&self) -> &'static [Signal] {
        self.outputs
    }
    fn initial_state(&self, _x0: &mut [f64]) {}
    fn eval_outputs(
        &self,
        _t: f64,
        _x: &[f64],
        _u: &[f64],
        y: &mut [f64],
    ) -> Result<(), EvalError> {
        y[0] = self.value;
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t: f64,
        _x: &[f64],
        _u: &[f64],
        _d: &mut [f64],
    ) -> Result<(), EvalError> {
        Ok(())
    }
    fn jacobian(
        &self,
        _t: f64,
        _x: &[f64],
        _u: &[f64],
        _j: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        Ok(())
    }
}

signal_block_energy!(Constant);

/// Parameters of a sinusoidal reference.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct SineParams {
    amplitude: f64,
    frequency_hz: f64,
    #[serde(default)]
    offset: f64,
    #[serde(default)]
    phase_rad: f64,
    unit: String,
}

/// Sinusoidal reference.
pub(crate) const SINE_REFERENCE: BlockType = BlockType {
    name: "sine_reference",
    about: "a prescribed sinusoidal trajectory with its rate and acceleration (a tracking reference)",
    equation: "r = r0 + A sin(2 pi f t + phi), with exact first and second derivatives",
    params: &[
        ParamDoc::new("amplitude", "unit", "finite", "A"),
        ParamDoc::new("frequency_hz", "Hz", "[0, inf)", "f"),
        ParamDoc::new("offset", "unit", "finite, default 0", "r0"),
        ParamDoc::new("phase_rad", "rad", "finite, default 0", "phi"),
        ParamDoc::new("unit", "-", "ASCII unit", "unit of r (\"m\", \"rad\")"),
    ],
    example: r#"{"amplitude": 0.349, "frequency_hz": 0.5, "unit": "rad"}"#,
    operating_point: &[],
    defaults: &[],
    role: Role::Internal,
    gains: &[],
    build: |p| {
        let p: SineParams = parse(p)?;
        sim_core::validate::finite("amplitude", p.amplitude)?;
        sim_core::validate::non_negative("frequency_hz", p.frequency_hz)?;
        sim_core::validate::finite("offset", p.offset)?;
        sim_core::validate::finite("phase_rad", p.phase_rad)?;
        let u = unit("unit", &p.unit)?;
        let rate = per_second(u);
        let outputs = intern::signals(&[
            Signal::new("position", u),
            Signal::new("velocity", rate),
            Signal::new("acceleration", per_second(rate)),
        ]);
        Ok(Built::plain(Sine { p, outputs }))
    },
};

/// The sinusoidal reference block.
#[derive(Debug, Clone)]
struct Sine {
    p: SineParams,
    outputs: &'static [Signal],
}

impl Subsystem for Sine {
    fn name(&self) -> &'static str {
        "sine_reference"
    }
    fn states(&self) -> &'static [Signal] {
        &[]
    }
    fn inputs(&self) -> &'static [Signal] {
        &[]
    }
    fn outputs(&self) -> &'static [Signal] {
        self.outputs
    }
    fn initial_state(&self, _x0: &mut [f64]) {}
    fn eval_outputs(&self, t: f64, _x: &[f64], _u: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        let w = 2.0 * std::f64::consts::PI * self.p.frequency_hz;
        let (s, c) = (w * t + self.p.phase_rad).sin_cos();
        let a = self.p.amplitude;
        y[0] = self.p.offset + a * s;
        y[1] = a * w * c;
        y[2] = -a * w * w * s;
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t: f64,
        _x: &[f64],
        _u: &[f64],
        _d: &mut [f64],
    ) -> Result<(), EvalError> {
        Ok(())
    }
    fn jacobian(
        &self,
        _t: f64,
        _x: &[f64],
        _u: &[f64],
        _j: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        Ok(())
    }
}

signal_block_energy!(Sine);

/// Parameters of a PD controller.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct PdParams {
    proportional_gain: f64,
    derivative_gain: f64,
    #[serde(default)]
    bias: f64,
    input_unit: String,
    output_unit: String,
}

/// PD controller.
pub(crate) const PD_CONTROLLER: BlockType = BlockType {
    name: "pd_controller",
    about: "proportional-derivative controller with a bias (a co-contraction pressure); negative gains for the antagonist",
    equation: "command = bias + k_p (r - y) + k_d (rdot - ydot)",
    params: &[
        ParamDoc::new("proportional_gain", "output/input", "finite", "k_p"),
        ParamDoc::new("derivative_gain", "output*s/input", "finite", "k_d"),
        ParamDoc::new(
            "bias",
            "output",
            "finite, default 0",
            "command at zero error",
        ),
        ParamDoc::new("input_unit", "-", "ASCII unit", "unit of r and y (\"rad\")"),
        ParamDoc::new(
            "output_unit",
            "-",
            "ASCII unit",
            "unit of the command (\"Pa\")",
        ),
    ],
    example: r#"{"proportional_gain": 1.0e6, "derivative_gain": 5.0e4, "bias": 2.0e5, "input_unit": "rad", "output_unit": "Pa"}"#,
    operating_point: &[0.3, 0.5, 0.25, 0.4],
    defaults: &[("reference_rate", 0.0), ("measured_rate", 0.0)],
    role: Role::Internal,
    gains: &[],
    build: |p| {
        let p: PdParams = parse(p)?;
        sim_core::validate::finite("proportional_gain", p.proportional_gain)?;
        sim_core::validate::finite("derivative_gain", p.derivative_gain)?;
        sim_core::validate::finite("bias", p.bias)?;
        let u = unit("input_unit", &p.input_unit)?;
        let rate = per_second(u);
        let inputs = intern::signals(&[
            Signal::new("reference", u),
            Signal::new("reference_rate", rate),
            Signal::new("measured", u),
            Signal::new("measured_rate", rate),
        ]);
        let outputs =
            intern::signals(&[Signal::new("command", unit("output_unit", &p.output_unit)?)]);
        Ok(Built::plain(Pd { p, inputs, outputs }))
    },
};

/// The PD controller block.
#[derive(Debug, Clone)]
struct Pd {
    p: PdParams,
    inputs: &'static [Signal],
    outputs: &'static [Signal],
}

impl Subsystem for Pd {
    fn name(&self) -> &'static str {
        "pd_controller"
    }
    fn states(&self) -> &'static [Signal] {
        &[]
    }
    fn inputs(&self) -> &'static [Signal] {
        self.inputs
    }
    fn outputs(&self) -> &'static [Signal] {
        self.outputs
    }
    fn initial_state(&self, _x0: &mut [f64]) {}
    fn eval_outputs(&self, _t: f64, _x: &[f64], u: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        finite_inputs("pd_controller", self.inputs, u)?;
        let p = &self.p;
        y[0] = p.bias + p.proportional_gain * (u[0] - u[2]) + p.derivative_gain * (u[1] - u[3]);
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t: f64,
        _x: &[f64],
        u: &[f64],
        _d: &mut [f64],
    ) -> Result<(), EvalError> {
        finite_inputs("pd_controller", self.inputs, u)
    }
    fn jacobian(
        &self,
        _t: f64,
        _x: &[f64],
        _u: &[f64],
        j: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        let (kp, kd) = (self.p.proportional_gain, self.p.derivative_gain);
        j.dg_du(0, 0, kp);
        j.dg_du(0, 1, kd);
        j.dg_du(0, 2, -kp);
        j.dg_du(0, 3, -kd);
        Ok(())
    }
}

signal_block_energy!(Pd);
