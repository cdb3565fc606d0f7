//! When a trial counts the robot as fallen: one test for the walking trial
//! ([`crate::trial::run_walk_trial`]) and the inspection trial ([`crate::inspection`]).

use robot::math::Isometry3;

/// The fall test on the floating base's pose: fallen when the base is below `height_m` or its
/// roll or pitch (the `x`-`y`-`z` Euler angles of its rotation in the world) exceeds `tilt_rad`
/// in magnitude. The default is [`FallDetector::DEFAULT`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FallDetector {
    /// Fallen below this base height, m.
    pub height_m: f64,
    /// Fallen past this `|roll|` or `|pitch|`, rad.
    pub tilt_rad: f64,
}

impl FallDetector {
    /// The trials' thresholds: base below 0.55 m (0.23 m under
    /// [`robot::standing::NOMINAL_BASE_HEIGHT_M`]) or tilted past 0.6 rad (34 deg).
    pub const DEFAULT: FallDetector = FallDetector {
        height_m: 0.55,
        tilt_rad: 0.6,
    };

    /// Whether a base at `world_from_base` has fallen.
    pub fn has_fallen(&self, world_from_base: &Isometry3<f64>) -> bool {
        let (roll, pitch, _) = world_from_base.rotation.euler_angles();
        world_from_base.translation.z < self.height_m
            || roll.abs() > self.tilt_rad
            || pitch.abs() > self.tilt_rad
    }
}

impl Default for FallDetector {
    fn default() -> Self {
        Self::DEFAULT
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use robot::math::{Translation3, UnitQuaternion};

    fn base(z_m: f64, roll_rad: f64, pitch_rad: f64) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(1.0, -2.0, z_m),
            UnitQuaternion::from_euler_angles(roll_rad, pitch_rad, 2.5),
        )
    }

    #[test]
    fn a_low_or_tilted_base_has_fallen_and_a_standing_one_has_not() {
        let d = FallDetector::default();
        assert!(!d.has_fallen(&base(0.78, 0.0, 0.0)));
        assert!(!d.has_fallen(&base(0.56, 0.59, -0.59)));
        assert!(d.has_fallen(&base(0.54, 0.0, 0.0)));
        assert!(d.has_fallen(&base(0.78, -0.61, 0.0)));
        assert!(d.has_fallen(&base(0.78, 0.0, 0.61)));
        let strict = FallDetector {
            height_m: 0.7,
            tilt_rad: 0.1,
        };
        assert!(strict.has_fallen(&base(0.69, 0.0, 0.0)));
        assert!(strict.has_fallen(&base(0.78, 0.0, 0.2)));
    }
}
