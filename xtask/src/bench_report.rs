//! `cargo xtask bench-report`: diffsol against CVODE at matched accuracy, and the wall time of a
//! full `cargo xtask figures`.
//!
//! xtask itself never links CVODE: the measurements come from the work-precision harness of
//! coupled-sim (`crates/coupled-sim/benches/work_precision.rs`), run as a subprocess with
//! `cargo bench -p coupled-sim --features cvode --bench work_precision`, which prints one JSON
//! document. Every backend is measured in that one process, so the ratios compare like with like.
//!
//! The ratio at matched accuracy: for every CVODE point (error e, time t), the other backend's
//! time at the same error, interpolated log-linearly on its work-precision curve (only where
//! its measured errors bracket e), divided by t. Each case reports the geometric mean and the
//! range of those ratios, and the ratio at equal tolerance at the tolerance its figure uses.
//!
//! Output: `data/bench/bench_report.json` (the harness's measurements plus the summary) and
//! `data/bench/bench_report.md` (the tables). Timings are machine- and load-dependent; the
//! files say on how many cores they were measured.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::XtaskError;

/// The flags of `cargo xtask bench-report`.
#[derive(Debug, Clone, PartialEq, Eq, clap::Args)]
pub(crate) struct Cli {
    /// Three tolerances and a short timing budget (a smoke run).
    #[arg(long)]
    quick: bool,
    /// Skip timing `cargo xtask figures --check`.
    #[arg(long)]
    no_figures: bool,
    /// Only this case of the harness (repeatable; all cases if none is given).
    #[arg(long = "case", value_name = "NAME")]
    cases: Vec<String>,
}

/// What the harness prints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Measurements {
    pub(crate) cvode: bool,
    pub(crate) quick: bool,
    pub(crate) cases: Vec<CaseMeasurements>,
}

/// One case's curves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct CaseMeasurements {
    pub(crate) name: String,
    pub(crate) figure_rtol: f64,
    pub(crate) n_states: usize,
    /// Of `n_states`, the quadratures (the energy ledger), kept out of the Newton system.
    #[serde(default)]
    pub(crate) n_quadratures: usize,
    pub(crate) reference: Reference,
    pub(crate) points: Vec<Point>,
}

/// The tight-tolerance reference of a case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Reference {
    pub(crate) backend: String,
    pub(crate) rtol: f64,
    pub(crate) final_t_s: Option<f64>,
    /// Scaled distance of CVODE's run at the reference tolerance from the reference.
    pub(crate) cvode_distance: Option<f64>,
}

/// One (backend, tolerance) run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Point {
    pub(crate) backend: String,
    pub(crate) rtol: f64,
    #[serde(default)]
    pub(crate) error: Option<f64>,
    #[serde(default)]
    pub(crate) time_median_s: Option<f64>,
    #[serde(default)]
    pub(crate) time_min_s: Option<f64>,
    #[serde(default)]
    pub(crate) runs: Option<usize>,
    #[serde(default)]
    pub(crate) stats: Option<PointStats>,
    #[serde(default)]
    pub(crate) failed: Option<String>,
}

/// Solver counters of a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct PointStats {
    pub(crate) n_steps: usize,
    pub(crate) n_rejected_steps: usize,
    pub(crate) n_newton_iters: usize,
    pub(crate) n_newton_failures: usize,
    pub(crate) n_rhs_evals: usize,
    pub(crate) n_jacobian_evals: usize,
    pub(crate) n_lu_factorizations: usize,
    pub(crate) n_events: usize,
}

/// One backend against CVODE on one case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Ratio {
    pub(crate) case: String,
    pub(crate) backend: String,
    /// CVODE points whose error this backend's curve brackets.
    pub(crate) matched_points: usize,
    /// Geometric mean, smallest and largest time ratio backend / CVODE at matched accuracy.
    pub(crate) geomean: Option<f64>,
    pub(crate) min: Option<f64>,
    pub(crate) max: Option<f64>,
    /// Time ratio backend / CVODE at the figure's tolerance, and both errors there.
    pub(crate) at_figure_rtol: Option<f64>,
    pub(crate) error_at_figure_rtol: Option<f64>,
    pub(crate) cvode_error_at_figure_rtol: Option<f64>,
}

