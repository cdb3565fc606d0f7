//! Point queries against a vehicle body: signed distance to boxes, spheres, cylinders, capsules
//! (exact) and closed triangle meshes (ray parity for the sign, closest triangle for the size),
//! and axis-aligned bounds.

use robot::na::{Point3, Vector3};
use robot::{Geometry, PlacedShape};

/// Signed distance from `p_in_world` to `shape`, m: negative inside, positive outside.
pub fn signed_distance(shape: &PlacedShape, p_in_world: &Vector3<f64>) -> f64 {
    let p = shape
        .pose
        .inverse_transform_point(&Point3::from(*p_in_world))
        .coords;
    match &shape.geometry {
        Geometry::Box { half_extents } => {
            let q = p.abs() - half_extents;
            let outside = q.map(|c| c.max(0.0)).norm();
            outside + q.max().min(0.0)
        }
        Geometry::Sphere { radius } => p.norm() - radius,
        Geometry::Cylinder {
            radius,
            half_length,
        } => {
            let dr = p.xy().norm() - radius;
            let dz = p.z.abs() - half_length;
            dr.max(dz).min(0.0) + (dr.max(0.0).powi(2) + dz.max(0.0).powi(2)).sqrt()
        }
        Geometry::Capsule {
            radius,
            half_length,
        } => {
            let z = p.z.clamp(-half_length, *half_length);
            (p - Vector3::new(0.0, 0.0, z)).norm() - radius
        }
        Geometry::TriMesh {
            vertices,
            triangles,
        } => {
            let d = mesh_distance(vertices, triangles, &p);
            if point_in_mesh(vertices, triangles, &p) {
                -d
            } else {
                d
            }
        }
    }
}

/// Smallest signed distance from `p_in_world` to any of `shapes`, m (`+inf` for no shapes).
pub fn body_signed_distance(shapes: &[PlacedShape], p_in_world: &Vector3<f64>) -> f64 {
    shapes
        .iter()
        .map(|s| signed_distance(s, p_in_world))
        .fold(f64::INFINITY, f64::min)
}

fn vertex(v: &[[f64; 3]], i: u32) -> Vector3<f64> {
    let a = v[i as usize];
    Vector3::new(a[0], a[1], a[2])
}

/// Whether `p` lies inside the closed mesh: parity of crossings along a fixed skew ray.
fn point_in_mesh(vertices: &[[f64; 3]], triangles: &[[u32; 3]], p: &Vector3<f64>) -> bool {
    let dir = Vector3::new(0.577_215_66, 0.618_033_99, 0.531_147_2).normalize();
    let mut crossings = 0usize;
    for t in triangles {
        let (a, b, c) = (
            vertex(vertices, t[0]),
            vertex(vertices, t[1]),
            vertex(vertices, t[2]),
        );
        // Moller-Trumbore.
        let e1 = b - a;
        let e2 = c - a;
        let h = dir.cross(&e2);
        let det = e1.dot(&h);
        if det.abs() < 1e-14 {
            continue;
        }
        let s = p - a;
        let u = s.dot(&h) / det;
        if !(0.0..=1.0).contains(&u) {
            continue;
        }
        let q = s.cross(&e1);
        let v = dir.dot(&q) / det;
        if v < 0.0 || u + v > 1.0 {
            continue;
        }
        if e2.dot(&q) / det > 0.0 {
            crossings += 1;
        }
    }
    crossings % 2 == 1
}

