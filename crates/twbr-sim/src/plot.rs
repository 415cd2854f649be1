//! Plots of a scenario's trajectories, as SVG and PNG (drawn by twbr-plot).
//!
//! The figure shows what the paper's figure shows, or for a free run the
//! coordinates that move (see
//! [`Scenario::plot`](crate::scenario::Scenario::plot)), against t in s. With several trajectories (`--compare`) the first is drawn solid
//! and the others dashed, in the same colour per angle.
//!
//! Text: the SVG names the generic family `sans-serif` and leaves the glyphs to
//! the viewer; the PNG is rasterised with DejaVu Sans compiled into the binary,
//! so no system font or fontconfig is needed (see [`twbr_plot`]). Both are
//! deterministic: the same trajectory gives the same bytes.
//!
//! At most [`MAX_POINTS`] points are drawn per curve (every k-th row, the last
//! row always included); the CSV keeps every row.

use crate::error::SimError;
use crate::trajectory::Trajectory;
use twbr_plot::{Axis, Figure, Item, Layout, Line, Panel, PanelStyle, Rgb, Stroke, Text, PALETTE};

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

/// Height of one legend row and of the plotting area, in pixels (for the
/// legend's headroom).
const LEGEND_ROW: f64 = 21.0;
const PLOT_HEIGHT: f64 = 460.0;

/// The reference lines and their labels.
const GREY: Rgb = Rgb(120, 120, 120);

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
    Ok(twbr_plot::thin(values.len(), MAX_POINTS)
        .into_iter()
        .map(|i| (traj.t[i], values[i]))
        .collect())
}

/// The curves: one per column and trajectory, the first trajectory solid, the
/// others dashed, one colour per column.
fn curves(spec: &PlotSpec, trajs: &[&Trajectory]) -> Result<Vec<Line>, SimError> {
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
            let colour = PALETTE[ci % PALETTE.len()];
            let (stroke, swatch) = if ti > 0 {
                (Stroke::dashed(colour, 2, 9, 6), 10)
            } else {
                (Stroke::solid(colour, 2), 24)
            };
            out.push(Line::new(points(traj, col)?, stroke).named(label, swatch));
        }
    }
    Ok(out)
}

/// The figure: the curves against t, the references dashed and labelled.
fn figure(spec: &PlotSpec, trajs: &[&Trajectory]) -> Result<Figure, SimError> {
    let curves = curves(spec, trajs)?;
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
    let (y0, y1) = twbr_plot::padded_range(
        curves
            .iter()
            .flat_map(|c| c.points.iter().map(|p| p.1))
            .chain(spec.references.iter().map(|r| r.0)),
        0.05,
    );
    // Headroom for the legend (upper right) so that it covers no curve.
    let legend = (LEGEND_ROW * curves.len() as f64 + 20.0) / PLOT_HEIGHT;
    let y1 = y1 + (y1 - y0) * legend / (1.0 - legend);
    let mut items = Vec::new();
    for &(value, label) in &spec.references {
        let line = Line::new(
            vec![(t0, value), (t1, value)],
            Stroke::dashed(GREY, 1, 3, 4),
        );
        items.push(Item::Line(line));
        items.push(Item::Text(Text {
            at: (t0 + 0.01 * (t1 - t0), value),
            text: label.into(),
            colour: GREY,
            size: 15,
        }));
    }
    items.extend(curves.into_iter().map(Item::Line));
    Ok(Figure {
        size: SIZE,
        layout: Layout::Rows(Vec::new()),
        panels: vec![Panel {
            title: Some(spec.title.clone()),
            x: Axis::linear("t (s)", (t0, t1)),
            y: Axis::linear(spec.y_label.clone(), (y0, y1)),
            items,
            style: PanelStyle::default(),
        }],
    })
}

fn plot_error(e: twbr_plot::PlotError) -> SimError {
    SimError::Plot(e.to_string())
}

/// The figure as SVG text.
pub fn render_svg(spec: &PlotSpec, trajs: &[&Trajectory]) -> Result<String, SimError> {
    figure(spec, trajs)?.render_svg().map_err(plot_error)
}

/// The figure as PNG bytes: the SVG of [`render_svg`], rasterised.
pub fn render_png(spec: &PlotSpec, trajs: &[&Trajectory]) -> Result<Vec<u8>, SimError> {
    svg_to_png(&render_svg(spec, trajs)?)
}

/// Rasterises an SVG with the embedded font (resvg).
pub fn svg_to_png(svg: &str) -> Result<Vec<u8>, SimError> {
    twbr_plot::svg_to_png(svg).map_err(plot_error)
}
