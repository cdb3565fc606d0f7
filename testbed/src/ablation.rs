//! The randomized single-step ablation of the paper's section V.C.2 ("Ablation Study of
//! Single-Step Control Strategy", figure `fig:singlestep_compare`): `N` random start poses, one
//! fixed target (by default `(1 m, 0)`), every start walked twice, with and without the
//! single-step planner (`ControllerSettings::single_step_enabled`), and the final pose errors
//! compared.
//!
//! # Start distribution
//!
//! The paper only says "randomized starting positions" with the target at `(1 m, 0)`; it gives no
//! distribution. We start around the origin, about 1 m short of the target, drawing each trial
//! independently:
//!
//! - position uniform in the disc of radius [`AblationConfig::start_radius_m`] (default 0.3 m)
//!   around the origin (area-uniform: `r = R sqrt(u)`, angle uniform in `[0, 2 pi)`),
//! - heading uniform in `[-start_yaw_max_rad, +start_yaw_max_rad]` (default 0.3 rad, 17 deg).
//!
//! The starts are drawn once, in trial order, from `ChaCha8Rng::seed_from_u64(seed)` (see
//! [`draw_starts`]), so both conditions walk from exactly the same poses.
//!
//! # Determinism
//!
//! Every walking trial is deterministic (see [`crate::trial`]); the `2 N` trials run in parallel
//! with rayon and are collected in a fixed order (trial index, then condition), so the report does
//! not depend on thread scheduling. The report holds no wall-clock times: the same configuration
//! gives the same JSON byte for byte.

pub mod svg;

use crate::results_log::Keyed;
use crate::trial::{WalkTask, WalkTrialConfig, run_walk_trial};
use controller::{ControllerSettings, Pose2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use robot::number::quantile_sorted;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Errors of the ablation.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A configuration value is out of range.
    #[error("ablation setting {name} = {value}: {reason}")]
    InvalidSetting {
        /// Field name.
        name: &'static str,
        /// Offending value.
        value: f64,
        /// What is required.
        reason: &'static str,
    },
    /// A walking trial could not run (model, simulator or controller setup, or a controller error).
    #[error("trial {index} ({condition}) failed")]
    Trial {
        /// Trial index (start pose), 0-based.
        index: usize,
        /// Condition of the failed trial.
        condition: Condition,
        /// The trial's error.
        #[source]
        source: anyhow::Error,
    },
}

/// Result type of this module.
pub type Result<T> = std::result::Result<T, Error>;

/// One arm of the ablation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Condition {
    /// Velocity mode, then the single-step planner near the goal (the paper's method).
    SingleStep,
    /// Velocity mode only: the robot stops wherever the gait comes to rest.
    VelocityOnly,
}

impl Condition {
    /// Both conditions in report order.
    pub const ALL: [Condition; 2] = [Condition::SingleStep, Condition::VelocityOnly];

    /// Whether the single-step planner is enabled in this condition.
    pub fn single_step_enabled(self) -> bool {
        matches!(self, Condition::SingleStep)
    }

    /// Human-readable name (`single-step`, `velocity-only`).
    pub fn label(self) -> &'static str {
        match self {
            Condition::SingleStep => "single-step",
            Condition::VelocityOnly => "velocity-only",
        }
    }
}

