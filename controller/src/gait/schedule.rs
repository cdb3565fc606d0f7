//! [`GaitSchedule`]: switches between the stance gait (both feet down, command zero) and the walk
//! gait, and answers contact queries over the MPC horizon.

use super::phase::{GaitTiming, SwingPhase};
use crate::types::Foot;

/// The contact schedule. Data only; the controller calls [`GaitSchedule::request_walk`] at the MPC
/// rate with whether the command is non-zero.
///
/// Tie rule: a foot is in swing on the half-open interval `[liftoff, touchdown)`; at the touch-down
/// instant it is in contact again.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct GaitSchedule {
    /// Timing of the walk gait.
    pub timing: GaitTiming,
    /// Start time of step 0 while walking, s; `None` in the stance gait.
    walk_start_s: Option<f64>,
    /// Foot that swings in even-numbered steps.
    first_swing: Foot,
    /// Last step to run once a stop was requested.
    last_step: Option<usize>,
    /// Steps to finish after a stop request (besides the current one). Default 1: with 2, a walk
    /// to a stance crept on for a further 0.5 s and a few centimetres after its command ended.
    pub stop_steps: usize,
    /// Extra double support before the first swing of a walk, s, so the CoM can move over the
    /// first stance foot. Default 0.4 (Kuavo's `phaseTransitionStanceTime`).
    pub start_delay_s: f64,
}

impl GaitSchedule {
    /// A schedule in the stance gait.
    pub fn new(timing: GaitTiming) -> Self {
        Self {
            timing,
            walk_start_s: None,
            first_swing: Foot::Left,
            last_step: None,
            stop_steps: 1,
            start_delay_s: 0.0,
        }
    }

    /// Whether the walk gait is running at `t_s`.
    pub fn is_walking(&self, t_s: f64) -> bool {
        self.walking_state(t_s)
    }

    fn walking_state(&self, t_s: f64) -> bool {
        match self.walk_start_s {
            None => false,
            Some(t0) => match self.last_step {
                None => true,
                Some(last) => t_s < t0 + (last + 1) as f64 * self.timing.step_s,
            },
        }
    }

    /// Starts walking at `t_s` if `walk` and standing; schedules a stop (after the current step and
    /// [`Self::stop_steps`] more) if not `walk` and walking; cancels a pending stop if `walk` again.
    /// `first_swing` is the foot to lift first when a walk starts.
    pub(crate) fn request_walk(&mut self, walk: bool, t_s: f64, first_swing: Foot) {
        if !self.is_walking(t_s) {
            self.walk_start_s = None;
            self.last_step = None;
        }
        match (walk, self.walk_start_s) {
            (true, None) => {
                self.walk_start_s = Some(t_s + self.start_delay_s);
                self.first_swing = first_swing;
                self.last_step = None;
            }
            (true, Some(_)) => self.last_step = None,
            (false, Some(t0)) => {
                if self.last_step.is_none() {
                    if t_s < t0 {
                        // Stopped before the first swing: stand again.
                        self.walk_start_s = None;
                        return;
                    }
                    let k = self.step_index(t0, t_s);
                    self.last_step = Some(k + self.stop_steps);
                }
            }
            (false, None) => {}
        }
    }

    /// Starts a walk of exactly `steps` steps at `t_s` (after [`Self::start_delay_s`]), lifting
    /// `first_swing` first and alternating: the single-step mode's fixed footstep sequence.
    /// Nothing happens for zero steps.
    pub(crate) fn start_fixed_steps(&mut self, t_s: f64, first_swing: Foot, steps: usize) {
        if steps == 0 {
            return;
        }
        self.walk_start_s = Some(t_s + self.start_delay_s);
        self.first_swing = first_swing;
        self.last_step = Some(steps - 1);
    }

    fn step_index(&self, t0: f64, t_s: f64) -> usize {
        ((t_s - t0) / self.timing.step_s).floor().max(0.0) as usize
    }

    fn swing_foot_of_step(&self, k: usize) -> Foot {
        if k.is_multiple_of(2) {
            self.first_swing
        } else {
            self.first_swing.other()
        }
    }

    fn step_exists(&self, k: usize) -> bool {
        self.last_step.is_none_or(|last| k <= last)
    }

    /// The swing of step `k` (whether or not it is the current one).
    fn swing_of_step(&self, t0: f64, k: usize) -> SwingPhase {
        let start = t0 + k as f64 * self.timing.step_s;
        SwingPhase {
            foot: self.swing_foot_of_step(k),
            step_index: k,
            liftoff_s: start + self.timing.double_support_s(),
            touchdown_s: start + self.timing.step_s,
        }
    }

    /// The swing in progress at `t_s`, if any.
    pub(crate) fn swing_at(&self, t_s: f64) -> Option<SwingPhase> {
        let t0 = self.walk_start_s?;
        if t_s < t0 {
            return None;
        }
        let k = self.step_index(t0, t_s);
        if !self.step_exists(k) {
            return None;
        }
        let s = self.swing_of_step(t0, k);
        (t_s >= s.liftoff_s && t_s < s.touchdown_s).then_some(s)
    }

    /// Contact flags `[left, right]` at `t_s`.
    pub(crate) fn contact_at(&self, t_s: f64) -> [bool; 2] {
        let mut c = [true, true];
        if let Some(s) = self.swing_at(t_s) {
            c[s.foot.index()] = false;
        }
        c
    }

    /// Contact flags held over the whole interval `[t0_s, t1_s]`: a foot counts as in contact only
    /// if it is down throughout (what an MPC node with a zero-order-hold input may rely on).
    pub(crate) fn contact_over(&self, t0_s: f64, t1_s: f64) -> [bool; 2] {
        let mut c = self.contact_at(t0_s);
        for s in self.swings_between(t0_s, t1_s) {
            if s.liftoff_s < t1_s && s.touchdown_s > t0_s {
                c[s.foot.index()] = false;
            }
        }
        c
    }

