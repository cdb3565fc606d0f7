//! Closed-form inverse kinematics of a 7-joint arm with a spherical shoulder (its first three
//! axes meet in one point) and a fifth axis that passes through the sixth joint's origin, as the
//! Kuavo 4Pro arm has: with the last joint's angle as the free parameter, every solution of a
//! full tip pose comes out of two planar-angle equations and two Paden-Kahan subproblems (Murray,
//! Li and Sastry, "A Mathematical Introduction to Robotic Manipulation", 1994, section 3.3).
//!
//! Given the last angle, the sixth joint's origin and frame follow from the tip pose. Its
//! distance from the shoulder depends on the elbow angle alone (one equation
//! `A cos q4 + B sin q4 = C`); the swivel of the arm about the shoulder-to-wrist line is then
//! fixed by the fifth axis having to meet the sixth axis at their constant angle (a second such
//! equation); the shoulder's three angles and the wrist's two follow. Up to eight solutions per
//! last angle (two elbows, two swivels, two shoulder branches); those within the joint limits are
//! returned. Sampling the last angle over its range covers the arm's one-dimensional self-motion.

use crate::ik::{Element, IkChain};
use crate::math::{Isometry3, Matrix3, Point3, Rotation3, Unit, Vector3, skew};
use std::f64::consts::{PI, TAU};

/// Lengths below this are zero when the chain's structure is checked, m.
const STRUCTURE_TOLERANCE_M: f64 = 1e-9;
/// A trigonometric equation `A cos x + B sin x = C` with `hypot(A, B)` below this is degenerate.
const DEGENERATE: f64 = 1e-12;

/// The closed-form solver of an [`IkChain`] with the structure above.
#[derive(Clone, Debug)]
pub struct AnalyticArm {
    /// Fixed transforms between the joints: `f[0]` root to joint 1, `f[k]` joint k to joint
    /// k + 1, `f[7]` joint 7 to the tip.
    f: [Isometry3<f64>; 8],
    /// The rotations of `f`.
    fr: [FixedRotation; 8],
    /// Joint axes in their joint frames, the chain's sign folded in (unit).
    axis: [Vector3<f64>; 7],
    lower_rad: [f64; 7],
    upper_rad: [f64; 7],
    /// `f[0]^-1` and `f[7]^-1`.
    root_inv: Isometry3<f64>,
    tip_inv: Isometry3<f64>,
    /// Elbow-to-wrist offset in the elbow's frame: `f4.t + f4.R f5.t`.
    w: Vector3<f64>,
    /// The elbow equation's constants: `|v(q4)|^2 = k0 + a cos q4 + b sin q4`.
    elbow_k0: f64,
    elbow_a: f64,
    elbow_b: f64,
    /// Axis 2 in joint 1's frame (`f1.R a2`), and axis 3 seen from joint 1 (`f1.R f2.R a3`).
    axis2_in_1: Vector3<f64>,
    axis3_in_1: Vector3<f64>,
    /// `a5 . (f5.R a6)`: the fixed angle between the fifth and sixth axes.
    wrist_cos: f64,
    /// `f5.R a6`.
    axis6_in_5: Vector3<f64>,
    /// `f6.R^T f6.t`, `f6.R^T a6` and `f6.R^T x6`: the vectors `R_Q` is applied to.
    t6_in_6: Vector3<f64>,
    a6_in_6: Vector3<f64>,
    x6_in_6: Vector3<f64>,
    /// `f4.R a5`.
    a5_in_4: Vector3<f64>,
    /// Fixed unit normals of the third and sixth axes.
    x3: Vector3<f64>,
    x6: Vector3<f64>,
    /// The range of the shoulder-to-wrist distance `|v(q4)|` over the elbow's limits, m.
    wrist_distance_m: (f64, f64),
}

/// A fixed rotation between two joints, kept apart when it is the identity (the Kuavo arm's
/// joint frames are all parallel, and a product with the identity is only work).
#[derive(Clone, Copy, Debug)]
enum FixedRotation {
    Identity,
    Matrix(Matrix3<f64>),
}

