//! Stage 4 of [`crate::plan_with_model`]: the selection instance's costs, the stance selection
//! by the chosen method, and the route the trial walks.
//!
//! With [`CostModel::Route`] (the default) the travel cost of every pair of nodes is the
//! predicted time of the route's fastest leg between them ([`RoutePlanner::leg_time_s`]) and the
//! cost of a stop is the candidate's predicted stance time, so the objective is the predicted task
//! time less the overlap bonus. [`CostModel::Constant`] keeps the paper's `alpha` and `d_ij / v`.
//! Either way the chosen stances get a [`Route`], whose predicted times are the plan's forecast.

use crate::collision::ParryVehicle;
use crate::error::Error;
use crate::ik_sampling::ArmModel;
use crate::route::arm_moves::ArmMoves;
use crate::route::geometry::LegEnd;
use crate::route::time_model::StanceWork;
use crate::route::{Route, RoutePlanner};
use crate::selection::baseline::{NaiveCost, naive_cost};
use crate::selection::mip::{Formulation, MipLimits};
use crate::selection::{Selection, SelectionInstance, constant_travel_times, heuristic, mip};
use crate::settings::CostModel;
use crate::target::PlanningProblem;
use crate::tolerance_circle::Candidate;
use crate::travel::{TravelMap, WalkEnd};
use crate::{Method, Stance};
use rayon::prelude::*;
use robot::planar::Pose2;
use robot::timing::MoveLimits;

/// A naive stance before selection: one per target, at its own region's circle.
pub(crate) struct NaiveStance {
    /// Circle centre, m.
    pub centre_m: [f64; 2],
    /// Heading, rad.
    pub yaw_rad: f64,
    /// Tolerance radius, m.
    pub radius_m: f64,
    /// Arm angles reaching the target from the centre, rad (empty when none is known).
    pub arm_q_rad: Vec<f64>,
}

/// What stage 4 needs from the earlier stages.
pub(crate) struct SelectInput<'a> {
    pub problem: &'a PlanningProblem,
    pub travel: &'a TravelMap,
    pub candidates: &'a [Candidate],
    /// Candidate indices in the selection instance.
    pub in_instance: Vec<usize>,
    /// The naive baseline's stances, one per target in target order.
    pub naive: Vec<NaiveStance>,
    /// The scanner arm and the vehicle, to tell the moves that keep clear.
    pub arm: &'a ArmModel,
    pub env: &'a ParryVehicle,
    /// Limits of the arm's moves (chain order).
    pub arm_moves: MoveLimits,
    /// The arm's carry pose (chain order), rad.
    pub arm_carry_rad: Vec<f64>,
    /// The via poses for the scanner arm (mirrored for the left arm, within its limits).
    pub via_poses_rad: Vec<Vec<f64>>,
    pub method: Method,
}

/// What stage 4 gives back.
pub(crate) struct SelectOutput {
    pub inst: SelectionInstance,
    pub stances: Vec<Stance>,
    /// The chosen stances' objective, the bound, the gap, whether proven, and the MIP solves
    /// (for the naive plan: its own objective against the MIP's bound, never proven).
    pub selection: Selection,
    pub naive: NaiveCost,
    pub route: Route,
}

