//! Collision avoidance for eq. (ik): distance queries between the robot's arm and torso shapes and
//! the vehicle body ([`CollisionCheck`], implemented with parry3d-f64 by [`ParryVehicle`]).

use crate::error::Error;
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::math::{Pose, Rot3, Vec3};
use parry3d_f64::query;
use parry3d_f64::shape::SharedShape;
use robot::math::{Isometry3, UnitQuaternion, Vector3};
use robot::{Geometry, PlacedShape};

/// A collision primitive ready for parry queries, posed in some frame.
#[derive(Clone)]
pub struct ParryShape {
    /// Pose of the parry shape in the containing frame (includes the z-to-y turn of cylinders).
    pub pose: Isometry3<f64>,
    /// The parry shape.
    pub shape: SharedShape,
    /// Radius of a sphere about the pose origin that contains the shape, m.
    pub bounding_radius_m: f64,
}

impl std::fmt::Debug for ParryShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParryShape")
            .field("pose", &self.pose)
            .field("bounding_radius_m", &self.bounding_radius_m)
            .finish()
    }
}

/// Converts a nalgebra isometry to a parry pose.
pub fn to_pose(iso: &Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation.quaternion();
    Pose::from_parts(
        Vec3::new(t.x, t.y, t.z),
        Rot3::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

/// Builds the parry shape of a robot or vehicle primitive placed at `pose`.
pub fn parry_shape(pose: &Isometry3<f64>, g: &Geometry) -> Result<ParryShape, String> {
    let finite = |v: f64| v.is_finite() && v > 0.0;
    Ok(match g {
        Geometry::Box { half_extents: h } => {
            if !(finite(h.x) && finite(h.y) && finite(h.z)) {
                return Err(format!("box half extents must be positive, got {h:?}"));
            }
            ParryShape {
                pose: *pose,
                shape: SharedShape::cuboid(h.x, h.y, h.z),
                bounding_radius_m: h.norm(),
            }
        }
        Geometry::Sphere { radius } => {
            if !finite(*radius) {
                return Err(format!("sphere radius must be positive, got {radius}"));
            }
            ParryShape {
                pose: *pose,
                shape: SharedShape::ball(*radius),
                bounding_radius_m: *radius,
            }
        }
        Geometry::Cylinder {
            radius,
            half_length,
        } => {
            if !(finite(*radius) && finite(*half_length)) {
                return Err("cylinder radius and half length must be positive".into());
            }
            // parry's cylinder runs along y: turn y onto z.
            let turn =
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
            ParryShape {
                pose: pose * Isometry3::from_parts(Vector3::zeros().into(), turn),
                shape: SharedShape::cylinder(*half_length, *radius),
                bounding_radius_m: radius.hypot(*half_length),
            }
        }
        Geometry::Capsule {
            radius,
            half_length,
        } => {
            if !(finite(*radius) && *half_length >= 0.0) {
                return Err("capsule radius must be positive and half length >= 0".into());
            }
            ParryShape {
                pose: *pose,
                shape: SharedShape::capsule_z(*half_length, *radius),
                bounding_radius_m: radius + half_length,
            }
        }
        Geometry::TriMesh {
            vertices,
            triangles,
        } => {
            if vertices.is_empty() || triangles.is_empty() {
                return Err("empty triangle mesh".into());
            }
            let n = vertices.len() as u32;
            if triangles.iter().flatten().any(|&i| i >= n) {
                return Err("triangle index out of range".into());
            }
            let v: Vec<Vec3> = vertices
                .iter()
                .map(|p| Vec3::new(p[0], p[1], p[2]))
                .collect();
            let r = vertices
                .iter()
                .map(|p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt())
                .fold(0.0, f64::max);
            let shape = SharedShape::trimesh(v, triangles.clone()).map_err(|e| format!("{e:?}"))?;
            ParryShape {
                pose: *pose,
                shape,
                bounding_radius_m: r,
            }
        }
    })
}

/// Decides whether a set of posed robot shapes keeps a clearance from the environment.
pub trait CollisionCheck: Sync {
    /// True when every shape (posed in the world) is at least `margin_m` from the environment.
    fn is_clear(&self, shapes_in_world: &[(Isometry3<f64>, &ParryShape)], margin_m: f64) -> bool;
}

/// The vehicle body as parry shapes with world bounding boxes.
#[derive(Clone, Debug)]
pub struct ParryVehicle {
    shapes: Vec<(ParryShape, Aabb)>,
    /// The union of the shapes' boxes: a robot shape this far from it is far from each.
    bounds: Option<Aabb>,
}

impl ParryVehicle {
    /// Builds the vehicle from placed primitives.
    pub fn new(vehicle: &[PlacedShape]) -> Result<Self, Error> {
        let mut shapes = Vec::with_capacity(vehicle.len());
        for (index, s) in vehicle.iter().enumerate() {
            let ps = parry_shape(&s.pose, &s.geometry)
                .map_err(|problem| Error::BadVehicleShape { index, problem })?;
            let aabb = ps.shape.compute_aabb(&to_pose(&ps.pose));
            shapes.push((ps, aabb));
        }
        let bounds = shapes.iter().map(|(_, b)| *b).reduce(|a, b| a.merged(&b));
        Ok(Self { shapes, bounds })
    }

    /// Number of vehicle primitives.
    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    /// Whether the vehicle has no primitive.
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }
}

fn point_aabb_distance(p: &Vector3<f64>, b: &Aabb) -> f64 {
    let dx = (b.mins.x - p.x).max(0.0).max(p.x - b.maxs.x);
    let dy = (b.mins.y - p.y).max(0.0).max(p.y - b.maxs.y);
    let dz = (b.mins.z - p.z).max(0.0).max(p.z - b.maxs.z);
    (dx * dx + dy * dy + dz * dz).sqrt()
}

impl CollisionCheck for ParryVehicle {
    fn is_clear(&self, shapes_in_world: &[(Isometry3<f64>, &ParryShape)], margin_m: f64) -> bool {
        let Some(bounds) = &self.bounds else {
            return true;
        };
        for (world_from_shape, s) in shapes_in_world {
            let centre = world_from_shape.translation.vector;
            if point_aabb_distance(&centre, bounds) > s.bounding_radius_m + margin_m {
                continue;
            }
            let mut pose = None;
            for (v, aabb) in &self.shapes {
                if point_aabb_distance(&centre, aabb) > s.bounding_radius_m + margin_m {
                    continue;
                }
                let p1 = *pose.get_or_insert_with(|| to_pose(world_from_shape));
                let p2 = to_pose(&v.pose);
                match query::distance(&p1, s.shape.as_ref(), &p2, v.shape.as_ref()) {
                    Ok(d) if d.distance > 0.0 && d.distance >= margin_m => {}
                    // Touching, penetrating, or an unsupported pair: not clear.
                    _ => return false,
                }
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn boxed(x: f64, hx: f64) -> PlacedShape {
        PlacedShape {
            pose: Isometry3::translation(x, 0.0, 0.0),
            geometry: Geometry::Box {
                half_extents: Vector3::new(hx, 0.5, 0.5),
            },
        }
    }

    #[test]
    fn clearance_follows_distance() {
        let car = ParryVehicle::new(&[boxed(0.0, 0.5)]).unwrap();
        let ball = parry_shape(&Isometry3::identity(), &Geometry::Sphere { radius: 0.1 }).unwrap();
        // Ball centre at x = 0.65: gap 0.05 m.
        let at = Isometry3::translation(0.65, 0.0, 0.0);
        assert!(car.is_clear(&[(at, &ball)], 0.04));
        assert!(!car.is_clear(&[(at, &ball)], 0.06));
        let inside = Isometry3::translation(0.2, 0.0, 0.0);
        assert!(!car.is_clear(&[(inside, &ball)], 0.0));
    }

    #[test]
    fn cylinder_is_turned_onto_z() {
        let car = ParryVehicle::new(&[boxed(0.0, 0.5)]).unwrap();
        let cyl = parry_shape(
            &Isometry3::identity(),
            &Geometry::Cylinder {
                radius: 0.05,
                half_length: 1.0,
            },
        )
        .unwrap();
        // Standing upright at x = 0.6 (gap 0.05 m): clear; lying along x it would hit.
        assert!(car.is_clear(&[(Isometry3::translation(0.6, 0.0, 0.0), &cyl)], 0.01));
    }

    #[test]
    fn bad_shapes_are_rejected() {
        let bad = PlacedShape {
            pose: Isometry3::identity(),
            geometry: Geometry::Sphere { radius: -1.0 },
        };
        assert!(matches!(
            ParryVehicle::new(&[bad]),
            Err(Error::BadVehicleShape { index: 0, .. })
        ));
    }
}
