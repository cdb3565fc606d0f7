//! [`PlannerStats`]: stage timings (the paper's Table I layout) and work counters.

use crate::ik_sampling::SamplingCounts;
use serde::Serialize;

/// Timings and counters of one planner run.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct PlannerStats {
    /// IK sampling of the feasible regions, s.
    pub ik_s: f64,
    /// Arrangement of the regions (overlaps), s.
    pub overlap_s: f64,
    /// Tolerance circles, their exact IK + collision verification, s.
    pub circles_s: f64,
    /// Travel distances and stance selection (MIP or other method), s.
    pub mip_s: f64,
    /// Whole run, s.
    pub overall_s: f64,
    /// Sampling work summed over targets.
    pub sampling: SamplingCounts,
    /// Pieces in the arrangement.
    pub pieces: usize,
    /// Candidate stances in the selection instance.
    pub candidates: usize,
    /// Claims dropped by the exact verification at circle centres.
    pub claims_dropped: usize,
    /// MIP solves (sub-tour cut rounds).
    pub mip_solves: usize,
    /// Targets no heading tried keeps within the reach margin (no region cell holds it): their
    /// stances are planned without it.
    pub targets_without_margin: usize,
}

impl std::ops::AddAssign for SamplingCounts {
    fn add_assign(&mut self, o: Self) {
        self.cells_in_reach += o.cells_in_reach;
        self.cells_solved += o.cells_solved;
        self.ik_attempts += o.ik_attempts;
        self.ik_iterations += o.ik_iterations;
        self.collision_checks += o.collision_checks;
        self.cells_feasible += o.cells_feasible;
        self.margin_checks += o.margin_checks;
    }
}

impl PlannerStats {
    /// The stage timing table in the paper's Table I layout.
    pub fn table(&self) -> String {
        format!(
            "stage      time (s)\nIK         {:>8.3}\noverlap    {:>8.3}\ncircles    {:>8.3}\nMIP        {:>8.3}\noverall    {:>8.3}\n",
            self.ik_s, self.overlap_s, self.circles_s, self.mip_s, self.overall_s
        )
    }
}
