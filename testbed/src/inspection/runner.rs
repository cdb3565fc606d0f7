//! The loop of one trial: each tick the simulator's state becomes the controller's
//! [`StateEstimate`], the walking controller (and, while reaching, the arm commander) gives the
//! 26 joint commands, and the physics steps with them. The simulator's true state also scores the
//! tick (contacts, falls, the trace, the base's distance from the route).

use super::contacts::{ContactContext, ContactReport};
use super::report::{FallReport, TraceMode, TraceSample};
use super::{InspectionResult, InspectionTrialConfig, TrialPhase, TrialProgress};
use crate::observer::Tap;
use crate::sensing::{EstimateErrors, StateSource};
pub(crate) use crate::trial::planar;
use controller::arm::{ArmClearance, ArmReach};
use controller::navigation::RouteFollower;
use controller::{ArmCommander, StateEstimate, WalkingController};
use planner::RouteLeg;
use planner::collision::ParryVehicle;
use planner::ik_sampling::ArmModel;
use rand_chacha::ChaCha8Rng;
use robot::JointCommand;
use robot::arm_poses::ArmSide;
use robot::math::Isometry3;
use sim::SimWorld;

/// Why a stage ended early.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Stop {
    Fell,
    TimeLimit,
}

/// The planner's collision model of robot and vehicle, as the arm's clearance check.
pub(crate) struct PlannerClearance {
    pub arm: ArmModel,
    pub env: ParryVehicle,
}

impl ArmClearance for PlannerClearance {
    fn is_clear(&self, world_from_root: &Isometry3<f64>, q_arm_rad: &[f64]) -> bool {
        self.arm.is_clear(&self.env, world_from_root, q_arm_rad)
    }
}

pub(crate) fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Distance from `p` to the polyline `path`, m (infinite for an empty one).
fn polyline_distance_m(path: &[[f64; 2]], p: [f64; 2]) -> f64 {
    match path {
        [] => f64::INFINITY,
        [only] => dist2(*only, p),
        _ => path
            .windows(2)
            .map(|w| planner::region::segment_distance(p, &[w[0], w[1]]))
            .fold(f64::INFINITY, f64::min),
    }
}

/// Ticks between two measurements of the base's distance from the route (10 ms at 1 kHz).
const DEVIATION_EVERY: usize = 10;

/// The simulator, the controller and the arm in one loop, with the bookkeeping of the report.
pub(crate) struct Runner<'a> {
    pub cfg: &'a InspectionTrialConfig,
    pub progress: &'a dyn Fn(TrialProgress),
    pub world: SimWorld,
    pub ctl: WalkingController,
    pub commander: ArmCommander,
    pub arm: ArmReach,
    pub clearance: PlannerClearance,
    pub q_carry: Vec<f64>,
    pub rng: ChaCha8Rng,
    pub est: StateEstimate,
    /// Where `est` comes from: the true state or the sensors and the estimator.
    pub source: StateSource,
    /// The estimate's errors against the truth (with sensors).
    pub estimate_errors: EstimateErrors,
    /// Forward kinematics of the estimate (the scanner's estimated pose).
    pub fk: robot::Data,
    /// The scanner hand's frame in the model.
    pub hand_frame_id: usize,
    pub tick: usize,
    pub max_ticks: usize,
    pub stance: usize,
    pub n_stances: usize,
    pub phase: TrialPhase,
    pub last_progress_t_s: f64,
    pub trace: Vec<TraceSample>,
    pub contacts: ContactReport,
    pub fall: Option<FallReport>,
    pub reaching: bool,
    /// The arm that holds the scanner (its via poses are mirrored for the left arm).
    pub arm_side: ArmSide,
    pub contact_ticks_by_stance: Vec<usize>,
    /// The path of the leg being walked (empty when not walking one).
    pub leg_path: Vec<[f64; 2]>,
    /// Largest distance of the base from `leg_path` since the leg began, m.
    pub leg_deviation_m: f64,
    /// The trial's observer, if any (it only reads).
    pub tap: Tap<'a>,
}

