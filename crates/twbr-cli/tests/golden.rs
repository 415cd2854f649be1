//! Golden test of what `twbr` prints: each case of [`CASES`] runs the binary and compares
//! its standard output, and the CSVs a `simulate` run writes (not its figures), with the
//! files committed under `tests/golden/<case>/`.
//!
//! The comparison cuts both texts into tokens. A number (a JSON number, a CSV field) agrees
//! when |a − b| ≤ 1e-9 · max(|a|, |b|, scale), where scale is the largest magnitude in its
//! CSV column or in the outermost JSON array that holds it, and at least 1e-6 of the
//! largest magnitude in the whole output (so round-off in an entry that is zero by
//! structure, next to entries of order one, does not count). A number under a JSON key
//! ending in `residual` measures round-off itself: it agrees when both are at most 1e-9.
//! Every other token (keys, strings, CSV headers, lines of plain text) must be equal.
//!
//! Bless, after a change of behaviour that is intended (rewrites every golden file and
//! removes those of cases no longer in the table):
//!
//! ```text
//! TWBR_BLESS=1 cargo test -p twbr-cli --test golden
//! ```

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use serde_json::Value;

/// How a case's standard output is compared.
#[derive(Clone, Copy)]
enum Format {
    /// One JSON document or JSON Lines.
    Json,
    /// Line by line, exactly.
    Text,
}

struct Case {
    name: &'static str,
    args: &'static str,
    stdin: &'static str,
    format: Format,
}

const fn json(name: &'static str, args: &'static str) -> Case {
    Case {
        name,
        args,
        stdin: "",
        format: Format::Json,
    }
}

/// A `simulate` run: the test appends `--out DIR`; its summary line is plain text.
const fn sim(name: &'static str, args: &'static str) -> Case {
    Case {
        name,
        args,
        stdin: "",
        format: Format::Text,
    }
}

const BATCH: &str = "{\"q\":[0,0,0,0.1,0.2,0,0],\"qr_dot\":[0.1,0.2,0.3,0.4]}\n\
                     {\"q\":[1,2,0.3,-0.1,0.2,0.5,0.6],\"qr_dot\":[0,0,0,0],\"params\":{\"k\":30}}\n";

