//! Zero wrench on a swing foot, eq. (planning_con10): `f = tau = 0` when the foot is not in contact.
//!
//! The QP keeps one structure for every gait phase (Clarabel cannot change cones in place), so the
//! constraint is one row `f_z <= f_bound` whose bound is `f_max` in stance and `0` in swing. With
//! the friction cone (`f_z >= |f_xy| / mu`) and the centre-of-pressure rows (`|tau| <= k f_z`) this
//! forces the whole wrench to zero.

use super::Triplets;
use robot::math::Vector6;

/// Rows per foot and node.
pub(crate) const ROWS: usize = 1;

/// Appends the normal-force bound row at `row` for the force starting at `col_f`.
pub(crate) fn push_rows(t: &mut Triplets, row: usize, col_f: usize) {
    t.push(row, col_f + 2, 1.0);
}

/// The row's right-hand side: `f_max` in stance, 0 in swing.
pub(crate) fn bound_n(in_contact: bool, max_normal_force_n: f64) -> f64 {
    if in_contact { max_normal_force_n } else { 0.0 }
}

/// Largest absolute entry of a wrench (what must be ~0 on a swing foot).
pub fn magnitude(wrench: &Vector6<f64>) -> f64 {
    wrench.amax()
}
