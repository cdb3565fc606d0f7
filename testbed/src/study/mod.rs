//! The paper's time-versus-targets experiment (section V.C.1, figure `fig:time_plot` and
//! Table I `tab:computetime`) as a batch of trials: for every number of targets and every seed, a
//! random target set around the vehicle ([`scenario::random::generate`]), planned and
//! walked with each plan method (by default the MIP and the naive baseline).
//!
//! # Trials
//!
//! A trial is keyed by `(targets, seed, plan)` ([`TrialKey`]); the batch's order is size, then
//! seed, then plan, as given ([`StudyConfig::trials`]), and shards take every `N`-th trial of it
//! ([`crate::shard`]). The target set of `(n, s)` is `random::generate(template, n, s)`: sets of
//! different sizes with the same seed share their first targets (the generator draws them in
//! order), so a seed's curve against the number of targets adds targets to one set. The trial's
//! own seed (start jitter, arm IK restarts) is `s` too.
//!
//! # Records and determinism
//!
//! Each finished trial is one [`TrialRecord`]: the plan's counts, the trial's outcome (task time,
//! falls, contacts, scanner errors) and, in its `timing` object only, wall-clock times (the
//! planner's stage times, the trial's wall time). Everything outside `timing` is a function of
//! the arguments: trials are deterministic (the planner, the controller and the simulator take
//! every random choice from the seed), so the summary ([`summary`]) and the figure ([`svg`]),
//! built from the records sorted by key without their timing, are the same bytes whichever
//! order the parallel trials finish in, and however the batch was sharded. One exception: a MIP
//! stopped by its time limit (`planner.mip_time_limit_s`, 30 s) depends on the machine's speed.

pub mod summary;
pub mod svg;

use crate::inspection::{InspectionTrialConfig, execute_trial, plan_trial};
use crate::results_log::Keyed;
use planner::Method;
use rayon::prelude::*;
use scenario::{Scenario, random};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::time::Instant;

/// Most trials of one study.
pub const MAX_STUDY_TRIALS: usize = 100_000;
/// Most seeds per size.
pub const MAX_SEEDS: u64 = 10_000;

/// Why a study cannot run.
#[derive(Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum StudyError {
    /// An argument is out of range.
    #[error("--{flag}: {problem}")]
    Argument {
        /// The command-line flag.
        flag: &'static str,
        /// What is wrong and how to fix it.
        problem: String,
    },
}

/// What a study runs.
#[derive(Clone, Debug)]
pub struct StudyConfig {
    /// The vehicle scenario whose body, robot and settings every target set keeps.
    pub template: Scenario,
    /// FNV-1a hash of the vehicle file's bytes (hex), recorded so that results of another
    /// vehicle file are not mixed in.
    pub vehicle_fnv1a: String,
    /// Numbers of targets, in output order.
    pub sizes: Vec<usize>,
    /// Seeds per size: `0..seeds`.
    pub seeds: u64,
    /// Plan methods, in output order.
    pub plans: Vec<Method>,
    /// Simulated time limit of each trial, s.
    pub max_time_s: f64,
}

/// The identity of a trial within its study.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct TrialKey {
    /// Number of targets.
    pub targets: usize,
    /// Seed of the target set and of the trial.
    pub seed: u64,
    /// Plan method (`mip`, `naive`, `heuristic`, `mip-mtz`).
    pub plan: String,
}

impl fmt::Display for TrialKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "({} targets, seed {}, {})",
            self.targets, self.seed, self.plan
        )
    }
}

