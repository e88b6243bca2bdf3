//! Drawing a [`Figure`] as SVG and rendering it to PNG.

use super::{Curve, Figure, PlotError, Style};
use crate::palette::Rgb;
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::collections::HashSet;
use std::fmt::Write;

fn color(c: Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

/// Radius of a case's marker in scatter figures, pixels.
const MARKER_RADIUS: i32 = 4;

/// Dots per `<path>` element: one path per case would make the SVG tree (and the run's
/// memory) grow with the number of cases, one path for all would make the rasteriser's
/// edge list do so.
const MARKERS_PER_PATH: usize = 256;

/// Round-capped zero-length strokes, one per pixel in `pixels` (sorted, so the SVG does not
/// depend on the order the cases finished in), as `<path>` elements.
fn marker_paths(pixels: &HashSet<(i32, i32)>, color: Rgb) -> String {
    let mut sorted: Vec<_> = pixels.iter().copied().collect();
    sorted.sort_unstable();
    let Rgb(r, g, b) = color;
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
fn put_markers(name: &str, svg: &str, markers: &[String]) -> Result<String, PlotError> {
    let mut out = svg.to_string();
    for (i, path) in markers.iter().enumerate() {
        let missing = || PlotError::Render {
            figure: name.to_string(),
            message: format!("scatter series {i} missing from the SVG"),
        };
        let at = out
            .find(&format!("\n{}\n</text>", marker_placeholder(i)))
            .ok_or_else(missing)?;
        let start = out[..at].rfind("<text").ok_or_else(missing)?;
        let end = at + out[at..].find("</text>").ok_or_else(missing)? + "</text>".len();
        out.replace_range(start..end, path);
    }
    Ok(out)
}

/// The axes' ranges of a figure, fitted to its drawable points unless it sets the x range.
#[derive(Clone, Copy)]
struct Frame {
    x: (f64, f64),
    y: (f64, f64),
}

/// Whether a point can be drawn on the figure's axes.
fn drawable(fig: &Figure, (x, y): (f64, f64)) -> bool {
    y.is_finite() && x.is_finite() && (!fig.log_y || y > 0.0) && (!fig.log_x || x > 0.0)
}

impl Frame {
    /// The axes fitted to the figure's drawable points; `None` when it has none.
    fn fit(fig: &Figure) -> Option<Self> {
        let finite: Vec<(f64, f64)> = fig
            .curves
            .iter()
            .flat_map(|c| c.points.iter().copied())
            .filter(|&p| drawable(fig, p))
            .collect();
        if finite.is_empty() {
            return None;
        }
        let (mut x0, mut x1) = finite.iter().fold((f64::MAX, f64::MIN), |(a, b), (x, _)| {
            (a.min(*x), b.max(*x))
        });
        if let Some(r) = fig.x_range.filter(|r| r.0.is_finite() && r.1.is_finite()) {
            (x0, x1) = r;
        }
        if x1 <= x0 {
            (x0, x1) = if fig.log_x {
                (x0 / 2.0, x1 * 2.0)
            } else {
                (x0 - 1.0, x1 + 1.0)
            };
        }
        if fig.log_x && x1 >= 10.0 * x0 && x0 > 0.0 {
            // a log axis over a decade or more reaches the decades around it, each labelled
            (x0, x1) = (
                10f64.powf(x0.log10().floor()),
                10f64.powf(x1.log10().ceil()),
            );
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
            let pad = if y1 > y0 {
                (y1 - y0) * 0.08
            } else {
                y0.abs().max(1.0) * 0.1
            };
            y0 -= pad;
            y1 += pad;
        }
        Some(Self {
            x: (x0, x1),
            y: (y0, y1),
        })
    }

    /// The axes of a figure with nothing to draw: its x range if it sets one, else one
    /// decade (log) or the unit interval (linear), on each axis.
    fn empty(fig: &Figure) -> Self {
        let unit = |log: bool| if log { (1.0, 10.0) } else { (0.0, 1.0) };
        let x = fig
            .x_range
            .filter(|r| r.0.is_finite() && r.1.is_finite() && r.1 > r.0)
            .filter(|r| !fig.log_x || r.0 > 0.0)
            .unwrap_or(unit(fig.log_x));
        Self {
            x,
            y: unit(fig.log_y),
        }
    }
}

/// What a figure says in place of its points when none can be drawn (every case failed
/// before contact, say, so no metric is finite).
pub const NOTHING_TO_DRAW: &str = "nothing to draw: no case has a finite value here";

/// A drawing error of figure `fig`.
fn render_error(fig: &Figure) -> impl Fn(&dyn std::fmt::Display) -> PlotError + '_ {
    |e| PlotError::Render {
        figure: fig.name.clone(),
        message: e.to_string(),
    }
}

/// A linear or logarithmic axis over f64 values.
trait Axis: Ranged<ValueType = f64> + ValueFormatter<f64> {}

impl<T: Ranged<ValueType = f64> + ValueFormatter<f64>> Axis for T {}

type Chart<'a, 'b, X, Y> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<X, Y>>;

/// Draws one curve. A scatter's dots are drawn by `marker_paths` in place of a
/// placeholder text (at the axes' corner, inside the chart) once the SVG is complete; an
/// empty series keeps its legend entry.
fn draw_curve<X: Axis, Y: Axis>(
    chart: &mut Chart<'_, '_, X, Y>,
    fig: &Figure,
    c: &Curve,
    frame: Frame,
    markers: &mut Vec<String>,
) -> Result<(), PlotError> {
    let err = render_error(fig);
    let data = c.points.iter().copied().filter(|&p| drawable(fig, p));
    let s = ShapeStyle::from(&color(c.color)).stroke_width(2);
    let line = move |(x, y): (i32, i32)| PathElement::new(vec![(x, y), (x + 24, y)], s);
    match c.style {
        Style::Dashed => {
            chart
                .draw_series(DashedLineSeries::new(data, 8, 5, s))
                .map_err(|e| err(&e))?
                .label(c.label.as_str())
                .legend(line);
        }
        Style::Solid => {
            chart
                .draw_series(LineSeries::new(data, s))
                .map_err(|e| err(&e))?
                .label(c.label.as_str())
                .legend(line);
        }
        Style::Points => {
            let pixels: HashSet<_> = data.map(|p| chart.backend_coord(&p)).collect();
            let placeholder = (!pixels.is_empty()).then(|| {
                markers.push(marker_paths(&pixels, c.color));
                Text::new(
                    marker_placeholder(markers.len() - 1),
                    (frame.x.0, frame.y.0),
                    ("sans-serif", 1),
                )
            });
            let fill = ShapeStyle::from(&color(c.color)).filled();
            chart
                .draw_series(placeholder)
                .map_err(|e| err(&e))?
                .label(c.label.as_str())
                .legend(move |(x, y)| Circle::new((x + 12, y), MARKER_RADIUS, fill));
        }
    }
    Ok(())
}

/// Draws the mesh, the curves and the legend into a chart with axes `X`, `Y`, and
/// [`NOTHING_TO_DRAW`] in the middle when the figure is `empty`.
fn draw_chart<'a, 'b: 'a, X: Axis, Y: Axis>(
    mut chart: Chart<'a, 'b, X, Y>,
    fig: &Figure,
    (frame, empty): (Frame, bool),
    markers: &mut Vec<String>,
) -> Result<(), PlotError> {
    let err = render_error(fig);
    let label = |log: bool, span: f64| {
        move |v: &f64| {
            if log {
                tick(*v)
            } else {
                linear_tick(*v, span)
            }
        }
    };
    chart
        .configure_mesh()
        .x_label_formatter(&label(fig.log_x, frame.x.1 - frame.x.0))
        .y_label_formatter(&label(fig.log_y, frame.y.1 - frame.y.0))
        .x_desc(fig.x_label.as_str())
        .y_desc(fig.y_label.as_str())
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(|e| err(&e))?;
    for c in &fig.curves {
        draw_curve(&mut chart, fig, c, frame, markers)?;
    }
    if empty {
        let centre = |(a, b): (f64, f64), log: bool| {
            if log {
                (a * b).sqrt()
            } else {
                0.5 * (a + b)
            }
        };
        let at = (centre(frame.x, fig.log_x), centre(frame.y, fig.log_y));
        let style = TextStyle::from(("sans-serif", 20).into_font())
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Center));
        chart
            .draw_series(std::iter::once(Text::new(NOTHING_TO_DRAW, at, style)))
            .map_err(|e| err(&e))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .position(legend_corner(fig, frame))
        .draw()
        .map_err(|e| err(&e))?;
    Ok(())
}

