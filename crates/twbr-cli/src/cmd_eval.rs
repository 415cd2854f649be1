//! `twbr eval`: m(q), f(q, q̇r) and SE(q) at given states, as JSON.

use crate::args::{find_model, Source};
use crate::error::{CliError, CliResult};
use crate::output::{check_finite, check_matrix, check_vector, rows};
use crate::params::{json_vector, parse_vector, ParamSet};
use clap::Args;
use serde_json::{json, Value};
use std::io::BufRead;
use twbr_model::DynModel;

/// Arguments of `twbr eval`.
#[derive(Args, Debug)]
pub struct EvalArgs {
    /// Generated model to evaluate (see `twbr models`).
    #[arg(long, default_value = "flexible_twbr")]
    model: String,
    /// Derived equations, or the appendix as printed.
    #[arg(long, value_enum, default_value_t = Source::Derived)]
    source: Source,
    /// Evaluate the printed equations of a claims file instead (see `twbr audit`).
    #[arg(long, value_name = "FILE.toml")]
    claims: Option<String>,
    /// JSON file with any subset of the parameters, e.g. {"k": 30}.
    #[arg(long, value_name = "FILE.json")]
    params: Option<String>,
    /// Override one parameter (repeatable), applied after --params.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Generalized coordinates q, comma-separated.
    #[arg(long, allow_hyphen_values = true)]
    q: Option<String>,
    /// Quasi-velocities q̇r, comma-separated.
    #[arg(long = "qr-dot", allow_hyphen_values = true)]
    qr_dot: Option<String>,
    /// Read JSON Lines {"q": [..], "qr_dot": [..], "params": {..}} on stdin; one result line each.
    #[arg(long)]
    batch: bool,
    /// Evaluate the generated code in double precision, or its single-precision version
    /// (the model's `single` module: states and parameters rounded to f32, every
    /// operation in f32).
    #[arg(long, value_enum, default_value_t = Precision::F64)]
    precision: Precision,
}

/// The scalar type of the generated code `twbr eval` runs.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    /// f64, the generated model's own functions.
    F64,
    /// f32, its `single` module.
    F32,
}

