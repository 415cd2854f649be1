//! `cargo xtask firmware`: the control loop of `firmware/` as Cortex-M4F firmware
//! (thumbv7em-none-eabihf) in QEMU's mps2-an386, checked against the same loop on the host.
//!
//! In order: the Rust target and `qemu-system-arm` (installed when missing, see
//! [`ensure_target`], [`ensure_qemu`]); `cargo fmt --check` and clippy `-D warnings` of the
//! firmware crate for both targets; release builds of the firmware and of the host
//! reference (`firmware/examples/host.rs`); both run with a time limit, QEMU with
//! semihosting and `-icount shift=0`; then the checks:
//!
//! - every line the host prints equals the one QEMU printed ([`compare`]): the lines carry
//!   the bit patterns of the numbers, so equal lines are bitwise equal numbers;
//! - the linked ELF holds no double-precision soft-float routine ([`is_double_soft_float`]);
//! - QEMU exited 0 (the firmware exits 1 on an error, a panic or a hard fault).
//!
//! It reports the code size from the ELF's section headers ([`elf_facts`]) and the
//! instructions per control step ([`Timing`]). The firmware crate is its own workspace
//! (its own Cargo.lock and `firmware/target`); xtask only runs cargo and QEMU on it.

use anyhow::{bail, Context, Result};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// The firmware's Rust target: Cortex-M4F, hard-float ABI.
pub const TARGET: &str = "thumbv7em-none-eabihf";
/// QEMU's board: Arm MPS2 with the AN386 FPGA image (a Cortex-M4 with its FPU).
pub const MACHINE: &str = "mps2-an386";
/// The Debian package with `qemu-system-arm`.
const QEMU_PACKAGE: &str = "qemu-system-arm";

/// What `cargo xtask firmware` runs.
#[derive(Debug, Clone)]
pub struct Options {
    /// Build the loop in f64 (the firmware crate's feature `f64`): the negative control of
    /// the soft-float check, which then fails.
    pub double: bool,
    /// Time allowed to QEMU and to the host reference, each.
    pub timeout: Duration,
}

/// The firmware folder of the repository.
pub fn dir(root: &Path) -> PathBuf {
    root.join("firmware")
}

