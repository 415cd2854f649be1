//! Calling the venv's Python for the scipy references of the control tests: the
//! interpreter is `$TWBR_PYTHON` (set by `cargo xtask test`), else the worktree's
//! `derive/.venv/bin/python`; matrices travel as JSON arrays of rows.
#![allow(dead_code)]

use nalgebra::DMatrix;
use serde_json::{json, Value};
use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Stdio};

/// The Python interpreter with scipy.
pub fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("TWBR_PYTHON") {
        return PathBuf::from(p);
    }
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../derive/.venv/bin/python");
    assert!(
        p.exists(),
        "no Python for the scipy comparison: set TWBR_PYTHON or create derive/.venv"
    );
    p
}

/// A matrix as a JSON array of rows.
pub fn rows(m: &DMatrix<f64>) -> Value {
    json!((0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect::<Vec<_>>())
        .collect::<Vec<_>>())
}

/// A JSON array of rows as a matrix.
pub fn mat(v: &Value) -> DMatrix<f64> {
    let r: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    DMatrix::from_fn(r.len(), r[0].len(), |i, j| r[i][j])
}

/// Runs `cmd` (a Python command) with `input` as JSON on stdin and returns the JSON it
/// prints; a failure names `what` and shows the script's stderr.
pub fn run_json(mut cmd: Command, input: &Value, what: &str) -> Value {
    let mut child = cmd
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start python");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.to_string().as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{what} failed ({}):\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Runs `script` with `input` as JSON on stdin and returns the JSON list it prints.
pub fn run_python(script: &str, input: Value) -> Vec<Value> {
    let mut cmd = Command::new(python());
    cmd.args(["-c", script]);
    serde_json::from_value(run_json(cmd, &input, "the scipy script")).unwrap()
}
