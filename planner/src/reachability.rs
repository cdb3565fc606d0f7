//! Unreachable targets: which targets no base position reaches, why, and planning the others.
//!
//! A target is unreachable when stage 1 samples no feasible base cell for it at any heading it
//! tries (or, rarer, when its sampled cells all fail the exact verification at stage 3). Each
//! such target gets a [`Diagnosis`] from a sweep of its own: base cells on a
//! [`SWEEP_CELL_M`] lattice over the reach disc at [`SWEEP_HEADINGS`] headings, each with an IK
//! solve within the joint limits, one without them, and the clearance checks. The sweep reports
//! the closest the scanner gets to its pose from a base position the robot can stand on (m and
//! deg, refined around the best cell) and the constraint that blocks it ([`Blocking`]).
//!
//! [`plan_with_options`] is the planner's entry: it fails with [`Error::Unreachable`] or, with
//! [`PlanOptions::skip_unreachable`], plans the other targets and lists the skipped ones in
//! [`Plan::skipped`]. [`check_reach`] runs stage 1 and the diagnosis alone, without planning.

use crate::collision::ParryVehicle;
use crate::error::Error;
use crate::ik_sampling::ArmModel;
use crate::overlap::Region;
use crate::plan::{Method, Plan, sample_stage, select_stage};
use crate::region::Lattice;
use crate::stats::PlannerStats;
use crate::target::PlanningProblem;
use crate::travel::TravelMap;
use robot::Model;
use robot::planar::Pose2;
use serde::Serialize;
use std::fmt;
use std::time::Instant;

mod sweep;
use sweep::Sweeper;
pub use sweep::{SWEEP_CELL_M, SWEEP_HEADINGS};

/// What stops a target from being reached.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Blocking {
    /// The arm is too short: the target is too high, too low or too far from every base
    /// position the robot can stand on.
    Reach,
    /// The pose is reachable only with a joint past its limit.
    JointLimit,
    /// The arm reaches the pose but collides with the vehicle body.
    ArmCollision,
    /// The base positions from which the arm reaches put the torso or legs into the body.
    BodyCollision,
    /// The base positions from which the arm reaches bring the legs within `leg_clearance_m`.
    LegClearance,
    /// The target is reachable, but only at a heading the planner does not try.
    Heading,
    /// Sampled cells reach the target within the sampling tolerance, but none verifies at the
    /// exact tolerance (0.1 mm, 1 mrad).
    Verification,
}

impl Blocking {
    /// The constraint as written in messages.
    pub fn name(self) -> &'static str {
        match self {
            Blocking::Reach => "reach",
            Blocking::JointLimit => "joint limit",
            Blocking::ArmCollision => "arm collision with the body",
            Blocking::BodyCollision => "torso or legs in the body",
            Blocking::LegClearance => "leg clearance",
            Blocking::Heading => "heading",
            Blocking::Verification => "exact verification",
        }
    }

    /// What to change so that the target can be reached.
    pub fn fix(self) -> &'static str {
        match self {
            Blocking::Reach => {
                "move the target within the arm's reach of where the robot can stand, or check its position and normal"
            }
            Blocking::JointLimit => {
                "check the target's orientation (normal, gap_direction), or set roll_free = true if the scanner may turn about its axis"
            }
            Blocking::ArmCollision => {
                "check the target's normal and standoff_m, or lower planner.collision_margin_m"
            }
            Blocking::BodyCollision => {
                "the target cannot be reached from outside the body: check its position"
            }
            Blocking::LegClearance => "lower planner.leg_clearance_m",
            Blocking::Heading => "plan the other targets and report the scenario",
            Blocking::Verification => "try another planner.grid_cell_m or planner.seed",
        }
    }
}

/// Why a target is unreachable.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Diagnosis {
    /// Smallest position error of the scanner over the swept base cells (those the robot can
    /// stand on, when there are any), m.
    pub closest_m: f64,
    /// Orientation error at that closest approach, deg.
    pub closest_deg: f64,
    /// The base pose of the closest approach.
    pub closest_base: Pose2,
    /// Whether the robot can stand there (false when no swept base within reach is clear of
    /// the body: the closest approach is then from inside the body's clearance).
    pub closest_standable: bool,
    /// The blocking constraint.
    pub blocking: Blocking,
    /// What the sweep found, for people.
    pub detail: String,
}

/// A target left out of a plan (or failing it), with its diagnosis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Unreachable {
    /// Index of the target in the problem given to the planner.
    pub index: usize,
    /// Target id.
    pub id: String,
    /// Why no stance reaches it.
    pub diagnosis: Diagnosis,
}

impl fmt::Display for Unreachable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let d = &self.diagnosis;
        write!(
            f,
            "target `{}` is unreachable ({}): {}; the scanner gets within {:.3} m and {:.1} deg of its pose at best (base at ({:.2}, {:.2}) m, heading {:.0} deg{})",
            self.id,
            d.blocking.name(),
            d.detail,
            d.closest_m,
            d.closest_deg,
            d.closest_base.x_m,
            d.closest_base.y_m,
            d.closest_base.yaw_rad.to_degrees(),
            if d.closest_standable {
                ""
            } else {
                ", a base the robot cannot stand on: none of those within reach is clear of the body"
            }
        )
    }
}

