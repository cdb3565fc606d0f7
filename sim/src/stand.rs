//! The standing trial behind `inspect sim stand`: hold the nominal standing pose under static
//! gravity-compensating feed-forward plus joint PD, and measure drift, slip, tilt and force balance.

use crate::error::Error;
use crate::sensors::SimState;
use crate::standing::{StaticStance, static_standing_torques};
use crate::world::SimWorld;
use robot::JointCommand;
use robot::math::{DVector, Vector3};
use std::time::Instant;

/// Joint PD gains used to hold a pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HoldGains {
    /// Hip and knee position gain, N m / rad. Default 1000.
    pub leg_kp_nm_per_rad: f64,
    /// Hip and knee velocity gain, N m s / rad. Default 30.
    pub leg_kd_nm_s_per_rad: f64,
    /// Ankle position gain, N m / rad. Default 600.
    pub ankle_kp_nm_per_rad: f64,
    /// Ankle velocity gain, N m s / rad. Default 40 (damps the whole-body sway on the ankles).
    pub ankle_kd_nm_s_per_rad: f64,
    /// Arm position gain, N m / rad. Default 100.
    pub arm_kp_nm_per_rad: f64,
    /// Arm velocity gain, N m s / rad. Default 2.
    pub arm_kd_nm_s_per_rad: f64,
}

impl Default for HoldGains {
    fn default() -> Self {
        Self {
            leg_kp_nm_per_rad: 1000.0,
            leg_kd_nm_s_per_rad: 30.0,
            ankle_kp_nm_per_rad: 600.0,
            ankle_kd_nm_s_per_rad: 40.0,
            arm_kp_nm_per_rad: 100.0,
            arm_kd_nm_s_per_rad: 2.0,
        }
    }
}

/// Commands that hold configuration `q` (size `nq`): feed-forward `stance.tau_nm`, position
/// reference `q`, zero velocity reference, gains by joint group (names `leg_*5/6` are ankles,
/// other `leg_*` hips and knees, the rest arms).
pub fn hold_commands(
    model: &robot::Model,
    q: &[f64],
    stance: &StaticStance,
    gains: &HoldGains,
) -> Vec<JointCommand> {
    model
        .joints
        .iter()
        .enumerate()
        .map(|(k, j)| {
            let (kp, kd) = if j.name.starts_with("leg_") {
                if j.name.ends_with("5_joint") || j.name.ends_with("6_joint") {
                    (gains.ankle_kp_nm_per_rad, gains.ankle_kd_nm_s_per_rad)
                } else {
                    (gains.leg_kp_nm_per_rad, gains.leg_kd_nm_s_per_rad)
                }
            } else {
                (gains.arm_kp_nm_per_rad, gains.arm_kd_nm_s_per_rad)
            };
            JointCommand {
                tau_ff_nm: stance.tau_nm[k],
                q_ref_rad: q[j.idx_q],
                qd_ref_radps: 0.0,
                kp_nm_per_rad: kp,
                kd_nm_s_per_rad: kd,
            }
        })
        .collect()
}

/// A push on the base during a stand.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Push {
    /// Start time, s.
    pub start_s: f64,
    /// Duration, s.
    pub duration_s: f64,
    /// Force on the base's centre of mass, world, N.
    pub force_in_world_n: Vector3<f64>,
}

/// What a stand measured. Drift, slip and tilt are the largest deviations from the initial state
/// over the whole run; forces are means over the last second (or the whole run if shorter).
#[derive(Clone, Debug, PartialEq)]
pub struct StandReport {
    /// Simulated time, s.
    pub seconds: f64,
    /// Physics steps taken.
    pub steps: usize,
    /// Largest |base height - initial base height|, m.
    pub base_height_drift_m: f64,
    /// Base height at the end minus at the start, m.
    pub base_height_change_m: f64,
    /// Largest horizontal displacement of either sole centre from its start, m.
    pub foot_slip_m: f64,
    /// Largest tilt of either sole from horizontal, deg.
    pub sole_tilt_deg: f64,
    /// Largest tilt of the base from upright, deg.
    pub base_tilt_deg: f64,
    /// Mean summed vertical contact force over the last second divided by `m g` (model mass).
    pub vertical_force_ratio: f64,
    /// Largest |mean PD torque over the last second| / |feed-forward| over the loaded leg joints
    /// (|ff| > 5 N m): how far the static feed-forward is from what holds the robot.
    pub pd_to_ff_ratio: f64,
    /// The same with the PD torque of the final step instead of the mean (includes residual sway).
    pub pd_to_ff_ratio_final: f64,
    /// Whether the robot fell (base below 0.5 m or tilted more than 30 deg, or a foot lifted for
    /// more than 0.2 s while no push acts).
    pub fell: bool,
    /// Largest |tau_applied| / effort limit over all joints and steps.
    pub max_torque_fraction: f64,
    /// Wall-clock time of the stepping loop, s.
    pub wall_time_s: f64,
    /// Simulated time / wall time.
    pub real_time_factor: f64,
    /// The final state.
    pub final_state: SimState,
}

