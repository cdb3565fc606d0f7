//! Travel cost `d_ij` between stances: the shortest walk around the vehicle footprint (its 2-D
//! convex hull inflated by the robot's half width plus a margin), or the paper's straight line.
//!
//! The footprint is convex, so the shortest path between two points outside it is either the
//! straight segment or tangent - boundary arc - tangent; a stance that lies inside the inflated
//! band first steps straight out to the band's nearest edge (an access spur).

use crate::settings::TravelDistance;
use robot::math::{Point3, Vector3};
use robot::{Geometry, PlacedShape};
use serde::Serialize;

const EPS: f64 = 1e-9;

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Distance from `p` to the closed polygon `ring` and its nearest boundary point, m (infinite
/// and `p` for an empty ring).
fn nearest_on_ring(ring: &[[f64; 2]], p: [f64; 2]) -> (f64, [f64; 2]) {
    let n = ring.len();
    let mut best = (f64::INFINITY, p);
    for k in 0..n {
        let (a, b) = (ring[k], ring[(k + 1) % n]);
        let t = crate::region::segment_parameter(p, &[a, b]);
        let q = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
        let d = dist(p, q);
        if d < best.0 {
            best = (d, q);
        }
    }
    best
}

/// Convex hull (counter-clockwise, no repeated point) of a point set (Andrew's monotone chain).
pub fn convex_hull(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut p: Vec<[f64; 2]> = points
        .iter()
        .copied()
        .filter(|q| q[0].is_finite() && q[1].is_finite())
        .collect();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let mut lower: Vec<[f64; 2]> = Vec::new();
    for &q in &p {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], q) <= 0.0 {
            lower.pop();
        }
        lower.push(q);
    }
    let mut upper: Vec<[f64; 2]> = Vec::new();
    for &q in p.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], q) <= 0.0 {
            upper.pop();
        }
        upper.push(q);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

fn circle_points(c: [f64; 2], r: f64, k: usize, out: &mut Vec<[f64; 2]>) {
    for s in 0..k {
        let a = std::f64::consts::TAU * s as f64 / k as f64;
        out.push([c[0] + r * a.cos(), c[1] + r * a.sin()]);
    }
}

/// The vehicle's ground footprint: convex hull of every primitive projected on the ground.
pub fn vehicle_footprint(vehicle: &[PlacedShape]) -> Vec<[f64; 2]> {
    let mut pts = Vec::new();
    for s in vehicle {
        let p = |v: Vector3<f64>| {
            let w = s.pose * Point3::from(v);
            [w.x, w.y]
        };
        match &s.geometry {
            Geometry::Box { half_extents: h } => {
                for sx in [-1.0, 1.0] {
                    for sy in [-1.0, 1.0] {
                        for sz in [-1.0, 1.0] {
                            pts.push(p(Vector3::new(sx * h.x, sy * h.y, sz * h.z)));
                        }
                    }
                }
            }
            Geometry::Sphere { radius } => {
                circle_points(p(Vector3::zeros()), *radius, 32, &mut pts)
            }
            Geometry::Cylinder {
                radius,
                half_length,
            } => {
                // The rims of both end disks (circles about the shape's z axis), projected.
                for sz in [-1.0, 1.0] {
                    for k in 0..32 {
                        let a = std::f64::consts::TAU * k as f64 / 32.0;
                        // Circumscribed 32-gon so the hull contains the true rim.
                        let r = radius / (std::f64::consts::PI / 32.0).cos();
                        pts.push(p(Vector3::new(r * a.cos(), r * a.sin(), sz * half_length)));
                    }
                }
            }
            Geometry::Capsule {
                radius,
                half_length,
            } => {
                // The end spheres project to disks.
                for sz in [-1.0, 1.0] {
                    let c = p(Vector3::new(0.0, 0.0, sz * half_length));
                    circle_points(
                        c,
                        *radius / (std::f64::consts::PI / 32.0).cos(),
                        32,
                        &mut pts,
                    );
                }
            }
            Geometry::TriMesh { vertices, .. } => {
                for v in vertices {
                    pts.push(p(Vector3::new(v[0], v[1], v[2])));
                }
            }
        }
    }
    convex_hull(&pts)
}

