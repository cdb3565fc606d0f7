//! Robustness sweeps (`inspect sweep`): a grid of disturbances and commands, each cell a set of
//! walking trials ([`crate::trial::run_walk_trial`]) or of scan holds ([`scan_hold`]), and per
//! cell the share of trials that passed and the error statistics ([`summary`]).
//!
//! # Cells
//!
//! A cell is named by what it varies (the name is its key): `push_lateral=100N`,
//! `push_sagittal=150N`, `friction=0.4`, `mass=-10%`, `payload=2kg`,
//! `cmd=vx0.2,vy-0.2,yaw0.4`. The `walking` suite ([`cells`]) holds:
//!
//! - pushes on the base of 0.1 s ([`PUSH_DURATION_S`]), lateral 50, 100 and 150 N and sagittal
//!   150 N, each while walking to the goal [`GOAL`] and while walking forward at
//!   [`FORWARD_VX_MPS`], in both directions (left and right, forward and backward), starting at
//!   [`PUSH_START_S`] plus each of the four phases [`PUSH_PHASES`] of a gait cycle (two steps of
//!   `ControllerSettings::step_duration_s`): 16 trials a cell;
//! - the ground's friction coefficient in {0.3, 0.4, 0.5, 0.7, 1.0} on the goal walk;
//! - a mass error of -15, -10, -5, +5, +10 and +15 %: the simulated robot's link masses and
//!   inertias scaled, the controller keeping the nominal model, on the goal walk;
//! - an unmodelled payload of 0, 1, 2 and 3 kg in the right hand, on the goal walk;
//!   (these three families: [`SEEDS_PER_CELL`] seeds a cell);
//! - the constant command grid vx in {-0.2, 0, 0.2, 0.4} m/s x vy in {-0.2, 0, 0.2} m/s x yaw
//!   rate in {-0.4, 0, 0.4} rad/s, each held [`COMMAND_HOLD_S`] ([`COMMAND_SEEDS`] seeds a cell).
//!
//! The `all` suite adds stress cells beyond that envelope (pushes of 200 and 250 N, friction
//! 0.2, mass errors of +-20 %, payloads of 4 and 5 kg) and the scan holds.
//!
//! The `scan` suite holds the scan holds alone ([`scan_hold`]): cells `noise=x2,latency=5ms` of
//! the sensors' noise scale in [`SCAN_NOISE_SCALES`] by their latency in [`SCAN_LATENCIES_S`],
//! [`SCAN_TARGETS_PER_CELL`] targets of the shipped sedan a cell, always on the estimate.
//!
//! # Passing
//!
//! A goal walk passes when the robot does not fall and stands at the goal within the time limit;
//! a forward walk when it does not fall; a command cell's trial when it does not fall and its
//! mean velocity in the heading frame over the last three quarters of the hold (the last 15 s of
//! 20 s) is within [`TRACKING_TOLERANCE`] of the command on each axis (m/s, and rad/s for yaw).
//! A scan hold passes when the robot does not fall and the target is scanned; its scanner error
//! is a measurement, not a pass mark.
//!
//! # Determinism
//!
//! Every trial's seed (its start jitter) is a hash of the sweep's seed, the cell and the trial
//! index ([`trial_seed`]), and every trial is deterministic, so a record is a function of the
//! arguments but for its `timing` object; the report is built from the records in key order.

mod cells;
mod run;
pub mod scan_hold;
pub mod summary;
pub mod svg;

pub use cells::{cells, command_cell_name, matches, name_list, select};
pub use run::{run_sweep_trial, run_sweep_trials, task_time_s, walk_config};

use crate::results_log::Keyed;
use crate::trial::Push;
use controller::{ControllerSettings, Pose2};
use robot::actuators::ActuatorProfile;
use serde::{Deserialize, Serialize};
use std::fmt;

