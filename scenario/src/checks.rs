//! The checks of single values and entries: physical ranges of the scenario's own keys (world
//! extent, sizes, standoff, dwell), start and end poses and targets against the body, and the
//! caps on what the checks and the planner will be asked to do (primitives, mesh triangles times
//! inside-the-body tests, the planner's sampling budget).

use super::geometry::{body_signed_distance, signed_distance};
use super::types::{Target, TargetKind};
use robot::PlacedShape;
use robot::na::Vector3;
use robot::number::{Bounds, compact};
use robot::planar::Pose2;

/// Allowed deviation of a unit vector's length from 1.
const UNIT_TOLERANCE: f64 = 1e-3;
/// Largest |normal . gap_direction| accepted as tangent (about 0.6 deg).
const TANGENT_TOLERANCE: f64 = 1e-2;
/// How far out along the normal the "target inside the body" test probes, m.
const SURFACE_PROBE_M: f64 = 0.01;
/// Heights at which a start or end pose is tested against the body, m.
pub(crate) const STANCE_PROBE_HEIGHTS_M: [f64; 6] = [0.05, 0.3, 0.6, 0.9, 1.2, 1.5];
/// Every position (body, targets, poses) lies within this distance of the origin in each
/// coordinate, m: an inspection cell, not a map.
pub const WORLD_EXTENT_M: f64 = 100.0;
/// Edge lengths, radii and lengths of body primitives, m (a truck is 25 m long).
pub(crate) const SIZE_M: Bounds = Bounds::above(0.0, 50.0);
/// Mesh scale, file units to metres.
pub(crate) const MESH_SCALE: Bounds = Bounds::above(0.0, 1000.0);
/// Scanner standoff, m.
pub(crate) const STANDOFF_M: Bounds = Bounds::above(0.0, 0.5);
/// Dwell (scan) time, s.
const DWELL_S: Bounds = Bounds::closed(0.0, 600.0);
/// Most body primitives.
pub const MAX_PRIMITIVES: usize = 10_000;
/// Most ray and distance tests of mesh triangles the inside-the-body checks may make: each
/// target takes four passes over the mesh and the start and end poses 24 (about 4 s at 10 ns a
/// test).
pub const MAX_MESH_TESTS: f64 = 4e8;

/// Passes over a mesh the checks make for `n_targets` targets.
pub(crate) fn mesh_passes(n_targets: usize) -> f64 {
    4.0 * n_targets as f64 + 4.0 * STANCE_PROBE_HEIGHTS_M.len() as f64
}

/// `None` for a finite point within [`WORLD_EXTENT_M`] of the origin in each coordinate, else
/// what is wrong.
pub(crate) fn position_problem(p: &[f64; 3]) -> Option<String> {
    if !p.iter().all(|c| c.is_finite()) {
        return Some("must be finite".to_string());
    }
    p.iter().any(|c| c.abs() > WORLD_EXTENT_M).then(|| {
        format!(
            "must lie within {WORLD_EXTENT_M} m of the origin in each coordinate, got ({}, {}, {})",
            compact(p[0]),
            compact(p[1]),
            compact(p[2])
        )
    })
}

/// A length for messages: millimetre precision when it is ordinary, compact when it is not.
pub(crate) fn compact_mm(x: f64) -> String {
    if x.is_finite() && x.abs() < 1e4 {
        format!("{x:.3}")
    } else {
        compact(x)
    }
}

/// Why a start or end pose is not acceptable, if it is not.
pub(crate) fn stance_problem(pose: &Pose2, body: Option<&[PlacedShape]>) -> Option<String> {
    if !(pose.x_m.is_finite() && pose.y_m.is_finite() && pose.yaw_rad.is_finite()) {
        return Some("must be finite".to_string());
    }
    if let Some(problem) = position_problem(&[pose.x_m, pose.y_m, 0.0]) {
        return Some(problem);
    }
    let body = body?;
    STANCE_PROBE_HEIGHTS_M.iter().find_map(|&z| {
        let p = Vector3::new(pose.x_m, pose.y_m, z);
        (body_signed_distance(body, &p) < 0.0).then(|| {
            format!(
                "({:.2}, {:.2}) is inside the vehicle body (at height {z} m)",
                pose.x_m, pose.y_m
            )
        })
    })
}

/// Range and geometry problems of one target: `(key, message)`, key `None` for the whole entry.
/// `body` (when known) is used for the inside-the-body tests.
pub(crate) fn target_problems(
    t: &Target,
    body: Option<&[PlacedShape]>,
) -> Vec<(Option<&'static str>, String)> {
    let mut out = Vec::new();
    let finite = |v: &Vector3<f64>| v.iter().all(|c| c.is_finite());
    if let Some(problem) = position_problem(&t.position.into()) {
        out.push((Some("position"), format!("position {problem}")));
        return out;
    }
    if !finite(&t.normal) || (t.normal.norm() - 1.0).abs() > UNIT_TOLERANCE {
        out.push((
            Some("normal"),
            format!(
                "normal is not a unit vector (length {})",
                compact(t.normal.norm())
            ),
        ));
        return out;
    }
    match (&t.gap_direction, t.kind) {
        (None, TargetKind::Gap) if t.pose.is_none() => {
            out.push((
                None,
                "a gap target needs `gap_direction` (unit tangent along the seam)".to_string(),
            ));
        }
        (Some(g), _) => {
            if !finite(g) || (g.norm() - 1.0).abs() > UNIT_TOLERANCE {
                out.push((
                    Some("gap_direction"),
                    format!(
                        "gap_direction is not a unit vector (length {})",
                        compact(g.norm())
                    ),
                ));
            } else if t.normal.dot(g).abs() > TANGENT_TOLERANCE {
                out.push((
                    Some("gap_direction"),
                    format!(
                        "gap_direction is not tangent to the surface (normal . gap_direction = {:.3})",
                        t.normal.dot(g)
                    ),
                ));
            }
        }
        _ => {}
    }
    if let Some(problem) = STANDOFF_M.check(t.standoff_m, "m") {
        out.push((Some("standoff_m"), format!("standoff_m {problem}")));
    }
    if let Some(problem) = DWELL_S.check(t.dwell_s, "s") {
        out.push((Some("dwell_s"), format!("dwell_s {problem}")));
    }
    if !out.is_empty() {
        return out;
    }
    let scanner = t.position + t.standoff_m * t.normal;
    if t.position.z < 0.0 {
        out.push((
            Some("position"),
            format!(
                "target is below the ground (z = {} m)",
                compact_mm(t.position.z)
            ),
        ));
    } else if scanner.z < 0.0 {
        out.push((
            Some("normal"),
            format!(
                "the scanner would be below the ground (z = {} m)",
                compact_mm(scanner.z)
            ),
        ));
    }
    if let Some(body) = body {
        let probe = t.position + SURFACE_PROBE_M * t.normal;
        let deepest = body
            .iter()
            .map(|s| signed_distance(s, &probe))
            .fold(f64::INFINITY, f64::min);
        if deepest < 0.0 {
            out.push((
                Some("position"),
                format!(
                    "target is inside the vehicle body ({:.3} m deep {SURFACE_PROBE_M} m out along the normal; is the normal outward?)",
                    -deepest
                ),
            ));
        } else if body_signed_distance(body, &scanner) < 0.0 {
            out.push((
                Some("standoff_m"),
                "the scanner at standoff_m along the normal is inside the vehicle body".to_string(),
            ));
        }
    }
    out
}