/// Minkowski sum of a convex polygon with a disk of radius `r_m`, by a circumscribed 32-gon
/// around each vertex (so the result contains the exact inflated shape).
pub fn inflate_convex(poly: &[[f64; 2]], r_m: f64) -> Vec<[f64; 2]> {
    if r_m <= 0.0 {
        return poly.to_vec();
    }
    let k = 32;
    let rr = r_m / (std::f64::consts::PI / k as f64).cos();
    let mut pts = Vec::with_capacity(poly.len() * k);
    for &v in poly {
        circle_points(v, rr, k, &mut pts);
    }
    convex_hull(&pts)
}

/// Shortest-walk distances and paths around a convex obstacle.
#[derive(Clone, Debug, Serialize)]
pub struct TravelMap {
    /// How distances are measured.
    pub mode: TravelDistance,
    /// The raw vehicle footprint (convex, counter-clockwise), m.
    pub footprint: Vec<[f64; 2]>,
    /// The inflated footprint the walk must stay out of (convex, counter-clockwise), m.
    pub obstacle: Vec<[f64; 2]>,
    #[serde(skip)]
    perimeter_prefix: Vec<f64>,
    /// Length of each edge of `obstacle` (from vertex `k` to `k + 1`), m.
    #[serde(skip)]
    edge_m: Vec<f64>,
}

/// One end of many walks ([`TravelMap::walk_end`]): the point, where it meets the inflated
/// footprint's boundary when it lies inside, and the obstacle vertices seen from there, so that
/// the walks between `m` such ends cost `O(m)` visibility tests instead of `O(m^2)`.
#[derive(Clone, Debug)]
pub struct WalkEnd {
    point: [f64; 2],
    /// The nearest boundary point when `point` is inside the inflated footprint, else `point`.
    outer: [f64; 2],
    spur: bool,
    /// The obstacle vertices the segment from `outer` to them keeps out of the footprint, with
    /// their distances from `outer` (the walk's first tangent when this end is its start).
    leaving: Vec<(usize, f64)>,
    /// The vertices the segment from them to `outer` keeps out, with their distances to
    /// `outer` (the last tangent when this end is the walk's goal).
    arriving: Vec<(usize, f64)>,
}

impl WalkEnd {
    /// The point itself, m.
    pub fn point(&self) -> [f64; 2] {
        self.point
    }
}

impl TravelMap {
    /// Builds the map for a vehicle, an inflation radius and a mode.
    pub fn new(vehicle: &[PlacedShape], inflation_m: f64, mode: TravelDistance) -> Self {
        let footprint = vehicle_footprint(vehicle);
        let obstacle = if footprint.len() >= 3 {
            inflate_convex(&footprint, inflation_m)
        } else {
            Vec::new()
        };
        let n = obstacle.len();
        let mut perimeter_prefix = vec![0.0; n + 1];
        for k in 0..n {
            perimeter_prefix[k + 1] =
                perimeter_prefix[k] + dist(obstacle[k], obstacle[(k + 1) % n]);
        }
        let edge_m = (0..n)
            .map(|k| dist(obstacle[k], obstacle[(k + 1) % n]))
            .collect();
        Self {
            mode,
            footprint,
            obstacle,
            perimeter_prefix,
            edge_m,
        }
    }

    /// Whether `p` lies strictly inside the inflated footprint.
    pub fn inside_obstacle(&self, p: [f64; 2]) -> bool {
        let n = self.obstacle.len();
        n >= 3 && (0..n).all(|k| cross(self.obstacle[k], self.obstacle[(k + 1) % n], p) > EPS)
    }

