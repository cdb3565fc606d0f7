//! Numeric inverse kinematics for the chain between two frames.
//!
//! Damped least squares (Wampler 1986; Buss, "Introduction to inverse kinematics with Jacobian
//! transpose, pseudoinverse and damped least squares methods", 2004):
//! `dq = J^T (J J^T + lambda^2 I)^-1 e`, joint limits by clamping after each step, random restarts
//! from a caller-seeded RNG. Everything on the hot path is fixed-size, so one attempt costs a few
//! microseconds and the planner can call it 10^5 times per target.

use crate::configuration::finite_limits;
use crate::error::Error;
use crate::math::{Isometry3, Matrix3, Matrix6, Unit, UnitQuaternion, Vector3, Vector6};
use crate::model::Model;
use rand::Rng;

/// Solver settings. Defaults reach 0.1 mm / 1 mrad on the Kuavo arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSettings {
    /// Iterations per attempt. Default 80.
    pub max_iterations: usize,
    /// Attempts after the first (each from a random seed within limits). Default 20.
    pub max_restarts: usize,
    /// Damping `lambda` of the least-squares step (m-equivalent). Default 1e-2.
    pub damping: f64,
    /// Largest joint change in one iteration, rad. Default 0.4.
    pub max_step_rad: f64,
    /// Success when the position error is below this, m. Default 1e-4.
    pub position_tolerance_m: f64,
    /// Success when the orientation error is below this, rad. Default 1e-3.
    pub orientation_tolerance_rad: f64,
    /// Weight of orientation rows against position rows, m/rad. Default 0.3.
    pub orientation_weight_m: f64,
}

impl Default for IkSettings {
    fn default() -> Self {
        Self {
            max_iterations: 80,
            max_restarts: 20,
            damping: 1e-2,
            max_step_rad: 0.4,
            position_tolerance_m: 1e-4,
            orientation_tolerance_rad: 1e-3,
            orientation_weight_m: 0.3,
        }
    }
}

/// What the tip's orientation must be.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OrientationTarget {
    /// The whole orientation of the tip frame, in root coordinates.
    Full(UnitQuaternion<f64>),
    /// Only one axis of the tip (given in tip coordinates) must point along `direction_in_root`; the
    /// rotation about it is free (a scanner whose roll about its optical axis does not matter).
    Axis {
        /// Axis in the tip frame.
        axis_in_tip: Unit<Vector3<f64>>,
        /// Direction it must take, root frame.
        direction_in_root: Unit<Vector3<f64>>,
    },
    /// Position only.
    Free,
}

/// A pose to reach, in the chain's root frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkTarget {
    /// Tip position in root coordinates, m.
    pub position_in_root: Vector3<f64>,
    /// Orientation requirement.
    pub orientation: OrientationTarget,
}

impl IkTarget {
    /// Full-pose target from a root-frame pose.
    pub fn pose(root_from_tip: &Isometry3<f64>) -> Self {
        Self {
            position_in_root: root_from_tip.translation.vector,
            orientation: OrientationTarget::Full(root_from_tip.rotation),
        }
    }
}

/// Outcome of one solve.
#[derive(Clone, Debug, PartialEq)]
pub struct IkResult {
    /// Chain joint angles (chain order, see [`IkChain::joints`]), the best found.
    pub q: Vec<f64>,
    /// Whether both tolerances were met.
    pub success: bool,
    /// Final position error, m.
    pub position_error_m: f64,
    /// Final orientation error, rad.
    pub orientation_error_rad: f64,
    /// Iterations used in all attempts.
    pub iterations: usize,
    /// Attempts used (1 = the initial guess succeeded or restarts were off).
    pub attempts: usize,
}

impl IkResult {
    /// Weighted error `position_error_m + orientation_weight_m * orientation_error_rad`, m: the
    /// cost by which [`IkChain::solve`] ranks its attempts.
    pub fn weighted_error_m(&self, orientation_weight_m: f64) -> f64 {
        self.position_error_m + orientation_weight_m * self.orientation_error_rad
    }
}

/// A joint this close to one of its limits counts as on it, rad: the solver clamps a joint onto
/// its limit exactly, so only rounding separates a clamped joint from the limit.
pub const ON_LIMIT_TOLERANCE_RAD: f64 = 1e-9;

