//! Eq. (ik) at one base cell in closed form ([`robot::AnalyticArm`]), for a target whose whole
//! scanner pose is given: the arm's one-dimensional self-motion is swept by sampling its last
//! joint, every solution within the joint limits is a candidate, and the first that keeps clear,
//! in order of distance from the joint limits, is the cell's solution. A cell whose sweep finds
//! no clear solution is infeasible up to the sampling of the last angle, whatever the warm
//! start: there are no random restarts, and no cell is solved twice.

use super::window::{Flood, ReachWindow};
use super::{ArmModel, RegionRequest, RegionSample, SamplingCounts, SamplingEffort};
use crate::collision::CollisionCheck;
use crate::target::PlanTarget;
use robot::math::{Isometry3, UnitQuaternion, Vector3};
use robot::{AnalyticArm, Branch};
use std::collections::BTreeMap;

/// Joint-limit margin of `q`: the smallest distance of a joint from its nearer limit, as a
/// fraction of that joint's range.
fn limit_margin(arm: &ArmModel, q: &[f64; 7]) -> f64 {
    let c = arm.chain();
    (0..7)
        .map(|k| {
            let range = c.upper_rad[k] - c.lower_rad[k];
            ((q[k] - c.lower_rad[k]).min(c.upper_rad[k] - q[k]) / range).max(0.0)
        })
        .fold(f64::INFINITY, f64::min)
}

