//! URDF reader: urdf-rs parses the text, [`build`] makes the [`Model`] of it (merging fixed-joint
//! links into their parents) and [`locate`] finds where in the text an error is.
//!
//! Supported: `revolute` and `continuous` joints (actuated), `fixed` joints (merged, kept as frames),
//! `box`, `sphere`, `cylinder` and `capsule` collision primitives. Everything else is reported as an
//! error naming the link or joint rather than silently dropped.

mod build;
mod locate;
#[cfg(test)]
mod tests;

use crate::error::Error;
use crate::model::Model;

/// The URDF element an error is about.
#[derive(Clone, Debug, PartialEq)]
enum Element {
    /// The file as a whole.
    Robot,
    /// The `<link>` of this name.
    Link(String),
    /// The `<joint>` of this name.
    Joint(String),
}

impl std::fmt::Display for Element {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Element::Robot => write!(f, "<robot>"),
            Element::Link(name) if name.is_empty() => write!(f, "<link>"),
            Element::Joint(name) if name.is_empty() => write!(f, "<joint>"),
            Element::Link(name) => write!(f, "link `{name}`"),
            Element::Joint(name) => write!(f, "joint `{name}`"),
        }
    }
}

/// What is wrong with which element.
#[derive(Debug)]
struct Problem {
    element: Element,
    msg: String,
}

/// The model described by URDF `text`; `origin` names the text in error messages.
pub(crate) fn parse(text: &str, origin: &str) -> Result<Model, Error> {
    let robot =
        urdf_rs::read_from_string(text).map_err(|e| locate::parse_failure(text, origin, &e))?;
    build::model(&robot).map_err(|p| locate::problem(text, origin, p))
}
