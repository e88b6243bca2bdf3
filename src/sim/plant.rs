//! The plants of a Rapier world: several cases stepped together ([`Plants`]), or one case
//! in a world of its own ([`Plant`], a `Plants` of one slot).

use super::build::world_for;
use super::error::SimError;
use super::measurement::Measurement;
use super::rig::Rig;
use super::sensor::SensorSpec;
use super::servo::CommandInterface;
use super::spec::{ContactBodySpec, PhysicsSpec, RigSpec};
use super::MAX_PLANTS_PER_WORLD;
use crate::model::Arm;
use nalgebra::Point3;
use rapier3d_f64::prelude::PhysicsWorld;

/// Several cases' plants in one Rapier world (at most [`MAX_PLANTS_PER_WORLD`]), stepped
/// together: each in collision groups of its own, in the same place, so that each gives
/// the numbers it gives in a world of its own (tests/plant.rs), while the world's fixed
/// cost per step is shared.
pub struct Plants {
    world: PhysicsWorld,
    rigs: Vec<Option<Rig>>,
}

impl Plants {
    /// An empty world with the settings of `physics` and the gravity of `arm`, for cases of
    /// one scenario.
    pub fn new(arm: &Arm, physics: &PhysicsSpec) -> Self {
        Self {
            world: world_for(arm, physics),
            rigs: Vec::new(),
        }
    }

    /// Adds a case's plant (the world's settings must be those of `spec.physics`) with its
    /// arm at rest at `spec.q0`, and returns its slot.
    pub fn add(&mut self, spec: &RigSpec) -> Result<usize, SimError> {
        let slot = self.rigs.len();
        if slot == MAX_PLANTS_PER_WORLD {
            return Err(SimError::WorldFull);
        }
        let rig = Rig::insert(&mut self.world, slot, spec)?;
        self.rigs.push(Some(rig));
        Ok(slot)
    }

    /// The number of slots given out (plants taken out keep theirs).
    pub fn len(&self) -> usize {
        self.rigs.len()
    }

    /// Whether no plant was added.
    pub fn is_empty(&self) -> bool {
        self.rigs.is_empty()
    }

    /// The physics time step.
    pub fn dt(&self) -> f64 {
        self.world.integration_parameters.dt
    }

    /// The measurement of plant `slot`'s current state (before any step: contact-free, at
    /// rest).
    pub fn measure(&mut self, slot: usize) -> Option<Measurement> {
        let world = &self.world;
        self.rigs[slot].as_mut().map(|r| r.measure(world))
    }

    /// Advances every plant still in the world by one step, plant `slot` with joint torques
    /// `commands[slot]` (N m, or N for prismatic joints), and returns the measurements
    /// after it (`None` for a plant taken out or given no command).
    pub fn step(&mut self, commands: &[Option<&[f64]>]) -> Vec<Option<Measurement>> {
        let world = &mut self.world;
        let applied: Vec<_> = self
            .rigs
            .iter_mut()
            .zip(commands)
            .map(|(rig, c)| Some(rig.as_mut()?.before_step(world, (*c)?)))
            .collect();
        world.step();
        self.rigs
            .iter_mut()
            .zip(applied)
            .map(|(rig, a)| Some(rig.as_mut()?.after_step(world, a?)))
            .collect()
    }

    /// Takes plant `slot` out of the world (a case that ended): the others step on as
    /// before.
    pub fn remove(&mut self, slot: usize) {
        if let Some(rig) = self.rigs[slot].take() {
            rig.remove(&mut self.world);
        }
    }

    /// The world-axis bounding box of plant `slot`'s tool colliders, as parry computes it
    /// from the shapes built: `(min, max)`.
    pub fn tool_extents(&self, slot: usize) -> Option<(Point3<f64>, Point3<f64>)> {
        let rig = self.rigs[slot].as_ref()?;
        Some(rig.tool_extents(&self.world))
    }

    /// Moves plant `slot`'s contact body to displacement `d` (m, along the inward normal)
    /// and velocity `v` (m/s): an environment that starts deflected.
    pub fn set_body_state(&mut self, slot: usize, d: f64, v: f64) {
        if let Some(rig) = self.rigs[slot].as_mut() {
            rig.set_body_state(&mut self.world, d, v);
        }
    }

    /// Leaves every joint limit of plant `slot` switched on in Rapier, as Rapier has them
    /// by default.
    fn limits_always_on(&mut self, slot: usize) {
        if let Some(rig) = self.rigs[slot].as_mut() {
            rig.limits_always_on(&mut self.world);
        }
    }
}

/// The plant: one case in a Rapier world of its own, a [`Plants`] of one slot.
pub struct Plant(Plants);

/// The one slot of a [`Plant`].
const ONLY: usize = 0;

impl Plant {
    /// Builds the world with the arm at rest at `q0`, commanded in joint torques.
    pub fn new(
        arm: &Arm,
        q0: &[f64],
        contact: &ContactBodySpec,
        physics: &PhysicsSpec,
        sensor: SensorSpec,
        seed: u64,
    ) -> Result<Self, SimError> {
        Self::of(&RigSpec {
            arm,
            q0,
            contact,
            physics,
            sensor,
            seed,
            interface: CommandInterface::Effort,
        })
    }

    /// Builds the world of `spec` alone.
    pub fn of(spec: &RigSpec) -> Result<Self, SimError> {
        let mut plants = Plants::new(spec.arm, spec.physics);
        plants.add(spec)?;
        Ok(Self(plants))
    }

    /// Leaves every joint limit switched on in Rapier, as Rapier has them by default: for
    /// the test that switching them changes nothing.
    #[doc(hidden)]
    pub fn with_limits_always_on(mut self) -> Self {
        self.0.limits_always_on(ONLY);
        self
    }

    /// The world-axis bounding box of the tool's colliders, as parry computes it from the
    /// shapes the plant built: `(min, max)`.
    pub fn tool_extents(&self) -> (Point3<f64>, Point3<f64>) {
        self.0.tool_extents(ONLY).expect("a plant keeps its slot")
    }

    /// The physics time step.
    pub fn dt(&self) -> f64 {
        self.0.dt()
    }

    /// The measurement of the current state (before any step: contact-free, at rest).
    pub fn measure(&mut self) -> Measurement {
        self.0.measure(ONLY).expect("a plant keeps its slot")
    }

    /// Advances the world by one time step with `command` (joint torques, N m or N, or the
    /// servo's targets, in the plant's command interface) and returns the measurement
    /// after it.
    pub fn step(&mut self, command: &[f64]) -> Measurement {
        let mut after = self.0.step(&[Some(command)]);
        after.pop().flatten().expect("a plant keeps its slot")
    }

    /// Moves the contact body to displacement `d` (m, along the inward normal) and velocity
    /// `v` (m/s): an environment that starts deflected.
    pub fn set_body_state(&mut self, d: f64, v: f64) {
        self.0.set_body_state(ONLY, d, v);
    }
}