    /// Every swing that overlaps `[t0_s, t1_s]`, in time order.
    pub(crate) fn swings_between(&self, t0_s: f64, t1_s: f64) -> Vec<SwingPhase> {
        let Some(w0) = self.walk_start_s else {
            return Vec::new();
        };
        let mut out = Vec::new();
        let k0 = self.step_index(w0, t0_s);
        let mut k = k0;
        loop {
            if !self.step_exists(k) {
                break;
            }
            let s = self.swing_of_step(w0, k);
            if s.liftoff_s > t1_s {
                break;
            }
            if s.touchdown_s > t0_s {
                out.push(s);
            }
            k += 1;
        }
        out
    }

    /// The latest touch-down of `foot` in `(t_now_s, t_s]`, if its swing began before `t_s`: the
    /// foothold that foot stands on at `t_s` is then a planned one, not its current position.
    pub(crate) fn last_touchdown_before(
        &self,
        foot: Foot,
        t_now_s: f64,
        t_s: f64,
    ) -> Option<SwingPhase> {
        self.swings_between(t_now_s, t_s)
            .into_iter()
            .rev()
            .find(|s| s.foot == foot && s.touchdown_s <= t_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stance_gait_has_both_feet_down() {
        let g = GaitSchedule::new(GaitTiming::default());
        for k in 0..100 {
            assert_eq!(g.contact_at(k as f64 * 0.013), [true, true]);
        }
        assert!(g.swings_between(0.0, 10.0).is_empty());
    }

    #[test]
    fn walk_alternates_with_kuavo_timing() {
        let mut g = GaitSchedule::new(GaitTiming::default());
        g.request_walk(true, 1.0, Foot::Left);
        // Double support for 0.16 s, then the left foot swings for 0.35 s.
        assert_eq!(g.contact_at(1.10), [true, true]);
        assert_eq!(g.contact_at(1.20), [false, true]);
        assert_eq!(g.contact_at(1.50), [false, true]);
        assert_eq!(g.contact_at(1.51), [true, true]);
        assert_eq!(g.contact_at(1.70), [true, false]);
        let s = g.swing_at(1.3).unwrap();
        assert_eq!(s.foot, Foot::Left);
        assert!((s.liftoff_s - 1.16).abs() < 1e-12 && (s.touchdown_s - 1.51).abs() < 1e-12);
        // Swing fraction of the cycle: 0.35 / 0.51 per foot per two steps.
        let n = 10_000;
        let mut swing_l = 0;
        for i in 0..n {
            let t = 1.0 + 1.02 * i as f64 / n as f64;
            if !g.contact_at(t)[0] {
                swing_l += 1;
            }
        }
        let frac = swing_l as f64 / n as f64;
        assert!((frac - 0.35 / 1.02).abs() < 1e-3, "{frac}");
    }

    #[test]
    fn stop_finishes_steps_then_stands() {
        let mut g = GaitSchedule::new(GaitTiming::default());
        g.request_walk(true, 0.0, Foot::Right);
        g.request_walk(false, 0.3, Foot::Right); // during step 0 -> step 1 still runs
        assert!(g.is_walking(1.0));
        assert_eq!(g.contact_at(0.9), [false, true]); // step 1 swings the other foot
        assert!(!g.is_walking(1.02 + 1e-9));
        assert_eq!(g.contact_at(1.5), [true, true]);
        assert_eq!(g.swings_between(0.0, 10.0).len(), 2);
        // With two stop steps, step 2 runs as well.
        let mut g = GaitSchedule::new(GaitTiming::default());
        g.stop_steps = 2;
        g.request_walk(true, 0.0, Foot::Right);
        g.request_walk(false, 0.3, Foot::Right);
        assert_eq!(g.contact_at(1.4), [true, false]);
        assert!(!g.is_walking(1.53 + 1e-9));
        assert_eq!(g.swings_between(0.0, 10.0).len(), 3);
        // A new walk request after the stop starts over with step 0.
        g.request_walk(true, 3.0, Foot::Left);
        assert_eq!(g.contact_at(3.3), [false, true]);
    }

    #[test]
    fn fixed_steps_run_exactly_that_many() {
        let mut g = GaitSchedule::new(GaitTiming::default());
        g.start_fixed_steps(1.0, Foot::Right, 3);
        let swings = g.swings_between(0.0, 10.0);
        assert_eq!(swings.len(), 3);
        assert_eq!(
            swings.iter().map(|s| s.foot).collect::<Vec<_>>(),
            [Foot::Right, Foot::Left, Foot::Right]
        );
        assert!(g.is_walking(2.5) && !g.is_walking(1.0 + 3.0 * 0.51 + 1e-9));
        g.start_fixed_steps(5.0, Foot::Left, 0);
        assert!(!g.is_walking(5.1));
    }

    #[test]
    fn contact_over_interval_is_conservative() {
        let mut g = GaitSchedule::new(GaitTiming::default());
        g.request_walk(true, 0.0, Foot::Left);
        assert_eq!(g.contact_over(0.10, 0.15), [true, true]);
        assert_eq!(g.contact_over(0.12, 0.17), [false, true]);
        assert_eq!(g.contact_over(0.48, 0.53), [false, true]);
        assert_eq!(g.contact_over(0.51, 0.56), [true, true]);
        let td = g.last_touchdown_before(Foot::Left, 0.0, 0.8).unwrap();
        assert!((td.touchdown_s - 0.51).abs() < 1e-12);
        assert!(g.last_touchdown_before(Foot::Right, 0.0, 0.8).is_none());
    }
}