impl FixedRotation {
    fn of(x: &Isometry3<f64>) -> Self {
        let m = x.rotation.to_rotation_matrix().into_inner();
        if m == Matrix3::identity() {
            Self::Identity
        } else {
            Self::Matrix(m)
        }
    }

    fn apply(&self, v: &Vector3<f64>) -> Vector3<f64> {
        match self {
            Self::Identity => *v,
            Self::Matrix(m) => m * v,
        }
    }

    fn apply_inverse(&self, v: &Vector3<f64>) -> Vector3<f64> {
        match self {
            Self::Identity => *v,
            Self::Matrix(m) => m.tr_mul(v),
        }
    }
}

/// An angle as its cosine and sine.
#[derive(Clone, Copy, Debug)]
struct Turn {
    c: f64,
    s: f64,
}

impl Turn {
    fn angle(self) -> f64 {
        self.s.atan2(self.c)
    }

    /// `x` turned by this angle about the unit axis `a` (Rodrigues).
    fn apply(self, a: &Vector3<f64>, x: &Vector3<f64>) -> Vector3<f64> {
        x * self.c + a.cross(x) * self.s + a * (a.dot(x) * (1.0 - self.c))
    }

    /// `x` turned back by this angle about the unit axis `a`.
    fn apply_inverse(self, a: &Vector3<f64>, x: &Vector3<f64>) -> Vector3<f64> {
        x * self.c - a.cross(x) * self.s + a * (a.dot(x) * (1.0 - self.c))
    }
}

/// The angle that turns `u` into `v` about the unit axis `w` (Paden-Kahan subproblem 1, both
/// projected on the plane normal to `w`); `None` when either projection vanishes.
fn turn_between(w: &Vector3<f64>, u: &Vector3<f64>, v: &Vector3<f64>) -> Option<Turn> {
    let up = u - w * w.dot(u);
    let vp = v - w * w.dot(v);
    let (c, s) = (up.dot(&vp), w.dot(&up.cross(&vp)));
    let r = (c * c + s * s).sqrt();
    (r > 1e-15).then(|| Turn { c: c / r, s: s / r })
}

/// The solutions `x` of `a cos x + b sin x = c` (none, one or two).
fn cos_sin_roots(a: f64, b: f64, c: f64) -> ([Turn; 2], usize) {
    let none = [Turn { c: 1.0, s: 0.0 }; 2];
    let r = (a * a + b * b).sqrt();
    if r < DEGENERATE || c.abs() > r * (1.0 + 1e-12) {
        return (none, 0);
    }
    let (cb, sb) = (a / r, b / r);
    let cd = (c / r).clamp(-1.0, 1.0);
    let sd = (1.0 - cd * cd).max(0.0).sqrt();
    let plus = Turn {
        c: cb * cd - sb * sd,
        s: sb * cd + cb * sd,
    };
    let minus = Turn {
        c: cb * cd + sb * sd,
        s: sb * cd - cb * sd,
    };
    if sd < 1e-12 {
        ([plus, plus], 1)
    } else {
        ([plus, minus], 2)
    }
}

/// Rotation by `angle` about the unit axis `a`.
fn rot(a: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    Rotation3::from_axis_angle(&Unit::new_unchecked(*a), angle).into_inner()
}

/// A rotation matrix taking unit `u` onto unit `v`.
fn rotation_onto(u: &Vector3<f64>, v: &Vector3<f64>) -> Matrix3<f64> {
    let c = u.cross(v);
    let d = u.dot(v);
    if d > -1.0 + 1e-9 {
        // I + [c]x + [c]x^2 / (1 + d).
        let k = skew(&c);
        Matrix3::identity() + k + k * k / (1.0 + d)
    } else {
        rot(&perpendicular(u), PI)
    }
}

