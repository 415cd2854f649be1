//! A reviewer's claims file: the printed equations of motion of some paper,
//! in plain math, checked against any generated model.
//!
//! ```toml
//! model = "rigid_twbr"                  # the twbr model the claims are checked against
//! title = "Appendix of …"               # shown in the report
//! checks = []                           # named equation-level check suites (optional)
//! [symbols]                             # symbol of the expressions → name of the model
//! M_b = "m_b"
//! theta = "theta_b"
//! [equations]                           # default equation label per family (optional)
//! m = "(27)"
//! [entries]                             # m<i><j> (i ≤ j), f<i>, se<i> (row i of SE·u)
//! m13 = "M_b*H_b/2*cos(theta)"          # terms: the top-level summands, labelled 1, 2, …
//! f3 = [{ label = "1a", expr = "…", latex = "…" }, …]   # or labelled terms
//! m22 = { expr = "…", equation = "(27)", latex = "…" }  # or a table
//! [S]                                   # S(q) as printed, s<i><j> (optional; missing = 0)
//! [[readings]]                          # how misprints were read (optional)
//! at = "(27) m33"
//! printed = "J_{b_1y}"
//! read_as = "J_b1yy"
//! why = "…"
//! [report]                              # wording of the reports (optional)
//! ```
//!
//! [`Claims::parse`] checks everything against the model and gives one line
//! naming the file, the entry and the column of the first mistake.

pub mod expr;

use crate::checks::Suite;
use crate::sampling::{Kind, Quantity, Space};
use crate::units::Dim;
use expr::{Expr, Slot, Sym};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt;
use twbr_model::{DynModel, ModelInfo};

/// A mistake in a claims file, as one line: `FILE: where: what`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ClaimsError(pub String);

impl fmt::Display for ClaimsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ClaimsError {}

/// What an entry name stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EntryKind {
    /// m_ij (26), 0-based, i ≤ j.
    M(usize, usize),
    /// f_i (28), 0-based.
    F(usize),
    /// Row i of SE·u (30), 0-based.
    Se(usize),
}

/// The name of an entry of a model with `nk` quasi-velocities: `m13`, `f2`,
/// `se1` (with `m<i>_<j>` when nk > 9, so that names are unambiguous).
pub fn entry_name(kind: EntryKind, nk: usize) -> String {
    match kind {
        EntryKind::M(i, j) if nk > 9 => format!("m{}_{}", i + 1, j + 1),
        EntryKind::M(i, j) => format!("m{}{}", i + 1, j + 1),
        EntryKind::F(i) => format!("f{}", i + 1),
        EntryKind::Se(i) => format!("se{}", i + 1),
    }
}

/// Every entry of a model, in report order: the upper triangle of m (26)
/// row by row, f (28), and the rows of SE·u (30).
pub fn entry_kinds(nk: usize) -> Vec<EntryKind> {
    let mut out = Vec::new();
    for i in 0..nk {
        for j in i..nk {
            out.push(EntryKind::M(i, j));
        }
    }
    out.extend((0..nk).map(EntryKind::F));
    out.extend((0..nk).map(EntryKind::Se));
    out
}

/// The entry names of a model, in report order.
pub fn entry_names(info: &ModelInfo) -> Vec<String> {
    let nk = info.quasi_velocities.len();
    entry_kinds(nk)
        .into_iter()
        .map(|k| entry_name(k, nk))
        .collect()
}

