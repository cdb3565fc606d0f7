//! The walked path of one leg, from one planar pose to the next, as poses with headings.
//!
//! The band around the car (inside the inflated footprint of [`TravelMap`]) is where an arm or a
//! knee could sweep into the body, so there the robot keeps the heading it scans with:
//! - **leave:** from a stance inside the band, straight out along [`way_out`] at the stance's
//!   heading until the band's edge;
//! - **around:** the shortest walk around the inflated footprint ([`TravelMap::path`]), on which
//!   the heading is free;
//! - **approach:** from the band's edge straight in to the next stance along its [`way_out`], at
//!   its heading.
//!
//! On the walk around, the heading follows one of five profiles ([`LegKind`]): facing along the
//! path (forward walking), facing against it (backwards), turning evenly from one heading to the
//! other (sideways walking), or facing off the path by the diagonal angle
//! `atan(vy_max / vx_max)` to either side, where both axes run at their limits (the gait's
//! fastest direction: 0.45 m/s with Kuavo's 0.4 and 0.2 m/s). Between two stances in
//! the band that are close, at about the same heading, a **direct** shift on the straight line is
//! also offered when that line never comes closer to the car than the nearer stance. The route
//! takes whichever of these its time parametrisation finds fastest.

use super::trajectory::PathPose;
use crate::settings::RouteSettings;
use crate::travel::{TravelMap, WalkEnd};
use robot::planar::Pose2;
use serde::{Deserialize, Serialize};

/// How a leg's path and headings were built.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LegKind {
    /// A straight shift between two neighbouring stances, turning evenly.
    Direct,
    /// Leave, walk round facing along the path, approach.
    Forward,
    /// Leave, walk round facing against the path, approach.
    Backward,
    /// Leave, walk round turning evenly from one heading to the next, approach.
    Sideways,
    /// Leave, walk round moving forward and to the left at once (the heading turned right of the
    /// path by the angle at which both axes are at their limits, the gait's fastest direction),
    /// approach.
    DiagonalLeft,
    /// The same, moving forward and to the right.
    DiagonalRight,
}

impl LegKind {
    /// Every kind, in the order the route tries them (ties go to the earlier).
    pub const ALL: [LegKind; 6] = [
        LegKind::Direct,
        LegKind::Forward,
        LegKind::Backward,
        LegKind::Sideways,
        LegKind::DiagonalLeft,
        LegKind::DiagonalRight,
    ];
}

/// `b - a` wrapped to `(-pi, pi]`.
pub(crate) fn angle_diff(b: f64, a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let raw = b - a;
    // `rem_euclid` without its `fmod` for the common case of less than a turn (the remainder
    // is then `raw` itself, so the result is the same).
    let d = if raw.abs() < tau {
        if raw < 0.0 { raw + tau } else { raw }
    } else {
        raw.rem_euclid(tau)
    };
    if d > std::f64::consts::PI {
        d - std::f64::consts::TAU
    } else {
        d
    }
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Unit vector along which the robot leaves a stance at `p` with heading `yaw_rad`, and along
/// which it approaches one: halfway between straight out from the car
/// ([`TravelMap::away_from_footprint`]) and backwards from the heading less any part of that
/// towards the car. A stance facing the car is left and approached straight back; one facing
/// along or away from the car is never approached from against the body.
pub fn way_out(travel: &TravelMap, p: [f64; 2], yaw_rad: f64) -> [f64; 2] {
    let back = [-yaw_rad.cos(), -yaw_rad.sin()];
    let Some(out) = travel.away_from_footprint(p) else {
        return back;
    };
    let toward = (back[0] * out[0] + back[1] * out[1]).min(0.0);
    // Non-negative along `out`, so the sum is at least 1 along it and never zero.
    let d = [
        back[0] - toward * out[0] + out[0],
        back[1] - toward * out[1] + out[1],
    ];
    let n = d[0].hypot(d[1]);
    [d[0] / n, d[1] / n]
}

/// Where the ray from `p` (inside the inflated footprint) along the unit `dir` leaves it, 1 mm
/// beyond its boundary; `p` itself when it is not inside.
fn band_exit(travel: &TravelMap, p: [f64; 2], dir: [f64; 2]) -> [f64; 2] {
    if !travel.inside_obstacle(p) {
        return p;
    }
    let ring = &travel.obstacle;
    let n = ring.len();
    let mut t_exit = f64::INFINITY;
    for k in 0..n {
        let (v, w) = (ring[k], ring[(k + 1) % n]);
        let e = [w[0] - v[0], w[1] - v[1]];
        // Inside the edge's half-plane while cross(e, q - v) > 0, q = p + t dir.
        let c0 = e[0] * (p[1] - v[1]) - e[1] * (p[0] - v[0]);
        let c1 = e[0] * dir[1] - e[1] * dir[0];
        if c1 < 0.0 {
            t_exit = t_exit.min(-c0 / c1);
        }
    }
    if !t_exit.is_finite() {
        return p;
    }
    let t = t_exit.max(0.0) + 1e-3;
    [p[0] + t * dir[0], p[1] + t * dir[1]]
}

/// Points of the polyline `pts` every `spacing_m` at most (both ends and every vertex kept).
fn densify(pts: &[[f64; 2]], spacing_m: f64) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::new();
    for w in pts.windows(2) {
        let n = ((dist(w[0], w[1]) / spacing_m).ceil() as usize).max(1);
        for k in 0..n {
            let f = k as f64 / n as f64;
            out.push([
                w[0][0] + f * (w[1][0] - w[0][0]),
                w[0][1] + f * (w[1][1] - w[0][1]),
            ]);
        }
    }
    if let Some(&last) = pts.last() {
        out.push(last);
    }
    out.dedup();
    out
}

