//! The static part of a recording: the vehicle, the targets, the plan and the robot's collision
//! shapes.

use super::{path_part, rerun};
use crate::observer::{Scene, SceneStance};
use rerun::{RecordingStream, RecordingStreamResult, Rgba32};
use robot::Geometry;
use robot::math::{Isometry3, Vector3};

const VEHICLE_COLOUR: Rgba32 = Rgba32::from_rgb(170, 175, 185);
const ROBOT_COLOUR: Rgba32 = Rgba32::from_rgb(120, 170, 230);
const PLAN_COLOUR: Rgba32 = Rgba32::from_rgb(150, 90, 200);
const TARGET_COLOUR: Rgba32 = Rgba32::from_rgb(240, 200, 0);
/// Segments of a drawn tolerance circle.
const CIRCLE_SEGMENTS: usize = 48;
/// Height of the plan's lines above the ground, m (so they are not hidden by it).
const PLAN_Z_M: f32 = 0.005;

pub(super) fn f32x3(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// A pose as a Rerun transform (to the parent entity's frame).
pub(super) fn transform(pose: &Isometry3<f64>) -> rerun::Transform3D {
    let q = pose.rotation.quaternion();
    rerun::Transform3D::from_translation_rotation(
        f32x3(&pose.translation.vector),
        rerun::Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32]),
    )
}

/// Logs `geometry` (centred on its own frame) at `path`, whose transform places that frame.
fn log_geometry(
    rec: &RecordingStream,
    path: &str,
    geometry: &Geometry,
    colour: Rgba32,
) -> RecordingStreamResult<()> {
    let solid = rerun::FillMode::Solid;
    match geometry {
        Geometry::Box { half_extents } => rec.log_static(
            path,
            &rerun::Boxes3D::from_half_sizes([f32x3(half_extents)])
                .with_colors([colour])
                .with_fill_mode(solid),
        ),
        Geometry::Sphere { radius } => rec.log_static(
            path,
            &rerun::Ellipsoids3D::from_radii([*radius as f32])
                .with_colors([colour])
                .with_fill_mode(solid),
        ),
        Geometry::Cylinder {
            radius,
            half_length,
        } => rec.log_static(
            path,
            &rerun::Cylinders3D::from_lengths_and_radii(
                [2.0 * *half_length as f32],
                [*radius as f32],
            )
            .with_colors([colour])
            .with_fill_mode(solid),
        ),
        // Rerun's capsule starts at its origin and runs along +z; ours is centred.
        Geometry::Capsule {
            radius,
            half_length,
        } => rec.log_static(
            path,
            &rerun::Capsules3D::from_lengths_and_radii(
                [2.0 * *half_length as f32],
                [*radius as f32],
            )
            .with_translations([[0.0, 0.0, -*half_length as f32]])
            .with_colors([colour])
            .with_fill_mode(solid),
        ),
        Geometry::TriMesh {
            vertices,
            triangles,
        } => rec.log_static(
            path,
            &rerun::Mesh3D::new(
                vertices
                    .iter()
                    .map(|v| [v[0] as f32, v[1] as f32, v[2] as f32]),
            )
            .with_triangle_indices(triangles.iter().copied())
            .with_albedo_factor(colour),
        ),
    }
}

/// A shape in its own child entity: a static transform, then the geometry.
fn log_placed(
    rec: &RecordingStream,
    path: &str,
    pose: &Isometry3<f64>,
    geometry: &Geometry,
    colour: Rgba32,
) -> RecordingStreamResult<()> {
    rec.log_static(path, &transform(pose))?;
    log_geometry(rec, path, geometry, colour)
}

