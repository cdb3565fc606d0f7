//! Arm reaching at a stance (paper section IV; DESIGN.md section 5, "Arm reaching at a stance").
//!
//! Once the robot stands inside a stance's tolerance circle, each of the stance's targets is
//! scanned in three phases:
//! 1. **Reach**: IK of the 7-DoF scanner arm (`base_link` -> hand frame) for the scanner pose seen
//!    from the *measured* base pose, then a min-jerk (quintic) joint trajectory from the carry
//!    pose to that solution. The legs and torso are not part of the chain: the balance controller
//!    keeps them.
//! 2. **Hold** for the target's dwell time while the body balances.
//! 3. **Return** to the carry pose along the same path, reversed.
//!
//! Every IK solution and every sampled configuration of the path must keep clear of the vehicle
//! body (an [`ArmClearance`] supplied by the caller), eqs. (cons6) and (cons7); the joint rates
//! respect the velocity limits, eq. (cons3); the path starts and ends at rest at its end
//! configurations, eq. (cons5).
//!
//! Per control tick, [`ArmCommander`] turns a trajectory sample into joint commands for the arm:
//! position and velocity references, joint PD gains (Kuavo's arm joints are position-controlled)
//! and an inverse-dynamics feed-forward `tau = M(q) qdd_ref + h(q, v)` (RNEA on the measured
//! state) of a model that carries the scanner's mass ([`with_payload`]).

use crate::error::Unreachable;
use crate::settings::ControllerSettings;
use crate::{Error, Result};
use rand::Rng;
use robot::math::{DVector, Isometry3, Unit, Vector3};
use robot::timing::{MoveLimits, min_jerk_duration_s};
use robot::{
    Data, IkChain, IkSettings, IkTarget, JointCommand, Model, ON_LIMIT_TOLERANCE_RAD,
    OrientationTarget,
};

mod hold;

/// Arm reaching settings. Public fields with units and defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmReachSettings {
    /// Share of each joint's hardware velocity limit ([`robot::actuators`]) a move may use.
    /// Default 0.8 ([`robot::timing::DEFAULT_VELOCITY_FRACTION`]).
    pub velocity_fraction: f64,
    /// Largest joint acceleration of a move, rad/s^2. Default 16
    /// ([`robot::timing::DEFAULT_ACCEL_RADPS2`]).
    pub accel_radps2: f64,
    /// Shortest move, s. Default 0.5 ([`robot::timing::DEFAULT_MIN_MOVE_S`]).
    pub min_move_s: f64,
    /// Arm joint position gain, N m / rad. Default 400.
    pub kp_nm_per_rad: f64,
    /// Arm joint velocity gain, N m s / rad. Default 8.
    pub kd_nm_s_per_rad: f64,
    /// IK settings of one attempt (`max_restarts` is ignored: attempts are counted by
    /// `ik_attempts`). Default: 150 iterations, 2e-5 m, 2e-4 rad.
    pub ik: IkSettings,
    /// IK attempts: the first from the current arm angles, then from random angles. Default 40.
    pub ik_attempts: usize,
    /// Configurations checked for clearance along a move (end points included). Default 24.
    pub path_check_samples: usize,
}

impl Default for ArmReachSettings {
    fn default() -> Self {
        Self {
            velocity_fraction: robot::timing::DEFAULT_VELOCITY_FRACTION,
            accel_radps2: robot::timing::DEFAULT_ACCEL_RADPS2,
            min_move_s: robot::timing::DEFAULT_MIN_MOVE_S,
            kp_nm_per_rad: 400.0,
            kd_nm_s_per_rad: 8.0,
            ik: IkSettings {
                max_iterations: 150,
                max_restarts: 0,
                position_tolerance_m: 2e-5,
                orientation_tolerance_rad: 2e-4,
                ..IkSettings::default()
            },
            ik_attempts: 40,
            path_check_samples: 24,
        }
    }
}

impl ArmReachSettings {
    /// Defaults with the arm move limits of the controller settings.
    pub fn from_controller(c: &ControllerSettings) -> Self {
        Self {
            velocity_fraction: c.arm_velocity_fraction,
            accel_radps2: c.arm_accel_radps2,
            min_move_s: c.arm_min_move_s,
            ..Self::default()
        }
    }

