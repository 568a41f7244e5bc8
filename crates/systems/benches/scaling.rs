//! Scaling in the number of muscles (issue 22, target 3), not criterion: N antagonistic joints
//! (2N Table 3 muscles behind 2N pressure-control valves) on one Table 3 supply
//! (`tests/it/joints.rs`), N = 1, 2, 4, ..., 64, integrated for `T_END_S` at `RTOL` with each
//! linear solver. Per case: the states (Newton and all), the counts (steps, rhs and Jacobian
//! evaluations, LU factorisations) and the median wall time per simulated second of whole runs,
//! the solvers taking turns at each N (so a drift of the shared machine's speed favours
//! neither); then the growth exponent fitted by least squares on log time against log N.
//! Prints one JSON document on stdout (progress on stderr), written to
//! data/bench/scaling.json by hand.
//!
//! Usage: `cargo bench -p systems --bench scaling -- [--n N]... [--lu dense|sparse|auto]...
//! [--runs K]`. With one `--n` and one `--lu` it is what callgrind profiles:
//! `valgrind --tool=callgrind --collect-atstart=no --toggle-collect='*time_runs*' BINARY --n 64
//! --lu sparse --runs 1`.
#![allow(clippy::unwrap_used, missing_docs)]

#[allow(dead_code)]
#[path = "../tests/it/files.rs"]
mod files;
// The tests of the module are not run here.
#[allow(dead_code)]
#[path = "../tests/it/joints.rs"]
mod joints;

use std::time::{Duration, Instant};

use coupled_sim::Coupled;
use hybrid_ode::{LinearSolver, Stats};
use systems::SystemModel;

/// Simulated time per run \[s\]: one period of the joints' 0.5 Hz reference.
const T_END_S: f64 = 2.0;
/// The joint file's tolerance.
const RTOL: f64 = 1e-6;
/// Sample interval \[s\] (the joint file's).
const SAMPLE_S: f64 = 0.005;

struct Options {
    ns: Vec<usize>,
    solvers: Vec<(&'static str, LinearSolver)>,
    runs: usize,
}

fn parse_options() -> Options {
    let mut ns = Vec::new();
    let mut solvers = Vec::new();
    let mut runs = 5;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--n" => ns.extend(args.next().and_then(|x| x.parse::<usize>().ok())),
            "--lu" => solvers.extend(args.next().and_then(|x| solver(&x))),
            "--runs" => runs = args.next().and_then(|x| x.parse().ok()).unwrap_or(runs),
            // cargo bench passes --bench to harness-less benches.
            _ => {}
        }
    }
    if ns.is_empty() {
        ns = (0..7).map(|k| 1 << k).collect();
    }
    if solvers.is_empty() {
        solvers = ["dense", "sparse", "auto"]
            .iter()
            .filter_map(|s| solver(s))
            .collect();
    }
    Options { ns, solvers, runs }
}

fn solver(name: &str) -> Option<(&'static str, LinearSolver)> {
    match name {
        "dense" => Some(("dense", LinearSolver::Dense)),
        "sparse" => Some(("sparse", LinearSolver::Sparse)),
        "auto" => Some(("auto", LinearSolver::default())),
        _ => None,
    }
}

/// One system, built once, run many times.
struct Case {
    model: SystemModel,
    times: Vec<f64>,
}

impl Case {
    fn new(n: usize) -> Case {
        let steps = (T_END_S / SAMPLE_S).round() as usize;
        Case {
            model: SystemModel::new(&joints::n_joints(n)).unwrap(),
            times: (0..=steps).map(|k| k as f64 * SAMPLE_S).collect(),
        }
    }

