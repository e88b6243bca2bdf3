//! Figures drawn as SVG with plotters and rendered to PNG with resvg and the bundled
//! DejaVu Sans font, so the output is the same on every machine: the paper's Figs. 2-5 of
//! a design ([`design_figures`]); a run's are drawn by its output
//! ([`crate::run::output::run_figures`]).

mod design;
mod render;

pub use design::design_figures;
pub use render::{draw_svg, svg_to_png, NOTHING_TO_DRAW};

use crate::io::{create_dir, write_atomic, WriteError};
use crate::palette::Rgb;
use std::path::{Path, PathBuf};

/// Why a figure cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// Drawing or rendering failed.
    #[error("figure {figure}: {message}")]
    Render {
        /// The figure.
        figure: String,
        /// What the drawing library said.
        message: String,
    },
    /// A file could not be written.
    #[error(transparent)]
    Write(#[from] WriteError),
}

/// One curve of a figure.
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// `(omega, value)` points.
    pub points: Vec<(f64, f64)>,
    /// Line colour.
    pub color: Rgb,
    /// How the points are drawn.
    pub style: Style,
}

/// How a curve is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Style {
    /// A solid line.
    Solid,
    /// A dashed line (bounds, references).
    Dashed,
    /// Unconnected markers (one per case).
    Points,
}

/// A figure: title, axis labels, curves, and whether the y axis is logarithmic.
pub struct Figure {
    /// File stem (`sensitivity` gives `sensitivity.svg` and `sensitivity.png`).
    pub name: String,
    /// Title.
    pub title: String,
    /// X axis label.
    pub x_label: String,
    /// Y axis label.
    pub y_label: String,
    /// Logarithmic x axis (frequency) or linear (time).
    pub log_x: bool,
    /// The x axis range, when it should not be fitted to the data.
    pub x_range: Option<(f64, f64)>,
    /// Logarithmic y axis (magnitudes) or linear (phase).
    pub log_y: bool,
    /// The curves.
    pub curves: Vec<Curve>,
}

/// Writes each figure as `NAME.svg` and `NAME.png` into `dir` (created if needed), each
/// file written to a temporary name and renamed. Returns the paths written.
pub fn write_figures(figures: &[Figure], dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    if !figures.is_empty() {
        create_dir(dir)?;
    }
    let mut written = Vec::new();
    for fig in figures {
        let svg = draw_svg(fig)?;
        let png = svg_to_png(&svg, &fig.name)?;
        for (ext, bytes) in [("svg", svg.as_bytes()), ("png", png.as_slice())] {
            let path = dir.join(format!("{}.{ext}", fig.name));
            write_atomic(&path, bytes)?;
            written.push(path);
        }
    }
    Ok(written)
}
