//! Where a figure of merit peaks over one parameter: a scan, then golden-section search
//! ([`find_peak`]); for the robot, the efficiency over the initial braid angle
//! ([`peak_braid_angle`], claims T8, T11 and the calibration).

use sim_core::{ParamError, validate};

use super::{Knob, PointMap, StudyError, climb_point, map_all};
use crate::robot::RobotParams;

/// The interval searched and the resolution of the search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeakSearch {
    lo: f64,
    hi: f64,
    scan_step: f64,
    tolerance: f64,
}

impl PeakSearch {
    /// A search over `[lo, hi]`: a scan every `scan_step` (rounded so that the steps divide
    /// the interval, at least two), then golden-section search between the best scan point's
    /// neighbours until the bracket is at most `tolerance` wide.
    ///
    /// # Errors
    /// [`ParamError`] naming `lo`, `hi`, `scan_step` or `tolerance`: all finite, `lo < hi`, the
    /// step and the tolerance positive.
    pub fn new(lo: f64, hi: f64, scan_step: f64, tolerance: f64) -> Result<PeakSearch, ParamError> {
        let lo = validate::finite("lo", lo)?;
        let hi = validate::finite("hi", hi)?;
        if hi <= lo {
            return Err(ParamError::Inconsistent {
                name: "hi",
                value: hi,
                reason: format!("the search interval needs hi > lo = {lo}"),
            });
        }
        Ok(PeakSearch {
            lo,
            hi,
            scan_step: validate::positive("scan_step", scan_step)?,
            tolerance: validate::positive("tolerance", tolerance)?,
        })
    }

    /// The scan points: `lo + (hi − lo) k / n`, `k = 0..=n`, `n = max(2, round((hi − lo) /
    /// scan_step))`.
    pub fn scan_points(&self) -> Vec<f64> {
        let span = self.hi - self.lo;
        let n = (span / self.scan_step).round().max(2.0) as usize;
        (0..=n)
            .map(|k| self.lo + span * k as f64 / n as f64)
            .collect()
    }
}

/// Where a function peaks ([`find_peak`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// The argument of the peak (the midpoint of the final bracket).
    pub at: f64,
    /// The function's value there.
    pub value: f64,
    /// Function evaluations the search made.
    pub evaluations: usize,
}

/// The maximum of `f` over the interval of `search`: `f` at every scan point (through `map`,
/// in any order), then golden-section search (ratio `(√5 − 1)/2`) between the neighbours of
/// the best scan point, sequentially, to the tolerance. No smoothness is assumed (the robot's
/// efficiency peaks at a kink where refill and contraction times cross); a unimodal `f`
/// within the final scan bracket is what the golden section needs.
///
/// # Errors
/// The first error of `f`, or [`StudyError::MapLength`] if `map` loses points.
pub fn find_peak<M: PointMap>(
    search: &PeakSearch,
    f: &(dyn Fn(f64) -> Result<f64, StudyError> + Sync),
    map: &mut M,
) -> Result<Peak, StudyError> {
    let grid = search.scan_points();
    let values = map_all(map, &grid, &|&x| f(x))?;
    let best = values
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map_or(0, |(i, _)| i);
    let (mut a, mut b) = (
        grid[best.saturating_sub(1)],
        grid[(best + 1).min(grid.len() - 1)],
    );
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - phi * (b - a), a + phi * (b - a));
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    let mut evaluations = grid.len() + 3;
    while b - a > search.tolerance {
        evaluations += 1;
        if fc > fd {
            (b, d, fd) = (d, c, fc);
            c = b - phi * (b - a);
            fc = f(c)?;
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + phi * (b - a);
            fd = f(d)?;
        }
    }
    let at = 0.5 * (a + b);
    Ok(Peak {
        at,
        value: f(at)?,
        evaluations,
    })
}

/// The initial braid angle \[deg\] at which the system efficiency of `params` with `knobs`
/// peaks ([`Peak::at`] in degrees, [`Peak::value`] the efficiency): [`find_peak`] over the
/// angles of `search` (in degrees), each point a [`climb_point`] at `rtol`.
///
/// # Errors
/// As [`find_peak`] and [`climb_point`].
pub fn peak_braid_angle<M: PointMap>(
    params: &RobotParams,
    knobs: &[Knob],
    search: &PeakSearch,
    rtol: f64,
    map: &mut M,
) -> Result<Peak, StudyError> {
    let efficiency = |deg: f64| -> Result<f64, StudyError> {
        let mut all = knobs.to_vec();
        all.push(Knob::BraidAngle(deg * sim_core::units::DEG));
        Ok(climb_point(params, &all, rtol)?.efficiency)
    };
    find_peak(search, &efficiency, map)
}
