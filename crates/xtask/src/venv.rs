//! The derivation's Python environment: `derive/.venv`, from the pinned
//! `derive/requirements.txt`, created or updated only when the pins change.

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use std::process::Command;

const STAMP: &str = ".twbr-requirements.txt";

/// The venv's Python interpreter.
pub fn python(root: &Path) -> PathBuf {
    root.join("derive/.venv/bin/python")
}

/// The interpreter to derive with: `TWBR_PYTHON` when set (an existing venv), else the
/// project venv, created or updated as needed.
pub fn interpreter(root: &Path) -> Result<PathBuf> {
    match std::env::var_os("TWBR_PYTHON") {
        Some(p) => Ok(PathBuf::from(p)),
        None => ensure(root),
    }
}

/// Creates or updates the venv when `requirements.txt` differs from what it was built from.
pub fn ensure(root: &Path) -> Result<PathBuf> {
    let venv = root.join("derive/.venv");
    let req_path = root.join("derive/requirements.txt");
    let req = std::fs::read_to_string(&req_path)
        .with_context(|| format!("reading {}", req_path.display()))?;
    let py = python(root);
    if py.exists() && std::fs::read_to_string(venv.join(STAMP)).ok().as_deref() == Some(&req) {
        return Ok(py);
    }
    eprintln!(
        "xtask: setting up the Python venv in derive/.venv (pinned: derive/requirements.txt)"
    );
    let host = ["python3", "python"]
        .into_iter()
        .find(|p| Command::new(p).arg("--version").output().is_ok())
        .context("no python3 on PATH: the derivation step needs Python ≥ 3.11")?;
    if !py.exists() {
        run(
            Command::new(host).args(["-m", "venv"]).arg(&venv),
            "python3 -m venv",
        )?;
    }
    run(
        Command::new(&py)
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--disable-pip-version-check",
                "-r",
            ])
            .arg(&req_path),
        "pip install -r derive/requirements.txt",
    )?;
    std::fs::write(venv.join(STAMP), req)?;
    Ok(py)
}

fn run(cmd: &mut Command, what: &str) -> Result<()> {
    let status = cmd.status().with_context(|| format!("starting {what}"))?;
    if !status.success() {
        bail!("{what} failed ({status})");
    }
    Ok(())
}
