//! Walking trials: the Rapier simulator and the walking controller in one deterministic loop.
//!
//! The controller never sees the simulator: each tick the loop copies the simulator's true state
//! into a [`controller::StateEstimate`] (no estimator: the true state is the estimate), asks the
//! controller for 26 joint commands, and steps the physics with them. The MPC runs synchronously
//! inside the controller's tick (physics paused), so the same seed gives a bit-identical trial.

use crate::fall::FallDetector;
use crate::observer::{Scene, Tap, TrialObserver};
use crate::sensing::{EstimateErrorReport, EstimateErrors, SensorSettings, StateSource};
use anyhow::Context;
use controller::saturation::SaturationStats;
use controller::{ControllerSettings, Pose2, StateEstimate, VelocityCommand, WalkingController};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robot::Model;
use robot::actuators::{ActuatorProfile, Actuators};
use robot::math::{DVector, Isometry3, Translation3, UnitQuaternion};
use serde::Serialize;
use sim::{SimSettings, SimWorld};
use std::time::Instant;

/// What a walking trial should do.
#[derive(Clone, Debug)]
pub enum WalkTask {
    /// Walk to a planar pose in velocity mode and stop there.
    Goal(Pose2),
    /// Follow a fixed velocity command for the whole trial.
    Velocity(VelocityCommand),
}

/// Trial configuration.
#[derive(Clone, Debug)]
pub struct WalkTrialConfig {
    /// The task.
    pub task: WalkTask,
    /// Explicit start pose of the base in the world (x, y, yaw). `None` (the default): the standing
    /// start at the origin with the seeded jitter below; `Some(pose)`: exactly this pose, no jitter.
    pub start: Option<Pose2>,
    /// Seed of the start-pose jitter.
    pub seed: u64,
    /// Start-pose jitter: uniform in +-this in x and y, m. Default 0.005.
    pub start_jitter_m: f64,
    /// Start heading jitter: uniform in +-this, rad. Default 0.01.
    pub start_jitter_rad: f64,
    /// Stop after this much simulated time, s.
    pub max_time_s: f64,
    /// For a goal task: stop once the robot has stood at the goal this long, s. Default 0.5.
    pub settle_s: f64,
    /// Controller settings.
    pub controller: ControllerSettings,
    /// Simulator settings.
    pub sim: SimSettings,
    /// Record a trace sample every this many ticks (0 = no trace). Default 0.
    pub trace_every: usize,
    /// Pushes on the base during the trial (disturbances). Default none.
    pub pushes: Vec<Push>,
    /// The simulated robot's link masses and rotational inertias are this multiple of the
    /// model's, while the controller keeps the nominal model (a mass error). Default 1.
    pub mass_scale: f64,
    /// An unmodelled payload in the right hand (frame [`PAYLOAD_FRAME`], at the scanner's
    /// offset [`scenario::default_tool_offset`]), kg; the controller does not know it.
    /// Default 0 (none).
    pub payload_kg: f64,
    /// [`WalkTrialReport::mean_velocity_heading`] averages from this simulated time on, s.
    /// Default 2.
    pub velocity_window_start_s: f64,
    /// Sensor models and the estimator between the simulator and the controller (default: the
    /// default sensors); `None` gives the controller the simulator's true state.
    pub sensors: Option<SensorSettings>,
}

/// The frame the payload of [`WalkTrialConfig::payload_kg`] hangs on: the right hand.
pub const PAYLOAD_FRAME: &str = "zarm_r7_end_effector";

/// The frame a push's force is given in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PushFrame {
    /// The world frame.
    World,
    /// The base's heading frame (x forward, y left, z up), rotated with the base's yaw at each
    /// tick of the push.
    Heading,
}

/// A constant force on the base's centre of mass over an interval of the trial.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Push {
    /// Simulated time at which the push starts, s.
    pub start_s: f64,
    /// How long it lasts, s.
    pub duration_s: f64,
    /// The force, N, in `frame`.
    pub force_n: [f64; 3],
    /// The frame of `force_n`.
    pub frame: PushFrame,
}

impl Push {
    /// Whether the push acts on the physics step that starts at `t_s`.
    pub fn active_at(&self, t_s: f64) -> bool {
        t_s >= self.start_s && t_s < self.start_s + self.duration_s
    }