/// Each case's arguments, split at white space.
const CASES: &[Case] = &[
    Case {
        name: "models",
        args: "models",
        stdin: "",
        format: Format::Text,
    },
    // eval: m, f, SE at a state away from every symmetry.
    json(
        "eval_flexible_twbr",
        "eval --q 0.1,0.2,0.3,0.4,0.5,0.6,0.7 --qr-dot 0.5,-0.3,0.2,0.1",
    ),
    json(
        "eval_rigid_twbr",
        "eval --model rigid_twbr --set m_b=25 --q 0.1,0.2,0.3,0.4,0.5,0.6 --qr-dot 0.5,-0.3,0.2",
    ),
    json(
        "eval_rolling_disc",
        "eval --model rolling_disc --q 0.1,0.2,0.3,0.4,0.5 --qr-dot 0.5,-0.3,0.2",
    ),
    json(
        "eval_double_pendulum",
        "eval --model double_pendulum --q 0.3,-0.4 --qr-dot 0.5,-0.3",
    ),
    json(
        "eval_segmented_twbr_n2",
        "eval --model segmented_twbr_n2 --q 0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8 \
         --qr-dot 0.5,-0.3,0.2,0.1,-0.2",
    ),
    json(
        "eval_paper",
        "eval --source paper --q 0.1,0.2,0.3,0.4,0.5,0.6,0.7 --qr-dot 0.5,-0.3,0.2,0.1",
    ),
    json(
        "eval_claims_rigid_twbr",
        "eval --model rigid_twbr --claims docs/claims/rigid_twbr.toml \
         --q 0.1,0.2,0.3,0.4,0.5,0.6 --qr-dot 0.5,-0.3,0.2",
    ),
    Case {
        name: "eval_batch",
        args: "eval --batch",
        stdin: BATCH,
        format: Format::Json,
    },
    // Control design.
    json(
        "linearize_flexible_twbr",
        "linearize --q 0.1,0.2,0.3,0.4,0.5,0.6,0.7 --qr-dot 0.5,-0.3,0.2,0.1 --u 0.5,-0.2",
    ),
    json(
        "linearize_rigid_twbr",
        "linearize --model rigid_twbr --q 0,0,0,0.1,0,0 --qr-dot 0.2,0.1,0 --u 0.3,0.4",
    ),
    json(
        "linearize_double_pendulum",
        "linearize --model double_pendulum --q 0.3,-0.4 --qr-dot 0.5,-0.3",
    ),
    // The contact forces of the rolling discs.
    json(
        "contact_flexible_twbr_rolling",
        "contact --model flexible_twbr_rolling --q 0,0,0.3,0.1,0.2,0,0 --qr-dot 1,0.5,0,0 --u 0.1,0.3",
    ),
    json(
        "contact_rolling_disc",
        "contact --model rolling_disc --q 0,0,0,0.2,0 --qr-dot 1,0.1,-5",
    ),
    json("trim_flexible_twbr", "trim"),
    json(
        "trim_flexible_twbr_moving",
        "trim --fix r0_dot=0.5 --fix alpha_dot=0.2",
    ),
    json("trim_rigid_twbr", "trim --model rigid_twbr"),
    json("lqr_flexible_twbr", "lqr --trimmed"),
    json("lqr_rigid_twbr", "lqr --trimmed --model rigid_twbr"),
    json(
        "lqr_flexible_twbr_weights",
        "lqr --trimmed --weights-state theta_b1=100 --weights-input tau_l=0.1 --keep x",
    ),
    // The audit.
    json("audit_paper", "audit --format json"),
    json(
        "audit_claims_rigid_twbr",
        "audit --format json --claims docs/claims/rigid_twbr.toml",
    ),
    // Simulation: the paper's scenarios, the printed equations, free runs, the methods.
    sim(
        "simulate_flexibility",
        "simulate flexibility --t-end 0.5 --dt 0.01",
    ),
    sim("simulate_fall", "simulate fall --t-end 0.5 --dt 0.01"),
    sim("simulate_yaw", "simulate yaw --t-end 0.5 --dt 0.01"),
    sim(
        "simulate_flexibility_compare",
        "simulate flexibility --t-end 0.5 --dt 0.01 --compare",
    ),
    sim(
        "simulate_rolling_disc",
        "simulate --model rolling_disc --t-end 1 --dt 0.01 --init theta_dot=5 --init phi_dot=10",
    ),
    sim(
        "simulate_yaw_rolling_mu",
        "simulate yaw --model flexible_twbr_rolling --t-end 0.5 --dt 0.01 --mu 0.5",
    ),
    sim(
        "simulate_double_pendulum",
        "simulate --model double_pendulum --t-end 1 --dt 0.01 --init theta_1=1 --set c=0.1",
    ),
    sim(
        "simulate_fall_sdirk4",
        "simulate fall --t-end 0.5 --dt 0.01 --method sdirk4 --rtol 1e-10 --atol 1e-10",
    ),
    sim(
        "simulate_yaw_rk4",
        "simulate yaw --t-end 0.5 --dt 0.01 --method rk4",
    ),
    sim(
        "simulate_balance_push",
        "simulate balance --t-end 1 --dt 0.01 --push 0.2,0.5",
    ),
    sim(
        "simulate_balance_pd_limit",
        "simulate balance --t-end 1 --dt 0.01 --controller pd --torque-limit 5",
    ),
    sim(
        "simulate_balance_find_max_tilt",
        "simulate balance --find-max-tilt --tilt-resolution 0.05 --t-end 2 --dt 0.01",
    ),
];

// ---------------------------------------------------------------------------------------
// The comparison.

const REL: f64 = 1e-9;
/// The smallest scale, as a fraction of the largest magnitude in the output.
const FLOOR: f64 = 1e-6;
/// Below this, two values under a `…residual` key are both round-off.
const RESIDUAL: f64 = 1e-9;

#[derive(Debug, Clone, PartialEq)]
enum Token {
    /// A number and the group (CSV column, outermost JSON array) whose scale it uses.
    Number {
        value: f64,
        group: usize,
    },
    Text(String),
}

/// A text cut into tokens, each with where it is.
#[derive(Default)]
struct Tokens {
    items: Vec<(String, Token)>,
    /// Per group: its largest magnitude, or `None` for a group of residuals.
    groups: Vec<Option<f64>>,
}

impl Tokens {
    fn text(&mut self, at: String, s: impl Into<String>) {
        self.items.push((at, Token::Text(s.into())));
    }

