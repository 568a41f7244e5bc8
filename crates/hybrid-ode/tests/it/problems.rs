//! Test problems shared by the integration tests and the benchmarks: Robertson, Van der Pol,
//! a bouncing ball, a relay with hysteresis, and a mass-spring with Coulomb friction and stiction.
//! Each carries its closed form or published reference next to it.
#![allow(dead_code)]
// Reference values are quoted with the digits they were published with.
#![allow(clippy::excessive_precision)]

use hybrid_ode::{Crossing, EventAction, EventKind, HybridSystem, Jacobian};
use sim_core::EvalError;

/// Robertson's chemical kinetics (Bari test set ROBER; CVODE's cvRoberts_dns):
/// y1' = -0.04 y1 + 1e4 y2 y3, y2' = 0.04 y1 - 1e4 y2 y3 - 3e7 y2², y3' = 3e7 y2²,
/// y(0) = (1, 0, 0). Guards as in cvRoberts_dns: g0 = y1 - 1e-4, g1 = y3 - 0.01 (no reset).
pub(crate) struct Robertson {
    /// Provide the analytic Jacobian (otherwise the finite-difference fallback is used).
    pub(crate) analytic: bool,
    /// Expose the two cvRoberts_dns root functions.
    pub(crate) with_roots: bool,
}

/// Bari test-set reference at t = 1e11 (quad-precision RADAU5; `rober.f` `solut`).
pub(crate) const ROBERTSON_REF_1E11: [f64; 3] = [
    0.2083340149701255e-7,
    0.8333360770334713e-13,
    0.9999999791665050,
];
/// CVODE's published root times (cvRoberts_dns.out): y3 = 0.01 and y1 = 1e-4.
pub(crate) const ROBERTSON_CVODE_ROOT_Y3_S: f64 = 0.26391;
/// See [`ROBERTSON_CVODE_ROOT_Y3_S`].
pub(crate) const ROBERTSON_CVODE_ROOT_Y1_S: f64 = 2.0813e7;

impl HybridSystem for Robertson {
    fn n_states(&self) -> usize {
        3
    }
    fn rhs(&self, _t_s: f64, y: &[f64], _mode: &[i32], f: &mut [f64]) -> Result<(), EvalError> {
        f[0] = -0.04 * y[0] + 1.0e4 * y[1] * y[2];
        f[2] = 3.0e7 * y[1] * y[1];
        f[1] = -f[0] - f[2];
        Ok(())
    }
    fn jacobian(
        &self,
        _t_s: f64,
        y: &[f64],
        _mode: &[i32],
        jac: &mut [f64],
    ) -> Result<Jacobian, EvalError> {
        if !self.analytic {
            return Ok(Jacobian::NotProvided);
        }
        jac[0] = -0.04;
        jac[1] = 1.0e4 * y[2];
        jac[2] = 1.0e4 * y[1];
        jac[6] = 0.0;
        jac[7] = 6.0e7 * y[1];
        jac[8] = 0.0;
        for col in 0..3 {
            jac[3 + col] = -jac[col] - jac[6 + col];
        }
        Ok(Jacobian::Analytic)
    }
    fn n_guards(&self) -> usize {
        if self.with_roots { 2 } else { 0 }
    }
    fn guards(&self, _t_s: f64, y: &[f64], _mode: &[i32], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = y[0] - 1.0e-4;
        g[1] = y[2] - 0.01;
        Ok(())
    }
}

/// Scaled Van der Pol (Bari VDPOL): y1' = y2, y2' = ((1 - y1²) y2 - y1) / ε, ε = 1e-6,
/// y(0) = (2, 0), on [0, 2].
pub(crate) struct VanDerPol {
    /// ε \[s\].
    pub(crate) eps: f64,
}

/// Bari test-set reference at t = 2 (`vdpol.f` `solut`).
pub(crate) const VDPOL_REF_2: [f64; 2] = [1.706167732170483, -0.8928097010247975];

