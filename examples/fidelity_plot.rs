//! Draws the README's figure: on `paper_example.ron`, the simulated contact force against
//! the linear prediction of the design. `cargo run --release --example fidelity_plot`
//! writes `docs/img/fidelity.svg` and `.png`.

use std::path::Path;
use testbench::palette::{BLUE, GREEN, ORANGE};
use testbench::plot::{write_figures, Curve, Figure, Style};
use testbench::run::{Case, Plan, Watch};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let loaded = testbench::scenario::load(Path::new("scenarios/paper_example.ron"))?;
    let plan = Plan::new(loaded)?;
    let case = Case::new(&plan, 0);
    let outcome = case
        .simulate(true, &Watch::default(), None)
        .map_err(|e| format!("{e:?}"))?;
    let trace = outcome.trace.ok_or("no trace")?.rows;
    let prediction = outcome.predicted_force.ok_or("no contact")?;
    let (k, predicted) = (prediction.first_row, prediction.force);
    let every = 20;
    let pick = |f: &dyn Fn(usize) -> f64| -> Vec<(f64, f64)> {
        (k..trace.len())
            .step_by(every)
            .map(|i| (trace[i].t, f(i)))
            .collect()
    };
    let figure = Figure {
        name: "fidelity".into(),
        title: "paper_example: simulated vs predicted contact force".into(),
        x_label: "time, s".into(),
        y_label: "force on the environment, N".into(),
        log_x: false,
        log_y: false,
        x_range: None,
        curves: vec![
            Curve {
                label: "f_d (desired)".into(),
                points: pick(&|i| trace[i].f_d),
                color: GREEN,
                style: Style::Dashed,
            },
            Curve {
                label: "f_s, Rapier plant".into(),
                points: pick(&|i| trace[i].f_s),
                color: BLUE,
                style: Style::Solid,
            },
            Curve {
                label: "f_s, linear prediction".into(),
                points: pick(&|i| predicted[i - k]),
                color: ORANGE,
                style: Style::Dashed,
            },
        ],
    };
    for path in write_figures(&[figure], Path::new("docs/img"))? {
        println!("wrote {}", path.display());
    }
    Ok(())
}
