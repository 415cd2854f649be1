//! The GIF's bodies, depth-correct at every sample: a z-buffered triangle rasteriser (as
//! the page's WebGL does it), `SAMPLES` × `SAMPLES` samples per pixel, composited over
//! the image by the share of each pixel's samples that a body covers (anti-aliased
//! edges). What a body hides is hidden wherever it is, whatever the order of the faces:
//! stacked, overlapping and interpenetrating bodies are drawn as they are.

use tiny_skia::Pixmap;

/// Samples per pixel along x and along y.
pub const SAMPLES: usize = 3;

/// Colour and depth of every sample of a `width` × `height` image.
pub struct DepthLayer {
    width: usize,
    height: usize,
    /// 1/z of the nearest surface so far at each sample, 0 where there is none.
    inverse_depth: Vec<f32>,
    colour: Vec<[u8; 3]>,
    /// The samples written lie in x0..x1, y0..y1 (empty when x0 >= x1).
    written: [usize; 4],
}

/// A screen point: pixel coordinates and the camera's depth z > 0 (`Camera::project`).
pub type ScreenPoint = (f64, f64, f64);

impl DepthLayer {
    /// An empty layer over an image of `width` × `height` pixels.
    pub fn new(width: u32, height: u32) -> DepthLayer {
        let (w, h) = (width as usize * SAMPLES, height as usize * SAMPLES);
        DepthLayer {
            width: w,
            height: h,
            inverse_depth: vec![0.0; w * h],
            colour: vec![[0; 3]; w * h],
            written: [w, h, 0, 0],
        }
    }

    /// A flat convex polygon (a fan of triangles from its first point) in one colour.
    pub fn polygon(&mut self, points: &[ScreenPoint], rgb: [u8; 3]) {
        for k in 1..points.len().saturating_sub(1) {
            self.triangle([points[0], points[k], points[k + 1]], rgb);
        }
    }

    /// A triangle in one colour, kept at the samples where it is nearer than what is
    /// there. The depth is interpolated as 1/z, linear on the screen for a plane.
    pub fn triangle(&mut self, p: [ScreenPoint; 3], rgb: [u8; 3]) {
        let s = SAMPLES as f64;
        let v = p.map(|(x, y, z)| (x * s, y * s, 1.0 / z));
        let edge = |a: (f64, f64, f64), b: (f64, f64, f64), x: f64, y: f64| {
            (b.0 - a.0) * (y - a.1) - (b.1 - a.1) * (x - a.0)
        };
        let area = edge(v[0], v[1], v[2].0, v[2].1);
        if area.is_nan() || area.abs() <= 1e-12 {
            return; // edge-on (or not finite): covers no sample
        }
        let lo = |i: usize| {
            v.iter()
                .map(|q| [q.0, q.1][i])
                .fold(f64::INFINITY, f64::min)
        };
        let hi = |i: usize| {
            v.iter()
                .map(|q| [q.0, q.1][i])
                .fold(f64::NEG_INFINITY, f64::max)
        };
        let x0 = (lo(0) - 0.5).ceil().max(0.0) as usize;
        let y0 = (lo(1) - 0.5).ceil().max(0.0) as usize;
        let x1 = ((hi(0) - 0.5).floor() + 1.0).clamp(0.0, self.width as f64) as usize;
        let y1 = ((hi(1) - 0.5).floor() + 1.0).clamp(0.0, self.height as f64) as usize;
        if x0 >= x1 || y0 >= y1 {
            return;
        }
        let b = &mut self.written;
        *b = [b[0].min(x0), b[1].min(y0), b[2].max(x1), b[3].max(y1)];
        // Barycentric weights of the sample centres, stepped along each row; a sample on
        // an edge belongs to both triangles (no cracks between the faces of a body).
        let inv = 1.0 / area;
        let weights = |x: f64, y: f64| {
            [
                edge(v[1], v[2], x, y) * inv,
                edge(v[2], v[0], x, y) * inv,
                edge(v[0], v[1], x, y) * inv,
            ]
        };
        let step = {
            let (a, b) = (weights(0.0, 0.0), weights(1.0, 0.0));
            [b[0] - a[0], b[1] - a[1], b[2] - a[2]]
        };
        let eps = -1e-9;
        for y in y0..y1 {
            let mut w = weights(x0 as f64 + 0.5, y as f64 + 0.5);
            let row = y * self.width;
            for x in x0..x1 {
                if w[0] >= eps && w[1] >= eps && w[2] >= eps {
                    let d = (w[0] * v[0].2 + w[1] * v[1].2 + w[2] * v[2].2) as f32;
                    let i = row + x;
                    if d > self.inverse_depth[i] {
                        self.inverse_depth[i] = d;
                        self.colour[i] = rgb;
                    }
                }
                for k in 0..3 {
                    w[k] += step[k];
                }
            }
        }
    }

