//! The Chapter IV actuator as a library type: `tracked_load`, the hanging mass on a SEMU or an
//! AVR bundle with one ideal pressure-control valve per motor unit and the exact
//! inverse-dynamics feedforward plus PD feedback that commands them. It is
//! [`coupled_sim::tracking::TrackedLoad`] built from the very parameter objects of the built-in
//! `tracking` kind, so a system file of the Ch. IV case assembles the kind's system; its end
//! stop and recruitment ladder are the components `rest_stop` and `recruitment`.
//!
//! Its controller alone is `inverse_dynamics`: the force target of exact inverse dynamics with
//! PD feedback and the valve pressure the bundle's inverse force law gives for it
//! ([`coupled_sim::tracking::InverseDynamics`], [`coupled_sim::tracking::linear_force`]), the
//! very code the tracked load commands its valves with, between a reference and a measured
//! load of a system file.

use coupled_sim::tracking::{
    Actuator, InverseDynamics, LoadParams, TrackedLoad, check_identical_units, linear_force,
    semu_params,
};
use recruitment::{Bundle, BundleParams, RecruitmentState};
use serde::Deserialize;
use serde_json::Value;
use sim_core::{
    EnergyAccounting, EvalError, JacobianSink, ParamError, PowerFlows, Signal, Subsystem,
};

use super::finite_inputs;
use super::mechanics::standard_gravity;
use crate::registry::{BlockType, Built, ParamDoc, Role, parse};

/// Parameters of the tracked-load type.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct TrackedLoadParams {
    /// The bundle (`data/params/ch4_avr_bundle.json`).
    bundle: BundleParams,
    /// `semu`: one muscle of the bundle's whole cross-section (`semu_params`); `avr`: the
    /// bundle itself, one valve per unit.
    #[serde(default = "avr")]
    actuator: Actuator,
    /// Mass, gravity, path and controller (`data/params/ch4_tracking.json`).
    load: LoadParams,
    /// Supply pressure at which the starting recruitment level is planned \[Pa\] (the
    /// accumulator's charge pressure in the built-in kind); without it the run starts at
    /// level 0.
    #[serde(default)]
    planning_gauge_pressure_pa: Option<f64>,
}

fn avr() -> Actuator {
    Actuator::Avr
}

/// The actuator block of a `tracked_load` block's `params` (for the components that read it).
///
/// # Errors
/// As the block's constructor.
pub(crate) fn tracked_load(params: &Value) -> Result<TrackedLoad, ParamError> {
    Ok(parsed(params)?.0)
}

fn parsed(params: &Value) -> Result<(TrackedLoad, Option<f64>), ParamError> {
    let p: TrackedLoadParams = parse(params)?;
    let bundle = match p.actuator {
        Actuator::Semu => semu_params(&p.bundle)?,
        Actuator::Avr => p.bundle,
    };
    let load = TrackedLoad::new(Bundle::new(bundle)?, p.load)?;
    Ok((load, p.planning_gauge_pressure_pa))
}

fn build(params: &Value) -> Result<Built, ParamError> {
    let (load, planning) = parsed(params)?;
    let level = match planning {
        None => 0,
        Some(p) => {
            let p = sim_core::validate::within(
                "planning_gauge_pressure_pa",
                p,
                sim_core::limits::PRESSURE_PA,
            )?;
            load.plan(p)
                .map_err(|e| ParamError::Inconsistent {
                    name: "planning_gauge_pressure_pa",
                    value: p,
                    reason: e.to_string(),
                })?
                .level
        }
    };
    Ok(Built {
        block: Box::new(load),
        // At rest on the stop, at the planned level.
        initial: Some(vec![0.0, 0.0, level as f64]),
        // The built-in kind's scales: 1 mm, 10 mm/s, and 1 for the level (changed by resets).
        scales: vec![1e-3, 1e-2, 1.0],
    })
}

/// The Ch. IV muscle (data/params/ch4_avr_bundle.json), for the example.
macro_rules! ch4_muscle {
    () => {
        r#"{"geometry": {"initial_length_m": 0.12, "initial_braid_radius_m": 0.006, "initial_braid_angle_rad": 0.4363323129985824}, "force_law": {"kind": "elastic_bladder", "thickness_m": 0.0005, "youngs_modulus_pa": 1500000.0, "poisson_ratio": 0.5, "hoop_prestrain": 0.15, "strain_energy": "hookean"}}"#
    };
}

/// The example: two Ch. IV units of 1 and 2 muscles lifting 10 kg along the Ch. IV path.
const EXAMPLE: &str = concat!(
    r#"{"bundle": {"units": [{"name": "mu1", "muscle_count": 1, "muscle": "#,
    ch4_muscle!(),
    r#"}, {"name": "mu2", "muscle_count": 2, "muscle": "#,
    ch4_muscle!(),
    r#"}], "lag_model": "slack_braid"}, "actuator": "avr", "load": {"mass_kg": 10.0, "gravity_m_per_s2": 9.81, "path": {"amplitude_m": 0.018, "frequency_hz": 0.25}, "controller": {"natural_frequency_rad_per_s": 30.0, "damping_ratio": 1.0, "recruit_up_fraction": 0.95, "recruit_down_fraction": 0.8}}}"#
);

