//! Instantaneous on/off muscle valve (dissertation Ch. II: no orifice model, opening is
//! instantaneous).

use serde::{Deserialize, Serialize};

/// Position of a three-way on/off valve between supply, muscle and tank.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ValvePosition {
    /// All ports blocked: the muscle volume is locked (the caller holds $\dot V_m = 0$).
    Closed,
    /// Muscle connected to the supply line: it sees the inlet pressure $P_{app}$ and draws its
    /// flow from the accumulator.
    Supply,
    /// Muscle vented to the tank (0 Pa gauge): its outflow goes to the tank, not back to the
    /// accumulator.
    Vent,
}

impl ValvePosition {
    /// Integer code of the mode for an event layer that carries modes as `i32` (`hybrid-ode`):
    /// Closed = 0, Supply = 1, Vent = 2.
    pub const fn code(self) -> i32 {
        match self {
            ValvePosition::Closed => 0,
            ValvePosition::Supply => 1,
            ValvePosition::Vent => 2,
        }
    }

    /// The mode with integer code `code` (see [`ValvePosition::code`]), `None` for an unknown code.
    pub const fn from_code(code: i32) -> Option<ValvePosition> {
        match code {
            0 => Some(ValvePosition::Closed),
            1 => Some(ValvePosition::Supply),
            2 => Some(ValvePosition::Vent),
            _ => None,
        }
    }
}

/// Where the muscle's flow goes, for one valve position [m³/s].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ValveFlows {
    /// Flow drawn from the supply (accumulator) into the muscle.
    pub from_supply_m3_per_s: f64,
    /// Flow from the muscle into the tank.
    pub to_tank_m3_per_s: f64,
}

/// Gauge pressure the valve imposes on the muscle \[Pa\]: the supply pressure when connected,
/// 0 (tank) when venting, `None` when closed (then the muscle's own state sets its pressure).
pub fn muscle_gauge_pressure_pa(
    position: ValvePosition,
    supply_gauge_pressure_pa: f64,
) -> Option<f64> {
    match position {
        ValvePosition::Supply => Some(supply_gauge_pressure_pa),
        ValvePosition::Vent => Some(0.0),
        ValvePosition::Closed => None,
    }
}

/// Routes the muscle inflow $Q_m = \dot V_m$ (eq. 16) [m³/s]: drawn from the supply when
/// connected (negative if the muscle pushes fluid back), sent to the tank as $-Q_m$ when
/// venting, and nothing when closed. The switch is instantaneous: there is no throttling loss
/// in this valve (use [`Orifice`](crate::Orifice) for that).
pub fn route_muscle_flow(position: ValvePosition, muscle_inflow_m3_per_s: f64) -> ValveFlows {
    match position {
        ValvePosition::Supply => ValveFlows {
            from_supply_m3_per_s: muscle_inflow_m3_per_s,
            to_tank_m3_per_s: 0.0,
        },
        ValvePosition::Vent => ValveFlows {
            from_supply_m3_per_s: 0.0,
            to_tank_m3_per_s: -muscle_inflow_m3_per_s,
        },
        ValvePosition::Closed => ValveFlows::default(),
    }
}
