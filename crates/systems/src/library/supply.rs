//! The supply's blocks as library types: thin wrappers of the domain crates' blocks
//! (dc-motor, hydraulics), built from the same parameter objects as the built-in kinds, so a
//! system file that includes `data/params/table3_supply.json#pump` builds the very pump the
//! `supply` kind builds.

use dc_motor::{DcMotor, DcMotorParams};
use hydraulics::{
    Accumulator, AccumulatorParams, FlowJunction, Fluid, FluidParams, MuscleDemand, Orifice,
    OrificeParams, PressureCompensator, PressureCompensatorParams, Pump, PumpParams, ReliefValve,
    ReliefValveParams, SupplyLine, SupplyLineParams, VariablePump,
};
use serde::Deserialize;
use serde_json::Value;
use sim_core::ParamError;

use crate::registry::{BlockType, Built, ParamDoc, Role, parse};

const MOTOR_EXAMPLE: &str = r#"{"armature_resistance_ohm": 0.45, "armature_inductance_h": 0.000112, "torque_constant_n_m_per_a": 0.0171, "back_emf_constant_v_s_per_rad": 0.0171, "rotor_inertia_kg_m2": 9.45e-7, "viscous_friction_n_m_s_per_rad": 1.23e-6, "coulomb_friction_torque_n_m": 0.0063606, "friction_regularisation_speed_rad_per_s": 1.0}"#;

/// Brushed DC motor (eqs. 20–21).
pub(crate) const DC_MOTOR: BlockType = BlockType {
    name: "dc_motor",
    about: "brushed DC motor, electrical input from a voltage source (dc_motor::DcMotor)",
    equation: "L dI/dt = V - R I - k_b w; J dw/dt = k_t I - B w - tau_c tanh(w/w_s) - tau_load (eqs. 20-21, k_t = k_b)",
    params: &[
        ParamDoc::new("armature_resistance_ohm", "ohm", "(0, inf)", "R"),
        ParamDoc::new("armature_inductance_h", "H", "(0, inf)", "L"),
        ParamDoc::new(
            "torque_constant_n_m_per_a",
            "N*m/A",
            "(0, inf), = k_b",
            "k_t",
        ),
        ParamDoc::new(
            "back_emf_constant_v_s_per_rad",
            "V*s/rad",
            "(0, inf)",
            "k_b",
        ),
        ParamDoc::new("rotor_inertia_kg_m2", "kg*m^2", "(0, inf)", "J"),
        ParamDoc::new(
            "viscous_friction_n_m_s_per_rad",
            "N*m*s/rad",
            "[0, inf)",
            "B",
        ),
        ParamDoc::new("coulomb_friction_torque_n_m", "N*m", "[0, inf)", "tau_c"),
        ParamDoc::new(
            "friction_regularisation_speed_rad_per_s",
            "rad/s",
            "(0, inf)",
            "w_s of the tanh sign",
        ),
        ParamDoc::new(
            "initial_steady_state",
            "-",
            "table: voltage_v 0.1 to 1000 V, load_torque_n_m 0 to 1e4 N*m, below stall",
            "optional, with the parameters above then in a table `motor`: start at the steady state at this voltage against this load torque (else at rest)",
        ),
    ],
    example: MOTOR_EXAMPLE,
    operating_point: &[8.0, 2.5e-3],
    defaults: &[],
    role: Role::Source,
    gains: &[],
    build: build_motor,
};

/// The optional steady start of a motor: at the steady state it reaches at `voltage_v`
/// against `load_torque_n_m` (the built-in kinds' start of continuous pumping, against the
/// ideal pump torque `D p / 2 pi` at the charge pressure).
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct SteadyStart {
    voltage_v: f64,
    load_torque_n_m: f64,
}

/// A motor's `params` with a steady start: `{ motor = DcMotorParams, initial_steady_state }`
/// (without one, `params` is the `DcMotorParams` themselves, the parameter file's).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct MotorWithStart {
    motor: DcMotorParams,
    initial_steady_state: SteadyStart,
}

