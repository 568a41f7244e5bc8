//! The co-simulation of a system file: `fmi2DoStep` from communication point to
//! communication point with hybrid-ode's BDF and event layer.
//!
//! # Stepping (docs/DECISIONS.md, "FMU co-simulation steps")
//!
//! A *segment* is a stretch of time over which the FMU's inputs keep their values. Within a segment
//! the system is integrated once, from the segment's start to the experiment's stop time
//! (`fmi2SetupExperiment`), with samples on the grid of the communication step (`k h`, as importers
//! place their points), and each `fmi2DoStep` returns the sample at its end. So with constant
//! inputs the FMU integrates exactly as `famsim run` does (one integration to the same end time,
//! samples from the same dense output): the outputs equal the command line's to rounding. A step to
//! a point off the grid integrates the segment again on the finer grid with that point added (the
//! trajectory does not depend on where it is sampled); after [`MAX_REGRIDS`] such steps in one
//! segment the steps are irregular, and each later off-grid step is integrated on its own from the
//! current point (a restart per step, linear in the number of steps). When an input changes at a
//! communication point, a new segment starts there from the state sampled at that point, restarting
//! BDF at order 1 as a scheduled time event does; it is integrated ahead by twice the previous
//! segment's length (so inputs that change at every step cost about a step each), and, as a first
//! segment without a stop time (ahead [`LOOKAHEAD_STEPS`] steps), again from its start by twice its
//! length so far whenever a step runs past that, never past the stop time. Events (guards, time
//! events) are handled inside the integration, so a step may end between events; a run that stops
//! by an event (an accumulator limit) before the end of a step is an error naming the time.

use coupled_sim::scenario::ComposedScenario;
use coupled_sim::{Assembly, Coupled, Scenario};
use hybrid_ode::{Crossing, EventAction, EventKind, InitialState, IntegratorConfig, TimeEvent};
use sim_core::EvalError;
use systems::SystemModel;

/// The file's scenario with some external inputs held at the FMU's values.
struct Held<'a> {
    inner: &'a ComposedScenario,
    /// `(external index, value)`.
    inputs: &'a [(usize, f64)],
}

impl Scenario for Held<'_> {
    fn initial_mode(&self) -> Vec<i32> {
        self.inner.initial_mode()
    }

    fn external_inputs(&self, t_s: f64, mode: &[i32], external: &mut [f64]) {
        self.inner.external_inputs(t_s, mode, external);
        for &(k, value) in self.inputs {
            external[k] = value;
        }
    }

    fn n_guards(&self) -> usize {
        self.inner.n_guards()
    }

    fn guards(
        &self,
        assembly: &Assembly,
        t_s: f64,
        x: &[f64],
        mode: &[i32],
        g: &mut [f64],
    ) -> Result<(), EvalError> {
        self.inner.guards(assembly, t_s, x, mode, g)
    }

    fn guard_direction(&self, guard_idx: usize, mode: &[i32]) -> Crossing {
        self.inner.guard_direction(guard_idx, mode)
    }

    fn next_time_event(&self, t_s: f64, mode: &[i32]) -> Option<TimeEvent> {
        self.inner.next_time_event(t_s, mode)
    }

    fn reset(
        &self,
        assembly: &Assembly,
        event: EventKind,
        t_s: f64,
        x: &mut [f64],
        mode: &mut [i32],
    ) -> Result<EventAction, EvalError> {
        self.inner.reset(assembly, event, t_s, x, mode)
    }
}

/// Where an output's value comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Port {
    State(usize),
    Input(usize),
    Output(usize),
    /// A term of [`famsim::fmu::ledger_terms`], by index.
    Ledger(usize),
}

/// A point of the trajectory: time, full state, mode.
#[derive(Debug, Clone, PartialEq)]
struct Point {
    t_s: f64,
    x: Vec<f64>,
    mode: Vec<i32>,
}

/// Inputs held constant from a start point, and the samples integrated from it.
#[derive(Debug, Clone)]
struct Segment {
    start: Point,
    inputs: Vec<(usize, f64)>,
    samples: Vec<Point>,
    /// Spacing of the sample grid \[s\].
    grid_s: f64,
    /// Steps that ended off the grid, within the integrated stretch.
    off_grid: usize,
}

impl Segment {
    fn new(start: Point, inputs: Vec<(usize, f64)>, grid_s: f64) -> Segment {
        Segment {
            start,
            inputs,
            samples: Vec::new(),
            grid_s,
            off_grid: 0,
        }
    }
}

/// Off-grid steps in one segment after which each further one is integrated on its own.
const MAX_REGRIDS: usize = 3;
/// Least look-ahead without a stop time, in communication steps.
const LOOKAHEAD_STEPS: f64 = 100.0;
/// Most samples of one integration (memory: each holds the full state).
const MAX_SAMPLES: f64 = 1e6;

