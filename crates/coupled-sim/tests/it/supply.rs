//! The electrohydraulic supply scenario: closed-form steady state of the Table 3 motor against
//! the relief pressure, isothermal gas law along a run, relief regulation, intermittent
//! switching at the band edges, the empty-accumulator stop, the assembled Jacobian against
//! finite differences, and the energy ledger over random valid parameters.

use std::f64::consts::TAU;

use coupled_sim::supply::{
    DemandProfile, DemandStep, PumpOperation, SupplyModel, SupplyOutcome, SupplyRun,
    SupplyScenarioParams, TABLE3_VOLTAGE_V,
};
use hybrid_ode::EventKind;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

const MOTOR_JSON: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/params/table3_motor.json"
));
const SUPPLY_JSON: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/params/table3_supply.json"
));

/// Relative tolerance of every run here (the rtol).
const RTOL: f64 = 1e-8;

pub(crate) fn table3_params() -> SupplyScenarioParams {
    SupplyScenarioParams::from_json(MOTOR_JSON, SUPPLY_JSON, TABLE3_VOLTAGE_V).unwrap()
}

fn run(params: &SupplyScenarioParams, t_end_s: f64, n_samples: usize) -> (SupplyModel, SupplyRun) {
    let model = SupplyModel::new(params).unwrap();
    let times: Vec<f64> = (0..=n_samples)
        .map(|k| t_end_s * k as f64 / n_samples as f64)
        .collect();
    let config = model.default_config(RTOL);
    let run = model.run(t_end_s, &times, &config).unwrap();
    (model, run)
}

fn gauge_pressure(model: &SupplyModel, x: &[f64]) -> f64 {
    model
        .supply()
        .accumulator()
        .gauge_pressure_pa(x[model.gas_volume_index()])
        .unwrap()
}

fn assert_ledger_closes(run: &SupplyRun, bound: f64) {
    let l = &run.ledger;
    assert!(l.electrical_input_j > 0.0, "{}", l.report());
    assert!(l.relative_residual() < bound, "{}", l.report());
    for e in &l.blocks {
        assert!(
            e.residual_j().abs() < bound * l.electrical_input_j,
            "{e:?}\n{}",
            l.report()
        );
    }
}

#[test]
fn table3_motor_settles_at_the_closed_form_operating_point_against_the_relief() {
    let params = table3_params();
    let (model, run) = run(&params, 1.5, 30);
    assert_eq!(run.outcome, SupplyOutcome::Completed);
    let x = &run.trajectory.final_x;
    let (i_idx, w_idx) = model.motor_indices();
    let (i_sim, w_sim) = (x[i_idx], x[w_idx]);
    let p_ss = gauge_pressure(&model, x);

    // Closed form, derived here from the linear motor equations at steady state (exact
    // Coulomb law, which the tanh regularisation equals in f64 at 450 rad/s):
    //   V = k_b ω + R I,   k_t I = B ω + τ_c + τ_load,   τ_load = P D / 2π (eq. 22).
    let (r, k, b, tau_c) = (0.45, 17.1e-3, 1.23e-6, 6.3606e-3);
    let (v, d) = (8.0, 2.3e-8);
    let omega = |p: f64| (k * v / r - p * d / TAU - tau_c) / (k * k / r + b);
    let current = |p: f64| (v - k * omega(p)) / r;
    // Section 2.4 anchors at 689 kPa: about 453 rad/s and 0.55 A.
    assert!((omega(689e3) - 453.0).abs() < 0.5, "{}", omega(689e3));
    assert!((current(689e3) - 0.55).abs() < 0.01, "{}", current(689e3));
    // The relief holds the pressure a few kPa above its set point, inside its range.
    let relief = &params.supply.relief;
    assert!(
        p_ss > relief.set_gauge_pressure_pa
            && p_ss < relief.set_gauge_pressure_pa + relief.regulation_range_pa,
        "{p_ss}"
    );
    // The run settles on the closed form at the pressure it settled at...
    assert!(
        (w_sim - omega(p_ss)).abs() < 1e-4,
        "{w_sim} vs {}",
        omega(p_ss)
    );
    assert!(
        (i_sim - current(p_ss)).abs() < 1e-6,
        "{i_sim} vs {}",
        current(p_ss)
    );
    // ...and on the section 2.4 point to well within its quoted digits.
    assert!((w_sim - 453.0).abs() < 0.5 && (i_sim - 0.55).abs() < 0.01);
    // All the pump flow is bypassed once settled.
    let pt = model
        .point(run.trajectory.final_t_s, x, &run.trajectory.final_mode)
        .unwrap();
    assert!((pt.relief_flow_m3_per_s - pt.pump_flow_m3_per_s).abs() < 1e-6 * pt.pump_flow_m3_per_s);
    assert_ledger_closes(&run, 1e-6);
    let l = &run.ledger;
    // No demand: nothing delivered, the relief takes the hydraulic power.
    assert_eq!(l.hydraulic_work_delivered_j, 0.0);
    assert!(l.relief_loss_j > 0.2 * l.electrical_input_j);
    eprintln!(
        "steady state: w = {w_sim} rad/s, I = {i_sim} A, p = {p_ss} Pa\n{}",
        l.report()
    );
}

