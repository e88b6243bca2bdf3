//! From a loaded scenario to everything a case needs: the compensator (synthesised at
//! load time when asked), the nominal environment, the number of cases, the grid.

use crate::lti::{parse_tf, Method, Tf};
use crate::robust::envelope::{Sampling, Theory};
use crate::robust::{synthesize, Design, Environment, Problem, Route, TargetDynamics};
use crate::scenario::{locate, CompensatorSpec, Discretization, Loaded, Param, ScenarioError};
use num_complex::Complex64;

/// A scenario ready to run.
pub struct Prepared {
    /// The scenario and its arm.
    pub loaded: Loaded,
    /// The continuous compensator `H(s)`.
    pub compensator: Tf,
    /// The synthesis report, when `H` was synthesised.
    pub design: Option<Design>,
    /// The design's nominal environment.
    pub nominal: Environment,
    /// `G(s)`.
    pub target: TargetDynamics,
    /// Discretisation method for `H`.
    pub method: Method,
    /// Physics steps per control period.
    pub period_steps: usize,
    /// Number of cases.
    pub cases: usize,
    /// The uncertain parameters in sampling order, with their names.
    pub params: Vec<(&'static str, Param)>,
    /// Grid sizes of the parameters (1 for random or fixed ones).
    pub grid_sizes: Vec<usize>,
    /// The theory each case is judged against.
    pub theory: Theory,
}

/// Names of the sampled parameters, in the order they are drawn (the columns of
/// `cases.csv`).
pub const PARAM_NAMES: [&str; 8] = [
    "stiffness",
    "damping",
    "mass",
    "friction",
    "surface_offset",
    "surface_tilt",
    "mass_error",
    "force_gain_error",
];

impl Prepared {
    /// Resolves the compensator and the sampling plan; design errors are scenario errors.
    pub fn new(loaded: Loaded) -> Result<Self, ScenarioError> {
        let s = &loaded.scenario;
        let at = |field: &str, message: String| ScenarioError {
            file: loaded.path.display().to_string(),
            position: locate(&loaded.text, field),
            path: field.to_string(),
            message,
        };
        let env = &s.environment;
        let nominal = match env.nominal {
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
        };
        let target = TargetDynamics {
            kp: s.controller.kp.0,
            kv: s.controller.kv.0,
        };
        let field = "controller.compensator";
        let parse = |name: &str, text: &str| {
            parse_tf(text).map_err(|e| {
                at(
                    &format!("{field}.{name}"),
                    format!("\"{text}\": {} at column {}", e.message, e.position + 1),
                )
            })
        };
        let mut weight2 = None;
        let (compensator, design) = match &s.controller.compensator {
            CompensatorSpec::Synthesize {
                w1,
                w2,
                tau,
                paper_route,
            } => {
                let problem = Problem {
                    w1: parse("w1", w1)?,
                    w2: parse("w2", w2)?,
                    env: nominal,
                    g: target,
                    tau: tau.0,
                };
                let route = if *paper_route {
                    Route::Paper { cancel_tol: 0.02 }
                } else {
                    Route::Exact
                };
                let d = synthesize(&problem, route).map_err(|e| at(field, e.to_string()))?;
                weight2 = Some(problem.w2);
                (d.h.clone(), Some(d))
            }
            CompensatorSpec::Zpk { gain, zeros, poles } => {
                let c = |v: &[(f64, f64)]| {
                    v.iter()
                        .map(|&(re, im)| Complex64::new(re, im))
                        .collect::<Vec<_>>()
                };
                let (z, p) = (c(zeros), c(poles));
                for (name, roots) in [("zeros", &z), ("poles", &p)] {
                    let symmetric = roots.iter().all(|r| {
                        r.im == 0.0
                            || roots
                                .iter()
                                .any(|q| (q - r.conj()).norm() <= 1e-12 * r.norm())
                    });
                    if !symmetric || roots.iter().any(|r| !r.re.is_finite() || !r.im.is_finite()) {
                        return Err(at(
                            &format!("{field}.Zpk.{name}"),
                            "complex roots must come with their conjugates".into(),
                        ));
                    }
                }
                (Tf::new(*gain, z, p), None)
            }
            CompensatorSpec::Tf(text) => (parse("Tf", text)?, None),
            CompensatorSpec::Integral(ki) => {
                (Tf::new(*ki, vec![], vec![Complex64::new(0.0, 0.0)]), None)
            }
            CompensatorSpec::Pi { kp, ki } => (
                Tf::constant(*kp).add(&Tf::new(*ki, vec![], vec![Complex64::new(0.0, 0.0)])),
                None,
            ),
            CompensatorSpec::None => (Tf::constant(0.0), None),
        };
        if !compensator.is_proper() {
            return Err(at(
                field,
                format!("the compensator {compensator} is not proper: it cannot run as a filter"),
            ));
        }
        let dt = s.task.dt.0;
        let period_steps = s
            .controller
            .control_rate
            .map_or(1, |r| (1.0 / (r.0 * dt)).round() as usize);
        let method = match s.controller.discretization {
            Discretization::Tustin => Method::Tustin { prewarp: None },
            Discretization::TustinPrewarp(w) => {
                let nyquist = std::f64::consts::PI / (dt * period_steps as f64);
                if !(w > 0.0 && w < nyquist) {
                    return Err(at("controller.discretization", format!("prewarp frequency {w} rad/s must be in (0, {nyquist:.1}) (the Nyquist frequency)")));
                }
                Method::Tustin { prewarp: Some(w) }
            }
            Discretization::Matched => Method::Matched,
        };
        let params: Vec<(&'static str, Param)> = PARAM_NAMES
            .iter()
            .zip([
                &env.stiffness.0,
                &env.damping.0,
                &env.mass.0,
                &env.friction.0,
                &env.surface.offset.0,
                &env.surface.tilt.0,
                &s.arm.mass_error.0,
                &s.controller.force_gain_error.0,
            ])
            .map(|(n, p)| (*n, p.clone()))
            .collect();
        let grid_sizes: Vec<usize> = params
            .iter()
            .map(|(_, p)| p.grid().map_or(1, |g| g.len()))
            .collect();
        let grid_total: usize = grid_sizes.iter().product();
        let cases = s.monte_carlo.cases.unwrap_or(grid_total);
        let theory = Theory {
            nominal,
            g: target,
            h: compensator.clone(),
            w2: weight2,
            sampling: Sampling {
                period: dt * period_steps as f64,
                method,
                delay: s.controller.delay,
            },
        };
        Ok(Self {
            theory,
            compensator,
            design,
            nominal,
            target,
            method,
            period_steps,
            cases,
            params,
            grid_sizes,
            loaded,
        })
    }

    /// The sampled parameters of case `index`, in [`PARAM_NAMES`] order. Grid parameters
    /// take the case's position in the full factorial (mixed radix, first parameter
    /// fastest); the others are drawn from the case's own generator.
    pub fn case_params(&self, index: usize) -> Vec<f64> {
        let mut rng = crate::scenario::case_rng(self.loaded.scenario.monte_carlo.seed, index);
        let mut rest = index;
        self.params
            .iter()
            .zip(&self.grid_sizes)
            .map(|((_, p), &size)| {
                let k = rest % size;
                rest /= size;
                p.sample(&mut rng, k)
            })
            .collect()
    }
}

/// What `testbench check` prints: the scenario as resolved.
pub fn describe(p: &Prepared) -> String {
    use std::fmt::Write;
    let s = &p.loaded.scenario;
    let a = &p.loaded.arm;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "scenario '{}' ({}): ok",
        s.name,
        p.loaded.path.display()
    );
    let _ = writeln!(
        out,
        "arm '{}': {} joints, tool '{}', q0 = {:?}",
        a.name,
        a.dof(),
        a.tool.link,
        s.arm.q0
    );
    let n = &p.nominal;
    let _ = writeln!(
        out,
        "nominal environment: M_E = {} kg, C_E = {} N s/m, K_E = {} N/m",
        n.mass, n.damping, n.stiffness
    );
    let _ = writeln!(out, "G(s) = s^2 + {} s + {}", p.target.kv, p.target.kp);
    let _ = writeln!(out, "H(s) = {}", p.compensator);
    if let Some(d) = &p.design {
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
        for w in &d.analysis.warnings {
            let _ = writeln!(out, "  warning: {w}");
        }
    }
    let dt = s.task.dt.0;
    let _ = writeln!(
        out,
        "physics dt = {dt} s, control every {} step(s) ({} Hz), delay {}, {:?}",
        p.period_steps,
        1.0 / (dt * p.period_steps as f64),
        if s.controller.delay {
            "one period"
        } else {
            "none"
        },
        p.method
    );
    let _ = writeln!(
        out,
        "{} s per case, {} cases, seed {}",
        s.task.duration.0, p.cases, s.monte_carlo.seed
    );
    let _ = writeln!(out, "parameters:");
    for (name, param) in &p.params {
        let _ = writeln!(out, "  {name:<17} {param:?}");
    }
    let _ = writeln!(out, "force profile: {:?}", s.task.force);
    let _ = writeln!(out, "thresholds: {:?}", s.thresholds);
    out
}
