//! The linear prediction of the force response in contact: what the paper's analysis says
//! the loop does, for a given environment, with the compensator discretised as the
//! controller runs it.
//!
//! Along the contact normal, with exact model cancellation the tool obeys the commanded
//! target dynamics, `xdd = a`, with `a = K_v (0 - xd) + K_p (x_d - x) - h * (f_s - f_d)`
//! (eq 4) computed every control period and held; the environment in contact gives
//! `f_s = M_E xdd + C_E xd + K_E (x - x_0)` (eq 5-6). This is the sampled-data version of
//! `G x_e = H (f_s - f_d)`; its frequency response is `T_ff` of the design core when the
//! control period goes to zero.

use crate::lti::{DiscreteTf, Method, Tf};
use crate::robust::Environment;

/// The loop to predict.
#[derive(Clone, Debug)]
pub struct LinearLoop {
    /// The environment.
    pub env: Environment,
    /// `K_p`.
    pub kp: f64,
    /// `K_v`.
    pub kv: f64,
    /// The continuous compensator.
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

/// The initial state at first contact, in the controller's depth coordinate.
#[derive(Clone, Copy, Debug)]
pub struct ContactStart {
    /// Depth of the tool when force control starts, m.
    pub x: f64,
    /// Its velocity along the inward normal, m/s.
    pub v: f64,
    /// The frozen position target, m.
    pub x_d: f64,
    /// Depth of the undeformed surface, m.
    pub x0: f64,
}

impl LinearLoop {
    /// The predicted force `f_s(t)` at each of `steps` integration steps after contact,
    /// for the desired force `f_d(t)` (time since contact).
    pub fn force_response(
        &self,
        start: ContactStart,
        f_d: impl Fn(f64) -> f64,
        steps: usize,
    ) -> Vec<f64> {
        let control_dt = self.dt * self.period_steps as f64;
        let mut filter = DiscreteTf::from_continuous(&self.compensator, control_dt, self.method)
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
        let mut f = force(x, v, a);
        let mut out = Vec::with_capacity(steps);
        for n in 0..steps {
            if n % self.period_steps == 0 {
                let t = n as f64 * self.dt;
                let h = filter.step(f - f_d(t));
                let fresh = self.kv * (0.0 - v) + self.kp * (start.x_d - x) - h;
                a = if self.delay {
                    queued.replace(fresh).unwrap_or(a)
                } else {
                    fresh
                };
            }
            // the acceleration is held over the step: exact integration
            x += v * self.dt + 0.5 * a * self.dt * self.dt;
            v += a * self.dt;
            f = force(x, v, a);
            out.push(f);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With a small period the sampled loop's step response approaches the continuous
    /// `T_ff = P H / (1 + P H)` of the design core; checked at the final value.
    #[test]
    fn integral_controller_tracks_and_matches_the_static_gain() {
        let lp = LinearLoop {
            env: Environment::stiffness(1e5),
            kp: 1600.0,
            kv: 80.0,
            compensator: Tf::from_real(0.05, &[], &[0.0]),
            method: Method::Tustin { prewarp: None },
            dt: 1e-4,
            period_steps: 10,
            delay: false,
        };
        let start = ContactStart {
            x: 0.0,
            v: 0.0,
            x_d: 0.0,
            x0: 0.0,
        };
        let f = lp.force_response(start, |_| 10.0, 200_000);
        assert!((f[f.len() - 1] - 10.0).abs() < 1e-6, "{}", f[f.len() - 1]);
    }

    #[test]
    fn static_error_equals_s_ff_at_dc() {
        // H = 0.002 (proportional): S_ff(0) = 1/(1 + K/Kp H(0))
        let lp = LinearLoop {
            env: Environment::stiffness(1e5),
            kp: 1600.0,
            kv: 80.0,
            compensator: Tf::constant(0.002),
            method: Method::Tustin { prewarp: None },
            dt: 1e-4,
            period_steps: 10,
            delay: true,
        };
        let start = ContactStart {
            x: 0.0,
            v: 0.0,
            x_d: 0.0,
            x0: 0.0,
        };
        let f = lp.force_response(start, |_| 10.0, 50_000);
        let s_ff0 = 1.0 / (1.0 + 1e5 / 1600.0 * 0.002);
        assert!(
            (f[f.len() - 1] - 10.0 * (1.0 - s_ff0)).abs() < 1e-9,
            "{} vs {}",
            f[f.len() - 1],
            10.0 * (1.0 - s_ff0)
        );
    }
}
