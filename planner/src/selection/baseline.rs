//! The naive baseline (paper section V.C.1): one stance per target, at the centre of that
//! target's own region's tolerance circle, visited in target order.

use serde::Serialize;

/// The naive plan's cost terms.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NaiveCost {
    /// Stops made.
    pub stops: usize,
    /// Walked distance, m.
    pub distance_m: f64,
    /// Objective `alpha * stops + distance / v`, s (no overlap bonus: each stop serves one target).
    pub objective: f64,
}

/// Cost of visiting `points` in order from `start` to `end` with `dist` as the walk length.
pub fn naive_cost(
    start: [f64; 2],
    points: &[[f64; 2]],
    end: [f64; 2],
    stop_cost_s: f64,
    walking_speed_mps: f64,
    dist: impl Fn([f64; 2], [f64; 2]) -> f64,
) -> NaiveCost {
    let mut prev = start;
    let mut d = 0.0;
    for &p in points {
        d += dist(prev, p);
        prev = p;
    }
    d += dist(prev, end);
    NaiveCost {
        stops: points.len(),
        distance_m: d,
        objective: stop_cost_s * points.len() as f64 + d / walking_speed_mps,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cost_adds_stops_and_walk_time() {
        let c = naive_cost(
            [0.0, 0.0],
            &[[3.0, 0.0], [3.0, 4.0]],
            [0.0, 4.0],
            10.0,
            0.5,
            |a, b| (a[0] - b[0]).hypot(a[1] - b[1]),
        );
        assert_eq!(c.stops, 2);
        assert!((c.distance_m - 10.0).abs() < 1e-12);
        assert!((c.objective - 40.0).abs() < 1e-12);
    }
}
