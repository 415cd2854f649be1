//! The C library (`crates/twbr-model/c/`): each model's C, compiled by gcc with
//! `-std=c99 -Wall -Wextra -Werror -pedantic -O2` (and `-Wdouble-promotion -Wconversion`)
//! together with a harness, agrees with the
//! Rust crate at random states and parameters: m, f, SE, Sᵀ, the energies, the state
//! derivative and the
//! linearization to round-off in `double`, to 1e-4 in `float`. The C example of
//! docs/crate.md compiles and runs too. Skipped, with a message, where gcc is missing.
//! `cargo test -p twbr-tests --test c_library -- --nocapture` prints the largest errors.

mod common;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use twbr_model::DynModel;

const FLAGS: [&str; 6] = [
    "-std=c99",
    "-Wall",
    "-Wextra",
    "-Werror",
    "-pedantic",
    "-O2",
];
/// Stricter still: no `double` arithmetic in the `float` code, no implicit conversions.
const EXTRA: [&str; 4] = [
    "-Wdouble-promotion",
    "-Wconversion",
    "-Wshadow",
    "-Wmissing-prototypes",
];
/// Random states per model.
const CASES: usize = 24;
/// Largest error allowed relative to each output's scale: `double`, `float`.
const TOL_F64: f64 = 1e-12;
const TOL_F32: f64 = 1e-4;

/// Runs one case in one precision (`$T`, suffix `$S`, printf format `$FMT`): one line per
/// output, its tag (suffixed `$S`) then its values; `sd` and `lin` give the return code.
const RUN: &str = r#"
static void put$S(const char *tag, const $T *x, int n)
{
    int i;
    printf("%s$S", tag);
    for (i = 0; i < n; ++i) {
        printf(" $FMT", (double)x[i]);
    }
    printf("\n");
}

static void run$S(const double *in)
{
    $T q[N(NQ)], w[N(NK)], u[N(NU) + 1], p[N(NP)], m[N(NK) * N(NK)], f[N(NK)];
    $T se[N(NK) * N(NU) + 1], st[N(NQ) * N(NK)], qd[N(NQ)], wd[N(NK)];
    $T a[N(NX) * N(NX)], b[N(NX) * N(NU) + 1], e[3];
    int i;
    for (i = 0; i < N(NQ); ++i) q[i] = ($T)in[i];
    for (i = 0; i < N(NK); ++i) w[i] = ($T)in[N(NQ) + i];
    for (i = 0; i < N(NU); ++i) u[i] = ($T)in[N(NQ) + N(NK) + i];
    for (i = 0; i < N(NP); ++i) p[i] = ($T)in[N(NQ) + N(NK) + N(NU) + i];
    F(mass_matrix$S)(q, p, m);
    F(forces$S)(q, w, p, f);
    F(input_matrix$S)(q, p, se);
    F(velocity_map$S)(q, p, st);
    put$S("m", m, N(NK) * N(NK));
    put$S("f", f, N(NK));
    put$S("se", se, N(NK) * N(NU));
    put$S("st", st, N(NQ) * N(NK));
    F(energy$S)(q, w, p, &e[0], &e[1], &e[2]);
    put$S("energy", e, 3);
    printf("sd_rc$S %d\n", F(state_derivative$S)(q, w, u, p, qd, wd));
    put$S("q_dot", qd, N(NQ));
    put$S("qr_ddot", wd, N(NK));
    printf("lin_rc$S %d\n", F(linearize$S)(q, w, u, p, a, b));
    put$S("a", a, N(NX) * N(NX));
    put$S("b", b, N(NX) * N(NU));
}
"#;

/// The harness of model `m`: reads the number of cases, then per case q, q̇r, u and p.
fn harness(m: &str) -> String {
    let mut out = format!(
        "#include <stdio.h>\n#include \"twbr_{m}.h\"\n#define N(x) TWBR_{}_##x\n\
         #define F(x) twbr_{m}_##x\n",
        m.to_ascii_uppercase()
    );
    for (t, s, fmt) in [("double", "", "%.17g"), ("float", "_f32", "%.9g")] {
        out.push_str(&RUN.replace("$T", t).replace("$S", s).replace("$FMT", fmt));
    }
    out.push_str(
        r#"
int main(void)
{
    double in[N(NQ) + N(NK) + N(NU) + N(NP)];
    int cases, c, i;
    if (scanf("%d", &cases) != 1) {
        return 2;
    }
    for (c = 0; c < cases; ++c) {
        for (i = 0; i < N(NQ) + N(NK) + N(NU) + N(NP); ++i) {
            if (scanf("%lf", &in[i]) != 1) {
                return 2;
            }
        }
        run(in);
        run_f32(in);
    }
    return 0;
}
"#,
    );
    out
}