    /// Checks every value's range.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("velocity_fraction", self.velocity_fraction),
            ("accel_radps2", self.accel_radps2),
            ("min_move_s", self.min_move_s),
            ("kp_nm_per_rad", self.kp_nm_per_rad),
            ("ik.position_tolerance_m", self.ik.position_tolerance_m),
            (
                "ik.orientation_tolerance_rad",
                self.ik.orientation_tolerance_rad,
            ),
        ];
        for (field, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::Settings {
                    field,
                    problem: format!("must be a positive number, got {v}"),
                });
            }
        }
        if !(self.kd_nm_s_per_rad.is_finite() && self.kd_nm_s_per_rad >= 0.0) {
            return Err(Error::Settings {
                field: "kd_nm_s_per_rad",
                problem: format!("must be >= 0, got {}", self.kd_nm_s_per_rad),
            });
        }
        if self.velocity_fraction > 1.0 {
            return Err(Error::Settings {
                field: "velocity_fraction",
                problem: format!("must be <= 1, got {}", self.velocity_fraction),
            });
        }
        if self.ik_attempts == 0 || self.ik.max_iterations == 0 {
            return Err(Error::Settings {
                field: "ik_attempts",
                problem: "attempts and iterations must be >= 1".into(),
            });
        }
        if self.path_check_samples < 2 {
            return Err(Error::Settings {
                field: "path_check_samples",
                problem: format!("must be >= 2, got {}", self.path_check_samples),
            });
        }
        Ok(())
    }
}

/// One target to scan: where the scanner tool frame must be, for how long.
#[derive(Clone, Debug, PartialEq)]
pub struct ScanTarget {
    /// Target id (named in errors and reports).
    pub id: String,
    /// World pose of the scanner tool frame.
    pub world_from_tool: Isometry3<f64>,
    /// Whether the roll about the optical axis (tool +z) is free.
    pub roll_free: bool,
    /// Scan (dwell) time, s.
    pub dwell_s: f64,
}

/// Decides whether the robot with given arm angles keeps clear of the environment (the vehicle
/// body), eqs. (cons6), (cons7). The caller implements it (the planner's collision model, for
/// example); the controller knows no geometry library.
pub trait ArmClearance {
    /// True when the robot, its chain root frame (`base_link`) at `world_from_root` and its arm at
    /// `q_arm_rad` (chain order), keeps the required clearance.
    fn is_clear(&self, world_from_root: &Isometry3<f64>, q_arm_rad: &[f64]) -> bool;
}

/// An IK solution for a scan target.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmSolution {
    /// Arm joint angles, chain order, rad.
    pub q_rad: Vec<f64>,
    /// Position error of the hand frame, m.
    pub position_error_m: f64,
    /// Orientation error of the hand frame (or of the optical axis when roll is free), rad.
    pub orientation_error_rad: f64,
    /// IK attempts used.
    pub attempts: usize,
}

/// The references `tau` (in [0, 1]) of the way through the min-jerk move `from -> to` that
/// takes `duration_s`: positions, rates and accelerations, labelled `phase`.
pub(crate) fn min_jerk_sample(
    phase: ArmPhase,
    from: &[f64],
    to: &[f64],
    tau: f64,
    duration_s: f64,
) -> ArmSample {
    let (s, ds, dds) = min_jerk(tau);
    let n = from.len();
    let mut out = ArmSample {
        phase,
        q_rad: vec![0.0; n],
        qd_radps: vec![0.0; n],
        qdd_radps2: vec![0.0; n],
    };
    for k in 0..n {
        let d = to[k] - from[k];
        out.q_rad[k] = from[k] + s * d;
        out.qd_radps[k] = ds * d / duration_s;
        out.qdd_radps2[k] = dds * d / (duration_s * duration_s);
    }
    out
}

