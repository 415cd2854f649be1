//! The Riccati solver against `scipy.linalg.solve_continuous_are` (scipy pinned in
//! derive/requirements-dev.txt) on the same matrices: random stabilisable systems and the
//! design models of every generated robot at its trimmed operating point.
//!
//! The interpreter is `$TWBR_PYTHON` (set by `cargo xtask test`), else the worktree's
//! `derive/.venv/bin/python`.

mod scipy;

use nalgebra::DMatrix;
use scipy::{rows, run_python};
use serde_json::{json, Value};
use twbr_control::care::solve_care;
use twbr_control::{lqr, trim, ControlError};

const SCRIPT: &str = r#"
import json, sys
import numpy as np
from scipy.linalg import solve_continuous_are
out = []
for c in json.load(sys.stdin):
    m = {k: np.array(c[k], dtype=float).reshape(c["shape"][k]) for k in ("a", "b", "q", "r")}
    out.append(solve_continuous_are(m["a"], m["b"], m["q"], m["r"]).tolist())
json.dump(out, sys.stdout)
"#;

fn scipy(cases: &[[DMatrix<f64>; 4]]) -> Vec<DMatrix<f64>> {
    let input: Vec<Value> = cases
        .iter()
        .map(|[a, b, q, r]| {
            json!({"a": rows(a), "b": rows(b), "q": rows(q), "r": rows(r),
                   "shape": {"a": [a.nrows(), a.ncols()], "b": [b.nrows(), b.ncols()],
                             "q": [q.nrows(), q.ncols()], "r": [r.nrows(), r.ncols()]}})
        })
        .collect();
    let v: Vec<Vec<Vec<f64>>> = run_python(SCRIPT, Value::Array(input))
        .into_iter()
        .map(|m| serde_json::from_value(m).unwrap())
        .collect();
    v.iter()
        .map(|m| DMatrix::from_fn(m.len(), m.len(), |i, j| m[i][j]))
        .collect()
}

/// A small deterministic generator (xorshift64*), uniform in [-1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let v = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        v as f64 / (1u64 << 52) as f64 - 1.0
    }
    fn matrix(&mut self, r: usize, c: usize, scale: f64) -> DMatrix<f64> {
        DMatrix::from_fn(r, c, |_, _| scale * self.next())
    }
}

/// How far beyond scipy's own residual our numbers may go. A case is judged against its
/// conditioning, and scipy's relative residual on the same matrices (by the same measure)
/// is that conditioning made a number: a self-check must never reject a correct solution
/// of an ill-conditioned case because an absolute bound was written for small ones.
///
/// - Our residual must be below `max_residual` or below `SCIPY_FACTOR` × scipy's.
/// - Our X must be within `max_diff` of scipy's, or within `SCIPY_FACTOR` × scipy's
///   residual: scipy's X is then itself only that accurate (its forward error is its
///   residual times the case's condition number, which the factor allows up to 100).
/// - Our closed loop A − G·X must be stable: the stabilising solution is the only one, so a
///   small residual and a stable closed loop leave no other solution to agree with.
///
/// Seen: `segmented_twbr_n32`'s design model (n = 68) gives scipy a residual of 1.1e-7 and
/// ours 2.8e-10; the two X differ by 1.2e-7, scipy's residual, not ours.
const SCIPY_FACTOR: f64 = 100.0;

