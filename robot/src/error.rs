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
    /// The URDF text is malformed or describes an invalid robot; `line`/`column` are 1-based.
    #[error("{path}:{line}:{column}: {msg}")]
    Urdf {
        /// File (or `<string>`) the text came from.
        path: String,
        /// 1-based line of the offending element.
        line: u32,
        /// 1-based column of the offending element.
        column: u32,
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
