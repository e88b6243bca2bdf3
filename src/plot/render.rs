//! Figures in the paper's style (Figs. 2-5): log-log magnitude plots of the force
//! sensitivity with its bound `1/|W_1|`, the complementary sensitivity with `1/|W_2|`, and
//! the compensator's magnitude and phase. Drawn as SVG with plotters, rendered to PNG with
//! resvg and the bundled DejaVu Sans font, so the output is the same on every machine.

use crate::lti::norm::{band, log_grid};
use crate::lti::Tf;
use crate::robust::Sensitivities;
use plotters::prelude::*;
use std::collections::HashSet;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// One curve of a figure.
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// `(omega, value)` points.
    pub points: Vec<(f64, f64)>,
    /// Line colour.
    pub color: RGBColor,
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

const FREQ: &str = "frequency omega, rad/s";
/// Colours of the figures' curves.
pub const BLUE: RGBColor = RGBColor(31, 119, 180);
/// Second curve colour.
pub const ORANGE: RGBColor = RGBColor(230, 100, 20);
/// Third curve colour.
pub const GREEN: RGBColor = RGBColor(44, 160, 44);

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

/// The four figures of a design: Figs. 2-5 of the paper.
pub fn design_figures(loop_: &Sensitivities, w1: &Tf, w2: &Tf, h_label: &str) -> Vec<Figure> {
    let mut corners = loop_.corners();
    corners.extend(w1.corner_frequencies());
    corners.extend(w2.corner_frequencies());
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
    vec![
        frequency_figure(
            "sensitivity",
            "Force sensitivity (Fig. 2)",
            "magnitude",
            true,
            vec![
                curve("|S_ff(jw)|", series(&|w| loop_.s_ff(w).norm()), BLUE, false),
                curve("1/|W1(jw)|", series(&|w| 1.0 / w1.mag(w)), ORANGE, true),
            ],
        ),
        frequency_figure(
            "complementary_sensitivity",
            "Complementary force sensitivity (Fig. 3)",
            "magnitude",
            true,
            vec![
                curve("|T_ff(jw)|", series(&|w| loop_.t_ff(w).norm()), BLUE, false),
                curve("1/|W2(jw)|", series(&|w| 1.0 / w2.mag(w)), ORANGE, true),
            ],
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

/// Radius of a case's marker in scatter figures, pixels.
const MARKER_RADIUS: i32 = 4;

/// Dots per `<path>` element: one path per case would make the SVG tree (and the run's
/// memory) grow with the number of cases, one path for all would make the rasteriser's
/// edge list do so.
const MARKERS_PER_PATH: usize = 256;

/// Round-capped zero-length strokes, one per pixel in `pixels` (sorted, so the SVG does not
/// depend on the order the cases finished in), as `<path>` elements.
fn marker_paths(pixels: &HashSet<(i32, i32)>, color: RGBColor) -> String {
    let mut sorted: Vec<_> = pixels.iter().copied().collect();
    sorted.sort_unstable();
    let RGBColor(r, g, b) = color;
    let mut out = String::new();
    for chunk in sorted.chunks(MARKERS_PER_PATH) {
        out.push_str("<path d=\"");
        for (x, y) in chunk {
            write!(out, "M{x} {y}h0").expect("writing to a String");
        }
        writeln!(
            out,
            "\" fill=\"none\" stroke=\"#{r:02X}{g:02X}{b:02X}\" stroke-width=\"{}\" \
             stroke-linecap=\"round\"/>",
            2 * MARKER_RADIUS
        )
        .expect("writing to a String");
    }
    out
}

/// The text drawn in place of scatter series `i`, replaced by its path once the SVG is
/// complete.
fn marker_placeholder(i: usize) -> String {
    format!("testbench-markers-{i}")
}

/// Replaces the `<text>` element holding placeholder `i` with `markers[i]`.
fn put_markers(svg: &str, markers: &[String]) -> Result<String, String> {
    let mut out = svg.to_string();
    for (i, path) in markers.iter().enumerate() {
        let missing = || format!("scatter series {i} missing from the SVG");
        let at = out
            .find(&format!("\n{}\n</text>", marker_placeholder(i)))
            .ok_or_else(missing)?;
        let start = out[..at].rfind("<text").ok_or_else(missing)?;
        let end = at + out[at..].find("</text>").ok_or_else(missing)? + "</text>".len();
        out.replace_range(start..end, path);
    }
    Ok(out)
}

fn draw_svg(fig: &Figure) -> Result<String, String> {
    let mut svg = String::new();
    let mut markers = Vec::new();
    {
        let root = SVGBackend::with_string(&mut svg, (800, 520)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let pts = fig.curves.iter().flat_map(|c| c.points.iter());
        let finite: Vec<(f64, f64)> = pts
            .copied()
            .filter(|(x, y)| {
                y.is_finite()
                    && x.is_finite()
                    && (!fig.log_y || *y > 0.0)
                    && (!fig.log_x || *x > 0.0)
            })
            .collect();
        if finite.is_empty() {
            return Err(format!("{}: nothing to plot", fig.name));
        }
        let (mut x0, mut x1) = finite.iter().fold((f64::MAX, f64::MIN), |(a, b), (x, _)| {
            (a.min(*x), b.max(*x))
        });
        if let Some(r) = fig.x_range {
            (x0, x1) = r;
        }
        if x1 <= x0 {
            (x0, x1) = if fig.log_x {
                (x0 / 2.0, x1 * 2.0)
            } else {
                (x0 - 1.0, x1 + 1.0)
            };
        }
        let (mut y0, mut y1) = finite.iter().fold((f64::MAX, f64::MIN), |(a, b), (_, y)| {
            (a.min(*y), b.max(*y))
        });
        if fig.log_y {
            y0 = y0.max(y1 * 1e-8) / 1.5;
            y1 *= 1.5;
            if y1 <= y0 {
                y1 = y0 * 4.0;
            }
        } else {
            let pad = ((y1 - y0) * 0.08).max(1.0);
            y0 -= pad;
            y1 += pad;
        }
        let mut builder = ChartBuilder::on(&root);
        builder
            .caption(&fig.title, ("sans-serif", 24))
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(72);
        let style = |c: &Curve| ShapeStyle::from(&c.color).stroke_width(2);
        macro_rules! finish {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_label_formatter(&|x| {
                        if fig.log_x {
                            tick(*x)
                        } else {
                            linear_tick(*x, x1 - x0)
                        }
                    })
                    .y_label_formatter(&|y| {
                        if fig.log_y {
                            tick(*y)
                        } else {
                            linear_tick(*y, y1 - y0)
                        }
                    })
                    .x_desc(fig.x_label.as_str())
                    .y_desc(fig.y_label.as_str())
                    .label_style(("sans-serif", 15))
                    .draw()
                    .map_err(|e| e.to_string())?;
                for c in &fig.curves {
                    let data = c.points.iter().copied().filter(|(x, y)| {
                        y.is_finite()
                            && x.is_finite()
                            && (!fig.log_y || *y > 0.0)
                            && (!fig.log_x || *x > 0.0)
                    });
                    let s = style(c);
                    match c.style {
                        Style::Dashed => {
                            chart
                                .draw_series(DashedLineSeries::new(data, 8, 5, s))
                                .map_err(|e| e.to_string())?
                                .label(c.label.as_str())
                                .legend(move |(x, y)| {
                                    PathElement::new(vec![(x, y), (x + 24, y)], s)
                                });
                        }
                        Style::Solid => {
                            chart
                                .draw_series(LineSeries::new(data, s))
                                .map_err(|e| e.to_string())?
                                .label(c.label.as_str())
                                .legend(move |(x, y)| {
                                    PathElement::new(vec![(x, y), (x + 24, y)], s)
                                });
                        }
                        Style::Points => {
                            // a dot per distinct pixel, drawn by `marker_paths` in place
                            // of a placeholder text (at the axes' corner, inside the
                            // chart) once the SVG is complete; an empty series keeps its
                            // legend entry
                            let pixels: HashSet<_> =
                                data.map(|p| chart.backend_coord(&p)).collect();
                            let placeholder = (!pixels.is_empty()).then(|| {
                                markers.push(marker_paths(&pixels, c.color));
                                Text::new(
                                    marker_placeholder(markers.len() - 1),
                                    (x0, y0),
                                    ("sans-serif", 1),
                                )
                            });
                            let fill = ShapeStyle::from(&c.color).filled();
                            chart
                                .draw_series(placeholder)
                                .map_err(|e| e.to_string())?
                                .label(c.label.as_str())
                                .legend(move |(x, y)| {
                                    Circle::new((x + 12, y), MARKER_RADIUS, fill)
                                });
                        }
                    }
                }
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 16))
                    .position(SeriesLabelPosition::LowerRight)
                    .draw()
                    .map_err(|e| e.to_string())?;
            }};
        }
        match (fig.log_x, fig.log_y) {
            (true, true) => finish!(builder
                .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                .map_err(|e| e.to_string())?),
            (true, false) => finish!(builder
                .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
                .map_err(|e| e.to_string())?),
            (false, true) => finish!(builder
                .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
                .map_err(|e| e.to_string())?),
            (false, false) => finish!(builder
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| e.to_string())?),
        }
        root.present().map_err(|e| e.to_string())?;
    }
    put_markers(&svg, &markers)
}

