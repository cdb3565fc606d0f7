//! Builds a [`Model`] from a parsed URDF: checks what urdf-rs leaves to its user (finite numbers,
//! positive sizes, a physical inertia, one tree), merges fixed-joint links into their parents and
//! numbers the bodies depth-first in declaration order.
//!
//! Where urdf-rs cannot tell an omitted element from its default value, the builder gives the
//! result the URDF convention gives an omitted one: no `<inertial>` is a massless link, no
//! `<origin>` the identity, no `<axis>` the x axis, no `<limit>` on a continuous joint (urdf-rs: all
//! zero) an unlimited joint, and a `<robot>` without a name is called `robot`.

use super::{Element, Problem};
use crate::math::{Isometry3, Matrix3, Translation3, Unit, Vector3, rotation_from_rpy};
use crate::model::{Body, Collision, Frame, Geometry, Inertia, Joint, Model};
use std::collections::HashMap;
use urdf_rs::JointType;

/// A link's own mass and collision primitives, in the link frame.
struct LinkData {
    inertia: Inertia,
    collisions: Vec<(Isometry3<f64>, Geometry)>,
}

/// Whether a joint moves.
#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Actuated,
    Fixed,
}

/// A checked joint.
struct JointData<'a> {
    name: &'a str,
    kind: Kind,
    origin: Isometry3<f64>,
    parent: &'a str,
    child: &'a str,
    axis: Unit<Vector3<f64>>,
    /// Lower and upper position (rad), effort (N m) and velocity (rad/s) limits.
    limits: (f64, f64, f64, f64),
}

/// The bodies, actuated joints and frames of the tree.
struct Tree {
    bodies: Vec<Body>,
    joints: Vec<Joint>,
    frames: Vec<Frame>,
}

/// The model of a parsed URDF, or the first problem found.
pub(super) fn model(robot: &urdf_rs::Robot) -> Result<Model, Problem> {
    let (links, link_order) = links(robot)?;
    let joints = joints(robot)?;
    check_tree(&joints, &links)?;
    let root_link = root(&joints, &link_order)?;
    let Tree {
        bodies,
        joints: model_joints,
        frames,
    } = renumber_depth_first(walk(root_link, &joints, &links)?);
    let nj = model_joints.len();
    let support = support(&bodies);
    Ok(Model {
        name: if robot.name.is_empty() {
            "robot".to_string()
        } else {
            robot.name.clone()
        },
        bodies,
        joints: model_joints,
        frames,
        nq: 7 + nj,
        nv: 6 + nj,
        gravity: crate::math::gravity_in_world(),
        support,
    })
}

fn robot_problem(msg: impl Into<String>) -> Problem {
    Problem {
        element: Element::Robot,
        msg: msg.into(),
    }
}

fn links(robot: &urdf_rs::Robot) -> Result<(HashMap<&str, LinkData>, Vec<&str>), Problem> {
    let mut links = HashMap::new();
    let mut order = Vec::new();
    for link in &robot.links {
        let problem = |msg: String| Problem {
            element: Element::Link(link.name.clone()),
            msg,
        };
        let data = link_data(link).map_err(problem)?;
        if links.insert(link.name.as_str(), data).is_some() {
            return Err(problem("is declared twice".to_string()));
        }
        order.push(link.name.as_str());
    }
    if links.is_empty() {
        return Err(robot_problem("the robot has no <link>"));
    }
    Ok((links, order))
}

fn joints(robot: &urdf_rs::Robot) -> Result<Vec<JointData<'_>>, Problem> {
    let mut names = HashMap::new();
    let mut joints = Vec::with_capacity(robot.joints.len());
    for joint in &robot.joints {
        let problem = |msg: String| Problem {
            element: Element::Joint(joint.name.clone()),
            msg,
        };
        let data = joint_data(joint).map_err(problem)?;
        if names.insert(joint.name.as_str(), ()).is_some() {
            return Err(problem("is declared twice".to_string()));
        }
        joints.push(data);
    }
    Ok(joints)
}

/// Every joint joins two different known links, and no link has two parents.
fn check_tree(joints: &[JointData], links: &HashMap<&str, LinkData>) -> Result<(), Problem> {
    let mut has_parent = HashMap::new();
    for j in joints {
        let problem = |msg: String| Problem {
            element: Element::Joint(j.name.to_string()),
            msg,
        };
        for l in [j.parent, j.child] {
            if !links.contains_key(l) {
                return Err(problem(format!("names unknown link `{l}`")));
            }
        }
        if j.parent == j.child {
            return Err(problem(format!("connects link `{}` to itself", j.parent)));
        }
        if has_parent.insert(j.child, ()).is_some() {
            return Err(problem(format!("link `{}` has two parent joints", j.child)));
        }
    }
    Ok(())
}

