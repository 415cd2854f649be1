//! `twbr export fmu` checked by a client no one here wrote: FMPy (pinned in
//! derive/requirements-dev.txt) validates the FMU (`fmpy.validate_fmu` finds no problem) and
//! simulates it (tests/tests/fmu/check_fmu.py). For flexible_twbr, the paper's fall through
//! Model Exchange (FMPy's CVode) and Co-Simulation (the FMU's own RK4) equals `twbr simulate
//! fall` to 1e-6 in every state and the energy, and a parameter set through FMI changes the
//! run as `--set` does; double_pendulum (no inputs) the same from a 0.5 rad start. Bad
//! arguments exit 2 with one line; the FMU refuses a non-positive mass, a mass matrix that
//! is not positive definite and a state whose derivative is not finite with an error status, and imports no function that exits or
//! prints.
//!
//! The interpreter is `$TWBR_PYTHON` (set by `cargo xtask test`), else the worktree's
//! `derive/.venv/bin/python`. `cargo test -p twbr-tests --test fmu_export -- --nocapture`
//! prints the agreement, the FMU sizes and the time of one Co-Simulation step.

mod binary;
mod scipy;

use serde_json::{json, Value};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Agreement required between FMPy's runs and `twbr simulate`, absolute, every column.
const TOL: f64 = 1e-6;
/// CVode's relative (and, times nominal 1, absolute) tolerance for Model Exchange.
const CVODE_RTOL: f64 = 1e-13;
/// The Co-Simulation's RK4 step that makes it agree with dopri5 (RK4's error at 1 ms is
/// about 4e-6 over the fall; at 0.25 ms about 256 times less).
const FINE_STEP: f64 = 2.5e-4;

fn twbr(args: &[&str], dir: &Path) -> Output {
    Command::new(binary::twbr())
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run twbr")
}

fn ok(args: &[&str], dir: &Path) -> String {
    let o = twbr(args, dir);
    assert!(
        o.status.success(),
        "twbr {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

/// A CSV of `twbr simulate` as columns by name.
fn csv(path: &Path) -> HashMap<String, Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); header.len()];
    for line in lines {
        for (c, v) in cols.iter_mut().zip(line.split(',')) {
            c.push(v.parse().unwrap());
        }
    }
    header.into_iter().zip(cols).collect()
}

