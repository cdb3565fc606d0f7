//! [`RouteFollower`]: tracking a timed path with omnidirectional velocity commands.
//!
//! At reference time `tau`, with the reference pose `(p_r, psi_r)` and velocity `(v_r, omega_r)`:
//! `v_world = v_r(tau + lead) + k_p (p_r - p)`, `omega = omega_r(tau + lead) + k_psi wrap(psi_r -
//! psi)` (the feed-forward taken `lead` ahead, since the gait follows the command late); `v_world` is
//! turned into the heading frame the robot will have when the gait walks the command, `psi' = psi +
//! wrap(psi_r(tau + lead) - psi_r(tau))` (`vx = cos psi' v_x + sin psi' v_y`, `vy = -sin psi' v_x +
//! cos psi' v_y`); the feed-forward is scaled down as far as needed for feed-forward plus correction to
//! fit each axis's limit (a correction that does not fit alone is clipped per axis), so the
//! correction keeps its direction on a diagonal leg with both axes near their limits, and an axis
//! at its limit (walking sideways at full speed) leaves the correction on the other intact; `omega`
//! is clipped to its limit. `tau` advances by `r dt` with `r = 1` while `|p_r - p| <= e_slow`,
//! `r = 0` from `e_stop` on, linear between.

use super::{NavigationSettings, TimedPose};
use crate::error::{Error, Result};
use crate::types::{VelocityCommand, wrap_angle_rad};
use robot::planar::Pose2;

/// Command limits of the gait: `[forward, backward, sideways]` in m/s and the yaw rate in rad/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct CommandLimits {
    /// Forward speed, m/s.
    pub forward_mps: f64,
    /// Backward speed, m/s.
    pub backward_mps: f64,
    /// Sideways speed, m/s.
    pub sideways_mps: f64,
    /// Yaw rate, rad/s.
    pub yaw_rate_radps: f64,
}

/// Follows one timed path.
#[derive(Clone, Debug, PartialEq)]
pub struct RouteFollower {
    path: Vec<TimedPose>,
    clock_s: f64,
    settings: NavigationSettings,
}

impl RouteFollower {
    /// A follower of `path` (at least one sample, times non-decreasing, every value finite).
    pub fn new(path: Vec<TimedPose>, settings: NavigationSettings) -> Result<Self> {
        if path.is_empty() {
            return Err(Error::Settings {
                field: "route",
                problem: "a leg needs at least one sample".into(),
            });
        }
        if !path.iter().all(TimedPose::is_finite) || path.windows(2).any(|w| w[1].t_s < w[0].t_s) {
            return Err(Error::Settings {
                field: "route",
                problem: "samples must be finite with non-decreasing times".into(),
            });
        }
        if let Some((field, problem)) = settings.validate().into_iter().next() {
            return Err(Error::Settings { field, problem });
        }
        Ok(Self {
            path,
            clock_s: 0.0,
            settings,
        })
    }

    /// The leg's goal: its last sample's pose.
    pub fn goal(&self) -> Pose2 {
        let last = self.path[self.path.len() - 1];
        Pose2 {
            x_m: last.x_m,
            y_m: last.y_m,
            yaw_rad: wrap_angle_rad(last.yaw_rad),
        }
    }

    /// The reference clock, s from the start of the leg.
    pub fn clock_s(&self) -> f64 {
        self.clock_s
    }

    /// The leg's duration, s.
    pub fn duration_s(&self) -> f64 {
        self.path[self.path.len() - 1].t_s
    }

    /// The samples.
    pub fn path(&self) -> &[TimedPose] {
        &self.path
    }

    /// The reference at the clock (linear interpolation between samples).
    pub fn reference(&self) -> TimedPose {
        self.sample_at(self.clock_s)
    }

    /// The sample at `t` s from the start (clamped to the ends).
    fn sample_at(&self, t: f64) -> TimedPose {
        robot::planar::sample_at(&self.path, t).expect("a follower's path is not empty")
    }

    /// Whether the reference clock has reached the end of the leg.
    pub(crate) fn at_end(&self) -> bool {
        self.clock_s >= self.duration_s()
    }

