//! `cargo xtask soak [--cases N] [--seed S]`: the energy-ledger property at scale (issue 19).
//!
//! For each scenario kind (the electrohydraulic supply, the climbing robot, the Chapter IV
//! tracking scenario, and the system kind: the supply's system file,
//! `data/scenarios/systems/supply_continuous.toml`, with every block's parameters drawn as the
//! supply's are) `N` random valid systems (default 256) are built and run through the one
//! generic path every front end uses, [`coupled_sim::Model`]: `build` from parameters, then
//! `simulate`. Each system scales the example's physical parameters (voltage, motor constants,
//! pump displacement, accumulator size and pressure, muscle and leg sizes, masses, path) by
//! independent log-uniform factors, in a region where the example's design still works (a
//! factor 2 either way for most; the constraints the designs rely on, such as a relief whose
//! rated flow exceeds the largest pump flow, are kept by construction). A system that the
//! validators refuse is counted as `refused` (none should be: the region lies inside the
//! physical ranges). Every run that completes is checked by `Model::simulate` itself (the
//! ledger threshold of [`coupled_sim::model::LEDGER_RESIDUAL_FLOOR`], efficiencies in
//! `[0, 1]`); the soak reports, per kind, the worst relative ledger residual
//! `|residual| / energy in`, the runs' outcomes, the runs refused for an efficiency outside
//! `[0, 1]` (none since efficiencies are net of storage: a drained accumulator counts as energy
//! drawn), and every failed run with its error.
//!
//! The random numbers come from a SplitMix64 generator seeded by `--seed` (default
//! 0x19_50a6), so a soak is reproducible; CI runs a short fixed-seed sample as a test.

use coupled_sim::robot::{RobotModel, RobotParams};
use coupled_sim::supply::{DemandProfile, PumpOperation, SupplyModel, SupplyScenarioParams};
use coupled_sim::tracking::{Actuator, TrackingCase, TrackingModel, TrackingParams};
use coupled_sim::{EndTime, Model, RunSettings, SimError};
use dc_motor::DcMotorParams;
use hydraulics::SupplyParams;
use rayon::prelude::*;
use recruitment::BundleParams;
use serde_json::{Value, json};
use std::collections::BTreeMap;
use systems::{SystemDefinition, SystemModel};

use crate::XtaskError;

const MOTOR: &str = include_str!("../../data/params/table3_motor.json");
const SUPPLY: &str = include_str!("../../data/params/table3_supply.json");
const FAM: &str = include_str!("../../data/params/table3_fam.json");
const LEG: &str = include_str!("../../data/params/hoeken_leg.json");
const ROBOT: &str = include_str!("../../data/params/climbing_robot.json");
const CH4_SUPPLY: &str = include_str!("../../data/params/ch4_supply.json");
const CH4_BUNDLE: &str = include_str!("../../data/params/ch4_avr_bundle.json");
const CH4_CASE: &str = include_str!("../../data/params/ch4_tracking.json");
/// The supply as a system file: its blocks, wires and components are what the system kind
/// soaks; only the parameters are drawn.
const SUPPLY_SYSTEM: &str = include_str!("../../data/scenarios/systems/supply_continuous.toml");

/// Relative tolerance of every soak run: the examples' (data/scenarios/*.toml).
const RTOL: f64 = 1e-6;

/// Default number of systems per kind.
const DEFAULT_CASES: usize = 256;

/// Default seed.
const DEFAULT_SEED: u64 = 0x0019_50a6;

/// The flags of `cargo xtask soak`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::Args)]
pub(crate) struct Cli {
    /// Systems per scenario kind (at least 1).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_CASES, value_parser = at_least_one)]
    pub cases: usize,
    /// Seed of the random systems' generator.
    #[arg(long, value_name = "S", default_value_t = DEFAULT_SEED)]
    pub seed: u64,
}

/// `--cases`'s value parser: a whole number of at least 1.
fn at_least_one(value: &str) -> Result<usize, String> {
    match value.parse() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err("needs a whole number of at least 1".to_owned()),
    }
}

/// SplitMix64 (Steele, Lea and Flood 2014): small, fast and good enough to draw parameters.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Log-uniform factor in `[1/spread, spread)`.
    fn factor(&mut self, spread: f64) -> f64 {
        spread.powf(self.uniform(-1.0, 1.0))
    }
}

