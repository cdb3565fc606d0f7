//! The arm's reference during a hold: re-solving the scan pose as the base sways, and whether a
//! pose holds under that sway.

use super::*;

impl ArmReach {
    /// Re-solves the scan pose from a newly measured base pose, warm-started from `q_arm` (no
    /// random restarts; when that fails and joints of `q_arm` sit on a limit, once more with those
    /// joints held there): during the hold this closes the loop on the body's sway, which
    /// otherwise moves the scanner with the base. When neither converges within tolerance (the
    /// base has moved the target out of the arm's reach), the better of the two results if it
    /// brings the hand closer to the target than `q_arm` does and changes no joint by more than
    /// [`RETARGET_MAX_CHANGE_RAD`]; `None` otherwise (keep the previous reference then).
    pub fn retarget(
        &self,
        world_from_base: &Isometry3<f64>,
        target: &ScanTarget,
        q_arm: &[f64],
        rng: &mut impl Rng,
    ) -> Result<Option<Vec<f64>>> {
        let (q, converged, cost) = self.resolve(world_from_base, target, q_arm, rng)?;
        if converged {
            return Ok(Some(q));
        }
        let ik_target = self.ik_target(world_from_base, target);
        let (pe, oe) = IkChain::pose_error(&self.chain.forward(q_arm), &ik_target);
        let change = q
            .iter()
            .zip(q_arm)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let better = cost < pe + self.settings.ik.orientation_weight_m * oe;
        Ok((better && change <= RETARGET_MAX_CHANGE_RAD).then_some(q))
    }

    /// Whether the scan pose `q_arm` stays re-solvable ([`retarget`](Self::retarget) converges
    /// within tolerance) when the base moves by `sway_m` along each of its own axes, either way,
    /// or turns by `sway_rad` about its vertical axis, either way, from `world_from_base`
    /// ([`robot::sway_offsets`], in its order; with a zero amount of either kind, the unmoved base
    /// is re-solved first): a scan pose on the edge of the arm's reach (joints on their limits)
    /// loses the target when the base settles a centimetre away during a long reach, and then
    /// scans off target for the whole hold.
    pub fn holds_under_sway(
        &self,
        world_from_base: &Isometry3<f64>,
        target: &ScanTarget,
        q_arm: &[f64],
        sway_m: f64,
        sway_rad: f64,
        rng: &mut impl Rng,
    ) -> Result<bool> {
        if !(sway_m.is_finite() && sway_m >= 0.0 && sway_rad.is_finite() && sway_rad >= 0.0) {
            return Err(Error::Settings {
                field: "sway",
                problem: format!("must be finite and >= 0, got {sway_m} m, {sway_rad} rad"),
            });
        }
        // Without a sway of some kind the pose must still re-solve at the measured base itself.
        let unmoved = (sway_m == 0.0 || sway_rad == 0.0).then(Isometry3::identity);
        for offset in unmoved
            .into_iter()
            .chain(robot::sway_offsets(sway_m, sway_m, sway_rad))
        {
            if !self
                .resolve(&(world_from_base * offset), target, q_arm, rng)?
                .1
            {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// The warm re-solve of [`retarget`](Self::retarget): the better result of the free and (when
    /// joints sit on a limit) the limit-held solve ([`IkChain::solve_with_limit_retry`]), whether
    /// it converged, and its weighted error (position + `orientation_weight_m` x orientation), m.
    pub(super) fn resolve(
        &self,
        world_from_base: &Isometry3<f64>,
        target: &ScanTarget,
        q_arm: &[f64],
        rng: &mut impl Rng,
    ) -> Result<(Vec<f64>, bool, f64)> {
        if q_arm.len() != self.chain.len() {
            return Err(Error::DimensionMismatch {
                what: "q_arm",
                expected: self.chain.len(),
                got: q_arm.len(),
            });
        }
        let one = IkSettings {
            max_restarts: 0,
            ..self.settings.ik
        };
        let ik_target = self.ik_target(world_from_base, target);
        let best = self
            .chain
            .solve_with_limit_retry(&ik_target, q_arm, ON_LIMIT_TOLERANCE_RAD, &one, rng)?
            .into_best();
        let cost = best.weighted_error_m(one.orientation_weight_m);
        Ok((best.q, best.success, cost))
    }
}
