//! How each body is drawn, as a mesh of flat polygons in its body frame (centred on its
//! centroid): a rolling disc as a disc of its radius about its axle; a declared box,
//! cylinder or sphere as declared; any other body as the uniform box with its mass and
//! principal inertias (as Drake's inertia visualisation does), or, when those violate the
//! triangle inequality, as a sphere of its mass (with a warning).

use twbr_model::{BodyInfo, BodyPose, DrawnAs};

/// An RGB colour.
pub type Rgb = [u8; 3];

/// A flat polygon: its colour and the indices of its vertices, in order round it.
#[derive(Debug, Clone, PartialEq)]
pub struct Face {
    pub colour: Rgb,
    pub vertices: Vec<usize>,
}

/// Vertices (body frame) and faces.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    pub vertices: Vec<[f64; 3]>,
    pub faces: Vec<Face>,
}

/// Body colours when the model gives none, in body order.
const PALETTE: [&str; 8] = [
    "#4e79a7", "#f28e2b", "#59a14f", "#b07aa1", "#76b7b2", "#edc948", "#e15759", "#9c755f",
];
const DISC: &str = "#505050";
/// Segments round a disc, a cylinder or a sphere.
const SEGMENTS: usize = 24;
/// A side of an inertia box is drawn at least this fraction of its longest side (a thin
/// rod's inertias give sides of zero).
pub const MIN_SIDE: f64 = 0.04;

/// `#rrggbb` → RGB (black for anything else).
pub fn rgb(hex: &str) -> Rgb {
    let byte = |i: usize| {
        hex.get(i..i + 2)
            .and_then(|s| u8::from_str_radix(s, 16).ok())
            .unwrap_or(0)
    };
    [byte(1), byte(3), byte(5)]
}

fn lighter(c: Rgb) -> Rgb {
    c.map(|v| (f64::from(v) + (255.0 - f64::from(v)) * 0.45).round() as u8)
}

/// The box sides (√(6(J₂+J₃−J₁)/m), …) of the uniform box with mass `m` and principal
/// inertias `j`, or `None` when they violate the triangle inequality (beyond round-off)
/// or the mass is not positive.
pub fn inertia_box(m: f64, j: [f64; 3]) -> Option<[f64; 3]> {
    if m.is_nan() || m <= 0.0 {
        return None;
    }
    let tol = 1e-9 * (j[0].abs() + j[1].abs() + j[2].abs());
    let side = |a: f64, b: f64, c: f64| {
        let s = b + c - a;
        (s >= -tol).then(|| (6.0 * s.max(0.0) / m).sqrt())
    };
    Some([
        side(j[0], j[1], j[2])?,
        side(j[1], j[2], j[0])?,
        side(j[2], j[0], j[1])?,
    ])
}

/// The radius of the uniform sphere of mass `m` whose inertia 2/5·m·r² is the mean of `j`.
pub fn inertia_sphere(m: f64, j: [f64; 3]) -> f64 {
    let mean = (j[0].abs() + j[1].abs() + j[2].abs()) / 3.0;
    if m > 0.0 {
        (2.5 * mean / m).sqrt()
    } else {
        0.0
    }
}

/// The mesh of body `index`, and a warning when it could not be drawn as intended.
/// `fallback` is the radius of the sphere drawn for a body of no size (a point mass).
pub fn mesh(
    info: &BodyInfo,
    pose: &BodyPose,
    index: usize,
    fallback: f64,
) -> (Mesh, Option<String>) {
    let colour = rgb(info.colour.unwrap_or(match info.drawn_as {
        DrawnAs::Disc => DISC,
        _ => PALETTE[index % PALETTE.len()],
    }));
    let d = pose.dims;
    let point = |what: &str| {
        (
            sphere(fallback, colour),
            Some(format!(
                "body {}: {what}; drawn as a small sphere",
                info.name
            )),
        )
    };
    match info.drawn_as {
        DrawnAs::Disc => (cylinder(d[0], 0.2 * d[0], info.axis, colour), None),
        DrawnAs::Cylinder => (cylinder(d[0], d[1], info.axis, colour), None),
        DrawnAs::Box => (cuboid([d[0], d[1], d[2]], colour), None),
        DrawnAs::Sphere => (sphere(d[0], colour), None),
        DrawnAs::Inertia => match inertia_box(pose.mass, pose.inertia) {
            Some(sides) => {
                let longest = sides.iter().copied().fold(0.0, f64::max);
                if longest > 0.0 {
                    (
                        cuboid(sides.map(|s| s.max(MIN_SIDE * longest)), colour),
                        None,
                    )
                } else {
                    point("its inertias are zero")
                }
            }
            None => {
                let r = inertia_sphere(pose.mass, pose.inertia);
                let warning = format!(
                    "body {}: its inertias ({}, {}, {}) violate the triangle inequality; \
                     drawn as a sphere of its mass",
                    info.name, pose.inertia[0], pose.inertia[1], pose.inertia[2]
                );
                if r > 0.0 {
                    (sphere(r, colour), Some(warning))
                } else {
                    point("it has no positive mass and inertia")
                }
            }
        },
    }
}

