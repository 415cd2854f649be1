//! The animated GIF: the page's scene from its default view, rasterised in software with
//! a time bar at the bottom, one frame per 1/fps s of playback (`speed` s of simulated
//! time per second), on a fixed 256-colour palette (no per-frame quantiser: same scene,
//! same bytes), encoded by the `gif` crate. The grid, the trail, the contact points and
//! the time bar are tiny-skia's paths; the bodies go through a depth buffer
//! ([`crate::raster`]), so that the nearest surface is drawn at every pixel.

use crate::camera::{normal, Camera, AZIMUTH, DISTANCE, ELEVATION};
use crate::raster::{DepthLayer, ScreenPoint};
use crate::scene::{world, Frame, Scene};
use crate::{invalid, Result};
use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Stroke, Transform};

/// Image size in pixels.
pub const WIDTH: u32 = 480;
pub const HEIGHT: u32 = 320;

const BACKGROUND: [u8; 3] = [244, 244, 239];

/// Levels of each channel in the colour cube, and grey levels after it.
const CUBE: u32 = 6;
const GREYS: u32 = 40;

/// The palette: a 6 × 6 × 6 colour cube, then 40 greys.
fn palette() -> Vec<u8> {
    let mut p = Vec::with_capacity(256 * 3);
    for r in 0..CUBE {
        for g in 0..CUBE {
            for b in 0..CUBE {
                p.extend([r, g, b].map(|v| (v * 255 / (CUBE - 1)) as u8));
            }
        }
    }
    for k in 0..GREYS {
        p.extend([(k * 255 / (GREYS - 1)) as u8; 3]);
    }
    p
}

/// The palette index of a colour: a grey (channels within 12 of each other) on the grey
/// ramp, anything else in the cube.
fn index_of(r: u8, g: u8, b: u8) -> u8 {
    let level = |v: u8, n: u32| (u32::from(v) * (n - 1) + 127) / 255;
    let (lo, hi) = (r.min(g).min(b), r.max(g).max(b));
    let i = if hi - lo <= 12 {
        CUBE * CUBE * CUBE
            + level(
                ((u32::from(r) + u32::from(g) + u32::from(b)) / 3) as u8,
                GREYS,
            )
    } else {
        (level(r, CUBE) * CUBE + level(g, CUBE)) * CUBE + level(b, CUBE)
    };
    i as u8
}

fn paint(rgb: [u8; 3]) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(Color::from_rgba8(rgb[0], rgb[1], rgb[2], 255));
    p.anti_alias = true;
    p
}

/// One frame of the scene as an image.
pub fn draw(scene: &Scene, k: usize) -> Result<Pixmap> {
    let (w, h) = (f64::from(WIDTH), f64::from(HEIGHT));
    let mut pm = Pixmap::new(WIDTH, HEIGHT).ok_or_else(|| crate::AnimError("no image".into()))?;
    pm.fill(Color::from_rgba8(
        BACKGROUND[0],
        BACKGROUND[1],
        BACKGROUND[2],
        255,
    ));
    let f = &scene.frames[k];
    let target = scene.centre(f);
    let cam = Camera::orbit(target, AZIMUTH, ELEVATION, DISTANCE * scene.size, w, h);
    let line = |pm: &mut Pixmap, pts: &[(f64, f64)], rgb: [u8; 3], width: f32| {
        let mut pb = PathBuilder::new();
        for (i, p) in pts.iter().enumerate() {
            if i == 0 {
                pb.move_to(p.0 as f32, p.1 as f32);
            } else {
                pb.line_to(p.0 as f32, p.1 as f32);
            }
        }
        if let Some(path) = pb.finish() {
            let stroke = Stroke {
                width,
                ..Stroke::default()
            };
            pm.stroke_path(&path, &paint(rgb), &stroke, Transform::identity(), None);
        }
    };
    // Ground grid.
    let step = 10f64.powf((scene.size / 2.0).log10().round());
    let half = (2.5 * scene.size / step).ceil() * step;
    let (gx, gy) = (
        (target[0] / step).round() * step,
        (target[1] / step).round() * step,
    );
    let n = (2.0 * half / step).round() as i64;
    for i in 0..=n {
        let s = -half + i as f64 * step;
        for (a, b) in [
            ([gx + s, gy - half], [gx + s, gy + half]),
            ([gx - half, gy + s], [gx + half, gy + s]),
        ] {
            let p = cam.project([a[0], a[1], scene.ground]);
            let q = cam.project([b[0], b[1], scene.ground]);
            if let (Some(p), Some(q)) = (p, q) {
                line(&mut pm, &[(p.0, p.1), (q.0, q.1)], [201, 201, 192], 1.0);
            }
        }
    }
    // Trail.
    let count = scene.trail_points(f).len();
    for i in 0..count {
        let pts: Vec<(f64, f64)> = scene.frames[..=k]
            .iter()
            .filter_map(|g| scene.trail_points(g).get(i).and_then(|p| cam.project(*p)))
            .map(|p| (p.0, p.1))
            .collect();
        line(&mut pm, &pts, [208, 64, 64], 1.5);
    }
    // The bodies, over the grid and the trail, the nearest at every sample.
    let mut layer = DepthLayer::new(WIDTH, HEIGHT);
    for (pts, rgb) in faces(scene, f, &cam) {
        layer.polygon(&pts, rgb);
    }
    layer.composite(&mut pm);
    for c in &f.contacts {
        if let Some(p) = cam.project(*c) {
            if let Some(path) = PathBuilder::from_circle(p.0 as f32, p.1 as f32, 3.0) {
                pm.fill_path(
                    &path,
                    &paint([224, 32, 32]),
                    FillRule::Winding,
                    Transform::identity(),
                    None,
                );
            }
        }
    }
    // Time bar.
    let (t0, t1) = (scene.frames[0].t, scene.frames[scene.frames.len() - 1].t);
    let share = if t1 > t0 { (f.t - t0) / (t1 - t0) } else { 1.0 };
    let bar = |x0: f64, x1: f64, rgb: [u8; 3], pm: &mut Pixmap| {
        if let Some(r) =
            tiny_skia::Rect::from_ltrb(x0 as f32, (h - 6.0) as f32, x1 as f32, (h - 2.0) as f32)
        {
            pm.fill_rect(r, &paint(rgb), Transform::identity(), None);
        }
    };
    bar(4.0, w - 4.0, [210, 210, 205], &mut pm);
    bar(4.0, 4.0 + (w - 8.0) * share, [78, 121, 167], &mut pm);
    Ok(pm)
}

