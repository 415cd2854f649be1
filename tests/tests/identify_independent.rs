//! `twbr identify` on data it did not produce: a closed-loop record of Hominid 1 from
//! `derive/twbr_compare/independent_record.py` — Kane's equations (sympy.physics.mechanics)
//! integrated by scipy's DOP853, balanced by a discrete LQR designed there with scipy, a
//! chirp on both wheels, Gaussian sensor noise. The acceptance test of
//! docs/identification.md: k, c and the two pitch inertias within a few percent and a few
//! standard errors of the truth, and the yaw inertia named unidentifiable (the robot drives
//! straight).
//!
//! The table of docs/identification.md (two noise levels, two sample rates):
//! `cargo test -p twbr-tests --release --test identify_independent -- --ignored --nocapture`.

mod binary;
mod common;

use common::root;
use serde_json::Value;
use std::path::PathBuf;
use std::process::Command;

fn python() -> PathBuf {
    match std::env::var_os("TWBR_PYTHON") {
        Some(p) => PathBuf::from(p),
        None => xtask::venv::ensure(&root()).expect("the Python venv"),
    }
}

/// Records `seconds` at `rate` Hz with noise `sigma`, identifies k, c, j_b1yy, j_b2yy and
/// j_b1zz with `twbr identify`, prints the table rows, and returns the largest
/// |error| / std error and the largest relative error.
fn record_and_identify(rate: f64, sigma: f64, seconds: f64, seed: u64) -> (f64, f64) {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("record.csv");
    let out = Command::new(python())
        .args(["-m", "twbr_compare.independent_record", "--out"])
        .arg(&csv)
        .args(["--rate", &rate.to_string(), "--sigma", &sigma.to_string()])
        .args([
            "--seconds",
            &seconds.to_string(),
            "--seed",
            &seed.to_string(),
        ])
        .env("PYTHONPATH", root().join("derive"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "independent_record: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let truth: Value = serde_json::from_slice(&out.stdout).unwrap();
    let out = Command::new(binary::twbr())
        .args(["identify", "--model", "flexible_twbr", "--data"])
        .arg(&csv)
        .args(["--estimate", "k,c,j_b1yy,j_b2yy,j_b1zz"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "twbr identify: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        r["unidentifiable"],
        serde_json::json!(["j_b1zz"]),
        "straight-line driving cannot determine the yaw inertia: {r}"
    );
    let (mut worst_sigma, mut worst_rel) = (0.0f64, 0.0f64);
    for name in ["k", "c", "j_b1yy", "j_b2yy"] {
        let t = truth["truth"][name].as_f64().unwrap();
        let e = &r["estimates"][name];
        let (v, s) = (
            e["value"].as_f64().unwrap(),
            e["std_error"].as_f64().unwrap(),
        );
        let err = v - t;
        println!(
            "| {rate:.0} Hz | {sigma:.0e} | {name} | {t:.6} | {v:.6} | {:+.2} % | {s:.2e} | {:.2} |",
            100.0 * err / t,
            err.abs() / s
        );
        worst_sigma = worst_sigma.max(err.abs() / s);
        worst_rel = worst_rel.max((err / t).abs());
    }
    (worst_sigma, worst_rel)
}

#[test]
fn recovers_k_c_and_the_pitch_inertias_from_an_independent_simulator() {
    let (sigmas, rel) = record_and_identify(100.0, 1e-4, 6.0, 1);
    assert!(rel < 0.02, "largest relative error {:.2} %", 100.0 * rel);
    assert!(sigmas < 4.0, "largest error {sigmas:.2} standard errors");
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
