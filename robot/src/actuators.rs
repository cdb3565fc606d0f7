//! The Kuavo 4Pro's actuator limits as the hardware has them (Leju's `kuavo.json` for the v45
//! robot, copied in `shared/kuavo/FACTS.md` and `links.csv`): the peak torque and the velocity
//! limit of each actuated joint.
//!
//! The URDF's `<limit>` values are other numbers: its efforts are Leju's whole-body-controller
//! limits (`task.info torqueLimitsTask`, 60 N m on every arm joint) and its velocities go up to
//! 41 rad/s. Whatever moves a joint in this workspace (the arm's time-scaled moves, the
//! planner's prediction of them) takes its velocity limits from here. [`Actuators`] holds the
//! limits a trial's drives enforce, from either profile ([`ActuatorProfile`]).

use crate::{Error, Model};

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

/// Which limits drive the joints: a trial's `[robot] actuators`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ActuatorProfile {
    /// The URDF's `<limit>`s (Leju's whole-body-controller torque limits, the URDF's
    /// velocities), every joint on its own.
    Wbc,
    /// The hardware (the default): [`KUAVO_4PRO_HARDWARE`]'s peak torques and velocity limits,
    /// and each ankle's pitch and roll driven together by two motors ([`AnkleLinkage`]).
    #[default]
    Hardware,
}

impl ActuatorProfile {
    /// The name a scenario file and the CLI use.
    pub fn name(self) -> &'static str {
        match self {
            Self::Wbc => "wbc",
            Self::Hardware => "hardware",
        }
    }
}

impl std::fmt::Display for ActuatorProfile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// An ankle whose pitch and roll joints are driven by two motors through a parallel linkage
/// (Leju's `ankle_solver_type` 1, "4代pro").
///
/// Modelled as a symmetric differential at unit ratio about the neutral pose: the two motor
/// torques `m1, m2` give `tau_pitch = m1 + m2` and `tau_roll = m1 - m2`, so with `|m| <= m_peak`
/// the joint torques the pair can give are the diamond `|tau_pitch| + |tau_roll| <= 2 m_peak`.
/// Pitch alone reaches `2 m_peak`, pitch and roll at once share it. The linkage's variation of
/// its ratio with the ankle angle is not modelled (Leju's geometry is not in the published files).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnkleLinkage {
    /// Model joint index of the ankle pitch.
    pub pitch_joint: usize,
    /// Model joint index of the ankle roll.
    pub roll_joint: usize,
    /// Peak torque of each of the two motors, N m.
    pub motor_peak_nm: f64,
}

impl AnkleLinkage {
    /// The share of the motors' peak that the joint torques need:
    /// `max(|m1|, |m2|) / m_peak = (|tau_pitch| + |tau_roll|) / (2 m_peak)`.
    pub fn load_ratio(&self, tau_pitch_nm: f64, tau_roll_nm: f64) -> f64 {
        (tau_pitch_nm.abs() + tau_roll_nm.abs()) / (2.0 * self.motor_peak_nm)
    }
}

/// The torque and velocity limits of every actuated joint of a model, in model joint order.
#[derive(Clone, Debug, PartialEq)]
pub struct Actuators {
    /// The profile these limits come from.
    pub profile: ActuatorProfile,
    /// Largest torque each joint's drive gives on its own, N m (an ankle joint's is both motors';
    /// see [`AnkleLinkage`] for the shared budget).
    pub peak_torque_nm: Vec<f64>,
    /// Velocity limit of each joint, rad/s: the drive gives no torque that speeds the joint past it.
    pub velocity_radps: Vec<f64>,
    /// Ankles whose pitch and roll share two motors.
    pub ankles: Vec<AnkleLinkage>,
}

impl Actuators {
    /// The limits of `profile` for `model`'s joints. The hardware profile needs every joint in
    /// [`KUAVO_4PRO_HARDWARE`] (`Error::UnknownJoint` names the first that is not).
    pub fn new(model: &Model, profile: ActuatorProfile) -> Result<Self, Error> {
        match profile {
            ActuatorProfile::Wbc => Ok(Self {
                profile,
                peak_torque_nm: model.joints.iter().map(|j| j.effort_nm.abs()).collect(),
                velocity_radps: model
                    .joints
                    .iter()
                    .map(|j| j.velocity_radps.abs())
                    .collect(),
                ankles: Vec::new(),
            }),
            ActuatorProfile::Hardware => Self::hardware(model),
        }
    }

