//! The paper's own things: its appendix (26)–(30) as a claims file
//! (`appendix.toml` next to this module, embedded in the binary so `twbr audit`
//! works from any directory); the parts of Section 3 the `paper-section3`
//! checks use, transcribed *as printed* in [`section3`] with the paper's
//! variables in [`vars`]; and those checks, [`checks`].

pub mod checks;
pub mod section3;
pub mod vars;

use crate::claims::Claims;
use std::sync::{Arc, OnceLock};
pub use vars::{vars_at, Vars};

/// The model the appendix is a transcription of.
pub const MODEL: &str = "flexible_twbr";

/// Where the appendix's claims file lives in the repository (and how
/// messages and reports name it).
pub const APPENDIX_PATH: &str = "crates/twbr-audit/src/paper/appendix.toml";

/// The appendix's claims file, as committed.
pub const APPENDIX_TOML: &str = include_str!("appendix.toml");

/// The appendix's claims, read once.
///
/// # Panics
/// Never for the committed file (a test reads it); an edit that breaks it
/// fails that test.
pub fn claims() -> Arc<Claims> {
    static C: OnceLock<Arc<Claims>> = OnceLock::new();
    C.get_or_init(|| {
        Arc::new(
            Claims::parse(APPENDIX_PATH, APPENDIX_TOML, None)
                .unwrap_or_else(|e| panic!("the embedded appendix: {e}")),
        )
    })
    .clone()
}
