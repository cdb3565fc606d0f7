//! The walking controller's planning between ticks: the swing foot's foothold, the goal's
//! velocity command, the gait timings, the standing CoM reference and the MPC tick.

use super::*;

/// The MPC's state `x[0]`: orientation (roll, pitch, the unwrapped heading `yaw_state_rad`),
/// CoM position, the rigid body's angular momentum `h_body`, CoM velocity.
fn initial_state(kin: &Kinematics, yaw_state_rad: f64, h_body: &Vector3<f64>) -> [f64; NX] {
    let mut x0 = [0.0; NX];
    x0[layout::THETA] = kin.roll;
    x0[layout::THETA + 1] = kin.pitch;
    x0[layout::THETA + 2] = yaw_state_rad;
    for i in 0..3 {
        x0[layout::POS + i] = kin.com[i];
        x0[layout::H + i] = h_body[i];
        x0[layout::VEL + i] = kin.com_vel[i];
    }
    x0
}

/// What every MPC node's reference starts from ([`WalkingController::mpc_nodes`]).
struct NodeReference {
    com_z_ref_m: f64,
    yaw_ref_rad: f64,
    yaw_state_rad: f64,
    stepping: bool,
    com_in_base_m: Vector2<f64>,
    inertia_world: robot::math::Matrix3<f64>,
}

impl WalkingController {
    /// Foothold for the swing `s` given the state at `t_s`.
    pub(super) fn foothold_for(
        &self,
        s: &SwingPhase,
        t_s: f64,
        kin: &Kinematics,
        immediate: bool,
    ) -> (Vector3<f64>, f64) {
        if let GoalMode::Stepping { plan, .. } = &self.mode
            && let Some(st) = plan.get(s.step_index)
        {
            return (
                Vector3::new(st.position_m.x, st.position_m.y, 0.0),
                st.yaw_rad,
            );
        }
        let yaw_ref = self.yaw_ref_rad.unwrap_or(kin.yaw);
        let dt = (s.touchdown_s - t_s).max(0.0);
        let yaw_td = yaw_ref + self.cmd.yaw_rate_radps * dt;
        let v_ref = self
            .cmd
            .linear_in_world(yaw_ref + 0.5 * self.cmd.yaw_rate_radps * dt);
        // The hip at touch-down: advanced by the measured velocity for the coming step (Raibert,
        // HECTOR), by the reference for later ones.
        let v_adv = if immediate {
            Vector3::new(kin.com_vel.x, kin.com_vel.y, 0.0)
        } else {
            v_ref
        };
        let horizon = if immediate { dt.min(0.4) } else { dt };
        let base_td = Vector3::new(kin.com.x, kin.com.y, 0.0) + v_adv * horizon;
        let other = s.foot.other();
        let other_m = if immediate {
            kin.soles[other.index()].translation.vector
        } else {
            base_td
                + rot_z(yaw_td)
                    * Vector3::new(
                        0.0,
                        other.side_sign() * self.foothold.nominal_half_width_m,
                        0.0,
                    )
        };
        let other_yaw = if immediate {
            yaw_of(&kin.soles[other.index()].rotation)
        } else {
            yaw_td
        };
        let v_meas = if immediate {
            Vector3::new(kin.com_vel.x, kin.com_vel.y, 0.0)
        } else {
            v_ref
        };
        let q = FootholdQuery {
            foot: s.foot,
            base_at_touchdown_m: base_td,
            yaw_at_touchdown_rad: yaw_td,
            sole_lead_rad: 0.5 * self.cmd.yaw_rate_radps * self.gait.timing.step_s,
            velocity_ref_mps: v_ref,
            velocity_mps: v_meas,
            step_s: self.gait.timing.step_s,
            com_height_m: kin.com.z,
            other_foot_m: other_m,
            other_foot_yaw_rad: other_yaw,
            ground_z_m: 0.0,
        };
        plan_foothold(&self.foothold, &q)
    }

