//! [`CliError`]: every failure of the famsim command line, with its exit status, and the
//! formatting that keeps every message readable (numbers, long values).
//!
//! Exit status (README, "Exit codes and input limits"): 0 success; 2 bad input
//! ([`CliError::Input`], [`CliError::Param`]: a missing or malformed file, an unknown field, a
//! value out of range, a refused `--out`); 3 valid input the model cannot run
//! ([`CliError::Run`]: the integrator or a model evaluation gave up, the message says when and
//! where); 1 an output that cannot be written ([`CliError::Io`]). Nothing is written unless
//! the whole command succeeds.

use std::path::{Path, PathBuf};

use sim_core::{Bound, ParamError, Range};

/// Longest message printed \[characters\]; the rest is cut (a state vector, a huge key).
const MAX_MESSAGE_CHARS: usize = 2000;
/// Longest `quoted` value or key printed in full \[characters\].
const MAX_QUOTED_CHARS: usize = 80;
/// Longest file path printed in full \[characters\].
const MAX_PATH_CHARS: usize = 300;
/// Longest run of number characters printed as written; longer ones print as `{:e}`.
const MAX_NUMBER_CHARS: usize = 24;

/// Why a famsim command failed.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad input: the file that holds the value, the field and what is wrong.
    #[error("{}: {}", shown(file), tidy(&with_field(field.as_deref(), message)))]
    Input {
        /// The file at fault (the included file that holds the value, when known).
        file: PathBuf,
        /// The field's full path in the scenario (`supply.fluid.density_kg_per_m3`), if known.
        field: Option<String>,
        /// What is wrong and what is allowed.
        message: String,
        /// The library's error behind it, when a parameter was refused (its value and range).
        param: Option<Box<ParamError>>,
    },
    /// A library refused a parameter of `file`; the caller locates it in its tree
    /// (`CliError::locate_param`, internal), so this prints only if it could not.
    #[error("{}: {}", shown(file), tidy(&param_message(&format!("parameter `{}`", param_name(error)), error)))]
    Param {
        /// The file that was being read.
        file: PathBuf,
        /// The library's error.
        error: ParamError,
    },
    /// Valid input the model cannot run (the solver or a model evaluation failed).
    #[error("{}: the model cannot run this input: {}", shown(file), tidy(message))]
    Run {
        /// The scenario or parameter file that was being run.
        file: PathBuf,
        /// What failed (the library's message: when and in which block).
        message: String,
        /// When the integrator stopped \[s\], for an integration failure.
        time_s: Option<f64>,
        /// The state at fault, named (`block.signal`), where one is.
        state: Option<String>,
    },
    /// An output could not be written.
    #[error("{}: {}", shown(path), tidy(&source.to_string()))]
    Io {
        /// The output path as the user gave it.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}

impl CliError {
    /// Exit status: 2 bad input, 3 a model that cannot run valid input, 1 an I/O failure.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Input { .. } | CliError::Param { .. } => 2,
            CliError::Run { .. } => 3,
            CliError::Io { .. } => 1,
        }
    }

    /// The file at fault (for an I/O failure, the output path).
    pub fn file(&self) -> &Path {
        match self {
            CliError::Input { file, .. }
            | CliError::Param { file, .. }
            | CliError::Run { file, .. } => file,
            CliError::Io { path, .. } => path,
        }
    }

    /// The field at fault: its full path, or the library's parameter name when the value
    /// could not be located; `None` for errors not about one field.
    pub fn field_path(&self) -> Option<String> {
        match self {
            CliError::Input { field: Some(f), .. } => Some(f.clone()),
            CliError::Input { param: Some(p), .. } => Some(param_name(p).to_owned()),
            CliError::Param { error, .. } => Some(param_name(error).to_owned()),
            _ => None,
        }
    }

    /// The value a library refused and what is allowed (the range, or the rule it broke), for
    /// a refused parameter.
    pub fn refused_value(&self) -> Option<(f64, String)> {
        let param = match self {
            CliError::Input { param: Some(p), .. } => p.as_ref(),
            CliError::Param { error, .. } => error,
            _ => return None,
        };
        match param {
            ParamError::OutOfRange { value, range, .. } => Some((*value, range_text(range))),
            ParamError::Inconsistent { value, reason, .. } => Some((*value, reason.clone())),
            ParamError::Parse { .. } => None,
        }
    }

    /// A [`CliError::Input`] about `file`, the field named in `message` (if any).
    pub(crate) fn input(file: &Path, message: impl Into<String>) -> CliError {
        CliError::Input {
            file: file.to_path_buf(),
            field: None,
            message: message.into(),
            param: None,
        }
    }

    /// A [`CliError::Input`] about `field` (its full path) of `file`.
    pub(crate) fn field(file: &Path, field: &str, message: impl Into<String>) -> CliError {
        CliError::Input {
            file: file.to_path_buf(),
            field: Some(field.to_owned()),
            message: message.into(),
            param: None,
        }
    }

    /// A [`CliError::Run`] about `file`.
    pub(crate) fn run(file: &Path, message: impl std::fmt::Display) -> CliError {
        CliError::Run {
            file: file.to_path_buf(),
            message: message.to_string(),
            time_s: None,
            state: None,
        }
    }

    /// A [`CliError::Run`] about `file` for a model's failure, with the time and the state
    /// at fault of an integration failure.
    pub(crate) fn model(file: &Path, e: &coupled_sim::SimError) -> CliError {
        let (time_s, state) = match e {
            coupled_sim::SimError::Integration { error, at } => (error.t_s(), at.clone()),
            _ => (None, None),
        };
        CliError::Run {
            file: file.to_path_buf(),
            message: e.to_string(),
            time_s,
            state,
        }
    }

    /// When the integrator stopped \[s\] and the state at fault, for a run that failed.
    pub fn failed_at(&self) -> (Option<f64>, Option<&str>) {
        match self {
            CliError::Run { time_s, state, .. } => (*time_s, state.as_deref()),
            _ => (None, None),
        }
    }

    /// A [`CliError::Io`] for `path`.
    pub(crate) fn io(path: &Path) -> impl FnOnce(std::io::Error) -> CliError + '_ {
        move |source| CliError::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// Turns a [`CliError::Param`] into a [`CliError::Input`] naming the field's full path and
    /// the file holding it, from `locate(name, value)`: the paths whose leaf is `name` with
    /// the number `value`, and that file. Other errors pass unchanged.
    pub(crate) fn locate_param(
        self,
        locate: impl Fn(&str, f64) -> Vec<(String, PathBuf)>,
    ) -> CliError {
        let CliError::Param { file, error } = self else {
            return self;
        };
        let name = param_name(&error);
        let value = match &error {
            ParamError::OutOfRange { value, .. } | ParamError::Inconsistent { value, .. } => *value,
            ParamError::Parse { .. } => f64::NAN,
        };
        let found = locate(name, value);
        match found.as_slice() {
            [(path, holder), rest @ ..] => {
                let others: Vec<String> = rest.iter().map(|(p, _)| format!("`{p}`")).collect();
                let also = if others.is_empty() {
                    String::new()
                } else {
                    format!(" (the same value is also at {})", others.join(", "))
                };
                let message = param_message("", &error);
                CliError::Input {
                    file: holder.clone(),
                    field: Some(path.clone()),
                    message: format!("{}{also}", message.trim_start()),
                    param: Some(Box::new(error)),
                }
            }
            [] => CliError::Input {
                file,
                field: None,
                message: param_message(&format!("parameter `{name}`"), &error),
                param: Some(Box::new(error)),
            },
        }
    }
}

