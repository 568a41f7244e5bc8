//! Closed-form references: the gas law, the accumulator's energy and limits, the relief's set
//! pressure, the orifice law, the pump (eq. 22), the line loss claim, the switch and the valve.

use crate::{LITERAL_JSON, table3, table3_params};
use hydraulics::{
    Accumulator, AccumulatorLimit, Fluid, FluidParams, MotorSwitch, Orifice, OrificeParams,
    ReliefState, Supply, ValvePosition, muscle_gauge_pressure_pa, polytropic_compression_work_j,
    regularised_sqrt, regularised_sqrt_slope, route_muscle_flow,
};
use sim_core::testing::close;
use sim_core::{EnergyAccounting, Subsystem};
use std::f64::consts::PI;

const P_ATM: f64 = 101_325.0;

#[test]
fn table3_file_holds_the_table3_numbers() {
    let p = table3_params();
    assert_eq!(p.pump.displacement_m3_per_rev, 0.023e-6);
    assert_eq!(p.accumulator.total_volume_m3, 50e-6);
    assert_eq!(p.accumulator.precharge_gas_volume_m3, 0.5 * 50e-6);
    assert_eq!(p.accumulator.precharge_gauge_pressure_pa, 689e3);
    assert_eq!(p.accumulator.polytropic_exponent, 1.0);
    assert_eq!(p.relief.set_gauge_pressure_pa, 689e3);
    assert_eq!(p.line.loss_coefficient, 10.0);
    assert_eq!(p.line.accumulator_area_m2, 4.9e-4);
    assert_eq!(p.fluid.density_kg_per_m3, 998.0);
    // A_m,inlet = π r0², r0 = 3.225 mm, to the 5 digits written in the file.
    assert!(close(
        p.line.inlet_area_m2,
        PI * 3.225e-3 * 3.225e-3,
        2e-5,
        0.0
    ));
    let supply = table3();
    let mut x0 = [0.0];
    supply.accumulator().initial_state(&mut x0);
    assert_eq!(x0[0], 25e-6);
    assert!(close(
        supply.accumulator().gauge_pressure_pa(x0[0]).unwrap(),
        689e3,
        1e-15,
        0.0
    ));
}

/// Isothermal: (p_g + p_atm)·V_g is the same at every gas volume (eq. 17 in absolute
/// pressure); with p_atm = 0 (the literal file) p_g·V_g is. Tolerance 1e-13: one powf and a
/// few roundings.
#[test]
fn isothermal_accumulator_keeps_p_v_constant() {
    let acc = table3();
    let acc = acc.accumulator();
    let literal = Supply::from_json(LITERAL_JSON).unwrap();
    let lit = literal.accumulator();
    let c_abs = (689e3 + P_ATM) * 25e-6;
    let c_lit = 689e3 * 25e-6;
    for k in 0..=20 {
        let v = 2.5e-6 + (50e-6 - 2.5e-6) * f64::from(k) / 20.0;
        let p = acc.gauge_pressure_pa(v).unwrap();
        assert!(close((p + P_ATM) * v, c_abs, 1e-13, 0.0), "{v} {p}");
        assert!(close(
            lit.gauge_pressure_pa(v).unwrap() * v,
            c_lit,
            1e-13,
            0.0
        ));
        // The inverse relation returns the volume.
        assert!(close(acc.gas_volume_at_m3(p).unwrap(), v, 1e-12, 0.0));
    }
    // Delivering two Table 3 muscles' worth (2 × 3.691 cm³) from 25 cm³ of gas drops the gauge
    // pressure to 790.3·25/32.382 − 101.3 = 508.8 kPa (absolute law) or 531.9 kPa (literal).
    let v = 25e-6 + 2.0 * 3.691e-6;
    assert!((acc.gauge_pressure_pa(v).unwrap() - 508.8e3).abs() < 0.1e3);
    assert!((lit.gauge_pressure_pa(v).unwrap() - 531.9e3).abs() < 0.1e3);
}

