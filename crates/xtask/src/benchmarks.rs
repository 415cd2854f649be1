//! `cargo xtask benchmarks`: runs the criterion benches that matter, reads their medians
//! from `target/criterion/**/<baseline>/estimates.json` and writes `docs/benchmarks.md`:
//! one line naming the machine, then one table per comparison, each row's median with
//! its ratio to the alternative measured in the same run.

use crate::write_atomic;
use anyhow::{bail, Context, Result};
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// One criterion bench target: `cargo bench -p <package> [--features …] --bench <name>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Bench {
    pub package: &'static str,
    pub name: &'static str,
    /// Features of the package it is built with (the opt-in members it measures).
    pub features: &'static [&'static str],
}

impl Bench {
    /// ` --features a,b` (empty without features), as the command line has it.
    pub fn with_features(&self) -> String {
        if self.features.is_empty() {
            String::new()
        } else {
            format!(" --features {}", self.features.join(","))
        }
    }
}

/// Every bench the page reports, in the order they run.
pub const BENCHES: &[Bench] = &[
    Bench {
        package: "twbr-model",
        name: "vs_handwritten",
        features: &[],
    },
    Bench {
        package: "twbr-model",
        name: "linearize",
        features: &[],
    },
    Bench {
        package: "twbr-model",
        name: "segments",
        features: &["segments-32"],
    },
    Bench {
        package: "twbr-model",
        name: "precision",
        features: &[],
    },
    Bench {
        package: "twbr-sim",
        name: "stiff",
        features: &[],
    },
    Bench {
        package: "twbr-sim",
        name: "simulate",
        features: &[],
    },
];

/// A row: the criterion id it reads (a prefix of the full id), its label (empty: the part
/// of the id after the last ", " or "/"), and whether it is the reference (ratio 1) of the
/// rows below it.
struct Row {
    id: &'static str,
    label: &'static str,
    reference: bool,
}

const fn row(id: &'static str, label: &'static str) -> Row {
    Row {
        id,
        label,
        reference: false,
    }
}

const fn reference(id: &'static str, label: &'static str) -> Row {
    Row {
        id,
        label,
        reference: true,
    }
}

/// A table of the page: its heading, the bench it reads, what it compares, its rows.
struct Table {
    title: &'static str,
    bench: &'static str,
    about: &'static str,
    rows: &'static [Row],
}

