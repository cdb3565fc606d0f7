//! Stance selection and ordering (paper section III.C): the instance, its objective, and the
//! solvers: the MIP in two formulations ([`mip`]), the exact brute force for small instances
//! ([`brute_force`]), the greedy + local-search start ([`heuristic`]) and the naive baseline
//! ([`baseline`]).

pub mod baseline;
pub mod brute_force;
pub mod heuristic;
pub mod mip;

use crate::error::Error;
use serde::Serialize;

/// One selection problem. Nodes: 0 is the start, `1..=m` the candidates (candidate `k` is node
/// `k + 1`), `m + 1` the end.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SelectionInstance {
    /// Number of targets to cover.
    pub n_targets: usize,
    /// Targets served by each candidate (the coverage matrix `W`, by rows of candidates).
    pub cover: Vec<Vec<usize>>,
    /// Whether each candidate lies in an overlapped region (the set `O`).
    pub in_overlap: Vec<bool>,
    /// Node-to-node travel distance `d_ij` (obstacle-aware), m, `(m + 2) x (m + 2)`.
    pub dist_m: Vec<Vec<f64>>,
    /// Node-to-node travel time, s, `(m + 2) x (m + 2)`: the route's predicted leg times, or the
    /// paper's `d_ij / v`.
    pub travel_time_s: Vec<Vec<f64>>,
    /// Cost of stopping at each candidate, s: its predicted stance time, or the paper's `alpha`.
    pub stop_time_s: Vec<f64>,
    /// Bonus `lambda` for a stop in `O`, s.
    pub overlap_bonus_s: f64,
}

/// A solved selection: the ordered candidates and the quality certificate.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Selection {
    /// Candidates visited, in order.
    pub route: Vec<usize>,
    /// Objective of `route`, s.
    pub objective: f64,
    /// Best proven lower bound on the optimum, s (`-inf` when none).
    pub bound: f64,
    /// Relative gap `(objective - bound) / |objective|`.
    pub gap: f64,
    /// Whether the solver proved `route` optimal (within its gap tolerance).
    pub proven_optimal: bool,
    /// Which method produced it.
    pub method: String,
    /// MIP solves (cut rounds) used; 0 for non-MIP methods.
    pub solves: usize,
}

impl Selection {
    /// A selection with a bound; computes the gap.
    pub fn new(route: Vec<usize>, objective: f64, bound: f64, proven: bool, method: &str) -> Self {
        let bound = bound.min(objective);
        let gap = if bound.is_finite() {
            ((objective - bound) / objective.abs().max(1e-9)).max(0.0)
        } else {
            f64::INFINITY
        };
        Self {
            route,
            objective,
            bound,
            gap,
            proven_optimal: proven,
            method: method.to_string(),
            solves: 0,
        }
    }
}

impl SelectionInstance {
    /// Number of candidates `m`.
    pub fn m(&self) -> usize {
        self.cover.len()
    }

    /// Checks sizes and that every target can be covered.
    pub fn validate(&self) -> Result<(), Error> {
        let m = self.m();
        if self.in_overlap.len() != m {
            return Err(Error::Instance(
                "in_overlap length differs from candidates".into(),
            ));
        }
        if self.dist_m.len() != m + 2 || self.dist_m.iter().any(|r| r.len() != m + 2) {
            return Err(Error::Instance(format!(
                "distance matrix must be {0} x {0}",
                m + 2
            )));
        }
        if self.travel_time_s.len() != m + 2 || self.travel_time_s.iter().any(|r| r.len() != m + 2)
        {
            return Err(Error::Instance(format!(
                "travel time matrix must be {0} x {0}",
                m + 2
            )));
        }
        if self.stop_time_s.len() != m {
            return Err(Error::Instance(
                "stop_time_s length differs from candidates".into(),
            ));
        }
        let bad = |v: &f64| !v.is_finite() || *v < 0.0;
        if self.dist_m.iter().flatten().any(bad) {
            return Err(Error::Instance("distances must be finite and >= 0".into()));
        }
        if self.travel_time_s.iter().flatten().any(bad) || self.stop_time_s.iter().any(bad) {
            return Err(Error::Instance("times must be finite and >= 0".into()));
        }
        let mut covered = vec![false; self.n_targets];
        for c in &self.cover {
            for &t in c {
                if t >= self.n_targets {
                    return Err(Error::Instance(format!("target {t} out of range")));
                }
                covered[t] = true;
            }
        }
        if let Some(t) = covered.iter().position(|c| !c) {
            return Err(Error::Instance(format!("no candidate serves target {t}")));
        }
        Ok(())
    }

