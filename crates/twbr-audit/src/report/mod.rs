//! The audit as Markdown ([`markdown`]), a standalone LaTeX document with
//! the corrected appendix ([`latex`]), or JSON ([`json`]).

pub mod json;
pub mod latex;
pub mod markdown;

use crate::diagnosis::{coefficient_text, EntryReport, Verdict};
use crate::paper::appendix;

/// Counts of each verdict, in the order agrees, differs, missing, extra.
pub fn tally(entries: &[EntryReport]) -> [(Verdict, usize); 4] {
    [
        Verdict::Agrees,
        Verdict::Differs,
        Verdict::Missing,
        Verdict::Extra,
    ]
    .map(|v| (v, entries.iter().filter(|e| e.verdict == v).count()))
}

/// The equation an entry is printed in, e.g. `(27)`.
pub fn equation_of(name: &str) -> &'static str {
    appendix::ENTRIES
        .iter()
        .find(|e| e.name == name)
        .map(|e| e.equation)
        .unwrap_or("(30)")
}

/// The printed LaTeX of an entry, if it is printed.
pub fn printed_latex(name: &str) -> Option<&'static str> {
    appendix::ENTRIES
        .iter()
        .find(|e| e.name == name)
        .map(|e| e.latex)
}

/// A coefficient for a table cell (`—` when the term vanishes or was not fitted).
pub fn coefficient_cell(c: Option<f64>) -> String {
    c.map(coefficient_text).unwrap_or_else(|| "—".into())
}

/// One line: how many entries have each verdict.
pub fn tally_line(entries: &[EntryReport]) -> String {
    tally(entries)
        .iter()
        .map(|(v, n)| format!("{n} {}", v.as_str()))
        .collect::<Vec<_>>()
        .join(", ")
}
