//! The dependency graph of ARCHITECTURE.md is the graph the manifests declare: a crate
//! that gains a dependency on another workspace crate the graph does not allow fails
//! here, naming the edge.
//!
//! Read from `cargo metadata --no-deps` (the workspace's own manifests, nothing built).

use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

mod common;

/// The allowed normal (and build) dependencies between workspace crates, as written in
/// ARCHITECTURE.md ("Dependency graph"). Each stage reads only the stage above it; the
/// CLI and the Python binding are the only crates that compose the runtime crates.
const ALLOWED: &[(&str, &[&str])] = &[
    ("twbr-model", &[]),
    ("twbr-codegen", &[]),
    ("twbr-plot", &[]),
    ("twbr-audit", &["twbr-model"]),
    ("twbr-anim", &["twbr-model"]),
    ("twbr-sim", &["twbr-model", "twbr-plot"]),
    ("twbr-control", &["twbr-model", "twbr-sim", "twbr-plot"]),
    (
        "twbr-cli",
        &[
            "twbr-model",
            "twbr-sim",
            "twbr-control",
            "twbr-audit",
            "twbr-plot",
            "twbr-anim",
        ],
    ),
    // The Python package: a binding over the runtime crates, composing them as the CLI
    // does (no physics of its own).
    (
        "twbr-py",
        &["twbr-model", "twbr-sim", "twbr-control", "twbr-anim"],
    ),
    ("xtask", &["twbr-codegen", "twbr-plot"]),
    ("twbr-tests", &[]),
];

/// Workspace crates whose tests may need Python (through xtask's venv): only the
/// workspace tests crate, so that every other crate's tests run without it.
const MAY_USE_XTASK_IN_TESTS: &[&str] = &["twbr-tests"];

struct Package {
    normal: BTreeSet<String>,
    dev: BTreeSet<String>,
}

fn workspace() -> BTreeMap<String, Package> {
    let out = Command::new(env!("CARGO"))
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .current_dir(common::root())
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "cargo metadata failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: Value = serde_json::from_slice(&out.stdout).expect("cargo metadata prints JSON");
    let packages = meta["packages"].as_array().expect("a package list");
    let names: BTreeSet<String> = packages
        .iter()
        .map(|p| p["name"].as_str().unwrap().to_string())
        .collect();
    packages
        .iter()
        .map(|p| {
            let mut pkg = Package {
                normal: BTreeSet::new(),
                dev: BTreeSet::new(),
            };
            for d in p["dependencies"].as_array().unwrap() {
                let name = d["name"].as_str().unwrap().to_string();
                if !names.contains(&name) {
                    continue; // a crates.io dependency
                }
                match d["kind"].as_str() {
                    Some("dev") => pkg.dev.insert(name),
                    _ => pkg.normal.insert(name),
                };
            }
            (p["name"].as_str().unwrap().to_string(), pkg)
        })
        .collect()
}

#[test]
fn every_workspace_crate_depends_only_on_what_the_graph_allows() {
    let ws = workspace();
    let allowed: BTreeMap<&str, &[&str]> = ALLOWED.iter().copied().collect();
    let mut wrong = Vec::new();
    for (name, pkg) in &ws {
        let Some(ok) = allowed.get(name.as_str()) else {
            wrong.push(format!(
                "{name} is not in the dependency graph of ARCHITECTURE.md (add it to ALLOWED)"
            ));
            continue;
        };
        for dep in &pkg.normal {
            if !ok.contains(&dep.as_str()) {
                wrong.push(format!("{name} → {dep} is not allowed"));
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    assert!(
        ws.len() >= 8,
        "expected the whole workspace, got {}",
        ws.len()
    );
}

#[test]
fn the_simulator_knows_nothing_of_the_audit() {
    let ws = workspace();
    for name in ["twbr-sim", "twbr-control"] {
        let pkg = &ws[name];
        assert!(
            !pkg.normal.contains("twbr-audit") && !pkg.dev.contains("twbr-audit"),
            "{name} depends on twbr-audit: printed equations reach it as a DynModel"
        );
    }
}

#[test]
fn only_the_workspace_tests_use_xtask_and_so_python() {
    let ws = workspace();
    for (name, pkg) in &ws {
        if pkg.dev.contains("xtask") && !MAY_USE_XTASK_IN_TESTS.contains(&name.as_str()) {
            panic!("{name} has a dev-dependency on xtask: its tests would need Python");
        }
    }
}

#[test]
fn the_allowed_graph_has_no_cycle() {
    let allowed: BTreeMap<&str, &[&str]> = ALLOWED.iter().copied().collect();
    fn visit<'a>(
        n: &'a str,
        g: &BTreeMap<&'a str, &'a [&'a str]>,
        path: &mut Vec<&'a str>,
    ) -> Result<(), String> {
        if path.contains(&n) {
            return Err(format!("{} → {n}", path.join(" → ")));
        }
        path.push(n);
        for d in g.get(n).copied().unwrap_or(&[]) {
            visit(d, g, path)?;
        }
        path.pop();
        Ok(())
    }
    for n in allowed.keys() {
        visit(n, &allowed, &mut Vec::new()).unwrap();
    }
}