/// A scenario kind the soak draws systems of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    /// The Table 3 supply with a muscle demand.
    Supply,
    /// The Chapter II climbing robot.
    Robot,
    /// The Chapter IV tracking scenario.
    Tracking,
    /// A system file (`kind = "system"`): the continuous supply built from blocks.
    System,
}

/// Every kind, in report order.
pub(crate) const KINDS: [Kind; 4] = [Kind::Supply, Kind::Robot, Kind::Tracking, Kind::System];

/// What one kind's soak found.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct KindReport {
    /// The kind.
    pub kind: Kind,
    /// Runs that completed and passed `simulate`'s checks.
    pub passed: usize,
    /// How the passed runs ended (`completed`, `accumulator_empty`, `cannot_lift`, ...).
    pub outcomes: BTreeMap<&'static str, usize>,
    /// Systems the validators refused (parameter errors).
    pub refused: Vec<String>,
    /// Runs refused for an efficiency outside `[0, 1]` ([`SimError::Unphysical`]). Not a
    /// ledger failure; counted apart so that a definition that lets one through shows (with
    /// efficiencies net of storage, 0 of 1024 in the seed-1659046 soak).
    pub unphysical: Vec<String>,
    /// Runs that failed (integration errors, a ledger that does not close, an efficiency
    /// outside `[0, 1]`), with their case number and error.
    pub failed: Vec<(usize, String)>,
    /// Worst relative ledger residual over the passed runs, with its case number.
    pub worst: (usize, f64),
}

/// One parsed set of the example parameters every system is drawn around.
struct Bases {
    supply: SupplyScenarioParams,
    robot: RobotParams,
    /// Every actuator with every pump operation (each operation brings its own settings,
    /// such as the compensator of variable displacement).
    tracking: Vec<TrackingParams>,
    /// The supply's system file, as a JSON tree whose block parameters are replaced.
    system: Value,
}

fn bases() -> Result<Bases, SimError> {
    let motor = DcMotorParams::from_json(MOTOR)?;
    let ch4_supply = SupplyParams::from_json(CH4_SUPPLY)?;
    let bundle = sim_core::ParamFile::<BundleParams>::from_json(CH4_BUNDLE)?.params;
    let case = TrackingCase::from_json(CH4_CASE)?;
    let mut tracking = Vec::new();
    for actuator in [Actuator::Semu, Actuator::Avr] {
        for operation in [
            PumpOperation::Continuous,
            PumpOperation::Intermittent,
            PumpOperation::VariableDisplacement,
        ] {
            tracking.push(case.params(&motor, &ch4_supply, &bundle, actuator, operation, 0.24)?);
        }
    }
    let system: Value = toml::from_str(SUPPLY_SYSTEM).map_err(|e| {
        SimError::Param(sim_core::ParamError::Parse {
            message: format!("data/scenarios/systems/supply_continuous.toml: {e}"),
        })
    })?;
    Ok(Bases {
        system,
        supply: SupplyScenarioParams::from_json(MOTOR, SUPPLY, 8.0)?,
        robot: RobotParams::from_json(FAM, LEG, MOTOR, SUPPLY, ROBOT)?,
        tracking,
    })
}

/// Scales the motor's constants (keeping `k_t = k_b`) and the voltage.
fn draw_motor(rng: &mut Rng, motor: &mut DcMotorParams, voltage_v: &mut f64) {
    *voltage_v *= rng.factor(1.5);
    motor.armature_resistance_ohm *= rng.factor(2.0);
    motor.armature_inductance_h *= rng.factor(2.0);
    motor.torque_constant_n_m_per_a *= rng.factor(1.3);
    motor.back_emf_constant_v_s_per_rad = motor.torque_constant_n_m_per_a;
    motor.rotor_inertia_kg_m2 *= rng.factor(2.0);
    motor.viscous_friction_n_m_s_per_rad *= rng.factor(2.0);
    motor.coulomb_friction_torque_n_m *= rng.factor(2.0);
}