/// Squared joint-space distance.
fn dist2(a: &[f64; 7], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// A sweep's branches whose excess over the joint limits is below this are refined, rad.
const REFINE_EXCESS_RAD: f64 = 0.3;

/// The last joint's samples: `n` evenly over its range, ends included.
fn last_joint_samples(analytic: &AnalyticArm, n: usize) -> Vec<f64> {
    let (lo, hi) = (analytic.last_lower_rad(), analytic.last_upper_rad());
    let n = n.max(1);
    (0..n)
        .map(|k| {
            if n == 1 {
                0.5 * (lo + hi)
            } else {
                lo + (hi - lo) * k as f64 / (n - 1) as f64
            }
        })
        .collect()
}

impl ArmModel {
    /// Solves one cell in closed form for the flange pose `base_from_flange`: with `warm` (a
    /// neighbouring cell's angles), first the solution within the limits at the warm last-joint
    /// angle nearest to it, or (none within them) a golden-section search of the nearest
    /// branch's last angle one sweep step either side; failing that (or without `warm`), the
    /// sweep ([`Self::sweep_cell`]). Returns the
    /// clear solution found, if any. The caller has checked `body_is_clear`.
    #[allow(clippy::too_many_arguments)]
    fn solve_cell_analytic(
        &self,
        analytic: &AnalyticArm,
        env: &dyn CollisionCheck,
        base_from_flange: &Isometry3<f64>,
        world_from_base: &Isometry3<f64>,
        warm: Option<&[f64]>,
        effort: &SamplingEffort,
        counts: &mut SamplingCounts,
    ) -> Option<Vec<f64>> {
        if let Some(w) = warm.filter(|w| w.len() == 7) {
            let tip = analytic.prepare(base_from_flange);
            counts.ik_attempts += 1;
            // At the warm last angle: the solution within the limits nearest to the warm angles,
            // else the nearest branch, which a short search of the last angle may bring within
            // them (a joint pressed onto its limit by the 2 cm step).
            let (mut within, mut any): (Option<Branch>, Option<Branch>) = (None, None);
            analytic.branches_prepared(&tip, w[6], f64::INFINITY, &mut |b| {
                let nearer =
                    |o: &Option<Branch>| o.is_none_or(|n| dist2(&b.q_rad, w) < dist2(&n.q_rad, w));
                if b.excess_rad == 0.0 && nearer(&within) {
                    within = Some(*b);
                }
                if nearer(&any) {
                    any = Some(*b);
                }
            });
            if let Some(b) = within {
                counts.collision_checks += 1;
                if self.is_clear_given_body(env, world_from_base, &b.q_rad) {
                    return Some(b.q_rad.to_vec());
                }
            } else if let Some(b) = any.filter(|b| b.excess_rad < REFINE_EXCESS_RAD) {
                let (lo, hi) = (analytic.last_lower_rad(), analytic.last_upper_rad());
                let step = (hi - lo) / (effort.last_joint_samples.max(2) - 1) as f64;
                let bracket = ((w[6] - step).max(lo), (w[6] + step).min(hi));
                let excess = |q7: f64| {
                    counts.ik_attempts += 1;
                    analytic
                        .branch_prepared(&tip, q7, b.id)
                        .map_or((f64::INFINITY, None), |b| (b.excess_rad, Some(b.q_rad)))
                };
                if let Ok(q) = golden(bracket, effort.refine_steps, excess) {
                    counts.collision_checks += 1;
                    if self.is_clear_given_body(env, world_from_base, &q) {
                        return Some(q.to_vec());
                    }
                }
            }
        }
        self.sweep_cell(
            analytic,
            env,
            base_from_flange,
            world_from_base,
            effort,
            false,
            counts,
        )
        .flatten()
    }

    /// The sweep of one cell: every branch at `last_joint_samples` last-joint angles; the
    /// solutions within the limits are tried for clearance, farthest from the limits first.
    /// When none is clear, the branches that came closest to the limits (below
    /// [`REFINE_EXCESS_RAD`]) are refined by golden-section search of their excess over the
    /// last angle between the neighbouring samples: near the edge of a region the interval of
    /// last angles within the limits is narrower than the samples' spacing.
    ///
    /// With `seed` (a seed cell, solved without a neighbour's angles), every other sample is
    /// evaluated first, and a cell with no solution within the limits at any of them is left
    /// undecided (`None`): most seeds lie outside the region, and the flood from a feasible
    /// neighbour, if any, still decides the cell with the whole sweep. Otherwise (and for a
    /// seed that goes on) the outcome is the whole sweep's, `Some` of the clear solution found.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn sweep_cell(
        &self,
        analytic: &AnalyticArm,
        env: &dyn CollisionCheck,
        pose: &Isometry3<f64>,
        world_from_base: &Isometry3<f64>,
        effort: &SamplingEffort,
        seed: bool,
        counts: &mut SamplingCounts,
    ) -> Option<Option<Vec<f64>>> {
        let lasts = last_joint_samples(analytic, effort.last_joint_samples);
        let tip = analytic.prepare(pose);
        // Each sample's branches below the refinement's excess, in sample order.
        let mut at_sample: Vec<Vec<Branch>> = vec![Vec::new(); lasts.len()];
        let evaluate = |k: usize, out: &mut Vec<Branch>, counts: &mut SamplingCounts| {
            counts.ik_attempts += 1;
            analytic.branches_prepared(&tip, lasts[k], REFINE_EXCESS_RAD, &mut |b| {
                if b.excess_rad < REFINE_EXCESS_RAD {
                    out.push(*b);
                }
            });
        };
        let (first_step, rest_from) = if seed { (2, 1) } else { (1, lasts.len()) };
        for k in (0..lasts.len()).step_by(first_step) {
            evaluate(k, &mut at_sample[k], counts);
        }
        if seed && at_sample.iter().flatten().all(|b| b.excess_rad > 0.0) {
            return None;
        }
        for k in (rest_from..lasts.len()).step_by(2) {
            evaluate(k, &mut at_sample[k], counts);
        }
        let mut feasible: Vec<[f64; 7]> = Vec::new();
        // Per branch: the least excess over the samples and its last angle.
        let mut closest: BTreeMap<u8, (f64, f64)> = BTreeMap::new();
        for (bs, &q7) in at_sample.iter().zip(&lasts) {
            for b in bs {
                if b.excess_rad == 0.0 {
                    feasible.push(b.q_rad);
                }
                let e = closest.entry(b.id).or_insert((f64::INFINITY, q7));
                if b.excess_rad < e.0 {
                    *e = (b.excess_rad, q7);
                }
            }
        }
        let mut ranked: Vec<(f64, [f64; 7])> = feasible
            .into_iter()
            .map(|q| (limit_margin(self, &q), q))
            .collect();
        ranked.sort_by(|a, b| b.0.total_cmp(&a.0));
        for (_, q) in &ranked {
            counts.collision_checks += 1;
            if self.is_clear_given_body(env, world_from_base, q) {
                return Some(Some(q.to_vec()));
            }
        }
        let mut near: Vec<(u8, (f64, f64))> = closest
            .into_iter()
            .filter(|(_, (e, _))| *e > 0.0 && *e < REFINE_EXCESS_RAD)
            .collect();
        near.sort_by(|a, b| a.1.0.total_cmp(&b.1.0).then(a.0.cmp(&b.0)));
        let (lo, hi) = (analytic.last_lower_rad(), analytic.last_upper_rad());
        let step7 = (hi - lo) / (lasts.len().max(2) - 1) as f64;
        for (id, (_, q7)) in near.into_iter().take(effort.refined_branches) {
            let excess = |q7: f64| {
                counts.ik_attempts += 1;
                analytic
                    .branch_prepared(&tip, q7, id)
                    .map_or((f64::INFINITY, None), |b| (b.excess_rad, Some(b.q_rad)))
            };
            let bracket = ((q7 - step7).max(lo), (q7 + step7).min(hi));
            if let Ok(q) = golden(bracket, effort.refine_steps, excess) {
                counts.collision_checks += 1;
                if self.is_clear_given_body(env, world_from_base, &q) {
                    return Some(Some(q.to_vec()));
                }
            }
        }
        Some(None)
    }
}

