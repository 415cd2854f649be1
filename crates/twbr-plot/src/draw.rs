//! Drawing a [`Figure`] with plotters.

use crate::{Axis, Corner, Figure, Item, Layout, Panel, PlotError, Rgb, Scale};
use plotters::coord::combinators::BindKeyPoints;
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

const FONT: &str = "sans-serif";

fn colour(c: Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

/// Refuses a figure plotters cannot draw, naming the panel and axis.
pub(crate) fn check(fig: &Figure) -> Result<(), PlotError> {
    let invalid = |m: String| Err(PlotError::Invalid(m));
    if fig.panels.is_empty() {
        return invalid("no panel".into());
    }
    if fig.size.0 == 0 || fig.size.1 == 0 {
        return invalid(format!("size {}×{} is empty", fig.size.0, fig.size.1));
    }
    if let Layout::Rows(heights) = &fig.layout {
        if !heights.is_empty() && heights.len() + 1 != fig.panels.len() {
            return invalid(format!(
                "{} row heights for {} panels (one fewer expected)",
                heights.len(),
                fig.panels.len()
            ));
        }
        if heights.iter().sum::<u32>() >= fig.size.1 {
            return invalid(format!(
                "row heights {heights:?} leave no room in a height of {}",
                fig.size.1
            ));
        }
    }
    for (i, p) in fig.panels.iter().enumerate() {
        for (name, a) in [("x", &p.x), ("y", &p.y)] {
            let (lo, hi) = a.range;
            let positive = !matches!(a.scale, Scale::Log { .. }) || lo > 0.0;
            if !(lo.is_finite() && hi.is_finite() && lo < hi && positive) {
                return invalid(format!("panel {}: {name} range {lo}..{hi}", i + 1));
            }
        }
    }
    Ok(())
}

/// The figure as SVG text.
pub(crate) fn svg(fig: &Figure) -> Result<String, PlotError> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, fig.size).into_drawing_area();
        figure(&root, fig).map_err(PlotError::Draw)?;
    }
    Ok(out)
}

fn figure<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, fig: &Figure) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let n = fig.panels.len();
    let areas = match &fig.layout {
        Layout::Rows(heights) if !heights.is_empty() => {
            let mut areas = Vec::with_capacity(n);
            let mut rest = root.clone();
            for &h in heights {
                let (top, bottom) = rest.split_vertically(h);
                areas.push(top);
                rest = bottom;
            }
            areas.push(rest);
            areas
        }
        Layout::Rows(_) if n == 1 => vec![root.clone()],
        Layout::Rows(_) => root.split_evenly((n, 1)),
        Layout::Columns => root.split_evenly((1, n)),
    };
    for (area, p) in areas.iter().zip(&fig.panels) {
        panel(area, p)?;
    }
    root.present().map_err(|e| e.to_string())
}

fn linear(a: &Axis) -> RangedCoordf64 {
    (a.range.0..a.range.1).into()
}

fn log(a: &Axis, ticks: &[f64]) -> impl Ranged<ValueType = f64> + ValueFormatter<f64> {
    (a.range.0..a.range.1)
        .log_scale()
        .with_key_points(ticks.to_vec())
}

fn panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    match (&p.x.scale, &p.y.scale) {
        (Scale::Linear, Scale::Linear) => chart(area, p, linear(&p.x), linear(&p.y)),
        (Scale::Linear, Scale::Log { ticks }) => chart(area, p, linear(&p.x), log(&p.y, ticks)),
        (Scale::Log { ticks }, Scale::Linear) => chart(area, p, log(&p.x, ticks), linear(&p.y)),
        (Scale::Log { ticks: tx }, Scale::Log { ticks: ty }) => {
            chart(area, p, log(&p.x, tx), log(&p.y, ty))
        }
    }
}

fn chart<DB, X, Y>(area: &DrawingArea<DB, Shift>, p: &Panel, x: X, y: Y) -> Result<(), String>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let e = |err: DrawingAreaErrorKind<DB::ErrorType>| err.to_string();
    let s = &p.style;
    let mut builder = ChartBuilder::on(area);
    if let Some(title) = &p.title {
        builder.caption(title, (FONT, s.title_size));
    }
    let mut chart = builder
        .margin(s.margin)
        .x_label_area_size(s.x_label_area)
        .y_label_area_size(s.y_label_area)
        .build_cartesian_2d(x, y)
        .map_err(e)?;
    let x_format = p.x.tick_format.map(|f| move |v: &f64| f(*v));
    let y_format = p.y.tick_format.map(|f| move |v: &f64| f(*v));
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(&p.x.label)
        .y_desc(&p.y.label)
        .label_style((FONT, s.tick_size))
        .axis_desc_style((FONT, s.axis_label_size))
        .light_line_style(colour(s.grid.fine));
    if let Some(c) = s.grid.coarse {
        mesh.bold_line_style(colour(c));
    }
    if let Some(k) = s.grid.max_fine {
        mesh.max_light_lines(k);
    }
    if let Some(f) = &x_format {
        mesh.x_label_formatter(f);
    }
    if let Some(f) = &y_format {
        mesh.y_label_formatter(f);
    }
    mesh.draw().map_err(e)?;
    let mut named = false;
    for item in &p.items {
        match item {
            Item::Line(line) => {
                let c = colour(line.stroke.colour);
                let style = c.stroke_width(line.stroke.width);
                let points = line.points.iter().copied();
                let series = match line.stroke.dash {
                    Some((length, gap)) => {
                        chart.draw_series(DashedLineSeries::new(points, length, gap, style))
                    }
                    None => chart.draw_series(LineSeries::new(points, style)),
                }
                .map_err(e)?;
                if let Some(legend) = &line.legend {
                    named = true;
                    let swatch = legend.swatch;
                    series.label(&legend.name).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + swatch, y)], style)
                    });
                }
                if let Some(r) = line.markers {
                    chart
                        .draw_series(line.points.iter().map(|&q| Circle::new(q, r, c.filled())))
                        .map_err(e)?;
                }
            }
            Item::Text(t) => {
                let font = (FONT, t.size)
                    .into_font()
                    .color(&colour(t.colour))
                    .pos(Pos::new(HPos::Left, VPos::Bottom));
                chart
                    .draw_series(std::iter::once(plotters::element::Text::new(
                        t.text.clone(),
                        t.at,
                        font,
                    )))
                    .map_err(e)?;
            }
        }
    }
    if named {
        let position = match s.legend_at {
            Corner::UpperLeft => SeriesLabelPosition::UpperLeft,
            Corner::UpperRight => SeriesLabelPosition::UpperRight,
        };
        chart
            .configure_series_labels()
            .label_font((FONT, s.legend_size))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .position(position)
            .draw()
            .map_err(e)?;
    }
    Ok(())
}
