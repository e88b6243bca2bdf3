//! The paper's Figs. 2-5 of a design: log-log magnitude plots of the force sensitivity
//! with its bound `1/|W_1|`, the complementary sensitivity with `1/|W_2|`, and the
//! compensator's magnitude and phase.

use super::{Curve, Figure, Style};
use crate::lti::norm::{band, log_grid};
use crate::lti::Tf;
use crate::palette::{BLUE, GREEN, ORANGE};
use crate::robust::Sensitivities;

const FREQ: &str = "frequency omega, rad/s";

/// A figure over frequency (log axis).
fn frequency_figure(
    name: &str,
    title: &str,
    y_label: &str,
    log_y: bool,
    curves: Vec<Curve>,
) -> Figure {
    Figure {
        name: name.into(),
        title: title.into(),
        x_label: FREQ.into(),
        y_label: y_label.into(),
        log_x: true,
        x_range: None,
        log_y,
        curves,
    }
}

/// The phase of `h` in degrees at each of `omega`, unwrapped (no jumps of 360 degrees).
fn unwrapped_phase(h: &Tf, omega: &[f64]) -> Vec<(f64, f64)> {
    let mut phase = Vec::with_capacity(omega.len());
    let mut last = 0.0;
    let mut offset = 0.0;
    for (i, &w) in omega.iter().enumerate() {
        let p = h.freq(w).arg().to_degrees();
        if i > 0 {
            if p + offset - last > 180.0 {
                offset -= 360.0;
            } else if p + offset - last < -180.0 {
                offset += 360.0;
            }
        }
        last = p + offset;
        phase.push((w, last));
    }
    phase
}

/// The four figures of a design: Figs. 2-5 of the paper, with the bounds `1/|W1|` and
/// `1/|W2|` when the design has `weights` `(W1, W2)`.
pub fn design_figures(
    loop_: &Sensitivities,
    weights: Option<(&Tf, &Tf)>,
    h_label: &str,
) -> Vec<Figure> {
    let mut corners = loop_.corners();
    if let Some((w1, w2)) = weights {
        corners.extend(w1.corner_frequencies());
        corners.extend(w2.corner_frequencies());
    }
    let (lo, hi) = band(&corners);
    let omega = log_grid(lo.max(1e-3), hi.min(1e5), 600);
    let series = |f: &dyn Fn(f64) -> f64| omega.iter().map(|&w| (w, f(w))).collect::<Vec<_>>();
    let curve = |label: &str, points, color, dashed: bool| Curve {
        label: label.to_string(),
        points,
        color,
        style: if dashed { Style::Dashed } else { Style::Solid },
    };
    let h = &loop_.h;
    let phase = unwrapped_phase(h, &omega);
    vec![
        frequency_figure(
            "sensitivity",
            "Force sensitivity (Fig. 2)",
            "magnitude",
            true,
            [curve(
                "|S_ff(jw)|",
                series(&|w| loop_.s_ff(w).norm()),
                BLUE,
                false,
            )]
            .into_iter()
            .chain(
                weights
                    .map(|(w1, _)| curve("1/|W1(jw)|", series(&|w| 1.0 / w1.mag(w)), ORANGE, true)),
            )
            .collect(),
        ),
        frequency_figure(
            "complementary_sensitivity",
            "Complementary force sensitivity (Fig. 3)",
            "magnitude",
            true,
            [curve(
                "|T_ff(jw)|",
                series(&|w| loop_.t_ff(w).norm()),
                BLUE,
                false,
            )]
            .into_iter()
            .chain(
                weights
                    .map(|(_, w2)| curve("1/|W2(jw)|", series(&|w| 1.0 / w2.mag(w)), ORANGE, true)),
            )
            .collect(),
        ),
        frequency_figure(
            "compensator_magnitude",
            "Compensator magnitude (Fig. 4)",
            "|H(jw)|",
            true,
            vec![curve(h_label, series(&|w| h.mag(w)), GREEN, false)],
        ),
        frequency_figure(
            "compensator_phase",
            "Compensator phase (Fig. 5)",
            "phase of H(jw), degrees",
            false,
            vec![curve(h_label, phase, GREEN, false)],
        ),
    ]
}
