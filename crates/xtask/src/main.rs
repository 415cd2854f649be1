//! `cargo xtask <command>`; see `cargo xtask --help`.

use anyhow::{bail, Result};
use clap::{Parser, Subcommand};
use std::process::Command;
use xtask::{benchmarks, regen, repo_root, scale, venv};

#[derive(Parser)]
#[command(name = "cargo xtask", about = "twbr project automation")]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Derive the changed models (Python venv created as needed), regenerate IR, Rust and C.
    /// A model file is derived again when it, the derive package (derive/twbr_derive,
    /// derive/requirements.txt, derive/models/_*.py) or its IR changed.
    Regen {
        /// Change nothing; exit non-zero naming each stale file.
        #[arg(long)]
        check: bool,
        /// Derive every model, even those whose sources are unchanged.
        #[arg(long)]
        force: bool,
    },
    /// Regenerate only the Rust and C from the committed IR (no Python needed).
    Codegen {
        /// Change nothing; exit non-zero naming each stale file.
        #[arg(long)]
        check: bool,
    },
    /// Run every test: Python (format, types, pytest), Rust (fmt, clippy, tests,
    /// snapshots, fuzz run) and the freshness of the generated code.
    Test,
    /// Create or update the Python venv only.
    Venv,
    /// Cost of the N-segment trunk against N: derivation time, operation count and
    /// evaluation time, as a table and docs/figures/scale.{svg,png}.
    ScaleReport {
        /// Run `cargo bench -p twbr-model --bench segments` first (else read its last results).
        #[arg(long)]
        bench: bool,
        /// Derive with the pipeline's sympy shortening (`on`) or with it bypassed (`off`).
        #[arg(long, default_value = "on", value_parser = ["on", "off"])]
        shortening: String,
        /// Seconds allowed per derivation; a slower one is reported as "> T s".
        #[arg(long, default_value_t = 600.0)]
        timeout: f64,
        /// Folder of the figure.
        #[arg(long, default_value = "docs/figures")]
        out: std::path::PathBuf,
    },
    /// Run the criterion benches that matter and write docs/benchmarks.md: one line naming
    /// the machine, then medians with ratios against the alternative of the same run.
    Benchmarks {
        /// Only read the last results in target/criterion and rewrite the page.
        #[arg(long)]
        no_run: bool,
        /// Run only this bench (repeatable): vs_handwritten, linearize, segments, stiff, simulate.
        #[arg(long = "bench", value_name = "NAME")]
        only: Vec<String>,
        /// Short measurements that check the plumbing; the page says its figures are not
        /// measurements.
        #[arg(long)]
        quick: bool,
        /// The page to write.
        #[arg(long, default_value = "docs/benchmarks.md")]
        out: std::path::PathBuf,
        /// Further criterion flags after `--`, e.g. `-- --save-baseline NAME`.
        #[arg(last = true)]
        criterion_args: Vec<String>,
    },
}

fn report(changes: &regen::Changes, check: bool) -> Result<()> {
    if changes.is_empty() {
        println!("xtask: generated files are up to date");
        return Ok(());
    }
    if check {
        for f in &changes.stale {
            eprintln!("xtask: {f} is not up to date, run `cargo xtask regen`");
        }
        for f in &changes.obsolete {
            eprintln!("xtask: {f} is produced by no model any more, run `cargo xtask regen`");
        }
        bail!(
            "{} generated file(s) are stale",
            changes.stale.len() + changes.obsolete.len()
        );
    }
    for f in &changes.stale {
        println!("xtask: updated {f}");
    }
    for f in &changes.obsolete {
        println!("xtask: removed {f}");
    }
    Ok(())
}

fn regen_cmd(check: bool, force: bool) -> Result<()> {
    let root = repo_root();
    let py = venv::interpreter(&root)?;
    let mode = if force {
        regen::Derivation::All
    } else {
        regen::Derivation::Changed
    };
    let wanted = regen::wanted_with(&root, &py, mode)?;
    let changes = regen::compare(&root, &wanted, &regen::committed(&root)?);
    if !check {
        regen::apply(&root, &wanted, &changes)?;
    }
    report(&changes, check)
}