/// Scales the accumulator, the relief and the line; the operating pressure moves the charge,
/// the relief set point and range and the switch band together, and the relief's area follows
/// the pump's largest flow so that it can always bypass it (the design rule of Table 3's file).
fn draw_supply(rng: &mut Rng, s: &mut SupplyParams, max_pump_flow_m3_per_s: f64) {
    let pressure = rng.factor(1.5);
    let volume = rng.factor(2.0);
    let a = &mut s.accumulator;
    a.total_volume_m3 *= volume;
    a.min_gas_volume_m3 *= volume;
    a.precharge_gas_volume_m3 *= volume;
    a.precharge_gauge_pressure_pa *= pressure;
    let r = &mut s.relief;
    r.set_gauge_pressure_pa *= pressure;
    r.regulation_range_pa *= pressure * rng.factor(1.5);
    let p_rated = r.set_gauge_pressure_pa + r.regulation_range_pa;
    let area_for_flow = max_pump_flow_m3_per_s
        / (r.discharge_coefficient * (2.0 * p_rated / s.fluid.density_kg_per_m3).sqrt());
    r.max_area_m2 = r.max_area_m2.max(2.0 * area_for_flow) * rng.factor(1.5).max(1.0);
    let sw = &mut s.pressure_switch;
    sw.low_gauge_pressure_pa *= pressure;
    sw.high_gauge_pressure_pa *= pressure;
    s.line.loss_coefficient *= rng.factor(3.0);
}

/// Largest pump flow: displacement times the no-load speed `V / k_b`.
fn max_pump_flow(motor: &DcMotorParams, s: &SupplyParams, voltage_v: f64) -> f64 {
    s.pump.displacement_m3_per_rev * voltage_v
        / motor.back_emf_constant_v_s_per_rad
        / std::f64::consts::TAU
}

fn draw_supply_kind(rng: &mut Rng, base: &SupplyScenarioParams) -> SupplyScenarioParams {
    let mut p = base.clone();
    draw_motor(rng, &mut p.motor, &mut p.voltage_v);
    p.supply.pump.displacement_m3_per_rev *= rng.factor(2.0);
    let q_max = max_pump_flow(&p.motor, &p.supply, p.voltage_v);
    draw_supply(rng, &mut p.supply, q_max);
    if rng.unit() < 0.5 {
        p.operation = PumpOperation::Intermittent;
        p.initial_gauge_pressure_pa = Some(0.95 * p.supply.pressure_switch.high_gauge_pressure_pa);
    }
    // A muscle fill of a fraction of the accumulator's liquid, over 0.1-0.8 s.
    let a = &p.supply.accumulator;
    let liquid = a.total_volume_m3 - a.precharge_gas_volume_m3;
    p.demand = DemandProfile::single(
        rng.uniform(0.05, 0.5),
        rng.uniform(0.1, 0.8),
        liquid * rng.uniform(0.02, 0.2),
    );
    p
}

fn draw_robot(rng: &mut Rng, base: &RobotParams) -> RobotParams {
    let mut p = base.clone();
    draw_motor(rng, &mut p.motor, &mut p.setup.voltage_v);
    let setup = &mut p.setup;
    setup.body.mass_kg *= rng.factor(2.0);
    setup.body.leg_damping_n_s_per_m = rng.uniform(0.0, 2.0);
    setup.gait.steps = 2;
    let g = &mut p.fam.geometry;
    g.initial_braid_radius_m *= rng.factor(1.3);
    g.initial_length_m *= rng.factor(1.2);
    g.initial_braid_angle_rad = rng.uniform(25.0, 40.0).to_radians();
    if let Some(f) = p.fam.friction.as_mut() {
        f.contact_ratio *= rng.factor(2.0);
    }
    p.supply.pump.displacement_m3_per_rev *= rng.factor(1.5);
    let q_max = max_pump_flow(&p.motor, &p.supply, p.setup.voltage_v);
    draw_supply(rng, &mut p.supply, q_max);
    p
}

fn draw_tracking(rng: &mut Rng, bases: &[TrackingParams]) -> TrackingParams {
    let mut p = bases[(rng.next_u64() % bases.len() as u64) as usize].clone();
    draw_motor(rng, &mut p.motor, &mut p.voltage_v);
    let l = &mut p.load;
    l.mass_kg *= rng.factor(1.5);
    l.path.amplitude_m *= rng.uniform(0.5, 1.0);
    l.path.frequency_hz *= rng.factor(2.0);
    l.controller.natural_frequency_rad_per_s *= rng.factor(1.5);
    l.controller.damping_ratio *= rng.factor(1.5);
    p
}