/// The min-jerk (quintic) time scaling `s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5` on `tau in [0, 1]`,
/// clamped outside: returns `(s, ds/dtau, d2s/dtau2)`. Zero velocity and acceleration at both
/// ends, eq. (cons5).
pub fn min_jerk(tau: f64) -> (f64, f64, f64) {
    if tau <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    if tau >= 1.0 {
        return (1.0, 0.0, 0.0);
    }
    let t2 = tau * tau;
    let t3 = t2 * tau;
    (
        t3 * (10.0 - 15.0 * tau + 6.0 * t2),
        30.0 * t2 * (1.0 - 2.0 * tau + t2),
        60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2),
    )
}

/// Peak of `ds/dtau` of [`min_jerk`] (at `tau = 0.5`).
pub const MIN_JERK_PEAK_RATE: f64 = 1.875;

/// Phase of a scan.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ArmPhase {
    /// Moving from the carry pose to the scan pose.
    Reach,
    /// Holding the scan pose (the scan runs).
    Hold,
    /// Moving back to the carry pose.
    Return,
    /// Back at the carry pose.
    Done,
}

/// Arm references at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmSample {
    /// Phase.
    pub phase: ArmPhase,
    /// Joint angles, chain order, rad.
    pub q_rad: Vec<f64>,
    /// Joint rates, rad/s.
    pub qd_radps: Vec<f64>,
    /// Joint accelerations, rad/s^2.
    pub qdd_radps2: Vec<f64>,
}

/// Carry -> scan pose (min-jerk over `move_s`), hold for `dwell_s`, scan pose -> carry.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmTrajectory {
    /// Target id.
    pub target: String,
    /// Carry pose, chain order, rad.
    pub q_carry_rad: Vec<f64>,
    /// Scan pose, chain order, rad.
    pub q_scan_rad: Vec<f64>,
    /// Duration of each move, s.
    pub move_s: f64,
    /// Hold duration, s.
    pub dwell_s: f64,
}

impl ArmTrajectory {
    /// Total duration (two moves and the hold), s.
    pub fn duration_s(&self) -> f64 {
        2.0 * self.move_s + self.dwell_s
    }

    /// The hold interval `[start, end)` in trajectory time, s.
    pub fn hold_interval_s(&self) -> (f64, f64) {
        (self.move_s, self.move_s + self.dwell_s)
    }

    /// References at trajectory time `t_s` (0 = start of the reach). Before 0 the carry pose,
    /// after the end the carry pose with phase [`ArmPhase::Done`].
    pub fn sample(&self, t_s: f64) -> ArmSample {
        let n = self.q_carry_rad.len();
        let (phase, from, to, tau) = if t_s < self.move_s {
            (
                ArmPhase::Reach,
                &self.q_carry_rad,
                &self.q_scan_rad,
                t_s / self.move_s,
            )
        } else if t_s < self.move_s + self.dwell_s {
            (ArmPhase::Hold, &self.q_scan_rad, &self.q_scan_rad, 1.0)
        } else if t_s < self.duration_s() {
            (
                ArmPhase::Return,
                &self.q_scan_rad,
                &self.q_carry_rad,
                (t_s - self.move_s - self.dwell_s) / self.move_s,
            )
        } else {
            (ArmPhase::Done, &self.q_carry_rad, &self.q_carry_rad, 1.0)
        };
        debug_assert_eq!(from.len(), n);
        min_jerk_sample(phase, from, to, tau, self.move_s)
    }
}

/// The scanner arm: its IK chain, the tool offset and the reaching settings.
#[derive(Clone, Debug)]
pub struct ArmReach {
    chain: IkChain,
    /// Pose of the chain root frame in the floating-base body frame.
    base_from_root: Isometry3<f64>,
    hand_from_tool: Isometry3<f64>,
    move_limits: MoveLimits,
    idx_q: Vec<usize>,
    settings: ArmReachSettings,
}

/// Name of the chain root frame (on the floating base).
pub(crate) const ARM_CHAIN_ROOT: &str = "base_link";

/// What the IK attempts do with a converged solution.
enum Accept {
    /// Return it.
    Yes,
    /// Keep it, unless a later attempt gives one to return.
    Fallback,
    /// Reject it (it collides).
    No,
}