    fn hardware(model: &Model) -> Result<Self, Error> {
        let limits: Vec<&ActuatorLimits> = model
            .joints
            .iter()
            .map(|j| hardware_limits(&j.name).ok_or_else(|| Error::UnknownJoint(j.name.clone())))
            .collect::<Result<_, _>>()?;
        let mut peak_torque_nm: Vec<f64> = limits.iter().map(|a| a.peak_torque_nm).collect();
        let index = |name: &str| model.joints.iter().position(|j| j.name == name);
        let mut ankles = Vec::new();
        for (pitch, roll) in ANKLE_JOINTS {
            let (Some(p), Some(r)) = (index(pitch), index(roll)) else {
                continue;
            };
            let motor_peak_nm = limits[p].peak_torque_nm;
            peak_torque_nm[p] = 2.0 * motor_peak_nm;
            peak_torque_nm[r] = 2.0 * motor_peak_nm;
            ankles.push(AnkleLinkage {
                pitch_joint: p,
                roll_joint: r,
                motor_peak_nm,
            });
        }
        Ok(Self {
            profile: ActuatorProfile::Hardware,
            peak_torque_nm,
            velocity_radps: limits.iter().map(|a| a.velocity_radps).collect(),
            ankles,
        })
    }

    /// Number of joints.
    pub fn len(&self) -> usize {
        self.peak_torque_nm.len()
    }

    /// Whether there are no joints.
    pub fn is_empty(&self) -> bool {
        self.peak_torque_nm.is_empty()
    }

    /// Writes each joint's torque over what its drive gives into `ratios` (an ankle joint gets
    /// its linkage's [`AnkleLinkage::load_ratio`]); a joint without a limit gets 0.
    pub fn load_ratios(&self, tau_nm: &[f64], ratios: &mut [f64]) {
        for (k, r) in ratios.iter_mut().enumerate() {
            let peak = self.peak_torque_nm[k];
            *r = if peak > 0.0 {
                tau_nm[k].abs() / peak
            } else {
                0.0
            };
        }
        for a in &self.ankles {
            let r = a.load_ratio(tau_nm[a.pitch_joint], tau_nm[a.roll_joint]);
            ratios[a.pitch_joint] = r;
            ratios[a.roll_joint] = r;
        }
    }

    /// Scales `tau_nm` into what the drives give: each joint clamped to its peak, each ankle
    /// pair scaled (keeping its direction) into its linkage's diamond.
    pub fn clamp_torques(&self, tau_nm: &mut [f64]) {
        for (k, t) in tau_nm.iter_mut().enumerate() {
            let peak = self.peak_torque_nm[k];
            if peak > 0.0 {
                *t = t.clamp(-peak, peak);
            }
        }
        for a in &self.ankles {
            let r = a.load_ratio(tau_nm[a.pitch_joint], tau_nm[a.roll_joint]);
            if r > 1.0 {
                tau_nm[a.pitch_joint] /= r;
                tau_nm[a.roll_joint] /= r;
            }
        }
    }
}

/// The ankles' (pitch, roll) joint pairs of the Kuavo 4Pro.
const ANKLE_JOINTS: [(&str, &str); 2] = [
    ("leg_l5_joint", "leg_l6_joint"),
    ("leg_r5_joint", "leg_r6_joint"),
];

#[cfg(test)]
mod tests {
    #[test]
    fn hardware_profile_couples_each_ankle_and_keeps_the_table_elsewhere() {
        let model = crate::kuavo_4pro().expect("shipped model loads");
        let hw = Actuators::new(&model, ActuatorProfile::Hardware).expect("hardware limits");
        assert_eq!(hw.len(), 26);
        assert_eq!(hw.ankles.len(), 2);
        assert_eq!(hw.peak_torque_nm[2], 72.0); // leg_l3 hip pitch
        assert_eq!(hw.peak_torque_nm[4], 54.0); // leg_l5 ankle pitch: both motors
        assert_eq!(hw.velocity_radps[22], 6.0); // zarm_r4 elbow
        // 40 N m of pitch and 20 of roll need 60 of the 54 the motors give: scaled by 54/60.
        let mut tau = vec![0.0; 26];
        tau[4] = 40.0;
        tau[5] = -20.0;
        tau[2] = 100.0;
        let mut ratios = vec![0.0; 26];
        hw.load_ratios(&tau, &mut ratios);
        assert!((ratios[4] - 60.0 / 54.0).abs() < 1e-12);
        assert_eq!(ratios[4], ratios[5]);
        assert!((ratios[2] - 100.0 / 72.0).abs() < 1e-12);
        hw.clamp_torques(&mut tau);
        assert!((tau[4] - 36.0).abs() < 1e-12 && (tau[5] + 18.0).abs() < 1e-12);
        assert_eq!(tau[2], 72.0);
        hw.load_ratios(&tau, &mut ratios);
        assert!(ratios.iter().all(|&r| r <= 1.0 + 1e-12));
    }

    #[test]
    fn wbc_profile_is_the_urdf() {
        let model = crate::kuavo_4pro().expect("shipped model loads");
        let wbc = Actuators::new(&model, ActuatorProfile::Wbc).expect("urdf limits");
        for (k, j) in model.joints.iter().enumerate() {
            assert_eq!(wbc.peak_torque_nm[k], j.effort_nm);
            assert_eq!(wbc.velocity_radps[k], j.velocity_radps);
        }
        assert!(wbc.ankles.is_empty());
    }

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
