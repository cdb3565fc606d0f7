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
    /// Objective: the stops' costs plus the walks' times, s (no overlap bonus: each stop serves
    /// one target). With the paper's constants, `alpha * stops + distance / v`.
    pub objective: f64,
}

/// Cost of visiting `nodes` in order (the start first, the end last, a stop at each one in
/// between, whose costs are `stop_s`), where `leg(a, b)` gives a walk's distance (m) and time (s).
pub fn naive_cost<P>(nodes: &[P], stop_s: &[f64], leg: impl Fn(&P, &P) -> (f64, f64)) -> NaiveCost {
    let (mut d, mut t) = (0.0, 0.0);
    for w in nodes.windows(2) {
        let (dm, ts) = leg(&w[0], &w[1]);
        d += dm;
        t += ts;
    }
    NaiveCost {
        stops: stop_s.len(),
        distance_m: d,
        objective: stop_s.iter().sum::<f64>() + t,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cost_adds_stops_and_walk_time() {
        let nodes = [[0.0, 0.0], [3.0, 0.0], [3.0, 4.0], [0.0, 4.0]];
        let c = naive_cost(&nodes, &[10.0, 10.0], |a: &[f64; 2], b: &[f64; 2]| {
            let d = (a[0] - b[0]).hypot(a[1] - b[1]);
            (d, d / 0.5)
        });
        assert_eq!(c.stops, 2);
        assert!((c.distance_m - 10.0).abs() < 1e-12);
        assert!((c.objective - 40.0).abs() < 1e-12);
    }
}