    /// The hybrid switch (paper section IV): velocity mode far from the goal; near it (within
    /// the switch distance and angle) stop, let the gait come to rest, then single steps onto the
    /// goal; back to velocity mode only if the base ends up beyond twice the switch distance.
    pub(super) fn goal_command(
        &mut self,
        t: f64,
        base: &Pose2,
        goal: &Pose2,
        kin: &Kinematics,
        dt_mpc: f64,
    ) -> VelocityCommand {
        let dist = ((goal.x_m - base.x_m).powi(2) + (goal.y_m - base.y_m).powi(2)).sqrt();
        let dyaw = wrap_angle_rad(goal.yaw_rad - base.yaw_rad).abs();
        let sw_d = self.settings.single_step_switch_distance_m;
        let sw_a = self.settings.single_step_switch_angle_rad;
        if self.mode == GoalMode::Following
            && let Some(follower) = self.route.as_mut()
        {
            // Hand over at the end of the leg, inside the switch distance: the leg's slow
            // arrival has the gait come to rest near the goal.
            let at_end = follower.at_end() && dist < sw_d && dyaw < sw_a;
            if !at_end {
                return follower.command(base, dt_mpc, &self.command_limits);
            }
            // The hand-over: single steps from where the walk comes to rest (or the velocity
            // planner without single-step control).
            self.route = None;
            if !self.settings.single_step_enabled {
                self.mode = GoalMode::Velocity;
                return self.planner.update(base, goal, dt_mpc);
            }
            self.mode = GoalMode::Settling {
                since_s: t,
                rounds: 0,
            };
            return VelocityCommand::default();
        }
        if !self.settings.single_step_enabled {
            return self.planner.update(base, goal, dt_mpc);
        }
        let soles = [0, 1].map(|i| {
            let p = kin.soles[i].translation.vector;
            (Vector2::new(p.x, p.y), yaw_of(&kin.soles[i].rotation))
        });
        let speed = Vector2::new(kin.com_vel.x, kin.com_vel.y).norm();
        match self.mode.clone() {
            GoalMode::Velocity => {
                if dist < sw_d && dyaw < sw_a {
                    self.mode = GoalMode::Settling {
                        since_s: t,
                        rounds: 0,
                    };
                    return VelocityCommand::default();
                }
                self.planner.update(base, goal, dt_mpc)
            }
            GoalMode::Settling { since_s, rounds } => {
                let rested = !self.gait.is_walking(t)
                    && t - since_s >= 0.3
                    && (speed < 0.03 || t - since_s > 2.5);
                let accepted = dist <= self.accept[0] && dyaw <= self.accept[1];
                if !self.gait.is_walking(t) && accepted && rounds == 0 {
                    // Stopped close enough: no steps needed, so no need to wait for the body to
                    // come to rest over its feet either.
                    self.mode = GoalMode::Done;
                } else if rested && let Some(planner) = &self.single_step {
                    let plan = planner.plan(soles, goal);
                    if plan.is_empty() {
                        self.mode = GoalMode::Done;
                    } else {
                        self.gait.timing = self.single_step_timing();
                        self.gait.start_fixed_steps(t, plan[0].foot, plan.len());
                        self.mode = GoalMode::Stepping {
                            plan,
                            rounds: rounds + 1,
                        };
                    }
                }
                VelocityCommand::default()
            }
            GoalMode::Stepping { rounds, .. } => {
                if !self.gait.is_walking(t) {
                    // Close the finished fixed-step walk before the timing changes back (the
                    // schedule would otherwise stretch its steps to the walk's duration).
                    self.gait.request_walk(false, t, Foot::Left);
                    self.gait.timing = self.walk_timing();
                    // Another round if the feet did not land where planned (a slip, a short
                    // step); Leju's routine likewise re-plans from the measured pose.
                    let again = self
                        .single_step
                        .as_ref()
                        .is_some_and(|p| !p.plan(soles, goal).is_empty());
                    let err_feet = self.single_step.as_ref().map_or(0.0, |p| {
                        let b = p.feet.base_from_soles(soles);
                        ((b.x_m - goal.x_m).powi(2) + (b.y_m - goal.y_m).powi(2)).sqrt()
                    });
                    self.mode = if again && rounds < 3 && err_feet > 0.005 {
                        GoalMode::Settling { since_s: t, rounds }
                    } else {
                        GoalMode::Done
                    };
                }
                VelocityCommand::default()
            }
            GoalMode::Following => {
                // The follower was replaced without a new mode: walk on in velocity mode.
                self.mode = GoalMode::Velocity;
                self.planner.update(base, goal, dt_mpc)
            }
            GoalMode::Done => {
                if dist > 2.0 * sw_d || dyaw > 2.0 * sw_a {
                    self.mode = GoalMode::Velocity;
                    return self.planner.update(base, goal, dt_mpc);
                }
                VelocityCommand::default()
            }
        }
    }

