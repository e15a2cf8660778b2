//! Errors of the baselines.

/// What can go wrong designing or running a baseline.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A matrix or buffer of the wrong size.
    #[error("{name}: expected {expected}, got {got}")]
    Shape {
        name: String,
        expected: String,
        got: String,
    },
    /// A Riccati, Lyapunov or discretisation solve failed.
    #[error("solver: {0}")]
    Solver(String),
    /// An option out of range.
    #[error("{name}: {message}")]
    InvalidOption { name: String, message: String },
    /// The physics core refused the parameters or the target.
    #[error(transparent)]
    Core(#[from] env_core::Error),
}

pub type Result<T> = std::result::Result<T, Error>;
