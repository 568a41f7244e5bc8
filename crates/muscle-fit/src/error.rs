//! The named errors of reading measurements ([`DataError`]) and of fitting ([`FitError`]).

use sim_core::ParamError;

/// Why a measurement table cannot be used. Lines are the CSV's own line numbers (1 = header).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DataError {
    /// The CSV itself is malformed (a row with another number of fields than the header,
    /// text that is not UTF-8).
    #[error("the CSV cannot be read: {message}")]
    Csv {
        /// The CSV reader's message, with the line.
        message: String,
    },
    /// A column names a quantity without its unit (`pressure`, `force`, `length`).
    #[error("column `{column}` does not state its unit: name it one of {accepted}")]
    UnitsNotStated {
        /// The header cell as written.
        column: String,
        /// The accepted names of that quantity.
        accepted: String,
    },
    /// A column names a quantity with a unit that is not accepted (`pressure_atm`).
    #[error("column `{column}` has a unit that is not accepted: name it one of {accepted}")]
    UnknownUnit {
        /// The header cell as written.
        column: String,
        /// The accepted names of that quantity.
        accepted: String,
    },
    /// A required quantity has no column.
    #[error("no {quantity} column: add one named one of {accepted}")]
    MissingColumn {
        /// The quantity (`gauge pressure`, `contraction or length`, `force`).
        quantity: &'static str,
        /// The accepted names.
        accepted: String,
    },
    /// Two columns give the same quantity (`pressure_pa` and `pressure_kpa`).
    #[error("columns `{first}` and `{second}` both give the {quantity}: keep one")]
    DuplicateQuantity {
        /// The quantity.
        quantity: &'static str,
        /// The first column.
        first: String,
        /// The second column.
        second: String,
    },
    /// A cell is not a number.
    #[error("line {line}, column `{column}`: `{text}` is not a number")]
    NotANumber {
        /// CSV line.
        line: u64,
        /// Column as written.
        column: String,
        /// The cell (cut to 40 characters).
        text: String,
    },
    /// A cell is NaN or infinite.
    #[error("line {line}, column `{column}`: {value} is not a finite number")]
    NonFinite {
        /// CSV line.
        line: u64,
        /// Column as written.
        column: String,
        /// The value.
        value: f64,
    },
    /// A value lies outside what the muscle or the quantity allows.
    #[error("line {line}, column `{column}`: {value} is outside the allowed range: {reason}")]
    OutOfRange {
        /// CSV line.
        line: u64,
        /// Column as written.
        column: String,
        /// The value as written (in the column's unit).
        value: f64,
        /// The allowed range and why.
        reason: String,
    },
    /// Fewer data rows than any fit needs.
    #[error("{rows} data row(s): a fit needs at least {needed}")]
    TooFewRows {
        /// Data rows found.
        rows: usize,
        /// Rows needed.
        needed: usize,
    },
}

/// Why a fit failed or was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// The measurements are unusable.
    #[error(transparent)]
    Data(#[from] DataError),
    /// The starting parameters (or a fitted value) are refused by the model's validators.
    #[error("{0}")]
    Param(#[from] ParamError),
    /// `--fit` names a parameter that is not fittable.
    #[error("`{name}` is not a fittable parameter; fittable: {accepted}")]
    UnknownParameter {
        /// The name as given.
        name: String,
        /// The fittable names.
        accepted: String,
    },
    /// No parameter to fit.
    #[error("no parameter to fit: name at least one")]
    NoParameters,
    /// A parameter is named twice.
    #[error("parameter `{name}` is named twice")]
    RepeatedParameter {
        /// The parameter.
        name: &'static str,
    },
    /// A parameter belongs to another force law than the parameter file's.
    #[error(
        "parameter `{parameter}` belongs to the {belongs} force law; the parameter file's is `{kind}`"
    )]
    NotInForceLaw {
        /// The parameter.
        parameter: &'static str,
        /// The law it belongs to.
        belongs: &'static str,
        /// The parameter file's `force_law.kind`.
        kind: &'static str,
    },
    /// A friction parameter without a contraction-rate column.
    #[error(
        "parameter `{parameter}` is braid friction, which needs the contraction rate: add a \
         `contraction_rate_m_per_s` column"
    )]
    NeedsRate {
        /// The parameter.
        parameter: &'static str,
    },
    /// Not more rows than parameters: no residual degree of freedom for the noise estimate.
    #[error("{rows} data rows for {parameters} parameters: a fit needs more rows than parameters")]
    TooFewRows {
        /// Data rows.
        rows: usize,
        /// Fitted parameters.
        parameters: usize,
    },
    /// The model cannot be evaluated at a data point.
    #[error("the model cannot be evaluated: {message}")]
    Model {
        /// The model's error.
        message: String,
    },
    /// Levenberg-Marquardt stopped without converging.
    #[error("the fit did not converge ({reason}) after {evaluations} evaluations")]
    NotConverged {
        /// The solver's termination reason.
        reason: String,
        /// Residual evaluations made.
        evaluations: usize,
    },
    /// The Jacobian at the optimum is rank-deficient: the data do not determine some
    /// combination of the parameters.
    #[error(
        "the data do not determine {} (rank-deficient Jacobian); fit fewer parameters or add \
         data that pin them down",
        groups_text(groups)
    )]
    NotIdentifiable {
        /// Each group of parameters that moves together in a direction the data do not see.
        groups: Vec<Vec<&'static str>>,
    },
}

/// Each group named with what the data miss: a lone parameter the model does not change with,
/// or parameters it depends on only in a combination.
fn groups_text(groups: &[Vec<&'static str>]) -> String {
    groups
        .iter()
        .map(|g| {
            let names: Vec<String> = g.iter().map(|n| format!("`{n}`")).collect();
            if let [name] = names.as_slice() {
                format!("{name}: the fitted model does not change with it over these rows")
            } else {
                format!(
                    "{}: the fitted model depends on them only in a combination",
                    names.join(" and ")
                )
            }
        })
        .collect::<Vec<_>>()
        .join("; nor ")
}
