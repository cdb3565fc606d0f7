use super::*;
use crate::error::Error;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::fmt::Write;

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
        // The old reader refused every one of these files too.
        assert!(
            crate::urdf_hand::parse(&text, "t.urdf").is_err(),
            "{needle}"
        );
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
    assert_eq!(
        format!("{m:?}"),
        format!("{:?}", crate::urdf_hand::parse(&text, "t.urdf").unwrap())
    );
}

/// `{:?}` prints every `f64` with the shortest digits that read back to the same bits, so equal
/// strings mean bit-identical models.
fn assert_same_model(text: &str, what: &str) {
    let new = parse(text, what).unwrap_or_else(|e| panic!("{what}: {e}"));
    let old = crate::urdf_hand::parse(text, what).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert_eq!(format!("{new:?}"), format!("{old:?}"), "{what}");
}

#[test]
fn the_shipped_robot_is_bit_identical_to_the_hand_parser_s() {
    let path = crate::kuavo_urdf_path();
    let text = std::fs::read_to_string(&path).unwrap();
    assert_same_model(&text, "kuavo_4pro.urdf");
    assert_same_model(GOOD, "GOOD");
}

/// A number as a URDF writer might print it: shortest round-trip digits, 17 significant digits,
/// an exponent, or a negative zero.
fn number(rng: &mut ChaCha8Rng, scale: f64) -> String {
    let v = rng.gen_range(-scale..scale);
    match rng.gen_range(0..6) {
        0 => format!("{v}"),
        1 => format!("{v:.17}"),
        2 => format!("{v:e}"),
        3 => "-0".to_string(),
        4 => format!(" {v} "),
        _ => format!("{:.3}", v),
    }
}

fn vector(rng: &mut ChaCha8Rng, scale: f64) -> String {
    (0..3)
        .map(|_| number(rng, scale))
        .collect::<Vec<_>>()
        .join(if rng.gen_bool(0.5) { " " } else { "  \t" })
}

fn origin(rng: &mut ChaCha8Rng) -> String {
    match rng.gen_range(0..4) {
        0 => String::new(),
        1 => format!("<origin xyz=\"{}\"/>", vector(rng, 0.5)),
        2 => format!("<origin rpy=\"{}\"/>", vector(rng, 3.2)),
        _ => format!(
            "<origin xyz=\"{}\" rpy=\"{}\"/>",
            vector(rng, 0.5),
            vector(rng, 3.2)
        ),
    }
}

fn link(rng: &mut ChaCha8Rng, name: &str) -> String {
    let mut s = format!("<link name=\"{name}\">");
    if rng.gen_bool(0.7) {
        // A box's inertia satisfies the triangle inequality.
        let m = rng.gen_range(0.01..5.0);
        let (x, y, z): (f64, f64, f64) = (
            rng.gen_range(0.01..0.5),
            rng.gen_range(0.01..0.5),
            rng.gen_range(0.01..0.5),
        );
        let _ = write!(
            s,
            "<inertial>{}<mass value=\"{m}\"/><inertia ixx=\"{}\" ixy=\"0\" ixz=\"0\" iyy=\"{}\" iyz=\"0\" izz=\"{}\"/></inertial>",
            origin(rng),
            m / 12.0 * (y * y + z * z),
            m / 12.0 * (x * x + z * z),
            m / 12.0 * (x * x + y * y)
        );
    }
    if rng.gen_bool(0.3) {
        s.push_str("<visual><geometry><mesh filename=\"v.dae\"/></geometry></visual>");
    }
    for _ in 0..rng.gen_range(0..3) {
        let (r, l) = (rng.gen_range(0.01..0.2), rng.gen_range(0.01..0.5));
        let shape = match rng.gen_range(0..4) {
            0 => format!(
                "<box size=\"{} {} {}\"/>",
                rng.gen_range(0.01..0.5),
                rng.gen_range(0.01..0.5),
                rng.gen_range(0.01..0.5)
            ),
            1 => format!("<sphere radius=\"{r}\"/>"),
            2 => format!("<cylinder radius=\"{r}\" length=\"{l}\"/>"),
            _ => format!("<capsule radius=\"{r}\" length=\"{l}\"/>"),
        };
        let _ = write!(
            s,
            "<collision>{}<geometry>{shape}</geometry></collision>",
            origin(rng)
        );
    }
    s.push_str("</link>\n");
    s
}

fn joint(rng: &mut ChaCha8Rng, k: usize, parent: usize) -> String {
    let kind = ["revolute", "continuous", "fixed"][rng.gen_range(0..3)];
    let mut s = format!(
        "<joint name=\"j{k}\" type=\"{kind}\">{}<parent link=\"l{parent}\"/><child link=\"l{k}\"/>",
        origin(rng)
    );
    if rng.gen_bool(0.8) {
        // Never a zero axis: the last component is at least 0.1.
        let (x, y) = (number(rng, 1.0), number(rng, 1.0));
        let _ = write!(s, "<axis xyz=\"{x} {y} {}\"/>", rng.gen_range(0.1..1.0));
    }
    let (effort, velocity) = (rng.gen_range(1.0..200.0), rng.gen_range(1.0..40.0));
    match kind {
        "revolute" => {
            let lower = -rng.gen_range(0.0..3.0);
            let upper = rng.gen_range(0.0..3.0);
            let bounds = match rng.gen_range(0..3) {
                0 => format!("lower=\"{lower}\" upper=\"{upper}\""),
                1 => format!("upper=\"{upper}\""),
                _ => String::new(),
            };
            let _ = write!(
                s,
                "<limit {bounds} effort=\"{effort}\" velocity=\"{velocity}\"/>"
            );
        }
        "continuous" if rng.gen_bool(0.5) => {
            let _ = write!(s, "<limit effort=\"{effort}\" velocity=\"{velocity}\"/>");
        }
        _ => {}
    }
    s.push_str("</joint>\n");
    s
}

/// A random tree of `n` links, links and joints each declared in a shuffled order.
fn random_urdf(rng: &mut ChaCha8Rng, n: usize) -> String {
    let mut order: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        order.swap(i, rng.gen_range(0..=i));
    }
    let mut s =
        String::from("<?xml version=\"1.0\"?>\n<!-- generated -->\n<robot name=\"random\">\n");
    for &k in &order {
        s.push_str(&link(rng, &format!("l{k}")));
    }
    for &k in order.iter().filter(|&&k| k > 0) {
        let parent = rng.gen_range(0..k);
        s.push_str(&joint(rng, k, parent));
    }
    s.push_str("<material name=\"grey\"><color rgba=\"0.5 0.5 0.5 1\"/></material></robot>\n");
    s
}

#[test]
fn random_robots_are_bit_identical_to_the_hand_parser_s() {
    let mut rng = ChaCha8Rng::seed_from_u64(20);
    for case in 0..300 {
        let n = rng.gen_range(1..25);
        let text = random_urdf(&mut rng, n);
        assert_same_model(&text, &format!("random robot {case}:\n{text}"));
    }
}