/// Builds, runs and checks the firmware; an error names what failed.
pub fn run(root: &Path, opts: &Options) -> Result<()> {
    let dir = dir(root);
    ensure_target(&dir)?;
    ensure_qemu()?;
    let host = host_triple(&dir)?;
    let features: &[&str] = if opts.double {
        &["--features", "f64"]
    } else {
        &[]
    };
    step("format (cargo fmt --check)", || {
        cargo_status(&dir, &["fmt", "--", "--check"])
    })?;
    let clippy = |target: &str, which: &[&str]| -> Result<()> {
        let mut args = vec!["clippy", "--release", "--target", target];
        args.extend(which);
        args.extend(features);
        args.extend(["--", "-D", "warnings"]);
        cargo_status(&dir, &args)
    };
    step(&format!("lint for {TARGET} (clippy -D warnings)"), || {
        clippy(TARGET, &["--lib", "--bins"])
    })?;
    step("lint for the host (clippy -D warnings)", || {
        clippy(&host, &["--lib", "--examples"])
    })?;
    let elf = step(&format!("build for {TARGET}"), || {
        build(&dir, TARGET, &["--bin", "twbr-firmware"], features)
    })?;
    let reference = step("build the host reference", || {
        build(&dir, &host, &["--example", "host"], features)
    })?;

    println!("\n--- firmware: run on the host");
    let mut host_cmd = Command::new(&reference);
    host_cmd.current_dir(&dir);
    let host_run = run_bounded(host_cmd, opts.timeout).context("running the host reference")?;
    if !host_run.status.success() {
        eprint!("{}", host_run.stderr);
        bail!("the host reference failed ({})", host_run.status);
    }

    println!("--- firmware: run in QEMU {MACHINE}");
    let qemu_run = run_bounded(qemu_command(&elf), opts.timeout).context("running QEMU")?;
    eprint!("{}", qemu_run.stderr);
    let last = format!("step {} ", last_step(&host_run.stdout));
    let shown = qemu_run
        .stdout
        .lines()
        .filter(|l| !l.starts_with("step ") || l.starts_with(&last));
    println!(
        "QEMU printed {} lines; the last state and torques, and the timing:",
        qemu_run.stdout.lines().count()
    );
    for line in shown.skip(1) {
        println!("  {line}");
    }

    let facts =
        elf_facts(&std::fs::read(&elf).with_context(|| format!("reading {}", elf.display()))?)
            .with_context(|| format!("reading the ELF {}", elf.display()))?;
    let comparison = compare(&host_run.stdout, &qemu_run.stdout);
    let timing = Timing::parse(&qemu_run.stdout);

    println!("\n=== xtask firmware: {}", first_line(&host_run.stdout));
    let mut failures = Vec::new();
    if !qemu_run.status.success() {
        failures.push(format!("QEMU exited with {}", qemu_run.status));
    }
    match &comparison {
        Ok(c) => println!(
            "  against the host ({host}): all {} lines equal, {} numbers bit for bit",
            c.lines, c.numbers
        ),
        Err(why) => {
            println!("  against the host ({host}): DIFFERENT");
            for line in why.lines() {
                println!("    {line}");
            }
            failures.push("the firmware's numbers differ from the host's".into());
        }
    }
    println!("  code size: {}", facts.size_line());
    if facts.soft_float.is_empty() {
        println!("  double-precision soft-float routines linked: none");
    } else {
        println!(
            "  double-precision soft-float routines linked: {}",
            facts.soft_float.join(", ")
        );
        failures.push(format!(
            "the ELF links {} double-precision soft-float routine(s): {}",
            facts.soft_float.len(),
            facts.soft_float.join(", ")
        ));
    }
    match timing {
        Some(t) => println!("  instructions per control step: {}", t.line()),
        None => println!("  instructions per control step: not measured (no timing lines)"),
    }
    if failures.is_empty() {
        println!("  ok");
        return Ok(());
    }
    for f in &failures {
        eprintln!("xtask firmware: {f}");
    }
    bail!("{} firmware check(s) failed", failures.len())
}

/// Runs one named stage, printing its name first.
fn step<T>(name: &str, f: impl FnOnce() -> Result<T>) -> Result<T> {
    println!("\n--- firmware: {name}");
    f().with_context(|| format!("firmware: {name}"))
}

/// The step of the last report in the host's output (`step N …` lines).
fn last_step(text: &str) -> &str {
    text.lines()
        .filter_map(|l| l.strip_prefix("step ")?.split_whitespace().next())
        .next_back()
        .unwrap_or("")
}

/// The first line of a text.
fn first_line(text: &str) -> &str {
    text.lines().next().unwrap_or("")
}

/// `cargo` in the firmware folder (so its `.cargo/config.toml` applies), without the
/// caller's RUSTFLAGS, which would replace the firmware's linker arguments.
fn cargo(dir: &Path) -> Command {
    let mut cmd = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    cmd.current_dir(dir)
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .env_remove("CARGO_BUILD_TARGET");
    cmd
}

fn cargo_status(dir: &Path, args: &[&str]) -> Result<()> {
    let status = cargo(dir)
        .args(args)
        .status()
        .with_context(|| format!("running cargo {}", args.join(" ")))?;
    if !status.success() {
        bail!("cargo {} failed ({status})", args.join(" "));
    }
    Ok(())
}

/// The host's target triple, from `rustc -vV`.
fn host_triple(dir: &Path) -> Result<String> {
    let out = Command::new("rustc")
        .arg("-vV")
        .current_dir(dir)
        .output()
        .context("running rustc -vV")?;
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .find_map(|l| l.strip_prefix("host: ").map(str::to_string))
        .context("rustc -vV names no host")
}