fn log_targets(rec: &RecordingStream, scene: &Scene<'_>) -> RecordingStreamResult<()> {
    let t = &scene.targets;
    if t.is_empty() {
        return Ok(());
    }
    rec.log_static(
        "world/targets/normals",
        &rerun::Arrows3D::from_vectors(t.iter().map(|t| f32x3(&(t.normal * 0.15))))
            .with_origins(t.iter().map(|t| f32x3(&t.position_m)))
            .with_colors([TARGET_COLOUR])
            .with_labels(t.iter().map(|t| t.id.clone())),
    )?;
    for target in t {
        let path = format!("world/targets/{}", path_part(&target.id));
        rec.log_static(path.as_str(), &transform(&target.world_from_scanner))?;
        rec.log_static(path.as_str(), &rerun::TransformAxes3D::new(0.06))?;
    }
    Ok(())
}

/// The tolerance circle of a stance as a closed polyline.
fn circle(s: &SceneStance) -> Vec<[f32; 3]> {
    (0..=CIRCLE_SEGMENTS)
        .map(|k| {
            let a = k as f64 / CIRCLE_SEGMENTS as f64 * std::f64::consts::TAU;
            [
                (s.centre_m[0] + s.tolerance_radius_m * a.cos()) as f32,
                (s.centre_m[1] + s.tolerance_radius_m * a.sin()) as f32,
                PLAN_Z_M,
            ]
        })
        .collect()
}

fn log_plan(rec: &RecordingStream, scene: &Scene<'_>) -> RecordingStreamResult<()> {
    let on_ground = |p: &[f64; 2]| [p[0] as f32, p[1] as f32, PLAN_Z_M];
    if scene.route_m.len() >= 2 {
        rec.log_static(
            "world/plan/route",
            &rerun::LineStrips3D::new([scene.route_m.iter().map(on_ground).collect::<Vec<_>>()])
                .with_radii([0.008_f32])
                .with_colors([PLAN_COLOUR]),
        )?;
    }
    let st = &scene.stances;
    if !st.is_empty() {
        let heading = |s: &SceneStance| {
            let (y, x) = s.yaw_rad.sin_cos();
            [0.25 * x as f32, 0.25 * y as f32, 0.0]
        };
        rec.log_static(
            "world/plan/stances",
            &rerun::Arrows3D::from_vectors(st.iter().map(heading))
                .with_origins(st.iter().map(|s| on_ground(&s.centre_m)))
                .with_colors([PLAN_COLOUR])
                .with_labels(
                    st.iter()
                        .enumerate()
                        .map(|(k, s)| format!("{}: {}", k + 1, s.target_ids.join(", "))),
                ),
        )?;
        rec.log_static(
            "world/plan/tolerance_circles",
            &rerun::LineStrips3D::new(st.iter().map(circle))
                .with_radii([0.004_f32])
                .with_colors([PLAN_COLOUR]),
        )?;
    }
    if let Some(g) = scene.goal {
        let (y, x) = g.yaw_rad.sin_cos();
        rec.log_static(
            "world/plan/goal",
            &rerun::Arrows3D::from_vectors([[0.3 * x as f32, 0.3 * y as f32, 0.0]])
                .with_origins([[g.x_m as f32, g.y_m as f32, PLAN_Z_M]])
                .with_colors([Rgba32::from_rgb(20, 160, 60)])
                .with_labels(["goal"]),
        )?;
    }
    Ok(())
}

/// Logs everything static of `scene`.
pub(super) fn log_scene(rec: &RecordingStream, scene: &Scene<'_>) -> RecordingStreamResult<()> {
    rec.log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
    for (k, shape) in scene.vehicle.iter().enumerate() {
        let path = format!("world/vehicle/{k}");
        log_placed(rec, &path, &shape.pose, &shape.geometry, VEHICLE_COLOUR)?;
    }
    log_targets(rec, scene)?;
    log_plan(rec, scene)?;
    for body in &scene.model.bodies {
        let body_path = format!("world/robot/{}", path_part(&body.name));
        for (k, c) in body.collisions.iter().enumerate() {
            let path = format!("{body_path}/{k}");
            log_placed(rec, &path, &c.body_from_shape, &c.geometry, ROBOT_COLOUR)?;
        }
    }
    rec.log_static("world/robot/scanner", &rerun::TransformAxes3D::new(0.08))
}
