//! The Pinocchio section of `cargo xtask bench-peers`: twbr's generated `state_derivative`
//! and `linearize` against Pinocchio's `aba` and `computeABADerivatives` in C++, on models
//! that are not in twbr-model, generated at benchmark time in a scratch folder.
//!
//! 1. `python -m twbr_compare.pinocchio_bench --out target/pinocchio` derives each model
//!    (IR files), describes its Pinocchio model for the harness and writes the random
//!    states and the parameters both sides read;
//! 2. codegen turns the IR files into Rust in a scratch copy of twbr-model
//!    (`target/pinocchio/model`: the crate's hand-written sources, `src/generated/` only
//!    these models) and a bench crate (`target/pinocchio/bench`: `peers/pinocchio/main.rs`
//!    and the list of models), built with `--release` and `-C target-cpu=native`;
//! 3. `g++ -O3 -DNDEBUG -march=native` builds `peers/pinocchio/harness.cpp` against the
//!    Pinocchio headers of the venv's cmeel prefix (rebuilt only when the source, the flags
//!    or the include folders change); per model it writes Pinocchio's outputs at every
//!    state and prints its times;
//! 4. the bench binary checks twbr's outputs against those, then times twbr; this module
//!    renders the section of docs/benchmarks.md (also `target/pinocchio/section.md`, which
//!    `cargo xtask benchmarks` reads) and puts it into the page.
//!
//! Nothing of this is built or run by `cargo xtask test`.

use crate::write_atomic;
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The heading of the page's section.
pub const HEADING: &str = "## Against Pinocchio (C++): ABA and its derivatives";

/// Runs of one pass over all states; the figure is the best.
pub const RUNS: usize = 15;

/// Rounds of both sides in turn; the figure is the best over them.
pub const ROUNDS: usize = 3;

/// The scratch folder, under the cargo target folder.
pub fn folder(target: &Path) -> PathBuf {
    target.join("pinocchio")
}

/// The last rendered section (`target/pinocchio/section.md`), if a run wrote one.
pub fn last_section(target: &Path) -> Option<String> {
    crate::section::last(&folder(target))
}

/// The Pinocchio section of a page, if it has one.
pub fn extract(page: &str) -> Option<String> {
    crate::section::extract(page, HEADING)
}

/// The page with its Pinocchio section replaced by `section`.
pub fn splice(page: &str, section: &str) -> String {
    crate::section::splice(page, HEADING, section)
}

fn num(v: &serde_json::Value, what: &str) -> Result<f64> {
    v.as_f64().with_context(|| format!("no number {what}"))
}

fn time(v: &serde_json::Value, what: &str) -> Result<f64> {
    let ns = num(v, what)?;
    if !ns.is_finite() || ns <= 0.0 {
        bail!("{what}: {ns} ns is not a positive time");
    }
    Ok(ns)
}

/// What the C++ harness printed for one model.
#[derive(Debug, Clone, PartialEq)]
pub struct Harness {
    pub nq: u64,
    pub states: u64,
    pub aba_ns: f64,
    pub derivatives_ns: f64,
    pub pinocchio: String,
    pub eigen: String,
    pub compiler: String,
}

/// Parses the harness's JSON line.
pub fn parse_harness(text: &str) -> Result<Harness> {
    let v: serde_json::Value = serde_json::from_str(text.trim()).context("harness: not JSON")?;
    let s = |k: &str| -> Result<String> {
        Ok(v[k]
            .as_str()
            .with_context(|| format!("harness: no string {k}"))?
            .to_string())
    };
    Ok(Harness {
        nq: num(&v["nq"], "nq")? as u64,
        states: num(&v["states"], "states")? as u64,
        aba_ns: time(&v["aba_ns"], "aba_ns")?,
        derivatives_ns: time(&v["aba_derivatives_ns"], "aba_derivatives_ns")?,
        pinocchio: s("pinocchio")?,
        eigen: s("eigen")?,
        compiler: s("compiler")?,
    })
}

/// What the twbr bench printed for one model.
#[derive(Debug, Clone, PartialEq)]
pub struct Twbr {
    pub model: String,
    pub nq: u64,
    pub states: u64,
    pub runs: u64,
    /// Tolerances: q̈, and each block of A and B.
    pub tolerance: (f64, f64),
    /// Largest relative differences: q̈, ∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂u.
    pub max: [f64; 4],
    /// ns per state: state_derivative(&Params), Evaluator::state_derivative,
    /// linearize(&Params), Evaluator::linearize_into.
    pub ns: [f64; 4],
}

