//! The base of an imported model (`--base`) and its rolling discs (`--rolling-disc`).
//!
//! The root link (with the links fixed to it) is the world frame (`fixed`), or it moves:
//! in the world's x–y plane turning about z (`planar`: x, y, yaw), freely (`floating`: x, y,
//! z and Z-Y-X Euler angles yaw, pitch, roll), or standing on the common axle of its rolling
//! discs (`balancing`: x, y of the axle point, yaw, and the pitch about the axle; a
//! two-wheeled balancing robot). Rolling discs are links on continuous or revolute joints of
//! the root link, at least two, all on one horizontal axle line: the rolling rows of A are
//! derived by `mdl.rolling_disc`, the base's x, y are those of the axle point P0 (the midpoint
//! of the discs' centres) at the discs' radius above the ground, and the base moves with its
//! forward speed along the heading, its yaw rate and its pitch rate instead of ẋ, ẏ.
//!
//! Rolling discs need the balancing base: the derivation takes the discs as the robot's only
//! contact with the ground (its contact forces balance the whole robot's Newton–Euler
//! equations), so a base held level on one axle (`planar`, a cart on a caster) or one free to
//! lift and tilt (`floating`: the contact's height and lean are holonomic constraints it does
//! not eliminate) is refused.

use super::urdf::{self, Geometry, Joint, JointKind, Robot};
use super::MassProps;
use nalgebra::{Matrix3, Vector3};

/// `--base`: how the root link moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BaseKind {
    /// The root link is the world frame.
    Fixed,
    /// x, y in the world's horizontal plane and the yaw about z.
    Planar,
    /// x, y, z and Z-Y-X Euler angles (yaw, pitch, roll); singular at pitch = ±π/2.
    Floating,
    /// A wheeled robot balancing on its rolling discs: x, y of the axle point, yaw, and the
    /// pitch about the axle.
    Balancing,
}

/// One `--rolling-disc` item: `LINK` or `LINK:RADIUS`.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscSpec {
    pub link: String,
    pub radius: Option<f64>,
}

impl std::str::FromStr for DiscSpec {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s.split_once(':') {
            None => Ok(DiscSpec {
                link: s.to_string(),
                radius: None,
            }),
            Some((link, r)) => match r.parse::<f64>() {
                Ok(v) if v.is_finite() && v > 0.0 => Ok(DiscSpec {
                    link: link.to_string(),
                    radius: Some(v),
                }),
                _ => Err(format!(
                    "link '{link}': radius '{r}' is not a positive number"
                )),
            },
        }
    }
}

/// A rolling disc as the importer writes it.
#[derive(Debug, Clone)]
pub struct Disc {
    pub link: String,
    pub radius: f64,
    /// Where the radius comes from (`collision cylinder`, `visual cylinder`, `--rolling-disc`).
    pub radius_from: &'static str,
}

/// One coordinate of the base.
#[derive(Debug, Clone)]
pub struct BaseCoord {
    pub name: &'static str,
    pub unit: &'static str,
    pub meaning: String,
    pub latex: &'static str,
}

/// What the base adds to the model: its coordinates (before the joints'), its elementary
/// rotations (by coordinate index), the root frame's pending constant rotation, and its
/// rolling discs with the axle point P0 in the root link's frame.
#[derive(Debug, Clone)]
pub struct BasePlan {
    pub kind: BaseKind,
    pub coords: Vec<BaseCoord>,
    pub rotations: Vec<(char, usize)>,
    pub pending: Matrix3<f64>,
    pub discs: Vec<Disc>,
    pub p0: Vector3<f64>,
}

fn coord(name: &'static str, unit: &'static str, meaning: &str, latex: &'static str) -> BaseCoord {
    BaseCoord {
        name,
        unit,
        meaning: meaning.to_string(),
        latex,
    }
}

