//! `twbr eval` and `twbr models` end to end: the JSON contract, batches, and one-line
//! errors with exit code 2.

use serde_json::Value;
use std::io::Write;
use std::process::{Command, Output, Stdio};

fn twbr(args: &[&str], stdin: Option<&str>) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_twbr"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    if let Some(s) = stdin {
        child.stdin.take().unwrap().write_all(s.as_bytes()).unwrap();
    }
    drop(child.stdin.take());
    child.wait_with_output().unwrap()
}

fn json(o: &Output) -> Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

const Q: &str = "0.1,-0.2,0.3,0.4,-0.5,0.6,0.7";
const QR: &str = "0.5,-0.4,0.3,0.2";

#[test]
fn eval_prints_m_f_se_equal_to_the_library() {
    let v = json(&twbr(&["eval", "--q", Q, "--qr-dot", QR], None));
    let m = twbr_model::model("flexible_twbr").unwrap();
    let q = [0.1, -0.2, 0.3, 0.4, -0.5, 0.6, 0.7];
    let qr = [0.5, -0.4, 0.3, 0.2];
    let p = m.info().default_params();
    let mm = m.mass_matrix(&q, &p).unwrap();
    let f = m.forces(&q, &qr, &p).unwrap();
    let se = m.input_matrix(&q, &p).unwrap();
    assert_eq!(v["m"].as_array().unwrap().len(), 4);
    for i in 0..4 {
        for j in 0..4 {
            assert_eq!(v["m"][i][j].as_f64().unwrap(), mm[(i, j)]);
        }
        assert_eq!(v["f"][i].as_f64().unwrap(), f[i]);
        assert_eq!(v["se"][i].as_array().unwrap().len(), 2);
        for j in 0..2 {
            assert_eq!(v["se"][i][j].as_f64().unwrap(), se[(i, j)]);
        }
    }
}

#[test]
fn params_file_and_set_override_defaults_in_order() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("p.json");
    std::fs::write(&file, r#"{"k": 40, "m_b2": 7.5}"#).unwrap();
    let f = file.to_str().unwrap();
    let a = json(&twbr(
        &[
            "eval", "--params", f, "--set", "k=30", "--q", Q, "--qr-dot", QR,
        ],
        None,
    ));
    let b = json(&twbr(
        &[
            "eval", "--set", "m_b2=7.5", "--set", "k=30", "--q", Q, "--qr-dot", QR,
        ],
        None,
    ));
    assert_eq!(a, b);
    let c = json(&twbr(&["eval", "--q", Q, "--qr-dot", QR], None));
    assert_ne!(a, c);
}

#[test]
fn batch_gives_one_line_per_input_in_order_with_partial_params() {
    let input = format!(
        "{{\"q\": [{Q}], \"qr_dot\": [{QR}]}}\n{{\"q\": [{Q}], \"qr_dot\": [{QR}], \"params\": {{\"k\": 30}}}}\n"
    );
    let o = twbr(&["eval", "--batch"], Some(&input));
    assert!(o.status.success());
    let lines: Vec<Value> = String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 2);
    assert_eq!(
        lines[0],
        json(&twbr(&["eval", "--q", Q, "--qr-dot", QR], None))
    );
    assert_eq!(
        lines[1],
        json(&twbr(
            &["eval", "--set", "k=30", "--q", Q, "--qr-dot", QR],
            None
        ))
    );
}

#[test]
fn rigid_model_is_selectable() {
    let v = json(&twbr(
        &[
            "eval",
            "--model",
            "rigid_twbr",
            "--q",
            "0,0,0,0.1,0,0",
            "--qr-dot",
            "0,0,0",
        ],
        None,
    ));
    assert_eq!(v["m"].as_array().unwrap().len(), 3);
    let list = json(&twbr(&["models", "--json"], None));
    let names: Vec<&str> = list
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    // Every generated model, in the order of twbr_model::MODELS, the two robots among them.
    let generated: Vec<&str> = twbr_model::MODELS.iter().map(|m| m.info().name).collect();
    assert_eq!(names, generated);
    assert!(names.contains(&"flexible_twbr") && names.contains(&"rigid_twbr"));
}

