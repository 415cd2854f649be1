//! The discrete-time algebraic Riccati equation (DARE)
//!
//! ```text
//! X = AᵀXA − AᵀXB (R + BᵀXB)⁻¹ BᵀXA + Q,    K = (R + BᵀXB)⁻¹ BᵀXA
//! ```
//!
//! solved for its stabilising solution X = Xᵀ ⪰ 0 (all |eig(A − BK)| < 1) by the
//! structure-preserving doubling algorithm (SDA) of Chu, Fan & Lin 2005 ("A
//! structure-preserving doubling algorithm for continuous-time algebraic Riccati
//! equations", Linear Algebra Appl. 396; the discrete form and its convergence proof
//! in Lin & Xu 2006, SIAM J. Matrix Anal. Appl. 28(1), eq. (1.5)): with G = B R⁻¹ Bᵀ,
//!
//! ```text
//! A₀ = A, G₀ = G, H₀ = Q,  W_k = I + G_k H_k,
//! A_{k+1} = A_k W_k⁻¹ A_k,  G_{k+1} = G_k + A_k W_k⁻¹ G_k A_kᵀ,  H_{k+1} = H_k + A_kᵀ H_k W_k⁻¹ A_k,
//! ```
//!
//! H_k → X quadratically (the error falls like ρ(A − BK)^{2^k}); it needs no ordered
//! Schur form and no inverse of A (a ZOH model's A is invertible anyway, a DARE's in
//! general is not). Newton–Hewer steps (Hewer 1971, IEEE TAC 16(4)) then refine X
//! while they reduce the residual: ΔX − A_cᵀ ΔX A_c = 𝓡(X), A_c = A − B K(X).
//!
//! The checks are those of [`crate::care`], in discrete time: sizes, finite entries,
//! R symmetric positive definite, Q symmetric positive semidefinite, (A, B)
//! stabilisable and (Q, A) detectable by the PBH test at the eigenvalues of A with
//! |λ| ≥ 1; after solving, X symmetric positive semidefinite, A − BK Schur stable and
//! the relative residual reported.

use crate::care::{
    detectability_defect_at, fmt_eig, min_eig_and_norm, stabilisability_defect_at, symmetric_part,
    MAX_RESIDUAL,
};
use crate::error::{ControlError, Result};
use nalgebra::{Complex, DMatrix, DVector};

/// Most doubling iterations (quadratic convergence: a closed-loop spectral radius of
/// 1 − 1e-12 still converges in about 45).
pub const MAX_ITERATIONS: usize = 100;

/// Modes with |λ| ≥ 1 − [`UNIT_CIRCLE_TOL`] count as not asymptotically stable in the
/// PBH tests (a mode on the unit circle, e^{0·dt} = 1, must be controllable).
pub const UNIT_CIRCLE_TOL: f64 = 1e-10;

/// The stabilising solution of the DARE with its diagnostics.
#[derive(Debug, Clone)]
pub struct DareSolution {
    /// X = Xᵀ ⪰ 0.
    pub x: DMatrix<f64>,
    /// K = (R + BᵀXB)⁻¹ BᵀXA.
    pub k: DMatrix<f64>,
    /// Relative residual ‖𝓡(X)‖_F / (‖AᵀXA‖_F + ‖AᵀXB(R + BᵀXB)⁻¹BᵀXA‖_F + ‖Q‖_F + ‖X‖_F),
    /// 𝓡(X) = AᵀXA − AᵀXB(R + BᵀXB)⁻¹BᵀXA + Q − X: the error relative to the terms.
    pub residual: f64,
    /// Doubling iterations used.
    pub iterations: usize,
    /// Newton–Hewer refinement steps that were kept.
    pub refinements: usize,
    /// Eigenvalues of the closed loop A − BK (all with |λ| < 1).
    pub closed_loop: Vec<Complex<f64>>,
}