/// Where a disc's radius comes from: the explicit one, else its link's cylinder (collision
/// first, then visual) whose axis is the joint's axis.
fn radius_of(robot: &Robot, spec: &DiscSpec, joint: &Joint) -> Result<(f64, &'static str), String> {
    if let Some(r) = spec.radius {
        return Ok((r, "--rolling-disc"));
    }
    let link = robot.link(&spec.link);
    let axis = Vector3::from(joint.axis);
    let mut seen = Vec::new();
    for (what, geometry) in [
        ("collision cylinder", &link.collision),
        ("visual cylinder", &link.visual),
    ] {
        if let Some((pose, Geometry::Cylinder { radius, .. })) = geometry {
            let along = pose.rotation() * Vector3::z();
            if along.cross(&axis).norm() < 1e-6 {
                return Ok((*radius, what));
            }
            seen.push(what);
        }
    }
    let why = if seen.is_empty() {
        "has no cylinder collision or visual geometry to take the radius from".to_string()
    } else {
        format!(
            "its {} is not along the axle of joint '{}'",
            seen.join(" and its "),
            joint.name
        )
    };
    Err(format!(
        "--rolling-disc: link '{}' {why}; give its radius as {}:RADIUS",
        spec.link, spec.link
    ))
}

/// A link's rotation and origin in the root link's frame.
pub type RootPose = (Matrix3<f64>, Vector3<f64>);