/// The Rust target [`TARGET`]: added with `rustup target add` when its standard library is
/// missing.
pub fn ensure_target(dir: &Path) -> Result<()> {
    let libdir = || -> Option<PathBuf> {
        let out = Command::new("rustc")
            .args(["--print", "target-libdir", "--target", TARGET])
            .current_dir(dir)
            .output()
            .ok()?;
        let path = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
        out.status.success().then_some(path)
    };
    let present = || libdir().is_some_and(|p| p.is_dir());
    if present() {
        return Ok(());
    }
    println!("xtask: adding the Rust target {TARGET} (rustup target add {TARGET})");
    let added = Command::new("rustup")
        .args(["target", "add", TARGET])
        .current_dir(dir)
        .status()
        .is_ok_and(|s| s.success());
    if added && present() {
        return Ok(());
    }
    bail!("the Rust target {TARGET} is not installed and `rustup target add {TARGET}` did not install it")
}

/// `qemu-system-arm`: installed from Debian's package when missing and this is a Debian
/// machine run as root (as on CI).
pub fn ensure_qemu() -> Result<()> {
    let has = || {
        Command::new("qemu-system-arm")
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
    };
    if has() || crate::debian::install(QEMU_PACKAGE, "QEMU for the firmware", false) && has() {
        return Ok(());
    }
    bail!("qemu-system-arm is not available: install Debian's {QEMU_PACKAGE} (as root: apt-get install {QEMU_PACKAGE})")
}

/// `cargo build --release --target TARGET WHICH FEATURES` in `dir`; the executable it
/// produced (from cargo's JSON messages, so `CARGO_TARGET_DIR` is honoured).
fn build(dir: &Path, target: &str, which: &[&str], features: &[&str]) -> Result<PathBuf> {
    let mut cmd = cargo(dir);
    cmd.args([
        "build",
        "--release",
        "--target",
        target,
        "--message-format=json-render-diagnostics",
    ])
    .args(which)
    .args(features)
    .stdout(Stdio::piped());
    let out = cmd
        .spawn()
        .context("running cargo build")?
        .wait_with_output()?;
    if !out.status.success() {
        bail!("cargo build --target {target} {} failed", which.join(" "));
    }
    let mut exe = None;
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let Ok(msg) = serde_json::from_str::<serde_json::Value>(line) else {
            continue;
        };
        if msg["reason"] == "compiler-artifact" {
            if let Some(path) = msg["executable"].as_str() {
                exe = Some(PathBuf::from(path));
            }
        }
    }
    exe.context("cargo build named no executable")
}

/// QEMU's command for the firmware ELF: the board, semihosting to this process's stdout and
/// stderr, no serial port, no monitor, and `-icount shift=0` (virtual time advances 1 ns
/// per instruction, so the firmware's SysTick readings count instructions).
pub fn qemu_command(elf: &Path) -> Command {
    let mut cmd = Command::new("qemu-system-arm");
    cmd.args([
        "-machine",
        MACHINE,
        "-cpu",
        "cortex-m4",
        "-nographic",
        "-monitor",
        "none",
        "-serial",
        "none",
        "-semihosting-config",
        "enable=on,target=native",
        "-icount",
        "shift=0",
        "-kernel",
    ])
    .arg(elf);
    cmd
}

/// What a bounded run printed and how it ended.
struct Finished {
    status: ExitStatus,
    stdout: String,
    stderr: String,
}

/// Runs `cmd` with its output captured; kills it and fails after `timeout`.
fn run_bounded(mut cmd: Command, timeout: Duration) -> Result<Finished> {
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .with_context(|| format!("starting {:?}", cmd.get_program()))?;
    let reader = |mut pipe: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut text = String::new();
            let _ = pipe.read_to_string(&mut text);
            text
        })
    };
    let stdout = reader(Box::new(child.stdout.take().expect("piped")));
    let stderr = reader(Box::new(child.stderr.take().expect("piped")));
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait()? {
            break status;
        }
        if start.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            bail!(
                "{:?} did not finish within {} s (killed)",
                cmd.get_program(),
                timeout.as_secs()
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Ok(Finished {
        status,
        stdout: stdout.join().unwrap_or_default(),
        stderr: stderr.join().unwrap_or_default(),
    })
}