impl AnalyticArm {
    /// The solver of `chain`, or `None` when the chain does not have the structure (seven
    /// joints, the first three axes through one point, the fifth axis through the sixth joint's
    /// origin, a non-degenerate elbow and shoulder).
    pub fn new(chain: &IkChain) -> Option<Self> {
        if chain.len() != 7 {
            return None;
        }
        let mut f = [Isometry3::identity(); 8];
        let mut axis = [Vector3::zeros(); 7];
        let mut next = 0;
        for e in chain.elements() {
            match *e {
                Element::Fixed(x) => f[next] *= x,
                Element::Joint { var, axis: a, sign } => {
                    if var != next {
                        return None;
                    }
                    axis[var] = a.into_inner() * sign;
                    next += 1;
                }
            }
        }
        if next != 7 {
            return None;
        }
        let zero = |v: &Vector3<f64>| v.norm() < STRUCTURE_TOLERANCE_M;
        if !zero(&f[1].translation.vector)
            || !zero(&f[2].translation.vector)
            || !zero(&axis[4].cross(&f[5].translation.vector))
        {
            return None;
        }
        let r = |k: usize| f[k].rotation.to_rotation_matrix().into_inner();
        let w = f[4].translation.vector + r(4) * f[5].translation.vector;
        let t3 = f[3].translation.vector;
        let s = r(3).transpose() * t3;
        let a4 = axis[3];
        let along = s.dot(&a4) * a4.dot(&w);
        let elbow_a = 2.0 * (s.dot(&w) - along);
        let elbow_b = 2.0 * s.dot(&a4.cross(&w));
        if elbow_a.hypot(elbow_b) < 1e-9 {
            return None;
        }
        let axis2_in_1 = r(1) * axis[1];
        let axis3_in_1 = r(1) * r(2) * axis[2];
        if axis[0].cross(&axis2_in_1).norm() < 1e-6 {
            return None;
        }
        let axis6_in_5 = r(5) * axis[5];
        let mut lower_rad = [0.0; 7];
        let mut upper_rad = [0.0; 7];
        lower_rad.copy_from_slice(&chain.lower_rad);
        upper_rad.copy_from_slice(&chain.upper_rad);
        let k0 = t3.norm_squared() + w.norm_squared() + 2.0 * along;
        let wrist_distance_m = elbow_range(k0, elbow_a, elbow_b, lower_rad[3], upper_rad[3]);
        let (x3, x6) = (perpendicular(&axis[2]), perpendicular(&axis[5]));
        let r6t = r(6).transpose();
        Some(Self {
            fr: f.map(|x| FixedRotation::of(&x)),
            root_inv: f[0].inverse(),
            tip_inv: f[7].inverse(),
            w,
            elbow_k0: k0,
            wrist_distance_m,
            t6_in_6: r6t * f[6].translation.vector,
            a6_in_6: r6t * axis[5],
            x6_in_6: r6t * x6,
            a5_in_4: r(4) * axis[4],
            x3,
            x6,
            elbow_a,
            elbow_b,
            axis2_in_1,
            axis3_in_1,
            wrist_cos: axis[4].dot(&axis6_in_5),
            axis6_in_5,
            f,
            axis,
            lower_rad,
            upper_rad,
        })
    }

    /// The origin of the last joint for a tip at `root_from_tip`, in the frame of the first
    /// joint (whose origin is the shoulder), m.
    fn last_origin(&self, root_from_tip: &Isometry3<f64>) -> Vector3<f64> {
        (self.root_inv * root_from_tip * self.tip_inv)
            .translation
            .vector
    }

    /// Whether the tip pose `root_from_tip` passes the reach test: the sixth joint's origin
    /// lies within `|f6.t|` of the last joint's (fixed by the pose) and must lie at a distance
    /// from the shoulder that the elbow's limits allow. False means no solution at any last
    /// angle; true does not promise one.
    pub fn may_reach(&self, root_from_tip: &Isometry3<f64>) -> bool {
        let d = self.last_origin(root_from_tip).norm();
        let r = self.f[6].translation.vector.norm();
        let (lo, hi) = self.wrist_distance_m;
        d + r >= lo - STRUCTURE_TOLERANCE_M && d - r <= hi + STRUCTURE_TOLERANCE_M
    }

