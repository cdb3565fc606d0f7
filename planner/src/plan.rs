//! The whole pipeline ([`plan`]): IK-sampled regions, overlaps, tolerance circles, travel costs,
//! selection, and the [`Plan`] that `plan.json` holds.

use crate::circle_stage::CircleInput;
use crate::collision::ParryVehicle;
use crate::error::Error;
use crate::ik_sampling::{ArmModel, SamplingEffort};
use crate::overlap::{Arrangement, Piece, Region};
use crate::reachability::Sampled;
use crate::region::{EdgePolygon, Lattice};
use crate::route::Route;
use crate::select_stage::SelectInput;
use crate::selection::baseline::NaiveCost;
use crate::settings::{CostModel, TravelDistance};
use crate::stats::PlannerStats;
use crate::target::PlanningProblem;
use crate::tolerance_circle::Candidate;
use crate::travel::TravelMap;
use rayon::prelude::*;
use robot::Model;
use robot::arm_poses::ArmSide;
use robot::planar::Pose2;
use robot::timing::MoveLimits;
use serde::Serialize;
use std::f64::consts::FRAC_PI_2;
use std::time::Instant;

/// How stances are selected and ordered. One spelling everywhere (files, reports, the command
/// line): [`Method::name`], which `Display` and serde give too.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// MIP with 2-cycle cuts and a sub-tour cut loop (exact, the default).
    Mip,
    /// The paper's MIP with MTZ order constraints (exact, weaker relaxation).
    MipMtz,
    /// Greedy cover + local search (no optimality proof).
    Heuristic,
    /// One stance per target at its own region's circle, in target order (paper V.C.1).
    Naive,
}

impl Method {
    /// Every method, in the order the command line lists them.
    pub const ALL: [Method; 4] = [
        Method::Mip,
        Method::MipMtz,
        Method::Heuristic,
        Method::Naive,
    ];

    /// The method's name: `mip`, `mip-mtz`, `heuristic`, `naive`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Mip => "mip",
            Method::MipMtz => "mip-mtz",
            Method::Heuristic => "heuristic",
            Method::Naive => "naive",
        }
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A stance in the sequence the controller and trial runner consume.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Stance {
    /// Base position `(x, y)` in the world, m.
    pub centre_m: [f64; 2],
    /// Base heading, rad.
    pub yaw_rad: f64,
    /// Tolerance radius: anywhere this close to the centre still reaches every target, m.
    pub tolerance_radius_m: f64,
    /// Targets served (indices into `Plan::targets`).
    pub targets: Vec<usize>,
    /// Their ids.
    pub target_ids: Vec<String>,
    /// Arm angles reaching each target from the centre, rad (`zarm_r1..r7`).
    pub arm_q_rad: Vec<Vec<f64>>,
}

/// Ordered stances from the start pose to the end pose.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StanceSequence {
    /// Start pose.
    pub start: Pose2,
    /// The stances in visiting order.
    pub stances: Vec<Stance>,
    /// End pose.
    pub end: Pose2,
}

/// A target as written to `plan.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TargetOut {
    /// Target id.
    pub id: String,
    /// Scanner position in the world, m.
    pub position_m: [f64; 3],
    /// Scanner orientation quaternion `x, y, z, w`.
    pub quaternion_xyzw: [f64; 4],
    /// Roll about the optical axis free.
    pub roll_free: bool,
    /// Heading group.
    pub group: usize,
    /// Base heading used for this target, rad.
    pub yaw_rad: f64,
}

/// A region polygon as written to `plan.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RegionOut {
    /// Target index.
    pub target: usize,
    /// Target id.
    pub target_id: String,
    /// Heading group.
    pub group: usize,
    /// Base heading, rad.
    pub yaw_rad: f64,
    /// Area, m^2.
    pub area_m2: f64,
    /// Contour rings (outer counter-clockwise, holes clockwise), vertices in m.
    pub rings: Vec<Vec<[f64; 2]>>,
}

