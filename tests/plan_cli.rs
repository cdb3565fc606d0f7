//! `inspect plan` end to end: writes plan.json (with every section the format promises) and
//! plan.svg for a random 10-target scenario, and prints the stage timing table.

use scenario::{Scenario, random, sedan_dts14_path};
use std::process::Command;

#[test]
fn inspect_plan_writes_json_and_svg() {
    let template = Scenario::load(sedan_dts14_path()).unwrap();
    let mut scenario = random::generate(&template, 10, 1010).unwrap();
    scenario.robot.urdf = robot::kuavo_urdf_path().to_string_lossy().into_owned();
    let dir = std::env::temp_dir().join(format!("inspect_plan_cli_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("random10.toml");
    std::fs::write(&file, scenario.to_toml_string()).unwrap();
    let out = dir.join("out");
    for method in ["mip", "mip-mtz", "naive"] {
        let run = Command::new(env!("CARGO_BIN_EXE_inspect"))
            .args([
                "plan",
                file.to_str().unwrap(),
                "--method",
                method,
                "--out",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&run.stdout);
        assert!(
            run.status.success(),
            "{method}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        for row in ["IK", "overlap", "circles", "MIP", "overall"] {
            assert!(stdout.contains(row), "{method}: no {row} row in\n{stdout}");
        }
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("plan.json")).unwrap()).unwrap();
        for key in [
            "targets",
            "regions",
            "candidates",
            "instance",
            "stances",
            "objective",
            "bound",
            "gap",
            "stats",
        ] {
            assert!(json.get(key).is_some(), "{method}: plan.json lacks {key}");
        }
        assert_eq!(json["targets"].as_array().unwrap().len(), 10);
        assert!(json["instance"]["distance_m"].as_array().unwrap().len() >= 3);
        let svg = std::fs::read_to_string(out.join("plan.svg")).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    }
    let straight = Command::new(env!("CARGO_BIN_EXE_inspect"))
        .args([
            "plan",
            file.to_str().unwrap(),
            "--straight-line",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(straight.status.success());
    std::fs::remove_dir_all(&dir).ok();
}
