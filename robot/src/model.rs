//! [`Model`]: the constant description of a floating-base kinematic tree.

use crate::error::Error;
use crate::math::{Isometry3, Matrix3, Unit, Vector3};
use std::path::Path;

/// A collision primitive, centred on its own frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// Box with the given half extents, m.
    Box {
        /// Half extents along x, y, z, m.
        half_extents: Vector3<f64>,
    },
    /// Sphere, m.
    Sphere {
        /// Radius, m.
        radius: f64,
    },
    /// Cylinder along the frame's z axis.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Half of the length along z, m.
        half_length: f64,
    },
    /// Capsule along the frame's z axis (segment of half length `half_length` plus hemispherical caps).
    Capsule {
        /// Radius, m.
        radius: f64,
        /// Half length of the inner segment along z, m.
        half_length: f64,
    },
    /// Triangle mesh (vehicle bodies loaded from OBJ/STL; never produced by the URDF reader).
    TriMesh {
        /// Vertex positions, m.
        vertices: Vec<[f64; 3]>,
        /// Counter-clockwise (outward-facing) triangles as vertex indices.
        triangles: Vec<[u32; 3]>,
    },
}

/// A collision primitive placed in some frame (the world, for a vehicle body).
#[derive(Clone, Debug, PartialEq)]
pub struct PlacedShape {
    /// Pose of the shape's own frame in the containing frame.
    pub pose: Isometry3<f64>,
    /// The shape.
    pub geometry: Geometry,
}

/// A collision primitive attached to a body.
#[derive(Clone, Debug, PartialEq)]
pub struct Collision {
    /// URDF link the primitive was declared on (a body or a link merged into it).
    pub link: String,
    /// Pose of the primitive in the body frame.
    pub body_from_shape: Isometry3<f64>,
    /// The primitive.
    pub geometry: Geometry,
}

/// Mass properties of a rigid body in its own frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of mass in the body frame, m.
    pub com_in_body: Vector3<f64>,
    /// Rotational inertia about the centre of mass, body axes, kg m^2.
    pub inertia_about_com: Matrix3<f64>,
}

impl Inertia {
    /// A body with no mass.
    pub fn zero() -> Self {
        Self {
            mass_kg: 0.0,
            com_in_body: Vector3::zeros(),
            inertia_about_com: Matrix3::zeros(),
        }
    }

    /// Sum of two inertias expressed in the same frame (parallel-axis theorem).
    pub fn combined(&self, other: &Inertia) -> Inertia {
        let m = self.mass_kg + other.mass_kg;
        if m <= 0.0 {
            return Inertia::zero();
        }
        let c = (self.com_in_body * self.mass_kg + other.com_in_body * other.mass_kg) / m;
        let shift = |i: &Inertia| {
            let d = i.com_in_body - c;
            i.inertia_about_com + i.mass_kg * (Matrix3::identity() * d.dot(&d) - d * d.transpose())
        };
        Inertia {
            mass_kg: m,
            com_in_body: c,
            inertia_about_com: shift(self) + shift(other),
        }
    }

    /// The same inertia expressed in a frame `a`, given `a_from_b` where `self` is in `b`.
    pub fn transformed(&self, a_from_b: &Isometry3<f64>) -> Inertia {
        let r = a_from_b.rotation.to_rotation_matrix();
        Inertia {
            mass_kg: self.mass_kg,
            com_in_body: a_from_b.transform_point(&self.com_in_body.into()).coords,
            inertia_about_com: r.matrix() * self.inertia_about_com * r.matrix().transpose(),
        }
    }
}

/// A rigid body of the tree: one moving URDF link plus every link fixed to it.
#[derive(Clone, Debug)]
pub struct Body {
    /// Name of the URDF link that defines the body frame.
    pub name: String,
    /// Parent body, `None` for the root (the floating base).
    pub parent: Option<usize>,
    /// Actuated joint that moves this body, `None` for the root.
    pub joint: Option<usize>,
    /// Pose of the joint frame at `q = 0` in the parent body frame (`parent_from_joint`).
    pub parent_from_joint: Isometry3<f64>,
    /// Mass properties, including every link merged into this body.
    pub inertia: Inertia,
    /// Collision primitives, in the body frame.
    pub collisions: Vec<Collision>,
}

