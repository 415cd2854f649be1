//! Reading a URDF file (roxmltree) into links and joints, with the checks an importer needs:
//! every joint's parent and child a link, one root, no cycle, masses ≥ 0, inertias
//! physical (positive semi-definite, the triangle inequality). A problem is one line naming
//! the element.

use nalgebra::{Matrix3, Vector3};

/// A pose: translation `xyz` and rotation R = Rz(yaw)·Ry(pitch)·Rx(roll) of `rpy`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Pose {
    pub xyz: [f64; 3],
    pub rpy: [f64; 3],
}

impl Pose {
    /// The rotation matrix of `rpy` (URDF: roll about x, then pitch about y, then yaw about
    /// z, all fixed axes).
    pub fn rotation(&self) -> Matrix3<f64> {
        let [r, p, y] = self.rpy;
        rot('z', y) * rot('y', p) * rot('x', r)
    }

    pub fn translation(&self) -> Vector3<f64> {
        Vector3::from(self.xyz)
    }
}

/// The elementary rotation by `angle` about `axis` ('x', 'y' or 'z').
pub fn rot(axis: char, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    match axis {
        'x' => Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
        'y' => Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
        _ => Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
    }
}

/// A link's `<inertial>`: mass, centroid and inertia tensor about the centroid, both in
/// the frame `origin` of the link frame.
#[derive(Debug, Clone)]
pub struct Inertial {
    pub origin: Pose,
    pub mass: f64,
    pub inertia: Matrix3<f64>,
}

/// A link's first `<visual>` (or `<collision>`) geometry.
#[derive(Debug, Clone)]
pub enum Geometry {
    Box([f64; 3]),
    Cylinder { radius: f64, length: f64 },
    Sphere(f64),
    Mesh(String),
}

impl Geometry {
    pub fn word(&self) -> &'static str {
        match self {
            Geometry::Box(_) => "box",
            Geometry::Cylinder { .. } => "cylinder",
            Geometry::Sphere(_) => "sphere",
            Geometry::Mesh(_) => "mesh",
        }
    }
}

#[derive(Debug, Clone)]
pub struct Link {
    pub name: String,
    pub inertial: Option<Inertial>,
    pub visual: Option<(Pose, Geometry)>,
    /// Its first `<collision>` geometry (a rolling disc's radius is taken from it first).
    pub collision: Option<(Pose, Geometry)>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
}

impl JointKind {
    pub fn word(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
            JointKind::Fixed => "fixed",
        }
    }
}

/// A joint's `<limit>`: documentation only.
#[derive(Debug, Clone, Copy, Default)]
pub struct Limit {
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    pub effort: Option<f64>,
    pub velocity: Option<f64>,
}

#[derive(Debug, Clone)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    pub parent: String,
    pub child: String,
    pub origin: Pose,
    /// Unit vector in the joint frame (normalised from the file).
    pub axis: [f64; 3],
    pub limit: Option<Limit>,
    pub damping: f64,
    pub friction: f64,
    /// `<mimic joint multiplier offset>`: this joint's angle is multiplier·q + offset of
    /// the joint named (a coupled joint, which no model of independent coordinates holds).
    pub mimic: Option<Mimic>,
}

/// A joint's `<mimic>`.
#[derive(Debug, Clone)]
pub struct Mimic {
    pub joint: String,
    pub multiplier: f64,
    pub offset: f64,
}

#[derive(Debug, Clone)]
pub struct Robot {
    pub name: String,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
}

impl Robot {
    pub fn link(&self, name: &str) -> &Link {
        self.links
            .iter()
            .find(|l| l.name == name)
            .expect("a checked link")
    }

    /// The root link: the one link that is no joint's child.
    pub fn root(&self) -> &str {
        let root = self
            .links
            .iter()
            .find(|l| !self.joints.iter().any(|j| j.child == l.name));
        &root.expect("a checked tree").name
    }