/// The goal of the goal walks: 1.5 m straight ahead.
pub const GOAL: Pose2 = Pose2 {
    x_m: 1.5,
    y_m: 0.0,
    yaw_rad: 0.0,
};
/// Simulated time limit of a goal walk, s.
pub const GOAL_MAX_TIME_S: f64 = 25.0;
/// Speed of the forward walk of the push cells, m/s.
pub const FORWARD_VX_MPS: f64 = 0.3;
/// Simulated time of the forward walk, s.
pub const FORWARD_TIME_S: f64 = 8.0;
/// A push starts this long after the start (the gait has settled) plus its phase, s.
pub const PUSH_START_S: f64 = 2.0;
/// Duration of a push, s.
pub const PUSH_DURATION_S: f64 = 0.1;
/// Phases of a push within a gait cycle (fractions of the cycle).
pub const PUSH_PHASES: [f64; 4] = [0.0, 0.25, 0.5, 0.75];
/// How long a command cell holds its command, s.
pub const COMMAND_HOLD_S: f64 = 20.0;
/// Largest mean velocity error of a passing command trial, per axis (m/s; rad/s for yaw).
pub const TRACKING_TOLERANCE: f64 = 0.03;
/// Seeds of each friction, mass and payload cell.
pub const SEEDS_PER_CELL: usize = 5;
/// Seeds of each command cell.
pub const COMMAND_SEEDS: usize = 2;
/// Noise scales of the scan-hold cells (factors on every sensor noise and bias sigma).
pub const SCAN_NOISE_SCALES: [f64; 5] = [0.0, 1.0, 2.0, 3.0, 5.0];
/// Latencies of the scan-hold cells, on measurements and commands, s.
pub const SCAN_LATENCIES_S: [f64; 4] = [0.0, 0.002, 0.005, 0.010];
/// Targets of the shipped sedan each scan-hold cell holds the scanner on (the trial index
/// picks the target, spread over the car).
pub const SCAN_TARGETS_PER_CELL: usize = 5;
/// A scan hold stands this long at its stance before the arm moves, s, so that the estimator
/// has converged (its biases found) as on a robot that walked there.
pub const SCAN_HOLD_STAND_S: f64 = 5.0;
/// Simulated time limit of a scan hold, s.
pub const SCAN_HOLD_MAX_TIME_S: f64 = 90.0;
/// Longest simulated time cap (`--max-time`), s.
pub const MAX_TIME_CAP_S: f64 = 3600.0;

/// Why a sweep cannot run.
#[derive(Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum SweepError {
    /// An argument is out of range or names nothing.
    #[error("--{flag}: {problem}")]
    Argument {
        /// The command-line flag.
        flag: &'static str,
        /// What is wrong and how to fix it.
        problem: String,
    },
}

/// Result alias of this module.
pub type Result<T> = std::result::Result<T, SweepError>;

/// Which cells a sweep holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Suite {
    /// Pushes, friction, mass errors, payloads and the command grid (over 200 trials).
    Walking,
    /// `walking`, the stress cells beyond its envelope, and `scan`.
    All,
    /// Scan holds over the sensors' noise and latency.
    Scan,
}

impl Suite {
    /// The name the CLI uses.
    pub fn name(self) -> &'static str {
        match self {
            Suite::Walking => "walking",
            Suite::All => "all",
            Suite::Scan => "scan",
        }
    }
}

/// What a cell varies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// Pushes on the base.
    Push,
    /// Ground friction.
    Friction,
    /// Mass error of the simulated robot.
    Mass,
    /// Unmodelled payload in the hand.
    Payload,
    /// A constant velocity command.
    Command,
    /// The sensors' noise and latency under a scan hold.
    Sensing,
}

/// The walk a trial does.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrialTask {
    /// Walk to [`GOAL`] and stop.
    Goal,
    /// Walk forward at [`FORWARD_VX_MPS`] for [`FORWARD_TIME_S`].
    Forward,
    /// Hold the velocity command `[vx (m/s), vy (m/s), yaw rate (rad/s)]`.
    Command([f64; 3]),
    /// Stand at the stance of the shipped sedan's target of this index and scan it.
    ScanHold(usize),
}

/// The disturbance of a cell, applied to every one of its trials.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Disturbance {
    /// None beyond the trial's own (a push trial carries its push).
    None,
    /// Ground friction coefficient.
    Friction(f64),
    /// Multiple of the nominal link masses and inertias in the simulator.
    MassScale(f64),
    /// Payload in the right hand, kg.
    Payload(f64),
    /// The sensors' noise scale and latency (s) on the default sensors.
    Sensing {
        /// Factor on every noise and bias sigma.
        noise_scale: f64,
        /// Latency on measurements and commands, s.
        latency_s: f64,
    },
}

/// One trial of a cell.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialSpec {
    /// Index within the cell, 0-based.
    pub index: usize,
    /// What distinguishes it within the cell (`goal, left, phase 0.25`, `seed 3`).
    pub label: String,
    /// The walk.
    pub task: TrialTask,
    /// The push, if any.
    pub push: Option<Push>,
}

