//! The scale figure: four log–log panels against N, side by side (twbr-plot): derivation
//! time, operations (of m, f, SE and of the articulated-body recursion), `state_derivative`
//! time, and the trunk's first bending frequency.

use super::{Row, SEGMENTS};
use anyhow::Result;
use twbr_plot::{
    Axis, Corner, Figure, Grid, Item, Layout, Line, Panel, PanelStyle, Rgb, Scale, Stroke,
};

/// The figure's size in pixels.
const SIZE: (u32, u32) = (2000, 520);
const BLUE: Rgb = Rgb(31, 119, 180);
const GREY: Rgb = Rgb(120, 120, 120);
const ORANGE: Rgb = Rgb(255, 127, 14);

/// 1-2-5 steps of each decade within [lo, hi]: the labelled values of a log axis.
fn key_points(lo: f64, hi: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mut decade = 10f64.powf(lo.log10().floor());
    while decade <= hi {
        for m in [1.0, 2.0, 5.0] {
            let v = m * decade;
            if (lo..=hi).contains(&v) {
                out.push(v);
            }
        }
        decade *= 10.0;
    }
    out
}

/// A number for an axis label, without trailing zeros.
fn label(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// N as an axis label.
fn whole(v: f64) -> String {
    format!("{v:.0}")
}

/// A second measured series of a panel: the first's name, its own, its points.
type Second<'a> = Option<(&'a str, &'a str, &'a [(f64, f64)])>;

/// One panel: y against N on log–log axes, with an optional N² reference line and an
/// optional second measured series.
fn panel(
    title: &str,
    y_desc: &str,
    points: &[(f64, f64)],
    square_reference: bool,
    second: Second,
) -> Panel {
    let mut ys: Vec<f64> = points.iter().map(|p| p.1).collect();
    if let Some((_, _, more)) = second {
        ys.extend(more.iter().map(|p| p.1));
    }
    let reference: Vec<(f64, f64)> = match (square_reference, points.first()) {
        (true, Some(&(x0, y0))) => SEGMENTS
            .iter()
            .map(|&n| f64::from(n))
            .map(|x| (x, y0 * (x / x0).powi(2)))
            .collect(),
        _ => Vec::new(),
    };
    ys.extend(reference.iter().map(|p| p.1));
    let (lo, hi) = ys
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &y| {
            (a.min(y), b.max(y))
        });
    let (lo, hi) = if lo.is_finite() && hi > lo {
        (lo / 1.5, hi * 1.5)
    } else if lo.is_finite() {
        (lo / 2.0, lo * 2.0)
    } else {
        (0.1, 10.0)
    };
    let mut items = Vec::new();
    if !reference.is_empty() {
        let line = Line::new(reference, Stroke::dashed(GREY, 1, 6, 5));
        items.push(Item::Line(line.named("∝ N²", 20)));
    }
    let first = second.map_or("measured", |s| s.0);
    let mut measured = Line::new(points.to_vec(), Stroke::solid(BLUE, 2)).named(first, 20);
    measured.markers = Some(4);
    items.push(Item::Line(measured));
    if let Some((_, name, more)) = second {
        let mut line = Line::new(more.to_vec(), Stroke::solid(ORANGE, 2)).named(name, 20);
        line.markers = Some(4);
        items.push(Item::Line(line));
    }
    Panel {
        title: Some(title.to_string()),
        x: Axis {
            label: "N (trunk segments)".into(),
            range: (0.8, 40.0),
            scale: Scale::Log {
                ticks: SEGMENTS.iter().map(|&n| f64::from(n)).collect(),
            },
            tick_format: Some(whole),
        },
        y: Axis {
            label: y_desc.into(),
            range: (lo, hi),
            scale: Scale::Log {
                ticks: key_points(lo, hi),
            },
            tick_format: Some(label),
        },
        items,
        style: PanelStyle {
            title_size: 20,
            margin: 18,
            x_label_area: 45,
            y_label_area: 75,
            tick_size: 14,
            axis_label_size: 16,
            legend_size: 14,
            legend_at: Corner::UpperLeft,
            grid: Grid {
                fine: Rgb::WHITE,
                coarse: Some(Rgb(225, 225, 225)),
                max_fine: None,
            },
        },
    }
}

/// The figure as SVG text: four log–log panels against N.
pub fn render_svg(rows: &[Row], derivation_label: &str) -> Result<String> {
    let pick = |f: &dyn Fn(&Row) -> Option<f64>| -> Vec<(f64, f64)> {
        rows.iter()
            .filter_map(|r| f(r).map(|y| (f64::from(r.n), y)))
            .collect()
    };
    let derive = pick(&|r| r.derive_seconds);
    let ops = pick(&|r| r.operations.map(|o| o as f64));
    let recursion = pick(&|r| r.recursion_operations.map(|o| o as f64));
    let eval = pick(&|r| r.eval_ns.map(|t| t / 1e3));
    let bending = pick(&|r| r.bending_hz);
    let figure = Figure {
        size: SIZE,
        layout: Layout::Columns,
        panels: vec![
            panel(derivation_label, "wall time (s)", &derive, false, None),
            panel(
                "operations (IR)",
                "operations",
                &ops,
                true,
                Some(("m, f, SE", "articulated-body recursion", &recursion)),
            ),
            panel(
                "state_derivative (criterion)",
                "time per call (µs)",
                &eval,
                true,
                None,
            ),
            panel(
                "first bending frequency (trunk on a held chassis)",
                "frequency (Hz)",
                &bending,
                false,
                None,
            ),
        ],
    };
    Ok(figure.render_svg()?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figure_from_rows() {
        let rows: Vec<Row> = SEGMENTS
            .iter()
            .map(|&n| Row {
                n,
                derive_seconds: (n < 8).then_some(f64::from(n)),
                operations: Some(100 * u64::from(n * n)),
                recursion_operations: Some(300 * u64::from(n)),
                recursive: Some(n >= 16),
                eval_ns: Some(50.0 * f64::from(n)),
                codegen_seconds: Some(0.25),
                bending_hz: Some(3.0 - 1.0 / f64::from(n)),
            })
            .collect();
        let svg = render_svg(&rows, "derivation").unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("∝ N²"));
        let png = twbr_plot::svg_to_png(&svg).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        assert_eq!(
            key_points(0.3, 60.0),
            [0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0]
        );
        assert_eq!(label(0.25), "0.25");
    }
}
