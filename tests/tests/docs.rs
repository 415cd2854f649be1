//! The documentation holds together: every relative link in README.md, ARCHITECTURE.md and
//! docs/**/*.md resolves to a file of the repository (and a `#anchor` to a heading of the
//! target, as GitHub makes anchors from headings), and no such file names a development
//! branch, a load average, a timestamp, a footnote mark or a superseded pipeline: history
//! lives in git, not in the docs.
//!
//! `TWBR_DOCS_ROOT=DIR` checks another checkout instead of this one.

use std::collections::{BTreeSet, HashMap};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    match std::env::var_os("TWBR_DOCS_ROOT") {
        Some(dir) => PathBuf::from(dir),
        None => Path::new(env!("CARGO_MANIFEST_DIR"))
            .parent()
            .unwrap()
            .to_path_buf(),
    }
}

/// README.md, ARCHITECTURE.md and every Markdown file under docs/.
fn documents(root: &Path) -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "md") {
                out.push(p);
            }
        }
    }
    let mut out = vec![root.join("README.md"), root.join("ARCHITECTURE.md")];
    walk(&root.join("docs"), &mut out);
    out.retain(|p| p.exists());
    out.sort();
    out
}

/// The lines of a Markdown text outside fenced code blocks, with their numbers (1-based).
fn prose(text: &str) -> Vec<(usize, &str)> {
    let mut fenced = false;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if !fenced {
            out.push((i + 1, line));
        }
    }
    out
}

