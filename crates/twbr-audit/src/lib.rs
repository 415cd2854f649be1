//! Audit of the paper's appendix (26)–(30) against the derived model.
//!
//! - [`paper`]: the appendix and the checked parts of Section 3, transcribed
//!   as printed, term by term, with every reading of a misprint;
//! - [`diagnosis`]: the paper-independent engine that compares a derived
//!   entry with printed terms at random samples and says how they differ;
//! - [`sampling`], [`units`]: the sample space and the dimensions;
//! - [`compare`]: flexible_twbr's space and entries (derived vs printed);
//! - [`checks`]: the equation-level checks of Section 3;
//! - [`report`]: Markdown, LaTeX and JSON.
//!
//! [`run`] does it all; `twbr audit` prints the result.

#![forbid(unsafe_code)]

pub mod checks;
pub mod compare;
pub mod diagnosis;
pub mod paper;
pub mod report;
pub mod sampling;
pub mod units;

use diagnosis::{Config, EntryReport};

/// Everything the audit found.
#[derive(Debug, Clone)]
pub struct Audit {
    /// One report per entry, in [`compare::ENTRY_NAMES`] order.
    pub entries: Vec<EntryReport>,
    /// The equation-level checks.
    pub checks: Vec<checks::Check>,
    /// The sampling sizes, seed and tolerance used.
    pub config: Config,
    /// The derived entries in LaTeX, from the generated crate.
    pub derived_latex: &'static [(&'static str, &'static str)],
}

impl Audit {
    /// The derived LaTeX of an entry.
    pub fn derived_latex(&self, name: &str) -> Option<&'static str> {
        self.derived_latex
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, l)| *l)
    }
}

/// Runs the audit of the appendix against flexible_twbr.
pub fn run(config: &Config) -> Audit {
    let model = compare::model();
    let space = compare::space(model.info());
    let entries = diagnosis::audit(&space, &compare::entries(model), config);
    let checks = checks::run(model, &space, config.seed, config.condition_samples.max(20));
    Audit {
        entries,
        checks,
        config: *config,
        derived_latex: twbr_model::flexible_twbr::DERIVED_LATEX,
    }
}
