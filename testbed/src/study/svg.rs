//! The study's figures (the paper's `fig:time_plot`), in the style of the ablation figure
//! ([`crate::ablation::svg`]): line panels against the number of targets, one line per series
//! through its medians over the seeds, a band from the smallest to the largest value.
//!
//! `study.svg` ([`render`]) draws the measured execution time of each plan and its stances: a
//! function of `summary.json` only, so it has the same bytes wherever the summary does.
//! `timing.svg` ([`render_timing`]) draws the planner's wall-clock stage times (log scale) with
//! the paper's overall time; it differs from run to run as the timings do.
//!
//! Each median marker is an element with `class="median <series>"`, so a reader (or a test) can
//! count them.

use super::summary::{PAPER_TABLE_I, Spread, StudySummary, TimingSummary};
use crate::ablation::svg::{header, nice_step, tick_label};
use std::fmt::Write;

const PANEL_W: f64 = 360.0;
const PANEL_H: f64 = 340.0;
const PANEL_Y0: f64 = 60.0;
const LEFT_X0: f64 = 80.0;
const RIGHT_X0: f64 = 570.0;

/// One line of a panel: a value per number of targets.
struct Series {
    label: String,
    class: String,
    colour: &'static str,
    dashed: bool,
    /// `(targets, spread)`; sizes without a value are left out.
    points: Vec<(f64, Spread)>,
}

/// The plot area of a panel and its axes.
struct Panel<'a> {
    x0: f64,
    title: &'a str,
    y_label: &'a str,
    /// Numbers of targets (x ticks).
    xs: &'a [f64],
    log_y: bool,
}

fn plan_colour(plan: &str) -> &'static str {
    match plan {
        "mip" => "#6a3d9a",
        "naive" => "#d62728",
        "heuristic" => "#1f77b4",
        _ => "#2ca02c",
    }
}

