//! The bundle: a passive-variable-recruitment (PVR) bundle of motor units (the recruitment
//! crate's [`recruitment::Bundle`], Chapter III, slack-braid lag) with a hydraulic port (gauge
//! pressure in, flow out) and a mechanical port (contraction and its rate in, force out),
//! like the `muscle` block.
//!
//! # Why the bundle has a pressure state
//!
//! A unit in the lag regime (pressurised above its threshold, held by the bundle past its own
//! free strain) holds the fluid volume of its own free contraction at that pressure, so the
//! bundle's volume depends on the pressure as well as the strain, `V_b(ε, P)`, and the flow it
//! draws is `V_ε ε̇ + V_P Ṗ`. A pressure imposed from outside gives no `Ṗ`, so the block holds
//! the units' pressure `p_b` as its state, behind its inlet: a laminar inlet conductance `G`
//! and the compliance `C = V_f/β` of the liquid in the bundle (a stated bulk modulus, as the
//! `hydraulic_volume`; docs/DECISIONS.md, "the bundle block's inlet"):
//!
//! ```text
//! Q = G (P - p_b)                                   (port flow, drawn from the port)
//! (V_P(ε, p_b) + C) dp_b/dt = Q - V_ε(ε, p_b) ẋ/l0  (volume balance of the bundle)
//! F = F_b(ε, p_b)                                   (recruitment::Bundle::evaluate_pvr)
//! ```
//!
//! with `ε = x/l0` and `V_b, F_b` the crate's PVR evaluation at `max(p_b, 0)` (below 0 Pa
//! every unit is below threshold). As `G → ∞` and `C → 0` it is the incompressible bundle at
//! the port pressure (`p_b = P`, `Q = dV_b/dt`); both are physical (the port's restriction,
//! the liquid's and hoses' compliance) but should be stiff for the ideal bundle, and results
//! then do not depend on them (tested).
//!
//! # Energy
//!
//! Input `P Q` (hydraulic, at the port), output `F ẋ`, dissipated the inlet throttling
//! `G (P − p_b)²` (channel `inlet_loss`), stored the liquid's `C p_b²/2`. What the units take
//! at their pressure and do not pass on as work, `p_b Q_b − F ẋ` with `Q_b = V_ε ẋ/l0 + V_P
//! ṗ_b`, is the rate of the bladders' strain energy `dU_b/dt` (engaged units obey
//! `F ẋ = (p V' − U') ε̇`, lag units `p V'(s) ṡ = U'(s) ṡ`: the recruitment crate's energy
//! identity). The block's states do not include the strain (an input), so, as the `muscle`
//! block books its elastic bladder, that power is the channel `conversion_loss` while
//! positive and `conversion_gain` (a meter booked as input) while negative; over a cycle they
//! differ by the bladders' energy change. The balance is exact, so the lag model must be
//! `slack_braid` (with `contact_at_threshold` the volume and energy jump at the threshold)
//! and the resistive force absent (its stored energy is not tracked).

use recruitment::{Bundle, BundleEval, BundleParams, LagModel, UnitRegime};
use serde::Deserialize;
use serde_json::Value;
use sim_core::{
    EnergyAccounting, EvalError, JacobianSink, ParamError, PowerChannel, PowerFlows, Signal,
    Subsystem,
};

use super::finite_inputs;
use crate::registry::{BlockType, Built, ParamDoc, Role, parse};

const NAME: &str = "pvr_bundle";

/// Parameters of the bundle type.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct BundleBlockParams {
    /// The bundle (`data/params/ch3_pvr_bundle.json`).
    bundle: BundleParams,
    /// `G` [m³/(s·Pa)].
    inlet_conductance_m3_per_s_per_pa: f64,
    /// `V_f` [m³].
    fluid_volume_m3: f64,
    /// `β` \[Pa\].
    bulk_modulus_pa: f64,
    /// `p_b` at `t = 0` \[Pa\].
    #[serde(default)]
    initial_gauge_pressure_pa: f64,
}

