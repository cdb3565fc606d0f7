//! [`Data`]: the per-evaluation workspace of the algorithms (Pinocchio's `Data`).

use crate::math::{DMatrix, DVector, Isometry3, Matrix3xX, Matrix6, Matrix6xX, Vector3, Vector6};
use crate::model::Model;

/// Buffers and results of the algorithms for one model. One `Data` per thread.
///
/// Each field says which algorithm fills it; a field is stale until that algorithm has run on the
/// current configuration.
#[derive(Clone, Debug)]
pub struct Data {
    /// Body poses in their parent body frame (`forward_kinematics`).
    pub parent_from_body: Vec<Isometry3<f64>>,
    /// Body poses in the world (`forward_kinematics`), Pinocchio's `oMi`.
    pub world_from_body: Vec<Isometry3<f64>>,
    /// Frame poses in the world (`forward_kinematics`), Pinocchio's `oMf`.
    pub world_from_frame: Vec<Isometry3<f64>>,
    /// Body spatial velocities in body coordinates (`rnea`).
    pub v: Vec<Vector6<f64>>,
    /// Body spatial accelerations in body coordinates, gravity included (`rnea`).
    pub a: Vec<Vector6<f64>>,
    /// Forces transmitted through each body's joint, body coordinates (`rnea`).
    pub f: Vec<Vector6<f64>>,
    /// Generalized forces of the last `rnea` call, size `nv`.
    pub tau: DVector<f64>,
    /// Joint-space mass matrix, `nv x nv`, both triangles filled (`crba`).
    pub mass_matrix: DMatrix<f64>,
    /// Composite rigid-body inertias in body coordinates (`crba`, `centroidal_momentum_matrix`).
    pub composite_inertia: Vec<Matrix6<f64>>,
    /// Centroidal momentum matrix `A_q`, `6 x nv` (`centroidal_momentum_matrix`), paper eq. (cmcal).
    pub ag: Matrix6xX<f64>,
    /// Centroidal momentum `[M rdot; h]` about the CoM, world axes (`centroidal_momentum`).
    pub hg: Vector6<f64>,
    /// Centre of mass in the world (`center_of_mass`).
    pub com: Vector3<f64>,
    /// CoM Jacobian, `3 x nv` (`com_jacobian`).
    pub jcom: Matrix3xX<f64>,
}

impl Data {
    /// Allocates every buffer for `model`.
    pub fn new(model: &Model) -> Self {
        let nb = model.bodies.len();
        let nv = model.nv;
        Self {
            parent_from_body: vec![Isometry3::identity(); nb],
            world_from_body: vec![Isometry3::identity(); nb],
            world_from_frame: vec![Isometry3::identity(); model.frames.len()],
            v: vec![Vector6::zeros(); nb],
            a: vec![Vector6::zeros(); nb],
            f: vec![Vector6::zeros(); nb],
            tau: DVector::zeros(nv),
            mass_matrix: DMatrix::zeros(nv, nv),
            composite_inertia: vec![Matrix6::zeros(); nb],
            ag: Matrix6xX::zeros(nv),
            hg: Vector6::zeros(),
            com: Vector3::zeros(),
            jcom: Matrix3xX::zeros(nv),
        }
    }
}
