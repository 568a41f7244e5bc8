//! One FMU instance in safe Rust: the spec read from `resources/` at instantiation, the
//! variables by value reference, the FMI 2.0 state machine (instantiated → initialisation →
//! running → terminated) and the model behind it (a [`CoSim`] or a muscle). Every failure is
//! an `Err(message)` naming the variable, field or time at fault; module `ffi` turns it into
//! `fmi2Error` and a logger call.

use std::path::Path;

use fam_model::Fam;
use famsim::fmu::{Causality, FmuKind, SPEC_FILE, Spec, Variable};
use serde_json::Value;

use crate::cosim::CoSim;
use crate::muscle;

/// The model once initialised.
enum Running {
    CoSim(Box<CoSim>),
    Muscle(Box<Fam>),
}

/// Where the instance is in FMI's state machine.
enum Phase {
    /// Instantiated, or in initialisation mode: parameters and inputs may be set.
    Setup { initializing: bool },
    /// Initialised.
    Running(Running),
    /// `fmi2Terminate` was called.
    Terminated,
}

/// An instance.
pub(crate) struct Instance {
    spec: Spec,
    variables: Vec<Variable>,
    /// The spec's tree with the parameters set so far.
    tree: Value,
    /// Current value of every variable (outputs as last computed).
    values: Vec<f64>,
    start_s: f64,
    stop_s: Option<f64>,
    phase: Phase,
}

