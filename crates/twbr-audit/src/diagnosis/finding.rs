//! What the diagnosis finds about an entry, and how it says it.

use super::fit::coefficient_text;
use super::probe::{Dependence, UnitReading};
use crate::sampling::{Condition, Space};
use crate::units::Dim;

/// A condition, in text and LaTeX.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Cond {
    /// e.g. `j_wxx = j_wzz`.
    pub text: String,
    /// e.g. `J_{wxx} = J_{wzz}`.
    pub latex: String,
}

impl Cond {
    /// The condition `c` on quantities of `s`, written out.
    pub(crate) fn of(c: &Condition, s: &Space) -> Cond {
        Cond {
            text: c.text(s),
            latex: c.latex(s),
        }
    }
}

/// Conditions joined by "or" (each alone suffices).
pub(crate) fn cond_list(cs: &[Cond]) -> String {
    cs.iter()
        .map(|c| c.text.as_str())
        .collect::<Vec<_>>()
        .join(" or ")
}

/// One result of the diagnosis.
#[derive(Debug, Clone, PartialEq)]
pub enum Finding {
    /// derived = factor × printed, for the whole entry.
    WholeFactor {
        /// The constant ratio.
        factor: f64,
    },
    /// The fit derived = Σ cₖ·termₖ.
    Coefficients {
        /// The condition it was fitted under, if any.
        under: Option<Cond>,
        /// (term label, coefficient); `None` when the term vanishes there.
        coefficients: Vec<(String, Option<f64>)>,
        /// Whether the fit is exact.
        exact: bool,
        /// Whether the terms are linearly independent on the samples.
        separable: bool,
        /// Largest residual relative to the entry's size.
        relative_residual: f64,
    },
    /// A term of the wrong dimension made right by a multiplier.
    Repair {
        /// The condition it was found under, if any.
        under: Option<Cond>,
        /// Term label.
        part: String,
        /// The multiplier, e.g. `r_w` or `r0_dot/alpha_dot`.
        multiplier: String,
        /// Its LaTeX.
        multiplier_latex: String,
        /// The fitted coefficient of the repaired term.
        coefficient: f64,
    },
    /// The printed terms explain the derived entry exactly only under these.
    ExactUnder {
        /// Each condition alone suffices.
        conditions: Vec<Cond>,
    },
    /// What no printed term explains.
    MissingTerm {
        /// Largest residual relative to the entry's size.
        relative_size: f64,
        /// What the residual depends on.
        depends_on: Vec<Dependence>,
        /// Its dimension.
        unit: UnitReading,
        /// Single conditions under which it vanishes.
        vanishes_when: Vec<Cond>,
    },
    /// A term whose dimension is not the entry's.
    UnitMismatch {
        /// Term label.
        part: String,
        /// The term's dimension.
        part_unit: Dim,
        /// The entry's dimension (from the derivation).
        entry_unit: Dim,
    },
    /// A term that is a sum of different dimensions.
    NotHomogeneous {
        /// Term label.
        part: String,
    },
    /// When the printed entry is right as printed.
    RightWhen {
        /// For each faulty piece (a term, a repaired term, the missing
        /// residual), the single conditions under which it is harmless.
        components: Vec<(String, Vec<Cond>)>,
        /// One choice of a condition per piece, and whether the printed entry
        /// agrees with the derived one under all of them together.
        verified: Option<(Vec<Cond>, bool)>,
    },
    /// The entry is not printed.
    NotPrinted {
        /// Whether the derived entry is identically zero.
        derived_zero: bool,
        /// What the derived entry depends on.
        depends_on: Vec<Dependence>,
        /// Its dimension.
        unit: UnitReading,
    },
    /// The entry is printed but not derived.
    NotDerived,
}

impl Finding {
    /// A short machine-readable kind.
    pub fn kind(&self) -> &'static str {
        match self {
            Finding::WholeFactor { .. } => "whole_factor",
            Finding::Coefficients { .. } => "coefficients",
            Finding::Repair { .. } => "unit_repair",
            Finding::ExactUnder { .. } => "exact_under",
            Finding::MissingTerm { .. } => "missing_term",
            Finding::UnitMismatch { .. } => "unit_mismatch",
            Finding::NotHomogeneous { .. } => "not_homogeneous",
            Finding::RightWhen { .. } => "right_when",
            Finding::NotPrinted { .. } => "not_printed",
            Finding::NotDerived => "not_derived",
        }
    }

    /// One sentence a reviewer can act on.
    pub fn text(&self) -> String {
        match self {
            Finding::WholeFactor { factor } => format!(
                "whole entry: derived = {} × printed at every sample",
                coefficient_text(*factor)
            ),
            Finding::Coefficients {
                under,
                coefficients,
                exact,
                separable,
                relative_residual,
            } => fit_text(
                under.as_ref(),
                coefficients,
                *exact,
                *separable,
                *relative_residual,
            ),
            Finding::Repair {
                under,
                part,
                multiplier,
                coefficient,
                ..
            } => repair_text(under.as_ref(), part, multiplier, *coefficient),
            Finding::ExactUnder { conditions } => format!(
                "the printed terms fit the derived entry exactly only when {}",
                cond_list(conditions)
            ),
            Finding::MissingTerm {
                relative_size,
                depends_on,
                unit,
                vanishes_when,
            } => missing_term_text(*relative_size, depends_on, unit, vanishes_when),
            Finding::UnitMismatch {
                part,
                part_unit,
                entry_unit,
            } => format!(
                "unit error: term {part} is in {} but the entry is in {} (off by {})",
                part_unit.name(),
                entry_unit.name(),
                entry_unit.per(*part_unit)
            ),
            Finding::NotHomogeneous { part } => {
                format!("unit error: term {part} adds quantities of different dimensions")
            }
            Finding::RightWhen {
                components,
                verified,
            } => right_when_text(components, verified.as_ref()),
            Finding::NotPrinted {
                derived_zero,
                depends_on,
                unit,
            } => not_printed_text(*derived_zero, depends_on, unit),
            Finding::NotDerived => "printed, but the derivation has no such entry".to_string(),
        }
    }
}

