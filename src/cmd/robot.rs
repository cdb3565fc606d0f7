//! `inspect robot check|eval`: the model summary, and kinematics/dynamics of given configurations
//! so users can cross-check their own models against ours.

use anyhow::{Context, Result, bail};
use robot::math::{DVector, Isometry3, Translation3, UnitQuaternion};
use robot::{Data, Model};
use scenario::files::{MAX_URDF_FILE_BYTES, read_bounded};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Largest `robot eval` input file, bytes.
const MAX_EVAL_INPUT_BYTES: u64 = 64 << 20;
/// Most configurations one `robot eval` evaluates (each prints a 26 x 26 mass matrix).
const MAX_EVAL_CONFIGURATIONS: usize = 10_000;

/// Arguments of `inspect robot`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: RobotCommand,
}

#[derive(clap::Subcommand)]
enum RobotCommand {
    /// Print the model summary: actuated DoF, total mass and the joint table.
    Check {
        /// URDF file (default: the shipped Kuavo 4Pro).
        urdf: Option<PathBuf>,
        /// Print machine-readable JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Evaluate frames, CoM, RNEA torques, mass matrix and centroidal momentum of configurations.
    Eval {
        /// JSON file with a list of configurations
        /// `{"base_xyz":[..],"base_quat_xyzw":[..],"q":{joint: rad},"qd":{..},"qdd":{..}}`.
        #[arg(long)]
        input: PathBuf,
        /// URDF file (default: the shipped Kuavo 4Pro).
        #[arg(long)]
        urdf: Option<PathBuf>,
    },
}

/// Runs `inspect robot`.
pub fn run(args: Args) -> Result<ExitCode> {
    match args.command {
        RobotCommand::Check { urdf, json } => check(urdf.as_deref(), json),
        RobotCommand::Eval { input, urdf } => eval(&input, urdf.as_deref()),
    }
}

fn load(urdf: Option<&Path>) -> Result<Model> {
    Ok(match urdf {
        Some(p) => {
            // A device, a FIFO or a huge file is refused before anything is read.
            let bytes = read_bounded(p, MAX_URDF_FILE_BYTES)
                .map_err(|e| anyhow::anyhow!("URDF file {} {e}", p.display()))?;
            let text = String::from_utf8(bytes)
                .map_err(|e| anyhow::anyhow!("URDF file {} is not UTF-8: {e}", p.display()))?;
            Model::from_urdf_str(&text, &p.display().to_string())?
        }
        None => robot::kuavo_4pro().context("loading the shipped Kuavo 4Pro URDF")?,
    })
}

#[derive(Serialize)]
struct JointRow<'a> {
    name: &'a str,
    lower: f64,
    upper: f64,
    effort: f64,
    velocity: f64,
}

#[derive(Serialize)]
struct Summary<'a> {
    name: &'a str,
    actuated_dofs: usize,
    total_mass_kg: f64,
    bodies: usize,
    frames: usize,
    joints: Vec<JointRow<'a>>,
}