    /// The largest distance from the shoulder to the last joint's origin at which a pose can be
    /// reached, m (the radius of the reach test's outer sphere).
    pub fn last_origin_reach_m(&self) -> f64 {
        self.wrist_distance_m.1 + self.f[6].translation.vector.norm()
    }

    /// The shoulder (the first joint's origin) in the chain's root frame.
    pub fn shoulder_in_root(&self) -> Vector3<f64> {
        self.f[0].translation.vector
    }

    /// The last joint's origin in the tip frame.
    pub fn last_origin_in_tip(&self) -> Point3<f64> {
        Point3::from(self.tip_inv.translation.vector)
    }

    /// Lower limit of the last joint, rad.
    pub fn last_lower_rad(&self) -> f64 {
        self.lower_rad[6]
    }

    /// Upper limit of the last joint, rad.
    pub fn last_upper_rad(&self) -> f64 {
        self.upper_rad[6]
    }

    /// `angle` moved by whole turns to the one nearest joint `k`'s range, and how far outside
    /// the range that is (0 inside, where the angle is clamped onto the range against rounding).
    fn wrap(&self, k: usize, angle: f64) -> (f64, f64) {
        let (lo, hi) = (self.lower_rad[k], self.upper_rad[k]);
        if angle >= lo && angle <= hi {
            return (angle, 0.0);
        }
        let mut best = (angle, f64::INFINITY);
        for a in [angle, angle - TAU, angle + TAU] {
            let excess = (lo - a).max(a - hi).max(0.0);
            if excess < best.1 {
                best = (a, excess);
            }
        }
        if best.1 <= 1e-12 {
            (best.0.clamp(lo, hi), 0.0)
        } else {
            best
        }
    }

    /// Appends to `out` every solution within the joint limits that puts the tip at
    /// `root_from_tip` with the last joint at `q_last_rad` (which must itself be within its
    /// limits, else nothing is appended). Chain order, rad.
    pub fn solve_with_last(
        &self,
        root_from_tip: &Isometry3<f64>,
        q_last_rad: f64,
        out: &mut Vec<[f64; 7]>,
    ) {
        let tip = self.prepare(root_from_tip);
        self.branches_of(&tip, q_last_rad, 0.0, None, &mut |b| out.push(b.q_rad));
    }

    /// Calls `visit` with every branch of the solution that puts the tip at `root_from_tip` with
    /// the last joint at `q_last_rad` whose angles lie outside the joint limits by at most
    /// `max_excess_rad` (up to eight: two elbows, two swivels, two shoulders). A branch keeps
    /// its id while the last angle varies, until its elbow or swivel equation loses its root.
    /// Nothing when the pose is out of reach at that last angle.
    pub fn branches(
        &self,
        root_from_tip: &Isometry3<f64>,
        q_last_rad: f64,
        max_excess_rad: f64,
        visit: &mut dyn FnMut(&Branch),
    ) {
        let tip = self.prepare(root_from_tip);
        self.branches_of(&tip, q_last_rad, max_excess_rad, None, visit);
    }

    /// The tip pose made ready for many solves at different last angles (the last joint's
    /// frame seen from the first joint's).
    pub fn prepare(&self, root_from_tip: &Isometry3<f64>) -> PreparedTip {
        let p = self.root_inv * root_from_tip * self.tip_inv;
        PreparedTip {
            position: p.translation.vector,
            rotation: p.rotation.to_rotation_matrix().into_inner(),
        }
    }

    /// [`branches`](Self::branches) for a prepared tip pose.
    pub fn branches_prepared(
        &self,
        tip: &PreparedTip,
        q_last_rad: f64,
        max_excess_rad: f64,
        visit: &mut dyn FnMut(&Branch),
    ) {
        self.branches_of(tip, q_last_rad, max_excess_rad, None, visit);
    }

    /// [`branch`](Self::branch) for a prepared tip pose.
    pub fn branch_prepared(&self, tip: &PreparedTip, q_last_rad: f64, id: u8) -> Option<Branch> {
        let mut out = None;
        self.branches_of(tip, q_last_rad, f64::INFINITY, Some(id), &mut |b| {
            out = Some(*b)
        });
        out
    }

