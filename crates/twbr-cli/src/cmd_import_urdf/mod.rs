//! `twbr import-urdf`: a URDF file → an ordinary model file (`derive/models/NAME.py`) in
//! twbr's vocabulary, one body per moving link, which the user audits and derives with
//! `cargo xtask regen`. The derivation never reads URDF.
//!
//! Kinematics: each link frame is R(S)·C, S a chain of elementary rotations written into the
//! file and C a constant rotation still pending (never written until an axis, a centroid or
//! an inertia needs it). A joint about axis a turns by q about b = W a in S's frame
//! (W = C · the fixed rotations · the origin's rpy): when b is ±x, ±y or ±z that is one
//! elementary rotation (`("y", q)`, consecutive ones about one axis summed: relative angles);
//! otherwise b's constant rotation R_b, Rz(q), and R_bᵀ kept pending. Fixed joints (and
//! `--lock`ed ones) merge their child into the parent: mass, centroid and inertia combined.
//! A non-principal inertia becomes its principal moments and the constant rotation of its
//! principal axes after the link's rotations.

mod base;
mod urdf;

use crate::error::{CliError, CliResult};
use base::{BaseKind, BasePlan, DiscSpec};
use clap::Args;
use nalgebra::{Matrix3, Vector3};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use urdf::{Geometry, Joint, JointKind, Robot};

/// Arguments of `twbr import-urdf`.
#[derive(Args, Debug)]
pub struct ImportUrdfArgs {
    /// The URDF file to import.
    urdf: PathBuf,
    /// The model file to write, e.g. derive/models/NAME.py (NAME is the model's name).
    #[arg(long)]
    out: PathBuf,
    /// The model's name (default: the file name of --out without .py).
    #[arg(long)]
    name: Option<String>,
    /// Joints driven by an input (a torque; a force for a prismatic joint), comma-separated.
    #[arg(long, value_delimiter = ',')]
    actuated: Vec<String>,
    /// Movable joints held at zero and merged like fixed ones (e.g. a gripper), comma-separated.
    #[arg(long, value_delimiter = ',')]
    lock: Vec<String>,
    /// How the root link moves: fixed (the world frame), planar (x, y, yaw), floating (x, y,
    /// z, Z-Y-X Euler angles yaw, pitch, roll) or balancing (on the axle of its rolling discs:
    /// x, y of the axle point, yaw, pitch about the axle).
    #[arg(long, value_enum, default_value = "fixed")]
    base: BaseKind,
    /// Links that are discs rolling without slip on the ground, comma-separated: LINK (radius
    /// from its cylinder collision or visual geometry) or LINK:RADIUS (m); axle = the joint axis.
    #[arg(long = "rolling-disc", value_delimiter = ',')]
    rolling_disc: Vec<DiscSpec>,
}

/// Runs `twbr import-urdf`.
pub fn run(a: ImportUrdfArgs) -> CliResult {
    let text = std::fs::read_to_string(&a.urdf)
        .map_err(|e| CliError::usage(format!("{}: cannot read: {e}", a.urdf.display())))?;
    let file = import(&a, &text)?;
    write_atomically(&a.out, &file)
}

/// The model file's text of the URDF document `text`, or the one-line usage error.
fn import(a: &ImportUrdfArgs, text: &str) -> Result<String, CliError> {
    let robot =
        urdf::parse(text).map_err(|e| CliError::usage(format!("{}: {e}", a.urdf.display())))?;
    let name = match &a.name {
        Some(n) => n.clone(),
        None => a
            .out
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default(),
    };
    if !is_snake(&name) {
        return Err(CliError::usage(format!(
            "model name '{name}' is not lower_snake_case (give --name or rename --out)"
        )));
    }
    for (flag, list) in [("--actuated", &a.actuated), ("--lock", &a.lock)] {
        for j in list {
            match robot.joints.iter().find(|k| &k.name == j) {
                Some(k) if k.kind != JointKind::Fixed => {}
                Some(_) => return Err(CliError::usage(format!("{flag}: joint '{j}' is fixed"))),
                None => {
                    let movable: Vec<&str> = robot
                        .joints
                        .iter()
                        .filter(|k| k.kind != JointKind::Fixed)
                        .map(|k| k.name.as_str())
                        .collect();
                    return Err(CliError::usage(format!(
                        "{flag}: no joint named '{j}'; movable joints: {}",
                        movable.join(", ")
                    )));
                }
            }
        }
    }
    if let Some(j) = a.actuated.iter().find(|j| a.lock.contains(j)) {
        return Err(CliError::usage(format!(
            "--actuated: joint '{j}' is also --lock'ed"
        )));
    }
    check_mimic(&robot, &a.lock)
        .map_err(|e| CliError::usage(format!("{}: {e}", a.urdf.display())))?;
    let source = a.urdf.display().to_string();
    let options = Options {
        actuated: &a.actuated,
        lock: &a.lock,
        base: a.base,
        discs: &a.rolling_disc,
    };
    write_model(&robot, &name, &source, &options)
        .map_err(|e| CliError::usage(format!("{}: {e}", a.urdf.display())))
}

/// A mimic joint (its angle a multiple of another joint's) couples two coordinates, which a
/// model of independent coordinates cannot hold: it must be `--lock`ed together with the
/// joint it mimics (a gripper's fingers), both then held at zero.
fn check_mimic(robot: &Robot, lock: &[String]) -> Result<(), String> {
    for j in &robot.joints {
        let Some(m) = &j.mimic else { continue };
        if j.kind == JointKind::Fixed {
            continue;
        }
        let leader_moves = robot
            .joints
            .iter()
            .any(|k| k.name == m.joint && k.kind != JointKind::Fixed);
        let free: Vec<&str> = [j.name.as_str(), m.joint.as_str()]
            .into_iter()
            .filter(|n| !lock.iter().any(|l| l == n))
            .filter(|n| *n == j.name || leader_moves)
            .collect();
        if !free.is_empty() {
            let both = if leader_moves {
                format!("{},{}", m.joint, j.name)
            } else {
                j.name.clone()
            };
            return Err(format!(
                "joint '{}': mimics joint '{}' (multiplier {}, offset {}), a coupled joint, which is not supported; --lock {both} holds {} at zero",
                j.name,
                m.joint,
                m.multiplier,
                m.offset,
                if leader_moves { "both" } else { "it" }
            ));
        }
    }
    Ok(())
}

fn write_atomically(out: &Path, text: &str) -> CliResult {
    let dir = match out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(CliError::usage(format!(
            "--out: folder {} does not exist",
            dir.display()
        )));
    }
    let tmp = dir.join(format!(
        ".{}.tmp",
        out.file_name()
            .map(|s| s.to_string_lossy())
            .unwrap_or_default()
    ));
    std::fs::write(&tmp, text)
        .and_then(|_| std::fs::rename(&tmp, out))
        .map_err(|e| CliError::failure(format!("--out {}: {e}", out.display())))
}

fn is_snake(s: &str) -> bool {
    let mut c = s.chars();
    matches!(c.next(), Some('a'..='z'))
        && c.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
}

/// A URDF name as a lower_snake_case identifier.
fn ident(s: &str) -> String {
    let mut out = String::new();
    for c in s.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    let out = out.trim_matches('_').to_string();
    match out.chars().next() {
        Some(c) if c.is_ascii_lowercase() => out,
        _ => format!("l_{out}"),
    }
}

/// One elementary rotation of a chain: a constant angle, or a sum ±q_i + ±q_j … .
#[derive(Debug, Clone)]
enum Rot {
    Const(char, f64),
    Joint(char, Vec<(usize, i32)>),
}

impl Rot {
    fn axis(&self) -> char {
        match self {
            Rot::Const(a, _) | Rot::Joint(a, _) => *a,
        }
    }
}