/// The corner for the legend: the first of lower right, upper right, upper left and lower
/// left whose legend-sized region (45% of the width, 35% of the height) covers the fewest
/// markers of the figure's point curves.
fn legend_corner(fig: &Figure, frame: Frame) -> SeriesLabelPosition {
    let unit = |v: f64, (a, b): (f64, f64), log: bool| {
        if log {
            (v.ln() - a.ln()) / (b.ln() - a.ln())
        } else {
            (v - a) / (b - a)
        }
    };
    let points: Vec<(f64, f64)> = fig
        .curves
        .iter()
        .filter(|c| c.style == Style::Points)
        .flat_map(|c| c.points.iter().copied())
        .filter(|&p| drawable(fig, p))
        .map(|(x, y)| (unit(x, frame.x, fig.log_x), unit(y, frame.y, fig.log_y)))
        .collect();
    let covered = |right: bool, upper: bool| {
        points
            .iter()
            .filter(|(u, v)| {
                (if right { *u > 0.55 } else { *u < 0.45 })
                    && (if upper { *v > 0.65 } else { *v < 0.35 })
            })
            .count()
    };
    [
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::LowerLeft, false, false),
    ]
    .into_iter()
    .min_by_key(|&(_, right, upper)| covered(right, upper))
    .map_or(SeriesLabelPosition::LowerRight, |(p, _, _)| p)
}