    /// The gait timing of the walk.
    pub(super) fn walk_timing(&self) -> GaitTiming {
        GaitTiming {
            step_s: self.settings.step_duration_s,
            swing_s: self.settings.swing_duration_s,
        }
    }

    /// The gait timing of single steps: `single_step_duration_s` per step, the walk's swing
    /// capped to leave 0.1 s of double support.
    pub(super) fn single_step_timing(&self) -> GaitTiming {
        let step_s = self.settings.single_step_duration_s;
        GaitTiming {
            step_s,
            swing_s: self.settings.swing_duration_s.min(step_s - 0.1),
        }
    }

    /// The MPC's CoM reference (x, y) and heading for standing on `soles`: the base pose the
    /// feet imply, composed with the CoM's standing offset.
    pub(super) fn standing_com_ref(
        &self,
        soles: [(Vector2<f64>, f64); 2],
        com_in_base_m: &Vector2<f64>,
    ) -> Option<(Vector2<f64>, f64)> {
        let p = self.single_step.as_ref()?.feet.base_from_soles(soles);
        let (s, c) = p.yaw_rad.sin_cos();
        let o = com_in_base_m;
        Some((
            Vector2::new(p.x_m + c * o.x - s * o.y, p.y_m + s * o.x + c * o.y),
            p.yaw_rad,
        ))
    }

