//! Figures render deterministically, and a figure that cannot be drawn is an error.

use twbr_plot::{
    Axis, Figure, Item, Layout, Line, Panel, PanelStyle, PlotError, Scale, Stroke, Text, PALETTE,
};

fn panel(title: &str) -> Panel {
    let points: Vec<(f64, f64)> = (0..50)
        .map(|i| (i as f64 * 0.1, (i as f64 * 0.2).sin()))
        .collect();
    Panel {
        title: Some(title.into()),
        x: Axis::linear("t (s)", (0.0, 5.0)),
        y: Axis::linear("angle (rad)", (-1.2, 1.2)),
        items: vec![
            Item::Line(Line::new(points.clone(), Stroke::solid(PALETTE[0], 2)).named("θb1", 24)),
            Item::Line(Line::new(points, Stroke::dashed(PALETTE[1], 2, 9, 6)).named("θb2", 10)),
            Item::Text(Text {
                at: (0.1, 1.0),
                text: "θ = 1".into(),
                colour: PALETTE[2],
                size: 15,
            }),
        ],
        style: PanelStyle::default(),
    }
}

fn two_rows() -> Figure {
    Figure {
        size: (800, 600),
        layout: Layout::Rows(vec![300]),
        panels: vec![panel("top"), panel("bottom")],
    }
}

#[test]
fn same_figure_same_bytes() {
    let fig = two_rows();
    let svg = fig.render_svg().unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("θb2") && svg.contains("bottom"));
    assert_eq!(svg, fig.render_svg().unwrap());
    let png = fig.render_png().unwrap();
    assert_eq!(&png[1..4], b"PNG");
    assert_eq!(png, two_rows().render_png().unwrap());
}

#[test]
fn log_axes_and_columns() {
    let mut p = panel("log");
    p.x = Axis {
        label: "N".into(),
        range: (0.8, 10.0),
        scale: Scale::Log {
            ticks: vec![1.0, 2.0, 4.0, 8.0],
        },
        tick_format: Some(|v| format!("{v:.0}")),
    };
    p.y.range = (0.1, 10.0);
    p.y.scale = Scale::Log {
        ticks: vec![0.1, 1.0, 10.0],
    };
    p.items = vec![Item::Line(Line {
        markers: Some(4),
        ..Line::new(vec![(1.0, 0.5), (8.0, 5.0)], Stroke::solid(PALETTE[0], 2))
    })];
    let fig = Figure {
        size: (900, 300),
        layout: Layout::Columns,
        panels: vec![p, panel("linear"), panel("linear")],
    };
    let svg = fig.render_svg().unwrap();
    assert!(svg.contains("<circle") && svg.contains("\n8\n"), "{svg}");
}

#[test]
fn undrawable_figures_are_errors() {
    let mut fig = two_rows();
    fig.panels[1].y.range = (1.0, 1.0);
    assert_eq!(
        fig.render_svg().unwrap_err(),
        PlotError::Invalid("panel 2: y range 1..1".into())
    );
    let mut fig = two_rows();
    fig.panels[0].x.scale = Scale::Log { ticks: vec![1.0] };
    assert_eq!(
        fig.render_svg().unwrap_err().to_string(),
        "figure: panel 1: x range 0..5"
    );
    let mut fig = two_rows();
    fig.layout = Layout::Rows(vec![100, 100]);
    assert!(matches!(fig.render_svg(), Err(PlotError::Invalid(_))));
    fig.panels.clear();
    assert!(matches!(fig.render_svg(), Err(PlotError::Invalid(_))));
    assert!(matches!(
        twbr_plot::svg_to_png("not svg"),
        Err(PlotError::Png(_))
    ));
}
