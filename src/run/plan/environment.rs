//! The environment a plan's cases are drawn around: its nominal, the box its ranges span,
//! what a cover must cover, and where the untilted surface is placed from.

use super::rates::control_period;
use crate::robust::cover::{EnvironmentBox, Uncertainty};
use crate::robust::Environment;
use crate::scenario::Loaded;
use nalgebra::{Isometry3, Point3, Vector3};

/// The nominal environment: the scenario's, or the centre of each parameter's range.
pub(super) fn nominal(loaded: &Loaded) -> Environment {
    let env = &loaded.scenario.environment;
    match env.nominal {
        Some(n) => Environment {
            mass: n.mass.0,
            damping: n.damping.0,
            stiffness: n.stiffness.0,
        },
        None => Environment {
            mass: env.mass.0.centre(),
            damping: env.damping.0.centre(),
            stiffness: env.stiffness.0.centre(),
        },
    }
}

/// The box of environments the scenario's stiffness, damping and mass ranges span (finite:
/// the scenario's validation refuses ranges that reach below zero or infinity).
pub fn environment_box(loaded: &Loaded) -> EnvironmentBox {
    let env = &loaded.scenario.environment;
    EnvironmentBox {
        stiffness: env.stiffness.0.range(),
        damping: env.damping.0.range(),
        mass: env.mass.0.range(),
    }
}

/// What a cover must cover: the box around the nominal, seen through the hold (half a
/// control period) and the scenario's one-period delay when it has one.
pub fn uncertainty(loaded: &Loaded) -> Uncertainty {
    let (_, period) = control_period(loaded);
    let delayed = if loaded.scenario.controller.timing().delay {
        period
    } else {
        0.0
    };
    Uncertainty {
        bx: environment_box(loaded),
        nominal: nominal(loaded),
        delay: 0.5 * period + delayed,
    }
}

/// The tool's farthest point along `inward` at `q0`: of its contact shapes, or its frame
/// when it has none.
pub(super) fn tool_support(loaded: &Loaded, inward: Vector3<f64>) -> Point3<f64> {
    let arm = &loaded.arm;
    let frames = arm.frames(&loaded.scenario.arm.q0);
    let carrier = arm
        .tool
        .body
        .map_or(Isometry3::identity(), |b| frames.world_from_body[b]);
    arm.contact_shapes()
        .into_iter()
        .map(|sh| carrier * sh.support(&(carrier.rotation.inverse() * inward)))
        .max_by(|a, b| a.coords.dot(&inward).total_cmp(&b.coords.dot(&inward)))
        .unwrap_or_else(|| frames.world_from_tool.translation.vector.into())
}