const TABLES: &[Table] = &[
    Table {
        title: "Generated code against a hand-written transcription",
        bench: "vs_handwritten",
        about: "`flexible_twbr` against a plain hand-written transcription of the appendix \
                (26)–(30) as printed (`crates/twbr-model/benches/common/appendix.rs`; it \
                assumes j_wzz = j_wxx as the appendix does, so it omits wheel terms the \
                generated code computes).",
        rows: &[
            reference("a_m_f_se/handwritten", "m, f, SE: hand-written"),
            row(
                "a_m_f_se/generated_separate",
                "m, f, SE: generated `mass_matrix` + `forces` + `input_matrix`",
            ),
            reference(
                "b_state_derivative/handwritten_cholesky",
                "state derivative: hand-written + nalgebra Cholesky + q̇ = Sᵀq̇r",
            ),
            row(
                "b_state_derivative/generated_from_params",
                "state derivative: generated `state_derivative(&Params)`",
            ),
            row(
                "b_state_derivative/generated_precomputed",
                "state derivative: generated `state_derivative_with(&Coefficients)`",
            ),
            reference(
                "c_rk4_10s_1khz/handwritten_cholesky",
                "RK4, 10 s at 1 kHz: hand-written",
            ),
            row("c_rk4_10s_1khz/generated", "RK4, 10 s at 1 kHz: generated"),
        ],
    },
    Table {
        title: "Fused against separate generated functions",
        bench: "vs_handwritten",
        about: "m, f and SE of `flexible_twbr`: the separate functions against the fused \
                `dynamics` (m, f, SE and Sᵀ in one pass, one `sin_cos` per angle).",
        rows: &[
            reference(
                "a_m_f_se/generated_separate",
                "`mass_matrix` + `forces` + `input_matrix`",
            ),
            row(
                "a_m_f_se/generated_dynamics_from_params",
                "`dynamics`, `Coefficients::new` per call (also Sᵀ)",
            ),
            row(
                "a_m_f_se/generated_dynamics_precomputed",
                "`dynamics`, coefficients precomputed (also Sᵀ)",
            ),
        ],
    },
    Table {
        title: "Exact linearization against finite differences",
        bench: "linearize",
        about: "A and B of `flexible_twbr` at a generic state: the exact Jacobians (one \
                Cholesky of m) against central differences of the state derivative \
                (`twbr_model::linearize_fd`).",
        rows: &[
            reference(
                "flexible_twbr_linearize/finite_differences",
                "`linearize_fd` (central differences)",
            ),
            row(
                "flexible_twbr_linearize/exact_static",
                "`flexible_twbr::linearize` (static)",
            ),
            row(
                "flexible_twbr_linearize/exact_dyn",
                "`DynModel::linearize` (exact, heap matrices)",
            ),
        ],
    },
    Table {
        title: "The N-segment trunk",
        bench: "segments",
        about: "`state_derivative` of `segmented_twbr_n{N}` against `flexible_twbr` \
                (the same robot as N = 1); N = 32 with the feature `segments-32`.",
        rows: &[
            reference("segments/flexible_twbr_state_derivative", "`flexible_twbr`"),
            row("segments/state_derivative/1", "N = 1"),
            row("segments/state_derivative/2", "N = 2"),
            row("segments/state_derivative/4", "N = 4"),
            row("segments/state_derivative/8", "N = 8"),
            row("segments/state_derivative/16", "N = 16"),
            row("segments/state_derivative/32", "N = 32"),
        ],
    },
    Table {
        title: "The articulated-body recursion against the Cholesky solve",
        bench: "segments",
        about: "q̇ and q̈r of `segmented_twbr_n16` and `_n32` (the members whose \
                `state_derivative` uses the recursion) for 256 random states (angles, rates \
                and torques in [−1, 1]), coefficients precomputed from opaque parameters, \
                both checked to solve m q̈r = f + SE u first: `state_derivative_with` (the \
                recursion, `forward_dynamics`) against `dynamics` + `MassFactor` + Sᵀq̇r.",
        rows: &[
            reference("recursion/cholesky/16", "N = 16: m, f, SE + Cholesky"),
            row("recursion/recursion/16", "N = 16: recursion"),
            reference("recursion/cholesky/32", "N = 32: m, f, SE + Cholesky"),
            row("recursion/recursion/32", "N = 32: recursion"),
        ],
    },
    Table {
        title: "Single against double precision",
        bench: "precision",
        about: "`flexible_twbr::single` against `flexible_twbr` on this (x86-64) host: \
                1,024 random states per iteration, coefficients precomputed from opaque \
                parameters, outputs checked close first. On a Cortex-M4F the f64 code is \
                software floating point; this table shows what the f32 code costs where \
                both precisions are in hardware.",
        rows: &[
            reference("precision_m_f_se/f64", "m, f, SE (`dynamics`): f64"),
            row("precision_m_f_se/f32", "m, f, SE (`dynamics`): f32"),
            reference(
                "precision_state_derivative/f64",
                "`state_derivative_with`: f64",
            ),
            row(
                "precision_state_derivative/f32",
                "`state_derivative_with`: f32",
            ),
        ],
    },
    Table {
        title: "Stiff models: 10 s of `fall` per method",
        bench: "stiff",
        about: "Wall time of a 10 s run (output every 1 ms) per method, against dopri5 on \
                the same model: `flexible_twbr` made stiff (k = 1e6 N·m/rad on a 0.1 kg \
                trunk), `segmented_twbr_n8`, and `segmented_twbr_n8` with springs 100× \
                stiffer; rk4 at the largest stable step that divides 1 ms.",
        rows: &[
            reference("stiff 10 s fall/flexible_twbr stiff, dopri5", ""),
            row("stiff 10 s fall/flexible_twbr stiff, rk4", ""),
            row("stiff 10 s fall/flexible_twbr stiff, sdirk4 tol=1e-8", ""),
            row("stiff 10 s fall/flexible_twbr stiff, sdirk4 tol=1e-11", ""),
            reference("stiff 10 s fall/segmented_twbr_n8, dopri5", ""),
            row("stiff 10 s fall/segmented_twbr_n8, rk4", ""),
            row("stiff 10 s fall/segmented_twbr_n8, sdirk4 tol=1e-8", ""),
            row("stiff 10 s fall/segmented_twbr_n8, sdirk4 tol=1e-11", ""),
            reference("stiff 10 s fall/segmented_twbr_n8 k×100, dopri5", ""),
            row("stiff 10 s fall/segmented_twbr_n8 k×100, rk4", ""),
            row(
                "stiff 10 s fall/segmented_twbr_n8 k×100, sdirk4 tol=1e-8",
                "",
            ),
            row(
                "stiff 10 s fall/segmented_twbr_n8 k×100, sdirk4 tol=1e-11",
                "",
            ),
        ],
    },
    Table {
        title: "The paper's scenarios: 1 s of simulated time",
        bench: "simulate",
        about: "`flexible_twbr` with its defaults, rk4 at 1 ms against dopri5 at 1e-9.",
        rows: &[
            reference("flexibility 1 s, rk4", "flexibility, rk4 dt = 1 ms"),
            row("flexibility 1 s, dopri5", "flexibility, dopri5 tol = 1e-9"),
            reference("fall 1 s, rk4", "fall, rk4 dt = 1 ms"),
            row("fall 1 s, dopri5", "fall, dopri5 tol = 1e-9"),
            reference("yaw 1 s, rk4", "yaw, rk4 dt = 1 ms"),
            row("yaw 1 s, dopri5", "yaw, dopri5 tol = 1e-9"),
        ],
    },
];