    /// The branch `id` of [`branches`](Self::branches) alone (however far outside the limits),
    /// if it exists at this last angle.
    pub fn branch(
        &self,
        root_from_tip: &Isometry3<f64>,
        q_last_rad: f64,
        id: u8,
    ) -> Option<Branch> {
        self.branch_prepared(&self.prepare(root_from_tip), q_last_rad, id)
    }

    fn branches_of(
        &self,
        tip: &PreparedTip,
        q_last_rad: f64,
        max_excess_rad: f64,
        only: Option<u8>,
        visit: &mut dyn FnMut(&Branch),
    ) {
        let wanted = |id: u8, mask: u8| only.is_none_or(|o| o & mask == id & mask);
        let (q7, excess7) = self.wrap(6, q_last_rad);
        if excess7 > max_excess_rad {
            return;
        }
        let (s7, c7) = q7.sin_cos();
        let t7 = Turn { c: c7, s: s7 };
        // Joint 6's frame (before its rotation) seen from joint 1's frame: R_Q = R_tip R7^T f6.R^T,
        // applied to the vectors the solution needs.
        let r_q = |x: &Vector3<f64>| tip.rotation * t7.apply_inverse(&self.axis[6], x);
        let p = tip.position - r_q(&self.t6_in_6);
        let pn = p.norm();
        if pn < 1e-9 {
            return;
        }
        let n = p / pn;
        let (q4s, k4) = cos_sin_roots(self.elbow_a, self.elbow_b, p.norm_squared() - self.elbow_k0);
        let g = r_q(&self.a6_in_6);
        let h = r_q(&self.x6_in_6);
        let a4 = self.axis[3];
        for (e4, t4) in q4s[..k4].iter().enumerate() {
            if !wanted(4 * e4 as u8, 4) {
                continue;
            }
            let (q4, excess4) = self.wrap(3, t4.angle());
            if excess4 > max_excess_rad {
                continue;
            }
            let v = self.f[3].translation.vector + self.fr[3].apply(&t4.apply(&a4, &self.w));
            let u0 = rotation_onto(&(v / v.norm()), &n);
            let e = u0 * self.fr[3].apply(&t4.apply(&a4, &self.a5_in_4));
            let (ne, ng) = (n.dot(&e), n.dot(&g));
            let (phis, kp) = cos_sin_roots(
                g.dot(&e) - ne * ng,
                g.dot(&n.cross(&e)),
                self.wrist_cos - ne * ng,
            );
            for (ep, phi) in phis[..kp].iter().enumerate() {
                if !wanted(2 * ep as u8, 2) {
                    continue;
                }
                let shoulder = Shoulder { u0, n, phi: *phi };
                // The wrist vectors seen from the elbow's child frame: (U f3.R R4 f4.R)^T x.
                let back =
                    |x: &Vector3<f64>| {
                        self.fr[4].apply_inverse(&t4.apply_inverse(
                            &a4,
                            &self.fr[3].apply_inverse(&shoulder.apply_inverse(x)),
                        ))
                    };
                let base = Branch {
                    q_rad: [0.0, 0.0, 0.0, q4, 0.0, 0.0, q7],
                    id: (4 * e4 + 2 * ep) as u8,
                    excess_rad: excess7.max(excess4),
                };
                let shoulder_branch = only.map(|o| o & 1);
                self.finish(
                    &shoulder,
                    (&back(&g), &back(&h)),
                    base,
                    max_excess_rad,
                    shoulder_branch,
                    visit,
                );
            }
        }
    }

