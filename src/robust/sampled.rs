//! The sampled-data closed loop the controller really runs along the contact normal:
//! its stability (the eigenvalues of its one-period map) and its force response in time,
//! the linear prediction each simulated case is compared with.
//!
//! With exact model cancellation the tool obeys the commanded target dynamics, `xdd = a`,
//! with `a = K_v (0 - xd) + K_p (x_d - x) - h * (f_s - f_d)` (eq 4) computed every control
//! period and held; the environment in contact gives `f_s = M_E xdd + C_E xd + K_E (x - x_0)`
//! (eq 5-6). This is the sampled-data version of `G x_e = H (f_s - f_d)`; its frequency
//! response is `T_ff` of the design core when the control period goes to zero.

use super::envelope::{least_damping, LoopStability};
use super::plant::{Environment, TargetDynamics};
use crate::lti::{DiscreteTf, Method, StateSpace, Tf};
use nalgebra::DMatrix;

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

/// The sampled-data loop the controller runs: the tool as a double integrator under a
/// held acceleration, the environment `f = M xdd + C xd + K x`, the discretised `H`, the
/// position feedback `K_p`, `K_v`, and the optional delay. Stable when every eigenvalue
/// of its one-period map is inside the unit circle.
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
    // states: x, v, a_applied (the acceleration held over the last period), H's states,
    // and with a delay the queued command
    // and the sensor filter's state
    let extra = usize::from(sampling.delay);
    let lag = sampling.sensor;
    let n = 3 + nh + extra + usize::from(lag.filter.is_some());
    let (ix, iv, ia, ih, is) = (0, 1, 2, 3, 3 + nh + extra);
    // the force the controller reads: the gain times the force M a_applied + C v + K x
    // at the sampling instant, or times the filter's state
    let mut f = DMatrix::<f64>::zeros(1, n);
    match lag.filter {
        None => {
            f[(0, ix)] = env.stiffness;
            f[(0, iv)] = env.damping;
            f[(0, ia)] = env.mass;
        }
        Some(_) => f[(0, is)] = 1.0,
    }
    f *= lag.gain;
    // H's output y = C_H w + D_H f; the command a_cmd = -K_v v - K_p x - y
    let mut a_cmd = DMatrix::<f64>::zeros(1, n);
    a_cmd[(0, ix)] = -g.kp;
    a_cmd[(0, iv)] = -g.kv;
    for k in 0..nh {
        a_cmd[(0, ih + k)] -= ch[(0, k)];
    }
    a_cmd -= &f * dh;
    // the acceleration applied over the coming period
    let a_now = if sampling.delay {
        let mut r = DMatrix::<f64>::zeros(1, n);
        r[(0, 3 + nh)] = 1.0;
        r
    } else {
        a_cmd.clone()
    };
    let mut m = DMatrix::<f64>::zeros(n, n);
    for k in 0..n {
        m[(ix, k)] = t * t / 2.0 * a_now[(0, k)];
        m[(iv, k)] = t * a_now[(0, k)];
        m[(ia, k)] = a_now[(0, k)];
    }
    m[(ix, ix)] += 1.0;
    m[(ix, iv)] += t;
    m[(iv, iv)] += 1.0;
    for r in 0..nh {
        for k in 0..nh {
            m[(ih + r, ih + k)] += ah[(r, k)];
        }
        for k in 0..n {
            m[(ih + r, k)] += bh[(r, 0)] * f[(0, k)];
        }
    }
    if sampling.delay {
        for k in 0..n {
            m[(3 + nh, k)] = a_cmd[(0, k)];
        }
    }
    if let Some((alpha, steps)) = lag.filter {
        filter_rows(&mut m, env, t, alpha, steps, (ix, iv, is), &a_now);
    }
    let eig = m.complex_eigenvalues();
    let stable = eig.iter().all(|z| z.norm() < 1.0);
    let poles = eig.iter().filter(|z| z.norm() > 0.0).map(|z| z.ln() / t);
    LoopStability {
        stable,
        least_damping: least_damping(poles),
    }
}

/// The filter's state over one period: `steps` updates `s <- s + alpha (f_j - s)` with
/// the force `f_j = K x_j + C v_j + M a` after sub-step `j` of the held acceleration `a`
/// (as [`LinearLoop::force_response`] integrates it), a linear function of `(x, v, a)`.
fn filter_rows(
    m: &mut DMatrix<f64>,
    env: &Environment,
    t: f64,
    alpha: f64,
    steps: usize,
    (ix, iv, is): (usize, usize, usize),
    a_now: &DMatrix<f64>,
) {
    let h = t / steps as f64;
    let (mut cx, mut cv, mut ca) = (0.0, 0.0, 0.0);
    for j in 1..=steps {
        let w = alpha * (1.0 - alpha).powi((steps - j) as i32);
        let tj = j as f64 * h;
        cx += w * env.stiffness;
        cv += w * (env.stiffness * tj + env.damping);
        ca += w * (env.stiffness * tj * tj / 2.0 + env.damping * tj + env.mass);
    }
    for k in 0..m.ncols() {
        m[(is, k)] = ca * a_now[(0, k)];
    }
    m[(is, ix)] += cx;
    m[(is, iv)] += cv;
    m[(is, is)] += (1.0 - alpha).powi(steps as i32);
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

    /// How the loop samples, with the force reading's `sensor` dynamics.
    pub fn sampling(&self, sensor: SensorLag) -> Sampling {
        Sampling {
            period: self.period(),
            method: self.method,
            delay: self.delay,
            sensor,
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

impl LinearLoop {
    /// The predicted force `f_s(t)` at each of `steps` integration steps after contact,
    /// for the desired force `f_d(t)` (time since contact). The controller reads the force
    /// through [`SensorModel`]; a filter starts from the reading at contact, a memoryless
    /// sensor from the loop's own force.
    pub fn force_response(
        &self,
        start: ContactStart,
        f_d: impl Fn(f64) -> f64,
        steps: usize,
    ) -> Vec<f64> {
        let c = &self.control;
        let mut filter = DiscreteTf::from_continuous(&c.compensator, c.period(), c.method)
            .to_sos()
            .filter();
        let Environment {
            mass,
            damping,
            stiffness,
        } = self.env;
        let (mut x, mut v) = (start.x, start.v);
        let mut a = 0.0;
        let mut queued: Option<f64> = None;
        let force = |x: f64, v: f64, a: f64| mass * a + damping * v + stiffness * (x - start.x0);
        let sensor = self.sensor;
        let read = |f: f64| f + sensor.bias;
        let mut reading = match sensor.alpha {
            Some(_) => start.sensed,
            None => read(force(x, v, a)),
        };
        let mut out = Vec::with_capacity(steps);
        for n in 0..steps {
            if n % c.period_steps == 0 {
                let t = n as f64 * c.dt;
                let h = filter.step(sensor.gain * reading - sensor.tare - f_d(t));
                let fresh = c.target.kv * (0.0 - v) + c.target.kp * (start.x_d - x) - h;
                a = if c.delay {
                    queued.replace(fresh).unwrap_or(a)
                } else {
                    fresh
                };
            }
            // the acceleration is held over the step: exact integration
            x += v * c.dt + 0.5 * a * c.dt * c.dt;
            v += a * c.dt;
            let f = force(x, v, a);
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

    fn g() -> TargetDynamics {
        TargetDynamics {
            kp: 1600.0,
            kv: 80.0,
        }
    }
}