    /// Whether the segment `a`-`b` passes through the inflated footprint's interior.
    pub fn segment_blocked(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        let n = self.obstacle.len();
        if n < 3 {
            return false;
        }
        // Cyrus-Beck: the part of the segment strictly inside every edge's half-plane.
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let tol = 1e-7;
        for k in 0..n {
            let v = self.obstacle[k];
            let w = self.obstacle[(k + 1) % n];
            let f0 = cross(v, w, a) - tol * self.edge_m[k];
            let f1 = cross(v, w, b) - tol * self.edge_m[k];
            let df = f1 - f0;
            if df.abs() < 1e-15 {
                if f0 <= 0.0 {
                    return false;
                }
            } else {
                let t = -f0 / df;
                if df > 0.0 {
                    t0 = t0.max(t);
                } else {
                    t1 = t1.min(t);
                }
            }
            if t0 >= t1 {
                return false;
            }
        }
        (t1 - t0) * dist(a, b) > 1e-6
    }

    /// Nearest point of the inflated footprint's boundary to `p`.
    fn nearest_on_boundary(&self, p: [f64; 2]) -> [f64; 2] {
        nearest_on_ring(&self.obstacle, p).1
    }

    /// Boundary arc length between obstacle vertices `u` and `w`, the shorter way, and its
    /// direction (+1 counter-clockwise).
    fn arc(&self, u: usize, w: usize) -> (f64, i32) {
        let total = self.perimeter_prefix[self.obstacle.len()];
        let fwd = if w >= u {
            self.perimeter_prefix[w] - self.perimeter_prefix[u]
        } else {
            total - (self.perimeter_prefix[u] - self.perimeter_prefix[w])
        };
        if fwd <= total - fwd {
            (fwd, 1)
        } else {
            (total - fwd, -1)
        }
    }

    /// Where a walk from or to `p` meets the inflated footprint's boundary: `p`, or its nearest
    /// boundary point when it lies inside (the walk's access spur).
    fn outer_point(&self, p: [f64; 2]) -> (bool, [f64; 2]) {
        if self.inside_obstacle(p) {
            (true, self.nearest_on_boundary(p))
        } else {
            (false, p)
        }
    }

    /// `p` prepared as the end of many walks ([`TravelMap::path_between`]).
    pub fn walk_end(&self, p: [f64; 2]) -> WalkEnd {
        let (spur, outer) = self.outer_point(p);
        let n = self.obstacle.len();
        let (mut leaving, mut arriving) = (Vec::new(), Vec::new());
        if self.mode == TravelDistance::AroundBody && n >= 3 {
            for (k, &v) in self.obstacle.iter().enumerate() {
                if !self.segment_blocked(outer, v) {
                    leaving.push((k, dist(outer, v)));
                }
                if !self.segment_blocked(v, outer) {
                    arriving.push((k, dist(v, outer)));
                }
            }
        }
        WalkEnd {
            point: p,
            outer,
            spur,
            leaving,
            arriving,
        }
    }

    /// The walk from `a` to `b` as a polyline, m.
    pub fn path(&self, a: [f64; 2], b: [f64; 2]) -> Vec<[f64; 2]> {
        if self.straight(a, b) {
            return vec![a, b];
        }
        self.path_between(&self.walk_end(a), &self.walk_end(b))
    }

    /// The walk between two prepared ends ([`TravelMap::walk_end`]), as [`TravelMap::path`]
    /// gives it for their points, m.
    pub fn path_between(&self, a: &WalkEnd, b: &WalkEnd) -> Vec<[f64; 2]> {
        if self.straight(a.point, b.point) {
            return vec![a.point, b.point];
        }
        self.walk_around(a, b)
    }

    /// Whether the walk from `a` to `b` is the straight segment.
    fn straight(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        self.mode == TravelDistance::StraightLine
            || self.obstacle.len() < 3
            || !self.segment_blocked(a, b)
    }

