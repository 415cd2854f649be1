//! `cargo xtask scale-report`: the cost of the N-segment trunk family against N —
//! derivation time, operation count and the trunk's first bending frequency (from
//! `python -m twbr_compare.scale`, which derives each member `segmented_twbr_n{N}` with the
//! pipeline, generated in the crate or not) and evaluation time of the generated
//! `state_derivative` (criterion, `cargo bench -p twbr-model --features segments-32 --bench
//! segments`) — as a
//! Markdown table on stdout and a figure `docs/figures/scale.svg` / `.png`.
//!
//! The figure (module `figure`, crate twbr-plot) and [`run`] are built only with the
//! feature `scale-report`; the measurements and the table always are.

#[cfg(feature = "scale-report")]
mod figure;
#[cfg(feature = "scale-report")]
pub use figure::render_svg;

#[cfg(feature = "scale-report")]
use crate::write_atomic;
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
#[cfg(feature = "scale-report")]
use std::process::Command;

/// The members of the report: N = 1 … 32 (derived by `twbr_compare.scale`). All of them are
/// in `SEGMENT_COUNTS` of derive/models/segmented_twbr.py, so also generated into twbr-model
/// and benchmarked; N = 32 is compiled only with twbr-model's feature `segments-32`, which
/// `--bench` turns on.
pub const SEGMENTS: [u32; 6] = [1, 2, 4, 8, 16, 32];

/// The growth exponents are fitted over the rows with N at least this (8 → 32).
pub const FIT_FROM: u32 = 8;

/// What was measured for one member.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Number of trunk segments N.
    pub n: u32,
    /// Derivation wall time (s); None when it did not finish in time.
    pub derive_seconds: Option<f64>,
    /// Operations of the IR's `mass_matrix` + `forces` + `input_matrix`.
    pub operations: Option<u64>,
    /// Operations of the IR's `forward_dynamics` (the articulated-body recursion).
    pub recursion_operations: Option<u64>,
    /// Whether the generated `state_derivative` uses that recursion (else m's Cholesky
    /// factorisation); None when the committed IR is absent.
    pub recursive: Option<bool>,
    /// Mean time of one generated `state_derivative` call (ns).
    pub eval_ns: Option<f64>,
    /// Wall time of codegen (IR → Rust) of the committed IR (s); None when it is absent.
    pub codegen_seconds: Option<f64>,
    /// First bending frequency of the trunk (Hz; `twbr_compare.bending`).
    pub bending_hz: Option<f64>,
}

/// Times codegen of the committed IR of member N (`crates/twbr-model/ir/…`), and says
/// whether its `state_derivative` uses the articulated-body recursion; None when the IR
/// is absent.
pub fn codegen_seconds(root: &Path, n: u32) -> Result<Option<(f64, bool)>> {
    let rel = format!("{}/segmented_twbr_n{n}.json", twbr_codegen::IR_DIR);
    let Ok(text) = std::fs::read_to_string(root.join(&rel)) else {
        return Ok(None);
    };
    let t0 = std::time::Instant::now();
    twbr_codegen::generate(&[(rel.clone(), text.clone())])
        .map_err(|e| anyhow::anyhow!("codegen: {e}"))?;
    let seconds = t0.elapsed().as_secs_f64();
    let ir = twbr_codegen::Ir::parse(&rel, &text).map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(Some((seconds, twbr_codegen::emit::uses_recursion(&ir))))
}

/// Options of the report.
pub struct Options {
    /// Run the criterion benchmark first.
    pub bench: bool,
    /// Derive with the pipeline's sympy shortening (false: bypassed).
    pub shortening: bool,
    /// Seconds allowed per derivation.
    pub timeout: f64,
    /// Folder of the figure.
    pub out: PathBuf,
}

/// One line of `python -m twbr_compare.scale` (None when the derivation did not finish in
/// time).
#[derive(Debug, Clone, PartialEq)]
pub struct Derivation {
    /// Number of trunk segments N.
    pub n: u32,
    /// Derivation wall time (s).
    pub seconds: Option<f64>,
    /// Operations of m + f + SE.
    pub operations: Option<u64>,
    /// Operations of the articulated-body recursion (`forward_dynamics`).
    pub recursion_operations: Option<u64>,
    /// First bending frequency of the trunk (Hz).
    pub bending_hz: Option<f64>,
}

