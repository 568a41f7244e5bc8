//! The `end_stop` component on a `hanging_mass` and a `revolute_joint`: a load driven into its
//! stop never passes it (at rtol 1e-6, 1e-8 and 1e-10), the kinetic energy removed at impact
//! is the block's named event loss and the ledger closes, a load resting on its stop from the
//! start is held there and lifts off when the net force turns, and bad parameters are refused
//! by name.

use coupled_sim::{Model, Run, RunSettings};
use systems::{SystemError, SystemModel};

use crate::files::definition;

const RTOLS: [f64; 3] = [1e-6, 1e-8, 1e-10];

fn run(file: &str, t_end_s: f64, rtol: f64) -> (SystemModel, Run) {
    let model = SystemModel::new(&definition(file)).unwrap();
    let n = (t_end_s / 5e-4).round() as usize;
    let run = model
        .simulate(&RunSettings {
            t_end_s,
            output_times_s: (0..=n).map(|k| k as f64 * 5e-4).collect(),
            rtol,
        })
        .unwrap();
    assert_eq!(run.outcome, "completed");
    (model, run)
}

fn column(model: &SystemModel, name: &str) -> usize {
    model.columns().iter().position(|c| c.name == name).unwrap()
}

fn term(run: &Run, name: &str) -> f64 {
    run.ledger.iter().find(|(n, _)| *n == name).unwrap().1
}

/// How far past a stop a sample may lie: the contact is located to ~1e-15 s, so the sampled
/// position before a reset is within ~1e-15 m of it; 1e-12 m is far below any stroke.
const PAST: f64 = 1e-12;

/// A 2 kg mass dropped from 5 cm onto a lower stop at 0 with restitution 0.5: it bounces
/// (rebound speeds halve) until a rebound is slower than 1 mm/s, then rests, held.
const BOUNCE: &str = r#"
[[block]]
name = "mass"
type = "hanging_mass"
params = { mass_kg = 2.0 }
initial = { position = 0.05 }

[[component]]
name = "floor"
type = "end_stop"
drives = "mass.held"
params = { block = "mass", bound = "lower", position = 0.0, restitution = 0.5 }

[outputs]
signals = ["mass.position", "mass.velocity", "mass.held"]
"#;

#[test]
fn a_bouncing_mass_never_passes_its_stop_and_its_impacts_are_the_event_loss() {
    let (m, g, h) = (2.0, 9.81, 0.05);
    let mut rest_times = Vec::new();
    for rtol in RTOLS {
        let (model, run) = run(BOUNCE, 1.0, rtol);
        let (y, v, held) = (
            column(&model, "mass.position"),
            column(&model, "mass.velocity"),
            column(&model, "mass.held"),
        );
        let lowest = run.rows.iter().map(|r| r[y]).fold(f64::MAX, f64::min);
        assert!(lowest >= -PAST, "rtol {rtol}: {lowest:e} m");
        // Falling time sqrt(2h/g) = 0.101 s, then bounces of 2 e^k v0 / g each: at rest by
        // 0.101 (1 + 2 (e / (1 - e))) = 0.30 s.
        let last = run.rows.last().unwrap();
        assert_eq!((last[y], last[v], last[held]), (0.0, 0.0, 1.0));
        let rest = run.rows.iter().find(|r| r[held] == 1.0).unwrap()[0];
        assert!((0.25..0.31).contains(&rest), "at rest at {rest} s");
        rest_times.push(rest);
        // Every joule of the drop went into the impacts: event loss = m g h, stored change
        // -m g h (no energy in: the absolute balance, to the integrator's tolerance).
        let event = term(&run, "mass.event_loss");
        let stored = term(&run, "mass.stored_change");
        println!("rtol {rtol}: event loss {event} J, stored change {stored} J, rest at {rest} s");
        assert!(
            (event - m * g * h).abs() <= 1e3 * rtol * m * g * h,
            "{event}"
        );
        assert!(
            (event + stored).abs() <= 1e3 * rtol * m * g * h,
            "{event} + {stored}"
        );
    }
    // The same bounces at every tolerance (to the sampling interval, 0.5 ms).
    assert!(
        rest_times
            .iter()
            .all(|&t| (t - rest_times[0]).abs() <= 1e-3)
    );
}

