//! The inspection trial's report: the plan it used, per stance, target and leg what happened
//! (beside what the route predicted), contacts, falls, MPC statistics and the trace, with its CSV
//! and SVG renderings.

use super::TrialPhase;
pub use super::contacts::{ContactEpisode, ContactReport, MAX_CONTACT_EPISODES};
use planner::Method;
use planner::route::geometry::LegKind;
use planner::route::time_model::StanceWork;
use planner::svg::PlanCanvas;
use serde::Serialize;
use std::fmt::Write as _;

/// A planned stance as written to the report.
#[derive(Clone, Debug, Serialize)]
pub struct PlannedStance {
    /// Base position, m.
    pub centre_m: [f64; 2],
    /// Base heading, rad.
    pub yaw_rad: f64,
    /// Tolerance radius, m.
    pub tolerance_radius_m: f64,
    /// Target ids served, in scan order.
    pub target_ids: Vec<String>,
}

/// The plan the trial used.
#[derive(Clone, Debug, Serialize)]
pub struct PlanSummary {
    /// Method.
    pub method: Method,
    /// Stances in visiting order.
    pub stances: Vec<PlannedStance>,
    /// Start pose `[x (m), y (m), yaw (rad)]`.
    pub start: [f64; 3],
    /// End pose.
    pub end: [f64; 3],
    /// The route's walked path (its legs' trajectory samples), m.
    pub path_m: Vec<[f64; 2]>,
    /// Planned walking distance, m.
    pub path_length_m: f64,
    /// The planner's objective (the predicted task time less the overlap bonus, or the paper's
    /// constant costs), s.
    pub objective_s: f64,
    /// The route's predicted task time, s.
    pub predicted_task_time_s: f64,
    /// Planning time, s (wall).
    pub planning_s: f64,
    /// Vehicle ground footprint, m.
    pub footprint_m: Vec<[f64; 2]>,
    /// Target positions (x, y), m, with their ids.
    pub targets: Vec<(String, [f64; 2])>,
}

/// Outcome at one stance.
#[derive(Clone, Debug, Serialize)]
pub struct StanceReport {
    /// Index in the plan (0-based).
    pub index: usize,
    /// Whether the controller reported the goal reached (false: timeout or fall).
    pub reached: bool,
    /// Whether the walk timed out.
    pub timed_out: bool,
    /// Final base position error against the stance centre when the arm started, m.
    pub base_error_m: f64,
    /// Final base heading error, rad.
    pub base_error_rad: f64,
    /// Whether the base stood inside the tolerance circle.
    pub inside_tolerance: bool,
    /// Time spent walking to the stance, s.
    pub walking_s: f64,
    /// The route's prediction of that walk, s.
    pub predicted_walking_s: f64,
    /// Duration of the route leg's trajectory, s (the time model's input).
    pub leg_motion_s: f64,
    /// How the route's leg to it was built.
    pub leg_kind: LegKind,
    /// Largest distance of the base from the leg's path while walking it, m.
    pub route_deviation_max_m: f64,
    /// Time spent standing (settling and scanning) at it, s.
    pub standing_s: f64,
    /// The route's prediction of that, s.
    pub predicted_standing_s: f64,
    /// What the route predicted the stance does (the time model's input).
    pub work: StanceWork,
    /// Simulated time of arrival, s.
    pub arrival_t_s: f64,
    /// Ticks with a robot-vehicle contact while walking to and standing at this stance.
    pub contact_ticks: usize,
}

/// Outcome of one target.
#[derive(Clone, Debug, Serialize)]
pub struct TargetReport {
    /// Target id.
    pub id: String,
    /// Stance index it was scanned from.
    pub stance: usize,
    /// Whether the scan hold completed.
    pub scanned: bool,
    /// Why not, when not scanned.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// Samples measured during the hold.
    pub hold_samples: usize,
    /// Mean scanner position error during the hold, m.
    pub position_error_mean_m: f64,
    /// Largest scanner position error during the hold, m.
    pub position_error_max_m: f64,
    /// Largest scanner orientation error during the hold (optical axis when roll is free), rad.
    pub orientation_error_max_rad: f64,
    /// Simulated time the reach started, s.
    pub start_t_s: f64,
    /// Whether the arm went through a via pose (the direct path was blocked).
    pub via_pose: bool,
    /// Whether the arm followed a path of the joint-space path planner
    /// ([`controller::arm_path`]; the direct move and every via pose were blocked).
    pub planned_path: bool,
    /// Intermediate poses between carry and scan pose (via pose or planned waypoints).
    pub path_waypoints: usize,
    /// Largest position error in each tenth of the measured hold, m (where in the hold the
    /// error occurs).
    pub position_error_by_tenth_m: [f64; 10],
    /// Reached straight from the previous target's scan pose (a chained scan at a stance that
    /// serves several targets) instead of from the carry pose.
    pub chained: bool,
    /// Time the dwell waited, after the settle time, for the scanner to hold within
    /// `scan_start_error_m` of its pose, s.
    pub scan_wait_s: f64,
}

