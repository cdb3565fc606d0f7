//! Assembly of the MPC's conic QP in Clarabel's form:
//! `min 1/2 z^T P z + q^T z  s.t.  A z + s = b,  s in K`.
//!
//! Variables `z = [u_0, x_1, u_1, x_2, ..., u_{N-1}, x_N]` (inputs and states interleaved, so the
//! KKT matrix is banded). Rows, in cone order:
//! 1. `ZeroCone(NX N)`: dynamics `x_{k+1} - A_k x_k - B_k u_k = d_k` (with `x_0` moved to `b`).
//! 2. `NonnegativeCone(7 * 2N)`: per node and foot, the normal-force bound ([`zero_wrench`]) and the
//!    centre-of-pressure and torsion rows ([`cop`]); with an ankle budget, 4 more per node and foot
//!    ([`ankle_torque`], `11 * 2N` in all).
//! 3. `2N` x `SecondOrderConeT(3)`: the friction cones ([`friction_cone`]).
//!
//! The sparsity pattern depends only on `N`: every foot has all its rows at every node, contact or
//! not, and explicit zeros are kept. So one Clarabel instance can be updated in place.
#![allow(non_snake_case)]

use super::constraints::{Triplets, ankle_torque, cop, friction_cone, zero_wrench};
use super::dynamics::node_dynamics;
use super::problem::{CentroidalProblem, MpcSettings, NU, NX, layout};
use clarabel::algebra::CscMatrix;
use clarabel::solver::SupportedConeT;
use robot::math::Vector3;

/// Variables per node (one input and the following state).
pub(crate) const NZ_NODE: usize = NU + NX;
/// Nonnegative rows per foot and node under `settings`.
pub(crate) fn nonneg_rows(settings: &MpcSettings) -> usize {
    let ankle = if settings.ankle_torque.is_some() {
        ankle_torque::ROWS
    } else {
        0
    };
    zero_wrench::ROWS + cop::ROWS + ankle
}

/// Column of `u_k`.
pub(crate) fn col_u(k: usize) -> usize {
    k * NZ_NODE
}

/// Column of `x_{k+1}` (the state at the end of node `k`).
pub(crate) fn col_x_next(k: usize) -> usize {
    k * NZ_NODE + NU
}

/// The assembled problem.
#[derive(Clone, Debug)]
pub(crate) struct QpData {
    /// Quadratic cost, upper triangle (diagonal here).
    pub P: CscMatrix<f64>,
    /// Linear cost.
    pub q: Vec<f64>,
    /// Constraint matrix.
    pub A: CscMatrix<f64>,
    /// Constraint right-hand side.
    pub b: Vec<f64>,
    /// Cones, in row order.
    pub cones: Vec<SupportedConeT<f64>>,
}

/// Reference input of node `k`: the weight shared equally by the feet in contact.
pub(crate) fn reference_input(problem: &CentroidalProblem, k: usize) -> [f64; NU] {
    let node = &problem.nodes[k];
    let n = node.contact.iter().filter(|c| **c).count();
    let mut u = [0.0; NU];
    if n > 0 {
        let fz = -problem.mass_kg * problem.gravity_mps2.z / n as f64;
        for (foot, c) in node.contact.iter().enumerate() {
            if *c {
                u[layout::force(foot) + 2] = fz;
            }
        }
    }
    u
}

/// The diagonals of the state and input weights: per state `Q`, per input `R`.
fn weight_diagonals(w: &super::problem::MpcWeights) -> ([f64; NX], [f64; NU]) {
    let mut qdiag = [0.0; NX];
    qdiag[layout::THETA..layout::THETA + 3].copy_from_slice(&w.theta);
    qdiag[layout::POS..layout::POS + 3].copy_from_slice(&w.position);
    qdiag[layout::H..layout::H + 3].copy_from_slice(&w.angular_momentum);
    qdiag[layout::VEL..layout::VEL + 3].copy_from_slice(&w.velocity);
    let mut rdiag = [0.0; NU];
    for foot in 0..2 {
        for i in 0..3 {
            rdiag[layout::force(foot) + i] = w.force;
            rdiag[layout::torque(foot) + i] = w.torque;
        }
    }
    (qdiag, rdiag)
}

