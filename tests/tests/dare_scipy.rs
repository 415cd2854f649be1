//! The zero-order-hold discretisation and the discrete Riccati solver against
//! `scipy.linalg.expm` and `scipy.linalg.solve_discrete_are` (scipy pinned in
//! derive/requirements-dev.txt): random stabilisable systems and the design models of
//! every generated robot at its trimmed operating point, at several sampling rates; and
//! the steady-state Kalman filter against the dual DARE (Aᵀ, Cᵀ) from scipy.
//!
//! Run with `--nocapture` to see the largest differences. The interpreter is
//! `$TWBR_PYTHON` (set by `cargo xtask test`), else the worktree's
//! `derive/.venv/bin/python`.

mod binary;
mod scipy;

use nalgebra::DMatrix;
use scipy::{mat, rows, run_python};
use serde_json::{json, Value};
use std::process::Command;
use twbr_control::dare::solve_dare;
use twbr_control::discretize::zoh;
use twbr_control::{dlqr, kalman, trim, ControlError};

/// For each case {a, b, dt, q, r}: the ZOH pair from expm of the augmented matrix, and
/// the DARE solution for the pair it is given (`ad`, `bd`: ours, so that the two
/// comparisons are independent).
const SCRIPT: &str = r#"
import json, sys
import numpy as np
from scipy.linalg import expm, solve_discrete_are
out = []
for c in json.load(sys.stdin):
    m = {k: np.array(c[k], dtype=float) for k in ("a", "b", "q", "r", "ad", "bd")}
    n, nu = m["b"].shape
    aug = np.zeros((n + nu, n + nu))
    aug[:n, :n] = m["a"]
    aug[:n, n:] = m["b"]
    e = expm(aug * c["dt"])
    x = solve_discrete_are(m["ad"], m["bd"], m["q"], m["r"])
    out.append({"ad": e[:n, :n].tolist(), "bd": e[:n, n:].tolist(), "x": x.tolist()})
json.dump(out, sys.stdout)
"#;

/// A continuous system, its sampling period and discrete weights.
struct Case {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    dt: f64,
    q: DMatrix<f64>,
    r: DMatrix<f64>,
}

fn rel(x: &DMatrix<f64>, y: &DMatrix<f64>) -> f64 {
    (x - y).norm() / y.norm().max(f64::MIN_POSITIVE)
}

