//! [`InspectionSettings`]: the trial runner's own settings, their defaults and their ranges.

use super::{InspectionError, InspectionResult};
use crate::fall::FallDetector;
use sim::SimSettings;

/// Settings of the trial runner (the scenario's `[controller]` section configures the walking
/// controller, its `[planner]` section the route).
#[derive(Clone, Debug)]
pub struct InspectionSettings {
    /// Simulator settings. Default: [`SimSettings::default`] (1 ms steps).
    pub sim: SimSettings,
    /// Start-pose jitter: uniform in +-this in x and y around the scenario's start, m. Default
    /// 0.005.
    pub start_jitter_m: f64,
    /// Start heading jitter: uniform in +-this, rad. Default 0.01.
    pub start_jitter_rad: f64,
    /// A leg that has not ended this many times its predicted time ... Default 2.
    pub leg_timeout_factor: f64,
    /// ... plus this, s, is given up: the robot stops and scans from where it is. Default 10.
    pub leg_timeout_extra_s: f64,
    /// A walk to a stance that comes to rest inside its tolerance circle by this margin, m, ...
    /// Default 0.02.
    pub accept_margin_m: f64,
    /// ... and within this of its heading, rad, takes no single steps. Default 0.035 (2 deg).
    pub accept_yaw_rad: f64,
    /// After the goal is reached, stand this long before the arm moves, s. Default 0.3.
    pub settle_s: f64,
    /// After a timeout, wait at most this long for the gait to stop, s. Default 3.
    pub stop_wait_s: f64,
    /// After each scan, stand this long before the next move, s. Default 0.3.
    pub post_scan_settle_s: f64,
    /// Moves through a via pose take this many times the direct move's duration. Default 1.0
    /// (the via moves are minimum-jerk moves at the arm's limits like the direct one).
    pub via_move_scale: f64,
    /// During the hold, re-solve the scan pose from the measured base every this many ticks.
    /// Default 10.
    pub retarget_every: usize,
    /// The arm holds the scan pose this long before the scan (the dwell) starts, so the scanner
    /// error is measured over the full dwell once the arm has settled, s. Default 0.3 (the
    /// steadiness gate below waits longer where the scanner still moves).
    pub scan_settle_s: f64,
    /// After `scan_settle_s`, the dwell starts only once the scanner has stayed within this of
    /// its pose for `scan_start_steady_s`, m (0: at once), as an operator starts a scan once the
    /// sensor is steady. Default 0.001.
    pub scan_start_error_m: f64,
    /// ... for this long, s (counted from the last part of the settle time, so a scanner that
    /// is already steady starts on time). Default 0.2.
    pub scan_start_steady_s: f64,
    /// ... waiting at most this long past the settle time, s; then the dwell starts regardless.
    /// Default 1.0.
    pub scan_start_wait_max_s: f64,
    /// Record a trace sample every this many ticks (0 = none). Default 100 (10 Hz at 1 ms).
    pub trace_every: usize,
    /// At a stance that serves several targets, move the arm from one scan pose to the next
    /// without going back to carry in between, straight or through the next target's via pose,
    /// when those moves keep clear of the car ([`arm_motion::plan_chained_motion`]). Default true.
    pub chain_scans: bool,
    /// Fall: base height below this, m ([`InspectionSettings::fall_detector`]). Default 0.55
    /// ([`FallDetector::DEFAULT`]).
    pub fall_height_m: f64,
    /// Fall: |roll| or |pitch| above this, rad. Default 0.6 ([`FallDetector::DEFAULT`]).
    pub fall_tilt_rad: f64,
    /// Sensor models and the estimator between the simulator and the controller (the scan gate
    /// and the hold's re-solve read the estimate too); default: the default sensors
    /// ([`InspectionTrialConfig::new`](super::InspectionTrialConfig::new) puts the scenario's
    /// here). `None` gives them the simulator's true state. The scanner error is measured on the
    /// true pose either way.
    pub sensors: Option<crate::sensing::SensorSettings>,
}

impl Default for InspectionSettings {
    fn default() -> Self {
        Self {
            sim: SimSettings::default(),
            start_jitter_m: 0.005,
            start_jitter_rad: 0.01,
            leg_timeout_factor: 2.0,
            leg_timeout_extra_s: 10.0,
            accept_margin_m: 0.02,
            accept_yaw_rad: 0.035,
            settle_s: 0.3,
            stop_wait_s: 3.0,
            post_scan_settle_s: 0.3,
            via_move_scale: 1.0,
            retarget_every: 10,
            scan_settle_s: 0.3,
            scan_start_error_m: 0.001,
            scan_start_steady_s: 0.2,
            scan_start_wait_max_s: 1.0,
            trace_every: 100,
            chain_scans: true,
            fall_height_m: FallDetector::DEFAULT.height_m,
            fall_tilt_rad: FallDetector::DEFAULT.tilt_rad,
            sensors: Some(crate::sensing::SensorSettings::default()),
        }
    }
}

impl InspectionSettings {
    /// The fall test of `fall_height_m` and `fall_tilt_rad`.
    pub fn fall_detector(&self) -> FallDetector {
        FallDetector {
            height_m: self.fall_height_m,
            tilt_rad: self.fall_tilt_rad,
        }
    }

    /// Checks every value's range.
    pub fn validate(&self) -> InspectionResult<()> {
        let non_negative = [
            ("start_jitter_m", self.start_jitter_m),
            ("start_jitter_rad", self.start_jitter_rad),
            ("leg_timeout_extra_s", self.leg_timeout_extra_s),
            ("settle_s", self.settle_s),
            ("accept_margin_m", self.accept_margin_m),
            ("accept_yaw_rad", self.accept_yaw_rad),
            ("stop_wait_s", self.stop_wait_s),
            ("scan_settle_s", self.scan_settle_s),
            ("scan_start_error_m", self.scan_start_error_m),
            ("scan_start_steady_s", self.scan_start_steady_s),
            ("scan_start_wait_max_s", self.scan_start_wait_max_s),
            ("fall_height_m", self.fall_height_m),
            ("fall_tilt_rad", self.fall_tilt_rad),
            ("post_scan_settle_s", self.post_scan_settle_s),
        ];
        for (field, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(InspectionError::Settings {
                    field,
                    problem: format!("must be a finite number >= 0, got {v:e}"),
                });
            }
        }
        for (field, v) in [
            ("via_move_scale", self.via_move_scale),
            ("leg_timeout_factor", self.leg_timeout_factor),
        ] {
            if !(v.is_finite() && v >= 1.0) {
                return Err(InspectionError::Settings {
                    field,
                    problem: format!("must be >= 1, got {v:e}"),
                });
            }
        }
        if self.retarget_every == 0 {
            return Err(InspectionError::Settings {
                field: "retarget_every",
                problem: "must be >= 1".into(),
            });
        }
        self.sim.validate()?;
        Ok(())
    }
}