/// Cumulative arc length of a polyline, m.
fn arc_lengths(pts: &[[f64; 2]]) -> Vec<f64> {
    let mut s = Vec::with_capacity(pts.len());
    let mut acc = 0.0;
    for (k, p) in pts.iter().enumerate() {
        if k > 0 {
            acc += dist(pts[k - 1], *p);
        }
        s.push(acc);
    }
    s
}

/// Length of the chord whose direction is the path's heading at a point, m.
const TANGENT_CHORD_M: f64 = 0.4;

/// The point at arc length `at` of the polyline `pts` with arc lengths `s`.
#[cfg(test)]
fn point_at(pts: &[[f64; 2]], s: &[f64], at: f64) -> [f64; 2] {
    let k = s.partition_point(|&x| x <= at).clamp(1, pts.len() - 1);
    point_in_piece(pts, s, at, k)
}

/// The point at arc length `at` on piece `k` of the polyline (`s[k - 1] <= at < s[k]`, or the
/// first or the last piece for an `at` before or beyond the ends).
fn point_in_piece(pts: &[[f64; 2]], s: &[f64], at: f64, k: usize) -> [f64; 2] {
    let span = s[k] - s[k - 1];
    let f = if span > 0.0 {
        ((at - s[k - 1]) / span).clamp(0.0, 1.0)
    } else {
        1.0
    };
    [
        pts[k - 1][0] + f * (pts[k][0] - pts[k - 1][0]),
        pts[k - 1][1] + f * (pts[k][1] - pts[k - 1][1]),
    ]
}

/// Appends poses that turn on the spot at `p` from `from_rad` to `to_rad` (both unwrapped) in
/// steps of at most `spacing_rad`, the first one excluded.
fn turn_on_spot(
    out: &mut Vec<PathPose>,
    p: [f64; 2],
    from_rad: f64,
    to_rad: f64,
    spacing_rad: f64,
) {
    let n = (((to_rad - from_rad).abs() / spacing_rad).ceil() as usize).max(1);
    for k in 1..=n {
        out.push(PathPose {
            x_m: p[0],
            y_m: p[1],
            yaw_rad: from_rad + (to_rad - from_rad) * k as f64 / n as f64,
        });
    }
}

