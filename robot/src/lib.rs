//! The robot model shared by the planner, the controller and the simulator.
//!
//! Pinocchio's split is kept: a [`Model`] is the constant description of the kinematic tree (built
//! once from a URDF), a [`Data`] holds every buffer one evaluation needs, and the algorithms are free
//! functions over `(model, data, q, v, a)` that fill a field of `data`.
//!
//! Conventions (the same everywhere in the workspace):
//! - The root body is a floating base. A configuration `q` has `nq = 7 + n_joints` entries:
//!   base position in the world (3), base orientation as a unit quaternion `x, y, z, w` (4), then one
//!   angle per actuated joint in the model's joint order.
//! - A velocity `v` has `nv = 6 + n_joints` entries: the base's linear velocity and angular velocity,
//!   both expressed in the base frame (Pinocchio's `LOCAL` free-flyer convention), then the joint rates.
//! - Spatial vectors are linear-first: motion `[v; omega]`, force `[f; n]`, momentum `[p; h]`.
//! - SI units throughout; the world frame has z up and gravity `(0, 0, -9.81)` m/s^2.
#![warn(missing_docs)]

pub extern crate nalgebra as na;

pub mod actuators;
pub mod arm_poses;
pub mod centroidal;
pub mod com;
pub mod command;
pub mod configuration;
pub mod crba;
pub mod data;
pub mod error;
pub mod ik;
pub mod ik_analytic;
pub mod jacobian;
pub mod kinematics;
pub mod math;
pub mod model;
pub mod number;
pub mod planar;
pub mod rnea;
pub mod spatial;
pub mod standing;
pub mod timing;
mod urdf;

pub use centroidal::{centroidal_momentum, centroidal_momentum_matrix};
pub use com::{center_of_mass, com_jacobian};
pub use command::JointCommand;
pub use configuration::{difference, integrate, neutral, random_configuration};
pub use crba::crba;
pub use data::Data;
pub use error::Error;
pub use ik::{
    IkChain, IkResult, IkSettings, IkTarget, LimitRetryResult, ON_LIMIT_TOLERANCE_RAD,
    OrientationTarget, sway_offsets,
};
pub use ik_analytic::{AnalyticArm, Branch, PreparedTip};
pub use jacobian::{ReferenceFrame, frame_jacobian};
pub use kinematics::forward_kinematics;
pub use model::{Body, Collision, Frame, Geometry, Inertia, Joint, Model, PlacedShape};
pub use rnea::{generalized_gravity, nonlinear_effects, rnea};

/// Path of the Kuavo 4Pro URDF shipped with the workspace, relative to the workspace root.
pub const KUAVO_URDF_RELATIVE_PATH: &str = "scenarios/robots/kuavo_4pro.urdf";

/// Absolute path of the shipped Kuavo 4Pro URDF, resolved at compile time from this crate's location.
pub fn kuavo_urdf_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(KUAVO_URDF_RELATIVE_PATH)
}

/// Loads the shipped Kuavo 4Pro model.
pub fn kuavo_4pro() -> Result<Model, Error> {
    Model::from_urdf_file(kuavo_urdf_path())
}
