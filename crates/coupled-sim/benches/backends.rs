//! Criterion benchmarks of whole scenario runs, backend by backend on the same coupled system:
//! diffsol BDF, diffsol ESDIRK34 and (with `--features cvode`) CVODE's BDF, for the supply
//! start-up and intermittent runs, one climbing step, the ten-step climb, a sweep point (the
//! ten-step climb of a heavier robot) and one Ch. IV cycle at periodic steady state (the AVR
//! bundle), each at the tolerance its figure uses. Solver
//! statistics (steps, rhs and Jacobian evaluations, LU factorisations) are printed once per
//! case and backend beside the times; timings are recorded by hand, never asserted.
#![allow(clippy::unwrap_used, missing_docs)]

mod common;

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};

fn bench_backends(c: &mut Criterion) {
    for case in common::all_cases() {
        let mut group = c.benchmark_group(format!("backends/{}", case.name));
        // The long runs take tens of milliseconds: few samples keep the bench short.
        group.sample_size(10);
        for backend in common::backends() {
            let config = case.config(case.rtol).with_method(backend.method);
            let run = case.run(backend.integrator, &config).unwrap();
            eprintln!(
                "stats backends/{}/{} (rtol {:e}, t_end {} s): {}",
                case.name,
                backend.label,
                case.rtol,
                run.final_t_s,
                common::stats_line(&run.stats)
            );
            group.bench_function(backend.label, |b| {
                b.iter(|| {
                    let run = case.run(backend.integrator, black_box(&config)).unwrap();
                    black_box(run.final_x)
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bench_backends);
criterion_main!(benches);
