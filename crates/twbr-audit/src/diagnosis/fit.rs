//! Least-squares fits `derived ≈ Σ cₖ·termₖ` over samples, and reading a
//! fitted coefficient as a simple fraction (½, 2, −1, ¼, ...).

use nalgebra::{DMatrix, DVector};

/// The result of fitting a derived entry by a set of term columns.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// One coefficient per column; `None` for a column that is identically
    /// zero on the samples (the term carries no information there).
    pub coefficients: Vec<Option<f64>>,
    /// Whether all non-zero columns are linearly independent on the samples.
    pub separable: bool,
    /// Largest |derived − fitted| over the samples, relative to `scale`.
    pub relative_residual: f64,
    /// Whether the fit reproduces the derived values to the tolerance.
    pub exact: bool,
    /// The residual derived − fitted at each sample.
    pub residual: Vec<f64>,
}

/// Fits `target ≈ Σ cₖ·columns[k]`. `scale[s]` is the magnitude the residual
/// at sample `s` is measured against; the fit is exact when every residual is
/// within `tol·scale[s]`.
pub fn fit(columns: &[Vec<f64>], target: &[f64], scale: &[f64], tol: f64) -> Fit {
    let n = target.len();
    let scale_max = scale.iter().cloned().fold(0.0, f64::max);
    let live = live_columns(columns, scale);
    let finite = target.iter().all(|x| x.is_finite())
        && live
            .iter()
            .all(|&k| columns[k].iter().all(|x| x.is_finite()));
    if !finite {
        // A term that is undefined at some sample (e.g. a ratio with a zero
        // denominator) cannot be fitted there.
        return no_fit(columns.len(), vec![f64::NAN; n]);
    }
    let mut coefficients = vec![None; columns.len()];
    let mut separable = true;
    let mut residual = target.to_vec();
    if !live.is_empty() && n > 0 {
        let Some(solved) = least_squares(columns, &live, target) else {
            return no_fit(columns.len(), residual);
        };
        separable = solved.separable;
        if let Some((x, r)) = solved.solution {
            for (j, &k) in live.iter().enumerate() {
                coefficients[k] = Some(x[j]);
            }
            residual = r;
        }
    }
    let relative_residual = relative_residual(&residual, scale);
    let exact =
        relative_residual <= tol || (scale_max == 0.0 && residual.iter().all(|r| *r == 0.0));
    Fit {
        coefficients,
        separable,
        relative_residual,
        exact,
        residual,
    }
}

/// The columns that are not identically zero on the samples (relative to
/// `scale`): the terms the fit uses.
fn live_columns(columns: &[Vec<f64>], scale: &[f64]) -> Vec<usize> {
    (0..columns.len())
        .filter(|&k| {
            columns[k]
                .iter()
                .zip(scale)
                .any(|(x, s)| x.abs() > 1e-13 * s.max(1e-300))
        })
        .collect()
}

/// The result when no fit can be made: no coefficients, not separable, an
/// infinite residual.
fn no_fit(columns: usize, residual: Vec<f64>) -> Fit {
    Fit {
        coefficients: vec![None; columns],
        separable: false,
        relative_residual: f64::INFINITY,
        exact: false,
        residual,
    }
}

/// A least-squares solution over the live columns.
struct Solved {
    /// Whether the live columns are linearly independent on the samples.
    separable: bool,
    /// The coefficient of each live column and the residual at each sample,
    /// when the SVD solves.
    solution: Option<(Vec<f64>, Vec<f64>)>,
}