impl SelectInput<'_> {
    fn route_planner(&self) -> RoutePlanner<'_> {
        let s = &self.problem.settings;
        RoutePlanner {
            travel: self.travel,
            settings: &s.route,
            limits: &self.problem.walking,
            time_model: &s.time_model,
        }
    }

    /// The work of a stance at `pose` scanning `targets` with arm angles `arm_q_rad`.
    fn work(&self, pose: &Pose2, targets: &[usize], arm_q_rad: &[Vec<f64>]) -> StanceWork {
        let dwell: Vec<f64> = targets
            .iter()
            .map(|&t| self.problem.targets[t].dwell_s)
            .collect();
        let moves = ArmMoves {
            arm: self.arm,
            env: self.env,
            limits: &self.arm_moves,
            carry_rad: &self.arm_carry_rad,
            via_poses_rad: self.via_poses_rad.clone(),
        };
        let base = self.arm.world_from_base(pose.xy(), pose.yaw_rad);
        moves.stance_work(&base, arm_q_rad, &dwell)
    }

    /// The selection instance: nodes start, the candidates in `in_instance`, end.
    fn instance(&self) -> SelectionInstance {
        let p = self.problem;
        let s = &p.settings;
        let mut poses = vec![p.start];
        poses.extend(self.in_instance.iter().map(|&k| {
            let c = &self.candidates[k];
            Pose2::new(c.centre_m[0], c.centre_m[1], c.yaw_rad)
        }));
        poses.push(p.end);
        // Each node prepared once as the end of its m + 1 walks and legs each way.
        let walks: Vec<WalkEnd> = poses
            .par_iter()
            .map(|p| self.travel.walk_end(p.xy()))
            .collect();
        let dist_m: Vec<Vec<f64>> = walks
            .par_iter()
            .map(|a| {
                walks
                    .iter()
                    .map(|b| self.travel.distance_between_m(a, b))
                    .collect()
            })
            .collect();
        let rp = self.route_planner();
        let (travel_time_s, stop_time_s, bonus_base_s) = match s.cost_model {
            CostModel::Route => {
                let ends: Vec<LegEnd> = poses.par_iter().map(|p| rp.leg_end(p)).collect();
                let times: Vec<Vec<f64>> = ends
                    .par_iter()
                    .map(|a| ends.iter().map(|b| rp.leg_time_between_s(a, b)).collect())
                    .collect();
                let stops = self
                    .in_instance
                    .par_iter()
                    .map(|&k| {
                        let c = &self.candidates[k];
                        let pose = Pose2::new(c.centre_m[0], c.centre_m[1], c.yaw_rad);
                        s.time_model
                            .stance_s(&self.work(&pose, &c.targets, &c.arm_q_rad))
                    })
                    .collect();
                let tm = &s.time_model;
                (times, stops, tm.leg_overhead_s + tm.stance_overhead_s)
            }
            CostModel::Constant => (
                constant_travel_times(&dist_m, s.walking_speed_mps),
                vec![s.stop_cost_s; self.in_instance.len()],
                s.stop_cost_s,
            ),
        };
        SelectionInstance {
            n_targets: p.targets.len(),
            cover: self
                .in_instance
                .iter()
                .map(|&k| self.candidates[k].targets.clone())
                .collect(),
            in_overlap: self
                .in_instance
                .iter()
                .map(|&k| self.candidates[k].in_overlap)
                .collect(),
            dist_m,
            travel_time_s,
            stop_time_s,
            overlap_bonus_s: s.overlap_bonus_fraction * bonus_base_s,
        }
    }

    /// The naive baseline's cost on the same cost model.
    fn naive_cost(&self) -> NaiveCost {
        let p = self.problem;
        let s = &p.settings;
        let mut nodes = vec![p.start];
        nodes.extend(
            self.naive
                .iter()
                .map(|n| Pose2::new(n.centre_m[0], n.centre_m[1], n.yaw_rad)),
        );
        nodes.push(p.end);
        let rp = self.route_planner();
        let stop_s: Vec<f64> = match s.cost_model {
            CostModel::Route => self
                .naive
                .iter()
                .enumerate()
                .map(|(t, n)| {
                    let pose = Pose2::new(n.centre_m[0], n.centre_m[1], n.yaw_rad);
                    let q = vec![n.arm_q_rad.clone()];
                    s.time_model.stance_s(&self.work(&pose, &[t], &q))
                })
                .collect(),
            CostModel::Constant => vec![s.stop_cost_s; self.naive.len()],
        };
        naive_cost(&nodes, &stop_s, |a, b| {
            let d = self.travel.distance_m(a.xy(), b.xy());
            let t = match s.cost_model {
                CostModel::Route => rp.leg_time_s(a, b),
                CostModel::Constant => d / s.walking_speed_mps,
            };
            (d, t)
        })
    }

    fn naive_stances(&self) -> Vec<Stance> {
        self.naive
            .iter()
            .enumerate()
            .map(|(t, n)| Stance {
                centre_m: n.centre_m,
                yaw_rad: n.yaw_rad,
                tolerance_radius_m: n.radius_m,
                targets: vec![t],
                target_ids: vec![self.problem.targets[t].id.clone()],
                arm_q_rad: vec![n.arm_q_rad.clone()],
            })
            .collect()
    }

    fn selected_stances(&self, sel: &Selection) -> Vec<Stance> {
        sel.route
            .iter()
            .map(|&r| {
                let c = &self.candidates[self.in_instance[r]];
                Stance {
                    centre_m: c.centre_m,
                    yaw_rad: c.yaw_rad,
                    tolerance_radius_m: c.radius_m,
                    targets: c.targets.clone(),
                    target_ids: c
                        .targets
                        .iter()
                        .map(|&t| self.problem.targets[t].id.clone())
                        .collect(),
                    arm_q_rad: c.arm_q_rad.clone(),
                }
            })
            .collect()
    }

    /// Runs the stage.
    pub fn run(self) -> Result<SelectOutput, Error> {
        let s = &self.problem.settings;
        let inst = self.instance();
        let limits = MipLimits {
            time_limit_s: s.mip_time_limit_s,
            relative_gap: s.mip_relative_gap,
        };
        // The naive baseline's cost is independent of the selection: it is computed on the
        // other core while CBC (single-threaded) solves.
        let (naive, selected) = rayon::join(
            || self.naive_cost(),
            || -> Result<(Selection, Option<Selection>), Error> {
                let h = heuristic::solve(&inst)?;
                let exact = match self.method {
                    Method::Heuristic => None,
                    Method::MipMtz => Some(mip::solve(
                        &inst,
                        Formulation::Mtz,
                        Some(&h.route),
                        &limits,
                    )?),
                    // The naive plan gets the MIP's bound: how far it is from the optimum.
                    Method::Mip | Method::Naive => Some(mip::solve(
                        &inst,
                        Formulation::CutLoop,
                        Some(&h.route),
                        &limits,
                    )?),
                };
                Ok((h, exact))
            },
        );
        let (h, exact) = selected?;
        let (stances, selection) = match (self.method, exact) {
            (Method::Naive, Some(best)) => {
                let mut sel =
                    Selection::new(Vec::new(), naive.objective, best.bound, false, "naive");
                sel.solves = best.solves;
                (self.naive_stances(), sel)
            }
            (_, exact) => {
                let sel = exact.unwrap_or(h);
                (self.selected_stances(&sel), sel)
            }
        };
        let visits: Vec<(Pose2, StanceWork)> = stances
            .iter()
            .map(|st| {
                let pose = Pose2::new(st.centre_m[0], st.centre_m[1], st.yaw_rad);
                (pose, self.work(&pose, &st.targets, &st.arm_q_rad))
            })
            .collect();
        let route = self
            .route_planner()
            .route(&self.problem.start, &visits, &self.problem.end);
        Ok(SelectOutput {
            inst,
            stances,
            selection,
            naive,
            route,
        })
    }
}
