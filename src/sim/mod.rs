//! The plant, in Rapier (f64): the arm from the same URDF as the model, pressing on a
//! contact body whose spring-damper is the environment `E(s)` of eq 6, with a force sensor.

mod convert;
mod plant;
mod sensor;

pub use plant::{
    Actuators, ContactBodySpec, Integrator, Measurement, MeshContact, PhysicsSpec, Plant, Plants,
    SimError, MAX_PLANTS_PER_WORLD,
};
pub use sensor::{low_pass_alpha, ForceSensor, SensorSpec};