/// Reads an entry name for a model with `nk` quasi-velocities.
fn parse_entry_name(name: &str, model: &str, nk: usize) -> Result<EntryKind, String> {
    let families = || {
        let last = entry_name(EntryKind::M(nk.max(1) - 1, nk.max(1) - 1), nk);
        format!(
            "model {model} has m11…{last} (i ≤ j), f1…f{nk} and se1…se{nk}, one per quasi-velocity"
        )
    };
    let number = |s: &str| -> Option<usize> {
        (!s.is_empty() && s.len() <= 4 && s.bytes().all(|b| b.is_ascii_digit()))
            .then(|| s.parse().ok())
            .flatten()
    };
    let in_range = |i: usize| i >= 1 && i <= nk;
    let kind = if let Some(rest) = name.strip_prefix("se") {
        number(rest).map(|i| (EntryKind::Se(i.wrapping_sub(1)), vec![i]))
    } else if let Some(rest) = name.strip_prefix('f') {
        number(rest).map(|i| (EntryKind::F(i.wrapping_sub(1)), vec![i]))
    } else if let Some(rest) = name.strip_prefix('m') {
        let ij = match rest.split_once('_') {
            Some((a, b)) => number(a).zip(number(b)),
            None if rest.len() == 2 => number(&rest[..1]).zip(number(&rest[1..])),
            None => None,
        };
        ij.map(|(i, j)| {
            (
                EntryKind::M(i.wrapping_sub(1), j.wrapping_sub(1)),
                vec![i, j],
            )
        })
    } else {
        None
    };
    let Some((kind, indices)) = kind else {
        return Err(format!(
            "not an entry name (m<i><j>, f<i> or se<i>); {}",
            families()
        ));
    };
    if !indices.iter().all(|&i| in_range(i)) {
        return Err(format!("model {model} has no entry {name}; {}", families()));
    }
    if let EntryKind::M(i, j) = kind {
        if i > j {
            return Err(format!(
                "m is symmetric and claimed by its upper triangle: write {} (i ≤ j)",
                entry_name(EntryKind::M(j, i), nk)
            ));
        }
    }
    if entry_name(kind, nk) != name {
        return Err(format!(
            "write it as {} (entry names of model {model})",
            entry_name(kind, nk)
        ));
    }
    Ok(kind)
}

/// One claimed term: a labelled summand of an entry.
#[derive(Debug, Clone)]
pub struct ClaimedTerm {
    /// Its label within the entry, e.g. `2b`.
    pub label: String,
    /// Its LaTeX (given in the file, or made from the expression).
    pub latex: String,
    /// Its value as a function of a sample.
    pub expr: Expr,
}

/// One claimed entry.
#[derive(Debug, Clone)]
pub struct ClaimedEntry {
    /// Its name, e.g. `m13`.
    pub name: String,
    /// What it stands for.
    pub kind: EntryKind,
    /// The equation it is printed in, e.g. `(27)`.
    pub equation: Option<String>,
    /// The whole entry in LaTeX.
    pub latex: String,
    /// Its terms; empty for an entry claimed to be 0.
    pub terms: Vec<ClaimedTerm>,
}

impl ClaimedEntry {
    /// Its value at a sample: the sum of its terms, from +0.0 (so an entry
    /// claimed to be 0 is +0.0).
    pub fn value(&self, v: &[f64]) -> f64 {
        self.terms.iter().fold(0.0, |acc, t| acc + t.expr.eval(v))
    }
}

/// One reading of a misprint, with the reason.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reading {
    /// Where, e.g. `(27) m13`.
    pub at: String,
    /// What is printed.
    pub printed: String,
    /// How the claims file reads it.
    pub read_as: String,
    /// Why.
    pub why: String,
}

/// The wording of the reports, where a claims file wants its own.
#[derive(Debug, Clone, Default, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReportText {
    /// What the printed side is, after "Printed: " in the Markdown report.
    pub printed: Option<String>,
    /// The LaTeX document's title (LaTeX).
    pub latex_title: Option<String>,
    /// The LaTeX document's first paragraph (LaTeX), with `{model}` and
    /// `{verdicts}` replaced by the model's name and the tally.
    pub latex_intro: Option<String>,
    /// Equation numbers for m, f and SE·u in the LaTeX document (`m`, `f`, `se`).
    #[serde(default)]
    pub tags: BTreeMap<String, String>,
}

/// A claims file, checked against its model.
#[derive(Clone)]
pub struct Claims {
    /// The file it was read from, as given (for messages and reports).
    pub path: String,
    /// The model the claims are checked against.
    pub model: &'static dyn DynModel,
    /// Shown in the report.
    pub title: String,
    /// The equation-level check suites to run (from [`crate::checks::SUITES`]).
    pub checks: Vec<&'static Suite>,
    /// (symbol as written, model name), in the file's order.
    pub symbols: Vec<(String, String)>,
    /// The claimed entries, in the model's entry order.
    pub entries: Vec<ClaimedEntry>,
    /// Default equation label per family (`m`, `f`, `se`).
    pub equations: BTreeMap<String, String>,
    /// S(q) as printed, NK×NQ, when the file gives it: (row, column, expression).
    pub s: Option<Vec<(usize, usize, Expr)>>,
    /// The readings of misprints.
    pub readings: Vec<Reading>,
    /// The wording of the reports.
    pub report: ReportText,
    /// The sample space: q, q̇r, u, p of the model, in that order.
    pub space: Space,
}

