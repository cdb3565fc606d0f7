//! [`WalkingController`]: the whole walking stack run from a [`StateEstimate`] at the control rate.
//!
//! Each call to [`WalkingController::step`] (1 kHz):
//! 1. forward kinematics of the estimate; sole poses and Jacobians;
//! 2. at the MPC rate (50 Hz): velocity planner toward the goal (eq. (vel-planner)) or the manual
//!    command, gait switch (stance when the command is zero), footholds, and one MPC solve;
//! 3. swing-foot trajectory sample and leg IK, stance-leg references, and the low level
//!    (`wbc`) with the MPC wrench of the current node.
//!
//! The MPC runs synchronously inside `step`, so a simulated trial stays deterministic.

use crate::foothold::{FootholdQuery, FootholdSettings, plan_foothold, rot_z};
use crate::gait::{GaitSchedule, GaitTiming, SwingPhase};
use crate::leg_ik::{LegIk, SOLE_FRAMES};
use crate::mpc::constraints::ankle_torque::AnkleTorqueLimits;
use crate::mpc::dynamics::locked_inertia_about;
use crate::mpc::problem::layout;
use crate::mpc::{
    CentroidalProblem, MpcNode, MpcSettings, MpcSolution, MpcSolver, MpcStats, MpcWeights, NX,
};
use crate::navigation::{CommandLimits, RouteFollower};
use crate::saturation::{DriveLimiter, SaturationStats};
use crate::settings::ControllerSettings;
use crate::single_step::{Footstep, SingleStepPlanner, SingleStepSettings, StandingFeet};
use crate::swing::SwingTrajectory;
use crate::types::{Foot, StateEstimate, VelocityCommand, wrap_angle_rad};
use crate::velocity_planner::{VelocityPlanner, VelocityPlannerSettings};
use crate::velocity_trim::{VelocityTrim, VelocityTrimSettings};
use crate::wbc::{LowLevelGains, LowLevelInput, joint_commands};
use robot::actuators::{ActuatorProfile, Actuators};
use robot::math::{Isometry3, Translation3, UnitQuaternion, Vector3, Vector6};
use robot::na::Vector2;
use robot::planar::Pose2;
use robot::{Data, JointCommand, Model, ReferenceFrame};

mod planning;
#[cfg(test)]
mod tests;

/// Counters of a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WalkingStats {
    /// MPC solve statistics.
    pub mpc: MpcStats,
    /// Control ticks run.
    pub ticks: usize,
    /// How often and how long the commands asked for more than the drives give (ratios before
    /// the clamp, at the estimate).
    pub saturation: SaturationStats,
    /// Steps (swings) completed.
    pub steps: usize,
}

/// Where the walk to a goal stands (the paper's hybrid switch between velocity and single-step
/// mode).
#[derive(Clone, Debug, PartialEq)]
pub enum GoalMode {
    /// Velocity mode: the velocity planner drives the gait toward the goal.
    Velocity,
    /// Near the goal: the command is zero and the gait comes to rest before single steps are
    /// planned from where the feet stand.
    Settling {
        /// When settling began, s.
        since_s: f64,
        /// Single-step rounds run so far.
        rounds: usize,
    },
    /// Single steps onto the goal pose.
    Stepping {
        /// The footsteps, one per gait step.
        plan: Vec<Footstep>,
        /// Single-step rounds run so far, this one included.
        rounds: usize,
    },
    /// Following a planned leg ([`WalkingController::follow_route`]) toward the goal.
    Following,
    /// Standing at the goal.
    Done,
}

#[derive(Clone, Debug)]
struct ActiveSwing {
    phase: SwingPhase,
    traj: SwingTrajectory,
    /// Where the sole met the ground if it did before the planned touch-down (flat, world).
    landed: Option<Isometry3<f64>>,
}

/// A swing foot this close to the ground late in its swing has landed, m.
const EARLY_TOUCHDOWN_HEIGHT_M: f64 = 0.003;
/// ... if at least this far through its swing.
const EARLY_TOUCHDOWN_PROGRESS: f64 = 0.75;