/// A link pushed by a constant 1 N m (more than its 0.74 N m of gravity) into an inelastic
/// upper stop at 0.5 rad, where it stays.
const JOINT: &str = r#"
[[block]]
name = "joint"
type = "revolute_joint"
params = { inertia_kg_m2 = 0.02, damping_n_m_s_per_rad = 0.05, mass_kg = 0.5, com_distance_m = 0.15 }

[[component]]
name = "push"
type = "constant"
drives = "joint.torque"
params = { value = 1.0 }

[[component]]
name = "stop"
type = "end_stop"
drives = "joint.held"
params = { block = "joint", bound = "upper", position = 0.5 }

[ledger]
input = ["joint"]

[outputs]
signals = ["joint.angle", "joint.angular_speed", "joint.held"]
"#;

#[test]
fn a_joint_driven_into_its_stop_stays_there_and_the_ledger_closes() {
    for rtol in RTOLS {
        let (model, run) = run(JOINT, 2.0, rtol);
        let (a, w, held) = (
            column(&model, "joint.angle"),
            column(&model, "joint.angular_speed"),
            column(&model, "joint.held"),
        );
        let highest = run.rows.iter().map(|r| r[a]).fold(f64::MIN, f64::max);
        assert!(highest <= 0.5 + PAST, "rtol {rtol}: {highest}");
        let last = run.rows.last().unwrap();
        assert_eq!((last[a], last[w], last[held]), (0.5, 0.0, 1.0));
        // The ledger: the torque's work = damping + potential energy + the impact.
        let energy_in = term(&run, "energy_in");
        let event = term(&run, "joint.event_loss");
        let residual = term(&run, "residual");
        println!("rtol {rtol}: in {energy_in} J, impact {event} J, residual {residual:e} J");
        // Work of 1 N m over 0.5 rad.
        assert!((energy_in - 0.5).abs() <= 1e3 * rtol, "{energy_in}");
        // The impact takes a visible share (J w^2 / 2 at ~4 rad/s).
        assert!(event > 0.05, "{event}");
        assert!(residual.abs() <= 1e3 * rtol * energy_in, "{residual:e}");
    }
}

/// A 1 kg mass resting on a lower stop at 0 (held from the start: its weight presses it on),
/// lifted by 14.7 N (1.5 m g) from 0.1 s to 0.3 s, then dropped: it lands inelastically and
/// rests again.
const LIFT: &str = r#"
[[block]]
name = "mass"
type = "hanging_mass"
params = { mass_kg = 1.0 }

[[component]]
name = "lift"
type = "schedule"
drives = "mass.force"
params = { initial = 0.0, edges = [[0.1, 14.715], [0.3, 0.0]] }

[[component]]
name = "floor"
type = "end_stop"
drives = "mass.held"
params = { block = "mass", bound = "lower", position = 0.0 }

[ledger]
input = ["mass"]

[outputs]
signals = ["mass.position", "mass.velocity", "mass.held"]
"#;

#[test]
fn a_load_resting_on_its_stop_is_held_until_the_net_force_lifts_it() {
    let g = 9.81;
    for rtol in RTOLS {
        let (model, run) = run(LIFT, 0.8, rtol);
        let (y, v, held) = (
            column(&model, "mass.position"),
            column(&model, "mass.velocity"),
            column(&model, "mass.held"),
        );
        // Held, bit for bit, until the lift; never below the stop.
        for r in run.rows.iter().filter(|r| r[0] < 0.1) {
            assert_eq!((r[y], r[v], r[held]), (0.0, 0.0, 1.0), "t = {}", r[0]);
        }
        let lowest = run.rows.iter().map(|r| r[y]).fold(f64::MAX, f64::min);
        assert!(lowest >= -PAST, "rtol {rtol}: {lowest:e}");
        // Net 0.5 g up for 0.2 s: 0.49 m/s and 4.9 cm at the drop (closed form).
        let at = |t: f64| run.rows.iter().find(|r| (r[0] - t).abs() < 1e-9).unwrap();
        let drop = at(0.3);
        assert!((drop[v] - 0.5 * g * 0.2).abs() <= 1e-4, "{}", drop[v]);
        assert!((drop[y] - 0.25 * g * 0.04).abs() <= 1e-5, "{}", drop[y]);
        let last = run.rows.last().unwrap();
        assert_eq!((last[y], last[v], last[held]), (0.0, 0.0, 1.0));
        // The landing takes the kinetic energy at impact: the lift's work F y minus nothing
        // stored (back on the stop, at rest): event loss = 14.715 N x 0.049 m.
        let (energy_in, event) = (term(&run, "energy_in"), term(&run, "mass.event_loss"));
        let work = 1.5 * g * 0.25 * g * 0.04;
        assert!(
            (energy_in - work).abs() <= 1e-4 * work,
            "{energy_in} vs {work}"
        );
        assert!((event - work).abs() <= 1e-4 * work, "{event} vs {work}");
        assert!(term(&run, "residual").abs() <= 1e3 * rtol * work);
    }
}

