//! Work-precision harness (not criterion): for each scenario case, every backend (diffsol BDF,
//! diffsol ESDIRK34 and, with `--features cvode`, CVODE's BDF) runs over a range of tolerances;
//! each run's error is measured against a tight-tolerance reference and its wall time is the
//! median of repeated runs, all in the same process, the backends taking turns at each tolerance
//! (so a slow drift of the machine's speed does not favour whichever is measured first: timing
//! each backend's curve in one block moved ratios by up to 40 %). Prints one JSON document on stdout
//! (progress on stderr), which `cargo xtask bench-report` turns into the comparison table.
//!
//! Error of a run: the scaled max-norm of its final state against the reference's,
//! `max_i |x_i − x_ref,i| / s_i`, where `s_i` is state i's scale (the model's atol / rtol:
//! 1 A, 500 rad/s, the charge gas volume, 1 J, ...). The reference is diffsol BDF at
//! [`REFERENCE_RTOL`]; CVODE at the same tolerance is reported beside it as a cross-check (the
//! two references' distance bounds the smallest error the table can resolve).
//!
//! Usage: `cargo bench -p coupled-sim --features cvode --bench work_precision -- [--quick]
//! [--case NAME]... [--backend LABEL]... [--rtol X]`. `--quick` uses three tolerances and a
//! shorter timing budget; `--backend` and `--rtol` restrict the measured points (for profiling
//! one backend, e.g. under callgrind with `--toggle-collect='*time_runs*'`).
#![allow(clippy::unwrap_used, missing_docs)]

mod common;

use std::time::{Duration, Instant};

use common::Case;
use hybrid_ode::{Diffsol, Method, Stats};

/// The reference tolerance: four decades below the tightest measured point.
const REFERENCE_RTOL: f64 = 1e-11;
/// The tolerances of the work-precision curves.
const RTOLS: [f64; 6] = [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9];
const RTOLS_QUICK: [f64; 3] = [1e-5, 1e-7, 1e-9];

struct Options {
    quick: bool,
    cases: Vec<String>,
    backends: Vec<String>,
    rtol: Option<f64>,
}

fn parse_options() -> Options {
    let mut options = Options {
        quick: false,
        cases: Vec::new(),
        backends: Vec::new(),
        rtol: None,
    };
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--quick" => options.quick = true,
            "--case" => options.cases.extend(args.next()),
            "--backend" => options.backends.extend(args.next()),
            "--rtol" => options.rtol = args.next().and_then(|x| x.parse().ok()),
            // cargo bench passes --bench to harness-less benches.
            _ => {}
        }
    }
    options
}

/// Scaled max-norm distance of two final states.
fn scaled_error(x: &[f64], reference: &[f64], scales: &[f64]) -> f64 {
    x.iter()
        .zip(reference)
        .zip(scales)
        .map(|((a, b), s)| (a - b).abs() / s)
        .fold(0.0, f64::max)
}

fn json_stats(s: &Stats) -> String {
    format!(
        "{{\"n_steps\": {}, \"n_rejected_steps\": {}, \"n_newton_iters\": {}, \
         \"n_newton_failures\": {}, \"n_rhs_evals\": {}, \"n_jacobian_evals\": {}, \
         \"n_lu_factorizations\": {}, \"n_events\": {}}}",
        s.n_steps,
        s.n_rejected_steps,
        s.n_newton_iters,
        s.n_newton_failures,
        s.n_rhs_evals,
        s.n_jacobian_evals,
        s.n_lu_factorizations,
        s.n_events
    )
}

/// A finite number as JSON (`null` otherwise).
fn json_number(value: f64) -> String {
    if value.is_finite() {
        format!("{value:e}")
    } else {
        "null".to_owned()
    }
}