/// Parses one JSON line of the twbr bench.
pub fn parse_twbr(text: &str) -> Result<Twbr> {
    let v: serde_json::Value = serde_json::from_str(text.trim()).context("bench: not JSON")?;
    let max = &v["max"];
    let ns = &v["ns"];
    Ok(Twbr {
        model: v["model"].as_str().context("bench: no model")?.to_string(),
        nq: num(&v["nq"], "nq")? as u64,
        states: num(&v["states"], "states")? as u64,
        runs: num(&v["runs"], "runs")? as u64,
        tolerance: (
            num(&v["tolerance"]["acceleration"], "tolerance.acceleration")?,
            num(&v["tolerance"]["jacobian"], "tolerance.jacobian")?,
        ),
        max: [
            num(&max["acceleration"], "max.acceleration")?,
            num(&max["ddq_dq"], "max.ddq_dq")?,
            num(&max["ddq_dv"], "max.ddq_dv")?,
            num(&max["ddq_du"], "max.ddq_du")?,
        ],
        ns: [
            time(&ns["state_derivative"], "ns.state_derivative")?,
            time(
                &ns["evaluator_state_derivative"],
                "ns.evaluator_state_derivative",
            )?,
            time(&ns["linearize"], "ns.linearize")?,
            time(&ns["evaluator_linearize"], "ns.evaluator_linearize")?,
        ],
    })
}

/// One model of the run: its label (from models.json) and both sides' results.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    pub label: String,
    pub twbr: Twbr,
    pub pin: Harness,
}

impl Measured {
    /// The best time of each function over `self` and `other` (another round), and the
    /// largest differences of either.
    pub fn keep_best(&mut self, other: &Measured) {
        let (p, o) = (&mut self.pin, &other.pin);
        p.aba_ns = p.aba_ns.min(o.aba_ns);
        p.derivatives_ns = p.derivatives_ns.min(o.derivatives_ns);
        let (t, o) = (&mut self.twbr, &other.twbr);
        for (a, b) in t.ns.iter_mut().zip(o.ns) {
            *a = a.min(b);
        }
        for (a, b) in t.max.iter_mut().zip(o.max) {
            *a = a.max(b);
        }
    }
}

/// A time, in ns below 10 µs and in µs above.
fn t(ns: f64) -> String {
    if ns < 10_000.0 {
        format!("{ns:.0} ns")
    } else {
        format!("{:.1} µs", ns / 1000.0)
    }
}