/// Outcome of [`IkChain::solve_with_limit_retry`]: the free solve and, when it ran, the retry
/// with the joints on a limit held there.
#[derive(Clone, Debug, PartialEq)]
pub struct LimitRetryResult {
    /// The solve from `q_init` with every joint free.
    pub free: IkResult,
    /// The solve from `q_init` with the joints that sit on a limit locked there: run only when
    /// the free solve failed and at least one joint of `q_init` is on a limit.
    pub held: Option<IkResult>,
    /// Orientation weight of the settings both solves used, m/rad.
    orientation_weight_m: f64,
}

impl LimitRetryResult {
    /// Whether either solve met both tolerances.
    pub fn success(&self) -> bool {
        self.free.success || self.held.as_ref().is_some_and(|h| h.success)
    }

    /// Number of solves run (1, or 2 with the limit-held retry).
    pub fn solves(&self) -> usize {
        1 + usize::from(self.held.is_some())
    }

    /// Iterations of both solves together.
    pub fn iterations(&self) -> usize {
        self.free.iterations + self.held.as_ref().map_or(0, |h| h.iterations)
    }

    /// The better of the two results: the free one when it succeeded or no retry ran; else the
    /// held one when it succeeded or has the lower weighted error
    /// ([`IkResult::weighted_error_m`] at the solves' orientation weight); else the free one.
    pub fn into_best(self) -> IkResult {
        let w = self.orientation_weight_m;
        match self.held {
            Some(h)
                if !self.free.success
                    && (h.success || h.weighted_error_m(w) < self.free.weighted_error_m(w)) =>
            {
                h
            }
            _ => self.free,
        }
    }
}

/// Base displacements for a sway check, in the base frame, in this order: `+x, -x, +y, -y` by
/// `horizontal_m`, `+z, -z` by `vertical_m`, then turns about `+z` by `+yaw_rad` and `-yaw_rad`.
/// A kind whose amount is not positive (zero, negative or NaN) contributes no displacement, so
/// the list has 0 to 8 entries. Apply one as `world_from_base * offset`.
pub fn sway_offsets(horizontal_m: f64, vertical_m: f64, yaw_rad: f64) -> Vec<Isometry3<f64>> {
    let mut offsets = Vec::with_capacity(8);
    if horizontal_m > 0.0 {
        let m = horizontal_m;
        for (dx, dy) in [(m, 0.0), (-m, 0.0), (0.0, m), (0.0, -m)] {
            offsets.push(Isometry3::translation(dx, dy, 0.0));
        }
    }
    if vertical_m > 0.0 {
        for dz in [vertical_m, -vertical_m] {
            offsets.push(Isometry3::translation(0.0, 0.0, dz));
        }
    }
    if yaw_rad > 0.0 {
        for yaw in [yaw_rad, -yaw_rad] {
            offsets.push(Isometry3::rotation(Vector3::z() * yaw));
        }
    }
    offsets
}

#[derive(Clone, Copy, Debug)]
pub(crate) enum Element {
    Fixed(Isometry3<f64>),
    /// Rotation by `sign * q[var]` about `axis` at the current frame origin.
    Joint {
        var: usize,
        axis: Unit<Vector3<f64>>,
        sign: f64,
    },
}

/// The kinematic chain between a root frame and a tip frame, ready for fast FK and IK.
///
/// The chain may go up the tree and down again (for example from one foot to a hand); its
/// variables are the joints on that path, in path order.
#[derive(Clone, Debug)]
pub struct IkChain {
    elements: Vec<Element>,
    /// Model joint index of each chain variable.
    pub joints: Vec<usize>,
    /// Lower limit of each chain variable, rad.
    pub lower_rad: Vec<f64>,
    /// Upper limit of each chain variable, rad.
    pub upper_rad: Vec<f64>,
}