impl fmt::Debug for Claims {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Claims")
            .field("path", &self.path)
            .field("model", &self.model.info().name)
            .field("entries", &self.entries.len())
            .finish()
    }
}

/// The claims evaluated at one state (u = 0 for m and f; SE rows are the
/// coefficients of each input, from se<i> at unit inputs).
#[derive(Debug, Clone, PartialEq)]
pub struct ClaimsEval {
    /// m, NK×NK, symmetric; `None` where not claimed.
    pub m: Vec<Vec<Option<f64>>>,
    /// f, NK; `None` where not claimed.
    pub f: Vec<Option<f64>>,
    /// SE rows up to the last claimed one, each with one coefficient per
    /// input; `None` for a row not claimed.
    pub se: Vec<Option<Vec<f64>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawClaims {
    model: String,
    title: String,
    #[serde(default)]
    checks: Vec<String>,
    #[serde(default)]
    symbols: toml::Table,
    #[serde(default)]
    equations: BTreeMap<String, String>,
    #[serde(default)]
    entries: toml::Table,
    #[serde(rename = "S", default)]
    s: Option<toml::Table>,
    #[serde(default)]
    readings: Vec<Reading>,
    #[serde(default)]
    report: ReportText,
}

/// Line and column (1-based, in characters) of a byte offset.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut end = offset.min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let before = &text[..end];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Every name of a model: coordinates, quasi-velocities, inputs, parameters.
fn model_names(info: &ModelInfo) -> Vec<&'static str> {
    info.coordinates
        .iter()
        .chain(info.quasi_velocities)
        .chain(info.inputs)
        .map(|s| s.name)
        .chain(info.parameters.iter().map(|p| p.name))
        .collect()
}

fn is_identifier(s: &str) -> bool {
    let mut c = s.chars();
    matches!(c.next(), Some(x) if x.is_ascii_alphabetic() || x == '_')
        && c.all(|x| x.is_ascii_alphanumeric() || x == '_')
}

/// Known models, for a message.
fn known_models() -> String {
    twbr_model::MODELS
        .iter()
        .map(|m| m.info().name)
        .collect::<Vec<_>>()
        .join(", ")
}

struct Resolver<'a> {
    file: &'a str,
    model: &'static ModelInfo,
    names: Vec<&'static str>,
    symbols: &'a [(String, String)],
}

impl Resolver<'_> {
    /// Parses and resolves one expression; `at` names it (e.g. `m33` or `f3 term 2a`).
    fn expr(&self, at: &str, text: &str) -> Result<Expr, ClaimsError> {
        let ast = expr::parse(text).map_err(|e| self.syntax(at, e))?;
        self.resolve(at, ast)
    }

    fn syntax(&self, at: &str, e: expr::SyntaxError) -> ClaimsError {
        ClaimsError(format!("{}: {at}: {e}", self.file))
    }

    /// Resolves every symbol of a parsed expression to its index in a sample;
    /// `pi` that is not a mapped symbol is π.
    fn resolve(&self, at: &str, ast: expr::Ast) -> Result<Expr, ClaimsError> {
        ast.resolve_to_nodes(&mut |s: Sym| {
            let target = match self.symbols.iter().find(|(w, _)| *w == s.name) {
                Some((_, n)) => n.as_str(),
                None if s.name == "pi" => return Ok(expr::Node::Pi),
                None => s.name.as_str(),
            };
            match self.names.iter().position(|m| *m == target) {
                Some(index) => Ok(expr::Node::Var(Slot {
                    index,
                    written: s.name,
                })),
                None => Err(ClaimsError(format!(
                    "{}: {at}: unknown symbol '{}' at column {} (not in [symbols] and not a name of model {})",
                    self.file, s.name, s.column, self.model.name
                ))),
            }
        })
    }
}

/// The terms of an expression: its top-level summands, labelled 1, 2, …
/// (none for the literal 0).
fn split_terms(r: &Resolver<'_>, at: &str, text: &str) -> Result<Vec<ClaimedTerm>, ClaimsError> {
    let (parts, whole) = expr::parse_summands(text).map_err(|e| r.syntax(at, e))?;
    if whole.is_zero_literal() {
        return Ok(Vec::new());
    }
    parts
        .into_iter()
        .enumerate()
        .map(|(k, ast)| {
            let e = r.resolve(at, ast)?;
            Ok(ClaimedTerm {
                label: (k + 1).to_string(),
                latex: e.latex(),
                expr: e,
            })
        })
        .collect()
}

