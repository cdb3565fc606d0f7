//! Collision-free joint-space paths for the scanner arm: RRT-Connect (Kuffner and LaValle,
//! 2000) between two arm configurations, within the joint limits, eq. (cons2), and clear of the
//! vehicle and the robot's own body at every checked configuration, eqs. (cons6) and (cons7),
//! followed by shortcut smoothing.
//!
//! Used when the direct min-jerk move from the carry pose to a scan pose (and the fixed via
//! poses) would sweep the arm through the car. Every edge, of the trees and of the smoothed path,
//! is checked with the caller's [`ArmClearance`] at configurations no more than
//! [`PathPlannerSettings::check_step_rad`] apart in every joint, so that the straight joint-space
//! segment between consecutive waypoints (which a min-jerk move follows exactly, only retimed)
//! keeps clear at that resolution.
//!
//! Every random choice comes from the caller's generator: the same seed gives the same path.

use crate::arm::ArmClearance;
use crate::{Error, Result};
use rand::Rng;
use robot::math::Isometry3;

/// Settings of [`plan_path`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathPlannerSettings {
    /// Largest joint change between two checked configurations of an edge, rad. Default 0.02.
    pub check_step_rad: f64,
    /// Largest Euclidean joint-space length of one tree extension, rad. Default 0.4.
    pub extend_step_rad: f64,
    /// RRT-Connect iterations (samples) before giving up. Default 3000.
    pub max_iterations: usize,
    /// Tree nodes (both trees) before giving up. Default 4000.
    pub max_nodes: usize,
    /// Random shortcut attempts on the found path. Default 300.
    pub shortcut_attempts: usize,
}

impl Default for PathPlannerSettings {
    fn default() -> Self {
        Self {
            check_step_rad: 0.02,
            extend_step_rad: 0.4,
            max_iterations: 3000,
            max_nodes: 4000,
            shortcut_attempts: 300,
        }
    }
}

impl PathPlannerSettings {
    /// Checks the ranges: positive finite steps, at least one iteration and two nodes.
    pub fn validate(&self) -> Result<()> {
        for (field, v) in [
            ("check_step_rad", self.check_step_rad),
            ("extend_step_rad", self.extend_step_rad),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::Settings {
                    field,
                    problem: format!("must be finite and > 0, got {v}"),
                });
            }
        }
        if self.max_iterations == 0 {
            return Err(Error::Settings {
                field: "max_iterations",
                problem: "must be >= 1".into(),
            });
        }
        if self.max_nodes < 2 {
            return Err(Error::Settings {
                field: "max_nodes",
                problem: format!("must be >= 2, got {}", self.max_nodes),
            });
        }
        Ok(())
    }
}

/// A collision-free joint-space path.
#[derive(Clone, Debug, PartialEq)]
pub struct JointPath {
    /// Waypoints from start to goal (both included), chain order, rad. Consecutive waypoints are
    /// joined by straight joint-space segments, each checked clear.
    pub waypoints_rad: Vec<Vec<f64>>,
    /// RRT-Connect iterations used (0 when the straight segment was clear).
    pub iterations: usize,
    /// Nodes in both trees when they met.
    pub nodes: usize,
    /// Waypoints before shortcut smoothing.
    pub raw_waypoints: usize,
}

/// The problem of one query: clearance model, root pose and joint limits.
struct Space<'a> {
    clearance: &'a dyn ArmClearance,
    world_from_root: &'a Isometry3<f64>,
    lower_rad: &'a [f64],
    upper_rad: &'a [f64],
    check_step_rad: f64,
}

impl Space<'_> {
    fn clear(&self, q: &[f64]) -> bool {
        self.clearance.is_clear(self.world_from_root, q)
    }

    /// True when the straight segment `a -> b` keeps clear at every configuration no more than
    /// `check_step_rad` apart in any joint (`a` itself is not checked; `b` is).
    fn edge_clear(&self, a: &[f64], b: &[f64]) -> bool {
        let span = a
            .iter()
            .zip(b)
            .map(|(x, y)| (y - x).abs())
            .fold(0.0, f64::max);
        let n = (span / self.check_step_rad).ceil().max(1.0) as usize;
        let mut q = vec![0.0; a.len()];
        // Endpoint first (cheap rejection), then the interior.
        (0..n).rev().all(|i| {
            let s = (i + 1) as f64 / n as f64;
            for k in 0..a.len() {
                q[k] = a[k] + s * (b[k] - a[k]);
            }
            self.clear(&q)
        })
    }

    fn sample(&self, rng: &mut impl Rng) -> Vec<f64> {
        self.lower_rad
            .iter()
            .zip(self.upper_rad)
            .map(|(&lo, &hi)| if hi > lo { rng.gen_range(lo..=hi) } else { lo })
            .collect()
    }
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (y - x) * (y - x))
        .sum::<f64>()
        .sqrt()
}