/// The MIP instance as written to `plan.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct InstanceOut {
    /// Candidate indices (into `Plan::candidates`) in instance order.
    pub candidates: Vec<usize>,
    /// Coverage matrix `W`, targets x candidates.
    pub coverage: Vec<Vec<u8>>,
    /// Distance matrix `d_ij`, m (node 0 start, 1..=m candidates, m+1 end).
    pub distance_m: Vec<Vec<f64>>,
    /// How distances were measured.
    pub travel_distance: TravelDistance,
    /// What the costs are.
    pub cost_model: CostModel,
    /// Travel time matrix, s (same nodes as `distance_m`).
    pub travel_time_s: Vec<Vec<f64>>,
    /// Cost of a stop at each candidate, s.
    pub stop_time_s: Vec<f64>,
    /// `lambda`, s.
    pub lambda_s: f64,
}

/// The planner's result.
#[derive(Clone, Debug, Serialize)]
pub struct Plan {
    /// Method used.
    pub method: Method,
    /// Targets with their scanner poses.
    pub targets: Vec<TargetOut>,
    /// Region polygons, one per target.
    pub regions: Vec<RegionOut>,
    /// Pieces of the arrangement.
    pub pieces: Vec<Piece>,
    /// Candidate stances (tolerance circles).
    pub candidates: Vec<Candidate>,
    /// The selection instance.
    pub instance: InstanceOut,
    /// The chosen stances.
    pub stances: StanceSequence,
    /// Objective of the chosen stances, s.
    pub objective: f64,
    /// Best proven lower bound, s (`null` when none).
    pub bound: f64,
    /// Relative gap.
    pub gap: f64,
    /// Whether the optimum was proven.
    pub proven_optimal: bool,
    /// The naive baseline's cost on the same problem (for comparison).
    pub naive: NaiveCost,
    /// The route the trial walks: each leg's timed path, each stance's work, and the predicted
    /// task time.
    pub route: Route,
    /// The full walk as a polyline (the route's legs), m.
    pub path_m: Vec<[f64; 2]>,
    /// Walked distance, m.
    pub path_length_m: f64,
    /// The vehicle's ground footprint (convex hull), m.
    pub footprint_m: Vec<[f64; 2]>,
    /// The inflated footprint the walk avoids, m.
    pub inflated_footprint_m: Vec<[f64; 2]>,
    /// Lattice cell size, m.
    pub grid_cell_m: f64,
    /// Timings and counters.
    pub stats: PlannerStats,
    /// Targets left out because no base position reaches them (only with
    /// [`crate::PlanOptions::skip_unreachable`]), each with its diagnosis; their indices are
    /// those of the problem given, not of [`Plan::targets`].
    pub skipped: Vec<crate::reachability::Unreachable>,
}

/// Plans with the shipped Kuavo 4Pro model.
pub fn plan(problem: &PlanningProblem, method: Method) -> Result<Plan, Error> {
    let model = robot::kuavo_4pro()?;
    plan_with_model(problem, &model, method, &|_| {})
}

/// IK position tolerance while sampling regions, m (the centres are verified at 0.1 mm).
pub const SAMPLING_POSITION_TOLERANCE_M: f64 = 1e-3;
/// IK orientation tolerance while sampling regions, rad (verified at 1 mrad).
pub const SAMPLING_ORIENTATION_TOLERANCE_RAD: f64 = 1e-2;

pub(crate) fn mix(seed: u64, a: u64, b: u64) -> u64 {
    seed ^ a.wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ b.wrapping_mul(0xD6E8_FEB8_6659_FD93)
        ^ 0x5851_F42D_4C95_7F2D
}

/// The heading that faces a target: along its optical axis projected on the ground, or, for a
/// target seen from above or below (axis within about 17 degrees of vertical), toward the
/// vehicle's nearest side.
pub(crate) fn facing_yaw(
    problem: &PlanningProblem,
    t: &crate::target::PlanTarget,
    travel: &TravelMap,
) -> f64 {
    let axis = t.scanner_pose_in_world.rotation * problem.optical_axis_in_scanner.into_inner();
    if axis.x.hypot(axis.y) < 0.3 * axis.norm() {
        let p = t.scanner_pose_in_world.translation.vector;
        if let Some(yaw) = travel.facing_footprint_rad([p.x, p.y]) {
            return yaw;
        }
    }
    problem.facing_yaw_rad(t)
}

