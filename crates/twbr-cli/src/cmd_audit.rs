//! `twbr audit`: a claims file (default: the paper's appendix (26)–(30),
//! `crates/twbr-audit/src/paper/appendix.toml`, embedded) against the derivation of its
//! model, as Markdown (default), a standalone LaTeX document or JSON (see
//! crates/twbr-audit).

use crate::error::{CliError, CliResult};
use clap::{Args, ValueEnum};
use std::io::Write;
use std::path::Path;

/// Report formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Verdict table, checks, one section per differing entry.
    Markdown,
    /// Standalone LaTeX document with the corrected appendix (pdflatex).
    Latex,
    /// {"entries": [...], "checks": [...]}.
    Json,
}

/// Arguments of `twbr audit`.
#[derive(Args, Debug)]
pub struct AuditArgs {
    /// Report format.
    #[arg(long, value_enum, default_value_t = Format::Markdown)]
    format: Format,
    /// Write the report to FILE (atomically) instead of standard output.
    #[arg(long, value_name = "FILE")]
    out: Option<String>,
    /// The claims file to audit [default: the paper's appendix, embedded].
    #[arg(long, value_name = "FILE.toml")]
    claims: Option<String>,
    /// The model to audit against [default: the claims file's]; must be the file's model.
    #[arg(long, value_name = "NAME")]
    model: Option<String>,
}

/// The claims `--claims`/`--model` select: a file, or the paper's appendix.
pub fn claims_of(
    claims: Option<&str>,
    model: Option<&str>,
) -> CliResult<std::sync::Arc<twbr_audit::claims::Claims>> {
    if let Some(m) = model {
        crate::args::find_model(m)?;
    }
    match (claims, model) {
        (Some(path), m) => twbr_audit::claims::Claims::load(path, m)
            .map(std::sync::Arc::new)
            .map_err(|e| CliError::usage(e.to_string())),
        (None, Some(m)) if m != twbr_audit::paper::MODEL => Err(CliError::usage(format!(
            "--model {m}: give --claims FILE; without it the claims are the paper's appendix ({}), about model {}",
            twbr_audit::paper::APPENDIX_PATH,
            twbr_audit::paper::MODEL
        ))),
        (None, _) => Ok(twbr_audit::paper::claims()),
    }
}

/// Renders the audit of some claims in a format.
pub fn render(claims: std::sync::Arc<twbr_audit::claims::Claims>, format: Format) -> String {
    let audit = twbr_audit::run_claims(claims, &twbr_audit::diagnosis::Config::default());
    match format {
        Format::Markdown => twbr_audit::report::markdown::render(&audit),
        Format::Latex => twbr_audit::report::latex::render(&audit),
        Format::Json => twbr_audit::report::json::render(&audit),
    }
}

/// Checks that `--out` can be written before the audit runs.
fn check_out(path: &str) -> CliResult {
    let p = Path::new(path);
    if path.is_empty() || p.is_dir() {
        return Err(CliError::usage(format!("--out {path}: not a file name")));
    }
    let dir = p
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if !dir.is_dir() {
        return Err(CliError::usage(format!(
            "--out {path}: directory {} does not exist",
            dir.display()
        )));
    }
    Ok(())
}

/// Runs `twbr audit`.
pub fn run(a: AuditArgs) -> CliResult {
    let claims = claims_of(a.claims.as_deref(), a.model.as_deref())?;
    if let Some(path) = &a.out {
        check_out(path)?;
    }
    let text = render(claims, a.format);
    match &a.out {
        Some(path) => crate::output::write_atomically("--out", path, &text),
        None => {
            let mut out = std::io::stdout().lock();
            out.write_all(text.as_bytes())
                .map_err(|e| CliError::failure(format!("stdout: {e}")))
        }
    }
}
