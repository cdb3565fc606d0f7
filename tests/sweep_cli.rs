//! `inspect sweep` end to end: a small sweep (15 short goal walks) writes its report with the
//! per-cell rates, a rerun resumes to the same bytes, a fresh run gives the same report but for
//! its timing, `--require` and `--only` refuse bad input with exit code 2, and a cell below its
//! required rate exits with 1; the same sweep as 3 shards merged gives the unsharded report but
//! for its timing and the same figure, and merge refuses missing, doubled, mixed and unfinished
//! shards. Scan holds without sensor noise and with the default noise and 10 ms of latency
//! scan their targets and report the scanner error, larger with the noise.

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

#[test]
fn sweep_shards_merge_to_the_unsharded_report() {
    let base = out_dir("merge");
    // Two goal-walk cells and one command cell: 12 trials, cut at 1.5 s.
    let small = |out: &Path, extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_inspect"))
            .args([
                "sweep",
                "--only",
                "mass=+5%",
                "--only",
                "payload=1kg",
                "--only",
                "cmd=vx0.2,vy0,yaw0",
                "--max-time",
                "1.5",
                "--seed",
                "5",
                "--out",
            ])
            .arg(out)
            .args(extra)
            .output()
            .expect("running inspect")
    };
    let merge = |dirs: &[&Path], out: &Path| {
        Command::new(env!("CARGO_BIN_EXE_inspect"))
            .arg("merge")
            .args(dirs)
            .arg("--out")
            .arg(out)
            .output()
            .expect("running inspect")
    };
    let whole = base.join("whole");
    let o = small(&whole, &[]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let whole_table = String::from_utf8_lossy(&o.stdout).into_owned();
    let json = std::fs::read_to_string(whole.join("sweep.json")).unwrap();
    let svg = std::fs::read(whole.join("sweep.svg")).unwrap();

    let shards: Vec<PathBuf> = (0..3).map(|i| base.join(format!("s{i}"))).collect();
    for (i, d) in shards.iter().enumerate() {
        let o = small(d, &["--shard", &format!("{i}/3")]);
        assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
        assert!(!d.join("sweep.json").exists(), "a shard writes no report");
    }
    let merged = base.join("merged");
    // In another order than the shards' indices.
    let o = merge(&[&shards[2], &shards[0], &shards[1]], &merged);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(code(&o), 0, "{err}");
    let merged_json = std::fs::read_to_string(merged.join("sweep.json")).unwrap();
    assert_eq!(without_timing(&merged_json), without_timing(&json));
    let timing = &serde_json::from_str::<serde_json::Value>(&merged_json).unwrap()["timing"];
    assert!(
        timing["trial_wall_s_total"].as_f64().unwrap() > 0.0,
        "{timing}"
    );
    assert!(
        std::fs::read(merged.join("sweep.svg")).unwrap() == svg,
        "merged sweep.svg differs"
    );
    // The same summary table as the unsharded run prints.
    let merged_table = String::from_utf8_lossy(&o.stdout);
    assert!(
        merged_table.starts_with(&whole_table),
        "{merged_table}\nvs\n{whole_table}"
    );
    assert_eq!(
        std::fs::read_to_string(merged.join("results.jsonl"))
            .unwrap()
            .lines()
            .count(),
        12
    );

    // A shard missing, a shard twice, shards of other arguments, an unfinished shard.
    let refused = |dirs: &[&Path], says: &str| {
        let o = merge(dirs, &base.join("refused"));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(code(&o), 2, "{says}: {err}");
        assert!(err.contains(says), "{says}: {err}");
        assert!(!base.join("refused").join("sweep.json").exists());
    };
    refused(&[&shards[0], &shards[2]], "1/3 missing");
    refused(
        &[&shards[0], &shards[1], &shards[1], &shards[2]],
        "given twice",
    );
    let other = base.join("other");
    std::fs::create_dir_all(&other).unwrap();
    let manifest = std::fs::read_to_string(shards[1].join("manifest.json")).unwrap();
    let mut m: serde_json::Value = serde_json::from_str(&manifest).unwrap();
    m["args"]["seed"] = 6.into();
    std::fs::write(other.join("manifest.json"), m.to_string()).unwrap();
    std::fs::copy(shards[1].join("results.jsonl"), other.join("results.jsonl")).unwrap();
    refused(&[&shards[0], &other, &shards[2]], "seed: there 5, now 6");
    let lines = std::fs::read_to_string(shards[1].join("results.jsonl")).unwrap();
    std::fs::write(
        other.join("manifest.json"),
        std::fs::read(shards[1].join("manifest.json")).unwrap(),
    )
    .unwrap();
    std::fs::write(other.join("results.jsonl"), &lines[..lines.len() - 10]).unwrap();
    refused(&[&shards[0], &other, &shards[2]], "has not finished");
    let last = lines.trim_end().rfind('\n').map_or(0, |i| i + 1);
    std::fs::write(other.join("results.jsonl"), &lines[..last]).unwrap();
    refused(
        &[&shards[0], &other, &shards[2]],
        "lack 1 of the run's 12 trials",
    );
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn scan_holds_without_and_with_sensor_noise_report_the_scanner_error() {
    let dir = out_dir("scan");
    let o = Command::new(env!("CARGO_BIN_EXE_inspect"))
        .args([
            "sweep",
            "--suite",
            "scan",
            "--only",
            "noise=x0,latency=0ms",
            "--only",
            "noise=x1,latency=10ms",
            "--out",
        ])
        .arg(&dir)
        .output()
        .expect("running inspect");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(code(&o), 0, "{stderr}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(report["trials"], 10);
    let cells = report["cells"].as_array().unwrap();
    let mut medians_m = Vec::new();
    for (c, bound_m) in cells.iter().zip([0.001, 0.002]) {
        assert_eq!(c["family"], "sensing", "{c}");
        assert_eq!(c["error_metric"], "scanner_error_max_m", "{c}");
        assert_eq!(c["passed"], 5, "every target scanned without a fall: {c}");
        let max_m = c["error_max"].as_f64().expect("an error figure");
        assert!(max_m > 0.0 && max_m < bound_m, "{c}");
        medians_m.push(c["error_median"].as_f64().unwrap());
    }
    assert!(
        medians_m[1] > medians_m[0],
        "the sensors' noise shows in the scanner error: {medians_m:?}"
    );
    for r in report["records"].as_array().unwrap() {
        let o = &r["outcome"];
        assert!(o["final_base"].is_null(), "{r}");
        let max_m = o["scanner_error_max_m"].as_f64().expect("measured");
        let mean_m = o["scanner_error_mean_m"].as_f64().expect("measured");
        assert!(mean_m <= max_m, "{r}");
    }
    let svg = std::fs::read_to_string(dir.join("sweep.svg")).unwrap();
    assert!(svg.contains("Scan holds: largest scanner position error"));
    assert_eq!(svg.matches(r#"class="error""#).count(), 2);
    let _ = std::fs::remove_dir_all(&dir);
}