/// Everything written to `bench_report.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Report {
    pub(crate) cores: usize,
    pub(crate) ratios: Vec<Ratio>,
    /// Wall time of `cargo xtask figures --check` (full resolution, nothing written to data/)
    /// \[s\], and whether the check passed.
    pub(crate) figures_wall_s: Option<f64>,
    pub(crate) figures_check_passed: Option<bool>,
    pub(crate) measurements: Measurements,
}

/// The label of the CVODE backend in the harness's output.
const CVODE: &str = "cvode_bdf";

/// `(error, time)` of a backend's successful points, sorted by error.
fn curve(case: &CaseMeasurements, backend: &str) -> Vec<(f64, f64)> {
    let mut points: Vec<(f64, f64)> = case
        .points
        .iter()
        .filter(|p| p.backend == backend)
        .filter_map(|p| Some((p.error?, p.time_median_s?)))
        .filter(|(e, t)| *e > 0.0 && *t > 0.0)
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    points
}

/// The time at `error` on `curve`, log-linear between the two measured points that bracket it.
pub(crate) fn time_at_error(curve: &[(f64, f64)], error: f64) -> Option<f64> {
    curve.windows(2).find_map(|pair| {
        let ((e0, t0), (e1, t1)) = (pair[0], pair[1]);
        if !(e0 <= error && error <= e1) {
            return None;
        }
        if e1 == e0 {
            return Some(t0.min(t1));
        }
        let s = (error.ln() - e0.ln()) / (e1.ln() - e0.ln());
        Some((t0.ln() + s * (t1.ln() - t0.ln())).exp())
    })
}

fn point_at<'a>(case: &'a CaseMeasurements, backend: &str, rtol: f64) -> Option<&'a Point> {
    case.points
        .iter()
        .find(|p| p.backend == backend && (p.rtol / rtol - 1.0).abs() < 1e-9)
}

/// The backends of a case's points, in the order they first appear (the harness measures them
/// in turns, so their points interleave).
fn backends(case: &CaseMeasurements) -> Vec<&str> {
    let mut out: Vec<&str> = Vec::new();
    for p in &case.points {
        if !out.contains(&p.backend.as_str()) {
            out.push(&p.backend);
        }
    }
    out
}

/// The ratios of every non-CVODE backend to CVODE, case by case.
pub(crate) fn ratios(measurements: &Measurements) -> Vec<Ratio> {
    let mut out = Vec::new();
    for case in &measurements.cases {
        let cvode = curve(case, CVODE);
        for backend in backends(case).into_iter().filter(|b| *b != CVODE) {
            let own = curve(case, backend);
            let matched: Vec<f64> = cvode
                .iter()
                .filter_map(|&(error, time)| Some(time_at_error(&own, error)? / time))
                .collect();
            let geomean = (!matched.is_empty()).then(|| {
                (matched.iter().map(|r| r.ln()).sum::<f64>() / matched.len() as f64).exp()
            });
            let own_fig = point_at(case, backend, case.figure_rtol);
            let cvode_fig = point_at(case, CVODE, case.figure_rtol);
            let at_figure_rtol = match (own_fig, cvode_fig) {
                (Some(a), Some(c)) => a.time_median_s.zip(c.time_median_s).map(|(a, c)| a / c),
                _ => None,
            };
            out.push(Ratio {
                case: case.name.clone(),
                backend: backend.to_owned(),
                matched_points: matched.len(),
                geomean,
                min: matched.iter().copied().reduce(f64::min),
                max: matched.iter().copied().reduce(f64::max),
                at_figure_rtol,
                error_at_figure_rtol: own_fig.and_then(|p| p.error),
                cvode_error_at_figure_rtol: cvode_fig.and_then(|p| p.error),
            });
        }
    }
    out
}

