//! Test helpers shared by every crate's property tests (feature `testing`).
//!
//! - [`central_difference`]: the derivative of a scalar function, the reference against which
//!   analytic partial derivatives are checked.
//! - [`check_jacobian_fd`]: every entry of a [`Subsystem`]'s analytic Jacobian against central
//!   differences of `f` and `g`.
//! - [`check_power_balance`]: `dE/dt` (the directional derivative of the stored energy along
//!   `ẋ`) equals `input − output − dissipated`, the dissipation is not negative, and it is the
//!   sum of the block's loss channels ([`check_power_channels`]).
//!
//! Each returns `Err(String)` describing the first mismatch, so a proptest can print it.

use crate::subsystem::{ChannelKind, EnergyAccounting, JacobianSink, PowerFlows, Subsystem};

/// Central difference `(f(x+h) − f(x−h)) / 2h` with a step scaled to `x`:
/// `h = rel_step · max(|x|, scale)`.
///
/// The truncation error is `O(h²)`; with `rel_step = 1e-6` and smooth `f` the relative error is
/// about 1e-9, which sets the tolerances used with it.
pub fn central_difference(f: impl Fn(f64) -> f64, x: f64, scale: f64, rel_step: f64) -> f64 {
    let h = rel_step * x.abs().max(scale);
    (f(x + h) - f(x - h)) / (2.0 * h)
}

/// `|a − b| ≤ rtol · max(|a|, |b|) + atol`.
pub fn close(a: f64, b: f64, rtol: f64, atol: f64) -> bool {
    (a - b).abs() <= rtol * a.abs().max(b.abs()) + atol
}

struct DenseSink {
    n_x: usize,
    n_u: usize,
    f_x: Vec<f64>,
    f_u: Vec<f64>,
    g_x: Vec<f64>,
    g_u: Vec<f64>,
}

impl JacobianSink for DenseSink {
    fn df_dx(&mut self, row: usize, col: usize, value: f64) {
        self.f_x[row * self.n_x + col] += value;
    }
    fn df_du(&mut self, row: usize, col: usize, value: f64) {
        self.f_u[row * self.n_u + col] += value;
    }
    fn dg_dx(&mut self, row: usize, col: usize, value: f64) {
        self.g_x[row * self.n_x + col] += value;
    }
    fn dg_du(&mut self, row: usize, col: usize, value: f64) {
        self.g_u[row * self.n_u + col] += value;
    }
}

