//! One case's plant in a Rapier world it may share: stepping its arm and contact body,
//! switching its joint limits, and reading its joints, tool and contact.

use super::build::{free_axis, groups, insert_arm, insert_contact_body, pose_arm};
use super::contact::ContactWrench;
use super::convert::{pose_from_rapier, vec_from_rapier, vec_to_rapier};
use super::error::SimError;
use super::measurement::Measurement;
use super::sensor::ForceSensor;
use super::servo::CommandInterface;
use super::spec::{Actuators, ContactBodySpec, RigSpec};
use crate::model::{Arm, JointKind};
use nalgebra::{Point3, Vector3, Vector6};
use rapier3d_f64::prelude::*;

/// One case's arm, contact body and force sensor in a Rapier world, which it may share
/// with others: the bodies' handles, and the state the world does not hold.
pub struct Rig {
    arm: Arm,
    /// Every body of the rig, to take it out of the world.
    bodies: Vec<RigidBodyHandle>,
    links: Vec<RigidBodyHandle>,
    tool_colliders: Vec<ColliderHandle>,
    body: RigidBodyHandle,
    body_colliders: Vec<ColliderHandle>,
    rest: Vector3<f64>,
    inward: Vector3<f64>,
    spec: ContactBodySpec,
    sensor: ForceSensor,
    /// Physics steps per sensor sample ([`PhysicsSpec::sensor_every`]).
    sensor_every: usize,
    /// Physics steps taken.
    steps: usize,
    /// The sensor's latest reading, held between its samples.
    sensed: f64,
    time: f64,
    last: Option<Measurement>,
    /// Whether each joint's limit constraint is switched on in Rapier ([`Rig::switch_limits`]).
    limit_on: Vec<bool>,
    /// Whether the limits are switched at all (off: Rapier builds them every step).
    switching: bool,
    /// The actuator properties modelled.
    actuators: Actuators,
    /// What a command means: torques, or the servo's targets.
    interface: CommandInterface,
}

impl Rig {
    /// Puts a case's arm at rest at `q0`, its contact body and its sensor into `world`, in
    /// the collision groups of `slot`; takes out what it put in when that fails.
    pub fn insert(world: &mut PhysicsWorld, slot: usize, spec: &RigSpec) -> Result<Self, SimError> {
        spec.validate()?;
        let (arm, q0, contact, physics) = (spec.arm, spec.q0, spec.contact, spec.physics);
        let groups = groups(slot);
        let mut bodies = Vec::new();
        let arm_in = insert_arm(
            world,
            arm,
            contact.friction,
            groups,
            physics.mesh_contact,
            &mut bodies,
        )
        .and_then(|(links, tools)| {
            pose_arm(world, links[0], arm, q0, physics.actuators.friction)?;
            Ok((links, tools))
        });
        let (links, tool_colliders) = match arm_in {
            Ok(inserted) => inserted,
            Err(e) => {
                for &b in &bodies {
                    world.remove_body(b);
                }
                return Err(e);
            }
        };
        let mass = physics.integrator.body_mass(contact, physics.dt);
        let (body, body_colliders, rest) =
            insert_contact_body(world, contact, mass, groups, &mut bodies);
        let mut rig = Self {
            arm: arm.clone(),
            bodies,
            links,
            tool_colliders,
            body,
            body_colliders,
            rest,
            inward: -Vector3::from(contact.normal).normalize(),
            spec: *contact,
            sensor: ForceSensor::new(
                spec.sensor,
                physics.dt * physics.sensor_every as f64,
                spec.seed,
            ),
            sensor_every: physics.sensor_every,
            steps: 0,
            sensed: 0.0,
            time: 0.0,
            last: None,
            limit_on: arm.joints.iter().map(|j| j.limits.is_some()).collect(),
            switching: true,
            actuators: physics.actuators,
            interface: spec.interface,
        };
        rig.switch_limits(world);
        Ok(rig)
    }

    /// Takes the rig's bodies, colliders and joints out of `world`.
    pub fn remove(self, world: &mut PhysicsWorld) {
        // the tool end first: a multibody link taken out splits the multibody below it
        for &b in self.bodies.iter().rev() {
            world.remove_body(b);
        }
    }

