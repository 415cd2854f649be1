//! The steps of `cargo xtask test`, how they run and what they may cost.
//!
//! Each [`Step`] is one command with a stated budget: the CPU seconds (user + system of the
//! command and every process it waits for) it took on a fresh clone on CI's 2-core machine,
//! rounded up, and why it needs them. The steps run in [`Lane`]s: the lanes run at once (a
//! lane's steps one after another), so that the single-threaded Python checks and the
//! firmware's build fill the core that the Rust build leaves idle. The first lane prints
//! as it goes; every other lane's output is held and printed when it ends, so the log reads
//! step by step.
//!
//! The summary gives each step's wall and CPU time against its budget. A step over 1.5× its
//! budget gets a warning; one over [`FAIL_FACTOR`]× fails the test command, so a regression
//! is seen on the run that brings it. The budgets are listed, with their reasons, in
//! docs/testing.md; a unit test of `testplan` keeps that table and
//! [`crate::testplan::plan`]'s steps the same, so a new step cannot be added without
//! stating its budget.

use std::io::Write;
use std::path::Path;
use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// A step's CPU time above this multiple of its budget warns.
pub const WARN_FACTOR: f64 = 1.5;
/// A step's CPU time above this multiple of its budget fails the test command.
pub const FAIL_FACTOR: f64 = 2.5;

/// One command of the test command.
#[derive(Debug, Clone)]
pub struct Step {
    /// What it checks (printed in the summary, listed in docs/testing.md).
    pub name: String,
    /// CPU seconds it may take (see the module docs).
    pub budget: f64,
    /// The program and its arguments.
    pub program: String,
    pub args: Vec<String>,
    /// Extra environment.
    pub env: Vec<(String, String)>,
    /// The step of another lane this one waits for (it needs what that one built).
    pub after: Option<String>,
}

impl Step {
    pub fn new(name: &str, budget: f64, program: &str, args: &[&str]) -> Step {
        Step {
            name: name.into(),
            budget,
            program: program.into(),
            args: args.iter().map(|a| a.to_string()).collect(),
            env: Vec::new(),
            after: None,
        }
    }

    /// The same step, started only once the step named `name` (another lane's) has ended.
    pub fn after(mut self, name: &str) -> Step {
        self.after = Some(name.into());
        self
    }

    /// The same step with extra environment variables.
    pub fn env(mut self, env: &[(&str, &str)]) -> Step {
        self.env
            .extend(env.iter().map(|(k, v)| (k.to_string(), v.to_string())));
        self
    }
}

/// Steps that run one after another; lanes run at once.
pub type Lane = Vec<Step>;

/// What a step did.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub name: String,
    pub ok: bool,
    pub wall: Duration,
    /// User + system seconds of the step's processes; `None` where they cannot be measured.
    pub cpu: Option<f64>,
    pub budget: f64,
}

impl Outcome {
    /// The budget check: `None` within budget, else a warning (`false`) or a failure
    /// (`true`) with its message.
    pub fn over_budget(&self) -> Option<(bool, String)> {
        let cpu = self.cpu?;
        let factor = cpu / self.budget;
        if factor <= WARN_FACTOR {
            return None;
        }
        let fails = factor > FAIL_FACTOR;
        Some((
            fails,
            format!(
                "{} used {cpu:.0} s of CPU, {factor:.1}× its budget of {:.0} s (docs/testing.md){}",
                self.name,
                self.budget,
                if fails {
                    format!(": over {FAIL_FACTOR}×, a failure")
                } else {
                    String::new()
                }
            ),
        ))
    }
}

/// Runs `cmd` to its end; its status and the CPU seconds of it and of the processes it
/// waited for (`wait4`'s resource usage; `None` off Unix).
fn run_measured(cmd: &mut Command) -> std::io::Result<(ExitStatus, Option<f64>)> {
    let child = cmd.spawn()?;
    wait_measured(child)
}

#[cfg(unix)]
fn wait_measured(child: std::process::Child) -> std::io::Result<(ExitStatus, Option<f64>)> {
    use std::os::unix::process::ExitStatusExt;
    let pid = child.id() as libc::pid_t;
    let mut status: libc::c_int = 0;
    // SAFETY: an all-zero `rusage` is a valid value of this plain C struct.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    loop {
        // SAFETY: `pid` is our own child, not yet waited for (`child` is never waited on
        // and is dropped below without killing it); both pointers are to live locals.
        let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
        if r == pid {
            break;
        }
        let e = std::io::Error::last_os_error();
        if e.kind() != std::io::ErrorKind::Interrupted {
            return Err(e);
        }
    }
    drop(child);
    let seconds = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    let cpu = seconds(usage.ru_utime) + seconds(usage.ru_stime);
    Ok((ExitStatus::from_raw(status), Some(cpu)))
}