/// A box with sides `s` along x, y, z.
pub fn cuboid(s: [f64; 3], colour: Rgb) -> Mesh {
    let h = s.map(|v| v / 2.0);
    let vertices = (0..8)
        .map(|i| {
            [
                if i & 1 == 0 { -h[0] } else { h[0] },
                if i & 2 == 0 { -h[1] } else { h[1] },
                if i & 4 == 0 { -h[2] } else { h[2] },
            ]
        })
        .collect();
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let faces = quads
        .iter()
        .map(|q| Face {
            colour,
            vertices: q.to_vec(),
        })
        .collect();
    Mesh { vertices, faces }
}

/// Axis `axis` of a vector given along (axis, u, v).
fn along(axis: usize, a: f64, u: f64, v: f64) -> [f64; 3] {
    let mut p = [0.0; 3];
    p[axis] = a;
    p[(axis + 1) % 3] = u;
    p[(axis + 2) % 3] = v;
    p
}

/// A cylinder of `radius` and `length` about body axis `axis`, its caps in sectors of two
/// shades (so that its spin shows).
pub fn cylinder(radius: f64, length: f64, axis: usize, colour: Rgb) -> Mesh {
    let (n, h) = (SEGMENTS, length / 2.0);
    let light = lighter(colour);
    let mut vertices = Vec::with_capacity(2 * n + 2);
    for side in [-h, h] {
        for k in 0..n {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            vertices.push(along(axis, side, radius * a.cos(), radius * a.sin()));
        }
    }
    vertices.push(along(axis, -h, 0.0, 0.0));
    vertices.push(along(axis, h, 0.0, 0.0));
    let mut faces = Vec::with_capacity(3 * n);
    for k in 0..n {
        let k1 = (k + 1) % n;
        let shade = if (k / 3) % 2 == 0 { colour } else { light };
        faces.push(Face {
            colour,
            vertices: vec![k, k1, n + k1, n + k],
        });
        faces.push(Face {
            colour: shade,
            vertices: vec![2 * n, k1, k],
        });
        faces.push(Face {
            colour: shade,
            vertices: vec![2 * n + 1, n + k, n + k1],
        });
    }
    Mesh { vertices, faces }
}

/// A sphere of `radius`, in longitude sectors of two shades.
pub fn sphere(radius: f64, colour: Rgb) -> Mesh {
    let (n, m) = (SEGMENTS / 2, SEGMENTS / 4 + 2);
    let light = lighter(colour);
    let mut vertices = Vec::with_capacity(n * (m + 1));
    for i in 0..=m {
        let lat = std::f64::consts::PI * (i as f64 / m as f64 - 0.5);
        for k in 0..n {
            let lon = std::f64::consts::TAU * k as f64 / n as f64;
            vertices.push([
                radius * lat.cos() * lon.cos(),
                radius * lat.cos() * lon.sin(),
                radius * lat.sin(),
            ]);
        }
    }
    let mut faces = Vec::with_capacity(n * m);
    for i in 0..m {
        for k in 0..n {
            let k1 = (k + 1) % n;
            faces.push(Face {
                colour: if (k / 2) % 2 == 0 { colour } else { light },
                vertices: vec![i * n + k, i * n + k1, (i + 1) * n + k1, (i + 1) * n + k],
            });
        }
    }
    Mesh { vertices, faces }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inertia_box_has_the_bodys_inertias() {
        let (m, s) = (2.0, [0.3, 0.5, 1.1]);
        let j = [
            m * (s[1] * s[1] + s[2] * s[2]) / 12.0,
            m * (s[0] * s[0] + s[2] * s[2]) / 12.0,
            m * (s[0] * s[0] + s[1] * s[1]) / 12.0,
        ];
        let got = inertia_box(m, j).unwrap();
        for (a, b) in got.iter().zip(s) {
            assert!((a - b).abs() < 1e-12, "{got:?}");
        }
    }

    #[test]
    fn inertias_violating_the_triangle_inequality_give_no_box() {
        assert_eq!(inertia_box(1.0, [1.0, 0.1, 0.1]), None);
        let r = inertia_sphere(2.0, [0.1, 0.1, 0.1]);
        assert!((0.4 * 2.0 * r * r - 0.1).abs() < 1e-12);
    }

    #[test]
    fn colours_read_from_hex() {
        assert_eq!(rgb("#ff8000"), [255, 128, 0]);
    }
}
