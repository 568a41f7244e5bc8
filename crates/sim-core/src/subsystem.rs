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
/// [`EnergyAccounting::stored_energy_j`] and `dissipated_w ≥ 0` is the sum of the block's
/// [`ChannelKind::Loss`] channels ([`EnergyAccounting::power_channels`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PowerFlows {
    /// Power flowing in across the subsystem's ports \[W\].
    pub input_w: f64,
    /// Power flowing out across the subsystem's ports \[W\].
    pub output_w: f64,
    /// Power turned into heat, the sum of the loss channels \[W\], never negative.
    pub dissipated_w: f64,
}

/// What a [`PowerChannel`] measures (written `"loss"` or `"meter"` in files).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ChannelKind {
    /// A named part of [`PowerFlows::dissipated_w`]: never negative, and a block's loss
    /// channels sum to its `dissipated_w`.
    Loss,
    /// A metered power that is not a loss (any sign), already contained in the block's other
    /// terms: the hydraulic work at a muscle inlet (part of `output_w`), the lift work
    /// `m g max(v, 0)` (part of `dE/dt`), the part of a conversion booked as an input.
    Meter,
}

/// One named power channel of a block: a power in W that a ledger integrates into J.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct PowerChannel {
    /// Channel name, snake case, without unit suffix (`"copper_loss"`).
    pub name: &'static str,
    /// Loss (part of the dissipation) or meter.
    pub kind: ChannelKind,
}

impl PowerChannel {
    /// Unit of every channel's value (its integral is in J).
    pub const UNIT: &'static str = "W";

    /// A loss channel named `name`.
    pub const fn loss(name: &'static str) -> PowerChannel {
        PowerChannel {
            name,
            kind: ChannelKind::Loss,
        }
    }

    /// A meter channel named `name`.
    pub const fn meter(name: &'static str) -> PowerChannel {
        PowerChannel {
            name,
            kind: ChannelKind::Meter,
        }
    }
}

/// Optional capability of every subsystem that stores or converts energy.
///
/// A block that dissipates names its losses: [`EnergyAccounting::power_channels`] declares
/// them and [`EnergyAccounting::power_flows`] fills them in the same evaluation as the totals
/// (a heavy block is evaluated once for both).
pub trait EnergyAccounting: Subsystem {
    /// Energy stored in the state `x` \[J\].
    fn stored_energy_j(&self, x: &[f64]) -> f64;
    /// The block's power channels, in the order [`EnergyAccounting::power_flows`] writes them
    /// (default none: a block that dissipates nothing and meters nothing).
    fn power_channels(&self) -> &'static [PowerChannel] {
        &[]
    }
    /// Power flows at `(t, x, u)`, and the value of every channel of
    /// [`EnergyAccounting::power_channels`] written into `channels` \[W\] (its length is the
    /// number of channels; the loss channels sum to the returned `dissipated_w`).
    ///
    /// # Errors
    /// [`EvalError`] when `x` or `u` leaves the model's domain.
    fn power_flows(
        &self,
        t_s: f64,
        x: &[f64],
        u: &[f64],
        channels: &mut [f64],
    ) -> Result<PowerFlows, EvalError>;
    /// The derivatives ([`Subsystem::eval_derivatives`]) and the power flows
    /// ([`EnergyAccounting::power_flows`]) at one `(t, x, u)`: what an integrator with an energy
    /// ledger needs at every evaluation. The default calls the two; a block whose two share an
    /// expensive evaluation (a linkage's kinematics, a force law) overrides it to evaluate once,
    /// and must write exactly what the two write (`sim_core::testing::check_power_balance`
    /// compares them bit for bit).
    ///
    /// # Errors
    /// [`EvalError`] when `x` or `u` leaves the model's domain.
    fn derivatives_and_power_flows(
        &self,
        t_s: f64,
        x: &[f64],
        u: &[f64],
        dxdt: &mut [f64],
        channels: &mut [f64],
    ) -> Result<PowerFlows, EvalError> {
        self.eval_derivatives(t_s, x, u, dxdt)?;
        self.power_flows(t_s, x, u, channels)
    }
}