/// Runs a stand: sets `q` (at rest), commands [`hold_commands`] with the static torques of `q`,
/// steps for `seconds` with an optional push, and measures.
pub fn run_stand(
    world: &mut SimWorld,
    q: &DVector<f64>,
    gains: &HoldGains,
    seconds: f64,
    push: Option<Push>,
) -> Result<StandReport, Error> {
    if !(seconds.is_finite() && seconds > 0.0) {
        return Err(Error::InvalidSetting {
            name: "seconds",
            value: seconds,
            reason: "must be finite and > 0",
        });
    }
    let model = world.model().clone();
    let stance = static_standing_torques(&model, q.as_slice())?;
    let commands = hold_commands(&model, q.as_slice(), &stance, gains);
    world.set_configuration(q.as_slice(), &vec![0.0; model.nv])?;
    let dt = world.settings().dt_s;
    let steps = (seconds / dt).round() as usize;
    let s0 = world.state().clone();
    let z0 = s0.q[2];
    let soles0 = s0
        .feet
        .clone()
        .map(|f| f.world_from_sole.translation.vector);
    let mg = model.total_mass_kg() * world.settings().gravity_mps2.norm();
    let avg_from = steps.saturating_sub((1.0 / dt).round() as usize);
    let (mut drift, mut slip, mut tilt, mut base_tilt, mut max_frac) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let (mut fz_sum, mut fz_n) = (0.0, 0usize);
    let mut pd_sum = DVector::zeros(model.n_joints());
    let mut fell = false;
    let mut airborne_s = [0.0f64; 2];
    let start = Instant::now();
    for i in 0..steps {
        let t = i as f64 * dt;
        let pushing = push.is_some_and(|p| t >= p.start_s && t < p.start_s + p.duration_s);
        let f = match (pushing, push) {
            (true, Some(p)) => p.force_in_world_n,
            _ => Vector3::zeros(),
        };
        world.set_base_force(f)?;
        let s = world.step(&commands)?;
        drift = drift.max((s.q[2] - z0).abs());
        for (k, foot) in s.feet.iter().enumerate() {
            let p = foot.world_from_sole.translation.vector;
            slip = slip.max((p - soles0[k]).xy().norm());
            tilt = tilt.max((foot.world_from_sole.rotation * Vector3::z()).angle(&Vector3::z()));
            if foot.in_contact || pushing {
                airborne_s[k] = 0.0;
            } else {
                airborne_s[k] += dt;
            }
        }
        let base = s.world_from_base();
        let bt = (base.rotation * Vector3::z()).angle(&Vector3::z());
        base_tilt = base_tilt.max(bt);
        if s.q[2] < 0.5 || bt > 30f64.to_radians() || airborne_s.iter().any(|&a| a > 0.2) {
            fell = true;
        }
        for (k, j) in model.joints.iter().enumerate() {
            if j.effort_nm > 0.0 {
                max_frac = max_frac.max(s.tau_applied_nm[k].abs() / j.effort_nm);
            }
        }
        if i >= avg_from {
            fz_sum += s.total_vertical_force_n();
            pd_sum += &s.tau_pd_nm;
            fz_n += 1;
        }
    }
    let wall = start.elapsed().as_secs_f64();
    let last = world.state().clone();
    let (mut pd_ratio, mut pd_ratio_final) = (0.0f64, 0.0f64);
    for (k, j) in model.joints.iter().enumerate() {
        let ff = stance.tau_nm[k];
        if j.name.starts_with("leg_") && ff.abs() > 5.0 {
            let mean = pd_sum[k] / fz_n.max(1) as f64;
            pd_ratio = pd_ratio.max(mean.abs() / ff.abs());
            pd_ratio_final = pd_ratio_final.max(last.tau_pd_nm[k].abs() / ff.abs());
        }
    }
    let sim_s = steps as f64 * dt;
    Ok(StandReport {
        seconds: sim_s,
        steps,
        base_height_drift_m: drift,
        base_height_change_m: last.q[2] - z0,
        foot_slip_m: slip,
        sole_tilt_deg: tilt.to_degrees(),
        base_tilt_deg: base_tilt.to_degrees(),
        vertical_force_ratio: if fz_n > 0 {
            fz_sum / fz_n as f64 / mg
        } else {
            0.0
        },
        pd_to_ff_ratio: pd_ratio,
        pd_to_ff_ratio_final: pd_ratio_final,
        fell,
        max_torque_fraction: max_frac,
        wall_time_s: wall,
        real_time_factor: if wall > 0.0 {
            sim_s / wall
        } else {
            f64::INFINITY
        },
        final_state: last,
    })
}
