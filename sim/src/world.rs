//! [`SimWorld`]: the Rapier world holding the ground, the robot (a multibody built from
//! `robot::Model`), the vehicle body and the payload; actuation, stepping and sensing.

use crate::convert::{from_glam, pose_from_glam, pose_to_glam, rot_from_glam, to_glam};
use crate::error::Error;
use crate::ground::insert_ground;
use crate::handles::RobotHandles;
use crate::robot_builder::{
    RIGHT_SHANK_GROUP, ROBOT_TAG, TAG_MASK, VEHICLE_GROUP, VEHICLE_TAG, build_robot, robot_groups,
    shape_builder,
};
use crate::sensors::{FootContact, SimState, VehicleContact};
use crate::settings::SimSettings;
use rapier3d_f64::prelude::*;
use robot::actuators::Actuators;
use robot::math::{DVector, Isometry3, Vector3, Vector6};
use robot::na::Vector2;
use robot::{JointCommand, Model, PlacedShape};

/// Radius of the sphere that stands for a payload (the scanner) in collision checks, m.
pub const PAYLOAD_RADIUS_M: f64 = 0.03;
/// User-data bit marking a payload collider.
const PAYLOAD_FLAG: u128 = 1 << 32;

/// The simulated world. Build it with [`SimWorld::new`], place the robot with
/// [`SimWorld::set_configuration`], then call [`SimWorld::step`] once per physics step.
pub struct SimWorld {
    model: Model,
    settings: SimSettings,
    physics: PhysicsWorld,
    robot: RobotHandles,
    ground: ColliderHandle,
    vehicle: Vec<ColliderHandle>,
    ee_frame: usize,
    commands: Vec<JointCommand>,
    /// The drives' torque and velocity limits.
    actuators: Actuators,
    /// Feed-forward torque actually applied in the last step (after the clamp), N m.
    tau_ff_applied_nm: Vec<f64>,
    /// Bound of each joint's PD motor in the last step, N m (what the feed-forward, the ankle
    /// linkage and the velocity limit left of the drive's peak).
    pd_bound_nm: Vec<f64>,
    base_force_n: Vector3<f64>,
    t_s: f64,
    state: SimState,
}

impl SimWorld {
    /// Builds the world: ground with the settings' friction and the robot of `model` (one rigid body
    /// per model body with its inertia and collision primitives, multibody revolute joints with
    /// position limits, self-contacts off, `can_sleep(false)`, armature and damping from the
    /// settings) and its drives' limits from the settings' actuator profile. The robot starts at
    /// the neutral configuration one metre up; call [`SimWorld::set_configuration`] before
    /// stepping.
    pub fn new(model: &Model, settings: &SimSettings) -> Result<SimWorld, Error> {
        settings.validate()?;
        let actuators = Actuators::new(model, settings.actuators)?;
        let ee_frame = model.frame_id(&settings.end_effector_frame)?;
        let mut physics = PhysicsWorld {
            gravity: to_glam(&settings.gravity_mps2),
            ..Default::default()
        };
        let p = &mut physics.integration_parameters;
        p.dt = settings.dt_s;
        p.num_solver_iterations = settings.substeps;
        p.length_unit = 1.0;
        p.normalized_allowed_linear_error = settings.allowed_penetration_m;
        // Fresh contact points every step: the contact wrench and CoP must not be stale.
        p.contact_recycling = false;
        let ground = insert_ground(&mut physics.colliders, settings.ground_friction);
        let mut q0 = robot::neutral(model);
        q0[2] = 1.0;
        let robot = build_robot(
            model,
            settings,
            q0.as_slice(),
            &mut physics.bodies,
            &mut physics.colliders,
            &mut physics.multibody_joints,
        )?;
        for &h in &robot.bodies {
            physics.bodies[h].recompute_mass_properties_from_colliders(&physics.colliders);
        }
        let n = model.n_joints();
        let mut world = SimWorld {
            model: model.clone(),
            settings: settings.clone(),
            physics,
            robot,
            ground,
            vehicle: Vec::new(),
            ee_frame,
            commands: vec![JointCommand::default(); n],
            actuators,
            tau_ff_applied_nm: vec![0.0; n],
            pd_bound_nm: vec![0.0; n],
            base_force_n: Vector3::zeros(),
            t_s: 0.0,
            state: empty_state(model),
        };
        world.set_configuration(q0.as_slice(), &vec![0.0; model.nv])?;
        Ok(world)
    }

