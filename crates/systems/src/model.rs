//! [`SystemModel`] as a [`Model`]: its run, its recorded columns and its ledger per block and
//! per loss channel.
//!
//! # Ledger
//!
//! `energy_in` is the input energy of the `[ledger] input` blocks (default: the source types,
//! the DC motor's electrical input). The terms are every block's loss channels
//! (`block.channel`), its gain channels as negative terms (the part of a muscle's conversion
//! that its corrected law gives back, `block.conversion_gain`), the stored-energy change and event losses of every block with states
//! (`block.stored_change`, `block.event_loss`), and the output energy of the `[ledger]
//! delivered` blocks (`block.delivered`; default: the sink types); the residual is what they
//! leave unexplained. Because every block accounts for its energy and wires pass power
//! unchanged, the residual is integration error (and any power a file lets cross its boundary
//! without naming it).

use coupled_sim::components::AccumulatorLimits;
use coupled_sim::model::{checked, net_efficiency};
use coupled_sim::{
    Coupled, EndTime, LedgerEntry, Metric, Model, Run, RunSettings, Scenario, SimError,
};
use hybrid_ode::IntegratorConfig;
use hydraulics::AccumulatorLimit;
use sim_core::{ChannelKind, EvalError, ParamError, Signal};

use crate::definition::SystemDefinition;
use crate::intern;
use crate::system::{Source, SystemModel};

impl SystemModel {
    /// The integrator settings of a run of `coupled` (this model's [`Coupled`], under any
    /// scenario) at `rtol`, exactly as [`Model::simulate`] integrates it: the blocks' absolute
    /// tolerances (`rtol` times each state's typical magnitude) and the ledger's (`rtol` J). With
    /// [`SystemModel::initial_state`], for running the system through [`coupled_sim::simulate`]
    /// with other settings (another backend or linear solver) or another scenario (an FMU's
    /// inputs).
    pub fn config<S: Scenario>(&self, coupled: &Coupled<'_, S>, rtol: f64) -> IntegratorConfig {
        let model_atol: Vec<f64> = self.scales.iter().map(|s| rtol * s).collect();
        IntegratorConfig::new(rtol, coupled.atol(&model_atol, rtol))
    }

    /// One recorded row at `(t, x, mode)` (`x` the full coupled state).
    fn row(&self, t_s: f64, x: &[f64], mode: &[i32]) -> Result<Vec<f64>, EvalError> {
        let n = self.assembly.n_states();
        let mut external = vec![0.0; self.assembly.n_external()];
        self.scenario.external_inputs(t_s, mode, &mut external);
        let (inputs, outputs) = self.assembly.ports(t_s, &x[..n], &external)?;
        let mut row = Vec::with_capacity(self.columns.len());
        row.push(t_s);
        row.extend(self.sources.iter().map(|s| match *s {
            Source::State(k) => x[k],
            Source::Input(k) => inputs[k],
            Source::Output(k) => outputs[k],
        }));
        Ok(row)
    }

    /// The named ledger rows of a run's per-block `entries` (module docs).
    fn ledger_rows(&self, entries: &[LedgerEntry]) -> (Vec<(&'static str, f64)>, f64, f64) {
        let energy_in = self
            .energy_in
            .iter()
            .fold(0.0, |a, &b| a + entries[b].input_j);
        let delivered = self
            .delivered
            .iter()
            .fold(0.0, |a, &b| a + entries[b].output_j);
        let mut rows = vec![("energy_in", energy_in)];
        for (b, e) in entries.iter().enumerate() {
            for c in &e.channels {
                let sign = if c.kind == ChannelKind::Loss {
                    1.0
                } else if self.gains[b].contains(&c.name) {
                    -1.0
                } else {
                    continue;
                };
                let name = intern::name(&format!("{}.{}", e.block, c.name));
                rows.push((name, sign * c.energy_j));
            }
            if self.stateful[b] {
                rows.push((
                    intern::name(&format!("{}.stored_change", e.block)),
                    e.stored_change_j,
                ));
                rows.push((
                    intern::name(&format!("{}.event_loss", e.block)),
                    e.event_loss_j,
                ));
            }
        }
        for &b in &self.delivered {
            let e = &entries[b];
            rows.push((intern::name(&format!("{}.delivered", e.block)), e.output_j));
        }
        let explained: f64 = rows[1..].iter().map(|(_, v)| v).sum();
        rows.push(("residual", energy_in - explained));
        (rows, energy_in, delivered)
    }

    /// How the run ended: an accumulator limit's name, or `completed`.
    fn outcome(&self, final_mode: &[i32]) -> &'static str {
        for &slot in &self.limits {
            match AccumulatorLimits::limit(slot, final_mode) {
                AccumulatorLimit::Empty => return "accumulator_empty",
                AccumulatorLimit::Full => return "accumulator_full",
                AccumulatorLimit::Normal => {}
            }
        }
        "completed"
    }
}

