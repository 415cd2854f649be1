//! `twbr audit` end to end: formats, `--out` (atomic, no partial output on
//! error) and the exit codes of a user's mistake.

use std::path::PathBuf;
use std::process::{Command, Output};

fn twbr(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_twbr"))
        .args(args)
        .output()
        .expect("run twbr")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("twbr-audit-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn json_to_stdout_has_entries_and_checks() {
    let out = twbr(&["audit", "--format", "json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let entries = v["entries"].as_array().unwrap();
    assert_eq!(entries.len(), 18);
    let m13 = entries.iter().find(|e| e["name"] == "m13").unwrap();
    assert_eq!(m13["verdict"], "differs");
    assert!(v["checks"]
        .as_array()
        .unwrap()
        .iter()
        .any(|c| c["name"] == "eq17-rolling"));
}

#[test]
fn markdown_is_the_default_and_out_writes_the_file() {
    let d = scratch("md");
    let path = d.join("audit.md");
    let out = twbr(&["audit", "--out", path.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stdout.is_empty(), "nothing on stdout with --out");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("# Audit of the appendix (26)–(30)"));
    assert!(text.contains("| entry | verdict | summary |"));
    // Only the report is left in the directory (the temporary file was renamed).
    let names: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn latex_is_a_standalone_document() {
    let out = twbr(&["audit", "--format", "latex"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.starts_with("\\documentclass"));
    assert!(text.trim_end().ends_with("\\end{document}"));
}

#[test]
fn a_bad_format_is_a_usage_error() {
    let out = twbr(&["audit", "--format", "pdf"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    assert!(String::from_utf8_lossy(&out.stderr).contains("pdf"));
}

#[test]
fn an_unwritable_out_is_a_usage_error_without_output() {
    let d = scratch("bad");
    let missing = d.join("no-such-dir").join("audit.md");
    let out = twbr(&["audit", "--out", missing.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--out") && err.contains("does not exist"),
        "{err}"
    );
    let out = twbr(&["audit", "--out", d.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "a directory is not a file name");
    let _ = std::fs::remove_dir_all(&d);
}
