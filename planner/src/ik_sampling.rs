//! Feasible base positions for one target, eq. (ik): the 9-DoF virtual chain (planar base x, y at
//! the standing height and a fixed yaw, plus the scanner arm's 7 joints), joint limits, and
//! clearance between the robot's collision shapes and the vehicle.
//!
//! Sampling is a deterministic flood fill over a lattice of base cells: coarse seed cells are
//! solved from scratch, then every neighbour of a feasible cell is solved warm-started from that
//! cell's joint angles (notes/planner.md section 3, option a). A reachability pre-filter keeps
//! only cells whose shoulder is within the arm's reach of the flange target. Two solvers:
//! - for a target with its whole scanner pose given, the closed-form solver of the arm
//!   ([`robot::AnalyticArm`], `analytic`): a cell is swept over the arm's self-motion, so it is
//!   decided once, with no random restarts;
//! - for a roll-free target (or an arm without the closed-form structure), damped least squares
//!   with random restarts at the seed cells (`numeric`).
//!
//! A stance's arm angles must also hold the reach margin ([`ArmModel::holds_reach_margin`]):
//! re-solvable when the base sways, as it does while the robot holds the scanner.

use crate::collision::{CollisionCheck, ParryShape, parry_shape};
use crate::error::Error;
use crate::region::{CellMask, Lattice};
use crate::target::{PlanTarget, PlanningProblem};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use robot::math::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use robot::{
    AnalyticArm, IkChain, IkSettings, IkTarget, Model, ON_LIMIT_TOLERANCE_RAD, OrientationTarget,
};
use std::collections::BTreeMap;

mod analytic;
mod exhaustive;
mod numeric;
mod window;

/// Root frame of the virtual arm chain.
pub const CHAIN_ROOT: &str = "base_link";
/// Default flange frame at the tip of the scanner arm (the right hand).
pub const CHAIN_TIP: &str = robot::arm_poses::ArmSide::Right.hand_frame();

/// Cells of a region whose sampled solutions [`ArmModel::has_margin_cell`] checks, deepest
/// first.
const MARGIN_PROBE_CELLS: usize = 32;
/// Iterations of the first, short part of an IK attempt.
const PROBE_ITERATIONS: usize = 10;
/// An attempt continues after the probe only when its position error is below this, m.
const PROBE_CONTINUE_POSITION_M: f64 = 0.02;
/// ... and its orientation error below this, rad.
const PROBE_CONTINUE_ORIENTATION_RAD: f64 = 0.2;
/// Iterations of each warm re-solve of the reach-margin check: those of the arm's re-solve
/// during a hold (near a joint limit or the edge of reach the step is short, and 40 iterations
/// left interior cells of the sedan's regions failing the check).
const MARGIN_ITERATIONS: usize = 150;

/// How hard the sampler tries at each cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SamplingEffort {
    /// Lattice cell size, m.
    pub cell_m: f64,
    /// Spacing of the seed cells that get random restarts, m.
    pub seed_spacing_m: f64,
    /// Random IK attempts at a seed cell.
    pub seed_attempts: usize,
    /// How many feasible neighbours may warm-start a cell before it is given up.
    pub neighbour_tries: u8,
    /// Random attempts added after a failed warm start.
    pub extra_random_attempts: usize,
    /// Iterations per IK attempt at a seed cell.
    pub iterations: usize,
    /// Iterations per warm-started attempt (the neighbour's solution is close).
    pub warm_iterations: usize,
    /// Closed-form solver: samples of the last joint over its range in a cell's sweep.
    pub last_joint_samples: usize,
    /// Closed-form solver: branches a sweep without a solution refines (those that came
    /// closest to the joint limits).
    pub refined_branches: usize,
    /// Closed-form solver: golden-section steps of each refinement.
    pub refine_steps: usize,
}

impl SamplingEffort {
    /// The planner's working effort at lattice cell `cell_m`.
    pub fn working(cell_m: f64) -> Self {
        Self {
            cell_m,
            seed_spacing_m: 0.1,
            seed_attempts: 6,
            neighbour_tries: 2,
            extra_random_attempts: 0,
            iterations: 60,
            warm_iterations: 60,
            last_joint_samples: 17,
            refined_branches: 4,
            refine_steps: 6,
        }
    }

