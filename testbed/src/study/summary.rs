//! The study's summaries, built from its records sorted by key: [`StudySummary`]
//! (`summary.json`: the measured outcomes per size and plan, no wall clock, so the same
//! arguments give the same bytes however the trials were run or sharded) and [`TimingSummary`]
//! (`timing.json`: the planner's stage times per size, the paper's Table I beside them).

use super::{StageTimes, TrialKey, TrialRecord};
use crate::ablation::sorted_finite;
use robot::number::quantile_sorted;
use serde::Serialize;
use std::fmt::Write;

/// The paper's Table I (`tab:computetime`): mean computation time of each stage of the MIP
/// pipeline, s, at 10..50 targets (an i9 with a GPU; Shapely and Gurobi): `(targets, IK, OC, TCG,
/// MIP, overall)`.
pub const PAPER_TABLE_I: [(usize, [f64; 5]); 5] = [
    (10, [8.16, 2.52, 0.62, 0.06, 11.36]),
    (20, [13.83, 3.49, 1.09, 0.21, 18.62]),
    (30, [19.45, 3.47, 1.57, 0.77, 25.26]),
    (40, [24.32, 3.96, 2.06, 1.79, 32.13]),
    (50, [30.22, 4.63, 2.51, 10.88, 48.24]),
];

/// Spread of a sample over the seeds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Spread {
    /// Smallest value.
    pub min: f64,
    /// First quartile.
    pub q1: f64,
    /// Median.
    pub median: f64,
    /// Third quartile.
    pub q3: f64,
    /// Largest value.
    pub max: f64,
    /// Mean.
    pub mean: f64,
    /// Sample size.
    pub n: usize,
}

impl Spread {
    /// Spread of `values` (quartiles interpolated linearly); `None` when empty or not all finite.
    pub fn of(values: &[f64]) -> Option<Self> {
        let s = sorted_finite(values)?;
        Some(Self {
            min: s[0],
            q1: quantile_sorted(&s, 0.25),
            median: quantile_sorted(&s, 0.5),
            q3: quantile_sorted(&s, 0.75),
            max: s[s.len() - 1],
            mean: s.iter().sum::<f64>() / s.len() as f64,
            n: s.len(),
        })
    }
}

/// One plan at one size.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlanRow {
    /// Plan method.
    pub plan: String,
    /// Trials (one per seed).
    pub trials: usize,
    /// Trials that could not run (error recorded).
    pub errors: usize,
    /// Trials that completed.
    pub completed: usize,
    /// Trials in which the robot fell.
    pub falls: usize,
    /// Trials stopped by the time limit.
    pub timed_out: usize,
    /// Measured execution (task) time over the completed trials, s.
    pub task_time_s: Option<Spread>,
    /// Measured walking time over the completed trials, s.
    pub walking_s: Option<Spread>,
    /// Measured time at the stances over the completed trials, s.
    pub at_stances_s: Option<Spread>,
    /// Predicted task time over the planned trials, s.
    pub predicted_task_time_s: Option<Spread>,
    /// Stances over the planned trials.
    pub stances: Option<Spread>,
    /// Planned walking distance over the planned trials, m.
    pub path_length_m: Option<Spread>,
    /// Plans proven optimal.
    pub proven_optimal: usize,
    /// Largest relative gap of a plan.
    pub gap_max: Option<f64>,
    /// IK attempts of the region sampling over the planned trials.
    pub ik_attempts: Option<Spread>,
    /// Mean scanner position error over the trials that scanned, m.
    pub scanner_error_mean_m: Option<Spread>,
    /// Largest scanner position error of any trial, m.
    pub scanner_error_max_m: f64,
    /// Ticks with a robot-vehicle contact, summed over the trials.
    pub body_contact_ticks: usize,
}

/// One number of targets.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SizeRow {
    /// Number of targets.
    pub targets: usize,
    /// One row per plan, in the study's plan order.
    pub plans: Vec<PlanRow>,
    /// Median execution time of the MIP plan over that of the naive plan (both over completed
    /// trials; `null` unless both ran).
    pub task_time_ratio_mip_over_naive: Option<f64>,
}