    /// The force in the world for a base heading of `yaw_rad`, N.
    pub fn force_in_world_n(&self, yaw_rad: f64) -> robot::math::Vector3<f64> {
        let [x, y, z] = self.force_n;
        match self.frame {
            PushFrame::World => robot::math::Vector3::new(x, y, z),
            PushFrame::Heading => {
                let (s, c) = yaw_rad.sin_cos();
                robot::math::Vector3::new(c * x - s * y, s * x + c * y, z)
            }
        }
    }
}

impl WalkTrialConfig {
    /// Defaults for `task`: 60 s limit, Kuavo settings, the hardware's drives
    /// ([`SimSettings::default`]) and the default sensors.
    pub fn new(task: WalkTask) -> Self {
        Self {
            task,
            start: None,
            seed: 0,
            start_jitter_m: 0.005,
            start_jitter_rad: 0.01,
            max_time_s: 60.0,
            settle_s: 0.5,
            controller: ControllerSettings::default(),
            sim: SimSettings {
                actuators: ActuatorProfile::default(),
                ..SimSettings::default()
            },
            trace_every: 0,
            pushes: Vec::new(),
            mass_scale: 1.0,
            payload_kg: 0.0,
            velocity_window_start_s: 2.0,
            sensors: Some(SensorSettings::default()),
        }
    }

    /// Checks the disturbance fields (pushes, mass scale, payload, velocity window).
    fn check_disturbances(&self) -> anyhow::Result<()> {
        if !(self.mass_scale.is_finite() && self.mass_scale > 0.0) {
            anyhow::bail!("mass_scale {}: must be finite and > 0", self.mass_scale);
        }
        if !(self.payload_kg.is_finite() && self.payload_kg >= 0.0) {
            anyhow::bail!("payload_kg {}: must be finite and >= 0", self.payload_kg);
        }
        if !self.velocity_window_start_s.is_finite() {
            anyhow::bail!("velocity_window_start_s must be finite");
        }
        for p in &self.pushes {
            let finite = p.start_s.is_finite()
                && p.duration_s.is_finite()
                && p.duration_s >= 0.0
                && p.force_n.iter().all(|f| f.is_finite());
            if !finite {
                anyhow::bail!("push {p:?}: times and force must be finite, duration >= 0");
            }
        }
        Ok(())
    }
}

/// `model` with every body's mass and rotational inertia scaled by `scale` (centres of mass
/// kept): the simulated robot of a mass error.
pub fn scaled_mass_model(model: &Model, scale: f64) -> Model {
    let mut m = model.clone();
    for b in &mut m.bodies {
        b.inertia.mass_kg *= scale;
        b.inertia.inertia_about_com *= scale;
    }
    m
}

/// How often and how long a trial's commands asked for more torque than the drives give (load
/// ratios before the clamp, at the controller's state estimate; see `controller::saturation`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SaturationReport {
    /// The actuator profile whose limits the drives enforce (`hardware` or `wbc`).
    pub actuators: ActuatorProfile,
    /// Control ticks on which some joint's command was above its drive's limit.
    pub saturated_ticks: usize,
    /// Those ticks' time, s.
    pub saturated_s: f64,
    /// Longest run of consecutive saturated ticks, s.
    pub longest_run_s: f64,
    /// Joint of the largest load ratio (empty before the first tick).
    pub worst_joint: String,
    /// Largest commanded torque over the drive's limit, before the clamp (an ankle's is its
    /// linkage's share of the two motors).
    pub worst_ratio: f64,
    /// When the largest ratio was commanded, s.
    pub worst_t_s: f64,
    /// The joints that saturated, most saturated ticks first: (joint, ticks).
    pub saturated_joints: Vec<(String, usize)>,
}

impl SaturationReport {
    /// The report of `stats` counted at control period `dt_s` for `model`'s joints.
    pub fn new(model: &Model, actuators: &Actuators, stats: &SaturationStats, dt_s: f64) -> Self {
        let name = |k: usize| {
            model
                .joints
                .get(k)
                .map_or(String::new(), |j| j.name.clone())
        };
        let mut saturated_joints: Vec<(String, usize)> = stats
            .saturated_ticks_by_joint
            .iter()
            .enumerate()
            .filter(|(_, n)| **n > 0)
            .map(|(k, n)| (name(k), *n))
            .collect();
        saturated_joints.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
        Self {
            actuators: actuators.profile,
            saturated_ticks: stats.saturated_ticks,
            saturated_s: stats.saturated_ticks as f64 * dt_s,
            longest_run_s: stats.longest_run_ticks as f64 * dt_s,
            worst_joint: stats.worst_joint.map_or(String::new(), name),
            worst_ratio: stats.worst_ratio,
            worst_t_s: stats.worst_t_s,
            saturated_joints,
        }
    }
}

