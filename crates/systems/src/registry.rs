//! The block library: type name → constructor from parameters, with the documentation
//! `famsim blocks TYPE` prints (equation, signals with units, parameters with ranges).
//!
//! # Adding a block type
//!
//! Write the block (`sim_core::Subsystem` + `EnergyAccounting`, every structural Jacobian
//! entry written, the loss channels summing to the dissipation), then one [`BlockType`] entry
//! in a `library` module and its line in [`BLOCK_TYPES`]. The entry's `example` parameters and
//! `operating_point` inputs are what the generic tests run every type through: its Jacobian
//! against central differences (`sim_core::testing::check_jacobian_fd`) and its power balance
//! (`check_power_balance`) at the initial state and that operating point.

use serde::de::DeserializeOwned;
use serde_json::Value;
use sim_core::{EnergyAccounting, ParamError, Signal};

use crate::library;

/// Where a block sits in the system's energy balance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Passes energy between blocks.
    Internal,
    /// Its input energy comes from outside the system (the motor's electrical input).
    Source,
    /// Its output energy leaves the system, delivered (the prescribed demand's hydraulic work).
    Sink,
}

/// One documented parameter of a block type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ParamDoc {
    /// Field name in the block's `params`.
    pub name: &'static str,
    /// Unit (ASCII) or `-`.
    pub unit: &'static str,
    /// Allowed range or values, as the constructor checks them.
    pub range: &'static str,
    /// What it is.
    pub about: &'static str,
}

impl ParamDoc {
    /// A parameter's documentation.
    pub const fn new(
        name: &'static str,
        unit: &'static str,
        range: &'static str,
        about: &'static str,
    ) -> ParamDoc {
        ParamDoc {
            name,
            unit,
            range,
            about,
        }
    }
}

/// A block built from its parameters.
pub struct Built {
    /// The block.
    pub block: Box<dyn EnergyAccounting>,
    /// Its initial state, if not the block's own ([`sim_core::Subsystem::initial_state`]).
    pub initial: Option<Vec<f64>>,
    /// Typical magnitude of each state, in its unit: the integrator's absolute tolerance is
    /// the relative tolerance times it.
    pub scales: Vec<f64>,
}

impl Built {
    /// `block` with its own initial state and unit scales.
    pub fn plain(block: impl EnergyAccounting + 'static) -> Built {
        let n = block.states().len();
        Built {
            block: Box::new(block),
            initial: None,
            scales: vec![1.0; n],
        }
    }
}

/// A block type of the library.
pub struct BlockType {
    /// Type name in system files (`"fixed_pump"`).
    pub name: &'static str,
    /// One line.
    pub about: &'static str,
    /// The equation it implements, with its source (dissertation equation or assumption).
    pub equation: &'static str,
    /// Its parameters.
    pub params: &'static [ParamDoc],
    /// Example parameters (JSON), the ones the generic tests and `famsim blocks` use.
    pub example: &'static str,
    /// Inputs of a representative operating point (one per input, in order), for the tests.
    pub operating_point: &'static [f64],
    /// Default values of inputs that may be left unconnected.
    pub defaults: &'static [(&'static str, f64)],
    /// Its role in the ledger.
    pub role: Role,
    /// Meter channels the block books as part of its input (the muscle's conversion gain):
    /// power that enters the block beyond what its ports carry in, so the system's ledger
    /// lists them as negative terms.
    pub gains: &'static [&'static str],
    /// Validates the parameters and builds the block.
    pub build: fn(&Value) -> Result<Built, ParamError>,
}

impl BlockType {
    /// The block built from [`BlockType::example`].
    ///
    /// # Errors
    /// The constructor's [`ParamError`] (an example that does not build is a bug the tests
    /// catch).
    pub fn build_example(&self) -> Result<Built, ParamError> {
        let params: Value = serde_json::from_str(self.example).map_err(|e| ParamError::Parse {
            message: e.to_string(),
        })?;
        (self.build)(&params)
    }

    /// The default of input `input`, if it has one.
    pub fn default_of(&self, input: &str) -> Option<f64> {
        self.defaults
            .iter()
            .find(|(name, _)| *name == input)
            .map(|&(_, v)| v)
    }

