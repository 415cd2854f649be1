//! `cargo xtask bench-fmu`: the FMU of `twbr export fmu` (docs/fmu.md), its size and the
//! native time of one Co-Simulation step, written as one section of docs/benchmarks.md.
//!
//! 1. `cargo build -p twbr-cli --bin twbr` (or the binary given with `--twbr`); the FMU does
//!    not depend on twbr's build profile, only on the C compiler that `twbr export fmu`
//!    runs;
//! 2. per model of [`MODELS`]: `twbr export fmu --model M --out target/fmu-bench/M.fmu`,
//!    timed, its size read; its binary and instantiation token taken from the archive;
//! 3. `gcc -O2` builds `step_time.c`, which loads the binary and times `fmi3DoStep`
//!    ([`RUNS`] runs of [`STEPS`] steps of 1 ms from a reset, in batches of [`BATCH`]);
//! 4. the section (also kept as `target/fmu-bench/section.md`, which
//!    `cargo xtask benchmarks` reads) replaces the page's own, leaving the rest as it is.
//!
//! Nothing of this is built or run by `cargo xtask test`.

use crate::write_atomic;
use anyhow::{bail, Context, Result};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The heading of the page's section.
pub const HEADING: &str = "## The FMU: size and one Co-Simulation step";

/// The models measured, with the state set at the start (the fall of a tilted body) and
/// its value.
pub const MODELS: &[(&str, &str, f64)] = &[
    ("flexible_twbr", "theta_b2", 0.5),
    ("double_pendulum", "theta_1", 0.5),
];

/// Runs of the timing harness per model, each from a reset.
pub const RUNS: u32 = 10;
/// Steps of 1 ms per run (10 s of the fall, the FMU's default experiment).
pub const STEPS: u32 = 10_000;
/// Steps per timed batch: one clock reading per batch keeps the clock's cost below 0.5 %.
pub const BATCH: u32 = 10;

/// The timing harness (`gcc -O2`, with the FMI headers of crates/twbr-cli/fmi).
const STEP_TIME_C: &str = include_str!("step_time.c");

/// What `cargo xtask bench-fmu` does.
pub struct Options {
    /// The page whose FMU section is written.
    pub out: PathBuf,
    /// The twbr binary to export with; `None`: build it.
    pub twbr: Option<PathBuf>,
}

/// What was measured of one model's FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    pub model: String,
    /// The FMU's size in bytes.
    pub bytes: u64,
    /// Wall time of `twbr export fmu`, in seconds.
    pub export_s: f64,
    /// Time of one `fmi3DoStep` of 1 ms: median, first and third quartile, in ns.
    pub step_ns: (f64, f64, f64),
    /// Steps timed.
    pub steps: u64,
}

/// The folder of the FMUs, the harness and the section, under the cargo target folder.
pub fn folder(target: &Path) -> PathBuf {
    target.join("fmu-bench")
}

/// The last rendered section (`target/fmu-bench/section.md`), if a run wrote one.
pub fn last_section(target: &Path) -> Option<String> {
    crate::section::last(&folder(target))
}

/// The FMU section of a page (from its heading to the next `## ` heading), if it has one.
pub fn extract(page: &str) -> Option<String> {
    crate::section::extract(page, HEADING)
}

/// The page with its FMU section replaced by `section` (see [`crate::section::splice`]).
pub fn splice(page: &str, section: &str) -> String {
    crate::section::splice(page, HEADING, section)
}

