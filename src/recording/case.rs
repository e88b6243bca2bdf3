//! One recorded case: force and position series, joint angles, the 3D scene over time,
//! and its parameters, metrics and verdict as a text document.

use super::{scene, CaseLabel, SIM_TIME};
use crate::run::{short, CaseResult, CaseTrace, Prepared, PARAM_NAMES};
use nalgebra::Vector3;
use rerun::{RecordingStream, RecordingStreamResult, TimeColumn};

/// Colours of the series (matplotlib's first four, as in the SVG plots).
pub const BLUE: [u8; 3] = [31, 119, 180];
/// Second series colour.
pub const ORANGE: [u8; 3] = [255, 127, 14];
/// Third series colour.
pub const GREEN: [u8; 3] = [44, 160, 44];
/// Fourth series colour.
pub const RED: [u8; 3] = [214, 39, 40];
const GREY: [u8; 3] = [127, 127, 127];

/// Logs the static style of a scalar series: its name (with unit) and colour.
pub fn series_style(
    rec: &RecordingStream,
    path: &str,
    name: &str,
    color: [u8; 3],
) -> RecordingStreamResult<()> {
    rec.log_static(
        path,
        &rerun::SeriesLines::new()
            .with_names([name])
            .with_colors([rerun::Color::from_rgb(color[0], color[1], color[2])]),
    )
}

/// Sends one scalar series as columns.
pub fn send_series(
    rec: &RecordingStream,
    path: &str,
    times: &TimeColumn,
    values: impl IntoIterator<Item = f64>,
) -> RecordingStreamResult<()> {
    rec.send_columns(
        path,
        [times.clone()],
        rerun::Scalars::new(values).columns_of_unit_batches()?,
    )
}

