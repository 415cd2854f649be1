//! The CasADi export (`python -m twbr_export casadi`, derive/twbr_export) against the Rust
//! crate, and the worked example of docs/optimal-control.md replayed in `twbr simulate`.
//!
//! - Every model (`segmented_twbr_n32` with the feature `segments-32`) is exported by the
//!   command; a Python script loads the saved files with `casadi.Function.load` and
//!   evaluates them at random states: m, f, SE, Sᵀ and ẋ equal `twbr_model::model(NAME)`'s
//!   to 1e-13 of each output's largest entry (at least 1), and CasADi's AD Jacobian of
//!   `state_derivative` equals the crate's exact `linearize` to 1e-10, column-relative
//!   (each column against max(‖column‖∞, ‖ẋ‖∞, 1)).
//! - `python -m twbr_export.fastest_move` (Opti + IPOPT, RK4 multiple shooting) writes the
//!   optimal torques; `twbr simulate --inputs … --method rk4 --dt h` replays them open loop
//!   and lands on the optimiser's states at every knot to 1e-6.
//! - A bad `--inputs` file is one line naming file, line and column, exit code 2.
//!
//! The interpreter is `$TWBR_PYTHON` (set by `cargo xtask test`), else the worktree's
//! `derive/.venv/bin/python`. `-- --nocapture` prints the figures.

mod binary;
mod common;
mod scipy;

use serde_json::{json, Value};

use std::process::{Command, Output};
use std::time::Instant;

/// The venv's Python with `derive/` on its path.
fn python() -> Command {
    let mut c = Command::new(scipy::python());
    c.env("PYTHONPATH", common::root().join("derive"))
        .current_dir(common::root());
    c
}

