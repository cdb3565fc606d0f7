//! Table-driven checker test: malformed scenarios, each with the message and line it must produce.

use scenario::Scenario;
use std::path::PathBuf;

/// A small valid scenario; the cases below edit it line by line.
const BASE: &str = r#"[vehicle]
name = "box car"
[[vehicle.primitives]]
shape = "box"
size_m = [4.0, 1.8, 1.4]
position = [0.0, 0.0, 0.7]
[robot]
urdf = "../robots/kuavo_4pro.urdf"
start = { x_m = -4.0, y_m = 0.0 }
end = { x_m = 4.0, y_m = 0.0 }
[[targets]]
id = "a"
kind = "gap"
position = [0.0, 0.9, 0.8]
normal = [0.0, 1.0, 0.0]
gap_direction = [0.0, 0.0, 1.0]
"#;

fn vehicles_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios/vehicles")
}

/// `BASE` with 1-based line `line` replaced by `with` (`line` past the end appends).
fn edit(line: usize, with: &str) -> String {
    let mut lines: Vec<&str> = BASE.lines().collect();
    if line > lines.len() {
        lines.push(with);
    } else {
        lines[line - 1] = with;
    }
    lines.join("\n") + "\n"
}

#[test]
fn base_is_valid() {
    let s = Scenario::parse_str(BASE, "case.toml", &vehicles_dir()).expect("valid");
    assert_eq!(s.targets.len(), 1);
}

/// Malformed TOML and targets: each case's message on its line.
#[test]
fn malformed_toml_and_targets_give_their_messages_on_their_lines() {
    assert_each_reported(&[
        // The array goes on to the next line, where the parser notices.
        (
            "unclosed array",
            edit(5, "size_m = [4.0, 1.8, 1.4"),
            6,
            "missing comma between array elements",
        ),
        (
            "duplicate key",
            edit(3, "name = \"again\"\n[[vehicle.primitives]]"),
            3,
            "duplicate key",
        ),
        (
            "unknown kind",
            edit(13, "kind = \"scratch\""),
            13,
            "unknown variant `scratch`",
        ),
        (
            "unknown target key",
            edit(16, "gap_dir = [0.0, 0.0, 1.0]"),
            16,
            "unknown field `gap_dir`",
        ),
        ("wrong type", edit(12, "id = 3"), 12, "invalid type"),
        (
            "non-unit normal",
            edit(15, "normal = [0.0, 2.0, 0.0]"),
            15,
            "not a unit vector",
        ),
        (
            "gap not tangent",
            edit(16, "gap_direction = [0.0, 1.0, 0.0]"),
            16,
            "not tangent",
        ),
        (
            "gap without direction",
            edit(16, "dwell_s = 1.0"),
            11,
            "needs `gap_direction`",
        ),
        (
            "below ground",
            edit(14, "position = [3.0, 3.0, -0.2]"),
            14,
            "below the ground",
        ),
        (
            "inside body",
            edit(14, "position = [0.0, 0.5, 0.8]"),
            14,
            "inside the vehicle body",
        ),
        (
            "inward normal",
            edit(15, "normal = [0.0, -1.0, 0.0]"),
            14,
            "inside the vehicle body",
        ),
        (
            "duplicate id",
            edit(
                17,
                "[[targets]]\nid = \"a\"\nkind = \"flush\"\nposition = [2.0, 0.0, 0.8]\nnormal = [1.0, 0.0, 0.0]",
            ),
            18,
            "duplicate target id `a` (first used on line 12)",
        ),
        (
            "missing mesh",
            edit(
                2,
                "name = \"box car\"\nmesh = { file = \"no_such_mesh.obj\" }",
            ),
            3,
            "no_such_mesh.obj",
        ),
        (
            "start inside body",
            edit(9, "start = { x_m = 0.5, y_m = 0.0 }"),
            9,
            "start pose",
        ),
        (
            "standoff out of range",
            edit(17, "standoff_m = -0.1"),
            17,
            "standoff_m must be in (0, 0.5]",
        ),
        (
            "dwell out of range",
            edit(17, "dwell_s = 1e6"),
            17,
            "dwell_s must be in [0, 600]",
        ),
    ]);
}

