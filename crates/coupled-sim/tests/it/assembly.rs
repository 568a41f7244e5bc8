//! The generic assembly on toy blocks whose composition has a closed form: a mass, a spring and
//! a damper make the damped oscillator `m q̈ = −k q − c q̇ + F`.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::toys::Mass;
use coupled_sim::{AssemblyBuilder, BuildError};
use sim_core::testing::{central_difference, close};
use sim_core::{EnergyAccounting, EvalError, JacobianSink, PowerFlows, Signal, Subsystem};

/// A static gain to ground, `y = −k u` (pure feedthrough): a spring (position in, force out)
/// or a damper (velocity in, force out), depending on its signal tables. Its energy is not
/// modelled (the toy checks wiring, not ledgers).
struct Gain {
    gain: f64,
    inputs: &'static [Signal],
    outputs: &'static [Signal],
}

const POSITION_IN: &[Signal] = &[Signal::new("position", "m")];
const VELOCITY_IN: &[Signal] = &[Signal::new("velocity", "m/s")];
const FORCE_OUT: &[Signal] = &[Signal::new("force", "N")];
const FORCE_AS_VELOCITY_OUT: &[Signal] = &[Signal::new("force", "m/s")];

impl Subsystem for Gain {
    fn name(&self) -> &'static str {
        "gain"
    }
    fn states(&self) -> &'static [Signal] {
        &[]
    }
    fn inputs(&self) -> &'static [Signal] {
        self.inputs
    }
    fn outputs(&self) -> &'static [Signal] {
        self.outputs
    }
    fn initial_state(&self, _: &mut [f64]) {}
    fn eval_outputs(&self, _: f64, _: &[f64], u: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        y[0] = -self.gain * u[0];
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _: f64,
        _: &[f64],
        _: &[f64],
        _: &mut [f64],
    ) -> Result<(), EvalError> {
        Ok(())
    }
    fn jacobian(
        &self,
        _: f64,
        _: &[f64],
        _: &[f64],
        j: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        j.dg_du(0, 0, -self.gain);
        Ok(())
    }
}
impl EnergyAccounting for Gain {
    fn stored_energy_j(&self, _: &[f64]) -> f64 {
        0.0
    }
    fn power_flows(
        &self,
        _: f64,
        _: &[f64],
        _: &[f64],
        _: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        Ok(PowerFlows::default())
    }
}

/// A spring to ground, force `−k q`.
fn spring_block(k: f64) -> Gain {
    Gain {
        gain: k,
        inputs: POSITION_IN,
        outputs: FORCE_OUT,
    }
}

/// A gain `−c u` between the given signals.
fn gain_block(c: f64, inputs: &'static [Signal], outputs: &'static [Signal]) -> Gain {
    Gain {
        gain: c,
        inputs,
        outputs,
    }
}

/// The mass of these tests starts 0.1 m from rest position.
fn test_mass(m: f64) -> Mass {
    Mass::new(m, 0.1)
}

fn damper(c: f64) -> Gain {
    gain_block(c, VELOCITY_IN, FORCE_OUT)
}

/// Mass, spring and damper wired by name; the spring and damper forces sum into the mass.
fn oscillator(m: f64, k: f64, c: f64) -> coupled_sim::Assembly {
    let mut b = AssemblyBuilder::new();
    let mass = b.add("mass", test_mass(m));
    let spring = b.add("spring", spring_block(k));
    let damp = b.add("damper", damper(c));
    b.connect(mass, "position", spring, "position");
    b.connect(mass, "velocity", damp, "velocity");
    b.connect(spring, "force", mass, "force");
    b.connect(damp, "force", mass, "force");
    b.build().unwrap()
}

