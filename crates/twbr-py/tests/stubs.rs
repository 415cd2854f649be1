//! The type stub `python/twbr/_twbr.pyi` declares every function, method and property the
//! native module defines (`src/*.rs`), so that a user's script that passes `mypy --strict`
//! calls what exists. Read from the sources: no interpreter needed.
//!
//! (This integration test also makes the workspace's test build compile the cdylib with the
//! workspace's features, which `cargo xtask python --test` then stages without a build.)

use std::path::Path;

/// The Python names the sources define: `#[pyfunction]`s (their `name = "…"` where
/// given), the methods of `#[pymethods]` blocks and `#[pyo3(get)]` fields.
fn defined() -> Vec<String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut names = Vec::new();
    for entry in std::fs::read_dir(&dir).expect("src/") {
        let text = std::fs::read_to_string(entry.expect("an entry").path()).expect("a source");
        let lines: Vec<&str> = text.lines().collect();
        let mut in_methods = false;
        let mut depth = 0i32;
        for (i, line) in lines.iter().enumerate() {
            let t = line.trim();
            if t == "#[pymethods]" {
                in_methods = true;
                depth = 0;
                continue;
            }
            if in_methods {
                depth += t.matches('{').count() as i32 - t.matches('}').count() as i32;
                if depth <= 0 && t == "}" {
                    in_methods = false;
                }
            }
            let attrs: Vec<&str> = lines[..i]
                .iter()
                .rev()
                .take_while(|l| l.trim().starts_with("#[") || l.trim().starts_with("///"))
                .copied()
                .collect();
            let is_fn = attrs.iter().any(|a| a.contains("#[pyfunction]"));
            let renamed = attrs.iter().find_map(|a| {
                a.split("name = \"")
                    .nth(1)
                    .and_then(|r| r.split('"').next())
            });
            if let Some(rest) = t
                .strip_prefix("fn ")
                .or_else(|| t.strip_prefix("pub fn "))
                .filter(|_| is_fn || (in_methods && depth == 1))
            {
                let name = rest.split(['<', '(']).next().unwrap_or("").to_string();
                let getter = attrs.iter().find_map(|a| {
                    a.strip_prefix("    #[getter(")
                        .or_else(|| a.trim().strip_prefix("#[getter("))
                        .and_then(|r| r.split(')').next())
                });
                let py = renamed.or(getter).map(String::from).unwrap_or(name);
                if py != "new" {
                    names.push(py);
                }
            }
            if t.starts_with("#[pyclass(") && t.contains("get_all") {
                for l in lines[i + 1..].iter().map(|l| l.trim()) {
                    if l == "}" {
                        break;
                    }
                    if let Some(field) = l.strip_prefix("pub ").filter(|f| f.contains(':')) {
                        names.push(field.split(':').next().unwrap_or("").to_string());
                    }
                }
            }
            if t == "#[pyo3(get)]" {
                if let Some(field) = lines.get(i + 1).and_then(|l| l.trim().strip_prefix("pub ")) {
                    names.push(field.split(':').next().unwrap_or("").to_string());
                }
            }
        }
    }
    names.sort();
    names.dedup();
    names
}

#[test]
fn the_stub_declares_everything_the_module_defines() {
    let stub = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("python/twbr/_twbr.pyi"),
    )
    .expect("the stub");
    let names = defined();
    assert!(
        names.len() > 40,
        "the sources' names were not read: {names:?}"
    );
    let missing: Vec<&String> = names
        .iter()
        .filter(|n| {
            !stub.contains(&format!("def {n}(self")) && !stub.contains(&format!("def {n}("))
        })
        .collect();
    assert!(
        missing.is_empty(),
        "python/twbr/_twbr.pyi does not declare {missing:?} (defined in src/)"
    );
}
