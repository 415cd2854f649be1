//! The perspective camera of the GIF, orbiting a target (the page's viewer gives three.js's
//! camera the same eye, target, up and vertical field of view, so a point is drawn at the
//! same pixel in both): the eye at `distance` from the target, at `azimuth` about +Z and
//! `elevation` above the horizontal, Z up.

/// Field of view, vertical, in radians (also the page's).
pub const FOV: f64 = 0.7;
/// The default view: azimuth and elevation in radians, distance in robot sizes.
pub const AZIMUTH: f64 = -1.0;
pub const ELEVATION: f64 = 0.35;
pub const DISTANCE: f64 = 2.6;

/// A camera looking at a target, for an image of `width` × `height` pixels.
#[derive(Debug, Clone, Copy)]
pub struct Camera {
    eye: [f64; 3],
    right: [f64; 3],
    up: [f64; 3],
    forward: [f64; 3],
    focal: f64,
    width: f64,
    height: f64,
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = dot(a, a).sqrt().max(1e-300);
    a.map(|v| v / n)
}

impl Camera {
    /// The camera orbiting `target`.
    pub fn orbit(
        target: [f64; 3],
        azimuth: f64,
        elevation: f64,
        distance: f64,
        width: f64,
        height: f64,
    ) -> Camera {
        let (ce, se) = (elevation.cos(), elevation.sin());
        let offset = [
            distance * ce * azimuth.cos(),
            distance * ce * azimuth.sin(),
            distance * se,
        ];
        let eye = [
            target[0] + offset[0],
            target[1] + offset[1],
            target[2] + offset[2],
        ];
        let forward = unit(sub(target, eye));
        let right = unit(cross(forward, [0.0, 0.0, 1.0]));
        let up = cross(right, forward);
        Camera {
            eye,
            right,
            up,
            forward,
            focal: 0.5 * height / (FOV / 2.0).tan(),
            width,
            height,
        }
    }

    /// Pixel coordinates and depth of a point, or `None` behind the near plane.
    pub fn project(&self, p: [f64; 3]) -> Option<(f64, f64, f64)> {
        let d = sub(p, self.eye);
        let z = dot(d, self.forward);
        if z < 1e-6 {
            return None;
        }
        let (x, y) = (dot(d, self.right), dot(d, self.up));
        Some((
            self.width / 2.0 + self.focal * x / z,
            self.height / 2.0 - self.focal * y / z,
            z,
        ))
    }

    /// The brightness of a face of normal `n` (either side): lit from above the camera.
    pub fn shade(&self, n: [f64; 3]) -> f64 {
        let light = unit([
            -self.forward[0] + 0.3 * self.up[0],
            -self.forward[1] + 0.3 * self.up[1],
            -self.forward[2] + 0.3 * self.up[2] + 0.5,
        ]);
        0.45 + 0.55 * dot(unit(n), light).abs()
    }
}

/// The normal of a polygon (Newell's method).
pub fn normal(points: &[[f64; 3]]) -> [f64; 3] {
    let mut n = [0.0; 3];
    for (i, a) in points.iter().enumerate() {
        let b = points[(i + 1) % points.len()];
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    n
}
