//! The run's figures (`plots/` of its output folder): the cases in the stiffness-damping plane
//! coloured by verdict, with the uncertainty set's and the loops' stability boundaries;
//! simulated against predicted force error RMS, one point per case.

use super::{Curve, Figure, Style};
use crate::lti::norm::log_grid;
use crate::lti::Tf;
use crate::palette::{BLUE, GREEN, GREY, ORANGE, RED};
use crate::robust::envelope::{continuous_stability, set_ratio, Theory};
use crate::robust::sampled::sampled_stability;
use crate::robust::Environment;
use crate::run::{CaseResult, Plan};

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

/// Cases as points in the stiffness-damping plane, passed or failed.
fn cases_by_verdict(results: &[CaseResult], passed: bool) -> Curve {
    let (label, color) = if passed {
        ("passed", GREEN)
    } else {
        ("failed", RED)
    };
    Curve {
        label: label.into(),
        points: results
            .iter()
            .filter(|r| r.passed() == passed)
            .map(|r| (r.params.stiffness, r.params.damping))
            .collect(),
        color,
        style: Style::Points,
    }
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
fn stiffness_damping(p: &Plan, results: &[CaseResult]) -> Figure {
    let t = &p.theory;
    let (k_lo, k_hi) = results
        .iter()
        .map(|r| r.params.stiffness)
        .fold((t.nominal.stiffness, t.nominal.stiffness), |(a, b), k| {
            (a.min(k), b.max(k))
        });
    let k_grid = log_grid(k_lo / 2.0, k_hi * 2.0, 60);
    let c_max = results
        .iter()
        .map(|r| r.params.damping)
        .fold(1.0f64, f64::max)
        * 1.5;
    let m_case = results.first().map_or(t.nominal.mass, |r| r.params.mass);
    let env = |k: f64, c: f64| Environment {
        mass: m_case,
        damping: c,
        stiffness: k,
    };
    let mut curves = vec![
        cases_by_verdict(results, true),
        cases_by_verdict(results, false),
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
    Figure {
        name: "stiffness_damping".into(),
        title: format!("{}: cases by verdict", p.loaded.scenario.name),
        x_label: "stiffness K_E, N/m".into(),
        y_label: "damping C_E, N s/m".into(),
        log_x: true,
        log_y: false,
        x_range: Some((k_lo / 2.0, k_hi * 2.0)),
        curves,
    }
}

/// Simulated against predicted force error RMS, one point per case that made contact.
fn simulated_vs_predicted(p: &Plan, results: &[CaseResult]) -> Option<Figure> {
    let scatter: Vec<(f64, f64)> = results
        .iter()
        .filter_map(|r| {
            r.theory
                .predicted
                .map(|m| (m.force_rms, r.metrics.force_rms))
        })
        .filter(|(a, b)| a.is_finite() && b.is_finite() && *a > 0.0 && *b > 0.0)
        .collect();
    if scatter.is_empty() {
        return None;
    }
    let (lo, hi) = scatter.iter().fold((f64::MAX, f64::MIN), |(a, b), (x, y)| {
        (a.min(x.min(*y)), b.max(x.max(*y)))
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
            Curve {
                label: "cases".into(),
                points: scatter,
                color: BLUE,
                style: Style::Points,
            },
            Curve {
                label: "simulated = predicted".into(),
                points: vec![(lo / 1.5, lo / 1.5), (hi * 1.5, hi * 1.5)],
                color: GREY,
                style: Style::Dashed,
            },
        ],
    })
}

/// The figures of a run.
pub fn run_figures(p: &Plan, results: &[CaseResult]) -> Vec<Figure> {
    let mut figs = vec![stiffness_damping(p, results)];
    figs.extend(simulated_vs_predicted(p, results));
    figs
}
