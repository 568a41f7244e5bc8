//! Bad parameters give the named `ParamError`; out-of-domain states give `EvalError`, never NaN
//! or a panic.

use crate::{TABLE3_JSON, table3, table3_params};
use hydraulics::{Accumulator, Orifice, OrificeParams, Pump, ReliefValve, Supply, SupplyParams};
use sim_core::{EnergyAccounting, EvalError, ParamError, Subsystem};

fn name_of(err: ParamError) -> &'static str {
    match err {
        ParamError::OutOfRange { name, .. } | ParamError::Inconsistent { name, .. } => name,
        ParamError::Parse { message } => panic!("unexpected parse error {message}"),
    }
}

#[test]
fn bad_component_parameters_are_named() {
    let mut p = table3_params();
    p.pump.displacement_m3_per_rev = -2.3e-8;
    assert_eq!(
        name_of(Supply::new(p).unwrap_err()),
        "displacement_m3_per_rev"
    );
    let mut p = table3_params();
    p.pump.volumetric_efficiency = 1.2;
    assert_eq!(
        name_of(Pump::new(p.pump).unwrap_err()),
        "volumetric_efficiency"
    );
    let mut p = table3_params();
    p.accumulator.total_volume_m3 = f64::NAN;
    assert_eq!(
        name_of(Accumulator::new(p.accumulator).unwrap_err()),
        "total_volume_m3"
    );
    let mut p = table3_params();
    p.accumulator.precharge_gas_volume_m3 = 60e-6; // more gas than the vessel holds
    assert_eq!(
        name_of(Accumulator::new(p.accumulator).unwrap_err()),
        "precharge_gas_volume_m3"
    );
    let mut p = table3_params();
    p.accumulator.min_gas_volume_m3 = 30e-6;
    assert_eq!(
        name_of(Accumulator::new(p.accumulator).unwrap_err()),
        "min_gas_volume_m3"
    );
    let mut p = table3_params();
    p.accumulator.polytropic_exponent = 0.9;
    assert_eq!(
        name_of(Accumulator::new(p.accumulator).unwrap_err()),
        "polytropic_exponent"
    );
    let mut p = table3_params();
    p.accumulator.precharge_gauge_pressure_pa = -2e5; // below vacuum
    assert!(matches!(
        Accumulator::new(p.accumulator).unwrap_err(),
        ParamError::Inconsistent {
            name: "precharge_gauge_pressure_pa",
            ..
        }
    ));
    let mut p = table3_params();
    p.fluid.density_kg_per_m3 = 0.0;
    assert_eq!(name_of(Supply::new(p).unwrap_err()), "density_kg_per_m3");
    let mut p = table3_params();
    p.relief.leakage_area_m2 = 2e-7; // larger than the open area
    let fluid = Supply::new(table3_params()).unwrap().fluid().clone();
    assert_eq!(
        name_of(ReliefValve::new(p.relief, &fluid).unwrap_err()),
        "leakage_area_m2"
    );
    let mut p = table3_params();
    p.relief.regulation_range_pa = -1.0;
    assert_eq!(name_of(Supply::new(p).unwrap_err()), "regulation_range_pa");
    let mut p = table3_params();
    p.line.loss_coefficient = -1.0;
    assert_eq!(name_of(Supply::new(p).unwrap_err()), "loss_coefficient");
    let mut p = table3_params();
    p.pressure_switch.low_gauge_pressure_pa = 700e3;
    assert!(matches!(
        Supply::new(p).unwrap_err(),
        ParamError::Inconsistent {
            name: "high_gauge_pressure_pa",
            ..
        }
    ));
    let bad_cd = OrificeParams {
        discharge_coefficient: 1.5,
        max_area_m2: 1e-6,
        transition_pressure_pa: 1e3,
    };
    assert_eq!(
        name_of(Orifice::new(bad_cd, &fluid).unwrap_err()),
        "discharge_coefficient"
    );
}

#[test]
fn unknown_or_missing_json_fields_are_parse_errors() {
    let typo = TABLE3_JSON.replace("\"loss_coefficient\"", "\"loss_coeff\"");
    match SupplyParams::from_json(&typo).unwrap_err() {
        ParamError::Parse { message } => assert!(message.contains("loss_coeff"), "{message}"),
        other => panic!("expected Parse, got {other:?}"),
    }
    let extra = TABLE3_JSON.replacen("\"fluid\": {", "\"fluid\": {\"viscosity_pa_s\": 1e-3, ", 1);
    assert!(matches!(
        Supply::from_json(&extra),
        Err(ParamError::Parse { .. })
    ));
    assert!(matches!(
        Supply::from_json("{\"params\": {}}"),
        Err(ParamError::Parse { .. })
    ));
    // Optional fields (pump efficiencies, exponent, atmosphere) may be omitted: defaults apply.
    let minimal = TABLE3_JSON
        .replace("\"volumetric_efficiency\": 1.0,", "")
        .replace("\"polytropic_exponent\": 1.0,", "");
    let p = SupplyParams::from_json(&minimal).unwrap();
    assert_eq!(p.pump.volumetric_efficiency, 1.0);
    assert_eq!(p.accumulator.polytropic_exponent, 1.0);
}

