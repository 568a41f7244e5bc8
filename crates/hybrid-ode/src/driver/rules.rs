//! The event rules: the direction filter and the reset of a guard crossing, the re-detection
//! rule, and the application of an event (rewind, mode change, order-1 restart, Zeno guard).

use super::shared::{Pending, first_non_finite};
use super::{Driver, RunState, Stepper};
use crate::error::IntegrationError;
use crate::system::{EventAction, EventKind};
use crate::trajectory::EventRecord;

impl Driver<'_, '_> {
    /// Applies an accepted event at `t_s` with pre-event state `x_before`, reset result
    /// `x_after` / `new_mode`: moves the backend there, restarts it, records, checks Zeno.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn apply_event(
        &self,
        solver: &mut impl Stepper,
        run: &mut RunState,
        event: EventKind,
        t_s: f64,
        x_before: Vec<f64>,
        x_after: Vec<f64>,
        new_mode: Vec<i32>,
    ) -> Result<(), IntegrationError> {
        if let Some((component, value)) = first_non_finite(&x_after) {
            return Err(IntegrationError::NonFiniteState {
                t_s,
                component,
                value,
            });
        }
        if solver.t() != t_s {
            self.backend(solver.rewind(t_s))?;
        }
        let old_mode = self.shared.mode.replace(new_mode.clone());
        self.shared.generation.set(self.shared.generation.get() + 1);

        // dy must be recomputed in the new mode: BDF rebuilds its order-1 history from it.
        let mut dy = vec![0.0; self.shared.n_states];
        if !self.shared.eval_rhs(t_s, &x_after, &mut dy, true) {
            return Err(self
                .shared
                .take_pending()
                .map(Pending::into_error)
                .unwrap_or(IntegrationError::NonFiniteState {
                    t_s,
                    component: 0,
                    value: f64::NAN,
                }));
        }
        self.shared.note_accepted(&x_after);
        self.backend(solver.restart(t_s, &x_after, &dy, None))?;
        // The step estimate may have evaluated f once more; a failure there only means the
        // estimate is not used (the old step is kept), the step itself will evaluate f again.
        let _ = self.shared.take_pending();

        if let Some((n_events, window_s)) = self.zeno(run, event, t_s) {
            return Err(IntegrationError::Zeno {
                t_s,
                n_events,
                window_s,
                event,
                state: x_after,
            });
        }

        self.guards_at(t_s, &x_after, &mut run.g_before)?;
        self.set_zero_start(run, t_s, &x_after, &dy)?;
        run.restart_point = Some((t_s, x_after.clone(), dy));
        run.events.push(EventRecord {
            t_s,
            event,
            old_mode,
            new_mode,
            x_before,
            x_after,
        });
        Ok(())
    }

    /// The Zeno guard, told of an event at `t_s`: `Some((events, window))` if more than
    /// [`ZenoGuard::max_events`](crate::ZenoGuard) events fell within its window, or if this
    /// guard's event is one of a burst of more than `max_burst` of the same guard at a single
    /// instant (each within [`IntegratorConfig::redetection_window_s`](crate::IntegratorConfig)
    /// of the burst's first).
    fn zeno(&self, run: &mut RunState, event: EventKind, t_s: f64) -> Option<(usize, f64)> {
        let zeno = &self.config.zeno;
        run.recent_events.push_back(t_s);
        while run
            .recent_events
            .front()
            .is_some_and(|&t0| t_s - t0 > zeno.window_s)
        {
            run.recent_events.pop_front();
        }
        if run.recent_events.len() > zeno.max_events {
            return Some((run.recent_events.len(), zeno.window_s));
        }
        let window_s = self.config.redetection_window_s;
        let burst = match run.burst {
            Some((last, t_first, n)) if last == event && t_s - t_first <= window_s => {
                (last, t_first, n + 1)
            }
            _ => (event, t_s, 1),
        };
        run.burst = Some(burst);
        (matches!(event, EventKind::Guard(_)) && burst.2 > zeno.max_burst)
            .then_some((burst.2, window_s))
    }

    /// Handles a crossing of guard `guard_idx` at `t_root` whose guard value before the crossing
    /// was `g_before`: the direction filter, the reset, the re-detection rule, then the event.
    /// Returns `None` when the crossing is ignored (filtered or a dropped re-detection).
    pub(super) fn guard_crossing(
        &self,
        solver: &mut impl Stepper,
        run: &mut RunState,
        guard_idx: usize,
        t_root: f64,
        g_before: f64,
    ) -> Result<Option<EventAction>, IntegrationError> {
        let direction = {
            let mode = self.shared.mode.borrow();
            self.shared.system.guard_direction(guard_idx, &mode)
        };
        let is_crossing = self.shared.n_guards > 0 && g_before != 0.0;
        if !(is_crossing && direction.accepts(g_before)) {
            run.n_crossings_filtered += 1;
            return Ok(None);
        }
        let event = EventKind::Guard(guard_idx);
        let x_root = self.backend(solver.interpolate(t_root))?;
        let old_mode = self.shared.mode.borrow().clone();
        let mut x_after = x_root.clone();
        let mut new_mode = old_mode.clone();
        let action = self
            .shared
            .system
            .reset(event, t_root, &mut x_after, &mut new_mode)
            .map_err(|source| IntegrationError::Reset {
                t_s: t_root,
                event,
                state: x_root.clone(),
                source,
            })?;
        if is_redundant_redetection(
            run.events.last(),
            event,
            t_root,
            self.config.redetection_window_s,
            (&old_mode, &new_mode),
            (&x_root, &x_after),
        ) {
            run.n_redetections_dropped += 1;
            return Ok(None);
        }
        self.emit_samples(solver, run, t_root, true)?;
        self.apply_event(solver, run, event, t_root, x_root, x_after, new_mode)?;
        Ok(Some(action))
    }
}

/// The re-detection rule: a detection of the same guard as the previous event, within
/// `window_s` of it, whose reset changes neither the mode nor the state, is dropped.
pub(crate) fn is_redundant_redetection(
    last: Option<&EventRecord>,
    event: EventKind,
    t_s: f64,
    window_s: f64,
    (old_mode, new_mode): (&[i32], &[i32]),
    (x_root, x_after): (&[f64], &[f64]),
) -> bool {
    last.is_some_and(|last| last.event == event && (t_s - last.t_s).abs() <= window_s)
        && old_mode == new_mode
        && x_root == x_after
}
