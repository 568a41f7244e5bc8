//! `famsim fmu FILE --out NAME.fmu`: an FMI 2.0 Functional Mock-up Unit of a scenario file
//! (co-simulation: a system file, or a built-in kind through its system definition,
//! [`systems::builtin`]) or of one muscle (`--muscle`, model exchange), for Simscape,
//! OpenModelica, Dymola or FMPy (README, "FMU export").
//!
//! This module is the half of the FMU that is not binary code: the [`Spec`] an FMU is built
//! from and carries in `resources/famsim_fmu.json` (the file's tree with its includes
//! resolved, the chosen inputs and outputs), its variables ([`Spec::variables`], in
//! value-reference order), the model it builds ([`Spec::system`], [`Spec::muscle`]),
//! `modelDescription.xml` (module `description`) and the archive (module `archive`). The
//! binary (`binaries/linux64/<identifier>.so`) is the `famsim-fmu` crate's cdylib, which reads
//! the spec at instantiation and calls the functions here, so the variables the description
//! lists and the ones the binary serves are computed by one function.
//!
//! Where the library comes from: `--library PATH`, or `libfamsim_fmu.so` beside the running
//! `famsim` executable (`cargo build -p famsim-fmu` puts it in the same target folder).

mod archive;
mod description;
mod variables;

use std::path::{Path, PathBuf};

use fam_model::Fam;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::api::{self, Format, Source};
use crate::error::CliError;
use crate::scenario::Scenario;
use crate::{input, runner};

pub use variables::{
    Causality, MUSCLE_INPUTS, MUSCLE_OUTPUTS, Variable, external_inputs, ledger_terms,
};

/// Version of the [`Spec`] layout in `resources/famsim_fmu.json`.
pub const SPEC_FORMAT: u32 = 1;
/// Where the spec sits in the FMU's `resources/`.
pub const SPEC_FILE: &str = "famsim_fmu.json";

/// Which FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FmuKind {
    /// A co-simulation FMU of a `kind = "system"` file: `fmi2DoStep` integrates it.
    CoSimulation,
    /// A model-exchange FMU of one muscle: outputs are algebraic in the inputs.
    Muscle,
}

/// What an FMU is built from, as its `resources/famsim_fmu.json` holds it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// [`SPEC_FORMAT`].
    pub format: u32,
    /// Co-simulation or the muscle.
    pub kind: FmuKind,
    /// The FMI model identifier (a C identifier; the binary's file stem).
    pub identifier: String,
    /// The FMU's GUID (a hash of the rest of the spec).
    pub guid: String,
    /// The name of the file it was built from.
    pub source_file: String,
    /// That file's tree, includes resolved (a scenario, or a muscle's `params`).
    pub tree: Value,
    /// Co-simulation inputs: externally driven inputs (`block.signal`) the FMU takes over.
    pub inputs: Vec<String>,
    /// Co-simulation outputs: recorded columns (`block.signal`) and ledger terms
    /// (`ledger.block.term`); empty for all of them.
    pub outputs: Vec<String>,
}

/// A system built from a spec's tree, and the integrator tolerance its file asks for.
pub struct SystemSetup {
    /// The system (a built-in kind's as its system definition, [`systems::builtin`]).
    pub model: systems::SystemModel,
    /// `run.rtol` of the file.
    pub rtol: f64,
    /// `run.t_end_s` of the file, if given (the default experiment's stop time).
    pub t_end_s: Option<f64>,
}

impl Spec {
    /// The file the spec's messages name for its tree: the spec in the FMU's resources.
    fn file(&self) -> PathBuf {
        Path::new("resources").join(SPEC_FILE)
    }

    /// Builds the system of a co-simulation spec from `tree` (the spec's tree with the
    /// importer's parameter values set).
    ///
    /// # Errors
    /// [`CliError::Input`] naming the field's full path and the allowed range.
    pub fn system(&self, tree: &Value) -> Result<SystemSetup, CliError> {
        let scenario = Scenario::load_from(&self.file(), Some(&tree.to_string()))?;
        let (kind, settings, params) = scenario.split()?;
        let definition = (kind.system)(&params, &self.file())
            .map_err(|e| scenario.origins.relocate(e, &params))?;
        let model = systems::SystemModel::new(&definition)
            .map_err(|e| runner::model_error(&self.file(), e.into()))
            .map_err(|e| scenario.origins.relocate(e, &params))?;
        Ok(SystemSetup {
            model,
            rtol: settings.rtol,
            t_end_s: settings.t_end_s,
        })
    }