/// The path's own headings at the points of the polyline `pts` (arc lengths `s`): the direction
/// of the chord over `TANGENT_CHORD_M` of path centred on each point, so the heading turns
/// smoothly round the corners of the inflated footprint instead of in steps at its vertices
/// (wrapped; empty for a path of less than two points or of no length).
fn chord_headings(pts: &[[f64; 2]], s: &[f64]) -> Vec<f64> {
    let n = pts.len();
    if n < 2 || s[n - 1] <= 0.0 {
        return Vec::new();
    }
    let total = s[n - 1];
    // The chord's ends only move forward along the path: each one's piece is found by walking
    // on from the previous point's, not by a search (the same piece, so the same point).
    let (mut ka, mut kb) = (0, 0);
    let piece = |k: &mut usize, at: f64| {
        while *k < n && s[*k] <= at {
            *k += 1;
        }
        (*k).clamp(1, n - 1)
    };
    (0..n)
        .map(|k| {
            let (at_a, at_b) = (
                (s[k] - 0.5 * TANGENT_CHORD_M).max(0.0),
                (s[k] + 0.5 * TANGENT_CHORD_M).min(total),
            );
            let a = point_in_piece(pts, s, at_a, piece(&mut ka, at_a));
            let b = point_in_piece(pts, s, at_b, piece(&mut kb, at_b));
            (b[1] - a[1]).atan2(b[0] - a[0])
        })
        .collect()
}

/// Headings along the walk round `pts` (arc lengths `s`, path headings `chord` from
/// [`chord_headings`]) for `kind`, from `from_rad` at the first point to a heading equivalent to
/// `to_rad` at the last (returned unwrapped).
#[allow(clippy::too_many_arguments)]
fn around_headings(
    pts: &[[f64; 2]],
    s: &[f64],
    chord: &[f64],
    kind: LegKind,
    from_rad: f64,
    to_rad: f64,
    blend_m_per_rad: f64,
    diagonal_rad: f64,
) -> Vec<f64> {
    let n = pts.len();
    let total = s[n - 1];
    if kind == LegKind::Sideways || kind == LegKind::Direct || n < 2 || total <= 0.0 {
        let end = from_rad + angle_diff(to_rad, from_rad);
        return s
            .iter()
            .map(|&si| {
                let f = if total > 0.0 { si / total } else { 1.0 };
                from_rad + f * (end - from_rad)
            })
            .collect();
    }
    let flip = match kind {
        LegKind::Backward => std::f64::consts::PI,
        LegKind::DiagonalLeft => -diagonal_rad,
        LegKind::DiagonalRight => diagonal_rad,
        _ => 0.0,
    };
    // The path's headings turned by the kind's offset, unwrapped along it, starting near
    // `from_rad`.
    let mut h = Vec::with_capacity(n);
    for &c in chord {
        let raw = c + flip;
        let reference = h.last().copied().unwrap_or(from_rad);
        h.push(reference + angle_diff(raw, reference));
    }
    let (h0, h_end) = (h[0], h[n - 1]);
    let end = h_end + angle_diff(to_rad, h_end);
    let blend_in = (blend_m_per_rad * (from_rad - h0).abs()).min(0.5 * total);
    let blend_out = (blend_m_per_rad * (end - h_end).abs()).min(0.5 * total);
    (0..n)
        .map(|k| {
            let w_in = if blend_in > 0.0 {
                (s[k] / blend_in).min(1.0)
            } else {
                1.0
            };
            let w_out = if blend_out > 0.0 {
                ((total - s[k]) / blend_out).min(1.0)
            } else {
                1.0
            };
            h[k] + (1.0 - w_in) * (from_rad - h0) + (1.0 - w_out) * (end - h_end)
        })
        .collect()
}

/// Whether a direct shift from `a` to `b` is allowed: both close, about the same heading, and the
/// straight line never closer to the car's footprint than the nearer of the two (to
/// `clearance_tolerance_m`, checked every `pose_spacing_m`).
fn direct_allowed(travel: &TravelMap, a: &Pose2, b: &Pose2, settings: &RouteSettings) -> bool {
    let (pa, pb) = (a.xy(), b.xy());
    let len = dist(pa, pb);
    if len > settings.direct_max_m
        || angle_diff(b.yaw_rad, a.yaw_rad).abs() > settings.direct_max_turn_rad
    {
        return false;
    }
    let floor = travel
        .footprint_distance_m(pa)
        .min(travel.footprint_distance_m(pb))
        - settings.clearance_tolerance_m;
    let n = ((len / settings.pose_spacing_m).ceil() as usize).max(1);
    (1..n).all(|k| {
        let f = k as f64 / n as f64;
        let p = [pa[0] + f * (pb[0] - pa[0]), pa[1] + f * (pb[1] - pa[1])];
        travel.footprint_distance_m(p) >= floor
    })
}

