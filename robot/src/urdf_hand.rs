//! The hand-written URDF reader, kept only to check that the urdf-rs reader builds the same model.
//!
//! Supported: `revolute` and `continuous` joints (actuated), `fixed` joints (merged, kept as frames),
//! `box`, `sphere`, `cylinder` and `capsule` collision primitives. Everything else is reported as an
//! error with its line and column rather than silently dropped.

use crate::error::Error;
use crate::math::{Isometry3, Matrix3, Translation3, Unit, Vector3, rotation_from_rpy};
use crate::model::{Body, Collision, Frame, Geometry, Inertia, Joint, Model};
use roxmltree::{Document, Node};
use std::collections::HashMap;

struct Ctx<'a> {
    doc: &'a Document<'a>,
    origin: &'a str,
}

impl Ctx<'_> {
    fn err(&self, node: Node, msg: impl Into<String>) -> Error {
        let pos = self.doc.text_pos_at(node.range().start);
        Error::Urdf {
            path: self.origin.to_string(),
            position: Some((pos.row, pos.col)),
            msg: msg.into(),
        }
    }

    fn attr<'n>(&self, node: Node<'n, 'n>, name: &str) -> Result<&'n str, Error> {
        node.attribute(name).ok_or_else(|| {
            self.err(
                node,
                format!("<{}> is missing attribute `{name}`", node.tag_name().name()),
            )
        })
    }

    fn f64_attr(&self, node: Node, name: &str) -> Result<f64, Error> {
        let s = self.attr(node, name)?;
        let v: f64 = s.trim().parse().map_err(|_| {
            self.err(
                node,
                format!("attribute `{name}` = \"{s}\" is not a number"),
            )
        })?;
        if !v.is_finite() {
            return Err(self.err(node, format!("attribute `{name}` = \"{s}\" is not finite")));
        }
        Ok(v)
    }

    fn vec3_attr(
        &self,
        node: Node,
        name: &str,
        default: Vector3<f64>,
    ) -> Result<Vector3<f64>, Error> {
        let Some(s) = node.attribute(name) else {
            return Ok(default);
        };
        let parts: Vec<&str> = s.split_whitespace().collect();
        if parts.len() != 3 {
            return Err(self.err(
                node,
                format!("attribute `{name}` = \"{s}\" must hold 3 numbers"),
            ));
        }
        let mut v = Vector3::zeros();
        for (i, p) in parts.iter().enumerate() {
            v[i] = p.parse::<f64>().map_err(|_| {
                self.err(node, format!("attribute `{name}`: \"{p}\" is not a number"))
            })?;
            if !v[i].is_finite() {
                return Err(self.err(node, format!("attribute `{name}`: \"{p}\" is not finite")));
            }
        }
        Ok(v)
    }

    fn origin(&self, parent: Node) -> Result<Isometry3<f64>, Error> {
        match child(parent, "origin") {
            None => Ok(Isometry3::identity()),
            Some(o) => {
                let xyz = self.vec3_attr(o, "xyz", Vector3::zeros())?;
                let rpy = self.vec3_attr(o, "rpy", Vector3::zeros())?;
                Ok(Isometry3::from_parts(
                    Translation3::from(xyz),
                    rotation_from_rpy(&rpy),
                ))
            }
        }
    }
}

fn child<'a>(node: Node<'a, 'a>, tag: &str) -> Option<Node<'a, 'a>> {
    node.children()
        .find(|c| c.is_element() && c.has_tag_name(tag))
}

struct LinkData {
    inertia: Inertia,
    collisions: Vec<(Isometry3<f64>, Geometry)>,
}

struct JointData<'a> {
    node: Node<'a, 'a>,
    name: String,
    kind: &'a str,
    origin: Isometry3<f64>,
    parent: String,
    child: String,
    axis: Unit<Vector3<f64>>,
    limits: (f64, f64, f64, f64),
}

