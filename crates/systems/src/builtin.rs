//! The built-in kinds as system definitions: the supply, the Ch. IV tracking actuator and the
//! climbing robot, each written as the blocks, wires and components its own model assembles,
//! in the same order (state vector, sums into one input, guards). A run of the definition is a
//! run of the kind (tests: trajectories to 1e-9 relative), so whatever takes a system file
//! takes a built-in scenario too: `famsim system` writes it out for editing, `famsim fmu` builds
//! an FMU of it.
//!
//! Derived values are resolved here as the kind resolves them: the robot's supply couplings
//! ([`RobotParams::resolve`]), the accumulator pressure at the charge point, and for continuous
//! pumping the motor's steady start against the ideal pump torque `D p / 2 pi` at that pressure
//! (the tracking kind's start).

use coupled_sim::robot::RobotParams;
use coupled_sim::supply::{PumpOperation, SupplyScenarioParams};
use coupled_sim::tracking::TrackingParams;
use hydraulics::{Accumulator, SupplyParams};
use serde::Serialize;
use serde_json::{Value, json};
use sim_core::ParamError;

use crate::definition::{BlockDef, ComponentDef, SystemDefinition, WireDef};

/// A definition being written, block by block.
#[derive(Default)]
struct Draft {
    def: SystemDefinition,
}

impl Draft {
    fn block(&mut self, name: &str, kind: &str, params: Value) {
        self.def.blocks.push(BlockDef {
            name: name.to_owned(),
            kind: kind.to_owned(),
            params,
            initial: Default::default(),
        });
    }

    fn wire(&mut self, from: &str, to: &str) {
        self.def.wires.push(WireDef {
            from: from.to_owned(),
            to: to.to_owned(),
        });
    }

    /// Records `signals`, `main` plotted first.
    fn outputs(&mut self, signals: &[&str], main: &[&str]) {
        let owned = |list: &[&str]| list.iter().map(|s| (*s).to_owned()).collect();
        self.def.outputs.signals = Some(owned(signals));
        self.def.outputs.main = Some(owned(main));
    }

    fn component(&mut self, name: &str, kind: &str, drives: Option<&str>, params: Value) {
        self.def.components.push(ComponentDef {
            name: name.to_owned(),
            kind: kind.to_owned(),
            drives: drives.map(str::to_owned),
            params,
        });
    }
}

/// `value` as a JSON tree (the parameter types serialise as their files spell them).
fn tree(value: &impl Serialize) -> Result<Value, ParamError> {
    serde_json::to_value(value).map_err(|e| ParamError::Parse {
        message: e.to_string(),
    })
}

/// The consumer at the end of the supply: a block fed from the accumulator.
struct Consumer<'c> {
    name: &'c str,
    kind: &'c str,
    params: Value,
    /// Its input that reads the accumulator pressure.
    pressure_input: &'c str,
    /// Its output: the flow it draws.
    draw_output: &'c str,
    /// Whether it is the supply line, which also reads the pump flow.
    line: bool,
}

/// The supply's blocks and wires as `coupled_sim::supply::SupplyBlocks::add_with` adds them:
/// motor, pump (and compensator), accumulator, relief, junction, consumer.
fn supply_blocks(
    d: &mut Draft,
    motor: Value,
    supply: &SupplyParams,
    compensator: Option<Value>,
    accumulator: Value,
    consumer: Consumer<'_>,
) -> Result<(), ParamError> {
    d.block("motor", "dc_motor", motor);
    let pump = tree(&supply.pump)?;
    let variable = compensator.is_some();
    match compensator {
        None => d.block("pump", "fixed_pump", pump),
        Some(c) => {
            d.block("pump", "variable_pump", pump);
            d.block("compensator", "pressure_compensator", c);
        }
    }
    d.block("accumulator", "accumulator", accumulator);
    d.block(
        "relief",
        "relief_valve",
        json!({"fluid": tree(&supply.fluid)?, "relief": tree(&supply.relief)?}),
    );
    d.block("junction", "flow_junction", json!({}));
    d.block(consumer.name, consumer.kind, consumer.params);
    let c = consumer.name;
    d.wire("motor.shaft_speed", "pump.shaft_speed");
    d.wire("pump.shaft_torque", "motor.load_torque");
    d.wire("accumulator.gauge_pressure", "pump.pressure_rise");
    d.wire("accumulator.gauge_pressure", "relief.inlet_gauge_pressure");
    d.wire(
        "accumulator.gauge_pressure",
        &format!("{c}.{}", consumer.pressure_input),
    );
    d.wire("pump.flow", "junction.inflow");
    if consumer.line {
        d.wire("pump.flow", &format!("{c}.pump_flow"));
    }
    d.wire("relief.relief_flow", "junction.outflow");
    d.wire(&format!("{c}.{}", consumer.draw_output), "junction.outflow");
    d.wire("junction.net_inflow", "accumulator.net_inflow");
    if variable {
        d.wire("accumulator.gauge_pressure", "compensator.gauge_pressure");
        d.wire(
            "compensator.displacement_fraction",
            "pump.displacement_fraction",
        );
    }
    Ok(())
}

