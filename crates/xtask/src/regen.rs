//! `cargo xtask regen [--check] [--force]`: model files → IR (Python) → Rust and C
//! (codegen), compared with and, unless checking, written over the committed files,
//! atomically.
//!
//! A model file whose committed IR records its current SHA-256 and that of the derive
//! package (`derive/twbr_derive/cache.py` defines both) is not derived again: Python
//! copies its IR unchanged, without loading CasADi, and codegen runs from it as usual.
//! `--force` derives every model.

use anyhow::{bail, Context, Result};
use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;
use twbr_codegen::{c::C_DIR, GENERATED_DIR, IR_DIR};

/// Files as `path relative to the root → contents`.
pub type Tree = BTreeMap<String, String>;

/// What a regeneration would change.
#[derive(Debug, Default, PartialEq, Eq)]
pub struct Changes {
    /// Files whose contents differ or that do not exist yet.
    pub stale: Vec<String>,
    /// Committed IR or generated files that no model produces any more.
    pub obsolete: Vec<String>,
}

impl Changes {
    /// True when the tree is up to date.
    pub fn is_empty(&self) -> bool {
        self.stale.is_empty() && self.obsolete.is_empty()
    }
}

fn read_dir_files(root: &Path, dir: &str, ext: &str) -> Result<Tree> {
    let mut out = Tree::new();
    let path = root.join(dir);
    if !path.exists() {
        return Ok(out);
    }
    for e in std::fs::read_dir(&path).with_context(|| format!("reading {dir}"))? {
        let p = e?.path();
        if p.extension().and_then(|x| x.to_str()) == Some(ext) {
            let name = p.file_name().and_then(|x| x.to_str()).unwrap_or_default();
            let rel = format!("{dir}/{name}");
            out.insert(
                rel,
                std::fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?,
            );
        }
    }
    Ok(out)
}

/// The committed IR files.
pub fn committed_ir(root: &Path) -> Result<Tree> {
    read_dir_files(root, IR_DIR, "json")
}

/// The committed generated files: the Rust modules and the C library.
pub fn committed_generated(root: &Path) -> Result<Tree> {
    let mut all = read_dir_files(root, GENERATED_DIR, "rs")?;
    all.extend(read_dir_files(root, C_DIR, "h")?);
    all.extend(read_dir_files(root, C_DIR, "c")?);
    Ok(all)
}

/// Rust and C generated from IR files (paths relative to the root), every model.
pub fn codegen(ir: &Tree) -> Result<Tree> {
    Ok(codegen_reusing(ir, &Tree::new())?.0)
}

/// Rust and C generated from IR files, reusing each committed model file whose stamp
/// names this codegen and its IR text (`twbr_codegen::stamp`); also the models generated,
/// with seconds each.
pub fn codegen_reusing(ir: &Tree, committed: &Tree) -> Result<(Tree, Vec<(String, f64)>)> {
    let files: Vec<(String, String)> = ir.iter().map(|(k, v)| (k.clone(), v.clone())).collect();
    let out = twbr_codegen::generate_reusing(&files, committed)
        .map_err(|e| anyhow::anyhow!("codegen: {e}"))?;
    Ok((out.files.into_iter().collect(), out.generated))
}

/// One line per model whose Rust and C were generated: `generated NAME: Rust and C in T s`.
pub fn print_generated(generated: &[(String, f64)]) {
    for (name, seconds) in generated {
        println!("generated {name}: Rust and C in {seconds:.2} s");
    }
}

/// Which models the Python step derives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Derivation {
    /// Only model files that changed, or whose IR is missing, stale or edited; the IR of
    /// the others is reused byte for byte (content hashes, `derive/twbr_derive/cache.py`).
    Changed,
    /// Every model (`cargo xtask regen --force`).
    All,
}

/// Runs the Python derivation of the changed models into a fresh IR tree (the IR of
/// unchanged ones is copied from the committed IR).
pub fn derive(root: &Path, python: &Path) -> Result<Tree> {
    derive_with(root, python, Derivation::Changed)
}

/// Runs the Python derivation into a fresh IR tree, of every model or the changed ones.
pub fn derive_with(root: &Path, python: &Path, mode: Derivation) -> Result<Tree> {
    let staging = tempfile::tempdir().context("creating a staging directory")?;
    let mut cmd = Command::new(python);
    cmd.args([
        "-m",
        "twbr_derive",
        "--models",
        "derive/models",
        "--root",
        ".",
    ])
    .arg("--out")
    .arg(staging.path());
    if mode == Derivation::Changed {
        cmd.args(["--reuse", IR_DIR]);
    }
    let out = cmd
        .current_dir(root)
        .env("PYTHONPATH", root.join("derive"))
        .env("PYTHONHASHSEED", "0")
        .env("PYTHONDONTWRITEBYTECODE", "1")
        .output()
        .context("running the derivation (python -m twbr_derive)")?;
    print!("{}", String::from_utf8_lossy(&out.stdout));
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        let msg = err
            .lines()
            .rev()
            .find(|l| l.starts_with("error: "))
            .map(|l| l.trim_start_matches("error: ").to_string())
            .unwrap_or_else(|| err.trim().to_string());
        bail!("derivation failed, no file was changed: {msg}");
    }
    let mut tree = Tree::new();
    for e in std::fs::read_dir(staging.path())? {
        let p = e?.path();
        let name = p
            .file_name()
            .and_then(|x| x.to_str())
            .unwrap_or_default()
            .to_string();
        tree.insert(format!("{IR_DIR}/{name}"), std::fs::read_to_string(&p)?);
    }
    Ok(tree)
}

/// Compares wanted files with the committed ones in the generated folders.
pub fn compare(root: &Path, wanted: &Tree, committed: &Tree) -> Changes {
    let _ = root;
    let mut c = Changes::default();
    for (path, text) in wanted {
        if committed.get(path) != Some(text) {
            c.stale.push(path.clone());
        }
    }
    for path in committed.keys() {
        if !wanted.contains_key(path) {
            c.obsolete.push(path.clone());
        }
    }
    c
}

/// Writes each file via a temporary file in its own folder and a rename, then removes
/// obsolete files. Nothing is written when any temporary file cannot be prepared.
pub fn apply(root: &Path, wanted: &Tree, changes: &Changes) -> Result<()> {
    let mut staged = Vec::new();
    for path in &changes.stale {
        let target = root.join(path);
        let tmp = crate::stage_file(&target, wanted[path].as_bytes())?;
        staged.push((tmp, target));
    }
    for (tmp, target) in staged {
        tmp.persist(&target)
            .with_context(|| format!("replacing {}", target.display()))?;
    }
    for path in &changes.obsolete {
        std::fs::remove_file(root.join(path))?;
    }
    Ok(())
}

/// All wanted files, deriving every model or only the changed ones, and the Rust and C
/// generated from their IR. With [`Derivation::Changed`] the Rust and C of a model whose IR
/// and codegen are unchanged are reused from `committed` (their stamps); with
/// [`Derivation::All`] everything is generated again.
pub fn wanted_with(root: &Path, python: &Path, mode: Derivation, committed: &Tree) -> Result<Tree> {
    let ir = derive_with(root, python, mode)?;
    let reuse = match mode {
        Derivation::Changed => committed,
        Derivation::All => &Tree::new(),
    };
    let (mut all, generated) = codegen_reusing(&ir, reuse)?;
    print_generated(&generated);
    all.extend(ir);
    Ok(all)
}

/// All committed IR and generated files.
pub fn committed(root: &Path) -> Result<Tree> {
    let mut all = committed_ir(root)?;
    all.extend(committed_generated(root)?);
    Ok(all)
}