    /// The walk round from `a` to `b`: the spurs, and between the outer points the straight
    /// segment or the shortest tangent - boundary arc - tangent.
    fn walk_around(&self, a: &WalkEnd, b: &WalkEnd) -> Vec<[f64; 2]> {
        let (a2, b2) = (a.outer, b.outer);
        let mut head = vec![a.point];
        let mut tail = vec![b.point];
        if a.spur {
            head.push(a2);
        }
        if b.spur {
            tail.push(b2);
        }
        let mid = if self.segment_blocked(a2, b2) {
            let n = self.obstacle.len();
            let mut best = (f64::INFINITY, 0, 0, 1);
            for &(u, du) in &a.leaving {
                for &(w, dw) in &b.arriving {
                    let (arc, dir) = self.arc(u, w);
                    let d = du + arc + dw;
                    if d < best.0 {
                        best = (d, u, w, dir);
                    }
                }
            }
            let (_, u, w, dir) = best;
            let mut pts = vec![self.obstacle[u]];
            let mut k = u;
            while k != w {
                k = if dir > 0 {
                    (k + 1) % n
                } else {
                    (k + n - 1) % n
                };
                pts.push(self.obstacle[k]);
            }
            pts
        } else {
            Vec::new()
        };
        head.extend(mid);
        tail.reverse();
        head.extend(tail);
        head.dedup();
        head
    }

    /// Length of the walk from `a` to `b`, m.
    pub fn distance_m(&self, a: [f64; 2], b: [f64; 2]) -> f64 {
        self.path(a, b).windows(2).map(|w| dist(w[0], w[1])).sum()
    }

    /// Length of the walk between two prepared ends, m (as [`TravelMap::distance_m`]).
    pub fn distance_between_m(&self, a: &WalkEnd, b: &WalkEnd) -> f64 {
        self.path_between(a, b)
            .windows(2)
            .map(|w| dist(w[0], w[1]))
            .sum()
    }

    /// Heading that faces the raw footprint from outside at its boundary point nearest to `p`
    /// (the inward normal of the nearest edge), rad; `None` without a footprint.
    pub fn facing_footprint_rad(&self, p: [f64; 2]) -> Option<f64> {
        let n = self.footprint.len();
        if n < 3 {
            return None;
        }
        let mut best = (f64::INFINITY, 0.0);
        for k in 0..n {
            let a = self.footprint[k];
            let b = self.footprint[(k + 1) % n];
            let d = crate::region::segment_distance(p, &[a, b]);
            if d < best.0 {
                // Counter-clockwise polygon: the inward normal is the edge turned left.
                best = (d, (b[0] - a[0]).atan2(-(b[1] - a[1])));
            }
        }
        Some(best.1)
    }

    /// Unit vector pointing away from the raw footprint at `p`: from the footprint's boundary
    /// point nearest to `p` towards `p` (the outward normal of the nearest edge, or the
    /// direction from the nearest corner). The way to back off from the car, or to approach a
    /// stance from, whichever way the robot faces there. `None` without a footprint, or when
    /// `p` is on or inside it.
    pub fn away_from_footprint(&self, p: [f64; 2]) -> Option<[f64; 2]> {
        if self.footprint.len() < 3 || self.inside_footprint(p) {
            return None;
        }
        let (d, q) = nearest_on_ring(&self.footprint, p);
        (d > EPS).then(|| [(p[0] - q[0]) / d, (p[1] - q[1]) / d])
    }

    /// Distance from `p` to the raw footprint, m (0 on or inside it; infinite without one).
    pub fn footprint_distance_m(&self, p: [f64; 2]) -> f64 {
        if self.footprint.len() < 3 {
            f64::INFINITY
        } else if self.inside_footprint(p) {
            0.0
        } else {
            nearest_on_ring(&self.footprint, p).0
        }
    }

    /// Whether `p` lies strictly inside the raw footprint (which has at least 3 corners).
    fn inside_footprint(&self, p: [f64; 2]) -> bool {
        let f = &self.footprint;
        let n = f.len();
        (0..n).all(|k| cross(f[k], f[(k + 1) % n], p) > 0.0)
    }