fn root<'a>(joints: &[JointData], link_order: &[&'a str]) -> Result<&'a str, Problem> {
    let roots: Vec<&str> = link_order
        .iter()
        .copied()
        .filter(|l| !joints.iter().any(|j| j.child == *l))
        .collect();
    if roots.len() != 1 {
        return Err(robot_problem(format!(
            "the links must form one tree with one root; roots found: [{}]",
            roots.join(", ")
        )));
    }
    Ok(roots[0])
}

/// Bodies, joints and frames of the tree below `root_link`, bodies numbered as their parent is
/// expanded; a fixed joint's child link is merged into its parent's body.
fn walk(
    root_link: &str,
    joints: &[JointData],
    links: &HashMap<&str, LinkData>,
) -> Result<Tree, Problem> {
    let mut children_of: HashMap<&str, Vec<usize>> = HashMap::new();
    for (k, j) in joints.iter().enumerate() {
        children_of.entry(j.parent).or_default().push(k);
    }
    let root_data = &links[root_link];
    let mut bodies = vec![Body {
        name: root_link.to_string(),
        parent: None,
        joint: None,
        parent_from_joint: Isometry3::identity(),
        inertia: root_data.inertia,
        collisions: collisions_of(root_link, root_data, &Isometry3::identity()),
    }];
    let mut model_joints: Vec<Joint> = Vec::new();
    let mut frames = vec![Frame {
        name: root_link.to_string(),
        body: 0,
        body_from_frame: Isometry3::identity(),
    }];
    let mut visited = 0usize;
    // Stack entries: (link, body index, body_from_link).
    let mut stack: Vec<(&str, usize, Isometry3<f64>)> = vec![(root_link, 0, Isometry3::identity())];
    while let Some((link, body, body_from_link)) = stack.pop() {
        visited += 1;
        let mut pushes = Vec::new();
        for &k in children_of.get(link).map(Vec::as_slice).unwrap_or_default() {
            let j = &joints[k];
            let data = &links[j.child];
            let body_from_child = body_from_link * j.origin;
            if j.kind == Kind::Fixed {
                let b = &mut bodies[body];
                b.inertia = b
                    .inertia
                    .combined(&data.inertia.transformed(&body_from_child));
                b.collisions
                    .extend(collisions_of(j.child, data, &body_from_child));
                frames.push(Frame {
                    name: j.child.to_string(),
                    body,
                    body_from_frame: body_from_child,
                });
                pushes.push((j.child, body, body_from_child));
                continue;
            }
            let idx = bodies.len();
            let jid = model_joints.len();
            let (lower, upper, effort, velocity) = j.limits;
            model_joints.push(Joint {
                name: j.name.to_string(),
                body: idx,
                axis: j.axis,
                lower_rad: lower,
                upper_rad: upper,
                effort_nm: effort,
                velocity_radps: velocity,
                idx_q: 7 + jid,
                idx_v: 6 + jid,
            });
            bodies.push(Body {
                name: j.child.to_string(),
                parent: Some(body),
                joint: Some(jid),
                parent_from_joint: body_from_child,
                inertia: data.inertia,
                collisions: collisions_of(j.child, data, &Isometry3::identity()),
            });
            frames.push(Frame {
                name: j.child.to_string(),
                body: idx,
                body_from_frame: Isometry3::identity(),
            });
            pushes.push((j.child, idx, Isometry3::identity()));
        }
        // Each child's subtree is walked completely, the first declared child first.
        stack.extend(pushes.into_iter().rev());
    }
    if visited != links.len() {
        return Err(robot_problem("some links are not connected to the root"));
    }
    Ok(Tree {
        bodies,
        joints: model_joints,
        frames,
    })
}

