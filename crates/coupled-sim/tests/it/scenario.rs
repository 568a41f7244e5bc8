//! The discrete side as components: two components that both own a local guard 0 composed
//! into one scenario (each event reaches the component that owns it, at the closed-form time),
//! and every builder rule as a named error.

use crate::toys::Mass;
use coupled_sim::components::Schedule;
use coupled_sim::scenario::{
    Component, Context, GuardId, LocalEvent, ModeSlot, ResetContext, ScenarioBuilder, ScenarioError,
};
use coupled_sim::{Assembly, AssemblyBuilder, Coupled, ExternalId, simulate};
use hybrid_ode::{Crossing, EventAction, EventKind, IntegratorConfig};
use sim_core::EvalError;

/// A wall at `at_m` in front of one mass: the first time the mass reaches it, its velocity
/// is zeroed (booked as an event loss) and the slot `hit` records it; later passes are ignored.
struct Wall {
    position: usize,
    velocity: usize,
    at_m: f64,
    hit: ModeSlot,
    guard: GuardId,
}

impl Wall {
    fn add(b: &mut ScenarioBuilder, name: &str, position: usize, at_m: f64) -> ModeSlot {
        let mut d = b.component(name).unwrap();
        let hit = d.mode_slot("hit", 0).unwrap();
        let guard = d.guard("reached", Crossing::Rising).unwrap();
        assert_eq!(
            guard.local(),
            0,
            "every component numbers its guards from 0"
        );
        d.finish(Wall {
            position,
            velocity: position + 1,
            at_m,
            hit,
            guard,
        });
        hit
    }
}

impl Component for Wall {
    fn guards(&self, cx: &Context<'_>, g: &mut [f64]) -> Result<(), EvalError> {
        g[self.guard.local()] = if self.hit.get(cx.mode) == 1 {
            -1.0
        } else {
            cx.x[self.position] - self.at_m
        };
        Ok(())
    }
    fn reset(
        &self,
        event: LocalEvent,
        cx: &mut ResetContext<'_>,
    ) -> Result<EventAction, EvalError> {
        assert_eq!(event, LocalEvent::Guard(self.guard));
        cx.x[self.velocity] = 0.0;
        self.hit.set(cx.mode, 1);
        Ok(EventAction::Continue)
    }
}

/// Two masses, each pushed by its own schedule: `a` (2 kg, 4 N from t = 0), `b` (1 kg, 2 N
/// from t = 0.5 s).
fn two_masses() -> (Assembly, ExternalId, ExternalId) {
    let mut b = AssemblyBuilder::new();
    let a = b.add("a", Mass::new(2.0, 0.0));
    let m = b.add("b", Mass::new(1.0, 0.0));
    let fa = b.external(a, "force");
    let fb = b.external(m, "force");
    (b.build().unwrap(), fa, fb)
}

#[test]
fn two_components_with_a_local_guard_0_each_get_their_own_events() {
    let (assembly, fa, fb) = two_masses();
    let mut sb = ScenarioBuilder::new(&assembly);
    Schedule::constant(&mut sb, "push_a", fa, 4.0).unwrap();
    Schedule::add(&mut sb, "push_b", fb, 0.0, vec![(0.5, 2.0)]).unwrap();
    let hit_a = Wall::add(&mut sb, "wall_a", 0, 1.0);
    let hit_b = Wall::add(&mut sb, "wall_b", 2, 0.09);
    let scenario = sb.build().unwrap();
    assert_eq!(scenario.guard_names(), ["wall_a.reached", "wall_b.reached"]);
    assert_eq!(scenario.guard_index("wall_b", "reached"), Some(1));
    assert_eq!(
        scenario.mode_names(),
        [
            "push_a.segment",
            "push_b.segment",
            "wall_a.hit",
            "wall_b.hit"
        ]
    );

    let coupled = Coupled::new(&assembly, &scenario);
    let mut config = IntegratorConfig::new(1e-10, coupled.atol(&[1e-12; 4], 1e-12));
    config.max_steps = 100_000;
    let tr = simulate(&coupled, &coupled.initial_state(), 2.0, &[], &config).unwrap();
    let guards: Vec<_> = tr
        .events
        .iter()
        .filter(|e| matches!(e.event, EventKind::Guard(_)))
        .collect();
    assert_eq!(guards.len(), 2, "{:?}", tr.events);
    // x = F t² / (2 m): a reaches 1 m at t = 1 s; b, pushed from 0.5 s, reaches 0.09 m 0.3 s
    // later. Each reset zeroes its own mass's velocity only.
    let (first, second) = (guards[0], guards[1]);
    assert_eq!(first.event, EventKind::Guard(1));
    assert!((first.t_s - 0.8).abs() < 1e-7, "{}", first.t_s);
    assert_eq!(first.x_after[3], 0.0);
    assert!(first.x_after[1] > 1.5);
    assert_eq!(
        (hit_a.get(&first.new_mode), hit_b.get(&first.new_mode)),
        (0, 1)
    );
    assert_eq!(second.event, EventKind::Guard(0));
    assert!((second.t_s - 1.0).abs() < 1e-7, "{}", second.t_s);
    assert_eq!(second.x_after[1], 0.0);
    assert_eq!(hit_a.get(&second.new_mode), 1);
    assert_eq!(scenario.event_name(second.event), "wall_a.reached");
    // The kinetic energy each wall removed is the event loss of that mass.
    let ledger = coupled
        .ledger(&coupled.initial_state().x, &tr.final_x)
        .unwrap();
    assert!((ledger[0].event_loss_j - 0.5 * 2.0 * 2.0 * 2.0).abs() < 1e-6);
    assert!((ledger[1].event_loss_j - 0.5 * 1.0 * 0.6 * 0.6).abs() < 1e-6);
}

#[test]
fn builder_rules_are_named_errors() {
    let (assembly, fa, fb) = two_masses();
    let mut sb = ScenarioBuilder::new(&assembly);
    {
        let mut d = sb.component("twice").unwrap();
        d.mode_slot("state", 0).unwrap();
        assert_eq!(
            d.mode_slot("state", 1),
            Err(ScenarioError::DuplicateModeSlot {
                component: "twice".into(),
                slot: "state".into()
            })
        );
        d.guard("g", Crossing::Rising).unwrap();
        assert_eq!(
            d.guard("g", Crossing::Falling),
            Err(ScenarioError::DuplicateGuard {
                component: "twice".into(),
                guard: "g".into()
            })
        );
        d.time_events().unwrap();
        assert!(matches!(
            d.time_events(),
            Err(ScenarioError::DuplicateTimeEvents { .. })
        ));
        assert!(matches!(
            d.input(ExternalId(7)),
            Err(ScenarioError::UnknownInput { index: 7, n: 2, .. })
        ));
        // Dropped without `finish`: nothing of it is registered.
    }
    Schedule::constant(&mut sb, "push_a", fa, 1.0).unwrap();
    assert_eq!(
        Schedule::constant(&mut sb, "push_a", fb, 1.0),
        Err(ScenarioError::DuplicateComponent {
            component: "push_a".into()
        })
    );
    let err = Schedule::constant(&mut sb, "again", fa, 2.0).unwrap_err();
    assert_eq!(
        err,
        ScenarioError::InputDrivenTwice {
            input: "a.force".into(),
            first: "push_a".into(),
            second: "again".into()
        }
    );
    assert_eq!(
        err.to_string(),
        "external input `a.force` is driven by both `push_a` and `again`"
    );
    let err = sb.build().unwrap_err();
    assert_eq!(
        err,
        ScenarioError::InputNotDriven {
            input: "b.force".into()
        }
    );
}