/// Stage 1's verdict on one target ([`check_reach`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TargetReach {
    /// Target index.
    pub index: usize,
    /// Target id.
    pub id: String,
    /// Feasible base cells sampled for it (0 when unreachable).
    pub cells: usize,
    /// Area of its feasible region, m^2.
    pub area_m2: f64,
    /// The heading of its region, rad.
    pub yaw_rad: f64,
    /// The diagnosis when no cell reaches it.
    pub unreachable: Option<Unreachable>,
}

/// How [`plan_with_options`] treats unreachable targets.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PlanOptions {
    /// Plan the reachable targets and list the others in [`Plan::skipped`]; otherwise any
    /// unreachable target fails the plan with [`Error::Unreachable`].
    pub skip_unreachable: bool,
}

/// The setup and stage 1's regions, handed from [`sample_stage`] to the later stages
/// ([`select_stage`]).
pub(crate) struct Sampled {
    pub(crate) t_all: Instant,
    pub(crate) arm: ArmModel,
    pub(crate) env: ParryVehicle,
    pub(crate) travel: TravelMap,
    pub(crate) lattice: Lattice,
    pub(crate) stats: PlannerStats,
    /// One region per target (empty for a target no base cell reaches).
    pub(crate) regions: Vec<Region>,
    /// Whether each target's stances must hold the reach margin.
    pub(crate) holding: Vec<bool>,
}

impl Sampled {
    /// Targets whose region is empty.
    pub(crate) fn unreachable(&self) -> Vec<usize> {
        (0..self.regions.len())
            .filter(|&t| self.regions[t].mask.is_empty())
            .collect()
    }

    /// Keeps the regions of targets `keep`, renumbered `0..keep.len()`.
    pub(crate) fn retain(&mut self, keep: &[usize]) {
        let regions = std::mem::take(&mut self.regions);
        let holding = std::mem::take(&mut self.holding);
        for (t, (mut r, h)) in regions.into_iter().zip(holding).enumerate() {
            if keep.contains(&t) {
                r.target = self.regions.len();
                self.regions.push(r);
                self.holding.push(h);
            }
        }
    }
}

