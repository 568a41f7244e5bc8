//! The accumulator limits as a component: guards on the gas volume that stop a run when the
//! accumulator runs empty of liquid or reaches its minimum gas volume.

use hybrid_ode::{Crossing, EventAction};
use hydraulics::{Accumulator, AccumulatorLimit};
use sim_core::EvalError;

use crate::scenario::{
    Component, Context, GuardId, LocalEvent, ModeSlot, ResetContext, ScenarioBuilder, ScenarioError,
};

/// Stops the run at an accumulator limit and records which one in its mode slot `limit` (an
/// [`AccumulatorLimit`] code).
///
/// Guards (falling crossings): `empty` $= V_{acc} - V_g$ and `full` $= V_g - V_{g,min}$
/// ([`Accumulator::empty_guard_m3`], [`Accumulator::full_guard_m3`]). Past a limit the
/// accumulator would refuse flow that the rest of the system still draws or pushes, and the
/// energy balance would no longer mean anything, so the run ends there with a closed ledger.
#[derive(Debug, Clone)]
pub struct AccumulatorLimits {
    accumulator: Accumulator,
    gas_index: usize,
    slot: ModeSlot,
    empty: GuardId,
    full: GuardId,
}

impl AccumulatorLimits {
    /// Adds the limits of `accumulator`, whose gas volume is state `gas_index` of the assembly,
    /// as component `name`; returns its mode slot.
    ///
    /// # Errors
    /// A [`ScenarioError`] from the builder (a duplicate component name).
    pub fn add(
        builder: &mut ScenarioBuilder,
        name: &str,
        accumulator: Accumulator,
        gas_index: usize,
    ) -> Result<ModeSlot, ScenarioError> {
        let mut d = builder.component(name)?;
        let slot = d.mode_slot("limit", AccumulatorLimit::Normal.code())?;
        let empty = d.guard("empty", Crossing::Falling)?;
        let full = d.guard("full", Crossing::Falling)?;
        d.finish(AccumulatorLimits {
            accumulator,
            gas_index,
            slot,
            empty,
            full,
        });
        Ok(slot)
    }

    /// The limit recorded in `mode` (the final mode of a run says why it stopped).
    pub fn limit(slot: ModeSlot, mode: &[i32]) -> AccumulatorLimit {
        AccumulatorLimit::from_code(slot.get(mode)).unwrap_or(AccumulatorLimit::Normal)
    }
}

impl Component for AccumulatorLimits {
    fn guards(&self, cx: &Context<'_>, g: &mut [f64]) -> Result<(), EvalError> {
        let v_g = cx.x[self.gas_index];
        g[self.empty.local()] = self.accumulator.empty_guard_m3(v_g);
        g[self.full.local()] = self.accumulator.full_guard_m3(v_g);
        Ok(())
    }

    fn reset(
        &self,
        event: LocalEvent,
        cx: &mut ResetContext<'_>,
    ) -> Result<EventAction, EvalError> {
        let limit = match event {
            LocalEvent::Guard(g) if g == self.empty => AccumulatorLimit::Empty,
            LocalEvent::Guard(g) if g == self.full => AccumulatorLimit::Full,
            _ => return Ok(EventAction::Continue),
        };
        self.slot.set(cx.mode, limit.code());
        Ok(EventAction::Stop)
    }
}