    fn number(&mut self, at: String, value: f64, group: usize) {
        if let Some(max) = &mut self.groups[group] {
            *max = max.max(value.abs());
        }
        self.items.push((at, Token::Number { value, group }));
    }

    fn group(&mut self, residual: bool) -> usize {
        self.groups.push(if residual { None } else { Some(0.0) });
        self.groups.len() - 1
    }

    fn largest(&self) -> f64 {
        self.groups.iter().flatten().fold(0.0, |a, &b| a.max(b))
    }

    fn count_numbers(&self) -> usize {
        let numbers = self
            .items
            .iter()
            .filter(|(_, t)| matches!(t, Token::Number { .. }));
        numbers.count()
    }
}

fn json_tokens(text: &str) -> Result<Tokens, String> {
    fn walk(v: &Value, at: &str, key: &str, group: Option<usize>, t: &mut Tokens) {
        match v {
            Value::Number(n) => {
                let g = group.unwrap_or_else(|| t.group(key.ends_with("residual")));
                t.number(at.to_string(), n.as_f64().unwrap(), g);
            }
            Value::Array(a) => {
                let g = group.unwrap_or_else(|| t.group(key.ends_with("residual")));
                t.text(at.to_string(), format!("[{}", a.len()));
                for (i, x) in a.iter().enumerate() {
                    walk(x, &format!("{at}[{i}]"), key, Some(g), t);
                }
            }
            Value::Object(o) => {
                for (k, x) in o {
                    let at = format!("{at}.{k}");
                    t.text(at.clone(), k.as_str());
                    walk(x, &at, k, group, t);
                }
            }
            other => t.text(at.to_string(), other.to_string()),
        }
    }
    let mut t = Tokens::default();
    let docs = serde_json::Deserializer::from_str(text).into_iter::<Value>();
    for (i, doc) in docs.enumerate() {
        let doc = doc.map_err(|e| format!("not JSON: {e}"))?;
        walk(&doc, &format!("record {}", i + 1), "", None, &mut t);
    }
    Ok(t)
}

fn csv_tokens(text: &str) -> Tokens {
    let mut t = Tokens::default();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    t.text("line 1 (header)".into(), header.join(","));
    let columns: Vec<usize> = header.iter().map(|_| t.group(false)).collect();
    for (i, line) in lines.enumerate() {
        for (j, field) in line.split(',').enumerate() {
            let at = format!("line {}, column {}", i + 2, header.get(j).unwrap_or(&"?"));
            match (field.parse::<f64>(), columns.get(j)) {
                (Ok(v), Some(&g)) => t.number(at, v, g),
                _ => t.text(at, field),
            }
        }
        t.text(format!("line {}", i + 2), "end of line");
    }
    t
}

fn text_tokens(text: &str) -> Tokens {
    let mut t = Tokens::default();
    for (i, line) in text.lines().enumerate() {
        t.text(format!("line {}", i + 1), line);
    }
    t
}

/// `None` when `actual` agrees with `expected`, else the first difference (and how many).
fn compare(expected: &Tokens, actual: &Tokens) -> Option<String> {
    let floor = FLOOR * expected.largest().max(actual.largest());
    let agree = |e: &Token, a: &Token| match (e, a) {
        (Token::Number { value: x, group }, Token::Number { value: y, .. }) => {
            match (
                expected.groups[*group],
                actual.groups.get(*group).copied().flatten(),
            ) {
                (None, _) => x == y || (x.abs() <= RESIDUAL && y.abs() <= RESIDUAL),
                (Some(s), other) => {
                    let scale = s.max(other.unwrap_or(0.0)).max(floor);
                    x == y || (x - y).abs() <= REL * x.abs().max(y.abs()).max(scale)
                }
            }
        }
        _ => e == a,
    };
    let show = |t: &Token| match t {
        Token::Number { value, .. } => format!("{value:e}"),
        Token::Text(s) => format!("{s:?}"),
    };
    let differ: Vec<_> = expected
        .items
        .iter()
        .zip(&actual.items)
        .filter(|((_, e), (_, a))| !agree(e, a))
        .collect();
    if let Some(((at, e), (_, a))) = differ.first() {
        let more = match differ.len() {
            1 => String::new(),
            n => format!(" ({} more tokens differ)", n - 1),
        };
        return Some(format!("{at}: expected {}, got {}{more}", show(e), show(a)));
    }
    let (ne, na) = (expected.items.len(), actual.items.len());
    (ne != na).then(|| format!("expected {ne} tokens, got {na} (the same up to the shorter)"))
}

