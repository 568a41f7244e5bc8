//! `cargo xtask figures`: the registry of dissertation figures and the pipeline that runs them.
//!
//! # Adding a figure
//!
//! One `fn` in `ch<N>.rs` (declare the module below once per chapter) plus one line in [`ALL`]:
//!
//! ```ignore
//! Figure { id: "fig08", caption: "Blocked force vs. contraction", run: ch2::fig08 },
//! ```
//!
//! The function receives a [`FigureCtx`] (see its docs), calls only public APIs of the library
//! crates, and records its inputs, tables and validation values through the context.
//!
//! # Output contract
//!
//! - `data/figures/<id>/<table>.csv`: header cells `name[unit]`, numbers in Rust's `{:e}`
//!   format (shortest round-trip), all finite, `\n` line ends.
//! - `data/figures/<id>/<table>.svg`: a line plot of the table (x = first column), one
//!   lettered panel per unit (module `plot`).
//! - `data/figures/<id>/<drawing>.svg` and `<listing>.csv`: schematics drawn from the model
//!   (module `schematics`): an SVG (manifest `drawings`) and text listings such as a wire list
//!   (manifest `listings`: `{file, columns, n_rows}`; header of snake-case names, cells of
//!   text without commas or quotes). Both keys are omitted from entries that have none.
//! - `data/figures/manifest.json`: `{"format", "figures": {id: {caption, resolution, inputs,
//!   stats, tables: {name: {file, plot, columns: [{name, unit}], n_rows}}, values: {name:
//!   {unit, value}}, notes}}}`. Sorted keys, pretty-printed, trailing newline, no timestamps,
//!   hostnames or absolute paths: re-running gives identical bytes.
//! - `data/figures/README.md`: the gallery (module `gallery`), rendered from the manifest and
//!   `data/reproduction.json` only: in dissertation order each figure's id, caption, input
//!   names (parameter files recorded by `inputs::load_params` linked as `../params/<file>`),
//!   plots (`![..](figNN/table.svg)`) and CSV links, notes; then the reproduction table with
//!   every miss marked `✗ does not hold`. Deterministic like the manifest. Quick runs write it
//!   into the quick directory; `--only` renders it from the merged manifest, so it always
//!   lists every figure.
//!
//! # Modes
//!
//! - `figures`: runs all figures (in parallel, with rayon) into `data/figures/`, rewrites the
//!   manifest from scratch and deletes `figNN/` directories of figures no longer registered.
//! - `--only ID` (repeatable): runs only those figures; each one's directory is cleared and
//!   rewritten, and only their manifest entries are replaced (all others are kept).
//! - `--quick`: every figure function sees `ctx.quick == true` and picks a cheap resolution.
//!   Output goes to `target/figures-quick/` (same layout), never to `data/`, so the committed
//!   data is always full resolution (`"resolution": "full"` in every entry).
//! - `--check`: regenerates the selected figures into a fresh `target/figures-check/` at the
//!   requested resolution and compares them with `data/figures/`:
//!   - always (both resolutions): every selected figure has a committed entry with the same
//!     caption, the same tables with the same columns and units, the same input, stats and
//!     value names (values with the same units); the committed CSVs exist, have exactly
//!     these headers and `n_rows` rows of finite numbers, and no unlisted CSV lies next to
//!     them; without `--only`, the committed manifest lists no unregistered figure;
//!   - full resolution (`--check` alone): additionally the manifest entries are equal, with
//!     floating-point numbers (inputs, stats, values) compared within a relative tolerance of
//!     [`check::RTOL`] = 1e-9 and everything else (strings, integers, `n_rows`, notes)
//!     exactly, and every CSV number is within 1e-9 relative to itself or to the largest
//!     magnitude in its committed column (so values that should be 0 may be 1e-20);
//!   - quick resolution (`--quick --check`, what CI runs): numbers are not compared, because
//!     quick data is coarser by design. This verifies that every figure runs and still
//!     produces what the committed manifest promises.
//!
//!   - the gallery: in every mode (also `--quick` and `--only`) the committed
//!     `data/figures/README.md` must equal, byte for byte, the gallery rendered from the
//!     committed manifest and `data/reproduction.json` (so it is never stale or hand-edited;
//!     this needs no tolerance, because it depends only on committed files). At full
//!     resolution without `--only`, the gallery regenerated from the fresh data must also equal
//!     it byte for byte (its numbers have four significant digits, so noise within `RTOL` does
//!     not show). In quick mode the fresh gallery is only produced, into the scratch directory.
//!
//!   A missing `data/figures/manifest.json` counts as an empty one (so every registered figure
//!   is reported as missing). The scratch manifest stays in `target/figures-check/` for diffing.
//!
//!   Bit-exact comparison is avoided on purpose: libm and FMA differences between platforms
//!   move the last bits (rapier's `mul_add` deny-list is the cautionary tale).
//!
//! # Claims: `data/reproduction.json`
//!
//! A figure that checks a quantitative claim of the dissertation (reconstruction §3, `T1`…)
//! records it with [`FigureCtx::claim`]: id, paraphrased text, the dissertation's number and
//! the model's (either may be absent), unit, the criterion applied, the verdict (`holds`,
//! `does-not-hold`, `not-checkable`), whether anything was calibrated to it, and the parameter
//! basis. The runner gathers every figure's claims into `data/reproduction.json`
//! (`{"format", "claims": [...]}` sorted by the number in the id, deterministic; a claim id may
//! be recorded by one figure only). `--only` replaces only the claims of the selected figures;
//! quick runs write `target/figures-quick/reproduction.json`. `--check` compares the claims of
//! the selected figures with the committed file: ids, figures, texts and units exactly; at full
//! resolution also criteria, verdicts, flags and numbers (within [`check::RTOL`]); without
//! `--only`, the committed file must hold no claim of an unregistered figure.
//!
//! Every error message starts with the figure id; the exit status is non-zero. A one-line
//! summary per figure (tables, rows, simulations run, wall time) goes to stderr, then a total.
//! While figures run, progress bars (figures done; each [`FigureCtx::sweep`]'s points) are
//! drawn on stderr only if it is a terminal; in CI and pipes they are hidden.