impl IkChain {
    /// Builds the chain from frame `root` to frame `tip`.
    pub fn new(model: &Model, root: &str, tip: &str) -> Result<Self, Error> {
        let fr = &model.frames[model.frame_id(root)?];
        let ft = &model.frames[model.frame_id(tip)?];
        let up = &model.support[fr.body];
        let down = &model.support[ft.body];
        let mut common = 0;
        while common + 1 < up.len().min(down.len()) && up[common + 1] == down[common + 1] {
            common += 1;
        }
        let mut elements = vec![Element::Fixed(fr.body_from_frame.inverse())];
        let mut joints = Vec::new();
        // Up from the root frame's body to the common ancestor.
        for &b in up[common + 1..].iter().rev() {
            let j = model.bodies[b].joint.expect("joint");
            joints.push(j);
            elements.push(Element::Joint {
                var: joints.len() - 1,
                axis: model.joints[j].axis,
                sign: -1.0,
            });
            elements.push(Element::Fixed(model.bodies[b].parent_from_joint.inverse()));
        }
        // Down to the tip frame's body.
        for &b in &down[common + 1..] {
            let j = model.bodies[b].joint.expect("joint");
            joints.push(j);
            elements.push(Element::Fixed(model.bodies[b].parent_from_joint));
            elements.push(Element::Joint {
                var: joints.len() - 1,
                axis: model.joints[j].axis,
                sign: 1.0,
            });
        }
        elements.push(Element::Fixed(ft.body_from_frame));
        // Merge consecutive fixed transforms.
        let mut merged: Vec<Element> = Vec::new();
        for e in elements {
            match (merged.last_mut(), e) {
                (Some(Element::Fixed(a)), Element::Fixed(b)) => *a *= b,
                _ => merged.push(e),
            }
        }
        let (lower_rad, upper_rad) = joints
            .iter()
            .map(|&j| finite_limits(model.joints[j].lower_rad, model.joints[j].upper_rad))
            .unzip();
        Ok(Self {
            elements: merged,
            joints,
            lower_rad,
            upper_rad,
        })
    }

    /// The chain's fixed transforms and joint rotations, root to tip.
    pub(crate) fn elements(&self) -> &[Element] {
        &self.elements
    }

    /// The elements, for tests that build chains of other geometry.
    #[cfg(test)]
    pub(crate) fn elements_mut(&mut self) -> &mut Vec<Element> {
        &mut self.elements
    }

    /// Number of chain variables.
    pub fn len(&self) -> usize {
        self.joints.len()
    }

    /// Whether the chain has no joint (root and tip on the same body).
    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    /// Pose of the tip in the root frame for chain angles `q`.
    pub fn forward(&self, q: &[f64]) -> Isometry3<f64> {
        let mut t = Isometry3::identity();
        for e in &self.elements {
            match *e {
                Element::Fixed(x) => t *= x,
                Element::Joint { var, axis, sign } => {
                    t.rotation *= UnitQuaternion::from_axis_angle(&axis, sign * q[var]);
                }
            }
        }
        t
    }

    /// Tip pose and the root-frame Jacobian columns (linear first), one per variable.
    fn forward_with_jacobian(&self, q: &[f64], cols: &mut [Vector6<f64>]) -> Isometry3<f64> {
        let mut t = Isometry3::identity();
        let mut origins: [(Vector3<f64>, Vector3<f64>); 32] =
            [(Vector3::zeros(), Vector3::zeros()); 32];
        for e in &self.elements {
            match *e {
                Element::Fixed(x) => t *= x,
                Element::Joint { var, axis, sign } => {
                    origins[var] = (t.translation.vector, t.rotation * axis.into_inner() * sign);
                    t.rotation *= UnitQuaternion::from_axis_angle(&axis, sign * q[var]);
                }
            }
        }
        let p = t.translation.vector;
        for (k, col) in cols.iter_mut().enumerate() {
            let (o, z) = origins[k];
            let l = z.cross(&(p - o));
            *col = Vector6::new(l.x, l.y, l.z, z.x, z.y, z.z);
        }
        t
    }

    /// Errors `(position_m, orientation_rad)` of tip pose `t` against `target`.
    pub fn pose_error(t: &Isometry3<f64>, target: &IkTarget) -> (f64, f64) {
        let (e, _) = error_vector(t, target);
        (
            Vector3::new(e[0], e[1], e[2]).norm(),
            Vector3::new(e[3], e[4], e[5]).norm(),
        )
    }

