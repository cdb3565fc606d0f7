//! Tolerance circles (paper section III.B): the largest inscribed circle of each overlap piece,
//! found by a pole-of-inaccessibility search (the quadtree search of Garcia-Castellanos and
//! Lombardo 2007, as in mapbox/polylabel) on the piece's contour; only circles with a radius of
//! at least the minimum tolerance become candidate stances `S`.

use crate::region::EdgePolygon;
use serde::Serialize;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Where a candidate stance came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CandidateOrigin {
    /// The inscribed circle of a piece of the arrangement (its overlap region).
    Piece,
    /// The inscribed circle of one target's whole region (the naive baseline's stance).
    Region,
}

/// A candidate stance: a tolerance circle and the targets reachable from anywhere inside it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Candidate {
    /// Centre `(x, y)` in the world, m.
    pub centre_m: [f64; 2],
    /// Base heading while standing here, rad.
    pub yaw_rad: f64,
    /// Tolerance radius, m.
    pub radius_m: f64,
    /// Heading group.
    pub group: usize,
    /// Targets served (indices, sorted), each verified by exact IK + collision at the centre.
    pub targets: Vec<usize>,
    /// Arm angles reaching each served target from the centre, rad (same order as `targets`).
    pub arm_q_rad: Vec<Vec<f64>>,
    /// In an overlapped region (serves two targets or more): earns the bonus `lambda`.
    pub in_overlap: bool,
    /// Where it came from.
    pub origin: CandidateOrigin,
}

#[derive(Clone, Copy, Debug)]
struct Cell {
    c: [f64; 2],
    h: f64,
    d: f64,
    max: f64,
}

impl Cell {
    fn new(c: [f64; 2], h: f64, poly: &EdgePolygon) -> Self {
        let d = poly.signed_distance(c);
        Self {
            c,
            h,
            d,
            max: d + h * std::f64::consts::SQRT_2,
        }
    }
}

impl PartialEq for Cell {
    fn eq(&self, o: &Self) -> bool {
        self.max == o.max
    }
}
impl Eq for Cell {}
impl PartialOrd for Cell {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Cell {
    fn cmp(&self, o: &Self) -> Ordering {
        self.max.total_cmp(&o.max)
    }
}

/// The largest inscribed circle of a polygon, to `precision_m`: `(centre, radius)`, or `None`
/// for an empty or degenerate polygon.
pub fn pole_of_inaccessibility(poly: &EdgePolygon, precision_m: f64) -> Option<([f64; 2], f64)> {
    let (lo, hi) = poly.bounds()?;
    let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
    let size = w.min(h);
    if size <= 0.0 || !size.is_finite() {
        return None;
    }
    let half = 0.5 * size;
    let mut heap = BinaryHeap::new();
    let mut x = lo[0];
    while x < hi[0] {
        let mut y = lo[1];
        while y < hi[1] {
            heap.push(Cell::new([x + half, y + half], half, poly));
            y += size;
        }
        x += size;
    }
    let mut best = Cell::new([lo[0] + 0.5 * w, lo[1] + 0.5 * h], 0.0, poly);
    let mut evaluations = 0usize;
    while let Some(cell) = heap.pop() {
        if cell.d > best.d {
            best = cell;
        }
        if cell.max - best.d <= precision_m || evaluations > 200_000 {
            continue;
        }
        let q = 0.5 * cell.h;
        for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
            heap.push(Cell::new([cell.c[0] + sx * q, cell.c[1] + sy * q], q, poly));
            evaluations += 1;
        }
    }
    (best.d > 0.0).then_some((best.c, best.d))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::region::{CellMask, Lattice};

    #[test]
    fn square_pole_is_its_centre() {
        let mut m = CellMask::empty(Lattice::new(0.1));
        for i in 0..10 {
            for j in 0..10 {
                m.insert(i, j);
            }
        }
        let (c, r) = pole_of_inaccessibility(&EdgePolygon::of_mask(&m), 1e-4).unwrap();
        assert!(
            (c[0] - 0.45).abs() < 1e-3 && (c[1] - 0.45).abs() < 1e-3,
            "{c:?}"
        );
        assert!((r - 0.5).abs() < 1e-3);
    }

    #[test]
    fn l_shape_pole_sits_in_the_thick_part() {
        // A 10x4 bar plus a 4x10 bar: the widest spot is in the corner square, radius near 0.2-0.3.
        let mut m = CellMask::empty(Lattice::new(0.1));
        for i in 0..10 {
            for j in 0..4 {
                m.insert(i, j);
                m.insert(j, i);
            }
        }
        let poly = EdgePolygon::of_mask(&m);
        let (c, r) = pole_of_inaccessibility(&poly, 1e-4).unwrap();
        assert!(poly.contains(c));
        assert!(r >= 0.2 - 1e-3, "{r}");
        // No point of the polygon is farther inside.
        for i in 0..10 {
            for j in 0..10 {
                let p = [i as f64 * 0.1, j as f64 * 0.1];
                assert!(poly.signed_distance(p) <= r + 1e-3);
            }
        }
    }

    #[test]
    fn empty_polygon_has_no_pole() {
        assert!(pole_of_inaccessibility(&EdgePolygon { edges: vec![] }, 1e-3).is_none());
    }
}
