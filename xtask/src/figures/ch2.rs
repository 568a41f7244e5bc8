//! Chapter II figures: the climbing robot's muscle (quasi-static actuator efficiency) and its
//! electrohydraulic supply (motor start-up transient).

use fam_model::{Fam, FamParams, ForceLawParams, QuasiStaticActuator, QuasiStaticRegime};
use sim_core::{Signal, units};

use super::inputs::{linspace, load_params};
use super::{Claim, FigureCtx, Verdict};
use crate::XtaskError;

/// Operating pressure of the prototype robot, 689 kPa (100 psi, Table 3) \[Pa\].
const OPERATING_PRESSURE_PA: f64 = 689.0e3;

/// Fig. 8: quasi-static actuator efficiency (eq. 34) against contraction for initial braid angles
/// of 5–40°, ideal and non-ideal (γ_F, k_ε and static braid friction of the Table 3 muscle).
pub(crate) fn fig08(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let base: FamParams = load_params(ctx, "muscle", "table3_fam.json")?;
    let angles_deg = [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0];
    let mut variants = Vec::new();
    for alpha0_deg in angles_deg {
        let mut params = base.clone();
        params.geometry.initial_braid_angle_rad = alpha0_deg * units::DEG;
        variants.push((format!("alpha0_{alpha0_deg:02}deg"), params));
    }
    ctx.note(
        "sweep: initial braid angle; gamma_F, k_eps, friction and all other Table 3 values held \
         fixed (model-reconstruction.md gap 9)",
    );
    let trend = efficiency_curves(ctx, &variants)?;
    ctx.claim(Claim {
        id: "T7",
        text: "the ideal FAM has an actuator efficiency of 1 at every initial braid angle; in the \
               non-ideal FAM both the maximum strain and the efficiency fall as the angle grows",
        dissertation_value: None,
        model_value: Some(trend.ideal_deviation),
        unit: "-",
        criterion: format!(
            "largest |eta_ideal - 1| over all curves (model_value) below 1e-9, and the non-ideal \
             free strain and peak efficiency fall strictly from 5 to 40 deg (free strain falls: \
             {}, peak efficiency falls: {})",
            trend.free_strain_falls, trend.peak_falls
        ),
        verdict: trend.verdict(),
        calibrated: false,
        basis: "Table 3 muscle; friction constants assumed (data/params/table3_fam.json)",
    })
}

/// Fig. 12: quasi-static actuator efficiency against contraction for braid radii of
/// 1.5–6.5 mm, ideal and non-ideal (Table 3 muscle otherwise).
pub(crate) fn fig12(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    let base: FamParams = load_params(ctx, "muscle", "table3_fam.json")?;
    let mut variants = Vec::new();
    for r0_mm in [1.5, 2.5, 3.5, 4.5, 5.5, 6.5] {
        let mut params = base.clone();
        params.geometry.initial_braid_radius_m = r0_mm * units::MM;
        let tag = format!("{r0_mm}").replace('.', "p");
        variants.push((format!("r0_{tag}mm"), params));
    }
    ctx.note(
        "sweep: initial braid radius; gamma_F, k_eps, friction and all other Table 3 values held \
         fixed (model-reconstruction.md gap 9)",
    );
    let trend = efficiency_curves(ctx, &variants)?;
    // The sweep runs from small to large radius, so T13's "fall as radius decreases" is a
    // rise along it: reverse the curves' order.
    let trend = Trend {
        free_strain_falls: trend.free_strain_rises,
        peak_falls: trend.peak_rises,
        ..trend
    };
    ctx.claim(Claim {
        id: "T13",
        text: "the ideal FAM has an actuator efficiency of 1 at every radius (1.5-6.5 mm); the \
               non-ideal peak strain and peak efficiency fall as the radius decreases",
        dissertation_value: None,
        model_value: Some(trend.ideal_deviation),
        unit: "-",
        criterion: format!(
            "largest |eta_ideal - 1| over all curves (model_value) below 1e-9, and the non-ideal \
             free strain and peak efficiency fall strictly from 6.5 to 1.5 mm (free strain \
             falls: {}, peak efficiency falls: {})",
            trend.free_strain_falls, trend.peak_falls
        ),
        verdict: trend.verdict(),
        calibrated: false,
        basis: "Table 3 muscle; friction constants assumed (data/params/table3_fam.json)",
    })
}

/// How the curves of a sweep change along it, for the trend claims.
struct Trend {
    /// Largest |η_ideal − 1| over every point of every curve.
    ideal_deviation: f64,
    free_strain_falls: bool,
    free_strain_rises: bool,
    peak_falls: bool,
    peak_rises: bool,
}

impl Trend {
    fn verdict(&self) -> Verdict {
        Verdict::of(self.ideal_deviation < 1e-9 && self.free_strain_falls && self.peak_falls)
    }
}

