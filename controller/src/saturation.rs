//! The drives' limits applied to a tick's joint commands, and how often and how long the commands
//! asked for more than the drives give.
//!
//! A command's torque is `tau = tau_ff + kp (q_ref - q) + kd (qd_ref - qd)` at the estimated
//! state. Its load ratio is `|tau| / tau_peak` per joint, and for an ankle linkage
//! `(|tau_pitch| + |tau_roll|) / (2 m_peak)` on both its joints ([`robot::actuators`]). A tick
//! saturates when some joint's ratio is above 1; the ratios are taken before any clamp, so they say
//! how far past the hardware the controller asked to go.

use crate::types::StateEstimate;
use robot::actuators::Actuators;
use robot::{JointCommand, Model};

/// Saturation counters of a run (ratios before the clamp, at the estimated state).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SaturationStats {
    /// Ticks recorded.
    pub ticks: usize,
    /// Ticks on which some joint's commanded torque was above what its drive gives.
    pub saturated_ticks: usize,
    /// Longest run of consecutive saturated ticks.
    pub longest_run_ticks: usize,
    /// Largest load ratio seen (commanded torque over the drive's limit, before the clamp).
    pub worst_ratio: f64,
    /// Model joint index of [`SaturationStats::worst_ratio`] (`None` until a tick is recorded).
    pub worst_joint: Option<usize>,
    /// Estimate time of [`SaturationStats::worst_ratio`], s.
    pub worst_t_s: f64,
    /// Saturated ticks per model joint.
    pub saturated_ticks_by_joint: Vec<usize>,
    run_ticks: usize,
}

impl SaturationStats {
    /// Counts one tick whose per-joint load ratios are `ratios`, at estimate time `t_s`.
    pub fn record(&mut self, t_s: f64, ratios: &[f64]) {
        if self.saturated_ticks_by_joint.len() != ratios.len() {
            self.saturated_ticks_by_joint.resize(ratios.len(), 0);
        }
        self.ticks += 1;
        let mut saturated = false;
        for (k, &r) in ratios.iter().enumerate() {
            if r > 1.0 {
                saturated = true;
                self.saturated_ticks_by_joint[k] += 1;
            }
            if self.worst_joint.is_none() || r > self.worst_ratio {
                self.worst_ratio = r;
                self.worst_joint = Some(k);
                self.worst_t_s = t_s;
            }
        }
        if saturated {
            self.saturated_ticks += 1;
            self.run_ticks += 1;
            self.longest_run_ticks = self.longest_run_ticks.max(self.run_ticks);
        } else {
            self.run_ticks = 0;
        }
    }
}

/// Applies the drives' limits to a tick's commands and counts saturation.
#[derive(Clone, Debug)]
pub(crate) struct DriveLimiter {
    actuators: Actuators,
    tau_nm: Vec<f64>,
    ratios: Vec<f64>,
}

impl DriveLimiter {
    /// A limiter for `actuators` (one entry per model joint).
    pub fn new(actuators: Actuators) -> Self {
        let n = actuators.len();
        Self {
            actuators,
            tau_nm: vec![0.0; n],
            ratios: vec![0.0; n],
        }
    }

    /// The limits in force.
    pub fn actuators(&self) -> &Actuators {
        &self.actuators
    }

    /// Records the load ratios of `commands` at the estimate `est` into `stats`, then clamps
    /// their feed-forward torques into the drives' limits ([`Actuators::clamp_torques`]); the PD
    /// part is bounded by the drives themselves.
    pub fn apply(
        &mut self,
        model: &Model,
        est: &StateEstimate,
        commands: &mut [JointCommand],
        stats: &mut SaturationStats,
    ) {
        for (k, (j, c)) in model.joints.iter().zip(commands.iter()).enumerate() {
            self.tau_nm[k] = c.torque_nm(est.q[j.idx_q], est.v[j.idx_v]);
        }
        self.actuators.load_ratios(&self.tau_nm, &mut self.ratios);
        stats.record(est.t_s, &self.ratios);
        for (t, c) in self.tau_nm.iter_mut().zip(commands.iter()) {
            *t = c.tau_ff_nm;
        }
        self.actuators.clamp_torques(&mut self.tau_nm);
        for (t, c) in self.tau_nm.iter().zip(commands.iter_mut()) {
            c.tau_ff_nm = *t;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_and_worst_joint_are_counted() {
        let mut s = SaturationStats::default();
        s.record(0.0, &[0.5, 0.2]);
        s.record(0.001, &[1.2, 0.2]);
        s.record(0.002, &[1.1, 1.5]);
        s.record(0.003, &[0.9, 0.2]);
        s.record(0.004, &[0.9, 1.01]);
        assert_eq!(s.ticks, 5);
        assert_eq!(s.saturated_ticks, 3);
        assert_eq!(s.longest_run_ticks, 2);
        assert_eq!(s.worst_joint, Some(1));
        assert_eq!(s.worst_ratio, 1.5);
        assert_eq!(s.worst_t_s, 0.002);
        assert_eq!(s.saturated_ticks_by_joint, vec![2, 2]);
    }

    #[test]
    fn limiter_clamps_the_feed_forward_and_reports_the_ratio_before_the_clamp() {
        let model = robot::kuavo_4pro().expect("shipped model");
        let hw = Actuators::new(&model, robot::actuators::ActuatorProfile::Hardware)
            .expect("hardware limits");
        let mut lim = DriveLimiter::new(hw);
        let mut s = SaturationStats::default();
        let est = StateEstimate {
            t_s: 0.5,
            q: robot::neutral(&model),
            v: robot::math::DVector::zeros(model.nv),
        };
        let mut cmds = vec![JointCommand::default(); model.n_joints()];
        cmds[2].tau_ff_nm = 144.0; // leg_l3 hip pitch, hardware peak 72 N m
        cmds[4].tau_ff_nm = 30.0; // leg_l5 ankle pitch with
        cmds[5].tau_ff_nm = 30.0; // leg_l6 ankle roll: 60 of the linkage's 54
        lim.apply(&model, &est, &mut cmds, &mut s);
        assert_eq!(s.saturated_ticks, 1);
        assert_eq!(s.worst_joint, Some(2));
        assert!((s.worst_ratio - 2.0).abs() < 1e-12);
        assert_eq!(s.saturated_ticks_by_joint[4], 1);
        assert_eq!(cmds[2].tau_ff_nm, 72.0);
        assert!((cmds[4].tau_ff_nm - 27.0).abs() < 1e-12);
        assert!((cmds[5].tau_ff_nm - 27.0).abs() < 1e-12);
    }
}
