//! Criterion benchmarks of the hybrid integrator: diffsol BDF against ESDIRK34 (and, with
//! `--features cvode`, CVODE's BDF through the same event layer) on the reference and
//! closed-form event problems of the integration tests (whole runs, setup included, as a
//! simulation would call them). Timings are recorded by hand, never asserted.
#![allow(clippy::unwrap_used, missing_docs)]

#[path = "../tests/it/problems.rs"]
mod problems;

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use hybrid_ode::{Diffsol, HybridSystem, InitialState, Integrator, IntegratorConfig, Method};

use problems::{BouncingBall, CoulombOscillator, Relay, Robertson, VanDerPol};

struct Case {
    name: &'static str,
    system: Box<dyn HybridSystem>,
    start: InitialState,
    t_end_s: f64,
    rtol: f64,
    atol: Vec<f64>,
}

fn cases() -> Vec<Case> {
    let rtol = 1e-6;
    vec![
        Case {
            name: "robertson_roots_4e10",
            system: Box::new(Robertson {
                analytic: true,
                with_roots: true,
            }),
            start: InitialState {
                t_s: 0.0,
                x: vec![1.0, 0.0, 0.0],
                mode: vec![],
            },
            t_end_s: 4e10,
            rtol,
            atol: vec![1e-6 * rtol, 1e-13 * rtol, 1e-6 * rtol],
        },
        Case {
            name: "vdpol_eps1e-6",
            system: Box::new(VanDerPol { eps: 1e-6 }),
            start: InitialState {
                t_s: 0.0,
                x: vec![2.0, 0.0],
                mode: vec![],
            },
            t_end_s: 2.0,
            rtol,
            atol: vec![rtol; 2],
        },
        Case {
            name: "bouncing_ball",
            system: Box::new(BouncingBall { e: 0.8 }),
            start: InitialState {
                t_s: 0.0,
                x: vec![1.0, 0.0],
                mode: vec![0],
            },
            t_end_s: 3.0,
            rtol,
            atol: vec![1e-2 * rtol; 2],
        },
        Case {
            name: "relay_hysteresis",
            system: Box::new(Relay {
                tau_s: 0.1,
                y_lo: 0.3,
                y_hi: 0.7,
            }),
            start: InitialState {
                t_s: 0.0,
                x: vec![0.0],
                mode: vec![1],
            },
            t_end_s: 1.0,
            rtol,
            atol: vec![1e-2 * rtol],
        },
        Case {
            name: "coulomb_stiction",
            system: Box::new(CoulombOscillator {
                mass_kg: 1.0,
                stiffness_n_per_m: 100.0,
                coulomb_n: 1.0,
                static_n: 1.5,
            }),
            start: InitialState {
                t_s: 0.0,
                x: vec![0.105, 0.0],
                mode: vec![-1],
            },
            t_end_s: 3.0,
            rtol,
            atol: vec![1e-2 * rtol; 2],
        },
    ]
}

fn bench_methods(c: &mut Criterion) {
    for case in cases() {
        let mut group = c.benchmark_group(format!("hybrid_ode/{}", case.name));
        let backends: Vec<(&str, &dyn Integrator, Method)> = vec![
            ("bdf", &Diffsol, Method::Bdf),
            ("esdirk34", &Diffsol, Method::Esdirk34),
            #[cfg(feature = "cvode")]
            ("cvode", &hybrid_ode::Cvode, Method::Bdf),
        ];
        for (label, backend, method) in backends {
            let config = IntegratorConfig::new(case.rtol, case.atol.clone()).with_method(method);
            group.bench_function(label, |b| {
                b.iter(|| {
                    let run = backend
                        .integrate(
                            black_box(case.system.as_ref()),
                            black_box(&case.start),
                            case.t_end_s,
                            &[],
                            &config,
                        )
                        .unwrap();
                    black_box(run.final_x)
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bench_methods);
criterion_main!(benches);
