//! Named postures of the Kuavo 4Pro's scanner arm that both the controller's scan motions and the
//! planner's prediction of them use, and which arm holds the scanner ([`ArmSide`]).

use serde::{Deserialize, Serialize};

/// Which arm holds the scanner. Its serde form is the scenario file's
/// `scanner_arm = "left" | "right"`; the default is the right arm.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ArmSide {
    /// The left arm (`zarm_l*`).
    Left,
    /// The right arm (`zarm_r*`).
    #[default]
    Right,
}

impl ArmSide {
    /// The side of the arm whose chain ends at `hand_frame`: the left arm for a `zarm_l*` frame,
    /// the right arm for any other.
    pub fn of_hand_frame(hand_frame: &str) -> ArmSide {
        if hand_frame.starts_with("zarm_l") {
            ArmSide::Left
        } else {
            ArmSide::Right
        }
    }

    /// Name of this arm's hand (flange) frame, the end of its chain from `base_link`.
    pub const fn hand_frame(self) -> &'static str {
        match self {
            ArmSide::Left => "zarm_l7_end_effector",
            ArmSide::Right => "zarm_r7_end_effector",
        }
    }
}

/// Via poses of the scanner arm (`zarm_r1..r7`, rad; mirrored in roll and yaw for the left arm),
/// tried in order when the direct move from the hanging carry pose to a scan pose collides. From
/// a stance beside the car the direct joint-space move swings the forearm forward through the
/// body; these first take the upper arm back and out (shoulder pitch +, roll outward, elbow
/// flexed) and reach the scan pose from there. The first one cleared 18 of the 20 blocked scans
/// of the sedan's MIP and naive plans (measured at the stance centres); the other two are
/// fallbacks that cleared 14.
pub const VIA_POSES_RAD: [[f64; 7]; 3] = [
    [0.9, -1.0, -1.5, -1.2, 0.0, 0.0, 0.0],
    [0.3, 0.0, 0.8, -1.8, 0.0, 0.0, 0.0],
    [0.6, -0.3, 0.0, -2.4, 0.0, 0.0, 0.0],
];

/// `pose` (right-arm chain order) for the arm on `side`: for the left arm the second and third
/// joints (roll and yaw) negated; then clamped to the joint limits `lower` / `upper`.
pub fn arm_pose(pose: &[f64], side: ArmSide, lower: &[f64], upper: &[f64]) -> Vec<f64> {
    let mirror = side == ArmSide::Left;
    pose.iter()
        .enumerate()
        .map(|(k, &a)| {
            let a = if mirror && (k == 1 || k == 2) { -a } else { a };
            match (lower.get(k), upper.get(k)) {
                (Some(&lo), Some(&hi)) => a.clamp(lo, hi),
                _ => a,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_left_arm_mirrors_roll_and_yaw_within_its_limits() {
        let lo = [-3.0; 7];
        let hi = [3.0, 3.0, 1.0, 3.0, 3.0, 3.0, 3.0];
        let right = arm_pose(&VIA_POSES_RAD[0], ArmSide::Right, &lo, &hi);
        assert_eq!(right[..4], [0.9, -1.0, -1.5, -1.2]);
        let left = arm_pose(&VIA_POSES_RAD[0], ArmSide::Left, &lo, &hi);
        assert_eq!(left[..4], [0.9, 1.0, 1.0, -1.2]);
    }

    #[test]
    fn the_side_follows_from_the_hand_frame_and_back() {
        for side in [ArmSide::Left, ArmSide::Right] {
            assert_eq!(ArmSide::of_hand_frame(side.hand_frame()), side);
        }
        assert_eq!(ArmSide::of_hand_frame("zarm_l4_link"), ArmSide::Left);
        assert_eq!(ArmSide::of_hand_frame("tool0"), ArmSide::Right);
        assert_eq!(ArmSide::default(), ArmSide::Right);
    }
}
