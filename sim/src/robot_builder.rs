//! Builds the robot in Rapier from [`robot::Model`]: one dynamic rigid body per model body with its
//! inertia, its collision primitives as colliders, and one multibody revolute joint per model joint
//! (reduced coordinates, floating base as the dynamic root).

use crate::convert::{mat3_to_glam, pose_to_glam, to_glam};
use crate::error::Error;
use crate::handles::{FootHandles, RobotHandles};
use crate::settings::SimSettings;
use rapier3d_f64::prelude::*;
use robot::math::{Isometry3, UnitQuaternion, Vector3};
use robot::{Data, Geometry, Model};

/// Collider user data marking a robot collider: `ROBOT_TAG | body index`.
pub(crate) const ROBOT_TAG: u128 = 1 << 64;
/// Collider user data marking the ground.
pub(crate) const GROUND_TAG: u128 = 2 << 64;
/// Collider user data marking a vehicle collider: `VEHICLE_TAG | shape index`.
pub(crate) const VEHICLE_TAG: u128 = 3 << 64;
/// Mask of the tag bits.
pub(crate) const TAG_MASK: u128 = !((1u128 << 64) - 1);

/// Collision group of the ground.
pub(crate) const GROUND_GROUP: Group = Group::GROUP_1;
/// Collision group of the vehicle body.
pub(crate) const VEHICLE_GROUP: Group = Group::GROUP_2;
/// Collision group of robot colliders that touch only the world (torso, arms, thighs, payload).
pub(crate) const ROBOT_GROUP: Group = Group::GROUP_3;
/// Collision group of the left lower leg (knee, ankle, foot).
pub(crate) const LEFT_SHANK_GROUP: Group = Group::GROUP_4;
/// Collision group of the right lower leg.
pub(crate) const RIGHT_SHANK_GROUP: Group = Group::GROUP_5;

/// Interaction groups of a robot collider: the lower legs may also touch each other (the one
/// self-contact that matters when walking: a swing foot hitting the stance leg); every other
/// self-contact is off.
pub(crate) fn robot_groups(group: Group) -> InteractionGroups {
    let world = GROUND_GROUP | VEHICLE_GROUP;
    let filter = if group == LEFT_SHANK_GROUP {
        world | RIGHT_SHANK_GROUP
    } else if group == RIGHT_SHANK_GROUP {
        world | LEFT_SHANK_GROUP
    } else {
        world
    };
    InteractionGroups::new(group, filter, InteractionTestMode::And)
}

/// Group of model body `i`: the last three bodies (knee, ankle pitch, ankle roll) on the path to
/// each sole are the shanks.
pub(crate) fn body_group(model: &Model, i: usize) -> Group {
    for (sole, group) in [("l_sole", LEFT_SHANK_GROUP), ("r_sole", RIGHT_SHANK_GROUP)] {
        if let Ok(f) = model.frame_id(sole) {
            let path = &model.support[model.frames[f].body];
            if path.len() > 3 && path[path.len() - 3..].contains(&i) {
                return group;
            }
        }
    }
    ROBOT_GROUP
}

/// Rapier collider builder for a model geometry, with the pose correction Rapier's shape needs
/// (Rapier's cylinder is along y, ours along z).
pub(crate) fn shape_builder(
    geometry: &Geometry,
) -> Result<(ColliderBuilder, Isometry3<f64>), String> {
    let id = Isometry3::identity();
    Ok(match geometry {
        Geometry::Box { half_extents: h } => (ColliderBuilder::cuboid(h.x, h.y, h.z), id),
        Geometry::Sphere { radius } => (ColliderBuilder::ball(*radius), id),
        Geometry::Capsule {
            radius,
            half_length,
        } => (ColliderBuilder::capsule_z(*half_length, *radius), id),
        Geometry::Cylinder {
            radius,
            half_length,
        } => (
            ColliderBuilder::cylinder(*half_length, *radius),
            Isometry3::from_parts(
                Default::default(),
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
            ),
        ),
        Geometry::TriMesh {
            vertices,
            triangles,
        } => {
            let v = vertices
                .iter()
                .map(|p| Vector::new(p[0], p[1], p[2]))
                .collect();
            (
                ColliderBuilder::trimesh(v, triangles.clone()).map_err(|e| e.to_string())?,
                id,
            )
        }
    })
}

