//! The full inspection trial (paper section V.C.3): plan the stances and the route of a scenario,
//! then walk the Kuavo 4Pro along the route in the Rapier simulator, scan every target with the
//! arm, and walk to the end pose.
//!
//! The runner orchestrates; the parts that decide live in their crates. The stages:
//! 1. **Plan** with [`planner::plan_with_model`] (the chosen [`Method`]): the stances and the
//!    [`planner::Route`] that walks them, with its predicted times.
//! 2. **Walk** each leg of the route: the controller's route follower tracks the leg's trajectory
//!    and single steps put the base on the stance ([`WalkingController::follow_route`]). A leg
//!    that takes longer than `leg_timeout_factor` times its prediction plus `leg_timeout_extra_s`
//!    is reported, and the robot scans from where it stopped.
//! 3. **Scan** each of the stance's targets ([`scan`]), the arm's 7 joint commands replacing the
//!    controller's; controller and arm commander use the model with the scanner's mass
//!    ([`with_payload`]), which the simulator also carries.
//! 4. **Walk** the last leg to the end pose. The trial stops on a fall or at the time limit.
//!
//! [`runner`] holds the loop at the physics rate: each tick the simulator's state becomes the
//! controller's [`StateEstimate`], and the true state scores the tick (contacts, falls, the base's
//! distance from the route). [`report`] holds what the trial reports.

mod contacts;
pub mod report;
mod runner;
mod scan;
mod settings;

pub use report::*;
pub use settings::InspectionSettings;

use crate::observer::{Tap, TrialObserver, inspection_scene};
use crate::sensing::StateSource;
use controller::arm::{ArmReach, ArmReachSettings, ScanTarget, with_payload};
use controller::{ArmCommander, StateEstimate, VelocityCommand, WalkingController};
use planner::collision::ParryVehicle;
use planner::ik_sampling::ArmModel;
use planner::{Method, Plan, RouteLeg};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robot::math::{DVector, Isometry3, Translation3, UnitQuaternion, Vector3};
use runner::{PlannerClearance, Runner, Stop, dist2, planar};
use scenario::Scenario;
use scenario::planning::planning_problem;
use serde::Serialize;
use sim::{SimSettings, SimWorld};
use std::time::Instant;

#[allow(unused_imports)]
use controller::arm_motion;
pub use controller::arm_motion::VIA_POSES_RAD;

/// Errors of an inspection trial (bad input or a failing component; a fall is a result, not an
/// error).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum InspectionError {
    /// A setting is out of range.
    #[error("invalid trial setting `{field}`: {problem}")]
    Settings {
        /// Offending field.
        field: &'static str,
        /// What is wrong with it.
        problem: String,
    },
    /// The sensor models or the state estimator cannot run.
    #[error("{0}")]
    Sensing(#[from] crate::sensing::SensingError),
    /// The robot model could not be loaded or evaluated.
    #[error("robot model: {0}")]
    Robot(#[from] robot::Error),
    /// The planner failed.
    #[error("planning: {0}")]
    Planner(#[from] planner::Error),
    /// The simulator failed.
    #[error("simulator: {0}")]
    Sim(#[from] sim::Error),
    /// The walking controller or arm reaching failed (an arm with no collision-free motion to
    /// a target is a result of the trial, not an error).
    #[error("controller: {0}")]
    Controller(#[from] controller::Error),
}

/// Result alias of this module.
pub type InspectionResult<T> = std::result::Result<T, InspectionError>;

/// What an inspection trial should do.
#[derive(Clone, Debug)]
pub struct InspectionTrialConfig {
    /// The scenario (vehicle, targets, start and end, planner and controller settings).
    pub scenario: Scenario,
    /// How the stances are selected and ordered.
    pub method: Method,
    /// Seed of the start-pose jitter and of the arm IK's random restarts.
    pub seed: u64,
    /// Stop after this much simulated time, s. Default 600.
    pub max_time_s: f64,
    /// Runner settings.
    pub settings: InspectionSettings,
}

impl InspectionTrialConfig {
    /// Defaults for a scenario and method: seed 0, 600 s limit, the default runner settings
    /// with the scenario's sensors (its `[sensors]` table) between the simulator and the
    /// controller.
    pub fn new(scenario: Scenario, method: Method) -> Self {
        let settings = InspectionSettings {
            sensors: Some(scenario.sensors.clone()),
            ..InspectionSettings::default()
        };
        Self {
            scenario,
            method,
            seed: 0,
            max_time_s: 600.0,
            settings,
        }
    }
}

/// Phase of the trial, as seen by the progress callback.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TrialPhase {
    /// The planner runs.
    Planning,
    /// Walking to a stance (or to the end pose).
    Walking,
    /// Standing at a stance before or between scans.
    Standing,
    /// The arm reaches, holds or returns.
    Reaching,
    /// The trial is over.
    Done,
}

impl TrialPhase {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            TrialPhase::Planning => "planning",
            TrialPhase::Walking => "walking",
            TrialPhase::Standing => "standing",
            TrialPhase::Reaching => "reaching",
            TrialPhase::Done => "done",
        }
    }
}

/// A progress report: sent on every phase change and every simulated second.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrialProgress {
    /// Current stance, 1-based (`n_stances + 1` while walking to the end pose, 0 while planning).
    pub stance: usize,
    /// Number of stances of the plan (0 while planning).
    pub n_stances: usize,
    /// Phase.
    pub phase: TrialPhase,
    /// Simulated time, s.
    pub t_s: f64,
}