fn f32x3(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// The case's parameters, metrics, theory and verdict, as markdown.
fn info_markdown(p: &Prepared, label: &CaseLabel, r: &CaseResult) -> String {
    use std::fmt::Write;
    let mut md = String::new();
    let verdict = if r.passed() { "PASS" } else { "FAIL" };
    let _ = writeln!(md, "# case {label}: {verdict}\n");
    for reason in &r.reasons {
        let _ = writeln!(md, "- {reason}");
    }
    let _ = writeln!(md, "\n## parameters\n\n| parameter | value |\n|---|---|");
    for (name, v) in PARAM_NAMES.iter().zip(&r.params) {
        let _ = writeln!(md, "| {name} | {} |", short(*v));
    }
    let m = &r.metrics;
    let _ = writeln!(md, "\n## metrics\n\n| metric | value |\n|---|---|");
    for (name, v) in [
        ("first contact, s", m.first_contact),
        ("force error RMS, N", m.force_rms),
        ("force error peak, N", m.force_peak),
        ("overshoot", m.overshoot),
        ("steady-state error, N", m.steady_state),
        ("settling time, s", m.settle_time),
        ("penetration, m", m.penetration),
        ("final force, N", m.final_force),
    ] {
        let _ = writeln!(md, "| {name} | {} |", short(v));
    }
    let _ = writeln!(md, "| contact losses | {} |", m.contact_losses);
    let t = &r.theory;
    let _ = writeln!(md, "\n## theory\n");
    if let Some(ratio) = t.set_ratio {
        let _ = writeln!(
            md,
            "- uncertainty set (eq 12): {} (ratio {})",
            if ratio <= 1.0 { "inside" } else { "outside" },
            short(ratio)
        );
    }
    let stable = |b: bool| if b { "stable" } else { "unstable" };
    let _ = writeln!(
        md,
        "- continuous loop 1 + P_k H: {}",
        stable(t.continuous.stable)
    );
    let _ = writeln!(md, "- sampled-data loop: {}", stable(t.sampled.stable));
    if let Some(pass) = t.predicted_pass {
        let _ = writeln!(
            md,
            "- linear prediction: {}",
            if pass { "passes" } else { "fails" }
        );
    }
    if label == &CaseLabel::Nominal {
        let _ = writeln!(
            md,
            "\nThe nominal case is not a Monte-Carlo case: every parameter sits at the centre \
             of its range ({} cases in the run).",
            p.cases
        );
    }
    md
}

/// Logs case `label`: static style, scene and text, then the decimated trace as columns.
pub fn log_case(
    rec: &RecordingStream,
    p: &Prepared,
    label: &CaseLabel,
    result: &CaseResult,
    trace: Option<&CaseTrace>,
    decimate: usize,
    force_scale: f64,
) -> RecordingStreamResult<()> {
    let base = format!("cases/{label}");
    rec.log_static(
        format!("{base}/info"),
        &rerun::TextDocument::from_markdown(info_markdown(p, label, result)),
    )?;
    let Some(trace) = trace else { return Ok(()) };
    let arm = &p.loaded.arm;
    let dof = arm.dof();
    let rows: Vec<usize> = (0..trace.rows.len()).step_by(decimate).collect();
    let times = TimeColumn::new_duration_secs(SIM_TIME, rows.iter().map(|&i| trace.rows[i].t));
    let col = |f: &dyn Fn(usize) -> f64| rows.iter().map(|&i| f(i)).collect::<Vec<f64>>();
    let r = &trace.rows;
    let x0 = p.loaded.scenario.environment.surface.gap.0 - result.params[4];
    for (name, unit, color, values) in [
        ("force/f_s", "N", BLUE, col(&|i| r[i].f_s)),
        ("force/f_sensed", "N", GREY, col(&|i| r[i].f_sensed)),
        ("force/f_d", "N", ORANGE, col(&|i| r[i].f_d)),
        ("force/error", "N", RED, col(&|i| r[i].f_d - r[i].f_s)),
        ("position/x", "m", BLUE, col(&|i| r[i].x)),
        ("position/x_d", "m", ORANGE, col(&|i| r[i].x_d)),
        ("position/x_0", "m", GREEN, col(&|_| x0)),
        ("position/deflection", "m", GREY, col(&|i| r[i].deflection)),
    ] {
        let path = format!("{base}/{name}");
        let short_name = name.rsplit('/').next().unwrap_or(name);
        series_style(rec, &path, &format!("{short_name} ({unit})"), color)?;
        send_series(rec, &path, &times, values)?;
    }
    for (j, joint) in arm.joints.iter().enumerate() {
        let path = format!("{base}/joints/{}", joint.name);
        let unit = match joint.kind {
            crate::model::JointKind::Revolute => "rad",
            crate::model::JointKind::Prismatic => "m",
        };
        let color = [BLUE, ORANGE, GREEN, RED, GREY][j % 5];
        series_style(rec, &path, &format!("{} ({unit})", joint.name), color)?;
        send_series(rec, &path, &times, col(&|i| trace.joints[i * dof + j]))?;
    }
    scene::log_static(rec, &base, p, result)?;
    // links over time
    let frames: Vec<_> = rows
        .iter()
        .map(|&i| arm.frames(&trace.joints[i * dof..(i + 1) * dof]))
        .collect();
    for (b, joint) in arm.joints.iter().enumerate() {
        let poses = frames.iter().map(|f| f.world_from_body[b]);
        scene::send_poses(
            rec,
            &format!("{base}/world/arm/{}", joint.child_link),
            &times,
            poses,
        )?;
    }
    // the contact body along its axis
    let body = p.contact_body(&result.params);
    let outward = Vector3::from(body.normal).normalize();
    let rest = Vector3::from(body.surface_point) - outward * body.half_extents[2];
    rec.send_columns(
        format!("{base}/world/body"),
        [times.clone()],
        rerun::Transform3D::update_fields()
            .with_many_translation(
                rows.iter()
                    .map(|&i| f32x3(&(rest - outward * r[i].deflection))),
            )
            .columns_of_unit_batches()?,
    )?;
    // contact point and force: the force the tool applies, an arrow ending at the contact
    let lengths: Vec<usize> = rows
        .iter()
        .map(|&i| usize::from(r[i].contact_point.is_some()))
        .collect();
    let touching: Vec<usize> = rows
        .iter()
        .copied()
        .filter(|&i| r[i].contact_point.is_some())
        .collect();
    let points: Vec<[f32; 3]> = touching
        .iter()
        .filter_map(|&i| r[i].contact_point)
        .map(|c| [c[0] as f32, c[1] as f32, c[2] as f32])
        .collect();
    let arrows: Vec<(Vector3<f64>, Vector3<f64>)> = touching
        .iter()
        .filter_map(|&i| {
            let c = Vector3::from(r[i].contact_point?);
            let v = -outward * (r[i].f_s * force_scale);
            Some((c - v, v))
        })
        .collect();
    rec.send_columns(
        format!("{base}/world/contact"),
        [times.clone()],
        rerun::Points3D::update_fields()
            .with_positions(points)
            .columns(lengths.iter().copied())?,
    )?;
    rec.send_columns(
        format!("{base}/world/contact_force"),
        [times],
        rerun::Arrows3D::update_fields()
            .with_origins(arrows.iter().map(|(o, _)| f32x3(o)))
            .with_vectors(arrows.iter().map(|(_, v)| f32x3(v)))
            .with_labels(touching.iter().map(|&i| format!("{:.2} N", r[i].f_s)))
            .columns(lengths.iter().copied())?,
    )?;
    Ok(())
}
