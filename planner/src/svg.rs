//! `plan.svg`: a hand-written top view of a [`Plan`]: the vehicle footprint and its inflated
//! band, the regions, the candidate circles, the chosen stances and path, and the targets.

use crate::plan::Plan;
use std::fmt::Write;

/// Renders the plan as a standalone SVG document (1 m = `scale` px).
pub fn plan_svg(plan: &Plan) -> String {
    let mut pts: Vec<[f64; 2]> = plan.inflated_footprint_m.clone();
    pts.extend(plan.path_m.iter().copied());
    for r in &plan.regions {
        for ring in &r.rings {
            pts.extend(ring.iter().copied());
        }
    }
    for t in &plan.targets {
        pts.push([t.position_m[0], t.position_m[1]]);
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in &pts {
        lo = [lo[0].min(p[0]), lo[1].min(p[1])];
        hi = [hi[0].max(p[0]), hi[1].max(p[1])];
    }
    if !lo[0].is_finite() {
        lo = [-1.0, -1.0];
        hi = [1.0, 1.0];
    }
    let pad = 0.5;
    let scale = 120.0;
    let (w, h) = (
        (hi[0] - lo[0] + 2.0 * pad) * scale,
        (hi[1] - lo[1] + 2.0 * pad) * scale,
    );
    // World y up -> SVG y down.
    let x = |v: f64| (v - lo[0] + pad) * scale;
    let y = |v: f64| (hi[1] + pad - v) * scale;
    let poly = |ring: &[[f64; 2]]| {
        ring.iter()
            .map(|p| format!("{:.1},{:.1}", x(p[0]), y(p[1])))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}" font-family="sans-serif" font-size="11">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r##"<polygon points="{}" fill="#f3e6e6" stroke="#c99" stroke-dasharray="6 4"/>"##,
        poly(&plan.inflated_footprint_m)
    );
    let _ = writeln!(
        s,
        r##"<polygon points="{}" fill="#bbb" stroke="#555"/>"##,
        poly(&plan.footprint_m)
    );
    for r in &plan.regions {
        let d: String = r
            .rings
            .iter()
            .map(|ring| {
                let mut p = String::new();
                for (k, v) in ring.iter().enumerate() {
                    let _ = write!(
                        p,
                        "{}{:.1},{:.1} ",
                        if k == 0 { "M" } else { "L" },
                        x(v[0]),
                        y(v[1])
                    );
                }
                p + "Z "
            })
            .collect();
        let _ = writeln!(
            s,
            r##"<path d="{d}" fill="#4a90d9" fill-opacity="0.12" stroke="#4a90d9" stroke-width="0.8" fill-rule="evenodd"><title>region of {}</title></path>"##,
            r.target_id
        );
    }
    for c in &plan.candidates {
        let _ = writeln!(
            s,
            r##"<circle cx="{:.1}" cy="{:.1}" r="{:.1}" fill="none" stroke="#e0a000" stroke-width="0.8"><title>candidate: targets {:?}, r = {:.3} m</title></circle>"##,
            x(c.centre_m[0]),
            y(c.centre_m[1]),
            c.radius_m * scale,
            c.targets,
            c.radius_m
        );
    }
    let _ = writeln!(
        s,
        r##"<polyline points="{}" fill="none" stroke="#2a2" stroke-width="2.5"/>"##,
        poly(&plan.path_m)
    );
    for (k, st) in plan.stances.stances.iter().enumerate() {
        let (cx, cy) = (x(st.centre_m[0]), y(st.centre_m[1]));
        let _ = writeln!(
            s,
            r##"<circle cx="{cx:.1}" cy="{cy:.1}" r="{:.1}" fill="#e0a000" fill-opacity="0.35" stroke="#a06000" stroke-width="1.5"/>"##,
            (st.tolerance_radius_m * scale).max(3.0)
        );
        let (dx, dy) = (st.yaw_rad.cos() * 18.0, -st.yaw_rad.sin() * 18.0);
        let _ = writeln!(
            s,
            r##"<line x1="{cx:.1}" y1="{cy:.1}" x2="{:.1}" y2="{:.1}" stroke="#a06000" stroke-width="1.5"/><text x="{:.1}" y="{:.1}">{}: {}</text>"##,
            cx + dx,
            cy + dy,
            cx + 6.0,
            cy - 6.0,
            k + 1,
            st.target_ids.join(",")
        );
    }
    for t in &plan.targets {
        let _ = writeln!(
            s,
            r##"<circle cx="{:.1}" cy="{:.1}" r="3" fill="#c00"><title>{}</title></circle>"##,
            x(t.position_m[0]),
            y(t.position_m[1]),
            t.id
        );
    }
    for (name, p) in [("start", plan.stances.start), ("end", plan.stances.end)] {
        let _ = writeln!(
            s,
            r##"<rect x="{:.1}" y="{:.1}" width="8" height="8" fill="#222"/><text x="{:.1}" y="{:.1}">{name}</text>"##,
            x(p.x_m) - 4.0,
            y(p.y_m) - 4.0,
            x(p.x_m) + 6.0,
            y(p.y_m) + 12.0
        );
    }
    let _ = writeln!(
        s,
        r##"<text x="8" y="16">{:?}: objective {:.2} s, bound {:.2} s, gap {:.3} %, {} stances, naive {:.2} s</text>"##,
        plan.method,
        plan.objective,
        plan.bound,
        100.0 * plan.gap,
        plan.stances.stances.len(),
        plan.naive.objective
    );
    s.push_str("</svg>\n");
    s
}