/// Share of an ankle pair's torque budget the MPC's wrenches may use. The whole of it: the joint
/// PD's part on top is clamped by the drives. With 0.8, 4 of the sweep's 16 lateral 100 N pushes
/// fell on the hardware and the estimate, 0 with 1; a goal walk saturated 30 ticks in 6.5 s
/// either way, against 1180 without the budget.
const ANKLE_TORQUE_MARGIN: f64 = 1.0;

/// The walking controller.
#[derive(Debug)]
pub struct WalkingController {
    model: Model,
    data: Data,
    settings: ControllerSettings,
    mpc_settings: MpcSettings,
    /// Footholds.
    pub(crate) foothold: FootholdSettings,
    /// Joint gains of the low level.
    pub(crate) gains: LowLevelGains,
    /// Fraction of the way from the commanded path to the centre of the feet in contact that the
    /// MPC's lateral CoM reference takes at each node (0 = pure velocity reference). Default 0.3
    /// (0.6 fell sooner in trials once the velocity reference starts from the measurement).
    pub(crate) lateral_support_tracking: f64,
    /// Time constant of the MPC's velocity reference from the measured CoM velocity to the
    /// command, s. Default 0.3.
    pub(crate) reference_ramp_s: f64,
    /// Factor on the MPC's horizontal CoM position weights in single-step mode. Default 10.
    pub(crate) single_step_position_gain: f64,
    /// Share of the measured lateral velocity the ramp starts from (0: the lateral reference is
    /// the command). Default 1.
    pub(crate) reference_ramp_lateral: f64,
    gait: GaitSchedule,
    planner: VelocityPlanner,
    command_limits: CommandLimits,
    /// Integral trim of a held velocity command.
    pub(crate) velocity_trim: VelocityTrim,
    mpc: MpcSolver,
    leg_ik: LegIk,
    sole_ids: [usize; 2],
    goal: Option<Pose2>,
    manual: Option<VelocityCommand>,
    cmd: VelocityCommand,
    last_mpc_t_s: Option<f64>,
    solution: Option<MpcSolution>,
    swing: [Option<ActiveSwing>; 2],
    leg_q_ref: [[f64; 6]; 2],
    com_height_ref_m: Option<f64>,
    base_height_ref_m: f64,
    yaw_ref_rad: Option<f64>,
    arm_q_ref: Vec<f64>,
    stats: WalkingStats,
    limiter: DriveLimiter,
    last_problem: Option<CentroidalProblem>,
    mode: GoalMode,
    route: Option<RouteFollower>,
    /// A goal is accepted without single steps within this distance (m) and heading (rad).
    accept: [f64; 2],
    single_step: Option<SingleStepPlanner>,
    /// The CoM's standing offset from the base, heading frame, m (captured on the first tick).
    com_in_base_m: Vector2<f64>,
}

/// One tick's joint-space references for the low level ([`WalkingController::step`]).
struct LegReferences {
    q_ref: Vec<f64>,
    qd_ref: Vec<f64>,
    a_ref: Vec<f64>,
    any_accel: bool,
    stance: [Option<(robot::math::Matrix6xX<f64>, Vector6<f64>)>; 2],
    swing_flags: [bool; 2],
}

/// What the controller sees of the robot at one tick (after forward kinematics).
#[derive(Clone)]
struct Kinematics {
    world_from_base: Isometry3<f64>,
    com: Vector3<f64>,
    com_vel: Vector3<f64>,
    omega_world: Vector3<f64>,
    yaw: f64,
    roll: f64,
    pitch: f64,
    soles: [Isometry3<f64>; 2],
}

fn yaw_of(r: &UnitQuaternion<f64>) -> f64 {
    r.euler_angles().2
}

