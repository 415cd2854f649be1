//! `cargo xtask bench-peers`: flexible_twbr's generated code against the code generators a
//! user would pick instead, measured in one binary.
//!
//! 1. `python -m twbr_compare.peers --out target/peers/c` (the repo's venv) writes CasADi's C
//!    of the unshortened derivation and sympy's C of the independent Kane derivation;
//! 2. `cargo run --release --manifest-path peers/Cargo.toml` (its own workspace, the C built
//!    by its build.rs with `gcc -O3`) checks that every implementation agrees with twbr's
//!    generated functions, then times each path and writes `target/peers/results.json`;
//! 3. this module counts the operations of each path in its source ([`ops`]), renders the
//!    section of docs/benchmarks.md (also kept as `target/peers/section.md`, which
//!    `cargo xtask benchmarks` reads) and puts it into the page, leaving the rest as it is.
//!
//! Nothing of this is built or run by `cargo xtask test`.

pub mod ops;
pub mod pinocchio;

use crate::write_atomic;
use anyhow::{bail, Context, Result};
use ops::Ops;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The heading of the page's section.
pub const HEADING: &str = "## Against other code generators: CasADi and sympy";

/// The folder of the peers' C and the results, under the cargo target folder.
pub fn folder(target: &Path) -> PathBuf {
    target.join("peers")
}

/// The last rendered section (`target/peers/section.md`), if a run wrote one.
pub fn last_section(target: &Path) -> Option<String> {
    crate::section::last(&folder(target))
}

/// The peer section of a page (from its heading to the next `## ` heading), if it has one.
pub fn extract(page: &str) -> Option<String> {
    crate::section::extract(page, HEADING)
}

/// The page with its peer section replaced by `section` (see [`crate::section::splice`]).
pub fn splice(page: &str, section: &str) -> String {
    crate::section::splice(page, HEADING, section)
}

/// One timed path of the results file.
#[derive(Debug, Clone, PartialEq)]
pub struct Timed {
    pub group: String,
    pub id: String,
    pub label: String,
    pub ns: f64,
}

/// What the bench binary wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Results {
    pub states: u64,
    pub runs: u64,
    pub tolerance: f64,
    /// (implementation, output, largest difference relative to the output's scale).
    pub checked: Vec<(String, String, f64)>,
    /// Entries where the hand-written transcription differs.
    pub handwritten_differs: Vec<String>,
    pub rows: Vec<Timed>,
}

/// Parses `target/peers/results.json`.
pub fn parse_results(text: &str) -> Result<Results> {
    let v: serde_json::Value = serde_json::from_str(text).context("results: not JSON")?;
    let num = |x: &serde_json::Value, what: &str| -> Result<f64> {
        x.as_f64()
            .with_context(|| format!("results: no number {what}"))
    };
    let string = |x: &serde_json::Value, what: &str| -> Result<String> {
        Ok(x.as_str()
            .with_context(|| format!("results: no string {what}"))?
            .to_string())
    };
    let list = |x: &serde_json::Value, what: &str| -> Result<Vec<serde_json::Value>> {
        Ok(x.as_array()
            .with_context(|| format!("results: no list {what}"))?
            .clone())
    };
    let mut checked = Vec::new();
    for c in list(&v["agreement"]["checked"], "agreement.checked")? {
        checked.push((
            string(&c["implementation"], "implementation")?,
            string(&c["output"], "output")?,
            num(&c["max"], "max")?,
        ));
    }
    let mut rows = Vec::new();
    for r in list(&v["rows"], "rows")? {
        let ns = num(&r["ns"], "ns")?;
        if !ns.is_finite() || ns <= 0.0 {
            bail!("results: {ns} ns is not a positive time");
        }
        rows.push(Timed {
            group: string(&r["group"], "group")?,
            id: string(&r["id"], "id")?,
            label: string(&r["label"], "label")?,
            ns,
        });
    }
    Ok(Results {
        states: num(&v["states"], "states")? as u64,
        runs: num(&v["runs"], "runs")? as u64,
        tolerance: num(&v["tolerance"], "tolerance")?,
        checked,
        handwritten_differs: list(
            &v["agreement"]["handwritten_differs"],
            "handwritten_differs",
        )?
        .iter()
        .map(|x| string(x, "entry"))
        .collect::<Result<_>>()?,
        rows,
    })
}