fn build_motor(params: &Value) -> Result<Built, ParamError> {
    let (motor, steady) = if params.get("motor").is_some() {
        let p: MotorWithStart = parse(params)?;
        (p.motor, Some(p.initial_steady_state))
    } else {
        (parse::<DcMotorParams>(params)?, None)
    };
    let motor = DcMotor::new(motor)?;
    let initial = match steady {
        None => None,
        Some(s) => {
            let v = sim_core::validate::within(
                "initial_steady_state.voltage_v",
                s.voltage_v,
                sim_core::limits::VOLTAGE_V,
            )?;
            let tau = sim_core::validate::within(
                "initial_steady_state.load_torque_n_m",
                s.load_torque_n_m,
                sim_core::limits::TORQUE_N_M,
            )?;
            let op = motor
                .steady_state(v, tau)
                .map_err(|e| ParamError::Inconsistent {
                    name: "initial_steady_state.load_torque_n_m",
                    value: tau,
                    reason: e.to_string(),
                })?;
            Some(vec![op.armature_current_a, op.shaft_speed_rad_per_s])
        }
    };
    Ok(Built {
        block: Box::new(motor),
        initial,
        // Current ~1 A, shaft speed ~500 rad/s (the supply kind's scales).
        scales: vec![1.0, 500.0],
    })
}

const PUMP_EXAMPLE: &str = r#"{"displacement_m3_per_rev": 2.3e-8}"#;
const PUMP_PARAMS: &[ParamDoc] = &[
    ParamDoc::new("displacement_m3_per_rev", "m^3/rev", "(0, inf)", "D"),
    ParamDoc::new("volumetric_efficiency", "-", "(0, 1], default 1", "eta_v"),
    ParamDoc::new("mechanical_efficiency", "-", "(0, 1], default 1", "eta_m"),
    ParamDoc::new(
        "efficiency_regularisation_speed_rad_per_s",
        "rad/s",
        "(0, inf), default 1",
        "four-quadrant smoothing",
    ),
    ParamDoc::new(
        "efficiency_regularisation_pressure_pa",
        "Pa",
        "(0, inf), default 1e3",
        "four-quadrant smoothing",
    ),
];

/// Fixed-displacement pump (eq. 22).
pub(crate) const FIXED_PUMP: BlockType = BlockType {
    name: "fixed_pump",
    about: "fixed-displacement pump (hydraulics::Pump)",
    equation: "Q = eta_v D w / 2 pi; tau = dp D / (2 pi eta_m) (eq. 22; ideal by default)",
    params: PUMP_PARAMS,
    example: PUMP_EXAMPLE,
    operating_point: &[450.0, 6.9e5],
    defaults: &[],
    role: Role::Internal,
    gains: &[],
    build: |p| Ok(Built::plain(Pump::new(parse::<PumpParams>(p)?)?)),
};

/// Variable-displacement pump.
pub(crate) const VARIABLE_PUMP: BlockType = BlockType {
    name: "variable_pump",
    about: "variable-displacement pump, displacement fraction commanded (hydraulics::VariablePump)",
    equation: "Q = phi eta_v D w / 2 pi; tau = phi dp D / (2 pi eta_m), phi in [0, 1] (eq. 22 scaled)",
    params: PUMP_PARAMS,
    example: PUMP_EXAMPLE,
    operating_point: &[450.0, 6.9e5, 0.6],
    defaults: &[("displacement_fraction", 1.0)],
    role: Role::Internal,
    gains: &[],
    build: |p| Ok(Built::plain(VariablePump::new(parse::<PumpParams>(p)?)?)),
};

/// Pressure compensator.
pub(crate) const PRESSURE_COMPENSATOR: BlockType = BlockType {
    name: "pressure_compensator",
    about: "pressure-compensator command of a variable pump (hydraulics::PressureCompensator)",
    equation: "phi = clamp((p_zero - p) / (p_zero - p_full), phi_min, 1)",
    params: &[
        ParamDoc::new(
            "full_displacement_gauge_pressure_pa",
            "Pa",
            "finite",
            "p_full",
        ),
        ParamDoc::new(
            "zero_displacement_gauge_pressure_pa",
            "Pa",
            "(p_full, inf)",
            "p_zero",
        ),
        ParamDoc::new("min_fraction", "-", "[0, 1)", "phi_min"),
    ],
    example: r#"{"full_displacement_gauge_pressure_pa": 6.5e5, "zero_displacement_gauge_pressure_pa": 7.0e5, "min_fraction": 0.0}"#,
    operating_point: &[6.7e5],
    defaults: &[],
    role: Role::Internal,
    gains: &[],
    build: |p| {
        Ok(Built::plain(PressureCompensator::new(parse::<
            PressureCompensatorParams,
        >(p)?)?))
    },
};