mod bounds;
mod ch2;
mod ch2_robot;
mod ch3;
mod ch4;
mod check;
mod ctx;
mod examples;
mod gallery;
mod heatmap;
mod inputs;
mod manifest;
mod plot;
mod reader;
mod schematics;
mod status;
#[cfg(test)]
mod svg_fit;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use ctx::FigureOutput;
pub(crate) use ctx::{Claim, FigureCtx};
pub(crate) use inputs::{Edit, read_param_text};
pub(crate) use manifest::{ClaimEntry, Verdict, claim_order, read_reproduction};
use manifest::{Manifest, Reproduction};

use crate::XtaskError;

/// One dissertation figure: its data directory name, caption and generating function.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Figure {
    /// `figNN`, the dissertation's figure number with two digits (`"fig08"`); also the name
    /// of its directory under `data/figures/`.
    pub(crate) id: &'static str,
    /// The dissertation's caption (shortened if long).
    pub(crate) caption: &'static str,
    /// Generates the figure's data through the context.
    pub(crate) run: fn(&mut FigureCtx) -> Result<(), XtaskError>,
}

/// Every figure, in dissertation order (ids strictly increasing; checked by
/// [`validate_registry`] and a test), then the examples beyond the dissertation (`exNN`,
/// module `examples`). Adding a figure is one line here plus one `fn`.
pub(crate) const ALL: &[Figure] = &[
    Figure {
        id: "fig02",
        caption: "Schematic: the climbing robot's electrohydraulic system (motor, pump, accumulator, relief, line, active muscle pair on Hoeken legs, body), drawn from the assembled robot model's wiring",
        run: schematics::fig02,
    },
    Figure {
        id: "fig03",
        caption: "Schematic: the Hoeken leg linkage at six crank angles from rest to the upper stop, with the claw path (leg of data/params/hoeken_leg.json)",
        run: schematics::fig03,
    },
    Figure {
        id: "fig04",
        caption: "Body height and contraction over the first climbing step of the calibrated robot (8 V, 689 kPa; model trace: the measured curve is not in the seed)",
        run: ch2_robot::fig04,
    },
    Figure {
        id: "fig05",
        caption: "Motor current, speed and accumulator pressure from switch-on at 8 V against the charged accumulator (start-up spike and settling; model trace; the measured curve is not available in the seed)",
        run: ch2::fig05,
    },
    Figure {
        id: "fig06",
        caption: "Three-step run: (a) body height, (b) contraction of both leg pairs, (c) accumulator minus operating pressure and the line loss, (d) motor speed and current",
        run: ch2_robot::fig06,
    },
    Figure {
        id: "fig07",
        caption: "System efficiency (eq. 33) against the number of steps, and the rise of each step",
        run: ch2_robot::fig07,
    },
    Figure {
        id: "fig08",
        caption: "Quasi-static actuator efficiency vs. contraction for initial braid angles of 5-40 deg: ideal and non-ideal FAM (Table 3 muscle, 689 kPa)",
        run: ch2::fig08,
    },
    Figure {
        id: "fig09",
        caption: "(a) System efficiency and (b) average velocity vs. initial braid angle (25-40 deg) for robot masses of 1-5 kg",
        run: ch2_robot::fig09,
    },
    Figure {
        id: "fig10",
        caption: "(a) System efficiency and (b) average velocity vs. initial braid angle for operating pressures of 500-1000 kPa",
        run: ch2_robot::fig10,
    },
    Figure {
        id: "fig11",
        caption: "(a) System efficiency and (b) average velocity vs. initial braid angle for supply voltages of 5-10 V",
        run: ch2_robot::fig11,
    },
    Figure {
        id: "fig12",
        caption: "Quasi-static actuator efficiency vs. contraction for braid radii of 1.5-6.5 mm: ideal and non-ideal FAM (Table 3 muscle, 689 kPa)",
        run: ch2::fig12,
    },
    Figure {
        id: "fig13",
        caption: "(a) System efficiency and (b) average velocity vs. initial braid radius (2.5-5 mm) for robot masses of 1-5 kg",
        run: ch2_robot::fig13,
    },
    Figure {
        id: "fig14",
        caption: "(a) System efficiency and (b) average velocity vs. initial braid radius for operating pressures of 500-1000 kPa",
        run: ch2_robot::fig14,
    },
    Figure {
        id: "fig15",
        caption: "(a) System efficiency and (b) average velocity vs. initial braid radius for supply voltages of 5-10 V",
        run: ch2_robot::fig15,
    },
    Figure {
        id: "fig16",
        caption: "(a) System efficiency and (b) average velocity vs. pump displacement (0.01-0.1 cm^3/rev) for robot masses of 1-5 kg",
        run: ch2_robot::fig16,
    },
    Figure {
        id: "fig17",
        caption: "(a) System efficiency and (b) average velocity vs. pump displacement for operating pressures of 500-1000 kPa",
        run: ch2_robot::fig17,
    },
    Figure {
        id: "fig18",
        caption: "(a) System efficiency and (b) average velocity vs. pump displacement for supply voltages of 5-10 V",
        run: ch2_robot::fig18,
    },
    Figure {
        id: "fig19",
        caption: "System efficiency maps over initial braid radius and angle for 1, 3 and 5 kg at 500 and 750 kPa (one table per panel)",
        run: ch2_robot::fig19,
    },
    Figure {
        id: "fig20",
        caption: "Schematic: hydraulics of (a) the SEMU and (b) the PVR bundle, each behind one throttle valve",
        run: schematics::fig20,
    },
    Figure {
        id: "fig21",
        caption: "PVR bundle (LTPMU and HTPMU) at staged pressures: below threshold, HTPMU above threshold but below lag, at lag, above lag (model curves only)",
        run: ch3::fig21,
    },
    Figure {
        id: "fig22",
        caption: "Free strain vs. initial braid angle for bladder thicknesses of 0.5, 1, 2 and 3 mm in a 6 mm radius FAM at 250-500 kPa (elastic bladder model)",
        run: ch3::fig22,
    },
    Figure {
        id: "fig23",
        caption: "Free strain vs. initial braid angle at 450 kPa, r0 = 6 mm: ideal FAM and elastic (non-ideal) FAM with 2 and 3 mm bladders",
        run: ch3::fig23,
    },
    Figure {
        id: "fig24",
        caption: "Blocked force vs. initial braid angle at 450 kPa, r0 = 6 mm, for bladder thicknesses of 0.5-3 mm",
        run: ch3::fig24,
    },
    Figure {
        id: "fig25",
        caption: "PVR normalised force: (a) vs. strain at the source pressure, the HTPMU threshold and the lag pressure; (b) vs. normalised pressure, blocked; (c) vs. normalised pressure at 0.05 strain",
        run: ch3::fig25,
    },
    Figure {
        id: "fig26",
        caption: "Actuator efficiency over force-stroke space: (a) 2-MU PVR bundle, (b) SEMU with the same blocked force and free stroke at 450 kPa",
        run: ch3::fig26,
    },
    Figure {
        id: "fig27",
        caption: "PVR - SEMU efficiency difference over force-stroke space under (a) the slack-braid and (b) the contact-at-threshold reading of the lag regime, and across the HTPMU threshold line",
        run: ch3::fig27,
    },
    Figure {
        id: "fig28",
        caption: "PVR bundle force vs. strain at the source pressure, the HTPMU threshold pressure and the lag pressure",
        run: ch3::fig28,
    },
    Figure {
        id: "fig29",
        caption: "Constant-force actuation: applied pressure and volume consumed vs. displacement for PVR and SEMU at loads 1-3",
        run: ch3::fig29,
    },
    Figure {
        id: "fig30",
        caption: "Five-cycle inverse dynamics at constant low load and varying displacement: PVR vs. SEMU",
        run: ch3::fig30,
    },
    Figure {
        id: "fig31",
        caption: "Five-cycle inverse dynamics at constant low displacement and varying load: PVR vs. SEMU",
        run: ch3::fig31,
    },
    Figure {
        id: "fig32",
        caption: "Case-study load and displacement selection points in the force-stroke plane",
        run: ch3::fig32,
    },
    Figure {
        id: "fig33",
        caption: "Mission efficiency vs. percentage of cycles at higher load or displacement: PVR vs. SEMU",
        run: ch3::fig33,
    },
    Figure {
        id: "fig34",
        caption: "Schematic: (a) SEMU and (b) AVR bundle arrangement on the hanging load",
        run: schematics::fig34,
    },
    Figure {
        id: "fig35",
        caption: "Normalised force vs. strain of the SEMU and of every AVR recruitment level at the 450 kPa source pressure",
        run: ch4::fig35,
    },
    Figure {
        id: "fig36",
        caption: "Schematic: hydraulic flow diagrams, (a) SEMU with one valve, (b) AVR bundle with one valve per motor unit",
        run: schematics::fig36,
    },
    Figure {
        id: "fig37",
        caption: "Schematic: electrohydraulic system with continuous pump operation (motor, pump, relief, accumulator, valve, FAM, mass)",
        run: schematics::fig37,
    },
    Figure {
        id: "fig38",
        caption: "Time response, SEMU, continuous pump operation: prescribed path at 0.25 Hz, x_max = 0.018 m, mg/F_bl = 0.24 (position, pressures, motor speed and current)",
        run: ch4::fig38,
    },
    Figure {
        id: "fig39",
        caption: "Time response, AVR bundle, continuous pump operation, same path and load",
        run: ch4::fig39,
    },
    Figure {
        id: "fig40",
        caption: "Schematic: electrohydraulic system with intermittent pump operation (pressure switch)",
        run: schematics::fig40,
    },
    Figure {
        id: "fig41",
        caption: "Time response, SEMU, intermittent pump operation, same path and load",
        run: ch4::fig41,
    },
    Figure {
        id: "fig42",
        caption: "Time response, AVR bundle, intermittent pump operation, same path and load",
        run: ch4::fig42,
    },
    Figure {
        id: "fig43",
        caption: "Bandwidth limits vs. strain amplitude with the limiting regions (flow, force, stroke), mg/F_bl = 0.24",
        run: ch4::fig43,
    },
    Figure {
        id: "fig44",
        caption: "Analytic steady-state solution against dynamic simulation (cycle efficiency vs. frequency, bandwidth), SEMU, mg/F_bl = 0.24",
        run: ch4::fig44,
    },
    Figure {
        id: "fig45",
        caption: "Operating limits of the SEMU and the AVR bundle in the strain-frequency plane, mg/F_bl = 0.24",
        run: ch4::fig45,
    },
    Figure {
        id: "fig46",
        caption: "(a) Maximum bandwidth and (b) cycle efficiency vs. pump displacement for three strains, mg/F_bl = 0.24",
        run: ch4::fig46,
    },
    Figure {
        id: "fig47",
        caption: "Efficiency and bandwidth map over strain amplitude and frequency: SEMU, continuous, mg/F_bl = 0.24 (with the variable-displacement map)",
        run: ch4::fig47,
    },
    Figure {
        id: "fig48",
        caption: "Efficiency and bandwidth map: AVR bundle, continuous, mg/F_bl = 0.24 (with the variable-displacement map)",
        run: ch4::fig48,
    },
    Figure {
        id: "fig49",
        caption: "Efficiency and bandwidth map: SEMU, intermittent, mg/F_bl = 0.24",
        run: ch4::fig49,
    },
    Figure {
        id: "fig50",
        caption: "Efficiency and bandwidth map: AVR bundle, intermittent, mg/F_bl = 0.24",
        run: ch4::fig50,
    },
    Figure {
        id: "fig51",
        caption: "Efficiency and bandwidth maps at mg/F_bl = 0.54: SEMU and AVR, continuous, intermittent and variable displacement",
        run: ch4::fig51,
    },
    Figure {
        id: "fig52",
        caption: "Efficiency and bandwidth maps at mg/F_bl = 0.035: SEMU and AVR, continuous, intermittent and variable displacement",
        run: ch4::fig52,
    },
    Figure {
        id: "ex01",
        caption: "Beyond the dissertation: an antagonistic pair of Table 3 muscles on a revolute joint, each behind its own proportional pressure-control valve from one Table 3 supply, PD control around a co-contraction pressure, tracking +-20 deg at 0.5 Hz (data/scenarios/systems/antagonistic_joint.toml)",
        run: examples::ex01,
    },
];

