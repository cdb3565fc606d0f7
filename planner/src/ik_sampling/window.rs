//! The lattice window of a reach disc: the cells whose centres a sampler tries for one target and
//! heading, shared by the analytic and the numeric sampler.

use super::{RegionSample, SamplingCounts};
use crate::region::{CellMask, Lattice};
use std::collections::{BTreeMap, VecDeque};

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

/// A flood fill's state over a [`ReachWindow`]: each cell undecided, feasible (with its arm
/// angles) or failed, and the queue of feasible cells whose neighbours are still to try.
pub(super) struct Flood {
    pub(super) window: ReachWindow,
    /// 0 undecided, 1 feasible, 2 failed.
    state: Vec<u8>,
    solutions: Vec<Option<Vec<f64>>>,
    queue: VecDeque<(i32, i32)>,
}

impl Flood {
    /// Every cell of `window` undecided.
    pub(super) fn new(window: ReachWindow) -> Self {
        let n = window.nx * window.ny;
        Self {
            window,
            state: vec![0; n],
            solutions: vec![None; n],
            queue: VecDeque::new(),
        }
    }

    /// Whether cell `(i, j)` (inside the window) has not been tried.
    pub(super) fn is_undecided(&self, i: i32, j: i32) -> bool {
        self.state[self.window.at(i, j)] == 0
    }

    /// Whether cell `(i, j)` (inside the window) is feasible.
    pub(super) fn is_feasible(&self, i: i32, j: i32) -> bool {
        self.state[self.window.at(i, j)] == 1
    }

    /// Whether any cell is feasible.
    pub(super) fn has_feasible(&self) -> bool {
        self.state.contains(&1)
    }

    /// The arm angles of feasible cell `(i, j)`, rad.
    pub(super) fn solution(&self, i: i32, j: i32) -> Option<&[f64]> {
        self.solutions[self.window.at(i, j)].as_deref()
    }

    /// Records the outcome of solving cell `(i, j)`: feasible with angles `q`, which queues it
    /// for its neighbours, or failed.
    pub(super) fn record(&mut self, i: i32, j: i32, q: Option<Vec<f64>>) {
        let k = self.window.at(i, j);
        self.state[k] = if q.is_some() { 1 } else { 2 };
        if q.is_some() {
            self.queue.push_back((i, j));
        }
        self.solutions[k] = q;
    }

    /// The next feasible cell whose neighbours are to be tried.
    pub(super) fn pop(&mut self) -> Option<(i32, i32)> {
        self.queue.pop_front()
    }

    /// The window's cells within the disc, row by row.
    pub(super) fn cells_in_reach(&self) -> impl Iterator<Item = (i32, i32)> + '_ {
        let w = &self.window;
        (w.j0..=w.j1)
            .flat_map(move |j| (w.i0..=w.i1).map(move |i| (i, j)))
            .filter(move |&(i, j)| w.contains(i, j))
    }

    /// The cells within the disc whose indices are multiples of `stride`, row by row: the seed
    /// cells.
    pub(super) fn seed_cells(&self, stride: i32) -> Vec<(i32, i32)> {
        self.cells_in_reach()
            .filter(|&(i, j)| i.rem_euclid(stride) == 0 && j.rem_euclid(stride) == 0)
            .collect()
    }

    /// The feasible cells and their angles, with the work `counts` (their `cells_feasible` set).
    pub(super) fn into_sample(self, mut counts: SamplingCounts) -> RegionSample {
        let w = self.window;
        let mut mask = CellMask::empty(w.lattice);
        let mut solutions = BTreeMap::new();
        for (k, q) in self.solutions.into_iter().enumerate() {
            if let (1, Some(q)) = (self.state[k], q) {
                let (i, j) = (w.i0 + (k % w.nx) as i32, w.j0 + (k / w.nx) as i32);
                mask.insert(i, j);
                solutions.insert((i, j), q);
            }
        }
        counts.cells_feasible = mask.len();
        RegionSample {
            mask,
            solutions,
            counts,
        }
    }
}
