//! Foothold planner for velocity mode: the linear-inverted-pendulum neutral point with a
//! velocity feedback term, clipped to the leg's reach and kept clear of the other foot.
//!
//! `p = com(t_td) + v tanh(w T / 2) / w + k_v (v - v_ref)`, `w = sqrt(g / z)`, `T` the time
//! between touch-downs: the first term is where a pendulum walking at a steady `v` puts its foot
//! (the periodic LIPM gait); the second steps toward the side the body is drifting to. Raibert's
//! `v T_st / 2` with the foot's whole stance time put the foot 60 % too far ahead for Kuavo's
//! 0.51 s step and held the walk at half the commanded speed.

use crate::types::Foot;
use robot::math::{Matrix3, Vector3};

/// Foothold planner settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FootholdSettings {
    /// Lateral offset of each foot from the base centreline at rest, m. Default 0.087 (hip width / 2).
    pub nominal_half_width_m: f64,
    /// Forward offset of the sole centre from the centre of mass at rest, m. Default 0: the
    /// standing posture puts the centre of mass over the sole centres (`robot::standing`), and
    /// the foothold is placed from the predicted centre of mass. With the sole centre's 0.046 m
    /// offset from the ankle here the robot crept forward by 4 cm/s whenever it stepped (in
    /// place or sideways); 0.4 cm/s with 0.
    pub nominal_forward_m: f64,
    /// Velocity feedback gain `k_v`, s. Default 0.1 (the LIPM's one-step deadbeat gain for a
    /// 0.51 s step at 0.78 m is 0.095 s).
    pub velocity_gain_s: f64,
    /// Largest forward / backward offset of the foothold from its nominal point, m. Default 0.28.
    pub max_stride_m: f64,
    /// Largest outward lateral offset from the nominal point, m. Default 0.15.
    pub max_lateral_m: f64,
    /// Smallest centre-to-centre lateral distance between two parallel soles (heading frame),
    /// m. Default 0.12 (the soles are 0.10 m wide, so 2 cm clearance; the simulator collides
    /// the lower legs). Soles at a relative yaw `d` need `a |sin d| + b (cos d - 1)` more, `a`
    /// and `b` the sole's half length and width, so a turning step keeps the same clearance at
    /// the corner. With 0.14 whatever the yaw, a lateral push toward the stance foot's side left
    /// the next foot blocked 2 cm short of where it had to land: 3 of 16 lateral 100 N pushes
    /// fell on the hardware and the estimate, 0 with 0.12. With 0.12 whatever the yaw, the
    /// turning goal walk on the estimate loaded a foot past the MPC's friction cone (0.544 of
    /// 0.5).
    pub min_separation_m: f64,
    /// Half length and half width of the sole, m. Default 0.122 and 0.05.
    pub sole_half_size_m: [f64; 2],
}

impl Default for FootholdSettings {
    fn default() -> Self {
        Self {
            nominal_half_width_m: 0.087,
            nominal_forward_m: 0.0,
            velocity_gain_s: 0.1,
            max_stride_m: 0.28,
            max_lateral_m: 0.15,
            min_separation_m: 0.12,
            sole_half_size_m: [0.122, 0.05],
        }
    }
}

/// Rotation about z by `yaw_rad`.
pub(crate) fn rot_z(yaw_rad: f64) -> Matrix3<f64> {
    let (s, c) = yaw_rad.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// What the planner needs to place one foothold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FootholdQuery {
    /// The foot to place.
    pub foot: Foot,
    /// Predicted base position at touch-down (reference), world, m (z ignored).
    pub base_at_touchdown_m: Vector3<f64>,
    /// Predicted heading at touch-down, rad.
    pub yaw_at_touchdown_rad: f64,
    /// Reference base velocity, world, m/s.
    pub velocity_ref_mps: Vector3<f64>,
    /// Measured base velocity, world, m/s (equal to the reference for footholds beyond the next).
    pub velocity_mps: Vector3<f64>,
    /// Time from this touch-down to the next one (one step), s.
    pub step_s: f64,
    /// Height of the centre of mass above the ground, m (the pendulum length).
    pub com_height_m: f64,
    /// Position of the other sole at that time, world, m.
    pub other_foot_m: Vector3<f64>,
    /// Yaw of the other sole at that time, rad.
    pub other_foot_yaw_rad: f64,
    /// Ground height, m.
    pub ground_z_m: f64,
}

/// The smallest centre-to-centre distance across the heading of two soles at relative yaw
/// `relative_yaw_rad` ([`FootholdSettings::min_separation_m`]).
pub(crate) fn min_separation_m(settings: &FootholdSettings, relative_yaw_rad: f64) -> f64 {
    let [a, b] = settings.sole_half_size_m;
    let (s, c) = relative_yaw_rad.sin_cos();
    settings.min_separation_m + a * s.abs() + b * (c - 1.0)
}

