//! From a loaded scenario to everything a case needs, resolved once: the controller and
//! the loop the theory models of it ([`law`], the paper's from [`design`]), the nominal
//! environment, the rates, the requirement and limits, the parameter table and the
//! number of cases; and which of its cases a run covers ([`selection`]).

mod admittance;
mod design;
mod draws;
mod environment;
mod field;
mod law;
mod limits;
mod metrics;
mod params;
mod rates;
mod resolution;
mod selection;
mod shape;

pub use admittance::AdmittanceModel;
pub use design::{CoverRequest, PaperLoop, Synthesis};
pub use draws::Draws;
pub use environment::uncertainty;
pub use law::Loop;
pub use limits::Limits;
pub use metrics::{short, Metric, Metrics, MotionMetrics};
pub use params::{CaseParams, ControllerParam, Parameter, PerParameter, MAX_CONTROLLER_PARAMS};
pub use rates::Rates;
pub use resolution::Resolution;
pub use selection::{case_count, case_indices, Shard, ShardParseError, MAX_CASES};
pub use shape::{EdgeProfile, SurfaceProfile};

use crate::control::{Approach, ControllerKind, Path};
use crate::lti::Tf;
use crate::robust::cover::Cover;
use crate::robust::envelope::{SearchRanges, Theory};
use crate::robust::sampled::{ControlLoop, Sampling};
use crate::robust::{Design, Environment};
use crate::scenario::{case_rng, Loaded, Param, ScenarioError};
use crate::sim::PhysicsSpec;
use nalgebra::{Point3, Vector3};

/// The path of `motion` on a surface of outward unit normal `outward`: its direction
/// projected into the tangent plane (the scenario's check has made sure it can be).
fn path_of(motion: &crate::scenario::MotionSpec, outward: &Vector3<f64>) -> Path {
    let crate::scenario::PathSpec::Line {
        direction,
        distance,
    } = &motion.path;
    let d = Vector3::from(direction.0);
    Path {
        direction: (d - outward * d.dot(outward)).normalize(),
        distance: distance.0,
        speed: motion.speed.0,
        blend: motion.blend.0,
        start: motion.start.0,
    }
}

/// The scenario's surface as its tool meets it, where it is not flat and the tool
/// touches through one sphere: a step whose corner the sphere rolls over, a cylinder it
/// rolls on. `Ok(None)` for a flat surface, and for a tool of another shape (a disc's
/// rim meets a step off its centre by its footprint: the prediction leaves the shape
/// out, and `check` says so). `Err` for a step whose corner the sphere would touch at
/// first contact, or still touch where the path ends.
fn surface_of(loaded: &Loaded) -> Result<Option<SurfaceProfile>, ScenarioError> {
    use crate::scenario::SurfaceShape;
    let s = &loaded.scenario;
    let sphere = match loaded.arm.contact_shapes().as_slice() {
        [one] => match one.shape {
            crate::model::Shape::Sphere { radius } => Some(radius),
            _ => None,
        },
        _ => None,
    };
    let (Some(radius), Some(motion)) = (sphere, &s.task.motion) else {
        return Ok(None);
    };
    let crate::scenario::PathSpec::Line { distance, .. } = &motion.path;
    match s.environment.surface.shape {
        SurfaceShape::Plane => Ok(None),
        SurfaceShape::Edge { height, at } => {
            let e = EdgeProfile {
                height,
                at: at.0,
                radius,
            };
            let w = e.width();
            let (touched, ends) = (
                height > 0.0 && at.0 < w,
                height < 0.0 && at.0 + w > distance.0,
            );
            if touched || ends {
                return Err(field::at(
                    loaded,
                    "environment.surface.shape",
                    format!(
                        "the tool's sphere of {radius} m touches a step of {height} m along {} m \
                         of path {} the line: with the line {} m along a path of {} m, it {}",
                        short(w),
                        if height > 0.0 { "before" } else { "after" },
                        at.0,
                        distance.0,
                        if touched {
                            "would rest on the corner at first contact"
                        } else {
                            "would still be on the corner where the path ends"
                        }
                    ),
                ));
            }
            Ok(Some(SurfaceProfile::Step(e)))
        }
        SurfaceShape::Cylinder { radius: r } => Ok(Some(SurfaceProfile::Cylinder {
            radius: r.0,
            tool: radius,
        })),
    }
}

