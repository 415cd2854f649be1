//! The machinery behind `cargo xtask`: the Python venv, regeneration and freshness checks,
//! the firmware in QEMU.

pub mod benchmarks;
pub mod debian;
pub mod firmware;
pub mod fmu_bench;
pub mod peers;
pub mod python;
pub mod python_bench;
pub mod regen;
pub mod scale;
pub mod section;
pub mod steps;
pub mod testplan;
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

/// Prepares `bytes` for `path` in a temporary file in the same folder (created if needed),
/// readable like a committed file (0644, not tempfile's private 0600); `persist` it to
/// replace `path` atomically. Nothing is replaced until then.
pub fn stage_file(path: &Path, bytes: &[u8]) -> anyhow::Result<tempfile::NamedTempFile> {
    use anyhow::Context;
    let dir = path.parent().context("a file without folder")?;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut builder = tempfile::Builder::new();
    builder.prefix(".xtask-").suffix(".tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o644));
    }
    let mut tmp = builder.tempfile_in(dir)?;
    std::io::Write::write_all(&mut tmp, bytes)?;
    Ok(tmp)
}

/// Writes a file through a temporary file in the same folder and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    use anyhow::Context;
    stage_file(path, bytes)?
        .persist(path)
        .with_context(|| format!("replacing {}", path.display()))?;
    Ok(())
}