#[test]
fn polytropic_accumulator_keeps_p_v_n_constant() {
    let mut p = table3_params().accumulator;
    p.polytropic_exponent = 1.4;
    let acc = Accumulator::new(p).unwrap();
    let c = (689e3 + P_ATM) * 25e-6_f64.powf(1.4);
    for v in [3e-6, 10e-6, 25e-6, 40e-6, 50e-6] {
        let pa = acc.absolute_pressure_pa(v).unwrap();
        assert!(close(pa * v.powf(1.4), c, 1e-13, 0.0));
    }
}

/// E(V) = ∫_V^{V_acc} (p_abs − p_atm) dV against a 2000-panel Simpson rule (error ~1e-12
/// relative for this smooth integrand), isothermal and polytropic, and its zero at empty.
#[test]
fn stored_energy_is_the_gauge_compression_work() {
    for n in [1.0, 1.4, 1.0 + 1e-9] {
        let mut p = table3_params().accumulator;
        p.polytropic_exponent = n;
        let acc = Accumulator::new(p).unwrap();
        let (a, b) = (10e-6, 50e-6);
        let m = 2000;
        let h = (b - a) / f64::from(m);
        let f = |v: f64| acc.gauge_pressure_pa(v).unwrap();
        let mut s = f(a) + f(b);
        for k in 1..m {
            let w = if k % 2 == 1 { 4.0 } else { 2.0 };
            s += w * f(a + f64::from(k) * h);
        }
        let simpson = s * h / 3.0;
        let e = acc.stored_energy_at_j(a).unwrap();
        assert!(close(e, simpson, 1e-10, 0.0), "n = {n}: {e} vs {simpson}");
        assert_eq!(acc.stored_energy_at_j(50e-6).unwrap(), 0.0);
    }
    // Isothermal closed form: p_i V_i ln(V_a/V_b).
    let w = polytropic_compression_work_j(790_325.0, 25e-6, 1.0, 50e-6, 25e-6);
    assert!(close(w, 790_325.0 * 25e-6 * 2f64.ln(), 1e-15, 0.0));
}

/// Empty and full are guard zeros with a defined hard stop, never NaN.
#[test]
fn accumulator_limits_are_guarded_and_clamped() {
    let supply = table3();
    let acc = supply.accumulator();
    let (v_tot, v_min) = (50e-6, 2.5e-6);
    assert_eq!(acc.empty_guard_m3(v_tot), 0.0);
    assert_eq!(acc.full_guard_m3(v_min), 0.0);
    assert!(acc.empty_guard_m3(25e-6) > 0.0 && acc.full_guard_m3(25e-6) > 0.0);
    assert_eq!(acc.limit(25e-6), AccumulatorLimit::Normal);
    assert_eq!(acc.limit(v_tot), AccumulatorLimit::Empty);
    assert_eq!(acc.limit(v_min), AccumulatorLimit::Full);
    let mut d = [0.0];
    // Empty: drawing more liquid is refused, refilling is accepted.
    acc.eval_derivatives(0.0, &[v_tot * 1.001], &[-1e-6], &mut d)
        .unwrap();
    assert_eq!(d[0], 0.0);
    acc.eval_derivatives(0.0, &[v_tot * 1.001], &[1e-6], &mut d)
        .unwrap();
    assert_eq!(d[0], -1e-6);
    // Full: charging more is refused, discharging is accepted.
    acc.eval_derivatives(0.0, &[v_min * 0.999], &[1e-6], &mut d)
        .unwrap();
    assert_eq!(d[0], 0.0);
    acc.eval_derivatives(0.0, &[v_min * 0.999], &[-1e-6], &mut d)
        .unwrap();
    assert_eq!(d[0], 1e-6);
    // Past a limit the pressure is the limit pressure (continuous, zero slope), finite.
    let p_empty = acc.gauge_pressure_pa(v_tot).unwrap();
    assert!(close(p_empty, 790_325.0 * 0.5 - P_ATM, 1e-14, 0.0));
    assert_eq!(acc.gauge_pressure_pa(1.5 * v_tot).unwrap(), p_empty);
    assert_eq!(acc.pressure_slope_pa_per_m3(1.5 * v_tot).unwrap(), 0.0);
    let p_full = acc.gauge_pressure_pa(v_min).unwrap();
    assert_eq!(acc.gauge_pressure_pa(0.0).unwrap(), p_full);
    assert!(p_full.is_finite());
    // Energy ledger while refused: no flow, no power.
    let flows = acc
        .power_flows(0.0, &[v_min * 0.999], &[1e-6], &mut [])
        .unwrap();
    assert_eq!((flows.input_w, flows.output_w), (0.0, 0.0));
    // Energy continues linearly beyond the limits (finite, consistent with the clamp).
    assert!(acc.stored_energy_at_j(-1e-6).unwrap().is_finite());
}

