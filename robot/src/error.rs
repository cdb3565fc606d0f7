//! Errors of the robot crate.

use std::path::PathBuf;

/// What can go wrong when building or querying a robot model.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The URDF file could not be read.
    #[error("{path}: cannot read URDF: {source}")]
    Io {
        /// File that failed.
        path: PathBuf,
        /// Underlying I/O error.
        source: std::io::Error,
    },
    /// The URDF text is malformed or describes an invalid robot. The message names the link or
    /// joint it is about.
    #[error("{}: {msg}", located(path, position))]
    Urdf {
        /// File (or `<string>`) the text came from.
        path: String,
        /// 1-based line and column of the offending element, where it could be found.
        position: Option<(u32, u32)>,
        /// What is wrong.
        msg: String,
    },
    /// A vector or matrix had the wrong size.
    #[error("{what}: expected size {expected}, got {got}")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// No frame of that name exists in the model.
    #[error("unknown frame `{0}`")]
    UnknownFrame(String),
    /// No joint of that name exists in the model.
    #[error("unknown joint `{0}`")]
    UnknownJoint(String),
    /// The standing posture could not be built (leg IK failed, no foot boxes, bad height).
    #[error("standing pose: {0}")]
    Standing(String),
}

/// `path:line:column`, or `path` alone when the position is unknown.
fn located(path: &str, position: &Option<(u32, u32)>) -> String {
    match position {
        Some((line, column)) => format!("{path}:{line}:{column}"),
        None => path.to_string(),
    }
}
