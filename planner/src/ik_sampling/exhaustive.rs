//! The exhaustive region ([`ArmModel::sample_region_exhaustive`]): every cell of the reach window
//! decided on its own by the per-cell test the flood fill applies, with no seeds, no flood and no
//! early rejection. The reference against which the flood fill's region is measured on the same
//! lattice ([`crate::fidelity::region_iou_exhaustive`]).

use super::window::{Flood, ReachWindow};
use super::{ArmModel, IkAttempts, RegionSample, SamplingCounts, SamplingEffort};
use crate::collision::CollisionCheck;
use crate::region::Lattice;
use crate::target::PlanTarget;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

impl ArmModel {
    /// Every cell of the reach window of `target` at heading `yaw_rad` on `lattice`, each solved
    /// from scratch: with the closed-form solver, the whole sweep of the arm's self-motion (as a
    /// flooded cell whose warm start fails gets it); with the numeric solver, the random
    /// restarts of a seed cell (`effort.seed_attempts`, each cell's own random stream from
    /// `seed`). Deterministic, and as slow as the reach window is large: for measurements only.
    pub fn sample_region_exhaustive(
        &self,
        env: &dyn CollisionCheck,
        target: &PlanTarget,
        yaw_rad: f64,
        lattice: &Lattice,
        effort: &SamplingEffort,
        seed: u64,
    ) -> RegionSample {
        let mut counts = SamplingCounts::default();
        let analytic = self.analytic.as_ref().filter(|_| !target.roll_free);
        let disk = match analytic {
            Some(a) => self.last_joint_reach_disk(a, target, yaw_rad),
            None => self.reach_disk(target, yaw_rad),
        };
        let Some((centre, radius)) = disk else {
            return RegionSample::empty(*lattice, counts);
        };
        let mut flood = Flood::new(ReachWindow::new(lattice, centre, radius));
        let cells: Vec<(i32, i32)> = flood.cells_in_reach().collect();
        counts.cells_in_reach = cells.len();
        for (i, j) in cells {
            counts.cells_solved += 1;
            let base = self.world_from_base(lattice.centre(i, j), yaw_rad);
            let q = match analytic {
                Some(a) => {
                    let flange = self.base_from_flange(target, &base);
                    if a.may_reach(&flange) && self.body_is_clear(env, &base) {
                        self.sweep_cell(a, env, &flange, &base, effort, false, &mut counts)
                            .flatten()
                    } else {
                        None
                    }
                }
                None => {
                    let mut rng = ChaCha8Rng::seed_from_u64(crate::plan::mix(
                        seed,
                        i as i64 as u64,
                        j as i64 as u64,
                    ));
                    let attempts = IkAttempts {
                        warm: None,
                        random: effort.seed_attempts,
                        iterations: effort.iterations,
                        margin: false,
                    };
                    self.solve_at(env, target, &base, &attempts, &mut rng, &mut counts)
                        .map(|s| s.q_rad)
                }
            };
            flood.record(i, j, q);
        }
        flood.into_sample(counts)
    }
}