/// The timeout of a leg predicted to take `predicted_s`, s.
fn leg_timeout_s(settings: &InspectionSettings, predicted_s: f64) -> f64 {
    settings.leg_timeout_factor * predicted_s + settings.leg_timeout_extra_s
}

/// Builds the rig: the simulator with the vehicle and the payload, the robot at its (jittered)
/// start, the walking controller, the arm and its commander.
fn rig<'a>(
    cfg: &'a InspectionTrialConfig,
    progress: &'a dyn Fn(TrialProgress),
    model: &robot::Model,
    problem: &planner::PlanningProblem,
    n_stances: usize,
    tap: Tap<'a>,
) -> InspectionResult<Runner<'a>> {
    let sc = &cfg.scenario;
    let s = &cfg.settings;
    let hand = sc.robot.hand_frame();
    let hand_from_tool = sc.robot.hand_from_tool();
    let payload_offset = hand_from_tool.translation.vector;
    let mass = sc.robot.scanner_mass_kg;
    let loaded = with_payload(model, hand, mass, payload_offset)?;
    // The simulator reports the scanner's hand, so the errors are measured on the arm that scans.
    let sim_settings = SimSettings {
        end_effector_frame: hand.to_string(),
        actuators: sc.robot.actuators,
        ..s.sim.clone()
    };
    let mut world = SimWorld::new(model, &sim_settings)?;
    world.add_vehicle(&sc.vehicle_body())?;
    if mass > 0.0 {
        world.attach_payload(hand, mass, payload_offset)?;
    }
    let ctl_settings = sc.controller.clone();
    let mut q = sim::standing_configuration(model, ctl_settings.base_height_m)?;
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let dx = rng.gen_range(-1.0..=1.0) * s.start_jitter_m;
    let dy = rng.gen_range(-1.0..=1.0) * s.start_jitter_m;
    let dyaw = rng.gen_range(-1.0..=1.0) * s.start_jitter_rad;
    let start = sc.robot.start;
    let base = Isometry3::from_parts(
        Translation3::new(start.x_m + dx, start.y_m + dy, q[2]),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), start.yaw_rad + dyaw),
    );
    robot::configuration::set_base_pose(q.as_mut_slice(), &base);
    let v = DVector::zeros(model.nv);
    world.set_configuration(q.as_slice(), v.as_slice())?;
    let actuators = robot::actuators::Actuators::new(model, sc.robot.actuators)?;
    let ctl = WalkingController::new(&loaded, ctl_settings.clone())?.with_actuators(actuators)?;
    let arm_settings = ArmReachSettings::from_controller(&ctl_settings);
    let arm = ArmReach::new(model, hand, hand_from_tool, arm_settings.clone())?;
    let commander = ArmCommander::new(loaded.clone(), arm.joints(), &arm_settings)?;
    let clearance = PlannerClearance {
        arm: ArmModel::new(model, problem)?,
        env: ParryVehicle::new(&problem.vehicle)?,
    };
    let q_carry = arm.arm_angles(q.as_slice())?;
    let est = StateEstimate { t_s: 0.0, q, v };
    let source = StateSource::new(s.sensors.as_ref(), &est, s.sim.dt_s, cfg.seed)?;
    let hand_frame_id = model.frame_id(hand)?;
    Ok(Runner {
        cfg,
        progress,
        max_ticks: (cfg.max_time_s / s.sim.dt_s).ceil() as usize,
        world,
        ctl,
        commander,
        arm,
        clearance,
        q_carry,
        rng,
        est,
        source,
        estimate_errors: Default::default(),
        fk: robot::Data::new(model),
        hand_frame_id,
        tick: 0,
        stance: 1,
        n_stances,
        phase: TrialPhase::Walking,
        last_progress_t_s: 0.0,
        trace: Vec::new(),
        contacts: ContactReport::default(),
        fall: None,
        reaching: false,
        arm_side: sc.robot.scanner_arm,
        contact_ticks_by_stance: Vec::new(),
        leg_path: Vec::new(),
        leg_deviation_m: 0.0,
        tap,
    })
}