    /// Principal axis of the footprint (heading of its longest extent), rad.
    pub fn principal_axis_rad(&self) -> f64 {
        let n = self.footprint.len();
        if n < 2 {
            return 0.0;
        }
        let c = self
            .footprint
            .iter()
            .fold([0.0, 0.0], |s, p| [s[0] + p[0], s[1] + p[1]]);
        let c = [c[0] / n as f64, c[1] / n as f64];
        let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
        for p in &self.footprint {
            let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
            sxx += dx * dx;
            sxy += dx * dy;
            syy += dy * dy;
        }
        0.5 * (2.0 * sxy).atan2(sxx - syy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use robot::math::Isometry3;

    fn car() -> Vec<PlacedShape> {
        vec![PlacedShape {
            pose: Isometry3::translation(0.0, 0.0, 0.7),
            geometry: Geometry::Box {
                half_extents: Vector3::new(2.0, 1.0, 0.6),
            },
        }]
    }

    #[test]
    fn hull_of_a_box_is_its_rectangle() {
        let f = vehicle_footprint(&car());
        assert_eq!(f.len(), 4);
        let inflated = inflate_convex(&f, 0.5);
        // Contains the exact Minkowski sum: the side midpoints at 0.5 m out.
        let m = TravelMap::new(&car(), 0.5, TravelDistance::AroundBody);
        assert!(m.inside_obstacle([2.49, 0.0]));
        assert!(!m.inside_obstacle([2.53, 0.0]));
        assert!(inflated.len() > 8);
    }

    #[test]
    fn away_from_footprint_is_the_outward_normal_or_the_corner_direction() {
        let m = TravelMap::new(&car(), 0.4, TravelDistance::AroundBody);
        let close = |u: Option<[f64; 2]>, v: [f64; 2]| {
            let u = u.expect("outside the footprint");
            (u[0] - v[0]).abs() < 1e-9 && (u[1] - v[1]).abs() < 1e-9
        };
        // Beside the long sides and the ends: the edge normals.
        assert!(close(m.away_from_footprint([0.5, -1.6]), [0.0, -1.0]));
        assert!(close(m.away_from_footprint([-0.3, 1.2]), [0.0, 1.0]));
        assert!(close(m.away_from_footprint([2.7, 0.4]), [1.0, 0.0]));
        // Off a corner: from the corner, whichever way the point lies.
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!(close(m.away_from_footprint([2.5, -1.5]), [h, -h]));
        // On or inside the footprint there is no way out.
        assert!(m.away_from_footprint([0.0, 0.0]).is_none());
        assert!(m.away_from_footprint([2.0, 0.3]).is_none());
        assert!(
            TravelMap::new(&[], 0.4, TravelDistance::AroundBody)
                .away_from_footprint([5.0, 5.0])
                .is_none()
        );
    }

    #[test]
    fn footprint_distance_is_to_the_nearest_edge_or_corner() {
        let m = TravelMap::new(&car(), 0.4, TravelDistance::AroundBody);
        assert!((m.footprint_distance_m([0.5, -1.6]) - 0.6).abs() < 1e-12);
        assert!((m.footprint_distance_m([2.3, 0.2]) - 0.3).abs() < 1e-12);
        assert!((m.footprint_distance_m([2.3, 1.4]) - 0.5).abs() < 1e-12);
        assert_eq!(m.footprint_distance_m([0.0, 0.5]), 0.0);
        let none = TravelMap::new(&[], 0.4, TravelDistance::AroundBody);
        assert_eq!(none.footprint_distance_m([0.0, 0.0]), f64::INFINITY);
    }

    #[test]
    fn walk_goes_around_and_is_longer_than_the_straight_line() {
        let m = TravelMap::new(&car(), 0.4, TravelDistance::AroundBody);
        let a = [-3.0, 0.0];
        let b = [3.0, 0.0];
        let d = m.distance_m(a, b);
        // Around a 4.8 x 2.8 rounded rectangle: at least the straight 6 m plus the detour.
        assert!(d > 6.5, "{d}");
        let path = m.path(a, b);
        for w in path.windows(2) {
            assert!(!m.segment_blocked(w[0], w[1]));
        }
        // Unblocked pairs are straight.
        assert!((m.distance_m([-3.0, 2.0], [3.0, 2.0]) - 6.0).abs() < 1e-12);
        let s = TravelMap::new(&car(), 0.4, TravelDistance::StraightLine);
        assert!((s.distance_m(a, b) - 6.0).abs() < 1e-12);
    }

    #[test]
    fn stances_inside_the_band_step_out_first() {
        let m = TravelMap::new(&car(), 0.4, TravelDistance::AroundBody);
        let a = [0.0, 1.2];
        let b = [0.0, -1.2];
        assert!(m.inside_obstacle(a));
        let path = m.path(a, b);
        assert!(path[1][0].abs() < 1e-9 && path[1][1] >= 1.4, "{path:?}");
        for w in path[1..path.len() - 1].windows(2) {
            assert!(!m.segment_blocked(w[0], w[1]));
        }
        let d = m.distance_m(a, b);
        assert!(d > 2.0 * 2.0 + 2.8 - 1e-9, "{d}");
    }

    /// The walk as it was computed before walk ends: every obstacle vertex tested for sight
    /// from both outer points on each call.
    fn path_reference(m: &TravelMap, a: [f64; 2], b: [f64; 2]) -> Vec<[f64; 2]> {
        if m.mode == TravelDistance::StraightLine
            || m.obstacle.len() < 3
            || !m.segment_blocked(a, b)
        {
            return vec![a, b];
        }
        let (mut head, mut tail) = (vec![a], vec![b]);
        let a2 = if m.inside_obstacle(a) {
            head.push(m.nearest_on_boundary(a));
            m.nearest_on_boundary(a)
        } else {
            a
        };
        let b2 = if m.inside_obstacle(b) {
            tail.push(m.nearest_on_boundary(b));
            m.nearest_on_boundary(b)
        } else {
            b
        };
        if m.segment_blocked(a2, b2) {
            let n = m.obstacle.len();
            let va: Vec<usize> = (0..n)
                .filter(|&k| !m.segment_blocked(a2, m.obstacle[k]))
                .collect();
            let vb: Vec<usize> = (0..n)
                .filter(|&k| !m.segment_blocked(m.obstacle[k], b2))
                .collect();
            let mut best = (f64::INFINITY, 0, 0, 1);
            for &u in &va {
                for &w in &vb {
                    let (arc, dir) = m.arc(u, w);
                    let d = dist(a2, m.obstacle[u]) + arc + dist(m.obstacle[w], b2);
                    if d < best.0 {
                        best = (d, u, w, dir);
                    }
                }
            }
            let (_, u, w, dir) = best;
            let mut k = u;
            head.push(m.obstacle[u]);
            while k != w {
                k = if dir > 0 {
                    (k + 1) % n
                } else {
                    (k + n - 1) % n
                };
                head.push(m.obstacle[k]);
            }
        }
        tail.reverse();
        head.extend(tail);
        head.dedup();
        head
    }

    #[test]
    fn walks_between_prepared_ends_are_the_reference_walks_bit_for_bit() {
        let m = TravelMap::new(&car(), 0.4, TravelDistance::AroundBody);
        // A grid round the car, inside the band and beyond it, and points on the car's axes.
        let mut points: Vec<[f64; 2]> = Vec::new();
        for i in 0..13 {
            for j in 0..9 {
                points.push([-3.3 + 0.55 * i as f64, -2.2 + 0.55 * j as f64]);
            }
        }
        points.extend([[0.0, 1.2], [0.0, -1.2], [2.3, 0.0], [-2.3, 0.1]]);
        let ends: Vec<WalkEnd> = points.iter().map(|&p| m.walk_end(p)).collect();
        let mut round = 0;
        for (a, ea) in points.iter().zip(&ends) {
            for (b, eb) in points.iter().zip(&ends) {
                let reference = path_reference(&m, *a, *b);
                round += usize::from(reference.len() > 2);
                assert_eq!(m.path_between(ea, eb), reference, "{a:?} to {b:?}");
                assert_eq!(m.path(*a, *b), reference);
                let length: f64 = reference.windows(2).map(|w| dist(w[0], w[1])).sum();
                assert_eq!(m.distance_between_m(ea, eb).to_bits(), length.to_bits());
            }
        }
        assert!(round > 1000, "{round} walks round the car");
    }

    #[test]
    fn principal_axis_of_a_long_box_is_x() {
        let m = TravelMap::new(&car(), 0.4, TravelDistance::AroundBody);
        assert!(m.principal_axis_rad().abs() < 1e-9);
    }
}