/// Charging from 660 kPa, then a muscle draw smaller than the pump flow.
fn charging_with_demand() -> SupplyScenarioParams {
    let mut params = table3_params();
    params.initial_gauge_pressure_pa = Some(660e3);
    params.demand = DemandProfile {
        steps: vec![DemandStep {
            start_s: 1.0,
            end_s: 1.5,
            flow_m3_per_s: 1.0e-6,
        }],
    };
    params
}

#[test]
fn relief_holds_its_set_pressure_within_its_range_and_the_gas_law_holds_along_the_run() {
    let params = charging_with_demand();
    let (model, run) = run(&params, 2.0, 400);
    assert_eq!(run.outcome, SupplyOutcome::Completed);
    let relief = &params.supply.relief;
    let (lo, hi) = (
        relief.set_gauge_pressure_pa,
        relief.set_gauge_pressure_pa + relief.regulation_range_pa,
    );
    let acc = &params.supply.accumulator;
    let p_atm = acc.atmospheric_pressure_pa;
    let pv0 = (acc.precharge_gauge_pressure_pa + p_atm) * acc.precharge_gas_volume_m3;
    let mut charged_at = None;
    let mut worst_pv: f64 = 0.0;
    for s in &run.trajectory.samples {
        let p = gauge_pressure(&model, &s.x);
        let v = s.x[model.gas_volume_index()];
        worst_pv = worst_pv.max(((p + p_atm) * v / pv0 - 1.0).abs());
        if charged_at.is_none() && p >= lo {
            charged_at = Some(s.t_s);
        }
        if charged_at.is_some() {
            assert!(
                p >= lo && p <= hi,
                "t = {}: p = {p} outside [{lo}, {hi}]",
                s.t_s
            );
        }
    }
    let charged_at = charged_at.unwrap();
    // 0.95 cm³ at about 1.66 cm³/s.
    assert!(charged_at > 0.4 && charged_at < 0.8, "{charged_at}");
    // Isothermal gas, absolute pressure: p V constant (rounding only).
    assert!(worst_pv < 1e-12, "{worst_pv}");
    assert_ledger_closes(&run, 1e-6);
    let l = &run.ledger;
    // 0.5 cm³ delivered at about 690 kPa, and the line loss is far below 1 % of it (T4).
    assert!(
        (l.hydraulic_work_delivered_j / (0.5e-6 * 690e3) - 1.0).abs() < 0.01,
        "{}",
        l.report()
    );
    assert!(l.line_loss_j > 0.0 && l.line_loss_j < 1e-4 * l.hydraulic_work_delivered_j);
    eprintln!("charging run: charged at {charged_at} s\n{}", l.report());
}

