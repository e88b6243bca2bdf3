//! The run's figures (`plots/` of its output folder): each judged metric against each
//! varied parameter, with its limit and the ranges the theory guarantees; the cases in the
//! stiffness-damping plane coloured by verdict, with the uncertainty set's and the loops'
//! stability boundaries (when both vary); simulated against predicted force error RMS.

use crate::lti::norm::log_grid;
use crate::lti::Tf;
use crate::palette::{Rgb, BLUE, GREEN, GREY, ORANGE, RED};
use crate::plot::{Curve, Figure, Style};
use crate::robust::envelope::{continuous_stability, set_ratio, Theory};
use crate::robust::envelope::{Envelope, Interval};
use crate::robust::sampled::sampled_stability;
use crate::robust::Environment;
use crate::run::judge::{CaseDigest, Robustness, Tally};
use crate::run::plan::{Metric, Parameter, Plan};

/// Points `(K, C)` where `inside(K, C)` changes along C, on a grid over the plane.
fn boundary(k: &[f64], c_max: f64, inside: &dyn Fn(f64, f64) -> bool) -> Vec<(f64, f64)> {
    let n = 120;
    let mut out = Vec::new();
    for &kk in k {
        let mut prev = inside(kk, 0.0);
        for i in 1..=n {
            let c = c_max * i as f64 / n as f64;
            let now = inside(kk, c);
            if now != prev {
                // bisect the change
                let (mut a, mut b) = (c - c_max / n as f64, c);
                for _ in 0..30 {
                    let m = 0.5 * (a + b);
                    if inside(kk, m) == prev {
                        a = m;
                    } else {
                        b = m;
                    }
                }
                out.push((kk, 0.5 * (a + b)));
                prev = now;
            }
        }
    }
    out
}

/// The most points a curve of cases draws: beyond, every k-th case is drawn, and the
/// label says so (a figure of a million points reads no better and takes a gigabyte to
/// render).
const MOST_DRAWN: usize = 20_000;

/// Every k-th of `points` past [`MOST_DRAWN`] (counted first, so that no more are ever
/// held), and k.
fn thinned<I>(points: I) -> (Vec<(f64, f64)>, usize, usize)
where
    I: Iterator<Item = (f64, f64)> + Clone,
{
    let n = points.clone().count();
    let every = n.div_ceil(MOST_DRAWN).max(1);
    (points.step_by(every).collect(), every, n)
}

/// Points of the cases, every k-th of them past [`MOST_DRAWN`], labelled `label` and
/// how many were drawn.
fn case_points<I>(label: &str, points: I, color: Rgb) -> Curve
where
    I: Iterator<Item = (f64, f64)> + Clone,
{
    let (points, every, n) = thinned(points);
    let label = match every {
        1 => label.to_string(),
        k => format!("{label} (1 in {k} of {n} drawn)"),
    };
    Curve {
        label,
        points,
        color,
        style: Style::Points,
    }
}

/// Cases as points in the stiffness-damping plane, passed or failed.
fn cases_by_verdict(tally: &Tally, kc: &[(f64, f64)], passed: bool) -> Curve {
    let (label, color) = if passed {
        ("passed", GREEN)
    } else {
        ("failed", RED)
    };
    let points = tally
        .cases()
        .iter()
        .zip(kc)
        .filter(move |(c, _)| c.passed == passed)
        .map(|(_, &q)| q);
    case_points(label, points, color)
}

/// The boundary of the nominal's `W2` set (its own mass) in the plane: where
/// `|E_k/E - 1| <= |W2|`, with the stiffness axis where the set reaches zero damping.
fn set_boundary(t: &Theory, w2: &Tf, k_grid: &[f64], fine: &[f64], c_max: f64) -> Curve {
    let nominal_env = |k: f64, c: f64| Environment {
        mass: t.nominal.mass,
        damping: c,
        stiffness: k,
    };
    let mut points = boundary(k_grid, c_max, &|k, c| {
        set_ratio(&nominal_env(k, c), &t.nominal, w2).value <= 1.0
    });
    points.extend(
        fine.iter()
            .filter(|&&k| set_ratio(&nominal_env(k, 0.0), &t.nominal, w2).value <= 1.0)
            .map(|&k| (k, 0.0)),
    );
    Curve {
        label: "W2 uncertainty set (nominal mass)".into(),
        points,
        color: GREY,
        style: Style::Points,
    }
}

