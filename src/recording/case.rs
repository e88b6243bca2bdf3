//! One recorded case: force and position series, joint angles, the 3D scene over time,
//! and its parameters, metrics and verdict as a text document.

use super::{color, scene, CaseLabel, SIM_TIME};
use crate::palette::{Rgb, BLUE, GREEN, GREY, JOINTS, ORANGE, RED};
use crate::run::{short, Case, CaseResult, CaseTheory, Plan, TracePiece, TraceRow};
use crate::sim::ContactBodySpec;
use nalgebra::Vector3;
use rerun::{RecordingStream, RecordingStreamResult, TimeColumn};

/// Logs the static style of a scalar series: its name (with unit) and colour.
pub fn series_style(
    rec: &RecordingStream,
    path: &str,
    name: &str,
    rgb: Rgb,
) -> RecordingStreamResult<()> {
    rec.log_static(
        path,
        &rerun::SeriesLines::new()
            .with_names([name])
            .with_colors([color(rgb)]),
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
fn info_markdown(p: &Plan, label: &CaseLabel, r: &CaseResult) -> String {
    use std::fmt::Write;
    let mut md = String::new();
    let verdict = if r.passed() { "PASS" } else { "FAIL" };
    let _ = writeln!(md, "# case {label}: {verdict}\n");
    for reason in &r.failures {
        let _ = writeln!(md, "- {reason}");
    }
    let _ = writeln!(md, "\n## parameters\n\n| parameter | value |\n|---|---|");
    for (param, v) in r.params.iter() {
        let _ = writeln!(md, "| {} | {} |", param.name(), short(v));
    }
    let m = &r.metrics;
    let _ = writeln!(md, "\n## metrics\n\n| metric | value |\n|---|---|");
    for metric in p.metrics() {
        let unit = match metric.unit() {
            "" => String::new(),
            u => format!(", {u}"),
        };
        let _ = writeln!(
            md,
            "| {}{unit} | {} |",
            metric.label(),
            short(m.get(metric))
        );
    }
    let _ = writeln!(
        md,
        "| margin (least of (limit - value) / limit; >= 0 passes) | {} |",
        short(r.margin)
    );
    theory_section(&mut md, r.theory.as_ref());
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

/// The theory's verdicts on a case, as the case's Markdown section.
fn theory_section(md: &mut String, theory: Option<&CaseTheory>) {
    use std::fmt::Write;
    let _ = writeln!(md, "\n## theory\n");
    let Some(t) = theory else {
        let _ = writeln!(
            md,
            "- not applicable: the linear theory does not model this controller"
        );
        return;
    };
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
}

/// The rows of a piece of trace that are recorded (every `decimate`-th row of the whole
/// trace, from its first), and their time column.
struct Samples<'a> {
    rows: Vec<usize>,
    times: TimeColumn,
    piece: TracePiece<'a>,
}

impl<'a> Samples<'a> {
    fn of(piece: TracePiece<'a>, decimate: usize) -> Self {
        let d = decimate.max(1);
        let first = piece.first_row.next_multiple_of(d) - piece.first_row;
        let rows: Vec<usize> = (first..piece.rows.len()).step_by(d).collect();
        let times = TimeColumn::new_duration_secs(SIM_TIME, rows.iter().map(|&i| piece.rows[i].t));
        Self { rows, times, piece }
    }

    fn column(&self, f: impl Fn(&TraceRow) -> f64) -> Vec<f64> {
        self.rows.iter().map(|&i| f(&self.piece.rows[i])).collect()
    }

    fn joints(&self, i: usize) -> &[f64] {
        let dof = self.piece.dof();
        &self.piece.joints[i * dof..(i + 1) * dof]
    }
}

/// The force and position series with their units and colours.
const SERIES_STYLE: [(&str, &str, Rgb); 9] = [
    ("force/f_s", "N", BLUE),
    ("force/f_t", "N", GREEN),
    ("force/f_sensed", "N", GREY),
    ("force/f_d", "N", ORANGE),
    ("force/error", "N", RED),
    ("position/x", "m", BLUE),
    ("position/x_d", "m", ORANGE),
    ("position/x_0", "m", GREEN),
    ("position/deflection", "m", GREY),
];

/// The series along the path, with a task's path: the tool's and the path point's
/// distance along it, and the tool's distance from the point.
const PATH_STYLE: [(&str, &str, Rgb); 3] = [
    ("path/s", "m", BLUE),
    ("path/s_d", "m", ORANGE),
    ("path/error", "m", RED),
];

/// The static style of the force, position and joint series (and those along the path,
/// when the task has one).
fn log_series_style(rec: &RecordingStream, base: &str, p: &Plan) -> RecordingStreamResult<()> {
    let path = if p.path.is_some() {
        &PATH_STYLE[..]
    } else {
        &[]
    };
    for &(name, unit, color) in SERIES_STYLE.iter().chain(path) {
        let short_name = name.rsplit('/').next().unwrap_or(name);
        series_style(
            rec,
            &format!("{base}/{name}"),
            &format!("{short_name} ({unit})"),
            color,
        )?;
    }
    for (j, joint) in p.loaded.arm.joints.iter().enumerate() {
        let unit = match joint.kind {
            crate::model::JointKind::Revolute => "rad",
            crate::model::JointKind::Prismatic => "m",
        };
        let path = format!("{base}/joints/{}", joint.name);
        let name = format!("{} ({unit})", joint.name);
        series_style(rec, &path, &name, JOINTS[j % JOINTS.len()])?;
    }
    Ok(())
}

/// The force and position series, each joint's angle, and the controller's extra
/// signals (`controller/<name>`); `x0` is the rest surface's depth and `outward` the
/// surface normal.
fn log_series(
    rec: &RecordingStream,
    base: &str,
    p: &Plan,
    (x0, outward): (f64, Vector3<f64>),
    s: &Samples,
) -> RecordingStreamResult<()> {
    let tangential = |r: &TraceRow| {
        let f = Vector3::from(r.contact_force);
        (f - outward * f.dot(&outward)).norm()
    };
    for ((name, _, _), values) in SERIES_STYLE.iter().zip([
        s.column(|r| r.f_s),
        s.column(tangential),
        s.column(|r| r.f_sensed),
        s.column(|r| r.f_d),
        s.column(|r| r.f_d - r.f_s),
        s.column(|r| r.x),
        s.column(|r| r.x_d),
        s.column(|_| x0),
        s.column(|r| r.deflection),
    ]) {
        send_series(rec, &format!("{base}/{name}"), &s.times, values)?;
    }
    if p.path.is_some() {
        let columns = [
            s.column(|r| r.s),
            s.column(|r| r.s_d),
            s.column(|r| r.path_error),
        ];
        for ((name, _, _), values) in PATH_STYLE.iter().zip(columns) {
            send_series(rec, &format!("{base}/{name}"), &s.times, values)?;
        }
    }
    for (j, joint) in p.loaded.arm.joints.iter().enumerate() {
        let path = format!("{base}/joints/{}", joint.name);
        let angles = s.rows.iter().map(|&i| s.joints(i)[j]);
        send_series(rec, &path, &s.times, angles)?;
    }
    let names = s.piece.signal_names;
    for (k, name) in names.iter().enumerate() {
        let path = format!("{base}/controller/{name}");
        let values = s.rows.iter().map(|&i| s.piece.signals[i * names.len() + k]);
        send_series(rec, &path, &s.times, values)?;
    }
    Ok(())
}

/// The links and the contact body over time.
fn log_motion(
    rec: &RecordingStream,
    base: &str,
    p: &Plan,
    body: &ContactBodySpec,
    s: &Samples,
) -> RecordingStreamResult<()> {
    let arm = &p.loaded.arm;
    let frames: Vec<_> = s.rows.iter().map(|&i| arm.frames(s.joints(i))).collect();
    for (b, joint) in arm.joints.iter().enumerate() {
        let poses = frames.iter().map(|f| f.world_from_body[b]);
        let path = format!("{base}/world/arm/{}", joint.child_link);
        scene::send_poses(rec, &path, &s.times, poses)?;
    }
    // the contact body along its axis
    let outward = Vector3::from(body.normal).normalize();
    let rest = Vector3::from(body.surface_point) - outward * body.half_extents[2];
    rec.send_columns(
        format!("{base}/world/body"),
        [s.times.clone()],
        rerun::Transform3D::update_fields()
            .with_many_translation(
                s.column(|r| r.deflection)
                    .into_iter()
                    .map(|d| f32x3(&(rest - outward * d))),
            )
            .columns_of_unit_batches()?,
    )?;
    Ok(())
}

/// The contact point and force while in contact: the force the tool applies, an arrow
/// from the contact into the environment, `force_scale` metres per newton (drawn ending
/// at the contact, it would hide inside the tool).
fn log_contact(
    rec: &RecordingStream,
    base: &str,
    body: &ContactBodySpec,
    s: &Samples,
    force_scale: f64,
) -> RecordingStreamResult<()> {
    let r = s.piece.rows;
    let outward = Vector3::from(body.normal).normalize();
    let lengths: Vec<usize> = s
        .rows
        .iter()
        .map(|&i| usize::from(r[i].contact_point.is_some()))
        .collect();
    let touching: Vec<(&TraceRow, Vector3<f64>)> = s
        .rows
        .iter()
        .filter_map(|&i| Some((&r[i], Vector3::from(r[i].contact_point?))))
        .collect();
    // the whole force, normal and tangential, from the contact point
    let arrows: Vec<(Vector3<f64>, Vector3<f64>)> = touching
        .iter()
        .map(|(row, c)| (*c, Vector3::from(row.contact_force) * force_scale))
        .collect();
    let label = |row: &TraceRow| {
        let f = Vector3::from(row.contact_force);
        let tangential = (f - outward * f.dot(&outward)).norm();
        if tangential < 1e-3 * f.norm().max(1e-9) {
            format!("{:.2} N", row.f_s)
        } else {
            format!("{:.2} N normal, {:.2} N tangential", row.f_s, tangential)
        }
    };
    rec.send_columns(
        format!("{base}/world/contact"),
        [s.times.clone()],
        rerun::Points3D::update_fields()
            .with_positions(touching.iter().map(|(_, c)| f32x3(c)))
            .columns(lengths.iter().copied())?,
    )?;
    rec.send_columns(
        format!("{base}/world/contact_force"),
        [s.times.clone()],
        rerun::Arrows3D::update_fields()
            .with_origins(arrows.iter().map(|(o, _)| f32x3(o)))
            .with_vectors(arrows.iter().map(|(_, v)| f32x3(v)))
            .with_labels(touching.iter().map(|(row, _)| label(row)))
            .columns(lengths.iter().copied())?,
    )?;
    Ok(())
}

/// The base entity path of case `label`.
pub fn base(label: &CaseLabel) -> String {
    format!("cases/{label}")
}

/// Logs the static part of case `label`: its series' style and its 3D scene (the arm's
/// visual meshes from `meshes`).
pub fn log_start(
    rec: &RecordingStream,
    (p, meshes): (&Plan, &scene::Meshes),
    label: &CaseLabel,
    case: &Case,
) -> RecordingStreamResult<()> {
    let base = base(label);
    log_series_style(rec, &base, p)?;
    let arm = (&p.loaded.arm, meshes);
    scene::log_static(rec, &base, arm, &case.contact_body())
}

/// The 3D scene's frame interval, s: a viewer plays at 60 frames per second at most, and
/// every 10 ms of simulated time keeps a contact transient's shape.
const SCENE_INTERVAL: f64 = 0.01;

/// Which rows of a trace are recorded: every `series`-th for the series, every `scene`-th
/// (a multiple of `series`) for the 3D scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Every {
    /// Rows between two samples of a series.
    pub series: usize,
    /// Rows between two frames of the 3D scene.
    pub scene: usize,
}

impl Every {
    /// For a trace of every physics step of `dt`: the series every `decimate`-th step,
    /// the scene at the multiple of it that is at least [`SCENE_INTERVAL`] apart.
    pub fn of(dt: f64, decimate: usize) -> Self {
        let d = decimate.max(1);
        let scene = d * ((SCENE_INTERVAL / (dt * d as f64)).round() as usize).max(1);
        Self { series: d, scene }
    }

    /// The same rows of a trace already decimated to every `series`-th row
    /// (`CaseTrace::decimated`).
    pub fn of_decimated(self) -> Self {
        Self {
            series: 1,
            scene: self.scene / self.series,
        }
    }
}

/// Logs a piece of case `label`'s trace as columns: its series and its 3D scene at the
/// rows `every` picks.
pub fn log_piece(
    rec: &RecordingStream,
    p: &Plan,
    label: &CaseLabel,
    case: &Case,
    (piece, every): (TracePiece, Every),
    force_scale: f64,
) -> RecordingStreamResult<()> {
    let base = base(label);
    let samples = Samples::of(piece, every.series);
    if samples.rows.is_empty() {
        return Ok(());
    }
    let x0 = p.loaded.scenario.environment.surface.gap.0 - case.params.surface_offset;
    let body = case.contact_body();
    let outward = Vector3::from(body.normal).normalize();
    log_series(rec, &base, p, (x0, outward), &samples)?;
    let scene = Samples::of(piece, every.scene);
    if scene.rows.is_empty() {
        return Ok(());
    }
    log_motion(rec, &base, p, &body, &scene)?;
    log_contact(rec, &base, &body, &scene, force_scale)
}

/// Logs case `label`'s parameters, metrics, theory and verdict (`/cases/<label>/info`).
pub fn log_info(
    rec: &RecordingStream,
    p: &Plan,
    label: &CaseLabel,
    result: &CaseResult,
) -> RecordingStreamResult<()> {
    rec.log_static(
        format!("{}/info", base(label)),
        &rerun::TextDocument::from_markdown(info_markdown(p, label, result)),
    )
}