/// Checks the analytic Jacobian of `sub` at `(t, x, u)` against central differences.
///
/// Entry-wise test: `|J − J_fd| ≤ rtol · max(|J|, |J_fd|) + rtol · s`, where `s` is the largest
/// magnitude in that Jacobian block, so tiny entries next to huge ones are judged on the
/// block's scale (finite differences cannot resolve them better than that).
///
/// # Errors
/// A description of the first entry that does not match, or of an evaluation error.
pub fn check_jacobian_fd(
    sub: &dyn Subsystem,
    t_s: f64,
    x: &[f64],
    u: &[f64],
    rtol: f64,
) -> Result<(), String> {
    let (n_x, n_u, n_y) = (sub.states().len(), sub.inputs().len(), sub.outputs().len());
    let mut sink = DenseSink {
        n_x,
        n_u,
        f_x: vec![0.0; n_x * n_x],
        f_u: vec![0.0; n_x * n_u],
        g_x: vec![0.0; n_y * n_x],
        g_u: vec![0.0; n_y * n_u],
    };
    sub.jacobian(t_s, x, u, &mut sink)
        .map_err(|e| format!("jacobian: {e}"))?;

    let eval = |x: &[f64], u: &[f64]| -> Result<(Vec<f64>, Vec<f64>), String> {
        let mut f = vec![0.0; n_x];
        let mut y = vec![0.0; n_y];
        sub.eval_derivatives(t_s, x, u, &mut f)
            .map_err(|e| format!("derivatives: {e}"))?;
        sub.eval_outputs(t_s, x, u, &mut y)
            .map_err(|e| format!("outputs: {e}"))?;
        Ok((f, y))
    };
    // Perturb one variable at a time; `is_state` selects x or u.
    let column = |is_state: bool, col: usize| -> Result<(Vec<f64>, Vec<f64>), String> {
        let base = if is_state { x[col] } else { u[col] };
        let h = 1e-6 * base.abs().max(1e-6);
        let (mut xp, mut up) = (x.to_vec(), u.to_vec());
        let (mut xm, mut um) = (x.to_vec(), u.to_vec());
        if is_state {
            xp[col] += h;
            xm[col] -= h;
        } else {
            up[col] += h;
            um[col] -= h;
        }
        let (fp, yp) = eval(&xp, &up)?;
        let (fm, ym) = eval(&xm, &um)?;
        let df = fp
            .iter()
            .zip(&fm)
            .map(|(a, b)| (a - b) / (2.0 * h))
            .collect();
        let dy = yp
            .iter()
            .zip(&ym)
            .map(|(a, b)| (a - b) / (2.0 * h))
            .collect();
        Ok((df, dy))
    };
    let compare = |block: &str, analytic: &[f64], fd: &[f64], n_col: usize| {
        let scale = analytic
            .iter()
            .chain(fd)
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        for (k, (a, b)) in analytic.iter().zip(fd).enumerate() {
            if !close(*a, *b, rtol, rtol * scale) {
                return Err(format!(
                    "{}: {block}[{}][{}] analytic {a:e} vs finite difference {b:e}",
                    sub.name(),
                    k / n_col,
                    k % n_col
                ));
            }
        }
        Ok(())
    };
    for (is_state, n_col) in [(true, n_x), (false, n_u)] {
        let mut fd_f = vec![0.0; n_x * n_col];
        let mut fd_g = vec![0.0; n_y * n_col];
        for col in 0..n_col {
            let (df, dy) = column(is_state, col)?;
            for (row, v) in df.iter().enumerate() {
                fd_f[row * n_col + col] = *v;
            }
            for (row, v) in dy.iter().enumerate() {
                fd_g[row * n_col + col] = *v;
            }
        }
        if is_state {
            compare("df/dx", &sink.f_x, &fd_f, n_col)?;
            compare("dg/dx", &sink.g_x, &fd_g, n_col)?;
        } else {
            compare("df/du", &sink.f_u, &fd_f, n_col)?;
            compare("dg/du", &sink.g_u, &fd_g, n_col)?;
        }
    }
    Ok(())
}

/// Checks the instantaneous energy balance of `sub` at `(t, x, u)`:
/// `∇E · ẋ = input_w − output_w − dissipated_w`, `dissipated_w ≥ 0`, the named channels
/// ([`check_power_channels`]), and that
/// [`EnergyAccounting::derivatives_and_power_flows`] writes bit for bit what
/// `eval_derivatives` and `power_flows` write (a block that overrides it must not drift).
///
/// `∇E · ẋ` is a central difference of `E(x + s ẋ)` in `s`. The balance is judged relative to
/// the largest power flow, `|lhs − rhs| ≤ rtol · max(|input|, |output|, dissipated, |∇E·ẋ|)`.
///
/// # Errors
/// A description of the imbalance, or of an evaluation error.
pub fn check_power_balance<S: EnergyAccounting + ?Sized>(
    sub: &S,
    t_s: f64,
    x: &[f64],
    u: &[f64],
    rtol: f64,
) -> Result<(), String> {
    let mut dxdt = vec![0.0; x.len()];
    sub.eval_derivatives(t_s, x, u, &mut dxdt)
        .map_err(|e| format!("derivatives: {e}"))?;
    let flows = check_power_channels(sub, t_s, x, u, rtol)?;
    check_combined_evaluation(sub, t_s, x, u, &dxdt, &flows)?;
    let energy_along = |s: f64| {
        let xs: Vec<f64> = x.iter().zip(&dxdt).map(|(xi, di)| xi + s * di).collect();
        sub.stored_energy_j(&xs)
    };
    let rate_norm = dxdt
        .iter()
        .zip(x)
        .map(|(d, xi)| (d / xi.abs().max(1e-9)).abs())
        .fold(0.0_f64, f64::max)
        .max(1e-12);
    let de_dt = central_difference(energy_along, 0.0, 1e-3 / rate_norm, 1.0);
    let rhs = flows.input_w - flows.output_w - flows.dissipated_w;
    let scale = flow_scale(&flows).max(de_dt.abs());
    if close(de_dt, rhs, rtol, rtol * scale) {
        Ok(())
    } else {
        Err(format!(
            "{}: dE/dt = {de_dt:e} W but input − output − dissipated = {rhs:e} W ({flows:?})",
            sub.name()
        ))
    }
}