/// Walk to the end pose.
#[derive(Clone, Debug, Serialize)]
pub struct EndReport {
    /// Whether the end pose was reached.
    pub reached: bool,
    /// Final base position error, m.
    pub base_error_m: f64,
    /// Final heading error, rad.
    pub base_error_rad: f64,
    /// Time spent walking to it, s.
    pub walking_s: f64,
    /// The route's prediction of that walk, s.
    pub predicted_walking_s: f64,
    /// Duration of the route leg's trajectory, s.
    pub leg_motion_s: f64,
    /// Largest distance of the base from the leg's path while walking it, m.
    pub route_deviation_max_m: f64,
}

/// A fall.
#[derive(Clone, Debug, Serialize)]
pub struct FallReport {
    /// Simulated time, s.
    pub t_s: f64,
    /// Stance the robot was at or walking to (1-based, `n + 1` = end pose).
    pub stance: usize,
    /// Phase.
    pub phase: TrialPhase,
    /// Base pose `[x, y, yaw]` at the fall.
    pub base: [f64; 3],
}

/// MPC statistics of the trial.
#[derive(Clone, Debug, Serialize)]
pub struct MpcReport {
    /// Solves.
    pub solves: usize,
    /// Failed solves (fallback used).
    pub failures: usize,
    /// Median solve time (assembly + solve), s.
    pub median_s: f64,
    /// 99th percentile, s.
    pub p99_s: f64,
}

/// Mode of a trace sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TraceMode {
    /// The gait is walking.
    Walking,
    /// Standing, arm at the carry pose.
    Standing,
    /// Standing while the arm reaches, holds or returns.
    Reaching,
}

impl TraceMode {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            TraceMode::Walking => "walking",
            TraceMode::Standing => "standing",
            TraceMode::Reaching => "reaching",
        }
    }
}

/// One trace sample.
#[derive(Clone, Debug, Serialize)]
pub struct TraceSample {
    /// Time, s.
    pub t_s: f64,
    /// Base x, m.
    pub x_m: f64,
    /// Base y, m.
    pub y_m: f64,
    /// Base heading, rad.
    pub yaw_rad: f64,
    /// Mode.
    pub mode: TraceMode,
    /// Stance (1-based; `n + 1` = end pose).
    pub stance: usize,
    /// Contact of the left and right foot.
    pub contact: [bool; 2],
}

/// Outcome of an inspection trial.
#[derive(Clone, Debug, Serialize)]
pub struct InspectionReport {
    /// Vehicle name.
    pub vehicle: String,
    /// Seed.
    pub seed: u64,
    /// The plan used.
    pub plan: PlanSummary,
    /// Whether every stance was visited, every target scanned and the end pose reached, without
    /// a fall, within the time limit.
    pub completed: bool,
    /// Simulated task time: start to standing at the end pose (or to the stop), s.
    pub task_time_s: f64,
    /// The route's predicted task time, s.
    pub predicted_task_time_s: f64,
    /// Largest distance of the base from the route while walking, m.
    pub route_deviation_max_m: f64,
    /// Per stance, in visiting order.
    pub stances: Vec<StanceReport>,
    /// Per target, in scan order.
    pub targets: Vec<TargetReport>,
    /// Targets scanned.
    pub targets_scanned: usize,
    /// The walk to the end pose (absent when the trial stopped before).
    pub end: Option<EndReport>,
    /// Whether the robot fell.
    pub fell: bool,
    /// The fall, if any.
    pub fall: Option<FallReport>,
    /// Whether the time limit stopped the trial.
    pub timed_out: bool,
    /// Robot-vehicle contacts.
    pub body_contacts: ContactReport,
    /// MPC statistics.
    pub mpc: MpcReport,
    /// How often and how long the commands asked for more torque than the drives give.
    pub saturation: crate::trial::SaturationReport,
    /// How far the controller's estimate was from the truth (with sensors only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub estimate_error: Option<crate::sensing::EstimateErrorReport>,
    /// Steps taken.
    pub steps: usize,
    /// Simulated time, s.
    pub sim_time_s: f64,
    /// Simulated time over wall time of the loop (planning excluded).
    pub real_time_factor: f64,
    /// Wall time of the whole trial (planning included), s.
    pub wall_s: f64,
    /// Trace (every `trace_every` ticks); written as CSV, not in the JSON.
    #[serde(skip)]
    pub trace: Vec<TraceSample>,
}

impl InspectionReport {
    /// Mean over scanned targets of the mean hold position error, m (0 when none).
    pub fn mean_position_error_m(&self) -> f64 {
        let s: Vec<f64> = self
            .targets
            .iter()
            .filter(|t| t.scanned)
            .map(|t| t.position_error_mean_m)
            .collect();
        if s.is_empty() {
            0.0
        } else {
            s.iter().sum::<f64>() / s.len() as f64
        }
    }

    /// Measured time walking: to every stance and to the end pose, s.
    pub fn walking_s(&self) -> f64 {
        self.stances.iter().map(|s| s.walking_s).sum::<f64>()
            + self.end.as_ref().map_or(0.0, |e| e.walking_s)
    }

