//! The ankle's torque budget: the moment the sole's wrench puts on the ankle within what the
//! ankle's drives give (the hardware profile's linkage, [`robot::actuators::AnkleLinkage`]).
//!
//! For a wrench `(f, tau)` at the sole centre, rotated into the foot frame by the foot's yaw
//! (`f' = R_z^T f`, `tau' = R_z^T tau`), its moment about the ankle, which sits at `-d` from the
//! sole centre (`d = (d_x, 0, d_z)` in the foot frame: the sole centre 0.0488 m ahead of and
//! 0.0595 m below the ankle axes), is `tau' + d x f'`. Its pitch and roll parts are
//!
//! ```text
//! M_pitch = tau'_y + d_z f'_x - d_x f_z
//! M_roll  = tau'_x - d_z f'_y
//! ```
//!
//! and the linkage's diamond `|M_pitch| + |M_roll| <= L` is four linear rows
//! `s_p M_pitch + s_r M_roll <= L` for the four sign pairs. The rows bound the ankle torque the
//! stance leg must transmit (`-J^T W` at the ankle joints, the foot's own weight aside); the
//! stance leg's joint PD comes on top, which the margin in `L` leaves room for. On a swing foot the
//! wrench is zero and the rows hold trivially.

use super::Triplets;
use robot::math::Vector6;
use serde::{Deserialize, Serialize};

/// Rows per foot and node.
pub const ROWS: usize = 4;

/// The budget and the ankle's place relative to the sole centre.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnkleTorqueLimits {
    /// `L`: the largest `|M_pitch| + |M_roll|` the rows allow, N m.
    pub budget_nm: f64,
    /// `d_x`: the sole centre ahead of the ankle axes, foot frame, m.
    pub sole_ahead_m: f64,
    /// `d_z`: the sole centre above the ankle axes (negative: below), foot frame, m.
    pub sole_above_m: f64,
}

impl AnkleTorqueLimits {
    /// The Kuavo 4Pro's sole centre relative to its ankle (the URDF's `l_sole` / `r_sole`), with
    /// budget `budget_nm`.
    pub fn kuavo(budget_nm: f64) -> Self {
        Self {
            budget_nm,
            sole_ahead_m: 0.0488,
            sole_above_m: -0.0595,
        }
    }

    /// `(M_pitch, M_roll)` of a sole-centre wrench (world axes) on a foot of yaw `yaw_rad`.
    pub fn ankle_moments_nm(&self, wrench: &Vector6<f64>, yaw_rad: f64) -> (f64, f64) {
        let (s, c) = yaw_rad.sin_cos();
        let fx = c * wrench[0] + s * wrench[1];
        let fy = -s * wrench[0] + c * wrench[1];
        let tx = c * wrench[3] + s * wrench[4];
        let ty = -s * wrench[3] + c * wrench[4];
        let pitch = ty + self.sole_above_m * fx - self.sole_ahead_m * wrench[2];
        let roll = tx - self.sole_above_m * fy;
        (pitch, roll)
    }
}

/// Appends the four rows at `row` for the foot whose force starts at `col_f` (torque at
/// `col_f + 3`); each row's right-hand side is [`AnkleTorqueLimits::budget_nm`], set by the caller.
pub fn push_rows(
    t: &mut Triplets,
    row: usize,
    col_f: usize,
    yaw_rad: f64,
    lim: &AnkleTorqueLimits,
) {
    let (s, c) = yaw_rad.sin_cos();
    let (dx, dz) = (lim.sole_ahead_m, lim.sole_above_m);
    for (k, (sp, sr)) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
        .into_iter()
        .enumerate()
    {
        let r = row + k;
        // sp * M_pitch + sr * M_roll, each term's coefficient on the world-axis wrench.
        t.push(r, col_f, sp * dz * c + sr * dz * s);
        t.push(r, col_f + 1, sp * dz * s - sr * dz * c);
        t.push(r, col_f + 2, -sp * dx);
        t.push(r, col_f + 3, -sp * s + sr * c);
        t.push(r, col_f + 4, sp * c + sr * s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_the_diamond_of_the_moments() {
        let lim = AnkleTorqueLimits::kuavo(54.0);
        let w = Vector6::new(12.0, -7.0, 420.0, 3.0, -9.0, 0.5);
        let yaw = 0.7;
        let (p, r) = lim.ankle_moments_nm(&w, yaw);
        let mut t = Triplets::default();
        push_rows(&mut t, 0, 0, yaw, &lim);
        let mut rows = [0.0; ROWS];
        for ((&i, &j), &v) in t.rows.iter().zip(&t.cols).zip(&t.vals) {
            rows[i] += v * w[j];
        }
        let expect = [p + r, p - r, -p + r, -p - r];
        for (a, b) in rows.iter().zip(expect) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
        // Standing weight on one sole centre: 420 N x 0.0488 m of pitch moment.
        let (p0, r0) = lim.ankle_moments_nm(&Vector6::new(0.0, 0.0, 420.0, 0.0, 0.0, 0.0), 0.0);
        assert!((p0 + 420.0 * 0.0488).abs() < 1e-12 && r0 == 0.0);
    }
}