impl HybridSystem for VanDerPol {
    fn n_states(&self) -> usize {
        2
    }
    fn rhs(&self, _t_s: f64, y: &[f64], _mode: &[i32], f: &mut [f64]) -> Result<(), EvalError> {
        f[0] = y[1];
        f[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / self.eps;
        Ok(())
    }
    fn jacobian(
        &self,
        _t_s: f64,
        y: &[f64],
        _mode: &[i32],
        jac: &mut [f64],
    ) -> Result<Jacobian, EvalError> {
        jac[0] = 0.0;
        jac[1] = 1.0;
        jac[2] = (-2.0 * y[0] * y[1] - 1.0) / self.eps;
        jac[3] = (1.0 - y[0] * y[0]) / self.eps;
        Ok(Jacobian::Analytic)
    }
}

/// Standard gravity [m/s²].
pub(crate) const G_M_PER_S2: f64 = 9.81;

/// A ball dropped from `h0_m` at rest onto a floor, restitution `e`: state (h, v), guard h
/// (falling), reset v ← e |v|, h ← 0. Impacts: t₁ = √(2h₀/g), then t_{k+1} − t_k = 2 eᵏ v₁/g
/// with v₁ = √(2 g h₀). With e < 1 the impacts accumulate at t₁ + 2v₁/(g(1 − e)) (Zeno).
pub(crate) struct BouncingBall {
    /// Coefficient of restitution [-].
    pub(crate) e: f64,
}

impl BouncingBall {
    /// Closed-form impact times before `t_end_s`, from rest at height `h0_m`.
    pub(crate) fn impact_times(&self, h0_m: f64, t_end_s: f64) -> Vec<f64> {
        let v1 = (2.0 * G_M_PER_S2 * h0_m).sqrt();
        let mut t = (2.0 * h0_m / G_M_PER_S2).sqrt();
        let mut speed = v1;
        let mut times = Vec::new();
        while t < t_end_s {
            times.push(t);
            speed *= self.e;
            t += 2.0 * speed / G_M_PER_S2;
        }
        times
    }
}

impl HybridSystem for BouncingBall {
    fn n_states(&self) -> usize {
        2
    }
    fn rhs(&self, _t_s: f64, x: &[f64], _mode: &[i32], f: &mut [f64]) -> Result<(), EvalError> {
        f[0] = x[1];
        f[1] = -G_M_PER_S2;
        Ok(())
    }
    fn jacobian(
        &self,
        _t_s: f64,
        _x: &[f64],
        _mode: &[i32],
        jac: &mut [f64],
    ) -> Result<Jacobian, EvalError> {
        jac[1] = 1.0;
        Ok(Jacobian::Analytic)
    }
    fn n_guards(&self) -> usize {
        1
    }
    fn guards(&self, _t_s: f64, x: &[f64], _mode: &[i32], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = x[0];
        Ok(())
    }
    fn guard_direction(&self, _guard_idx: usize, _mode: &[i32]) -> Crossing {
        Crossing::Falling
    }
    fn reset(
        &self,
        _event: EventKind,
        _t_s: f64,
        x: &mut [f64],
        mode: &mut [i32],
    ) -> Result<EventAction, EvalError> {
        // Upwards after the impact whatever the sign noise in the located state: near the
        // accumulation point v is ~1e-14 m/s and the dense output can give either sign.
        x[0] = 0.0;
        x[1] = self.e * x[1].abs();
        mode[0] += 1; // number of impacts
        Ok(EventAction::Continue)
    }
}

/// A relay with hysteresis driving a first-order plant τ y' = u − y, u = 1 when on (mode 1),
/// 0 when off (mode 0). Switches off when y rises through `y_hi`, on when y falls through `y_lo`.
/// Guards g0 = y − y_hi (rising), g1 = y − y_lo (falling), the same in both modes, so the
/// direction filter is what keeps the wrong crossings out.
pub(crate) struct Relay {
    /// Plant time constant τ \[s\].
    pub(crate) tau_s: f64,
    /// Lower threshold [-].
    pub(crate) y_lo: f64,
    /// Upper threshold [-].
    pub(crate) y_hi: f64,
}

impl Relay {
    /// Closed-form switching times before `t_end_s`, from y = 0 with the relay on:
    /// on → off after τ ln((1 − y_start)/(1 − y_hi)), off → on after τ ln(y_hi / y_lo).
    pub(crate) fn switch_times(&self, t_end_s: f64) -> Vec<f64> {
        let mut times = Vec::new();
        let mut t = self.tau_s * (1.0 / (1.0 - self.y_hi)).ln();
        let mut is_on = true;
        while t < t_end_s {
            times.push(t);
            t += if is_on {
                self.tau_s * (self.y_hi / self.y_lo).ln()
            } else {
                self.tau_s * ((1.0 - self.y_lo) / (1.0 - self.y_hi)).ln()
            };
            is_on = !is_on;
        }
        times
    }
}

impl HybridSystem for Relay {
    fn n_states(&self) -> usize {
        1
    }
    fn rhs(&self, _t_s: f64, y: &[f64], mode: &[i32], f: &mut [f64]) -> Result<(), EvalError> {
        let u = if mode[0] == 1 { 1.0 } else { 0.0 };
        f[0] = (u - y[0]) / self.tau_s;
        Ok(())
    }
    fn jacobian(
        &self,
        _t_s: f64,
        _y: &[f64],
        _mode: &[i32],
        jac: &mut [f64],
    ) -> Result<Jacobian, EvalError> {
        jac[0] = -1.0 / self.tau_s;
        Ok(Jacobian::Analytic)
    }
    fn n_guards(&self) -> usize {
        2
    }
    fn guards(&self, _t_s: f64, y: &[f64], _mode: &[i32], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = y[0] - self.y_hi;
        g[1] = y[0] - self.y_lo;
        Ok(())
    }
    fn guard_direction(&self, guard_idx: usize, _mode: &[i32]) -> Crossing {
        if guard_idx == 0 {
            Crossing::Rising
        } else {
            Crossing::Falling
        }
    }
    fn reset(
        &self,
        event: EventKind,
        _t_s: f64,
        _y: &mut [f64],
        mode: &mut [i32],
    ) -> Result<EventAction, EvalError> {
        mode[0] = match event {
            EventKind::Guard(0) => 0,
            _ => 1,
        };
        Ok(EventAction::Continue)
    }
}

/// Mass-spring with Coulomb friction and stiction: m x'' = −k x − s F_c while sliding with
/// direction s = sign(v) (mode s ∈ {−1, +1}); stuck (mode 0) when v = 0 and |k x| ≤ F_s.
/// Guard: v (a velocity reversal). From rest at x₀ > F_s/k each half cycle lasts π/ω, ω = √(k/m),
/// and |x| at the reversals falls by 2F_c/k (4F_c/k per cycle) until |x| ≤ F_s/k, where it sticks.
pub(crate) struct CoulombOscillator {
    /// Mass m [kg].
    pub(crate) mass_kg: f64,
    /// Spring stiffness k [N/m].
    pub(crate) stiffness_n_per_m: f64,
    /// Coulomb (sliding) friction force F_c \[N\].
    pub(crate) coulomb_n: f64,
    /// Static friction (breakaway) force F_s \[N\].
    pub(crate) static_n: f64,
}

impl CoulombOscillator {
    /// ω = √(k/m) [rad/s].
    pub(crate) fn omega_rad_per_s(&self) -> f64 {
        (self.stiffness_n_per_m / self.mass_kg).sqrt()
    }