    /// A much denser and more thorough reference (for fidelity measurements).
    pub fn reference(cell_m: f64) -> Self {
        Self {
            cell_m,
            seed_spacing_m: 0.04,
            seed_attempts: 12,
            neighbour_tries: 4,
            extra_random_attempts: 1,
            iterations: 100,
            warm_iterations: 100,
            last_joint_samples: 49,
            refined_branches: 8,
            refine_steps: 12,
        }
    }
}

/// The outcome of sampling one target's region.
#[derive(Clone, Debug)]
pub struct RegionSample {
    /// Feasible cells.
    pub mask: CellMask,
    /// The arm angles found at each feasible cell, rad.
    pub solutions: BTreeMap<(i32, i32), Vec<f64>>,
    /// Work counters.
    pub counts: SamplingCounts,
}

impl RegionSample {
    /// No feasible cell (the target is out of reach at this heading), with the work `counts`.
    pub(crate) fn empty(lattice: Lattice, counts: SamplingCounts) -> Self {
        Self {
            mask: CellMask::empty(lattice),
            solutions: BTreeMap::new(),
            counts,
        }
    }
}

/// Counters of one sampling run.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct SamplingCounts {
    /// Cells inside the reach pre-filter.
    pub cells_in_reach: usize,
    /// Cells on which IK was run at least once.
    pub cells_solved: usize,
    /// IK attempts (warm or random).
    pub ik_attempts: usize,
    /// IK iterations over all attempts.
    pub ik_iterations: usize,
    /// Collision checks of IK solutions.
    pub collision_checks: usize,
    /// Feasible cells.
    pub cells_feasible: usize,
    /// Reach-margin checks ([`ArmModel::holds_reach_margin`]) of IK solutions.
    pub margin_checks: usize,
}

/// The arm, its collision shapes and the target conventions, ready to solve eq. (ik) at a base pose.
#[derive(Clone)]
pub struct ArmModel {
    chain: IkChain,
    /// The chain's closed-form solver, when it has the structure ([`AnalyticArm::new`]).
    analytic: Option<AnalyticArm>,
    base_height_m: f64,
    flange_from_scanner: Isometry3<f64>,
    optical_axis_in_scanner: Unit<Vector3<f64>>,
    shoulder_in_base: Vector3<f64>,
    reach_m: f64,
    /// Shapes that do not move with the arm, in the base frame.
    static_shapes: Vec<(Isometry3<f64>, ParryShape)>,
    /// The legs' shapes (base frame, standing posture), checked with `leg_clearance_m`.
    leg_shapes: Vec<(Isometry3<f64>, ParryShape)>,
    /// Arm link k: (base_from_parent of the first link if k = 0, joint placement, axis).
    arm_links: Vec<(Isometry3<f64>, Unit<Vector3<f64>>)>,
    base_from_arm_parent: Isometry3<f64>,
    /// Shapes on arm link k: (k, body_from_shape, shape).
    arm_shapes: Vec<(usize, ParryShape)>,
    margin_m: f64,
    /// Clearance of the legs, m.
    leg_margin_m: f64,
    /// IK position tolerance, m (tight by default; [`ArmModel::with_tolerances`] loosens it).
    position_tolerance_m: f64,
    /// IK orientation tolerance, rad.
    orientation_tolerance_rad: f64,
    /// Base offset a stance must tolerate along each horizontal axis, m.
    reach_margin_m: f64,
    /// Base turn a stance must tolerate, rad.
    reach_margin_rad: f64,
}

impl std::fmt::Debug for ArmModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ArmModel")
            .field("reach_m", &self.reach_m)
            .field("shoulder_in_base", &self.shoulder_in_base)
            .finish()
    }
}

/// One region to sample ([`ArmModel::sample_region`]): a target seen from a heading on a
/// lattice, with the vehicle to keep clear of and the effort.
#[derive(Clone, Copy)]
struct RegionRequest<'a> {
    env: &'a dyn CollisionCheck,
    target: &'a PlanTarget,
    yaw_rad: f64,
    lattice: &'a Lattice,
    effort: &'a SamplingEffort,
}

