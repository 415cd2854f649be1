//! The continuous-time algebraic Riccati equation (CARE)
//!
//! ```text
//! AᵀX + XA − X B R⁻¹ Bᵀ X + Q = 0
//! ```
//!
//! solved for its stabilising solution X = Xᵀ ⪰ 0 by the matrix sign function of the
//! Hamiltonian with determinant scaling (Gardiner & Laub 1986; the method of Drake's
//! `ContinuousAlgebraicRiccatiEquation`), followed by Newton–Kleinman refinement steps
//! while they reduce the residual.
//!
//! Before solving, the problem is checked as a control engineer would: sizes, finite
//! entries, R symmetric positive definite, Q symmetric positive semidefinite, (A, B)
//! stabilisable and (Q, A) detectable (PBH rank tests at the eigenvalues of A with
//! Re λ ≥ 0, relative tolerances). After solving: X symmetric positive semidefinite,
//! A − B R⁻¹ Bᵀ X Hurwitz, and the relative residual reported.

use crate::error::{ControlError, Result};
use nalgebra::{Complex, DMatrix, DVector};

/// Relative tolerance of the symmetry and definiteness checks of Q, R and X.
pub const SYMMETRY_TOL: f64 = 1e-10;
/// Relative tolerance of the PBH rank tests: σ_min([A − λI, B]) ≤ tol·‖[A, B]‖₂ is
/// rank deficient.
pub const RANK_TOL: f64 = 1e-9;
/// Largest relative residual accepted (see [`CareSolution::residual`]); the residual is
/// always reported. Well-conditioned problems come out near 1e-13; on badly scaled ones
/// (expensive control of fast unstable dynamics) scipy's own solution has ~4e-7, so a
/// tighter bound would refuse solutions as good as the reference's.
pub const MAX_RESIDUAL: f64 = 1e-6;
/// Most sign-function iterations.
pub const MAX_ITERATIONS: usize = 100;

/// The stabilising solution of the CARE with its diagnostics.
#[derive(Debug, Clone)]
pub struct CareSolution {
    /// X = Xᵀ ⪰ 0.
    pub x: DMatrix<f64>,
    /// Relative residual ‖AᵀX + XA − XGX + Q‖_F / (‖AᵀX‖_F + ‖XA‖_F + ‖XGX‖_F + ‖Q‖_F),
    /// G = B R⁻¹ Bᵀ: the error relative to the size of the terms that cancel.
    pub residual: f64,
    /// Sign-function iterations used.
    pub iterations: usize,
    /// Newton–Kleinman refinement steps that were kept.
    pub refinements: usize,
    /// Eigenvalues of the closed loop A − G X (all with Re < 0).
    pub closed_loop: Vec<Complex<f64>>,
}

fn fro(m: &DMatrix<f64>) -> f64 {
    m.norm()
}

pub(crate) fn check_finite(name: &str, m: &DMatrix<f64>) -> Result<()> {
    if m.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(ControlError::Invalid(format!(
            "{name} has a non-finite entry"
        )))
    }
}

pub(crate) fn check_symmetric(name: &str, m: &DMatrix<f64>) -> Result<()> {
    let asym = fro(&(m - m.transpose()));
    if asym > SYMMETRY_TOL * fro(m).max(f64::MIN_POSITIVE) {
        return Err(ControlError::Invalid(format!(
            "{name} is not symmetric (‖{name} − {name}ᵀ‖/‖{name}‖ = {:.3e})",
            asym / fro(m)
        )));
    }
    Ok(())
}