/// Tick labels on log axes, decades only: `0.01`, `1`, `100`, `1e4` (the minor grid lines
/// stay unlabelled).
fn tick(v: f64) -> String {
    let mantissa = v.abs() / 10f64.powf(v.abs().log10().floor());
    if (mantissa - 1.0).abs() > 1e-6 {
        return String::new();
    }
    if (1e-2..1e4).contains(&v.abs()) {
        let s = format!("{v:.2}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.0e}")
    }
}

/// Tick labels on linear axes, with as many decimals as the axis span needs.
fn linear_tick(v: f64, span: f64) -> String {
    let decimals = (2.0 - span.abs().max(1e-12).log10().floor()).clamp(0.0, 8.0) as usize;
    format!("{v:.decimals$}")
}

static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// Renders SVG text to PNG bytes with the bundled font.
pub fn svg_to_png(svg: &str) -> Result<Vec<u8>, String> {
    use resvg::{tiny_skia, usvg};
    let mut opt = usvg::Options::default();
    opt.fontdb_mut().load_font_data(FONT.to_vec());
    opt.fontdb_mut().set_sans_serif_family("DejaVu Sans");
    let tree = usvg::Tree::from_str(svg, &opt).map_err(|e| e.to_string())?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| "empty figure".to_string())?;
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap.encode_png().map_err(|e| e.to_string())
}