fn check(out: &Output, what: &str) {
    assert!(
        out.status.success(),
        "{what} failed ({}):\n{}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Loads the saved functions of one model and evaluates them at the points on stdin.
const EVALUATE: &str = r#"
import json, sys
import casadi as ca
import numpy as np
job = json.load(sys.stdin)
d = job["dir"]
fn = {n: ca.Function.load(f"{d}/{n}.casadi")
      for n in ("state_derivative", "mass_matrix", "forces", "input_matrix", "velocity_map")}
sd = fn["state_derivative"]
x, u, p = (ca.SX.sym(n, sd.size1_in(i)) for i, n in enumerate(("x", "u", "p")))
e = sd(x, u, p)
jac = ca.Function("linearization", [x, u, p], [ca.jacobian(e, x), ca.jacobian(e, u)])
rows = lambda m: np.array(m, dtype=float).reshape(m.size1(), m.size2()).tolist()
out = []
for pt in job["points"]:
    q, qr, uu, pp = (pt[k] for k in ("q", "qr_dot", "u", "p"))
    a, b = jac(q + qr, uu, pp)
    out.append({
        "m": rows(fn["mass_matrix"](q, pp)),
        "f": rows(fn["forces"](q, qr, pp)),
        "se": rows(fn["input_matrix"](q, pp)),
        "s_t": rows(fn["velocity_map"](q, pp)),
        "x_dot": rows(sd(q + qr, uu, pp)),
        "a": rows(a),
        "b": rows(b),
    })
json.dump(out, sys.stdout)
"#;

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    serde_json::from_value(v.clone()).unwrap()
}

/// Largest |a − b| over the largest |b| (at least 1).
fn rel(a: &[Vec<f64>], b: &nalgebra::DMatrix<f64>) -> f64 {
    let scale = b.amax().max(1.0);
    let mut worst: f64 = 0.0;
    assert_eq!(a.len(), b.nrows());
    for (i, row) in a.iter().enumerate() {
        assert_eq!(row.len(), b.ncols());
        for (j, v) in row.iter().enumerate() {
            worst = worst.max((v - b[(i, j)]).abs());
        }
    }
    worst / scale
}

/// Largest column-relative difference: each column against max(‖column‖∞, ‖ẋ‖∞, 1).
fn column_rel(a: &[Vec<f64>], b: &nalgebra::DMatrix<f64>, x_dot_scale: f64) -> f64 {
    let mut worst: f64 = 0.0;
    for j in 0..b.ncols() {
        let scale = b.column(j).amax().max(x_dot_scale).max(1.0);
        for i in 0..b.nrows() {
            worst = worst.max((a[i][j] - b[(i, j)]).abs() / scale);
        }
    }
    worst
}

/// Condition number of a symmetric positive-definite matrix (2-norm).
fn cond(m: &nalgebra::DMatrix<f64>) -> f64 {
    let e = m.clone().symmetric_eigenvalues();
    e.max() / e.min()
}

#[test]
fn every_model_equals_the_rust_crate() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = common::Rng::new(0x5eed_cafe_f00d);
    for model in twbr_model::MODELS {
        let info = model.info();
        let name = info.name;
        let out = dir.path().join(name);
        let start = Instant::now();
        let o = python()
            .args(["-m", "twbr_export", "casadi", "--model", name])
            .args(["--function", "all", "--quiet", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        check(&o, &format!("python -m twbr_export casadi --model {name}"));
        let export_s = start.elapsed().as_secs_f64();
        let (nq, nk, nu, _) = info.sizes();
        let p = info.default_params();
        let points: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = (0..20)
            .map(|_| {
                (
                    rng.vec(nq, -1.0, 1.0),
                    rng.vec(nk, -1.0, 1.0),
                    rng.vec(nu, -5.0, 5.0),
                )
            })
            .collect();
        let job = json!({
            "dir": out,
            "points": points.iter().map(|(q, qr, u)| json!({"q": q, "qr_dot": qr, "u": u, "p": p}))
                .collect::<Vec<_>>(),
        });
        let start = Instant::now();
        let results = run_python(EVALUATE, &job);
        let eval_s = start.elapsed().as_secs_f64();
        assert_eq!(results.len(), points.len());
        let (mut w_mat, mut w_xdot, mut w_lin, mut w_cond): (f64, f64, f64, f64) =
            (0.0, 0.0, 0.0, 0.0);
        for ((q, qr, u), r) in points.iter().zip(&results) {
            let m = model.mass_matrix(q, &p).unwrap();
            for (key, rust) in [
                ("m", m.clone()),
                (
                    "f",
                    nalgebra::DMatrix::from_column_slice(
                        nk,
                        1,
                        model.forces(q, qr, &p).unwrap().as_slice(),
                    ),
                ),
                ("se", model.input_matrix(q, &p).unwrap()),
                ("s_t", model.velocity_map(q, &p).unwrap()),
            ] {
                let e = rel(&matrix(&r[key]), &rust);
                assert!(e <= 1e-13, "{name} {key}: {e:e} at q = {q:?}");
                w_mat = w_mat.max(e);
            }
            let c = cond(&m).max(1.0);
            w_cond = w_cond.max(c);
            let (qd, qdd) = model.state_derivative(q, qr, u, &p).unwrap();
            let xd: Vec<f64> = qd.iter().chain(qdd.iter()).copied().collect();
            let xd = nalgebra::DMatrix::from_column_slice(nq + nk, 1, &xd);
            let e = rel(&matrix(&r["x_dot"]), &xd);
            assert!(e <= 1e-13, "{name} x_dot: {e:e} (cond(m) = {c:.0})");
            w_xdot = w_xdot.max(e);
            let lin = model.linearize(q, qr, u, &p).unwrap();
            let scale = lin.x_dot.amax();
            let ea = column_rel(&matrix(&r["a"]), &lin.a, scale);
            let eb = if nu > 0 {
                column_rel(&matrix(&r["b"]), &lin.b, scale)
            } else {
                0.0
            };
            assert!(
                ea.max(eb) <= 1e-10,
                "{name}: AD Jacobian against linearize: A {ea:e}, B {eb:e}"
            );
            w_lin = w_lin.max(ea).max(eb);
        }
        println!(
            "{name}: m, f, SE, Sᵀ {w_mat:.1e}; ẋ {w_xdot:.1e} (worst cond(m) {w_cond:.0}); \
             A, B {w_lin:.1e}; export {export_s:.2} s, load + 20 points {eval_s:.2} s"
        );
    }
}

fn run_python(script: &str, input: &Value) -> Vec<Value> {
    let mut cmd = python();
    cmd.args(["-c", script]);
    serde_json::from_value(scipy::run_json(cmd, input, "the evaluation script")).unwrap()
}

#[test]
fn the_fastest_move_replays_in_twbr_simulate() {
    let dir = tempfile::tempdir().unwrap();
    let start = Instant::now();
    let o = python()
        .args(["-m", "twbr_export.fastest_move", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    check(&o, "python -m twbr_export.fastest_move");
    let optimise_s = start.elapsed().as_secs_f64();
    let doc: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("optimal.json")).unwrap())
            .unwrap();
    assert_eq!(doc["status"], "Solve_Succeeded");
    let t_final = doc["t_final"].as_f64().unwrap();
    let h = doc["h"].as_f64().unwrap();
    let n = doc["intervals"].as_u64().unwrap() as usize;
    let x_opt = matrix(&doc["x"]);
    let u_opt = matrix(&doc["u"]);
    // A bang-bang-like move: the limit is reached and never exceeded; 1 m in 1–3 s.
    let peak = u_opt.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(peak <= 5.0 && peak > 4.99, "largest torque {peak}");
    assert!((1.0..3.0).contains(&t_final), "T = {t_final}");
    assert!((x_opt[n][0] - 1.0).abs() < 1e-9);

    let sim = dir.path().join("sim");
    let twbr = binary::twbr(); // built first, so the replay's time is the replay's
    let start = Instant::now();
    let o = Command::new(twbr)
        .args([
            "simulate",
            "--model",
            "flexible_twbr",
            "--method",
            "rk4",
            "--quiet",
        ])
        .args([
            "--dt",
            &format!("{h:?}"),
            "--t-end",
            &format!("{:?}", n as f64 * h),
        ])
        .arg("--inputs")
        .arg(dir.path().join("inputs.csv"))
        .arg("--out")
        .arg(&sim)
        .output()
        .unwrap();
    check(&o, "twbr simulate --inputs");
    let replay_s = start.elapsed().as_secs_f64();
    let csv = std::fs::read_to_string(sim.join("flexible_twbr.csv")).unwrap();
    let (header, rows) = twbr_sim::csv::parse(&csv).unwrap();
    assert_eq!(rows.len(), n + 1, "one row per knot");
    let nx = x_opt[0].len();
    // The input columns are written after the state and the energy.
    let tau_l = header.iter().position(|c| c == "tau_l").unwrap();
    let mut worst: f64 = 0.0;
    for (k, row) in rows.iter().enumerate() {
        assert!(
            (row[0] - k as f64 * h).abs() <= 1e-12,
            "row {k}: t = {}",
            row[0]
        );
        for j in 0..nx {
            let e = (row[1 + j] - x_opt[k][j]).abs() / x_opt[k][j].abs().max(1.0);
            worst = worst.max(e);
        }
        if k < n {
            assert_eq!(row[tau_l], u_opt[k][0], "row {k}: the CSV's torque");
        }
    }
    assert!(
        worst <= 1e-6,
        "replay differs from the optimiser by {worst:e}"
    );
    // docs/optimal-control.md shows this run's figures and replay command.
    let guide = std::fs::read_to_string(common::root().join("docs/optimal-control.md")).unwrap();
    for shown in [
        format!(
            "1 m in T = {t_final:.6} s ({n} RK4 intervals, h = {h:?} s); IPOPT Solve_Succeeded \
             after {} iterations",
            doc["iterations"]
        ),
        format!("--dt {h:?} --t-end {:?}", n as f64 * h),
    ] {
        assert!(
            guide.contains(&shown),
            "docs/optimal-control.md does not show this run: {shown}"
        );
    }
    println!(
        "fastest move: T = {t_final:.6} s, {n} intervals, IPOPT {} iterations; \
         optimisation {optimise_s:.1} s; replay {replay_s:.2} s, largest difference {worst:.1e}",
        doc["iterations"]
    );
}

#[test]
fn the_receding_horizon_loop_settles_at_the_leaning_equilibrium() {
    let dir = tempfile::tempdir().unwrap();
    let start = Instant::now();
    let o = python()
        .args([
            "-m",
            "twbr_export.receding_horizon",
            "--samples",
            "80",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    check(&o, "python -m twbr_export.receding_horizon");
    let seconds = start.elapsed().as_secs_f64();
    let doc: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("mpc.json")).unwrap())
            .unwrap();
    let states = matrix(&doc["states"]);
    let u = matrix(&doc["u"]);
    assert_eq!(states.len(), 81);
    let peak = u.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(peak <= 5.0, "largest torque {peak}");
    let end = states.last().unwrap();
    let last = u.last().unwrap();
    // Upright at rest is no equilibrium with the rolling friction F: the loop settles near
    // 1 m at the leaning equilibrium `twbr trim` finds, both motors holding F·r_w.
    let model = twbr_model::model("flexible_twbr").unwrap();
    let p = model.info().default_params();
    let spec = twbr_control::trim::TrimSpec::defaults(model, &p).unwrap();
    let trim = twbr_control::trim::trim(model, &p, &spec, Default::default()).unwrap();
    let (tq, tu) = (&trim.point.q, &trim.point.u);
    assert!((end[0] - 1.0).abs() < 0.01, "x = {}", end[0]);
    for j in [3, 4] {
        assert!(
            (end[j] - tq[j]).abs() < 1e-3,
            "q[{j}] = {}, trim {}",
            end[j],
            tq[j]
        );
    }
    assert!(
        end[7..].iter().all(|v| v.abs() < 1e-3),
        "rates {:?}",
        &end[7..]
    );
    for (a, b) in last.iter().zip(tu) {
        assert!(
            (a - b).abs() < 0.01 * b.abs(),
            "final torques {last:?}, trim {tu:?}"
        );
    }
    println!(
        "receding horizon: 80 samples, x = {:.4} m, theta_b1 = {:.5} (trim {:.5}), \
         theta_b2 = {:.5} (trim {:.5}) rad, final torques {:?} (trim {:?}), largest \
         {peak:.3} N·m; {seconds:.1} s",
        end[0], end[3], tq[3], end[4], tq[4], last, tu
    );
}

#[test]
fn a_bad_input_schedule_is_one_line_naming_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("u.csv");
    let shown = file.display().to_string();
    for (model, text, extra, message) in [
        (
            "flexible_twbr",
            "t,tau_l,tau_r\n0,1,2\n0.1,1,nan\n",
            &[][..],
            format!("--inputs {shown}: line 3, column 3 (tau_r): \"nan\" is not a finite number"),
        ),
        (
            "flexible_twbr",
            "t,tau_l,torque\n",
            &[],
            format!(
                "--inputs {shown}: line 1, column 3 (torque): not an input of the model; \
                 expected the header t,tau_l,tau_r"
            ),
        ),
        (
            "flexible_twbr",
            "t,tau_l,tau_r\n0.2,1,2\n0.1,1,2\n",
            &[],
            format!(
                "--inputs {shown}: line 3, column 1 (t): t = 0.1 is not after the previous \
                 row's 0.2"
            ),
        ),
        (
            "flexible_twbr",
            "t,tau_l,tau_r\n0,1,2\n",
            &["--torque", "1,1"][..],
            "--inputs and --torque both give the inputs; give one of them".to_string(),
        ),
        (
            "double_pendulum",
            "t\n0\n",
            &[],
            "--inputs: model double_pendulum has no inputs".to_string(),
        ),
    ] {
        std::fs::write(&file, text).unwrap();
        let out = dir.path().join("out");
        let o = Command::new(binary::twbr())
            .args(["simulate", "--model", model, "--inputs"])
            .arg(&file)
            .args(extra)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{text:?}: {stderr}");
        assert_eq!(stderr.trim_end(), format!("twbr: {message}"), "{text:?}");
        assert!(o.stdout.is_empty());
        assert!(!out.exists(), "nothing written for {text:?}");
    }
    let o = Command::new(binary::twbr())
        .args(["simulate", "--model", "flexible_twbr", "--inputs"])
        .arg(dir.path().join("missing.csv"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.starts_with("twbr: --inputs ") && stderr.contains("missing.csv: cannot read"),
        "{stderr}"
    );
    assert_eq!(stderr.lines().count(), 1);
}
