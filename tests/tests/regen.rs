//! `cargo xtask regen` on a scratch copy of the repository: `--check` names stale files
//! when a model, the derive package or a generated file (IR or Rust) changed without
//! regen, an unchanged model is not derived again, and a broken model changes no file.
//! It needs Python (the derivation), so it lives in this crate rather than in xtask.

mod binary;

use std::path::{Path, PathBuf};
use std::process::Command;

fn real_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

fn python() -> PathBuf {
    match std::env::var_os("TWBR_PYTHON") {
        Some(p) => PathBuf::from(p),
        None => xtask::venv::ensure(&real_root()).expect("the Python venv"),
    }
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let name = e.file_name();
        if name == ".venv"
            || name == "__pycache__"
            || name == ".pytest_cache"
            || name == ".mypy_cache"
            || name == ".ruff_cache"
        {
            continue;
        }
        let (src, dst) = (e.path(), to.join(&name));
        if src.is_dir() {
            copy_dir(&src, &dst);
        } else {
            std::fs::copy(&src, &dst).unwrap();
        }
    }
}

/// A scratch root holding what regen reads and writes, without the segmented trunk's
/// family (derive/models/segmented_twbr.py, N = 1 … 32: most of a full derivation's time;
/// the real tree's `regen --check` and generated_is_fresh cover it): its model file and its
/// files are left out, and the list of models (`generated/mod.rs`) written for the rest.
fn scratch() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let real = real_root();
    copy_dir(&real.join("derive"), &dir.path().join("derive"));
    for generated in [
        "crates/twbr-model/ir",
        "crates/twbr-model/src/generated",
        "crates/twbr-model/c",
    ] {
        copy_dir(&real.join(generated), &dir.path().join(generated));
        for e in std::fs::read_dir(dir.path().join(generated)).unwrap() {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap().to_string_lossy().to_string();
            if name.starts_with("segmented_twbr") || name.starts_with("twbr_segmented_twbr") {
                std::fs::remove_file(p).unwrap();
            }
        }
    }
    std::fs::remove_file(dir.path().join("derive/models/segmented_twbr.py")).unwrap();
    let (ok, text) = xtask(dir.path(), &["codegen"]);
    assert!(
        ok && generated(&text).is_empty()
            && text.contains("updated crates/twbr-model/src/generated/mod.rs"),
        "{text}"
    );
    dir
}

fn xtask(root: &Path, args: &[&str]) -> (bool, String) {
    let out = Command::new(binary::xtask())
        .args(args)
        .env("TWBR_REPO_ROOT", root)
        .env("TWBR_PYTHON", python())
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.success(), text)
}

fn snapshot(root: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files = Vec::new();
    for dir in [
        "crates/twbr-model/ir",
        "crates/twbr-model/src/generated",
        "crates/twbr-model/c",
    ] {
        for e in std::fs::read_dir(root.join(dir)).unwrap() {
            let p = e.unwrap().path();
            files.push((p.clone(), std::fs::read(&p).unwrap()));
        }
    }
    files.sort();
    files
}

/// True when the output says the model was derived (not reused).
fn derived(text: &str, model: &str) -> bool {
    text.contains(&format!(
        "derived {model} from derive/models/{model}.py in "
    ))
}

/// The models whose Rust and C the output says were generated (not reused by their stamps).
fn generated(text: &str) -> Vec<&str> {
    text.lines()
        .filter_map(|l| l.strip_prefix("generated ")?.split(':').next())
        .collect()
}

/// True when the output says the model's IR was reused without deriving it.
fn reused(text: &str, model: &str) -> bool {
    text.contains(&format!(
        "unchanged {model} from derive/models/{model}.py: IR reused"
    ))
}

#[test]
fn check_passes_on_an_unchanged_copy_without_deriving() {
    let dir = scratch();
    for args in [&["regen", "--check"][..], &["regen"][..]] {
        let (ok, text) = xtask(dir.path(), args);
        assert!(ok, "{args:?}: {text}");
        assert!(text.contains("up to date"), "{text}");
        for model in ["flexible_twbr", "rigid_twbr"] {
            assert!(reused(&text, model) && !derived(&text, model), "{text}");
        }
        assert!(
            generated(&text).is_empty(),
            "{args:?}: codegen ran although every stamp is current:\n{text}"
        );
    }
}

