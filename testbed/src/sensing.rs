//! What stands between the simulator and the controller: either the simulator's true state
//! ([`StateSource::Perfect`], the old behaviour) or sensor models, a latency on measurements and
//! commands, and the controller's estimator ([`StateSource::Estimated`]).
//!
//! # Sensor models ([`SensorSettings`])
//!
//! - Tracker (the paper's HTC Vive): the base pose at `tracker_rate_hz` (100 Hz) with Gaussian
//!   noise, sigma 1 mm per axis on the position and 0.1 deg per axis on the orientation.
//! - IMU on the base at every tick: gyro = true angular velocity + a constant bias drawn per trial
//!   (sigma 0.01 rad/s per axis) + white noise (0.003 rad/s); accelerometer = the true specific
//!   force (the base origin's acceleration, differenced from its velocity, minus gravity, in the
//!   base frame) + a constant bias (0.05 m/s^2) + white noise (0.05 m/s^2).
//! - Joint encoders: the true angle quantised at `encoder_counts_per_turn` (14 bits when the
//!   hardware's resolution is unknown, as it is for the Kuavo 4Pro's published files).
//! - Latency: the estimator gets each tick's readings `latency_s` late (2 ms), and each command
//!   reaches the drives `latency_s` after the controller wrote it.
//!
//! `noise_scale` multiplies every noise and bias sigma (0 = exact readings, still quantised and
//! delayed). Every draw comes from one seeded generator, so a trial is deterministic per seed.

use controller::StateEstimate;
use controller::estimation::{Measurements, StateEstimator};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use robot::JointCommand;
use robot::math::{Isometry3, Translation3, UnitQuaternion, Vector3};
use robot::number::standard_normal;
use sim::SimState;
use std::collections::VecDeque;

// The settings are plain data in the controller crate, so that a scenario file can carry them.
pub use controller::estimation::SensorSettings;

/// Why the sensor models cannot run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SensingError {
    /// A sensor setting is out of its range.
    #[error("sensors.{field} {problem}")]
    Setting {
        /// The setting's name in the `sensors` settings.
        field: &'static str,
        /// What is wrong with it and the range it must be in.
        problem: String,
    },
    /// The estimator refused its settings or a reading.
    #[error("state estimator: {0}")]
    Estimator(#[from] controller::Error),
}

/// Checks `settings`' ranges ([`SensorSettings::validate`]).
///
/// Errors: [`SensingError::Setting`] naming the first setting out of range.
pub(crate) fn check_settings(settings: &SensorSettings) -> Result<(), SensingError> {
    match settings.validate().into_iter().next() {
        Some((field, problem)) => Err(SensingError::Setting { field, problem }),
        None => Ok(()),
    }
}

fn noise3(rng: &mut ChaCha8Rng, sigma: f64) -> Vector3<f64> {
    Vector3::new(
        standard_normal(rng),
        standard_normal(rng),
        standard_normal(rng),
    ) * sigma
}

/// The sensor models, the latency lines and the estimator of one trial.
pub struct Sensing {
    settings: SensorSettings,
    rng: ChaCha8Rng,
    gyro_bias_radps: Vector3<f64>,
    accel_bias_mps2: Vector3<f64>,
    last_velocity_world: Option<Vector3<f64>>,
    tracker_every: usize,
    ticks: usize,
    dt_s: f64,
    measurements: VecDeque<Measurements>,
    commands: VecDeque<Vec<JointCommand>>,
    delay_ticks: usize,
    estimator: StateEstimator,
}