/// `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StudySummary {
    /// The study's arguments (as the manifest records them).
    pub args: serde_json::Value,
    /// Trials summarised.
    pub trials: usize,
    /// Trials that could not run.
    pub errors: usize,
    /// Trials that did not complete (error, fall, time limit, target not scanned).
    pub failed: usize,
    /// One row per size, in the study's order.
    pub sizes: Vec<SizeRow>,
    /// The errors of the trials that could not run, in key order.
    pub trial_errors: Vec<(TrialKey, String)>,
}

/// The study's sizes and plans in output order, from its arguments.
fn layout(args: &serde_json::Value) -> (Vec<usize>, Vec<String>) {
    super::layout_of(args).map_or_else(Default::default, |(sizes, _, plans)| (sizes, plans))
}

fn spread_of(rows: &[&TrialRecord], f: impl Fn(&TrialRecord) -> Option<f64>) -> Option<Spread> {
    let v: Vec<f64> = rows.iter().filter_map(|r| f(r)).collect();
    Spread::of(&v)
}

fn plan_row(plan: &str, rows: &[&TrialRecord]) -> PlanRow {
    let done: Vec<&TrialRecord> = rows.iter().copied().filter(|r| r.completed()).collect();
    let out = |r: &TrialRecord| r.outcome.clone();
    let count = |f: &dyn Fn(&TrialRecord) -> bool| rows.iter().filter(|r| f(r)).count();
    PlanRow {
        plan: plan.to_string(),
        trials: rows.len(),
        errors: count(&|r| r.error.is_some()),
        completed: done.len(),
        falls: count(&|r| r.outcome.as_ref().is_some_and(|o| o.fell)),
        timed_out: count(&|r| r.outcome.as_ref().is_some_and(|o| o.timed_out)),
        task_time_s: spread_of(&done, |r| out(r).map(|o| o.task_time_s)),
        walking_s: spread_of(&done, |r| out(r).map(|o| o.walking_s)),
        at_stances_s: spread_of(&done, |r| out(r).map(|o| o.at_stances_s)),
        predicted_task_time_s: spread_of(rows, |r| {
            r.planner.as_ref().map(|p| p.predicted_task_time_s)
        }),
        stances: spread_of(rows, |r| r.planner.as_ref().map(|p| p.stances as f64)),
        path_length_m: spread_of(rows, |r| r.planner.as_ref().map(|p| p.path_length_m)),
        proven_optimal: count(&|r| r.planner.as_ref().is_some_and(|p| p.proven_optimal)),
        gap_max: rows
            .iter()
            .filter_map(|r| r.planner.as_ref().and_then(|p| p.gap))
            .reduce(f64::max),
        ik_attempts: spread_of(rows, |r| r.planner.as_ref().map(|p| p.ik_attempts as f64)),
        scanner_error_mean_m: spread_of(rows, |r| {
            out(r)
                .filter(|o| o.targets_scanned > 0)
                .map(|o| o.mean_scanner_error_m)
        }),
        scanner_error_max_m: rows
            .iter()
            .filter_map(|r| out(r).map(|o| o.max_scanner_error_m))
            .fold(0.0, f64::max),
        body_contact_ticks: rows
            .iter()
            .filter_map(|r| out(r).map(|o| o.body_contact_ticks))
            .sum(),
    }
}

/// The summary of `records` (any order) of a study with arguments `args`.
pub fn summarise(args: &serde_json::Value, records: &[TrialRecord]) -> StudySummary {
    let mut sorted: Vec<&TrialRecord> = records.iter().collect();
    sorted.sort_by_key(|r| crate::results_log::Keyed::key(*r));
    let (sizes, plans) = layout(args);
    let rows = sizes
        .iter()
        .map(|&n| {
            let plans: Vec<PlanRow> = plans
                .iter()
                .map(|p| {
                    let rs: Vec<&TrialRecord> = sorted
                        .iter()
                        .copied()
                        .filter(|r| r.targets == n && &r.plan == p)
                        .collect();
                    plan_row(p, &rs)
                })
                .collect();
            let median = |name: &str| {
                plans
                    .iter()
                    .find(|r| r.plan == name)
                    .and_then(|r| r.task_time_s)
                    .map(|s| s.median)
            };
            SizeRow {
                targets: n,
                task_time_ratio_mip_over_naive: match (median("mip"), median("naive")) {
                    (Some(m), Some(v)) if v > 0.0 => Some(m / v),
                    _ => None,
                },
                plans,
            }
        })
        .collect();
    StudySummary {
        args: args.clone(),
        trials: sorted.len(),
        errors: sorted.iter().filter(|r| r.error.is_some()).count(),
        failed: sorted.iter().filter(|r| !r.completed()).count(),
        sizes: rows,
        trial_errors: sorted
            .iter()
            .filter_map(|r| {
                r.error
                    .clone()
                    .map(|e| (crate::results_log::Keyed::key(*r), e))
            })
            .collect(),
    }
}

