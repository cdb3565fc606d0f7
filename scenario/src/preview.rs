//! A hand-written SVG preview of a scenario: top view (x-y) and side view (x-z) of the body, each
//! target with its normal and id, and the start and end poses.

use super::types::Scenario;
use planner::travel::convex_hull;
use robot::na::{Point3, Vector3};
use robot::planar::Pose2;
use robot::{Geometry, PlacedShape};
use std::fmt::Write as _;

/// Pixels per metre.
const SCALE_PX_PER_M: f64 = 110.0;
/// Margin around each view, m.
const MARGIN_M: f64 = 0.6;
/// Extra canvas width for labels, px.
const LABEL_ROOM_PX: f64 = 170.0;
/// Drawn length of a normal arrow, m.
const NORMAL_LEN_M: f64 = 0.35;

/// Points on the surface of a shape (box corners; rings and caps of round shapes; mesh vertices),
/// world frame, so their 2-D convex hull is the shape's outline in a view.
fn outline_points(shape: &PlacedShape) -> Vec<Vector3<f64>> {
    let mut local = Vec::new();
    let ring = |r: f64, z: f64, out: &mut Vec<Vector3<f64>>| {
        for k in 0..24 {
            let a = k as f64 * std::f64::consts::TAU / 24.0;
            out.push(Vector3::new(r * a.cos(), r * a.sin(), z));
        }
    };
    match &shape.geometry {
        Geometry::Box { half_extents: h } => {
            for i in 0..8 {
                local.push(Vector3::new(
                    if i & 1 == 0 { -h.x } else { h.x },
                    if i & 2 == 0 { -h.y } else { h.y },
                    if i & 4 == 0 { -h.z } else { h.z },
                ));
            }
        }
        Geometry::Cylinder {
            radius,
            half_length,
        } => {
            ring(*radius, -half_length, &mut local);
            ring(*radius, *half_length, &mut local);
        }
        Geometry::Capsule {
            radius,
            half_length,
        } => capsule_points(*radius, *half_length, &mut local),
        Geometry::Sphere { radius } => capsule_points(*radius, 0.0, &mut local),
        Geometry::TriMesh { vertices, .. } => {
            return vertices
                .iter()
                .map(|v| (shape.pose * Point3::new(v[0], v[1], v[2])).coords)
                .collect();
        }
    }
    local
        .into_iter()
        .map(|p| (shape.pose * Point3::from(p)).coords)
        .collect()
}