impl From<bool> for Accept {
    fn from(ok: bool) -> Self {
        if ok { Accept::Yes } else { Accept::No }
    }
}

/// Largest joint change [`ArmReach::retarget`] applies from a re-solve that did not converge,
/// rad: a best-effort correction follows the base's sway, it never switches the arm's posture.
pub const RETARGET_MAX_CHANGE_RAD: f64 = 0.1;

impl ArmReach {
    /// The arm from `base_link` to `hand_frame` (e.g. `zarm_r7_end_effector`) with the scanner
    /// tool at `hand_from_tool` (its +z the optical axis).
    pub fn new(
        model: &Model,
        hand_frame: &str,
        hand_from_tool: Isometry3<f64>,
        settings: ArmReachSettings,
    ) -> Result<Self> {
        settings.validate()?;
        let chain = IkChain::new(model, ARM_CHAIN_ROOT, hand_frame)?;
        let root = &model.frames[model.frame_id(ARM_CHAIN_ROOT)?];
        if root.body != 0 {
            return Err(Error::Settings {
                field: "chain root",
                problem: format!("frame {ARM_CHAIN_ROOT} is not on the floating base"),
            });
        }
        let move_limits = MoveLimits::hardware(
            model,
            &chain.joints,
            settings.velocity_fraction,
            settings.accel_radps2,
            settings.min_move_s,
        );
        let idx_q = chain
            .joints
            .iter()
            .map(|&j| model.joints[j].idx_q)
            .collect();
        Ok(Self {
            base_from_root: root.body_from_frame,
            chain,
            hand_from_tool,
            move_limits,
            idx_q,
            settings,
        })
    }

    /// The IK chain (chain order = the arm's joints from the shoulder).
    pub fn chain(&self) -> &IkChain {
        &self.chain
    }

    /// Model joint index of each arm joint, chain order.
    pub fn joints(&self) -> &[usize] {
        &self.chain.joints
    }

    /// The settings.
    pub fn settings(&self) -> &ArmReachSettings {
        &self.settings
    }

    /// The arm's angles in a full configuration `q` (size `nq`), chain order.
    pub fn arm_angles(&self, q: &[f64]) -> Result<Vec<f64>> {
        let need = self.idx_q.iter().copied().max().unwrap_or(0) + 1;
        if q.len() < need {
            return Err(Error::DimensionMismatch {
                what: "q",
                expected: need,
                got: q.len(),
            });
        }
        Ok(self.idx_q.iter().map(|&i| q[i]).collect())
    }

    /// World pose of the chain root frame for a floating-base pose.
    pub fn world_from_root(&self, world_from_base: &Isometry3<f64>) -> Isometry3<f64> {
        world_from_base * self.base_from_root
    }

    /// World pose of the scanner tool frame for a base pose and arm angles.
    pub fn world_from_tool(
        &self,
        world_from_base: &Isometry3<f64>,
        q_arm: &[f64],
    ) -> Isometry3<f64> {
        self.world_from_root(world_from_base) * self.chain.forward(q_arm) * self.hand_from_tool
    }

    /// The IK target of the hand frame, in the chain root frame: `root_from_world * target *
    /// tool_from_hand`. With roll free only the optical axis direction is constrained
    /// (`OrientationTarget::Axis`); the hand position is then taken at the nominal roll, exact when
    /// the tool offset lies on the optical axis (the default scanner mount).
    pub fn ik_target(&self, world_from_base: &Isometry3<f64>, target: &ScanTarget) -> IkTarget {
        let root_from_tool =
            self.world_from_root(world_from_base).inverse() * target.world_from_tool;
        let root_from_hand = root_from_tool * self.hand_from_tool.inverse();
        if target.roll_free {
            IkTarget {
                position_in_root: root_from_hand.translation.vector,
                orientation: OrientationTarget::Axis {
                    axis_in_tip: Unit::new_normalize(self.hand_from_tool.rotation * Vector3::z()),
                    direction_in_root: Unit::new_normalize(root_from_tool.rotation * Vector3::z()),
                },
            }
        } else {
            IkTarget::pose(&root_from_hand)
        }
    }

