//! A standalone LaTeX document (pdflatex, amsmath only): the corrected
//! appendix (26)–(30) from the derived entries (`DERIVED_LATEX` of the
//! generated crate), then each difference from the printed appendix with its
//! diagnosis, the equation-level checks and the readings of misprints.

use super::{equation_of, printed_latex, tally_line};
use crate::claims::{entry_name, EntryKind};
use crate::diagnosis::{EntryReport, PartReport, Verdict};
use crate::Audit;
use std::fmt::Write;

/// Plain text (with the Unicode the reports use) to LaTeX text mode.
pub fn text(s: &str) -> String {
    let mut out = String::new();
    let chars: Vec<char> = s.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let dotted = chars.get(i + 1) == Some(&'\u{307}');
        let math = math_symbol(c);
        if dotted {
            let inner = math.unwrap_or_else(|| c.to_string());
            let _ = write!(out, "$\\dot{{{inner}}}$");
            i += 2;
            continue;
        }
        match c {
            '\\' => out.push_str("\\textbackslash{}"),
            '_' | '&' | '%' | '#' | '$' | '{' | '}' => {
                out.push('\\');
                out.push(c);
            }
            '^' => out.push_str("\\textasciicircum{}"),
            '~' => out.push_str("\\textasciitilde{}"),
            '<' => out.push_str("$<$"),
            '>' => out.push_str("$>$"),
            '|' => out.push_str("$|$"),
            '—' => out.push_str("---"),
            '–' => out.push_str("--"),
            '…' => out.push_str("\\dots{}"),
            '“' | '”' => out.push('"'),
            '’' => out.push('\''),
            'ẋ' => out.push_str("$\\dot{x}$"),
            'ẏ' => out.push_str("$\\dot{y}$"),
            'ṙ' => out.push_str("$\\dot{r}$"),
            'Ẋ' => out.push_str("$\\dot{X}$"),
            c if c.is_ascii() => out.push(c),
            _ => match math {
                Some(m) => {
                    let _ = write!(out, "${m}$");
                }
                None => out.push('?'),
            },
        }
        i += 1;
    }
    out
}

/// Math-mode LaTeX of the non-ASCII symbols the reports use.
fn math_symbol(c: char) -> Option<String> {
    let s = match c {
        'α' => "\\alpha",
        'θ' => "\\theta",
        'φ' => "\\varphi",
        'ω' => "\\omega",
        'λ' => "\\lambda",
        'τ' => "\\tau",
        'Σ' => "\\Sigma",
        '×' => "\\times",
        '·' => "\\cdot",
        '−' => "-",
        '≠' => "\\neq",
        '±' => "\\pm",
        '≈' => "\\approx",
        '≤' => "\\leq",
        '≥' => "\\geq",
        '→' => "\\to",
        '½' => "\\tfrac12",
        '²' => "^2",
        'ᵀ' => "^{T}",
        'ₖ' => "_k",
        'ₓ' => "_{\\times}",
        '₀' => "_0",
        '₁' => "_1",
        '₂' => "_2",
        '₃' => "_3",
        '₄' => "_4",
        '₈' => "_8",
        c if c.is_ascii_alphanumeric() => return Some(c.to_string()),
        _ => return None,
    };
    Some(s.to_string())
}

/// Math LaTeX split into lines of a `multline*`: `\left(`…`\right)` pairs
/// outside braces become `\bigl(`…`\bigr)` so that the expression can be
/// broken before any `+` or `-` outside braces once a line is long.
pub fn broken(math: &str, width: usize) -> Vec<String> {
    // Pass 1: \left/\right at brace depth 0 → \bigl/\bigr.
    let mut s = String::new();
    let mut depth = 0i32;
    let mut rest = math;
    while let Some(c) = rest.chars().next() {
        if depth == 0 && rest.starts_with("\\left") {
            s.push_str("\\bigl");
            rest = &rest[5..];
            continue;
        }
        if depth == 0 && rest.starts_with("\\right") {
            s.push_str("\\bigr");
            rest = &rest[6..];
            continue;
        }
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            _ => {}
        }
        s.push(c);
        rest = &rest[c.len_utf8()..];
    }
    // Pass 2: break before a binary + or - at brace depth 0.
    let mut lines = Vec::new();
    let mut line = String::new();
    depth = 0;
    let bytes: Vec<char> = s.chars().collect();
    for (i, &c) in bytes.iter().enumerate() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            _ => {}
        }
        let binary = (c == '+' || c == '-') && i > 0 && bytes[i - 1] == ' ';
        if depth == 0 && binary && line.chars().count() >= width {
            lines.push(line.trim_end().to_string());
            line = String::new();
        }
        line.push(c);
    }
    if !line.trim().is_empty() {
        lines.push(line.trim_end().to_string());
    }
    lines
}

