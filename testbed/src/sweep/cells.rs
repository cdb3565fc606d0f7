//! The cells of each suite (the module docs of [`super`] list them), and `--only` selection.

use super::{
    COMMAND_SEEDS, Cell, Disturbance, Family, PUSH_DURATION_S, PUSH_PHASES, PUSH_START_S, Result,
    SEEDS_PER_CELL, Suite, SweepError, TrialSpec, TrialTask,
};
use crate::trial::{Push, PushFrame};
use controller::ControllerSettings;

/// A number as cell names write it: the shortest form that reads back (`0.2`, `-0.2`, `0`).
pub(super) fn num(x: f64) -> String {
    format!("{}", x + 0.0)
}

fn seeded(task: TrialTask, n: usize) -> Vec<TrialSpec> {
    (0..n)
        .map(|index| TrialSpec {
            index,
            label: format!("seed {index}"),
            task,
            push: None,
        })
        .collect()
}

/// A push cell: both tasks, both directions along `axis` (0 sagittal, 1 lateral), every phase.
fn push_cell(axis: usize, force_n: f64, gait_period_s: f64) -> Cell {
    let (prefix, dirs) = if axis == 1 {
        ("push_lateral", ["left", "right"])
    } else {
        ("push_sagittal", ["forward", "backward"])
    };
    let mut trials = Vec::new();
    for (task, task_label) in [(TrialTask::Goal, "goal"), (TrialTask::Forward, "forward")] {
        for (d, dir) in dirs.iter().enumerate() {
            for phase in PUSH_PHASES {
                let mut force_n_vec = [0.0; 3];
                force_n_vec[axis] = if d == 0 { force_n } else { -force_n };
                trials.push(TrialSpec {
                    index: trials.len(),
                    label: format!("{task_label}, {dir}, phase {phase}"),
                    task,
                    push: Some(Push {
                        start_s: PUSH_START_S + phase * gait_period_s,
                        duration_s: PUSH_DURATION_S,
                        force_n: force_n_vec,
                        frame: PushFrame::Heading,
                    }),
                });
            }
        }
    }
    Cell {
        name: format!("{prefix}={}N", num(force_n)),
        family: Family::Push,
        disturbance: Disturbance::None,
        trials,
    }
}

fn disturbance_cell(name: String, family: Family, disturbance: Disturbance) -> Cell {
    Cell {
        name,
        family,
        disturbance,
        trials: seeded(TrialTask::Goal, SEEDS_PER_CELL),
    }
}

/// The cells of `suite` in report order (module docs), for the gait of `controller`.
pub fn cells(suite: Suite, controller: &ControllerSettings) -> Vec<Cell> {
    if suite == Suite::Scan {
        return super::scan_hold::scan_hold_cells();
    }
    let period_s = 2.0 * controller.step_duration_s;
    let stress = suite == Suite::All;
    let mut out = Vec::new();
    let lateral: &[f64] = if stress {
        &[50.0, 100.0, 150.0, 200.0, 250.0]
    } else {
        &[50.0, 100.0, 150.0]
    };
    out.extend(lateral.iter().map(|&f| push_cell(1, f, period_s)));
    let sagittal: &[f64] = if stress { &[150.0, 250.0] } else { &[150.0] };
    out.extend(sagittal.iter().map(|&f| push_cell(0, f, period_s)));
    let friction: &[f64] = if stress {
        &[0.2, 0.3, 0.4, 0.5, 0.7, 1.0]
    } else {
        &[0.3, 0.4, 0.5, 0.7, 1.0]
    };
    for &mu in friction {
        let name = format!("friction={}", num(mu));
        out.push(disturbance_cell(
            name,
            Family::Friction,
            Disturbance::Friction(mu),
        ));
    }
    let mass: &[f64] = if stress {
        &[-20.0, -15.0, -10.0, -5.0, 5.0, 10.0, 15.0, 20.0]
    } else {
        &[-15.0, -10.0, -5.0, 5.0, 10.0, 15.0]
    };
    for &pct in mass {
        let name = format!("mass={}{}%", if pct > 0.0 { "+" } else { "" }, num(pct));
        let scale = 1.0 + pct / 100.0;
        out.push(disturbance_cell(
            name,
            Family::Mass,
            Disturbance::MassScale(scale),
        ));
    }
    let payload: &[f64] = if stress {
        &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0]
    } else {
        &[0.0, 1.0, 2.0, 3.0]
    };
    for &kg in payload {
        let name = format!("payload={}kg", num(kg));
        out.push(disturbance_cell(
            name,
            Family::Payload,
            Disturbance::Payload(kg),
        ));
    }
    for vx in [-0.2, 0.0, 0.2, 0.4] {
        for vy in [-0.2, 0.0, 0.2] {
            for yaw in [-0.4, 0.0, 0.4] {
                out.push(Cell {
                    name: command_cell_name([vx, vy, yaw]),
                    family: Family::Command,
                    disturbance: Disturbance::None,
                    trials: seeded(TrialTask::Command([vx, vy, yaw]), COMMAND_SEEDS),
                });
            }
        }
    }
    if suite != Suite::Walking {
        out.extend(super::scan_hold::scan_hold_cells());
    }
    out
}