/// The bundle type.
pub(crate) const PVR_BUNDLE: BlockType = BlockType {
    name: NAME,
    about: "passive-variable-recruitment bundle of motor units (Ch. III, recruitment crate): hydraulic port (pressure in, flow out), mechanical port (contraction in, force out)",
    equation: "F = F_b(x/l0, p_b) (Ch. III PVR bundle, recruitment::Bundle::evaluate_pvr, slack-braid lag); Q = G (P - p_b); (dV_b/dp + V_f/beta) dp_b/dt = Q - dV_b/dx xdot (inlet conductance and liquid compliance: the lag units' volume depends on pressure)",
    params: &[
        ParamDoc::new(
            "bundle",
            "-",
            "table",
            "recruitment::BundleParams (data/params/ch3_pvr_bundle.json): units of elastic_bladder muscles of one rest length, lag_model = slack_braid, no resistive_force",
        ),
        ParamDoc::new(
            "inlet_conductance_m3_per_s_per_pa",
            "m^3/(s*Pa)",
            "(0, inf)",
            "G, the laminar conductance of the bundle's inlet (stiff: 1e-8 passes 1e-5 m^3/s at 1 kPa)",
        ),
        ParamDoc::new(
            "fluid_volume_m3",
            "m^3",
            "(0, inf)",
            "V_f, the liquid in the bundle and its hose",
        ),
        ParamDoc::new(
            "bulk_modulus_pa",
            "Pa",
            "(0, inf)",
            "beta, effective (water 2.2e9; lower it for a hose)",
        ),
        ParamDoc::new(
            "initial_gauge_pressure_pa",
            "Pa",
            "finite, default 0",
            "p_b at t = 0",
        ),
    ],
    example: r#"{"bundle": {"units": [{"name": "ltpmu", "muscle_count": 1, "muscle": {"geometry": {"initial_length_m": 0.1, "initial_braid_radius_m": 0.006, "initial_braid_angle_rad": 0.4363323129985824}, "force_law": {"kind": "elastic_bladder", "thickness_m": 0.0005, "youngs_modulus_pa": 1500000.0, "poisson_ratio": 0.5, "hoop_prestrain": 0.15, "strain_energy": "hookean"}}}, {"name": "htpmu", "muscle_count": 1, "muscle": {"geometry": {"initial_length_m": 0.1, "initial_braid_radius_m": 0.006, "initial_braid_angle_rad": 0.4363323129985824}, "force_law": {"kind": "elastic_bladder", "thickness_m": 0.003, "youngs_modulus_pa": 1500000.0, "poisson_ratio": 0.5, "hoop_prestrain": 0.15, "strain_energy": "hookean"}}}], "lag_model": "slack_braid"}, "inlet_conductance_m3_per_s_per_pa": 1e-8, "fluid_volume_m3": 2e-5, "bulk_modulus_pa": 2.2e9, "initial_gauge_pressure_pa": 2e5}"#,
    operating_point: &[3.0e5, 0.01, 0.02],
    defaults: &[],
    role: Role::Internal,
    gains: &["conversion_gain"],
    build: build_bundle,
};

fn refuse(name: &'static str, reason: &str) -> ParamError {
    ParamError::Inconsistent {
        name,
        value: 0.0,
        reason: reason.to_owned(),
    }
}

