//! [`ControllerSettings`]: every controller setting, its unit and its default; the `[controller]`
//! section of a scenario file deserialises into it, overriding any subset.

use robot::number::compact;
use robot::standing::NOMINAL_BASE_HEIGHT_M;
use serde::{Deserialize, Serialize};

/// Controller settings. Field docs give the unit and the default (Kuavo's values where Leju has one).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerSettings {
    /// Physics and joint-control period, s. Default 0.001.
    pub control_dt_s: f64,
    /// MPC rate, Hz. Default 50.
    pub mpc_rate_hz: f64,
    /// MPC horizon nodes. Default 10 (with 0.1 s nodes, a 1 s horizon: the walking trials
    /// reached their goals as well as with 20 x 0.05 s at half the variables).
    pub mpc_horizon_nodes: usize,
    /// MPC node spacing, s. Default 0.1.
    pub mpc_dt_s: f64,
    /// Friction coefficient assumed by the MPC. Default 0.5 (Kuavo task.info).
    pub friction_mu: f64,
    /// Nominal base (pelvis) height while standing and walking, m. Default 0.78
    /// ([`NOMINAL_BASE_HEIGHT_M`]).
    pub base_height_m: f64,
    /// Duration of one walking step, s. Default 0.51 (Kuavo walk gait).
    pub step_duration_s: f64,
    /// Swing time within a step, s. Default 0.35 (Kuavo walk gait; its 0.07 s toe-off and 0.04 s
    /// heel-strike are run as flat-foot double support, so a step is 0.16 s double support then
    /// 0.35 s swing).
    pub swing_duration_s: f64,
    /// Swing apex height, m. Default 0.06.
    pub swing_height_m: f64,
    /// Forward velocity limit, m/s. Default 0.4.
    pub max_vx_mps: f64,
    /// Lateral velocity limit, m/s. Default 0.2.
    pub max_vy_mps: f64,
    /// Yaw-rate limit, rad/s. Default 0.4.
    pub max_yaw_rate_radps: f64,
    /// Velocity planner proportional gain, 1/s. Default 1.0.
    pub velocity_kp: f64,
    /// Velocity planner integral gain, 1/s^2. Default 0.0.
    pub velocity_ki: f64,
    /// Velocity planner derivative gain. Default 0.0.
    pub velocity_kd: f64,
    /// Finish each walk to a goal with single steps (the paper's hybrid switch); `false` walks in
    /// velocity mode only and stops wherever the gait comes to rest (the ablation's baseline).
    /// Default true.
    pub single_step_enabled: bool,
    /// Distance to the stance goal below which single-step mode takes over, m. Default 0.15.
    pub single_step_switch_distance_m: f64,
    /// Yaw error below which single-step mode may take over, rad. Default 0.14 (8 deg).
    pub single_step_switch_angle_rad: f64,
    /// Duration of one single step, s. Default 0.4 (Kuavo step_dt). Its swing is
    /// [`Self::swing_duration_s`], capped so at least 0.1 s of double support is left (0.3 s
    /// swing, 0.1 s double support at the default).
    pub single_step_duration_s: f64,
    /// A walk to a goal that comes to rest within this distance of it, m, ...
    /// Default 0 (always single steps onto the goal).
    pub single_step_accept_m: f64,
    /// ... and this heading error, rad, takes no single steps. Default 0.
    pub single_step_accept_rad: f64,
    /// Largest body displacement per single-step pose along x, m. Default 0.15.
    pub single_step_max_dx_m: f64,
    /// Largest body displacement per single-step pose along y, m. Default 0.10.
    pub single_step_max_dy_m: f64,
    /// Largest yaw change per single-step pose, rad. Default 1.047 (60 deg).
    pub single_step_max_dyaw_rad: f64,
    /// Share of each arm joint's hardware velocity limit an arm move uses. Default 0.8.
    pub arm_velocity_fraction: f64,
    /// Largest arm joint acceleration of a move, rad/s^2. Default 16 (the sedan's scans stay
    /// under 1 mm of scanner error with 0.8 of the velocity limits and 16 rad/s^2).
    pub arm_accel_radps2: f64,
    /// Shortest arm move, s. Default 0.5.
    pub arm_min_move_s: f64,
    /// The route follower and the walking limits of the planned legs (`[controller.navigation]`).
    pub navigation: crate::navigation::NavigationSettings,
}

