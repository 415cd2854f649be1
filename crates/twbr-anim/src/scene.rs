//! The scene of a run: one mesh per body, and per frame the time, the row of the CSV
//! shown, each body's pose and the contact points; the ground plane, the trail and the
//! scale of the view.

use crate::shapes::{self, Mesh};
use crate::{invalid, Result, Run};
use twbr_model::DynModel;

/// One body of the scene.
#[derive(Debug, Clone)]
pub struct SceneBody {
    pub name: String,
    pub mesh: Mesh,
}

/// One frame: the CSV row shown (nearest to the frame's time) and where everything is.
#[derive(Debug, Clone)]
pub struct Frame {
    /// The time of the row shown.
    pub t: f64,
    /// The row's index in [`Run::rows`].
    pub row: usize,
    /// Per body: centroid and rotation (row-major, body frame → {OXYZ}).
    pub poses: Vec<([f64; 3], [[f64; 3]; 3])>,
    /// The contact points of the rolling discs.
    pub contacts: Vec<[f64; 3]>,
    /// The row's values of [`Scene::columns`].
    pub values: Vec<f64>,
}

/// Everything the page and the GIF draw.
#[derive(Debug, Clone)]
pub struct Scene {
    pub model: String,
    pub title: String,
    /// The CSV the run was read from, as given.
    pub source: String,
    pub bodies: Vec<SceneBody>,
    pub frames: Vec<Frame>,
    /// The columns shown in the panel (every CSV column but t) and, per frame, their values.
    pub columns: Vec<String>,
    /// Height of the ground plane: the contact points' if there are rolling discs, else
    /// just below the lowest point any body reaches.
    pub ground: f64,
    /// The size of the robot (the largest extent of its bodies at the first frame), for
    /// the camera's distance and the grid.
    pub size: f64,
    /// What could not be drawn as intended (a body drawn as a sphere), one line each.
    pub warnings: Vec<String>,
    /// Frames per second of simulated time.
    pub fps: f64,
}

impl Scene {
    /// The scene of `run` of `model` with parameters `p`, one frame per 1/`fps` s of
    /// simulated time (the nearest row), from t of the first row to the last.
    pub fn new(
        model: &dyn DynModel,
        p: &[f64],
        run: &Run,
        source: &str,
        fps: f64,
    ) -> Result<Scene> {
        if !(fps.is_finite() && fps > 0.0 && fps <= 1000.0) {
            return invalid(format!("--fps must be in (0, 1000], got {fps}"));
        }
        let info = model.info();
        let t0 = run.rows[0][0];
        let n = ((run.t_end() - t0) * fps + 1e-9).floor() as usize + 1;
        let times: Vec<f64> = run.rows.iter().map(|r| r[0]).collect();
        let mut frames = Vec::with_capacity(n);
        for k in 0..n {
            let t = t0 + k as f64 / fps;
            let row = nearest(&times, t);
            if frames.last().is_some_and(|f: &Frame| f.row == row) {
                continue;
            }
            let poses = model
                .body_poses(&run.q(row), p)
                .map_err(|e| crate::AnimError(format!("body poses at t = {}: {e}", times[row])))?;
            let finite = poses.bodies.iter().all(|b| {
                b.position
                    .iter()
                    .chain(b.rotation.iter().flatten())
                    .all(|v| v.is_finite())
            });
            if !finite {
                return invalid(format!("body poses at t = {} are not finite", times[row]));
            }
            frames.push(Frame {
                t: times[row],
                row,
                poses: poses
                    .bodies
                    .iter()
                    .map(|b| (b.position, b.rotation))
                    .collect(),
                contacts: poses.contacts,
                values: run.rows[row][1..].to_vec(),
            });
        }
        let first = model
            .body_poses(&run.q(0), p)
            .map_err(|e| crate::AnimError(format!("body poses: {e}")))?;
        let spread = extent(first.bodies.iter().map(|b| b.position));
        let fallback = 0.03 * spread.max(0.1);
        let mut warnings = Vec::new();
        let bodies: Vec<SceneBody> = model
            .bodies()
            .iter()
            .zip(&first.bodies)
            .enumerate()
            .map(|(i, (b, pose))| {
                let (mesh, warning) = shapes::mesh(b, pose, i, fallback);
                warnings.extend(warning);
                SceneBody {
                    name: b.name.to_string(),
                    mesh,
                }
            })
            .collect();
        let (size, ground) = size_and_ground(&bodies, &frames);
        Ok(Scene {
            model: info.name.to_string(),
            title: info.title.to_string(),
            source: source.to_string(),
            bodies,
            frames,
            columns: run.header[1..].to_vec(),
            ground,
            size,
            warnings,
            fps,
        })
    }

