//! `cargo xtask <command>`; see `cargo xtask --help`.

use anyhow::{bail, Result};
use clap::{Parser, Subcommand};
use std::process::Command;
use xtask::{
    benchmarks, debian, firmware, fmu_bench, peers, python, python_bench, regen, repo_root, scale,
    steps, testplan, venv,
};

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
    /// Regenerate only the Rust and C from the committed IR (no Python needed). A model whose
    /// committed files carry the stamp of this codegen and of its IR is not generated again.
    Codegen {
        /// Change nothing; exit non-zero naming each stale file.
        #[arg(long)]
        check: bool,
        /// Generate every model's files, even those whose stamps are current.
        #[arg(long)]
        force: bool,
    },
    /// Run every test: Python (format, types, pytest), Rust (fmt, clippy, tests,
    /// snapshots, fuzz run), the firmware in QEMU and the freshness of the generated code.
    Test,
    /// Create or update the Python venv only.
    Venv,
    /// Build the Python package `twbr` (crates/twbr-py) with cargo and stage it in
    /// target/python/<profile> (put that on PYTHONPATH); `--test` runs its pytest suite.
    Python {
        /// The release profile (for timing) instead of dev (what the tests use).
        #[arg(long)]
        release: bool,
        /// Run crates/twbr-py/tests with the venv's pytest.
        #[arg(long)]
        test: bool,
        /// Stage the cdylib the workspace's Rust test build made instead of building (what
        /// `cargo xtask test` does: no second build with other features).
        #[arg(long, conflicts_with = "release")]
        prebuilt: bool,
    },
    /// Build the no_std control loop (firmware/) for thumbv7em-none-eabihf, run it in QEMU's
    /// mps2-an386 (Cortex-M4F) and check it: its numbers equal the host's bit for bit, no
    /// double-precision soft-float routine is linked; report code size and instructions
    /// per control step. Installs the Rust target and qemu-system-arm when missing.
    Firmware {
        /// Run the loop in f64 instead of f32 (the soft-float check then fails).
        #[arg(long)]
        f64: bool,
        /// Seconds allowed to QEMU and to the host reference, each.
        #[arg(long, default_value_t = 120)]
        timeout: u64,
    },
    /// Cost of the N-segment trunk against N (1 … 32): derivation time, operation count,
    /// evaluation time and the trunk's first bending frequency, as a table and
    /// docs/figures/scale.{svg,png}.
    ScaleReport {
        /// Run `cargo bench -p twbr-model --features segments-32 --bench segments` first (else
        /// read its last results).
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
        /// Run only this bench (repeatable): vs_handwritten, linearize, segments,
        /// precision, stiff, simulate.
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
    /// The FMU of `twbr export fmu` for flexible_twbr and double_pendulum: its size and the
    /// median time of one fmi3DoStep (a C harness, gcc -O2), written into docs/benchmarks.md.
    BenchFmu {
        /// The page whose FMU section is written.
        #[arg(long, default_value = "docs/benchmarks.md")]
        out: std::path::PathBuf,
        /// Export with this twbr binary instead of building it.
        #[arg(long, value_name = "PATH")]
        twbr: Option<std::path::PathBuf>,
    },
    /// The Python package's cost per state: flexible_twbr's state derivative and exact
    /// linearization at B = 1 and B = 10⁴ against the Rust Evaluator and sympy.lambdify of
    /// the independent Kane derivation, and a rollout on one thread and on all, written
    /// into docs/benchmarks.md.
    BenchPython {
        /// The page whose Python section is written.
        #[arg(long, default_value = "docs/benchmarks.md")]
        out: std::path::PathBuf,
    },
    /// flexible_twbr against CasADi's and sympy's generated C and the hand-written
    /// transcription in one binary (peers/): outputs checked equal first, then ns per state,
    /// ratios and operation counts; then generated chains and URDF arms against Pinocchio's
    /// `aba` and `computeABADerivatives` in C++ (peers/pinocchio/); both sections written
    /// into docs/benchmarks.md.
    BenchPeers {
        /// The page whose sections are written.
        #[arg(long, default_value = "docs/benchmarks.md")]
        out: std::path::PathBuf,
        /// Only one of the two comparisons.
        #[arg(long, value_enum)]
        only: Option<PeerSet>,
        /// The chain lengths of the Pinocchio comparison.
        #[arg(long, num_args = 1.., default_values_t = [2u32, 4, 8, 16, 32])]
        chain: Vec<u32>,
        /// Random states per model in the Pinocchio comparison.
        #[arg(long, default_value_t = 1000)]
        states: u32,
    },
}

/// The comparisons of `bench-peers`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum PeerSet {
    /// CasADi's and sympy's C and the hand-written transcription.
    Generators,
    /// Pinocchio's ABA and its derivatives in C++.
    Pinocchio,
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
    let committed = regen::committed(&root)?;
    let wanted = regen::wanted_with(&root, &py, mode, &committed)?;
    let changes = regen::compare(&root, &wanted, &committed);
    if !check {
        regen::apply(&root, &wanted, &changes)?;
    }
    report(&changes, check)
}