    /// The joints whose parent is `link`, in file order.
    pub fn children<'a>(&'a self, link: &'a str) -> impl Iterator<Item = &'a Joint> + 'a {
        self.joints.iter().filter(move |j| j.parent == link)
    }
}

type Node<'a, 'i> = roxmltree::Node<'a, 'i>;

fn named(node: Node) -> String {
    let tag = node.tag_name().name();
    match node.attribute("name") {
        Some(n) => format!("{tag} '{n}'"),
        None => tag.to_string(),
    }
}

fn numbers(text: &str, n: usize, what: &str, owner: &str) -> Result<Vec<f64>, String> {
    let v: Result<Vec<f64>, _> = text.split_whitespace().map(str::parse::<f64>).collect();
    match v {
        Ok(v) if v.len() == n && v.iter().all(|x| x.is_finite()) => Ok(v),
        _ => Err(format!(
            "{owner}: {what} '{text}' is not {n} finite numbers"
        )),
    }
}

fn number(node: Node, attr: &str, owner: &str) -> Result<f64, String> {
    let tag = node.tag_name().name();
    let text = node
        .attribute(attr)
        .ok_or_else(|| format!("{owner}: <{tag}> has no attribute {attr}"))?;
    numbers(text, 1, &format!("<{tag}> {attr}"), owner).map(|v| v[0])
}

fn optional(node: Node, attr: &str, owner: &str) -> Result<Option<f64>, String> {
    match node.attribute(attr) {
        None => Ok(None),
        Some(_) => number(node, attr, owner).map(Some),
    }
}

fn child<'a, 'i>(node: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    node.children()
        .find(|c| c.is_element() && c.tag_name().name() == tag)
}

fn pose(node: Node, owner: &str) -> Result<Pose, String> {
    let Some(o) = child(node, "origin") else {
        return Ok(Pose::default());
    };
    let get = |attr: &str| -> Result<[f64; 3], String> {
        match o.attribute(attr) {
            None => Ok([0.0; 3]),
            Some(t) => numbers(t, 3, &format!("origin {attr}"), owner).map(|v| [v[0], v[1], v[2]]),
        }
    };
    Ok(Pose {
        xyz: get("xyz")?,
        rpy: get("rpy")?,
    })
}

fn inertial(node: Node, owner: &str) -> Result<Option<Inertial>, String> {
    let Some(i) = child(node, "inertial") else {
        return Ok(None);
    };
    let mass_node = child(i, "mass").ok_or_else(|| format!("{owner}: <inertial> has no <mass>"))?;
    let mass = number(mass_node, "value", owner)?;
    if mass < 0.0 {
        return Err(format!("{owner}: mass {mass} is negative"));
    }
    let t = child(i, "inertia").ok_or_else(|| format!("{owner}: <inertial> has no <inertia>"))?;
    let mut e = [0.0; 6];
    for (k, a) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]
        .iter()
        .enumerate()
    {
        e[k] = number(t, a, owner)?;
    }
    let inertia = Matrix3::new(e[0], e[1], e[2], e[1], e[3], e[4], e[2], e[4], e[5]);
    let mut l: Vec<f64> = inertia.symmetric_eigenvalues().iter().copied().collect();
    l.sort_by(f64::total_cmp);
    let tol = 1e-9 * l[2].abs().max(1e-12);
    if l[0] < -tol {
        return Err(format!(
            "{owner}: inertia is not positive semi-definite (principal moments {}, {}, {})",
            l[0], l[1], l[2]
        ));
    }
    if l[0] + l[1] < l[2] - tol {
        return Err(format!(
            "{owner}: inertia violates the triangle inequality (principal moments {}, {}, {}: {} + {} < {})",
            l[0], l[1], l[2], l[0], l[1], l[2]
        ));
    }
    Ok(Some(Inertial {
        origin: pose(i, owner)?,
        mass,
        inertia,
    }))
}

