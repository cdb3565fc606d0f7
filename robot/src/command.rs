//! The joint-level command shared by the controller (which writes it) and the simulator or robot
//! driver (which applies it). It lives here so the two never depend on each other.

/// One actuated joint's command for one control step:
/// `tau = tau_ff + kp (q_ref - q) + kd (qd_ref - qd)`, clamped by the actuator to its torque limit.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointCommand {
    /// Feed-forward torque, N m.
    pub tau_ff_nm: f64,
    /// Position reference, rad.
    pub q_ref_rad: f64,
    /// Velocity reference, rad/s.
    pub qd_ref_radps: f64,
    /// Position gain, N m / rad.
    pub kp_nm_per_rad: f64,
    /// Velocity gain, N m s / rad.
    pub kd_nm_s_per_rad: f64,
}

impl JointCommand {
    /// The torque this command asks for at joint state `(q, qd)`, before any clamping.
    pub fn torque_nm(&self, q_rad: f64, qd_radps: f64) -> f64 {
        self.tau_ff_nm
            + self.kp_nm_per_rad * (self.q_ref_rad - q_rad)
            + self.kd_nm_s_per_rad * (self.qd_ref_radps - qd_radps)
    }
}