/// Consecutive rotations about one axis commute: their constants are summed into one
/// rotation and their coordinates into another (a relative angle, one sum in one rotation).
fn merged(rots: &[Rot]) -> Vec<Rot> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < rots.len() {
        let axis = rots[i].axis();
        let mut c = 0.0;
        let mut has_c = false;
        let mut coeffs: Vec<(usize, i32)> = Vec::new();
        while i < rots.len() && rots[i].axis() == axis {
            match &rots[i] {
                Rot::Const(_, v) => {
                    c += v;
                    has_c = true;
                }
                Rot::Joint(_, terms) => {
                    for &(k, s) in terms {
                        match coeffs.iter_mut().find(|(j, _)| *j == k) {
                            Some(t) => t.1 += s,
                            None => coeffs.push((k, s)),
                        }
                    }
                }
            }
            i += 1;
        }
        if has_c && c.abs() > 1e-15 {
            out.push(Rot::Const(axis, c));
        }
        coeffs.retain(|&(_, s)| s != 0);
        coeffs.sort();
        if !coeffs.is_empty() {
            out.push(Rot::Joint(axis, coeffs));
        }
    }
    out
}

/// A constant rotation as elementary rotations Rz(a)·Ry(b)·Rx(c), zero angles left out.
fn euler(r: &Matrix3<f64>) -> Vec<Rot> {
    let (a, b, c) = if (1.0 - r[(2, 0)].abs()) < 1e-12 {
        let b = -r[(2, 0)].signum() * std::f64::consts::FRAC_PI_2;
        (f64::atan2(-r[(0, 1)], r[(1, 1)]), b, 0.0)
    } else {
        (
            f64::atan2(r[(1, 0)], r[(0, 0)]),
            (-r[(2, 0)]).asin(),
            f64::atan2(r[(2, 1)], r[(2, 2)]),
        )
    };
    let out: Vec<Rot> = [('z', a), ('y', b), ('x', c)]
        .into_iter()
        .filter(|(_, v)| v.abs() > 1e-14)
        .map(|(axis, v)| Rot::Const(axis, v))
        .collect();
    debug_assert!((product(&out) - r).abs().max() < 1e-9, "euler round trip");
    out
}

fn product(rots: &[Rot]) -> Matrix3<f64> {
    rots.iter().fold(Matrix3::identity(), |acc, r| match r {
        Rot::Const(a, v) => acc * urdf::rot(*a, *v),
        Rot::Joint(..) => acc,
    })
}

/// A rotation R_b with R_b e_z = b (unit).
fn onto_z(b: &Vector3<f64>) -> Matrix3<f64> {
    let theta = b.z.clamp(-1.0, 1.0).acos();
    let phi = f64::atan2(b.y, b.x);
    urdf::rot('z', phi) * urdf::rot('y', theta)
}

/// ±x, ±y, ±z: the axis and sign when `b` is one of them.
fn coordinate_axis(b: &Vector3<f64>) -> Option<(char, i32)> {
    for (k, axis) in ['x', 'y', 'z'].into_iter().enumerate() {
        if (b[k].abs() - 1.0).abs() < 1e-12 {
            return Some((axis, if b[k] > 0.0 { 1 } else { -1 }));
        }
    }
    None
}

/// Mass, centroid and inertia about it, all in one frame.
#[derive(Debug, Clone, Copy)]
struct MassProps {
    mass: f64,
    com: Vector3<f64>,
    inertia: Matrix3<f64>,
}

fn combine(parts: &[MassProps]) -> MassProps {
    let mass: f64 = parts.iter().map(|p| p.mass).sum();
    if mass <= 0.0 {
        return MassProps {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: parts.iter().map(|p| p.inertia).sum(),
        };
    }
    let com = parts.iter().map(|p| p.com * p.mass).sum::<Vector3<f64>>() / mass;
    let inertia = parts
        .iter()
        .map(|p| {
            let d = p.com - com;
            p.inertia + p.mass * (Matrix3::identity() * d.dot(&d) - d * d.transpose())
        })
        .sum();
    MassProps { mass, com, inertia }
}

/// Principal moments and the rotation V (columns: principal axes, each nearest its own
/// coordinate axis, det +1) of a symmetric inertia: I = V diag(λ) Vᵀ.
fn principal(i: &Matrix3<f64>) -> ([f64; 3], Matrix3<f64>) {
    let scale = i.abs().max().max(1e-300);
    let off = [i[(0, 1)], i[(0, 2)], i[(1, 2)]];
    if off.iter().all(|v| v.abs() <= 1e-13 * scale) {
        return ([i[(0, 0)], i[(1, 1)], i[(2, 2)]], Matrix3::identity());
    }
    let eig = i.symmetric_eigen();
    let mut used = [false; 3];
    let mut v = Matrix3::zeros();
    for axis in 0..3 {
        let (best, _) = (0..3)
            .filter(|&c| !used[c])
            .map(|c| (c, eig.eigenvectors[(axis, c)].abs()))
            .fold(
                (usize::MAX, -1.0),
                |acc, x| if x.1 > acc.1 { x } else { acc },
            );
        used[best] = true;
        let mut col = eig.eigenvectors.column(best).into_owned();
        if col[axis] < 0.0 {
            col = -col;
        }
        v.set_column(axis, &col);
    }
    if v.determinant() < 0.0 {
        let weakest = (0..3)
            .min_by(|&a, &b| v[(a, a)].abs().total_cmp(&v[(b, b)].abs()))
            .expect("three axes");
        let col = -v.column(weakest);
        v.set_column(weakest, &col);
    }
    let lambda = [0, 1, 2].map(|k| (v.column(k).transpose() * i * v.column(k))[(0, 0)]);
    (lambda, v)
}

/// How a merged link is attached: `fixed joint 'j'`, or `revolute joint 'j' locked at 0`.
fn merged_by(j: &Joint) -> String {
    if j.kind == JointKind::Fixed {
        format!("fixed joint '{}'", j.name)
    } else {
        format!("{} joint '{}' locked at 0", j.kind.word(), j.name)
    }
}

/// The `mdl.shape` arguments (after the body name) of a visual box, cylinder or sphere whose
/// frame, seen from the body's frame (the principal axes at the centroid, where
/// `mdl.shape` draws), has rotation `d` and origin `at`. `mdl.shape` centres a shape on the
/// centroid along the body's axes, so the visual must be centred there (to 1e-9 m) and its
/// axes must be the body's up to order and sign (a box's sides then permuted, a cylinder's
/// axis named); otherwise why not.
fn placed_shape(g: &Geometry, d: &Matrix3<f64>, at: &Vector3<f64>) -> Result<String, String> {
    const TOL: f64 = 1e-9;
    if at.norm() > TOL {
        return Err(format!(
            "its centre is {:.3e} m from the centroid (mdl.shape centres a shape on it)",
            at.norm()
        ));
    }
    // The body axis along each of the visual's axes, when it is one.
    let along =
        |k: usize| -> Option<usize> { (0..3).find(|&r| (d[(r, k)].abs() - 1.0).abs() <= TOL) };
    let not_along = "its axes are not the body's principal axes (mdl.shape draws along them)";
    match g {
        Geometry::Box(s) => {
            let mut dims = [0.0; 3];
            for (k, side) in s.iter().enumerate() {
                dims[along(k).ok_or_else(|| not_along.to_string())?] = *side;
            }
            Ok(format!(
                "\"box\", [{:?}, {:?}, {:?}]",
                dims[0], dims[1], dims[2]
            ))
        }
        Geometry::Cylinder { radius, length } => {
            let axis = along(2).ok_or_else(|| not_along.to_string())?;
            Ok(format!(
                "\"cylinder\", [{radius:?}, {length:?}], axis=\"{}\"",
                ['x', 'y', 'z'][axis]
            ))
        }
        Geometry::Sphere(radius) => Ok(format!("\"sphere\", [{radius:?}]")),
        Geometry::Mesh(_) => Err("a mesh".into()),
    }
}

/// A moving link (a joint that is not fixed) with the fixed links merged into it.
struct Group<'a> {
    joint: &'a Joint,
    link: String,
    /// The fixed links merged into it, with their joints.
    merged: Vec<(String, String)>,
    /// Mass properties in its link frame.
    props: MassProps,
}