/// The sideways offset (in the heading `yaw_rad`, world axes, z = 0) from `pos` to the centre of
/// the feet in `contact`: the CoM's sway toward its support. Zero with no foot in contact.
fn support_sway(
    contact: &[bool; 2],
    foot_m: &[Vector3<f64>; 2],
    pos: &Vector3<f64>,
    yaw_rad: f64,
) -> Vector3<f64> {
    let n = contact.iter().filter(|c| **c).count();
    if n == 0 {
        return Vector3::zeros();
    }
    let centre = (0..2)
        .filter(|i| contact[*i])
        .map(|i| foot_m[i])
        .sum::<Vector3<f64>>()
        / n as f64;
    let r = rot_z(yaw_rad);
    let mut d = r.transpose() * (centre - pos);
    d.x = 0.0;
    d.z = 0.0;
    r * d
}

impl WalkingController {
    /// A controller for `model` (which must have the `l_sole` / `r_sole` frames) with `settings`.
    pub fn new(model: &Model, settings: ControllerSettings) -> crate::Result<Self> {
        if let Some((field, problem)) = settings.validate().into_iter().next() {
            return Err(crate::Error::Settings { field, problem });
        }
        let mpc_settings = MpcSettings {
            horizon_nodes: settings.mpc_horizon_nodes,
            dt_s: settings.mpc_dt_s,
            mu: settings.friction_mu,
            weights: MpcWeights {
                // A heavier terminal cost: walking trials went further and fell later with 10
                // than with the default 2 (the plan commits to the commanded velocity).
                terminal_scale: 10.0,
                ..MpcWeights::default()
            },
            ..MpcSettings::default()
        };
        let mpc = MpcSolver::new(mpc_settings.clone())?;
        let planner = VelocityPlanner::new(VelocityPlannerSettings {
            kp: settings.velocity_kp,
            ki: settings.velocity_ki,
            kd: settings.velocity_kd,
            v_max: [
                settings.max_vx_mps,
                settings.max_vy_mps,
                settings.max_yaw_rate_radps,
            ],
            ..VelocityPlannerSettings::default()
        });
        let timing = GaitTiming {
            step_s: settings.step_duration_s,
            swing_s: settings.swing_duration_s,
        };
        let command_limits = CommandLimits {
            forward_mps: settings.max_vx_mps,
            backward_mps: settings
                .navigation
                .max_backward_mps
                .min(settings.max_vx_mps),
            sideways_mps: settings.max_vy_mps,
            yaw_rate_radps: settings.max_yaw_rate_radps,
        };
        let sole_ids = [
            model.frame_id(SOLE_FRAMES[0])?,
            model.frame_id(SOLE_FRAMES[1])?,
        ];
        Ok(Self {
            data: Data::new(model),
            leg_ik: LegIk::new(model)?,
            model: model.clone(),
            base_height_ref_m: settings.base_height_m,
            settings,
            mpc_settings,
            foothold: FootholdSettings::default(),
            gains: LowLevelGains::default(),
            lateral_support_tracking: 0.3,
            reference_ramp_s: 0.3,
            reference_ramp_lateral: 1.0,
            single_step_position_gain: 10.0,
            gait: {
                let mut g = GaitSchedule::new(timing);
                g.start_delay_s = 0.4;
                g
            },
            planner,
            command_limits,
            velocity_trim: VelocityTrim::new(VelocityTrimSettings::default()),
            mpc,
            sole_ids,
            goal: None,
            manual: None,
            cmd: VelocityCommand::default(),
            last_mpc_t_s: None,
            solution: None,
            swing: [None, None],
            leg_q_ref: [[0.0; 6]; 2],
            com_height_ref_m: None,
            yaw_ref_rad: None,
            arm_q_ref: vec![0.0; 14],
            stats: WalkingStats::default(),
            limiter: DriveLimiter::new(Actuators::new(model, ActuatorProfile::Wbc)?),
            last_problem: None,
            mode: GoalMode::Velocity,
            route: None,
            accept: [0.0; 2],
            single_step: None,
            com_in_base_m: Vector2::zeros(),
        })
    }

