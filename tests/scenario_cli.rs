//! `inspect scenario check|preview|random` end to end.

use std::path::PathBuf;
use std::process::Command;

fn inspect() -> Command {
    Command::new(env!("CARGO_BIN_EXE_inspect"))
}

fn sedan() -> PathBuf {
    scenario::sedan_dts14_path()
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("inspect_scenario_cli_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn check_prints_the_sedan_summary() {
    let out = inspect()
        .args(["scenario", "check"])
        .arg(sedan())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(stdout.lines().count(), 1, "{stdout}");
    assert!(stdout.contains("14 targets (13 gap, 1 flush)"), "{stdout}");
    assert!(stdout.contains("body 4.80 x 1.85 x 1.45 m"), "{stdout}");
}

#[test]
fn check_and_preview_fail_on_a_bad_file_and_write_nothing() {
    let text = std::fs::read_to_string(sedan())
        .unwrap()
        .replace("normal = [0.0, 1.0, 0.0]", "normal = [0.0, 1.5, 0.0]");
    let bad = temp("bad.toml");
    // Next to the sedan's URDF path: copy the relative layout by pointing at the absolute URDF.
    let urdf = robot::kuavo_urdf_path();
    let text = text.replace("../robots/kuavo_4pro.urdf", &urdf.display().to_string());
    std::fs::write(&bad, text).unwrap();
    let out = inspect()
        .args(["scenario", "check"])
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let located: Vec<&str> = stderr
        .lines()
        .filter(|l| l.contains("not a unit vector"))
        .collect();
    assert_eq!(located.len(), 5, "{stderr}");
    for l in located {
        let mut parts = l.splitn(4, ':');
        assert_eq!(parts.next(), Some(bad.display().to_string().as_str()));
        assert!(parts.next().unwrap().parse::<usize>().is_ok(), "{l}");
        assert!(parts.next().unwrap().parse::<usize>().is_ok(), "{l}");
    }
    let svg = temp("bad.svg");
    let out = inspect()
        .args(["scenario", "preview"])
        .arg(&bad)
        .arg("--out")
        .arg(&svg)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(!svg.exists());
}

#[test]
fn preview_draws_every_target() {
    let svg = temp("sedan.svg");
    let out = inspect()
        .args(["scenario", "preview"])
        .arg(sedan())
        .arg("--out")
        .arg(&svg)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
    let s = scenario::Scenario::load(sedan()).unwrap();
    for t in &s.targets {
        // Once in the top view and once in the side view.
        assert_eq!(
            text.matches(&format!(">{}</text>", t.id)).count(),
            2,
            "{}",
            t.id
        );
    }
    assert!(text.contains(">start (") && text.contains(">end ("));
}

#[test]
fn random_is_deterministic_and_loadable() {
    let run = |seed: &str| {
        let out = inspect()
            .args(["scenario", "random", "--targets", "10", "--seed", seed])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    // Drop the comment line (it carries the generation time).
    let body = |s: String| s.lines().skip(1).collect::<Vec<_>>().join("\n");
    let a = body(run("5"));
    assert_eq!(a, body(run("5")));
    assert_ne!(a, body(run("6")));
    let file = temp("random.toml");
    std::fs::write(&file, &a).unwrap();
    let s = scenario::Scenario::load(&file).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.targets.len(), 10);
}
