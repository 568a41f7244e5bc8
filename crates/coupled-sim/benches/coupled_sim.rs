//! Criterion benchmarks of the coupled supply scenario: the assembled and coupled right-hand
//! side and Jacobian at a charged, running state, and whole supply runs (the fig05 start-up and
//! an intermittent pressure-switch run) with BDF against ESDIRK34. Each scenario's solver
//! statistics are printed once per method; timings are recorded by hand, never asserted.
#![allow(clippy::unwrap_used, missing_docs)]

use std::hint::black_box;

use coupled_sim::Scenario;
use coupled_sim::supply::{
    DemandProfile, DemandStep, Operation, SupplyModel, SupplyScenarioParams, TABLE3_VOLTAGE_V,
};
use criterion::{Criterion, criterion_group, criterion_main};
use hybrid_ode::{EventKind, HybridSystem, IntegratorConfig, Method};

const MOTOR_JSON: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/params/table3_motor.json"
));
const SUPPLY_JSON: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/params/table3_supply.json"
));

/// Relative tolerance of every run (fig05's and the supply tests').
const RTOL: f64 = 1e-8;
/// The fig05 start-up: continuous operation at 8 V from rest, to 0.5 s.
const STARTUP_END_S: f64 = 0.5;
/// The intermittent run: long enough for two on/off cycles of the pressure switch.
const INTERMITTENT_END_S: f64 = 10.0;

const METHODS: [(&str, Method); 2] = [("bdf", Method::Bdf), ("esdirk34", Method::Esdirk34)];

/// Table 3 at 8 V, continuous, no demand, from the charge point (fig05).
fn startup_params() -> SupplyScenarioParams {
    SupplyScenarioParams::from_json(MOTOR_JSON, SUPPLY_JSON, TABLE3_VOLTAGE_V).unwrap()
}

/// Intermittent operation from 0.915 P_op (just above P_low, motor off) with a constant muscle
/// draw of 0.83 cm³/s, about half the pump flow, so draining and refilling the 0.9–1.0 P_op
/// band take about 2.9 s each: off, on, off, on, off within 10 s.
fn intermittent_params() -> SupplyScenarioParams {
    let mut p = startup_params();
    p.operation = Operation::Intermittent;
    p.initial_gauge_pressure_pa = Some(0.915 * p.supply.accumulator.precharge_gauge_pressure_pa);
    p.demand = DemandProfile {
        steps: vec![DemandStep {
            start_s: 0.0,
            end_s: 2.0 * INTERMITTENT_END_S,
            flow_m3_per_s: 0.83e-6,
        }],
    };
    p
}

fn bench_rhs_and_jacobian(c: &mut Criterion) {
    let model = SupplyModel::new(&startup_params()).unwrap();
    let config = model.default_config(RTOL);
    // The charged, running state: the end of the start-up (motor at speed, relief regulating).
    let charged = model.run(STARTUP_END_S, &[], &config).unwrap().trajectory;
    let (t, x, mode) = (charged.final_t_s, charged.final_x, charged.final_mode);
    let assembly = model.assembly();
    let coupled = model.coupled();
    let n = assembly.n_states();
    let total = coupled.n_states();
    let mut ext = vec![0.0; assembly.n_external()];
    model.scenario().external_inputs(t, &mode, &mut ext);

    let mut group = c.benchmark_group("rhs/supply");
    let mut dxdt = vec![0.0; total];
    group.bench_function("assembly", |b| {
        b.iter(|| {
            assembly
                .rhs(
                    black_box(t),
                    black_box(&x[..n]),
                    black_box(&ext),
                    &mut dxdt[..n],
                )
                .unwrap();
            black_box(&dxdt);
        })
    });
    group.bench_function("coupled", |b| {
        b.iter(|| {
            coupled
                .rhs(black_box(t), black_box(&x), black_box(&mode), &mut dxdt)
                .unwrap();
            black_box(&dxdt);
        })
    });
    group.finish();

    let mut group = c.benchmark_group("jacobian/supply");
    let mut jac_model = vec![0.0; n * n];
    group.bench_function("assembly", |b| {
        b.iter(|| {
            assembly
                .jacobian(
                    black_box(t),
                    black_box(&x[..n]),
                    black_box(&ext),
                    &mut jac_model,
                )
                .unwrap();
            black_box(&jac_model);
        })
    });
    let mut jac = vec![0.0; total * total];
    group.bench_function("coupled", |b| {
        b.iter(|| {
            let kind = coupled
                .jacobian(black_box(t), black_box(&x), black_box(&mode), &mut jac)
                .unwrap();
            black_box((&jac, kind));
        })
    });
    group.finish();
}

/// One whole run per method, setup included; each method's statistics printed once first.
fn bench_scenario(c: &mut Criterion, name: &str, params: &SupplyScenarioParams, t_end_s: f64) {
    let mut group = c.benchmark_group(format!("scenario/{name}"));
    for (label, method) in METHODS {
        let model = SupplyModel::new(params).unwrap();
        let config: IntegratorConfig = model.default_config(RTOL).with_method(method);
        let run = model.run(t_end_s, &[], &config).unwrap();
        let s = run.trajectory.stats;
        let switches = run
            .trajectory
            .events
            .iter()
            .filter(|e| matches!(e.event, EventKind::Guard(_)))
            .count();
        eprintln!(
            "stats scenario/{name}/{label}: steps {}, rejected {}, newton iters {}, newton \
             failures {}, jacobian evals {}, LU factorisations {}, rhs evals {}, events {} \
             (guard {switches}, time {}), outcome {:?}, relative ledger residual {:e}",
            s.n_steps,
            s.n_rejected_steps,
            s.n_newton_iters,
            s.n_newton_failures,
            s.n_jacobian_evals,
            s.n_lu_factorizations,
            s.n_rhs_evals,
            s.n_events,
            s.n_time_events,
            run.outcome,
            run.ledger.relative_residual(),
        );
        group.bench_function(label, |b| {
            b.iter(|| {
                let model = SupplyModel::new(black_box(params)).unwrap();
                let run = model.run(black_box(t_end_s), &[], &config).unwrap();
                black_box(run.trajectory.final_x)
            })
        });
    }
    group.finish();
}

fn bench_scenarios(c: &mut Criterion) {
    bench_scenario(c, "supply_startup", &startup_params(), STARTUP_END_S);
    bench_scenario(
        c,
        "supply_intermittent",
        &intermittent_params(),
        INTERMITTENT_END_S,
    );
}

criterion_group!(benches, bench_rhs_and_jacobian, bench_scenarios);
criterion_main!(benches);
