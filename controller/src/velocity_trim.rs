//! A held velocity command as the walk is given it: slewed from the current command at the
//! gait's accelerations, then trimmed by the integral of its error, so the walk's mean velocity
//! reaches the command.
//!
//! A step from standing to the whole command (vx 0.4, vy 0.2, yaw 0.4) put the first footholds
//! where a robot already at speed steps, the body overshot to 0.6 m/s and fell within 4 s; the
//! slew is the goal mode's own acceleration limit (`velocity_planner`).
//!
//! The foothold law and the MPC reference track a command only up to the gait's own bias: with a
//! yaw rate the sideways and backward speeds fell 15-30 % short (vy 0.14 of 0.2 m/s at 0.4
//! rad/s), whatever the actuators or the state source. The trim adds the integral of the
//! velocity error to the planar command, in the heading frame:
//!
//! ```text
//! v_bar(t) = mean of v_heading over the last gait cycle (cancels the sway at the step rate)
//! trim    += k_i (v_cmd - v_bar) dt_mpc,      |trim_i| <= trim_max
//! v_sent   = v_cmd + trim
//! ```
//!
//! The mean over one whole cycle (two steps) is used instead of a low-pass filter because the
//! lateral sway is at the cycle's frequency and would otherwise ride into the integral. The trim
//! starts from zero whenever the command changes or the gait stops, and integrates only once the
//! slewed command has held still for a whole window: during the slew the window's mean lags the
//! ramp by half a cycle (0.125 m/s at 0.25 m/s^2), and integrating that lag wound the trim up to
//! its bound, so the walk overshot vx 0.4 to 0.55-0.6 m/s and fell at the end of the ramp.

use crate::types::VelocityCommand;
use std::collections::VecDeque;

/// Trim settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct VelocityTrimSettings {
    /// Integral gain `k_i`, 1/s. Default 0.4: the error's time constant is a few gait cycles.
    pub gain_per_s: f64,
    /// Largest trim per planar axis, m/s. Default 0.1.
    pub max_mps: f64,
    /// A command that moves more than this on any axis (m/s, rad/s) restarts the trim. Default
    /// 0.02.
    pub restart_change: f64,
    /// Largest change of the sent command per second: `[m/s^2, m/s^2, rad/s^2]`. Default
    /// `[0.25, 0.25, 0.8]` (the goal mode's).
    pub max_accel: [f64; 3],
}

impl Default for VelocityTrimSettings {
    fn default() -> Self {
        Self {
            gain_per_s: 0.4,
            max_mps: 0.1,
            restart_change: 0.02,
            max_accel: crate::velocity_planner::MAX_COMMAND_ACCEL,
        }
    }
}

/// The trim's state.
#[derive(Clone, Debug, Default)]
pub(crate) struct VelocityTrim {
    pub settings: VelocityTrimSettings,
    window: VecDeque<[f64; 2]>,
    sum: [f64; 2],
    trim_mps: [f64; 2],
    last_command: Option<VelocityCommand>,
    slewed: [f64; 3],
    /// MPC periods since the slewed command last moved.
    settled_periods: usize,
}

impl VelocityTrim {
    /// A trim with `settings`.
    pub(crate) fn new(settings: VelocityTrimSettings) -> Self {
        Self {
            settings,
            ..Self::default()
        }
    }

    /// Forgets the window and the trim (the slew goes on from where it is).
    fn restart(&mut self) {
        self.window.clear();
        self.sum = [0.0; 2];
        self.trim_mps = [0.0; 2];
        self.last_command = None;
        self.settled_periods = 0;
    }

    /// Forgets the trim; the next command is slewed from `current`, the command the walk
    /// follows now.
    pub(crate) fn start_from(&mut self, current: VelocityCommand) {
        self.restart();
        self.slewed = [current.vx_mps, current.vy_mps, current.yaw_rate_radps];
    }