    pub(super) fn run_mpc(&mut self, est: &StateEstimate, kin: &Kinematics) -> crate::Result<()> {
        let t = est.t_s;
        let dt_mpc = 1.0 / self.settings.mpc_rate_hz;
        // Command.
        let base2 = Pose2 {
            x_m: kin.world_from_base.translation.x,
            y_m: kin.world_from_base.translation.y,
            yaw_rad: kin.yaw,
        };
        self.cmd = match (&self.manual, self.goal) {
            (Some(c), _) => {
                let (s, c_yaw) = kin.yaw.sin_cos();
                let v = kin.com_vel;
                let v_heading = [c_yaw * v.x + s * v.y, -s * v.x + c_yaw * v.y];
                let cycle_s = 2.0 * self.gait.timing.step_s;
                let walking = self.gait.is_walking(t);
                self.velocity_trim
                    .apply(*c, v_heading, dt_mpc, cycle_s, walking)
            }
            (None, Some(g)) => self.goal_command(t, &base2, &g, kin, dt_mpc),
            (None, None) => VelocityCommand::default(),
        };
        // Reference heading: integrate the commanded yaw rate, never far from the measurement.
        let yaw_prev = self.yaw_ref_rad.unwrap_or(kin.yaw);
        let mut yaw_ref = yaw_prev + self.cmd.yaw_rate_radps * dt_mpc;
        let err = wrap_angle_rad(kin.yaw - yaw_ref);
        if err.abs() > 0.2 {
            yaw_ref = kin.yaw - err.signum() * 0.2;
        }
        self.yaw_ref_rad = Some(yaw_ref);
        let first = if self.cmd.vy_mps < -1e-3
            || (self.cmd.vy_mps.abs() <= 1e-3 && self.cmd.yaw_rate_radps < -1e-3)
        {
            Foot::Right
        } else {
            Foot::Left
        };
        if matches!(
            self.mode,
            GoalMode::Velocity | GoalMode::Following | GoalMode::Settling { .. }
        ) {
            self.gait.request_walk(!self.cmd.is_zero(), t, first);
        }

        let com_z_ref = *self.com_height_ref_m.get_or_insert(kin.com.z);
        let m = self.model.total_mass_kg();
        let inertia_world = locked_inertia_about(&self.model, &self.data, &kin.com);
        let rz = rot_z(kin.yaw);
        let inertia_in_heading = rz.transpose() * inertia_world * rz;
        let yaw_state = yaw_ref + wrap_angle_rad(kin.yaw - yaw_ref);
        // The single rigid body's angular momentum: the locked inertia times the base's angular
        // velocity. The true centroidal momentum (`kin.h_ang`) also holds the swing leg's motion,
        // which the rigid-body model would read as a torso rotation and fight with the feet.
        // (`hg[3..6]`, the true one, is not used.)
        let h_body = inertia_world * kin.omega_world;
        let x0 = initial_state(kin, yaw_state, &h_body);
        // While the gait still walks out its last steps after the switch, the reference brakes
        // as in velocity mode: taken from the footholds, which the measured velocity still puts
        // ahead of the body, it ran ahead with them and the robot crept on for seconds.
        let settling_walk =
            matches!(self.mode, GoalMode::Settling { .. }) && self.gait.is_walking(t);
        // Standing on a zero command holds the CoM over the feet too. The velocity reference alone
        // let an estimate's velocity bias walk the base away: 3.9 cm in 3 s on the estimate's cold
        // start, 0.1 cm on the true state.
        let standing_still = self.manual.is_some_and(|c| c.is_zero()) && !self.gait.is_walking(t);
        let stepping_ref = (self.goal.is_some()
            && self.manual.is_none()
            && self.settings.single_step_enabled
            && !settling_walk
            && !matches!(self.mode, GoalMode::Velocity | GoalMode::Following))
            || standing_still;
        // The CoM's offset from the base: the standing one captured at the start while steps are
        // planned or taken (a swinging leg moves the CoM), the measured one once the robot stands
        // still, so the base itself (not the CoM) settles on the pose the feet imply. With the
        // start's offset alone every single-step finish stopped 3.8 mm short along x.
        let com_in_base = if !self.gait.is_walking(t)
            && matches!(self.mode, GoalMode::Settling { .. } | GoalMode::Done)
        {
            let (s, c) = kin.yaw.sin_cos();
            let d = kin.com - kin.world_from_base.translation.vector;
            Vector2::new(c * d.x + s * d.y, -s * d.x + c * d.y)
        } else {
            self.com_in_base_m
        };
        let (nodes, first_node_yaw) = self.mpc_nodes(
            t,
            kin,
            &NodeReference {
                com_z_ref_m: com_z_ref,
                yaw_ref_rad: yaw_ref,
                yaw_state_rad: yaw_state,
                stepping: stepping_ref,
                com_in_base_m: com_in_base,
                inertia_world,
            },
        );
        let problem = CentroidalProblem {
            mass_kg: m,
            inertia_in_heading,
            x0,
            nodes,
            gravity_mps2: self.model.gravity,
        };
        // Single steps start from rest, so nothing but the position error moves the CoM onto the
        // next support: track the feet-derived position harder than the walk does.
        let mut w = self.mpc_settings.weights.clone();
        if stepping_ref {
            w.position[0] *= self.single_step_position_gain;
            w.position[1] *= self.single_step_position_gain;
        }
        self.mpc.set_weights(w);
        if let Some(y) = first_node_yaw {
            // The torso's heading reference follows the feet in single-step mode.
            self.yaw_ref_rad = Some(y);
        }
        let sol = self.mpc.solve(&problem)?;
        self.last_problem = Some(problem);
        self.solution = Some(sol);
        self.last_mpc_t_s = Some(t);
        Ok(())
    }

