//! Standing-position planning (paper section III).
#![warn(missing_docs)]

pub mod settings;

pub use settings::{PlannerSettings, TravelDistance};