/// The system as a [`Model`]: it runs for the time given; its metrics are the energy in, the
/// energy delivered, the efficiency net of storage (`useful / (energy in − Σ stored
/// change)`, the useful work being the `[cycle]` useful terms if given, else the energy
/// delivered; undefined when nothing was drawn; absent when the system has neither a
/// `[cycle]` nor a block that delivers; docs/DECISIONS.md), the end time and the
/// ledger's relative residual, and with `[cycle]` the cycle metrics of module `cycle`. The run is checked as every model's is
/// ([`coupled_sim::model::checked`]: the ledger closes, efficiencies lie in [0, 1]).
impl Model for SystemModel {
    type Params = SystemDefinition;

    fn build(params: &SystemDefinition) -> Result<SystemModel, SimError> {
        SystemModel::new(params).map_err(SimError::from)
    }

    fn columns(&self) -> &'static [Signal] {
        self.columns
    }

    fn main_traces(&self) -> &'static [&'static str] {
        self.main
    }

    fn end_time(&self) -> EndTime {
        EndTime::Given
    }

    fn simulate(&self, settings: &RunSettings) -> Result<Run, SimError> {
        let coupled = Coupled::new(&self.assembly, &self.scenario);
        let start = self.initial_state()?;
        let rtol = settings.rtol;
        let config = self.config(&coupled, rtol);
        // The cycle window's ends are sampled exactly (module `cycle`).
        let window = self.cycle.as_ref().map(|c| c.window());
        let mut times = settings.output_times_s.clone();
        if let Some((t_a, t_b)) = window {
            if t_b > settings.t_end_s {
                return Err(SimError::Param(ParamError::Inconsistent {
                    name: "cycle.measure_cycles",
                    value: t_b,
                    reason: format!(
                        "the measured cycles end at {t_b} s, after the run's end, run.t_end_s = {} s",
                        settings.t_end_s
                    ),
                }));
            }
            for t in [t_a, t_b] {
                if !times.contains(&t) {
                    let at = times.partition_point(|&s| s < t);
                    times.insert(at, t);
                }
            }
        }
        let mut trajectory =
            coupled_sim::simulate(&coupled, &start, settings.t_end_s, &times, &config)?;
        let mut cycle_metrics = Vec::new();
        if let (Some(cycle), Some((t_a, t_b))) = (&self.cycle, window) {
            let at = |t: f64| trajectory.samples.iter().find(|s| s.t_s == t);
            let ledger = match (at(t_a), at(t_b)) {
                (Some(a), Some(b)) if trajectory.final_t_s >= t_b => {
                    Some(coupled.ledger(&a.x, &b.x)?)
                }
                _ => None,
            };
            cycle_metrics = cycle.metrics(ledger.as_deref(), &self.energy_in);
            let asked = &settings.output_times_s;
            trajectory.samples.retain(|s| asked.contains(&s.t_s));
        }
        let rows = trajectory
            .samples
            .iter()
            .map(|s| self.row(s.t_s, &s.x, &s.mode))
            .collect::<Result<Vec<_>, EvalError>>()?;
        let entries = coupled.ledger(&start.x, &trajectory.final_x)?;
        let (ledger, energy_in, delivered) = self.ledger_rows(&entries);
        let residual = ledger.last().map_or(0.0, |r| r.1);
        let ratio = |a: f64, b: f64| if b != 0.0 { a / b } else { 0.0 };
        let stored_change: f64 = entries.iter().map(|e| e.stored_change_j).sum();
        let useful = self
            .cycle
            .as_ref()
            .map_or(delivered, |c| c.useful_j(&entries));
        // An efficiency needs a useful output: what leaves through a sink, or the `[cycle]`'s
        // useful terms. A system with neither (the climbing robot, whose work stays as the
        // body's potential energy) reports none rather than a 0 that would mean nothing.
        let mut metrics = Vec::new();
        if self.cycle.is_some() || !self.delivered.is_empty() {
            metrics.push(Metric::with(
                "efficiency",
                "-",
                net_efficiency(useful, energy_in, stored_change),
            ));
        }
        metrics.extend([
            Metric::new("energy_in", "J", energy_in),
            Metric::new("delivered", "J", delivered),
            Metric::new("end_time", "s", trajectory.final_t_s),
            Metric::new(
                "ledger_relative_residual",
                "-",
                ratio(residual, energy_in).abs(),
            ),
        ]);
        metrics.extend(cycle_metrics);
        checked(
            Run {
                rows,
                metrics,
                ledger,
                blocks: entries,
                outcome: self.outcome(&trajectory.final_mode),
                trajectory,
            },
            settings.rtol,
        )
    }
}
