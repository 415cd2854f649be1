//! `twbr trim`: an operating point with q̈r = 0, solving for the free variables
//! (see twbr_control::trim), as JSON.

use crate::args::{names, ModelArgs};
use crate::error::{control_error, CliError, CliResult};
use crate::output::check_json;
use crate::params::{parse_number, positive};
use clap::Args;
use serde_json::json;
use twbr_control::trim::{self, Trim, TrimOptions, TrimSpec};
use twbr_model::DynModel;

/// Arguments of `twbr trim`.
#[derive(Args, Debug)]
pub struct TrimArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Fix a coordinate, quasi-velocity or input at a value (repeatable), e.g. r0_dot=0.5.
    #[arg(long = "fix", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    fix: Vec<String>,
    /// Solve for a variable (repeatable), optionally from a guess, e.g. x or theta_b1=0.1.
    #[arg(long = "free", value_name = "NAME[=GUESS]", allow_hyphen_values = true)]
    free: Vec<String>,
    /// Convergence tolerance on max |q̈r| (m/s², rad/s²) [default: 1e-10].
    #[arg(long, value_name = "X", allow_hyphen_values = true)]
    tol: Option<String>,
}

/// The trim the flags ask for: the defaults (coordinates the dynamics depend on and the
/// inputs free, the rest 0), then each --fix and --free.
pub fn solve(
    model: &'static dyn DynModel,
    p: &[f64],
    fix: &[String],
    free: &[String],
    tol: Option<&str>,
) -> CliResult<Trim> {
    let mut spec = TrimSpec::defaults(model, p).map_err(control_error)?;
    let mut seen: Vec<String> = Vec::new();
    let mut once = |flag: &str, name: &str| {
        if seen.iter().any(|s| s == name) {
            return Err(CliError::usage(format!(
                "{flag} {name}: {name} is already fixed or freed by another flag"
            )));
        }
        seen.push(name.to_string());
        Ok(())
    };
    for f in fix {
        let (name, value) = f
            .split_once('=')
            .ok_or_else(|| CliError::usage(format!("--fix {f}: expected NAME=VALUE")))?;
        let name = name.trim();
        once("--fix", name)?;
        let v = parse_number(&format!("--fix {name}"), value)?;
        spec.fix(model, name, v)
            .map_err(|e| CliError::usage(format!("--fix: {e}")))?;
    }
    for f in free {
        let (name, guess) = match f.split_once('=') {
            Some((n, g)) => (
                n.trim(),
                Some(parse_number(&format!("--free {}", n.trim()), g)?),
            ),
            None => (f.trim(), None),
        };
        once("--free", name)?;
        spec.release(model, name, guess)
            .map_err(|e| CliError::usage(format!("--free: {e}")))?;
    }
    let mut opts = TrimOptions::default();
    if let Some(t) = tol {
        opts.tol = positive("--tol", parse_number("--tol", t)?)?;
    }
    trim::trim(model, p, &spec, opts).map_err(control_error)
}

/// Runs `twbr trim`.
pub fn run(a: TrimArgs) -> CliResult {
    let (model, p) = a.model.load()?;
    let t = solve(model, p.values(), &a.fix, &a.free, a.tol.as_deref())?;
    let info = model.info();
    let out = json!({
        "model": info.name,
        "q": t.point.q,
        "qr_dot": t.point.qr_dot,
        "u": t.point.u,
        "residual": t.residual,
        "names": {
            "q": names(info.coordinates),
            "qr_dot": names(info.quasi_velocities),
            "u": names(info.inputs),
        },
        "free": t.free,
        "iterations": t.iterations,
    });
    check_json("trim", &out)?;
    crate::output::print(&format!("{out}\n"))
}
