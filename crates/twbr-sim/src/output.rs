//! Writing output files so that a failed run leaves nothing that looks complete.
//!
//! Everything is rendered in memory first; each file is then written to a
//! temporary file in the target directory and renamed over its final name,
//! so a reader never sees a half-written file. The CSVs are renamed last:
//! a CSV on disk means its plots were written too.

use crate::error::SimError;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Creates `dir` (and its parents) and checks that files can be created in it.
pub fn prepare_dir(dir: &Path) -> Result<(), SimError> {
    let fail = |message: String| SimError::Output {
        path: dir.to_path_buf(),
        message,
    };
    if dir.exists() && !dir.is_dir() {
        return Err(fail("exists and is not a directory".into()));
    }
    std::fs::create_dir_all(dir).map_err(|e| fail(format!("cannot create directory: {e}")))?;
    tempfile::Builder::new()
        .prefix(".twbr-write-test")
        .tempfile_in(dir)
        .map_err(|e| fail(format!("cannot write in directory: {e}")))?;
    Ok(())
}

/// Writes each `(path, bytes)` atomically, in order (temporary file + rename).
pub fn write_files(files: &[(PathBuf, Vec<u8>)]) -> Result<(), SimError> {
    let mut staged = Vec::with_capacity(files.len());
    for (path, bytes) in files {
        let fail = |e: std::io::Error| SimError::Output {
            path: path.clone(),
            message: e.to_string(),
        };
        let dir = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let mut builder = tempfile::Builder::new();
        builder.prefix(".twbr-").suffix(".tmp");
        // Temporary files are private (0600) by default; the outputs are not.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o644));
        }
        let mut tmp = builder.tempfile_in(dir).map_err(fail)?;
        tmp.write_all(bytes).map_err(fail)?;
        tmp.as_file().sync_all().map_err(fail)?;
        staged.push((tmp, path));
    }
    // Only once every file is fully written are they renamed into place.
    for (tmp, path) in staged {
        tmp.persist(path).map_err(|e| SimError::Output {
            path: path.clone(),
            message: e.error.to_string(),
        })?;
    }
    Ok(())
}