    /// Cost of stopping at candidate `k`: its stop time less the overlap bonus when `k` is in
    /// `O`, s.
    pub fn stop_cost(&self, k: usize) -> f64 {
        self.stop_time_s[k]
            - if self.in_overlap[k] {
                self.overlap_bonus_s
            } else {
                0.0
            }
    }

    /// Travel time between nodes, s.
    pub fn travel_s(&self, a: usize, b: usize) -> f64 {
        self.travel_time_s[a][b]
    }

    /// Objective of visiting `route` (candidates in order) from the start to the end:
    /// `sum_i stop_i z_i + sum o_ij t_ij - lambda * sum_{i in O} z_i`, s (the paper's
    /// `alpha * sum z + (1 / v) * sum o_ij d_ij - lambda * sum_{i in O} z_i` with the constant
    /// costs).
    pub fn objective(&self, route: &[usize]) -> f64 {
        let end = self.m() + 1;
        let mut prev = 0;
        let mut total = 0.0;
        for &k in route {
            total += self.stop_cost(k) + self.travel_s(prev, k + 1);
            prev = k + 1;
        }
        total + self.travel_s(prev, end)
    }

    /// Whether `route` serves every target.
    pub fn covers_all(&self, route: &[usize]) -> bool {
        let mut covered = vec![false; self.n_targets];
        for &k in route {
            for &t in &self.cover[k] {
                covered[t] = true;
            }
        }
        covered.iter().all(|&c| c)
    }

    /// The coverage matrix `W` as `n_targets x m` of 0/1.
    pub fn coverage_matrix(&self) -> Vec<Vec<u8>> {
        let mut w = vec![vec![0u8; self.m()]; self.n_targets];
        for (k, c) in self.cover.iter().enumerate() {
            for &t in c {
                w[t][k] = 1;
            }
        }
        w
    }
}

/// The paper's travel times `d_ij / v`, s.
pub fn constant_travel_times(dist_m: &[Vec<f64>], walking_speed_mps: f64) -> Vec<Vec<f64>> {
    dist_m
        .iter()
        .map(|r| r.iter().map(|d| d / walking_speed_mps).collect())
        .collect()
}

/// Random selection instances for tests and benches.
pub mod testing {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A random instance (seeded): `m` candidates on an ellipse around a car-sized body, each
    /// serving a run of one to three neighbouring targets; start and end at random points.
    pub fn random_instance(m: usize, n_targets: usize, seed: u64) -> SelectionInstance {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut pts = vec![[rng.gen_range(-3.0..3.0), rng.gen_range(-3.0..3.0)]];
        let mut cover = Vec::new();
        for _ in 0..m {
            let a: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
            pts.push([2.0 * a.cos(), 1.2 * a.sin()]);
            let first = rng.gen_range(0..n_targets);
            let len = rng.gen_range(1..=3.min(n_targets));
            let mut c: Vec<usize> = (0..len).map(|d| (first + d) % n_targets).collect();
            c.sort_unstable();
            c.dedup();
            cover.push(c);
        }
        // Make sure every target is served.
        for t in 0..n_targets {
            if !cover.iter().any(|c| c.contains(&t)) {
                let k = rng.gen_range(0..m);
                cover[k].push(t);
                cover[k].sort_unstable();
            }
        }
        pts.push([rng.gen_range(-3.0..3.0), rng.gen_range(-3.0..3.0)]);
        let n = pts.len();
        let dist_m: Vec<Vec<f64>> = (0..n)
            .map(|a| {
                (0..n)
                    .map(|b| (pts[a][0] - pts[b][0]).hypot(pts[a][1] - pts[b][1]))
                    .collect()
            })
            .collect();
        let in_overlap = cover.iter().map(|c| c.len() >= 2).collect();
        let travel_time_s = constant_travel_times(&dist_m, 0.3);
        SelectionInstance {
            n_targets,
            stop_time_s: vec![10.0; cover.len()],
            cover,
            in_overlap,
            dist_m,
            travel_time_s,
            overlap_bonus_s: 1.0,
        }
    }
}