#[cfg(not(unix))]
fn wait_measured(mut child: std::process::Child) -> std::io::Result<(ExitStatus, Option<f64>)> {
    Ok((child.wait()?, None))
}

/// Runs one step in `root`, its output to `out` (the terminal when `None`).
fn run_step(root: &Path, step: &Step, out: Option<&mut Vec<u8>>) -> Outcome {
    let start = Instant::now();
    let mut cmd = Command::new(&step.program);
    cmd.args(&step.args).current_dir(root).stdin(Stdio::null());
    for (k, v) in &step.env {
        cmd.env(k, v);
    }
    let mut held = out;
    let result = match held.as_mut() {
        None => {
            println!("\n=== xtask test: {}", step.name);
            run_measured(&mut cmd)
        }
        Some(buf) => {
            // Captured through a file, so that a chatty step cannot fill a pipe.
            let result = tempfile::tempfile().and_then(|file| {
                cmd.stdout(file.try_clone()?).stderr(file.try_clone()?);
                let r = run_measured(&mut cmd);
                let mut file = file;
                std::io::Seek::rewind(&mut file)?;
                std::io::Read::read_to_end(&mut file, buf)?;
                r
            });
            let _ = writeln!(buf);
            result
        }
    };
    let (ok, cpu, failure) = match result {
        Ok((s, cpu)) if s.success() => (true, cpu, None),
        Ok((s, cpu)) => (false, cpu, Some(format!("FAILED ({s})"))),
        Err(e) => (false, None, Some(format!("could not start: {e}"))),
    };
    if let Some(why) = failure {
        let line = format!("xtask test: {} {why}", step.name);
        // A held lane's message goes with the step's output, under its header.
        match held {
            Some(buf) => {
                let _ = writeln!(buf, "{line}");
            }
            None => eprintln!("{line}"),
        }
    }
    Outcome {
        name: step.name.clone(),
        ok,
        wall: start.elapsed(),
        cpu,
        budget: step.budget,
    }
}

/// Runs the lanes at once; the outcomes in lane order, each lane's steps in order. The
/// first lane prints live; the others' output is printed when each ends.
pub fn run_lanes(root: &Path, lanes: &[Lane]) -> Vec<Outcome> {
    let finished = Finished::default();
    let finished = &finished;
    std::thread::scope(|scope| {
        let mut handles = Vec::new();
        for (i, lane) in lanes.iter().enumerate().skip(1) {
            handles.push(scope.spawn(move || {
                let mut outcomes = Vec::new();
                for step in lane {
                    if let Some(first) = &step.after {
                        finished.wait_for(first, lanes);
                    }
                    let mut buf =
                        format!("\n=== xtask test: {} (lane {})\n", step.name, i + 1).into_bytes();
                    let o = run_step(root, step, Some(&mut buf));
                    finished.add(&step.name);
                    let mut stdout = std::io::stdout().lock();
                    let _ = stdout.write_all(&buf);
                    let _ = stdout.flush();
                    outcomes.push(o);
                }
                outcomes
            }));
        }
        let mut all: Vec<Outcome> = lanes
            .first()
            .map(|lane| {
                lane.iter()
                    .map(|s| {
                        let o = run_step(root, s, None);
                        finished.add(&s.name);
                        o
                    })
                    .collect()
            })
            .unwrap_or_default();
        for h in handles {
            all.extend(h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)));
        }
        all
    })
}

/// The names of the steps that have ended, for a step that waits for another lane's.
#[derive(Default)]
struct Finished {
    names: std::sync::Mutex<Vec<String>>,
    changed: std::sync::Condvar,
}

impl Finished {
    fn add(&self, name: &str) {
        if let Ok(mut names) = self.names.lock() {
            names.push(name.to_string());
        }
        self.changed.notify_all();
    }

