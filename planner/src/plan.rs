//! The whole pipeline ([`plan`]): IK-sampled regions, overlaps, tolerance circles, travel costs,
//! selection, and the [`Plan`] that `plan.json` holds.

use crate::collision::ParryVehicle;
use crate::error::Error;
use crate::ik_sampling::{ArmModel, SamplingEffort};
use crate::overlap::{Arrangement, Piece, Region};
use crate::region::{EdgePolygon, Lattice};
use crate::selection::baseline::{NaiveCost, naive_cost};
use crate::selection::mip::{Formulation, MipLimits};
use crate::selection::{Selection, SelectionInstance, heuristic, mip};
use crate::settings::TravelDistance;
use crate::stats::PlannerStats;
use crate::target::{PlanningProblem, Pose2};
use crate::tolerance_circle::{Candidate, CandidateOrigin, pole_of_inaccessibility};
use crate::travel::TravelMap;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use robot::Model;
use serde::Serialize;
use std::collections::BTreeMap;
use std::f64::consts::FRAC_PI_2;
use std::time::Instant;

/// How stances are selected and ordered.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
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
    /// `alpha`, s.
    pub alpha_s: f64,
    /// `v`, m/s.
    pub v_mps: f64,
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
    /// The full walk as a polyline, m.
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

/// Random IK attempts at a circle centre during the exact verification.
const VERIFY_ATTEMPTS: usize = 30;
/// Iterations per IK attempt during verification.
const VERIFY_ITERATIONS: usize = 100;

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

/// A circle before verification: (group, heading, centre, radius, label, origin).
type RawCircle = (usize, f64, [f64; 2], f64, Vec<usize>, CandidateOrigin);

/// Snaps a facing heading to the nearest side of the vehicle (multiples of 90 degrees from its
/// principal axis): targets on one side share a heading.
pub(crate) fn side_of(yaw: f64, axis: f64) -> (usize, f64) {
    let k = ((yaw - axis) / FRAC_PI_2).round();
    let side = (k as i64).rem_euclid(4) as usize;
    (side, axis + k * FRAC_PI_2)
}

