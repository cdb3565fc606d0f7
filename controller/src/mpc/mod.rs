//! Centroidal MPC (paper section IV, DESIGN.md section 5, notes/mpc.md layer M1): a convex QP with
//! second-order cones over a horizon of `N` nodes, solved by Clarabel.
//!
//! - State `x = [theta (roll, pitch, yaw), r (CoM), h (angular momentum about the CoM), rdot]`,
//!   12 entries, world axes.
//! - Input `u = [f_L, tau_L, f_R, tau_R]`, the 6-D wrench on each sole at its centre, world axes.
//! - Dynamics eq. (momentrate), linearised about the reference: `M rddot = M g + sum f_i`,
//!   `hdot = sum (c_i - r_ref) x f_i + tau_i`, `thetadot = R_z(yaw_ref)^T I^-1 h`.
//! - Constraints: friction cone eq. (planning_con12) as a Clarabel second-order cone, zero wrench on a
//!   swing foot eq. (planning_con10), centre of pressure inside the sole, torsional friction.
//! - Objective: the paper's `sum |x - x_des|_Q^2 + |u - u_des|_R^2 + |x_N - x_N_des|_P^2`.
//!
//! Files: [`problem`] (the data of one solve), `dynamics` (discrete model), `qp` (assembly of
//! `P, q, A, b` and cones), [`constraints`] (one file per constraint), [`solver`] (the persistent
//! Clarabel instance), [`solution`] (results and statistics).

pub mod constraints;
pub(crate) mod dynamics;
pub mod problem;
pub(crate) mod qp;
pub mod solution;
pub mod solver;

pub(crate) use problem::NX;
pub use problem::{CentroidalProblem, MpcNode, MpcSettings, MpcWeights};
pub use solution::{MpcSolution, MpcStats, MpcStatus};
pub use solver::MpcSolver;