/// A face on screen: its points (pixels and depth) and its shaded colour.
type Polygon = (Vec<ScreenPoint>, [u8; 3]);

/// Every face of every body at frame `f` (a face with a point behind the camera is left
/// out).
fn faces(scene: &Scene, f: &Frame, cam: &Camera) -> Vec<Polygon> {
    let mut out = Vec::new();
    for (b, (c, r)) in scene.bodies.iter().zip(&f.poses) {
        let world: Vec<[f64; 3]> = b.mesh.vertices.iter().map(|v| world(c, r, v)).collect();
        for face in &b.mesh.faces {
            let pts: Vec<[f64; 3]> = face.vertices.iter().map(|&i| world[i]).collect();
            let scr: Option<Vec<(f64, f64, f64)>> = pts.iter().map(|p| cam.project(*p)).collect();
            let Some(scr) = scr else { continue };
            let k = cam.shade(normal(&pts));
            let rgb = face
                .colour
                .map(|v| (f64::from(v) * k).round().clamp(0.0, 255.0) as u8);
            out.push((scr, rgb));
        }
    }
    out
}

/// The frames shown by a GIF at `fps` frames per second of playback and `speed`.
pub fn frame_indices(scene: &Scene, fps: f64, speed: f64) -> Result<Vec<usize>> {
    if !(speed.is_finite() && speed > 0.0) {
        return invalid(format!("--speed must be positive, got {speed}"));
    }
    let (t0, t1) = (scene.frames[0].t, scene.frames[scene.frames.len() - 1].t);
    let n = ((t1 - t0) * fps / speed + 1e-9).floor() as usize + 1;
    let mut out: Vec<usize> = (0..n)
        .map(|i| scene.frame_at(t0 + i as f64 * speed / fps))
        .collect();
    out.dedup();
    Ok(out)
}

/// The animated GIF (looping) of `scene`, `fps` frames per second of playback.
pub fn render(scene: &Scene, fps: f64, speed: f64) -> Result<Vec<u8>> {
    let indices = frame_indices(scene, fps, speed)?;
    let delay = (100.0 / fps).round().clamp(2.0, 65535.0) as u16;
    let mut bytes = Vec::new();
    {
        let fail = |e: gif::EncodingError| crate::AnimError(format!("GIF: {e}"));
        let mut enc =
            gif::Encoder::new(&mut bytes, WIDTH as u16, HEIGHT as u16, &palette()).map_err(fail)?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(fail)?;
        for &k in &indices {
            let pm = draw(scene, k)?;
            let pixels: Vec<u8> = pm
                .pixels()
                .iter()
                .map(|p| index_of(p.red(), p.green(), p.blue()))
                .collect();
            let mut frame =
                gif::Frame::from_indexed_pixels(WIDTH as u16, HEIGHT as u16, pixels, None);
            frame.delay = delay;
            enc.write_frame(&frame).map_err(fail)?;
        }
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nearer_body_is_drawn_in_front_where_the_painters_algorithm_fails() {
        let (scene, cube) = Scene::cube_on_slab();
        let pm = draw(&scene, 0).unwrap();
        let cam = Camera::orbit(
            scene.centre(&scene.frames[0]),
            AZIMUTH,
            ELEVATION,
            DISTANCE * scene.size,
            f64::from(WIDTH),
            f64::from(HEIGHT),
        );
        let at = |p: [f64; 3]| {
            let (x, y, _) = cam.project(p).unwrap();
            let c = pm.pixel(x as u32, y as u32).unwrap();
            [c.red(), c.green(), c.blue()].map(i32::from)
        };
        // The cube's centre and a point of it just above the slab: blue, not the slab's red.
        for p in [cube, [cube[0], cube[1], 0.15]] {
            let [r, _, b] = at(p);
            assert!(b > r + 60, "the cube at {p:?} is drawn {:?}", [r, b]);
        }
        // The slab's top near the camera: red.
        let [r, _, b] = at([0.9 * AZIMUTH.cos(), 0.9 * AZIMUTH.sin(), 0.1]);
        assert!(r > b + 60, "the slab is drawn {:?}", [r, b]);
    }

    #[test]
    fn the_palette_holds_every_index() {
        let p = palette();
        assert_eq!(p.len(), 256 * 3);
        for (r, g, b) in [(0, 0, 0), (255, 255, 255), (244, 244, 239), (78, 121, 167)] {
            let i = usize::from(index_of(r, g, b));
            let got = &p[3 * i..3 * i + 3];
            for (a, b) in got.iter().zip([r, g, b]) {
                assert!(
                    (i32::from(*a) - i32::from(b)).abs() <= 26,
                    "{got:?} for {r},{g},{b}"
                );
            }
        }
    }
}