    /// Solves for `target` from `q_init` (chain order). Variables with `locked[k] = true` keep their
    /// initial value. After a failed attempt, restarts from random angles drawn from `rng`.
    pub fn solve(
        &self,
        target: &IkTarget,
        q_init: &[f64],
        locked: Option<&[bool]>,
        settings: &IkSettings,
        rng: &mut impl Rng,
    ) -> Result<IkResult, Error> {
        let n = self.len();
        if q_init.len() != n {
            return Err(Error::DimensionMismatch {
                what: "q_init",
                expected: n,
                got: q_init.len(),
            });
        }
        if n > 32 {
            return Err(Error::DimensionMismatch {
                what: "chain length (at most 32)",
                expected: 32,
                got: n,
            });
        }
        if let Some(l) = locked
            && l.len() != n
        {
            return Err(Error::DimensionMismatch {
                what: "locked",
                expected: n,
                got: l.len(),
            });
        }
        let is_locked = |k: usize| locked.is_some_and(|l| l[k]);
        let mut best: Option<IkResult> = None;
        let mut q = q_init.to_vec();
        for (k, qk) in q.iter_mut().enumerate() {
            if !is_locked(k) {
                *qk = qk.clamp(self.lower_rad[k], self.upper_rad[k]);
            }
        }
        let mut cols = vec![Vector6::zeros(); n];
        let mut total_iters = 0;
        let mut attempts = 0;
        for attempt in 0..=settings.max_restarts {
            attempts = attempt + 1;
            if attempt > 0 {
                for (k, qk) in q.iter_mut().enumerate() {
                    if !is_locked(k) {
                        *qk = rng.gen_range(self.lower_rad[k]..=self.upper_rad[k]);
                    }
                }
            }
            let (ok, pe, oe, iters) = self.descend(target, &mut q, &is_locked, settings, &mut cols);
            total_iters += iters;
            let better = best.as_ref().is_none_or(|b| {
                pe + settings.orientation_weight_m * oe
                    < b.position_error_m + settings.orientation_weight_m * b.orientation_error_rad
            });
            if better || ok {
                best = Some(IkResult {
                    q: q.clone(),
                    success: ok,
                    position_error_m: pe,
                    orientation_error_rad: oe,
                    iterations: 0,
                    attempts: 0,
                });
            }
            if ok {
                break;
            }
        }
        let mut best = best.expect("at least one attempt");
        best.iterations = total_iters;
        best.attempts = attempts;
        Ok(best)
    }

    /// Solves for `target` from `q_init` like [`solve`](Self::solve) and, when that fails and some
    /// joints of `q_init` are within `limit_tolerance_rad` of a limit, once more from `q_init`
    /// with those joints locked. Joints on a limit stall the clamped least-squares step whenever
    /// the correction pushes them outwards (the step is computed as if they moved, then
    /// clamped); held there, the other joints make the whole correction. Both results are
    /// returned ([`LimitRetryResult::into_best`] picks one). Use [`ON_LIMIT_TOLERANCE_RAD`] as
    /// the tolerance unless a caller needs another.
    pub fn solve_with_limit_retry(
        &self,
        target: &IkTarget,
        q_init: &[f64],
        limit_tolerance_rad: f64,
        settings: &IkSettings,
        rng: &mut impl Rng,
    ) -> Result<LimitRetryResult, Error> {
        let free = self.solve(target, q_init, None, settings, rng)?;
        let mut held = None;
        if !free.success {
            let on_limit: Vec<bool> = q_init
                .iter()
                .zip(self.lower_rad.iter().zip(&self.upper_rad))
                .map(|(&q, (&lo, &hi))| {
                    q <= lo + limit_tolerance_rad || q >= hi - limit_tolerance_rad
                })
                .collect();
            if on_limit.contains(&true) {
                held = Some(self.solve(target, q_init, Some(&on_limit), settings, rng)?);
            }
        }
        Ok(LimitRetryResult {
            free,
            held,
            orientation_weight_m: settings.orientation_weight_m,
        })
    }

