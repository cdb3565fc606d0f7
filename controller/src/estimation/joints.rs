//! Joint angles and rates from the encoders.
//!
//! The angle is the encoder's reading. The rate is the difference of successive readings over
//! the tick, through a first-order low-pass of cut-off `f_c`:
//! `qd_k = qd_{k-1} + alpha ((q_k - q_{k-1}) / dt - qd_{k-1})`, `alpha = dt / (dt + 1 / (2 pi f_c))`.
//! A quantised encoder's difference jumps by one count over one tick; the low-pass trades that
//! noise against a lag of about `1 / (2 pi f_c)`.

/// The joint filter.
#[derive(Clone, Debug)]
pub(crate) struct JointFilter {
    q_rad: Vec<f64>,
    qd_radps: Vec<f64>,
    alpha: f64,
    dt_s: f64,
}

impl JointFilter {
    /// Starts at rest at `q_rad`.
    pub fn new(q_rad: &[f64], cutoff_hz: f64, dt_s: f64) -> Self {
        let tau = 1.0 / (std::f64::consts::TAU * cutoff_hz);
        Self {
            q_rad: q_rad.to_vec(),
            qd_radps: vec![0.0; q_rad.len()],
            alpha: dt_s / (dt_s + tau),
            dt_s,
        }
    }

    /// Number of joints.
    pub fn len(&self) -> usize {
        self.q_rad.len()
    }

    /// Takes one tick's readings.
    pub fn update(&mut self, readings_rad: &[f64]) {
        for ((q, qd), &r) in self
            .q_rad
            .iter_mut()
            .zip(&mut self.qd_radps)
            .zip(readings_rad)
        {
            let raw = (r - *q) / self.dt_s;
            *qd += self.alpha * (raw - *qd);
            *q = r;
        }
    }

    /// The angles, rad.
    pub(crate) fn angles_rad(&self) -> &[f64] {
        &self.q_rad
    }

    /// The filtered rates, rad/s.
    pub(crate) fn rates_radps(&self) -> &[f64] {
        &self.qd_radps
    }
}