/// Golden-section search of `f`'s excess over `[a, b]`: the angles within the limits as soon as
/// an evaluation has no excess, else the argument of the least excess found.
fn golden(
    (mut a, mut b): (f64, f64),
    steps: usize,
    mut f: impl FnMut(f64) -> (f64, Option<[f64; 7]>),
) -> Result<[f64; 7], f64> {
    const INV_PHI: f64 = 0.618_033_988_749_894_8;
    let mut x1 = b - INV_PHI * (b - a);
    let mut x2 = a + INV_PHI * (b - a);
    let (mut f1, q1) = f(x1);
    if let (0.0, Some(q)) = (f1, q1) {
        return Ok(q);
    }
    let (mut f2, q2) = f(x2);
    if let (0.0, Some(q)) = (f2, q2) {
        return Ok(q);
    }
    for _ in 0..steps {
        if f1 <= f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - INV_PHI * (b - a);
            let (v, q) = f(x1);
            if let (0.0, Some(q)) = (v, q) {
                return Ok(q);
            }
            f1 = v;
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + INV_PHI * (b - a);
            let (v, q) = f(x2);
            if let (0.0, Some(q)) = (v, q) {
                return Ok(q);
            }
            f2 = v;
        }
    }
    Err(if f1 <= f2 { x1 } else { x2 })
}

