//! The step loop: the backend's stop time (the next time event or the end), one step at a
//! time, and what follows each step (a missed zero-start crossing, samples, a time event, a
//! root).

use std::collections::VecDeque;

use super::locate::ZeroStart;
use super::shared::{Pending, first_non_finite};
use super::{Driver, RunState, StepEnd, Stepper};
use crate::error::IntegrationError;
use crate::system::{EventAction, EventKind};
use crate::trajectory::{Sample, Trajectory};

impl Driver<'_, '_> {
    /// Sets the backend's stop time to the next time event or the end time, if it changed.
    fn schedule(
        &self,
        solver: &mut impl Stepper,
        run: &mut RunState,
    ) -> Result<(), IntegrationError> {
        let t_now = solver.t();
        let next = {
            let mode = self.shared.mode.borrow();
            self.shared.system.next_time_event(t_now, &mode)
        };
        let (stop, event) = match next {
            Some(event) if event.t_s < self.t_end_s => {
                if event.t_s.is_nan() || event.t_s <= t_now {
                    return Err(IntegrationError::TimeEventNotAhead {
                        t_s: t_now,
                        event_t_s: event.t_s,
                        id: event.id,
                    });
                }
                (event.t_s, Some(event.id))
            }
            _ => (self.t_end_s, None),
        };
        run.pending_time_event = event;
        if run.stop_set != Some(stop) {
            self.backend(solver.set_stop_time(stop))?;
            run.stop_set = Some(stop);
        }
        Ok(())
    }

    /// Redoes the first step after the last restart with at most `h_max_s`: it was too long
    /// for the dense output to show an armed guard's excursion ([`ZeroStart::Unresolved`]).
    /// The guards stay armed as they were.
    fn redo_first_step(
        &self,
        solver: &mut impl Stepper,
        run: &RunState,
        h_max_s: f64,
    ) -> Result<(), IntegrationError> {
        let Some((t_s, x, dy)) = run.restart_point.as_ref() else {
            return Ok(());
        };
        self.backend(solver.rewind(*t_s))?;
        self.shared.note_accepted(x);
        self.backend(solver.restart(*t_s, x, dy, Some(h_max_s)))?;
        let _ = self.shared.take_pending();
        Ok(())
    }