/// The fit's sentence: the condition, whether it is exact, each term's
/// coefficient.
fn fit_text(
    under: Option<&Cond>,
    coefficients: &[(String, Option<f64>)],
    exact: bool,
    separable: bool,
    relative_residual: f64,
) -> String {
    let cs: Vec<String> = coefficients
        .iter()
        .map(|(l, c)| match c {
            Some(c) => format!("term {l}: {}", coefficient_text(*c)),
            None => format!("term {l}: vanishes"),
        })
        .collect();
    let under = under
        .map(|c| format!(" under {}", c.text))
        .unwrap_or_default();
    let quality = if exact {
        "exact".to_string()
    } else {
        format!("not exact, residual {relative_residual:.1e} of the entry")
    };
    let sep = if separable {
        ""
    } else {
        "; some terms are not separable on the samples"
    };
    let cs = if cs.is_empty() {
        "no printed terms".to_string()
    } else {
        cs.join(", ")
    };
    format!("fit derived = Σ cₖ·termₖ{under} ({quality}{sep}): {cs}")
}

/// The unit repair's sentence: the multiplier that makes the fit exact.
fn repair_text(under: Option<&Cond>, part: &str, multiplier: &str, coefficient: f64) -> String {
    let under = under
        .map(|c| format!(" (under {})", c.text))
        .unwrap_or_default();
    format!(
        "term {part} has the wrong dimension; {} × {multiplier} × term {part} fits exactly{under}",
        coefficient_text(coefficient)
    )
}

/// The missing term's sentence: its size, unit, dependences and when it
/// vanishes.
fn missing_term_text(
    relative_size: f64,
    depends_on: &[Dependence],
    unit: &UnitReading,
    vanishes_when: &[Cond],
) -> String {
    let deps: Vec<String> = depends_on.iter().map(|d| d.text()).collect();
    let van = if vanishes_when.is_empty() {
        String::new()
    } else {
        format!("; it vanishes when {}", cond_list(vanishes_when))
    };
    format!(
        "a term no printed term explains (up to {relative_size:.2} of the entry, unit {}), depending on {}{van}",
        unit.text(),
        if deps.is_empty() { "nothing sampled".to_string() } else { deps.join(", ") }
    )
}

/// The sentence on when the printed entry is right: when each fault
/// vanishes, and what sampling under one condition per fault showed.
fn right_when_text(
    components: &[(String, Vec<Cond>)],
    verified: Option<&(Vec<Cond>, bool)>,
) -> String {
    let parts: Vec<String> = components
        .iter()
        .map(|(what, cs)| {
            if cs.is_empty() {
                format!("{what}: never")
            } else {
                format!("{what}: when {}", cond_list(cs))
            }
        })
        .collect();
    let all = |cs: &[Cond]| {
        cs.iter()
            .map(|c| c.text.as_str())
            .collect::<Vec<_>>()
            .join(" and ")
    };
    let ver = match verified {
        Some((cs, true)) => format!("; verified: printed = derived when {}", all(cs)),
        Some((cs, false)) => format!("; but printed ≠ derived even when {}", all(cs)),
        None => "; no single conditions make the printed entry right".to_string(),
    };
    format!(
        "the printed entry is right only where each fault vanishes — {}{ver}",
        parts.join("; ")
    )
}

/// The sentence on an entry that is not printed: zero, or what the derived
/// entry depends on.
fn not_printed_text(derived_zero: bool, depends_on: &[Dependence], unit: &UnitReading) -> String {
    if derived_zero {
        "not printed; the derived entry is identically zero".to_string()
    } else {
        let deps: Vec<String> = depends_on.iter().map(|d| d.text()).collect();
        format!(
            "not printed; the derived entry (unit {}) depends on {}",
            unit.text(),
            deps.join(", ")
        )
    }
}
