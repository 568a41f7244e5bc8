//! The event-logic library: `[[component]]` types, wired by signal name. A component that
//! drives an input names it in `drives = "block.input"` (that input is then external to the
//! assembly, driven by the component alone); the blocks it reads are named in its `params`.
//!
//! | type | drives | params |
//! |---|---|---|
//! | `accumulator_limits` | – | `accumulator` (block): stop the run when it runs empty or full |
//! | `pressure_switch` | the motor voltage | `accumulator` (block), `switch` (`low_gauge_pressure_pa`, `high_gauge_pressure_pa`), `on_value` \[V\] |
//! | `constant` | any input | `value` |
//! | `schedule` | any input | `initial`, `edges = [[t_s, value], ...]` (times increasing) |
//! | `rest_stop` | a `tracked_load`'s `resting` | `load` (block), `accumulator` (block): the inelastic end stop at `x = 0`, landing and lift-off |
//! | `recruitment` | – | `load` (block), `accumulator` (block): the AVR recruitment ladder, planned by inverse dynamics, with hysteresis |
//! | `end_stop` | a `hanging_mass`'s or `revolute_joint`'s `held` | `block`, `bound` (`lower` / `upper`), `position`, `restitution`, `rest_velocity`: a position or angle bound (module `end_stop`: hybrid-ode's contact rule) |
//!
//! They are [`coupled_sim::components`] (`AccumulatorLimits`, `PressureSwitchControl`,
//! `Schedule`) and the Ch. IV components of [`coupled_sim::tracking`] (`RestStop`,
//! `RecruitmentLadder`), so a system file runs the very logic of the built-in kinds.

use coupled_sim::components::{AccumulatorLimits, PressureSwitchControl, Schedule};
use coupled_sim::robot::{Gait, GaitIndices, GaitParams};
use coupled_sim::scenario::{ModeSlot, ScenarioBuilder};
use coupled_sim::tracking::{LoadState, RecruitmentLadder, RestStop, TrackedLoad};
use coupled_sim::{BlockId, ExternalId};
use hydraulics::{Accumulator, PressureSwitch, PressureSwitchParams};
use serde::Deserialize;
use serde::de::DeserializeOwned;
use serde_json::Value;
use sim_core::Signal;

use crate::definition::ComponentDef;
use crate::error::SystemError;
use crate::registry::ParamDoc;

/// What a component may look up while it is added.
pub(crate) struct BlockInfo<'a> {
    /// Its type name.
    pub(crate) kind: &'a str,
    /// Its parameters.
    pub(crate) params: &'a Value,
    /// Global index of its first state.
    pub(crate) state_offset: usize,
    /// Its initial state (after the file's overrides).
    pub(crate) initial: &'a [f64],
    /// Its id in the assembly.
    pub(crate) id: BlockId,
    /// Its outputs.
    pub(crate) outputs: &'static [Signal],
}

/// Output `k` of a block at the start of the run (`t = 0`, initial state, the inputs of a
/// first composition of the scenario).
pub(crate) type Probe<'a> = &'a dyn Fn(BlockId, usize) -> Option<f64>;

/// The context of one component being added.
pub(crate) struct AddContext<'a, 'b> {
    pub(crate) builder: &'b mut ScenarioBuilder,
    pub(crate) def: &'a ComponentDef,
    pub(crate) index: usize,
    /// The external input `drives` names, resolved.
    pub(crate) driven: Option<ExternalId>,
    pub(crate) blocks: &'b dyn Fn(&str) -> Option<BlockInfo<'a>>,
    /// Block outputs at the start, on the second composition only (`None` on the first).
    pub(crate) probe: Option<Probe<'b>>,
}