/// The section of docs/benchmarks.md.
pub fn section(machine: &str, rows: &[Measured], cxx: &str) -> String {
    let first = rows.first();
    let (states, runs) = first.map_or((0, 0), |m| (m.twbr.states, m.twbr.runs));
    let (tol_a, tol_j) = first.map_or((0.0, 0.0), |m| m.twbr.tolerance);
    let versions = first.map_or(String::new(), |m| {
        format!(
            "Pinocchio {} (cmeel's `pin` wheel), Eigen {}, g++ {}",
            m.pin.pinocchio, m.pin.eigen, m.pin.compiler
        )
    });
    let mut s = format!(
        "{HEADING}\n\n\
         `cargo xtask bench-peers --only pinocchio` (also run by `cargo xtask bench-peers`; \
         not part of `cargo xtask benchmarks`): twbr's generated code against Pinocchio in \
         C++ on the same machine in the same run, {states} random states per model (joint \
         angles in [−π, π], rates in [−2, 2] rad/s, torques in [−1, 1] N·m, the same states \
         for both), the best of {runs} runs over all of them and of {ROUNDS} rounds of both \
         sides in turn, in time per state. Measured on {machine}.\n\n\
         - **Pinocchio**: {versions} ({cxx}); `aba(model, data, q, v, tau)` and \
         `computeABADerivatives(model, data, q, v, tau)` (q̈, ∂q̈/∂q, ∂q̈/∂v and M⁻¹), their \
         templates instantiated in the harness (`peers/pinocchio/harness.cpp`), τ = E u \
         formed before the loop. The model is built joint by joint from Pinocchio's own \
         model of the URDF (`pin.buildModelFromUrdf`, the Z1's gripper locked by \
         `buildReducedModel`; the chains from the same lengths and masses), since the \
         wheel lacks the `urdf_model` headers its C++ URDF parser includes. Its \
         templates are compiled in the harness with the flags above, not taken from the \
         wheel's `libpinocchio_default`.\n\
         - **twbr**: each model derived (`python -m twbr_compare.pinocchio_bench`) and \
         generated by codegen into a scratch copy of twbr-model at benchmark time, built \
         with `--release` and `-C target-cpu=native`; `state_derivative(&Params)` and \
         `linearize(&Params)` (A of 2n×2n, B of 2n×nu), the parameters through `black_box` \
         at every call, and the same through an `Evaluator` built once \
         (`Evaluator::state_derivative`, and `Evaluator::linearize_into`, which writes A and \
         B in place as Pinocchio writes its `Data`, rather than returning them).\n\n\
         The chains are `derive/twbr_compare/chain.py` (N uniform rods of 1/N kg and 1/N m, \
         joints about y, one torque at the pivot) in relative angles and in absolute ones \
         (each rod's angle from the vertical; Pinocchio's model is in relative angles, q = \
         L⁻¹ θ, and its outputs are brought to θ by L before the check, outside the timed \
         loops); `docs/examples/planar_chain.py` and `docs/examples/z1_arm.py` are `twbr \
         import-urdf`'s files of their URDFs. Joint damping is 0 on both sides (twbr's \
         damping parameters set to 0 at run time, its code still multiplies by them; \
         Pinocchio's `aba` has no joint damping). Before anything is timed, at every state, \
         q̈ of both twbr paths is checked against `aba` within {tol_a:e} of the largest |q̈|, \
         and the blocks ∂q̈/∂q, ∂q̈/∂q̇ and ∂q̈/∂u of A and B against \
         `computeABADerivatives` within {tol_j:e} of each block's largest entry.\n\n\
         | model | n | `aba` | twbr `state_derivative` | ÷ `aba` | `Evaluator` | ÷ `aba` | \
         `computeABADerivatives` | twbr `linearize` | ÷ Pinocchio | `Evaluator` (`linearize_into`) \
         | ÷ Pinocchio |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n"
    );
    for m in rows {
        let (p, d) = (m.pin.aba_ns, m.pin.derivatives_ns);
        let ns = m.twbr.ns;
        s.push_str(&format!(
            "| {} | {} | {} | {} | {:.2} | {} | {:.2} | {} | {} | {:.2} | {} | {:.2} |\n",
            m.label,
            m.twbr.nq,
            t(p),
            t(ns[0]),
            ns[0] / p,
            t(ns[1]),
            ns[1] / p,
            t(d),
            t(ns[2]),
            ns[2] / d,
            t(ns[3]),
            ns[3] / d,
        ));
    }
    s.push_str("\nA ratio below 1 is twbr faster.");
    // The largest ratio of each twbr path over all models.
    let worst = |what: &str, path: usize, pin: fn(&Harness) -> f64| {
        rows.iter()
            .map(|m| (m.twbr.ns[path] / pin(&m.pin), m.label.as_str()))
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(r, label)| format!("{what} {r:.2} on the {label}"))
    };
    let worst: Vec<String> = [
        worst("`state_derivative`", 0, |p| p.aba_ns),
        worst("its `Evaluator`", 1, |p| p.aba_ns),
        worst("`linearize`", 2, |p| p.derivatives_ns),
        worst("its `Evaluator`", 3, |p| p.derivatives_ns),
    ]
    .into_iter()
    .flatten()
    .collect();
    if !worst.is_empty() {
        s.push_str(&format!(
            " The largest ratios over the models: {}.",
            worst.join(", ")
        ));
    }
    s.push_str(
        " The largest differences from Pinocchio over all states (q̈; ∂q̈/∂q, ∂q̈/∂q̇, \
         ∂q̈/∂u):\n\n",
    );
    for m in rows {
        let [a, dq, dv, du] = m.twbr.max;
        s.push_str(&format!(
            "- {}: {a:.1e}; {dq:.1e}, {dv:.1e}, {du:.1e}\n",
            m.label
        ));
    }
    s.push('\n');
    s
}