/// Parses the JSON lines of `python -m twbr_compare.scale`.
pub fn parse_derivations(text: &str) -> Result<Vec<Derivation>> {
    let mut out = Vec::new();
    for (i, line) in text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
    {
        let v: serde_json::Value = serde_json::from_str(line)
            .with_context(|| format!("twbr_compare.scale output line {}: not JSON", i + 1))?;
        let n = v["n"]
            .as_u64()
            .with_context(|| format!("twbr_compare.scale output line {}: no \"n\"", i + 1))?;
        let seconds = v["seconds"].as_f64();
        let ops = v["operations"].as_object().map(|o| {
            ["mass_matrix", "forces", "input_matrix"]
                .iter()
                .filter_map(|k| o.get(*k).and_then(|x| x.as_u64()))
                .sum()
        });
        out.push(Derivation {
            n: n as u32,
            seconds,
            operations: ops,
            recursion_operations: v["operations"]["forward_dynamics"].as_u64(),
            bending_hz: v["bending_hz"].as_f64(),
        });
    }
    Ok(out)
}

/// The criterion estimate (mean, ns) of `segments/state_derivative/<n>`, if present.
pub fn eval_estimate(target: &Path, n: u32) -> Result<Option<f64>> {
    let path = target.join(format!(
        "criterion/segments/state_derivative/{n}/new/estimates.json"
    ));
    if !path.exists() {
        return Ok(None);
    }
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{}: not JSON", path.display()))?;
    let ns = v["mean"]["point_estimate"]
        .as_f64()
        .with_context(|| format!("{}: no mean.point_estimate", path.display()))?;
    if !ns.is_finite() || ns <= 0.0 {
        bail!("{}: mean {ns} ns is not a positive time", path.display());
    }
    Ok(Some(ns))
}

/// The cargo target folder: `CARGO_TARGET_DIR`, else `<root>/target`.
pub fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"))
}

/// Least-squares slope of log y against log N: the growth exponent p of y ∝ N^p.
pub fn growth_exponent(points: &[(f64, f64)]) -> Option<f64> {
    if points.len() < 2 {
        return None;
    }
    let logs: Vec<(f64, f64)> = points.iter().map(|(x, y)| (x.ln(), y.ln())).collect();
    let k = logs.len() as f64;
    let (mx, my) = logs
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / k, b + y / k));
    let sxx: f64 = logs.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    let sxy: f64 = logs.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// The Markdown table and the growth exponents.
pub fn table(rows: &[Row], timeout: f64) -> String {
    let mut s = String::from(
        "| N | derivation | codegen | operations m + f + SE | operations of the recursion | \
         state_derivative | first bending frequency |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let d = r
            .derive_seconds
            .map_or(format!("> {timeout} s"), |t| format!("{t:.2} s"));
        let o = r.operations.map_or("–".into(), |o| o.to_string());
        let a = r.recursion_operations.map_or("–".into(), |o| o.to_string());
        let by = match r.recursive {
            Some(true) => " (recursion)",
            Some(false) => " (Cholesky)",
            None => "",
        };
        let e = r
            .eval_ns
            .map_or("–".into(), |t| format!("{:.2} µs{by}", t / 1e3));
        let c = r
            .codegen_seconds
            .map_or("–".into(), |t| format!("{t:.2} s"));
        let b = r.bending_hz.map_or("–".into(), |f| format!("{f:.3} Hz"));
        s += &format!("| {} | {d} | {c} | {o} | {a} | {e} | {b} |\n", r.n);
    }
    let fit = |f: &dyn Fn(&Row) -> Option<f64>| {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.n >= FIT_FROM)
            .filter_map(|r| f(r).map(|y| (f64::from(r.n), y)))
            .collect();
        growth_exponent(&pts).map_or("–".into(), |p| format!("{p:.2}"))
    };
    let last_two = |f: &dyn Fn(&Row) -> Option<f64>| {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .rev()
            .filter_map(|r| f(r).map(|y| (f64::from(r.n), y)))
            .take(2)
            .collect();
        if pts.len() == 2 {
            growth_exponent(&pts).map_or("–".into(), |p| format!("{p:.2}"))
        } else {
            "–".into()
        }
    };
    let ops = |r: &Row| r.operations.map(|o| o as f64);
    let rec = |r: &Row| r.recursion_operations.map(|o| o as f64);
    let der = |r: &Row| r.derive_seconds;
    let ev = |r: &Row| r.eval_ns;
    s += &format!(
        "\ngrowth exponent p of cost ∝ N^p (least squares over the rows with N ≥ {FIT_FROM}; \
         between the last two rows with a value): operations {} ({}), recursion's \
         operations {} ({}), derivation {} ({}), state_derivative {} ({})\n",
        fit(&ops),
        last_two(&ops),
        fit(&rec),
        last_two(&rec),
        fit(&der),
        last_two(&der),
        fit(&ev),
        last_two(&ev)
    );
    s
}