/// The Ch. IV tracked load.
pub(crate) const TRACKED_LOAD: BlockType = BlockType {
    name: "tracked_load",
    about: "the Ch. IV actuator: a hanging mass on a SEMU or AVR bundle, one ideal pressure-control valve per unit, inverse-dynamics feedforward + PD control (coupled_sim::tracking::TrackedLoad)",
    equation: "m xddot = F - m g, F = alpha(eps) (P - P_eng(eps)), alpha = sum_recruited n_i V'(eps)/l0, eps = x/l0; \
               F_target = m (g + xddot_ref + w_c^2 (x_ref - x) + 2 zeta w_c (xdot_ref - xdot)), P = clamp(P_eng + F_target/alpha, P_eng, P_supply); \
               x_ref = (x_max/2)(1 - cos 2 pi f t); draw = alpha xdot (filling), vented to the tank when extending; \
               stored m xdot^2/2 + m g x + U(eps) (reconstruction 1.10-1.11, gaps 12-13; Chapman 2018 Ch. IV; the recruitment level is a state changed only by the `recruitment` component, `resting` is driven by the `rest_stop` component)",
    params: &[
        ParamDoc::new(
            "bundle",
            "-",
            "table, at most 8 units of one muscle, slack-braid lag model",
            "recruitment::BundleParams (units: name, muscle_count, muscle; lag_model), e.g. data/params/ch4_avr_bundle.json",
        ),
        ParamDoc::new(
            "actuator",
            "-",
            "\"semu\" or \"avr\", default \"avr\"",
            "semu: one muscle of radius sqrt(n) r0 (the bundle's cross-section); avr: the bundle, one valve per unit",
        ),
        ParamDoc::new("load.mass_kg", "kg", "1e-6 to 1e4", "m, the hanging mass"),
        ParamDoc::new("load.gravity_m_per_s2", "m/s^2", "0.01 to 100", "g"),
        ParamDoc::new(
            "load.path.amplitude_m",
            "m",
            "1e-6 m to below l0 x the ideal free strain",
            "x_max, the peak-to-peak stroke of the raised cosine",
        ),
        ParamDoc::new("load.path.frequency_hz", "Hz", "1e-6 to 1e5", "f"),
        ParamDoc::new(
            "load.controller.natural_frequency_rad_per_s",
            "rad/s",
            "1e-6 to 1e5",
            "w_c, closed-loop natural frequency of the position error",
        ),
        ParamDoc::new(
            "load.controller.damping_ratio",
            "-",
            "1e-3 to 100",
            "zeta, closed-loop damping ratio",
        ),
        ParamDoc::new(
            "load.controller.recruit_up_fraction",
            "-",
            "(0, 1]",
            "rho_up: recruit the next level when P_req > rho_up P_supply",
        ),
        ParamDoc::new(
            "load.controller.recruit_down_fraction",
            "-",
            "(0, rho_up)",
            "rho_down: release when the level below peaks under rho_down P_supply",
        ),
        ParamDoc::new(
            "planning_gauge_pressure_pa",
            "Pa",
            "1 Pa to 100 MPa, optional",
            "supply pressure at which the starting level is planned (the accumulator's charge pressure); default level 0",
        ),
    ],
    example: EXAMPLE,
    operating_point: &[4.5e5, 0.0],
    defaults: &[("resting", 0.0)],
    role: Role::Internal,
    gains: &[],
    build,
};

/// Parameters of the inverse-dynamics controller type.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ControllerBlockParams {
    /// The bundle it commands, every unit at the one pressure (identical muscles).
    bundle: BundleParams,
    mass_kg: f64,
    #[serde(default = "standard_gravity")]
    gravity_m_per_s2: f64,
    natural_frequency_rad_per_s: f64,
    damping_ratio: f64,
}

/// The example: the Ch. IV controller of 10 kg on two units of 1 and 2 Ch. IV muscles.
const CONTROLLER_EXAMPLE: &str = concat!(
    r#"{"bundle": {"units": [{"name": "mu1", "muscle_count": 1, "muscle": "#,
    ch4_muscle!(),
    r#"}, {"name": "mu2", "muscle_count": 2, "muscle": "#,
    ch4_muscle!(),
    r#"}], "lag_model": "slack_braid"}, "mass_kg": 10.0, "gravity_m_per_s2": 9.81, "natural_frequency_rad_per_s": 30.0, "damping_ratio": 1.0}"#
);

