//! [`SimState`]: what the simulator measures after each step (base and joint state, foot contact
//! wrenches and centres of pressure, end-effector pose, robot-vehicle contacts, applied torques).

use robot::math::{DVector, Isometry3, Vector3, Vector6};

/// Which foot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Foot {
    /// Left foot (`l_sole`).
    Left = 0,
    /// Right foot (`r_sole`).
    Right = 1,
}

impl Foot {
    /// Both feet, left first (the order of [`SimState::feet`]).
    pub const BOTH: [Foot; 2] = [Foot::Left, Foot::Right];
}

/// Ground contact of one foot, from the contact impulses of the last step divided by `dt`.
#[derive(Clone, Debug, PartialEq)]
pub struct FootContact {
    /// Whether the normal force exceeds the settings' contact threshold.
    pub in_contact: bool,
    /// Wrench the ground exerts on the foot, world axes, moment about the sole centre:
    /// `[f_x, f_y, f_z, n_x, n_y, n_z]`, N and N m.
    pub wrench_in_world: Vector6<f64>,
    /// Centre of pressure (normal-force-weighted mean of the contact points), world, m; `None`
    /// without contact.
    pub cop_in_world: Option<Vector3<f64>>,
    /// World pose of the sole frame (centre of the sole rectangle).
    pub world_from_sole: Isometry3<f64>,
    /// Number of contact points that carried force.
    pub n_points: usize,
}

impl FootContact {
    /// The contact force, world, N.
    pub fn force_in_world(&self) -> Vector3<f64> {
        Vector3::new(
            self.wrench_in_world[0],
            self.wrench_in_world[1],
            self.wrench_in_world[2],
        )
    }
}

/// A contact between a robot collider and a vehicle collider during the last step.
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleContact {
    /// Model body of the robot collider (see `robot::Model::bodies`).
    pub body: usize,
    /// Name of that body.
    pub body_name: String,
    /// Whether the robot collider is a payload (the scanner) rather than a link primitive.
    pub payload: bool,
    /// Index of the vehicle shape in the slice given to `add_vehicle`.
    pub vehicle_shape: usize,
    /// Deepest contact point, world, m.
    pub point_in_world: Vector3<f64>,
    /// Penetration depth at that point (positive = overlap), m.
    pub penetration_m: f64,
    /// Total normal force of the pair, N.
    pub normal_force_n: f64,
}

/// Everything the simulator reports after a step.
#[derive(Clone, Debug, PartialEq)]
pub struct SimState {
    /// Simulated time, s.
    pub t_s: f64,
    /// Configuration (size `nq`, robot convention: base position, base quaternion `x y z w`, joints).
    pub q: DVector<f64>,
    /// Velocity (size `nv`): base linear and angular velocity in the base frame, joint rates.
    pub v: DVector<f64>,
    /// Torque each joint applied during the last step (feed-forward plus the implicit PD at the
    /// end-of-step state, within the clamp), model joint order, N m.
    pub tau_applied_nm: DVector<f64>,
    /// The PD part of `tau_applied_nm` alone, N m.
    pub tau_pd_nm: DVector<f64>,
    /// Ground contact of each foot, `[left, right]`.
    pub feet: [FootContact; 2],
    /// World pose of the end-effector frame (settings' `end_effector_frame`).
    pub world_from_end_effector: Isometry3<f64>,
    /// Robot-vehicle contacts during the last step (empty = no collision).
    pub vehicle_contacts: Vec<VehicleContact>,
    /// Whether the two lower legs touched each other during the last step.
    pub shanks_in_contact: bool,
}

impl SimState {
    /// World pose of the floating base.
    pub fn world_from_base(&self) -> Isometry3<f64> {
        robot::kinematics::base_pose(self.q.as_slice())
    }

    /// Ground contact of one foot.
    pub fn foot(&self, foot: Foot) -> &FootContact {
        &self.feet[foot as usize]
    }

    /// Sum of the feet's vertical contact forces, N.
    pub fn total_vertical_force_n(&self) -> f64 {
        self.feet.iter().map(|f| f.wrench_in_world[2]).sum()
    }
}
