//! Planar motion of the floating base on the ground, shared by the scenario format (start and end
//! poses), the planner (which plans stances and timed paths) and the controller (which walks to
//! goals and follows paths): [`Pose2`], [`TimedPose`] and its interpolation, and the distance
//! from a point to a segment on the ground.

use serde::{Deserialize, Serialize};

/// A planar pose of the robot's base on the ground, world frame.
///
/// Its serde form is the scenario file's `start = { x_m = .., y_m = .., yaw_rad = .. }`: the three
/// keys and no others, `yaw_rad` optional (0 when left out).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose2 {
    /// x in the world, m.
    pub x_m: f64,
    /// y in the world, m.
    pub y_m: f64,
    /// Heading about world z, rad. Default 0.
    #[serde(default)]
    pub yaw_rad: f64,
}

impl Pose2 {
    /// A pose from its parts.
    pub fn new(x_m: f64, y_m: f64, yaw_rad: f64) -> Self {
        Self { x_m, y_m, yaw_rad }
    }

    /// The position as `[x, y]`, m.
    pub fn xy(&self) -> [f64; 2] {
        [self.x_m, self.y_m]
    }

    /// Whether every value is finite.
    pub fn is_finite(&self) -> bool {
        self.x_m.is_finite() && self.y_m.is_finite() && self.yaw_rad.is_finite()
    }
}

/// One sample of a timed planar path: the base's pose at `t_s` and its velocity there, world
/// frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TimedPose {
    /// Time from the start of the path, s.
    pub t_s: f64,
    /// x, m.
    pub x_m: f64,
    /// y, m.
    pub y_m: f64,
    /// Heading, rad (may be unwrapped along the path).
    pub yaw_rad: f64,
    /// Velocity along world x, m/s.
    pub vx_mps: f64,
    /// Velocity along world y, m/s.
    pub vy_mps: f64,
    /// Yaw rate, rad/s.
    pub yaw_rate_radps: f64,
}

impl TimedPose {
    /// Whether every value is finite.
    pub fn is_finite(&self) -> bool {
        [
            self.t_s,
            self.x_m,
            self.y_m,
            self.yaw_rad,
            self.vx_mps,
            self.vy_mps,
            self.yaw_rate_radps,
        ]
        .iter()
        .all(|v| v.is_finite())
    }
}

/// The sample of `path` (times non-decreasing) at `t_s`, by linear interpolation between its
/// samples and clamped to its ends; `None` for an empty path.
pub fn sample_at(path: &[TimedPose], t_s: f64) -> Option<TimedPose> {
    let first = path.first()?;
    if t_s <= first.t_s {
        return Some(*first);
    }
    let k = path.partition_point(|s| s.t_s <= t_s);
    if k >= path.len() {
        return path.last().copied();
    }
    let (a, b) = (&path[k - 1], &path[k]);
    let span = b.t_s - a.t_s;
    let f = if span > 0.0 {
        (t_s - a.t_s) / span
    } else {
        1.0
    };
    let lerp = |x: f64, y: f64| x + f * (y - x);
    Some(TimedPose {
        t_s,
        x_m: lerp(a.x_m, b.x_m),
        y_m: lerp(a.y_m, b.y_m),
        yaw_rad: lerp(a.yaw_rad, b.yaw_rad),
        vx_mps: lerp(a.vx_mps, b.vx_mps),
        vy_mps: lerp(a.vy_mps, b.vy_mps),
        yaw_rate_radps: lerp(a.yaw_rate_radps, b.yaw_rate_radps),
    })
}

/// A directed segment `[from, to]` on the ground, m.
pub type Segment = [[f64; 2]; 2];

/// Where on segment `s` (from 0 at its start to 1 at its end) the point nearest to `p` lies
/// (0 for a segment of zero length).
pub fn segment_parameter(p: [f64; 2], s: &Segment) -> f64 {
    let [a, b] = *s;
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    if l2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// Squared distance from point `p` to segment `s`, m^2.
pub fn segment_distance_squared(p: [f64; 2], s: &Segment) -> f64 {
    let [a, b] = *s;
    let t = segment_parameter(p, s);
    let (dx, dy) = (
        p[0] - a[0] - t * (b[0] - a[0]),
        p[1] - a[1] - t * (b[1] - a[1]),
    );
    dx * dx + dy * dy
}

/// Distance from point `p` to segment `s`, m.
pub fn segment_distance(p: [f64; 2], s: &Segment) -> f64 {
    let [a, b] = *s;
    let t = segment_parameter(p, s);
    (p[0] - a[0] - t * (b[0] - a[0])).hypot(p[1] - a[1] - t * (b[1] - a[1]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(t: f64, x: f64) -> TimedPose {
        TimedPose {
            t_s: t,
            x_m: x,
            y_m: 0.0,
            yaw_rad: 0.0,
            vx_mps: x,
            vy_mps: 0.0,
            yaw_rate_radps: 0.0,
        }
    }

    #[test]
    fn samples_interpolate_and_clamp_to_the_ends() {
        let path = [at(0.0, 0.0), at(1.0, 2.0), at(1.0, 3.0), at(2.0, 5.0)];
        assert_eq!(sample_at(&path, -1.0).unwrap(), path[0]);
        assert_eq!(sample_at(&path, 9.0).unwrap(), path[3]);
        let s = sample_at(&path, 0.25).unwrap();
        assert!((s.x_m - 0.5).abs() < 1e-12 && (s.vx_mps - 0.5).abs() < 1e-12);
        // At a repeated time the later sample holds.
        assert_eq!(sample_at(&path, 1.0).unwrap().x_m, 3.0);
        assert!(sample_at(&[], 0.0).is_none());
        assert!(path[0].is_finite());
    }
}