#[test]
fn force_derives_every_model_and_changes_nothing_when_fresh() {
    let dir = scratch();
    let before = snapshot(dir.path());
    let (ok, text) = xtask(dir.path(), &["regen", "--force"]);
    assert!(ok, "{text}");
    for model in ["flexible_twbr", "rigid_twbr"] {
        assert!(derived(&text, model) && !reused(&text, model), "{text}");
    }
    assert!(text.contains("up to date"), "{text}");
    assert_eq!(
        before,
        snapshot(dir.path()),
        "a forced regen of fresh files changed them"
    );
}

#[test]
fn check_fails_when_the_derive_package_changes_and_regen_fixes_it() {
    let dir = scratch();
    let f = dir.path().join("derive/twbr_derive/checks.py");
    let mut src = std::fs::read_to_string(&f).unwrap();
    src.push_str("\n# an edit of the derive package\n");
    std::fs::write(&f, src).unwrap();
    let (ok, text) = xtask(dir.path(), &["regen", "--check"]);
    assert!(
        !ok,
        "regen --check passed after a derive package edit:\n{text}"
    );
    for model in ["flexible_twbr", "rigid_twbr"] {
        assert!(derived(&text, model), "{text}");
        assert!(
            text.contains(&format!(
                "crates/twbr-model/ir/{model}.json is not up to date"
            )),
            "{text}"
        );
    }
    let (ok, text) = xtask(dir.path(), &["regen"]);
    assert!(ok, "{text}");
    let (ok, text) = xtask(dir.path(), &["regen", "--check"]);
    assert!(ok, "{text}");
    assert!(reused(&text, "flexible_twbr"), "{text}");
}

#[test]
fn check_fails_when_an_ir_file_is_edited_by_hand() {
    let dir = scratch();
    let f = dir.path().join("crates/twbr-model/ir/rigid_twbr.json");
    let text = std::fs::read_to_string(&f).unwrap();
    let edited = text.replacen("\"mul\"", "\"add\"", 1);
    assert_ne!(text, edited);
    std::fs::write(&f, edited).unwrap();
    let (ok, out) = xtask(dir.path(), &["regen", "--check"]);
    assert!(!ok, "regen --check passed on an edited IR file:\n{out}");
    assert!(
        derived(&out, "rigid_twbr") && reused(&out, "flexible_twbr"),
        "{out}"
    );
    assert!(
        out.contains("crates/twbr-model/ir/rigid_twbr.json is not up to date"),
        "{out}"
    );
}

#[test]
fn a_deleted_model_leaves_obsolete_files_and_a_new_one_is_derived() {
    let dir = scratch();
    let models = dir.path().join("derive/models");
    let rigid = std::fs::read_to_string(models.join("rigid_twbr.py")).unwrap();
    std::fs::remove_file(models.join("rigid_twbr.py")).unwrap();
    let renamed = rigid.replacen("\"rigid_twbr\"", "\"rigid_copy\"", 1);
    assert_ne!(rigid, renamed);
    std::fs::write(models.join("rigid_copy.py"), renamed).unwrap();
    let (ok, text) = xtask(dir.path(), &["regen", "--check"]);
    assert!(!ok, "{text}");
    assert!(
        derived(&text, "rigid_copy") && reused(&text, "flexible_twbr"),
        "{text}"
    );
    for f in [
        "crates/twbr-model/ir/rigid_twbr.json is produced by no model any more",
        "crates/twbr-model/src/generated/rigid_twbr.rs is produced by no model any more",
        "crates/twbr-model/c/twbr_rigid_twbr.c is produced by no model any more",
        "crates/twbr-model/c/twbr_rigid_copy.h is not up to date",
        "crates/twbr-model/ir/rigid_copy.json is not up to date",
    ] {
        assert!(text.contains(f), "{text}");
    }
}