impl Instance {
    /// Reads the spec in `resources` and checks that it is the one `guid` and `co_simulation`
    /// (the interface asked for) describe.
    ///
    /// # Errors
    /// A message naming the file or the mismatch.
    pub(crate) fn new(resources: &Path, guid: &str, co_simulation: bool) -> Result<Self, String> {
        let path = resources.join(SPEC_FILE);
        let text = std::fs::read_to_string(&path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let spec: Spec = serde_json::from_str(&text)
            .map_err(|e| format!("{}: not an FMU spec: {e}", path.display()))?;
        if spec.format != famsim::fmu::SPEC_FORMAT {
            return Err(format!(
                "{}: spec format {} is not the {} this binary reads",
                path.display(),
                spec.format,
                famsim::fmu::SPEC_FORMAT
            ));
        }
        if spec.guid != guid {
            return Err(format!(
                "GUID {guid} is not this FMU's {} (modelDescription.xml and resources differ)",
                spec.guid
            ));
        }
        let wanted = if co_simulation {
            FmuKind::CoSimulation
        } else {
            FmuKind::Muscle
        };
        if spec.kind != wanted {
            return Err(format!(
                "this FMU is {:?}; it was instantiated for {}",
                spec.kind,
                if co_simulation {
                    "co-simulation"
                } else {
                    "model exchange"
                }
            ));
        }
        let variables = spec.variables().map_err(|e| e.to_string())?;
        let values = variables.iter().map(|v| v.start.unwrap_or(0.0)).collect();
        Ok(Instance {
            tree: spec.tree.clone(),
            spec,
            variables,
            values,
            start_s: 0.0,
            stop_s: None,
            phase: Phase::Setup {
                initializing: false,
            },
        })
    }

    /// `fmi2SetupExperiment`: start and (optionally) stop time.
    ///
    /// # Errors
    /// Outside setup, or a stop time before the start.
    pub(crate) fn setup_experiment(
        &mut self,
        start_s: f64,
        stop_s: Option<f64>,
    ) -> Result<(), String> {
        self.in_setup("fmi2SetupExperiment")?;
        if !start_s.is_finite() || stop_s.is_some_and(|s| !(s.is_finite() && s > start_s)) {
            return Err(format!(
                "experiment start {start_s} s, stop {stop_s:?} s: the stop time must be finite and after the start"
            ));
        }
        self.start_s = start_s;
        self.stop_s = stop_s;
        Ok(())
    }

    fn in_setup(&self, call: &str) -> Result<bool, String> {
        match self.phase {
            Phase::Setup { initializing } => Ok(initializing),
            _ => Err(format!("{call} is allowed only before initialisation ends")),
        }
    }

    /// `fmi2EnterInitializationMode`.
    ///
    /// # Errors
    /// Outside setup.
    pub(crate) fn enter_initialization(&mut self) -> Result<(), String> {
        self.in_setup("fmi2EnterInitializationMode")?;
        self.phase = Phase::Setup { initializing: true };
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: builds the model from the parameters set.
    ///
    /// # Errors
    /// Not in initialisation mode, or a parameter the model refuses (its field and range).
    pub(crate) fn exit_initialization(&mut self) -> Result<(), String> {
        if !self.in_setup("fmi2ExitInitializationMode")? {
            return Err("fmi2ExitInitializationMode before fmi2EnterInitializationMode".into());
        }
        let running = match self.spec.kind {
            FmuKind::CoSimulation => {
                let setup = self.spec.system(&self.tree).map_err(|e| e.to_string())?;
                let names = |c: Causality| -> Vec<&str> {
                    self.variables
                        .iter()
                        .filter(|v| v.causality == c)
                        .map(|v| v.name.as_str())
                        .collect()
                };
                let cosim = CoSim::new(
                    setup,
                    &names(Causality::Input),
                    &names(Causality::Output),
                    self.start_s,
                    self.stop_s,
                )?;
                Running::CoSim(Box::new(cosim))
            }
            FmuKind::Muscle => Running::Muscle(Box::new(
                self.spec.muscle(&self.tree).map_err(|e| e.to_string())?,
            )),
        };
        self.phase = Phase::Running(running);
        self.update_outputs()
    }

    /// `fmi2Terminate`.
    pub(crate) fn terminate(&mut self) {
        self.phase = Phase::Terminated;
    }

    /// `fmi2Reset`: back to the instantiated state with the spec's start values.
    pub(crate) fn reset(&mut self) {
        self.tree = self.spec.tree.clone();
        self.values = self
            .variables
            .iter()
            .map(|v| v.start.unwrap_or(0.0))
            .collect();
        self.start_s = 0.0;
        self.stop_s = None;
        self.phase = Phase::Setup {
            initializing: false,
        };
    }

    fn variable(&self, vr: u32) -> Result<&Variable, String> {
        self.variables.get(vr as usize).ok_or_else(|| {
            format!(
                "value reference {vr} is not a variable of this FMU (0..{})",
                self.variables.len()
            )
        })
    }

    /// `fmi2GetReal` of one variable.
    ///
    /// # Errors
    /// An unknown value reference.
    pub(crate) fn get(&self, vr: u32) -> Result<f64, String> {
        self.variable(vr)?;
        Ok(self.values[vr as usize])
    }

    /// `fmi2SetReal` of one variable: a parameter before initialisation ends, an input at any
    /// time while running (a muscle's outputs follow at once).
    ///
    /// # Errors
    /// An unknown value reference, an output, a parameter after initialisation, a value the
    /// field refuses, or a muscle input out of its range.
    pub(crate) fn set(&mut self, vr: u32, value: f64) -> Result<(), String> {
        let variable = self.variable(vr)?;
        match variable.causality {
            Causality::Output => {
                return Err(format!(
                    "`{}` is an output and cannot be set",
                    variable.name
                ));
            }
            Causality::Parameter => {
                if self.in_setup("setting a parameter").is_err() {
                    return Err(format!(
                        "parameter `{}` can be set only before initialisation ends",
                        variable.name
                    ));
                }
                let name = variable.name.clone();
                famsim::fmu::set_parameter(&mut self.tree, &name, value)?;
            }
            Causality::Input => {
                if !value.is_finite() {
                    return Err(format!(
                        "input `{}` = {value} is not a finite number",
                        variable.name
                    ));
                }
            }
        }
        let old = self.values[vr as usize];
        self.values[vr as usize] = value;
        if matches!(self.phase, Phase::Running(_))
            && let Err(e) = self.update_outputs()
        {
            self.values[vr as usize] = old;
            let _ = self.update_outputs();
            return Err(e);
        }
        Ok(())
    }

    fn inputs(&self) -> Vec<f64> {
        self.variables
            .iter()
            .zip(&self.values)
            .filter(|(v, _)| v.causality == Causality::Input)
            .map(|(_, &x)| x)
            .collect()
    }

    /// Recomputes the outputs at the current point and inputs.
    fn update_outputs(&mut self) -> Result<(), String> {
        let inputs = self.inputs();
        let outputs: Vec<f64> = match &self.phase {
            Phase::Running(running) => match running {
                Running::CoSim(cosim) => cosim.outputs(&inputs)?,
                Running::Muscle(fam) => {
                    let [p, e, r] = [inputs[0], inputs[1], inputs[2]];
                    muscle::outputs(fam, [p, e, r])?.to_vec()
                }
            },
            _ => return Ok(()),
        };
        let slots = self
            .variables
            .iter()
            .enumerate()
            .filter(|(_, v)| v.causality == Causality::Output)
            .map(|(k, _)| k);
        for (k, y) in slots.zip(outputs) {
            self.values[k] = y;
        }
        Ok(())
    }

    /// `fmi2DoStep`.
    ///
    /// # Errors
    /// Not a running co-simulation, or the step fails (its time named).
    pub(crate) fn do_step(&mut self, t_s: f64, h_s: f64) -> Result<(), String> {
        let inputs = self.inputs();
        let Phase::Running(running) = &mut self.phase else {
            return Err("fmi2DoStep before initialisation ends, or after fmi2Terminate".into());
        };
        let Running::CoSim(cosim) = running else {
            return Err("fmi2DoStep on a model-exchange FMU".into());
        };
        cosim.do_step(t_s, h_s, &inputs)?;
        self.update_outputs()
    }

    /// The co-simulation's current time (for `fmi2GetRealStatus(fmi2LastSuccessfulTime)`).
    pub(crate) fn time_s(&self) -> f64 {
        match &self.phase {
            Phase::Running(running) => match running {
                Running::CoSim(cosim) => cosim.time_s(),
                Running::Muscle(_) => self.start_s,
            },
            _ => self.start_s,
        }
    }
}
