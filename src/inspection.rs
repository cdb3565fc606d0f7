//! The full inspection trial (paper section V.C.3): plan the stances of a scenario, then walk the
//! Kuavo 4Pro to each of them in the Rapier simulator, scan every target with the arm, and walk
//! to the end pose.
//!
//! One deterministic loop at the physics rate, wired like [`crate::trial::run_walk_trial`]: each
//! tick the simulator's true state becomes the controller's [`StateEstimate`], the walking
//! controller returns 26 joint commands, and the physics steps with them. The stages:
//! 1. **Plan** with [`planner::plan_with_model`] (the chosen [`Method`]).
//! 2. **Walk** to each stance in order. From a stance the robot first backs away from the car
//!    (`approach_standoff_m` at its scan heading, out from the car), then walks the planner's
//!    way around the car ([`planner::travel::TravelMap::path`], followed by pure pursuit: the
//!    controller's goal is a carrot on the path) to an approach point `approach_standoff_m` out
//!    from the next stance, and covers the rest by single steps. A short shift at about the
//!    same heading goes straight to the approach point, backing out and stepping sideways in
//!    one diagonal move, when that line leads away from the car all the way. It turns on the
//!    spot when the heading to walk at is more than `turn_in_place_rad` off, so it only turns
//!    away from the car. A neighbouring stance (closer than the standoff, about the same heading) is reached by
//!    single steps alone. A stance not reached within its timeout is reported and the robot scans
//!    from where it stopped.
//! 3. **Reach** each of the stance's targets in order: once the robot stands at the goal (which
//!    stays set, so the controller's standing reference is the support of the feet), the arm
//!    motion is planned from the *measured* base pose ([`controller::arm_motion`]: the direct
//!    min-jerk move, a via pose or a planned joint-space path, clear of the car by the planner's
//!    collision model), the scan pose is held for `scan_settle_s`, then until the scanner is
//!    steady (`scan_start_error_m` for `scan_start_steady_s`, at most `scan_start_wait_max_s`),
//!    then for the dwell time, the scan (the error measurement) running over the dwell (the
//!    pose re-solved from the measured base every `retarget_every` ticks), and the arm returns
//!    to the carry pose, or, when the stance
//!    serves another target and the moves keep clear, goes on to its scan pose without the
//!    return to carry: straight, or through the next target's via pose (`chain_scans`,
//!    [`arm_motion::plan_chained_motion`]). The 7 right-arm joint commands of the controller are
//!    replaced by the [`ArmCommander`]'s. Controller and commander use the model with the
//!    scanner's mass ([`with_payload`]); the payload is also attached in the simulator.
//! 4. **Walk** to the end pose. The trial stops on a fall or at the time limit.