/// `Err` when the arm at `q0` cannot move its tool along `direction`: the direction
/// leaves the span of its Jacobian's linear rows (a planar arm across its plane).
fn movable(loaded: &Loaded, direction: &Vector3<f64>) -> Result<(), ScenarioError> {
    let j = loaded.arm.jacobian(&loaded.scenario.arm.q0);
    let linear = j.fixed_rows::<3>(0).into_owned();
    let reach = linear
        .clone()
        .pseudo_inverse(1e-9)
        .map(|pinv| &linear * (pinv * direction))
        .unwrap_or_else(|_| Vector3::zeros());
    let off = (direction - reach).norm();
    if off > 1e-6 {
        return Err(field::at(
            loaded,
            "task.motion.path",
            format!(
                "the arm cannot move its tool along {:?} at q0: {:.3} of the unit direction \
                 lies outside the motions its joints give",
                direction.as_slice(),
                off
            ),
        ));
    }
    Ok(())
}

/// A scenario ready to run.
#[derive(Clone)]
pub struct Plan {
    /// The scenario and its arm.
    pub loaded: Loaded,
    /// When every case's controller runs: the physics step, the steps per control period,
    /// the delay.
    pub rates: Rates,
    /// The controller every case runs an instance of (the paper's with its force loop:
    /// `G`, `H(s)` and its discretisation, at [`Self::rates`]).
    pub controller: ControllerKind,
    /// The loop the linear theory models of the controller, which each case is predicted
    /// and its environment judged by.
    pub law: Loop,
    /// The physics settings of every case's world. `physics.sensor_every` is the physics
    /// steps per `sensor.rate`'s period (1 without it), times the factor a run's step
    /// check ([`Plan::refined`]) divides the scenario's step by: the force sensor samples
    /// at the scenario's rate whatever the physics step.
    pub physics: PhysicsSpec,
    /// The guarded approach every case's controller runs before contact.
    pub approach: Approach,
    /// The path along the surface every case's references follow once in contact.
    pub path: Option<Path>,
    /// The surface's shape along the path as the tool meets it, where it is not flat.
    pub shape: Option<SurfaceProfile>,
    /// The outward unit normal of the untilted surface.
    pub outward: Vector3<f64>,
    /// The tool's farthest point along the inward normal at `q0`, where each case's
    /// surface is placed from.
    pub tool_support: Point3<f64>,
    /// The design's nominal environment.
    pub nominal: Environment,
    /// Number of cases ([`Plan::set_cases`] changes it).
    pub cases: usize,
    /// Where the cases' random parameters come from.
    pub draws: Draws,
    /// The uncertain parameters.
    pub params: PerParameter<Param>,
    /// Grid sizes of the parameters (1 for random or fixed ones).
    pub grid_sizes: PerParameter<usize>,
    /// The controller's parameters set per case (an FMU's, an External program's),
    /// drawn or on a grid after the others.
    pub controller_params: Vec<ControllerParam>,
    /// The controller's fixed parameters, by name.
    pub controller_fixed: Vec<(String, f64)>,
    /// The limits each case is judged against.
    pub limits: Limits,
}

impl Plan {
    /// Resolves the scenario; design errors are scenario errors at the compensator.
    pub fn new(loaded: Loaded) -> Result<Self, ScenarioError> {
        let s = &loaded.scenario;
        let nominal = environment::nominal(&loaded);
        let (period_steps, _) = rates::control_period(&loaded);
        let dt = s.dt();
        let rates = Rates {
            dt,
            period_steps,
            delay: s.controller.timing().delay,
        };
        let params = params::param_table(&loaded);
        let params::Given {
            fixed: controller_fixed,
            drawn: controller_params,
        } = params::controller_params(&loaded)?;
        let grid_sizes = params.map(|p| p.grid().map_or(1, |g| g.len()));
        let cells = grid_cells(&grid_sizes, &controller_params);
        let cases = (s.monte_carlo.cases).unwrap_or(cells);
        let centre = CaseParams::from_fn(|p| params[p].centre());
        let outward = Vector3::from(s.environment.surface.normal.0).normalize();
        let tool_support = environment::tool_support(&loaded, -outward);
        let (controller, law) = law::controller(
            &loaded,
            (rates, nominal),
            &centre,
            (&outward, &tool_support),
        )?;
        let weights = match &law {
            Loop::Paper(p) => p.weights.as_ref(),
            _ => None,
        };
        let requirement = limits::requirement(&loaded, weights)?;
        let limits = Limits::new(s.thresholds.clone(), requirement, &s.task);
        let physics = PhysicsSpec {
            dt,
            integrator: s.task.integrator,
            actuators: s.arm.actuators,
            mesh_contact: s.arm.mesh_contact,
            sensor_every: (s.sensor_period() / dt).round() as usize,
            ..PhysicsSpec::default()
        };
        let approach = Approach {
            distance: (s.environment.surface.gap.0 - s.task.approach.margin).max(0.0),
            duration: s.task.approach.duration,
            speed: s.task.approach.speed,
        };
        let path = s.task.motion.as_ref().map(|m| path_of(m, &outward));
        if let Some(p) = &path {
            movable(&loaded, &p.direction)?;
        }
        let shape = surface_of(&loaded)?;
        let mc = &s.monte_carlo;
        let draws = Draws::of(
            mc.sampler,
            (&params, &controller_params),
            cases.div_ceil(cells),
            mc.seed,
        );
        Ok(Self {
            controller_params,
            controller_fixed,
            draws,
            rates,
            controller,
            law,
            physics,
            approach,
            path,
            shape,
            outward,
            tool_support,
            nominal,
            cases,
            params,
            grid_sizes,
            limits,
            loaded,
        })
    }