    /// The command for a robot at `base`, `dt_s` after the previous call (which the clock then
    /// advances by, slowed when the robot is behind).
    pub(crate) fn command(
        &mut self,
        base: &Pose2,
        dt_s: f64,
        limits: &CommandLimits,
    ) -> VelocityCommand {
        let s = &self.settings;
        let r = self.reference();
        let ff = self.sample_at(self.clock_s + s.feedforward_lead_s);
        let (ex, ey) = (r.x_m - base.x_m, r.y_m - base.y_m);
        let e_yaw = wrap_angle_rad(r.yaw_rad - base.yaw_rad);
        // The gait runs a command about `lead` late, by when the robot has turned as the
        // reference does over the lead: a command turned into today's heading frame would be
        // walked in a frame turned by that much (toward the inside of a turn, cutting the
        // corner), so it is turned into the heading the robot will have then.
        let frame_yaw_rad = base.yaw_rad + wrap_angle_rad(ff.yaw_rad - r.yaw_rad);
        let (sn, cs) = frame_yaw_rad.sin_cos();
        let to_heading = |wx: f64, wy: f64| [cs * wx + sn * wy, -sn * wx + cs * wy];
        let feedforward = to_heading(ff.vx_mps, ff.vy_mps);
        let correction = to_heading(s.position_gain_per_s * ex, s.position_gain_per_s * ey);
        let bounds = [
            (-limits.backward_mps, limits.forward_mps),
            (-limits.sideways_mps, limits.sideways_mps),
        ];
        let share = feedforward_share(feedforward, correction, bounds);
        let [vx, vy] = [0, 1]
            .map(|k| (share * feedforward[k] + correction[k]).clamp(bounds[k].0, bounds[k].1));
        let w = (ff.yaw_rate_radps + s.heading_gain_per_s * e_yaw)
            .clamp(-limits.yaw_rate_radps, limits.yaw_rate_radps);
        let err = ex.hypot(ey);
        let rate = ((s.clock_stop_m - err) / (s.clock_stop_m - s.clock_slow_m)).clamp(0.0, 1.0);
        self.clock_s = (self.clock_s + rate * dt_s.max(0.0)).min(self.duration_s());
        VelocityCommand {
            vx_mps: vx,
            vy_mps: vy,
            yaw_rate_radps: w,
        }
    }
}