/// Against a surplus flow from 1 % to 100 % of the rated flow, the continuous relief settles
/// inside [p_set, p_set + Δp_reg]; found by bisection of Q_r(p) = Q (monotone in p).
#[test]
fn relief_holds_its_set_pressure_within_the_regulation_range() {
    let supply = table3();
    let r = supply.relief();
    let (p_set, range) = (689e3, 6.89e3);
    let rated = r.rated_flow_m3_per_s();
    // C_d A_max √(2/ρ) · r(695.89 kPa) = 2.614e-6 m³/s, above the 1.67 cm³/s pump flow.
    assert!((rated - 2.614e-6).abs() < 1e-9, "{rated}");
    assert_eq!(r.flow_m3_per_s(p_set).unwrap(), 0.0); // tight valve, closed at p_set
    for frac in [0.01, 0.1, 0.5, 0.64, 0.99, 1.0] {
        let q = frac * rated;
        let (mut lo, mut hi) = (0.0, 2.0 * p_set);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if r.flow_m3_per_s(mid).unwrap() < q {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let p = 0.5 * (lo + hi);
        assert!(
            p >= p_set && p <= p_set + range * (1.0 + 1e-9),
            "{frac}: {p}"
        );
    }
    // Ideal mode: the state machine and its guard.
    let st = r.ideal_next_state(ReliefState::Closed, 689e3, 1e-6);
    assert_eq!(st, ReliefState::Bypassing);
    assert_eq!(r.ideal_guard(ReliefState::Closed, 689e3, 1e-6), 0.0);
    assert_eq!(r.ideal_bypass_flow_m3_per_s(st, 1e-6), 1e-6);
    assert!(close(r.ideal_bypass_power_w(st, 1e-6), 0.689, 1e-12, 0.0));
    assert_eq!(r.ideal_next_state(st, 689e3, -1e-7), ReliefState::Closed);
    assert_eq!(
        r.ideal_next_state(ReliefState::Closed, 600e3, 1e-6),
        ReliefState::Closed
    );
    assert_eq!(r.ideal_bypass_flow_m3_per_s(ReliefState::Closed, 1e-6), 0.0);
}

/// Away from 0 the orifice is Cd A √(2Δp/ρ) (relative error ¼(Δp_t/Δp)² ≤ 2.5e-5 at
/// Δp ≥ 100 Δp_t); through 0 it is odd, continuous and has the finite slope 1/√Δp_t.
#[test]
fn orifice_matches_the_square_root_law_and_is_smooth_through_zero() {
    let fluid = Fluid::new(FluidParams {
        density_kg_per_m3: 998.0,
    })
    .unwrap();
    let o = Orifice::new(
        OrificeParams {
            discharge_coefficient: 0.7,
            max_area_m2: 1e-6,
            transition_pressure_pa: 1e3,
        },
        &fluid,
    )
    .unwrap();
    for dp in [1e5_f64, 3e5, 689e3, 2e6] {
        let exact = 0.7 * 1e-6 * (2.0 * dp / 998.0).sqrt();
        let q = o.flow_m3_per_s(dp, 1.0).unwrap();
        let bound = 0.25 * (1e3 / dp) * (1e3 / dp) * 1.01;
        assert!(close(q, exact, bound, 0.0), "{dp}: {q} vs {exact}");
        assert!(close(o.flow_m3_per_s(-dp, 1.0).unwrap(), -q, 1e-15, 0.0));
        assert!(close(
            o.flow_m3_per_s(dp, 0.5).unwrap(),
            0.5 * q,
            1e-15,
            0.0
        ));
        assert!(close(
            o.dissipated_power_w(dp, 1.0).unwrap(),
            q * dp,
            1e-15,
            0.0
        ));
    }
    assert_eq!(o.flow_m3_per_s(0.0, 1.0).unwrap(), 0.0);
    assert!(close(
        regularised_sqrt_slope(0.0, 1e3),
        1.0 / 1e3f64.sqrt(),
        1e-15,
        0.0
    ));
    // C¹ through 0: the slope changes continuously across tiny ±Δp (left and right agree).
    let (l, r) = (
        regularised_sqrt_slope(-1e-6, 1e3),
        regularised_sqrt_slope(1e-6, 1e3),
    );
    assert!(close(l, r, 1e-15, 0.0) && l.is_finite());
    // Monotone: the flow increases with Δp across the transition.
    let mut prev = f64::NEG_INFINITY;
    for k in -100..=100 {
        let v = regularised_sqrt(f64::from(k) * 50.0, 1e3);
        assert!(v > prev);
        prev = v;
    }
    let (d_dp, d_u) = o.flow_partials(0.0, 1.0).unwrap();
    assert!(d_dp.is_finite() && d_dp > 0.0 && d_u == 0.0);
}

/// Eq. 22 and the ideal flow at the Table 3 operating point: τ = 2.52e-3 N·m at 689 kPa,
/// Q = 1.66 cm³/s at 453 rad/s; ideal pump has no losses.
#[test]
fn pump_torque_and_flow_at_the_operating_point() {
    let supply = table3();
    let pump = supply.pump();
    let pt = pump.evaluate(453.0, 689e3).unwrap();
    assert!(close(
        pt.torque_n_m,
        689e3 * 2.3e-8 / (2.0 * PI),
        1e-15,
        0.0
    ));
    assert!((pt.torque_n_m - 2.52e-3).abs() < 0.005e-3);
    assert!((pt.flow_m3_per_s - 1.66e-6).abs() < 0.005e-6);
    assert_eq!(pump.losses(453.0, 689e3).unwrap().total_w(), 0.0);
    // With efficiencies, the pumping quadrant far from 0 is the textbook form.
    let mut p = table3_params().pump;
    p.volumetric_efficiency = 0.9;
    p.mechanical_efficiency = 0.8;
    let lossy = hydraulics::Pump::new(p).unwrap();
    let pt = lossy.evaluate(453.0, 689e3).unwrap();
    assert!(close(
        pt.flow_m3_per_s,
        0.9 * 2.3e-8 * 453.0 / (2.0 * PI),
        1e-12,
        0.0
    ));
    assert!(close(
        pt.torque_n_m,
        689e3 * 2.3e-8 / (2.0 * PI * 0.8),
        1e-12,
        0.0
    ));
    // Back-driven (ω < 0 at start-up): losses stay non-negative.
    assert!(lossy.losses(-50.0, 689e3).unwrap().total_w() >= 0.0);
}

/// The line loss at ẋ = 5 cm/s of the Table 3 FAM (Q_m = dV/dx·ẋ with dV/dx ≈ 5·A_in, so v ≈ 5ẋ)
/// is ~30 Pa·k_fl/… far below 1 % of P_acc (dissertation claim), and its power is Δp_l·Q_m.
#[test]
fn line_loss_is_below_one_percent_of_the_accumulator_pressure() {
    let supply = table3();
    let line = supply.line();
    let a_in = 3.2674e-5;
    let q_m = 0.25 * a_in; // v = 0.25 m/s
    let pt = line.evaluate(689e3, 0.0, q_m).unwrap();
    // k_fl ρ v²/2 = 10 · 998 · 0.0625 / 2 = 311.9 Pa.
    assert!(close(
        pt.loss_pressure_pa,
        10.0 * 998.0 * 0.0625 / 2.0,
        1e-12,
        0.0
    ));
    assert!(pt.loss_pressure_pa < 0.01 * 689e3);
    assert!(close(
        pt.loss_power_w,
        pt.loss_pressure_pa * q_m,
        1e-15,
        0.0
    ));
    assert!(close(
        line.loss_power_w(q_m).unwrap(),
        pt.loss_power_w,
        1e-15,
        0.0
    ));
    // P_app = P_acc + ρ/2 [(Q_m/A_acc)² − v²] − loss.
    let expected = 689e3 + 0.5 * 998.0 * ((q_m / 4.9e-4).powi(2) - 0.0625) - pt.loss_pressure_pa;
    assert!(close(pt.inlet_gauge_pressure_pa, expected, 1e-14, 0.0));
    assert!((689e3 - pt.inlet_gauge_pressure_pa) < 0.01 * 689e3);
    // Reverse flow: the loss opposes it, the dissipation stays positive.
    let back = line.evaluate(689e3, 0.0, -q_m).unwrap();
    assert!(back.loss_pressure_pa < 0.0 && back.loss_power_w > 0.0);
}

#[test]
fn pressure_switch_has_hysteresis_and_guards() {
    let supply = table3();
    let sw = supply.pressure_switch();
    let (lo, hi) = (620.1e3, 689e3);
    assert_eq!(sw.initial_state(hi), MotorSwitch::Off);
    assert_eq!(sw.initial_state(lo), MotorSwitch::On);
    // Inside the band the state is kept either way.
    assert_eq!(sw.next_state(MotorSwitch::On, 650e3), MotorSwitch::On);
    assert_eq!(sw.next_state(MotorSwitch::Off, 650e3), MotorSwitch::Off);
    assert_eq!(sw.next_state(MotorSwitch::On, hi), MotorSwitch::Off);
    assert_eq!(sw.next_state(MotorSwitch::Off, lo), MotorSwitch::On);
    assert_eq!(sw.guard_pa(MotorSwitch::On, hi), 0.0);
    assert_eq!(sw.guard_pa(MotorSwitch::Off, lo), 0.0);
    assert!(
        sw.guard_pa(MotorSwitch::On, 650e3) > 0.0 && sw.guard_pa(MotorSwitch::Off, 650e3) > 0.0
    );
    assert_eq!(sw.motor_voltage_v(MotorSwitch::On, 8.0), 8.0);
    assert_eq!(sw.motor_voltage_v(MotorSwitch::Off, 8.0), 0.0);
}

#[test]
fn on_off_valve_routes_and_sets_pressure() {
    assert_eq!(
        muscle_gauge_pressure_pa(ValvePosition::Supply, 680e3),
        Some(680e3)
    );
    assert_eq!(
        muscle_gauge_pressure_pa(ValvePosition::Vent, 680e3),
        Some(0.0)
    );
    assert_eq!(muscle_gauge_pressure_pa(ValvePosition::Closed, 680e3), None);
    let f = route_muscle_flow(ValvePosition::Supply, 1e-6);
    assert_eq!((f.from_supply_m3_per_s, f.to_tank_m3_per_s), (1e-6, 0.0));
    let f = route_muscle_flow(ValvePosition::Vent, -1e-6);
    assert_eq!((f.from_supply_m3_per_s, f.to_tank_m3_per_s), (0.0, 1e-6));
    let f = route_muscle_flow(ValvePosition::Closed, 1e-6);
    assert_eq!((f.from_supply_m3_per_s, f.to_tank_m3_per_s), (0.0, 0.0));
}

#[test]
fn modes_round_trip_through_their_integer_codes() {
    for m in [MotorSwitch::On, MotorSwitch::Off] {
        assert_eq!(MotorSwitch::from_code(m.code()), Some(m));
    }
    for m in [ReliefState::Closed, ReliefState::Bypassing] {
        assert_eq!(ReliefState::from_code(m.code()), Some(m));
    }
    for m in [
        ValvePosition::Closed,
        ValvePosition::Supply,
        ValvePosition::Vent,
    ] {
        assert_eq!(ValvePosition::from_code(m.code()), Some(m));
    }
    for m in [
        AccumulatorLimit::Normal,
        AccumulatorLimit::Empty,
        AccumulatorLimit::Full,
    ] {
        assert_eq!(AccumulatorLimit::from_code(m.code()), Some(m));
    }
    assert_eq!(MotorSwitch::from_code(2), None);
    assert_eq!(ValvePosition::from_code(-1), None);
    // Distinct codes within each mode type.
    assert_ne!(MotorSwitch::On.code(), MotorSwitch::Off.code());
    assert_ne!(ValvePosition::Supply.code(), ValvePosition::Vent.code());
}
