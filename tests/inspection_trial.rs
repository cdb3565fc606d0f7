//! The full inspection trial (issue 8): plan, walk to every stance, scan every target with the
//! arm, walk to the end pose, in the Rapier simulator; and the `inspect run` command.
//!
//! The small scenario is the sedan's body with two door-gap targets on its left side, written
//! into a temporary directory by the test; it completes (both scanned, max scanner error about
//! 0.55 mm) in about 30 s of simulated time. The sedan acceptance test at the bottom runs the
//! whole 14-target MIP trial (about 180 s simulated, 40-90 s wall).

use planner::Method;
use scenario::{Scenario, sedan_dts14_path};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;
use testbed::inspection::{
    InspectionReport, InspectionTrialConfig, TrialPhase, TrialProgress, run_inspection_trial,
};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh temporary directory for one test.
fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "inspect-inspection-trial-{name}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The sedan scenario up to its targets, with the robot model's absolute path and the given
/// `start = ...` and `end = ...` lines in place of the sedan's.
fn sedan_head(start: &str, end: &str) -> String {
    let sedan = std::fs::read_to_string(sedan_dts14_path()).unwrap();
    let head = &sedan[..sedan.find("[[targets]]").unwrap()];
    let urdf = repo().join("scenarios/robots/kuavo_4pro.urdf");
    let start_line = "start = { x_m = -3.8, y_m = 2.2, yaw_rad = 0.0 }";
    let end_line = "end = { x_m = -3.8, y_m = -2.2, yaw_rad = 0.0 }";
    assert!(
        head.contains(start_line) && head.contains(end_line),
        "the sedan's start or end line changed"
    );
    head.replace(
        "urdf = \"../robots/kuavo_4pro.urdf\"",
        &format!("urdf = {:?}", urdf.to_str().unwrap()),
    )
    .replace(start_line, start)
    .replace(end_line, end)
}

/// The sedan's body and settings with only two targets (front door and rear quarter gaps on the
/// left side, 1 s dwell), the start and end beside them; written to `dir/two_targets.toml`.
fn two_target_scenario(dir: &Path) -> PathBuf {
    let head = sedan_head(
        "start = { x_m = 1.3, y_m = 1.75, yaw_rad = -1.5707963267948966 }",
        "end = { x_m = -0.9, y_m = 1.75, yaw_rad = -1.5707963267948966 }",
    );
    let targets = r#"
[[targets]]
id = "fender_door_fl_gap"
kind = "gap"
position = [0.95, 0.925, 0.70]
normal = [0.0, 1.0, 0.0]
gap_direction = [0.0, 0.0, 1.0]
standoff_m = 0.12
dwell_s = 1.0
roll_free = true

[[targets]]
id = "door_rl_quarter_gap"
kind = "gap"
position = [-1.20, 0.925, 0.70]
normal = [0.0, 1.0, 0.0]
gap_direction = [0.0, 0.0, 1.0]
standoff_m = 0.12
dwell_s = 1.0
roll_free = true
"#;
    let path = dir.join("two_targets.toml");
    std::fs::write(&path, format!("{head}{targets}")).unwrap();
    path
}

/// The sedan's body with one random target (`inspect scenario random --targets 14 --seed 1`,
/// its `random_14`) that the arm reaches only with the robot's back to the car: the stance is
/// beside the front right wheel, facing away from the body. Written to `dir/facing_away.toml`.
fn facing_away_scenario(dir: &Path) -> PathBuf {
    let head = sedan_head(
        "start = { x_m = 1.0, y_m = -2.3, yaw_rad = 0.0 }",
        "end = { x_m = 1.0, y_m = -2.3, yaw_rad = 0.0 }",
    );
    let target = r#"
[[targets]]
id = "random_14"
kind = "flush"
position = [2.1218249880070243, -1.9118994987238438, 1.5755988940843677]
normal = [0.2027174120237633, 0.4368112552398529, -0.8764140449343403]
standoff_m = 0.12
dwell_s = 1.0

[targets.pose]
position = [2.146151077449876, -1.8594821480950614, 1.4704292086922468]
rpy_rad = [-0.4222732780278379, -0.28087903824300314, 2.154292584910962]
"#;
    let path = dir.join("facing_away.toml");
    std::fs::write(&path, format!("{head}{target}")).unwrap();
    path
}

