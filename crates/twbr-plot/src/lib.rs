//! Line figures for twbr: one or more panels (stacked vertically or side by side), each
//! with line series, text, axis labels, linear or logarithmic axes and a legend, rendered
//! to SVG text (plotters) and to PNG bytes (resvg).
//!
//! A [`Figure`] is plain data; [`Figure::render_svg`] and [`Figure::render_png`] draw it.
//! Items are drawn in the order given, so the legend lists named lines in that order.
//!
//! Text: the SVG names the generic family `sans-serif` and leaves the glyphs to the
//! viewer. The PNG is that SVG rasterised by resvg with DejaVu Sans (crate `dejavu`,
//! compiled into the binary) as its only font, so no system font or fontconfig is needed.
//! Both are deterministic: the same figure gives the same bytes.

mod data;
mod draw;
mod png;

pub use data::{padded_range, thin};
pub use png::svg_to_png;

use std::fmt;

/// A colour, 8 bits per channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// White.
    pub const WHITE: Rgb = Rgb(255, 255, 255);
}

/// The line colours of the figures, in order (matplotlib's "tab10").
pub const PALETTE: [Rgb; 8] = [
    Rgb(31, 119, 180),
    Rgb(214, 39, 40),
    Rgb(44, 160, 44),
    Rgb(148, 103, 189),
    Rgb(255, 127, 14),
    Rgb(140, 86, 75),
    Rgb(227, 119, 194),
    Rgb(23, 190, 207),
];

/// How a line is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stroke {
    pub colour: Rgb,
    /// Width in pixels.
    pub width: u32,
    /// Dashes (length, gap) in pixels; None: solid.
    pub dash: Option<(u32, u32)>,
}

impl Stroke {
    /// A solid line.
    pub fn solid(colour: Rgb, width: u32) -> Self {
        Stroke {
            colour,
            width,
            dash: None,
        }
    }

    /// A dashed line: dashes of `length` pixels, `gap` pixels apart.
    pub fn dashed(colour: Rgb, width: u32, length: u32, gap: u32) -> Self {
        Stroke {
            colour,
            width,
            dash: Some((length, gap)),
        }
    }
}

/// A legend entry: the name, after a sample of the line `swatch` pixels long.
#[derive(Debug, Clone, PartialEq)]
pub struct Legend {
    pub name: String,
    pub swatch: i32,
}

/// A polyline through data points, with an optional legend entry and optional markers.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    pub points: Vec<(f64, f64)>,
    pub stroke: Stroke,
    pub legend: Option<Legend>,
    /// A filled circle of this radius (pixels) at every point.
    pub markers: Option<u32>,
}

impl Line {
    /// A line without legend entry or markers.
    pub fn new(points: Vec<(f64, f64)>, stroke: Stroke) -> Self {
        Line {
            points,
            stroke,
            legend: None,
            markers: None,
        }
    }

    /// The same line with a legend entry.
    pub fn named(mut self, name: impl Into<String>, swatch: i32) -> Self {
        self.legend = Some(Legend {
            name: name.into(),
            swatch,
        });
        self
    }
}

/// Text whose lower left corner is at a data point.
#[derive(Debug, Clone, PartialEq)]
pub struct Text {
    pub at: (f64, f64),
    pub text: String,
    pub colour: Rgb,
    /// Font size in pixels.
    pub size: u32,
}

/// What a panel draws, in order.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    Line(Line),
    Text(Text),
}

/// How an axis maps values.
#[derive(Debug, Clone, PartialEq)]
pub enum Scale {
    /// Linear, with plotters' ticks.
    Linear,
    /// Logarithmic, labelled at these values (all positive).
    Log { ticks: Vec<f64> },
}

/// One axis of a panel.
#[derive(Debug, Clone)]
pub struct Axis {
    /// The axis label.
    pub label: String,
    /// The range shown, lo < hi (both positive on a log axis).
    pub range: (f64, f64),
    pub scale: Scale,
    /// The text of a tick value; None: plotters' default.
    pub tick_format: Option<fn(f64) -> String>,
}

impl Axis {
    /// A linear axis with default tick labels.
    pub fn linear(label: impl Into<String>, range: (f64, f64)) -> Self {
        Axis {
            label: label.into(),
            range,
            scale: Scale::Linear,
            tick_format: None,
        }
    }
}

/// The corner of a panel that holds its legend.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Corner {
    UpperLeft,
    UpperRight,
}

/// The grid lines: `fine` between labelled values (at most `max_fine` per interval, None:
/// plotters' default), `coarse` at labelled values (None: plotters' default grey).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    pub fine: Rgb,
    pub coarse: Option<Rgb>,
    pub max_fine: Option<usize>,
}

/// Sizes of a panel, in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PanelStyle {
    pub title_size: u32,
    /// Space around the panel.
    pub margin: u32,
    /// Height of the x axis' tick labels and label.
    pub x_label_area: u32,
    /// Width of the y axis' tick labels and label.
    pub y_label_area: u32,
    pub tick_size: u32,
    pub axis_label_size: u32,
    pub legend_size: u32,
    pub legend_at: Corner,
    pub grid: Grid,
}

impl Default for PanelStyle {
    fn default() -> Self {
        PanelStyle {
            title_size: 22,
            margin: 20,
            x_label_area: 50,
            y_label_area: 70,
            tick_size: 16,
            axis_label_size: 18,
            legend_size: 16,
            legend_at: Corner::UpperRight,
            grid: Grid {
                fine: Rgb(240, 240, 240),
                coarse: None,
                max_fine: Some(2),
            },
        }
    }
}

/// One plot: a title, two axes and what is drawn in them.
#[derive(Debug, Clone)]
pub struct Panel {
    pub title: Option<String>,
    pub x: Axis,
    pub y: Axis,
    pub items: Vec<Item>,
    pub style: PanelStyle,
}

/// How the panels share the figure.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Layout {
    /// Top to bottom; the heights (pixels) of all panels but the last, which takes the
    /// rest. Empty: equal heights.
    Rows(Vec<u32>),
    /// Side by side, equal widths.
    Columns,
}

/// A figure: panels on a white background.
#[derive(Debug, Clone)]
pub struct Figure {
    /// Width and height in pixels.
    pub size: (u32, u32),
    pub layout: Layout,
    pub panels: Vec<Panel>,
}

impl Figure {
    /// The figure as SVG text.
    pub fn render_svg(&self) -> Result<String, PlotError> {
        draw::check(self)?;
        draw::svg(self)
    }

    /// The figure as PNG bytes: the SVG of [`Figure::render_svg`], rasterised.
    pub fn render_png(&self) -> Result<Vec<u8>, PlotError> {
        svg_to_png(&self.render_svg()?)
    }
}

/// Why a figure could not be rendered.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PlotError {
    /// The figure itself is not drawable (e.g. an empty or reversed axis range).
    Invalid(String),
    /// plotters failed while drawing.
    Draw(String),
    /// The SVG could not be rasterised or encoded as PNG.
    Png(String),
}

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlotError::Invalid(m) => write!(f, "figure: {m}"),
            PlotError::Draw(m) => write!(f, "drawing the figure: {m}"),
            PlotError::Png(m) => write!(f, "PNG: {m}"),
        }
    }
}

impl std::error::Error for PlotError {}