/// The IK attempts of [`ArmModel::solve_at`] at one base pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkAttempts<'a> {
    /// Angles to start from first (a neighbouring cell's solution), rad.
    pub warm: Option<&'a [f64]>,
    /// Random starts after the warm one.
    pub random: usize,
    /// Iterations per attempt.
    pub iterations: usize,
    /// Whether the solution must also hold the reach margin.
    pub margin: bool,
}

/// A base position with the arm angles that reach a target from it.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmSolution {
    /// Chain joint angles, rad (chain order: zarm_r1..r7).
    pub q_rad: Vec<f64>,
    /// Position error, m.
    pub position_error_m: f64,
    /// Orientation error, rad.
    pub orientation_error_rad: f64,
}

impl ArmModel {
    /// Builds the arm model from the robot and the problem's tool conventions.
    pub fn new(model: &Model, problem: &PlanningProblem) -> Result<Self, Error> {
        let chain = IkChain::new(model, CHAIN_ROOT, &problem.hand_frame)?;
        let mut data = robot::Data::new(model);
        // The legs and the other arm in the standing posture the robot scans in: its bent knees
        // reach 9 cm further forward than straight legs, and stances checked with straight legs
        // put the thighs into the car.
        let q0 = robot::standing::standing_configuration(model, problem.settings.base_height_m)
            .map_err(|e| Error::Instance(format!("standing posture: {e}")))?;
        robot::forward_kinematics(model, &mut data, q0.as_slice())?;
        let arm_bodies: Vec<usize> = chain.joints.iter().map(|&j| model.joints[j].body).collect();
        let root_body = model.frames[model.frame_id(CHAIN_ROOT)?].body;
        let world_from_root = data.world_from_body[root_body];
        let root_from_world = world_from_root.inverse();
        let first = arm_bodies[0];
        let parent = model.bodies[first]
            .parent
            .ok_or(Error::Instance("the arm's first link has no parent".into()))?;
        let base_from_arm_parent = root_from_world * data.world_from_body[parent];
        let arm_links = arm_bodies
            .iter()
            .map(|&b| {
                let j = &model.joints[model.bodies[b].joint.expect("arm body has a joint")];
                (model.bodies[b].parent_from_joint, j.axis)
            })
            .collect();
        // Reach: sum of the distances between consecutive joint origins, shoulder to flange.
        let mut origins: Vec<Vector3<f64>> = arm_bodies
            .iter()
            .map(|&b| {
                (root_from_world * data.world_from_body[b])
                    .translation
                    .vector
            })
            .collect();
        let tip_frame = model.frame_id(&problem.hand_frame)?;
        origins.push(
            (root_from_world * data.world_from_frame[tip_frame])
                .translation
                .vector,
        );
        let reach_m = origins
            .windows(2)
            .map(|w| (w[1] - w[0]).norm())
            .sum::<f64>();
        let shoulder_in_base = origins[0];
        // Leg bodies: every body from a sole up to the floating base.
        let mut leg_bodies = Vec::new();
        for sole in robot::standing::SOLE_FRAMES {
            let mut b = Some(model.frames[model.frame_id(sole)?].body);
            while let Some(body) = b {
                let parent = model.bodies[body].parent;
                if parent.is_some() {
                    leg_bodies.push(body);
                }
                b = parent;
            }
        }
        let mut static_shapes = Vec::new();
        let mut leg_shapes = Vec::new();
        let mut arm_shapes = Vec::new();
        for (b, body) in model.bodies.iter().enumerate() {
            for c in &body.collisions {
                let shape = parry_shape(&Isometry3::identity(), &c.geometry)
                    .map_err(|e| Error::Instance(format!("robot link {}: {e}", c.link)))?;
                let shape = ParryShape {
                    pose: c.body_from_shape * shape.pose,
                    ..shape
                };
                if let Some(k) = arm_bodies.iter().position(|&a| a == b) {
                    arm_shapes.push((k, shape));
                } else if leg_bodies.contains(&b) {
                    leg_shapes.push((root_from_world * data.world_from_body[b], shape));
                } else {
                    let base_from_body = root_from_world * data.world_from_body[b];
                    static_shapes.push((base_from_body, shape));
                }
            }
        }
        Ok(Self {
            analytic: AnalyticArm::new(&chain),
            chain,
            base_height_m: problem.settings.base_height_m,
            flange_from_scanner: problem.flange_from_scanner,
            optical_axis_in_scanner: problem.optical_axis_in_scanner,
            shoulder_in_base,
            reach_m,
            static_shapes,
            leg_shapes,
            leg_margin_m: problem.settings.leg_clearance_m,
            arm_links,
            base_from_arm_parent,
            arm_shapes,
            margin_m: problem.settings.collision_margin_m,
            position_tolerance_m: IkSettings::default().position_tolerance_m,
            orientation_tolerance_rad: IkSettings::default().orientation_tolerance_rad,
            reach_margin_m: problem.settings.reach_margin_m,
            reach_margin_rad: problem.settings.reach_margin_rad,
        })
    }

