//! Equation-level check suites: checks beyond the entries of (26)–(30), each a
//! named verdict with a summary, run when a claims file asks for the suite by
//! name (`checks = ["…"]`).
//!
//! A suite is a [`Suite`] value in the module that owns it (the paper's Section 3
//! is [`crate::paper::checks::SECTION3`]); [`SUITES`] is the registry the claims
//! parser validates names against. What a suite needs of a claims file (its
//! model, an `[S]` table, …) the suite checks itself, in [`Suite::requires`].

use crate::claims::Claims;

/// A named suite of equation-level checks.
pub struct Suite {
    /// The name a claims file asks for it by, e.g. `paper-section3`.
    pub name: &'static str,
    /// What a claims file asking for the suite must satisfy; the error is one
    /// line, shown after `FILE: checks: `.
    pub requires: fn(&Claims) -> Result<(), String>,
    /// Runs every check of the suite at `n` samples of the claims' space (from
    /// `seed`).
    pub run: fn(&Claims, u64, usize) -> Vec<Check>,
}

impl std::fmt::Debug for Suite {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name)
    }
}

impl PartialEq for Suite {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

/// Every check suite a claims file can ask for.
pub const SUITES: &[&Suite] = &[&crate::paper::checks::SECTION3];

/// The suite of this name, if registered.
pub fn suite(name: &str) -> Option<&'static Suite> {
    SUITES.iter().copied().find(|s| s.name == name)
}

/// The names of the registered suites, for a message.
pub fn known() -> String {
    SUITES.iter().map(|s| s.name).collect::<Vec<_>>().join(", ")
}

/// The verdict of a check.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CheckVerdict {
    /// The equation is consistent.
    Agrees,
    /// It is not.
    Differs,
}

impl CheckVerdict {
    /// `agrees` or `differs`.
    pub fn as_str(&self) -> &'static str {
        match self {
            CheckVerdict::Agrees => "agrees",
            CheckVerdict::Differs => "differs",
        }
    }

    /// `Agrees` when `ok`.
    pub fn of(ok: bool) -> Self {
        if ok {
            CheckVerdict::Agrees
        } else {
            CheckVerdict::Differs
        }
    }
}

/// One equation-level check.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// Its name, e.g. `eq17-rolling`.
    pub name: String,
    /// Its verdict.
    pub verdict: CheckVerdict,
    /// What was computed and found.
    pub summary: String,
}
