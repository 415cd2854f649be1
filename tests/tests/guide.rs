//! `docs/models.md`, the model author's guide, is executed here so that it cannot go stale:
//!
//! - every command line of its ```` ```sh ```` blocks up to "## The paper's model" (the
//!   worked example; the reference part after it runs long tests) is run: `twbr …` against the built
//!   binary (in a scratch directory, so `--out` lands there), the derivation line
//!   (`… python -m twbr_derive …`) with the repository's Python; a line
//!   `# exit N: MESSAGE` after a command says it must exit with N and print exactly
//!   MESSAGE on stderr (otherwise it must succeed); a ```` ```json ```` block right after
//!   a ```` ```sh ```` block of one command is that command's exact output;
//! - the worked example shown in its ```` ```python ```` block is, byte for byte,
//!   `derive/models/double_pendulum.py`, the model file of the repository;
//! - every mistake of its table gives, when made in the example, exactly the message the
//!   table shows.
//!
//! It needs Python (the derivation), so it lives in this crate rather than in twbr-cli.
//! The guide's own model folder, `my-models/`, is a scratch folder holding a copy of the
//! example.

mod binary;
mod doc_commands;

use doc_commands::{blocks, steps, words, Step};

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const EXAMPLE: &str = "derive/models/double_pendulum.py";

/// The folder the guide tells the reader to write the example into.
const MY_MODELS: &str = "my-models";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

fn guide() -> String {
    std::fs::read_to_string(root().join("docs/models.md")).expect("docs/models.md")
}

/// The heading after which docs/models.md describes the repository's models (commands that
/// run long tests or other tools), no longer the worked example.
const REFERENCE_PART: &str = "\n## The paper's model";

/// The guide up to its reference part: the commands this test runs.
fn worked_part(text: &str) -> &str {
    let end = text
        .find(REFERENCE_PART)
        .expect("docs/models.md has a heading \"## The paper's model\"");
    &text[..end]
}

fn python() -> PathBuf {
    match std::env::var_os("TWBR_PYTHON") {
        Some(p) => PathBuf::from(p),
        None => xtask::venv::ensure(&root()).expect("the Python venv"),
    }
}

/// A scratch directory with the repository's `derive` linked in and the example copied
/// to `my-models/` (the derivation names model files relative to its root, so they must
/// really be under it), so the guide's relative paths work and its outputs stay out of
/// the repository.
fn scratch() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::os::unix::fs::symlink(root().join("derive"), dir.path().join("derive")).unwrap();
    let mine = dir.path().join(MY_MODELS);
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::copy(root().join(EXAMPLE), mine.join("double_pendulum.py")).unwrap();
    dir
}

fn run(step: &Step, cwd: &Path) -> Output {
    let mut w = words(&step.line);
    let mut env = Vec::new();
    while let Some((k, v)) = w.first().and_then(|x| x.split_once('=')) {
        env.push((k.to_string(), v.to_string()));
        w.remove(0);
    }
    let mut cmd = match w[0].as_str() {
        "twbr" => Command::new(binary::twbr()),
        "derive/.venv/bin/python" => Command::new(python()),
        other => panic!("docs/models.md runs {other:?}, which this test cannot run"),
    };
    cmd.args(&w[1..]).current_dir(cwd);
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.output().unwrap()
}

#[test]
fn every_command_of_the_guide_runs_as_documented() {
    let text = guide();
    let steps = steps(worked_part(&text));
    assert!(
        steps.len() >= 8,
        "only {} commands in docs/models.md",
        steps.len()
    );
    let dir = scratch();
    for step in &steps {
        let o = run(step, dir.path());
        let (out, err) = (
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr),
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
            assert_eq!(&out, want, "{}: output differs from the guide", step.line);
        }
    }
}

#[test]
fn the_guide_shows_the_example_that_is_generated() {
    let example = std::fs::read_to_string(root().join(EXAMPLE)).unwrap();
    let shown = blocks(&guide())
        .into_iter()
        .filter(|b| b.lang == "python")
        .map(|b| b.lines.join("\n") + "\n")
        .find(|b| b.contains("def build()"))
        .expect("the example's python block");
    assert!(
        shown == example,
        "the guide's example differs from {EXAMPLE}"
    );
}