/// Plans the foothold (sole centre, world) and its yaw for `query`.
pub(crate) fn plan_foothold(
    settings: &FootholdSettings,
    query: &FootholdQuery,
) -> (Vector3<f64>, f64) {
    let yaw = query.yaw_at_touchdown_rad;
    let r = rot_z(yaw);
    let side = query.foot.side_sign();
    let nominal = Vector3::new(
        settings.nominal_forward_m,
        side * settings.nominal_half_width_m,
        0.0,
    );
    let mut dv = query.velocity_mps - query.velocity_ref_mps;
    dv.z = 0.0;
    let mut vel = query.velocity_mps;
    vel.z = 0.0;
    // Offset from the nominal point, heading frame: the neutral point of the measured velocity
    // (the CoM passes over the foot at mid-stance) plus the feedback toward the reference.
    let omega = (robot::math::GRAVITY_MPS2 / query.com_height_m.max(0.1)).sqrt();
    let neutral_s = (0.5 * omega * query.step_s).tanh() / omega;
    let shift_world = vel * neutral_s + dv * settings.velocity_gain_s;
    let mut shift = r.transpose() * shift_world;
    shift.x = shift.x.clamp(-settings.max_stride_m, settings.max_stride_m);
    // Lateral: outward up to max_lateral, inward no further than the centreline allows.
    let inward_max = (settings.nominal_half_width_m - 0.5 * settings.min_separation_m).max(0.0);
    let (lo, hi) = if side > 0.0 {
        (-inward_max, settings.max_lateral_m)
    } else {
        (-settings.max_lateral_m, inward_max)
    };
    shift.y = shift.y.clamp(lo, hi);
    shift.z = 0.0;
    let mut base = query.base_at_touchdown_m;
    base.z = 0.0;
    let mut p = base + r * (nominal + shift);
    // Keep clear of the other foot, measured across the heading.
    let rel = r.transpose() * (p - query.other_foot_m);
    let separation = min_separation_m(settings, yaw - query.other_foot_yaw_rad);
    if side * rel.y < separation {
        let push = separation - side * rel.y;
        p += r * Vector3::new(0.0, side * push, 0.0);
    }
    p.z = query.ground_z_m;
    (p, yaw)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn query(foot: Foot, v: Vector3<f64>) -> FootholdQuery {
        FootholdQuery {
            foot,
            base_at_touchdown_m: Vector3::new(1.0, 0.0, 0.78),
            yaw_at_touchdown_rad: 0.0,
            velocity_ref_mps: v,
            velocity_mps: v,
            step_s: 0.51,
            com_height_m: 0.78,
            other_foot_m: Vector3::new(1.0, -foot.side_sign() * 0.087, 0.0),
            other_foot_yaw_rad: 0.0,
            ground_z_m: 0.0,
        }
    }

    #[test]
    fn at_rest_the_foot_goes_under_its_hip() {
        let s = FootholdSettings::default();
        let (p, yaw) = plan_foothold(&s, &query(Foot::Left, Vector3::zeros()));
        assert!((p - Vector3::new(1.0, 0.087, 0.0)).norm() < 1e-12);
        assert_eq!(yaw, 0.0);
    }

    #[test]
    fn forward_velocity_moves_the_foothold_to_the_pendulum_neutral_point() {
        let s = FootholdSettings::default();
        let v = Vector3::new(0.3, 0.0, 0.0);
        let (p, _) = plan_foothold(&s, &query(Foot::Right, v));
        let w = (robot::math::GRAVITY_MPS2 / 0.78f64).sqrt();
        let neutral = (0.5 * w * 0.51f64).tanh() / w;
        assert!((neutral - 0.202).abs() < 1e-3);
        assert!((p.x - (1.0 + 0.3 * neutral)).abs() < 1e-12);
        assert!((p.y + 0.087).abs() < 1e-12);
    }

    #[test]
    fn stride_is_clipped_and_feet_never_cross() {
        let s = FootholdSettings::default();
        let mut q = query(Foot::Left, Vector3::new(5.0, -5.0, 0.0));
        q.yaw_at_touchdown_rad = 0.7;
        q.other_foot_yaw_rad = 0.7;
        let (p, _) = plan_foothold(&s, &q);
        let rel = rot_z(0.7).transpose() * (p - Vector3::new(1.0, 0.0, 0.0));
        assert!(rel.x <= s.nominal_forward_m + s.max_stride_m + 1e-12);
        let rel_other = rot_z(0.7).transpose() * (p - q.other_foot_m);
        assert!(rel_other.y >= s.min_separation_m - 1e-12, "{rel_other}");
        // A sole turned against the other needs more room: 0.122 sin(0.7) - 0.05 (1 - cos 0.7).
        q.other_foot_yaw_rad = 0.0;
        let (p, _) = plan_foothold(&s, &q);
        let rel_other = rot_z(0.7).transpose() * (p - q.other_foot_m);
        let turned = s.min_separation_m + 0.122 * 0.7f64.sin() - 0.05 * (1.0 - 0.7f64.cos());
        assert!((min_separation_m(&s, 0.7) - turned).abs() < 1e-12);
        assert!(rel_other.y >= turned - 1e-12, "{rel_other}");
    }

    #[test]
    fn drift_feedback_steps_toward_the_drift() {
        let s = FootholdSettings::default();
        let mut q = query(Foot::Left, Vector3::zeros());
        q.velocity_mps = Vector3::new(0.0, 0.2, 0.0);
        let (p, _) = plan_foothold(&s, &q);
        assert!(p.y > 0.087 + 0.02);
    }
}