    fn descend(
        &self,
        target: &IkTarget,
        q: &mut [f64],
        is_locked: &dyn Fn(usize) -> bool,
        s: &IkSettings,
        cols: &mut [Vector6<f64>],
    ) -> (bool, f64, f64, usize) {
        let w = s.orientation_weight_m;
        for it in 0..s.max_iterations {
            let t = self.forward_with_jacobian(q, cols);
            let (e, proj) = error_vector(&t, target);
            let pe = Vector3::new(e[0], e[1], e[2]).norm();
            let oe = Vector3::new(e[3], e[4], e[5]).norm();
            if pe <= s.position_tolerance_m && oe <= s.orientation_tolerance_rad {
                return (true, pe, oe, it);
            }
            // Weighted rows: position in m, orientation scaled by w (m/rad).
            let ew = Vector6::new(e[0], e[1], e[2], w * e[3], w * e[4], w * e[5]);
            let mut jjt = Matrix6::zeros();
            for (k, c) in cols.iter_mut().enumerate() {
                if is_locked(k) {
                    *c = Vector6::zeros();
                    continue;
                }
                let a = proj * Vector3::new(c[3], c[4], c[5]) * w;
                c[3] = a.x;
                c[4] = a.y;
                c[5] = a.z;
                jjt += *c * c.transpose();
            }
            let lambda2 = s.damping * s.damping;
            for d in 0..6 {
                jjt[(d, d)] += lambda2;
            }
            let Some(chol) = jjt.cholesky() else {
                break;
            };
            let y = chol.solve(&ew);
            let mut max_dq: f64 = 0.0;
            for c in cols.iter() {
                max_dq = max_dq.max(c.dot(&y).abs());
            }
            let scale = if max_dq > s.max_step_rad {
                s.max_step_rad / max_dq
            } else {
                1.0
            };
            for (k, c) in cols.iter().enumerate() {
                if !is_locked(k) {
                    q[k] = (q[k] + scale * c.dot(&y)).clamp(self.lower_rad[k], self.upper_rad[k]);
                }
            }
        }
        let t = self.forward(q);
        let (e, _) = error_vector(&t, target);
        let pe = Vector3::new(e[0], e[1], e[2]).norm();
        let oe = Vector3::new(e[3], e[4], e[5]).norm();
        let ok = pe <= s.position_tolerance_m && oe <= s.orientation_tolerance_rad;
        (ok, pe, oe, s.max_iterations)
    }
}