/// Median and minimum wall time of repeated runs: at least 3, then until `budget` is spent
/// (at most 200). Never inlined, so a profiler can collect inside it alone.
#[inline(never)]
fn time_runs(budget: Duration, mut run: impl FnMut()) -> (f64, f64, usize) {
    let mut times = Vec::new();
    let started = Instant::now();
    while times.len() < 3 || (started.elapsed() < budget && times.len() < 200) {
        let t0 = Instant::now();
        run();
        times.push(t0.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    (times[times.len() / 2], times[0], times.len())
}

fn measure_case(case: &Case, options: &Options) -> String {
    let scales = case.scales();
    let reference_config = case.config(REFERENCE_RTOL);
    let reference = case.run(&Diffsol, &reference_config).unwrap();
    let cross_check = common::backends()
        .into_iter()
        .find(|b| b.label == "cvode_bdf")
        .map(|b| case.run(b.integrator, &reference_config).unwrap())
        .map(|run| scaled_error(&run.final_x, &reference.final_x, &scales));
    eprintln!(
        "work-precision {}: reference diffsol_bdf rtol {REFERENCE_RTOL:e} ({} steps), cvode \
         distance {cross_check:?}",
        case.name, reference.stats.n_steps
    );
    let all_rtols: &[f64] = if options.quick { &RTOLS_QUICK } else { &RTOLS };
    let rtols: Vec<f64> = match options.rtol {
        Some(rtol) => vec![rtol],
        None => all_rtols.to_vec(),
    };
    let budget = Duration::from_millis(if options.quick { 100 } else { 500 });
    let mut points = Vec::new();
    let selected: Vec<_> = common::backends()
        .into_iter()
        .filter(|b| options.backends.is_empty() || options.backends.iter().any(|l| l == b.label))
        .collect();
    for &rtol in &rtols {
        for backend in &selected {
            let config = case.config(rtol).with_method(backend.method);
            let point = match case.run(backend.integrator, &config) {
                Ok(run) => {
                    let error = scaled_error(&run.final_x, &reference.final_x, &scales);
                    let (median_s, min_s, reps) = time_runs(budget, || {
                        std::hint::black_box(case.run(backend.integrator, &config).unwrap());
                    });
                    eprintln!(
                        "  {} rtol {rtol:e}: error {error:.3e}, median {:.3} ms ({reps} runs), {}",
                        backend.label,
                        median_s * 1e3,
                        common::stats_line(&run.stats)
                    );
                    format!(
                        "{{\"backend\": \"{}\", \"rtol\": {rtol:e}, \"error\": {}, \
                         \"time_median_s\": {median_s:e}, \"time_min_s\": {min_s:e}, \
                         \"runs\": {reps}, \"final_t_s\": {}, \"stats\": {}}}",
                        backend.label,
                        json_number(error),
                        json_number(run.final_t_s),
                        json_stats(&run.stats)
                    )
                }
                Err(error) => {
                    eprintln!("  {} rtol {rtol:e}: failed: {error}", backend.label);
                    format!(
                        "{{\"backend\": \"{}\", \"rtol\": {rtol:e}, \"failed\": \"{}\"}}",
                        backend.label,
                        error.to_string().replace(['"', '\\'], "'")
                    )
                }
            };
            points.push(point);
        }
    }
    let methods: Vec<String> = common::backends()
        .iter()
        .map(|b| {
            let method = match b.method {
                Method::Bdf => "bdf",
                Method::Esdirk34 => "esdirk34",
            };
            format!("\"{}\": \"{method}\"", b.label)
        })
        .collect();
    format!(
        "{{\"name\": \"{}\", \"figure_rtol\": {:e}, \"n_states\": {}, \"n_quadratures\": {}, \
         \"reference\": \
         {{\"backend\": \"diffsol_bdf\", \"rtol\": {REFERENCE_RTOL:e}, \"final_t_s\": {}, \
         \"cvode_distance\": {}}}, \"methods\": {{{}}}, \"points\": [\n    {}\n  ]}}",
        case.name,
        case.rtol,
        scales.len(),
        case.with_system(|system| system.n_quadratures()),
        json_number(reference.final_t_s),
        cross_check.map_or("null".to_owned(), json_number),
        methods.join(", "),
        points.join(",\n    ")
    )
}

fn main() {
    let options = parse_options();
    let cases: Vec<Case> = common::all_cases()
        .into_iter()
        .filter(|c| options.cases.is_empty() || options.cases.iter().any(|n| n == c.name))
        .collect();
    let documents: Vec<String> = cases.iter().map(|c| measure_case(c, &options)).collect();
    println!(
        "{{\"cvode\": {}, \"quick\": {}, \"cases\": [\n  {}\n]}}",
        cfg!(feature = "cvode"),
        options.quick,
        documents.join(",\n  ")
    );
}
