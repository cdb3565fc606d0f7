//! [`PlannerSettings`]: every planner setting, its unit and its default; the `[planner]` section of
//! a scenario file deserialises into it, overriding any subset.

use robot::standing::NOMINAL_BASE_HEIGHT_M;
use serde::{Deserialize, Serialize};

/// How the travel cost `d_ij` between two stances is measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum TravelDistance {
    /// Shortest walk around the vehicle footprint inflated by the robot's half width plus a margin.
    #[default]
    AroundBody,
    /// Straight line between the stances (the paper's `d_ij`, which may cross the car).
    StraightLine,
}

/// What the selection's costs are.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum CostModel {
    /// The route's predicted times: each leg's from its trajectory, each stance's from its scans
    /// and arm moves ([`crate::route::time_model`]). The objective is the predicted task time
    /// (less the overlap bonus).
    #[default]
    Route,
    /// The paper's constants: `stop_cost_s` per stance and `distance / walking_speed_mps` per
    /// walk.
    Constant,
}

/// How the route's legs are built ([`crate::route::geometry`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RouteSettings {
    /// Largest distance between consecutive poses of a leg, m. Default 0.05.
    pub pose_spacing_m: f64,
    /// Largest heading step between consecutive poses of a turn on the spot, rad. Default 0.05.
    pub turn_spacing_rad: f64,
    /// Longest direct shift between two stances, m. Default 1.5.
    pub direct_max_m: f64,
    /// Largest heading change of a direct shift, rad. Default 0.3.
    pub direct_max_turn_rad: f64,
    /// A direct shift may come this much closer to the car than the nearer of its two stances,
    /// m. Default 0.01.
    pub clearance_tolerance_m: f64,
    /// Walking round the car facing along the path, the turn from a stance's heading to the
    /// path's (and back to the next stance's) is spread over this much path per radian, m/rad.
    /// Default 0.5.
    pub turn_blend_m_per_rad: f64,
    /// Period of the trajectory samples the plan stores and the route follower tracks, s.
    /// Default 0.1.
    pub sample_period_s: f64,
    /// The diagonal kinds move sideways at this share of the sideways limit while the forward
    /// axis is at its limit, so the route follower keeps some sideways authority to correct the
    /// cross-track error (at both limits the base ran 0.22 m off the path). Default 0.8.
    pub diagonal_sideways_share: f64,
    /// Over the last this much of each leg, m, ...
    /// Default 0.2.
    pub arrival_distance_m: f64,
    /// ... the walk is no faster than this, m/s, so the gait, which stops a while after its
    /// command, comes to rest near the stance. Default 0.15.
    pub arrival_speed_mps: f64,
}

impl Default for RouteSettings {
    fn default() -> Self {
        Self {
            pose_spacing_m: 0.05,
            turn_spacing_rad: 0.05,
            direct_max_m: 1.5,
            direct_max_turn_rad: 0.3,
            clearance_tolerance_m: 0.01,
            turn_blend_m_per_rad: 0.5,
            sample_period_s: 0.1,
            diagonal_sideways_share: 0.8,
            arrival_distance_m: 0.2,
            arrival_speed_mps: 0.15,
        }
    }
}

impl RouteSettings {
    /// Checks every value's range.
    pub fn validate(&self) -> Vec<(&'static str, String)> {
        let mut out = Vec::new();
        for (name, v, lo, hi) in [
            ("route.pose_spacing_m", self.pose_spacing_m, 0.005, 0.5),
            ("route.turn_spacing_rad", self.turn_spacing_rad, 0.005, 0.5),
            ("route.direct_max_m", self.direct_max_m, 0.0, 5.0),
            (
                "route.direct_max_turn_rad",
                self.direct_max_turn_rad,
                0.0,
                3.2,
            ),
            (
                "route.clearance_tolerance_m",
                self.clearance_tolerance_m,
                0.0,
                0.2,
            ),
            (
                "route.turn_blend_m_per_rad",
                self.turn_blend_m_per_rad,
                0.0,
                5.0,
            ),
            ("route.sample_period_s", self.sample_period_s, 0.01, 1.0),
            (
                "route.arrival_distance_m",
                self.arrival_distance_m,
                0.0,
                2.0,
            ),
            ("route.arrival_speed_mps", self.arrival_speed_mps, 0.01, 1.0),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                out.push((name, format!("must be in [{lo}, {hi}], got {v:e}")));
            }
        }
        out
    }
}