impl std::fmt::Display for Condition {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

/// Configuration of the ablation. Field docs give the unit and the default.
#[derive(Clone, Debug)]
pub struct AblationConfig {
    /// Number of random start poses; each is walked in both conditions. Default 30 (the paper's).
    pub trials: usize,
    /// Seed of the start poses. Default 0.
    pub seed: u64,
    /// Goal of every trial. Default `(1 m, 0, 0 rad)` (the paper's).
    pub target: Pose2,
    /// Radius of the start disc around the origin, m. Default 0.3.
    pub start_radius_m: f64,
    /// Half width of the start heading interval, rad. Default 0.3.
    pub start_yaw_max_rad: f64,
    /// Simulated time limit of one trial, s. Default 20.
    pub max_time_s: f64,
    /// Controller settings of both conditions; `single_step_enabled` is overridden per condition.
    pub controller: ControllerSettings,
}

impl Default for AblationConfig {
    fn default() -> Self {
        Self {
            trials: 30,
            seed: 0,
            target: Pose2 {
                x_m: 1.0,
                y_m: 0.0,
                yaw_rad: 0.0,
            },
            start_radius_m: 0.3,
            start_yaw_max_rad: 0.3,
            max_time_s: 20.0,
            controller: ControllerSettings::default(),
        }
    }
}

impl AblationConfig {
    /// Checks the ranges of every field.
    pub fn validate(&self) -> Result<()> {
        let check = |name: &'static str, value: f64, ok: bool, reason: &'static str| {
            if ok {
                Ok(())
            } else {
                Err(Error::InvalidSetting {
                    name,
                    value,
                    reason,
                })
            }
        };
        check(
            "trials",
            self.trials as f64,
            self.trials >= 1,
            "must be at least 1",
        )?;
        for (name, v) in [
            ("target.x_m", self.target.x_m),
            ("target.y_m", self.target.y_m),
            ("target.yaw_rad", self.target.yaw_rad),
        ] {
            check(name, v, v.is_finite(), "must be finite")?;
        }
        check(
            "start_radius_m",
            self.start_radius_m,
            self.start_radius_m.is_finite() && self.start_radius_m >= 0.0,
            "must be finite and >= 0",
        )?;
        check(
            "start_yaw_max_rad",
            self.start_yaw_max_rad,
            self.start_yaw_max_rad.is_finite()
                && (0.0..=std::f64::consts::PI).contains(&self.start_yaw_max_rad),
            "must be in [0, pi]",
        )?;
        check(
            "max_time_s",
            self.max_time_s,
            self.max_time_s.is_finite() && self.max_time_s > 0.0,
            "must be finite and > 0",
        )
    }
}

/// Draws the `cfg.trials` start poses from the documented distribution (module docs): position
/// area-uniform in the disc of radius `start_radius_m` around the origin, heading uniform in
/// `+-start_yaw_max_rad`, all from one `ChaCha8Rng::seed_from_u64(cfg.seed)` in trial order.
pub fn draw_starts(cfg: &AblationConfig) -> Vec<Pose2> {
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    (0..cfg.trials)
        .map(|_| {
            let r_m = cfg.start_radius_m * rng.r#gen::<f64>().sqrt();
            let phi_rad = rng.gen_range(0.0..std::f64::consts::TAU);
            let yaw_rad = if cfg.start_yaw_max_rad > 0.0 {
                rng.gen_range(-cfg.start_yaw_max_rad..=cfg.start_yaw_max_rad)
            } else {
                0.0
            };
            Pose2 {
                x_m: r_m * phi_rad.cos(),
                y_m: r_m * phi_rad.sin(),
                yaw_rad,
            }
        })
        .collect()
}

/// One walking trial of the ablation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AblationTrial {
    /// Index of the start pose, 0-based (the same index in both conditions is the same start).
    pub index: usize,
    /// Measured start base pose `[x (m), y (m), yaw (rad)]`.
    pub start: [f64; 3],
    /// Final base pose `[x (m), y (m), yaw (rad)]`.
    pub final_pose: [f64; 3],
    /// Planar distance of the final base position to the target, m.
    pub error_m: f64,
    /// Final heading minus the target heading, wrapped to (-pi, pi], rad.
    pub error_yaw_rad: f64,
    /// Simulated time until the robot stood at the goal, or the whole trial, s.
    pub time_s: f64,
    /// Whether the controller reported the goal reached and the robot stood there.
    pub reached: bool,
    /// Whether the robot fell.
    pub fell: bool,
    /// Steps taken.
    pub steps: usize,
}

/// Mean, median, 95th percentile and maximum of a sample (linear interpolation between order
/// statistics, numpy's default).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Maximum.
    pub max: f64,
}

impl Summary {
    /// Summary of `values`; `None` when empty or not all finite.
    pub fn of(values: &[f64]) -> Option<Self> {
        let s = sorted_finite(values)?;
        Some(Self {
            mean: s.iter().sum::<f64>() / s.len() as f64,
            median: quantile_sorted(&s, 0.5),
            p95: quantile_sorted(&s, 0.95),
            max: s[s.len() - 1],
        })
    }
}