#[test]
fn intermittent_pumping_switches_at_the_band_edges() {
    let mut params = table3_params();
    params.operation = PumpOperation::Intermittent;
    let step = |start_s: f64| DemandStep {
        start_s,
        end_s: start_s + 0.5,
        flow_m3_per_s: 4.0e-6,
    };
    params.demand = DemandProfile {
        steps: vec![step(0.2), step(2.0)],
    };
    let (model, run) = run(&params, 5.0, 5000);
    assert_eq!(run.outcome, SupplyOutcome::Completed);
    let sw = &params.supply.pressure_switch;
    let (p_low, p_high) = (sw.low_gauge_pressure_pa, sw.high_gauge_pressure_pa);
    let motor = model.slots().motor_switch.unwrap().index();
    let switches: Vec<_> = run
        .trajectory
        .events
        .iter()
        .filter(|e| matches!(e.event, EventKind::Guard(_)))
        .collect();
    // Off at the start (charged), on when the second draw crosses P_low, off at P_high.
    assert_eq!(switches.len(), 2, "{:?}", run.trajectory.events);
    assert_eq!(
        (switches[0].old_mode[motor], switches[0].new_mode[motor]),
        (0, 1)
    );
    assert_eq!(
        (switches[1].old_mode[motor], switches[1].new_mode[motor]),
        (1, 0)
    );
    let p_on = gauge_pressure(&model, &switches[0].x_before);
    let p_off = gauge_pressure(&model, &switches[1].x_before);
    assert!((p_on - p_low).abs() < 1e-3, "{p_on}");
    assert!((p_off - p_high).abs() < 1e-3, "{p_off}");
    // The event times agree with the sampled pressure trace (1 ms samples): the first sample
    // at or below P_low, and the first at or above P_high after it, follow within one sample.
    let samples = &run.trajectory.samples;
    let first = |from: f64, pred: &dyn Fn(f64) -> bool| {
        samples
            .iter()
            .find(|s| s.t_s > from && pred(gauge_pressure(&model, &s.x)))
            .map(|s| s.t_s)
            .unwrap()
    };
    let t_low = first(0.0, &|p| p <= p_low);
    let t_high = first(t_low, &|p| p >= p_high);
    let (t_on, t_off) = (switches[0].t_s, switches[1].t_s);
    assert!(
        t_on <= t_low && t_low - t_on <= 1e-3 + 1e-12,
        "{t_on} vs {t_low}"
    );
    assert!(
        t_off <= t_high && t_high - t_off <= 1e-3 + 1e-12,
        "{t_off} vs {t_high}"
    );
    // Switch-on during the second draw (2.0 s + 0.39 cm³ / 4 cm³/s), off after the refill.
    assert!(t_on > 2.0 && t_on < 2.2, "{t_on}");
    assert!(t_off > 3.5 && t_off < 5.0, "{t_off}");
    // While the motor is off the pressure stays inside the band, except for the small
    // overshoot while the rotor coasts down after switch-off (the pump still delivers).
    let mut overshoot: f64 = 0.0;
    for s in samples.iter().filter(|s| s.mode[motor] == 0) {
        let p = gauge_pressure(&model, &s.x);
        overshoot = overshoot.max(p - p_high);
        assert!(
            p >= p_low - 1e-3 && p <= p_high + 200.0,
            "t = {}: {p}",
            s.t_s
        );
    }
    assert!(overshoot > 0.0);
    assert_ledger_closes(&run, 1e-6);
    // The relief (set at P_high) barely cracks during that overshoot.
    assert!(
        run.ledger.relief_loss_j < 1e-3 * run.ledger.electrical_input_j,
        "{}",
        run.ledger.report()
    );
    eprintln!(
        "intermittent: on at {t_on} s (p = {p_on} Pa), off at {t_off} s (p = {p_off} Pa), \
         coast-down overshoot {overshoot} Pa\n{}",
        run.ledger.report()
    );
}

#[test]
fn emptying_the_accumulator_stops_the_run_with_a_flag() {
    let mut params = table3_params();
    // 20 cm³/s for 5 s: far more than the 25 cm³ of liquid plus what the pump adds.
    params.demand = DemandProfile::single(0.1, 5.0, 100e-6);
    let (model, run) = run(&params, 6.0, 60);
    let SupplyOutcome::AccumulatorEmpty { t_s } = run.outcome else {
        panic!("{:?}", run.outcome);
    };
    assert!(run.trajectory.stopped_by_event);
    assert_eq!(run.trajectory.final_t_s, t_s);
    // 25 cm³ at (20 − about 1.7) cm³/s after 0.1 s.
    assert!(t_s > 1.3 && t_s < 1.5, "{t_s}");
    let x = &run.trajectory.final_x;
    assert!(x.iter().all(|v| v.is_finite()));
    let v_tot = params.supply.accumulator.total_volume_m3;
    assert!((x[model.gas_volume_index()] / v_tot - 1.0).abs() < 1e-9);
    assert_ledger_closes(&run, 1e-6);
    eprintln!("emptied at {t_s} s\n{}", run.ledger.report());
}