/// Compares ZOH (to `zoh_tol`) and X, K (to `x_tol`) with scipy, all cases in one Python
/// run; `name(i)` names case i in a failure. Returns the largest differences (A_d/B_d, X, K).
fn compare(
    label: &str,
    cases: &[Case],
    name: impl Fn(usize) -> String,
    zoh_tol: f64,
    x_tol: f64,
) -> (f64, f64, f64) {
    let ours: Vec<(DMatrix<f64>, DMatrix<f64>)> = cases
        .iter()
        .map(|c| zoh(&c.a, &c.b, c.dt).unwrap())
        .collect();
    let input: Vec<Value> = cases
        .iter()
        .zip(&ours)
        .map(|(c, (ad, bd))| {
            json!({"a": rows(&c.a), "b": rows(&c.b), "dt": c.dt, "q": rows(&c.q),
                   "r": rows(&c.r), "ad": rows(ad), "bd": rows(bd)})
        })
        .collect();
    let reference = run_python(SCRIPT, Value::Array(input));
    let (mut wz, mut wx, mut wk, mut wres, mut wsres): (f64, f64, f64, f64, f64) =
        (0.0, 0.0, 0.0, 0.0, 0.0);
    let mut refused = 0;
    for (i, ((c, (ad, bd)), s)) in cases.iter().zip(&ours).zip(&reference).enumerate() {
        let dz = rel(ad, &mat(&s["ad"])).max(rel(bd, &mat(&s["bd"])));
        assert!(dz < zoh_tol, "{}: A_d/B_d differ by {dz:.3e}", name(i));
        wz = wz.max(dz);
        let xs = mat(&s["x"]);
        let scipy_res = twbr_control::dare::residual(ad, bd, &c.q, &c.r, &xs).0;
        wsres = wsres.max(scipy_res);
        let sol = match solve_dare(ad, bd, &c.q, &c.r) {
            Ok(sol) => sol,
            Err(e @ ControlError::Numerical(_)) if scipy_res > 1e-9 => {
                println!(
                    "{}: refused ({e}); scipy's residual {scipy_res:.3e}",
                    name(i)
                );
                refused += 1;
                continue;
            }
            Err(e) => panic!("{}: {e} (scipy's residual {scipy_res:.3e})", name(i)),
        };
        let ks = (&c.r + bd.transpose() * &xs * bd)
            .cholesky()
            .unwrap()
            .solve(&(bd.transpose() * &xs * ad));
        let (dx, dk) = (rel(&sol.x, &xs), rel(&sol.k, &ks));
        assert!(
            dx < x_tol && dk < x_tol,
            "{}: X differs by {dx:.3e}, K by {dk:.3e} (residual {:.3e}, scipy's {scipy_res:.3e})",
            name(i),
            sol.residual
        );
        (wx, wk, wres) = (wx.max(dx), wk.max(dk), wres.max(sol.residual));
    }
    println!(
        "{label}: {} cases, largest relative difference A_d/B_d {wz:.3e}, X {wx:.3e}, \
         K {wk:.3e}; largest relative residual {wres:.3e} (scipy's: {wsres:.3e}); refused as ill-conditioned: {refused}",
        cases.len()
    );
    (wz, wx, wk)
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

#[test]
fn random_stabilisable_systems_match_scipy() {
    let mut rng = Rng(0x2545_F491_4F6C_DD1D);
    let mut cases = Vec::new();
    for k in 0..30 {
        let n = 2 + k % 7;
        let m = 1 + k % 3;
        // Unstable on purpose; sampling from fast to slow relative to the dynamics.
        let a = rng.matrix(n, n, 2.0);
        let b = rng.matrix(n, m, 1.0);
        let c = rng.matrix(n, n, 1.0);
        let q = c.transpose() * &c + DMatrix::identity(n, n) * 1e-3;
        let d = rng.matrix(m, m, 1.0);
        let r = d.transpose() * &d + DMatrix::identity(m, m) * 0.1;
        let dt = [0.001, 0.01, 0.1, 0.5, 2.0][k % 5];
        cases.push(Case { a, b, dt, q, r });
    }
    compare(
        "random",
        &cases,
        |i| format!("random case {i}"),
        1e-10,
        1e-7,
    );
}

fn robot_cases() -> Vec<(String, Case)> {
    let mut cases = Vec::new();
    for model in twbr_model::MODELS.iter().copied() {
        if model.info().inputs.is_empty() {
            continue;
        }
        let p = model.info().default_params();
        let spec = trim::TrimSpec::defaults(model, &p).unwrap();
        let t = trim::trim(model, &p, &spec, Default::default()).unwrap();
        for dt in [0.001, 0.005, 0.02] {
            let d = dlqr::design(model, &p, &t.point, &Default::default(), &[], dt).unwrap();
            let label = format!("{} dt = {dt}", model.info().name);
            cases.push((
                label,
                Case {
                    a: d.model.a.clone(),
                    b: d.model.b.clone(),
                    dt,
                    q: d.q.clone(),
                    r: d.r.clone(),
                },
            ));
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
            cases.push((
                format!("{} dt = {dt}, weighted", model.info().name),
                Case {
                    a: d.model.a.clone(),
                    b: d.model.b.clone(),
                    dt,
                    q,
                    r: DMatrix::identity(nu, nu) * 0.05,
                },
            ));
        }
    }
    cases
}

#[test]
fn robot_design_models_match_scipy() {
    let (labels, cases): (Vec<String>, Vec<Case>) = robot_cases().into_iter().unzip();
    compare(
        "robot design models",
        &cases,
        |i| labels[i].clone(),
        1e-10,
        1e-7,
    );
}

/// scipy's Kalman filter by the DARE dual: P = solve_discrete_are(A_dᵀ, Cᵀ, W, V),
/// M = P Cᵀ (C P Cᵀ + V)⁻¹.
const KALMAN_SCRIPT: &str = r#"
import json, sys
import numpy as np
from scipy.linalg import solve_discrete_are
out = []
for c in json.load(sys.stdin):
    a, cm, w, v = (np.array(c[k], dtype=float) for k in ("ad", "c", "w", "v"))
    p = solve_discrete_are(a.T, cm.T, w, v)
    m = p @ cm.T @ np.linalg.inv(cm @ p @ cm.T + v)
    out.append({"p": p.tolist(), "m": m.tolist(),
                "eig": [abs(z) for z in np.linalg.eigvals(a - a @ m @ cm)]})
json.dump(out, sys.stdout)
"#;

#[test]
fn kalman_filters_match_the_scipy_dare_dual() {
    let mut designs = Vec::new();
    for (name, measure) in [
        (
            "flexible_twbr",
            &[
                ("theta_b1", 0.002),
                ("theta_b1_dot", 0.01),
                ("r0_dot", 0.005),
                ("alpha_dot", 0.01),
            ][..],
        ),
        (
            "rigid_twbr",
            &[("theta_b", 0.002), ("r0_dot", 0.005), ("alpha_dot", 0.01)][..],
        ),
    ] {
        let model = twbr_model::model(name).unwrap();
        let p = model.info().default_params();
        let spec = trim::TrimSpec::defaults(model, &p).unwrap();
        let t = trim::trim(model, &p, &spec, Default::default()).unwrap();
        for (dt, process) in [
            (0.005, vec![]),
            (
                0.02,
                vec![("tau_l".to_string(), 0.3), ("r0_dot".to_string(), 0.01)],
            ),
        ] {
            let noise = kalman::NoiseSpec {
                measure: measure.iter().map(|(n, _)| n.to_string()).collect(),
                sensor: measure.iter().map(|(n, s)| (n.to_string(), *s)).collect(),
                process,
            };
            let k = kalman::design(model, &p, &t.point, &[], dt, &noise).unwrap();
            designs.push((format!("{name} dt = {dt}"), k));
        }
    }
    let input: Vec<Value> = designs
        .iter()
        .map(
            |(_, k)| json!({"ad": rows(&k.a_d), "c": rows(&k.c), "w": rows(&k.w), "v": rows(&k.v)}),
        )
        .collect();
    let reference = run_python(KALMAN_SCRIPT, Value::Array(input));
    for ((label, k), s) in designs.iter().zip(&reference) {
        let (dp, dm) = (rel(k.p(), &mat(&s["p"])), rel(&k.m, &mat(&s["m"])));
        let mut ours: Vec<f64> = k.eigenvalues().iter().map(|z| z.norm()).collect();
        let mut theirs: Vec<f64> = serde_json::from_value(s["eig"].clone()).unwrap();
        ours.sort_by(f64::total_cmp);
        theirs.sort_by(f64::total_cmp);
        let de = ours
            .iter()
            .zip(&theirs)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!(
            "kalman {label}: relative difference P {dp:.3e}, M {dm:.3e}; largest |z| \
             difference {de:.3e}; residual {:.3e}",
            k.dare.residual
        );
        assert!(dp < 1e-7 && dm < 1e-7 && de < 1e-9, "{label}");
    }
}

/// The issue's acceptance check, end to end: `twbr lqr --trimmed --dt DT` on both robots
/// against an independent ZOH + DARE (scipy's expm and solve_discrete_are) of the design
/// model `a`, `b` it prints, to 1e-10 (A_d, B_d) and 1e-7 (K).
#[test]
fn twbr_lqr_dt_matches_scipy_on_its_own_design_model() {
    const CHECK: &str = r#"
import json, sys
import numpy as np
from scipy.linalg import expm, solve_discrete_are
out = []
for d in json.load(sys.stdin):
    a, b = np.array(d["a"]), np.array(d["b"])
    n, nu = b.shape
    aug = np.zeros((n + nu, n + nu))
    aug[:n, :n], aug[:n, n:] = a, b
    e = expm(aug * d["dt"])
    ad, bd = e[:n, :n], e[:n, n:]
    q, r = np.diag(d["q_weights"]), np.diag(d["r_weights"])
    x = solve_discrete_are(ad, bd, q, r)
    k = np.linalg.solve(r + bd.T @ x @ bd, bd.T @ x @ ad)
    out.append({"ad": ad.tolist(), "bd": bd.tolist(), "k": k.tolist()})
json.dump(out, sys.stdout)
"#;
    let mut outputs = Vec::new();
    for model in ["flexible_twbr", "rigid_twbr"] {
        for dt in ["0.005", "0.02"] {
            let o = Command::new(binary::twbr())
                .args(["lqr", "--model", model, "--trimmed", "--dt", dt])
                .output()
                .unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            let v: Value = serde_json::from_slice(&o.stdout).unwrap();
            outputs.push((format!("{model} --dt {dt}"), v));
        }
    }
    let reference = run_python(
        CHECK,
        Value::Array(outputs.iter().map(|(_, v)| v.clone()).collect()),
    );
    for ((label, v), s) in outputs.iter().zip(&reference) {
        let dz = rel(&mat(&v["a_d"]), &mat(&s["ad"])).max(rel(&mat(&v["b_d"]), &mat(&s["bd"])));
        let dk = rel(&mat(&v["k"]), &mat(&s["k"]));
        println!("twbr lqr {label}: A_d/B_d {dz:.3e}, K {dk:.3e} from scipy");
        assert!(
            dz < 1e-10 && dk < 1e-7,
            "{label}: A_d/B_d {dz:.3e}, K {dk:.3e}"
        );
    }
}