/// Labelled terms `[{label, expr, latex}, …]` (or plain strings, labelled by position).
fn labelled_terms(
    r: &Resolver<'_>,
    name: &str,
    list: &[toml::Value],
) -> Result<Vec<ClaimedTerm>, ClaimsError> {
    let mut out: Vec<ClaimedTerm> = Vec::new();
    for (k, item) in list.iter().enumerate() {
        let fallback = (k + 1).to_string();
        let bad = |what: &str| {
            ClaimsError(format!(
                "{}: [entries] {name}: term {}: {what}",
                r.file,
                k + 1
            ))
        };
        let (label, text, latex) = match item {
            toml::Value::String(s) => (fallback, s.as_str(), None),
            toml::Value::Table(t) => {
                for key in t.keys() {
                    if !matches!(key.as_str(), "label" | "expr" | "latex") {
                        return Err(bad(&format!(
                            "unknown key '{key}' (a term has label, expr and latex)"
                        )));
                    }
                }
                let get = |key: &str| -> Result<Option<&str>, ClaimsError> {
                    match t.get(key) {
                        None => Ok(None),
                        Some(toml::Value::String(s)) => Ok(Some(s.as_str())),
                        Some(_) => Err(bad(&format!("{key} must be a string"))),
                    }
                };
                let text = get("expr")?.ok_or_else(|| bad("has no expr"))?;
                let label = get("label")?.map_or(fallback, str::to_string);
                (label, text, get("latex")?.map(str::to_string))
            }
            _ => return Err(bad("expected a string or a table {label, expr, latex}")),
        };
        if label.is_empty() || out.iter().any(|t| t.label == label) {
            return Err(bad(&format!("label '{label}' is empty or used twice")));
        }
        let e = r.expr(&format!("{name} term {label}"), text)?;
        out.push(ClaimedTerm {
            label,
            latex: latex.unwrap_or_else(|| e.latex()),
            expr: e,
        });
    }
    Ok(out)
}

/// The LaTeX of a whole entry from its terms' LaTeX.
fn joined_latex(terms: &[ClaimedTerm]) -> String {
    if terms.is_empty() {
        return "0".into();
    }
    let mut s = String::new();
    for (k, t) in terms.iter().enumerate() {
        match (k, t.latex.strip_prefix('-')) {
            (0, _) => s.push_str(&t.latex),
            (_, Some(rest)) => {
                s.push_str(" - ");
                s.push_str(rest);
            }
            (_, None) => {
                s.push_str(" + ");
                s.push_str(&t.latex);
            }
        }
    }
    s
}

impl RawClaims {
    /// Parsing: the TOML text into the file's tables, nothing checked against a model.
    fn read(path: &str, text: &str) -> Result<RawClaims, ClaimsError> {
        toml::from_str(text).map_err(|e| {
            let at = e
                .span()
                .map(|s| {
                    let (l, c) = line_col(text, s.start);
                    format!(" at line {l}, column {c}")
                })
                .unwrap_or_default();
            let msg = e.message().lines().next().unwrap_or("").trim().to_string();
            ClaimsError(format!("{path}: not a valid claims file (TOML): {msg}{at}"))
        })
    }