/// Criterion flags of `--quick`: enough to check the plumbing, not to measure.
pub const QUICK: &[&str] = &[
    "--warm-up-time",
    "0.2",
    "--measurement-time",
    "0.5",
    "--sample-size",
    "10",
];

/// What `cargo xtask benchmarks` does.
pub struct Options {
    /// Run the benches (else only read their last results).
    pub run: bool,
    /// Only these benches (names of [`BENCHES`]); empty: all.
    pub only: Vec<String>,
    /// Short measurements ([`QUICK`]); the page says so (also when written later from
    /// these results with `run: false`).
    pub quick: bool,
    /// Further criterion flags, e.g. `--save-baseline NAME` or `--baseline NAME`.
    pub criterion_args: Vec<String>,
    /// The page to write.
    pub out: PathBuf,
}

/// The file of the stiff bench's step counts, kept next to criterion's results.
const STEPS_FILE: &str = "criterion/twbr-stiff-steps.txt";

/// Present when the results in target/criterion come from a `--quick` run, so that a page
/// written later with `--no-run` still says so.
const QUICK_FILE: &str = "criterion/twbr-quick-run";

/// Runs the benches, reads the medians and writes the page.
pub fn run(root: &Path, opts: &Options) -> Result<()> {
    let target = crate::scale::target_dir(root);
    for name in &opts.only {
        if !BENCHES.iter().any(|b| b.name == name) {
            let known: Vec<&str> = BENCHES.iter().map(|b| b.name).collect();
            bail!(
                "--bench {name}: unknown; the benches are {}",
                known.join(", ")
            );
        }
    }
    let quick_marker = target.join(QUICK_FILE);
    if opts.run {
        if opts.quick {
            write_atomic(
                &quick_marker,
                b"criterion results of `cargo xtask benchmarks --quick`\n",
            )?;
        } else if quick_marker.exists() {
            std::fs::remove_file(&quick_marker)
                .with_context(|| format!("removing {}", quick_marker.display()))?;
        }
        for b in BENCHES
            .iter()
            .filter(|b| opts.only.is_empty() || opts.only.iter().any(|n| n == b.name))
        {
            run_bench(root, &target, b, opts)?;
        }
    }
    let medians = medians(&target.join("criterion"), &baseline(&opts.criterion_args))?;
    let steps = std::fs::read_to_string(target.join(STEPS_FILE)).ok();
    let quick = opts.quick || quick_marker.exists();
    // The peer section: the last `cargo xtask bench-peers`, else the page's own.
    let peers = crate::peers::last_section(&target).or_else(|| {
        std::fs::read_to_string(&opts.out)
            .ok()
            .and_then(|p| crate::peers::extract(&p))
    });
    // The Pinocchio section: the last `cargo xtask bench-peers`, else the page's own.
    let pinocchio = crate::peers::pinocchio::last_section(&target).or_else(|| {
        std::fs::read_to_string(&opts.out)
            .ok()
            .and_then(|p| crate::peers::pinocchio::extract(&p))
    });
    // The FMU section: the last `cargo xtask bench-fmu`, else the page's own.
    let fmu = crate::fmu_bench::last_section(&target).or_else(|| {
        std::fs::read_to_string(&opts.out)
            .ok()
            .and_then(|p| crate::fmu_bench::extract(&p))
    });
    // The Python section: the last `cargo xtask bench-python`, else the page's own.
    let python = crate::python_bench::last_section(&target).or_else(|| {
        std::fs::read_to_string(&opts.out)
            .ok()
            .and_then(|p| crate::python_bench::extract(&p))
    });
    let others: Vec<&str> = [&peers, &pinocchio, &fmu, &python]
        .into_iter()
        .filter_map(|s| s.as_deref())
        .collect();
    let page = page(&machine(), &medians, steps.as_deref(), quick, &others);
    write_atomic(&opts.out, page.as_bytes())?;
    println!("xtask: wrote {}", opts.out.display());
    Ok(())
}