/// Time after a foot starts carrying load (more than 50 N, after being off the ground) during
/// which its forces count as the touch-down impact rather than a sustained contact force, s: the
/// landing impulse lasts a few physics steps.
pub const IMPACT_WINDOW_S: f64 = 0.01;

/// One sample of the trace.
#[derive(Clone, Debug, Serialize)]
pub struct TraceSample {
    /// Time, s.
    pub t_s: f64,
    /// Base x, y, yaw.
    pub base: [f64; 3],
    /// Base height, m.
    pub base_z_m: f64,
    /// Forward velocity of the base in its heading frame, m/s.
    pub vx_mps: f64,
    /// Commanded forward velocity, m/s.
    pub cmd_vx_mps: f64,
    /// Measured vertical force on each foot, N.
    pub fz_n: [f64; 2],
    /// Base roll and pitch, rad.
    pub roll_pitch_rad: [f64; 2],
    /// Lateral velocity of the base in its heading frame, m/s.
    pub vy_mps: f64,
    /// MPC wrench normal force planned for each foot at the current node, N.
    pub mpc_fz_n: [f64; 2],
    /// Measured world-x force on each foot, N.
    pub fx_n: [f64; 2],
    /// MPC world-x force for each foot at the current node, N.
    pub mpc_fx_n: [f64; 2],
    /// Measured CoP of each foot relative to its sole centre, world x, m (0 without contact).
    pub cop_dx_m: [f64; 2],
}

/// Outcome of a walking trial.
#[derive(Clone, Debug, Serialize)]
pub struct WalkTrialReport {
    /// Final base pose `[x (m), y (m), yaw (rad)]`.
    pub final_base: [f64; 3],
    /// Start base pose.
    pub start_base: [f64; 3],
    /// Planar distance to the goal at the end, m (goal tasks; 0 otherwise).
    pub error_m: f64,
    /// Yaw error at the end, rad (goal tasks).
    pub error_yaw_rad: f64,
    /// Whether the goal was reached and the robot stood there (goal tasks).
    pub reached: bool,
    /// Simulated time until the robot stood at the goal (or the whole trial), s.
    pub time_s: f64,
    /// Whether the robot fell ([`FallDetector::DEFAULT`]).
    pub fell: bool,
    /// Mean forward speed error over the window `[2 s, end]` for velocity tasks, m/s.
    pub mean_speed_error_mps: f64,
    /// Mean base velocity in its heading frame over the window
    /// `[WalkTrialConfig::velocity_window_start_s, end]`: forward (m/s), lateral (m/s, left
    /// positive), yaw rate (rad/s); zeros when the window is empty.
    pub mean_velocity_heading: [f64; 3],
    /// MPC solves.
    pub mpc_solves: usize,
    /// Failed MPC solves (fallback used).
    pub mpc_failures: usize,
    /// Median MPC time (assembly + solve), s.
    pub mpc_median_s: f64,
    /// 99th percentile MPC time, s.
    pub mpc_p99_s: f64,
    /// Largest measured `|f_t| / f_n` over feet carrying more than 50 N, outside the
    /// [`IMPACT_WINDOW_S`] after each touch-down (the sustained contact forces).
    pub max_friction_ratio: f64,
    /// Largest `|f_t| / f_n` inside the impact windows (touch-down impulses), for the record.
    pub max_impact_friction_ratio: f64,
    /// The MPC's friction coefficient.
    pub mpc_mu: f64,
    /// How often and how long the commands asked for more torque than the drives give.
    pub saturation: SaturationReport,
    /// How far the controller's estimate was from the truth (with sensors only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub estimate_error: Option<EstimateErrorReport>,
    /// Steps taken.
    pub steps: usize,
    /// Simulated time over wall time of the whole loop.
    pub real_time_factor: f64,
    /// Wall time, s.
    pub wall_s: f64,
    /// Trace samples (when requested).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub trace: Vec<TraceSample>,
}