    /// The metrics its cases are measured by, in column order: the motion's too when the
    /// task has a path.
    pub fn metrics(&self) -> Vec<Metric> {
        Metric::of_task(self.path.is_some())
    }

    /// How much deeper the undeformed surface tilted by `tilt` lies along the inward
    /// normal, per metre of the path: `(n' . d) / (n' . n)` for the tilted outward normal
    /// `n'`, the untilted `n` and the path's direction `d` (0 without a path). At speed `v`
    /// the tool meets a depth ramp of slope `v` times this, `v tan(theta)` for a tilt about
    /// an axis across the path.
    pub fn surface_slope(&self, tilt: f64) -> f64 {
        let Some(path) = &self.path else {
            return 0.0;
        };
        let axis = Vector3::from(self.loaded.scenario.environment.surface.tilt_axis.0);
        let turn =
            nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(axis), tilt);
        let tilted = turn * self.outward;
        tilted.dot(&path.direction) / tilted.dot(&self.outward)
    }

    /// How much deeper the undeformed surface tilted by `tilt` lies under the tool along
    /// the inward normal than where the motion started, and its rate and acceleration, as
    /// functions of the time `t` s after first contact: the tilt's ramp
    /// ([`Plan::surface_slope`]) and the shape's profile (a step, a cylinder), as the tool
    /// travels the path.
    pub fn surface_depth(&self, tilt: f64) -> impl Fn(f64) -> [f64; 3] + '_ {
        let slope = self.surface_slope(tilt);
        move |t| {
            let Some(path) = &self.path else {
                return [0.0; 3];
            };
            let (s, v, a) = path.profile(t);
            let (z, dz, ddz) = self.shape.map_or((0.0, 0.0, 0.0), |e| e.at(s));
            // the shape's height is towards the robot: less deep
            [
                slope * s - z,
                slope * v - dz * v,
                slope * a - (ddz * v * v + dz * a),
            ]
        }
    }

    /// The paper's loop, when the plan runs the paper's controller.
    pub fn paper(&self) -> Option<&PaperLoop> {
        match &self.law {
            Loop::Paper(p) => Some(p),
            _ => None,
        }
    }

    /// The paper's force loop, which its controller runs, the linear prediction and the
    /// sampled-data analysis read: `G`, `H(s)` and its discretisation, at the rates.
    pub fn control(&self) -> Option<&ControlLoop> {
        match &self.controller {
            ControllerKind::TargetDynamics(c) => Some(&c.control),
            _ => None,
        }
    }

    /// The theory each case is judged against, for the paper's loop.
    pub fn theory(&self) -> Option<&Theory> {
        self.paper().map(|p| &p.theory)
    }

    /// The synthesis report, when `H` was synthesised.
    pub fn design(&self) -> Option<&Design> {
        self.paper()?.design.as_ref()
    }

    /// The design's weights `(W1, W2)`, when `H` was synthesised.
    pub fn weights(&self) -> Option<&(Tf, Tf)> {
        self.paper()?.weights.as_ref()
    }

    /// How `W2` covers the scenario's environment box, when the scenario asks for a cover.
    pub fn cover(&self) -> Option<&Cover> {
        self.paper()?.cover.as_ref()
    }

    /// The admittance controller's linear loop, which each case is predicted with.
    pub fn admittance(&self) -> Option<&AdmittanceModel> {
        match &self.law {
            Loop::Admittance(a) => Some(a),
            _ => None,
        }
    }

    /// The sampled parameters of case `index`. Grid parameters take the case's position in
    /// the full factorial (mixed radix, first parameter fastest, the controller's after
    /// the others); the others are drawn from the case's own generator, the controller's
    /// after the others.
    pub fn case_params(&self, index: usize) -> CaseParams {
        let cells = grid_cells(&self.grid_sizes, &self.controller_params);
        match &self.draws {
            Draws::Random => {}
            Draws::Design(d) => {
                let u = d.point(index / cells);
                let params = (&self.params, self.controller_params.as_slice());
                return draws::at_point(params, &self.grid_sizes, &u, index % cells);
            }
            Draws::Points(points) => return points[index],
        }
        let mut rng = case_rng(self.loaded.scenario.monte_carlo.seed, index);
        let mut rest = index;
        CaseParams::from_fn(|p| {
            let size = self.grid_sizes[p];
            let k = rest % size;
            rest /= size;
            self.params[p].sample(&mut rng, k)
        })
        .with_controller(self.controller_params.len(), |k| {
            let c = &self.controller_params[k];
            let size = c.grid_size();
            let i = rest % size;
            rest /= size;
            c.param.sample(&mut rng, i)
        })
    }

    /// How the controller samples case `params`' loop: the plan's rate, discretisation and
    /// delay, with the case's own force-gain error and sensor filter.
    pub fn sampling(&self, params: &CaseParams) -> Option<Sampling> {
        let r = &self.rates;
        let sensor = params.sensor_model(r.dt, 0.0).lag(r.period_steps);
        Some(Sampling {
            sensor,
            ..self.theory()?.sampling
        })
    }

    /// The nominal case: every parameter at the centre of its range.
    pub fn nominal_params(&self) -> CaseParams {
        CaseParams::from_fn(|p| self.params[p].centre())
            .with_controller(self.controller_params.len(), |k| {
                self.controller_params[k].param.centre()
            })
    }

    /// The seed of case `index`'s own randomness (sensor noise): a search's candidates
    /// share the first case's (common random numbers, so that a candidate's margin is a
    /// function of its parameters alone).
    pub fn case_seed(&self, index: usize) -> u64 {
        let index = match self.draws {
            Draws::Points(_) => 0,
            _ => index,
        };
        self.loaded
            .scenario
            .monte_carlo
            .seed
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ index as u64
    }

    /// The same plan with a physics step `factor` times finer: the same cases, controller
    /// and control period (`factor` times as many physics steps to it), and the same force
    /// sensor, which keeps sampling at the scenario's step. For the step check
    /// ([`super::StepCheck`]).
    pub fn refined(&self, factor: usize) -> Self {
        let mut fine = self.clone();
        let dt = self.loaded.scenario.dt() / factor as f64;
        fine.loaded.scenario.task.dt = Some(crate::scenario::Positive(dt));
        fine.rates.dt = dt;
        fine.rates.period_steps *= factor;
        if let ControllerKind::TargetDynamics(c) = &mut fine.controller {
            c.control.dt = dt;
            c.control.period_steps = fine.rates.period_steps;
        }
        fine.physics.dt = dt;
        fine.physics.sensor_every *= factor;
        // the reruns' stderr would overwrite the cases' own logs
        if let ControllerKind::External(spec) = &mut fine.controller {
            spec.log_dir = None;
        }
        fine
    }

    /// The same plan with another controller in every case. The linear theory models
    /// only the built-in controllers' loops, so the plan keeps no loop: the cases' theory
    /// columns read n/a. The scenario's limits and requirement stay.
    pub fn with_controller(mut self, controller: ControllerKind) -> Self {
        self.controller = controller;
        self.law = Loop::Opaque;
        self
    }

    /// The same plan with `n` cases (a Latin hypercube is drawn again for them).
    pub fn set_cases(&mut self, n: usize) {
        self.cases = n;
        if let Draws::Design(_) = self.draws {
            let mc = &self.loaded.scenario.monte_carlo;
            let points = n.div_ceil(grid_cells(&self.grid_sizes, &self.controller_params));
            let dims = (&self.params, self.controller_params.as_slice());
            self.draws = Draws::of(mc.sampler, dims, points, mc.seed);
        }
    }

    /// The same plan whose cases are `points`, case `i` the `i`-th, each with the first
    /// case's sensor noise: a search's candidates.
    pub fn with_points(mut self, points: Vec<CaseParams>) -> Self {
        self.cases = points.len();
        self.draws = Draws::Points(std::sync::Arc::new(points));
        self
    }

    /// The stiffness and damping ranges the envelopes are searched over: the sampled
    /// ranges, widened around the nominal ([`SearchRanges::around`]).
    pub fn search_ranges(&self) -> SearchRanges {
        SearchRanges::around(
            &self.nominal,
            self.params[Parameter::Stiffness].range(),
            self.params[Parameter::Damping].range(),
        )
    }
}

/// The number of cells of the full factorial grid of the parameters and the
/// controller's (1 without grids).
fn grid_cells(grid_sizes: &PerParameter<usize>, controller: &[ControllerParam]) -> usize {
    let scenario: usize = grid_sizes.iter().map(|(_, n)| n).product();
    let controller: usize = controller.iter().map(ControllerParam::grid_size).product();
    (scenario * controller).max(1)
}