fn c_dir() -> PathBuf {
    common::root().join("crates/twbr-model/c")
}

/// True when gcc runs; otherwise says why the test is skipped.
fn have_gcc() -> bool {
    let ok = Command::new("gcc")
        .arg("--version")
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !ok {
        eprintln!("c_library: gcc not found, the C library is not compiled (skipped)");
    }
    ok
}

/// Compiles `main` (C source) with the model's library into `dir`; returns the program.
fn compile(dir: &Path, model: &str, main: &str) -> PathBuf {
    let (src, exe) = (dir.join(format!("{model}_main.c")), dir.join(model));
    std::fs::write(&src, main).unwrap();
    let out = Command::new("gcc")
        .args(FLAGS)
        .args(EXTRA)
        .arg("-I")
        .arg(c_dir())
        .arg(&src)
        .arg(c_dir().join(format!("twbr_{model}.c")))
        .arg("-lm")
        .arg("-o")
        .arg(&exe)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "gcc {model}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    exe
}

/// Runs `exe` with `input` on stdin; its stdout.
fn run(exe: &Path, input: &str) -> String {
    let mut child = Command::new(exe)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    // Written from a thread while the output is read: a large model's program fills the
    // stdout pipe before it has read all of its input (a deadlock when written first).
    let mut stdin = child.stdin.take().unwrap();
    let input = input.to_owned();
    let writer = std::thread::spawn(move || stdin.write_all(input.as_bytes()));
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap().unwrap();
    assert!(out.status.success(), "{} failed", exe.display());
    String::from_utf8(out.stdout).unwrap()
}

/// One case: q, q̇r, u, p.
struct Case {
    q: Vec<f64>,
    qr: Vec<f64>,
    u: Vec<f64>,
    p: Vec<f64>,
}

fn cases(model: &dyn DynModel, rng: &mut common::Rng) -> Vec<Case> {
    let info = model.info();
    (0..CASES)
        .map(|_| Case {
            q: rng.vec(info.coordinates.len(), -1.0, 1.0),
            qr: rng.vec(info.quasi_velocities.len(), -1.0, 1.0),
            u: rng.vec(info.inputs.len(), -1.0, 1.0),
            p: rng.params(info),
        })
        .collect()
}

/// The Rust crate's outputs of one case, by tag, matrices row-major.
fn reference(model: &dyn DynModel, c: &Case) -> Vec<(&'static str, Vec<f64>)> {
    let rows = |m: nalgebra::DMatrix<f64>| m.transpose().as_slice().to_vec();
    let (q, qr, u, p) = (&c.q[..], &c.qr[..], &c.u[..], &c.p[..]);
    let (q_dot, qr_ddot) = model.state_derivative(q, qr, u, p).unwrap();
    let lin = model.linearize(q, qr, u, p).unwrap();
    vec![
        ("m", rows(model.mass_matrix(q, p).unwrap())),
        ("f", model.forces(q, qr, p).unwrap().as_slice().to_vec()),
        ("se", rows(model.input_matrix(q, p).unwrap())),
        ("st", rows(model.velocity_map(q, p).unwrap())),
        ("energy", {
            let e = model.energy(q, qr, p).unwrap();
            vec![e.kinetic, e.potential, e.dissipation]
        }),
        ("q_dot", q_dot.as_slice().to_vec()),
        ("qr_ddot", qr_ddot.as_slice().to_vec()),
        ("a", rows(lin.a)),
        ("b", rows(lin.b)),
    ]
}

/// The harness's output as `tag → values`.
fn parse(out: &str) -> std::collections::HashMap<String, Vec<Vec<f64>>> {
    let mut map: std::collections::HashMap<String, Vec<Vec<f64>>> = Default::default();
    for line in out.lines() {
        let mut words = line.split_whitespace();
        let tag = words.next().unwrap().to_string();
        let values = words.map(|w| w.parse().unwrap()).collect();
        map.entry(tag).or_default().push(values);
    }
    map
}

/// max |c − r| / max(max |r|, tiny): the error relative to the output's scale.
fn rel_err(c: &[f64], r: &[f64]) -> f64 {
    assert_eq!(c.len(), r.len());
    let scale = r.iter().fold(f64::MIN_POSITIVE, |s, v| s.max(v.abs()));
    c.iter()
        .zip(r)
        .map(|(a, b)| (a - b).abs() / scale)
        .fold(0.0, f64::max)
}