    /// Runs the event layer on `solver` from the start to the end time or a stopping event.
    pub(crate) fn drive(&self, solver: &mut impl Stepper) -> Result<Trajectory, IntegrationError> {
        // Building the solver may have evaluated f at t0; a failure there is already an error.
        if let Some(pending) = self.shared.take_pending() {
            return Err(pending.into_error());
        }
        let n_roots = self.shared.n_guards.max(1);
        let mut run = RunState {
            samples: Vec::with_capacity(self.output_times_s.len()),
            events: Vec::new(),
            next_output: 0,
            g_before: vec![0.0; n_roots],
            zero_start: vec![0.0; n_roots],
            zero_band: vec![0.0; n_roots],
            restart_point: None,
            t_step_start: solver.t(),
            burst: None,
            recent_events: VecDeque::new(),
            stop_set: None,
            pending_time_event: None,
            n_time_events: 0,
            n_crossings_filtered: 0,
            n_redetections_dropped: 0,
        };
        let t0 = solver.t();
        let x0 = solver.y();
        let dy0 = solver.initial_derivative();
        if let Some(pending) = self.shared.take_pending() {
            return Err(pending.into_error());
        }
        self.guards_at(t0, &x0, &mut run.g_before)?;
        self.set_zero_start(&mut run, t0, &x0, &dy0)?;
        run.restart_point = Some((t0, x0.clone(), dy0));
        // Samples at t0 are the initial state.
        while self.output_times_s.get(run.next_output) == Some(&t0) {
            run.samples.push(Sample {
                t_s: t0,
                x: x0.clone(),
                mode: self.shared.mode.borrow().clone(),
            });
            run.next_output += 1;
        }
        let mut g_end = vec![0.0; n_roots];

        loop {
            self.schedule(solver, &mut run)?;
            let reason = solver.step();
            let pending = self.shared.take_pending();
            let reason = match reason {
                Ok(reason) => {
                    if let Some(pending) = pending.filter(Pending::is_fatal) {
                        return Err(pending.into_error());
                    }
                    reason
                }
                Err(error) => {
                    if let Some(pending) = pending {
                        return Err(pending.into_error());
                    }
                    return Err(error);
                }
            };
            let t_new = solver.t();
            let x_new = solver.y();
            if let Some((component, value)) = first_non_finite(&x_new) {
                return Err(IntegrationError::NonFiniteState {
                    t_s: t_new,
                    component,
                    value,
                });
            }
            self.shared.note_accepted(&x_new);
            if reason == StepEnd::StopReached {
                // The backend has unset its stop time; `schedule` sets the next one.
                run.stop_set = None;
            }

            // First, a crossing the backend cannot see (a guard that started the step at zero),
            // before the backend's root, or over the whole step if that root is an armed
            // guard's own (its leaving zero, which the direction filter will ignore).
            let t_limit = match reason {
                StepEnd::Root { t_s: t_root, guard } if run.zero_start[guard] == 0.0 => t_root,
                _ => t_new,
            };
            match self.missed_zero_start_crossing(solver, &run, t_limit)? {
                ZeroStart::None => {}
                ZeroStart::Crossing { guard, t_s } => {
                    let g_before = run.zero_start[guard];
                    if let Some(action) =
                        self.guard_crossing(solver, &mut run, guard, t_s, g_before)?
                    {
                        if action == EventAction::Stop {
                            return Ok(self.finish(solver, run, true));
                        }
                        continue;
                    }
                }
                ZeroStart::Unresolved { h_max_s } => {
                    self.redo_first_step(solver, &run, h_max_s)?;
                    continue;
                }
            }

            match reason {
                StepEnd::Internal => {
                    self.emit_samples(solver, &mut run, t_new, true)?;
                    self.guards_at(t_new, &x_new, &mut run.g_before)?;
                    Self::carry_zero_start(&mut run, t_new);
                }
                StepEnd::StopReached => {
                    self.emit_samples(solver, &mut run, t_new, true)?;
                    match run.pending_time_event.take() {
                        None => return Ok(self.finish(solver, run, false)),
                        Some(id) => {
                            let event = EventKind::Time(id);
                            let mut x_after = x_new.clone();
                            let mut new_mode = self.shared.mode.borrow().clone();
                            let action = self
                                .shared
                                .system
                                .reset(event, t_new, &mut x_after, &mut new_mode)
                                .map_err(|source| IntegrationError::Reset {
                                    t_s: t_new,
                                    event,
                                    state: x_new.clone(),
                                    source,
                                })?;
                            run.n_time_events += 1;
                            self.apply_event(
                                solver, &mut run, event, t_new, x_new, x_after, new_mode,
                            )?;
                            if action == EventAction::Stop {
                                return Ok(self.finish(solver, run, true));
                            }
                        }
                    }
                }
                StepEnd::Root {
                    t_s: t_root,
                    guard: guard_idx,
                } => {
                    self.guards_at(t_new, &x_new, &mut g_end)?;
                    let g_before = run.g_before.get(guard_idx).copied().unwrap_or(0.0);
                    match self.guard_crossing(solver, &mut run, guard_idx, t_root, g_before)? {
                        Some(EventAction::Stop) => return Ok(self.finish(solver, run, true)),
                        Some(EventAction::Continue) => {}
                        None => {
                            // Ignored. A backend reports the earliest root of a step, so
                            // another guard may have crossed later in the same step: find the
                            // earliest such crossing whose direction counts, and apply it.
                            if let Some((other, t_other, g_other)) = self
                                .later_crossing_in_step(solver, &run, guard_idx, t_root, &g_end)?
                            {
                                match self
                                    .guard_crossing(solver, &mut run, other, t_other, g_other)?
                                {
                                    Some(EventAction::Stop) => {
                                        return Ok(self.finish(solver, run, true));
                                    }
                                    Some(EventAction::Continue) => continue,
                                    None => {}
                                }
                            }
                            // Otherwise carry on from the end of the step, which has now been
                            // searched: the backend looks for no further roots in it.
                            self.emit_samples(solver, &mut run, t_new, true)?;
                            solver.skip_rest_of_step();
                            run.g_before.copy_from_slice(&g_end);
                            Self::carry_zero_start(&mut run, t_new);
                        }
                    }
                }
            }
        }
    }
}
