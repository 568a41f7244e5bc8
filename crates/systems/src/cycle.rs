//! Cycle metrics of a periodic system run (`[cycle]`), defined as docs/DECISIONS.md defines
//! every efficiency: shown only where the run defines it, otherwise undefined with the reason.
//!
//! The measured window is `[t_a, t_b]`, `t_a = settle_cycles T`, `t_b = t_a + measure_cycles T`
//! (states at both ends are sampled exactly: the two times are added to the output times and
//! dropped from the rows unless asked for; outputs are interpolated, so this does not change
//! the integration). From the per-block ledger between them:
//!
//! - `E_in`: the input energy of the `[ledger] input` blocks (the motor's electrical input);
//!   `W_u`: the sum of the `useful` terms (a power channel, e.g. the tracked load's
//!   `lift_work` $\int m g \max(\dot x, 0)\,dt$; a block's input or output energy);
//! - **periodic steady state**: the run reached `t_b` and
//!   $\sum_b |\Delta E_{stored,b}| \le f\,E_{in}$ over the window (`f` =
//!   `max_stored_change_fraction`, 1 % by default): no block's store pays for the output, so
//!   the energy in is what the cycles spent;
//! - `cycle_efficiency` $= W_u / E_{in}$ at periodic steady state, else undefined
//!   (`did_not_complete`, `no_periodic_steady_state`, `no_energy_in`);
//! - `net_cycle_efficiency` $= W_u / (E_{in} - \sum_b \Delta E_{stored,b})$ for every run that
//!   reached `t_b` (net of storage; a system file cannot say which part of a block's store is
//!   its output, so every stored energy counts, the load's potential energy too);
//! - `cycle_energy_in` and `cycle_useful_work`, per cycle \[J\].
//!
//! The useful terms are also the output of the whole run's `efficiency` (net of storage), in
//! place of the delivered energy of the sink blocks.
//!
//! For the Ch. IV case this is the built-in kind's cycle efficiency
//! (`coupled_sim::tracking::metrics`: lift work over electrical input after the settling
//! cycles), with its own test of periodicity: the built-in kind asks that the accumulator
//! lose at most 1 % of the cycle volume per cycle, a quantity only it knows.

use coupled_sim::model::net_efficiency;
use coupled_sim::{LedgerEntry, Metric, MetricValue, Undefined};
use sim_core::PowerChannel;

use crate::definition::{CycleDef, split_signal};
use crate::error::SystemError;

/// One term of the useful work.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Term {
    /// A power channel's energy, by block and channel index.
    Channel(usize, usize),
    /// A block's ledger input.
    Input(usize),
    /// A block's ledger output.
    Output(usize),
}

/// A checked `[cycle]`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Cycle {
    period_s: f64,
    settle: u32,
    measure: u32,
    useful: Vec<Term>,
    max_stored_change_fraction: f64,
}

/// What a block offers the useful work: its name and its power channels.
pub(crate) struct BlockTerms<'a> {
    pub(crate) name: &'a str,
    pub(crate) channels: &'static [PowerChannel],
}