    /// Whether the arm angles `q_rad` that reach `target` from `world_from_base` stay re-solvable
    /// when the base is offset by the reach margin: moved by `reach_margin_m` along each of its
    /// horizontal axes, either way, and turned by `reach_margin_rad` about its vertical, either
    /// way. Each offset gets a warm re-solve from `q_rad` at the exact IK
    /// tolerances (0.1 mm, 1 mrad; the sampling tolerance would pass a target a fraction of a
    /// millimetre out of reach), retried with the joints on a limit held there. A robot
    /// standing on its stance sways by about this much while it holds the scanner; from a pose
    /// at the edge of the arm's reach, or with joints on their limits, the re-solve from the
    /// measured base then fails or stays off target. True when the margin is zero.
    pub fn holds_reach_margin(
        &self,
        target: &PlanTarget,
        world_from_base: &Isometry3<f64>,
        q_rad: &[f64],
        rng: &mut ChaCha8Rng,
        counts: &mut SamplingCounts,
    ) -> bool {
        let (m, a) = (self.reach_margin_m, self.reach_margin_rad);
        if m <= 0.0 && a <= 0.0 {
            return true;
        }
        counts.margin_checks += 1;
        let settings = IkSettings {
            max_iterations: MARGIN_ITERATIONS,
            max_restarts: 0,
            ..IkSettings::default()
        };
        // Horizontal offsets only: the walking controller holds the base height, and the sedan's
        // low door seams, which a base 1 cm higher no longer reaches, are scanned within 0.8 mm.
        robot::sway_offsets(m, 0.0, a).iter().all(|offset| {
            let moved = world_from_base * offset;
            let ik_target = self.ik_target(target, &moved);
            // Joints on a limit stall the clamped least-squares step: a failed re-solve is tried
            // once more with them held on the limit (as the arm's hold re-solve does).
            match self.chain.solve_with_limit_retry(
                &ik_target,
                q_rad,
                ON_LIMIT_TOLERANCE_RAD,
                &settings,
                rng,
            ) {
                Ok(r) => {
                    counts.ik_attempts += r.solves();
                    counts.ik_iterations += r.iterations();
                    r.success()
                }
                // Refused (q_rad not of the chain's length): the pose does not hold.
                Err(_) => {
                    counts.ik_attempts += 1;
                    false
                }
            }
        })
    }