/// Each bad input: exit code 2, exactly one line on stderr naming the problem, no stdout.
#[test]
fn bad_inputs_get_one_line_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let bad_json = dir.path().join("bad.json");
    std::fs::write(&bad_json, "{\"k\": ").unwrap();
    let not_obj = dir.path().join("list.json");
    std::fs::write(&not_obj, "[1, 2]").unwrap();
    let bj = bad_json.to_str().unwrap();
    let no = not_obj.to_str().unwrap();
    let cases: Vec<(Vec<&str>, Option<String>, &str)> = vec![
        (vec!["eval", "--bogus"], None, "--bogus"),
        (
            vec!["eval", "--q", "1,2", "--qr-dot", QR],
            None,
            "--q needs 7",
        ),
        (
            vec!["eval", "--q", Q, "--qr-dot", "1,2,3"],
            None,
            "--qr-dot needs 4",
        ),
        (
            vec!["eval", "--q", "0,0,0,x,0,0,0", "--qr-dot", QR],
            None,
            "not a number",
        ),
        (
            vec!["eval", "--q", "0,0,0,inf,0,0,0", "--qr-dot", QR],
            None,
            "not a finite number",
        ),
        (
            vec!["eval", "--q", Q, "--qr-dot", QR, "--set", "bogus=1"],
            None,
            "valid names: m_b1",
        ),
        (
            vec!["eval", "--q", Q, "--qr-dot", QR, "--set", "k"],
            None,
            "NAME=VALUE",
        ),
        (
            vec!["eval", "--q", Q, "--qr-dot", QR, "--set", "m_b1=0"],
            None,
            "must be positive",
        ),
        (
            vec!["eval", "--q", Q, "--qr-dot", QR, "--set", "r_w=-0.1"],
            None,
            "must be positive",
        ),
        (
            vec![
                "eval",
                "--q",
                Q,
                "--qr-dot",
                QR,
                "--params",
                "/nonexistent.json",
            ],
            None,
            "cannot read",
        ),
        (
            vec!["eval", "--q", Q, "--qr-dot", QR, "--params", bj],
            None,
            "not valid JSON",
        ),
        (
            vec!["eval", "--q", Q, "--qr-dot", QR, "--params", no],
            None,
            "JSON object",
        ),
        (
            vec!["eval", "--model", "nope", "--q", Q, "--qr-dot", QR],
            None,
            "known models",
        ),
        (vec!["eval", "--qr-dot", QR], None, "--q is required"),
        (
            vec!["eval", "--batch"],
            Some("{\"q\": [1]}\n".to_string()),
            "stdin line 1: q needs 7",
        ),
        (
            vec!["eval", "--batch"],
            Some(format!("{{\"q\": [{Q}], \"qr_dot\": [{QR}]}}\nnot json\n")),
            "stdin line 2: not valid JSON",
        ),
        (
            vec!["eval", "--batch"],
            Some(format!("{{\"q\": [{Q}], \"qr_dot\": [{QR}], \"x\": 1}}\n")),
            "unknown field 'x'",
        ),
        (
            vec!["eval", "--batch"],
            Some(format!(
                "{{\"q\": [{Q}], \"qr_dot\": [{QR}], \"params\": {{\"g\": \"a\"}}}}\n"
            )),
            "must be a number",
        ),
        (
            vec![
                "eval",
                "--model",
                "rigid_twbr",
                "--source",
                "paper",
                "--q",
                "0,0,0,0,0,0",
                "--qr-dot",
                "0,0,0",
            ],
            None,
            "transcription of model flexible_twbr",
        ),
    ];
    for (args, stdin, needle) in cases {
        let o = twbr(&args, stdin.as_deref());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(
            err.trim_end().lines().count(),
            1,
            "{args:?}: more than one line: {err}"
        );
        assert!(err.contains(needle), "{args:?}: '{err}' lacks '{needle}'");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(o.stdout.is_empty(), "{args:?}: partial output on stdout");
    }
}