/// The rolling discs and the base they ride on, checked: each disc the child of a continuous
/// or revolute joint of the root link (or of a link fixed to it), with mass, its centroid on
/// its axle, all axles on one horizontal line, radii equal. `pose_in_root` gives a link's
/// pose in the root link's frame when it is the root or fixed to it; `props` a moving link's
/// mass properties in its own frame.
pub fn plan(
    kind: BaseKind,
    robot: &Robot,
    specs: &[DiscSpec],
    pose_in_root: &dyn Fn(&str) -> Option<RootPose>,
    props: &dyn Fn(&str) -> Option<MassProps>,
) -> Result<BasePlan, String> {
    let root = robot.root();
    match (kind, specs.is_empty()) {
        (BaseKind::Fixed, false) => {
            return Err(format!(
                "--rolling-disc needs --base balancing: with --base fixed the root link '{root}' \
                 is the world and its discs cannot roll"
            ))
        }
        (BaseKind::Planar | BaseKind::Floating, false) => {
            return Err(format!(
                "--rolling-disc needs --base balancing, not {}: the discs are the robot's only \
                 contact with the ground, so the base must be free to pitch about their axle \
                 (a caster or skid that holds it level cannot be modelled)",
                if kind == BaseKind::Planar {
                    "planar"
                } else {
                    "floating"
                }
            ))
        }
        (BaseKind::Balancing, true) => {
            return Err(
                "--base balancing needs --rolling-disc: the base balances on the axle of its \
                 rolling discs"
                    .to_string(),
            )
        }
        _ => {}
    }
    let mut discs = Vec::new();
    // Per disc: its centroid and axle in the root link's frame.
    let mut lines: Vec<(Vector3<f64>, Vector3<f64>)> = Vec::new();
    for spec in specs {
        let owner = format!("--rolling-disc: link '{}'", spec.link);
        if robot.links.iter().all(|l| l.name != spec.link) {
            return Err(format!(
                "--rolling-disc: no link named '{}' in the robot",
                spec.link
            ));
        }
        if discs.iter().any(|d: &Disc| d.link == spec.link) {
            return Err(format!("{owner}: named twice"));
        }
        let Some(joint) = robot.joints.iter().find(|j| j.child == spec.link) else {
            return Err(format!("{owner}: is the root link, not a wheel on a joint"));
        };
        if !matches!(joint.kind, JointKind::Continuous | JointKind::Revolute) {
            return Err(format!(
                "{owner}: is the child of joint '{}' ({}), not of a continuous or revolute joint",
                joint.name,
                joint.kind.word()
            ));
        }
        let Some((rt, tt)) = pose_in_root(&joint.parent) else {
            return Err(format!(
                "{owner}: its joint '{}' hangs from link '{}', which moves relative to the root \
                 link '{root}'; a rolling disc must hang from the root link (or a link fixed to it)",
                joint.name, joint.parent
            ));
        };
        let Some(p) = props(&spec.link).filter(|p| p.mass > 0.0) else {
            return Err(format!(
                "{owner}: is locked or has no mass, so it is not a body that can roll"
            ));
        };
        let (radius, radius_from) = radius_of(robot, spec, joint)?;
        let rj = rt * joint.origin.rotation();
        let at = tt + rt * joint.origin.translation();
        let axle = rj * Vector3::from(joint.axis);
        let centre = at + rj * p.com;
        let off = (centre - at).cross(&axle).norm();
        if off > 1e-9 * (1.0 + radius) {
            return Err(format!(
                "{owner}: its centroid is {off:.3e} m off the axle of joint '{}'; a rolling disc \
                 needs its centroid on its axle",
                joint.name
            ));
        }
        discs.push(Disc {
            link: spec.link.clone(),
            radius,
            radius_from,
        });
        lines.push((centre, axle));
    }
    let mut pending = Matrix3::identity();
    let mut p0 = Vector3::zeros();
    if let Some(&(c1, a1)) = lines.first() {
        let first = &discs[0].link;
        if a1.z.abs() > 1e-9 {
            return Err(format!(
                "--rolling-disc: link '{first}': its axle ({:.6}, {:.6}, {:.6} in the root link's \
                 frame) is not horizontal in the URDF's zero pose",
                a1.x, a1.y, a1.z
            ));
        }
        for ((c, a), d) in lines.iter().zip(&discs).skip(1) {
            if a.cross(&a1).norm() > 1e-9 || (c - c1).cross(&a1).norm() > 1e-9 * (1.0 + d.radius) {
                return Err(format!(
                    "--rolling-disc: link '{}': its axle is not on the axle line of link \
                     '{first}'; the rolling discs must share one axle",
                    d.link
                ));
            }
            if (d.radius - discs[0].radius).abs() > 1e-12 * discs[0].radius {
                return Err(format!(
                    "--rolling-disc: link '{}': radius {} differs from link '{first}''s {}; on one \
                     horizontal axle the discs need one radius",
                    d.link, d.radius, discs[0].radius
                ));
            }
        }
        if lines.iter().all(|(c, _)| (c - c1).norm() <= 1e-9) {
            return Err(format!(
                "--rolling-disc: link '{first}': --base balancing needs at least two rolling \
                 discs apart on the axle (one cannot hold the base's lean)"
            ));
        }
        // Heading frame: the axle along its y (sign: the one nearer +y), so yaw 0 heads along
        // the root link's x when its axle is its y.
        let a = if a1.y < -1e-12 || (a1.y.abs() <= 1e-12 && a1.x < 0.0) {
            -a1
        } else {
            a1
        };
        pending = urdf::rot('z', f64::atan2(a.x, a.y));
        p0 = lines.iter().map(|(c, _)| c).sum::<Vector3<f64>>() / lines.len() as f64;
    }
    let (coords, rotations) = match kind {
        BaseKind::Fixed => (vec![], vec![]),
        BaseKind::Planar => (
            vec![
                coord("base_x", "m", "x of the root link's origin", "x"),
                coord("base_y", "m", "y of the root link's origin", "y"),
                coord("base_yaw", "rad", "yaw of the root link about z", r"\psi"),
            ],
            vec![('z', 2)],
        ),
        BaseKind::Balancing => (
            vec![
                coord(
                    "base_x",
                    "m",
                    "x of the axle point P0 (midpoint of the discs' centres)",
                    "x",
                ),
                coord(
                    "base_y",
                    "m",
                    "y of the axle point P0 (midpoint of the discs' centres)",
                    "y",
                ),
                coord(
                    "base_yaw",
                    "rad",
                    "heading about z (0: the axle along y)",
                    r"\psi",
                ),
                coord(
                    "base_pitch",
                    "rad",
                    "pitch of the root link about the axle (0: as in the URDF)",
                    r"\theta",
                ),
            ],
            vec![('z', 2), ('y', 3)],
        ),
        BaseKind::Floating => (
            vec![
                coord("base_x", "m", "x of the root link's origin", "x"),
                coord("base_y", "m", "y of the root link's origin", "y"),
                coord("base_z", "m", "z of the root link's origin", "z"),
                coord(
                    "base_yaw",
                    "rad",
                    "yaw of the root link (Z-Y-X Euler angles)",
                    r"\psi",
                ),
                coord(
                    "base_pitch",
                    "rad",
                    "pitch of the root link (Z-Y-X Euler angles)",
                    r"\theta",
                ),
                coord(
                    "base_roll",
                    "rad",
                    "roll of the root link (Z-Y-X Euler angles)",
                    r"\phi",
                ),
            ],
            vec![('z', 3), ('y', 4), ('x', 5)],
        ),
    };
    Ok(BasePlan {
        kind,
        coords,
        rotations,
        pending,
        discs,
        p0,
    })
}
