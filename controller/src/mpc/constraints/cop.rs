//! Centre of pressure inside the sole, and torsional friction.
//!
//! For a wrench `(f, tau)` at the sole centre, the CoP in the foot frame is
//! `(-tau_y' / f_z, tau_x' / f_z)` with `tau' = R_z(yaw_foot)^T tau`. Keeping it inside the box of
//! half sizes `(a L/2, a W/2)` is linear in the wrench:
//!
//! ```text
//! |  c tau_x + s tau_y | <= a W/2 f_z      (4 rows, two per line)
//! | -s tau_x + c tau_y | <= a L/2 f_z
//! |  tau_z             | <= mu_t f_z       (2 rows)
//! ```
//!
//! Rows have `b = 0` and Clarabel's nonnegative cone (`A x <= b`).

use super::Triplets;
use robot::math::Vector6;

/// Rows per foot and node.
pub(crate) const ROWS: usize = 6;

/// Sole box and torsion limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct CopLimits {
    /// Usable half length (x), m.
    pub half_length_m: f64,
    /// Usable half width (y), m.
    pub half_width_m: f64,
    /// Torsional coefficient, m.
    pub mu_torsion_m: f64,
}

/// Appends the six rows at `row` for the foot whose force starts at `col_f` (torque at `col_f + 3`).
pub(crate) fn push_rows(t: &mut Triplets, row: usize, col_f: usize, yaw_rad: f64, lim: &CopLimits) {
    let (s, c) = yaw_rad.sin_cos();
    let fz = col_f + 2;
    let tx = col_f + 3;
    let ty = col_f + 4;
    let tz = col_f + 5;
    for (k, sign) in [1.0, -1.0].into_iter().enumerate() {
        // Roll torque in the foot frame bounds the lateral CoP.
        let r = row + k;
        t.push(r, fz, -lim.half_width_m);
        t.push(r, tx, sign * c);
        t.push(r, ty, sign * s);
        // Pitch torque in the foot frame bounds the longitudinal CoP.
        let r = row + 2 + k;
        t.push(r, fz, -lim.half_length_m);
        t.push(r, tx, -sign * s);
        t.push(r, ty, sign * c);
        // Torsion.
        let r = row + 4 + k;
        t.push(r, fz, -lim.mu_torsion_m);
        t.push(r, tz, sign);
    }
}

/// Centre of pressure `(x, y)` in the foot frame of a sole-centre wrench (world axes); `None` when
/// the normal force is not positive.
pub fn centre_of_pressure_m(wrench: &Vector6<f64>, yaw_rad: f64) -> Option<(f64, f64)> {
    let fz = wrench[2];
    if fz <= 0.0 {
        return None;
    }
    let (s, c) = yaw_rad.sin_cos();
    let tx = c * wrench[3] + s * wrench[4];
    let ty = -s * wrench[3] + c * wrench[4];
    Some((-ty / fz, tx / fz))
}