/// The members of the segmented family whose C is compiled only by the ignored test below:
/// gcc -O2 of N = 16 (2.4 MB of C) takes 35 s of CPU, three quarters of this test's, and
/// its code comes from the same emitters as N = 1 … 8, which the test command compiles.
fn large(name: &str) -> bool {
    name.starts_with("segmented_twbr_n")
        && name["segmented_twbr_n".len()..]
            .parse::<u32>()
            .is_ok_and(|n| n > 8)
}

#[test]
fn every_model_agrees_with_the_rust_crate() {
    agree(|name| !large(name));
}

/// The segmented members above N = 8 (N = 16; N = 32 with `--features segments-32`):
/// `cargo test -p twbr-tests --test c_library -- --ignored` (docs/testing.md).
#[test]
#[ignore = "slow: gcc -O2 of the N = 16 (and N = 32) trunk's C; run with --ignored"]
fn the_large_segmented_members_agree_with_the_rust_crate() {
    agree(large);
}

/// Every model that `select` names: its C compiled with the harness, run at random
/// states, compared with the Rust crate.
fn agree(select: impl Fn(&str) -> bool) {
    if !have_gcc() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mut rng = common::Rng::new(16);
    let mut failures = Vec::new();
    println!("largest error relative to each output's scale, {CASES} random states:");
    for model in twbr_model::MODELS.iter().filter(|m| select(m.info().name)) {
        let name = model.info().name;
        let exe = compile(dir.path(), name, &harness(name));
        let cases = cases(*model, &mut rng);
        let mut input = format!("{}\n", cases.len());
        for c in &cases {
            for v in c.q.iter().chain(&c.qr).chain(&c.u).chain(&c.p) {
                input.push_str(&format!("{v:e} "));
            }
            input.push('\n');
        }
        let out = parse(&run(&exe, &input));
        for s in ["", "_f32"] {
            for rc in ["sd_rc", "lin_rc"] {
                let codes = &out[&format!("{rc}{s}")];
                assert!(
                    codes.iter().all(|c| c == &[0.0]),
                    "{name}: {rc}{s} {codes:?}"
                );
            }
        }
        let mut line = format!("{name:>22}");
        for (s, tol) in [("", TOL_F64), ("_f32", TOL_F32)] {
            let mut worst = Vec::new();
            for (i, c) in cases.iter().enumerate() {
                for (k, (tag, r)) in reference(*model, c).into_iter().enumerate() {
                    let e = rel_err(&out[&format!("{tag}{s}")][i], &r);
                    if worst.len() <= k {
                        worst.push((tag, 0.0f64));
                    }
                    worst[k].1 = worst[k].1.max(e);
                }
            }
            line.push_str(if s.is_empty() { "  f64" } else { "  f32" });
            for (tag, e) in worst {
                line.push_str(&format!(" {tag} {e:.1e}"));
                if e > tol {
                    failures.push(format!("{name}: {tag}{s} off by {e:.2e} (> {tol:e})"));
                }
            }
        }
        println!("{line}");
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The ```c block of the "C library" section of docs/crate.md.
fn doc_example() -> String {
    let doc = std::fs::read_to_string(common::root().join("docs/crate.md")).unwrap();
    let section = &doc[doc
        .find("## C library")
        .expect("docs/crate.md has a C library section")..];
    let start = section.find("```c\n").expect("a C example") + 5;
    section[start..start + section[start..].find("```").unwrap()].to_string()
}

#[test]
fn the_example_of_docs_crate_md_compiles_and_agrees_with_the_rust_crate() {
    if !have_gcc() {
        return;
    }
    let main = doc_example();
    assert!(
        main.lines().count() <= 16,
        "the example stays short:\n{main}"
    );
    let dir = tempfile::tempdir().unwrap();
    let out = run(&compile(dir.path(), "flexible_twbr", &main), "");
    let model = twbr_model::model("flexible_twbr").unwrap();
    let p: Vec<f64> = model.info().parameters.iter().map(|p| p.default).collect();
    let mut q = vec![0.0; 7];
    q[3] = 0.05;
    let (_, qr_ddot) = model
        .state_derivative(&q, &[0.0; 4], &[0.1, 0.1], &p)
        .unwrap();
    assert_eq!(out.trim(), format!("r0_ddot = {:.6} m/s^2", qr_ddot[0]));
}