/// A cell of the sweep: a named disturbance and its trials.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// The cell's name (its key).
    pub name: String,
    /// What it varies.
    pub family: Family,
    /// The disturbance of every trial.
    pub disturbance: Disturbance,
    /// The trials.
    pub trials: Vec<TrialSpec>,
}

/// What a sweep runs.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepConfig {
    /// The suite.
    pub suite: Suite,
    /// Seed of every trial's seed ([`trial_seed`]).
    pub seed: u64,
    /// The drives' limits in the simulator.
    pub actuators: ActuatorProfile,
    /// Whether the controller reads the estimate of the default sensors (`--state estimate`)
    /// instead of the true state.
    pub estimate: bool,
    /// Cap on every trial's simulated time, s (`None`: each task's own length). A capped
    /// command trial holds its command for the cap and measures over its last three quarters.
    pub max_time_s: Option<f64>,
    /// `--only` patterns (empty: every cell of the suite).
    pub only: Vec<String>,
    /// Controller settings of every trial.
    pub controller: ControllerSettings,
}

impl SweepConfig {
    /// A sweep of `suite` with seed 0, the default actuators (the hardware's), the estimate, the
    /// default controller, no cap, every cell.
    pub fn new(suite: Suite) -> Self {
        Self {
            suite,
            seed: 0,
            actuators: ActuatorProfile::default(),
            estimate: true,
            max_time_s: None,
            only: Vec::new(),
            controller: ControllerSettings::default(),
        }
    }

    /// The selected cells in report order.
    ///
    /// Errors: [`SweepError::Argument`] for a bad cap or an `--only` pattern matching nothing.
    pub fn cells(&self) -> Result<Vec<Cell>> {
        if let Some(t) = self.max_time_s
            && !(t.is_finite() && t > 0.0 && t <= MAX_TIME_CAP_S)
        {
            return Err(SweepError::Argument {
                flag: "max-time",
                problem: format!(
                    "{t}: must be a number of simulated seconds in (0, {MAX_TIME_CAP_S}]"
                ),
            });
        }
        select(cells(self.suite, &self.controller), &self.only)
    }

    /// The arguments that decide the results, as the results directory's manifest records them.
    pub fn args(&self) -> serde_json::Value {
        serde_json::json!({
            "suite": self.suite.name(),
            "seed": self.seed,
            "actuators": self.actuators.name(),
            "state": if self.estimate { "estimate" } else { "perfect" },
            "max_time_s": self.max_time_s,
            "only": self.only,
        })
    }

    /// The sweep whose recorded arguments ([`SweepConfig::args`]) are `args`, with the default
    /// controller (as `inspect sweep` runs); `None` when `args` are not such arguments.
    pub fn from_args(args: &serde_json::Value) -> Option<Self> {
        let suite = match args.get("suite")?.as_str()? {
            "walking" => Suite::Walking,
            "all" => Suite::All,
            "scan" => Suite::Scan,
            _ => return None,
        };
        let actuators = args.get("actuators")?.as_str()?;
        let actuators = [ActuatorProfile::Wbc, ActuatorProfile::Hardware]
            .into_iter()
            .find(|a| a.name() == actuators)?;
        let estimate = match args.get("state").and_then(|v| v.as_str()) {
            None | Some("perfect") => false,
            Some("estimate") => true,
            Some(_) => return None,
        };
        let max_time_s = match args.get("max_time_s")? {
            serde_json::Value::Null => None,
            v => Some(v.as_f64()?),
        };
        let only = args
            .get("only")?
            .as_array()?
            .iter()
            .map(|p| p.as_str().map(str::to_string))
            .collect::<Option<Vec<_>>>()?;
        Some(Self {
            seed: args.get("seed")?.as_u64()?,
            actuators,
            estimate,
            max_time_s,
            only,
            ..Self::new(suite)
        })
    }
}

/// Every trial of `cells` in batch order: cell, then index.
pub fn trial_keys(cells: &[Cell]) -> Vec<SweepKey> {
    cells
        .iter()
        .flat_map(|c| {
            c.trials.iter().map(|t| SweepKey {
                cell: c.name.clone(),
                index: t.index,
            })
        })
        .collect()
}

