//! Argument checks shared by the subcommands: planar poses given as `X,Y[,YAW]` (negative
//! numbers included: those options take values that start with `-`), and the caps on simulated
//! time and trial counts, so that no command line runs without bound.

use anyhow::{Context, bail};
use clap::builder::TypedValueParser;
use controller::Pose2;
use planner::Method;
use robot::number::compact;
use scenario::WORLD_EXTENT_M;

/// Longest simulated time of one trial, s (the sedan's inspection takes about 300 s).
pub const MAX_SIMULATED_S: f64 = 3600.0;
/// Most starts of an ablation (each walked twice).
pub const MAX_ABLATION_TRIALS: usize = 1000;

/// The parser of a plan method on the command line: its one name ([`Method::name`]: `mip`,
/// `mip-mtz`, `heuristic`, `naive`), the spelling files and reports use too.
pub fn method_parser() -> impl TypedValueParser<Value = Method> {
    clap::builder::PossibleValuesParser::new(Method::ALL.map(Method::name)).try_map(|name| {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or("not a plan method")
    })
}

/// Parses `X,Y[,YAW]` (metres, metres, radians) given to `--{flag}`: finite numbers, the
/// position within the world (every coordinate within `WORLD_EXTENT_M`).
pub fn parse_pose(flag: &str, s: &str) -> anyhow::Result<Pose2> {
    let parts: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--{flag} {s:?}: expected numbers X,Y[,YAW], e.g. -1,0.5,1.57"))?;
    let (x_m, y_m, yaw_rad) = match parts.as_slice() {
        [x, y] => (*x, *y, 0.0),
        [x, y, yaw] => (*x, *y, *yaw),
        _ => bail!("--{flag} {s:?}: expected 2 or 3 comma-separated numbers X,Y[,YAW]"),
    };
    if !(x_m.is_finite() && y_m.is_finite() && yaw_rad.is_finite()) {
        bail!("--{flag} {s:?}: X, Y and YAW must be finite numbers");
    }
    if x_m.abs() > WORLD_EXTENT_M || y_m.abs() > WORLD_EXTENT_M {
        bail!(
            "--{flag} {s:?}: the position must lie within {WORLD_EXTENT_M} m of the origin in x and y"
        );
    }
    Ok(Pose2 { x_m, y_m, yaw_rad })
}

/// Checks a simulated-time limit given to `--{flag}`: in `(0, MAX_SIMULATED_S]` seconds.
pub fn check_simulated_time(flag: &str, seconds: f64) -> anyhow::Result<()> {
    if !(seconds.is_finite() && seconds > 0.0 && seconds <= MAX_SIMULATED_S) {
        bail!(
            "--{flag} must be in (0, {MAX_SIMULATED_S}] s of simulated time, got {}",
            compact(seconds)
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poses_take_negative_numbers_and_refuse_the_rest() {
        let p = parse_pose("to", "-1,-0.5,-1.57").unwrap();
        assert_eq!((p.x_m, p.y_m, p.yaw_rad), (-1.0, -0.5, -1.57));
        assert_eq!(parse_pose("to", " 2, 3 ").unwrap().yaw_rad, 0.0);
        for bad in ["1", "1,2,3,4", "a,b", "nan,0", "1e308,0", ""] {
            assert!(parse_pose("to", bad).is_err(), "{bad}");
        }
        assert!(check_simulated_time("max-time", 1e308).is_err());
        assert!(check_simulated_time("max-time", 60.0).is_ok());
    }

    #[test]
    fn a_trial_on_the_estimate_uses_the_scenarios_sensors() {
        let mut sc = scenario::Scenario::load(scenario::sedan_dts14_path()).unwrap();
        sc.sensors.noise_scale = 2.0;
        sc.sensors.latency_s = 0.005;
        let mut options = TrialOptions {
            seed: 0,
            max_time: 60.0,
            state: StateArg::Estimate,
            perfect_state: false,
        };
        let cfg = options.trial(sc.clone(), Method::Naive).unwrap();
        assert_eq!(cfg.settings.sensors.as_ref(), Some(&sc.sensors));
        options.perfect_state = true;
        let cfg = options.trial(sc.clone(), Method::Naive).unwrap();
        assert_eq!(cfg.settings.sensors, None);
        options.perfect_state = false;
        options.state = StateArg::Perfect;
        assert_eq!(
            options.trial(sc, Method::Naive).unwrap().settings.sensors,
            None
        );
    }
}

/// `--actuators`: which limits the drives enforce.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ActuatorArg {
    /// The URDF's limits (Leju's whole-body-controller torques, the URDF's velocities).
    Wbc,
    /// The hardware's peak torques and velocity limits, each ankle on two motors.
    Hardware,
}

impl From<ActuatorArg> for robot::actuators::ActuatorProfile {
    fn from(a: ActuatorArg) -> Self {
        match a {
            ActuatorArg::Wbc => Self::Wbc,
            ActuatorArg::Hardware => Self::Hardware,
        }
    }
}

/// The options of an inspection trial that `run` and `compare` share.
#[derive(clap::Args)]
pub struct TrialOptions {
    /// Seed of the start-pose jitter and the arm IK restarts (of each trial).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Longest simulated time of each trial, s.
    #[arg(long, default_value_t = 600.0)]
    pub max_time: f64,
    /// What the controller, the scan gate and the hold's re-solve read: the simulator's true
    /// state, or the estimate from sensor models (tracker, IMU, encoders, latency; the
    /// scenario's `[sensors]` table) and the estimator. The scanner error is measured on the true
    /// pose either way.
    #[arg(long, value_enum, default_value = "estimate")]
    pub state: StateArg,
    /// The simulator's true state for the controller (the same as `--state perfect`).
    #[arg(long, conflicts_with = "state")]
    pub perfect_state: bool,
}

impl TrialOptions {
    /// Checks the options and the trial of `scenario` with `method` they give.
    ///
    /// Errors: a simulated time out of range.
    pub fn trial(
        &self,
        scenario: scenario::Scenario,
        method: Method,
    ) -> anyhow::Result<testbed::inspection::InspectionTrialConfig> {
        super::run::check_max_time(self.max_time)?;
        let mut cfg = testbed::inspection::InspectionTrialConfig::new(scenario, method);
        cfg.seed = self.seed;
        cfg.max_time_s = self.max_time;
        cfg.settings.sensors = self
            .state
            .or_perfect(self.perfect_state)
            .sensors(&cfg.scenario.sensors);
        Ok(cfg)
    }
}

/// `--state`: what the controller reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum StateArg {
    /// The simulator's true state.
    Perfect,
    /// Sensor models (tracker, IMU, encoders, latency: by default 14-bit encoders and 2 ms) and
    /// the estimator.
    Estimate,
}

impl StateArg {
    /// `Perfect` when `--perfect-state` was given, this choice otherwise.
    pub fn or_perfect(self, perfect_state: bool) -> Self {
        if perfect_state { Self::Perfect } else { self }
    }

    /// The sensors this choice puts between the simulator and the controller: none for the
    /// true state, `estimate_sensors` (a scenario's, or the defaults where there is no scenario)
    /// for the estimate.
    pub fn sensors(
        self,
        estimate_sensors: &testbed::sensing::SensorSettings,
    ) -> Option<testbed::sensing::SensorSettings> {
        match self {
            Self::Perfect => None,
            Self::Estimate => Some(estimate_sensors.clone()),
        }
    }
}