use crate::planning::planning_problem;
use crate::scenario::Scenario;
use controller::arm::{ArmClearance, ArmReach, ArmReachSettings, ScanTarget, with_payload};
use controller::arm_motion::{self, MotionKind, ScanMotion, ScanMotionSettings};
use controller::{
    ArmCommander, ArmPhase, PlanarPose, StateEstimate, VelocityCommand, WalkingController,
};
use planner::collision::ParryVehicle;
use planner::ik_sampling::ArmModel;
use planner::svg::PlanCanvas;
use planner::travel::TravelMap;
use planner::{Method, Plan};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robot::JointCommand;
use robot::math::{DVector, Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::Serialize;
use sim::{SimSettings, SimWorld};
use std::fmt::Write as _;
use std::time::Instant;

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

/// Settings of the trial runner (the scenario's `[controller]` section configures the walking
/// controller itself).
#[derive(Clone, Debug)]
pub struct InspectionSettings {
    /// Simulator settings. Default: [`SimSettings::default`] (1 ms steps).
    pub sim: SimSettings,
    /// Start-pose jitter: uniform in +-this in x and y around the scenario's start, m. Default
    /// 0.005.
    pub start_jitter_m: f64,
    /// Start heading jitter: uniform in +-this, rad. Default 0.01.
    pub start_jitter_rad: f64,
    /// Per-stance walking timeout: this much, s ... Default 20.
    pub stance_timeout_base_s: f64,
    /// ... plus this much per metre of the planned walk to the stance, s/m. Default 10.
    pub stance_timeout_per_m_s: f64,
    /// On the walk around the car, the controller's goal runs this far ahead of the robot's
    /// projection on the path, m. Default 0.4 (above the controller's single-step switch
    /// distance, so only the stance itself triggers the final approach).
    pub lookahead_m: f64,
    /// After the goal is reached, stand this long before the arm moves, s. Default 0.3.
    pub settle_s: f64,
    /// After a timeout, wait at most this long for the gait to stop, s. Default 3.
    pub stop_wait_s: f64,
    /// After each scan, stand this long before the next move, s. Default 1.0.
    pub post_scan_settle_s: f64,
    /// Moves through a via pose take this many times the direct move's duration. Default 1.5.
    pub via_move_scale: f64,
    /// During the hold, re-solve the scan pose from the measured base every this many ticks.
    /// Default 10.
    pub retarget_every: usize,
    /// The arm holds the scan pose this long before the scan (the dwell) starts, so the scanner
    /// error is measured over the full dwell once the arm has settled, s. Default 0.5 (with the
    /// walking controller balancing, the error after the move decays from about 8 mm to under
    /// 1 mm in 0.6 s).
    pub scan_settle_s: f64,
    /// After `scan_settle_s`, the dwell starts only once the scanner has stayed within this of
    /// its pose for `scan_start_steady_s`, m (0: at once). Default 0.001. The arm's move leaves
    /// the base swaying, and on random targets the error at the start of the dwell was up to
    /// 3 mm, decaying to 0.1-0.5 mm over the next second, even when it had passed under 1 mm
    /// for a moment; a scanner operator starts the scan once the sensor is steady. The error is
    /// the one the state estimate gives, which in this simulator is the true state.
    pub scan_start_error_m: f64,
    /// ... for this long, s (counted from the last part of the settle time, so a scanner that
    /// is already steady starts on time). Default 0.2.
    pub scan_start_steady_s: f64,
    /// ... waiting at most this long past the settle time, s; then the dwell starts regardless.
    /// Default 1.0.
    pub scan_start_wait_max_s: f64,
    /// Record a trace sample every this many ticks (0 = none). Default 100 (10 Hz at 1 ms).
    pub trace_every: usize,
    /// Follow the planner's walk around the car (true) or go straight to each stance. Default true.
    pub follow_travel_path: bool,
    /// Walk facing along the path while more than this much of it remains, m (0: always face
    /// the stance heading, walking sideways or backwards as needed). Default 1.2: on the sedan
    /// the long sideways walks at the 0.2 m/s lateral limit took twice as long and fell where
    /// forward walking did not.
    pub walk_forward_min_m: f64,
    /// Approach and departure, m: the walk to a stance ends at a point this far out from it,
    /// and single steps cover the rest; from a stance the robot first backs this far the same
    /// way, at its scan heading. "Out" is halfway between straight back from the stance heading
    /// (less any part towards the car) and straight out from the car's footprint: straight back
    /// for a stance facing the car, never towards the car for one facing along or away from it.
    /// A stance closer than this with about the same heading is reached by single steps alone
    /// (0: velocity mode all the way, single steps only inside the controller's switch
    /// distance). Default 0.4: walking in at speed while still turning to face the car carried
    /// the robot up to 0.2 m past stances beside the bumpers and the doors, and the hand or a
    /// knee touched the car.
    pub approach_standoff_m: f64,
    /// Turn on the spot before walking on when the heading to walk at is more than this far off
    /// the robot's, rad (0: never). Default 1.0.
    pub turn_in_place_rad: f64,
    /// Walking to a stance, a turn to its heading of more than this is made on the spot at the
    /// approach point (`approach_standoff_m` out from the stance) instead of on the last
    /// `walk_forward_min_m` of the walk, rad (0: never). Default 2.0: on `sedan_seams14` the naive
    /// plan's robot turned 2.6 rad on the spot beside the car's rear door on its way to the
    /// trunk seam and touched the body with its elbow (82 ticks; none with 2.0). Deferring every
    /// turn above `turn_in_place_rad` (1.0) made the `sedan_dts14` trials about 20 s longer
    /// (stop, turn, settle at each approach point); with 2.0 they are 2.4 s shorter.
    pub approach_turn_rad: f64,
    /// At a stance that serves several targets, move the arm from one scan pose to the next
    /// without going back to carry in between, straight or through the next target's via pose,
    /// when those moves keep clear of the car ([`arm_motion::plan_chained_motion`]). Default true.
    pub chain_scans: bool,
    /// Extra clearance of that walk beyond the planner's inflated footprint, m. Default 0.25:
    /// the walking controller's lateral tracking error is about 0.1 m on sideways walks and up
    /// to 0.15 m just after a corner of the path, and the carried scanner hand swings out to
    /// 0.4 m beside the base; with 0.15 the hand brushed the bumpers on 2 of 3 random 14-target
    /// sets (5 and 119 contact ticks), none with 0.25; the sedan trials are 0.1-0.5 s longer.
    pub travel_extra_margin_m: f64,
    /// Fall: base height below this, m. Default 0.55.
    pub fall_height_m: f64,
    /// Fall: |roll| or |pitch| above this, rad. Default 0.6.
    pub fall_tilt_rad: f64,
}

impl Default for InspectionSettings {
    fn default() -> Self {
        Self {
            sim: SimSettings::default(),
            start_jitter_m: 0.005,
            start_jitter_rad: 0.01,
            stance_timeout_base_s: 20.0,
            stance_timeout_per_m_s: 10.0,
            lookahead_m: 0.4,
            settle_s: 0.3,
            stop_wait_s: 3.0,
            post_scan_settle_s: 1.0,
            via_move_scale: 1.5,
            retarget_every: 10,
            scan_settle_s: 0.5,
            scan_start_error_m: 0.001,
            scan_start_steady_s: 0.2,
            scan_start_wait_max_s: 1.0,
            trace_every: 100,
            follow_travel_path: true,
            travel_extra_margin_m: 0.25,
            walk_forward_min_m: 1.2,
            approach_standoff_m: 0.4,
            turn_in_place_rad: 1.0,
            approach_turn_rad: 2.0,
            chain_scans: true,
            fall_height_m: 0.55,
            fall_tilt_rad: 0.6,
        }
    }
}

impl InspectionSettings {
    /// Checks every value's range.
    pub fn validate(&self) -> InspectionResult<()> {
        let non_negative = [
            ("start_jitter_m", self.start_jitter_m),
            ("start_jitter_rad", self.start_jitter_rad),
            ("stance_timeout_base_s", self.stance_timeout_base_s),
            ("stance_timeout_per_m_s", self.stance_timeout_per_m_s),
            ("lookahead_m", self.lookahead_m),
            ("walk_forward_min_m", self.walk_forward_min_m),
            ("approach_standoff_m", self.approach_standoff_m),
            ("turn_in_place_rad", self.turn_in_place_rad),
            ("approach_turn_rad", self.approach_turn_rad),
            ("settle_s", self.settle_s),
            ("stop_wait_s", self.stop_wait_s),
            ("scan_settle_s", self.scan_settle_s),
            ("scan_start_error_m", self.scan_start_error_m),
            ("scan_start_steady_s", self.scan_start_steady_s),
            ("scan_start_wait_max_s", self.scan_start_wait_max_s),
            ("fall_height_m", self.fall_height_m),
            ("fall_tilt_rad", self.fall_tilt_rad),
            ("travel_extra_margin_m", self.travel_extra_margin_m),
            ("post_scan_settle_s", self.post_scan_settle_s),
        ];
        for (field, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(InspectionError::Settings {
                    field,
                    problem: format!("must be a finite number >= 0, got {v}"),
                });
            }
        }
        if !(self.via_move_scale.is_finite() && self.via_move_scale >= 1.0) {
            return Err(InspectionError::Settings {
                field: "via_move_scale",
                problem: format!("must be >= 1, got {}", self.via_move_scale),
            });
        }
        if self.retarget_every == 0 {
            return Err(InspectionError::Settings {
                field: "retarget_every",
                problem: "must be >= 1".into(),
            });
        }
        self.sim.validate()?;
        Ok(())
    }
}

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
    /// Defaults for a scenario and method: seed 0, 600 s limit.
    pub fn new(scenario: Scenario, method: Method) -> Self {
        Self {
            scenario,
            method,
            seed: 0,
            max_time_s: 600.0,
            settings: InspectionSettings::default(),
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

/// A planned stance as written to the report.
#[derive(Clone, Debug, Serialize)]
pub struct PlannedStance {
    /// Base position, m.
    pub centre_m: [f64; 2],
    /// Base heading, rad.
    pub yaw_rad: f64,
    /// Tolerance radius, m.
    pub tolerance_radius_m: f64,
    /// Target ids served, in scan order.
    pub target_ids: Vec<String>,
}

/// The plan the trial used.
#[derive(Clone, Debug, Serialize)]
pub struct PlanSummary {
    /// Method.
    pub method: Method,
    /// Stances in visiting order.
    pub stances: Vec<PlannedStance>,
    /// Start pose `[x (m), y (m), yaw (rad)]`.
    pub start: [f64; 3],
    /// End pose.
    pub end: [f64; 3],
    /// Planned walk around the car, m.
    pub path_m: Vec<[f64; 2]>,
    /// Planned walking distance, m.
    pub path_length_m: f64,
    /// The planner's objective (walk time plus stops), s.
    pub objective_s: f64,
    /// Planning time, s (wall).
    pub planning_s: f64,
    /// Vehicle ground footprint, m.
    pub footprint_m: Vec<[f64; 2]>,
    /// Target positions (x, y), m, with their ids.
    pub targets: Vec<(String, [f64; 2])>,
}

/// Outcome at one stance.
#[derive(Clone, Debug, Serialize)]
pub struct StanceReport {
    /// Index in the plan (0-based).
    pub index: usize,
    /// Whether the controller reported the goal reached (false: timeout or fall).
    pub reached: bool,
    /// Whether the walk timed out.
    pub timed_out: bool,
    /// Final base position error against the stance centre when the arm started, m.
    pub base_error_m: f64,
    /// Final base heading error, rad.
    pub base_error_rad: f64,
    /// Whether the base stood inside the tolerance circle.
    pub inside_tolerance: bool,
    /// Time spent walking to the stance, s.
    pub walking_s: f64,
    /// Whether it was reached by single steps alone from the previous stance (a neighbour:
    /// closer than `approach_standoff_m`, about the same heading), without backing out and
    /// walking round to an approach point.
    pub single_steps_only: bool,
    /// Time spent standing (settling and scanning) at it, s.
    pub standing_s: f64,
    /// Simulated time of arrival, s.
    pub arrival_t_s: f64,
    /// Ticks with a robot-vehicle contact while walking to and standing at this stance.
    pub contact_ticks: usize,
}

/// Outcome of one target.
#[derive(Clone, Debug, Serialize)]
pub struct TargetReport {
    /// Target id.
    pub id: String,
    /// Stance index it was scanned from.
    pub stance: usize,
    /// Whether the scan hold completed.
    pub scanned: bool,
    /// Why not, when not scanned.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// Samples measured during the hold.
    pub hold_samples: usize,
    /// Mean scanner position error during the hold, m.
    pub position_error_mean_m: f64,
    /// Largest scanner position error during the hold, m.
    pub position_error_max_m: f64,
    /// Largest scanner orientation error during the hold (optical axis when roll is free), rad.
    pub orientation_error_max_rad: f64,
    /// Simulated time the reach started, s.
    pub start_t_s: f64,
    /// Whether the arm went through a via pose (the direct path was blocked).
    pub via_pose: bool,
    /// Whether the arm followed a path of the joint-space path planner
    /// ([`controller::arm_path`]; the direct move and every via pose were blocked).
    pub planned_path: bool,
    /// Intermediate poses between carry and scan pose (via pose or planned waypoints).
    pub path_waypoints: usize,
    /// Largest position error in each tenth of the measured hold, m (where in the hold the
    /// error occurs).
    pub position_error_by_tenth_m: [f64; 10],
    /// Reached straight from the previous target's scan pose (a chained scan at a stance that
    /// serves several targets) instead of from the carry pose.
    pub chained: bool,
    /// Time the dwell waited, after the settle time, for the scanner to hold within
    /// `scan_start_error_m` of its pose, s.
    pub scan_wait_s: f64,
}

/// Walk to the end pose.
#[derive(Clone, Debug, Serialize)]
pub struct EndReport {
    /// Whether the end pose was reached.
    pub reached: bool,
    /// Final base position error, m.
    pub base_error_m: f64,
    /// Final heading error, rad.
    pub base_error_rad: f64,
    /// Time spent walking to it, s.
    pub walking_s: f64,
}

/// A fall.
#[derive(Clone, Debug, Serialize)]
pub struct FallReport {
    /// Simulated time, s.
    pub t_s: f64,
    /// Stance the robot was at or walking to (1-based, `n + 1` = end pose).
    pub stance: usize,
    /// Phase.
    pub phase: TrialPhase,
    /// Base pose `[x, y, yaw]` at the fall.
    pub base: [f64; 3],
}

/// Robot-vehicle contacts.
#[derive(Clone, Debug, Default, Serialize)]
pub struct ContactReport {
    /// Ticks with at least one robot-vehicle contact.
    pub ticks: usize,
    /// Simulated time of the first, s.
    pub first_t_s: Option<f64>,
    /// Robot body of the first contact.
    pub first_body: Option<String>,
    /// Vehicle shape (index into the scenario's vehicle body) of the first contact.
    pub first_vehicle_shape: Option<usize>,
    /// World point of the first contact, m.
    pub first_point_m: Option<[f64; 3]>,
    /// Stance (1-based, `n + 1` = end pose) of the first contact.
    pub first_stance: Option<usize>,
    /// Largest penetration seen, m.
    pub max_penetration_m: f64,
    /// Ticks in contact per robot body (a tick counts once for each body touching the car).
    pub ticks_by_body: std::collections::BTreeMap<String, usize>,
    /// Ticks in contact per trial phase (`walking`, `standing`, `reaching`).
    pub ticks_by_phase: std::collections::BTreeMap<&'static str, usize>,
    /// The contact episodes (runs of consecutive ticks in contact), the first
    /// [`MAX_CONTACT_EPISODES`].
    pub episodes: Vec<ContactEpisode>,
}

/// Largest heading change between two stances that single steps alone take the robot between
/// (when they are also closer than the approach standoff), rad.
const NEIGHBOUR_STANCE_TURN_RAD: f64 = 0.3;

/// Episodes kept in a [`ContactReport`]; later ones are only counted in its totals.
pub const MAX_CONTACT_EPISODES: usize = 200;

/// A run of consecutive ticks with robot-vehicle contact.
#[derive(Clone, Debug, Serialize)]
pub struct ContactEpisode {
    /// Simulated time of its first tick, s.
    pub start_t_s: f64,
    /// Simulated time of its last tick, s.
    pub end_t_s: f64,
    /// Stance being walked to or served (1-based, `n + 1` = end pose).
    pub stance: usize,
    /// Trial phase at its start.
    pub phase: TrialPhase,
    /// Robot bodies that touched the car during it (sorted).
    pub bodies: Vec<String>,
    /// Base pose `[x, y, yaw]` at its start.
    pub base_at_start: [f64; 3],
    /// World point of the deepest contact, m.
    pub deepest_point_m: [f64; 3],
    /// Its deepest penetration, m.
    pub max_penetration_m: f64,
}

/// MPC statistics of the trial.
#[derive(Clone, Debug, Serialize)]
pub struct MpcReport {
    /// Solves.
    pub solves: usize,
    /// Failed solves (fallback used).
    pub failures: usize,
    /// Median solve time (assembly + solve), s.
    pub median_s: f64,
    /// 99th percentile, s.
    pub p99_s: f64,
}

/// Mode of a trace sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TraceMode {
    /// The gait is walking.
    Walking,
    /// Standing, arm at the carry pose.
    Standing,
    /// Standing while the arm reaches, holds or returns.
    Reaching,
}

impl TraceMode {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            TraceMode::Walking => "walking",
            TraceMode::Standing => "standing",
            TraceMode::Reaching => "reaching",
        }
    }
}