impl Cycle {
    /// Checks `def` against the system's blocks.
    ///
    /// # Errors
    /// [`SystemError::Cycle`] for a number out of range, [`SystemError::UnknownSignal`] for a
    /// useful term naming no block or channel.
    pub(crate) fn new(def: &CycleDef, blocks: &[BlockTerms<'_>]) -> Result<Cycle, SystemError> {
        let bad = |field: &'static str, message: String| SystemError::Cycle { field, message };
        let period =
            sim_core::validate::within("period_s", def.period_s, sim_core::limits::DURATION_S)
                .map_err(|e| bad("period_s", e.to_string()))?;
        if def.measure_cycles == 0 {
            return Err(bad("measure_cycles", String::from("at least 1 period")));
        }
        if !(def.max_stored_change_fraction > 0.0 && def.max_stored_change_fraction <= 1.0) {
            return Err(bad(
                "max_stored_change_fraction",
                format!("{} is not in (0, 1]", def.max_stored_change_fraction),
            ));
        }
        if def.useful.is_empty() {
            return Err(bad(
                "useful",
                String::from("name at least one term, e.g. \"load.lift_work\""),
            ));
        }
        let useful = def
            .useful
            .iter()
            .enumerate()
            .map(|(i, text)| term(blocks, i, text))
            .collect::<Result<_, _>>()?;
        Ok(Cycle {
            period_s: period,
            settle: def.settle_cycles,
            measure: def.measure_cycles,
            useful,
            max_stored_change_fraction: def.max_stored_change_fraction,
        })
    }

    /// `(t_a, t_b)`, the measured window \[s\].
    pub(crate) fn window(&self) -> (f64, f64) {
        let t_a = self.period_s * f64::from(self.settle);
        (t_a, t_a + self.period_s * f64::from(self.measure))
    }

    /// The useful work in a per-block ledger \[J\].
    pub(crate) fn useful_j(&self, entries: &[LedgerEntry]) -> f64 {
        self.useful
            .iter()
            .map(|t| match *t {
                Term::Channel(b, c) => entries[b].channels[c].energy_j,
                Term::Input(b) => entries[b].input_j,
                Term::Output(b) => entries[b].output_j,
            })
            .sum()
    }

    /// The cycle metrics from the per-block ledger over the window (`None`: the run did not
    /// reach its end), `energy_in` the blocks whose input is the energy in.
    pub(crate) fn metrics(
        &self,
        window: Option<&[LedgerEntry]>,
        energy_in: &[usize],
    ) -> Vec<Metric> {
        let Some(entries) = window else {
            let undefined = MetricValue::Undefined(Undefined::DidNotComplete);
            return vec![
                Metric::with("cycle_efficiency", "-", undefined),
                Metric::with("net_cycle_efficiency", "-", undefined),
            ];
        };
        let e_in: f64 = energy_in.iter().map(|&b| entries[b].input_j).sum();
        let useful = self.useful_j(entries);
        let stored: f64 = entries.iter().map(|e| e.stored_change_j).sum();
        let moved: f64 = entries.iter().map(|e| e.stored_change_j.abs()).sum();
        let efficiency = if e_in <= 0.0 {
            MetricValue::Undefined(Undefined::NoEnergyIn)
        } else if moved > self.max_stored_change_fraction * e_in {
            MetricValue::Undefined(Undefined::NoPeriodicSteadyState)
        } else {
            MetricValue::Defined(useful / e_in)
        };
        let n = f64::from(self.measure);
        vec![
            Metric::with("cycle_efficiency", "-", efficiency),
            Metric::with(
                "net_cycle_efficiency",
                "-",
                net_efficiency(useful, e_in, stored),
            ),
            Metric::new("cycle_energy_in", "J", e_in / n),
            Metric::new("cycle_useful_work", "J", useful / n),
        ]
    }
}

/// The useful term `text` (`useful[index]`).
fn term(blocks: &[BlockTerms<'_>], index: usize, text: &str) -> Result<Term, SystemError> {
    let unknown = |reason: String| SystemError::UnknownSignal {
        place: format!("cycle.useful[{index}]"),
        text: text.to_owned(),
        reason,
    };
    let (block, name) = split_signal(text).ok_or_else(|| {
        unknown(String::from(
            "expected `block.channel`, `block.input` or `block.output`",
        ))
    })?;
    let b = blocks
        .iter()
        .position(|b| b.name == block)
        .ok_or_else(|| unknown(format!("no block is named `{block}`")))?;
    let channels = blocks[b].channels;
    if let Some(c) = channels.iter().position(|c| c.name == name) {
        return Ok(Term::Channel(b, c));
    }
    match name {
        "input" => Ok(Term::Input(b)),
        "output" => Ok(Term::Output(b)),
        _ => {
            let names: Vec<&str> = channels.iter().map(|c| c.name).collect();
            Err(unknown(format!(
                "block `{block}` has no such term; expected `input`, `output` or one of its power channels: {}",
                if names.is_empty() {
                    String::from("(none)")
                } else {
                    names.join(", ")
                }
            )))
        }
    }
}
