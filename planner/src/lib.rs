//! Standing-position planning (paper section III): for each inspection target, the feasible base
//! region from IK sampling (eq. (ik)); the arrangement of the regions (overlaps); the largest
//! inscribed tolerance circle of each piece (candidate stances `S`); travel costs around the
//! vehicle; stance selection and ordering by a MIP (CBC through good_lp), a heuristic, or the
//! naive baseline; and the resulting [`Plan`] with its [`StanceSequence`].
#![warn(missing_docs)]

// Links the Cbc libraries built from source, so good_lp's `coin_cbc` needs no system library.
extern crate cbc_src;

pub mod budget;
mod circle_stage;
pub mod collision;
pub mod error;
pub mod fidelity;
pub mod ik_sampling;
pub mod overlap;
pub mod plan;
pub mod reachability;
pub mod region;
pub mod route;
mod select_stage;
pub mod selection;
pub mod settings;
pub mod stats;
pub mod svg;
pub mod synthetic;
pub mod target;
pub mod tolerance_circle;
pub mod travel;

pub use error::Error;
pub use fidelity::region_iou;
pub use plan::{Method, Plan, Stance, StanceSequence, plan, plan_with_model};
pub use reachability::{PlanOptions, plan_with_options};
pub use robot::planar::Pose2;
pub use route::trajectory::WalkingLimits;
pub use route::{Route, RouteLeg, RouteStance};
pub use settings::{CostModel, PlannerSettings, RouteSettings, TravelDistance};
pub use stats::PlannerStats;
pub use target::{PlanTarget, PlanningProblem};
