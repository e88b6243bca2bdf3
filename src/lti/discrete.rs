//! Discretisation of a continuous `H(s)` for a sample time `T`, realised as a cascade of
//! second-order sections (docs/math.md section 7: `H` spans five decades, so never as expanded
//! polynomial coefficients).

use super::tf::Tf;
use num_complex::Complex64;
use serde::Serialize;

/// How a continuous transfer function is mapped to discrete time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum Method {
    /// Bilinear transform `s = c (z - 1)/(z + 1)`, with `c = w_p / tan(w_p T / 2)` so that
    /// the response is exact at the prewarp frequency `w_p` (rad/s); `None`: `c = 2/T`.
    Tustin {
        /// Prewarp frequency in rad/s.
        prewarp: Option<f64>,
    },
    /// Matched pole-zero: `z = exp(s T)` for poles and finite zeros, zeros at infinity to
    /// `z = -1`, gain matched at DC (or at `0.1 pi / T` when `H` has a pole or zero at DC).
    Matched,
}

/// A discrete transfer function in zpk form in `z`.
#[derive(Clone, Debug, PartialEq)]
pub struct DiscreteTf {
    /// Gain in front of the monic products in `z`.
    pub gain: f64,
    /// Zeros in the z-plane.
    pub zeros: Vec<Complex64>,
    /// Poles in the z-plane.
    pub poles: Vec<Complex64>,
    /// Sample time in seconds.
    pub dt: f64,
}

impl DiscreteTf {
    /// Discretises `h` with sample time `dt`.
    pub fn from_continuous(h: &Tf, dt: f64, method: Method) -> Self {
        let excess = h.relative_degree().max(0) as usize;
        let minus_one = Complex64::new(-1.0, 0.0);
        match method {
            Method::Tustin { prewarp } => {
                let c = match prewarp {
                    Some(w) => w / (w * dt / 2.0).tan(),
                    None => 2.0 / dt,
                };
                let map = |a: &Complex64| (c + a) / (c - a);
                let mut zeros: Vec<Complex64> = h.zeros.iter().map(map).collect();
                zeros.extend(std::iter::repeat_n(minus_one, excess));
                let poles: Vec<Complex64> = h.poles.iter().map(map).collect();
                // H(c (z-1)/(z+1)): each factor (s - a) = (c - a)(z - map(a))/(z + 1)
                let num: Complex64 = h.zeros.iter().map(|a| c - a).product();
                let den: Complex64 = h.poles.iter().map(|a| c - a).product();
                Self {
                    gain: h.gain * (num / den).re,
                    zeros,
                    poles,
                    dt,
                }
            }
            Method::Matched => {
                let map = |a: &Complex64| (a * dt).exp();
                let mut zeros: Vec<Complex64> = h.zeros.iter().map(map).collect();
                zeros.extend(std::iter::repeat_n(minus_one, excess));
                let poles: Vec<Complex64> = h.poles.iter().map(map).collect();
                let mut d = Self {
                    gain: 1.0,
                    zeros,
                    poles,
                    dt,
                };
                let at_dc = h.zeros.iter().chain(&h.poles).any(|a| a.norm() == 0.0);
                let w_ref = if at_dc {
                    0.1 * std::f64::consts::PI / dt
                } else {
                    0.0
                };
                let ratio = h.freq(w_ref) / d.freq(w_ref);
                d.gain = ratio.norm() * ratio.re.signum();
                d
            }
        }
    }

    /// Value at a point of the z-plane.
    pub fn eval(&self, z: Complex64) -> Complex64 {
        let num: Complex64 = self.zeros.iter().map(|&q| z - q).product();
        let den: Complex64 = self.poles.iter().map(|&p| z - p).product();
        num / den * self.gain
    }

    /// Frequency response at `omega` rad/s: `H(exp(j omega T))`.
    pub fn freq(&self, omega: f64) -> Complex64 {
        self.eval(Complex64::from_polar(1.0, omega * self.dt))
    }

    /// Whether every pole is strictly inside the unit circle.
    pub fn is_stable(&self) -> bool {
        self.poles.iter().all(|p| p.norm() < 1.0)
    }

    /// The cascade of second-order sections: conjugate pairs together, real roots paired
    /// by magnitude, each zero pair put with the pole pair nearest to it (as `zp2sos`), the
    /// overall gain in the first section.
    pub fn to_sos(&self) -> Sos {
        let zeros = pair_up(&self.zeros);
        let mut poles = pair_up(&self.poles);
        // poles closest to the unit circle first; each gets the closest zero pair
        poles.sort_by(|a, b| {
            let d = |p: &[Complex64]| {
                p.iter()
                    .map(|q| (1.0 - q.norm()).abs())
                    .fold(f64::MAX, f64::min)
            };
            d(a).total_cmp(&d(b))
        });
        let n = zeros.len().max(poles.len());
        let mut zeros_left = zeros;
        let mut sections = Vec::with_capacity(n);
        for i in 0..n {
            let p = poles.get(i).cloned().unwrap_or_default();
            let z = if zeros_left.is_empty() {
                vec![]
            } else {
                let centre = p.iter().sum::<Complex64>() / p.len().max(1) as f64;
                let (k, _) = zeros_left
                    .iter()
                    .enumerate()
                    .map(|(k, zz)| {
                        let c = zz.iter().sum::<Complex64>() / zz.len().max(1) as f64;
                        (k, (c - centre).norm())
                    })
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .unwrap_or((0, 0.0));
                zeros_left.remove(k)
            };
            sections.push(Section::from_roots(&z, &p));
        }
        if let Some(first) = sections.first_mut() {
            first.b.iter_mut().for_each(|b| *b *= self.gain);
        } else {
            sections.push(Section {
                b: [self.gain, 0.0, 0.0],
                a: [0.0, 0.0],
            });
        }
        Sos { sections }
    }
}

