//! A sweep's report (`sweep.json`): every trial, and per cell the share that passed and the
//! statistics of its error (the final goal error of the goal walks, or for a command cell the
//! largest per-axis tracking error), over the trials that did not fall. The report is a function
//! of the records (sorted by key) but for its `timing` object, so the same records give the
//! same bytes. Also the `--require CELL=RATE` checks and the table printed after a sweep.

use super::{Cell, Family, SweepError, SweepRecord, SweepTrial, TrialTask, matches, name_list};
use robot::number::quantile_sorted;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write;

/// Statistics of one cell.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CellSummary {
    /// Cell name.
    pub cell: String,
    /// What it varies.
    pub family: Family,
    /// The command `[vx (m/s), vy (m/s), yaw rate (rad/s)]` of a command cell.
    pub command: Option<[f64; 3]>,
    /// Trials of the cell.
    pub trials: usize,
    /// Trials that passed.
    pub passed: usize,
    /// Trials in which the robot fell.
    pub falls: usize,
    /// Trials that could not run.
    pub errors: usize,
    /// `passed / trials` (the survival rate; 0 for an empty cell).
    pub survival_rate: f64,
    /// What the error statistics measure: `goal_error_m` (final distance to the goal of the
    /// goal walks, m), `tracking_error` (largest per-axis |mean velocity - command|, m/s or
    /// rad/s) or `scanner_error_max_m` (a scan hold's largest scanner position error over the
    /// dwell, on the true pose, m).
    pub error_metric: &'static str,
    /// Median error over the trials that did not fall (`null` when none).
    pub error_median: Option<f64>,
    /// Largest error over the trials that did not fall (`null` when none).
    pub error_max: Option<f64>,
}

/// Wall-clock figures of the sweep's trials (the only part of the report that varies from run
/// to run).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReportTiming {
    /// Sum of the trials' wall times, s.
    pub trial_wall_s_total: f64,
    /// Longest trial wall time, s.
    pub trial_wall_s_max: f64,
}

/// The sweep's report (`sweep.json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepReport {
    /// The arguments that decided the results.
    pub config: serde_json::Value,
    /// The gait cycle the push phases are fractions of, s.
    pub gait_period_s: f64,
    /// Trials in all.
    pub trials: usize,
    /// Trials that passed.
    pub passed: usize,
    /// One entry per cell, in the suite's order.
    pub cells: Vec<CellSummary>,
    /// Every trial, cell by cell in the suite's order, then by index.
    pub records: Vec<SweepTrial>,
    /// Wall-clock figures.
    pub timing: ReportTiming,
}

impl SweepReport {
    /// The summary of cell `name`.
    pub fn cell(&self, name: &str) -> Option<&CellSummary> {
        self.cells.iter().find(|c| c.cell == name)
    }
}

fn median_and_max(values: &[f64]) -> (Option<f64>, Option<f64>) {
    let mut s: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if s.is_empty() {
        return (None, None);
    }
    s.sort_by(f64::total_cmp);
    (Some(quantile_sorted(&s, 0.5)), Some(s[s.len() - 1]))
}

/// The summary of `cell` from its trials.
pub fn summarise_cell(cell: &Cell, trials: &[&SweepTrial]) -> CellSummary {
    let command = cell.trials.first().and_then(|t| match t.task {
        TrialTask::Command(c) => Some(c),
        _ => None,
    });
    let standing = trials
        .iter()
        .filter_map(|t| t.outcome.as_ref())
        .filter(|o| !o.fell);
    let error_metric = match (cell.family, command) {
        (Family::Sensing, _) => "scanner_error_max_m",
        (_, Some(_)) => "tracking_error",
        (_, None) => "goal_error_m",
    };
    let errors: Vec<f64> = match error_metric {
        "scanner_error_max_m" => standing.filter_map(|o| o.scanner_error_max_m).collect(),
        "tracking_error" => standing
            .filter_map(|o| o.tracking_error)
            .map(|e| e.iter().fold(0.0, |m: f64, x| m.max(x.abs())))
            .collect(),
        _ => standing.filter_map(|o| o.goal_error_m).collect(),
    };
    let (error_median, error_max) = median_and_max(&errors);
    let passed = trials.iter().filter(|t| t.passed()).count();
    CellSummary {
        cell: cell.name.clone(),
        family: cell.family,
        command,
        trials: trials.len(),
        passed,
        falls: trials
            .iter()
            .filter(|t| t.outcome.as_ref().is_some_and(|o| o.fell))
            .count(),
        errors: trials.iter().filter(|t| t.outcome.is_none()).count(),
        survival_rate: if trials.is_empty() {
            0.0
        } else {
            passed as f64 / trials.len() as f64
        },
        error_metric,
        error_median,
        error_max,
    }
}

