//! The route: what the robot walks from the start through every stance to the end, and what each
//! part is predicted to take.
//!
//! A [`Route`] has one [`RouteLeg`] per walk (start to the first stance, stance to stance, the
//! last stance to the end) and one [`RouteStance`] per stance. A leg is a timed path
//! ([`trajectory`]) built on the leg geometry of [`geometry`] (leave the stance, walk round the
//! car, approach the next one, or a direct shift between neighbours), the fastest of the kinds
//! that are allowed. Its predicted time and each stance's come from the [`time_model`]. The
//! selection's travel costs are these predicted leg times, so the MIP optimises what the trial
//! executes; the walking controller's route follower tracks the legs' trajectories.

pub(crate) mod arm_moves;
pub mod geometry;
pub mod time_model;
pub mod trajectory;

use crate::settings::RouteSettings;
use crate::travel::TravelMap;
use geometry::{LegEnd, LegKind, LegShapes};
use robot::planar::Pose2;
use serde::Serialize;
use time_model::{StanceWork, TimeModel};
use trajectory::{
    Arrival, Lengths, PathPose, PathTiming, TrajectorySample, WalkingLimits, duration_s, resample,
    time_parametrize,
};

/// One walk of the route.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RouteLeg {
    /// Where it starts.
    pub from: Pose2,
    /// Where it ends.
    pub to: Pose2,
    /// How its path and headings were built.
    pub kind: LegKind,
    /// Length of its path, m.
    pub length_m: f64,
    /// Duration of its trajectory, s.
    pub motion_s: f64,
    /// Its predicted time ([`TimeModel::leg_s`]), s.
    pub predicted_s: f64,
    /// The trajectory, sampled every [`RouteSettings::sample_period_s`] (and at its end).
    pub trajectory: Vec<TrajectorySample>,
}

/// One stance of the route.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RouteStance {
    /// What it does.
    pub work: StanceWork,
    /// Its predicted time ([`TimeModel::stance_s`]), s.
    pub predicted_s: f64,
}

/// The whole route.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Route {
    /// The walks, start to end (`stances.len() + 1` of them).
    pub legs: Vec<RouteLeg>,
    /// The stances, in visiting order.
    pub stances: Vec<RouteStance>,
    /// Sum of the legs' and the stances' predicted times, s.
    pub predicted_task_time_s: f64,
}

impl Route {
    /// Total length of the legs, m.
    pub fn length_m(&self) -> f64 {
        self.legs.iter().map(|l| l.length_m).sum()
    }

    /// The walked path as one polyline (the legs' trajectory samples), m.
    pub fn path_m(&self) -> Vec<[f64; 2]> {
        let mut out: Vec<[f64; 2]> = Vec::new();
        for l in &self.legs {
            out.extend(l.trajectory.iter().map(|s| [s.x_m, s.y_m]));
        }
        out.dedup();
        out
    }
}

/// The order in which [`RoutePlanner`] tries the kinds of a leg: most often fastest first (on
/// random sets round the sedan, the diagonal walks are the fastest kind of 3 legs in 4).
const TRY_ORDER: [LegKind; 6] = [
    LegKind::Direct,
    LegKind::DiagonalLeft,
    LegKind::DiagonalRight,
    LegKind::Sideways,
    LegKind::Forward,
    LegKind::Backward,
];

/// Builds legs and predicts their times: the travel map, the route settings, the walking limits
/// and the time model together.
#[derive(Clone, Copy, Debug)]
pub struct RoutePlanner<'a> {
    /// Where the walk may go.
    pub travel: &'a TravelMap,
    /// How legs are built.
    pub settings: &'a RouteSettings,
    /// The walking controller's limits.
    pub limits: &'a WalkingLimits,
    /// The time model.
    pub time_model: &'a TimeModel,
}

