//! Root finding the backends cannot do: crossings of guards that start a step at exactly zero,
//! and crossings later in a step than a filtered root, located by bisection on the step's dense
//! output.

use super::{Driver, RunState, Stepper};
use crate::error::IntegrationError;

impl Driver<'_, '_> {
    /// Guard `guard_idx` at time `t_s` on the dense output of the last step.
    fn guard_on_step(
        &self,
        solver: &impl Stepper,
        guard_idx: usize,
        t_s: f64,
        g: &mut [f64],
    ) -> Result<f64, IntegrationError> {
        let x = self.backend(solver.interpolate(t_s))?;
        self.guards_at(t_s, &x, g)?;
        Ok(g[guard_idx])
    }

    /// Bisects guard `guard_idx` on the dense output of the last step over `(lo, hi)`, where it
    /// has the sign of `sign` at `lo` and not at `hi`, down to a few ulps of time; returns the
    /// upper end of the final bracket (the first time known to be past the crossing).
    fn bisect(
        &self,
        solver: &impl Stepper,
        guard_idx: usize,
        (mut lo, mut hi): (f64, f64),
        sign: f64,
        g: &mut [f64],
    ) -> Result<f64, IntegrationError> {
        for _ in 0..200 {
            let tol = 4.0 * f64::EPSILON * lo.abs().max(hi.abs()).max(1.0);
            if hi - lo <= tol {
                break;
            }
            let mid = 0.5 * (lo + hi);
            if self.guard_on_step(solver, guard_idx, mid, g)? * sign > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok(hi)
    }

    /// A backend sees no crossing of a guard that starts a step at exactly zero (diffsol's
    /// `g0 g1 < 0` fails), so a guard reset to zero and crossed back within the first step (a ball whose
    /// next flight is shorter than the step) would be missed. For such guards `run.zero_start`
    /// holds the sign they leave zero with; if the guard has the opposite sign at `t_limit`,
    /// locate the crossing on the dense output by bisection. Returns the earliest one.
    pub(super) fn missed_zero_start_crossing(
        &self,
        solver: &impl Stepper,
        run: &RunState,
        t_limit: f64,
    ) -> Result<Option<(usize, f64)>, IntegrationError> {
        if run.zero_start.iter().all(|&leave| leave == 0.0) {
            return Ok(None);
        }
        let mut g = vec![0.0; run.zero_start.len()];
        let g_limit = {
            let x = self.backend(solver.interpolate(t_limit))?;
            self.guards_at(t_limit, &x, &mut g)?;
            g.clone()
        };
        let mut earliest: Option<(usize, f64)> = None;
        for (guard_idx, &leave) in run.zero_start.iter().enumerate() {
            if leave == 0.0 || leave * g_limit[guard_idx] >= 0.0 {
                continue;
            }
            let hi = self.bisect(
                solver,
                guard_idx,
                (run.t_step_start, t_limit),
                leave,
                &mut g,
            )?;
            if earliest.is_none_or(|(_, t)| hi < t) {
                earliest = Some((guard_idx, hi));
            }
        }
        Ok(earliest)
    }

    /// After the crossing of guard `skip` at `t_root` was filtered out: the earliest crossing,
    /// in `(t_root, t_end]` of the current step, of any other guard that changed sign over the
    /// step and whose direction accepts it, located by bisection on the dense output.
    /// Returns `(guard, time, guard value before the step)`.
    pub(super) fn later_crossing_in_step(
        &self,
        solver: &impl Stepper,
        run: &RunState,
        skip: usize,
        t_root: f64,
        g_end: &[f64],
    ) -> Result<Option<(usize, f64, f64)>, IntegrationError> {
        let t_end = solver.t();
        let mut g = vec![0.0; g_end.len()];
        let mut earliest: Option<(usize, f64, f64)> = None;
        for (guard_idx, (&before, &after)) in run.g_before.iter().zip(g_end).enumerate() {
            let accepts = {
                let mode = self.shared.mode.borrow();
                self.shared
                    .system
                    .guard_direction(guard_idx, &mode)
                    .accepts(before)
            };
            if guard_idx == skip || before == 0.0 || before * after >= 0.0 || !accepts {
                continue;
            }
            let hi = self.bisect(solver, guard_idx, (t_root, t_end), before, &mut g)?;
            if earliest.is_none_or(|(_, t, _)| hi < t) {
                earliest = Some((guard_idx, hi, before));
            }
        }
        Ok(earliest)
    }

    /// Records, for every guard that is exactly zero at `t_s`, the sign it leaves zero with:
    /// `g(t + δ, x + δ ẋ)` with `g(t, x) = 0`, so the first-order change along the flow.
    pub(super) fn set_zero_start(
        &self,
        run: &mut RunState,
        t_s: f64,
        x: &[f64],
        dxdt: &[f64],
    ) -> Result<(), IntegrationError> {
        run.zero_start.fill(0.0);
        run.t_step_start = t_s;
        if self.shared.n_guards == 0 || run.g_before.iter().all(|&g| g != 0.0) {
            return Ok(());
        }
        let delta = f64::EPSILON.sqrt() * t_s.abs().max(1.0);
        let x_ahead: Vec<f64> = x.iter().zip(dxdt).map(|(xi, fi)| xi + delta * fi).collect();
        let mut g_ahead = vec![0.0; run.g_before.len()];
        self.guards_at(t_s + delta, &x_ahead, &mut g_ahead)?;
        for ((leave, &g0), &ga) in run.zero_start.iter_mut().zip(&run.g_before).zip(&g_ahead) {
            if g0 == 0.0 {
                *leave = ga;
            }
        }
        Ok(())
    }
}
