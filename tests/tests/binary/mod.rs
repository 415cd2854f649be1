//! The workspace's binaries (`twbr`, `xtask`) for the tests of this crate, which cannot use
//! `CARGO_BIN_EXE_*` (that exists only for a binary of the crate under test).
//!
//! A test executable lives in `target/<profile>/deps/`; the binaries of the same build are
//! in `target/<profile>/`. The first call in a test process runs
//! `cargo build -p <package> --bin <name>` with that profile and target folder, so the
//! binary is there and up to date (a no-op when it is). This does not deadlock: `cargo test`
//! releases the build folder's lock before it runs the test executables.
#![allow(dead_code)]

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Mutex, OnceLock};

/// `target/<profile>`, the folder holding this test executable's `deps/`.
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("the test executable's path");
    exe.parent()
        .and_then(Path::parent)
        .expect("a test executable in target/<profile>/deps")
        .to_path_buf()
}

/// The path of binary `name` of workspace package `package`, built for this test profile.
pub fn path(package: &str, name: &str) -> PathBuf {
    static BUILT: OnceLock<Mutex<HashMap<String, PathBuf>>> = OnceLock::new();
    let mut built = BUILT.get_or_init(Default::default).lock().unwrap();
    if let Some(p) = built.get(name) {
        return p.clone();
    }
    let dir = profile_dir();
    let bin = dir.join(format!("{name}{}", std::env::consts::EXE_SUFFIX));
    // `cargo xtask test` builds the workspace's binaries with its tests, with the features
    // of that build; building them again here with `-p` alone would resolve other features
    // and rebuild the crates below them.
    if std::env::var_os("TWBR_PREBUILT_BINARIES").is_some() && bin.exists() {
        built.insert(name.to_string(), bin.clone());
        return bin;
    }
    let target = dir.parent().expect("target/<profile> has a parent");
    let profile = dir.file_name().unwrap().to_string_lossy().to_string();
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.args(["build", "--quiet", "-p", package, "--bin", name])
        .arg("--target-dir")
        .arg(target)
        .current_dir(env!("CARGO_MANIFEST_DIR"));
    match profile.as_str() {
        "debug" => {}
        "release" => {
            cmd.arg("--release");
        }
        other => {
            cmd.args(["--profile", other]);
        }
    }
    let status = cmd.status().expect("running cargo build");
    assert!(
        status.success(),
        "cargo build -p {package} --bin {name} failed ({status})"
    );
    assert!(bin.exists(), "{} was not built", bin.display());
    built.insert(name.to_string(), bin.clone());
    bin
}

/// The `twbr` command line.
pub fn twbr() -> PathBuf {
    path("twbr-cli", "twbr")
}

/// The `cargo xtask` binary.
pub fn xtask() -> PathBuf {
    path("xtask", "xtask")
}