    /// The model the robot was built from.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The settings in force.
    pub fn settings(&self) -> &SimSettings {
        &self.settings
    }

    /// Total mass of the robot as Rapier sees it (links plus payloads), kg.
    pub fn robot_mass_kg(&self) -> f64 {
        self.robot
            .bodies
            .iter()
            .map(|&h| self.physics.bodies[h].mass())
            .sum()
    }

    /// Centre of mass of the robot (links plus payloads) as Rapier sees it, world, m.
    pub fn robot_center_of_mass(&self) -> Vector3<f64> {
        let mut sum = Vector3::zeros();
        let mut m = 0.0;
        for &h in &self.robot.bodies {
            let rb = &self.physics.bodies[h];
            sum += from_glam(rb.center_of_mass()) * rb.mass();
            m += rb.mass();
        }
        sum / m
    }

    /// Adds the vehicle body as fixed colliders (world poses). Contacts between them and the robot
    /// are reported in [`SimState::vehicle_contacts`]; shape indices continue across calls.
    pub fn add_vehicle(&mut self, shapes: &[PlacedShape]) -> Result<(), Error> {
        for (k, s) in shapes.iter().enumerate() {
            let index = self.vehicle.len();
            let (builder, fix) =
                shape_builder(&s.geometry).map_err(|msg| Error::VehicleShape { index: k, msg })?;
            let col = builder
                .position(pose_to_glam(&(s.pose * fix)))
                .friction(self.settings.vehicle_friction)
                .friction_combine_rule(CoefficientCombineRule::Min)
                .restitution(0.0)
                .user_data(VEHICLE_TAG | index as u128)
                .collision_groups(InteractionGroups::new(
                    VEHICLE_GROUP,
                    Group::ALL,
                    InteractionTestMode::And,
                ))
                .build();
            self.vehicle.push(self.physics.colliders.insert(col));
        }
        Ok(())
    }

    /// Attaches a payload (the scanner) to the body carrying `frame`: a point-like mass of
    /// `mass_kg` at `offset_in_frame_m` (in `frame` coordinates), with a sphere of
    /// [`PAYLOAD_RADIUS_M`] for collision checks against the vehicle. Note that the controller's
    /// `robot::Model` does not know about it.
    pub fn attach_payload(
        &mut self,
        frame: &str,
        mass_kg: f64,
        offset_in_frame_m: Vector3<f64>,
    ) -> Result<(), Error> {
        if !(mass_kg.is_finite() && mass_kg > 0.0) {
            return Err(Error::InvalidSetting {
                name: "payload mass_kg",
                value: mass_kg,
                reason: "must be finite and > 0",
            });
        }
        if !offset_in_frame_m.iter().all(|x| x.is_finite()) {
            return Err(Error::NotFinite {
                what: "payload offset",
            });
        }
        let f = &self.model.frames[self.model.frame_id(frame)?];
        let body = f.body;
        let p = self.rb_from_body(body)
            * f.body_from_frame
            * robot::math::Point3::from(offset_in_frame_m);
        let col = ColliderBuilder::ball(PAYLOAD_RADIUS_M)
            .translation(to_glam(&p.coords))
            .mass(mass_kg)
            .friction(self.settings.ground_friction)
            .friction_combine_rule(CoefficientCombineRule::Min)
            .user_data(ROBOT_TAG | PAYLOAD_FLAG | body as u128)
            .collision_groups(robot_groups(crate::robot_builder::ROBOT_GROUP))
            .build();
        let h = self.robot.bodies[body];
        let c = self
            .physics
            .colliders
            .insert_with_parent(col, h, &mut self.physics.bodies);
        self.robot.colliders[body].push(c);
        self.physics.bodies[h].recompute_mass_properties_from_colliders(&self.physics.colliders);
        Ok(())
    }