    /// Builds the muscle of a muscle spec from `tree` (its `params`, the importer's parameter
    /// values set).
    ///
    /// # Errors
    /// [`CliError::Input`] naming the field and the allowed range.
    pub fn muscle(&self, tree: &Value) -> Result<Fam, CliError> {
        let text = tree.to_string();
        api::muscle(&Source::Text {
            text: &text,
            format: Format::Json,
            base_dir: Path::new("resources"),
        })
    }

    /// The variables, in value-reference order (value reference = index).
    ///
    /// # Errors
    /// As [`Spec::system`] and [`Spec::muscle`] for the spec's own tree, or a `--input` or
    /// `--output` that names no such signal.
    pub fn variables(&self) -> Result<Vec<Variable>, CliError> {
        variables::of(self)
    }
}

/// Sets the number at `path` of `tree` (a parameter of [`Spec::variables`]) to `value`.
///
/// # Errors
/// A message naming the path if `value` is not finite, or not whole where the file writes an
/// integer.
pub fn set_parameter(tree: &mut Value, path: &str, value: f64) -> Result<(), String> {
    input::number_at(tree, path)?;
    if !value.is_finite() {
        return Err(format!(
            "parameter `{path}` = {value} is not a finite number"
        ));
    }
    if input::is_integer_at(tree, path) && !(value.fract() == 0.0 && value.abs() <= 2f64.powi(53)) {
        return Err(format!(
            "parameter `{path}` = {value} must be a whole number (the file writes an integer)"
        ));
    }
    input::set_number(tree, path, value);
    Ok(())
}

/// What `famsim fmu` is asked for.
#[derive(Debug, Clone, Default)]
pub(crate) struct Request {
    pub(crate) file: PathBuf,
    pub(crate) out: PathBuf,
    pub(crate) muscle: bool,
    pub(crate) inputs: Vec<String>,
    pub(crate) outputs: Vec<String>,
    pub(crate) library: Option<PathBuf>,
}

/// `famsim fmu`: reads the file, checks the spec by listing its variables, and writes the FMU.
///
/// # Errors
/// [`CliError::Input`] for a bad file, field, input or output name, a missing library or an
/// `--out` that is not an `.fmu` famsim may write; [`CliError::Io`] when writing.
pub(crate) fn main(request: &Request) -> Result<(), CliError> {
    let spec = spec_of(request)?;
    let variables = spec.variables()?;
    let xml = description::model_description(&spec, &variables)?;
    let library = match &request.library {
        Some(path) => path.clone(),
        None => default_library().map_err(CliError::io(&request.out))?,
    };
    let binary = std::fs::read(&library).map_err(|e| {
        CliError::input(
            &library,
            format!(
                "cannot read the FMU library ({e}); build it with `cargo build -p famsim-fmu` \
                 or name it with --library"
            ),
        )
    })?;
    let mut resources = vec![(SPEC_FILE.to_owned(), output_json(&spec))];
    let original = std::fs::read_to_string(&request.file).map_err(CliError::io(&request.file))?;
    resources.push((format!("source/{}", spec.source_file), original));
    archive::write(&request.out, &spec.identifier, &xml, &binary, &resources)?;
    let n = |c: Causality| variables.iter().filter(|v| v.causality == c).count();
    sayln!(
        "{} FMU `{}`: {} parameters, {} inputs, {} outputs; written to {}",
        match spec.kind {
            FmuKind::CoSimulation => "co-simulation",
            FmuKind::Muscle => "model-exchange",
        },
        spec.identifier,
        n(Causality::Parameter),
        n(Causality::Input),
        n(Causality::Output),
        request.out.display()
    );
    Ok(())
}

fn output_json(spec: &Spec) -> String {
    crate::output::json(spec)
}

