//! Sensitivity of a designed loop to the model's parameters (`twbr lqr --sensitivity`):
//! the derivative of each closed-loop eigenvalue with respect to each named parameter, with
//! the gain K held at its design, and the largest relative change of each parameter, up or
//! down, that keeps that loop stable.
//!
//! - **Closed loop.** A_cl(p) = A(p) − B(p)·K on the design state (cyclic coordinates
//!   dropped), at the design's operating point, K fixed: the loop the engineer built on the
//!   default parameters, run on a robot whose parameters differ.
//! - **∂A/∂p_j, ∂B/∂p_j.** The q̈r rows: with r = f + SE·u − m·q̈r = 0 (24),
//!   ∂q̈r/∂p_j = m⁻¹·∂r/∂p_j = G_j(x, u), exact from [`DynModel::parameter_jacobian`]; then
//!   ∂A/∂p_j = ∂G_j/∂x and ∂B/∂p_j = ∂G_j/∂u (mixed partials commute), by central
//!   differences of the exact G_j in x and u. The q̇ rows [∂(Sᵀq̇r)/∂q, Sᵀ] (21) by central
//!   differences in p_j of their exact values. The design is never re-run.
//! - **Eigenvalue derivative.** For a simple eigenvalue λ with right and left eigenvectors
//!   v, w (A_cl·v = λv, wᵀA_cl = λwᵀ): ∂λ/∂p = wᵀ(∂A/∂p − ∂B/∂p·K)v / (wᵀv); the
//!   eigenvectors by inverse iteration at λ.
//! - **Stable range.** The smallest relative change δ up (p_j·(1 + δ), δ ≤ 99) and down
//!   (p_j·(1 − δ), δ < 1) at which max Re λ(A_cl) ≥ 0, bracketed by doubling from 1 % and
//!   bisected to 1e-4; `None` when the loop stays stable to the end of the search.

use crate::care::{complex, eigenvalues};
use crate::design::{linearize, OperatingPoint};
use crate::error::{ControlError, Result};
use crate::lqr::LqrDesign;
use nalgebra::{Complex, DMatrix, DVector};
use twbr_model::DynModel;

/// The largest relative increase searched (×100).
pub const UP_LIMIT: f64 = 99.0;
/// The largest relative decrease searched (to 1e-4 of the value).
pub const DOWN_LIMIT: f64 = 0.9999;

/// The sensitivity of a loop to one parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterSensitivity {
    /// Index into the model's parameters.
    pub index: usize,
    /// ∂λ_i/∂p for each closed-loop eigenvalue, in the order of [`Sensitivity::eigenvalues`].
    pub derivatives: Vec<Complex<f64>>,
    /// The largest relative increase that keeps the loop stable (`None`: stable up to ×100).
    pub up: Option<f64>,
    /// The largest relative decrease that keeps the loop stable (`None`: stable down to 0).
    pub down: Option<f64>,
}

/// The loop's eigenvalues and their sensitivities.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensitivity {
    /// Closed-loop eigenvalues of A − B·K at the design parameters.
    pub eigenvalues: Vec<Complex<f64>>,
    /// One entry per parameter asked for.
    pub parameters: Vec<ParameterSensitivity>,
}

/// A_cl = A − B·K on the design state at `p` (the design's point and gain).
fn closed_loop(
    model: &dyn DynModel,
    p: &[f64],
    point: &OperatingPoint,
    design: &LqrDesign,
) -> Result<DMatrix<f64>> {
    let lin = linearize(model, p, point)?;
    let kept = &design.model.kept;
    let a = lin.a.select_rows(kept).select_columns(kept);
    let b = lin.b.select_rows(kept);
    Ok(a - b * &design.k)
}

/// G(x, u) = ∂ẋ/∂p_j for the parameters `which`: the q̈r rows m⁻¹·∂r/∂p (exact); NK × n.
fn g_lower(
    model: &dyn DynModel,
    p: &[f64],
    x: &[f64],
    u: &[f64],
    which: &[usize],
) -> Result<DMatrix<f64>> {
    let (nq, _, _, _) = model.info().sizes();
    let (q, qr) = (&x[..nq], &x[nq..]);
    let (_, qdd) = model.state_derivative(q, qr, u, p)?;
    let dr = model.parameter_jacobian(q, qr, qdd.as_slice(), u, p)?;
    let chol = model
        .mass_matrix(q, p)?
        .cholesky()
        .ok_or(twbr_model::ModelError::SingularMassMatrix)?;
    Ok(chol.solve(&dr.select_columns(which)))
}

