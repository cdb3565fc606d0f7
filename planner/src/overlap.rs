//! Overlaps (paper section III.B): the arrangement of the feasible regions of one heading group.
//! Every lattice cell carries the set of targets reachable from it; a piece is a connected set of
//! cells with the same set (the paper's overlap regions `T_Xi` with their target sets `G_Xi`, and
//! the single-target regions `T_Hi`).

use crate::region::CellMask;
use serde::Serialize;
use std::collections::BTreeMap;

/// One feasible base region: the cells from which a target is reachable at the group's heading.
#[derive(Clone, Debug)]
pub struct Region {
    /// Target index.
    pub target: usize,
    /// Heading group.
    pub group: usize,
    /// Base heading, rad.
    pub yaw_rad: f64,
    /// Feasible cells.
    pub mask: CellMask,
    /// One IK solution per feasible cell (arm angles, rad).
    pub solutions: BTreeMap<(i32, i32), Vec<f64>>,
}

/// A piece of the arrangement.
#[derive(Clone, Debug, Serialize)]
pub struct Piece {
    /// Heading group.
    pub group: usize,
    /// Targets reachable from every cell of the piece (sorted).
    pub targets: Vec<usize>,
    /// Number of cells.
    pub cells: usize,
    /// Area, m^2.
    pub area_m2: f64,
}

/// The arrangement of one group's regions.
#[derive(Clone, Debug)]
pub struct Arrangement {
    /// Heading group.
    pub group: usize,
    /// Target set of each covered cell.
    pub labels: BTreeMap<(i32, i32), Vec<usize>>,
    /// The pieces with their masks.
    pub pieces: Vec<(Piece, CellMask)>,
}

impl Arrangement {
    /// Builds the arrangement of the regions that belong to `group`.
    pub fn new(regions: &[Region], group: usize) -> Self {
        let mut labels: BTreeMap<(i32, i32), Vec<usize>> = BTreeMap::new();
        let mut lattice = None;
        for r in regions.iter().filter(|r| r.group == group) {
            lattice = Some(r.mask.lattice);
            for c in r.mask.cells() {
                labels.entry(c).or_default().push(r.target);
            }
        }
        for v in labels.values_mut() {
            v.sort_unstable();
            v.dedup();
        }
        let mut pieces = Vec::new();
        if let Some(lattice) = lattice {
            let mut by_label: BTreeMap<&[usize], CellMask> = BTreeMap::new();
            for (&(i, j), l) in &labels {
                by_label
                    .entry(l.as_slice())
                    .or_insert_with(|| CellMask::empty(lattice))
                    .insert(i, j);
            }
            for (l, mask) in by_label {
                for comp in mask.components() {
                    pieces.push((
                        Piece {
                            group,
                            targets: l.to_vec(),
                            cells: comp.len(),
                            area_m2: comp.area_m2(),
                        },
                        comp,
                    ));
                }
            }
        }
        Self {
            group,
            labels,
            pieces,
        }
    }

    /// The cells from which every target of `targets` (sorted) is reachable.
    pub fn intersection(&self, targets: &[usize], lattice: crate::region::Lattice) -> CellMask {
        let mut m = CellMask::empty(lattice);
        for (&(i, j), l) in &self.labels {
            if targets.iter().all(|t| l.binary_search(t).is_ok()) {
                m.insert(i, j);
            }
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::region::Lattice;

    fn rect(target: usize, x0: i32, x1: i32) -> Region {
        let mut mask = CellMask::empty(Lattice::new(0.1));
        for i in x0..=x1 {
            for j in 0..3 {
                mask.insert(i, j);
            }
        }
        Region {
            target,
            group: 0,
            yaw_rad: 0.0,
            mask,
            solutions: BTreeMap::new(),
        }
    }

    #[test]
    fn two_overlapping_strips_make_three_pieces() {
        let regions = vec![rect(0, 0, 5), rect(1, 4, 9)];
        let a = Arrangement::new(&regions, 0);
        let sets: Vec<Vec<usize>> = a.pieces.iter().map(|(p, _)| p.targets.clone()).collect();
        assert_eq!(sets, vec![vec![0], vec![0, 1], vec![1]]);
        let both = &a.pieces[1].0;
        assert_eq!(both.cells, 6);
        assert_eq!(a.intersection(&[0, 1], Lattice::new(0.1)).len(), 6);
    }
}
