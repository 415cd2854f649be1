//! The page: one self-contained HTML file (no network at view time). The scene is
//! embedded as JSON; the viewer (`viewer.js`, inlined after three.js 0.187.0, also
//! inlined: `vendor/three-0.187.0/`) draws it with WebGL and a depth buffer: the bodies
//! over a ground grid, the contact points and a trail, an orbiting camera (drag; wheel to
//! zoom), play, pause, a time scrubber, a speed control, and a panel with the time and the
//! values of the CSV's columns. `?t=SECONDS` opens it paused at that time.

use crate::scene::Scene;
use crate::shapes::Rgb;
use std::fmt::Write;

const TEMPLATE: &str = include_str!("page.html");
const VIEWER: &str = include_str!("viewer.js");
/// three.js 0.187.0: the exports the viewer uses, bundled and minified into one classic
/// script (the global `THREE`) by `vendor/three-0.187.0/rebuild.sh`.
pub const THREE_JS: &str = include_str!("../vendor/three-0.187.0/three.iife.min.js");

/// A number with at most `decimals` decimals, trailing zeros dropped.
fn num(out: &mut String, v: f64, decimals: usize) {
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        &s
    };
    out.push_str(if s == "-0" { "0" } else { s });
}

fn list(out: &mut String, values: impl Iterator<Item = f64>, decimals: usize) {
    out.push('[');
    for (i, v) in values.enumerate() {
        if i > 0 {
            out.push(',');
        }
        num(out, v, decimals);
    }
    out.push(']');
}

fn string(out: &mut String, s: &str) {
    out.push_str(&serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into()));
}

fn hex(c: Rgb) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// The scene as JSON (numbers to 10 µm and 1e-5 for rotations; the panel's values to 6
/// decimals), `speed` the initial playback speed.
pub fn scene_json(scene: &Scene, speed: f64) -> String {
    let mut o = String::with_capacity(64 * 1024);
    o.push_str("{\"model\":");
    string(&mut o, &scene.model);
    o.push_str(",\"title\":");
    string(&mut o, &scene.title);
    o.push_str(",\"source\":");
    string(&mut o, &scene.source);
    let _ = write!(o, ",\"speed\":{speed},\"fps\":{},\"ground\":", scene.fps);
    num(&mut o, scene.ground, 5);
    o.push_str(",\"size\":");
    num(&mut o, scene.size, 5);
    o.push_str(",\"columns\":[");
    for (i, c) in scene.columns.iter().enumerate() {
        if i > 0 {
            o.push(',');
        }
        string(&mut o, c);
    }
    o.push_str("],\"warnings\":[");
    for (i, w) in scene.warnings.iter().enumerate() {
        if i > 0 {
            o.push(',');
        }
        string(&mut o, w);
    }
    o.push_str("],\"bodies\":[");
    for (i, b) in scene.bodies.iter().enumerate() {
        if i > 0 {
            o.push(',');
        }
        o.push_str("{\"name\":");
        string(&mut o, &b.name);
        o.push_str(",\"vertices\":");
        list(&mut o, b.mesh.vertices.iter().flatten().copied(), 5);
        o.push_str(",\"faces\":[");
        for (k, f) in b.mesh.faces.iter().enumerate() {
            if k > 0 {
                o.push(',');
            }
            let _ = write!(o, "[\"{}\"", hex(f.colour));
            for v in &f.vertices {
                let _ = write!(o, ",{v}");
            }
            o.push(']');
        }
        o.push_str("]}");
    }
    o.push_str("],\"frames\":[");
    for (k, f) in scene.frames.iter().enumerate() {
        if k > 0 {
            o.push(',');
        }
        o.push_str("{\"t\":");
        num(&mut o, f.t, 9);
        o.push_str(",\"poses\":");
        let poses = f
            .poses
            .iter()
            .flat_map(|(c, r)| c.iter().chain(r.iter().flatten()).copied());
        list(&mut o, poses, 5);
        o.push_str(",\"trail\":");
        list(&mut o, scene.trail_points(f).iter().flatten().copied(), 5);
        o.push_str(",\"contacts\":");
        list(&mut o, f.contacts.iter().flatten().copied(), 5);
        o.push_str(",\"values\":");
        list(&mut o, f.values.iter().copied(), 6);
        o.push('}');
    }
    o.push_str("]}");
    o
}

/// Text safe inside `<script>` and HTML text.
fn in_script(s: &str) -> String {
    s.replace("</", "<\\/")
}

fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `template` with each `{{KEY}}` replaced by its value, in one pass (a value is never
/// searched for markers).
fn fill(template: &str, values: &[(&str, String)]) -> String {
    let mut out =
        String::with_capacity(template.len() + values.iter().map(|v| v.1.len()).sum::<usize>());
    let mut rest = template;
    while let Some(i) = rest.find("{{") {
        out.push_str(&rest[..i]);
        let after = &rest[i + 2..];
        match values
            .iter()
            .find(|(k, _)| after.starts_with(&format!("{k}}}}}")))
        {
            Some((k, v)) => {
                out.push_str(v);
                rest = &after[k.len() + 2..];
            }
            None => {
                out.push_str("{{");
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

/// The whole page.
pub fn page(scene: &Scene, speed: f64) -> String {
    fill(
        TEMPLATE,
        &[
            (
                "TITLE",
                escape_html(&format!("{} — {}", scene.model, scene.source)),
            ),
            ("SCENE", in_script(&scene_json(scene, speed))),
            ("THREE", in_script(THREE_JS)),
            ("VIEWER", in_script(VIEWER)),
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short() {
        let mut s = String::new();
        num(&mut s, 1.250000, 5);
        s.push(' ');
        num(&mut s, -0.000001, 5);
        s.push(' ');
        num(&mut s, 3.0, 5);
        assert_eq!(s, "1.25 0 3");
    }

    #[test]
    fn markers_are_filled_once() {
        let got = fill(
            "<{{A}}|{{B}}|{{C}",
            &[("A", "{{B}}".into()), ("B", "b".into())],
        );
        assert_eq!(got, "<{{B}}|b|{{C}");
    }

    #[test]
    fn the_inlined_three_js_is_the_pinned_one_and_needs_no_escaping() {
        assert!(THREE_JS.starts_with("/* three.js 0.187.0 "));
        assert!(THREE_JS.contains("=\"187\""), "REVISION 187");
        // in_script leaves it as it is: no `</` that could close its tag.
        assert!(!THREE_JS.contains("</"));
        assert!(!THREE_JS.contains("<!--") && !THREE_JS.to_lowercase().contains("<script"));
    }

    #[test]
    fn script_text_cannot_close_its_tag() {
        assert_eq!(in_script("a</script>b"), "a<\\/script>b");
    }
}
