//! The dynamic-block trait every physical subsystem implements, and its optional capabilities.
//!
//! Why `f64` slices and not nalgebra or faer types: the domain crates then do not depend on the
//! integrator's linear algebra, and `coupled-sim` can hold `Box<dyn Subsystem>` (no associated
//! types). Slice lengths are the caller's contract: `x.len()` equals `states().len()`, `u.len()`
//! equals `inputs().len()`, and so on. Implementations check them with `debug_assert!` only,
//! because these methods sit on the integrator's hot path.

use crate::error::EvalError;

/// Name and unit of one state, input or output.
///
/// The unit is one ASCII spelling (`"N*m"`, `"m^3/s"`, `"rad/s"`, `"-"`), because wiring
/// compares units for equality.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Signal {
    /// Signal name, snake case, without unit suffix (`"armature_current"`).
    pub name: &'static str,
    /// SI unit in ASCII (`"A"`).
    pub unit: &'static str,
}

impl Signal {
    /// A signal with this name and unit.
    pub const fn new(name: &'static str, unit: &'static str) -> Signal {
        Signal { name, unit }
    }
}

/// Receives the nonzero partial derivatives of a subsystem, in local indices.
///
/// `coupled-sim` maps them to global positions. Implementations of
/// [`Subsystem::jacobian`] write every *structurally* nonzero entry, even when its value is 0
/// at this point, so the first call defines the sparsity pattern.
pub trait JacobianSink {
    /// `∂f[row]/∂x[col]`.
    fn df_dx(&mut self, row: usize, col: usize, value: f64);
    /// `∂f[row]/∂u[col]`.
    fn df_du(&mut self, row: usize, col: usize, value: f64);
    /// `∂g[row]/∂x[col]`.
    fn dg_dx(&mut self, row: usize, col: usize, value: f64);
    /// `∂g[row]/∂u[col]`.
    fn dg_du(&mut self, row: usize, col: usize, value: f64);
}

/// A dynamic block `ẋ = f(t, x, u)`, `y = g(t, x, u)`.
pub trait Subsystem {
    /// Short, stable name used in errors and wiring (`"dc_motor"`).
    fn name(&self) -> &'static str;
    /// States, in state-vector order.
    fn states(&self) -> &'static [Signal];
    /// Inputs, in input-vector order.
    fn inputs(&self) -> &'static [Signal];
    /// Outputs, in output-vector order.
    fn outputs(&self) -> &'static [Signal];
    /// Writes the initial state.
    fn initial_state(&self, x0: &mut [f64]);
    /// Writes the outputs `y = g(t, x, u)`.
    ///
    /// # Errors
    /// [`EvalError`] when `x` or `u` leaves the model's domain.
    fn eval_outputs(&self, t_s: f64, x: &[f64], u: &[f64], y: &mut [f64]) -> Result<(), EvalError>;
    /// Writes the derivatives `ẋ = f(t, x, u)`.
    ///
    /// # Errors
    /// [`EvalError`] when `x` or `u` leaves the model's domain.
    fn eval_derivatives(
        &self,
        t_s: f64,
        x: &[f64],
        u: &[f64],
        dxdt: &mut [f64],
    ) -> Result<(), EvalError>;
    /// Writes ∂f/∂x, ∂f/∂u, ∂g/∂x and ∂g/∂u in local indices.
    ///
    /// # Errors
    /// [`EvalError`] when `x` or `u` leaves the model's domain.
    fn jacobian(
        &self,
        t_s: f64,
        x: &[f64],
        u: &[f64],
        jac: &mut dyn JacobianSink,
    ) -> Result<(), EvalError>;
}

/// Instantaneous power of one subsystem, split so that every watt is accounted for.
///
/// The balance is `dE/dt = input_w − output_w − dissipated_w`, where `E` is
/// [`EnergyAccounting::stored_energy_j`] and `dissipated_w ≥ 0` is the sum of the named losses.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PowerFlows {
    /// Power flowing in across the subsystem's ports \[W\].
    pub input_w: f64,
    /// Power flowing out across the subsystem's ports \[W\].
    pub output_w: f64,
    /// Power turned into heat, the sum of all named losses \[W\], never negative.
    pub dissipated_w: f64,
}

/// Optional capability of every subsystem that stores or converts energy.
pub trait EnergyAccounting: Subsystem {
    /// Energy stored in the state `x` \[J\].
    fn stored_energy_j(&self, x: &[f64]) -> f64;
    /// Power flows at `(t, x, u)`.
    ///
    /// # Errors
    /// [`EvalError`] when `x` or `u` leaves the model's domain.
    fn power_flows(&self, t_s: f64, x: &[f64], u: &[f64]) -> Result<PowerFlows, EvalError>;
}
