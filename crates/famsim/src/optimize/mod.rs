//! `famsim optimize SPEC [--out DIR]`: the best design for a task (issue 21).
//!
//! A spec (TOML or JSON) names a scenario or system file, design variables (any non-integer
//! number of it by its path, as sweeps name them, with bounds), an objective (a metric of the
//! run's summary, or a weighted sum of them, to maximise or minimise) and constraints (a
//! metric `>= min` or `<= max`, or the run's `outcome`):
//!
//! ```toml
//! scenario = "figures/climbing_robot_1kg.toml"      # relative to the spec
//! [[variable]]
//! path = "fam.geometry.initial_braid_angle_rad"
//! lower = 0.4363323129985824                          # in the scenario's (SI) units
//! upper = 0.6981317007977318
//! start = 0.47123889803846897                         # optional, default the middle
//! [objective]
//! maximize = "efficiency"        # or minimize = "electrical_input", or { efficiency = 1.0, average_velocity = 2.0 }
//! [[constraint]]
//! metric = "average_velocity"
//! max = 0.007                    # or min = ...; `max:COLUMN` is a trajectory column's peak
//! [[constraint]]
//! outcome = "completed"
//! [search]
//! start_grid = 5                 # points per variable, run in parallel; 0: start at `start`
//! max_evaluations = 100          # COBYLA's budget
//! tolerance = 1e-4               # final trust radius, a fraction of each variable's range
//! ```
//!
//! The search (module `search`): the start, the start grid in parallel, then COBYLA from the
//! best point. A design is feasible when its run works, its objective is defined, and every
//! constraint holds to [`evaluate::FEASIBILITY_TOLERANCE`] of its bound; an undefined metric
//! or a failed run is an infeasible design with its reason, recorded in the history. The
//! optimum is the best feasible evaluation. Its run is repeated (the model is deterministic)
//! and written as `famsim run` writes it (`trajectory.csv`, `summary.json`, `summary.txt`,
//! `traces.svg`), beside `optimum.json`, `history.csv`, `convergence.svg` and `optimize.txt`
//! (module `report`), through the output folder rules of module `output`.
//!
//! Exit status as every command: 2 for a bad spec (naming its field), 3 when no evaluated
//! design is feasible (naming the constraints that are never met), 1 for an output failure.

mod evaluate;
mod report;
mod search;
mod spec;

use std::path::Path;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::error::CliError;
use crate::output::{self, Outputs};
use crate::run;

/// Runs the optimisation of `spec_file` and writes its result into `out` (default
/// `famsim-out/<spec stem>`).
///
/// # Errors
/// [`CliError::Input`] for a bad spec, [`CliError::Run`] if no evaluated design is feasible,
/// [`CliError::Io`] when writing.
pub(crate) fn main(spec_file: &Path, out: Option<&Path>) -> Result<(), CliError> {
    let started = Instant::now();
    let (outputs, text, runs) = outputs(spec_file, ProgressDrawTarget::stderr())?;
    let out = out.map_or_else(|| output::default_out(spec_file), Path::to_path_buf);
    outputs.commit(&out)?;
    say!("{text}");
    sayln!(
        "{runs} runs in {:.1} s, written to {}",
        started.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}

/// Runs the optimisation of `spec_file`, with its progress bar drawn on `progress` (hidden
/// where that is not a terminal), and returns the files `famsim optimize` writes, its text
/// report and the number of runs made.
///
/// # Errors
/// [`CliError::Input`] for a bad spec, [`CliError::Run`] if no evaluated design is feasible.
pub(crate) fn outputs(
    spec_file: &Path,
    progress: ProgressDrawTarget,
) -> Result<(Outputs, String, usize), CliError> {
    let spec = spec::load(spec_file)?;
    let grid = match spec.search.start_grid {
        0 | 1 => 0,
        g => g.pow(spec.variables.len() as u32),
    };
    // Drawn only on a terminal (indicatif hides it otherwise); the length is the most runs.
    let progress = ProgressBar::with_draw_target(
        Some((1 + grid + spec.search.max_evaluations) as u64),
        progress,
    );
    if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed}") {
        progress.set_style(style);
    }
    let found = search::run(&spec, &progress);
    progress.finish_and_clear();
    let found = found?;
    let Some(best) = found.best(&spec) else {
        return Err(report::infeasible(&spec, &found));
    };
    let optimum = &found.history[best];
    let (again, result) = evaluate::evaluate(&spec, optimum.values.clone(), optimum.phase)?;
    let Some(result) = result.filter(|_| again.objective == optimum.objective) else {
        return Err(CliError::run(
            &spec.file,
            "the optimum's run did not repeat exactly; the model is not deterministic here",
        ));
    };
    let at = spec.scenario.with_numbers(
        spec.variables
            .iter()
            .map(|v| v.path.as_str())
            .zip(optimum.values.iter().copied()),
    );
    let mut outputs = Outputs::default();
    run::add_run(&mut outputs, &at, &result)?;
    let text = report::add(&mut outputs, &spec, &found, best, &result)?;
    Ok((outputs, text, found.history.len() + 1))
}