/// FNV-1a (64 bit) of `bytes`, as 16 hex digits: a stable fingerprint of an input file.
pub fn fnv1a_hex(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

impl StudyConfig {
    /// Checks every argument's range.
    pub fn validate(&self) -> Result<(), StudyError> {
        let bad = |flag, problem: String| Err(StudyError::Argument { flag, problem });
        let max = planner::budget::MAX_TARGETS;
        if self.sizes.is_empty() {
            return bad(
                "targets",
                "give at least one number of targets, e.g. --targets 10,20".into(),
            );
        }
        if let Some(n) = self.sizes.iter().find(|&&n| n == 0 || n > max) {
            return bad(
                "targets",
                format!("{n} targets: each size must be in 1..={max}"),
            );
        }
        let mut sorted = self.sizes.clone();
        sorted.sort_unstable();
        if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
            return bad(
                "targets",
                format!("{} is given twice: give each size once", w[0]),
            );
        }
        if self.seeds == 0 || self.seeds > MAX_SEEDS {
            return bad(
                "seeds",
                format!("{}: must be in 1..={MAX_SEEDS}", self.seeds),
            );
        }
        if self.plans.is_empty() {
            return bad(
                "plans",
                "give at least one plan, e.g. --plans mip,naive".into(),
            );
        }
        for (i, p) in self.plans.iter().enumerate() {
            if self.plans[..i].contains(p) {
                return bad("plans", format!("{} is given twice", p.name()));
            }
        }
        let total = self.total_trials();
        if total > MAX_STUDY_TRIALS {
            return bad(
                "seeds",
                format!(
                    "{total} trials is more than the limit of {MAX_STUDY_TRIALS}: use fewer sizes or seeds"
                ),
            );
        }
        if !(self.max_time_s.is_finite() && self.max_time_s > 0.0) {
            return bad(
                "max-time",
                "must be a positive number of simulated seconds".into(),
            );
        }
        Ok(())
    }

    /// Number of trials of the whole study.
    pub fn total_trials(&self) -> usize {
        self.sizes
            .len()
            .saturating_mul(self.seeds as usize)
            .saturating_mul(self.plans.len())
    }

    /// Every trial of the study in batch order: size (as given), seed, plan (as given).
    pub fn trials(&self) -> Vec<TrialKey> {
        let plans: Vec<String> = self.plans.iter().map(|m| m.name().to_string()).collect();
        batch_keys(&self.sizes, self.seeds, &plans)
    }

    /// The arguments that decide the results, as the results directory's manifest records them.
    pub fn args(&self) -> serde_json::Value {
        serde_json::json!({
            "targets": self.sizes,
            "seeds": self.seeds,
            "plans": self.plans.iter().map(|m| m.name()).collect::<Vec<_>>(),
            "vehicle": self.template.vehicle.name,
            "vehicle_fnv1a": self.vehicle_fnv1a,
            "max_time_s": self.max_time_s,
        })
    }

    fn method(&self, name: &str) -> Option<Method> {
        self.plans.iter().copied().find(|m| m.name() == name)
    }
}

/// The trials of sizes x seeds x plans in batch order: size, seed, plan, each as given.
pub fn batch_keys(sizes: &[usize], seeds: u64, plans: &[String]) -> Vec<TrialKey> {
    let mut out = Vec::new();
    for &targets in sizes {
        for seed in 0..seeds {
            for plan in plans {
                out.push(TrialKey {
                    targets,
                    seed,
                    plan: plan.clone(),
                });
            }
        }
    }
    out
}

/// The study's sizes, seed count and plans from its recorded arguments
/// ([`StudyConfig::args`]); `None` when they are not such arguments.
pub fn layout_of(args: &serde_json::Value) -> Option<(Vec<usize>, u64, Vec<String>)> {
    let sizes = args
        .get("targets")?
        .as_array()?
        .iter()
        .map(|v| v.as_u64().and_then(|n| usize::try_from(n).ok()))
        .collect::<Option<Vec<usize>>>()?;
    let seeds = args.get("seeds")?.as_u64()?;
    let plans = args
        .get("plans")?
        .as_array()?
        .iter()
        .map(|v| v.as_str().map(str::to_string))
        .collect::<Option<Vec<String>>>()?;
    Some((sizes, seeds, plans))
}

/// The plan's counts (no wall-clock here: see [`TrialTiming`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanRecord {
    /// Stances of the plan.
    pub stances: usize,
    /// The planner's objective, s (`null` when not finite).
    pub objective_s: Option<f64>,
    /// Relative optimality gap (`null` when not finite).
    pub gap: Option<f64>,
    /// Whether the optimum was proven.
    pub proven_optimal: bool,
    /// Planned walking distance, m.
    pub path_length_m: f64,
    /// The route's predicted task time, s.
    pub predicted_task_time_s: f64,
    /// IK attempts of the region sampling.
    pub ik_attempts: usize,
    /// Feasible cells over all regions.
    pub cells_feasible: usize,
    /// Pieces of the arrangement.
    pub pieces: usize,
    /// Candidate stances.
    pub candidates: usize,
    /// MIP solves (sub-tour cut rounds).
    pub mip_solves: usize,
    /// Targets planned without the reach margin.
    pub targets_without_margin: usize,
}

