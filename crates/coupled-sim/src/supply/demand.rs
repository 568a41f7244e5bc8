//! The prescribed muscle-flow demand of a supply run: rectangular steps, their volume and their
//! edges (the time events of the demand schedule).

use serde::{Deserialize, Serialize};
use sim_core::limits;
use sim_core::{Bound, ParamError, Range};

/// One rectangular step of muscle flow: `flow_m3_per_s` from `start_s` to `end_s`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemandStep {
    /// Start \[s\], `≥ 0`.
    pub start_s: f64,
    /// End \[s\], `> start_s`.
    pub end_s: f64,
    /// Muscle flow drawn from the accumulator [m³/s], `≥ 0`.
    pub flow_m3_per_s: f64,
}

/// A prescribed muscle-flow demand: non-overlapping steps in increasing time (0 elsewhere).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemandProfile {
    /// The steps, sorted, not overlapping.
    pub steps: Vec<DemandStep>,
}

impl DemandProfile {
    /// No demand.
    pub fn none() -> DemandProfile {
        DemandProfile::default()
    }

    /// Volume `volume_m3` drawn at a constant flow over `[start_s, start_s + duration_s]`.
    pub fn single(start_s: f64, duration_s: f64, volume_m3: f64) -> DemandProfile {
        DemandProfile {
            steps: vec![DemandStep {
                start_s,
                end_s: start_s + duration_s,
                flow_m3_per_s: volume_m3 / duration_s,
            }],
        }
    }

    /// Total volume drawn \[m³\].
    pub fn volume_m3(&self) -> f64 {
        self.steps
            .iter()
            .map(|s| (s.end_s - s.start_s) * s.flow_m3_per_s)
            .sum()
    }

    /// Demand at time `t_s` (steps are closed on the left) [m³/s].
    pub fn flow_at_m3_per_s(&self, t_s: f64) -> f64 {
        self.steps
            .iter()
            .find(|s| s.start_s <= t_s && t_s < s.end_s)
            .map_or(0.0, |s| s.flow_m3_per_s)
    }

    /// Checks the steps.
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] naming `start_s`, `end_s` or `flow_m3_per_s` for a negative
    /// or non-finite number, a time beyond [`limits::DURATION_S`], a flow beyond
    /// [`limits::FLOW_M3_PER_S`], an empty step or a step that starts before the previous one ends.
    pub fn validate(&self) -> Result<(), ParamError> {
        let mut previous_end = 0.0;
        for s in &self.steps {
            let latest = limits::DURATION_S.max;
            sim_core::validate::in_closed("start_s", s.start_s, previous_end, latest)?;
            sim_core::validate::in_closed("end_s", s.end_s, 0.0, latest)?;
            if s.end_s <= s.start_s {
                return Err(ParamError::OutOfRange {
                    name: "end_s",
                    value: s.end_s,
                    range: Range {
                        min: Bound::Exclusive(s.start_s),
                        max: Bound::Unbounded,
                    },
                });
            }
            sim_core::validate::up_to("flow_m3_per_s", s.flow_m3_per_s, limits::FLOW_M3_PER_S)?;
            previous_end = s.end_s;
        }
        Ok(())
    }

    /// Step edges `(time, flow from then on)`, in order.
    pub fn edges(&self) -> Vec<(f64, f64)> {
        let mut edges: Vec<(f64, f64)> = Vec::with_capacity(2 * self.steps.len());
        for s in &self.steps {
            match edges.last_mut() {
                Some(last) if last.0 == s.start_s => last.1 = s.flow_m3_per_s,
                _ => edges.push((s.start_s, s.flow_m3_per_s)),
            }
            edges.push((s.end_s, 0.0));
        }
        edges
    }
}