impl Panel<'_> {
    fn x_px(&self, x: f64) -> f64 {
        let (lo, hi) = (self.xs[0], self.xs[self.xs.len() - 1]);
        if hi > lo {
            self.x0 + 20.0 + (x - lo) / (hi - lo) * (PANEL_W - 40.0)
        } else {
            self.x0 + PANEL_W / 2.0
        }
    }

    /// The y range `(lo, hi)` and the ticks: nice steps from 0, or decades on a log scale.
    fn y_axis(&self, series: &[Series]) -> (f64, f64, Vec<f64>) {
        let values = series
            .iter()
            .flat_map(|s| s.points.iter().flat_map(|(_, p)| [p.min, p.max]));
        if self.log_y {
            let pos: Vec<f64> = values.filter(|v| *v > 0.0).collect();
            let lo = pos.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = pos.iter().copied().fold(0.0, f64::max);
            let (lo, hi) = if pos.is_empty() {
                (0.1, 10.0)
            } else {
                (lo, hi)
            };
            let (d0, d1) = (
                lo.log10().floor() as i32,
                (hi.log10().ceil() as i32).max(lo.log10().floor() as i32 + 1),
            );
            let ticks = (d0..=d1).map(|d| 10f64.powi(d)).collect();
            (10f64.powi(d0), 10f64.powi(d1), ticks)
        } else {
            let top = values.fold(0.0, f64::max).max(1e-9) * 1.1;
            let step = nice_step(top / 6.0);
            let top = (top / step).ceil() * step;
            let n = (top / step).round() as usize;
            (0.0, top, (0..=n).map(|i| i as f64 * step).collect())
        }
    }

    fn y_px(&self, v: f64, lo: f64, hi: f64) -> f64 {
        let f = if self.log_y {
            (v.max(lo).log10() - lo.log10()) / (hi.log10() - lo.log10())
        } else {
            (v - lo) / (hi - lo)
        };
        PANEL_Y0 + PANEL_H - f * PANEL_H
    }

    fn frame(&self, s: &mut String, lo: f64, hi: f64, ticks: &[f64]) {
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="13">{}</text>"#,
            self.x0 + PANEL_W / 2.0,
            PANEL_Y0 - 10.0,
            self.title
        );
        for &v in ticks {
            let y = self.y_px(v, lo, hi);
            let _ = writeln!(
                s,
                r##"<line x1="{:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#e5e5e5"/><text x="{:.1}" y="{:.1}" text-anchor="end" font-size="10">{}</text>"##,
                self.x0,
                self.x0 + PANEL_W,
                self.x0 - 5.0,
                y + 3.5,
                tick_label(v)
            );
        }
        for &x in self.xs {
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="10">{}</text>"#,
                self.x_px(x),
                PANEL_Y0 + PANEL_H + 14.0,
                tick_label(x)
            );
        }
        let _ = writeln!(
            s,
            r#"<rect x="{:.1}" y="{PANEL_Y0}" width="{PANEL_W}" height="{PANEL_H}" fill="none" stroke="black"/>"#,
            self.x0
        );
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">number of targets</text>"#,
            self.x0 + PANEL_W / 2.0,
            PANEL_Y0 + PANEL_H + 32.0
        );
        let (lx, ly) = (self.x0 - 48.0, PANEL_Y0 + PANEL_H / 2.0);
        let _ = writeln!(
            s,
            r#"<text x="{lx:.1}" y="{ly:.1}" text-anchor="middle" transform="rotate(-90 {lx:.1} {ly:.1})">{}</text>"#,
            self.y_label
        );
    }

    fn draw(&self, s: &mut String, series: &[Series]) {
        let (lo, hi, ticks) = self.y_axis(series);
        self.frame(s, lo, hi, &ticks);
        for se in series {
            let band: Vec<String> =
                se.points
                    .iter()
                    .map(|(x, p)| format!("{:.2},{:.2}", self.x_px(*x), self.y_px(p.max, lo, hi)))
                    .chain(se.points.iter().rev().map(|(x, p)| {
                        format!("{:.2},{:.2}", self.x_px(*x), self.y_px(p.min, lo, hi))
                    }))
                    .collect();
            if se.points.len() >= 2 {
                let _ = writeln!(
                    s,
                    r#"<polygon class="band {}" points="{}" fill="{}" fill-opacity="0.12" stroke="none"/>"#,
                    se.class,
                    band.join(" "),
                    se.colour
                );
            }
            let line: Vec<String> = se
                .points
                .iter()
                .map(|(x, p)| format!("{:.2},{:.2}", self.x_px(*x), self.y_px(p.median, lo, hi)))
                .collect();
            let dash = if se.dashed {
                r#" stroke-dasharray="6 4""#
            } else {
                ""
            };
            let _ = writeln!(
                s,
                r#"<polyline class="line {}" points="{}" fill="none" stroke="{}" stroke-width="1.8"{dash}/>"#,
                se.class,
                line.join(" "),
                se.colour
            );
            for (x, p) in &se.points {
                let (px, py) = (self.x_px(*x), self.y_px(p.median, lo, hi));
                let _ = writeln!(
                    s,
                    r#"<circle class="median {}" cx="{px:.2}" cy="{py:.2}" r="3" fill="{}"><title>{}: {} targets, median {:.3} (min {:.3}, max {:.3}, n={})</title></circle>"#,
                    se.class, se.colour, se.label, x, p.median, p.min, p.max, p.n
                );
            }
        }
        self.legend(s, series);
    }

    fn legend(&self, s: &mut String, series: &[Series]) {
        let (lx, ly) = (self.x0 + 10.0, PANEL_Y0 + 10.0);
        let _ = writeln!(
            s,
            r##"<rect x="{lx:.1}" y="{ly:.1}" width="170" height="{:.1}" fill="white" fill-opacity="0.85" stroke="#999"/>"##,
            8.0 + 16.0 * series.len() as f64
        );
        for (k, se) in series.iter().enumerate() {
            let y = ly + 16.0 + 16.0 * k as f64;
            let dash = if se.dashed {
                r#" stroke-dasharray="6 4""#
            } else {
                ""
            };
            let _ = writeln!(
                s,
                r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{}" stroke-width="1.8"{dash}/><text x="{:.1}" y="{y:.1}">{}</text>"#,
                lx + 6.0,
                y - 4.0,
                lx + 26.0,
                y - 4.0,
                se.colour,
                lx + 32.0,
                se.label
            );
        }
    }
}

fn sizes_of(sum: &StudySummary) -> Vec<f64> {
    let mut xs: Vec<f64> = sum.sizes.iter().map(|r| r.targets as f64).collect();
    xs.sort_by(f64::total_cmp);
    xs
}