/// The dense products of the state derivative around m, f, SE: f + SE·u and Sᵀq̇r
/// (nalgebra, 4×2 and 7×4).
pub fn dense_products() -> Ops {
    let (nq, nk, nu) = (7, 4, 2);
    Ops {
        mul: nk * nu + nq * nk,
        add: nk * (nu - 1) + nk + nq * (nk - 1),
        ..Ops::default()
    }
}

/// A dense n×n Cholesky factorisation with both triangular solves, every entry used.
pub fn dense_cholesky_solve(n: u64) -> Ops {
    let tri = n * (n - 1) / 2; // products below the diagonal of one triangular solve
    let off: u64 = (0..n).map(|j| (n - 1 - j) * j).sum();
    Ops {
        mul: tri + off + 2 * tri,
        sub: tri + off + 2 * tri,
        div: tri + 2 * n,
        sqrt: n,
        ..Ops::default()
    }
}

const GENERATED: &str = "crates/twbr-model/src/generated/flexible_twbr.rs";
const APPENDIX: &str = "crates/twbr-model/benches/common/appendix.rs";

/// The operations of each timed path (group, id), counted in its source.
pub fn operations(root: &Path, c: &Path) -> Result<Vec<((&'static str, &'static str), Ops)>> {
    let read =
        |p: &Path| std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()));
    let twbr = read(&root.join(GENERATED))?;
    let hand = read(&root.join(APPENDIX))?;
    let sympy = read(&c.join("peers_sympy.c"))?;
    let casadi = |name: &str| -> Result<Ops> {
        ops::count(&read(&c.join(format!("{name}.c")))?, "casadi_f0")
            .with_context(|| format!("{name}.c"))
    };
    let separate = ops::count_all(&twbr, &["mass_matrix", "forces", "input_matrix"])?;
    let fused = ops::count(&twbr, "dynamics")?;
    let equations = ops::count(&twbr, "equations")?;
    let at = ops::count_all(
        &twbr,
        &[
            "Configuration::new",
            "Configuration::mass_matrix",
            "Configuration::forces",
            "Configuration::input_matrix",
        ],
    )?;
    let solve = ops::count_all(&twbr, &["MassFactor::new", "MassFactor::solve"])?;
    let with = fused + solve + dense_products();
    let params = with + ops::count(&twbr, "Coefficients::new")?;
    let hand_terms = ops::count(&hand, "m_f_se")?;
    let hand_sd =
        hand_terms + ops::count(&hand, "s_transpose")? + dense_cholesky_solve(4) + dense_products();
    Ok(vec![
        (("m_f_se", "handwritten"), hand_terms),
        (
            ("m_f_se", "sympy"),
            ops::count(&sympy, "peers_sympy_m_f_se")?,
        ),
        (("m_f_se", "casadi"), casadi("peers_casadi_m_f_se")?),
        (("m_f_se", "casadi_cse"), casadi("peers_casadi_cse_m_f_se")?),
        (("m_f_se", "twbr_separate"), separate),
        (("m_f_se", "twbr_dynamics"), fused),
        (("m_f_se", "twbr_equations"), equations),
        (("m_f_se", "twbr_evaluator"), at),
        (
            ("m_f_se", "floor_trig"),
            Ops {
                sincos: 4,
                ..Ops::default()
            },
        ),
        (("m_f_se", "twbr_dyn"), separate),
        (
            ("m_f_se", "twbr_dyn_terms"),
            fused + ops::count(&twbr, "Coefficients::new")?,
        ),
        (("state_derivative", "handwritten"), hand_sd),
        (
            ("state_derivative", "sympy"),
            ops::count(&sympy, "peers_sympy_sd")?,
        ),
        (("state_derivative", "casadi"), casadi("peers_casadi_sd")?),
        (
            ("state_derivative", "casadi_cse"),
            casadi("peers_casadi_cse_sd")?,
        ),
        (("state_derivative", "twbr_params"), params),
        (("state_derivative", "twbr_with"), with),
        (("state_derivative", "twbr_evaluator"), with),
        (("state_derivative", "twbr_dyn"), params),
        (("state_derivative", "twbr_dyn_into"), params),
    ])
}