#[test]
fn wired_blocks_give_the_damped_oscillator() {
    let (m, k, c) = (2.0, 50.0, 0.3);
    let sys = oscillator(m, k, c);
    assert_eq!(sys.n_states(), 2);
    let mut x0 = [0.0; 2];
    sys.initial_state(&mut x0);
    assert_eq!(x0, [0.1, 0.0]);
    let x = [0.1, -0.4];
    let mut dx = [0.0; 2];
    sys.rhs(0.0, &x, &[], &mut dx).unwrap();
    assert_eq!(dx[0], -0.4);
    assert!((dx[1] - (-k * 0.1 - c * -0.4) / m).abs() < 1e-15);
    // The closed-form Jacobian of m q̈ = −k q − c q̇.
    let mut jac = [0.0; 4];
    sys.jacobian(0.0, &x, &[], &mut jac).unwrap();
    let expected = [0.0, 1.0, -k / m, -c / m];
    for (a, b) in jac.iter().zip(expected) {
        assert!((a - b).abs() < 1e-15, "{jac:?}");
    }
}

/// The chain-rule Jacobian matches central differences of the assembled right-hand side, also
/// through two levels of feedthrough (velocity → damper → a second damper used as a gain).
#[test]
fn jacobian_through_feedthrough_chains_matches_finite_differences() {
    let mut b = AssemblyBuilder::new();
    let mass = b.add("mass", test_mass(1.5));
    let spring = b.add("spring", spring_block(20.0));
    let first = b.add("first", gain_block(0.7, VELOCITY_IN, FORCE_AS_VELOCITY_OUT));
    let second = b.add("second", damper(3.0));
    b.connect(mass, "position", spring, "position");
    b.connect(mass, "velocity", first, "velocity");
    b.connect(first, "force", second, "velocity");
    b.connect(spring, "force", mass, "force");
    b.connect(second, "force", mass, "force");
    let sys = b.build().unwrap();
    let x = [0.3, 0.9];
    let mut jac = [0.0; 4];
    sys.jacobian(0.0, &x, &[], &mut jac).unwrap();
    for col in 0..2 {
        for row in 0..2 {
            let fd = central_difference(
                |v| {
                    let mut xp = x;
                    xp[col] = v;
                    let mut d = [0.0; 2];
                    sys.rhs(0.0, &xp, &[], &mut d).unwrap();
                    d[row]
                },
                x[col],
                1.0,
                1e-6,
            );
            assert!(close(jac[row * 2 + col], fd, 1e-8, 1e-10), "{row},{col}");
        }
    }
    // f = q̇, (−20 q + 3·0.7 q̇)/1.5: the damper pair is a negative damping of −2.1.
    assert!((jac[3] - 2.1 / 1.5).abs() < 1e-14);
}

#[test]
fn external_inputs_drive_ports_and_ledgers_see_them() {
    let mut b = AssemblyBuilder::new();
    let mass = b.add("mass", test_mass(2.0));
    let push = b.external(mass, "force");
    assert_eq!(push.0, 0);
    let sys = b.build().unwrap();
    let mut dx = [0.0; 2];
    sys.rhs(0.0, &[0.0, 1.5], &[4.0], &mut dx).unwrap();
    assert_eq!(dx, [1.5, 2.0]);
    let flows = sys.power_flows(0.0, &[0.0, 1.5], &[4.0]).unwrap();
    assert_eq!(flows[0].input_w, 6.0);
    // The one-pass evaluation gives the same derivatives and flows.
    let mut dx_one_pass = [0.0; 2];
    let mut flows_one_pass = [sim_core::PowerFlows::default()];
    // The mass's two channels: drag loss (0, no drag) and push work F v = 6 W.
    assert_eq!(sys.n_channels(), 2);
    assert_eq!(sys.channels(mass).0, 0);
    let mut channels = [f64::NAN; 2];
    sys.rhs_and_power_flows(
        0.0,
        &[0.0, 1.5],
        &[4.0],
        &mut dx_one_pass,
        &mut flows_one_pass,
        &mut channels,
    )
    .unwrap();
    assert_eq!(dx_one_pass, dx);
    assert_eq!(flows_one_pass[0], flows[0]);
    assert_eq!(channels, [0.0, 6.0]);
    assert_eq!(sys.stored_energy_j(&[0.0, 1.5]), vec![2.25]);
}

