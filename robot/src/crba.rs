//! Composite Rigid Body Algorithm: the joint-space mass matrix.

use crate::data::Data;
use crate::error::Error;
use crate::kinematics::forward_kinematics_unchecked;
use crate::math::{DMatrix, Vector6};
use crate::model::Model;
use crate::spatial::{force_to_parent, force_transform_matrix, inertia_matrix};

/// Fills `data.composite_inertia` (body coordinates) after forward kinematics: the spatial inertia
/// of each body's subtree, `I^c_i = I_i + sum_children X*_{i<-j} I^c_j X*_{i<-j}^T`.
pub(crate) fn composite_inertias(model: &Model, data: &mut Data) {
    for (i, b) in model.bodies.iter().enumerate() {
        data.composite_inertia[i] = inertia_matrix(&b.inertia);
    }
    for i in (1..model.bodies.len()).rev() {
        let p = model.bodies[i].parent.expect("parent");
        let x = force_transform_matrix(&data.parent_from_body[i]);
        let ic = x * data.composite_inertia[i] * x.transpose();
        data.composite_inertia[p] += ic;
    }
}

/// Joint-space mass matrix `M(q)` (nv x nv) by the Composite Rigid Body Algorithm
/// (Featherstone, *Rigid Body Dynamics Algorithms*, sec. 6.2), floating base included.
/// Fills `data.mass_matrix` (both triangles) and `data.composite_inertia`.
pub fn crba<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d DMatrix<f64>, Error> {
    model.check_sizes(q, None, None)?;
    forward_kinematics_unchecked(model, data, q);
    composite_inertias(model, data);
    let m = &mut data.mass_matrix;
    m.fill(0.0);
    m.view_mut((0, 0), (6, 6))
        .copy_from(&data.composite_inertia[0]);
    for i in 1..model.bodies.len() {
        let ji = &model.joints[model.bodies[i].joint.expect("joint")];
        let s = Vector6::new(0.0, 0.0, 0.0, ji.axis.x, ji.axis.y, ji.axis.z);
        let mut f = data.composite_inertia[i] * s;
        m[(ji.idx_v, ji.idx_v)] = s.dot(&f);
        let mut cur = i;
        while let Some(p) = model.bodies[cur].parent {
            f = force_to_parent(&data.parent_from_body[cur], &f);
            cur = p;
            match model.bodies[cur].joint {
                Some(jc) => {
                    let jc = &model.joints[jc];
                    let sc = Vector6::new(0.0, 0.0, 0.0, jc.axis.x, jc.axis.y, jc.axis.z);
                    let val = sc.dot(&f);
                    m[(ji.idx_v, jc.idx_v)] = val;
                    m[(jc.idx_v, ji.idx_v)] = val;
                }
                None => {
                    for r in 0..6 {
                        m[(ji.idx_v, r)] = f[r];
                        m[(r, ji.idx_v)] = f[r];
                    }
                }
            }
        }
    }
    Ok(&data.mass_matrix)
}