/// A pose prepared as an end of many legs ([`LegShapes`]): where leaving it (or approaching
/// it) along its [`way_out`] crosses the band's edge, and that point prepared for the walks
/// round the car.
#[derive(Clone, Debug)]
pub struct LegEnd {
    /// The stance (or start, or end) pose.
    pub pose: Pose2,
    /// Where the leave ends and the approach starts.
    exit: [f64; 2],
    walk: WalkEnd,
}

impl LegEnd {
    /// Prepares `pose`.
    pub fn new(travel: &TravelMap, pose: &Pose2) -> Self {
        let p = pose.xy();
        let exit = band_exit(travel, p, way_out(travel, p, pose.yaw_rad));
        Self {
            pose: *pose,
            exit,
            walk: travel.walk_end(exit),
        }
    }
}

/// The legs of every kind from one end to another, built on the parts all kinds but the direct
/// shift share: the leave, the walk round with its path headings, and the approach.
pub struct LegShapes<'a> {
    travel: &'a TravelMap,
    settings: &'a RouteSettings,
    a: &'a Pose2,
    b: &'a Pose2,
    diagonal_rad: f64,
    /// The leave's points after the stance.
    leave: Vec<[f64; 2]>,
    /// The walk round, densified, with its arc lengths and path headings.
    middle: Vec<[f64; 2]>,
    s: Vec<f64>,
    chord: Vec<f64>,
    /// The approach's points after the band's edge.
    approach: Vec<[f64; 2]>,
}

impl<'a> LegShapes<'a> {
    /// The shared parts of the legs from `a` to `b`; `diagonal_rad` is the diagonal kinds'
    /// angle between heading and path.
    pub fn new(
        travel: &'a TravelMap,
        a: &'a LegEnd,
        b: &'a LegEnd,
        settings: &'a RouteSettings,
        diagonal_rad: f64,
    ) -> Self {
        let spacing = settings.pose_spacing_m;
        let (pa, pb) = (a.pose.xy(), b.pose.xy());
        let mut leave = densify(&[pa, a.exit], spacing);
        leave.remove(0);
        let mut middle = densify(&travel.path_between(&a.walk, &b.walk), spacing);
        if middle.is_empty() {
            middle.push(a.exit);
        }
        let s = arc_lengths(&middle);
        let chord = chord_headings(&middle, &s);
        let mut approach = densify(&[b.exit, pb], spacing);
        approach.remove(0);
        Self {
            travel,
            settings,
            a: &a.pose,
            b: &b.pose,
            diagonal_rad,
            leave,
            middle,
            s,
            chord,
            approach,
        }
    }

    /// The poses of the leg of `kind`, or `None` when that kind is not allowed here (a direct
    /// shift that is too long, turns too much or comes too close to the car).
    pub fn poses(&self, kind: LegKind) -> Option<Vec<PathPose>> {
        let (a, b, settings) = (self.a, self.b, self.settings);
        let (pa, pb) = (a.xy(), b.xy());
        let mut out = vec![PathPose {
            x_m: pa[0],
            y_m: pa[1],
            yaw_rad: a.yaw_rad,
        }];
        if kind == LegKind::Direct {
            if !direct_allowed(self.travel, a, b, settings) {
                return None;
            }
            let pts = densify(&[pa, pb], settings.pose_spacing_m);
            let s = arc_lengths(&pts);
            let yaws = around_headings(&pts, &s, &[], kind, a.yaw_rad, b.yaw_rad, 0.0, 0.0);
            if pts.len() < 2 {
                turn_on_spot(&mut out, pa, a.yaw_rad, yaws[0], settings.turn_spacing_rad);
            }
            out.extend(pts.iter().zip(&yaws).skip(1).map(|(p, &y)| PathPose {
                x_m: p[0],
                y_m: p[1],
                yaw_rad: y,
            }));
            return Some(out);
        }
        // Leave at the stance's heading.
        out.extend(self.leave.iter().map(|p| PathPose {
            x_m: p[0],
            y_m: p[1],
            yaw_rad: a.yaw_rad,
        }));
        // Around, with the kind's headings.
        let middle = &self.middle;
        let yaws = around_headings(
            middle,
            &self.s,
            &self.chord,
            kind,
            a.yaw_rad,
            b.yaw_rad,
            settings.turn_blend_m_per_rad,
            self.diagonal_rad,
        );
        if middle.len() < 2 {
            let end = a.yaw_rad + angle_diff(b.yaw_rad, a.yaw_rad);
            turn_on_spot(
                &mut out,
                middle[0],
                a.yaw_rad,
                end,
                settings.turn_spacing_rad,
            );
        } else {
            out.extend(middle.iter().zip(&yaws).skip(1).map(|(p, &y)| PathPose {
                x_m: p[0],
                y_m: p[1],
                yaw_rad: y,
            }));
        }
        // Approach at the stance's heading (unwrapped to continue the walk round).
        let end_yaw = out.last().map_or(b.yaw_rad, |p| p.yaw_rad);
        out.extend(self.approach.iter().map(|p| PathPose {
            x_m: p[0],
            y_m: p[1],
            yaw_rad: end_yaw,
        }));
        out.dedup();
        Some(out)
    }
}