/// The references of the ratios, by id.
const REFERENCES: [(&str, &str); 3] = [
    ("handwritten", "hand-written"),
    ("sympy", "sympy-C"),
    ("casadi", "CasADi-C"),
];

fn group_table(r: &Results, group: &str, ops: &[((&str, &str), Ops)]) -> String {
    let rows: Vec<&Timed> = r.rows.iter().filter(|t| t.group == group).collect();
    let mut s = String::from(
        "|  | ns per state | arithmetic ops | sin, cos | sqrt, pow | ÷ hand-written | ÷ sympy-C | ÷ CasADi-C |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    for t in &rows {
        let o = ops
            .iter()
            .find(|((g, i), _)| *g == group && *i == t.id)
            .map(|(_, o)| *o);
        let ratios: Vec<String> = REFERENCES
            .iter()
            .map(|(id, _)| {
                rows.iter()
                    .find(|x| x.id == *id)
                    .map_or("–".into(), |x| format!("{:.2}", t.ns / x.ns))
            })
            .collect();
        let (arith, trig, other) = match o {
            Some(o) => (o.arithmetic().to_string(), o.trig(), o.other_calls()),
            None => ("–".into(), "–".into(), "–".into()),
        };
        let label = if REFERENCES.iter().any(|(id, _)| *id == t.id) {
            format!("**{}**", t.label)
        } else {
            t.label.clone()
        };
        s.push_str(&format!(
            "| {label} | {:.1} | {arith} | {trig} | {other} | {} |\n",
            t.ns,
            ratios.join(" | ")
        ));
    }
    s
}

/// The largest difference of each implementation over its outputs, in the order checked.
fn agreement(r: &Results) -> String {
    let mut worst: Vec<(&str, &str, f64)> = Vec::new();
    for (i, o, d) in &r.checked {
        match worst.iter_mut().find(|(w, _, _)| w == i) {
            Some(w) if *d > w.2 => *w = (i, o, *d),
            Some(_) => {}
            None => worst.push((i, o, *d)),
        }
    }
    worst
        .iter()
        .map(|(i, o, d)| format!("{i} {d:.1e} ({o})"))
        .collect::<Vec<_>>()
        .join("; ")
}