fn check(urdf: Option<&Path>, json: bool) -> Result<ExitCode> {
    let m = load(urdf)?;
    let summary = Summary {
        name: &m.name,
        actuated_dofs: m.n_joints(),
        total_mass_kg: m.total_mass_kg(),
        bodies: m.bodies.len(),
        frames: m.frames.len(),
        joints: m
            .joints
            .iter()
            .map(|j| JointRow {
                name: &j.name,
                lower: j.lower_rad,
                upper: j.upper_rad,
                effort: j.effort_nm,
                velocity: j.velocity_radps,
            })
            .collect(),
    };
    if json {
        println!("{}", serde_json::to_string(&summary)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "{}: {} actuated DoF, total mass {:.6} kg, {} rigid bodies, {} frames",
        summary.name, summary.actuated_dofs, summary.total_mass_kg, summary.bodies, summary.frames
    );
    println!(
        "{:>3}  {:<16} {:>9} {:>9} {:>10} {:>11}",
        "#", "joint", "lower_rad", "upper_rad", "effort_nm", "vel_radps"
    );
    for (k, j) in summary.joints.iter().enumerate() {
        println!(
            "{:>3}  {:<16} {:>9.4} {:>9.4} {:>10.1} {:>11.3}",
            k, j.name, j.lower, j.upper, j.effort, j.velocity
        );
    }
    Ok(ExitCode::SUCCESS)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ConfigIn {
    #[serde(default)]
    base_xyz: Option<[f64; 3]>,
    #[serde(default)]
    base_quat_xyzw: Option<[f64; 4]>,
    #[serde(default)]
    q: BTreeMap<String, f64>,
    #[serde(default)]
    qd: BTreeMap<String, f64>,
    #[serde(default)]
    qdd: BTreeMap<String, f64>,
}

#[derive(Serialize)]
struct FramePose {
    xyz: [f64; 3],
    quat_xyzw: [f64; 4],
}

#[derive(Serialize)]
struct Momentum {
    linear: [f64; 3],
    angular: [f64; 3],
}

#[derive(Serialize)]
struct EvalOut {
    frames: BTreeMap<String, FramePose>,
    com: [f64; 3],
    total_mass_kg: f64,
    /// RNEA joint torques with the base held fixed at its pose, in joint order.
    tau: Vec<f64>,
    /// Joint-space mass matrix for the fixed base, rows in joint order.
    mass_matrix: Vec<Vec<f64>>,
    /// Centroidal momentum (fixed base, joint rates `qd`), about the CoM in world axes.
    centroidal_momentum: Momentum,
}

fn joint_vector(
    m: &Model,
    map: &BTreeMap<String, f64>,
    what: &str,
    index: usize,
    out: &mut [f64],
    offset: impl Fn(usize) -> usize,
) -> Result<()> {
    for (name, &val) in map {
        let j = m
            .joint_id(name)
            .with_context(|| format!("configuration {index}: `{what}` names joint `{name}`, which is not an actuated joint of {}", m.name))?;
        if !val.is_finite() {
            bail!("configuration {index}: `{what}.{name}` is not finite");
        }
        out[offset(j)] = val;
    }
    Ok(())
}

fn eval(input: &Path, urdf: Option<&Path>) -> Result<ExitCode> {
    let m = load(urdf)?;
    let text = read_bounded(input, MAX_EVAL_INPUT_BYTES)
        .map_err(|e| anyhow::anyhow!("input file {} {e}", input.display()))?;
    let configs: Vec<ConfigIn> = serde_json::from_slice(&text)
        .map_err(|e| anyhow::anyhow!("{}:{}:{}: {}", input.display(), e.line(), e.column(), e))?;
    if configs.len() > MAX_EVAL_CONFIGURATIONS {
        bail!(
            "{}: {} configurations; the limit is {MAX_EVAL_CONFIGURATIONS}: split the file",
            input.display(),
            configs.len()
        );
    }
    let mut data = Data::new(&m);
    let mut out = Vec::with_capacity(configs.len());
    for (i, c) in configs.iter().enumerate() {
        let mut q = robot::neutral(&m);
        let xyz = c.base_xyz.unwrap_or([0.0; 3]);
        let quat = c.base_quat_xyzw.unwrap_or([0.0, 0.0, 0.0, 1.0]);
        let norm = quat.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !(norm - 1.0).abs().lt(&1e-6) {
            bail!("configuration {i}: base_quat_xyzw has norm {norm}, not 1");
        }
        let pose = Isometry3::from_parts(
            Translation3::new(xyz[0], xyz[1], xyz[2]),
            UnitQuaternion::from_quaternion(robot::na::Quaternion::new(
                quat[3], quat[0], quat[1], quat[2],
            )),
        );
        robot::configuration::set_base_pose(q.as_mut_slice(), &pose);
        let mut v = DVector::zeros(m.nv);
        let mut a = DVector::zeros(m.nv);
        joint_vector(&m, &c.q, "q", i, q.as_mut_slice(), |j| m.joints[j].idx_q)?;
        joint_vector(&m, &c.qd, "qd", i, v.as_mut_slice(), |j| m.joints[j].idx_v)?;
        joint_vector(&m, &c.qdd, "qdd", i, a.as_mut_slice(), |j| {
            m.joints[j].idx_v
        })?;
        let tau = robot::rnea(&m, &mut data, q.as_slice(), v.as_slice(), a.as_slice())?;
        let tau: Vec<f64> = m.joints.iter().map(|j| tau[j.idx_v]).collect();
        let frames = m
            .frames
            .iter()
            .zip(&data.world_from_frame)
            .map(|(f, p)| {
                let r = p.rotation.quaternion();
                (
                    f.name.clone(),
                    FramePose {
                        xyz: [p.translation.x, p.translation.y, p.translation.z],
                        quat_xyzw: [r.i, r.j, r.k, r.w],
                    },
                )
            })
            .collect();
        let mm = robot::crba(&m, &mut data, q.as_slice())?;
        let mass_matrix = m
            .joints
            .iter()
            .map(|ji| m.joints.iter().map(|jj| mm[(ji.idx_v, jj.idx_v)]).collect())
            .collect();
        let h = robot::centroidal_momentum(&m, &mut data, q.as_slice(), v.as_slice())?;
        out.push(EvalOut {
            frames,
            com: [data.com.x, data.com.y, data.com.z],
            total_mass_kg: m.total_mass_kg(),
            tau,
            mass_matrix,
            centroidal_momentum: Momentum {
                linear: [h[0], h[1], h[2]],
                angular: [h[3], h[4], h[5]],
            },
        });
    }
    println!("{}", serde_json::to_string(&out)?);
    Ok(ExitCode::SUCCESS)
}
