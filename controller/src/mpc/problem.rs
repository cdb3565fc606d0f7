//! [`CentroidalProblem`]: the data of one MPC solve (data only, no solver code), and
//! [`MpcSettings`].

use robot::math::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// State size: `[theta (3), r (3), h (3), rdot (3)]`.
pub(crate) const NX: usize = 12;
/// Input size: two 6-D sole wrenches `[f_L, tau_L, f_R, tau_R]`.
pub(crate) const NU: usize = 12;

/// Diagonal weights of the objective.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MpcWeights {
    /// Orientation (roll, pitch, yaw), 1/rad^2.
    pub theta: [f64; 3],
    /// CoM position, 1/m^2.
    pub position: [f64; 3],
    /// Angular momentum, 1/(N m s)^2.
    pub angular_momentum: [f64; 3],
    /// CoM velocity, 1/(m/s)^2.
    pub velocity: [f64; 3],
    /// Contact force deviation from the reference, 1/N^2.
    pub force: f64,
    /// Contact torque, 1/(N m)^2. Default 2e-3 (1e-2 kept the centre of pressure under the sole
    /// centre at the cost of the velocity: the walk stalled at half the command).
    pub torque: f64,
    /// Terminal weight `P = terminal_scale Q`.
    pub terminal_scale: f64,
}

impl Default for MpcWeights {
    fn default() -> Self {
        Self {
            theta: [300.0, 300.0, 100.0],
            position: [100.0, 100.0, 500.0],
            angular_momentum: [0.5, 0.5, 0.5],
            velocity: [10.0, 10.0, 20.0],
            force: 1e-4,
            torque: 2e-3,
            terminal_scale: 2.0,
        }
    }
}

/// MPC settings (the MPC's own copy; [`crate::ControllerSettings`] feeds the shared ones).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MpcSettings {
    /// Horizon nodes `N`. Default 10.
    pub horizon_nodes: usize,
    /// Node spacing, s. Default 0.1 (horizon 1 s).
    pub dt_s: f64,
    /// Friction coefficient of the cone. Default 0.5 (Kuavo task.info).
    pub mu: f64,
    /// Torsional friction: `|tau_z| <= mu_torsion_m f_z`, m. Default 0.02.
    pub mu_torsion_m: f64,
    /// Half length of the sole (x, foot frame), m. Default 0.122 (sole 0.244 m).
    pub sole_half_length_m: f64,
    /// Half width of the sole (y, foot frame), m. Default 0.05 (sole 0.10 m).
    pub sole_half_width_m: f64,
    /// Fraction of the sole the centre of pressure may use. Default 0.8.
    pub cop_margin: f64,
    /// Largest normal force per foot, N. Default 1500.
    pub max_normal_force_n: f64,
    /// The ankle torque budget of a two-motor ankle linkage, when the drives have one. Default
    /// none (each ankle joint on its own drive: the URDF's limits).
    pub ankle_torque: Option<super::constraints::ankle_torque::AnkleTorqueLimits>,
    /// Objective weights.
    pub weights: MpcWeights,
    /// Clarabel gap and feasibility tolerance. Default 1e-6.
    pub tolerance: f64,
    /// Clarabel iteration limit. Default 50.
    pub max_iterations: u32,
    /// Build a new Clarabel solver for every solve instead of updating one in place. Default false.
    pub rebuild_each_solve: bool,
}

impl Default for MpcSettings {
    fn default() -> Self {
        Self {
            horizon_nodes: 10,
            dt_s: 0.1,
            mu: 0.5,
            mu_torsion_m: 0.02,
            sole_half_length_m: 0.122,
            sole_half_width_m: 0.05,
            cop_margin: 0.8,
            max_normal_force_n: 1500.0,
            ankle_torque: None,
            weights: MpcWeights::default(),
            tolerance: 1e-6,
            max_iterations: 50,
            rebuild_each_solve: false,
        }
    }
}

impl MpcSettings {
    /// Checks ranges; the first problem found is returned as an error.
    pub fn validate(&self) -> crate::Result<()> {
        let bad =
            |field: &'static str, problem: String| Err(crate::Error::Settings { field, problem });
        if self.horizon_nodes < 2 {
            return bad(
                "mpc.horizon_nodes",
                format!("must be >= 2, got {}", self.horizon_nodes),
            );
        }
        for (name, v) in [
            ("mpc.dt_s", self.dt_s),
            ("mpc.mu", self.mu),
            ("mpc.mu_torsion_m", self.mu_torsion_m),
            ("mpc.sole_half_length_m", self.sole_half_length_m),
            ("mpc.sole_half_width_m", self.sole_half_width_m),
            ("mpc.cop_margin", self.cop_margin),
            ("mpc.max_normal_force_n", self.max_normal_force_n),
            ("mpc.tolerance", self.tolerance),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(name, format!("must be a positive number, got {v}"));
            }
        }
        if self.cop_margin > 1.0 {
            return bad(
                "mpc.cop_margin",
                format!("must be <= 1, got {}", self.cop_margin),
            );
        }
        if let Some(a) = &self.ankle_torque {
            if !(a.budget_nm.is_finite() && a.budget_nm > 0.0) {
                return bad(
                    "mpc.ankle_torque.budget_nm",
                    format!("must be a positive number, got {}", a.budget_nm),
                );
            }
            if !(a.margin > 0.0 && a.margin <= 1.0) {
                return bad(
                    "mpc.ankle_torque.margin",
                    format!("must be in (0, 1], got {}", a.margin),
                );
            }
            if a.sole_from_ankle_m.iter().flatten().any(|v| !v.is_finite()) {
                return bad(
                    "mpc.ankle_torque.sole_from_ankle_m",
                    "must be finite".to_string(),
                );
            }
        }
        let w = &self.weights;
        let all = w
            .theta
            .iter()
            .chain(&w.position)
            .chain(&w.angular_momentum)
            .chain(&w.velocity)
            .chain([&w.force, &w.torque, &w.terminal_scale]);
        for v in all {
            if !(v.is_finite() && *v > 0.0) {
                return bad(
                    "mpc.weights",
                    format!("every weight must be positive, got {v}"),
                );
            }
        }
        Ok(())
    }
}

