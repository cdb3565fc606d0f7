//! Where in the text an error is. urdf-rs reports neither a position nor the link or joint its
//! errors come from, so on the error path, and only there, the text is read again with roxmltree:
//! for the position of malformed XML, to find the first `<link>` or `<joint>` that urdf-rs refuses
//! on its own, and for the line of the element a problem of the builder is about.

use super::{Element, Problem};
use crate::error::Error;
use roxmltree::{Document, Node};

/// Attributes that urdf-rs reads as one number (a malformed one is reported without its name).
const NUMBER_ATTRIBUTES: [&str; 26] = [
    "value",
    "ixx",
    "ixy",
    "ixz",
    "iyy",
    "iyz",
    "izz",
    "lower",
    "upper",
    "effort",
    "velocity",
    "acceleration",
    "deceleration",
    "jerk",
    "radius",
    "length",
    "multiplier",
    "offset",
    "soft_lower_limit",
    "soft_upper_limit",
    "k_position",
    "k_velocity",
    "rising",
    "falling",
    "damping",
    "friction",
];

fn error(origin: &str, position: Option<(u32, u32)>, element: &Element, msg: &str) -> Error {
    Error::Urdf {
        path: origin.to_string(),
        position,
        msg: match element {
            Element::Robot => msg.to_string(),
            _ => format!("{element}: {msg}"),
        },
    }
}

fn position_of(doc: &Document, node: Node) -> (u32, u32) {
    let pos = doc.text_pos_at(node.range().start);
    (pos.row, pos.col)
}

/// The element of the root's child `node`, if it is a `<link>` or a `<joint>`.
fn element_of(node: Node) -> Option<Element> {
    let name = node.attribute("name").unwrap_or_default().to_string();
    match node.tag_name().name() {
        "link" => Some(Element::Link(name)),
        "joint" => Some(Element::Joint(name)),
        _ => None,
    }
}

/// The error for `text` that urdf-rs refuses with `err`.
pub(super) fn parse_failure(text: &str, origin: &str, err: &urdf_rs::UrdfError) -> Error {
    let doc = match Document::parse(text) {
        Ok(doc) => doc,
        Err(e) => {
            let pos = e.pos();
            return error(
                origin,
                Some((pos.row, pos.col)),
                &Element::Robot,
                &format!("malformed XML: {e}"),
            );
        }
    };
    let root = doc.root_element();
    for node in root.children().filter(|n| n.is_element()) {
        let Some(element) = element_of(node) else {
            continue;
        };
        if let Err(e) = urdf_rs::read_from_string(&alone(text, root, node)) {
            return error(
                origin,
                Some(position_of(&doc, node)),
                &element,
                &explain(node, &e),
            );
        }
    }
    error(
        origin,
        Some(position_of(&doc, root)),
        &Element::Robot,
        &format!("urdf-rs cannot read the file: {}", plain(err)),
    )
}

/// The error for a problem the builder found.
pub(super) fn problem(text: &str, origin: &str, p: Problem) -> Error {
    let position = Document::parse(text).ok().and_then(|doc| {
        let root = doc.root_element();
        let node = match &p.element {
            Element::Robot => Some(root),
            // The last one: a duplicate is reported at its second declaration.
            element => root
                .children()
                .rfind(|n| n.is_element() && element_of(*n).as_ref() == Some(element)),
        };
        node.map(|n| position_of(&doc, n))
    });
    error(origin, position, &p.element, &p.msg)
}

/// A document holding `node` alone under a `<robot>` with the root's URDF version and namespaces.
fn alone(text: &str, root: Node, node: Node) -> String {
    let mut doc = String::from("<robot");
    if let Some(version) = root.attribute("version") {
        doc.push_str(&format!(" version=\"{}\"", escaped(version)));
    }
    for ns in root.namespaces() {
        match ns.name() {
            Some("xml") => {}
            Some(prefix) => doc.push_str(&format!(" xmlns:{prefix}=\"{}\"", escaped(ns.uri()))),
            None => doc.push_str(&format!(" xmlns=\"{}\"", escaped(ns.uri()))),
        }
    }
    doc.push('>');
    doc.push_str(&text[node.range()]);
    doc.push_str("</robot>");
    doc
}

fn escaped(value: &str) -> String {
    value
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('"', "&quot;")
}

/// urdf-rs's message without serde's `custom: ` prefix.
fn plain(err: &urdf_rs::UrdfError) -> String {
    let msg = err.to_string();
    msg.strip_prefix("custom: ").unwrap_or(&msg).to_string()
}

/// urdf-rs's message for `node`, naming the attribute when it is a number that does not parse.
fn explain(node: Node, err: &urdf_rs::UrdfError) -> String {
    let msg = plain(err);
    if !msg.contains("invalid float literal") {
        return msg;
    }
    for n in node.descendants().filter(|n| n.is_element()) {
        for a in n.attributes() {
            if NUMBER_ATTRIBUTES.contains(&a.name()) && a.value().trim().parse::<f64>().is_err() {
                return format!(
                    "<{}> attribute `{}` = \"{}\" is not a number",
                    n.tag_name().name(),
                    a.name(),
                    a.value()
                );
            }
        }
    }
    msg
}
