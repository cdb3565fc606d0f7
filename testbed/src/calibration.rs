//! Calibration of the route's time model ([`planner::route::time_model::TimeModel`]) from
//! measured trials: the legs' and stances' measured times against the model's inputs, fitted by
//! linear least squares.
//!
//! - Legs: `walking_s = leg_overhead_s + leg_motion_scale * motion_s`, over every leg that ended
//!   standing at its goal.
//! - Stances: `standing_s - dwell_s = stance_overhead_s + target_overhead_s * targets +
//!   arm_motion_scale * arm_moves_s + planned_path_s * planned_paths`, over every stance whose
//!   targets were all scanned (with no planned path among them, `planned_path_s` keeps its
//!   value).
//!
//! A fitted value outside the range [`TimeModel::validate`] allows is clamped into it and the
//! other parameters of its group are refitted with it held, so the result is always a model the
//! planner accepts.

use crate::inspection::InspectionReport;
use planner::route::time_model::TimeModel;
use robot::na::{DMatrix, DVector};
use serde::Serialize;

/// One measured leg.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LegSample {
    /// Duration of the leg's trajectory, s.
    pub motion_s: f64,
    /// Measured walking time, s.
    pub walking_s: f64,
}

/// One measured stance.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StanceSample {
    /// Targets scanned.
    pub targets: usize,
    /// Their dwell, summed, s.
    pub dwell_s: f64,
    /// The arm's predicted minimum-jerk moves, summed, s.
    pub arm_moves_s: f64,
    /// Scans predicted to need a planned path.
    pub planned_paths: usize,
    /// Measured time at the stance, s.
    pub standing_s: f64,
}

/// The samples of a set of trials.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct TimeSamples {
    /// Legs that ended standing at their goal.
    pub legs: Vec<LegSample>,
    /// Stances whose targets were all scanned.
    pub stances: Vec<StanceSample>,
}

impl TimeSamples {
    /// Adds the usable legs and stances of one trial (none from a trial that fell).
    pub fn add(&mut self, r: &InspectionReport) {
        if r.fell {
            return;
        }
        for s in &r.stances {
            if s.reached {
                self.legs.push(LegSample {
                    motion_s: s.leg_motion_s,
                    walking_s: s.walking_s,
                });
            }
            let scanned = r
                .targets
                .iter()
                .filter(|t| t.stance == s.index)
                .all(|t| t.scanned);
            if scanned && s.work.targets > 0 {
                self.stances.push(StanceSample {
                    targets: s.work.targets,
                    dwell_s: s.work.dwell_s,
                    arm_moves_s: s.work.arm_moves_s,
                    planned_paths: s.work.planned_paths,
                    standing_s: s.standing_s,
                });
            }
        }
        if let Some(e) = &r.end
            && e.reached
        {
            self.legs.push(LegSample {
                motion_s: e.leg_motion_s,
                walking_s: e.walking_s,
            });
        }
    }
}

/// A fitted time model and how well it fits.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Fit {
    /// The model.
    pub model: TimeModel,
    /// Legs used.
    pub legs: usize,
    /// Stances used.
    pub stances: usize,
    /// Root-mean-square residual of the legs' times, s.
    pub leg_rms_s: f64,
    /// Root-mean-square residual of the stances' times, s.
    pub stance_rms_s: f64,
}

/// Why a fit failed.
#[derive(Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum FitError {
    /// Too few samples to determine the parameters.
    #[error("{what}: {got} usable samples, at least {need} are needed (run more or longer trials)")]
    TooFewSamples {
        /// Legs or stances.
        what: &'static str,
        /// Samples available.
        got: usize,
        /// Samples needed.
        need: usize,
    },
}

/// Least squares `A x ~ b` with the columns in `held` fixed at the given values; returns `x`.
fn lstsq(a: &DMatrix<f64>, b: &DVector<f64>, held: &[(usize, f64)]) -> DVector<f64> {
    let free: Vec<usize> = (0..a.ncols())
        .filter(|c| !held.iter().any(|h| h.0 == *c))
        .collect();
    let mut rhs = b.clone();
    for &(c, v) in held {
        rhs -= a.column(c) * v;
    }
    let sub = DMatrix::from_fn(a.nrows(), free.len(), |r, c| a[(r, free[c])]);
    let sol = sub
        .svd(true, true)
        .solve(&rhs, 1e-12)
        .unwrap_or_else(|_| DVector::zeros(free.len()));
    let mut x = DVector::zeros(a.ncols());
    for (k, &c) in free.iter().enumerate() {
        x[c] = sol[k];
    }
    for &(c, v) in held {
        x[c] = v;
    }
    x
}