/// `twbr simulate ARGS --out DIR/<tag>`; the CSV `<stem>.csv` as columns.
fn simulate(dir: &Path, tag: &str, stem: &str, args: &[&str]) -> HashMap<String, Vec<f64>> {
    let out = dir.join(tag);
    let out_s = out.to_str().unwrap();
    let mut all = vec!["simulate"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--quiet", "--out", out_s]);
    ok(&all, dir);
    csv(&out.join(format!("{stem}.csv")))
}

/// FMPy's answer to `request` (see check_fmu.py).
fn fmpy(request: &Value) -> Value {
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fmu/check_fmu.py");
    let mut cmd = Command::new(scipy::python());
    cmd.arg(&script);
    scipy::run_json(
        cmd,
        request,
        "check_fmu.py (is fmpy==0.3.32 installed? derive/requirements-dev.txt)",
    )
}

/// The largest difference over the columns `names` between an FMPy run and a CSV, with the
/// column where it is; the times must be the same.
fn max_diff(run: &Value, reference: &HashMap<String, Vec<f64>>, names: &[&str]) -> (f64, String) {
    assert!(run.get("error").is_none(), "FMPy failed: {}", run["error"]);
    let col = |name: &str| -> Vec<f64> { serde_json::from_value(run[name].clone()).unwrap() };
    let t = col("time");
    let t_ref = &reference["t"];
    assert_eq!(t.len(), t_ref.len(), "FMPy and twbr have different rows");
    for (a, b) in t.iter().zip(t_ref) {
        assert!((a - b).abs() < 1e-9, "time {a} against {b}");
    }
    let mut worst = (0.0f64, String::new());
    for name in names {
        let ours = &reference[*name];
        for (a, b) in col(name).iter().zip(ours) {
            let d = (a - b).abs();
            assert!(d.is_finite(), "{name}: {a} against {b}");
            if d > worst.0 {
                worst = (d, name.to_string());
            }
        }
    }
    worst
}

fn run(fmi_type: &str, start: &Value, stop: f64, rtol: Option<f64>, outputs: &[&str]) -> Value {
    json!({"fmi_type": fmi_type, "start_values": start, "stop_time": stop,
           "output_interval": 1e-3, "relative_tolerance": rtol, "outputs": outputs})
}

/// The FMU of `model` (with `extra` flags) in `dir`; its size in bytes.
fn export(dir: &Path, model: &str, extra: &[&str]) -> (PathBuf, u64) {
    let path = dir.join(format!("{model}.fmu"));
    let mut args = vec!["export", "fmu", "--model", model, "--out"];
    args.push(path.to_str().unwrap());
    args.extend_from_slice(extra);
    let stdout = ok(&args, dir);
    assert!(stdout.starts_with("wrote "), "{stdout}");
    let size = std::fs::metadata(&path).unwrap().len();
    (path, size)
}

/// The undefined dynamic symbols of the FMU's binary, when `nm` exists.
fn imports(so: &str) -> Option<Vec<String>> {
    let o = Command::new("nm")
        .args(["-D", "--undefined-only", so])
        .output()
        .ok()?;
    assert!(o.status.success(), "nm {so} failed");
    Some(
        String::from_utf8_lossy(&o.stdout)
            .lines()
            .filter_map(|l| l.split_whitespace().last())
            .map(|s| s.split('@').next().unwrap().to_string())
            .collect(),
    )
}

fn check_binary(answer: &Value) {
    let so = answer["binary"].as_str().unwrap();
    let Some(imported) = imports(so) else {
        eprintln!("nm not found: the FMU's imports are not checked");
        return;
    };
    let forbidden = [
        "exit", "_exit", "abort", "printf", "puts", "putchar", "fputs", "fputc", "fprintf",
        "fwrite", "write", "perror", "stdout", "stderr", "system",
    ];
    for f in forbidden {
        assert!(
            !imported.iter().any(|s| s == f),
            "the FMU imports {f}: {imported:?}"
        );
    }
}

/// A C program that loads the FMU's binary and times its Co-Simulation step natively:
/// the fall from θb2 = 0.5 rad (value reference 5), best of five runs of 10 000 steps of
/// 1 ms, in ns per step.
const TIMING: &str = r#"
#include <dlfcn.h>
#include <stdio.h>
#include <time.h>
#include "fmi3FunctionTypes.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(int argc, char **argv)
{
    void *so = dlopen(argv[1], RTLD_NOW);
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3SetFloat64TYPE *set;
    fmi3EnterInitializationModeTYPE *enter;
    fmi3ExitInitializationModeTYPE *exit_init;
    fmi3DoStepTYPE *step;
    fmi3ResetTYPE *reset;
    fmi3Instance c;
    fmi3ValueReference vr = 5;
    fmi3Float64 tilt = 0.5, last;
    fmi3Boolean event, stop, early;
    double best = 1e300;
    int run, k;
    if (argc != 3 || so == NULL)
        return 2;
    *(void **)&instantiate = dlsym(so, "fmi3InstantiateCoSimulation");
    *(void **)&set = dlsym(so, "fmi3SetFloat64");
    *(void **)&enter = dlsym(so, "fmi3EnterInitializationMode");
    *(void **)&exit_init = dlsym(so, "fmi3ExitInitializationMode");
    *(void **)&step = dlsym(so, "fmi3DoStep");
    *(void **)&reset = dlsym(so, "fmi3Reset");
    c = instantiate("timing", argv[2], NULL, 0, 0, 0, 0, NULL, 0, NULL, NULL, NULL);
    if (c == NULL)
        return 3;
    for (run = 0; run < 5; run++) {
        double t0;
        reset(c);
        if (set(c, &vr, 1, &tilt, 1) || enter(c, 0, 0.0, 0.0, 0, 0.0) || exit_init(c))
            return 4;
        t0 = now();
        for (k = 0; k < 10000; k++) {
            if (step(c, 1e-3 * k, 1e-3, 1, &event, &stop, &early, &last) != fmi3OK)
                return 5;
        }
        if ((now() - t0) / 10000 < best)
            best = (now() - t0) / 10000;
    }
    printf("%.1f\n", best * 1e9);
    return 0;
}
"#;

/// The native time of one Co-Simulation step of `so`, in ns, when a C compiler exists.
fn native_step_ns(dir: &Path, so: &str, token: &str) -> Option<f64> {
    let fmi = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../crates/twbr-cli/fmi");
    std::fs::write(dir.join("timing.c"), TIMING).unwrap();
    let exe = dir.join("timing");
    let built = Command::new("cc")
        .args(["-O2", "-o"])
        .arg(&exe)
        .arg(dir.join("timing.c"))
        .arg("-I")
        .arg(&fmi)
        .arg("-ldl")
        .status()
        .ok()?;
    assert!(built.success(), "the timing harness did not compile");
    let o = Command::new(&exe).args([so, token]).output().unwrap();
    assert!(
        o.status.success(),
        "the timing harness failed: {:?}",
        o.status
    );
    Some(String::from_utf8_lossy(&o.stdout).trim().parse().unwrap())
}

#[test]
fn flexible_twbr_fmu_agrees_with_twbr_simulate_fall() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (fmu, size) = export(d, "flexible_twbr", &[]);
    let states = [
        "x",
        "y",
        "alpha",
        "theta_b1",
        "theta_b2",
        "phi_l",
        "phi_r",
        "r0_dot",
        "alpha_dot",
        "theta_b1_dot",
        "theta_b2_dot",
        "energy",
    ];
    let fall = json!({"theta_b2": 0.5});
    let stiff = json!({"theta_b2": 0.5, "k": 10.0});
    let fine = json!({"theta_b2": 0.5, "rk4_step": FINE_STEP});
    let request = json!({
        "fmu": fmu,
        "runs": [
            run("ModelExchange", &fall, 10.0, Some(CVODE_RTOL), &states),
            run("CoSimulation", &fall, 10.0, None, &states),
            run("CoSimulation", &fine, 10.0, None, &states),
            run("CoSimulation", &stiff, 10.0, None, &states),
        ],
        "time_steps": 10000,
        "start_values": fall,
        "refuse": {"m_b1": -1.0},
        "refuse_state": {"theta_b2_dot": 1e200},
        // An inertia may be set to anything finite; this one makes m(q) indefinite.
        "refuse_pd": {"j_b2yy": -10.0},
    });
    let answer = fmpy(&request);
    assert_eq!(answer["problems"], json!([]), "fmpy.validate_fmu");
    check_binary(&answer);
    let dopri5 = simulate(d, "dopri5", "fall", &["fall"]);
    let rk4 = simulate(d, "rk4", "fall", &["fall", "--method", "rk4"]);
    let rk4_k = simulate(
        d,
        "rk4k",
        "fall",
        &["fall", "--method", "rk4", "--set", "k=10"],
    );
    let runs = answer["runs"].as_array().unwrap();
    let me = max_diff(&runs[0], &dopri5, &states);
    let cs = max_diff(&runs[1], &rk4, &states);
    let cs_fine = max_diff(&runs[2], &dopri5, &states);
    let cs_k = max_diff(&runs[3], &rk4_k, &states);
    // The parameter matters: the k = 10 run is far from the default one.
    let moved = max_diff(&runs[3], &rk4, &["theta_b1", "theta_b2"]);
    let step = answer["step_seconds"].as_f64().unwrap();
    let so = answer["binary"].as_str().unwrap();
    if let Some(ns) = native_step_ns(d, so, answer["token"].as_str().unwrap()) {
        println!(
            "flexible_twbr.fmu: one Co-Simulation step (1 ms, one RK4 step), native: {ns:.0} ns"
        );
    }
    println!("flexible_twbr.fmu: {size} bytes; one Co-Simulation step (1 ms, one RK4 step) through FMPy: {:.2} µs", step * 1e6);
    println!(
        "ModelExchange (CVode rtol {CVODE_RTOL:e}) against twbr simulate fall: {:.1e} ({})",
        me.0, me.1
    );
    println!(
        "CoSimulation (rk4_step 1 ms) against twbr simulate fall --method rk4: {:.1e} ({})",
        cs.0, cs.1
    );
    println!(
        "CoSimulation (rk4_step {FINE_STEP:e} s) against twbr simulate fall: {:.1e} ({})",
        cs_fine.0, cs_fine.1
    );
    println!("CoSimulation k = 10 (start value) against --set k=10 --method rk4: {:.1e} ({}); k = 10 against k = 25: {:.2} ({})", cs_k.0, cs_k.1, moved.0, moved.1);
    assert!(me.0 < TOL, "Model Exchange: {me:?}");
    assert!(cs.0 < TOL, "Co-Simulation: {cs:?}");
    assert!(cs_fine.0 < TOL, "Co-Simulation, fine step: {cs_fine:?}");
    assert!(cs_k.0 < TOL, "Co-Simulation, k = 10: {cs_k:?}");
    assert!(moved.0 > 1e-2, "k = 10 did not change the fall: {moved:?}");
    let refused = &answer["refuse"];
    assert_eq!(refused["refused"], json!(true), "m_b1 = -1 was accepted");
    assert!(
        refused["log"].to_string().contains("m_b1 must be positive"),
        "{refused}"
    );
    let refused = &answer["refuse_state"];
    assert_eq!(
        refused["refused"],
        json!(true),
        "θ̇b2 = 1e200 was integrated"
    );
    assert!(
        refused["log"].to_string().contains("not finite"),
        "{refused}"
    );
    let refused = &answer["refuse_pd"];
    assert_eq!(
        refused["refused"],
        json!(true),
        "j_b2yy = -10 was integrated"
    );
    assert!(
        refused["log"].to_string().contains("not positive definite"),
        "{refused}"
    );
}

