//! The contact forces of the rolling discs (feature `std`): the generated contact problem
//! ([`ContactProblem`], from each model's `contact_problem` tape) and its solution
//! ([`solve`]) into the ground's force on each disc ([`WheelForce`]).
//!
//! The derivation (`derive/twbr_derive/contact_forces.py`) lifts the model by six
//! coordinates ξ of a rigid motion of the whole system and gives, along ξ = 0, the
//! residual R_a of Lagrange's equations (13) of the lifted system and the matrix G whose
//! columns are, per disc i, the generalized forces of a unit normal force (e_z), a unit
//! longitudinal force (the heading f_i), a unit lateral force (l_i = e_z × f_i) at the
//! disc's contact point and a unit moment about its axle: R_a = G·F, F = (N, L, T, M)
//! per disc. Rows 0…NQ−1 are the coordinates, rows NQ…NQ+5 the Newton–Euler equations
//! of the whole system (force; moment about the first disc's contact point).
//!
//! [`solve`] takes, in this order:
//!
//! 1. the Newton–Euler rows exactly (minimum-norm least squares): Newton's law for the
//!    whole robot holds to rounding;
//! 2. among those solutions, the one closest to the coordinate rows (least squares): they
//!    say which disc carries what. They are consistent up to the model's dissipative
//!    forces ∂D/∂q̇ that act on a wheel's angle, which no wrench of the ground reproduces
//!    (Hominid's rolling friction F·R_w is such a torque); the ground's moment M about the
//!    axle takes the rolling-friction part of the moment balance;
//! 3. what is still free is statically indeterminate (two discs on one rigid axle share
//!    one lateral force): the rule is **equal friction use**, the solution that minimises
//!    Σ_i (L_i² + T_i²)/N_i, i.e. the indeterminate tangential force split in proportion
//!    to the normal loads; when a normal load is ≤ 0 the minimum-norm split (equal
//!    halves). The free directions are found numerically (the null space of the stacked
//!    columns, singular values below 1e-9 of the largest), not by model.

use crate::model::ModelError;
use nalgebra::{DMatrix, DVector};
use std::vec::Vec;

/// Singular values below this fraction of the largest span a null space.
const RANK_TOLERANCE: f64 = 1e-9;
/// The Newton–Euler rows must be met to this fraction of their size.
const NEWTON_TOLERANCE: f64 = 1e-8;

/// The ground's force on one rolling disc at its contact point, in newtons, and its
/// moment about the disc's axle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelForce {
    /// The body declared as the rolling disc, e.g. `wheel_l`.
    pub name: &'static str,
    /// Vertical, positive when the ground pushes up.
    pub normal: f64,
    /// Horizontal along the disc's heading f, positive forward.
    pub longitudinal: f64,
    /// Horizontal along l = e_z × f (the axle, towards the disc's left), positive left.
    pub lateral: f64,
    /// The ground's moment about the disc's axle (rolling resistance), N·m.
    pub moment: f64,
}

impl WheelForce {
    /// The friction use √(L² + T²)/N (∞ when N ≤ 0 and the tangential force is not 0).
    pub fn friction_use(&self) -> f64 {
        let tangential = self.longitudinal.hypot(self.lateral);
        if self.normal > 0.0 {
            tangential / self.normal
        } else if tangential == 0.0 {
            0.0
        } else {
            f64::INFINITY
        }
    }
}

/// Why a model gives no contact forces.
#[derive(Debug, Clone, PartialEq)]
pub enum ContactError {
    /// The model declares no rolling disc.
    NoDiscs,
    /// The model has rolling discs but no contact forces, for this reason (e.g. a typed A
    /// that disagrees with its discs).
    Refused(&'static str),
    /// The model could not be evaluated (wrong lengths, singular mass matrix).
    Model(ModelError),
    /// The solve failed: a number is not finite or the Newton–Euler rows are not met.
    Numerical(std::string::String),
}

impl core::fmt::Display for ContactError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ContactError::NoDiscs => write!(f, "the model declares no rolling disc"),
            ContactError::Refused(reason) => write!(f, "no contact forces: {reason}"),
            ContactError::Model(e) => write!(f, "{e}"),
            ContactError::Numerical(what) => write!(f, "contact forces: {what}"),
        }
    }
}

impl std::error::Error for ContactError {}

impl From<ModelError> for ContactError {
    fn from(e: ModelError) -> Self {
        ContactError::Model(e)
    }
}

/// G and R_a of the module doc at one point: `jt` (NQ + 6) × 4·discs, `residual` NQ + 6.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactProblem {
    /// The number of coordinates: rows NQ… are the Newton–Euler rows.
    pub nq: usize,
    /// G: per disc the columns of N, L, T and M.
    pub jt: DMatrix<f64>,
    /// R_a.
    pub residual: DVector<f64>,
}

impl ContactProblem {
    /// From the generated tape's outputs (column-major `jt`, `residual`).
    pub fn new(nq: usize, jt: &[f64], residual: &[f64]) -> Self {
        let rows = residual.len();
        ContactProblem {
            nq,
            jt: DMatrix::from_column_slice(rows, jt.len() / rows.max(1), jt),
            residual: DVector::from_column_slice(residual),
        }
    }
}

