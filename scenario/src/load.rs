//! Reading a scenario: TOML syntax, then each section and each target on its own (so one bad
//! entry does not hide the others), then the semantic checks; every problem is reported with the
//! line and column of the offending key.

use super::checks::{
    MAX_MESH_TESTS, mesh_passes, position_problem, stance_problem, target_problems,
};
use super::diagnostics::{Reporter, ScenarioErrors, Seg, span_at};
use super::file::{
    DEFAULT_SCANNER_MASS_KG, PoseFile, RobotFile, RobotFileLoose, TargetFile, TargetFileLoose,
    default_tool_offset,
};
use super::files::{MAX_SCENARIO_FILE_BYTES, MAX_URDF_FILE_BYTES, check_regular, read_bounded};
use super::types::{Pose3, RobotSetup, Scenario, Target, Vehicle};
use controller::ControllerSettings;
use controller::estimation::SensorSettings;
use planner::PlannerSettings;
use planner::budget::{MAX_TARGETS, NOMINAL_REACH_M};
use robot::PlacedShape;
use robot::na::Vector3;
use robot::number::compact;
use robot::planar::Pose2;
use serde::de::DeserializeOwned;
use std::collections::HashMap;
use std::path::Path;
use toml::de::{DeTable, DeValue, ValueDeserializer};

/// Sections a scenario file may have.
const SECTIONS: [&str; 6] = [
    "vehicle",
    "targets",
    "robot",
    "planner",
    "controller",
    "sensors",
];
/// Most syntax errors reported (after the first, recovery errors are often consequences).
const MAX_SYNTAX_ERRORS: usize = 8;