    /// Walk toward `goal` in velocity mode (the velocity planner sets the command).
    pub fn set_goal(&mut self, goal: Pose2) {
        if self.goal != Some(goal) || self.route.is_some() {
            self.mode = GoalMode::Velocity;
        }
        self.aim_at(goal);
    }

    /// Takes `goal` as the goal of a walk without a route or a manual command, accepted within the
    /// single-step settings' distance and heading.
    fn aim_at(&mut self, goal: Pose2) {
        self.goal = Some(goal);
        self.manual = None;
        self.route = None;
        self.accept = [
            self.settings.single_step_accept_m,
            self.settings.single_step_accept_rad,
        ];
    }

    /// Walk a planned leg: the route follower ([`crate::navigation`]) tracks its timed path, and
    /// near its goal (the last sample, inside the single-step switch distance and angle, once
    /// the follower's clock is at the end) single steps put the base on the goal, as after
    /// [`Self::set_goal`]. Without single-step control the velocity planner finishes the walk.
    /// A walk that comes to rest within `accept_m` of the goal and `accept_rad` of its heading
    /// takes no single steps (for a stance, the part of its tolerance circle that keeps a margin).
    pub fn follow_route(&mut self, follower: RouteFollower, accept_m: f64, accept_rad: f64) {
        self.goal = Some(follower.goal());
        self.manual = None;
        self.route = Some(follower);
        self.mode = GoalMode::Following;
        self.accept = [accept_m.max(0.0), accept_rad.max(0.0)];
    }

    /// The route follower of the leg being walked, if any.
    pub fn route_follower(&self) -> Option<&RouteFollower> {
        self.route.as_ref()
    }

    /// Walk to `goal` by single steps only, from the current stance (no velocity-mode phase):
    /// the gait comes to rest, then the single-step planner splits the offset into poses
    /// (any distance; Kuavo's per-pose limits). For a final approach where overshooting is not
    /// allowed, e.g. the last few decimetres to a stance beside the car. `t_s` is the current
    /// time. Without single-step control enabled this is [`Self::set_goal`].
    pub fn set_goal_by_single_steps(&mut self, goal: Pose2, t_s: f64) {
        if !self.settings.single_step_enabled {
            self.set_goal(goal);
            return;
        }
        self.aim_at(goal);
        self.mode = GoalMode::Settling {
            since_s: t_s,
            rounds: 0,
        };
    }

    /// The hybrid mode of the walk to the goal.
    pub fn goal_mode(&self) -> &GoalMode {
        &self.mode
    }

    /// Follow a fixed velocity command instead of a goal (a zero command stands). The command is
    /// slewed to at the gait's accelerations from the one the walk follows now, and trimmed so
    /// the walk's mean velocity meets it (`velocity_trim`).
    pub fn set_velocity_command(&mut self, cmd: VelocityCommand) {
        if self.manual.is_none() {
            self.velocity_trim.start_from(self.cmd);
        }
        self.manual = Some(cmd);
        self.goal = None;
        self.route = None;
        self.mode = GoalMode::Velocity;
    }

    /// The command in force (from the planner or the manual one).
    pub fn command(&self) -> VelocityCommand {
        self.cmd
    }

    /// Whether the gait is walking at `t_s`.
    pub fn is_walking(&self, t_s: f64) -> bool {
        self.gait.is_walking(t_s)
    }

    /// Whether a goal is set, reached, and the robot stands.
    pub fn goal_reached(&self, est_t_s: f64) -> bool {
        let settled = if self.settings.single_step_enabled {
            self.mode == GoalMode::Done
        } else {
            self.cmd.is_zero()
        };
        self.goal.is_some() && settled && !self.gait.is_walking(est_t_s)
    }

    /// Statistics so far.
    pub fn stats(&self) -> WalkingStats {
        let mut s = self.stats.clone();
        s.mpc = self.mpc.stats.clone();
        s
    }

    /// The last MPC solution.
    pub fn last_solution(&self) -> Option<&MpcSolution> {
        self.solution.as_ref()
    }

