//! The muscle: one FAM (or `count` identical ones in parallel) with a hydraulic port (gauge
//! pressure in, volume flow out) and a mechanical port (contraction and its rate in, force
//! out), any force law of fam-model (ideal, corrected, elastic bladder) and braid friction.
//!
//! The fluid is incompressible: the flow the muscle draws is its volume rate
//! `Q = n (dV/dε / l0) ẋ` (eqs. 4–5, 15–16) and its pressure is imposed from outside, by a
//! pressure-control valve or by a compliant `hydraulic_volume` (docs/DECISIONS.md). Energy:
//! hydraulic power `P Q` in, mechanical power `F ẋ` out, braid friction and the conversion
//! loss of the corrected law `n (P dV/dx − F_law) ẋ` dissipated (its negative part booked as
//! an input, `conversion_gain`, as the climbing robot's muscles do).

use fam_model::{Fam, FamParams, ForceLaw};
use serde::Deserialize;
use serde_json::Value;
use sim_core::{
    EnergyAccounting, EvalError, JacobianSink, ParamError, PowerChannel, PowerFlows, Signal,
    Subsystem,
};

use super::finite_inputs;
use crate::registry::{BlockType, Built, ParamDoc, Role, parse};

/// Parameters of the muscle type.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct MuscleParams {
    /// One muscle (`data/params/table3_fam.json`).
    muscle: FamParams,
    /// Identical muscles in mechanical parallel on one pressure.
    #[serde(default = "one")]
    count: f64,
}

fn one() -> f64 {
    1.0
}

/// The muscle type.
pub(crate) const MUSCLE: BlockType = BlockType {
    name: "muscle",
    about: "fluidic artificial muscle(s): hydraulic port (pressure in, flow out), mechanical port (contraction in, force out)",
    equation: "F = n (F_law(x/l0, P) - F_f(x/l0, P, xdot)) (eqs. 6, 9-14 or model E1); Q = n dV/dx xdot (eqs. 4-5, 15-16)",
    params: &[
        ParamDoc::new(
            "muscle",
            "-",
            "table",
            "fam_model::FamParams: geometry, force_law {kind = ideal | corrected | corrected_from_measurement | elastic_bladder}, friction (optional)",
        ),
        ParamDoc::new(
            "count",
            "-",
            "[1, inf), default 1",
            "identical muscles in parallel",
        ),
    ],
    example: r#"{"muscle": {"geometry": {"initial_length_m": 0.165, "initial_braid_radius_m": 0.003225, "initial_braid_angle_rad": 0.5235987755982988}, "force_law": {"kind": "corrected", "force_correction": 0.97, "strain_correction": 1.57}, "friction": {"static_coefficient": 0.015, "kinetic_coefficient": 0.105, "stribeck_velocity_m_per_s": 0.15, "contact_ratio": 1.0, "contact_surface": "fibre_crossing", "sign_smoothing_velocity_m_per_s": 0.0001}}}"#,
    operating_point: &[4.0e5, 0.012, 0.01],
    defaults: &[],
    role: Role::Internal,
    gains: &["conversion_gain"],
    build: build_muscle,
};

fn build_muscle(params: &Value) -> Result<Built, ParamError> {
    let p: MuscleParams = parse(params)?;
    sim_core::validate::in_closed("count", p.count, 1.0, f64::MAX)?;
    Ok(Built::plain(Muscle {
        fam: Fam::new(p.muscle)?,
        count: p.count,
    }))
}

const MUSCLE_INPUTS: &[Signal] = &[
    Signal::new("gauge_pressure", "Pa"),
    Signal::new("contraction", "m"),
    Signal::new("contraction_rate", "m/s"),
];
const MUSCLE_OUTPUTS: &[Signal] = &[Signal::new("force", "N"), Signal::new("flow", "m^3/s")];
const MUSCLE_CHANNELS: &[PowerChannel] = &[
    PowerChannel::loss("friction_loss"),
    PowerChannel::loss("conversion_loss"),
    PowerChannel::meter("conversion_gain"),
];

/// The muscle block.
#[derive(Debug, Clone)]
struct Muscle {
    fam: Fam,
    count: f64,
}