/// A path as printed at the start of a message: a control character in it (a line end, an
/// escape) written as its escape, so the message stays one line; cut if absurdly long.
fn shown(path: &Path) -> String {
    let mut text = String::new();
    for c in path.display().to_string().chars() {
        if c.is_control() {
            text.extend(c.escape_debug());
        } else {
            text.push(c);
        }
    }
    clip(&text, MAX_PATH_CHARS)
}

/// The parameter a [`ParamError`] names (empty for a parse error).
fn param_name(error: &ParamError) -> &'static str {
    match error {
        ParamError::OutOfRange { name, .. } | ParamError::Inconsistent { name, .. } => name,
        ParamError::Parse { .. } => "",
    }
}

/// `{subject} = {value} is outside the allowed range {range}` with readable numbers.
fn param_message(subject: &str, error: &ParamError) -> String {
    match error {
        ParamError::OutOfRange { value, range, .. } => format!(
            "{subject} = {} is outside the allowed range {}",
            num(*value),
            range_text(range)
        ),
        ParamError::Inconsistent { value, reason, .. } => {
            format!("{subject} = {} is inconsistent: {reason}", num(*value))
        }
        ParamError::Parse { message } => format!("cannot read parameters: {message}"),
    }
}

fn with_field(field: Option<&str>, message: &str) -> String {
    match field {
        Some(field) => format!("field `{field}`{message}", message = field_sep(message)),
        None => message.to_owned(),
    }
}

/// `= 3` follows a field name directly; any other message after a colon.
fn field_sep(message: &str) -> String {
    if message.starts_with('=') {
        format!(" {message}")
    } else {
        format!(": {message}")
    }
}

