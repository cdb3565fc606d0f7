//! [`Error`]: everything that stops the planner from producing a plan.

/// Planner errors: bad input, or a problem without a solution.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A robot-model operation failed (missing frame, bad dimensions).
    #[error("robot model: {0}")]
    Robot(#[from] robot::Error),
    /// A setting is out of range.
    #[error("planner setting `{field}`: {problem}")]
    Setting {
        /// Field name in [`crate::PlannerSettings`].
        field: &'static str,
        /// What is wrong with it.
        problem: String,
    },
    /// The problem has no target.
    #[error("the planning problem has no target")]
    NoTargets,
    /// A target pose is not finite.
    #[error("target `{target}`: pose is not finite")]
    BadTarget {
        /// Target id.
        target: String,
    },
    /// No base position reaches a target (IK + collision found nothing).
    #[error("target `{target}`: no feasible standing position found")]
    NoFeasibleStance {
        /// Target id.
        target: String,
    },
    /// Targets no base position reaches, each with its diagnosis
    /// ([`crate::reachability`]).
    #[error("{}", unreachable_list(.0))]
    Unreachable(Vec<crate::reachability::Unreachable>),
    /// A vehicle shape cannot be used for collision checking.
    #[error("vehicle shape {index}: {problem}")]
    BadVehicleShape {
        /// Index in `PlanningProblem::vehicle`.
        index: usize,
        /// What is wrong with it.
        problem: String,
    },
    /// The problem is larger than the planner's resource caps ([`crate::budget`]).
    #[error("{field}: {problem}")]
    TooLarge {
        /// What is too large: `targets` or a [`crate::PlannerSettings`] field.
        field: &'static str,
        /// The estimate, the limit and how to fix it.
        problem: String,
    },
    /// The MIP solver failed to produce a solution.
    #[error("MIP solver: {0}")]
    Solver(String),
    /// The selection instance is malformed (sizes, an uncoverable target).
    #[error("selection instance: {0}")]
    Instance(String),
}

fn unreachable_list(targets: &[crate::reachability::Unreachable]) -> String {
    let mut out = format!(
        "no stance reaches {} target{}:",
        targets.len(),
        if targets.len() == 1 { "" } else { "s" }
    );
    for t in targets {
        out += &format!("\n  {t}");
    }
    out
}
