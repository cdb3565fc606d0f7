//! The diagnosis sweep of one unreachable target ([`Sweeper::diagnose`]): base poses over the
//! reach disc at several headings, each with an IK solve within the joint limits, one without
//! them and the clearance checks; the closest approach, refined; the blocking constraint.

use super::{Blocking, Diagnosis};
use crate::collision::ParryVehicle;
use crate::error::Error;
use crate::ik_sampling::ArmModel;
use crate::plan::{SAMPLING_ORIENTATION_TOLERANCE_RAD, SAMPLING_POSITION_TOLERANCE_M};
use crate::target::{PlanTarget, PlanningProblem};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use robot::planar::Pose2;
use robot::{IkChain, IkSettings, Model};
use std::f64::consts::PI;

/// Lattice cell of the diagnosis sweep, m: coarse, the best cell is refined afterwards.
pub const SWEEP_CELL_M: f64 = 0.06;
/// Headings of the diagnosis sweep, evenly spaced from the target's facing heading.
pub const SWEEP_HEADINGS: usize = 8;
/// IK iterations per attempt in the sweep.
const SWEEP_ITERATIONS: usize = 60;
/// Directions searched for the nearest base the robot can stand on, when none is within reach.
const MARCH_DIRECTIONS: usize = 16;
/// How far that search goes from the target, m.
const MARCH_MAX_M: f64 = 10.0;
/// Steps of the refinement around the best cell, m.
const REFINE_STEPS_M: [f64; 4] = [0.03, 0.015, 0.0075, 0.004];
/// Weight of the orientation error against the position error when ranking approaches, m/rad
/// (the IK's own).
const ORIENTATION_WEIGHT_M: f64 = 0.3;

/// What one swept base pose gives.
#[derive(Clone, Debug)]
struct Probe {
    base: Pose2,
    /// The robot can stand there (torso, other arm and legs keep their clearances).
    standable: bool,
    /// It could, were the legs held to the arm's margin instead of `leg_clearance_m`.
    standable_loose: bool,
    /// Best IK within the joint limits: position error m, orientation error rad, success.
    position_m: f64,
    orientation_rad: f64,
    reached: bool,
    /// The reaching arm keeps the collision margin (false when not reached).
    arm_clear: bool,
    /// Joints past their limits in a solution without limits (empty when the limited IK reaches
    /// or the free one does not either).
    past_limits: Vec<usize>,
    /// The free IK reaches (limits ignored).
    reached_free: bool,
}

impl Probe {
    fn weighted(&self) -> f64 {
        self.position_m + ORIENTATION_WEIGHT_M * self.orientation_rad
    }
}

/// The diagnosis sweep's fixed parts.
pub(super) struct Sweeper<'a> {
    problem: &'a PlanningProblem,
    model: &'a Model,
    arm: ArmModel,
    /// The arm with the legs held only to the collision margin.
    arm_loose: ArmModel,
    /// The arm's chain without joint limits.
    free: IkChain,
    env: &'a ParryVehicle,
}

impl<'a> Sweeper<'a> {
    pub(super) fn new(
        problem: &'a PlanningProblem,
        model: &'a Model,
        arm: &ArmModel,
        env: &'a ParryVehicle,
    ) -> Result<Self, Error> {
        let arm = arm.with_tolerances(
            SAMPLING_POSITION_TOLERANCE_M,
            SAMPLING_ORIENTATION_TOLERANCE_RAD,
        );
        let mut loose_problem = problem.clone();
        loose_problem.settings.leg_clearance_m = problem.settings.collision_margin_m;
        let arm_loose = ArmModel::new(model, &loose_problem)?;
        let mut free = arm.chain().clone();
        for k in 0..free.len() {
            free.lower_rad[k] = -2.0 * PI;
            free.upper_rad[k] = 2.0 * PI;
        }
        Ok(Self {
            problem,
            model,
            arm,
            arm_loose,
            free,
            env,
        })
    }