    /// Whether a sampled region has a cell whose solution holds the arm's reach margin
    /// ([`holds_reach_margin`](Self::holds_reach_margin)), trying its `MARGIN_PROBE_CELLS`
    /// deepest cells (deepest first): a region's deep cells are the ones a tolerance circle's
    /// centre lands on. The checks are counted in the region's counters.
    pub fn has_margin_cell(
        &self,
        target: &PlanTarget,
        yaw_rad: f64,
        r: &mut RegionSample,
        seed: u64,
    ) -> bool {
        let lattice = r.mask.lattice;
        let poly = crate::region::EdgePolygon::of_mask(&r.mask);
        let mut cells: Vec<((i32, i32), f64)> = r
            .mask
            .cells()
            .map(|(i, j)| ((i, j), poly.boundary_distance(lattice.centre(i, j))))
            .collect();
        cells.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        let (solutions, counts) = (&r.solutions, &mut r.counts);
        cells.iter().take(MARGIN_PROBE_CELLS).any(|&((i, j), _)| {
            let Some(q) = solutions.get(&(i, j)) else {
                return false;
            };
            let base = self.world_from_base(lattice.centre(i, j), yaw_rad);
            let cell_seed = crate::plan::mix(seed, i as i64 as u64, j as i64 as u64);
            let mut rng = ChaCha8Rng::seed_from_u64(cell_seed);
            self.holds_reach_margin(target, &base, q, &mut rng, counts)
        })
    }

    /// The same arm with other IK tolerances (m, rad): region sampling may use looser ones than
    /// the exact verification at circle centres.
    pub fn with_tolerances(&self, position_m: f64, orientation_rad: f64) -> Self {
        Self {
            position_tolerance_m: position_m,
            orientation_tolerance_rad: orientation_rad,
            ..self.clone()
        }
    }

    /// The same arm sampled with the numeric solver only (random restarts and warm-started
    /// damped least squares), as for an arm without a closed-form solver: a reference
    /// independent of [`AnalyticArm`].
    pub fn numeric_only(&self) -> Self {
        Self {
            analytic: None,
            ..self.clone()
        }
    }

    /// Whether region sampling uses the closed-form solver.
    pub fn has_analytic(&self) -> bool {
        self.analytic.is_some()
    }

    /// The arm's reach from its shoulder joint to the flange, m (an upper bound).
    pub fn reach_m(&self) -> f64 {
        self.reach_m
    }

    /// The IK chain (7 arm joints).
    pub fn chain(&self) -> &IkChain {
        &self.chain
    }