/// Planner settings. Field docs give the unit and the default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerSettings {
    /// What the selection's costs are. Default `route` (the predicted times).
    pub cost_model: CostModel,
    /// The time model of the route's legs and stances (`[planner.time_model]`).
    pub time_model: crate::route::time_model::TimeModel,
    /// How the route's legs are built (`[planner.route]`).
    pub route: RouteSettings,
    /// Cost of one stop, `alpha` in the paper's objective, with `cost_model = "constant"`, s.
    /// Default 10.0.
    pub stop_cost_s: f64,
    /// Mean walking speed `v` that turns distance into time with `cost_model = "constant"`,
    /// m/s. Default 0.3.
    pub walking_speed_mps: f64,
    /// Smallest tolerance-circle radius kept as a candidate stance, m. Default 0.05.
    pub min_tolerance_radius_m: f64,
    /// Overlap bonus `lambda` as a fraction of the stop cost (paper: 10 % of `alpha`; with the
    /// route's costs, of the time model's `leg_overhead_s + stance_overhead_s`, the part of a
    /// stance that a stance saved saves). Default 0.1.
    pub overlap_bonus_fraction: f64,
    /// Height of the base (pelvis) frame above the ground while standing, m. Default 0.78
    /// ([`NOMINAL_BASE_HEIGHT_M`]).
    pub base_height_m: f64,
    /// Cell size of the base-position sampling grid, m. Default 0.02.
    pub grid_cell_m: f64,
    /// Clearance required between the arm/torso collision shapes and the vehicle, m. Default 0.02.
    pub collision_margin_m: f64,
    /// Clearance required between the legs (standing posture) and the vehicle, m. Default 0.08:
    /// a swinging leg's knee and shin come this much closer to the car than in the standing
    /// posture during the short steps that place the robot on its stance.
    pub leg_clearance_m: f64,
    /// Base offset a stance must tolerate, m. Default 0.015. A stance's arm angles must stay
    /// re-solvable (within the exact IK tolerance, joints within their limits) after the base
    /// moves this far along each of its horizontal axes, either way, and a
    /// target's heading is the first whose region has a cell that does. The robot lands a few
    /// millimetres from its stance and its base sways by 1-1.7 cm while it holds the scanner: a
    /// stance on the edge of the arm's reach then loses the target, or holds it with joints on
    /// their limits and millimetres off. A target no heading keeps within the margin is planned
    /// without it (`targets_without_margin` in the stats). 0 turns the offset check off.
    pub reach_margin_m: f64,
    /// Base turn about the vertical a stance must tolerate, either way, rad. Default 0.02 (the
    /// heading's sway during a hold); checked with `reach_margin_m`. 0 turns the turn check off.
    pub reach_margin_rad: f64,
    /// Half width of the walking robot for footprint inflation, m. Default 0.4: the carried
    /// scanner hand hangs 0.32 m beside the base with a 0.05 m collision radius (the arms at
    /// zero in the standing posture), the widest part of the walking robot.
    pub robot_half_width_m: f64,
    /// Extra margin added to the inflated footprint, m: the one clearance of the walk round the
    /// car, for the route follower's tracking error and the arm's sway. Default 0.2.
    pub footprint_margin_m: f64,
    /// How `d_ij` is measured. Default `around_body`.
    pub travel_distance: TravelDistance,
    /// Wall-clock limit of the MIP solve, s. Default 30.0.
    pub mip_time_limit_s: f64,
    /// Relative optimality gap at which the MIP stops. Default 0.001.
    pub mip_relative_gap: f64,
    /// Seed of every random choice in the planner. Default 0.
    pub seed: u64,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        Self {
            cost_model: CostModel::Route,
            time_model: crate::route::time_model::TimeModel::default(),
            route: RouteSettings::default(),
            stop_cost_s: 10.0,
            walking_speed_mps: 0.3,
            min_tolerance_radius_m: 0.05,
            overlap_bonus_fraction: 0.1,
            base_height_m: NOMINAL_BASE_HEIGHT_M,
            grid_cell_m: 0.02,
            collision_margin_m: 0.02,
            leg_clearance_m: 0.08,
            reach_margin_m: 0.015,
            reach_margin_rad: 0.02,
            robot_half_width_m: 0.4,
            footprint_margin_m: 0.2,
            travel_distance: TravelDistance::AroundBody,
            mip_time_limit_s: 30.0,
            mip_relative_gap: 1e-3,
            seed: 0,
        }
    }
}