/// The largest share in [0, 1] of the feed-forward `ff` that, added to the correction `fb`, keeps
/// each axis within its `(lo, hi)` bounds (0 when the correction alone does not fit). On a diagonal
/// leg both axes run near their limits, and clipping each axis on its own cut the correction
/// toward the outside of the sideways axis to its few cm/s of headroom, so the base stayed off the
/// path through a turn; walking slower along the path instead keeps the correction whole.
fn feedforward_share(ff: [f64; 2], fb: [f64; 2], bounds: [(f64, f64); 2]) -> f64 {
    let mut share: f64 = 1.0;
    for k in 0..2 {
        let (lo, hi) = bounds[k];
        if fb[k] < lo || fb[k] > hi {
            return 0.0;
        }
        if ff[k] > 0.0 {
            share = share.min((hi - fb[k]) / ff[k]);
        } else if ff[k] < 0.0 {
            share = share.min((lo - fb[k]) / ff[k]);
        }
    }
    share.max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> CommandLimits {
        CommandLimits {
            forward_mps: 0.4,
            backward_mps: 0.2,
            sideways_mps: 0.2,
            yaw_rate_radps: 0.4,
        }
    }

    /// A straight walk along world +x at 0.3 m/s for 10 s, heading `yaw`.
    fn line(yaw: f64) -> Vec<TimedPose> {
        (0..=100)
            .map(|k| {
                let t = k as f64 * 0.1;
                TimedPose {
                    t_s: t,
                    x_m: 0.3 * t,
                    y_m: 0.0,
                    yaw_rad: yaw,
                    vx_mps: 0.3,
                    vy_mps: 0.0,
                    yaw_rate_radps: 0.0,
                }
            })
            .collect()
    }

    #[test]
    fn on_the_path_the_command_is_the_paths_velocity_in_the_heading_frame() {
        let mut f = RouteFollower::new(line(std::f64::consts::FRAC_PI_2), Default::default())
            .expect("valid");
        let c = f.command(
            &Pose2 {
                x_m: 0.0,
                y_m: 0.0,
                yaw_rad: std::f64::consts::FRAC_PI_2,
            },
            0.02,
            &limits(),
        );
        // Facing +y, moving along +x: to the robot's right, scaled into the 0.2 m/s limit.
        assert!(c.vx_mps.abs() < 1e-12, "{c:?}");
        assert!((c.vy_mps + 0.2).abs() < 1e-12, "{c:?}");
        assert!((f.clock_s() - 0.02).abs() < 1e-15);
    }

    #[test]
    fn errors_are_corrected_and_the_clock_waits_for_a_robot_that_is_behind() {
        let settings = NavigationSettings::default();
        let mut f = RouteFollower::new(line(0.0), settings.clone()).expect("valid");
        // 10 cm to the right of the start: pulled left.
        let c = f.command(
            &Pose2 {
                x_m: 0.0,
                y_m: -0.1,
                yaw_rad: 0.0,
            },
            0.02,
            &limits(),
        );
        assert!(c.vy_mps > 0.09, "{c:?}");
        // Far behind: the clock stands still.
        let mut f = RouteFollower::new(line(0.0), settings.clone()).expect("valid");
        for _ in 0..100 {
            f.command(
                &Pose2 {
                    x_m: -1.0,
                    y_m: 0.0,
                    yaw_rad: 0.0,
                },
                0.02,
                &limits(),
            );
        }
        assert_eq!(f.clock_s(), 0.0);
        // Heading error: turned back at up to the yaw limit.
        let c = f.command(
            &Pose2 {
                x_m: 0.0,
                y_m: 0.0,
                yaw_rad: 1.0,
            },
            0.02,
            &limits(),
        );
        assert_eq!(c.yaw_rate_radps, -0.4);
    }

    #[test]
    fn on_a_diagonal_at_the_limits_the_correction_keeps_its_direction() {
        let bounds = [(-0.2, 0.4), (-0.2, 0.2)];
        // Feed-forward at the forward limit and 0.8 of the sideways one; a correction to the left.
        let (ff, fb) = ([0.4, 0.16], [-0.05, 0.12]);
        let share = feedforward_share(ff, fb, bounds);
        let cmd = [0, 1].map(|k| share * ff[k] + fb[k]);
        assert!((cmd[1] - 0.2).abs() < 1e-12, "{cmd:?}");
        assert!(cmd[0] <= 0.4 && share < 1.0, "{cmd:?}");
        // Inside the limits the feed-forward is whole; a correction past them alone gets none.
        assert_eq!(feedforward_share([0.2, 0.0], [0.1, 0.0], bounds), 1.0);
        assert_eq!(feedforward_share([0.2, 0.1], [0.0, 0.3], bounds), 0.0);
    }

    #[test]
    fn while_turning_the_command_is_in_the_heading_the_robot_will_have_a_lead_later() {
        let w = 0.3;
        let path: Vec<TimedPose> = line(0.0)
            .into_iter()
            .map(|p| TimedPose {
                yaw_rad: w * p.t_s,
                yaw_rate_radps: w,
                ..p
            })
            .collect();
        let settings = NavigationSettings::default();
        let lead_yaw = w * settings.feedforward_lead_s;
        let mut f = RouteFollower::new(path, settings).expect("valid");
        let c = f.command(
            &Pose2 {
                x_m: 0.0,
                y_m: 0.0,
                yaw_rad: 0.0,
            },
            0.02,
            &limits(),
        );
        assert!((c.vx_mps - 0.3 * lead_yaw.cos()).abs() < 1e-12, "{c:?}");
        assert!((c.vy_mps + 0.3 * lead_yaw.sin()).abs() < 1e-12, "{c:?}");
    }

    #[test]
    fn the_clock_ends_at_the_goal_and_bad_paths_are_refused() {
        let mut f = RouteFollower::new(line(0.0), Default::default()).expect("valid");
        for k in 0..600 {
            let r = f.reference();
            let _ = k;
            f.command(
                &Pose2 {
                    x_m: r.x_m,
                    y_m: r.y_m,
                    yaw_rad: r.yaw_rad,
                },
                0.02,
                &limits(),
            );
        }
        assert!(f.at_end());
        assert_eq!(f.clock_s(), 10.0);
        assert!((f.goal().x_m - 3.0).abs() < 1e-12);
        assert!(RouteFollower::new(Vec::new(), Default::default()).is_err());
        let mut bad = line(0.0);
        bad[3].t_s = 0.0;
        assert!(RouteFollower::new(bad, Default::default()).is_err());
    }
}