/// The planner's stage times of one plan at one size, over the seeds, s.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StageRow {
    /// Number of targets.
    pub targets: usize,
    /// Plan method.
    pub plan: String,
    /// IK sampling.
    pub ik_s: Option<Spread>,
    /// Overlap calculation.
    pub overlap_s: Option<Spread>,
    /// Tolerance circle generation.
    pub circles_s: Option<Spread>,
    /// Selection (MIP).
    pub mip_s: Option<Spread>,
    /// Whole planner run.
    pub overall_s: Option<Spread>,
    /// Wall time of the whole trial (plan and simulation).
    pub trial_wall_s: Option<Spread>,
    /// The paper's mean times at this size (MIP plan only): IK, OC, TCG, MIP, overall.
    pub paper_mean_s: Option<[f64; 5]>,
}

/// `timing.json`: wall-clock figures, which differ from run to run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TimingSummary {
    /// Everything here is wall clock.
    pub timing: Vec<StageRow>,
}

/// The stage times of `records` per size and plan, in the study's order.
pub fn timing(args: &serde_json::Value, records: &[TrialRecord]) -> TimingSummary {
    let (sizes, plans) = layout(args);
    let mut out = Vec::new();
    for &n in &sizes {
        for p in &plans {
            let rs: Vec<&TrialRecord> = records
                .iter()
                .filter(|r| r.targets == n && &r.plan == p)
                .collect();
            let stage =
                |f: fn(&StageTimes) -> f64| spread_of(&rs, |r| r.timing.planning.as_ref().map(f));
            out.push(StageRow {
                targets: n,
                plan: p.clone(),
                ik_s: stage(|s| s.ik_s),
                overlap_s: stage(|s| s.overlap_s),
                circles_s: stage(|s| s.circles_s),
                mip_s: stage(|s| s.mip_s),
                overall_s: stage(|s| s.overall_s),
                trial_wall_s: spread_of(&rs, |r| Some(r.timing.wall_s)),
                paper_mean_s: (p == "mip")
                    .then(|| PAPER_TABLE_I.iter().find(|(t, _)| *t == n).map(|(_, v)| *v))
                    .flatten(),
            });
        }
    }
    TimingSummary { timing: out }
}

fn cell(s: Option<Spread>, f: impl Fn(Spread) -> f64, digits: usize) -> String {
    s.map_or_else(|| "-".to_string(), |s| format!("{:.digits$}", f(s)))
}

/// Table I, ours beside the paper's: per size, the MIP plan's mean and median stage times.
pub fn table_i(t: &TimingSummary) -> String {
    let mut s = String::from(
        "Table I: planning time per stage, s (MIP plan; ours: mean / median over seeds; paper: mean, i9 + GPU)\n",
    );
    let _ = writeln!(
        s,
        "{:>7}  {:>15} {:>15} {:>15} {:>15} {:>15}   paper: {:>6} {:>6} {:>6} {:>6} {:>7}",
        "targets", "IK", "OC", "TCG", "MIP", "overall", "IK", "OC", "TCG", "MIP", "overall"
    );
    for r in t.timing.iter().filter(|r| r.plan == "mip") {
        let mm = |x: Option<Spread>| {
            format!("{} / {}", cell(x, |s| s.mean, 3), cell(x, |s| s.median, 3))
        };
        let paper = r.paper_mean_s.map_or_else(
            || format!("{:>38}", "-"),
            |p| {
                format!(
                    "{:>6.2} {:>6.2} {:>6.2} {:>6.2} {:>7.2}",
                    p[0], p[1], p[2], p[3], p[4]
                )
            },
        );
        let _ = writeln!(
            s,
            "{:>7}  {:>15} {:>15} {:>15} {:>15} {:>15}   paper: {paper}",
            r.targets,
            mm(r.ik_s),
            mm(r.overlap_s),
            mm(r.circles_s),
            mm(r.mip_s),
            mm(r.overall_s)
        );
    }
    s
}