    /// Validation: every table checked against the model and every expression
    /// parsed and resolved; then the requirements of the check suites asked for.
    fn validate(self, path: &str, model: Option<&str>) -> Result<Claims, ClaimsError> {
        let fail = |what: String| ClaimsError(format!("{path}: {what}"));
        let dynmodel = model_of(&self.model, model).map_err(fail)?;
        let info = dynmodel.info();
        let (nq, nk, _, _) = info.sizes();
        let checks = check_suites(&self.checks).map_err(fail)?;
        let symbols = symbols(&self.symbols, info).map_err(fail)?;
        families(&self.equations, &self.report.tags).map_err(fail)?;
        let r = Resolver {
            file: path,
            model: info,
            names: model_names(info),
            symbols: &symbols,
        };
        let mut entries = self
            .entries
            .iter()
            .map(|(name, value)| claimed_entry(&r, name, value, nk))
            .collect::<Result<Vec<_>, _>>()?;
        let order = entry_kinds(nk);
        entries.sort_by_key(|e| order.iter().position(|k| *k == e.kind));
        let s = match &self.s {
            None => None,
            Some(table) => Some(s_table(&r, table, nk, nq)?),
        };
        let latex_of = |name: &str| -> String {
            symbols
                .iter()
                .find(|(_, n)| n == name)
                .map(|(w, _)| expr::symbol_latex(w))
                .unwrap_or_else(|| name.replace('_', "\\_"))
        };
        let space = space(info, &latex_of).map_err(fail)?;
        let claims = Claims {
            path: path.to_string(),
            model: dynmodel,
            title: self.title,
            checks,
            symbols,
            entries,
            equations: self.equations,
            s,
            readings: self.readings,
            report: self.report,
            space,
        };
        for suite in &claims.checks {
            (suite.requires)(&claims).map_err(|e| fail(format!("checks: {e}")))?;
        }
        Ok(claims)
    }
}

/// The model a file names, which must be `--model` when that is given.
fn model_of(name: &str, model: Option<&str>) -> Result<&'static dyn DynModel, String> {
    let dynmodel = twbr_model::model(name).ok_or_else(|| {
        format!(
            "model = \"{name}\": unknown model; known models: {}",
            known_models()
        )
    })?;
    match model {
        Some(m) if m != name => Err(format!(
            "the claims are about model {name}, but --model is {m} (give --model {name})"
        )),
        _ => Ok(dynmodel),
    }
}

/// The check suites asked for, by name from the registry [`crate::checks::SUITES`].
fn check_suites(names: &[String]) -> Result<Vec<&'static Suite>, String> {
    names
        .iter()
        .map(|c| {
            crate::checks::suite(c).ok_or_else(|| {
                format!(
                    "checks: unknown check suite '{c}'; known: {}",
                    crate::checks::known()
                )
            })
        })
        .collect()
}

/// `[symbols]`: each a usable symbol mapped to a name of the model.
fn symbols(table: &toml::Table, info: &ModelInfo) -> Result<Vec<(String, String)>, String> {
    let names = model_names(info);
    let mut out = Vec::new();
    for (sym, target) in table {
        let target = target.as_str().ok_or_else(|| {
            format!(
                "[symbols] {sym}: expected a string, the name of a quantity of model {}",
                info.name
            )
        })?;
        if !is_identifier(sym) || expr::Func::is_name(sym) {
            return Err(format!(
                "[symbols] {sym}: not a usable symbol (letters, digits and _, not starting with a digit, and not a function name)"
            ));
        }
        if !names.contains(&target) {
            return Err(format!(
                "[symbols] {sym} = \"{target}\": model {} has no quantity '{target}'; its names: {}",
                info.name,
                names.join(", ")
            ));
        }
        out.push((sym.clone(), target.to_string()));
    }
    Ok(out)
}

/// `[equations]` and `[report.tags]` are keyed by family: m, f or se.
fn families(
    equations: &BTreeMap<String, String>,
    tags: &BTreeMap<String, String>,
) -> Result<(), String> {
    for (table, keys) in [("equations", equations), ("report.tags", tags)] {
        if let Some(family) = keys
            .keys()
            .find(|k| !matches!(k.as_str(), "m" | "f" | "se"))
        {
            return Err(format!("[{table}] {family}: expected m, f or se"));
        }
    }
    Ok(())
}

/// One entry of `[entries]`: an expression, a list of labelled terms, or a table.
fn claimed_entry(
    r: &Resolver<'_>,
    name: &str,
    value: &toml::Value,
    nk: usize,
) -> Result<ClaimedEntry, ClaimsError> {
    let fail = |what: String| ClaimsError(format!("{}: [entries] {name}: {what}", r.file));
    let kind = parse_entry_name(name, r.model.name, nk).map_err(fail)?;
    let (terms, equation, latex) = match value {
        toml::Value::String(s) => (split_terms(r, name, s)?, None, None),
        toml::Value::Array(list) => (labelled_terms(r, name, list)?, None, None),
        toml::Value::Table(t) => entry_table(r, name, t)?,
        _ => {
            return Err(fail(
                "expected an expression (a string), a list of terms or a table".into(),
            ))
        }
    };
    Ok(ClaimedEntry {
        name: name.to_string(),
        kind,
        equation,
        latex: latex.unwrap_or_else(|| joined_latex(&terms)),
        terms,
    })
}