    /// The MPC's nodes over the horizon from `t_s`: each node's contacts, footholds (the swing in
    /// progress or the next one placed from the measured state, later ones along the reference)
    /// and reference state (the velocity ramp from the measurement toward the command, the sway
    /// toward the support, or in single-step mode the standing pose the footholds imply); and the
    /// first node's heading reference in single-step mode.
    fn mpc_nodes(
        &self,
        t: f64,
        kin: &Kinematics,
        r: &NodeReference,
    ) -> (Vec<MpcNode>, Option<f64>) {
        let n = self.mpc_settings.horizon_nodes;
        let dt = self.mpc_settings.dt_s;
        let mut nodes = Vec::with_capacity(n);
        let mut first_node_yaw = None;
        let mut pos = Vector3::new(kin.com.x, kin.com.y, r.com_z_ref_m);
        let mut yaw = r.yaw_ref_rad;
        // Only the swing in progress (or the next one) is placed from the measured state; later
        // footholds follow the reference path.
        let next_swings: Vec<SwingPhase> = self
            .gait
            .swings_between(t, t + n as f64 * dt + 1.0)
            .into_iter()
            .take(1)
            .collect();
        for k in 0..n {
            let ta = t + k as f64 * dt;
            let tb = ta + dt;
            let contact = self.gait.contact_over(ta, tb);
            let mut foot_m = [Vector3::zeros(); 2];
            let mut foot_yaw = [0.0; 2];
            for foot in Foot::BOTH {
                let i = foot.index();
                let planned = self
                    .gait
                    .swings_between(t, tb)
                    .into_iter()
                    .rev()
                    .find(|s| s.foot == foot && s.liftoff_s < tb);
                let (p, y) = match planned {
                    Some(s) => {
                        let immediate = next_swings.contains(&s);
                        self.foothold_for(&s, t, kin, immediate)
                    }
                    None => {
                        let sole = &kin.soles[i];
                        let mut p = sole.translation.vector;
                        p.z = 0.0;
                        (p, yaw_of(&sole.rotation))
                    }
                };
                foot_m[i] = p;
                foot_yaw[i] = y;
            }
            yaw += self.cmd.yaw_rate_radps * dt;
            // Velocity reference: from the measured CoM velocity toward the command with the
            // time constant `reference_ramp_s`, so the plan starts from the current state and
            // the forward push is not put off to the end of the horizon.
            let v_cmd = self.cmd.linear_in_world(yaw);
            let blend = 1.0 - (-(k as f64 + 1.0) * dt / self.reference_ramp_s).exp();
            // In the heading frame; the lateral component starts from `reference_ramp_lateral`
            // of the measured sway velocity (1 measured better than 0 in trials).
            let rzk = rot_z(yaw);
            let mut v_meas = rzk.transpose() * Vector3::new(kin.com_vel.x, kin.com_vel.y, 0.0);
            let v_cmd_h = rzk.transpose() * v_cmd;
            v_meas.y = v_cmd_h.y + (v_meas.y - v_cmd_h.y) * self.reference_ramp_lateral;
            let v = rzk * (v_meas + (v_cmd_h - v_meas) * blend);
            pos += v * dt;
            // Lateral reference: toward the centre of the feet in contact at this node (the CoM
            // sways over the stance foot), longitudinal: the integrated command.
            let pos_ref =
                pos + support_sway(&contact, &foot_m, &pos, yaw) * self.lateral_support_tracking;
            let mut x_ref = [0.0; NX];
            x_ref[layout::THETA + 2] = yaw;
            for i in 0..3 {
                x_ref[layout::POS + i] = pos_ref[i];
                x_ref[layout::VEL + i] = v[i];
            }
            // Near the goal the feet decide the pose: the CoM goes where standing on this node's
            // footholds puts it (swaying toward the support like the walk), at zero velocity.
            if r.stepping
                && let Some((c, y)) = self.standing_com_ref(
                    [0, 1].map(|i| (foot_m[i].xy(), foot_yaw[i])),
                    &r.com_in_base_m,
                )
            {
                let d = support_sway(&contact, &foot_m, &Vector3::new(c.x, c.y, 0.0), y)
                    * self.lateral_support_tracking;
                x_ref[layout::POS] = c.x + d.x;
                x_ref[layout::POS + 1] = c.y + d.y;
                x_ref[layout::VEL] = 0.0;
                x_ref[layout::VEL + 1] = 0.0;
                x_ref[layout::THETA + 2] = r.yaw_state_rad + wrap_angle_rad(y - r.yaw_state_rad);
                if k == 0 {
                    first_node_yaw = Some(x_ref[layout::THETA + 2]);
                }
            }
            let wz = r.inertia_world * Vector3::new(0.0, 0.0, self.cmd.yaw_rate_radps);
            for i in 0..3 {
                x_ref[layout::H + i] = wz[i];
            }
            nodes.push(MpcNode {
                contact,
                foot_m,
                foot_yaw_rad: foot_yaw,
                x_ref,
            });
        }
        (nodes, first_node_yaw)
    }
}