    /// Scanner errors `(position_m, orientation_rad)` of a measured hand pose against a target:
    /// the distance between the tool origins, and the rotation angle between the tool frames
    /// (between the optical axes when roll is free).
    pub fn scanner_error(
        &self,
        world_from_hand: &Isometry3<f64>,
        target: &ScanTarget,
    ) -> (f64, f64) {
        let tool = world_from_hand * self.hand_from_tool;
        let p = (tool.translation.vector - target.world_from_tool.translation.vector).norm();
        let o = if target.roll_free {
            (tool.rotation * Vector3::z()).angle(&(target.world_from_tool.rotation * Vector3::z()))
        } else {
            tool.rotation.angle_to(&target.world_from_tool.rotation)
        };
        (p, o)
    }

    /// Solves the arm IK for `target` from the measured base pose: the first attempt from
    /// `q_arm_init`, later ones from random angles drawn from `rng`; a solution within tolerance
    /// that `clearance` rejects is skipped. Errors with [`Error::Unreachable`] naming the target.
    pub fn solve(
        &self,
        world_from_base: &Isometry3<f64>,
        target: &ScanTarget,
        q_arm_init: &[f64],
        clearance: Option<&dyn ArmClearance>,
        rng: &mut impl Rng,
    ) -> Result<ArmSolution> {
        self.solve_filtered(world_from_base, target, q_arm_init, rng, |q, _| {
            Ok(Accept::from(clearance.is_none_or(|c| {
                c.is_clear(&self.world_from_root(world_from_base), q)
            })))
        })
    }

    /// Solves the arm IK for `target` from the measured base pose like [`solve`](Self::solve),
    /// preferring a solution that [`holds_under_sway`](Self::holds_under_sway) by `sway_m` and
    /// `sway_rad`: the IK attempts go on past clear solutions that do not, and the first of those
    /// is returned only when no attempt gives one that does. The flag says whether the returned
    /// solution holds.
    #[allow(clippy::too_many_arguments)]
    pub fn solve_holding(
        &self,
        world_from_base: &Isometry3<f64>,
        target: &ScanTarget,
        q_arm_init: &[f64],
        clearance: Option<&dyn ArmClearance>,
        sway_m: f64,
        sway_rad: f64,
        rng: &mut impl Rng,
    ) -> Result<(ArmSolution, bool)> {
        let world_from_root = self.world_from_root(world_from_base);
        let mut holds = false;
        let sol = self.solve_filtered(world_from_base, target, q_arm_init, rng, |q, rng| {
            if !clearance.is_none_or(|c| c.is_clear(&world_from_root, q)) {
                return Ok(Accept::No);
            }
            holds = self.holds_under_sway(world_from_base, target, q, sway_m, sway_rad, rng)?;
            Ok(if holds { Accept::Yes } else { Accept::Fallback })
        })?;
        Ok((sol, holds))
    }

    /// The IK attempts of [`solve`](Self::solve): returns the first converged solution `accept`
    /// takes, else the first it keeps as a fallback, else [`Error::Unreachable`].
    fn solve_filtered<R: Rng>(
        &self,
        world_from_base: &Isometry3<f64>,
        target: &ScanTarget,
        q_arm_init: &[f64],
        rng: &mut R,
        mut accept: impl FnMut(&[f64], &mut R) -> Result<Accept>,
    ) -> Result<ArmSolution> {
        let n = self.chain.len();
        if q_arm_init.len() != n {
            return Err(Error::DimensionMismatch {
                what: "q_arm_init",
                expected: n,
                got: q_arm_init.len(),
            });
        }
        let ik_target = self.ik_target(world_from_base, target);
        let one = IkSettings {
            max_restarts: 0,
            ..self.settings.ik
        };
        let (mut best_p, mut best_o) = (f64::INFINITY, f64::INFINITY);
        let mut blocked = 0;
        let mut fallback = None;
        for attempt in 0..self.settings.ik_attempts {
            let init: Vec<f64> = if attempt == 0 {
                q_arm_init.to_vec()
            } else {
                (0..n)
                    .map(|k| rng.gen_range(self.chain.lower_rad[k]..=self.chain.upper_rad[k]))
                    .collect()
            };
            let r = self.chain.solve(&ik_target, &init, None, &one, rng)?;
            if r.position_error_m + 0.3 * r.orientation_error_rad < best_p + 0.3 * best_o {
                best_p = r.position_error_m;
                best_o = r.orientation_error_rad;
            }
            if !r.success {
                continue;
            }
            let verdict = accept(&r.q, rng)?;
            let sol = ArmSolution {
                q_rad: r.q,
                position_error_m: r.position_error_m,
                orientation_error_rad: r.orientation_error_rad,
                attempts: attempt + 1,
            };
            match verdict {
                Accept::Yes => return Ok(sol),
                Accept::Fallback => {
                    fallback.get_or_insert(sol);
                }
                Accept::No => blocked += 1,
            }
        }
        if let Some(sol) = fallback {
            return Ok(sol);
        }
        Err(Error::Unreachable(Unreachable {
            target: target.id.clone(),
            position_error_m: best_p,
            orientation_error_rad: best_o,
            attempts: self.settings.ik_attempts,
            blocked,
        }))
    }