    /// The command to send for the held `command`, given the measured planar velocity in the
    /// heading frame `v_heading_mps`, one MPC period `dt_s` after the last call and a gait cycle
    /// of `cycle_s`. The trim integrates the error of the slewed command only once the window
    /// holds a whole cycle of walking (`walking` false: the gait stands, the window restarts).
    pub(crate) fn apply(
        &mut self,
        command: VelocityCommand,
        v_heading_mps: [f64; 2],
        dt_s: f64,
        cycle_s: f64,
        walking: bool,
    ) -> VelocityCommand {
        let moved = !walking
            || self.last_command.is_none_or(|c| {
                (c.vx_mps - command.vx_mps).abs() > self.settings.restart_change
                    || (c.vy_mps - command.vy_mps).abs() > self.settings.restart_change
                    || (c.yaw_rate_radps - command.yaw_rate_radps).abs()
                        > self.settings.restart_change
            });
        if moved {
            self.restart();
            self.last_command = Some(command);
        }
        let target = [command.vx_mps, command.vy_mps, command.yaw_rate_radps];
        for ((sent, goal), accel) in self
            .slewed
            .iter_mut()
            .zip(target)
            .zip(self.settings.max_accel)
        {
            let step = accel * dt_s;
            let before = *sent;
            *sent += (goal - *sent).clamp(-step, step);
            if *sent != before {
                self.settled_periods = 0;
            }
        }
        self.settled_periods += 1;
        let len = ((cycle_s / dt_s).round() as usize).max(1);
        self.window.push_back(v_heading_mps);
        for (sum, v) in self.sum.iter_mut().zip(v_heading_mps) {
            *sum += v;
        }
        while self.window.len() > len {
            if let Some(old) = self.window.pop_front() {
                for (sum, v) in self.sum.iter_mut().zip(old) {
                    *sum -= v;
                }
            }
        }
        if self.window.len() == len && self.settled_periods >= len {
            let (gain, max) = (self.settings.gain_per_s, self.settings.max_mps);
            for ((trim, sum), sent) in self.trim_mps.iter_mut().zip(self.sum).zip(self.slewed) {
                let mean = sum / len as f64;
                *trim = (*trim + gain * (sent - mean) * dt_s).clamp(-max, max);
            }
        }
        VelocityCommand {
            vx_mps: self.slewed[0] + self.trim_mps[0],
            vy_mps: self.slewed[1] + self.trim_mps[1],
            yaw_rate_radps: self.slewed[2],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cmd(vx: f64, vy: f64) -> VelocityCommand {
        VelocityCommand {
            vx_mps: vx,
            vy_mps: vy,
            yaw_rate_radps: 0.4,
        }
    }

    /// A plant that walks at 70 % of what it is sent, with a sway at the cycle's frequency.
    #[test]
    fn the_trim_removes_a_steady_shortfall_and_ignores_the_sway() {
        let mut trim = VelocityTrim::new(VelocityTrimSettings::default());
        let (dt, cycle) = (0.02, 1.0);
        let mut sent = cmd(0.0, 0.2);
        let mut mean = [0.0; 2];
        for k in 0..2000 {
            let t = k as f64 * dt;
            let sway = 0.1 * (2.0 * std::f64::consts::PI * t / cycle).sin();
            let v = [0.7 * sent.vx_mps, 0.7 * sent.vy_mps + sway];
            if k >= 1500 {
                mean[0] += v[0] / 500.0;
                mean[1] += v[1] / 500.0;
            }
            sent = trim.apply(cmd(0.0, 0.2), v, dt, cycle, true);
        }
        assert!((mean[1] - 0.2).abs() < 0.005, "{mean:?}");
        assert!(mean[0].abs() < 1e-9);
        assert!(sent.vy_mps > 0.27 && sent.vy_mps <= 0.3 + 1e-12);
        // A new command restarts the trim and is slewed to.
        let s = trim.apply(cmd(0.2, 0.0), [0.14, 0.0], dt, cycle, true);
        assert!(
            (s.vx_mps - 0.25 * dt).abs() < 1e-12 && (s.vy_mps - (0.2 - 0.25 * dt)).abs() < 1e-12
        );
        trim.start_from(VelocityCommand::default());
        let s = trim.apply(cmd(0.2, 0.0), [0.0, 0.0], dt, cycle, false);
        assert!(
            (s.vx_mps - 0.25 * dt).abs() < 1e-12
                && s.vy_mps == 0.0
                && (s.yaw_rate_radps - 0.8 * dt).abs() < 1e-12
        );
    }

    /// A plant that walks exactly what it is sent, 0.2 s late: the slew's lag is not a
    /// shortfall, so the walk is never sent more than the command.
    #[test]
    fn the_slew_does_not_wind_the_trim_up() {
        let mut trim = VelocityTrim::new(VelocityTrimSettings::default());
        let (dt, cycle, delay) = (0.02, 1.0, 10);
        let mut sent = vec![VelocityCommand::default(); delay];
        let mut most = 0.0f64;
        for _ in 0..1000 {
            let late = sent[sent.len() - delay];
            let s = trim.apply(cmd(0.4, 0.0), [late.vx_mps, late.vy_mps], dt, cycle, true);
            most = most.max(s.vx_mps);
            sent.push(s);
        }
        assert!(most <= 0.4 + 0.005, "sent up to {most}");
        assert!((sent[sent.len() - 1].vx_mps - 0.4).abs() < 1e-3);
    }

    #[test]
    fn the_trim_is_bounded() {
        let mut trim = VelocityTrim::new(VelocityTrimSettings::default());
        let mut s = cmd(0.4, 0.0);
        for _ in 0..5000 {
            s = trim.apply(cmd(0.4, 0.0), [0.0, 0.0], 0.02, 1.0, true);
        }
        assert!((s.vx_mps - 0.5).abs() < 1e-12);
    }
}