fn refused(file: &str) -> String {
    let e = SystemModel::new(&definition(file)).err().unwrap();
    assert!(
        matches!(e, SystemError::ComponentParams { index: 0, .. }),
        "{e}"
    );
    e.to_string()
}

#[test]
fn bad_end_stop_parameters_are_refused_by_name() {
    let stop = |params: &str, drives: &str| {
        format!(
            "[[component]]\nname = \"floor\"\ntype = \"end_stop\"\ndrives = \"{drives}\"\nparams = {params}\n\
             [[block]]\nname = \"mass\"\ntype = \"hanging_mass\"\nparams = {{ mass_kg = 1.0 }}\ninitial = {{ position = 0.01 }}\n\
             [[block]]\nname = \"spring\"\ntype = \"linear_spring\"\nparams = {{ stiffness_n_per_m = 10.0 }}\n\
             [[wire]]\nfrom = \"mass.velocity\"\nto = \"spring.velocity\"\n"
        )
    };
    let base = "block = \"mass\", bound = \"lower\", position = 0.0";
    for (params, drives, expect) in [
        (
            format!("{{ {base}, restitution = 1.5 }}"),
            "mass.held",
            "restitution",
        ),
        (
            format!("{{ {base}, rest_velocity = 0.0 }}"),
            "mass.held",
            "rest_velocity",
        ),
        (
            "{ block = \"mass\", bound = \"lower\" }".to_owned(),
            "mass.held",
            "position",
        ),
        (
            "{ block = \"mass\", bound = \"sideways\", position = 0.0 }".to_owned(),
            "mass.held",
            "sideways",
        ),
        (
            "{ block = \"spring\", bound = \"lower\", position = 0.0 }".to_owned(),
            "mass.held",
            "linear_spring",
        ),
        (format!("{{ {base} }}"), "mass.force", "mass.held"),
        (
            "{ block = \"mass\", bound = \"lower\", position = 0.02 }".to_owned(),
            "mass.held",
            "beyond its stop",
        ),
    ] {
        let message = refused(&stop(&params, drives));
        assert!(
            message.contains(expect) && message.contains("`floor`"),
            "{expect}: {message}"
        );
    }
}

/// A 1 kg mass on its stop pulled by 2 m g from the start: not held (the first composition's
/// probe sees the net force pull it away), it rises as x = g t^2 / 2.
const PULLED: &str = r#"
[[block]]
name = "mass"
type = "hanging_mass"
params = { mass_kg = 1.0 }

[[component]]
name = "pull"
type = "constant"
drives = "mass.force"
params = { value = 19.62 }

[[component]]
name = "floor"
type = "end_stop"
drives = "mass.held"
params = { block = "mass", bound = "lower", position = 0.0 }

[ledger]
input = ["mass"]

[outputs]
signals = ["mass.position", "mass.held"]
"#;

#[test]
fn a_load_on_its_stop_pulled_away_from_the_start_is_not_held() {
    let (model, run) = run(PULLED, 0.2, 1e-8);
    let (y, held) = (column(&model, "mass.position"), column(&model, "mass.held"));
    assert!(run.rows.iter().all(|r| r[held] == 0.0));
    let last = run.rows.last().unwrap();
    let expect = 0.5 * 9.81 * 0.2 * 0.2;
    // Uniform acceleration is integrated exactly by BDF up to its error control: 1e-6.
    assert!(
        (last[y] - expect).abs() <= 1e-6 * expect,
        "{} vs {expect}",
        last[y]
    );
}
