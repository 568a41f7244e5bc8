//! A sensitivity study: the figures of merit over one knob's values for several series of
//! another knob (Figs 9–11 and 13–18), and the comparisons their claims make.

use super::{ClimbPoint, Knob, PointMap, StudyError, climb_point, map_all};
use crate::robot::RobotParams;

/// Which figure of merit a comparison reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Merit {
    /// [`ClimbPoint::efficiency`].
    Efficiency,
    /// [`ClimbPoint::velocity_m_per_s`].
    Velocity,
}

impl Merit {
    /// Its value at `point`.
    pub fn of(self, point: &ClimbPoint) -> f64 {
        match self {
            Merit::Efficiency => point.efficiency,
            Merit::Velocity => point.velocity_m_per_s,
        }
    }
}

/// Efficiency and velocity at every (series, x) pair: each point is `params` with the series'
/// knob, then the x knob, applied ([`climb_point`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    series: Vec<(String, Knob)>,
    xs: Vec<(f64, Knob)>,
    points: Vec<Vec<ClimbPoint>>,
}

impl Study {
    /// Runs every point through `map`, series-major. `xs` pairs each knob with the value the
    /// caller plots for it, `series` each knob with a tag.
    ///
    /// # Errors
    /// [`StudyError::EmptyGrid`] if `xs` or `series` is empty; otherwise as [`climb_point`]
    /// (the first failing point in grid order).
    pub fn run<M: PointMap>(
        params: &RobotParams,
        xs: Vec<(f64, Knob)>,
        series: Vec<(String, Knob)>,
        rtol: f64,
        map: &mut M,
    ) -> Result<Study, StudyError> {
        if xs.is_empty() {
            return Err(StudyError::EmptyGrid { what: "xs" });
        }
        if series.is_empty() {
            return Err(StudyError::EmptyGrid { what: "series" });
        }
        let grid: Vec<(usize, usize)> = (0..series.len())
            .flat_map(|s| (0..xs.len()).map(move |i| (s, i)))
            .collect();
        let flat = map_all(map, &grid, &|&(s, i)| {
            climb_point(params, &[series[s].1, xs[i].1], rtol)
        })?;
        let points = flat.chunks(xs.len()).map(<[ClimbPoint]>::to_vec).collect();
        Ok(Study { series, xs, points })
    }

    /// The series: tag and knob.
    pub fn series(&self) -> &[(String, Knob)] {
        &self.series
    }

    /// The x values as given, and their knob.
    pub fn xs(&self) -> &[(f64, Knob)] {
        &self.xs
    }

    /// The points, `[series][x]`.
    pub fn points(&self) -> &[Vec<ClimbPoint>] {
        &self.points
    }

    /// The given x value of index `i` (below `xs().len()`, like slice indexing).
    pub fn x(&self, i: usize) -> f64 {
        self.xs[i].0
    }

    /// Index of the x where `merit` of series `s` is largest (the last of equals).
    pub fn argmax(&self, s: usize, merit: Merit) -> usize {
        self.points[s]
            .iter()
            .enumerate()
            .max_by(|a, b| merit.of(a.1).total_cmp(&merit.of(b.1)))
            .map_or(0, |(i, _)| i)
    }

    /// The largest efficiency of series `s`.
    pub fn peak_efficiency(&self, s: usize) -> f64 {
        self.points[s][self.argmax(s, Merit::Efficiency)].efficiency
    }

    /// How many (series step, x) pairs see `merit` rise from one series to the next, and how
    /// many pairs there are (series in the order given, so a claim "falls with voltage" counts
    /// its violations).
    pub fn rises_across_series(&self, merit: Merit) -> (usize, usize) {
        let pairs = (1..self.series.len()).flat_map(|s| (0..self.xs.len()).map(move |i| (s, i)));
        let (mut rising, mut total) = (0, 0);
        for (s, i) in pairs {
            total += 1;
            if merit.of(&self.points[s][i]) > merit.of(&self.points[s - 1][i]) {
                rising += 1;
            }
        }
        (rising, total)
    }
}
