//! The hybrid layer on a toy: a mass pushed by an external force that a time event switches
//! on, stopped dead by a wall (a guard whose reset zeroes the velocity). The ledger must close,
//! per block and per power channel, and a loss channel with the wrong sign is a named error.

use crate::toys::Mass;
use coupled_sim::{
    AssemblyBuilder, Coupled, LEDGER_STATES_PER_BLOCK, NegativeLoss, Scenario, SimError, simulate,
};
use hybrid_ode::HybridSystem;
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
    let mass = b.add("mass", Mass::new(m, 0.0));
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
    let ledger = coupled.ledger(&start, &run.final_x).unwrap();
    let entry = &ledger[0];
    // Work F·x = 4 J in, all of it removed by the stop; nothing stored at the end.
    assert!((entry.input_j - 4.0).abs() < 1e-7, "{entry:?}");
    assert!((entry.event_loss_j - 4.0).abs() < 1e-7, "{entry:?}");
    assert!(entry.stored_change_j.abs() < 1e-12);
    assert!(entry.residual_j().abs() < 1e-7 * entry.input_j);
}

/// The toy mass with drag `c`, pushed by the wall scenario's force: its drag loss channel
/// `∫ c v² dt` integrated by `Coupled` as a quadrature.
fn dragged(loss_sign: f64) -> coupled_sim::Assembly {
    let mut b = AssemblyBuilder::new();
    let mass = b.add(
        "mass",
        Mass {
            drag_n_s_per_m: 0.8,
            loss_sign,
            ..Mass::new(2.0, 0.0)
        },
    );
    b.external(mass, "force");
    b.build().unwrap()
}

/// The channels are quadratures after the four ledger integrals per block, the Newton system
/// is the assembly's two states, and the drag loss channel equals the block's dissipation and
/// closes the ledger; the meter (push work) equals the input while the force pushes forward.
#[test]
fn channels_are_quadratures_and_split_the_dissipation() {
    let assembly = dragged(1.0);
    let scenario = PushToWall { force_n: 4.0 };
    let coupled = Coupled::new(&assembly, &scenario);
    assert_eq!(coupled.n_states(), 2 + LEDGER_STATES_PER_BLOCK + 2);
    assert_eq!(coupled.n_states() - coupled.n_quadratures(), 2);
    let config = IntegratorConfig::new(1e-10, coupled.atol(&[1e-12, 1e-12], 1e-12));
    let run = simulate(&coupled, &coupled.initial_state(), 10.0, &[], &config).unwrap();
    let start = coupled.initial_state().x;
    let ledger = coupled.ledger(&start, &run.final_x).unwrap();
    let entry = &ledger[0];
    let names: Vec<&str> = entry.channels.iter().map(|c| c.name).collect();
    assert_eq!(names, ["drag_loss", "push_work"]);
    let drag = entry.channel_j("drag_loss").unwrap();
    // Same integrand as the dissipation ledger state, integrated separately: equal to the
    // integration tolerance (1e-10 relative).
    assert!(drag > 0.1, "{entry:?}");
    assert!((drag - entry.dissipated_j).abs() < 1e-8 * drag, "{entry:?}");
    assert!((entry.named_losses_j() - entry.dissipated_j).abs() < 1e-8 * drag);
    assert!(entry.residual_j().abs() < 1e-7 * entry.input_j, "{entry:?}");
    let push = entry.channel_j("push_work").unwrap();
    assert!((push - entry.input_j).abs() < 1e-8 * push, "{entry:?}");
    assert_eq!(entry.channel_j("no_such_channel"), None);
}

