//! [`ControllerSettings`]: every controller setting, its unit and its default; the `[controller]`
//! section of a scenario file deserialises into it, overriding any subset.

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
    /// Nominal base (pelvis) height while standing and walking, m. Default 0.78.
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
            base_height_m: 0.78,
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

impl ControllerSettings {
    /// Checks every value's range; returns `(field, problem)` for each one out of range.
    pub fn validate(&self) -> Vec<(&'static str, String)> {
        let mut out = Vec::new();
        let fields: [(&'static str, f64); 21] = [
            ("swing_duration_s", self.swing_duration_s),
            ("control_dt_s", self.control_dt_s),
            ("mpc_rate_hz", self.mpc_rate_hz),
            ("mpc_dt_s", self.mpc_dt_s),
            ("friction_mu", self.friction_mu),
            ("base_height_m", self.base_height_m),
            ("step_duration_s", self.step_duration_s),
            ("swing_height_m", self.swing_height_m),
            ("max_vx_mps", self.max_vx_mps),
            ("max_vy_mps", self.max_vy_mps),
            ("max_yaw_rate_radps", self.max_yaw_rate_radps),
            ("velocity_kp", self.velocity_kp),
            (
                "single_step_switch_distance_m",
                self.single_step_switch_distance_m,
            ),
            (
                "single_step_switch_angle_rad",
                self.single_step_switch_angle_rad,
            ),
            ("single_step_duration_s", self.single_step_duration_s),
            ("single_step_max_dx_m", self.single_step_max_dx_m),
            ("single_step_max_dy_m", self.single_step_max_dy_m),
            ("single_step_max_dyaw_rad", self.single_step_max_dyaw_rad),
            ("arm_velocity_fraction", self.arm_velocity_fraction),
            ("arm_accel_radps2", self.arm_accel_radps2),
            ("arm_min_move_s", self.arm_min_move_s),
        ];
        for (name, v) in fields {
            if !(v.is_finite() && v > 0.0) {
                out.push((
                    name.trim_end_matches(" + 1"),
                    format!("must be a positive number, got {v}"),
                ));
            }
        }
        for (name, v, max) in [
            ("single_step_accept_m", self.single_step_accept_m, 0.1),
            ("single_step_accept_rad", self.single_step_accept_rad, 0.2),
        ] {
            if !(v.is_finite() && (0.0..=max).contains(&v)) {
                out.push((name, format!("must be in [0, {max}], got {v:e}")));
            }
        }
        if !(self.velocity_ki >= 0.0 && self.velocity_ki.is_finite()) {
            out.push((
                "velocity_ki",
                format!("must be >= 0, got {}", self.velocity_ki),
            ));
        }
        if self.velocity_kd < 0.0 {
            out.push((
                "velocity_kd",
                format!("must be >= 0, got {}", self.velocity_kd),
            ));
        }
        if self.mpc_horizon_nodes < 2 {
            out.push((
                "mpc_horizon_nodes",
                format!("must be >= 2, got {}", self.mpc_horizon_nodes),
            ));
        }
        if self.swing_duration_s >= self.step_duration_s {
            out.push((
                "swing_duration_s",
                "must be shorter than step_duration_s (the rest is double support)".to_string(),
            ));
        }
        if self.single_step_duration_s < 0.2 {
            out.push((
                "single_step_duration_s",
                format!(
                    "must be >= 0.2 s (a swing plus 0.1 s of double support), got {}",
                    self.single_step_duration_s
                ),
            ));
        }
        if self.control_dt_s > 0.01 {
            out.push((
                "control_dt_s",
                format!(
                    "{} s is too coarse for stable contact; use <= 0.01",
                    self.control_dt_s
                ),
            ));
        }
        out.extend(self.navigation.validate());
        if !(0.0..=1.5).contains(&self.friction_mu) {
            out.push((
                "friction_mu",
                format!("must be in (0, 1.5], got {}", self.friction_mu),
            ));
        }
        out
    }
}