/// The criterion folder a run writes: `--save-baseline NAME` → NAME, else `new`.
pub fn baseline(args: &[String]) -> String {
    args.iter()
        .position(|a| a == "--save-baseline")
        .and_then(|i| args.get(i + 1))
        .cloned()
        .unwrap_or_else(|| "new".into())
}

fn run_bench(root: &Path, target: &Path, b: &Bench, opts: &Options) -> Result<()> {
    let features = b.features.join(",");
    println!(
        "\n=== xtask benchmarks: cargo bench -p {}{} --bench {}",
        b.package,
        b.with_features(),
        b.name
    );
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.args(["bench", "-p", b.package]);
    if !features.is_empty() {
        cmd.args(["--features", &features]);
    }
    cmd.args(["--bench", b.name, "--"]).current_dir(root);
    if opts.quick {
        cmd.args(QUICK);
    }
    cmd.args(&opts.criterion_args);
    cmd.stderr(Stdio::piped());
    let mut child = cmd
        .spawn()
        .with_context(|| format!("starting cargo bench --bench {}", b.name))?;
    // The stiff bench prints its step counts on stderr: pass everything through, keep those.
    let mut steps = String::new();
    for line in BufReader::new(child.stderr.take().context("bench stderr")?).lines() {
        let line = line?;
        eprintln!("{line}");
        if b.name == "stiff" && line.contains(" steps (") {
            steps.push_str(&line);
            steps.push('\n');
        }
    }
    let status = child.wait()?;
    if !status.success() {
        bail!(
            "cargo bench -p {} --bench {} failed ({status})",
            b.package,
            b.name
        );
    }
    if !steps.is_empty() {
        write_atomic(&target.join(STEPS_FILE), steps.as_bytes())?;
    }
    Ok(())
}

/// Criterion's median (ns) of every benchmark under `criterion/`, by full id, read from
/// `<bench folder>/<baseline>/benchmark.json` and `estimates.json`.
pub fn medians(criterion: &Path, baseline: &str) -> Result<BTreeMap<String, f64>> {
    let mut out = BTreeMap::new();
    if criterion.is_dir() {
        collect(criterion, baseline, &mut out)?;
    }
    Ok(out)
}

