//! Reading a scenario: TOML syntax, then each section and each target on its own (so one bad
//! entry does not hide the others), then the semantic checks; every problem is reported with the
//! line and column of the offending key.

use super::diagnostics::{Reporter, ScenarioErrors, Seg, span_at};
use super::file::{
    DEFAULT_SCANNER_MASS_KG, MeshFile, PoseFile, PrimitiveFile, PrimitiveFileLoose, RobotFile,
    RobotFileLoose, ShapeKind, TargetFile, TargetFileLoose, VehicleFile, default_tool_offset,
};
use super::geometry::{body_signed_distance, shape_bounds, signed_distance};
use super::mesh::parse_mesh;
use super::types::{
    Pose2, Pose3, Primitive, PrimitiveShape, RobotSetup, Scenario, Target, TargetKind, Vehicle,
    VehicleMesh, pose_from,
};
use controller::ControllerSettings;
use planner::PlannerSettings;
use robot::PlacedShape;
use robot::na::{Point3, Vector3};
use serde::de::DeserializeOwned;
use std::collections::HashMap;
use std::path::Path;
use toml::de::{DeTable, DeValue, ValueDeserializer};

/// Sections a scenario file may have.
const SECTIONS: [&str; 5] = ["vehicle", "targets", "robot", "planner", "controller"];
/// Allowed deviation of a unit vector's length from 1.
const UNIT_TOLERANCE: f64 = 1e-3;
/// Largest |normal . gap_direction| accepted as tangent (about 0.6 deg).
const TANGENT_TOLERANCE: f64 = 1e-2;
/// How far out along the normal the "target inside the body" test probes, m.
const SURFACE_PROBE_M: f64 = 0.01;
/// Most syntax errors reported (after the first, recovery errors are often consequences).
const MAX_SYNTAX_ERRORS: usize = 8;
/// Heights at which a start or end pose is tested against the body, m.
const STANCE_PROBE_HEIGHTS_M: [f64; 6] = [0.05, 0.3, 0.6, 0.9, 1.2, 1.5];

impl Scenario {
    /// Reads and checks the scenario file at `path`; relative paths inside it (URDF, mesh)
    /// are resolved against the file's directory.
    pub fn load(path: impl AsRef<Path>) -> Result<Scenario, ScenarioErrors> {
        let path = path.as_ref();
        let label = path.display().to_string();
        let bytes = match std::fs::read(path) {
            Ok(b) => b,
            Err(e) => {
                let mut rep = Reporter::new(&label, "");
                rep.at(0, format!("cannot read the file: {e}"));
                return Err(rep.finish().unwrap_err_or_empty());
            }
        };
        let text = match String::from_utf8(bytes) {
            Ok(t) => t,
            Err(e) => {
                let valid = e.utf8_error().valid_up_to();
                let bytes = e.into_bytes();
                let prefix = String::from_utf8_lossy(&bytes[..valid]).to_string();
                let mut rep = Reporter::new(&label, &prefix);
                rep.at(valid, "the file is not valid UTF-8");
                return Err(rep.finish().unwrap_err_or_empty());
            }
        };
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::parse_str(&text, &label, dir)
    }

    /// Parses and checks scenario `text`; `file` names it in messages and `base_dir` resolves
    /// the relative paths inside it.
    pub fn parse_str(text: &str, file: &str, base_dir: &Path) -> Result<Scenario, ScenarioErrors> {
        let mut rep = Reporter::new(file, text);
        let (root, errors) = DeTable::parse_recoverable(text);
        if !errors.is_empty() {
            // Recovery after one mistake often yields a cascade (an unclosed array swallows the
            // following lines): keep the first error of each line, and at most a screenful.
            let mut last_line = 0;
            let mut kept = 0;
            for e in &errors {
                let line = rep.locate(e.span().map_or(0, |s| s.start)).0;
                if line == last_line {
                    continue;
                }
                last_line = line;
                if kept == MAX_SYNTAX_ERRORS {
                    rep.at(
                        e.span().map_or(0, |s| s.start),
                        "further syntax errors not shown",
                    );
                    break;
                }
                rep.toml_error(e, 0);
                kept += 1;
            }
            return Err(rep.finish().unwrap_err_or_empty());
        }
        let root = root.into_inner();
        let scenario = Loader {
            root: &root,
            rep: &mut rep,
            base_dir,
        }
        .run();
        rep.finish()?;
        scenario.ok_or_else(|| ScenarioErrors {
            diagnostics: Vec::new(),
        })
    }
}

