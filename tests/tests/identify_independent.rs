//! `twbr identify` on data it did not produce: a closed-loop record of Hominid 1 from
//! `derive/twbr_compare/independent_record.py` — Kane's equations (sympy.physics.mechanics)
//! integrated by scipy's DOP853, balanced by a discrete LQR designed there with scipy, a
//! chirp on both wheels, Gaussian sensor noise. The acceptance test of
//! docs/identification.md: k, c and the two pitch inertias within a few percent and a few
//! standard errors of the truth, and the yaw inertia named unidentifiable (the robot drives
//! straight).
//!
//! Torques that vary between samples: with `--controller continuous` the record's
//! controller is a continuous-time LQR on the true state, the torque logged at the sample
//! instants. `--inputs linear` recovers the parameters from it; the wrong hold
//! (`--inputs zoh`) on it, or `--inputs linear` on a record whose torques are held, is
//! flagged by the whiteness diagnostic on stderr.
//!
//! A real robot's log: a chassis gyro's pitch rate with a 0.01 rad/s bias and the two
//! wheel encoders (φ − θ_b1, `--measure`) only, a straight run and a turning run (a
//! differential chirp), the turning run's encoders logged at half the gyro's rate (empty
//! cells): the straight run alone cannot determine the yaw inertia, the two jointly
//! (`--data A --data B`) determine it, and everything comes back within a few percent and
//! 3 robust standard errors.
//!
//! The table of docs/identification.md (two noise levels, two sample rates):
//! `cargo test -p twbr-tests --release --test identify_independent -- --ignored --nocapture`.

mod binary;
mod common;

use common::root;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn python() -> PathBuf {
    match std::env::var_os("TWBR_PYTHON") {
        Some(p) => PathBuf::from(p),
        None => xtask::venv::ensure(&root()).expect("the Python venv"),
    }
}

/// Writes the record of `seconds` at `rate` Hz with noise `sigma` and the given
/// `controller` (discrete or continuous) into `dir`; returns its path and the truth.
fn make_record(
    dir: &Path,
    rate: f64,
    sigma: f64,
    seconds: f64,
    seed: u64,
    controller: &str,
) -> (PathBuf, Value) {
    let csv = dir.join(format!("record-{controller}.csv"));
    let (rate, sigma, seconds, seed) = (
        rate.to_string(),
        sigma.to_string(),
        seconds.to_string(),
        seed.to_string(),
    );
    let truth = independent_record(
        &csv,
        &[
            "--rate",
            &rate,
            "--sigma",
            &sigma,
            "--seconds",
            &seconds,
            "--seed",
            &seed,
            "--controller",
            controller,
        ],
    );
    (csv, truth)
}