/// A number as people read it: plain between 1e-4 and 1e6 (`0.002`, `689000`), otherwise in
/// `{:e}` form (`1e300`, `2.5e-7`), never 309 digits.
pub(crate) fn num(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() || (1e-4..1e6).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// An interval `[a, b)` with readable ends.
pub(crate) fn range_text(range: &Range) -> String {
    let low = match range.min {
        Bound::Unbounded => "(-inf".to_owned(),
        Bound::Inclusive(v) => format!("[{}", num(v)),
        Bound::Exclusive(v) => format!("({}", num(v)),
    };
    let high = match range.max {
        Bound::Unbounded => "+inf)".to_owned(),
        Bound::Inclusive(v) => format!("{}]", num(v)),
        Bound::Exclusive(v) => format!("{})", num(v)),
    };
    format!("{low}, {high}")
}

/// A message made readable: long runs of digits (a `{}`-printed 1e300) in `{:e}` form, long
/// `quoted` values and keys cut, the whole cut at [`MAX_MESSAGE_CHARS`]; one line.
pub(crate) fn tidy(message: &str) -> String {
    let message = message.replace(['\n', '\r'], "; ");
    let numbers = shorten_numbers(&message);
    let quoted = shorten_quoted(&numbers);
    clip(&quoted, MAX_MESSAGE_CHARS)
}

/// `text` cut to `max` characters, saying how many were left off.
pub(crate) fn clip(text: &str, max: usize) -> String {
    let n = text.chars().count();
    if n <= max {
        return text.to_owned();
    }
    let kept: String = text.chars().take(max).collect();
    format!("{kept}... ({} more characters)", n - max)
}

fn shorten_numbers(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut token = String::new();
    let flush = |token: &mut String, out: &mut String| {
        match token.parse::<f64>() {
            Ok(x) if token.len() > MAX_NUMBER_CHARS => out.push_str(&format!("{x:e}")),
            _ => out.push_str(token),
        }
        token.clear();
    };
    for c in text.chars() {
        let continues = !token.is_empty() && (c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E'));
        if c.is_ascii_digit() || continues {
            token.push(c);
        } else {
            flush(&mut token, &mut out);
            out.push(c);
        }
    }
    flush(&mut token, &mut out);
    out
}

fn shorten_quoted(text: &str) -> String {
    let parts: Vec<&str> = text.split('`').collect();
    let mut out = String::with_capacity(text.len());
    for (i, part) in parts.iter().enumerate() {
        if i > 0 {
            out.push('`');
        }
        // Odd parts lie between backticks (when the backtick is closed).
        if i % 2 == 1 && i + 1 < parts.len() {
            out.push_str(&clip(part, MAX_QUOTED_CHARS));
        } else {
            out.push_str(part);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_integration_keeps_its_time_and_state() {
        let failure = coupled_sim::SimError::Integration {
            error: Box::new(hybrid_ode::IntegrationError::StepSizeTooSmall {
                t_s: 1.25,
                h_s: 1e-15,
                state: vec![0.0; 3],
            }),
            at: Some("motor.armature_current".to_owned()),
        };
        let e = CliError::model(Path::new("s.toml"), &failure);
        assert_eq!(e.exit_code(), 3);
        assert_eq!(e.failed_at(), (Some(1.25), Some("motor.armature_current")));
        let other = CliError::model(
            Path::new("s.toml"),
            &coupled_sim::SimError::Param(ParamError::Parse {
                message: "x".to_owned(),
            }),
        );
        assert_eq!(other.failed_at(), (None, None));
        assert_eq!(
            CliError::run(Path::new("s.toml"), "m").failed_at(),
            (None, None)
        );
    }

    #[test]
    fn a_path_with_a_line_end_or_an_escape_stays_on_one_line() {
        let file = Path::new("/tmp/n\nexistent/\u{1b}[2Jfile.json");
        let io = CliError::Io {
            path: file.to_path_buf(),
            source: std::io::Error::from(std::io::ErrorKind::NotFound),
        };
        for e in [io, CliError::input(file, "cannot read the file")] {
            let text = e.to_string();
            assert_eq!(text.lines().count(), 1, "{text}");
            assert!(
                text.starts_with("/tmp/n\\nexistent/\\u{1b}[2Jfile.json: "),
                "{text}"
            );
        }
    }

    #[test]
    fn numbers_print_readably_and_long_things_are_cut() {
        assert_eq!(num(689000.0), "689000");
        assert_eq!(num(0.002), "0.002");
        assert_eq!(num(f64::MAX), "1.7976931348623157e308");
        assert_eq!(num(1e-300), "1e-300");
        let range = Range {
            min: Bound::Exclusive(0.0),
            max: Bound::Inclusive(f64::MAX),
        };
        assert_eq!(range_text(&range), "(0, 1.7976931348623157e308]");
        // A {}-printed 1e300 (301 characters) becomes 1e300.
        let long = format!("t = {} s", 1e300);
        assert_eq!(tidy(&long), "t = 1e300 s");
        // Ordinary numbers and digests are untouched.
        assert_eq!(
            tidy("point 12 of 3.5e-8, af63dc4c8601ec8c"),
            "point 12 of 3.5e-8, af63dc4c8601ec8c"
        );
        let key = "k".repeat(20_000_000);
        let message = tidy(&format!("unknown field `{key}`, expected `a`"));
        assert!(message.len() < 300, "{}", message.len());
        assert!(message.contains("(19999920 more characters)"), "{message}");
        assert!(message.ends_with("expected `a`"), "{message}");
        assert!(tidy(&"x".repeat(5000)).len() < MAX_MESSAGE_CHARS + 40);
    }
}