/// Bad `[planner]`, `[controller]` and `[sensors]` keys and values: each on its line.
#[test]
fn malformed_settings_give_their_messages_on_their_lines() {
    assert_each_reported(&[
        (
            "planner range",
            edit(17, "[planner]\nstop_cost_s = -1.0"),
            18,
            "planner.stop_cost_s must be in (0, 600] s, got -1",
        ),
        (
            "controller unknown key",
            edit(17, "[controller]\nmax_speed_mps = 1.0"),
            18,
            "unknown field `max_speed_mps`",
        ),
        (
            "sensors unknown key",
            edit(17, "[sensors]\ngyro_noise = 0.01"),
            18,
            "unknown field `gyro_noise`, expected one of",
        ),
        (
            "sensors negative sigma",
            edit(17, "[sensors]\ntracker_position_sigma_m = -0.001"),
            18,
            "sensors.tracker_position_sigma_m must be in [0, 1] m, got -0.001",
        ),
        (
            "sensors estimator gain",
            edit(
                17,
                "[sensors]\nlatency_s = 0.005\n[sensors.estimator]\nattitude_kp_per_s = 0.0",
            ),
            20,
            "sensors.estimator.attitude_kp_per_s must be a positive number",
        ),
    ]);
}

/// A malformed vehicle or robot, or a missing section: each case's message on its line.
#[test]
fn malformed_vehicle_and_robot_give_their_messages_on_their_lines() {
    let deleted_targets: String = BASE.lines().take(10).collect::<Vec<_>>().join("\n");
    assert_each_reported(&[
        (
            "box without size",
            edit(5, "radius_m = 1.0"),
            5,
            "a box takes `size_m`, not `radius_m`",
        ),
        (
            "capsule too short",
            edit(4, "shape = \"capsule\"\nradius_m = 0.5\nlength_m = 0.6")
                .replace("size_m = [4.0, 1.8, 1.4]\n", ""),
            6,
            "at least twice its radius",
        ),
        (
            "unknown section",
            edit(17, "[vehicles]\nname = \"x\""),
            17,
            "unknown section `vehicles`",
        ),
        (
            "missing urdf",
            edit(8, "urdf = \"no_such.urdf\""),
            8,
            "URDF file `no_such.urdf` not found",
        ),
        (
            "empty vehicle name",
            edit(2, "name = \"\""),
            2,
            "vehicle name is empty",
        ),
        (
            "scanner mass",
            edit(10, "end = { x_m = 4.0, y_m = 0.0 }\nscanner_mass_kg = 50.0"),
            11,
            "scanner_mass_kg must be in [0, 10]",
        ),
        (
            "primitive below ground",
            edit(6, "position = [0.0, 0.0, 0.5]"),
            6,
            "extends below the ground",
        ),
        (
            "negative box size",
            edit(5, "size_m = [4.0, -1.8, 1.4]"),
            5,
            "each of size_m must be in (0, 50] m, got -1.8",
        ),
        ("missing targets", deleted_targets, 1, "missing [[targets]]"),
        (
            "missing start",
            edit(9, ""),
            7,
            "[robot] is missing `start`",
        ),
        (
            "bad arm and bad start together",
            edit(
                9,
                "start = { x_m = 0.0, y_m = 0.0 }\nscanner_arm = \"middle\"",
            ),
            10,
            "unknown variant `middle`",
        ),
        (
            "bad arm and bad start together (the start)",
            edit(
                9,
                "start = { x_m = 0.0, y_m = 0.0 }\nscanner_arm = \"middle\"",
            ),
            9,
            "start pose",
        ),
    ]);
}

