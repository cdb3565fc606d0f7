use super::*;
use crate::error::Error;

const GOOD: &str = r#"<robot name="r">
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="b"><inertial><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="tip"/>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/></joint>
  <joint name="f" type="fixed"><origin xyz="0 0 0.5"/><parent link="b"/><child link="tip"/></joint>
</robot>"#;

fn err_of(text: &str) -> (Option<(u32, u32)>, String) {
    match parse(text, "t.urdf") {
        Err(Error::Urdf { position, msg, .. }) => (position, msg),
        other => panic!("expected a URDF error, got {other:?}"),
    }
}

#[test]
fn a_good_file_parses_and_merges_fixed_links() {
    let m = parse(GOOD, "t.urdf").unwrap();
    assert_eq!(m.name, "r");
    assert_eq!(m.n_joints(), 1);
    assert_eq!(m.bodies.len(), 2);
    assert_eq!(m.frames.len(), 3);
    assert!((m.total_mass_kg() - 3.0).abs() < 1e-12);
}

#[test]
fn bad_files_name_the_line_the_element_and_the_problem() {
    let tip = "<link name=\"tip\"/>";
    let collision = |shape: &str| {
        format!("<link name=\"tip\"><collision><geometry>{shape}</geometry></collision></link>")
    };
    let mesh = collision("<mesh filename=\"tip.stl\"/>");
    let flat_box = collision("<box size=\"1 0 1\"/>");
    let cases: Vec<(&str, &str, u32, &str)> = vec![
        ("<robot", "", 1, "malformed XML"),
        ("<robot name=\"x\"></robot>", "", 1, "no <link>"),
        (
            "<link name=\"a\"><inertial><mass value=\"1\"/>",
            "<link name=\"a\"><inertial><mass value=\"-1\"/>",
            2,
            "link `a`: mass -1 kg is negative",
        ),
        (
            "<mass value=\"2\"/>",
            "<mass value=\"inf\"/>",
            3,
            "link `b`: <mass> `value` = inf is not finite",
        ),
        (
            "axis xyz=\"0 0 1\"",
            "axis xyz=\"0 0 0\"",
            5,
            "joint `j`: has a zero axis",
        ),
        (
            "lower=\"-1\" upper=\"1\"",
            "lower=\"1\" upper=\"-1\"",
            5,
            "joint `j`: lower limit 1 exceeds upper limit -1",
        ),
        (
            "<child link=\"tip\"/>",
            "<child link=\"nope\"/>",
            7,
            "joint `f`: names unknown link `nope`",
        ),
        (
            "type=\"fixed\"",
            "type=\"prismatic\"",
            7,
            "joint `f`: has type `prismatic`; only revolute",
        ),
        (
            "effort=\"10\"",
            "effort=\"ten\"",
            5,
            "joint `j`: <limit> attribute `effort` = \"ten\" is not a number",
        ),
        (
            " velocity=\"2\"",
            "",
            5,
            "joint `j`: missing field `velocity`",
        ),
        (
            "\n    <limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"2\"/>",
            "",
            5,
            "joint `j`: effort and velocity limits must be positive",
        ),
        (
            "ixx=\"0.1\" ixy=\"0\"",
            "ixx=\"-0.1\" ixy=\"0\"",
            2,
            "link `a`: inertia matrix is not positive semi-definite",
        ),
        (
            tip,
            &mesh,
            4,
            "link `tip`: collision geometry <mesh> is not supported",
        ),
        (
            tip,
            &flat_box,
            4,
            "link `tip`: <box> needs a positive `size`",
        ),
        (
            "<origin xyz=\"0 0 0.5\"/>",
            "<origin xyz=\"0 0.5\"/>",
            7,
            "joint `f`: Wrong vector element count",
        ),
        (
            "<child link=\"tip\"/>",
            "<child link=\"b\"/>",
            7,
            "joint `f`: connects link `b` to itself",
        ),
    ];
    for (from, to, line, needle) in cases {
        let text = if from.starts_with("<robot") {
            from.to_string()
        } else {
            GOOD.replacen(from, to, 1)
        };
        assert_ne!(text, GOOD, "case {needle} must change the file");
        let (position, msg) = err_of(&text);
        assert_eq!(position.map(|p| p.0), Some(line), "{needle}: {msg}");
        assert!(msg.contains(needle), "expected `{needle}` in `{msg}`");
    }
}

#[test]
fn the_message_starts_with_the_file_and_position() {
    let text = GOOD.replacen("axis xyz=\"0 0 1\"", "axis xyz=\"0 0 0\"", 1);
    let e = parse(&text, "robots/r.urdf").unwrap_err();
    assert_eq!(
        e.to_string(),
        "robots/r.urdf:5:3: joint `j`: has a zero axis"
    );
}

#[test]
fn two_roots_two_parents_and_duplicates_are_rejected() {
    let two_roots = GOOD.replace(
        "<link name=\"tip\"/>",
        "<link name=\"tip\"/><link name=\"loose\"/>",
    );
    assert!(
        err_of(&two_roots)
            .1
            .contains("one root; roots found: [a, loose]")
    );
    let two_parents = GOOD.replace(
        "</robot>",
        "<joint name=\"g\" type=\"fixed\"><parent link=\"a\"/><child link=\"tip\"/></joint></robot>",
    );
    assert_eq!(
        err_of(&two_parents),
        (
            Some((8, 1)),
            "joint `g`: link `tip` has two parent joints".to_string()
        )
    );
    let twice = GOOD.replace("</robot>", "<link name=\"b\"/></robot>");
    assert_eq!(
        err_of(&twice),
        (Some((8, 1)), "link `b`: is declared twice".to_string())
    );
}

#[test]
fn omitted_elements_take_the_urdf_defaults() {
    let text = GOOD
        .replacen(" name=\"r\"", "", 1)
        .replacen("type=\"revolute\"", "type=\"continuous\"", 1)
        .replacen("<axis xyz=\"0 0 1\"/>", "", 1)
        .replacen(
            "\n    <limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"2\"/>",
            "",
            1,
        );
    let m = parse(&text, "t.urdf").unwrap();
    assert_eq!(m.name, "robot");
    let j = &m.joints[0];
    assert_eq!(j.axis.into_inner(), crate::math::Vector3::x());
    assert_eq!(
        (j.lower_rad, j.upper_rad),
        (f64::NEG_INFINITY, f64::INFINITY)
    );
    assert_eq!(
        (j.effort_nm, j.velocity_radps),
        (f64::INFINITY, f64::INFINITY)
    );
}