#[test]
fn double_pendulum_fmu_without_inputs_agrees_with_twbr_simulate() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Start values baked in by --set: the FMU's default l_2 is 0.6.
    let (fmu, size) = export(d, "double_pendulum", &["--set", "l_2=0.6"]);
    let states = ["theta_1", "theta_2", "theta_1_dot", "theta_2_dot", "energy"];
    let start = json!({"theta_1": 0.5});
    let heavy = json!({"theta_1": 0.5, "m_2": 2.0});
    let request = json!({
        "fmu": fmu,
        "runs": [
            run("ModelExchange", &start, 5.0, Some(CVODE_RTOL), &states),
            run("CoSimulation", &start, 5.0, None, &states),
            run("CoSimulation", &heavy, 5.0, None, &states),
        ],
        "refuse": {"theta_1": f64::NAN.to_string()},
    });
    let answer = fmpy(&request);
    assert_eq!(answer["problems"], json!([]), "fmpy.validate_fmu");
    check_binary(&answer);
    let free = [
        "--model",
        "double_pendulum",
        "--init",
        "theta_1=0.5",
        "--t-end",
        "5",
    ];
    let mut dopri5_args = free.to_vec();
    dopri5_args.extend(["--set", "l_2=0.6"]);
    let dopri5 = simulate(d, "dopri5", "double_pendulum", &dopri5_args);
    let mut rk4_args = dopri5_args.clone();
    rk4_args.extend(["--method", "rk4"]);
    let rk4 = simulate(d, "rk4", "double_pendulum", &rk4_args);
    let mut heavy_args = rk4_args.clone();
    heavy_args.extend(["--set", "m_2=2"]);
    let rk4_heavy = simulate(d, "heavy", "double_pendulum", &heavy_args);
    let runs = answer["runs"].as_array().unwrap();
    let me = max_diff(&runs[0], &dopri5, &states);
    let cs = max_diff(&runs[1], &rk4, &states);
    let cs_heavy = max_diff(&runs[2], &rk4_heavy, &states);
    let moved = max_diff(&runs[2], &rk4, &["theta_1", "theta_2"]);
    println!("double_pendulum.fmu: {size} bytes");
    println!("ModelExchange against twbr simulate: {:.1e} ({}); CoSimulation against --method rk4: {:.1e} ({}); m_2 = 2: {:.1e} ({})", me.0, me.1, cs.0, cs.1, cs_heavy.0, cs_heavy.1);
    assert!(me.0 < TOL, "Model Exchange: {me:?}");
    assert!(cs.0 < TOL, "Co-Simulation: {cs:?}");
    assert!(cs_heavy.0 < TOL, "Co-Simulation, m_2 = 2: {cs_heavy:?}");
    assert!(moved.0 > 1e-2, "m_2 = 2 did not change the run: {moved:?}");
    assert_eq!(
        answer["refuse"]["refused"],
        json!(true),
        "θ1 = NaN was accepted"
    );
    assert!(answer["refuse"]["log"].to_string().contains("not finite"));
}

