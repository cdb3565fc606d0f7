//! Walking and reaching controller (paper section IV). Reads a state estimate, writes joint
//! commands; knows nothing of the simulator.
//!
//! Layers (DESIGN.md section 5, notes/mpc.md layer M1):
//! - `velocity_planner`: eq. (vel-planner), the goal to a velocity command at the MPC rate;
//! - `gait`: Kuavo's walk timing and the stance gait, the contact plan over the horizon;
//! - `foothold` and `swing`: Raibert / capture-point footholds and cubic swing trajectories;
//! - [`mpc`]: the convex centroidal MPC on Clarabel (50 Hz, 10 x 0.1 s);
//! - [`single_step`]: the single-step planner near a stance goal (footholds onto the exact pose);
//! - `wbc`: the 1 kHz low level (stance torques `-J^T W` + RNEA feed-forward + joint PD);
//! - [`estimation`]: the state estimate from encoders, IMU and tracker (the sensors' filters);
//! - [`saturation`]: the drives' limits on the final commands, and saturation counts;
//! - [`navigation`]: the route follower that tracks the planner's timed legs (omnidirectional);
//! - [`walking`]: [`WalkingController`], which runs them all from a [`StateEstimate`];
//! - [`arm`]: arm reaching at a stance (IK from the measured base, min-jerk move, hold, return);
//! - [`arm_path`]: RRT-Connect joint-space paths around the vehicle when the direct move collides;
//! - [`arm_motion`]: the scan motion (direct, through a via pose, or along a planned path).
#![warn(missing_docs)]

pub mod arm;
pub mod arm_motion;
pub mod arm_path;
pub mod error;
pub mod estimation;
pub(crate) mod foothold;
pub(crate) mod gait;
pub(crate) mod leg_ik;
pub mod mpc;
pub mod navigation;
pub mod saturation;
pub mod settings;
pub mod single_step;
pub(crate) mod swing;
pub mod types;
pub(crate) mod velocity_planner;
pub(crate) mod velocity_trim;
pub mod walking;
pub(crate) mod wbc;

pub use arm::{ArmCommander, ArmPhase, ArmReach, ArmReachSettings, ArmTrajectory, ScanTarget};
pub use error::{Error, Result};
pub use robot::planar::Pose2;
pub use settings::ControllerSettings;
pub use types::{Foot, StateEstimate, VelocityCommand};
pub use walking::{WalkingController, WalkingStats};