/// `values` in ascending order; `None` when empty or not all finite.
pub fn sorted_finite(values: &[f64]) -> Option<Vec<f64>> {
    if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mut s = values.to_vec();
    s.sort_by(f64::total_cmp);
    Some(s)
}

/// Statistics of one condition. Errors are taken over the trials that did not fall (a fallen
/// robot's final pose is not a stopping accuracy); `None` when every trial fell.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConditionSummary {
    /// Trials run.
    pub trials: usize,
    /// Trials in which the robot fell.
    pub falls: usize,
    /// Trials in which the goal was reached and the robot stood there.
    pub reached: usize,
    /// Final position error over the trials without a fall, m.
    pub error_m: Option<Summary>,
    /// Absolute final heading error over the trials without a fall, rad.
    pub abs_yaw_error_rad: Option<Summary>,
    /// Simulated time until the robot stood at the goal, over the trials that reached it, s.
    pub time_to_goal_s: Option<Summary>,
}

impl ConditionSummary {
    /// Summary of `trials`.
    pub fn of(trials: &[AblationTrial]) -> Self {
        let standing: Vec<&AblationTrial> = trials.iter().filter(|t| !t.fell).collect();
        let err: Vec<f64> = standing.iter().map(|t| t.error_m).collect();
        let yaw: Vec<f64> = standing.iter().map(|t| t.error_yaw_rad.abs()).collect();
        let reached_t: Vec<f64> = trials
            .iter()
            .filter(|t| t.reached)
            .map(|t| t.time_s)
            .collect();
        Self {
            trials: trials.len(),
            falls: trials.iter().filter(|t| t.fell).count(),
            reached: trials.iter().filter(|t| t.reached).count(),
            error_m: Summary::of(&err),
            abs_yaw_error_rad: Summary::of(&yaw),
            time_to_goal_s: Summary::of(&reached_t),
        }
    }
}

/// All trials of one condition and their statistics.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConditionReport {
    /// The condition.
    pub condition: Condition,
    /// `ControllerSettings::single_step_enabled` in this condition.
    pub single_step_enabled: bool,
    /// Statistics.
    pub summary: ConditionSummary,
    /// Trials in start-index order.
    pub trials: Vec<AblationTrial>,
}

/// The configuration as recorded in the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConfigRecord {
    /// Number of start poses.
    pub trials: usize,
    /// Seed of the start poses.
    pub seed: u64,
    /// Target `[x (m), y (m), yaw (rad)]`.
    pub target: [f64; 3],
    /// Radius of the start disc around the origin, m.
    pub start_radius_m: f64,
    /// Half width of the start heading interval, rad.
    pub start_yaw_max_rad: f64,
    /// Simulated time limit of one trial, s.
    pub max_time_s: f64,
    /// Controller settings (`single_step_enabled` as set per condition below).
    pub controller: ControllerSettings,
}

/// The ablation's outcome (`ablation.json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AblationReport {
    /// What was run.
    pub config: ConfigRecord,
    /// The drawn start poses `[x (m), y (m), yaw (rad)]`, shared by both conditions.
    pub starts: Vec<[f64; 3]>,
    /// One entry per condition, in [`Condition::ALL`] order.
    pub conditions: Vec<ConditionReport>,
}

impl AblationReport {
    /// The report of `condition`.
    pub fn condition(&self, condition: Condition) -> Option<&ConditionReport> {
        self.conditions.iter().find(|c| c.condition == condition)
    }
}

fn pose_array(p: &Pose2) -> [f64; 3] {
    [p.x_m, p.y_m, p.yaw_rad]
}

/// The identity of an ablation trial: its start and its condition.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct AblationKey {
    /// Index of the start pose, 0-based.
    pub index: usize,
    /// Condition.
    pub condition: Condition,
}

impl std::fmt::Display for AblationKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "(start {}, {})", self.index, self.condition)
    }
}

/// One line of an ablation's `results.jsonl`: a trial and its condition.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AblationRecord {
    /// Condition of the trial.
    pub condition: Condition,
    /// The trial.
    #[serde(flatten)]
    pub trial: AblationTrial,
}

