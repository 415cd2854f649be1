//! Audit of printed equations of motion (26)–(30) against a derived model.
//!
//! - [`claims`]: a reviewer's claims file — the printed entries in plain
//!   math, for any model — with its expression parser;
//! - [`ClaimedModel`]: the printed equations of a claims file as a
//!   [`twbr_model::DynModel`], for `eval`, `simulate` and control design;
//! - [`paper`]: the paper's appendix as a claims file (embedded), the
//!   parts of Section 3 its checks use, transcribed as printed, and the
//!   checks themselves;
//! - [`diagnosis`]: the paper-independent engine that compares a derived
//!   entry with printed terms at random samples and says how they differ;
//! - [`sampling`], [`units`]: the sample space and the dimensions;
//! - [`compare`]: derived entries next to claimed ones, for any model;
//! - [`checks`]: equation-level check suites, by name (the registry a
//!   claims file's `checks = […]` is validated against); the paper's
//!   Section 3 suite `paper-section3` is [`paper::checks`];
//! - [`report`]: Markdown, LaTeX and JSON.
//!
//! [`run`] audits the paper's appendix; [`run_claims`] any claims file.

#![forbid(unsafe_code)]

pub mod checks;
mod claimed;
pub mod claims;
pub mod compare;
pub mod diagnosis;
pub mod paper;
pub mod report;
pub mod sampling;
pub mod units;

pub use claimed::ClaimedModel;
use claims::Claims;
use diagnosis::{Config, EntryReport};
use std::sync::Arc;

/// Everything the audit found.
#[derive(Debug, Clone)]
pub struct Audit {
    /// The claims audited.
    pub claims: Arc<Claims>,
    /// One report per entry of the model, in [`claims::entry_names`] order.
    pub entries: Vec<EntryReport>,
    /// The equation-level checks the claims file asked for.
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

    /// The name of the model audited.
    pub fn model(&self) -> &'static str {
        self.claims.model.info().name
    }
}

/// Audits the paper's appendix ([`paper::APPENDIX_PATH`]) against flexible_twbr.
pub fn run(config: &Config) -> Audit {
    run_claims(paper::claims(), config)
}

/// Audits a claims file against its model: every entry, and the check
/// suites it asks for.
pub fn run_claims(claims: Arc<Claims>, config: &Config) -> Audit {
    let entries = diagnosis::audit(&claims.space, &compare::entries(&claims), config);
    let mut all_checks = Vec::new();
    for suite in &claims.checks {
        all_checks.extend((suite.run)(
            &claims,
            config.seed,
            config.condition_samples.max(20),
        ));
    }
    Audit {
        derived_latex: compare::derived_latex(claims.model.info().name),
        claims,
        entries,
        checks: all_checks,
        config: *config,
    }
}