// ---------------------------------------------------------------------------------------
// Running the cases.

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// What a case produced: (file name, text), standard output first.
fn run(case: &Case, out: &Path) -> Vec<(String, String)> {
    let mut args: Vec<&str> = case.args.split_whitespace().collect();
    let out_str = out.to_str().unwrap();
    if args[0] == "simulate" {
        args.extend(["--out", out_str]);
    }
    let mut child = Command::new(env!("CARGO_BIN_EXE_twbr"))
        .args(&args)
        .current_dir(workspace_root())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run twbr");
    let mut stdin = child.stdin.take().unwrap();
    std::io::Write::write_all(&mut stdin, case.stdin.as_bytes()).unwrap();
    drop(stdin);
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success(),
        "case {}: twbr {args:?} failed: {stderr}",
        case.name
    );
    let stdout = String::from_utf8(o.stdout).unwrap().replace(out_str, "OUT");
    let stdout_name = match case.format {
        Format::Json => "stdout.json",
        Format::Text => "stdout.txt",
    };
    let mut files = vec![(stdout_name.to_string(), stdout)];
    let mut csvs: Vec<_> = fs::read_dir(out)
        .map(|d| {
            d.map(|e| e.unwrap().file_name().into_string().unwrap())
                .collect()
        })
        .unwrap_or_else(|_| Vec::new());
    csvs.retain(|n| n.ends_with(".csv"));
    csvs.sort();
    for name in csvs {
        let text = fs::read_to_string(out.join(&name)).unwrap();
        files.push((name, text));
    }
    files
}

fn tokens(name: &str, format: Format, text: &str) -> Result<Tokens, String> {
    match (name.ends_with(".csv"), format) {
        (true, _) => Ok(csv_tokens(text)),
        (false, Format::Json) => json_tokens(text),
        (false, Format::Text) => Ok(text_tokens(text)),
    }
}

/// Checks one produced file against its golden file; `Err` names the case and the place.
fn check(case: &Case, name: &str, text: &str) -> Result<(), String> {
    let path = golden_dir().join(case.name).join(name);
    let at = format!("case {}, {name}", case.name);
    let golden = fs::read_to_string(&path)
        .map_err(|e| format!("{at}: no golden file {} ({e}); bless", path.display()))?;
    let expected = tokens(name, case.format, &golden).map_err(|e| format!("{at}: golden {e}"))?;
    let actual = tokens(name, case.format, text).map_err(|e| format!("{at}: {e}"))?;
    compare(&expected, &actual).map_or(Ok(()), |d| Err(format!("{at}: {d}")))
}

/// A golden file must be worth comparing: not empty, and numbers where numbers are printed.
fn assert_substantial(case: &Case, name: &str, text: &str) {
    assert!(
        !text.trim().is_empty(),
        "case {}: {name} is empty",
        case.name
    );
    if name.ends_with(".csv") || matches!(case.format, Format::Json) {
        let t = tokens(name, case.format, text).unwrap();
        assert!(
            t.count_numbers() > 0,
            "case {}: {name} has no numbers",
            case.name
        );
    }
}

#[test]
fn cli_output_matches_the_golden_files() {
    let bless = blessing();
    let mut failures = Vec::new();
    for case in CASES {
        let out = tempfile::tempdir().unwrap();
        let files = run(case, out.path());
        let dir = golden_dir().join(case.name);
        if bless {
            let _ = fs::remove_dir_all(&dir);
            fs::create_dir_all(&dir).unwrap();
        }
        let mut golden: BTreeSet<String> = fs::read_dir(&dir)
            .map(|d| {
                d.map(|e| e.unwrap().file_name().into_string().unwrap())
                    .collect()
            })
            .unwrap_or_default();
        for (name, text) in &files {
            assert_substantial(case, name, text);
            if bless {
                fs::write(dir.join(name), text).unwrap();
            } else if let Err(e) = check(case, name, text) {
                failures.push(e);
            }
            golden.remove(name);
        }
        for name in golden {
            failures.push(format!("case {}: golden {name} was not written", case.name));
        }
    }
    let cases: BTreeSet<&str> = CASES.iter().map(|c| c.name).collect();
    for entry in fs::read_dir(golden_dir()).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        if !cases.contains(name.as_str()) {
            if bless {
                fs::remove_dir_all(golden_dir().join(&name)).unwrap();
            } else {
                failures.push(format!("golden/{name} belongs to no case"));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} difference(s) from the golden files (TWBR_BLESS=1 rewrites them):\n{}",
        failures.len(),
        failures.join("\n")
    );
}