    /// Closed-form reversals from rest at `x0_m`: (time, position) pairs, the last one sticking.
    pub(crate) fn reversals(&self, x0_m: f64) -> Vec<(f64, f64)> {
        let half_period_s = std::f64::consts::PI / self.omega_rad_per_s();
        let drop_m = 2.0 * self.coulomb_n / self.stiffness_n_per_m;
        let stick_m = self.static_n / self.stiffness_n_per_m;
        let mut out = Vec::new();
        let mut amplitude = x0_m.abs();
        let mut sign = x0_m.signum();
        let mut k = 1.0;
        while amplitude > stick_m {
            amplitude -= drop_m;
            sign = -sign;
            out.push((k * half_period_s, sign * amplitude));
            k += 1.0;
        }
        out
    }
}

impl HybridSystem for CoulombOscillator {
    fn n_states(&self) -> usize {
        2
    }
    fn rhs(&self, _t_s: f64, x: &[f64], mode: &[i32], f: &mut [f64]) -> Result<(), EvalError> {
        if mode[0] == 0 {
            f[0] = 0.0;
            f[1] = 0.0;
        } else {
            let s = f64::from(mode[0]);
            f[0] = x[1];
            f[1] = (-self.stiffness_n_per_m * x[0] - s * self.coulomb_n) / self.mass_kg;
        }
        Ok(())
    }
    fn jacobian(
        &self,
        _t_s: f64,
        _x: &[f64],
        mode: &[i32],
        jac: &mut [f64],
    ) -> Result<Jacobian, EvalError> {
        if mode[0] != 0 {
            jac[1] = 1.0;
            jac[2] = -self.stiffness_n_per_m / self.mass_kg;
        }
        Ok(Jacobian::Analytic)
    }
    fn n_guards(&self) -> usize {
        1
    }
    fn guards(&self, _t_s: f64, x: &[f64], mode: &[i32], g: &mut [f64]) -> Result<(), EvalError> {
        // Stuck: no breakaway in this test (nothing pushes), so the guard is inactive.
        g[0] = if mode[0] == 0 { 1.0 } else { x[1] };
        Ok(())
    }
    fn guard_direction(&self, _guard_idx: usize, mode: &[i32]) -> Crossing {
        // Sliding forwards, v falls through 0; sliding backwards, it rises through 0.
        if mode[0] > 0 {
            Crossing::Falling
        } else {
            Crossing::Rising
        }
    }
    fn reset(
        &self,
        _event: EventKind,
        _t_s: f64,
        x: &mut [f64],
        mode: &mut [i32],
    ) -> Result<EventAction, EvalError> {
        x[1] = 0.0;
        let spring_n = -self.stiffness_n_per_m * x[0];
        mode[0] = if spring_n.abs() <= self.static_n {
            0
        } else if spring_n > 0.0 {
            1
        } else {
            -1
        };
        Ok(EventAction::Continue)
    }
}
