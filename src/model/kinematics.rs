//! Forward kinematics: the pose of every body and the tool, and the joint motion
//! subspaces `S_i` in world coordinates.

use super::spatial::{join, world_inertia};
use super::{Arm, JointKind};
use nalgebra::{Isometry3, Matrix6, Translation3, UnitQuaternion, Vector6};

/// The arm's geometry at one configuration `q`.
#[derive(Clone, Debug)]
pub struct Frames {
    /// Pose of each movable body (the child link frame of joint i).
    pub world_from_body: Vec<Isometry3<f64>>,
    /// Pose of the tool frame.
    pub world_from_tool: Isometry3<f64>,
    /// Motion subspace of each joint, world coordinates at the world origin.
    pub motion_subspace: Vec<Vector6<f64>>,
    /// Spatial inertia of each body at the world origin.
    pub spatial_inertia: Vec<Matrix6<f64>>,
}

impl Arm {
    /// Forward kinematics at `q` (one coordinate per movable joint, chain order).
    pub fn frames(&self, q: &[f64]) -> Frames {
        assert_eq!(q.len(), self.dof(), "q has the wrong length");
        let n = self.dof();
        let mut world_from_body = Vec::with_capacity(n);
        let mut motion_subspace = Vec::with_capacity(n);
        let mut spatial_inertia = Vec::with_capacity(n);
        let mut parent = Isometry3::identity();
        for (j, &qi) in self.joints.iter().zip(q) {
            let world_from_joint = parent * j.parent_from_joint;
            let axis = world_from_joint.rotation * j.axis.into_inner();
            let origin = world_from_joint.translation.vector;
            let (motion, s) = match j.kind {
                JointKind::Revolute => (
                    Isometry3::from_parts(
                        Translation3::identity(),
                        UnitQuaternion::from_axis_angle(&j.axis, qi),
                    ),
                    join(&axis, &origin.cross(&axis)),
                ),
                JointKind::Prismatic => (
                    Isometry3::from_parts(
                        Translation3::from(j.axis.into_inner() * qi),
                        UnitQuaternion::identity(),
                    ),
                    join(&nalgebra::Vector3::zeros(), &axis),
                ),
            };
            let body = world_from_joint * motion;
            spatial_inertia.push(world_inertia(&j.inertia, &body));
            world_from_body.push(body);
            motion_subspace.push(s);
            parent = body;
        }
        let carrier = match self.tool.body {
            Some(i) => world_from_body[i],
            None => Isometry3::identity(),
        };
        Frames {
            world_from_tool: carrier * self.tool.body_from_tool,
            world_from_body,
            motion_subspace,
            spatial_inertia,
        }
    }
}