/// Each mistake: the edit to the example that makes it, and where the guide names it.
const MISTAKES: &[(&str, &str, &str)] = &[
    ("a Rust keyword", "\"c\", \"N*m*s/rad\"", "\"move\", \"N*m*s/rad\""),
    (
        "a missing quasi-velocity",
        "    mdl.quasi_velocity(\"theta_2_dot\", \"rad/s\", \"rate of rod 2\", r\"\\dot\\theta_2\", mdl.dot(th_2))\n",
        "",
    ),
    ("an undeclared symbol", "mdl.gravity(g)", "mdl.gravity(ca.SX.sym(\"gee\"))"),
    (
        "a quasi-velocity not linear in q̇",
        "r\"\\dot\\theta_2\", mdl.dot(th_2))",
        "r\"\\dot\\theta_2\", mdl.dot(th_2) ** 2)",
    ),
    (
        "a body that moves no mass",
        "\"m_2\", \"kg\", 0.5, \"mass of rod 2\", \"m_2\", True",
        "\"m_2\", \"kg\", 0.0, \"mass of rod 2\", \"m_2\"",
    ),
    ("a rotation axis in capitals", "[(\"y\", th_1)]", "[(\"Y\", th_1)]"),
];

#[test]
fn every_mistake_of_the_guide_gives_the_message_it_shows() {
    let text = guide();
    let example = std::fs::read_to_string(root().join(EXAMPLE)).unwrap();
    for (what, from, to) in MISTAKES {
        assert!(
            example.contains(from),
            "{what}: the example has no {from:?}"
        );
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("models")).unwrap();
        std::fs::write(
            dir.path().join("models/double_pendulum.py"),
            example.replacen(from, to, 1),
        )
        .unwrap();
        let out = Command::new(python())
            .args(["-m", "twbr_derive", "--models", "models", "--out", "ir"])
            .current_dir(dir.path())
            .env("PYTHONPATH", root().join("derive"))
            .env("PYTHONHASHSEED", "0")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr).trim().to_string();
        assert_eq!(out.status.code(), Some(2), "{what}: {err}");
        assert_eq!(err.lines().count(), 1, "{what}: {err}");
        assert!(
            !dir.path().join("ir").exists(),
            "{what}: IR written despite the error"
        );
        assert!(
            text.contains(&format!("`{err}`")),
            "{what}: docs/models.md does not show the message `{err}`"
        );
    }
}

#[test]
fn the_command_parser_reads_what_the_guide_writes() {
    assert_eq!(
        words("twbr eval --q '0.1, 0.2' --x=\"a b\" c"),
        ["twbr", "eval", "--q", "0.1, 0.2", "--x=a b", "c"]
    );
    let s = steps("```sh\ntwbr a \\\n  --b 1\n# exit 2: twbr: no\n```\n```json\n{}\n```\n");
    assert_eq!(s.len(), 1);
    assert_eq!(s[0].line, "twbr a --b 1");
    assert_eq!((s[0].exit, s[0].stderr.as_deref()), (2, Some("twbr: no")));
    assert_eq!(s[0].stdout.as_deref(), Some("{}\n"));
}

/// The normal modes the guide gives for the linearised double pendulum: computed here from
/// the parameters (ω² from det(K − ω² m) = 0), found in the guide, and equal to the
/// eigenvalues `twbr linearize` prints.
#[test]
fn the_linearised_pendulum_has_the_normal_modes_the_guide_gives() {
    let (m1, m2, l1, l2, g) = (1.0, 0.5, 1.0, 0.8, 9.81_f64);
    let m = [
        [m1 * l1 * l1 / 3.0 + m2 * l1 * l1, m2 * l1 * l2 / 2.0],
        [m2 * l1 * l2 / 2.0, m2 * l2 * l2 / 3.0],
    ];
    let k = [(m1 / 2.0 + m2) * g * l1, m2 * g * l2 / 2.0];
    // det(K − w m) = a w² + b w + c = 0, w = ω².
    let a = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let b = -(k[0] * m[1][1] + k[1] * m[0][0]);
    let c = k[0] * k[1];
    let root = (b * b - 4.0 * a * c).sqrt();
    let omegas = [
        ((-b - root) / (2.0 * a)).sqrt(),
        ((-b + root) / (2.0 * a)).sqrt(),
    ];
    let text = guide();
    for w in omegas {
        assert!(
            text.contains(&format!("±{w:.6} i")),
            "docs/models.md does not give the mode ±{w:.6} i"
        );
    }
    let o = Command::new(binary::twbr())
        .args([
            "linearize",
            "--model",
            "double_pendulum",
            "--q",
            "0,0",
            "--qr-dot",
            "0,0",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let mut imag: Vec<f64> = v["eigenvalues"]
        .as_array()
        .expect("eigenvalues as [re, im] pairs")
        .iter()
        .map(|e| {
            assert!(
                e[0].as_f64().unwrap().abs() < 1e-6,
                "{e}: not on the imaginary axis"
            );
            e[1].as_f64().unwrap().abs()
        })
        .collect();
    imag.sort_by(f64::total_cmp);
    for (i, w) in [omegas[0], omegas[0], omegas[1], omegas[1]]
        .iter()
        .enumerate()
    {
        assert!(
            (imag[i] - w).abs() < 1e-6 * w,
            "{imag:?} against ω = {omegas:?}"
        );
    }
}