/// Two outputs that agree: how many lines, and how many of them are numbers.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Agreement {
    /// Lines compared.
    pub lines: usize,
    /// Of them, lines with a number (`step N name 0xBITS decimal`).
    pub numbers: usize,
}

/// The host's output against the firmware's, without the firmware's own lines (those that
/// start with `#`): every line equal, the same number of lines, and the host's last line
/// `done …` (the loop ran to its end). Each number line holds the bit pattern, so equal
/// lines are bitwise-equal numbers. The error lists the first differences.
pub fn compare(host: &str, firmware: &str) -> Result<Agreement, String> {
    let host: Vec<&str> = host.lines().collect();
    let fw: Vec<&str> = firmware.lines().filter(|l| !l.starts_with('#')).collect();
    if !host.last().is_some_and(|l| l.starts_with("done ")) {
        return Err("the host's output does not end with `done …`".into());
    }
    let mut diffs = Vec::new();
    for i in 0..host.len().max(fw.len()) {
        let (h, f) = (host.get(i), fw.get(i));
        if h != f {
            diffs.push(format!(
                "line {}: host {:?}, firmware {:?}",
                i + 1,
                h.copied().unwrap_or("(none)"),
                f.copied().unwrap_or("(none)")
            ));
        }
    }
    if !diffs.is_empty() {
        let n = diffs.len();
        diffs.truncate(8);
        if n > 8 {
            diffs.push(format!("… {} more", n - 8));
        }
        return Err(format!("{n} line(s) differ:\n{}", diffs.join("\n")));
    }
    Ok(Agreement {
        lines: host.len(),
        numbers: host.iter().filter(|l| l.starts_with("step ")).count(),
    })
}

/// The firmware's timing lines: SysTick ticks of a calibration loop of a known number of
/// instructions and of the control steps (total, fewest, most).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// Instructions of the calibration loop.
    pub calibration_instructions: u64,
    /// SysTick ticks it took.
    pub calibration_ticks: u64,
    /// Control steps measured.
    pub steps: u64,
    /// Their ticks in all.
    pub ticks: u64,
    /// The ticks of the fastest step.
    pub min: u64,
    /// The ticks of the slowest step.
    pub max: u64,
}

impl Timing {
    /// From `# calibration A instructions B ticks` and `# steps N ticks T min M max X`.
    pub fn parse(firmware: &str) -> Option<Timing> {
        let fields = |prefix: &str| -> Option<Vec<u64>> {
            let line = firmware.lines().find(|l| l.starts_with(prefix))?;
            Some(
                line.split_whitespace()
                    .filter_map(|w| w.parse().ok())
                    .collect(),
            )
        };
        let cal = fields("# calibration ")?;
        let steps = fields("# steps ")?;
        match (cal.as_slice(), steps.as_slice()) {
            (&[ci, ct], &[n, t, min, max]) if ct > 0 && n > 0 => Some(Timing {
                calibration_instructions: ci,
                calibration_ticks: ct,
                steps: n,
                ticks: t,
                min,
                max,
            }),
            _ => None,
        }
    }

    /// Instructions per tick, from the calibration.
    fn per_tick(&self) -> f64 {
        self.calibration_instructions as f64 / self.calibration_ticks as f64
    }

    /// The mean instructions of a control step.
    pub fn mean(&self) -> f64 {
        self.ticks as f64 / self.steps as f64 * self.per_tick()
    }

