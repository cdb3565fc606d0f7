//! `inspect sweep` end to end: a small sweep (15 short goal walks) writes its report with the
//! per-cell rates, a rerun resumes to the same bytes, a fresh run gives the same report but for
//! its timing, `--require` and `--only` refuse bad input with exit code 2, and a cell below its
//! required rate exits with 1.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sweep_cli_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The small sweep: three cells of five goal walks, cut at 1.5 s (none reaches the goal).
fn sweep(out: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_inspect"))
        .args([
            "sweep",
            "--only",
            "mass=-5%",
            "--only",
            "mass=+5%",
            "--only",
            "payload=1*",
            "--max-time",
            "1.5",
            "--seed",
            "3",
            "--out",
        ])
        .arg(out)
        .args(extra)
        .output()
        .expect("running inspect")
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("an exit code")
}

fn without_timing(json: &str) -> serde_json::Value {
    let mut v: serde_json::Value = serde_json::from_str(json).unwrap();
    v.as_object_mut().unwrap().remove("timing");
    v
}

#[test]
fn a_small_sweep_reports_resumes_and_checks_its_requirements() {
    let dir = out_dir("small");
    let first = sweep(&dir, &[]);
    let stderr = String::from_utf8_lossy(&first.stderr);
    assert_eq!(code(&first), 0, "{stderr}");
    let json = std::fs::read_to_string(dir.join("sweep.json")).unwrap();
    let report: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(report["trials"], 15);
    let cells = report["cells"].as_array().unwrap();
    let names: Vec<&str> = cells.iter().map(|c| c["cell"].as_str().unwrap()).collect();
    assert_eq!(names, ["mass=-5%", "mass=+5%", "payload=1kg"]);
    for c in cells {
        let rate = c["survival_rate"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&rate), "{c}");
        assert_eq!(c["trials"], 5);
        assert!(c["error_median"].as_f64().is_some(), "{c}");
    }
    assert_eq!(report["records"].as_array().unwrap().len(), 15);
    let lines = std::fs::read_to_string(dir.join("results.jsonl")).unwrap();
    assert_eq!(lines.lines().count(), 15);
    let svg = std::fs::read_to_string(dir.join("sweep.svg")).unwrap();
    assert_eq!(svg.matches(r#"class="bar""#).count(), 3);
    let stdout = String::from_utf8_lossy(&first.stdout);
    assert!(
        stdout.contains("payload=1kg") && stdout.contains("15 trials"),
        "{stdout}"
    );

    // A rerun resumes: nothing to run, the same bytes.
    let again = sweep(&dir, &[]);
    assert_eq!(code(&again), 0);
    assert!(String::from_utf8_lossy(&again.stderr).contains("15 already in"));
    assert_eq!(
        std::fs::read_to_string(dir.join("sweep.json")).unwrap(),
        json
    );

    // A fresh run of the same arguments: the same report but for the wall clock.
    let fresh_dir = out_dir("fresh");
    assert_eq!(code(&sweep(&fresh_dir, &[])), 0);
    let fresh = std::fs::read_to_string(fresh_dir.join("sweep.json")).unwrap();
    assert_eq!(without_timing(&fresh), without_timing(&json));
    assert_eq!(
        std::fs::read_to_string(fresh_dir.join("sweep.svg")).unwrap(),
        svg
    );

    // Requirements: the goal walks are cut short, so no trial reaches the goal and every
    // cell's rate is 0: a required 0 passes, any positive rate fails.
    assert_eq!(code(&sweep(&dir, &["--require", "mass=*=0"])), 0);
    let short = sweep(&dir, &["--require", "payload=1kg=0.5"]);
    assert_eq!(code(&short), 1);
    assert!(String::from_utf8_lossy(&short.stdout).contains("payload=1kg survival 0.00"));
    for (bad, says) in [
        ("payload=1kg=1.1", "outside [0, 1]"),
        ("friction=0.4=0.5", "not a cell of this sweep"),
        ("payload=1kg", "not a number"),
    ] {
        let o = sweep(&dir, &["--require", bad]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(code(&o), 2, "{bad}: {err}");
        assert!(
            err.contains("--require") && err.contains(says),
            "{bad}: {err}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&fresh_dir);
}

#[test]
fn a_pattern_matching_no_cell_is_refused_with_the_cell_list() {
    let dir = out_dir("bad_only");
    let o = Command::new(env!("CARGO_BIN_EXE_inspect"))
        .args([
            "sweep",
            "--only",
            "friction=0.4",
            "--only",
            "gravity=*",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(code(&o), 2, "{err}");
    assert!(
        err.contains("--only") && err.contains("`gravity=*`"),
        "{err}"
    );
    assert!(
        err.contains("push_lateral=100N") && err.contains("cmd=vx0.2,vy-0.2,yaw0.4"),
        "{err}"
    );
    assert!(!dir.exists(), "nothing is written on bad input");
    let bad_cap = Command::new(env!("CARGO_BIN_EXE_inspect"))
        .args(["sweep", "--max-time=-1", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(code(&bad_cap), 2);
    assert!(String::from_utf8_lossy(&bad_cap.stderr).contains("--max-time"));
}