    /// Time of the state the last MPC solve started from, s: its predicted state `x_k` (in
    /// [`last_solution`](Self::last_solution)) is for this time plus `k` MPC intervals.
    pub fn last_solve_t_s(&self) -> Option<f64> {
        self.last_mpc_t_s
    }

    /// The problem of the last MPC solve.
    pub fn last_problem(&self) -> Option<&CentroidalProblem> {
        self.last_problem.as_ref()
    }

    /// The MPC settings in use.
    pub fn mpc_settings(&self) -> &MpcSettings {
        &self.mpc_settings
    }

    fn kinematics(&mut self, est: &StateEstimate) -> crate::Result<Kinematics> {
        let q = est.q.as_slice();
        let v = est.v.as_slice();
        let hg = robot::centroidal_momentum(&self.model, &mut self.data, q, v)?;
        let m = self.model.total_mass_kg();
        let world_from_base = robot::kinematics::base_pose(q);
        let (roll, pitch, yaw) = world_from_base.rotation.euler_angles();
        Ok(Kinematics {
            world_from_base,
            com: self.data.com,
            com_vel: Vector3::new(hg[0], hg[1], hg[2]) / m,
            omega_world: world_from_base.rotation * Vector3::new(v[3], v[4], v[5]),
            yaw,
            roll,
            pitch,
            soles: [
                self.data.world_from_frame[self.sole_ids[0]],
                self.data.world_from_frame[self.sole_ids[1]],
            ],
        })
    }

    /// One control tick: returns the 26 joint commands (model joint order) within the drives'
    /// limits.
    pub fn step(&mut self, est: &StateEstimate) -> crate::Result<Vec<JointCommand>> {
        let mut commands = self.desired_commands(est)?;
        self.limit_commands(est, &mut commands);
        Ok(commands)
    }

    /// The drives' limits the commands are held to.
    pub fn actuators(&self) -> &Actuators {
        self.limiter.actuators()
    }

    /// Holds the commands to `actuators`' limits instead of the model's URDF limits (the
    /// default).
    pub fn with_actuators(mut self, actuators: Actuators) -> crate::Result<Self> {
        if actuators.len() != self.model.n_joints() {
            return Err(crate::Error::DimensionMismatch {
                what: "actuators",
                expected: self.model.n_joints(),
                got: actuators.len(),
            });
        }
        let ankle_torque = self.ankle_torque_limits(&actuators)?;
        if ankle_torque != self.mpc_settings.ankle_torque {
            self.mpc_settings.ankle_torque = ankle_torque;
            self.mpc = MpcSolver::new(self.mpc_settings.clone())?;
        }
        self.limiter = DriveLimiter::new(actuators);
        Ok(self)
    }

    /// The MPC's ankle budget under `actuators`: none without ankle linkages; otherwise the
    /// smallest pair's budget and each sole centre's offset from its ankle (the sole frame must
    /// hang on the body the linkage's roll joint moves).
    fn ankle_torque_limits(
        &self,
        actuators: &Actuators,
    ) -> crate::Result<Option<AnkleTorqueLimits>> {
        if actuators.ankles.is_empty() {
            return Ok(None);
        }
        let mut sole_from_ankle_m = [[0.0; 3]; 2];
        let mut budget_nm = f64::INFINITY;
        for (side, &id) in self.sole_ids.iter().enumerate() {
            let frame = &self.model.frames[id];
            let ankle = actuators
                .ankles
                .iter()
                .find(|a| a.roll_joint + 1 == frame.body)
                .ok_or_else(|| crate::Error::Settings {
                    field: "actuators",
                    problem: format!(
                        "no ankle linkage drives the body of the sole frame `{}`",
                        frame.name
                    ),
                })?;
            let r = frame.body_from_frame.translation.vector;
            sole_from_ankle_m[side] = [r.x, r.y, r.z];
            budget_nm = budget_nm.min(2.0 * ankle.motor_peak_nm);
        }
        Ok(Some(AnkleTorqueLimits {
            budget_nm,
            margin: ANKLE_TORQUE_MARGIN,
            sole_from_ankle_m,
        }))
    }