/// Runs derive/twbr_compare/independent_record.py with `--out csv` and `args`; returns
/// the truth it prints.
fn independent_record(csv: &Path, args: &[&str]) -> Value {
    let out = Command::new(python())
        .args(["-m", "twbr_compare.independent_record", "--out"])
        .arg(csv)
        .args(args)
        .env("PYTHONPATH", root().join("derive"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "independent_record: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// `twbr identify` of k, c, j_b1yy, j_b2yy, j_b1zz on `csv` with `--inputs hold` (the
/// default where None): the JSON and stderr.
fn identify(csv: &Path, hold: Option<&str>) -> (Value, String) {
    match hold {
        Some(h) => identify_with(csv, &["--inputs", h]),
        None => identify_with(csv, &[]),
    }
}

/// `twbr identify` of k, c, j_b1yy, j_b2yy, j_b1zz on `csv` with the flags `extra`.
fn identify_with(csv: &Path, extra: &[&str]) -> (Value, String) {
    let mut flags = vec!["--quiet"];
    flags.extend(extra);
    identify_showing_progress(csv, &flags)
}

/// `twbr identify` of k, c, j_b1yy, j_b2yy, j_b1zz on `csv` with the flags `extra`, and
/// without `--quiet`.
fn identify_showing_progress(csv: &Path, extra: &[&str]) -> (Value, String) {
    let mut cmd = Command::new(binary::twbr());
    cmd.args(["identify", "--model", "flexible_twbr", "--data"])
        .arg(csv)
        .args(["--estimate", "k,c,j_b1yy,j_b2yy,j_b1zz"])
        .args(extra);
    let out = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "twbr identify: {err}");
    (serde_json::from_slice(&out.stdout).unwrap(), err)
}

/// The table rows of `r` against `truth`; the largest |error| / std error (white, and
/// robust) and the largest relative error.
fn errors(r: &Value, truth: &Value, label: &str) -> (f64, f64, f64) {
    assert_eq!(
        r["unidentifiable"],
        serde_json::json!(["j_b1zz"]),
        "straight-line driving cannot determine the yaw inertia: {r}"
    );
    let (mut worst_sigma, mut worst_robust, mut worst_rel) = (0.0f64, 0.0f64, 0.0f64);
    for name in ["k", "c", "j_b1yy", "j_b2yy"] {
        let t = truth["truth"][name].as_f64().unwrap();
        let e = &r["estimates"][name];
        let (v, s, sr) = (
            e["value"].as_f64().unwrap(),
            e["std_error"].as_f64().unwrap(),
            e["robust_std_error"].as_f64().unwrap(),
        );
        let err = v - t;
        println!(
            "| {label} | {name} | {t:.6} | {v:.6} | {:+.2} % | {s:.2e} | {sr:.2e} | {:.2} | {:.2} |",
            100.0 * err / t,
            err.abs() / s,
            err.abs() / sr
        );
        worst_sigma = worst_sigma.max(err.abs() / s);
        worst_robust = worst_robust.max(err.abs() / sr);
        worst_rel = worst_rel.max((err / t).abs());
    }
    (worst_sigma, worst_robust, worst_rel)
}

/// Records `seconds` at `rate` Hz with noise `sigma` (the discrete controller), identifies
/// with `twbr identify`, prints the table rows, and returns the largest |error| / std error
/// and the largest relative error.
fn record_and_identify(rate: f64, sigma: f64, seconds: f64, seed: u64) -> (f64, f64) {
    let dir = tempfile::tempdir().unwrap();
    let (csv, truth) = make_record(dir.path(), rate, sigma, seconds, seed, "discrete");
    let (r, _) = identify(&csv, None);
    let (s, _, rel) = errors(&r, &truth, &format!("{rate:.0} Hz | {sigma:.0e}"));
    (s, rel)
}

/// The channels the warning line names as not white.
fn coloured_channels(err: &str) -> Vec<String> {
    let line = err
        .lines()
        .find(|l| l.starts_with("twbr: warning: "))
        .unwrap_or_else(|| panic!("no warning on stderr: {err:?}"));
    assert_eq!(err.lines().count(), 1, "one line on stderr: {err}");
    let names = line
        .split("the residuals of ")
        .nth(1)
        .and_then(|s| s.split(" are not white").next())
        .unwrap_or_else(|| panic!("no channel named: {line}"));
    names.split(", ").map(String::from).collect()
}

#[test]
fn recovers_k_c_and_the_pitch_inertias_from_an_independent_simulator() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, truth) = make_record(dir.path(), 100.0, 1e-4, 6.0, 1, "discrete");
    let (r, err) = identify(&csv, None);
    assert!(r["method"].as_str().unwrap().contains("zero-order-hold"));
    let (sigmas, robust, rel) = errors(&r, &truth, "ZOH record, zoh");
    assert!(rel < 0.02, "largest relative error {:.2} %", 100.0 * rel);
    assert!(sigmas < 4.0, "largest error {sigmas:.2} standard errors");
    assert!(
        robust < 4.0,
        "largest error {robust:.2} robust standard errors"
    );
    assert!(
        err.is_empty(),
        "a correct model's residuals are white: {err}"
    );
    // The wrong hold on it: linear interpolation of torques that were held.
    let (r, err) = identify(&csv, Some("linear"));
    assert!(r["method"]
        .as_str()
        .unwrap()
        .contains("linearly interpolated"));
    let named = coloured_channels(&err);
    assert!(named.contains(&"theta_b2".to_string()), "{err}");
    let diag = r["diagnostics"].as_array().unwrap();
    let b2 = diag.iter().find(|d| d["name"] == "theta_b2").unwrap();
    assert_eq!(b2["white"], false, "{b2}");
    // A constant offset of 5 mrad on theta_b1 (a misaligned IMU): flagged without --bias,
    // estimated with it.
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    let col = header.split(',').position(|h| h == "theta_b1").unwrap();
    let mut biased = format!("{header}\n");
    for line in lines {
        let mut f: Vec<String> = line.split(',').map(String::from).collect();
        f[col] = format!("{:?}", f[col].parse::<f64>().unwrap() + 0.005);
        biased.push_str(&f.join(","));
        biased.push('\n');
    }
    let biased_csv = dir.path().join("biased.csv");
    std::fs::write(&biased_csv, biased).unwrap();
    let (_, err) = identify(&biased_csv, None);
    assert!(
        coloured_channels(&err).contains(&"theta_b1".to_string()),
        "{err}"
    );
    let (r, err) = identify_with(&biased_csv, &["--bias", "theta_b1"]);
    assert!(err.is_empty(), "the offset explains the data: {err}");
    let b = &r["biases"]["theta_b1"];
    let (v, s) = (
        b["value"].as_f64().unwrap(),
        b["robust_std_error"].as_f64().unwrap(),
    );
    println!("bias of theta_b1: truth 0.005, estimate {v:.7}, robust std error {s:.2e}");
    assert!((v - 0.005).abs() < 3.0 * s, "offset {v} ± {s}");
    let (_, _, rel) = errors(
        &r,
        &truth,
        "ZOH record + 5 mrad on theta_b1, --bias theta_b1",
    );
    assert!(rel < 0.02, "largest relative error {:.2} %", 100.0 * rel);
}