/// The geometry of a link's first `<visual>` or `<collision>` (`tag`), in the link frame.
fn geometry(node: Node, tag: &str, owner: &str) -> Result<Option<(Pose, Geometry)>, String> {
    let Some(v) = child(node, tag) else {
        return Ok(None);
    };
    let Some(g) = child(v, "geometry").and_then(|g| g.children().find(|c| c.is_element())) else {
        return Ok(None);
    };
    let geometry = match g.tag_name().name() {
        "box" => {
            let size = g.attribute("size").unwrap_or("");
            let s = numbers(size, 3, "box size", owner)?;
            Geometry::Box([s[0], s[1], s[2]])
        }
        "cylinder" => Geometry::Cylinder {
            radius: number(g, "radius", owner)?,
            length: number(g, "length", owner)?,
        },
        "sphere" => Geometry::Sphere(number(g, "radius", owner)?),
        "mesh" => Geometry::Mesh(g.attribute("filename").unwrap_or("").to_string()),
        // A collision geometry is read only for a rolling disc's radius: others are ignored.
        _ if tag == "collision" => return Ok(None),
        other => return Err(format!("{owner}: unknown {tag} geometry <{other}>")),
    };
    Ok(Some((pose(v, owner)?, geometry)))
}

fn joint(node: Node) -> Result<Joint, String> {
    let owner = named(node);
    let name = node
        .attribute("name")
        .ok_or_else(|| "joint without a name attribute".to_string())?
        .to_string();
    let kind = match node.attribute("type") {
        Some("revolute") => JointKind::Revolute,
        Some("continuous") => JointKind::Continuous,
        Some("prismatic") => JointKind::Prismatic,
        Some("fixed") => JointKind::Fixed,
        Some(t) => {
            return Err(format!(
            "{owner}: joint type '{t}' is not supported (revolute, continuous, prismatic, fixed)"
        ))
        }
        None => return Err(format!("{owner}: no type attribute")),
    };
    let link_of = |tag: &str| -> Result<String, String> {
        child(node, tag)
            .and_then(|c| c.attribute("link"))
            .map(str::to_string)
            .ok_or_else(|| format!("{owner}: no <{tag} link=\"…\"/>"))
    };
    let axis = match child(node, "axis").and_then(|a| a.attribute("xyz")) {
        None => [1.0, 0.0, 0.0],
        Some(t) => {
            let a = numbers(t, 3, "axis xyz", &owner)?;
            let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
            if n < 1e-12 {
                if kind == JointKind::Fixed {
                    [1.0, 0.0, 0.0]
                } else {
                    return Err(format!("{owner}: axis '{t}' is zero"));
                }
            } else {
                [a[0] / n, a[1] / n, a[2] / n]
            }
        }
    };
    let limit = match child(node, "limit") {
        None => None,
        Some(l) => Some(Limit {
            lower: optional(l, "lower", &owner)?,
            upper: optional(l, "upper", &owner)?,
            effort: optional(l, "effort", &owner)?,
            velocity: optional(l, "velocity", &owner)?,
        }),
    };
    let (damping, friction) = match child(node, "dynamics") {
        None => (0.0, 0.0),
        Some(d) => (
            optional(d, "damping", &owner)?.unwrap_or(0.0),
            optional(d, "friction", &owner)?.unwrap_or(0.0),
        ),
    };
    if damping < 0.0 {
        return Err(format!("{owner}: damping {damping} is negative"));
    }
    let mimic = match child(node, "mimic") {
        None => None,
        Some(m) => Some(Mimic {
            joint: m
                .attribute("joint")
                .ok_or_else(|| format!("{owner}: <mimic> has no attribute joint"))?
                .to_string(),
            multiplier: optional(m, "multiplier", &owner)?.unwrap_or(1.0),
            offset: optional(m, "offset", &owner)?.unwrap_or(0.0),
        }),
    };
    Ok(Joint {
        name,
        kind,
        parent: link_of("parent")?,
        child: link_of("child")?,
        origin: pose(node, &owner)?,
        axis,
        limit,
        damping,
        friction,
        mimic,
    })
}

