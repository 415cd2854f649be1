//! The diagnosis engine: compares a derived entry with a printed one, made of
//! labelled terms, at many random samples, and says *how* they differ.
//!
//! It knows nothing of the paper: an entry is a derived function and a list
//! of printed terms, all functions of a sample of a [`Space`]. For an entry
//! that differs it finds, by computation only:
//!
//! 1. a whole-entry factor or sign (`derived / printed` constant);
//! 2. per-term coefficients of the least-squares fit
//!    `derived = Σ cₖ·termₖ` (a ½, 2 or −1 names the faulty term);
//! 3. the dimension of every term by rescaling the base units, and for a term
//!    whose dimension is not its entry's, a *unit repair*: the quantity or
//!    ratio of quantities with the missing dimension that makes the fit exact;
//! 4. single conditions (a quantity zero, or two of the same kind and unit
//!    equal) under which the fit becomes exact, when it is not in general;
//! 5. the residual no printed term explains (a missing term): its size,
//!    dimension, what it depends on and how, and when it vanishes;
//! 6. the conditions under which the printed entry is right as printed,
//!    verified by sampling under them.

mod entry;
pub mod finding;
pub mod fit;
mod fitting;
pub mod probe;
mod residual;

use crate::sampling::Space;
pub use entry::audit_entry;
pub use finding::{Cond, Finding};
pub use fit::{coefficient_text, is_one, simple_fraction};
pub use probe::{Dependence, Eval, UnitReading};

/// One printed term of an entry (a labelled unit such as "f3, term 5").
#[derive(Clone)]
pub struct Part {
    /// Its label within the entry, e.g. `5` or `2b`.
    pub label: String,
    /// Its LaTeX as printed.
    pub latex: String,
    /// Its value at a sample.
    pub eval: Eval,
}

/// One entry to audit.
#[derive(Clone)]
pub struct EntrySpec {
    /// Entry name, e.g. `m13`.
    pub name: String,
    /// The derived value; `None` when the derivation has no such entry.
    pub derived: Option<Eval>,
    /// The printed terms; `None` when the entry is not printed at all, an
    /// empty list when it is printed as 0.
    pub printed: Option<Vec<Part>>,
    /// A magnitude to compare near-zero values against (for example the size
    /// of the whole matrix the entry belongs to); `None` for none.
    pub floor: Option<Eval>,
}

/// Sampling sizes and tolerances.
#[derive(Debug, Clone, Copy)]
pub struct Config {
    /// Seed of the random samples.
    pub seed: u64,
    /// Samples for the comparison and the unconditioned fit.
    pub samples: usize,
    /// Samples under each condition.
    pub condition_samples: usize,
    /// Relative tolerance of "agrees" and of an exact fit.
    pub tol: f64,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            seed: 0x7762_7231,
            samples: 200,
            condition_samples: 40,
            tol: 1e-9,
        }
    }
}

/// The verdict on one entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Printed and derived agree at every sample.
    Agrees,
    /// Printed and derived differ.
    Differs,
    /// Derived, but not printed.
    Missing,
    /// Printed, but not derived.
    Extra,
}

impl Verdict {
    /// `agrees`, `differs`, `missing` or `extra`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Verdict::Agrees => "agrees",
            Verdict::Differs => "differs",
            Verdict::Missing => "missing",
            Verdict::Extra => "extra",
        }
    }
}
/// What the audit found about one printed term.
#[derive(Debug, Clone, PartialEq)]
pub struct PartReport {
    /// Label, e.g. `2b`.
    pub label: String,
    /// LaTeX as printed.
    pub latex: String,
    /// Its dimension.
    pub unit: UnitReading,
    /// Its coefficient in the chosen fit, if any.
    pub coefficient: Option<f64>,
    /// A multiplier that repairs its dimension, if one was found.
    pub repair: Option<String>,
}

/// Everything the audit found about one entry.
#[derive(Debug, Clone, PartialEq)]
pub struct EntryReport {
    /// Entry name.
    pub name: String,
    /// Verdict.
    pub verdict: Verdict,
    /// One line for the verdict table.
    pub summary: String,
    /// Number of samples compared.
    pub samples: usize,
    /// Largest |derived − printed| relative to the entry's size.
    pub max_relative_deviation: Option<f64>,
    /// The entry's dimension (from the derivation).
    pub unit: UnitReading,
    /// The printed terms.
    pub parts: Vec<PartReport>,
    /// The findings, most telling first.
    pub diagnosis: Vec<Finding>,
}
/// Audits every entry.
pub fn audit(space: &Space, entries: &[EntrySpec], cfg: &Config) -> Vec<EntryReport> {
    entries.iter().map(|e| audit_entry(space, e, cfg)).collect()
}

#[cfg(test)]
mod tests;