/// Rotation whose x axis is `axis` (Rapier's revolute multibody joints turn about their frame's x).
fn frame_with_x_along(axis: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::x(), axis).unwrap_or_else(|| {
        // Antiparallel: half a turn about z.
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    })
}

/// The pose of body `i`'s rigid body in the body's frame: the root's rigid body sits at the
/// base's centre of mass (`base_from_root_rb`), the others at their body frames.
fn rb_from_body(i: usize, base_from_root_rb: &Isometry3<f64>) -> Isometry3<f64> {
    if i == 0 {
        base_from_root_rb.inverse()
    } else {
        Isometry3::identity()
    }
}

/// Inserts each body of `model` as a rigid body posed by `data`'s forward kinematics, with its
/// mass properties and its collision shapes; returns the body handles and each body's colliders.
fn insert_links(
    model: &Model,
    settings: &SimSettings,
    data: &Data,
    base_from_root_rb: &Isometry3<f64>,
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
) -> Result<(Vec<RigidBodyHandle>, Vec<Vec<ColliderHandle>>), Error> {
    let rb_from_body = |i: usize| rb_from_body(i, base_from_root_rb);
    let mut body_handles = Vec::with_capacity(model.bodies.len());
    let mut collider_handles = Vec::with_capacity(model.bodies.len());
    for (i, b) in model.bodies.iter().enumerate() {
        let inertia = &b.inertia;
        if inertia.mass_kg.is_nan() || inertia.mass_kg <= 0.0 {
            return Err(Error::Model(format!("body `{}` has no mass", b.name)));
        }
        // Rapier diagonalises the inertia (principal axes + frame) itself.
        let com_in_rb = rb_from_body(i) * robot::math::Point3::from(inertia.com_in_body);
        let mprops = MassProperties::with_inertia_matrix(
            to_glam(&com_in_rb.coords),
            inertia.mass_kg,
            mat3_to_glam(&inertia.inertia_about_com),
        );
        let rb = RigidBodyBuilder::dynamic()
            .pose(pose_to_glam(
                &(data.world_from_body[i] * rb_from_body(i).inverse()),
            ))
            .additional_mass_properties(mprops)
            .can_sleep(false)
            .build();
        let h = bodies.insert(rb);
        let mut hs = Vec::with_capacity(b.collisions.len());
        for c in &b.collisions {
            let (builder, fix) = shape_builder(&c.geometry)
                .map_err(|msg| Error::Model(format!("collision of `{}`: {msg}", c.link)))?;
            let col = builder
                .position(pose_to_glam(&(rb_from_body(i) * c.body_from_shape * fix)))
                .density(0.0)
                .friction(settings.ground_friction)
                .friction_combine_rule(CoefficientCombineRule::Min)
                .restitution(0.0)
                .user_data(ROBOT_TAG | i as u128)
                .collision_groups(robot_groups(body_group(model, i)))
                .build();
            hs.push(colliders.insert_with_parent(col, h, bodies));
        }
        body_handles.push(h);
        collider_handles.push(hs);
    }
    Ok((body_handles, collider_handles))
}

/// Joins the rigid bodies by each joint of `model` as a revolute multibody joint (limits from the
/// model, no motor until the first command); returns the joint handles in the model's order.
fn insert_joints(
    model: &Model,
    base_from_root_rb: &Isometry3<f64>,
    body_handles: &[RigidBodyHandle],
    multibodies: &mut MultibodyJointSet,
) -> Result<Vec<MultibodyJointHandle>, Error> {
    let rb_from_body = |i: usize| rb_from_body(i, base_from_root_rb);
    let mut joint_handles = Vec::with_capacity(model.joints.len());
    for j in &model.joints {
        let child = &model.bodies[j.body];
        let parent = child
            .parent
            .ok_or_else(|| Error::Model(format!("joint `{}` moves the root", j.name)))?;
        let a = frame_with_x_along(&j.axis);
        let frame1 = rb_from_body(parent) * child.parent_from_joint * a;
        let frame2 = Isometry3::from_parts(Default::default(), a);
        let mut builder = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
            .local_frame1(pose_to_glam(&frame1))
            .local_frame2(pose_to_glam(&frame2))
            .contacts_enabled(false)
            .motor_model(JointAxis::AngX, MotorModel::ForceBased);
        if j.lower_rad.is_finite() && j.upper_rad.is_finite() {
            builder = builder.limits(JointAxis::AngX, [j.lower_rad, j.upper_rad]);
        }
        let mut joint = builder.build();
        // No motor until the first command arrives.
        joint.motor_axes.remove(JointAxesMask::ANG_X);
        let h = multibodies
            .insert(body_handles[parent], body_handles[j.body], joint, true)
            .ok_or_else(|| Error::Multibody(j.name.clone()))?;
        joint_handles.push(h);
    }
    Ok(joint_handles)
}

