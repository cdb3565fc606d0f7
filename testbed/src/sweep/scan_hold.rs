//! Scan holds: the robot stands at the stance the planner picks for one target of the shipped
//! sedan, reaches, holds the scanner on the target for its dwell and returns, with the
//! controller, the scan's start gate and the hold's re-solve reading the estimate of sensors
//! whose noise scale and latency the cell sets. The scanner error is measured on the
//! simulator's true pose.
//!
//! The stance comes from a first plan of the one-target scenario from its own start; the trial
//! then starts and ends there (with the trial's start jitter), so the walk to it is the
//! jitter's few millimetres and the trial measures the hold, not the approach.

use super::{
    Cell, Disturbance, Family, SCAN_HOLD_STAND_S, SCAN_LATENCIES_S, SCAN_NOISE_SCALES,
    SCAN_TARGETS_PER_CELL, SweepConfig, SweepOutcome, SweepTiming, TrialSpec, TrialTask,
    task_time_s,
};
use crate::inspection::{InspectionTrialConfig, plan_trial, run_inspection_trial};
use crate::sensing::SensorSettings;
use planner::Method;
use robot::planar::Pose2;
use scenario::Scenario;

/// The name of the scan-hold cell of `noise_scale` and `latency_s`: `noise=x2,latency=5ms`.
pub fn scan_cell_name(noise_scale: f64, latency_s: f64) -> String {
    format!(
        "noise=x{},latency={}ms",
        super::cells::num(noise_scale),
        super::cells::num((latency_s * 1e3 * 1e6).round() / 1e6)
    )
}

/// The default sensors with `noise_scale` and `latency_s`.
pub fn sensors(noise_scale: f64, latency_s: f64) -> SensorSettings {
    SensorSettings {
        noise_scale,
        latency_s,
        ..SensorSettings::default()
    }
}

/// The scan-hold cells in report order: by noise scale, then by latency; trial `i` of a cell
/// holds the scanner on target `i n / SCAN_TARGETS_PER_CELL` of the sedan's `n`.
pub(crate) fn scan_hold_cells() -> Vec<Cell> {
    let mut out = Vec::new();
    for noise_scale in SCAN_NOISE_SCALES {
        for latency_s in SCAN_LATENCIES_S {
            out.push(Cell {
                name: scan_cell_name(noise_scale, latency_s),
                family: Family::Sensing,
                disturbance: Disturbance::Sensing {
                    noise_scale,
                    latency_s,
                },
                trials: (0..SCAN_TARGETS_PER_CELL)
                    .map(|index| TrialSpec {
                        index,
                        label: format!("target slot {index}"),
                        task: TrialTask::ScanHold(index),
                        push: None,
                    })
                    .collect(),
            });
        }
    }
    out
}

/// The inspection trial of scan-hold slot `slot` in `cell` (seeded `seed`): the sedan with the
/// slot's target alone, starting and ending at its planned stance, on the cell's sensors.
///
/// Errors: the sedan cannot be loaded or planned, as text for the trial's record.
pub fn scan_hold_config(
    cfg: &SweepConfig,
    cell: &Cell,
    slot: usize,
    seed: u64,
) -> Result<InspectionTrialConfig, String> {
    let mut sc = Scenario::load(scenario::sedan_dts14_path())
        .map_err(|e| format!("loading the shipped sedan: {e}"))?;
    let n = sc.targets.len();
    if n == 0 {
        return Err("the shipped sedan has no targets".into());
    }
    let target = sc.targets[(slot * n / SCAN_TARGETS_PER_CELL).min(n - 1)].clone();
    sc.targets = vec![target];
    sc.robot.actuators = cfg.actuators;
    let mut trial = InspectionTrialConfig::new(sc, Method::Mip);
    trial.seed = seed;
    trial.max_time_s = task_time_s(TrialTask::ScanHold(slot), cfg.max_time_s);
    trial.settings.sensors = Some(match cell.disturbance {
        Disturbance::Sensing {
            noise_scale,
            latency_s,
        } => sensors(noise_scale, latency_s),
        _ => SensorSettings::default(),
    });
    let planned = plan_trial(&trial).map_err(|e| format!("planning the stance: {e}"))?;
    let stance = planned
        .plan
        .stances
        .stances
        .first()
        .ok_or("the plan has no stance")?;
    let at_stance = Pose2 {
        x_m: stance.centre_m[0],
        y_m: stance.centre_m[1],
        yaw_rad: stance.yaw_rad,
    };
    trial.scenario.robot.start = at_stance;
    trial.scenario.robot.end = at_stance;
    trial.settings.settle_s = trial.settings.settle_s.max(SCAN_HOLD_STAND_S);
    Ok(trial)
}

/// Runs scan-hold slot `slot` of `cell`.
///
/// Errors: the trial could not run, as text for its record.
pub(crate) fn run_scan_hold(
    cfg: &SweepConfig,
    cell: &Cell,
    slot: usize,
    seed: u64,
) -> Result<(SweepOutcome, SweepTiming), String> {
    let trial = scan_hold_config(cfg, cell, slot, seed)?;
    let r = run_inspection_trial(&trial, &|_| {}).map_err(|e| e.to_string())?;
    let target = r.targets.first().filter(|t| t.scanned);
    let outcome = SweepOutcome {
        passed: !r.fell && target.is_some(),
        fell: r.fell,
        reached: r.completed,
        time_s: r.task_time_s,
        final_base: None,
        goal_error_m: None,
        mean_velocity: [0.0; 3],
        tracking_error: None,
        steps: r.steps,
        mpc_failures: r.mpc.failures,
        saturated_ticks: r.saturation.saturated_ticks,
        scanner_error_max_m: target.map(|t| t.position_error_max_m),
        scanner_error_mean_m: target.map(|t| t.position_error_mean_m),
        scanner_orientation_error_max_rad: target.map(|t| t.orientation_error_max_rad),
    };
    let timing = SweepTiming {
        wall_s: r.wall_s,
        real_time_factor: r.real_time_factor,
    };
    Ok((outcome, timing))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scan_cells_cover_noise_by_latency_with_readable_names() {
        let c = scan_hold_cells();
        assert_eq!(c.len(), SCAN_NOISE_SCALES.len() * SCAN_LATENCIES_S.len());
        let n: usize = c.iter().map(|c| c.trials.len()).sum();
        assert!(n >= 100, "{n} scan holds");
        let names: Vec<&str> = c.iter().map(|c| c.name.as_str()).collect();
        for want in [
            "noise=x0,latency=0ms",
            "noise=x1,latency=2ms",
            "noise=x5,latency=10ms",
        ] {
            assert!(names.contains(&want), "{want} missing from {names:?}");
        }
        assert_eq!(
            c[1].disturbance,
            Disturbance::Sensing {
                noise_scale: 0.0,
                latency_s: 0.002
            }
        );
    }

    #[test]
    fn the_slots_spread_over_distinct_targets() {
        let cfg = SweepConfig::new(super::super::Suite::Scan);
        let cell = &scan_hold_cells()[5];
        let ids: Vec<String> = (0..SCAN_TARGETS_PER_CELL)
            .map(|slot| {
                let t = scan_hold_config(&cfg, cell, slot, 1).expect("configures");
                assert_eq!(t.scenario.targets.len(), 1);
                assert_eq!(t.scenario.robot.start, t.scenario.robot.end);
                let s = t.settings.sensors.expect("on the estimate");
                assert_eq!((s.noise_scale, s.latency_s), (1.0, 0.002));
                t.scenario.targets[0].id.clone()
            })
            .collect();
        let mut unique = ids.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), ids.len(), "{ids:?}");
    }
}
