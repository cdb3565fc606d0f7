//! The on-disk TOML layout (serde types) and its conversion to and from the parsed types.
//! `scenarios/README.md` documents every field.

use super::types::{
    Pose3, Primitive, PrimitiveShape, RobotSetup, Scenario, Target, TargetKind, Vehicle,
};
use controller::ControllerSettings;
use controller::estimation::SensorSettings;
use planner::PlannerSettings;
use robot::actuators::ActuatorProfile;
use robot::arm_poses::ArmSide;
use robot::na::Vector3;
use robot::planar::Pose2;
use serde::{Deserialize, Serialize};

/// Default scanner standoff, m.
pub const DEFAULT_STANDOFF_M: f64 = 0.12;
/// Default dwell (scan) time, s.
pub const DEFAULT_DWELL_S: f64 = 2.0;
/// Default scanner mass, kg.
pub const DEFAULT_SCANNER_MASS_KG: f64 = 1.0;

fn default_standoff() -> f64 {
    DEFAULT_STANDOFF_M
}
fn default_dwell() -> f64 {
    DEFAULT_DWELL_S
}
fn default_mass() -> f64 {
    DEFAULT_SCANNER_MASS_KG
}
fn default_scale() -> f64 {
    1.0
}
fn is_zero(v: &[f64; 3]) -> bool {
    v.iter().all(|&c| c == 0.0)
}
fn is_one(v: &f64) -> bool {
    *v == 1.0
}
fn is_false(v: &bool) -> bool {
    !*v
}

/// The default tool offset: the scanner frame 0.05 m beyond the hand frame along the hand's -z
/// (out of the palm at q = 0), turned by pi about x so that tool +z points that way.
pub fn default_tool_offset() -> Pose3 {
    Pose3 {
        position: Vector3::new(0.0, 0.0, -0.05),
        rpy_rad: Vector3::new(std::f64::consts::PI, 0.0, 0.0),
    }
}

fn default_tool_file() -> PoseFile {
    PoseFile::from(&default_tool_offset())
}

/// A whole file (used for serialisation; parsing goes section by section). The settings
/// sections hold only what differs from the defaults.
#[derive(Serialize)]
pub(crate) struct ScenarioFile {
    pub vehicle: VehicleFile,
    pub robot: RobotFile,
    #[serde(skip_serializing_if = "toml::Table::is_empty")]
    pub planner: toml::Table,
    #[serde(skip_serializing_if = "toml::Table::is_empty")]
    pub controller: toml::Table,
    #[serde(skip_serializing_if = "toml::Table::is_empty")]
    pub sensors: toml::Table,
    pub targets: Vec<TargetFile>,
}

/// The keys of `value` whose values differ from `default`'s, nested tables compared key by key
/// (a table with no difference left out).
fn differences<T: Serialize>(value: &T, default: &T) -> toml::Table {
    let as_table = |v: &T| match toml::Value::try_from(v) {
        Ok(toml::Value::Table(t)) => t,
        _ => toml::Table::new(),
    };
    fn diff(v: toml::Table, d: &toml::Table) -> toml::Table {
        let mut out = toml::Table::new();
        for (k, x) in v {
            match (x, d.get(&k)) {
                (toml::Value::Table(t), Some(toml::Value::Table(dt))) => {
                    let sub = diff(t, dt);
                    if !sub.is_empty() {
                        out.insert(k, toml::Value::Table(sub));
                    }
                }
                (x, Some(dx)) if &x == dx => {}
                (x, _) => {
                    out.insert(k, x);
                }
            }
        }
        out
    }
    diff(as_table(value), &as_table(default))
}

/// `[vehicle]` without its primitives (those are parsed one by one).
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct VehicleFile {
    pub name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh: Option<MeshFile>,
    #[serde(default, skip_deserializing, skip_serializing_if = "Vec::is_empty")]
    pub primitives: Vec<PrimitiveFile>,
}

/// Shape names of `[[vehicle.primitives]]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum ShapeKind {
    Box,
    Cylinder,
    Capsule,
}

impl ShapeKind {
    pub(crate) fn name(self) -> &'static str {
        match self {
            ShapeKind::Box => "box",
            ShapeKind::Cylinder => "cylinder",
            ShapeKind::Capsule => "capsule",
        }
    }
}

/// One `[[vehicle.primitives]]` entry.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PrimitiveFile {
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub name: String,
    pub shape: ShapeKind,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size_m: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_m: Option<f64>,
    #[serde(default)]
    pub position: [f64; 3],
    #[serde(default, skip_serializing_if = "is_zero")]
    pub rpy_rad: [f64; 3],
}

/// `[vehicle.mesh]`.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MeshFile {
    pub file: String,
    #[serde(default, skip_serializing_if = "is_zero")]
    pub position: [f64; 3],
    #[serde(default, skip_serializing_if = "is_zero")]
    pub rpy_rad: [f64; 3],
    #[serde(default = "default_scale", skip_serializing_if = "is_one")]
    pub scale: f64,
}

/// A pose as written: position and roll-pitch-yaw.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PoseFile {
    pub position: [f64; 3],
    #[serde(default)]
    pub rpy_rad: [f64; 3],
}

impl From<&Pose3> for PoseFile {
    fn from(p: &Pose3) -> Self {
        Self {
            position: p.position.into(),
            rpy_rad: p.rpy_rad.into(),
        }
    }
}

impl From<&PoseFile> for Pose3 {
    fn from(p: &PoseFile) -> Self {
        Self {
            position: p.position.into(),
            rpy_rad: p.rpy_rad.into(),
        }
    }
}

