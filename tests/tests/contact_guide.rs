//! The worked example of the section "Contact forces" of docs/simulation.md, run command
//! by command with the built `twbr` in a scratch folder: every command exits as the
//! document says (`# exit N: MESSAGE` with exactly that stderr), a ```` ```json ````
//! block is the command's output (numbers to 1e-12 of their size), and each line of a
//! ```` ```text ```` block after a block of commands is a line one of them writes on
//! stderr.

mod binary;
mod doc_commands;

use doc_commands::{blocks, steps, words};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

const SECTION: &str = "\n## Contact forces\n";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

fn section() -> String {
    let doc = std::fs::read_to_string(root().join("docs/simulation.md")).unwrap();
    let start = doc
        .find(SECTION)
        .expect("docs/simulation.md has a section \"## Contact forces\"");
    let rest = &doc[start + SECTION.len()..];
    let end = rest.find("\n## ").unwrap_or(rest.len());
    rest[..end].to_string()
}

fn same_json(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            (x - y).abs() <= 1e-12 * x.abs().max(y.abs()).max(1.0)
        }
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(a, b)| same_json(a, b))
        }
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len()
                && x.iter()
                    .all(|(k, v)| y.get(k).is_some_and(|w| same_json(v, w)))
        }
        _ => a == b,
    }
}

#[test]
fn the_contact_forces_example_runs_as_documented() {
    let text = section();
    let steps = steps(&text);
    assert!(steps.len() >= 4, "only {} commands", steps.len());
    let scratch = tempfile::tempdir().unwrap();
    let mut stderr_lines = Vec::new();
    for step in &steps {
        let w = words(&step.line);
        assert_eq!(w[0], "twbr", "the section runs only twbr: {}", step.line);
        let o = Command::new(binary::twbr())
            .args(&w[1..])
            .current_dir(scratch.path())
            .output()
            .unwrap();
        let (out, err) = (
            String::from_utf8_lossy(&o.stdout).to_string(),
            String::from_utf8_lossy(&o.stderr).to_string(),
        );
        assert_eq!(
            o.status.code(),
            Some(step.exit),
            "{}\nstdout: {out}\nstderr: {err}",
            step.line
        );
        if let Some(want) = &step.stderr {
            assert_eq!(err.trim_end(), want, "{}", step.line);
        }
        if let Some(want) = &step.stdout {
            let (got, want): (Value, Value) = (
                serde_json::from_str(&out).unwrap(),
                serde_json::from_str(want).unwrap(),
            );
            assert!(same_json(&got, &want), "{}:\n{got}\n{want}", step.line);
        }
        stderr_lines.extend(err.lines().map(str::to_string));
    }
    let shown: Vec<String> = blocks(&text)
        .windows(2)
        .filter(|p| p[0].lang == "sh" && p[1].lang == "text")
        .flat_map(|p| p[1].lines.clone())
        .collect();
    assert!(!shown.is_empty(), "the section shows no warning");
    for line in shown {
        assert!(
            stderr_lines.contains(&line),
            "no command writes {line:?}:\n{}",
            stderr_lines.join("\n")
        );
    }
    for figure in ["yaw-contact.svg", "yaw-contact.png"] {
        let path = scratch.path().join("out/contact").join(figure);
        assert!(path.exists(), "--mu writes no {figure}");
    }
    let csv = std::fs::read_to_string(scratch.path().join("out/contact/yaw.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for wheel in ["wheel_l", "wheel_r"] {
        for what in ["normal", "longitudinal", "lateral"] {
            assert!(header.contains(&format!("{wheel}_{what}")), "{header}");
        }
    }
}
