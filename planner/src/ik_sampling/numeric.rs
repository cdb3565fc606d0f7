//! The numeric region sampler ([`ArmModel::sample_region`] for a roll-free target, or an arm
//! without a closed-form solver): random IK restarts at coarse seed cells, then a flood fill in
//! which each neighbour of a feasible cell is solved warm-started from that cell's angles.

use super::window::ReachWindow;
use super::{ArmModel, RegionSample, SamplingCounts, SamplingEffort};
use crate::collision::CollisionCheck;
use crate::region::{CellMask, Lattice};
use crate::target::PlanTarget;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::{BTreeMap, VecDeque};

impl ArmModel {
    /// [`ArmModel::sample_region`] with the numeric solver.
    pub(super) fn sample_region_numeric(
        &self,
        env: &dyn CollisionCheck,
        target: &PlanTarget,
        yaw_rad: f64,
        lattice: &Lattice,
        effort: &SamplingEffort,
        seed: u64,
    ) -> RegionSample {
        let mut counts = SamplingCounts::default();
        let Some((centre, radius)) = self.reach_disk(target, yaw_rad) else {
            return RegionSample::empty(*lattice, counts);
        };
        let window = ReachWindow::new(lattice, centre, radius);
        let (i0, j0, i1, j1) = window.bounds();
        let (nx, ny) = (window.nx, window.ny);
        let at = |i: i32, j: i32| window.at(i, j);
        let in_reach = |i: i32, j: i32| window.contains(i, j);
        // 0 untried, 1 feasible, 2 failed.
        let mut state = vec![0u8; nx * ny];
        let mut tries = vec![0u8; nx * ny];
        let mut sol: Vec<Option<Vec<f64>>> = vec![None; nx * ny];
        let mut queue = VecDeque::new();
        let rng_for = |i: i32, j: i32, pass: u64| cell_rng(seed, i, j, pass);
        counts.cells_in_reach += (j0..=j1)
            .flat_map(|j| (i0..=i1).map(move |i| (i, j)))
            .filter(|&(i, j)| in_reach(i, j))
            .count();
        let stride = ((effort.seed_spacing_m / lattice.cell_m).round() as i32).max(1);
        for j in (j0..=j1).filter(|j| j.rem_euclid(stride) == 0) {
            for i in (i0..=i1).filter(|i| i.rem_euclid(stride) == 0) {
                if !in_reach(i, j) {
                    continue;
                }
                let base = self.world_from_base(lattice.centre(i, j), yaw_rad);
                let mut rng = rng_for(i, j, 0);
                counts.cells_solved += 1;
                let k = at(i, j);
                tries[k] += 1;
                match self.solve_at(
                    env,
                    target,
                    &base,
                    None,
                    effort.seed_attempts,
                    effort.iterations,
                    &mut rng,
                    &mut counts,
                ) {
                    Some(s) => {
                        state[k] = 1;
                        sol[k] = Some(s.q_rad);
                        queue.push_back((i, j));
                    }
                    None => state[k] = 2,
                }
            }
        }
        while let Some((i, j)) = queue.pop_front() {
            let warm = sol[at(i, j)].clone();
            for (di, dj) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                let (ni, nj) = (i + di, j + dj);
                if ni < i0 || ni > i1 || nj < j0 || nj > j1 || !in_reach(ni, nj) {
                    continue;
                }
                let k = at(ni, nj);
                if state[k] == 1 || tries[k] > effort.neighbour_tries {
                    continue;
                }
                if tries[k] == 0 {
                    counts.cells_solved += 1;
                }
                tries[k] += 1;
                let base = self.world_from_base(lattice.centre(ni, nj), yaw_rad);
                let mut rng = rng_for(ni, nj, u64::from(tries[k]));
                match self.solve_at(
                    env,
                    target,
                    &base,
                    warm.as_deref(),
                    effort.extra_random_attempts,
                    effort.warm_iterations,
                    &mut rng,
                    &mut counts,
                ) {
                    Some(s) => {
                        state[k] = 1;
                        sol[k] = Some(s.q_rad);
                        queue.push_back((ni, nj));
                    }
                    None => state[k] = 2,
                }
            }
        }
        let mut mask = CellMask::empty(*lattice);
        let mut solutions = BTreeMap::new();
        for ((i, j), q) in (j0..=j1)
            .flat_map(|j| (i0..=i1).map(move |i| (i, j)))
            .filter_map(|(i, j)| sol[at(i, j)].take().map(|q| ((i, j), q)))
        {
            mask.insert(i, j);
            solutions.insert((i, j), q);
        }
        counts.cells_feasible = mask.len();
        RegionSample {
            mask,
            solutions,
            counts,
        }
    }
}

/// The random stream of cell `(i, j)` on its `pass`-th try.
fn cell_rng(seed: u64, i: i32, j: i32, pass: u64) -> ChaCha8Rng {
    let h = (i as i64 as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (j as i64 as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
        ^ pass.wrapping_mul(0x1656_67B1_9E37_79F9);
    ChaCha8Rng::seed_from_u64(seed ^ h)
}