/// `[x, y, yaw]` of the base in configuration `q`.
pub(crate) fn planar(q: &DVector<f64>) -> [f64; 3] {
    let pose = robot::kinematics::base_pose(q.as_slice());
    [
        pose.translation.x,
        pose.translation.y,
        pose.rotation.euler_angles().2,
    ]
}

/// The feet's friction ratios over a trial, sustained and at touch-down.
struct ContactForces {
    max_friction_ratio: f64,
    max_impact_friction_ratio: f64,
    /// When each foot began carrying more than 50 N (`Some(-1)` at the start: standing).
    loaded_since_s: [Option<f64>; 2],
}

impl Default for ContactForces {
    fn default() -> Self {
        Self {
            max_friction_ratio: 0.0,
            max_impact_friction_ratio: 0.0,
            loaded_since_s: [Some(-1.0); 2],
        }
    }
}

impl ContactForces {
    fn record(&mut self, st: &sim::SimState) {
        for (i, f) in st.feet.iter().enumerate() {
            let w = &f.wrench_in_world;
            // The impact starts when the load arrives, not at the first graze: a foot landing on
            // one corner can touch with a few newtons for ~20 ms before it takes weight.
            if !f.in_contact {
                self.loaded_since_s[i] = None;
            }
            if w[2] > 50.0 {
                let since = *self.loaded_since_s[i].get_or_insert(st.t_s);
                let ratio = (w[0] * w[0] + w[1] * w[1]).sqrt() / w[2];
                if st.t_s - since < IMPACT_WINDOW_S {
                    self.max_impact_friction_ratio = self.max_impact_friction_ratio.max(ratio);
                } else {
                    self.max_friction_ratio = self.max_friction_ratio.max(ratio);
                }
            }
        }
    }
}

/// One trace sample of the state after a step.
fn trace_sample(est: &StateEstimate, st: &sim::SimState, ctl: &WalkingController) -> TraceSample {
    let pose = st.world_from_base();
    let (roll, pitch, yaw) = pose.rotation.euler_angles();
    let vw = pose.rotation * robot::math::Vector3::new(st.v[0], st.v[1], st.v[2]);
    let mpc = ctl.last_solution();
    TraceSample {
        t_s: est.t_s,
        base: planar(&st.q),
        base_z_m: pose.translation.z,
        vx_mps: yaw.cos() * vw.x + yaw.sin() * vw.y,
        cmd_vx_mps: ctl.command().vx_mps,
        fz_n: [st.feet[0].wrench_in_world[2], st.feet[1].wrench_in_world[2]],
        roll_pitch_rad: [roll, pitch],
        vy_mps: -yaw.sin() * vw.x + yaw.cos() * vw.y,
        mpc_fz_n: mpc
            .map(|s| [s.wrench(0, 0)[2], s.wrench(0, 1)[2]])
            .unwrap_or([0.0; 2]),
        fx_n: [st.feet[0].wrench_in_world[0], st.feet[1].wrench_in_world[0]],
        mpc_fx_n: mpc
            .map(|s| [s.wrench(0, 0)[0], s.wrench(0, 1)[0]])
            .unwrap_or([0.0; 2]),
        cop_dx_m: [0, 1].map(|i| {
            st.feet[i]
                .cop_in_world
                .map(|c| c.x - st.feet[i].world_from_sole.translation.x)
                .unwrap_or(0.0)
        }),
    }
}

/// The total force of the pushes acting on the step that starts at `t_s`, in the world, N,
/// at the base heading of configuration `q`.
fn push_force_n(pushes: &[Push], t_s: f64, q: &DVector<f64>) -> robot::math::Vector3<f64> {
    let yaw = planar(q)[2];
    pushes
        .iter()
        .filter(|p| p.active_at(t_s))
        .map(|p| p.force_in_world_n(yaw))
        .sum()
}

/// Running mean of the base velocity in its heading frame (forward, lateral, yaw rate).
#[derive(Default)]
struct VelocityMean {
    sum: [f64; 3],
    n: usize,
}

impl VelocityMean {
    /// Adds a sample: heading `yaw` (rad), linear and angular velocity in the world.
    fn add(
        &mut self,
        yaw: f64,
        v_world: &robot::math::Vector3<f64>,
        w_world: &robot::math::Vector3<f64>,
    ) {
        let (s, c) = yaw.sin_cos();
        self.sum[0] += c * v_world.x + s * v_world.y;
        self.sum[1] += -s * v_world.x + c * v_world.y;
        self.sum[2] += w_world.z;
        self.n += 1;
    }