    /// Leaves every joint limit switched on in Rapier, as Rapier has them by default: for
    /// the test that switching them changes nothing.
    pub fn limits_always_on(&mut self, world: &mut PhysicsWorld) {
        for i in 0..self.arm.dof() {
            if self.arm.joints[i].limits.is_some() {
                self.set_limit(world, i, true);
            }
        }
        self.switching = false;
    }

    /// The world-axis bounding box of the tool's colliders, as parry computes it from the
    /// shapes the plant built: `(min, max)`.
    pub fn tool_extents(&self, world: &PhysicsWorld) -> (Point3<f64>, Point3<f64>) {
        let mut lo = Point3::from(Vector3::repeat(f64::INFINITY));
        let mut hi = Point3::from(Vector3::repeat(f64::NEG_INFINITY));
        for &c in &self.tool_colliders {
            // from the carrying body's pose: a collider's own is only updated by a step
            let col = &world.colliders[c];
            let pose = match (col.parent(), col.position_wrt_parent()) {
                (Some(body), Some(rel)) => *world.bodies[body].position() * *rel,
                _ => *col.position(),
            };
            let aabb = col.shape().compute_aabb(&pose);
            let (a, b) = (vec_from_rapier(aabb.mins), vec_from_rapier(aabb.maxs));
            lo = Point3::from(lo.coords.inf(&a));
            hi = Point3::from(hi.coords.sup(&b));
        }
        (lo, hi)
    }

    /// The measurement of the current state (before any step: contact-free, at rest).
    pub fn measure(&mut self, world: &PhysicsWorld) -> Measurement {
        if let Some(m) = &self.last {
            return m.clone();
        }
        let m = self.read(world);
        self.last = Some(m.clone());
        m
    }

    /// Readies the world's next step for `command` in the rig's command interface: the
    /// joint torques (the command itself, or the servo's for its targets at the state
    /// the step starts from) cut to the effort limits, onto the links, and the
    /// environment's spring-damper onto the contact body.
    pub fn before_step(&mut self, world: &mut PhysicsWorld, command: &[f64]) -> Torques {
        assert_eq!(command.len(), self.arm.dof(), "one command per joint");
        let servo_torques;
        let demanded = match self.interface {
            CommandInterface::Effort => command,
            servo => {
                if self.last.is_none() {
                    self.last = Some(self.read(world));
                }
                let m = self.last.as_ref().expect("read just now");
                servo_torques =
                    servo.torques(&self.arm, &m.q, &m.qd, command, self.actuators.velocity);
                &servo_torques
            }
        };
        let tau: Vec<f64> = demanded
            .iter()
            .zip(&self.arm.joints)
            .map(|(&t, j)| match j.effort {
                Some(e) if self.actuators.effort => t.clamp(-e, e),
                _ => t,
            })
            .collect();
        let saturated = tau.iter().zip(demanded).any(|(a, c)| a != c);
        for (i, j) in self.arm.joints.iter().enumerate() {
            // the joint frame's axis in world coordinates, from the parent body's pose (the
            // base is fixed at the world origin)
            let world_from_joint = if i == 0 {
                j.parent_from_joint
            } else {
                pose_from_rapier(world.bodies[self.links[i - 1]].position()) * j.parent_from_joint
            };
            let axis = world_from_joint.rotation * j.axis.into_inner();
            let origin = world_from_joint.translation.vector;
            let (child, parent) = (self.links[i], (i > 0).then(|| self.links[i - 1]));
            let apply = |rb: &mut RigidBody, sign: f64| match j.kind {
                JointKind::Revolute => rb.add_torque(vec_to_rapier(&(axis * tau[i] * sign)), true),
                JointKind::Prismatic => rb.add_force_at_point(
                    vec_to_rapier(&(axis * tau[i] * sign)),
                    vec_to_rapier(&origin),
                    true,
                ),
            };
            apply(&mut world.bodies[child], 1.0);
            if let Some(p) = parent {
                apply(&mut world.bodies[p], -1.0);
            }
        }
        // the environment's spring-damper, applied as a force (explicit in the state at the
        // start of the step: exact statics, and no numerical damping; see docs/plant.md)
        let (d, v) = self.body_state(world);
        let f = -self.spec.stiffness * d - self.spec.damping * v;
        {
            let rb = &mut world.bodies[self.body];
            rb.reset_forces(true);
            rb.add_force(vec_to_rapier(&(self.inward * f)), true);
        }
        self.switch_limits(world);
        Torques {
            applied: tau,
            saturated,
        }
    }