    /// One control tick before the drives' limits: the 26 joint commands the controller wants.
    pub fn desired_commands(&mut self, est: &StateEstimate) -> crate::Result<Vec<JointCommand>> {
        est.check(self.model.nq, self.model.nv)?;
        let t = est.t_s;
        let kin = self.kinematics(est)?;
        if self.stats.ticks == 0 {
            self.capture_standing(est, &kin);
        }
        let dt_mpc = 1.0 / self.settings.mpc_rate_hz;
        let due = match self.last_mpc_t_s {
            None => true,
            Some(t0) => t - t0 >= dt_mpc - 0.25 * self.settings.control_dt_s,
        };
        if due {
            self.run_mpc(est, &kin)?;
        }
        let q = est.q.as_slice();
        let v = est.v.as_slice();
        let h = robot::nonlinear_effects(&self.model, &mut self.data, q, v)?.clone();
        let contact = self.gait.contact_at(t);
        self.track_swings(t, &kin, due);
        let refs = self.leg_references(t, &kin, v, contact)?;
        let h = if refs.any_accel {
            robot::rnea(&self.model, &mut self.data, q, v, &refs.a_ref)?.clone()
        } else {
            h
        };
        let input = LowLevelInput {
            nonlinear_effects: h,
            stance: refs.stance,
            swing: refs.swing_flags,
            q_ref_rad: refs.q_ref,
            qd_ref_radps: refs.qd_ref,
        };
        self.stats.ticks += 1;
        Ok(joint_commands(&self.model, &input, &self.gains))
    }

    /// Applies the drives' limits to a tick's final commands (the walking controller's, with any
    /// arm commands written over them) and counts their saturation at the estimate
    /// ([`crate::saturation`]). [`WalkingController::step`] calls it; a caller that edits the
    /// commands of [`WalkingController::desired_commands`] calls it once per tick itself.
    pub fn limit_commands(&mut self, est: &StateEstimate, commands: &mut [JointCommand]) {
        self.limiter
            .apply(&self.model, est, commands, &mut self.stats.saturation);
    }

    /// On the first tick: the standing feet and CoM offset the single steps and the MPC's
    /// standing reference keep, and the legs' joint references from the measured angles.
    fn capture_standing(&mut self, est: &StateEstimate, kin: &Kinematics) {
        let (s, c) = kin.yaw.sin_cos();
        let base = kin.world_from_base.translation.vector;
        let in_heading = |p: &Vector3<f64>| {
            let d = p - base;
            Vector2::new(c * d.x + s * d.y, -s * d.x + c * d.y)
        };
        let feet = StandingFeet {
            sole_in_base_m: [0, 1].map(|i| in_heading(&kin.soles[i].translation.vector)),
        };
        self.com_in_base_m = in_heading(&kin.com);
        self.single_step = Some(SingleStepPlanner::new(
            SingleStepSettings {
                max_dx_m: self.settings.single_step_max_dx_m,
                max_dy_m: self.settings.single_step_max_dy_m,
                max_dyaw_rad: self.settings.single_step_max_dyaw_rad,
                ..SingleStepSettings::default()
            },
            feet,
        ));
        for foot in Foot::BOTH {
            for k in 0..6 {
                self.leg_q_ref[foot.index()][k] = est.q[self.leg_ik.idx_q[foot.index()][k]];
            }
        }
    }

