//! The default view of a recording: one tab per recorded case (3D scene beside its force,
//! position and joint plots and its verdict), then all cases' forces, the design's
//! frequency responses and the per-case metrics.

use super::scene::Eye;
use super::summary::{LOG10_OMEGA, LOG10_STIFFNESS};
use super::RecordingError;
use super::{CaseLabel, SIM_TIME};
use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    BarChartView, Blueprint, BlueprintActivation, BlueprintPanel, ContainerLike, Grid, Horizontal,
    SelectionPanel, Spatial2DView, Spatial3DView, Tabs, TextDocumentView, TimePanel,
    TimeSeriesView, Vertical,
};
use rerun::external::re_sdk_types::blueprint::archetypes::EyeControls3D;
use rerun::log::LogMsg;
use rerun::{RecordingStream, RecordingStreamBuilder, RecordingStreamResult};

/// Case tabs beyond this many are left to the entity tree.
const MAX_CASE_TABS: usize = 12;
/// The live view overlays the forces of this many cases.
pub const MAX_OVERLAID: usize = 64;

/// The views whose eye starts where it frames the scene: their blueprint paths.
type Framed = Vec<String>;

/// What a case tab is laid out for: where its 3D eye starts and how many joints it plots.
#[derive(Clone, Debug)]
pub struct CaseView {
    /// Where the 3D views' eye starts.
    pub eye: Eye,
    /// The arm's movable joints, one series each in the joints plot.
    pub joints: usize,
    /// Whether the task has a path along the surface (and the tab its plot).
    pub motion: bool,
}

impl CaseView {
    /// The joints plot's height against the force and position plots': a legend of more
    /// than five entries (the force plot's) needs more room, or its last lines are cut off.
    fn joints_share(&self) -> f32 {
        (self.joints as f32 / 5.0).max(1.0)
    }
}

fn case_tab(label: &CaseLabel, view: &CaseView, framed: &mut Framed) -> ContainerLike {
    let base = format!("/cases/{label}");
    let scene: ContainerLike = Spatial3DView::new(format!("case {label}: 3D"))
        .with_origin(format!("{base}/world"))
        .into();
    if let ContainerLike::View(view) = &scene {
        framed.push(view.blueprint_path().to_string());
    }
    let mut plots: Vec<ContainerLike> = vec![
        TimeSeriesView::new("force (N)")
            .with_origin(format!("{base}/force"))
            .into(),
        TimeSeriesView::new("position along the normal (m)")
            .with_origin(format!("{base}/position"))
            .into(),
    ];
    let mut shares = vec![1.0, 1.0];
    if view.motion {
        plots.push(
            TimeSeriesView::new("along the path (m)")
                .with_origin(format!("{base}/path"))
                .into(),
        );
        shares.push(1.0);
    }
    plots.push(
        TimeSeriesView::new("joints")
            .with_origin(format!("{base}/joints"))
            .into(),
    );
    shares.push(view.joints_share());
    Horizontal::new([
        scene,
        Vertical::new(plots).with_row_shares(shares).into(),
        TextDocumentView::new("verdict")
            .with_origin(format!("{base}/info"))
            .into(),
    ])
    .with_column_shares([2.0, 2.0, 1.0])
    .with_name(format!("case {label}"))
    .into()
}

fn design_tab(name: &str) -> ContainerLike {
    Grid::new(
        [
            ("force sensitivity |S_ff|, 1/|W1| (dB)", "sensitivity"),
            (
                "complementary sensitivity |T_ff|, 1/|W2| (dB)",
                "complementary_sensitivity",
            ),
            ("compensator |H| (dB)", "compensator_magnitude"),
            ("compensator phase (deg)", "compensator_phase"),
        ]
        .map(|(title, entity)| {
            TimeSeriesView::new(format!("{title} vs log10 omega"))
                .with_origin(format!("/design/{entity}"))
                .into()
        }),
    )
    .with_grid_columns(2)
    .with_name(name)
    .into()
}

/// The forces of `cases` overlaid.
fn forces(title: &str, cases: &[CaseLabel]) -> ContainerLike {
    TimeSeriesView::new(title)
        .with_origin("/cases")
        .with_contents(cases.iter().map(|l| format!("/cases/{l}/force/f_s")))
        .into()
}

/// The per-case metrics against stiffness.
fn metrics() -> Horizontal {
    Horizontal::new([
        TimeSeriesView::new("force error RMS (N) vs log10 K_E")
            .with_origin("/summary/force_rms")
            .into(),
        TimeSeriesView::new("steady-state error (N) vs log10 K_E")
            .with_origin("/summary/steady_state")
            .into(),
        TimeSeriesView::new("margin vs log10 K_E (>= 0 passes)")
            .with_origin("/summary/margin")
            .into(),
    ])
}

/// The live run: its status, the forces of its first cases, and each finished case's
/// force error against stiffness (a bar chart, which needs no timeline).
fn run_tab(cases: &[CaseLabel]) -> ContainerLike {
    Horizontal::new([
        TextDocumentView::new("run")
            .with_origin("/run/status")
            .into(),
        Vertical::new([
            forces("f_s of the cases (N)", cases),
            BarChartView::new("force error RMS (N) vs log10 K_E: green pass, red fail")
                .with_origin("/run/force_rms")
                .into(),
        ])
        .into(),
    ])
    .with_column_shares([1.0, 3.0])
    .with_name("run")
    .into()
}

