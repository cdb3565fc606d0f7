//! The planning input: inspection targets, the vehicle, the start and end poses
//! ([`PlanningProblem`]).

use crate::error::Error;
use crate::route::trajectory::WalkingLimits;
use crate::settings::PlannerSettings;
use robot::PlacedShape;
use robot::math::{Isometry3, Unit, Vector3};
use robot::planar::Pose2;
use robot::timing::ArmMoveSettings;

/// One inspection target: where the scanner must be, and how.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanTarget {
    /// Target id (unique in the problem).
    pub id: String,
    /// Pose of the scanner's tool frame in the world.
    pub scanner_pose_in_world: Isometry3<f64>,
    /// Whether the rotation about the scanner's optical axis is free.
    pub roll_free: bool,
    /// How long the scanner holds still on it, s (the stance's predicted time counts it).
    pub dwell_s: f64,
}

/// Everything [`crate::plan`] needs besides the method.
#[derive(Clone, Debug)]
pub struct PlanningProblem {
    /// Targets, in the task's order (the naive baseline visits them in this order).
    pub targets: Vec<PlanTarget>,
    /// The vehicle body as collision primitives in the world.
    pub vehicle: Vec<PlacedShape>,
    /// Where the robot starts.
    pub start: Pose2,
    /// Where the robot must end.
    pub end: Pose2,
    /// Planner settings.
    pub settings: PlannerSettings,
    /// Flange (hand) frame of the scanner arm. Default `zarm_r7_end_effector`.
    pub hand_frame: String,
    /// Pose of the scanner tool frame in the hand frame.
    pub flange_from_scanner: Isometry3<f64>,
    /// The scanner's optical axis in its tool frame (the free roll axis when `roll_free`).
    pub optical_axis_in_scanner: Unit<Vector3<f64>>,
    /// The walking controller's command limits, which the route's trajectories keep. Default:
    /// Kuavo's ([`WalkingLimits::default`]).
    pub walking: WalkingLimits,
    /// How fast the scanner arm moves (the controller's setting), for the stances' predicted
    /// times. Default: `robot::timing`'s defaults.
    pub arm_moves: ArmMoveSettings,
}

impl PlanningProblem {
    /// A problem with an identity tool offset and the optical axis along the tool's z.
    pub fn new(
        targets: Vec<PlanTarget>,
        vehicle: Vec<PlacedShape>,
        start: Pose2,
        end: Pose2,
        settings: PlannerSettings,
    ) -> Self {
        Self {
            targets,
            vehicle,
            start,
            end,
            settings,
            hand_frame: crate::ik_sampling::CHAIN_TIP.to_string(),
            flange_from_scanner: Isometry3::identity(),
            optical_axis_in_scanner: Vector3::z_axis(),
            walking: WalkingLimits::default(),
            arm_moves: ArmMoveSettings::default(),
        }
    }

    /// Checks settings and targets before any work.
    pub fn validate(&self) -> Result<(), Error> {
        if let Some((field, problem)) = self.settings.validate().into_iter().next() {
            return Err(Error::Setting { field, problem });
        }
        if self.targets.is_empty() {
            return Err(Error::NoTargets);
        }
        if let Err((field, problem)) = self.walking.validate() {
            return Err(Error::Setting { field, problem });
        }
        for t in &self.targets {
            let m = t.scanner_pose_in_world.to_homogeneous();
            if m.iter().any(|v| !v.is_finite()) || !(t.dwell_s.is_finite() && t.dwell_s >= 0.0) {
                return Err(Error::BadTarget {
                    target: t.id.clone(),
                });
            }
        }
        if !self.start.is_finite() || !self.end.is_finite() {
            return Err(Error::Setting {
                field: "start/end",
                problem: "start and end poses must be finite".into(),
            });
        }
        Ok(())
    }

    /// Pose of the arm flange in the world when the scanner is at target `t`.
    pub fn flange_pose_in_world(&self, t: &PlanTarget) -> Isometry3<f64> {
        t.scanner_pose_in_world * self.flange_from_scanner.inverse()
    }

    /// Facing yaw for a target: the robot looks against the target's surface normal projected on
    /// the ground. The optical axis points from the scanner into the surface, so the robot faces
    /// along the optical axis. Falls back to facing the target from the vehicle's side when the
    /// axis is vertical.
    pub fn facing_yaw_rad(&self, t: &PlanTarget) -> f64 {
        let axis = t.scanner_pose_in_world.rotation * self.optical_axis_in_scanner.into_inner();
        if axis.x.hypot(axis.y) > 1e-6 {
            axis.y.atan2(axis.x)
        } else {
            0.0
        }
    }
}