/// A line without its inline code spans (`…`, ``…``).
fn without_code(line: &str) -> String {
    let mut out = String::new();
    let mut rest = line;
    while let Some(start) = rest.find('`') {
        out.push_str(&rest[..start]);
        let ticks = rest[start..].chars().take_while(|&c| c == '`').count();
        let fence = "`".repeat(ticks);
        let after = &rest[start + ticks..];
        match after.find(&fence) {
            Some(end) => rest = &after[end + ticks..],
            None => {
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

/// The targets of the inline links and images `[text](target)` of a line, and of a
/// reference definition `[label]: target`.
fn link_targets(line: &str) -> Vec<String> {
    let line = without_code(line);
    let mut out = Vec::new();
    let mut rest = line.as_str();
    while let Some(i) = rest.find("](") {
        let after = &rest[i + 2..];
        let mut depth = 0usize;
        let mut end = after.len();
        for (j, c) in after.char_indices() {
            match c {
                '(' => depth += 1,
                ')' if depth == 0 => {
                    end = j;
                    break;
                }
                ')' => depth -= 1,
                _ => {}
            }
        }
        let target = after[..end].split_whitespace().next().unwrap_or("");
        let target = target.trim_start_matches('<').trim_end_matches('>');
        out.push(target.to_string());
        rest = &after[end.min(after.len())..];
    }
    // A reference definition is the whole line: `[label]: target` and at most a title.
    let t = line.trim();
    if let (true, Some(close)) = (t.starts_with('['), t.find("]: ")) {
        let mut words = t[close + 3..].split_whitespace();
        if let Some(target) = words.next() {
            let title = words.next();
            if title.is_none_or(|w| w.starts_with(['"', '\'', '('])) {
                out.push(target.to_string());
            }
        }
    }
    out
}

/// GitHub's anchor of a heading: lowercase; letters, digits, `_` and `-` kept, spaces
/// become `-`, everything else is dropped.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '_' || c == '-' => Some(c),
            _ => None,
        })
        .collect()
}

/// The anchors of a Markdown text's headings, with GitHub's `-1`, `-2` … for repeats.
fn anchors(text: &str) -> BTreeSet<String> {
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut out = BTreeSet::new();
    for (_, line) in prose(text) {
        let hashes = line.chars().take_while(|&c| c == '#').count();
        if hashes == 0 || hashes > 6 || !line[hashes..].starts_with(' ') {
            continue;
        }
        let base = slug(&line[hashes..]);
        let n = seen.entry(base.clone()).or_insert(0);
        out.insert(if *n == 0 {
            base.clone()
        } else {
            format!("{base}-{n}")
        });
        *n += 1;
    }
    out
}

/// What a link of `doc` to `target` fails on, if anything.
fn broken(root: &Path, doc: &Path, target: &str) -> Option<String> {
    if target.is_empty() {
        return Some("empty link".into());
    }
    if ["http://", "https://", "mailto:"]
        .iter()
        .any(|p| target.starts_with(p))
    {
        return None;
    }
    let (path, anchor) = match target.split_once('#') {
        Some((p, a)) => (p, Some(a)),
        None => (target, None),
    };
    let file = if path.is_empty() {
        doc.to_path_buf()
    } else if let Some(abs) = path.strip_prefix('/') {
        root.join(abs)
    } else {
        doc.parent().unwrap().join(path)
    };
    if !file.exists() {
        return Some(format!("{path} does not exist"));
    }
    if let Some(anchor) = anchor {
        if file.extension().is_some_and(|x| x == "md") {
            let text = std::fs::read_to_string(&file).unwrap();
            if !anchors(&text).contains(anchor) {
                return Some(format!("{} has no heading #{anchor}", file.display()));
            }
        }
    }
    None
}

#[test]
fn every_relative_link_resolves() {
    let root = root();
    let docs = documents(&root);
    assert!(docs.len() >= 3, "no documents under {}", root.display());
    let mut failures = Vec::new();
    let mut links = 0;
    for doc in &docs {
        let text = std::fs::read_to_string(doc).unwrap();
        for (n, line) in prose(&text) {
            for target in link_targets(line) {
                links += 1;
                if let Some(why) = broken(&root, doc, &target) {
                    let rel = doc.strip_prefix(&root).unwrap_or(doc);
                    failures.push(format!("{}:{n}: ({target}): {why}", rel.display()));
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {links} links do not resolve:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// Words that name history rather than the project: each rule says what it catches.
type Rule = (&'static str, fn(&str) -> bool);

fn word_at(line: &str, i: usize, len: usize) -> bool {
    let before = line[..i].chars().next_back();
    let after = line[i + len..].chars().next();
    !before.is_some_and(char::is_alphanumeric) && !after.is_some_and(char::is_alphanumeric)
}

/// Whether `line` (lowercased by the caller) contains `word` as a whole word.
fn has_word(line: &str, word: &str) -> bool {
    line.match_indices(word)
        .any(|(i, w)| word_at(line, i, w.len()))
}

/// `HH:MM` (optionally `:SS`), a time of day.
fn has_time_of_day(line: &str) -> bool {
    let b = line.as_bytes();
    (0..b.len().saturating_sub(4)).any(|i| {
        b[i].is_ascii_digit()
            && b[i + 1].is_ascii_digit()
            && b[i + 2] == b':'
            && b[i + 3].is_ascii_digit()
            && b[i + 4].is_ascii_digit()
            && (i == 0 || !b[i - 1].is_ascii_digit() && b[i - 1] != b':')
            && b.get(i + 5).is_none_or(|c| !c.is_ascii_digit())
    })
}

/// `YYYY-MM-DD`, a date.
fn has_date(line: &str) -> bool {
    let b = line.as_bytes();
    let d = |i: usize| b.get(i).is_some_and(u8::is_ascii_digit);
    (0..b.len()).any(|i| {
        (i == 0 || !b[i - 1].is_ascii_digit())
            && (0..4).all(|k| d(i + k))
            && b.get(i + 4) == Some(&b'-')
            && d(i + 5)
            && d(i + 6)
            && b.get(i + 7) == Some(&b'-')
            && d(i + 8)
            && d(i + 9)
            && !d(i + 10)
    })
}

/// "load 15", "load below 1", "load ≈ 13", "load average".
fn has_load(line: &str) -> bool {
    line.match_indices("load").any(|(i, _)| {
        if !word_at(line, i, 4) {
            return false;
        }
        let rest = line[i + 4..].trim_start();
        rest.starts_with("average")
            || rest.starts_with("below")
            || rest.starts_with('≈')
            || rest.starts_with('<')
            || rest.chars().next().is_some_and(|c| c.is_ascii_digit())
    })
}

const RULES: &[Rule] = &[
    ("a branch", |l| {
        has_word(l, "branch") || has_word(l, "branches") || l.contains("merged tree")
    }),
    ("the merge", |l| {
        [
            "before the merge",
            "after the merge",
            "since the merge",
            "not merged yet",
        ]
        .iter()
        .any(|w| l.contains(w))
    }),
    ("a load average", has_load),
    ("a timestamp", |l| {
        has_word(l, "utc") || has_time_of_day(l) || has_date(l)
    }),
    ("a footnote mark", |l| l.contains('†') || l.contains('‡')),
    ("a superseded pipeline", |l| {
        l.contains("trigsimp") || l.contains("shortening bypassed")
    }),
];

/// The rules a line breaks.
fn offences(line: &str) -> Vec<&'static str> {
    let l = line.to_lowercase();
    RULES
        .iter()
        .filter(|(_, f)| f(&l))
        .map(|(what, _)| *what)
        .collect()
}

#[test]
fn no_document_names_history() {
    let root = root();
    let mut failures = Vec::new();
    for doc in documents(&root) {
        let text = std::fs::read_to_string(&doc).unwrap();
        for (i, line) in text.lines().enumerate() {
            for what in offences(line) {
                let rel = doc.strip_prefix(&root).unwrap_or(&doc);
                failures.push(format!("{}:{}: names {what}: {line}", rel.display(), i + 1));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} lines name history (it lives in git, not in the docs):\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn the_rules_catch_what_they_are_for() {
    for (line, what) in [
        (
            "(These were measured on the regen branch with the two robot models",
            "a branch",
        ),
        (
            "Measured again on the merged tree, all nine models",
            "a branch",
        ),
        (
            "The operation counts below are those of the committed IR after the merge.",
            "the merge",
        ),
        (
            "its load average is given with each set of figures",
            "a load average",
        ),
        (
            "| 18.8 s (load 1.1) | 0.65 s (load †); 1.3 s (load 15–16) |",
            "a load average",
        ),
        ("one run, load below 1, 2-core machine", "a load average"),
        ("† measured at 16:37 UTC, load not recorded", "a timestamp"),
        ("rustc 1.89.0 (29483883e 2025-08-04)", "a timestamp"),
        ("‡ at 16:41, load ≈ 13.", "a footnote mark"),
        (
            "when twbr still shortened with sympy's `trigsimp`",
            "a superseded pipeline",
        ),
    ] {
        assert!(
            offences(line).contains(&what),
            "{what} not caught in {line:?}"
        );
    }
    for line in [
        "The derivation loads the model file; a branchless kernel of 12:5 ratio",
        "`regen` reads the IR in 0.28 s; the payload of 3 bodies; 1e-12 at t = 0.5",
        "the loader refuses a model file that imports another one",
    ] {
        assert!(offences(line).is_empty(), "{line:?}: {:?}", offences(line));
    }
}

#[test]
fn links_and_anchors_are_read_as_github_does() {
    assert_eq!(
        slug(" Regenerating: what is derived again, `--force`, `--check`"),
        "regenerating-what-is-derived-again---force---check"
    );
    assert_eq!(
        slug("Yaw under τr > τl: (17) as printed vs rolling at (4)–(5)"),
        "yaw-under-τr--τl-17-as-printed-vs-rolling-at-45"
    );
    assert_eq!(
        slug("A trunk of N elastic segments: `segmented_twbr_n{N}`"),
        "a-trunk-of-n-elastic-segments-segmented_twbr_nn"
    );
    let a = anchors("# A\n```\n# not a heading\n```\n## A\n#nope\n");
    assert_eq!(a, BTreeSet::from(["a".to_string(), "a-1".to_string()]));
    assert_eq!(
        link_targets("see [x](docs/a.md#b), ![f](figures/f.png \"t\") and `[c](d)`"),
        ["docs/a.md#b", "figures/f.png"]
    );
    assert_eq!(link_targets("[ref]: ../x.md"), ["../x.md"]);
    assert!(link_targets("[θb1, θb2]: K rows").is_empty());
}
