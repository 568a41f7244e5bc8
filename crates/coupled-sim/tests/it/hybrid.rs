//! The hybrid layer on a toy: a mass pushed by an external force that a time event switches
//! on, stopped dead by a wall (a guard whose reset zeroes the velocity). The ledger must close.

use crate::toys::Mass;
use coupled_sim::{AssemblyBuilder, Coupled, Scenario, simulate};
use hybrid_ode::{Crossing, EventAction, EventKind, IntegratorConfig, TimeEvent};
use sim_core::EvalError;

/// Mode 0: force off; mode 1: force on (from t = 0.5 s); mode 2: stopped at the wall x = 1 m.
struct PushToWall {
    force_n: f64,
}

impl Scenario for PushToWall {
    fn initial_mode(&self) -> Vec<i32> {
        vec![0]
    }
    fn external_inputs(&self, _: f64, mode: &[i32], external: &mut [f64]) {
        external[0] = if mode[0] == 1 { self.force_n } else { 0.0 };
    }
    fn n_guards(&self) -> usize {
        1
    }
    fn guards(
        &self,
        _: &coupled_sim::Assembly,
        _: f64,
        x: &[f64],
        _: &[i32],
        g: &mut [f64],
    ) -> Result<(), EvalError> {
        g[0] = x[0] - 1.0;
        Ok(())
    }
    fn guard_direction(&self, _: usize, _: &[i32]) -> Crossing {
        Crossing::Rising
    }
    fn next_time_event(&self, t_s: f64, mode: &[i32]) -> Option<TimeEvent> {
        (mode[0] == 0 && t_s < 0.5).then_some(TimeEvent { t_s: 0.5, id: 7 })
    }
    fn reset(
        &self,
        _: &coupled_sim::Assembly,
        event: EventKind,
        _: f64,
        x: &mut [f64],
        mode: &mut [i32],
    ) -> Result<EventAction, EvalError> {
        match event {
            EventKind::Time(7) => mode[0] = 1,
            _ => {
                x[1] = 0.0;
                mode[0] = 2;
                return Ok(EventAction::Stop);
            }
        }
        Ok(EventAction::Continue)
    }
}

#[test]
fn time_event_guard_and_reset_give_the_closed_form_and_the_ledger_closes() {
    let (m, f) = (2.0, 4.0);
    let mut b = AssemblyBuilder::new();
    let mass = b.add(
        "mass",
        Mass {
            mass_kg: m,
            initial_position_m: 0.0,
        },
    );
    b.external(mass, "force");
    let assembly = b.build().unwrap();
    let scenario = PushToWall { force_n: f };
    let coupled = Coupled::new(&assembly, &scenario);
    let config = IntegratorConfig::new(1e-10, coupled.atol(&[1e-12, 1e-12], 1e-12));
    let run = simulate(
        &coupled,
        &coupled.initial_state(),
        10.0,
        &[0.25, 1.0],
        &config,
    )
    .unwrap();
    // Closed form: at rest until 0.5 s, then x = a (t − 0.5)²/2 with a = F/m reaches 1 m at
    // t = 0.5 + sqrt(2/a) = 1.5 s, with speed a·1 = 2 m/s, i.e. 4 J of kinetic energy lost.
    assert_eq!(run.events.len(), 2);
    assert!(
        (run.events[1].t_s - 1.5).abs() < 1e-8,
        "{}",
        run.events[1].t_s
    );
    assert!(run.stopped_by_event);
    assert!((run.samples[1].x[0] - 0.25).abs() < 1e-8);
    let start = coupled.initial_state().x;
    let ledger = coupled.ledger(&start, &run.final_x);
    let entry = &ledger[0];
    // Work F·x = 4 J in, all of it removed by the stop; nothing stored at the end.
    assert!((entry.input_j - 4.0).abs() < 1e-7, "{entry:?}");
    assert!((entry.event_loss_j - 4.0).abs() < 1e-7, "{entry:?}");
    assert!(entry.stored_change_j.abs() < 1e-12);
    assert!(entry.residual_j().abs() < 1e-7 * entry.input_j);
}