/// Unsigned distance from `p` to the nearest triangle.
fn mesh_distance(vertices: &[[f64; 3]], triangles: &[[u32; 3]], p: &Vector3<f64>) -> f64 {
    triangles
        .iter()
        .map(|t| {
            let c = closest_on_triangle(
                p,
                &vertex(vertices, t[0]),
                &vertex(vertices, t[1]),
                &vertex(vertices, t[2]),
            );
            (p - c).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Closest point to `p` on triangle `abc` (Ericson, Real-Time Collision Detection, 5.1.5).
fn closest_on_triangle(
    p: &Vector3<f64>,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    c: &Vector3<f64>,
) -> Vector3<f64> {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(&ap);
    let d2 = ac.dot(&ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bp = p - b;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// Half extents of a primitive's bounding box in its own frame, m; `None` for a triangle mesh.
pub fn primitive_half_extents(geometry: &Geometry) -> Option<Vector3<f64>> {
    match geometry {
        Geometry::Box { half_extents } => Some(*half_extents),
        Geometry::Sphere { radius } => Some(Vector3::repeat(*radius)),
        Geometry::Cylinder {
            radius,
            half_length,
        } => Some(Vector3::new(*radius, *radius, *half_length)),
        Geometry::Capsule {
            radius,
            half_length,
        } => Some(Vector3::new(*radius, *radius, half_length + radius)),
        Geometry::TriMesh { .. } => None,
    }
}

/// Axis-aligned bounds `(min, max)` of one shape in the world, m (conservative for rotated
/// cylinders and capsules: the bounds of their rotated bounding box).
pub fn shape_bounds(shape: &PlacedShape) -> (Vector3<f64>, Vector3<f64>) {
    let local_half = match primitive_half_extents(&shape.geometry) {
        Some(half) => half,
        None => {
            let Geometry::TriMesh { vertices, .. } = &shape.geometry else {
                unreachable!("only meshes have no primitive half extents")
            };
            let mut lo = Vector3::repeat(f64::INFINITY);
            let mut hi = Vector3::repeat(f64::NEG_INFINITY);
            for v in vertices {
                let w = shape.pose * Point3::new(v[0], v[1], v[2]);
                lo = lo.inf(&w.coords);
                hi = hi.sup(&w.coords);
            }
            return (lo, hi);
        }
    };
    let r = shape.pose.rotation.to_rotation_matrix();
    let half = r.matrix().abs() * local_half;
    let c = shape.pose.translation.vector;
    (c - half, c + half)
}

/// Axis-aligned bounds of all `shapes`, or `None` when there are none.
pub fn body_bounds(shapes: &[PlacedShape]) -> Option<(Vector3<f64>, Vector3<f64>)> {
    shapes
        .iter()
        .map(shape_bounds)
        .reduce(|(lo, hi), (l, h)| (lo.inf(&l), hi.sup(&h)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use robot::na::{Isometry3, Translation3, UnitQuaternion};

    fn placed(geometry: Geometry, x: f64) -> PlacedShape {
        PlacedShape {
            pose: Isometry3::from_parts(
                Translation3::new(x, 0.0, 0.0),
                UnitQuaternion::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0),
            ),
            geometry,
        }
    }

    #[test]
    fn primitive_distances_match_hand_values() {
        let b = placed(
            Geometry::Box {
                half_extents: Vector3::new(1.0, 2.0, 3.0),
            },
            0.0,
        );
        // Rotated by 90 deg about x: local z (3.0) is along world -y, local y (2.0) along world z.
        assert!((signed_distance(&b, &Vector3::new(0.0, 0.0, 0.0)) + 1.0).abs() < 1e-12);
        assert!((signed_distance(&b, &Vector3::new(0.0, 4.0, 0.0)) - 1.0).abs() < 1e-12);
        assert!((signed_distance(&b, &Vector3::new(0.0, 0.0, 2.5)) - 0.5).abs() < 1e-12);
        let c = placed(
            Geometry::Cylinder {
                radius: 0.5,
                half_length: 1.0,
            },
            2.0,
        );
        assert!((signed_distance(&c, &Vector3::new(2.0, 0.0, 0.8)) - 0.3).abs() < 1e-12);
        assert!((signed_distance(&c, &Vector3::new(2.0, 1.5, 0.0)) - 0.5).abs() < 1e-12);
        assert!((signed_distance(&c, &Vector3::new(2.0, 0.9, 0.0)) + 0.1).abs() < 1e-12);
        let k = placed(
            Geometry::Capsule {
                radius: 0.5,
                half_length: 1.0,
            },
            0.0,
        );
        assert!((signed_distance(&k, &Vector3::new(0.0, -2.0, 0.0)) - 0.5).abs() < 1e-12);
        assert!((signed_distance(&k, &Vector3::new(0.0, 0.0, 0.25)) + 0.25).abs() < 1e-12);
    }

    #[test]
    fn mesh_cube_agrees_with_box() {
        let v: Vec<[f64; 3]> = (0..8)
            .map(|i| {
                [
                    if i & 1 == 0 { -1.0 } else { 1.0 },
                    if i & 2 == 0 { -1.0 } else { 1.0 },
                    if i & 4 == 0 { -1.0 } else { 1.0 },
                ]
            })
            .collect();
        let t = vec![
            [0, 2, 1],
            [1, 2, 3],
            [4, 5, 6],
            [5, 7, 6],
            [0, 1, 4],
            [1, 5, 4],
            [2, 6, 3],
            [3, 6, 7],
            [0, 4, 2],
            [2, 4, 6],
            [1, 3, 5],
            [3, 7, 5],
        ];
        let mesh = PlacedShape {
            pose: Isometry3::identity(),
            geometry: Geometry::TriMesh {
                vertices: v,
                triangles: t,
            },
        };
        let cube = PlacedShape {
            pose: Isometry3::identity(),
            geometry: Geometry::Box {
                half_extents: Vector3::repeat(1.0),
            },
        };
        for p in [
            Vector3::new(0.1, 0.2, 0.3),
            Vector3::new(0.9, -0.5, 0.0),
            Vector3::new(1.5, 0.0, 0.0),
            Vector3::new(2.0, 2.0, 2.0),
            Vector3::new(0.0, 0.0, -1.2),
        ] {
            let a = signed_distance(&mesh, &p);
            let b = signed_distance(&cube, &p);
            assert!((a - b).abs() < 1e-9, "{p:?}: mesh {a} box {b}");
        }
        let (lo, hi) = shape_bounds(&mesh);
        assert_eq!((lo, hi), (Vector3::repeat(-1.0), Vector3::repeat(1.0)));
    }

    #[test]
    fn bounds_of_rotated_cylinder() {
        let c = placed(
            Geometry::Cylinder {
                radius: 0.3,
                half_length: 0.1,
            },
            1.0,
        );
        let (lo, hi) = shape_bounds(&c);
        assert!((lo - Vector3::new(0.7, -0.1, -0.3)).norm() < 1e-12);
        assert!((hi - Vector3::new(1.3, 0.1, 0.3)).norm() < 1e-12);
    }
}
