//! Sensitivity functions of the contact loop (eq 9-11, notes section 3), evaluated on the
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