fn trial(scenario: &Path, seed: u64, max_time_s: f64) -> (InspectionReport, Vec<TrialProgress>) {
    let sc = Scenario::load(scenario).unwrap();
    let mut cfg = InspectionTrialConfig::new(sc, Method::Mip);
    cfg.seed = seed;
    cfg.max_time_s = max_time_s;
    run(cfg)
}

/// The trial of `cfg`, and the progress it reported.
fn run(cfg: InspectionTrialConfig) -> (InspectionReport, Vec<TrialProgress>) {
    let seen = Mutex::new(Vec::new());
    let r = run_inspection_trial(&cfg, &|p| seen.lock().unwrap().push(p)).expect("trial runs");
    (r, seen.into_inner().unwrap())
}

fn print(r: &InspectionReport) {
    let mut r = r.clone();
    r.trace.clear();
    eprintln!("{}", serde_json::to_string_pretty(&r).unwrap());
}

/// End to end on two targets: the report's structure, and what the trial achieved. On the true
/// state, so the scanner bound is the arm's own accuracy (the default estimate's is the sedan
/// trial's 2 mm below).
#[test]
fn two_target_trial_runs_end_to_end() {
    let dir = temp_dir("e2e");
    let path = two_target_scenario(&dir);
    let mut cfg = InspectionTrialConfig::new(Scenario::load(&path).unwrap(), Method::Mip);
    cfg.seed = 3;
    cfg.max_time_s = 90.0;
    cfg.settings.sensors = None;
    let (r, progress) = run(cfg);
    print(&r);
    // Structure.
    assert_eq!(r.targets.len(), 2);
    assert!(!r.plan.stances.is_empty() && r.plan.stances.len() <= 2);
    let planned: usize = r.plan.stances.iter().map(|s| s.target_ids.len()).sum();
    assert_eq!(planned, 2, "every target is served by one planned stance");
    assert!(r.stances.len() <= r.plan.stances.len());
    assert!(r.mpc.solves > 0 && r.mpc.p99_s >= r.mpc.median_s);
    assert!(r.sim_time_s > 0.0 && r.real_time_factor > 0.0 && r.wall_s > 0.0);
    assert!(!r.trace.is_empty());
    assert!(r.trace.windows(2).all(|w| w[1].t_s > w[0].t_s));
    let csv = r.trace_csv();
    assert_eq!(csv.lines().count(), r.trace.len() + 1);
    assert!(csv.starts_with("t_s,x_m,y_m,yaw_rad,mode,stance,left_contact,right_contact\n"));
    let svg = r.svg();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    let json = serde_json::to_value(&r).unwrap();
    for key in [
        "plan",
        "task_time_s",
        "stances",
        "targets",
        "fell",
        "body_contacts",
        "mpc",
        "real_time_factor",
        "wall_s",
    ] {
        assert!(json.get(key).is_some(), "report lacks `{key}`");
    }
    for t in &r.targets {
        assert_eq!(t.scanned, t.reason.is_none(), "{t:?}");
    }
    // Progress: planning first, done last, simulated time never decreasing.
    assert_eq!(progress.first().unwrap().phase, TrialPhase::Planning);
    assert_eq!(progress.last().unwrap().phase, TrialPhase::Done);
    assert!(progress.windows(2).all(|w| w[1].t_s >= w[0].t_s));
    assert!(progress.iter().any(|p| p.phase == TrialPhase::Reaching));
    // What the trial achieved.
    assert!(r.fall.is_none(), "fell: {:?}", r.fall);
    assert!(r.completed, "the trial did not complete");
    assert_eq!(r.targets_scanned, 2);
    // Walking to each stance, standing at it and walking to the end account for the task time.
    let accounted = r
        .stances
        .iter()
        .map(|s| s.walking_s + s.standing_s)
        .sum::<f64>()
        + r.end.as_ref().expect("the end was walked to").walking_s;
    assert!(
        (accounted - r.task_time_s).abs() < 1e-6,
        "{accounted} s of {} s",
        r.task_time_s
    );
    for st in &r.stances {
        assert!(st.reached && st.inside_tolerance, "{st:?}");
    }
    for t in &r.targets {
        // The dwell starts once the scanner has held within 1 mm for 0.2 s (0.55 mm at most
        // with the arm's moves at 0.8 of the hardware velocity limits; 1 mm is the issue's aim).
        assert!(
            t.position_error_max_m <= 1.0e-3,
            "{}: scanner error {} m",
            t.id,
            t.position_error_max_m
        );
        // Waiting for a steady scanner does not shorten the 1 s dwell.
        assert_eq!(t.hold_samples, 1000, "{}", t.id);
        assert!(t.scan_wait_s > 0.0 && t.scan_wait_s <= 1.0, "{t:?}");
    }
}