/// One table per muscle variant: contraction from 0 to the non-ideal free strain, with the
/// ideal (`γ_F = k_ε = 1`, no friction) and non-ideal efficiencies; plus each curve's end
/// points and peak as values; returns the trends along the sweep.
fn efficiency_curves(
    ctx: &mut FigureCtx,
    variants: &[(String, FamParams)],
) -> Result<Trend, XtaskError> {
    let n_points = ctx.resolution(11, 101);
    let p = OPERATING_PRESSURE_PA;
    ctx.value("gauge_pressure", "Pa", p)?;
    ctx.note(
        "non-ideal: corrected force (eq. 9) minus quasi-static braid friction at x_dot -> 0+ \
         (f = f_s, model-reconstruction.md gap 8); ideal: gamma_F = k_eps = 1, no friction, \
         whose efficiency is 1 up to its free strain 1 - 1/(sqrt(3) cos alpha0)",
    );
    let columns = [
        Signal::new("contraction", "-"),
        Signal::new("efficiency_ideal", "-"),
        Signal::new("efficiency_non_ideal", "-"),
    ];
    let mut summary = Vec::new();
    let mut ideal_deviation = 0.0_f64;
    for (tag, params) in variants {
        let real = Fam::new(params.clone())?;
        let mut ideal_params = params.clone();
        ideal_params.force_law = ForceLawParams::Ideal;
        ideal_params.friction = None;
        let ideal = Fam::new(ideal_params)?;
        let ideal_act = QuasiStaticActuator::new(ideal.force_law(), None);
        let real_act = real.quasi_static(QuasiStaticRegime::Static);
        let free_real = real_act.free_strain(p)?;
        let free_ideal = ideal.geometry().ideal_free_strain();
        let mut rows = Vec::with_capacity(n_points);
        let mut peak = 0.0_f64;
        for eps in linspace(0.0, free_real, n_points) {
            let eta_real = real_act.efficiency(eps, p)?;
            peak = peak.max(eta_real);
            let eta_ideal = ideal_act.efficiency(eps, p)?;
            ideal_deviation = ideal_deviation.max((eta_ideal - 1.0).abs());
            rows.push([eps, eta_ideal, eta_real]);
        }
        ctx.table(tag, &columns, &rows)?;
        ctx.value(&format!("free_strain_non_ideal_{tag}"), "-", free_real)?;
        ctx.value(&format!("free_strain_ideal_{tag}"), "-", free_ideal)?;
        ctx.value(&format!("peak_efficiency_non_ideal_{tag}"), "-", peak)?;
        summary.push((tag.clone(), free_real, peak));
    }
    let falls = |pick: fn(&(String, f64, f64)) -> f64| {
        summary.windows(2).all(|w| pick(&w[1]) < pick(&w[0]))
    };
    let rises = |pick: fn(&(String, f64, f64)) -> f64| {
        summary.windows(2).all(|w| pick(&w[1]) > pick(&w[0]))
    };
    Ok(Trend {
        ideal_deviation,
        free_strain_falls: falls(|s| s.1),
        free_strain_rises: rises(|s| s.1),
        peak_falls: falls(|s| s.2),
        peak_rises: rises(|s| s.2),
    })
}