#[test]
fn check_fails_when_a_model_changes_without_regen_and_regen_fixes_it() {
    let dir = scratch();
    let model = dir.path().join("derive/models/flexible_twbr.py");
    let src = std::fs::read_to_string(&model).unwrap();
    let changed = src.replacen("\"k\", \"N*m/rad\", 25.0", "\"k\", \"N*m/rad\", 26.0", 1);
    assert_ne!(src, changed, "the test edit must change the model");
    std::fs::write(&model, changed).unwrap();
    let before = snapshot(dir.path());
    let (ok, text) = xtask(dir.path(), &["regen", "--check"]);
    assert!(!ok, "regen --check passed on a changed model:\n{text}");
    assert!(
        text.contains("crates/twbr-model/ir/flexible_twbr.json is not up to date"),
        "{text}"
    );
    assert!(
        text.contains("crates/twbr-model/src/generated/flexible_twbr.rs is not up to date"),
        "{text}"
    );
    assert_eq!(before, snapshot(dir.path()), "--check changed files");
    let (ok, text) = xtask(dir.path(), &["regen"]);
    assert!(ok, "{text}");
    assert!(
        text.contains("updated crates/twbr-model/ir/flexible_twbr.json"),
        "{text}"
    );
    assert!(
        reused(&text, "rigid_twbr"),
        "only the edited model is derived: {text}"
    );
    assert_eq!(
        generated(&text),
        ["flexible_twbr", "flexible_twbr_rolling"],
        "only the edited file's models are generated again: {text}"
    );
    let (ok, text) = xtask(dir.path(), &["regen", "--check"]);
    assert!(ok, "{text}");
}

#[test]
fn a_changed_codegen_stamp_regenerates_that_model_and_force_regenerates_all() {
    let dir = scratch();
    let f = dir.path().join("crates/twbr-model/c/twbr_rigid_twbr.h");
    let text = std::fs::read_to_string(&f).unwrap();
    let old = twbr_codegen::stamp::CODEGEN_SHA256;
    let edited = text.replacen(old, &"0".repeat(64), 1);
    assert_ne!(text, edited, "the header carries this codegen's stamp");
    std::fs::write(&f, edited).unwrap();
    let (ok, out) = xtask(dir.path(), &["codegen", "--check"]);
    assert!(
        !ok,
        "a file stamped by another codegen passed --check:\n{out}"
    );
    assert!(
        out.contains("crates/twbr-model/c/twbr_rigid_twbr.h is not up to date"),
        "{out}"
    );
    let (ok, out) = xtask(dir.path(), &["codegen"]);
    assert!(ok, "{out}");
    assert_eq!(std::fs::read_to_string(&f).unwrap(), text);
    let (ok, out) = xtask(dir.path(), &["codegen", "--force"]);
    assert!(ok && out.contains("up to date"), "{out}");
}

#[test]
fn check_fails_when_a_generated_file_is_edited_by_hand() {
    let dir = scratch();
    let f = dir
        .path()
        .join("crates/twbr-model/src/generated/rigid_twbr.rs");
    let mut text = std::fs::read_to_string(&f).unwrap();
    text.push_str("\n// a hand edit\n");
    std::fs::write(&f, text).unwrap();
    for args in [&["regen", "--check"][..], &["codegen", "--check"][..]] {
        let (ok, out) = xtask(dir.path(), args);
        assert!(!ok, "{args:?} passed on an edited file:\n{out}");
        assert!(
            out.contains("crates/twbr-model/src/generated/rigid_twbr.rs is not up to date"),
            "{out}"
        );
    }
}

#[test]
fn a_broken_model_changes_no_file() {
    let dir = scratch();
    // Break one model (an undeclared symbol), and make another one stale, so a
    // non-atomic regen would write the stale one before failing.
    let rigid = dir.path().join("derive/models/rigid_twbr.py");
    let src = std::fs::read_to_string(&rigid).unwrap();
    let stale = src.replacen("DEPTH = 20.0,", "DEPTH = 21.0,", 1);
    assert_ne!(src, stale);
    std::fs::write(&rigid, stale).unwrap();
    let flex = dir.path().join("derive/models/flexible_twbr.py");
    let src = std::fs::read_to_string(&flex).unwrap();
    let broken = src.replacen(
        "mdl.potential(\"waist spring U^E\", k / 2 * (th2 - th1) ** 2)",
        "mdl.potential(\"waist spring U^E\", k / 2 * (th2 - th1) ** 2 + ca.SX.sym(\"zeta\"))",
        1,
    );
    assert_ne!(src, broken);
    std::fs::write(&flex, broken).unwrap();
    let before = snapshot(dir.path());
    let (ok, text) = xtask(dir.path(), &["regen"]);
    assert!(!ok, "regen passed with a broken model:\n{text}");
    assert!(text.contains("derive/models/flexible_twbr.py"), "{text}");
    assert!(text.contains("zeta"), "{text}");
    assert!(text.contains("no file was changed"), "{text}");
    assert_eq!(before, snapshot(dir.path()), "a failed regen changed files");
}