/// What the trial measured in simulation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OutcomeRecord {
    /// Every target scanned and the end reached without a fall, within the time limit.
    pub completed: bool,
    /// Simulated task time (to the end pose, or to the stop), s.
    pub task_time_s: f64,
    /// Measured time walking, s.
    pub walking_s: f64,
    /// Measured time at the stances, s.
    pub at_stances_s: f64,
    /// Whether the robot fell.
    pub fell: bool,
    /// Simulated time of the fall, s.
    pub fall_t_s: Option<f64>,
    /// Whether the time limit stopped the trial.
    pub timed_out: bool,
    /// Targets scanned.
    pub targets_scanned: usize,
    /// Mean scanner position error over scanned targets, m.
    pub mean_scanner_error_m: f64,
    /// Largest scanner position error, m.
    pub max_scanner_error_m: f64,
    /// Ticks with a robot-vehicle contact.
    pub body_contact_ticks: usize,
    /// Largest distance of the base from the route, m.
    pub route_deviation_max_m: f64,
    /// Steps taken.
    pub steps: usize,
    /// MPC solves that failed.
    pub mpc_failures: usize,
}

/// The planner's stage times, s (wall clock).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StageTimes {
    /// IK sampling.
    pub ik_s: f64,
    /// Overlap calculation (arrangement).
    pub overlap_s: f64,
    /// Tolerance circle generation.
    pub circles_s: f64,
    /// Selection (MIP or other method).
    pub mip_s: f64,
    /// Whole planner run.
    pub overall_s: f64,
}

/// Every wall-clock figure of a trial: they vary from run to run and machine to machine.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TrialTiming {
    /// The planner's stage times (absent when the planner failed).
    pub planning: Option<StageTimes>,
    /// Wall time of the whole trial (target set, plan, simulation), s.
    pub wall_s: f64,
    /// Simulated time over wall time of the simulation loop.
    pub real_time_factor: Option<f64>,
}

/// One line of `results.jsonl`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrialRecord {
    /// Number of targets.
    pub targets: usize,
    /// Seed.
    pub seed: u64,
    /// Plan method.
    pub plan: String,
    /// Why the trial could not run (target set, planner or simulator setup), if it could not.
    pub error: Option<String>,
    /// The plan (absent when planning failed).
    pub planner: Option<PlanRecord>,
    /// The simulated trial (absent when it could not run).
    pub outcome: Option<OutcomeRecord>,
    /// Wall-clock times.
    pub timing: TrialTiming,
}

impl Keyed for TrialRecord {
    type Key = TrialKey;
    fn key(&self) -> TrialKey {
        TrialKey {
            targets: self.targets,
            seed: self.seed,
            plan: self.plan.clone(),
        }
    }
}

