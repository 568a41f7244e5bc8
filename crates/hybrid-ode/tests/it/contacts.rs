//! Chattering contacts and frozen states (issue 23): a mass driven by a chamber pressure onto a
//! stop with restitution 0.9 and a rest threshold of 1e-6 m/s, with either form of the
//! velocity reset; and a stiction mode in which position and velocity must stay exactly
//! constant while the pressure keeps moving.

use hybrid_ode::{Crossing, EventAction, EventKind, HybridSystem, InitialState, Jacobian};
use sim_core::EvalError;

use crate::{SOLVERS, Solver, config};

/// Piston area \[m²\].
const AREA_M2: f64 = 1e-4;
/// Moving mass \[kg\].
const MASS_KG: f64 = 0.1;
/// Return spring \[N/m\].
const SPRING_N_PER_M: f64 = 100.0;
/// Viscous damping \[N s/m\].
const DAMPING_N_S_PER_M: f64 = 0.05;
/// Supply pressure \[Pa\] and the chamber's filling time constant \[s\].
const SUPPLY_PA: f64 = 2e5;
const TAU_S: f64 = 0.05;
/// Pressure drop per unit piston velocity (chamber compliance) \[Pa s/m\]: couples the pressure
/// to the velocity, so the Jacobian of the moving mode has an entry the stuck mode has not.
const COMPLIANCE_PA_S_PER_M: f64 = 1e5;

/// The pressure equation, the same in every mode:
/// `ṗ = (p_s − p)/τ − β v` (a first-order fill, less the volume the piston sweeps).
fn dp_dt(p_pa: f64, v_m_per_s: f64) -> f64 {
    (SUPPLY_PA - p_pa) / TAU_S - COMPLIANCE_PA_S_PER_M * v_m_per_s
}

/// The moving piston, `ẋ = v`, `m v̇ = A p − k x − F_r` with the resisting force `resist_n`
/// \[N\], and the pressure: the derivatives of (x, v, p) into `f`.
fn piston(x_m: f64, v_m_per_s: f64, p_pa: f64, resist_n: f64, f: &mut [f64]) {
    f[0] = v_m_per_s;
    f[1] = (AREA_M2 * p_pa - SPRING_N_PER_M * x_m - resist_n) / MASS_KG;
    f[2] = dp_dt(p_pa, v_m_per_s);
}

/// The piston held (at a stop, or stuck): position and velocity derivatives exactly zero, as
/// the reset rule asks; the pressure still moves.
fn frozen(p_pa: f64, v_m_per_s: f64, f: &mut [f64]) {
    f[0] = 0.0;
    f[1] = 0.0;
    f[2] = dp_dt(p_pa, v_m_per_s);
}

/// The Jacobian of [`piston`] (with viscous damping `damping` \[N s/m\]) when `moving`, of
/// [`frozen`] otherwise, row-major over (x, v, p).
fn piston_jacobian(moving: bool, damping: f64, j: &mut [f64]) {
    if moving {
        j[1] = 1.0;
        j[3] = -SPRING_N_PER_M / MASS_KG;
        j[4] = -damping / MASS_KG;
        j[5] = AREA_M2 / MASS_KG;
    }
    j[7] = -COMPLIANCE_PA_S_PER_M;
    j[8] = -1.0 / TAU_S;
}

/// The velocity reset at the stop.
#[derive(Debug, Clone, Copy, PartialEq)]
enum ResetForm {
    /// `v := −e v`: flips whatever velocity it is handed (not robust to a spurious detection).
    Flip,
    /// `v := −e |v|`: always away from the stop (the form the crate docs recommend).
    Away,
}

/// State (y \[m\], v \[m/s\], p \[Pa\]) with `y = x − x_max` the signed gap to the stop (the
/// reset rule's coordinate: measured from the contact, so its tolerance there is absolute);
/// mode 0 flying, 1 at rest on the stop. Flying: `m v̇ = A p − k x − c v`; guard `−y`
/// (falling). At an impact with `|v| < v_rest` the mass comes to rest (`v := 0`, ẏ = v̇ = 0
/// exactly); otherwise the velocity is reset.
struct StopMass {
    x_max_m: f64,
    restitution: f64,
    v_rest_m_per_s: f64,
    form: ResetForm,
}