fn fmt_opt(value: Option<f64>, digits: usize) -> String {
    value.map_or("–".to_owned(), |v| format!("{v:.digits$}"))
}

fn fmt_sci(value: Option<f64>) -> String {
    value.map_or("–".to_owned(), |v| format!("{v:.1e}"))
}

/// The markdown tables.
pub(crate) fn markdown(report: &Report) -> String {
    let mut md = String::new();
    md.push_str("# Benchmark report: diffsol against CVODE\n\n");
    md.push_str(&format!(
        "Generated by `cargo xtask bench-report{}` on {} core(s); every backend measured in one \
         process (crates/coupled-sim/benches/work_precision.rs). Error: scaled max-norm of the \
         final state against diffsol BDF at rtol 1e-11. Time: median wall time of a whole run. \
         Ratios > 1 mean diffsol is slower. See docs/PERFORMANCE.md.\n\n",
        if report.measurements.quick {
            " --quick"
        } else {
            ""
        },
        report.cores
    ));
    if !report.measurements.cvode {
        md.push_str("**CVODE was not built: no ratios.**\n\n");
    }
    md.push_str("## Ratio to CVODE\n\n");
    md.push_str(
        "| case | backend | matched accuracy: geo-mean (min–max, points) | at the figure's rtol (errors: ours / CVODE) |\n\
         |---|---|---|---|\n",
    );
    for r in &report.ratios {
        md.push_str(&format!(
            "| {} | {} | {} ({}–{}, {}) | {} ({} / {}) |\n",
            r.case,
            r.backend,
            fmt_opt(r.geomean, 2),
            fmt_opt(r.min, 2),
            fmt_opt(r.max, 2),
            r.matched_points,
            fmt_opt(r.at_figure_rtol, 2),
            fmt_sci(r.error_at_figure_rtol),
            fmt_sci(r.cvode_error_at_figure_rtol),
        ));
    }
    md.push('\n');
    match (report.figures_wall_s, report.figures_check_passed) {
        (Some(wall), Some(passed)) => md.push_str(&format!(
            "Full `cargo xtask figures --check` (every figure at full resolution, compared with \
             data/figures/): **{wall:.1} s** wall time (check {}).\n\n",
            if passed { "passed" } else { "failed" }
        )),
        _ => md.push_str("Figures wall time not measured (`--no-figures`).\n\n"),
    }
    for case in &report.measurements.cases {
        md.push_str(&format!(
            "## {} ({} states, {} of them quadratures outside the Newton system, figure rtol \
             {:e})\n\nReference: {} at rtol {:e}; CVODE at that tolerance differs from it by {} \
             (scaled).\n\n",
            case.name,
            case.n_states,
            case.n_quadratures,
            case.figure_rtol,
            case.reference.backend,
            case.reference.rtol,
            fmt_sci(case.reference.cvode_distance)
        ));
        md.push_str(
            "| backend | rtol | error | time [ms] | steps | rejected | rhs evals | jacobian evals | LU factorisations | events |\n\
             |---|---|---|---|---|---|---|---|---|---|\n",
        );
        let by_backend = backends(case)
            .into_iter()
            .flat_map(|b| case.points.iter().filter(move |p| p.backend == b));
        for p in by_backend {
            match (&p.failed, p.stats) {
                (Some(why), _) => md.push_str(&format!(
                    "| {} | {:e} | failed: {} | | | | | | | |\n",
                    p.backend, p.rtol, why
                )),
                (None, Some(s)) => md.push_str(&format!(
                    "| {} | {:e} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                    p.backend,
                    p.rtol,
                    fmt_sci(p.error),
                    fmt_opt(p.time_median_s.map(|t| t * 1e3), 3),
                    s.n_steps,
                    s.n_rejected_steps,
                    s.n_rhs_evals,
                    s.n_jacobian_evals,
                    s.n_lu_factorizations,
                    s.n_events
                )),
                (None, None) => {}
            }
        }
        md.push('\n');
    }
    md
}

