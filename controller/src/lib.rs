//! Walking and reaching controller (paper section IV). Reads a state estimate, writes joint
//! commands; knows nothing of the simulator.
#![warn(missing_docs)]

pub mod settings;

pub use settings::ControllerSettings;