/// The inverse-dynamics controller.
pub(crate) const INVERSE_DYNAMICS: BlockType = BlockType {
    name: "inverse_dynamics",
    about: "the Ch. IV tracking controller alone: exact inverse-dynamics feedforward with PD feedback, and the valve pressure of a bundle's inverse force law (coupled_sim::tracking::InverseDynamics)",
    equation: "force = m (g + a_ref + w_c^2 (x_ref - x) + 2 zeta w_c (v_ref - v)); pressure = P_eng(eps) + force / alpha(eps), alpha = sum n_i V'(eps)/l0, eps = x/l0 (every unit recruited; reconstruction 1.11, Chapman 2018 Ch. IV; the valve clamps it)",
    params: &[
        ParamDoc::new(
            "bundle",
            "-",
            "table, units of one muscle, slack-braid lag model",
            "recruitment::BundleParams of the bundle commanded, e.g. data/params/ch4_avr_bundle.json",
        ),
        ParamDoc::new("mass_kg", "kg", "1e-6 to 1e4", "m, the load"),
        ParamDoc::new(
            "gravity_m_per_s2",
            "m/s^2",
            "0.01 to 100, default 9.81",
            "g",
        ),
        ParamDoc::new(
            "natural_frequency_rad_per_s",
            "rad/s",
            "1e-6 to 1e5",
            "w_c, closed-loop natural frequency of the position error",
        ),
        ParamDoc::new("damping_ratio", "-", "1e-3 to 100", "zeta"),
    ],
    example: CONTROLLER_EXAMPLE,
    operating_point: &[0.009, 0.02, 0.1, 0.008, 0.015],
    defaults: &[("reference_acceleration", 0.0)],
    role: Role::Internal,
    gains: &[],
    build: build_controller,
};

fn build_controller(params: &Value) -> Result<Built, ParamError> {
    let p: ControllerBlockParams = parse(params)?;
    let bundle = Bundle::new(p.bundle)?;
    check_identical_units(&bundle)?;
    let law = InverseDynamics::new(
        p.mass_kg,
        p.gravity_m_per_s2,
        p.natural_frequency_rad_per_s,
        p.damping_ratio,
    )?;
    Ok(Built::plain(Controller {
        all: bundle.all_recruited(),
        bundle,
        law,
    }))
}

const CONTROLLER_INPUTS: &[Signal] = &[
    Signal::new("reference_position", "m"),
    Signal::new("reference_velocity", "m/s"),
    Signal::new("reference_acceleration", "m/s/s"),
    Signal::new("position", "m"),
    Signal::new("velocity", "m/s"),
];
const CONTROLLER_OUTPUTS: &[Signal] = &[Signal::new("force", "N"), Signal::new("pressure", "Pa")];

/// The inverse-dynamics controller block.
#[derive(Debug, Clone)]
struct Controller {
    bundle: Bundle,
    all: RecruitmentState,
    law: InverseDynamics,
}

impl Controller {
    /// `(force, pressure, α, ∂α/∂x, ∂P_eng/∂x)`.
    fn command(&self, u: &[f64]) -> Result<(f64, f64, f64, f64, f64), EvalError> {
        finite_inputs("inverse_dynamics", CONTROLLER_INPUTS, u)?;
        let force = self.law.target_force_n((u[0], u[1], u[2]), u[3], u[4]);
        let l0 = self.bundle.initial_length_m();
        let strain = u[3] / l0;
        let f = linear_force(&self.bundle, &self.all, strain)?;
        let p_eng = f.engagement_pressure_pa;
        // P_eng = P_lag(eps) above the threshold, where the engaged force vanishes:
        // dP_eng/deps = -(dF/deps)/(dF/dP) at P_eng; constant at the threshold.
        let dpeng_dx = if p_eng > self.bundle.units()[0].threshold_pressure_pa() {
            let e = self.bundle.evaluate_state(strain, &self.all, p_eng)?;
            -e.dforce_dstrain_n / (l0 * e.dforce_dpressure_m2)
        } else {
            0.0
        };
        Ok((
            force,
            p_eng + force / f.area_m2,
            f.area_m2,
            f.darea_dposition_m,
            dpeng_dx,
        ))
    }
}

impl Subsystem for Controller {
    fn name(&self) -> &'static str {
        "inverse_dynamics"
    }
    fn states(&self) -> &'static [Signal] {
        &[]
    }
    fn inputs(&self) -> &'static [Signal] {
        CONTROLLER_INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        CONTROLLER_OUTPUTS
    }
    fn initial_state(&self, _x0: &mut [f64]) {}
    fn eval_outputs(&self, _t: f64, _x: &[f64], u: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        let (force, pressure, ..) = self.command(u)?;
        y[0] = force;
        y[1] = pressure;
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t: f64,
        _x: &[f64],
        u: &[f64],
        _d: &mut [f64],
    ) -> Result<(), EvalError> {
        self.command(u).map(|_| ())
    }
    fn jacobian(
        &self,
        _t: f64,
        _x: &[f64],
        u: &[f64],
        j: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        let (force, _, area, darea, dpeng) = self.command(u)?;
        let m = self.law.mass_kg();
        let (kp, kd) = self.law.gains();
        // dF/du: reference position, velocity, acceleration, measured position, velocity.
        let df = [m * kp, m * kd, m, -m * kp, -m * kd];
        for (k, &d) in df.iter().enumerate() {
            j.dg_du(0, k, d);
            // The pressure also moves with the position through P_eng and alpha.
            let through_law = if k == 3 {
                dpeng - force * darea / (area * area)
            } else {
                0.0
            };
            j.dg_du(1, k, d / area + through_law);
        }
        Ok(())
    }
}

super::signals::signal_block_energy!(Controller);
