//! The recording's scalar plots, kept in memory during the trial and sent as columns at its end
//! (one chunk per plot instead of one message per sample).

use super::{TIMELINE, path_part, rerun};
use crate::observer::Frame;
use rerun::{RecordingStream, RecordingStreamResult, Scalars, TimeColumn};
use std::collections::BTreeMap;

/// One plot: times, s, and values.
#[derive(Default)]
struct Plot {
    t_s: Vec<f64>,
    values: Vec<f64>,
}

impl Plot {
    fn push(&mut self, t_s: f64, value: f64) {
        self.t_s.push(t_s);
        self.values.push(value);
    }

    fn send(&self, rec: &RecordingStream, path: &str) -> RecordingStreamResult<()> {
        if self.t_s.is_empty() {
            return Ok(());
        }
        let times = TimeColumn::new_duration_secs(TIMELINE, self.t_s.iter().copied());
        let columns = Scalars::new(self.values.iter().copied()).columns_of_unit_batches()?;
        rec.send_columns(path, [times], columns)
    }
}

/// Every plot of a recording.
#[derive(Default)]
pub(super) struct Series {
    /// Base velocity, heading frame, and the controller's command: vx, vy, yaw rate and the
    /// three commands.
    velocity: [Plot; 6],
    /// |applied torque| of each joint, N m, at the frame times in `torque_t_s`.
    torque_nm: Vec<Vec<f64>>,
    torque_t_s: Vec<f64>,
    /// Scanner position (mm) and orientation (deg) errors by target.
    scan: BTreeMap<String, [Plot; 2]>,
}

const VELOCITY_NAMES: [&str; 6] = [
    "vx",
    "vy",
    "yaw_rate",
    "vx_command",
    "vy_command",
    "yaw_rate_command",
];

impl Series {
    pub fn frame(&mut self, frame: &Frame<'_>) {
        let st = frame.state;
        let pose = st.world_from_base();
        let yaw = pose.rotation.euler_angles().2;
        let v_world = pose.rotation * robot::math::Vector3::new(st.v[0], st.v[1], st.v[2]);
        let w_world = pose.rotation * robot::math::Vector3::new(st.v[3], st.v[4], st.v[5]);
        let (s, c) = yaw.sin_cos();
        let c_ = frame.command;
        let values = [
            c * v_world.x + s * v_world.y,
            -s * v_world.x + c * v_world.y,
            w_world.z,
            c_.vx_mps,
            c_.vy_mps,
            c_.yaw_rate_radps,
        ];
        for (plot, v) in self.velocity.iter_mut().zip(values) {
            plot.push(frame.t_s, v);
        }
        if self.torque_nm.len() < st.tau_applied_nm.len() {
            self.torque_nm.resize(st.tau_applied_nm.len(), Vec::new());
        }
        for (series, tau) in self.torque_nm.iter_mut().zip(st.tau_applied_nm.iter()) {
            series.push(tau.abs());
        }
        self.torque_t_s.push(frame.t_s);
    }

    pub fn scan_error(&mut self, t_s: f64, target_id: &str, position_m: f64, orientation_rad: f64) {
        let plots = self.scan.entry(target_id.to_string()).or_default();
        plots[0].push(t_s, position_m * 1e3);
        plots[1].push(t_s, orientation_rad.to_degrees());
    }

    /// Sends every plot; of the torque ratios, those of the `n_loaded` joints (of `joints`: name
    /// and torque limit, N m) with the highest peak.
    pub fn send(
        &self,
        rec: &RecordingStream,
        joints: &[(String, f64)],
        n_loaded: usize,
    ) -> RecordingStreamResult<()> {
        for (plot, name) in self.velocity.iter().zip(VELOCITY_NAMES) {
            plot.send(rec, &format!("plots/base_velocity/{name}"))?;
        }
        for (id, [position, orientation]) in &self.scan {
            let id = path_part(id);
            position.send(rec, &format!("plots/scanner_error_mm/{id}"))?;
            orientation.send(rec, &format!("plots/scanner_orientation_error_deg/{id}"))?;
        }
        for (name, ratios) in self.most_loaded(joints, n_loaded) {
            let plot = Plot {
                t_s: self.torque_t_s.clone(),
                values: ratios,
            };
            plot.send(rec, &format!("plots/torque_ratio/{}", path_part(&name)))?;
        }
        Ok(())
    }

    /// Name and torque ratios of the `n` joints with the highest peak ratio, most loaded first
    /// (joints without a torque limit are left out).
    fn most_loaded(&self, joints: &[(String, f64)], n: usize) -> Vec<(String, Vec<f64>)> {
        let mut ratios: Vec<(f64, String, Vec<f64>)> = joints
            .iter()
            .zip(&self.torque_nm)
            .filter(|((_, limit), _)| *limit > 0.0)
            .map(|((name, limit), tau)| {
                let r: Vec<f64> = tau.iter().map(|t| t / limit).collect();
                (r.iter().copied().fold(0.0, f64::max), name.clone(), r)
            })
            .collect();
        ratios.sort_by(|a, b| b.0.total_cmp(&a.0).then_with(|| a.1.cmp(&b.1)));
        ratios
            .into_iter()
            .take(n)
            .map(|(_, name, r)| (name, r))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn most_loaded_joints_are_those_with_the_highest_peak_ratio() {
        let s = Series {
            torque_nm: vec![
                vec![1.0, 9.0],
                vec![5.0, 5.0],
                vec![2.0, 3.0],
                vec![7.0, 0.0],
            ],
            torque_t_s: vec![0.02, 0.04],
            ..Series::default()
        };
        let joints = [
            ("a".to_string(), 10.0), // peak 0.9
            ("b".to_string(), 5.0),  // peak 1.0
            ("c".to_string(), 0.0),  // no limit: left out
            ("d".to_string(), 100.0),
        ];
        let top = s.most_loaded(&joints, 2);
        assert_eq!(top.len(), 2);
        assert_eq!(top[0].0, "b");
        assert_eq!(top[0].1, vec![1.0, 1.0]);
        assert_eq!(top[1].0, "a");
        assert_eq!(top[1].1, vec![0.1, 0.9]);
    }
}