fn codegen_cmd(check: bool) -> Result<()> {
    let root = repo_root();
    let wanted = regen::codegen(&regen::committed_ir(&root)?)?;
    let changes = regen::compare(&root, &wanted, &regen::committed_generated(&root)?);
    if !check {
        regen::apply(&root, &wanted, &changes)?;
    }
    report(&changes, check)
}

/// The scale report, drawn by this build (feature `scale-report`).
#[cfg(feature = "scale-report")]
fn scale_report_cmd(opts: &scale::Options) -> Result<()> {
    let root = repo_root();
    let py = venv::interpreter(&root)?;
    scale::run(&root, &py, opts)
}

/// The scale report, by the build with the feature `scale-report` (which has the plotting
/// stack that regen, codegen and test do without): the same arguments, its exit status.
#[cfg(not(feature = "scale-report"))]
fn scale_report_cmd(_: &scale::Options) -> Result<()> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let args = [
        "run",
        "--quiet",
        "-p",
        "xtask",
        "--features",
        "scale-report",
        "--",
    ];
    let status = Command::new(cargo)
        .args(args)
        .args(std::env::args_os().skip(1))
        .current_dir(repo_root())
        .status()
        .map_err(|e| anyhow::anyhow!("running cargo {}: {e}", args.join(" ")))?;
    if !status.success() {
        std::process::exit(status.code().unwrap_or(1));
    }
    Ok(())
}

/// One step of `cargo xtask test`: its name, the program, its arguments, extra environment.
type Step<'a> = (&'a str, &'a str, &'a [&'a str], &'a [(&'a str, &'a str)]);

fn step(name: &str, program: &str, args: &[&str], env: &[(&str, &str)]) -> bool {
    println!("\n=== xtask test: {name}");
    let root = repo_root();
    let mut cmd = Command::new(program);
    cmd.args(args).current_dir(&root);
    for (k, v) in env {
        cmd.env(k, v);
    }
    match cmd.status() {
        Ok(s) if s.success() => true,
        Ok(s) => {
            eprintln!("xtask test: {name} FAILED ({s})");
            false
        }
        Err(e) => {
            eprintln!("xtask test: {name} could not start: {e}");
            false
        }
    }
}

/// A tool a test needs (`binary`, checked with `--version`): installed from Debian's
/// `package` when missing and this is a Debian machine run as root (as on CI); else the
/// test that needs it says it skips.
fn ensure_tool(binary: &str, package: &str, test: &str) -> bool {
    let has = || {
        Command::new(binary)
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
    };
    if has() {
        return true;
    }
    let root = Command::new("id")
        .arg("-u")
        .output()
        .map(|o| o.stdout == b"0\n")
        .unwrap_or(false);
    if root && Command::new("apt-get").arg("--version").output().is_ok() {
        println!("xtask: installing {binary} (Debian package {package}) for the {test}");
        let quiet = |args: &[&str]| {
            Command::new("apt-get")
                .args(args)
                .env("DEBIAN_FRONTEND", "noninteractive")
                .status()
                .map(|s| s.success())
                .unwrap_or(false)
        };
        if quiet(&["update", "-qq"]) && quiet(&["install", "-y", "-qq", package]) {
            return has();
        }
    }
    eprintln!("xtask: {binary} is not available; the {test} will report that it skips");
    false
}

