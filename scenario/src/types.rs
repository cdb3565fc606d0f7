//! The parsed scenario: vehicle body, targets with their scanner poses, robot setup and settings.

use controller::ControllerSettings;
use controller::estimation::SensorSettings;
use planner::PlannerSettings;
use robot::arm_poses::ArmSide;
use robot::na::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use robot::planar::Pose2;
use robot::{Geometry, PlacedShape};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// A whole scenario: one vehicle, the targets on it, the robot's task and every setting.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// The vehicle body.
    pub vehicle: Vehicle,
    /// The inspection targets, in file order.
    pub targets: Vec<Target>,
    /// Robot, start and end poses, scanner.
    pub robot: RobotSetup,
    /// `[planner]` section (defaults for every key not given).
    pub planner: PlannerSettings,
    /// `[controller]` section (defaults for every key not given).
    pub controller: ControllerSettings,
    /// `[sensors]` section: what the simulated sensors deliver when a trial's controller reads
    /// the estimate (defaults for every key not given, all of them when the table is absent).
    pub sensors: SensorSettings,
}

/// The vehicle: a name and a body made of primitives and optionally a triangle mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct Vehicle {
    /// Vehicle name.
    pub name: String,
    /// Primitives of the body, world frame.
    pub primitives: Vec<Primitive>,
    /// Optional triangle mesh of the body.
    pub mesh: Option<VehicleMesh>,
}

/// Shape of one body primitive (sizes are full extents, not halves).
#[derive(Clone, Debug, PartialEq)]
pub enum PrimitiveShape {
    /// Box with full edge lengths along its own x, y, z, m.
    Box {
        /// Full edge lengths, m.
        size_m: Vector3<f64>,
    },
    /// Cylinder along its own z axis.
    Cylinder {
        /// Radius, m.
        radius_m: f64,
        /// Full length along z, m.
        length_m: f64,
    },
    /// Capsule along its own z axis; `length_m` is end to end, caps included (>= 2 radius).
    Capsule {
        /// Radius, m.
        radius_m: f64,
        /// Full length along z including both caps, m.
        length_m: f64,
    },
}

/// One primitive of the body, placed in the world.
#[derive(Clone, Debug, PartialEq)]
pub struct Primitive {
    /// Free-form label (for messages and the preview).
    pub name: String,
    /// The shape.
    pub shape: PrimitiveShape,
    /// Centre of the shape in the world, m.
    pub position: Vector3<f64>,
    /// Orientation as roll, pitch, yaw (URDF convention: `R = Rz(yaw) Ry(pitch) Rx(roll)`), rad.
    pub rpy_rad: Vector3<f64>,
}

impl Primitive {
    /// World pose of the shape's own frame.
    pub fn world_from_shape(&self) -> Isometry3<f64> {
        pose_from(&self.position, &self.rpy_rad)
    }

    /// The primitive as a robot-crate collision shape in the world.
    pub fn placed(&self) -> PlacedShape {
        let geometry = match self.shape {
            PrimitiveShape::Box { size_m } => Geometry::Box {
                half_extents: size_m / 2.0,
            },
            PrimitiveShape::Cylinder { radius_m, length_m } => Geometry::Cylinder {
                radius: radius_m,
                half_length: length_m / 2.0,
            },
            PrimitiveShape::Capsule { radius_m, length_m } => Geometry::Capsule {
                radius: radius_m,
                half_length: (length_m / 2.0 - radius_m).max(0.0),
            },
        };
        PlacedShape {
            pose: self.world_from_shape(),
            geometry,
        }
    }
}

