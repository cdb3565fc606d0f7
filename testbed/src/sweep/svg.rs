//! The sweep's figure (`sweep.svg`), hand-written SVG in the style of the study's
//! ([`crate::study::svg`]): a survival heat map over the command grid (one panel per yaw rate,
//! vx across, vy up; each square coloured from red, none passed, to green, all passed, with its
//! rate and median tracking error), then for the other cells a bar chart of the survival rate
//! and a chart of the final goal error (median bar, whisker to the largest), and for the scan
//! holds a chart of the largest scanner error in mm the same way. A function of the
//! report's cells only, so it has the same bytes wherever they are the same.
//!
//! Heat map squares have `class="heat"`, survival bars `class="bar"` and error bars
//! `class="error"`, so a reader (or a test) can count them.

use super::summary::{CellSummary, SweepReport};
use std::fmt::Write;

const WIDTH: f64 = 1000.0;
const HEAT_Y0: f64 = 90.0;
const SQUARE_W: f64 = 62.0;
const SQUARE_H: f64 = 40.0;
const BAR_Y0: f64 = 340.0;
const BAR_H: f64 = 170.0;
const ERR_Y0: f64 = 640.0;
const ERR_H: f64 = 150.0;
const LEFT: f64 = 80.0;

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The fill of a survival rate in [0, 1]: hue 0 (red) to 120 (green).
fn rate_colour(rate: f64) -> String {
    format!("hsl({:.0},65%,48%)", 120.0 * rate.clamp(0.0, 1.0))
}

/// Sorted distinct values of one axis of the command cells.
fn axis_values(cells: &[&CellSummary], axis: usize) -> Vec<f64> {
    let mut v: Vec<f64> = cells
        .iter()
        .filter_map(|c| c.command.map(|k| k[axis]))
        .collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

fn heat_map(s: &mut String, commands: &[&CellSummary]) {
    let (vx, vy, yaw) = (
        axis_values(commands, 0),
        axis_values(commands, 1),
        axis_values(commands, 2),
    );
    let _ = writeln!(
        s,
        r#"<text x="{LEFT}" y="{:.1}" font-size="14">Command grid: survival rate (and median tracking error)</text>"#,
        HEAT_Y0 - 40.0
    );
    let panel_w = SQUARE_W * vx.len() as f64 + 60.0;
    for (p, &w) in yaw.iter().enumerate() {
        let x0 = LEFT + p as f64 * panel_w;
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="12">yaw rate {w} rad/s</text>"#,
            x0 + SQUARE_W * vx.len() as f64 / 2.0,
            HEAT_Y0 - 12.0
        );
        for (j, &y) in vy.iter().enumerate() {
            // vy up: the largest at the top.
            let top = HEAT_Y0 + (vy.len() - 1 - j) as f64 * SQUARE_H;
            if p == 0 {
                let _ = writeln!(
                    s,
                    r#"<text x="{:.1}" y="{:.1}" text-anchor="end" font-size="10">vy {y}</text>"#,
                    x0 - 4.0,
                    top + SQUARE_H / 2.0 + 3.5
                );
            }
            for (i, &x) in vx.iter().enumerate() {
                let left = x0 + i as f64 * SQUARE_W;
                let cell = commands.iter().find(|c| c.command == Some([x, y, w]));
                heat_square(s, left, top, cell.copied());
            }
        }
        for (i, &x) in vx.iter().enumerate() {
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="10">vx {x}</text>"#,
                x0 + (i as f64 + 0.5) * SQUARE_W,
                HEAT_Y0 + vy.len() as f64 * SQUARE_H + 14.0
            );
        }
    }
}

fn heat_square(s: &mut String, left: f64, top: f64, cell: Option<&CellSummary>) {
    let Some(c) = cell else {
        let _ = writeln!(
            s,
            r##"<rect x="{left:.1}" y="{top:.1}" width="{SQUARE_W:.1}" height="{SQUARE_H:.1}" fill="#eeeeee" stroke="white"/>"##
        );
        return;
    };
    let _ = writeln!(
        s,
        r#"<rect class="heat" x="{left:.1}" y="{top:.1}" width="{SQUARE_W:.1}" height="{SQUARE_H:.1}" fill="{}" stroke="white"><title>{}: {}/{} passed</title></rect>"#,
        rate_colour(c.survival_rate),
        escape(&c.cell),
        c.passed,
        c.trials
    );
    let err = c
        .error_median
        .map_or_else(|| "-".to_string(), |e| format!("{e:.3}"));
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="11">{:.2}</text><text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="9">{err}</text>"#,
        left + SQUARE_W / 2.0,
        top + 17.0,
        c.survival_rate,
        left + SQUARE_W / 2.0,
        top + 31.0
    );
}

