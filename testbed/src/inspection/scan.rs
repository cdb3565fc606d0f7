//! A scan at a stance: plan the arm's motion from the measured base pose
//! ([`controller::arm_motion`]: the direct min-jerk move, a via pose or a planned joint-space
//! path, clear of the car by the planner's collision model), hold the scan pose for
//! `scan_settle_s`, then until the scanner is steady (`scan_start_error_m` for
//! `scan_start_steady_s`, at most `scan_start_wait_max_s`), then for the dwell, re-solving the
//! pose from the measured base every `retarget_every` ticks; then back to carry, or on to the
//! stance's next scan pose when those moves keep clear (`chain_scans`).

use super::InspectionResult;
use super::TrialPhase;
use super::report::TargetReport;
use super::runner::{Runner, Stop};
use controller::ArmPhase;
use controller::arm::ScanTarget;
use controller::arm_motion::{self, MotionKind, ScanMotion, ScanMotionSettings};
use controller::error::NoMotionReason;
use robot::math::Isometry3;

impl Runner<'_> {
    /// The scan motions' settings: the defaults with the scanner's arm and the trial's via move
    /// scale.
    fn motion_settings(&self) -> ScanMotionSettings {
        ScanMotionSettings {
            arm_side: self.arm_side,
            via_move_scale: self.cfg.settings.via_move_scale,
            ..ScanMotionSettings::default()
        }
    }

    /// Plans the arm motion for `target` from the measured base pose
    /// ([`arm_motion::plan_scan_motion`]: the direct move, else through a via pose, else along a
    /// planned joint-space path whose first IK goal is seeded with `seed_rad`, the planner's arm
    /// angles for the target), with the scan's settle time added to the hold. `Err(reason)` when
    /// no motion is found.
    fn plan_motion(
        &mut self,
        base: &Isometry3<f64>,
        target: &ScanTarget,
        seed_rad: Option<&[f64]>,
    ) -> InspectionResult<Result<ScanMotion, NoMotionReason>> {
        let settings = self.motion_settings();
        match arm_motion::plan_scan_motion(
            &self.arm,
            base,
            target,
            &self.q_carry,
            &self.clearance,
            seed_rad,
            &settings,
            &mut self.rng,
        ) {
            Ok(mut m) => {
                m.dwell_s += self.cfg.settings.scan_settle_s;
                Ok(Ok(m))
            }
            Err(controller::Error::NoMotion { reason, .. }) => Ok(Err(reason)),
            Err(e) => Err(e.into()),
        }
    }

    /// Plans the chained motion on to `next` from the scan pose `motion` holds (once, while the
    /// arm still rests there), with the scan's settle time added to its hold; `None` when those
    /// moves do not keep clear.
    fn plan_chain(
        &mut self,
        motion: &ScanMotion,
        next: &ScanTarget,
    ) -> InspectionResult<Option<ScanMotion>> {
        let base = self.estimated_base();
        let settings = self.motion_settings();
        let q_from_via =
            (motion.path_rad.len() > 1).then(|| motion.path_rad.last().expect("non-empty").clone());
        let settle = self.cfg.settings.scan_settle_s;
        Ok(arm_motion::plan_chained_motion(
            &self.arm,
            &base,
            next,
            &motion.q_scan_rad,
            q_from_via.as_deref(),
            &self.q_carry,
            &self.clearance,
            &settings,
            &mut self.rng,
        )?
        .map(|mut m| {
            m.dwell_s += settle;
            m
        }))
    }

    /// This target's arm motion, written into `rep`: `chained` when the previous scan planned
    /// it, else one planned from the estimated base; `None`, with the reason in `rep`, when no
    /// motion reaches the target.
    fn scan_motion(
        &mut self,
        target: &ScanTarget,
        seed_rad: Option<&[f64]>,
        chained: Option<ScanMotion>,
        rep: &mut TargetReport,
    ) -> InspectionResult<Option<ScanMotion>> {
        let motion = match chained {
            Some(m) => m,
            None => {
                let base0 = self.estimated_base();
                match self.plan_motion(&base0, target, seed_rad)? {
                    Ok(m) => m,
                    Err(reason) => {
                        rep.reason = Some(reason.to_string());
                        return Ok(None);
                    }
                }
            }
        };
        rep.via_pose = motion.kind == MotionKind::Via;
        rep.planned_path = motion.kind == MotionKind::Planned;
        rep.path_waypoints = motion.intermediate_poses();
        Ok(Some(motion))
    }

    /// Scans one target from where the robot stands.
    ///
    /// `chained` is this target's motion when the previous scan planned it (from its scan pose);
    /// with `next`, the stance's next target, the next scan is planned the same way at the end
    /// of this hold and, when its moves keep clear, this scan ends on its scan pose and returns
    /// that motion instead of returning to carry.
    #[allow(clippy::type_complexity)]
    pub(crate) fn scan(
        &mut self,
        target: &ScanTarget,
        stance: usize,
        seed_rad: Option<&[f64]>,
        chained: Option<ScanMotion>,
        next: Option<&ScanTarget>,
    ) -> InspectionResult<Result<(TargetReport, Option<ScanMotion>), (Stop, TargetReport)>> {
        let mut rep = super::unscanned(&target.id, stance, self.est.t_s, "");
        rep.reason = None;
        rep.chained = chained.is_some();
        let Some(mut motion) = self.scan_motion(target, seed_rad, chained, &mut rep)? else {
            return Ok(Ok((rep, None)));
        };
        self.set_phase(TrialPhase::Reaching);
        self.reaching = true;
        let s = &self.cfg.settings;
        let dt = s.sim.dt_s;
        let (hold_from, hold_to) = motion.hold_interval_s();
        let steps = (motion.duration_s() / dt).round() as usize;
        let every = s.retarget_every;
        let settle = s.scan_settle_s;
        let start_error_m = s.scan_start_error_m;
        let max_wait_ticks = (s.scan_start_wait_max_s / dt).round() as usize;
        let steady_s = s.scan_start_steady_s;
        let steady_ticks = (steady_s / dt).round() as usize;
        let mut errors = HoldErrors::default();
        // Consecutive ticks with the scanner within `start_error_m`, counted from `steady_s`
        // before the end of the settle time.
        let mut steady = 0usize;
        let mut next_motion = None;
        let mut chain_tried = false;
        // Ticks of the motion's clock (`m`) and of the loop (`i`): the clock stands still on
        // the scan pose while the dwell waits for the scanner to settle.
        let (mut m, mut i) = (0usize, 0usize);
        let (mut waited, mut dwelling) = (0usize, false);
        while m < steps {
            let tt = m as f64 * dt;
            if let Some(next) = next
                && tt >= hold_to
                && !chain_tried
            {
                // The hold is over: on to the next target from here, if that keeps clear.
                chain_tried = true;
                next_motion = self.plan_chain(&motion, next)?;
                if next_motion.is_some() {
                    break;
                }
            }
            if i.is_multiple_of(every) && motion.sample(tt).phase == ArmPhase::Hold {
                let base = self.estimated_base();
                if let Some(q) =
                    self.arm
                        .retarget(&base, target, &motion.q_scan_rad, &mut self.rng)?
                {
                    motion.q_scan_rad = q;
                }
            }
            let sample = motion.sample(tt);
            if let Err(stop) = self.step(Some(&sample))? {
                self.reaching = false;
                rep.reason = Some(match stop {
                    Stop::Fell => "the robot fell during the scan".into(),
                    Stop::TimeLimit => "the time limit ended the scan".into(),
                });
                errors.write_to(&mut rep);
                return Ok(Err((stop, rep)));
            }
            i += 1;
            let t_after = tt + dt;
            let holding = sample.phase == ArmPhase::Hold && t_after < hold_to;
            if !holding {
                m += 1;
                continue;
            }
            // Scored on the true scanner pose; the start gate reads the estimate's.
            let (pe, oe) = self
                .arm
                .scanner_error(&self.world.state().world_from_end_effector, target);
            self.tap
                .scan_error(self.tick, self.est.t_s, &target.id, pe, oe);
            if !dwelling && start_error_m > 0.0 && t_after >= hold_from + settle - steady_s {
                let hand = self.estimated_hand()?;
                let (pe_est, _) = self.arm.scanner_error(&hand, target);
                steady = if pe_est <= start_error_m {
                    steady + 1
                } else {
                    0
                };
            }
            if t_after >= hold_from + settle {
                if !dwelling {
                    if start_error_m > 0.0 && steady < steady_ticks && waited < max_wait_ticks {
                        waited += 1;
                        continue;
                    }
                    dwelling = true;
                    rep.scan_wait_s = waited as f64 * dt;
                }
                let span = (hold_to - hold_from - settle).max(dt);
                let bin = (((t_after - hold_from - settle) / span * 10.0) as usize).min(9);
                errors.add(pe, oe, bin);
            }
            m += 1;
        }
        self.reaching = next_motion.is_some();
        rep.scanned = true;
        errors.write_to(&mut rep);
        if next_motion.is_none() {
            self.set_phase(TrialPhase::Standing);
        }
        Ok(Ok((rep, next_motion)))
    }
}

/// The scanner errors measured over a dwell.
#[derive(Default)]
struct HoldErrors {
    sum_position_m: f64,
    max_position_m: f64,
    max_orientation_rad: f64,
    samples: usize,
    max_by_tenth_m: [f64; 10],
}

impl HoldErrors {
    fn add(&mut self, position_m: f64, orientation_rad: f64, tenth: usize) {
        self.sum_position_m += position_m;
        self.max_position_m = self.max_position_m.max(position_m);
        self.max_orientation_rad = self.max_orientation_rad.max(orientation_rad);
        self.samples += 1;
        self.max_by_tenth_m[tenth] = self.max_by_tenth_m[tenth].max(position_m);
    }

    fn write_to(&self, rep: &mut TargetReport) {
        let n = self.samples;
        rep.hold_samples = n;
        rep.position_error_mean_m = if n > 0 {
            self.sum_position_m / n as f64
        } else {
            0.0
        };
        rep.position_error_max_m = self.max_position_m;
        rep.orientation_error_max_rad = self.max_orientation_rad;
        rep.position_error_by_tenth_m = self.max_by_tenth_m;
    }
}
