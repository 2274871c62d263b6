//! Errors of the core. Every error names what was wrong, the value and what is allowed.

use thiserror::Error;

/// Everything that can go wrong when building or driving an ensemble.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SmaError {
    /// A wire parameter is outside its allowed range (or two parameters contradict each other).
    #[error("invalid wire parameter `{field}`{at}: {shown} ({allowed})", at = wire_suffix(*.wire), shown = readable(&value.to_string()))]
    InvalidParameter {
        /// The parameter's name, as in [`crate::params::FIELDS`].
        field: &'static str,
        /// The offending value.
        value: f64,
        /// What is allowed, in words.
        allowed: String,
        /// The wire's index inside the bank, when the parameter was given per wire.
        wire: Option<usize>,
    },
    /// A configuration value of the bank, the load or the drive is invalid.
    #[error("invalid `{name}`: {value} ({allowed})")]
    InvalidArgument {
        /// The argument's name.
        name: String,
        /// The offending value, printed.
        value: String,
        /// What is allowed, in words.
        allowed: String,
    },
    /// An unknown parameter name.
    #[error("unknown wire parameter `{0}`; known parameters: {known}", known = crate::params::field_names().join(", "))]
    UnknownParameter(String),
    /// The requested ensemble is too large to allocate.
    #[error("a bank of {requested} {what} is too large ({allowed})")]
    TooLarge {
        /// How many items were requested.
        requested: u128,
        /// What was counted (wires, state values).
        what: &'static str,
        /// The limit.
        allowed: String,
    },
    /// The integration was cancelled (Ctrl-C) before it finished; the bank is unchanged.
    #[error("integration cancelled; the bank's state is unchanged")]
    Cancelled,
    /// Strict mode: at least one system failed.
    #[error("{count} system(s) failed; first: system {system} at t = {time} s: {status}")]
    SystemFailed {
        /// Number of failed systems.
        count: usize,
        /// Index of the first failed system.
        system: usize,
        /// Its time of failure, s.
        time: f64,
        /// Its status, in words.
        status: &'static str,
    },
}

fn wire_suffix(wire: Option<usize>) -> String {
    match wire {
        Some(i) => format!(" of wire {i}"),
        None => String::new(),
    }
}

/// A number as Rust prints it, unless that is a wall of digits (1e-300 prints 300 of them): then
/// in scientific notation.
fn readable(printed: &str) -> String {
    match printed.parse::<f64>() {
        Ok(v) if printed.len() > 24 => format!("{v:e}"),
        _ => printed.to_string(),
    }
}

impl SmaError {
    /// Shorthand for an [`SmaError::InvalidArgument`].
    pub fn arg(
        name: impl Into<String>,
        value: impl std::fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        SmaError::InvalidArgument {
            name: name.into(),
            value: readable(&value.to_string()),
            allowed: allowed.into(),
        }
    }
}

/// Result alias of the core.
pub type Result<T> = std::result::Result<T, SmaError>;