impl HybridSystem for StopMass {
    fn n_states(&self) -> usize {
        3
    }
    fn rhs(&self, _t_s: f64, s: &[f64], mode: &[i32], f: &mut [f64]) -> Result<(), EvalError> {
        let (x, v, p) = (s[0] + self.x_max_m, s[1], s[2]);
        if mode[0] == 0 {
            piston(x, v, p, DAMPING_N_S_PER_M * v, f);
        } else {
            frozen(p, v, f);
        }
        Ok(())
    }
    fn jacobian(
        &self,
        _t: f64,
        _s: &[f64],
        mode: &[i32],
        j: &mut [f64],
    ) -> Result<Jacobian, EvalError> {
        piston_jacobian(mode[0] == 0, DAMPING_N_S_PER_M, j);
        Ok(Jacobian::Analytic)
    }
    fn n_guards(&self) -> usize {
        1
    }
    fn guards(&self, _t_s: f64, s: &[f64], mode: &[i32], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = if mode[0] == 0 { -s[0] } else { 1.0 };
        Ok(())
    }
    fn guard_direction(&self, _guard_idx: usize, _mode: &[i32]) -> Crossing {
        Crossing::Falling
    }
    fn reset(
        &self,
        _e: EventKind,
        _t: f64,
        s: &mut [f64],
        mode: &mut [i32],
    ) -> Result<EventAction, EvalError> {
        if s[1].abs() < self.v_rest_m_per_s {
            s[1] = 0.0;
            mode[0] = 1;
        } else {
            s[1] = match self.form {
                ResetForm::Flip => -self.restitution * s[1],
                ResetForm::Away => -self.restitution * s[1].abs(),
            };
        }
        Ok(EventAction::Continue)
    }
}

/// Absolute tolerance of the gap \[m\], the same at every rtol: the last bounces above the rest
/// velocity (1e-6 m/s at some 170 m/s²) rise 3e-15 m, which the gap must resolve.
const GAP_ATOL_M: f64 = 1e-18;

/// Outcome of one bouncing run: the impact count, when the mass came to rest, the largest
/// position seen.
#[derive(Debug)]
struct Bounces {
    n_events: usize,
    t_rest_s: Option<f64>,
    x_max_seen_m: f64,
}

fn bounce(solver: Solver, form: ResetForm, rtol: f64) -> Bounces {
    let stop = StopMass {
        x_max_m: 0.03,
        restitution: 0.9,
        v_rest_m_per_s: 1e-6,
        form,
    };
    let t_end_s = 1.0;
    let outputs: Vec<f64> = (0..=2000).map(|k| k as f64 * t_end_s / 2000.0).collect();
    // atol: the gap's absolute (see GAP_ATOL_M), 1e-2 rtol of the scales 3 m/s and 2e5 Pa.
    let mut cfg = config(rtol, 1.0, 3);
    cfg.atol = vec![GAP_ATOL_M, rtol * 3e-2, rtol * 2e3];
    let run = solver
        .integrate(
            &stop,
            &InitialState {
                t_s: 0.0,
                x: vec![-0.03, 0.0, 1e5],
                mode: vec![0],
            },
            t_end_s,
            &outputs,
            &cfg,
        )
        .unwrap_or_else(|e| panic!("{solver:?} {form:?} rtol {rtol:e}: {e}"));
    let x_max_seen_m = run
        .samples
        .iter()
        .map(|s| s.x[0])
        .chain(
            run.events
                .iter()
                .flat_map(|e| [e.x_before[0], e.x_after[0]]),
        )
        .fold(f64::NEG_INFINITY, f64::max);
    let t_rest_s = run
        .events
        .iter()
        .find(|e| e.new_mode == vec![1])
        .map(|e| e.t_s);
    Bounces {
        n_events: run.events.len(),
        t_rest_s,
        x_max_seen_m,
    }
}

#[test]
fn a_chattering_stop_gives_the_same_bounces_at_every_tolerance_and_is_never_passed() {
    for &solver in SOLVERS {
        for form in [ResetForm::Away, ResetForm::Flip] {
            let runs: Vec<(f64, Bounces)> = [1e-6, 1e-8, 1e-10]
                .into_iter()
                .map(|rtol| (rtol, bounce(solver, form, rtol)))
                .collect();
            for (rtol, run) in &runs {
                println!("stop {solver:?} {form:?} rtol {rtol:e}: {run:?}");
            }
            for (rtol, run) in &runs {
                // Never past the stop by more than an impact's location error: the event-time
                // resolution (4 ε max(|t|, 1) ≈ 9e-16 s) times the impact speed (≤ 3.5 m/s) is
                // 3e-15 m. (The careless reset passed it by 9 mm.)
                assert!(
                    run.x_max_seen_m <= 1e-14,
                    "{solver:?} {form:?} rtol {rtol:e}: x = {} passes the stop",
                    run.x_max_seen_m
                );
                assert!(
                    run.t_rest_s.is_some(),
                    "{solver:?} {form:?} rtol {rtol:e}: never at rest"
                );
            }
            let (_, first) = &runs[0];
            for (rtol, run) in &runs[1..] {
                assert_eq!(
                    run.n_events, first.n_events,
                    "{solver:?} {form:?} rtol {rtol:e}"
                );
            }
        }
    }
}

/// Breakaway force of the stiction model \[N\] and its sliding (Coulomb) friction \[N\].
const STATIC_N: f64 = 10.0;
const COULOMB_N: f64 = 5.0;

/// State (x \[m\], v \[m/s\], p \[Pa\]); mode `[0 stuck | 1 sliding, valve 1 open | 0 shut]`.
/// Stuck: ẋ = v̇ = 0 exactly while the pressure moves (and still reads v, so the Jacobian's
/// velocity column is not empty); breakaway when `A p − k x` exceeds the static force (rising).
/// Sliding: `m v̇ = A p − k x − F_c`; it sticks again when v falls to zero (guard v, crossing
/// either way, as a careless model would set it). The valve shuts at 0.5 s (a time event).
struct StickSlip;