/// The state of a link frame while walking the tree: R(S)·C, and where S's Python list and
/// origin live.
#[derive(Clone)]
struct Frame {
    rots: Vec<Rot>,
    pending: Matrix3<f64>,
    /// The moving link whose Python variables `rot_…`, `r_…` hold S and the origin (None:
    /// the world, the root link's frame).
    var: Option<String>,
    /// Whether that moving link is declared as a body (it has mass).
    body: bool,
}

fn fmt_v(v: &Vector3<f64>) -> String {
    format!("[{:?}, {:?}, {:?}]", clean(v.x), clean(v.y), clean(v.z))
}

fn clean(x: f64) -> f64 {
    if x.abs() < 1e-15 {
        0.0
    } else {
        x
    }
}

fn fmt_rots(rots: &[Rot], coords: &[String]) -> String {
    let items: Vec<String> = rots
        .iter()
        .map(|r| match r {
            Rot::Const(a, v) => format!("(\"{a}\", {v:?})"),
            Rot::Joint(a, terms) => {
                let mut s = String::new();
                for (n, &(k, sign)) in terms.iter().enumerate() {
                    let name = &coords[k];
                    let mag = sign.abs();
                    let term = if mag == 1 {
                        format!("q_{name}")
                    } else {
                        format!("{mag} * q_{name}")
                    };
                    match (n, sign < 0) {
                        (0, false) => s += &term,
                        (0, true) => s += &format!("-{term}"),
                        (_, false) => s += &format!(" + {term}"),
                        (_, true) => s += &format!(" - {term}"),
                    }
                }
                format!("(\"{a}\", {s})")
            }
        })
        .collect();
    format!("[{}]", items.join(", "))
}

fn fmt_pose(p: &urdf::Pose) -> String {
    format!(
        "xyz=\"{} {} {}\" rpy=\"{} {} {}\"",
        p.xyz[0], p.xyz[1], p.xyz[2], p.rpy[0], p.rpy[1], p.rpy[2]
    )
}

fn py_str(s: &str) -> String {
    format!("{s:?}")
}

/// The options of `twbr import-urdf`, checked against the robot's joint names.
struct Options<'a> {
    actuated: &'a [String],
    lock: &'a [String],
    base: BaseKind,
    discs: &'a [DiscSpec],
}

/// The body of one moving link (or of a moving root): mass and principal inertias as
/// parameters, the centroid and the principal axes after its rotations, `parent=`, and its
/// visual shape unless `shape` is false. Returns whether it is a body (it has mass).
#[allow(clippy::too_many_arguments)]
fn write_body(
    w: &mut String,
    robot: &Robot,
    link: &str,
    urdf_link: &str,
    p: MassProps,
    pending: &Matrix3<f64>,
    index: usize,
    parent: Option<&str>,
    shape: bool,
) -> bool {
    if p.mass <= 0.0 {
        let _ = writeln!(
            w,
            "    # link '{urdf_link}' has no mass: no body, only its frame"
        );
        return false;
    }
    let com = pending * p.com;
    let inertia = pending * p.inertia * pending.transpose();
    let (lambda, v) = principal(&inertia);
    let _ = writeln!(
        w,
        "    m_{link} = mdl.parameter(\"m_{link}\", \"kg\", {:?}, {}, r\"m_{{{index}}}\", positive=True)",
        p.mass,
        py_str(&format!("mass of link {urdf_link}")),
    );
    let jn: Vec<String> = ["xx", "yy", "zz"]
        .iter()
        .zip(lambda)
        .map(|(a, l)| {
            let _ = writeln!(
                w,
                "    j_{link}{a} = mdl.parameter(\"j_{link}{a}\", \"kg*m^2\", {:?}, {}, r\"J_{{{index},{a}}}\")",
                clean(l),
                py_str(&format!("principal inertia of link {urdf_link} about its centroid, body {} axis", &a[..1])),
            );
            format!("j_{link}{a}")
        })
        .collect();
    let principal_axes = euler(&v);
    let rot_expr = if principal_axes.is_empty() {
        format!("rot_{link}")
    } else {
        let _ = writeln!(
            w,
            "    #   principal axes of the inertia: {} after the link's rotations",
            fmt_rots(&principal_axes, &[])
        );
        format!("rot_{link} + {}", fmt_rots(&principal_axes, &[]))
    };
    let pos = if com.abs().max() > 1e-15 {
        format!("r_{link} + frame(rot_{link}, {})", fmt_v(&com))
    } else {
        format!("r_{link}")
    };
    let parent = parent
        .map(|p| format!(", parent={}", py_str(p)))
        .unwrap_or_default();
    let _ = writeln!(
        w,
        "    mdl.body({}, m_{link}, {pos}, {rot_expr}, ({}){parent})",
        py_str(link),
        jn.join(", ")
    );
    if !shape {
        let _ = writeln!(
            w,
            "    # drawn as a disc of its radius (a rolling disc has no mdl.shape)"
        );
        return true;
    }
    if let Some((pose, geometry)) = &robot.link(urdf_link).visual {
        let line = match geometry {
            Geometry::Mesh(f) => {
                format!("    # visual: mesh {f}, drawn as the box of its inertia")
            }
            _ => {
                let drawn = pending * pose.rotation();
                let at = pending * (pose.translation() - p.com);
                match placed_shape(geometry, &(v.transpose() * drawn), &(v.transpose() * at)) {
                    Ok(shape) => format!(
                        "    mdl.shape({}, {shape})  # URDF visual {}, origin {}",
                        py_str(link),
                        geometry.word(),
                        fmt_pose(pose)
                    ),
                    Err(why) => format!(
                        "    # visual: {} at origin {}: {why}, so drawn as the box of its inertia",
                        geometry.word(),
                        fmt_pose(pose)
                    ),
                }
            }
        };
        let _ = writeln!(w, "{line}");
    }
    true
}

/// The module docstring's description of the base (after "Robot 'name', "), and a
/// paragraph on its coordinates for a moving one.
fn base_words(plan: &BasePlan, root: &str) -> (String, Vec<String>) {
    let discs: Vec<&str> = plan.discs.iter().map(|d| d.link.as_str()).collect();
    let rolling = if discs.is_empty() {
        String::new()
    } else {
        format!(
            " The rolling discs {} roll without slip on the ground: the rows of A are \
             derived (mdl.rolling_disc), their joints have no quasi-velocity of their own, and \
             the base moves with base_s_dot, the forward speed of the axle point P0 (the \
             midpoint of the discs' centres) along the heading, and base_yaw_dot.",
            discs.join(", ")
        )
    };
    match plan.kind {
        BaseKind::Fixed => (
            format!("fixed base (the root link '{root}' is the world frame)"),
            vec![],
        ),
        BaseKind::Planar => (
            "planar base (below)".to_string(),
            wrap(&format!(
                "Base (--base planar): the root link '{root}' and the links fixed to it move in \
                 the world's x-y plane at a constant height and turn about z: base_x, base_y of \
                 its origin and base_yaw."
            )),
        ),
        BaseKind::Floating => (
            "floating base (below)".to_string(),
            wrap(&format!(
                "Base (--base floating): the root link '{root}' has its origin at base_x, base_y, base_z and \
                 its orientation Rz(base_yaw)·Ry(base_pitch)·Rx(base_roll), Z-Y-X Euler angles \
                 (yaw, pitch, roll about the moving axes). They are singular at base_pitch = \
                 ±π/2, where yaw and roll turn about one axis and the mass matrix is singular: \
                 keep the pitch away from ±π/2 (or re-choose the angles) in a simulation."
            )),
        ),
        BaseKind::Balancing => (
            "balancing base (below)".to_string(),
            wrap(&format!(
                "Base (--base balancing): the root link '{root}' and the links fixed to it stand on the \
                 common axle of the rolling discs: base_x, base_y of the axle point P0, which \
                 stays at the discs' radius above the ground, base_yaw the heading about z (0: \
                 the axle along y) and base_pitch the root link's pitch about the axle (0: as \
                 in the URDF), with base_pitch_dot its quasi-velocity.{rolling}"
            )),
        ),
    }
}