/// A running co-simulation.
pub(crate) struct CoSim {
    model: SystemModel,
    config: IntegratorConfig,
    outputs: Vec<Port>,
    /// External index of each FMU input.
    input_index: Vec<usize>,
    stop_s: Option<f64>,
    /// The full state at the start, from which the ledger is counted.
    x_start: Vec<f64>,
    /// How long the previous segment lasted \[s\] (`None` during the first).
    last_segment_s: Option<f64>,
    now: Point,
    segment: Segment,
}

/// Two communication times are the same point if they differ by less than this fraction of
/// the step (importers compute `t0 + k h` or add `h` repeatedly; both land within rounding).
const SAME_TIME_REL: f64 = 1e-9;

impl CoSim {
    /// The system of `setup` from `t0_s`, with the FMU inputs `inputs` (`block.signal`) at
    /// `values` and the `outputs` (recorded columns) to serve.
    ///
    /// # Errors
    /// A message naming the block whose parameters fail or the signal that does not exist.
    pub(crate) fn new(
        setup: famsim::fmu::SystemSetup,
        inputs: &[&str],
        outputs: &[&str],
        t0_s: f64,
        stop_s: Option<f64>,
    ) -> Result<CoSim, String> {
        let model = setup.model;
        let ports = model.port_names().clone();
        let externals = famsim::fmu::external_inputs(&model);
        let input_index = inputs
            .iter()
            .map(|name| {
                externals
                    .iter()
                    .position(|(n, _)| n == name)
                    .ok_or_else(|| format!("input `{name}` is not an external input"))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let states = model.assembly().state_signals();
        let ledger_names: Vec<String> = {
            let held = Held {
                inner: model.scenario(),
                inputs: &[],
            };
            let coupled = Coupled::new(model.assembly(), &held);
            let x = coupled.initial_state().x;
            let entries = coupled.ledger(&x, &x).map_err(|e| e.to_string())?;
            famsim::fmu::ledger_terms(&entries)
                .into_iter()
                .map(|(name, _)| name)
                .collect()
        };
        let outputs = outputs
            .iter()
            .map(|name| {
                let state = states
                    .iter()
                    .position(|(b, s)| format!("{b}.{}", s.name) == *name);
                let output = ports.1.iter().position(|n| n == name);
                let input = ports.0.iter().position(|n| n == name);
                let ledger = ledger_names.iter().position(|n| n == name);
                state
                    .map(Port::State)
                    .or(output.map(Port::Output))
                    .or(input.map(Port::Input))
                    .or(ledger.map(Port::Ledger))
                    .ok_or_else(|| format!("output `{name}` is no signal of the system"))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let rtol = setup.rtol;
        let held = Held {
            inner: model.scenario(),
            inputs: &[],
        };
        let coupled = Coupled::new(model.assembly(), &held);
        let start = model.initial_state().map_err(|e| e.to_string())?;
        let config = model.config(&coupled, rtol);
        let now = Point {
            t_s: t0_s,
            x: start.x,
            mode: start.mode,
        };
        Ok(CoSim {
            x_start: now.x.clone(),
            last_segment_s: None,
            segment: Segment::new(now.clone(), Vec::new(), f64::INFINITY),
            model,
            config,
            outputs,
            input_index,
            stop_s,
            now,
        })
    }

    /// The current time \[s\].
    pub(crate) fn time_s(&self) -> f64 {
        self.now.t_s
    }

    /// The outputs at the current point, with the FMU inputs at `inputs`.
    ///
    /// # Errors
    /// A block's evaluation error.
    pub(crate) fn outputs(&self, inputs: &[f64]) -> Result<Vec<f64>, String> {
        let held = self.held(inputs);
        let scenario = Held {
            inner: self.model.scenario(),
            inputs: &held,
        };
        let assembly = self.model.assembly();
        let mut external = vec![0.0; assembly.n_external()];
        scenario.external_inputs(self.now.t_s, &self.now.mode, &mut external);
        let n = assembly.n_states();
        let (u, y) = assembly
            .ports(self.now.t_s, &self.now.x[..n], &external)
            .map_err(|e| format!("at t = {} s: {e}", self.now.t_s))?;
        let ledger = if self.outputs.iter().any(|p| matches!(p, Port::Ledger(_))) {
            let entries = Coupled::new(assembly, &scenario)
                .ledger(&self.x_start, &self.now.x)
                .map_err(|e| format!("at t = {} s: {e}", self.now.t_s))?;
            famsim::fmu::ledger_terms(&entries)
        } else {
            Vec::new()
        };
        self.outputs
            .iter()
            .map(|p| match *p {
                Port::State(k) => Ok(self.now.x[k]),
                Port::Input(k) => Ok(u[k]),
                Port::Output(k) => Ok(y[k]),
                Port::Ledger(k) => ledger
                    .get(k)
                    .map(|t| t.1)
                    .ok_or_else(|| format!("ledger term {k} is missing")),
            })
            .collect()
    }

    fn held(&self, inputs: &[f64]) -> Vec<(usize, f64)> {
        self.input_index
            .iter()
            .copied()
            .zip(inputs.iter().copied())
            .collect()
    }

    /// Integrates from the current point `t_s` by `h_s` with the FMU inputs at `inputs`.
    ///
    /// # Errors
    /// A message naming the time: a `t_s` that is not the current time, a step that is not
    /// positive, an integration failure, or a run stopped by an event before the step's end.
    pub(crate) fn do_step(&mut self, t_s: f64, h_s: f64, inputs: &[f64]) -> Result<(), String> {
        if !(h_s.is_finite() && h_s > 0.0) {
            return Err(format!(
                "communication step size = {h_s} s at t = {t_s} s must be positive"
            ));
        }
        let same = |a: f64, b: f64| (a - b).abs() <= SAME_TIME_REL * h_s;
        if !same(t_s, self.now.t_s) {
            return Err(format!(
                "doStep at t = {t_s} s, but the FMU is at t = {} s (no rollback)",
                self.now.t_s
            ));
        }
        let target = t_s + h_s;
        let held = self.held(inputs);
        if held != self.segment.inputs || self.segment.samples.is_empty() {
            if !self.segment.samples.is_empty() {
                self.last_segment_s = Some(self.now.t_s - self.segment.start.t_s);
            }
            self.segment = Segment::new(self.now.clone(), held, h_s);
        }
        let found = |seg: &Segment| seg.samples.iter().position(|p| same(p.t_s, target));
        let k = match found(&self.segment) {
            Some(k) => k,
            None => {
                let covered = self.segment.samples.last().is_some_and(|p| p.t_s > target);
                if covered {
                    self.segment.off_grid += 1;
                }
                if self.segment.off_grid > MAX_REGRIDS {
                    // Irregular steps: this one on its own, from here.
                    let mut segment =
                        Segment::new(self.now.clone(), self.segment.inputs.clone(), h_s);
                    segment.off_grid = self.segment.off_grid;
                    self.segment = segment;
                    self.integrate(target, h_s, target)?;
                } else {
                    self.segment.grid_s = self.segment.grid_s.min(h_s);
                    let horizon = self.horizon(target, h_s);
                    self.integrate(target, self.segment.grid_s, horizon)?;
                }
                found(&self.segment).ok_or_else(|| {
                    let end = self.segment.samples.last().map_or(t_s, |p| p.t_s);
                    format!(
                        "the run stopped at t = {end} s (an event of the file's logic, such as \
                         an accumulator limit, ends it) before the end of the step, t = {target} s"
                    )
                })?
            }
        };
        let mut point = self.segment.samples[k].clone();
        point.t_s = target;
        self.now = point;
        Ok(())
    }

    /// How far to integrate the segment for a step to `target`: twice the segment's length
    /// so far, and at least the look-ahead (the first segment: to the stop time, or
    /// [`LOOKAHEAD_STEPS`] steps without one; a later one: twice the previous segment's length,
    /// so inputs that change at every step cost a step or two each), never past the stop time.
    fn horizon(&self, target: f64, h_s: f64) -> f64 {
        let t0 = self.segment.start.t_s;
        let grid = self.segment.grid_s;
        let ahead = match (self.last_segment_s, self.stop_s) {
            (Some(previous), _) => (2.0 * previous).max(h_s),
            (None, Some(_)) => f64::INFINITY,
            (None, None) => LOOKAHEAD_STEPS * h_s,
        };
        let end = t0 + (2.0 * (target - t0)).max(ahead);
        let horizon = match self.stop_s {
            Some(stop) if stop >= target - SAME_TIME_REL * h_s => end.min(stop),
            _ => end,
        };
        horizon.min(target + MAX_SAMPLES * grid).max(target)
    }

    /// Integrates the segment from its start to `horizon`, sampling at `target` and on the
    /// grid of `h_s` after it.
    fn integrate(&mut self, target: f64, h_s: f64, horizon: f64) -> Result<(), String> {
        let start = &self.segment.start;
        let mut times = vec![target];
        let k0 = (target / h_s).round();
        let mut k = 1.0;
        loop {
            let t = (k0 + k) * h_s;
            if t > horizon - SAME_TIME_REL * h_s {
                break;
            }
            times.push(t);
            k += 1.0;
        }
        if horizon > target + SAME_TIME_REL * h_s {
            times.push(horizon);
        }
        let held = Held {
            inner: self.model.scenario(),
            inputs: &self.segment.inputs,
        };
        let coupled = Coupled::new(self.model.assembly(), &held);
        let initial = InitialState {
            t_s: start.t_s,
            x: start.x.clone(),
            mode: start.mode.clone(),
        };
        let run = coupled_sim::simulate(&coupled, &initial, horizon, &times, &self.config)
            .map_err(|e| e.to_string())?;
        self.segment.samples = run
            .samples
            .into_iter()
            .map(|s| Point {
                t_s: s.t_s,
                x: s.x,
                mode: s.mode,
            })
            .collect();
        Ok(())
    }
}