/// The contact problem of a statically sized model, for [`crate::Erased`]'s
/// [`crate::DynModel::contact_forces`]; every generated `Model` implements it.
pub trait Contact<const NQ: usize, const NK: usize, const NU: usize, const NP: usize> {
    /// The rolling discs, in body order.
    const WHEELS: &'static [&'static str];
    /// Why the model has no contact forces although it has rolling discs.
    const REFUSED: Option<&'static str>;
    /// G and R_a at (q, q̇r, q̈r, u, p); `None` without the tape.
    fn contact_problem(
        q: &nalgebra::SVector<f64, NQ>,
        qr_dot: &nalgebra::SVector<f64, NK>,
        qr_ddot: &nalgebra::SVector<f64, NK>,
        u: &nalgebra::SVector<f64, NU>,
        p: &nalgebra::SVector<f64, NP>,
    ) -> Option<ContactProblem>;
}

/// The minimum-norm least-squares solution of a·x = b and an orthonormal basis of the
/// null space of a (columns), by SVD (a is padded with zero rows when it is wide).
fn least_squares(a: &DMatrix<f64>, b: &DVector<f64>) -> (DVector<f64>, DMatrix<f64>) {
    let (rows, cols) = a.shape();
    if cols == 0 {
        return (DVector::zeros(0), DMatrix::zeros(0, 0));
    }
    let n = rows.max(cols);
    let mut padded = DMatrix::zeros(n, cols);
    padded.view_mut((0, 0), (rows, cols)).copy_from(a);
    let mut rhs = DVector::zeros(n);
    rhs.rows_mut(0, rows).copy_from(b);
    let svd = padded.svd(true, true);
    let (u, v_t) = (
        svd.u.as_ref().expect("u was asked for"),
        svd.v_t.as_ref().expect("v_t was asked for"),
    );
    let largest = svd.singular_values.iter().copied().fold(0.0, f64::max);
    let mut x = DVector::zeros(cols);
    let mut null = Vec::new();
    for (k, s) in svd.singular_values.iter().enumerate() {
        let v = v_t.row(k).transpose();
        if *s > RANK_TOLERANCE * largest && *s > 0.0 {
            x += &v * (u.column(k).dot(&rhs) / s);
        } else {
            null.push(v);
        }
    }
    let basis = if null.is_empty() {
        DMatrix::zeros(cols, 0)
    } else {
        DMatrix::from_columns(&null)
    };
    (x, basis)
}

/// The forces of the ground on the discs from the contact problem (see the module doc for
/// the three steps and the rule for the indeterminate part).
pub fn solve(
    problem: &ContactProblem,
    wheels: &'static [&'static str],
) -> Result<Vec<WheelForce>, ContactError> {
    let (g, r, nq) = (&problem.jt, &problem.residual, problem.nq);
    let (rows, cols) = g.shape();
    if cols != 4 * wheels.len() || r.len() != rows || rows < nq + 6 {
        return Err(ContactError::Numerical(format!(
            "the contact problem is {rows}×{cols} for {} discs and {nq} coordinates",
            wheels.len()
        )));
    }
    if !g.iter().chain(r.iter()).all(|v| v.is_finite()) {
        return Err(ContactError::Numerical(
            "the contact problem is not finite at this state".into(),
        ));
    }
    let (gq, rq) = (g.rows(0, nq).into_owned(), r.rows(0, nq).into_owned());
    let (ge, re) = (g.rows(nq, 6).into_owned(), r.rows(nq, 6).into_owned());
    // 1. The Newton–Euler rows, exactly.
    let (mut x, mut free) = least_squares(&ge, &re);
    // 2. The coordinate rows, over what step 1 leaves free.
    if free.ncols() > 0 {
        let (z, still) = least_squares(&(&gq * &free), &(&rq - &gq * &x));
        x += &free * z;
        free = &free * still;
    }
    // 3. Equal friction use in the statically indeterminate directions.
    if free.ncols() > 0 {
        let normals: Vec<f64> = (0..wheels.len()).map(|i| x[4 * i]).collect();
        let loaded = normals.iter().all(|n| *n > 0.0);
        let mean = normals.iter().sum::<f64>() / normals.len() as f64;
        let weight = |c: usize| match (loaded, c % 4) {
            (true, 1 | 2) => (mean / normals[c / 4]).sqrt(),
            _ => 1.0,
        };
        let w = DMatrix::from_fn(cols, cols, |i, j| if i == j { weight(i) } else { 0.0 });
        let (z, _) = least_squares(&(&w * &free), &(-(&w * &x)));
        x += &free * z;
    }
    let miss = (&ge * &x - &re).norm();
    let scale = re.norm().max(f64::MIN_POSITIVE);
    if !x.iter().all(|v| v.is_finite()) || miss > NEWTON_TOLERANCE * scale {
        return Err(ContactError::Numerical(format!(
            "the forces miss the Newton–Euler equations by {:.3e} of their size",
            miss / scale
        )));
    }
    Ok(wheels
        .iter()
        .enumerate()
        .map(|(i, name)| WheelForce {
            name,
            normal: x[4 * i],
            longitudinal: x[4 * i + 1],
            lateral: x[4 * i + 2],
            moment: x[4 * i + 3],
        })
        .collect())
}
