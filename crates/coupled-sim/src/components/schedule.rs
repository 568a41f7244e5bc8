//! A piecewise-constant external input as a component: a constant voltage, a valve command
//! schedule or a muscle-flow demand, whose edges are time events so the integrator never steps
//! across a discontinuity.

use hybrid_ode::EventAction;
use sim_core::EvalError;

use crate::ExternalId;
use crate::scenario::{
    Component, InputId, Inputs, LocalEvent, ModeSlot, ResetContext, ScenarioBuilder, ScenarioError,
};

/// Drives one external input with `initial` until the first edge, then with each edge's value
/// from its time on. Mode slot `segment`: the number of edges passed. A schedule without edges
/// is a constant input.
#[derive(Debug, Clone)]
pub struct Schedule {
    initial: f64,
    edges: Vec<(f64, f64)>,
    slot: ModeSlot,
    input: InputId,
}

impl Schedule {
    /// Adds the schedule as component `name`, driving `input`; returns its mode slot.
    ///
    /// `edges` are `(time, value)` pairs in strictly increasing time, as the caller's parameters
    /// validated them (the supply's [`DemandProfile::validate`](crate::supply::DemandProfile));
    /// unsorted edges make segments that mean nothing, never a panic.
    ///
    /// # Errors
    /// [`ScenarioError`] from the builder.
    pub fn add(
        builder: &mut ScenarioBuilder,
        name: &str,
        input: ExternalId,
        initial: f64,
        edges: Vec<(f64, f64)>,
    ) -> Result<ModeSlot, ScenarioError> {
        let mut d = builder.component(name)?;
        let passed = edges.iter().filter(|e| e.0 <= 0.0).count();
        let slot = d.mode_slot("segment", i32::try_from(passed).unwrap_or(i32::MAX))?;
        let input = d.input(input)?;
        if !edges.is_empty() {
            d.time_events()?;
        }
        d.finish(Schedule {
            initial,
            edges,
            slot,
            input,
        });
        Ok(slot)
    }

    /// A constant input: [`Schedule::add`] without edges.
    ///
    /// # Errors
    /// As [`Schedule::add`].
    pub fn constant(
        builder: &mut ScenarioBuilder,
        name: &str,
        input: ExternalId,
        value: f64,
    ) -> Result<ModeSlot, ScenarioError> {
        Self::add(builder, name, input, value, Vec::new())
    }

    /// The value in the mode's segment.
    fn value(&self, mode: &[i32]) -> f64 {
        let passed = usize::try_from(self.slot.get(mode)).unwrap_or(0);
        passed
            .checked_sub(1)
            .and_then(|k| self.edges.get(k))
            .map_or(self.initial, |e| e.1)
    }
}

impl Component for Schedule {
    fn inputs(&self, _t_s: f64, mode: &[i32], inputs: &mut Inputs<'_>) {
        inputs.set(self.input, self.value(mode));
    }

    fn next_time_event(&self, t_s: f64, mode: &[i32]) -> Option<(f64, usize)> {
        let k = usize::try_from(self.slot.get(mode)).ok()?;
        let (t, _) = *self.edges.get(k)?;
        (t > t_s).then_some((t, k))
    }

    fn reset(
        &self,
        event: LocalEvent,
        cx: &mut ResetContext<'_>,
    ) -> Result<EventAction, EvalError> {
        if let LocalEvent::Time(k) = event {
            self.slot
                .set(cx.mode, i32::try_from(k + 1).unwrap_or(i32::MAX));
        }
        Ok(EventAction::Continue)
    }
}
