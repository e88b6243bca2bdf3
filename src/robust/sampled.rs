//! The sampled-data closed loop the controller really runs along the contact normal:
//! its stability (the eigenvalues of its one-period map) and its force response in time,
//! the linear prediction each simulated case is compared with.
//!
//! With exact model cancellation, and the contact force cancelled as it acts, the tool
//! would obey the commanded target dynamics, `xdd = a`, with
//! `a = K_v (0 - xd) + K_p (x_d - x) - h * (f_s - f_d)` (eq 4); the environment in contact
//! gives `f_s = M_E xdd + C_E xd + K_E (x - x_0)` (eq 5-6). The controller computes its
//! torques every control period and holds them, so between instants the arm's apparent
//! mass along the normal is driven in series with the body, with the force read at the
//! last instant cancelled (`HeldStep`). This is the sampled-data version of
//! `G x_e = H (f_s - f_d)`; its frequency response is `T_ff` of the design core when the
//! control period goes to zero.

use super::envelope::{least_damping, LoopStability};
use super::plant::{Environment, TargetDynamics};
use crate::lti::{DiscreteTf, Method, StateSpace, Tf};
use nalgebra::{DMatrix, Matrix2, Matrix4, RowVector2, Vector2};

/// How the controller samples the loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sampling {
    /// Control period, s.
    pub period: f64,
    /// Discretisation of `H`.
    pub method: Method,
    /// One period of delay between measurement and acceleration.
    pub delay: bool,
    /// What the controller's force reading adds to the loop.
    pub sensor: SensorLag,
    /// The arm's apparent mass along the contact normal, kg (`HeldStep`); infinite for
    /// a tool that follows the commanded acceleration exactly.
    pub arm_mass: f64,
}

/// The force reading's effect on the loop's dynamics: its gain (`1 +` the force-gain
/// error) and the sensor's first-order low-pass filter, `s <- s + alpha (f - s)` once
/// per integration step, `steps` times a control period (bias, tare and noise move no
/// pole).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorLag {
    /// `1 +` the force-gain error.
    pub gain: f64,
    /// The filter's update factor per integration step and the steps per control period.
    pub filter: Option<(f64, usize)>,
}

impl SensorLag {
    /// The true force, read exactly.
    pub const IDEAL: Self = Self {
        gain: 1.0,
        filter: None,
    };
}

/// The tool and the body in contact over one integration step `h` of held inputs: the
/// commanded acceleration `u_a` and the force `u_f` the torques cancel. The held torques
/// drive the arm's apparent mass `Λ` along the normal in series with the body,
/// `(Λ + M_E) xdd + C_E xd + K_E x = Λ u_a + u_f`, and the sensor reads
/// `f = M_E xdd + C_E xd + K_E x`; integrated exactly (the matrix exponential). With
/// `Λ = ∞` the tool follows `u_a` exactly, `xdd = u_a`, the paper's model.
#[derive(Clone, Copy, Debug)]
struct HeldStep {
    /// `(x, xd)` after the step from `(x, xd)` before it.
    phi: Matrix2<f64>,
    /// `(x, xd)` after the step from `(u_a, u_f)`.
    gamma: Matrix2<f64>,
    /// The force from `(x, xd)` and from `(u_a, u_f)`.
    force_state: RowVector2<f64>,
    force_input: RowVector2<f64>,
}

impl HeldStep {
    fn new(env: &Environment, arm_mass: f64, h: f64) -> Self {
        let Environment {
            mass,
            damping,
            stiffness,
        } = *env;
        // 1 / (Λ + M_E) and Λ / (Λ + M_E)
        let c = if arm_mass.is_finite() {
            1.0 / (arm_mass + mass)
        } else {
            0.0
        };
        let r = 1.0 - mass * c;
        #[rustfmt::skip]
        let augmented = Matrix4::new(
            0.0, 1.0, 0.0, 0.0,
            -stiffness * c, -damping * c, r, c,
            0.0, 0.0, 0.0, 0.0,
            0.0, 0.0, 0.0, 0.0,
        ) * h;
        let e = augmented.exp();
        Self {
            phi: e.fixed_view::<2, 2>(0, 0).into(),
            gamma: e.fixed_view::<2, 2>(0, 2).into(),
            force_state: RowVector2::new(r * stiffness, r * damping),
            force_input: RowVector2::new(r * mass, mass * c),
        }
    }
}