    /// Starts, retargets and ends the swing trajectories at `t_s` (retargets only on an MPC tick,
    /// `due`), and counts the finished steps.
    fn track_swings(&mut self, t: f64, kin: &Kinematics, due: bool) {
        let current = self.gait.swing_at(t);
        for foot in Foot::BOTH {
            let i = foot.index();
            match current {
                Some(s) if s.foot == foot => {
                    let fresh = self.swing[i].as_ref().is_none_or(|a| a.phase != s);
                    let (target, target_yaw) = self.foothold_for(&s, t, kin, true);
                    if fresh {
                        let sole = &kin.soles[i];
                        let start_yaw = yaw_of(&sole.rotation);
                        self.swing[i] = Some(ActiveSwing {
                            phase: s,
                            traj: SwingTrajectory {
                                start_m: sole.translation.vector,
                                end_m: target,
                                start_yaw_rad: start_yaw,
                                end_yaw_rad: start_yaw + wrap_angle_rad(target_yaw - start_yaw),
                                apex_height_m: self.settings.swing_height_m,
                                duration_s: s.touchdown_s - s.liftoff_s,
                            },
                            landed: None,
                        });
                    } else if s.progress(t) >= EARLY_TOUCHDOWN_PROGRESS
                        && kin.soles[i].translation.z < EARLY_TOUCHDOWN_HEIGHT_M
                    {
                        // An early touch-down: hold the foot where it landed instead of
                        // dragging it along the ground to the rest of its trajectory (that
                        // saturated the friction cone for ~20 ms after each impact).
                        let a = self.swing[i].as_mut().expect("present");
                        if a.landed.is_none() {
                            let sole = &kin.soles[i];
                            a.landed = Some(Isometry3::from_parts(
                                Translation3::new(sole.translation.x, sole.translation.y, 0.0),
                                UnitQuaternion::from_euler_angles(0.0, 0.0, yaw_of(&sole.rotation)),
                            ));
                        }
                    } else if due && s.progress(t) < 0.7 {
                        let a = self.swing[i].as_mut().expect("present");
                        a.traj.end_m = target;
                        a.traj.end_yaw_rad = a.traj.start_yaw_rad
                            + wrap_angle_rad(target_yaw - a.traj.start_yaw_rad);
                    }
                }
                _ => {
                    if self.swing[i].take().is_some() {
                        self.stats.steps += 1;
                    }
                }
            }
        }
    }

