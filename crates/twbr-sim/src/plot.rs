//! Plots of a scenario's trajectories, as SVG and PNG (plotters).
//!
//! The figure shows what the paper's figure shows, or for a free run the
//! coordinates that move (see
//! [`Scenario::plot`](crate::scenario::Scenario::plot)), against t in s. With several trajectories (`--compare`) the first is drawn solid
//! and the others dashed, in the same colour per angle.
//!
//! Text: plotters writes the SVG, naming the generic family `sans-serif` and
//! leaving the glyphs to the viewer. The PNG is that SVG rasterised by resvg
//! with DejaVu Sans (crate `dejavu`, compiled into the binary) as its only
//! font, so no system font or fontconfig is needed. Both are deterministic:
//! the same trajectory gives the same bytes.
//!
//! At most [`MAX_POINTS`] points are drawn per curve (every k-th row, the last
//! row always included); the CSV keeps every row.

use crate::error::SimError;
use crate::trajectory::Trajectory;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use resvg::{tiny_skia, usvg};
use std::sync::{Arc, OnceLock};

/// What a scenario's figure shows: which state columns, against t.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotSpec {
    /// Figure title.
    pub title: String,
    /// The columns plotted (coordinates, quasi-velocities or `energy`), in legend order.
    pub columns: Vec<&'static str>,
    /// Label of the y axis, with unit.
    pub y_label: String,
    /// When the columns have different units: the unit of each column, shown in
    /// its legend entry (empty when they share the unit of the y label).
    pub column_units: Vec<&'static str>,
    /// Horizontal reference lines (value, label), e.g. θ = π for the fall.
    pub references: Vec<(f64, &'static str)>,
}

/// Size of both images, in pixels.
pub const SIZE: (u32, u32) = (1000, 600);

/// Most points drawn per curve.
pub const MAX_POINTS: usize = 2000;

const FONT: &str = "sans-serif";

/// Height of one legend row and of the plotting area, in pixels (for the
/// legend's headroom).
const LEGEND_ROW: f64 = 21.0;
const PLOT_HEIGHT: f64 = 460.0;

const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// The font database of the PNG renderer: DejaVu Sans, also as `sans-serif`.
fn fonts() -> Arc<usvg::fontdb::Database> {
    static DB: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_font_data(dejavu::sans::regular().to_vec());
        db.load_font_data(dejavu::sans::bold().to_vec());
        db.set_sans_serif_family("DejaVu Sans");
        Arc::new(db)
    })
    .clone()
}

/// The symbol of a state column in the paper's notation, e.g. θb1 for
/// theta_b1, α for alpha, dθb1/dt for theta_b1_dot; other names unchanged.
pub fn symbol(name: &str) -> String {
    if let Some(base) = name.strip_suffix("_dot") {
        return format!("d{}/dt", symbol(base));
    }
    const GREEK: [(&str, &str); 8] = [
        ("alpha", "α"),
        ("beta", "β"),
        ("gamma", "γ"),
        ("theta", "θ"),
        ("phi", "φ"),
        ("psi", "ψ"),
        ("omega", "ω"),
        ("tau", "τ"),
    ];
    for (word, greek) in GREEK {
        if name == word {
            return greek.into();
        }
        if let Some(rest) = name.strip_prefix(word).and_then(|r| r.strip_prefix('_')) {
            return format!("{greek}{}", rest.replace('_', ""));
        }
    }
    name.into()
}

/// Points of one column against t, thinned to at most [`MAX_POINTS`].
fn points(traj: &Trajectory, column: &str) -> Result<Vec<(f64, f64)>, SimError> {
    let values = traj
        .column(column)
        .ok_or_else(|| SimError::Plot(format!("no column {column} in the trajectory")))?;
    let n = values.len();
    let stride = n.div_ceil(MAX_POINTS).max(1);
    let mut pts: Vec<(f64, f64)> = (0..n)
        .step_by(stride)
        .map(|i| (traj.t[i], values[i]))
        .collect();
    if n > 0 && (n - 1) % stride != 0 {
        pts.push((traj.t[n - 1], values[n - 1]));
    }
    Ok(pts)
}

struct Curve {
    label: String,
    colour: RGBColor,
    dashed: bool,
    points: Vec<(f64, f64)>,
}