    /// Wrist and shoulder angles for one elbow and swivel: `m_a6` and `m_x6` are the sixth
    /// axis and its normal `x6` through `M = (U f3.R R4 f4.R)^T R_Q = R5(q5) f5.R R6(q6)`.
    /// Completes `base` (which holds q4 and q7) into one or two branches.
    fn finish(
        &self,
        u: &Shoulder,
        (m_a6, m_x6): (&Vector3<f64>, &Vector3<f64>),
        mut base: Branch,
        max_excess_rad: f64,
        only_shoulder: Option<u8>,
        visit: &mut dyn FnMut(&Branch),
    ) {
        let (a5, a6) = (self.axis[4], self.axis[5]);
        let Some(t5) = turn_between(&a5, &self.axis6_in_5, m_a6) else {
            return;
        };
        let (q5, excess5) = self.wrap(4, t5.angle());
        if excess5 > max_excess_rad {
            return;
        }
        // R6 x6 = f5.R^T R5^T M x6.
        let r6_x6 = self.fr[5].apply_inverse(&t5.apply_inverse(&a5, m_x6));
        let Some(t6) = turn_between(&a6, &self.x6, &r6_x6) else {
            return;
        };
        let (q6, excess6) = self.wrap(5, t6.angle());
        if excess6 > max_excess_rad {
            return;
        }
        base.q_rad[4] = q5;
        base.q_rad[5] = q6;
        base.excess_rad = base.excess_rad.max(excess5).max(excess6);
        // Shoulder: U = R1 f1.R R2 f2.R R3, so U a3 = R1 Rot(f1.R a2, q2) (f1.R f2.R a3)
        // (subproblem 2), then q3 from the rest (subproblem 1).
        let (w1, w2) = (self.axis[0], self.axis2_in_1);
        let (p, q) = (self.axis3_in_1, u.apply(&self.axis[2]));
        let c12 = w1.dot(&w2);
        let det = 1.0 - c12 * c12;
        let alpha = (w1.dot(&q) - c12 * w2.dot(&p)) / det;
        let beta = (w2.dot(&p) - c12 * w1.dot(&q)) / det;
        let cross = w1.cross(&w2);
        let g2 = (p.norm_squared() - alpha * alpha - beta * beta - 2.0 * alpha * beta * c12)
            / cross.norm_squared();
        if g2 < -1e-10 {
            return;
        }
        let gamma = g2.max(0.0).sqrt();
        let u_x3 = u.apply(&self.x3);
        for (b, gm) in [gamma, -gamma].into_iter().enumerate() {
            if b == 1 && gamma < 1e-12 {
                break;
            }
            if only_shoulder.is_some_and(|o| o != b as u8) {
                continue;
            }
            let c = w1 * alpha + w2 * beta + cross * gm;
            let (Some(t2), Some(t1)) = (turn_between(&w2, &p, &c), turn_between(&w1, &c, &q))
            else {
                continue;
            };
            let (q2, excess2) = self.wrap(1, t2.angle());
            let (q1, excess1) = self.wrap(0, t1.angle());
            if excess1.max(excess2) > max_excess_rad {
                continue;
            }
            // R3 x3 = (R1 f1.R R2 f2.R)^T U x3.
            let a2 = self.axis[1];
            let r3_x3 = self.fr[2].apply_inverse(&t2.apply_inverse(
                &a2,
                &self.fr[1].apply_inverse(&t1.apply_inverse(&w1, &u_x3)),
            ));
            let Some(t3) = turn_between(&self.axis[2], &self.x3, &r3_x3) else {
                continue;
            };
            let (q3, excess3) = self.wrap(2, t3.angle());
            if excess3 > max_excess_rad {
                continue;
            }
            let mut out = base;
            out.q_rad[0] = q1;
            out.q_rad[1] = q2;
            out.q_rad[2] = q3;
            out.id += b as u8;
            out.excess_rad = out.excess_rad.max(excess1).max(excess2).max(excess3);
            visit(&out);
        }
    }
}

/// The shoulder rotation of one swivel: `U = Rot(n, phi) u0`.
struct Shoulder {
    u0: Matrix3<f64>,
    n: Vector3<f64>,
    phi: Turn,
}

impl Shoulder {
    fn apply(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.phi.apply(&self.n, &(self.u0 * x))
    }

    fn apply_inverse(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.u0.transpose() * self.phi.apply_inverse(&self.n, x)
    }
}