/// 1024 → "1,024".
fn thousands(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// The section of docs/benchmarks.md.
pub fn section(
    machine: &str,
    r: &Results,
    ops: &[((&str, &str), Ops)],
    versions: (&str, &str),
) -> String {
    let (casadi, sympy) = versions;
    let chol = dense_cholesky_solve(4);
    let prod = dense_products();
    format!(
        "{HEADING}\n\n\
         `cargo xtask bench-peers` (not part of `cargo xtask benchmarks`): `flexible_twbr` in \
         one binary (the crate `peers/`) as a user calls it: {states} random states (angles, \
         rates and torques in [−1, 1]), the default parameters passed through `black_box` at \
         every call, the best of {runs} runs, in ns per state. Measured on {machine}.\n\n\
         - **CasADi-C**: CasADi {casadi}'s C (`Function.generate`, default options; also \
         with its option `cse`) of the pipeline's derived m, f, SE and Sᵀ before the \
         shortening; the state derivative with `ca.solve(m, f + SE u)` in the SX graph \
         (CasADi's symbolic solve: block-triangular permutation, then QR without pivoting).\n\
         - **sympy-C**: sympy {sympy} `cse` + `ccode`, the way PyDy users generate C, of the \
         independent Kane derivation (`derive/twbr_compare/kane_reference.py`) reduced to \
         the independent speeds, unsimplified; the state derivative with an unrolled dense \
         Cholesky in C.\n\
         - **hand-written**: the transcription of the appendix as printed \
         (`crates/twbr-model/benches/common/appendix.rs`), with nalgebra's Cholesky.\n\n\
         twbr's paths: the free functions with `&Params` (the separate ones are bit for bit \
         the IR, each with its own sines and parameter terms); an `Evaluator` built once \
         from the parameters outside the loop and passed through `black_box` (`at(q)`: one \
         `sin_cos` per angle for m, f and SE called one after the other); `dynamics` and \
         `equations` with `Coefficients` built once; the type-erased `DynModel` with the \
         parameter slice at every call. The floor row times the four `sin_cos` calls alone: \
         what no path that evaluates m can go below.\n\n\
         The C is generated by `python -m twbr_compare.peers` and compiled with `gcc -O3` \
         (no `-march=native`). Before anything is timed, every output at every state is \
         checked against twbr's separate generated functions (`mass_matrix`, `forces`, \
         `input_matrix`, `velocity_map`; q̈r by nalgebra's Cholesky of that m), within \
         {tol:e} of each output's scale; the largest differences: {agree}. The hand-written \
         transcription differs on {differs}, the entries the audit finds misprinted \
         ([audit.md](audit/audit.md)), and agrees on the others and on q̇: its times are \
         those of the printed equations.\n\n\
         ### m, f, SE\n\n{t1}\n\
         ### State derivative q̇ = Sᵀq̇r, q̈r = m⁻¹(f + SE u)\n\n{t2}\n\
         ### Exact linearization (twbr only)\n\n{t3}\n\
         Operations are counted in each function's source (`crates/xtask/src/peers/ops.rs`): \
         + − × ÷ and negations, operations between two literals and negated literals not \
         counted (the compiler folds them), `casadi_sq(x)` and `pow(x, 2)` as one ×; \
         parameter-only operations count where they are computed per call. twbr's state \
         derivative adds the glue's dense products f + SE·u and Sᵀq̇r ({pm} ×, {pa} +); \
         the hand-written one also nalgebra's 4×4 Cholesky and solves, counted as a dense \
         one ({cm} ×, {cs} −, {cd} ÷, {cq} sqrt).\n\n",
        states = thousands(r.states),
        runs = r.runs,
        tol = r.tolerance,
        agree = agreement(r),
        differs = r.handwritten_differs.join(", "),
        t1 = group_table(r, "m_f_se", ops),
        t2 = group_table(r, "state_derivative", ops),
        t3 = group_table(r, "linearize", ops),
        pm = prod.mul,
        pa = prod.add,
        cm = chol.mul,
        cs = chol.sub,
        cd = chol.div,
        cq = chol.sqrt,
    )
}

/// What `cargo xtask bench-peers` does.
pub struct Options {
    /// The page whose peer section is written.
    pub out: PathBuf,
}

fn run_step(cmd: &mut Command, what: &str) -> Result<()> {
    println!("\n=== xtask bench-peers: {what}");
    let status = cmd.status().with_context(|| format!("starting {what}"))?;
    if !status.success() {
        bail!("{what} failed ({status})");
    }
    Ok(())
}

/// Generates the peers' C, builds and runs the bench, writes the section into the page.
pub fn run(root: &Path, python: &Path, opts: &Options) -> Result<()> {
    let target = crate::scale::target_dir(root);
    let dir = folder(&target);
    let c = dir.join("c");
    std::fs::create_dir_all(&c).with_context(|| format!("creating {}", c.display()))?;
    run_step(
        Command::new(python)
            .args(["-m", "twbr_compare.peers", "--out"])
            .arg(&c)
            .env("PYTHONPATH", root.join("derive"))
            .env("PYTHONHASHSEED", "0")
            .current_dir(root),
        "python -m twbr_compare.peers",
    )?;
    let results = dir.join("results.json");
    let _ = std::fs::remove_file(&results);
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    run_step(
        Command::new(cargo)
            .args([
                "run",
                "--release",
                "--manifest-path",
                "peers/Cargo.toml",
                "--",
            ])
            .arg(&results)
            .env("TWBR_PEERS_DIR", &c)
            .env("CARGO_TARGET_DIR", &target)
            .current_dir(root),
        "cargo run --release --manifest-path peers/Cargo.toml",
    )?;
    let text = std::fs::read_to_string(&results)
        .with_context(|| format!("reading {}", results.display()))?;
    let r = parse_results(&text).with_context(|| results.display().to_string())?;
    let manifest: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(c.join("peers.json")).context("reading peers.json")?,
    )
    .context("peers.json: not JSON")?;
    let versions = (
        manifest["casadi"].as_str().unwrap_or("?"),
        manifest["sympy"].as_str().unwrap_or("?"),
    );
    let ops = operations(root, &c)?;
    let s = section(&crate::benchmarks::machine(), &r, &ops, versions);
    write_atomic(&dir.join("section.md"), s.as_bytes())?;
    let page = std::fs::read_to_string(&opts.out)
        .with_context(|| format!("reading {}", opts.out.display()))?;
    write_atomic(&opts.out, splice(&page, &s).as_bytes())?;
    println!(
        "\n{s}xtask: wrote the peer section of {}",
        opts.out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const RESULTS: &str = r#"{
      "model": "flexible_twbr", "states": 1024, "runs": 15, "tolerance": 1e-12,
      "agreement": {"checked": [
          {"implementation": "CasADi-C", "output": "m", "max": 2.9e-16},
          {"implementation": "CasADi-C", "output": "q̈r", "max": 6.7e-14}],
        "handwritten_differs": ["m13", "f1"]},
      "rows": [
        {"group": "m_f_se", "id": "handwritten", "label": "hand", "ns": 100.0},
        {"group": "m_f_se", "id": "sympy", "label": "sympy", "ns": 400.0},
        {"group": "m_f_se", "id": "casadi", "label": "casadi", "ns": 500.0},
        {"group": "m_f_se", "id": "twbr_separate", "label": "twbr", "ns": 80.0},
        {"group": "linearize", "id": "twbr_static", "label": "lin", "ns": 1000.0}]
    }"#;

    #[test]
    fn results_are_read_and_rendered_with_ratios() {
        let r = parse_results(RESULTS).unwrap();
        assert_eq!(r.rows.len(), 5);
        assert_eq!(r.handwritten_differs, ["m13", "f1"]);
        let ops = [(
            ("m_f_se", "twbr_separate"),
            Ops {
                add: 2,
                mul: 3,
                sincos: 2,
                ..Ops::default()
            },
        )];
        let s = section("a CPU", &r, &ops, ("3.8.2", "1.14.0"));
        assert!(s.starts_with(HEADING), "{s}");
        assert!(
            s.contains("| twbr | 80.0 | 5 | 2 sincos | – | 0.80 | 0.20 | 0.16 |"),
            "{s}"
        );
        assert!(s.contains("| **hand** | 100.0 | – | – | – | 1.00 | 0.25 | 0.20 |"));
        assert!(s.contains("| lin | 1000.0 | – | – | – | – | – | – |"));
        assert!(s.contains("CasADi-C 6.7e-14 (q̈r)"), "{s}");
        assert!(s.contains("differs on m13, f1"));
        assert!(s.contains("Measured on a CPU."));
        assert!(s.contains(": 1,024 random states"));
        assert_eq!(thousands(999), "999");
        assert_eq!(thousands(1_234_567), "1,234,567");
    }

    #[test]
    fn the_section_is_spliced_into_the_page_and_read_back() {
        let page = "# B\n\n## One\n\ntext\n\n## Comparing with earlier code: x\n\nend\n";
        let first = format!("{HEADING}\n\nfirst\n\n");
        let with = splice(page, &first);
        assert!(with.contains("## One\n\ntext\n\n## Against"), "{with}");
        assert_eq!(extract(&with).as_deref(), Some(first.as_str()));
        let second = format!("{HEADING}\n\nsecond\n\n");
        let again = splice(&with, &second);
        assert_eq!(again.matches(HEADING).count(), 1);
        assert!(again.contains("second") && !again.contains("first"));
        assert!(again.ends_with("## Comparing with earlier code: x\n\nend\n"));
        assert_eq!(extract(page), None);
        assert_eq!(
            extract(&format!("{page}{HEADING}\n\nlast\n")).as_deref(),
            Some(format!("{HEADING}\n\nlast\n").as_str())
        );
    }

    #[test]
    fn dense_counts() {
        let c = dense_cholesky_solve(4);
        assert_eq!((c.mul, c.sub, c.div, c.sqrt), (22, 22, 14, 4));
        let p = dense_products();
        assert_eq!((p.mul, p.add), (36, 29));
    }
}