fn collect(dir: &Path, baseline: &str, out: &mut BTreeMap<String, f64>) -> Result<()> {
    for e in std::fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))? {
        let path = e?.path();
        if !path.is_dir() {
            continue;
        }
        let meta = path.join("benchmark.json");
        if path.file_name().is_some_and(|n| n == baseline) && meta.exists() {
            let json = |p: &Path| -> Result<serde_json::Value> {
                let text = std::fs::read_to_string(p)
                    .with_context(|| format!("reading {}", p.display()))?;
                serde_json::from_str(&text).with_context(|| format!("{}: not JSON", p.display()))
            };
            let id = json(&meta)?["full_id"]
                .as_str()
                .with_context(|| format!("{}: no full_id", meta.display()))?
                .to_string();
            let est = path.join("estimates.json");
            let ns = json(&est)?["median"]["point_estimate"]
                .as_f64()
                .with_context(|| format!("{}: no median.point_estimate", est.display()))?;
            if !ns.is_finite() || ns <= 0.0 {
                bail!("{}: median {ns} ns is not a positive time", est.display());
            }
            out.insert(id, ns);
        } else {
            collect(&path, baseline, out)?;
        }
    }
    Ok(())
}

/// One line naming the machine: CPU model, cores, OS and kernel, compiler.
pub fn machine() -> String {
    let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let cpu = cpuinfo
        .lines()
        .find_map(|l| l.strip_prefix("model name"))
        .and_then(|l| l.split_once(':'))
        .map(|(_, v)| v.split_whitespace().collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let os = std::fs::read_to_string("/etc/os-release")
        .ok()
        .and_then(|t| {
            t.lines()
                .find_map(|l| l.strip_prefix("PRETTY_NAME="))
                .map(|v| v.trim_matches('"').to_string())
        })
        .unwrap_or_else(|| std::env::consts::OS.to_string());
    let kernel = std::fs::read_to_string("/proc/sys/kernel/osrelease")
        .map(|k| format!(", Linux {}", k.trim()))
        .unwrap_or_default();
    let rustc = Command::new("rustc")
        .arg("--version")
        .output()
        .ok()
        // "rustc 1.89.0 (29483883e 2025-08-04)": the version, without commit and date.
        .map(|o| {
            let v = String::from_utf8_lossy(&o.stdout).to_string();
            v.split_whitespace().take(2).collect::<Vec<_>>().join(" ")
        })
        .filter(|s| !s.is_empty())
        .map(|s| format!(", {s}"))
        .unwrap_or_default();
    format!(
        "{cpu}, {cores} core{}, {os}{kernel}{rustc}",
        if cores == 1 { "" } else { "s" }
    )
}

/// A time in ns, with three significant digits and a unit.
pub fn time(ns: f64) -> String {
    let (v, unit) = if ns < 1e3 {
        (ns, "ns")
    } else if ns < 1e6 {
        (ns / 1e3, "µs")
    } else if ns < 1e9 {
        (ns / 1e6, "ms")
    } else {
        (ns / 1e9, "s")
    };
    let digits = if v >= 100.0 {
        0
    } else if v >= 10.0 {
        1
    } else {
        2
    };
    format!("{v:.digits$} {unit}")
}

/// The first measured id that starts with `prefix` (ids are sorted, so this is stable).
fn find<'a>(medians: &'a BTreeMap<String, f64>, prefix: &str) -> Option<(&'a str, f64)> {
    medians
        .range(prefix.to_string()..)
        .take_while(|(k, _)| k.starts_with(prefix))
        .map(|(k, v)| (k.as_str(), *v))
        .next()
}

fn table(t: &Table, medians: &BTreeMap<String, f64>) -> String {
    let mut s = format!("| {} | median | ratio |\n|---|---|---|\n", "");
    let mut reference: Option<f64> = None;
    let mut any = false;
    for r in t.rows {
        let found = find(medians, r.id);
        let label = match (r.label, found) {
            ("", Some((id, _))) => format!("`{}`", id.rsplit(['/']).next().unwrap_or(id)),
            ("", None) => format!("`{}`", r.id.rsplit('/').next().unwrap_or(r.id)),
            (l, _) => l.to_string(),
        };
        let ns = found.map(|(_, v)| v);
        if r.reference {
            reference = ns;
        }
        any |= ns.is_some();
        let ratio = match (ns, reference) {
            (Some(_), _) if r.reference => "1".to_string(),
            (Some(v), Some(base)) => format!("{:.2}", v / base),
            _ => "–".to_string(),
        };
        let shown = ns.map(time).unwrap_or_else(|| "–".into());
        let label = if r.reference {
            format!("**{label}**")
        } else {
            label
        };
        s.push_str(&format!("| {label} | {shown} | {ratio} |\n"));
    }
    if !any {
        s.push_str("\n(not measured in this run)\n");
    }
    s
}

