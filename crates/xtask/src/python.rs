//! `cargo xtask python [--release] [--test]`: the Python package `twbr` (crates/twbr-py)
//! built with cargo and staged as an importable folder, for the test command and the
//! benchmark, without pip or maturin.
//!
//! 1. `cargo build -p twbr-py [--release]` with `PYO3_BUILD_EXTENSION_MODULE=1` (what maturin
//!    sets: the module does not link libpython); or, with `--prebuilt` (the test command),
//!    the cdylib the workspace's Rust test build made (`target/debug/deps/lib_twbr.so`:
//!    twbr-py's integration test makes cargo build its library, with the workspace's
//!    features, so nothing below it is compiled again).
//! 2. `target/python/<profile>/twbr/`: the package's Python files (crates/twbr-py/python/twbr)
//!    and the cdylib as `_twbr.abi3.so`; put `target/python/<profile>` on `PYTHONPATH`.
//! 3. With `--test`: pytest of crates/twbr-py/tests with the venv's interpreter.
//!
//! `pip install ./crates/twbr-py` (maturin, release) is what a user runs instead.

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The cargo profile of the build: dev (the test command) or release (the benchmark).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Profile {
    Dev,
    Release,
}

impl Profile {
    fn folder(self) -> &'static str {
        match self {
            Profile::Dev => "debug",
            Profile::Release => "release",
        }
    }
}

/// The cargo target folder of the workspace (`CARGO_TARGET_DIR` or `<root>/target`).
pub fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"))
}

/// The cdylib that the workspace's dev test build made (twbr-py's integration test makes
/// cargo build the library, with the workspace's features), when it is newer than every
/// source of the crate.
pub fn prebuilt(root: &Path) -> Result<PathBuf> {
    let lib = target_dir(root).join("debug/deps/lib_twbr.so");
    let built = std::fs::metadata(&lib)
        .and_then(|m| m.modified())
        .with_context(|| format!("{} is missing: run the Rust tests first", lib.display()))?;
    let src = root.join("crates/twbr-py/src");
    for entry in std::fs::read_dir(&src)? {
        let path = entry?.path();
        if std::fs::metadata(&path)?.modified()? > built {
            bail!(
                "{} is older than {}: run the Rust tests first",
                lib.display(),
                path.display()
            );
        }
    }
    Ok(lib)
}

/// Builds the native module (or takes the test build's, `prebuilt`) and stages the
/// package; returns the folder to put on `PYTHONPATH`.
pub fn build(root: &Path, profile: Profile, prebuilt_lib: bool) -> Result<PathBuf> {
    let lib = if prebuilt_lib {
        prebuilt(root)?
    } else {
        compile(root, profile)?
    };
    stage(root, profile, &lib)
}

/// `cargo build -p twbr-py` in `profile`; the cdylib's path.
fn compile(root: &Path, profile: Profile) -> Result<PathBuf> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(root)
        .args([
            "build",
            "-p",
            "twbr-py",
            "--message-format=json-render-diagnostics",
        ])
        .env("PYO3_BUILD_EXTENSION_MODULE", "1")
        .stdout(Stdio::piped());
    if profile == Profile::Release {
        cmd.arg("--release");
    }
    let out = cmd.output().context("running cargo build -p twbr-py")?;
    if !out.status.success() {
        bail!("cargo build -p twbr-py failed ({})", out.status);
    }
    cdylib(&String::from_utf8_lossy(&out.stdout)).context("cargo build -p twbr-py named no cdylib")
}

/// `target/python/<profile>/twbr`: the package's Python files and the cdylib `lib`.
fn stage(root: &Path, profile: Profile, lib: &Path) -> Result<PathBuf> {
    let stage = target_dir(root).join("python").join(profile.folder());
    let pkg = stage.join("twbr");
    if pkg.exists() {
        std::fs::remove_dir_all(&pkg).with_context(|| format!("removing {}", pkg.display()))?;
    }
    std::fs::create_dir_all(&pkg)?;
    let src = root.join("crates/twbr-py/python/twbr");
    for entry in std::fs::read_dir(&src).with_context(|| format!("reading {}", src.display()))? {
        let path = entry?.path();
        if path.is_file() {
            std::fs::copy(&path, pkg.join(path.file_name().context("a file name")?))?;
        }
    }
    std::fs::copy(lib, pkg.join("_twbr.abi3.so"))
        .with_context(|| format!("copying {}", lib.display()))?;
    Ok(stage)
}

/// The cdylib's path from cargo's JSON messages (the `compiler-artifact` of twbr-py).
fn cdylib(messages: &str) -> Option<PathBuf> {
    messages
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter(|m| m["reason"] == "compiler-artifact")
        .filter(|m| {
            m["target"]["kind"]
                .as_array()
                .is_some_and(|k| k.iter().any(|k| k == "cdylib"))
        })
        .flat_map(|m| {
            m["filenames"]
                .as_array()
                .cloned()
                .unwrap_or_default()
                .into_iter()
                .filter_map(|f| f.as_str().map(PathBuf::from))
                .collect::<Vec<_>>()
        })
        .find(|f| f.extension().is_some_and(|e| e == "so" || e == "dylib"))
}

/// The environment of the package's tests: the staged package and derive/ (the
/// independent Kane derivation) on `PYTHONPATH`, one OpenBLAS thread.
pub fn test_env(root: &Path, stage: &Path) -> Vec<(String, String)> {
    let path = std::env::join_paths([stage.to_path_buf(), root.join("derive")])
        .map(|p| p.to_string_lossy().into_owned())
        .unwrap_or_default();
    vec![
        ("PYTHONPATH".into(), path),
        ("PYTHONHASHSEED".into(), "0".into()),
        ("OPENBLAS_NUM_THREADS".into(), "1".into()),
    ]
}

/// `cargo xtask python [--release] [--prebuilt] [--test]`.
pub fn run(root: &Path, profile: Profile, prebuilt: bool, test: bool) -> Result<()> {
    let stage = build(root, profile, prebuilt)?;
    println!("xtask: the package twbr is staged in {}", stage.display());
    if !test {
        return Ok(());
    }
    let py = crate::venv::ensure(root)?;
    let mut cmd = Command::new(&py);
    cmd.current_dir(root)
        .args(["-m", "pytest", "-q", "crates/twbr-py/tests"])
        .envs(test_env(root, &stage));
    // The command line the tests compare with: the dev build's (the Rust tests built it).
    let twbr = target_dir(root).join("debug/twbr");
    if twbr.exists() && std::env::var_os("TWBR_BIN").is_none() {
        cmd.env("TWBR_BIN", &twbr);
    }
    let status = cmd.status().context("running pytest")?;
    if !status.success() {
        bail!("the package's tests failed ({status})");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cdylib_is_read_from_cargos_messages() {
        let msgs = r#"{"reason":"compiler-artifact","target":{"kind":["lib"]},"filenames":["/t/libx.rlib"]}
{"reason":"compiler-artifact","target":{"kind":["cdylib"]},"filenames":["/t/debug/lib_twbr.so"]}
{"reason":"build-finished","success":true}"#;
        assert_eq!(cdylib(msgs), Some(PathBuf::from("/t/debug/lib_twbr.so")));
        assert_eq!(cdylib("{\"reason\":\"build-finished\"}"), None);
    }
}
