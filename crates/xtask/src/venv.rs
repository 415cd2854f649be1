//! The derivation's Python environment: `derive/.venv`, from the pinned requirement files,
//! created or updated only when the pins change.
//!
//! Two sets: [`Requirements::Derive`] (`derive/requirements.txt`: CasADi, sympy, numpy —
//! what `cargo xtask regen` needs) and [`Requirements::Dev`] (also
//! `derive/requirements-dev.txt`: pytest, ruff, mypy and scipy, for `cargo xtask test`).
//! A stamp per file in the venv (`.twbr-<file>`) records the text it was installed from,
//! so a regen after a test run installs nothing, and a test run after a regen installs
//! only what the dev pins add.

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Which requirement files the venv must satisfy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Requirements {
    /// `derive/requirements.txt`: the derivation (`cargo xtask regen`).
    Derive,
    /// That and `derive/requirements-dev.txt`: the tests, linters and the scipy references.
    Dev,
}

impl Requirements {
    fn files(self) -> &'static [&'static str] {
        match self {
            Requirements::Derive => &["derive/requirements.txt"],
            Requirements::Dev => &["derive/requirements.txt", "derive/requirements-dev.txt"],
        }
    }
}

/// The venv's Python interpreter.
pub fn python(root: &Path) -> PathBuf {
    root.join("derive/.venv/bin/python")
}

/// The interpreter to derive with: `TWBR_PYTHON` when set (an existing venv), else the
/// project venv with the derivation's pins, created or updated as needed.
pub fn interpreter(root: &Path) -> Result<PathBuf> {
    match std::env::var_os("TWBR_PYTHON") {
        Some(p) => Ok(PathBuf::from(p)),
        None => ensure_for(root, Requirements::Derive),
    }
}

/// The venv with every pin (tests included), created or updated as needed.
pub fn ensure(root: &Path) -> Result<PathBuf> {
    ensure_for(root, Requirements::Dev)
}

/// The stamp of a requirement file inside the venv.
fn stamp(venv: &Path, file: &str) -> PathBuf {
    let name = Path::new(file).file_name().expect("a file name");
    venv.join(format!(".twbr-{}", name.to_string_lossy()))
}

/// Creates or updates the venv when one of `req`'s files differs from the text it was
/// installed from (its stamp).
pub fn ensure_for(root: &Path, req: Requirements) -> Result<PathBuf> {
    let venv = root.join("derive/.venv");
    let py = python(root);
    let mut texts = Vec::new();
    for f in req.files() {
        let text = std::fs::read_to_string(root.join(f))
            .with_context(|| format!("reading {}", root.join(f).display()))?;
        texts.push((stamp(&venv, f), text));
    }
    let current = |(s, t): &(PathBuf, String)| std::fs::read_to_string(s).ok().as_ref() == Some(t);
    if py.exists() && texts.iter().all(current) {
        return Ok(py);
    }
    eprintln!(
        "xtask: setting up the Python venv in derive/.venv (pinned: {})",
        req.files().join(", ")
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
    let mut pip = Command::new(&py);
    pip.args([
        "-m",
        "pip",
        "install",
        "--quiet",
        "--disable-pip-version-check",
    ]);
    for f in req.files() {
        pip.arg("-r").arg(root.join(f));
    }
    run(
        &mut pip,
        &format!("pip install -r {}", req.files().join(" -r ")),
    )?;
    for (s, t) in &texts {
        std::fs::write(s, t)?;
    }
    Ok(py)
}

fn run(cmd: &mut Command, what: &str) -> Result<()> {
    let status = cmd.status().with_context(|| format!("starting {what}"))?;
    if !status.success() {
        bail!("{what} failed ({status})");
    }
    Ok(())
}