/// Parses and checks a URDF document.
pub fn parse(text: &str) -> Result<Robot, String> {
    let doc = roxmltree::Document::parse(text).map_err(|e| format!("malformed XML: {e}"))?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(format!(
            "the root element is <{}>, not <robot>",
            root.tag_name().name()
        ));
    }
    let name = root.attribute("name").unwrap_or("robot").to_string();
    let mut links = Vec::new();
    let mut joints = Vec::new();
    for node in root.children().filter(|c| c.is_element()) {
        match node.tag_name().name() {
            "link" => {
                let owner = named(node);
                let name = node
                    .attribute("name")
                    .ok_or_else(|| "link without a name attribute".to_string())?;
                if links.iter().any(|l: &Link| l.name == name) {
                    return Err(format!("{owner}: declared twice"));
                }
                links.push(Link {
                    name: name.to_string(),
                    inertial: inertial(node, &owner)?,
                    visual: geometry(node, "visual", &owner)?,
                    collision: geometry(node, "collision", &owner)?,
                });
            }
            "joint" => {
                let j = joint(node)?;
                if joints.iter().any(|k: &Joint| k.name == j.name) {
                    return Err(format!("joint '{}': declared twice", j.name));
                }
                joints.push(j);
            }
            _ => {}
        }
    }
    check_tree(&links, &joints)?;
    Ok(Robot {
        name,
        links,
        joints,
    })
}

/// One root, each other link the child of exactly one joint, every link reached from the
/// root (so no cycle).
fn check_tree(links: &[Link], joints: &[Joint]) -> Result<(), String> {
    if links.is_empty() {
        return Err("the robot has no <link>".into());
    }
    let known = |n: &str| links.iter().any(|l| l.name == n);
    for j in joints {
        for (what, l) in [("parent", &j.parent), ("child", &j.child)] {
            if !known(l) {
                return Err(format!(
                    "joint '{}': {what} link '{l}' is not a link of the robot",
                    j.name
                ));
            }
        }
        if let Some(m) = &j.mimic {
            if !joints.iter().any(|k| k.name == m.joint) {
                return Err(format!(
                    "joint '{}': <mimic> joint '{}' is not a joint of the robot",
                    j.name, m.joint
                ));
            }
        }
        if j.parent == j.child {
            return Err(format!(
                "joint '{}': link '{}' is its own parent",
                j.name, j.parent
            ));
        }
    }
    for l in links {
        let parents: Vec<&str> = joints
            .iter()
            .filter(|j| j.child == l.name)
            .map(|j| j.name.as_str())
            .collect();
        if parents.len() > 1 {
            return Err(format!(
                "link '{}': the child of {} joints ({}), a kinematic loop",
                l.name,
                parents.len(),
                parents.join(", ")
            ));
        }
    }
    if let Some(l) = links
        .iter()
        .find(|l| !reaches_root(&l.name, joints, links.len()))
    {
        return Err(format!(
            "link '{}': its joints form a cycle (no path to a root link)",
            l.name
        ));
    }
    let roots: Vec<&str> = links
        .iter()
        .filter(|l| !joints.iter().any(|j| j.child == l.name))
        .map(|l| l.name.as_str())
        .collect();
    if roots.len() != 1 {
        return Err(format!(
            "{} root links ({}): one tree is needed",
            roots.len(),
            roots.join(", ")
        ));
    }
    Ok(())
}

fn reaches_root(link: &str, joints: &[Joint], n: usize) -> bool {
    let mut at = link;
    for _ in 0..=n {
        match joints.iter().find(|j| j.child == at) {
            None => return true,
            Some(j) => at = &j.parent,
        }
    }
    false
}