/// A loss channel with a negative value (a sign error in a block) gives the named error
/// `NegativeLoss` from the ledger (and so from every named ledger and run), no panic.
#[test]
fn a_negative_loss_channel_is_a_named_error() {
    let assembly = dragged(-1.0);
    let scenario = PushToWall { force_n: 4.0 };
    let coupled = Coupled::new(&assembly, &scenario);
    let config = IntegratorConfig::new(1e-10, coupled.atol(&[1e-12, 1e-12], 1e-12));
    let run = simulate(&coupled, &coupled.initial_state(), 10.0, &[], &config).unwrap();
    let start = coupled.initial_state().x;
    let err = coupled.ledger(&start, &run.final_x).unwrap_err();
    let NegativeLoss {
        block,
        channel,
        energy_j,
        threshold_j,
    } = &err;
    assert_eq!((block.as_str(), *channel), ("mass", "drag_loss"));
    assert!(
        *energy_j < -0.1 && *threshold_j < 1e-3 * energy_j.abs(),
        "{err}"
    );
    let message = SimError::from(err.clone()).to_string();
    assert!(
        message.contains("`mass`") && message.contains("`drag_loss`"),
        "{message}"
    );
    // Over an interval where nothing moved, the same block is within the noise: no error.
    assert!(coupled.ledger(&start, &start).is_ok());
}

/// The Newton systems hold the dynamics only (issue 14): every continuous loss is a channel
/// quadrature. Supply: motor current and speed, gas volume (3, was 7 with the supply meter);
/// robot: those, the climber's crank angle, velocity and step base, and the climb meter's
/// vent and impact losses and quiet clock (9, was 16); Ch. IV tracking: the supply's three and
/// the load's position, velocity and recruitment level, in every pump configuration (6, was 13).
#[test]
fn newton_systems_hold_only_the_dynamics() {
    let newton = |sys: &dyn HybridSystem| sys.n_states() - sys.n_quadratures();
    let supply = coupled_sim::supply::SupplyModel::new(&crate::supply::table3_params()).unwrap();
    assert_eq!(newton(&supply.coupled()), 3);
    let robot = coupled_sim::robot::RobotModel::new(&crate::robot::baseline()).unwrap();
    assert_eq!(newton(&robot.coupled()), 9);
    // 8 blocks × 4 ledger integrals, 12 channels (motor 3, pump 2, relief 1, demand 2,
    // climber 4), as docs/ARCHITECTURE.md lays the state out.
    assert_eq!(robot.assembly().n_channels(), 12);
    assert_eq!(robot.coupled().n_states(), 9 + 32 + 12);
    use coupled_sim::tracking::{Actuator, PumpOperation, TrackingModel};
    for configuration in [
        PumpOperation::Continuous,
        PumpOperation::Intermittent,
        PumpOperation::VariableDisplacement,
    ] {
        let p = crate::tracking::params(Actuator::Avr, configuration, 0.24);
        let tracking = TrackingModel::new(&p).unwrap();
        assert_eq!(newton(&tracking.coupled()), 6, "{configuration:?}");
    }
}

/// Issue 19: a model failure on valid input (here a massless body: 0/0 acceleration) is an
/// error naming the time and the block and state at fault, never the raw state vector.
#[test]
fn an_integration_failure_names_the_block_and_state_at_fault() {
    let mut b = AssemblyBuilder::new();
    let mass = b.add("sled", Mass::new(0.0, 0.0));
    b.external(mass, "force");
    let assembly = b.build().unwrap();
    let scenario = PushToWall { force_n: 4.0 };
    let coupled = Coupled::new(&assembly, &scenario);
    let config = IntegratorConfig::new(1e-8, coupled.atol(&[1e-10, 1e-10], 1e-10));
    let err = simulate(&coupled, &coupled.initial_state(), 2.0, &[], &config).unwrap_err();
    let message = err.to_string();
    let SimError::Integration { error, at } = &err else {
        panic!("{err:?}");
    };
    assert!(
        error.t_s().is_some_and(|t| (0.0..=2.0).contains(&t)),
        "{message}"
    );
    let velocity = coupled.state_label(1);
    assert_eq!(at.as_deref(), Some(velocity.as_str()), "{message}");
    assert!(message.contains("of block `sled`"), "{message}");
    assert!(!message.contains("state ["), "{message}");
}