    /// A scene that is no run: `bodies` at fixed `poses` (centroid, rotation), one frame
    /// at t = 0 with no contact points and no columns, named `name` (a test's scene).
    pub fn still(
        name: &str,
        bodies: Vec<SceneBody>,
        poses: Vec<([f64; 3], [[f64; 3]; 3])>,
    ) -> Scene {
        let frames = vec![Frame {
            t: 0.0,
            row: 0,
            poses,
            contacts: Vec::new(),
            values: Vec::new(),
        }];
        let (size, ground) = size_and_ground(&bodies, &frames);
        Scene {
            model: name.to_string(),
            title: name.to_string(),
            source: name.to_string(),
            bodies,
            frames,
            columns: Vec::new(),
            ground,
            size,
            warnings: Vec::new(),
            fps: 1.0,
        }
    }

    /// The depth-order check shared by the GIF's and the page's tests: a blue cube
    /// standing on (and 5 cm into) a wide red slab, on the far side of the slab's centre
    /// as the default camera sees it. Every face of the cube is farther than the centroid
    /// of the slab's top, so the painter's algorithm paints the slab's top over the cube.
    /// Returns the scene and the cube's centroid.
    pub fn cube_on_slab() -> (Scene, [f64; 3]) {
        const I3: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let away = [-crate::camera::AZIMUTH.cos(), -crate::camera::AZIMUTH.sin()];
        let cube = [0.8 * away[0], 0.8 * away[1], 0.1 + 0.3 - 0.05];
        let bodies = vec![
            SceneBody {
                name: "slab".into(),
                mesh: shapes::cuboid([3.0, 3.0, 0.2], [220, 40, 40]),
            },
            SceneBody {
                name: "cube".into(),
                mesh: shapes::cuboid([0.6, 0.6, 0.6], [40, 80, 220]),
            },
        ];
        let scene = Scene::still("depth order", bodies, vec![([0.0; 3], I3), (cube, I3)]);
        (scene, cube)
    }

    /// The frame shown at time `t` (the nearest).
    pub fn frame_at(&self, t: f64) -> usize {
        let times: Vec<f64> = self.frames.iter().map(|f| f.t).collect();
        nearest(&times, t)
    }

    /// The points of the trail at each frame: the contact points when there are rolling
    /// discs, else the centroid of the last body.
    pub fn trail_points(&self, frame: &Frame) -> Vec<[f64; 3]> {
        if frame.contacts.is_empty() {
            frame.poses.last().map(|p| vec![p.0]).unwrap_or_default()
        } else {
            frame.contacts.clone()
        }
    }

    /// The mean centroid of the bodies at `frame` (what the camera looks at).
    pub fn centre(&self, frame: &Frame) -> [f64; 3] {
        let n = frame.poses.len().max(1) as f64;
        let mut c = [0.0; 3];
        for (p, _) in &frame.poses {
            for i in 0..3 {
                c[i] += p[i] / n;
            }
        }
        c
    }
}

/// The size of the robot (the largest extent of its bodies at the first frame) and the
/// height of the ground (the contact points', else just below the lowest point reached).
fn size_and_ground(bodies: &[SceneBody], frames: &[Frame]) -> (f64, f64) {
    let size = {
        let points = bodies
            .iter()
            .zip(&frames[0].poses)
            .flat_map(|(b, (c, r))| b.mesh.vertices.iter().map(move |v| world(c, r, v)));
        extent(points).max(1e-3)
    };
    let ground = match frames[0].contacts.first() {
        Some(c) => c[2],
        None => {
            let lowest = frames
                .iter()
                .flat_map(|f| {
                    bodies.iter().zip(&f.poses).flat_map(|(b, (c, r))| {
                        b.mesh.vertices.iter().map(move |v| world(c, r, v)[2])
                    })
                })
                .fold(f64::INFINITY, f64::min);
            lowest - 0.05 * size
        }
    };
    (size, ground)
}

/// A body-frame point `v` in {OXYZ}: c + R v.
pub fn world(c: &[f64; 3], r: &[[f64; 3]; 3], v: &[f64; 3]) -> [f64; 3] {
    core::array::from_fn(|i| c[i] + r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2])
}

fn extent(points: impl Iterator<Item = [f64; 3]>) -> f64 {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in points {
        for i in 0..3 {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    }
    (0..3).map(|i| hi[i] - lo[i]).fold(0.0, f64::max)
}

/// Index of the value of sorted `times` nearest to `t`.
fn nearest(times: &[f64], t: f64) -> usize {
    let i = times.partition_point(|&x| x < t);
    if i == 0 {
        0
    } else if i == times.len() {
        times.len() - 1
    } else if t - times[i - 1] <= times[i] - t {
        i - 1
    } else {
        i
    }
}