/// The supply with a fixed pump and the supply line, `demand`, as the consumer (the supply kind
/// and the robot).
fn line_fed_supply(
    d: &mut Draft,
    motor: Value,
    supply: &SupplyParams,
    accumulator: Value,
) -> Result<(), ParamError> {
    let line = Consumer {
        name: "demand",
        kind: "supply_line",
        params: json!({"fluid": tree(&supply.fluid)?, "line": tree(&supply.line)?}),
        pressure_input: "accumulator_gauge_pressure",
        draw_output: "flow",
        line: true,
    };
    supply_blocks(d, motor, supply, None, accumulator, line)
}

/// The supply's own logic as `coupled_sim::supply::SupplyLogic` adds it: the accumulator
/// limits, then the motor voltage through the pressure switch (intermittent) or constant.
fn supply_logic(
    d: &mut Draft,
    supply: &SupplyParams,
    operation: PumpOperation,
    voltage_v: f64,
) -> Result<(), ParamError> {
    d.component(
        "accumulator_limits",
        "accumulator_limits",
        None,
        json!({"accumulator": "accumulator"}),
    );
    match operation {
        PumpOperation::Intermittent => d.component(
            "pressure_switch",
            "pressure_switch",
            Some("motor.voltage"),
            json!({
                "accumulator": "accumulator",
                "switch": tree(&supply.pressure_switch)?,
                "on_value": voltage_v,
            }),
        ),
        PumpOperation::Continuous | PumpOperation::VariableDisplacement => d.component(
            "voltage",
            "constant",
            Some("motor.voltage"),
            json!({"value": voltage_v}),
        ),
    }
    Ok(())
}

/// The `supply` kind ([`coupled_sim::supply::SupplyModel`]): the six supply blocks, the
/// supply logic and the demand schedule.
///
/// # Errors
/// [`ParamError::Parse`] if a parameter does not serialise (a bug).
pub fn supply(p: &SupplyScenarioParams) -> Result<SystemDefinition, ParamError> {
    let mut d = Draft::default();
    let mut accumulator = json!({"accumulator": tree(&p.supply.accumulator)?});
    if let Some(initial) = p.initial_gauge_pressure_pa {
        accumulator["initial_gauge_pressure_pa"] = json!(initial);
    }
    line_fed_supply(&mut d, tree(&p.motor)?, &p.supply, accumulator)?;
    supply_logic(&mut d, &p.supply, p.operation, p.voltage_v)?;
    d.component(
        "demand",
        "schedule",
        Some("demand.demand_flow"),
        json!({"initial": 0.0, "edges": p.demand.edges()}),
    );
    // The kind's columns, in its order, and its main traces.
    d.outputs(
        &[
            "motor.voltage",
            "motor.armature_current",
            "motor.shaft_speed",
            "accumulator.gauge_pressure",
            "accumulator.gas_volume",
            "pump.flow",
            "relief.relief_flow",
            "demand.demand_flow",
            "demand.inlet_gauge_pressure",
        ],
        &[
            "motor.armature_current",
            "motor.shaft_speed",
            "accumulator.gauge_pressure",
            "demand.demand_flow",
        ],
    );
    Ok(d.def)
}

