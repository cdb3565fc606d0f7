//! Named postures of the Kuavo 4Pro's scanner arm that both the controller's scan motions and the
//! planner's prediction of them use.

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

/// `pose` (right-arm chain order) for the left arm when `mirror`: the second and third joints
/// (roll and yaw) negated; then clamped to the joint limits `lower` / `upper`.
pub fn arm_pose(pose: &[f64], mirror: bool, lower: &[f64], upper: &[f64]) -> Vec<f64> {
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
        let right = arm_pose(&VIA_POSES_RAD[0], false, &lo, &hi);
        assert_eq!(right[..4], [0.9, -1.0, -1.5, -1.2]);
        let left = arm_pose(&VIA_POSES_RAD[0], true, &lo, &hi);
        assert_eq!(left[..4], [0.9, 1.0, 1.0, -1.2]);
    }
}
