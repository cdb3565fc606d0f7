//! The time parametrisation of a walked path: the fastest way along a polyline of planar poses
//! (position and heading) that keeps the walking controller's command limits.
//!
//! Between two consecutive poses the base moves on a straight line and turns at a constant rate.
//! With `delta = (dx_b, dy_b, dyaw)` the piece's displacement in the heading frame of its middle
//! heading, its *full-speed time* is
//! `l = max(|dx_b| / vx_max(sign dx_b), |dy_b| / vy_max, |dyaw| / yaw_rate_max)`: the time the
//! piece takes when the axis that binds is at its limit. A path parameter `sigma` that grows by
//! `l` over each piece has a rate `sigma_dot in [0, 1]` (1: some axis at its limit), so the
//! body-frame command is `sigma_dot * delta / l`. The accelerations `sigma_ddot * delta / l` are
//! kept within `accel_mps2` (linear) and `yaw_accel_radps2`, and at each pose the command may
//! jump by no more than what those accelerations give in `corner_time_s` (a corner of the path, or
//! a change of the binding axis). The result is the classic forward-backward pass on
//! `sigma_dot^2` (time-optimal path parametrisation with velocity and acceleration bounds): start
//! and end at rest, accelerate as hard as allowed, cruise, brake as late as allowed.

use serde::{Deserialize, Serialize};

/// The walking controller's command limits, as the route's time model sees them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WalkingLimits {
    /// Largest forward speed, m/s (Kuavo's command limit: 0.4).
    pub forward_mps: f64,
    /// Largest backward speed, m/s.
    pub backward_mps: f64,
    /// Largest sideways speed, m/s (Kuavo: 0.2).
    pub sideways_mps: f64,
    /// Largest yaw rate, rad/s (Kuavo: 0.4).
    pub yaw_rate_radps: f64,
    /// Largest linear acceleration of the command, m/s^2.
    pub accel_mps2: f64,
    /// Largest yaw acceleration of the command, rad/s^2.
    pub yaw_accel_radps2: f64,
    /// A jump of the command at a pose of the path may be what the accelerations give in this
    /// time, s.
    pub corner_time_s: f64,
}

impl Default for WalkingLimits {
    fn default() -> Self {
        Self {
            forward_mps: 0.4,
            backward_mps: 0.2,
            sideways_mps: 0.2,
            yaw_rate_radps: 0.4,
            accel_mps2: 0.35,
            yaw_accel_radps2: 0.8,
            corner_time_s: 0.3,
        }
    }
}

impl WalkingLimits {
    /// Checks every value: finite and positive.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        for (name, v) in [
            ("forward_mps", self.forward_mps),
            ("backward_mps", self.backward_mps),
            ("sideways_mps", self.sideways_mps),
            ("yaw_rate_radps", self.yaw_rate_radps),
            ("accel_mps2", self.accel_mps2),
            ("yaw_accel_radps2", self.yaw_accel_radps2),
            ("corner_time_s", self.corner_time_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err((name, format!("must be a positive number, got {v:e}")));
            }
        }
        Ok(())
    }
}

/// A planar pose on a path; the heading is unwrapped along the path (it may leave `[-pi, pi]`),
/// so that consecutive poses turn the short way or the way the path means.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PathPose {
    /// x in the world, m.
    pub x_m: f64,
    /// y in the world, m.
    pub y_m: f64,
    /// Heading, rad (unwrapped along the path).
    pub yaw_rad: f64,
}

/// One sample of a timed path (the robot crate's planar type, which the controller follows).
pub use robot::planar::TimedPose as TrajectorySample;

/// One piece between two poses: its full-speed time and the bound on `sigma_ddot`.
struct Piece {
    /// Full-speed time `l`, s.
    full_speed_s: f64,
    /// Bound on `sigma_ddot`, 1/s.
    accel_bound: f64,
    /// World displacement per unit of `sigma`: `(dx, dy, dyaw) / l`.
    rate: [f64; 3],
}

fn pieces(poses: &[PathPose], limits: &WalkingLimits) -> Vec<Piece> {
    pieces_sharing(poses, limits, &mut Lengths::default())
}

/// The lengths of a path's pieces by position, with the displacements they are of: the kinds of
/// one leg walk the same points with other headings, so a length is looked up where the
/// displacement's bits are those of the path before (the same value, without its `hypot`).
#[derive(Default)]
pub(crate) struct Lengths(Vec<(u64, u64, f64)>);