/// One evaluation, per muscle.
struct Point {
    law: fam_model::ForceEval,
    friction: Option<fam_model::FrictionEval>,
    /// `dV/dx` [m²] and `d²V/dx²` [m].
    dvdx: f64,
    d2vdx2: f64,
}

impl Muscle {
    fn point(&self, u: &[f64]) -> Result<Point, EvalError> {
        finite_inputs("muscle", MUSCLE_INPUTS, u)?;
        let geometry = self.fam.geometry();
        let l0 = geometry.initial_length_m();
        let strain = u[1] / l0;
        let law = self.fam.force_law().evaluate(strain, u[0])?;
        let friction = self
            .fam
            .friction()
            .map(|f| f.force(geometry, strain, u[0], u[2]))
            .transpose()?;
        let v = geometry.volume(strain)?;
        Ok(Point {
            law,
            friction,
            dvdx: v.dvolume_dstrain_m3 / l0,
            d2vdx2: v.d2volume_dstrain2_m3 / (l0 * l0),
        })
    }
}

impl Point {
    fn friction_n(&self) -> f64 {
        self.friction.map_or(0.0, |f| f.force_n)
    }
}

impl Subsystem for Muscle {
    fn name(&self) -> &'static str {
        "muscle"
    }
    fn states(&self) -> &'static [Signal] {
        &[]
    }
    fn inputs(&self) -> &'static [Signal] {
        MUSCLE_INPUTS
    }
    fn outputs(&self) -> &'static [Signal] {
        MUSCLE_OUTPUTS
    }
    fn initial_state(&self, _x0: &mut [f64]) {}
    fn eval_outputs(&self, _t: f64, _x: &[f64], u: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        let e = self.point(u)?;
        y[0] = self.count * (e.law.force_n - e.friction_n());
        y[1] = self.count * e.dvdx * u[2];
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t: f64,
        _x: &[f64],
        u: &[f64],
        _d: &mut [f64],
    ) -> Result<(), EvalError> {
        self.point(u).map(|_| ())
    }
    fn jacobian(
        &self,
        _t: f64,
        _x: &[f64],
        u: &[f64],
        j: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        let e = self.point(u)?;
        let n = self.count;
        let l0 = self.fam.geometry().initial_length_m();
        let (ff_e, ff_p, ff_v) = e.friction.map_or((0.0, 0.0, 0.0), |f| {
            (
                f.dforce_dstrain_n,
                f.dforce_dpressure_m2,
                f.dforce_dvelocity_n_s_per_m,
            )
        });
        j.dg_du(0, 0, n * (e.law.dforce_dpressure_m2 - ff_p));
        j.dg_du(0, 1, n * (e.law.dforce_dstrain_n - ff_e) / l0);
        j.dg_du(0, 2, -n * ff_v);
        j.dg_du(1, 1, n * e.d2vdx2 * u[2]);
        j.dg_du(1, 2, n * e.dvdx);
        Ok(())
    }
}

impl EnergyAccounting for Muscle {
    fn stored_energy_j(&self, _x: &[f64]) -> f64 {
        0.0
    }
    fn power_channels(&self) -> &'static [PowerChannel] {
        MUSCLE_CHANNELS
    }
    /// Input `P Q` (plus the conversion gain), output `F ẋ`, dissipated friction and
    /// conversion loss (module docs).
    fn power_flows(
        &self,
        _t: f64,
        _x: &[f64],
        u: &[f64],
        c: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        let e = self.point(u)?;
        let (n, p, xdot) = (self.count, u[0], u[2]);
        let conversion = n * (p * e.dvdx - e.law.force_n) * xdot;
        let friction = n * e.friction_n() * xdot;
        let (loss, gain) = (conversion.max(0.0), (-conversion).max(0.0));
        c.copy_from_slice(&[friction, loss, gain]);
        Ok(PowerFlows {
            input_w: n * p * e.dvdx * xdot + gain,
            output_w: n * (e.law.force_n - e.friction_n()) * xdot,
            dissipated_w: friction + loss,
        })
    }
}
