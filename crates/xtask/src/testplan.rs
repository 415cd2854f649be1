//! What `cargo xtask test` runs: its steps, in two lanes, with their CPU budgets
//! (`steps`). The budgets and the reasons for them are the table of docs/testing.md.

use crate::steps::{Lane, Step};
use std::path::Path;

/// The set-up before the lanes (the venv from the pins, pdflatex, Chromium and QEMU from
/// Debian's packages and the firmware's Rust target when missing), measured as one step.
pub const SETUP: &str = "set-up (venv, pdflatex, chromium, qemu, thumbv7em target)";
/// Its CPU budget, in seconds.
pub const SETUP_BUDGET: f64 = 300.0;

/// The step of the workspace's tests, whose build the Python package's step reuses.
pub const RUST_TESTS: &str = "rust tests, snapshots, fuzz run (cargo nextest run --workspace)";

/// The step of the Python package's tests.
pub const PYTHON_PACKAGE: &str = "python package (cargo xtask python --prebuilt --test: the test build's cdylib, pytest crates/twbr-py/tests)";

/// `PYO3_BUILD_EXTENSION_MODULE=1` for every cargo step: the binding's cdylib is an
/// extension module (no libpython linked), as maturin builds it, and pyo3's build script
/// sees the same environment in every step (else it reruns and pyo3 compiles again).
const PYO3_ENV: (&str, &str) = ("PYO3_BUILD_EXTENSION_MODULE", "1");

/// A step running Rust tests with `args` (packages, features, targets): by cargo-nextest
/// when it is installed (every test its own process, the tests of all binaries spread over
/// the cores), else by `cargo test`. The binaries the tests call are the ones this build
/// makes (`TWBR_PREBUILT_BINARIES`, tests/tests/binary), and the Python references run
/// OpenBLAS on one thread (small matrices; its idle threads otherwise spin on the other
/// core).
fn tests_step(name: &str, budget: f64, cargo: &str, args: &[&str], env: &[(&str, &str)]) -> Step {
    let nextest = std::process::Command::new(cargo)
        .args(["nextest", "--version"])
        .output()
        .is_ok_and(|o| o.status.success());
    // Without nextest, `cargo test` of the same targets; the doc tests have their own step.
    let mut all: Vec<&str> = if nextest {
        vec!["nextest", "run", "--no-fail-fast"]
    } else {
        vec![
            "test",
            "--no-fail-fast",
            "--lib",
            "--bins",
            "--tests",
            "--examples",
        ]
    };
    all.extend(args);
    Step::new(name, budget, cargo, &all).env(env).env(&[
        ("TWBR_PREBUILT_BINARIES", "1"),
        ("OPENBLAS_NUM_THREADS", "1"),
        PYO3_ENV,
    ])
}

/// The lanes of the test command: the Rust build and tests in the first, the Python checks
/// and the firmware (its own workspace and target folder) in the second.
/// The check of the opt-in member N = 32.
const SEGMENTS_32: &str =
    "segmented_twbr_n32 compiles (cargo check -p twbr-model --features segments-32)";

