//! The `end_stop` component: a position or angle bound of a `hanging_mass` or a
//! `revolute_joint`, inelastic or with a coefficient of restitution, following hybrid-ode's
//! contact rule (crate docs of `hybrid_ode`, "Contacts"):
//!
//! - **contact** (guard `contact`, falling: `s (q − q_stop)` with `s = +1` for a lower and
//!   `−1` for an upper bound): the load is put on the stop, `q := q_stop`, and sent away at
//!   `e |v|` (by direction, never by flipping `v`); an impact slower than the rest velocity
//!   (`e |v| < v_rest`) ends at rest: `v := 0`, and the load is **held** (its `held` input 1,
//!   derivatives exactly 0) if the net force presses it onto the stop;
//! - **release** (guard `release`, falling while held: `−s F_net`, the block's `net_force` or
//!   `net_torque`): the load is let go when the net force turns away from the stop;
//! - **after any event** (another component's reset may step the net force, a scheduled
//!   input: a jump across zero is no crossing the integrator sees), a held load whose net
//!   force now pulls away is let go, and a free load at rest on the stop that it now presses
//!   on is held (`coupled_sim::scenario::Component::after_event`).
//!
//! The kinetic energy a contact removes, `(1 − e²) m v²/2` (all of it at rest), is the reset's
//! change of the block's stored energy, which `coupled_sim::Coupled` books as the block's
//! event loss: the ledger row `block.event_loss`. A held load does no work (its power is 0),
//! so the ledger closes.
//!
//! A load that starts on its stop is held from the start if the net force then presses it on;
//! `SystemModel::new` finds out by composing the scenario once with every stop free and
//! evaluating the net force at `t = 0` (the `probe` of `AddContext`).

use coupled_sim::BlockId;
use coupled_sim::scenario::{
    Component, Context, GuardId, InputId, Inputs, LocalEvent, ModeSlot, ResetContext,
};
use hybrid_ode::{Crossing, EventAction};
use serde::Deserialize;
use sim_core::EvalError;

use crate::components::AddContext;
use crate::error::SystemError;
use crate::registry::ParamDoc;

/// Index of a load's position (angle) and velocity (angular speed) states.
const POSITION: usize = 0;
const VELOCITY: usize = 1;

/// The documented parameters.
pub(crate) const PARAMS: &[ParamDoc] = &[
    ParamDoc::new(
        "block",
        "-",
        "a hanging_mass or revolute_joint block",
        "the load stopped (drives its `held` input)",
    ),
    ParamDoc::new(
        "bound",
        "-",
        "lower | upper",
        "which side the load may not pass",
    ),
    ParamDoc::new(
        "position",
        "m or rad",
        "finite",
        "q_stop, the load's position (angle) at the stop",
    ),
    ParamDoc::new(
        "restitution",
        "-",
        "[0, 1], default 0",
        "e: the rebound speed over the impact speed (0 inelastic)",
    ),
    ParamDoc::new(
        "rest_velocity",
        "m/s or rad/s",
        "(0, inf), default 1e-3",
        "v_rest: a rebound slower than this ends at rest (ends the bounces in finite time)",
    ),
];

/// Which side of the stop the load stays on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Bound {
    /// `q ≥ q_stop`.
    Lower,
    /// `q ≤ q_stop`.
    Upper,
}