/// What the stances have produced so far, and why the trial stopped if it did.
#[derive(Default)]
struct Visits {
    stances: Vec<StanceReport>,
    targets: Vec<TargetReport>,
    stop: Option<Stop>,
}

/// A target that was never scanned, with why.
fn unscanned(id: &str, stance: usize, t_s: f64, reason: &str) -> TargetReport {
    TargetReport {
        id: id.to_string(),
        stance,
        scanned: false,
        reason: Some(reason.to_string()),
        hold_samples: 0,
        position_error_mean_m: 0.0,
        position_error_max_m: 0.0,
        orientation_error_max_rad: 0.0,
        start_t_s: t_s,
        via_pose: false,
        planned_path: false,
        path_waypoints: 0,
        position_error_by_tenth_m: [0.0; 10],
        chained: false,
        scan_wait_s: 0.0,
    }
}

/// Walks leg `k` of the route to stance `k` of the plan and scans its targets; a fall or the
/// time limit is left in `visits.stop`.
fn visit_stance(
    r: &mut Runner<'_>,
    plan: &Plan,
    k: usize,
    visits: &mut Visits,
) -> InspectionResult<()> {
    let s = &r.cfg.settings;
    let st = &plan.stances.stances[k];
    let leg = &plan.route.legs[k];
    r.stance = k + 1;
    let t0 = r.est.t_s;
    let accept_m = st.tolerance_radius_m - s.accept_margin_m;
    let walked = r.walk_leg(leg, accept_m, leg_timeout_s(s, leg.predicted_s))?;
    let reached = match walked {
        Ok(x) => x,
        Err(e) => {
            visits.stop = Some(e);
            return Ok(());
        }
    };
    let walking_s = r.est.t_s - t0;
    let arrival_t_s = r.est.t_s;
    r.set_phase(TrialPhase::Standing);
    let settle = if reached {
        r.stand(s.settle_s, false)?
    } else {
        // Timed out: stop where it is (a zero velocity command) and scan from there.
        r.ctl.set_velocity_command(VelocityCommand::default());
        match r.stand(s.stop_wait_s, true)? {
            Ok(()) => r.stand(s.settle_s, false)?,
            Err(e) => Err(e),
        }
    };
    let b = planar(&r.world.state().q);
    let base_error_m = dist2([b[0], b[1]], st.centre_m);
    let mut srep = StanceReport {
        index: k,
        reached,
        timed_out: !reached,
        base_error_m,
        base_error_rad: controller::types::wrap_angle_rad(b[2] - st.yaw_rad),
        inside_tolerance: base_error_m <= st.tolerance_radius_m,
        walking_s,
        predicted_walking_s: leg.predicted_s,
        leg_motion_s: leg.motion_s,
        leg_kind: leg.kind,
        route_deviation_max_m: r.leg_deviation_m,
        standing_s: 0.0,
        predicted_standing_s: plan.route.stances.get(k).map_or(0.0, |p| p.predicted_s),
        work: plan
            .route
            .stances
            .get(k)
            .map(|p| p.work)
            .unwrap_or_default(),
        arrival_t_s,
        contact_ticks: 0,
    };
    if let Err(e) = settle {
        visits.stop = Some(e);
    } else {
        scan_stance(r, k, st, visits)?;
    }
    srep.standing_s = r.est.t_s - arrival_t_s;
    visits.stances.push(srep);
    Ok(())
}