/// Error `[dp; dtheta]` (root frame) and the projector applied to the angular Jacobian rows.
fn error_vector(t: &Isometry3<f64>, target: &IkTarget) -> (Vector6<f64>, Matrix3<f64>) {
    let dp = target.position_in_root - t.translation.vector;
    let (dw, proj) = match target.orientation {
        OrientationTarget::Full(r) => (
            (r * t.rotation.inverse()).scaled_axis(),
            Matrix3::identity(),
        ),
        OrientationTarget::Axis {
            axis_in_tip,
            direction_in_root,
        } => {
            let a = t.rotation * axis_in_tip.into_inner();
            let d = direction_in_root.into_inner();
            let c = a.cross(&d);
            let s = c.norm();
            let angle = s.atan2(a.dot(&d));
            let dw = if s > 1e-12 {
                c * (angle / s)
            } else if a.dot(&d) < 0.0 {
                // Opposite: any perpendicular axis.
                let p = if a.x.abs() < 0.9 {
                    Vector3::x()
                } else {
                    Vector3::y()
                };
                a.cross(&p).normalize() * std::f64::consts::PI
            } else {
                Vector3::zeros()
            };
            (dw, Matrix3::identity() - a * a.transpose())
        }
        OrientationTarget::Free => (Vector3::zeros(), Matrix3::zeros()),
    };
    (Vector6::new(dp.x, dp.y, dp.z, dw.x, dw.y, dw.z), proj)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn right_arm() -> IkChain {
        let m = crate::kuavo_4pro().unwrap();
        IkChain::new(&m, "base_link", "zarm_r7_end_effector").unwrap()
    }

    /// One warm attempt, as the sway checks make it.
    fn warm() -> IkSettings {
        IkSettings {
            max_restarts: 0,
            ..IkSettings::default()
        }
    }

    #[test]
    fn a_joint_on_its_limit_stalls_the_free_re_solve_and_the_held_retry_converges() {
        let chain = right_arm();
        // The wrist yaw on its lower limit; the base 5 mm back, so the correction pushes the
        // wrist yaw outwards and the clamped step stalls.
        let q = [-0.6, -0.4, 0.2, -1.0, 0.3, 0.1, chain.lower_rad[6]];
        let moved = Isometry3::translation(-0.005, 0.0, 0.0);
        let target = IkTarget::pose(&(moved.inverse() * chain.forward(&q)));
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let r = chain
            .solve_with_limit_retry(&target, &q, ON_LIMIT_TOLERANCE_RAD, &warm(), &mut rng)
            .unwrap();
        assert!(!r.free.success, "{:?}", r.free);
        assert!(r.free.position_error_m > 1e-3, "{:?}", r.free);
        let held = r.held.clone().expect("a joint is on its limit");
        assert!(held.success, "{held:?}");
        assert_eq!(held.q[6], chain.lower_rad[6]);
        assert!(r.success());
        assert_eq!(r.solves(), 2);
        assert_eq!(r.iterations(), r.free.iterations + held.iterations);
        // The plain solve from the same start is the free result: the retry is what converges.
        let plain = chain.solve(&target, &q, None, &warm(), &mut rng).unwrap();
        assert_eq!(plain, r.free);
        assert_eq!(r.into_best(), held);
    }

    #[test]
    fn no_retry_when_the_free_solve_converges_or_no_joint_is_on_a_limit() {
        let chain = right_arm();
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        // Converges from its own angles: one solve.
        let q = [-0.6, -0.4, 0.2, -1.0, 0.3, 0.1, chain.lower_rad[6]];
        let here = IkTarget::pose(&chain.forward(&q));
        let r = chain
            .solve_with_limit_retry(&here, &q, ON_LIMIT_TOLERANCE_RAD, &warm(), &mut rng)
            .unwrap();
        assert!(r.free.success && r.held.is_none() && r.solves() == 1);
        // Out of reach with every joint inside its limits: the free result, no retry.
        let inner = [-0.6, -0.4, 0.2, -1.0, 0.3, 0.1, 0.2];
        let far = IkTarget::pose(&Isometry3::translation(2.0, 0.0, 0.0));
        let r = chain
            .solve_with_limit_retry(&far, &inner, ON_LIMIT_TOLERANCE_RAD, &warm(), &mut rng)
            .unwrap();
        assert!(!r.success() && r.held.is_none());
        assert_eq!(r.clone().into_best(), r.free);
        // Out of reach with a joint on a limit: both fail, the lower weighted error is kept.
        let r = chain
            .solve_with_limit_retry(&far, &q, ON_LIMIT_TOLERANCE_RAD, &warm(), &mut rng)
            .unwrap();
        let held = r.held.clone().expect("retried");
        assert!(!r.success());
        let w = warm().orientation_weight_m;
        let lower = if held.weighted_error_m(w) < r.free.weighted_error_m(w) {
            held
        } else {
            r.free.clone()
        };
        assert_eq!(r.into_best(), lower);
        // A wrongly sized start is refused.
        assert!(matches!(
            chain.solve_with_limit_retry(&far, &q[..6], ON_LIMIT_TOLERANCE_RAD, &warm(), &mut rng),
            Err(Error::DimensionMismatch { .. })
        ));
    }

    #[test]
    fn sway_offsets_come_in_a_fixed_order_and_skip_kinds_without_an_amount() {
        let all = sway_offsets(0.01, 0.02, 0.03);
        let t: Vec<[f64; 3]> = all.iter().map(|o| o.translation.vector.into()).collect();
        let yaw: Vec<f64> = all.iter().map(|o| o.rotation.scaled_axis().z).collect();
        assert_eq!(
            &t[..6],
            &[
                [0.01, 0.0, 0.0],
                [-0.01, 0.0, 0.0],
                [0.0, 0.01, 0.0],
                [0.0, -0.01, 0.0],
                [0.0, 0.0, 0.02],
                [0.0, 0.0, -0.02],
            ]
        );
        assert!(all[..6].iter().all(|o| o.rotation.angle() == 0.0));
        assert!(t[6..].iter().all(|v| *v == [0.0; 3]));
        assert!((yaw[6] - 0.03).abs() < 1e-15 && (yaw[7] + 0.03).abs() < 1e-15);
        assert_eq!(sway_offsets(0.01, 0.0, 0.03).len(), 6);
        assert_eq!(sway_offsets(0.0, 0.0, 0.03), all[6..].to_vec());
        assert_eq!(sway_offsets(0.01, 0.0, -1.0), all[..4].to_vec());
        assert!(sway_offsets(0.0, f64::NAN, 0.0).is_empty());
    }
}
