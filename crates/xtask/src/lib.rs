//! The machinery behind `cargo xtask`: the Python venv, regeneration and freshness checks.

pub mod benchmarks;
pub mod regen;
pub mod scale;
pub mod venv;

use std::path::{Path, PathBuf};

/// The repository root: `TWBR_REPO_ROOT` when set (tests run regen on a scratch copy),
/// else two levels above this crate.
pub fn repo_root() -> PathBuf {
    if let Some(dir) = std::env::var_os("TWBR_REPO_ROOT") {
        return PathBuf::from(dir);
    }
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .nth(2)
        .expect("crates/xtask is two levels below the root")
        .to_path_buf()
}