    /// Sets the robot's configuration `q` (size `nq`, robot convention) and velocity `v` (size
    /// `nv`, base velocities in the base frame). Joint angles outside their limits are kept as
    /// given (the limit rows push them back). Clears the simulated contact history's effect on the
    /// reported state (the next [`SimWorld::state`] shows no contact until a step ran).
    pub fn set_configuration(&mut self, q: &[f64], v: &[f64]) -> Result<(), Error> {
        check_len("q", q.len(), self.model.nq)?;
        check_len("v", v.len(), self.model.nv)?;
        if !q.iter().chain(v).all(|x| x.is_finite()) {
            return Err(Error::NotFinite { what: "q or v" });
        }
        let base = robot::kinematics::base_pose(q);
        let root = self.robot.bodies[0];
        self.physics.bodies[root]
            .set_position(pose_to_glam(&(base * self.robot.base_from_root_rb)), true);
        let bodies = &mut self.physics.bodies;
        let mb = self
            .physics
            .multibody_joints
            .get_multibody_mut(self.robot.multibody)
            .expect("robot multibody exists");
        let mut disp = vec![0.0; mb.ndofs()];
        for (k, j) in self.model.joints.iter().enumerate() {
            let cur = mb
                .link(self.robot.link_ids[k])
                .expect("link")
                .joint()
                .coords()[3];
            disp[self.robot.dofs[k]] = q[j.idx_q] - cur;
        }
        mb.apply_displacements(&disp);
        mb.forward_kinematics(bodies, true);
        mb.update_rigid_bodies(bodies, true);
        // Root DoFs: world-frame velocity of the root body's centre of mass, world angular velocity.
        let r = base.rotation;
        let w_world = r * Vector3::new(v[3], v[4], v[5]);
        let com = from_glam(bodies[root].center_of_mass());
        let v_origin = r * Vector3::new(v[0], v[1], v[2]);
        let v_com = v_origin + w_world.cross(&(com - base.translation.vector));
        let mut gv = mb.generalized_velocity_mut();
        for i in 0..3 {
            gv[i] = v_com[i];
            gv[3 + i] = w_world[i];
        }
        for (k, j) in self.model.joints.iter().enumerate() {
            gv[self.robot.dofs[k]] = v[j.idx_v];
        }
        self.tau_ff_applied_nm.fill(0.0);
        self.pd_bound_nm.fill(0.0);
        self.state = self.measure(false);
        Ok(())
    }

    /// Sets a constant force on the base body's centre of mass, world frame, N (a push). It stays
    /// until set again (to zero to release).
    pub fn set_base_force(&mut self, force_in_world_n: Vector3<f64>) -> Result<(), Error> {
        if !force_in_world_n.iter().all(|x| x.is_finite()) {
            return Err(Error::NotFinite { what: "base force" });
        }
        self.base_force_n = force_in_world_n;
        Ok(())
    }

