//! `twbr audit --claims`, `twbr eval --claims` and `twbr simulate --claims`
//! end to end: the default audit is the committed report from any directory,
//! the rigid example's planted errors are found, and every bad claims file
//! exits 2 with one line naming the file, the entry and the column, nothing
//! on stdout and no report written.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn example() -> String {
    root()
        .join("docs/claims/rigid_twbr.toml")
        .to_string_lossy()
        .into_owned()
}

fn fresh_dir(tag: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!(
        "claims-{tag}-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn twbr_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_twbr"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run twbr")
}

fn twbr(args: &[&str]) -> Output {
    twbr_in(&root(), args)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn the_default_audit_is_the_committed_report_from_any_directory() {
    let dir = fresh_dir("cwd");
    let out = twbr_in(&dir, &["audit"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let committed = std::fs::read(root().join("docs/audit/audit.md")).unwrap();
    assert!(
        out.stdout == committed,
        "twbr audit differs from docs/audit/audit.md"
    );
    // The paper's claims file named explicitly gives the same report.
    let out = twbr(&[
        "audit",
        "--model",
        "flexible_twbr",
        "--claims",
        twbr_audit::paper::APPENDIX_PATH,
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(out.stdout == committed);
}

#[test]
fn the_rigid_example_is_audited_with_its_planted_errors() {
    let ex = example();
    let out = twbr(&[
        "audit",
        "--model",
        "rigid_twbr",
        "--claims",
        &ex,
        "--format",
        "json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let verdict = |name: &str| {
        v["entries"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["name"] == name)
            .map(|e| {
                (
                    e["verdict"].as_str().unwrap().to_string(),
                    e["summary"].as_str().unwrap().to_string(),
                )
            })
            .unwrap()
    };
    assert_eq!(verdict("m11").0, "agrees");
    assert!(verdict("m13").1.contains("factor 1/2"));
    assert!(verdict("m33").1.contains("unit error in term 1"));
    assert_eq!(verdict("f3").1, "term 1 has the wrong sign");
    assert_eq!(verdict("se3").0, "missing");
    assert!(v["checks"].as_array().unwrap().is_empty());
    // --model defaults to the file's.
    let d = fresh_dir("md");
    let path = d.join("rigid.md");
    let out = twbr(&["audit", "--claims", &ex, "--out", path.to_str().unwrap()]);
    assert!(
        out.status.success() && out.stdout.is_empty(),
        "{}",
        stderr(&out)
    );
    assert!(std::fs::read_to_string(&path)
        .unwrap()
        .starts_with("# Audit of the rigid robot"));
}

/// A claims file with `body` after a rigid_twbr header, audited: exit 2,
/// one line on stderr, nothing on stdout, no report written.
fn bad(tag: &str, text: &str) -> String {
    let d = fresh_dir(tag);
    let file = d.join("claims.toml");
    std::fs::write(&file, text).unwrap();
    let report = d.join("report.md");
    let out = twbr(&[
        "audit",
        "--claims",
        file.to_str().unwrap(),
        "--out",
        report.to_str().unwrap(),
    ]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{tag}: {err}");
    assert!(out.stdout.is_empty(), "{tag}");
    assert_eq!(err.lines().count(), 1, "{tag}: one line: {err}");
    assert!(!err.contains("internal error"), "{tag}: a panic: {err}");
    assert!(!report.exists(), "{tag}: a report was written");
    let name = file.to_string_lossy().into_owned();
    assert!(
        err.starts_with(&format!("twbr: {name}: ")),
        "{tag}: names the file: {err}"
    );
    err[format!("twbr: {name}: ").len()..]
        .trim_end()
        .to_string()
}

const HEAD: &str =
    "model = \"rigid_twbr\"\ntitle = \"t\"\n[symbols]\nM_b = \"m_b\"\nH_b = \"h_b\"\n";

#[test]
fn bad_claims_files_get_one_line_naming_file_entry_and_column() {
    assert_eq!(
        bad(
            "syntax",
            &format!("{HEAD}[entries]\nm33 = \"M_b*H_b^2/4 + J_byy*\"\n")
        ),
        "m33: expected an operand at column 21"
    );
    assert_eq!(
        bad(
            "paren",
            &format!("{HEAD}[entries]\nm13 = \"M_b*H_b/2*cos(theta_b\"\n")
        ),
        "m13: unclosed '(': it is never closed at column 14"
    );
    assert_eq!(
        bad("symbol", &format!("{HEAD}[entries]\nm33 = \"M_b*H_b^2/4 + J_b1y\"\n")),
        "m33: unknown symbol 'J_b1y' at column 15 (not in [symbols] and not a name of model rigid_twbr)"
    );
    let e = bad("mapped", &format!("{HEAD}J = \"j_b1yy\"\n"));
    assert!(
        e.starts_with("[symbols] J = \"j_b1yy\": model rigid_twbr has no quantity 'j_b1yy'; its names: x, y, alpha, theta_b,"),
        "{e}"
    );
    assert!(bad("m99", &format!("{HEAD}[entries]\nm99 = \"1\"\n"))
        .starts_with("[entries] m99: model rigid_twbr has no entry m99;"));
    let e = bad("toml", "model = rigid_twbr\n");
    assert!(e.starts_with("not a valid claims file (TOML): "), "{e}");
    assert!(e.contains("line 1"), "{e}");
    assert!(bad("model", "model = \"segway\"\ntitle = \"t\"\n").contains("unknown model"));
}

#[test]
fn model_and_claims_must_agree() {
    let ex = example();
    let out = twbr(&["audit", "--model", "flexible_twbr", "--claims", &ex]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out)
        .contains("the claims are about model rigid_twbr, but --model is flexible_twbr"));
    let out = twbr(&["audit", "--model", "rigid_twbr"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("--model rigid_twbr: give --claims FILE"),
        "{}",
        stderr(&out)
    );
    let out = twbr(&["audit", "--model", "segway"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("unknown model 'segway'"));
    let out = twbr(&["audit", "--claims", "no/such/file.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).starts_with("twbr: no/such/file.toml: cannot read the claims file"));
}

#[test]
fn eval_evaluates_a_claims_file() {
    let ex = example();
    let q = "0,0,0,0.4,0,0";
    let out = twbr(&[
        "eval",
        "--model",
        "rigid_twbr",
        "--claims",
        &ex,
        "--q",
        q,
        "--qr-dot",
        "0,0,0",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let info = &twbr_model::rigid_twbr::INFO;
    let p = |n: &str| info.parameters[info.param_index(n).unwrap()].default;
    // m13 as claimed (with its planted factor 2): M_b·H_b·cos θ.
    let m13 = v["m"][0][2].as_f64().unwrap();
    assert!((m13 - p("m_b") * p("h_b") * 0.4f64.cos()).abs() < 1e-12);
    assert_eq!(v["m"][2][0], v["m"][0][2]);
    // se3 is not claimed: SE has the two claimed rows.
    assert_eq!(v["se"].as_array().unwrap().len(), 2);
    let r = p("r_w");
    assert!((v["se"][0][0].as_f64().unwrap() - 1.0 / r).abs() < 1e-12);
    // --claims with --source paper, or about another model, is a usage error.
    for args in [
        vec![
            "eval",
            "--model",
            "rigid_twbr",
            "--claims",
            &ex,
            "--source",
            "paper",
            "--q",
            q,
            "--qr-dot",
            "0,0,0",
        ],
        vec![
            "eval",
            "--claims",
            &ex,
            "--q",
            "0,0,0,0,0,0,0",
            "--qr-dot",
            "0,0,0,0",
        ],
    ] {
        let out = twbr(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(out.stdout.is_empty());
        assert_eq!(stderr(&out).lines().count(), 1);
    }
}

/// The example with its planted errors corrected: with the default (symmetric)
/// wheels it is the derived model's equations.
fn corrected_example() -> String {
    let text = std::fs::read_to_string(example()).unwrap();
    let fixed = text
        .replace("\"M_b*H_b*cos(theta)\"", "\"M_b*H_b/2*cos(theta)\"")
        .replace("\"M_b*H_b/4 + J_byy\"", "\"M_b*H_b^2/4 + J_byy\"")
        .replace("\"-g*H_b*M_b/2*sin(theta)", "\"g*H_b*M_b/2*sin(theta)")
        .replace(
            "[[readings]]",
            "[entries.se3]\nexpr = \"-(tau_l + tau_r)\"\n\n[[readings]]",
        );
    assert_ne!(fixed, text);
    fixed
}

#[test]
fn simulate_runs_a_claims_file() {
    let d = fresh_dir("sim");
    let file = d.join("corrected.toml");
    std::fs::write(&file, corrected_example()).unwrap();
    let out = twbr(&[
        "simulate",
        "yaw",
        "--claims",
        file.to_str().unwrap(),
        "--compare",
        "--t-end",
        "0.5",
        "--quiet",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let read = |name: &str| std::fs::read_to_string(d.join(name)).unwrap();
    let (derived, claims) = (read("yaw.csv"), read("yaw-claims.csv"));
    assert!(
        claims.starts_with("t,x,y,alpha,theta_b,phi_l,phi_r,r0_dot,alpha_dot,theta_b_dot,energy"),
        "{claims:.80}"
    );
    assert_eq!(claims.lines().count(), 502);
    // Without [S] the claims move with the derived velocity map; the entries are the
    // derived ones for symmetric wheels (the defaults), so the runs agree.
    let last = |t: &str| -> Vec<f64> {
        t.lines()
            .last()
            .unwrap()
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect()
    };
    let (a, b) = (last(&derived), last(&claims));
    let gap = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(gap < 1e-8, "derived and corrected claims differ by {gap:e}");
    assert!(a[3].abs() > 1e-3, "the robot yaws");
}

#[test]
fn simulating_the_planted_errors_stops_at_an_indefinite_m() {
    // Planted 1 (m13 twice too large) makes the claimed m indefinite upright.
    let d = fresh_dir("sim-bad");
    let ex = example();
    let out = twbr(&[
        "simulate",
        "yaw",
        "--claims",
        &ex,
        "--quiet",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("simulation (claims equations) stopped at t = 0 s"),
        "{err}"
    );
    assert!(err.contains("not positive definite"), "{err}");
    assert!(!d.join("yaw.csv").exists());
    let out = twbr(&[
        "simulate",
        "yaw",
        "--claims",
        &ex,
        "--source",
        "derived",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--claims"));
}
