//! The inspection testbed: the trial rig that wires the planner, the controller and the simulator
//! together (the inspection trial, walking trials, the sensor models between the simulator and
//! the controller), and the batches of trials built on it (ablation, study, sweep) with their
//! reports and sharded result logs. Scenario files are the `scenario` crate's; the `inspect`
//! binary is a thin command line over this crate.
#![warn(missing_docs)]

pub mod ablation;
pub mod calibration;
pub mod fall;
pub mod inspection;
pub mod observer;
#[cfg(feature = "rerun")]
pub mod recording;
pub mod results_log;
pub mod sensing;
pub mod shard;
pub mod study;
pub mod sweep;
pub mod trial;
