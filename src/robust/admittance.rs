//! The admittance controller's loop along the contact normal, linearised: the robot's
//! position servo, the arm's inertia, the environment, the sensor and the admittance law
//! at the control rate. Its stability (the eigenvalues of its one-period map, and the
//! roots of its continuous characteristic polynomial) and its force response in time are
//! the linear prediction each simulated case of an admittance controller is compared
//! with.
//!
//! Along the normal `n`, with `x` the tool's depth, the joint servo `qdd = omega^2 (q_t -
//! q) - 2 zeta omega qd + M^-1 J^T F_ext` (`crate::sim::CommandInterface`) projects to
//!
//! ```text
//! xdd = omega^2 (x_t - x) - 2 zeta omega xd - c f,    c = n^T J M^-1 J^T n
//! f   = M_E xdd + C_E xd + K_E (x - x_0)
//! ```
//!
//! (`c` the inverse of the arm's effective mass along the normal, `x_t` the target's
//! depth), and the admittance law (`crate::control::AdmittanceController`) on the normal
//! axis to
//!
//! ```text
//! w    = alpha_f (f_d - f_read) + (1 - alpha_f) w
//! add  = beta (w - D ad - K (x - x_ref)) / M - d_j ad,     beta = n^T J J^+ n
//! ad  += T add,  a += T ad,  x_t = x_ref + a
//! ```
//!
//! every control period `T`; the tool integrates as the plant does (`v += xdd h`, `x += v
//! h` each physics step `h`, the environment's body of the mass the plant's integrator
//! gives it, `M_E + K_E h^2/4 + C_E h/2` for the trapezoidal rule). Exact to first order in the joint motion for a normal along
//! a world axis, the servo unsaturated, and the other axes at rest.

use super::envelope::{least_damping, LoopStability};
use super::plant::Environment;
use super::sampled::{ContactStart, SensorModel, SurfaceMotion, STILL};
use crate::lti::Poly;
use nalgebra::DMatrix;

/// The admittance loop along the normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdmittanceLoop {
    /// The servo's natural frequency `omega`, rad/s, and damping ratio `zeta`.
    pub servo: (f64, f64),
    /// `c = n^T J M^-1 J^T n`, 1/kg, at the contact configuration.
    pub compliance: f64,
    /// `beta = n^T J J^+ n` of the controller's damped pseudo-inverse.
    pub projection: f64,
    /// The admittance's mass `M`, kg, damping `D`, N s/m, and stiffness `K`, N/m, on the
    /// normal axis.
    pub admittance: (f64, f64, f64),
    /// The joint damping `d_j`, 1/s.
    pub joint_damping: f64,
    /// The wrench filter's coefficient `alpha_f` (0 when the axis is not selected: the
    /// force error then never reaches the law).
    pub filter: f64,
    /// The environment.
    pub env: Environment,
    /// The mass the plant's step gives the environment's body (its integrator's,
    /// `crate::sim::Integrator::step_mass`; `M_E` for the explicit one), kg.
    pub body_mass: f64,
    /// What the controller reads of the contact force.
    pub sensor: SensorModel,
    /// The physics step `h`, s.
    pub dt: f64,
    /// Physics steps per control period.
    pub period_steps: usize,
    /// One control period of delay.
    pub delay: bool,
}

/// The loop's state at a physics step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct State {
    x: f64,
    v: f64,
    /// The sensor's reading (its filter's state).
    reading: f64,
    a: f64,
    ad: f64,
    w: f64,
    /// The servo's target, and the one queued behind it with a delay.
    target: f64,
    queued: f64,
}

const STATES: usize = 8;

impl State {
    fn to_array(self) -> [f64; STATES] {
        [
            self.x,
            self.v,
            self.reading,
            self.a,
            self.ad,
            self.w,
            self.target,
            self.queued,
        ]
    }

    fn from_array(s: [f64; STATES]) -> Self {
        let [x, v, reading, a, ad, w, target, queued] = s;
        Self {
            x,
            v,
            reading,
            a,
            ad,
            w,
            target,
            queued,
        }
    }
}

/// The loop's inputs, which the homogeneous map sets to zero.
#[derive(Clone, Copy, Debug, Default)]
struct Inputs {
    f_d: f64,
    x0: f64,
    /// The surface's rate and acceleration along the inward normal.
    x0_rate: f64,
    x0_acceleration: f64,
    x_ref: f64,
    bias: f64,
    tare: f64,
}

impl AdmittanceLoop {
    /// The contact force with the tool at `(x, v)` accelerating at `xdd` over a physics
    /// step.
    fn force(&self, x: f64, v: f64, xdd: f64, u: &Inputs) -> f64 {
        let e = &self.env;
        self.body_mass * (xdd - u.x0_acceleration)
            + e.damping * (v - u.x0_rate)
            + e.stiffness * (x - u.x0)
    }