impl RoutePlanner<'_> {
    /// The diagonal kinds' angle between heading and path, rad.
    fn diagonal_rad(&self) -> f64 {
        (self.settings.diagonal_sideways_share * self.limits.sideways_mps)
            .atan2(self.limits.forward_mps)
    }

    fn arrival(&self) -> Arrival {
        Arrival {
            distance_m: self.settings.arrival_distance_m,
            speed_mps: self.settings.arrival_speed_mps,
        }
    }

    /// `pose` prepared as an end of many legs ([`RoutePlanner::leg_time_between_s`]).
    pub fn leg_end(&self, pose: &Pose2) -> LegEnd {
        LegEnd::new(self.travel, pose)
    }

    /// The fastest allowed kind of leg between two prepared ends, its poses and its
    /// trajectory's duration, s. Ties go to the kind listed first in [`LegKind::ALL`]. Every
    /// allowed kind's pieces are built first and the kinds timed in the order of their lower
    /// bounds, most often fastest first: once the best duration is below the next bound, no
    /// kind left can beat it or tie, and none is timed.
    fn fastest_kind(&self, a: &LegEnd, b: &LegEnd) -> (LegKind, Vec<PathPose>, f64) {
        let shapes = LegShapes::new(self.travel, a, b, self.settings, self.diagonal_rad());
        let rank = |k: LegKind| LegKind::ALL.iter().position(|&x| x == k);
        let mut lengths = Lengths::default();
        let mut kinds: Vec<(LegKind, Vec<PathPose>, PathTiming)> = TRY_ORDER
            .iter()
            .filter_map(|&kind| {
                let poses = shapes.poses(kind)?;
                let timing = PathTiming::sharing(&poses, self.limits, &mut lengths);
                Some((kind, poses, timing))
            })
            .collect();
        // Stable: equal bounds keep the try order.
        kinds.sort_by(|x, y| x.2.lower_s().total_cmp(&y.2.lower_s()));
        let arrival = Some(self.arrival());
        let mut best: Option<(LegKind, Vec<PathPose>, f64)> = None;
        for (kind, poses, timing) in kinds {
            if best.as_ref().is_some_and(|b| timing.is_above(b.2)) {
                break;
            }
            let d = timing.duration_s(&poses, self.limits, arrival);
            let better = best
                .as_ref()
                .is_none_or(|(k, _, b)| d < *b || (d == *b && rank(kind) < rank(*k)));
            if better {
                best = Some((kind, poses, d));
            }
        }
        best.expect("the walk round is always allowed")
    }

    /// The fastest allowed leg from `a` to `b`: its kind and its full-resolution trajectory (one
    /// sample per pose). Ties go to the kind listed first in [`LegKind::ALL`].
    pub fn fastest(&self, a: &Pose2, b: &Pose2) -> (LegKind, Vec<TrajectorySample>) {
        let (kind, poses, _) = self.fastest_kind(&self.leg_end(a), &self.leg_end(b));
        (
            kind,
            time_parametrize(&poses, self.limits, Some(self.arrival())),
        )
    }

    /// The predicted time of the fastest leg from `a` to `b`, s.
    pub fn leg_time_s(&self, a: &Pose2, b: &Pose2) -> f64 {
        self.leg_time_between_s(&self.leg_end(a), &self.leg_end(b))
    }

    /// The predicted time of the fastest leg between two prepared ends, s (as
    /// [`RoutePlanner::leg_time_s`] gives it for their poses).
    pub fn leg_time_between_s(&self, a: &LegEnd, b: &LegEnd) -> f64 {
        self.time_model.leg_s(self.fastest_kind(a, b).2)
    }

    /// The fastest leg from `a` to `b`, resampled for the plan.
    pub fn leg(&self, a: &Pose2, b: &Pose2) -> RouteLeg {
        let (kind, tr) = self.fastest(a, b);
        let motion_s = duration_s(&tr);
        let length_m = tr
            .windows(2)
            .map(|w| (w[1].x_m - w[0].x_m).hypot(w[1].y_m - w[0].y_m))
            .sum();
        RouteLeg {
            from: *a,
            to: *b,
            kind,
            length_m,
            motion_s,
            predicted_s: self.time_model.leg_s(motion_s),
            trajectory: resample(&tr, self.settings.sample_period_s),
        }
    }

    /// The route from `start` through `stances` (pose and work each) to `end`.
    pub fn route(&self, start: &Pose2, stances: &[(Pose2, StanceWork)], end: &Pose2) -> Route {
        let mut poses = vec![*start];
        poses.extend(stances.iter().map(|s| s.0));
        poses.push(*end);
        let legs: Vec<RouteLeg> = poses.windows(2).map(|w| self.leg(&w[0], &w[1])).collect();
        let stances: Vec<RouteStance> = stances
            .iter()
            .map(|(_, work)| RouteStance {
                work: *work,
                predicted_s: self.time_model.stance_s(work),
            })
            .collect();
        let predicted_task_time_s = legs.iter().map(|l| l.predicted_s).sum::<f64>()
            + stances.iter().map(|s| s.predicted_s).sum::<f64>();
        Route {
            legs,
            stances,
            predicted_task_time_s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    /// What a route planner around the box car borrows, at the default settings.
    struct Fixture {
        travel: TravelMap,
        settings: RouteSettings,
        limits: WalkingLimits,
        model: TimeModel,
    }

    impl Fixture {
        fn new() -> Self {
            Self {
                travel: geometry::tests::box_car(),
                settings: RouteSettings::default(),
                limits: WalkingLimits::default(),
                model: TimeModel::default(),
            }
        }

        fn planner(&self) -> RoutePlanner<'_> {
            RoutePlanner {
                travel: &self.travel,
                settings: &self.settings,
                limits: &self.limits,
                time_model: &self.model,
            }
        }
    }

    #[test]
    fn the_fastest_kind_is_the_one_every_kind_timed_in_full_gives() {
        let f = Fixture::new();
        let (travel, settings, limits, model) = (&f.travel, &f.settings, &f.limits, &f.model);
        let rp = f.planner();
        let diagonal = rp.diagonal_rad();
        let mut poses = Vec::new();
        for k in 0..16 {
            let a = std::f64::consts::TAU * k as f64 / 16.0;
            let (r, yaw) = (1.6 + 0.3 * (k % 3) as f64, a + PI + 0.4 * (k % 2) as f64);
            poses.push(Pose2::new(r * 1.3 * a.cos(), r * 0.8 * a.sin(), yaw));
        }
        let mut kinds = std::collections::BTreeSet::new();
        for a in &poses {
            for b in &poses {
                // Every allowed kind timed in full; the first of the fastest.
                let mut best: Option<(LegKind, f64)> = None;
                for kind in LegKind::ALL {
                    let Some(p) = geometry::leg_poses(travel, a, b, kind, settings, diagonal)
                    else {
                        continue;
                    };
                    let d = duration_s(&time_parametrize(&p, limits, Some(rp.arrival())));
                    if best.is_none_or(|(_, t)| d < t) {
                        best = Some((kind, d));
                    }
                }
                let (kind, d) = best.expect("the walk round is always allowed");
                let (fast_kind, tr) = rp.fastest(a, b);
                assert_eq!(fast_kind, kind);
                assert_eq!(duration_s(&tr).to_bits(), d.to_bits());
                let t = rp.leg_time_between_s(&rp.leg_end(a), &rp.leg_end(b));
                assert_eq!(t.to_bits(), model.leg_s(d).to_bits());
                kinds.insert(format!("{kind:?}"));
            }
        }
        assert!(kinds.len() >= 3, "{kinds:?}");
    }

    #[test]
    fn neighbours_shift_directly_and_far_stances_walk_round_forward() {
        let f = Fixture::new();
        let (settings, limits, model) = (&f.settings, &f.limits, &f.model);
        let rp = f.planner();
        let a = Pose2::new(0.0, -1.3, FRAC_PI_2);
        let near = Pose2::new(0.6, -1.3, FRAC_PI_2);
        let leg = rp.leg(&a, &near);
        assert_eq!(leg.kind, LegKind::Direct);
        // 0.6 m sideways at 0.2 m/s with the ramps, slower over the arrival.
        let expected = 0.6 / limits.sideways_mps + limits.sideways_mps / limits.accel_mps2;
        assert!(leg.motion_s > expected, "{}", leg.motion_s);
        assert!(
            leg.motion_s < expected + settings.arrival_distance_m / settings.arrival_speed_mps,
            "{}",
            leg.motion_s
        );
        assert!((leg.predicted_s - model.leg_s(leg.motion_s)).abs() < 1e-12);
        let far = Pose2::new(-1.0, 1.3, -FRAC_PI_2);
        let leg = rp.leg(&a, &far);
        assert!(
            matches!(
                leg.kind,
                LegKind::Forward | LegKind::DiagonalLeft | LegKind::DiagonalRight
            ),
            "{:?}",
            leg.kind
        );
        assert!(leg.length_m > 4.0);
        // The stored trajectory runs from the start to the goal.
        let (s0, s1) = (leg.trajectory[0], *leg.trajectory.last().unwrap());
        assert!((s0.x_m - a.x_m).abs() < 1e-12 && (s1.y_m - far.y_m).abs() < 1e-12);
        assert!((s1.t_s - leg.motion_s).abs() < 1e-9);
        let work = StanceWork {
            targets: 1,
            dwell_s: 2.0,
            arm_moves_s: 1.0,
            planned_paths: 0,
        };
        let route = rp.route(&a, &[(near, work)], &far);
        assert_eq!(route.legs.len(), 2);
        let sum: f64 =
            route.legs.iter().map(|l| l.predicted_s).sum::<f64>() + route.stances[0].predicted_s;
        assert!((route.predicted_task_time_s - sum).abs() < 1e-9);
    }
}
