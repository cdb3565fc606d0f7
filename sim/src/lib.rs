//! Rapier simulation of the Kuavo 4Pro: the physics half of the testbed.
//!
//! The robot is built from `robot::Model` (the one source of truth for masses, frames and limits)
//! as a Rapier multibody in reduced coordinates with a dynamic floating base; the ground is a
//! plane with Coulomb friction; the vehicle body is a set of fixed colliders; the scanner is a
//! payload on the hand. Each step applies one `robot::JointCommand` per joint (feed-forward torque
//! pairs plus Rapier's implicit ForceBased PD motor, the sum within the torque limit) and then
//! measures a [`SimState`]. Stepping is deterministic: the same inputs give bit-identical states.
//!
//! Math at the API is nalgebra (`robot::math`); Rapier's glam types stay inside (`convert`).
#![warn(missing_docs)]

pub extern crate rapier3d_f64 as rapier;

pub mod convert;
pub mod error;
pub mod ground;
mod handles;
mod robot_builder;
pub mod sensors;
pub mod settings;
pub mod stand;
pub mod standing;
pub mod world;

pub use error::Error;
pub use sensors::{Foot, FootContact, SimState, VehicleContact};
pub use settings::SimSettings;
pub use standing::{
    NOMINAL_BASE_HEIGHT_M, StaticStance, standing_configuration, static_standing_torques,
};
pub use world::{PAYLOAD_RADIUS_M, SimWorld};