/// One `[[targets]]` entry.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TargetFile {
    pub id: String,
    pub kind: TargetKind,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gap_direction: Option<[f64; 3]>,
    #[serde(default = "default_standoff")]
    pub standoff_m: f64,
    #[serde(default, skip_serializing_if = "is_false")]
    pub roll_free: bool,
    #[serde(default = "default_dwell")]
    pub dwell_s: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pose: Option<PoseFile>,
}

/// `[robot]`.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RobotFile {
    pub urdf: String,
    pub start: Pose2,
    pub end: Pose2,
    #[serde(default)]
    pub scanner_arm: ArmSide,
    #[serde(default = "default_mass")]
    pub scanner_mass_kg: f64,
    #[serde(default = "default_tool_file")]
    pub tool_offset: PoseFile,
    #[serde(default, skip_serializing_if = "is_default_profile")]
    pub actuators: ActuatorProfile,
}

fn is_default_profile(p: &ActuatorProfile) -> bool {
    *p == ActuatorProfile::default()
}

/// `[robot]` with every key optional, decoded key by key so that each bad key is reported.
#[derive(Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub(crate) struct RobotFileLoose {
    pub urdf: Option<String>,
    pub start: Option<Pose2>,
    pub end: Option<Pose2>,
    pub scanner_arm: Option<ArmSide>,
    pub scanner_mass_kg: Option<f64>,
    pub tool_offset: Option<PoseFile>,
    pub actuators: Option<ActuatorProfile>,
}

/// `[[targets]]` with every key optional (for key-by-key error reports).
#[derive(Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[allow(dead_code)] // The fields exist to be type-checked, never read.
pub(crate) struct TargetFileLoose {
    pub id: Option<String>,
    pub kind: Option<TargetKind>,
    pub position: Option<[f64; 3]>,
    pub normal: Option<[f64; 3]>,
    pub gap_direction: Option<[f64; 3]>,
    pub standoff_m: Option<f64>,
    pub roll_free: Option<bool>,
    pub dwell_s: Option<f64>,
    pub pose: Option<PoseFile>,
}

/// `[[vehicle.primitives]]` with every key optional (for key-by-key error reports).
#[derive(Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[allow(dead_code)] // The fields exist to be type-checked, never read.
pub(crate) struct PrimitiveFileLoose {
    pub name: Option<String>,
    pub shape: Option<ShapeKind>,
    pub size_m: Option<[f64; 3]>,
    pub radius_m: Option<f64>,
    pub length_m: Option<f64>,
    pub position: Option<[f64; 3]>,
    pub rpy_rad: Option<[f64; 3]>,
}

impl Primitive {
    pub(crate) fn to_file(&self) -> PrimitiveFile {
        let (shape, size_m, radius_m, length_m) = match self.shape {
            PrimitiveShape::Box { size_m } => (ShapeKind::Box, Some(size_m.into()), None, None),
            PrimitiveShape::Cylinder { radius_m, length_m } => {
                (ShapeKind::Cylinder, None, Some(radius_m), Some(length_m))
            }
            PrimitiveShape::Capsule { radius_m, length_m } => {
                (ShapeKind::Capsule, None, Some(radius_m), Some(length_m))
            }
        };
        PrimitiveFile {
            name: self.name.clone(),
            shape,
            size_m,
            radius_m,
            length_m,
            position: self.position.into(),
            rpy_rad: self.rpy_rad.into(),
        }
    }
}

impl Target {
    pub(crate) fn to_file(&self) -> TargetFile {
        TargetFile {
            id: self.id.clone(),
            kind: self.kind,
            position: Some(self.position.into()),
            normal: Some(self.normal.into()),
            gap_direction: self.gap_direction.map(Into::into),
            standoff_m: self.standoff_m,
            roll_free: self.roll_free,
            dwell_s: self.dwell_s,
            pose: self.pose.as_ref().map(PoseFile::from),
        }
    }
}

impl Vehicle {
    pub(crate) fn to_file(&self) -> VehicleFile {
        VehicleFile {
            name: self.name.clone(),
            mesh: self.mesh.as_ref().map(|m| MeshFile {
                file: m.file.clone(),
                position: m.position.into(),
                rpy_rad: m.rpy_rad.into(),
                scale: m.scale,
            }),
            primitives: self.primitives.iter().map(Primitive::to_file).collect(),
        }
    }
}

impl RobotSetup {
    pub(crate) fn to_file(&self) -> RobotFile {
        RobotFile {
            urdf: self.urdf.clone(),
            start: self.start,
            end: self.end,
            scanner_arm: self.scanner_arm,
            scanner_mass_kg: self.scanner_mass_kg,
            tool_offset: PoseFile::from(&self.tool_offset),
            actuators: self.actuators,
        }
    }
}

impl Scenario {
    /// The scenario as a TOML document; parsing it again gives an equal [`Scenario`] (paths stay
    /// as written, so write it next to the original file). The `[planner]`, `[controller]` and
    /// `[sensors]` sections hold only the settings that differ from the defaults (a section
    /// with none is left out), so a file made from a template keeps following the defaults where
    /// the template did.
    pub fn to_toml_string(&self) -> String {
        let file = ScenarioFile {
            vehicle: self.vehicle.to_file(),
            robot: self.robot.to_file(),
            planner: differences(&self.planner, &PlannerSettings::default()),
            controller: differences(&self.controller, &ControllerSettings::default()),
            sensors: differences(&self.sensors, &SensorSettings::default()),
            targets: self.targets.iter().map(Target::to_file).collect(),
        };
        // Serialising plain structs of numbers, strings and arrays cannot fail.
        toml::to_string(&file).unwrap_or_default()
    }
}