pub fn plan(root: &Path, py: &str, test_env: &[(&str, &str)]) -> Vec<Lane> {
    let derive = root.join("derive").to_string_lossy().to_string();
    let penv: &[(&str, &str)] = &[
        ("PYTHONPATH", &derive),
        ("PYTHONHASHSEED", "0"),
        ("OPENBLAS_NUM_THREADS", "1"),
    ];
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let xtask = std::env::current_exe()
        .map(|p| p.to_string_lossy().to_string())
        .unwrap_or_else(|_| "xtask".into());
    let rust = vec![
        Step::new(
            "rust format (cargo fmt --check)",
            10.0,
            &cargo,
            &["fmt", "--all", "--", "--check"],
        ),
        // The scale report's figure is built only with its feature: lint and test it too.
        Step::new(
            "rust lint (clippy -D warnings)",
            480.0,
            &cargo,
            &[
                "clippy",
                "--workspace",
                "--all-targets",
                "--features",
                "xtask/scale-report",
                "--",
                "-D",
                "warnings",
            ],
        )
        .env(&[PYO3_ENV]),
        // A check for the host; the firmware step builds it without std for the real
        // target (thumbv7em, release).
        Step::new(
            "twbr-model without std (cargo check -p twbr-model --no-default-features)",
            40.0,
            &cargo,
            &["check", "-p", "twbr-model", "--no-default-features"],
        ),
        tests_step(
            RUST_TESTS,
            1100.0,
            &cargo,
            &["--workspace", "--features", "xtask/scale-report"],
            test_env,
        ),
        Step::new(
            "rust doc tests (cargo test --doc --workspace)",
            20.0,
            &cargo,
            &[
                "test",
                "--doc",
                "--workspace",
                "--features",
                "xtask/scale-report",
            ],
        )
        .env(test_env)
        .env(&[PYO3_ENV]),
        // The opt-in member segmented_twbr_n32 (twbr-model's feature segments-32), which no
        // default build compiles: checked here (its 15 MB of Rust type-checked, 77 s of
        // CPU). Its numerical tests (the five test binaries, 5 min of CPU: twbr-model at
        // opt-level 2 with N = 32 and every crate above it compiled again) are a slow check
        // outside the command (docs/testing.md); the same emitters' output is tested at
        // N = 1 … 16 here, and `regen --force --check` derives N = 32 again.
        Step::new(
            SEGMENTS_32,
            120.0,
            &cargo,
            &["check", "-p", "twbr-model", "--features", "segments-32"],
        ),
        Step::new(
            "freshness (cargo xtask regen --check)",
            5.0,
            &xtask,
            &["regen", "--check"],
        ),
    ];
    let mypy = [
        "-m",
        "mypy",
        "derive/twbr_derive",
        "derive/twbr_compare",
        "derive/twbr_export",
        "derive/models",
        "derive/tests",
        "crates/twbr-py/python",
        "crates/twbr-py/tests",
    ];
    let side = vec![
        Step::new(
            "python format (ruff format --check)",
            5.0,
            py,
            &[
                "-m",
                "ruff",
                "format",
                "--check",
                "derive",
                "crates/twbr-py",
            ],
        )
        .env(penv),
        Step::new(
            "python lint (ruff check)",
            5.0,
            py,
            &["-m", "ruff", "check", "derive", "crates/twbr-py"],
        )
        .env(penv),
        Step::new("python types (mypy)", 20.0, py, &mypy).env(penv),
        Step::new(
            "python tests (pytest)",
            120.0,
            py,
            &["-m", "pytest", "-q", "derive/tests"],
        )
        .env(penv),
        // Its own workspace and target folder (QEMU and the Rust target come from the
        // set-up). The walk-through test of docs/control.md runs it too, at the same time
        // in the other lane: cargo's lock on firmware/target makes one wait for the other.
        Step::new(
            "firmware in QEMU (cargo xtask firmware)",
            300.0,
            &xtask,
            &["firmware"],
        ),
        // Every model derived and generated again, compared with the committed files: the
        // parallel derivation of the families (segmented_twbr's N = 1 … 32 on separate
        // processes) gives the committed IR. regen's tests use scratch copies without them.
        Step::new(
            "derivation again (cargo xtask regen --force --check)",
            110.0,
            &xtask,
            &["regen", "--force", "--check"],
        ),
        // After the Rust tests: their build compiled the binding's cdylib (twbr-py's
        // integration test needs its library) with the workspace's features, and the twbr
        // binary the package's tests compare with; this step builds nothing.
        Step::new(
            PYTHON_PACKAGE,
            30.0,
            &xtask,
            &["python", "--prebuilt", "--test"],
        )
        .after(RUST_TESTS),
    ];
    vec![rust, side]
}

/// Every step of the plan, the set-up first, as (name, CPU budget in seconds).
pub fn budgets(root: &Path) -> Vec<(String, f64)> {
    let mut all = vec![(SETUP.to_string(), SETUP_BUDGET)];
    for lane in plan(root, "python3", &[]) {
        all.extend(lane.into_iter().map(|s| (s.name, s.budget)));
    }
    all
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rows `| step | lane | budget | …` of docs/testing.md's budget table.
    fn documented(root: &Path) -> Vec<(String, String)> {
        let text = std::fs::read_to_string(root.join("docs/testing.md")).expect("docs/testing.md");
        let table = text
            .split("\n## Budgets\n")
            .nth(1)
            .expect("docs/testing.md has a section \"## Budgets\"");
        table
            .lines()
            .filter(|l| l.starts_with("| ") && !l.starts_with("| step ") && !l.starts_with("|--"))
            .map(|l| {
                let cells: Vec<&str> = l
                    .split(" | ")
                    .map(|c| c.trim_matches(['|', ' ', '`']))
                    .collect();
                (
                    cells[0].to_string(),
                    cells.get(2).copied().unwrap_or("").to_string(),
                )
            })
            .collect()
    }

    #[test]
    fn every_step_states_its_budget_in_docs_testing_md() {
        let root = crate::repo_root();
        let rows = documented(&root);
        let steps = budgets(&root);
        for (name, budget) in &steps {
            let row = rows.iter().find(|(n, _)| n == name).unwrap_or_else(|| {
                panic!("docs/testing.md's budget table has no row for the step `{name}`")
            });
            assert_eq!(
                row.1,
                format!("{budget:.0}"),
                "docs/testing.md states another CPU budget for `{name}` than testplan.rs"
            );
        }
        for (name, _) in &rows {
            assert!(
                steps.iter().any(|(n, _)| n == name),
                "docs/testing.md lists `{name}`, which is no step of the test command"
            );
        }
    }
}