/// The whole page; `others` are the sections of the other commands, put in their order
/// before the baselines' section: those of `cargo xtask bench-peers`
/// ([`crate::peers::section`], [`crate::peers::pinocchio::section`]), of
/// `cargo xtask bench-fmu` ([`crate::fmu_bench::section`]) and of
/// `cargo xtask bench-python` ([`crate::python_bench::section`]), the ones there are.
pub fn page(
    machine: &str,
    medians: &BTreeMap<String, f64>,
    steps: Option<&str>,
    quick: bool,
    others: &[&str],
) -> String {
    let mut s = String::from(
        "<!-- Generated by `cargo xtask benchmarks`; edit crates/xtask/src/benchmarks.rs, \
         not this file. -->\n\
         # Benchmarks\n\n",
    );
    s.push_str(&format!("Measured on {machine}.\n\n"));
    if quick {
        s.push_str(
            "**A quick run** (`--quick`: criterion's `--warm-up-time 0.2 --measurement-time \
             0.5 --sample-size 10`): it checks that every bench runs and is read, and its \
             figures are not measurements. Run `cargo xtask benchmarks` on a quiet machine \
             for figures to quote.\n\n",
        );
    }
    s.push_str(
        "Each figure is criterion's median over its samples (release build). Each ratio is \
         against the bold row above it, measured in the same run, so ratios stay comparable \
         where absolute times move with the machine. A `–` is a benchmark this run did not \
         measure.\n\n\
         Regenerate this page with\n\n\
         ```sh\n\
         cargo xtask benchmarks                     # runs every bench below, then writes docs/benchmarks.md\n\
         cargo xtask benchmarks --bench linearize   # runs one bench (repeatable); the page shows what target/criterion holds\n\
         cargo xtask benchmarks --no-run            # only rewrites the page from target/criterion\n\
         cargo xtask benchmarks --quick             # short measurements, to check the plumbing\n\
         cargo xtask bench-peers                    # only the sections against CasADi's and sympy's C and against Pinocchio (needs gcc, g++ and the venv)\n\
         cargo xtask bench-peers --only pinocchio   # only the section against Pinocchio\n\
         cargo xtask bench-python                   # only the Python package's section (needs the venv)\n\
         ```\n\n",
    );
    for t in TABLES {
        let b = BENCHES
            .iter()
            .find(|b| b.name == t.bench)
            .expect("every table reads a listed bench");
        s.push_str(&format!(
            "## {}\n\n`cargo bench -p {}{} --bench {}`: {}\n\n",
            t.title,
            b.package,
            b.with_features(),
            b.name,
            t.about
        ));
        s.push_str(&table(t, medians));
        if t.bench == "stiff" {
            if let Some(steps) = steps {
                s.push_str(
                    "\nSteps, evaluations, Jacobians and LU factorisations of each run, and \
                     its largest coordinate deviation from dopri5 at 1e-11 (printed by the \
                     bench before it times the runs):\n\n```text\n",
                );
                s.push_str(steps);
                s.push_str("```\n");
            }
        }
        s.push('\n');
    }
    for other in others {
        s.push_str(other);
    }
    s.push_str(HISTORY);
    s
}