fn default_rest_velocity() -> f64 {
    1e-3
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EndStopParams {
    block: String,
    bound: Bound,
    position: f64,
    #[serde(default)]
    restitution: f64,
    #[serde(default = "default_rest_velocity")]
    rest_velocity: f64,
}

/// The end stop (module docs).
#[derive(Debug, Clone)]
struct EndStop {
    /// The load block and the global index of its first state.
    block: BlockId,
    state: usize,
    /// Index of its `net_force` / `net_torque` output.
    net: usize,
    /// `+1` lower bound, `−1` upper.
    side: f64,
    stop: f64,
    restitution: f64,
    rest_velocity: f64,
    held: ModeSlot,
    contact: GuardId,
    release: GuardId,
    input: InputId,
}

/// Adds an `end_stop` (the [`crate::components::COMPONENT_TYPES`] entry).
pub(crate) fn add(cx: &mut AddContext<'_, '_>) -> Result<Option<ModeSlot>, SystemError> {
    let p: EndStopParams = cx.params()?;
    let input = cx.driven()?;
    let info = (cx.blocks)(&p.block)
        .ok_or_else(|| cx.error(format!("field `block` = `{}` names no block", p.block)))?;
    let net_name = match info.kind {
        "hanging_mass" => "net_force",
        "revolute_joint" => "net_torque",
        other => {
            return Err(cx.error(format!(
                "field `block` = `{}` is a `{other}` block, expected a `hanging_mass` or a \
                 `revolute_joint`",
                p.block
            )));
        }
    };
    let held_input = format!("{}.held", p.block);
    if cx.def.drives.as_deref() != Some(held_input.as_str()) {
        return Err(cx.error(format!(
            "drives the load's `held` input: `drives = \"{held_input}\"`"
        )));
    }
    let check = |r: Result<f64, sim_core::ParamError>| r.map_err(|e| cx.error(e.to_string()));
    let stop = check(sim_core::validate::finite("position", p.position))?;
    let restitution = check(sim_core::validate::in_closed(
        "restitution",
        p.restitution,
        0.0,
        1.0,
    ))?;
    let rest_velocity = check(sim_core::validate::positive(
        "rest_velocity",
        p.rest_velocity,
    ))?;
    let side = match p.bound {
        Bound::Lower => 1.0,
        Bound::Upper => -1.0,
    };
    let gap = side * (info.initial[POSITION] - stop);
    if gap < 0.0 {
        return Err(cx.error(format!(
            "the load starts beyond its stop: `{}` starts at {} and the {:?} bound is {stop}",
            p.block, info.initial[POSITION], p.bound
        )));
    }
    let net = info
        .outputs
        .iter()
        .position(|s| s.name == net_name)
        .ok_or_else(|| cx.error(format!("block `{}` has no `{net_name}`", p.block)))?;
    // On the stop at the start, held if the net force presses it on (known on the second
    // composition, module docs).
    let held0 = gap == 0.0
        && info.initial[VELOCITY] * side <= 0.0
        && cx.probe(info.id, net).is_some_and(|f| side * f <= 0.0);
    let name = cx.def.name.clone();
    let builder = &mut *cx.builder;
    let added = (|| {
        let mut d = builder.component(&name)?;
        let held = d.mode_slot("held", i32::from(held0))?;
        let contact = d.guard("contact", Crossing::Falling)?;
        let release = d.guard("release", Crossing::Falling)?;
        let input = d.input(input)?;
        d.finish(EndStop {
            block: info.id,
            state: info.state_offset,
            net,
            side,
            stop,
            restitution,
            rest_velocity,
            held,
            contact,
            release,
            input,
        });
        Ok(())
    })();
    cx.scenario(added)?;
    Ok(None)
}

impl Component for EndStop {
    fn inputs(&self, _t_s: f64, mode: &[i32], inputs: &mut Inputs<'_>) {
        inputs.set(self.input, f64::from(self.held.get(mode)));
    }

    fn guards(&self, cx: &Context<'_>, g: &mut [f64]) -> Result<(), EvalError> {
        if self.held.get(cx.mode) == 1 {
            g[self.contact.local()] = 1.0;
            g[self.release.local()] = -self.side * cx.output(self.block, self.net)?;
        } else {
            g[self.contact.local()] = self.side * (cx.x[self.state + POSITION] - self.stop);
            g[self.release.local()] = 1.0;
        }
        Ok(())
    }

    fn reset(
        &self,
        event: LocalEvent,
        cx: &mut ResetContext<'_>,
    ) -> Result<EventAction, EvalError> {
        if event == LocalEvent::Guard(self.contact) {
            cx.x[self.state + POSITION] = self.stop;
            let rebound = self.restitution * cx.x[self.state + VELOCITY].abs();
            if rebound >= self.rest_velocity {
                cx.x[self.state + VELOCITY] = self.side * rebound;
            } else {
                cx.x[self.state + VELOCITY] = 0.0;
                // The net force does not depend on `held`, so it is read in either mode.
                let net = cx.output(self.block, self.net)?;
                self.held.set(cx.mode, i32::from(self.side * net <= 0.0));
            }
        } else if event == LocalEvent::Guard(self.release) {
            self.held.set(cx.mode, 0);
        }
        Ok(EventAction::Continue)
    }

    /// Another component's reset may step the net force across zero (a scheduled input):
    /// a held load whose net force now pulls it away is let go, and a free load at rest on
    /// the stop that it now presses on is held.
    fn after_event(&self, cx: &mut ResetContext<'_>) -> Result<(), EvalError> {
        let net = self.side * cx.output(self.block, self.net)?;
        if self.held.get(cx.mode) == 1 {
            if net > 0.0 {
                self.held.set(cx.mode, 0);
            }
        } else if cx.x[self.state + POSITION] == self.stop
            && self.side * cx.x[self.state + VELOCITY] <= 0.0
            && net <= 0.0
        {
            cx.x[self.state + VELOCITY] = 0.0;
            self.held.set(cx.mode, 1);
        }
        Ok(())
    }
}