/// Rings over the two hemispherical caps of a capsule (a sphere when `half_length` is 0).
fn capsule_points(radius: f64, half_length: f64, out: &mut Vec<Vector3<f64>>) {
    for s in [-1.0, 1.0] {
        for j in 0..=6 {
            let el = j as f64 * std::f64::consts::FRAC_PI_2 / 6.0;
            let r = radius * el.cos();
            let z = s * (half_length + radius * el.sin());
            for k in 0..24 {
                let a = k as f64 * std::f64::consts::TAU / 24.0;
                out.push(Vector3::new(r * a.cos(), r * a.sin(), z));
            }
        }
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// One view: which world axes map to the drawing's horizontal and vertical.
struct View {
    title: &'static str,
    /// World axis index drawn horizontally (0 = x) and vertically (1 = y or 2 = z).
    axes: [usize; 2],
    lo: [f64; 2],
    hi: [f64; 2],
    /// Top of the view on the canvas, px.
    top_px: f64,
}

impl View {
    fn px(&self, p: &Vector3<f64>) -> (f64, f64) {
        let u = p[self.axes[0]];
        let v = p[self.axes[1]];
        (
            (u - self.lo[0] + MARGIN_M) * SCALE_PX_PER_M,
            self.top_px + (self.hi[1] - v + MARGIN_M) * SCALE_PX_PER_M,
        )
    }
    fn height_px(&self) -> f64 {
        (self.hi[1] - self.lo[1] + 2.0 * MARGIN_M) * SCALE_PX_PER_M
    }
}

/// Renders the scenario as an SVG document.
pub fn render_svg(scenario: &Scenario) -> String {
    let body = scenario.vehicle_body();
    let outlines: Vec<Vec<Vector3<f64>>> = body.iter().map(outline_points).collect();
    // Extent over body, targets, scanners and poses.
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    let mut grow = |p: &Vector3<f64>| {
        lo = lo.inf(p);
        hi = hi.sup(p);
    };
    outlines.iter().flatten().for_each(&mut grow);
    for t in &scenario.targets {
        grow(&t.position);
        grow(&(t.position + NORMAL_LEN_M * t.normal));
    }
    for p in [&scenario.robot.start, &scenario.robot.end] {
        grow(&Vector3::new(p.x_m, p.y_m, 0.0));
    }
    grow(&Vector3::zeros());
    let top = View {
        title: "top view (x right, y up)",
        axes: [0, 1],
        lo: [lo.x, lo.y],
        hi: [hi.x, hi.y],
        top_px: 30.0,
    };
    let side = View {
        title: "side view from the right (x right, z up)",
        axes: [0, 2],
        lo: [lo.x, lo.z.min(0.0)],
        hi: [hi.x, hi.z],
        top_px: 30.0 + top.height_px() + 40.0,
    };
    // Room on the right for the labels of the frontmost targets.
    let width = (hi.x - lo.x + 2.0 * MARGIN_M) * SCALE_PX_PER_M + LABEL_ROOM_PX;
    let height = side.top_px + side.height_px() + 10.0;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="sans-serif" font-size="11">"#
    );
    let _ = writeln!(
        s,
        r##"<defs><marker id="arrow" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="6" markerHeight="6" orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="#c0392b"/></marker></defs>"##
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="8" y="16" font-size="14" font-weight="bold">{} : {} targets</text>"#,
        escape(&scenario.vehicle.name),
        scenario.targets.len()
    );
    for view in [&top, &side] {
        render_view(&mut s, view, scenario, &outlines, &body, [lo.x, hi.x]);
    }
    s.push_str("</svg>\n");
    s
}

/// One view: its title, the ground line (side view), the world axes, the body's outlines, the
/// targets with their normals and labels, and the start and end poses (top view).
fn render_view(
    s: &mut String,
    view: &View,
    scenario: &Scenario,
    outlines: &[Vec<Vector3<f64>>],
    body: &[PlacedShape],
    x_range_m: [f64; 2],
) {
    let _ = writeln!(
        s,
        r#"<text x="8" y="{:.1}" font-size="12">{}</text>"#,
        view.top_px + 14.0,
        view.title
    );
    // Ground line in the side view.
    if view.axes[1] == 2 {
        let (x0, y0) = view.px(&Vector3::new(x_range_m[0] - MARGIN_M, 0.0, 0.0));
        let (x1, _) = view.px(&Vector3::new(x_range_m[1] + MARGIN_M, 0.0, 0.0));
        let _ = writeln!(
            s,
            r##"<line x1="{x0:.1}" y1="{y0:.1}" x2="{x1:.1}" y2="{y0:.1}" stroke="#7f8c8d" stroke-dasharray="6,4"/>"##
        );
    }
    // World axes at the origin.
    let (ox, oy) = view.px(&Vector3::zeros());
    let mut ex = Vector3::zeros();
    ex[view.axes[0]] = 0.3;
    let mut ey = Vector3::zeros();
    ey[view.axes[1]] = 0.3;
    let (ax, ay) = view.px(&ex);
    let (bx, by) = view.px(&ey);
    let _ = writeln!(
        s,
        r##"<line x1="{ox:.1}" y1="{oy:.1}" x2="{ax:.1}" y2="{ay:.1}" stroke="#e74c3c"/><line x1="{ox:.1}" y1="{oy:.1}" x2="{bx:.1}" y2="{by:.1}" stroke="#27ae60"/>"##
    );
    for (outline, shape) in outlines.iter().zip(body) {
        let pts: Vec<[f64; 2]> = outline
            .iter()
            .map(|p| {
                let (x, y) = view.px(p);
                [x, y]
            })
            .collect();
        let poly: Vec<String> = convex_hull(&pts)
            .iter()
            .map(|p| format!("{:.1},{:.1}", p[0], p[1]))
            .collect();
        let fill = match shape.geometry {
            Geometry::Cylinder { .. } => "#555555",
            _ => "#aab7c4",
        };
        let _ = writeln!(
            s,
            r##"<polygon points="{}" fill="{fill}" fill-opacity="0.35" stroke="#34495e" stroke-width="1"/>"##,
            poly.join(" ")
        );
    }
    for t in &scenario.targets {
        let (x, y) = view.px(&t.position);
        let (nx, ny) = view.px(&(t.position + NORMAL_LEN_M * t.normal));
        let color = match t.kind {
            super::TargetKind::Gap => "#c0392b",
            super::TargetKind::Flush => "#8e44ad",
        };
        let _ = writeln!(
            s,
            r##"<line x1="{x:.1}" y1="{y:.1}" x2="{nx:.1}" y2="{ny:.1}" stroke="#c0392b" stroke-width="1.5" marker-end="url(#arrow)"/><circle cx="{x:.1}" cy="{y:.1}" r="3.5" fill="{color}"/><text x="{:.1}" y="{:.1}" fill="{color}">{}</text>"##,
            nx + 3.0,
            // In the side view left and right targets coincide: right-side labels go below.
            if view.axes[1] == 2 && t.position.y < 0.0 {
                ny + 12.0
            } else {
                ny - 3.0
            },
            escape(&t.id)
        );
    }
    if view.axes[1] == 1 {
        for (label, pose) in [
            ("start", &scenario.robot.start),
            ("end", &scenario.robot.end),
        ] {
            pose_marker(s, view, label, pose);
        }
    }
}

fn pose_marker(s: &mut String, view: &View, label: &str, p: &Pose2) {
    let c = Vector3::new(p.x_m, p.y_m, 0.0);
    let (cy, sy) = (p.yaw_rad.cos(), p.yaw_rad.sin());
    let tip = c + 0.3 * Vector3::new(cy, sy, 0.0);
    let left = c + 0.15 * Vector3::new(-sy, cy, 0.0) - 0.1 * Vector3::new(cy, sy, 0.0);
    let right = c - 0.15 * Vector3::new(-sy, cy, 0.0) - 0.1 * Vector3::new(cy, sy, 0.0);
    let pts: Vec<String> = [tip, left, right]
        .iter()
        .map(|q| {
            let (x, y) = view.px(q);
            format!("{x:.1},{y:.1}")
        })
        .collect();
    let (x, y) = view.px(&c);
    let color = if label == "start" {
        "#27ae60"
    } else {
        "#2980b9"
    };
    let _ = writeln!(
        s,
        r#"<polygon points="{}" fill="{color}"/><text x="{:.1}" y="{:.1}" fill="{color}">{label} ({:.2}, {:.2}, {:.0} deg)</text>"#,
        pts.join(" "),
        x + 10.0,
        y + 16.0,
        p.x_m,
        p.y_m,
        p.yaw_rad.to_degrees()
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_a_square_with_an_inner_point() {
        let h = convex_hull(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5]]);
        assert_eq!(h.len(), 4);
        assert!(!h.contains(&[0.5, 0.5]));
    }
}