/// The y axis of a chart from `y0` (top) of height `h` over `[0, top]`, with `ticks`.
fn y_axis(s: &mut String, y0: f64, h: f64, top: f64, ticks: &[f64], label: &str) {
    for &v in ticks {
        let y = y0 + h - v / top * h;
        let _ = writeln!(
            s,
            r##"<line x1="{LEFT}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#e5e5e5"/><text x="{:.1}" y="{:.1}" text-anchor="end" font-size="10">{}</text>"##,
            WIDTH - 20.0,
            LEFT - 5.0,
            y + 3.5,
            crate::ablation::svg::tick_label(v)
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="20" y="{:.1}" transform="rotate(-90 20 {:.1})" text-anchor="middle" font-size="11">{label}</text>"#,
        y0 + h / 2.0,
        y0 + h / 2.0
    );
}

/// The cell names under a chart, rotated.
fn x_labels(s: &mut String, cells: &[&CellSummary], y: f64) {
    let slot = (WIDTH - 20.0 - LEFT) / cells.len().max(1) as f64;
    for (k, c) in cells.iter().enumerate() {
        let x = LEFT + (k as f64 + 0.5) * slot;
        let _ = writeln!(
            s,
            r#"<text x="{x:.1}" y="{y:.1}" transform="rotate(-40 {x:.1} {y:.1})" text-anchor="end" font-size="10">{}</text>"#,
            escape(&c.cell)
        );
    }
}

fn survival_bars(s: &mut String, cells: &[&CellSummary]) {
    let _ = writeln!(
        s,
        r#"<text x="{LEFT}" y="{:.1}" font-size="14">Survival rate per cell</text>"#,
        BAR_Y0 - 15.0
    );
    y_axis(
        s,
        BAR_Y0,
        BAR_H,
        1.0,
        &[0.0, 0.25, 0.5, 0.75, 1.0],
        "survival",
    );
    let slot = (WIDTH - 20.0 - LEFT) / cells.len().max(1) as f64;
    for (k, c) in cells.iter().enumerate() {
        let h = c.survival_rate.clamp(0.0, 1.0) * BAR_H;
        let _ = writeln!(
            s,
            r#"<rect class="bar" x="{:.1}" y="{:.1}" width="{:.1}" height="{h:.1}" fill="{}"><title>{}: {}/{} passed, {} fell</title></rect>"#,
            LEFT + k as f64 * slot + slot * 0.15,
            BAR_Y0 + BAR_H - h,
            slot * 0.7,
            rate_colour(c.survival_rate),
            escape(&c.cell),
            c.passed,
            c.trials,
            c.falls
        );
    }
    x_labels(s, cells, BAR_Y0 + BAR_H + 14.0);
}

/// An error chart's title and unit: what it shows and the factor and name of its unit.
struct ErrorAxis {
    title: &'static str,
    per_m: f64,
    unit: &'static str,
}

/// The goal walks' final goal error, in cm.
const GOAL_ERROR: ErrorAxis = ErrorAxis {
    title: "Final goal error per cell",
    per_m: 100.0,
    unit: "cm",
};
/// The scan holds' largest scanner position error, in mm.
const SCANNER_ERROR: ErrorAxis = ErrorAxis {
    title: "Scan holds: largest scanner position error over the dwell (true pose)",
    per_m: 1000.0,
    unit: "mm",
};

fn error_bars(s: &mut String, cells: &[&CellSummary], y0: f64, axis: &ErrorAxis) {
    let ErrorAxis { title, per_m, unit } = axis;
    let _ = writeln!(
        s,
        r#"<text x="{LEFT}" y="{:.1}" font-size="14">{title} (median bar, whisker to the largest; trials that did not fall)</text>"#,
        y0 - 15.0
    );
    let cm = |v: Option<f64>| v.map(|x| x * per_m);
    let top_raw = cells
        .iter()
        .filter_map(|c| cm(c.error_max))
        .fold(0.0, f64::max)
        .max(1e-3)
        * 1.1;
    let step = crate::ablation::svg::nice_step(top_raw / 5.0);
    let top = (top_raw / step).ceil() * step;
    let ticks: Vec<f64> = (0..=(top / step).round() as usize)
        .map(|i| i as f64 * step)
        .collect();
    y_axis(s, y0, ERR_H, top, &ticks, &format!("error, {unit}"));
    let slot = (WIDTH - 20.0 - LEFT) / cells.len().max(1) as f64;
    let y_of = |v: f64| y0 + ERR_H - v / top * ERR_H;
    for (k, c) in cells.iter().enumerate() {
        let (Some(med), Some(max)) = (cm(c.error_median), cm(c.error_max)) else {
            continue;
        };
        let x = LEFT + k as f64 * slot + slot * 0.25;
        let _ = writeln!(
            s,
            r##"<rect class="error" x="{x:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="#1f77b4"><title>{}: median {med:.2} {unit}, max {max:.2} {unit}</title></rect><line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#333333"/>"##,
            y_of(med),
            slot * 0.5,
            ERR_H - (y_of(med) - y0),
            escape(&c.cell),
            x + slot * 0.25,
            y_of(med),
            x + slot * 0.25,
            y_of(max)
        );
    }
    x_labels(s, cells, y0 + ERR_H + 14.0);
}

/// The figure of `report`.
pub fn render(report: &SweepReport) -> String {
    let commands: Vec<&CellSummary> = report
        .cells
        .iter()
        .filter(|c| c.command.is_some())
        .collect();
    let others: Vec<&CellSummary> = report
        .cells
        .iter()
        .filter(|c| c.command.is_none())
        .collect();
    let (scans, walks): (Vec<&CellSummary>, Vec<&CellSummary>) = others
        .iter()
        .partition(|c| c.error_metric == "scanner_error_max_m");
    let scan_y0 = if walks.is_empty() {
        ERR_Y0
    } else {
        ERR_Y0 + ERR_H + 150.0
    };
    let height = if scans.is_empty() {
        920.0
    } else {
        scan_y0 + ERR_H + 130.0
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height}" viewBox="0 0 {WIDTH} {height}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(
        s,
        r#"<rect x="0" y="0" width="{WIDTH}" height="{height}" fill="white"/>"#
    );
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="24" text-anchor="middle" font-size="16">Robustness sweep: {} trials, {} passed</text>"#,
        WIDTH / 2.0,
        report.trials,
        report.passed
    );
    if !commands.is_empty() {
        heat_map(&mut s, &commands);
    }
    if !others.is_empty() {
        survival_bars(&mut s, &others);
    }
    if !walks.is_empty() {
        error_bars(&mut s, &walks, ERR_Y0, &GOAL_ERROR);
    }
    if !scans.is_empty() {
        error_bars(&mut s, &scans, scan_y0, &SCANNER_ERROR);
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::summary::summarise_cell;
    use crate::sweep::{Suite, cells};
    use controller::ControllerSettings;

    #[test]
    fn the_walking_suite_draws_the_whole_command_grid_and_a_bar_per_other_cell() {
        let cells = cells(Suite::Walking, &ControllerSettings::default());
        let report = SweepReport {
            config: serde_json::json!({}),
            gait_period_s: 1.02,
            trials: 0,
            passed: 0,
            cells: cells.iter().map(|c| summarise_cell(c, &[])).collect(),
            records: Vec::new(),
            timing: super::super::summary::ReportTiming {
                trial_wall_s_total: 0.0,
                trial_wall_s_max: 0.0,
            },
        };
        let svg = render(&report);
        assert_eq!(svg.matches(r#"class="heat""#).count(), 36);
        assert_eq!(svg.matches(r#"class="bar""#).count(), cells.len() - 36);
        assert!(svg.ends_with("</svg>\n"));
        assert_eq!(svg, render(&report));
    }
}
