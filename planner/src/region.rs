//! Feasible base regions as cell masks on a world-aligned lattice, their contours (the region
//! polygons), point queries on those polygons, and area IoU between two masks.

use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};

pub use robot::planar::{Segment, segment_distance, segment_distance_squared, segment_parameter};

/// A square lattice of base cells: cell `(i, j)` is centred at `(i * cell_m, j * cell_m)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Lattice {
    /// Cell size, m.
    pub cell_m: f64,
}

impl Lattice {
    /// A lattice of cell size `cell_m`.
    pub fn new(cell_m: f64) -> Self {
        Self { cell_m }
    }

    /// The cell containing point `p`.
    pub fn index_of(&self, p: [f64; 2]) -> (i32, i32) {
        (
            (p[0] / self.cell_m).round() as i32,
            (p[1] / self.cell_m).round() as i32,
        )
    }

    /// Centre of cell `(i, j)`, m.
    pub fn centre(&self, i: i32, j: i32) -> [f64; 2] {
        [f64::from(i) * self.cell_m, f64::from(j) * self.cell_m]
    }
}

/// A set of lattice cells.
#[derive(Clone, Debug, PartialEq)]
pub struct CellMask {
    /// The lattice.
    pub lattice: Lattice,
    cells: BTreeSet<(i32, i32)>,
}

impl CellMask {
    /// An empty mask.
    pub fn empty(lattice: Lattice) -> Self {
        Self {
            lattice,
            cells: BTreeSet::new(),
        }
    }

    /// Adds cell `(i, j)`.
    pub fn insert(&mut self, i: i32, j: i32) {
        self.cells.insert((i, j));
    }

    /// Whether cell `(i, j)` is in the mask.
    pub fn contains(&self, i: i32, j: i32) -> bool {
        self.cells.contains(&(i, j))
    }

    /// Whether point `p` lies in a cell of the mask.
    pub fn contains_point(&self, p: [f64; 2]) -> bool {
        let (i, j) = self.lattice.index_of(p);
        self.contains(i, j)
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether the mask is empty.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// The cells in (i, j) order.
    pub fn cells(&self) -> impl Iterator<Item = (i32, i32)> + '_ {
        self.cells.iter().copied()
    }

    /// Area, m^2.
    pub fn area_m2(&self) -> f64 {
        self.cells.len() as f64 * self.lattice.cell_m * self.lattice.cell_m
    }

    /// Boundary edges of the union of cells, oriented with the region on the left (outer
    /// boundaries counter-clockwise, holes clockwise).
    pub fn boundary_edges(&self) -> Vec<Segment> {
        let h = 0.5 * self.lattice.cell_m;
        let mut out = Vec::new();
        for &(i, j) in &self.cells {
            let [x, y] = self.lattice.centre(i, j);
            let (x0, x1, y0, y1) = (x - h, x + h, y - h, y + h);
            if !self.contains(i, j - 1) {
                out.push([[x0, y0], [x1, y0]]);
            }
            if !self.contains(i + 1, j) {
                out.push([[x1, y0], [x1, y1]]);
            }
            if !self.contains(i, j + 1) {
                out.push([[x1, y1], [x0, y1]]);
            }
            if !self.contains(i - 1, j) {
                out.push([[x0, y1], [x0, y0]]);
            }
        }
        out
    }

    /// The contour as closed rings (first vertex not repeated), collinear vertices removed.
    pub fn rings(&self) -> Vec<Vec<[f64; 2]>> {
        // Work on integer corner coordinates (2 * index +- 1) to link edges exactly.
        let mut next: BTreeMap<(i32, i32), Vec<(i32, i32)>> = BTreeMap::new();
        for &(i, j) in &self.cells {
            let (x0, x1, y0, y1) = (2 * i - 1, 2 * i + 1, 2 * j - 1, 2 * j + 1);
            if !self.contains(i, j - 1) {
                next.entry((x0, y0)).or_default().push((x1, y0));
            }
            if !self.contains(i + 1, j) {
                next.entry((x1, y0)).or_default().push((x1, y1));
            }
            if !self.contains(i, j + 1) {
                next.entry((x1, y1)).or_default().push((x0, y1));
            }
            if !self.contains(i - 1, j) {
                next.entry((x0, y1)).or_default().push((x0, y0));
            }
        }
        let mut rings = Vec::new();
        while let Some((&start, _)) = next.iter().find(|(_, v)| !v.is_empty()) {
            let mut ring = vec![start];
            let mut at = start;
            while let Some(to) = next.get_mut(&at).and_then(|outs| outs.pop()) {
                if to == start {
                    break;
                }
                ring.push(to);
                at = to;
            }
            next.retain(|_, v| !v.is_empty());
            // Drop collinear vertices.
            let n = ring.len();
            let mut simple = Vec::with_capacity(n);
            for k in 0..n {
                let a = ring[(k + n - 1) % n];
                let b = ring[k];
                let c = ring[(k + 1) % n];
                let cross = (b.0 - a.0) * (c.1 - b.1) - (b.1 - a.1) * (c.0 - b.0);
                if cross != 0 {
                    simple.push(b);
                }
            }
            let h = 0.5 * self.lattice.cell_m;
            rings.push(
                simple
                    .into_iter()
                    .map(|(x, y)| [f64::from(x) * h, f64::from(y) * h])
                    .collect(),
            );
        }
        rings
    }