pub(crate) fn symmetric_part(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

/// The smallest eigenvalue of a symmetric matrix and its 2-norm.
pub(crate) fn min_eig_and_norm(m: &DMatrix<f64>) -> (f64, f64) {
    let e = m.clone().symmetric_eigenvalues();
    let min = e.iter().copied().fold(f64::INFINITY, f64::min);
    let max_abs = e.iter().map(|v| v.abs()).fold(0.0, f64::max);
    (min, max_abs)
}

/// Eigenvalues of A, with those within 1e-8·‖A‖ of zero set to exactly zero (repeated
/// eigenvalues at zero, common in mechanics, come out of the QR algorithm scattered by
/// about √ε·‖A‖; the PBH test must be made at the exact eigenvalue).
pub fn eigenvalues(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let scale = a.norm().max(f64::MIN_POSITIVE);
    a.clone()
        .complex_eigenvalues()
        .iter()
        .map(|l| {
            if l.norm() <= 1e-8 * scale {
                Complex::new(0.0, 0.0)
            } else {
                *l
            }
        })
        .collect()
}

pub(crate) fn complex(m: &DMatrix<f64>) -> DMatrix<Complex<f64>> {
    m.map(|v| Complex::new(v, 0.0))
}

/// The smallest singular value of an n-row or n-column complex matrix, relative to its
/// 2-norm: the PBH rank measure.
pub(crate) fn rank_gap(m: DMatrix<Complex<f64>>, n: usize) -> f64 {
    let s = m.svd(false, false).singular_values;
    let max = s.iter().copied().fold(0.0, f64::max);
    let min = s.iter().copied().take(n).fold(f64::INFINITY, f64::min);
    if s.len() < n {
        return 0.0;
    }
    if max == 0.0 {
        0.0
    } else {
        min / max
    }
}

fn unstable_modes(eig: &[Complex<f64>]) -> Vec<Complex<f64>> {
    let mut out: Vec<Complex<f64>> = Vec::new();
    for &l in eig {
        if l.re >= 0.0 && !out.iter().any(|o| (o - l).norm() == 0.0) {
            out.push(l);
        }
    }
    out
}

pub(crate) fn fmt_eig(l: Complex<f64>) -> String {
    if l.im == 0.0 {
        format!("{:.6}", l.re)
    } else {
        format!("{:.6}{:+.6}i", l.re, l.im)
    }
}

/// PBH test: (A, B) is stabilisable when rank [A − λI, B] = n at every eigenvalue λ of
/// A with Re λ ≥ 0. Returns the first eigenvalue where it fails.
pub fn stabilisability_defect(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Option<Complex<f64>> {
    stabilisability_defect_at(a, b, &unstable_modes(&eigenvalues(a)))
}

/// PBH test of (A, B) at the given eigenvalues of A: the first λ where
/// rank [A − λI, B] < n (continuous and discrete time differ only in which λ are tested).
pub fn stabilisability_defect_at(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    modes: &[Complex<f64>],
) -> Option<Complex<f64>> {
    let n = a.nrows();
    for &l in modes {
        let mut m = DMatrix::<Complex<f64>>::zeros(n, n + b.ncols());
        m.view_mut((0, 0), (n, n))
            .copy_from(&(complex(a) - DMatrix::identity(n, n) * l));
        m.view_mut((0, n), (n, b.ncols())).copy_from(&complex(b));
        if rank_gap(m, n) <= RANK_TOL {
            return Some(l);
        }
    }
    None
}

/// PBH test: (Q, A) is detectable when rank [A − λI; Q] = n at every eigenvalue λ of A
/// with Re λ ≥ 0 (Q ⪰ 0 has the kernel of Q^½). Returns the first eigenvalue where it
/// fails.
pub fn detectability_defect(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Option<Complex<f64>> {
    detectability_defect_at(a, q, &unstable_modes(&eigenvalues(a)))
}

/// PBH test of (Q, A) at the given eigenvalues of A: the first λ where
/// rank [A − λI; Q] < n.
pub fn detectability_defect_at(
    a: &DMatrix<f64>,
    q: &DMatrix<f64>,
    modes: &[Complex<f64>],
) -> Option<Complex<f64>> {
    let n = a.nrows();
    for &l in modes {
        let mut m = DMatrix::<Complex<f64>>::zeros(n + q.nrows(), n);
        m.view_mut((0, 0), (n, n))
            .copy_from(&(complex(a) - DMatrix::identity(n, n) * l));
        m.view_mut((n, 0), (q.nrows(), n)).copy_from(&complex(q));
        if rank_gap(m, n) <= RANK_TOL {
            return Some(l);
        }
    }
    None
}

/// The relative residual of X (see [`CareSolution::residual`]) and the residual matrix.
pub fn residual(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> (f64, DMatrix<f64>) {
    let atx = a.transpose() * x;
    let xa = x * a;
    let xgx = x * g * x;
    let r = &atx + &xa - &xgx + q;
    let scale = fro(&atx) + fro(&xa) + fro(&xgx) + fro(q);
    (fro(&r) / scale.max(f64::MIN_POSITIVE), r)
}

/// Solves the Lyapunov equation FᵀY + YF = −C by its Kronecker form (small n only).
fn lyapunov(f: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = f.nrows();
    let eye = DMatrix::<f64>::identity(n, n);
    // vec(FᵀY) = (I ⊗ Fᵀ) vec Y, vec(YF) = (Fᵀ ⊗ I) vec Y.
    let k = eye.kronecker(&f.transpose()) + f.transpose().kronecker(&eye);
    let rhs = DVector::from_column_slice((-c).as_slice());
    let y = k.lu().solve(&rhs)?;
    let y = DMatrix::from_column_slice(n, n, y.as_slice());
    y.iter().all(|v| v.is_finite()).then(|| symmetric_part(&y))
}

/// Checks the data shared by the continuous and the discrete Riccati equation: shapes,
/// finite entries, Q and R symmetric, R positive definite, Q positive semidefinite.
/// Returns the symmetric parts of Q and R.
pub(crate) fn check_weights(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let n = a.nrows();
    if n == 0 || a.ncols() != n {
        return Err(ControlError::Invalid(format!(
            "A must be square and non-empty, got {}×{}",
            a.nrows(),
            a.ncols()
        )));
    }
    let m = b.ncols();
    if b.nrows() != n || m == 0 {
        return Err(ControlError::Invalid(format!(
            "B must be {n}×m with m ≥ 1 inputs, got {}×{}",
            b.nrows(),
            b.ncols()
        )));
    }
    if q.shape() != (n, n) {
        return Err(ControlError::Invalid(format!(
            "Q must be {n}×{n}, got {}×{}",
            q.nrows(),
            q.ncols()
        )));
    }
    if r.shape() != (m, m) {
        return Err(ControlError::Invalid(format!(
            "R must be {m}×{m}, got {}×{}",
            r.nrows(),
            r.ncols()
        )));
    }
    for (name, mat) in [("A", a), ("B", b), ("Q", q), ("R", r)] {
        check_finite(name, mat)?;
    }
    check_symmetric("Q", q)?;
    check_symmetric("R", r)?;
    let (q, r) = (symmetric_part(q), symmetric_part(r));
    let (rmin, rnorm) = min_eig_and_norm(&r);
    if rmin.is_nan() || rmin <= m as f64 * f64::EPSILON * rnorm {
        return Err(ControlError::Invalid(format!(
            "R is not positive definite (smallest eigenvalue {rmin:.3e})"
        )));
    }
    let (qmin, qnorm) = min_eig_and_norm(&q);
    if qmin < -SYMMETRY_TOL * qnorm {
        return Err(ControlError::Invalid(format!(
            "Q is not positive semidefinite (smallest eigenvalue {qmin:.3e})"
        )));
    }
    Ok((q, r))
}

/// Checks the data of the CARE; returns G = B R⁻¹ Bᵀ.
fn check(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>> {
    let (q, r) = check_weights(a, b, q, r)?;
    if let Some(l) = stabilisability_defect(a, b) {
        return Err(ControlError::Invalid(format!(
            "(A, B) is not stabilisable: the mode at λ = {} (Re λ ≥ 0) is not controllable",
            fmt_eig(l)
        )));
    }
    if let Some(l) = detectability_defect(a, &q) {
        return Err(ControlError::Invalid(format!(
            "(Q, A) is not detectable: the mode at λ = {} (Re λ ≥ 0) is not weighted by Q",
            fmt_eig(l)
        )));
    }
    let chol = r
        .cholesky()
        .ok_or_else(|| ControlError::Invalid("R is not positive definite".into()))?;
    Ok(symmetric_part(&(b * chol.solve(&b.transpose()))))
}

/// The matrix sign function of H by Newton's iteration with determinant scaling,
/// Z ← (Z/c + c·Z⁻¹)/2 with c = |det Z|^(1/2n). Returns sign(H) and the iterations.
fn matrix_sign(h: DMatrix<f64>) -> Result<(DMatrix<f64>, usize)> {
    let dim = h.nrows() as f64;
    let mut z = h;
    let mut last_change = f64::INFINITY;
    for k in 1..=MAX_ITERATIONS {
        let lu = z.clone().lu();
        let u = lu.u();
        let log_det: f64 = u.diagonal().iter().map(|d| d.abs().ln()).sum();
        let inv = lu.try_inverse().filter(|m| m.iter().all(|v| v.is_finite()));
        let (Some(inv), true) = (inv, log_det.is_finite()) else {
            return Err(ControlError::Numerical(
                "the Hamiltonian matrix has an eigenvalue on the imaginary axis (the sign \
                 iteration met a singular matrix): no stabilising solution"
                    .into(),
            ));
        };
        let c = (log_det / dim).exp();
        let next = (&z / c + inv * c) * 0.5;
        let change = fro(&(&next - &z)) / fro(&next).max(f64::MIN_POSITIVE);
        z = next;
        // Quadratic convergence: stop at round-off, or when the change stops falling
        // once it is small (the iterate then only wanders at round-off).
        if change <= 1e-13 || (change < 1e-8 && change >= last_change) {
            return Ok((z, k));
        }
        last_change = change;
    }
    Err(ControlError::Numerical(format!(
        "the matrix sign iteration did not converge in {MAX_ITERATIONS} iterations \
         (last relative change {last_change:.3e})"
    )))
}

/// Solves AᵀX + XA − X B R⁻¹ Bᵀ X + Q = 0 for the stabilising solution, after checking
/// the data (see the module documentation).
pub fn solve_care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<CareSolution> {
    let g = check(a, b, q, r)?;
    let q = symmetric_part(q);
    let n = a.nrows();
    // Hamiltonian H = [A, −G; −Q, −Aᵀ].
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&(-&g));
    h.view_mut((n, 0), (n, n)).copy_from(&(-&q));
    h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    let (w, iterations) = matrix_sign(h)?;
    // The stable invariant subspace span [I; X] is the kernel of sign(H) + I:
    // [W12; W22 + I] X = −[W11 + I; W21] (least squares).
    let eye = DMatrix::<f64>::identity(n, n);
    let mut lhs = DMatrix::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n))
        .copy_from(&w.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n))
        .copy_from(&(w.view((n, n), (n, n)) + &eye));
    let mut rhs = DMatrix::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n))
        .copy_from(&(w.view((0, 0), (n, n)) + &eye));
    rhs.view_mut((n, 0), (n, n))
        .copy_from(&w.view((n, 0), (n, n)));
    let x = lhs
        .svd(true, true)
        .solve(&(-rhs), f64::EPSILON)
        .map_err(|e| ControlError::Numerical(format!("least squares for X: {e}")))?;
    let mut x = symmetric_part(&x);
    let (mut res, mut rmat) = residual(a, &g, &q, &x);
    // Newton–Kleinman refinement: (A − GX)ᵀ ΔX + ΔX (A − GX) = −R(X), kept while it helps.
    let mut refinements = 0;
    if n <= 40 {
        for _ in 0..10 {
            if res <= 1e-15 {
                break;
            }
            let Some(dx) = lyapunov(&(a - &g * &x), &rmat) else {
                break;
            };
            let x_new = symmetric_part(&(&x + dx));
            let (res_new, rmat_new) = residual(a, &g, &q, &x_new);
            if res_new.is_nan() || res_new >= res {
                break;
            }
            (x, res, rmat) = (x_new, res_new, rmat_new);
            refinements += 1;
        }
    }
    if !x.iter().all(|v| v.is_finite()) || res.is_nan() || res > MAX_RESIDUAL {
        return Err(ControlError::Numerical(format!(
            "the Riccati solution has relative residual {res:.3e} (more than {MAX_RESIDUAL:.0e})"
        )));
    }
    let (xmin, xnorm) = min_eig_and_norm(&x);
    if xmin < -1e-8 * xnorm.max(f64::MIN_POSITIVE) {
        return Err(ControlError::Numerical(format!(
            "the Riccati solution is not positive semidefinite (smallest eigenvalue {xmin:.3e})"
        )));
    }
    let closed_loop: Vec<Complex<f64>> = (a - &g * &x)
        .complex_eigenvalues()
        .iter()
        .copied()
        .collect();
    if let Some(l) = closed_loop.iter().find(|l| l.re.is_nan() || l.re >= 0.0) {
        return Err(ControlError::Numerical(format!(
            "the Riccati solution is not stabilising: A − GX has λ = {}",
            fmt_eig(*l)
        )));
    }
    Ok(CareSolution {
        x,
        residual: res,
        iterations,
        refinements,
        closed_loop,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn double_integrator_matches_closed_form() {
        // ẍ = u, Q = I, R = 1: X = [[√3, 1], [1, √3]].
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let s = solve_care(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap();
        let s3 = 3f64.sqrt();
        let want = DMatrix::from_row_slice(2, 2, &[s3, 1.0, 1.0, s3]);
        assert!((&s.x - want).norm() < 1e-12, "{}", s.x);
        assert!(s.residual < 1e-14);
    }

    #[test]
    fn rejects_uncontrollable_unstable_mode() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let e = solve_care(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap_err();
        assert!(e.to_string().contains("not stabilisable"), "{e}");
        assert!(e.is_user_error());
    }

    #[test]
    fn uncontrollable_stable_mode_is_fine() {
        let a = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, 1.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let s = solve_care(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap();
        assert!(s.closed_loop.iter().all(|l| l.re < 0.0));
    }

    #[test]
    fn rejects_undetectable_and_bad_weights() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        let b = DMatrix::identity(2, 2);
        let q = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 1.0]);
        let e = solve_care(&a, &b, &q, &DMatrix::identity(2, 2)).unwrap_err();
        assert!(e.to_string().contains("not detectable"), "{e}");
        let r = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        let e = solve_care(&a, &b, &DMatrix::identity(2, 2), &r).unwrap_err();
        assert!(e.to_string().contains("R is not positive definite"), "{e}");
        let q = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 0.0, 1.0]);
        let e = solve_care(&a, &b, &q, &DMatrix::identity(2, 2)).unwrap_err();
        assert!(e.to_string().contains("Q is not symmetric"), "{e}");
        let q = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        let e = solve_care(&a, &b, &q, &DMatrix::identity(2, 2)).unwrap_err();
        assert!(
            e.to_string().contains("Q is not positive semidefinite"),
            "{e}"
        );
        let e = solve_care(&a, &b, &DMatrix::identity(3, 3), &DMatrix::identity(2, 2)).unwrap_err();
        assert!(e.to_string().contains("Q must be 2×2"), "{e}");
    }
}