/// The sampled-data loop the controller runs: the tool and the body under held inputs
/// (`HeldStep`), the force reading, the discretised `H`, the position feedback `K_p`,
/// `K_v`, the cancelled force, and the optional delay. Stable when every eigenvalue of
/// its one-period map is inside the unit circle.
pub fn sampled_stability(
    env: &Environment,
    g: &TargetDynamics,
    h: &Tf,
    sampling: &Sampling,
) -> LoopStability {
    let t = sampling.period;
    let sos = DiscreteTf::from_continuous(h, t, sampling.method).to_sos();
    let StateSpace {
        a: ah,
        b: bh,
        c: ch,
        d: dh,
    } = StateSpace::from_sos(&sos);
    let nh = ah.nrows();
    let lag = sampling.sensor;
    let steps = lag.filter.map_or(1, |(_, steps)| steps);
    let held = HeldStep::new(env, sampling.arm_mass, t / steps as f64);
    // states: x, xd, the inputs (u_a, u_f) held over the last period, H's states, with a
    // delay the queued inputs, with a filter its state
    let extra = 2 * usize::from(sampling.delay);
    let n = 4 + nh + extra + usize::from(lag.filter.is_some());
    let (ix, iv, iu, ih, iq, is) = (0, 1, 2, 4, 4 + nh, 4 + nh + extra);
    let unit = |i: usize| {
        let mut r = DMatrix::<f64>::zeros(1, n);
        r[(0, i)] = 1.0;
        r
    };
    // the force after the last period, from the state and the inputs held over it
    let force = |x: &DMatrix<f64>, v: &DMatrix<f64>, ua: &DMatrix<f64>, uf: &DMatrix<f64>| {
        x * held.force_state[0]
            + v * held.force_state[1]
            + ua * held.force_input[0]
            + uf * held.force_input[1]
    };
    // the controller's reading times the gain: the force, or the filter's state
    let y = match lag.filter {
        None => force(&unit(ix), &unit(iv), &unit(iu), &unit(iu + 1)),
        Some(_) => unit(is),
    } * lag.gain;
    // H's output C_H w + D_H y; the command a = -K_v xd - K_p x - H's output, and the
    // force the torques cancel, the reading
    let mut a_cmd = unit(ix) * -g.kp - unit(iv) * g.kv - &y * dh;
    for k in 0..nh {
        a_cmd -= unit(ih + k) * ch[(0, k)];
    }
    let (ua, uf) = if sampling.delay {
        (unit(iq), unit(iq + 1))
    } else {
        (a_cmd.clone(), y.clone())
    };
    let mut m = DMatrix::<f64>::zeros(n, n);
    for r in 0..nh {
        let mut row = &y * bh[(r, 0)];
        for k in 0..nh {
            row[(0, ih + k)] += ah[(r, k)];
        }
        m.set_row(ih + r, &row.row(0));
    }
    if sampling.delay {
        m.set_row(iq, &a_cmd.row(0));
        m.set_row(iq + 1, &y.row(0));
    }
    m.set_row(iu, &ua.row(0));
    m.set_row(iu + 1, &uf.row(0));
    // the tool and the body over the period, step by step for the filter
    let (mut x, mut v) = (unit(ix), unit(iv));
    let mut s = lag.filter.map(|(alpha, _)| (alpha, unit(is)));
    for _ in 0..steps {
        let (px, pv) = (x.clone(), v.clone());
        x = &px * held.phi[(0, 0)] + &pv * held.phi[(0, 1)];
        x += &ua * held.gamma[(0, 0)] + &uf * held.gamma[(0, 1)];
        v = &px * held.phi[(1, 0)] + &pv * held.phi[(1, 1)];
        v += &ua * held.gamma[(1, 0)] + &uf * held.gamma[(1, 1)];
        if let Some((alpha, s)) = s.as_mut() {
            *s = &*s * (1.0 - *alpha) + force(&x, &v, &ua, &uf) * *alpha;
        }
    }
    m.set_row(ix, &x.row(0));
    m.set_row(iv, &v.row(0));
    if let Some((_, s)) = s {
        m.set_row(is, &s.row(0));
    }
    let eig = m.complex_eigenvalues();
    let stable = eig.iter().all(|z| z.norm() < 1.0);
    let poles = eig.iter().filter(|z| z.norm() > 0.0).map(|z| z.ln() / t);
    LoopStability {
        stable,
        least_damping: least_damping(poles),
    }
}