impl Runner<'_> {
    /// The base pose the controller believes in (the estimate's).
    pub fn estimated_base(&self) -> Isometry3<f64> {
        robot::kinematics::base_pose(self.est.q.as_slice())
    }

    /// The scanner hand's pose by forward kinematics of the estimate.
    pub fn estimated_hand(&mut self) -> InspectionResult<Isometry3<f64>> {
        robot::forward_kinematics(self.world.model(), &mut self.fk, self.est.q.as_slice())?;
        Ok(self.fk.world_from_frame[self.hand_frame_id])
    }

    pub fn report_progress(&mut self, force: bool) {
        if force || self.est.t_s - self.last_progress_t_s >= 1.0 {
            self.last_progress_t_s = self.est.t_s;
            (self.progress)(TrialProgress {
                stance: self.stance,
                n_stances: self.n_stances,
                phase: self.phase,
                t_s: self.est.t_s,
            });
        }
    }

    pub fn set_phase(&mut self, phase: TrialPhase) {
        self.phase = phase;
        self.report_progress(true);
    }

    /// One control tick and one physics step; the arm sample, when given, overrides the
    /// controller's commands of the scanner arm.
    pub fn step(
        &mut self,
        arm: Option<&controller::arm::ArmSample>,
    ) -> InspectionResult<Result<(), Stop>> {
        if self.tick >= self.max_ticks {
            return Ok(Err(Stop::TimeLimit));
        }
        let mut cmds: Vec<JointCommand> = self.ctl.desired_commands(&self.est)?;
        if let Some(sample) = arm {
            self.commander.write_commands(
                self.est.q.as_slice(),
                self.est.v.as_slice(),
                sample,
                &mut cmds,
            )?;
        }
        self.ctl.limit_commands(&self.est, &mut cmds);
        let cmds = self.source.delay_commands(cmds);
        let st = self.world.step(&cmds)?;
        self.tick += 1;
        self.tap.after_step(self.tick, st, &self.ctl, self.stance);
        self.source.observe(st, &mut self.est)?;
        if matches!(self.source, StateSource::Estimated(_)) {
            self.estimate_errors.add(st, &self.est);
        }
        let base = planar(&st.q);
        if !st.vehicle_contacts.is_empty() {
            if self.contact_ticks_by_stance.len() <= self.stance {
                self.contact_ticks_by_stance.resize(self.stance + 1, 0);
            }
            self.contact_ticks_by_stance[self.stance] += 1;
        }
        self.contacts.record(
            &ContactContext {
                t_s: st.t_s,
                stance: self.stance,
                phase: self.phase,
                base,
            },
            &st.vehicle_contacts,
        );
        if !self.leg_path.is_empty() && self.tick.is_multiple_of(DEVIATION_EVERY) {
            let d = polyline_distance_m(&self.leg_path, [base[0], base[1]]);
            self.leg_deviation_m = self.leg_deviation_m.max(d);
        }
        let contact = [st.feet[0].in_contact, st.feet[1].in_contact];
        let s = &self.cfg.settings;
        let fell = s.fall_detector().has_fallen(&st.world_from_base());
        if s.trace_every > 0 && (self.tick.is_multiple_of(s.trace_every) || fell) {
            let mode = if self.reaching {
                TraceMode::Reaching
            } else if self.ctl.is_walking(self.est.t_s) {
                TraceMode::Walking
            } else {
                TraceMode::Standing
            };
            self.trace.push(TraceSample {
                t_s: self.est.t_s,
                x_m: base[0],
                y_m: base[1],
                yaw_rad: base[2],
                mode,
                stance: self.stance,
                contact,
            });
        }
        if fell {
            self.fall = Some(FallReport {
                t_s: self.est.t_s,
                stance: self.stance,
                phase: self.phase,
                base,
            });
            return Ok(Err(Stop::Fell));
        }
        self.report_progress(false);
        Ok(Ok(()))
    }

    /// Walks `leg` of the route: the controller's route follower tracks its trajectory and single
    /// steps finish on its goal. Returns whether the controller stood at the goal within
    /// `timeout_s`; the base's largest distance from the leg's path is in `leg_deviation_m`.
    /// A walk that comes to rest within `accept_m` of the goal (and `accept_yaw_rad` of its
    /// heading in the settings) takes no single steps.
    pub fn walk_leg(
        &mut self,
        leg: &RouteLeg,
        accept_m: f64,
        timeout_s: f64,
    ) -> InspectionResult<Result<bool, Stop>> {
        self.set_phase(TrialPhase::Walking);
        let follower = RouteFollower::new(
            leg.trajectory.clone(),
            self.cfg.scenario.controller.navigation.clone(),
        )?;
        self.ctl
            .follow_route(follower, accept_m, self.cfg.settings.accept_yaw_rad);
        self.leg_path = leg.trajectory.iter().map(|s| [s.x_m, s.y_m]).collect();
        self.leg_deviation_m = 0.0;
        let t0 = self.est.t_s;
        let outcome = loop {
            if let Err(stop) = self.step(None)? {
                break Err(stop);
            }
            if self.ctl.goal_reached(self.est.t_s) {
                break Ok(true);
            }
            if self.est.t_s - t0 >= timeout_s {
                break Ok(false);
            }
        };
        self.leg_path.clear();
        Ok(outcome)
    }

    /// Runs the loop for `duration_s` with the controller's goal or command as it is; with
    /// `until_stopped`, returns as soon as the gait stands, after at most `duration_s`.
    pub fn stand(
        &mut self,
        duration_s: f64,
        until_stopped: bool,
    ) -> InspectionResult<Result<(), Stop>> {
        let t0 = self.est.t_s;
        while self.est.t_s - t0 < duration_s {
            if until_stopped && !self.ctl.is_walking(self.est.t_s) {
                break;
            }
            if let Err(stop) = self.step(None)? {
                return Ok(Err(stop));
            }
        }
        Ok(Ok(()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polyline_distance_is_to_the_nearest_segment() {
        let path = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]];
        assert!((polyline_distance_m(&path, [0.5, 0.2]) - 0.2).abs() < 1e-12);
        assert!((polyline_distance_m(&path, [1.3, 0.5]) - 0.3).abs() < 1e-12);
        assert!((polyline_distance_m(&path, [-1.0, 0.0]) - 1.0).abs() < 1e-12);
        assert!((polyline_distance_m(&[[2.0, 2.0]], [2.0, 3.0]) - 1.0).abs() < 1e-12);
        assert_eq!(polyline_distance_m(&[], [0.0, 0.0]), f64::INFINITY);
    }
}
