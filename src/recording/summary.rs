//! Summary entities: the design's frequency responses on a `log10_omega` timeline, and
//! the per-case metrics against stiffness and against the case index.

use super::case::{send_series, series_style};
use super::{color, RecordingError};
use crate::io::WriteError;
use crate::palette::{GREEN, RED, SERIES};
use crate::plot::Figure;
use crate::run::{CaseDigest, Parameter, Plan, Tally};
use rerun::{RecordingStream, RecordingStreamResult, TimeColumn};

/// The frequency timeline: one second of "duration" is one decade, `log10(omega)` with
/// omega in rad/s (the viewer has no numeric x axis other than a timeline).
pub const LOG10_OMEGA: &str = "log10_omega";
/// The stiffness timeline of the metric scatter: `log10(K_E)` with `K_E` in N/m.
pub const LOG10_STIFFNESS: &str = "log10_stiffness";
/// The case-index timeline of the metric series.
pub const CASE: &str = "case";

/// An entity-path name for a curve label: `|S_ff(jw)|` is `S_ff`, `1/|W1(jw)|` is
/// `inv_W1`.
fn entity_name(label: &str) -> String {
    label
        .replace("1/", "inv_")
        .replace("(jw)", "")
        .chars()
        .filter(|c| c.is_ascii_alphanumeric() || *c == '_')
        .collect()
}

/// Logs the curves of frequency figures under `design/<figure>/<curve>`; magnitudes
/// (figures with a log y axis) in dB.
pub fn log_bode(rec: &RecordingStream, figures: &[Figure]) -> RecordingStreamResult<()> {
    for fig in figures.iter().filter(|f| f.log_x) {
        for (k, c) in fig.curves.iter().enumerate() {
            let points: Vec<(f64, f64)> = c
                .points
                .iter()
                .copied()
                .filter(|(w, v)| *w > 0.0 && v.is_finite() && (!fig.log_y || *v > 0.0))
                .collect();
            let path = format!("design/{}/{}", fig.name, entity_name(&c.label));
            let (name, values): (String, Vec<f64>) = if fig.log_y {
                (
                    format!("{} (dB)", c.label),
                    points.iter().map(|(_, v)| 20.0 * v.log10()).collect(),
                )
            } else {
                (
                    format!("{} ({})", c.label, fig.y_label),
                    points.iter().map(|p| p.1).collect(),
                )
            };
            series_style(rec, &path, &name, SERIES[k % 4])?;
            let times =
                TimeColumn::new_duration_secs(LOG10_OMEGA, points.iter().map(|p| p.0.log10()));
            send_series(rec, &path, &times, values)?;
        }
    }
    Ok(())
}

/// Logs the plan's design: `|S_ff|`, `|T_ff|`, `|H|` and the phase of `H` in the nominal
/// loop, with `1/|W1|` and `1/|W2|` when the compensator was synthesised.
pub fn log_design(rec: &RecordingStream, p: &Plan) -> RecordingStreamResult<()> {
    let Some(c) = p.control() else {
        return Ok(());
    };
    let loop_ = crate::robust::Sensitivities::new(&p.nominal.tf(), &c.target.tf(), &c.compensator);
    let weights = p.weights().map(|(w1, w2)| (w1, w2));
    log_bode(rec, &crate::plot::design_figures(&loop_, weights, "H(jw)"))
}

/// Logs the run's figures (`plots/*.png`) as images at `/plots/<name>`: each metric against
/// each varied parameter with its limit and the theory's intervals, which the viewer's
/// time series cannot draw.
pub fn log_figures(
    rec: &RecordingStream,
    pngs: &[std::path::PathBuf],
) -> Result<(), RecordingError> {
    for path in pngs {
        let Some(name) = path.file_stem().and_then(|s| s.to_str()) else {
            continue;
        };
        let bytes = std::fs::read(path).map_err(|e| WriteError::at(path, e))?;
        rec.log_static(
            format!("plots/{name}"),
            &rerun::EncodedImage::new(bytes).with_media_type(rerun::components::MediaType::png()),
        )?;
    }
    Ok(())
}

/// Logs each case's force error RMS, steady-state error and margin against `log10(K_E)`
/// (`summary/<metric>/pass` and `.../fail`, as points) and against the case index; a
/// margin of `-inf` (an early ending) is not drawn.
pub fn log_metrics(rec: &RecordingStream, p: &Plan, tally: &Tally) -> RecordingStreamResult<()> {
    /// Cases a message carries at most: a run of a million cases is sent a piece at a
    /// time, each written before the next (the sink's queue would hold them all).
    const CHUNK: usize = 1 << 16;
    let stiffness = tally.param(p, Parameter::Stiffness);
    for (metric, unit, value) in [
        (
            "force_rms",
            " (N)",
            (|c: &CaseDigest| c.metrics.force_rms) as fn(&CaseDigest) -> f64,
        ),
        ("steady_state", " (N)", |c: &CaseDigest| {
            c.metrics.steady_state
        }),
        ("margin", "", |c: &CaseDigest| c.margin),
    ] {
        for (group, pass, rgb) in [("pass", true, GREEN), ("fail", false, RED)] {
            let path = format!("summary/{metric}/{group}");
            let mut styled = false;
            for (cases, k) in tally.cases().chunks(CHUNK).zip(stiffness.chunks(CHUNK)) {
                let cases: Vec<(&CaseDigest, f64)> = cases
                    .iter()
                    .zip(k.iter().copied())
                    .filter(|(c, _)| c.passed == pass && value(c).is_finite())
                    .collect();
                if cases.is_empty() {
                    continue;
                }
                if !styled {
                    rec.log_static(
                        path.as_str(),
                        &rerun::SeriesPoints::new()
                            .with_names([format!("{metric}{unit}, {group}")])
                            .with_colors([color(rgb)])
                            .with_marker_sizes([3.0]),
                    )?;
                    styled = true;
                }
                let stiffness = TimeColumn::new_duration_secs(
                    LOG10_STIFFNESS,
                    cases.iter().map(|(_, k)| k.log10()),
                );
                let index =
                    TimeColumn::new_sequence(CASE, cases.iter().map(|(c, _)| c.index as i64));
                rec.send_columns(
                    path.as_str(),
                    [stiffness, index],
                    rerun::Scalars::new(cases.iter().map(|(c, _)| value(c)))
                        .columns_of_unit_batches()?,
                )?;
                if tally.len() > CHUNK {
                    // the sink writes a piece before the next is made; a failure shows at
                    // the recording's last flush
                    let _ = rec.flush_blocking();
                }
            }
        }
    }
    Ok(())
}
