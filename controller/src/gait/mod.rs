//! The gait: which foot is on the ground when (paper section IV, Kuavo's `walk` and `stance` gaits).

pub(crate) mod phase;
pub(crate) mod schedule;

pub(crate) use phase::{GaitTiming, SwingPhase};
pub(crate) use schedule::GaitSchedule;