    /// The documentation `famsim blocks TYPE` prints: equation, signals with units (from the
    /// example block: per-instance units follow its parameters), channels, parameters.
    pub fn describe(&self) -> String {
        let mut s = format!(
            "{} — {}\n\nequation: {}\n",
            self.name, self.about, self.equation
        );
        match self.build_example() {
            Ok(built) => {
                let b = &built.block;
                let defaults = |sig: &Signal| {
                    self.default_of(sig.name)
                        .map_or_else(String::new, |v| format!(" (default {v})"))
                };
                for (kind, signals) in [
                    ("states", b.states()),
                    ("inputs", b.inputs()),
                    ("outputs", b.outputs()),
                ] {
                    s.push_str(&format!("\n{kind}:\n"));
                    if signals.is_empty() {
                        s.push_str("  (none)\n");
                    }
                    for sig in signals {
                        s.push_str(&format!(
                            "  {:28} [{}]{}\n",
                            sig.name,
                            sig.unit,
                            if kind == "inputs" {
                                defaults(sig)
                            } else {
                                String::new()
                            }
                        ));
                    }
                }
                s.push_str("\npower channels [W]:\n");
                if b.power_channels().is_empty() {
                    s.push_str("  (none)\n");
                }
                for c in b.power_channels() {
                    s.push_str(&format!("  {:28} {:?}\n", c.name, c.kind));
                }
            }
            Err(e) => s.push_str(&format!("\n(example does not build: {e})\n")),
        }
        s.push_str("\nparameters:\n");
        for p in self.params {
            s.push_str(&format!(
                "  {:36} [{}] {}: {}\n",
                p.name, p.unit, p.range, p.about
            ));
        }
        s.push_str(&format!("\nexample params: {}\n", self.example));
        s
    }

    /// `name [unit], ...` of the example block's inputs and outputs, for one-line listings.
    pub fn signal_summary(&self) -> String {
        let Ok(built) = self.build_example() else {
            return String::from("(example does not build)");
        };
        let list = |signals: &[Signal]| {
            signals
                .iter()
                .map(|s| format!("{} [{}]", s.name, s.unit))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let b = &built.block;
        format!(
            "in: {}; out: {}",
            or_none(list(b.inputs())),
            or_none(list(b.outputs()))
        )
    }
}

fn or_none(s: String) -> String {
    if s.is_empty() { String::from("-") } else { s }
}

/// Every block type, in the order `famsim blocks` lists them.
pub const BLOCK_TYPES: &[&BlockType] = &[
    &library::supply::DC_MOTOR,
    &library::supply::FIXED_PUMP,
    &library::supply::VARIABLE_PUMP,
    &library::supply::PRESSURE_COMPENSATOR,
    &library::supply::ACCUMULATOR,
    &library::supply::RELIEF_VALVE,
    &library::supply::FLOW_JUNCTION,
    &library::supply::SUPPLY_LINE,
    &library::supply::ORIFICE,
    &library::hydraulic::TANK,
    &library::hydraulic::HYDRAULIC_VOLUME,
    &library::hydraulic::VALVE,
    &library::hydraulic::PRESSURE_CONTROL_VALVE,
    &library::muscle::MUSCLE,
    &library::bundle::PVR_BUNDLE,
    &library::mechanics::HANGING_MASS,
    &library::mechanics::LINEAR_SPRING,
    &library::mechanics::REVOLUTE_JOINT,
    &library::mechanics::PULLEY,
    &library::mechanics::LOAD_FORCE,
    &library::tracking::TRACKED_LOAD,
    &library::tracking::INVERSE_DYNAMICS,
    &library::climbing::CLIMBER,
    &library::climbing::CLIMB_METER,
    &library::signals::CONSTANT,
    &library::signals::SINE_REFERENCE,
    &library::signals::PD_CONTROLLER,
];

/// The block type named `name`.
pub fn find(name: &str) -> Option<&'static BlockType> {
    BLOCK_TYPES.iter().copied().find(|t| t.name == name)
}

/// The names of every block type, comma-separated (for error messages).
pub(crate) fn known_names() -> String {
    BLOCK_TYPES
        .iter()
        .map(|t| t.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// `params` as `T` ([`ParamError::Parse`] naming serde's complaint: unknown or missing field).
pub(crate) fn parse<T: DeserializeOwned>(params: &Value) -> Result<T, ParamError> {
    serde_json::from_value(params.clone()).map_err(|e| ParamError::Parse {
        message: e.to_string(),
    })
}