fn cargo() -> String {
    std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned())
}

fn run_harness(root: &Path, cli: &Cli) -> Result<Measurements, XtaskError> {
    let mut command = Command::new(cargo());
    command
        .current_dir(root)
        .args([
            "bench",
            "--quiet",
            "-p",
            "coupled-sim",
            "--features",
            "cvode",
            "--bench",
            "work_precision",
            "--",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit());
    if cli.quick {
        command.arg("--quick");
    }
    for case in &cli.cases {
        command.args(["--case", case]);
    }
    eprintln!("bench-report: {command:?}");
    let output = command
        .output()
        .map_err(|e| XtaskError::Invalid(format!("cannot run cargo bench: {e}")))?;
    if !output.status.success() {
        return Err(XtaskError::Invalid(format!(
            "the work-precision harness failed ({}); building it needs cmake and libclang \
             (apt-get install cmake libclang-dev)",
            output.status
        )));
    }
    let text = String::from_utf8_lossy(&output.stdout);
    serde_json::from_str(&text).map_err(|source| XtaskError::Json {
        what: "work-precision harness output".to_owned(),
        source,
    })
}

/// Times this xtask's own `figures --check` (full resolution; writes only under target/).
fn time_figures() -> Result<(f64, bool), XtaskError> {
    let exe = std::env::current_exe()
        .map_err(|e| XtaskError::Invalid(format!("cannot find the xtask binary: {e}")))?;
    eprintln!("bench-report: timing `xtask figures --check`");
    let started = Instant::now();
    let status = Command::new(exe)
        .args(["figures", "--check"])
        .stdout(Stdio::null())
        .status()
        .map_err(|e| XtaskError::Invalid(format!("cannot run xtask figures: {e}")))?;
    Ok((started.elapsed().as_secs_f64(), status.success()))
}

/// Runs the comparison and writes `data/bench/bench_report.{json,md}`.
///
/// # Errors
/// The harness failing to build or run, or a file that cannot be written.
pub(crate) fn main(root: &Path, cli: &Cli) -> Result<(), XtaskError> {
    let measurements = run_harness(root, cli)?;
    let (figures_wall_s, figures_check_passed) = if cli.no_figures {
        (None, None)
    } else {
        let (wall, passed) = time_figures()?;
        (Some(wall), Some(passed))
    };
    let report = Report {
        cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
        ratios: ratios(&measurements),
        figures_wall_s,
        figures_check_passed,
        measurements,
    };
    let dir = root.join("data").join("bench");
    std::fs::create_dir_all(&dir).map_err(XtaskError::io(&dir))?;
    let json = serde_json::to_string_pretty(&report).map_err(|source| XtaskError::Json {
        what: "bench report".to_owned(),
        source,
    })?;
    let json_path = dir.join("bench_report.json");
    std::fs::write(&json_path, json + "\n").map_err(XtaskError::io(&json_path))?;
    let md_path = dir.join("bench_report.md");
    let md = markdown(&report);
    std::fs::write(&md_path, &md).map_err(XtaskError::io(&md_path))?;
    println!("{md}");
    eprintln!(
        "bench-report: wrote {} and {}",
        json_path.display(),
        md_path.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(backend: &str, rtol: f64, error: f64, time: f64) -> Point {
        Point {
            backend: backend.to_owned(),
            rtol,
            error: Some(error),
            time_median_s: Some(time),
            time_min_s: Some(time),
            runs: Some(3),
            stats: Some(Default::default()),
            failed: None,
        }
    }

    #[test]
    fn time_at_error_interpolates_log_linearly_inside_the_curve_only() {
        // Errors 1e-6 and 1e-4 at 4 ms and 1 ms: at 1e-5, the geometric mean 2 ms.
        let curve = [(1e-6, 4e-3), (1e-4, 1e-3)];
        let t = time_at_error(&curve, 1e-5).unwrap();
        assert!((t - 2e-3).abs() < 1e-12, "{t}");
        assert_eq!(time_at_error(&curve, 1e-7), None);
        assert_eq!(time_at_error(&curve, 1e-3), None);
    }

    #[test]
    fn ratios_compare_at_matched_error_and_at_the_figure_tolerance() {
        // diffsol twice as slow as CVODE at every error, and at equal rtol.
        let case = CaseMeasurements {
            name: "toy".to_owned(),
            figure_rtol: 1e-6,
            n_states: 2,
            n_quadratures: 0,
            reference: Reference {
                backend: "diffsol_bdf".to_owned(),
                rtol: 1e-11,
                final_t_s: Some(1.0),
                cvode_distance: Some(1e-12),
            },
            // Interleaved by tolerance, as the harness measures them.
            points: vec![
                point("diffsol_bdf", 1e-4, 1e-4, 2e-3),
                point("cvode_bdf", 1e-4, 1e-4, 1e-3),
                point("cvode_bdf", 1e-5, 1e-5, 2e-3),
                point("diffsol_bdf", 1e-6, 1e-6, 8e-3),
                point("cvode_bdf", 1e-6, 1e-6, 4e-3),
                point("cvode_bdf", 1e-7, 1e-7, 8e-3),
            ],
        };
        let measurements = Measurements {
            cvode: true,
            quick: false,
            cases: vec![case],
        };
        let ratios = ratios(&measurements);
        assert_eq!(ratios.len(), 1);
        let r = &ratios[0];
        assert_eq!(r.backend, "diffsol_bdf");
        // 1e-7 lies outside diffsol's curve: three matched points, each ratio 2.
        assert_eq!(r.matched_points, 3);
        assert!((r.geomean.unwrap() - 2.0).abs() < 1e-9);
        assert!((r.at_figure_rtol.unwrap() - 2.0).abs() < 1e-9);
        let md = markdown(&Report {
            cores: 2,
            ratios,
            figures_wall_s: Some(12.0),
            figures_check_passed: Some(true),
            measurements,
        });
        assert!(md.contains("| toy | diffsol_bdf | 2.00 (2.00–2.00, 3) | 2.00"));
        // The per-case table lists each backend's points together.
        let rows: Vec<&str> = md
            .lines()
            .filter(|l| l.starts_with("| diffsol_bdf | "))
            .collect();
        assert_eq!(rows.len(), 2);
        let first_cvode = md.find("| cvode_bdf | 1e-4").unwrap();
        assert!(md.find("| diffsol_bdf | 1e-6").unwrap() < first_cvode);
        assert!(md.contains("**12.0 s**"));
    }

    #[test]
    fn cli_parses_its_flags_and_rejects_others() {
        use clap::error::ErrorKind;
        let parse = |line: &str| crate::parse_flags::<Cli>(&format!("bench-report {line}"));
        assert_eq!(
            parse("--quick --case supply_startup --no-figures --case=robot_gait"),
            Ok(Cli {
                quick: true,
                no_figures: true,
                cases: vec!["supply_startup".to_owned(), "robot_gait".to_owned()],
            })
        );
        // The default: every case at every tolerance, and the figures timed.
        assert_eq!(
            parse(""),
            Ok(Cli {
                quick: false,
                no_figures: false,
                cases: Vec::new(),
            })
        );
        assert_eq!(parse("--bogus"), Err(ErrorKind::UnknownArgument));
        assert_eq!(parse("--case"), Err(ErrorKind::InvalidValue));
        assert_eq!(parse("supply_startup"), Err(ErrorKind::UnknownArgument));
    }
}
