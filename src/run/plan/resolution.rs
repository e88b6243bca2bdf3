//! Whether the physics step resolves an impact's transient (the contact body's ringing),
//! and the warning when a judged metric depends on it. The contact itself is stiff
//! ([`crate::sim::CONTACT_FREQUENCY`]): a constraint, not a spring to resolve.

use super::environment::environment_box;
use crate::scenario::Loaded;
use crate::sim::Integrator;

/// The contact body's resonance `omega_n = sqrt(K_E / M_E)` at the physics step, for the
/// stiffest and lightest body the scenario's ranges allow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Resolution {
    /// `omega_n dt`.
    pub omega_dt: f64,
    /// The integrator's relative error of that frequency ([`Integrator::frequency_error`];
    /// `None`: the step is unstable).
    pub frequency_error: Option<f64>,
    /// The integrator.
    pub integrator: Integrator,
}

/// The largest error of the body's frequency that counts as resolved.
const RESOLVED: f64 = 0.01;

impl Resolution {
    /// The resolution of `loaded`'s stiffest, lightest body at its physics step.
    pub fn of(loaded: &Loaded) -> Self {
        let b = environment_box(loaded);
        let omega_dt = (b.stiffness.1 / b.mass.0).sqrt() * loaded.scenario.dt();
        let integrator = loaded.scenario.task.integrator;
        Self {
            omega_dt,
            frequency_error: integrator.frequency_error(omega_dt),
            integrator,
        }
    }

    /// Whether the body's frequency is within 1%.
    pub fn resolved(&self) -> bool {
        self.frequency_error.is_some_and(|e| e.abs() <= RESOLVED)
    }

    /// A warning when the scenario judges a metric that an impact's transient makes
    /// (`force_peak`, `overshoot`, `contact_losses`) and the step does not resolve the
    /// body's ringing (within 1%). The force error's RMS, steady state and
    /// settling time depend on the loop's far slower dynamics: at the control period they
    /// stay within 1% of the force step of a ten times finer explicit step
    /// (docs/performance.md).
    pub fn warning(&self, loaded: &Loaded) -> Option<String> {
        let th = &loaded.scenario.thresholds;
        let judged = [
            ("force_peak", th.force_peak.is_some()),
            ("overshoot", th.overshoot.is_some()),
            ("contact_losses", th.contact_losses.is_some()),
        ];
        let transient: Vec<&str> = judged.iter().filter(|j| j.1).map(|j| j.0).collect();
        if transient.is_empty() || self.resolved() {
            return None;
        }
        Some(format!(
            "warning: {}: {} {} from the impact's transient, which task.dt = {} s does not resolve: \
             the stiffest, lightest contact body has omega_n dt = {:.3} ({:?} integration: its resonance {}); \
             omega_n dt <= {:.2} resolves it",
            loaded.path.display(),
            transient.join(", "),
            if transient.len() == 1 { "comes" } else { "come" },
            loaded.scenario.dt(),
            self.omega_dt,
            self.integrator,
            self.describe_error(),
            self.largest_resolved_omega_dt(),
        ))
    }

    /// The scenario's features that make a coarse physics step risky, each in words: a
    /// tool that touches through several shapes or meshes (contact at several points off
    /// the tool frame), and a stiff, light contact body whose resonance the step does not
    /// resolve. Empty when there is none; the run's step check covers them either way.
    pub fn risks(&self, loaded: &Loaded) -> Vec<String> {
        let shapes = loaded.arm.contact_shapes();
        let meshes = shapes
            .iter()
            .filter(|s| matches!(s.shape, crate::model::Shape::Mesh(_)))
            .count();
        let mut risks = Vec::new();
        if shapes.len() > 1 {
            risks.push(format!(
                "the tool touches through {} collision shapes: contact at several points away from the tool frame",
                shapes.len()
            ));
        }
        if meshes > 0 {
            risks.push(format!(
                "{meshes} of the tool's shapes are meshes ({:?}): a face on the box gives a manifold of several points",
                loaded.scenario.arm.mesh_contact
            ));
        }
        if !self.resolved() {
            risks.push(format!(
                "the stiffest, lightest contact body has omega_n dt = {:.3} (its resonance {})",
                self.omega_dt,
                self.describe_error()
            ));
        }
        risks
    }

    /// The frequency error in words: `-36.3%` or `unstable`.
    pub fn describe_error(&self) -> String {
        self.frequency_error
            .map_or("unstable".to_string(), |e| format!("{:+.1}%", 100.0 * e))
    }