/// `n` with its digits in groups of three, separated by spaces: 30 766.
pub fn bytes(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

/// The section of docs/benchmarks.md.
pub fn section(machine: &str, compiler: &str, m: &[Measured]) -> String {
    let cols: String = m.iter().map(|r| format!(" `{}` |", r.model)).collect();
    let sep: String = m.iter().map(|_| "---|").collect();
    let row = |label: &str, f: &dyn Fn(&Measured) -> String| -> String {
        let cells: String = m.iter().map(|r| format!(" {} |", f(r))).collect();
        format!("| {label} |{cells}\n")
    };
    let batches = m.first().map_or(0, |r| r.steps) / u64::from(BATCH);
    format!(
        "{HEADING}\n\n\
         `cargo xtask bench-fmu` (not part of `cargo xtask benchmarks`): the FMI 3.0 FMU \
         that `twbr export fmu --model NAME` writes ([fmu.md](fmu.md)), its size, and the \
         time of one Co-Simulation step, `fmi3DoStep` of 1 ms (one RK4 step, four \
         state derivatives, at the default `rk4_step`), called natively: a C program \
         (`crates/xtask/src/fmu_bench/step_time.c`, `gcc -O2`) loads the FMU's binary and \
         runs the fall from θ = 0.5 rad (`theta_b2` of `flexible_twbr`, `theta_1` of \
         `double_pendulum`) {RUNS} times from a reset, {steps} steps each, timed in batches \
         of {BATCH} steps; the figure is the median over the {batches} batches of their \
         time per step, with the first and third quartile. The export's time is mostly \
         the C compiler's. Measured on {machine}; {compiler}.\n\n\
         |  |{cols}\n|---|{sep}\n{size}{export}{median}{quartiles}\n",
        batches = thousands(batches),
        steps = thousands(u64::from(STEPS)),
        size = row("FMU size", &|r| format!("{} bytes", bytes(r.bytes))),
        export = row("`twbr export fmu` (wall time)", &|r| format!(
            "{:.1} s",
            r.export_s
        )),
        median = row("one `fmi3DoStep` of 1 ms, median", &|r| {
            crate::benchmarks::time(r.step_ns.0)
        }),
        quartiles = row("its first and third quartile", &|r| format!(
            "{}–{}",
            crate::benchmarks::time(r.step_ns.1),
            crate::benchmarks::time(r.step_ns.2)
        )),
    )
}

fn thousands(n: u64) -> String {
    bytes(n).replace(' ', ",")
}

/// Parses the harness's line: median, first quartile, third quartile (ns), steps.
pub fn parse_timing(line: &str) -> Result<((f64, f64, f64), u64)> {
    let f: Vec<&str> = line.split_whitespace().collect();
    if f.len() != 4 {
        bail!("step_time printed {line:?}, not 4 fields");
    }
    let ns = |s: &str| -> Result<f64> {
        let v: f64 = s
            .parse()
            .with_context(|| format!("{s:?} is not a number"))?;
        if !(v.is_finite() && v > 0.0) {
            bail!("{v} ns is not a positive time");
        }
        Ok(v)
    };
    let steps = f[3].parse().with_context(|| format!("{:?}: steps", f[3]))?;
    Ok(((ns(f[0])?, ns(f[1])?, ns(f[2])?), steps))
}

/// The value of attribute `attr` in the XML element that has `name="…"` (or the root
/// element, `name` = None): enough for the modelDescription.xml that twbr writes.
fn attribute(xml: &str, name: Option<&str>, attr: &str) -> Option<String> {
    let element = match name {
        Some(n) => {
            let at = xml.find(&format!(" name=\"{n}\""))?;
            let start = xml[..at].rfind('<')?;
            let end = at + xml[at..].find('>')?;
            &xml[start..end]
        }
        None => {
            let start = xml.find("<fmiModelDescription")?;
            &xml[start..start + xml[start..].find('>')?]
        }
    };
    let key = format!(" {attr}=\"");
    let v = &element[element.find(&key)? + key.len()..];
    Some(v[..v.find('"')?].to_string())
}

/// The binary of `fmu` written to `dir`, and the text of its modelDescription.xml.
fn unpack(fmu: &Path, model: &str, dir: &Path) -> Result<(PathBuf, String)> {
    let file = std::fs::File::open(fmu).with_context(|| format!("opening {}", fmu.display()))?;
    let mut zip = zip::ZipArchive::new(file).with_context(|| format!("{}", fmu.display()))?;
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .context("no modelDescription.xml")?
        .read_to_string(&mut xml)?;
    let mut so = Vec::new();
    zip.by_name(&format!("binaries/x86_64-linux/{model}.so"))
        .context("no binaries/x86_64-linux binary")?
        .read_to_end(&mut so)?;
    let path = dir.join(format!("{model}.so"));
    write_atomic(&path, &so)?;
    Ok((path, xml))
}

fn run_step(cmd: &mut Command, what: &str) -> Result<String> {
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

/// `gcc --version`'s first line, shortened: "gcc 12.2.0".
fn gcc_version() -> String {
    Command::new("gcc")
        .arg("--version")
        .output()
        .ok()
        .and_then(|o| {
            let text = String::from_utf8_lossy(&o.stdout).to_string();
            let first = text.lines().next()?.to_string();
            first.split_whitespace().last().map(|v| format!("gcc {v}"))
        })
        .unwrap_or_else(|| "gcc".into())
}

/// Exports, measures and writes the section into the page.
pub fn run(root: &Path, opts: &Options) -> Result<()> {
    let target = crate::scale::target_dir(root);
    let dir = folder(&target);
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let twbr = match &opts.twbr {
        Some(p) => std::fs::canonicalize(p).with_context(|| format!("--twbr {}", p.display()))?,
        None => {
            println!("=== xtask bench-fmu: cargo build -p twbr-cli --bin twbr");
            let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
            let status = Command::new(cargo)
                .args(["build", "-p", "twbr-cli", "--bin", "twbr"])
                .current_dir(root)
                .status()
                .context("starting cargo build")?;
            if !status.success() {
                bail!("cargo build -p twbr-cli --bin twbr failed ({status})");
            }
            target.join("debug/twbr")
        }
    };
    let harness = dir.join("step_time");
    std::fs::write(dir.join("step_time.c"), STEP_TIME_C)?;
    run_step(
        Command::new("gcc")
            .args(["-O2", "-o"])
            .arg(&harness)
            .arg(dir.join("step_time.c"))
            .arg("-I")
            .arg(root.join("crates/twbr-cli/fmi"))
            .arg("-ldl"),
        "gcc -O2 step_time.c",
    )?;
    let mut measured = Vec::new();
    for &(model, state, value) in MODELS {
        let fmu = dir.join(format!("{model}.fmu"));
        println!("=== xtask bench-fmu: twbr export fmu --model {model}");
        let start = Instant::now();
        run_step(
            Command::new(&twbr)
                .args(["export", "fmu", "--model", model, "--out"])
                .arg(&fmu)
                .current_dir(root),
            &format!("twbr export fmu --model {model}"),
        )?;
        let export_s = start.elapsed().as_secs_f64();
        let bytes = std::fs::metadata(&fmu)?.len();
        let (so, xml) = unpack(&fmu, model, &dir).with_context(|| fmu.display().to_string())?;
        let token = attribute(&xml, None, "instantiationToken").context("no token")?;
        let vr = attribute(&xml, Some(state), "valueReference")
            .with_context(|| format!("{model}: no variable {state}"))?;
        let out = run_step(
            Command::new(&harness)
                .arg(&so)
                .arg(&token)
                .arg(&vr)
                .arg(value.to_string())
                .arg(RUNS.to_string())
                .arg(STEPS.to_string())
                .arg(BATCH.to_string()),
            &format!("step_time for {model}"),
        )?;
        let (step_ns, steps) = parse_timing(out.trim())?;
        let m = Measured {
            model: model.into(),
            bytes,
            export_s,
            step_ns,
            steps,
        };
        println!(
            "{model}: {} bytes, export {export_s:.1} s, one fmi3DoStep {} (quartiles {}–{}) over {steps} steps",
            m.bytes,
            crate::benchmarks::time(step_ns.0),
            crate::benchmarks::time(step_ns.1),
            crate::benchmarks::time(step_ns.2)
        );
        measured.push(m);
    }
    let s = section(&crate::benchmarks::machine(), &gcc_version(), &measured);
    write_atomic(&dir.join("section.md"), s.as_bytes())?;
    let page = std::fs::read_to_string(&opts.out)
        .with_context(|| format!("reading {}", opts.out.display()))?;
    write_atomic(&opts.out, splice(&page, &s).as_bytes())?;
    println!(
        "\n{s}xtask: wrote the FMU section of {}",
        opts.out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn measured(model: &str, bytes: u64, median: f64) -> Measured {
        Measured {
            model: model.into(),
            bytes,
            export_s: 1.25,
            step_ns: (median, median * 0.9, median * 1.2),
            steps: u64::from(RUNS) * u64::from(STEPS),
        }
    }

    #[test]
    fn the_section_has_the_sizes_and_the_median_step() {
        let m = [
            measured("flexible_twbr", 30_766, 1020.0),
            measured("double_pendulum", 17_960, 400.0),
        ];
        let s = section("a CPU, 2 cores", "gcc 12.2.0", &m);
        assert!(s.starts_with(HEADING), "{s}");
        assert!(s.contains("Measured on a CPU, 2 cores; gcc 12.2.0."), "{s}");
        assert!(
            s.contains("|  | `flexible_twbr` | `double_pendulum` |\n|---|---|---|\n"),
            "{s}"
        );
        assert!(
            s.contains("| FMU size | 30 766 bytes | 17 960 bytes |"),
            "{s}"
        );
        assert!(
            s.contains("| one `fmi3DoStep` of 1 ms, median | 1.02 µs | 400 ns |"),
            "{s}"
        );
        assert!(s.contains("| 918 ns–1.22 µs | 360 ns–480 ns |"), "{s}");
        assert!(s.contains("| `twbr export fmu` (wall time) | 1.2 s | 1.2 s |"));
        assert!(s.contains("the 10,000 batches"), "{s}");
        assert_eq!(bytes(999), "999");
        assert_eq!(bytes(1_000), "1 000");
        assert_eq!(bytes(273_614), "273 614");
    }

    #[test]
    fn the_section_replaces_only_its_own_in_the_page() {
        let page = format!(
            "# B\n\n## One\n\ntext\n\n{}\n\npeers\n\n## Comparing with earlier code: x\n\nend\n",
            crate::peers::HEADING
        );
        let first = format!("{HEADING}\n\nfirst\n\n");
        let with = splice(&page, &first);
        assert!(with.contains(&format!("peers\n\n{HEADING}")), "{with}");
        assert_eq!(extract(&with).as_deref(), Some(first.as_str()));
        assert_eq!(
            crate::peers::extract(&with),
            crate::peers::extract(&page),
            "the peer section is left as it is"
        );
        let second = format!("{HEADING}\n\nsecond\n\n");
        let again = splice(&with, &second);
        assert_eq!(again.matches(HEADING).count(), 1);
        assert!(again.contains("second") && !again.contains("first"));
        assert_eq!(again.replace(&second, ""), page);
        assert_eq!(extract(&page), None);
    }

    #[test]
    fn the_harness_line_and_the_model_description_are_read() {
        let ((m, q1, q3), n) = parse_timing("1020.50 990.00 1100.25 100000").unwrap();
        assert_eq!((m, q1, q3, n), (1020.5, 990.0, 1100.25, 100_000));
        assert!(parse_timing("1 2 3").is_err());
        assert!(parse_timing("nan 1 2 3").is_err());
        let xml = "<?xml version=\"1.0\"?>\n<fmiModelDescription fmiVersion=\"3.0\" \
                   instantiationToken=\"{twbr-x-01}\">\n  <ModelVariables>\n    \
                   <Float64 name=\"time\" valueReference=\"0\"/>\n    \
                   <Float64 name=\"theta_1\" valueReference=\"1\" start=\"0.0\"/>\n";
        assert_eq!(
            attribute(xml, None, "instantiationToken").as_deref(),
            Some("{twbr-x-01}")
        );
        assert_eq!(
            attribute(xml, Some("theta_1"), "valueReference").as_deref(),
            Some("1")
        );
        assert_eq!(attribute(xml, Some("theta_2"), "valueReference"), None);
    }
}
