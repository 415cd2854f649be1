//! The balance figure: the pitch angles (with their trimmed values) above, the inputs
//! below, against t, with the push time and the torque limit; drawn by twbr-plot.

use crate::closed_loop::BalanceRun;
use twbr_plot::{Axis, Figure, Item, Layout, Line, Panel, PanelStyle, Rgb, Stroke, PALETTE};

const MAX_POINTS: usize = 2000;

fn thin(t: &[f64], v: impl Fn(usize) -> f64) -> Vec<(f64, f64)> {
    twbr_plot::thin(t.len(), MAX_POINTS)
        .into_iter()
        .map(|i| (t[i], v(i)))
        .collect()
}

type Series = Vec<(String, Vec<(f64, f64)>)>;

/// One panel: curves against t, dashed horizontal references, the push time.
struct PanelSpec<'a> {
    caption: Option<&'a str>,
    y_label: &'a str,
    series: Series,
    references: Vec<(f64, String)>,
    /// Draw the second and later curves dashed (equal curves stay visible).
    dash_later: bool,
}

fn panel(spec: PanelSpec<'_>, t_end: f64, push: Option<f64>) -> Panel {
    let PanelSpec {
        caption,
        y_label,
        series,
        references,
        dash_later,
    } = spec;
    let (y0, y1) = twbr_plot::padded_range(
        series
            .iter()
            .flat_map(|(_, p)| p.iter().map(|q| q.1))
            .chain(references.iter().map(|r| r.0)),
        0.08,
    );
    let mut items = Vec::new();
    for (k, (label, pts)) in series.into_iter().enumerate() {
        let colour = PALETTE[k % 4];
        // Later series dashed, so that equal curves (τl = τr) stay visible.
        let line = if dash_later && k > 0 {
            Line::new(pts, Stroke::dashed(colour, 2, 9, 6)).named(label, 10)
        } else {
            Line::new(pts, Stroke::solid(colour, 2)).named(label, 24)
        };
        items.push(Item::Line(line));
    }
    if let Some(tp) = push {
        let grey = Rgb(60, 60, 60);
        let line = Line::new(vec![(tp, y0), (tp, y1)], Stroke::dashed(grey, 1, 2, 3));
        items.push(Item::Line(line.named("push", 6)));
    }
    for (value, label) in references {
        let grey = Rgb(110, 110, 110);
        let line = Line::new(
            vec![(0.0, value), (t_end, value)],
            Stroke::dashed(grey, 1, 4, 4),
        );
        let line = if label.is_empty() {
            line
        } else {
            line.named(label, 10)
        };
        items.push(Item::Line(line));
    }
    Panel {
        title: caption.map(str::to_string),
        x: Axis::linear("t (s)", (0.0, t_end.max(1e-9))),
        y: Axis::linear(y_label, (y0, y1)),
        items,
        style: PanelStyle {
            title_size: 18,
            margin: 15,
            x_label_area: 40,
            tick_size: 15,
            axis_label_size: 16,
            legend_size: 14,
            ..PanelStyle::default()
        },
    }
}

/// The figure as SVG text.
pub fn render_svg(
    title: &str,
    run: &BalanceRun,
    targets: &[(usize, f64)],
    limit: Option<f64>,
) -> Result<String, String> {
    let traj = &run.traj;
    let info = traj.info;
    let t_end = traj.t.last().copied().unwrap_or(1.0);
    let angles: Series = targets
        .iter()
        .map(|&(i, _)| {
            (
                twbr_sim::plot::symbol(info.coordinates[i].name),
                thin(&traj.t, |k| traj.states[k][i]),
            )
        })
        .collect();
    let angle_refs: Vec<(f64, String)> = targets
        .iter()
        .map(|&(i, v)| {
            (
                v,
                format!(
                    "trimmed {} = {v:.4}",
                    twbr_sim::plot::symbol(info.coordinates[i].name)
                ),
            )
        })
        .collect();
    let torques: Series = info
        .inputs
        .iter()
        .enumerate()
        .map(|(j, s)| {
            (
                s.name.replace("tau_", "τ"),
                thin(&traj.t, |k| run.inputs[k][j]),
            )
        })
        .collect();
    let torque_refs: Vec<(f64, String)> = limit
        .map(|l| vec![(l, format!("±{l} N·m limit")), (-l, String::new())])
        .unwrap_or_default();
    let top = PanelSpec {
        caption: Some(title),
        y_label: "pitch angle (rad)",
        series: angles,
        references: angle_refs,
        dash_later: false,
    };
    let bottom = PanelSpec {
        caption: None,
        y_label: "input (N·m)",
        series: torques,
        references: torque_refs,
        dash_later: true,
    };
    let figure = Figure {
        size: (1000, 800),
        layout: Layout::Rows(vec![440]),
        panels: vec![
            panel(top, t_end, run.push_time),
            panel(bottom, t_end, run.push_time),
        ],
    };
    figure.render_svg().map_err(|e| e.to_string())
}