/// What the Pinocchio part of `cargo xtask bench-peers` does.
pub struct Options {
    /// The page whose Pinocchio section is written.
    pub out: PathBuf,
    /// The chain lengths.
    pub chain: Vec<u32>,
    /// Random states per model.
    pub states: u32,
}

fn run_step(cmd: &mut Command, what: &str) -> Result<()> {
    println!("\n=== xtask bench-peers: {what}");
    let status = cmd.status().with_context(|| format!("starting {what}"))?;
    if !status.success() {
        bail!("{what} failed ({status})");
    }
    Ok(())
}

fn output(cmd: &mut Command, what: &str) -> Result<String> {
    println!("\n=== xtask bench-peers: {what}");
    let out = cmd
        .stderr(std::process::Stdio::inherit())
        .output()
        .with_context(|| format!("starting {what}"))?;
    if !out.status.success() {
        bail!("{what} failed ({})", out.status);
    }
    String::from_utf8(out.stdout).with_context(|| format!("{what}: output not UTF-8"))
}

/// The Pinocchio headers, Eigen's and boost's: the venv's cmeel prefix (Pinocchio, boost)
/// and the first Eigen found (cmeel's `include/eigen3`, else the one CasADi ships).
fn include_dirs(python: &Path) -> Result<Vec<PathBuf>> {
    let purelib = Command::new(python)
        .args([
            "-c",
            "import sysconfig; print(sysconfig.get_paths()['purelib'])",
        ])
        .output()
        .context("asking the venv's Python for its site-packages")?;
    let site = PathBuf::from(String::from_utf8_lossy(&purelib.stdout).trim());
    let cmeel = site.join("cmeel.prefix").join("include");
    if !cmeel.join("pinocchio").join("multibody.hpp").is_file() {
        bail!(
            "{} has no Pinocchio headers: install pin (derive/requirements-dev.txt)",
            cmeel.display()
        );
    }
    let eigen = [
        cmeel.join("eigen3"),
        site.join("casadi").join("include").join("eigen3"),
    ]
    .into_iter()
    .find(|d| d.join("Eigen").join("Core").is_file())
    .context("no Eigen headers in the venv (cmeel's include/eigen3 or casadi's)")?;
    Ok(vec![cmeel, eigen])
}

/// The flags of the twbr side's build.
pub const RUSTFLAGS: &str = "-C target-cpu=native";

/// The compiler flags of the harness (those of Pinocchio's CMake target, and -O3).
pub const CXX_FLAGS: &[&str] = &[
    "-std=c++17",
    "-O3",
    "-DNDEBUG",
    "-march=native",
    "-DBOOST_MPL_LIMIT_LIST_SIZE=30",
    "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
    "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
    "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
];

/// Builds the harness unless the binary was built from this source with these flags.
fn build_harness(root: &Path, dir: &Path, includes: &[PathBuf]) -> Result<PathBuf> {
    let src = root.join("peers/pinocchio/harness.cpp");
    let exe = dir.join("harness");
    let stamp = dir.join("harness.stamp");
    let mut key = std::fs::read_to_string(&src).context("reading harness.cpp")?;
    key.push_str(&format!("{CXX_FLAGS:?}{includes:?}"));
    if exe.is_file() && std::fs::read_to_string(&stamp).ok().as_deref() == Some(key.as_str()) {
        println!("\n=== xtask bench-peers: the Pinocchio harness is up to date");
        return Ok(exe);
    }
    let _ = std::fs::remove_file(&stamp);
    let mut cmd = Command::new("g++");
    cmd.args(CXX_FLAGS);
    for i in includes {
        cmd.arg("-I").arg(i);
    }
    cmd.arg(&src).arg("-o").arg(&exe);
    run_step(&mut cmd, "g++ peers/pinocchio/harness.cpp (a few minutes)")?;
    write_atomic(&stamp, key.as_bytes())?;
    Ok(exe)
}