/// The loop to predict.
#[derive(Clone, Debug)]
pub struct LinearLoop {
    /// The environment.
    pub env: Environment,
    /// The force loop the controller runs.
    pub control: ControlLoop,
    /// What the controller reads of the contact force.
    pub sensor: SensorModel,
    /// The arm's apparent mass along the contact normal, kg (`HeldStep`); infinite for
    /// a tool that follows the commanded acceleration exactly.
    pub arm_mass: f64,
    /// What the controller's inexact model of the arm does to the acceleration it
    /// commands.
    pub model: ModelError,
}

/// What a model of the arm's masses and inertias off by a factor `1 + e`
/// (`M_hat = (1 + e) M`, `v_hat = (1 + e) v`, eq 3) does along the normal: the torques
/// `M_hat qdd_c + v_hat` give the arm at rest `qdd = (1 + e) qdd_c + e M^-1 g`, so the tool
/// gets `(1 + e) a + d` for the commanded `a`, with `d = e w^T M^-1 g` (`w = J^T n`) the
/// gravity model's error. The contact force's cancellation `J^T f` is exact either way.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelError {
    /// `1 + e`.
    pub gain: f64,
    /// `d`, m/s^2 along the inward normal.
    pub bias: f64,
}

impl ModelError {
    /// An exact model.
    pub const EXACT: Self = Self {
        gain: 1.0,
        bias: 0.0,
    };
}

/// The force loop as the controller runs it: the target dynamics `G` (eq 2), the
/// compensator `H` and its discretisation, the physics step, the control period in
/// physics steps, and the optional one-period delay. The controller, the linear
/// prediction ([`LinearLoop`]) and the sampled-data analysis ([`Sampling`]) all read this
/// one description, which a run resolves once.
#[derive(Clone, Debug, PartialEq)]
pub struct ControlLoop {
    /// `K_p`, `K_v`.
    pub target: TargetDynamics,
    /// The continuous compensator `H(s)`.
    pub compensator: Tf,
    /// Its discretisation.
    pub method: Method,
    /// Integration step, s (the physics step).
    pub dt: f64,
    /// Integration steps per control period.
    pub period_steps: usize,
    /// One control period of delay.
    pub delay: bool,
}

impl ControlLoop {
    /// The control period, s.
    pub fn period(&self) -> f64 {
        self.dt * self.period_steps as f64
    }

    /// How the loop samples, with the force reading's `sensor` dynamics, on an arm of
    /// apparent mass `arm_mass` along the normal.
    pub fn sampling(&self, sensor: SensorLag, arm_mass: f64) -> Sampling {
        Sampling {
            period: self.period(),
            method: self.method,
            delay: self.delay,
            sensor,
            arm_mass,
        }
    }
}

/// What the controller reads of the contact force `f`: `gain` times the sensor's reading,
/// less the controller's `tare`, where the reading is `f + bias` through an optional
/// first-order low-pass filter `s <- s + alpha (f + bias - s)`, updated every
/// integration step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorModel {
    /// `1 +` the force-gain error.
    pub gain: f64,
    /// The sensor's bias, N.
    pub bias: f64,
    /// The filter's update factor per integration step (none: no filter).
    pub alpha: Option<f64>,
    /// What the controller subtracts from `gain` times the reading, N.
    pub tare: f64,
}

impl SensorModel {
    /// What the reading adds to the loop's dynamics, its filter updated `period_steps`
    /// times a control period (bias and tare move no pole).
    pub fn lag(&self, period_steps: usize) -> SensorLag {
        SensorLag {
            gain: self.gain,
            filter: self.alpha.map(|a| (a, period_steps)),
        }
    }

    /// The true force, read exactly.
    pub const IDEAL: Self = Self {
        gain: 1.0,
        bias: 0.0,
        alpha: None,
        tare: 0.0,
    };
}