trait UnwrapErrOrEmpty {
    fn unwrap_err_or_empty(self) -> ScenarioErrors;
}

impl UnwrapErrOrEmpty for Result<(), ScenarioErrors> {
    fn unwrap_err_or_empty(self) -> ScenarioErrors {
        self.err().unwrap_or(ScenarioErrors {
            diagnostics: Vec::new(),
        })
    }
}

struct Loader<'a, 'r, 't> {
    root: &'a DeTable<'a>,
    rep: &'r mut Reporter<'t>,
    base_dir: &'a Path,
}

fn finite3(v: &[f64; 3]) -> bool {
    v.iter().all(|c| c.is_finite())
}

impl Loader<'_, '_, '_> {
    fn at(&mut self, path: &[Seg<'_>], message: impl Into<String>) {
        let span = span_at(self.root, path);
        self.rep.at(span.start, message);
    }

    /// Deserialises one value; reports its error and returns `None` on failure.
    fn decode<T: DeserializeOwned>(&mut self, value: &toml::Spanned<DeValue<'_>>) -> Option<T> {
        match T::deserialize(ValueDeserializer::from(value.clone())) {
            Ok(v) => Some(v),
            Err(e) => {
                self.rep.toml_error(&e, value.span().start);
                None
            }
        }
    }

    /// Decodes a table whose every field has a default key by key, so that every bad key is
    /// reported (serde stops at the first); returns the value decoded from the good keys and
    /// whether all keys were good.
    fn decode_per_key<T: DeserializeOwned + Default>(
        &mut self,
        value: &toml::Spanned<DeValue<'_>>,
    ) -> (T, bool) {
        let mut good = DeTable::new();
        let mut all_good = true;
        for (k, v) in value.get_ref().as_table().into_iter().flatten() {
            let mut one = DeTable::new();
            one.insert(k.clone(), v.clone());
            let alone = toml::Spanned::new(value.span(), DeValue::Table(one));
            match T::deserialize(ValueDeserializer::from(alone)) {
                Ok(_) => {
                    good.insert(k.clone(), v.clone());
                }
                Err(e) => {
                    self.rep.toml_error(&e, k.span().start);
                    all_good = false;
                }
            }
        }
        let good = toml::Spanned::new(value.span(), DeValue::Table(good));
        match T::deserialize(ValueDeserializer::from(good)) {
            Ok(t) => (t, all_good),
            Err(e) => {
                // Keys that are fine alone but not together.
                self.rep.toml_error(&e, value.span().start);
                (T::default(), false)
            }
        }
    }

    /// Decodes one array entry as `T`; when that fails, decodes it key by key as `L` (the same
    /// keys, all optional) to report every bad key, falling back to `T`'s own error (a missing
    /// required key) when each key is fine alone.
    fn decode_entry<T: DeserializeOwned, L: DeserializeOwned + Default>(
        &mut self,
        item: &toml::Spanned<DeValue<'_>>,
    ) -> Option<T> {
        match T::deserialize(ValueDeserializer::from(item.clone())) {
            Ok(t) => Some(t),
            Err(e) => {
                let found_bad_keys = item.get_ref().is_table() && !self.decode_per_key::<L>(item).1;
                if !found_bad_keys {
                    self.rep.toml_error(&e, item.span().start);
                }
                None
            }
        }
    }

    fn run(&mut self) -> Option<Scenario> {
        let root = self.root;
        for (key, _) in root.iter() {
            if !SECTIONS.contains(&key.get_ref().as_ref()) {
                self.rep.at(
                    key.span().start,
                    format!(
                        "unknown section `{}` (expected one of: {})",
                        key.get_ref(),
                        SECTIONS.join(", ")
                    ),
                );
            }
        }
        let vehicle = self.vehicle();
        let body: Option<Vec<PlacedShape>> = vehicle.as_ref().map(|v| {
            let s = Scenario {
                vehicle: v.clone(),
                targets: Vec::new(),
                robot: placeholder_robot(),
                planner: PlannerSettings::default(),
                controller: ControllerSettings::default(),
            };
            s.vehicle_body()
        });
        let targets = self.targets(body.as_deref());
        let robot = self.robot(body.as_deref());
        let planner: Option<PlannerSettings> =
            self.settings("planner", |s: &PlannerSettings| s.validate());
        let controller: Option<ControllerSettings> =
            self.settings("controller", |s: &ControllerSettings| s.validate());
        Some(Scenario {
            vehicle: vehicle?,
            targets: targets?,
            robot: robot?,
            planner: planner?,
            controller: controller?,
        })
    }

    fn settings<T: DeserializeOwned + Default>(
        &mut self,
        key: &'static str,
        validate: impl Fn(&T) -> Vec<(&'static str, String)>,
    ) -> Option<T> {
        let Some(value) = self.root.get(key) else {
            return Some(T::default());
        };
        if !value.get_ref().is_table() {
            self.at(
                &[Seg::Key(key)],
                format!("`{key}` must be a table ([{key}])"),
            );
            return None;
        }
        let (settings, all_good) = self.decode_per_key::<T>(value);
        if !all_good {
            return None;
        }
        for (field, message) in validate(&settings) {
            self.at(
                &[Seg::Key(key), Seg::Key(field)],
                format!("{key}.{field} {message}"),
            );
        }
        Some(settings)
    }

    fn vehicle(&mut self) -> Option<Vehicle> {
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
                Some(x) if !(x.is_finite() && x > 0.0) => {
                    me.at(
                        &path(key),
                        format!("{label}: {key} must be a positive number, got {x}"),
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
                } else if !size.iter().all(|c| c.is_finite() && *c > 0.0) {
                    self.at(
                        &path("size_m"),
                        format!("{label}: size_m must be three positive numbers, got {size:?}"),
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
        if !finite3(&p.position) {
            self.at(
                &path("position"),
                format!("{label}: position must be finite"),
            );
            ok = false;
        }
        if !finite3(&p.rpy_rad) {
            self.at(&path("rpy_rad"), format!("{label}: rpy_rad must be finite"));
            ok = false;
        }
        if !ok {
            return None;
        }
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
                    "{label} extends below the ground (lowest z = {:.3} m)",
                    lo.z
                ),
            );
            return None;
        }
        Some(prim)
    }

    fn mesh(&mut self, m: &MeshFile) -> Option<VehicleMesh> {
        let key = [Seg::Key("vehicle"), Seg::Key("mesh"), Seg::Key("file")];
        if !(m.scale.is_finite() && m.scale > 0.0) {
            self.at(
                &[Seg::Key("vehicle"), Seg::Key("mesh"), Seg::Key("scale")],
                format!("mesh scale must be a positive number, got {}", m.scale),
            );
            return None;
        }
        if !finite3(&m.position) || !finite3(&m.rpy_rad) {
            self.at(&key, "mesh position and rpy_rad must be finite");
            return None;
        }
        let path = self.base_dir.join(&m.file);
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_lowercase())
            .unwrap_or_default();
        let bytes = match std::fs::read(&path) {
            Ok(b) => b,
            Err(e) => {
                self.at(&key, format!("mesh file `{}` cannot be read: {e}", m.file));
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
        let lowest = vertices_in_world
            .iter()
            .map(|v| v[2])
            .fold(f64::INFINITY, f64::min);
        if lowest < -0.01 {
            self.at(
                &key,
                format!("the mesh extends below the ground (lowest z = {lowest:.3} m)"),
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

    fn targets(&mut self, body: Option<&[PlacedShape]>) -> Option<Vec<Target>> {
        let Some(value) = self.root.get("targets") else {
            self.at(
                &[],
                "missing [[targets]]: a scenario needs at least one target",
            );
            return None;
        };
        let Some(items) = value.get_ref().as_array() else {
            self.at(
                &[Seg::Key("targets")],
                "`targets` must be an array of tables ([[targets]])",
            );
            return None;
        };
        if items.is_empty() {
            self.at(
                &[Seg::Key("targets")],
                "`targets` is empty: a scenario needs at least one target",
            );
            return None;
        }
        let mut ok = true;
        let mut out = Vec::new();
        let mut first_line: HashMap<String, usize> = HashMap::new();
        for (i, item) in items.iter().enumerate() {
            let Some(tf): Option<TargetFile> =
                self.decode_entry::<TargetFile, TargetFileLoose>(item)
            else {
                ok = false;
                continue;
            };
            let line = self
                .rep
                .locate(
                    span_at(
                        self.root,
                        &[Seg::Key("targets"), Seg::Index(i), Seg::Key("id")],
                    )
                    .start,
                )
                .0;
            match first_line.get(&tf.id) {
                Some(&l) => {
                    self.at(
                        &[Seg::Key("targets"), Seg::Index(i), Seg::Key("id")],
                        format!("duplicate target id `{}` (first used on line {l})", tf.id),
                    );
                    ok = false;
                }
                None => {
                    first_line.insert(tf.id.clone(), line);
                }
            }
            match self.target(i, &tf, body) {
                Some(t) => out.push(t),
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    fn target(
        &mut self,
        i: usize,
        tf: &TargetFile,
        body: Option<&[PlacedShape]>,
    ) -> Option<Target> {
        let base = [Seg::Key("targets"), Seg::Index(i)];
        let path = |k: &'static str| [base[0], base[1], Seg::Key(k)];
        let who = format!("target `{}`", tf.id);
        let mut ok = true;
        if tf.id.trim().is_empty() {
            self.at(&path("id"), "target id is empty");
            ok = false;
        }
        let pose = tf.pose.as_ref().map(Pose3::from);
        if let Some(p) = &pose
            && !(p.position.iter().all(|c| c.is_finite())
                && p.rpy_rad.iter().all(|c| c.is_finite()))
        {
            self.at(&path("pose"), format!("{who}: pose must be finite"));
            return None;
        }
        let derived = pose.map(|p| {
            let iso = p.isometry();
            let n = -(iso.rotation * Vector3::z());
            (iso.translation.vector - tf.standoff_m * n, n)
        });
        let position: Vector3<f64> = match (tf.position, derived) {
            (Some(p), _) => p.into(),
            (None, Some((p, _))) => p,
            (None, None) => {
                self.at(
                    &base,
                    format!("{who}: missing `position` (or an explicit `pose`)"),
                );
                return None;
            }
        };
        let normal: Vector3<f64> = match (tf.normal, derived) {
            (Some(n), _) => n.into(),
            (None, Some((_, n))) => n,
            (None, None) => {
                self.at(
                    &base,
                    format!("{who}: missing `normal` (or an explicit `pose`)"),
                );
                return None;
            }
        };
        if let (Some((dp, dn)), true) = (derived, tf.position.is_some() || tf.normal.is_some()) {
            if tf.position.is_some() && (dp - position).norm() > 1e-3 {
                self.at(
                    &path("pose"),
                    format!(
                        "{who}: pose is {:.3} m away from position + standoff_m * normal",
                        (dp - position).norm()
                    ),
                );
                ok = false;
            }
            if tf.normal.is_some() && normal.norm() > 0.0 && dn.angle(&normal) > 1e-2 {
                self.at(
                    &path("pose"),
                    format!(
                        "{who}: the pose's optical axis (+z) is {:.1} deg away from -normal",
                        dn.angle(&normal).to_degrees()
                    ),
                );
                ok = false;
            }
        }
        let target = Target {
            id: tf.id.clone(),
            kind: tf.kind,
            position,
            normal,
            gap_direction: tf.gap_direction.map(Into::into),
            standoff_m: tf.standoff_m,
            roll_free: tf.roll_free,
            dwell_s: tf.dwell_s,
            pose,
        };
        let problems = target_problems(&target, body);
        for (field, message) in &problems {
            match field {
                Some(f) => self.at(&path(f), format!("{who}: {message}")),
                None => self.at(&base, format!("{who}: {message}")),
            }
        }
        (ok && problems.is_empty()).then_some(target)
    }

    fn robot(&mut self, body: Option<&[PlacedShape]>) -> Option<RobotSetup> {
        let Some(value) = self.root.get("robot") else {
            self.at(&[], "missing section [robot]");
            return None;
        };
        if !value.get_ref().is_table() {
            self.at(&[Seg::Key("robot")], "`robot` must be a table ([robot])");
            return None;
        }
        let (loose, mut ok) = self.decode_per_key::<RobotFileLoose>(value);
        let key = |k: &'static str| [Seg::Key("robot"), Seg::Key(k)];
        let table = value.get_ref().as_table();
        let present = |k: &str| table.is_some_and(|t| t.get(k).is_some());
        for (name, given) in [
            ("urdf", loose.urdf.is_some()),
            ("start", loose.start.is_some()),
            ("end", loose.end.is_some()),
        ] {
            if !given && !present(name) {
                self.at(&[Seg::Key("robot")], format!("[robot] is missing `{name}`"));
                ok = false;
            }
        }
        for (name, pose) in [("start", loose.start), ("end", loose.end)] {
            if let Some(pose) = pose
                && let Some(msg) = stance_problem(&pose, body)
            {
                self.at(&key(name), format!("robot {name} pose {msg}"));
                ok = false;
            }
        }
        let urdf_given = loose.urdf.is_some();
        let rf = RobotFile {
            urdf: loose.urdf.unwrap_or_default(),
            start: loose.start.unwrap_or(ORIGIN),
            end: loose.end.unwrap_or(ORIGIN),
            scanner_arm: loose.scanner_arm.unwrap_or_default(),
            scanner_mass_kg: loose.scanner_mass_kg.unwrap_or(DEFAULT_SCANNER_MASS_KG),
            tool_offset: loose
                .tool_offset
                .unwrap_or_else(|| PoseFile::from(&default_tool_offset())),
        };
        let urdf_path = self.base_dir.join(&rf.urdf);
        if urdf_given && !urdf_path.is_file() {
            self.at(
                &key("urdf"),
                format!(
                    "URDF file `{}` not found (paths are relative to the scenario file)",
                    rf.urdf
                ),
            );
            ok = false;
        }
        if !(rf.scanner_mass_kg.is_finite() && (0.0..=10.0).contains(&rf.scanner_mass_kg)) {
            self.at(
                &key("scanner_mass_kg"),
                format!(
                    "scanner_mass_kg must be in [0, 10] kg, got {}",
                    rf.scanner_mass_kg
                ),
            );
            ok = false;
        }
        let tool = Pose3::from(&rf.tool_offset);
        if !(tool.position.iter().all(|c| c.is_finite())
            && tool.rpy_rad.iter().all(|c| c.is_finite()))
            || tool.position.norm() > 0.5
        {
            self.at(
                &key("tool_offset"),
                "tool_offset must be finite and within 0.5 m of the hand frame",
            );
            ok = false;
        }
        ok.then_some(RobotSetup {
            urdf: rf.urdf,
            urdf_path,
            start: rf.start,
            end: rf.end,
            scanner_arm: rf.scanner_arm,
            scanner_mass_kg: rf.scanner_mass_kg,
            tool_offset: tool,
        })
    }
}

/// Stand-in for a missing pose (the scenario is rejected anyway).
const ORIGIN: Pose2 = Pose2 {
    x_m: 0.0,
    y_m: 0.0,
    yaw_rad: 0.0,
};

fn placeholder_robot() -> RobotSetup {
    let origin = Pose2 {
        x_m: 0.0,
        y_m: 0.0,
        yaw_rad: 0.0,
    };
    RobotSetup {
        urdf: String::new(),
        urdf_path: Default::default(),
        start: origin,
        end: origin,
        scanner_arm: Default::default(),
        scanner_mass_kg: 0.0,
        tool_offset: super::file::default_tool_offset(),
    }
}

/// Why a start or end pose is not acceptable, if it is not.
fn stance_problem(pose: &Pose2, body: Option<&[PlacedShape]>) -> Option<String> {
    if !(pose.x_m.is_finite() && pose.y_m.is_finite() && pose.yaw_rad.is_finite()) {
        return Some("must be finite".to_string());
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
    if !finite(&t.position) {
        out.push((Some("position"), "position must be finite".to_string()));
        return out;
    }
    if !finite(&t.normal) || (t.normal.norm() - 1.0).abs() > UNIT_TOLERANCE {
        out.push((
            Some("normal"),
            format!(
                "normal is not a unit vector (length {:.4})",
                t.normal.norm()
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
                        "gap_direction is not a unit vector (length {:.4})",
                        g.norm()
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
    if !(t.standoff_m.is_finite() && t.standoff_m > 0.0 && t.standoff_m <= 0.5) {
        out.push((
            Some("standoff_m"),
            format!("standoff_m must be in (0, 0.5] m, got {}", t.standoff_m),
        ));
    }
    if !(t.dwell_s.is_finite() && (0.0..=600.0).contains(&t.dwell_s)) {
        out.push((
            Some("dwell_s"),
            format!("dwell_s must be in [0, 600] s, got {}", t.dwell_s),
        ));
    }
    if !out.is_empty() {
        return out;
    }
    let scanner = t.position + t.standoff_m * t.normal;
    if t.position.z < 0.0 {
        out.push((
            Some("position"),
            format!("target is below the ground (z = {:.3} m)", t.position.z),
        ));
    } else if scanner.z < 0.0 {
        out.push((
            Some("normal"),
            format!(
                "the scanner would be below the ground (z = {:.3} m)",
                scanner.z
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
