//! [`Error`]: what the controller refuses (bad input, bad settings, a solver that cannot be set up).
//! A solve that ran but did not converge is not an error: it is an [`crate::mpc::MpcStatus`].

/// Controller errors.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A setting is out of range.
    #[error("invalid controller setting `{field}`: {problem}")]
    Settings {
        /// Offending field.
        field: &'static str,
        /// What is wrong with it.
        problem: String,
    },
    /// A vector or matrix has the wrong size.
    #[error("{what}: expected size {expected}, got {got}")]
    DimensionMismatch {
        /// What was checked.
        what: &'static str,
        /// Expected size.
        expected: usize,
        /// Actual size.
        got: usize,
    },
    /// The robot model lacks something the controller needs, or a robot algorithm failed.
    #[error("robot model: {0}")]
    Robot(#[from] robot::Error),
    /// Clarabel refused the problem data at setup.
    #[error("MPC solver setup: {0}")]
    Setup(#[from] clarabel::solver::SolverError),
    /// Clarabel refused an in-place data update.
    #[error("MPC data update: {0}")]
    Update(String),
    /// A state estimate contains a non-finite number.
    #[error("state estimate has a non-finite entry in {0}")]
    NonFiniteState(&'static str),
}

/// Result alias of the controller crate.
pub type Result<T> = std::result::Result<T, Error>;