    fn mean(&self) -> [f64; 3] {
        if self.n == 0 {
            return [0.0; 3];
        }
        self.sum.map(|x| x / self.n as f64)
    }
}

/// The speeds a walking trial measures on the true state: the mean velocity in the heading frame
/// from `velocity_window_start_s` on, and a velocity task's mean forward speed error from 2 s on.
#[derive(Default)]
struct SpeedMeasures {
    velocity: VelocityMean,
    speed_error_sum_mps: f64,
    speed_error_samples: usize,
}

impl SpeedMeasures {
    /// Adds the tick at `t_s` of the true state `st`, whose base pose is `pose`.
    fn add(&mut self, cfg: &WalkTrialConfig, t_s: f64, st: &sim::SimState, pose: &Isometry3<f64>) {
        let yaw = pose.rotation.euler_angles().2;
        let vb = robot::math::Vector3::new(st.v[0], st.v[1], st.v[2]);
        let vw = pose.rotation * vb;
        let vx_heading = yaw.cos() * vw.x + yaw.sin() * vw.y;
        if t_s >= cfg.velocity_window_start_s {
            self.velocity.add(
                yaw,
                &vw,
                &(pose.rotation * robot::math::Vector3::new(st.v[3], st.v[4], st.v[5])),
            );
        }
        if let WalkTask::Velocity(c) = &cfg.task
            && t_s >= 2.0
        {
            self.speed_error_sum_mps += vx_heading - c.vx_mps;
            self.speed_error_samples += 1;
        }
    }

    /// Mean forward speed error of a velocity task, m/s (0 without samples).
    fn mean_speed_error_mps(&self) -> f64 {
        if self.speed_error_samples > 0 {
            self.speed_error_sum_mps / self.speed_error_samples as f64
        } else {
            0.0
        }
    }
}

/// The walking trial's rig: the simulator with the robot standing at the start (the explicit
/// pose, or the seeded jitter around the origin) and the controller given its task.
fn walk_rig(
    cfg: &WalkTrialConfig,
    model: &robot::Model,
) -> anyhow::Result<(SimWorld, WalkingController, DVector<f64>)> {
    cfg.check_disturbances()?;
    let mut world = if cfg.mass_scale == 1.0 {
        SimWorld::new(model, &cfg.sim)
    } else {
        SimWorld::new(&scaled_mass_model(model, cfg.mass_scale), &cfg.sim)
    }
    .context("building the simulator")?;
    if cfg.payload_kg > 0.0 {
        let offset = scenario::default_tool_offset().position;
        world
            .attach_payload(PAYLOAD_FRAME, cfg.payload_kg, offset)
            .context("attaching the payload")?;
    }
    let mut q = sim::standing_configuration(model, cfg.controller.base_height_m)
        .context("standing configuration")?;
    let (dx, dy, dyaw) = match cfg.start {
        Some(p) => (p.x_m, p.y_m, p.yaw_rad),
        None => {
            let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
            let dx = rng.gen_range(-1.0..=1.0) * cfg.start_jitter_m;
            let dy = rng.gen_range(-1.0..=1.0) * cfg.start_jitter_m;
            let dyaw = rng.gen_range(-1.0..=1.0) * cfg.start_jitter_rad;
            (dx, dy, dyaw)
        }
    };
    let base = robot::kinematics::base_pose(q.as_slice());
    let jitter = Isometry3::from_parts(
        Translation3::new(dx, dy, 0.0),
        UnitQuaternion::from_euler_angles(0.0, 0.0, dyaw),
    );
    robot::configuration::set_base_pose(q.as_mut_slice(), &(jitter * base));
    let v = DVector::zeros(model.nv);
    world
        .set_configuration(q.as_slice(), v.as_slice())
        .context("setting the start state")?;
    let actuators = Actuators::new(model, cfg.sim.actuators).context("actuator limits")?;
    let mut ctl = WalkingController::new(model, cfg.controller.clone())
        .and_then(|c| c.with_actuators(actuators))
        .context("building the controller")?;
    match &cfg.task {
        WalkTask::Goal(g) => ctl.set_goal(*g),
        WalkTask::Velocity(c) => ctl.set_velocity_command(*c),
    }
    Ok((world, ctl, q))
}