/// A tip pose ready for [`AnalyticArm::branches_prepared`]: the frame after the last joint's
/// rotation, seen from the first joint's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PreparedTip {
    position: Vector3<f64>,
    rotation: Matrix3<f64>,
}

/// One branch of the closed-form solution ([`AnalyticArm::branches`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Branch {
    /// Joint angles, chain order, rad; each moved by whole turns to the one nearest its range.
    pub q_rad: [f64; 7],
    /// Which branch: elbow root `4 * e`, swivel root `2 * s`, shoulder sign `1 * b`.
    pub id: u8,
    /// How far the farthest joint lies outside its limits, rad (0 within all limits).
    pub excess_rad: f64,
}

/// The range of `sqrt(k0 + a cos x + b sin x)` over `x` in `[lo, hi]`: its extremes lie at the
/// ends or where `x = atan2(b, a)` (largest) or that plus half a turn (smallest).
fn elbow_range(k0: f64, a: f64, b: f64, lo: f64, hi: f64) -> (f64, f64) {
    let at = |x: f64| (k0 + a * x.cos() + b * x.sin()).max(0.0).sqrt();
    let top = b.atan2(a);
    let mut xs = vec![lo, hi];
    for base in [top, top + PI] {
        for k in -2..=2 {
            let x = base + TAU * f64::from(k);
            if x > lo && x < hi {
                xs.push(x);
            }
        }
    }
    let vals: Vec<f64> = xs.into_iter().map(at).collect();
    (
        vals.iter().copied().fold(f64::INFINITY, f64::min),
        vals.iter().copied().fold(0.0, f64::max),
    )
}

