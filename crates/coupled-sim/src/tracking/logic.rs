//! The Chapter IV scenario's own components: the rest stop under the hanging load and the
//! recruitment ladder of the bundle (module docs of [`crate::tracking`], "Modes and events").
//! Public so that a system file (the `systems` crate) composes the very logic of the built-in
//! kind.

use hybrid_ode::{Crossing, EventAction};
use hydraulics::Accumulator;
use sim_core::EvalError;

use super::load::{STATE_LEVEL, STATE_POSITION, STATE_VELOCITY, TrackedLoad};
use crate::ExternalId;
use crate::scenario::{
    Component, Context, GuardId, InputId, Inputs, LocalEvent, ModeSlot, ResetContext,
    ScenarioBuilder, ScenarioError,
};

/// Where the load's logic finds the accumulator and the load's states.
#[derive(Debug, Clone)]
pub struct LoadState {
    pub(crate) load: TrackedLoad,
    pub(crate) accumulator: Accumulator,
    /// Global index of the accumulator's gas volume.
    pub(crate) gas_index: usize,
    /// Global index of the load's first state.
    pub(crate) load_index: usize,
}

impl LoadState {
    /// The load block.
    pub fn load(&self) -> &TrackedLoad {
        &self.load
    }

    /// The load block `load` whose first state is at global index `load_index`, fed by
    /// `accumulator` whose gas volume is at global index `gas_index`.
    pub fn new(
        load: TrackedLoad,
        accumulator: Accumulator,
        gas_index: usize,
        load_index: usize,
    ) -> LoadState {
        LoadState {
            load,
            accumulator,
            gas_index,
            load_index,
        }
    }

    fn pressure_pa(&self, x: &[f64]) -> Result<f64, EvalError> {
        self.accumulator.gauge_pressure_pa(x[self.gas_index])
    }

    fn of<'x>(&self, x: &'x [f64]) -> &'x [f64] {
        &x[self.load_index..self.load_index + super::load::N_STATES]
    }
}

/// The inelastic rest stop at `x = 0`: mode slot `resting` (1 on the stop), which drives the
/// load's `resting` input; guards `land` (moving and `x` reaches 0) and `liftoff` (resting and
/// the bundle pulls more than `m g`), both falling.
#[derive(Debug, Clone)]
pub struct RestStop {
    at: LoadState,
    slot: ModeSlot,
    land: GuardId,
    liftoff: GuardId,
    input: InputId,
}

impl RestStop {
    /// Adds the rest stop as component `name` (`rest_stop` in the built-in kind), driving the
    /// load's `resting` input `resting_input`, starting `resting` or not; returns its slot.
    ///
    /// # Errors
    /// A [`ScenarioError`] from the builder (a name taken, the input driven twice).
    pub fn add(
        builder: &mut ScenarioBuilder,
        name: &str,
        at: LoadState,
        resting_input: ExternalId,
        resting: bool,
    ) -> Result<ModeSlot, ScenarioError> {
        let mut d = builder.component(name)?;
        let slot = d.mode_slot("resting", i32::from(resting))?;
        let land = d.guard("land", Crossing::Falling)?;
        let liftoff = d.guard("liftoff", Crossing::Falling)?;
        let input = d.input(resting_input)?;
        d.finish(RestStop {
            at,
            slot,
            land,
            liftoff,
            input,
        });
        Ok(slot)
    }
}

impl Component for RestStop {
    fn inputs(&self, _t_s: f64, mode: &[i32], inputs: &mut Inputs<'_>) {
        inputs.set(self.input, f64::from(self.slot.get(mode)));
    }

    fn guards(&self, cx: &Context<'_>, g: &mut [f64]) -> Result<(), EvalError> {
        let s = self.at.of(cx.x);
        if self.slot.get(cx.mode) == 1 {
            let op = self
                .at
                .load
                .operate(cx.t_s, s, self.at.pressure_pa(cx.x)?, true)?;
            g[self.land.local()] = 1.0;
            g[self.liftoff.local()] = self.at.load.weight_n() - op.force_n;
        } else {
            g[self.land.local()] = s[STATE_POSITION];
            g[self.liftoff.local()] = 1.0;
        }
        Ok(())
    }