impl Lengths {
    fn of(&mut self, k: usize, dx: f64, dy: f64) -> f64 {
        let key = (dx.to_bits(), dy.to_bits());
        match self.0.get(k) {
            Some(&(x, y, len)) if (x, y) == key => len,
            _ => {
                let len = dx.hypot(dy);
                if k < self.0.len() {
                    self.0[k] = (key.0, key.1, len);
                } else if k == self.0.len() {
                    self.0.push((key.0, key.1, len));
                }
                len
            }
        }
    }
}

fn pieces_sharing(poses: &[PathPose], limits: &WalkingLimits, lengths: &mut Lengths) -> Vec<Piece> {
    // The leave, the approach and a straight shift keep one heading over many pieces: its sine
    // and cosine are reused while the mid-heading's bits repeat (the same values).
    let mut trig: Option<(u64, (f64, f64))> = None;
    poses
        .windows(2)
        .enumerate()
        .map(|(k, w)| {
            let (dx, dy, dyaw) = (
                w[1].x_m - w[0].x_m,
                w[1].y_m - w[0].y_m,
                w[1].yaw_rad - w[0].yaw_rad,
            );
            let mid = 0.5 * (w[0].yaw_rad + w[1].yaw_rad);
            let (s, c) = match trig {
                Some((bits, sc)) if bits == mid.to_bits() => sc,
                _ => {
                    let sc = mid.sin_cos();
                    trig = Some((mid.to_bits(), sc));
                    sc
                }
            };
            let dxb = c * dx + s * dy;
            let dyb = -s * dx + c * dy;
            let vx = if dxb >= 0.0 {
                limits.forward_mps
            } else {
                limits.backward_mps
            };
            let l = (dxb.abs() / vx)
                .max(dyb.abs() / limits.sideways_mps)
                .max(dyaw.abs() / limits.yaw_rate_radps);
            if l <= 0.0 {
                return Piece {
                    full_speed_s: 0.0,
                    accel_bound: f64::INFINITY,
                    rate: [0.0; 3],
                };
            }
            let lin = lengths.of(k, dx, dy) / l;
            let ang = dyaw.abs() / l;
            let mut accel_bound = f64::INFINITY;
            if lin > 0.0 {
                accel_bound = accel_bound.min(limits.accel_mps2 / lin);
            }
            if ang > 0.0 {
                accel_bound = accel_bound.min(limits.yaw_accel_radps2 / ang);
            }
            Piece {
                full_speed_s: l,
                accel_bound,
                rate: [dx / l, dy / l, dyaw / l],
            }
        })
        .collect()
}

/// The bound on `sigma_dot` at the pose between pieces `a` and `b`: the command's jump there
/// stays within what the accelerations give in `corner_time_s`.
fn corner_bound(a: &Piece, b: &Piece, limits: &WalkingLimits) -> f64 {
    let (jx, jy) = (a.rate[0] - b.rate[0], a.rate[1] - b.rate[1]);
    let jump_ang = (a.rate[2] - b.rate[2]).abs();
    let mut u: f64 = 1.0;
    let allowed = limits.accel_mps2 * limits.corner_time_s;
    // Along a smooth path the jump is far below what is allowed, and the bound is 1 whatever its
    // exact length: the length (a `hypot`, at every pose) only where it may bind. The square's
    // margin covers its rounding, so the result has the same bits.
    if jx * jx + jy * jy >= SQUARE_MARGIN * allowed * allowed {
        let jump_lin = jx.hypot(jy);
        if jump_lin > 0.0 {
            u = u.min(allowed / jump_lin);
        }
    }
    if jump_ang > 0.0 {
        u = u.min(limits.yaw_accel_radps2 * limits.corner_time_s / jump_ang);
    }
    u
}