/// The supply's system file with the parameters of `p` in its blocks and components
/// (continuous pumping: the file has no pressure switch). Block and component names are the
/// file's; a name the file does not have leaves the tree unchanged, and the build then fails
/// on the file's own include, so a renamed block cannot be soaked silently with its defaults.
fn supply_system(base: &Value, p: &SupplyScenarioParams) -> Result<SystemDefinition, SimError> {
    let mut tree = base.clone();
    let s = &p.supply;
    let initial = p
        .initial_gauge_pressure_pa
        .unwrap_or(s.accumulator.precharge_gauge_pressure_pa);
    let step = p.demand.steps.first();
    let edges = step.map_or(json!([]), |d| {
        json!([[d.start_s, d.flow_m3_per_s], [d.end_s, 0.0]])
    });
    let params = |value: Result<Value, serde_json::Error>| value.map_err(json_error);
    let blocks = [
        ("motor", params(serde_json::to_value(&p.motor))?),
        ("pump", params(serde_json::to_value(&s.pump))?),
        (
            "accumulator",
            json!({ "accumulator": params(serde_json::to_value(&s.accumulator))?,
                    "initial_gauge_pressure_pa": initial }),
        ),
        (
            "relief",
            json!({ "fluid": params(serde_json::to_value(&s.fluid))?,
                    "relief": params(serde_json::to_value(&s.relief))? }),
        ),
        (
            "demand",
            json!({ "fluid": params(serde_json::to_value(&s.fluid))?,
                    "line": params(serde_json::to_value(&s.line))? }),
        ),
    ];
    let components = [
        ("voltage", json!({ "value": p.voltage_v })),
        ("demand", json!({ "initial": 0.0, "edges": edges })),
    ];
    let replace = |list: &mut Value, name: &str, value: &Value| {
        if let Some(item) = list
            .as_array_mut()
            .and_then(|items| items.iter_mut().find(|b| b["name"] == name))
        {
            item["params"] = value.clone();
        }
    };
    for (name, value) in &blocks {
        replace(&mut tree["block"], name, value);
    }
    for (name, value) in &components {
        replace(&mut tree["component"], name, value);
    }
    if let Some(map) = tree.as_object_mut() {
        // The file's `kind` and `[run]` belong to famsim, not to the definition.
        map.remove("kind");
        map.remove("run");
    }
    serde_json::from_value(tree).map_err(json_error)
}

/// A JSON (de)serialization error of a drawn system, as the parameter error it is.
fn json_error(e: serde_json::Error) -> SimError {
    SimError::Param(sim_core::ParamError::Parse {
        message: e.to_string(),
    })
}

/// Settings of one run: the model's own end time, or two path periods for the tracking
/// scenario, and a handful of samples (the soak checks the ledger, not the traces).
fn settings(end: EndTime, t_given_s: f64) -> RunSettings {
    let t_end_s = match end {
        EndTime::Given => t_given_s,
        EndTime::Own { max_s } => max_s,
    };
    RunSettings {
        t_end_s,
        output_times_s: vec![0.0, t_end_s],
        rtol: RTOL,
    }
}

/// Builds and runs one system; its relative ledger residual and outcome, or the error.
fn run_one<M: Model>(params: &M::Params, t_given_s: f64) -> Result<(f64, &'static str), SimError> {
    let model = M::build(params)?;
    let run = model.simulate(&settings(model.end_time(), t_given_s))?;
    let input = run.ledger.first().map_or(0.0, |r| r.1);
    let residual = run.ledger.last().map_or(0.0, |r| r.1);
    let relative = if input == 0.0 {
        0.0
    } else {
        (residual / input).abs()
    };
    Ok((relative, run.outcome))
}

/// Runs case `k` of `kind`, drawn from its own generator (`seed` mixed with kind and case, so
/// a case reproduces alone).
fn case(bases: &Bases, kind: Kind, seed: u64, k: usize) -> Result<(f64, &'static str), SimError> {
    let mut rng = Rng(seed ^ ((kind as u64) << 56) ^ (k as u64).wrapping_mul(0x2545_f491));
    match kind {
        Kind::Supply => run_one::<SupplyModel>(&draw_supply_kind(&mut rng, &bases.supply), 2.0),
        Kind::Robot => run_one::<RobotModel>(&draw_robot(&mut rng, &bases.robot), 0.0),
        Kind::Tracking => {
            let p = draw_tracking(&mut rng, &bases.tracking);
            let t_end_s = 2.0 / p.load.path.frequency_hz;
            run_one::<TrackingModel>(&p, t_end_s)
        }
        Kind::System => {
            let p = draw_supply_kind(&mut rng, &bases.supply);
            run_one::<SystemModel>(&supply_system(&bases.system, &p)?, 2.0)
        }
    }
}