/// Scans the targets of stance `k` in order, chaining them when allowed.
fn scan_stance(
    r: &mut Runner<'_>,
    k: usize,
    st: &planner::Stance,
    visits: &mut Visits,
) -> InspectionResult<()> {
    let sc = &r.cfg.scenario;
    let s = &r.cfg.settings;
    let mut scan_targets = Vec::with_capacity(st.target_ids.len());
    for id in &st.target_ids {
        let Some(t) = sc.targets.iter().find(|t| &t.id == id) else {
            return Err(InspectionError::Settings {
                field: "plan",
                problem: format!("the plan names target `{id}`, which the scenario lacks"),
            });
        };
        scan_targets.push(ScanTarget {
            id: t.id.clone(),
            world_from_tool: t.scanner_pose(),
            roll_free: t.roll_free,
            dwell_s: t.dwell_s,
        });
    }
    let mut chained = None;
    for (j, target) in scan_targets.iter().enumerate() {
        let next = if s.chain_scans {
            scan_targets.get(j + 1)
        } else {
            None
        };
        let seed = st.arm_q_rad.get(j).map(Vec::as_slice);
        match r.scan(target, k, seed, chained.take(), next)? {
            Ok((rep, next_motion)) => {
                let moved = rep.hold_samples > 0 || rep.scanned;
                visits.targets.push(rep);
                chained = next_motion;
                // Let the body settle after the arm's return (a chained scan goes on at once:
                // the arm is still out).
                if chained.is_none()
                    && moved
                    && let Err(e) = r.stand(s.post_scan_settle_s, false)?
                {
                    visits.stop = Some(e);
                    return Ok(());
                }
            }
            Err((e, rep)) => {
                visits.targets.push(rep);
                visits.stop = Some(e);
                return Ok(());
            }
        }
    }
    Ok(())
}

/// Walks the route's last leg to the end pose.
fn walk_to_end(
    r: &mut Runner<'_>,
    plan: &Plan,
    visits: &mut Visits,
) -> InspectionResult<EndReport> {
    let n = plan.stances.stances.len();
    r.stance = n + 1;
    let leg: &RouteLeg = &plan.route.legs[n];
    let e = plan.stances.end;
    let t0 = r.est.t_s;
    // The end pose has no tolerance circle: single steps onto it.
    let timeout_s = leg_timeout_s(&r.cfg.settings, leg.predicted_s);
    let reached = match r.walk_leg(leg, 0.0, timeout_s)? {
        Ok(reached) => reached,
        Err(x) => {
            visits.stop = Some(x);
            false
        }
    };
    let b = planar(&r.world.state().q);
    Ok(EndReport {
        reached,
        base_error_m: dist2([b[0], b[1]], [e.x_m, e.y_m]),
        base_error_rad: controller::types::wrap_angle_rad(b[2] - e.yaw_rad),
        walking_s: r.est.t_s - t0,
        predicted_walking_s: leg.predicted_s,
        leg_motion_s: leg.motion_s,
        route_deviation_max_m: r.leg_deviation_m,
    })
}