impl<'a> AddContext<'a, '_> {
    /// Output `k` of `block` at the start of the run, if known ([`Probe`]).
    pub(crate) fn probe(&self, block: BlockId, k: usize) -> Option<f64> {
        self.probe.and_then(|p| p(block, k))
    }

    pub(crate) fn error(&self, message: impl Into<String>) -> SystemError {
        SystemError::ComponentParams {
            index: self.index,
            name: self.def.name.clone(),
            kind: self.def.kind.clone(),
            message: message.into(),
        }
    }

    pub(crate) fn params<T: DeserializeOwned>(&self) -> Result<T, SystemError> {
        serde_json::from_value(self.def.params.clone()).map_err(|e| self.error(e.to_string()))
    }

    pub(crate) fn driven(&self) -> Result<ExternalId, SystemError> {
        self.driven
            .ok_or_else(|| self.error("needs `drives = \"block.input\"`, the input it drives"))
    }

    /// The accumulator block named `name`, its state index and initial gas volume.
    fn accumulator(&self, name: &str) -> Result<(Accumulator, usize, f64), SystemError> {
        let info = self.block("accumulator", name, "accumulator")?;
        let acc = crate::library::supply::accumulator(info.params)
            .map_err(|e| self.error(e.to_string()))?;
        Ok((acc, info.state_offset, info.initial[0]))
    }

    /// The block named `name` in field `field`, which must be of type `kind`.
    fn block(&self, field: &str, name: &str, kind: &str) -> Result<BlockInfo<'a>, SystemError> {
        let info = (self.blocks)(name)
            .ok_or_else(|| self.error(format!("field `{field}` = `{name}` names no block")))?;
        if info.kind != kind {
            let article = if kind.starts_with(['a', 'e', 'i', 'o', 'u']) {
                "an"
            } else {
                "a"
            };
            return Err(self.error(format!(
                "field `{field}` = `{name}` is a `{}` block, expected {article} `{kind}`",
                info.kind
            )));
        }
        Ok(info)
    }

    /// The `tracked_load` block named `name`, its first state's index and initial state.
    fn tracked_load(&self, name: &str) -> Result<(TrackedLoad, usize, Vec<f64>), SystemError> {
        let info = self.block("load", name, "tracked_load")?;
        let load = crate::library::tracking::tracked_load(info.params)
            .map_err(|e| self.error(e.to_string()))?;
        Ok((load, info.state_offset, info.initial.to_vec()))
    }

    /// The load and accumulator named in `p`, as the Ch. IV components see them, with the
    /// load's initial state and the accumulator's initial pressure.
    fn load_state(&self, p: &LoadLogicParams) -> Result<(LoadState, Vec<f64>, f64), SystemError> {
        let (load, load_index, x0) = self.tracked_load(&p.load)?;
        let (acc, gas_index, gas0) = self.accumulator(&p.accumulator)?;
        let p0 = acc
            .gauge_pressure_pa(gas0)
            .map_err(|e| self.error(e.to_string()))?;
        Ok((LoadState::new(load, acc, gas_index, load_index), x0, p0))
    }

    pub(crate) fn scenario<T>(
        &self,
        r: Result<T, coupled_sim::scenario::ScenarioError>,
    ) -> Result<T, SystemError> {
        r.map_err(|e| self.error(e.to_string()))
    }
}

/// A component type of the library.
pub struct ComponentType {
    /// Type name in system files.
    pub name: &'static str,
    /// One line.
    pub about: &'static str,
    /// Whether it drives an input (`drives` required) or must not.
    pub drives: bool,
    /// Its parameters.
    pub params: &'static [ParamDoc],
    /// Adds it; returns the accumulator-limits slot if it is one (the run's outcome reads it).
    pub(crate) add: fn(&mut AddContext<'_, '_>) -> Result<Option<ModeSlot>, SystemError>,
}