impl Sensing {
    /// Sensors on a robot that starts at `initial` (standing still, known), stepping every
    /// `dt_s`, their noise drawn from `seed`.
    pub fn new(
        settings: &SensorSettings,
        initial: &StateEstimate,
        dt_s: f64,
        seed: u64,
    ) -> Result<Self, SensingError> {
        check_settings(settings)?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5e45_0125);
        let k = settings.noise_scale;
        let gyro_bias_radps = noise3(&mut rng, k * settings.gyro_bias_sigma_radps);
        let accel_bias_mps2 = noise3(&mut rng, k * settings.accel_bias_sigma_mps2);
        let estimator = StateEstimator::new(&settings.estimator, initial, dt_s)?;
        Ok(Self {
            settings: settings.clone(),
            rng,
            gyro_bias_radps,
            accel_bias_mps2,
            last_velocity_world: None,
            tracker_every: ((1.0 / settings.tracker_rate_hz) / dt_s).round().max(1.0) as usize,
            ticks: 0,
            dt_s,
            measurements: VecDeque::new(),
            commands: VecDeque::new(),
            delay_ticks: (settings.latency_s / dt_s).round() as usize,
            estimator,
        })
    }

    /// The commands that reach the drives this tick: those written `latency_s` ago (the first
    /// command stands in for the ticks before it).
    pub fn delay_commands(&mut self, commands: Vec<JointCommand>) -> Vec<JointCommand> {
        if self.commands.is_empty() {
            for _ in 0..self.delay_ticks {
                self.commands.push_back(commands.clone());
            }
        }
        self.commands.push_back(commands);
        self.commands.pop_front().expect("just pushed")
    }

    /// Reads the sensors on the simulator's state after a step, and writes the estimate from
    /// the readings `latency_s` old into `est`.
    pub fn observe(&mut self, st: &SimState, est: &mut StateEstimate) -> Result<(), SensingError> {
        let m = self.read(st);
        self.measurements.push_back(m);
        if self.measurements.len() <= self.delay_ticks {
            // Nothing old enough yet: the estimate keeps its start and only its clock moves.
            est.t_s = st.t_s;
            return Ok(());
        }
        let m = self.measurements.pop_front().expect("non-empty");
        let e = self.estimator.update(&m)?;
        est.q.copy_from(&e.q);
        est.v.copy_from(&e.v);
        // The controller's clock is the robot's: the readings are `latency_s` old.
        est.t_s = st.t_s;
        Ok(())
    }

    fn read(&mut self, st: &SimState) -> Measurements {
        let s = &self.settings;
        let k = s.noise_scale;
        let rng = &mut self.rng;
        let pose = st.world_from_base();
        let v_world = pose.rotation * Vector3::new(st.v[0], st.v[1], st.v[2]);
        let a_world = self
            .last_velocity_world
            .map_or(Vector3::zeros(), |v0| (v_world - v0) / self.dt_s);
        self.last_velocity_world = Some(v_world);
        let gravity = Vector3::new(0.0, 0.0, -robot::math::GRAVITY_MPS2);
        let specific = pose.rotation.inverse() * (a_world - gravity);
        let omega = Vector3::new(st.v[3], st.v[4], st.v[5]);
        let count = std::f64::consts::TAU / s.encoder_counts_per_turn;
        let joint_q_rad =
            st.q.iter()
                .skip(7)
                .map(|q| (q / count).round() * count)
                .collect();
        let tracker = self.ticks.is_multiple_of(self.tracker_every).then(|| {
            let dp = noise3(rng, k * s.tracker_position_sigma_m);
            let dr = UnitQuaternion::from_scaled_axis(noise3(rng, k * s.tracker_angle_sigma_rad));
            Isometry3::from_parts(
                Translation3::from(pose.translation.vector + dp),
                pose.rotation * dr,
            )
        });
        self.ticks += 1;
        Measurements {
            t_s: st.t_s,
            joint_q_rad,
            gyro_radps: omega + self.gyro_bias_radps + noise3(rng, k * s.gyro_noise_radps),
            accel_mps2: specific + self.accel_bias_mps2 + noise3(rng, k * s.accel_noise_mps2),
            tracker,
        }
    }
}

/// Where a trial's controller gets its state.
pub enum StateSource {
    /// The simulator's true state, copied every tick.
    Perfect,
    /// Sensor models, latency and the estimator.
    Estimated(Box<Sensing>),
}

impl StateSource {
    /// The source `sensors` asks for: `None` is the true state.
    pub fn new(
        sensors: Option<&SensorSettings>,
        initial: &StateEstimate,
        dt_s: f64,
        seed: u64,
    ) -> Result<Self, SensingError> {
        Ok(match sensors {
            None => Self::Perfect,
            Some(s) => Self::Estimated(Box::new(Sensing::new(s, initial, dt_s, seed)?)),
        })
    }

    /// The commands that reach the drives this tick.
    pub fn delay_commands(&mut self, commands: Vec<JointCommand>) -> Vec<JointCommand> {
        match self {
            Self::Perfect => commands,
            Self::Estimated(s) => s.delay_commands(commands),
        }
    }

    /// Writes the controller's state after a step into `est`.
    pub fn observe(&mut self, st: &SimState, est: &mut StateEstimate) -> Result<(), SensingError> {
        match self {
            Self::Perfect => {
                est.t_s = st.t_s;
                est.q.copy_from(&st.q);
                est.v.copy_from(&st.v);
                Ok(())
            }
            Self::Estimated(s) => s.observe(st, est),
        }
    }
}

/// How far the controller's estimate was from the truth over a trial (rms and max per tick).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct EstimateErrorReport {
    /// Ticks compared.
    pub ticks: usize,
    /// Base position error, rms, m.
    pub base_position_rms_m: f64,
    /// Base position error, max, m.
    pub base_position_max_m: f64,
    /// Base orientation error (angle of the relative rotation), rms, rad.
    pub base_angle_rms_rad: f64,
    /// Base orientation error, max, rad.
    pub base_angle_max_rad: f64,
    /// Base linear velocity error (world frame), rms, m/s.
    pub base_velocity_rms_mps: f64,
    /// Joint rate error over all joints, rms, rad/s.
    pub joint_rate_rms_radps: f64,
}