    /// World pose of the base at `(x, y)` with heading `yaw_rad`, at the standing height.
    pub fn world_from_base(&self, xy: [f64; 2], yaw_rad: f64) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(xy[0], xy[1], self.base_height_m),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_rad),
        )
    }

    /// The flange pose that puts the scanner on `target` (at its nominal roll), seen from a base
    /// pose.
    pub fn base_from_flange(
        &self,
        target: &PlanTarget,
        world_from_base: &Isometry3<f64>,
    ) -> Isometry3<f64> {
        world_from_base.inverse()
            * target.scanner_pose_in_world
            * self.flange_from_scanner.inverse()
    }

    /// The IK target for `target` seen from a base pose.
    pub fn ik_target(&self, target: &PlanTarget, world_from_base: &Isometry3<f64>) -> IkTarget {
        let base_from_scanner = world_from_base.inverse() * target.scanner_pose_in_world;
        let base_from_flange = base_from_scanner * self.flange_from_scanner.inverse();
        if target.roll_free {
            // The flange position is taken at the nominal roll: exact when the tool offset lies on
            // the optical axis.
            let axis_in_tip = Unit::new_normalize(
                self.flange_from_scanner.rotation * self.optical_axis_in_scanner.into_inner(),
            );
            let direction_in_root = Unit::new_normalize(
                base_from_scanner.rotation * self.optical_axis_in_scanner.into_inner(),
            );
            IkTarget {
                position_in_root: base_from_flange.translation.vector,
                orientation: OrientationTarget::Axis {
                    axis_in_tip,
                    direction_in_root,
                },
            }
        } else {
            IkTarget::pose(&base_from_flange)
        }
    }

    /// The horizontal disk of base positions (centre, radius) from which the shoulder can be
    /// within reach of the target's flange; `None` when the height alone is out of reach.
    pub fn reach_disk(&self, target: &PlanTarget, yaw_rad: f64) -> Option<([f64; 2], f64)> {
        let flange = (target.scanner_pose_in_world * self.flange_from_scanner.inverse())
            .translation
            .vector;
        let s =
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_rad) * self.shoulder_in_base;
        let dz = flange.z - (self.base_height_m + s.z);
        let r2 = self.reach_m * self.reach_m - dz * dz;
        if r2 <= 0.0 {
            return None;
        }
        Some(([flange.x - s.x, flange.y - s.y], r2.sqrt()))
    }

    /// Whether the shapes that do not move with the arm keep their clearance with the base at
    /// `world_from_base`: the torso and the other arm the collision margin, the legs
    /// `leg_clearance_m`. A cheap test before any IK, and what makes a cell a possible stance.
    pub fn body_is_clear(
        &self,
        env: &dyn CollisionCheck,
        world_from_base: &Isometry3<f64>,
    ) -> bool {
        let posed: Vec<(Isometry3<f64>, &ParryShape)> = self
            .static_shapes
            .iter()
            .map(|(base_from_body, s)| (world_from_base * base_from_body * s.pose, s))
            .collect();
        env.is_clear(&posed, self.margin_m)
            && self.legs_are_clear(env, world_from_base, self.leg_margin_m)
    }

    /// Whether the legs in the standing posture keep `margin_m` from the vehicle.
    fn legs_are_clear(
        &self,
        env: &dyn CollisionCheck,
        world_from_base: &Isometry3<f64>,
        margin_m: f64,
    ) -> bool {
        let posed: Vec<(Isometry3<f64>, &ParryShape)> = self
            .leg_shapes
            .iter()
            .map(|(base_from_body, s)| (world_from_base * base_from_body * s.pose, s))
            .collect();
        env.is_clear(&posed, margin_m)
    }

    /// Whether the robot with arm angles `q_rad` at `world_from_base` keeps the collision margin.
    pub fn is_clear(
        &self,
        env: &dyn CollisionCheck,
        world_from_base: &Isometry3<f64>,
        q_rad: &[f64],
    ) -> bool {
        let mut posed: Vec<(Isometry3<f64>, &ParryShape)> =
            Vec::with_capacity(self.static_shapes.len() + self.arm_shapes.len());
        for (base_from_body, s) in &self.static_shapes {
            posed.push((world_from_base * base_from_body * s.pose, s));
        }
        let mut link_poses = Vec::with_capacity(self.arm_links.len());
        let mut t = world_from_base * self.base_from_arm_parent;
        for (k, (placement, axis)) in self.arm_links.iter().enumerate() {
            t = t * placement * UnitQuaternion::from_axis_angle(axis, q_rad[k]);
            link_poses.push(t);
        }
        for (k, s) in &self.arm_shapes {
            posed.push((link_poses[*k] * s.pose, s));
        }
        // The legs keep only the arm's margin here: this check also serves the arm's motions
        // at a stance the robot already stands on; the stance's leg clearance is
        // `body_is_clear`'s.
        env.is_clear(&posed, self.margin_m)
            && self.legs_are_clear(env, world_from_base, self.margin_m)
    }

    /// [`is_clear`](Self::is_clear) at a base pose that [`body_is_clear`](Self::body_is_clear)
    /// passed: the shapes that do not move with the arm kept their margin there (and the legs
    /// their larger leg clearance), so only the arm's shapes are left to check.
    pub(crate) fn is_clear_given_body(
        &self,
        env: &dyn CollisionCheck,
        world_from_base: &Isometry3<f64>,
        q_rad: &[f64],
    ) -> bool {
        if self.leg_margin_m < self.margin_m {
            return self.is_clear(env, world_from_base, q_rad);
        }
        let mut t = world_from_base * self.base_from_arm_parent;
        let mut link_poses = Vec::with_capacity(self.arm_links.len());
        for (k, (placement, axis)) in self.arm_links.iter().enumerate() {
            t = t * placement * UnitQuaternion::from_axis_angle(axis, q_rad[k]);
            link_poses.push(t);
        }
        let posed: Vec<(Isometry3<f64>, &ParryShape)> = self
            .arm_shapes
            .iter()
            .map(|(k, s)| (link_poses[*k] * s.pose, s))
            .collect();
        env.is_clear(&posed, self.margin_m)
    }

    /// Solves eq. (ik) at one base pose: the warm start first (if any), then the random starts;
    /// returns the first solution that meets the tolerances, keeps clear and, with
    /// `attempts.margin`, holds the reach margin
    /// ([`holds_reach_margin`](Self::holds_reach_margin): the attempts go on past clear
    /// solutions that do not; what a stance's arm angles must meet).
    pub fn solve_at(
        &self,
        env: &dyn CollisionCheck,
        target: &PlanTarget,
        world_from_base: &Isometry3<f64>,
        attempts: &IkAttempts<'_>,
        rng: &mut ChaCha8Rng,
        counts: &mut SamplingCounts,
    ) -> Option<ArmSolution> {
        let IkAttempts {
            warm,
            random: random_attempts,
            iterations,
            margin,
        } = *attempts;
        if !self.body_is_clear(env, world_from_base) {
            return None;
        }
        let ik_target = self.ik_target(target, world_from_base);
        let settings = IkSettings {
            max_iterations: iterations,
            max_restarts: 0,
            position_tolerance_m: self.position_tolerance_m,
            orientation_tolerance_rad: self.orientation_tolerance_rad,
            ..IkSettings::default()
        };
        let n = self.chain.len();
        let mid: Vec<f64> = (0..n)
            .map(|k| 0.5 * (self.chain.lower_rad[k] + self.chain.upper_rad[k]))
            .collect();
        let total = usize::from(warm.is_some()) + random_attempts;
        for a in 0..total {
            let init: Vec<f64> = if a == 0 && warm.is_some() {
                warm.unwrap_or(&mid).to_vec()
            } else {
                use rand::Rng;
                (0..n)
                    .map(|k| rng.gen_range(self.chain.lower_rad[k]..=self.chain.upper_rad[k]))
                    .collect()
            };
            counts.ik_attempts += 1;
            // A warm start gets a short probe first; only one that is getting close gets the rest
            // of its iterations (most failures are cells out of reach, which never get close).
            let warm_attempt = a == 0 && warm.is_some();
            let probe = IkSettings {
                max_iterations: if warm_attempt {
                    iterations.min(PROBE_ITERATIONS)
                } else {
                    iterations
                },
                ..settings
            };
            let Ok(mut r) = self.chain.solve(&ik_target, &init, None, &probe, rng) else {
                return None;
            };
            counts.ik_iterations += r.iterations;
            if !r.success
                && warm_attempt
                && iterations > PROBE_ITERATIONS
                && r.position_error_m < PROBE_CONTINUE_POSITION_M
                && r.orientation_error_rad < PROBE_CONTINUE_ORIENTATION_RAD
            {
                let rest = IkSettings {
                    max_iterations: iterations - PROBE_ITERATIONS,
                    ..settings
                };
                let Ok(r2) = self.chain.solve(&ik_target, &r.q, None, &rest, rng) else {
                    return None;
                };
                counts.ik_iterations += r2.iterations;
                r = r2;
            }
            if !r.success {
                continue;
            }
            counts.collision_checks += 1;
            if self.is_clear(env, world_from_base, &r.q)
                && (!margin || self.holds_reach_margin(target, world_from_base, &r.q, rng, counts))
            {
                return Some(ArmSolution {
                    q_rad: r.q,
                    position_error_m: r.position_error_m,
                    orientation_error_rad: r.orientation_error_rad,
                });
            }
        }
        None
    }

    /// Samples the feasible base cells for `target` at heading `yaw_rad` on `lattice`.
    pub fn sample_region(
        &self,
        env: &dyn CollisionCheck,
        target: &PlanTarget,
        yaw_rad: f64,
        lattice: &Lattice,
        effort: &SamplingEffort,
        seed: u64,
    ) -> RegionSample {
        // A roll-free target leaves the closed-form solver a second free angle (the roll) to
        // sweep at every undecided cell, which costs more than the numeric flood's warm starts:
        // it is sampled numerically.
        let req = RegionRequest {
            env,
            target,
            yaw_rad,
            lattice,
            effort,
        };
        if let Some(analytic) = self.analytic.as_ref().filter(|_| !target.roll_free) {
            return self.sample_region_analytic(analytic, &req);
        }
        self.sample_region_numeric(&req, seed)
    }
}