/// `libfamsim_fmu.so` beside the running executable.
fn default_library() -> std::io::Result<PathBuf> {
    let exe = std::env::current_exe()?;
    let dir = exe
        .parent()
        .ok_or_else(|| std::io::Error::other("the famsim executable has no folder"))?;
    Ok(dir.join("libfamsim_fmu.so"))
}

/// The spec of a request: the file read (includes resolved), the identifier from `--out`.
fn spec_of(request: &Request) -> Result<Spec, CliError> {
    let (file_tree, _) = input::read_tree(&request.file)?;
    let (kind, tree) = if request.muscle {
        // A parameter file's `params`, or the bare table.
        let tree = match &file_tree {
            Value::Object(map) if map.contains_key("params") => {
                map.get("params").cloned().unwrap_or(Value::Null)
            }
            other => other.clone(),
        };
        (FmuKind::Muscle, tree)
    } else {
        (FmuKind::CoSimulation, file_tree)
    };
    if request.muscle && !(request.inputs.is_empty() && request.outputs.is_empty()) {
        return Err(CliError::input(
            &request.file,
            "--input and --output choose co-simulation variables; a muscle FMU's inputs and \
             outputs are fixed (README, \"FMU export\")",
        ));
    }
    let identifier = identifier_of(&request.out)?;
    let source_file = request
        .file
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "model".to_owned());
    let mut spec = Spec {
        format: SPEC_FORMAT,
        kind,
        identifier,
        guid: String::new(),
        source_file,
        tree,
        inputs: request.inputs.clone(),
        outputs: request.outputs.clone(),
    };
    spec.guid = guid(&output_json(&spec));
    Ok(spec)
}

/// The model identifier: `--out`'s stem, which must be a C identifier (it names the binary
/// and, in importers that link statically, prefixes its functions).
fn identifier_of(out: &Path) -> Result<String, CliError> {
    let ext = out.extension().and_then(|e| e.to_str());
    let stem = out.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    let c_identifier = stem
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && stem.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if ext != Some("fmu") || !c_identifier {
        return Err(CliError::input(
            out,
            "--out must be NAME.fmu with NAME a C identifier (letters, digits, `_`, not \
             starting with a digit): NAME is the FMU's model identifier",
        ));
    }
    Ok(stem.to_owned())
}