impl ArmModel {
    /// The horizontal disk of base positions (centre, radius) from which the shoulder is within
    /// [`AnalyticArm::last_origin_reach_m`] of the last joint's origin for the target's flange
    /// pose (the reach test's outer sphere, cut at the shoulder's height); `None` when the
    /// height alone is out of reach.
    pub(super) fn last_joint_reach_disk(
        &self,
        analytic: &AnalyticArm,
        target: &PlanTarget,
        yaw_rad: f64,
    ) -> Option<([f64; 2], f64)> {
        let world_from_flange = target.scanner_pose_in_world * self.flange_from_scanner.inverse();
        let last = world_from_flange * analytic.last_origin_in_tip();
        let shoulder: Vector3<f64> = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_rad)
            * analytic.shoulder_in_root();
        let dz = last.z - (self.base_height_m + shoulder.z);
        let reach = analytic.last_origin_reach_m();
        let r2 = reach * reach - dz * dz;
        (r2 > 0.0).then(|| ([last.x - shoulder.x, last.y - shoulder.y], r2.sqrt()))
    }

    /// [`ArmModel::sample_region`] with the closed-form solver: the seed cells in lattice order,
    /// each one not yet decided swept (a seed with no solution within the limits at every other
    /// sample left undecided, unless no seed is feasible), and a flood fill from each feasible
    /// seed in which every neighbour of a feasible cell is solved once, warm from that cell.
    pub(super) fn sample_region_analytic(
        &self,
        analytic: &AnalyticArm,
        req: &RegionRequest<'_>,
    ) -> RegionSample {
        let RegionRequest {
            env,
            target,
            yaw_rad,
            lattice,
            effort,
        } = *req;
        let mut counts = SamplingCounts::default();
        let Some((centre, radius)) = self.last_joint_reach_disk(analytic, target, yaw_rad) else {
            return RegionSample::empty(*lattice, counts);
        };
        let mut flood = Flood::new(ReachWindow::new(lattice, centre, radius));
        // The cell's clear solution, if any; `None` for a seed left undecided
        // ([`Self::sweep_cell`] with `quick`).
        let solve =
            |i: i32, j: i32, warm: Option<&[f64]>, quick: bool, counts: &mut SamplingCounts| {
                counts.cells_solved += 1;
                let xy = lattice.centre(i, j);
                let base = self.world_from_base(xy, yaw_rad);
                let base_from_flange = self.base_from_flange(target, &base);
                if !analytic.may_reach(&base_from_flange) || !self.body_is_clear(env, &base) {
                    return Some(None);
                }
                if warm.is_none() && quick {
                    let (pose, e) = (&base_from_flange, effort);
                    return self.sweep_cell(analytic, env, pose, &base, e, true, counts);
                }
                Some(self.solve_cell_analytic(
                    analytic,
                    env,
                    &base_from_flange,
                    &base,
                    warm,
                    effort,
                    counts,
                ))
            };
        counts.cells_in_reach = flood.cells_in_reach().count();
        let stride = ((effort.seed_spacing_m / lattice.cell_m).round() as i32).max(1);
        // The quick pass over the seeds; should it find no feasible cell at all (a sliver of a
        // region between the quick samples), the seeds left undecided get the whole sweep.
        for quick in [true, false] {
            if !quick && flood.has_feasible() {
                break;
            }
            for (i, j) in flood.seed_cells(stride) {
                if !flood.is_undecided(i, j) {
                    continue;
                }
                if let Some(q) = solve(i, j, None, quick, &mut counts) {
                    flood.record(i, j, q);
                }
                while let Some((ci, cj)) = flood.pop() {
                    for (di, dj) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                        let (ni, nj) = (ci + di, cj + dj);
                        if !flood.window.contains(ni, nj) || !flood.is_undecided(ni, nj) {
                            continue;
                        }
                        let q = solve(ni, nj, flood.solution(ci, cj), quick, &mut counts);
                        flood.record(ni, nj, q.flatten());
                    }
                }
            }
        }
        flood.into_sample(counts)
    }
}

#[cfg(test)]
mod tests {
    use crate::collision::ParryVehicle;
    use crate::ik_sampling::ArmModel;
    use crate::settings::PlannerSettings;
    use crate::synthetic::box_car_problem;
    use rand::{Rng, SeedableRng};

    #[test]
    fn the_arm_alone_decides_clearance_once_the_body_is_clear() {
        let m = robot::kuavo_4pro().unwrap();
        let problem = box_car_problem(4, 3, PlannerSettings::default());
        let arm = ArmModel::new(&m, &problem).unwrap();
        let env = ParryVehicle::new(&problem.vehicle).unwrap();
        let chain = arm.chain().clone();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let (mut body_clear, mut differ_in_arm) = (0, 0);
        for _ in 0..3000 {
            // Bases beside the car's long side, facing it, with random arm angles.
            let xy = [rng.gen_range(-2.0..2.0), rng.gen_range(-1.9..-1.2)];
            let base = arm.world_from_base(xy, std::f64::consts::FRAC_PI_2);
            let q: Vec<f64> = (0..7)
                .map(|k| rng.gen_range(chain.lower_rad[k]..=chain.upper_rad[k]))
                .collect();
            if !arm.body_is_clear(&env, &base) {
                continue;
            }
            body_clear += 1;
            let full = arm.is_clear(&env, &base, &q);
            assert_eq!(
                arm.is_clear_given_body(&env, &base, &q),
                full,
                "{xy:?} {q:?}"
            );
            differ_in_arm += usize::from(!full);
        }
        assert!(
            body_clear > 500 && differ_in_arm > 50,
            "{body_clear} {differ_in_arm}"
        );
    }
}