pub(crate) fn parse(text: &str, origin: &str) -> Result<Model, Error> {
    let doc = Document::parse(text).map_err(|e| {
        let pos = e.pos();
        Error::Urdf {
            path: origin.to_string(),
            position: Some((pos.row, pos.col)),
            msg: format!("malformed XML: {e}"),
        }
    })?;
    let ctx = Ctx { doc: &doc, origin };
    let root = doc.root_element();
    if !root.has_tag_name("robot") {
        return Err(ctx.err(root, "the root element must be <robot>"));
    }
    let robot_name = root.attribute("name").unwrap_or("robot").to_string();

    let mut links: HashMap<String, LinkData> = HashMap::new();
    let mut link_order: Vec<String> = Vec::new();
    let mut joints: Vec<JointData> = Vec::new();
    for node in root.children().filter(|n| n.is_element()) {
        match node.tag_name().name() {
            "link" => {
                let name = ctx.attr(node, "name")?.to_string();
                let data = parse_link(&ctx, node)?;
                if links.insert(name.clone(), data).is_some() {
                    return Err(ctx.err(node, format!("link `{name}` is declared twice")));
                }
                link_order.push(name);
            }
            "joint" => joints.push(parse_joint(&ctx, node)?),
            _ => {}
        }
    }
    if links.is_empty() {
        return Err(ctx.err(root, "the robot has no <link>"));
    }
    let mut parent_of: HashMap<&str, usize> = HashMap::new();
    let mut joint_names: HashMap<&str, ()> = HashMap::new();
    for (k, j) in joints.iter().enumerate() {
        if joint_names.insert(j.name.as_str(), ()).is_some() {
            return Err(ctx.err(j.node, format!("joint `{}` is declared twice", j.name)));
        }
        for l in [&j.parent, &j.child] {
            if !links.contains_key(l) {
                return Err(ctx.err(
                    j.node,
                    format!("joint `{}` names unknown link `{l}`", j.name),
                ));
            }
        }
        if j.parent == j.child {
            return Err(ctx.err(
                j.node,
                format!("joint `{}` connects link `{}` to itself", j.name, j.parent),
            ));
        }
        if parent_of.insert(j.child.as_str(), k).is_some() {
            return Err(ctx.err(j.node, format!("link `{}` has two parent joints", j.child)));
        }
    }
    let roots: Vec<&String> = link_order
        .iter()
        .filter(|l| !parent_of.contains_key(l.as_str()))
        .collect();
    if roots.len() != 1 {
        let names: Vec<&str> = roots.iter().map(|s| s.as_str()).collect();
        return Err(ctx.err(
            root,
            format!(
                "the links must form one tree with one root; roots found: [{}]",
                names.join(", ")
            ),
        ));
    }
    let root_link = roots[0].clone();

    // Depth-first walk in declaration order, so the joint order follows the file.
    let mut children_of: HashMap<&str, Vec<usize>> = HashMap::new();
    for (k, j) in joints.iter().enumerate() {
        children_of.entry(j.parent.as_str()).or_default().push(k);
    }
    let mut bodies: Vec<Body> = Vec::new();
    let mut model_joints: Vec<Joint> = Vec::new();
    let mut frames: Vec<Frame> = Vec::new();
    let mut visited = 0usize;
    // Stack entries: (link, body index, body_from_link).
    let root_data = &links[&root_link];
    bodies.push(Body {
        name: root_link.clone(),
        parent: None,
        joint: None,
        parent_from_joint: Isometry3::identity(),
        inertia: root_data.inertia,
        collisions: collisions_of(&root_link, root_data, &Isometry3::identity()),
    });
    frames.push(Frame {
        name: root_link.clone(),
        body: 0,
        body_from_frame: Isometry3::identity(),
    });
    let mut stack: Vec<(String, usize, Isometry3<f64>)> =
        vec![(root_link.clone(), 0, Isometry3::identity())];
    while let Some((link, body, body_from_link)) = stack.pop() {
        visited += 1;
        let kids = children_of.get(link.as_str()).cloned().unwrap_or_default();
        // Reverse so the first declared child is walked first.
        let mut pushes = Vec::new();
        for &k in &kids {
            let j = &joints[k];
            let data = &links[&j.child];
            match j.kind {
                "fixed" => {
                    let body_from_child = body_from_link * j.origin;
                    let b = &mut bodies[body];
                    b.inertia = b
                        .inertia
                        .combined(&data.inertia.transformed(&body_from_child));
                    b.collisions
                        .extend(collisions_of(&j.child, data, &body_from_child));
                    frames.push(Frame {
                        name: j.child.clone(),
                        body,
                        body_from_frame: body_from_child,
                    });
                    pushes.push((j.child.clone(), body, body_from_child));
                }
                _ => {
                    let idx = bodies.len();
                    let jid = model_joints.len();
                    let (lower, upper, effort, velocity) = j.limits;
                    model_joints.push(Joint {
                        name: j.name.clone(),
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
                        name: j.child.clone(),
                        parent: Some(body),
                        joint: Some(jid),
                        parent_from_joint: body_from_link * j.origin,
                        inertia: data.inertia,
                        collisions: collisions_of(&j.child, data, &Isometry3::identity()),
                    });
                    frames.push(Frame {
                        name: j.child.clone(),
                        body: idx,
                        body_from_frame: Isometry3::identity(),
                    });
                    pushes.push((j.child.clone(), idx, Isometry3::identity()));
                }
            }
        }
        // A depth-first order that keeps declaration order: process the children in order, each
        // subtree completely, by pushing them reversed.
        for p in pushes.into_iter().rev() {
            stack.push(p);
        }
    }
    if visited != links.len() {
        return Err(ctx.err(root, "some links are not connected to the root"));
    }
    // The stack walk above visits subtrees depth-first, but bodies were numbered when their parent
    // was expanded (breadth-wise per parent). Renumber bodies depth-first so joint order follows
    // the file: leg_l1..6, leg_r1..6, ...
    let (bodies, model_joints, frames) = renumber_depth_first(bodies, model_joints, frames);

    let nj = model_joints.len();
    let mut support = Vec::with_capacity(bodies.len());
    for i in 0..bodies.len() {
        let mut path = vec![i];
        let mut cur = i;
        while let Some(p) = bodies[cur].parent {
            path.push(p);
            cur = p;
        }
        path.reverse();
        support.push(path);
    }
    Ok(Model {
        name: robot_name,
        bodies,
        joints: model_joints,
        frames,
        nq: 7 + nj,
        nv: 6 + nj,
        gravity: crate::math::gravity_in_world(),
        support,
    })
}