/// Compares each case with scipy by the bounds of [`SCIPY_FACTOR`].
fn compare(label: &str, cases: &[[DMatrix<f64>; 4]], max_residual: f64, max_diff: f64) -> f64 {
    let reference = scipy(cases);
    let (mut worst, mut worst_res, mut worst_scipy_res): (f64, f64, f64) = (0.0, 0.0, 0.0);
    let mut refused = 0;
    for (i, ([a, b, q, r], xs)) in cases.iter().zip(&reference).enumerate() {
        // scipy's own residual by the same measure: the conditioning of the case.
        let g = b * r.clone().try_inverse().unwrap() * b.transpose();
        let scipy_res = twbr_control::care::residual(a, &g, q, xs).0;
        worst_scipy_res = worst_scipy_res.max(scipy_res);
        let sol = match solve_care(a, b, q, r) {
            Ok(sol) => sol,
            // Refusing (a numerical failure) is allowed only where scipy's own solution
            // is no better than the acceptance bound allows: an ill-conditioned case.
            Err(e @ ControlError::Numerical(_)) if scipy_res > 1e-9 => {
                println!("{label} case {i}: refused ({e}); scipy's residual {scipy_res:.3e}");
                refused += 1;
                continue;
            }
            Err(e) => panic!("{label} case {i}: {e} (scipy's residual {scipy_res:.3e})"),
        };
        let diff = (&sol.x - xs).norm() / xs.norm();
        let bound = max_residual.max(SCIPY_FACTOR * scipy_res);
        assert!(
            sol.residual < bound,
            "{label} case {i} (n = {}): residual {:.3e}, bound {bound:.3e} \
             (max of {max_residual:.0e} and {SCIPY_FACTOR} × scipy's {scipy_res:.3e})",
            a.nrows(),
            sol.residual
        );
        let slowest = sol
            .closed_loop
            .iter()
            .map(|l| l.re)
            .fold(f64::MIN, f64::max);
        assert!(
            slowest < 0.0,
            "{label} case {i}: closed loop not stable ({slowest:.3e})"
        );
        let diff_bound = max_diff.max(SCIPY_FACTOR * scipy_res);
        assert!(
            diff < diff_bound,
            "{label} case {i} (n = {}): relative difference {diff:.3e} from scipy; residual \
             {:.3e}, scipy's {scipy_res:.3e}; slowest closed-loop eigenvalue {slowest:.3e}",
            a.nrows(),
            sol.residual
        );
        worst = worst.max(diff);
        worst_res = worst_res.max(sol.residual);
        if sol.residual >= max_residual || diff >= max_diff {
            println!(
                "{label} case {i} (n = {}): residual {:.3e}, difference from scipy \
                 {diff:.3e}, beyond the absolute bounds ({max_residual:.0e}, {max_diff:.0e}) \
                 but within {SCIPY_FACTOR} × scipy's residual {scipy_res:.3e}",
                a.nrows(),
                sol.residual
            );
        }
    }
    println!(
        "{label}: {} cases, largest ‖X − X_scipy‖_F / ‖X_scipy‖_F = {worst:.3e}, \
         largest relative residual {worst_res:.3e} (scipy's: {worst_scipy_res:.3e}), \
         refused as ill-conditioned: {refused}",
        cases.len()
    );
    worst
}

#[test]
fn random_stabilisable_systems_match_scipy() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut cases = Vec::new();
    for k in 0..30 {
        let n = 2 + k % 7;
        let m = 1 + k % 3;
        // Unstable on purpose: eigenvalues of A spread over both half-planes.
        let a = rng.matrix(n, n, 2.0);
        let b = rng.matrix(n, m, 1.0);
        let c = rng.matrix(n, n, 1.0);
        let q = c.transpose() * &c + DMatrix::identity(n, n) * 1e-3;
        let d = rng.matrix(m, m, 1.0);
        let r = d.transpose() * &d + DMatrix::identity(m, m) * 0.1;
        cases.push([a, b, q, r]);
    }
    compare("random", &cases, 1e-12, 1e-9);
    // Badly scaled weights: cheap control (R = 1e-4·I) and heavy state weights.
    let mut scaled = Vec::new();
    for [a, b, q, r] in cases.iter().take(10) {
        scaled.push([a.clone(), b.clone(), q * 1e4, r * 1e-4]);
        scaled.push([a * 10.0, b.clone(), q.clone(), r * 1e2]);
    }
    compare("random, badly scaled", &scaled, 1e-6, 1e-5);
}

#[test]
fn robot_design_models_match_scipy() {
    let mut cases = Vec::new();
    for model in twbr_model::MODELS.iter().copied() {
        if model.info().inputs.is_empty() {
            continue;
        }
        let p = model.info().default_params();
        let spec = trim::TrimSpec::defaults(model, &p).unwrap();
        let t = trim::trim(model, &p, &spec, Default::default()).unwrap();
        let d = lqr::design(model, &p, &t.point, &Default::default(), &[]).unwrap();
        cases.push([
            d.model.a.clone(),
            d.model.b.clone(),
            d.q.clone(),
            d.r.clone(),
        ]);
        // Unequal weights too: heavier pitch, cheaper torque.
        let n = d.model.a.nrows();
        let q = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                10f64.powi(i as i32 % 3)
            } else {
                0.0
            }
        });
        let nu = d.model.b.ncols();
        cases.push([
            d.model.a.clone(),
            d.model.b.clone(),
            q,
            DMatrix::identity(nu, nu) * 0.05,
        ]);
    }
    compare("robots", &cases, 1e-12, 1e-9);
}