/// The same seed gives a bit-identical report (wall-clock fields aside).
#[test]
fn trial_is_deterministic_for_a_seed() {
    let dir = temp_dir("det");
    let path = two_target_scenario(&dir);
    let strip = |r: &InspectionReport| {
        let mut v = serde_json::to_value(r).unwrap();
        for k in ["real_time_factor", "wall_s"] {
            v.as_object_mut().unwrap().remove(k);
        }
        let plan = v["plan"].as_object_mut().unwrap();
        plan.remove("planning_s");
        v["mpc"].as_object_mut().unwrap().remove("median_s");
        v["mpc"].as_object_mut().unwrap().remove("p99_s");
        (v, r.trace_csv())
    };
    let (a, _) = trial(&path, 5, 12.0);
    let (b, _) = trial(&path, 5, 12.0);
    assert_eq!(strip(&a), strip(&b));
    assert!(a.trace.len() > 50);
    let (c, _) = trial(&path, 6, 12.0);
    assert_ne!(
        strip(&a).1,
        strip(&c).1,
        "another seed starts from another jittered pose"
    );
}

fn inspect(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_inspect"))
        .args(args)
        .output()
        .expect("runs inspect")
}

#[test]
fn run_cli_writes_report_svg_and_trace() {
    let dir = temp_dir("cli");
    let path = two_target_scenario(&dir);
    let out = dir.join("out");
    let o = inspect(&[
        "run",
        path.to_str().unwrap(),
        "--plan",
        "naive",
        "--seed",
        "2",
        "--max-time",
        "4",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    // 4 s is too short to finish: it ran, but did not complete (exit 1).
    assert_eq!(o.status.code(), Some(1), "{stdout}\n{stderr}");
    assert!(stdout.contains("task time"), "{stdout}");
    assert!(stderr.contains("stance 1/"), "{stderr}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("trial.json")).unwrap()).unwrap();
    assert_eq!(json["plan"]["method"], "naive");
    assert_eq!(json["timed_out"], true);
    assert_eq!(json["completed"], false);
    assert!(
        std::fs::read_to_string(out.join("trial.svg"))
            .unwrap()
            .contains("<polyline")
    );
    let csv = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    assert!(csv.lines().count() > 10, "{csv}");
    // No temporary files left behind.
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let mut sorted = names.clone();
    sorted.sort();
    assert_eq!(
        sorted,
        ["trace.csv", "trial.json", "trial.svg"],
        "{names:?}"
    );
}

#[test]
fn compare_cli_runs_both_plans() {
    let dir = temp_dir("compare");
    let path = two_target_scenario(&dir);
    let out = dir.join("out");
    let o = inspect(&[
        "compare",
        path.to_str().unwrap(),
        "--max-time",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains("task time, pred./meas. (s)"), "{stdout}");
    assert!(stdout.contains("prediction error"), "{stdout}");
    assert!(stdout.contains("n/a"), "{stdout}");
    let c: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("compare.json")).unwrap()).unwrap();
    assert!(c["task_time_reduction_percent"].is_null());
    assert_eq!(c["mip"]["targets"], 2);
    for m in ["mip", "naive"] {
        for f in [
            "walking_s",
            "at_stances_s",
            "predicted_walking_s",
            "predicted_task_time_s",
            "route_deviation_max_m",
        ] {
            assert!(
                c[m][f].as_f64().is_some_and(|x| x >= 0.0),
                "{m}.{f}: {}",
                c[m][f]
            );
        }
    }
    for m in ["mip", "naive"] {
        for f in ["trial.json", "trial.svg", "trace.csv"] {
            assert!(out.join(m).join(f).is_file(), "{m}/{f} missing");
        }
    }
    let naive: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("naive/trial.json")).unwrap())
            .unwrap();
    assert_eq!(naive["plan"]["method"], "naive");
}

