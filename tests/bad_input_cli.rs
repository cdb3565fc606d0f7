//! The bad inputs a new user tried, end to end through the CLI: each ends within 10 s with exit
//! code 1 or 2 and one message that names the key, its line and the fix (a fine grid, a device
//! or a huge file as the mesh, an impossible speed, a huge dwell, one unreachable target,
//! negative coordinates).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// Longest any of these may take.
const LIMIT: Duration = Duration::from_secs(10);

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("inspect_bad_input_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The sedan with `edit` applied, written as `name` (URDF path made absolute).
fn sedan_with(name: &str, edit: impl Fn(&str) -> String) -> (PathBuf, String) {
    let text = std::fs::read_to_string(scenario::sedan_dts14_path())
        .unwrap()
        .replace(
            "../robots/kuavo_4pro.urdf",
            &robot::kuavo_urdf_path().display().to_string(),
        );
    let text = edit(&text);
    let path = dir().join(name);
    std::fs::write(&path, &text).unwrap();
    (path, text)
}

/// 1-based line of the first line of `text` that starts with `prefix`.
fn line_of(text: &str, prefix: &str) -> usize {
    text.lines()
        .position(|l| l.starts_with(prefix))
        .unwrap_or_else(|| panic!("no line starts with {prefix:?}"))
        + 1
}

struct Run {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

fn inspect(args: &[&str]) -> Run {
    let t0 = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_inspect"))
        .args(args)
        .output()
        .unwrap();
    let took = t0.elapsed();
    let run = Run {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    };
    assert!(took < LIMIT, "{args:?} took {took:?}\n{}", run.stderr);
    run
}

fn check(path: &Path) -> Run {
    inspect(&["scenario", "check", path.to_str().unwrap()])
}

/// Exactly one stderr line is `FILE:LINE:COL: ...` at `line` and holds every part of `parts`.
fn assert_one_located(run: &Run, path: &Path, line: usize, parts: &[&str]) {
    let prefix = format!("{}:{line}:", path.display());
    let hits: Vec<&str> = run
        .stderr
        .lines()
        .filter(|l| l.starts_with(&prefix))
        .collect();
    assert_eq!(
        hits.len(),
        1,
        "want one message at line {line}:\n{}",
        run.stderr
    );
    for p in parts {
        assert!(hits[0].contains(p), "{p:?} not in {}", hits[0]);
    }
}

#[test]
fn a_grid_too_fine_to_sample_is_refused_at_its_line_with_the_cell_that_fits() {
    for (name, cell) in [("fine6.toml", "1e-6"), ("fine4.toml", "0.0005")] {
        let (path, text) = sedan_with(name, |t| {
            t.replace(
                "walking_speed_mps = 0.3\n",
                &format!("walking_speed_mps = 0.3\ngrid_cell_m = {cell}\n"),
            )
        });
        let line = line_of(&text, "grid_cell_m");
        let run = check(&path);
        assert_eq!(run.code, Some(1), "{}", run.stderr);
        assert_one_located(
            &run,
            &path,
            line,
            &[
                "planner.grid_cell_m",
                "the limit is",
                "use grid_cell_m >= 0.005",
            ],
        );
        // The planner refuses it the same way, before allocating anything.
        let out = dir().join("out_fine");
        let plan = inspect(&[
            "plan",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(plan.code, Some(2), "{}", plan.stderr);
        assert!(
            plan.stderr.contains("use grid_cell_m >= 0.005"),
            "{}",
            plan.stderr
        );
        assert!(!out.join("plan.json").exists());
    }
}

#[test]
fn a_device_a_fifo_or_a_huge_file_as_the_mesh_is_refused_without_reading_it() {
    let mesh_line = |file: String| {
        move |t: &str| {
            t.replace(
                "name = \"sedan_dts14\"\n",
                &format!("name = \"sedan_dts14\"\n[vehicle.mesh]\nfile = \"{file}\"\n"),
            )
        }
    };
    let huge = dir().join("huge.stl");
    std::fs::File::create(&huge)
        .unwrap()
        .set_len(300 << 20)
        .unwrap();
    let mut cases = vec![
        (
            "zero.toml",
            "/dev/zero".to_string(),
            "is a device, not a regular file",
        ),
        (
            "huge.toml",
            huge.display().to_string(),
            "is 300 MiB; the limit is 256 MiB: use a smaller file",
        ),
    ];
    let fifo = dir().join("mesh.fifo");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        cases.push(("fifo.toml", fifo.display().to_string(), "is a FIFO"));
    }
    for (name, file, want) in cases {
        let (path, text) = sedan_with(name, mesh_line(file));
        let run = check(&path);
        assert_eq!(run.code, Some(1), "{}", run.stderr);
        assert_one_located(&run, &path, line_of(&text, "file = "), &["mesh file", want]);
    }
    // The scenario file itself, too.
    let run = inspect(&["scenario", "check", "/dev/zero"]);
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert!(
        run.stderr
            .contains("/dev/zero:1:1: the scenario file is a device")
    );
}

#[test]
fn a_speed_beyond_the_robot_and_a_huge_dwell_name_the_range() {
    let (path, text) = sedan_with("fast.toml", |t| {
        t.replace("max_vx_mps = 0.4", "max_vx_mps = 40")
    });
    let run = check(&path);
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert_one_located(
        &run,
        &path,
        line_of(&text, "max_vx_mps"),
        &[
            "controller.max_vx_mps must be in (0, 0.4] m/s",
            "walking limit",
            "got 40",
        ],
    );
    let (path, text) = sedan_with("dwell.toml", |t| {
        t.replacen("dwell_s = 2.0", "dwell_s = 1e308", 1)
    });
    let run = check(&path);
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert_one_located(
        &run,
        &path,
        line_of(&text, "dwell_s = 1e308"),
        &["dwell_s must be in [0, 600] s, got 1e308"],
    );
    assert!(run.stderr.len() < 400, "{}", run.stderr);
}

#[test]
fn a_bad_sensors_key_or_a_negative_sigma_is_located_with_its_fix() {
    let (path, text) = sedan_with("sensors_key.toml", |t| {
        t.replace(
            "[controller]\n",
            "[sensors]\nlatency_ms = 5\n\n[controller]\n",
        )
    });
    let run = check(&path);
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert_one_located(
        &run,
        &path,
        line_of(&text, "latency_ms"),
        &[
            "unknown field `latency_ms`",
            "expected one of",
            "`latency_s`",
        ],
    );
    let (path, text) = sedan_with("sensors_sigma.toml", |t| {
        t.replace(
            "[controller]\n",
            "[sensors]\ngyro_noise_radps = -0.003\n\n[controller]\n",
        )
    });
    let run = check(&path);
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert_one_located(
        &run,
        &path,
        line_of(&text, "gyro_noise_radps"),
        &[
            "sensors.gyro_noise_radps must be in [0, 10] rad/s",
            "got -0.003",
        ],
    );
    // A trial refuses the file the same way, before it simulates anything.
    let out = dir().join("out_sensors");
    let trial = inspect(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(trial.code, Some(2), "{}", trial.stderr);
    assert!(
        trial.stderr.contains(&format!(
            "{}:{}:",
            path.display(),
            line_of(&text, "gyro_noise_radps")
        )),
        "{}",
        trial.stderr
    );
}

#[test]
fn one_unreachable_target_is_diagnosed_once_and_the_rest_planned_when_asked() {
    let (path, text) = sedan_with("high.toml", |t| {
        t.replacen(
            "position = [-1.20, 0.925, 0.70]",
            "position = [-1.20, 0.925, 2.70]",
            1,
        )
    });
    let id_line = line_of(&text, "id = \"door_rl_quarter_gap\"");
    let out = dir().join("out_high");
    let p = path.to_str().unwrap();
    let o = out.to_str().unwrap();
    // Without the flag: exit 2, the target at its line with why and how to fix it, once.
    let run = inspect(&["plan", p, "--out", o]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert_one_located(
        &run,
        &path,
        id_line,
        &[
            "target `door_rl_quarter_gap` is unreachable (reach)",
            "above the arm's reach",
            "the scanner gets within",
            "move the target",
        ],
    );
    assert_eq!(
        run.stderr.matches("door_rl_quarter_gap").count(),
        1,
        "{}",
        run.stderr
    );
    assert!(run.stderr.contains("--skip-unreachable"), "{}", run.stderr);
    assert!(!out.join("plan.json").exists());
    // With it: the other 13 are planned, the skipped one listed on stdout and in plan.json.
    let run = inspect(&["plan", p, "--skip-unreachable", "--out", o]);
    assert_eq!(run.code, Some(1), "{}{}", run.stdout, run.stderr);
    assert!(run.stdout.contains("13 targets"), "{}", run.stdout);
    assert!(
        run.stdout.contains("skipped 1 unreachable target"),
        "{}",
        run.stdout
    );
    assert!(
        run.stdout.contains(&format!(
            "{p}:{id_line}:1: target `door_rl_quarter_gap` is unreachable"
        )),
        "{}",
        run.stdout
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("plan.json")).unwrap()).unwrap();
    assert_eq!(json["targets"].as_array().unwrap().len(), 13);
    let skipped = json["skipped"].as_array().unwrap();
    assert_eq!(skipped.len(), 1);
    assert_eq!(skipped[0]["id"], "door_rl_quarter_gap");
    assert_eq!(skipped[0]["diagnosis"]["blocking"], "reach");
    assert!(skipped[0]["diagnosis"]["closest_m"].as_f64().unwrap() > 0.5);
    // The same test without planning.
    let run = inspect(&["scenario", "check", "--reach", p]);
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert_one_located(&run, &path, id_line, &["unreachable (reach)"]);
    assert_eq!(
        run.stdout.matches("feasible base cells").count(),
        13,
        "{}",
        run.stdout
    );
    // The trial runner reports it once too, at its line.
    let run = inspect(&["run", p, "--out", o]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert_one_located(&run, &path, id_line, &["unreachable (reach)"]);
    assert_eq!(
        run.stderr
            .matches("`door_rl_quarter_gap` is unreachable")
            .count(),
        1,
        "{}",
        run.stderr
    );
}

#[test]
fn negative_numbers_are_coordinates_not_flags() {
    // Parsed as coordinates: each command gets past its arguments to the next check.
    let run = inspect(&["walk", "--to", "-1,0", "--max-time", "0"]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert!(
        run.stderr.contains("--max-time must be in (0, 3600] s"),
        "{}",
        run.stderr
    );
    let out = dir().join("out_ablate");
    let run = inspect(&[
        "ablate",
        "--target",
        "-1,-0.5,-1.57",
        "--max-time",
        "1e308",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert!(run.stderr.contains("got 1e308"), "{}", run.stderr);
    let run = inspect(&["sim", "stand", "--push-n", "-20", "--seconds", "0"]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert!(
        run.stderr.contains("--seconds must be in"),
        "{}",
        run.stderr
    );
    // A bad coordinate names the option and the form.
    let run = inspect(&["walk", "--to", "-1,x"]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert!(
        run.stderr
            .contains("--to \"-1,x\": expected numbers X,Y[,YAW]"),
        "{}",
        run.stderr
    );
    assert_eq!(run.stderr.lines().count(), 1, "{}", run.stderr);
}

#[test]
fn a_flood_of_bad_keys_is_cut_short() {
    let (path, text) = sedan_with("flood.toml", |t| {
        let keys: String = (0..100_000).map(|i| format!("k{i} = 1\n")).collect();
        t.replace("[planner]\n", &format!("[planner]\n{keys}"))
    });
    let run = check(&path);
    assert_eq!(run.code, Some(1), "{}", &run.stderr[..500]);
    let lines: Vec<&str> = run.stderr.lines().collect();
    assert_eq!(lines.len(), 202, "{}", &run.stderr[..500]);
    let first = line_of(&text, "k0 = 1");
    assert!(
        lines[0].starts_with(&format!("{}:{first}:1: unknown field `k0`", path.display())),
        "{}",
        lines[0]
    );
    assert!(lines[200].ends_with("further problems from here on not shown"));
}