/// Time to cover a piece of full-speed time `l` entering at rate `u0` and leaving at `u1` with
/// `|sigma_ddot| <= a` and `sigma_dot <= 1`: accelerate, cruise if the cap is reached, brake.
fn piece_time_s(l: f64, u0: f64, u1: f64, a: f64) -> f64 {
    if l <= 0.0 {
        return 0.0;
    }
    if !a.is_finite() {
        return l;
    }
    let peak_sq = (2.0 * a * l + u0 * u0 + u1 * u1) / 2.0;
    if peak_sq <= 1.0 {
        let peak = peak_sq.sqrt();
        (peak - u0) / a + (peak - u1) / a
    } else {
        let d_acc = (1.0 - u0 * u0) / (2.0 * a);
        let d_dec = (1.0 - u1 * u1) / (2.0 * a);
        (1.0 - u0) / a + (1.0 - u1) / a + (l - d_acc - d_dec).max(0.0)
    }
}

/// A slow arrival: over the last `distance_m` of a path the base moves at most `speed_mps`, so
/// that the gait, which stops a while after its command does, comes to rest close to the goal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arrival {
    /// Length of the slow part, m.
    pub distance_m: f64,
    /// Its speed limit, m/s.
    pub speed_mps: f64,
}

/// The largest rate `sigma_dot` at each pose of `poses` (not empty; its pieces `ps`), the first
/// and the last at rest, within `limits` and the `arrival` speed limit.
fn rate_profile(
    poses: &[PathPose],
    ps: &[Piece],
    limits: &WalkingLimits,
    arrival: Option<Arrival>,
) -> Vec<f64> {
    let n = poses.len();
    // Rate bounds at the poses, then the forward and backward passes on sigma_dot^2.
    let mut u = vec![1.0f64; n];
    u[0] = 0.0;
    u[n - 1] = 0.0;
    for k in 1..n - 1 {
        u[k] = u[k].min(corner_bound(&ps[k - 1], &ps[k], limits));
    }
    if let Some(arr) = arrival {
        // The slow part, back from the goal: the rate at which the faster adjacent piece moves
        // at `speed_mps`.
        let mut to_go = 0.0;
        for k in (1..n - 1).rev() {
            to_go += (poses[k + 1].x_m - poses[k].x_m).hypot(poses[k + 1].y_m - poses[k].y_m);
            if to_go > arr.distance_m {
                break;
            }
            let speed = |p: &Piece| p.rate[0].hypot(p.rate[1]);
            let fastest = speed(&ps[k - 1]).max(speed(&ps[k]));
            if fastest > 0.0 {
                u[k] = u[k].min(arr.speed_mps / fastest);
            }
        }
    }
    for k in 0..n - 1 {
        u[k + 1] = capped(
            u[k + 1],
            u[k] * u[k] + 2.0 * ps[k].accel_bound * ps[k].full_speed_s,
        );
    }
    for k in (0..n - 1).rev() {
        u[k] = capped(
            u[k],
            u[k + 1] * u[k + 1] + 2.0 * ps[k].accel_bound * ps[k].full_speed_s,
        );
    }
    u
}

/// Below 1 by far more than the rounding of a square: `x * x < SQUARE_MARGIN * y` (all
/// non-negative) proves `x < sqrt(y)` for the exact values.
const SQUARE_MARGIN: f64 = 1.0 - 1e-12;

/// `u.min(reach_sq.sqrt())`, the same bits, without the square root (a long latency on the
/// passes' chain of dependencies) where `u` is certainly the smaller: while the rate cruises at
/// its cap, or brakes for a bound ahead.
fn capped(u: f64, reach_sq: f64) -> f64 {
    if u * u < SQUARE_MARGIN * reach_sq {
        u
    } else {
        u.min(reach_sq.sqrt())
    }
}

/// The time of arrival at each pose after the first, summed piece by piece in path order.
fn arrival_times_s(ps: &[Piece], u: &[f64]) -> impl Iterator<Item = f64> {
    ps.iter().enumerate().scan(0.0, move |t, (k, p)| {
        *t += piece_time_s(p.full_speed_s, u[k], u[k + 1], p.accel_bound);
        Some(*t)
    })
}