/// ∂A_cl/∂p_j on the design state for each j of `which` (see the module doc).
fn closed_loop_derivatives(
    model: &dyn DynModel,
    p: &[f64],
    design: &LqrDesign,
    which: &[usize],
) -> Result<Vec<DMatrix<f64>>> {
    let (nq, nk, nu, _) = model.info().sizes();
    let nx = nq + nk;
    let point = &design.point;
    let x0 = point.x();
    let mut da = vec![DMatrix::zeros(nx, nx); which.len()];
    let mut db = vec![DMatrix::zeros(nx, nu); which.len()];
    let step = |v: f64| f64::EPSILON.cbrt() * v.abs().max(1.0);
    // q̈r rows: ∂G/∂x and ∂G/∂u by central differences of the exact G.
    for i in 0..nx + nu {
        let (mut xp, mut xm) = (x0.clone(), x0.clone());
        let (mut up, mut um) = (point.u.clone(), point.u.clone());
        let h = if i < nx {
            let h = step(x0[i]);
            xp[i] += h;
            xm[i] -= h;
            h
        } else {
            let h = step(point.u[i - nx]);
            up[i - nx] += h;
            um[i - nx] -= h;
            h
        };
        let d =
            (g_lower(model, p, &xp, &up, which)? - g_lower(model, p, &xm, &um, which)?) / (2.0 * h);
        for c in 0..which.len() {
            for r in 0..nk {
                if i < nx {
                    da[c][(nq + r, i)] = d[(r, c)];
                } else {
                    db[c][(nq + r, i - nx)] = d[(r, c)];
                }
            }
        }
    }
    // q̇ rows: central differences in p_j of the exact [∂(Sᵀq̇r)/∂q, Sᵀ].
    for (c, &j) in which.iter().enumerate() {
        let h = f64::EPSILON.cbrt() * p[j].abs().max(1e-3);
        let (mut pp, mut pm) = (p.to_vec(), p.to_vec());
        pp[j] += h;
        pm[j] -= h;
        let ap = linearize(model, &pp, point)?.a;
        let am = linearize(model, &pm, point)?.a;
        let top = (ap.rows(0, nq) - am.rows(0, nq)) / (2.0 * h);
        da[c].rows_mut(0, nq).copy_from(&top);
    }
    let kept = &design.model.kept;
    Ok(da
        .iter()
        .zip(&db)
        .map(|(a, b)| a.select_rows(kept).select_columns(kept) - b.select_rows(kept) * &design.k)
        .collect())
}

/// An eigenvector of `a` for its eigenvalue `l`, by two steps of inverse iteration.
fn eigenvector(a: &DMatrix<Complex<f64>>, l: Complex<f64>) -> Option<DVector<Complex<f64>>> {
    let n = a.nrows();
    let shift = l + Complex::new(1e-10 * (1.0 + l.norm()), 1e-10 * (1.0 + l.norm()));
    let lu = (a - DMatrix::identity(n, n) * shift).lu();
    let mut v = DVector::from_element(n, Complex::new(1.0, 0.3));
    for _ in 0..3 {
        v = lu.solve(&v)?;
        let norm = v.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        v /= Complex::new(norm, 0.0);
    }
    Some(v)
}

fn max_real(a: &DMatrix<f64>) -> f64 {
    eigenvalues(a)
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The smallest relative change in direction `sign` (±1) of parameter j that makes the
/// loop unstable, or `None` within the search range.
fn stable_change(
    model: &dyn DynModel,
    p: &[f64],
    design: &LqrDesign,
    j: usize,
    sign: f64,
) -> Result<Option<f64>> {
    let limit = if sign > 0.0 { UP_LIMIT } else { DOWN_LIMIT };
    let unstable = |d: f64| -> bool {
        let mut q = p.to_vec();
        q[j] = p[j] * (1.0 + sign * d);
        // A parameter the model refuses (a mass matrix no longer definite) ends the range.
        closed_loop(model, &q, &design.point, design).map_or(true, |a| max_real(&a) >= 0.0)
    };
    let (mut lo, mut hi) = (0.0, 0.01f64.min(limit));
    while !unstable(hi) {
        if hi >= limit {
            return Ok(None);
        }
        lo = hi;
        hi = (hi * 2.0).min(limit);
    }
    while hi - lo > 1e-4 * hi.max(1e-2) {
        let mid = 0.5 * (lo + hi);
        if unstable(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(Some(lo))
}

/// The sensitivity of the loop `design` (designed for `model` at `p`) to the parameters
/// `which`. Errors: a closed loop with a repeated (defective) eigenvalue, whose derivative
/// is not defined, is [`ControlError::Numerical`]; a parameter that is zero has no
/// relative change, [`ControlError::Invalid`].
pub fn sensitivity(
    model: &dyn DynModel,
    p: &[f64],
    design: &LqrDesign,
    which: &[usize],
) -> Result<Sensitivity> {
    let info = model.info();
    for &j in which {
        if p[j] == 0.0 {
            return Err(ControlError::Invalid(format!(
                "parameter {} is 0: a relative change of it is not defined",
                info.parameters[j].name
            )));
        }
    }
    let acl = closed_loop(model, p, &design.point, design)?;
    let eig = eigenvalues(&acl);
    let dacl = closed_loop_derivatives(model, p, design, which)?;
    let a = complex(&acl);
    let at = a.transpose();
    let mut derivs = vec![Vec::with_capacity(eig.len()); which.len()];
    for &l in &eig {
        let fail = || {
            ControlError::Numerical(format!(
                "the closed-loop eigenvalue {l} is repeated: its derivative is not defined"
            ))
        };
        let v = eigenvector(&a, l).ok_or_else(fail)?;
        let w = eigenvector(&at, l).ok_or_else(fail)?;
        let wv = w.transpose() * &v;
        if wv[(0, 0)].norm() < 1e-8 {
            return Err(fail());
        }
        for (c, d) in dacl.iter().enumerate() {
            let num = w.transpose() * complex(d) * &v;
            derivs[c].push(num[(0, 0)] / wv[(0, 0)]);
        }
    }
    let mut parameters = Vec::new();
    for (c, &j) in which.iter().enumerate() {
        parameters.push(ParameterSensitivity {
            index: j,
            derivatives: derivs[c].clone(),
            up: stable_change(model, p, design, j, 1.0)?,
            down: stable_change(model, p, design, j, -1.0)?,
        });
    }
    Ok(Sensitivity {
        eigenvalues: eig,
        parameters,
    })
}
