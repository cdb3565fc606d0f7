//! The inspection testbed's root library: scenario files, the trial runner that wires the planner,
//! the controller and the simulator together, and reports.
#![warn(missing_docs)]

pub mod ablation;
pub mod calibration;
pub mod fall;
pub mod inspection;
pub mod observer;
pub mod planning;
#[cfg(feature = "rerun")]
pub mod recording;
pub mod results_log;
pub mod scenario;
pub mod sensing;
pub mod shard;
pub mod study;
pub mod sweep;
pub mod trial;