/// A unit vector perpendicular to the unit vector `a`.
fn perpendicular(a: &Vector3<f64>) -> Vector3<f64> {
    let p = if a.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    a.cross(&p).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn right_arm() -> IkChain {
        let m = crate::kuavo_4pro().unwrap();
        IkChain::new(&m, "base_link", "zarm_r7_end_effector").unwrap()
    }

    fn random_q(chain: &IkChain, rng: &mut ChaCha8Rng) -> [f64; 7] {
        let mut q = [0.0; 7];
        for (k, x) in q.iter_mut().enumerate() {
            *x = rng.gen_range(chain.lower_rad[k]..=chain.upper_rad[k]);
        }
        q
    }

    /// Every solution of the chain's poses reaches the pose, stays within the limits, and the
    /// angles that made the pose are among them.
    fn check_recovers_random_poses(chain: &IkChain, seed: u64) {
        let arm = AnalyticArm::new(chain).expect("the chain has the structure");
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut out = Vec::new();
        for _ in 0..2000 {
            let q = random_q(chain, &mut rng);
            let pose = chain.forward(&q);
            out.clear();
            arm.solve_with_last(&pose, q[6], &mut out);
            let mut nearest = f64::INFINITY;
            for s in &out {
                let (pe, oe) =
                    IkChain::pose_error(&chain.forward(s), &crate::ik::IkTarget::pose(&pose));
                assert!(pe < 1e-9 && oe < 1e-9, "{s:?}: {pe} m, {oe} rad");
                for (k, x) in s.iter().enumerate() {
                    assert!(*x >= chain.lower_rad[k] && *x <= chain.upper_rad[k]);
                }
                let d = s
                    .iter()
                    .zip(&q)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                nearest = nearest.min(d);
            }
            assert!(nearest < 1e-7, "{q:?} not recovered: {out:?}");
        }
    }

    #[test]
    fn fixed_rotations_between_the_joints_are_followed() {
        // The Kuavo arm's joint frames are all parallel; turning every fixed transform by a
        // random rotation keeps the structure (translations unchanged) and exercises every
        // rotation the solver carries.
        let mut chain = right_arm();
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        for e in chain.elements_mut() {
            if let Element::Fixed(x) = e {
                let axis = Unit::new_normalize(Vector3::from_fn(|_, _| rng.gen_range(-1.0..1.0)));
                *x *= Isometry3::rotation(axis.into_inner() * rng.gen_range(-3.0..3.0));
            }
        }
        check_recovers_random_poses(&chain, 14);
    }

    #[test]
    fn every_solution_reaches_the_pose_and_the_generating_angles_are_among_them() {
        check_recovers_random_poses(&right_arm(), 11);
    }

    #[test]
    fn one_branch_alone_is_that_branch_of_all() {
        let chain = right_arm();
        let arm = AnalyticArm::new(&chain).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(15);
        let mut seen = 0;
        for _ in 0..500 {
            let pose = chain.forward(&random_q(&chain, &mut rng));
            let q7 = rng.gen_range(-0.7..0.7);
            let mut all = Vec::new();
            arm.branches(&pose, q7, f64::INFINITY, &mut |b| all.push(*b));
            for id in 0..8u8 {
                let one = arm.branch(&pose, q7, id);
                assert_eq!(one, all.iter().find(|b| b.id == id).copied());
                seen += usize::from(one.is_some());
            }
            // Within the limits only, every branch's excess is zero.
            let mut within = Vec::new();
            arm.branches(&pose, q7, 0.0, &mut |b| within.push(*b));
            assert!(within.iter().all(|b| b.excess_rad == 0.0));
            assert_eq!(
                within.len(),
                all.iter().filter(|b| b.excess_rad == 0.0).count()
            );
        }
        assert!(seen > 1000, "{seen} branches");
    }

    #[test]
    fn the_reach_test_passes_every_reachable_pose_and_rejects_far_ones() {
        let chain = right_arm();
        let arm = AnalyticArm::new(&chain).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let mut out = Vec::new();
        let (mut rejected, mut solvable_rejected) = (0, 0);
        for _ in 0..4000 {
            // Reachable poses, and the same orientations moved up to 0.4 m away.
            let q = random_q(&chain, &mut rng);
            let mut pose = chain.forward(&q);
            assert!(arm.may_reach(&pose));
            pose.translation.vector += Vector3::from_fn(|_, _| rng.gen_range(-0.4..0.4));
            out.clear();
            for k in 0..=40 {
                let q7 = chain.lower_rad[6]
                    + (chain.upper_rad[6] - chain.lower_rad[6]) * k as f64 / 40.0;
                arm.solve_with_last(&pose, q7, &mut out);
            }
            if !arm.may_reach(&pose) {
                rejected += 1;
                solvable_rejected += usize::from(!out.is_empty());
            }
        }
        assert_eq!(solvable_rejected, 0);
        assert!(
            rejected > 500,
            "the test rejects {rejected} of 4000 moved poses"
        );
        // The outer radius is what the distance bound says: the arm stretched straight.
        let o = arm.shoulder_in_root();
        let straight = chain.forward(&[0.0; 7]) * arm.last_origin_in_tip();
        let d = (straight.coords - o).norm();
        assert!(d <= arm.last_origin_reach_m() + 1e-9 && d > 0.9 * arm.last_origin_reach_m());
    }

    #[test]
    fn a_pose_out_of_reach_has_no_solution_and_other_chains_are_refused() {
        let chain = right_arm();
        let arm = AnalyticArm::new(&chain).unwrap();
        let mut out = Vec::new();
        arm.solve_with_last(&Isometry3::translation(2.0, 0.0, 0.0), 0.0, &mut out);
        assert!(out.is_empty());
        // The last angle outside its limits gives nothing.
        let pose = chain.forward(&[-0.6, -0.4, 0.2, -1.0, 0.3, 0.1, 0.2]);
        arm.solve_with_last(&pose, 3.0, &mut out);
        assert!(out.is_empty());
        arm.solve_with_last(&pose, 0.2, &mut out);
        assert!(!out.is_empty());
        // A leg from the pelvis is not such an arm.
        let m = crate::kuavo_4pro().unwrap();
        let leg = IkChain::new(&m, "base_link", "leg_l6_link").unwrap();
        assert!(AnalyticArm::new(&leg).is_none());
    }
}
