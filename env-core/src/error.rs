//! The one error type of the core. The bindings map each variant once to a Python exception.

use thiserror::Error;

/// Everything that can go wrong in `env-core`. No public function panics on user input;
/// each failure comes back as one of these, with a message that says what to fix.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A parameter value breaks a rule: names the field (dotted path), the value and the rule.
    #[error("invalid parameter `{field}` = {value}: {rule}")]
    InvalidParameter { field: String, value: String, rule: String },
    /// The parameter file is not valid JSON or does not fit the parameter tree
    /// (unknown field, wrong type); `path` is where in the file.
    #[error("parameter file error at `{path}`: {message}")]
    ParameterFormat { path: String, message: String },
    /// A buffer or array has the wrong length.
    #[error("wrong shape for `{name}`: expected {expected}, got {got}")]
    Shape {
        name: String,
        expected: String,
        got: String,
    },
    /// An action is NaN or infinite.
    #[error("action for environment {env} (pump {pump}) is {value}; actions must be finite numbers in [-1, 1]")]
    NonFiniteAction { env: usize, pump: usize, value: f64 },
    /// A call option is out of its range (thread count, reset mask, state vector...).
    #[error("invalid option `{name}`: {message}")]
    InvalidOption { name: String, message: String },
    /// The state could not be restored from a snapshot.
    #[error("invalid snapshot: {0}")]
    Snapshot(String),
}

pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    pub(crate) fn param(field: impl Into<String>, value: impl ToString, rule: impl Into<String>) -> Self {
        Error::InvalidParameter {
            field: field.into(),
            value: value.to_string(),
            rule: rule.into(),
        }
    }
}