/// A GUID from the text of the spec (FNV-1a, 128 bits): the same spec, the same GUID.
fn guid(text: &str) -> String {
    const OFFSET: u128 = 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d;
    const PRIME: u128 = 0x0000_0000_0100_0000_0000_0000_0000_013b;
    let hash = text
        .bytes()
        .fold(OFFSET, |h, b| (h ^ u128::from(b)).wrapping_mul(PRIME));
    let hex = format!("{hash:032x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn repo(path: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../..")
            .join(path)
    }

    fn request(file: &str, inputs: &[&str], outputs: &[&str]) -> Request {
        Request {
            file: repo(file),
            out: PathBuf::from("supply.fmu"),
            inputs: inputs.iter().map(|s| (*s).to_owned()).collect(),
            outputs: outputs.iter().map(|s| (*s).to_owned()).collect(),
            ..Request::default()
        }
    }

    const SUPPLY: &str = "data/scenarios/systems/supply_continuous.toml";

    #[test]
    fn supply_variables_are_parameters_then_inputs_then_outputs() {
        let spec = spec_of(&request(SUPPLY, &["motor.voltage"], &[])).unwrap();
        let vars = spec.variables().unwrap();
        let first = |c: Causality| vars.iter().position(|v| v.causality == c).unwrap();
        let last = |c: Causality| vars.iter().rposition(|v| v.causality == c).unwrap();
        assert!(last(Causality::Parameter) < first(Causality::Input));
        assert!(last(Causality::Input) < first(Causality::Output));
        let voltage = vars.iter().find(|v| v.name == "motor.voltage").unwrap();
        // The input starts at the value of the component that drives it in the file.
        assert_eq!(
            (voltage.causality, voltage.start, voltage.unit.as_deref()),
            (Causality::Input, Some(8.0), Some("V"))
        );
        // A recorded signal that is also the input is not an output as well.
        assert_eq!(vars.iter().filter(|v| v.name == "motor.voltage").count(), 1);
        let r = vars
            .iter()
            .find(|v| v.name == "block.0.params.armature_resistance_ohm")
            .unwrap();
        assert_eq!(
            (r.unit.as_deref(), r.range),
            (Some("Ohm"), (Some(0.0), None))
        );
        assert!(vars.iter().any(|v| v.name == "ledger.motor.copper_loss"));
        assert!(!vars.iter().any(|v| v.name.starts_with("run.")));
        let xml = description::model_description(&spec, &vars).unwrap();
        assert!(
            xml.contains(r#"<DefaultExperiment startTime="0" stopTime="2e0" tolerance="1e-6"/>"#)
        );
        assert!(xml.contains(r#"name="motor.voltage" valueReference=""#));
    }

    #[test]
    fn bad_inputs_and_outputs_are_named_with_the_choices() {
        let message = |inputs: &[&str], outputs: &[&str]| {
            let spec = spec_of(&request(SUPPLY, inputs, outputs)).unwrap();
            spec.variables().unwrap_err().to_string()
        };
        let wired = message(&["pump.shaft_speed"], &[]);
        assert!(
            wired.contains("`pump.shaft_speed` is not an externally driven input"),
            "{wired}"
        );
        assert!(wired.contains("motor.voltage"), "{wired}");
        let unknown = message(&[], &["motor.torque"]);
        assert!(unknown.contains("--output `motor.torque`"), "{unknown}");
        assert!(unknown.contains("motor.shaft_speed"), "{unknown}");
        let twice = message(&["motor.voltage", "motor.voltage"], &[]);
        assert!(twice.contains("given twice"), "{twice}");
    }

    #[test]
    fn a_built_in_kind_is_its_system_with_the_kinds_own_parameters() {
        let spec = spec_of(&request(
            "data/scenarios/climbing_robot.toml",
            &["motor.voltage"],
            &[],
        ))
        .unwrap();
        let vars = spec.variables().unwrap();
        let find = |name: &str| vars.iter().find(|v| v.name == name);
        // Parameters are the scenario's own numbers, by the paths the file and sweeps use.
        let mass = find("setup.body.mass_kg").unwrap();
        assert_eq!(
            (mass.causality, mass.start, mass.unit.as_deref()),
            (Causality::Parameter, Some(1.264), Some("kg"))
        );
        assert!(!vars.iter().any(|v| v.name.starts_with("block.")));
        // Signals are the system definition's: the climber's states, the gait's input.
        assert_eq!(find("motor.voltage").unwrap().causality, Causality::Input);
        assert_eq!(
            find("climber.crank_angle").unwrap().causality,
            Causality::Output
        );
        assert!(find("ledger.climber.friction_loss").is_some());
    }

    #[test]
    fn parameters_keep_integers_whole() {
        let mut tree = serde_json::json!({"a": {"n": 3, "x": 1.5}});
        set_parameter(&mut tree, "a.x", 2.5).unwrap();
        set_parameter(&mut tree, "a.n", 4.0).unwrap();
        assert_eq!(tree, serde_json::json!({"a": {"n": 4, "x": 2.5}}));
        assert!(
            set_parameter(&mut tree, "a.n", 4.5)
                .unwrap_err()
                .contains("whole number")
        );
        assert!(set_parameter(&mut tree, "a.x", f64::NAN).is_err());
        assert!(set_parameter(&mut tree, "a.y", 1.0).is_err());
    }

    #[test]
    fn identifiers_are_c_identifiers() {
        assert_eq!(
            identifier_of(Path::new("out/supply_1.fmu")).unwrap(),
            "supply_1"
        );
        for bad in ["1supply.fmu", "sup-ply.fmu", "supply.zip", "supply"] {
            assert!(identifier_of(Path::new(bad)).is_err(), "{bad}");
        }
    }

    #[test]
    fn guid_is_a_hash_in_guid_form() {
        let a = guid("a");
        assert_eq!(a.len(), 38);
        assert_eq!(a, guid("a"));
        assert_ne!(a, guid("b"));
    }
}