/// The `tracking` kind ([`coupled_sim::tracking::TrackingModel`]): the supply blocks feeding
/// the `tracked_load` directly, the supply logic, the rest stop and the recruitment ladder.
/// The load's starting level is planned at the charge pressure, and with continuous pumping
/// (fixed or variable displacement) the motor starts at its steady state against the ideal
/// torque of the full displacement at that pressure, as the kind starts.
///
/// # Errors
/// [`ParamError`] if the accumulator cannot be built (its charge pressure is needed), or
/// [`ParamError::Inconsistent`] naming `compensator` for variable displacement without one.
pub fn tracking(p: &TrackingParams) -> Result<SystemDefinition, ParamError> {
    let acc = Accumulator::new(p.supply.accumulator.clone())?;
    let p_source = acc
        .gauge_pressure_pa(p.supply.accumulator.precharge_gas_volume_m3)
        .map_err(|e| ParamError::Inconsistent {
            name: "supply.accumulator",
            value: p.supply.accumulator.precharge_gas_volume_m3,
            reason: e.to_string(),
        })?;
    let compensator = match (p.operation, &p.compensator) {
        (PumpOperation::VariableDisplacement, Some(c)) => Some(tree(c)?),
        (PumpOperation::VariableDisplacement, None) => {
            return Err(ParamError::Inconsistent {
                name: "compensator",
                value: 0.0,
                reason: "operation \"variable_displacement\" needs a pressure compensator".into(),
            });
        }
        _ => None,
    };
    let motor = match p.operation {
        PumpOperation::Intermittent => tree(&p.motor)?,
        PumpOperation::Continuous | PumpOperation::VariableDisplacement => json!({
            "motor": tree(&p.motor)?,
            "initial_steady_state": {
                "voltage_v": p.voltage_v,
                "load_torque_n_m": hydraulics::ideal_pump_torque_n_m(
                    p.supply.pump.displacement_m3_per_rev,
                    p_source,
                ),
            },
        }),
    };
    let load = Consumer {
        name: "load",
        kind: "tracked_load",
        params: json!({
            "bundle": tree(&p.actuator)?,
            "actuator": "avr",
            "load": tree(&p.load)?,
            "planning_gauge_pressure_pa": p_source,
        }),
        pressure_input: "supply_gauge_pressure",
        draw_output: "draw",
        line: false,
    };
    let mut d = Draft::default();
    let accumulator = json!({"accumulator": tree(&p.supply.accumulator)?});
    supply_blocks(&mut d, motor, &p.supply, compensator, accumulator, load)?;
    supply_logic(&mut d, &p.supply, p.operation, p.voltage_v)?;
    let logic = json!({"load": "load", "accumulator": "accumulator"});
    d.component(
        "rest_stop",
        "rest_stop",
        Some("load.resting"),
        logic.clone(),
    );
    d.component("recruitment", "recruitment", None, logic);
    // The kind's columns that are signals of the blocks, in its order (the reference path
    // and the muscle pressure are the tracked load's internals), and its main traces.
    d.outputs(
        &[
            "load.position",
            "accumulator.gauge_pressure",
            "load.recruitment_level",
            "motor.voltage",
            "motor.armature_current",
            "motor.shaft_speed",
            "pump.flow",
            "relief.relief_flow",
            "load.draw",
            "load.velocity",
        ],
        &[
            "load.position",
            "load.recruitment_level",
            "motor.armature_current",
            "accumulator.gauge_pressure",
        ],
    );
    Ok(d.def)
}

/// The `climbing_robot` kind ([`coupled_sim::robot::RobotModel`]): its derived couplings
/// resolved ([`RobotParams::resolve`]), the supply blocks with the supply line, the `climber`
/// drawing through the line and the `climb_meter`; the gait, the constant voltage and the
/// accumulator limits.
///
/// # Errors
/// As [`RobotParams::resolve`].
pub fn climbing_robot(p: &RobotParams) -> Result<SystemDefinition, ParamError> {
    let p = p.resolve()?;
    let mut d = Draft::default();
    let accumulator = json!({"accumulator": tree(&p.supply.accumulator)?});
    line_fed_supply(&mut d, tree(&p.motor)?, &p.supply, accumulator)?;
    d.block(
        "climber",
        "climber",
        json!({"fam": tree(&p.fam)?, "leg": tree(&p.leg)?, "body": tree(&p.setup.body)?}),
    );
    d.block("climb_meter", "climb_meter", json!({}));
    d.wire("climber.muscle_flow", "demand.demand_flow");
    d.wire(
        "demand.inlet_gauge_pressure",
        "climber.inlet_gauge_pressure",
    );
    d.component(
        "gait",
        "gait",
        Some("climber.slip"),
        json!({
            "climber": "climber",
            "meter": "climb_meter",
            "accumulator": "accumulator",
            "line": "demand",
            "gait": tree(&p.setup.gait)?,
            "operating_pressure_pa": p.operating_pressure_pa(),
        }),
    );
    d.component(
        "voltage",
        "constant",
        Some("motor.voltage"),
        json!({"value": p.setup.voltage_v}),
    );
    d.component(
        "accumulator_limits",
        "accumulator_limits",
        None,
        json!({"accumulator": "accumulator"}),
    );
    // The line feeds the climber, inside the system: nothing is delivered out of it (the
    // lift stays as the body's potential energy, in the climber's stored energy).
    d.def.ledger.delivered = Some(Vec::new());
    // The kind's columns that are signals of the blocks, in its order (the body height is
    // the climber's base height plus the leg's rise, not a port), and its main traces.
    d.outputs(
        &[
            "climber.body_velocity",
            "climber.crank_angle",
            "motor.armature_current",
            "motor.shaft_speed",
            "accumulator.gas_volume",
            "climber.step_base_height",
            "motor.voltage",
            "accumulator.gauge_pressure",
            "demand.inlet_gauge_pressure",
            "climber.muscle_flow",
        ],
        &[
            "climber.crank_angle",
            "motor.armature_current",
            "accumulator.gas_volume",
            "climber.body_velocity",
        ],
    );
    Ok(d.def)
}
