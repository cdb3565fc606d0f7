//! Foothold planner for velocity mode: the linear-inverted-pendulum neutral point with a
//! velocity feedback term, clipped to the leg's reach and kept clear of the other foot.
//!
//! `p = com(t_td) + v tanh(w T / 2) / w + k_v (v - v_ref)`, `w = sqrt(g / z)`, `T` the time
//! between touch-downs: the first term is where a pendulum walking at a steady `v` puts its foot
//! (the periodic LIPM gait); the second steps toward the side the body is drifting to. Raibert's
//! `v T_st / 2` with the foot's whole stance time put the foot 60 % too far ahead for Kuavo's
//! 0.51 s step and held the walk at half the commanded speed.

use crate::types::{Foot, wrap_angle_rad};
use robot::math::{Matrix3, Vector3};
use robot::planar::segment_distance;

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
    /// the lower legs). Soles at a relative yaw keep that clearance at their corners
    /// ([`min_separation_m`]): beside each other, a relative yaw `d` needs
    /// `a |sin d| + b (cos d - 1)` more, `a` and `b` the sole's half length and width. With 0.14
    /// whatever the yaw, a lateral push toward the stance foot's side left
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
    /// How far the sole is turned past that heading, rad: the heading's turn over half a step,
    /// so the sole points where the base does midway to the other foot's touch-down.
    ///
    /// Turned to the heading at touch-down, a foot's hip yaw sweeps a whole step's turn over its
    /// stance, and the trailing foot of a walk sideways against the turn is held out by the
    /// stance sole's heel, which that turn swings toward it. Walking at vy 0.2 m/s with a yaw
    /// rate of 0.4 rad/s of the other sign, the walk then ran ahead of its command until it
    /// fell (3 of 72 command trials on the hardware and the estimate; none with the lead). The
    /// lead centres the hip yaw's sweep, and 0.11 m along the heading from the stance foot
    /// holds the trailing foot 5 mm less far out.
    pub sole_lead_rad: f64,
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

/// The smallest distance across the placed sole's heading from its centre to the other sole's
/// centre ([`FootholdSettings::min_separation_m`]), for the other sole `other_along_m` ahead of
/// the placed one along its heading, on the side opposite `side` (the placed foot's
/// [`Foot::side_sign`]), turned by `-relative_yaw_rad` from it.
///
/// It is the larger of the parallel soles' distance and the smallest sideways offset `s` at
/// which the two sole rectangles are the parallel soles' clearance `c` apart:
///
/// ```text
/// s* = min { s >= 0 : dist(sole(0, 0, 0), sole(x_o, -side s, -d)) >= c },  c = sep_0 - 2 b
/// ```
///
/// A turned sole's corner reaches across by `a |sin d| + b (cos d - 1)` more only where the
/// other sole is beside it; a step that also moves along the heading can pass the corner behind
/// or ahead of the other sole, where charging the corner's whole reach holds the foot out for
/// nothing. The bisection's 40 halvings leave the offset within 1e-12 m.
pub(crate) fn min_separation_m(
    settings: &FootholdSettings,
    other_along_m: f64,
    side: f64,
    relative_yaw_rad: f64,
) -> f64 {
    let [a, b] = settings.sole_half_size_m;
    let clearance = (settings.min_separation_m - 2.0 * b).max(0.0);
    let placed = sole_corners([a, b], [0.0, 0.0], 0.0);
    let distance_at = |s: f64| {
        let other = sole_corners([a, b], [other_along_m, -side * s], -relative_yaw_rad);
        polygon_distance_m(&placed, &other)
    };
    // The distance of convex sets is convex in their offset, so the offsets at which the soles
    // are `c` apart, from 0 where they are closer, are one interval up to infinity.
    let (mut lo, mut hi) = (0.0, 2.0 * (a + b) + clearance);
    if distance_at(lo) >= clearance {
        return settings.min_separation_m;
    }
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if distance_at(mid) >= clearance {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi.max(settings.min_separation_m)
}

/// Corners, counter-clockwise, of a rectangle of half sizes `half` centred at `centre` and
/// turned by `yaw_rad`.
fn sole_corners(half: [f64; 2], centre: [f64; 2], yaw_rad: f64) -> [[f64; 2]; 4] {
    let (s, c) = yaw_rad.sin_cos();
    [[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]].map(|[u, v]| {
        let (x, y) = (u * half[0], v * half[1]);
        [centre[0] + c * x - s * y, centre[1] + s * x + c * y]
    })
}

/// Distance between two convex quadrilaterals (corners counter-clockwise), 0 when they overlap.
fn polygon_distance_m(p: &[[f64; 2]; 4], q: &[[f64; 2]; 4]) -> f64 {
    if overlap(p, q) {
        return 0.0;
    }
    let mut best = f64::INFINITY;
    for (poly, other) in [(p, q), (q, p)] {
        for k in 0..4 {
            let (e0, e1) = (poly[k], poly[(k + 1) % 4]);
            for v in other {
                best = best.min(segment_distance(*v, &[e0, e1]));
            }
        }
    }
    best
}

/// Whether two convex quadrilaterals overlap (separating axis test on their edge normals).
fn overlap(p: &[[f64; 2]; 4], q: &[[f64; 2]; 4]) -> bool {
    for poly in [p, q] {
        for k in 0..4 {
            let (e0, e1) = (poly[k], poly[(k + 1) % 4]);
            let n = [e1[1] - e0[1], e0[0] - e1[0]];
            let project = |r: &[[f64; 2]; 4]| {
                r.iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        let d = n[0] * v[0] + n[1] * v[1];
                        (lo.min(d), hi.max(d))
                    })
            };
            let ((p_lo, p_hi), (q_lo, q_hi)) = (project(p), project(q));
            if p_hi < q_lo || q_hi < p_lo {
                return false;
            }
        }
    }
    true
}

