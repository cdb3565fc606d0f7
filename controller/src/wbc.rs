//! The 1 kHz low level: joint commands from the MPC's sole wrenches and the kinematic references.
//!
//! `tau_ff = h(q, v)_j - sum_{stance i} J_i^T W_i` (RNEA with zero acceleration gives gravity and
//! Coriolis; `W_i` is the wrench the ground must exert on sole `i`, `J_i` its sole Jacobian in
//! world-aligned axes), plus joint PD about the references (swing foot by IK, stance legs toward
//! the upright torso at its nominal height, arms at a nominal pose). The drives' limits are applied
//! afterwards, to the tick's final commands ([`crate::saturation`]).
//! A weighted QP whole-body controller is the next step (DESIGN.md section 5).

use robot::math::{DVector, Matrix6xX, Vector6};
use robot::{JointCommand, Model};

/// PD gains per joint group.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct LowLevelGains {
    /// Swing-leg position gains (hip roll, hip yaw, hip pitch, knee, ankle pitch, ankle roll), N m/rad.
    /// Default 600 / 300 / 600 / 600 / 200 / 120: the feed-forward has no inertial term, and at
    /// half these gains the swing foot ran 2-3 cm ahead of its trajectory and was pulled back
    /// as it landed, which saturated the friction cone.
    pub kp_swing: [f64; 6],
    /// Swing-leg velocity gains, N m s/rad (near critical damping for the leg's inertia).
    pub kd_swing: [f64; 6],
    /// Stance-leg position gains, N m/rad.
    pub kp_stance: [f64; 6],
    /// Stance-leg velocity gains, N m s/rad.
    pub kd_stance: [f64; 6],
    /// Arm position gain, N m/rad.
    pub kp_arm: f64,
    /// Arm velocity gain, N m s/rad.
    pub kd_arm: f64,
}

impl Default for LowLevelGains {
    fn default() -> Self {
        Self {
            kp_swing: [600.0, 300.0, 600.0, 600.0, 300.0, 200.0],
            kd_swing: [20.0, 10.0, 20.0, 20.0, 8.0, 6.0],
            kp_stance: [120.0, 60.0, 120.0, 120.0, 40.0, 30.0],
            kd_stance: [4.0, 2.0, 4.0, 4.0, 1.5, 1.0],
            kp_arm: 80.0,
            kd_arm: 3.0,
        }
    }
}

/// Everything the low level needs for one tick besides the model.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct LowLevelInput {
    /// Nonlinear effects `h(q, v)`, size `nv` (from `robot::nonlinear_effects`).
    pub nonlinear_effects: DVector<f64>,
    /// Per foot: the sole Jacobian (6 x nv, world-aligned) and the ground wrench on it, for feet
    /// in stance; `None` for a swing foot.
    pub stance: [Option<(Matrix6xX<f64>, Vector6<f64>)>; 2],
    /// Whether each leg is in swing (picks its gains).
    pub swing: [bool; 2],
    /// Joint position references, model joint order (26), rad.
    pub q_ref_rad: Vec<f64>,
    /// Joint velocity references, model joint order, rad/s.
    pub qd_ref_radps: Vec<f64>,
}

/// Leg joint ranges in model joint order: left 0..6, right 6..12; arms 12..26.
const LEG_JOINTS: usize = 6;

/// Builds the 26 joint commands (before the drives' limits).
pub(crate) fn joint_commands(
    model: &Model,
    input: &LowLevelInput,
    gains: &LowLevelGains,
) -> Vec<JointCommand> {
    let nj = model.joints.len();
    let mut tau_ff: Vec<f64> = (0..nj)
        .map(|j| input.nonlinear_effects[model.joints[j].idx_v])
        .collect();
    for (jac, w) in input.stance.iter().flatten() {
        // eq. (momentrate) realised at the joints: -J^T W on the stance leg.
        for (j, joint) in model.joints.iter().enumerate() {
            let col = jac.column(joint.idx_v);
            tau_ff[j] -= col.dot(w);
        }
    }
    let mut out = Vec::with_capacity(nj);
    for (j, &ff) in tau_ff.iter().enumerate() {
        let (kp, kd) = if j < 2 * LEG_JOINTS {
            let leg = j / LEG_JOINTS;
            let k = j % LEG_JOINTS;
            if input.swing[leg] {
                (gains.kp_swing[k], gains.kd_swing[k])
            } else {
                (gains.kp_stance[k], gains.kd_stance[k])
            }
        } else {
            (gains.kp_arm, gains.kd_arm)
        };
        out.push(JointCommand {
            tau_ff_nm: ff,
            q_ref_rad: input.q_ref_rad[j],
            qd_ref_radps: input.qd_ref_radps[j],
            kp_nm_per_rad: kp,
            kd_nm_s_per_rad: kd,
        });
    }
    out
}