    /// Advances one physics step of `dt_s` under `commands` (one per model joint, model order).
    ///
    /// Each joint gets its feed-forward torque, clamped into its drive's limits
    /// ([`Actuators::clamp_torques`]: the peak torque, and each ankle linkage's shared budget), as
    /// an equal and opposite pair of torques on its child and parent link, plus Rapier's implicit
    /// (backward-Euler) ForceBased PD motor `kp (q_ref - q) + kd (qd_ref - qd)` whose bound is what
    /// the feed-forward leaves of the limit (`peak - |tau_ff|`; an ankle pair splits what is left
    /// of its budget evenly), so that the total never exceeds what the drives give. A joint at or
    /// past its velocity limit gets no torque that would speed it further: a feed-forward in the
    /// direction of motion is dropped, and so is the motor when its torque at the state measured
    /// before the step pushes that way. With `kp = kd = 0` the motor axis is removed (pure
    /// torque).
    pub fn step(&mut self, commands: &[JointCommand]) -> Result<&SimState, Error> {
        check_len("commands", commands.len(), self.model.n_joints())?;
        for c in commands {
            let ok = [
                c.tau_ff_nm,
                c.q_ref_rad,
                c.qd_ref_radps,
                c.kp_nm_per_rad,
                c.kd_nm_s_per_rad,
            ]
            .iter()
            .all(|x| x.is_finite());
            if !ok {
                return Err(Error::NotFinite {
                    what: "joint command",
                });
            }
            if c.kp_nm_per_rad < 0.0 || c.kd_nm_s_per_rad < 0.0 {
                return Err(Error::InvalidSetting {
                    name: "kp/kd",
                    value: c.kp_nm_per_rad.min(c.kd_nm_s_per_rad),
                    reason: "gains must be >= 0",
                });
            }
        }
        self.commands.copy_from_slice(commands);
        for &h in &self.robot.bodies {
            let rb = &mut self.physics.bodies[h];
            rb.reset_torques(false);
            rb.reset_forces(false);
        }
        self.drive_limits(commands);
        // Feed-forward torques as child/parent pairs; motors for the PD part.
        for (k, j) in self.model.joints.iter().enumerate() {
            let c = &commands[k];
            let ff = self.tau_ff_applied_nm[k];
            let child = self.robot.bodies[j.body];
            let parent = self.robot.bodies[self.model.bodies[j.body].parent.expect("parent")];
            let axis = rot_from_glam(*self.physics.bodies[child].rotation()) * j.axis.into_inner();
            let t = to_glam(&(axis * ff));
            self.physics.bodies[child].add_torque(t, false);
            self.physics.bodies[parent].add_torque(-t, false);
            let (mb, link_id) = self
                .physics
                .multibody_joints
                .get_mut(self.robot.joints[k])
                .expect("joint exists");
            let data = &mut mb.link_mut(link_id).expect("link").joint.data;
            if c.kp_nm_per_rad > 0.0 || c.kd_nm_s_per_rad > 0.0 {
                data.set_motor_model(JointAxis::AngX, MotorModel::ForceBased)
                    .set_motor(
                        JointAxis::AngX,
                        c.q_ref_rad,
                        c.qd_ref_radps,
                        c.kp_nm_per_rad,
                        c.kd_nm_s_per_rad,
                    )
                    .set_motor_max_force(JointAxis::AngX, self.pd_bound_nm[k]);
            } else {
                data.motor_axes.remove(JointAxesMask::ANG_X);
            }
        }
        if self.base_force_n != Vector3::zeros() {
            let f = to_glam(&self.base_force_n);
            self.physics.bodies[self.robot.bodies[0]].add_force(f, false);
        }
        self.physics.step();
        self.t_s += self.settings.dt_s;
        self.state = self.measure(true);
        Ok(&self.state)
    }

