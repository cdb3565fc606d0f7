//! The 3D recording of a trial for the Rerun viewer (feature `rerun`): a [`Recorder`] is a
//! [`TrialObserver`] that writes an `.rrd` file, viewed with `rerun FILE.rrd`.
//!
//! Everything is on the duration timeline [`TIMELINE`] (simulated time). Entities:
//! - static: `world` (z up); `world/vehicle/<k>` (the vehicle's primitives and meshes);
//!   `world/targets/normals` (an arrow along each target's normal) and `world/targets/<id>` (the
//!   scanner frame at the target's scan pose); `world/plan/route` (the planned route),
//!   `world/plan/stances` (centres and headings), `world/plan/tolerance_circles`,
//!   `world/plan/goal`; `world/robot/<body>/<k>` (each body's collision shapes in its frame);
//! - per frame (50 Hz): `world/robot/<body>` (the body's world pose), `world/robot/scanner`
//!   (the scanner frame), `world/contacts/feet` and `world/contacts/foot_forces` (each loaded
//!   foot's centre of pressure and ground force, 1 mm per N), `world/contacts/vehicle`
//!   (robot-vehicle contact points, red, labelled with the link; cleared when there are none),
//!   `world/walked_path` (the base's path so far, every second);
//! - per MPC solve: `world/mpc/com_prediction` (the predicted CoM over the horizon);
//! - plots: `plots/base_velocity/{vx,vy,yaw_rate}` and `.../{vx,vy,yaw_rate}_command` (heading
//!   frame, m/s and rad/s), `plots/scanner_error_mm/<target>` and
//!   `plots/scanner_orientation_error_deg/<target>` during holds, and
//!   `plots/torque_ratio/<joint>` (|applied torque| / limit) of the [`LOADED_JOINTS`] joints
//!   with the highest peak ratio, sent as columns when the recording is finished.

mod scene;
mod series;

/// The logging SDK under the names the `rerun` crate gives it.
mod rerun {
    pub use re_sdk::log::TimeColumn;
    pub use re_sdk::*;
    pub use re_sdk_types::archetypes::*;
    pub use re_sdk_types::components::{Color, FillMode};
    pub use re_sdk_types::datatypes::{Quaternion, Rgba32};
}

use crate::observer::{Frame, Scene, TrialObserver};
use controller::mpc::MpcSolution;
use controller::mpc::problem::layout;
use robot::{Data, Model};
use series::Series;
use std::path::{Path, PathBuf};

/// Name of the simulated-time timeline.
pub const TIMELINE: &str = "sim_time";

/// How many of the most loaded joints the torque plots show.
pub const LOADED_JOINTS: usize = 6;

/// Frames between two updates of the walked path (1 s at 50 Hz) ...
const PATH_UPDATE_EVERY: usize = 50;
/// ... which keeps every this many frames' base position (10 Hz).
const PATH_SAMPLE_EVERY: usize = 5;

/// A recording that could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RecordingError {
    /// The file could not be created, or logging to it failed.
    #[error("recording {path}: {message}")]
    Rerun {
        /// The recording's file.
        path: PathBuf,
        /// What the SDK reported.
        message: String,
    },
}

/// What a finished recording holds.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordingSummary {
    /// Frames logged.
    pub frames: usize,
    /// MPC solves logged.
    pub mpc_solves: usize,
    /// Simulated time of the last frame, s.
    pub last_frame_t_s: f64,
}

/// The robot's part of the recording, known once the scene is shown.
struct RobotTrack {
    model: Model,
    data: Data,
    /// Entity path of each body.
    body_paths: Vec<String>,
}

/// Writes a trial to an `.rrd` file; see the module documentation for what it logs.
pub struct Recorder {
    rec: rerun::RecordingStream,
    path: PathBuf,
    robot: Option<RobotTrack>,
    series: Series,
    walked: Vec<[f32; 3]>,
    vehicle_contacts_shown: bool,
    summary: RecordingSummary,
    /// The first logging error (the trial goes on; [`Recorder::finish`] reports it).
    error: Option<String>,
}