    /// The control instant's update: the law, and the target it sends.
    fn control(&self, s: &mut State, u: &Inputs) {
        let (m, d, k) = self.admittance;
        let read = self.sensor.gain * s.reading - u.tare;
        s.w = self.filter * (u.f_d - read) + (1.0 - self.filter) * s.w;
        let add = self.projection * (s.w - d * s.ad - k * (s.x - u.x_ref)) / m
            - self.joint_damping * s.ad;
        let t = self.dt * self.period_steps as f64;
        s.ad += t * add;
        s.a += t * s.ad;
        let fresh = u.x_ref + s.a;
        if self.delay {
            s.target = s.queued;
            s.queued = fresh;
        } else {
            s.target = fresh;
        }
    }

    /// One physics step of the servo, the arm and the environment; the force after it.
    fn physics(&self, s: &mut State, u: &Inputs) -> f64 {
        let (omega, zeta) = self.servo;
        let e = &self.env;
        let c = self.compliance;
        let xdd = (omega * omega * (s.target - s.x) - 2.0 * zeta * omega * s.v
            + c * (self.body_mass * u.x0_acceleration
                - e.damping * (s.v - u.x0_rate)
                - e.stiffness * (s.x - u.x0)))
            / (1.0 + c * self.body_mass);
        s.v += xdd * self.dt;
        s.x += s.v * self.dt;
        let f = self.force(s.x, s.v, xdd, u);
        let raw = f + u.bias;
        s.reading = match self.sensor.alpha {
            Some(alpha) => s.reading + alpha * (raw - s.reading),
            None => raw,
        };
        f
    }

    /// The contact force after each of `steps` physics steps from `start` (the target at
    /// the held reference, the admittance at rest), the desired force `f_d(t)` from `t =
    /// 0`: the first value is the force after the first step.
    pub fn force_response(
        &self,
        start: ContactStart,
        f_d: impl Fn(f64) -> f64,
        steps: usize,
    ) -> Vec<f64> {
        self.force_response_on(start, f_d, STILL, steps)
    }

    /// [`Self::force_response`] with the undeformed surface moving under the tool as
    /// `surface` says (evaluated at each physics step's end).
    pub fn force_response_on(
        &self,
        start: ContactStart,
        f_d: impl Fn(f64) -> f64,
        surface: SurfaceMotion<'_>,
        steps: usize,
    ) -> Vec<f64> {
        let at_contact = Inputs {
            x0: start.x0,
            ..Inputs::default()
        };
        let mut s = State {
            x: start.x,
            v: start.v,
            reading: match self.sensor.alpha {
                Some(_) => start.sensed,
                None => self.force(start.x, start.v, 0.0, &at_contact) + self.sensor.bias,
            },
            target: start.x_d,
            queued: start.x_d,
            ..State::default()
        };
        let mut u = Inputs {
            x0: start.x0,
            x_ref: start.x_d,
            bias: self.sensor.bias,
            tare: self.sensor.tare,
            f_d: 0.0,
            ..Inputs::default()
        };
        (0..steps)
            .map(|n| {
                if n % self.period_steps == 0 {
                    u.f_d = f_d(n as f64 * self.dt);
                    self.control(&mut s, &u);
                }
                let [depth, rate, acceleration] = surface((n + 1) as f64 * self.dt);
                (u.x0, u.x0_rate, u.x0_acceleration) = (start.x0 + depth, rate, acceleration);
                self.physics(&mut s, &u)
            })
            .collect()
    }

    /// The one-period map of the loop's state (the control update, then the period's
    /// physics steps), its inputs at zero; without a delay, the queued target (the last
    /// state) is left out.
    fn period_map(&self) -> DMatrix<f64> {
        let u = Inputs::default();
        let n = if self.delay { STATES } else { STATES - 1 };
        let mut m = DMatrix::zeros(n, n);
        for k in 0..n {
            let mut basis = [0.0; STATES];
            basis[k] = 1.0;
            let mut s = State::from_array(basis);
            self.control(&mut s, &u);
            for _ in 0..self.period_steps {
                self.physics(&mut s, &u);
            }
            for (r, value) in s.to_array().into_iter().take(n).enumerate() {
                m[(r, k)] = value;
            }
        }
        m
    }

    /// The sampled-data loop's stability: every eigenvalue of its one-period map inside
    /// the unit circle, the least damping of the poles `ln(z)/T`.
    pub fn sampled_stability(&self) -> LoopStability {
        let t = self.dt * self.period_steps as f64;
        let eig = self.period_map().complex_eigenvalues();
        let poles = eig.iter().filter(|z| z.norm() > 1e-12).map(|z| z.ln() / t);
        LoopStability {
            stable: eig.iter().all(|z| z.norm() < 1.0),
            least_damping: least_damping(poles),
        }
    }