/// Parameters of the accumulator type: the accumulator and its initial pressure.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct AccumulatorBlockParams {
    accumulator: AccumulatorParams,
    /// Initial gauge pressure \[Pa\]; default the charge point.
    #[serde(default)]
    initial_gauge_pressure_pa: Option<f64>,
}

/// Gas-charged accumulator (eq. 17).
pub(crate) const ACCUMULATOR: BlockType = BlockType {
    name: "accumulator",
    about: "gas-charged accumulator, isothermal or polytropic (hydraulics::Accumulator)",
    equation: "(p + p_atm) V_g^n = (p_i + p_atm) V_gi^n; dV_g/dt = -net_inflow (eq. 17)",
    params: &[
        ParamDoc::new(
            "accumulator",
            "-",
            "table",
            "hydraulics::AccumulatorParams (total_volume_m3, precharge_gas_volume_m3, precharge_gauge_pressure_pa, min_gas_volume_m3, polytropic_exponent [1, 1.7], atmospheric_pressure_pa)",
        ),
        ParamDoc::new(
            "initial_gauge_pressure_pa",
            "Pa",
            "between the empty and full pressures, default the charge point",
            "p at t = 0",
        ),
    ],
    example: r#"{"accumulator": {"total_volume_m3": 5e-5, "precharge_gas_volume_m3": 2.5e-5, "precharge_gauge_pressure_pa": 689000.0, "min_gas_volume_m3": 2.5e-6}}"#,
    operating_point: &[1.0e-6],
    defaults: &[],
    role: Role::Internal,
    gains: &[],
    build: build_accumulator,
};

/// The accumulator of an `accumulator` block's `params` (for the components that read it).
///
/// # Errors
/// As the block's constructor.
pub(crate) fn accumulator(params: &Value) -> Result<Accumulator, ParamError> {
    Accumulator::new(parse::<AccumulatorBlockParams>(params)?.accumulator)
}

fn build_accumulator(params: &Value) -> Result<Built, ParamError> {
    let p: AccumulatorBlockParams = parse(params)?;
    let acc = Accumulator::new(p.accumulator)?;
    let gas = match p.initial_gauge_pressure_pa {
        None => acc.params().precharge_gas_volume_m3,
        Some(initial) => {
            let eval = |e: sim_core::EvalError| ParamError::Inconsistent {
                name: "initial_gauge_pressure_pa",
                value: initial,
                reason: e.to_string(),
            };
            let lo = acc
                .gauge_pressure_pa(acc.params().total_volume_m3)
                .map_err(eval)?;
            let hi = acc
                .gauge_pressure_pa(acc.params().min_gas_volume_m3)
                .map_err(eval)?;
            sim_core::validate::in_open("initial_gauge_pressure_pa", initial, lo, hi)?;
            acc.gas_volume_at_m3(initial).map_err(eval)?
        }
    };
    let scale = acc.params().precharge_gas_volume_m3;
    Ok(Built {
        block: Box::new(acc),
        initial: Some(vec![gas]),
        scales: vec![scale],
    })
}

/// Relief valve parameters with the fluid its constructor needs.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ReliefBlockParams {
    fluid: FluidParams,
    relief: ReliefValveParams,
}

/// Relief valve.
pub(crate) const RELIEF_VALVE: BlockType = BlockType {
    name: "relief_valve",
    about: "pressure relief valve to the tank, continuous characteristic (hydraulics::ReliefValve)",
    equation: "Q_r = C_d A(p) sqrt(2 p / rho), A linear from 0 at p_set to A_max at p_set + dp_reg; loss p Q_r",
    params: &[
        ParamDoc::new("fluid.density_kg_per_m3", "kg/m^3", "(0, inf)", "rho"),
        ParamDoc::new(
            "relief",
            "-",
            "table",
            "hydraulics::ReliefValveParams (set_gauge_pressure_pa, regulation_range_pa, max_area_m2, leakage_area_m2, discharge_coefficient, transition_pressure_pa)",
        ),
    ],
    example: r#"{"fluid": {"density_kg_per_m3": 998.0}, "relief": {"set_gauge_pressure_pa": 689000.0, "regulation_range_pa": 6890.0, "max_area_m2": 1e-7, "leakage_area_m2": 0.0, "discharge_coefficient": 0.7, "transition_pressure_pa": 1000.0}}"#,
    operating_point: &[6.92e5],
    defaults: &[],
    role: Role::Internal,
    gains: &[],
    build: |p| {
        let p: ReliefBlockParams = parse(p)?;
        let fluid = Fluid::new(p.fluid)?;
        Ok(Built::plain(ReliefValve::new(p.relief, &fluid)?))
    },
};