    /// Connected components (4-neighbour) as separate masks, largest first.
    pub fn components(&self) -> Vec<CellMask> {
        let mut seen = BTreeSet::new();
        let mut out = Vec::new();
        for &c in &self.cells {
            if seen.contains(&c) {
                continue;
            }
            let mut comp = CellMask::empty(self.lattice);
            let mut stack = vec![c];
            seen.insert(c);
            while let Some((i, j)) = stack.pop() {
                comp.insert(i, j);
                for n in [(i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)] {
                    if self.cells.contains(&n) && seen.insert(n) {
                        stack.push(n);
                    }
                }
            }
            out.push(comp);
        }
        out.sort_by_key(|c| std::cmp::Reverse(c.len()));
        out
    }

    /// Area IoU of this mask against a finer `reference` mask whose cell size divides this one's
    /// by an odd integer (so every fine cell centre lies strictly inside one coarse cell).
    pub fn iou_against(&self, reference: &CellMask) -> f64 {
        let ratio = self.lattice.cell_m / reference.lattice.cell_m;
        let inter = reference
            .cells()
            .filter(|&(i, j)| self.contains_point(reference.lattice.centre(i, j)))
            .count() as f64;
        let a = self.len() as f64 * ratio * ratio;
        let b = reference.len() as f64;
        let union = a + b - inter;
        if union <= 0.0 { 1.0 } else { inter / union }
    }
}

/// A polygon given by its boundary edges (any number of rings, holes included).
#[derive(Clone, Debug, PartialEq)]
pub struct EdgePolygon {
    /// Boundary edges.
    pub edges: Vec<Segment>,
}

impl EdgePolygon {
    /// The polygon of a mask.
    pub fn of_mask(mask: &CellMask) -> Self {
        Self {
            edges: mask.boundary_edges(),
        }
    }

    /// Even-odd point-in-polygon test.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        let mut inside = false;
        for [a, b] in &self.edges {
            if (a[1] > p[1]) != (b[1] > p[1]) {
                let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                if p[0] < x {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// Distance from `p` to the nearest boundary edge, m (one square root for the nearest of
    /// the squared distances).
    pub fn boundary_distance(&self, p: [f64; 2]) -> f64 {
        self.edges
            .iter()
            .map(|s| segment_distance_squared(p, s))
            .fold(f64::INFINITY, f64::min)
            .sqrt()
    }

    /// Signed distance: positive inside, negative outside, m.
    pub fn signed_distance(&self, p: [f64; 2]) -> f64 {
        let d = self.boundary_distance(p);
        if self.contains(p) { d } else { -d }
    }

    /// Bounding box `([xmin, ymin], [xmax, ymax])`, `None` when empty.
    pub fn bounds(&self) -> Option<([f64; 2], [f64; 2])> {
        let mut it = self.edges.iter().flat_map(|s| s.iter());
        let first = *it.next()?;
        let (mut lo, mut hi) = (first, first);
        for p in it {
            lo = [lo[0].min(p[0]), lo[1].min(p[1])];
            hi = [hi[0].max(p[0]), hi[1].max(p[1])];
        }
        Some((lo, hi))
    }
}

/// Signed area of a ring (counter-clockwise positive), m^2.
pub fn ring_area_m2(ring: &[[f64; 2]]) -> f64 {
    let n = ring.len();
    (0..n)
        .map(|k| {
            let a = ring[k];
            let b = ring[(k + 1) % n];
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(n: i32, cell: f64) -> CellMask {
        let mut m = CellMask::empty(Lattice::new(cell));
        for i in 0..n {
            for j in 0..n {
                m.insert(i, j);
            }
        }
        m
    }

    #[test]
    fn contour_of_a_square_has_four_corners_and_its_area() {
        let m = square(5, 0.1);
        let rings = m.rings();
        assert_eq!(rings.len(), 1);
        assert_eq!(rings[0].len(), 4);
        assert!((ring_area_m2(&rings[0]) - 0.25).abs() < 1e-12);
        assert!((m.area_m2() - 0.25).abs() < 1e-12);
    }

    #[test]
    fn hole_gives_a_clockwise_ring_and_point_queries_see_it() {
        let mut m = square(5, 0.1);
        m.cells.remove(&(2, 2));
        let rings = m.rings();
        assert_eq!(rings.len(), 2);
        let total: f64 = rings.iter().map(|r| ring_area_m2(r)).sum();
        assert!((total - 0.24).abs() < 1e-12);
        let poly = EdgePolygon::of_mask(&m);
        assert!(!poly.contains([0.2, 0.2]));
        assert!(poly.contains([0.0, 0.0]));
        assert!((poly.boundary_distance([0.2, 0.2]) - 0.05).abs() < 1e-12);
        assert!(poly.signed_distance([1.0, 1.0]) < 0.0);
    }

    #[test]
    fn iou_of_nested_lattices() {
        let coarse = square(4, 0.05);
        let mut fine = CellMask::empty(Lattice::new(0.01));
        // The same square [-0.025, 0.175]^2 in 1 cm cells: centres -2..=17.
        for i in -2..=17 {
            for j in -2..=17 {
                fine.insert(i, j);
            }
        }
        assert!((coarse.iou_against(&fine) - 1.0).abs() < 1e-12);
        // Half the fine square: IoU 0.5.
        let mut half = CellMask::empty(Lattice::new(0.01));
        for i in -2..=7 {
            for j in -2..=17 {
                half.insert(i, j);
            }
        }
        assert!((coarse.iou_against(&half) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn components_split_disjoint_cells() {
        let mut m = square(2, 0.1);
        m.insert(5, 5);
        let c = m.components();
        assert_eq!(c.len(), 2);
        assert_eq!(c[0].len(), 4);
    }
}
