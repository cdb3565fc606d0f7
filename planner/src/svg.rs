//! `plan.svg`: a hand-written top view of a [`Plan`]: the vehicle footprint and its inflated
//! band, the regions, the candidate circles, the chosen stances and path, and the targets.

use crate::plan::Plan;
use std::fmt::Write;

/// A top view's canvas: world x to the right and y up (SVG's y runs down), fitted around a set of
/// points with a margin and drawn at a fixed scale. Shared by `plan.svg` and the inspection trial's
/// plan view, so the two figures look alike.
#[derive(Clone, Copy, Debug)]
pub struct PlanCanvas {
    lo: [f64; 2],
    hi: [f64; 2],
    pad_m: f64,
    px_per_m: f64,
}

impl PlanCanvas {
    /// The canvas that holds every one of `points` with `pad_m` around them, at `px_per_m` (a
    /// 2 m square around the origin when there are no finite points).
    pub fn fit(points: impl IntoIterator<Item = [f64; 2]>, pad_m: f64, px_per_m: f64) -> Self {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in points
            .into_iter()
            .filter(|p| p[0].is_finite() && p[1].is_finite())
        {
            lo = [lo[0].min(p[0]), lo[1].min(p[1])];
            hi = [hi[0].max(p[0]), hi[1].max(p[1])];
        }
        if !(lo[0] <= hi[0] && lo[1] <= hi[1]) {
            (lo, hi) = ([-1.0, -1.0], [1.0, 1.0]);
        }
        Self {
            lo,
            hi,
            pad_m,
            px_per_m,
        }
    }

    /// Canvas width and height, px.
    pub fn size_px(&self) -> (f64, f64) {
        (
            (self.hi[0] - self.lo[0] + 2.0 * self.pad_m) * self.px_per_m,
            (self.hi[1] - self.lo[1] + 2.0 * self.pad_m) * self.px_per_m,
        )
    }

    /// Scale, px per m.
    pub fn px_per_m(&self) -> f64 {
        self.px_per_m
    }

    /// SVG x of world x (m), px.
    pub fn x(&self, x_m: f64) -> f64 {
        (x_m - self.lo[0] + self.pad_m) * self.px_per_m
    }

    /// SVG y of world y (m), px.
    pub fn y(&self, y_m: f64) -> f64 {
        (self.hi[1] + self.pad_m - y_m) * self.px_per_m
    }

    /// A `points` attribute (polygon, polyline) for world points.
    pub fn points(&self, ring: &[[f64; 2]]) -> String {
        ring.iter()
            .map(|p| format!("{:.1},{:.1}", self.x(p[0]), self.y(p[1])))
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// Opens the document (its size, the font, a white background); close it with `</svg>`.
    pub fn begin(&self, s: &mut String) {
        let (w, h) = self.size_px();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}" font-family="sans-serif" font-size="11">"#
        );
        let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    }

    /// A stance: its tolerance circle (at least 3 px), a heading tick and `label`.
    pub fn stance(
        &self,
        s: &mut String,
        centre_m: [f64; 2],
        tolerance_radius_m: f64,
        yaw_rad: f64,
        label: &str,
    ) {
        let (cx, cy) = (self.x(centre_m[0]), self.y(centre_m[1]));
        let _ = writeln!(
            s,
            r##"<circle cx="{cx:.1}" cy="{cy:.1}" r="{:.1}" fill="#e0a000" fill-opacity="0.35" stroke="#a06000" stroke-width="1.5"/>"##,
            (tolerance_radius_m * self.px_per_m).max(3.0)
        );
        let (dx, dy) = (yaw_rad.cos() * 18.0, -yaw_rad.sin() * 18.0);
        let _ = writeln!(
            s,
            r##"<line x1="{cx:.1}" y1="{cy:.1}" x2="{:.1}" y2="{:.1}" stroke="#a06000" stroke-width="1.5"/><text x="{:.1}" y="{:.1}">{label}</text>"##,
            cx + dx,
            cy + dy,
            cx + 6.0,
            cy - 6.0,
        );
    }

    /// A target: a red dot with its id as the tooltip.
    pub fn target(&self, s: &mut String, xy_m: [f64; 2], id: &str) {
        let _ = writeln!(
            s,
            r##"<circle cx="{:.1}" cy="{:.1}" r="3" fill="#c00"><title>{id}</title></circle>"##,
            self.x(xy_m[0]),
            self.y(xy_m[1]),
        );
    }

    /// A labelled square marker (the start and end poses).
    pub fn marker(&self, s: &mut String, xy_m: [f64; 2], label: &str, colour: &str) {
        let (x, y) = (self.x(xy_m[0]), self.y(xy_m[1]));
        let _ = writeln!(
            s,
            r##"<rect x="{:.1}" y="{:.1}" width="8" height="8" fill="{colour}"/><text x="{:.1}" y="{:.1}">{label}</text>"##,
            x - 4.0,
            y - 4.0,
            x + 6.0,
            y + 12.0
        );
    }
}

/// Renders the plan as a standalone SVG document (1 m = 120 px).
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
    let c = PlanCanvas::fit(pts, 0.5, 120.0);
    let mut s = String::new();
    c.begin(&mut s);
    let _ = writeln!(
        s,
        r##"<polygon points="{}" fill="#f3e6e6" stroke="#c99" stroke-dasharray="6 4"/>"##,
        c.points(&plan.inflated_footprint_m)
    );
    let _ = writeln!(
        s,
        r##"<polygon points="{}" fill="#bbb" stroke="#555"/>"##,
        c.points(&plan.footprint_m)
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
                        c.x(v[0]),
                        c.y(v[1])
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
    for cand in &plan.candidates {
        let _ = writeln!(
            s,
            r##"<circle cx="{:.1}" cy="{:.1}" r="{:.1}" fill="none" stroke="#e0a000" stroke-width="0.8"><title>candidate: targets {:?}, r = {:.3} m</title></circle>"##,
            c.x(cand.centre_m[0]),
            c.y(cand.centre_m[1]),
            cand.radius_m * c.px_per_m(),
            cand.targets,
            cand.radius_m
        );
    }
    let _ = writeln!(
        s,
        r##"<polyline points="{}" fill="none" stroke="#2a2" stroke-width="2.5"/>"##,
        c.points(&plan.path_m)
    );
    for (k, st) in plan.stances.stances.iter().enumerate() {
        let label = format!("{}: {}", k + 1, st.target_ids.join(","));
        c.stance(
            &mut s,
            st.centre_m,
            st.tolerance_radius_m,
            st.yaw_rad,
            &label,
        );
    }
    for t in &plan.targets {
        c.target(&mut s, [t.position_m[0], t.position_m[1]], &t.id);
    }
    for (name, p) in [("start", plan.stances.start), ("end", plan.stances.end)] {
        c.marker(&mut s, [p.x_m, p.y_m], name, "#222");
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
