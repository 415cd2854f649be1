//! `cargo xtask bench-python`: what the Python package costs per state, written as one
//! section of docs/benchmarks.md.
//!
//! 1. the package built in release and staged (`python::build`);
//! 2. the Rust reference: `cargo run --release -p twbr-py --features bench --example
//!    rust_reference` (flexible_twbr's `Evaluator` and the calls the binding makes, the
//!    model prepared once and `PreparedModel::state_derivative_into`/`linearize_into`, ns
//!    per state over 10 000 states, best of 15);
//! 3. `crates/twbr-py/bench/bench_python.py` with the venv: the package's
//!    `state_derivative` and `linearize` at B = 1 (one call per state) and B = 10 000 (one
//!    call, on one thread and on all), `sympy.lambdify` (numpy, `cse=True`) of the
//!    independent Kane derivation, vectorized and per state (its x_dot and A checked
//!    against twbr's first), and a rollout on one thread and on all;
//! 4. the section (also `target/python-bench/section.md`, which `cargo xtask benchmarks`
//!    reads) replaces the page's own.
//!
//! Nothing of this is built or run by `cargo xtask test`.

use crate::python::{self, Profile};
use crate::write_atomic;
use anyhow::{bail, Context, Result};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The heading of the page's section.
pub const HEADING: &str = "## From Python: the twbr package";

/// The folder of the section, under the cargo target folder.
pub fn folder(target: &Path) -> PathBuf {
    target.join("python-bench")
}

/// The last rendered section, if a run wrote one.
pub fn last_section(target: &Path) -> Option<String> {
    crate::section::last(&folder(target))
}

/// The section of a page, if it has one.
pub fn extract(page: &str) -> Option<String> {
    crate::section::extract(page, HEADING)
}

/// What was measured, in ns per state (the rollout in s).
#[derive(Debug, Clone, PartialEq)]
pub struct Figures {
    /// Rust: `Evaluator` and `PreparedModel`, state derivative then linearization.
    pub rust: [f64; 4],
    /// The package: B = 1 per call, B = 10⁴ on one thread, on all threads.
    pub state_derivative: [f64; 3],
    pub linearize: [f64; 3],
    /// lambdify: vectorized, per state.
    pub lambdify_state_derivative: [f64; 2],
    pub lambdify_linearize: [f64; 2],
    /// The rollout (1000 runs × 1000 steps) in s: twbr on one thread and on all, the
    /// Python loop over solve_ivp, numpy's vectorized RK4 (both scaled to the full size).
    pub rollout: [f64; 4],
    /// The largest differences of solve_ivp's and numpy's rollouts from twbr's.
    pub rollout_errors: [f64; 2],
    pub threads: u64,
    /// The largest differences from lambdify's x_dot and A (relative to 1 + |x|).
    pub errors: [f64; 2],
    pub versions: String,
}

fn num(v: &Value, path: &[&str]) -> Result<f64> {
    let mut at = v;
    for p in path {
        at = &at[*p];
    }
    at.as_f64()
        .filter(|x| x.is_finite() && *x >= 0.0)
        .with_context(|| format!("the benchmark printed no number at {}", path.join(".")))
}

impl Figures {
    /// From the JSON of the Rust reference and of the Python script.
    pub fn read(rust: &Value, py: &Value) -> Result<Figures> {
        let f = |p: &[&str]| num(py, p);
        Ok(Figures {
            rust: [
                num(rust, &["evaluator_state_derivative_ns"])?,
                num(rust, &["dyn_state_derivative_ns"])?,
                num(rust, &["evaluator_linearize_ns"])?,
                num(rust, &["dyn_linearize_ns"])?,
            ],
            state_derivative: [
                f(&["per_call", "state_derivative"])?,
                f(&["one_thread", "batched", "state_derivative"])?,
                f(&["all_threads", "batched", "state_derivative"])?,
            ],
            linearize: [
                f(&["per_call", "linearize"])?,
                f(&["one_thread", "batched", "linearize"])?,
                f(&["all_threads", "batched", "linearize"])?,
            ],
            lambdify_state_derivative: [
                f(&["lambdify", "batched", "state_derivative"])?,
                f(&["lambdify", "per_call", "state_derivative"])?,
            ],
            lambdify_linearize: [
                f(&["lambdify", "batched", "linearize"])?,
                f(&["lambdify", "per_call", "linearize"])?,
            ],
            rollout: [
                f(&["one_thread", "rollout_s"])?,
                f(&["all_threads", "rollout_s"])?,
                f(&["rollout_peers", "scipy_s"])?,
                f(&["rollout_peers", "numpy_s"])?,
            ],
            rollout_errors: [
                f(&["rollout_peers", "scipy_error"])?,
                f(&["rollout_peers", "numpy_error"])?,
            ],
            threads: f(&["all_threads", "threads"])? as u64,
            errors: [
                f(&["lambdify", "state_derivative_error"])?,
                f(&["lambdify", "linearize_error"])?,
            ],
            versions: format!(
                "Python {}, numpy {}",
                py["python"].as_str().unwrap_or("?"),
                py["numpy"].as_str().unwrap_or("?")
            ),
        })
    }
}