fn curves(spec: &PlotSpec, trajs: &[&Trajectory]) -> Result<Vec<Curve>, SimError> {
    let mut out = Vec::new();
    for (ti, traj) in trajs.iter().enumerate() {
        for (ci, col) in spec.columns.iter().enumerate() {
            let name = match spec.column_units.get(ci) {
                Some(unit) => format!("{} [{unit}]", symbol(col)),
                None => symbol(col),
            };
            let label = match (trajs.len() > 1, traj.stopped_at) {
                (_, Some(t)) => format!("{name} ({}, stopped at t = {t:.3} s)", traj.equations),
                (true, None) => format!("{name} ({})", traj.equations),
                (false, None) => name,
            };
            out.push(Curve {
                label,
                colour: COLOURS[ci % COLOURS.len()],
                dashed: ti > 0,
                points: points(traj, col)?,
            });
        }
    }
    Ok(out)
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() || !hi.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 1.0 };
    (lo - pad, hi + pad)
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    spec: &PlotSpec,
    curves: &[Curve],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |err: DrawingAreaErrorKind<DB::ErrorType>| err.to_string();
    root.fill(&WHITE).map_err(e)?;
    let t0 = curves
        .iter()
        .filter_map(|c| c.points.first())
        .map(|p| p.0)
        .fold(f64::INFINITY, f64::min);
    let t1 = curves
        .iter()
        .filter_map(|c| c.points.last())
        .map(|p| p.0)
        .fold(f64::NEG_INFINITY, f64::max);
    let (t0, t1) = if t0.is_finite() && t1 > t0 {
        (t0, t1)
    } else {
        (0.0, 1.0)
    };
    let (y0, y1) = range(
        curves
            .iter()
            .flat_map(|c| c.points.iter().map(|p| p.1))
            .chain(spec.references.iter().map(|r| r.0)),
    );
    // Headroom for the legend (upper right) so that it covers no curve.
    let legend = (LEGEND_ROW * curves.len() as f64 + 20.0) / PLOT_HEIGHT;
    let y1 = y1 + (y1 - y0) * legend / (1.0 - legend);
    let mut chart = ChartBuilder::on(&root)
        .caption(&spec.title, (FONT, 22))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(t0..t1, y0..y1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(&spec.y_label)
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .light_line_style(RGBColor(240, 240, 240))
        .max_light_lines(2)
        .draw()
        .map_err(e)?;
    for &(value, label) in &spec.references {
        let grey = RGBColor(120, 120, 120);
        chart
            .draw_series(DashedLineSeries::new(
                [(t0, value), (t1, value)],
                3,
                4,
                grey.stroke_width(1),
            ))
            .map_err(e)?;
        chart
            .draw_series(std::iter::once(Text::new(
                label,
                (t0 + 0.01 * (t1 - t0), value),
                (FONT, 15)
                    .into_font()
                    .color(&grey)
                    .pos(Pos::new(HPos::Left, VPos::Bottom)),
            )))
            .map_err(e)?;
    }
    for c in curves {
        let style = c.colour.stroke_width(2);
        let series = if c.dashed {
            chart.draw_series(DashedLineSeries::new(c.points.iter().copied(), 9, 6, style))
        } else {
            chart.draw_series(LineSeries::new(c.points.iter().copied(), style))
        }
        .map_err(e)?;
        let (colour, dashed) = (c.colour, c.dashed);
        series.label(&c.label).legend(move |(x, y)| {
            let end = if dashed { x + 10 } else { x + 24 };
            PathElement::new(vec![(x, y), (end, y)], colour.stroke_width(2))
        });
    }
    chart
        .configure_series_labels()
        .label_font((FONT, 16))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

/// The figure as SVG text.
pub fn render_svg(spec: &PlotSpec, trajs: &[&Trajectory]) -> Result<String, SimError> {
    let curves = curves(spec, trajs)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        draw(root, spec, &curves).map_err(SimError::Plot)?;
    }
    Ok(svg)
}

/// The figure as PNG bytes: the SVG of [`render_svg`], rasterised.
pub fn render_png(spec: &PlotSpec, trajs: &[&Trajectory]) -> Result<Vec<u8>, SimError> {
    svg_to_png(&render_svg(spec, trajs)?)
}

/// Rasterises an SVG with the embedded font (resvg).
pub fn svg_to_png(svg: &str) -> Result<Vec<u8>, SimError> {
    let options = usvg::Options {
        font_family: "DejaVu Sans".into(),
        fontdb: fonts(),
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_str(svg, &options)
        .map_err(|e| SimError::Plot(format!("SVG for the PNG: {e}")))?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| SimError::Plot("empty image".into()))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| SimError::Plot(format!("PNG encoding: {e}")))
}