/// `name` as one entity-path part (letters, digits, `_` and `-`; anything else becomes `_`).
pub fn path_part(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

impl Recorder {
    /// Creates the file at `path` (recording id `name`); nothing is logged until the scene.
    pub fn create(path: &Path, name: &str) -> Result<Self, RecordingError> {
        let rec = rerun::RecordingStreamBuilder::new("inspect")
            .recording_name(name)
            .save(path)
            .map_err(|e| RecordingError::Rerun {
                path: path.to_path_buf(),
                message: e.to_string(),
            })?;
        Ok(Self {
            rec,
            path: path.to_path_buf(),
            robot: None,
            series: Series::default(),
            walked: Vec::new(),
            vehicle_contacts_shown: false,
            summary: RecordingSummary {
                frames: 0,
                mpc_solves: 0,
                last_frame_t_s: 0.0,
            },
            error: None,
        })
    }

    /// Sends the plots and the final walked path, and writes everything to the file.
    pub fn finish(mut self) -> Result<RecordingSummary, RecordingError> {
        let joints: Vec<(String, f64)> = self.robot.as_ref().map_or_else(Vec::new, |r| {
            r.model
                .joints
                .iter()
                .map(|j| (j.name.clone(), j.effort_nm))
                .collect()
        });
        let sent = self.series.send(&self.rec, &joints, LOADED_JOINTS);
        self.keep(sent);
        // Time is per thread: this may run on another thread than the trial.
        self.set_time(self.summary.last_frame_t_s);
        self.log_walked_path();
        if let Err(e) = self.rec.flush_blocking() {
            self.error.get_or_insert(e.to_string());
        }
        match self.error {
            Some(message) => Err(RecordingError::Rerun {
                path: self.path,
                message,
            }),
            None => Ok(self.summary),
        }
    }

    fn keep(&mut self, r: rerun::RecordingStreamResult<()>) {
        if let Err(e) = r {
            self.error.get_or_insert(e.to_string());
        }
    }

    fn set_time(&self, t_s: f64) {
        self.rec.set_duration_secs(TIMELINE, t_s);
    }

    fn log_walked_path(&mut self) {
        if self.walked.len() < 2 {
            return;
        }
        let strip = rerun::LineStrips3D::new([self.walked.clone()])
            .with_radii([0.01_f32])
            .with_colors([rerun::Color::from_rgb(40, 120, 220)]);
        let r = self.rec.log("world/walked_path", &strip);
        self.keep(r);
    }

    /// Each body's world pose (forward kinematics of the simulator's configuration) and the
    /// scanner frame.
    fn log_robot(&mut self, frame: &Frame<'_>) {
        let Some(robot) = self.robot.as_mut() else {
            return;
        };
        let mut result = Ok(());
        if robot::kinematics::forward_kinematics(
            &robot.model,
            &mut robot.data,
            frame.state.q.as_slice(),
        )
        .is_ok()
        {
            for (pose, path) in robot.data.world_from_body.iter().zip(&robot.body_paths) {
                result = result.and(self.rec.log(path.as_str(), &scene::transform(pose)));
            }
        }
        let scanner = scene::transform(&frame.state.world_from_end_effector);
        result = result.and(self.rec.log("world/robot/scanner", &scanner));
        self.keep(result);
    }

    /// Foot contact points and forces, and robot-vehicle contacts.
    fn log_contacts(&mut self, frame: &Frame<'_>) {
        let (mut points, mut forces) = (Vec::new(), Vec::new());
        for foot in &frame.state.feet {
            if !foot.in_contact {
                continue;
            }
            let p = foot
                .cop_in_world
                .unwrap_or(foot.world_from_sole.translation.vector);
            points.push(scene::f32x3(&p));
            forces.push(scene::f32x3(&(foot.force_in_world() * 1e-3)));
        }
        let mut result = self.rec.log(
            "world/contacts/feet",
            &rerun::Points3D::new(points.clone()).with_radii([0.015_f32]),
        );
        result = result.and(
            self.rec.log(
                "world/contacts/foot_forces",
                &rerun::Arrows3D::from_vectors(forces)
                    .with_origins(points)
                    .with_colors([rerun::Color::from_rgb(60, 180, 75)]),
            ),
        );
        let vc = &frame.state.vehicle_contacts;
        if !vc.is_empty() || self.vehicle_contacts_shown {
            self.vehicle_contacts_shown = !vc.is_empty();
            let points = rerun::Points3D::new(vc.iter().map(|c| scene::f32x3(&c.point_in_world)))
                .with_radii([0.02_f32])
                .with_colors([rerun::Color::from_rgb(230, 25, 25)])
                .with_labels(vc.iter().map(|c| {
                    let what = if c.payload { "scanner" } else { &c.body_name };
                    format!("{what}: {:.0} N", c.normal_force_n)
                }));
            result = result.and(self.rec.log("world/contacts/vehicle", &points));
        }
        self.keep(result);
    }
}

impl TrialObserver for Recorder {
    fn scene(&mut self, scene: &Scene<'_>) {
        let r = scene::log_scene(&self.rec, scene);
        self.keep(r);
        self.robot = Some(RobotTrack {
            model: scene.model.clone(),
            data: Data::new(scene.model),
            body_paths: scene
                .model
                .bodies
                .iter()
                .map(|b| format!("world/robot/{}", path_part(&b.name)))
                .collect(),
        });
    }

    fn frame(&mut self, frame: &Frame<'_>) {
        self.set_time(frame.t_s);
        self.log_robot(frame);
        self.log_contacts(frame);
        let base = frame.state.world_from_base();
        if self.summary.frames.is_multiple_of(PATH_SAMPLE_EVERY) {
            self.walked.push(scene::f32x3(&base.translation.vector));
        }
        if self.summary.frames.is_multiple_of(PATH_UPDATE_EVERY) {
            self.log_walked_path();
        }
        self.series.frame(frame);
        self.summary.frames += 1;
        self.summary.last_frame_t_s = frame.t_s;
    }

    fn mpc_solve(&mut self, t_s: f64, _dt_s: f64, solution: &MpcSolution) {
        self.set_time(t_s);
        let com: Vec<[f32; 3]> = solution
            .states
            .iter()
            .map(|x| {
                let p = layout::POS;
                [x[p] as f32, x[p + 1] as f32, x[p + 2] as f32]
            })
            .collect();
        let strip = rerun::LineStrips3D::new([com])
            .with_radii([0.006_f32])
            .with_colors([rerun::Color::from_rgb(255, 150, 0)]);
        let r = self.rec.log("world/mpc/com_prediction", &strip);
        self.keep(r);
        self.summary.mpc_solves += 1;
    }

    fn scan_error(&mut self, t_s: f64, target_id: &str, position_m: f64, orientation_rad: f64) {
        self.series
            .scan_error(t_s, target_id, position_m, orientation_rad);
    }
}
