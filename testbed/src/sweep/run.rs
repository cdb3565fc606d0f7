//! Running a sweep's trials: the walking trial of a cell's trial, its outcome, and the batch.

use super::{
    COMMAND_HOLD_S, Cell, Disturbance, FORWARD_TIME_S, FORWARD_VX_MPS, GOAL, GOAL_MAX_TIME_S,
    SCAN_HOLD_MAX_TIME_S, SweepConfig, SweepKey, SweepOutcome, SweepRecord, SweepTiming,
    SweepTrial, TRACKING_TOLERANCE, TrialSpec, TrialTask, trial_seed,
};
use crate::trial::{WalkTask, WalkTrialConfig, run_walk_trial};
use controller::VelocityCommand;
use rayon::prelude::*;

/// The simulated length of `task` under the cap `max_time_s`, s.
pub fn task_time_s(task: TrialTask, max_time_s: Option<f64>) -> f64 {
    let own = match task {
        TrialTask::Goal => GOAL_MAX_TIME_S,
        TrialTask::Forward => FORWARD_TIME_S,
        TrialTask::Command(_) => COMMAND_HOLD_S,
        TrialTask::ScanHold(_) => SCAN_HOLD_MAX_TIME_S,
    };
    max_time_s.map_or(own, |cap| own.min(cap))
}

/// The walking trial of `spec` in `cell` (seeded `seed`); `None` for a scan hold, which is an
/// inspection trial ([`super::scan_hold::scan_hold_config`]).
pub fn walk_config(
    cfg: &SweepConfig,
    cell: &Cell,
    spec: &TrialSpec,
    seed: u64,
) -> Option<WalkTrialConfig> {
    let task = match spec.task {
        TrialTask::Goal => WalkTask::Goal(GOAL),
        TrialTask::Forward => WalkTask::Velocity(VelocityCommand {
            vx_mps: FORWARD_VX_MPS,
            vy_mps: 0.0,
            yaw_rate_radps: 0.0,
        }),
        TrialTask::Command([vx_mps, vy_mps, yaw_rate_radps]) => {
            WalkTask::Velocity(VelocityCommand {
                vx_mps,
                vy_mps,
                yaw_rate_radps,
            })
        }
        TrialTask::ScanHold(_) => return None,
    };
    let mut w = WalkTrialConfig::new(task);
    w.seed = seed;
    w.max_time_s = task_time_s(spec.task, cfg.max_time_s);
    w.velocity_window_start_s = w.max_time_s / 4.0;
    w.controller = cfg.controller.clone();
    w.sim.actuators = cfg.actuators;
    w.sensors = cfg.estimate.then(crate::sensing::SensorSettings::default);
    w.pushes = spec.push.into_iter().collect();
    match cell.disturbance {
        Disturbance::None => {}
        Disturbance::Friction(mu) => w.sim.ground_friction = mu,
        Disturbance::MassScale(s) => w.mass_scale = s,
        Disturbance::Payload(kg) => w.payload_kg = kg,
        Disturbance::Sensing {
            noise_scale,
            latency_s,
        } => w.sensors = Some(super::scan_hold::sensors(noise_scale, latency_s)),
    }
    Some(w)
}

/// Runs trial `spec` of `cell`; a trial that cannot run is recorded with its error.
pub fn run_sweep_trial(cfg: &SweepConfig, cell: &Cell, spec: &TrialSpec) -> SweepRecord {
    let seed = trial_seed(cfg.seed, &cell.name, spec.index);
    let mut trial = SweepTrial {
        cell: cell.name.clone(),
        index: spec.index,
        label: spec.label.clone(),
        seed,
        error: None,
        outcome: None,
    };
    let run = match spec.task {
        TrialTask::ScanHold(slot) => super::scan_hold::run_scan_hold(cfg, cell, slot, seed),
        _ => run_walk(cfg, cell, spec, seed),
    };
    let timing = match run {
        Ok((outcome, timing)) => {
            trial.outcome = Some(outcome);
            timing
        }
        Err(e) => {
            trial.error = Some(e);
            SweepTiming::default()
        }
    };
    SweepRecord { trial, timing }
}

/// The walking trial of `spec` and its outcome.
///
/// Errors: the trial could not run, as text for its record.
fn run_walk(
    cfg: &SweepConfig,
    cell: &Cell,
    spec: &TrialSpec,
    seed: u64,
) -> Result<(SweepOutcome, SweepTiming), String> {
    let walk = walk_config(cfg, cell, spec, seed).ok_or("a scan hold is not a walk")?;
    let r = run_walk_trial(&walk).map_err(|e| format!("{e:#}"))?;
    let tracking_error = match spec.task {
        TrialTask::Command(c) => Some([0, 1, 2].map(|i| r.mean_velocity_heading[i] - c[i])),
        _ => None,
    };
    let passed = !r.fell
        && match spec.task {
            TrialTask::Goal => r.reached,
            TrialTask::Forward => true,
            TrialTask::Command(_) => {
                tracking_error.is_some_and(|e| e.iter().all(|x| x.abs() <= TRACKING_TOLERANCE))
            }
            TrialTask::ScanHold(_) => false,
        };
    let outcome = SweepOutcome {
        passed,
        fell: r.fell,
        reached: r.reached,
        time_s: r.time_s,
        final_base: Some(r.final_base),
        goal_error_m: matches!(spec.task, TrialTask::Goal).then_some(r.error_m),
        mean_velocity: r.mean_velocity_heading,
        tracking_error,
        steps: r.steps,
        mpc_failures: r.mpc_failures,
        saturated_ticks: r.saturation.saturated_ticks,
        scanner_error_max_m: None,
        scanner_error_mean_m: None,
        scanner_orientation_error_max_rad: None,
    };
    let timing = SweepTiming {
        wall_s: r.wall_s,
        real_time_factor: r.real_time_factor,
    };
    Ok((outcome, timing))
}

/// Runs the trials `keys` of `cells` in parallel (rayon; the longest tasks first, so that the
/// last trials running are short), calling `on_done` with each record as it finishes (from
/// worker threads, in completion order). A trial starts only while `keep_going()` is true; a key
/// naming no trial of `cells` is skipped.
pub fn run_sweep_trials(
    cfg: &SweepConfig,
    cells: &[Cell],
    keys: &[SweepKey],
    keep_going: &(dyn Fn() -> bool + Sync),
    on_done: &(dyn Fn(SweepRecord) + Sync),
) {
    let mut todo: Vec<(&Cell, &TrialSpec)> = keys
        .iter()
        .filter_map(|k| {
            let cell = cells.iter().find(|c| c.name == k.cell)?;
            Some((cell, cell.trials.iter().find(|t| t.index == k.index)?))
        })
        .collect();
    todo.sort_by(|a, b| {
        let (ta, tb) = (
            task_time_s(a.1.task, cfg.max_time_s),
            task_time_s(b.1.task, cfg.max_time_s),
        );
        tb.total_cmp(&ta)
    });
    todo.into_par_iter()
        .with_max_len(1)
        .for_each(|(cell, spec)| {
            if keep_going() {
                on_done(run_sweep_trial(cfg, cell, spec));
            }
        });
}