/// Writes each figure as `NAME.svg` and `NAME.png` into `dir` (created if needed), each
/// file written to a temporary name and renamed. Returns the paths written.
pub fn write_figures(figures: &[Figure], dir: &Path) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut written = Vec::new();
    for fig in figures {
        let svg = draw_svg(fig)?;
        let png = svg_to_png(&svg)?;
        for (ext, bytes) in [("svg", svg.as_bytes()), ("png", png.as_slice())] {
            let path = dir.join(format!("{}.{ext}", fig.name));
            crate::io::write_atomic(&path, bytes)?;
            written.push(path);
        }
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scatter(n: usize) -> Figure {
        // a deterministic cloud over two decades
        let points = (0..n)
            .map(|i| {
                let u = (i as f64 * 0.618_033_988_749_895).fract();
                let v = (i as f64 * 0.754_877_666_246_693).fract();
                (10f64.powf(4.0 + 2.0 * u), 200.0 * v)
            })
            .collect();
        Figure {
            name: "scatter".into(),
            title: "cases".into(),
            x_label: "K_E".into(),
            y_label: "C_E".into(),
            log_x: true,
            x_range: None,
            log_y: false,
            curves: vec![Curve {
                label: "passed".into(),
                points,
                color: GREEN,
                style: Style::Points,
            }],
        }
    }

    #[test]
    fn scatter_markers_are_batched_paths_that_render_as_dots() {
        let svg = draw_svg(&scatter(5000)).unwrap();
        assert!(!svg.contains("testbench-markers"), "placeholder replaced");
        // the legend's marker is the only circle
        assert_eq!(svg.matches("<circle").count(), 1);
        let dots = svg.matches("h0").count();
        assert!(dots > 1000 && dots <= 5000, "{dots} distinct pixels");
        let paths = svg.matches("stroke-linecap=\"round\"").count();
        assert_eq!(paths, dots.div_ceil(MARKERS_PER_PATH));
        // the first dot's pixel is painted in the series colour
        let at = svg.find("<path d=\"M").unwrap() + "<path d=\"M".len();
        let xy: Vec<u32> = svg[at..svg[at..].find('h').unwrap() + at]
            .split(' ')
            .map(|v| v.parse().unwrap())
            .collect();
        let png = svg_to_png(&svg).unwrap();
        let pixmap = resvg::tiny_skia::Pixmap::decode_png(&png).unwrap();
        let c = pixmap.pixel(xy[0], xy[1]).unwrap();
        assert_eq!((c.red(), c.green(), c.blue()), (GREEN.0, GREEN.1, GREEN.2));
    }

    #[test]
    fn an_empty_scatter_series_keeps_its_legend_entry() {
        let mut fig = scatter(50);
        fig.curves.push(Curve {
            label: "failed".into(),
            points: Vec::new(),
            color: ORANGE,
            style: Style::Points,
        });
        let svg = draw_svg(&fig).unwrap();
        assert!(
            svg.contains(">\nfailed\n</text>"),
            "legend lists the empty series"
        );
        // two legend markers, one path of dots (the first series')
        assert_eq!(svg.matches("<circle").count(), 2);
        assert_eq!(svg.matches("stroke-linecap=\"round\"").count(), 1);
    }

    #[test]
    fn scatter_svg_does_not_depend_on_the_order_of_the_cases() {
        let fig = scatter(300);
        let mut reversed = scatter(300);
        reversed.curves[0].points.reverse();
        assert_eq!(draw_svg(&fig).unwrap(), draw_svg(&reversed).unwrap());
    }
}