/// The execution-time table: per size and plan, the median (and range) of the measured task
/// time over the completed trials, and the ratio of the MIP's median to the naive plan's.
pub fn execution_table(sum: &StudySummary) -> String {
    let mut s = String::from(
        "Execution time, s (simulated task time over completed trials: median [min-max], completed/trials)\n",
    );
    let plans: Vec<String> = sum
        .sizes
        .first()
        .map(|r| r.plans.iter().map(|p| p.plan.clone()).collect())
        .unwrap_or_default();
    let _ = write!(s, "{:>7}", "targets");
    for p in &plans {
        let _ = write!(s, "  {p:>28}");
    }
    let _ = writeln!(s, "  {:>9}", "MIP/naive");
    for r in &sum.sizes {
        let _ = write!(s, "{:>7}", r.targets);
        for p in &r.plans {
            let t = p.task_time_s.map_or_else(
                || "-".to_string(),
                |t| format!("{:.1} [{:.1}-{:.1}]", t.median, t.min, t.max),
            );
            let _ = write!(s, "  {:>28}", format!("{t} {}/{}", p.completed, p.trials));
        }
        let ratio = r
            .task_time_ratio_mip_over_naive
            .map_or_else(|| "-".to_string(), |x| format!("{x:.3}"));
        let _ = writeln!(s, "  {ratio:>9}");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::{OutcomeRecord, TrialTiming};

    fn rec(targets: usize, seed: u64, plan: &str, task_s: f64, wall_s: f64) -> TrialRecord {
        TrialRecord {
            targets,
            seed,
            plan: plan.into(),
            error: None,
            planner: None,
            outcome: Some(OutcomeRecord {
                completed: true,
                task_time_s: task_s,
                walking_s: task_s / 2.0,
                at_stances_s: task_s / 2.0,
                fell: false,
                fall_t_s: None,
                timed_out: false,
                targets_scanned: targets,
                mean_scanner_error_m: 0.001,
                max_scanner_error_m: 0.002,
                body_contact_ticks: 0,
                route_deviation_max_m: 0.1,
                steps: 10,
                mpc_failures: 0,
            }),
            timing: TrialTiming {
                wall_s,
                ..TrialTiming::default()
            },
        }
    }

    #[test]
    fn the_summary_ignores_order_and_timing() {
        let args = serde_json::json!({"targets": [2, 3], "seeds": 2, "plans": ["mip", "naive"]});
        let mut a = vec![
            rec(2, 0, "mip", 10.0, 1.0),
            rec(2, 1, "mip", 14.0, 2.0),
            rec(2, 0, "naive", 20.0, 3.0),
            rec(2, 1, "naive", 30.0, 4.0),
            rec(3, 0, "mip", 12.0, 5.0),
        ];
        let s1 = serde_json::to_string(&summarise(&args, &a)).unwrap();
        a.reverse();
        for r in &mut a {
            r.timing.wall_s *= 3.0;
        }
        let s2 = serde_json::to_string(&summarise(&args, &a)).unwrap();
        assert_eq!(s1, s2);
        let sum = summarise(&args, &a);
        assert_eq!(sum.sizes[0].plans[0].task_time_s.unwrap().median, 12.0);
        assert_eq!(
            sum.sizes[0].task_time_ratio_mip_over_naive,
            Some(12.0 / 25.0)
        );
        assert_eq!(sum.sizes[1].task_time_ratio_mip_over_naive, None);
        assert!(execution_table(&sum).contains("0.480"));
        let t = timing(&args, &a);
        assert_eq!(t.timing.len(), 4);
        assert!(t.timing[0].paper_mean_s.is_none());
    }
}
