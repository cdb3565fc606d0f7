//! A synthetic planning instance for tests and benches: a box-shaped car (body plus cabin) with
//! seeded random targets on its side, front and rear panels, scanner poses following the
//! scenario convention (tool +z into the surface, tool 0.05 m beyond the palm).

use crate::settings::PlannerSettings;
use crate::target::{PlanTarget, PlanningProblem};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robot::math::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use robot::planar::Pose2;
use robot::{Geometry, PlacedShape};

/// Half length, half width of the lower body, m.
pub const BODY_HALF_EXTENTS_M: [f64; 3] = [2.3, 0.95, 0.45];
/// Centre height of the lower body, m.
pub const BODY_CENTRE_Z_M: f64 = 0.85;

/// The box car: lower body and cabin.
pub fn box_car() -> Vec<PlacedShape> {
    let [hx, hy, hz] = BODY_HALF_EXTENTS_M;
    vec![
        PlacedShape {
            pose: Isometry3::translation(0.0, 0.0, BODY_CENTRE_Z_M),
            geometry: Geometry::Box {
                half_extents: Vector3::new(hx, hy, hz),
            },
        },
        PlacedShape {
            pose: Isometry3::translation(-0.2, 0.0, BODY_CENTRE_Z_M + hz + 0.25),
            geometry: Geometry::Box {
                half_extents: Vector3::new(1.2, 0.8, 0.25),
            },
        },
    ]
}

/// Scanner pose for a surface point and outward normal (tool z into the surface, tool x
/// horizontal), at `standoff_m` from the surface.
pub fn scanner_pose(point: Vector3<f64>, normal: Vector3<f64>, standoff_m: f64) -> Isometry3<f64> {
    let n = normal.normalize();
    let x = n.cross(&Vector3::z()).normalize();
    let z = -n;
    let y = z.cross(&x);
    let rot = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    Isometry3::from_parts(
        Translation3::from(point + standoff_m * n),
        UnitQuaternion::from_rotation_matrix(&rot),
    )
}

/// The default tool offset: 0.05 m beyond the hand along its -z, turned by pi about x.
pub fn flange_from_scanner() -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(0.0, 0.0, -0.05),
        UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0),
    )
}

/// `n_targets` random targets on the box car's panels (seeded), start and end beside the rear.
pub fn box_car_problem(n_targets: usize, seed: u64, settings: PlannerSettings) -> PlanningProblem {
    let [hx, hy, _] = BODY_HALF_EXTENTS_M;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut targets = Vec::with_capacity(n_targets);
    let sides = 2.0 * (2.0 * hx - 0.6) + 2.0 * (2.0 * hy - 0.6);
    for k in 0..n_targets {
        let z = rng.gen_range(0.75..1.15);
        let u = rng.gen_range(0.0..sides);
        let long = 2.0 * hx - 0.6;
        let short = 2.0 * hy - 0.6;
        let (p, n) = if u < long {
            (Vector3::new(-hx + 0.3 + u, -hy, z), -Vector3::y())
        } else if u < 2.0 * long {
            (Vector3::new(-hx + 0.3 + (u - long), hy, z), Vector3::y())
        } else if u < 2.0 * long + short {
            (
                Vector3::new(hx, -hy + 0.3 + (u - 2.0 * long), z),
                Vector3::x(),
            )
        } else {
            (
                Vector3::new(-hx, -hy + 0.3 + (u - 2.0 * long - short), z),
                -Vector3::x(),
            )
        };
        targets.push(PlanTarget {
            id: format!("T{:02}", k + 1),
            scanner_pose_in_world: scanner_pose(p, n, 0.1),
            roll_free: true,
            dwell_s: 2.0,
        });
    }
    let mut p = PlanningProblem::new(
        targets,
        box_car(),
        Pose2::new(-3.6, -1.8, 0.0),
        Pose2::new(-3.6, 1.8, std::f64::consts::PI),
        settings,
    );
    p.flange_from_scanner = flange_from_scanner();
    p
}