/// One trace sample.
#[derive(Clone, Debug, Serialize)]
pub struct TraceSample {
    /// Time, s.
    pub t_s: f64,
    /// Base x, m.
    pub x_m: f64,
    /// Base y, m.
    pub y_m: f64,
    /// Base heading, rad.
    pub yaw_rad: f64,
    /// Mode.
    pub mode: TraceMode,
    /// Stance (1-based; `n + 1` = end pose).
    pub stance: usize,
    /// Contact of the left and right foot.
    pub contact: [bool; 2],
}

/// Outcome of an inspection trial.
#[derive(Clone, Debug, Serialize)]
pub struct InspectionReport {
    /// Vehicle name.
    pub vehicle: String,
    /// Seed.
    pub seed: u64,
    /// The plan used.
    pub plan: PlanSummary,
    /// Whether every stance was visited, every target scanned and the end pose reached, without
    /// a fall, within the time limit.
    pub completed: bool,
    /// Simulated task time: start to standing at the end pose (or to the stop), s.
    pub task_time_s: f64,
    /// Per stance, in visiting order.
    pub stances: Vec<StanceReport>,
    /// Per target, in scan order.
    pub targets: Vec<TargetReport>,
    /// Targets scanned.
    pub targets_scanned: usize,
    /// The walk to the end pose (absent when the trial stopped before).
    pub end: Option<EndReport>,
    /// Whether the robot fell.
    pub fell: bool,
    /// The fall, if any.
    pub fall: Option<FallReport>,
    /// Whether the time limit stopped the trial.
    pub timed_out: bool,
    /// Robot-vehicle contacts.
    pub body_contacts: ContactReport,
    /// MPC statistics.
    pub mpc: MpcReport,
    /// Steps taken.
    pub steps: usize,
    /// Simulated time, s.
    pub sim_time_s: f64,
    /// Simulated time over wall time of the loop (planning excluded).
    pub real_time_factor: f64,
    /// Wall time of the whole trial (planning included), s.
    pub wall_s: f64,
    /// Trace (every `trace_every` ticks); written as CSV, not in the JSON.
    #[serde(skip)]
    pub trace: Vec<TraceSample>,
}

impl InspectionReport {
    /// Mean over scanned targets of the mean hold position error, m (0 when none).
    pub fn mean_position_error_m(&self) -> f64 {
        let s: Vec<f64> = self
            .targets
            .iter()
            .filter(|t| t.scanned)
            .map(|t| t.position_error_mean_m)
            .collect();
        if s.is_empty() {
            0.0
        } else {
            s.iter().sum::<f64>() / s.len() as f64
        }
    }

    /// Largest hold position error over scanned targets, m (0 when none).
    pub fn max_position_error_m(&self) -> f64 {
        self.targets
            .iter()
            .filter(|t| t.scanned)
            .map(|t| t.position_error_max_m)
            .fold(0.0, f64::max)
    }

    /// The trace as CSV: `t_s,x_m,y_m,yaw_rad,mode,stance,left_contact,right_contact`.
    pub fn trace_csv(&self) -> String {
        let mut s = String::from("t_s,x_m,y_m,yaw_rad,mode,stance,left_contact,right_contact\n");
        for r in &self.trace {
            let _ = writeln!(
                s,
                "{:.3},{:.5},{:.5},{:.5},{},{},{},{}",
                r.t_s,
                r.x_m,
                r.y_m,
                r.yaw_rad,
                r.mode.name(),
                r.stance,
                u8::from(r.contact[0]),
                u8::from(r.contact[1])
            );
        }
        s
    }

