//! The default view of a recording: one tab per recorded case (3D scene beside its force,
//! position and joint plots and its verdict), then all cases' forces, the design's
//! frequency responses and the per-case metrics.

use super::summary::{LOG10_OMEGA, LOG10_STIFFNESS};
use super::{CaseLabel, SIM_TIME};
use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    Blueprint, BlueprintActivation, BlueprintPanel, ContainerLike, Grid, Horizontal,
    SelectionPanel, Spatial2DView, Spatial3DView, Tabs, TextDocumentView, TimePanel,
    TimeSeriesView, Vertical,
};
use rerun::{RecordingStream, RecordingStreamResult};

/// Case tabs beyond this many are left to the entity tree.
const MAX_CASE_TABS: usize = 12;

fn case_tab(label: &CaseLabel) -> ContainerLike {
    let base = format!("/cases/{label}");
    Horizontal::new([
        Spatial3DView::new(format!("case {label}: 3D"))
            .with_origin(format!("{base}/world"))
            .into(),
        Vertical::new([
            TimeSeriesView::new("force (N)")
                .with_origin(format!("{base}/force"))
                .into(),
            TimeSeriesView::new("position along the normal (m)")
                .with_origin(format!("{base}/position"))
                .into(),
            TimeSeriesView::new("joints")
                .with_origin(format!("{base}/joints"))
                .into(),
        ])
        .into(),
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

/// Sends the default view of a run's recording; `first` is the case shown first (the
/// worst one).
pub fn send(
    rec: &RecordingStream,
    recorded: &[CaseLabel],
    first: Option<&CaseLabel>,
    figures: &[&str],
) -> RecordingStreamResult<()> {
    let mut order: Vec<&CaseLabel> = first.filter(|f| recorded.contains(f)).into_iter().collect();
    order.extend(recorded.iter().filter(|l| Some(*l) != first));
    let mut tabs: Vec<ContainerLike> = order
        .iter()
        .take(MAX_CASE_TABS)
        .map(|l| case_tab(l))
        .collect();
    tabs.push(
        TimeSeriesView::new("f_s of every recorded case (N)")
            .with_origin("/cases")
            .with_contents(recorded.iter().map(|l| format!("/cases/{l}/force/f_s")))
            .into(),
    );
    tabs.push(design_tab(&format!("design (timeline {LOG10_OMEGA})")));
    tabs.push(
        Horizontal::new([
            TimeSeriesView::new("force error RMS (N) vs log10 K_E")
                .with_origin("/summary/force_rms")
                .into(),
            TimeSeriesView::new("steady-state error (N) vs log10 K_E")
                .with_origin("/summary/steady_state")
                .into(),
        ])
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
    Blueprint::new(Tabs::new(tabs))
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(TimePanel::new().with_timeline(SIM_TIME))
        .send(rec, BlueprintActivation::default())
}

/// The default view of a design's recording.
pub fn send_design(rec: &RecordingStream) -> RecordingStreamResult<()> {
    Blueprint::new(Tabs::new([design_tab("design")]))
        .with_time_panel(TimePanel::new().with_timeline(LOG10_OMEGA))
        .send(rec, BlueprintActivation::default())
}