    /// The report line.
    fn line(&self) -> String {
        format!(
            "{:.0} (fewest {:.0}, most {:.0}; {} steps, QEMU -icount shift=0, SysTick read around \
             each step, {:.1} instructions per tick from a loop of {} instructions)",
            self.mean(),
            self.min as f64 * self.per_tick(),
            self.max as f64 * self.per_tick(),
            self.steps,
            self.per_tick(),
            self.calibration_instructions
        )
    }
}

/// Whether `name` is a double-precision soft-float routine: the ARM EABI's (`__aeabi_d*`:
/// arithmetic, comparisons, conversions from double, but not `__aeabi_div0`;
/// `__aeabi_cd*`: the flag-setting comparisons; `__aeabi_f2d`, `__aeabi_[u]i2d`,
/// `__aeabi_[u]l2d`: conversions to double) or libgcc's / compiler-builtins' (`__adddf3`,
/// `__muldf3`, `__eqdf2`, `__fixdfsi`, `__floatsidf`, `__extendsfdf2`, `__truncdfsf2`,
/// `__powidf2`, …). A Cortex-M4F has no double-precision FPU, so any f64 arithmetic the
/// firmware does links one of these.
pub fn is_double_soft_float(name: &str) -> bool {
    if let Some(rest) = name.strip_prefix("__aeabi_") {
        return rest.starts_with('d') && !rest.starts_with("div")
            || rest.starts_with("cd")
            || ["f2d", "i2d", "ui2d", "l2d", "ul2d", "h2d"].contains(&rest);
    }
    let Some(rest) = name.strip_prefix("__") else {
        return false;
    };
    let ops = [
        "add", "sub", "mul", "div", "neg", "eq", "ne", "lt", "le", "gt", "ge", "unord", "cmp",
        "powi",
    ];
    let ints = ["si", "di", "ti"];
    ops.iter()
        .any(|op| rest == format!("{op}df2") || rest == format!("{op}df3"))
        || ints.iter().any(|i| {
            [
                format!("fixdf{i}"),
                format!("fixunsdf{i}"),
                format!("float{i}df"),
                format!("floatun{i}df"),
            ]
            .iter()
            .any(|n| rest == n)
        })
        || ["extendsfdf2", "extendhfdf2", "truncdfsf2", "truncdfhf2"].contains(&rest)
}

/// What the ELF's headers and symbol table say.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ElfFacts {
    /// The sizes of the sections that go to flash: `.vector_table`, `.text`, `.rodata`,
    /// `.data` (its initial values), in bytes.
    pub flash: Vec<(String, u64)>,
    /// The RAM the sections take: `.data` and `.bss` (the stack comes on top).
    pub ram: Vec<(String, u64)>,
    /// The double-precision soft-float routines in the symbol table, sorted.
    pub soft_float: Vec<String>,
}

impl ElfFacts {
    /// The bytes in flash in all.
    pub fn flash_bytes(&self) -> u64 {
        self.flash.iter().map(|(_, n)| n).sum()
    }

    fn size_line(&self) -> String {
        let parts = |v: &[(String, u64)]| {
            v.iter()
                .map(|(s, n)| format!("{s} {n}"))
                .collect::<Vec<_>>()
                .join(" + ")
        };
        format!(
            "{} bytes in flash ({}); RAM {} bytes ({}) and the stack",
            self.flash_bytes(),
            parts(&self.flash),
            self.ram.iter().map(|(_, n)| n).sum::<u64>(),
            parts(&self.ram)
        )
    }
}