fn test_cmd() -> Result<()> {
    let root = repo_root();
    let py = venv::ensure(&root)?.to_string_lossy().to_string();
    let mut test_env = vec![("INSTA_UPDATE", "no"), ("TWBR_PYTHON", py.as_str())];
    if ensure_tool("pdflatex", "texlive-latex-base", "LaTeX compile test") {
        test_env.push(("TWBR_REQUIRE_PDFLATEX", "1"));
    }
    // The animation page in headless Chromium (crates/twbr-cli/tests/animate_browser.rs).
    if ensure_tool("chromium", "chromium", "browser test of the animation page") {
        test_env.push(("TWBR_REQUIRE_CHROMIUM", "1"));
    }
    let derive_path = root.join("derive").to_string_lossy().to_string();
    let penv: &[(&str, &str)] = &[("PYTHONPATH", &derive_path), ("PYTHONHASHSEED", "0")];
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mypy = [
        "-m",
        "mypy",
        "derive/twbr_derive",
        "derive/twbr_compare",
        "derive/models",
        "derive/tests",
    ];
    // The scale report's figure is built only with its feature: lint and test it too.
    let clippy = [
        "clippy",
        "--workspace",
        "--all-targets",
        "--features",
        "xtask/scale-report",
        "--",
        "-D",
        "warnings",
    ];
    let steps: [Step; 8] = [
        (
            "python format (ruff format --check)",
            &py,
            &["-m", "ruff", "format", "--check", "derive"],
            penv,
        ),
        (
            "python lint (ruff check)",
            &py,
            &["-m", "ruff", "check", "derive"],
            penv,
        ),
        ("python types (mypy)", &py, &mypy, penv),
        (
            "python tests (pytest)",
            &py,
            &["-m", "pytest", "-q", "derive/tests"],
            penv,
        ),
        (
            "rust format (cargo fmt --check)",
            &cargo,
            &["fmt", "--all", "--", "--check"],
            &[],
        ),
        ("rust lint (clippy -D warnings)", &cargo, &clippy, &[]),
        (
            "twbr-model without std (cargo build -p twbr-model --no-default-features)",
            &cargo,
            &["build", "-p", "twbr-model", "--no-default-features"],
            &[],
        ),
        (
            "rust tests, snapshots, fuzz run (cargo test)",
            &cargo,
            &["test", "--workspace", "--features", "xtask/scale-report"],
            &test_env,
        ),
    ];
    let mut results: Vec<(&str, bool)> = steps
        .iter()
        .map(|(name, program, args, env)| (*name, step(name, program, args, env)))
        .collect();
    println!("\n=== xtask test: freshness of generated code (regen --check)");
    let fresh = regen_cmd(true, false)
        .map_err(|e| eprintln!("xtask: {e:#}"))
        .is_ok();
    results.push(("freshness (cargo xtask regen --check)", fresh));
    println!("\n=== xtask test summary");
    for (name, ok) in &results {
        println!("  {} {name}", if *ok { "ok    " } else { "FAILED" });
    }
    let failed = results.iter().filter(|(_, ok)| !ok).count();
    println!("steps: {} passed, {failed} failed", results.len() - failed);
    if failed > 0 {
        bail!("{failed} test step(s) failed");
    }
    Ok(())
}

fn main() {
    let cli = Cli::parse();
    let r = match cli.command {
        Cmd::Regen { check, force } => regen_cmd(check, force),
        Cmd::Codegen { check } => codegen_cmd(check),
        Cmd::Test => test_cmd(),
        Cmd::ScaleReport {
            bench,
            shortening,
            timeout,
            out,
        } => {
            let opts = scale::Options {
                bench,
                shortening: shortening == "on",
                timeout,
                out: repo_root().join(out),
            };
            scale_report_cmd(&opts)
        }
        Cmd::Benchmarks {
            no_run,
            only,
            quick,
            out,
            criterion_args,
        } => {
            let root = repo_root();
            let opts = benchmarks::Options {
                run: !no_run,
                only,
                quick,
                criterion_args,
                out: root.join(out),
            };
            benchmarks::run(&root, &opts)
        }
        Cmd::Venv => {
            venv::ensure(&repo_root()).map(|p| println!("xtask: venv ready: {}", p.display()))
        }
    };
    if let Err(e) = r {
        eprintln!("xtask: error: {e:#}");
        std::process::exit(1);
    }
}