/// One tree of RRT-Connect.
struct Tree {
    nodes: Vec<Vec<f64>>,
    parent: Vec<usize>,
}

enum Extend {
    Trapped,
    Advanced,
    Reached,
}

impl Tree {
    fn new(root: Vec<f64>) -> Self {
        Self {
            nodes: vec![root],
            parent: vec![0],
        }
    }

    fn nearest(&self, q: &[f64]) -> usize {
        let mut best = (0, f64::INFINITY);
        for (i, n) in self.nodes.iter().enumerate() {
            let d = distance(n, q);
            if d < best.1 {
                best = (i, d);
            }
        }
        best.0
    }

    /// One RRT extension towards `q`: a step of at most `step` from the nearest node, added when
    /// its edge keeps clear.
    fn extend(&mut self, space: &Space, q: &[f64], step: f64) -> Extend {
        let near = self.nearest(q);
        let from = &self.nodes[near];
        let d = distance(from, q);
        let (q_new, reached) = if d <= step {
            (q.to_vec(), true)
        } else {
            let s = step / d;
            (
                from.iter().zip(q).map(|(a, b)| a + s * (b - a)).collect(),
                false,
            )
        };
        if !space.edge_clear(from, &q_new) {
            return Extend::Trapped;
        }
        self.nodes.push(q_new);
        self.parent.push(near);
        if reached {
            Extend::Reached
        } else {
            Extend::Advanced
        }
    }

    /// Root-to-node path.
    fn path_to(&self, mut i: usize) -> Vec<Vec<f64>> {
        let mut out = vec![self.nodes[i].clone()];
        while i != 0 {
            i = self.parent[i];
            out.push(self.nodes[i].clone());
        }
        out.reverse();
        out
    }
}

/// Plans a collision-free joint-space path from `start_rad` to `goal_rad` (chain order) with the
/// arm's root frame at `world_from_root`: the straight segment when it keeps clear, otherwise
/// RRT-Connect with uniform samples inside `[lower_rad, upper_rad]`, then shortcut smoothing
/// (a greedy pass joining each waypoint to the farthest one it sees clearly, then
/// `shortcut_attempts` random shortcuts). Errors name the blocked end or the exhausted budget.
#[allow(clippy::too_many_arguments)]
pub fn plan_path(
    clearance: &dyn ArmClearance,
    world_from_root: &Isometry3<f64>,
    lower_rad: &[f64],
    upper_rad: &[f64],
    start_rad: &[f64],
    goal_rad: &[f64],
    settings: &PathPlannerSettings,
    rng: &mut impl Rng,
) -> Result<JointPath> {
    settings.validate()?;
    let n = lower_rad.len();
    for (what, v) in [
        ("upper_rad", upper_rad),
        ("start_rad", start_rad),
        ("goal_rad", goal_rad),
    ] {
        if v.len() != n {
            return Err(Error::DimensionMismatch {
                what,
                expected: n,
                got: v.len(),
            });
        }
    }
    const LIMIT_TOL_RAD: f64 = 1e-9;
    for (what, q) in [("start", start_rad), ("goal", goal_rad)] {
        for k in 0..n {
            let v = q[k];
            if !(v.is_finite()
                && v >= lower_rad[k] - LIMIT_TOL_RAD
                && v <= upper_rad[k] + LIMIT_TOL_RAD)
            {
                return Err(Error::OutOfLimits {
                    what,
                    joint: k,
                    value_rad: v,
                    lower_rad: lower_rad[k],
                    upper_rad: upper_rad[k],
                });
            }
        }
    }
    let space = Space {
        clearance,
        world_from_root,
        lower_rad,
        upper_rad,
        check_step_rad: settings.check_step_rad,
    };
    if !space.clear(start_rad) {
        return Err(Error::StartBlocked);
    }
    if !space.clear(goal_rad) {
        return Err(Error::GoalBlocked);
    }
    if space.edge_clear(start_rad, goal_rad) {
        return Ok(JointPath {
            waypoints_rad: vec![start_rad.to_vec(), goal_rad.to_vec()],
            iterations: 0,
            nodes: 2,
            raw_waypoints: 2,
        });
    }
    let mut a = Tree::new(start_rad.to_vec());
    let mut b = Tree::new(goal_rad.to_vec());
    // `a_is_start` tracks which tree grows from the start after swaps.
    let mut a_is_start = true;
    let step = settings.extend_step_rad;
    for iter in 1..=settings.max_iterations {
        if a.nodes.len() + b.nodes.len() >= settings.max_nodes {
            return Err(Error::NotFound {
                iterations: iter - 1,
                nodes: a.nodes.len() + b.nodes.len(),
            });
        }
        let q_rand = space.sample(rng);
        if !matches!(a.extend(&space, &q_rand, step), Extend::Trapped) {
            let q_new = a.nodes.last().expect("just pushed").clone();
            // Connect: extend b towards q_new until it reaches it or is trapped.
            loop {
                match b.extend(&space, &q_new, step) {
                    Extend::Advanced => {
                        if a.nodes.len() + b.nodes.len() >= settings.max_nodes {
                            break;
                        }
                    }
                    Extend::Trapped => break,
                    Extend::Reached => {
                        // Root-to-meeting-point paths of both trees.
                        let pa = a.path_to(a.nodes.len() - 1);
                        let pb = b.path_to(b.nodes.len() - 1);
                        let (mut path, mut tail) = if a_is_start { (pa, pb) } else { (pb, pa) };
                        tail.reverse();
                        // Both halves share the meeting configuration.
                        path.extend(tail.into_iter().skip(1));
                        let raw = path.len();
                        let nodes = a.nodes.len() + b.nodes.len();
                        let smooth = shortcut(&space, path, settings.shortcut_attempts, rng);
                        return Ok(JointPath {
                            waypoints_rad: smooth,
                            iterations: iter,
                            nodes,
                            raw_waypoints: raw,
                        });
                    }
                }
            }
        }
        std::mem::swap(&mut a, &mut b);
        a_is_start = !a_is_start;
    }
    Err(Error::NotFound {
        iterations: settings.max_iterations,
        nodes: a.nodes.len() + b.nodes.len(),
    })
}