/// Fits with each parameter kept in its range `ranges[c]`: a value that falls outside is held at
/// the bound it crossed and the rest refitted, until all are inside.
fn bounded_lstsq(a: &DMatrix<f64>, b: &DVector<f64>, ranges: &[(f64, f64)]) -> DVector<f64> {
    let mut held: Vec<(usize, f64)> = Vec::new();
    loop {
        let x = lstsq(a, b, &held);
        let out = (0..x.len())
            .filter(|c| !held.iter().any(|h| h.0 == *c))
            .find(|&c| x[c] < ranges[c].0 || x[c] > ranges[c].1);
        match out {
            Some(c) => held.push((c, x[c].clamp(ranges[c].0, ranges[c].1))),
            None => return x,
        }
    }
}

fn rms(a: &DMatrix<f64>, b: &DVector<f64>, x: &DVector<f64>) -> f64 {
    let r = a * x - b;
    (r.norm_squared() / r.len().max(1) as f64).sqrt()
}

/// Fits the time model to `samples`; `prior` gives `planned_path_s` when no sample has a planned
/// path.
pub fn fit(samples: &TimeSamples, prior: &TimeModel) -> Result<Fit, FitError> {
    let (nl, ns) = (samples.legs.len(), samples.stances.len());
    if nl < 3 {
        return Err(FitError::TooFewSamples {
            what: "legs",
            got: nl,
            need: 3,
        });
    }
    if ns < 4 {
        return Err(FitError::TooFewSamples {
            what: "stances",
            got: ns,
            need: 4,
        });
    }
    let overhead = (0.0, 60.0);
    let scale = (0.2, 5.0);
    let a_leg = DMatrix::from_fn(nl, 2, |r, c| {
        if c == 0 {
            1.0
        } else {
            samples.legs[r].motion_s
        }
    });
    let b_leg = DVector::from_iterator(nl, samples.legs.iter().map(|l| l.walking_s));
    let x_leg = bounded_lstsq(&a_leg, &b_leg, &[overhead, scale]);
    let planned = samples.stances.iter().any(|s| s.planned_paths > 0);
    let cols = if planned { 4 } else { 3 };
    let a_st = DMatrix::from_fn(ns, cols, |r, c| {
        let s = &samples.stances[r];
        match c {
            0 => 1.0,
            1 => s.targets as f64,
            2 => s.arm_moves_s,
            _ => s.planned_paths as f64,
        }
    });
    let b_st = DVector::from_iterator(ns, samples.stances.iter().map(|s| s.standing_s - s.dwell_s));
    let x_st = bounded_lstsq(&a_st, &b_st, &[overhead, overhead, scale, overhead]);
    Ok(Fit {
        model: TimeModel {
            leg_overhead_s: x_leg[0],
            leg_motion_scale: x_leg[1],
            stance_overhead_s: x_st[0],
            target_overhead_s: x_st[1],
            arm_motion_scale: x_st[2],
            planned_path_s: if planned {
                x_st[3]
            } else {
                prior.planned_path_s
            },
        },
        legs: nl,
        stances: ns,
        leg_rms_s: rms(&a_leg, &b_leg, &x_leg),
        stance_rms_s: rms(&a_st, &b_st, &x_st),
    })
}

/// The trial's task time as `model` predicts it from the trial's own route (its legs' trajectory
/// durations and its stances' work), s.
pub fn predicted_task_time_s(r: &InspectionReport, model: &TimeModel) -> f64 {
    r.stances
        .iter()
        .map(|s| model.leg_s(s.leg_motion_s) + model.stance_s(&s.work))
        .sum::<f64>()
        + r.end.as_ref().map_or(0.0, |e| model.leg_s(e.leg_motion_s))
}