fn build_bundle(params: &Value) -> Result<Built, ParamError> {
    let p: BundleBlockParams = parse(params)?;
    let bundle = Bundle::new(p.bundle)?;
    if bundle.lag_model() != LagModel::SlackBraid {
        return Err(refuse(
            "lag_model",
            "the bundle block needs lag_model = slack_braid: with contact_at_threshold a unit's \
             volume and energy jump at its threshold, which no finite flow fills",
        ));
    }
    if bundle.resistive_force().is_some() {
        return Err(refuse(
            "resistive_force",
            "the bundle block cannot take a resistive force: its stored energy is not tracked, \
             so the block's ledger would not close",
        ));
    }
    let g = sim_core::validate::positive(
        "inlet_conductance_m3_per_s_per_pa",
        p.inlet_conductance_m3_per_s_per_pa,
    )?;
    let v = sim_core::validate::within(
        "fluid_volume_m3",
        p.fluid_volume_m3,
        sim_core::limits::VOLUME_M3,
    )?;
    let beta = sim_core::validate::positive("bulk_modulus_pa", p.bulk_modulus_pa)?;
    let p0 = sim_core::validate::finite("initial_gauge_pressure_pa", p.initial_gauge_pressure_pa)?;
    Ok(Built {
        block: Box::new(PvrBundle {
            bundle,
            conductance: g,
            compliance: v / beta,
        }),
        initial: Some(vec![p0]),
        // Gauge pressures of the supply are ~1e5 Pa.
        scales: vec![1.0e5],
    })
}

const STATES: &[Signal] = &[Signal::new("inner_pressure", "Pa")];
const INPUTS: &[Signal] = &[
    Signal::new("gauge_pressure", "Pa"),
    Signal::new("contraction", "m"),
    Signal::new("contraction_rate", "m/s"),
];
const OUTPUTS: &[Signal] = &[
    Signal::new("force", "N"),
    Signal::new("flow", "m^3/s"),
    Signal::new("inner_pressure", "Pa"),
];
const CHANNELS: &[PowerChannel] = &[
    PowerChannel::loss("inlet_loss"),
    PowerChannel::loss("conversion_loss"),
    PowerChannel::meter("conversion_gain"),
];

/// The bundle block (module docs).
#[derive(Debug, Clone)]
struct PvrBundle {
    bundle: Bundle,
    /// `G` [m³/(s·Pa)].
    conductance: f64,
    /// `C = V_f/β` [m³/Pa].
    compliance: f64,
}

/// One evaluation: the crate's PVR state and the derivative of the units' pressure.
struct Point {
    eval: BundleEval,
    /// `Q = G (P − p_b)` [m³/s].
    flow: f64,
    /// `V_P + C` [m³/Pa].
    capacity: f64,
    /// `dp_b/dt` [Pa/s].
    rate: f64,
}

impl PvrBundle {
    fn l0(&self) -> f64 {
        self.bundle.initial_length_m()
    }

    fn point(&self, x: &[f64], u: &[f64]) -> Result<Point, EvalError> {
        finite_inputs(NAME, INPUTS, u)?;
        let pb = sim_core::validate::domain(NAME, "inner_pressure", x[0], f64::MIN, f64::MAX)?;
        let eval = self.bundle.evaluate_pvr(u[1] / self.l0(), pb.max(0.0))?;
        let flow = self.conductance * (u[0] - pb);
        let capacity = eval.dvolume_dpressure_m3_per_pa + self.compliance;
        let rate = (flow - eval.dvolume_dstrain_m3 * u[2] / self.l0()) / capacity;
        Ok(Point {
            eval,
            flow,
            capacity,
            rate,
        })
    }

    /// `(∂V_ε/∂ε, ∂V_P/∂P)` at strain `eps` and units' pressure `p` (`V_ε = ∂V_b/∂ε` [m³],
    /// `V_P = ∂V_b/∂P` [m³/Pa]); the cross partials vanish (an engaged unit's volume depends
    /// on the strain only, a lag unit's on the pressure only). An engaged unit's `n V''(ε)` is
    /// the sleeve's; a lag unit's `∂V_P/∂P` is a central difference of the crate's `V_P`
    /// (an exact one needs the third derivative of the bladder energy, which the crate does
    /// not give), so the Jacobian serves Newton's iteration to about 1e-6.
    fn second_partials(&self, eps: f64, p: f64, e: &BundleEval) -> Result<(f64, f64), EvalError> {
        let (mut v_ee, mut vp_p) = (0.0, 0.0);
        for (unit, ue) in self.bundle.units().iter().zip(&e.units) {
            match ue.regime {
                UnitRegime::Engaged => {
                    v_ee += f64::from(unit.muscle_count())
                        * unit.geometry().volume(eps)?.d2volume_dstrain2_m3;
                }
                UnitRegime::Lag => {
                    let h = 1e-4 * p;
                    let at = |q: f64| {
                        unit.evaluate(eps, q, LagModel::SlackBraid, None)
                            .map(|v| v.dvolume_dpressure_m3_per_pa)
                    };
                    vp_p += (at(p + h)? - at(p - h)?) / (2.0 * h);
                }
                UnitRegime::BelowThreshold => {}
            }
        }
        Ok((v_ee, vp_p))
    }
}