    /// Blocks until step `name` has ended; at once when no lane of the first has it (a step
    /// of a lane never waits for its own lane's, which runs before it in order).
    fn wait_for(&self, name: &str, lanes: &[Lane]) {
        let in_first = lanes
            .first()
            .is_some_and(|l| l.iter().any(|s| s.name == name));
        if !in_first {
            return;
        }
        let Ok(mut names) = self.names.lock() else {
            return;
        };
        while !names.iter().any(|n| n == name) {
            names = match self.changed.wait(names) {
                Ok(n) => n,
                Err(_) => return,
            };
        }
    }
}

/// User + system seconds of this process's waited-for children so far (`getrusage`), for
/// a step that runs inside this process while no lane runs.
pub fn children_cpu() -> Option<f64> {
    #[cfg(unix)]
    {
        // SAFETY: an all-zero `rusage` is valid; getrusage only writes into it.
        let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
        // SAFETY: a valid `who` and a pointer to a live local.
        if unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut usage) } != 0 {
            return None;
        }
        let seconds = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
        Some(seconds(usage.ru_utime) + seconds(usage.ru_stime))
    }
    #[cfg(not(unix))]
    None
}

fn fmt_secs(d: f64) -> String {
    if d >= 59.5 {
        let s = d.round() as u64;
        format!("{} min {:02} s", s / 60, s % 60)
    } else {
        format!("{d:.1} s")
    }
}

/// Prints the summary table and the budget warnings; whether every step passed and stayed
/// within [`FAIL_FACTOR`] of its budget.
pub fn summary(outcomes: &[Outcome], wall: Duration) -> bool {
    println!("\n=== xtask test summary");
    let width = outcomes.iter().map(|o| o.name.len()).max().unwrap_or(0);
    println!(
        "  {:6} {:width$}  {:>10}  {:>10}  {:>10}",
        "", "step", "wall", "CPU", "CPU budget"
    );
    for o in outcomes {
        println!(
            "  {} {:width$}  {:>10}  {:>10}  {:>10}",
            if o.ok { "ok    " } else { "FAILED" },
            o.name,
            fmt_secs(o.wall.as_secs_f64()),
            o.cpu.map_or("n/a".into(), fmt_secs),
            fmt_secs(o.budget),
        );
    }
    let cpu: f64 = outcomes.iter().filter_map(|o| o.cpu).sum();
    println!(
        "  total: {} wall, {} CPU",
        fmt_secs(wall.as_secs_f64()),
        fmt_secs(cpu)
    );
    let mut over = 0;
    for (fails, msg) in outcomes.iter().filter_map(Outcome::over_budget) {
        if fails {
            over += 1;
            println!("  OVER BUDGET: {msg}");
        } else {
            println!("  WARNING: {msg}");
        }
    }
    let failed = outcomes.iter().filter(|o| !o.ok).count();
    println!("steps: {} passed, {failed} failed", outcomes.len() - failed);
    if over > 0 {
        println!("budgets: {over} step(s) over {FAIL_FACTOR}× their CPU budget");
    }
    failed == 0 && over == 0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outcome(cpu: f64, budget: f64) -> Outcome {
        Outcome {
            name: "x".into(),
            ok: true,
            wall: Duration::ZERO,
            cpu: Some(cpu),
            budget,
        }
    }

    #[test]
    fn budgets_warn_then_fail() {
        assert!(outcome(140.0, 100.0).over_budget().is_none());
        assert_eq!(
            outcome(160.0, 100.0).over_budget().map(|o| o.0),
            Some(false)
        );
        assert_eq!(outcome(260.0, 100.0).over_budget().map(|o| o.0), Some(true));
    }

    #[test]
    fn seconds_print_rounded() {
        assert_eq!(fmt_secs(12.34), "12.3 s");
        assert_eq!(fmt_secs(119.6), "2 min 00 s");
        assert_eq!(fmt_secs(125.0), "2 min 05 s");
    }

    #[cfg(unix)]
    #[test]
    fn a_measured_command_reports_its_cpu_time() {
        // A fixed amount of work (a count to 300 000) in a child of the measured shell,
        // however slowly the machine runs it: counted.
        let mut cmd = Command::new("sh");
        cmd.args([
            "-c",
            "sh -c 'i=0; while [ $i -lt 300000 ]; do i=$((i + 1)); done'",
        ]);
        let (status, cpu) = run_measured(&mut cmd).unwrap();
        assert!(status.success());
        let cpu = cpu.unwrap();
        assert!(cpu > 0.05, "cpu {cpu}");
        let (status, _) = run_measured(Command::new("sh").args(["-c", "exit 3"])).unwrap();
        assert_eq!(status.code(), Some(3));
    }
}