    /// Fills the feed-forward torques and the PD motors' bounds of the next step from
    /// `commands` and the drives' limits (see [`SimWorld::step`]).
    fn drive_limits(&mut self, commands: &[JointCommand]) {
        let act = &self.actuators;
        for (ff, c) in self.tau_ff_applied_nm.iter_mut().zip(commands) {
            *ff = c.tau_ff_nm;
        }
        act.clamp_torques(&mut self.tau_ff_applied_nm);
        for (k, bound) in self.pd_bound_nm.iter_mut().enumerate() {
            *bound = (act.peak_torque_nm[k] - self.tau_ff_applied_nm[k].abs()).max(0.0);
        }
        for a in &act.ankles {
            let (p, r) = (a.pitch_joint, a.roll_joint);
            let used = self.tau_ff_applied_nm[p].abs() + self.tau_ff_applied_nm[r].abs();
            let each = (0.5 * (2.0 * a.motor_peak_nm - used)).max(0.0);
            self.pd_bound_nm[p] = self.pd_bound_nm[p].min(each);
            self.pd_bound_nm[r] = self.pd_bound_nm[r].min(each);
        }
        let (q, v) = (&self.state.q, &self.state.v);
        for (k, j) in self.model.joints.iter().enumerate() {
            let qd = v[j.idx_v];
            if qd.abs() < act.velocity_radps[k] {
                continue;
            }
            let ff = &mut self.tau_ff_applied_nm[k];
            if *ff * qd > 0.0 {
                *ff = 0.0;
            }
            let c = &commands[k];
            let pd = c.kp_nm_per_rad * (c.q_ref_rad - q[j.idx_q])
                + c.kd_nm_s_per_rad * (c.qd_ref_radps - qd);
            if pd * qd > 0.0 {
                self.pd_bound_nm[k] = 0.0;
            }
        }
    }

    /// The state measured after the last step (or after the last `set_configuration`).
    pub fn state(&self) -> &SimState {
        &self.state
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.t_s
    }

    /// Pose of model body `i`'s frame in its rigid body's frame.
    fn rb_from_body(&self, i: usize) -> Isometry3<f64> {
        if i == 0 {
            self.robot.base_from_root_rb.inverse()
        } else {
            Isometry3::identity()
        }
    }

    /// World pose of model body `i`.
    fn world_from_body(&self, i: usize) -> Isometry3<f64> {
        pose_from_glam(self.physics.bodies[self.robot.bodies[i]].position()) * self.rb_from_body(i)
    }

    fn multibody(&self) -> &Multibody {
        self.physics
            .multibody_joints
            .get_multibody(self.robot.multibody)
            .expect("robot multibody exists")
    }

    /// Reads every sensor. `with_contacts = false` reports no contact (before the first step the
    /// narrow phase holds no impulses of this configuration).
    fn measure(&self, with_contacts: bool) -> SimState {
        let model = &self.model;
        let bodies = &self.physics.bodies;
        let mb = self.multibody();
        let root = &bodies[self.robot.bodies[0]];
        let base = self.world_from_body(0);
        let mut q = DVector::zeros(model.nq);
        robot::configuration::set_base_pose(q.as_mut_slice(), &base);
        let gv = mb.generalized_velocity();
        let w_world = Vector3::new(gv[3], gv[4], gv[5]);
        let v_com = Vector3::new(gv[0], gv[1], gv[2]);
        let com = from_glam(root.center_of_mass());
        let v_origin = v_com + w_world.cross(&(base.translation.vector - com));
        let rinv = base.rotation.inverse();
        let vb = rinv * v_origin;
        let wb = rinv * w_world;
        let mut v = DVector::zeros(model.nv);
        for i in 0..3 {
            v[i] = vb[i];
            v[3 + i] = wb[i];
        }
        let n = model.n_joints();
        let mut tau = DVector::zeros(n);
        let mut tau_pd = DVector::zeros(n);
        for (k, j) in model.joints.iter().enumerate() {
            let qk = mb
                .link(self.robot.link_ids[k])
                .expect("link")
                .joint()
                .coords()[3];
            let vk = gv[self.robot.dofs[k]];
            q[j.idx_q] = qk;
            v[j.idx_v] = vk;
            let c = &self.commands[k];
            let ff = self.tau_ff_applied_nm[k];
            let bound = self.pd_bound_nm[k];
            let pd = if c.kp_nm_per_rad > 0.0 || c.kd_nm_s_per_rad > 0.0 {
                (c.kp_nm_per_rad * (c.q_ref_rad - qk) + c.kd_nm_s_per_rad * (c.qd_ref_radps - vk))
                    .clamp(-bound, bound)
            } else {
                0.0
            };
            tau_pd[k] = pd;
            tau[k] = ff + pd;
        }
        let frame_pose = |frame: usize| -> Isometry3<f64> {
            let f = &model.frames[frame];
            self.world_from_body(f.body) * f.body_from_frame
        };
        let feet = [0, 1].map(|i| {
            let foot = &self.robot.feet[i];
            let sole = frame_pose(foot.sole_frame);
            if with_contacts {
                self.foot_contact(foot.collider, sole)
            } else {
                no_contact(sole)
            }
        });
        let vehicle_contacts = if with_contacts {
            self.vehicle_contacts()
        } else {
            Vec::new()
        };
        SimState {
            t_s: self.t_s,
            q,
            v,
            tau_applied_nm: tau,
            tau_pd_nm: tau_pd,
            feet,
            world_from_end_effector: frame_pose(self.ee_frame),
            vehicle_contacts,
            shanks_in_contact: with_contacts && self.shanks_in_contact(),
        }
    }

