//! The ablation figure (the paper's `fig:singlestep_compare`) as a standalone SVG: on the left the
//! final base positions of both conditions in the XY plane around the target, with the planner's
//! minimum tolerance circle and a scale bar in cm; on the right box plots of the final position
//! error per condition, in cm.
//!
//! Every scatter marker is one element with `class="point <condition>"` (plus ` fell` when the robot
//! fell in that trial), so a reader (or a test) can count them.

use super::{AblationReport, Condition};
use robot::number::quantile_sorted;
use std::fmt::Write;

/// Figure size, px (the study's figures share it).
pub(crate) const WIDTH: f64 = 960.0;
/// Figure height, px.
pub(crate) const HEIGHT: f64 = 470.0;
/// Left panel: square plot area.
const SC_X0: f64 = 70.0;
const SC_Y0: f64 = 60.0;
const SC_SIZE: f64 = 360.0;
/// Right panel.
const BX_X0: f64 = 580.0;
const BX_Y0: f64 = 60.0;
const BX_W: f64 = 340.0;
const BX_H: f64 = 360.0;

fn colour(c: Condition) -> &'static str {
    match c {
        Condition::SingleStep => "#6a3d9a",
        Condition::VelocityOnly => "#d62728",
    }
}

/// Box-plot statistics of a sample (Tukey): quartiles by linear interpolation, whiskers to the most
/// extreme values within 1.5 IQR of the box, the rest outliers.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxStats {
    /// First quartile.
    pub q1: f64,
    /// Median.
    pub median: f64,
    /// Third quartile.
    pub q3: f64,
    /// Lower whisker end (smallest value >= q1 - 1.5 IQR).
    pub whisker_lo: f64,
    /// Upper whisker end (largest value <= q3 + 1.5 IQR).
    pub whisker_hi: f64,
    /// Values outside the whiskers, ascending.
    pub outliers: Vec<f64>,
}

impl BoxStats {
    /// Statistics of `values`; `None` when empty or not all finite.
    pub fn of(values: &[f64]) -> Option<Self> {
        let s = super::sorted_finite(values)?;
        let q1 = quantile_sorted(&s, 0.25);
        let median = quantile_sorted(&s, 0.5);
        let q3 = quantile_sorted(&s, 0.75);
        let iqr = q3 - q1;
        let (lo_fence, hi_fence) = (q1 - 1.5 * iqr, q3 + 1.5 * iqr);
        let inside: Vec<f64> = s
            .iter()
            .copied()
            .filter(|v| (lo_fence..=hi_fence).contains(v))
            .collect();
        Some(Self {
            q1,
            median,
            q3,
            whisker_lo: inside.first().copied().unwrap_or(q1),
            whisker_hi: inside.last().copied().unwrap_or(q3),
            outliers: s
                .iter()
                .copied()
                .filter(|v| !(lo_fence..=hi_fence).contains(v))
                .collect(),
        })
    }
}

/// A "nice" step (1, 2 or 5 times a power of ten) close to `x > 0`.
pub(crate) fn nice_step(x: f64) -> f64 {
    let p = 10f64.powf(x.log10().floor());
    let f = x / p;
    let m = if f < 1.5 {
        1.0
    } else if f < 3.5 {
        2.0
    } else if f < 7.5 {
        5.0
    } else {
        10.0
    };
    m * p
}

/// Formats a tick value without a trailing `.0` when it is whole.
pub(crate) fn tick_label(v: f64) -> String {
    let r = (v * 1e6).round() / 1e6;
    if (r - r.round()).abs() < 1e-9 {
        format!("{}", r.round() as i64)
    } else {
        format!("{r}")
    }
}

/// Opens a figure of `WIDTH` x `HEIGHT` on white with `title` centred at the top.
pub(crate) fn header(s: &mut String, title: &str) {
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{HEIGHT}" viewBox="0 0 {WIDTH} {HEIGHT}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(
        s,
        r#"<rect x="0" y="0" width="{WIDTH}" height="{HEIGHT}" fill="white"/>"#
    );
    let _ = writeln!(
        s,
        r#"<text x="{}" y="22" text-anchor="middle" font-size="15">{title}</text>"#,
        WIDTH / 2.0
    );
}