/// A result that overflows is an error naming the output and entry (exit 1),
/// with nothing on stdout — never a `null` taken for data.
#[test]
fn non_finite_results_are_errors_naming_the_entry() {
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["eval", "--q", Q, "--qr-dot", "0.5,-0.4,1e200,0.2"],
            "f[0] = inf is not finite",
        ),
        (
            vec![
                "eval",
                "--q",
                Q,
                "--qr-dot",
                QR,
                "--set",
                "m_b1=1e308",
                "--set",
                "m_b2=1e308",
            ],
            "m[0][0] = inf is not finite",
        ),
        (
            vec![
                "eval",
                "--source",
                "paper",
                "--q",
                Q,
                "--qr-dot",
                "0.5,-0.4,1e200,0.2",
            ],
            "f[0] = inf is not finite",
        ),
        (
            vec![
                "eval",
                "--model",
                "rigid_twbr",
                "--q",
                "0,0,0,0.1,0,0",
                "--qr-dot",
                "0,0,0",
                "--set",
                "m_b=1e308",
                "--set",
                "h_b=1e10",
            ],
            "is not finite",
        ),
    ];
    for (args, needle) in cases {
        let o = twbr(&args, None);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.starts_with("twbr: ") && err.contains(needle),
            "{args:?}: {err}"
        );
        assert!(o.stdout.is_empty(), "{args:?}: printed {:?}", o.stdout);
    }
    // In a batch: the line number, and nothing at all on stdout.
    let good = format!("{{\"q\": [{Q}], \"qr_dot\": [{QR}]}}\n");
    let bad = format!(
        "{{\"q\": [{Q}], \"qr_dot\": [{QR}], \"params\": {{\"m_b1\": 1e308, \"m_b2\": 1e308}}}}\n"
    );
    let o = twbr(
        &["eval", "--batch"],
        Some(&format!("{good}{good}{bad}{good}")),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(
        err.trim(),
        "twbr: stdin line 3: m[0][0] = inf is not finite"
    );
    assert!(o.stdout.is_empty());
}

#[test]
fn models_lists_one_model_with_model() {
    let list = json(&twbr(&["models", "--json", "--model", "rigid_twbr"], None));
    let names: Vec<&str> = list
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["rigid_twbr"]);
    let o = twbr(&["models", "--model", "rigid_twbr"], None);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.starts_with("rigid_twbr — ") && !text.contains("flexible_twbr"));
    let o = twbr(&["models", "--model", "segway"], None);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown model 'segway'"));
}

/// Every number of a JSON value, in order (nulls skipped).
fn numbers(v: &Value, out: &mut Vec<f64>) {
    match v {
        Value::Number(n) => out.push(n.as_f64().unwrap()),
        Value::Array(a) => a.iter().for_each(|x| numbers(x, out)),
        Value::Object(o) => o.values().for_each(|x| numbers(x, out)),
        _ => {}
    }
}

#[test]
fn eval_in_single_precision_is_within_1e_4_of_double() {
    // Ordinary states of two models: each entry within 1e-4 of the output's scale, and
    // not bit-equal (the f32 code ran).
    let cases = [
        ("flexible_twbr", Q, QR),
        ("rigid_twbr", "0.2,-0.1,0.5,-0.3,0.4,0.1", "0.3,-0.6,0.8"),
        ("double_pendulum", "0.7,-1.2", "0.4,2.0"),
    ];
    for (model, q, qr) in cases {
        let args = ["eval", "--model", model, "--q", q, "--qr-dot", qr];
        let double = json(&twbr(&args, None));
        let single = json(&twbr(&[&args[..], &["--precision", "f32"]].concat(), None));
        for key in ["m", "f", "se"] {
            let (mut a, mut b) = (Vec::new(), Vec::new());
            numbers(&double[key], &mut a);
            numbers(&single[key], &mut b);
            assert_eq!(a.len(), b.len(), "{model} {key}");
            let scale = a.iter().fold(1e-300f64, |s, x| s.max(x.abs()));
            for (x, y) in a.iter().zip(&b) {
                assert!(
                    (x - y).abs() <= 1e-4 * scale,
                    "{model} {key}: {x} against {y}"
                );
            }
            if key != "se" {
                assert_ne!(a, b, "{model} {key}: f32 gave the f64 bits");
            }
        }
    }
    let o = twbr(
        &[
            "eval",
            "--source",
            "paper",
            "--q",
            Q,
            "--qr-dot",
            QR,
            "--precision",
            "f32",
        ],
        None,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--precision f32"));
}