/// The fastest timing of `poses` (the first and the last at rest) within `limits` and the
/// `arrival` speed limit: one sample per pose, with the time of arrival and the velocity there
/// (the mean of the two pieces' velocities at a pose between them). Duplicate consecutive poses
/// take no time.
pub fn time_parametrize(
    poses: &[PathPose],
    limits: &WalkingLimits,
    arrival: Option<Arrival>,
) -> Vec<TrajectorySample> {
    let n = poses.len();
    if n == 0 {
        return Vec::new();
    }
    let ps = pieces(poses, limits);
    let u = rate_profile(poses, &ps, limits, arrival);
    let times = std::iter::once(0.0).chain(arrival_times_s(&ps, &u));
    let mut out = Vec::with_capacity(n);
    for (k, t) in times.enumerate() {
        let rate = match (k.checked_sub(1).map(|i| &ps[i]), ps.get(k)) {
            (Some(a), Some(b)) => [0, 1, 2].map(|i| 0.5 * (a.rate[i] + b.rate[i])),
            (Some(a), None) => a.rate,
            (None, Some(b)) => b.rate,
            (None, None) => [0.0; 3],
        };
        out.push(TrajectorySample {
            t_s: t,
            x_m: poses[k].x_m,
            y_m: poses[k].y_m,
            yaw_rad: poses[k].yaw_rad,
            vx_mps: u[k] * rate[0],
            vy_mps: u[k] * rate[1],
            yaw_rate_radps: u[k] * rate[2],
        });
    }
    out
}

/// The duration of [`time_parametrize`]'s timing of `poses`, without its samples, s (the same
/// bits: the same sum in the same order); `None` when it is certainly above `beat_s`, seen from
/// its lower bound, the sum of the pieces' full-speed times (the rate is at most 1).
pub fn parametrized_duration_below_s(
    poses: &[PathPose],
    limits: &WalkingLimits,
    arrival: Option<Arrival>,
    beat_s: f64,
) -> Option<f64> {
    let timing = PathTiming::new(poses, limits);
    (!timing.is_above(beat_s)).then(|| timing.duration_s(poses, limits, arrival))
}

/// A path's pieces before its rate profile: their full-speed times sum to a lower bound of its
/// duration, so that of several paths only those whose bound can beat the best need the profile.
pub(crate) struct PathTiming {
    pieces: Vec<Piece>,
    lower_s: f64,
}

impl PathTiming {
    /// The pieces of `poses` within `limits`.
    ///
    /// The bound is the time of the whole path as a single piece with the largest of the pieces'
    /// `sigma_ddot` bounds, from rest to rest: the timing's `sigma` starts and stops at rest,
    /// never exceeds rate 1 and nowhere accelerates faster, so it takes at least that long.
    /// Above the sum of the full-speed times by about the start's and the stop's ramps, it
    /// leaves fewer kinds of leg to time in full.
    pub(crate) fn new(poses: &[PathPose], limits: &WalkingLimits) -> Self {
        Self::sharing(poses, limits, &mut Lengths::default())
    }

    /// [`PathTiming::new`], the pieces' lengths shared with the paths `lengths` has seen.
    pub(crate) fn sharing(
        poses: &[PathPose],
        limits: &WalkingLimits,
        lengths: &mut Lengths,
    ) -> Self {
        let pieces = pieces_sharing(poses, limits, lengths);
        let full_speed_s: f64 = pieces.iter().map(|p| p.full_speed_s).sum();
        let accel_max = pieces
            .iter()
            .filter(|p| p.full_speed_s > 0.0)
            .map(|p| p.accel_bound)
            .fold(0.0, f64::max);
        let lower_s = if accel_max > 0.0 {
            piece_time_s(full_speed_s, 0.0, 0.0, accel_max).max(full_speed_s)
        } else {
            full_speed_s
        };
        Self { pieces, lower_s }
    }

    /// The lower bound of the duration, s.
    pub(crate) fn lower_s(&self) -> f64 {
        self.lower_s
    }

    /// Whether the duration is certainly above `beat_s` (its lower bound is, by a margin far
    /// above the rounding of the sums).
    pub(crate) fn is_above(&self, beat_s: f64) -> bool {
        self.lower_s > beat_s + 1e-9 * beat_s.abs().max(1.0)
    }

    /// The duration of [`time_parametrize`]'s timing of `poses` (those this was made of), s:
    /// the same bits.
    pub(crate) fn duration_s(
        &self,
        poses: &[PathPose],
        limits: &WalkingLimits,
        arrival: Option<Arrival>,
    ) -> f64 {
        if poses.is_empty() {
            return 0.0;
        }
        let u = rate_profile(poses, &self.pieces, limits, arrival);
        arrival_times_s(&self.pieces, &u).last().unwrap_or(0.0)
    }
}