fn codegen_cmd(check: bool, force: bool) -> Result<()> {
    let root = repo_root();
    let committed = regen::committed_generated(&root)?;
    let ir = regen::committed_ir(&root)?;
    let reuse = if force {
        &regen::Tree::new()
    } else {
        &committed
    };
    let (wanted, generated) = regen::codegen_reusing(&ir, reuse)?;
    regen::print_generated(&generated);
    let changes = regen::compare(&root, &wanted, &committed);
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
    if has() || debian::install(package, &format!("{binary} for the {test}"), true) && has() {
        return true;
    }
    eprintln!("xtask: {binary} is not available; the {test} will report that it skips");
    false
}

fn test_cmd() -> Result<()> {
    let start = std::time::Instant::now();
    let root = repo_root();
    // Set-up, before the lanes: the venv and the tools the tests need (measured as one step).
    let cpu_before = steps::children_cpu();
    let py = venv::ensure(&root)?.to_string_lossy().to_string();
    let mut test_env = vec![("INSTA_UPDATE", "no"), ("TWBR_PYTHON", py.as_str())];
    if ensure_tool("pdflatex", "texlive-latex-base", "LaTeX compile test") {
        test_env.push(("TWBR_REQUIRE_PDFLATEX", "1"));
    }
    // The animation page in headless Chromium (crates/twbr-cli/tests/animate_browser.rs).
    if ensure_tool("chromium", "chromium", "browser test of the animation page") {
        test_env.push(("TWBR_REQUIRE_CHROMIUM", "1"));
    }
    // The firmware's Rust target and QEMU, here rather than in the lanes: the firmware step
    // and the walk-through test of docs/control.md would otherwise install them at once.
    // Without them the set-up fails (and those two with it), the rest still runs.
    let tools =
        firmware::ensure_target(&firmware::dir(&root)).and_then(|()| firmware::ensure_qemu());
    if let Err(e) = &tools {
        eprintln!("xtask test: set-up: {e:#}");
    }
    let setup = steps::Outcome {
        name: testplan::SETUP.into(),
        ok: tools.is_ok(),
        wall: start.elapsed(),
        cpu: cpu_before.zip(steps::children_cpu()).map(|(a, b)| b - a),
        budget: testplan::SETUP_BUDGET,
    };
    let lanes = testplan::plan(&root, &py, &test_env);
    let mut outcomes = vec![setup];
    outcomes.extend(steps::run_lanes(&root, &lanes));
    if !steps::summary(&outcomes, start.elapsed()) {
        bail!("the test command failed (see the summary)");
    }
    Ok(())
}

fn firmware_options(double: bool, timeout: u64) -> firmware::Options {
    firmware::Options {
        double,
        timeout: std::time::Duration::from_secs(timeout),
    }
}

fn main() {
    let cli = Cli::parse();
    let r = match cli.command {
        Cmd::Regen { check, force } => regen_cmd(check, force),
        Cmd::Codegen { check, force } => codegen_cmd(check, force),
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
        Cmd::Firmware { f64, timeout } => {
            firmware::run(&repo_root(), &firmware_options(f64, timeout))
        }
        Cmd::BenchPeers {
            out,
            only,
            chain,
            states,
        } => {
            let root = repo_root();
            venv::interpreter(&root).and_then(|py| {
                if only != Some(PeerSet::Pinocchio) {
                    peers::run(
                        &root,
                        &py,
                        &peers::Options {
                            out: root.join(&out),
                        },
                    )?;
                }
                if only != Some(PeerSet::Generators) {
                    // Pinocchio (`pin`) is a pin of the test set: the venv with every pin,
                    // unless TWBR_PYTHON names one.
                    let py = match std::env::var_os("TWBR_PYTHON") {
                        Some(_) => py,
                        None => venv::ensure(&root)?,
                    };
                    peers::pinocchio::run(
                        &root,
                        &py,
                        &peers::pinocchio::Options {
                            out: root.join(&out),
                            chain,
                            states,
                        },
                    )?;
                }
                Ok(())
            })
        }
        Cmd::BenchPython { out } => {
            let root = repo_root();
            python_bench::run(&root, &root.join(out))
        }
        Cmd::BenchFmu { out, twbr } => {
            let root = repo_root();
            fmu_bench::run(
                &root,
                &fmu_bench::Options {
                    out: root.join(out),
                    twbr,
                },
            )
        }
        Cmd::Python {
            release,
            test,
            prebuilt,
        } => {
            let profile = if release {
                python::Profile::Release
            } else {
                python::Profile::Dev
            };
            python::run(&repo_root(), profile, prebuilt, test)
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
