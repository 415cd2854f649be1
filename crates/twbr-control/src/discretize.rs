//! Exact zero-order-hold discretisation of ẋ = A x + B u sampled every dt:
//!
//! ```text
//! x[k+1] = A_d x[k] + B_d u[k],   [[A_d, B_d], [0, I]] = exp([[A, B], [0, 0]]·dt)
//! ```
//!
//! (Van Loan 1978, "Computing integrals involving the matrix exponential", IEEE TAC
//! 23(3), Theorem 1: A_d = e^{A dt}, B_d = ∫₀^dt e^{Aτ} dτ B, with no inverse of A, so
//! singular A — the rigid-body zero eigenvalues of a balancing robot — is fine).
//!
//! The exponential is nalgebra's `Matrix::exp` (nalgebra 0.35, `linalg/exp.rs`), which
//! is the scaling-and-squaring algorithm with Padé approximants of Al-Mohy & Higham
//! 2009 ("A new scaling and squaring algorithm for the matrix exponential", SIAM J.
//! Matrix Anal. Appl. 31(3), Algorithm 3.1): the degree m ∈ {3, 5, 7, 9, 13} is chosen
//! from the bounds θ_m on ‖A^k‖^{1/k} (θ₁₃ = 4.25, the table of Higham 2005), the
//! scaling s from θ₁₃ plus the correction ℓ(A) against overscaling, then
//! r_m(2^{−s}A)^{2^s}. It is a port of the algorithm of `scipy.linalg.expm`, the
//! reference the tests compare with. Before calling it, the entries are checked finite
//! (nalgebra would otherwise solve with a singular denominator and panic).

use crate::care::check_finite;
use crate::error::{ControlError, Result};
use nalgebra::DMatrix;

/// The ZOH-discretised pair (A_d, B_d) of (A, B) at sampling period `dt` > 0.
pub fn zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, dt: f64) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let n = a.nrows();
    if a.ncols() != n || b.nrows() != n {
        return Err(ControlError::Invalid(format!(
            "ZOH: A must be n×n and B n×m, got A {}×{} and B {}×{}",
            a.nrows(),
            a.ncols(),
            b.nrows(),
            b.ncols()
        )));
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(ControlError::Invalid(format!(
            "the sampling period dt = {dt} must be a positive finite number"
        )));
    }
    check_finite("A", a)?;
    check_finite("B", b)?;
    let m = b.ncols();
    let mut aug = DMatrix::<f64>::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * dt));
    aug.view_mut((0, n), (n, m)).copy_from(&(b * dt));
    let e = expm(&aug)?;
    Ok((
        e.view((0, 0), (n, n)).into_owned(),
        e.view((0, n), (n, m)).into_owned(),
    ))
}

/// The matrix exponential e^M (see the module documentation), refused when an entry of
/// M or of the result is not finite.
pub fn expm(m: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    if m.nrows() != m.ncols() {
        return Err(ControlError::Invalid(format!(
            "the matrix exponential needs a square matrix, got {}×{}",
            m.nrows(),
            m.ncols()
        )));
    }
    check_finite("the matrix to exponentiate", m)?;
    if m.nrows() == 0 {
        return Ok(m.clone());
    }
    let e = m.exp();
    if !e.iter().all(|v| v.is_finite()) {
        return Err(ControlError::Numerical(format!(
            "the matrix exponential overflows (‖M‖_F = {:.3e})",
            m.norm()
        )));
    }
    Ok(e)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64) {
        let d = (a - b).norm() / b.norm().max(1.0);
        assert!(d < tol, "relative difference {d:.3e}\n{a}\n{b}");
    }

    #[test]
    fn nilpotent_matrix_is_a_finite_series() {
        // N strictly upper triangular, N³ = 0: e^N = I + N + N²/2.
        let n = DMatrix::from_row_slice(3, 3, &[0.0, 2.0, -3.0, 0.0, 0.0, 5.0, 0.0, 0.0, 0.0]);
        let want = DMatrix::identity(3, 3) + &n + &n * &n * 0.5;
        close(&expm(&n).unwrap(), &want, 1e-15);
        // A large one: scaling and squaring must not lose it.
        let big = &n * 40.0;
        let want = DMatrix::identity(3, 3) + &big + &big * &big * 0.5;
        close(&expm(&big).unwrap(), &want, 1e-14);
    }

    #[test]
    fn rotation_generator_gives_a_rotation() {
        for w in [0.1f64, 1.0, 7.0, 100.0] {
            let m = DMatrix::from_row_slice(2, 2, &[0.0, -w, w, 0.0]);
            let (c, s) = (w.cos(), w.sin());
            let want = DMatrix::from_row_slice(2, 2, &[c, -s, s, c]);
            close(&expm(&m).unwrap(), &want, 1e-13);
        }
    }

    #[test]
    fn diagonalisable_matrix_matches_its_eigen_decomposition() {
        // M = V diag(λ) V⁻¹ with real λ of both signs and a large spread.
        let v = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 0.5, 0.0, 1.0, -1.0, 1.0, 0.0, 3.0]);
        let vi = v.clone().try_inverse().unwrap();
        for scale in [0.01f64, 1.0, 10.0] {
            let l = [-2.0 * scale, 0.5 * scale, 3.0 * scale];
            let diag =
                |v: [f64; 3]| DMatrix::from_diagonal(&nalgebra::DVector::from_vec(v.to_vec()));
            let m = &v * diag(l) * &vi;
            let e = &v * diag(l.map(f64::exp)) * &vi;
            close(&expm(&m).unwrap(), &e, 1e-12);
        }
    }

    #[test]
    fn zoh_of_a_double_integrator() {
        // ẍ = u: A_d = [[1, dt], [0, 1]], B_d = [dt²/2, dt].
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let dt = 0.01;
        let (ad, bd) = zoh(&a, &b, dt).unwrap();
        close(
            &ad,
            &DMatrix::from_row_slice(2, 2, &[1.0, dt, 0.0, 1.0]),
            1e-15,
        );
        close(
            &bd,
            &DMatrix::from_row_slice(2, 1, &[dt * dt / 2.0, dt]),
            1e-15,
        );
        // ẋ = −x + u: A_d = e^{−dt}, B_d = 1 − e^{−dt}.
        let (ad, bd) = zoh(
            &DMatrix::from_element(1, 1, -1.0),
            &DMatrix::from_element(1, 1, 1.0),
            0.3,
        )
        .unwrap();
        assert!((ad[(0, 0)] - (-0.3f64).exp()).abs() < 1e-15);
        assert!((bd[(0, 0)] - (1.0 - (-0.3f64).exp())).abs() < 1e-15);
    }

    #[test]
    fn bad_periods_and_entries_are_refused() {
        let a = DMatrix::identity(2, 2);
        let b = DMatrix::zeros(2, 1);
        for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = zoh(&a, &b, dt).unwrap_err();
            assert!(e.is_user_error() && e.to_string().contains("dt"), "{e}");
        }
        let mut bad = a.clone();
        bad[(0, 1)] = f64::NAN;
        assert!(zoh(&bad, &b, 0.1)
            .unwrap_err()
            .to_string()
            .contains("non-finite"));
        let e = expm(&(DMatrix::identity(2, 2) * 1e6)).unwrap_err();
        assert!(!e.is_user_error(), "{e}");
    }
}