fn renumber_depth_first(
    bodies: Vec<Body>,
    joints: Vec<Joint>,
    frames: Vec<Frame>,
) -> (Vec<Body>, Vec<Joint>, Vec<Frame>) {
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
        for &c in kids[i].iter().rev() {
            stack.push(c);
        }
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
    // Keep frames grouped by body in the new order, stable within a body.
    new_frames.sort_by_key(|f| f.body);
    (new_bodies, new_joints, new_frames)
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

fn parse_link(ctx: &Ctx, node: Node) -> Result<LinkData, Error> {
    let mut inertia = Inertia::zero();
    if let Some(inn) = child(node, "inertial") {
        let origin = ctx.origin(inn)?;
        let mass_node =
            child(inn, "mass").ok_or_else(|| ctx.err(inn, "<inertial> has no <mass>"))?;
        let mass = ctx.f64_attr(mass_node, "value")?;
        if mass < 0.0 {
            return Err(ctx.err(mass_node, format!("mass {mass} kg is negative")));
        }
        let i = child(inn, "inertia").ok_or_else(|| ctx.err(inn, "<inertial> has no <inertia>"))?;
        let g = |n: &str| ctx.f64_attr(i, n);
        let (ixx, ixy, ixz, iyy, iyz, izz) = (
            g("ixx")?,
            g("ixy")?,
            g("ixz")?,
            g("iyy")?,
            g("iyz")?,
            g("izz")?,
        );
        let m = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
        let eig = m.symmetric_eigenvalues();
        if eig.iter().any(|&e| e < -1e-12) {
            return Err(ctx.err(i, "inertia matrix is not positive semi-definite"));
        }
        let (a, b, c) = (eig[0].max(0.0), eig[1].max(0.0), eig[2].max(0.0));
        let tol = 1e-9 * (a + b + c).max(1e-12);
        if a + b + tol < c || a + c + tol < b || b + c + tol < a {
            return Err(ctx.err(
                i,
                "inertia violates the triangle inequality of principal moments",
            ));
        }
        // The URDF inertia is given in the inertial frame; express it in the link frame.
        let r = origin.rotation.to_rotation_matrix();
        inertia = Inertia {
            mass_kg: mass,
            com_in_body: origin.translation.vector,
            inertia_about_com: r.matrix() * m * r.matrix().transpose(),
        };
    }
    let mut collisions = Vec::new();
    for col in node
        .children()
        .filter(|c| c.is_element() && c.has_tag_name("collision"))
    {
        let origin = ctx.origin(col)?;
        let geom =
            child(col, "geometry").ok_or_else(|| ctx.err(col, "<collision> has no <geometry>"))?;
        let shape = geom
            .children()
            .find(|c| c.is_element())
            .ok_or_else(|| ctx.err(geom, "<geometry> is empty"))?;
        let positive = |n: Node, a: &str| -> Result<f64, Error> {
            let v = ctx.f64_attr(n, a)?;
            if v <= 0.0 {
                return Err(ctx.err(n, format!("`{a}` must be positive, got {v}")));
            }
            Ok(v)
        };
        let g = match shape.tag_name().name() {
            "box" => {
                let s = ctx.vec3_attr(shape, "size", Vector3::zeros())?;
                if shape.attribute("size").is_none() || s.iter().any(|&x| x <= 0.0) {
                    return Err(ctx.err(shape, "<box> needs a positive `size`"));
                }
                Geometry::Box {
                    half_extents: s / 2.0,
                }
            }
            "sphere" => Geometry::Sphere {
                radius: positive(shape, "radius")?,
            },
            "cylinder" => Geometry::Cylinder {
                radius: positive(shape, "radius")?,
                half_length: positive(shape, "length")? / 2.0,
            },
            "capsule" => Geometry::Capsule {
                radius: positive(shape, "radius")?,
                half_length: positive(shape, "length")? / 2.0,
            },
            other => {
                return Err(ctx.err(
                    shape,
                    format!("collision geometry <{other}> is not supported; use box, sphere, cylinder or capsule"),
                ));
            }
        };
        collisions.push((origin, g));
    }
    Ok(LinkData {
        inertia,
        collisions,
    })
}

fn parse_joint<'a>(ctx: &Ctx, node: Node<'a, 'a>) -> Result<JointData<'a>, Error> {
    let name = ctx.attr(node, "name")?.to_string();
    let kind = ctx.attr(node, "type")?;
    match kind {
        "revolute" | "continuous" | "fixed" => {}
        other => {
            return Err(ctx.err(
                node,
                format!("joint `{name}` has type `{other}`; only revolute, continuous and fixed are supported"),
            ));
        }
    }
    let origin = ctx.origin(node)?;
    let link_of = |tag: &str| -> Result<String, Error> {
        let n = child(node, tag)
            .ok_or_else(|| ctx.err(node, format!("joint `{name}` has no <{tag}>")))?;
        Ok(ctx.attr(n, "link")?.to_string())
    };
    let parent = link_of("parent")?;
    let child_link = link_of("child")?;
    let axis_node = child(node, "axis");
    let axis_v = match axis_node {
        Some(a) => ctx.vec3_attr(a, "xyz", Vector3::x())?,
        None => Vector3::x(),
    };
    let axis = Unit::try_new(axis_v, 1e-9).ok_or_else(|| {
        ctx.err(
            axis_node.unwrap_or(node),
            format!("joint `{name}` has a zero axis"),
        )
    })?;
    let mut limits = (
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::INFINITY,
        f64::INFINITY,
    );
    if kind == "revolute" {
        let l = child(node, "limit")
            .ok_or_else(|| ctx.err(node, format!("revolute joint `{name}` has no <limit>")))?;
        let lower = if l.attribute("lower").is_some() {
            ctx.f64_attr(l, "lower")?
        } else {
            0.0
        };
        let upper = if l.attribute("upper").is_some() {
            ctx.f64_attr(l, "upper")?
        } else {
            0.0
        };
        let effort = ctx.f64_attr(l, "effort")?;
        let velocity = ctx.f64_attr(l, "velocity")?;
        if lower > upper {
            return Err(ctx.err(
                l,
                format!("joint `{name}`: lower limit {lower} exceeds upper limit {upper}"),
            ));
        }
        if effort <= 0.0 || velocity <= 0.0 {
            return Err(ctx.err(
                l,
                format!("joint `{name}`: effort and velocity limits must be positive"),
            ));
        }
        limits = (lower, upper, effort, velocity);
    } else if kind == "continuous"
        && let Some(l) = child(node, "limit")
    {
        limits.2 = ctx.f64_attr(l, "effort")?;
        limits.3 = ctx.f64_attr(l, "velocity")?;
    }
    Ok(JointData {
        node,
        name,
        kind,
        origin,
        parent,
        child: child_link,
        axis,
        limits,
    })
}