/// The `[planner.time_model]` table of `fit`, with a comment naming what it was fitted on.
pub fn time_model_toml(fit: &Fit, fitted_on: &[String]) -> String {
    let m = &fit.model;
    let mut s = String::from("# Fitted by `inspect calibrate` on:\n");
    for f in fitted_on {
        s += &format!("#   {f}\n");
    }
    s += &format!(
        "# {} legs (RMS residual {:.2} s), {} stances (RMS residual {:.2} s).\n",
        fit.legs, fit.leg_rms_s, fit.stances, fit.stance_rms_s
    );
    s += "[planner.time_model]\n";
    s += &format!("leg_overhead_s = {:.4}\n", m.leg_overhead_s);
    s += &format!("leg_motion_scale = {:.4}\n", m.leg_motion_scale);
    s += &format!("stance_overhead_s = {:.4}\n", m.stance_overhead_s);
    s += &format!("target_overhead_s = {:.4}\n", m.target_overhead_s);
    s += &format!("arm_motion_scale = {:.4}\n", m.arm_motion_scale);
    s += &format!("planned_path_s = {:.4}\n", m.planned_path_s);
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn synthetic(model: &TimeModel, noise: f64) -> TimeSamples {
        let mut s = TimeSamples::default();
        for k in 0..12 {
            let motion_s = 3.0 + 1.7 * k as f64;
            let wiggle = if k % 2 == 0 { noise } else { -noise };
            s.legs.push(LegSample {
                motion_s,
                walking_s: model.leg_s(motion_s) + wiggle,
            });
            let targets = 1 + k % 3;
            let work = planner::route::time_model::StanceWork {
                targets,
                dwell_s: 2.0 * targets as f64,
                arm_moves_s: 1.1 * targets as f64 + 0.3 * (k % 4) as f64,
                planned_paths: usize::from(k % 5 == 1),
            };
            s.stances.push(StanceSample {
                targets,
                dwell_s: work.dwell_s,
                arm_moves_s: work.arm_moves_s,
                planned_paths: work.planned_paths,
                standing_s: model.stance_s(&work) + wiggle,
            });
        }
        s
    }

    #[test]
    fn the_fit_recovers_the_model_that_made_the_samples() {
        let truth = TimeModel {
            leg_overhead_s: 1.3,
            leg_motion_scale: 1.08,
            stance_overhead_s: 0.4,
            target_overhead_s: 1.9,
            arm_motion_scale: 1.25,
            planned_path_s: 7.5,
        };
        let f = fit(&synthetic(&truth, 0.0), &TimeModel::default()).expect("enough samples");
        assert!((f.model.leg_overhead_s - 1.3).abs() < 1e-9);
        assert!((f.model.leg_motion_scale - 1.08).abs() < 1e-9);
        assert!((f.model.stance_overhead_s - 0.4).abs() < 1e-9);
        assert!((f.model.target_overhead_s - 1.9).abs() < 1e-9);
        assert!((f.model.arm_motion_scale - 1.25).abs() < 1e-9);
        assert!((f.model.planned_path_s - 7.5).abs() < 1e-9);
        assert!(f.leg_rms_s < 1e-9 && f.stance_rms_s < 1e-9);
        let noisy = fit(&synthetic(&truth, 0.2), &TimeModel::default()).expect("enough samples");
        assert!((noisy.leg_rms_s - 0.2).abs() < 0.05, "{}", noisy.leg_rms_s);
        assert!(noisy.model.validate().is_ok());
    }

    #[test]
    fn a_fit_outside_the_ranges_is_held_on_the_bound() {
        // Legs that take less than nothing beyond a very long trajectory: the overhead would be
        // negative; it is held at 0 and the scale refitted.
        let mut s = synthetic(&TimeModel::default(), 0.0);
        for l in &mut s.legs {
            l.walking_s = 0.9 * l.motion_s - 2.0;
        }
        let f = fit(&s, &TimeModel::default()).expect("enough samples");
        assert_eq!(f.model.leg_overhead_s, 0.0);
        assert!(f.model.leg_motion_scale > 0.2 && f.model.validate().is_ok());
        assert_eq!(
            fit(&TimeSamples::default(), &TimeModel::default()),
            Err(FitError::TooFewSamples {
                what: "legs",
                got: 0,
                need: 3
            })
        );
        let toml = time_model_toml(&f, &["a.toml (mip)".into()]);
        assert!(
            toml.contains("[planner.time_model]\nleg_overhead_s = 0.0000\n"),
            "{toml}"
        );
    }
}
