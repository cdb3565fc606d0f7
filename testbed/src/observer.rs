//! What a trial shows an observer (the 3D recording of the `rerun` feature, [`crate::recording`]):
//! the scene once, then frames at [`FRAME_PERIOD_S`] of simulated time, every MPC solve, and the
//! scanner error during each hold. The trial loops call an observer through a [`Tap`]; an
//! observer only reads the trial's state (its own copies, no random draws, no calls that change
//! the simulator or the controller), so a trial gives the same report with or without one.

use controller::mpc::MpcSolution;
use controller::{Pose2, VelocityCommand, WalkingController};
use planner::Plan;
use robot::math::{Isometry3, Vector3};
use robot::{Model, PlacedShape};
use scenario::Scenario;
use sim::SimState;

/// Simulated time between two frames, s (50 Hz).
pub const FRAME_PERIOD_S: f64 = 0.02;

/// A target as the scene shows it.
#[derive(Clone, Debug)]
pub struct SceneTarget {
    /// Target id.
    pub id: String,
    /// The point on the seam, world, m.
    pub position_m: Vector3<f64>,
    /// Outward surface normal, world (unit).
    pub normal: Vector3<f64>,
    /// Where the scanner frame must be to scan it, world.
    pub world_from_scanner: Isometry3<f64>,
}

/// A stance of the plan as the scene shows it.
#[derive(Clone, Debug)]
pub struct SceneStance {
    /// Centre of the tolerance circle, world, m.
    pub centre_m: [f64; 2],
    /// Heading, rad.
    pub yaw_rad: f64,
    /// Radius of the tolerance circle, m.
    pub tolerance_radius_m: f64,
    /// Targets scanned from it.
    pub target_ids: Vec<String>,
}

/// What does not change during a trial.
pub struct Scene<'a> {
    /// The robot (bodies, their collision shapes, joint names and limits).
    pub model: &'a Model,
    /// The vehicle's shapes in the world (empty for a walk on open ground).
    pub vehicle: Vec<PlacedShape>,
    /// The targets.
    pub targets: Vec<SceneTarget>,
    /// The plan's stances.
    pub stances: Vec<SceneStance>,
    /// The planned route as a polyline, world, m (empty when there is none).
    pub route_m: Vec<[f64; 2]>,
    /// Where the walk should end (the end pose or the walk's goal), if anywhere.
    pub goal: Option<Pose2>,
}

/// One frame: the simulator's true state after a physics step and the controller's command.
pub struct Frame<'a> {
    /// Simulated time, s.
    pub t_s: f64,
    /// The simulator's state (configuration, velocities, torques, foot and vehicle contacts).
    pub state: &'a SimState,
    /// The controller's velocity command (heading frame).
    pub command: VelocityCommand,
    /// Current stance, 1-based (`n_stances + 1` on the way to the end; 0 in a walk trial).
    pub stance: usize,
}

/// Receives what a trial shows; every method defaults to doing nothing.
pub trait TrialObserver {
    /// Once, before the first physics step.
    fn scene(&mut self, _scene: &Scene<'_>) {}
    /// Every [`FRAME_PERIOD_S`] of simulated time.
    fn frame(&mut self, _frame: &Frame<'_>) {}
    /// After each MPC solve: the solve started from the state at `t_s`, and its predicted state
    /// `k` (0-based in `solution.states`) is for `t_s + (k + 1) * dt_s`.
    fn mpc_solve(&mut self, _t_s: f64, _dt_s: f64, _solution: &MpcSolution) {}
    /// The scanner's position and orientation error while the arm holds the scan pose of
    /// `target_id`, at the frame rate.
    fn scan_error(&mut self, _t_s: f64, _target_id: &str, _position_m: f64, _orientation_rad: f64) {
    }
}

/// Where a trial loop meets its observer, if it has one: decimates to the frame rate and tells
/// new MPC solves apart.
pub(crate) struct Tap<'a> {
    observer: Option<&'a mut dyn TrialObserver>,
    ticks_per_frame: usize,
    last_solve_t_s: Option<f64>,
}

impl<'a> Tap<'a> {
    /// A tap for a loop with physics steps of `dt_s`.
    pub fn new(observer: Option<&'a mut dyn TrialObserver>, dt_s: f64) -> Self {
        Self {
            observer,
            ticks_per_frame: ((FRAME_PERIOD_S / dt_s).round() as usize).max(1),
            last_solve_t_s: None,
        }
    }

    /// Shows the scene; `scene` is only built when there is an observer.
    pub fn scene<'m>(&mut self, scene: impl FnOnce() -> Scene<'m>) {
        if let Some(o) = self.observer.as_deref_mut() {
            o.scene(&scene());
        }
    }

    /// After physics step number `tick` (1-based): the frame when one is due and the MPC's
    /// solution when it is new.
    pub fn after_step(
        &mut self,
        tick: usize,
        state: &SimState,
        ctl: &WalkingController,
        stance: usize,
    ) {
        let Some(o) = self.observer.as_deref_mut() else {
            return;
        };
        let solve_t_s = ctl.last_solve_t_s();
        if solve_t_s != self.last_solve_t_s {
            self.last_solve_t_s = solve_t_s;
            if let (Some(t_s), Some(sol)) = (solve_t_s, ctl.last_solution()) {
                o.mpc_solve(t_s, ctl.mpc_settings().dt_s, sol);
            }
        }
        if tick.is_multiple_of(self.ticks_per_frame) {
            o.frame(&Frame {
                t_s: state.t_s,
                state,
                command: ctl.command(),
                stance,
            });
        }
    }

    /// The scanner error at physics step `tick`, passed on at the frame rate.
    pub fn scan_error(&mut self, tick: usize, t_s: f64, target_id: &str, pos_m: f64, rot_rad: f64) {
        if let Some(o) = self.observer.as_deref_mut()
            && tick.is_multiple_of(self.ticks_per_frame)
        {
            o.scan_error(t_s, target_id, pos_m, rot_rad);
        }
    }
}

impl<'a> Scene<'a> {
    /// The scene of a walk on open ground: the robot, and the goal if the task has one.
    pub(crate) fn open_ground(model: &'a Model, task: &crate::trial::WalkTask) -> Self {
        Self {
            model,
            vehicle: Vec::new(),
            targets: Vec::new(),
            stances: Vec::new(),
            route_m: Vec::new(),
            goal: match task {
                crate::trial::WalkTask::Goal(g) => Some(*g),
                crate::trial::WalkTask::Velocity(_) => None,
            },
        }
    }
}

/// The scene of an inspection trial: the scenario's vehicle and targets, the plan's stances and
/// route.
pub(crate) fn inspection_scene<'a>(sc: &Scenario, plan: &Plan, model: &'a Model) -> Scene<'a> {
    Scene {
        model,
        vehicle: sc.vehicle_body(),
        targets: sc
            .targets
            .iter()
            .map(|t| SceneTarget {
                id: t.id.clone(),
                position_m: t.position,
                normal: t.normal,
                world_from_scanner: t.scanner_pose(),
            })
            .collect(),
        stances: plan
            .stances
            .stances
            .iter()
            .map(|s| SceneStance {
                centre_m: s.centre_m,
                yaw_rad: s.yaw_rad,
                tolerance_radius_m: s.tolerance_radius_m,
                target_ids: s.target_ids.clone(),
            })
            .collect(),
        route_m: plan.path_m.clone(),
        goal: Some(plan.stances.end),
    }
}