/// The figure as SVG text, 800 x 520 pixels; a figure with no drawable point gets its
/// axes, its legend and [`NOTHING_TO_DRAW`].
pub fn draw_svg(fig: &Figure) -> Result<String, PlotError> {
    let err = render_error(fig);
    let fitted = Frame::fit(fig);
    let empty = fitted.is_none();
    let frame = fitted.unwrap_or_else(|| Frame::empty(fig));
    let mut svg = String::new();
    let mut markers = Vec::new();
    {
        let root = SVGBackend::with_string(&mut svg, (800, 520)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut builder = ChartBuilder::on(&root);
        builder
            .caption(&fig.title, ("sans-serif", 24))
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(72);
        let ((x0, x1), (y0, y1)) = (frame.x, frame.y);
        let linear = |a: f64, b: f64| RangedCoordf64::from(a..b);
        // a log axis is labelled at every decade it spans, its minor grid at 2..9 of each
        let log = |a: f64, b: f64| {
            let (major, minor) = decades(a, b);
            (a..b)
                .log_scale()
                .with_key_points(major)
                .with_light_points(minor)
        };
        match (fig.log_x, fig.log_y) {
            (true, true) => {
                let c = builder.build_cartesian_2d(log(x0, x1), log(y0, y1));
                draw_chart(c.map_err(|e| err(&e))?, fig, (frame, empty), &mut markers)?
            }
            (true, false) => {
                let c = builder.build_cartesian_2d(log(x0, x1), linear(y0, y1));
                draw_chart(c.map_err(|e| err(&e))?, fig, (frame, empty), &mut markers)?
            }
            (false, true) => {
                let c = builder.build_cartesian_2d(linear(x0, x1), log(y0, y1));
                draw_chart(c.map_err(|e| err(&e))?, fig, (frame, empty), &mut markers)?
            }
            (false, false) => {
                let c = builder.build_cartesian_2d(linear(x0, x1), linear(y0, y1));
                draw_chart(c.map_err(|e| err(&e))?, fig, (frame, empty), &mut markers)?
            }
        }
        root.present().map_err(|e| err(&e))?;
    }
    put_markers(&fig.name, &svg, &markers)
}
/// The decades within `[a, b]` (both positive), and the 2..9 multiples of each decade
/// within it: the major and minor ticks of a log axis.
fn decades(a: f64, b: f64) -> (Vec<f64>, Vec<f64>) {
    let (lo, hi) = (a.log10().floor() as i32, b.log10().ceil() as i32);
    let inside = |v: f64| v >= a * (1.0 - 1e-12) && v <= b * (1.0 + 1e-12);
    let major = (lo..=hi)
        .map(|k| 10f64.powi(k))
        .filter(|&v| inside(v))
        .collect();
    let minor = (lo..=hi)
        .flat_map(|k| (2..=9).map(move |m| f64::from(m) * 10f64.powi(k)))
        .filter(|&v| inside(v))
        .collect();
    (major, minor)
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

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Renders SVG text (of figure `name`) to PNG bytes with the bundled font.
pub fn svg_to_png(svg: &str, name: &str) -> Result<Vec<u8>, PlotError> {
    let fail = |message: String| PlotError::Render {
        figure: name.to_string(),
        message,
    };
    use resvg::{tiny_skia, usvg};
    let mut opt = usvg::Options::default();
    opt.fontdb_mut().load_font_data(FONT.to_vec());
    opt.fontdb_mut().set_sans_serif_family("DejaVu Sans");
    let tree = usvg::Tree::from_str(svg, &opt).map_err(|e| fail(e.to_string()))?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| fail("empty figure".into()))?;
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap.encode_png().map_err(|e| fail(e.to_string()))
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

    use crate::palette::{GREEN, ORANGE};

    #[test]
    fn a_log_axis_from_1e4_to_1e6_is_labelled_at_each_decade() {
        let (major, minor) = decades(1e4, 1e6);
        assert_eq!(major, vec![1e4, 1e5, 1e6]);
        assert_eq!(minor.len(), 16);
        assert_eq!(
            major.iter().map(|&v| tick(v)).collect::<Vec<_>>(),
            ["1e4", "1e5", "1e6"]
        );
        // a sweep inside one decade still gets its minor grid
        let (major, minor) = decades(3e4, 9e4);
        assert!(major.is_empty());
        assert_eq!(minor, vec![3e4, 4e4, 5e4, 6e4, 7e4, 8e4, 9e4]);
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
        let png = svg_to_png(&svg, "scatter").unwrap();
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
    fn a_figure_with_nothing_finite_says_so_in_place_of_its_points() {
        let mut fig = scatter(20);
        for p in &mut fig.curves[0].points {
            p.1 = f64::NAN;
        }
        fig.curves[0].points.push((0.0, 1.0)); // off a log axis
        let svg = draw_svg(&fig).unwrap();
        assert!(svg.contains(NOTHING_TO_DRAW), "the note is drawn");
        assert!(svg.contains(">\npassed\n</text>"), "the legend stays");
        assert!(!svg.contains("stroke-linecap=\"round\""), "no dots");
        // and it renders: the note's pixels are dark in the middle of the plot
        let png = svg_to_png(&svg, "scatter").unwrap();
        let pixmap = resvg::tiny_skia::Pixmap::decode_png(&png).unwrap();
        let dark = (300..500)
            .flat_map(|x| (240..290).map(move |y| (x, y)))
            .filter(|&(x, y)| pixmap.pixel(x, y).unwrap().red() < 100)
            .count();
        assert!(dark > 100, "{dark} dark pixels where the note is");
        // a figure with a drawable point does not say it
        assert!(!draw_svg(&scatter(20)).unwrap().contains(NOTHING_TO_DRAW));
    }

    #[test]
    fn scatter_svg_does_not_depend_on_the_order_of_the_cases() {
        let fig = scatter(300);
        let mut reversed = scatter(300);
        reversed.curves[0].points.reverse();
        assert_eq!(draw_svg(&fig).unwrap(), draw_svg(&reversed).unwrap());
    }
}