/// Parses each `(what, input, expected line, expected part of the message)` case and checks that
/// it is refused with that message on that line, every line of the report naming the file.
fn assert_each_reported(cases: &[(&str, String, usize, &str)]) {
    let mut failures = Vec::new();
    for (what, input, line, message) in cases {
        match Scenario::parse_str(input, "case.toml", &vehicles_dir()) {
            Ok(_) => failures.push(format!("{what}: accepted")),
            Err(errors) => {
                let text = errors.to_string();
                let hit = errors
                    .diagnostics
                    .iter()
                    .any(|d| d.line == *line && d.message.contains(message) && d.column >= 1);
                if !hit {
                    failures.push(format!(
                        "{what}: want line {line} `{message}`, got:\n{text}"
                    ));
                }
                for l in text.lines() {
                    assert!(l.starts_with("case.toml:"), "{what}: bad line `{l}`");
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_bad_settings_key_is_reported() {
    let input = edit(
        17,
        "[controller]\nmax_vx_mps = \"fast\"\nswing_height_m = 0.06\nmax_vy = 0.2\n[planner]\nstop_cost_s = 0.0\nwalking_speed_mps = -0.3",
    );
    let errors = Scenario::parse_str(&input, "case.toml", &vehicles_dir()).unwrap_err();
    let at = |line: usize, text: &str| {
        errors
            .diagnostics
            .iter()
            .any(|d| d.line == line && d.message.contains(text))
    };
    assert!(at(18, "invalid type"), "{errors}");
    assert!(at(20, "unknown field `max_vy`"), "{errors}");
    assert!(at(22, "planner.stop_cost_s"), "{errors}");
    assert!(at(23, "planner.walking_speed_mps"), "{errors}");
    assert_eq!(errors.diagnostics.len(), 4, "{errors}");
}

/// A `[sensors]` table sets the sensor models of the trials that read the estimate; the keys it
/// leaves out (and every key, without the table) keep their defaults.
#[test]
fn the_sensors_table_is_read_over_the_defaults() {
    let defaults = controller::estimation::SensorSettings::default();
    let s = Scenario::parse_str(BASE, "case.toml", &vehicles_dir()).unwrap();
    assert_eq!(s.sensors, defaults);
    let input = edit(
        17,
        "[sensors]\nnoise_scale = 2.0\nlatency_s = 0.005\n[sensors.estimator]\nattitude_kp_per_s = 3.0",
    );
    let s =
        Scenario::parse_str(&input, "case.toml", &vehicles_dir()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.sensors.noise_scale, 2.0);
    assert_eq!(s.sensors.latency_s, 0.005);
    assert_eq!(s.sensors.estimator.attitude_kp_per_s, 3.0);
    assert_eq!(s.sensors.tracker_rate_hz, defaults.tracker_rate_hz);
    assert_eq!(
        s.sensors.estimator.attitude_ki_per_s2,
        defaults.estimator.attitude_ki_per_s2
    );
}

/// Every bad key and value of `[sensors]` is reported at once, each at its own line.
#[test]
fn every_bad_sensors_key_is_reported() {
    let input = edit(
        17,
        "[sensors]\ngyro_noise = 0.01\nlatency_s = \"short\"\nnoise_scale = 1.5",
    );
    let errors = Scenario::parse_str(&input, "case.toml", &vehicles_dir()).unwrap_err();
    let lines: Vec<usize> = errors.diagnostics.iter().map(|d| d.line).collect();
    assert_eq!(lines, vec![18, 19], "{errors}");
    let input = edit(
        17,
        "[sensors]\nencoder_counts_per_turn = 1\nlatency_s = 0.5\ngyro_bias_sigma_radps = -1e-3\ntracker_rate_hz = 0.0",
    );
    let errors = Scenario::parse_str(&input, "case.toml", &vehicles_dir()).unwrap_err();
    let at = |line: usize, text: &str| {
        errors
            .diagnostics
            .iter()
            .any(|d| d.line == line && d.message.contains(text))
    };
    assert!(
        at(
            18,
            "sensors.encoder_counts_per_turn must be a finite number of at least 2"
        ),
        "{errors}"
    );
    assert!(
        at(19, "sensors.latency_s must be in [0, 0.1] s, got 0.5"),
        "{errors}"
    );
    assert!(
        at(20, "sensors.gyro_bias_sigma_radps must be in [0, 10] rad/s"),
        "{errors}"
    );
    assert!(
        at(21, "sensors.tracker_rate_hz must be a positive"),
        "{errors}"
    );
    assert_eq!(errors.diagnostics.len(), 4, "{errors}");
}

#[test]
fn every_bad_key_of_a_target_and_a_primitive_is_reported() {
    let input = edit(13, "kind = \"gapp\"")
        .replace("gap_direction = [0.0, 0.0, 1.0]", "gap_direction = \"up\"")
        .replace("shape = \"box\"", "shape = \"cube\"")
        .replace("position = [0.0, 0.0, 0.7]", "position = [0.0, 0.0]");
    let errors = Scenario::parse_str(&input, "case.toml", &vehicles_dir()).unwrap_err();
    let lines: Vec<usize> = errors.diagnostics.iter().map(|d| d.line).collect();
    assert_eq!(lines, vec![4, 6, 13, 16], "{errors}");
    // A missing required key is still reported (on the entry).
    let input = edit(12, "");
    let errors = Scenario::parse_str(&input, "case.toml", &vehicles_dir()).unwrap_err();
    assert!(
        errors.to_string().contains("missing field `id`"),
        "{errors}"
    );
}

#[test]
fn all_problems_are_reported_at_once() {
    let input = edit(15, "normal = [0.0, 2.0, 0.0]").replace("x_m = 4.0", "x_m = 0.0");
    let errors = Scenario::parse_str(&input, "case.toml", &vehicles_dir()).unwrap_err();
    let lines: Vec<usize> = errors.diagnostics.iter().map(|d| d.line).collect();
    assert!(lines.contains(&10) && lines.contains(&15), "{errors}");
}

/// A body given as an OBJ mesh (a 4 x 2 x 1.2 m block on the ground): it loads as a world-frame
/// `TriMesh`, and the inside-the-body tests use it.
#[test]
fn mesh_body_is_loaded_and_checked() {
    let dir = std::env::temp_dir().join(format!("inspect_scenario_mesh_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut obj = String::new();
    for i in 0..8 {
        let x = if i & 1 == 0 { -2000.0 } else { 2000.0 };
        let y = if i & 2 == 0 { -1000.0 } else { 1000.0 };
        let z = if i & 4 == 0 { 0.0 } else { 1200.0 };
        obj.push_str(&format!("v {x} {y} {z}\n"));
    }
    // Quads as 1-based faces (fanned into triangles by the reader).
    obj.push_str("f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n");
    std::fs::write(dir.join("block.obj"), obj).unwrap();
    let urdf = robot::kuavo_urdf_path().display().to_string();
    let text = |y: f64| {
        format!(
            "[vehicle]\nname = \"block\"\nmesh = {{ file = \"block.obj\", scale = 0.001 }}\n[robot]\nurdf = \"{urdf}\"\nstart = {{ x_m = -3.0, y_m = 0.0 }}\nend = {{ x_m = 3.0, y_m = 0.0 }}\n[[targets]]\nid = \"side\"\nkind = \"flush\"\nposition = [0.0, {y}, 0.8]\nnormal = [0.0, 1.0, 0.0]\n"
        )
    };
    let s = Scenario::parse_str(&text(1.0), "mesh.toml", &dir).unwrap_or_else(|e| panic!("{e}"));
    let body = s.vehicle_body();
    assert_eq!(body.len(), 1);
    assert!(
        matches!(&body[0].geometry, robot::Geometry::TriMesh { triangles, .. } if triangles.len() == 12)
    );
    let (lo, hi) = s.body_bounds();
    assert!((hi - lo - robot::na::Vector3::new(4.0, 2.0, 1.2)).norm() < 1e-9);
    let errors = Scenario::parse_str(&text(0.5), "mesh.toml", &dir).unwrap_err();
    assert!(
        errors
            .diagnostics
            .iter()
            .any(|d| d.line == 11 && d.message.contains("inside the vehicle body")),
        "{errors}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