/// `lhs = rhs` as an `equation*`, or a `multline*` when `rhs` is long.
fn equation(out: &mut String, lhs: &str, rhs: &str) {
    let lines = broken(rhs, 80);
    if lines.len() <= 1 {
        let _ = writeln!(
            out,
            "\\begin{{equation*}}\n{lhs} = {rhs}\n\\end{{equation*}}"
        );
    } else {
        let _ = writeln!(
            out,
            "\\begin{{multline*}}\n{lhs} = {}\n\\end{{multline*}}",
            lines.join(" \\\\\n")
        );
    }
}

/// The math symbol of an entry name: `m13` → `m_{13}`, `se2` → `(SE\,u)_{2}`.
fn symbol(name: &str) -> String {
    let (head, digits) = name.split_at(
        name.find(|c: char| c.is_ascii_digit())
            .unwrap_or(name.len()),
    );
    match head {
        "se" => format!("(SE\\,u)_{{{digits}}}"),
        h => format!("{h}_{{{digits}}}"),
    }
}

/// The standalone document.
pub fn render(audit: &Audit) -> String {
    let mut out = String::new();
    front_matter(audit, &mut out);
    verdicts_section(audit, &mut out);
    corrected_appendix(audit, &mut out);
    out.push_str("\\section*{Differences from the printed appendix}\n");
    for e in audit
        .entries
        .iter()
        .filter(|e| e.verdict != Verdict::Agrees)
    {
        difference(audit, e, &mut out);
    }
    checks_section(audit, &mut out);
    readings_section(audit, &mut out);
    out.push_str("\\end{document}\n");
    out
}

/// The preamble, the title and the introduction (from the claims file's
/// `[report]` wording when it gives one).
fn front_matter(audit: &Audit, out: &mut String) {
    out.push_str(
        "\\documentclass[10pt,a4paper]{article}\n\\usepackage{amsmath,amssymb}\n\
         \\usepackage[margin=2cm]{geometry}\n\\usepackage{array}\n\\allowdisplaybreaks\n\\setlength{\\parindent}{0pt}\n\
         \\setlength{\\parskip}{4pt}\n",
    );
    let claims = &audit.claims;
    let title = claims
        .report
        .latex_title
        .clone()
        .unwrap_or_else(|| format!("Corrected equations: {}", text(&claims.title)));
    let _ = writeln!(out, "\\title{{{title}}}");
    out.push_str("\\author{Generated by \\texttt{twbr audit --format latex}}\n\\date{}\n\\begin{document}\n\\maketitle\n\n");
    let intro = claims.report.latex_intro.clone().unwrap_or_else(|| {
        format!(
            "The derived entries come from the model {{model}}, derived symbolically and simplified; \
             the printed entries are those of the claims file \\texttt{{{}}}. Verdicts: {{verdicts}}.",
            text(&claims.path)
        )
    });
    let _ = writeln!(
        out,
        "{}\n",
        intro
            .replace("{model}", &text(audit.model()))
            .replace("{verdicts}", &text(&tally_line(&audit.entries)))
    );
}

/// The verdict table: entry, verdict, summary.
fn verdicts_section(audit: &Audit, out: &mut String) {
    out.push_str("\\section*{Verdicts}\n\\begin{tabular}{l l p{12cm}}\n\\textbf{entry} & \\textbf{verdict} & \\textbf{summary}\\\\\n\\hline\n");
    for e in &audit.entries {
        let _ = writeln!(
            out,
            "${}$ & {} & {}\\\\",
            symbol(&e.name),
            e.verdict.as_str(),
            text(&e.summary)
        );
    }
    out.push_str("\\end{tabular}\n\n");
}

/// The corrected appendix: m, f and SE·u as the derivation gives them, each
/// family's definition followed by its derived entries.
fn corrected_appendix(audit: &Audit, out: &mut String) {
    out.push_str("\\section*{Corrected appendix}\n");
    let nk = audit.claims.model.info().quasi_velocities.len();
    let rows: Vec<String> = (0..nk)
        .map(|i| {
            (0..nk)
                .map(|j| symbol(&entry_name(EntryKind::M(i.min(j), i.max(j)), nk)))
                .collect::<Vec<_>>()
                .join(" & ")
        })
        .collect();
    let _ = writeln!(
        out,
        "\\begin{{equation*}}\\mathbf{{m}}(\\mathbf{{q}}) = \\mathbf{{S}}\\mathbf{{M}}(\\mathbf{{q}})\\mathbf{{S}}^{{\\mathrm{{T}}}} = \\begin{{pmatrix}} {} \\end{{pmatrix}}{}\\end{{equation*}}",
        rows.join(" \\\\ "),
        tag(audit, "m")
    );
    derived_entries(audit, "m", out);
    let list = |f: &dyn Fn(usize) -> String| (1..=nk).map(f).collect::<Vec<_>>().join("\\ ");
    let _ = writeln!(
        out,
        "\\begin{{equation*}}\\mathbf{{f}}(\\mathbf{{q}}, \\dot{{\\mathbf{{q}}}}_r) = -\\mathbf{{S}}[\\mathbf{{M}}(\\mathbf{{q}})\\dot{{\\mathbf{{S}}}}^T\\dot{{\\mathbf{{q}}}}_r + \\mathbf{{V}}(\\mathbf{{q}}, \\dot{{\\mathbf{{q}}}})] = ({})^T{}\\end{{equation*}}",
        list(&|i| format!("f_{i}")),
        tag(audit, "f")
    );
    derived_entries(audit, "f", out);
    let _ = writeln!(
        out,
        "\\begin{{equation*}}SE(\\mathbf{{q}})\\mathbf{{u}} = ({})^T{}\\end{{equation*}}",
        list(&|i| format!("(SE\\,u)_{i}")),
        tag(audit, "se")
    );
    derived_entries(audit, "se", out);
}