/// A triangle mesh of the body, read from an OBJ or STL file.
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleMesh {
    /// The file as written in the scenario (relative to the scenario file).
    pub file: String,
    /// The file resolved against the scenario file's directory.
    pub path: PathBuf,
    /// World position of the mesh's origin, m.
    pub position: Vector3<f64>,
    /// World orientation of the mesh (roll, pitch, yaw), rad.
    pub rpy_rad: Vector3<f64>,
    /// Factor from file units to metres (0.001 for a mesh in millimetres).
    pub scale: f64,
    /// Vertices in the world frame (scaled and placed), m.
    pub vertices_in_world: Vec<[f64; 3]>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

/// What a target checks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TargetKind {
    /// A seam between two panels: gap width and flush across it; needs `gap_direction`.
    Gap,
    /// Flushness (height step) of a single surface point.
    Flush,
}

/// A pose given as position and roll-pitch-yaw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose3 {
    /// Position, m.
    pub position: Vector3<f64>,
    /// Roll, pitch, yaw (`R = Rz(yaw) Ry(pitch) Rx(roll)`), rad.
    pub rpy_rad: Vector3<f64>,
}

impl Pose3 {
    /// The pose as an isometry.
    pub fn isometry(&self) -> Isometry3<f64> {
        pose_from(&self.position, &self.rpy_rad)
    }

    /// The pose of an isometry (roll, pitch, yaw from its rotation).
    pub fn from_isometry(iso: &Isometry3<f64>) -> Self {
        let (r, p, y) = iso.rotation.euler_angles();
        Self {
            position: iso.translation.vector,
            rpy_rad: Vector3::new(r, p, y),
        }
    }
}

/// One inspection target.
///
/// Scanner-pose convention ([`Target::scanner_pose`]): the scanner tool frame's origin sits at
/// `position + standoff_m * normal`; its +z axis (the optical axis) points INTO the surface
/// (`-normal`); its +x axis (the laser line) runs ACROSS the seam, `normal x gap_direction`
/// normalised; +y completes a right-handed frame (so +y is along `-gap_direction`). For a flush
/// target without `gap_direction` the world z axis takes its place (world x when the normal is
/// vertical), so the laser line lies horizontal on a side panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    /// Unique id.
    pub id: String,
    /// Gap or flush.
    pub kind: TargetKind,
    /// Point on the panel surface, world frame, m.
    pub position: Vector3<f64>,
    /// Outward unit normal of the surface at `position`.
    pub normal: Vector3<f64>,
    /// Unit tangent along the seam (required for a gap).
    pub gap_direction: Option<Vector3<f64>>,
    /// Scanner distance from the surface along the normal, m.
    pub standoff_m: f64,
    /// Whether the scanner may rotate freely about its optical axis.
    pub roll_free: bool,
    /// Scan (dwell) time, s.
    pub dwell_s: f64,
    /// Explicit scanner pose in the world, when the file gives one (it then overrides the
    /// derived pose; `position` and `normal` are derived from it if absent).
    pub pose: Option<Pose3>,
}

impl Target {
    /// World pose of the scanner tool frame (see the convention on [`Target`]).
    pub fn scanner_pose(&self) -> Isometry3<f64> {
        if let Some(p) = &self.pose {
            return p.isometry();
        }
        scanner_pose_from(
            &self.position,
            &self.normal,
            self.gap_direction.as_ref(),
            self.standoff_m,
        )
    }
}

/// Scanner pose from a surface point, its outward normal, an optional seam direction and the
/// standoff (the convention documented on [`Target`]).
pub fn scanner_pose_from(
    position: &Vector3<f64>,
    normal: &Vector3<f64>,
    gap_direction: Option<&Vector3<f64>>,
    standoff_m: f64,
) -> Isometry3<f64> {
    let n = normal.normalize();
    let reference = match gap_direction {
        Some(g) => *g,
        None if n.z.abs() < 0.9 => Vector3::z(),
        None => Vector3::x(),
    };
    let x = n.cross(&reference).normalize();
    let z = -n;
    let y = z.cross(&x);
    let rot = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    Isometry3::from_parts(
        Translation3::from(position + standoff_m * n),
        UnitQuaternion::from_rotation_matrix(&rot),
    )
}