impl Subsystem for PvrBundle {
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
    fn initial_state(&self, x0: &mut [f64]) {
        x0[0] = 0.0;
    }
    fn eval_outputs(&self, _t: f64, x: &[f64], u: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        let e = self.point(x, u)?;
        y[0] = e.eval.force_n;
        y[1] = e.flow;
        y[2] = x[0];
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _t: f64,
        x: &[f64],
        u: &[f64],
        d: &mut [f64],
    ) -> Result<(), EvalError> {
        d[0] = self.point(x, u)?.rate;
        Ok(())
    }
    fn jacobian(
        &self,
        _t: f64,
        x: &[f64],
        u: &[f64],
        j: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        let e = self.point(x, u)?;
        let l0 = self.l0();
        let pressurised = x[0] > 0.0;
        let (v_ee, vp_p) = if pressurised {
            self.second_partials(u[1] / l0, x[0], &e.eval)?
        } else {
            (0.0, 0.0)
        };
        let (g, c) = (self.conductance, e.capacity);
        j.df_dx(0, 0, (-g - e.rate * vp_p) / c);
        j.df_du(0, 0, g / c);
        j.df_du(0, 1, -v_ee * u[2] / (l0 * l0 * c));
        j.df_du(0, 2, -e.eval.dvolume_dstrain_m3 / (l0 * c));
        j.dg_dx(
            0,
            0,
            if pressurised {
                e.eval.dforce_dpressure_m2
            } else {
                0.0
            },
        );
        j.dg_du(0, 1, e.eval.dforce_dstrain_n / l0);
        j.dg_dx(1, 0, -g);
        j.dg_du(1, 0, g);
        j.dg_dx(2, 0, 1.0);
        Ok(())
    }
}

impl EnergyAccounting for PvrBundle {
    /// The liquid's `C p_b²/2` (the bladders' strain energy is booked by the conversion
    /// channels, module docs).
    fn stored_energy_j(&self, x: &[f64]) -> f64 {
        0.5 * self.compliance * x[0] * x[0]
    }
    fn power_channels(&self) -> &'static [PowerChannel] {
        CHANNELS
    }
    /// Input `P Q` (plus the conversion gain), output `F ẋ`, dissipated the inlet throttling
    /// and the conversion loss (module docs).
    fn power_flows(
        &self,
        _t: f64,
        x: &[f64],
        u: &[f64],
        c: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        let e = self.point(x, u)?;
        let inlet = e.flow * (u[0] - x[0]);
        // Flow into the units, Q_b = V_eps xdot/l0 + V_P dp_b/dt, at their pressure.
        let units_flow = e.eval.dvolume_dstrain_m3 * u[2] / self.l0()
            + e.eval.dvolume_dpressure_m3_per_pa * e.rate;
        let conversion = x[0].max(0.0) * units_flow - e.eval.force_n * u[2];
        let (loss, gain) = (conversion.max(0.0), (-conversion).max(0.0));
        c.copy_from_slice(&[inlet, loss, gain]);
        Ok(PowerFlows {
            input_w: u[0] * e.flow + gain,
            output_w: e.eval.force_n * u[2],
            dissipated_w: inlet + loss,
        })
    }
}