fn t(ns: f64) -> String {
    crate::benchmarks::time(ns)
}

/// The rows of one function's table.
fn rows(
    name: &str,
    rust: (f64, f64),
    ours: [f64; 3],
    lambdify: [f64; 2],
    threads: u64,
    lambdify_how: &str,
) -> String {
    let (ev, dy) = rust;
    format!(
        "| Rust `Evaluator::{name}` (release, one thread) | {} | **1** |\n\
         | Rust `PreparedModel::{name}_into` (what the binding calls: the model \
         prepared once, `DynModel::prepare`) | {} | {:.2} |\n\
         | `m.{name}(x, u)`, B = 1: one call per state | {} | {:.1}, {} above the Rust call |\n\
         | `m.{name}(x, u)`, B = 10⁴, one thread | {} | {:.2} |\n\
         | `m.{name}(x, u)`, B = 10⁴, {threads} threads | {} | {:.2} |\n\
         | sympy.lambdify (numpy, `cse=True`), B = 10⁴ in one call{lambdify_how} | {} | {:.0}; ÷ twbr at B = 10⁴, one thread: **{:.0}×** |\n\
         | sympy.lambdify, one call per state{lambdify_how} | {} | {:.0}; ÷ twbr at B = 1: **{:.0}×** |\n",
        t(ev),
        t(dy),
        dy / ev,
        t(ours[0]),
        ours[0] / ev,
        t(ours[0] - ev),
        t(ours[1]),
        ours[1] / ev,
        t(ours[2]),
        ours[2] / ev,
        t(lambdify[0]),
        lambdify[0] / ev,
        lambdify[0] / ours[1],
        t(lambdify[1]),
        lambdify[1] / ev,
        lambdify[1] / ours[0],
    )
}

/// The section of docs/benchmarks.md.
pub fn section(machine: &str, f: &Figures) -> String {
    let head = "| flexible_twbr, per state | time | ÷ Rust `Evaluator` |\n|---|---|---|\n";
    let fd = " (A by central differences: 26 evaluations)";
    format!(
        "{HEADING}\n\n\
         `cargo xtask bench-python` (not part of `cargo xtask benchmarks`): the package \
         built in release (`cargo xtask python --release`), flexible_twbr's state \
         derivative and exact linearization at 10 000 random states, the best of 7 rounds \
         (of 15 for Rust, `crates/twbr-py/examples/rust_reference.rs`), against \
         `sympy.lambdify` (numpy, `cse=True`) of the independent Kane derivation \
         (`derive/twbr_compare`, Kane's equations reduced to the independent speeds; its \
         x_dot and A agree with twbr's to {:.0e} and {:.0e}), which \
         `crates/twbr-py/bench/bench_python.py` checks before it times. B = 1 is a Python \
         loop of one call per state; B = 10⁴ one call (rows split over the threads, \
         `RAYON_NUM_THREADS`). Measured on {machine}; {}.\n\n\
         {head}{}\n{head}{}\n\
         The rollout: 1000 runs of 1000 RK4 steps (1 s at 1 kHz) under the sampled LQR \
         (`m.rollout(x0, None, 0.001, steps=1000, gain=…)`), the chassis pitch of each \
         run perturbed; against the same rollout in Python on lambdify's x_dot, checked \
         first (largest differences from twbr's rows: solve_ivp {:.0e}, numpy RK4 \
         {:.0e}). solve_ivp is timed on 3 runs and numpy's RK4 over 100 steps, both \
         scaled to the full rollout.\n\n\
         | 1000 runs × 1000 steps | time | ÷ twbr, one thread |\n|---|---|---|\n\
         | **twbr `m.rollout`, one thread** | {} | **1** |\n\
         | twbr `m.rollout`, {} threads | {} | {:.2} ({:.2}× faster) |\n\
         | RK4 in numpy, vectorized over the runs (lambdify, `cse=True`) | {} | {:.0} |\n\
         | a Python loop of `scipy.integrate.solve_ivp` (RK45, rtol 1e-9) per run and \
         sample interval (lambdify per state) | {} | {:.0} |\n\n",
        f.errors[0],
        f.errors[1],
        f.versions,
        rows(
            "state_derivative",
            (f.rust[0], f.rust[1]),
            f.state_derivative,
            f.lambdify_state_derivative,
            f.threads,
            "",
        ),
        rows(
            "linearize",
            (f.rust[2], f.rust[3]),
            f.linearize,
            f.lambdify_linearize,
            f.threads,
            fd,
        ),
        f.rollout_errors[0],
        f.rollout_errors[1],
        t(f.rollout[0] * 1e9),
        f.threads,
        t(f.rollout[1] * 1e9),
        f.rollout[1] / f.rollout[0],
        f.rollout[0] / f.rollout[1],
        t(f.rollout[3] * 1e9),
        f.rollout[3] / f.rollout[0],
        t(f.rollout[2] * 1e9),
        f.rollout[2] / f.rollout[0],
    )
}