/// Highest figure number in the dissertation.
pub(crate) const LAST_FIGURE: u32 = 52;
/// Where the examples beyond the dissertation (`exNN`) sort: after every figure.
const EXAMPLES_FROM: u32 = 100;

/// The flags of `cargo xtask figures`.
#[derive(Debug, Clone, PartialEq, Eq, clap::Args)]
pub(crate) struct Cli {
    /// Only this figure (repeatable; ID is figNN or exNN, e.g. fig08).
    #[arg(long, value_name = "ID", value_parser = figure_id)]
    pub(crate) only: Vec<String>,
    /// Cheap resolution, written to target/figures-quick/ (never to data/).
    #[arg(long)]
    pub(crate) quick: bool,
    /// Regenerate into target/figures-check/ and compare with data/figures/.
    #[arg(long)]
    pub(crate) check: bool,
}

/// `--only`'s value parser: `id` if it is well formed ([`check_id`]); whether it is
/// registered is checked by [`main`].
fn figure_id(id: &str) -> Result<String, String> {
    check_id(id).map(|_| id.to_owned())
}

impl Cli {
    /// The run options for a workspace at `root` whose cargo target directory is `target`.
    pub(crate) fn into_options(self, root: &Path, target: &Path) -> Options {
        Options {
            only: self.only,
            quick: self.quick,
            check: self.check,
            data_dir: root.join("data").join("figures"),
            quick_dir: target.join("figures-quick"),
            check_dir: target.join("figures-check"),
        }
    }
}