    /// The largest `omega_n dt` whose frequency error is 1%, by bisection.
    fn largest_resolved_omega_dt(&self) -> f64 {
        let (mut lo, mut hi) = (0.0, 2.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            let ok = self
                .integrator
                .frequency_error(mid)
                .is_some_and(|e| e.abs() <= RESOLVED);
            if ok {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }
}

/// Whether the physics step `dt` of `integrator` resolves, within 1%, the contact body's
/// own ringing `sqrt(K_E / M_E)` or the contact's mode `sqrt(K_E / (Λ + M_E))` (the arm's
/// apparent mass `Λ` along the normal on the body's spring, the mode the force loop
/// sees). Where it resolves neither, a verdict at that step is the least to be trusted:
/// a search simulates such a case at the step check's finer step from the start.
pub fn resolves_either(
    integrator: Integrator,
    dt: f64,
    (stiffness, mass): (f64, f64),
    arm_mass: f64,
) -> bool {
    resolves(integrator, dt, (stiffness / mass).sqrt())
        || resolves(integrator, dt, (stiffness / (arm_mass + mass)).sqrt())
}

/// Whether the physics step `dt` of `integrator` resolves the frequency `omega` within 1%.
fn resolves(integrator: Integrator, dt: f64, omega: f64) -> bool {
    let omega_dt = omega * dt;
    omega_dt == 0.0
        || integrator
            .frequency_error(omega_dt)
            .is_some_and(|e| e.abs() <= RESOLVED)
}

impl super::Plan {
    /// Whether the physics step `dt` resolves a case's contact body or its contact with
    /// the arm at `q0` ([`resolves_either`]), the arm's apparent mass found once.
    pub fn step_resolves(&self, dt: f64) -> impl Fn(&super::CaseParams) -> bool + '_ {
        let q0 = &self.loaded.scenario.arm.q0;
        let arm_mass = (self.loaded.arm).apparent_mass(q0, &self.tool_support, &-self.outward);
        move |p| resolves_either(self.physics.integrator, dt, (p.stiffness, p.mass), arm_mass)
    }

    /// Whether the physics step `dt` resolves case `p`'s contact body's own ringing
    /// `sqrt(K_E / M_E)` within 1% (`testbench check`'s rule): where it does not, an
    /// impact's transient and a loop near its stability limit still depend on the step.
    pub fn body_resolved(&self, p: &super::CaseParams, dt: f64) -> bool {
        resolves(self.physics.integrator, dt, (p.stiffness / p.mass).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_case_is_unresolved_where_neither_its_body_nor_its_contact_is() {
        let r = Resolution {
            omega_dt: 1.0,
            frequency_error: None,
            integrator: Integrator::Trapezoidal,
        };
        let edge = r.largest_resolved_omega_dt();
        let (dt, arm) = (1e-3, 2.9);
        // the contact's mode at the edge of 1%, the body's own far above it
        let k = (edge / dt).powi(2) * (arm + 0.05);
        let at = |k: f64, m: f64| resolves_either(Integrator::Trapezoidal, dt, (k, m), arm);
        assert!(at(0.999 * k, 0.05));
        assert!(!at(1.001 * k, 0.05));
        // a heavy body resolves where a light one does not: its own ringing is slow
        let heavy = (edge / dt).powi(2) * 10.0;
        assert!(at(0.999 * heavy, 10.0));
        assert!(!at(1.001 * heavy, 0.05));
        // a massless body rings infinitely fast, and the contact's mode is the arm's alone;
        // an arm that cannot move along the normal has no contact mode to resolve
        assert!(at(1e3, 0.0));
        assert!(!at(1e8, 0.0));
        assert!(resolves_either(
            Integrator::Explicit,
            dt,
            (1e8, 1.0),
            f64::INFINITY
        ));
    }

    #[test]
    fn a_one_percent_frequency_error_is_at_the_series_estimate() {
        // trapezoidal: -(omega h)^2/12, explicit: +(omega h)^2/24, to leading order
        for (integrator, estimate) in [
            (Integrator::Trapezoidal, (12.0 * RESOLVED).sqrt()),
            (Integrator::Explicit, (24.0 * RESOLVED).sqrt()),
        ] {
            let r = Resolution {
                omega_dt: 1.0,
                frequency_error: None,
                integrator,
            };
            let found = r.largest_resolved_omega_dt();
            assert!(
                (found / estimate - 1.0).abs() < 0.02,
                "{integrator:?}: {found}"
            );
        }
    }
}