/// Accumulates [`EstimateErrorReport`].
#[derive(Clone, Debug, Default)]
pub struct EstimateErrors {
    n: usize,
    position2: f64,
    position_max: f64,
    angle2: f64,
    angle_max: f64,
    velocity2: f64,
    joint_rate2: f64,
    joint_samples: usize,
}

impl EstimateErrors {
    /// Compares one tick's estimate with the simulator's state.
    pub fn add(&mut self, st: &SimState, est: &StateEstimate) {
        let truth = st.world_from_base();
        let belief = robot::kinematics::base_pose(est.q.as_slice());
        let dp = (belief.translation.vector - truth.translation.vector).norm();
        let da = belief.rotation.angle_to(&truth.rotation);
        let v_true = truth.rotation * Vector3::new(st.v[0], st.v[1], st.v[2]);
        let v_est = belief.rotation * Vector3::new(est.v[0], est.v[1], est.v[2]);
        self.n += 1;
        self.position2 += dp * dp;
        self.position_max = self.position_max.max(dp);
        self.angle2 += da * da;
        self.angle_max = self.angle_max.max(da);
        self.velocity2 += (v_est - v_true).norm_squared();
        for (a, b) in est.v.iter().skip(6).zip(st.v.iter().skip(6)) {
            self.joint_rate2 += (a - b).powi(2);
            self.joint_samples += 1;
        }
    }

    /// The report so far (`None` before the first tick).
    pub fn report(&self) -> Option<EstimateErrorReport> {
        (self.n > 0).then(|| {
            let n = self.n as f64;
            EstimateErrorReport {
                ticks: self.n,
                base_position_rms_m: (self.position2 / n).sqrt(),
                base_position_max_m: self.position_max,
                base_angle_rms_rad: (self.angle2 / n).sqrt(),
                base_angle_max_rad: self.angle_max,
                base_velocity_rms_mps: (self.velocity2 / n).sqrt(),
                joint_rate_rms_radps: (self.joint_rate2 / self.joint_samples.max(1) as f64).sqrt(),
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use robot::math::DVector;

    fn standing() -> (robot::Model, SimState) {
        let model = robot::kuavo_4pro().expect("shipped model");
        let world = sim::SimWorld::new(&model, &sim::SimSettings::default()).expect("world");
        (model, world.state().clone())
    }

    #[test]
    fn perfect_source_copies_the_truth_and_sensors_are_seeded() {
        let (model, st) = standing();
        let mut est = StateEstimate {
            t_s: 0.0,
            q: DVector::zeros(model.nq),
            v: DVector::zeros(model.nv),
        };
        let mut perfect = StateSource::new(None, &est, 0.001, 0).unwrap();
        perfect.observe(&st, &mut est).unwrap();
        assert_eq!(est.q, st.q);
        assert_eq!(est.v, st.v);
        let initial = StateEstimate {
            t_s: 0.0,
            q: st.q.clone(),
            v: st.v.clone(),
        };
        let settings = SensorSettings::default();
        let mut a = Sensing::new(&settings, &initial, 0.001, 7).unwrap();
        let mut b = Sensing::new(&settings, &initial, 0.001, 7).unwrap();
        let mut c = Sensing::new(&settings, &initial, 0.001, 8).unwrap();
        let (ma, mb, mc) = (a.read(&st), b.read(&st), c.read(&st));
        assert_eq!(ma, mb);
        assert_ne!(ma.gyro_radps, mc.gyro_radps);
        // 14-bit encoders: every reading is a whole number of counts, within half a count.
        let count = std::f64::consts::TAU / 16384.0;
        for (r, q) in ma.joint_q_rad.iter().zip(st.q.iter().skip(7)) {
            assert!((r / count - (r / count).round()).abs() < 1e-9);
            assert!((r - q).abs() <= 0.5 * count + 1e-12);
        }
        assert!(ma.tracker.is_some(), "a tracker sample on the first tick");
        assert!(a.read(&st).tracker.is_none(), "100 Hz: none on the next");
    }

    #[test]
    fn commands_and_readings_arrive_two_ticks_late() {
        let (_, st) = standing();
        let initial = StateEstimate {
            t_s: 0.0,
            q: st.q.clone(),
            v: st.v.clone(),
        };
        let mut s = Sensing::new(&SensorSettings::default(), &initial, 0.001, 1).unwrap();
        let cmd = |x: f64| {
            vec![
                JointCommand {
                    tau_ff_nm: x,
                    ..Default::default()
                };
                26
            ]
        };
        assert_eq!(s.delay_commands(cmd(1.0))[0].tau_ff_nm, 1.0);
        assert_eq!(s.delay_commands(cmd(2.0))[0].tau_ff_nm, 1.0);
        assert_eq!(s.delay_commands(cmd(3.0))[0].tau_ff_nm, 1.0);
        assert_eq!(s.delay_commands(cmd(4.0))[0].tau_ff_nm, 2.0);
        let bad = SensorSettings {
            latency_s: -1.0,
            ..Default::default()
        };
        assert!(Sensing::new(&bad, &initial, 0.001, 1).is_err());
    }
}