/// The same tree with bodies numbered depth-first, so that the joint order follows the file
/// (leg_l1..6, leg_r1..6, ...); frames stay grouped by body, in their order within a body.
fn renumber_depth_first(tree: Tree) -> Tree {
    let Tree {
        bodies,
        joints,
        frames,
    } = tree;
    let n = bodies.len();
    let mut kids: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (i, b) in bodies.iter().enumerate() {
        if let Some(p) = b.parent {
            kids[p].push(i);
        }
    }
    let mut order = Vec::with_capacity(n);
    let mut stack = vec![0usize];
    while let Some(i) = stack.pop() {
        order.push(i);
        stack.extend(kids[i].iter().rev());
    }
    let mut new_of = vec![0usize; n];
    for (new, &old) in order.iter().enumerate() {
        new_of[old] = new;
    }
    let mut new_bodies: Vec<Body> = Vec::with_capacity(n);
    let mut new_joints: Vec<Joint> = Vec::with_capacity(joints.len());
    for &old in &order {
        let mut b = bodies[old].clone();
        b.parent = b.parent.map(|p| new_of[p]);
        if let Some(j) = b.joint {
            let jid = new_joints.len();
            let mut jj = joints[j].clone();
            jj.body = new_bodies.len();
            jj.idx_q = 7 + jid;
            jj.idx_v = 6 + jid;
            new_joints.push(jj);
            b.joint = Some(jid);
        }
        new_bodies.push(b);
    }
    let mut new_frames: Vec<Frame> = frames
        .into_iter()
        .map(|mut f| {
            f.body = new_of[f.body];
            f
        })
        .collect();
    new_frames.sort_by_key(|f| f.body);
    Tree {
        bodies: new_bodies,
        joints: new_joints,
        frames: new_frames,
    }
}

/// For each body, the bodies from the root to it.
fn support(bodies: &[Body]) -> Vec<Vec<usize>> {
    (0..bodies.len())
        .map(|i| {
            let mut path = vec![i];
            let mut cur = i;
            while let Some(p) = bodies[cur].parent {
                path.push(p);
                cur = p;
            }
            path.reverse();
            path
        })
        .collect()
}

fn collisions_of(link: &str, data: &LinkData, body_from_link: &Isometry3<f64>) -> Vec<Collision> {
    data.collisions
        .iter()
        .map(|(o, g)| Collision {
            link: link.to_string(),
            body_from_shape: body_from_link * o,
            geometry: g.clone(),
        })
        .collect()
}

fn finite(v: f64, what: &str) -> Result<f64, String> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{what} = {v} is not finite"))
    }
}

fn finite3(v: &urdf_rs::Vec3, what: &str) -> Result<Vector3<f64>, String> {
    for x in v.iter() {
        finite(*x, what)?;
    }
    Ok(Vector3::new(v[0], v[1], v[2]))
}

fn isometry(pose: &urdf_rs::Pose, what: &str) -> Result<Isometry3<f64>, String> {
    let xyz = finite3(&pose.xyz, &format!("{what}<origin> `xyz`"))?;
    let rpy = finite3(&pose.rpy, &format!("{what}<origin> `rpy`"))?;
    Ok(Isometry3::from_parts(
        Translation3::from(xyz),
        rotation_from_rpy(&rpy),
    ))
}

fn link_data(link: &urdf_rs::Link) -> Result<LinkData, String> {
    let inertia = inertia(&link.inertial)?;
    let collisions = link
        .collision
        .iter()
        .map(|c| Ok((isometry(&c.origin, "<collision> ")?, geometry(&c.geometry)?)))
        .collect::<Result<_, String>>()?;
    Ok(LinkData {
        inertia,
        collisions,
    })
}

/// The link's mass properties in the link frame; a link without `<inertial>` (urdf-rs: all zero)
/// has none.
fn inertia(inertial: &urdf_rs::Inertial) -> Result<Inertia, String> {
    let origin = isometry(&inertial.origin, "<inertial> ")?;
    let mass = finite(inertial.mass.value, "<mass> `value`")?;
    if mass < 0.0 {
        return Err(format!("mass {mass} kg is negative"));
    }
    let i = &inertial.inertia;
    let g = |v: f64, name: &str| finite(v, &format!("<inertia> `{name}`"));
    let (ixx, ixy, ixz) = (g(i.ixx, "ixx")?, g(i.ixy, "ixy")?, g(i.ixz, "ixz")?);
    let (iyy, iyz, izz) = (g(i.iyy, "iyy")?, g(i.iyz, "iyz")?, g(i.izz, "izz")?);
    let m = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
    let eig = m.symmetric_eigenvalues();
    if eig.iter().any(|&e| e < -1e-12) {
        return Err("inertia matrix is not positive semi-definite".to_string());
    }
    let (a, b, c) = (eig[0].max(0.0), eig[1].max(0.0), eig[2].max(0.0));
    let tol = 1e-9 * (a + b + c).max(1e-12);
    if a + b + tol < c || a + c + tol < b || b + c + tol < a {
        return Err("inertia violates the triangle inequality of principal moments".to_string());
    }
    // The URDF inertia is given in the inertial frame; express it in the link frame.
    let r = origin.rotation.to_rotation_matrix();
    Ok(Inertia {
        mass_kg: mass,
        com_in_body: origin.translation.vector,
        inertia_about_com: r.matrix() * m * r.matrix().transpose(),
    })
}