impl Default for ControllerSettings {
    fn default() -> Self {
        Self {
            control_dt_s: 0.001,
            mpc_rate_hz: 50.0,
            mpc_horizon_nodes: 10,
            mpc_dt_s: 0.1,
            friction_mu: 0.5,
            base_height_m: NOMINAL_BASE_HEIGHT_M,
            step_duration_s: 0.51,
            swing_duration_s: 0.35,
            swing_height_m: 0.06,
            max_vx_mps: 0.4,
            max_vy_mps: 0.2,
            max_yaw_rate_radps: 0.4,
            velocity_kp: 1.0,
            velocity_ki: 0.0,
            velocity_kd: 0.0,
            single_step_enabled: true,
            single_step_switch_distance_m: 0.15,
            single_step_switch_angle_rad: 8f64.to_radians(),
            single_step_duration_s: 0.4,
            single_step_accept_m: 0.0,
            single_step_accept_rad: 0.0,
            single_step_max_dx_m: 0.15,
            single_step_max_dy_m: 0.10,
            single_step_max_dyaw_rad: 60f64.to_radians(),
            arm_velocity_fraction: robot::timing::DEFAULT_VELOCITY_FRACTION,
            arm_accel_radps2: robot::timing::DEFAULT_ACCEL_RADPS2,
            arm_min_move_s: robot::timing::DEFAULT_MIN_MOVE_S,
            navigation: crate::navigation::NavigationSettings::default(),
        }
    }
}

/// Accepted ranges: what the Kuavo 4Pro's gait and this controller support (Leju's values in
/// `config/kuavo_v45`; `scenarios/README.md` lists them).
pub mod ranges {
    use robot::number::Bounds;

    /// Control period, s: coarser than 10 ms loses stable contact; finer than 0.2 ms is 5x the
    /// work for nothing measurable.
    pub(crate) const CONTROL_DT_S: Bounds = Bounds::closed(0.0002, 0.01);
    /// MPC rate, Hz (Leju: 50 Hz).
    pub(crate) const MPC_RATE_HZ: Bounds = Bounds::closed(10.0, 200.0);
    /// MPC node spacing, s (Leju: 0.015 s over 1 s).
    pub(crate) const MPC_DT_S: Bounds = Bounds::closed(0.005, 0.2);
    /// MPC horizon nodes: a QP of at most this many nodes.
    pub(crate) const MPC_HORIZON_NODES: Bounds = Bounds::closed(2.0, 100.0);
    /// MPC horizon `mpc_dt_s * mpc_horizon_nodes`, s: at least a step and a half, at most three
    /// gait cycles (Leju: 1 s).
    pub(crate) const MPC_HORIZON_S: Bounds = Bounds::closed(0.3, 3.0);
    /// Friction coefficient the MPC assumes (Leju: 0.5).
    pub(crate) const FRICTION_MU: Bounds = Bounds::closed(0.1, 1.5);
    /// Base height, m: Leju's stepping keeps the CoM height in 0.66-0.86 m.
    pub const BASE_HEIGHT_M: Bounds = Bounds::closed(0.66, 0.86);
    /// Step duration, s: Leju's walk gaits take 0.51 s (walk) to 0.70 s (walk2) a step.
    pub(crate) const STEP_DURATION_S: Bounds = Bounds::closed(0.3, 1.0);
    /// Swing time, s: 0.2 s (single steps) to 0.35 s (walk) in Leju's gaits.
    pub(crate) const SWING_DURATION_S: Bounds = Bounds::closed(0.15, 0.6);
    /// Swing apex, m (Leju: 0.06 m).
    pub(crate) const SWING_HEIGHT_M: Bounds = Bounds::closed(0.02, 0.15);
    /// Forward speed limit, m/s: the robot's walking limit (Leju: 0.4 m/s).
    pub(crate) const MAX_VX_MPS: Bounds = Bounds::above(0.0, 0.4);
    /// Lateral speed limit, m/s (Leju: 0.2 m/s).
    pub(crate) const MAX_VY_MPS: Bounds = Bounds::above(0.0, 0.2);
    /// Yaw-rate limit, rad/s (Leju: 0.4 rad/s).
    pub(crate) const MAX_YAW_RATE_RADPS: Bounds = Bounds::above(0.0, 0.4);
    /// Velocity planner proportional gain, 1/s.
    pub(crate) const VELOCITY_KP: Bounds = Bounds::above(0.0, 20.0);
    /// Velocity planner integral gain, 1/s^2.
    pub(crate) const VELOCITY_KI: Bounds = Bounds::closed(0.0, 20.0);
    /// Velocity planner derivative gain.
    pub(crate) const VELOCITY_KD: Bounds = Bounds::closed(0.0, 5.0);
    /// Single-step switch distance, m.
    pub(crate) const SINGLE_STEP_SWITCH_DISTANCE_M: Bounds = Bounds::above(0.0, 1.0);
    /// Single-step switch angle, rad.
    pub(crate) const SINGLE_STEP_SWITCH_ANGLE_RAD: Bounds =
        Bounds::above(0.0, std::f64::consts::PI);
    /// Single step duration, s: a swing plus 0.1 s of double support at least (Leju: 0.4 s).
    pub(crate) const SINGLE_STEP_DURATION_S: Bounds = Bounds::closed(0.2, 2.0);
    /// Single-step displacement along x, m (Leju: 0.15-0.20 m per body pose).
    pub(crate) const SINGLE_STEP_MAX_DX_M: Bounds = Bounds::above(0.0, 0.2);
    /// Single-step displacement along y, m (Leju: 0.15-0.20 m per body pose).
    pub(crate) const SINGLE_STEP_MAX_DY_M: Bounds = Bounds::above(0.0, 0.2);
    /// Single-step yaw change, rad (Leju: 45-90 deg per body pose).
    pub(crate) const SINGLE_STEP_MAX_DYAW_RAD: Bounds =
        Bounds::above(0.0, std::f64::consts::FRAC_PI_2);
    /// Share of the hardware joint velocity limits an arm move uses.
    pub(crate) const ARM_VELOCITY_FRACTION: Bounds = Bounds::above(0.0, 1.0);
    /// Arm joint acceleration of a move, rad/s^2.
    pub(crate) const ARM_ACCEL_RADPS2: Bounds = Bounds::closed(0.5, 100.0);
    /// Shortest arm move, s.
    pub(crate) const ARM_MIN_MOVE_S: Bounds = Bounds::closed(0.1, 10.0);
    /// Distance within which a walk that rests by its goal takes no single steps, m.
    pub(crate) const SINGLE_STEP_ACCEPT_M: Bounds = Bounds::closed(0.0, 0.1);
    /// Heading error within which a walk that rests by its goal takes no single steps, rad.
    pub(crate) const SINGLE_STEP_ACCEPT_RAD: Bounds = Bounds::closed(0.0, 0.2);
}

