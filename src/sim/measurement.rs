//! What the robot's sensors report after a step.

use nalgebra::{Isometry3, Point3, Vector3, Vector6};

/// What the robot's sensors report after a step.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement {
    /// Simulated time, s.
    pub time: f64,
    /// Joint positions, chain order.
    pub q: Vec<f64>,
    /// Joint velocities.
    pub qd: Vec<f64>,
    /// Pose of the tool frame.
    pub world_from_tool: Isometry3<f64>,
    /// Twist of the tool frame: linear velocity of its origin, then angular velocity, world.
    pub tool_twist: Vector6<f64>,
    /// The contact wrench the robot applies to the environment, world axes, moment about
    /// the tool origin: force then moment (true values), from the contacts' normal and
    /// friction impulses, as a six-axis sensor at the tool reads it.
    pub wrench_in_world: Vector6<f64>,
    /// The friction part of [`Self::wrench_in_world`]'s force, world axes, N: tangential
    /// to the surface.
    pub friction_force: Vector3<f64>,
    /// The same wrench in tool axes.
    pub wrench_in_tool: Vector6<f64>,
    /// The force sensor's reading of the force along the inward normal (what the
    /// controller uses as `f_s`), N.
    pub sensed_force: f64,
    /// The true contact force along the nominal inward normal, N (positive pushing into
    /// the environment): the normal and the friction force's parts along it.
    pub normal_force: f64,
    /// Whether the tool touches the contact body (its normal impulses push).
    pub in_contact: bool,
    /// The contact point, world, when in contact.
    pub contact_point: Option<Point3<f64>>,
    /// Displacement of the contact body from rest along the inward normal, m.
    pub body_displacement: f64,
    /// Its velocity along the inward normal, m/s.
    pub body_velocity: f64,
    /// The joint torques (N m, or N) the motors applied over the last step: the command,
    /// cut to each joint's `<limit effort>` (empty before the first step).
    pub applied_torque: Vec<f64>,
    /// Whether a torque was cut over the last step.
    pub saturated: bool,
    /// Whether a joint ended the step faster than its `<limit velocity>`.
    pub too_fast: bool,
}
