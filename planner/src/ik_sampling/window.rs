//! The lattice window of a reach disc: the cells whose centres a sampler tries for one target and
//! heading, shared by the analytic and the numeric sampler.

use crate::region::Lattice;

/// The lattice cells inside the disc of `radius_m` about `centre_m` (the base positions from which
/// the arm can reach), with the window's index bounds and a dense cell numbering.
#[derive(Clone, Copy, Debug)]
pub(super) struct ReachWindow {
    lattice: Lattice,
    centre_m: [f64; 2],
    radius_m: f64,
    /// Smallest and largest cell indices of the window's bounding box.
    pub(super) i0: i32,
    pub(super) j0: i32,
    pub(super) i1: i32,
    pub(super) j1: i32,
    /// Cells along x and y of the bounding box.
    pub(super) nx: usize,
    pub(super) ny: usize,
}

impl ReachWindow {
    /// The window of the disc of `radius_m` about `centre_m` on `lattice`.
    pub(super) fn new(lattice: &Lattice, centre_m: [f64; 2], radius_m: f64) -> Self {
        let (i0, j0) = lattice.index_of([centre_m[0] - radius_m, centre_m[1] - radius_m]);
        let (i1, j1) = lattice.index_of([centre_m[0] + radius_m, centre_m[1] + radius_m]);
        Self {
            lattice: *lattice,
            centre_m,
            radius_m,
            i0,
            j0,
            i1,
            j1,
            nx: (i1 - i0 + 1) as usize,
            ny: (j1 - j0 + 1) as usize,
        }
    }

    /// The bounding box's index bounds `(i0, j0, i1, j1)`.
    pub(super) fn bounds(&self) -> (i32, i32, i32, i32) {
        (self.i0, self.j0, self.i1, self.j1)
    }

    /// Dense index of cell `(i, j)` of the bounding box, row-major in `j`.
    pub(super) fn at(&self, i: i32, j: i32) -> usize {
        ((j - self.j0) as usize) * self.nx + (i - self.i0) as usize
    }

    /// Whether cell `(i, j)` is in the bounding box and its centre within the disc.
    pub(super) fn contains(&self, i: i32, j: i32) -> bool {
        let p = self.lattice.centre(i, j);
        i >= self.i0
            && i <= self.i1
            && j >= self.j0
            && j <= self.j1
            && (p[0] - self.centre_m[0]).hypot(p[1] - self.centre_m[1]) <= self.radius_m
    }
}