impl ControllerSettings {
    /// Checks every value against its range ([`ranges`]) and the values that must agree (swing
    /// within a step, the MPC within the control loop, the horizon's length); returns
    /// `(field, problem)` for each one out of range, the problem naming the range.
    pub fn validate(&self) -> Vec<(&'static str, String)> {
        let mut out = self.range_problems();
        let bad: Vec<&'static str> = out.iter().map(|(f, _)| *f).collect();
        out.extend(self.agreement_problems(&bad));
        out.extend(self.navigation.validate());
        out
    }

    /// Each value against its own range.
    fn range_problems(&self) -> Vec<(&'static str, String)> {
        use ranges::*;
        let checks = [
            ("control_dt_s", self.control_dt_s, CONTROL_DT_S, "s"),
            ("mpc_rate_hz", self.mpc_rate_hz, MPC_RATE_HZ, "Hz"),
            (
                "mpc_horizon_nodes",
                self.mpc_horizon_nodes as f64,
                MPC_HORIZON_NODES,
                "",
            ),
            ("mpc_dt_s", self.mpc_dt_s, MPC_DT_S, "s"),
            ("friction_mu", self.friction_mu, FRICTION_MU, ""),
            (
                "base_height_m",
                self.base_height_m,
                BASE_HEIGHT_M,
                "m (the robot's standing range)",
            ),
            (
                "step_duration_s",
                self.step_duration_s,
                STEP_DURATION_S,
                "s (the gait's step timings)",
            ),
            (
                "swing_duration_s",
                self.swing_duration_s,
                SWING_DURATION_S,
                "s (the gait's swing timings)",
            ),
            ("swing_height_m", self.swing_height_m, SWING_HEIGHT_M, "m"),
            (
                "max_vx_mps",
                self.max_vx_mps,
                MAX_VX_MPS,
                "m/s (the robot's forward walking limit)",
            ),
            (
                "max_vy_mps",
                self.max_vy_mps,
                MAX_VY_MPS,
                "m/s (the robot's lateral walking limit)",
            ),
            (
                "max_yaw_rate_radps",
                self.max_yaw_rate_radps,
                MAX_YAW_RATE_RADPS,
                "rad/s (the robot's turning limit)",
            ),
            ("velocity_kp", self.velocity_kp, VELOCITY_KP, "1/s"),
            ("velocity_ki", self.velocity_ki, VELOCITY_KI, "1/s^2"),
            ("velocity_kd", self.velocity_kd, VELOCITY_KD, ""),
            (
                "single_step_switch_distance_m",
                self.single_step_switch_distance_m,
                SINGLE_STEP_SWITCH_DISTANCE_M,
                "m",
            ),
            (
                "single_step_switch_angle_rad",
                self.single_step_switch_angle_rad,
                SINGLE_STEP_SWITCH_ANGLE_RAD,
                "rad",
            ),
            (
                "single_step_duration_s",
                self.single_step_duration_s,
                SINGLE_STEP_DURATION_S,
                "s",
            ),
            (
                "single_step_max_dx_m",
                self.single_step_max_dx_m,
                SINGLE_STEP_MAX_DX_M,
                "m (the robot's single-step limit)",
            ),
            (
                "single_step_max_dy_m",
                self.single_step_max_dy_m,
                SINGLE_STEP_MAX_DY_M,
                "m (the robot's single-step limit)",
            ),
            (
                "single_step_max_dyaw_rad",
                self.single_step_max_dyaw_rad,
                SINGLE_STEP_MAX_DYAW_RAD,
                "rad (the robot's single-step limit)",
            ),
            (
                "single_step_accept_m",
                self.single_step_accept_m,
                SINGLE_STEP_ACCEPT_M,
                "m",
            ),
            (
                "single_step_accept_rad",
                self.single_step_accept_rad,
                SINGLE_STEP_ACCEPT_RAD,
                "rad",
            ),
            (
                "arm_velocity_fraction",
                self.arm_velocity_fraction,
                ARM_VELOCITY_FRACTION,
                "",
            ),
            (
                "arm_accel_radps2",
                self.arm_accel_radps2,
                ARM_ACCEL_RADPS2,
                "rad/s^2",
            ),
            ("arm_min_move_s", self.arm_min_move_s, ARM_MIN_MOVE_S, "s"),
        ];
        checks
            .into_iter()
            .filter_map(|(name, v, range, unit)| range.check(v, unit).map(|m| (name, m)))
            .collect()
    }