    /// Ground contact wrench of one foot from the last step's contact impulses / dt.
    fn foot_contact(&self, foot: ColliderHandle, world_from_sole: Isometry3<f64>) -> FootContact {
        let Some(pair) = self.physics.narrow_phase.contact_pair(foot, self.ground) else {
            return no_contact(world_from_sole);
        };
        let foot_is_1 = pair.collider1 == foot;
        let foot_col = &self.physics.colliders[foot];
        let inv_dt = 1.0 / self.settings.dt_s;
        let s = world_from_sole.translation.vector;
        let mut wrench = Vector6::zeros();
        let mut cop_sum = Vector3::zeros();
        let mut normal_sum = 0.0;
        let mut n_points = 0;
        for m in pair.solver_manifolds() {
            // The manifold normal points from collider 1 to collider 2: the normal impulse acts on
            // collider 1 along -n, the friction impulse (as Rapier reports it) along +tangent.
            let n = from_glam(m.data.normal);
            let sign = if foot_is_1 { -1.0 } else { 1.0 };
            for p in &m.points {
                let imp = p.data.impulse;
                let tangent = tangent_impulse_in_world(&n, &p.data);
                if imp <= 0.0 && tangent == Vector3::zeros() {
                    continue;
                }
                let local = if foot_is_1 { p.local_p1 } else { p.local_p2 };
                let point = from_glam(foot_col.position().transform_point(local));
                let f = (n * imp - tangent) * (sign * inv_dt);
                let r = point - s;
                let mom = r.cross(&f);
                for i in 0..3 {
                    wrench[i] += f[i];
                    wrench[3 + i] += mom[i];
                }
                cop_sum += point * imp;
                normal_sum += imp;
                n_points += 1;
            }
        }
        let normal_force_n = normal_sum * inv_dt;
        FootContact {
            in_contact: normal_force_n > self.settings.contact_threshold_n,
            wrench_in_world: wrench,
            cop_in_world: (normal_sum > 0.0).then(|| cop_sum / normal_sum),
            world_from_sole,
            n_points,
        }
    }

    /// Whether the left and right lower legs (knee, ankle and foot bodies) touched in the last
    /// step (the one robot self-contact that is simulated; a swing foot striking the stance leg).
    /// After [`SimWorld::set_configuration`] moves the robot onto an overlap, Rapier's broad phase
    /// reports the new pair one step late.
    pub fn shanks_in_contact(&self) -> bool {
        self.robot.left_shank_colliders.iter().any(|&c| {
            self.physics.narrow_phase.contact_pairs_with(c).any(|pair| {
                let other = if pair.collider1 == c {
                    pair.collider2
                } else {
                    pair.collider1
                };
                let right = self
                    .physics
                    .colliders
                    .get(other)
                    .is_some_and(|o| o.collision_groups().memberships == RIGHT_SHANK_GROUP);
                right
                    && pair
                        .find_deepest_contact()
                        .is_some_and(|(_, p)| p.dist <= 0.0)
            })
        })
    }