/// Runs one walking trial from the standing start.
pub fn run_walk_trial(cfg: &WalkTrialConfig) -> anyhow::Result<WalkTrialReport> {
    run_observed_walk_trial(cfg, None)
}

/// [`run_walk_trial`] with an observer (the goal as its scene, then the trial's frames and MPC
/// solves); the report is the same with or without it.
pub fn run_observed_walk_trial(
    cfg: &WalkTrialConfig,
    observer: Option<&mut dyn TrialObserver>,
) -> anyhow::Result<WalkTrialReport> {
    let model = robot::kuavo_4pro().context("loading the Kuavo model")?;
    let (mut world, mut ctl, q) = walk_rig(cfg, &model)?;
    let v = DVector::zeros(model.nv);
    let start_base = planar(&q);
    let dt = cfg.sim.dt_s;
    let mut est = StateEstimate {
        t_s: 0.0,
        q: q.clone(),
        v,
    };
    let wall = Instant::now();
    let mut fell = false;
    let mut reached_at: Option<f64> = None;
    let mut contacts = ContactForces::default();
    let mut trace = Vec::new();
    let max_ticks = (cfg.max_time_s / dt).ceil() as usize;
    let mut tap = Tap::new(observer, dt);
    tap.scene(|| Scene::open_ground(&model, &cfg.task));
    let mut speeds = SpeedMeasures::default();
    let mut estimate_errors = EstimateErrors::default();
    let mut source = StateSource::new(cfg.sensors.as_ref(), &est, dt, cfg.seed)?;
    for tick in 0..max_ticks {
        let cmds = source.delay_commands(ctl.step(&est).context("controller tick")?);
        if !cfg.pushes.is_empty() {
            let force = push_force_n(&cfg.pushes, world.state().t_s, &world.state().q);
            world.set_base_force(force).context("pushing the base")?;
        }
        let st = world.step(&cmds).context("physics step")?;
        tap.after_step(tick + 1, st, &ctl, 0);
        source.observe(st, &mut est).context("state estimate")?;
        if cfg.sensors.is_some() {
            estimate_errors.add(st, &est);
        }
        contacts.record(st);
        let pose = st.world_from_base();
        if FallDetector::DEFAULT.has_fallen(&pose) {
            fell = true;
            break;
        }
        speeds.add(cfg, est.t_s, st, &pose);
        if cfg.trace_every > 0 && tick % cfg.trace_every == 0 {
            trace.push(trace_sample(&est, st, &ctl));
        }
        if let WalkTask::Goal(_) = cfg.task {
            if ctl.goal_reached(est.t_s) {
                let t0 = *reached_at.get_or_insert(est.t_s);
                if est.t_s - t0 >= cfg.settle_s {
                    break;
                }
            } else {
                reached_at = None;
            }
        }
    }
    let wall_s = wall.elapsed().as_secs_f64();
    // Scored on the true state.
    let final_base = planar(&world.state().q);
    let (error_m, error_yaw_rad) = match &cfg.task {
        WalkTask::Goal(g) => (
            ((final_base[0] - g.x_m).powi(2) + (final_base[1] - g.y_m).powi(2)).sqrt(),
            controller::types::wrap_angle_rad(final_base[2] - g.yaw_rad),
        ),
        WalkTask::Velocity(_) => (0.0, 0.0),
    };
    let stats = ctl.stats();
    Ok(WalkTrialReport {
        final_base,
        start_base,
        error_m,
        error_yaw_rad,
        reached: reached_at.is_some() && !fell,
        time_s: reached_at.unwrap_or(est.t_s),
        fell,
        mean_speed_error_mps: speeds.mean_speed_error_mps(),
        mean_velocity_heading: speeds.velocity.mean(),
        mpc_solves: stats.mpc.solves,
        mpc_failures: stats.mpc.failures,
        mpc_median_s: stats.mpc.solve_time_quantile_s(0.5),
        mpc_p99_s: stats.mpc.solve_time_quantile_s(0.99),
        max_friction_ratio: contacts.max_friction_ratio,
        max_impact_friction_ratio: contacts.max_impact_friction_ratio,
        mpc_mu: ctl.mpc_settings().mu,
        saturation: SaturationReport::new(&model, ctl.actuators(), &stats.saturation, dt),
        estimate_error: estimate_errors.report(),
        steps: stats.steps,
        real_time_factor: est.t_s / wall_s.max(1e-9),
        wall_s,
        trace,
    })
}