/// The robot's part of the scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotSetup {
    /// URDF path as written (relative to the scenario file).
    pub urdf: String,
    /// URDF path resolved against the scenario file's directory.
    pub urdf_path: PathBuf,
    /// Where the robot starts.
    pub start: Pose2,
    /// Where the robot ends.
    pub end: Pose2,
    /// Which arm holds the scanner.
    pub scanner_arm: ArmSide,
    /// Scanner mass, kg.
    pub scanner_mass_kg: f64,
    /// Scanner tool frame in the hand frame ([`RobotSetup::hand_frame`]).
    pub tool_offset: Pose3,
    /// Actuator limits the drives enforce (`actuators = "hardware"`, the default, or `"wbc"`).
    pub actuators: robot::actuators::ActuatorProfile,
}

impl RobotSetup {
    /// Name of the hand frame the scanner is fixed to.
    pub fn hand_frame(&self) -> &'static str {
        self.scanner_arm.hand_frame()
    }

    /// `hand_from_tool`: the scanner tool frame in the hand frame.
    pub fn hand_from_tool(&self) -> Isometry3<f64> {
        self.tool_offset.isometry()
    }
}

impl Scenario {
    /// The vehicle body in the world frame (z up, car on the ground): one shape per primitive,
    /// then the mesh (if any) as a `Geometry::TriMesh` with world-frame vertices and identity pose.
    pub fn vehicle_body(&self) -> Vec<PlacedShape> {
        let mut out: Vec<PlacedShape> = self
            .vehicle
            .primitives
            .iter()
            .map(Primitive::placed)
            .collect();
        if let Some(m) = &self.vehicle.mesh {
            out.push(PlacedShape {
                pose: Isometry3::identity(),
                geometry: Geometry::TriMesh {
                    vertices: m.vertices_in_world.clone(),
                    triangles: m.triangles.clone(),
                },
            });
        }
        out
    }

    /// Axis-aligned bounds `(min, max)` of the body, m.
    pub fn body_bounds(&self) -> (Vector3<f64>, Vector3<f64>) {
        super::geometry::body_bounds(&self.vehicle_body())
            .unwrap_or((Vector3::zeros(), Vector3::zeros()))
    }
}

/// Isometry from a position and roll-pitch-yaw.
pub(crate) fn pose_from(position: &Vector3<f64>, rpy_rad: &Vector3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(*position),
        UnitQuaternion::from_euler_angles(rpy_rad.x, rpy_rad.y, rpy_rad.z),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scanner_pose_follows_the_documented_convention() {
        let n = Vector3::new(0.0, 1.0, 0.0);
        let g = Vector3::new(0.0, 0.0, 1.0);
        let p = Vector3::new(1.0, 0.9, 0.7);
        let t = scanner_pose_from(&p, &n, Some(&g), 0.12);
        let r = t.rotation.to_rotation_matrix();
        assert!((t.translation.vector - Vector3::new(1.0, 1.02, 0.7)).norm() < 1e-12);
        assert!(
            (r * Vector3::z() + n).norm() < 1e-12,
            "optical axis into the surface"
        );
        assert!(
            (r * Vector3::x() - n.cross(&g)).norm() < 1e-12,
            "laser line across the seam"
        );
        assert!((r.matrix().determinant() - 1.0).abs() < 1e-12);
        // Flush on a roof: the normal is vertical, the fallback reference is world x.
        let t = scanner_pose_from(&p, &Vector3::z(), None, 0.1);
        assert!((t.rotation * Vector3::z() + Vector3::z()).norm() < 1e-12);
    }

    #[test]
    fn pose3_round_trips_through_an_isometry() {
        let p = Pose3 {
            position: Vector3::new(1.0, -2.0, 0.5),
            rpy_rad: Vector3::new(0.3, -0.4, 2.0),
        };
        let q = Pose3::from_isometry(&p.isometry());
        assert!((q.rpy_rad - p.rpy_rad).norm() < 1e-12);
    }
}