/// Snaps a facing heading to the nearest side of the vehicle (multiples of 90 degrees from its
/// principal axis): targets on one side share a heading.
pub(crate) fn side_of(yaw: f64, axis: f64) -> (usize, f64) {
    let k = ((yaw - axis) / FRAC_PI_2).round();
    let side = (k as i64).rem_euclid(4) as usize;
    (side, axis + k * FRAC_PI_2)
}

/// Plans with a given robot model; `progress` receives a line when each stage starts. A target
/// no base position reaches fails the plan with [`Error::Unreachable`], which explains it
/// ([`crate::plan_with_options`] can plan the others instead).
pub fn plan_with_model(
    problem: &PlanningProblem,
    model: &Model,
    method: Method,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<Plan, Error> {
    crate::reachability::plan_with_options(problem, model, method, &Default::default(), progress)
}

/// The setup (after the resource check of [`crate::budget`]) and stage 1: each target's
/// IK-sampled region; a target no cell reaches gets an empty one.
pub(crate) fn sample_stage(
    problem: &PlanningProblem,
    model: &Model,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<Sampled, Error> {
    let t_all = Instant::now();
    problem.validate()?;
    let s = &problem.settings;
    let arm = ArmModel::new(model, problem)?;
    crate::budget::check(s, problem.targets.len(), arm.reach_m())?;
    let sampler = arm.with_tolerances(
        SAMPLING_POSITION_TOLERANCE_M,
        SAMPLING_ORIENTATION_TOLERANCE_RAD,
    );
    let env = ParryVehicle::new(&problem.vehicle)?;
    let travel = TravelMap::new(
        &problem.vehicle,
        s.robot_half_width_m + s.footprint_margin_m,
        s.travel_distance,
    );
    let lattice = Lattice::new(s.grid_cell_m);
    let effort = SamplingEffort::working(s.grid_cell_m);
    let mut stats = PlannerStats::default();
    let n = problem.targets.len();

    // Stage 1: IK-sampled regions.
    progress(&format!(
        "IK: sampling feasible base regions of {n} targets"
    ));
    let t_ik = Instant::now();
    let axis = travel.principal_axis_rad();
    let samples: Vec<(usize, f64, crate::ik_sampling::RegionSample, bool)> = problem
        .targets
        .par_iter()
        .enumerate()
        .map(|(t, target)| {
            let facing = facing_yaw(problem, target, &travel);
            let (side, yaw) = side_of(facing, axis);
            let seed = mix(s.seed, t as u64, 1);
            // A small region can fall between the seed cells: seed densely before giving up on
            // the side's heading.
            let dense = SamplingEffort {
                seed_spacing_m: 2.0 * s.grid_cell_m,
                seed_attempts: 4,
                ..effort
            };
            // Headings in order of preference: the side's; failing that, this target faced
            // squarely, in a group of its own; last, the heading that faces the vehicle from the
            // target's position, turned by up to 60 degrees either way. The first whose region
            // has a cell that holds the reach margin is taken: an edge-of-reach sliver at one
            // heading (a seam seen from above, at the first heading that reaches it at all)
            // loses the target when the base sways, where a heading turned further has a
            // region the size of a tolerance circle.
            let p = target.scanner_pose_in_world.translation.vector;
            let y3 = travel.facing_footprint_rad([p.x, p.y]).unwrap_or(facing);
            let mut tries: Vec<(usize, f64, &SamplingEffort)> =
                vec![(side, yaw, &dense), (4 + t, facing, &effort)];
            for off in [0.0, 1.0, -1.0, 2.0, -2.0] {
                tries.push((4 + t, y3 + off * std::f64::consts::FRAC_PI_6, &dense));
            }
            let holds = |r: &mut crate::ik_sampling::RegionSample, y: f64| {
                !r.mask.is_empty() && arm.has_margin_cell(target, y, r, seed)
            };
            let mut first = sampler.sample_region(&env, target, yaw, &lattice, &effort, seed);
            if holds(&mut first, yaw) {
                return (side, yaw, first, true);
            }
            // The first heading that reaches the target at all, margin or not (else the last
            // one tried, with an empty region).
            let mut fallback = (side, yaw, first);
            for (group, y, e) in tries {
                let mut r = sampler.sample_region(&env, target, y, &lattice, e, seed);
                if holds(&mut r, y) {
                    return (group, y, r, true);
                }
                if fallback.2.mask.is_empty() {
                    fallback = (group, y, r);
                }
            }
            // No heading keeps the reach margin: plan on the reachable cells without it (an
            // edge-of-reach stance is better than none).
            let (group, y, r) = fallback;
            (group, y, r, false)
        })
        .collect();
    let mut regions = Vec::with_capacity(n);
    // Whether each target's stances must hold the reach margin (false when no heading has a
    // cell that does).
    let mut holding = Vec::with_capacity(n);
    for (t, (group, yaw, r, margin_kept)) in samples.into_iter().enumerate() {
        stats.sampling += r.counts;
        stats.targets_without_margin += usize::from(!margin_kept);
        holding.push(margin_kept);
        regions.push(Region {
            target: t,
            group,
            yaw_rad: yaw,
            mask: r.mask,
            solutions: r.solutions,
        });
    }
    stats.ik_s = t_ik.elapsed().as_secs_f64();
    Ok(Sampled {
        t_all,
        arm,
        env,
        travel,
        lattice,
        stats,
        regions,
        holding,
    })
}

/// Stage 2: the arrangement of each heading group's regions, and each region's polygon.
fn overlap_stage(regions: &[Region]) -> (Vec<Arrangement>, Vec<EdgePolygon>) {
    let mut groups: Vec<usize> = regions.iter().map(|r| r.group).collect();
    groups.sort_unstable();
    groups.dedup();
    let arrangements = groups
        .par_iter()
        .map(|&g| Arrangement::new(regions, g))
        .collect();
    let polygons = regions
        .par_iter()
        .map(|r| EdgePolygon::of_mask(&r.mask))
        .collect();
    (arrangements, polygons)
}

/// The hardware limits of the scanner arm's moves, its carry pose and its via poses (mirrored
/// for the left arm, within its limits), chain order, rad.
fn arm_motion(
    problem: &PlanningProblem,
    model: &Model,
    arm: &ArmModel,
) -> (MoveLimits, Vec<f64>, Vec<Vec<f64>>) {
    let moves = &problem.arm_moves;
    let chain = arm.chain();
    let limits = MoveLimits::hardware(
        model,
        &chain.joints,
        moves.velocity_fraction,
        moves.accel_radps2,
        moves.min_move_s,
    );
    let side = ArmSide::of_hand_frame(&problem.hand_frame);
    let via = robot::arm_poses::VIA_POSES_RAD
        .iter()
        .map(|v| robot::arm_poses::arm_pose(v, side, &chain.lower_rad, &chain.upper_rad))
        .collect();
    (limits, vec![0.0; chain.joints.len()], via)
}

/// The targets and regions as written to `plan.json`.
fn targets_and_regions_out(
    problem: &PlanningProblem,
    regions: &[Region],
) -> (Vec<TargetOut>, Vec<RegionOut>) {
    let targets = problem
        .targets
        .iter()
        .enumerate()
        .map(|(t, x)| {
            let p = x.scanner_pose_in_world.translation.vector;
            let q = x.scanner_pose_in_world.rotation.quaternion();
            TargetOut {
                id: x.id.clone(),
                position_m: [p.x, p.y, p.z],
                quaternion_xyzw: [q.i, q.j, q.k, q.w],
                roll_free: x.roll_free,
                group: regions[t].group,
                yaw_rad: regions[t].yaw_rad,
            }
        })
        .collect();
    let regions_out = regions
        .iter()
        .map(|r| RegionOut {
            target: r.target,
            target_id: problem.targets[r.target].id.clone(),
            group: r.group,
            yaw_rad: r.yaw_rad,
            area_m2: r.mask.area_m2(),
            rings: r.mask.rings(),
        })
        .collect();
    (targets, regions_out)
}

/// Stages 2 to 4 on the regions of `sampled` (none empty), and the plan.
pub(crate) fn select_stage(
    problem: &PlanningProblem,
    model: &Model,
    sampled: Sampled,
    method: Method,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<Plan, Error> {
    let Sampled {
        t_all,
        arm,
        env,
        travel,
        lattice,
        mut stats,
        regions,
        holding,
    } = sampled;
    let s = &problem.settings;

    progress("overlap: arrangement of the regions");
    let t_ov = Instant::now();
    let (arrangements, polygons) = overlap_stage(&regions);
    stats.pieces = arrangements.iter().map(|a| a.pieces.len()).sum();
    stats.overlap_s = t_ov.elapsed().as_secs_f64();

    progress(&format!(
        "circles: inscribed circles of {} pieces",
        stats.pieces
    ));
    let t_c = Instant::now();
    let circles = CircleInput {
        problem,
        arm: &arm,
        env: &env,
        lattice,
        regions: &regions,
        holding: &holding,
        arrangements: &arrangements,
        polygons: &polygons,
    }
    .run();
    stats.claims_dropped += circles.claims_dropped;
    stats.circles_s = t_c.elapsed().as_secs_f64();

    // Stage 4: travel costs, selection and the route.
    progress(&format!(
        "MIP: {} candidate stances",
        circles.candidates.len()
    ));
    let t_m = Instant::now();
    let in_instance = circles.instance_members(problem)?;
    let (arm_moves, arm_carry_rad, via_poses_rad) = arm_motion(problem, model, &arm);
    let selected = SelectInput {
        problem,
        travel: &travel,
        candidates: &circles.candidates,
        in_instance: in_instance.clone(),
        naive: circles.naive_stances(&regions, lattice),
        arm: &arm,
        env: &env,
        arm_carry_rad,
        arm_moves,
        via_poses_rad,
        method,
    }
    .run()?;
    stats.candidates = selected.inst.m();
    stats.mip_solves = selected.selection.solves;
    let inst = &selected.inst;
    let path_m = selected.route.path_m();
    let path_length_m = selected.route.length_m();
    stats.mip_s = t_m.elapsed().as_secs_f64();
    stats.overall_s = t_all.elapsed().as_secs_f64();

    let (targets, regions_out) = targets_and_regions_out(problem, &regions);
    Ok(Plan {
        method,
        targets,
        regions: regions_out,
        pieces: arrangements
            .into_iter()
            .flat_map(|a| a.pieces.into_iter().map(|(p, _)| p))
            .collect(),
        instance: InstanceOut {
            candidates: in_instance,
            coverage: inst.coverage_matrix(),
            distance_m: inst.dist_m.clone(),
            travel_distance: s.travel_distance,
            cost_model: s.cost_model,
            travel_time_s: inst.travel_time_s.clone(),
            stop_time_s: inst.stop_time_s.clone(),
            lambda_s: inst.overlap_bonus_s,
        },
        candidates: circles.candidates,
        stances: StanceSequence {
            start: problem.start,
            stances: selected.stances,
            end: problem.end,
        },
        objective: selected.selection.objective,
        bound: selected.selection.bound,
        gap: selected.selection.gap,
        proven_optimal: selected.selection.proven_optimal,
        naive: selected.naive,
        route: selected.route,
        path_m,
        path_length_m,
        footprint_m: travel.footprint.clone(),
        inflated_footprint_m: travel.obstacle.clone(),
        grid_cell_m: s.grid_cell_m,
        stats,
        skipped: Vec::new(),
    })
}
