//! What `testbench check` prints: the scenario as resolved into a plan.

use crate::run::{short, Metric, Plan, Resolution};
use crate::scenario::{RequirementSpec, Thresholds};
use crate::sim::CommandInterface;
use std::fmt::Write;

/// The scenario's thresholds as a user wrote them: the requirement's source, then each
/// explicit limit.
fn thresholds(th: &Thresholds) -> String {
    let requirement = th.requirement.as_ref().map(|r| match r {
        RequirementSpec::FromDesign => "requirement FromDesign (the design's W1)".to_string(),
        RequirementSpec::W1(text) => format!("requirement W1(\"{text}\")"),
    });
    let limits = Metric::of_task(true).into_iter().filter_map(|m| {
        let l = m.limit(th)?;
        Some(
            format!("{} <= {} {}", m.name(), short(l), m.unit())
                .trim_end()
                .to_string(),
        )
    });
    let all: Vec<String> = requirement.into_iter().chain(limits).collect();
    if all.is_empty() {
        "none".to_string()
    } else {
        all.join(", ")
    }
}

/// The design line of a synthesised compensator, and its warnings.
fn design_lines(out: &mut String, p: &Plan) {
    let Some(d) = p.design() else { return };
    let c = &d.analysis.conditions;
    let _ = writeln!(
        out,
        "  synthesised: lambda = {:.6}, ||W2 Tff|| = {:.6}, Psi = {:.6}, Gamma = {:.6}, nominal loop {}",
        d.lambda_opt,
        c.w2_t_ff.value,
        c.psi.value,
        c.gamma.value,
        if d.analysis.stable { "stable" } else { "UNSTABLE" }
    );
    if let Some(c) = p.cover() {
        let _ = writeln!(
            out,
            "  W2 = {} covers the environment box (order {}, margin {}, tightest at {:.6} rad/s; `testbench cover` explains)",
            c.w2, c.order, c.margin, c.tightest.omega
        );
    }
    for w in &d.analysis.warnings {
        let _ = writeln!(out, "  warning: {w}");
    }
}

/// The arm and the interface it is commanded in.
fn arm_lines(out: &mut String, p: &Plan) {
    let s = &p.loaded.scenario;
    let a = &p.loaded.arm;
    let _ = writeln!(
        out,
        "arm '{}': {} joints, tool '{}', q0 = {:?}",
        a.name,
        a.dof(),
        a.tool.link,
        s.arm.q0
    );
    let _ = writeln!(
        out,
        "command interface: {}",
        match s.arm.interface {
            CommandInterface::Effort => "joint torques (Effort)".to_string(),
            CommandInterface::Position(servo) => format!(
                "joint positions, the robot's servo at {} Hz, damping ratio {} (Position)",
                servo.bandwidth, servo.damping_ratio
            ),
            CommandInterface::Velocity(servo) => format!(
                "joint velocities, the robot's servo at {} Hz (Velocity)",
                servo.bandwidth
            ),
        }
    );
}

/// The nominal environment, the controller (the paper's loop and its design), the rates.
fn loop_lines(out: &mut String, p: &Plan) {
    let n = &p.nominal;
    let _ = writeln!(
        out,
        "nominal environment: M_E = {} kg, C_E = {} N s/m, K_E = {} N/m",
        n.mass, n.damping, n.stiffness
    );
    match p.control() {
        Some(c) => {
            let _ = writeln!(out, "G(s) = s^2 + {} s + {}", c.target.kv, c.target.kp);
            let _ = writeln!(out, "H(s) = {}", c.compensator);
        }
        None => {
            let _ = writeln!(out, "controller: {}", p.controller.describe());
        }
    }
    design_lines(out, p);
    let dt = p.loaded.scenario.dt();
    let r = &p.rates;
    let method = p
        .control()
        .map_or(String::new(), |c| format!(", {:?}", c.method));
    let _ = writeln!(
        out,
        "physics dt = {dt} s, control every {} step(s) ({} Hz), delay {}{method}",
        r.period_steps,
        1.0 / (dt * r.period_steps as f64),
        if r.delay { "one period" } else { "none" },
    );
    if p.physics.sensor_every > 1 {
        let _ = writeln!(
            out,
            "force sensor: a sample every {} step(s) ({} Hz), held in between",
            p.physics.sensor_every,
            1.0 / p.loaded.scenario.sensor_period()
        );
    }
}

/// Whether the physics step resolves the contact, and the step check.
fn step_lines(out: &mut String, p: &Plan) {
    let s = &p.loaded.scenario;
    let r = Resolution::of(&p.loaded);
    let _ = writeln!(
        out,
        "contact body: {:?} integration, omega_n dt = {} for the stiffest, lightest body (its resonance {})",
        r.integrator,
        short(r.omega_dt),
        r.describe_error(),
    );
    if let Some(w) = r.warning(&p.loaded) {
        let _ = writeln!(out, "{w}");
    }
    let check = &s.step_check;
    let fine = s.dt() / check.refine.0 as f64;
    let risks = r.risks(&p.loaded);
    if !risks.is_empty() {
        let _ = writeln!(out, "a coarse physics step is risky here:");
        for risk in &risks {
            let _ = writeln!(out, "  {risk}");
        }
    }
    if check.enabled {
        let _ = writeln!(
            out,
            "step check: the run simulates {} case(s) again at dt = {fine:e} s and fails when a verdict flips or a judged metric moves by more than {}% of its limit",
            check.cases.0,
            100.0 * check.tolerance.0
        );
    } else {
        let _ = writeln!(
            out,
            "step check: off (step_check.enabled is false): the verdicts are not checked at a finer step"
        );
    }
}