/// The scratch copy of twbr-model with only `models`' generated code, and the bench crate.
fn write_crates(root: &Path, dir: &Path, names: &[String]) -> Result<PathBuf> {
    let mut ir = Vec::new();
    for n in names {
        let p = dir.join("ir").join(format!("{n}.json"));
        let text =
            std::fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?;
        ir.push((format!("{n}.json"), text));
    }
    let files = twbr_codegen::generate(&ir).map_err(|e| anyhow::anyhow!("codegen: {e}"))?;
    let model = dir.join("model");
    let src = model.join("src");
    let generated = src.join("generated");
    std::fs::create_dir_all(&generated)?;
    for old in std::fs::read_dir(&generated)? {
        let old = old?.path();
        let keep = old
            .file_name()
            .and_then(|f| f.to_str())
            .and_then(|f| f.strip_suffix(".rs"))
            .is_some_and(|stem| stem == "mod" || names.iter().any(|n| n == stem));
        if !keep {
            std::fs::remove_file(&old)?;
        }
    }
    let prefix = "crates/twbr-model/src/generated/";
    for (path, text) in &files {
        if let Some(file) = path.strip_prefix(prefix) {
            let dest = generated.join(file);
            // Unchanged files keep their time, so cargo rebuilds only what changed.
            if std::fs::read_to_string(&dest).ok().as_deref() != Some(text.as_str()) {
                write_atomic(&dest, text.as_bytes())?;
            }
        }
    }
    let own = root.join("crates/twbr-model/src");
    for f in std::fs::read_dir(&own)? {
        let f = f?.path();
        if f.extension().is_some_and(|e| e == "rs") {
            let text = std::fs::read_to_string(&f)?;
            let dest = src.join(f.file_name().expect("a file"));
            if std::fs::read_to_string(&dest).ok().as_deref() != Some(text.as_str()) {
                write_atomic(&dest, text.as_bytes())?;
            }
        }
    }
    let same = |dest: &Path, text: &str| -> Result<()> {
        if std::fs::read_to_string(dest).ok().as_deref() != Some(text) {
            write_atomic(dest, text.as_bytes())?;
        }
        Ok(())
    };
    same(
        &model.join("Cargo.toml"),
        "[package]\nname = \"twbr-model\"\nversion = \"0.0.0\"\nedition = \"2021\"\n\
         publish = false\n\n[lib]\ntest = false\ndoctest = false\n\n\
         [features]\ndefault = [\"std\"]\nstd = [\"nalgebra/std\"]\nsegments-32 = []\n\n\
         [dependencies]\nnalgebra = { version = \"=0.35.0\", default-features = false, \
         features = [\"libm\"] }\nlibm = \"=0.2.16\"\n",
    )?;
    let bench = dir.join("bench");
    std::fs::create_dir_all(bench.join("src"))?;
    same(
        &bench.join("Cargo.toml"),
        "[package]\nname = \"twbr-pinocchio-bench\"\nversion = \"0.0.0\"\nedition = \"2021\"\n\
         publish = false\n\n# A scratch crate of `cargo xtask bench-peers`, outside every \
         workspace.\n[workspace]\n\n\
         [dependencies]\ntwbr-model = { path = \"../model\" }\n\
         nalgebra = { version = \"=0.35.0\", default-features = false }\n\n\
         [profile.release]\ndebug = false\n",
    )?;
    if !bench.join("Cargo.lock").is_file() {
        std::fs::copy(root.join("peers/Cargo.lock"), bench.join("Cargo.lock"))
            .context("copying peers/Cargo.lock")?;
    }
    same(
        &bench.join("src/main.rs"),
        &std::fs::read_to_string(root.join("peers/pinocchio/main.rs"))
            .context("reading peers/pinocchio/main.rs")?,
    )?;
    same(
        &bench.join("src/models.rs"),
        &format!("twbr_pinocchio_models!({});\n", names.join(", ")),
    )?;
    Ok(bench)
}

