//! Sampling and the result: the samples at the requested times (the state itself at the
//! current time, the step's dense output elsewhere) and the [`Trajectory`] at the end.

use super::{Driver, RunState, Stepper};
use crate::error::IntegrationError;
use crate::trajectory::{Sample, Stats, Trajectory};

impl Driver<'_, '_> {
    /// Emits the samples with output time `<= t_limit` (strictly `<` if `!inclusive`).
    pub(super) fn emit_samples(
        &self,
        solver: &impl Stepper,
        run: &mut RunState,
        t_limit: f64,
        inclusive: bool,
    ) -> Result<(), IntegrationError> {
        while let Some(&t) = self.output_times_s.get(run.next_output) {
            if t > t_limit || (!inclusive && t == t_limit) {
                break;
            }
            // At the current time the state itself, exactly; elsewhere the dense output.
            let x = if t == solver.t() {
                solver.y()
            } else {
                self.backend(solver.interpolate(t))?
            };
            run.samples.push(Sample {
                t_s: t,
                x,
                mode: self.shared.mode.borrow().clone(),
            });
            run.next_output += 1;
        }
        Ok(())
    }

    pub(super) fn finish(
        &self,
        solver: &impl Stepper,
        mut run: RunState,
        stopped: bool,
    ) -> Trajectory {
        let backend = solver.stats();
        let stats = Stats {
            n_steps: backend.n_steps,
            n_rejected_steps: backend.n_rejected_steps,
            n_newton_iters: backend.n_newton_iters,
            n_newton_failures: backend.n_newton_failures,
            n_jacobian_evals: self.shared.n_jacobian_evals.get(),
            n_lu_factorizations: backend.n_lu_factorizations,
            n_rhs_evals: self.shared.n_rhs_evals.get(),
            n_events: run.events.len(),
            n_time_events: run.n_time_events,
            n_crossings_filtered: run.n_crossings_filtered,
            n_redetections_dropped: run.n_redetections_dropped,
        };
        Trajectory {
            samples: std::mem::take(&mut run.samples),
            events: std::mem::take(&mut run.events),
            final_t_s: solver.t(),
            final_x: solver.y(),
            final_mode: self.shared.mode.borrow().clone(),
            stopped_by_event: stopped,
            stats,
        }
    }
}