/// An entry's terms, equation label and LaTeX, as written.
type EntryParts = (Vec<ClaimedTerm>, Option<String>, Option<String>);

/// An entry written as a table: `expr` or `terms`, and optional `equation`, `latex`.
fn entry_table(r: &Resolver<'_>, name: &str, t: &toml::Table) -> Result<EntryParts, ClaimsError> {
    let fail = |what: String| ClaimsError(format!("{}: [entries] {name}: {what}", r.file));
    if let Some(key) = t
        .keys()
        .find(|k| !matches!(k.as_str(), "expr" | "terms" | "equation" | "latex"))
    {
        return Err(fail(format!(
            "unknown key '{key}' (an entry has expr or terms, equation, latex)"
        )));
    }
    let text = |key: &str| -> Result<Option<String>, ClaimsError> {
        match t.get(key) {
            None => Ok(None),
            Some(toml::Value::String(s)) => Ok(Some(s.clone())),
            Some(_) => Err(fail(format!("{key} must be a string"))),
        }
    };
    let (equation, latex) = (text("equation")?, text("latex")?);
    let terms = match (t.get("expr"), t.get("terms")) {
        (Some(toml::Value::String(s)), None) => split_terms(r, name, s)?,
        (None, Some(toml::Value::Array(list))) => labelled_terms(r, name, list)?,
        _ => return Err(fail("give either expr = \"…\" or terms = [ … ]".into())),
    };
    Ok((terms, equation, latex))
}

/// `[S]`: S(q) as printed, `s<i><j>` over q̇r × q.
fn s_table(
    r: &Resolver<'_>,
    table: &toml::Table,
    nk: usize,
    nq: usize,
) -> Result<Vec<(usize, usize, Expr)>, ClaimsError> {
    let fail = |what: String| ClaimsError(format!("{}: {what}", r.file));
    let mut out = Vec::new();
    for (key, value) in table {
        let ij = key
            .strip_prefix('s')
            .filter(|r| r.len() == 2 && r.bytes().all(|b| b.is_ascii_digit()))
            .map(|r| (r.as_bytes()[0] - b'0', r.as_bytes()[1] - b'0'))
            .map(|(i, j)| (i as usize, j as usize))
            .filter(|&(i, j)| i >= 1 && i <= nk && j >= 1 && j <= nq);
        let Some((i, j)) = ij else {
            return Err(fail(format!(
                "[S] {key}: S is {nk}×{nq} (one row per quasi-velocity, one column per coordinate): write s<i><j> with i ≤ {nk}, j ≤ {nq}"
            )));
        };
        let text = value
            .as_str()
            .ok_or_else(|| fail(format!("[S] {key}: expected an expression (a string)")))?;
        out.push((i - 1, j - 1, r.expr(&format!("[S] {key}"), text)?));
    }
    Ok(out)
}

impl Claims {
    /// Reads a claims file's text: parses the TOML, then validates it against its
    /// model (and the requirements of the check suites it asks for). `path` names it
    /// in messages; `model`, when given (`--model`), must be the file's model.
    pub fn parse(path: &str, text: &str, model: Option<&str>) -> Result<Claims, ClaimsError> {
        RawClaims::read(path, text)?.validate(path, model)
    }