/// Every component type.
pub const COMPONENT_TYPES: &[ComponentType] = &[
    ComponentType {
        name: "accumulator_limits",
        about: "stop the run when an accumulator runs empty of liquid or full (coupled_sim::components::AccumulatorLimits)",
        drives: false,
        params: &[ParamDoc::new(
            "accumulator",
            "-",
            "an accumulator block",
            "the accumulator watched",
        )],
        add: add_limits,
    },
    ComponentType {
        name: "pressure_switch",
        about: "intermittent pumping: on_value below p_low, 0 above p_high, hysteresis (coupled_sim::components::PressureSwitchControl)",
        drives: true,
        params: &[
            ParamDoc::new(
                "accumulator",
                "-",
                "an accumulator block",
                "whose pressure switches",
            ),
            ParamDoc::new(
                "switch",
                "-",
                "table",
                "low_gauge_pressure_pa < high_gauge_pressure_pa [Pa]",
            ),
            ParamDoc::new(
                "on_value",
                "unit of the input",
                "(0, inf)",
                "the voltage while on",
            ),
        ],
        add: add_switch,
    },
    ComponentType {
        name: "constant",
        about: "a constant input (coupled_sim::components::Schedule without edges)",
        drives: true,
        params: &[ParamDoc::new(
            "value",
            "unit of the input",
            "finite",
            "the value",
        )],
        add: add_constant,
    },
    ComponentType {
        name: "schedule",
        about: "a piecewise-constant input, its edges time events (a valve schedule, a demand profile)",
        drives: true,
        params: &[
            ParamDoc::new(
                "initial",
                "unit of the input",
                "finite, default 0",
                "value before the first edge",
            ),
            ParamDoc::new(
                "edges",
                "[s, unit]",
                "times >= 0 strictly increasing, finite values",
                "[[t_s, value], ...]",
            ),
        ],
        add: add_schedule,
    },
    ComponentType {
        name: "rest_stop",
        about: "the tracked load's inelastic end stop at x = 0: lands (velocity to 0) and rests until the bundle pulls more than m g (coupled_sim::tracking::RestStop)",
        drives: true,
        params: LOAD_LOGIC_PARAMS,
        add: add_rest_stop,
    },
    ComponentType {
        name: "recruitment",
        about: "the tracked load's AVR recruitment ladder: recruit when P_req > rho_up P_acc (the new units filled from the accumulator), release when the level below peaks under rho_down P_acc (coupled_sim::tracking::RecruitmentLadder)",
        drives: false,
        params: LOAD_LOGIC_PARAMS,
        add: add_recruitment,
    },
    ComponentType {
        name: "end_stop",
        about: "a position or angle bound of a hanging_mass or revolute_joint: contact puts the load on the stop and sends it back at e |v|, or holds it (its `held` input) until the net force pulls it away; the kinetic energy removed is the block's event loss",
        drives: true,
        params: crate::end_stop::PARAMS,
        add: crate::end_stop::add,
    },
    ComponentType {
        name: "gait",
        about: "the climbing robot's gait: stick-slip of the active legs, the stops, and the rule that ends a step when the leg has settled and the accumulator refilled (coupled_sim::robot::Gait)",
        drives: true,
        params: &[
            ParamDoc::new(
                "climber",
                "-",
                "a climber block",
                "the legs and body it moves; drives its `slip`",
            ),
            ParamDoc::new(
                "meter",
                "-",
                "a climb_meter block",
                "where it books vent and impact losses and runs its quiet clock",
            ),
            ParamDoc::new(
                "accumulator",
                "-",
                "an accumulator block",
                "whose pressure the refill rule reads",
            ),
            ParamDoc::new(
                "line",
                "-",
                "a supply_line block",
                "whose inlet pressure the muscles see",
            ),
            ParamDoc::new(
                "gait",
                "-",
                "table",
                "coupled_sim::robot::GaitParams: steps, rest_speed_m_per_s, dwell_s, refill_pressure_ratio, max_duration_s, stick_band",
            ),
            ParamDoc::new(
                "operating_pressure_pa",
                "Pa",
                "1 Pa to 100 MPa",
                "P_op: a step ends once the accumulator is back at refill_pressure_ratio P_op",
            ),
        ],
        add: add_gait,
    },
];

const LOAD_LOGIC_PARAMS: &[ParamDoc] = &[
    ParamDoc::new("load", "-", "a tracked_load block", "the load"),
    ParamDoc::new(
        "accumulator",
        "-",
        "an accumulator block",
        "the accumulator that feeds it",
    ),
];

/// The component type named `name`.
pub(crate) fn find(name: &str) -> Option<&'static ComponentType> {
    COMPONENT_TYPES.iter().find(|t| t.name == name)
}