/// ` \tag{(26)}` for a family the claims file labels, or "".
fn tag(audit: &Audit, family: &str) -> String {
    audit
        .claims
        .report
        .tags
        .get(family)
        .map(|t| format!(" \\tag{{{t}}}"))
        .unwrap_or_default()
}

/// One equation per derived entry whose name starts with `family`.
fn derived_entries(audit: &Audit, family: &str, out: &mut String) {
    for (name, latex) in audit
        .derived_latex
        .iter()
        .filter(|(n, _)| n.starts_with(family))
    {
        equation(out, &symbol(name), latex);
    }
}

/// One differing entry: its summary, printed and derived, the printed terms
/// with their units and fitted coefficients, and the diagnosis.
fn difference(audit: &Audit, e: &EntryReport, out: &mut String) {
    let _ = writeln!(
        out,
        "\\subsection*{{${}$ --- {}}}",
        symbol(&e.name),
        e.verdict.as_str()
    );
    let _ = writeln!(out, "{}\n", text(&e.summary));
    match printed_latex(audit, &e.name) {
        Some(p) => {
            let eq = equation_of(audit, &e.name);
            let sep = if eq.is_empty() { "" } else { " " };
            let _ = writeln!(out, "Printed{sep}{eq}:");
            equation(out, &symbol(&e.name), p);
        }
        None => out.push_str("Not printed.\n\n"),
    }
    if let Some(d) = audit.derived_latex(&e.name) {
        out.push_str("Derived:\n");
        equation(out, &symbol(&e.name), d);
    }
    if !e.parts.is_empty() {
        out.push_str("Printed terms: ");
        let terms: Vec<String> = e.parts.iter().map(printed_term).collect();
        out.push_str(&terms.join("; "));
        out.push_str(".\n\n");
    }
    out.push_str("\\begin{itemize}\n");
    for f in &e.diagnosis {
        let _ = writeln!(out, "\\item {}", text(&f.text()));
    }
    out.push_str("\\end{itemize}\n\n");
}

/// A printed term: label, LaTeX, unit, fitted coefficient and unit repair.
fn printed_term(p: &PartReport) -> String {
    let c = super::coefficient_cell(p.coefficient);
    let r = p
        .repair
        .as_ref()
        .map(|m| format!(" $\\times$ {}", text(m)))
        .unwrap_or_default();
    format!(
        "{}: ${}$ [{}], fitted {}{}",
        p.label,
        p.latex,
        text(&p.unit.text()),
        text(&c),
        r
    )
}

/// The equation-level checks, when there are any.
fn checks_section(audit: &Audit, out: &mut String) {
    if audit.checks.is_empty() {
        return;
    }
    out.push_str("\\section*{Equation-level checks}\n\\begin{itemize}\n");
    for c in &audit.checks {
        let _ = writeln!(
            out,
            "\\item \\texttt{{{}}} ({}): {}",
            text(&c.name),
            c.verdict.as_str(),
            text(&c.summary)
        );
    }
    out.push_str("\\end{itemize}\n\n");
}

/// How each misprint was read, when the claims file lists any.
fn readings_section(audit: &Audit, out: &mut String) {
    let readings = &audit.claims.readings;
    if readings.is_empty() {
        return;
    }
    out.push_str("\\section*{Readings of misprints}\n\\begin{itemize}\n");
    for r in readings {
        let _ = writeln!(
            out,
            "\\item {}: printed {}; read as {}. {}",
            text(&r.at),
            text(&r.printed),
            text(&r.read_as),
            text(&r.why)
        );
    }
    out.push_str("\\end{itemize}\n");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_text() {
        assert_eq!(text("a_b & 50%"), "a\\_b \\& 50\\%");
        assert_eq!(text("θ̇ × 2"), "$\\dot{\\theta}$ $\\times$ 2");
        assert_eq!(text("ẋ"), "$\\dot{x}$");
    }

    #[test]
    fn breaks_long_expressions_outside_braces() {
        let l = broken("a + \\left(b + c\\right) + \\frac{d + e}{2} - f", 2);
        assert_eq!(
            l,
            vec!["a", "+ \\bigl(b", "+ c\\bigr)", "+ \\frac{d + e}{2}", "- f"]
        );
        assert_eq!(
            broken("\\sin{\\left(x \\right)}", 1),
            vec!["\\sin{\\left(x \\right)}"]
        );
    }
}