/// The cases in the stiffness-damping plane coloured by verdict, with the loops'
/// stability boundaries for the cases' (typical) mass and the `W2` set's boundary.
fn stiffness_damping(p: &Plan, tally: &Tally) -> Option<Figure> {
    let t = p.theory()?;
    let kc: Vec<(f64, f64)> = tally
        .cases()
        .iter()
        .map(|c| {
            let q = p.case_params(c.index);
            (q.stiffness, q.damping)
        })
        .collect();
    let (k_lo, k_hi) = kc
        .iter()
        .map(|q| q.0)
        .fold((t.nominal.stiffness, t.nominal.stiffness), |(a, b), k| {
            (a.min(k), b.max(k))
        });
    let k_grid = log_grid(k_lo / 2.0, k_hi * 2.0, 60);
    let c_max = kc.iter().map(|q| q.1).fold(1.0f64, f64::max) * 1.5;
    let m_case = tally
        .cases()
        .first()
        .map_or(t.nominal.mass, |c| p.case_params(c.index).mass);
    let env = |k: f64, c: f64| Environment {
        mass: m_case,
        damping: c,
        stiffness: k,
    };
    let mut curves = vec![
        cases_by_verdict(tally, &kc, true),
        cases_by_verdict(tally, &kc, false),
        Curve {
            label: "continuous stability boundary".into(),
            points: boundary(&k_grid, c_max, &|k, c| {
                continuous_stability(&env(k, c), &t.g, &t.h).stable
            }),
            color: BLUE,
            style: Style::Points,
        },
        Curve {
            label: "sampled-data stability boundary".into(),
            points: boundary(&k_grid, c_max, &|k, c| {
                sampled_stability(&env(k, c), &t.g, &t.h, &t.sampling).stable
            }),
            color: ORANGE,
            style: Style::Points,
        },
    ];
    if let Some(w2) = &t.w2 {
        let fine = log_grid(k_lo / 2.0, k_hi * 2.0, 400);
        curves.push(set_boundary(t, w2, &k_grid, &fine, c_max));
    }
    Some(Figure {
        name: "stiffness_damping".into(),
        title: format!("{}: cases by verdict", p.loaded.scenario.name),
        x_label: "stiffness K_E, N/m".into(),
        y_label: "damping C_E, N s/m".into(),
        log_x: true,
        log_y: false,
        x_range: Some((k_lo / 2.0, k_hi * 2.0)),
        curves,
    })
}

/// Simulated against predicted force error RMS, one point per case that made contact.
fn simulated_vs_predicted(p: &Plan, tally: &Tally) -> Option<Figure> {
    let scatter = || {
        tally
            .cases()
            .iter()
            .map(|c| (c.predicted_force_rms, c.metrics.force_rms))
            .filter(|(a, b)| a.is_finite() && b.is_finite() && *a > 0.0 && *b > 0.0)
    };
    scatter().next()?;
    let (lo, hi) = scatter().fold((f64::MAX, f64::MIN), |(a, b), (x, y)| {
        (a.min(x.min(y)), b.max(x.max(y)))
    });
    Some(Figure {
        name: "simulated_vs_predicted".into(),
        title: format!("{}: force error RMS", p.loaded.scenario.name),
        x_label: "predicted by the linear loop, N".into(),
        y_label: "simulated, N".into(),
        log_x: true,
        log_y: true,
        x_range: None,
        curves: vec![
            case_points("cases", scatter(), BLUE),
            Curve {
                label: "simulated = predicted".into(),
                points: vec![(lo / 1.5, lo / 1.5), (hi * 1.5, hi * 1.5)],
                color: GREY,
                style: Style::Dashed,
            },
        ],
    })
}

/// The force error while moving against the depth ramp the surface makes under the
/// tool, `v` times the surface's slope along the path (`v tan(theta)` for a tilt across
/// it), simulated and predicted by the linear loop; none without a path.
fn moving_force_vs_ramp(p: &Plan, tally: &Tally) -> Option<Figure> {
    let path = p.path?;
    let tilts = tally.param(p, Parameter::SurfaceTilt);
    let ramps: Vec<f64> = (tilts.iter())
        .map(|&t| 1e3 * path.speed * p.surface_slope(t))
        .collect();
    let series = |of: fn(&CaseDigest) -> f64| {
        let cases = tally.cases().iter().zip(&ramps);
        cases
            .map(move |(c, &r)| (r, of(c)))
            .filter(|(_, y)| y.is_finite())
    };
    let simulated = series(|c| c.metrics.get(Metric::MovingForceError));
    simulated.clone().next()?;
    let predicted = series(|c| c.predicted_moving_force_error);
    Some(Figure {
        name: "moving_force_error_vs_ramp".into(),
        title: format!("{}: force error while moving", p.loaded.scenario.name),
        x_label: "depth ramp under the tool, v x slope, mm/s".into(),
        y_label: "|mean(f_d - f_s)| over the cruise, N".into(),
        log_x: false,
        log_y: false,
        x_range: None,
        curves: vec![
            case_points("simulated", simulated, BLUE),
            case_points("predicted (linear loop)", predicted, ORANGE),
        ],
    })
}

