//! Sensitivity functions of the contact loop (eq 9-11, docs/math.md section 3), evaluated on the
//! imaginary axis. With `P = E/G`:
//! `S_ff = 1/(1 + P H)`, `T_ff = 1 - S_ff`, `Q = H/(1 + P H)`, `S_xx = P Q = T_ff`,
//! `S_xf = -Q/G`, `S_fx = -S_ff E`.

use crate::lti::Tf;
use num_complex::Complex64;

/// The loop `P`, `H` with its sensitivity functions at any frequency.
#[derive(Clone, Debug)]
pub struct Sensitivities {
    /// The plant `P = E/G`.
    pub p: Tf,
    /// The environment `E`.
    pub e: Tf,
    /// The target dynamics `G`.
    pub g: Tf,
    /// The force compensator `H`.
    pub h: Tf,
}

impl Sensitivities {
    /// The loop of environment `e`, target dynamics `g` and compensator `h`.
    pub fn new(e: &Tf, g: &Tf, h: &Tf) -> Self {
        Self {
            p: e.div(g),
            e: e.clone(),
            g: g.clone(),
            h: h.clone(),
        }
    }

    fn loop_gain(&self, omega: f64) -> Complex64 {
        self.p.freq(omega) * self.h.freq(omega)
    }

    /// Force sensitivity `S_ff(j omega) = 1/(1 + P H)` (eq 9).
    pub fn s_ff(&self, omega: f64) -> Complex64 {
        let l = self.loop_gain(omega);
        if l.is_nan() || l.norm().is_infinite() {
            return Complex64::new(0.0, 0.0);
        }
        (l + 1.0).inv()
    }

    /// Complementary force sensitivity `T_ff = 1 - S_ff` (section 3).
    pub fn t_ff(&self, omega: f64) -> Complex64 {
        1.0 - self.s_ff(omega)
    }

    /// Stabilisation parameter `Q = H/(1 + P H)` (eq 10).
    pub fn q(&self, omega: f64) -> Complex64 {
        self.h.freq(omega) * self.s_ff(omega)
    }

    /// Position sensitivity `S_xx = P Q` (eq 11), equal to `T_ff`.
    pub fn s_xx(&self, omega: f64) -> Complex64 {
        self.p.freq(omega) * self.q(omega)
    }

    /// `S_xf = -Q / G` (eq 11).
    pub fn s_xf(&self, omega: f64) -> Complex64 {
        -self.q(omega) / self.g.freq(omega)
    }

    /// `S_fx = -S_ff E` (eq 11).
    pub fn s_fx(&self, omega: f64) -> Complex64 {
        -self.s_ff(omega) * self.e.freq(omega)
    }

    /// `Q` in zpk form, `H/(1 + P H)`.
    pub fn q_tf(&self) -> Tf {
        if self.h.is_zero() {
            return Tf::constant(0.0);
        }
        self.h.div(&self.p.mul(&self.h).add(&Tf::constant(1.0)))
    }

    /// Corner frequencies of every function in the loop.
    pub fn corners(&self) -> Vec<f64> {
        let mut c = self.p.corner_frequencies();
        c.extend(self.h.corner_frequencies());
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64;

    /// Eq 8 from the loop equations themselves: with `G x_e = H (f_s - f_d)` and
    /// `f_s = E (x - x_0) + f_0`, `x = x_d - x_e`, solving for `x_e` and `f_e = f_d - f_s`
    /// gives the four sensitivities as the responses to `x_d - x_0` and `f_d - f_0`.
    #[test]
    fn sensitivities_solve_the_loop_equations() {
        let e = Tf::environment(0.1, 30.0, 1e5);
        let g = Tf::from_real(1.0, &[], &[-40.0, -40.0]).inv();
        let h = Tf::from_real(
            2.79,
            &[-40.0, -40.0, -10.0, -1.38],
            &[-1527.0, -475.0, -2.28, 0.0113],
        );
        let l = Sensitivities::new(&e, &g, &h);
        for w in [0.0, 0.5, 7.0, 120.0, 3000.0] {
            let (ew, gw, hw) = (e.freq(w), g.freq(w), h.freq(w));
            // (G + H E) x_e = H E a - H b, f_e = b - E a + E x_e, a = x_d - x_0, b = f_d - f_0
            let response = |a: f64, b: f64| -> (Complex64, Complex64) {
                let x_e = (hw * ew * a - hw * b) / (gw + hw * ew);
                (x_e, b - ew * a + ew * x_e)
            };
            let (xa, fa) = response(1.0, 0.0);
            let (xb, fb) = response(0.0, 1.0);
            let close = |a: Complex64, b: Complex64| (a - b).norm() <= 1e-12 * b.norm().max(1e-12);
            assert!(close(l.s_xx(w), xa), "S_xx at {w}");
            assert!(close(l.s_fx(w), fa), "S_fx at {w}");
            assert!(close(l.s_xf(w), xb), "S_xf at {w}");
            assert!(close(l.s_ff(w), fb), "S_ff at {w}");
            assert!(close(l.s_ff(w) + l.t_ff(w), Complex64::new(1.0, 0.0)));
        }
    }
}