impl Keyed for AblationRecord {
    type Key = AblationKey;
    fn key(&self) -> AblationKey {
        AblationKey {
            index: self.trial.index,
            condition: self.condition,
        }
    }
}

impl AblationConfig {
    /// Every trial in batch order: start index, then condition ([`Condition::ALL`] order).
    pub fn trial_keys(&self) -> Vec<AblationKey> {
        (0..self.trials)
            .flat_map(|index| {
                Condition::ALL
                    .iter()
                    .map(move |&condition| AblationKey { index, condition })
            })
            .collect()
    }

    /// The arguments that decide the results (the controller settings are the defaults), as
    /// a results directory's manifest records them; [`AblationConfig::from_args`] reads them.
    pub fn args(&self) -> serde_json::Value {
        serde_json::json!({
            "trials": self.trials,
            "seed": self.seed,
            "target": pose_array(&self.target),
            "start_radius_m": self.start_radius_m,
            "start_yaw_max_rad": self.start_yaw_max_rad,
            "max_time_s": self.max_time_s,
        })
    }

    /// The configuration whose [`AblationConfig::args`] are `args`; `None` when they are not.
    pub fn from_args(args: &serde_json::Value) -> Option<Self> {
        let f = |k: &str| args.get(k).and_then(serde_json::Value::as_f64);
        let t = args.get("target")?.as_array()?;
        let t: Vec<f64> = t.iter().filter_map(serde_json::Value::as_f64).collect();
        let [x_m, y_m, yaw_rad] = <[f64; 3]>::try_from(t).ok()?;
        Some(Self {
            trials: usize::try_from(args.get("trials")?.as_u64()?).ok()?,
            seed: args.get("seed")?.as_u64()?,
            target: Pose2 { x_m, y_m, yaw_rad },
            start_radius_m: f("start_radius_m")?,
            start_yaw_max_rad: f("start_yaw_max_rad")?,
            max_time_s: f("max_time_s")?,
            controller: ControllerSettings::default(),
        })
    }
}

/// Walks trial `key` from its start in `starts` (from [`draw_starts`]).
pub fn run_ablation_trial(
    cfg: &AblationConfig,
    starts: &[Pose2],
    key: AblationKey,
) -> Result<AblationRecord> {
    let AblationKey { index, condition } = key;
    let mut walk = WalkTrialConfig::new(WalkTask::Goal(cfg.target));
    walk.start = Some(starts[index]);
    walk.max_time_s = cfg.max_time_s;
    walk.controller = cfg.controller.clone();
    walk.controller.single_step_enabled = condition.single_step_enabled();
    let r = run_walk_trial(&walk).map_err(|source| Error::Trial {
        index,
        condition,
        source,
    })?;
    Ok(AblationRecord {
        condition,
        trial: AblationTrial {
            index,
            start: r.start_base,
            final_pose: r.final_base,
            error_m: r.error_m,
            error_yaw_rad: r.error_yaw_rad,
            time_s: r.time_s,
            reached: r.reached,
            fell: r.fell,
            steps: r.steps,
        },
    })
}

/// Runs the trials `keys` in parallel, calling `on_done` with each record as it finishes (from
/// worker threads, in completion order); a trial starts only while `keep_going()` is true.
///
/// Errors: [`Error::InvalidSetting`] before any work, else the first [`Error::Trial`].
pub fn run_ablation_trials(
    cfg: &AblationConfig,
    keys: &[AblationKey],
    keep_going: &(dyn Fn() -> bool + Sync),
    on_done: &(dyn Fn(AblationRecord) + Sync),
) -> Result<()> {
    cfg.validate()?;
    let starts = draw_starts(cfg);
    keys.par_iter().with_max_len(1).try_for_each(|&key| {
        if keep_going() {
            on_done(run_ablation_trial(cfg, &starts, key)?);
        }
        Ok(())
    })
}