#[test]
fn literal_eq17_file_runs_and_keeps_gauge_p_v_constant() {
    let literal = include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/params/table3_supply_literal_eq17.json"
    ));
    let mut params =
        SupplyScenarioParams::from_json(MOTOR_JSON, literal, TABLE3_VOLTAGE_V).unwrap();
    params.demand = DemandProfile::single(0.2, 0.3, 1e-6);
    let (model, run) = run(&params, 0.6, 60);
    assert_eq!(run.outcome, SupplyOutcome::Completed);
    let acc = &params.supply.accumulator;
    assert_eq!(acc.atmospheric_pressure_pa, 0.0);
    let pv0 = acc.precharge_gauge_pressure_pa * acc.precharge_gas_volume_m3;
    for s in &run.trajectory.samples {
        let pv = gauge_pressure(&model, &s.x) * s.x[model.gas_volume_index()];
        assert!((pv / pv0 - 1.0).abs() < 1e-12);
    }
    assert_ledger_closes(&run, 1e-6);
}

#[test]
fn assembled_jacobian_matches_central_differences() {
    let params = table3_params();
    let model = SupplyModel::new(&params).unwrap();
    let a = model.assembly();
    let n = a.n_states();
    let (i, w) = model.motor_indices();
    let g = model.gas_volume_index();
    // Below the set pressure, inside the regulation range, and spinning up backwards.
    for (current, speed, gas, demand) in [
        (0.6, 450.0, 25.5e-6, 2e-6),
        (1.3, 300.0, 24.9e-6, 5e-6),
        (8.0, -0.3, 26.0e-6, 0.0),
    ] {
        let mut x = vec![0.0; n];
        x[i] = current;
        x[w] = speed;
        x[g] = gas;
        let mut ext = [0.0; 2];
        let (voltage, demand_input) = model.inputs();
        ext[voltage.0] = 8.0;
        ext[demand_input.0] = demand;
        let mut jac = vec![0.0; n * n];
        a.jacobian(0.0, &x, &ext, &mut jac).unwrap();
        // Step scale per state: 1 (A, rad/s, J), the charge gas volume for the accumulator.
        let scale = |c: usize| if c == g { 25e-6 } else { 1.0 };
        for c in 0..n {
            let h = 1e-6 * x[c].abs().max(scale(c));
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[c] += h;
            xm[c] -= h;
            let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
            a.rhs(0.0, &xp, &ext, &mut fp).unwrap();
            a.rhs(0.0, &xm, &ext, &mut fm).unwrap();
            for r in 0..n {
                let fd = (fp[r] - fm[r]) / (2.0 * h);
                let an = jac[r * n + c];
                let row_scale = (0..n).fold(0.0_f64, |m, k| m.max(jac[r * n + k].abs()));
                assert!(
                    (an - fd).abs() <= 1e-5 * an.abs().max(fd.abs()) + 1e-8 * row_scale,
                    "J[{r}][{c}] analytic {an:e} vs fd {fd:e} at x = {x:?}"
                );
            }
        }
    }
}

/// Table 3 value scaled by a factor in [0.7, 1.3].
fn around() -> impl Strategy<Value = f64> {
    0.7..1.3f64
}