/// The name of the command cell of `[vx (m/s), vy (m/s), yaw rate (rad/s)]`:
/// `cmd=vx0.2,vy-0.2,yaw0.4`.
pub fn command_cell_name(c: [f64; 3]) -> String {
    format!("cmd=vx{},vy{},yaw{}", num(c[0]), num(c[1]), num(c[2]))
}

/// Whether cell `name` matches `pattern`: equal, or, for a pattern ending in `*`, starting with
/// what comes before the `*`.
pub fn matches(pattern: &str, name: &str) -> bool {
    match pattern.strip_suffix('*') {
        Some(prefix) => name.starts_with(prefix),
        None => pattern == name,
    }
}

/// The cells a list of names reads as, for error messages.
pub fn name_list(cells: &[Cell]) -> String {
    cells
        .iter()
        .map(|c| c.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The cells of `all` matched by some pattern of `only` (every cell when `only` is empty), in
/// `all`'s order.
///
/// Errors: [`SweepError::Argument`] (`only`) naming a pattern that matches no cell, with the
/// list of cell names.
pub fn select(all: Vec<Cell>, only: &[String]) -> Result<Vec<Cell>> {
    if let Some(p) = only
        .iter()
        .find(|p| !all.iter().any(|c| matches(p, &c.name)))
    {
        return Err(SweepError::Argument {
            flag: "only",
            problem: format!(
                "`{p}` matches no cell (a trailing * matches a prefix); the cells are: {}",
                name_list(&all)
            ),
        });
    }
    Ok(all
        .into_iter()
        .filter(|c| only.is_empty() || only.iter().any(|p| matches(p, &c.name)))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::trial_keys;

    #[test]
    fn the_walking_suite_has_the_cells_and_over_200_trials() {
        let c = cells(Suite::Walking, &ControllerSettings::default());
        let n: usize = c.iter().map(|c| c.trials.len()).sum();
        assert!(n >= 200, "{n} trials");
        let names: Vec<&str> = c.iter().map(|c| c.name.as_str()).collect();
        for want in [
            "push_lateral=100N",
            "push_sagittal=150N",
            "friction=0.4",
            "mass=-10%",
            "mass=+5%",
            "payload=2kg",
            "payload=0kg",
            "cmd=vx0.2,vy-0.2,yaw0.4",
            "cmd=vx0,vy0,yaw0",
        ] {
            assert!(names.contains(&want), "{want} missing from {names:?}");
        }
        assert_eq!(c.iter().filter(|c| c.family == Family::Command).count(), 36);
        let mut sorted = names.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len(), "cell names are unique");
        let all = cells(Suite::All, &ControllerSettings::default());
        assert!(all.len() > c.len());
    }

    #[test]
    fn pushes_cover_the_gait_cycle() {
        let s = ControllerSettings::default();
        let c = push_cell(1, 100.0, 2.0 * s.step_duration_s);
        assert_eq!(c.trials.len(), 16);
        let p = c.trials[1].push.unwrap();
        assert!((p.start_s - (PUSH_START_S + 0.25 * 2.0 * s.step_duration_s)).abs() < 1e-12);
        assert_eq!(p.force_n, [0.0, 100.0, 0.0]);
        assert_eq!(c.trials[4].push.unwrap().force_n, [0.0, -100.0, 0.0]);
    }

    #[test]
    fn only_patterns_select_and_refuse() {
        let all = || cells(Suite::Walking, &ControllerSettings::default());
        let s = select(all(), &["friction=*".into(), "mass=+5%".into()]).unwrap();
        assert_eq!(s.len(), 6);
        assert_eq!(s[0].name, "friction=0.3");
        let e = select(all(), &["friction=9".into()]).unwrap_err();
        let text = e.to_string();
        assert!(
            text.contains("--only") && text.contains("friction=0.4"),
            "{text}"
        );
        assert_eq!(trial_keys(&s).len(), 6 * SEEDS_PER_CELL);
    }
}