    fn reset(
        &self,
        event: LocalEvent,
        cx: &mut ResetContext<'_>,
    ) -> Result<EventAction, EvalError> {
        let li = self.at.load_index;
        if event == LocalEvent::Guard(self.land) {
            cx.x[li + STATE_POSITION] = 0.0;
            cx.x[li + STATE_VELOCITY] = 0.0;
            // Rest only if the bundle cannot hold the load there: a touch-down while the
            // controller already pulls harder than the weight (a rounding-level overshoot at
            // the bottom of the path) lifts off at once.
            let op =
                self.at
                    .load
                    .operate(cx.t_s, self.at.of(cx.x), self.at.pressure_pa(cx.x)?, true)?;
            let resting = op.force_n <= self.at.load.weight_n();
            self.slot.set(cx.mode, i32::from(resting));
        } else if event == LocalEvent::Guard(self.liftoff) {
            self.slot.set(cx.mode, 0);
        }
        Ok(EventAction::Continue)
    }
}

/// The recruitment ladder: guards `recruit` (`P_req,k > ρ_up P_acc`) and `release`
/// (`P̂_k−1 < ρ_down P_acc`), both falling; a recruited unit is filled from the accumulator by
/// the reset, a released one vented. (The required pressure does not depend on the rest stop:
/// resting only stops the flow.)
#[derive(Debug, Clone)]
pub struct RecruitmentLadder {
    at: LoadState,
    peak_pressure_pa: Vec<f64>,
    recruit: GuardId,
    release: GuardId,
}

impl RecruitmentLadder {
    /// Adds the ladder as component `name` (`recruitment` in the built-in kind);
    /// `peak_pressure_pa[k]` is the peak feedforward pressure of level `k` along the path
    /// ([`TrackedLoad::plan`]).
    ///
    /// # Errors
    /// A [`ScenarioError`] from the builder (a name taken).
    pub fn add(
        builder: &mut ScenarioBuilder,
        name: &str,
        at: LoadState,
        peak_pressure_pa: Vec<f64>,
    ) -> Result<(), ScenarioError> {
        let mut d = builder.component(name)?;
        let recruit = d.guard("recruit", Crossing::Falling)?;
        let release = d.guard("release", Crossing::Falling)?;
        d.finish(RecruitmentLadder {
            at,
            peak_pressure_pa,
            recruit,
            release,
        });
        Ok(())
    }

    /// Fluid drawn from the accumulator when the level changes from `old` to `new` at
    /// `position_m`: the volume of the units recruited in `new` but not in `old` \[m³\]
    /// (units released are vented to the tank).
    fn fill_volume_m3(&self, position_m: f64, old: f64, new: f64) -> Result<f64, EvalError> {
        let load = &self.at.load;
        let ladder = load.ladder();
        let (o, n) = (old as usize, new as usize);
        let recruited: Vec<bool> = (0..ladder[n].n_units())
            .map(|i| ladder[n].is_recruited(i) && !ladder[o].is_recruited(i))
            .collect();
        if recruited.iter().all(|r| !r) {
            return Ok(0.0);
        }
        let only_new = recruitment::RecruitmentState::new(recruited);
        let units = load.bundle().units();
        let eps = position_m / load.bundle().initial_length_m();
        let p_eng = units[0].engagement_pressure_pa(eps, recruitment::LagModel::SlackBraid)?;
        Ok(load
            .bundle()
            .evaluate_state(eps, &only_new, p_eng)?
            .volume_m3)
    }
}

impl Component for RecruitmentLadder {
    fn guards(&self, cx: &Context<'_>, g: &mut [f64]) -> Result<(), EvalError> {
        let load = &self.at.load;
        let p_acc = self.at.pressure_pa(cx.x)?;
        let s = self.at.of(cx.x);
        let op = load.operate(cx.t_s, s, p_acc, false)?;
        let c = &load.params().controller;
        let level = s[STATE_LEVEL].round();
        let top = (load.ladder().len() - 1) as f64;
        g[self.recruit.local()] = if level < top {
            c.recruit_up_fraction * p_acc - op.required_pressure_pa
        } else {
            1.0
        };
        g[self.release.local()] = match (level as usize).checked_sub(1) {
            Some(below) => self.peak_pressure_pa[below] - c.recruit_down_fraction * p_acc,
            None => 1.0,
        };
        Ok(())
    }

    fn reset(
        &self,
        event: LocalEvent,
        cx: &mut ResetContext<'_>,
    ) -> Result<EventAction, EvalError> {
        let LocalEvent::Guard(guard) = event else {
            return Ok(EventAction::Continue);
        };
        let li = self.at.load_index;
        let old = cx.x[li + STATE_LEVEL].round();
        let new = if guard == self.recruit {
            old + 1.0
        } else {
            old - 1.0
        };
        let fill = self.fill_volume_m3(cx.x[li + STATE_POSITION], old, new)?;
        cx.x[li + STATE_LEVEL] = new;
        cx.x[self.at.gas_index] += fill;
        Ok(EventAction::Continue)
    }
}