    /// The measurement after the world's step, the rig's `torques` applied over it.
    pub fn after_step(&mut self, world: &mut PhysicsWorld, torques: Torques) -> Measurement {
        for &h in &self.links {
            let rb = &mut world.bodies[h];
            rb.reset_torques(true);
            rb.reset_forces(true);
        }
        self.time += world.integration_parameters.dt;
        self.steps += 1;
        let mut m = self.read(world);
        m.too_fast = self.actuators.velocity
            && m.qd
                .iter()
                .zip(&self.arm.joints)
                .any(|(v, j)| j.velocity.is_some_and(|limit| v.abs() > limit));
        m.saturated = torques.saturated;
        m.applied_torque = torques.applied;
        self.last = Some(m.clone());
        m
    }

    /// Moves the contact body to displacement `d` (m, along the inward normal) and velocity
    /// `v` (m/s): an environment that starts deflected.
    pub fn set_body_state(&mut self, world: &mut PhysicsWorld, d: f64, v: f64) {
        let rb = &mut world.bodies[self.body];
        let mut pose = *rb.position();
        pose.translation = vec_to_rapier(&(self.rest + self.inward * d));
        rb.set_position(pose, true);
        rb.set_linvel(vec_to_rapier(&(self.inward * v)), true);
        self.last = None;
    }

    /// Displacement and velocity of the contact body along the inward normal.
    fn body_state(&self, world: &PhysicsWorld) -> (f64, f64) {
        let rb = &world.bodies[self.body];
        let p = vec_from_rapier(rb.translation());
        let v = vec_from_rapier(rb.linvel());
        ((p - self.rest).dot(&self.inward), v.dot(&self.inward))
    }

    fn joint_positions(&self, world: &PhysicsWorld) -> Vec<f64> {
        let (mb, _) = self.multibody(world);
        (1..mb.num_links())
            .zip(&self.arm.joints)
            .map(|(k, j)| {
                let c = mb.link(k).map(|l| l.joint().coords()).unwrap_or([0.0; 6]);
                c[free_axis(j.kind) as usize]
            })
            .collect()
    }

    /// Rapier builds every joint-limit constraint at every step, with zero impulse bounds
    /// while the joint is within its limits: it only acts once the joint's coordinate at
    /// the start of the step is past a limit (`unit_joint_limit_constraint`). Building them
    /// cost about 4 000 instructions per step for three joints (docs/performance.md). So
    /// each limit is switched on in Rapier exactly when its joint is past it, with the same
    /// coordinate and the same comparison: the same dynamics, without the idle constraints.
    fn switch_limits(&mut self, world: &mut PhysicsWorld) {
        if !self.switching {
            return;
        }
        for i in 0..self.arm.dof() {
            let j = &self.arm.joints[i];
            let Some((lo, hi)) = j.limits else { continue };
            let (mb, _) = self.multibody(world);
            let Some(link) = mb.link(i + 1) else { continue };
            let q = link.joint().coords()[free_axis(j.kind) as usize];
            let past = q < lo || hi < q;
            if past != self.limit_on[i] {
                self.set_limit(world, i, past);
            }
        }
    }

    /// Switches joint `i`'s limit constraint in Rapier on or off.
    fn set_limit(&mut self, world: &mut PhysicsWorld, i: usize, on: bool) {
        let axis = free_axis(self.arm.joints[i].kind);
        let (mb, _) = world
            .multibody_joints
            .get_mut(MultibodyJointHandle(self.links[0].0))
            .expect("the arm's multibody exists for the plant's lifetime");
        let link = mb.link_mut(i + 1).expect("one multibody link per joint");
        link.joint.data.limit_axes.set(axis.into(), on);
        self.limit_on[i] = on;
    }