    /// Whether the min-jerk move `a -> b` keeps clear of the car, checked at
    /// `path_check_samples` points along it, with the arm's root at `world_from_root`.
    pub(crate) fn move_is_clear(
        &self,
        world_from_root: &Isometry3<f64>,
        a: &[f64],
        b: &[f64],
        clearance: &dyn ArmClearance,
    ) -> bool {
        let samples = self.settings.path_check_samples;
        (0..samples).all(|i| {
            let (s, _, _) = min_jerk(i as f64 / (samples - 1) as f64);
            let qi: Vec<f64> = a.iter().zip(b).map(|(x, y)| x + s * (y - x)).collect();
            clearance.is_clear(world_from_root, &qi)
        })
    }

    /// Duration of the minimum-jerk move from `a` to `b` at the arm's limits
    /// ([`Self::move_limits`]): the shortest that keeps every joint within `velocity_fraction` of
    /// its hardware velocity limit and within `accel_radps2`, and at least `min_move_s`, eq.
    /// (cons3).
    pub(crate) fn move_duration_s(&self, a: &[f64], b: &[f64]) -> f64 {
        min_jerk_duration_s(a, b, &self.move_limits)
    }

    /// The limits the arm's moves keep (chain order).
    pub(crate) fn move_limits(&self) -> &MoveLimits {
        &self.move_limits
    }

    /// Plans a scan: IK from the measured base pose (first attempt warm-started from the carry
    /// pose), accepted only if the scan pose and every one of `path_check_samples` configurations
    /// of the min-jerk move from `q_carry` keep clear; then the trajectory carry -> scan -> hold ->
    /// carry.
    pub fn plan(
        &self,
        world_from_base: &Isometry3<f64>,
        target: &ScanTarget,
        q_carry: &[f64],
        clearance: Option<&dyn ArmClearance>,
        rng: &mut impl Rng,
    ) -> Result<ArmTrajectory> {
        if !(target.dwell_s.is_finite() && target.dwell_s >= 0.0) {
            return Err(Error::Settings {
                field: "dwell_s",
                problem: format!(
                    "target `{}`: must be >= 0, got {}",
                    target.id, target.dwell_s
                ),
            });
        }
        let world_from_root = self.world_from_root(world_from_base);
        let sol = self.solve_filtered(world_from_base, target, q_carry, rng, |q, _| {
            let Some(c) = clearance else {
                return Ok(Accept::Yes);
            };
            Ok(Accept::from(self.move_is_clear(
                &world_from_root,
                q_carry,
                q,
                c,
            )))
        })?;
        Ok(ArmTrajectory {
            target: target.id.clone(),
            move_s: self.move_duration_s(q_carry, &sol.q_rad),
            q_carry_rad: q_carry.to_vec(),
            q_scan_rad: sol.q_rad,
            dwell_s: target.dwell_s,
        })
    }
}