/// The initial state at first contact, in the controller's depth coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactStart {
    /// Depth of the tool when force control starts, m.
    pub x: f64,
    /// Its velocity along the inward normal, m/s.
    pub v: f64,
    /// The frozen position target, m.
    pub x_d: f64,
    /// Depth of the undeformed surface, m.
    pub x0: f64,
    /// The sensor's reading then, N: the filter's state, when there is a filter.
    pub sensed: f64,
}

impl ContactStart {
    /// At rest on the undeformed surface, with the position target there.
    pub const AT_REST: Self = Self {
        x: 0.0,
        v: 0.0,
        x_d: 0.0,
        x0: 0.0,
        sensed: 0.0,
    };
}

/// The undeformed surface under the tool as the tool moves along it: its depth along the
/// inward normal from where it was at contact, that depth's rate and its acceleration,
/// at a time since contact. A tilt `theta` under a tool at speed `v` is a ramp of slope
/// `v tan(theta)`.
pub type SurfaceMotion<'a> = &'a dyn Fn(f64) -> [f64; 3];

/// A surface that stays where it is.
pub const STILL: SurfaceMotion<'static> = &|_| [0.0; 3];

impl LinearLoop {
    /// The predicted force `f_s(t)` at each of `steps` integration steps after contact,
    /// for the desired force `f_d(t)` (time since contact). The controller reads the force
    /// through [`SensorModel`] and cancels what it reads; a filter starts from the reading
    /// at contact, a memoryless sensor from the loop's own force.
    pub fn force_response(
        &self,
        start: ContactStart,
        f_d: impl Fn(f64) -> f64,
        steps: usize,
    ) -> Vec<f64> {
        self.force_response_on(start, f_d, STILL, steps)
    }