/// Plans the foothold (sole centre, world) and its yaw for `query`: the position from the
/// heading at touch-down, the sole's yaw [`FootholdQuery::sole_lead_rad`] past it, and the
/// clearance from the other sole measured across the sole.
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
    let p = base + r * (nominal + shift);
    // Keep clear of the other foot, measured across the sole.
    let sole_yaw = yaw + query.sole_lead_rad;
    let rs = rot_z(sole_yaw);
    let rel = rs.transpose() * (p - query.other_foot_m);
    let turn = wrap_angle_rad(sole_yaw - query.other_foot_yaw_rad);
    let separation = min_separation_m(settings, -rel.x, side, turn);
    let push = (separation - side * rel.y).max(0.0);
    let p = p + rs * Vector3::new(0.0, side * push, 0.0);
    (Vector3::new(p.x, p.y, query.ground_z_m), sole_yaw)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn query(foot: Foot, v: Vector3<f64>) -> FootholdQuery {
        FootholdQuery {
            foot,
            base_at_touchdown_m: Vector3::new(1.0, 0.0, 0.78),
            yaw_at_touchdown_rad: 0.0,
            sole_lead_rad: 0.0,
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
        // A sole turned against the other beside it needs more room.
        let mut q = query(Foot::Left, Vector3::zeros());
        q.yaw_at_touchdown_rad = 0.7;
        let (p, _) = plan_foothold(&s, &q);
        let rel_other = rot_z(0.7).transpose() * (p - q.other_foot_m);
        let turned = min_separation_m(&s, -rel_other.x, 1.0, 0.7);
        assert!(turned > s.min_separation_m + 0.05, "{turned}");
        assert!((rel_other.y - turned).abs() < 1e-9, "{rel_other} {turned}");
    }

    /// The distance between two sole outlines sampled every 0.5 mm, brute force.
    fn sampled_distance_m(s: &FootholdSettings, along: f64, across: f64, yaw: f64) -> f64 {
        let outline = |centre: [f64; 2], yaw: f64| {
            let c = sole_corners(s.sole_half_size_m, centre, yaw);
            (0..4)
                .flat_map(|k| {
                    let (e0, e1) = (c[k], c[(k + 1) % 4]);
                    let n = ((e1[0] - e0[0]).hypot(e1[1] - e0[1]) / 5e-4).ceil() as usize;
                    (0..n).map(move |i| {
                        let t = i as f64 / n as f64;
                        [e0[0] + t * (e1[0] - e0[0]), e0[1] + t * (e1[1] - e0[1])]
                    })
                })
                .collect::<Vec<_>>()
        };
        let (p, q) = (outline([0.0, 0.0], 0.0), outline([along, across], yaw));
        p.iter()
            .flat_map(|u| q.iter().map(move |v| (u[0] - v[0]).hypot(u[1] - v[1])))
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn the_soles_keep_their_clearance_at_the_smallest_separation() {
        let s = FootholdSettings::default();
        let [a, b] = s.sole_half_size_m;
        let clearance = s.min_separation_m - 2.0 * b;
        // Beside each other: the corner's whole reach.
        for d in [0.0, 0.2, -0.4, 0.7] {
            let beside = s.min_separation_m + a * f64::sin(d).abs() + b * (f64::cos(d) - 1.0);
            assert!(
                (min_separation_m(&s, 0.0, 1.0, d) - beside).abs() < 1e-9,
                "{d}"
            );
        }
        // Far apart along the heading: the parallel soles' distance.
        assert_eq!(min_separation_m(&s, 0.3, -1.0, 0.4), s.min_separation_m);
        // A trailing step whose turn swings the other sole's heel away needs less than the
        // corner's whole reach; the opposite turn swings the heel toward it.
        let away = min_separation_m(&s, 0.12, -1.0, 0.2);
        assert!(
            away < min_separation_m(&s, 0.0, -1.0, 0.2) - 0.005,
            "{away}"
        );
        let toward = min_separation_m(&s, 0.12, -1.0, -0.2);
        assert!(toward > away + 0.005, "{toward} {away}");
        // Against brute force: the soles are `c` apart at the separation, and closer 2 mm in
        // (where the separation is set by the soles, not the floor).
        for (along, side, d) in [
            (0.12, -1.0, -0.2),
            (0.12, -1.0, 0.2),
            (-0.08, 1.0, 0.3),
            (0.05, 1.0, -0.5),
        ] {
            let sep = min_separation_m(&s, along, side, d);
            let at = sampled_distance_m(&s, along, -side * sep, -d);
            assert!(at >= clearance - 1e-3, "{along} {d}: {at} at {sep}");
            if sep > s.min_separation_m + 2e-3 {
                let inside = sampled_distance_m(&s, along, -side * (sep - 2e-3), -d);
                assert!(inside < clearance, "{along} {d}: {inside}");
            }
        }
    }

    /// The trailing right foot of a walk to the left while turning right, behind its stance
    /// foot, a step's yaw turned from it: with both soles turned half a step further, the
    /// stance heel holds it out less across the heading.
    #[test]
    fn the_sole_lead_turns_the_trailing_foot_clear_of_the_stance_heel() {
        let s = FootholdSettings::default();
        let mut q = query(Foot::Right, Vector3::zeros());
        q.yaw_at_touchdown_rad = -0.2;
        q.other_foot_m = Vector3::new(1.11, 0.03, 0.0);
        q.other_foot_yaw_rad = 0.0;
        let across = |lead: f64| {
            let mut q = q;
            q.sole_lead_rad = lead;
            q.other_foot_yaw_rad = lead;
            let (p, yaw) = plan_foothold(&s, &q);
            assert_eq!(yaw, -0.2 + lead);
            -(rot_z(-0.2).transpose() * (p - q.other_foot_m)).y
        };
        let (at_touchdown, led) = (across(0.0), across(-0.1));
        assert!(led < at_touchdown - 0.004, "{led} {at_touchdown}");
        assert!(led >= s.min_separation_m - 1e-9, "{led}");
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