    /// The continuous loop's stability, sampling, delay and filters left out: the roots
    /// of `(M s^2 + (M d_j + beta D) s) P(s) + beta omega^2 (K + E(s))`, with `P(s) = (1 +
    /// c M_E) s^2 + (2 zeta omega + c C_E) s + omega^2 + c K_E` the servoed tool in contact.
    pub fn continuous_stability(&self) -> LoopStability {
        let (omega, zeta) = self.servo;
        let (m, d, k) = self.admittance;
        let (c, beta) = (self.compliance, self.projection);
        let e = &self.env;
        // coefficients in ascending powers of s
        let p = Poly::new(vec![
            omega * omega + c * e.stiffness,
            2.0 * zeta * omega + c * e.damping,
            1.0 + c * e.mass,
        ]);
        let admittance = Poly::new(vec![0.0, m * self.joint_damping + beta * d, m]);
        let spring = Poly::new(vec![
            beta * omega * omega * (k + e.stiffness),
            beta * omega * omega * e.damping,
            beta * omega * omega * e.mass,
        ]);
        let poles = admittance.mul(&p).add(&spring).roots();
        LoopStability {
            stable: poles.iter().all(|s| s.re < 0.0),
            least_damping: least_damping(poles.into_iter()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bundled scenario's loop on an environment of stiffness `k`: a 20 Hz servo, an
    /// arm of 5 kg along the normal, `M` = 50 kg, `d_j` = 50/s, at `dt` with `steps`
    /// physics steps per control period.
    fn bundled(k: f64, stiffness: f64, dt: f64, steps: usize) -> AdmittanceLoop {
        AdmittanceLoop {
            servo: (std::f64::consts::TAU * 20.0, 1.0),
            compliance: 0.2,
            projection: 1.0,
            admittance: (50.0, 2.0 * (50.0 * stiffness).sqrt(), stiffness),
            joint_damping: 50.0,
            filter: 1.0,
            env: Environment {
                mass: 0.1,
                damping: 0.0,
                stiffness: k,
            },
            body_mass: 0.1,
            sensor: SensorModel::IDEAL,
            dt,
            period_steps: steps,
            delay: false,
        }
    }

    #[test]
    fn the_rest_force_is_the_statics() {
        // K = 0: f = f_d; K > 0: f = K_E (f_d - K (x_0 - x_ref)) / (K_E + K)
        let start = ContactStart {
            x: 0.0,
            v: 0.0,
            x_d: 0.0002,
            x0: 0.0,
            sensed: 0.0,
        };
        for (k_e, k) in [(3e4, 0.0), (1e6, 0.0), (3e4, 2000.0), (1e6, 2000.0)] {
            let lp = bundled(k_e, k, 1e-4, 10);
            let f = *lp.force_response(start, |_| 10.0, 200_000).last().unwrap();
            let expected = k_e * (10.0 - k * (0.0 - 0.0002)) / (k_e + k);
            assert!(
                (f - expected).abs() < 1e-9,
                "K_E {k_e}, K {k}: {f} vs {expected}"
            );
        }
    }

    #[test]
    fn the_sampled_loop_approaches_the_continuous_one_as_the_period_shrinks() {
        for k_e in [3e4, 1e5, 1e6] {
            let continuous = bundled(k_e, 0.0, 1e-4, 10).continuous_stability();
            let fine = bundled(k_e, 0.0, 1e-6, 1).sampled_stability();
            println!("K_E {k_e}: continuous {continuous:?}, sampled {fine:?}");
            assert!(continuous.stable && fine.stable);
            assert!(
                (continuous.least_damping - fine.least_damping).abs() < 1e-3,
                "K_E {k_e}: continuous {continuous:?}, sampled {fine:?}"
            );
        }
    }

    #[test]
    fn a_light_admittance_on_a_stiff_contact_is_unstable_in_both() {
        // M = 1 kg: the force loop's crossover, sqrt(K_s / M), passes the servo's bandwidth
        let mut lp = bundled(1e6, 0.0, 1e-4, 10);
        lp.admittance.0 = 1.0;
        lp.joint_damping = 5.0;
        assert!(!lp.continuous_stability().stable);
        assert!(!lp.sampled_stability().stable);
    }

    #[test]
    fn the_period_map_steps_the_state_as_the_force_response_does() {
        // with the inputs at zero, the map's state after p periods holds the force
        // response's reading then: the force after the period's last step (ideal sensor)
        let lp = AdmittanceLoop {
            delay: true,
            filter: 0.4,
            ..bundled(1e5, 500.0, 1e-4, 5)
        };
        let start = ContactStart {
            x: 1e-4,
            v: 0.01,
            x_d: 0.0,
            x0: 0.0,
            sensed: 0.0,
        };
        let forces = lp.force_response(start, |_| 0.0, 200);
        let m = lp.period_map();
        let first = State {
            x: 1e-4,
            v: 0.01,
            reading: 10.0,
            ..State::default()
        };
        let mut s = nalgebra::DVector::from_column_slice(&first.to_array());
        for p in 1..=40 {
            s = &m * s;
            let f = forces[p * 5 - 1];
            assert!(
                (s[2] - f).abs() < 1e-12 * f.abs().max(1.0),
                "period {p}: {} vs {f}",
                s[2]
            );
        }
        assert!(
            forces[199].abs() < 0.5 * forces[0].abs(),
            "the response decays"
        );
    }
}