/// What the MPC knows about node `k` (the interval from `t0 + k dt` to `t0 + (k + 1) dt`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MpcNode {
    /// Whether each foot `[left, right]` is on the ground over the whole interval.
    pub contact: [bool; 2],
    /// Sole centre of each foot, world, m (where it stands, or will stand, during the interval).
    pub foot_m: [Vector3<f64>; 2],
    /// Yaw of each foot, rad (orients the centre-of-pressure box).
    pub foot_yaw_rad: [f64; 2],
    /// Reference state at the end of the interval, `x_des[k+1]`.
    pub x_ref: [f64; NX],
}

/// The data of one solve.
#[derive(Clone, Debug, PartialEq)]
pub struct CentroidalProblem {
    /// Total mass, kg.
    pub mass_kg: f64,
    /// Locked (composite) inertia about the CoM at the current configuration, heading frame
    /// (world axes rotated by minus the current yaw), kg m^2.
    pub inertia_in_heading: Matrix3<f64>,
    /// Current state `x[0]`.
    pub x0: [f64; NX],
    /// One entry per node, `N` in all.
    pub nodes: Vec<MpcNode>,
    /// Gravity, world, m/s^2.
    pub gravity_mps2: Vector3<f64>,
}

/// Accessors into the state layout.
pub mod layout {
    /// First index of the orientation `theta`.
    pub(crate) const THETA: usize = 0;
    /// First index of the CoM position.
    pub const POS: usize = 3;
    /// First index of the angular momentum.
    pub const H: usize = 6;
    /// First index of the CoM velocity.
    pub const VEL: usize = 9;
    /// First input index of foot `i`'s force (its torque follows at `+3`).
    pub fn force(foot: usize) -> usize {
        6 * foot
    }
    /// First input index of foot `i`'s torque.
    pub fn torque(foot: usize) -> usize {
        6 * foot + 3
    }
}

/// A representative problem for tests and benches: a 50 kg robot, CoM at 0.8 m between feet at
/// `y = +-0.087`, commanded forward at `vx_mps`; with `walking` the contact plan is Kuavo's walk
/// gait sampled from `t_s` (feet placed ahead by the Raibert rule), otherwise both feet stand.
pub fn fixture(settings: &MpcSettings, walking: bool, vx_mps: f64, t_s: f64) -> CentroidalProblem {
    use crate::gait::{GaitSchedule, GaitTiming};
    use crate::types::Foot;
    let mut gait = GaitSchedule::new(GaitTiming::default());
    if walking {
        gait.request_walk(true, 0.0, Foot::Left);
    }
    let mass = 50.0;
    let z = 0.8;
    let mut x0 = [0.0; NX];
    x0[layout::POS + 2] = z;
    x0[layout::VEL] = vx_mps;
    let base_x = |t: f64| vx_mps * t;
    let stance = gait.timing.stance_s();
    let nodes = (0..settings.horizon_nodes)
        .map(|k| {
            let ta = t_s + k as f64 * settings.dt_s;
            let tb = ta + settings.dt_s;
            let contact = gait.contact_over(ta, tb);
            let mut foot_m = [Vector3::zeros(); 2];
            for foot in Foot::BOTH {
                let x = match gait.last_touchdown_before(foot, f64::NEG_INFINITY, tb) {
                    Some(s) => base_x(s.touchdown_s) + 0.5 * stance * vx_mps,
                    None => 0.0,
                } - base_x(t_s);
                foot_m[foot.index()] = Vector3::new(x, foot.side_sign() * 0.087, 0.0);
            }
            let mut x_ref = [0.0; NX];
            x_ref[layout::POS] = vx_mps * (tb - t_s);
            x_ref[layout::POS + 2] = z;
            x_ref[layout::VEL] = vx_mps;
            MpcNode {
                contact,
                foot_m,
                foot_yaw_rad: [0.0; 2],
                x_ref,
            }
        })
        .collect();
    CentroidalProblem {
        mass_kg: mass,
        inertia_in_heading: Matrix3::from_diagonal(&Vector3::new(4.0, 3.5, 1.0)),
        x0,
        nodes,
        gravity_mps2: Vector3::new(0.0, 0.0, -9.81),
    }
}