/// Eigenvalues of A, with those within 1e-8·max(1, ‖A‖_F) of 0 or 1 set to exactly 0 or
/// 1 (a repeated eigenvalue at 1 — the ZOH image of the zero eigenvalues of mechanics —
/// comes out of the QR algorithm scattered by about √ε; the PBH test must be made at the
/// exact eigenvalue).
pub fn eigenvalues(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let scale = a.norm().max(1.0);
    a.clone()
        .complex_eigenvalues()
        .iter()
        .map(|&l| {
            for c in [0.0, 1.0] {
                if (l - c).norm() <= 1e-8 * scale {
                    return Complex::new(c, 0.0);
                }
            }
            l
        })
        .collect()
}

/// The distinct eigenvalues of A with |λ| ≥ 1 (up to [`UNIT_CIRCLE_TOL`]).
pub fn unstable_modes(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let mut out: Vec<Complex<f64>> = Vec::new();
    for l in eigenvalues(a) {
        if l.norm() >= 1.0 - UNIT_CIRCLE_TOL && !out.iter().any(|o| (o - l).norm() == 0.0) {
            out.push(l);
        }
    }
    out
}

/// Discrete PBH test: the first eigenvalue λ of A with |λ| ≥ 1 where
/// rank [A − λI, B] < n (an uncontrollable mode that is not stable).
pub fn stabilisability_defect(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Option<Complex<f64>> {
    stabilisability_defect_at(a, b, &unstable_modes(a))
}

/// Discrete PBH test: the first eigenvalue λ of A with |λ| ≥ 1 where
/// rank [A − λI; C] < n (C may be Q or a measurement matrix).
pub fn detectability_defect(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<Complex<f64>> {
    detectability_defect_at(a, c, &unstable_modes(a))
}

fn check(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<()> {
    let (q, _) = crate::care::check_weights(a, b, q, r)?;
    if let Some(l) = stabilisability_defect(a, b) {
        return Err(ControlError::Invalid(format!(
            "(A, B) is not stabilisable: the mode at λ = {} (|λ| = {:.6} ≥ 1) is not controllable",
            fmt_eig(l),
            l.norm()
        )));
    }
    if let Some(l) = detectability_defect(a, &q) {
        return Err(ControlError::Invalid(format!(
            "(Q, A) is not detectable: the mode at λ = {} (|λ| = {:.6} ≥ 1) is not weighted by Q",
            fmt_eig(l),
            l.norm()
        )));
    }
    Ok(())
}

/// The gain K = (R + BᵀXB)⁻¹ BᵀXA, with the Cholesky factor of R + BᵀXB.
fn gain(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> Option<DMatrix<f64>> {
    let btx = b.transpose() * x;
    let s = symmetric_part(&(r + &btx * b));
    let k = s.cholesky()?.solve(&(btx * a));
    k.iter().all(|v| v.is_finite()).then_some(k)
}

/// The relative residual of X (see [`DareSolution::residual`]) and the residual matrix.
pub fn residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> (f64, DMatrix<f64>) {
    let atxa = a.transpose() * x * a;
    let Some(k) = gain(a, b, r, x) else {
        return (f64::NAN, x.clone());
    };
    // AᵀXB (R + BᵀXB)⁻¹ BᵀXA = (BᵀXA)ᵀ K.
    let corr = (b.transpose() * x * a).transpose() * k;
    let res = &atxa - &corr + q - x;
    let scale = atxa.norm() + corr.norm() + q.norm() + x.norm();
    (res.norm() / scale.max(f64::MIN_POSITIVE), res)
}

/// Solves the Stein equation Y − FᵀYF = C by its Kronecker form (small n only).
fn stein(f: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = f.nrows();
    // vec(FᵀYF) = (Fᵀ ⊗ Fᵀ) vec Y.
    let ft = f.transpose();
    let k = DMatrix::<f64>::identity(n * n, n * n) - ft.kronecker(&ft);
    let y = k.lu().solve(&DVector::from_column_slice(c.as_slice()))?;
    let y = DMatrix::from_column_slice(n, n, y.as_slice());
    y.iter().all(|v| v.is_finite()).then(|| symmetric_part(&y))
}

/// The doubling iteration (see the module documentation); returns H_k ≈ X and k.
fn doubling(a: &DMatrix<f64>, g: DMatrix<f64>, q: DMatrix<f64>) -> Result<(DMatrix<f64>, usize)> {
    let n = a.nrows();
    let eye = DMatrix::<f64>::identity(n, n);
    let (mut ak, mut gk, mut hk) = (a.clone(), g, q);
    let mut last = f64::INFINITY;
    for k in 1..=MAX_ITERATIONS {
        let w = (&eye + &gk * &hk).lu();
        let (Some(wa), Some(wg)) = (w.solve(&ak), w.solve(&gk)) else {
            return Err(ControlError::Numerical(
                "the doubling iteration met a singular I + G H: no stabilising solution".into(),
            ));
        };
        let h_next = symmetric_part(&(&hk + ak.transpose() * &hk * &wa));
        let g_next = symmetric_part(&(&gk + &ak * wg * ak.transpose()));
        let a_next = &ak * &wa;
        if !(h_next.iter().chain(g_next.iter()).chain(a_next.iter())).all(|v| v.is_finite()) {
            return Err(ControlError::Numerical(
                "the doubling iteration diverged (a mode on the unit circle?): no stabilising \
                 solution"
                    .into(),
            ));
        }
        let change = (&h_next - &hk).norm() / h_next.norm().max(f64::MIN_POSITIVE);
        (ak, gk, hk) = (a_next, g_next, h_next);
        // Quadratic convergence: stop at round-off, or when the change stops falling
        // once it is small.
        if change <= 1e-15 || (change < 1e-9 && change >= last) {
            return Ok((hk, k));
        }
        last = change;
    }
    Err(ControlError::Numerical(format!(
        "the doubling iteration did not converge in {MAX_ITERATIONS} iterations \
         (last relative change {last:.3e})"
    )))
}

/// Solves X = AᵀXA − AᵀXB(R + BᵀXB)⁻¹BᵀXA + Q for the stabilising solution, after
/// checking the data (see the module documentation).
pub fn solve_dare(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DareSolution> {
    check(a, b, q, r)?;
    let (q, r) = (symmetric_part(q), symmetric_part(r));
    let n = a.nrows();
    let chol = r
        .clone()
        .cholesky()
        .ok_or_else(|| ControlError::Invalid("R is not positive definite".into()))?;
    let g = symmetric_part(&(b * chol.solve(&b.transpose())));
    let (x, iterations) = doubling(a, g, q.clone())?;
    let mut x = x;
    let (mut res, mut rmat) = residual(a, b, &q, &r, &x);
    let mut refinements = 0;
    if n <= 40 {
        for _ in 0..10 {
            if res <= 1e-16 {
                break;
            }
            let Some(k) = gain(a, b, &r, &x) else { break };
            let Some(dx) = stein(&(a - b * k), &rmat) else {
                break;
            };
            let x_new = symmetric_part(&(&x + dx));
            let (res_new, rmat_new) = residual(a, b, &q, &r, &x_new);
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
    let k = gain(a, b, &r, &x)
        .ok_or_else(|| ControlError::Numerical("the gain K is not finite".into()))?;
    let closed_loop: Vec<Complex<f64>> =
        (a - b * &k).complex_eigenvalues().iter().copied().collect();
    if let Some(l) = closed_loop
        .iter()
        .find(|l| l.re.is_nan() || l.norm() >= 1.0)
    {
        return Err(ControlError::Numerical(format!(
            "the Riccati solution is not stabilising: A − BK has λ = {} (|λ| = {:.6})",
            fmt_eig(*l),
            l.norm()
        )));
    }
    Ok(DareSolution {
        x,
        k,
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
    fn scalar_dare_matches_closed_form() {
        // x⁺ = a x + b u: X = q + a²X − a²b²X²/(r + b²X), the positive root of
        // b²X² + (r − a²r − q b²)X − q r = 0.
        let (a, b, q, r): (f64, f64, f64, f64) = (1.5, 0.5, 2.0, 0.3);
        let (qa, qb, qc) = (b * b, r - a * a * r - q * b * b, -q * r);
        let x = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let s = solve_dare(&m(a), &m(b), &m(q), &m(r)).unwrap();
        assert!((s.x[(0, 0)] - x).abs() < 1e-13 * x, "{} vs {x}", s.x);
        assert!((s.k[(0, 0)] - b * x * a / (r + b * b * x)).abs() < 1e-13);
        assert!(s.closed_loop[0].norm() < 1.0);
    }

    #[test]
    fn double_integrator_residual_is_round_off() {
        let dt = 0.01;
        let a = DMatrix::from_row_slice(2, 2, &[1.0, dt, 0.0, 1.0]);
        let b = DMatrix::from_row_slice(2, 1, &[dt * dt / 2.0, dt]);
        let s = solve_dare(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap();
        assert!(s.residual < 1e-14, "{}", s.residual);
        let (res, _) = residual(
            &a,
            &b,
            &DMatrix::identity(2, 2),
            &DMatrix::identity(1, 1),
            &s.x,
        );
        assert!((res - s.residual).abs() < 1e-16);
        assert!(s.closed_loop.iter().all(|l| l.norm() < 1.0));
        // The same with a random-looking 4-state, 2-input system, unstable.
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                1.2, 0.3, -0.1, 0.0, 0.0, 0.9, 0.4, 0.2, 0.1, 0.0, 1.05, -0.3, 0.0, 0.2, 0.0, 0.7,
            ],
        );
        let b = DMatrix::from_row_slice(4, 2, &[1.0, 0.0, 0.0, 0.5, 0.3, 0.0, 0.0, 1.0]);
        let q = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 0.0, 2.0, 0.5]));
        let s = solve_dare(&a, &b, &q, &DMatrix::identity(2, 2)).unwrap();
        assert!(s.residual < 1e-14, "{}", s.residual);
    }

    #[test]
    fn rejects_uncontrollable_unstable_mode_naming_it() {
        let a = DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 0.5]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let e = solve_dare(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap_err();
        assert!(e.to_string().contains("not stabilisable"), "{e}");
        assert!(e.to_string().contains("λ = 2.000000"), "{e}");
        assert!(e.is_user_error());
        // A mode on the unit circle (a Jordan block at 1) that B cannot reach.
        let a = DMatrix::from_row_slice(3, 3, &[1.0, 0.01, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.5]);
        let b = DMatrix::from_row_slice(3, 1, &[0.0, 0.0, 1.0]);
        let e = solve_dare(&a, &b, &DMatrix::identity(3, 3), &DMatrix::identity(1, 1)).unwrap_err();
        assert!(e.to_string().contains("λ = 1.000000"), "{e}");
    }

    #[test]
    fn uncontrollable_stable_mode_is_fine_and_bad_data_is_refused() {
        let a = DMatrix::from_row_slice(2, 2, &[0.5, 0.0, 0.0, 1.5]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let s = solve_dare(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap();
        assert!(s.closed_loop.iter().all(|l| l.norm() < 1.0));
        let q = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]);
        let e = solve_dare(&a, &b, &q, &DMatrix::identity(1, 1)).unwrap_err();
        assert!(e.to_string().contains("not detectable"), "{e}");
        let e = solve_dare(
            &a,
            &b,
            &DMatrix::identity(2, 2),
            &DMatrix::from_element(1, 1, -1.0),
        )
        .unwrap_err();
        assert!(e.to_string().contains("R is not positive definite"), "{e}");
        let q = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        let e = solve_dare(&a, &b, &q, &DMatrix::identity(1, 1)).unwrap_err();
        assert!(
            e.to_string().contains("Q is not positive semidefinite"),
            "{e}"
        );
        let e = solve_dare(&a, &b, &DMatrix::identity(3, 3), &DMatrix::identity(1, 1)).unwrap_err();
        assert!(e.to_string().contains("Q must be 2×2"), "{e}");
    }
}