/// Duration of a timed path, s (0 for an empty one).
pub fn duration_s(samples: &[TrajectorySample]) -> f64 {
    samples.last().map_or(0.0, |s| s.t_s)
}

pub use robot::planar::sample_at;

/// The timed path resampled every `dt_s` (and at its end), for storage and following.
pub fn resample(samples: &[TrajectorySample], dt_s: f64) -> Vec<TrajectorySample> {
    let total = duration_s(samples);
    if samples.is_empty() || dt_s.is_nan() || dt_s <= 0.0 {
        return samples.to_vec();
    }
    let n = (total / dt_s).floor() as usize;
    let mut out: Vec<TrajectorySample> = (0..=n)
        .filter_map(|k| sample_at(samples, k as f64 * dt_s))
        .collect();
    if total - n as f64 * dt_s > 1e-9
        && let Some(last) = samples.last()
    {
        out.push(*last);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(x: f64, y: f64, yaw: f64) -> PathPose {
        PathPose {
            x_m: x,
            y_m: y,
            yaw_rad: yaw,
        }
    }

    /// A straight line sampled every `step_m`.
    fn line(from: [f64; 2], to: [f64; 2], yaw: f64, step_m: f64) -> Vec<PathPose> {
        let len = (to[0] - from[0]).hypot(to[1] - from[1]);
        let n = (len / step_m).ceil() as usize;
        (0..=n)
            .map(|k| {
                let f = k as f64 / n as f64;
                pose(
                    from[0] + f * (to[0] - from[0]),
                    from[1] + f * (to[1] - from[1]),
                    yaw,
                )
            })
            .collect()
    }

    #[test]
    fn a_long_straight_walk_accelerates_cruises_and_brakes() {
        let lim = WalkingLimits::default();
        let tr = time_parametrize(&line([0.0, 0.0], [4.0, 0.0], 0.0, 0.05), &lim, None);
        // Trapezoid: 4 m at 0.4 m/s plus the time lost ramping up and down at 0.25 m/s^2.
        let v = lim.forward_mps;
        let expected = 4.0 / v + v / lim.accel_mps2;
        assert!(
            (duration_s(&tr) - expected).abs() < 1e-9,
            "{}",
            duration_s(&tr)
        );
        let peak = tr.iter().map(|s| s.vx_mps).fold(0.0, f64::max);
        assert!((peak - v).abs() < 1e-9);
        assert_eq!(tr[0].vx_mps, 0.0);
        assert_eq!(tr.last().unwrap().vx_mps, 0.0);
    }

    #[test]
    fn sideways_and_backwards_take_their_own_limits_and_the_heading_frame_is_the_robots() {
        let lim = WalkingLimits::default();
        // Facing +y and moving along +x: the robot's right, at the sideways limit.
        let side = time_parametrize(
            &line([0.0, 0.0], [2.0, 0.0], std::f64::consts::FRAC_PI_2, 0.05),
            &lim,
            None,
        );
        let expected = 2.0 / lim.sideways_mps + lim.sideways_mps / lim.accel_mps2;
        assert!((duration_s(&side) - expected).abs() < 1e-9);
        // Facing +x, moving along -x: backwards.
        let back = time_parametrize(&line([0.0, 0.0], [-2.0, 0.0], 0.0, 0.05), &lim, None);
        let expected = 2.0 / lim.backward_mps + lim.backward_mps / lim.accel_mps2;
        assert!((duration_s(&back) - expected).abs() < 1e-9);
    }

    #[test]
    fn a_turn_on_the_spot_is_timed_by_the_yaw_limits() {
        let lim = WalkingLimits::default();
        let poses: Vec<PathPose> = (0..=40)
            .map(|k| pose(1.0, 1.0, std::f64::consts::PI * k as f64 / 40.0))
            .collect();
        let tr = time_parametrize(&poses, &lim, None);
        let w = lim.yaw_rate_radps;
        let expected = std::f64::consts::PI / w + w / lim.yaw_accel_radps2;
        assert!((duration_s(&tr) - expected).abs() < 1e-9);
        assert!(tr.iter().all(|s| s.vx_mps == 0.0 && s.vy_mps == 0.0));
    }

    #[test]
    fn a_right_angle_corner_slows_the_walk_down_to_the_allowed_jump() {
        let lim = WalkingLimits::default();
        let mut poses = line([0.0, 0.0], [2.0, 0.0], 0.0, 0.05);
        let mut second = line([2.0, 0.0], [2.0, 2.0], 0.0, 0.05);
        second.remove(0);
        poses.extend(second);
        let tr = time_parametrize(&poses, &lim, None);
        let corner = tr
            .iter()
            .find(|s| (s.x_m - 2.0).abs() < 1e-12 && s.y_m.abs() < 1e-12)
            .expect("the corner is a pose");
        let speed = corner.vx_mps.hypot(corner.vy_mps);
        // The mean of the two pieces' velocities at the corner; the jump between them is at most
        // accel * corner_time.
        assert!(speed < lim.accel_mps2 * lim.corner_time_s, "{speed}");
        // No sample exceeds the axis limits in the heading frame (heading 0 throughout).
        for s in &tr {
            assert!(s.vx_mps <= lim.forward_mps + 1e-9);
            assert!(s.vy_mps.abs() <= lim.sideways_mps + 1e-9);
        }
    }

    #[test]
    fn the_arrival_is_slow_and_costs_what_its_speed_limit_implies() {
        let lim = WalkingLimits::default();
        let poses = line([0.0, 0.0], [3.0, 0.0], 0.0, 0.05);
        let fast = time_parametrize(&poses, &lim, None);
        let arrival = Arrival {
            distance_m: 0.3,
            speed_mps: 0.1,
        };
        let slow = time_parametrize(&poses, &lim, Some(arrival));
        for s in &slow {
            if s.x_m > 3.0 - 0.3 + 1e-9 {
                assert!(s.vx_mps <= 0.1 + 1e-9, "{s:?}");
            }
        }
        assert!(duration_s(&slow) > duration_s(&fast) + 1.0);
        assert!(duration_s(&slow) < duration_s(&fast) + 0.3 / 0.1);
    }

    #[test]
    fn the_duration_alone_is_the_timed_paths_and_its_bound_rules_out_only_slower_paths() {
        let lim = WalkingLimits::default();
        let arrival = Some(Arrival {
            distance_m: 0.2,
            speed_mps: 0.15,
        });
        // A walk round a corner with a turning heading, and a turn on the spot.
        let mut poses = line([0.0, 0.0], [1.5, 0.0], 0.3, 0.05);
        let mut second = line([1.5, 0.0], [1.5, 1.0], 0.3, 0.05);
        second.remove(0);
        poses.extend(second);
        for (k, p) in poses.iter_mut().enumerate() {
            p.yaw_rad += 0.02 * k as f64;
        }
        let spin: Vec<PathPose> = (0..=20).map(|k| pose(0.0, 0.0, 0.1 * k as f64)).collect();
        for path in [poses, spin, vec![pose(1.0, 1.0, 0.0)], Vec::new()] {
            let full = duration_s(&time_parametrize(&path, &lim, arrival));
            let alone = parametrized_duration_below_s(&path, &lim, arrival, f64::INFINITY);
            assert_eq!(alone.map(f64::to_bits), Some(full.to_bits()));
            assert_eq!(
                parametrized_duration_below_s(&path, &lim, arrival, full),
                Some(full)
            );
            // Ruled out only below its lower bound, which is below the duration.
            if let Some(d) = parametrized_duration_below_s(&path, &lim, arrival, 0.5 * full) {
                assert_eq!(d, full);
            }
            if full > 0.0 {
                assert!(parametrized_duration_below_s(&path, &lim, arrival, 0.01 * full).is_none());
            }
        }
    }

    #[test]
    fn resampling_keeps_the_ends_and_interpolates() {
        let lim = WalkingLimits::default();
        let tr = time_parametrize(&line([0.0, 0.0], [1.0, 0.0], 0.0, 0.05), &lim, None);
        let r = resample(&tr, 0.1);
        assert_eq!(r[0], tr[0]);
        assert_eq!(r.last().unwrap().x_m, 1.0);
        assert!((r.last().unwrap().t_s - duration_s(&tr)).abs() < 1e-12);
        for w in r.windows(2) {
            assert!(w[1].t_s > w[0].t_s && w[1].x_m >= w[0].x_m);
        }
        assert!(sample_at(&[], 0.0).is_none());
    }
}
