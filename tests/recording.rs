//! The 3D recording of a trial (`--record FILE.rrd`, feature `rerun`): the file is read back with
//! the SDK's own decoder and checked against the trial's report (entity paths, one frame per
//! 20 ms of simulated time, one CoM prediction per MPC solve, the time range), and the trial's
//! outputs are the same bytes with and without the recording, wall-clock fields aside.
#![cfg(feature = "rerun")]

use re_log_encoding::DecoderApp;
use re_sdk::log::{Chunk, LogMsg};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use testbed::recording::{LOADED_JOINTS, TIMELINE, path_part};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("inspect-recording-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The sedan's body and settings with two door-gap targets on its left side (as in
/// tests/inspection_trial.rs): about 30 s of simulated time.
fn two_target_scenario(dir: &Path) -> PathBuf {
    let sedan = std::fs::read_to_string(scenario::sedan_dts14_path()).unwrap();
    let head = &sedan[..sedan.find("[[targets]]").unwrap()];
    let urdf = repo().join("scenarios/robots/kuavo_4pro.urdf");
    let start = "start = { x_m = -3.8, y_m = 2.2, yaw_rad = 0.0 }";
    let end = "end = { x_m = -3.8, y_m = -2.2, yaw_rad = 0.0 }";
    assert!(
        head.contains(start) && head.contains(end),
        "the sedan's start or end changed"
    );
    let head = head
        .replace(
            "urdf = \"../robots/kuavo_4pro.urdf\"",
            &format!("urdf = {:?}", urdf.to_str().unwrap()),
        )
        .replace(
            start,
            "start = { x_m = 1.3, y_m = 1.75, yaw_rad = -1.5707963267948966 }",
        )
        .replace(
            end,
            "end = { x_m = -0.9, y_m = 1.75, yaw_rad = -1.5707963267948966 }",
        );
    let mut text = head;
    for (id, x) in [("fender_door_fl_gap", 0.95), ("door_rl_quarter_gap", -1.20)] {
        text += &format!(
            "\n[[targets]]\nid = \"{id}\"\nkind = \"gap\"\nposition = [{x}, 0.925, 0.70]\n\
             normal = [0.0, 1.0, 0.0]\ngap_direction = [0.0, 0.0, 1.0]\nstandoff_m = 0.12\n\
             dwell_s = 1.0\nroll_free = true\n"
        );
    }
    let path = dir.join("two_targets.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn inspect(args: &[&str]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_inspect"))
        .args(args)
        .output()
        .expect("inspect runs");
    assert!(
        out.status.code().is_some_and(|c| c <= 1),
        "inspect {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// `json` without its lines of wall-clock fields.
fn without_wall_clock(json: &str) -> String {
    const WALL_CLOCK: [&str; 7] = [
        "\"wall_s\":",
        "\"real_time_factor\":",
        "\"planning_s\":",
        "\"median_s\":",
        "\"p99_s\":",
        "\"mpc_median_s\":",
        "\"mpc_p99_s\":",
    ];
    json.lines()
        .filter(|l| !WALL_CLOCK.iter().any(|f| l.trim_start().starts_with(f)))
        .chain(std::iter::once(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// What a recording holds, by entity path: temporal rows and their times on [`TIMELINE`], s;
/// and the entity paths with static data.
#[derive(Default)]
struct Decoded {
    times_s: BTreeMap<String, Vec<f64>>,
    statics: Vec<String>,
}

fn decode(path: &Path) -> Decoded {
    let file = std::io::BufReader::new(std::fs::File::open(path).expect("recording exists"));
    let mut d = Decoded::default();
    for msg in DecoderApp::decode_lazy(file) {
        let LogMsg::ArrowMsg(_, arrow) = msg.expect("the recording decodes") else {
            continue;
        };
        let chunk = Chunk::from_arrow_msg(&arrow).expect("a chunk");
        let entity = chunk.entity_path().to_string();
        let entity = entity.trim_start_matches('/').to_string();
        if chunk.is_static() {
            d.statics.push(entity);
            continue;
        }
        let (_, column) = chunk
            .timelines()
            .iter()
            .find(|(name, _)| name.as_str() == TIMELINE)
            .expect("temporal data is on the simulated-time timeline");
        assert_eq!(column.times_buffer().len(), chunk.num_rows());
        let times = d.times_s.entry(entity).or_default();
        times.extend(column.times_buffer().iter().map(|ns| *ns as f64 * 1e-9));
    }
    for times in d.times_s.values_mut() {
        times.sort_by(f64::total_cmp);
    }
    d
}

/// `inspect run --record` on two targets: the report is the same as without the recording, and
/// the recording holds the trial.
#[test]
fn run_records_the_trial_without_changing_it() {
    let dir = temp_dir("run");
    let scenario = two_target_scenario(&dir);
    let scenario = scenario.to_str().unwrap();
    let (plain, recorded) = (dir.join("plain"), dir.join("recorded"));
    let rrd = dir.join("recorded/two_targets.rrd");
    let base = ["run", scenario, "--seed", "3", "--max-time", "90", "--out"];
    let mut args = base.to_vec();
    args.push(plain.to_str().unwrap());
    inspect(&args);
    let mut args = base.to_vec();
    args.extend([
        recorded.to_str().unwrap(),
        "--record",
        rrd.to_str().unwrap(),
    ]);
    let out = inspect(&args);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("two_targets.rrd"), "{stdout}");

    let read = |d: &Path, f: &str| std::fs::read_to_string(d.join(f)).unwrap();
    let (json_plain, json_recorded) = (read(&plain, "trial.json"), read(&recorded, "trial.json"));
    assert_eq!(
        without_wall_clock(&json_plain),
        without_wall_clock(&json_recorded),
        "trial.json differs with --record"
    );
    assert!(json_plain.lines().count() - without_wall_clock(&json_plain).lines().count() <= 6);
    assert_eq!(read(&plain, "trace.csv"), read(&recorded, "trace.csv"));

    let report: serde_json::Value = serde_json::from_str(&json_recorded).unwrap();
    check_recording(&decode(&rrd), &report);
}

fn check_recording(d: &Decoded, report: &serde_json::Value) {
    let sim_time_s = report["sim_time_s"].as_f64().unwrap();
    let has = |p: &str| d.times_s.contains_key(p) || d.statics.iter().any(|s| s == p);
    let model = robot::Model::from_urdf_file(repo().join("scenarios/robots/kuavo_4pro.urdf"))
        .expect("the robot model loads");
    let mut expected = vec![
        "world/vehicle/0".to_string(),
        "world/targets/normals".into(),
        "world/plan/route".into(),
        "world/plan/stances".into(),
        "world/plan/tolerance_circles".into(),
        "world/plan/goal".into(),
        "world/robot/scanner".into(),
        "world/contacts/feet".into(),
        "world/contacts/foot_forces".into(),
        "world/walked_path".into(),
        "world/mpc/com_prediction".into(),
        "plots/base_velocity/vx".into(),
        "plots/base_velocity/vx_command".into(),
        "plots/base_velocity/yaw_rate".into(),
    ];
    for t in report["targets"].as_array().unwrap() {
        let id = path_part(t["id"].as_str().unwrap());
        expected.push(format!("world/targets/{id}"));
        expected.push(format!("plots/scanner_error_mm/{id}"));
    }
    for b in &model.bodies {
        expected.push(format!("world/robot/{}", path_part(&b.name)));
        if !b.collisions.is_empty() {
            expected.push(format!("world/robot/{}/0", path_part(&b.name)));
        }
    }
    for p in &expected {
        assert!(has(p), "the recording lacks `{p}`");
    }
    let torque = d
        .times_s
        .keys()
        .filter(|k| k.starts_with("plots/torque_ratio/"));
    assert_eq!(torque.count(), LOADED_JOINTS);

    // One frame every 20 ms of the trial, each body's pose in every frame.
    let frames = (sim_time_s / 0.02 + 1e-6).floor() as usize;
    for b in &model.bodies {
        let t = &d.times_s[&format!("world/robot/{}", path_part(&b.name))];
        assert_eq!(t.len(), frames, "frames of {}", b.name);
        assert!((t[0] - 0.02).abs() < 1e-6, "first frame at {} s", t[0]);
        let last = *t.last().unwrap();
        assert!(last <= sim_time_s + 1e-6 && sim_time_s - last < 0.02 + 1e-6);
        assert!(t.windows(2).all(|w| (w[1] - w[0] - 0.02).abs() < 1e-6));
    }
    assert_eq!(d.times_s["plots/base_velocity/vx"].len(), frames);
    // One CoM prediction per MPC solve, all within the trial.
    let mpc = &d.times_s["world/mpc/com_prediction"];
    assert_eq!(mpc.len() as u64, report["mpc"]["solves"].as_u64().unwrap());
    assert!(mpc[0] >= 0.0 && *mpc.last().unwrap() <= sim_time_s);
    // The scanner error is plotted during each scanned target's hold, at the frame rate.
    for t in report["targets"].as_array().unwrap() {
        if !t["scanned"].as_bool().unwrap() {
            continue;
        }
        let id = path_part(t["id"].as_str().unwrap());
        let e = &d.times_s[&format!("plots/scanner_error_mm/{id}")];
        assert!(e.len() >= 50, "{id}: {} samples over a 1 s dwell", e.len());
        assert!(e[0] >= t["start_t_s"].as_f64().unwrap());
    }
}

/// `inspect walk --record`: the printed report is the same with the recording, which has the
/// robot's frames and no vehicle.
#[test]
fn walk_records_the_trial_without_changing_it() {
    let dir = temp_dir("walk");
    let rrd = dir.join("walk.rrd");
    let base = ["walk", "--to", "0.6,0.2", "--max-time", "20", "--json"];
    let plain = inspect(&base);
    let mut args = base.to_vec();
    args.extend(["--record", rrd.to_str().unwrap()]);
    let recorded = inspect(&args);
    let (a, b) = (
        String::from_utf8_lossy(&plain.stdout),
        String::from_utf8_lossy(&recorded.stdout),
    );
    let json_end = |s: &str| s[..s.rfind('}').unwrap() + 1].to_string();
    assert_eq!(
        without_wall_clock(&json_end(&a)),
        without_wall_clock(&json_end(&b))
    );
    let report: serde_json::Value = serde_json::from_str(&json_end(&b)).unwrap();
    let d = decode(&rrd);
    assert!(d.statics.iter().all(|s| !s.starts_with("world/vehicle")));
    let base_link = d
        .times_s
        .iter()
        .find(|(k, _)| k.starts_with("world/robot/") && k.matches('/').count() == 2)
        .map(|(_, t)| t)
        .expect("a body's poses");
    let reached_s = report["time_s"].as_f64().unwrap();
    assert!(base_link.len() as f64 >= reached_s / 0.02 - 1.0);
    assert!(d.times_s.contains_key("world/mpc/com_prediction"));
}
