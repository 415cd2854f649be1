//! The command lines of a document's fenced ```` ```sh ```` blocks, for the tests that run a
//! guide: a `\` at the end of a line continues the command, `#` lines are comments, a line
//! `# exit N: MESSAGE` after a command says it must exit with N and print exactly MESSAGE
//! on stderr, and a ```` ```json ```` block right after a block of one command is that
//! command's exact output.
#![allow(dead_code)]

/// A fenced block: its language tag and its lines.
pub struct Block {
    pub lang: String,
    pub lines: Vec<String>,
}

pub fn blocks(text: &str) -> Vec<Block> {
    let mut out = Vec::new();
    let mut current: Option<Block> = None;
    for line in text.lines() {
        match (&mut current, line.strip_prefix("```")) {
            (None, Some(lang)) => {
                current = Some(Block {
                    lang: lang.trim().to_string(),
                    lines: Vec::new(),
                })
            }
            (Some(_), Some(_)) => out.push(current.take().unwrap()),
            (Some(b), None) => b.lines.push(line.to_string()),
            (None, None) => {}
        }
    }
    assert!(current.is_none(), "a fenced block is not closed");
    out
}

/// Splits a command line into words: spaces separate, '…' and "…" quote.
pub fn words(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut word = String::new();
    let mut quote: Option<char> = None;
    let mut any = false;
    for c in line.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), c) => word.push(c),
            (None, '\'' | '"') => {
                quote = Some(c);
                any = true;
            }
            (None, ' ') => {
                if any || !word.is_empty() {
                    out.push(std::mem::take(&mut word));
                }
                any = false;
            }
            (None, c) => word.push(c),
        }
    }
    assert!(quote.is_none(), "unclosed quote in {line:?}");
    if any || !word.is_empty() {
        out.push(word);
    }
    out
}

/// One command of the guide with what it must do.
pub struct Step {
    pub line: String,
    pub exit: i32,
    pub stderr: Option<String>,
    pub stdout: Option<String>,
}

pub fn steps(text: &str) -> Vec<Step> {
    let all = blocks(text);
    let mut out: Vec<Step> = Vec::new();
    for (bi, b) in all.iter().enumerate() {
        if b.lang != "sh" {
            continue;
        }
        let first = out.len();
        let mut pending = String::new();
        for line in &b.lines {
            let t = line.trim();
            if let Some(rest) = t.strip_prefix("# exit ") {
                let (code, msg) = rest.split_once(": ").expect("# exit N: MESSAGE");
                let step = out.last_mut().expect("# exit after a command");
                step.exit = code.parse().expect("exit code");
                step.stderr = Some(msg.to_string());
                continue;
            }
            if t.is_empty() || t.starts_with('#') {
                continue;
            }
            if let Some(head) = t.strip_suffix('\\') {
                pending.push_str(head);
                continue;
            }
            pending.push_str(t);
            out.push(Step {
                line: std::mem::take(&mut pending),
                exit: 0,
                stderr: None,
                stdout: None,
            });
        }
        assert!(pending.is_empty(), "a continued line ends the block");
        if let Some(next) = all.get(bi + 1).filter(|n| n.lang == "json") {
            assert_eq!(
                out.len() - first,
                1,
                "a json block must follow a block of exactly one command"
            );
            out.last_mut().unwrap().stdout = Some(next.lines.join("\n") + "\n");
        }
    }
    out
}

/// The text of the section of `doc` (a path under the repository root) that starts with the
/// heading line `heading` (e.g. `"## Contact forces"`), up to the next `## ` heading.
pub fn section(doc: &str, heading: &str) -> String {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap();
    let text = std::fs::read_to_string(root.join(doc)).unwrap();
    let marker = format!("\n{heading}\n");
    let start = text
        .find(&marker)
        .unwrap_or_else(|| panic!("{doc} has no section {heading:?}"));
    let rest = &text[start + marker.len()..];
    let end = rest.find("\n## ").unwrap_or(rest.len());
    rest[..end].to_string()
}

/// JSON values equal, numbers to 1e-12 of their size (absolute below 1).
pub fn same_json(a: &serde_json::Value, b: &serde_json::Value) -> bool {
    use serde_json::Value;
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

/// Runs every command of `text` (each must be a `twbr` command) with the binary `twbr` in
/// a fresh scratch folder, checking each exit code, the stderr of an `# exit N: MESSAGE`
/// line and a ```` ```json ```` output (by [`same_json`]). Returns the scratch folder and
/// every line the commands wrote on stderr.
pub fn run_twbr_steps(twbr: &std::path::Path, text: &str) -> (tempfile::TempDir, Vec<String>) {
    let scratch = tempfile::tempdir().unwrap();
    let mut stderr_lines = Vec::new();
    for step in &steps(text) {
        let w = words(&step.line);
        assert_eq!(w[0], "twbr", "the section runs only twbr: {}", step.line);
        let o = std::process::Command::new(twbr)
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
            let (got, want): (serde_json::Value, serde_json::Value) = (
                serde_json::from_str(&out).unwrap(),
                serde_json::from_str(want).unwrap(),
            );
            assert!(same_json(&got, &want), "{}:\n{got}\n{want}", step.line);
        }
        stderr_lines.extend(err.lines().map(str::to_string));
    }
    (scratch, stderr_lines)
}