    /// Reads a claims file from disk (see [`Claims::parse`]).
    pub fn load(path: &str, model: Option<&str>) -> Result<Claims, ClaimsError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ClaimsError(format!("{path}: cannot read the claims file: {e}")))?;
        Claims::parse(path, &text, model)
    }

    /// The claimed entry of this name, if claimed.
    pub fn entry(&self, name: &str) -> Option<&ClaimedEntry> {
        self.entries.iter().find(|e| e.name == name)
    }

    /// The equation an entry is printed in: its own, else its family's default.
    pub fn equation_of(&self, name: &str) -> Option<&str> {
        if let Some(e) = self.entry(name).and_then(|e| e.equation.as_deref()) {
            return Some(e);
        }
        let family = name.trim_end_matches(|c: char| c.is_ascii_digit() || c == '_');
        self.equations.get(family).map(String::as_str)
    }

    /// A sample [q, q̇r, u, p] of the space, checking the lengths.
    pub fn sample(
        &self,
        q: &[f64],
        qr_dot: &[f64],
        u: &[f64],
        p: &[f64],
    ) -> Result<Vec<f64>, String> {
        let (nq, nk, nu, np) = self.model.info().sizes();
        for (what, v, n) in [
            ("q", q, nq),
            ("qr_dot", qr_dot, nk),
            ("u", u, nu),
            ("params", p, np),
        ] {
            if v.len() != n {
                return Err(format!(
                    "{what} has {} values, model {} needs {n}",
                    v.len(),
                    self.model.info().name
                ));
            }
        }
        Ok([q, qr_dot, u, p].concat())
    }

    /// The claimed m, f and SE at (q, q̇r) (see [`ClaimsEval`]).
    pub fn evaluate(&self, q: &[f64], qr_dot: &[f64], p: &[f64]) -> Result<ClaimsEval, String> {
        let info = self.model.info();
        let (_, nk, nu, _) = info.sizes();
        let mut v = self.sample(q, qr_dot, &vec![0.0; nu], p)?;
        let mut m = vec![vec![None; nk]; nk];
        let mut f = vec![None; nk];
        let rows = self
            .entries
            .iter()
            .filter_map(|e| match e.kind {
                EntryKind::Se(i) => Some(i + 1),
                _ => None,
            })
            .max()
            .unwrap_or(0);
        let mut se = vec![None; rows];
        let u0 = q.len() + qr_dot.len();
        for e in &self.entries {
            match e.kind {
                EntryKind::M(i, j) => {
                    let x = e.value(&v);
                    m[i][j] = Some(x);
                    m[j][i] = Some(x);
                }
                EntryKind::F(i) => f[i] = Some(e.value(&v)),
                EntryKind::Se(i) => {
                    let row = (0..nu)
                        .map(|k| {
                            v[u0 + k] = 1.0;
                            let x = e.value(&v);
                            v[u0 + k] = 0.0;
                            x
                        })
                        .collect();
                    se[i] = Some(row);
                }
            }
        }
        Ok(ClaimsEval { m, f, se })
    }

    /// S(q) as claimed (NK×NQ, rows as printed), when the file gives it.
    pub fn s_matrix(&self, q: &[f64], p: &[f64]) -> Result<Option<Vec<Vec<f64>>>, String> {
        let Some(s) = &self.s else { return Ok(None) };
        let (nq, nk, nu, _) = self.model.info().sizes();
        let v = self.sample(q, &vec![0.0; nk], &vec![0.0; nu], p)?;
        let mut out = vec![vec![0.0; nq]; nk];
        for (i, j, e) in s {
            out[*i][*j] = e.eval(&v);
        }
        Ok(Some(out))
    }

    /// S(q) as claimed at a sample of the space.
    pub fn s_at(&self, v: &[f64]) -> Option<Vec<Vec<f64>>> {
        let s = self.s.as_ref()?;
        let (nq, nk, _, _) = self.model.info().sizes();
        let mut out = vec![vec![0.0; nq]; nk];
        for (i, j, e) in s {
            out[*i][*j] = e.eval(v);
        }
        Some(out)
    }
}

/// The sample space of a model: q, q̇r, u and p with their units; `latex`
/// gives each quantity's symbol.
pub fn space(info: &ModelInfo, latex: &dyn Fn(&str) -> String) -> Result<Space, String> {
    let unit = |name: &str, text: &str| {
        Dim::parse(text).map_err(|e| format!("model {} quantity {name}: {e}", info.name))
    };
    let mut quantities = Vec::new();
    for (list, kind) in [
        (info.coordinates, Kind::Coordinate),
        (info.quasi_velocities, Kind::Velocity),
        (info.inputs, Kind::Input),
    ] {
        for s in list {
            quantities.push(Quantity {
                name: s.name.to_string(),
                latex: latex(s.name),
                unit: unit(s.name, s.unit)?,
                kind,
                positive: false,
                default: 0.0,
            });
        }
    }
    for p in info.parameters {
        quantities.push(Quantity {
            name: p.name.to_string(),
            latex: latex(p.name),
            unit: unit(p.name, p.unit)?,
            kind: Kind::Parameter,
            positive: p.positive,
            default: p.default,
        });
    }
    Ok(Space { quantities })
}

#[cfg(test)]
mod tests;
