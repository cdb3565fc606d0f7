//! Scenario files: the vehicle body, the inspection targets on it, the robot's task, every
//! planner and controller setting and the simulated sensors' settings, read from TOML and checked
//! (see `scenarios/README.md` for the format, field by field).
//!
//! - [`Scenario::load`] reads and checks a file; every problem comes back in [`ScenarioErrors`]
//!   as `FILE:LINE:COL: message`.
//! - [`Scenario::vehicle_body`] gives the body as robot-crate shapes in the world;
//!   [`Target::scanner_pose`] the SE(3) scanner pose of a target.
//! - [`Scenario::to_toml_string`] writes a scenario back out (round trip).
//! - [`random::generate`] makes random target sets as in the paper's section V.C.1;
//!   [`preview::render_svg`] draws a scenario.

mod body;
mod checks;
mod diagnostics;
mod file;
pub mod files;
pub mod geometry;
mod load;
pub mod mesh;
pub mod planning;
pub mod preview;
pub mod random;
mod types;

pub use checks::{MAX_MESH_TESTS, MAX_PRIMITIVES, WORLD_EXTENT_M};
pub use diagnostics::{Diagnostic, ScenarioErrors};
pub use file::{DEFAULT_DWELL_S, DEFAULT_SCANNER_MASS_KG, DEFAULT_STANDOFF_M, default_tool_offset};
pub use types::{
    Pose3, Primitive, PrimitiveShape, RobotSetup, Scenario, Target, TargetKind, Vehicle,
    VehicleMesh, scanner_pose_from,
};

/// Path of the shipped 14-target sedan scenario (nine seams, five measured at two points),
/// relative to the workspace root.
pub const SEDAN_DTS14_RELATIVE_PATH: &str = "scenarios/vehicles/sedan_dts14.toml";

/// Absolute path of the shipped 14-target sedan scenario (resolved at compile time).
pub fn sedan_dts14_path() -> std::path::PathBuf {
    workspace_root().join(SEDAN_DTS14_RELATIVE_PATH)
}

/// Path of the same sedan with 14 single-point seams (no two reachable from one stance),
/// relative to the workspace root.
pub const SEDAN_SEAMS14_RELATIVE_PATH: &str = "scenarios/vehicles/sedan_seams14.toml";

/// Absolute path of the 14-seam sedan scenario (resolved at compile time).
pub fn sedan_seams14_path() -> std::path::PathBuf {
    workspace_root().join(SEDAN_SEAMS14_RELATIVE_PATH)
}

/// The workspace root (this crate's parent folder), resolved at compile time.
fn workspace_root() -> &'static std::path::Path {
    let crate_dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    crate_dir.parent().unwrap_or(crate_dir)
}
