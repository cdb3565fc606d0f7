//! [`MpcSolver`]: one persistent Clarabel instance, updated in place each solve (the QP's pattern
//! is fixed, see `qp`). Clarabel has no warm start; reuse saves allocation and the
//! symbolic factorisation. On a failed solve the previous plan is shifted by one node and counted.

use super::problem::{CentroidalProblem, MpcSettings, NU, NX};
use super::qp::{assemble, col_u, col_x_next, reference_input};
use super::solution::{MpcSolution, MpcStats, MpcStatus};
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus,
};
use std::time::Instant;

/// The MPC's solver state.
pub struct MpcSolver {
    settings: MpcSettings,
    clarabel: DefaultSettings<f64>,
    solver: Option<DefaultSolver<f64>>,
    last: Option<MpcSolution>,
    /// Counters over every solve so far.
    pub stats: MpcStats,
}

impl std::fmt::Debug for MpcSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MpcSolver")
            .field("settings", &self.settings)
            .field("stats", &self.stats)
            .finish_non_exhaustive()
    }
}

impl MpcSolver {
    /// A solver for problems shaped by `settings` (validated here).
    pub fn new(settings: MpcSettings) -> crate::Result<Self> {
        settings.validate()?;
        let clarabel = DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .max_iter(settings.max_iterations)
            .tol_gap_abs(settings.tolerance)
            .tol_gap_rel(settings.tolerance)
            .tol_feas(settings.tolerance)
            // Clarabel refines each KKT solve to 1e-13 / 1e-12 by default; 1e-8 is far below the
            // solve tolerance and cut the median MPC solve from 1.6 to 1.0 ms (p99 5.6 -> 1.3
            // ms), with the same walk-trial outcomes (final poses within about 10 um).
            .iterative_refinement_reltol(1e-8)
            .iterative_refinement_abstol(1e-8)
            .build()
            .map_err(|e| crate::Error::Settings {
                field: "mpc (clarabel)",
                problem: e.to_string(),
            })?;
        Ok(Self {
            settings,
            clarabel,
            solver: None,
            last: None,
            stats: MpcStats::default(),
        })
    }

    /// The settings in use.
    pub fn settings(&self) -> &MpcSettings {
        &self.settings
    }

    /// Replaces the objective weights from the next solve on (the sparsity of the cost does not
    /// change, so the persistent solver is updated in place).
    pub(crate) fn set_weights(&mut self, weights: crate::mpc::MpcWeights) {
        self.settings.weights = weights;
    }

    /// The last solution returned.
    pub fn last_solution(&self) -> Option<&MpcSolution> {
        self.last.as_ref()
    }

    /// Solves `problem`. Bad input (wrong node count) is an `Err`; a solve that ran but failed
    /// returns the shifted previous plan with a failed status.
    pub fn solve(&mut self, problem: &CentroidalProblem) -> crate::Result<MpcSolution> {
        let t0 = Instant::now();
        let qp = assemble(problem, &self.settings)?;
        let reuse = !self.settings.rebuild_each_solve && self.solver.is_some();
        if reuse {
            let s = self.solver.as_mut().expect("checked");
            s.update_data(&qp.P, &qp.q, &qp.A, &qp.b)
                .map_err(|e| crate::Error::Update(e.to_string()))?;
        } else {
            self.solver = Some(DefaultSolver::new(
                &qp.P,
                &qp.q,
                &qp.A,
                &qp.b,
                &qp.cones,
                self.clarabel.clone(),
            )?);
        }
        let s = self.solver.as_mut().expect("set above");
        s.solve();
        let status = s.solution.status;
        let iterations = s.solution.iterations;
        let ok = matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved)
            && s.solution.x.iter().all(|v| v.is_finite());
        let n = self.settings.horizon_nodes;
        let mut sol = if ok {
            let x = &s.solution.x;
            let mut inputs = Vec::with_capacity(n);
            let mut states = Vec::with_capacity(n);
            for k in 0..n {
                let mut u = [0.0; NU];
                u.copy_from_slice(&x[col_u(k)..col_u(k) + NU]);
                let mut xs = [0.0; NX];
                xs.copy_from_slice(&x[col_x_next(k)..col_x_next(k) + NX]);
                inputs.push(u);
                states.push(xs);
            }
            MpcSolution {
                status: if status == SolverStatus::Solved {
                    MpcStatus::Solved
                } else {
                    MpcStatus::AlmostSolved
                },
                iterations,
                solve_time_s: 0.0,
                inputs,
                states,
            }
        } else {
            // A failed in-place solve may have left the instance in a bad state: rebuild next time.
            self.solver = None;
            match &self.last {
                Some(prev) => prev.shifted(),
                None => MpcSolution {
                    status: MpcStatus::FailedNoFallback,
                    iterations,
                    solve_time_s: 0.0,
                    inputs: (0..n).map(|k| reference_input(problem, k)).collect(),
                    states: problem.nodes.iter().map(|nd| nd.x_ref).collect(),
                },
            }
        };
        sol.iterations = iterations;
        sol.solve_time_s = t0.elapsed().as_secs_f64();
        self.stats.record(&sol);
        self.last = Some(sol.clone());
        Ok(sol)
    }
}
