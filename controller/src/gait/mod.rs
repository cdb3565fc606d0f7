//! The gait: which foot is on the ground when (paper section IV, Kuavo's `walk` and `stance` gaits).

pub mod phase;
pub mod schedule;

pub use phase::{GaitTiming, SwingPhase};
pub use schedule::GaitSchedule;
