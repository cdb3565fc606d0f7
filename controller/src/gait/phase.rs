//! Gait timing and the description of one swing.

use crate::types::Foot;

/// Timing of the walking gait. Each step is a double-support phase followed by the swing of one
/// foot:
///
/// ```text
///   step k:   |<-- double support -->|<------------ swing ------------>|
///             t0 + k T               t0 + k T + (T - T_sw)          t0 + (k+1) T
/// ```
///
/// Kuavo's `walk` gait (gait.info) is SS 0.05, toe-off 0.07, swing 0.35, heel-strike 0.04 s per
/// step (0.51 s); toe-off and heel-strike are run as flat-foot stance, so double support is
/// 0.16 s and swing 0.35 s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct GaitTiming {
    /// Duration of one step, s. Default 0.51.
    pub step_s: f64,
    /// Swing duration within a step, s. Default 0.35.
    pub swing_s: f64,
}

impl Default for GaitTiming {
    fn default() -> Self {
        Self {
            step_s: 0.51,
            swing_s: 0.35,
        }
    }
}

impl GaitTiming {
    /// Double-support time at the start of each step, s.
    pub(crate) fn double_support_s(&self) -> f64 {
        self.step_s - self.swing_s
    }

    /// How long a foot stays on the ground between two of its swings while walking, s.
    pub fn stance_s(&self) -> f64 {
        2.0 * self.step_s - self.swing_s
    }
}

/// One swing of one foot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SwingPhase {
    /// The swinging foot.
    pub foot: Foot,
    /// Index of the step this swing belongs to (0 = first step of the walk).
    pub step_index: usize,
    /// Lift-off time, s.
    pub liftoff_s: f64,
    /// Touch-down time, s.
    pub touchdown_s: f64,
}

impl SwingPhase {
    /// Swing progress at time `t_s`, clamped to [0, 1].
    pub fn progress(&self, t_s: f64) -> f64 {
        ((t_s - self.liftoff_s) / (self.touchdown_s - self.liftoff_s)).clamp(0.0, 1.0)
    }
}