/// Derives the models, builds both sides, checks and times them, writes the section.
pub fn run(root: &Path, python: &Path, opts: &Options) -> Result<()> {
    let target = crate::scale::target_dir(root);
    let dir = folder(&target);
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut derive = Command::new(python);
    derive
        .args(["-m", "twbr_compare.pinocchio_bench", "--out"])
        .arg(&dir)
        .arg("--states")
        .arg(opts.states.to_string())
        .arg("--chain")
        .args(opts.chain.iter().map(|n| n.to_string()))
        .env("PYTHONPATH", root.join("derive"))
        .env("PYTHONHASHSEED", "0")
        .current_dir(root);
    run_step(&mut derive, "python -m twbr_compare.pinocchio_bench")?;
    let manifest: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("models.json")).context("reading models.json")?,
    )
    .context("models.json: not JSON")?;
    let models = manifest["models"]
        .as_array()
        .context("models.json: no models")?;
    let names: Vec<String> = models
        .iter()
        .map(|m| m["name"].as_str().map(str::to_string))
        .collect::<Option<_>>()
        .context("models.json: a model without a name")?;
    let bench = write_crates(root, &dir, &names)?;
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let bench_target = dir.join("target");
    run_step(
        Command::new(cargo)
            .args(["build", "--release", "--manifest-path"])
            .arg(bench.join("Cargo.toml"))
            .env("CARGO_TARGET_DIR", &bench_target)
            .env("RUSTFLAGS", RUSTFLAGS)
            .current_dir(root),
        "cargo build --release: twbr's generated code (the scratch crate)",
    )?;
    let includes = include_dirs(python)?;
    let harness = build_harness(root, &dir, &includes)?;
    // The 1-minute load average before the timing, on the console (not on the page: the
    // docs name no load average, tests/tests/docs.rs): the machine may be shared.
    if let Some(l) = std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|l| l.split_whitespace().next()?.parse::<f64>().ok())
    {
        println!("xtask: load average {l:.1} before the timing");
    }
    // Both sides in turn, ROUNDS times, each figure the best over the rounds: the two
    // sides see the same spells of load from whatever else runs on the machine.
    let mut rows: Vec<Measured> = Vec::new();
    for round in 1..=ROUNDS {
        let mut pin = Vec::new();
        for n in &names {
            let out = output(
                Command::new(&harness)
                    .arg(dir.join(format!("{n}.pin")))
                    .arg(dir.join(format!("{n}.states")))
                    .arg(dir.join(format!("{n}.out.bin")))
                    .arg(RUNS.to_string()),
                &format!("Pinocchio harness: {n} (round {round} of {ROUNDS})"),
            )?;
            pin.push(parse_harness(&out).with_context(|| format!("harness, {n}"))?);
        }
        let text = output(
            Command::new(bench_target.join("release").join("twbr-pinocchio-bench"))
                .arg(&dir)
                .arg(RUNS.to_string()),
            &format!(
                "twbr's generated code: check against Pinocchio, then time (round {round} of \
                 {ROUNDS})"
            ),
        )?;
        let twbr: Vec<Twbr> = text
            .lines()
            .filter(|l| l.starts_with('{'))
            .map(parse_twbr)
            .collect::<Result<_>>()?;
        for (i, ((m, p), name)) in models.iter().zip(pin).zip(&names).enumerate() {
            let tw = twbr
                .iter()
                .find(|t| &t.model == name)
                .with_context(|| format!("the bench printed nothing for {name}"))?
                .clone();
            if tw.nq != p.nq || tw.states != p.states {
                bail!("{name}: twbr and the harness ran different sizes or states");
            }
            let now = Measured {
                label: m["label"]
                    .as_str()
                    .with_context(|| format!("models.json: {name} has no label"))?
                    .to_string(),
                twbr: tw,
                pin: p,
            };
            match rows.get_mut(i) {
                Some(best) => best.keep_best(&now),
                None => rows.push(now),
            }
        }
    }
    let cxx = CXX_FLAGS[1..4].join(" ");
    let s = section(&crate::benchmarks::machine(), &rows, &cxx);
    write_atomic(&dir.join("section.md"), s.as_bytes())?;
    let page = std::fs::read_to_string(&opts.out)
        .with_context(|| format!("reading {}", opts.out.display()))?;
    write_atomic(&opts.out, splice(&page, &s).as_bytes())?;
    println!(
        "\n{s}xtask: wrote the Pinocchio section of {}",
        opts.out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const HARNESS: &str = "{\"nq\": 4, \"states\": 1000, \"runs\": 15, \"aba_ns\": 200.5, \
        \"aba_derivatives_ns\": 1000.25, \"pinocchio\": \"4.1.0\", \"eigen\": \"3.4.0\", \
        \"compiler\": \"12.2.0\", \"sink\": \"-3.5\"}\n";
    const TWBR: &str = "{\"model\": \"chain_relative_n4\", \"nq\": 4, \"nu\": 1, \
        \"states\": 1000, \"runs\": 15, \"tolerance\": {\"acceleration\": 1e-10, \
        \"jacobian\": 1e-10}, \"max\": {\"acceleration\": 2e-15, \"ddq_dq\": 3e-15, \
        \"ddq_dv\": 4e-15, \"ddq_du\": 5e-16}, \"ns\": {\"state_derivative\": 100.000, \
        \"evaluator_state_derivative\": 50.000, \"linearize\": 500.000, \
        \"evaluator_linearize\": 250.000}}";

    #[test]
    fn both_sides_are_read_and_rendered_with_ratios() {
        let pin = parse_harness(HARNESS).unwrap();
        assert_eq!((pin.nq, pin.states), (4, 1000));
        assert_eq!((pin.aba_ns, pin.derivatives_ns), (200.5, 1000.25));
        assert_eq!(pin.eigen, "3.4.0");
        let tw = parse_twbr(TWBR).unwrap();
        assert_eq!(tw.model, "chain_relative_n4");
        assert_eq!(tw.ns, [100.0, 50.0, 500.0, 250.0]);
        assert_eq!(tw.max[3], 5e-16);
        let mut slow = tw.clone();
        slow.ns = [150.0, 40.0, 1100.0, 260.0];
        let rows = [
            Measured {
                label: "chain of 4 rods".into(),
                twbr: tw,
                pin: pin.clone(),
            },
            Measured {
                label: "arm".into(),
                twbr: slow,
                pin,
            },
        ];
        let s = section("a CPU", &rows, "-O3");
        assert!(s.starts_with(HEADING), "{s}");
        assert!(s.contains("Measured on a CPU."), "{s}");
        assert!(
            s.contains(
                "| chain of 4 rods | 4 | 200 ns | 100 ns | 0.50 | 50 ns | 0.25 | 1000 ns | \
                 500 ns | 0.50 | 250 ns | 0.25 |"
            ),
            "{s}"
        );
        assert!(s.contains("- chain of 4 rods: 2.0e-15; 3.0e-15, 4.0e-15, 5.0e-16"));
        // The largest ratio of each path, and the model it is on.
        assert!(
            s.contains(
                "The largest ratios over the models: `state_derivative` 0.75 on the arm, its \
                 `Evaluator` 0.25 on the chain of 4 rods, `linearize` 1.10 on the arm, its \
                 `Evaluator` 0.26 on the arm."
            ),
            "{s}"
        );
        assert!(s.contains("Pinocchio 4.1.0 (cmeel's `pin` wheel), Eigen 3.4.0, g++ 12.2.0 (-O3)"));
        assert_eq!(t(12_345.0), "12.3 µs");
    }

    #[test]
    fn rounds_keep_each_best_time_and_the_largest_difference() {
        let pin = parse_harness(HARNESS).unwrap();
        let tw = parse_twbr(TWBR).unwrap();
        let mut best = Measured {
            label: "m".into(),
            twbr: tw.clone(),
            pin: pin.clone(),
        };
        let mut other = best.clone();
        other.pin.aba_ns = 150.0;
        other.pin.derivatives_ns = 2000.0;
        other.twbr.ns = [90.0, 60.0, 600.0, 200.0];
        other.twbr.max = [1e-15, 9e-15, 1e-15, 1e-15];
        best.keep_best(&other);
        assert_eq!((best.pin.aba_ns, best.pin.derivatives_ns), (150.0, 1000.25));
        assert_eq!(best.twbr.ns, [90.0, 50.0, 500.0, 200.0]);
        assert_eq!(best.twbr.max, [2e-15, 9e-15, 4e-15, 1e-15]);
    }

    #[test]
    fn bad_output_is_refused() {
        assert!(parse_harness("not json").is_err());
        assert!(parse_harness(&HARNESS.replace("200.5", "-1")).is_err());
        assert!(parse_twbr(&TWBR.replace("\"linearize\": 500.000", "\"linearize\": 0")).is_err());
        let page = format!("# B\n\n{HEADING}\n\nold\n\n## Comparing with earlier code: x\n");
        let new = splice(&page, &format!("{HEADING}\n\nnew\n\n"));
        assert!(new.contains("new") && !new.contains("old"), "{new}");
        assert_eq!(
            extract(&new).as_deref(),
            Some(&*format!("{HEADING}\n\nnew\n\n"))
        );
    }
}