/// Accepted ranges: what means something for the Kuavo 4Pro and the planner's method
/// (`scenarios/README.md` lists them).
pub mod ranges {
    use robot::number::Bounds;

    /// Stop cost alpha, s: up to ten minutes a stop.
    pub const STOP_COST_S: Bounds = Bounds::above(0.0, 600.0);
    /// Mean walking speed, m/s: up to the robot's forward walking limit (Kuavo: 0.4 m/s).
    pub const WALKING_SPEED_MPS: Bounds = Bounds::above(0.0, 0.4);
    /// Smallest tolerance radius, m: a stance's circle lies inside one arm reach.
    pub const MIN_TOLERANCE_RADIUS_M: Bounds = Bounds::above(0.0, 0.5);
    /// Overlap bonus as a fraction of alpha.
    pub const OVERLAP_BONUS_FRACTION: Bounds = Bounds::closed(0.0, 0.99);
    /// Standing base height, m: the range the Kuavo's stepping keeps its CoM in (0.66-0.86 m).
    pub const BASE_HEIGHT_M: Bounds = Bounds::closed(0.66, 0.86);
    /// Lattice cell, m: coarser than 0.2 m finds no tolerance circle; the fine end is bounded by
    /// the sampling budget (`planner::budget`), not here.
    pub const GRID_CELL_M: Bounds = Bounds::above(0.0, 0.2);
    /// Arm and torso clearance, m.
    pub const COLLISION_MARGIN_M: Bounds = Bounds::closed(0.0, 0.2);
    /// Leg clearance, m.
    pub const LEG_CLEARANCE_M: Bounds = Bounds::closed(0.0, 0.3);
    /// Reach margin offset, m: a margin of a few cells would leave most regions empty.
    pub const REACH_MARGIN_M: Bounds = Bounds::closed(0.0, 0.1);
    /// Reach margin turn, rad.
    pub const REACH_MARGIN_RAD: Bounds = Bounds::closed(0.0, 0.2);
    /// Half width of the walking robot, m: the Kuavo's shoulders are 0.29 m from its axis.
    pub const ROBOT_HALF_WIDTH_M: Bounds = Bounds::closed(0.15, 1.0);
    /// Footprint margin, m.
    pub const FOOTPRINT_MARGIN_M: Bounds = Bounds::closed(0.0, 1.0);
    /// MIP time limit, s: an hour at most.
    pub const MIP_TIME_LIMIT_S: Bounds = Bounds::above(0.0, 3600.0);
    /// MIP relative gap.
    pub const MIP_RELATIVE_GAP: Bounds = Bounds::closed(0.0, 0.99);
}