fn is_out_of_domain<T: std::fmt::Debug>(r: Result<T, EvalError>) -> bool {
    matches!(r, Err(EvalError::OutOfDomain { .. }))
}

#[test]
fn out_of_domain_states_and_inputs_are_eval_errors() {
    let supply = table3();
    let acc = supply.accumulator();
    let mut d = [0.0];
    let mut y = [0.0; 2];
    for v in [f64::NAN, -1e-6, f64::INFINITY] {
        assert!(is_out_of_domain(acc.eval_derivatives(
            0.0,
            &[v],
            &[0.0],
            &mut d
        )));
        assert!(is_out_of_domain(acc.eval_outputs(
            0.0,
            &[v],
            &[0.0],
            &mut y
        )));
        assert!(is_out_of_domain(acc.power_flows(
            0.0,
            &[v],
            &[0.0],
            &mut []
        )));
        assert!(is_out_of_domain(acc.gauge_pressure_pa(v)));
    }
    assert!(is_out_of_domain(acc.eval_derivatives(
        0.0,
        &[25e-6],
        &[f64::NAN],
        &mut d
    )));
    assert!(is_out_of_domain(acc.gas_volume_at_m3(-2e5)));
    let pump = supply.pump();
    assert!(is_out_of_domain(pump.evaluate(f64::NAN, 1e5)));
    assert!(is_out_of_domain(pump.power_flows(
        0.0,
        &[],
        &[1.0, f64::INFINITY],
        &mut [0.0; 2]
    )));
    assert!(is_out_of_domain(supply.relief().flow_m3_per_s(f64::NAN)));
    assert!(is_out_of_domain(supply.line().evaluate(
        689e3,
        f64::NAN,
        0.0
    )));
    let o = Orifice::new(
        OrificeParams {
            discharge_coefficient: 0.7,
            max_area_m2: 1e-6,
            transition_pressure_pa: 1e3,
        },
        supply.fluid(),
    )
    .unwrap();
    assert!(is_out_of_domain(o.flow_m3_per_s(1e5, 1.5)));
    assert!(is_out_of_domain(o.flow_m3_per_s(1e5, f64::NAN)));
    assert!(is_out_of_domain(o.flow_m3_per_s(f64::NAN, 0.5)));
    // Extreme but finite values stay finite.
    assert!(o.flow_m3_per_s(1e300, 1.0).unwrap().is_finite());
    assert!(acc.gauge_pressure_pa(1e300).unwrap().is_finite());
}

/// Sets one field of the supply parameters.
type Setter = fn(&mut SupplyParams);

/// Issue 19: pumps, vessels and pressures no laboratory or industrial system has are refused
/// by name; the Table 3 supply stays valid.
#[test]
fn values_outside_the_physical_range_of_a_supply_are_named() {
    let cases: [(&str, Setter); 7] = [
        ("displacement_m3_per_rev", |p| {
            p.pump.displacement_m3_per_rev = 1.0
        }),
        ("total_volume_m3", |p| p.accumulator.total_volume_m3 = 1e300),
        ("precharge_gauge_pressure_pa", |p| {
            p.accumulator.precharge_gauge_pressure_pa = 1e12
        }),
        ("set_gauge_pressure_pa", |p| {
            p.relief.set_gauge_pressure_pa = 1e-300
        }),
        ("density_kg_per_m3", |p| p.fluid.density_kg_per_m3 = 1e-3),
        ("inlet_area_m2", |p| p.line.inlet_area_m2 = 1e6),
        ("high_gauge_pressure_pa", |p| {
            p.pressure_switch.high_gauge_pressure_pa = 1e12
        }),
    ];
    for (name, set) in cases {
        let mut p = table3_params();
        set(&mut p);
        let err = Supply::new(p).unwrap_err();
        assert!(err.to_string().len() < 200, "{err}");
        assert_eq!(name_of(err), name);
    }
    assert!(Supply::new(table3_params()).is_ok());
}
