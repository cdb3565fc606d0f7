//! Errors of the simulator.

/// What can go wrong when building, configuring or stepping a [`crate::SimWorld`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The robot model could not be queried (unknown frame, wrong vector size, ...).
    #[error(transparent)]
    Robot(#[from] robot::Error),
    /// A vector or slice had the wrong size.
    #[error("{what}: expected size {expected}, got {got}")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// A setting is out of its valid range.
    #[error("invalid setting `{name}` = {}: {reason}", robot::number::compact(*.value))]
    InvalidSetting {
        /// Setting name.
        name: &'static str,
        /// Offending value.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// A number given to the simulator was NaN or infinite.
    #[error("{what} is not finite")]
    NotFinite {
        /// Which input.
        what: &'static str,
    },
    /// The model does not have what the simulator needs (e.g. no foot box on an ankle body).
    #[error("model: {0}")]
    Model(String),
    /// A triangle mesh of the vehicle was rejected by the collision library.
    #[error("vehicle shape {index}: {msg}")]
    VehicleShape {
        /// Index of the shape in the slice given to `add_vehicle`.
        index: usize,
        /// What the collision library said.
        msg: String,
    },
    /// The multibody could not be assembled (a joint would close a loop).
    #[error("cannot insert multibody joint `{0}`")]
    Multibody(String),
}
