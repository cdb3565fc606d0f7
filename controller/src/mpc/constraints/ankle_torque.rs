//! Ankle torque inside the budget of the two motors that drive an ankle's pitch and roll.
//!
//! On the hardware each ankle's pitch and roll joints share two motors through a linkage,
//! `|tau_pitch| + |tau_roll| <= 2 m_peak` ([`robot::actuators::AnkleLinkage`]). A stance foot's
//! ankle carries the moment of the ground wrench about the ankle's joint centre (the foot's own
//! inertia is negligible). For a sole-centre wrench `(f, tau)` (world axes), the sole flat on the
//! ground with yaw `psi`, and the sole centre at `r` from the ankle in the foot frame, with primes
//! for foot-frame components (`v' = R_z(psi)^T v`):
//!
//! ```text
//! tau_roll  = tau'_x + r_y f'_z - r_z f'_y
//! tau_pitch = tau'_y + r_z f'_x - r_x f'_z
//! | +-tau_roll +-tau_pitch | <= a tau_max        (4 rows)
//! ```
//!
//! `tau_max = 2 m_peak`, `a` the margin left for the joint PD on top of the planned wrench. The
//! rows are linear in the wrench with `b = a tau_max`; a swing foot's zero wrench meets them.
//! Without these rows the centre-of-pressure box alone (its front edge 0.15 m ahead of Kuavo's
//! ankle) let the plan ask 70 N m of a 54 N m pair at push-off.

use super::Triplets;
use robot::math::Vector6;
use serde::{Deserialize, Serialize};

/// Rows per foot and node.
pub(crate) const ROWS: usize = 4;

/// The ankle budget and where the sole centre is from each ankle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnkleTorqueLimits {
    /// The pair's budget `tau_max = 2 m_peak` on `|tau_pitch| + |tau_roll|`, N m.
    pub budget_nm: f64,
    /// Share of the budget the plan may use (the rest is left to the joint PD). Default 0.8.
    pub margin: f64,
    /// Sole centre from the ankle's joint centre, foot frame, `[left, right]`, m.
    pub sole_from_ankle_m: [[f64; 3]; 2],
}

/// The foot-frame coefficients of `(f_x, f_y, f_z, tau_x, tau_y)` (world) in the roll and pitch
/// torques about the ankle, for yaw `yaw_rad` and sole offset `r`.
fn coefficients(yaw_rad: f64, r: &[f64; 3]) -> [[f64; 5]; 2] {
    let (s, c) = yaw_rad.sin_cos();
    // f'_x = c f_x + s f_y, f'_y = -s f_x + c f_y, tau'_x = c tau_x + s tau_y,
    // tau'_y = -s tau_x + c tau_y.
    let roll = [r[2] * s, -r[2] * c, r[1], c, s];
    let pitch = [r[2] * c, r[2] * s, -r[0], -s, c];
    [roll, pitch]
}

/// Appends the four rows at `row` for foot `foot` (0 left, 1 right) whose force starts at `col_f`
/// (torque at `col_f + 3`); their right-hand side is [`bound_nm`].
pub(crate) fn push_rows(
    t: &mut Triplets,
    row: usize,
    col_f: usize,
    foot: usize,
    yaw_rad: f64,
    lim: &AnkleTorqueLimits,
) {
    let [roll, pitch] = coefficients(yaw_rad, &lim.sole_from_ankle_m[foot]);
    let cols = [col_f, col_f + 1, col_f + 2, col_f + 3, col_f + 4];
    for (k, (sr, sp)) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
        .into_iter()
        .enumerate()
    {
        for (i, &col) in cols.iter().enumerate() {
            t.push(row + k, col, sr * roll[i] + sp * pitch[i]);
        }
    }
}

/// The rows' right-hand side, N m.
pub(crate) fn bound_nm(lim: &AnkleTorqueLimits) -> f64 {
    lim.margin * lim.budget_nm
}

/// `(tau_roll, tau_pitch)` about foot `foot`'s ankle of the sole-centre wrench `wrench` (world
/// axes) of a foot with yaw `yaw_rad`, N m.
pub fn ankle_torques_nm(
    wrench: &Vector6<f64>,
    yaw_rad: f64,
    foot: usize,
    lim: &AnkleTorqueLimits,
) -> (f64, f64) {
    let [roll, pitch] = coefficients(yaw_rad, &lim.sole_from_ankle_m[foot]);
    let w = [wrench[0], wrench[1], wrench[2], wrench[3], wrench[4]];
    let dot = |a: &[f64; 5]| a.iter().zip(&w).map(|(x, y)| x * y).sum::<f64>();
    (dot(&roll), dot(&pitch))
}

#[cfg(test)]
mod tests {
    use super::*;
    use robot::math::{Matrix3, Vector3};

    /// The moment about the ankle by the cross product, in the foot frame.
    fn by_cross_product(w: &Vector6<f64>, yaw: f64, r_foot: [f64; 3]) -> (f64, f64) {
        let rz = Matrix3::new(
            yaw.cos(),
            -yaw.sin(),
            0.0,
            yaw.sin(),
            yaw.cos(),
            0.0,
            0.0,
            0.0,
            1.0,
        );
        let f = Vector3::new(w[0], w[1], w[2]);
        let tau = Vector3::new(w[3], w[4], w[5]);
        let r = rz * Vector3::from(r_foot);
        let m = rz.transpose() * (tau + r.cross(&f));
        (m.x, m.y)
    }

    #[test]
    fn the_rows_give_the_moment_about_the_ankle() {
        let lim = AnkleTorqueLimits {
            budget_nm: 54.0,
            margin: 0.8,
            sole_from_ankle_m: [[0.0488, 0.01, -0.0595], [0.0488, -0.01, -0.0595]],
        };
        let w = Vector6::new(30.0, -20.0, 480.0, 4.0, -7.0, 1.5);
        for (foot, yaw) in [(0, 0.0), (1, 0.7), (0, -2.5)] {
            let (roll, pitch) = ankle_torques_nm(&w, yaw, foot, &lim);
            let (ex, ey) = by_cross_product(&w, yaw, lim.sole_from_ankle_m[foot]);
            assert!((roll - ex).abs() < 1e-12 && (pitch - ey).abs() < 1e-12);
            let mut t = Triplets::default();
            push_rows(&mut t, 0, 0, foot, yaw, &lim);
            let mut rows = [0.0; ROWS];
            for k in 0..t.rows.len() {
                rows[t.rows[k]] += t.vals[k] * w[t.cols[k]];
            }
            let worst = rows.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            assert!((worst - (roll.abs() + pitch.abs())).abs() < 1e-9);
        }
    }
}