    fn multibody<'w>(&self, world: &'w PhysicsWorld) -> (&'w Multibody, usize) {
        // every link of the arm is in the multibody whose root is the base
        world
            .multibody_joints
            .get(MultibodyJointHandle(self.links[0].0))
            .expect("the arm's multibody exists for the plant's lifetime")
    }

    fn read(&mut self, world: &PhysicsWorld) -> Measurement {
        let q = self.joint_positions(world);
        let (mb, _) = self.multibody(world);
        let qd: Vec<f64> = mb.generalized_velocity().iter().copied().collect();
        let carrier = self.arm.tool.body.map(|b| self.links[b]);
        let (world_from_tool, tool_twist) = match carrier {
            Some(h) => {
                let rb = &world.bodies[h];
                let world_from_body = pose_from_rapier(rb.position());
                let world_from_tool = world_from_body * self.arm.tool.body_from_tool;
                let com = vec_from_rapier(rb.center_of_mass());
                let w = vec_from_rapier(rb.angvel());
                let v = vec_from_rapier(rb.linvel())
                    + w.cross(&(world_from_tool.translation.vector - com));
                (world_from_tool, Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z))
            }
            None => (self.arm.tool.body_from_tool, Vector6::zeros()),
        };
        let dt = world.integration_parameters.dt;
        let tool_origin = world_from_tool.translation.vector;
        let mut wrench = ContactWrench::default();
        let mut in_contact_candidate = false;
        let pairs = (self.tool_colliders.iter())
            .flat_map(|&tc| self.body_colliders.iter().map(move |&bc| (tc, bc)));
        for (tc, bc) in pairs {
            if let Some(pair) = world.narrow_phase.contact_pair(tc, bc) {
                if !pair.has_any_active_contact() {
                    continue;
                }
                in_contact_candidate = true;
                // the impulse pushes the colliders apart along the manifold normal, which
                // points from collider1 to collider2; friction acts in the tangent plane
                let sign = if pair.collider1 == tc { 1.0 } else { -1.0 };
                let c1 = pose_from_rapier(world.colliders[pair.collider1].position());
                wrench.add_pair(pair, &c1, (sign, dt), &tool_origin);
            }
        }
        // a six-axis sensor reads the whole contact force: the normal and the friction
        let force_on_body = wrench.force + wrench.friction;
        let friction_on_body = wrench.friction;
        let moment = wrench.moment;
        let contact_point = wrench.centre_of_pressure();
        let wrench_in_world = Vector6::new(
            force_on_body.x,
            force_on_body.y,
            force_on_body.z,
            moment.x,
            moment.y,
            moment.z,
        );
        let r_inv = world_from_tool.rotation.inverse();
        let (f_t, m_t) = (r_inv * force_on_body, r_inv * moment);
        let normal_force = force_on_body.dot(&self.inward);
        // Rapier keeps speculative contacts active with no impulse: touching means pushing
        let in_contact = in_contact_candidate && wrench.force.dot(&self.inward) > 0.0;
        let (d, v) = self.body_state(world);
        if self.steps.is_multiple_of(self.sensor_every) {
            self.sensed = self.sensor.read(normal_force);
        }
        Measurement {
            time: self.time,
            q,
            qd,
            world_from_tool,
            tool_twist,
            wrench_in_world,
            friction_force: friction_on_body,
            wrench_in_tool: Vector6::new(f_t.x, f_t.y, f_t.z, m_t.x, m_t.y, m_t.z),
            sensed_force: self.sensed,
            normal_force,
            in_contact,
            contact_point,
            body_displacement: d,
            body_velocity: v,
            applied_torque: Vec::new(),
            saturated: false,
            too_fast: false,
        }
    }
}

/// The joint torques a rig applies over a step: the command cut to the effort limits.
#[derive(Clone, Debug)]
pub struct Torques {
    /// Applied, N m (or N).
    pub applied: Vec<f64>,
    /// Whether a limit cut one.
    pub saturated: bool,
}