    /// Plan view as SVG: the car footprint, the targets, the tolerance circles, the planned walk
    /// (dashed), the stance sequence, the walked base path (solid), start and end.
    pub fn svg(&self) -> String {
        let p = &self.plan;
        let mut pts: Vec<[f64; 2]> = p.footprint_m.clone();
        pts.extend(p.path_m.iter().copied());
        pts.extend(self.trace.iter().map(|t| [t.x_m, t.y_m]));
        pts.extend(p.targets.iter().map(|t| t.1));
        pts.push([p.start[0], p.start[1]]);
        pts.push([p.end[0], p.end[1]]);
        let c = PlanCanvas::fit(pts, 0.5, 100.0);
        let mut s = String::new();
        c.begin(&mut s);
        if p.footprint_m.len() >= 3 {
            let _ = writeln!(
                s,
                r##"<polygon points="{}" fill="#dddddd" stroke="#555555"/>"##,
                c.points(&p.footprint_m)
            );
        }
        for (k, st) in p.stances.iter().enumerate() {
            let label = (k + 1).to_string();
            c.stance(
                &mut s,
                st.centre_m,
                st.tolerance_radius_m,
                st.yaw_rad,
                &label,
            );
        }
        for (id, t) in &p.targets {
            c.target(&mut s, *t, id);
        }
        if p.path_m.len() >= 2 {
            let _ = writeln!(
                s,
                r##"<polyline points="{}" fill="none" stroke="#4a90d9" stroke-width="1.5" stroke-dasharray="6,4"/>"##,
                c.points(&p.path_m)
            );
        }
        let mut seq = vec![[p.start[0], p.start[1]]];
        seq.extend(p.stances.iter().map(|s| s.centre_m));
        seq.push([p.end[0], p.end[1]]);
        let _ = writeln!(
            s,
            r##"<polyline points="{}" fill="none" stroke="#9b9b9b" stroke-width="0.8" stroke-dasharray="2,3"/>"##,
            c.points(&seq)
        );
        if self.trace.len() >= 2 {
            let walked: Vec<[f64; 2]> = self.trace.iter().map(|t| [t.x_m, t.y_m]).collect();
            let _ = writeln!(
                s,
                r##"<polyline points="{}" fill="none" stroke="#222222" stroke-width="1.5"/>"##,
                c.points(&walked)
            );
        }
        for (label, q, colour) in [("start", p.start, "#417505"), ("end", p.end, "#bd10e0")] {
            c.marker(&mut s, [q[0], q[1]], label, colour);
        }
        if let Some(f) = &self.fall {
            let _ = writeln!(
                s,
                r##"<text x="{:.1}" y="{:.1}" fill="#d0021b" font-weight="bold">X fall t={:.1} s</text>"##,
                c.x(f.base[0]),
                c.y(f.base[1]),
                f.t_s
            );
        }
        let _ = writeln!(
            s,
            r##"<text x="6" y="14">{} plan, {} stances; task time {:.1} s; {}/{} targets scanned{}</text>"##,
            method_name(p.method),
            p.stances.len(),
            self.task_time_s,
            self.targets_scanned,
            self.targets.len(),
            if self.fell { "; FELL" } else { "" }
        );
        s.push_str("</svg>\n");
        s
    }
}

/// Short name of a method (`mip`, `mip-mtz`, `heuristic`, `naive`).
pub fn method_name(m: Method) -> &'static str {
    match m {
        Method::Mip => "mip",
        Method::MipMtz => "mip-mtz",
        Method::Heuristic => "heuristic",
        Method::Naive => "naive",
    }
}

/// The planner's collision model of robot and vehicle, as the arm's clearance check.
struct PlannerClearance {
    arm: ArmModel,
    env: ParryVehicle,
}

impl ArmClearance for PlannerClearance {
    fn is_clear(&self, world_from_root: &Isometry3<f64>, q_arm_rad: &[f64]) -> bool {
        self.arm.is_clear(&self.env, world_from_root, q_arm_rad)
    }
}

fn planar(q: &DVector<f64>) -> [f64; 3] {
    let pose = robot::kinematics::base_pose(q.as_slice());
    [
        pose.translation.x,
        pose.translation.y,
        pose.rotation.euler_angles().2,
    ]
}

fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

pub use controller::arm_motion::VIA_POSES_RAD;

/// Arc-length parametrisation of a polyline, for pure-pursuit path following.
struct Carrot {
    pts: Vec<[f64; 2]>,
    cum_m: Vec<f64>,
}

impl Carrot {
    fn new(path: &[[f64; 2]]) -> Self {
        let mut cum_m = vec![0.0];
        for w in path.windows(2) {
            cum_m.push(cum_m.last().copied().unwrap_or(0.0) + dist2(w[0], w[1]));
        }
        Self {
            pts: path.to_vec(),
            cum_m,
        }
    }

    fn length_m(&self) -> f64 {
        self.cum_m.last().copied().unwrap_or(0.0)
    }

