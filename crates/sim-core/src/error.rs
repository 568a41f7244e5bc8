//! The two shared error kinds: [`ParamError`] when a model is built, [`EvalError`] when it is
//! evaluated.

use std::fmt;

/// One end of an allowed interval, as printed in error messages.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    /// No bound on this side.
    Unbounded,
    /// The value may equal the bound.
    Inclusive(f64),
    /// The value must differ from the bound.
    Exclusive(f64),
}

/// An allowed interval `[min, max]`, `(min, max)` or a half-open mix, for error messages.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower end.
    pub min: Bound,
    /// Upper end.
    pub max: Bound,
}

/// A number as error messages print it: plain decimals between 1e-4 and 1e9 (`689000`,
/// `0.0171`), scientific notation outside (`1e300`, `2.3e-8`), so a limit such as `f64::MAX`
/// prints as `1.7976931348623157e308` rather than as 309 digits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Readable(pub f64);

impl fmt::Display for Readable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let magnitude = v.abs();
        if !v.is_finite() || v == 0.0 || (1e-4..1e9).contains(&magnitude) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.min {
            Bound::Unbounded => write!(f, "(-inf, ")?,
            Bound::Inclusive(v) => write!(f, "[{}, ", Readable(v))?,
            Bound::Exclusive(v) => write!(f, "({}, ", Readable(v))?,
        }
        match self.max {
            Bound::Unbounded => write!(f, "+inf)"),
            Bound::Inclusive(v) => write!(f, "{}]", Readable(v)),
            Bound::Exclusive(v) => write!(f, "{})", Readable(v)),
        }
    }
}

impl Range {
    /// Whether `value` lies inside the interval (NaN never does).
    pub fn contains(&self, value: f64) -> bool {
        let above = match self.min {
            Bound::Unbounded => !value.is_nan(),
            Bound::Inclusive(m) => value >= m,
            Bound::Exclusive(m) => value > m,
        };
        let below = match self.max {
            Bound::Unbounded => !value.is_nan(),
            Bound::Inclusive(m) => value <= m,
            Bound::Exclusive(m) => value < m,
        };
        above && below
    }
}

/// A parameter that a model cannot be built from. Fatal: fix the parameter file.
///
/// Every variant names the parameter exactly as it is spelled in the JSON parameter file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// A number outside its allowed interval (this includes NaN and infinities).
    #[error("parameter `{name}` = {} is outside the allowed range {range}", Readable(*.value))]
    OutOfRange {
        /// Parameter name as in the parameter file.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// The allowed interval.
        range: Range,
    },
    /// Parameters that are each valid but inconsistent together.
    #[error("parameter `{name}` = {} is inconsistent: {reason}", Readable(*.value))]
    Inconsistent {
        /// Parameter name as in the parameter file.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What it must satisfy, with the other numbers involved.
        reason: String,
    },
    /// A parameter file or string that does not parse (unknown field, missing field, bad type).
    #[error("cannot read parameters: {message}")]
    Parse {
        /// The parser's message; serde names the offending field.
        message: String,
    },
}

/// A model evaluated outside the domain where it is defined, or producing a non-finite number.
///
/// An integrator treats [`EvalError::OutOfDomain`] as recoverable (reject the step, shrink it),
/// following the SUNDIALS convention for right-hand-side functions.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EvalError {
    /// An input or state outside the model's domain of validity.
    #[error(
        "{subsystem}: `{quantity}` = {} is outside the valid range {range}",
        Readable(*.value)
    )]
    OutOfDomain {
        /// The model that refused (its `Subsystem::name` or function name).
        subsystem: &'static str,
        /// The quantity, with its unit suffix.
        quantity: &'static str,
        /// The offending value.
        value: f64,
        /// Where it is defined.
        range: Range,
    },
    /// A search (root find) that found no answer in its bracket.
    #[error(
        "{subsystem}: no solution for `{quantity}` in [{}, {}]: {reason}",
        Readable(*.lower),
        Readable(*.upper)
    )]
    NoSolution {
        /// The model that was solved.
        subsystem: &'static str,
        /// The quantity sought, with its unit suffix.
        quantity: &'static str,
        /// Lower end of the bracket searched.
        lower: f64,
        /// Upper end of the bracket searched.
        upper: f64,
        /// Why no solution exists there.
        reason: String,
    },
}