/// The poses of one leg of `kind` from `a` to `b`, or `None` when that kind is not allowed here
/// (a direct shift that is too long, turns too much or comes too close to the car).
/// `diagonal_rad` is the diagonal kinds' angle between heading and path.
pub fn leg_poses(
    travel: &TravelMap,
    a: &Pose2,
    b: &Pose2,
    kind: LegKind,
    settings: &RouteSettings,
    diagonal_rad: f64,
) -> Option<Vec<PathPose>> {
    let (a, b) = (LegEnd::new(travel, a), LegEnd::new(travel, b));
    LegShapes::new(travel, &a, &b, settings, diagonal_rad).poses(kind)
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::TravelDistance;
    use robot::math::{Isometry3, Vector3};
    use robot::{Geometry, PlacedShape};
    use std::f64::consts::{FRAC_PI_2, PI};

    /// A 4 x 2 m box car centred on the origin, the walk kept 0.5 m from it.
    pub(in crate::route) fn box_car() -> TravelMap {
        let car = [PlacedShape {
            pose: Isometry3::translation(0.0, 0.0, 0.7),
            geometry: Geometry::Box {
                half_extents: Vector3::new(2.0, 1.0, 0.6),
            },
        }];
        TravelMap::new(&car, 0.5, TravelDistance::AroundBody)
    }

    fn close(u: [f64; 2], v: [f64; 2]) -> bool {
        (u[0] - v[0]).abs() < 1e-9 && (u[1] - v[1]).abs() < 1e-9
    }

    #[test]
    fn way_out_is_straight_back_facing_the_car_and_out_from_it_otherwise() {
        let m = box_car();
        let beside = [0.5, -1.4];
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!(close(way_out(&m, beside, FRAC_PI_2), [0.0, -1.0]));
        assert!(close(way_out(&m, beside, -FRAC_PI_2), [0.0, -1.0]));
        assert!(close(way_out(&m, beside, 0.0), [-h, -h]));
        for k in 0..64 {
            let yaw = k as f64 * std::f64::consts::TAU / 64.0;
            let d = way_out(&m, beside, yaw);
            assert!((d[0].hypot(d[1]) - 1.0).abs() < 1e-12);
            assert!(d[1] <= -h + 1e-12, "yaw {yaw}: {d:?}");
        }
        let none = TravelMap::new(&[], 0.5, TravelDistance::AroundBody);
        assert!(close(way_out(&none, beside, 0.0), [-1.0, 0.0]));
    }

    #[test]
    fn a_leg_from_one_side_to_the_other_leaves_walks_round_and_approaches_at_the_headings() {
        let m = box_car();
        let settings = RouteSettings::default();
        // Stances 0.3 m beside the long sides, facing the car.
        let a = Pose2::new(0.5, -1.3, FRAC_PI_2);
        let b = Pose2::new(-0.5, 1.3, -FRAC_PI_2);
        for kind in [
            LegKind::Forward,
            LegKind::Backward,
            LegKind::Sideways,
            LegKind::DiagonalLeft,
            LegKind::DiagonalRight,
        ] {
            let poses = leg_poses(&m, &a, &b, kind, &settings, 0.46).expect("always allowed");
            let first = poses[0];
            let last = *poses.last().unwrap();
            assert!(close([first.x_m, first.y_m], a.xy()));
            assert!(close([last.x_m, last.y_m], b.xy()));
            assert_eq!(first.yaw_rad, a.yaw_rad);
            assert!(angle_diff(last.yaw_rad, b.yaw_rad).abs() < 1e-9, "{kind:?}");
            for w in poses.windows(2) {
                // Poses are dense, and inside the band the heading does not change.
                let step = (w[1].x_m - w[0].x_m).hypot(w[1].y_m - w[0].y_m);
                assert!(step <= settings.pose_spacing_m + 1e-9);
                let inside = m.inside_obstacle([w[0].x_m, w[0].y_m])
                    && m.inside_obstacle([w[1].x_m, w[1].y_m]);
                if inside {
                    assert!((w[1].yaw_rad - w[0].yaw_rad).abs() < 1e-12, "{kind:?}");
                }
                // Never through the car.
                assert!(m.footprint_distance_m([w[1].x_m, w[1].y_m]) >= 0.3 - 1e-6);
            }
            if kind == LegKind::Forward {
                // Somewhere on the long side of the walk the robot faces along the path.
                let mid = poses[poses.len() / 2];
                let along = poses[poses.len() / 2 + 1];
                let heading = (along.y_m - mid.y_m).atan2(along.x_m - mid.x_m);
                assert!(angle_diff(mid.yaw_rad, heading).abs() < 0.3);
            }
        }
    }

    #[test]
    fn chord_headings_are_those_of_a_search_for_each_chord_end() {
        // A walk round the box car, densified as a leg's, with a duplicate point.
        let m = box_car();
        let mut pts = densify(&m.path([0.5, -1.6], [-0.5, 1.6]), 0.05);
        pts.insert(3, pts[3]);
        let s = arc_lengths(&pts);
        let total = s[s.len() - 1];
        let searched: Vec<f64> = (0..pts.len())
            .map(|k| {
                let a = point_at(&pts, &s, (s[k] - 0.5 * TANGENT_CHORD_M).max(0.0));
                let b = point_at(&pts, &s, (s[k] + 0.5 * TANGENT_CHORD_M).min(total));
                (b[1] - a[1]).atan2(b[0] - a[0])
            })
            .collect();
        let walked = chord_headings(&pts, &s);
        assert!(pts.len() > 50);
        assert_eq!(
            walked.iter().map(|h| h.to_bits()).collect::<Vec<_>>(),
            searched.iter().map(|h| h.to_bits()).collect::<Vec<_>>()
        );
    }

    #[test]
    fn a_direct_shift_is_only_for_close_stances_that_keep_away_from_the_car() {
        let m = box_car();
        let settings = RouteSettings::default();
        let a = Pose2::new(0.0, -1.3, FRAC_PI_2);
        // Along the side at the same distance: allowed.
        let b = Pose2::new(1.0, -1.3, FRAC_PI_2 + 0.1);
        let p = leg_poses(&m, &a, &b, LegKind::Direct, &settings, 0.46).expect("allowed");
        assert!(p.iter().all(|q| (q.y_m + 1.3).abs() < 1e-9));
        // Round the corner (the line cuts closer to the car), turning too much, or too far.
        let round = Pose2::new(2.3, -0.5, PI);
        assert!(leg_poses(&m, &a, &round, LegKind::Direct, &settings, 0.46).is_none());
        let turned = Pose2::new(0.5, -1.3, 0.0);
        assert!(leg_poses(&m, &a, &turned, LegKind::Direct, &settings, 0.46).is_none());
        let far = Pose2::new(-1.9, -1.3, FRAC_PI_2);
        assert!(leg_poses(&m, &a, &far, LegKind::Direct, &settings, 0.46).is_none());
        // In place: a turn on the spot.
        let spin = Pose2::new(0.0, -1.3, FRAC_PI_2 + 0.2);
        let p = leg_poses(&m, &a, &spin, LegKind::Direct, &settings, 0.46).expect("allowed");
        assert!(p.len() >= 2 && p.iter().all(|q| q.x_m == 0.0));
        assert!((p.last().unwrap().yaw_rad - spin.yaw_rad).abs() < 1e-12);
    }
}