/// Inserts the robot of `model` into the sets, posed at `q` (size `nq`).
pub(crate) fn build_robot(
    model: &Model,
    settings: &SimSettings,
    q: &[f64],
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
    multibodies: &mut MultibodyJointSet,
) -> Result<RobotHandles, Error> {
    let mut data = Data::new(model);
    robot::forward_kinematics(model, &mut data, q)?;
    // Rapier integrates the free root joint's translation with the velocity its dynamics treat as
    // the root's centre-of-mass velocity, so a root whose frame origin is not its centre of mass
    // does not conserve momentum while turning. The root rigid body's frame is therefore the
    // model base frame moved to the base's centre of mass (axes unchanged).
    let root_com = model.bodies[0].inertia.com_in_body;
    let base_from_root_rb = Isometry3::translation(root_com.x, root_com.y, root_com.z);
    let (body_handles, collider_handles) = insert_links(
        model,
        settings,
        &data,
        &base_from_root_rb,
        bodies,
        colliders,
    )?;
    let joint_handles = insert_joints(model, &base_from_root_rb, &body_handles, multibodies)?;
    // DoF layout, damping, armature, self-contacts.
    let root = *multibodies
        .rigid_body_link(body_handles[0])
        .ok_or_else(|| Error::Model("the root body is not in a multibody".into()))?;
    let mb = multibodies
        .get_multibody_mut(root.multibody)
        .ok_or_else(|| Error::Model("multibody vanished".into()))?;
    mb.forward_kinematics(bodies, true);
    // Self-contacts on, filtered by collision groups to shank-shank pairs.
    mb.set_self_contacts_enabled(true);
    if mb.ndofs() != model.nv {
        return Err(Error::Model(format!(
            "the multibody has {} DoFs, the model {}",
            mb.ndofs(),
            model.nv
        )));
    }
    let mut dofs = Vec::with_capacity(model.joints.len());
    let mut link_ids = Vec::with_capacity(model.joints.len());
    for j in &model.joints {
        let link = multibodies
            .rigid_body_link(body_handles[j.body])
            .ok_or_else(|| Error::Model(format!("body of `{}` not linked", j.name)))?;
        link_ids.push(link.id);
        let mb = multibodies
            .get_multibody(root.multibody)
            .ok_or_else(|| Error::Model("multibody vanished".into()))?;
        dofs.push(mb.link(link.id).expect("link exists").assembly_id());
    }
    let mb = multibodies
        .get_multibody_mut(root.multibody)
        .expect("multibody exists");
    // Overwrite Rapier's default 0.1 damping (also on the free base's angular DoFs).
    mb.damping_mut().fill(0.0);
    mb.armature_mut().fill(0.0);
    for &d in &dofs {
        mb.damping_mut()[d] = settings.joint_damping_nm_s_per_rad;
        mb.armature_mut()[d] = settings.armature_kg_m2;
    }
    let feet = [
        foot_handles(model, "l_sole", &collider_handles)?,
        foot_handles(model, "r_sole", &collider_handles)?,
    ];
    let left_shank_colliders = (0..model.bodies.len())
        .filter(|&i| body_group(model, i) == LEFT_SHANK_GROUP)
        .flat_map(|i| collider_handles[i].iter().copied())
        .collect();
    Ok(RobotHandles {
        left_shank_colliders,
        base_from_root_rb,
        multibody: root.multibody,
        bodies: body_handles,
        colliders: collider_handles,
        joints: joint_handles,
        link_ids,
        dofs,
        feet,
    })
}

/// The sole frame, its body and the box collider of that body.
fn foot_handles(
    model: &Model,
    sole: &str,
    colliders: &[Vec<ColliderHandle>],
) -> Result<FootHandles, Error> {
    let frame = model.frame_id(sole)?;
    let body = model.frames[frame].body;
    let k = model.bodies[body]
        .collisions
        .iter()
        .position(|c| matches!(c.geometry, Geometry::Box { .. }))
        .ok_or_else(|| Error::Model(format!("no foot box on the body of `{sole}`")))?;
    Ok(FootHandles {
        sole_frame: frame,
        collider: colliders[body][k],
    })
}