    /// [`Self::force_response`] with the undeformed surface moving under the tool as
    /// `surface` says. The loop's state is the body's own, the depth below the moving
    /// surface: the tool's depth is that plus the surface's, and the surface's mean
    /// acceleration over each integration step (the change of its rate over the step) is
    /// taken off the held acceleration (`ẍ = ÿ + ẍ_0`), so that a kink in the surface's
    /// path changes the depth's rate as it does the body's.
    pub fn force_response_on(
        &self,
        start: ContactStart,
        f_d: impl Fn(f64) -> f64,
        surface: SurfaceMotion<'_>,
        steps: usize,
    ) -> Vec<f64> {
        let c = &self.control;
        let mut filter = DiscreteTf::from_continuous(&c.compensator, c.period(), c.method)
            .to_sos()
            .filter();
        let held = HeldStep::new(&self.env, self.arm_mass, c.dt);
        // depth below the undeformed surface and its rate; the inputs held
        let [_, rate0, _] = surface(0.0);
        let mut state = Vector2::new(start.x - start.x0, start.v - rate0);
        let mut inputs = Vector2::zeros();
        let mut queued: Option<Vector2<f64>> = None;
        let force =
            |s: &Vector2<f64>, u: &Vector2<f64>| (held.force_state * s + held.force_input * u)[0];
        let sensor = self.sensor;
        let read = |f: f64| f + sensor.bias;
        let mut reading = match sensor.alpha {
            Some(_) => start.sensed,
            None => read(force(&state, &inputs)),
        };
        let mut out = Vec::with_capacity(steps);
        // the surface's rate at the step's start (its end's, once the step is taken)
        let mut rate_before = rate0;
        for n in 0..steps {
            if n % c.period_steps == 0 {
                let t = n as f64 * c.dt;
                let sensed = sensor.gain * reading - sensor.tare;
                let h = filter.step(sensed - f_d(t));
                let [depth, rate, _] = surface(t);
                let (x, v) = (state[0] + start.x0 + depth, state[1] + rate);
                let a = c.target.kv * (0.0 - v) + c.target.kp * (start.x_d - x) - h;
                let fresh = Vector2::new(self.model.gain * a + self.model.bias, sensed);
                inputs = if c.delay {
                    queued.replace(fresh).unwrap_or(inputs)
                } else {
                    fresh
                };
            }
            // the surface's mean acceleration over the step, the change of its rate: a
            // kink in its path (a step's corner) changes the rate at once
            let rate_after = surface((n + 1) as f64 * c.dt)[1];
            let relative = inputs - Vector2::new((rate_after - rate_before) / c.dt, 0.0);
            rate_before = rate_after;
            state = held.phi * state + held.gamma * relative;
            let f = force(&state, &relative);
            reading = match sensor.alpha {
                Some(alpha) => reading + alpha * (read(f) - reading),
                None => read(f),
            };
            out.push(f);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The loop on a pure stiffness of 1e5 N/m with the paper's `G`, at 1 kHz control
    /// and 10 integration steps per period.
    fn stiffness_loop(compensator: Tf, delay: bool) -> LinearLoop {
        LinearLoop {
            env: Environment::stiffness(1e5),
            control: ControlLoop {
                target: TargetDynamics {
                    kp: 1600.0,
                    kv: 80.0,
                },
                compensator,
                method: Method::Tustin { prewarp: None },
                dt: 1e-4,
                period_steps: 10,
                delay,
            },
            sensor: SensorModel::IDEAL,
            arm_mass: f64::INFINITY,
            model: ModelError::EXACT,
        }
    }

    /// With a small period the sampled loop's step response approaches the continuous
    /// `T_ff = P H / (1 + P H)` of the design core; checked at the final value.
    #[test]
    fn integral_controller_tracks_and_matches_the_static_gain() {
        let lp = stiffness_loop(Tf::from_real(0.05, &[], &[0.0]), false);
        let f = lp.force_response(ContactStart::AT_REST, |_| 10.0, 200_000);
        assert!((f[f.len() - 1] - 10.0).abs() < 1e-6, "{}", f[f.len() - 1]);
    }

    /// A surface moving away at `r` under an integral force loop `H = k_i / s`: in the
    /// steady state the tool follows at `r`, so `K_p x` falls at `K_p r` and `h` must
    /// fall with it, `k_i (f_s - f_d) = -K_p r`: the force lags by `K_p r / k_i`, whatever
    /// the stiffness.
    #[test]
    fn a_surface_ramp_leaves_the_force_error_kp_r_over_ki() {
        let ki = 0.05;
        let lp = stiffness_loop(Tf::from_real(ki, &[], &[0.0]), false);
        let r = 1e-4;
        let ramp = |t: f64| [r * t, r, 0.0];
        let f = lp.force_response_on(ContactStart::AT_REST, |_| 10.0, &ramp, 200_000);
        let lag = 10.0 - f[f.len() - 1];
        let expected = 1600.0 * r / ki;
        assert!(
            (lag - expected).abs() < 1e-6 * expected,
            "{lag} vs {expected}"
        );
        // a surface at rest leaves none
        let still = lp.force_response_on(ContactStart::AT_REST, |_| 10.0, STILL, 200_000);
        assert_eq!(
            still,
            lp.force_response(ContactStart::AT_REST, |_| 10.0, 200_000)
        );
    }

    #[test]
    fn static_error_equals_s_ff_at_dc() {
        // H = 0.002 (proportional): S_ff(0) = 1/(1 + K/Kp H(0))
        let lp = stiffness_loop(Tf::constant(0.002), true);
        let f = lp.force_response(ContactStart::AT_REST, |_| 10.0, 50_000);
        let s_ff0 = 1.0 / (1.0 + 1e5 / 1600.0 * 0.002);
        assert!(
            (f[f.len() - 1] - 10.0 * (1.0 - s_ff0)).abs() < 1e-9,
            "{} vs {}",
            f[f.len() - 1],
            10.0 * (1.0 - s_ff0)
        );
    }

    /// An inexact model: the tool gets `(1 + e) a + d`. With `H = k` on a stiffness `K`
    /// from rest on the surface, the force settles where the commanded acceleration holds
    /// `d` off, `(1 + e) (-K_p f / K - k (f - f_d)) + d = 0`: `f = (k f_d + d / (1 + e)) /
    /// (k + K_p / K)`; an integral `H` leaves no error whatever the model.
    #[test]
    fn an_inexact_model_shifts_the_static_force_as_its_bias_says() {
        let model = ModelError {
            gain: 1.05,
            bias: 0.3,
        };
        let k = 0.002;
        let lp = LinearLoop {
            model,
            ..stiffness_loop(Tf::constant(k), true)
        };
        let f = lp.force_response(ContactStart::AT_REST, |_| 10.0, 50_000);
        let expected = (k * 10.0 + 0.3 / 1.05) / (k + 1600.0 / 1e5);
        let last = f[f.len() - 1];
        assert!((last - expected).abs() < 1e-9, "{last} vs {expected}");
        let integral = LinearLoop {
            model,
            ..stiffness_loop(Tf::from_real(0.5, &[], &[0.0]), false)
        };
        let f = integral.force_response(ContactStart::AT_REST, |_| 10.0, 200_000);
        assert!((f[f.len() - 1] - 10.0).abs() < 1e-6, "{}", f[f.len() - 1]);
    }

    #[test]
    fn sampled_loop_of_the_paper_design_loses_stability_when_the_rate_drops() {
        let h = Tf::from_real(
            2.79141,
            &[-40.0, -40.0, -10.0, -1.38506],
            &[-1527.2, -475.35, -2.28354, 0.01212],
        );
        let env = Environment::stiffness(1e5);
        let at = |period: f64| {
            sampled_stability(
                &env,
                &g(),
                &h,
                &Sampling {
                    period,
                    method: Method::Tustin { prewarp: None },
                    delay: false,
                    sensor: SensorLag::IDEAL,
                    arm_mass: f64::INFINITY,
                },
            )
        };
        assert!(at(1e-3).stable && at(8e-3).stable);
        assert!(!at(1e-2).stable, "{:?}", at(1e-2));
        assert!(super::super::envelope::continuous_stability(&env, &g(), &h).stable);
        // independent check: the time-domain sampled loop ([`LinearLoop`]) converges at
        // 8 ms and grows at 10 ms
        let response = |period: f64| {
            let lp = LinearLoop {
                env,
                control: ControlLoop {
                    target: TargetDynamics {
                        kp: 1600.0,
                        kv: 80.0,
                    },
                    compensator: h.clone(),
                    method: Method::Tustin { prewarp: None },
                    dt: period / 10.0,
                    period_steps: 10,
                    delay: false,
                },
                sensor: SensorModel::IDEAL,
                arm_mass: f64::INFINITY,
                model: ModelError::EXACT,
            };
            lp.force_response(ContactStart::AT_REST, |_| 10.0, 20_000)
        };
        let tail_swing = |f: &[f64]| {
            let tail = &f[f.len() - 2000..];
            tail.iter().fold(f64::MIN, |a, b| a.max(*b))
                - tail.iter().fold(f64::MAX, |a, b| a.min(*b))
        };
        assert!(
            tail_swing(&response(8e-3)) < 0.1,
            "{}",
            tail_swing(&response(8e-3))
        );
        assert!(
            tail_swing(&response(1e-2)) > 100.0,
            "{}",
            tail_swing(&response(1e-2))
        );
    }

    /// The sensor's filter and gain move the loop's poles: `H = 0.8/s` on `1e5 N/m` is
    /// stable with a 20 Hz filter, loses stability when the force-gain error adds 50%
    /// (Routh on the continuous loop: `c_1 = 201120 - 205.7 * 1.5e7 / 10678 < 0`), and is
    /// stable with that gain and no filter (`ki K = 1.2e5 < K_v K_p`). The one-period map
    /// and the time-domain loop ([`LinearLoop`], stepped at the integration rate) agree.
    #[test]
    fn the_sensor_filter_and_gain_enter_the_sampled_loop() {
        let h = Tf::new(0.8, vec![], vec![num_complex::Complex64::new(0.0, 0.0)]);
        let env = Environment {
            mass: 0.05,
            damping: 0.0,
            stiffness: 1e5,
        };
        let alpha = crate::sim::low_pass_alpha(20.0, 1e-4);
        let check = |gain: f64, filter: Option<f64>, stable: bool| {
            let sampling = Sampling {
                period: 1e-3,
                method: Method::Tustin { prewarp: None },
                delay: false,
                sensor: SensorLag {
                    gain,
                    filter: filter.map(|a| (a, 10)),
                },
                arm_mass: f64::INFINITY,
            };
            let map = sampled_stability(&env, &g(), &h, &sampling);
            assert_eq!(
                map.stable, stable,
                "gain {gain}, filter {filter:?}: {map:?}"
            );
            let lp = LinearLoop {
                env,
                sensor: SensorModel {
                    gain,
                    bias: 0.0,
                    alpha: filter,
                    tare: 0.0,
                },
                ..stiffness_loop(h.clone(), false)
            };
            let f = lp.force_response(ContactStart::AT_REST, |_| 10.0, 300_000);
            let swing = |w: &[f64]| {
                w.iter().fold(f64::MIN, |a, b| a.max(*b))
                    - w.iter().fold(f64::MAX, |a, b| a.min(*b))
            };
            let (early, late) = (swing(&f[100_000..150_000]), swing(&f[250_000..]));
            assert_eq!(
                late < early,
                stable,
                "gain {gain}, filter {filter:?}: {early} then {late}"
            );
        };
        check(1.0, Some(alpha), true);
        check(1.5, Some(alpha), false);
        check(1.5, None, true);
    }

    /// With an infinite arm mass one held step is the double integrator's, `x += v h +
    /// a h^2 / 2`, `v += a h`, and the sensor reads `M_E a + C_E v + K_E x`.
    #[test]
    fn an_infinite_arm_follows_the_commanded_acceleration() {
        let env = Environment {
            mass: 0.3,
            damping: 7.0,
            stiffness: 2e5,
        };
        let h = 1e-4;
        let step = HeldStep::new(&env, f64::INFINITY, h);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * (1.0 + b.abs());
        assert!(close(step.phi[(0, 0)], 1.0) && close(step.phi[(0, 1)], h));
        assert!(close(step.phi[(1, 0)], 0.0) && close(step.phi[(1, 1)], 1.0));
        assert!(close(step.gamma[(0, 0)], h * h / 2.0) && close(step.gamma[(1, 0)], h));
        assert!(close(step.gamma[(0, 1)], 0.0) && close(step.gamma[(1, 1)], 0.0));
        assert_eq!(step.force_state, RowVector2::new(2e5, 7.0));
        assert_eq!(step.force_input, RowVector2::new(0.3, 0.0));
    }

    /// The held step on a finite arm against an independent integration of
    /// `(Λ + M) xdd + C xd + K x = Λ u_a + u_f` (classical Runge-Kutta, 2000 sub-steps).
    #[test]
    fn a_held_step_matches_runge_kutta() {
        let env = Environment {
            mass: 0.45,
            damping: 20.0,
            stiffness: 1.4e6,
        };
        let (arm, h) = (2.6, 1e-3);
        let step = HeldStep::new(&env, arm, h);
        for (s0, u) in [
            (Vector2::new(1e-3, 0.0), Vector2::zeros()),
            (Vector2::new(0.0, 0.05), Vector2::zeros()),
            (Vector2::zeros(), Vector2::new(3.0, 0.0)),
            (Vector2::zeros(), Vector2::new(0.0, 10.0)),
        ] {
            let exact = rk4_contact(&env, arm, s0, u, h, 2000);
            let held = step.phi * s0 + step.gamma * u;
            let scale = exact.abs().max();
            assert!(
                (held - exact).abs().max() <= 1e-10 * scale,
                "{held} vs {exact}"
            );
            // the force: M_E xdd + C_E v + K_E x, xdd from the equation of motion
            let xdd = (arm * u[0] + u[1] - env.damping * held[1] - env.stiffness * held[0])
                / (arm + env.mass);
            let f = env.mass * xdd + env.damping * held[1] + env.stiffness * held[0];
            let model = (step.force_state * held + step.force_input * u)[0];
            assert!(
                (model - f).abs() <= 1e-12 * f.abs().max(1.0),
                "{model} vs {f}"
            );
        }
    }

    /// The sampled loop on a finite arm, against the loop re-built here from the
    /// continuous equation of motion (integrated by Runge-Kutta between control instants)
    /// and the controller's own law: the prediction's forces agree step by step, and the
    /// one-period map's verdict is the time response's on either side of its stiffness
    /// limit. With the arm's inertia the paper's design holds a 0.45 kg body at
    /// 1.4e6 N/m, which the ideal model (`Λ = ∞`) calls unstable.
    #[test]
    fn the_arm_in_series_with_the_body_moves_the_sampled_limit() {
        let (arm, period) = (2.6, 1e-3);
        let sampling = |arm_mass| Sampling {
            period,
            method: Method::Tustin { prewarp: None },
            delay: false,
            sensor: SensorLag::IDEAL,
            arm_mass,
        };
        let body = |k| Environment {
            mass: 0.45,
            damping: 0.0,
            stiffness: k,
        };
        let stable =
            |k, arm_mass| sampled_stability(&body(k), &g(), &paper_h(), &sampling(arm_mass)).stable;
        assert!(stable(1.4e6, arm) && !stable(1.4e6, f64::INFINITY));
        for (k, expected) in [(4.5e6, true), (5.5e6, false)] {
            assert_eq!(stable(k, arm), expected, "K {k}");
            let lp = LinearLoop {
                env: body(k),
                arm_mass: arm,
                ..stiffness_loop(paper_h(), false)
            };
            let start = ContactStart {
                x: 1e-4,
                ..ContactStart::AT_REST
            };
            let predicted = lp.force_response(start, |_| 10.0, 40_000);
            let rebuilt = rk4_loop(&lp, start, 10.0, 4_000);
            for (n, f) in rebuilt.iter().enumerate().take(100) {
                let p = predicted[(n + 1) * 10 - 1];
                assert!(
                    (p - f).abs() <= 1e-7 * f.abs().max(1.0),
                    "K {k}, period {n}: {p} vs {f}"
                );
            }
            let swing = |w: &[f64]| {
                w.iter().fold(f64::MIN, |a, b| a.max(*b))
                    - w.iter().fold(f64::MAX, |a, b| a.min(*b))
            };
            let (early, late) = (swing(&rebuilt[1000..1500]), swing(&rebuilt[3500..]));
            assert_eq!(late < early, expected, "K {k}: swing {early} then {late}");
        }
    }

    /// `(x, xd)` after `h` of `(Λ + M) xdd + C xd + K x = Λ u_a + u_f` from `s`, by
    /// `n` classical Runge-Kutta steps.
    fn rk4_contact(
        env: &Environment,
        arm: f64,
        s: Vector2<f64>,
        u: Vector2<f64>,
        h: f64,
        n: usize,
    ) -> Vector2<f64> {
        let rate = |s: Vector2<f64>| {
            let xdd =
                (arm * u[0] + u[1] - env.damping * s[1] - env.stiffness * s[0]) / (arm + env.mass);
            Vector2::new(s[1], xdd)
        };
        let dt = h / n as f64;
        (0..n).fold(s, |s, _| {
            let k1 = rate(s);
            let k2 = rate(s + k1 * (dt / 2.0));
            let k3 = rate(s + k2 * (dt / 2.0));
            let k4 = rate(s + k3 * dt);
            s + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0)
        })
    }

    /// The controller's loop from `start` for a constant desired force, re-built from
    /// the continuous contact: each control period reads the force, steps `H`, commands
    /// `a = -K_v xd + K_p (x_d - x) - h` and cancels the reading; returns the force at the
    /// end of each period.
    fn rk4_loop(lp: &LinearLoop, start: ContactStart, f_d: f64, periods: usize) -> Vec<f64> {
        let c = &lp.control;
        let env = &lp.env;
        let arm = lp.arm_mass;
        let mut h = DiscreteTf::from_continuous(&c.compensator, c.period(), c.method)
            .to_sos()
            .filter();
        let mut s = Vector2::new(start.x, start.v);
        let mut u = Vector2::zeros();
        let force = |s: Vector2<f64>, u: Vector2<f64>| {
            let xdd =
                (arm * u[0] + u[1] - env.damping * s[1] - env.stiffness * s[0]) / (arm + env.mass);
            env.mass * xdd + env.damping * s[1] + env.stiffness * s[0]
        };
        let mut out = Vec::with_capacity(periods);
        for _ in 0..periods {
            let f = force(s, u);
            let y = h.step(f - f_d);
            u = Vector2::new(
                -c.target.kv * s[1] + c.target.kp * (start.x_d - s[0]) - y,
                f,
            );
            s = rk4_contact(env, arm, s, u, c.period(), 400);
            out.push(force(s, u));
        }
        out
    }

    fn paper_h() -> Tf {
        Tf::from_real(
            2.79141,
            &[-40.0, -40.0, -10.0, -1.38506],
            &[-1527.2, -475.35, -2.28354, 0.01212],
        )
    }

    fn g() -> TargetDynamics {
        TargetDynamics {
            kp: 1600.0,
            kv: 80.0,
        }
    }
}