#[test]
fn bad_arguments_exit_2_and_a_missing_compiler_1_with_one_line_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases: [(&[&str], &str); 6] = [
        (
            &["--model", "no_such_model"],
            "unknown model 'no_such_model'",
        ),
        (&["--out", "model.zip"], "must end in .fmu"),
        (&["--out", "missing/model.fmu"], "does not exist"),
        (&["--out", "."], "must end in .fmu"),
        (&["--set", "m_b1=-1"], "must be positive"),
        (&["--set", "nope=1"], "unknown parameter 'nope'"),
    ];
    for (args, expected) in cases {
        let mut all = vec!["export", "fmu"];
        all.extend_from_slice(args);
        let o = twbr(&all, d);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{all:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{all:?}: {stderr}");
        assert!(
            stderr.starts_with("twbr: ") && stderr.contains(expected),
            "{all:?}: {stderr}"
        );
        assert!(o.stdout.is_empty(), "{all:?} printed on stdout");
    }
    // No C compiler: exit 1, one line naming what was tried, no file.
    let o = Command::new(binary::twbr())
        .args(["export", "fmu", "--model", "double_pendulum"])
        .current_dir(d)
        .env("PATH", "")
        .env("CC", "/no/such/cc")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("needs a C compiler") && stderr.contains("/no/such/cc"),
        "{stderr}"
    );
    let left: Vec<_> = std::fs::read_dir(d).unwrap().collect();
    assert!(left.is_empty(), "files left behind: {left:?}");
}
