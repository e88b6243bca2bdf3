//! The plant, in Rapier (f64): the arm from the same URDF as the model, pressing on a
//! contact body whose spring-damper is the environment `E(s)` of eq 6, with a force sensor.

mod build;
mod contact;
mod convert;
mod error;
mod measurement;
mod plant;
mod rig;
mod sensor;
mod servo;
mod spec;

pub use build::{body_rotation, solids, surface_tangents, Solid, MAX_PLANTS_PER_WORLD};
pub use error::SimError;
pub use measurement::Measurement;
pub use plant::{Plant, Plants};
pub use sensor::{low_pass_alpha, ForceSensor, SensorSpec};
pub use servo::{CommandInterface, PositionServo, ServoError, VelocityServo, MAX_GAIN_PER_STEP};
pub use spec::{
    check_surface, Actuators, ContactBodySpec, CylinderFace, Edge, Face, Integrator, MeshContact,
    PhysicsSpec, RigSpec, Sign, CONTACT_FREQUENCY,
};