/// [`EnergyAccounting::derivatives_and_power_flows`] against the separate calls' `dxdt` and
/// `flows` (and channels), compared bit for bit: both are to be the same arithmetic.
fn check_combined_evaluation<S: EnergyAccounting + ?Sized>(
    sub: &S,
    t_s: f64,
    x: &[f64],
    u: &[f64],
    dxdt: &[f64],
    flows: &PowerFlows,
) -> Result<(), String> {
    let n_channels = sub.power_channels().len();
    let mut channels = vec![0.0; n_channels];
    sub.power_flows(t_s, x, u, &mut channels)
        .map_err(|e| format!("power flows: {e}"))?;
    let mut combined_dxdt = vec![0.0; x.len()];
    let mut combined_channels = vec![0.0; n_channels];
    let combined = sub
        .derivatives_and_power_flows(t_s, x, u, &mut combined_dxdt, &mut combined_channels)
        .map_err(|e| format!("derivatives and power flows: {e}"))?;
    let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits());
    let flows_bits = |f: &PowerFlows| [f.input_w, f.output_w, f.dissipated_w];
    if same(&combined_dxdt, dxdt)
        && same(&combined_channels, &channels)
        && same(&flows_bits(&combined), &flows_bits(flows))
    {
        Ok(())
    } else {
        Err(format!(
            "{}: derivatives_and_power_flows gives dxdt {combined_dxdt:?}, channels \
             {combined_channels:?}, {combined:?}; the separate calls {dxdt:?}, {channels:?}, \
             {flows:?}",
            sub.name()
        ))
    }
}

/// Largest magnitude of a block's power flows \[W\].
fn flow_scale(flows: &PowerFlows) -> f64 {
    flows
        .input_w
        .abs()
        .max(flows.output_w.abs())
        .max(flows.dissipated_w)
}