impl Scenario {
    /// Reads and checks the scenario file at `path`; relative paths inside it (URDF, mesh)
    /// are resolved against the file's directory. The file must be a regular file of at most
    /// [`MAX_SCENARIO_FILE_BYTES`](super::files::MAX_SCENARIO_FILE_BYTES).
    pub fn load(path: impl AsRef<Path>) -> Result<Scenario, ScenarioErrors> {
        let path = path.as_ref();
        let label = path.display().to_string();
        let bytes = match read_bounded(path, MAX_SCENARIO_FILE_BYTES) {
            Ok(b) => b,
            Err(e) => {
                let mut rep = Reporter::new(&label, "");
                rep.at(0, format!("the scenario file {e}"));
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

impl Scenario {
    /// `(line, column)` of each target's `id` key in the scenario file at `path`, by id (empty
    /// when the file cannot be read or parsed): where messages about a target point.
    pub fn target_locations(path: impl AsRef<Path>) -> HashMap<String, (usize, usize)> {
        let Ok(bytes) = read_bounded(path.as_ref(), MAX_SCENARIO_FILE_BYTES) else {
            return HashMap::new();
        };
        let text = String::from_utf8_lossy(&bytes);
        let Ok(root) = DeTable::parse(&text) else {
            return HashMap::new();
        };
        let rep = Reporter::new("", &text);
        let root = root.get_ref();
        let Some(items) = root.get("targets").and_then(|t| t.get_ref().as_array()) else {
            return HashMap::new();
        };
        let mut out = HashMap::new();
        for (i, item) in items.iter().enumerate() {
            let Some(id) = item
                .get_ref()
                .as_table()
                .and_then(|t| t.get("id"))
                .and_then(|v| v.get_ref().as_str())
            else {
                continue;
            };
            let span = span_at(root, &[Seg::Key("targets"), Seg::Index(i), Seg::Key("id")]);
            out.entry(id.to_string())
                .or_insert_with(|| rep.locate(span.start));
        }
        out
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

/// One pass over a parsed file: each section decoded and checked, every problem reported.
pub(super) struct Loader<'a, 'r, 't> {
    pub(super) root: &'a DeTable<'a>,
    pub(super) rep: &'r mut Reporter<'t>,
    pub(super) base_dir: &'a Path,
}

pub(super) fn finite3(v: &[f64; 3]) -> bool {
    v.iter().all(|c| c.is_finite())
}

impl Loader<'_, '_, '_> {
    pub(super) fn at(&mut self, path: &[Seg<'_>], message: impl Into<String>) {
        let span = span_at(self.root, path);
        self.rep.at(span.start, message);
    }

    /// Deserialises one value; reports its error and returns `None` on failure.
    pub(super) fn decode<T: DeserializeOwned>(
        &mut self,
        value: &toml::Spanned<DeValue<'_>>,
    ) -> Option<T> {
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
            if self.rep.full() {
                all_good = false;
                break;
            }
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
    pub(super) fn decode_entry<T: DeserializeOwned, L: DeserializeOwned + Default>(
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
            if self.rep.full() {
                break;
            }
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
        let declared_targets = root
            .get("targets")
            .and_then(|t| t.get_ref().as_array())
            .map_or(0, |a| a.len());
        let vehicle = self.vehicle();
        let vehicle = vehicle.filter(|v| self.mesh_tests_fit(v, declared_targets));
        let body: Option<Vec<PlacedShape>> = vehicle.as_ref().map(|v| {
            let s = Scenario {
                vehicle: v.clone(),
                targets: Vec::new(),
                robot: placeholder_robot(),
                planner: PlannerSettings::default(),
                controller: ControllerSettings::default(),
                sensors: SensorSettings::default(),
            };
            s.vehicle_body()
        });
        let targets = self.targets(body.as_deref());
        let robot = self.robot(body.as_deref());
        let planner: Option<PlannerSettings> =
            self.settings("planner", |s: &PlannerSettings| s.validate());
        let controller: Option<ControllerSettings> =
            self.settings("controller", |s: &ControllerSettings| s.validate());
        let sensors: Option<SensorSettings> =
            self.settings("sensors", |s: &SensorSettings| s.validate());
        let planner = planner.filter(|p| self.sampling_fits(p, declared_targets));
        Some(Scenario {
            vehicle: vehicle?,
            targets: targets?,
            robot: robot?,
            planner: planner?,
            controller: controller?,
            sensors: sensors?,
        })
    }

    /// Whether the inside-the-body checks of `n_targets` targets against the vehicle's mesh stay
    /// within [`MAX_MESH_TESTS`]; reports at the mesh file when they do not.
    fn mesh_tests_fit(&mut self, vehicle: &Vehicle, n_targets: usize) -> bool {
        let Some(mesh) = &vehicle.mesh else {
            return true;
        };
        let tests = mesh.triangles.len() as f64 * mesh_passes(n_targets);
        if tests <= MAX_MESH_TESTS {
            return true;
        }
        let fits = (MAX_MESH_TESTS / mesh_passes(n_targets)).floor();
        self.at(
            &[Seg::Key("vehicle"), Seg::Key("mesh"), Seg::Key("file")],
            format!(
                "mesh file `{}`: its {} triangles and {n_targets} targets need {} triangle tests for the inside-the-body checks; the limit is {}: decimate the mesh to at most {} triangles",
                mesh.file,
                mesh.triangles.len(),
                compact(tests),
                compact(MAX_MESH_TESTS),
                compact(fits)
            ),
        );
        false
    }

    /// Whether the planner's IK sampling of `n_targets` targets fits its budget
    /// ([`planner::budget::check`], with the nominal arm reach); reports at `grid_cell_m` (or
    /// the `[planner]` section) when it does not.
    fn sampling_fits(&mut self, settings: &PlannerSettings, n_targets: usize) -> bool {
        match planner::budget::check(settings, n_targets.min(MAX_TARGETS), NOMINAL_REACH_M) {
            Ok(_) => true,
            Err(planner::Error::TooLarge { field, problem }) => {
                self.at(
                    &[Seg::Key("planner"), Seg::Key(field)],
                    format!("planner.{field} = {problem}"),
                );
                false
            }
            Err(e) => {
                self.at(&[Seg::Key("planner")], e.to_string());
                false
            }
        }
    }

    /// The settings table `[key]` decoded key by key (the defaults when it is absent), then
    /// checked by `validate`, each problem reported at its key; `None` when a key is bad.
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
            // A nested table's field comes as `table.key`: point at that key.
            let path: Vec<Seg<'_>> = std::iter::once(key)
                .chain(field.split('.'))
                .map(Seg::Key)
                .collect();
            self.at(&path, format!("{key}.{field} {message}"));
        }
        Some(settings)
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
        if items.len() > MAX_TARGETS {
            self.at(
                &[Seg::Key("targets"), Seg::Index(MAX_TARGETS)],
                format!(
                    "the scenario has {} targets; the limit is {MAX_TARGETS}: split the inspection into scenarios of at most {MAX_TARGETS} targets",
                    items.len()
                ),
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
        if let Some(p) = &pose {
            if let Some(problem) = position_problem(&p.position.into()) {
                self.at(&path("pose"), format!("{who}: pose position {problem}"));
                return None;
            }
            if !p.rpy_rad.iter().all(|c| c.is_finite()) {
                self.at(&path("pose"), format!("{who}: pose rpy_rad must be finite"));
                return None;
            }
        }
        if let Some(problem) = super::checks::STANDOFF_M.check(tf.standoff_m, "m") {
            self.at(&path("standoff_m"), format!("{who}: standoff_m {problem}"));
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
                        "{who}: pose is {} m away from position + standoff_m * normal",
                        super::checks::compact_mm((dp - position).norm())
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
            actuators: loose.actuators.unwrap_or_default(),
        };
        let urdf_path = self.base_dir.join(&rf.urdf);
        if urdf_given && let Err(problem) = check_regular(&urdf_path, MAX_URDF_FILE_BYTES) {
            let hint = match problem {
                super::files::FileProblem::Missing => " (paths are relative to the scenario file)",
                _ => "",
            };
            self.at(
                &key("urdf"),
                format!("URDF file `{}` {problem}{hint}", rf.urdf),
            );
            ok = false;
        }
        if let Some(problem) =
            robot::number::Bounds::closed(0.0, 10.0).check(rf.scanner_mass_kg, "kg")
        {
            self.at(
                &key("scanner_mass_kg"),
                format!("scanner_mass_kg {problem}"),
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
            actuators: rf.actuators,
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
    RobotSetup {
        urdf: String::new(),
        urdf_path: Default::default(),
        start: ORIGIN,
        end: ORIGIN,
        scanner_arm: Default::default(),
        scanner_mass_kg: 0.0,
        tool_offset: super::file::default_tool_offset(),
        actuators: Default::default(),
    }
}