/// Flow junction.
pub(crate) const FLOW_JUNCTION: BlockType = BlockType {
    name: "flow_junction",
    about: "flow node: net inflow = inflow - outflow (hydraulics::FlowJunction); wires carry no sign",
    equation: "net_inflow = inflow - outflow (several wires into one input are summed)",
    params: &[],
    example: "{}",
    operating_point: &[2.0e-6, 1.5e-6],
    defaults: &[("outflow", 0.0)],
    role: Role::Internal,
    gains: &[],
    build: |_| Ok(Built::plain(FlowJunction)),
};

/// Supply line parameters with the fluid its constructor needs.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct LineBlockParams {
    fluid: FluidParams,
    line: SupplyLineParams,
}

/// Supply line with a prescribed muscle demand.
pub(crate) const SUPPLY_LINE: BlockType = BlockType {
    name: "supply_line",
    about: "a prescribed muscle flow drawn through the supply line (hydraulics::MuscleDemand); delivered work leaves the system",
    equation: "P_app = P_acc + rho/2 [((Q_p - Q_m)/A_acc)^2 - (Q_m/A_in)^2] - rho g h_l, h_l = k_fl v^2 / 2g (eqs. 18-19)",
    params: &[
        ParamDoc::new("fluid.density_kg_per_m3", "kg/m^3", "(0, inf)", "rho"),
        ParamDoc::new(
            "line",
            "-",
            "table",
            "hydraulics::SupplyLineParams (accumulator_area_m2, inlet_area_m2, loss_coefficient)",
        ),
    ],
    example: r#"{"fluid": {"density_kg_per_m3": 998.0}, "line": {"accumulator_area_m2": 0.00049, "inlet_area_m2": 3.2674e-5, "loss_coefficient": 10.0}}"#,
    operating_point: &[6.8e5, 1.6e-6, 4.0e-6],
    defaults: &[],
    role: Role::Sink,
    gains: &[],
    build: |p| {
        let p: LineBlockParams = parse(p)?;
        let fluid = Fluid::new(p.fluid)?;
        Ok(Built::plain(MuscleDemand::new(SupplyLine::new(
            p.line, &fluid,
        )?)))
    },
};

/// Orifice parameters with the fluid its constructor needs.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct OrificeBlockParams {
    pub(crate) fluid: FluidParams,
    pub(crate) orifice: OrificeParams,
}

/// Orifice.
pub(crate) const ORIFICE: BlockType = BlockType {
    name: "orifice",
    about: "throttle with a commanded opening on a pressure drop (hydraulics::Orifice)",
    equation: "Q = C_d u A_max sqrt_reg(2 dp / rho); loss Q dp",
    params: &[
        ParamDoc::new("fluid.density_kg_per_m3", "kg/m^3", "(0, inf)", "rho"),
        ParamDoc::new(
            "orifice",
            "-",
            "table",
            "hydraulics::OrificeParams (discharge_coefficient (0, 1], max_area_m2 (0, inf), transition_pressure_pa (0, inf))",
        ),
    ],
    example: r#"{"fluid": {"density_kg_per_m3": 998.0}, "orifice": {"discharge_coefficient": 0.7, "max_area_m2": 1e-6, "transition_pressure_pa": 1000.0}}"#,
    operating_point: &[2.0e5, 0.5],
    defaults: &[("opening", 1.0)],
    role: Role::Internal,
    gains: &[],
    build: |p| Ok(Built::plain(build_orifice(p)?)),
};

/// The orifice of `params` ([`OrificeBlockParams`]), shared with the two-port valve.
pub(crate) fn build_orifice(params: &Value) -> Result<Orifice, ParamError> {
    let p: OrificeBlockParams = parse(params)?;
    let fluid = Fluid::new(p.fluid)?;
    Orifice::new(p.orifice, &fluid)
}
