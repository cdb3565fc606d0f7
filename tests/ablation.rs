//! The single-step ablation (`testbed::ablation`, `inspect ablate`): reproducible output, the
//! documented start distribution shared by both conditions, the figure, and the accuracy property
//! of the single-step planner (random starts in the distribution end within 2 cm and 2 deg).

use controller::Pose2;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use std::path::Path;
use std::process::Command;
use std::sync::Mutex;
use testbed::ablation::{
    AblationConfig, AblationReport, AblationTrial, Condition, ConditionReport, ConditionSummary,
    ConfigRecord, draw_starts, run_ablation, svg,
};
use testbed::trial::{WalkTask, WalkTrialConfig, run_walk_trial};

fn run_cli(out: &Path, seed: &str) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_inspect"))
        .args([
            "ablate",
            "--trials",
            "2",
            "--seed",
            seed,
            "--max-time",
            "1.5",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap()
}

fn count_points(svg_text: &str) -> (usize, usize, usize) {
    let doc = roxmltree::Document::parse(svg_text).expect("the SVG parses as XML");
    let mut single = 0;
    let mut velocity = 0;
    let mut fell = 0;
    for n in doc.descendants() {
        let Some(class) = n.attribute("class") else {
            continue;
        };
        let words: Vec<&str> = class.split_whitespace().collect();
        if words.first() != Some(&"point") {
            continue;
        }
        if words.contains(&"single-step") {
            single += 1;
        }
        if words.contains(&"velocity-only") {
            velocity += 1;
        }
        if words.contains(&"fell") {
            fell += 1;
        }
    }
    (single, velocity, fell)
}

/// (a) The same seed gives the same `ablation.json` byte for byte (and the same figure); the exit
/// code agrees with the falls in the report; the figure has one marker per trial.
#[test]
fn same_seed_gives_identical_ablation_json() {
    let base = std::env::temp_dir().join(format!("inspect_ablate_cli_{}", std::process::id()));
    let (a, b) = (base.join("a"), base.join("b"));
    let runs = [run_cli(&a, "7"), run_cli(&b, "7")];
    for r in &runs {
        let stdout = String::from_utf8_lossy(&r.stdout);
        let stderr = String::from_utf8_lossy(&r.stderr);
        assert!(
            matches!(r.status.code(), Some(0 | 1)),
            "status {:?}\n{stderr}",
            r.status
        );
        for row in ["single-step", "velocity-only", "median"] {
            assert!(stdout.contains(row), "no {row} in the table:\n{stdout}");
        }
        assert!(stderr.contains("trials/s"), "no timing line:\n{stderr}");
    }
    let json_a = std::fs::read(a.join("ablation.json")).unwrap();
    let json_b = std::fs::read(b.join("ablation.json")).unwrap();
    assert!(json_a == json_b, "ablation.json differs between two runs");
    let svg_a = std::fs::read(a.join("ablation.svg")).unwrap();
    assert_eq!(svg_a, std::fs::read(b.join("ablation.svg")).unwrap());
    assert!(!a.join(".ablation.json.tmp").exists());

    let v: serde_json::Value = serde_json::from_slice(&json_a).unwrap();
    assert_eq!(v["config"]["seed"], 7);
    assert_eq!(v["starts"].as_array().unwrap().len(), 2);
    let conds = v["conditions"].as_array().unwrap();
    assert_eq!(conds.len(), 2);
    assert_eq!(conds[0]["condition"], "single_step");
    assert_eq!(conds[0]["single_step_enabled"], true);
    assert_eq!(conds[1]["condition"], "velocity_only");
    assert_eq!(conds[1]["single_step_enabled"], false);
    let falls: u64 = conds
        .iter()
        .map(|c| c["summary"]["falls"].as_u64().unwrap())
        .sum();
    assert_eq!(runs[0].status.code(), Some(if falls == 0 { 0 } else { 1 }));
    for c in conds {
        let trials = c["trials"].as_array().unwrap();
        assert_eq!(trials.len(), 2);
        for (i, t) in trials.iter().enumerate() {
            assert_eq!(t["index"], i);
            for key in [
                "start",
                "final_pose",
                "error_m",
                "error_yaw_rad",
                "time_s",
                "fell",
                "steps",
            ] {
                assert!(t.get(key).is_some(), "trial lacks {key}");
            }
        }
        for key in ["mean", "median", "p95", "max"] {
            assert!(c["summary"]["error_m"].get(key).is_some() || falls > 0);
        }
    }
    let text = String::from_utf8(svg_a).unwrap();
    assert_eq!(count_points(&text), (2, 2, falls as usize));
    // A different seed draws different starts.
    let mut cfg = AblationConfig {
        trials: 2,
        seed: 7,
        ..AblationConfig::default()
    };
    let s7 = draw_starts(&cfg);
    cfg.seed = 8;
    assert_ne!(s7, draw_starts(&cfg));
    let _ = std::fs::remove_dir_all(&base);
}

/// (b) The starts follow the documented distribution: inside the disc and the heading interval,
/// area-uniform (half of them inside radius R / sqrt 2), headings and directions balanced, the
/// same for the same seed.
#[test]
fn start_poses_follow_the_documented_distribution() {
    let cfg = AblationConfig {
        trials: 4000,
        seed: 11,
        ..AblationConfig::default()
    };
    let starts = draw_starts(&cfg);
    assert_eq!(starts.len(), 4000);
    assert_eq!(starts, draw_starts(&cfg));
    let n = starts.len() as f64;
    let r = |p: &Pose2| p.x_m.hypot(p.y_m);
    for p in &starts {
        assert!(r(p) <= cfg.start_radius_m + 1e-12, "{p:?} outside the disc");
        assert!(
            p.yaw_rad.abs() <= cfg.start_yaw_max_rad,
            "{p:?} yaw too large"
        );
    }
    // Area-uniform: P(r < R / sqrt 2) = 1/2 (a radius-uniform draw would give 0.71); the binomial
    // standard deviation at n = 4000 is 0.008.
    let inner = starts
        .iter()
        .filter(|p| r(p) < cfg.start_radius_m / 2f64.sqrt())
        .count() as f64
        / n;
    assert!((inner - 0.5).abs() < 0.03, "inner fraction {inner}");
    let right = starts.iter().filter(|p| p.x_m > 0.0).count() as f64 / n;
    let up = starts.iter().filter(|p| p.y_m > 0.0).count() as f64 / n;
    assert!((right - 0.5).abs() < 0.03 && (up - 0.5).abs() < 0.03);
    // Uniform heading: mean 0, P(|yaw| < max / 2) = 1/2.
    let mean_yaw = starts.iter().map(|p| p.yaw_rad).sum::<f64>() / n;
    assert!(mean_yaw.abs() < 0.02, "mean yaw {mean_yaw}");
    let small = starts
        .iter()
        .filter(|p| p.yaw_rad.abs() < cfg.start_yaw_max_rad / 2.0)
        .count() as f64
        / n;
    assert!((small - 0.5).abs() < 0.03, "small-yaw fraction {small}");
    // The first trials of a longer run are the trials of a shorter one.
    let short = draw_starts(&AblationConfig { trials: 5, ..cfg });
    assert_eq!(short[..], starts[..5]);
}

/// (b) Both conditions walk from the same drawn starts (the simulator starts exactly there), the
/// progress callback counts every trial, and the conditions differ only in the single-step switch.
#[test]
fn both_conditions_share_the_start_poses() {
    let cfg = AblationConfig {
        trials: 3,
        seed: 5,
        max_time_s: 0.3,
        ..AblationConfig::default()
    };
    let calls = Mutex::new(Vec::new());
    let report = run_ablation(&cfg, &|done, total| {
        calls.lock().unwrap().push((done, total));
    })
    .unwrap();
    let mut calls = calls.into_inner().unwrap();
    calls.sort();
    assert_eq!(calls, (1..=6).map(|d| (d, 6)).collect::<Vec<_>>());
    let drawn = draw_starts(&cfg);
    assert_eq!(report.starts.len(), 3);
    for (i, p) in drawn.iter().enumerate() {
        assert_eq!(report.starts[i], [p.x_m, p.y_m, p.yaw_rad]);
        for c in Condition::ALL {
            let t = &report.condition(c).unwrap().trials[i];
            assert_eq!(t.index, i);
            for k in 0..3 {
                assert!(
                    (t.start[k] - report.starts[i][k]).abs() < 1e-9,
                    "{c} trial {i}: measured start {:?} vs drawn {:?}",
                    t.start,
                    report.starts[i]
                );
            }
        }
    }
    assert!(
        report
            .condition(Condition::SingleStep)
            .unwrap()
            .single_step_enabled
    );
    assert!(
        !report
            .condition(Condition::VelocityOnly)
            .unwrap()
            .single_step_enabled
    );
}

fn synthetic_trial(index: usize, dx_m: f64, dy_m: f64, fell: bool) -> AblationTrial {
    AblationTrial {
        index,
        start: [0.0; 3],
        final_pose: [1.0 + dx_m, dy_m, 0.0],
        error_m: dx_m.hypot(dy_m),
        error_yaw_rad: 0.01,
        time_s: 5.0,
        reached: !fell,
        fell,
        steps: 10,
    }
}

fn synthetic_condition(condition: Condition, trials: Vec<AblationTrial>) -> ConditionReport {
    ConditionReport {
        condition,
        single_step_enabled: condition.single_step_enabled(),
        summary: ConditionSummary::of(&trials),
        trials,
    }
}

/// (d) The figure parses as XML and has one marker per trial (fallen trials marked), the
/// tolerance circle with the requested radius, a scale bar, and one box per condition.
#[test]
fn figure_parses_and_has_one_marker_per_trial() {
    let single: Vec<AblationTrial> = (0..7)
        .map(|i| synthetic_trial(i, 0.002 * i as f64, -0.001 * i as f64, false))
        .collect();
    let mut velocity: Vec<AblationTrial> = (0..7)
        .map(|i| synthetic_trial(i, 0.03 + 0.01 * i as f64, 0.04 - 0.02 * i as f64, false))
        .collect();
    velocity[3] = synthetic_trial(3, -0.4, 0.2, true);
    velocity[5] = synthetic_trial(5, 0.3, 0.0, false); // an outlier of the box plot
    let report = AblationReport {
        config: ConfigRecord {
            trials: 7,
            seed: 3,
            target: [1.0, 0.0, 0.0],
            start_radius_m: 0.3,
            start_yaw_max_rad: 0.3,
            max_time_s: 20.0,
            controller: controller::ControllerSettings::default(),
        },
        starts: vec![[0.0; 3]; 7],
        conditions: vec![
            synthetic_condition(Condition::SingleStep, single),
            synthetic_condition(Condition::VelocityOnly, velocity),
        ],
    };
    let text = svg::render(&report, 0.05);
    assert_eq!(count_points(&text), (7, 7, 1));
    let doc = roxmltree::Document::parse(&text).unwrap();
    let with_class = |c: &str| {
        doc.descendants()
            .filter(|n| {
                n.attribute("class")
                    .is_some_and(|a| a.split(' ').any(|w| w == c))
            })
            .count()
    };
    assert_eq!(with_class("box"), 2);
    assert_eq!(with_class("scale-bar"), 1);
    assert_eq!(with_class("outlier"), 1);
    assert!(text.contains(" cm</text>"));
    // The tolerance circle's radius is 5 cm on the scatter's scale: the plot half-width (180 px)
    // spans 1.15 x the largest offset from the target (0.4 m, the fallen trial).
    let circle = doc
        .descendants()
        .find(|n| n.tag_name().name() == "circle" && n.attribute("class") == Some("tolerance"))
        .expect("tolerance circle");
    let r_px: f64 = circle.attribute("r").unwrap().parse().unwrap();
    let expected_px = 0.05 * 180.0 / (0.4 * 1.15);
    assert!(
        (r_px - expected_px).abs() < 0.01,
        "r {r_px} px vs {expected_px}"
    );
}

fn start_in_disc(u: f64, phi_rad: f64, yaw_rad: f64) -> Pose2 {
    let r_m = AblationConfig::default().start_radius_m * u.sqrt();
    Pose2 {
        x_m: r_m * phi_rad.cos(),
        y_m: r_m * phi_rad.sin(),
        yaw_rad,
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 4,
        max_shrink_iters: 0,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(2),
        ..ProptestConfig::default()
    })]

    /// (c) With single-step control, a random start in the ablation's distribution ends within
    /// 2 cm and 2 deg of the target, without a fall.
    #[test]
    fn single_step_reaches_the_target_from_random_starts(
        u in 0.0f64..1.0,
        phi_rad in 0.0f64..std::f64::consts::TAU,
        yaw_rad in -0.3f64..0.3,
    ) {
        let ab = AblationConfig::default();
        let mut cfg = WalkTrialConfig::new(WalkTask::Goal(ab.target));
        cfg.start = Some(start_in_disc(u, phi_rad, yaw_rad));
        cfg.max_time_s = ab.max_time_s;
        cfg.controller.single_step_enabled = true;
        let r = run_walk_trial(&cfg).unwrap();
        prop_assert!(!r.fell, "fell from {:?}", cfg.start);
        prop_assert!(
            r.error_m <= 0.02,
            "final error {:.4} m from {:?} (final {:?})",
            r.error_m,
            cfg.start,
            r.final_base
        );
        prop_assert!(
            r.error_yaw_rad.abs() <= 2f64.to_radians(),
            "final yaw error {:.2} deg from {:?}",
            r.error_yaw_rad.to_degrees(),
            cfg.start
        );
    }
}