/// Renders the figure. `min_tolerance_radius_m` is the planner's smallest tolerance circle (the
/// black circle of the paper's figure).
pub fn render(report: &AblationReport, min_tolerance_radius_m: f64) -> String {
    let mut s = String::new();
    let n_starts = report.starts.len();
    header(
        &mut s,
        &format!(
            "Single-step ablation: {n_starts} random starts, target ({:.2} m, {:.2} m), seed {}",
            report.config.target[0], report.config.target[1], report.config.seed
        ),
    );
    scatter(&mut s, report, min_tolerance_radius_m);
    boxes(&mut s, report, min_tolerance_radius_m);
    s.push_str("</svg>\n");
    s
}

/// The scatter plot's frame: its centre on the target and its scale.
struct ScatterFrame {
    cx: f64,
    cy: f64,
    px_per_m: f64,
    extent_m: f64,
}

/// Panel (a): each trial's final base position about the target, in a frame large enough for
/// the farthest, with the minimum tolerance circle, a scale bar and a legend.
fn scatter(s: &mut String, report: &AblationReport, tol_m: f64) {
    let [tx, ty, _] = report.config.target;
    let mut extent_m: f64 = tol_m.max(0.01);
    for c in &report.conditions {
        for t in &c.trials {
            extent_m = extent_m
                .max((t.final_pose[0] - tx).abs())
                .max((t.final_pose[1] - ty).abs());
        }
    }
    extent_m *= 1.15;
    let half = SC_SIZE / 2.0;
    let (cx, cy) = (SC_X0 + half, SC_Y0 + half);
    let px_per_m = half / extent_m;
    let _ = writeln!(
        s,
        r#"<text x="{cx}" y="{:.1}" text-anchor="middle" font-size="13">(a) final base positions</text>"#,
        SC_Y0 - 10.0
    );
    let frame = ScatterFrame {
        cx,
        cy,
        px_per_m,
        extent_m,
    };
    scatter_grid(s, &frame, [tx, ty]);
    // Minimum tolerance circle and the target.
    let _ = writeln!(
        s,
        r#"<circle class="tolerance" cx="{cx}" cy="{cy}" r="{:.2}" fill="none" stroke="black" stroke-width="1.5"/>"#,
        tol_m * px_per_m
    );
    let _ = writeln!(
        s,
        r#"<path class="target" d="M{:.1} {cy}h12M{cx} {:.1}v12" stroke="black" stroke-width="1"/>"#,
        cx - 6.0,
        cy - 6.0
    );
    scatter_points(s, report, &frame, [tx, ty]);
    scatter_scale_bar(s, &frame);
    scatter_legend(s, report, tol_m);
}

/// Grid lines and ticks every nice step in cm from the target, the box and the axis labels.
fn scatter_grid(s: &mut String, f: &ScatterFrame, [tx, ty]: [f64; 2]) {
    let ScatterFrame {
        cx,
        cy,
        px_per_m,
        extent_m,
    } = *f;
    let step_cm = nice_step(extent_m * 100.0 * 2.0 / 6.0);
    let n = (extent_m * 100.0 / step_cm).floor() as i64;
    let _ = writeln!(s, r##"<g stroke="#e5e5e5" stroke-width="1">"##);
    for i in -n..=n {
        let off_px = i as f64 * step_cm / 100.0 * px_per_m;
        let _ = writeln!(
            s,
            r#"<line x1="{x:.1}" y1="{SC_Y0}" x2="{x:.1}" y2="{:.1}"/><line x1="{SC_X0}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}"/>"#,
            SC_Y0 + SC_SIZE,
            SC_X0 + SC_SIZE,
            x = cx + off_px,
            y = cy - off_px
        );
    }
    s.push_str("</g>\n");
    for i in -n..=n {
        let off_px = i as f64 * step_cm / 100.0 * px_per_m;
        let label = tick_label(i as f64 * step_cm);
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="10">{label}</text><text x="{:.1}" y="{:.1}" text-anchor="end" font-size="10">{label}</text>"#,
            cx + off_px,
            SC_Y0 + SC_SIZE + 14.0,
            SC_X0 - 5.0,
            cy - off_px + 3.5
        );
    }
    let _ = writeln!(
        s,
        r#"<rect x="{SC_X0}" y="{SC_Y0}" width="{SC_SIZE}" height="{SC_SIZE}" fill="none" stroke="black"/>"#
    );
    let _ = writeln!(
        s,
        r#"<text x="{cx}" y="{:.1}" text-anchor="middle">x - {tx:.2} m (cm)</text>"#,
        SC_Y0 + SC_SIZE + 32.0
    );
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="{cy}" text-anchor="middle" transform="rotate(-90 {:.1} {cy})">y - {ty:.2} m (cm)</text>"#,
        SC_X0 - 42.0,
        SC_X0 - 42.0
    );
}