/// How to compare with earlier code: criterion baselines, not copies of old code.
const HISTORY: &str = "## Comparing with earlier code: criterion baselines\n\n\
The benches measure the code as it is. To see what a change does, save a baseline on the \
code before the change and compare the code after it with that baseline; criterion prints \
the change of each benchmark and its significance:\n\n\
```sh\n\
git stash                                            # or check out the earlier commit\n\
cargo xtask benchmarks -- --save-baseline before     # or: cargo bench -p twbr-model --bench vs_handwritten -- --save-baseline before\n\
git stash pop\n\
cargo bench -p twbr-model --bench vs_handwritten -- --baseline before\n\
```\n\n\
With `--save-baseline NAME` the page is written from that baseline's results. Baselines \
live in `target/criterion/` and are not committed. `cargo xtask scale-report --bench` \
adds the derivation side of the N-segment family (derivation time, operation counts, \
growth exponents; see [models.md](models.md#a-trunk-of-n-elastic-segments)).\n";

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, folder: &str, id: &str, median: f64) {
        let p = dir.join(folder);
        std::fs::create_dir_all(&p).unwrap();
        std::fs::write(
            p.join("benchmark.json"),
            format!("{{\"full_id\": \"{id}\"}}"),
        )
        .unwrap();
        std::fs::write(
            p.join("estimates.json"),
            format!("{{\"median\": {{\"point_estimate\": {median}}}}}"),
        )
        .unwrap();
    }

    #[test]
    fn medians_are_read_by_full_id_and_ratios_against_the_reference() {
        let dir = tempfile::tempdir().unwrap();
        let c = dir.path();
        write(
            c,
            "flexible_twbr_linearize/finite_differences/new",
            "flexible_twbr_linearize/finite_differences",
            5000.0,
        );
        write(
            c,
            "flexible_twbr_linearize/exact_static/new",
            "flexible_twbr_linearize/exact_static",
            400.0,
        );
        write(
            c,
            "flexible_twbr_linearize/exact_static/old",
            "flexible_twbr_linearize/exact_static",
            1.0,
        );
        let m = medians(c, "new").unwrap();
        assert_eq!(m.len(), 2);
        let t = TABLES.iter().find(|t| t.bench == "linearize").unwrap();
        let text = table(t, &m);
        assert!(text.contains("| 5.00 µs | 1 |"), "{text}");
        assert!(text.contains("| 400 ns | 0.08 |"), "{text}");
        assert!(text.contains("| – | – |"), "{text}");
        assert_eq!(medians(c, "old").unwrap().len(), 1);
    }

    #[test]
    fn times_and_baselines() {
        assert_eq!(time(61.04), "61.0 ns");
        assert_eq!(time(385.0), "385 ns");
        assert_eq!(time(5330.0), "5.33 µs");
        assert_eq!(time(4.316e6), "4.32 ms");
        assert_eq!(baseline(&["--save-baseline".into(), "x".into()]), "x");
        assert_eq!(baseline(&["--baseline".into(), "x".into()]), "new");
    }

    #[test]
    fn every_table_reads_a_listed_bench() {
        for t in TABLES {
            assert!(BENCHES.iter().any(|b| b.name == t.bench), "{}", t.title);
            assert!(
                t.rows[0].reference,
                "{}: the first row is a reference",
                t.title
            );
        }
    }

    #[test]
    fn the_page_names_the_machine_and_its_command() {
        let p = page("a CPU, 2 cores", &BTreeMap::new(), None, true, &[]);
        assert!(p.contains("Measured on a CPU, 2 cores."));
        assert!(p.contains("cargo xtask benchmarks"));
        assert!(p.contains("A quick run"));
        assert!(!p.contains(crate::peers::HEADING));
        let section = format!("{}\n\npeers\n\n", crate::peers::HEADING);
        let p = page("a CPU", &BTreeMap::new(), None, false, &[&section]);
        assert_eq!(crate::peers::extract(&p).as_deref(), Some(section.as_str()));
        assert!(p.ends_with(HISTORY));
        assert_eq!(crate::fmu_bench::extract(&p), None);
        let fmu = format!("{}\n\nfmu\n\n", crate::fmu_bench::HEADING);
        let python = format!("{}\n\npython\n\n", crate::python_bench::HEADING);
        let pin = format!("{}\n\npin\n\n", crate::peers::pinocchio::HEADING);
        let p = page(
            "a CPU",
            &BTreeMap::new(),
            None,
            false,
            &[&section, &pin, &fmu, &python],
        );
        assert_eq!(
            crate::python_bench::extract(&p).as_deref(),
            Some(python.as_str())
        );
        assert_eq!(crate::peers::extract(&p).as_deref(), Some(section.as_str()));
        assert_eq!(crate::fmu_bench::extract(&p).as_deref(), Some(fmu.as_str()));
        assert_eq!(
            crate::peers::pinocchio::extract(&p).as_deref(),
            Some(pin.as_str())
        );
        assert!(p.ends_with(&format!("{section}{pin}{fmu}{python}{HISTORY}")));
    }
}