/// Fig. 5: motor current from switch-on (start-up spike, then steady) at 8 V against the
/// charged accumulator: the coupled supply of `coupled_sim::supply` in continuous operation
/// (Table 3 motor and supply), with speed and accumulator pressure alongside. Model trace only:
/// the dissertation's measured curve is not in the seed.
pub(crate) fn fig05(ctx: &mut FigureCtx) -> Result<(), XtaskError> {
    use coupled_sim::supply::{
        DemandProfile, PumpOperation, SupplyModel, SupplyScenarioParams, TABLE3_VOLTAGE_V,
    };

    let motor: dc_motor::DcMotorParams = load_params(ctx, "motor", "table3_motor.json")?;
    let supply: hydraulics::SupplyParams = load_params(ctx, "supply", "table3_supply.json")?;
    let params = SupplyScenarioParams {
        motor,
        supply,
        voltage_v: TABLE3_VOLTAGE_V,
        operation: PumpOperation::Continuous,
        demand: DemandProfile::none(),
        initial_gauge_pressure_pa: None,
    };
    let t_end_s = 0.5;
    ctx.input("scenario", &params)?;
    ctx.input("t_end_s", &t_end_s)?;
    let model = SupplyModel::new(&params).map_err(XtaskError::model)?;
    let config = model.default_config(1e-8);
    ctx.input("solver", &config)?;
    // Dense near the spike (the electrical and mechanical time constants are 0.25 and
    // 1.45 ms), coarser while the relief settles.
    let (dt_spike, dt_mid, dt_tail): (f64, f64, f64) =
        ctx.resolution((1e-4, 2e-3, 2.5e-2), (1e-5, 2.5e-4, 2.5e-3));
    let mut times: Vec<f64> = Vec::new();
    for (t0, t1, dt) in [
        (0.0, 5e-3, dt_spike),
        (5e-3, 5e-2, dt_mid),
        (5e-2, t_end_s, dt_tail),
    ] {
        let n = ((t1 - t0) / dt).round() as usize;
        times.extend((0..n).map(|k| t0 + (t1 - t0) * k as f64 / n as f64));
    }
    times.push(t_end_s);
    let run = model
        .run(t_end_s, &times, &config)
        .map_err(XtaskError::model)?;
    let trajectory = &run.trajectory;
    ctx.stats("solver", &trajectory.stats)?;
    let mut rows = Vec::with_capacity(trajectory.samples.len());
    for s in &trajectory.samples {
        let pt = model.point(s.t_s, &s.x, &s.mode)?;
        rows.push([
            s.t_s,
            pt.armature_current_a,
            pt.shaft_speed_rad_per_s,
            pt.accumulator_gauge_pressure_pa,
        ]);
    }
    ctx.table(
        "startup",
        &[
            Signal::new("time", "s"),
            Signal::new("current", "A"),
            Signal::new("speed", "rad/s"),
            Signal::new("accumulator_gauge_pressure", "Pa"),
        ],
        &rows,
    )?;

    let (peak_time, peak_current) =
        rows.iter()
            .map(|r| (r[0], r[1]))
            .fold(
                (0.0, f64::NEG_INFINITY),
                |a, b| if b.1 > a.1 { b } else { a },
            );
    let last = rows.last().copied().unwrap_or_default();
    let (settled_current, settled_speed, settled_pressure) = (last[1], last[2], last[3]);
    // Settling: the last sample outside ±2 % of the final current.
    let settling_time = rows
        .iter()
        .rev()
        .find(|r| (r[1] - settled_current).abs() > 0.02 * settled_current.abs())
        .map_or(0.0, |r| r[0]);
    let m = model.motor();
    let tau_pump =
        params.supply.pump.displacement_m3_per_rev * settled_pressure / std::f64::consts::TAU;
    let closed_form = m
        .steady_state(TABLE3_VOLTAGE_V, tau_pump)
        .map_err(XtaskError::model)?;
    ctx.value("peak_current", "A", peak_current)?;
    ctx.value("peak_current_time", "s", peak_time)?;
    ctx.value("settled_current", "A", settled_current)?;
    ctx.value("settled_speed", "rad/s", settled_speed)?;
    ctx.value("settled_accumulator_gauge_pressure", "Pa", settled_pressure)?;
    ctx.value("settling_time_current_2pct", "s", settling_time)?;
    ctx.value(
        "closed_form_current_at_settled_pressure",
        "A",
        closed_form.armature_current_a,
    )?;
    ctx.value(
        "closed_form_speed_at_settled_pressure",
        "rad/s",
        closed_form.shaft_speed_rad_per_s,
    )?;
    ctx.value(
        "stall_current",
        "A",
        TABLE3_VOLTAGE_V / m.params().armature_resistance_ohm,
    )?;
    let ledger = &run.ledger;
    ctx.value("ledger_electrical_input", "J", ledger.electrical_input_j)?;
    for (name, value) in ledger.terms() {
        ctx.value(&format!("ledger_{name}"), "J", value)?;
    }
    ctx.value("ledger_relative_residual", "-", ledger.relative_residual())?;
    ctx.note(
        "model trace; the measured curve is not available in the seed (dissertation Fig. 5 \
         compares it with an experiment)",
    );
    ctx.note(
        "scenario: switch closes at t = 0 with I = 0, w = 0 (Table 1); 8 V; continuous \
         operation, the relief valve (set 689 kPa, 6.89 kPa regulation range) bypasses the pump \
         flow; accumulator at its charge point (689 kPa gauge, 50 % gas); no muscle demand (the \
         valve timing of the experiment is not known, so the first climbing step is left out)",
    );
    ctx.note(
        "pressures: data/params/table3_supply.json reads 689 kPa as gauge with the gas law in \
         absolute pressure (p_atm = 101325 Pa); the literal eq. 17 on gauge numbers \
         (table3_supply_literal_eq17.json) is not used here",
    );
    ctx.note(
        "Coulomb friction 6.36e-3 N*m derived from the Table 3 no-load current (gap 7); ideal \
         pump loaded by the accumulator pressure from the first instant (P D / 2 pi = 2.52e-3 \
         N*m); the peak stays below the stall current V/R because the rotor accelerates within \
         the electrical time constant",
    );
    ctx.claim(Claim {
        id: "T3",
        text: "the predicted motor current matches the measured start-up spike and the final \
               steady-state current",
        dissertation_value: None,
        model_value: Some(peak_current),
        unit: "A",
        criterion: format!(
            "the measured curve is not in the seed, so there is nothing to compare; the model's \
             peak current (model_value) is {peak_current:.4} A at {:.3} ms and it settles to \
             {settled_current:.4} A at {settled_speed:.2} rad/s (closed form at the settled \
             pressure: {:.4} A)",
            peak_time * 1e3,
            closed_form.armature_current_a
        ),
        verdict: Verdict::NotCheckable,
        calibrated: false,
        basis: "Table 3 motor and supply (data/params/table3_motor.json, table3_supply.json); \
                Coulomb friction and accumulator size assumed",
    })
}