/// One mark per trial: a dot for single steps, a cross for velocity only, faint when it fell.
fn scatter_points(s: &mut String, report: &AblationReport, f: &ScatterFrame, [tx, ty]: [f64; 2]) {
    let to_px = |dx: f64, dy: f64| (f.cx + dx * f.px_per_m, f.cy - dy * f.px_per_m);
    for c in &report.conditions {
        let col = colour(c.condition);
        let name = match c.condition {
            Condition::SingleStep => "single-step",
            Condition::VelocityOnly => "velocity-only",
        };
        for t in &c.trials {
            let (x, y) = to_px(t.final_pose[0] - tx, t.final_pose[1] - ty);
            let (fell, opacity) = if t.fell { (" fell", 0.35) } else { ("", 0.85) };
            match c.condition {
                Condition::SingleStep => {
                    let _ = writeln!(
                        s,
                        r#"<circle class="point {name}{fell}" cx="{x:.2}" cy="{y:.2}" r="3.5" fill="{col}" fill-opacity="{opacity}"><title>trial {} error {:.1} mm</title></circle>"#,
                        t.index,
                        t.error_m * 1e3
                    );
                }
                Condition::VelocityOnly => {
                    let _ = writeln!(
                        s,
                        r#"<path class="point {name}{fell}" d="M{:.2} {:.2}l8 8m0 -8l-8 8" stroke="{col}" stroke-width="1.8" stroke-opacity="{opacity}"><title>trial {} error {:.1} mm</title></path>"#,
                        x - 4.0,
                        y - 4.0,
                        t.index,
                        t.error_m * 1e3
                    );
                }
            }
        }
    }
}

/// A scale bar, bottom left inside the plot.
fn scatter_scale_bar(s: &mut String, f: &ScatterFrame) {
    let (extent_m, px_per_m) = (f.extent_m, f.px_per_m);
    let bar_cm = nice_step(extent_m * 100.0 / 2.5);
    let bar_px = bar_cm / 100.0 * px_per_m;
    let (bx, by) = (SC_X0 + 14.0, SC_Y0 + SC_SIZE - 16.0);
    let _ = writeln!(
        s,
        r#"<g class="scale-bar" stroke="black" stroke-width="2"><line x1="{bx:.1}" y1="{by:.1}" x2="{:.1}" y2="{by:.1}"/><line x1="{bx:.1}" y1="{:.1}" x2="{bx:.1}" y2="{:.1}"/><line x1="{x2:.1}" y1="{:.1}" x2="{x2:.1}" y2="{:.1}"/></g><text x="{:.1}" y="{:.1}" text-anchor="middle">{} cm</text>"#,
        bx + bar_px,
        by - 4.0,
        by + 4.0,
        by - 4.0,
        by + 4.0,
        bx + bar_px / 2.0,
        by - 7.0,
        tick_label(bar_cm),
        x2 = bx + bar_px
    );
}