/// The report of the ablation `cfg` from its records (any order; one per trial of
/// [`AblationConfig::trial_keys`]). `None` when a trial is missing.
pub fn report_from_records(
    cfg: &AblationConfig,
    records: &[AblationRecord],
) -> Option<AblationReport> {
    let by_key: std::collections::BTreeMap<AblationKey, &AblationTrial> =
        records.iter().map(|r| (r.key(), &r.trial)).collect();
    let starts = draw_starts(cfg);
    let conditions = Condition::ALL
        .iter()
        .map(|&condition| {
            let trials: Vec<AblationTrial> = (0..cfg.trials)
                .map(|index| {
                    by_key
                        .get(&AblationKey { index, condition })
                        .map(|t| (*t).clone())
                })
                .collect::<Option<_>>()?;
            Some(ConditionReport {
                condition,
                single_step_enabled: condition.single_step_enabled(),
                summary: ConditionSummary::of(&trials),
                trials,
            })
        })
        .collect::<Option<Vec<_>>>()?;
    Some(AblationReport {
        config: ConfigRecord {
            trials: cfg.trials,
            seed: cfg.seed,
            target: pose_array(&cfg.target),
            start_radius_m: cfg.start_radius_m,
            start_yaw_max_rad: cfg.start_yaw_max_rad,
            max_time_s: cfg.max_time_s,
            controller: cfg.controller.clone(),
        },
        starts: starts.iter().map(pose_array).collect(),
        conditions,
    })
}

/// Runs the ablation: draws the starts ([`draw_starts`]), runs every (start, condition) trial in
/// parallel and summarises each condition. `progress(done, total)` is called after each finished
/// trial (from worker threads; `done` counts finished trials, `total = 2 trials`).
///
/// Errors: [`Error::InvalidSetting`] before any work, [`Error::Trial`] when a trial cannot run.
pub fn run_ablation(
    cfg: &AblationConfig,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<AblationReport> {
    cfg.validate()?;
    let keys = cfg.trial_keys();
    let done = AtomicUsize::new(0);
    let records = std::sync::Mutex::new(Vec::with_capacity(keys.len()));
    run_ablation_trials(cfg, &keys, &|| true, &|r| {
        records.lock().unwrap_or_else(|p| p.into_inner()).push(r);
        progress(done.fetch_add(1, Ordering::Relaxed) + 1, keys.len());
    })?;
    let records = records.into_inner().unwrap_or_else(|p| p.into_inner());
    Ok(report_from_records(cfg, &records).expect("every trial ran"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summaries_interpolate_and_refuse_empty_or_non_finite_samples() {
        let m = Summary::of(&[4.0, 1.0, 3.0, 2.0]).unwrap();
        assert_eq!((m.mean, m.median, m.max), (2.5, 2.5, 4.0));
        assert!(Summary::of(&[]).is_none());
        assert!(Summary::of(&[1.0, f64::NAN]).is_none());
    }

    #[test]
    fn summary_leaves_out_falls() {
        let t = |error_m: f64, fell: bool| AblationTrial {
            index: 0,
            start: [0.0; 3],
            final_pose: [0.0; 3],
            error_m,
            error_yaw_rad: -error_m,
            time_s: 1.0,
            reached: !fell,
            fell,
            steps: 2,
        };
        let s = ConditionSummary::of(&[t(0.01, false), t(0.5, true), t(0.03, false)]);
        assert_eq!((s.trials, s.falls, s.reached), (3, 1, 2));
        let e = s.error_m.unwrap();
        assert!((e.mean - 0.02).abs() < 1e-12 && e.max == 0.03);
        assert_eq!(s.abs_yaw_error_rad.unwrap().max, 0.03);
        assert_eq!(s.time_to_goal_s.unwrap().median, 1.0);
        assert!(ConditionSummary::of(&[t(0.2, true)]).error_m.is_none());
    }

    #[test]
    fn invalid_settings_are_rejected() {
        let mut c = AblationConfig {
            trials: 0,
            ..AblationConfig::default()
        };
        assert!(matches!(
            c.validate(),
            Err(Error::InvalidSetting { name: "trials", .. })
        ));
        c.trials = 3;
        c.max_time_s = f64::NAN;
        assert!(c.validate().is_err());
        c.max_time_s = 5.0;
        c.start_radius_m = -0.1;
        assert!(c.validate().is_err());
        c.start_radius_m = 0.3;
        assert!(c.validate().is_ok());
        assert!(run_ablation(&AblationConfig { trials: 0, ..c }, &|_, _| {}).is_err());
    }
}