    /// Predicted time walking: every leg of the route walked, s.
    pub fn predicted_walking_s(&self) -> f64 {
        self.stances
            .iter()
            .map(|s| s.predicted_walking_s)
            .sum::<f64>()
            + self.end.as_ref().map_or(0.0, |e| e.predicted_walking_s)
    }

    /// Measured time at the stances (settling and scanning), s.
    pub fn at_stances_s(&self) -> f64 {
        self.stances.iter().map(|s| s.standing_s).sum()
    }

    /// Predicted time at the stances visited, s.
    pub fn predicted_at_stances_s(&self) -> f64 {
        self.stances.iter().map(|s| s.predicted_standing_s).sum()
    }

    /// Largest hold position error over scanned targets, m (0 when none).
    pub fn max_position_error_m(&self) -> f64 {
        self.targets
            .iter()
            .filter(|t| t.scanned)
            .map(|t| t.position_error_max_m)
            .fold(0.0, f64::max)
    }

    /// The trace as CSV: `t_s,x_m,y_m,yaw_rad,mode,stance,left_contact,right_contact`.
    pub fn trace_csv(&self) -> String {
        let mut s = String::from("t_s,x_m,y_m,yaw_rad,mode,stance,left_contact,right_contact\n");
        for r in &self.trace {
            let _ = writeln!(
                s,
                "{:.3},{:.5},{:.5},{:.5},{},{},{},{}",
                r.t_s,
                r.x_m,
                r.y_m,
                r.yaw_rad,
                r.mode.name(),
                r.stance,
                u8::from(r.contact[0]),
                u8::from(r.contact[1])
            );
        }
        s
    }

    /// Plan view as SVG: the car footprint, the targets, the tolerance circles, the planned walk
    /// (dashed), the stance sequence, the walked base path (solid), start and end.
    pub fn svg(&self) -> String {
        let p = &self.plan;
        let mut pts: Vec<[f64; 2]> = p.footprint_m.clone();
        pts.extend(p.path_m.iter().copied());
        pts.extend(self.trace.iter().map(|t| [t.x_m, t.y_m]));
        pts.extend(p.targets.iter().map(|t| t.1));
        pts.push([p.start[0], p.start[1]]);
        pts.push([p.end[0], p.end[1]]);
        let c = PlanCanvas::fit(pts, 0.5, 100.0);
        let mut s = String::new();
        c.begin(&mut s);
        // Dashed blue: the route; solid black: the walked base path.
        if p.footprint_m.len() >= 3 {
            let _ = writeln!(
                s,
                r##"<polygon points="{}" fill="#dddddd" stroke="#555555"/>"##,
                c.points(&p.footprint_m)
            );
        }
        for (k, st) in p.stances.iter().enumerate() {
            let (centre_m, radius_m) = (st.centre_m, st.tolerance_radius_m);
            c.stance(&mut s, centre_m, radius_m, st.yaw_rad, &(k + 1).to_string());
        }
        for (id, t) in &p.targets {
            c.target(&mut s, *t, id);
        }
        if p.path_m.len() >= 2 {
            let _ = writeln!(
                s,
                r##"<polyline points="{}" fill="none" stroke="#4a90d9" stroke-width="1.5" stroke-dasharray="6,4"/>"##,
                c.points(&p.path_m)
            );
        }
        let mut seq = vec![[p.start[0], p.start[1]]];
        seq.extend(p.stances.iter().map(|s| s.centre_m));
        seq.push([p.end[0], p.end[1]]);
        let _ = writeln!(
            s,
            r##"<polyline points="{}" fill="none" stroke="#9b9b9b" stroke-width="0.8" stroke-dasharray="2,3"/>"##,
            c.points(&seq)
        );
        if self.trace.len() >= 2 {
            let walked: Vec<[f64; 2]> = self.trace.iter().map(|t| [t.x_m, t.y_m]).collect();
            let _ = writeln!(
                s,
                r##"<polyline points="{}" fill="none" stroke="#222222" stroke-width="1.5"/>"##,
                c.points(&walked)
            );
        }
        for (label, q, colour) in [("start", p.start, "#417505"), ("end", p.end, "#bd10e0")] {
            c.marker(&mut s, [q[0], q[1]], label, colour);
        }
        if let Some(f) = &self.fall {
            let _ = writeln!(
                s,
                r##"<text x="{:.1}" y="{:.1}" fill="#d0021b" font-weight="bold">X fall t={:.1} s</text>"##,
                c.x(f.base[0]),
                c.y(f.base[1]),
                f.t_s
            );
        }
        let _ = writeln!(
            s,
            r##"<text x="6" y="14">{} plan, {} stances; task time {:.1} s (predicted {:.1} s); route deviation max {:.2} m; {}/{} targets scanned{}</text>"##,
            p.method.name(),
            p.stances.len(),
            self.task_time_s,
            self.predicted_task_time_s,
            self.route_deviation_max_m,
            self.targets_scanned,
            self.targets.len(),
            if self.fell { "; FELL" } else { "" }
        );
        s.push_str("</svg>\n");
        s
    }
}