/// [`crate::plan_with_model`] with options, unreachable targets handled as `options` says:
/// stage 1, the diagnosis of every target it finds unreachable, then (with `skip_unreachable`)
/// stages 2-4 on the others, the skipped ones listed in [`Plan::skipped`]. A target whose
/// sampled region fails the exact verification is diagnosed too and, when skipping, left out of
/// a second run.
pub fn plan_with_options(
    problem: &PlanningProblem,
    model: &Model,
    method: Method,
    options: &PlanOptions,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<Plan, Error> {
    let mut skipped: Vec<Unreachable> = Vec::new();
    // Indices into `problem` of the targets still planned.
    let mut kept: Vec<usize> = (0..problem.targets.len()).collect();
    loop {
        let current = subset(problem, &kept);
        let mut sampled = sample_stage(&current, model, progress)?;
        let empty = sampled.unreachable();
        if !empty.is_empty() {
            progress(&format!(
                "reach: diagnosing {} unreachable target{}",
                empty.len(),
                if empty.len() == 1 { "" } else { "s" }
            ));
            let sweep = Sweeper::new(&current, model, &sampled.arm, &sampled.env)?;
            for &t in &empty {
                skipped.push(Unreachable {
                    index: kept[t],
                    id: current.targets[t].id.clone(),
                    diagnosis: sweep.diagnose(t, false),
                });
            }
            if !options.skip_unreachable || empty.len() == kept.len() {
                skipped.sort_by_key(|u| u.index);
                return Err(Error::Unreachable(skipped));
            }
            let keep: Vec<usize> = (0..kept.len()).filter(|t| !empty.contains(t)).collect();
            sampled.retain(&keep);
            kept = keep.iter().map(|&t| kept[t]).collect();
        }
        let current = subset(problem, &kept);
        match select_stage(&current, model, sampled, method, progress) {
            Ok(mut plan) => {
                skipped.sort_by_key(|u| u.index);
                plan.skipped = skipped;
                return Ok(plan);
            }
            Err(Error::NoFeasibleStance { target }) => {
                let Some(t) = current.targets.iter().position(|x| x.id == target) else {
                    return Err(Error::NoFeasibleStance { target });
                };
                let arm = ArmModel::new(model, &current)?;
                let env = ParryVehicle::new(&current.vehicle)?;
                let diagnosis = Sweeper::new(&current, model, &arm, &env)?.diagnose(t, true);
                skipped.push(Unreachable {
                    index: kept[t],
                    id: target,
                    diagnosis,
                });
                if !options.skip_unreachable || kept.len() == 1 {
                    skipped.sort_by_key(|u| u.index);
                    return Err(Error::Unreachable(skipped));
                }
                kept.remove(t);
            }
            Err(e) => return Err(e),
        }
    }
}

/// Stage 1 alone: for each target, the cells of its sampled region or, when there are none, its
/// diagnosis. The same test as the planner's, without planning.
pub fn check_reach(
    problem: &PlanningProblem,
    model: &Model,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<Vec<TargetReach>, Error> {
    let sampled = sample_stage(problem, model, progress)?;
    let empty = sampled.unreachable();
    let sweep = if empty.is_empty() {
        None
    } else {
        progress(&format!("reach: diagnosing {} targets", empty.len()));
        Some(Sweeper::new(problem, model, &sampled.arm, &sampled.env)?)
    };
    Ok(sampled
        .regions
        .iter()
        .enumerate()
        .map(|(t, r)| TargetReach {
            index: t,
            id: problem.targets[t].id.clone(),
            cells: r.mask.len(),
            area_m2: r.mask.area_m2(),
            yaw_rad: r.yaw_rad,
            unreachable: sweep
                .as_ref()
                .filter(|_| r.mask.is_empty())
                .map(|s| Unreachable {
                    index: t,
                    id: problem.targets[t].id.clone(),
                    diagnosis: s.diagnose(t, false),
                }),
        })
        .collect())
}

/// The problem with only the targets `keep` (indices, ascending).
fn subset(problem: &PlanningProblem, keep: &[usize]) -> PlanningProblem {
    let mut p = problem.clone();
    p.targets = keep.iter().map(|&t| problem.targets[t].clone()).collect();
    p
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::{box_car_problem, scanner_pose};
    use crate::target::PlanTarget;
    use crate::{PlannerSettings, plan_with_model};
    use robot::math::Vector3;
    use std::f64::consts::PI;

    fn with_target(at: Vector3<f64>, normal: Vector3<f64>) -> PlanningProblem {
        let mut p = box_car_problem(3, 5, PlannerSettings::default());
        p.targets.insert(
            1,
            PlanTarget {
                id: "bad".into(),
                scanner_pose_in_world: scanner_pose(at, normal, 0.1),
                roll_free: true,
                dwell_s: 0.0,
            },
        );
        p
    }

    #[test]
    fn a_target_too_high_fails_the_plan_with_its_diagnosis_or_is_skipped() {
        let model = robot::kuavo_4pro().unwrap();
        let p = with_target(Vector3::new(0.0, -0.95, 2.6), -Vector3::y());
        let Err(Error::Unreachable(u)) = plan_with_model(&p, &model, Method::Heuristic, &|_| {})
        else {
            panic!("the plan should fail");
        };
        assert_eq!(u.len(), 1);
        assert_eq!((u[0].index, u[0].id.as_str()), (1, "bad"));
        assert_eq!(u[0].diagnosis.blocking, Blocking::Reach);
        assert!(u[0].diagnosis.detail.contains("above"), "{}", u[0]);
        assert!(u[0].diagnosis.closest_m > 0.3, "{}", u[0]);
        let options = PlanOptions {
            skip_unreachable: true,
        };
        let plan =
            crate::plan_with_options(&p, &model, Method::Heuristic, &options, &|_| {}).unwrap();
        assert_eq!(plan.skipped, u);
        let ids: Vec<&str> = plan.targets.iter().map(|t| t.id.as_str()).collect();
        assert_eq!(ids, ["T01", "T02", "T03"]);
        let served: usize = plan.stances.stances.iter().map(|s| s.targets.len()).sum();
        assert!(served >= 3);
    }

    #[test]
    fn a_target_in_the_middle_of_a_wide_top_is_blocked_by_the_body() {
        let model = robot::kuavo_4pro().unwrap();
        // A 3 m x 3 m table 1 m high, and a target in the middle of its top, seen from above:
        // within the arm's height range, but every base that reaches it is inside the table.
        let mut p = box_car_problem(1, 5, PlannerSettings::default());
        p.vehicle = vec![robot::PlacedShape {
            pose: robot::math::Isometry3::translation(0.0, 0.0, 0.5),
            geometry: robot::Geometry::Box {
                half_extents: Vector3::new(1.5, 1.5, 0.5),
            },
        }];
        p.targets[0].scanner_pose_in_world = robot::math::Isometry3::from_parts(
            robot::math::Translation3::new(0.0, 0.0, 1.1),
            robot::math::UnitQuaternion::from_euler_angles(PI, 0.0, 0.0),
        );
        let reach = check_reach(&p, &model, &|_| {}).unwrap();
        let bad = reach[0].unreachable.as_ref().expect("diagnosed");
        assert_eq!(bad.diagnosis.blocking, Blocking::BodyCollision, "{bad}");
        assert!(bad.diagnosis.closest_m > 0.5, "{bad}");
        assert!(bad.diagnosis.closest_standable, "{bad}");
        // The same seed gives the same diagnosis.
        let again = check_reach(&p, &model, &|_| {}).unwrap();
        assert_eq!(again, reach);
    }
}