/// An interval of the parameter over a figure: a bar at height `top` across the part of
/// the sweep `xs` it covers, dropping to `bottom` at each end that lies inside the sweep.
/// An interval covering the whole sweep is the bar alone, and its label says so; one
/// missing the sweep draws nothing and its label says that.
fn band(i: &Interval, xs: (f64, f64), (bottom, top): (f64, f64), label: &str, color: Rgb) -> Curve {
    let inside = |v: &f64| *v > xs.0 && *v < xs.1;
    let (lo_end, hi_end) = (i.lo.filter(inside), i.hi.filter(inside));
    let lo = i.lo.map_or(xs.0, |v| v.max(xs.0));
    let hi = i.hi.map_or(xs.1, |v| v.min(xs.1));
    let (label, points) = if lo > hi {
        (format!("{label}: none of the sweep"), Vec::new())
    } else {
        let label = match (lo_end, hi_end) {
            (None, None) => format!("{label}: the whole sweep"),
            _ => label.to_string(),
        };
        let points = lo_end
            .map(|v| (v, bottom))
            .into_iter()
            .chain([(lo, top), (hi, top)])
            .chain(hi_end.map(|v| (v, bottom)))
            .collect();
        (label, points)
    };
    Curve {
        label,
        points,
        color,
        style: Style::Dashed,
    }
}

/// The theory's intervals along one parameter, when it has them: the `W2` set's and the
/// sampled-data loop's stability, other parameters nominal.
fn envelope_of(param: Parameter, r: Option<&Robustness>) -> Option<&Envelope> {
    let r = r?;
    match param {
        Parameter::Stiffness => Some(&r.stiffness),
        Parameter::Damping => Some(&r.damping),
        _ => None,
    }
}

