//! Reading `[vehicle]`: its primitives (one by one, each bad key reported) and its mesh (read
//! through the bounded file reader, capped in size and triangles).

use super::checks::{
    MAX_PRIMITIVES, MESH_SCALE, SIZE_M, WORLD_EXTENT_M, compact_mm, position_problem,
};
use super::diagnostics::Seg;
use super::file::{MeshFile, PrimitiveFile, PrimitiveFileLoose, ShapeKind, VehicleFile};
use super::files::{MAX_MESH_FILE_BYTES, read_bounded};
use super::geometry::shape_bounds;
use super::load::{Loader, finite3};
use super::mesh::parse_mesh;
use super::types::{Primitive, PrimitiveShape, Vehicle, VehicleMesh, pose_from};
use robot::na::Point3;
use robot::number::compact;
use toml::de::DeValue;

impl Loader<'_, '_, '_> {
    pub(super) fn vehicle(&mut self) -> Option<Vehicle> {
        let Some(value) = self.root.get("vehicle") else {
            self.at(&[], "missing section [vehicle]");
            return None;
        };
        let Some(table) = value.get_ref().as_table() else {
            self.at(
                &[Seg::Key("vehicle")],
                "`vehicle` must be a table ([vehicle])",
            );
            return None;
        };
        let mut header = table.clone();
        let primitives_value = header.remove("primitives");
        let header_value = toml::Spanned::new(value.span(), DeValue::Table(header));
        let head: Option<VehicleFile> = self.decode(&header_value);
        let mut ok = head.is_some();
        let mut primitives = Vec::new();
        match primitives_value
            .as_ref()
            .map(|v| (v, v.get_ref().as_array()))
        {
            None => {}
            Some((_, Some(items))) if items.len() > MAX_PRIMITIVES => {
                self.at(
                    &[
                        Seg::Key("vehicle"),
                        Seg::Key("primitives"),
                        Seg::Index(MAX_PRIMITIVES),
                    ],
                    format!(
                        "the vehicle has {} primitives; the limit is {MAX_PRIMITIVES}: merge primitives or give the body as a [vehicle.mesh]",
                        items.len()
                    ),
                );
                ok = false;
            }
            Some((_, Some(items))) => {
                for (i, item) in items.iter().enumerate() {
                    let p = self.decode_entry::<PrimitiveFile, PrimitiveFileLoose>(item);
                    match p.and_then(|p| self.primitive(i, &p)) {
                        Some(p) => primitives.push(p),
                        None => ok = false,
                    }
                }
            }
            Some((_, None)) => {
                self.at(
                    &[Seg::Key("vehicle"), Seg::Key("primitives")],
                    "`vehicle.primitives` must be an array of tables ([[vehicle.primitives]])",
                );
                ok = false;
            }
        }
        let head = head?;
        if head.name.trim().is_empty() {
            self.at(
                &[Seg::Key("vehicle"), Seg::Key("name")],
                "vehicle name is empty",
            );
            ok = false;
        }
        let mesh = match &head.mesh {
            Some(m) => {
                let mesh = self.mesh(m);
                ok &= mesh.is_some();
                mesh
            }
            None => None,
        };
        if primitives.is_empty() && mesh.is_none() && ok {
            self.at(
                &[Seg::Key("vehicle")],
                "the vehicle body is empty: give [[vehicle.primitives]] or [vehicle.mesh]",
            );
            ok = false;
        }
        ok.then_some(Vehicle {
            name: head.name,
            primitives,
            mesh,
        })
    }

    fn primitive(&mut self, i: usize, p: &PrimitiveFile) -> Option<Primitive> {
        let base = [Seg::Key("vehicle"), Seg::Key("primitives"), Seg::Index(i)];
        let path = |k: &'static str| [base[0], base[1], base[2], Seg::Key(k)];
        let label = if p.name.is_empty() {
            format!("primitive {}", i + 1)
        } else {
            format!("primitive `{}`", p.name)
        };
        let shape = self.primitive_shape(i, p, &label);
        let mut ok = shape.is_some();
        if let Some(problem) = position_problem(&p.position) {
            self.at(&path("position"), format!("{label}: position {problem}"));
            ok = false;
        }
        if !finite3(&p.rpy_rad) {
            self.at(&path("rpy_rad"), format!("{label}: rpy_rad must be finite"));
            ok = false;
        }
        let shape = shape.filter(|_| ok)?;
        let prim = Primitive {
            name: p.name.clone(),
            shape,
            position: p.position.into(),
            rpy_rad: p.rpy_rad.into(),
        };
        let (lo, _) = shape_bounds(&prim.placed());
        if lo.z < -0.01 {
            self.at(
                &path("position"),
                format!(
                    "{label} extends below the ground (lowest z = {} m): raise its position",
                    compact_mm(lo.z)
                ),
            );
            return None;
        }
        Some(prim)
    }

    /// The shape of primitive `i` (labelled `label` in messages), its sizes in range.
    fn primitive_shape(
        &mut self,
        i: usize,
        p: &PrimitiveFile,
        label: &str,
    ) -> Option<PrimitiveShape> {
        let base = [Seg::Key("vehicle"), Seg::Key("primitives"), Seg::Index(i)];
        let path = |k: &'static str| [base[0], base[1], base[2], Seg::Key(k)];
        let mut ok = true;
        let mut positive = |me: &mut Self, key: &'static str, v: Option<f64>| -> f64 {
            match v {
                None => {
                    me.at(
                        &base,
                        format!("{label}: a {} needs `{key}`", p.shape.name()),
                    );
                    ok = false;
                    0.0
                }
                Some(x) if !SIZE_M.contains(x) => {
                    me.at(
                        &path(key),
                        format!(
                            "{label}: {key} {}",
                            SIZE_M.check(x, "m").unwrap_or_default()
                        ),
                    );
                    ok = false;
                    0.0
                }
                Some(x) => x,
            }
        };
        let shape = match p.shape {
            ShapeKind::Box => {
                let size = p.size_m.unwrap_or([f64::NAN; 3]);
                if p.size_m.is_none() {
                    self.at(&base, format!("{label}: a box needs `size_m`"));
                    ok = false;
                } else if let Some(&bad) = size.iter().find(|c| !SIZE_M.contains(**c)) {
                    self.at(
                        &path("size_m"),
                        format!(
                            "{label}: each of size_m {}",
                            SIZE_M.check(bad, "m").unwrap_or_default()
                        ),
                    );
                    ok = false;
                }
                for key in ["radius_m", "length_m"] {
                    if (key == "radius_m" && p.radius_m.is_some())
                        || (key == "length_m" && p.length_m.is_some())
                    {
                        self.at(
                            &path(key),
                            format!("{label}: a box takes `size_m`, not `{key}`"),
                        );
                        ok = false;
                    }
                }
                PrimitiveShape::Box {
                    size_m: size.into(),
                }
            }
            ShapeKind::Cylinder | ShapeKind::Capsule => {
                let radius_m = positive(self, "radius_m", p.radius_m);
                let length_m = positive(self, "length_m", p.length_m);
                if p.size_m.is_some() {
                    self.at(
                        &path("size_m"),
                        format!(
                            "{label}: a {} takes radius_m and length_m, not size_m",
                            p.shape.name()
                        ),
                    );
                    ok = false;
                }
                if p.shape == ShapeKind::Capsule {
                    if radius_m > 0.0 && length_m > 0.0 && length_m < 2.0 * radius_m {
                        self.at(
                            &path("length_m"),
                            format!(
                                "{label}: a capsule's length_m ({length_m}) is end to end and must be at least twice its radius ({radius_m})"
                            ),
                        );
                        ok = false;
                    }
                    PrimitiveShape::Capsule { radius_m, length_m }
                } else {
                    PrimitiveShape::Cylinder { radius_m, length_m }
                }
            }
        };
        ok.then_some(shape)
    }

    fn mesh(&mut self, m: &MeshFile) -> Option<VehicleMesh> {
        let key = [Seg::Key("vehicle"), Seg::Key("mesh"), Seg::Key("file")];
        if let Some(problem) = MESH_SCALE.check(m.scale, "") {
            self.at(
                &[Seg::Key("vehicle"), Seg::Key("mesh"), Seg::Key("scale")],
                format!("mesh scale {problem} (0.001 for a mesh in millimetres)"),
            );
            return None;
        }
        if let Some(problem) = position_problem(&m.position) {
            self.at(
                &[Seg::Key("vehicle"), Seg::Key("mesh"), Seg::Key("position")],
                format!("mesh position {problem}"),
            );
            return None;
        }
        if !finite3(&m.rpy_rad) {
            self.at(
                &[Seg::Key("vehicle"), Seg::Key("mesh"), Seg::Key("rpy_rad")],
                "mesh rpy_rad must be finite",
            );
            return None;
        }
        let path = self.base_dir.join(&m.file);
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_lowercase())
            .unwrap_or_default();
        let bytes = match read_bounded(&path, MAX_MESH_FILE_BYTES) {
            Ok(b) => b,
            Err(e) => {
                self.at(&key, format!("mesh file `{}` {e}", m.file));
                return None;
            }
        };
        let raw = match parse_mesh(&bytes, &ext) {
            Ok(r) => r,
            Err(e) => {
                self.at(&key, format!("mesh file `{}`: {e}", m.file));
                return None;
            }
        };
        let pose = pose_from(&m.position.into(), &m.rpy_rad.into());
        let vertices_in_world: Vec<[f64; 3]> = raw
            .vertices
            .iter()
            .map(|v| {
                let w = pose * Point3::new(v[0] * m.scale, v[1] * m.scale, v[2] * m.scale);
                [w.x, w.y, w.z]
            })
            .collect();
        if let Some(v) = vertices_in_world
            .iter()
            .find(|v| position_problem(v).is_some())
        {
            self.at(
                &key,
                format!(
                    "mesh file `{}`: a vertex lies at ({}, {}, {}) m once scaled and placed, outside the world (every coordinate within {WORLD_EXTENT_M} m): check scale and position",
                    m.file,
                    compact(v[0]),
                    compact(v[1]),
                    compact(v[2])
                ),
            );
            return None;
        }
        let lowest = vertices_in_world
            .iter()
            .map(|v| v[2])
            .fold(f64::INFINITY, f64::min);
        if lowest < -0.01 {
            self.at(
                &key,
                format!(
                    "the mesh extends below the ground (lowest z = {} m): raise its position",
                    compact_mm(lowest)
                ),
            );
            return None;
        }
        Some(VehicleMesh {
            file: m.file.clone(),
            path,
            position: m.position.into(),
            rpy_rad: m.rpy_rad.into(),
            scale: m.scale,
            vertices_in_world,
            triangles: raw.triangles,
        })
    }
}