/// Checks the power channels of `sub` at `(t, x, u)` and returns its power flows: the
/// dissipation is finite and not negative, every channel is finite, every
/// [`ChannelKind::Loss`] channel is not negative, and the loss channels sum to `dissipated_w`
/// within `rtol · max(|input|, |output|, dissipated)` (a dissipating block without loss
/// channels fails).
///
/// # Errors
/// A description of the first violation, or of an evaluation error.
pub fn check_power_channels<S: EnergyAccounting + ?Sized>(
    sub: &S,
    t_s: f64,
    x: &[f64],
    u: &[f64],
    rtol: f64,
) -> Result<PowerFlows, String> {
    let declared = sub.power_channels();
    let mut values = vec![0.0; declared.len()];
    let flows = sub
        .power_flows(t_s, x, u, &mut values)
        .map_err(|e| format!("power flows: {e}"))?;
    let name = sub.name();
    if flows.dissipated_w < 0.0 || !flows.dissipated_w.is_finite() {
        return Err(format!(
            "{name}: dissipated power {} W is negative or not finite",
            flows.dissipated_w
        ));
    }
    let mut losses = 0.0;
    for (channel, value) in declared.iter().zip(&values) {
        let negative_loss = channel.kind == ChannelKind::Loss && *value < 0.0;
        if !value.is_finite() || negative_loss {
            return Err(format!(
                "{name}: channel `{}` ({:?}) = {value} W is not finite or a negative loss",
                channel.name, channel.kind
            ));
        }
        if channel.kind == ChannelKind::Loss {
            losses += value;
        }
    }
    let scale = flow_scale(&flows);
    if close(losses, flows.dissipated_w, rtol, rtol * scale) {
        Ok(flows)
    } else {
        Err(format!(
            "{name}: loss channels sum to {losses:e} W but dissipated_w = {:e} W ({flows:?})",
            flows.dissipated_w
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{EvalError, PowerChannel, PowerFlows, Signal};

    /// A damped linear oscillator `m v̇ = F − k q − c v`, `q̇ = v`, output the velocity; the
    /// stored energy is `m v²/2 + k q²/2`, the input power `F v`, the loss `c v²`.
    #[derive(Clone, Copy)]
    struct Oscillator {
        m: f64,
        k: f64,
        c: f64,
        wrong_jacobian: bool,
        /// Its combined evaluation ([`EnergyAccounting::derivatives_and_power_flows`]) writes a
        /// velocity derivative one part in 1e15 off the separate call's.
        drifting_combined: bool,
    }

    const STATES: &[Signal] = &[Signal::new("position", "m"), Signal::new("velocity", "m/s")];
    const INPUTS: &[Signal] = &[Signal::new("force", "N")];
    const OUTPUTS: &[Signal] = &[Signal::new("velocity", "m/s")];

    impl Subsystem for Oscillator {
        fn name(&self) -> &'static str {
            "oscillator"
        }
        fn states(&self) -> &'static [Signal] {
            STATES
        }
        fn inputs(&self) -> &'static [Signal] {
            INPUTS
        }
        fn outputs(&self) -> &'static [Signal] {
            OUTPUTS
        }
        fn initial_state(&self, x0: &mut [f64]) {
            x0.fill(0.0);
        }
        fn eval_outputs(
            &self,
            _: f64,
            x: &[f64],
            _: &[f64],
            y: &mut [f64],
        ) -> Result<(), EvalError> {
            y[0] = x[1];
            Ok(())
        }
        fn eval_derivatives(
            &self,
            _: f64,
            x: &[f64],
            u: &[f64],
            dxdt: &mut [f64],
        ) -> Result<(), EvalError> {
            dxdt[0] = x[1];
            dxdt[1] = (u[0] - self.k * x[0] - self.c * x[1]) / self.m;
            Ok(())
        }
        fn jacobian(
            &self,
            _: f64,
            _: &[f64],
            _: &[f64],
            jac: &mut dyn JacobianSink,
        ) -> Result<(), EvalError> {
            jac.df_dx(0, 1, 1.0);
            let k = if self.wrong_jacobian {
                1.01 * self.k
            } else {
                self.k
            };
            jac.df_dx(1, 0, -k / self.m);
            jac.df_dx(1, 1, -self.c / self.m);
            jac.df_du(1, 0, 1.0 / self.m);
            jac.dg_dx(0, 1, 1.0);
            Ok(())
        }
    }

    const CHANNELS: &[PowerChannel] = &[
        PowerChannel::loss("damping_loss"),
        PowerChannel::meter("forward_power"),
    ];

    impl EnergyAccounting for Oscillator {
        fn stored_energy_j(&self, x: &[f64]) -> f64 {
            0.5 * self.m * x[1] * x[1] + 0.5 * self.k * x[0] * x[0]
        }
        fn power_channels(&self) -> &'static [PowerChannel] {
            CHANNELS
        }
        fn power_flows(
            &self,
            _: f64,
            x: &[f64],
            u: &[f64],
            channels: &mut [f64],
        ) -> Result<PowerFlows, EvalError> {
            let damping = self.c * x[1] * x[1];
            channels[0] = damping;
            channels[1] = (u[0] * x[1]).max(0.0);
            Ok(PowerFlows {
                input_w: u[0] * x[1],
                output_w: 0.0,
                dissipated_w: damping,
            })
        }
        fn derivatives_and_power_flows(
            &self,
            t_s: f64,
            x: &[f64],
            u: &[f64],
            dxdt: &mut [f64],
            channels: &mut [f64],
        ) -> Result<PowerFlows, EvalError> {
            self.eval_derivatives(t_s, x, u, dxdt)?;
            if self.drifting_combined {
                dxdt[1] *= 1.0 + 1e-15;
            }
            self.power_flows(t_s, x, u, channels)
        }
    }

    #[test]
    fn correct_jacobian_passes_and_a_one_percent_error_fails() {
        let good = Oscillator {
            m: 2.0,
            k: 50.0,
            c: 0.3,
            wrong_jacobian: false,
            drifting_combined: false,
        };
        assert_eq!(
            check_jacobian_fd(&good, 0.0, &[0.1, -0.4], &[3.0], 1e-6),
            Ok(())
        );
        let bad = Oscillator {
            wrong_jacobian: true,
            ..good
        };
        let err = check_jacobian_fd(&bad, 0.0, &[0.1, -0.4], &[3.0], 1e-6).unwrap_err();
        assert!(err.contains("df/dx[1][0]"), "{err}");
    }

    #[test]
    fn power_balance_passes_and_a_missing_loss_fails() {
        let osc = Oscillator {
            m: 2.0,
            k: 50.0,
            c: 0.3,
            wrong_jacobian: false,
            drifting_combined: false,
        };
        assert_eq!(
            check_power_balance(&osc, 0.0, &[0.1, -0.4], &[3.0], 1e-6),
            Ok(())
        );
        // Same oscillator, but its damping is not reported as a loss: the check must notice.
        let lossy = Oscillator { c: 3.0, ..osc };
        let unreported = Tampered(lossy, |p, c| {
            p.dissipated_w = 0.0;
            c[0] = 0.0;
        });
        assert!(check_power_balance(&unreported, 0.0, &[0.1, -0.4], &[3.0], 1e-6).is_err());
    }

    #[test]
    fn a_combined_evaluation_that_drifts_from_the_separate_calls_fails() {
        let drifting = Oscillator {
            m: 2.0,
            k: 50.0,
            c: 0.3,
            wrong_jacobian: false,
            drifting_combined: true,
        };
        // The drift is far inside the balance's tolerance; only the bitwise comparison sees it.
        let err = check_power_balance(&drifting, 0.0, &[0.1, -0.4], &[3.0], 1e-6).unwrap_err();
        assert!(err.contains("derivatives_and_power_flows"), "{err}");
    }

    #[test]
    fn channels_that_miss_the_dissipation_or_go_negative_fail() {
        let osc = Oscillator {
            m: 2.0,
            k: 50.0,
            c: 0.3,
            wrong_jacobian: false,
            drifting_combined: false,
        };
        let (x, u) = ([0.1, -0.4], [3.0]);
        let flows = check_power_channels(&osc, 0.0, &x, &u, 1e-12).unwrap();
        assert!(close(flows.dissipated_w, 0.3 * 0.16, 1e-15, 0.0));
        // The loss channel reads half the damping: the sum no longer matches.
        let half = Tampered(osc, |_, c| c[0] *= 0.5);
        let err = check_power_balance(&half, 0.0, &x, &u, 1e-6).unwrap_err();
        assert!(err.contains("loss channels sum"), "{err}");
        // A negative loss is named, even when the total is right.
        let negative = Tampered(osc, |p, c| {
            c[0] = -1.0;
            p.dissipated_w = -1.0;
        });
        let err = check_power_channels(&negative, 0.0, &x, &u, 1e-6).unwrap_err();
        assert!(err.contains("dissipated power"), "{err}");
        let negative_channel = Tampered(osc, |_, c| c[0] = -c[0]);
        let err = check_power_channels(&negative_channel, 0.0, &x, &u, 1e-6).unwrap_err();
        assert!(err.contains("`damping_loss`"), "{err}");
        // A meter may take any sign and is not part of the sum.
        let meter = Tampered(osc, |_, c| c[1] = -5.0);
        assert!(check_power_balance(&meter, 0.0, &x, &u, 1e-6).is_ok());
    }

    /// An oscillator whose power flows and channels are edited after evaluation.
    struct Tampered(Oscillator, fn(&mut PowerFlows, &mut [f64]));

    impl Subsystem for Tampered {
        fn name(&self) -> &'static str {
            "tampered"
        }
        fn states(&self) -> &'static [Signal] {
            STATES
        }
        fn inputs(&self) -> &'static [Signal] {
            INPUTS
        }
        fn outputs(&self) -> &'static [Signal] {
            OUTPUTS
        }
        fn initial_state(&self, x0: &mut [f64]) {
            self.0.initial_state(x0)
        }
        fn eval_outputs(
            &self,
            t: f64,
            x: &[f64],
            u: &[f64],
            y: &mut [f64],
        ) -> Result<(), EvalError> {
            self.0.eval_outputs(t, x, u, y)
        }
        fn eval_derivatives(
            &self,
            t: f64,
            x: &[f64],
            u: &[f64],
            d: &mut [f64],
        ) -> Result<(), EvalError> {
            self.0.eval_derivatives(t, x, u, d)
        }
        fn jacobian(
            &self,
            t: f64,
            x: &[f64],
            u: &[f64],
            j: &mut dyn JacobianSink,
        ) -> Result<(), EvalError> {
            self.0.jacobian(t, x, u, j)
        }
    }

    impl EnergyAccounting for Tampered {
        fn stored_energy_j(&self, x: &[f64]) -> f64 {
            self.0.stored_energy_j(x)
        }
        fn power_channels(&self) -> &'static [PowerChannel] {
            self.0.power_channels()
        }
        fn power_flows(
            &self,
            t: f64,
            x: &[f64],
            u: &[f64],
            c: &mut [f64],
        ) -> Result<PowerFlows, EvalError> {
            let mut p = self.0.power_flows(t, x, u, c)?;
            (self.1)(&mut p, c);
            Ok(p)
        }
    }

    #[test]
    fn central_difference_of_a_cubic_is_accurate() {
        let d = central_difference(|x| x * x * x, 2.0, 1.0, 1e-6);
        assert!(close(d, 12.0, 1e-9, 0.0));
    }
}