/// Metric `m` against parameter `param` for every case (`xs` holds the parameter of each):
/// passed and failed cases, the limit each case was judged against, and the theory's
/// intervals along the parameter.
fn metric_vs_parameter(
    p: &Plan,
    tally: &Tally,
    r: Option<&Robustness>,
    (m, param): (Metric, Parameter),
    xs: &[f64],
) -> Figure {
    let cases = || tally.cases().iter().zip(xs.iter().copied());
    let name = param.name();
    // the cases' own range: a normal's support is unbounded
    let (lo, hi) = xs
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    let log_x = lo > 0.0 && hi / lo > 10.0;
    let points = move |passed: bool| {
        cases()
            .filter(move |(c, _)| c.passed == passed && c.metrics.get(m).is_finite())
            .map(move |(c, x)| (x, c.metrics.get(m)))
    };
    let limits = || {
        cases()
            .filter_map(|(c, x)| Some((x, p.limits.limit(m, c.metrics.first_contact)?)))
            .filter(|(_, l)| l.is_finite())
    };
    // a line: every k-th limit, then in order of the parameter
    let (mut limit, ..) = thinned(limits());
    limit.sort_by(|a, b| a.0.total_cmp(&b.0));
    let not_drawn = tally
        .cases()
        .iter()
        .filter(|c| !c.metrics.get(m).is_finite())
        .count();
    // the range of every point, drawn or not
    let ys = points(true)
        .chain(points(false))
        .chain(limits())
        .map(|q| q.1);
    let y = ys.fold((0.0f64, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
    let y = (y.0, if y.1 > y.0 { y.1 * 1.05 } else { y.0 + 1.0 });
    let failed_label = match not_drawn {
        0 => "failed".to_string(),
        n => format!("failed ({n} without a finite {} not drawn)", m.name()),
    };
    let mut curves = vec![
        case_points("passed", points(true), GREEN),
        case_points(&failed_label, points(false), RED),
    ];
    if !limit.is_empty() {
        let source = if p.limits.requirement.is_some() {
            "limit (W1 requirement)"
        } else {
            "limit"
        };
        curves.push(Curve {
            label: source.into(),
            points: limit,
            color: GREY,
            style: Style::Dashed,
        });
    }
    let xs = (lo, hi);
    if let Some(e) = envelope_of(param, r) {
        // the bars just above the cases, one under the other
        let at = |k: f64| (y.0, y.0 + (y.1 - y.0) * (1.0 - 0.03 * k));
        if let Some(g) = &e.guaranteed {
            let label = "W2 set guarantees (others nominal)";
            curves.push(band(g, xs, at(0.0), label, BLUE));
        }
        if let Some(s) = &e.sampled_stable {
            let label = "sampled-data loop stable";
            curves.push(band(s, xs, at(1.0), label, ORANGE));
        }
    }
    let span = if hi > lo { hi - lo } else { 1.0 };
    let x_range = if log_x {
        (lo, hi)
    } else {
        (lo - 0.02 * span, hi + 0.02 * span)
    };
    Figure {
        name: format!("{}_vs_{name}", m.name()),
        title: format!("{}: {} against {name}", p.loaded.scenario.name, m.name()),
        x_label: match param.unit() {
            "" => name.to_string(),
            unit => format!("{name}, {unit}"),
        },
        y_label: format!("{}, {}", m.name(), m.unit()),
        log_x,
        log_y: false,
        x_range: Some(x_range),
        curves,
    }
}

/// The figures of a run: each metric the scenario judges (force error RMS when it
/// judges none) against each parameter that varies.
pub fn run_figures(p: &Plan, tally: &Tally, r: Option<&Robustness>) -> Vec<Figure> {
    let varied: Vec<Parameter> = (p.params.iter())
        .filter(|(_, param)| {
            let (lo, hi) = param.range();
            lo < hi
        })
        .map(|(j, _)| j)
        .collect();
    let judged: Vec<Metric> = Metric::JUDGED
        .into_iter()
        .filter(|&m| {
            tally
                .cases()
                .iter()
                .any(|c| p.limits.limit(m, c.metrics.first_contact).is_some())
        })
        .collect();
    let judged = if judged.is_empty() {
        vec![Metric::ForceRms]
    } else {
        judged
    };
    // one parameter's column at a time, the figures in metric-major order
    let mut by_metric: Vec<Vec<Figure>> = judged.iter().map(|_| Vec::new()).collect();
    for &j in &varied {
        let xs = tally.param(p, j);
        for (figures, &m) in by_metric.iter_mut().zip(&judged) {
            figures.push(metric_vs_parameter(p, tally, r, (m, j), &xs));
        }
    }
    let mut figs: Vec<Figure> = by_metric.into_iter().flatten().collect();
    if varied.contains(&Parameter::Stiffness) && varied.contains(&Parameter::Damping) {
        figs.extend(stiffness_damping(p, tally));
    }
    figs.extend(simulated_vs_predicted(p, tally));
    figs.extend(moving_force_vs_ramp(p, tally));
    figs
}

#[cfg(test)]
mod tests {
    use super::*;

    fn interval(lo: Option<f64>, hi: Option<f64>) -> Interval {
        Interval { lo, hi }
    }

    /// A band over the whole sweep is a bar, not a box around the figure.
    #[test]
    fn a_band_drops_to_the_axis_only_at_ends_inside_the_sweep() {
        let xs = (1e4, 1e6);
        let whole = band(&interval(Some(1e3), None), xs, (0.0, 2.0), "stable", ORANGE);
        assert_eq!(whole.points, vec![(1e4, 2.0), (1e6, 2.0)]);
        assert_eq!(whole.label, "stable: the whole sweep");
        let upper = band(&interval(None, Some(1e5)), xs, (0.0, 2.0), "stable", ORANGE);
        assert_eq!(upper.points, vec![(1e4, 2.0), (1e5, 2.0), (1e5, 0.0)]);
        assert_eq!(upper.label, "stable");
        let both = band(&interval(Some(2e4), Some(1e5)), xs, (0.0, 2.0), "s", BLUE);
        assert_eq!(both.points.first(), Some(&(2e4, 0.0)));
        assert_eq!(both.points.len(), 4);
        let none = band(&interval(Some(2e6), None), xs, (0.0, 2.0), "s", BLUE);
        assert!(none.points.is_empty());
        assert_eq!(none.label, "s: none of the sweep");
    }
}