/// Runs the report: derivations, (benchmark), table, figure.
#[cfg(feature = "scale-report")]
pub fn run(root: &Path, python: &Path, opts: &Options) -> Result<()> {
    if !(opts.timeout.is_finite() && opts.timeout > 0.0) {
        bail!(
            "--timeout must be a positive number of seconds, got {}",
            opts.timeout
        );
    }
    if opts.bench {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        eprintln!("xtask: cargo bench -p twbr-model --features segments-32 --bench segments");
        let status = Command::new(cargo)
            .args(["bench", "-p", "twbr-model", "--features", "segments-32"])
            .args(["--bench", "segments"])
            .current_dir(root)
            .status()
            .context("running cargo bench")?;
        if !status.success() {
            bail!(
                "cargo bench -p twbr-model --features segments-32 --bench segments failed \
                 ({status})"
            );
        }
    }
    let target = target_dir(root);
    let mut evals = Vec::new();
    for n in SEGMENTS {
        evals.push(eval_estimate(&target, n)?);
    }
    if evals.iter().all(Option::is_none) {
        bail!(
            "no benchmark results under {}/criterion/segments: run `cargo bench -p twbr-model \
             --features segments-32 --bench segments` first, or pass --bench",
            target.display()
        );
    }
    let timeout = opts.timeout.to_string();
    let shortening = if opts.shortening { "on" } else { "off" };
    eprintln!(
        "xtask: deriving segmented_twbr_n1 … n{} (shortening {shortening}, {timeout} s each)",
        SEGMENTS[SEGMENTS.len() - 1]
    );
    let segments: Vec<String> = SEGMENTS.iter().map(u32::to_string).collect();
    let out = Command::new(python)
        .args(["-m", "twbr_compare.scale", "--timeout", &timeout])
        .args(["--shortening", shortening, "--segments"])
        .args(&segments)
        .current_dir(root)
        .env("PYTHONPATH", root.join("derive"))
        .env("PYTHONHASHSEED", "0")
        .env("PYTHONDONTWRITEBYTECODE", "1")
        .output()
        .context("running python -m twbr_compare.scale")?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        bail!(
            "python -m twbr_compare.scale failed: {}",
            err.lines()
                .rev()
                .find(|l| !l.trim().is_empty())
                .unwrap_or("no message")
        );
    }
    let derived = parse_derivations(&String::from_utf8_lossy(&out.stdout))?;
    let mut rows = Vec::new();
    for (&n, &eval_ns) in SEGMENTS.iter().zip(&evals) {
        let d = derived.iter().find(|d| d.n == n);
        let codegen = codegen_seconds(root, n)?;
        rows.push(Row {
            n,
            derive_seconds: d.and_then(|d| d.seconds),
            operations: d.and_then(|d| d.operations),
            recursion_operations: d.and_then(|d| d.recursion_operations),
            recursive: codegen.map(|c| c.1),
            eval_ns,
            codegen_seconds: codegen.map(|c| c.0),
            bending_hz: d.and_then(|d| d.bending_hz),
        });
    }
    print!("{}", table(&rows, opts.timeout));
    let label = if opts.shortening {
        "derivation (pipeline)".to_string()
    } else {
        "derivation (sympy shortening bypassed)".to_string()
    };
    let svg = render_svg(&rows, &label)?;
    let png = twbr_plot::svg_to_png(&svg)?;
    let (svg_path, png_path) = (opts.out.join("scale.svg"), opts.out.join("scale.png"));
    write_atomic(&svg_path, svg.as_bytes())?;
    write_atomic(&png_path, &png)?;
    println!(
        "xtask: wrote {} and {}",
        svg_path.display(),
        png_path.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn growth_exponent_of_a_power_law() {
        let pts: Vec<(f64, f64)> = [1.0, 2.0, 4.0, 8.0]
            .iter()
            .map(|&n: &f64| (n, 3.0 * n.powf(1.7)))
            .collect();
        assert!((growth_exponent(&pts).unwrap() - 1.7).abs() < 1e-12);
        assert_eq!(growth_exponent(&pts[..1]), None);
    }

    #[test]
    fn derivation_lines_parse_with_timeouts() {
        let text = "{\"model\": \"segmented_twbr_n1\", \"n\": 1, \"seconds\": 0.5, \
                    \"operations\": {\"mass_matrix\": 10, \"forces\": 20, \"input_matrix\": 3, \
                    \"energy\": 99, \"forward_dynamics\": 70}, \"bending_hz\": 1.25}\n\
                    {\"model\": \"segmented_twbr_n2\", \"n\": 2, \"seconds\": null, \
                    \"operations\": null, \"bending_hz\": null}\n";
        let rows = parse_derivations(text).unwrap();
        let row = |n, seconds, operations, recursion_operations, bending_hz| Derivation {
            n,
            seconds,
            operations,
            recursion_operations,
            bending_hz,
        };
        assert_eq!(
            rows,
            vec![
                row(1, Some(0.5), Some(33), Some(70), Some(1.25)),
                row(2, None, None, None, None)
            ]
        );
        assert!(parse_derivations("not json").is_err());
    }

    #[test]
    fn table_from_rows() {
        let rows: Vec<Row> = SEGMENTS
            .iter()
            .map(|&n| Row {
                n,
                derive_seconds: (n < 32).then_some(f64::from(n)),
                // N² from N = 8 on, slower below: the fit starts at FIT_FROM.
                operations: Some(if n >= FIT_FROM {
                    100 * u64::from(n * n)
                } else {
                    1000
                }),
                recursion_operations: Some(300 * u64::from(n)),
                recursive: Some(n >= 16),
                eval_ns: Some(50.0 * f64::from(n)),
                codegen_seconds: (n < 32).then_some(0.25),
                bending_hz: Some(3.0 - 1.0 / f64::from(n)),
            })
            .collect();
        let t = table(&rows, 60.0);
        assert!(
            t.contains("| 8 | 8.00 s | 0.25 s | 6400 | 2400 | 0.40 µs (Cholesky) | 2.875 Hz |"),
            "{t}"
        );
        assert!(
            t.contains("| 32 | > 60 s | – | 102400 | 9600 | 1.60 µs (recursion) |"),
            "{t}"
        );
        // Derivation: 8 and 16 only (32 timed out), slope 1.
        assert!(
            t.contains(
                "operations 2.00 (2.00), recursion's operations 1.00 (1.00), derivation 1.00 \
                 (1.00)"
            ),
            "{t}"
        );
    }

    #[test]
    fn missing_estimates_are_none_and_bad_ones_an_error() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(eval_estimate(dir.path(), 1).unwrap(), None);
        let p = dir.path().join("criterion/segments/state_derivative/2/new");
        std::fs::create_dir_all(&p).unwrap();
        std::fs::write(
            p.join("estimates.json"),
            "{\"mean\": {\"point_estimate\": 812.5}}",
        )
        .unwrap();
        assert_eq!(eval_estimate(dir.path(), 2).unwrap(), Some(812.5));
        std::fs::write(p.join("estimates.json"), "{\"mean\": {}}").unwrap();
        assert!(eval_estimate(dir.path(), 2).is_err());
    }
}