    /// The diagnosis of target `t`; `sampled_reachable` when stage 1 found cells for it (and
    /// the exact verification failed them).
    pub(super) fn diagnose(&self, t: usize, sampled_reachable: bool) -> Diagnosis {
        let target = &self.problem.targets[t];
        let facing = self.problem.facing_yaw_rad(target);
        let headings: Vec<f64> = (0..SWEEP_HEADINGS)
            .map(|k| facing + 2.0 * PI * k as f64 / SWEEP_HEADINGS as f64)
            .collect();
        let seed = self.problem.settings.seed ^ (t as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let sweeps: Vec<(bool, Vec<Probe>)> = headings
            .par_iter()
            .enumerate()
            .map(|(k, &yaw)| self.sweep_heading(target, yaw, seed ^ k as u64))
            .collect();
        let height_in_reach = sweeps.iter().any(|(in_reach, _)| *in_reach);
        let mut probes: Vec<Probe> = sweeps.into_iter().flat_map(|(_, p)| p).collect();
        if !probes.iter().any(|p| p.standable) {
            probes.extend(self.nearest_standable(target, &headings, seed));
        }
        let closest = self.closest(target, &probes, seed);
        let (blocking, detail) = self.classify(target, &probes, height_in_reach, sampled_reachable);
        Diagnosis {
            closest_m: closest.position_m,
            closest_deg: closest.orientation_rad.to_degrees(),
            closest_base: closest.base,
            closest_standable: closest.standable,
            blocking,
            detail,
        }
    }

    /// The base cells of one heading, serpentine so that each IK starts from its neighbour's
    /// solution; whether the target's height is within the arm's reach at this heading.
    fn sweep_heading(&self, target: &PlanTarget, yaw: f64, seed: u64) -> (bool, Vec<Probe>) {
        let (centre, radius, in_reach) = match self.arm.reach_disk(target, yaw) {
            Some((c, r)) => (c, r, true),
            // Only the closest approach is measured: over the bases within the arm's length.
            None => {
                let p = target.scanner_pose_in_world.translation.vector;
                ([p.x, p.y], self.arm.reach_m(), false)
            }
        };
        let n = (radius / SWEEP_CELL_M).floor() as i32;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut warm: Option<Vec<f64>> = None;
        let mut out = Vec::new();
        for j in -n..=n {
            let row: Vec<i32> = if j.rem_euclid(2) == 0 {
                (-n..=n).collect()
            } else {
                (-n..=n).rev().collect()
            };
            for i in row {
                let (dx, dy) = (f64::from(i) * SWEEP_CELL_M, f64::from(j) * SWEEP_CELL_M);
                if dx.hypot(dy) > radius {
                    continue;
                }
                let base = Pose2::new(centre[0] + dx, centre[1] + dy, yaw);
                let probe = self.probe(target, base, warm.as_deref(), &mut rng);
                warm = Some(probe.1);
                out.push(probe.0);
            }
        }
        (in_reach, out)
    }

    /// Everything about one base pose; also the limited IK's joint angles (the next warm start).
    fn probe(
        &self,
        target: &PlanTarget,
        base: Pose2,
        warm: Option<&[f64]>,
        rng: &mut ChaCha8Rng,
    ) -> (Probe, Vec<f64>) {
        let world_from_base = self.arm.world_from_base(base.xy(), base.yaw_rad);
        let standable = self.arm.body_is_clear(self.env, &world_from_base);
        let standable_loose = standable || self.arm_loose.body_is_clear(self.env, &world_from_base);
        let ik_target = self.arm.ik_target(target, &world_from_base);
        let settings = IkSettings {
            max_iterations: SWEEP_ITERATIONS,
            max_restarts: 1,
            position_tolerance_m: SAMPLING_POSITION_TOLERANCE_M,
            orientation_tolerance_rad: SAMPLING_ORIENTATION_TOLERANCE_RAD,
            ..IkSettings::default()
        };
        let chain = self.arm.chain();
        let mid: Vec<f64> = (0..chain.len())
            .map(|k| 0.5 * (chain.lower_rad[k] + chain.upper_rad[k]))
            .collect();
        let init = warm.unwrap_or(&mid);
        let limited = chain.solve(&ik_target, init, None, &settings, rng).ok();
        let (position_m, orientation_rad, reached, q) = match &limited {
            Some(r) => (
                r.position_error_m,
                r.orientation_error_rad,
                r.success,
                r.q.clone(),
            ),
            None => (f64::INFINITY, PI, false, mid.clone()),
        };
        let arm_clear = reached && self.arm.is_clear(self.env, &world_from_base, &q);
        let (reached_free, past_limits) = if reached {
            (true, Vec::new())
        } else {
            match self.free.solve(&ik_target, &q, None, &settings, rng) {
                Ok(r) if r.success => {
                    let past = (0..chain.len())
                        .filter(|&k| r.q[k] < chain.lower_rad[k] || r.q[k] > chain.upper_rad[k])
                        .collect();
                    (true, past)
                }
                _ => (false, Vec::new()),
            }
        };
        (
            Probe {
                base,
                standable,
                standable_loose,
                position_m,
                orientation_rad,
                reached,
                arm_clear,
                past_limits,
                reached_free,
            },
            q,
        )
    }

    /// When no base within the arm's reach is clear of the body: from the target outwards in
    /// [`MARCH_DIRECTIONS`] directions at each heading, the first base the robot can stand on
    /// (up to [`MARCH_MAX_M`] away), probed.
    fn nearest_standable(&self, target: &PlanTarget, headings: &[f64], seed: u64) -> Vec<Probe> {
        let p = target.scanner_pose_in_world.translation.vector;
        let steps = (MARCH_MAX_M / SWEEP_CELL_M).ceil() as usize;
        headings
            .par_iter()
            .enumerate()
            .flat_map_iter(|(k, &yaw)| {
                let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xA11 ^ k as u64);
                let mut out = Vec::new();
                for d in 0..MARCH_DIRECTIONS {
                    let a = 2.0 * PI * d as f64 / MARCH_DIRECTIONS as f64;
                    let found = (1..=steps).find_map(|i| {
                        let r = i as f64 * SWEEP_CELL_M;
                        let xy = [p.x + r * a.cos(), p.y + r * a.sin()];
                        let world_from_base = self.arm.world_from_base(xy, yaw);
                        self.arm
                            .body_is_clear(self.env, &world_from_base)
                            .then_some(xy)
                    });
                    if let Some(xy) = found {
                        let base = Pose2::new(xy[0], xy[1], yaw);
                        out.push(self.probe(target, base, None, &mut rng).0);
                    }
                }
                out
            })
            .collect()
    }