    /// Arc length of the point of the path nearest to `p` among those at `[s_prev - 0.05,
    /// s_prev + 1]` (never more than 5 cm back), or `s_prev` if it is farther along.
    fn project(&self, p: [f64; 2], s_prev: f64) -> f64 {
        let mut best = (f64::INFINITY, s_prev);
        for k in 0..self.pts.len().saturating_sub(1) {
            let (a, b) = (self.pts[k], self.pts[k + 1]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let t = planner::region::segment_parameter(p, &[a, b]);
            let s = self.cum_m[k] + t * (dx * dx + dy * dy).sqrt();
            if s < s_prev - 0.05 || s > s_prev + 1.0 {
                continue;
            }
            let d = dist2(p, [a[0] + t * dx, a[1] + t * dy]);
            if d < best.0 {
                best = (d, s);
            }
        }
        best.1.max(s_prev)
    }

    fn point_at(&self, s: f64) -> [f64; 2] {
        let n = self.pts.len();
        for k in 0..n.saturating_sub(1) {
            if s <= self.cum_m[k + 1] {
                let l = self.cum_m[k + 1] - self.cum_m[k];
                let t = if l > 0.0 {
                    (s - self.cum_m[k]) / l
                } else {
                    1.0
                };
                let (a, b) = (self.pts[k], self.pts[k + 1]);
                return [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
            }
        }
        self.pts[n - 1]
    }
}

/// Why a stage ended early.
enum Stop {
    Fell,
    TimeLimit,
}

/// The simulator, the controller and the arm in one loop, with the bookkeeping of the report.
struct Runner<'a> {
    cfg: &'a InspectionTrialConfig,
    progress: &'a dyn Fn(TrialProgress),
    world: SimWorld,
    ctl: WalkingController,
    commander: ArmCommander,
    arm: ArmReach,
    clearance: PlannerClearance,
    q_carry: Vec<f64>,
    rng: ChaCha8Rng,
    est: StateEstimate,
    tick: usize,
    max_ticks: usize,
    stance: usize,
    n_stances: usize,
    phase: TrialPhase,
    last_progress_t_s: f64,
    trace: Vec<TraceSample>,
    contacts: ContactReport,
    /// Whether the last tick continued a recorded contact episode.
    episode_open: bool,
    fall: Option<FallReport>,
    reaching: bool,
    mirror_via: bool,
    contact_ticks_by_stance: Vec<usize>,
}

impl Runner<'_> {
    fn report_progress(&mut self, force: bool) {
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

    fn set_phase(&mut self, phase: TrialPhase) {
        self.phase = phase;
        self.report_progress(true);
    }

    /// One control tick and one physics step; the arm sample, when given, overrides the
    /// controller's commands of the scanner arm.
    fn step(
        &mut self,
        arm: Option<&controller::arm::ArmSample>,
    ) -> InspectionResult<Result<(), Stop>> {
        if self.tick >= self.max_ticks {
            return Ok(Err(Stop::TimeLimit));
        }
        let mut cmds: Vec<JointCommand> = self.ctl.step(&self.est)?;
        if let Some(sample) = arm {
            self.commander.write_commands(
                self.est.q.as_slice(),
                self.est.v.as_slice(),
                sample,
                &mut cmds,
            )?;
        }
        let st = self.world.step(&cmds)?;
        self.tick += 1;
        self.est.t_s = st.t_s;
        self.est.q.copy_from(&st.q);
        self.est.v.copy_from(&st.v);
        if !st.vehicle_contacts.is_empty() {
            self.contacts.ticks += 1;
            if self.contact_ticks_by_stance.len() <= self.stance {
                self.contact_ticks_by_stance.resize(self.stance + 1, 0);
            }
            self.contact_ticks_by_stance[self.stance] += 1;
            if self.contacts.first_t_s.is_none() {
                self.contacts.first_t_s = Some(st.t_s);
                let c = &st.vehicle_contacts[0];
                self.contacts.first_body = Some(c.body_name.clone());
                self.contacts.first_vehicle_shape = Some(c.vehicle_shape);
                self.contacts.first_point_m =
                    Some([c.point_in_world.x, c.point_in_world.y, c.point_in_world.z]);
                self.contacts.first_stance = Some(self.stance);
            }
            for c in &st.vehicle_contacts {
                self.contacts.max_penetration_m =
                    self.contacts.max_penetration_m.max(c.penetration_m);
            }
            let mut bodies: Vec<&str> = st
                .vehicle_contacts
                .iter()
                .map(|c| c.body_name.as_str())
                .collect();
            bodies.sort_unstable();
            bodies.dedup();
            for b in bodies {
                *self
                    .contacts
                    .ticks_by_body
                    .entry(b.to_string())
                    .or_default() += 1;
            }
            *self
                .contacts
                .ticks_by_phase
                .entry(self.phase.name())
                .or_default() += 1;
            let deepest = st
                .vehicle_contacts
                .iter()
                .max_by(|a, b| a.penetration_m.total_cmp(&b.penetration_m))
                .expect("not empty");
            let point = [
                deepest.point_in_world.x,
                deepest.point_in_world.y,
                deepest.point_in_world.z,
            ];
            if !self.episode_open && self.contacts.episodes.len() < MAX_CONTACT_EPISODES {
                self.episode_open = true;
                self.contacts.episodes.push(ContactEpisode {
                    start_t_s: st.t_s,
                    end_t_s: st.t_s,
                    stance: self.stance,
                    phase: self.phase,
                    bodies: Vec::new(),
                    base_at_start: planar(&st.q),
                    deepest_point_m: point,
                    max_penetration_m: deepest.penetration_m,
                });
            }
            if self.episode_open {
                let e = self
                    .contacts
                    .episodes
                    .last_mut()
                    .expect("an episode is open");
                e.end_t_s = st.t_s;
                for c in &st.vehicle_contacts {
                    if !e.bodies.contains(&c.body_name) {
                        e.bodies.push(c.body_name.clone());
                        e.bodies.sort_unstable();
                    }
                }
                if deepest.penetration_m > e.max_penetration_m {
                    e.max_penetration_m = deepest.penetration_m;
                    e.deepest_point_m = point;
                }
            }
        }
        self.episode_open &= !st.vehicle_contacts.is_empty();
        let contact = [st.feet[0].in_contact, st.feet[1].in_contact];
        let pose = st.world_from_base();
        let (roll, pitch, _) = pose.rotation.euler_angles();
        let s = &self.cfg.settings;
        let fell = pose.translation.z < s.fall_height_m
            || roll.abs() > s.fall_tilt_rad
            || pitch.abs() > s.fall_tilt_rad;
        let base = planar(&self.est.q);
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

    /// Walks along the polyline `path` (from the robot's position; the last point is the goal,
    /// with heading `yaw_rad`) until the controller stands at the goal or `timeout_s` passes.
    /// Returns whether it was reached. On the way the controller's goal is a carrot
    /// `lookahead_m` ahead of the robot's projection on the path (updated at 50 Hz), so the
    /// cross-track error is corrected all along; the stance itself becomes the goal once the
    /// carrot reaches it. With a `retreat` the first `length_m` of the path are walked at its
    /// heading (backing away from the car); with `then_step_to`, the
    /// path ends at an approach point and single steps go on from it to that stance.
    fn walk(
        &mut self,
        path: &[[f64; 2]],
        yaw_rad: f64,
        retreat: Option<Retreat>,
        then_step_to: Option<[f64; 2]>,
        timeout_s: f64,
    ) -> InspectionResult<Result<bool, Stop>> {
        self.set_phase(TrialPhase::Walking);
        let t0 = self.est.t_s;
        let end = *path.last().expect("a path has points");
        let look = self.cfg.settings.lookahead_m;
        let turn_first = self.cfg.settings.turn_in_place_rad;
        let turn_at_approach = self.cfg.settings.approach_turn_rad;
        let follow = Carrot::new(path);
        let mut s_along = 0.0;
        let mut final_goal = false;
        let mut turning = false;
        // A big turn to the stance heading waits for the approach point (see below).
        let mut final_turn_pending = false;
        let pose = |p: [f64; 2]| PlanarPose {
            x_m: p[0],
            y_m: p[1],
            yaw_rad,
        };
        let mut k = 0usize;
        // With an approach point, velocity mode ends there and single steps cover the rest.
        let mut stepping = then_step_to.is_none();
        loop {
            if final_goal
                && !stepping
                && *self.ctl.goal_mode() != controller::walking::GoalMode::Velocity
            {
                if final_turn_pending {
                    // At the approach point: turn on the spot to the stance heading first.
                    final_turn_pending = false;
                    self.ctl.set_goal(pose(end));
                } else {
                    // Within the switch distance of the approach point (the gait is stopping):
                    // single steps onto the stance from wherever it comes to rest.
                    stepping = true;
                    let g = then_step_to.expect("an approach has a stance");
                    self.ctl.set_goal_by_single_steps(pose(g), self.est.t_s);
                }
            }
            if !final_goal && k.is_multiple_of(20) {
                let b = planar(&self.est.q);
                s_along = follow.project([b[0], b[1]], s_along);
                if s_along + look >= follow.length_m() {
                    final_goal = true;
                    let off = controller::types::wrap_angle_rad(yaw_rad - b[2]).abs();
                    final_turn_pending =
                        then_step_to.is_some() && turn_at_approach > 0.0 && off > turn_at_approach;
                    // With a big turn left, walk on to the approach point at the heading the
                    // robot has, and turn there.
                    self.ctl.set_goal(PlanarPose {
                        x_m: end[0],
                        y_m: end[1],
                        yaw_rad: if final_turn_pending { b[2] } else { yaw_rad },
                    });
                } else {
                    let c = follow.point_at(s_along + look);
                    let remaining = follow.length_m() - s_along;
                    let fwd = self.cfg.settings.walk_forward_min_m;
                    // A long way to go: face along the path (forward walking is the gait's
                    // fastest and steadiest direction); turn to the stance heading on the last
                    // `walk_forward_min_m`.
                    let here = follow.point_at(s_along);
                    let along = (c[1] - here[1]).atan2(c[0] - here[0]);
                    // A big turn to the stance heading is left for the approach point, clear of
                    // the car (`approach_turn_rad`).
                    let big_final_turn = then_step_to.is_some()
                        && turn_at_approach > 0.0
                        && controller::types::wrap_angle_rad(yaw_rad - along).abs()
                            > turn_at_approach;
                    let heading = if let Some(back) = retreat
                        && s_along < back.length_m
                    {
                        // Backing away from the car with the heading it was scanned at: no
                        // turning while an arm or a knee could sweep into the body.
                        back.yaw_rad
                    } else if fwd > 0.0 && (remaining > fwd || big_final_turn) {
                        along
                    } else {
                        yaw_rad
                    };
                    // Far off that heading (leaving a stance for one behind the robot): turn
                    // on the spot first; walking backwards while turning fast is where the gait
                    // fell.
                    let off = controller::types::wrap_angle_rad(heading - b[2]).abs();
                    turning = if turning {
                        off > 0.5 * turn_first
                    } else {
                        turn_first > 0.0 && off > turn_first
                    };
                    let at = if turning { [b[0], b[1]] } else { c };
                    self.ctl.set_goal(PlanarPose {
                        x_m: at[0],
                        y_m: at[1],
                        yaw_rad: heading,
                    });
                }
            }
            k += 1;
            if let Err(stop) = self.step(None)? {
                return Ok(Err(stop));
            }
            if final_goal && stepping && self.ctl.goal_reached(self.est.t_s) {
                return Ok(Ok(true));
            }
            if self.est.t_s - t0 >= timeout_s {
                return Ok(Ok(false));
            }
        }
    }

    /// Single steps from where the robot stands to `xy` at heading `yaw_rad`; whether it got
    /// there within `timeout_s`.
    fn step_to(
        &mut self,
        xy: [f64; 2],
        yaw_rad: f64,
        timeout_s: f64,
    ) -> InspectionResult<Result<bool, Stop>> {
        self.set_phase(TrialPhase::Walking);
        let t0 = self.est.t_s;
        let goal = PlanarPose {
            x_m: xy[0],
            y_m: xy[1],
            yaw_rad,
        };
        self.ctl.set_goal_by_single_steps(goal, self.est.t_s);
        loop {
            if let Err(stop) = self.step(None)? {
                return Ok(Err(stop));
            }
            if self.ctl.goal_reached(self.est.t_s) {
                return Ok(Ok(true));
            }
            if self.est.t_s - t0 >= timeout_s {
                return Ok(Ok(false));
            }
        }
    }

    /// Runs the loop for `duration_s` with the controller's goal or command as it is; with
    /// `until_stopped`, returns as soon as the gait stands, after at most `duration_s`.
    fn stand(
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

    /// Plans the arm motion for `target` from the measured base pose
    /// ([`arm_motion::plan_scan_motion`]: the direct move, else through a via pose, else along a
    /// planned joint-space path whose first IK goal is seeded with `seed_rad`, the planner's arm
    /// angles for the target), with the scan's settle time added to the hold. `Err(reason)` when
    /// no motion is found.
    /// The scan motions' settings: the defaults with this arm's mirroring and the trial's via
    /// move scale.
    fn motion_settings(&self) -> ScanMotionSettings {
        ScanMotionSettings {
            mirror_via: self.mirror_via,
            via_move_scale: self.cfg.settings.via_move_scale,
            ..ScanMotionSettings::default()
        }
    }

    fn plan_motion(
        &mut self,
        base: &Isometry3<f64>,
        target: &ScanTarget,
        seed_rad: Option<&[f64]>,
    ) -> InspectionResult<Result<ScanMotion, String>> {
        let settings = self.motion_settings();
        match arm_motion::plan_scan_motion(
            &self.arm,
            base,
            target,
            &self.q_carry,
            &self.clearance,
            seed_rad,
            &settings,
            &mut self.rng,
        ) {
            Ok(mut m) => {
                m.dwell_s += self.cfg.settings.scan_settle_s;
                Ok(Ok(m))
            }
            Err(controller::Error::NoMotion { reason, .. }) => Ok(Err(reason)),
            Err(e) => Err(e.into()),
        }
    }

    /// Scans one target from where the robot stands.
    ///
    /// `chained` is this target's motion when the previous scan planned it (from its scan pose);
    /// with `next`, the stance's next target, the next scan is planned the same way at the end
    /// of this hold and, when its moves keep clear, this scan ends on its scan pose and returns
    /// that motion instead of returning to carry.
    #[allow(clippy::type_complexity)]
    fn scan(
        &mut self,
        target: &ScanTarget,
        stance: usize,
        seed_rad: Option<&[f64]>,
        chained: Option<ScanMotion>,
        next: Option<&ScanTarget>,
    ) -> InspectionResult<Result<(TargetReport, Option<ScanMotion>), (Stop, TargetReport)>> {
        let mut rep = TargetReport {
            id: target.id.clone(),
            stance,
            scanned: false,
            reason: None,
            hold_samples: 0,
            position_error_mean_m: 0.0,
            position_error_max_m: 0.0,
            orientation_error_max_rad: 0.0,
            start_t_s: self.est.t_s,
            via_pose: false,
            planned_path: false,
            path_waypoints: 0,
            position_error_by_tenth_m: [0.0; 10],
            chained: chained.is_some(),
            scan_wait_s: 0.0,
        };
        let mut motion = match chained {
            Some(m) => m,
            None => {
                let base0 = self.world.state().world_from_base();
                match self.plan_motion(&base0, target, seed_rad)? {
                    Ok(m) => m,
                    Err(reason) => {
                        rep.reason = Some(reason);
                        return Ok(Ok((rep, None)));
                    }
                }
            }
        };
        rep.via_pose = motion.kind == MotionKind::Via;
        rep.planned_path = motion.kind == MotionKind::Planned;
        rep.path_waypoints = motion.intermediate_poses();
        self.set_phase(TrialPhase::Reaching);
        self.reaching = true;
        let dt = self.cfg.settings.sim.dt_s;
        let (hold_from, hold_to) = motion.hold_interval_s();
        let steps = (motion.duration_s() / dt).round() as usize;
        let (mut sum_p, mut max_p, mut max_o, mut n) = (0.0, 0.0f64, 0.0f64, 0usize);
        let every = self.cfg.settings.retarget_every;
        let settle = self.cfg.settings.scan_settle_s;
        let start_error_m = self.cfg.settings.scan_start_error_m;
        let max_wait_ticks = (self.cfg.settings.scan_start_wait_max_s / dt).round() as usize;
        let steady_s = self.cfg.settings.scan_start_steady_s;
        let steady_ticks = (steady_s / dt).round() as usize;
        // Consecutive ticks with the scanner within `start_error_m`, counted from `steady_s`
        // before the end of the settle time.
        let mut steady = 0usize;
        let mut next_motion = None;
        let mut chain_tried = false;
        // Ticks of the motion's clock (`m`) and of the loop (`i`): the clock stands still on
        // the scan pose while the dwell waits for the scanner to settle.
        let (mut m, mut i) = (0usize, 0usize);
        let (mut waited, mut dwelling) = (0usize, false);
        while m < steps {
            let tt = m as f64 * dt;
            if let Some(next) = next
                && tt >= hold_to
                && !chain_tried
            {
                // Once, while the arm still rests on the scan pose the chained motion starts
                // from.
                chain_tried = true;
                // The hold is over: on to the next target from here, if that keeps clear.
                let base = self.world.state().world_from_base();
                let settings = self.motion_settings();
                let q_from_via = (motion.path_rad.len() > 1)
                    .then(|| motion.path_rad.last().expect("non-empty").clone());
                next_motion = arm_motion::plan_chained_motion(
                    &self.arm,
                    &base,
                    next,
                    &motion.q_scan_rad,
                    q_from_via.as_deref(),
                    &self.q_carry,
                    &self.clearance,
                    &settings,
                    &mut self.rng,
                )?
                .map(|mut m| {
                    m.dwell_s += settle;
                    m
                });
                if next_motion.is_some() {
                    break;
                }
            }
            if i.is_multiple_of(every) && motion.sample(tt).phase == ArmPhase::Hold {
                let base = self.world.state().world_from_base();
                if let Some(q) =
                    self.arm
                        .retarget(&base, target, &motion.q_scan_rad, &mut self.rng)?
                {
                    motion.q_scan_rad = q;
                }
            }
            let sample = motion.sample(tt);
            if let Err(stop) = self.step(Some(&sample))? {
                self.reaching = false;
                rep.reason = Some(match stop {
                    Stop::Fell => "the robot fell during the scan".into(),
                    Stop::TimeLimit => "the time limit ended the scan".into(),
                });
                finish(&mut rep, sum_p, max_p, max_o, n);
                return Ok(Err((stop, rep)));
            }
            i += 1;
            let t_after = tt + dt;
            let holding = sample.phase == ArmPhase::Hold && t_after < hold_to;
            if holding
                && !dwelling
                && start_error_m > 0.0
                && t_after >= hold_from + settle - steady_s
            {
                let (pe, _) = self
                    .arm
                    .scanner_error(&self.world.state().world_from_end_effector, target);
                steady = if pe <= start_error_m { steady + 1 } else { 0 };
            }
            if holding && t_after >= hold_from + settle {
                if !dwelling {
                    if start_error_m > 0.0 && steady < steady_ticks && waited < max_wait_ticks {
                        waited += 1;
                        continue;
                    }
                    dwelling = true;
                    rep.scan_wait_s = waited as f64 * dt;
                }
                let (pe, oe) = self
                    .arm
                    .scanner_error(&self.world.state().world_from_end_effector, target);
                sum_p += pe;
                max_p = max_p.max(pe);
                max_o = max_o.max(oe);
                n += 1;
                let span = (hold_to - hold_from - settle).max(dt);
                let bin = (((t_after - hold_from - settle) / span * 10.0) as usize).min(9);
                rep.position_error_by_tenth_m[bin] = rep.position_error_by_tenth_m[bin].max(pe);
            }
            m += 1;
        }
        self.reaching = next_motion.is_some();
        rep.scanned = true;
        finish(&mut rep, sum_p, max_p, max_o, n);
        if next_motion.is_none() {
            self.set_phase(TrialPhase::Standing);
        }
        Ok(Ok((rep, next_motion)))
    }
}

/// Leaving a stance: the first `length_m` of the walk go along `dir_m` (a unit vector away from
/// the car) at heading `yaw_rad`, the heading the robot scanned with.
#[derive(Clone, Copy, Debug)]
struct Retreat {
    dir_m: [f64; 2],
    length_m: f64,
    yaw_rad: f64,
}

/// Unit vector along which the robot leaves a stance at `p` with heading `yaw_rad`, and along
/// which its approach point lies: halfway between straight out from the car
/// ([`TravelMap::away_from_footprint`]) and backwards from the heading less any part of that
/// towards the car. A stance facing the car is left and approached straight back, so single
/// steps go straight on; for one that faces along the car or away from it (random targets), the
/// approach point is never against the body, where the robot walked up to the car and turned on
/// the spot into it, but at least `1/sqrt(2)` of the standoff further out than the stance.
fn way_out(travel: &TravelMap, p: [f64; 2], yaw_rad: f64) -> [f64; 2] {
    let back = [-yaw_rad.cos(), -yaw_rad.sin()];
    let Some(out) = travel.away_from_footprint(p) else {
        return back;
    };
    let toward = (back[0] * out[0] + back[1] * out[1]).min(0.0);
    // Non-negative along `out`, so the sum is at least 1 along it and never zero.
    let d = [
        back[0] - toward * out[0] + out[0],
        back[1] - toward * out[1] + out[1],
    ];
    let n = d[0].hypot(d[1]);
    [d[0] / n, d[1] / n]
}

/// Whether the straight line from `a` to `b` never comes closer to the car's footprint than `a`
/// is (to 1 cm, checked every 2 cm).
fn leads_away_from_car(travel: &TravelMap, a: [f64; 2], b: [f64; 2]) -> bool {
    let d0 = travel.footprint_distance_m(a);
    let n = ((dist2(a, b) / 0.02).ceil() as usize).max(1);
    (1..=n).all(|k| {
        let t = k as f64 / n as f64;
        let p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
        travel.footprint_distance_m(p) >= d0 - 0.01
    })
}

/// The walk from `here` to `goal`: with a `retreat`, first backing off its length along its
/// direction, then the planner's way around the car (`follow`) or the straight line.
fn walk_waypoints(
    travel: &TravelMap,
    follow: bool,
    here: [f64; 2],
    retreat: Option<Retreat>,
    goal: [f64; 2],
) -> Vec<[f64; 2]> {
    let start = match retreat {
        Some(b) => [
            here[0] + b.length_m * b.dir_m[0],
            here[1] + b.length_m * b.dir_m[1],
        ],
        None => here,
    };
    let mut waypoints = vec![here];
    if follow {
        waypoints.extend(travel.path(start, goal));
    } else {
        waypoints.extend([start, goal]);
    }
    waypoints.dedup();
    waypoints
}

fn finish(rep: &mut TargetReport, sum_p: f64, max_p: f64, max_o: f64, n: usize) {
    rep.hold_samples = n;
    rep.position_error_mean_m = if n > 0 { sum_p / n as f64 } else { 0.0 };
    rep.position_error_max_m = max_p;
    rep.orientation_error_max_rad = max_o;
}

/// Runs one inspection trial: plan, walk, scan, walk to the end. `progress` receives the stance,
/// phase and simulated time on every phase change and every simulated second (the library never
/// prints). A fall or the time limit ends the trial early; the report says so.
pub fn run_inspection_trial(
    cfg: &InspectionTrialConfig,
    progress: &dyn Fn(TrialProgress),
) -> InspectionResult<InspectionReport> {
    let wall = Instant::now();
    cfg.settings.validate()?;
    if !(cfg.max_time_s.is_finite() && cfg.max_time_s > 0.0) {
        return Err(InspectionError::Settings {
            field: "max_time_s",
            problem: format!("must be a positive number, got {}", cfg.max_time_s),
        });
    }
    let sc = &cfg.scenario;
    progress(TrialProgress {
        stance: 0,
        n_stances: 0,
        phase: TrialPhase::Planning,
        t_s: 0.0,
    });
    let model = robot::Model::from_urdf_file(&sc.robot.urdf_path)?;
    let problem = planning_problem(sc);
    let t_plan = Instant::now();
    let plan: Plan = planner::plan_with_model(&problem, &model, cfg.method, &|_| {})?;
    let planning_s = t_plan.elapsed().as_secs_f64();
    let ps = &problem.settings;
    let travel = TravelMap::new(
        &problem.vehicle,
        ps.robot_half_width_m + ps.footprint_margin_m + cfg.settings.travel_extra_margin_m,
        ps.travel_distance,
    );

    // Robot, payload, controller, arm.
    let hand = sc.robot.hand_frame();
    let hand_from_tool = sc.robot.hand_from_tool();
    let payload_offset = hand_from_tool.translation.vector;
    let mass = sc.robot.scanner_mass_kg;
    let loaded = with_payload(&model, hand, mass, payload_offset)?;
    let mut world = SimWorld::new(&model, &cfg.settings.sim)?;
    world.add_vehicle(&sc.vehicle_body())?;
    if mass > 0.0 {
        world.attach_payload(hand, mass, payload_offset)?;
    }
    let ctl_settings = sc.controller.clone();
    let mut q = sim::standing_configuration(&model, ctl_settings.base_height_m)?;
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let s = &cfg.settings;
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
    let ctl = WalkingController::new(&loaded, ctl_settings.clone())?;
    let arm_settings = ArmReachSettings::from_controller(&ctl_settings);
    let arm = ArmReach::new(&model, hand, hand_from_tool, arm_settings.clone())?;
    let commander = ArmCommander::new(loaded.clone(), arm.joints(), &arm_settings)?;
    let clearance = PlannerClearance {
        arm: ArmModel::new(&model, &problem)?,
        env: ParryVehicle::new(&problem.vehicle)?,
    };
    let q_carry = arm.arm_angles(q.as_slice())?;
    let n_stances = plan.stances.stances.len();
    let mut r = Runner {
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
        est: StateEstimate { t_s: 0.0, q, v },
        tick: 0,
        stance: 1,
        n_stances,
        phase: TrialPhase::Walking,
        last_progress_t_s: 0.0,
        trace: Vec::new(),
        contacts: ContactReport::default(),
        episode_open: false,
        fall: None,
        reaching: false,
        mirror_via: hand.starts_with("zarm_l"),
        contact_ticks_by_stance: Vec::new(),
    };
    let loop_wall = Instant::now();

    let mut stances = Vec::new();
    let mut targets = Vec::new();
    let mut end = None;
    let mut stop: Option<Stop> = None;
    let targets_by_id = |id: &str| sc.targets.iter().find(|t| t.id == id);
    'stances: for (k, st) in plan.stances.stances.iter().enumerate() {
        r.stance = k + 1;
        let here = planar(&r.est.q);
        let here = [here[0], here[1]];
        let from_yaw = planar(&r.est.q)[2];
        let d_a = s.approach_standoff_m;
        let turn_rad = controller::types::wrap_angle_rad(st.yaw_rad - from_yaw).abs();
        let t0 = r.est.t_s;
        let single_steps_only = d_a > 0.0
            && k > 0
            && dist2(here, st.centre_m) < d_a
            && turn_rad < NEIGHBOUR_STANCE_TURN_RAD;
        let walked = if single_steps_only {
            // A neighbouring stance with about the same heading: single steps only.
            r.step_to(st.centre_m, st.yaw_rad, s.stance_timeout_base_s)?
        } else {
            // Back away from the car (from a stance), walk around it to a point `d_a` straight
            // out from the stance, and single-step in from there: the robot turns only that far
            // out, where no arm or knee sweeps into the body.
            let retreat = (k > 0 && d_a > 0.0).then(|| Retreat {
                dir_m: way_out(&travel, here, from_yaw),
                length_m: d_a,
                yaw_rad: from_yaw,
            });
            let (goal, then_step_to) = if d_a > 0.0 {
                let out = way_out(&travel, st.centre_m, st.yaw_rad);
                (
                    [st.centre_m[0] + d_a * out[0], st.centre_m[1] + d_a * out[1]],
                    Some(st.centre_m),
                )
            } else {
                (st.centre_m, None)
            };
            // A short shift at about the same heading whose straight line to the approach point
            // leads away from the car all the way: walked in one diagonal move at the scan
            // heading, backing out and stepping sideways at once. No more sideways than the
            // walk would go at the stance heading anyway (`walk_forward_min_m`): on
            // `sedan_seams14` a 1.36 m sideways shift behind the car ended in a fall.
            let (sy, cy) = from_yaw.sin_cos();
            let sideways_m = (-sy * (goal[0] - here[0]) + cy * (goal[1] - here[1])).abs();
            let diagonal = retreat.is_some()
                && s.follow_travel_path
                && turn_rad < NEIGHBOUR_STANCE_TURN_RAD
                && sideways_m <= s.walk_forward_min_m
                && dist2(here, goal) <= s.walk_forward_min_m + d_a
                && leads_away_from_car(&travel, here, goal);
            let (waypoints, retreat) = if diagonal {
                let len = dist2(here, goal);
                let dir = [(goal[0] - here[0]) / len, (goal[1] - here[1]) / len];
                (
                    vec![here, goal],
                    Some(Retreat {
                        dir_m: dir,
                        length_m: len,
                        yaw_rad: from_yaw,
                    }),
                )
            } else {
                (
                    walk_waypoints(&travel, s.follow_travel_path, here, retreat, goal),
                    retreat,
                )
            };
            let leg_m: f64 = waypoints.windows(2).map(|w| dist2(w[0], w[1])).sum();
            let timeout = s.stance_timeout_base_s + s.stance_timeout_per_m_s * (leg_m + d_a);
            r.walk(&waypoints, st.yaw_rad, retreat, then_step_to, timeout)?
        };
        let reached = match walked {
            Ok(x) => x,
            Err(e) => {
                stop = Some(e);
                break 'stances;
            }
        };
        let walking_s = r.est.t_s - t0;
        let arrival_t_s = r.est.t_s;
        // Stand: after a timeout wait for the gait to stop; then settle.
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
        let b = planar(&r.est.q);
        let base_error_m = dist2([b[0], b[1]], st.centre_m);
        let mut srep = StanceReport {
            index: k,
            reached,
            timed_out: !reached,
            base_error_m,
            base_error_rad: controller::types::wrap_angle_rad(b[2] - st.yaw_rad),
            inside_tolerance: base_error_m <= st.tolerance_radius_m,
            walking_s,
            single_steps_only,
            standing_s: 0.0,
            arrival_t_s,
            contact_ticks: 0,
        };
        if let Err(e) = settle {
            srep.standing_s = r.est.t_s - arrival_t_s;
            stances.push(srep);
            stop = Some(e);
            break 'stances;
        }
        let mut scan_targets = Vec::with_capacity(st.target_ids.len());
        for id in &st.target_ids {
            let Some(t) = targets_by_id(id) else {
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
                    targets.push(rep);
                    chained = next_motion;
                    // Let the body settle after the arm's return (a chained scan goes on at
                    // once: the arm is still out).
                    if chained.is_none()
                        && moved
                        && let Err(e) = r.stand(s.post_scan_settle_s, false)?
                    {
                        srep.standing_s = r.est.t_s - arrival_t_s;
                        stances.push(srep);
                        stop = Some(e);
                        break 'stances;
                    }
                }
                Err((e, rep)) => {
                    targets.push(rep);
                    srep.standing_s = r.est.t_s - arrival_t_s;
                    stances.push(srep);
                    stop = Some(e);
                    break 'stances;
                }
            }
        }
        srep.standing_s = r.est.t_s - arrival_t_s;
        stances.push(srep);
    }
    let mut end_reached = false;
    if stop.is_none() {
        r.stance = n_stances + 1;
        let e = plan.stances.end;
        let goal = [e.x_m, e.y_m];
        let here = planar(&r.est.q);
        let here = [here[0], here[1]];
        let d_a = s.approach_standoff_m;
        let from_yaw = planar(&r.est.q)[2];
        let retreat = (n_stances > 0 && d_a > 0.0).then(|| Retreat {
            dir_m: way_out(&travel, here, from_yaw),
            length_m: d_a,
            yaw_rad: from_yaw,
        });
        let waypoints = walk_waypoints(&travel, s.follow_travel_path, here, retreat, goal);
        let leg_m: f64 = waypoints.windows(2).map(|w| dist2(w[0], w[1])).sum();
        let timeout = s.stance_timeout_base_s + s.stance_timeout_per_m_s * leg_m;
        let t0 = r.est.t_s;
        match r.walk(&waypoints, e.yaw_rad, retreat, None, timeout)? {
            Ok(reached) => end_reached = reached,
            Err(x) => stop = Some(x),
        }
        let b = planar(&r.est.q);
        end = Some(EndReport {
            reached: end_reached,
            base_error_m: dist2([b[0], b[1]], goal),
            base_error_rad: controller::types::wrap_angle_rad(b[2] - e.yaw_rad),
            walking_s: r.est.t_s - t0,
        });
    }
    r.set_phase(TrialPhase::Done);
    let loop_wall_s = loop_wall.elapsed().as_secs_f64();
    // Targets the trial never got to.
    for st in plan.stances.stances.iter().enumerate().skip(stances.len()) {
        for id in &st.1.target_ids {
            if !targets.iter().any(|t: &TargetReport| &t.id == id) {
                targets.push(TargetReport {
                    id: id.clone(),
                    stance: st.0,
                    scanned: false,
                    reason: Some("the trial ended before this stance".into()),
                    hold_samples: 0,
                    position_error_mean_m: 0.0,
                    position_error_max_m: 0.0,
                    orientation_error_max_rad: 0.0,
                    start_t_s: r.est.t_s,
                    via_pose: false,
                    planned_path: false,
                    path_waypoints: 0,
                    position_error_by_tenth_m: [0.0; 10],
                    chained: false,
                    scan_wait_s: 0.0,
                });
            }
        }
    }
    for st in &mut stances {
        st.contact_ticks = r
            .contact_ticks_by_stance
            .get(st.index + 1)
            .copied()
            .unwrap_or(0);
    }
    let targets_scanned = targets.iter().filter(|t| t.scanned).count();
    let fell = r.fall.is_some();
    let stats = r.ctl.stats();
    let completed = !fell
        && stop.is_none()
        && end_reached
        && targets_scanned == targets.len()
        && stances.len() == n_stances;
    let summary = PlanSummary {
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
        start: [start.x_m, start.y_m, start.yaw_rad],
        end: [
            plan.stances.end.x_m,
            plan.stances.end.y_m,
            plan.stances.end.yaw_rad,
        ],
        path_m: plan.path_m.clone(),
        path_length_m: plan.path_length_m,
        objective_s: plan.objective,
        planning_s,
        footprint_m: plan.footprint_m.clone(),
        targets: plan
            .targets
            .iter()
            .map(|t| (t.id.clone(), [t.position_m[0], t.position_m[1]]))
            .collect(),
    };
    Ok(InspectionReport {
        vehicle: sc.vehicle.name.clone(),
        seed: cfg.seed,
        plan: summary,
        completed,
        task_time_s: r.est.t_s,
        stances,
        targets,
        targets_scanned,
        end,
        fell,
        fall: r.fall.clone(),
        timed_out: matches!(stop, Some(Stop::TimeLimit)),
        body_contacts: r.contacts.clone(),
        mpc: MpcReport {
            solves: stats.mpc.solves,
            failures: stats.mpc.failures,
            median_s: stats.mpc.solve_time_quantile_s(0.5),
            p99_s: stats.mpc.solve_time_quantile_s(0.99),
        },
        steps: stats.steps,
        sim_time_s: r.est.t_s,
        real_time_factor: r.est.t_s / loop_wall_s.max(1e-9),
        wall_s: wall.elapsed().as_secs_f64(),
        trace: std::mem::take(&mut r.trace),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use planner::TravelDistance;
    use robot::{Geometry, PlacedShape};
    use std::f64::consts::FRAC_PI_2;

    /// A 4 x 2 m box car centred on the origin.
    fn box_car() -> TravelMap {
        let car = [PlacedShape {
            pose: Isometry3::translation(0.0, 0.0, 0.7),
            geometry: Geometry::Box {
                half_extents: Vector3::new(2.0, 1.0, 0.6),
            },
        }];
        TravelMap::new(&car, 0.5, TravelDistance::AroundBody)
    }

    fn close(u: [f64; 2], v: [f64; 2]) -> bool {
        (u[0] - v[0]).abs() < 1e-9 && (u[1] - v[1]).abs() < 1e-9
    }

    #[test]
    fn way_out_is_straight_back_facing_the_car_and_out_from_it_otherwise() {
        let m = box_car();
        let beside = [0.5, -1.4];
        let h = std::f64::consts::FRAC_1_SQRT_2;
        // Facing the car's side (+y): straight back.
        assert!(close(way_out(&m, beside, FRAC_PI_2), [0.0, -1.0]));
        // Facing away from it: still out from the car, never towards it.
        assert!(close(way_out(&m, beside, -FRAC_PI_2), [0.0, -1.0]));
        // Facing along the side (+x): halfway between backwards and out.
        assert!(close(way_out(&m, beside, 0.0), [-h, -h]));
        // Whatever the heading, the way out never leads closer to the car.
        for k in 0..64 {
            let yaw = k as f64 * std::f64::consts::TAU / 64.0;
            let d = way_out(&m, beside, yaw);
            assert!((d[0].hypot(d[1]) - 1.0).abs() < 1e-12);
            assert!(d[1] <= -h + 1e-12, "yaw {yaw}: {d:?}");
        }
        // Without a car: backwards.
        let none = TravelMap::new(&[], 0.5, TravelDistance::AroundBody);
        assert!(close(way_out(&none, beside, 0.0), [-1.0, 0.0]));
    }

    #[test]
    fn a_diagonal_shift_must_lead_away_from_the_car() {
        let m = box_car();
        // Beside the car's right side (y = -1), out and along it: away all the way.
        assert!(leads_away_from_car(&m, [0.5, -1.4], [1.6, -1.8]));
        // Straight along the side, at the same distance: allowed (to 1 cm).
        assert!(leads_away_from_car(&m, [0.5, -1.4], [1.5, -1.4]));
        // In towards the side, or round the corner closer to the end: not.
        assert!(!leads_away_from_car(&m, [0.5, -1.8], [1.5, -1.4]));
        assert!(!leads_away_from_car(&m, [1.8, -1.6], [2.3, -0.5]));
    }
}