    /// The values that must agree, among those in range (`bad` lists the others).
    fn agreement_problems(&self, bad: &[&str]) -> Vec<(&'static str, String)> {
        use ranges::MPC_HORIZON_S;
        let bad = |name: &str| bad.contains(&name);
        let mut joint = Vec::new();
        if !bad("swing_duration_s")
            && !bad("step_duration_s")
            && self.swing_duration_s > self.step_duration_s - 0.05
        {
            joint.push((
                "swing_duration_s",
                format!(
                    "must leave at least 0.05 s of double support in a step: at most step_duration_s - 0.05 = {} s, got {}",
                    compact(self.step_duration_s - 0.05),
                    compact(self.swing_duration_s)
                ),
            ));
        }
        if !bad("mpc_rate_hz") && !bad("control_dt_s") && self.mpc_rate_hz * self.control_dt_s > 1.0
        {
            joint.push((
                "mpc_rate_hz",
                format!(
                    "must not exceed the control rate 1 / control_dt_s = {} Hz, got {}",
                    compact(1.0 / self.control_dt_s),
                    compact(self.mpc_rate_hz)
                ),
            ));
        }
        let horizon_s = self.mpc_dt_s * self.mpc_horizon_nodes as f64;
        if !bad("mpc_dt_s") && !bad("mpc_horizon_nodes") && !MPC_HORIZON_S.contains(horizon_s) {
            joint.push((
                "mpc_horizon_nodes",
                format!(
                    "with mpc_dt_s = {} gives a {} s horizon; mpc_dt_s * mpc_horizon_nodes must be in {}",
                    compact(self.mpc_dt_s),
                    compact(horizon_s),
                    MPC_HORIZON_S.describe("s")
                ),
            ));
        }
        joint
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_pass_and_limits_come_from_the_robot() {
        assert!(ControllerSettings::default().validate().is_empty());
        let s = ControllerSettings {
            max_vx_mps: 40.0,
            ..Default::default()
        };
        let problems = s.validate();
        assert_eq!(problems.len(), 1, "{problems:?}");
        assert_eq!(problems[0].0, "max_vx_mps");
        assert!(
            problems[0].1.starts_with("must be in (0, 0.4] m/s")
                && problems[0].1.ends_with("got 40"),
            "{}",
            problems[0].1
        );
    }

    #[test]
    fn settings_that_must_agree_are_checked_together() {
        let s = ControllerSettings {
            mpc_horizon_nodes: 100,
            mpc_dt_s: 0.1,
            swing_duration_s: 0.5,
            mpc_rate_hz: 200.0,
            control_dt_s: 0.01,
            ..Default::default()
        };
        let fields: Vec<&str> = s.validate().iter().map(|(f, _)| *f).collect();
        assert_eq!(
            fields,
            ["swing_duration_s", "mpc_rate_hz", "mpc_horizon_nodes"]
        );
        let msg = &s.validate()[2].1;
        assert!(
            msg.contains("gives a 10 s horizon") && msg.contains("[0.3, 3] s"),
            "{msg}"
        );
    }
}
