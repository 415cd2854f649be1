//! The bodies of a model, for drawing: how each is drawn ([`BodyInfo`], a static per
//! generated model, `BODIES`) and where it is ([`BodyFrames`], from each model's
//! `body_poses(q, p)`; [`BodyPoses`] behind [`crate::DynModel::body_poses`]). Drawing
//! only: nothing here enters the equations.

use nalgebra::SMatrix;

/// How a body is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DrawnAs {
    /// A rolling disc (`mdl.rolling_disc`): its radius, axle along body-frame `axis`.
    Disc,
    /// A declared box: sides along the body-frame x, y, z.
    Box,
    /// A declared cylinder: radius and length, along the body-frame `axis`.
    Cylinder,
    /// A declared sphere: its radius.
    Sphere,
    /// Nothing declared: the uniform box of the body's mass and principal inertias.
    Inertia,
}

/// A body's name and drawing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BodyInfo {
    /// The body's name in the model file, e.g. `wheel_l`.
    pub name: &'static str,
    /// How it is drawn.
    pub drawn_as: DrawnAs,
    /// The body-frame axis (0 = x, 1 = y, 2 = z) of a disc's axle or a cylinder; 2
    /// otherwise.
    pub axis: usize,
    /// `#rrggbb` when the model file gives one.
    pub colour: Option<&'static str>,
}

/// The output of a model's `body_poses(q, p)`: per body (columns in the order of
/// `BODIES`) its centroid, orientation, mass and inertias and shape dims; per rolling disc
/// (in body order) its contact point with the ground. `NR` is 3·NB.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyFrames<const NB: usize, const NR: usize, const ND: usize> {
    /// Column j: the centroid r of body j in {OXYZ}.
    pub positions: SMatrix<f64, 3, NB>,
    /// Columns 3j…3j+2: the rotation R of body j (body frame → {OXYZ}), the product of
    /// its chain of elementary rotations.
    pub rotations: SMatrix<f64, 3, NR>,
    /// Column i: the contact point of rolling disc i.
    pub contacts: SMatrix<f64, 3, ND>,
    /// Column j: (m, Jxx, Jyy, Jzz) of body j.
    pub inertias: SMatrix<f64, 4, NB>,
    /// Column j: a disc's radius, a declared shape's dims (zero-padded), else zeros.
    pub dims: SMatrix<f64, 3, NB>,
}

/// One body's pose and size.
#[cfg(feature = "std")]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyPose {
    /// The centroid in {OXYZ}.
    pub position: [f64; 3],
    /// The rotation, row-major: `rotation[i][k]`, body frame → {OXYZ}.
    pub rotation: [[f64; 3]; 3],
    /// Mass.
    pub mass: f64,
    /// Principal inertias Jxx, Jyy, Jzz.
    pub inertia: [f64; 3],
    /// A disc's radius or a declared shape's dims (see [`BodyFrames::dims`]).
    pub dims: [f64; 3],
}

/// Every body's pose at one state, and the contact points of the rolling discs.
#[cfg(feature = "std")]
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BodyPoses {
    /// In the order of [`crate::DynModel::bodies`].
    pub bodies: std::vec::Vec<BodyPose>,
    /// In the order of the discs among the bodies.
    pub contacts: std::vec::Vec<[f64; 3]>,
}

#[cfg(feature = "std")]
impl<const NB: usize, const NR: usize, const ND: usize> BodyFrames<NB, NR, ND> {
    /// The same numbers as [`BodyPoses`].
    pub fn to_poses(&self) -> BodyPoses {
        let col = |m: &SMatrix<f64, 3, NB>, j: usize| [m[(0, j)], m[(1, j)], m[(2, j)]];
        let bodies = (0..NB)
            .map(|j| BodyPose {
                position: col(&self.positions, j),
                rotation: core::array::from_fn(|i| {
                    core::array::from_fn(|k| self.rotations[(i, 3 * j + k)])
                }),
                mass: self.inertias[(0, j)],
                inertia: [
                    self.inertias[(1, j)],
                    self.inertias[(2, j)],
                    self.inertias[(3, j)],
                ],
                dims: col(&self.dims, j),
            })
            .collect();
        let contacts = (0..ND)
            .map(|i| {
                [
                    self.contacts[(0, i)],
                    self.contacts[(1, i)],
                    self.contacts[(2, i)],
                ]
            })
            .collect();
        BodyPoses { bodies, contacts }
    }
}

/// The bodies of a statically sized model, for [`crate::Erased`]'s
/// [`crate::DynModel::body_poses`]; every generated `Model` implements it.
#[cfg(feature = "std")]
pub trait Bodies<const NQ: usize, const NP: usize> {
    /// How each body is drawn (the model's `BODIES`).
    const BODIES: &'static [BodyInfo];
    /// The model's `body_poses` at (q, p).
    fn body_poses(q: &nalgebra::SVector<f64, NQ>, p: &nalgebra::SVector<f64, NP>) -> BodyPoses;
}