/// The plan as the report gives it.
fn plan_summary(plan: &Plan, start: [f64; 3], planning_s: f64) -> PlanSummary {
    PlanSummary {
        method: plan.method,
        stances: plan
            .stances
            .stances
            .iter()
            .map(|s| PlannedStance {
                centre_m: s.centre_m,
                yaw_rad: s.yaw_rad,
                tolerance_radius_m: s.tolerance_radius_m,
                target_ids: s.target_ids.clone(),
            })
            .collect(),
        start,
        end: [
            plan.stances.end.x_m,
            plan.stances.end.y_m,
            plan.stances.end.yaw_rad,
        ],
        path_m: plan.path_m.clone(),
        path_length_m: plan.path_length_m,
        objective_s: plan.objective,
        predicted_task_time_s: plan.route.predicted_task_time_s,
        planning_s,
        footprint_m: plan.footprint_m.clone(),
        targets: plan
            .targets
            .iter()
            .map(|t| (t.id.clone(), [t.position_m[0], t.position_m[1]]))
            .collect(),
    }
}

/// A trial's plan, made before the robot moves: the robot model, the planning problem, the plan
/// (with its stage times in `plan.stats`) and the planning wall time, s.
pub struct TrialPlan {
    /// The robot model read from the scenario's URDF.
    pub model: robot::Model,
    /// The scenario's planning problem.
    pub problem: planner::PlanningProblem,
    /// The plan the trial walks.
    pub plan: Plan,
    /// Wall time of the planner, s.
    pub planning_s: f64,
}

fn check_config(cfg: &InspectionTrialConfig) -> InspectionResult<()> {
    cfg.settings.validate()?;
    if !(cfg.max_time_s.is_finite() && cfg.max_time_s > 0.0) {
        return Err(InspectionError::Settings {
            field: "max_time_s",
            problem: format!("must be a positive number, got {:e}", cfg.max_time_s),
        });
    }
    Ok(())
}

/// Stage 1 of a trial: checks the settings, loads the robot and plans the scenario with
/// `cfg.method`.
pub fn plan_trial(cfg: &InspectionTrialConfig) -> InspectionResult<TrialPlan> {
    check_config(cfg)?;
    let sc = &cfg.scenario;
    let model = robot::Model::from_urdf_file(&sc.robot.urdf_path)?;
    let problem = planning_problem(sc);
    let t_plan = Instant::now();
    let plan: Plan = planner::plan_with_model(&problem, &model, cfg.method, &|_| {})?;
    Ok(TrialPlan {
        model,
        problem,
        plan,
        planning_s: t_plan.elapsed().as_secs_f64(),
    })
}

/// Runs one inspection trial: plan, walk, scan, walk to the end. `progress` receives the stance,
/// phase and simulated time on every phase change and every simulated second (the library never
/// prints). A fall or the time limit ends the trial early; the report says so.
pub fn run_inspection_trial(
    cfg: &InspectionTrialConfig,
    progress: &dyn Fn(TrialProgress),
) -> InspectionResult<InspectionReport> {
    run_observed_inspection_trial(cfg, progress, None)
}

/// [`run_inspection_trial`] with an observer, which sees the scene once the plan is made, then
/// the trial's frames, MPC solves and scanner errors; the report is the same with or without it.
pub fn run_observed_inspection_trial(
    cfg: &InspectionTrialConfig,
    progress: &dyn Fn(TrialProgress),
    observer: Option<&mut dyn TrialObserver>,
) -> InspectionResult<InspectionReport> {
    let wall = Instant::now();
    check_config(cfg)?;
    progress(TrialProgress {
        stance: 0,
        n_stances: 0,
        phase: TrialPhase::Planning,
        t_s: 0.0,
    });
    let planned = plan_trial(cfg)?;
    execute_observed_trial(cfg, &planned, progress, wall, observer)
}

/// Stage 2 of a trial: walks and scans `planned` (made by [`plan_trial`] from the same `cfg`).
/// `wall` is when the trial started (the report's `wall_s` counts from it).
pub fn execute_trial(
    cfg: &InspectionTrialConfig,
    planned: &TrialPlan,
    progress: &dyn Fn(TrialProgress),
    wall: Instant,
) -> InspectionResult<InspectionReport> {
    execute_observed_trial(cfg, planned, progress, wall, None)
}