/// The seed of trial `index` of cell `cell` in a sweep seeded `seed`: FNV-1a (64 bit) of
/// `"{seed}/{cell}/{index}"`.
pub fn trial_seed(seed: u64, cell: &str, index: usize) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in format!("{seed}/{cell}/{index}").bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The identity of a sweep trial: its cell and its index there.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct SweepKey {
    /// Cell name.
    pub cell: String,
    /// Index within the cell.
    pub index: usize,
}

impl fmt::Display for SweepKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}#{}", self.cell, self.index)
    }
}

/// What a trial measured.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepOutcome {
    /// Whether the trial passed (module docs).
    pub passed: bool,
    /// Whether the robot fell.
    pub fell: bool,
    /// Goal walks: whether the robot stood at the goal.
    pub reached: bool,
    /// Simulated time until the robot stood at the goal, or of the whole trial, s.
    pub time_s: f64,
    /// Walks: final base pose `[x (m), y (m), yaw (rad)]`.
    pub final_base: Option<[f64; 3]>,
    /// Goal walks: final distance to the goal, m.
    pub goal_error_m: Option<f64>,
    /// Mean base velocity in the heading frame over the measuring window: forward (m/s),
    /// lateral (m/s), yaw rate (rad/s).
    pub mean_velocity: [f64; 3],
    /// Command trials: the mean velocity minus the command, per axis.
    pub tracking_error: Option<[f64; 3]>,
    /// Steps taken.
    pub steps: usize,
    /// Failed MPC solves.
    pub mpc_failures: usize,
    /// Control ticks with a saturated drive command.
    pub saturated_ticks: usize,
    /// Scan holds: the scanner's largest position error over the dwell, on the true pose, m.
    #[serde(default)]
    pub scanner_error_max_m: Option<f64>,
    /// Scan holds: the scanner's mean position error over the dwell, m.
    #[serde(default)]
    pub scanner_error_mean_m: Option<f64>,
    /// Scan holds: the scanner's largest orientation error over the dwell, rad.
    #[serde(default)]
    pub scanner_orientation_error_max_rad: Option<f64>,
}

/// The wall-clock figures of a trial.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SweepTiming {
    /// Wall time of the trial, s.
    pub wall_s: f64,
    /// Simulated over wall time.
    pub real_time_factor: f64,
}

/// A trial as the report lists it: everything but the wall clock.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepTrial {
    /// Cell name.
    pub cell: String,
    /// Index within the cell.
    pub index: usize,
    /// What distinguishes it within the cell.
    pub label: String,
    /// The trial's seed.
    pub seed: u64,
    /// Why the trial could not run, if it could not (it counts as not passed).
    pub error: Option<String>,
    /// The outcome (absent when it could not run).
    pub outcome: Option<SweepOutcome>,
}

impl SweepTrial {
    /// Whether the trial ran and passed.
    pub fn passed(&self) -> bool {
        self.outcome.as_ref().is_some_and(|o| o.passed)
    }
}

/// One line of `results.jsonl`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepRecord {
    /// The trial.
    #[serde(flatten)]
    pub trial: SweepTrial,
    /// Wall-clock figures.
    pub timing: SweepTiming,
}

impl Keyed for SweepRecord {
    type Key = SweepKey;
    fn key(&self) -> SweepKey {
        SweepKey {
            cell: self.trial.cell.clone(),
            index: self.trial.index,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recorded_arguments_read_back() {
        let mut cfg = SweepConfig::new(Suite::All);
        cfg.seed = 7;
        cfg.actuators = ActuatorProfile::Hardware;
        cfg.max_time_s = Some(1.5);
        cfg.only = vec!["friction=*".into(), "mass=+5%".into()];
        assert_eq!(SweepConfig::from_args(&cfg.args()), Some(cfg));
        let plain = SweepConfig::new(Suite::Walking);
        assert_eq!(SweepConfig::from_args(&plain.args()), Some(plain));
        let mut bad = SweepConfig::new(Suite::Walking).args();
        bad["actuators"] = "steam".into();
        assert_eq!(SweepConfig::from_args(&bad), None);
        assert_eq!(
            SweepConfig::from_args(&serde_json::json!({"seed": 0})),
            None
        );
    }

    #[test]
    fn seeds_depend_on_every_part_of_the_key() {
        let a = trial_seed(0, "friction=0.4", 1);
        assert_ne!(a, trial_seed(1, "friction=0.4", 1));
        assert_ne!(a, trial_seed(0, "friction=0.5", 1));
        assert_ne!(a, trial_seed(0, "friction=0.4", 2));
        assert_eq!(a, trial_seed(0, "friction=0.4", 1));
    }
}
