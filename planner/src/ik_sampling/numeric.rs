//! The numeric region sampler ([`ArmModel::sample_region`] for a roll-free target, or an arm
//! without a closed-form solver): random IK restarts at coarse seed cells, then a flood fill in
//! which each neighbour of a feasible cell is solved warm-started from that cell's angles.

use super::window::{Flood, ReachWindow};
use super::{ArmModel, IkAttempts, RegionRequest, RegionSample, SamplingCounts};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

impl ArmModel {
    /// [`ArmModel::sample_region`] with the numeric solver.
    pub(super) fn sample_region_numeric(&self, req: &RegionRequest<'_>, seed: u64) -> RegionSample {
        let (env, target, yaw_rad) = (req.env, req.target, req.yaw_rad);
        let (lattice, effort) = (req.lattice, req.effort);
        let mut counts = SamplingCounts::default();
        let Some((centre, radius)) = self.reach_disk(target, yaw_rad) else {
            return RegionSample::empty(*lattice, counts);
        };
        let mut flood = Flood::new(ReachWindow::new(lattice, centre, radius));
        let window = flood.window;
        // Tries of each cell: a failed cell is tried again from another feasible neighbour.
        let mut tries = vec![0u8; window.nx * window.ny];
        counts.cells_in_reach += flood.cells_in_reach().count();
        let stride = ((effort.seed_spacing_m / lattice.cell_m).round() as i32).max(1);
        for (i, j) in flood.seed_cells(stride) {
            let base = self.world_from_base(lattice.centre(i, j), yaw_rad);
            let mut rng = cell_rng(seed, i, j, 0);
            counts.cells_solved += 1;
            tries[window.at(i, j)] += 1;
            let attempts = IkAttempts {
                warm: None,
                random: effort.seed_attempts,
                iterations: effort.iterations,
                margin: false,
            };
            let s = self.solve_at(env, target, &base, &attempts, &mut rng, &mut counts);
            flood.record(i, j, s.map(|s| s.q_rad));
        }
        while let Some((i, j)) = flood.pop() {
            let warm = flood.solution(i, j).map(<[f64]>::to_vec);
            for (di, dj) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                let (ni, nj) = (i + di, j + dj);
                if !window.contains(ni, nj) {
                    continue;
                }
                let k = window.at(ni, nj);
                if flood.is_feasible(ni, nj) || tries[k] > effort.neighbour_tries {
                    continue;
                }
                if tries[k] == 0 {
                    counts.cells_solved += 1;
                }
                tries[k] += 1;
                let base = self.world_from_base(lattice.centre(ni, nj), yaw_rad);
                let mut rng = cell_rng(seed, ni, nj, u64::from(tries[k]));
                let attempts = IkAttempts {
                    warm: warm.as_deref(),
                    random: effort.extra_random_attempts,
                    iterations: effort.warm_iterations,
                    margin: false,
                };
                let s = self.solve_at(env, target, &base, &attempts, &mut rng, &mut counts);
                flood.record(ni, nj, s.map(|s| s.q_rad));
            }
        }
        flood.into_sample(counts)
    }
}

/// The random stream of cell `(i, j)` on its `pass`-th try.
fn cell_rng(seed: u64, i: i32, j: i32, pass: u64) -> ChaCha8Rng {
    let h = (i as i64 as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (j as i64 as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
        ^ pass.wrapping_mul(0x1656_67B1_9E37_79F9);
    ChaCha8Rng::seed_from_u64(seed ^ h)
}