#[test]
fn wiring_errors_are_named() {
    // A velocity into a force input.
    let mut b = AssemblyBuilder::new();
    let mass = b.add("mass", test_mass(1.0));
    b.connect(mass, "velocity", mass, "force");
    assert!(matches!(
        b.build(),
        Err(BuildError::UnitMismatch {
            from_unit: "m/s",
            to_unit: "N",
            ..
        })
    ));
    // Unknown port name.
    let mut b = AssemblyBuilder::new();
    let mass = b.add("mass", test_mass(1.0));
    b.connect(mass, "speed", mass, "force");
    let err = b.build().err().unwrap();
    assert_eq!(err.to_string(), "block `mass` has no output named `speed`");
    // Nothing drives the force.
    let mut b = AssemblyBuilder::new();
    b.add("mass", test_mass(1.0));
    assert_eq!(
        b.build().err().unwrap().to_string(),
        "input `mass.force` is not driven"
    );
    // Wired and external at once.
    let mut b = AssemblyBuilder::new();
    let mass = b.add("mass", test_mass(1.0));
    let d = b.add("damper", damper(1.0));
    b.connect(mass, "velocity", d, "velocity");
    b.connect(d, "force", mass, "force");
    b.external(mass, "force");
    assert!(matches!(b.build(), Err(BuildError::DrivenTwice { .. })));
    // Same instance name twice.
    let mut b = AssemblyBuilder::new();
    b.add("m", test_mass(1.0));
    b.add("m", test_mass(1.0));
    assert!(matches!(b.build(), Err(BuildError::DuplicateName { .. })));
}

#[test]
fn feedthrough_cycles_are_algebraic_loops() {
    let mut b = AssemblyBuilder::new();
    let one = b.add("one", gain_block(1.0, VELOCITY_IN, FORCE_AS_VELOCITY_OUT));
    let two = b.add("two", gain_block(1.0, VELOCITY_IN, FORCE_AS_VELOCITY_OUT));
    b.connect(one, "force", two, "velocity");
    b.connect(two, "force", one, "velocity");
    let err = b.build().err().unwrap();
    let BuildError::AlgebraicLoop { cycle } = &err else {
        panic!("{err:?}")
    };
    assert_eq!(cycle, &["one.force".to_owned(), "two.force".to_owned()]);
    // A loop through a state is not algebraic: the oscillator builds.
    let _ = oscillator(1.0, 1.0, 1.0);
}

/// Introspection lists exactly the wires and external inputs the builder was given: the
/// oscillator's four connections (two summed into `mass.force`) and one external push.
#[test]
fn wiring_introspection_lists_blocks_wires_and_externals() {
    let sys = oscillator(2.0, 50.0, 0.3);
    assert_eq!(sys.block_names(), ["mass", "spring", "damper"]);
    let wires: Vec<String> = sys
        .wires()
        .iter()
        .map(|(from, out, to, inp)| format!("{from}.{} -> {to}.{}", out.name, inp.name))
        .collect();
    assert_eq!(
        wires,
        [
            "spring.force -> mass.force",
            "damper.force -> mass.force",
            "mass.position -> spring.position",
            "mass.velocity -> damper.velocity",
        ]
    );
    assert!(sys.external_inputs().is_empty());

    let mut b = AssemblyBuilder::new();
    let spring = b.add("spring", spring_block(5.0));
    let mass = b.add("mass", test_mass(1.0));
    b.external(spring, "position");
    b.external(mass, "force");
    let sys = b.build().unwrap();
    assert!(sys.wires().is_empty());
    let externals: Vec<(&str, &str)> = sys
        .external_inputs()
        .iter()
        .map(|(block, signal)| (*block, signal.name))
        .collect();
    assert_eq!(externals, [("spring", "position"), ("mass", "force")]);
}