    /// The closest approach from a base the robot can stand on (any base when there is none),
    /// refined by a pattern search around the best swept cell.
    fn closest(&self, target: &PlanTarget, probes: &[Probe], seed: u64) -> Probe {
        let pool: Vec<&Probe> = if probes.iter().any(|p| p.standable) {
            probes.iter().filter(|p| p.standable).collect()
        } else {
            probes.iter().collect()
        };
        let Some(mut best) = pool
            .iter()
            .min_by(|a, b| a.weighted().total_cmp(&b.weighted()))
            .map(|p| (*p).clone())
        else {
            let p = target.scanner_pose_in_world.translation.vector;
            let base = Pose2::new(p.x, p.y, 0.0);
            return self
                .probe(target, base, None, &mut ChaCha8Rng::seed_from_u64(seed))
                .0;
        };
        let must_stand = best.standable;
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5EED);
        for step in REFINE_STEPS_M {
            let dyaw = step / 0.5;
            loop {
                let b = best.base;
                let moves = [
                    (step, 0.0, 0.0),
                    (-step, 0.0, 0.0),
                    (0.0, step, 0.0),
                    (0.0, -step, 0.0),
                    (0.0, 0.0, dyaw),
                    (0.0, 0.0, -dyaw),
                ];
                let better = moves
                    .iter()
                    .map(|&(dx, dy, da)| {
                        let base = Pose2::new(b.x_m + dx, b.y_m + dy, b.yaw_rad + da);
                        self.probe(target, base, None, &mut rng).0
                    })
                    .filter(|p| p.standable || !must_stand)
                    .min_by(|a, b| a.weighted().total_cmp(&b.weighted()));
                match better {
                    Some(p) if p.weighted() < best.weighted() - 1e-6 => best = p,
                    _ => break,
                }
            }
        }
        best
    }

    /// The blocking constraint and its explanation.
    fn classify(
        &self,
        target: &PlanTarget,
        probes: &[Probe],
        height_in_reach: bool,
        sampled_reachable: bool,
    ) -> (Blocking, String) {
        let s = &self.problem.settings;
        let count = |f: &dyn Fn(&Probe) -> bool| probes.iter().filter(|p| f(p)).count();
        let feasible = count(&|p| p.standable && p.reached && p.arm_clear);
        if sampled_reachable {
            return (
                Blocking::Verification,
                format!(
                    "its sampled base cells reach it within the sampling tolerance ({} mm, {:.1} deg), but none holds at the exact tolerance (0.1 mm, 0.06 deg); try another grid_cell_m or seed",
                    SAMPLING_POSITION_TOLERANCE_M * 1e3,
                    SAMPLING_ORIENTATION_TOLERANCE_RAD.to_degrees()
                ),
            );
        }
        if feasible > 0 {
            return (
                Blocking::Heading,
                format!(
                    "{feasible} of the swept base poses reach it, at headings other than those the planner samples (the vehicle side's, the target's facing one and +-60 deg around the heading that faces the vehicle)"
                ),
            );
        }
        let flange_z = self
            .problem
            .flange_pose_in_world(target)
            .translation
            .vector
            .z;
        if !height_in_reach {
            let above = flange_z > s.base_height_m;
            return (
                Blocking::Reach,
                format!(
                    "the hand would be at z = {:.2} m, {} the arm's reach from the standing base at every heading (arm {:.2} m from the shoulder, base at {:.2} m)",
                    flange_z,
                    if above { "above" } else { "below" },
                    self.arm.reach_m(),
                    s.base_height_m
                ),
            );
        }
        let collides = count(&|p| p.standable && p.reached && !p.arm_clear);
        if collides > 0 {
            return (
                Blocking::ArmCollision,
                format!(
                    "the arm reaches the pose from {collides} base poses the robot can stand on, but comes within collision_margin_m = {} m of the body at each",
                    s.collision_margin_m
                ),
            );
        }
        let past: Vec<&Probe> = probes
            .iter()
            .filter(|p| p.standable && p.reached_free && !p.past_limits.is_empty())
            .collect();
        if let Some(p) = past.first() {
            let names: Vec<&str> = p
                .past_limits
                .iter()
                .map(|&k| self.model.joints[self.arm.chain().joints[k]].name.as_str())
                .collect();
            return (
                Blocking::JointLimit,
                format!(
                    "from {} base poses the robot can stand on, the arm would reach it only past its joint limits ({})",
                    past.len(),
                    names.join(", ")
                ),
            );
        }
        let legs = count(&|p| !p.standable && p.standable_loose && p.reached && p.arm_clear);
        if legs > 0 {
            return (
                Blocking::LegClearance,
                format!(
                    "the arm reaches it only from {legs} base poses where the legs come within leg_clearance_m = {} m of the body",
                    s.leg_clearance_m
                ),
            );
        }
        let body = count(&|p| !p.standable_loose && p.reached);
        if body > 0 {
            return (
                Blocking::BodyCollision,
                format!(
                    "the arm reaches it only from {body} base poses that put the torso or legs into the body (or within collision_margin_m = {} m of it)",
                    s.collision_margin_m
                ),
            );
        }
        (
            Blocking::Reach,
            format!(
                "too far: no base pose within the arm's reach ({:.2} m from the shoulder) brings the scanner to it",
                self.arm.reach_m()
            ),
        )
    }
}