/// Everything [`main`] needs: the mode and the three directories.
#[derive(Debug, Clone)]
pub(crate) struct Options {
    /// Figures to run; empty means all.
    pub(crate) only: Vec<String>,
    /// Cheap resolution.
    pub(crate) quick: bool,
    /// Regenerate into `check_dir` and compare with `data_dir`.
    pub(crate) check: bool,
    /// The committed data, `data/figures/`.
    pub(crate) data_dir: PathBuf,
    /// Output of `--quick`, `target/figures-quick/`.
    pub(crate) quick_dir: PathBuf,
    /// Scratch output of `--check`, `target/figures-check/`.
    pub(crate) check_dir: PathBuf,
}

/// Runs `cargo xtask figures` with the figures of `registry` (normally [`ALL`]).
///
/// # Errors
/// [`XtaskError::Registry`] for a malformed registry, [`XtaskError::Usage`] for an unknown
/// `--only` id, [`XtaskError::Figures`] listing every failed figure, [`XtaskError::Check`]
/// listing every difference found by `--check`, or an I/O error.
pub(crate) fn main(registry: &[Figure], opts: &Options) -> Result<(), XtaskError> {
    validate_registry(registry)?;
    let selected: Vec<&Figure> = if opts.only.is_empty() {
        registry.iter().collect()
    } else {
        let mut selected = Vec::new();
        for id in &opts.only {
            match registry.iter().find(|f| f.id == id) {
                Some(f) if !selected.iter().any(|s: &&Figure| s.id == f.id) => selected.push(f),
                Some(_) => {}
                None => {
                    return Err(XtaskError::Usage(format!(
                        "--only {id}: no such figure registered"
                    )));
                }
            }
        }
        selected.sort_by_key(|f| f.id);
        selected
    };

    let out_dir = if opts.check {
        &opts.check_dir
    } else if opts.quick {
        &opts.quick_dir
    } else {
        &opts.data_dir
    };
    if opts.check && out_dir.exists() {
        std::fs::remove_dir_all(out_dir).map_err(XtaskError::io(out_dir))?;
    }
    std::fs::create_dir_all(out_dir).map_err(XtaskError::io(out_dir))?;

    let started = Instant::now();
    let progress = progress_target();
    let figures_bar = progress.add(ProgressBar::new(selected.len() as u64));
    figures_bar.set_style(
        ProgressStyle::with_template("{prefix:>6} {bar:30} {pos}/{len} figures {elapsed} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    figures_bar.set_prefix("all");
    let results: Vec<Result<FigureRun, XtaskError>> = selected
        .par_iter()
        .map(|fig| {
            let result = run_one(fig, out_dir, opts.quick, &progress, &[]);
            figures_bar.inc(1);
            figures_bar.set_message(fig.id);
            result
        })
        .collect();
    figures_bar.finish_and_clear();
    let mut n_simulations_total = 0;

    let manifest_path = out_dir.join("manifest.json");
    let mut manifest = if opts.only.is_empty() || opts.check {
        Manifest::default()
    } else {
        manifest::read_manifest(&manifest_path)?
    };
    let mut failures = Vec::new();
    let mut claims: Vec<ClaimEntry> = Vec::new();
    for (fig, result) in selected.iter().zip(results) {
        match result {
            Ok(FigureRun {
                output:
                    FigureOutput {
                        entry,
                        n_rows,
                        n_simulations,
                        claims: fig_claims,
                    },
                seconds,
            }) => {
                n_simulations_total += n_simulations;
                for claim in fig_claims {
                    if let Some(other) = claims.iter().find(|c| c.key() == claim.key()) {
                        failures.push(format!(
                            "{}: claim {} is already recorded by {}",
                            fig.id,
                            claim.key(),
                            other.figure
                        ));
                    } else {
                        claims.push(claim);
                    }
                }
                eprintln!(
                    "{}  {} table(s)  {n_rows} rows  {n_simulations} simulation(s)  {seconds:.2} s",
                    fig.id,
                    entry.tables.len() + entry.listings.len()
                );
                manifest.figures.insert(fig.id.to_owned(), entry);
            }
            Err(e) => failures.push(e.to_string()),
        }
    }
    if !failures.is_empty() {
        return Err(XtaskError::Figures(failures));
    }
    if opts.only.is_empty() && !opts.check {
        remove_stale_dirs(out_dir, registry)?;
    }
    manifest::write_manifest(&manifest_path, &manifest)?;
    let committed_reproduction_path = reproduction_path(&opts.data_dir);
    let reproduction_out = if out_dir == &opts.data_dir {
        committed_reproduction_path.clone()
    } else {
        out_dir.join("reproduction.json")
    };
    let mut reproduction = if opts.only.is_empty() || opts.check {
        Reproduction::default()
    } else {
        let mut kept = manifest::read_reproduction(&reproduction_out)?;
        kept.claims
            .retain(|c| !selected.iter().any(|f| f.id == c.figure));
        kept
    };
    reproduction.claims.extend(claims);
    for claim in &reproduction.claims {
        if reproduction
            .claims
            .iter()
            .filter(|c| c.key() == claim.key())
            .count()
            > 1
        {
            return Err(XtaskError::Invalid(format!(
                "claim {} is recorded by more than one figure",
                claim.key()
            )));
        }
    }
    manifest::write_reproduction(&reproduction_out, &reproduction)?;
    // The gallery: from the merged manifest and claims, so `--only` still lists every figure.
    gallery::write(out_dir, &manifest, &reproduction)?;
    eprintln!(
        "{} figure(s), {n_simulations_total} simulation(s) in {:.2} s, written to {}",
        selected.len(),
        started.elapsed().as_secs_f64(),
        out_dir.display()
    );

    if opts.check {
        let committed = manifest::read_manifest(&opts.data_dir.join("manifest.json"))?;
        let ids: Vec<&str> = selected.iter().map(|f| f.id).collect();
        let mut differences = check::compare(&check::Compare {
            ids: &ids,
            all: opts.only.is_empty(),
            quick: opts.quick,
            fresh: &manifest,
            fresh_dir: out_dir,
            committed: &committed,
            committed_dir: &opts.data_dir,
        });
        let committed_claims = manifest::read_reproduction(&committed_reproduction_path)?;
        differences.extend(check::compare_claims(
            &ids,
            opts.only.is_empty(),
            opts.quick,
            &reproduction,
            &committed_claims,
        ));
        // The committed gallery must be what the committed data renders to (any mode) and,
        // at full resolution over all figures, what the fresh data renders to.
        let committed_gallery = opts.data_dir.join(gallery::FILE);
        let stale = gallery::compare(
            "gallery",
            &gallery::render(&committed, &committed_claims),
            &committed_gallery,
            "run `cargo xtask figures` (or `--only ID`) to regenerate it",
        );
        if stale.is_empty() && opts.only.is_empty() && !opts.quick {
            differences.extend(gallery::compare(
                "gallery (regenerated)",
                &gallery::render(&manifest, &reproduction),
                &committed_gallery,
                "run `cargo xtask figures` and commit data/figures",
            ));
        }
        differences.extend(stale);
        if !differences.is_empty() {
            return Err(XtaskError::Check(differences));
        }
        eprintln!("check passed: {} figure(s) match data/figures", ids.len());
    }
    Ok(())
}

/// What one figure run produced, and its wall time.
struct FigureRun {
    output: FigureOutput,
    /// Wall time of the figure function and its writes \[s\].
    seconds: f64,
}

/// Progress bars on stderr if it is a terminal, else nowhere (CI logs and pipes stay clean).
fn progress_target() -> MultiProgress {
    let target = if std::io::stderr().is_terminal() {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    };
    MultiProgress::with_draw_target(target)
}

/// Runs one figure into `<out_dir>/<id>/` (cleared first) with `edits` applied to the
/// parameter files it reads; errors are prefixed with the id.
fn run_one(
    fig: &Figure,
    out_dir: &Path,
    quick: bool,
    progress: &MultiProgress,
    edits: &[Edit],
) -> Result<FigureRun, XtaskError> {
    let wrap = |e: XtaskError| XtaskError::Figure {
        id: fig.id,
        source: Box::new(e),
    };
    let start = Instant::now();
    let dir = out_dir.join(fig.id);
    if dir.exists() {
        std::fs::remove_dir_all(&dir)
            .map_err(XtaskError::io(&dir))
            .map_err(wrap)?;
    }
    std::fs::create_dir_all(&dir)
        .map_err(XtaskError::io(&dir))
        .map_err(wrap)?;
    let mut ctx = FigureCtx::new(fig.id, fig.caption, dir, quick)
        .with_progress(progress.clone())
        .with_edits(edits.to_vec());
    (fig.run)(&mut ctx).map_err(wrap)?;
    let output = ctx.finish().map_err(wrap)?;
    Ok(FigureRun {
        output,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// One figure's claims and the parameter files it read, for `cargo xtask sensitivity`.
#[derive(Debug, Clone)]
pub(crate) struct Evaluated {
    /// The claims the figure recorded.
    pub(crate) claims: Vec<ClaimEntry>,
    /// The `data/params/` files it read (inputs recorded by [`inputs::load_params`]).
    pub(crate) files: Vec<String>,
}

/// Runs figure `fig` into `<out_dir>/<id>/` at the quick or full resolution with `edits`
/// applied to the parameter files it reads, without progress bars.
///
/// # Errors
/// The figure's error, prefixed with its id.
pub(crate) fn evaluate(
    fig: &Figure,
    out_dir: &Path,
    quick: bool,
    edits: &[Edit],
) -> Result<Evaluated, XtaskError> {
    let hidden = MultiProgress::with_draw_target(ProgressDrawTarget::hidden());
    let run = run_one(fig, out_dir, quick, &hidden, edits)?;
    let mut files: Vec<String> = run
        .output
        .entry
        .inputs
        .values()
        .filter_map(inputs::param_file)
        .map(str::to_owned)
        .collect();
    files.sort();
    files.dedup();
    Ok(Evaluated {
        claims: run.output.claims,
        files,
    })
}

/// `data/reproduction.json`, next to the committed `data/figures/` directory.
fn reproduction_path(data_dir: &Path) -> PathBuf {
    data_dir
        .parent()
        .unwrap_or(data_dir)
        .join("reproduction.json")
}

/// Deletes `figNN/` directories in `out_dir` whose figure is not in `registry`.
fn remove_stale_dirs(out_dir: &Path, registry: &[Figure]) -> Result<(), XtaskError> {
    let entries = std::fs::read_dir(out_dir).map_err(XtaskError::io(out_dir))?;
    for entry in entries {
        let entry = entry.map_err(XtaskError::io(out_dir))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let path = entry.path();
        if path.is_dir() && check_id(&name).is_ok() && !registry.iter().any(|f| f.id == name) {
            std::fs::remove_dir_all(&path).map_err(XtaskError::io(&path))?;
            eprintln!("{name}: removed (no longer registered)");
        }
    }
    Ok(())
}

/// `Ok` if `id` is `figNN` with `01 <= NN <= LAST_FIGURE`, else the reason.
pub(crate) fn check_id(id: &str) -> Result<u32, String> {
    let two_digits = |prefix: &str| {
        id.strip_prefix(prefix)
            .filter(|d| d.len() == 2 && d.bytes().all(|b| b.is_ascii_digit()))
            .and_then(|d| d.parse::<u32>().ok())
    };
    match (two_digits("fig"), two_digits("ex")) {
        (Some(n), _) if (1..=LAST_FIGURE).contains(&n) => Ok(n),
        (Some(n), _) => Err(format!("figure number {n} outside 01..={LAST_FIGURE}")),
        (None, Some(n)) if n >= 1 => Ok(EXAMPLES_FROM + n),
        _ => Err(
            "ids are `figNN` (a dissertation figure) or `exNN` (an example beyond it) with two \
             digits, e.g. `fig08`, `ex01`"
                .to_owned(),
        ),
    }
}

/// Checks a registry: ids well formed, unique and in dissertation (increasing) order,
/// captions non-empty.
///
/// # Errors
/// [`XtaskError::Registry`] listing every problem.
pub(crate) fn validate_registry(registry: &[Figure]) -> Result<(), XtaskError> {
    let mut problems = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    let mut previous: Option<(&str, u32)> = None;
    for fig in registry {
        match check_id(fig.id) {
            Ok(n) => {
                if !seen.insert(fig.id) {
                    problems.push(format!("{}: registered twice", fig.id));
                } else if let Some((prev, m)) = previous.filter(|&(_, m)| m > n) {
                    problems.push(format!(
                        "{}: listed after {prev} (fig{m:02}); keep dissertation order",
                        fig.id
                    ));
                }
                previous = Some((fig.id, n));
            }
            Err(why) => problems.push(format!("{}: {why}", fig.id)),
        }
        if fig.caption.trim().is_empty() {
            problems.push(format!("{}: empty caption", fig.id));
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(XtaskError::Registry(problems))
    }
}

/// A fresh, empty scratch directory for a test, unique per process and `name`.
#[cfg(test)]
pub(crate) fn test_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("famsim-xtask-{}-{name}", std::process::id()));
    if dir.exists() {
        let _ = std::fs::remove_dir_all(&dir);
    }
    let _ = std::fs::create_dir_all(&dir);
    dir
}

#[cfg(test)]
mod tests;