fn output(cmd: &mut Command, what: &str) -> Result<String> {
    let o = cmd.output().with_context(|| format!("starting {what}"))?;
    if !o.status.success() {
        bail!(
            "{what} failed ({}): {}",
            o.status,
            String::from_utf8_lossy(&o.stderr).trim()
        );
    }
    Ok(String::from_utf8_lossy(&o.stdout).to_string())
}

/// Builds, measures and writes the section into `out`.
pub fn run(root: &Path, out: &Path) -> Result<()> {
    println!("=== xtask bench-python: the package in release");
    let stage = python::build(root, Profile::Release, false)?;
    println!("=== xtask bench-python: the Rust reference");
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let rust = output(
        Command::new(cargo)
            .current_dir(root)
            .args([
                "run",
                "--quiet",
                "--release",
                "-p",
                "twbr-py",
                "--features",
                "bench",
            ])
            .args(["--example", "rust_reference"])
            .env("PYO3_BUILD_EXTENSION_MODULE", "1"),
        "the Rust reference",
    )?;
    let py = crate::venv::ensure(root)?;
    println!("=== xtask bench-python: the package and sympy.lambdify");
    let mut env = python::test_env(root, &stage);
    env.retain(|(k, _)| k != "OPENBLAS_NUM_THREADS");
    let measured = output(
        Command::new(&py)
            .current_dir(root)
            .arg("crates/twbr-py/bench/bench_python.py")
            .envs(env)
            .env("OPENBLAS_NUM_THREADS", "1"),
        "bench_python.py",
    )?;
    let rust: Value = serde_json::from_str(rust.trim()).context("the Rust reference's JSON")?;
    let py: Value = serde_json::from_str(measured.trim()).context("bench_python.py's JSON")?;
    let figures = Figures::read(&rust, &py)?;
    let s = section(&crate::benchmarks::machine(), &figures);
    let dir = folder(&python::target_dir(root));
    std::fs::create_dir_all(&dir)?;
    write_atomic(&dir.join("section.md"), s.as_bytes())?;
    let page =
        std::fs::read_to_string(out).with_context(|| format!("reading {}", out.display()))?;
    write_atomic(out, crate::section::splice(&page, HEADING, &s).as_bytes())?;
    println!("\n{s}xtask: wrote the Python section of {}", out.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_section_has_the_ratios_against_rust_and_lambdify() {
        let rust = serde_json::json!({
            "evaluator_state_derivative_ns": 100.0, "dyn_state_derivative_ns": 120.0,
            "evaluator_linearize_ns": 1000.0, "dyn_linearize_ns": 1100.0,
        });
        let py = serde_json::json!({
            "per_call": {"state_derivative": 600.0, "linearize": 1800.0},
            "one_thread": {"batched": {"state_derivative": 130.0, "linearize": 1200.0},
                           "rollout_s": 0.2, "threads": 1},
            "all_threads": {"batched": {"state_derivative": 70.0, "linearize": 620.0},
                            "rollout_s": 0.1, "threads": 2},
            "lambdify": {"batched": {"state_derivative": 13000.0, "linearize": 340000.0},
                         "per_call": {"state_derivative": 60000.0, "linearize": 1.6e6},
                         "state_derivative_error": 1e-15, "linearize_error": 1e-8},
            "rollout_peers": {"scipy_s": 200.0, "scipy_error": 1e-8,
                              "numpy_s": 10.0, "numpy_error": 1e-13},
            "python": "3.11.7", "numpy": "2.4.6",
        });
        let f = Figures::read(&rust, &py).unwrap();
        let s = section("a machine", &f);
        assert!(s.starts_with(HEADING), "{s}");
        assert!(
            s.contains("| 600 ns | 6.0, 500 ns above the Rust call |"),
            "{s}"
        );
        assert!(s.contains("÷ twbr at B = 10⁴, one thread: **100×**"), "{s}");
        assert!(s.contains("÷ twbr at B = 1: **100×**"), "{s}");
        assert!(s.contains("| 0.50 (2.00× faster) |"), "{s}");
        assert!(s.contains("| 10.0 s | 50 |"), "{s}");
        assert!(s.contains("| 200 s | 1000 |"), "{s}");
        assert_eq!(
            extract(&format!("# P\n\n{s}## Next\n")).as_deref(),
            Some(s.as_str())
        );
        let broken = serde_json::json!({"per_call": {}});
        assert!(Figures::read(&rust, &broken).is_err());
    }
}