/// Greedy pass: from each kept waypoint, jump to the farthest later one joined by a clear segment.
fn greedy(space: &Space, path: Vec<Vec<f64>>) -> Vec<Vec<f64>> {
    let mut out = vec![path[0].clone()];
    let mut i = 0;
    while i + 1 < path.len() {
        let mut j = path.len() - 1;
        while j > i + 1 && !space.edge_clear(&path[i], &path[j]) {
            j -= 1;
        }
        out.push(path[j].clone());
        i = j;
    }
    out
}

/// Shortcut smoothing: a greedy pass, random shortcuts between points on two segments (each
/// accepted only when shorter and clear), and a final greedy pass that drops the waypoints the
/// random shortcuts made redundant.
fn shortcut(
    space: &Space,
    path: Vec<Vec<f64>>,
    attempts: usize,
    rng: &mut impl Rng,
) -> Vec<Vec<f64>> {
    let mut path = greedy(space, path);
    for _ in 0..attempts {
        if path.len() < 3 {
            break;
        }
        // Points on segments i and j (i < j): p = lerp(path[i], path[i+1], s).
        let i = rng.gen_range(0..path.len() - 1);
        let j = rng.gen_range(0..path.len() - 1);
        if i == j {
            continue;
        }
        let (i, j) = (i.min(j), i.max(j));
        let si: f64 = rng.gen_range(0.0..1.0);
        let sj: f64 = rng.gen_range(0.0..1.0);
        let lerp = |a: &[f64], b: &[f64], s: f64| -> Vec<f64> {
            a.iter().zip(b).map(|(x, y)| x + s * (y - x)).collect()
        };
        let p = lerp(&path[i], &path[i + 1], si);
        let q = lerp(&path[j], &path[j + 1], sj);
        let old = distance(&p, &path[i + 1])
            + path[i + 1..=j]
                .windows(2)
                .map(|w| distance(&w[0], &w[1]))
                .sum::<f64>()
            + distance(&path[j], &q);
        if distance(&p, &q) >= old - 1e-9 || !space.edge_clear(&p, &q) {
            continue;
        }
        let mut next = path[..=i].to_vec();
        next.push(p);
        next.push(q);
        next.extend_from_slice(&path[j + 1..]);
        path = next;
    }
    greedy(space, path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// The planner sees obstacles grown by this margin, larger than its check step (0.02 rad):
    /// two checked configurations of an edge are at most one step apart in every joint, so a
    /// segment between two configurations outside the grown obstacle cannot touch the true one,
    /// which the tests verify at a 10x finer resolution.
    const MARGIN_RAD: f64 = 0.021;

    /// Forbids an axis-aligned box of joint space, grown by `margin`.
    struct BoxObstacle {
        lo: Vec<f64>,
        hi: Vec<f64>,
        margin: f64,
    }

    impl ArmClearance for BoxObstacle {
        fn is_clear(&self, _: &Isometry3<f64>, q: &[f64]) -> bool {
            let m = self.margin;
            !q.iter()
                .zip(self.lo.iter().zip(&self.hi))
                .all(|(v, (lo, hi))| *v >= *lo - m && *v <= *hi + m)
        }
    }

    /// A wall across joint 0 at [-0.2, 0.2] spanning all of joint 1 except the band
    /// [1.2, 1.5], grown by `.0`: the path must go through that gap.
    struct Wall(f64);

    impl ArmClearance for Wall {
        fn is_clear(&self, _: &Isometry3<f64>, q: &[f64]) -> bool {
            let m = self.0;
            q[0].abs() > 0.2 + m || (1.2 + m..=1.5 - m).contains(&q[1])
        }
    }

    fn limits() -> (Vec<f64>, Vec<f64>) {
        (vec![-2.0; 7], vec![2.0; 7])
    }

    fn blocked_box(margin: f64) -> BoxObstacle {
        // Blocks the straight line from start to goal below in joints 0..2; the other joints
        // span their whole range.
        let mut lo = vec![-3.0; 7];
        let mut hi = vec![3.0; 7];
        lo[0] = -0.5;
        hi[0] = 0.5;
        lo[1] = -0.5;
        hi[1] = 0.5;
        BoxObstacle { lo, hi, margin }
    }

    fn start_goal() -> (Vec<f64>, Vec<f64>) {
        let mut s = vec![0.0; 7];
        let mut g = vec![0.0; 7];
        s[0] = -1.5;
        g[0] = 1.5;
        s[2] = 0.3;
        g[2] = -0.4;
        (s, g)
    }

    fn segment_clear(c: &dyn ArmClearance, a: &[f64], b: &[f64], step: f64) -> bool {
        let span = a
            .iter()
            .zip(b)
            .map(|(x, y)| (y - x).abs())
            .fold(0.0, f64::max);
        let n = (span / step).ceil().max(1.0) as usize;
        (0..=n).all(|i| {
            let s = i as f64 / n as f64;
            let q: Vec<f64> = a.iter().zip(b).map(|(x, y)| x + s * (y - x)).collect();
            c.is_clear(&Isometry3::identity(), &q)
        })
    }

    #[test]
    fn finds_a_path_around_a_box_where_the_straight_line_fails() {
        let c = blocked_box(MARGIN_RAD);
        let truth = blocked_box(0.0);
        let (lo, hi) = limits();
        let (s, g) = start_goal();
        let iso = Isometry3::identity();
        assert!(
            !segment_clear(&truth, &s, &g, 0.02),
            "straight line must collide"
        );
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let p = plan_path(&c, &iso, &lo, &hi, &s, &g, &Default::default(), &mut rng).unwrap();
        assert!(p.iterations > 0);
        assert!(p.waypoints_rad.len() >= 3);
        assert_eq!(p.waypoints_rad.first().unwrap(), &s);
        assert_eq!(p.waypoints_rad.last().unwrap(), &g);
        for w in p.waypoints_rad.windows(2) {
            // The true obstacle at a tenth of the planner's resolution.
            assert!(segment_clear(&truth, &w[0], &w[1], 0.002));
        }
        for w in &p.waypoints_rad {
            for k in 0..7 {
                assert!(w[k] >= lo[k] && w[k] <= hi[k], "waypoint outside limits");
            }
        }
        assert!(p.waypoints_rad.len() <= p.raw_waypoints);
    }

    #[test]
    fn threads_a_narrow_gap_within_limits() {
        // Joint 1 limited to [-0.5, 1.6]: the gap [1.2, 1.5] is near the upper limit; the path
        // must cross joint 0 = 0 inside it and never leave the limits.
        let lo = vec![-1.0, -0.5, -1.0, -1.0, -1.0, -1.0, -1.0];
        let hi = vec![1.0, 1.6, 1.0, 1.0, 1.0, 1.0, 1.0];
        let s = vec![-0.8, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let g = vec![0.8, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let (iso, set) = (Isometry3::identity(), PathPlannerSettings::default());
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let p = plan_path(&Wall(MARGIN_RAD), &iso, &lo, &hi, &s, &g, &set, &mut rng).unwrap();
        let mut crossed = false;
        for w in p.waypoints_rad.windows(2) {
            assert!(segment_clear(&Wall(0.0), &w[0], &w[1], 0.002));
            if w[0][0] <= 0.0 && w[1][0] >= 0.0 {
                let s = -w[0][0] / (w[1][0] - w[0][0]).max(1e-12);
                let j1 = w[0][1] + s * (w[1][1] - w[0][1]);
                assert!(
                    (1.2..=1.5).contains(&j1),
                    "crossed the wall at joint 1 = {j1}"
                );
                crossed = true;
            }
        }
        assert!(crossed);
        for w in &p.waypoints_rad {
            for k in 0..7 {
                assert!(w[k] >= lo[k] - 1e-12 && w[k] <= hi[k] + 1e-12);
            }
        }
    }

    #[test]
    fn same_seed_same_path_other_seed_other_path() {
        let c = blocked_box(MARGIN_RAD);
        let (lo, hi) = limits();
        let (s, g) = start_goal();
        let iso = Isometry3::identity();
        let run = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            plan_path(&c, &iso, &lo, &hi, &s, &g, &Default::default(), &mut rng).unwrap()
        };
        let a = run(11);
        let b = run(11);
        assert_eq!(a, b);
        let bits = |p: &JointPath| -> Vec<u64> {
            p.waypoints_rad
                .iter()
                .flatten()
                .map(|v| v.to_bits())
                .collect()
        };
        assert_eq!(bits(&a), bits(&b));
        assert_ne!(bits(&a), bits(&run(12)));
    }

    #[test]
    fn straight_segment_when_clear() {
        let c = BoxObstacle {
            lo: vec![5.0; 7],
            hi: vec![6.0; 7],
            margin: 0.0,
        };
        let (lo, hi) = limits();
        let (s, g) = start_goal();
        let iso = Isometry3::identity();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let p = plan_path(&c, &iso, &lo, &hi, &s, &g, &Default::default(), &mut rng).unwrap();
        assert_eq!(p.waypoints_rad, vec![s, g]);
        assert_eq!(p.iterations, 0);
    }

    #[test]
    fn reports_blocked_ends_limits_and_exhausted_budget() {
        let c = blocked_box(MARGIN_RAD);
        let (lo, hi) = limits();
        let (s, g) = start_goal();
        let iso = Isometry3::identity();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let inside = vec![0.0; 7];
        let set = PathPlannerSettings::default();
        assert!(matches!(
            plan_path(&c, &iso, &lo, &hi, &inside, &g, &set, &mut rng),
            Err(Error::StartBlocked)
        ));
        assert!(matches!(
            plan_path(&c, &iso, &lo, &hi, &s, &inside, &set, &mut rng),
            Err(Error::GoalBlocked)
        ));
        let mut far = g.clone();
        far[3] = 2.5;
        assert!(matches!(
            plan_path(&c, &iso, &lo, &hi, &s, &far, &set, &mut rng),
            Err(Error::OutOfLimits {
                what: "goal",
                joint: 3,
                ..
            })
        ));
        assert!(matches!(
            plan_path(&c, &iso, &lo, &hi, &s[..6], &g, &set, &mut rng),
            Err(Error::DimensionMismatch { .. })
        ));
        // A wall spanning the whole of joints 1..7 at joint 0 in [-0.5, 0.5]: no path exists.
        let wall = BoxObstacle {
            lo: [-0.5].into_iter().chain([-3.0; 6]).collect(),
            hi: [0.5].into_iter().chain([3.0; 6]).collect(),
            margin: 0.0,
        };
        let small = PathPlannerSettings {
            max_iterations: 200,
            ..set
        };
        match plan_path(&wall, &iso, &lo, &hi, &s, &g, &small, &mut rng) {
            Err(Error::NotFound { iterations, .. }) => assert!(iterations <= 200),
            other => panic!("expected NotFound, got {other:?}"),
        }
        let bad = PathPlannerSettings {
            check_step_rad: 0.0,
            ..set
        };
        assert!(matches!(
            plan_path(&c, &iso, &lo, &hi, &s, &g, &bad, &mut rng),
            Err(Error::Settings {
                field: "check_step_rad",
                ..
            })
        ));
    }
}
