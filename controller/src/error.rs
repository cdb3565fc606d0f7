//! [`Error`]: what the controller refuses (bad input, bad settings, a solver that cannot be set
//! up) and what the arm could not do (a target out of reach, no collision-free motion or path).
//! A solve that ran but did not converge is not an error: it is an [`crate::mpc::MpcStatus`].

use std::fmt;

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
    #[error(transparent)]
    Unreachable(Unreachable),
    /// Neither the direct move, nor a via pose, nor a planned path reaches the target clear of the
    /// vehicle ([`crate::arm_motion::plan_scan_motion`]).
    #[error("no collision-free arm motion to `{target}`: {reason}")]
    NoMotion {
        /// Target id.
        target: String,
        /// Why each way failed.
        reason: NoMotionReason,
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

/// An arm IK search that found no solution within tolerance and clear of the vehicle from the
/// measured base pose ([`Error::Unreachable`], and the direct move's failure in a
/// [`NoMotionReason`]).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "target `{target}` is unreachable from the measured base pose: best IK error {position_error_m:.4} m, {orientation_error_rad:.4} rad after {attempts} attempts ({blocked} solutions collided)"
)]
pub struct Unreachable {
    /// Target id.
    pub target: String,
    /// Best position error found, m.
    pub position_error_m: f64,
    /// Best orientation error found, rad.
    pub orientation_error_rad: f64,
    /// IK attempts made.
    pub attempts: usize,
    /// Solutions within tolerance rejected because they or their path collided.
    pub blocked: usize,
}

/// Why [`crate::arm_motion::plan_scan_motion`] found no motion, way by way ([`Error::NoMotion`]):
/// the direct move's IK failed, no via pose gave a clear path (every reason implies it; the via
/// stage keeps no detail), and each goal attempt of the planned path failed.
#[derive(Clone, Debug, PartialEq)]
pub struct NoMotionReason {
    /// The direct move ([`crate::arm_motion::MotionKind::Direct`]): no clear IK solution.
    pub direct: Unreachable,
    /// The planned path ([`crate::arm_motion::MotionKind::Planned`]): why each goal attempt
    /// failed, in order.
    pub path_attempts: Vec<PathAttemptFailure>,
}

impl fmt::Display for NoMotionReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}; no via pose gives a clear path either; path planner: ",
            self.direct
        )?;
        for (k, why) in self.path_attempts.iter().enumerate() {
            if k > 0 {
                f.write_str("; ")?;
            }
            write!(f, "{why}")?;
        }
        Ok(())
    }
}

/// Why one goal attempt of a planned arm path failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathAttemptFailure {
    /// No IK goal clear of the vehicle that holds under the base's sway.
    NoClearGoal,
    /// The path's start configuration collides ([`Error::StartBlocked`]).
    StartBlocked,
    /// The path's goal configuration collides ([`Error::GoalBlocked`]).
    GoalBlocked,
    /// The path planner's budget ran out ([`Error::NotFound`]).
    NotFound {
        /// Iterations used.
        iterations: usize,
        /// Nodes in both trees.
        nodes: usize,
    },
}

impl PathAttemptFailure {
    /// The failure that the path planner's error `e` reports; `Err(e)` for an error that is not a
    /// failed search (bad input).
    pub(crate) fn of_path_error(e: Error) -> std::result::Result<Self, Error> {
        match e {
            Error::StartBlocked => Ok(Self::StartBlocked),
            Error::GoalBlocked => Ok(Self::GoalBlocked),
            Error::NotFound { iterations, nodes } => Ok(Self::NotFound { iterations, nodes }),
            e => Err(e),
        }
    }
}

impl fmt::Display for PathAttemptFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NoClearGoal => f.write_str("no clear IK solution"),
            Self::StartBlocked => Error::StartBlocked.fmt(f),
            Self::GoalBlocked => Error::GoalBlocked.fmt(f),
            Self::NotFound { iterations, nodes } => Error::NotFound { iterations, nodes }.fmt(f),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_motion_reads_way_by_way() {
        let e = Error::NoMotion {
            target: "door_gap".into(),
            reason: NoMotionReason {
                direct: Unreachable {
                    target: "door_gap".into(),
                    position_error_m: 0.12345,
                    orientation_error_rad: 0.5,
                    attempts: 8,
                    blocked: 3,
                },
                path_attempts: vec![
                    PathAttemptFailure::NoClearGoal,
                    PathAttemptFailure::of_path_error(Error::NotFound {
                        iterations: 400,
                        nodes: 812,
                    })
                    .unwrap(),
                    PathAttemptFailure::of_path_error(Error::GoalBlocked).unwrap(),
                ],
            },
        };
        assert_eq!(
            e.to_string(),
            "no collision-free arm motion to `door_gap`: target `door_gap` is unreachable from the \
             measured base pose: best IK error 0.1235 m, 0.5000 rad after 8 attempts (3 solutions \
             collided); no via pose gives a clear path either; path planner: no clear IK \
             solution; no collision-free path found within the budget (400 iterations, 812 tree \
             nodes); the goal configuration collides"
        );
        assert!(matches!(
            PathAttemptFailure::of_path_error(Error::NonFiniteState("q")),
            Err(Error::NonFiniteState("q"))
        ));
    }
}
