//! The Kuavo 4Pro's actuator limits as the hardware has them (Leju's `kuavo.json` for the v45
//! robot, copied in `shared/kuavo/FACTS.md` and `links.csv`): the peak torque and the velocity
//! limit of each actuated joint.
//!
//! The URDF's `<limit>` values are other numbers: its efforts are Leju's whole-body-controller
//! limits (`task.info torqueLimitsTask`, 60 N m on every arm joint) and its velocities go up to
//! 41 rad/s. Whatever moves a joint in this workspace (the arm's time-scaled moves, the
//! planner's prediction of them) takes its velocity limits from here.

/// One actuated joint's hardware limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorLimits {
    /// URDF joint name.
    pub joint: &'static str,
    /// Peak torque at the joint, N m (`joint_peak_torque_limits`; the ankle pitch and roll are
    /// the per-motor figure of the two motors that drive the ankle's linkage together).
    pub peak_torque_nm: f64,
    /// Velocity limit, rad/s (`joint_velocity_limits`).
    pub velocity_radps: f64,
}

const fn limits(joint: &'static str, peak_torque_nm: f64, velocity_radps: f64) -> ActuatorLimits {
    ActuatorLimits {
        joint,
        peak_torque_nm,
        velocity_radps,
    }
}

/// The hardware limits of the Kuavo 4Pro's 26 actuated joints, in the model's joint order (left
/// leg 1-6, right leg 1-6, left arm 1-7, right arm 1-7).
pub const KUAVO_4PRO_HARDWARE: [ActuatorLimits; 26] = [
    limits("leg_l1_joint", 127.0, 6.0),
    limits("leg_l2_joint", 22.2, 5.0),
    limits("leg_l3_joint", 72.0, 6.5),
    limits("leg_l4_joint", 135.0, 6.5),
    limits("leg_l5_joint", 27.0, 5.0),
    limits("leg_l6_joint", 27.0, 5.0),
    limits("leg_r1_joint", 127.0, 6.0),
    limits("leg_r2_joint", 22.2, 5.0),
    limits("leg_r3_joint", 72.0, 6.5),
    limits("leg_r4_joint", 135.0, 6.5),
    limits("leg_r5_joint", 27.0, 5.0),
    limits("leg_r6_joint", 27.0, 5.0),
    limits("zarm_l1_joint", 66.67, 12.0),
    limits("zarm_l2_joint", 75.0, 6.0),
    limits("zarm_l3_joint", 57.0, 6.5),
    limits("zarm_l4_joint", 75.0, 6.0),
    limits("zarm_l5_joint", 14.1, 10.0),
    limits("zarm_l6_joint", 14.1, 10.0),
    limits("zarm_l7_joint", 14.1, 10.0),
    limits("zarm_r1_joint", 66.67, 12.0),
    limits("zarm_r2_joint", 75.0, 6.0),
    limits("zarm_r3_joint", 57.0, 6.5),
    limits("zarm_r4_joint", 75.0, 6.0),
    limits("zarm_r5_joint", 14.1, 10.0),
    limits("zarm_r6_joint", 14.1, 10.0),
    limits("zarm_r7_joint", 14.1, 10.0),
];

/// The hardware limits of the joint named `joint`, if the Kuavo 4Pro has one of that name.
pub fn hardware_limits(joint: &str) -> Option<&'static ActuatorLimits> {
    KUAVO_4PRO_HARDWARE.iter().find(|a| a.joint == joint)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_actuated_joint_of_the_shipped_model_has_hardware_limits_in_model_order() {
        let model = crate::kuavo_4pro().expect("shipped model loads");
        assert_eq!(model.joints.len(), KUAVO_4PRO_HARDWARE.len());
        for (j, hw) in model.joints.iter().zip(KUAVO_4PRO_HARDWARE.iter()) {
            assert_eq!(j.name, hw.joint);
            // The hardware is slower than the URDF says, never faster.
            assert!(hw.velocity_radps <= j.velocity_radps, "{}", j.name);
        }
        assert_eq!(
            hardware_limits("zarm_r5_joint").map(|a| a.peak_torque_nm),
            Some(14.1)
        );
        assert!(hardware_limits("head_yaw").is_none());
    }
}