fn geometry(g: &urdf_rs::Geometry) -> Result<Geometry, String> {
    let positive = |v: f64, what: &str| -> Result<f64, String> {
        let v = finite(v, &format!("`{what}`"))?;
        if v <= 0.0 {
            return Err(format!("`{what}` must be positive, got {v}"));
        }
        Ok(v)
    };
    Ok(match g {
        urdf_rs::Geometry::Box { size } => {
            let s = finite3(size, "<box> `size`")?;
            if s.iter().any(|&x| x <= 0.0) {
                return Err("<box> needs a positive `size`".to_string());
            }
            Geometry::Box {
                half_extents: s / 2.0,
            }
        }
        urdf_rs::Geometry::Sphere { radius } => Geometry::Sphere {
            radius: positive(*radius, "radius")?,
        },
        urdf_rs::Geometry::Cylinder { radius, length } => Geometry::Cylinder {
            radius: positive(*radius, "radius")?,
            half_length: positive(*length, "length")? / 2.0,
        },
        urdf_rs::Geometry::Capsule { radius, length } => Geometry::Capsule {
            radius: positive(*radius, "radius")?,
            half_length: positive(*length, "length")? / 2.0,
        },
        urdf_rs::Geometry::Mesh { .. } => {
            return Err(
                "collision geometry <mesh> is not supported; use box, sphere, cylinder or capsule"
                    .to_string(),
            );
        }
    })
}

fn type_name(t: &JointType) -> &'static str {
    match t {
        JointType::Revolute => "revolute",
        JointType::Continuous => "continuous",
        JointType::Prismatic => "prismatic",
        JointType::Fixed => "fixed",
        JointType::Floating => "floating",
        JointType::Planar => "planar",
        JointType::Spherical => "spherical",
    }
}

fn joint_data(j: &urdf_rs::Joint) -> Result<JointData<'_>, String> {
    let kind = match j.joint_type {
        JointType::Revolute | JointType::Continuous => Kind::Actuated,
        JointType::Fixed => Kind::Fixed,
        ref other => {
            return Err(format!(
                "has type `{}`; only revolute, continuous and fixed are supported",
                type_name(other)
            ));
        }
    };
    let origin = isometry(&j.origin, "")?;
    let axis_v = finite3(&j.axis.xyz, "<axis> `xyz`")?;
    let axis = Unit::try_new(axis_v, 1e-9).ok_or("has a zero axis")?;
    let limits = match j.joint_type {
        JointType::Revolute => revolute_limits(&j.limit)?,
        JointType::Continuous => continuous_limits(&j.limit)?,
        _ => (
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::INFINITY,
            f64::INFINITY,
        ),
    };
    Ok(JointData {
        name: &j.name,
        kind,
        origin,
        parent: &j.parent.link,
        child: &j.child.link,
        axis,
        limits,
    })
}

/// A revolute joint's limits; its `<limit>` must give a positive effort and velocity (an omitted
/// `<limit>` reads as all zero).
fn revolute_limits(l: &urdf_rs::JointLimit) -> Result<(f64, f64, f64, f64), String> {
    let lower = finite(l.lower, "<limit> `lower`")?;
    let upper = finite(l.upper, "<limit> `upper`")?;
    let effort = finite(l.effort, "<limit> `effort`")?;
    let velocity = finite(l.velocity, "<limit> `velocity`")?;
    if lower > upper {
        return Err(format!("lower limit {lower} exceeds upper limit {upper}"));
    }
    if effort <= 0.0 || velocity <= 0.0 {
        return Err(format!(
            "effort and velocity limits must be positive (a revolute joint needs \
             <limit effort=\"..\" velocity=\"..\">); got effort {effort}, velocity {velocity}"
        ));
    }
    Ok((lower, upper, effort, velocity))
}

/// A continuous joint has no position limits; without a `<limit>` (urdf-rs: effort and velocity
/// zero) it has no effort or velocity limit either.
fn continuous_limits(l: &urdf_rs::JointLimit) -> Result<(f64, f64, f64, f64), String> {
    if l.effort == 0.0 && l.velocity == 0.0 {
        return Ok((
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::INFINITY,
            f64::INFINITY,
        ));
    }
    let effort = finite(l.effort, "<limit> `effort`")?;
    let velocity = finite(l.velocity, "<limit> `velocity`")?;
    if effort <= 0.0 || velocity <= 0.0 {
        return Err(format!(
            "effort and velocity limits must be positive; got effort {effort}, velocity {velocity}"
        ));
    }
    Ok((f64::NEG_INFINITY, f64::INFINITY, effort, velocity))
}