/// Assembles `P, q, A, b` and the cones of `problem`.
pub(crate) fn assemble(
    problem: &CentroidalProblem,
    settings: &MpcSettings,
) -> crate::Result<QpData> {
    let n = settings.horizon_nodes;
    if problem.nodes.len() != n {
        return Err(crate::Error::DimensionMismatch {
            what: "MPC nodes",
            expected: n,
            got: problem.nodes.len(),
        });
    }
    let nz = n * NZ_NODE;
    let w = &settings.weights;
    let (qdiag, rdiag) = weight_diagonals(w);
    // Cost.
    let mut pd = Vec::with_capacity(nz);
    let mut q = vec![0.0; nz];
    for k in 0..n {
        let u_ref = reference_input(problem, k);
        for i in 0..NU {
            pd.push(rdiag[i]);
            q[col_u(k) + i] = -rdiag[i] * u_ref[i];
        }
        let scale = if k + 1 == n { w.terminal_scale } else { 1.0 };
        for i in 0..NX {
            let wq = qdiag[i] * scale;
            pd.push(wq);
            q[col_x_next(k) + i] = -wq * problem.nodes[k].x_ref[i];
        }
    }
    let idx: Vec<usize> = (0..nz).collect();
    let P = CscMatrix::new_from_triplets(nz, nz, idx.clone(), idx, pd);

    // Constraints.
    let n_eq = NX * n;
    let nonneg_per_foot = nonneg_rows(settings);
    let n_nonneg = nonneg_per_foot * 2 * n;
    let n_soc = friction_cone::ROWS * 2 * n;
    let m = n_eq + n_nonneg + n_soc;
    let mut t = Triplets::default();
    let mut b = vec![0.0; m];
    let cop_lim = cop::CopLimits {
        half_length_m: settings.sole_half_length_m * settings.cop_margin,
        half_width_m: settings.sole_half_width_m * settings.cop_margin,
        mu_torsion_m: settings.mu_torsion_m,
    };
    for k in 0..n {
        let node = &problem.nodes[k];
        // Linearisation point: the state at the start of the node.
        let (yaw_ref, r_ref) = if k == 0 {
            (
                problem.x0[layout::THETA + 2],
                Vector3::from_column_slice(&problem.x0[layout::POS..layout::POS + 3]),
            )
        } else {
            let x = &problem.nodes[k - 1].x_ref;
            (
                x[layout::THETA + 2],
                Vector3::from_column_slice(&x[layout::POS..layout::POS + 3]),
            )
        };
        let dynm = node_dynamics(
            problem.mass_kg,
            &problem.inertia_in_heading,
            yaw_ref,
            &r_ref,
            &node.foot_m,
            &problem.gravity_mps2,
            settings.dt_s,
        );
        // Dynamics rows: x_{k+1} - A x_k - B u_k = d (+ A x_0 for k = 0).
        let row0 = NX * k;
        for i in 0..NX {
            let r = row0 + i;
            for j in 0..NU {
                if structural_b(i, j) {
                    t.push(r, col_u(k) + j, -dynm.b[i][j]);
                }
            }
            t.push(r, col_x_next(k) + i, 1.0);
            let mut rhs = dynm.d[i];
            if k == 0 {
                rhs += (0..NX).map(|j| dynm.a[i][j] * problem.x0[j]).sum::<f64>();
            } else {
                for j in 0..NX {
                    if structural_a(i, j) {
                        t.push(r, col_x_next(k - 1) + j, -dynm.a[i][j]);
                    }
                }
            }
            b[r] = rhs;
        }
        for foot in 0..2 {
            let col_f = col_u(k) + layout::force(foot);
            let r_nn = n_eq + nonneg_per_foot * (2 * k + foot);
            let yaw = node.foot_yaw_rad[foot];
            zero_wrench::push_rows(&mut t, r_nn, col_f); // eq. (planning_con10)
            b[r_nn] = zero_wrench::bound_n(node.contact[foot], settings.max_normal_force_n);
            cop::push_rows(&mut t, r_nn + 1, col_f, yaw, &cop_lim);
            if let Some(lim) = &settings.ankle_torque {
                let r_a = r_nn + zero_wrench::ROWS + cop::ROWS;
                ankle_torque::push_rows(&mut t, r_a, col_f, foot, yaw, lim);
                b[r_a..r_a + ankle_torque::ROWS].fill(ankle_torque::bound_nm(lim));
            }
            let r_soc = n_eq + n_nonneg + friction_cone::ROWS * (2 * k + foot);
            friction_cone::push_rows(&mut t, r_soc, col_f, settings.mu); // eq. (planning_con12)
        }
    }
    let A = CscMatrix::new_from_triplets(m, nz, t.rows, t.cols, t.vals);
    let mut cones = vec![
        SupportedConeT::ZeroConeT(n_eq),
        SupportedConeT::NonnegativeConeT(n_nonneg),
    ];
    cones.extend((0..2 * n).map(|_| SupportedConeT::SecondOrderConeT(friction_cone::ROWS)));
    Ok(QpData { P, q, A, b, cones })
}

/// Whether `A[i][j]` of the node dynamics is part of the fixed pattern (identity, orientation from
/// angular momentum, position from velocity).
fn structural_a(i: usize, j: usize) -> bool {
    i == j
        || ((layout::THETA..layout::THETA + 3).contains(&i)
            && (layout::H..layout::H + 3).contains(&j))
        || ((layout::POS..layout::POS + 3).contains(&i) && j == i + 6)
}

/// Whether `B[i][j]` is part of the fixed pattern (moment arms and torques into `h`, forces into
/// `rdot`).
fn structural_b(i: usize, j: usize) -> bool {
    let foot_off = j % 6;
    let is_force = foot_off < 3;
    if (layout::H..layout::H + 3).contains(&i) {
        is_force || foot_off - 3 == i - layout::H
    } else if (layout::VEL..layout::VEL + 3).contains(&i) {
        is_force && foot_off == i - layout::VEL
    } else {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mpc::dynamics::node_dynamics;
    use robot::math::Matrix3;

    #[test]
    fn structural_pattern_covers_every_nonzero() {
        let feet = [Vector3::new(0.3, 0.1, 0.0), Vector3::new(-0.2, -0.1, 0.0)];
        let inertia = Matrix3::new(3.0, 0.1, 0.2, 0.1, 2.5, 0.05, 0.2, 0.05, 1.0);
        let d = node_dynamics(
            50.0,
            &inertia,
            0.7,
            &Vector3::new(0.1, 0.0, 0.8),
            &feet,
            &Vector3::new(0.0, 0.0, -9.81),
            0.05,
        );
        for i in 0..NX {
            for j in 0..NX {
                assert!(structural_a(i, j) || d.a[i][j] == 0.0, "A[{i}][{j}]");
            }
            for j in 0..NU {
                assert!(structural_b(i, j) || d.b[i][j] == 0.0, "B[{i}][{j}]");
            }
        }
    }
}
