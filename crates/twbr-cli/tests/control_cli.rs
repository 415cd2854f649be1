//! End-to-end tests of `twbr linearize`, `twbr trim`, `twbr lqr` and
//! `twbr simulate balance` on every generated model, and their bad inputs: exit 2 for
//! the user's mistake, 1 for a numerical failure, one line on stderr, nothing written.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

const MODELS: [&str; 2] = ["flexible_twbr", "rigid_twbr"];

fn twbr(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_twbr"))
        .args(args)
        .output()
        .expect("run twbr")
}

fn json(args: &[&str]) -> Value {
    let o = twbr(args);
    assert!(
        o.status.success(),
        "twbr {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let text = String::from_utf8(o.stdout).unwrap();
    assert_eq!(text.lines().count(), 1, "{text}");
    serde_json::from_str(&text).unwrap()
}

fn fresh_dir(tag: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!(
        "control-{tag}-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Exit `code`, one line on stderr naming `needle`, empty stdout.
fn refused(args: &[&str], code: i32, needle: &str) {
    let o = twbr(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(code), "twbr {args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{err:?}");
    assert!(
        err.starts_with("twbr: ") && !err.contains("panicked"),
        "{err}"
    );
    assert!(err.contains(needle), "{err:?} does not mention {needle:?}");
    assert!(o.stdout.is_empty());
}

fn refused_owned(args: &[String], code: i32, needle: &str) {
    let args: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    refused(&args, code, needle)
}

fn zeros(n: usize) -> String {
    vec!["0"; n].join(",")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().unwrap().iter().map(floats).collect()
}

fn sizes(model: &str) -> (usize, usize, usize) {
    let m = twbr_model::model(model).unwrap();
    let (nq, nk, nu, _) = m.info().sizes();
    (nq, nk, nu)
}

fn list(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:?}"))
        .collect::<Vec<_>>()
        .join(",")
}

#[test]
fn linearize_prints_the_contract_and_equals_the_model() {
    for model in MODELS {
        let (nq, nk, nu) = sizes(model);
        let m = twbr_model::model(model).unwrap();
        let mut q = vec![0.0; nq];
        q[3] = 0.2;
        let qr: Vec<f64> = (0..nk).map(|i| 0.1 * (i as f64 + 1.0)).collect();
        let u = vec![0.5; nu];
        let v = json(&[
            "linearize",
            "--model",
            model,
            "--q",
            &list(&q),
            "--qr-dot",
            &list(&qr),
            "--u",
            &list(&u),
            "--set",
            "g=9.81",
        ]);
        let keys: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
        assert_eq!(keys, ["a", "b", "eigenvalues", "inputs", "model", "state"]);
        assert_eq!(v["model"], model);
        let state: Vec<&str> = v["state"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_str().unwrap())
            .collect();
        let info = m.info();
        let want: Vec<&str> = info
            .coordinates
            .iter()
            .chain(info.quasi_velocities)
            .map(|s| s.name)
            .collect();
        assert_eq!(state, want);
        let a = matrix(&v["a"]);
        let b = matrix(&v["b"]);
        assert_eq!(
            (a.len(), a[0].len(), b.len(), b[0].len()),
            (nq + nk, nq + nk, nq + nk, nu)
        );
        let mut p = info.default_params();
        p[info.param_index("g").unwrap()] = 9.81;
        let lin = m.linearize(&q, &qr, &u, &p).unwrap();
        for (i, (ra, rb)) in a.iter().zip(&b).enumerate() {
            for (j, v) in ra.iter().enumerate() {
                assert_eq!(*v, lin.a[(i, j)]);
            }
            for (j, v) in rb.iter().enumerate() {
                assert_eq!(*v, lin.b[(i, j)]);
            }
        }
        let eig = matrix(&v["eigenvalues"]);
        assert_eq!(eig.len(), nq + nk);
        assert!(eig.iter().all(|e| e.len() == 2));
        // Upright, at rest: the inverted pendulum has a real unstable eigenvalue.
        let v = json(&[
            "linearize",
            "--model",
            model,
            "--q",
            &zeros(nq),
            "--qr-dot",
            &zeros(nk),
        ]);
        assert!(matrix(&v["eigenvalues"])[0][0] > 1.0);
    }
}

#[test]
fn trim_finds_the_leaning_equilibrium() {
    for model in MODELS {
        let (nq, nk, nu) = sizes(model);
        let v = json(&["trim", "--model", model]);
        let (q, qr, u) = (floats(&v["q"]), floats(&v["qr_dot"]), floats(&v["u"]));
        assert_eq!((q.len(), qr.len(), u.len()), (nq, nk, nu));
        assert!(v["residual"].as_f64().unwrap() < 1e-10);
        // The motors hold the roll friction torque F·r_w = 5·0.15 N·m each.
        assert!(u.iter().all(|t| (t - 0.75).abs() < 1e-8), "{u:?}");
        assert!(q[3] > 0.01, "{q:?}");
        let m = twbr_model::model(model).unwrap();
        let p = m.info().default_params();
        let (_, qdd) = m.state_derivative(&q, &qr, &u, &p).unwrap();
        assert!(qdd.amax() < 1e-10);
        if model == "rigid_twbr" {
            // sin θ = 2 F r_w / (m_b g h_b / 2), see twbr-control's tests.
            let want = (2.0f64 * 5.0 * 0.15 / (20.0 * 9.8 * 0.65 / 2.0)).asin();
            assert!((q[3] - want).abs() < 1e-9);
        }
        // A steady motion: driving at 0.5 m/s, with the same lean.
        let d = json(&["trim", "--model", model, "--fix", "r0_dot=0.5"]);
        assert_eq!(floats(&d["qr_dot"])[0], 0.5);
        assert!((floats(&d["q"])[3] - q[3]).abs() < 1e-8);
        // More friction: a larger lean.
        let f = json(&["trim", "--model", model, "--set", "f_roll=10"]);
        assert!(floats(&f["q"])[3] > q[3]);
    }
}

#[test]
fn lqr_gives_a_stabilising_gain() {
    for model in MODELS {
        let (nq, nk, nu) = sizes(model);
        let t = json(&["trim", "--model", model]);
        let (q, qr, u) = (floats(&t["q"]), floats(&t["qr_dot"]), floats(&t["u"]));
        let v = json(&[
            "lqr",
            "--model",
            model,
            "--q",
            &list(&q),
            "--qr-dot",
            &list(&qr),
            "--u",
            &list(&u),
            "--weights-state",
            &format!(
                "{}=10",
                if model == "rigid_twbr" {
                    "theta_b"
                } else {
                    "theta_b1"
                }
            ),
            "--weights-input",
            "tau_l=0.5",
        ]);
        let state = v["state"].as_array().unwrap();
        assert_eq!(state.len(), nq - 5 + nk, "{state:?}");
        let dropped: Vec<&str> = v["dropped"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_str().unwrap())
            .collect();
        assert_eq!(dropped, ["x", "y", "alpha", "phi_l", "phi_r"]);
        let k = matrix(&v["k"]);
        assert_eq!((k.len(), k[0].len()), (nu, state.len()));
        let eig = matrix(&v["closed_loop_eigenvalues"]);
        assert_eq!(eig.len(), state.len());
        assert!(eig.iter().all(|e| e[0] < 0.0), "{eig:?}");
        assert!(v["riccati_residual"].as_f64().unwrap() < 1e-12);
        assert_eq!(floats(&v["q_weights"])[0], 10.0);
        assert_eq!(floats(&v["r_weights"]), [0.5, 1.0]);
        // --trimmed designs at the same point.
        let w = json(&["lqr", "--model", model, "--trimmed"]);
        assert_eq!(w["point"]["q"], t["q"]);
        assert_eq!(w["point"]["u"], t["u"]);
        // --u defaults to zeros; keeping x (position) adds x and alpha.
        let v = json(&[
            "lqr",
            "--model",
            model,
            "--q",
            &zeros(nq),
            "--qr-dot",
            &zeros(nk),
            "--keep",
            "x",
        ]);
        assert_eq!(v["state"].as_array().unwrap().len(), nq - 3 + nk);
    }
}

#[test]
fn lqr_dt_designs_a_discrete_gain() {
    for model in MODELS {
        let c = json(&["lqr", "--model", model, "--trimmed"]);
        for dt in ["0.005", "0.02"] {
            let v = json(&["lqr", "--model", model, "--trimmed", "--dt", dt]);
            let dt: f64 = dt.parse().unwrap();
            assert_eq!(v["dt"].as_f64(), Some(dt));
            assert_eq!(v["state"], c["state"]);
            assert_eq!(v["point"], c["point"]);
            let n = c["state"].as_array().unwrap().len();
            let (a, b) = (matrix(&v["a"]), matrix(&v["b"]));
            let (ad, bd) = (matrix(&v["a_d"]), matrix(&v["b_d"]));
            assert_eq!((a.len(), ad.len(), b.len(), bd.len()), (n, n, n, n));
            // A_d = I + A dt + O(dt²), B_d = B dt + O(dt²).
            let na: f64 = a.iter().flatten().map(|x| x.abs()).fold(0.0, f64::max);
            for i in 0..n {
                for j in 0..n {
                    let e = ad[i][j] - (i == j) as u8 as f64 - a[i][j] * dt;
                    assert!(e.abs() < (na * dt).powi(2), "a_d[{i}][{j}] off by {e}");
                }
                for j in 0..bd[i].len() {
                    assert!((bd[i][j] - b[i][j] * dt).abs() < na * dt * dt * 10.0);
                }
            }
            let eig = matrix(&v["closed_loop_eigenvalues"]);
            let mag = floats(&v["closed_loop_magnitudes"]);
            assert_eq!(eig.len(), n);
            for (e, m) in eig.iter().zip(&mag) {
                assert!(
                    (e[0].hypot(e[1]) - m).abs() < 1e-15 && *m < 1.0,
                    "{e:?} {m}"
                );
            }
            assert!(v["riccati_residual"].as_f64().unwrap() < 1e-12);
            // Per-sample weights: the gain approaches the continuous one as dt → 0.
            let (k, kc) = (matrix(&v["k"]), matrix(&c["k"]));
            let diff: f64 = k
                .iter()
                .flatten()
                .zip(kc.iter().flatten())
                .map(|(x, y)| (x - y).powi(2))
                .sum();
            let norm: f64 = kc.iter().flatten().map(|y| y * y).sum();
            assert!(
                (diff / norm).sqrt() < 20.0 * dt,
                "{model} dt {dt}: K far from the continuous K"
            );
        }
        for bad in ["0", "-0.01", "inf", "nan", "x"] {
            refused(
                &["lqr", "--model", model, "--trimmed", "--dt", bad],
                2,
                "--dt",
            );
        }
    }
}

#[test]
fn kalman_estimates_from_imu_and_encoders() {
    let base = [
        "kalman",
        "--model",
        "rigid_twbr",
        "--trimmed",
        "--dt",
        "0.005",
    ];
    let with = |extra: &[&str]| -> Vec<String> {
        base.iter().chain(extra).map(|s| s.to_string()).collect()
    };
    let args = with(&[
        "--measure",
        "theta_b,theta_b_dot",
        "--measure",
        "r0_dot,alpha_dot",
        "--sensor-noise",
        "theta_b=0.002",
        "--sensor-noise",
        "theta_b_dot=0.01",
        "--sensor-noise",
        "r0_dot=0.005",
        "--sensor-noise",
        "alpha_dot=0.01",
        "--process-noise",
        "tau_l=0.2",
        "--process-noise",
        "tau_r=0.2",
    ]);
    let v = json(&args.iter().map(|s| s.as_str()).collect::<Vec<_>>());
    let measured: Vec<&str> = v["measured"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    assert_eq!(measured, ["theta_b", "theta_b_dot", "r0_dot", "alpha_dot"]);
    let n = v["state"].as_array().unwrap().len();
    let (m, l, c) = (matrix(&v["m"]), matrix(&v["l"]), matrix(&v["c"]));
    assert_eq!(
        (m.len(), m[0].len(), l.len(), c.len(), c[0].len()),
        (n, 4, n, 4, n)
    );
    let mag = floats(&v["estimator_magnitudes"]);
    assert_eq!(mag.len(), n);
    assert!(mag.iter().all(|z| *z < 1.0), "{mag:?}");
    assert!(v["riccati_residual"].as_f64().unwrap() < 1e-12);
    assert_eq!(
        matrix(&v["sensor_noise_covariance"])[0][0],
        0.002f64.powi(2)
    );
    // Pitch alone cannot see the wheel speed: exit 2 naming the mode.
    refused_owned(
        &with(&["--measure", "theta_b", "--sensor-noise", "theta_b=0.002"]),
        2,
        "cannot observe the mode at z = 1.000000",
    );
    refused_owned(
        &with(&["--measure", "theta_b"]),
        2,
        "no sensor noise for the measured 'theta_b'",
    );
    refused_owned(
        &with(&["--measure", "phi_l", "--sensor-noise", "phi_l=1e-3"]),
        2,
        "--keep phi_l",
    );
    refused_owned(
        &with(&["--measure", "theta_b", "--sensor-noise", "theta_b=-1"]),
        2,
        "--sensor-noise theta_b",
    );
    refused(
        &[
            "kalman",
            "--model",
            "rigid_twbr",
            "--trimmed",
            "--dt",
            "0",
            "--measure",
            "theta_b",
        ],
        2,
        "--dt",
    );
}

#[test]
fn simulate_balance_returns_upright_and_settles() {
    for model in MODELS {
        let dir = fresh_dir("balance");
        let o = twbr(&[
            "simulate",
            "balance",
            "--model",
            model,
            "--push",
            "5,1",
            "--rtol",
            "1e-9",
            "--atol",
            "1e-9",
            "--out",
            dir.to_str().unwrap(),
        ]);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(out.contains(": recovered;"), "{out}");
        let text = std::fs::read_to_string(dir.join("balance.csv")).unwrap();
        let (header, rows) = twbr_sim::csv::parse(&text).unwrap();
        assert!(header.ends_with(&["energy".to_string(), "tau_l".into(), "tau_r".into()]));
        assert_eq!(rows.len(), 10001);
        let th = header
            .iter()
            .position(|h| h.starts_with("theta_b"))
            .unwrap();
        assert_eq!(rows[0][th], 0.1);
        assert!((rows[10000][th] - 0.0).abs() < 0.05);
        assert!(dir.join("balance.png").exists() && dir.join("balance.svg").exists());
    }
    // Without control authority (a tight torque limit) the robot does not recover.
    let dir = fresh_dir("weak");
    let o = twbr(&[
        "simulate",
        "balance",
        "--model",
        "rigid_twbr",
        "--torque-limit",
        "0.5",
        "--init",
        "theta_b=0.4",
        "--t-end",
        "3",
        "--rtol",
        "1e-8",
        "--atol",
        "1e-8",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains(": fell"));
}

#[test]
fn find_max_tilt_prints_the_recovery_table() {
    let o = twbr(&[
        "simulate",
        "balance",
        "--model",
        "rigid_twbr",
        "--find-max-tilt",
        "--t-end",
        "4",
        "--tilt-resolution",
        "0.05",
        "--rtol",
        "1e-8",
        "--atol",
        "1e-8",
        "--torque-limit",
        "3",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8(o.stdout).unwrap();
    let rows: Vec<&str> = out
        .lines()
        .filter(|l| l.starts_with("| LQR") || l.starts_with("| PD"))
        .collect();
    assert_eq!(rows.len(), 4, "{out}");
    let tilt = |row: &str| {
        row.split('|')
            .nth(3)
            .unwrap()
            .trim()
            .parse::<f64>()
            .unwrap()
    };
    // Saturation shrinks the recoverable tilt; every bracket is narrower than 0.05 rad.
    assert!(tilt(rows[0]) > tilt(rows[2]), "{out}");
    assert!(tilt(rows[2]) > 0.05);
    // The grid below each largest tilt is recovered (the bisection's monotonicity).
    assert!(
        rows.iter().all(|r| r.contains("| all recovered |")),
        "{out}"
    );
}

#[test]
fn simulate_balance_samples_the_lqr() {
    let run = |extra: &[&str]| -> (String, String) {
        let dir = fresh_dir("sampled");
        let d = dir.to_str().unwrap();
        let mut args = vec![
            "simulate", "balance", "--t-end", "2", "--dt", "0.005", "--out", d,
        ];
        args.extend(extra);
        let o = twbr(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let csv = std::fs::read_to_string(dir.join("balance.csv")).unwrap();
        (String::from_utf8(o.stdout).unwrap(), csv)
    };
    let (out, csv) = run(&["--control-rate", "100", "--delay", "1"]);
    assert!(
        out.contains("LQR (discrete gain at 100 Hz, delay 1 sample)"),
        "{out}"
    );
    assert_eq!(csv.lines().count(), 402, "a header and the rows of --dt");
    let noisy = [
        "--control-rate",
        "200",
        "--sensor-noise",
        "theta_b1=0.002",
        "--sensor-noise",
        "theta_b2=0.002",
        "--sensor-noise",
        "theta_b1_dot=0.01",
        "--sensor-noise",
        "theta_b2_dot=0.01",
        "--sensor-noise",
        "r0_dot=0.01",
        "--sensor-noise",
        "alpha_dot=0.01",
        "--quantize",
        "theta_b1=0.001",
        "--estimator",
        "kalman",
    ];
    let (out_a, csv_a) = run(&noisy);
    assert!(out_a.contains("Kalman estimate, seed 1"), "{out_a}");
    let (_, csv_b) = run(&noisy);
    assert_eq!(csv_a, csv_b, "the same seed gives the same run");
    let mut seeded = noisy.to_vec();
    seeded.extend(["--seed", "2"]);
    let (_, csv_c) = run(&seeded);
    assert_ne!(csv_a, csv_c);
    // The recovery table of the sampled loop: the LQR rows only.
    let o = twbr(&[
        "simulate",
        "balance",
        "--model",
        "rigid_twbr",
        "--find-max-tilt",
        "--t-end",
        "3",
        "--dt",
        "0.01",
        "--tilt-resolution",
        "0.1",
        "--control-rate",
        "50",
        "--delay",
        "1",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8(o.stdout).unwrap();
    assert!(
        out.contains("Sampled LQR loop: discrete gain at 50 Hz, delay 1 sample."),
        "{out}"
    );
    let rows = out.lines().filter(|l| l.starts_with("| ")).count();
    assert_eq!(rows, 3, "{out}");
    assert!(!out.contains("| PD"), "{out}");
}

#[test]
fn bad_inputs_exit_2_with_one_line() {
    let q7 = zeros(7);
    let q4 = zeros(4);
    refused(
        &["linearize", "--q", "0,0,0,nan,0,0,0", "--qr-dot", &q4],
        2,
        "not a finite number",
    );
    refused(
        &["linearize", "--q", "0,0", "--qr-dot", &q4],
        2,
        "--q needs 7",
    );
    refused(&["linearize", "--qr-dot", &q4], 2, "--q is required");
    refused(
        &["linearize", "--q", &q7, "--qr-dot", &q4, "--u", "1"],
        2,
        "--u needs 2",
    );
    refused(
        &["linearize", "--model", "nope", "--q", &q7, "--qr-dot", &q4],
        2,
        "unknown model",
    );
    refused(
        &["trim", "--fix", "theta=0.1"],
        2,
        "'theta' is not a coordinate",
    );
    refused(&["trim", "--free", "tau"], 2, "'tau' is not a coordinate");
    refused(&["trim", "--fix", "r0_dot=inf"], 2, "not a finite number");
    refused(
        &["trim", "--fix", "r0_dot=1", "--free", "r0_dot"],
        2,
        "already fixed",
    );
    refused(
        &["trim", "--fix", "tau_l=0", "--fix", "tau_r=0"],
        2,
        "no operating point",
    );
    refused(
        &["trim", "--model", "rigid_twbr", "--set", "f_roll=1000"],
        2,
        "no operating point",
    );
    refused(&["trim", "--tol", "-1"], 2, "--tol must be positive");
    refused(&["trim", "--tol", "1e-300"], 1, "round-off");
    let lqr = ["lqr", "--q", q7.as_str(), "--qr-dot", q4.as_str()];
    let with = |extra: &[&'static str]| -> Vec<String> {
        lqr.iter().chain(extra).map(|s| s.to_string()).collect()
    };
    refused_owned(
        &with(&["--weights-state", "theta_b1=0"]),
        2,
        "weight must be positive",
    );
    refused_owned(
        &with(&["--weights-input", "tau_l=-2"]),
        2,
        "weight must be positive",
    );
    refused_owned(
        &with(&["--weights-state", "x=1"]),
        2,
        "not in the design states",
    );
    refused_owned(
        &with(&["--weights-state", "theta_b1"]),
        2,
        "expected NAME=W",
    );
    refused_owned(&with(&["--keep", "theta"]), 2, "not a coordinate");
    refused_owned(&with(&["--trimmed"]), 2, "do not give --q");
    refused_owned(
        &with(&["--keep", "x", "--keep", "phi_l", "--keep", "phi_r"]),
        2,
        "not stabilisable",
    );
    let dir = fresh_dir("bad");
    let d = dir.to_str().unwrap();
    for (args, needle) in [
        (vec!["--torque", "1,1"], "--torque does not apply"),
        (vec!["--compare"], "--compare does not apply"),
        (
            vec!["--torque-limit", "0"],
            "--torque-limit must be positive",
        ),
        (vec!["--push", "20,1"], "--push time 20"),
        (vec!["--push", "1"], "expected T,IMPULSE"),
        (
            vec!["--push", "1,1", "--push-along", "theta_b1"],
            "not a quasi-velocity",
        ),
        (
            vec!["--push-along", "theta_b1_dot"],
            "--push-along needs --push",
        ),
        (vec!["--init", "foo=1"], "unknown state name 'foo'"),
        (
            vec!["--model", "rigid_twbr", "--weights-state", "theta_b1=2"],
            "not in the design states",
        ),
        (
            vec!["--find-max-tilt", "--controller", "pd"],
            "do not give --controller",
        ),
        (vec!["--delay", "1"], "--delay needs --control-rate"),
        (
            vec!["--sensor-noise", "theta_b1=0.01"],
            "--sensor-noise needs --control-rate",
        ),
        (
            vec!["--estimator", "kalman"],
            "--estimator needs --control-rate",
        ),
        (
            vec!["--control-rate", "0"],
            "--control-rate must be positive",
        ),
        (
            vec!["--control-rate", "-50"],
            "--control-rate must be positive",
        ),
        (
            vec!["--control-rate", "300"],
            "whole number of output intervals",
        ),
        (
            vec!["--control-rate", "100", "--delay", "-1"],
            "--delay: '-1' is not a whole number",
        ),
        (
            vec!["--control-rate", "100", "--estimator", "kalman"],
            "--estimator kalman needs --sensor-noise",
        ),
        (
            vec!["--control-rate", "100", "--sensor-noise", "x=0.1"],
            "not in the design state",
        ),
        (
            vec!["--control-rate", "100", "--quantize", "theta_b1=0"],
            "STEP must be positive",
        ),
        (
            vec!["--control-rate", "100", "--controller", "pd"],
            "the PD law is continuous only",
        ),
        (
            vec![
                "--control-rate",
                "100",
                "--estimator",
                "kalman",
                "--sensor-noise",
                "theta_b1=0.01",
            ],
            "cannot observe",
        ),
    ] {
        let mut all = vec!["simulate", "balance", "--out", d];
        all.extend(args);
        refused(&all, 2, needle);
    }
    refused(
        &["simulate", "fall", "--controller", "lqr", "--out", d],
        2,
        "balance scenario only",
    );
    assert!(!dir.join("balance.csv").exists());
}

/// `twbr linearize` on the rigid robot, upright at rest, against the classical wheeled
/// inverted pendulum derived by hand (ℓ = h_b/2, J_w = j_wyy, wheels axisymmetric):
///
///   T = ½ (m_b + 2m_w + 2J_w/r²) ṙ0² + m_b ℓ cos θ ṙ0 θ̇ + ½ (m_b ℓ² + J_byy) θ̇²
///       + ½ I_z α̇² + …,   I_z = J_bzz + 2 J_wzz + 2 m_w (l/2)² + 2 J_w (l/(2r))²
///   U = m_b g ℓ cos θ;   input power τl((ṙ0 + l α̇/2)/r − θ̇) + τr((ṙ0 − l α̇/2)/r − θ̇)
///
/// so at θ = 0: M [r̈0; θ̈] = [0; m_b g ℓ θ] + [1/r, 1/r; −1, −1] u and
/// I_z α̈ = l/(2r) (τl − τr). The unstable pole is λ = √((M⁻¹)₂₂ m_b g ℓ).
#[test]
fn rigid_linearization_equals_the_hand_derived_pendulum() {
    let m = twbr_model::model("rigid_twbr").unwrap();
    let info = m.info();
    let p = info.default_params();
    let g = |n: &str| p[info.param_index(n).unwrap()];
    let (mb, mw, l, r, grav) = (g("m_b"), g("m_w"), g("l_b"), g("r_w"), g("g"));
    let ell = g("h_b") / 2.0;
    let (jw, jwz, jby, jbz) = (g("j_wyy"), g("j_wzz"), g("j_byy"), g("j_bzz"));
    let m11 = mb + 2.0 * mw + 2.0 * jw / (r * r);
    let (m12, m22) = (mb * ell, mb * ell * ell + jby);
    let det = m11 * m22 - m12 * m12;
    let inv = [[m22 / det, -m12 / det], [-m12 / det, m11 / det]];
    let iz = jbz + 2.0 * jwz + 2.0 * mw * (l / 2.0).powi(2) + 2.0 * jw * (l / (2.0 * r)).powi(2);
    let v = json(&[
        "linearize",
        "--model",
        "rigid_twbr",
        "--q",
        &zeros(6),
        "--qr-dot",
        &zeros(3),
    ]);
    let (a, b) = (matrix(&v["a"]), matrix(&v["b"]));
    // Rows 6, 7, 8: r0_dot, alpha_dot, theta_b_dot; column 3: theta_b.
    let close = |got: f64, want: f64, what: &str| {
        assert!(
            (got - want).abs() <= 1e-6 * want.abs().max(1e-3),
            "{what}: {got} vs {want}"
        );
    };
    close(a[6][3], inv[0][1] * mb * grav * ell, "∂r̈0/∂θ");
    close(a[8][3], inv[1][1] * mb * grav * ell, "∂θ̈/∂θ");
    for (b6, b8) in b[6].iter().zip(&b[8]) {
        close(*b6, inv[0][0] / r - inv[0][1], "∂r̈0/∂τ");
        close(*b8, inv[1][0] / r - inv[1][1], "∂θ̈/∂τ");
    }
    assert_eq!(b[6].len(), 2);
    close(b[7][0], l / (2.0 * r) / iz, "∂α̈/∂τl");
    close(b[7][1], -l / (2.0 * r) / iz, "∂α̈/∂τr");
    let lambda = (inv[1][1] * mb * grav * ell).sqrt();
    close(matrix(&v["eigenvalues"])[0][0], lambda, "unstable pole");
}

#[test]
fn lqr_writes_its_gain_as_a_c_header_or_nothing() {
    let dir = fresh_dir("c_header");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("gain.h");
    let p = path.to_string_lossy().to_string();
    let v = json(&[
        "lqr",
        "--model",
        "rigid_twbr",
        "--trimmed",
        "--dt",
        "0.01",
        "--c-header",
        &p,
    ]);
    let h = std::fs::read_to_string(&path).unwrap();
    let k0 = v["k"][0][0].as_f64().unwrap();
    assert!(
        h.contains(&format!("{{{k0:e}, ")),
        "K[0][0] = {k0:e} not in\n{h}"
    );
    assert!(h.contains("#define TWBR_RIGID_TWBR_GAIN_DT 1e-2"));
    // A folder that does not exist: exit 2 naming the flag, and no file anywhere.
    let bad = dir.join("missing/gain.h").to_string_lossy().to_string();
    refused(&["lqr", "--trimmed", "--c-header", &bad], 2, "--c-header");
    assert!(!dir.join("missing").exists());
}

/// `twbr lqr --sensitivity`: the eigenvalues in the order of `closed_loop_eigenvalues`, a
/// derivative per eigenvalue and parameter, the stable range (k can fall by about 60 %
/// before the loop designed at k = 25 goes unstable); without the flag, no new key; bad
/// names and `--dt` refused with exit 2.
#[test]
fn lqr_sensitivity_reports_derivatives_and_stable_ranges() {
    let v = json(&[
        "lqr",
        "--model",
        "flexible_twbr",
        "--trimmed",
        "--sensitivity",
        "k,c",
    ]);
    let s = &v["sensitivity"];
    let cl = v["closed_loop_eigenvalues"].as_array().unwrap();
    let e = s["eigenvalues"].as_array().unwrap();
    assert_eq!(cl.len(), e.len());
    for (a, b) in cl.iter().zip(e) {
        for i in 0..2 {
            let (x, y) = (a[i].as_f64().unwrap(), b[i].as_f64().unwrap());
            assert!((x - y).abs() < 1e-8 * (1.0 + x.abs()), "{a} vs {b}");
        }
    }
    let k = &s["parameters"]["k"];
    assert_eq!(k["d_eigenvalues"].as_array().unwrap().len(), e.len());
    let down = &k["stable_change"]["down"];
    assert_eq!(down["unstable_beyond"], true);
    let d = down["change"].as_f64().unwrap();
    assert!((0.5..0.7).contains(&d), "{d}");
    assert_eq!(
        s["parameters"]["c"]["stable_change"]["up"]["unstable_beyond"],
        false
    );
    let plain = json(&["lqr", "--model", "flexible_twbr", "--trimmed"]);
    assert!(plain.get("sensitivity").is_none());
    for args in [
        &["lqr", "--trimmed", "--sensitivity", "kk"][..],
        &["lqr", "--trimmed", "--dt", "0.01", "--sensitivity", "k"][..],
    ] {
        let o = twbr(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(o.stdout.is_empty());
        assert_eq!(String::from_utf8_lossy(&o.stderr).lines().count(), 1);
    }
}