/// The generated model in the precision asked for; printed equations come in f64 only.
fn in_precision(model: &'static dyn DynModel, a: &EvalArgs) -> CliResult<&'static dyn DynModel> {
    if a.precision == Precision::F64 {
        return Ok(model);
    }
    if a.claims.is_some() || a.source == Source::Paper {
        return Err(CliError::usage(
            "--precision f32 evaluates the generated code; printed equations (--claims, \
             --source paper) are evaluated in f64 only",
        ));
    }
    model.single_precision().ok_or_else(|| {
        CliError::usage(format!(
            "--precision f32: model {} has no single-precision code",
            model.info().name
        ))
    })
}

/// Evaluates one state: derived, or the claims' printed equations. An entry
/// that is not finite (an overflow) is an error naming it (exit code 1), never
/// a printed `null`; `null` stands only for an entry the claims do not give.
fn evaluate(
    model: &'static dyn DynModel,
    claims: Option<&twbr_audit::claims::Claims>,
    q: &[f64],
    qr_dot: &[f64],
    p: &ParamSet,
) -> CliResult<Value> {
    match claims {
        None => {
            let fail = |e: twbr_model::ModelError| CliError::usage(e.to_string());
            let m = model.mass_matrix(q, p.values()).map_err(fail)?;
            let f = model.forces(q, qr_dot, p.values()).map_err(fail)?;
            let se = model.input_matrix(q, p.values()).map_err(fail)?;
            check_matrix("m", &m)?;
            check_vector("f", f.as_slice())?;
            check_matrix("se", &se)?;
            Ok(json!({"m": rows(&m), "f": f.as_slice(), "se": rows(&se)}))
        }
        // Entries the claims do not give are null; SE rows up to the last claimed.
        Some(c) => {
            let e = c.evaluate(q, qr_dot, p.values()).map_err(CliError::usage)?;
            let m_claimed = e.m.iter().enumerate().flat_map(|(i, r)| {
                r.iter()
                    .enumerate()
                    .filter_map(move |(j, x)| x.map(|x| ([i, j], x)))
            });
            check_finite("m", m_claimed)?;
            check_finite(
                "f",
                e.f.iter()
                    .enumerate()
                    .filter_map(|(i, x)| x.map(|x| ([i], x))),
            )?;
            let se_claimed = e.se.iter().enumerate().flat_map(|(i, r)| {
                r.iter()
                    .flatten()
                    .enumerate()
                    .map(move |(j, x)| ([i, j], *x))
            });
            check_finite("se", se_claimed)?;
            Ok(json!({"m": e.m, "f": e.f, "se": e.se}))
        }
    }
}

/// The claims to evaluate: `--claims FILE`, or the paper's for `--source paper`.
fn claims_of(
    model: &'static dyn DynModel,
    a: &EvalArgs,
) -> CliResult<Option<std::sync::Arc<twbr_audit::claims::Claims>>> {
    let name = model.info().name;
    match (&a.claims, a.source) {
        (Some(_), Source::Paper) => Err(CliError::usage(
            "--source paper is the paper's claims file; do not also give --claims",
        )),
        (Some(path), _) => twbr_audit::claims::Claims::load(path, Some(name))
            .map(|c| Some(std::sync::Arc::new(c)))
            .map_err(|e| CliError::usage(e.to_string())),
        (None, Source::Paper) if name != twbr_audit::paper::MODEL => Err(CliError::usage(format!(
            "--source paper: the paper's appendix is a transcription of model {}, not {name}",
            twbr_audit::paper::MODEL,
        ))),
        (None, Source::Paper) => Ok(Some(twbr_audit::paper::claims())),
        (None, Source::Derived) => Ok(None),
    }
}

/// Runs `twbr eval`.
pub fn run(a: EvalArgs) -> CliResult {
    let model = find_model(&a.model)?;
    let claims = claims_of(model, &a)?;
    let model = in_precision(model, &a)?;
    let info = model.info();
    let base = ParamSet::from_flags(info, a.params.as_deref(), &a.set)?;
    let q_names: Vec<&str> = info.coordinates.iter().map(|s| s.name).collect();
    let qr_names: Vec<&str> = info.quasi_velocities.iter().map(|s| s.name).collect();
    if !a.batch {
        let q = parse_vector(
            "--q",
            a.q.as_deref()
                .ok_or_else(|| CliError::usage("--q is required (or use --batch)"))?,
            &q_names,
        )?;
        let qr_dot = parse_vector(
            "--qr-dot",
            a.qr_dot
                .as_deref()
                .ok_or_else(|| CliError::usage("--qr-dot is required (or use --batch)"))?,
            &qr_names,
        )?;
        let out = evaluate(model, claims.as_deref(), &q, &qr_dot, &base)?;
        return crate::output::print(&format!("{out}\n"));
    }
    if a.q.is_some() || a.qr_dot.is_some() {
        return Err(CliError::usage(
            "--batch reads states from stdin; do not give --q or --qr-dot",
        ));
    }
    // Results are collected first so that a bad line leaves no partial output.
    let stdin = std::io::stdin();
    let mut lines_out = Vec::new();
    for (n, line) in stdin.lock().lines().enumerate() {
        let n = n + 1;
        let line =
            line.map_err(|e| CliError::usage(format!("stdin line {n}: cannot read: {e}")))?;
        if line.trim().is_empty() {
            continue;
        }
        let v: Value = serde_json::from_str(&line)
            .map_err(|e| CliError::usage(format!("stdin line {n}: not valid JSON: {e}")))?;
        let obj = v
            .as_object()
            .ok_or_else(|| CliError::usage(format!("stdin line {n}: expected a JSON object")))?;
        for key in obj.keys() {
            if !matches!(key.as_str(), "q" | "qr_dot" | "params") {
                return Err(CliError::usage(format!(
                    "stdin line {n}: unknown field '{key}' (expected q, qr_dot, params)"
                )));
            }
        }
        let field = |k: &str| {
            obj.get(k)
                .ok_or_else(|| CliError::usage(format!("stdin line {n}: missing field '{k}'")))
        };
        let q = json_vector(&format!("stdin line {n}: q"), field("q")?, &q_names)?;
        let qr_dot = json_vector(
            &format!("stdin line {n}: qr_dot"),
            field("qr_dot")?,
            &qr_names,
        )?;
        let mut p = base.clone();
        if let Some(pv) = obj.get("params") {
            p.apply_json(&format!("stdin line {n}: params"), pv)?;
        }
        let out = evaluate(model, claims.as_deref(), &q, &qr_dot, &p)
            .map_err(|e| e.context(&format!("stdin line {n}")))?;
        lines_out.push(out.to_string());
    }
    let mut text = lines_out.join("\n");
    if !text.is_empty() {
        text.push('\n');
    }
    crate::output::print(&text)
}