impl PlannerSettings {
    /// Checks every value against its range ([`ranges`]); returns `(field, problem)` for each one
    /// out of range, the problem naming the range (`must be in (0, 0.4] m/s, got 40`).
    pub fn validate(&self) -> Vec<(&'static str, String)> {
        use ranges::*;
        let checks = [
            ("stop_cost_s", self.stop_cost_s, STOP_COST_S, "s"),
            (
                "walking_speed_mps",
                self.walking_speed_mps,
                WALKING_SPEED_MPS,
                "m/s (the robot's walking limit)",
            ),
            (
                "min_tolerance_radius_m",
                self.min_tolerance_radius_m,
                MIN_TOLERANCE_RADIUS_M,
                "m",
            ),
            (
                "overlap_bonus_fraction",
                self.overlap_bonus_fraction,
                OVERLAP_BONUS_FRACTION,
                "",
            ),
            (
                "base_height_m",
                self.base_height_m,
                BASE_HEIGHT_M,
                "m (the robot's standing range)",
            ),
            (
                "grid_cell_m",
                self.grid_cell_m,
                GRID_CELL_M,
                "m (coarser finds no tolerance circle)",
            ),
            (
                "collision_margin_m",
                self.collision_margin_m,
                COLLISION_MARGIN_M,
                "m",
            ),
            (
                "leg_clearance_m",
                self.leg_clearance_m,
                LEG_CLEARANCE_M,
                "m",
            ),
            ("reach_margin_m", self.reach_margin_m, REACH_MARGIN_M, "m"),
            (
                "reach_margin_rad",
                self.reach_margin_rad,
                REACH_MARGIN_RAD,
                "rad",
            ),
            (
                "robot_half_width_m",
                self.robot_half_width_m,
                ROBOT_HALF_WIDTH_M,
                "m",
            ),
            (
                "footprint_margin_m",
                self.footprint_margin_m,
                FOOTPRINT_MARGIN_M,
                "m",
            ),
            (
                "mip_time_limit_s",
                self.mip_time_limit_s,
                MIP_TIME_LIMIT_S,
                "s",
            ),
            (
                "mip_relative_gap",
                self.mip_relative_gap,
                MIP_RELATIVE_GAP,
                "",
            ),
        ];
        let mut out: Vec<(&'static str, String)> = checks
            .into_iter()
            .filter_map(|(name, v, range, unit)| range.check(v, unit).map(|m| (name, m)))
            .collect();
        // A scenario file holds TOML integers, which are signed 64-bit: a larger seed could be
        // read but not written back.
        if self.seed > i64::MAX as u64 {
            out.push((
                "seed",
                format!(
                    "must be at most {} (a TOML integer), got {}",
                    i64::MAX,
                    self.seed
                ),
            ));
        }
        out.extend(self.route.validate());
        if let Err(e) = self.time_model.validate() {
            out.push(e);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_seed_beyond_toml_integers_is_refused() {
        let s = PlannerSettings {
            seed: u64::MAX,
            ..Default::default()
        };
        assert_eq!(s.validate().first().map(|p| p.0), Some("seed"));
        let s = PlannerSettings {
            seed: i64::MAX as u64,
            ..Default::default()
        };
        assert!(s.validate().is_empty());
    }

    #[test]
    fn defaults_pass_and_each_range_is_named_in_its_message() {
        assert!(PlannerSettings::default().validate().is_empty());
        let s = PlannerSettings {
            walking_speed_mps: 40.0,
            grid_cell_m: f64::NAN,
            mip_time_limit_s: 1e308,
            ..Default::default()
        };
        let problems = s.validate();
        let fields: Vec<&str> = problems.iter().map(|(f, _)| *f).collect();
        assert_eq!(
            fields,
            ["walking_speed_mps", "grid_cell_m", "mip_time_limit_s"]
        );
        assert!(problems[0].1.contains("(0, 0.4] m/s"), "{}", problems[0].1);
        assert!(problems[0].1.ends_with("got 40"), "{}", problems[0].1);
        assert!(problems[2].1.ends_with("got 1e308"), "{}", problems[2].1);
    }
}