impl HybridSystem for StickSlip {
    fn n_states(&self) -> usize {
        3
    }
    fn rhs(&self, _t_s: f64, s: &[f64], mode: &[i32], f: &mut [f64]) -> Result<(), EvalError> {
        let (x, v, p) = (s[0], s[1], s[2]);
        if mode[0] == 1 {
            piston(x, v, p, COULOMB_N, f);
        } else {
            frozen(p, v, f);
        }
        f[2] -= f64::from(1 - mode[1]) * SUPPLY_PA / TAU_S;
        Ok(())
    }
    fn jacobian(
        &self,
        _t: f64,
        _s: &[f64],
        mode: &[i32],
        j: &mut [f64],
    ) -> Result<Jacobian, EvalError> {
        piston_jacobian(mode[0] == 1, 0.0, j);
        Ok(Jacobian::Analytic)
    }
    fn n_guards(&self) -> usize {
        1
    }
    fn guards(&self, _t_s: f64, s: &[f64], mode: &[i32], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = if mode[0] == 1 {
            s[1]
        } else {
            AREA_M2 * s[2] - SPRING_N_PER_M * s[0] - STATIC_N
        };
        Ok(())
    }
    fn guard_direction(&self, _guard_idx: usize, mode: &[i32]) -> Crossing {
        if mode[0] == 1 {
            Crossing::Either
        } else {
            Crossing::Rising
        }
    }
    fn next_time_event(&self, t_s: f64, _mode: &[i32]) -> Option<hybrid_ode::TimeEvent> {
        (t_s < 0.5).then_some(hybrid_ode::TimeEvent { t_s: 0.5, id: 0 })
    }
    fn reset(
        &self,
        event: EventKind,
        _t: f64,
        s: &mut [f64],
        mode: &mut [i32],
    ) -> Result<EventAction, EvalError> {
        match event {
            EventKind::Time(_) => mode[1] = 0,
            EventKind::Guard(_) if mode[0] == 1 => {
                s[1] = 0.0;
                mode[0] = 0;
            }
            EventKind::Guard(_) => mode[0] = 1,
        }
        Ok(EventAction::Continue)
    }
}

#[test]
fn a_stuck_mass_stays_exactly_where_it_stuck() {
    let outputs: Vec<f64> = (0..=1000).map(|k| k as f64 * 1e-3).collect();
    for &solver in SOLVERS {
        for rtol in [1e-6, 1e-8, 1e-10] {
            let mut cfg = config(rtol, 1.0, 3);
            cfg.atol = vec![rtol * 3e-3, rtol * 1e-2, rtol * 2e3];
            let start = InitialState {
                t_s: 0.0,
                x: vec![0.0, 0.0, 0.0],
                mode: vec![0, 1],
            };
            let run = solver
                .integrate(&StickSlip, &start, 1.0, &outputs, &cfg)
                .unwrap();
            let kinds: Vec<EventKind> = run.events.iter().map(|e| e.event).collect();
            // Breakaway, sticking again, the valve: nothing else (a drifting velocity would
            // cross zero again at once and add events).
            assert_eq!(
                kinds,
                vec![EventKind::Guard(0), EventKind::Guard(0), EventKind::Time(0)],
                "{solver:?} rtol {rtol:e}"
            );
            let (t_break, t_stick) = (run.events[0].t_s, run.events[1].t_s);
            let stuck_at = &run.events[1].x_after;
            assert_eq!(stuck_at[1], 0.0);
            // Bit for bit at the step ends (the valve's time event and the end are step ends):
            // the state the reset left, also across the valve's reset.
            let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&run.events[2].x_before[..2]), bits(&stuck_at[..2]));
            assert_eq!(bits(&run.final_x[..2]), bits(&stuck_at[..2]));
            for sample in &run.samples {
                // Samples come from the dense output: the velocity is exactly 0 there too; the
                // position is within the interpolant's rounding (ESDIRK34's combines the stage
                // values with weights that need not sum to 1 exactly): 2 ulp.
                let frozen = if sample.t_s <= t_break {
                    &start.x[..2]
                } else if sample.t_s > t_stick {
                    &stuck_at[..2]
                } else {
                    continue;
                };
                assert_eq!(
                    sample.x[1].to_bits(),
                    frozen[1].to_bits(),
                    "{solver:?} {rtol:e}"
                );
                let ulps = sample.x[0].to_bits().abs_diff(frozen[0].to_bits());
                assert!(
                    ulps <= 2,
                    "{solver:?} rtol {rtol:e} t {}: {:?} moved from {frozen:?}",
                    sample.t_s,
                    sample.x
                );
            }
            // The pressure did move while stuck (the valve shut at 0.5 s).
            assert!(run.final_x[2] < 0.5 * run.events[2].x_before[2]);
            println!(
                "stiction {solver:?} rtol {rtol:e}: break {t_break} s, stick {t_stick} s at {stuck_at:?}, {:?}",
                run.stats
            );
        }
    }
}