impl TrialRecord {
    /// Whether the trial ran to completion (no error, no fall, every target, the end reached).
    pub fn completed(&self) -> bool {
        self.outcome.as_ref().is_some_and(|o| o.completed)
    }
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// Runs one trial of the study: generates its target set, plans it and walks the plan.
/// Every failure is recorded in the returned record (a study goes on past a failed trial).
pub fn run_trial(cfg: &StudyConfig, key: &TrialKey) -> TrialRecord {
    let wall = Instant::now();
    let mut rec = TrialRecord {
        targets: key.targets,
        seed: key.seed,
        plan: key.plan.clone(),
        error: None,
        planner: None,
        outcome: None,
        timing: TrialTiming::default(),
    };
    let Some(method) = cfg.method(&key.plan) else {
        rec.error = Some(format!("plan `{}` is not one of this study's", key.plan));
        return rec;
    };
    let scenario = match random::generate(&cfg.template, key.targets, key.seed) {
        Ok(s) => s,
        Err(e) => {
            rec.error = Some(format!("random target set: {e}"));
            return rec;
        }
    };
    let mut trial = InspectionTrialConfig::new(scenario, method);
    trial.seed = key.seed;
    trial.max_time_s = cfg.max_time_s;
    let planned = match plan_trial(&trial) {
        Ok(p) => p,
        Err(e) => {
            rec.error = Some(e.to_string());
            rec.timing.wall_s = wall.elapsed().as_secs_f64();
            return rec;
        }
    };
    let (plan, st) = (&planned.plan, &planned.plan.stats);
    rec.planner = Some(PlanRecord {
        stances: plan.stances.stances.len(),
        objective_s: finite(plan.objective),
        gap: finite(plan.gap),
        proven_optimal: plan.proven_optimal,
        path_length_m: plan.path_length_m,
        predicted_task_time_s: plan.route.predicted_task_time_s,
        ik_attempts: st.sampling.ik_attempts,
        cells_feasible: st.sampling.cells_feasible,
        pieces: st.pieces,
        candidates: st.candidates,
        mip_solves: st.mip_solves,
        targets_without_margin: st.targets_without_margin,
    });
    rec.timing.planning = Some(StageTimes {
        ik_s: st.ik_s,
        overlap_s: st.overlap_s,
        circles_s: st.circles_s,
        mip_s: st.mip_s,
        overall_s: st.overall_s,
    });
    match execute_trial(&trial, &planned, &|_| {}, wall) {
        Ok(r) => {
            rec.outcome = Some(OutcomeRecord {
                completed: r.completed,
                task_time_s: r.task_time_s,
                walking_s: r.walking_s(),
                at_stances_s: r.at_stances_s(),
                fell: r.fell,
                fall_t_s: r.fall.as_ref().map(|f| f.t_s),
                timed_out: r.timed_out,
                targets_scanned: r.targets_scanned,
                mean_scanner_error_m: r.mean_position_error_m(),
                max_scanner_error_m: r.max_position_error_m(),
                body_contact_ticks: r.body_contacts.ticks,
                route_deviation_max_m: r.route_deviation_max_m,
                steps: r.steps,
                mpc_failures: r.mpc.failures,
            });
            rec.timing.real_time_factor = finite(r.real_time_factor);
        }
        Err(e) => rec.error = Some(e.to_string()),
    }
    rec.timing.wall_s = wall.elapsed().as_secs_f64();
    rec
}

/// Runs `keys` in parallel (rayon; the largest target sets first, so that the last trials
/// running are short), calling `on_done` with each record as its trial finishes (from worker
/// threads, in completion order). A trial starts only while `keep_going()` is true.
pub fn run_trials(
    cfg: &StudyConfig,
    keys: &[TrialKey],
    keep_going: &(dyn Fn() -> bool + Sync),
    on_done: &(dyn Fn(TrialRecord) + Sync),
) {
    let mut order: Vec<&TrialKey> = keys.iter().collect();
    order.sort_by(|a, b| b.targets.cmp(&a.targets).then_with(|| a.cmp(b)));
    order.into_par_iter().with_max_len(1).for_each(|key| {
        if keep_going() {
            on_done(run_trial(cfg, key));
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config() -> StudyConfig {
        StudyConfig {
            template: Scenario::load(scenario::sedan_dts14_path()).unwrap(),
            vehicle_fnv1a: fnv1a_hex(b""),
            sizes: vec![10, 20],
            seeds: 3,
            plans: vec![Method::Mip, Method::Naive],
            max_time_s: 600.0,
        }
    }

    #[test]
    fn trials_come_in_batch_order_and_bad_arguments_are_named() {
        let c = config();
        assert!(c.validate().is_ok());
        let t = c.trials();
        assert_eq!(t.len(), 12);
        assert_eq!(t[1].to_string(), "(10 targets, seed 0, naive)");
        assert_eq!(
            (t[6].targets, t[6].seed, t[6].plan.as_str()),
            (20, 0, "mip")
        );
        let flag = |c: &StudyConfig| match c.validate() {
            Err(StudyError::Argument { flag, .. }) => flag,
            Ok(()) => "ok",
        };
        assert_eq!(
            flag(&StudyConfig {
                sizes: vec![0],
                ..config()
            }),
            "targets"
        );
        assert_eq!(
            flag(&StudyConfig {
                sizes: vec![],
                ..config()
            }),
            "targets"
        );
        assert_eq!(
            flag(&StudyConfig {
                sizes: vec![5, 5],
                ..config()
            }),
            "targets"
        );
        assert_eq!(
            flag(&StudyConfig {
                seeds: 0,
                ..config()
            }),
            "seeds"
        );
        assert_eq!(
            flag(&StudyConfig {
                plans: vec![Method::Mip, Method::Mip],
                ..config()
            }),
            "plans"
        );
        assert_eq!(
            flag(&StudyConfig {
                max_time_s: f64::NAN,
                ..config()
            }),
            "max-time"
        );
    }

    #[test]
    fn fnv1a_matches_its_reference_values() {
        assert_eq!(fnv1a_hex(b""), "cbf29ce484222325");
        assert_eq!(fnv1a_hex(b"a"), "af63dc4c8601ec8c");
    }
}