/// The report of the sweep of `cells` (recorded arguments `config`, gait cycle
/// `gait_period_s`) from its records, any order; a record of no cell is left out. `None`
/// when a trial of a cell is missing.
pub fn report_from_records(
    config: &serde_json::Value,
    gait_period_s: f64,
    cells: &[Cell],
    records: &[SweepRecord],
) -> Option<SweepReport> {
    let by_key: BTreeMap<(&str, usize), &SweepRecord> = records
        .iter()
        .map(|r| ((r.trial.cell.as_str(), r.trial.index), r))
        .collect();
    let mut summaries = Vec::with_capacity(cells.len());
    let mut rows = Vec::new();
    let mut timing = ReportTiming {
        trial_wall_s_total: 0.0,
        trial_wall_s_max: 0.0,
    };
    for cell in cells {
        let recs: Vec<&SweepRecord> = cell
            .trials
            .iter()
            .map(|t| by_key.get(&(cell.name.as_str(), t.index)).copied())
            .collect::<Option<_>>()?;
        for r in &recs {
            timing.trial_wall_s_total += r.timing.wall_s;
            timing.trial_wall_s_max = timing.trial_wall_s_max.max(r.timing.wall_s);
        }
        let trials: Vec<&SweepTrial> = recs.iter().map(|r| &r.trial).collect();
        summaries.push(summarise_cell(cell, &trials));
        rows.extend(trials.into_iter().cloned());
    }
    Some(SweepReport {
        config: config.clone(),
        gait_period_s,
        trials: rows.len(),
        passed: rows.iter().filter(|t| t.passed()).count(),
        cells: summaries,
        records: rows,
        timing,
    })
}

/// A `--require CELL=RATE`: every cell matching `pattern` must pass at least `rate` of its
/// trials.
#[derive(Clone, Debug, PartialEq)]
pub struct Requirement {
    /// Cell name or prefix pattern (trailing `*`).
    pub pattern: String,
    /// Least survival rate, in [0, 1].
    pub rate: f64,
}

fn require_error(problem: String) -> SweepError {
    SweepError::Argument {
        flag: "require",
        problem,
    }
}

/// Parses `CELL=RATE` (the rate after the last `=`, so `friction=0.4=0.9` is cell
/// `friction=0.4` at 0.9) and checks that the pattern matches a cell of `cells`.
///
/// Errors: [`SweepError::Argument`] (`require`) for a malformed value, a rate outside [0, 1],
/// or a cell that is not among `cells` (listing them).
pub fn parse_requirement(s: &str, cells: &[Cell]) -> Result<Requirement, SweepError> {
    let (pattern, rate) = s.rsplit_once('=').ok_or_else(|| {
        require_error(format!(
            "`{s}`: expected CELL=RATE, e.g. --require friction=0.4=0.9"
        ))
    })?;
    let rate: f64 = rate.trim().parse().map_err(|_| {
        require_error(format!(
            "`{s}`: the rate `{rate}` is not a number in [0, 1]"
        ))
    })?;
    if !(0.0..=1.0).contains(&rate) {
        return Err(require_error(format!(
            "`{s}`: the rate {rate} is outside [0, 1]"
        )));
    }
    if !cells.iter().any(|c| matches(pattern, &c.name)) {
        return Err(require_error(format!(
            "`{pattern}` is not a cell of this sweep; the cells are: {}",
            name_list(cells)
        )));
    }
    Ok(Requirement {
        pattern: pattern.to_string(),
        rate,
    })
}

/// A cell below its required survival rate.
#[derive(Clone, Debug, PartialEq)]
pub struct Shortfall {
    /// Cell name.
    pub cell: String,
    /// Its survival rate.
    pub rate: f64,
    /// The required rate.
    pub required: f64,
}

/// The cells of `report` below a rate `requirements` require, in report order.
pub fn shortfalls(report: &SweepReport, requirements: &[Requirement]) -> Vec<Shortfall> {
    let mut out = Vec::new();
    for c in &report.cells {
        let required = requirements
            .iter()
            .filter(|r| matches(&r.pattern, &c.cell))
            .map(|r| r.rate)
            .fold(f64::NEG_INFINITY, f64::max);
        if c.survival_rate < required {
            out.push(Shortfall {
                cell: c.cell.clone(),
                rate: c.survival_rate,
                required,
            });
        }
    }
    out
}

fn error_text(c: &CellSummary) -> String {
    let unit = |v: f64| {
        if c.error_metric == "goal_error_m" {
            format!("{:.1}cm", v * 100.0)
        } else if c.error_metric == "scanner_error_max_m" {
            format!("{:.2}mm", v * 1e3)
        } else {
            format!("{v:.3}")
        }
    };
    match (c.error_median, c.error_max) {
        (Some(m), Some(x)) => format!("{:>9} {:>9}", unit(m), unit(x)),
        _ => format!("{:>9} {:>9}", "-", "-"),
    }
}