/// `study.svg`: (a) measured execution time per plan, (b) stances per plan, against the number
/// of targets. A function of the summary only.
pub fn render(sum: &StudySummary) -> String {
    let xs = sizes_of(sum);
    let mut s = String::new();
    let seeds = sum.args["seeds"].as_u64().unwrap_or(0);
    header(
        &mut s,
        &format!(
            "Execution against the number of targets: {} trials, {seeds} seeds per size",
            sum.trials
        ),
    );
    if xs.is_empty() {
        s.push_str("</svg>\n");
        return s;
    }
    let plans: Vec<String> = sum
        .sizes
        .first()
        .map(|r| r.plans.iter().map(|p| p.plan.clone()).collect())
        .unwrap_or_default();
    let series = |f: fn(&super::summary::PlanRow) -> Option<Spread>| -> Vec<Series> {
        plans
            .iter()
            .map(|p| {
                let mut points: Vec<(f64, Spread)> = sum
                    .sizes
                    .iter()
                    .filter_map(|r| {
                        let row = r.plans.iter().find(|x| &x.plan == p)?;
                        Some((r.targets as f64, f(row)?))
                    })
                    .collect();
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                Series {
                    label: p.clone(),
                    class: p.clone(),
                    colour: plan_colour(p),
                    dashed: false,
                    points,
                }
            })
            .collect()
    };
    let exec = Panel {
        x0: LEFT_X0,
        title: "(a) execution time (completed trials)",
        y_label: "simulated task time (s)",
        xs: &xs,
        log_y: false,
    };
    exec.draw(&mut s, &series(|r| r.task_time_s));
    let stances = Panel {
        x0: RIGHT_X0,
        title: "(b) stances of the plan",
        y_label: "stances",
        xs: &xs,
        log_y: false,
    };
    stances.draw(&mut s, &series(|r| r.stances));
    s.push_str("</svg>\n");
    s
}

/// `timing.svg`: the planner's stage times of the MIP plan, the naive plan's overall time and
/// the paper's overall time, against the number of targets (log scale; wall clock).
pub fn render_timing(t: &TimingSummary) -> String {
    let mut xs: Vec<f64> = t.timing.iter().map(|r| r.targets as f64).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    let mut s = String::new();
    header(
        &mut s,
        "Planning time against the number of targets (wall clock, this machine)",
    );
    if xs.is_empty() {
        s.push_str("</svg>\n");
        return s;
    }
    type Stage = fn(&super::summary::StageRow) -> Option<Spread>;
    let stages: [(&str, &str, &'static str, Stage); 5] = [
        ("IK", "ik", "#1f77b4", |r| r.ik_s),
        ("OC", "overlap", "#ff7f0e", |r| r.overlap_s),
        ("TCG", "circles", "#2ca02c", |r| r.circles_s),
        ("MIP", "mip-stage", "#8c564b", |r| r.mip_s),
        ("overall (MIP plan)", "overall-mip", "#6a3d9a", |r| {
            r.overall_s
        }),
    ];
    let pick = |plan: &str, f: Stage| -> Vec<(f64, Spread)> {
        t.timing
            .iter()
            .filter(|r| r.plan == plan)
            .filter_map(|r| Some((r.targets as f64, f(r)?)))
            .collect()
    };
    let mut series: Vec<Series> = stages
        .iter()
        .map(|&(label, class, colour, f)| Series {
            label: label.to_string(),
            class: class.to_string(),
            colour,
            dashed: false,
            points: pick("mip", f),
        })
        .collect();
    series.push(Series {
        label: "overall (naive plan)".into(),
        class: "overall-naive".into(),
        colour: "#d62728",
        dashed: false,
        points: pick("naive", |r| r.overall_s),
    });
    let paper: Vec<(f64, Spread)> = PAPER_TABLE_I
        .iter()
        .filter(|(n, _)| xs.contains(&(*n as f64)))
        .map(|(n, v)| {
            (
                *n as f64,
                Spread {
                    min: v[4],
                    q1: v[4],
                    median: v[4],
                    q3: v[4],
                    max: v[4],
                    mean: v[4],
                    n: 1,
                },
            )
        })
        .collect();
    series.push(Series {
        label: "overall, paper (mean)".into(),
        class: "paper".into(),
        colour: "#000000",
        dashed: true,
        points: paper,
    });
    series.retain(|se| !se.points.is_empty());
    let panel = Panel {
        x0: LEFT_X0 + 160.0,
        title: "planner stage times (median over seeds, band: min to max)",
        y_label: "time (s, log scale)",
        xs: &xs,
        log_y: true,
    };
    panel.draw(&mut s, &series);
    s.push_str("</svg>\n");
    s
}