/// A copy of `model` carrying a point mass `mass_kg` at `offset_in_frame_m` of `frame` (the
/// scanner on the hand), merged into the inertia of the frame's body, so that RNEA and the
/// static standing torques account for it.
pub fn with_payload(
    model: &Model,
    frame: &str,
    mass_kg: f64,
    offset_in_frame_m: Vector3<f64>,
) -> Result<Model> {
    if !(mass_kg.is_finite() && mass_kg >= 0.0 && offset_in_frame_m.iter().all(|x| x.is_finite())) {
        return Err(Error::Settings {
            field: "payload",
            problem: format!(
                "mass {mass_kg} kg and offset {offset_in_frame_m:?} must be finite, mass >= 0"
            ),
        });
    }
    let f = &model.frames[model.frame_id(frame)?];
    let point = robot::Inertia {
        mass_kg,
        com_in_body: f
            .body_from_frame
            .transform_point(&offset_in_frame_m.into())
            .coords,
        inertia_about_com: robot::math::Matrix3::zeros(),
    };
    let mut out = model.clone();
    let body = f.body;
    out.bodies[body].inertia = out.bodies[body].inertia.combined(&point);
    Ok(out)
}

/// Per-tick joint commands of the scanner arm: references from an [`ArmSample`], joint PD and the
/// inverse-dynamics feed-forward on the measured state.
#[derive(Clone, Debug)]
pub struct ArmCommander {
    model: Model,
    data: Data,
    joints: Vec<usize>,
    kp_nm_per_rad: f64,
    kd_nm_s_per_rad: f64,
    a: DVector<f64>,
}

impl ArmCommander {
    /// A commander for the arm joints `joints` (model indices, chain order) of `model` (use
    /// [`with_payload`] so the feed-forward carries the scanner) with the gains of `settings`.
    pub fn new(model: Model, joints: &[usize], settings: &ArmReachSettings) -> Result<Self> {
        settings.validate()?;
        if let Some(&bad) = joints.iter().find(|&&j| j >= model.n_joints()) {
            return Err(Error::DimensionMismatch {
                what: "arm joint index",
                expected: model.n_joints(),
                got: bad,
            });
        }
        Ok(Self {
            data: Data::new(&model),
            a: DVector::zeros(model.nv),
            joints: joints.to_vec(),
            kp_nm_per_rad: settings.kp_nm_per_rad,
            kd_nm_s_per_rad: settings.kd_nm_s_per_rad,
            model,
        })
    }

    /// Writes the arm joints' entries of `commands` (one per model joint): `q_ref`, `qd_ref` from
    /// `sample`, the PD gains, and `tau_ff = [M(q) a + h(q, v)]_arm` with `a` the sample's joint
    /// accelerations on the arm and zero elsewhere (RNEA on the measured `q`, `v`). Other joints'
    /// entries are left as they are.
    pub fn write_commands(
        &mut self,
        q: &[f64],
        v: &[f64],
        sample: &ArmSample,
        commands: &mut [JointCommand],
    ) -> Result<()> {
        let m = &self.model;
        if commands.len() != m.n_joints() {
            return Err(Error::DimensionMismatch {
                what: "commands",
                expected: m.n_joints(),
                got: commands.len(),
            });
        }
        if sample.q_rad.len() != self.joints.len() {
            return Err(Error::DimensionMismatch {
                what: "arm sample",
                expected: self.joints.len(),
                got: sample.q_rad.len(),
            });
        }
        self.a.fill(0.0);
        for (k, &j) in self.joints.iter().enumerate() {
            self.a[m.joints[j].idx_v] = sample.qdd_radps2[k];
        }
        let tau = robot::rnea(m, &mut self.data, q, v, self.a.as_slice())?;
        for (k, &j) in self.joints.iter().enumerate() {
            commands[j] = JointCommand {
                tau_ff_nm: tau[m.joints[j].idx_v],
                q_ref_rad: sample.q_rad[k],
                qd_ref_radps: sample.qd_radps[k],
                kp_nm_per_rad: self.kp_nm_per_rad,
                kd_nm_s_per_rad: self.kd_nm_s_per_rad,
            };
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