/// Soaks every kind with `cli.cases` systems each.
pub(crate) fn soak(cli: &Cli) -> Result<Vec<KindReport>, XtaskError> {
    let bases = bases().map_err(|e| XtaskError::Model(Box::new(e)))?;
    Ok(KINDS
        .iter()
        .map(|&kind| {
            let results: Vec<_> = (0..cli.cases)
                .into_par_iter()
                .map(|k| (k, case(&bases, kind, cli.seed, k)))
                .collect();
            let mut report = KindReport {
                kind,
                passed: 0,
                outcomes: BTreeMap::new(),
                refused: Vec::new(),
                unphysical: Vec::new(),
                failed: Vec::new(),
                worst: (0, 0.0),
            };
            for (k, result) in results {
                match result {
                    Ok((residual, outcome)) => {
                        report.passed += 1;
                        *report.outcomes.entry(outcome).or_default() += 1;
                        if residual > report.worst.1 {
                            report.worst = (k, residual);
                        }
                    }
                    Err(SimError::Param(e)) => report.refused.push(format!("case {k}: {e}")),
                    Err(e @ SimError::Unphysical { .. }) => {
                        report.unphysical.push(format!("case {k}: {e}"));
                    }
                    Err(e) => report.failed.push((k, e.to_string())),
                }
            }
            report
        })
        .collect())
}

/// `cargo xtask soak`: runs [`soak`] and prints one line per kind; fails if any run failed or
/// any system was refused (an efficiency outside `[0, 1]` is reported, not a failure).
pub(crate) fn main(cli: &Cli) -> Result<(), XtaskError> {
    let start = std::time::Instant::now();
    let reports = soak(cli)?;
    let mut bad = 0;
    for r in &reports {
        println!(
            "{:?}: {} passed {:?}, {} refused, {} with an efficiency outside [0, 1], {} failed; \
             worst relative ledger residual {:.3e} (case {})",
            r.kind,
            r.passed,
            r.outcomes,
            r.refused.len(),
            r.unphysical.len(),
            r.failed.len(),
            r.worst.1,
            r.worst.0
        );
        for line in &r.refused {
            println!("  refused {line}");
        }
        for line in &r.unphysical {
            println!("  {line}");
        }
        for (k, e) in &r.failed {
            println!("  failed case {k}: {e}");
        }
        bad += r.refused.len() + r.failed.len();
    }
    println!(
        "soak: {} cases per kind, seed {}, {:.1} s",
        cli.cases,
        cli.seed,
        start.elapsed().as_secs_f64()
    );
    if bad > 0 {
        return Err(XtaskError::Invalid(format!(
            "soak: {bad} cases refused or failed"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The CI sample of the soak (issue 19): a few fixed-seed systems of every kind build, run
    /// and close their ledger to `simulate`'s threshold; none is refused.
    #[test]
    fn a_fixed_seed_sample_of_every_kind_closes_its_ledger() {
        let reports = soak(&Cli {
            cases: 3,
            seed: DEFAULT_SEED,
        })
        .unwrap();
        assert_eq!(reports.len(), KINDS.len());
        for r in &reports {
            assert!(r.refused.is_empty() && r.failed.is_empty(), "{r:?}");
            assert_eq!(r.passed + r.unphysical.len(), 3, "{r:?}");
            assert!(
                r.worst.1 < coupled_sim::model::LEDGER_RESIDUAL_FLOOR,
                "{r:?}"
            );
        }
    }

    #[test]
    fn the_command_line_takes_cases_and_seed() {
        use clap::error::ErrorKind;
        let parse = |line: &str| crate::parse_flags::<Cli>(&format!("soak {line}"));
        assert_eq!(parse("--cases 8 --seed 42"), Ok(Cli { cases: 8, seed: 42 }));
        // The defaults the module doc states: 256 systems per kind, seed 0x19_50a6.
        assert_eq!(
            parse(""),
            Ok(Cli {
                cases: 256,
                seed: 0x0019_50a6
            })
        );
        assert_eq!(parse("--cases 0"), Err(ErrorKind::ValueValidation));
        assert_eq!(parse("--cases 8x"), Err(ErrorKind::ValueValidation));
        assert_eq!(parse("--seed -1"), Err(ErrorKind::UnknownArgument));
        assert_eq!(parse("--seed"), Err(ErrorKind::InvalidValue));
        assert_eq!(parse("--bogus 1"), Err(ErrorKind::UnknownArgument));
    }
}