/// The names of every component type, comma-separated.
pub(crate) fn known_names() -> String {
    COMPONENT_TYPES
        .iter()
        .map(|t| t.name)
        .collect::<Vec<_>>()
        .join(", ")
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LimitsParams {
    accumulator: String,
}

fn add_limits(cx: &mut AddContext<'_, '_>) -> Result<Option<ModeSlot>, SystemError> {
    let p: LimitsParams = cx.params()?;
    let (acc, gas_index, _) = cx.accumulator(&p.accumulator)?;
    let name = cx.def.name.clone();
    let slot = AccumulatorLimits::add(cx.builder, &name, acc, gas_index);
    cx.scenario(slot).map(Some)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SwitchParams {
    accumulator: String,
    switch: PressureSwitchParams,
    on_value: f64,
}

fn add_switch(cx: &mut AddContext<'_, '_>) -> Result<Option<ModeSlot>, SystemError> {
    let p: SwitchParams = cx.params()?;
    let input = cx.driven()?;
    let (acc, gas_index, gas0) = cx.accumulator(&p.accumulator)?;
    sim_core::validate::positive("on_value", p.on_value).map_err(|e| cx.error(e.to_string()))?;
    let switch = PressureSwitch::new(p.switch).map_err(|e| cx.error(e.to_string()))?;
    let p0 = acc
        .gauge_pressure_pa(gas0)
        .map_err(|e| cx.error(e.to_string()))?;
    let name = cx.def.name.clone();
    let added = PressureSwitchControl::add(
        cx.builder, &name, switch, acc, gas_index, input, p.on_value, p0,
    );
    cx.scenario(added).map(|_| None)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ConstantParams {
    value: f64,
}

fn add_constant(cx: &mut AddContext<'_, '_>) -> Result<Option<ModeSlot>, SystemError> {
    let p: ConstantParams = cx.params()?;
    let input = cx.driven()?;
    sim_core::validate::finite("value", p.value).map_err(|e| cx.error(e.to_string()))?;
    let name = cx.def.name.clone();
    let added = Schedule::constant(cx.builder, &name, input, p.value);
    cx.scenario(added).map(|_| None)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ScheduleParams {
    #[serde(default)]
    initial: f64,
    edges: Vec<(f64, f64)>,
}

fn add_schedule(cx: &mut AddContext<'_, '_>) -> Result<Option<ModeSlot>, SystemError> {
    let p: ScheduleParams = cx.params()?;
    let input = cx.driven()?;
    sim_core::validate::finite("initial", p.initial).map_err(|e| cx.error(e.to_string()))?;
    let mut previous = -1.0;
    for (k, &(t, v)) in p.edges.iter().enumerate() {
        if !(t.is_finite() && t >= 0.0 && t > previous && v.is_finite()) {
            return Err(cx.error(format!(
                "edge {k} = [{t}, {v}]: times are >= 0, finite and strictly increasing, values finite"
            )));
        }
        previous = t;
    }
    let name = cx.def.name.clone();
    let added = Schedule::add(cx.builder, &name, input, p.initial, p.edges);
    cx.scenario(added).map(|_| None)
}

/// Parameters of the Ch. IV components: the load and the accumulator that feeds it.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LoadLogicParams {
    load: String,
    accumulator: String,
}

fn add_rest_stop(cx: &mut AddContext<'_, '_>) -> Result<Option<ModeSlot>, SystemError> {
    let p: LoadLogicParams = cx.params()?;
    let input = cx.driven()?;
    let resting = format!("{}.resting", p.load);
    if cx.def.drives.as_deref() != Some(resting.as_str()) {
        return Err(cx.error(format!(
            "drives the load's rest input: `drives = \"{resting}\"`"
        )));
    }
    let (at, x0, p0) = cx.load_state(&p)?;
    // On the stop at the start unless the bundle already lifts the load there.
    let resting = at
        .load()
        .rests(0.0, &x0, p0)
        .map_err(|e| cx.error(e.to_string()))?;
    let name = cx.def.name.clone();
    let added = RestStop::add(cx.builder, &name, at, input, resting);
    cx.scenario(added).map(|_| None)
}

fn add_recruitment(cx: &mut AddContext<'_, '_>) -> Result<Option<ModeSlot>, SystemError> {
    let p: LoadLogicParams = cx.params()?;
    let (at, _, p0) = cx.load_state(&p)?;
    let plan = at.load().plan(p0).map_err(|e| cx.error(e.to_string()))?;
    let name = cx.def.name.clone();
    let added = RecruitmentLadder::add(cx.builder, &name, at, plan.peak_pressure_pa);
    cx.scenario(added).map(|_| None)
}

/// Parameters of the climbing robot's gait.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GaitComponentParams {
    climber: String,
    meter: String,
    accumulator: String,
    line: String,
    gait: GaitParams,
    operating_pressure_pa: f64,
}

fn add_gait(cx: &mut AddContext<'_, '_>) -> Result<Option<ModeSlot>, SystemError> {
    let p: GaitComponentParams = cx.params()?;
    let slip = cx.driven()?;
    let expected = format!("{}.slip", p.climber);
    if cx.def.drives.as_deref() != Some(expected.as_str()) {
        return Err(cx.error(format!(
            "drives the climber's stick-slip input: `drives = \"{expected}\"`"
        )));
    }
    let climber_block = cx.block("climber", &p.climber, "climber")?;
    let climber = crate::library::climbing::climber(climber_block.params)
        .map_err(|e| cx.error(e.to_string()))?;
    let meter = cx.block("meter", &p.meter, "climb_meter")?.state_offset;
    let line = cx.block("line", &p.line, "supply_line")?.id;
    let (acc, gas, _) = cx.accumulator(&p.accumulator)?;
    p.gait.validate().map_err(|e| cx.error(e.to_string()))?;
    let operating = sim_core::validate::within(
        "operating_pressure_pa",
        p.operating_pressure_pa,
        sim_core::limits::PRESSURE_PA,
    )
    .map_err(|e| cx.error(e.to_string()))?;
    let at = GaitIndices {
        theta: climber_block.state_offset,
        velocity: climber_block.state_offset + 1,
        base: climber_block.state_offset + 2,
        clock: meter + coupled_sim::robot::meter::CLOCK,
        gas,
        vent_loss: meter + coupled_sim::robot::meter::VENT_LOSS,
        impact_loss: meter + coupled_sim::robot::meter::IMPACT_LOSS,
        demand: line,
    };
    let name = cx.def.name.clone();
    let added = Gait::add(cx.builder, &name, climber, acc, p.gait, operating, at, slip);
    cx.scenario(added).map(|_| None)
}