#[test]
fn run_cli_rejects_bad_input_and_writes_nothing() {
    let dir = temp_dir("bad");
    // A scenario that does not exist.
    let out = dir.join("out1");
    let o = inspect(&[
        "run",
        dir.join("missing.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("missing.toml"), "{err}");
    assert!(!out.exists(), "nothing written for a bad scenario");
    // A malformed scenario.
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "[vehicle\nname = 1\n").unwrap();
    let o = inspect(&["run", bad.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("bad.toml"));
    assert!(!out.exists());
    // An output directory that cannot be created (its parent is a file).
    let file = dir.join("a_file");
    std::fs::write(&file, "x").unwrap();
    let scenario = two_target_scenario(&dir);
    let o = inspect(&[
        "run",
        scenario.to_str().unwrap(),
        "--out",
        file.join("out").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("output directory"), "{err}");
    // A bad time limit.
    let o = inspect(&[
        "run",
        scenario.to_str().unwrap(),
        "--max-time",
        "0",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--max-time"));
    assert!(!out.exists());
}

/// A stance that faces away from the car is approached and left without touching it: the
/// approach point and the first metres of the walk away lie out from the body, not behind the
/// robot (where the robot used to walk up against the front wheel and turn on the spot into
/// the body).
#[test]
fn stance_facing_away_from_the_car_is_reached_without_contact() {
    let dir = temp_dir("facing-away");
    let path = facing_away_scenario(&dir);
    let (r, _) = trial(&path, 0, 120.0);
    print(&r);
    assert_eq!(r.plan.stances.len(), 1);
    let st = &r.plan.stances[0];
    // The robot's back is to the car's right side (y = -0.925 m).
    assert!(st.centre_m[1] < -1.2 && st.yaw_rad.sin() < -0.9, "{st:?}");
    assert!(r.fall.is_none(), "fell: {:?}", r.fall);
    assert_eq!(r.body_contacts.ticks, 0, "{:?}", r.body_contacts);
    assert!(r.completed && r.targets_scanned == 1);
    assert!(
        r.targets[0].position_error_max_m <= 5e-3,
        "{:?}",
        r.targets[0]
    );
}

/// The acceptance test: the sedan with the MIP plan in at most 185 s (the paper's figure), no
/// fall, no body contact, every target scanned within 2 mm, the base within 0.15 m of the route
/// while walking, and the plan's predicted task time within 10 % of the measured one. About
/// 180 s simulated (40-90 s wall in release).
#[test]
fn sedan_mip_trial_meets_the_papers_time_and_its_own_prediction() {
    let (r, _) = trial(&sedan_dts14_path(), 0, 600.0);
    print(&r);
    assert!(r.fall.is_none(), "fell: {:?}", r.fall);
    assert_eq!(r.body_contacts.ticks, 0, "{:?}", r.body_contacts);
    for t in &r.targets {
        assert!(t.scanned, "{} not scanned: {:?}", t.id, t.reason);
        assert!(
            t.position_error_max_m <= 2e-3,
            "{}: scanner error {} m",
            t.id,
            t.position_error_max_m
        );
    }
    assert!(r.completed);
    assert!(r.task_time_s <= 185.0, "task time {} s", r.task_time_s);
    let error = (r.predicted_task_time_s - r.task_time_s).abs() / r.task_time_s;
    assert!(
        error <= 0.10,
        "predicted {} s, measured {} s",
        r.predicted_task_time_s,
        r.task_time_s
    );
    assert!(
        r.route_deviation_max_m <= 0.15,
        "{} m off the route",
        r.route_deviation_max_m
    );
}