/// The legend, top left inside the plot.
fn scatter_legend(s: &mut String, report: &AblationReport, tol_m: f64) {
    let (lx, ly) = (SC_X0 + 10.0, SC_Y0 + 10.0);
    let _ = writeln!(
        s,
        r##"<rect x="{lx}" y="{ly}" width="210" height="62" fill="white" fill-opacity="0.85" stroke="#999"/>"##
    );
    for (k, c) in report.conditions.iter().enumerate() {
        let y = ly + 16.0 + 18.0 * k as f64;
        let col = colour(c.condition);
        match c.condition {
            Condition::SingleStep => {
                let _ = write!(
                    s,
                    r#"<circle cx="{:.1}" cy="{:.1}" r="3.5" fill="{col}"/>"#,
                    lx + 12.0,
                    y - 4.0
                );
            }
            Condition::VelocityOnly => {
                let _ = write!(
                    s,
                    r#"<path d="M{:.1} {:.1}l8 8m0 -8l-8 8" stroke="{col}" stroke-width="1.8"/>"#,
                    lx + 8.0,
                    y - 8.0
                );
            }
        }
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{y:.1}">{} (n={}, {} fell)</text>"#,
            lx + 24.0,
            c.condition.label(),
            c.summary.trials,
            c.summary.falls
        );
    }
    let y = ly + 52.0;
    let _ = writeln!(
        s,
        r#"<circle cx="{:.1}" cy="{:.1}" r="5" fill="none" stroke="black" stroke-width="1.5"/><text x="{:.1}" y="{y:.1}">min tolerance circle r = {:.1} cm</text>"#,
        lx + 12.0,
        y - 4.0,
        lx + 24.0,
        tol_m * 100.0
    );
}