/// Words wrapped to lines of at most 92 characters.
fn wrap(text: &str) -> Vec<String> {
    let mut lines = vec![String::new()];
    for word in text.split_whitespace() {
        let last = lines.last_mut().expect("one line");
        if !last.is_empty() && last.len() + 1 + word.len() > 92 {
            lines.push(word.to_string());
        } else {
            if !last.is_empty() {
                last.push(' ');
            }
            last.push_str(word);
        }
    }
    lines
}

/// The model file's text, or one line saying why the options do not fit the robot.
fn write_model(robot: &Robot, name: &str, source: &str, o: &Options) -> Result<String, String> {
    let (actuated, lock) = (o.actuated, o.lock);
    let fixed = |j: &Joint| j.kind == JointKind::Fixed || lock.contains(&j.name);
    // The fixed links below a link, with their pose in its frame (depth first).
    fn fixed_below<'a>(
        robot: &'a Robot,
        link: &'a str,
        rot: Matrix3<f64>,
        at: Vector3<f64>,
        fixed: &dyn Fn(&Joint) -> bool,
        out: &mut Vec<(&'a Joint, Matrix3<f64>, Vector3<f64>)>,
    ) {
        for j in robot.children(link) {
            if fixed(j) {
                let r = rot * j.origin.rotation();
                let t = at + rot * j.origin.translation();
                out.push((j, r, t));
                fixed_below(robot, &j.child, r, t, fixed, out);
            }
        }
    }
    let link_props = |link: &str, r: &Matrix3<f64>, t: &Vector3<f64>| -> Option<MassProps> {
        robot.link(link).inertial.as_ref().map(|i| {
            let ri = r * i.origin.rotation();
            MassProps {
                mass: i.mass,
                com: t + r * i.origin.translation(),
                inertia: ri * i.inertia * ri.transpose(),
            }
        })
    };
    // The pose of each link in the frame of the moving link (or root) it is merged into.
    let mut in_group: std::collections::HashMap<String, (Matrix3<f64>, Vector3<f64>)> =
        std::collections::HashMap::new();
    let mut groups: Vec<Group> = Vec::new();
    let root = robot.root().to_string();
    let mut root_merged = Vec::new();
    fixed_below(
        robot,
        &root,
        Matrix3::identity(),
        Vector3::zeros(),
        &fixed,
        &mut root_merged,
    );
    in_group.insert(root.clone(), (Matrix3::identity(), Vector3::zeros()));
    let mut root_parts: Vec<MassProps> = link_props(&root, &Matrix3::identity(), &Vector3::zeros())
        .into_iter()
        .collect();
    for (j, r, t) in &root_merged {
        in_group.insert(j.child.clone(), (*r, *t));
        root_parts.extend(link_props(&j.child, r, t));
    }
    let root_props = combine(&root_parts);
    // Moving joints in depth-first order from the root.
    let mut order: Vec<&Joint> = Vec::new();
    fn walk<'a>(
        robot: &'a Robot,
        link: &'a str,
        fixed: &dyn Fn(&Joint) -> bool,
        order: &mut Vec<&'a Joint>,
    ) {
        for j in robot.children(link) {
            if !fixed(j) {
                order.push(j);
            }
            walk(robot, &j.child, fixed, order);
        }
    }
    walk(robot, &root, &fixed, &mut order);
    for j in &order {
        let mut below = Vec::new();
        fixed_below(
            robot,
            &j.child,
            Matrix3::identity(),
            Vector3::zeros(),
            &fixed,
            &mut below,
        );
        in_group.insert(j.child.clone(), (Matrix3::identity(), Vector3::zeros()));
        let mut parts: Vec<MassProps> =
            link_props(&j.child, &Matrix3::identity(), &Vector3::zeros())
                .into_iter()
                .collect();
        for (k, r, t) in &below {
            in_group.insert(k.child.clone(), (*r, *t));
            parts.extend(link_props(&k.child, r, t));
        }
        groups.push(Group {
            joint: j,
            link: j.child.clone(),
            merged: below
                .iter()
                .map(|(k, _, _)| (k.child.clone(), k.name.clone()))
                .collect(),
            props: combine(&parts),
        });
    }
    // Which moving link (or the root) each link is merged into.
    let owner_of = |link: &str| -> String {
        let mut at = link.to_string();
        loop {
            match robot.joints.iter().find(|j| j.child == at) {
                None => return at,
                Some(j) if !fixed(j) => return at,
                Some(j) => at = j.parent.clone(),
            }
        }
    };
    let plan = base::plan(
        o.base,
        robot,
        o.discs,
        &|link| (owner_of(link) == root).then(|| in_group[link]),
        &|link| groups.iter().find(|g| g.link == link).map(|g| g.props),
    )?;
    // The base's coordinates come first, then one per moving joint.
    let nb = plan.coords.len();
    let mut coords: Vec<String> = plan.coords.iter().map(|c| c.name.to_string()).collect();
    for g in &groups {
        let c = ident(&g.joint.name);
        if coords[..nb].contains(&c) {
            return Err(format!(
                "joint '{}': its coordinate '{c}' would be one of the base's (rename the joint)",
                g.joint.name
            ));
        }
        coords.push(c);
    }
    let links: Vec<String> = groups.iter().map(|g| ident(&g.link)).collect();
    let root_var = ident(&root);

    let mut s = String::new();
    let w = &mut s;
    let _ = writeln!(
        w,
        "\"\"\"{}: imported from {} by `twbr import-urdf`.",
        name, source
    );
    let _ = writeln!(w);
    let (base_line, base_paragraph) = base_words(&plan, &root);
    let _ = writeln!(
        w,
        "Robot '{}', {base_line}. One body per moving",
        robot.name
    );
    let _ = writeln!(
        w,
        "link, named after it, its fixed children merged into it; the comment above each body"
    );
    let _ = writeln!(
        w,
        "names its URDF link and joint. Edit freely: this file, not the URDF, is what derives."
    );
    if !base_paragraph.is_empty() {
        let _ = writeln!(w);
        for line in &base_paragraph {
            let _ = writeln!(w, "{line}");
        }
    }
    let _ = writeln!(w, "\"\"\"");
    let _ = writeln!(w);
    let _ = writeln!(w, "from __future__ import annotations");
    let _ = writeln!(w);
    let _ = writeln!(w, "import casadi as ca");
    let _ = writeln!(w);
    let _ = writeln!(w, "from twbr_derive.model import Model, chain_rotation");
    let _ = writeln!(w);
    let _ = writeln!(w);
    let _ = writeln!(
        w,
        "def frame(rotations: list[tuple[str, ca.SX | float]], offset: list[float]) -> ca.SX:"
    );
    let _ = writeln!(w, "    \"\"\"A vector fixed in the frame of ``rotations`` (its components ``offset``), in {{OXYZ}}.\"\"\"");
    let _ = writeln!(w, "    return chain_rotation(rotations) @ ca.SX(offset)");
    let _ = writeln!(w);
    let _ = writeln!(w);
    let _ = writeln!(w, "def build() -> Model:");
    let _ = writeln!(
        w,
        "    mdl = Model({}, {}, source={})",
        py_str(name),
        py_str(&format!("{} (URDF)", robot.name)),
        py_str(source)
    );
    let _ = writeln!(w, "    g = mdl.parameter(\"g\", \"m/s^2\", 9.81, \"gravitational acceleration\", \"g\", positive=True)");
    let merged_words: String = root_merged
        .iter()
        .map(|(j, _, _)| format!(", link '{}' ({})", j.child, merged_by(j)))
        .collect();
    let mut frames: std::collections::HashMap<String, Frame> = std::collections::HashMap::new();
    if plan.kind == BaseKind::Fixed {
        if !root_merged.is_empty() || robot.link(&root).inertial.is_some() {
            let _ = writeln!(
                w,
                "    # Fixed to the world, so not bodies: link '{root}'{merged_words}."
            );
        }
        let _ = writeln!(w, "    origin = ca.SX.zeros(3, 1)");
        frames.insert(
            root.clone(),
            Frame {
                rots: vec![],
                pending: Matrix3::identity(),
                var: None,
                body: false,
            },
        );
    } else {
        let has_body = write_base(
            w,
            robot,
            &plan,
            &root,
            &root_var,
            &merged_words,
            root_props,
            &groups,
        );
        frames.insert(
            root.clone(),
            Frame {
                rots: plan
                    .rotations
                    .iter()
                    .map(|&(axis, k)| Rot::Joint(axis, vec![(k, 1)]))
                    .collect(),
                pending: plan.pending,
                var: Some(root_var.clone()),
                body: has_body,
            },
        );
    }
    let mut damped: Vec<(usize, f64)> = Vec::new();
    let mut frictions: Vec<(String, f64)> = Vec::new();
    for (gi, g) in groups.iter().enumerate() {
        let j = g.joint;
        let parent_owner = owner_of(&j.parent);
        let pf = frames[&parent_owner].clone();
        let (rt, tt) = in_group[&j.parent];
        let w_rot = pf.pending * rt * j.origin.rotation();
        let offset = pf.pending * (tt + rt * j.origin.translation());
        let b = w_rot * Vector3::from(j.axis);
        let ci = nb + gi;
        let coord = &coords[ci];
        let link = &links[gi];
        let prismatic = j.kind == JointKind::Prismatic;
        let disc = plan.discs.iter().find(|d| d.link == g.link);
        let _ = writeln!(w);
        let mut header = format!(
            "    # link '{}': joint '{}' ({}) from link '{}', origin {}, axis \"{} {} {}\"",
            g.link,
            j.name,
            j.kind.word(),
            j.parent,
            fmt_pose(&j.origin),
            j.axis[0],
            j.axis[1],
            j.axis[2]
        );
        if let Some(l) = j.limit {
            let unit = if prismatic {
                ("m", "N", "m/s")
            } else {
                ("rad", "N*m", "rad/s")
            };
            let mut parts = Vec::new();
            if let (Some(lo), Some(hi)) = (l.lower, l.upper) {
                if j.kind != JointKind::Continuous {
                    parts.push(format!("{lo} to {hi} {}", unit.0));
                }
            }
            if let Some(e) = l.effort {
                parts.push(format!("effort {e} {}", unit.1));
            }
            if let Some(v) = l.velocity {
                parts.push(format!("velocity {v} {}", unit.2));
            }
            if !parts.is_empty() {
                header += &format!("\n    #   limits (not enforced): {}", parts.join(", "));
            }
        }
        for (l, k) in &g.merged {
            let how = robot.joints.iter().find(|x| &x.name == k).map(merged_by);
            header += &format!("\n    #   merged: link '{l}' ({})", how.unwrap_or_default());
        }
        if let Some(d) = disc {
            header += &format!(
                "\n    #   rolling disc of radius radius_{link} ({} {}): no quasi-velocity of its own, its rate follows from the base's",
                d.radius_from, d.radius
            );
        }
        let _ = writeln!(w, "{header}");
        let (unit, what) = if prismatic {
            ("m", "position")
        } else {
            ("rad", "angle")
        };
        let _ = writeln!(
            w,
            "    q_{coord} = mdl.coordinate({}, \"{unit}\", {}, r\"q_{{{}}}\")",
            py_str(coord),
            py_str(&format!(
                "{what} of joint {} ({} relative to {})",
                j.name, g.link, j.parent
            )),
            gi + 1
        );
        if disc.is_none() {
            let _ = writeln!(
                w,
                "    mdl.quasi_velocity({}, \"{unit}/s\", {}, r\"\\dot q_{{{}}}\", mdl.dot(q_{coord}))",
                py_str(&format!("{coord}_dot")),
                py_str(&format!("rate of joint {}", j.name)),
                gi + 1
            );
        }
        // The link's frame: S and the pending C.
        let (rots, pending) = if prismatic {
            (pf.rots.clone(), w_rot)
        } else if let Some((axis, sign)) = coordinate_axis(&b) {
            let mut r = pf.rots.clone();
            r.push(Rot::Joint(axis, vec![(ci, sign)]));
            (merged(&r), w_rot)
        } else {
            let rb = onto_z(&b);
            let mut r = pf.rots.clone();
            r.extend(euler(&rb));
            r.push(Rot::Joint('z', vec![(ci, 1)]));
            (merged(&r), rb.transpose() * w_rot)
        };
        let prot = pf
            .var
            .as_ref()
            .map(|v| format!("rot_{v}"))
            .unwrap_or_else(|| "[]".into());
        let porg = pf
            .var
            .as_ref()
            .map(|v| format!("r_{v}"))
            .unwrap_or_else(|| "origin".into());
        let _ = writeln!(w, "    rot_{link} = {}", fmt_rots(&rots, &coords));
        let mut r = porg.clone();
        if offset.abs().max() > 1e-15 {
            r += &format!(" + frame({prot}, {})", fmt_v(&offset));
        }
        if prismatic {
            r += &format!(" + frame({prot}, {}) * q_{coord}", fmt_v(&b));
        }
        let _ = writeln!(w, "    r_{link} = {r}");
        // The body: centroid, principal inertias and their axes; a rolling disc's axle.
        let parent = match (disc, pf.body) {
            (None, true) => Some(ident(pf.var.as_deref().unwrap_or(""))),
            _ => None,
        };
        let has_body = write_body(
            w,
            robot,
            link,
            &g.link,
            g.props,
            &pending,
            gi + 1,
            parent.as_deref(),
            disc.is_none(),
        );
        if disc.is_some() {
            // The axle in the body frame: the principal axes V after the link's rotations.
            let inertia = pending * g.props.inertia * pending.transpose();
            let (_, v) = principal(&inertia);
            let axle = v.transpose() * pending * Vector3::from(j.axis);
            let Some((axis, _)) = coordinate_axis(&axle) else {
                return Err(format!(
                    "--rolling-disc: link '{}': its axle is not a principal axis of its inertia",
                    g.link
                ));
            };
            let _ = writeln!(
                w,
                "    mdl.rolling_disc({}, radius_{link}, axle=\"{axis}\")",
                py_str(link)
            );
        }
        if j.damping > 0.0 {
            damped.push((gi, j.damping));
        }
        if j.friction > 0.0 {
            frictions.push((j.name.clone(), j.friction));
        }
        frames.insert(
            g.link.clone(),
            Frame {
                rots,
                pending,
                var: Some(link.clone()),
                body: has_body,
            },
        );
    }
    let _ = writeln!(w);
    let _ = writeln!(w, "    mdl.gravity(g)");
    if !damped.is_empty() {
        let mut terms = Vec::new();
        for (gi, c) in &damped {
            let coord = &coords[nb + *gi];
            let unit = if groups[*gi].joint.kind == JointKind::Prismatic {
                "N*s/m"
            } else {
                "N*m*s/rad"
            };
            let _ = writeln!(
                w,
                "    c_{coord} = mdl.parameter(\"c_{coord}\", \"{unit}\", {c:?}, {}, r\"c_{{{}}}\")",
                py_str(&format!("viscous damping of joint {} (URDF dynamics damping)", groups[*gi].joint.name)),
                gi + 1
            );
            terms.push(format!("c_{coord} * mdl.dot(q_{coord}) ** 2"));
        }
        let _ = writeln!(
            w,
            "    mdl.dissipation(0.5 * ({}))  # D = ½ Σ c q̇²",
            terms.join(" + ")
        );
    }
    for (jn, f) in &frictions {
        let _ = writeln!(
            w,
            "    # joint '{jn}': Coulomb friction {f} (URDF dynamics friction) is not modelled"
        );
    }
    if !actuated.is_empty() {
        let _ = writeln!(
            w,
            "    e = ca.SX.zeros({}, {})",
            coords.len(),
            actuated.len()
        );
        for (k, jname) in actuated.iter().enumerate() {
            let gi = groups
                .iter()
                .position(|g| &g.joint.name == jname)
                .expect("a checked joint");
            let prismatic = groups[gi].joint.kind == JointKind::Prismatic;
            let (sym, unit, what) = if prismatic {
                ("f", "N", "force")
            } else {
                ("tau", "N*m", "torque")
            };
            let coord = &coords[nb + gi];
            let _ = writeln!(
                w,
                "    mdl.input(\"{sym}_{coord}\", \"{unit}\", {}, r\"u_{{{}}}\")",
                py_str(&format!("{what} of joint {jname}")),
                k + 1
            );
            let _ = writeln!(
                w,
                "    e[{}, {k}] = 1  # {what} of joint {jname} acts on q_{coord}",
                nb + gi
            );
        }
        let _ = writeln!(w, "    mdl.input_map(e)");
    }
    let _ = writeln!(w, "    return mdl");
    Ok(s)
}