    /// The layer over `image` (as large as the layer's image): each pixel blended with the
    /// mean colour of its covered samples, by their share.
    pub fn composite(&self, image: &mut Pixmap) {
        let width = image.width() as usize;
        let n = (SAMPLES * SAMPLES) as u32;
        // Only the pixels over written samples.
        let [x0, y0, x1, y1] = self.written;
        let (px0, px1) = (x0 / SAMPLES, x1.div_ceil(SAMPLES).min(width));
        let (py0, py1) = (y0 / SAMPLES, y1.div_ceil(SAMPLES));
        let data = image.data_mut();
        for (x, y) in (py0..py1).flat_map(|y| (px0..px1).map(move |x| (x, y))) {
            let px = &mut data[4 * (y * width + x)..4 * (y * width + x) + 4];
            let (x, y) = (x * SAMPLES, y * SAMPLES);
            let (mut covered, mut sum) = (0u32, [0u32; 3]);
            for j in y..y + SAMPLES {
                for i in x..x + SAMPLES {
                    let k = j * self.width + i;
                    if self.inverse_depth[k] > 0.0 {
                        covered += 1;
                        for (total, c) in sum.iter_mut().zip(self.colour[k]) {
                            *total += u32::from(c);
                        }
                    }
                }
            }
            if covered > 0 {
                // Over an opaque image: sum/n is the covered colour times its share.
                for (c, total) in px.iter_mut().zip(sum) {
                    let under = u32::from(*c) * (n - covered);
                    *c = ((total + under + n / 2) / n) as u8;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layer_pixel(layer: &DepthLayer, x: u32, y: u32) -> [u8; 3] {
        let mut pm = Pixmap::new(4, 4).unwrap();
        pm.fill(tiny_skia::Color::WHITE);
        layer.composite(&mut pm);
        let c = pm.pixel(x, y).unwrap();
        [c.red(), c.green(), c.blue()]
    }

    #[test]
    fn the_nearer_triangle_wins_whatever_the_order() {
        let square = |z: f64| [(0.0, 0.0, z), (4.0, 0.0, z), (4.0, 4.0, z), (0.0, 4.0, z)];
        for near_first in [false, true] {
            let mut layer = DepthLayer::new(4, 4);
            let (near, far) = (square(1.0), square(2.0));
            if near_first {
                layer.polygon(&near, [255, 0, 0]);
                layer.polygon(&far, [0, 0, 255]);
            } else {
                layer.polygon(&far, [0, 0, 255]);
                layer.polygon(&near, [255, 0, 0]);
            }
            assert_eq!(layer_pixel(&layer, 2, 2), [255, 0, 0]);
        }
    }

    #[test]
    fn interpenetrating_faces_cross_where_their_depths_do() {
        // Two squares over the whole image, one tilted: the tilted one is nearer on the
        // left half, farther on the right.
        let mut layer = DepthLayer::new(4, 4);
        let flat = [
            (0.0, 0.0, 2.0),
            (4.0, 0.0, 2.0),
            (4.0, 4.0, 2.0),
            (0.0, 4.0, 2.0),
        ];
        let tilted = [
            (0.0, 0.0, 1.0),
            (4.0, 0.0, 4.0),
            (4.0, 4.0, 4.0),
            (0.0, 4.0, 1.0),
        ];
        layer.polygon(&flat, [0, 0, 255]);
        layer.polygon(&tilted, [255, 0, 0]);
        assert_eq!(layer_pixel(&layer, 0, 1), [255, 0, 0]);
        assert_eq!(layer_pixel(&layer, 3, 1), [0, 0, 255]);
    }

    #[test]
    fn edges_blend_with_the_image_by_coverage() {
        let mut layer = DepthLayer::new(4, 4);
        // Covers the left half of pixel column 1 (x from 0 to 1.5).
        layer.polygon(
            &[
                (0.0, 0.0, 1.0),
                (1.5, 0.0, 1.0),
                (1.5, 4.0, 1.0),
                (0.0, 4.0, 1.0),
            ],
            [0, 0, 0],
        );
        assert_eq!(layer_pixel(&layer, 0, 1), [0, 0, 0]);
        let edge = layer_pixel(&layer, 1, 1);
        assert!(edge[0] > 60 && edge[0] < 200, "{edge:?}");
        assert_eq!(layer_pixel(&layer, 2, 1), [255, 255, 255]);
    }
}