/// The section sizes and the soft-float routines of an ELF (an error when it has no symbol
/// table: a stripped ELF cannot be checked).
pub fn elf_facts(data: &[u8]) -> Result<ElfFacts> {
    use object::{Object, ObjectSection, ObjectSymbol};
    let file = object::File::parse(data)?;
    let size = |name: &str| file.section_by_name(name).map_or(0, |s| s.size());
    let named = |names: &[&str]| -> Vec<(String, u64)> {
        names.iter().map(|n| (n.to_string(), size(n))).collect()
    };
    let mut soft_float: Vec<String> = Vec::new();
    let mut symbols = 0;
    for sym in file.symbols() {
        symbols += 1;
        if let Ok(name) = sym.name() {
            if sym.is_definition() && is_double_soft_float(name) {
                soft_float.push(name.to_string());
            }
        }
    }
    if symbols == 0 {
        bail!("the ELF has no symbol table");
    }
    soft_float.sort();
    soft_float.dedup();
    Ok(ElfFacts {
        flash: named(&[".vector_table", ".text", ".rodata", ".data"]),
        ram: named(&[".data", ".bss"]),
        soft_float,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_double_soft_float_routines_are_named() {
        for name in [
            "__aeabi_dadd",
            "__aeabi_dmul",
            "__aeabi_ddiv",
            "__aeabi_dsub",
            "__aeabi_drsub",
            "__aeabi_dcmplt",
            "__aeabi_cdcmple",
            "__aeabi_d2f",
            "__aeabi_d2iz",
            "__aeabi_f2d",
            "__aeabi_i2d",
            "__aeabi_ul2d",
            "__adddf3",
            "__subdf3",
            "__muldf3",
            "__divdf3",
            "__eqdf2",
            "__unorddf2",
            "__fixdfsi",
            "__fixunsdfdi",
            "__floatsidf",
            "__floatundidf",
            "__extendsfdf2",
            "__truncdfsf2",
            "__powidf2",
        ] {
            assert!(is_double_soft_float(name), "{name} is not caught");
        }
        for name in [
            "__aeabi_fadd",
            "__aeabi_fmul",
            "__aeabi_f2iz",
            "__aeabi_idiv",
            "__aeabi_uidiv",
            "__aeabi_uldivmod",
            "__aeabi_memcpy4",
            "__aeabi_memclr8",
            "__aeabi_div0",
            "__aeabi_cfcmple",
            "__addsf3",
            "__extendhfsf2",
            "__floatsisf",
            "__udivdi3",
            "__dataabort",
            "main",
            "sin",
        ] {
            assert!(!is_double_soft_float(name), "{name} is caught");
        }
    }

    #[test]
    fn equal_outputs_agree_and_a_changed_bit_does_not() {
        let host = "head\nstep 0 x 0x3d4ccccd 5.00000007e-2\ndone 1 steps\n";
        let fw = format!("{host}# calibration 2 instructions 1 ticks\n");
        assert_eq!(
            compare(host, &fw),
            Ok(Agreement {
                lines: 3,
                numbers: 1
            })
        );
        let changed = fw.replace("0x3d4ccccd", "0x3d4ccccc");
        let err = compare(host, &changed).unwrap_err();
        assert!(err.contains("line 2"), "{err}");
        let cut = "head\nstep 0 x 0x3d4ccccd 5.00000007e-2\n";
        assert!(compare(host, cut).unwrap_err().contains("(none)"));
        assert!(compare(cut, cut).is_err(), "an unfinished run agrees");
    }

    #[test]
    fn a_run_past_its_time_is_killed_and_fails() {
        let mut slow = Command::new("sleep");
        slow.arg("30");
        let start = Instant::now();
        let err = run_bounded(slow, Duration::from_millis(200))
            .err()
            .expect("a time-out");
        assert!(err.to_string().contains("did not finish"), "{err}");
        assert!(start.elapsed() < Duration::from_secs(10));
        let mut quick = Command::new("echo");
        quick.arg("done 1 steps");
        let done = run_bounded(quick, Duration::from_secs(30)).unwrap();
        assert!(done.status.success());
        assert_eq!(done.stdout, "done 1 steps\n");
    }

    #[test]
    fn the_timing_lines_give_instructions_per_step() {
        let t = Timing::parse(
            "done\n# calibration 2000000 instructions 50000 ticks\n\
             # steps 500 ticks 250000 min 490 max 510\n",
        )
        .unwrap();
        assert_eq!(t.mean(), 20000.0);
        assert_eq!(Timing::parse("done\n"), None);
    }
}
