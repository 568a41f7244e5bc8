//! The assumptions `cargo xtask sensitivity` varies: every value of `data/params/` whose
//! `source` note calls it an assumption (or a numerical setting), and every discrete reading
//! (contact surface, stop angle, gas law, lag model, strain energy), each with the plausible
//! range it is varied over and the reason for that range.
//!
//! A setting is a list of [`Edit`]s (one assumption may sit in several files or fields, for
//! example the Ch. III bladder modulus of the four muscle files and the bundle's two units).
//! The two calibrated numbers of Ch. II (crank length, friction scale) are not here: they are
//! held or re-fitted around every setting (parent module).

use serde::Serialize;
use serde_json::{Value, json};

use crate::figures::Edit;

/// What kind of unknown an assumption is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum Kind {
    /// A number the dissertation does not give.
    Parameter,
    /// A choice between readings of the text (or of a missing table).
    Discrete,
    /// A numerical setting (regularisation, band, cycle count) that should not matter.
    Numerical,
}

/// One assumption and the settings it is tried at.
#[derive(Debug, Clone)]
pub(crate) struct Assumption {
    /// Snake-case id (`friction_static_coefficient`).
    pub(crate) id: &'static str,
    /// Dissertation chapter whose figures read it (`II`, `III`, `IV`).
    pub(crate) chapter: &'static str,
    /// Kind of unknown.
    pub(crate) kind: Kind,
    /// What is assumed, with its default.
    pub(crate) what: &'static str,
    /// Why the range tried is plausible.
    pub(crate) reason: &'static str,
    /// The settings tried (each replaces the default).
    pub(crate) settings: Vec<Setting>,
}

/// One tried value of an assumption: its label and the file edits that make it.
#[derive(Debug, Clone)]
pub(crate) struct Setting {
    /// The value in words (`0.03`, `lateral`, `65 deg`).
    pub(crate) label: String,
    /// The edits.
    pub(crate) edits: Vec<Edit>,
}

fn edit(file: &str, pointer: &str, value: Value) -> Edit {
    Edit {
        file: file.to_owned(),
        pointer: pointer.to_owned(),
        value,
    }
}

/// A setting putting `value` at every `(file, pointer)` of `at`.
fn set(label: impl Into<String>, at: &[(&str, &str)], value: &Value) -> Setting {
    Setting {
        label: label.into(),
        edits: at
            .iter()
            .map(|(file, pointer)| edit(file, pointer, value.clone()))
            .collect(),
    }
}