/// The least wall time per case, in hours, of which `check` warns.
const LONG_CASE_HOURS: f64 = 0.25;
/// Wall time of one physics step of the cheapest bundled arm (planar3, 6.3 us measured
/// from `tests/scenarios/quick.ron` at 1 s and at 20 s on one core), rounded down: a lower
/// bound for any arm.
const STEP_COST_US: f64 = 6.0;

/// The cases, their parameters, the force profile and what each case is judged by.
fn case_lines(out: &mut String, p: &Plan) {
    let s = &p.loaded.scenario;
    let _ = writeln!(
        out,
        "{} s per case, {} cases, seed {}",
        s.task.duration.0, p.cases, s.monte_carlo.seed
    );
    let steps = s.task.duration.0 / s.dt();
    let hours = steps * STEP_COST_US * 1e-6 / 3600.0;
    if hours > LONG_CASE_HOURS {
        let _ = writeln!(
            out,
            "warning: {steps:.2e} physics steps per case (duration / dt): at {STEP_COST_US} us a step, what the cheapest arm here takes, each case takes {} hours or more, {} core-hours for the {} cases",
            short(hours),
            short(hours * p.cases as f64),
            p.cases
        );
    }
    let _ = writeln!(out, "parameters:");
    for (name, param) in p.params.iter() {
        let _ = writeln!(out, "  {:<17} {param:?}", name.name());
    }
    for (name, value) in &p.controller_fixed {
        let _ = writeln!(
            out,
            "  {:<17} Fixed({value:?})",
            format!("controller.{name}")
        );
    }
    for c in &p.controller_params {
        let _ = writeln!(out, "  {:<17} {:?}", c.column(), c.param);
    }
    let _ = writeln!(out, "force profile: {:?}", s.task.force);
    if let Some(path) = &p.path {
        let (from, to) = path.cruise();
        let d = path.direction;
        let _ = writeln!(
            out,
            "motion: a line of {} m along [{}, {}, {}] (in the tangent plane) at {} m/s, \
             from {} s after contact, cruising from {} to {} s, at rest again at {} s",
            path.distance,
            short(d.x),
            short(d.y),
            short(d.z),
            path.speed,
            path.start,
            short(from),
            short(to),
            short(path.end())
        );
    }
    match (&p.shape, s.environment.surface.shape) {
        (Some(shape), _) => {
            let _ = writeln!(out, "surface: {}", describe_shape(shape));
        }
        (None, crate::scenario::SurfaceShape::Plane) => {}
        (None, shape) => {
            let _ = writeln!(
                out,
                "surface: {}; the tool does not touch through one sphere, so the linear \
                 prediction leaves the shape out (its motion metrics are a flat surface's): a \
                 disc's rim, say, meets a step off its centre by its footprint",
                shape.describe()
            );
        }
    }
    let _ = writeln!(out, "thresholds: {}", thresholds(&s.thresholds));
    if let Some(r) = &p.limits.requirement {
        let _ = writeln!(
            out,
            "requirement from W1 (|W1(0)| = {}, crossover {} rad/s) on the {} N step: steady_state <= {} N, settle_time <= {} s, force_rms <= that of {} N exp(-{} t) over each case's window",
            short(r.dc_gain),
            short(r.crossover),
            short(r.step),
            short(r.steady_state),
            short(r.settle_time),
            short(r.step),
            short(r.crossover)
        );
        if p.path.is_some() {
            let _ = writeln!(
                out,
                "  and while moving: moving_force_error <= {} N (the same steady state)",
                short(r.steady_state)
            );
        }
    }
}

/// The scenario as resolved: arm, nominal environment, loop, rates, cases, parameters.
pub fn describe(p: &Plan) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "scenario '{}' ({}): ok",
        p.loaded.scenario.name,
        p.loaded.path.display()
    );
    arm_lines(&mut out, p);
    loop_lines(&mut out, p);
    step_lines(&mut out, p);
    case_lines(&mut out, p);
    out
}

/// What the tool meets of a surface that is not flat, in words.
fn describe_shape(shape: &crate::run::SurfaceProfile) -> String {
    use crate::run::SurfaceProfile;
    match shape {
        SurfaceProfile::Step(e) => {
            let mut tool = format!(
                "the tool's sphere of {} m rolls over its corner along {} m of the path",
                e.radius,
                short(e.width())
            );
            // where a climbing sphere first meets the corner, from the normal
            let angle = (1.0 - e.height / e.radius)
                .clamp(-1.0, 1.0)
                .acos()
                .to_degrees();
            if e.height > 0.0 && angle > 30.0 {
                tool += &format!(
                    "; warning: the corner meets the sphere {} degrees from the normal, and \
                     pushes it back along the path, which the prediction (the surface's \
                     height alone) does not model: a corner this steep can jam the tool",
                    short(angle)
                );
            }
            format!(
                "a step of {} m ({}) across the path, {} m along it; {tool}",
                e.height,
                if e.height > 0.0 { "up" } else { "down" },
                e.at,
            )
        }
        SurfaceProfile::Cylinder { radius, tool } => {
            format!(
                "a convex cylinder of radius {radius} m, its axis across the path, its top where \
                 the tool touches; the tool's sphere of {tool} m keeps {} m from its axis",
                short(radius + tool)
            )
        }
    }
}
