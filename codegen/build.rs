//! The codegen's own content hash, `TWBR_CODEGEN_SHA256` (read by `stamp::CODEGEN_SHA256`):
//! SHA-256 of the Rust sources under `src/` (hidden files and the unit tests, `tests.rs`,
//! left out: they do not change what is generated), of this crate's `Cargo.toml` and
//! `build.rs`, of the root manifest's `[workspace.dependencies]` entries of its dependencies
//! (their versions and features, e.g. serde_json's `float_roundtrip`) and of the locked
//! versions of every package (`Cargo.lock`'s `[[package]]` entries) whose name is one of
//! them. Generated files record it, so a changed generator regenerates them all.

use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("reading {}: {e}", dir.display()))
        .map(|e| e.expect("a directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        let name = p.file_name().map(|n| n.to_string_lossy().to_string());
        let name = name.unwrap_or_default();
        if name.starts_with('.') {
            continue;
        }
        if p.is_dir() {
            files(&p, out);
        } else if name.ends_with(".rs") && name != "tests.rs" {
            out.push(p);
        }
    }
}

/// The names of this crate's `[dependencies]` (not dev- or build-dependencies).
fn dependency_names(manifest: &str) -> Vec<String> {
    let mut names = Vec::new();
    let mut inside = false;
    for line in manifest.lines().map(str::trim) {
        if let Some(table) = line.strip_prefix("[dependencies.") {
            names.push(table.trim_end_matches(']').to_string());
            inside = false;
        } else if line.starts_with('[') {
            inside = line == "[dependencies]";
        } else if inside && !line.starts_with('#') {
            if let Some((name, _)) = line.split_once('=') {
                names.push(name.trim().to_string());
            }
        }
    }
    names
}

/// The `name version` of each locked package whose name is in `names`, sorted.
fn locked_versions(lock: &str, names: &[String]) -> Vec<String> {
    let mut out = Vec::new();
    for block in lock.split("[[package]]") {
        let field = |key: &str| {
            block.lines().find_map(|l| {
                l.strip_prefix(key)
                    .and_then(|v| v.trim().strip_prefix('='))
                    .map(|v| v.trim().trim_matches('"').to_string())
            })
        };
        if let (Some(name), Some(version)) = (field("name"), field("version")) {
            if names.contains(&name) {
                out.push(format!("{name} {version}"));
            }
        }
    }
    out.sort();
    out
}

/// The lines of the root manifest's `[workspace.dependencies]` that declare one of `names`.
fn workspace_entries(root_manifest: &str, names: &[String]) -> Vec<String> {
    let mut out = Vec::new();
    let mut inside = false;
    for line in root_manifest.lines().map(str::trim) {
        if line.starts_with('[') {
            inside = line == "[workspace.dependencies]";
        } else if inside {
            if let Some((name, _)) = line.split_once('=') {
                if names.iter().any(|n| n == name.trim()) {
                    out.push(line.to_string());
                }
            }
        }
    }
    out
}

fn main() {
    let dir = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let lock_path = dir.join("../Cargo.lock");
    let root_manifest = dir.join("../Cargo.toml");
    println!("cargo:rerun-if-changed=src");
    println!("cargo:rerun-if-changed=Cargo.toml");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed={}", lock_path.display());
    println!("cargo:rerun-if-changed={}", root_manifest.display());
    let mut hasher = Sha256::new();
    let mut paths = Vec::new();
    files(&dir.join("src"), &mut paths);
    paths.push(dir.join("Cargo.toml"));
    paths.push(dir.join("build.rs"));
    for p in &paths {
        let rel = p
            .strip_prefix(&dir)
            .unwrap_or(p)
            .to_string_lossy()
            .replace('\\', "/");
        let bytes = std::fs::read(p).unwrap_or_else(|e| panic!("reading {}: {e}", p.display()));
        hasher.update(format!("{rel} {}\n", bytes.len()));
        hasher.update(&bytes);
    }
    let manifest = std::fs::read_to_string(dir.join("Cargo.toml")).expect("codegen/Cargo.toml");
    let names = dependency_names(&manifest);
    // Outside the workspace (a packaged crate) there is neither: the manifest's pins stand.
    if let Ok(root) = std::fs::read_to_string(&root_manifest) {
        for line in workspace_entries(&root, &names) {
            hasher.update(format!("workspace {line}\n"));
        }
    }
    if let Ok(lock) = std::fs::read_to_string(&lock_path) {
        for line in locked_versions(&lock, &names) {
            hasher.update(format!("locked {line}\n"));
        }
    }
    let hex: String = hasher
        .finalize()
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    println!("cargo:rustc-env=TWBR_CODEGEN_SHA256={hex}");
}