fn boxes(s: &mut String, report: &AblationReport, tol_m: f64) {
    let stats: Vec<(Condition, Option<BoxStats>)> = report
        .conditions
        .iter()
        .map(|c| {
            let cm: Vec<f64> = c
                .trials
                .iter()
                .filter(|t| !t.fell)
                .map(|t| t.error_m * 100.0)
                .collect();
            (c.condition, BoxStats::of(&cm))
        })
        .collect();
    let mut top_cm: f64 = tol_m * 100.0;
    for (_, b) in &stats {
        if let Some(b) = b {
            top_cm = top_cm
                .max(b.whisker_hi)
                .max(b.outliers.last().copied().unwrap_or(0.0));
        }
    }
    let step_cm = nice_step((top_cm * 1.1).max(0.1) / 6.0);
    let top_cm = ((top_cm * 1.1).max(0.1) / step_cm).ceil() * step_cm;
    let to_y = |v_cm: f64| BX_Y0 + BX_H - v_cm / top_cm * BX_H;
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="13">(b) final position error (falls left out)</text>"#,
        BX_X0 + BX_W / 2.0,
        BX_Y0 - 10.0
    );
    let n_ticks = (top_cm / step_cm).round() as i64;
    for i in 0..=n_ticks {
        let v = i as f64 * step_cm;
        let y = to_y(v);
        let _ = writeln!(
            s,
            r##"<line x1="{BX_X0}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#e5e5e5"/><text x="{:.1}" y="{:.1}" text-anchor="end" font-size="10">{}</text>"##,
            BX_X0 + BX_W,
            BX_X0 - 5.0,
            y + 3.5,
            tick_label(v)
        );
    }
    let _ = writeln!(
        s,
        r#"<rect x="{BX_X0}" y="{BX_Y0}" width="{BX_W}" height="{BX_H}" fill="none" stroke="black"/>"#
    );
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" transform="rotate(-90 {:.1} {:.1})">final position error (cm)</text>"#,
        BX_X0 - 40.0,
        BX_Y0 + BX_H / 2.0,
        BX_X0 - 40.0,
        BX_Y0 + BX_H / 2.0
    );
    let ty = to_y(tol_m * 100.0);
    let _ = writeln!(
        s,
        r#"<line class="tolerance" x1="{BX_X0}" y1="{ty:.1}" x2="{:.1}" y2="{ty:.1}" stroke="black" stroke-dasharray="5 4"/><text x="{:.1}" y="{:.1}" text-anchor="end" font-size="10">min tolerance radius</text>"#,
        BX_X0 + BX_W,
        BX_X0 + BX_W - 4.0,
        ty - 4.0
    );
    let slot = BX_W / stats.len().max(1) as f64;
    let half_w = 35.0;
    for (k, (c, b)) in stats.iter().enumerate() {
        let x = BX_X0 + slot * (k as f64 + 0.5);
        let col = colour(*c);
        let _ = writeln!(
            s,
            r#"<text x="{x:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
            BX_Y0 + BX_H + 18.0,
            c.label()
        );
        let Some(b) = b else {
            let _ = writeln!(
                s,
                r#"<text x="{x:.1}" y="{:.1}" text-anchor="middle">every trial fell</text>"#,
                BX_Y0 + BX_H / 2.0
            );
            continue;
        };
        let _ = writeln!(
            s,
            r#"<g class="box {}" stroke="{col}" stroke-width="1.5"><line x1="{x:.1}" y1="{:.2}" x2="{x:.1}" y2="{:.2}"/><line x1="{x:.1}" y1="{:.2}" x2="{x:.1}" y2="{:.2}"/><line x1="{:.1}" y1="{lo:.2}" x2="{:.1}" y2="{lo:.2}"/><line x1="{:.1}" y1="{hi:.2}" x2="{:.1}" y2="{hi:.2}"/><rect x="{:.1}" y="{:.2}" width="{:.1}" height="{:.2}" fill="{col}" fill-opacity="0.15"/><line x1="{:.1}" y1="{md:.2}" x2="{:.1}" y2="{md:.2}" stroke-width="2.5"/></g>"#,
            c.label(),
            to_y(b.whisker_lo),
            to_y(b.q1),
            to_y(b.q3),
            to_y(b.whisker_hi),
            x - half_w / 2.0,
            x + half_w / 2.0,
            x - half_w / 2.0,
            x + half_w / 2.0,
            x - half_w,
            to_y(b.q3),
            2.0 * half_w,
            (to_y(b.q1) - to_y(b.q3)).max(0.5),
            x - half_w,
            x + half_w,
            lo = to_y(b.whisker_lo),
            hi = to_y(b.whisker_hi),
            md = to_y(b.median)
        );
        for o in &b.outliers {
            let _ = writeln!(
                s,
                r#"<circle class="outlier" cx="{x:.1}" cy="{:.2}" r="3" fill="none" stroke="{col}"/>"#,
                to_y(*o)
            );
        }
        let _ = writeln!(
            s,
            r#"<text x="{x:.1}" y="{:.1}" text-anchor="middle" font-size="10">median {:.2} cm</text>"#,
            BX_Y0 + BX_H + 32.0,
            b.median
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_stats_follow_tukey() {
        let b = BoxStats::of(&[1.0, 2.0, 3.0, 4.0, 100.0]).unwrap();
        assert_eq!((b.q1, b.median, b.q3), (2.0, 3.0, 4.0));
        assert_eq!((b.whisker_lo, b.whisker_hi), (1.0, 4.0));
        assert_eq!(b.outliers, vec![100.0]);
        let one = BoxStats::of(&[0.5]).unwrap();
        assert_eq!((one.whisker_lo, one.whisker_hi), (0.5, 0.5));
        assert!(one.outliers.is_empty());
        assert!(BoxStats::of(&[]).is_none());
    }

    #[test]
    fn nice_steps_are_1_2_5() {
        assert_eq!(nice_step(0.9), 1.0);
        assert_eq!(nice_step(2.7), 2.0);
        assert_eq!(nice_step(4.0), 5.0);
        assert_eq!(nice_step(8.0), 10.0);
        assert!((nice_step(0.031) - 0.02).abs() < 1e-12);
        assert_eq!(tick_label(5.0), "5");
        assert_eq!(tick_label(-0.5), "-0.5");
    }
}
