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
    /// final bracket (its upper end is the first time known to be past the crossing).
    fn bisect(
        &self,
        solver: &impl Stepper,
        guard_idx: usize,
        (mut lo, mut hi): (f64, f64),
        sign: f64,
        g: &mut [f64],
    ) -> Result<(f64, f64), IntegrationError> {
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
        Ok((lo, hi))
    }

    /// A backend sees no crossing of a guard that starts a step at zero (diffsol's `g0 g1 < 0`
    /// fails, and a guard counted as zero is never a crossing for the direction filter), so a
    /// guard reset to zero and crossed back within the first step after the event (a ball whose
    /// next flight is shorter than the step) would be missed. For such armed guards
    /// `run.zero_start` holds the sign they leave zero with. If at `t_limit` the guard has the
    /// other sign, the crossing is located on the dense output by bisection. If the dense output
    /// never shows the guard on the side it left to (the root collapses onto the step start),
    /// the step did not resolve the excursion: that is not a crossing, and the step is to be
    /// redone shorter (down to the minimum step; below it the root is taken as found). Returns
    /// the earliest.
    pub(super) fn missed_zero_start_crossing(
        &self,
        solver: &impl Stepper,
        run: &RunState,
        t_limit: f64,
    ) -> Result<ZeroStart, IntegrationError> {
        if run.zero_start.iter().all(|&leave| leave == 0.0) {
            return Ok(ZeroStart::None);
        }
        let mut g = vec![0.0; run.zero_start.len()];
        let g_limit = {
            let x = self.backend(solver.interpolate(t_limit))?;
            self.guards_at(t_limit, &x, &mut g)?;
            g.clone()
        };
        let t_start = run.t_step_start;
        let mut earliest: Option<(usize, f64)> = None;
        for (guard_idx, &leave) in run.zero_start.iter().enumerate() {
            let g_end = g_limit[guard_idx];
            if leave == 0.0 || leave * g_end >= 0.0 {
                continue;
            }
            let (lo, hi) = self.bisect(solver, guard_idx, (t_start, t_limit), leave, &mut g)?;
            if lo == t_start && run.restart_point.is_some() {
                let h_max_s = (t_limit - t_start) / REDO_STEP_FACTOR;
                if h_max_s >= self.config.min_step_s {
                    return Ok(ZeroStart::Unresolved { h_max_s });
                }
            }
            let t_cross = hi;
            if earliest.is_none_or(|(_, t)| t_cross < t) {
                earliest = Some((guard_idx, t_cross));
            }
        }
        Ok(match earliest {
            Some((guard, t_s)) => ZeroStart::Crossing { guard, t_s },
            None => ZeroStart::None,
        })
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
            let (_, hi) = self.bisect(solver, guard_idx, (t_root, t_end), before, &mut g)?;
            if earliest.is_none_or(|(_, t, _)| hi < t) {
                earliest = Some((guard_idx, hi, before));
            }
        }
        Ok(earliest)
    }

    /// Arms, after an event at `(t_s, x)` with derivative `dxdt` and `run.g_before` holding the
    /// guards there, every guard within its band of zero ([`Driver::zero_band`], widened by what
    /// the guard moves within the time uncertainty of a located root): it counts as
    /// exactly zero (`g_before` is set to 0, so the direction filter never takes it for a
    /// crossing), and `run.zero_start` gets the sign it leaves zero with, the first-order change
    /// `g(t + δ, x + δ ẋ) − g(t, x)` along the flow. A guard that does not move is not armed.
    pub(super) fn set_zero_start(
        &self,
        run: &mut RunState,
        t_s: f64,
        x: &[f64],
        dxdt: &[f64],
    ) -> Result<(), IntegrationError> {
        run.zero_start.fill(0.0);
        run.t_step_start = t_s;
        if self.shared.n_guards == 0 {
            return Ok(());
        }
        self.zero_band(t_s, x, &run.g_before, &mut run.zero_band)?;
        let delta = f64::EPSILON.sqrt() * t_s.abs().max(1.0);
        let x_ahead: Vec<f64> = x.iter().zip(dxdt).map(|(xi, fi)| xi + delta * fi).collect();
        let mut g_ahead = vec![0.0; run.g_before.len()];
        self.guards_at(t_s + delta, &x_ahead, &mut g_ahead)?;
        for (((leave, g0), &ga), band) in run
            .zero_start
            .iter_mut()
            .zip(run.g_before.iter_mut())
            .zip(&g_ahead)
            .zip(run.zero_band.iter_mut())
        {
            // A located root is known in time to about 100 ε max(|t|, 1) (the backends' root
            // finders; the bisection does better), so the guard there only to its rate times
            // that: (ga − g0)/δ · 100 ε max(|t|, 1) = 100 √ε (ga − g0).
            *band += ROOT_TIME_ULPS * f64::EPSILON.sqrt() * (ga - *g0).abs();
            if g0.abs() <= *band && ga != *g0 {
                *leave = ga - *g0;
                *g0 = 0.0;
            }
        }
        Ok(())
    }

    /// At the end of the first step after an event (or any later one): the armed guards have
    /// been checked over it, so they are disarmed, and the next step starts here.
    pub(super) fn carry_zero_start(run: &mut RunState, t_s: f64) {
        run.t_step_start = t_s;
        run.restart_point = None;
        run.zero_start.fill(0.0);
    }

    /// The band within which each guard counts as zero at `(t_s, x)`, where the guards are `g`:
    /// [`HybridSystem::guard_tolerance`], or else the most the guard moves when every state
    /// moves by its absolute tolerance, `Σ_j |g(x + atol_j e_j) − g(x)|` (the quadratures, which
    /// no guard reads, skipped).
    fn zero_band(
        &self,
        t_s: f64,
        x: &[f64],
        g: &[f64],
        band: &mut [f64],
    ) -> Result<(), IntegrationError> {
        for (b, tol) in band.iter_mut().zip(&self.guard_tolerances) {
            *b = tol.unwrap_or(0.0);
        }
        if self.guard_tolerances.iter().all(Option::is_some) {
            return Ok(());
        }
        let mut x_moved = x.to_vec();
        let mut g_moved = vec![0.0; g.len()];
        for (j, atol) in self.config.atol[..self.shared.n_dynamic].iter().enumerate() {
            x_moved[j] = x[j] + atol;
            self.guards_at(t_s, &x_moved, &mut g_moved)?;
            x_moved[j] = x[j];
            for ((b, tol), (gm, g0)) in band
                .iter_mut()
                .zip(&self.guard_tolerances)
                .zip(g_moved.iter().zip(g))
            {
                if tol.is_none() {
                    *b += (gm - g0).abs();
                }
            }
        }
        Ok(())
    }
}

/// How many `ε max(|t|, 1)` a located root's time is uncertain by (see the crate docs).
const ROOT_TIME_ULPS: f64 = 100.0;

/// A redone first step is at most this fraction of the one that did not resolve an excursion.
const REDO_STEP_FACTOR: f64 = 8.0;

/// What [`Driver::missed_zero_start_crossing`] found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum ZeroStart {
    /// No armed guard crossed back in the step.
    None,
    /// Armed guard `guard` crossed back at `t_s`.
    Crossing { guard: usize, t_s: f64 },
    /// An armed guard is beyond its band on the other side at the end of the first step after a
    /// restart, but the dense output never shows it leaving: redo the step with at most
    /// `h_max_s`.
    Unresolved { h_max_s: f64 },
}
