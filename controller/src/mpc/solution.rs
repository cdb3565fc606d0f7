//! [`MpcSolution`] (the result of one solve) and [`MpcStats`] (counters over a run), kept apart.

use super::problem::{NU, NX, layout};
use robot::math::Vector6;

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MpcStatus {
    /// Clarabel reported `Solved`.
    Solved,
    /// Clarabel reported `AlmostSolved` (accepted).
    AlmostSolved,
    /// Clarabel failed; the solution is the previous one shifted by one node.
    FailedShifted,
    /// Clarabel failed and there was no previous solution; the inputs hold the weight statically.
    FailedNoFallback,
}

impl MpcStatus {
    /// Whether the solver's answer was used.
    pub fn is_solved(self) -> bool {
        matches!(self, MpcStatus::Solved | MpcStatus::AlmostSolved)
    }
}

/// Result of one MPC solve.
#[derive(Clone, Debug, PartialEq)]
pub struct MpcSolution {
    /// Outcome.
    pub status: MpcStatus,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Wall time of assembly plus solve, s.
    pub solve_time_s: f64,
    /// Inputs `u_0 .. u_{N-1}`.
    pub inputs: Vec<[f64; NU]>,
    /// Predicted states `x_1 .. x_N`.
    pub states: Vec<[f64; NX]>,
}

impl MpcSolution {
    /// Wrench `[f; tau]` of `foot` (0 left, 1 right) at node `k` (clamped to the horizon), world.
    pub fn wrench(&self, k: usize, foot: usize) -> Vector6<f64> {
        let u = &self.inputs[k.min(self.inputs.len() - 1)];
        let f = layout::force(foot);
        Vector6::from_column_slice(&u[f..f + 6])
    }

    /// The same plan one node later (the last node repeated): the fallback after a failed solve.
    pub fn shifted(&self) -> MpcSolution {
        let mut s = self.clone();
        if s.inputs.len() > 1 {
            s.inputs.remove(0);
            let last = *s.inputs.last().expect("non-empty");
            s.inputs.push(last);
            s.states.remove(0);
            let last = *s.states.last().expect("non-empty");
            s.states.push(last);
        }
        s.status = MpcStatus::FailedShifted;
        s
    }
}

/// Counters over a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MpcStats {
    /// Solves attempted.
    pub solves: usize,
    /// Solves whose answer was not used (fallback taken).
    pub failures: usize,
    /// Wall time of every solve, s.
    pub solve_times_s: Vec<f64>,
    /// Interior-point iterations of every solve.
    pub iterations: Vec<u32>,
}

impl MpcStats {
    /// Records one solve.
    pub fn record(&mut self, sol: &MpcSolution) {
        self.solves += 1;
        if !sol.status.is_solved() {
            self.failures += 1;
        }
        self.solve_times_s.push(sol.solve_time_s);
        self.iterations.push(sol.iterations);
    }

    /// Fraction of solves that succeeded (1 when there were none).
    pub fn success_ratio(&self) -> f64 {
        if self.solves == 0 {
            1.0
        } else {
            1.0 - self.failures as f64 / self.solves as f64
        }
    }

    /// The `p`-quantile of the solve times ([`robot::number::quantile_sorted`]), s; 0 when
    /// there were none.
    pub fn solve_time_quantile_s(&self, p: f64) -> f64 {
        if self.solve_times_s.is_empty() {
            return 0.0;
        }
        let mut sorted = self.solve_times_s.clone();
        sorted.sort_by(f64::total_cmp);
        robot::number::quantile_sorted(&sorted, p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solve_time_quantiles_sort_the_times_and_are_zero_without_solves() {
        let mut stats = MpcStats::default();
        assert_eq!(stats.solve_time_quantile_s(0.5), 0.0);
        stats.solve_times_s = (1..=100).rev().map(|x| x as f64).collect();
        assert_eq!(stats.solve_time_quantile_s(0.5), 50.5);
        assert!((stats.solve_time_quantile_s(0.99) - 99.01).abs() < 1e-9);
        assert_eq!(stats.solve_time_quantile_s(1.0), 100.0);
    }
}