// ---------------------------------------------------------------------------------------
// The comparison itself, so that a golden test that cannot fail is ruled out.

fn json_agrees(expected: &str, actual: &str) -> Option<String> {
    compare(
        &json_tokens(expected).unwrap(),
        &json_tokens(actual).unwrap(),
    )
}

#[test]
fn round_off_passes_and_a_changed_number_fails() {
    let golden = r#"{"a":[[24.5,1e-18],[-3.0,0.0]],"residual":5e-16,"n":"x"}"#;
    // Round-off: relative 1e-13, noise in an entry that is zero by structure, a residual.
    let noisy =
        r#"{"a":[[24.500000000000004,-2e-17],[-3.0000000000001,1e-16]],"residual":2e-13,"n":"x"}"#;
    assert_eq!(json_agrees(golden, noisy), None);
    let changed = r#"{"a":[[24.5,1e-18],[-3.0001,0.0]],"residual":5e-16,"n":"x"}"#;
    let d = json_agrees(golden, changed).expect("a changed number must be detected");
    assert!(d.contains("record 1.a[1][0]") && d.contains("-3e0") && d.contains("-3.0001e0"));
    let renamed = r#"{"a":[[24.5,1e-18],[-3.0,0.0]],"residual":5e-16,"n":"y"}"#;
    assert!(json_agrees(golden, renamed).unwrap().contains("record 1.n"));
    let large_residual = r#"{"a":[[24.5,1e-18],[-3.0,0.0]],"residual":1e-6,"n":"x"}"#;
    assert!(json_agrees(golden, large_residual).is_some());
    let shorter = r#"{"a":[[24.5,1e-18]],"residual":5e-16,"n":"x"}"#;
    assert!(json_agrees(golden, shorter).is_some());

    let csv = "t,x,energy\n0.0,0.0,70.0\n0.1,1e-3,70.5\n";
    let csv_noisy = "t,x,energy\n0.0,1e-20,70.00000000000001\n0.1,0.001,70.5\n";
    assert_eq!(compare(&csv_tokens(csv), &csv_tokens(csv_noisy)), None);
    let csv_changed = "t,x,energy\n0.0,0.0,70.0\n0.1,1.0001e-3,70.5\n";
    let d = compare(&csv_tokens(csv), &csv_tokens(csv_changed)).unwrap();
    assert!(d.starts_with("line 3, column x:"), "{d}");
}

fn blessing() -> bool {
    std::env::var_os("TWBR_BLESS").is_some_and(|v| v == "1")
}

/// One number of a committed golden file, changed in its seventh digit, is detected.
/// (Not while blessing: the files are being rewritten.)
#[test]
fn a_perturbed_golden_file_is_detected() {
    if blessing() {
        return;
    }
    let path = golden_dir().join("linearize_flexible_twbr/stdout.json");
    let text = fs::read_to_string(&path).expect("the golden files are committed");
    let mut v: Value = serde_json::from_str(&text).unwrap();
    let entry = &mut v["a"][7][3];
    let x = entry.as_f64().expect("A[7][3] is a number");
    assert!(x.abs() > 1.0, "A[7][3] = {x} is not a strong entry");
    *entry = Value::from(x * (1.0 + 1e-7));
    let d = json_agrees(&text, &v.to_string()).expect("perturbation must be detected");
    assert!(d.contains("a[7][3]"), "{d}");

    let path = golden_dir().join("simulate_fall/fall.csv");
    let text = fs::read_to_string(&path).expect("the golden files are committed");
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut fields: Vec<String> = lines[20].split(',').map(String::from).collect();
    let x: f64 = fields[4].parse().unwrap();
    fields[4] = (x * (1.0 + 1e-7)).to_string();
    lines[20] = fields.join(",");
    let d = compare(&csv_tokens(&text), &csv_tokens(&lines.join("\n"))).unwrap();
    assert!(d.starts_with("line 21, column theta_b1:"), "{d}");
}