/// A number as a label: plain between 1e-3 and 1e5, else in exponent form.
fn label(v: f64) -> String {
    if v == 0.0 || (1e-3..1e5).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Settings putting each of `values` at every `(file, pointer)` of `at`.
fn each(at: &[(&str, &str)], values: &[f64]) -> Vec<Setting> {
    values
        .iter()
        .map(|&v| set(label(v), at, &json!(v)))
        .collect()
}

fn assumption(
    id: &'static str,
    chapter: &'static str,
    kind: Kind,
    what: &'static str,
    reason: &'static str,
    settings: Vec<Setting>,
) -> Assumption {
    Assumption {
        id,
        chapter,
        kind,
        what,
        reason,
        settings,
    }
}

const FAM: &str = "table3_fam.json";
const LEG: &str = "hoeken_leg.json";
const MOTOR: &str = "table3_motor.json";
const SUPPLY: &str = "table3_supply.json";
const ROBOT: &str = "climbing_robot.json";
const CH3_FILES: [&str; 4] = [
    "ch3_fam_t0p5mm.json",
    "ch3_fam_t1mm.json",
    "ch3_fam_t2mm.json",
    "ch3_fam_t3mm.json",
];
const PVR: &str = "ch3_pvr_bundle.json";
const CASE: &str = "ch3_case_study.json";
const CH4_SUPPLY: &str = "ch4_supply.json";
const TRACKING: &str = "ch4_tracking.json";
const AVR: &str = "ch4_avr_bundle.json";

/// `(file, pointer)` of a field of every Ch. III muscle: the four single-muscle files and
/// both units of the PVR bundle.
fn ch3_muscles(field: &str) -> Vec<(&'static str, String)> {
    let mut at: Vec<(&str, String)> = CH3_FILES.iter().map(|f| (*f, field.to_owned())).collect();
    at.extend((0..2).map(|u| (PVR, format!("/units/{u}/muscle{field}"))));
    at
}

/// `(file, pointer)` of a field of every unit's muscle of the Ch. IV AVR bundle.
fn avr_muscles(field: &str) -> Vec<(&'static str, String)> {
    (0..3)
        .map(|u| (AVR, format!("/units/{u}/muscle{field}")))
        .collect()
}

fn borrowed<'a>(at: &'a [(&'static str, String)]) -> Vec<(&'static str, &'a str)> {
    at.iter().map(|(f, p)| (*f, p.as_str())).collect()
}

/// An accumulator of total volume `total_m3` with half of it gas at the charge (the
/// dissertation's 50 % gas fraction kept) and `min_gas_m3` as its hard stop.
fn accumulator(file: &str, total_m3: f64, min_gas_m3: f64) -> Setting {
    Setting {
        label: format!("{} m^3", label(total_m3)),
        edits: vec![
            edit(file, "/accumulator/total_volume_m3", json!(total_m3)),
            edit(
                file,
                "/accumulator/precharge_gas_volume_m3",
                json!(0.5 * total_m3),
            ),
            edit(file, "/accumulator/min_gas_volume_m3", json!(min_gas_m3)),
        ],
    }
}

/// Every assumption of Ch. II-IV, in chapter order.
#[allow(clippy::too_many_lines)] // one table, one entry per assumption
pub(crate) fn all() -> Vec<Assumption> {
    use Kind::{Discrete, Numerical, Parameter};
    let deg = sim_core::units::DEG;
    vec![
        // ---- Ch. II: the robot's muscle friction (not in Table 3) ----
        assumption(
            "friction_static_coefficient",
            "II",
            Parameter,
            "braid static friction coefficient f_s = 0.015 (eq. 12; Capprin/actuatorDynamics)",
            "not in Table 3; taken from one independent Tondu-Lopez implementation, so halved and doubled",
            each(&[(FAM, "/friction/static_coefficient")], &[0.0075, 0.03]),
        ),
        assumption(
            "friction_kinetic_coefficient",
            "II",
            Parameter,
            "braid kinetic friction coefficient f_k = 0.105 (eq. 12)",
            "as f_s: one implementation's value, halved and doubled",
            each(&[(FAM, "/friction/kinetic_coefficient")], &[0.0525, 0.21]),
        ),
        assumption(
            "friction_stribeck_velocity",
            "II",
            Parameter,
            "Stribeck velocity x_dot_s = 0.15 m/s (eq. 12)",
            "as f_s: halved and doubled",
            each(
                &[(FAM, "/friction/stribeck_velocity_m_per_s")],
                &[0.075, 0.3],
            ),
        ),
        assumption(
            "friction_contact_surface",
            "II",
            Discrete,
            "contact surface of eq. 13 read as S-a, the fibre crossings",
            "the other reading of the text, the lateral (bladder-braid) surface",
            vec![set(
                "lateral",
                &[(FAM, "/friction/contact_surface")],
                &json!("lateral"),
            )],
        ),
        assumption(
            "friction_sign_smoothing_velocity",
            "II",
            Numerical,
            "tanh sign-smoothing velocity 1e-4 m/s of the braid friction",
            "numerical regularisation: halved and doubled (it should not matter)",
            each(
                &[(FAM, "/friction/sign_smoothing_velocity_m_per_s")],
                &[5e-5, 2e-4],
            ),
        ),
        // ---- Ch. II: the leg (no link lengths given) ----
        assumption(
            "leg_moment_arm",
            "II",
            Parameter,
            "muscle moment arm r5 = 30 mm (kept while L is calibrated)",
            "no dimension given; 25-35 mm spans legs the size of a 165 mm muscle",
            each(&[(LEG, "/moment_arm_m")], &[0.025, 0.035]),
        ),
        assumption(
            "leg_stop_angle",
            "II",
            Discrete,
            "upper crank stop at 75 deg",
            "no stop angle given; 65-85 deg keeps the leg assembled over its stroke",
            vec![
                set(
                    "65 deg",
                    &[(LEG, "/max_crank_angle_rad")],
                    &json!(65.0 * deg),
                ),
                set(
                    "85 deg",
                    &[(LEG, "/max_crank_angle_rad")],
                    &json!(85.0 * deg),
                ),
            ],
        ),
        assumption(
            "leg_claw_ratio",
            "II",
            Parameter,
            "claw at twice the crank-tip-to-rocker distance (claw ratio 2, standard Hoeken)",
            "no claw position given; 1.5-2.5 keeps a straight-line Hoeken path",
            each(&[(LEG, "/claw_ratio")], &[1.5, 2.5]),
        ),
        // ---- Ch. II: motor ----
        assumption(
            "motor_coulomb_torque",
            "II",
            Parameter,
            "Coulomb friction torque 6.36e-3 N m from the no-load pair (0.5 A, 17 000 rpm)",
            "half of it, and 8.0e-3 N m from the no-load speed consistent with k_b at 8 V (455 rad/s)",
            each(
                &[(MOTOR, "/coulomb_friction_torque_n_m")],
                &[3.18e-3, 8.0e-3],
            ),
        ),
        assumption(
            "motor_friction_regularisation",
            "II",
            Numerical,
            "Coulomb-friction regularisation speed 1 rad/s",
            "numerical: halved and doubled",
            each(
                &[(MOTOR, "/friction_regularisation_speed_rad_per_s")],
                &[0.5, 2.0],
            ),
        ),
        // ---- Ch. II: supply ----
        assumption(
            "robot_accumulator_volume",
            "II",
            Parameter,
            "accumulator total volume 50 cm^3 (25 cm^3 gas at the charge, gap 6)",
            "size not stated; 25-100 cm^3 (gas fraction 50 % kept, hard stop 10 % of the gas)",
            vec![
                accumulator(SUPPLY, 2.5e-5, 1.25e-6),
                accumulator(SUPPLY, 1e-4, 5e-6),
            ],
        ),
        assumption(
            "robot_gas_law_reading",
            "II",
            Discrete,
            "689 kPa read as gauge with the gas law in absolute pressure",
            "the literal gauge-ratio form of eq. 17 (table3_supply_literal_eq17.json)",
            vec![set(
                "gauge ratio",
                &[(SUPPLY, "/accumulator/atmospheric_pressure_pa")],
                &json!(0.0),
            )],
        ),
        assumption(
            "robot_line_loss_coefficient",
            "II",
            Parameter,
            "supply line loss coefficient k_fl = 10 (eq. 19)",
            "not given; 1-100 keeps the line loss below the stated 1 % of P_acc",
            each(&[(SUPPLY, "/line/loss_coefficient")], &[1.0, 100.0]),
        ),
        assumption(
            "robot_accumulator_port_area",
            "II",
            Parameter,
            "accumulator port area pi (12.5 mm)^2 (eq. 18)",
            "not given; halved and doubled",
            each(&[(SUPPLY, "/line/accumulator_area_m2")], &[2.45e-4, 9.8e-4]),
        ),
        assumption(
            "robot_relief_range",
            "II",
            Numerical,
            "relief regulation range 1 % of the set pressure",
            "narrow but finite for the stiff solver: 0.5-2 %",
            each(
                &[(SUPPLY, "/relief/regulation_range_pa")],
                &[3445.0, 13780.0],
            ),
        ),
        assumption(
            "robot_relief_area",
            "II",
            Parameter,
            "relief max area 1e-7 m^2 (rated flow above the largest pump flow)",
            "halved (still near the pump flow) and doubled",
            each(&[(SUPPLY, "/relief/max_area_m2")], &[5e-8, 2e-7]),
        ),
        assumption(
            "robot_min_gas_volume",
            "II",
            Parameter,
            "accumulator hard stop at 2.5 cm^3 of gas",
            "halved and doubled (never reached while the relief holds)",
            each(
                &[(SUPPLY, "/accumulator/min_gas_volume_m3")],
                &[1.25e-6, 5e-6],
            ),
        ),
        assumption(
            "water_density",
            "II",
            Parameter,
            "water density 998 kg/m^3 (20 C)",
            "water from 4 C to 40 C",
            each(&[(SUPPLY, "/fluid/density_kg_per_m3")], &[992.0, 1000.0]),
        ),
        // ---- Ch. II: gait rule ----
        assumption(
            "gait_rest_speed",
            "II",
            Parameter,
            "gait trigger: the leg is quiet below 1 mm/s",
            "not stated; halved and doubled",
            each(&[(ROBOT, "/gait/rest_speed_m_per_s")], &[5e-4, 2e-3]),
        ),
        assumption(
            "gait_dwell",
            "II",
            Parameter,
            "gait trigger: quiet for a dwell of 50 ms",
            "not stated; 20-100 ms",
            each(&[(ROBOT, "/gait/dwell_s")], &[0.02, 0.1]),
        ),
        assumption(
            "gait_refill_ratio",
            "II",
            Parameter,
            "gait trigger: accumulator back at 0.999 of the operating pressure",
            "not stated; 0.99-0.9999",
            each(&[(ROBOT, "/gait/refill_pressure_ratio")], &[0.99, 0.9999]),
        ),
        assumption(
            "gait_steps",
            "II",
            Parameter,
            "10 steps per sweep run",
            "not stated; Fig. 7 shows efficiency rising with steps: 5 and 30",
            vec![
                set("5", &[(ROBOT, "/gait/steps")], &json!(5)),
                set("30", &[(ROBOT, "/gait/steps")], &json!(30)),
            ],
        ),
        assumption(
            "gait_stick_band",
            "II",
            Numerical,
            "stick band 1e-3 of the weight",
            "numerical: halved and doubled",
            each(&[(ROBOT, "/gait/stick_band")], &[5e-4, 2e-3]),
        ),
        assumption(
            "leg_damping",
            "II",
            Discrete,
            "no viscous leg damping",
            "a small viscous damping of 1 and 5 N s/m instead (braid friction alone stops the leg)",
            each(&[(ROBOT, "/body/leg_damping_n_s_per_m")], &[1.0, 5.0]),
        ),
        // ---- Ch. III: Table 4 is missing ----
        assumption(
            "ch3_bladder_modulus",
            "III",
            Parameter,
            "bladder Young's modulus 1.5 MPa (latex-like) of every Ch. III muscle",
            "latex rubber 1-2.5 MPa",
            each(
                &borrowed(&ch3_muscles("/force_law/youngs_modulus_pa")),
                &[1.0e6, 2.5e6],
            ),
        ),
        assumption(
            "ch3_hoop_prestrain",
            "III",
            Parameter,
            "bladder hoop prestrain 0.15 of every Ch. III muscle",
            "0.05-0.25 (threshold pressures from about half to 1.5 times today's)",
            each(
                &borrowed(&ch3_muscles("/force_law/hoop_prestrain")),
                &[0.05, 0.25],
            ),
        ),
        assumption(
            "ch3_initial_length",
            "III",
            Parameter,
            "initial length 0.10 m of every Ch. III muscle",
            "0.08-0.12 m",
            each(
                &borrowed(&ch3_muscles("/geometry/initial_length_m")),
                &[0.08, 0.12],
            ),
        ),
        assumption(
            "ch3_initial_angle",
            "III",
            Parameter,
            "initial braid angle 25 deg of every Ch. III muscle",
            "20-30 deg (Figs 22-24 sweep it; the bundle's is assumed)",
            vec![
                set(
                    "20 deg",
                    &borrowed(&ch3_muscles("/geometry/initial_braid_angle_rad")),
                    &json!(20.0 * deg),
                ),
                set(
                    "30 deg",
                    &borrowed(&ch3_muscles("/geometry/initial_braid_angle_rad")),
                    &json!(30.0 * deg),
                ),
            ],
        ),
        assumption(
            "ch3_strain_energy",
            "III",
            Discrete,
            "thin-walled Hookean bladder (model E1)",
            "the neo-Hookean wall",
            vec![set(
                "neo_hookean",
                &borrowed(&ch3_muscles("/force_law/strain_energy")),
                &json!("neo_hookean"),
            )],
        ),
        assumption(
            "ch3_ltpmu_thickness",
            "III",
            Parameter,
            "LTPMU bladder 0.5 mm",
            "the next thickness of Figs 22-24, 1 mm",
            each(&[(PVR, "/units/0/muscle/force_law/thickness_m")], &[0.001]),
        ),
        assumption(
            "ch3_htpmu_thickness",
            "III",
            Parameter,
            "HTPMU bladder 3 mm",
            "the next thickness of Figs 22-24, 2 mm",
            each(&[(PVR, "/units/1/muscle/force_law/thickness_m")], &[0.002]),
        ),
        assumption(
            "ch3_lag_reading",
            "III",
            Discrete,
            "lag regime of the parameter file read as a slack braid (it sets the drawn curves of \
             Figs 21, 25, 26, 28-33; claims T24-T27 are reported under both readings, each SEMU \
             sized to its reading's bundle, so this setting can move no claim)",
            "the other reading: braid contact at the threshold pressure",
            vec![set(
                "contact_at_threshold",
                &[(PVR, "/lag_model")],
                &json!("contact_at_threshold"),
            )],
        ),
        assumption(
            "ch3_case_loads",
            "III",
            Parameter,
            "case-study loads 0.15/0.4/0.7 of the PVR blocked force (Table 5 missing)",
            "high load 0.6, and the note's suggested 0.8",
            vec![
                set(
                    "0.15/0.4/0.6",
                    &[(CASE, "/load_fractions_of_blocked_force")],
                    &json!([0.15, 0.4, 0.6]),
                ),
                set(
                    "0.15/0.4/0.8",
                    &[(CASE, "/load_fractions_of_blocked_force")],
                    &json!([0.15, 0.4, 0.8]),
                ),
            ],
        ),
        assumption(
            "ch3_case_strains",
            "III",
            Parameter,
            "case-study strains 0.02/0.05/0.1 (Table 5 missing)",
            "high strain 0.08 and 0.12",
            vec![
                set(
                    "0.02/0.05/0.08",
                    &[(CASE, "/strains")],
                    &json!([0.02, 0.05, 0.08]),
                ),
                set(
                    "0.02/0.05/0.12",
                    &[(CASE, "/strains")],
                    &json!([0.02, 0.05, 0.12]),
                ),
            ],
        ),
        // ---- Ch. IV: Tables 6-8 are missing ----
        assumption(
            "ch4_pump_displacement",
            "IV",
            Parameter,
            "Ch. IV pump displacement 0.4 cm^3/rev",
            "halved and doubled (the SEMU's flow limit at 0.018 m stays near 0.25 Hz)",
            each(
                &[(CH4_SUPPLY, "/pump/displacement_m3_per_rev")],
                &[2e-7, 8e-7],
            ),
        ),
        assumption(
            "ch4_accumulator_volume",
            "IV",
            Parameter,
            "Ch. IV accumulator 1 L, 50 % gas",
            "0.5-2 L (the 89 cm^3 cycle swings the pressure by about 20-5 %)",
            vec![
                accumulator(CH4_SUPPLY, 5e-4, 5e-5),
                accumulator(CH4_SUPPLY, 2e-3, 5e-5),
            ],
        ),
        assumption(
            "ch4_relief_range",
            "IV",
            Numerical,
            "Ch. IV relief regulation range 1 % (4.5 kPa)",
            "0.5-2 %",
            each(
                &[(CH4_SUPPLY, "/relief/regulation_range_pa")],
                &[2250.0, 9000.0],
            ),
        ),
        assumption(
            "ch4_switch_band",
            "IV",
            Parameter,
            "pressure-switch band 0.9-1.0 of the source pressure (gap 13)",
            "lower switch point 0.8 and 0.95",
            each(
                &[(CH4_SUPPLY, "/pressure_switch/low_gauge_pressure_pa")],
                &[360_000.0, 427_500.0],
            ),
        ),
        assumption(
            "ch4_motor_voltage",
            "IV",
            Parameter,
            "Ch. IV motor at 8 V (Table 3's robot voltage)",
            "6-10 V",
            each(&[(TRACKING, "/voltage_v")], &[6.0, 10.0]),
        ),
        assumption(
            "ch4_controller_frequency",
            "IV",
            Parameter,
            "tracking controller natural frequency 30 rad/s",
            "halved and doubled (stays above every tracked frequency)",
            each(
                &[(TRACKING, "/controller/natural_frequency_rad_per_s")],
                &[15.0, 60.0],
            ),
        ),
        assumption(
            "ch4_controller_damping",
            "IV",
            Parameter,
            "tracking controller damping ratio 1",
            "0.7-1.5",
            each(&[(TRACKING, "/controller/damping_ratio")], &[0.7, 1.5]),
        ),
        assumption(
            "ch4_recruit_up",
            "IV",
            Parameter,
            "recruit the next AVR level above 0.95 of the supply pressure",
            "0.9-0.99",
            each(
                &[(TRACKING, "/controller/recruit_up_fraction")],
                &[0.9, 0.99],
            ),
        ),
        assumption(
            "ch4_recruit_down",
            "IV",
            Parameter,
            "release an AVR level below 0.8 of the supply pressure",
            "0.7-0.9",
            each(
                &[(TRACKING, "/controller/recruit_down_fraction")],
                &[0.7, 0.9],
            ),
        ),
        assumption(
            "ch4_compensator",
            "IV",
            Parameter,
            "pressure compensator at full displacement up to 440 kPa",
            "430-445 kPa (below the 449 kPa zero-displacement point)",
            each(
                &[(TRACKING, "/compensator/full_displacement_gauge_pressure_pa")],
                &[430_000.0, 445_000.0],
            ),
        ),
        assumption(
            "ch4_tracking_error_criterion",
            "IV",
            Parameter,
            "bandwidth: tracked while the peak error is within 5 % of x_max (gap 13)",
            "2-10 %",
            each(
                &[(TRACKING, "/criterion/max_peak_error_fraction")],
                &[0.02, 0.1],
            ),
        ),
        assumption(
            "ch4_volume_criterion",
            "IV",
            Parameter,
            "periodic steady state: the accumulator loses at most 1 % of the cycle volume per cycle",
            "0.5-2 %",
            each(
                &[(TRACKING, "/criterion/max_volume_deficit_fraction")],
                &[0.005, 0.02],
            ),
        ),
        assumption(
            "ch4_settle_cycles",
            "IV",
            Numerical,
            "3 settling cycles before the 2 measured ones",
            "2 and 6",
            vec![
                set("2", &[(TRACKING, "/cycles/settle_cycles")], &json!(2)),
                set("6", &[(TRACKING, "/cycles/settle_cycles")], &json!(6)),
            ],
        ),
        assumption(
            "ch4_bladder_modulus",
            "IV",
            Parameter,
            "bladder Young's modulus 1.5 MPa of the AVR muscles",
            "latex rubber 1-2.5 MPa",
            each(
                &borrowed(&avr_muscles("/force_law/youngs_modulus_pa")),
                &[1.0e6, 2.5e6],
            ),
        ),
        assumption(
            "ch4_initial_length",
            "IV",
            Parameter,
            "AVR muscle length 0.12 m (x_max = 0.018 m is 15 % strain)",
            "0.10-0.14 m (18-13 % strain)",
            each(
                &borrowed(&avr_muscles("/geometry/initial_length_m")),
                &[0.10, 0.14],
            ),
        ),
        assumption(
            "ch4_lag_reading",
            "IV",
            Discrete,
            "AVR lag regime read as a slack braid",
            "braid contact at the threshold pressure",
            vec![set(
                "contact_at_threshold",
                &[(AVR, "/lag_model")],
                &json!("contact_at_threshold"),
            )],
        ),
    ]
}