/// A moving base: its coordinates, the radii of its rolling discs, the root link's frame
/// and origin, its quasi-velocities and its body. Returns whether the root is a body.
#[allow(clippy::too_many_arguments)]
fn write_base(
    w: &mut String,
    robot: &Robot,
    plan: &BasePlan,
    root: &str,
    root_var: &str,
    merged_words: &str,
    root_props: MassProps,
    groups: &[Group],
) -> bool {
    let _ = writeln!(w);
    let discs: Vec<&str> = plan.discs.iter().map(|d| d.link.as_str()).collect();
    let _ = writeln!(
        w,
        "    # The base (--base {}): link '{root}'{merged_words}{}.",
        match plan.kind {
            BaseKind::Fixed => "fixed",
            BaseKind::Planar => "planar",
            BaseKind::Floating => "floating",
            BaseKind::Balancing => "balancing",
        },
        if discs.is_empty() {
            String::new()
        } else {
            format!(", on the axle of the rolling discs {}", discs.join(", "))
        }
    );
    for c in &plan.coords {
        let _ = writeln!(
            w,
            "    q_{n} = mdl.coordinate(\"{n}\", \"{}\", {}, r\"{}\")",
            c.unit,
            py_str(&c.meaning),
            c.latex,
            n = c.name
        );
    }
    for d in &plan.discs {
        let link = ident(&d.link);
        let index = groups
            .iter()
            .position(|g| g.link == d.link)
            .expect("a disc is a moving link")
            + 1;
        let _ = writeln!(
            w,
            "    radius_{link} = mdl.parameter(\"radius_{link}\", \"m\", {:?}, {}, r\"\\rho_{{{index}}}\", positive=True)",
            d.radius,
            py_str(&format!("radius of the rolling disc {} ({})", d.link, d.radius_from)),
        );
    }
    let rots: Vec<Rot> = plan
        .rotations
        .iter()
        .map(|&(axis, k)| Rot::Joint(axis, vec![(k, 1)]))
        .collect();
    let names: Vec<String> = plan.coords.iter().map(|c| c.name.to_string()).collect();
    let _ = writeln!(w, "    rot_{root_var} = {}", fmt_rots(&rots, &names));
    if !plan.discs.is_empty() {
        if plan.pending != Matrix3::identity() {
            let _ = writeln!(
                w,
                "    #   the root link's frame is rot_{root_var} then {} (its axle along y)",
                fmt_rots(&euler(&plan.pending), &[])
            );
        }
        let back = plan.pending * -plan.p0;
        let mut r = format!(
            "    r_{root_var} = ca.vertcat(q_base_x, q_base_y, radius_{})",
            ident(&plan.discs[0].link)
        );
        if back.abs().max() > 1e-15 {
            r += &format!(" + frame(rot_{root_var}, {})", fmt_v(&back));
        }
        let _ = writeln!(
            w,
            "{r}  # P0 at the discs' radius above the ground; P0 is {} in the root link's frame",
            fmt_v(&plan.p0)
        );
        let _ = writeln!(
            w,
            "    mdl.quasi_velocity(\"base_s_dot\", \"m/s\", \"forward speed of P0 along the heading\", r\"\\dot s\", ca.cos(q_base_yaw) * mdl.dot(q_base_x) + ca.sin(q_base_yaw) * mdl.dot(q_base_y))"
        );
        for c in plan.coords.iter().skip(2) {
            let _ = writeln!(
                w,
                "    mdl.quasi_velocity(\"{n}_dot\", \"{}/s\", \"rate of {n}\", r\"\\dot{{{}}}\", mdl.dot(q_{n}))",
                c.unit,
                c.latex,
                n = c.name
            );
        }
    } else {
        let z = if plan.kind == BaseKind::Floating {
            "q_base_z"
        } else {
            "0"
        };
        let _ = writeln!(w, "    r_{root_var} = ca.vertcat(q_base_x, q_base_y, {z})");
        for c in &plan.coords {
            let _ = writeln!(
                w,
                "    mdl.quasi_velocity(\"{n}_dot\", \"{}/s\", \"rate of {n}\", r\"\\dot{{{}}}\", mdl.dot(q_{n}))",
                c.unit,
                c.latex,
                n = c.name
            );
        }
    }
    write_body(
        w,
        robot,
        root_var,
        root,
        root_props,
        &plan.pending,
        0,
        None,
        true,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_round_trips() {
        for (a, b, c) in [
            (0.3, -1.2, 2.0),
            (0.0, std::f64::consts::FRAC_PI_2, 0.4),
            (1.0, -std::f64::consts::FRAC_PI_2, 0.0),
        ] {
            let r = urdf::rot('z', a) * urdf::rot('y', b) * urdf::rot('x', c);
            assert!((product(&euler(&r)) - r).abs().max() < 1e-12);
        }
    }

    #[test]
    fn principal_axes_diagonalise() {
        let i = Matrix3::new(2.0, 0.1, -0.05, 0.1, 1.5, 0.02, -0.05, 0.02, 1.0);
        let (l, v) = principal(&i);
        let d = v.transpose() * i * v;
        assert!((d - Matrix3::from_diagonal(&Vector3::from(l))).abs().max() < 1e-12);
        assert!((v.determinant() - 1.0).abs() < 1e-12);
        assert!(v[(0, 0)] > 0.9 && v[(1, 1)] > 0.9 && v[(2, 2)] > 0.9);
    }

    fn repo(path: impl AsRef<Path>) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../..")
            .join(path)
    }

    /// The commands that wrote the committed model files (reviewed output).
    const COMMITTED: [&str; 6] = [
        "docs/examples/planar_chain.urdf --out docs/examples/planar_chain.py --actuated joint_1",
        "tests/data/spatial_mix.urdf --out tests/data/spatial_mix.py --actuated yaw,slide,spin",
        "tests/data/free_pair.urdf --out tests/data/free_pair_planar.py --base planar \
             --actuated shoulder",
        "tests/data/free_pair.urdf --out tests/data/free_pair_floating.py --base floating \
             --actuated shoulder",
        "tests/data/twbr_wheeled.urdf --out tests/data/twbr_wheeled.py --base balancing \
             --rolling-disc wheel_left,wheel_right --actuated wheel_left_joint,wheel_right_joint",
        "tests/data/twbr_wheeled_turned.urdf --out tests/data/twbr_wheeled_turned.py --base \
         balancing --rolling-disc wheel_left,wheel_right --actuated \
         wheel_left_joint,wheel_right_joint",
    ];

    /// The committed model files are what the importer writes (reviewed output: rerun the
    /// command in their header when this fails).
    #[test]
    fn committed_examples_are_up_to_date() {
        for command in COMMITTED {
            let a = args(command);
            let text = import(&a, &std::fs::read_to_string(repo(&a.urdf)).unwrap()).unwrap();
            let committed = std::fs::read_to_string(repo(&a.out)).unwrap();
            assert!(
                text == committed,
                "{} is not up to date, run `twbr import-urdf {command}`",
                a.out.display()
            );
        }
    }

    /// No inputs, nothing locked, the root fixed to the world.
    const FIXED: Options = Options {
        actuated: &[],
        lock: &[],
        base: BaseKind::Fixed,
        discs: &[],
    };

    /// Every `twbr import-urdf` command that docs/models.md shows for a committed file is
    /// one of those checked above, so the guide's worked commands write what is committed.
    #[test]
    fn the_guides_commands_are_the_checked_ones() {
        let guide = std::fs::read_to_string(repo("docs/models.md")).unwrap();
        let shown: Vec<&str> = guide
            .lines()
            .filter_map(|l| l.strip_prefix("twbr import-urdf "))
            .filter(|c| !c.starts_with("bad.urdf"))
            .collect();
        assert!(shown.len() >= 2, "{shown:?}");
        let checked: Vec<String> = COMMITTED
            .iter()
            .map(|c| c.split_whitespace().collect::<Vec<_>>().join(" "))
            .collect();
        for c in shown {
            assert!(
                checked.iter().any(|k| k == c),
                "docs/models.md shows `twbr import-urdf {c}`, which committed_examples_are_up_to_date does not run"
            );
        }
    }

    /// `twbr import-urdf`'s arguments from one command line.
    fn args(command: &str) -> ImportUrdfArgs {
        use clap::Parser;
        #[derive(Parser)]
        struct Cli {
            #[command(flatten)]
            a: ImportUrdfArgs,
        }
        let words = std::iter::once("import-urdf").chain(command.split_whitespace());
        Cli::try_parse_from(words).unwrap().a
    }

    /// Each bad combination of --base and --rolling-disc is one line naming the element
    /// (the CLI exits 2 and writes nothing: `a_bad_combination_writes_nothing`).
    #[test]
    fn bad_wheel_options_name_the_element() {
        let wheeled = std::fs::read_to_string(repo("tests/data/twbr_wheeled.urdf")).unwrap();
        let message = |options: &str, urdf: &str| -> String {
            let a = args(&format!(
                "tests/data/twbr_wheeled.urdf --out x.py {options}"
            ));
            let e = import(&a, urdf).unwrap_err();
            assert_eq!(e.code, 2, "{options}");
            let m = e.message.strip_prefix("tests/data/twbr_wheeled.urdf: ");
            m.unwrap_or_else(|| panic!("{}", e.message)).to_string()
        };
        let both = "--rolling-disc wheel_left,wheel_right";
        let cases: [(&str, String, &str); 14] = [
            ("", wheeled.clone(), "--base balancing needs --rolling-disc"),
            (both, wheeled.clone(), "--rolling-disc needs --base balancing: with --base fixed the root link 'base_link' is the world"),
            ("--base floating --rolling-disc wheel_left", wheeled.clone(), "--rolling-disc needs --base balancing, not floating: the discs are the robot's only contact"),
            (&format!("--base planar {both}"), wheeled.clone(), "--rolling-disc needs --base balancing, not planar"),
            ("--base balancing --rolling-disc wheel_middle", wheeled.clone(), "--rolling-disc: no link named 'wheel_middle' in the robot"),
            ("--base balancing --rolling-disc base_link", wheeled.clone(), "--rolling-disc: link 'base_link': is the root link"),
            ("--base balancing --rolling-disc wheel_left", wheeled.clone(), "--rolling-disc: link 'wheel_left': --base balancing needs at least two rolling discs apart on the axle"),
            ("--base balancing --rolling-disc trunk", wheeled.clone(), "--rolling-disc: link 'trunk' has no cylinder collision or visual geometry to take the radius from; give its radius as trunk:RADIUS"),
            ("--base balancing --rolling-disc trunk:0.1", wheeled.clone(), "--rolling-disc: link 'trunk': its centroid is 1.250e-1 m off the axle of joint 'waist'"),
            ("--base balancing --rolling-disc wheel_left:0.15,wheel_right:0.16", wheeled.clone(), "--rolling-disc: link 'wheel_right': radius 0.16 differs from link 'wheel_left''s 0.15"),
            (&format!("--base balancing --lock wheel_left_joint {both}"), wheeled.clone(), "--rolling-disc: link 'wheel_left': is locked or has no mass"),
            (
                &format!("--base balancing {both}"),
                wheeled.replacen(r#"name="wheel_left_joint" type="continuous""#, r#"name="wheel_left_joint" type="fixed""#, 1),
                "--rolling-disc: link 'wheel_left': is the child of joint 'wheel_left_joint' (fixed), not of a continuous or revolute joint",
            ),
            (
                "--base balancing --rolling-disc wheel_left",
                wheeled.replacen(r#"<parent link="base_link"/>
    <child link="wheel_left"/>"#, r#"<parent link="trunk"/>
    <child link="wheel_left"/>"#, 1),
                "--rolling-disc: link 'wheel_left': its joint 'wheel_left_joint' hangs from link 'trunk', which moves relative to the root link 'base_link'",
            ),
            (
                &format!("--base balancing {both}"),
                wheeled.replacen(r#"xyz="0 -0.2 0""#, r#"xyz="0.05 -0.2 0""#, 1),
                "--rolling-disc: link 'wheel_right': its axle is not on the axle line of link 'wheel_left'; the rolling discs must share one axle",
            ),
        ];
        for (options, urdf, want) in &cases {
            let options = if options.is_empty() {
                "--base balancing"
            } else {
                options
            };
            let got = message(options, urdf);
            assert!(got.starts_with(want), "{options}: {got}");
            assert!(!got.contains('\n'), "{options}: one line: {got}");
        }
        use clap::Parser;
        #[derive(Parser, Debug)]
        struct Cli {
            #[command(flatten)]
            a: ImportUrdfArgs,
        }
        let bad = Cli::try_parse_from([
            "import-urdf",
            "r.urdf",
            "--out",
            "x.py",
            "--rolling-disc",
            "wheel_left:-1",
        ]);
        assert!(bad
            .unwrap_err()
            .to_string()
            .contains("link 'wheel_left': radius '-1' is not a positive number"));
    }

    /// A bad combination of options writes nothing and exits 2.
    #[test]
    fn a_bad_combination_writes_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("wheels.py");
        let mut a = args("tests/data/twbr_wheeled.urdf --out x.py --rolling-disc wheel_left");
        a.urdf = repo(&a.urdf);
        a.out = out.clone();
        let e = run(a).unwrap_err();
        assert_eq!(e.code, 2);
        assert!(
            e.message.contains("--rolling-disc needs --base balancing"),
            "{}",
            e.message
        );
        assert!(!out.exists());
    }

    const GOOD_LINK: &str = r#"<link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#;

    fn err(body: &str) -> String {
        urdf::parse(&format!("<robot name=\"r\">{body}</robot>")).unwrap_err()
    }

    fn joint(name: &str, kind: &str, parent: &str, child: &str) -> String {
        format!(
            r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 0 1"/></joint>"#
        )
    }

    /// Each bad URDF is one line naming the element (the CLI adds the file and exits 2).
    #[test]
    fn bad_urdfs_name_the_element() {
        let base = r#"<link name="base"/>"#;
        assert!(urdf::parse("<robot><link name=")
            .unwrap_err()
            .starts_with("malformed XML"));
        assert_eq!(
            err(&format!(
                "{base}{GOOD_LINK}{}",
                joint("j", "revolute", "nowhere", "a")
            )),
            "joint 'j': parent link 'nowhere' is not a link of the robot"
        );
        assert_eq!(
            err(&format!("{base}{GOOD_LINK}{}", joint("j", "floating", "base", "a"))),
            "joint 'j': joint type 'floating' is not supported (revolute, continuous, prismatic, fixed)"
        );
        let b = r#"<link name="b"/>"#;
        let cycle = format!(
            "{base}{GOOD_LINK}{b}{}{}",
            joint("j1", "revolute", "a", "b"),
            joint("j2", "revolute", "b", "a")
        );
        assert_eq!(
            err(&cycle),
            "link 'a': its joints form a cycle (no path to a root link)"
        );
        let neg = GOOD_LINK.replace("value=\"1\"", "value=\"-2\"");
        assert_eq!(err(&neg), "link 'a': mass -2 is negative");
        let tri = GOOD_LINK.replace("izz=\"1\"", "izz=\"3\"");
        assert!(
            err(&tri).starts_with("link 'a': inertia violates the triangle inequality"),
            "{}",
            err(&tri)
        );
        assert_eq!(
            err(&format!("{base}{b}")),
            "2 root links (base, b): one tree is needed"
        );
        let bad_xyz = r#"<link name="c"><inertial><origin xyz="1 2"/><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#;
        assert_eq!(
            err(bad_xyz),
            "link 'c': origin xyz '1 2' is not 3 finite numbers"
        );
    }

    /// A link of one revolute joint about y, its centroid at (0, 0, -0.2), with `visual`.
    fn one_link(visual: &str) -> String {
        format!(
            r#"<robot name="r"><link name="base"/>
<joint name="j" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 1 0"/></joint>
<link name="a"><inertial><origin xyz="0 0 -0.2"/><mass value="1"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial>{visual}</link></robot>"#
        )
    }

    fn shape_line(visual: &str) -> String {
        let robot = urdf::parse(&one_link(visual)).unwrap();
        let text = write_model(&robot, "r", "r.urdf", &FIXED).unwrap();
        text.lines()
            .find(|l| l.contains("visual"))
            .unwrap_or_else(|| panic!("no visual line in\n{text}"))
            .trim()
            .to_string()
    }

    /// The visual's origin is applied: its centre must be the centroid (where mdl.shape
    /// draws), its rotation turns a box's sides and a cylinder's axis onto the body's axes;
    /// a visual elsewhere is drawn as the box of the inertia, and the comment says why.
    #[test]
    fn visual_origins_are_applied_or_refused() {
        let box_turned = r#"<visual><origin xyz="0 0 -0.2" rpy="0 1.5707963267948966 0"/><geometry><box size="0.1 0.2 0.5"/></geometry></visual>"#;
        assert_eq!(
            shape_line(box_turned),
            r#"mdl.shape("a", "box", [0.5, 0.2, 0.1])  # URDF visual box, origin xyz="0 0 -0.2" rpy="0 1.5707963267948966 0""#
        );
        let cyl_turned = r#"<visual><origin xyz="0 0 -0.2" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.02" length="0.4"/></geometry></visual>"#;
        assert_eq!(
            shape_line(cyl_turned),
            r#"mdl.shape("a", "cylinder", [0.02, 0.4], axis="y")  # URDF visual cylinder, origin xyz="0 0 -0.2" rpy="1.5707963267948966 0 0""#
        );
        let cyl_straight = r#"<visual><origin xyz="0 0 -0.2"/><geometry><cylinder radius="0.02" length="0.4"/></geometry></visual>"#;
        assert!(shape_line(cyl_straight)
            .starts_with(r#"mdl.shape("a", "cylinder", [0.02, 0.4], axis="z")"#));
        // At the joint, not the centroid: 0.2 m away.
        let sphere_off = r#"<visual><geometry><sphere radius="0.03"/></geometry></visual>"#;
        assert_eq!(
            shape_line(sphere_off),
            r#"# visual: sphere at origin xyz="0 0 0" rpy="0 0 0": its centre is 2.000e-1 m from the centroid (mdl.shape centres a shape on it), so drawn as the box of its inertia"#
        );
        let box_skew = r#"<visual><origin xyz="0 0 -0.2" rpy="0 0.3 0"/><geometry><box size="0.1 0.2 0.5"/></geometry></visual>"#;
        assert!(
            shape_line(box_skew).ends_with("its axes are not the body's principal axes (mdl.shape draws along them), so drawn as the box of its inertia"),
            "{}",
            shape_line(box_skew)
        );
        // A sphere's rotation does not matter.
        let sphere_turned = r#"<visual><origin xyz="0 0 -0.2" rpy="0.3 0.2 0.1"/><geometry><sphere radius="0.03"/></geometry></visual>"#;
        assert!(shape_line(sphere_turned).starts_with(r#"mdl.shape("a", "sphere", [0.03])"#));
    }

    /// A non-principal inertia turns the body's axes: a box along the link's axes is then
    /// not along the body's, and is refused; one turned with the principal axes is kept.
    #[test]
    fn visual_follows_the_principal_axes() {
        // Principal axes of this inertia: the link's, turned about z by 45°.
        let skew = r#"<robot name="r"><link name="base"/>
<joint name="j" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 1 0"/></joint>
<link name="a"><inertial><mass value="1"/><inertia ixx="0.03" ixy="0.01" ixz="0" iyy="0.03" iyz="0" izz="0.05"/></inertial>VIS</link></robot>"#;
        let line = |vis: &str| {
            let robot = urdf::parse(&skew.replace("VIS", vis)).unwrap();
            let text = write_model(&robot, "r", "r.urdf", &FIXED).unwrap();
            text.lines()
                .find(|l| l.contains("visual"))
                .unwrap()
                .trim()
                .to_string()
        };
        let along_link = r#"<visual><geometry><box size="0.1 0.2 0.3"/></geometry></visual>"#;
        assert!(
            line(along_link).starts_with("# visual: box"),
            "{}",
            line(along_link)
        );
        // The principal axes: eigenvalues 0.02 along (1, -1, 0)/√2 and 0.04 along (1, 1, 0)/√2.
        for yaw in ["0.7853981633974483", "-0.7853981633974483"] {
            let turned = format!(
                r#"<visual><origin rpy="0 0 {yaw}"/><geometry><box size="0.1 0.2 0.3"/></geometry></visual>"#
            );
            assert!(
                line(&turned).starts_with(r#"mdl.shape("a", "box", ["#),
                "{}",
                line(&turned)
            );
        }
    }

    /// A mimic joint must be locked with the joint it mimics; locked, the model is written.
    #[test]
    fn mimic_joints_are_locked_or_refused() {
        let text = r#"<robot name="r"><link name="base"/>
<joint name="f1" type="prismatic"><parent link="base"/><child link="a"/><axis xyz="0 1 0"/></joint>
<joint name="f2" type="prismatic"><parent link="base"/><child link="b"/><axis xyz="0 -1 0"/><mimic joint="f1" multiplier="1"/></joint>
<link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
<link name="b"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>"#;
        let robot = urdf::parse(text).unwrap();
        let refused = "joint 'f2': mimics joint 'f1' (multiplier 1, offset 0), a coupled joint, which is not supported; --lock f1,f2 holds both at zero";
        assert_eq!(check_mimic(&robot, &[]).unwrap_err(), refused);
        assert_eq!(check_mimic(&robot, &["f1".into()]).unwrap_err(), refused);
        assert_eq!(check_mimic(&robot, &["f2".into()]).unwrap_err(), refused);
        assert!(check_mimic(&robot, &["f1".into(), "f2".into()]).is_ok());
        assert_eq!(
            urdf::parse(&text.replace(r#"joint="f1""#, r#"joint="f9""#)).unwrap_err(),
            "joint 'f2': <mimic> joint 'f9' is not a joint of the robot"
        );
    }

    /// A bad URDF writes nothing and exits 2.
    #[test]
    fn a_bad_urdf_writes_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let urdf = dir.path().join("bad.urdf");
        std::fs::write(&urdf, "<robot name=\"r\"><link name=\"a\"><inertial><mass value=\"-1\"/></inertial></link></robot>").unwrap();
        let out = dir.path().join("bad.py");
        let e = run(ImportUrdfArgs {
            urdf: urdf.clone(),
            out: out.clone(),
            name: None,
            actuated: vec![],
            lock: vec![],
            base: BaseKind::Fixed,
            rolling_disc: vec![],
        })
        .unwrap_err();
        assert_eq!(e.code, 2);
        assert!(
            e.message.ends_with("link 'a': mass -1 is negative"),
            "{}",
            e.message
        );
        assert!(!out.exists());
    }
}
