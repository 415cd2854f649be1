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