    /// The legs' joint references (inverse kinematics of each sole's target: the swing
    /// trajectory, where it landed, or flat under the desired base), their rates and the swing
    /// legs' accelerations, each stance foot's Jacobian and MPC wrench, and the arms' references.
    fn leg_references(
        &mut self,
        t: f64,
        kin: &Kinematics,
        v: &[f64],
        contact: [bool; 2],
    ) -> crate::Result<LegReferences> {
        let nj = self.model.joints.len();
        let mut q_ref = vec![0.0; nj];
        let mut qd_ref = vec![0.0; nj];
        let yaw_ref = self.yaw_ref_rad.unwrap_or(kin.yaw);
        let base_des = Isometry3::from_parts(
            Translation3::new(
                kin.world_from_base.translation.x,
                kin.world_from_base.translation.y,
                self.base_height_ref_m,
            ),
            UnitQuaternion::from_euler_angles(0.0, 0.0, yaw_ref),
        );
        let mut stance = [None, None];
        let mut swing_flags = [false; 2];
        let vb = robot::math::Vector6::new(v[0], v[1], v[2], v[3], v[4], v[5]);
        // Joint accelerations of the swing legs' trajectories, for the inertial feed-forward.
        let mut a_ref = vec![0.0; self.model.nv];
        let mut any_accel = false;
        let node = self
            .last_mpc_t_s
            .map(|t0| ((t - t0) / self.mpc_settings.dt_s).floor().max(0.0) as usize)
            .unwrap_or(0);
        for foot in Foot::BOTH {
            let i = foot.index();
            let jac = robot::frame_jacobian(
                &self.model,
                &self.data,
                self.sole_ids[i],
                ReferenceFrame::LocalWorldAligned,
            )?;
            let idx_v = self.leg_ik.idx_v[i];
            let mut jl = robot::math::Matrix6::zeros();
            for (c, &iv) in idx_v.iter().enumerate() {
                jl.set_column(c, &jac.column(iv));
            }
            let jb = jac.fixed_columns::<6>(0).into_owned();
            let (base_from_sole, foot_vel_world, foot_acc_world, swinging) =
                self.sole_target(i, t, kin, &base_des);
            swing_flags[i] = swinging;
            let ql = self.leg_ik.solve(foot, &base_from_sole, &self.leg_q_ref[i]);
            self.leg_q_ref[i] = ql;
            // Joint rates that realise the foot velocity given the base's velocity (linear and
            // angular: leaving the base's rotation out ran the swing foot off its path).
            let rhs = foot_vel_world - jb * vb;
            let lu = jl.lu();
            let qd = lu.solve(&rhs).unwrap_or_else(Vector6::zeros);
            if foot_acc_world != Vector6::zeros()
                && let Some(qdd) = lu.solve(&foot_acc_world)
            {
                // The leg's share of M qdd (the Jdot qd term and the base acceleration are left
                // out): without it the lagging swing leg ran the foot 1-2 cm off its path.
                for k in 0..6 {
                    if qdd[k].is_finite() {
                        a_ref[idx_v[k]] = qdd[k].clamp(-200.0, 200.0);
                        any_accel = true;
                    }
                }
            }
            for k in 0..6 {
                let j = idx_v[k] - 6;
                q_ref[j] = ql[k];
                qd_ref[j] = if qd[k].is_finite() {
                    qd[k].clamp(-8.0, 8.0)
                } else {
                    0.0
                };
            }
            if contact[i] && self.swing[i].is_none() {
                let w = self
                    .solution
                    .as_ref()
                    .map(|s| s.wrench(node, i))
                    .unwrap_or_else(Vector6::zeros);
                stance[i] = Some((jac, w));
            }
        }
        for (k, j) in (12..nj).enumerate() {
            q_ref[j] = self.arm_q_ref.get(k).copied().unwrap_or(0.0);
        }
        Ok(LegReferences {
            q_ref,
            qd_ref,
            a_ref,
            any_accel,
            stance,
            swing_flags,
        })
    }

    /// Foot `i`'s sole target in the base frame at `t_s`, with its world velocity and
    /// acceleration and whether it swings: on its swing trajectory, held where it landed early,
    /// or (in stance) flat on the ground under the desired base `base_des`.
    fn sole_target(
        &self,
        i: usize,
        t: f64,
        kin: &Kinematics,
        base_des: &Isometry3<f64>,
    ) -> (Isometry3<f64>, Vector6<f64>, Vector6<f64>, bool) {
        if let Some(a) = &self.swing[i]
            && let Some(landed) = &a.landed
        {
            (
                kin.world_from_base.inverse() * landed,
                Vector6::zeros(),
                Vector6::zeros(),
                true,
            )
        } else if let Some(a) = &self.swing[i] {
            let smp = a.traj.sample(t - a.phase.liftoff_s);
            let world_sole = Isometry3::from_parts(
                Translation3::from(smp.position_m),
                UnitQuaternion::from_euler_angles(0.0, 0.0, smp.yaw_rad),
            );
            let vel = Vector6::new(
                smp.velocity_mps.x,
                smp.velocity_mps.y,
                smp.velocity_mps.z,
                0.0,
                0.0,
                smp.yaw_rate_radps,
            );
            let acc = Vector6::new(
                smp.acceleration_mps2.x,
                smp.acceleration_mps2.y,
                smp.acceleration_mps2.z,
                0.0,
                0.0,
                smp.yaw_accel_radps2,
            );
            (kin.world_from_base.inverse() * world_sole, vel, acc, true)
        } else {
            let sole = &kin.soles[i];
            let flat = Isometry3::from_parts(
                Translation3::new(sole.translation.x, sole.translation.y, 0.0),
                UnitQuaternion::from_euler_angles(0.0, 0.0, yaw_of(&sole.rotation)),
            );
            (
                base_des.inverse() * flat,
                Vector6::zeros(),
                Vector6::zeros(),
                false,
            )
        }
    }
}
