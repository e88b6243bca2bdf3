//! Derivative-free minimisation for the cover's shape search.

/// Minimises `f` by the Nelder-Mead simplex method from `x0` (unit steps), restarted from
/// its best point until a restart no longer improves it; returns the value and the point.
pub fn nelder_mead(f: &impl Fn(&[f64]) -> f64, x0: Vec<f64>) -> (f64, Vec<f64>) {
    let n = x0.len();
    let mut best = (f(&x0), x0);
    if n == 0 {
        return best;
    }
    for _restart in 0..4 {
        let mut simplex: Vec<(f64, Vec<f64>)> = vec![best.clone()];
        for i in 0..n {
            let mut x = best.1.clone();
            x[i] += 1.0;
            simplex.push((f(&x), x));
        }
        for _ in 0..400 * n {
            simplex.sort_by(|a, b| a.0.total_cmp(&b.0));
            if simplex[n].0 - simplex[0].0 <= 1e-10 * (1.0 + simplex[0].0.abs()) {
                break;
            }
            let centroid: Vec<f64> = (0..n)
                .map(|j| simplex[..n].iter().map(|p| p.1[j]).sum::<f64>() / n as f64)
                .collect();
            let toward = |t: f64| -> Vec<f64> {
                centroid
                    .iter()
                    .zip(&simplex[n].1)
                    .map(|(c, w)| c + t * (w - c))
                    .collect()
            };
            let reflected = toward(-1.0);
            let fr = f(&reflected);
            if fr < simplex[0].0 {
                let expanded = toward(-2.0);
                let fe = f(&expanded);
                simplex[n] = if fe < fr {
                    (fe, expanded)
                } else {
                    (fr, reflected)
                };
            } else if fr < simplex[n - 1].0 {
                simplex[n] = (fr, reflected);
            } else {
                let contracted = toward(0.5);
                let fc = f(&contracted);
                if fc < simplex[n].0 {
                    simplex[n] = (fc, contracted);
                } else {
                    let x0 = simplex[0].1.clone();
                    for p in simplex.iter_mut().skip(1) {
                        p.1 = x0
                            .iter()
                            .zip(&p.1)
                            .map(|(a, b)| a + 0.5 * (b - a))
                            .collect();
                        p.0 = f(&p.1);
                    }
                }
            }
        }
        simplex.sort_by(|a, b| a.0.total_cmp(&b.0));
        if simplex[0].0 >= best.0 - 1e-12 {
            break;
        }
        best = simplex.swap_remove(0);
    }
    best
}
