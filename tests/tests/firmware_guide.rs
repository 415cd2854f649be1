//! The walk-through "From design to firmware" of docs/control.md, run command by command:
//! `twbr …` with the built binary, `cargo xtask firmware` with the built xtask, `gcc …` and
//! the program it builds, all in a scratch folder that links the repository's `crates/`.
//! A ```` ```text ```` block after a command shows lines its output must contain (`…`
//! stands for lines left out). The gain header the walk-through writes is also checked
//! against the JSON of the same command.

mod binary;
mod doc_commands;

use doc_commands::{blocks, steps, words, Step};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const SECTION: &str = "\n## From design to firmware\n";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// The walk-through: from its heading to the next heading of the same level.
fn walkthrough() -> String {
    let doc = std::fs::read_to_string(root().join("docs/control.md")).unwrap();
    let start = doc
        .find(SECTION)
        .expect("docs/control.md has a section \"## From design to firmware\"");
    let rest = &doc[start + SECTION.len()..];
    let end = rest.find("\n## ").unwrap_or(rest.len());
    rest[..end].to_string()
}

fn run(step: &Step, scratch: &Path) -> Output {
    let w = words(&step.line);
    let mut cmd = match (w[0].as_str(), w.get(1).map(String::as_str)) {
        ("twbr", _) => Command::new(binary::twbr()),
        ("cargo", Some("xtask")) => {
            let mut c = Command::new(binary::path("xtask", "xtask"));
            c.current_dir(root());
            c.args(&w[2..]);
            return c.output().unwrap();
        }
        ("gcc", _) => Command::new("gcc"),
        (program, _) if program.starts_with("./") => Command::new(scratch.join(program)),
        (other, _) => panic!("docs/control.md runs {other:?}, which this test cannot run"),
    };
    cmd.args(&w[1..]).current_dir(scratch);
    cmd.output().unwrap()
}

/// The ```` ```text ```` block that follows each ```` ```sh ```` block's last command, if any.
fn shown_outputs(text: &str) -> Vec<(String, Vec<String>)> {
    let all = blocks(text);
    let mut out = Vec::new();
    for pair in all.windows(2) {
        if pair[0].lang == "sh" && pair[1].lang == "text" {
            let fence = format!("```sh\n{}\n```\n", pair[0].lines.join("\n"));
            let last = steps(&fence).pop().expect("a command before the output");
            out.push((last.line, pair[1].lines.clone()));
        }
    }
    out
}

#[test]
fn every_command_of_the_firmware_walkthrough_runs() {
    let text = walkthrough();
    let steps = steps(&text);
    let kinds: Vec<&str> = steps
        .iter()
        .map(|s| s.line.split(' ').next().unwrap())
        .collect();
    for kind in ["twbr", "cargo", "gcc", "./balance_loop"] {
        assert!(kinds.contains(&kind), "the walk-through runs no {kind}");
    }
    let shown = shown_outputs(&text);
    let scratch = tempfile::tempdir().unwrap();
    std::os::unix::fs::symlink(root().join("crates"), scratch.path().join("crates")).unwrap();
    let mut lqr_json = None;
    for step in &steps {
        let o = run(step, scratch.path());
        let (out, err) = (
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr),
        );
        assert!(
            o.status.success(),
            "{}\nstdout: {out}\nstderr: {err}",
            step.line
        );
        if step.line.contains("--c-header") {
            lqr_json = Some(serde_json::from_str::<serde_json::Value>(&out).unwrap());
        }
        for (line, lines) in shown.iter().filter(|(l, _)| *l == step.line) {
            for want in lines.iter().filter(|l| l.as_str() != "…") {
                assert!(
                    out.lines().any(|l| l == want),
                    "{line}: prints no line {want:?}:\n{out}"
                );
            }
        }
    }
    // The header holds the JSON's gain, operating point and torques, exactly.
    let json = lqr_json.expect("the walk-through writes a gain header");
    let header = std::fs::read_to_string(scratch.path().join("gain.h")).unwrap();
    let array = |name: &str| -> Vec<f64> {
        let start = header
            .find(&format!("twbr_flexible_twbr_gain_{name}["))
            .unwrap_or_else(|| panic!("gain.h declares no {name}"));
        let body = &header[start..];
        let (open, close) = (body.find("= {").unwrap() + 3, body.find("};").unwrap());
        body[open..close]
            .split([',', '{', '}'])
            .map(str::trim)
            .filter(|t| !t.is_empty())
            .map(|t| t.parse().unwrap())
            .collect()
    };
    let numbers = |v: &serde_json::Value| -> Vec<f64> {
        let mut out = Vec::new();
        let mut stack = vec![v];
        while let Some(v) = stack.pop() {
            match v {
                serde_json::Value::Array(a) => stack.extend(a.iter().rev()),
                other => out.push(other.as_f64().unwrap()),
            }
        }
        out
    };
    assert_eq!(array("k"), numbers(&json["k"]));
    assert_eq!(array("u0"), numbers(&json["point"]["u"]));
    let x0: Vec<f64> = numbers(&json["point"]["q"])
        .into_iter()
        .chain(numbers(&json["point"]["qr_dot"]))
        .collect();
    assert_eq!(array("x0"), x0);
}