/// Sends the default view of a run's recording; `first` is the case shown first (the
/// worst one). The live stream's view (`live`) starts with the run's status.
pub fn send(
    rec: &RecordingStream,
    (recorded, first): (&[CaseLabel], Option<&CaseLabel>),
    figures: &[&str],
    view: &CaseView,
    live: bool,
) -> Result<(), RecordingError> {
    let mut order: Vec<&CaseLabel> = first.filter(|f| recorded.contains(f)).into_iter().collect();
    order.extend(recorded.iter().filter(|l| Some(*l) != first));
    let mut tabs: Vec<ContainerLike> = live.then(|| run_tab(recorded)).into_iter().collect();
    let mut framed = Framed::new();
    tabs.extend((order.iter().take(MAX_CASE_TABS)).map(|l| case_tab(l, view, &mut framed)));
    tabs.push(forces("f_s of every recorded case (N)", recorded));
    tabs.push(design_tab(&format!("design (timeline {LOG10_OMEGA})")));
    tabs.push(
        metrics()
            .with_name(format!("metrics (timeline {LOG10_STIFFNESS})"))
            .into(),
    );
    if !figures.is_empty() {
        tabs.push(
            Grid::new(figures.iter().map(|name| {
                Spatial2DView::new(*name)
                    .with_origin(format!("/plots/{name}"))
                    .into()
            }))
            .with_name("where the design holds (plots/)")
            .into(),
        );
    }
    send_framed(rec, run_blueprint(tabs), (&framed, &view.eye))
}

/// The tabs, with the side panels collapsed and the time panel on `sim_time`.
fn run_blueprint(tabs: Vec<ContainerLike>) -> Blueprint {
    Blueprint::new(Tabs::new(tabs))
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(TimePanel::new().with_timeline(SIM_TIME))
}

/// Sends `blueprint` with the eye of each of the `framed` 3D views set to `eye`. The SDK
/// has no setter for a view's eye, so its messages are staged in memory and the eyes are
/// added to the blueprint's store before its activation.
fn send_framed(
    rec: &RecordingStream,
    blueprint: Blueprint,
    (framed, eye): (&Framed, &Eye),
) -> Result<(), RecordingError> {
    let app = rec
        .store_info()
        .map(|info| info.application_id().clone())
        .unwrap_or_else(|| rerun::ApplicationId::from("testbench"));
    let (staging, staged) = RecordingStreamBuilder::new(app.clone()).memory()?;
    blueprint.send(&staging, BlueprintActivation::default())?;
    staging.flush_blocking()?;
    let mut msgs = staged.take();
    let activation = msgs
        .iter()
        .position(|m| matches!(m, LogMsg::BlueprintActivationCommand(_)))
        .map(|at| msgs.remove(at));
    // Blueprint::send always sends its activation command (rerun 0.36)
    let Some(LogMsg::BlueprintActivationCommand(activation)) = activation else {
        return Ok(());
    };
    let id = activation.blueprint_id.clone();
    msgs.retain(|m| *m.store_id() == id);
    let (eyes, logged) = RecordingStreamBuilder::new(app).blueprint().memory()?;
    eyes.set_time_sequence("blueprint", 0);
    let f = |v: nalgebra::Vector3<f64>| [v.x as f32, v.y as f32, v.z as f32];
    for view in framed {
        let controls = EyeControls3D::new()
            .with_position(f(eye.position))
            .with_look_target(f(eye.look_target))
            .with_eye_up([0.0, 0.0, 1.0]);
        eyes.log(format!("{view}/EyeControls3D"), &controls)?;
    }
    eyes.flush_blocking()?;
    msgs.extend(logged.take().into_iter().filter_map(|m| match m {
        LogMsg::ArrowMsg(_, arrow) => Some(LogMsg::ArrowMsg(id.clone(), arrow)),
        _ => None,
    }));
    rec.send_blueprint(msgs, activation);
    Ok(())
}

/// The live stream's view while the run goes on: the run's status beside the forces and
/// metrics, then a tab for each of the first cases to run, and the design.
pub fn send_live(
    rec: &RecordingStream,
    indices: &[usize],
    view: &CaseView,
) -> Result<(), RecordingError> {
    let cases: Vec<CaseLabel> = indices
        .iter()
        .take(MAX_OVERLAID)
        .map(|&i| CaseLabel::Index(i))
        .collect();
    let mut tabs = vec![run_tab(&cases)];
    let mut framed = Framed::new();
    tabs.extend((cases.iter().take(MAX_CASE_TABS)).map(|l| case_tab(l, view, &mut framed)));
    tabs.push(design_tab(&format!("design (timeline {LOG10_OMEGA})")));
    send_framed(rec, run_blueprint(tabs), (&framed, &view.eye))
}

/// The default view of a design's recording.
pub fn send_design(rec: &RecordingStream) -> RecordingStreamResult<()> {
    Blueprint::new(Tabs::new([design_tab("design")]))
        .with_time_panel(TimePanel::new().with_timeline(LOG10_OMEGA))
        .send(rec, BlueprintActivation::default())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn the_joints_plot_grows_with_a_legend_longer_than_the_force_plots() {
        let view = |joints| CaseView {
            eye: Eye {
                position: Vector3::zeros(),
                look_target: Vector3::zeros(),
            },
            joints,
            motion: false,
        };
        assert_eq!(view(3).joints_share(), 1.0);
        assert_eq!(view(5).joints_share(), 1.0);
        assert!(view(7).joints_share() >= 7.0 / 5.0);
    }
}