/// [`execute_trial`] with an observer (see [`run_observed_inspection_trial`]).
pub fn execute_observed_trial(
    cfg: &InspectionTrialConfig,
    planned: &TrialPlan,
    progress: &dyn Fn(TrialProgress),
    wall: Instant,
    observer: Option<&mut dyn TrialObserver>,
) -> InspectionResult<InspectionReport> {
    check_config(cfg)?;
    let sc = &cfg.scenario;
    let (model, problem, plan) = (&planned.model, &planned.problem, &planned.plan);
    let planning_s = planned.planning_s;
    let n_stances = plan.stances.stances.len();
    let observer = observer.map(|o| o as &mut dyn TrialObserver);
    let tap = Tap::new(observer, cfg.settings.sim.dt_s);
    let mut r = rig(cfg, progress, model, problem, n_stances, tap)?;
    r.tap.scene(|| inspection_scene(sc, plan, model));
    let loop_wall = Instant::now();

    let mut visits = Visits::default();
    for k in 0..n_stances {
        visit_stance(&mut r, plan, k, &mut visits)?;
        if visits.stop.is_some() {
            break;
        }
    }
    let end = if visits.stop.is_none() {
        Some(walk_to_end(&mut r, plan, &mut visits)?)
    } else {
        None
    };
    r.set_phase(TrialPhase::Done);
    let loop_wall_s = loop_wall.elapsed().as_secs_f64();
    // Targets the trial never got to.
    for (k, st) in plan.stances.stances.iter().enumerate() {
        for id in &st.target_ids {
            if !visits.targets.iter().any(|t| &t.id == id) {
                let why = "the trial ended before this stance";
                visits.targets.push(unscanned(id, k, r.est.t_s, why));
            }
        }
    }
    for st in &mut visits.stances {
        st.contact_ticks = r
            .contact_ticks_by_stance
            .get(st.index + 1)
            .copied()
            .unwrap_or(0);
    }
    let targets_scanned = visits.targets.iter().filter(|t| t.scanned).count();
    let fell = r.fall.is_some();
    let stats = r.ctl.stats();
    let end_reached = end.as_ref().is_some_and(|e| e.reached);
    let completed = !fell
        && visits.stop.is_none()
        && end_reached
        && targets_scanned == visits.targets.len()
        && visits.stances.len() == n_stances;
    let route_deviation_max_m = visits
        .stances
        .iter()
        .map(|s| s.route_deviation_max_m)
        .chain(end.iter().map(|e| e.route_deviation_max_m))
        .fold(0.0, f64::max);
    let start = sc.robot.start;
    Ok(InspectionReport {
        vehicle: sc.vehicle.name.clone(),
        seed: cfg.seed,
        plan: plan_summary(plan, [start.x_m, start.y_m, start.yaw_rad], planning_s),
        completed,
        task_time_s: r.est.t_s,
        predicted_task_time_s: plan.route.predicted_task_time_s,
        route_deviation_max_m,
        stances: visits.stances,
        targets: visits.targets,
        targets_scanned,
        end,
        fell,
        fall: r.fall.clone(),
        timed_out: matches!(visits.stop, Some(Stop::TimeLimit)),
        body_contacts: r.contacts.clone(),
        mpc: MpcReport {
            solves: stats.mpc.solves,
            failures: stats.mpc.failures,
            median_s: stats.mpc.solve_time_quantile_s(0.5),
            p99_s: stats.mpc.solve_time_quantile_s(0.99),
        },
        saturation: crate::trial::SaturationReport::new(
            model,
            r.ctl.actuators(),
            &stats.saturation,
            cfg.settings.sim.dt_s,
        ),
        steps: stats.steps,
        estimate_error: r.estimate_errors.report(),
        sim_time_s: r.est.t_s,
        real_time_factor: r.est.t_s / loop_wall_s.max(1e-9),
        wall_s: wall.elapsed().as_secs_f64(),
        trace: std::mem::take(&mut r.trace),
    })
}