/// Groups roots into pairs (conjugates together, then real ones by magnitude); a lone real
/// root is a group of one.
fn pair_up(roots: &[Complex64]) -> Vec<Vec<Complex64>> {
    let mut groups = Vec::new();
    let mut reals: Vec<Complex64> = Vec::new();
    for &r in roots {
        if r.im > 0.0 {
            groups.push(vec![r, r.conj()]);
        } else if r.im == 0.0 {
            reals.push(r);
        }
    }
    reals.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    for pair in reals.chunks(2) {
        groups.push(pair.to_vec());
    }
    groups
}

/// One biquad `(b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Section {
    /// Numerator coefficients `b0, b1, b2`.
    pub b: [f64; 3],
    /// Denominator coefficients `a1, a2` (`a0 = 1`).
    pub a: [f64; 2],
}

impl Section {
    fn from_roots(zeros: &[Complex64], poles: &[Complex64]) -> Self {
        // prod (1 - r z^-1): monic in z^-1, padded to second order
        let quad = |r: &[Complex64]| -> [f64; 3] {
            match r {
                [] => [1.0, 0.0, 0.0],
                [a] => [1.0, -a.re, 0.0],
                [a, b] => [1.0, -(a + b).re, (a * b).re],
                _ => unreachable!("sections have at most two roots"),
            }
        };
        let b = quad(zeros);
        let a = quad(poles);
        Self { b, a: [a[1], a[2]] }
    }

    fn eval(&self, z: Complex64) -> Complex64 {
        let zi = z.inv();
        (self.b[0] + zi * (self.b[1] + zi * self.b[2])) / (1.0 + zi * (self.a[0] + zi * self.a[1]))
    }
}

/// A cascade of second-order sections.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sos {
    /// The sections, applied in order.
    pub sections: Vec<Section>,
}

impl Sos {
    /// Value at a point of the z-plane.
    pub fn eval(&self, z: Complex64) -> Complex64 {
        self.sections.iter().map(|s| s.eval(z)).product()
    }

    /// A filter with zero initial state.
    pub fn filter(&self) -> SosFilter {
        SosFilter {
            sos: self.clone(),
            state: vec![[0.0; 2]; self.sections.len()],
        }
    }
}

/// The running filter: transposed direct form II per section.
#[derive(Clone, Debug)]
pub struct SosFilter {
    sos: Sos,
    state: Vec<[f64; 2]>,
}

impl SosFilter {
    /// Feeds one input sample and returns the output sample.
    pub fn step(&mut self, input: f64) -> f64 {
        let mut x = input;
        for (s, w) in self.sos.sections.iter().zip(self.state.iter_mut()) {
            let y = s.b[0] * x + w[0];
            w[0] = s.b[1] * x - s.a[0] * y + w[1];
            w[1] = s.b[2] * x - s.a[1] * y;
            x = y;
        }
        x
    }

    /// Clears the state.
    pub fn reset(&mut self) {
        self.state.iter_mut().for_each(|w| *w = [0.0; 2]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_h() -> Tf {
        Tf::from_real(
            2.7914,
            &[-40.0, -40.0, -10.0, -1.3849],
            &[-1527.0, -475.3, -2.284, 0.0113],
        )
    }

    #[test]
    fn tustin_prewarped_is_exact_at_the_prewarp_frequency() {
        let h = paper_h();
        let w = 300.0;
        let d = DiscreteTf::from_continuous(&h, 1e-3, Method::Tustin { prewarp: Some(w) });
        let (a, b) = (d.freq(w), h.freq(w));
        assert!((a - b).norm() <= 1e-10 * b.norm());
    }

    #[test]
    fn discrete_response_approaches_continuous_at_low_frequency() {
        let h = paper_h();
        for method in [Method::Tustin { prewarp: None }, Method::Matched] {
            let d = DiscreteTf::from_continuous(&h, 1e-3, method);
            for w in [0.01, 0.1, 1.0, 10.0] {
                let (a, b) = (d.freq(w), h.freq(w));
                assert!(
                    (a - b).norm() <= 2e-3 * b.norm(),
                    "{method:?} at {w}: {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn sos_equals_zpk_and_filter_matches_impulse_response() {
        let h = Tf::new(
            5.0,
            vec![Complex64::new(-3.0, 0.0)],
            vec![
                Complex64::new(-1.0, 4.0),
                Complex64::new(-1.0, -4.0),
                Complex64::new(-20.0, 0.0),
            ],
        );
        let d = DiscreteTf::from_continuous(&h, 0.01, Method::Tustin { prewarp: None });
        let sos = d.to_sos();
        for w in [0.5, 3.0, 40.0] {
            let z = Complex64::from_polar(1.0, w * 0.01);
            assert!((sos.eval(z) - d.eval(z)).norm() <= 1e-12 * d.eval(z).norm());
        }
        // the z-transform of the filter's impulse response, summed, is H(z) at z = 1.5
        let mut f = sos.filter();
        let z = Complex64::new(1.5, 0.0);
        let mut acc = Complex64::new(0.0, 0.0);
        for k in 0..400 {
            let y = f.step(if k == 0 { 1.0 } else { 0.0 });
            acc += y * z.powi(-k);
        }
        assert!((acc - d.eval(z)).norm() <= 1e-10 * d.eval(z).norm());
    }

    #[test]
    fn unstable_continuous_pole_maps_outside_unit_circle() {
        let d = DiscreteTf::from_continuous(&paper_h(), 1e-3, Method::Matched);
        assert!(!d.is_stable());
        assert_eq!(d.poles.iter().filter(|p| p.norm() > 1.0).count(), 1);
    }
}