/// A source with a feedthrough beside it, counting its output evaluations: `source = c` (no
/// inputs), `echo = 2 u`.
struct CountingSplitter {
    source: f64,
    calls: Arc<AtomicUsize>,
}

const SPLITTER_OUT: &[Signal] = &[Signal::new("source", "m/s"), Signal::new("echo", "m/s")];

impl Subsystem for CountingSplitter {
    fn name(&self) -> &'static str {
        "splitter"
    }
    fn states(&self) -> &'static [Signal] {
        &[]
    }
    fn inputs(&self) -> &'static [Signal] {
        VELOCITY_IN
    }
    fn outputs(&self) -> &'static [Signal] {
        SPLITTER_OUT
    }
    fn initial_state(&self, _: &mut [f64]) {}
    fn eval_outputs(&self, _: f64, _: &[f64], u: &[f64], y: &mut [f64]) -> Result<(), EvalError> {
        self.calls.fetch_add(1, Ordering::Relaxed);
        y[0] = self.source;
        y[1] = 2.0 * u[0];
        Ok(())
    }
    fn eval_derivatives(
        &self,
        _: f64,
        _: &[f64],
        _: &[f64],
        _: &mut [f64],
    ) -> Result<(), EvalError> {
        Ok(())
    }
    fn jacobian(
        &self,
        _: f64,
        _: &[f64],
        _: &[f64],
        j: &mut dyn JacobianSink,
    ) -> Result<(), EvalError> {
        j.dg_du(1, 0, 2.0);
        Ok(())
    }
}
impl EnergyAccounting for CountingSplitter {
    fn stored_energy_j(&self, _: &[f64]) -> f64 {
        0.0
    }
    fn power_flows(
        &self,
        _: f64,
        _: &[f64],
        _: &[f64],
        _: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        Ok(PowerFlows::default())
    }
}

/// A block's outputs are one call of its `eval_outputs` per evaluation of the assembly, unless
/// the wiring puts another output between them (another block's, or its own fed back to its
/// input): then two calls, and the later output sees the input the earlier one gave it.
#[test]
fn a_blocks_outputs_are_one_evaluation_unless_a_loop_splits_them() {
    let calls = Arc::new(AtomicUsize::new(0));
    let splitter = |source| CountingSplitter {
        source,
        calls: Arc::clone(&calls),
    };
    // Driven from outside: both outputs are ready together, one call.
    let mut b = AssemblyBuilder::new();
    let s = b.add("splitter", splitter(1.5));
    b.external(s, "velocity");
    let sys = b.build().unwrap();
    calls.store(0, Ordering::Relaxed);
    assert_eq!(sys.output(0.0, &[], &[0.25], s, 1).unwrap(), 0.5);
    assert_eq!(calls.load(Ordering::Relaxed), 1);

    // source -> gain (-k) -> the splitter's own input: echo must wait for the gain.
    let k = 3.0;
    let mut b = AssemblyBuilder::new();
    let s = b.add("splitter", splitter(1.5));
    let g = b.add("gain", gain_block(k, VELOCITY_IN, FORCE_AS_VELOCITY_OUT));
    b.connect(s, "source", g, "velocity");
    b.connect(g, "force", s, "velocity");
    let sys = b.build().unwrap();
    calls.store(0, Ordering::Relaxed);
    assert_eq!(sys.output(0.0, &[], &[], s, 1).unwrap(), 2.0 * -k * 1.5);
    assert_eq!(calls.load(Ordering::Relaxed), 2);

    // source -> the splitter's own input: echo must wait for its own source.
    let mut b = AssemblyBuilder::new();
    let s = b.add("splitter", splitter(1.5));
    b.connect(s, "source", s, "velocity");
    let sys = b.build().unwrap();
    calls.store(0, Ordering::Relaxed);
    assert_eq!(sys.output(0.0, &[], &[], s, 1).unwrap(), 2.0 * 1.5);
    assert_eq!(calls.load(Ordering::Relaxed), 2);
}
