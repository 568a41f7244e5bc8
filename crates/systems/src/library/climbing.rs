//! The Chapter II climbing robot as library types: `climber` (the active pair of muscles on
//! Hoeken legs and the body they lift, [`coupled_sim::robot::Climber`]) and `climb_meter` (the
//! vent and impact losses the gait's resets book and the gait's quiet clock,
//! [`coupled_sim::robot::ClimbMeter`]). Their discrete logic is the component `gait`
//! ([`coupled_sim::robot::Gait`]), so a system file of the robot runs the very blocks and gait of
//! the built-in `climbing_robot` kind.

use coupled_sim::robot::{BodyParams, ClimbMeter, Climber};
use fam_model::{Fam, FamParams};
use linkage_kinematics::{HoekenLeg, HoekenParams};
use serde::Deserialize;
use serde_json::Value;
use sim_core::ParamError;

use crate::registry::{BlockType, Built, ParamDoc, Role, parse};

/// Parameters of the climber type.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ClimberParams {
    /// The muscle of each active leg (`data/params/table3_fam.json`).
    fam: FamParams,
    /// The Hoeken leg (`data/params/hoeken_leg.json`).
    leg: HoekenParams,
    /// Body mass, active legs, return spring, leg damping.
    body: BodyParams,
}

/// The climber of a `climber` block's `params` (for the `gait` component, which reads it).
///
/// # Errors
/// As the block's constructor.
pub(crate) fn climber(params: &Value) -> Result<Climber, ParamError> {
    let p: ClimberParams = parse(params)?;
    Climber::new(Fam::new(p.fam)?, HoekenLeg::new(p.leg)?, p.body)
}

fn build_climber(params: &Value) -> Result<Built, ParamError> {
    Ok(Built {
        block: Box::new(climber(params)?),
        // The built-in kind's scales (RobotModel::default_config): 1 rad, 0.1 m/s, 0.1 m.
        initial: None,
        scales: vec![1.0, 0.1, 0.1],
    })
}

/// The climber: Table 3 muscles on the calibrated Hoeken leg under the Table 3 body.
const CLIMBER_EXAMPLE: &str = r#"{"fam": {"geometry": {"initial_length_m": 0.165, "initial_braid_radius_m": 0.003225, "initial_braid_angle_rad": 0.5235987755982988}, "force_law": {"kind": "corrected", "force_correction": 0.97, "strain_correction": 1.57}, "friction": {"static_coefficient": 0.015, "kinetic_coefficient": 0.105, "stribeck_velocity_m_per_s": 0.15, "contact_ratio": 1.1380859374999999, "contact_surface": "fibre_crossing", "sign_smoothing_velocity_m_per_s": 0.0001}}, "leg": {"crank_m": 0.02492694428024589, "coupler_m": 0.06231736070061472, "rocker_m": 0.06231736070061472, "ground_m": 0.04985388856049178, "claw_ratio": 2.0, "moment_arm_m": 0.03, "max_crank_angle_rad": 1.3089969389957472, "branch": "clockwise"}, "body": {"mass_kg": 1.264, "active_legs": 2, "spring_rate_n_per_m": 60.0, "leg_damping_n_s_per_m": 0.0}}"#;

/// The climber type.
pub(crate) const CLIMBER: BlockType = BlockType {
    name: "climber",
    about: "the Ch. II climbing robot's active pair of muscles on Hoeken legs and the body they lift, one degree of freedom with stick-slip (coupled_sim::robot::Climber); its `slip` input is driven by the `gait` component",
    equation: "m dv/dt = n (F_m - K x - F_f - c xdot) dx/dy - m g, v = dy/dt = dy'(theta3) dtheta3/dt; x = r5 sin theta3 (eq. 23); \
               F_m = gamma_F P pi r0^2 [a (1 - k_eps eps)^2 - b] (eq. 9); F_f = s f(xdot) S_con(eps) P / kappa_c (eqs. 12-14); \
               Q_m = n dV/dx xdot (eq. 16); stored m v^2/2 + m g (y_b + dy) + n K x^2/2 (dissertation eqs. 9-16, 23-32; reconstruction 1.8)",
    params: &[
        ParamDoc::new(
            "fam",
            "-",
            "table",
            "fam_model::FamParams of each active leg's muscle, e.g. data/params/table3_fam.json",
        ),
        ParamDoc::new(
            "leg",
            "-",
            "table",
            "linkage_kinematics::HoekenParams: crank_m, coupler_m, rocker_m, ground_m, claw_ratio, moment_arm_m, max_crank_angle_rad, branch (data/params/hoeken_leg.json)",
        ),
        ParamDoc::new("body.mass_kg", "kg", "1e-6 to 1e4", "m, the robot's mass"),
        ParamDoc::new(
            "body.active_legs",
            "-",
            "1 or more",
            "n, legs actuated together (one muscle each)",
        ),
        ParamDoc::new(
            "body.spring_rate_n_per_m",
            "N/m",
            "[0, inf)",
            "K, return spring per leg",
        ),
        ParamDoc::new(
            "body.leg_damping_n_s_per_m",
            "N*s/m",
            "[0, inf)",
            "c, viscous damping per leg (0 in the dissertation)",
        ),
    ],
    example: CLIMBER_EXAMPLE,
    // 689 kPa at the inlet, sliding upwards.
    operating_point: &[6.89e5, 1.0],
    defaults: &[],
    role: Role::Internal,
    gains: &["conversion_gain"],
    build: build_climber,
};

/// The climb meter type.
pub(crate) const CLIMB_METER: BlockType = BlockType {
    name: "climb_meter",
    about: "the climbing robot's meter: the vent and impact losses the gait's resets book, and the gait's quiet clock (coupled_sim::robot::ClimbMeter); read by the `gait` component",
    equation: "d(vent_loss)/dt = 0, d(impact_loss)/dt = 0 (changed by the gait's resets only), d(quiet_clock)/dt = 1; stores and converts no energy",
    params: &[],
    example: "{}",
    operating_point: &[],
    defaults: &[],
    role: Role::Internal,
    gains: &[],
    build: |_| Ok(Built::plain(ClimbMeter)),
};
