//! Friction cone, eq. (planning_con12): `mu f_z - sqrt(f_x^2 + f_y^2) >= 0`, as Clarabel's
//! second-order cone `s = (mu f_z, f_x, f_y)`, `|(s_1, s_2)| <= s_0`. Flat ground, normal = world z.
//! Rows: `A = -[mu e_fz; e_fx; e_fy]`, `b = 0`, so `s = -A x = (mu f_z, f_x, f_y)`.

use super::Triplets;
use robot::math::Vector3;

/// Rows per foot and node.
pub(crate) const ROWS: usize = 3;

/// Appends the three cone rows starting at `row` for the force whose first variable is `col_f`.
pub(crate) fn push_rows(t: &mut Triplets, row: usize, col_f: usize, mu: f64) {
    t.push(row, col_f + 2, -mu);
    t.push(row + 1, col_f, -1.0);
    t.push(row + 2, col_f + 1, -1.0);
}

/// Cone residual `|f_xy| - mu f_z`: `<= 0` inside the cone.
pub fn residual(force_n: &Vector3<f64>, mu: f64) -> f64 {
    (force_n.x * force_n.x + force_n.y * force_n.y).sqrt() - mu * force_n.z
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn residual_sign() {
        assert!(residual(&Vector3::new(0.1, 0.0, 1.0), 0.5) < 0.0);
        assert!(residual(&Vector3::new(0.6, 0.0, 1.0), 0.5) > 0.0);
        assert!((residual(&Vector3::new(0.3, 0.4, 1.0), 0.5)).abs() < 1e-12);
    }
}
