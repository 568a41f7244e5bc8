//! The command line (`famsim run`, `muscle`, `sweep`, `merge`, `fmu`, `system`, `kinds`, `blocks`): argument
//! parsing, dispatch to the commands, and the exit status of each failure (module `error`).
//! The `famsim` binary is [`main`].

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::error::CliError;
use crate::{blocks, error, export, fit, fmu, muscle, optimize, output, run, scenario, sweep};

/// famsim: fluidic artificial muscles, their electrohydraulic supply and the robots they drive.
#[derive(Debug, Parser)]
#[command(name = "famsim", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run one scenario file (TOML or JSON) and write trajectory.csv, summary.json,
    /// summary.txt and traces.svg.
    Run {
        /// The scenario file, e.g. data/scenarios/supply_continuous.toml.
        scenario: PathBuf,
        /// Output directory (default: famsim-out/SCENARIO_STEM).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// A muscle's blocked force, free strain and threshold pressure, and its force-strain
    /// curves (muscle.json, force_strain.csv, force_strain.svg).
    Muscle {
        /// A muscle parameter file, e.g. data/params/table3_fam.json.
        params: PathBuf,
        /// Gauge pressures in kPa, comma-separated (default: 200,400,600).
        #[arg(
            long = "pressure-kpa",
            value_delimiter = ',',
            allow_negative_numbers = true
        )]
        pressure_kpa: Vec<f64>,
        /// Output directory (default: famsim-out/PARAMS_STEM).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Fit a muscle's parameters to quasi-static measurements (fitted_params.json, fit.json,
    /// fit.txt, residuals.csv, residuals.svg).
    Fit {
        /// The measurements: a CSV whose header states the units, e.g.
        /// data/measurements/table3_fam_synthetic.csv.
        data: PathBuf,
        /// The muscle parameter file with the geometry and the start values.
        #[arg(long)]
        params: PathBuf,
        /// The parameters to fit, comma-separated: gamma_f, k_eps, f_s, f_k, x_dot_s,
        /// modulus, thickness, prestrain.
        #[arg(long = "fit")]
        fit: String,
        /// The contact-surface reading of eq. 14 for friction: fibre_crossing or lateral
        /// (default: the parameter file's).
        #[arg(long = "contact-surface", value_parser = parse_contact_surface)]
        contact_surface: Option<fam_model::ContactSurface>,
        /// Output directory (default: famsim-out/DATA_STEM).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run a grid over scenario parameters named by their path, in parallel.
    Sweep {
        /// The sweep spec, e.g. data/scenarios/sweep_supply_displacement.toml.
        spec: PathBuf,
        /// Run only the K-th of N slices of the grid (1-based), e.g. --shard 2/8.
        #[arg(long)]
        shard: Option<sweep::Shard>,
        /// Output directory (default: famsim-out/SPEC_STEM, or SPEC_STEM-shard-K-of-N).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Join the shard directories of one sweep into the table an unsharded run writes.
    Merge {
        /// Output directory of the merged sweep.
        #[arg(long)]
        out: PathBuf,
        /// The shard output directories, in any order.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
    },
    /// Find the design variables (scenario numbers by path, within bounds) that maximise or
    /// minimise a metric under constraints: a parallel start grid, then COBYLA.
    Optimize {
        /// The optimisation spec, e.g. data/scenarios/optimize/robot_alpha.toml.
        spec: PathBuf,
        /// Output directory (default: famsim-out/SPEC_STEM).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Export an FMI 2.0 FMU: a co-simulation FMU of a system file, or (--muscle) a
    /// model-exchange FMU of one muscle parameter file.
    Fmu {
        /// A `kind = "system"` file, e.g. data/scenarios/systems/supply_continuous.toml, or with
        /// --muscle a muscle parameter file, e.g. data/params/table3_fam.json.
        file: PathBuf,
        /// The FMU to write, NAME.fmu (NAME, a C identifier, is its model identifier).
        #[arg(long)]
        out: PathBuf,
        /// FILE is a muscle parameter file: a model-exchange FMU of the muscle.
        #[arg(long)]
        muscle: bool,
        /// An externally driven input (`block.signal`, e.g. motor.voltage) the FMU takes as an
        /// input; repeatable.
        #[arg(long = "input")]
        inputs: Vec<String>,
        /// A recorded signal or ledger term (`ledger.block.term`) to output (default: all of
        /// them); repeatable.
        #[arg(long = "output")]
        outputs: Vec<String>,
        /// The FMU library to pack (default: libfamsim_fmu.so beside this executable).
        #[arg(long)]
        library: Option<PathBuf>,
    },
    /// Write a scenario of a built-in kind (supply, climbing_robot, tracking) as the equivalent
    /// `kind = "system"` file, to edit and extend block by block.
    System {
        /// The scenario file, e.g. data/scenarios/climbing_robot.toml.
        scenario: PathBuf,
        /// The system file to write, a new NAME.toml or NAME.json.
        #[arg(long)]
        out: PathBuf,
    },
    /// List the scenario kinds.
    Kinds,
    /// List the block types of `kind = "system"` files, or describe one (equation, signals
    /// with units, parameters with ranges).
    Blocks {
        /// A block type, e.g. muscle.
        block_type: Option<String>,
    },
}

/// Parses the arguments, runs the command and returns its exit status (0 success, 2 bad input,
/// 3 valid input the model cannot run, 1 an output that cannot be written).
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => e.exit(),
        Err(e) => {
            // A usage error is bad input (exit 2), as one line like every other error.
            let text = e.to_string();
            let lines: Vec<&str> = text
                .lines()
                .map(str::trim)
                .filter(|l| !(l.is_empty() || l.starts_with("Usage:") || l.starts_with("For more")))
                .collect();
            let line = lines.join(" ");
            eprintln!(
                "error: {}",
                error::tidy(line.strip_prefix("error: ").unwrap_or(&line))
            );
            return ExitCode::from(2);
        }
    };
    match dispatch(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

/// `fibre_crossing` or `lateral`, as a parameter file writes the contact surface.
fn parse_contact_surface(text: &str) -> Result<fam_model::ContactSurface, String> {
    match text {
        "fibre_crossing" => Ok(fam_model::ContactSurface::FibreCrossing),
        "lateral" => Ok(fam_model::ContactSurface::Lateral),
        _ => Err(format!(
            "`{text}` is not a contact surface: fibre_crossing or lateral"
        )),
    }
}

fn dispatch(command: Command) -> Result<(), CliError> {
    let out = match &command {
        Command::Run { out, .. }
        | Command::Muscle { out, .. }
        | Command::Fit { out, .. }
        | Command::Sweep { out, .. }
        | Command::Optimize { out, .. } => out.as_deref(),
        Command::Merge { out, .. } => Some(out.as_path()),
        Command::Kinds | Command::Blocks { .. } | Command::Fmu { .. } | Command::System { .. } => {
            None
        }
    };
    if let Some(out) = out {
        output::check_out(out)?;
    }
    match command {
        Command::Run { scenario, out } => run::main(&scenario, out.as_deref()),
        Command::Muscle {
            params,
            pressure_kpa,
            out,
        } => muscle::main(&params, &pressure_kpa, out.as_deref()),
        Command::Fit {
            data,
            params,
            fit,
            contact_surface,
            out,
        } => fit::main(&data, &params, &fit, contact_surface, out.as_deref()),
        Command::Sweep { spec, shard, out } => sweep::main(&spec, shard, out.as_deref()),
        Command::Merge { out, shards } => sweep::merge(&shards, &out),
        Command::Optimize { spec, out } => optimize::main(&spec, out.as_deref()),
        Command::Blocks { block_type } => blocks::main(block_type.as_deref()),
        Command::System { scenario, out } => export::main(&scenario, &out),
        Command::Fmu {
            file,
            out,
            muscle,
            inputs,
            outputs,
            library,
        } => fmu::main(&fmu::Request {
            file,
            out,
            muscle,
            inputs,
            outputs,
            library,
        }),
        Command::Kinds => {
            for kind in scenario::KINDS {
                sayln!("{:16} {}", kind.name, kind.about);
            }
            Ok(())
        }
    }
}