#[test]
fn a_torque_that_varies_between_samples_needs_the_linear_hold() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, truth) = make_record(dir.path(), 200.0, 2e-4, 6.0, 5, "continuous");
    let (r, err) = identify(&csv, Some("linear"));
    let (_, robust, rel) = errors(&r, &truth, "continuous record, linear");
    assert!(rel < 0.02, "largest relative error {:.2} %", 100.0 * rel);
    assert!(
        robust < 3.0,
        "largest error {robust:.2} robust standard errors"
    );
    assert!(
        err.is_empty(),
        "a correct model's residuals are white: {err}"
    );
    for d in r["diagnostics"].as_array().unwrap() {
        assert_eq!(d["verdict"], "white", "{d}");
    }
    // The default, zero-order hold, is the wrong one here: the warning names the pitch.
    let (r, err) = identify(&csv, None);
    errors(&r, &truth, "continuous record, zoh");
    let named = coloured_channels(&err);
    for ch in ["theta_b2", "theta_b2_dot"] {
        assert!(named.contains(&ch.to_string()), "{ch} not named: {err}");
    }
}

/// Writes an independent record of 6 s at 200 Hz (σ = 2e-4 rad, continuous controller)
/// with the extra options `extra` of independent_record.py as `dir/name.csv`.
fn make_log(dir: &Path, name: &str, seed: u64, extra: &[&str]) -> (PathBuf, Value) {
    let csv = dir.join(format!("{name}.csv"));
    let seed = seed.to_string();
    let mut args = vec!["--rate", "200", "--sigma", "2e-4", "--seconds", "6"];
    args.extend(["--seed", &seed, "--controller", "continuous"]);
    args.extend(extra);
    let truth = independent_record(&csv, &args);
    (csv, truth)
}

#[test]
fn a_gyro_with_a_bias_encoders_and_two_runs_determine_the_yaw_inertia_jointly() {
    let dir = tempfile::tempdir().unwrap();
    let sensors = [
        "--channels",
        "theta_b1_dot,enc_l,enc_r",
        "--gyro-bias",
        "0.01",
    ];
    let (straight, truth) = make_log(dir.path(), "straight", 11, &sensors);
    let turning_flags: Vec<&str> = sensors
        .iter()
        .copied()
        .chain(["--turn", "0.3", "--every", "enc_l=2,enc_r=2"])
        .collect();
    let (turning, _) = make_log(dir.path(), "turning", 12, &turning_flags);
    assert!(
        std::fs::read_to_string(&turning).unwrap().contains(",,"),
        "the turning run's encoders are logged at every second sample"
    );
    let flags = [
        "--measure",
        "enc_l=phi_l-theta_b1",
        "--measure",
        "enc_r=phi_r-theta_b1",
        "--bias",
        "theta_b1_dot",
        "--inputs",
        "linear",
    ];
    // The straight run alone: the yaw inertia is not determined.
    let (r, err) = identify_with(&straight, &flags);
    assert!(err.is_empty(), "white residuals: {err}");
    errors(&r, &truth, "gyro + encoders, straight run");
    // Both runs, one parameter set. The fit takes seconds: without --quiet it reports
    // each iteration on stderr.
    let mut joint: Vec<&str> = flags.to_vec();
    let turning_arg = turning.to_str().unwrap();
    joint.extend(["--data", turning_arg]);
    let (r, err) = identify_showing_progress(&straight, &joint);
    let progress: Vec<usize> = err
        .lines()
        .map(|l| {
            let rest = l
                .strip_prefix("twbr: identify: iteration ")
                .unwrap_or_else(|| panic!("only progress lines (white residuals): {l}"));
            assert!(rest.contains(", cost ") && rest.contains(", step "), "{l}");
            rest.split(',').next().unwrap().parse().unwrap()
        })
        .collect();
    assert!(!progress.is_empty(), "a fit of seconds shows its progress");
    assert!(progress.windows(2).all(|w| w[0] < w[1]), "{progress:?}");
    assert_eq!(r["unidentifiable"], serde_json::json!([]), "{r}");
    assert_eq!(r["records"].as_array().unwrap().len(), 2, "{r}");
    assert!(r["method"].as_str().unwrap().contains("2 records"), "{r}");
    // The yaw inertia of the truth is the model's default (independent_record.py scales
    // only k, c and the pitch inertias).
    let mut truth = truth.clone();
    let j_b1zz = ir_default("j_b1zz");
    truth["truth"]["j_b1zz"] = j_b1zz.into();
    for name in ["k", "c", "j_b1yy", "j_b2yy", "j_b1zz"] {
        let t = truth["truth"][name].as_f64().unwrap();
        let e = &r["estimates"][name];
        let (v, sr) = (
            e["value"].as_f64().unwrap(),
            e["robust_std_error"].as_f64().unwrap(),
        );
        println!(
            "| gyro + encoders, both runs | {name} | {t:.6} | {v:.6} | {:+.2} % | {:.2e} | {sr:.2e} | {:.2} |",
            100.0 * (v - t) / t,
            e["std_error"].as_f64().unwrap(),
            (v - t).abs() / sr
        );
        assert!(((v - t) / t).abs() < 0.05, "{name}: {v} against {t}");
        assert!((v - t).abs() < 3.0 * sr, "{name}: {v} ± {sr} against {t}");
    }
    let b = &r["biases"]["theta_b1_dot"];
    let (v, sr) = (
        b["value"].as_f64().unwrap(),
        b["robust_std_error"].as_f64().unwrap(),
    );
    println!("gyro bias: truth 0.01, estimate {v:.6} ± {sr:.1e}");
    assert!((v - 0.01).abs() < 3.0 * sr, "gyro bias {v} ± {sr}");
}

