//! [`Error`]: what the controller refuses (bad input, bad settings, a solver that cannot be set
//! up) and what the arm could not do (a target out of reach, no collision-free motion or path).
//! A solve that ran but did not converge is not an error: it is an [`crate::mpc::MpcStatus`].

/// Errors of the controller crate: the walking controller, arm reaching
/// ([`crate::arm`], [`crate::arm_motion`]) and arm path planning ([`crate::arm_path`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A setting is out of range.
    #[error("invalid controller setting `{field}`: {problem}")]
    Settings {
        /// Offending field.
        field: &'static str,
        /// What is wrong with it, with the offending value.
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
    /// No arm IK solution within tolerance (and clear of the vehicle) from this base pose.
    #[error(
        "target `{target}` is unreachable from the measured base pose: best IK error {position_error_m:.4} m, {orientation_error_rad:.4} rad after {attempts} attempts ({blocked} solutions collided)"
    )]
    Unreachable {
        /// Target id.
        target: String,
        /// Best position error found, m.
        position_error_m: f64,
        /// Best orientation error found, rad.
        orientation_error_rad: f64,
        /// IK attempts made.
        attempts: usize,
        /// Solutions within tolerance rejected because they or their path collided.
        blocked: usize,
    },
    /// Neither the direct move, nor a via pose, nor a planned path reaches the target clear of the
    /// vehicle ([`crate::arm_motion::plan_scan_motion`]).
    #[error("no collision-free arm motion to `{target}`: {reason}")]
    NoMotion {
        /// Target id.
        target: String,
        /// Why each way failed.
        reason: String,
    },
    /// The start or goal of an arm path is outside the joint limits
    /// ([`crate::arm_path::plan_path`]).
    #[error(
        "{what} joint {joint} at {value_rad:.4} rad is outside its limits [{lower_rad:.4}, {upper_rad:.4}]"
    )]
    OutOfLimits {
        /// `start` or `goal`.
        what: &'static str,
        /// Joint index (chain order).
        joint: usize,
        /// Its angle, rad.
        value_rad: f64,
        /// Lower limit, rad.
        lower_rad: f64,
        /// Upper limit, rad.
        upper_rad: f64,
    },
    /// The start configuration of an arm path itself collides.
    #[error("the start configuration collides")]
    StartBlocked,
    /// The goal configuration of an arm path itself collides.
    #[error("the goal configuration collides")]
    GoalBlocked,
    /// The arm path planner's budget ran out before its trees met.
    #[error(
        "no collision-free path found within the budget ({iterations} iterations, {nodes} tree nodes)"
    )]
    NotFound {
        /// Iterations used.
        iterations: usize,
        /// Nodes in both trees.
        nodes: usize,
    },
}

/// Result alias of the controller crate.
pub type Result<T> = std::result::Result<T, Error>;