/// Plans with a given robot model; `progress` receives a line when each stage starts.
pub fn plan_with_model(
    problem: &PlanningProblem,
    model: &Model,
    method: Method,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<Plan, Error> {
    let t_all = Instant::now();
    problem.validate()?;
    let s = &problem.settings;
    let arm = ArmModel::new(model, problem)?;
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
        if r.mask.is_empty() {
            return Err(Error::NoFeasibleStance {
                target: problem.targets[t].id.clone(),
            });
        }
        regions.push(Region {
            target: t,
            group,
            yaw_rad: yaw,
            mask: r.mask,
            solutions: r.solutions,
        });
    }
    stats.ik_s = t_ik.elapsed().as_secs_f64();

    // Stage 2: overlaps.
    progress("overlap: arrangement of the regions");
    let t_ov = Instant::now();
    let mut groups: Vec<usize> = regions.iter().map(|r| r.group).collect();
    groups.sort_unstable();
    groups.dedup();
    let arrangements: Vec<Arrangement> = groups
        .par_iter()
        .map(|&g| Arrangement::new(&regions, g))
        .collect();
    let polygons: Vec<EdgePolygon> = regions
        .iter()
        .map(|r| EdgePolygon::of_mask(&r.mask))
        .collect();
    stats.pieces = arrangements.iter().map(|a| a.pieces.len()).sum();
    stats.overlap_s = t_ov.elapsed().as_secs_f64();

    // Stage 3: tolerance circles.
    progress(&format!(
        "circles: inscribed circles of {} pieces",
        stats.pieces
    ));
    let t_c = Instant::now();
    let precision = 0.05 * s.grid_cell_m;
    let r_min = s.min_tolerance_radius_m;
    // The sampled boundary is known to half a cell: circles are shrunk by that much, so every
    // point of a tolerance circle lies inside the true region (barring sub-cell holes).
    let half_cell = 0.5 * s.grid_cell_m;
    // Raw circles: (group, yaw, centre, radius, label, origin).
    let mut raw: Vec<RawCircle> = Vec::new();
    for a in &arrangements {
        let yaw = regions
            .iter()
            .find(|r| r.group == a.group)
            .map_or(0.0, |r| r.yaw_rad);
        let mut labels: Vec<&Vec<usize>> = a.pieces.iter().map(|(p, _)| &p.targets).collect();
        labels.sort();
        labels.dedup();
        let found: Vec<Vec<([f64; 2], f64)>> = labels
            .par_iter()
            .map(|label| {
                let inter = a.intersection(label, lattice);
                let min_cells = (std::f64::consts::PI * r_min * r_min
                    / (s.grid_cell_m * s.grid_cell_m))
                    .floor() as usize;
                inter
                    .components()
                    .into_iter()
                    .filter(|c| c.len() >= min_cells.max(1))
                    .filter_map(|c| pole_of_inaccessibility(&EdgePolygon::of_mask(&c), precision))
                    .filter(|(_, r)| *r - half_cell >= r_min)
                    .collect()
            })
            .collect();
        for (label, circles) in labels.iter().zip(found) {
            for (c, r) in circles {
                raw.push((a.group, yaw, c, r, (*label).clone(), CandidateOrigin::Piece));
            }
        }
    }
    // The naive baseline's circles: each target's whole region.
    let mut naive_circles: Vec<([f64; 2], f64)> = regions
        .par_iter()
        .zip(polygons.par_iter())
        .map(|(r, poly)| {
            pole_of_inaccessibility(poly, precision).unwrap_or_else(|| {
                let (i, j) = r.mask.cells().next().expect("non-empty region");
                (lattice.centre(i, j), 0.0)
            })
        })
        .collect();
    for (t, &(c, r)) in naive_circles.iter().enumerate() {
        raw.push((
            regions[t].group,
            regions[t].yaw_rad,
            c,
            r,
            vec![t],
            CandidateOrigin::Region,
        ));
    }
    // Claims: every target of the group whose region contains the whole circle.
    let claimed: Vec<Vec<usize>> = raw
        .par_iter()
        .map(|(g, _, c, r, label, _)| {
            let mut out: Vec<usize> = regions
                .iter()
                .filter(|reg| reg.group == *g)
                .filter(|reg| {
                    let p = &polygons[reg.target];
                    p.contains(*c) && p.boundary_distance(*c) >= *r - 1e-9
                })
                .map(|reg| reg.target)
                .collect();
            out.extend(label.iter().copied());
            out.sort_unstable();
            out.dedup();
            out
        })
        .collect();
    // Exact IK + collision at each centre for each claim.
    let verified: Vec<(Vec<usize>, Vec<Vec<f64>>, usize)> = raw
        .par_iter()
        .zip(claimed.par_iter())
        .enumerate()
        .map(|(k, ((_, yaw, c, _, _, _), claims))| {
            let base = arm.world_from_base(*c, *yaw);
            let mut counts = Default::default();
            let mut ok = Vec::new();
            let mut qs = Vec::new();
            let mut dropped = 0;
            for &t in claims {
                let cell = lattice.index_of(*c);
                let warm = regions[t].solutions.get(&cell).map(|q| q.as_slice());
                let mut rng = ChaCha8Rng::seed_from_u64(mix(s.seed, k as u64, 1000 + t as u64));
                match arm.solve_at_with_margin(
                    &env,
                    &problem.targets[t],
                    &base,
                    warm,
                    VERIFY_ATTEMPTS,
                    VERIFY_ITERATIONS,
                    holding[t],
                    &mut rng,
                    &mut counts,
                ) {
                    Some(sol) => {
                        ok.push(t);
                        qs.push(sol.q_rad);
                    }
                    None => dropped += 1,
                }
            }
            (ok, qs, dropped)
        })
        .collect();
    let mut candidates: Vec<Candidate> = Vec::new();
    let mut naive_candidate: Vec<Option<usize>> = vec![None; n];
    // One candidate per circle: the same circle found twice (a target's region circle and the
    // circle of its piece that does not overlap, when the overlaps are far from its centre)
    // comes out with centres within the poles' precision, and two copies of a stop would only
    // let the MIP's relaxation split the visit between them.
    let same_circle_m = 2.0 * precision;
    let mut seen: BTreeMap<Vec<usize>, Vec<usize>> = BTreeMap::new();
    for ((g, yaw, c, r, label, origin), (ok, qs, dropped)) in raw.into_iter().zip(verified) {
        stats.claims_dropped += dropped;
        if ok.is_empty() {
            continue;
        }
        let twin = seen.get(&ok).and_then(|ks| {
            ks.iter().copied().find(|&k| {
                let d = &candidates[k];
                d.group == g && (d.centre_m[0] - c[0]).hypot(d.centre_m[1] - c[1]) <= same_circle_m
            })
        });
        let idx = if let Some(i) = twin {
            i
        } else {
            let in_overlap = ok.len() >= 2;
            candidates.push(Candidate {
                centre_m: c,
                yaw_rad: yaw,
                radius_m: (r - half_cell).max(0.0),
                group: g,
                targets: ok.clone(),
                arm_q_rad: qs,
                in_overlap,
                origin,
            });
            seen.entry(ok).or_default().push(candidates.len() - 1);
            candidates.len() - 1
        };
        if origin == CandidateOrigin::Region && candidates[idx].targets.contains(&label[0]) {
            naive_candidate[label[0]] = Some(idx);
        }
    }
    // A target whose own circle failed the exact check falls back on its sampled cells, deepest
    // first: each cell centre was solved while sampling, so one of them verifies.
    for t in 0..n {
        if naive_candidate[t].is_some() {
            continue;
        }
        let poly = &polygons[t];
        let mut cells: Vec<((i32, i32), f64)> = regions[t]
            .mask
            .cells()
            .map(|(i, j)| ((i, j), poly.boundary_distance(lattice.centre(i, j))))
            .collect();
        cells.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        // With the reach margin first; a target none of whose deepest cells holds it takes one
        // without (the margin is a preference here, a stance is not).
        let modes: &[bool] = if holding[t] { &[true, false] } else { &[false] };
        let tries = modes.iter().flat_map(|&m| {
            cells
                .iter()
                .take(16)
                .enumerate()
                .map(move |(k, c)| (k, c, m))
        });
        for (k, &((i, j), d), margin) in tries {
            let c = lattice.centre(i, j);
            let base = arm.world_from_base(c, regions[t].yaw_rad);
            let warm = regions[t].solutions.get(&(i, j)).map(|q| q.as_slice());
            let mut rng = ChaCha8Rng::seed_from_u64(mix(s.seed, 77 + k as u64, t as u64));
            let mut counts = Default::default();
            if let Some(sol) = arm.solve_at_with_margin(
                &env,
                &problem.targets[t],
                &base,
                warm,
                VERIFY_ATTEMPTS,
                VERIFY_ITERATIONS,
                margin,
                &mut rng,
                &mut counts,
            ) {
                candidates.push(Candidate {
                    centre_m: c,
                    yaw_rad: regions[t].yaw_rad,
                    radius_m: (d - half_cell).max(0.0),
                    group: regions[t].group,
                    targets: vec![t],
                    arm_q_rad: vec![sol.q_rad],
                    in_overlap: false,
                    origin: CandidateOrigin::Region,
                });
                naive_candidate[t] = Some(candidates.len() - 1);
                naive_circles[t] = (c, d);
                break;
            }
        }
    }
    stats.circles_s = t_c.elapsed().as_secs_f64();

    // Stage 4: travel costs and selection.
    progress(&format!("MIP: {} candidate stances", candidates.len()));
    let t_m = Instant::now();
    let mut in_instance: Vec<usize> = (0..candidates.len())
        .filter(|&k| candidates[k].radius_m >= r_min)
        .collect();
    // A target no kept circle serves falls back on its own region's circle, however small.
    for (t, naive_k) in naive_candidate.iter().enumerate() {
        if !in_instance
            .iter()
            .any(|&k| candidates[k].targets.contains(&t))
        {
            match *naive_k {
                Some(k) => in_instance.push(k),
                None => {
                    return Err(Error::NoFeasibleStance {
                        target: problem.targets[t].id.clone(),
                    });
                }
            }
        }
    }
    in_instance.sort_unstable();
    in_instance.dedup();
    let mut points = vec![problem.start.xy()];
    points.extend(in_instance.iter().map(|&k| candidates[k].centre_m));
    points.push(problem.end.xy());
    let dist_m: Vec<Vec<f64>> = points
        .par_iter()
        .map(|&a| points.iter().map(|&b| travel.distance_m(a, b)).collect())
        .collect();
    let inst = SelectionInstance {
        n_targets: n,
        cover: in_instance
            .iter()
            .map(|&k| candidates[k].targets.clone())
            .collect(),
        in_overlap: in_instance
            .iter()
            .map(|&k| candidates[k].in_overlap)
            .collect(),
        dist_m,
        stop_cost_s: s.stop_cost_s,
        walking_speed_mps: s.walking_speed_mps,
        overlap_bonus_s: s.overlap_bonus_fraction * s.stop_cost_s,
    };
    stats.candidates = inst.m();
    let limits = MipLimits {
        time_limit_s: s.mip_time_limit_s,
        relative_gap: s.mip_relative_gap,
    };
    // The naive baseline (always computed, for comparison).
    let naive_points: Vec<[f64; 2]> = naive_circles.iter().map(|&(c, _)| c).collect();
    let naive = naive_cost(
        problem.start.xy(),
        &naive_points,
        problem.end.xy(),
        s.stop_cost_s,
        s.walking_speed_mps,
        |a, b| travel.distance_m(a, b),
    );
    let (stances, objective, bound, gap, proven, route_points) = match method {
        Method::Naive => {
            let h = heuristic::solve(&inst)?;
            let best = mip::solve(&inst, Formulation::CutLoop, Some(&h.route), &limits)?;
            stats.mip_solves = best.solves;
            let stances: Vec<Stance> = (0..n)
                .map(|t| {
                    let (c, r) = naive_circles[t];
                    let r = (r - half_cell).max(0.0);
                    let q = naive_candidate[t]
                        .and_then(|k| {
                            let cand = &candidates[k];
                            cand.targets
                                .iter()
                                .position(|&x| x == t)
                                .map(|p| cand.arm_q_rad[p].clone())
                        })
                        .or_else(|| regions[t].solutions.get(&lattice.index_of(c)).cloned())
                        .unwrap_or_default();
                    Stance {
                        centre_m: c,
                        yaw_rad: regions[t].yaw_rad,
                        tolerance_radius_m: r,
                        targets: vec![t],
                        target_ids: vec![problem.targets[t].id.clone()],
                        arm_q_rad: vec![q],
                    }
                })
                .collect();
            let sel = Selection::new(Vec::new(), naive.objective, best.bound, false, "naive");
            (
                stances,
                naive.objective,
                sel.bound,
                sel.gap,
                false,
                naive_points.clone(),
            )
        }
        _ => {
            let h = heuristic::solve(&inst)?;
            let sel = match method {
                Method::Heuristic => h,
                Method::MipMtz => mip::solve(&inst, Formulation::Mtz, Some(&h.route), &limits)?,
                _ => mip::solve(&inst, Formulation::CutLoop, Some(&h.route), &limits)?,
            };
            stats.mip_solves = sel.solves;
            let stances: Vec<Stance> = sel
                .route
                .iter()
                .map(|&r| {
                    let c = &candidates[in_instance[r]];
                    Stance {
                        centre_m: c.centre_m,
                        yaw_rad: c.yaw_rad,
                        tolerance_radius_m: c.radius_m,
                        targets: c.targets.clone(),
                        target_ids: c
                            .targets
                            .iter()
                            .map(|&t| problem.targets[t].id.clone())
                            .collect(),
                        arm_q_rad: c.arm_q_rad.clone(),
                    }
                })
                .collect();
            let pts = stances.iter().map(|s| s.centre_m).collect();
            (
                stances,
                sel.objective,
                sel.bound,
                sel.gap,
                sel.proven_optimal,
                pts,
            )
        }
    };
    let mut path_m = vec![problem.start.xy()];
    let mut prev = problem.start.xy();
    for p in route_points
        .iter()
        .copied()
        .chain(std::iter::once(problem.end.xy()))
    {
        let seg = travel.path(prev, p);
        path_m.extend(seg.into_iter().skip(1));
        prev = p;
    }
    let path_length_m = path_m
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum();
    stats.mip_s = t_m.elapsed().as_secs_f64();
    stats.overall_s = t_all.elapsed().as_secs_f64();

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
    Ok(Plan {
        method,
        targets,
        regions: regions_out,
        pieces: arrangements
            .into_iter()
            .flat_map(|a| a.pieces.into_iter().map(|(p, _)| p))
            .collect(),
        instance: InstanceOut {
            candidates: in_instance.clone(),
            coverage: inst.coverage_matrix(),
            distance_m: inst.dist_m.clone(),
            travel_distance: s.travel_distance,
            alpha_s: inst.stop_cost_s,
            v_mps: inst.walking_speed_mps,
            lambda_s: inst.overlap_bonus_s,
        },
        candidates,
        stances: StanceSequence {
            start: problem.start,
            stances,
            end: problem.end,
        },
        objective,
        bound,
        gap,
        proven_optimal: proven,
        naive,
        path_m,
        path_length_m,
        footprint_m: travel.footprint.clone(),
        inflated_footprint_m: travel.obstacle.clone(),
        grid_cell_m: s.grid_cell_m,
        stats,
    })
}
