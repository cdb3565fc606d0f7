//! The base position and velocity: per world axis, a Kalman filter on
//! `x = (p, v, b)` (position, velocity, accelerometer bias) driven by the accelerometer and
//! corrected by the tracker's position.
//!
//! ```text
//! p <- p + v dt + (a - b) dt^2 / 2        a: the accelerometer in the world, gravity removed
//! v <- v + (a - b) dt
//! b <- b                                   (random walk)
//! z  = p + noise                           (a tracker sample)
//! ```
//!
//! Process noise: the accelerometer's white noise `sigma_a` enters through `G = (dt^2/2, dt, 0)`,
//! the bias walks with `sigma_b^2 dt`; the measurement noise is the tracker's `sigma_p^2`.

use super::EstimatorSettings;
use robot::math::Vector3;
use robot::na::{Matrix3, Vector3 as V3};

/// One axis's filter.
#[derive(Clone, Debug)]
struct Axis {
    x: V3<f64>,
    p: Matrix3<f64>,
}

/// The position filter: three independent axes.
#[derive(Clone, Debug)]
pub(crate) struct PositionFilter {
    axes: [Axis; 3],
    accel_var: f64,
    bias_walk_var: f64,
    meas_var: f64,
}

impl PositionFilter {
    /// Starts at `position_m`, at rest, with the tracker's uncertainty on the position.
    pub fn new(position_m: Vector3<f64>, settings: &EstimatorSettings, _dt_s: f64) -> Self {
        let meas_var = settings.tracker_position_noise_m.powi(2);
        let axis = |p0: f64| Axis {
            x: V3::new(p0, 0.0, 0.0),
            p: Matrix3::from_diagonal(&V3::new(meas_var, 1e-4, 0.05f64.powi(2))),
        };
        Self {
            axes: [axis(position_m.x), axis(position_m.y), axis(position_m.z)],
            accel_var: settings.accel_noise_mps2.powi(2),
            bias_walk_var: settings.accel_bias_walk_mps2.powi(2),
            meas_var,
        }
    }

    /// One tick: the world acceleration (gravity removed), the tracker's position if a sample
    /// came, and the tick's length.
    pub fn update(
        &mut self,
        accel_world: &Vector3<f64>,
        tracker: Option<&Vector3<f64>>,
        dt_s: f64,
    ) {
        let dt = dt_s;
        let f = Matrix3::new(1.0, dt, -0.5 * dt * dt, 0.0, 1.0, -dt, 0.0, 0.0, 1.0);
        let g = V3::new(0.5 * dt * dt, dt, 0.0);
        let mut q = g * g.transpose() * self.accel_var;
        q[(2, 2)] += self.bias_walk_var * dt;
        for (k, axis) in self.axes.iter_mut().enumerate() {
            axis.x = f * axis.x + g * accel_world[k];
            axis.p = f * axis.p * f.transpose() + q;
            if let Some(z) = tracker {
                // H = (1, 0, 0).
                let s = axis.p[(0, 0)] + self.meas_var;
                let gain = axis.p.column(0) / s;
                let innovation = z[k] - axis.x[0];
                axis.x += gain * innovation;
                axis.p -= gain * axis.p.row(0);
                axis.p = 0.5 * (axis.p + axis.p.transpose());
            }
        }
    }

    /// The estimated position, world, m.
    pub fn position_m(&self) -> Vector3<f64> {
        Vector3::new(self.axes[0].x[0], self.axes[1].x[0], self.axes[2].x[0])
    }

    /// The estimated velocity, world, m/s.
    pub(crate) fn velocity_mps(&self) -> Vector3<f64> {
        Vector3::new(self.axes[0].x[1], self.axes[1].x[1], self.axes[2].x[1])
    }
}