/// An actuated revolute joint.
#[derive(Clone, Debug)]
pub struct Joint {
    /// URDF joint name.
    pub name: String,
    /// Body this joint moves (its child).
    pub body: usize,
    /// Rotation axis in the joint (= child body) frame.
    pub axis: Unit<Vector3<f64>>,
    /// Lower position limit, rad.
    pub lower_rad: f64,
    /// Upper position limit, rad.
    pub upper_rad: f64,
    /// Torque limit, N m.
    pub effort_nm: f64,
    /// Velocity limit, rad/s.
    pub velocity_radps: f64,
    /// Index of this joint's angle in a configuration vector `q`.
    pub idx_q: usize,
    /// Index of this joint's rate in a velocity vector `v`.
    pub idx_v: usize,
}

/// A named frame rigidly attached to a body (every URDF link is one).
#[derive(Clone, Debug)]
pub struct Frame {
    /// Frame name (the URDF link name).
    pub name: String,
    /// Body the frame is attached to.
    pub body: usize,
    /// Pose of the frame in the body frame.
    pub body_from_frame: Isometry3<f64>,
}

/// The constant description of a floating-base robot (Pinocchio's `Model`).
#[derive(Clone, Debug)]
pub struct Model {
    /// Robot name from the URDF.
    pub name: String,
    /// Bodies in topological order; body 0 is the floating base.
    pub bodies: Vec<Body>,
    /// Actuated joints; joint `k` moves body `k + 1`.
    pub joints: Vec<Joint>,
    /// Every named frame (one per URDF link).
    pub frames: Vec<Frame>,
    /// Configuration size, `7 + joints.len()`.
    pub nq: usize,
    /// Velocity size, `6 + joints.len()`.
    pub nv: usize,
    /// Gravity in the world frame, m/s^2.
    pub gravity: Vector3<f64>,
    /// For each body, the bodies on the path from the root to it (root first, itself last).
    pub support: Vec<Vec<usize>>,
}

impl Model {
    /// Loads a model from a URDF file. Errors name the file, the link or joint (with its line and column where it can be found) and
    /// what is wrong.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Model, Error> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        crate::urdf::parse(&text, &path.display().to_string())
    }

    /// Loads a model from URDF text; `origin` names the text in error messages.
    pub fn from_urdf_str(text: &str, origin: &str) -> Result<Model, Error> {
        crate::urdf::parse(text, origin)
    }

    /// Number of actuated joints.
    pub fn n_joints(&self) -> usize {
        self.joints.len()
    }

    /// Total mass, kg.
    pub fn total_mass_kg(&self) -> f64 {
        self.bodies.iter().map(|b| b.inertia.mass_kg).sum()
    }

    /// Index of the frame named `name`.
    pub fn frame_id(&self, name: &str) -> Result<usize, Error> {
        self.frames
            .iter()
            .position(|f| f.name == name)
            .ok_or_else(|| Error::UnknownFrame(name.to_string()))
    }

    /// Index of the joint named `name`.
    pub fn joint_id(&self, name: &str) -> Result<usize, Error> {
        self.joints
            .iter()
            .position(|j| j.name == name)
            .ok_or_else(|| Error::UnknownJoint(name.to_string()))
    }

    /// Checks that `q` has `nq` entries and `v` (if given) `nv`.
    pub(crate) fn check_sizes(
        &self,
        q: &[f64],
        v: Option<&[f64]>,
        a: Option<&[f64]>,
    ) -> Result<(), Error> {
        if q.len() != self.nq {
            return Err(Error::DimensionMismatch {
                what: "q",
                expected: self.nq,
                got: q.len(),
            });
        }
        for (what, x) in [("v", v), ("a", a)] {
            if let Some(x) = x
                && x.len() != self.nv
            {
                return Err(Error::DimensionMismatch {
                    what,
                    expected: self.nv,
                    got: x.len(),
                });
            }
        }
        Ok(())
    }
}