proptest! {
    #![proptest_config(ProptestConfig {
        rng_seed: RngSeed::Fixed(0x00f4_2004),
        ..ProptestConfig::with_cases(16)
    })]

    /// Electrical energy in = every named loss + stored changes + hydraulic work delivered,
    /// to 1e-6 of the input, over random valid parameters within ±30 % of Table 3 and both
    /// operations.
    #[test]
    fn ledger_closes_over_random_valid_parameters(
        motor in proptest::collection::vec(around(), 7),
        hydraulic in proptest::collection::vec(around(), 7),
        demand_volume_m3 in 1e-6..4e-6f64,
        demand_start_s in 0.05..0.5f64,
        intermittent in any::<bool>(),
    ) {
        let mut p = table3_params();
        p.voltage_v *= motor[0];
        let m = &mut p.motor;
        m.armature_resistance_ohm *= motor[1];
        m.armature_inductance_h *= motor[2];
        m.torque_constant_n_m_per_a *= motor[3];
        m.back_emf_constant_v_s_per_rad = m.torque_constant_n_m_per_a;
        m.rotor_inertia_kg_m2 *= motor[4];
        m.viscous_friction_n_m_s_per_rad *= motor[5];
        m.coulomb_friction_torque_n_m *= motor[6];
        let s = &mut p.supply;
        s.pump.displacement_m3_per_rev *= hydraulic[0];
        s.accumulator.total_volume_m3 *= hydraulic[1];
        s.accumulator.precharge_gas_volume_m3 *= hydraulic[2].min(1.0);
        s.relief.regulation_range_pa *= hydraulic[3];
        s.relief.max_area_m2 *= hydraulic[4];
        s.line.loss_coefficient *= hydraulic[5];
        // Operating pressure: charge, relief set point and switch band scale together.
        let p_op = s.accumulator.precharge_gauge_pressure_pa * hydraulic[6];
        s.accumulator.precharge_gauge_pressure_pa = p_op;
        s.relief.set_gauge_pressure_pa = p_op;
        s.relief.regulation_range_pa *= hydraulic[6];
        s.pressure_switch.low_gauge_pressure_pa = 0.9 * p_op;
        s.pressure_switch.high_gauge_pressure_pa = p_op;
        // Valid: the relief's rated flow exceeds the pump flow at the no-load speed.
        let model = SupplyModel::new(&p).unwrap();
        let mp = &p.motor;
        let no_load_speed = p.voltage_v / mp.back_emf_constant_v_s_per_rad;
        let max_pump_flow = p.supply.pump.displacement_m3_per_rev * no_load_speed / TAU;
        prop_assume!(model.supply().relief().rated_flow_m3_per_s() > max_pump_flow);
        if intermittent {
            // Off at the start; the draw crosses P_low (at most 0.5 cm³ below 0.915 P_op),
            // so the motor starts during the run.
            p.operation = PumpOperation::Intermittent;
            p.initial_gauge_pressure_pa = Some(0.915 * p_op);
        }
        p.demand = DemandProfile::single(demand_start_s, 0.4, demand_volume_m3);
        let (_, run) = run(&p, 1.0, 4);
        prop_assert_eq!(run.outcome, SupplyOutcome::Completed);
        let l = &run.ledger;
        prop_assert!(l.electrical_input_j > 0.0, "{}", l.report());
        prop_assert!(l.relative_residual() < 1e-6, "{}", l.report());
        for e in &l.blocks {
            prop_assert!(e.residual_j().abs() < 1e-6 * l.electrical_input_j, "{:?}", e);
        }
    }
}

fn out_of_range_name(err: coupled_sim::SimError) -> &'static str {
    match err {
        coupled_sim::SimError::Param(sim_core::ParamError::OutOfRange { name, .. }) => name,
        other => panic!("expected a range error, got {other}"),
    }
}

/// Issue 19: inputs the validators let through (a 1 TV, a 1 MV and a 1e-300 V supply, a
/// 1 m³/s muscle demand, a run of 1e-300 s) are refused by name before anything runs.
#[test]
fn inputs_outside_their_physical_range_are_refused_by_name() {
    for voltage_v in [1e12, 1e6, 1e-300] {
        let mut p = table3_params();
        p.voltage_v = voltage_v;
        assert_eq!(
            out_of_range_name(SupplyModel::new(&p).err().unwrap()),
            "voltage_v"
        );
    }
    let mut p = table3_params();
    p.demand = DemandProfile::single(0.5, 0.5, 0.5);
    assert_eq!(
        out_of_range_name(SupplyModel::new(&p).err().unwrap()),
        "flow_m3_per_s"
    );
    let model = SupplyModel::new(&table3_params()).unwrap();
    let config = model.default_config(RTOL);
    let err = model.run(1e-300, &[0.0], &config).err().unwrap();
    assert!(err.to_string().contains("[1e-6, 1000000]"), "{err}");
    assert_eq!(out_of_range_name(err), "t_end_s");
    let err = model.run(1.0, &[0.0], &model.default_config(1e-300));
    assert_eq!(out_of_range_name(err.err().unwrap()), "rtol");
}

/// Issue 19: a demand that drains the charged accumulator in 50 ms mostly delivers energy
/// stored before the run, not the motor's; the ratio delivered / electrical input is then no
/// efficiency (here about -1.7), and `Model::simulate` refuses it instead of returning it.
#[test]
fn an_efficiency_outside_0_1_is_refused_not_returned() {
    use coupled_sim::{Model, RunSettings, SimError};
    let mut p = table3_params();
    p.demand = DemandProfile::single(0.01, 0.05, 20e-6);
    let model = SupplyModel::build(&p).unwrap();
    let settings = RunSettings {
        t_end_s: 1.0,
        output_times_s: vec![0.0, 1.0],
        rtol: 1e-6,
    };
    match model.simulate(&settings) {
        Err(SimError::Unphysical {
            name: "efficiency",
            value,
            ..
        }) => assert!(!(0.0..=1.0).contains(&value), "{value}"),
        other => panic!("{other:?}"),
    }
}