    /// One run with `solver`: its statistics and the Newton system's size.
    fn run(&self, solver: LinearSolver) -> (Stats, usize, usize) {
        let coupled = Coupled::new(self.model.assembly(), self.model.scenario());
        let start = self
            .model
            .initial_state()
            .expect("the N-joint system starts");
        let mut config = self.model.config(&coupled, RTOL);
        config.linear_solver = solver;
        let trajectory =
            coupled_sim::simulate(&coupled, &start, T_END_S, &self.times, &config).unwrap();
        assert_eq!(trajectory.final_t_s, T_END_S, "the run stopped early");
        let n_all = start.x.len();
        (trajectory.stats, self.model.assembly().n_states(), n_all)
    }
}

/// `runs` whole runs of each solver, taking turns; the median wall time of each. The name is
/// what callgrind's `--toggle-collect` selects.
#[inline(never)]
fn time_runs(case: &Case, solvers: &[(&str, LinearSolver)], runs: usize) -> Vec<Duration> {
    let mut times = vec![Vec::with_capacity(runs); solvers.len()];
    for _ in 0..runs {
        for (k, (_, s)) in solvers.iter().enumerate() {
            let t0 = Instant::now();
            std::hint::black_box(case.run(*s));
            times[k].push(t0.elapsed());
        }
    }
    times
        .into_iter()
        .map(|mut t| {
            t.sort();
            t[t.len() / 2]
        })
        .collect()
}

/// Least-squares slope of `ln y` against `ln x`.
fn exponent(points: &[(f64, f64)]) -> f64 {
    let m = points.len() as f64;
    let (sx, sy) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x.ln(), b + y.ln()));
    let (mx, my) = (sx / m, sy / m);
    let (num, den) = points.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
        let dx = x.ln() - mx;
        (a + dx * (y.ln() - my), b + dx * dx)
    });
    num / den
}

fn main() {
    let options = parse_options();
    let mut rows = Vec::new();
    let mut per_solver: Vec<Vec<(f64, f64)>> = vec![Vec::new(); options.solvers.len()];
    for &n in &options.ns {
        let case = Case::new(n);
        let walls = time_runs(&case, &options.solvers, options.runs);
        for (k, ((label, s), wall)) in options.solvers.iter().zip(&walls).enumerate() {
            let (stats, n_newton, n_all) = case.run(*s);
            let per_s = wall.as_secs_f64() / T_END_S;
            per_solver[k].push((n as f64, per_s));
            eprintln!(
                "N = {n:2} {label:6}: {n_newton:3} Newton states ({n_all} in all), {:.3} ms per \
                 simulated s, {} steps, {} rhs, {} Jacobians, {} LU",
                per_s * 1e3,
                stats.n_steps,
                stats.n_rhs_evals,
                stats.n_jacobian_evals,
                stats.n_lu_factorizations
            );
            rows.push(format!(
                "    {{\"n_joints\": {n}, \"n_muscles\": {}, \"linear_solver\": \"{label}\", \
                 \"newton_states\": {n_newton}, \"states\": {n_all}, \"wall_s_per_simulated_s\": \
                 {per_s:.6e}, \"steps\": {}, \"rejected_steps\": {}, \"rhs_evals\": {}, \
                 \"jacobian_evals\": {}, \"lu_factorizations\": {}, \"newton_iters\": {}}}",
                2 * n,
                stats.n_steps,
                stats.n_rejected_steps,
                stats.n_rhs_evals,
                stats.n_jacobian_evals,
                stats.n_lu_factorizations,
                stats.n_newton_iters
            ));
        }
    }
    let exponents: Vec<String> = options
        .solvers
        .iter()
        .zip(&per_solver)
        .filter(|(_, p)| p.len() > 1)
        .map(|((label, _), p)| format!("\"{label}\": {:.3}", exponent(p)))
        .collect();
    println!(
        "{{\n  \"t_end_s\": {T_END_S},\n  \"rtol\": {RTOL},\n  \"runs\": {},\n  \"cases\": [\n{}\n  ],\n  \
         \"wall_time_exponent\": {{{}}}\n}}",
        options.runs,
        rows.join(",\n"),
        exponents.join(", ")
    );
}
