//! End-to-end tests of `twbr identify`: a `twbr simulate` run round-trips (the parameter
//! it was run with is recovered), parameters that enter only together are named
//! unidentifiable with the combination the data determine, and every bad record is
//! refused with exit 2 and one line naming the file, line and column.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn twbr(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_twbr"))
        .args(args)
        .output()
        .expect("run twbr")
}

fn dir(tag: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("identify-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A double pendulum released from a tilt with m_2 = 1.3 kg (default 0.5), written by
/// `twbr simulate` (Dopri5, not the identifier's integrator).
fn pendulum_run(tag: &str) -> PathBuf {
    let out = dir(tag);
    let o = twbr(&[
        "simulate",
        "--model",
        "double_pendulum",
        "--init",
        "theta_1=1.0",
        "--init",
        "theta_2=-0.5",
        "--set",
        "m_2=1.3",
        "--t-end",
        "1.5",
        "--dt",
        "0.01",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out.join("double_pendulum.csv")
}

fn identify(data: &Path, estimate: &str) -> Value {
    let o = twbr(&[
        "identify",
        "--model",
        "double_pendulum",
        "--data",
        data.to_str().unwrap(),
        "--estimate",
        estimate,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    assert_eq!(text.lines().count(), 1, "{text}");
    serde_json::from_str(&text).unwrap()
}

#[test]
fn a_simulation_round_trips() {
    let data = pendulum_run("round");
    let v = identify(&data, "m_2,l_1");
    let m2 = v["estimates"]["m_2"]["value"].as_f64().unwrap();
    let l1 = v["estimates"]["l_1"]["value"].as_f64().unwrap();
    assert!((m2 - 1.3).abs() < 1e-5, "m_2 = {m2}");
    assert!((l1 - 1.0).abs() < 1e-5, "l_1 = {l1}");
    assert_eq!(v["model"], "double_pendulum");
    assert_eq!(v["samples"], 151);
    assert_eq!(v["unidentifiable"], serde_json::json!([]));
    assert_eq!(v["correlation"].as_array().unwrap().len(), 2);
    assert!(v["method"].as_str().unwrap().contains("output error"));
}

/// Without inputs or damping, scaling both masses leaves the motion unchanged: neither is
/// determined, their ratio is (as the local combination m_1 − (m_1/m_2)·m_2 ≈ 0).
#[test]
fn masses_that_enter_only_as_a_ratio_are_unidentifiable() {
    let data = pendulum_run("ratio");
    let v = identify(&data, "m_1,m_2,g");
    assert_eq!(v["unidentifiable"], serde_json::json!(["m_1", "m_2"]));
    let g = v["estimates"]["g"]["value"].as_f64().unwrap();
    assert!((g - 9.81).abs() < 1e-5, "g = {g}");
    let c = &v["combinations"][0];
    assert_eq!(c["parameters"], serde_json::json!(["m_1", "m_2"]));
    let ratio = -c["coefficients"][1].as_f64().unwrap();
    assert!((ratio - 1.0 / 1.3).abs() < 1e-4, "m_1/m_2 = {ratio}");
    assert!(v["estimates"].get("m_1").is_none());
}

/// Each bad record: exit 2, one line `FILE:LINE:COL: …`, nothing on stdout.
#[test]
fn bad_records_are_refused_with_file_line_and_column() {
    let d = dir("bad");
    let rows = |n: usize| -> String {
        (0..n)
            .map(|i| format!("{},0,0,0,0,0,0,0,0,0,0,0,0,0\n", i as f64 * 0.01))
            .collect()
    };
    let header = "t,x,y,alpha,theta_b1,theta_b2,phi_l,phi_r,r0_dot,alpha_dot,theta_b1_dot,theta_b2_dot,tau_l,tau_r\n";
    let cases: Vec<(&str, String, &str, &str)> = vec![
        (
            "missing",
            format!(
                "t,theta_b1,tau_l\n{}",
                (0..20).map(|i| format!("{i},0,0\n")).collect::<String>()
            ),
            ":1:4:",
            "missing input column 'tau_r'",
        ),
        (
            "unknown",
            "t,theta_b9,tau_l,tau_r\n0,0,0,0\n".to_string(),
            ":1:2:",
            "unknown column 'theta_b9'",
        ),
        (
            "nan",
            format!("{header}{}0.5,0,0,0,NaN,0,0,0,0,0,0,0,0,0\n", rows(20)),
            ":22:5:",
            "non-finite",
        ),
        (
            "few",
            format!("{header}{}", rows(3)),
            ":5:1:",
            "too few samples",
        ),
        (
            "backwards",
            format!("{header}{}0.1,0,0,0,0,0,0,0,0,0,0,0,0,0\n", rows(20)),
            ":22:1:",
            "time must increase",
        ),
        (
            "text",
            format!("{header}0,0,0,0,zero,0,0,0,0,0,0,0,0,0\n"),
            ":2:5:",
            "'zero' is not a number",
        ),
        ("short", format!("{header}0,0,0\n"), ":2:4:", "3 fields"),
        (
            "empty-input",
            format!("{header}{}0.5,0,0,0,0,0,0,0,0,0,0,0,,0\n", rows(20)),
            ":22:13:",
            "empty 'tau_l' cell",
        ),
        (
            "empty-column",
            format!(
                "t,theta_b1,theta_b2,tau_l,tau_r\n{}",
                (0..20).map(|i| format!("{i},0,,0,0\n")).collect::<String>()
            ),
            ":1:3:",
            "column 'theta_b2' has no value in any row",
        ),
    ];
    for (name, text, at, what) in cases {
        let path = d.join(format!("{name}.csv"));
        std::fs::write(&path, text).unwrap();
        let p = path.to_str().unwrap();
        let o = twbr(&[
            "identify",
            "--model",
            "flexible_twbr",
            "--data",
            p,
            "--estimate",
            "k",
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(o.stdout.is_empty(), "{name}");
        assert_eq!(err.lines().count(), 1, "{name}: {err}");
        assert!(
            err.contains(&format!("{p}{at}")) && err.contains(what),
            "{name}: {err}"
        );
    }
    let path = d.join("ok.csv");
    std::fs::write(&path, format!("{header}{}", rows(20))).unwrap();
    let o = twbr(&[
        "identify",
        "--model",
        "flexible_twbr",
        "--data",
        path.to_str().unwrap(),
        "--estimate",
        "k,q",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--estimate: unknown parameter 'q'"), "{err}");
}

/// A bad `--inputs` or `--bias` value: exit 2, one line on stderr, nothing on stdout.
#[test]
fn bad_hold_and_bias_values_are_refused() {
    let d = dir("flags");
    let path = d.join("theta.csv");
    let rows: String = (0..20)
        .map(|i| format!("{},0,0,0\n", i as f64 * 0.01))
        .collect();
    std::fs::write(&path, format!("t,theta_b1,tau_l,tau_r\n{rows}")).unwrap();
    let p = path.to_str().unwrap();
    for (flag, value, what) in [
        (
            "--inputs",
            "cubic",
            "invalid value 'cubic' for '--inputs <INPUTS>'",
        ),
        (
            "--bias",
            "theta_b9",
            "--bias: 'theta_b9' is not a coordinate, quasi-velocity or --measure name",
        ),
        (
            "--bias",
            "theta_b2",
            "--bias: 'theta_b2' is not measured in any record; expected any of theta_b1",
        ),
        (
            "--bias",
            "theta_b1,theta_b1",
            "--bias: 'theta_b1' is given twice",
        ),
        (
            "--measure",
            "enc_l",
            "--measure 'enc_l': expected NAME=EXPR",
        ),
        (
            "--measure",
            "enc_l=phi_l-theta_b9",
            "--measure 'enc_l=phi_l-theta_b9': 'theta_b9' is not a coordinate or quasi-velocity",
        ),
        ("--measure", "enc_l=phi_l-phi_l", "'phi_l' appears twice"),
        ("--measure", "enc_l=2x*phi_l", "'2x' is not a number"),
        (
            "--measure",
            "theta_b1=phi_l",
            "'theta_b1' is already a state, an input or a --measure name",
        ),
        (
            "--noise",
            "theta_b1",
            "--noise: 'theta_b1': expected NAME=SIGMA",
        ),
        (
            "--noise",
            "theta_b1=-1",
            "the noise sigma must be a positive number",
        ),
        (
            "--noise",
            "theta_b2=1e-4",
            "--noise: 'theta_b2' is not measured in any record",
        ),
        (
            "--max-iterations",
            "0",
            "--max-iterations 0: must be at least 1",
        ),
        ("--data", p, "given twice"),
    ] {
        let o = twbr(&[
            "identify",
            "--model",
            "flexible_twbr",
            "--data",
            p,
            "--estimate",
            "k",
            flag,
            value,
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}: {err}");
        assert!(o.stdout.is_empty(), "{flag} {value}");
        assert_eq!(err.lines().count(), 1, "{flag} {value}: {err}");
        assert!(err.contains(what), "{flag} {value}: {err}");
    }
}

/// The wheel radius enters the velocity map Sᵀ as well as m and f: the rigid robot driven
/// open loop by constant torques (appended as input columns) gives r_w = 0.2 m back.
#[test]
fn the_wheel_radius_is_recovered_through_the_velocity_map() {
    let out = dir("radius");
    let o = twbr(&[
        "simulate",
        "--model",
        "rigid_twbr",
        "--torque",
        "0.3,0.1",
        "--init",
        "theta_b=0.05",
        "--set",
        "r_w=0.2",
        "--t-end",
        "1",
        "--dt",
        "0.01",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.join("rigid_twbr.csv")).unwrap();
    let mut lines = text.lines();
    let mut csv = format!("{},tau_l,tau_r\n", lines.next().unwrap());
    for l in lines {
        csv.push_str(&format!("{l},0.3,0.1\n"));
    }
    let data = out.join("with_torques.csv");
    std::fs::write(&data, csv).unwrap();
    let o = twbr(&[
        "identify",
        "--model",
        "rigid_twbr",
        "--data",
        data.to_str().unwrap(),
        "--estimate",
        "r_w",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let r = v["estimates"]["r_w"]["value"].as_f64().unwrap();
    assert!((r - 0.2).abs() < 1e-6, "r_w = {r}");
}

/// The protocol through the command: Hominid 1 with k, c, j_b1yy, j_b2yy off the defaults
/// by tens of percent, balanced by the LQR designed at the defaults plus a chirp, noise of
/// 1e-4 rad (1e-3 rad/s), 100 Hz for 6 s, written as CSV by the library's protocol
/// generator: `twbr identify` recovers the four within 5 % and 4 standard errors and names
/// the yaw inertia unidentifiable.
#[test]
fn the_protocol_recovers_hominid_1_through_the_command() {
    let model = twbr_model::model("flexible_twbr").unwrap();
    let (rec, p_true) = hominid_protocol(model, 100.0, 6.0, 11);
    let data = dir("protocol").join("hominid.csv");
    std::fs::write(&data, rec.csv(model)).unwrap();
    let o = twbr(&[
        "identify",
        "--model",
        "flexible_twbr",
        "--data",
        data.to_str().unwrap(),
        "--estimate",
        "k,c,j_b1yy,j_b2yy,j_b1zz",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_recovered(model, &v, &p_true);
    assert_eq!(v["unidentifiable"], serde_json::json!(["j_b1zz"]));
    assert_eq!(v["samples"], 600);
}

/// A multi-rate log: the protocol's record with the quasi-velocities measured at every
/// second sample and the pitch angles at every third (empty cells elsewhere) identifies
/// Hominid 1 as the full record does; `--noise` below the record's noise flags the channel.
#[test]
fn a_multi_rate_record_with_empty_cells_identifies_hominid_1() {
    let model = twbr_model::model("flexible_twbr").unwrap();
    let (mut rec, p_true) = hominid_protocol(model, 200.0, 4.0, 13);
    let nq = model.info().coordinates.len();
    let (b1, b2) = (3, 4); // theta_b1, theta_b2
    for (i, y) in rec.y.iter_mut().enumerate() {
        for (c, v) in y.iter_mut().enumerate() {
            let measured = if c >= nq {
                i % 2 == 0
            } else if c == b1 || c == b2 {
                i % 3 == 0
            } else {
                true
            };
            if !measured {
                *v = None;
            }
        }
    }
    let data = dir("multirate").join("hominid.csv");
    let csv = rec.csv(model);
    assert!(csv.lines().nth(2).unwrap().contains(",,"), "empty cells");
    std::fs::write(&data, csv).unwrap();
    let path = data.to_str().unwrap();
    let run = |extra: &[&str]| -> (Value, String) {
        let mut args = vec![
            "identify",
            "--model",
            "flexible_twbr",
            "--data",
            path,
            "--estimate",
            "k,c,j_b1yy,j_b2yy",
            "--quiet",
        ];
        args.extend(extra);
        let o = twbr(&args);
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(o.status.success(), "{err}");
        (serde_json::from_slice(&o.stdout).unwrap(), err)
    };
    let (v, err) = run(&[]);
    assert!(err.is_empty(), "white residuals: {err}");
    assert_recovered(model, &v, &p_true);
    assert_eq!(v["samples"], 800);
    // theta_b1's noise is 1e-4 rad; a datasheet value of 2e-5 rad flags it.
    let (v, err) = run(&["--noise", "theta_b1=2e-5,theta_b2=1e-4"]);
    let d: Vec<&Value> = v["diagnostics"].as_array().unwrap().iter().collect();
    let flagged = |n: &str| d.iter().find(|x| x["name"] == n).unwrap()["sigma_high"].clone();
    assert_eq!(flagged("theta_b1"), true, "{v}");
    assert_eq!(flagged("theta_b2"), false, "{v}");
    assert!(
        err.starts_with("twbr: warning: the residual sigma of theta_b1 is far above")
            && err.lines().count() == 1,
        "{err}"
    );
}

/// The parameters the protocol's "true" robot changes (factors on the defaults).
const TRUTH: [(&str, f64); 4] = [("k", 1.3), ("c", 0.7), ("j_b1yy", 1.25), ("j_b2yy", 0.8)];

/// The library protocol's closed-loop record of Hominid 1 ([`TRUTH`], noise 1e-4 rad),
/// and the true parameters.
fn hominid_protocol(
    model: &dyn twbr_model::DynModel,
    rate: f64,
    seconds: f64,
    seed: u64,
) -> (twbr_control::identify::Recording, Vec<f64>) {
    use twbr_control::identify::protocol::{record, Protocol};
    let spec = Protocol {
        truth: TRUTH.iter().map(|(n, f)| (n.to_string(), *f)).collect(),
        rate,
        sigma: 1e-4,
        seconds,
        chirp_amplitude: 0.4,
        chirp_hz: (0.2, 4.0),
        initial: vec![("theta_b1".into(), 0.02)],
        substeps: 8,
        seed,
    };
    record(model, &spec).unwrap()
}

/// Every parameter of [`TRUTH`] in `v` within 5 % and 4 standard errors of `p_true`.
fn assert_recovered(model: &dyn twbr_model::DynModel, v: &Value, p_true: &[f64]) {
    for (name, _) in TRUTH {
        let e = &v["estimates"][name];
        let (value, std) = (
            e["value"].as_f64().unwrap(),
            e["std_error"].as_f64().unwrap(),
        );
        let t = p_true[model.info().param_index(name).unwrap()];
        assert!(
            (value - t).abs() < 0.05 * t && (value - t).abs() < 4.0 * std,
            "{name}: {value} ± {std} vs {t}"
        );
    }
}
