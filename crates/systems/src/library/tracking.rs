//! The Chapter IV actuator as a library type: `tracked_load`, the hanging mass on a SEMU or an
//! AVR bundle with one ideal pressure-control valve per motor unit and the exact
//! inverse-dynamics feedforward plus PD feedback that commands them. It is
//! [`coupled_sim::tracking::TrackedLoad`] built from the very parameter objects of the built-in
//! `tracking` kind, so a system file of the Ch. IV case assembles the kind's system; its end
//! stop and recruitment ladder are the components `rest_stop` and `recruitment`.

use coupled_sim::tracking::{Actuator, LoadParams, TrackedLoad, semu_params};
use recruitment::{Bundle, BundleParams};
use serde::Deserialize;
use serde_json::Value;
use sim_core::ParamError;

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
