//! [`SimSettings`]: time step, solver, contact and actuator parameters of a [`crate::SimWorld`].

use crate::error::Error;
use robot::actuators::ActuatorProfile;
use robot::math::Vector3;

/// Parameters of the simulated world. Public fields with units and defaults; [`SimSettings::validate`]
/// checks the ranges (run by [`crate::SimWorld::new`]).
#[derive(Clone, Debug, PartialEq)]
pub struct SimSettings {
    /// Physics time step, s. Default 0.001.
    pub dt_s: f64,
    /// Solver substeps per step (Rapier's `num_solver_iterations`). Default 1.
    pub substeps: usize,
    /// Coulomb friction coefficient between the robot and the ground. Default 1.0.
    pub ground_friction: f64,
    /// Coulomb friction coefficient between the robot and the vehicle body. Default 0.5.
    pub vehicle_friction: f64,
    /// Reflected rotor inertia added to every joint DoF, kg m^2. Default 0.02.
    pub armature_kg_m2: f64,
    /// Viscous damping of every joint DoF (implicit), N m s / rad. Default 0.2 (Leju's MJCF value).
    pub joint_damping_nm_s_per_rad: f64,
    /// Gravity in the world frame, m/s^2. Default `(0, 0, -9.81)`.
    pub gravity_mps2: Vector3<f64>,
    /// Penetration the contact solver leaves uncorrected, m (Rapier's allowed linear error).
    /// Default 0.0002.
    pub allowed_penetration_m: f64,
    /// A foot counts as in contact when its normal force exceeds this, N. Default 1.0.
    pub contact_threshold_n: f64,
    /// Frame reported as the end effector (the scanner's mount). Default `zarm_r7_end_effector`.
    pub end_effector_frame: String,
    /// The drives' torque and velocity limits. Default the URDF's (`wbc`); the testbed's trials
    /// and scenarios default to the hardware's.
    pub actuators: ActuatorProfile,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            dt_s: 0.001,
            substeps: 1,
            ground_friction: 1.0,
            vehicle_friction: 0.5,
            armature_kg_m2: 0.02,
            joint_damping_nm_s_per_rad: 0.2,
            gravity_mps2: Vector3::new(0.0, 0.0, -robot::math::GRAVITY_MPS2),
            allowed_penetration_m: 0.0002,
            contact_threshold_n: 1.0,
            end_effector_frame: robot::arm_poses::ArmSide::Right.hand_frame().to_string(),
            actuators: ActuatorProfile::Wbc,
        }
    }
}

impl SimSettings {
    /// Checks every field against its range (in the error's reason): a step of 0.1-20 ms, 1-64
    /// substeps, friction coefficients in [0, 2], armature in [0, 1] kg m^2, damping in [0, 20]
    /// N m s/rad, at most 1 cm of uncorrected penetration, a contact threshold in [0, 1000] N and
    /// gravity of at most 30 m/s^2.
    pub fn validate(&self) -> Result<(), Error> {
        let bad = |name, value, reason| {
            Err(Error::InvalidSetting {
                name,
                value,
                reason,
            })
        };
        if !(self.dt_s.is_finite() && (1e-4..=0.02).contains(&self.dt_s)) {
            return bad("dt_s", self.dt_s, "must be in [0.0001, 0.02] s");
        }
        if self.substeps == 0 || self.substeps > 64 {
            return bad("substeps", self.substeps as f64, "must be in 1..=64");
        }
        let ranges: [(&'static str, f64, f64, &'static str); 6] = [
            (
                "ground_friction",
                self.ground_friction,
                2.0,
                "must be in [0, 2]",
            ),
            (
                "vehicle_friction",
                self.vehicle_friction,
                2.0,
                "must be in [0, 2]",
            ),
            (
                "armature_kg_m2",
                self.armature_kg_m2,
                1.0,
                "must be in [0, 1] kg m^2",
            ),
            (
                "joint_damping_nm_s_per_rad",
                self.joint_damping_nm_s_per_rad,
                20.0,
                "must be in [0, 20] N m s/rad",
            ),
            (
                "allowed_penetration_m",
                self.allowed_penetration_m,
                0.01,
                "must be in [0, 0.01] m",
            ),
            (
                "contact_threshold_n",
                self.contact_threshold_n,
                1000.0,
                "must be in [0, 1000] N",
            ),
        ];
        for (name, v, high, reason) in ranges {
            if !(v.is_finite() && (0.0..=high).contains(&v)) {
                return bad(name, v, reason);
            }
        }
        if !self.gravity_mps2.iter().all(|g| g.is_finite()) {
            return Err(Error::NotFinite {
                what: "gravity_mps2",
            });
        }
        if self.gravity_mps2.norm() > 30.0 {
            return bad(
                "gravity_mps2",
                self.gravity_mps2.norm(),
                "must have a magnitude of at most 30 m/s^2",
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_ranges_are_checked() {
        assert!(SimSettings::default().validate().is_ok());
        let s = SimSettings {
            dt_s: 0.0,
            ..Default::default()
        };
        assert!(matches!(
            s.validate(),
            Err(Error::InvalidSetting { name: "dt_s", .. })
        ));
        let s = SimSettings {
            ground_friction: f64::NAN,
            ..Default::default()
        };
        assert!(s.validate().is_err());
        let s = SimSettings {
            substeps: 0,
            ..Default::default()
        };
        assert!(s.validate().is_err());
        // A step so short that a trial would never end, and a huge value printed compactly.
        let s = SimSettings {
            dt_s: 1e-9,
            ..Default::default()
        };
        assert!(s.validate().is_err());
        let s = SimSettings {
            joint_damping_nm_s_per_rad: 1e308,
            ..Default::default()
        };
        let msg = s.validate().unwrap_err().to_string();
        assert_eq!(
            msg,
            "invalid setting `joint_damping_nm_s_per_rad` = 1e308: must be in [0, 20] N m s/rad"
        );
    }
}
