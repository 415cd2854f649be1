//! The Markdown report: the verdict table first, then the equation-level
//! checks, one section per differing entry (printed and derived side by
//! side, the printed terms with their units and fitted coefficients, the
//! diagnosis), and the readings of misprints.

use super::{coefficient_cell, printed_in, printed_latex, tally_line};
use crate::diagnosis::{EntryReport, Verdict};
use crate::Audit;
use std::fmt::Write;

/// Escapes `|` for a table cell.
fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

/// The verdict table (entry, verdict, summary).
pub fn verdict_table(entries: &[EntryReport]) -> String {
    let mut out = String::from("| entry | verdict | summary |\n|---|---|---|\n");
    for e in entries {
        let _ = writeln!(
            out,
            "| {} | {} | {} |",
            e.name,
            e.verdict.as_str(),
            cell(&e.summary)
        );
    }
    out
}

/// The table of equation-level checks.
pub fn checks_table(audit: &Audit) -> String {
    let mut out = String::from("| check | verdict | summary |\n|---|---|---|\n");
    for c in &audit.checks {
        let _ = writeln!(
            out,
            "| {} | {} | {} |",
            c.name,
            c.verdict.as_str(),
            cell(&c.summary)
        );
    }
    out
}

/// One differing entry: summary, printed and derived side by side, the
/// printed terms with units and fitted coefficients, the diagnosis.
fn entry_section(audit: &Audit, e: &EntryReport, out: &mut String) {
    let _ = writeln!(out, "### {} — {}\n", e.name, e.verdict.as_str());
    let _ = writeln!(out, "{}\n", e.summary);
    let printed = printed_latex(audit, &e.name)
        .map(|l| format!("${l}$"))
        .unwrap_or_else(|| "*not printed*".into());
    let derived = audit
        .derived_latex(&e.name)
        .map(|l| format!("${l}$"))
        .unwrap_or_else(|| "*no LaTeX in the generated crate*".into());
    let _ = writeln!(
        out,
        "| {} | derived |\n|---|---|\n| {} | {} |\n",
        printed_in(audit, &e.name),
        cell(&printed),
        cell(&derived)
    );
    if !e.parts.is_empty() {
        let _ = writeln!(
            out,
            "| term | as printed | unit | fitted coefficient |\n|---|---|---|---|"
        );
        for p in &e.parts {
            let coef = match &p.repair {
                Some(m) => format!("{} × {m}", coefficient_cell(p.coefficient)),
                None => coefficient_cell(p.coefficient),
            };
            let _ = writeln!(
                out,
                "| {} | ${}$ | {} | {} |",
                p.label,
                cell(&p.latex),
                p.unit.text(),
                cell(&coef)
            );
        }
        let _ = writeln!(out);
    }
    let _ = writeln!(out, "Diagnosis:\n");
    for f in &e.diagnosis {
        let _ = writeln!(out, "- {}", f.text());
    }
    let _ = writeln!(out);
}

/// The whole report.
pub fn render(audit: &Audit) -> String {
    let mut out = String::new();
    let c = &audit.config;
    let _ = writeln!(out, "# Audit of {}\n", audit.claims.title);
    let printed = audit
        .claims
        .report
        .printed
        .clone()
        .unwrap_or_else(|| format!("the claims file `{}`", audit.claims.path));
    let _ = writeln!(
        out,
        "Printed: {printed}. Derived: the generated model `{}`. \
         Each entry is compared at {} random states and parameter sets (parameters log-uniform between 0.1× and 10× \
         their defaults, inertias independent, angles over a full turn; fixed seed {:#x}), {} more under each single \
         condition tried; \"agrees\" means equal to a relative {:.0e}.\n",
        audit.model(),
        c.samples,
        c.seed,
        c.condition_samples,
        c.tol
    );
    let _ = writeln!(out, "**{}.**\n", tally_line(&audit.entries));
    let _ = writeln!(out, "## Verdicts\n");
    out.push_str(&verdict_table(&audit.entries));
    if !audit.checks.is_empty() {
        let _ = writeln!(out, "\n## Equation-level checks\n");
        out.push_str(&checks_table(audit));
    }
    let _ = writeln!(out, "\n## Entries that differ\n");
    for e in audit
        .entries
        .iter()
        .filter(|e| e.verdict != Verdict::Agrees)
    {
        entry_section(audit, e, &mut out);
    }
    if audit.claims.readings.is_empty() {
        return out;
    }
    let _ = writeln!(out, "## Readings of misprints\n");
    let _ = writeln!(
        out,
        "| where | printed | read as | why |\n|---|---|---|---|"
    );
    for r in &audit.claims.readings {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} |",
            cell(&r.at),
            cell(&r.printed),
            cell(&r.read_as),
            cell(&r.why)
        );
    }
    out
}