/// Solves `target ≈ Σ cⱼ·columns[live[j]]` by SVD, the columns normalised
/// to unit max-norm; `None` when the SVD does not converge.
fn least_squares(columns: &[Vec<f64>], live: &[usize], target: &[f64]) -> Option<Solved> {
    let n = target.len();
    let norms: Vec<f64> = live
        .iter()
        .map(|&k| columns[k].iter().fold(0.0f64, |m, x| m.max(x.abs())))
        .collect();
    let a = DMatrix::from_fn(n, live.len(), |s, j| columns[live[j]][s] / norms[j]);
    let b = DVector::from_column_slice(target);
    let svd = a.clone().try_svd(true, true, 1e-15, 10_000)?;
    let smax = svd.singular_values.max();
    let eps = 1e-10 * smax;
    let rank = svd.singular_values.iter().filter(|&&x| x > eps).count();
    let solution = svd.solve(&b, eps).ok().map(|x| {
        let c: Vec<f64> = (0..live.len()).map(|j| x[j] / norms[j]).collect();
        let r = b - a * x;
        (c, r.iter().cloned().collect())
    });
    Some(Solved {
        separable: rank == live.len(),
        solution,
    })
}

/// The largest |residual| relative to `scale` (infinite for a non-zero
/// residual at zero scale).
fn relative_residual(residual: &[f64], scale: &[f64]) -> f64 {
    residual
        .iter()
        .zip(scale)
        .map(|(r, s)| {
            if *s > 0.0 {
                r.abs() / s
            } else if r.abs() > 0.0 {
                f64::INFINITY
            } else {
                0.0
            }
        })
        .fold(0.0, f64::max)
}

/// Reads `x` as a simple fraction p/q (q ≤ 16, |p/q| ≤ 64) when it is one to
/// within 1e-6 relative; returns the reduced (p, q).
pub fn simple_fraction(x: f64) -> Option<(i64, i64)> {
    if !x.is_finite() {
        return None;
    }
    for q in 1..=16i64 {
        let p = (x * q as f64).round();
        if p.abs() > 64.0 * q as f64 {
            return None;
        }
        if (x - p / q as f64).abs() <= 1e-6 * x.abs().max(1.0) {
            let p = p as i64;
            let g = gcd(p.unsigned_abs(), q as u64) as i64;
            return Some((p / g.max(1), q / g.max(1)));
        }
    }
    None
}

/// The greatest common divisor (Euclid).
fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// Plain-text form of a coefficient: `1/2`, `-1`, `2`, or `0.7312` when it is
/// no simple fraction.
pub fn coefficient_text(x: f64) -> String {
    match simple_fraction(x) {
        Some((p, 1)) => format!("{p}"),
        Some((p, q)) => format!("{p}/{q}"),
        None => format!("{x:.4}"),
    }
}

/// Whether `x` is 1 to within 1e-6.
pub fn is_one(x: f64) -> bool {
    (x - 1.0).abs() <= 1e-6
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_coefficients_and_fractions() {
        let xs: Vec<f64> = (0..20).map(|i| i as f64 * 0.3 - 2.0).collect();
        let c1: Vec<f64> = xs.iter().map(|x| x.sin()).collect();
        let c2: Vec<f64> = xs.iter().map(|x| x * x).collect();
        let zero = vec![0.0; xs.len()];
        let t: Vec<f64> = xs.iter().map(|x| 0.5 * x.sin() - x * x).collect();
        let scale = vec![1.0; xs.len()];
        let f = fit(&[c1, c2, zero], &t, &scale, 1e-9);
        assert!(f.exact && f.separable);
        assert_eq!(coefficient_text(f.coefficients[0].unwrap()), "1/2");
        assert_eq!(coefficient_text(f.coefficients[1].unwrap()), "-1");
        assert_eq!(f.coefficients[2], None);
    }

    #[test]
    fn detects_inseparable_columns_and_inexact_fits() {
        let xs: Vec<f64> = (0..10).map(|i| i as f64).collect();
        let a: Vec<f64> = xs.clone();
        let b: Vec<f64> = xs.iter().map(|x| 2.0 * x).collect();
        let t: Vec<f64> = xs.iter().map(|x| x * x).collect();
        let f = fit(&[a, b], &t, &[1.0; 10], 1e-9);
        assert!(!f.separable);
        assert!(!f.exact);
    }

    #[test]
    fn fractions() {
        assert_eq!(simple_fraction(0.25), Some((1, 4)));
        assert_eq!(simple_fraction(-2.0), Some((-2, 1)));
        assert_eq!(simple_fraction(std::f64::consts::PI), None);
        assert_eq!(coefficient_text(0.15), "0.1500");
    }
}