/// A controller faster than the log: the discrete LQR at 1 kHz on its own noisy samples,
/// the log at 200 Hz. With only the log's rows, the torque changes four times between
/// two rows, which neither hold describes: both fits are warned about. Logged at every
/// controller sample (torques only, the sensors' cells empty but at the 200 Hz rows: the
/// same sensor data), the zero-order hold is exact again.
#[test]
fn a_controller_faster_than_the_log_is_flagged_and_its_full_torque_log_fits() {
    let dir = tempfile::tempdir().unwrap();
    let full = dir.path().join("control-rate.csv");
    let truth = independent_record(
        &full,
        &[
            "--rate",
            "200",
            "--sigma",
            "2e-4",
            "--seconds",
            "4",
            "--seed",
            "5",
            "--controller-rate",
            "1000",
            "--log-control",
        ],
    );
    // The log a slower logger keeps: the rows with sensor values.
    let text = std::fs::read_to_string(&full).unwrap();
    let mut lines = text.lines();
    let mut sampled = format!("{}\n", lines.next().unwrap());
    for line in lines.filter(|l| !l.split(',').nth(1).unwrap().is_empty()) {
        sampled.push_str(line);
        sampled.push('\n');
    }
    let log = dir.path().join("log-rate.csv");
    std::fs::write(&log, &sampled).unwrap();
    assert_eq!(sampled.lines().count(), 801, "4 s at 200 Hz and the header");
    for hold in ["zoh", "linear"] {
        let (r, err) = identify(&log, Some(hold));
        errors(&r, &truth, &format!("1 kHz controller, 200 Hz log, {hold}"));
        let named = coloured_channels(&err);
        assert!(named.contains(&"theta_b2_dot".to_string()), "{hold}: {err}");
    }
    let (r, err) = identify(&full, None);
    assert_eq!(r["samples"], 4000, "{r}");
    assert!(err.is_empty(), "white residuals: {err}");
    let (_, robust, rel) = errors(&r, &truth, "1 kHz controller, torques at 1 kHz, zoh");
    assert!(rel < 0.01, "largest relative error {:.2} %", 100.0 * rel);
    assert!(
        robust < 3.0,
        "largest error {robust:.2} robust standard errors"
    );
}

/// A parameter's default from the committed IR of flexible_twbr.
fn ir_default(name: &str) -> f64 {
    let ir: Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("crates/twbr-model/ir/flexible_twbr.json")).unwrap(),
    )
    .unwrap();
    ir["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == name)
        .and_then(|p| p["default"].as_f64())
        .unwrap()
}

#[test]
#[ignore = "the table of docs/identification.md: four 10 s records"]
fn error_table_on_independent_data() {
    for (rate, sigma, seed) in [
        (100.0, 1e-4, 1),
        (100.0, 1e-3, 2),
        (500.0, 1e-4, 3),
        (500.0, 1e-3, 4),
    ] {
        let (sigmas, rel) = record_and_identify(rate, sigma, 10.0, seed);
        assert!(rel < 0.05, "{rate} Hz, σ {sigma}: {:.2} %", 100.0 * rel);
        assert!(
            sigmas < 4.0,
            "{rate} Hz, σ {sigma}: {sigmas:.2} standard errors"
        );
    }
}