/// The summary table: one line per cell (trials, passed, falls, survival rate, median and
/// largest error), then the totals.
pub fn table(report: &SweepReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<26} {:>6} {:>6} {:>5} {:>6} {:>9} {:>9}  error",
        "cell", "trials", "passed", "falls", "rate", "err med", "err max"
    );
    for c in &report.cells {
        let _ = writeln!(
            s,
            "{:<26} {:>6} {:>6} {:>5} {:>6.2} {}  {}{}",
            c.cell,
            c.trials,
            c.passed,
            c.falls,
            c.survival_rate,
            error_text(c),
            c.error_metric,
            if c.errors > 0 {
                format!(" ({} could not run)", c.errors)
            } else {
                String::new()
            }
        );
    }
    let _ = writeln!(
        s,
        "{} cells, {} trials, {} passed",
        report.cells.len(),
        report.trials,
        report.passed
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::{Suite, SweepOutcome, SweepTiming, cells};
    use controller::ControllerSettings;

    fn record(cell: &str, index: usize, fell: bool, reached: bool, err: f64) -> SweepRecord {
        SweepRecord {
            trial: SweepTrial {
                cell: cell.into(),
                index,
                label: String::new(),
                seed: 0,
                error: None,
                outcome: Some(SweepOutcome {
                    passed: !fell && reached,
                    fell,
                    reached,
                    time_s: 1.0,
                    final_base: Some([0.0; 3]),
                    goal_error_m: Some(err),
                    mean_velocity: [0.0; 3],
                    tracking_error: None,
                    steps: 1,
                    mpc_failures: 0,
                    saturated_ticks: 0,
                    scanner_error_max_m: None,
                    scanner_error_mean_m: None,
                    scanner_orientation_error_max_rad: None,
                }),
            },
            timing: SweepTiming {
                wall_s: 1.0,
                real_time_factor: 1.0,
            },
        }
    }

    fn friction_cells() -> Vec<Cell> {
        crate::sweep::select(
            cells(Suite::Walking, &ControllerSettings::default()),
            &["friction=0.3".into(), "friction=0.4".into()],
        )
        .unwrap()
    }

    #[test]
    fn rates_errors_and_requirements() {
        let cells = friction_cells();
        let mut recs = Vec::new();
        for i in 0..5 {
            recs.push(record("friction=0.3", i, i == 0, i != 1, 0.01 * i as f64));
            recs.push(record("friction=0.4", i, false, true, 0.02));
        }
        let cfg = serde_json::json!({});
        let r = report_from_records(&cfg, 1.02, &cells, &recs).unwrap();
        let c = r.cell("friction=0.3").unwrap();
        assert_eq!((c.trials, c.passed, c.falls), (5, 3, 1));
        assert!((c.survival_rate - 0.6).abs() < 1e-12);
        // Errors over the four trials that did not fall: 0.01, 0.02, 0.03, 0.04.
        assert!((c.error_median.unwrap() - 0.025).abs() < 1e-12);
        assert_eq!(c.error_max, Some(0.04));
        assert_eq!(r.cell("friction=0.4").unwrap().survival_rate, 1.0);
        assert_eq!((r.trials, r.passed), (10, 8));

        let req = |s: &str| parse_requirement(s, &cells);
        assert!(shortfalls(&r, &[req("friction=0.3=0.6").unwrap()]).is_empty());
        let short = shortfalls(&r, &[req("friction=*=0.9").unwrap()]);
        assert_eq!(short.len(), 1);
        assert_eq!(short[0].cell, "friction=0.3");
        assert!(req("friction=0.3=1.1").is_err());
        assert!(req("friction=0.3=x").is_err());
        assert!(req("friction").is_err());
        let e = req("friction=0.5=0.5").unwrap_err().to_string();
        assert!(e.contains("--require") && e.contains("friction=0.3"), "{e}");
        assert!(report_from_records(&cfg, 1.02, &cells, &recs[..9]).is_none());
        assert!(table(&r).contains("friction=0.3"));
    }

    #[test]
    fn reports_do_not_depend_on_record_order() {
        let cells = friction_cells();
        let mut recs: Vec<SweepRecord> = (0..5)
            .flat_map(|i| {
                [
                    record("friction=0.3", i, false, true, 0.1),
                    record("friction=0.4", i, false, false, 0.2),
                ]
            })
            .collect();
        let cfg = serde_json::json!({"seed": 0});
        let a = report_from_records(&cfg, 1.0, &cells, &recs).unwrap();
        recs.reverse();
        let b = report_from_records(&cfg, 1.0, &cells, &recs).unwrap();
        assert_eq!(
            serde_json::to_string(&a).unwrap(),
            serde_json::to_string(&b).unwrap()
        );
    }
}