    /// Robot-vehicle contacts of the last step.
    fn vehicle_contacts(&self) -> Vec<VehicleContact> {
        let mut out = Vec::new();
        let inv_dt = 1.0 / self.settings.dt_s;
        for &vh in &self.vehicle {
            for pair in self.physics.narrow_phase.contact_pairs_with(vh) {
                let other = if pair.collider1 == vh {
                    pair.collider2
                } else {
                    pair.collider1
                };
                let Some(col) = self.physics.colliders.get(other) else {
                    continue;
                };
                let ud = col.user_data;
                if ud & TAG_MASK != ROBOT_TAG {
                    continue;
                }
                let Some((_, c)) = pair.find_deepest_contact() else {
                    continue;
                };
                let force = pair.total_impulse_magnitude() * inv_dt;
                // Speculative contacts within the prediction distance are not collisions.
                if c.dist > 0.0 && force <= 0.0 {
                    continue;
                }
                let local = if pair.collider1 == other {
                    c.local_p1
                } else {
                    c.local_p2
                };
                let body = (ud & 0xffff_ffff) as usize;
                let vud = self.physics.colliders[vh].user_data;
                out.push(VehicleContact {
                    body,
                    body_name: self.model.bodies[body].name.clone(),
                    payload: ud & PAYLOAD_FLAG != 0,
                    vehicle_shape: (vud & 0xffff_ffff) as usize,
                    point_in_world: from_glam(col.position().transform_point(local)),
                    penetration_m: -c.dist,
                    normal_force_n: force,
                });
            }
        }
        out
    }
}

/// The friction impulse of one contact point, world axes. Rapier stores the whole-step tangent
/// impulse as components in a tangent basis it does not expose, together with the last substep's
/// impulse both as components and as a world vector; the basis follows from the latter pair.
fn tangent_impulse_in_world(
    n: &Vector3<f64>,
    d: &rapier3d_f64::geometry::ContactData,
) -> Vector3<f64> {
    let total = Vector2::new(d.tangent_impulse[0], d.tangent_impulse[1]);
    let last = Vector2::new(
        d.warmstart_tangent_impulse[0],
        d.warmstart_tangent_impulse[1],
    );
    let w = from_glam(d.warmstart_tangent_world);
    let l2 = last.norm_squared();
    if l2 == 0.0 {
        return Vector3::zeros();
    }
    // In the tangent plane, with i = (n x): w = (a + i b) t1, total = (A + i B) t1.
    let cr = (total.x * last.x + total.y * last.y) / l2;
    let ci = (total.y * last.x - total.x * last.y) / l2;
    w * cr + n.cross(&w) * ci
}

fn no_contact(world_from_sole: Isometry3<f64>) -> FootContact {
    FootContact {
        in_contact: false,
        wrench_in_world: Vector6::zeros(),
        cop_in_world: None,
        world_from_sole,
        n_points: 0,
    }
}

fn empty_state(model: &Model) -> SimState {
    SimState {
        t_s: 0.0,
        q: robot::neutral(model),
        v: DVector::zeros(model.nv),
        tau_applied_nm: DVector::zeros(model.n_joints()),
        tau_pd_nm: DVector::zeros(model.n_joints()),
        feet: [
            no_contact(Isometry3::identity()),
            no_contact(Isometry3::identity()),
        ],
        world_from_end_effector: Isometry3::identity(),
        vehicle_contacts: Vec::new(),
        shanks_in_contact: false,
    }
}

fn check_len(what: &'static str, got: usize, expected: usize) -> Result<(), Error> {
    if got == expected {
        Ok(())
    } else {
        Err(Error::DimensionMismatch {
            what,
            expected,
            got,
        })
    }
}
