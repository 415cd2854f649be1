//! `twbr models`: the generated models, their coordinates and parameters.

use crate::error::CliResult;
use crate::output::print;
use clap::Args;
use std::fmt::Write;
use twbr_model::MODELS;

/// Arguments of `twbr models`.
#[derive(Args, Debug)]
pub struct ModelsArgs {
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
    /// Only this model [default: all].
    #[arg(long)]
    model: Option<String>,
}

/// Runs `twbr models`.
pub fn run(args: ModelsArgs) -> CliResult {
    let models: Vec<&'static dyn twbr_model::DynModel> = match &args.model {
        Some(name) => vec![crate::args::find_model(name)?],
        None => MODELS.to_vec(),
    };
    for m in &models {
        let i = m.info();
        crate::output::check_vector(
            &format!("model {} parameter defaults", i.name),
            &i.default_params(),
        )?;
    }
    if args.json {
        let list: Vec<_> = models
            .iter()
            .map(|m| {
                let i = m.info();
                let syms = |s: &[twbr_model::Symbol]| {
                    s.iter()
                        .map(|s| serde_json::json!({"name": s.name, "unit": s.unit, "meaning": s.meaning}))
                        .collect::<Vec<_>>()
                };
                serde_json::json!({
                    "name": i.name,
                    "title": i.title,
                    "coordinates": syms(i.coordinates),
                    "quasi_velocities": syms(i.quasi_velocities),
                    "inputs": syms(i.inputs),
                    "parameters": i.parameters.iter().map(|p| serde_json::json!({
                        "name": p.name, "unit": p.unit, "default": p.default, "meaning": p.meaning
                    })).collect::<Vec<_>>(),
                })
            })
            .collect();
        return print(&format!("{}\n", serde_json::Value::Array(list)));
    }
    let mut out = String::new();
    for m in &models {
        let i = m.info();
        let _ = writeln!(out, "{} — {}", i.name, i.title);
        let names = |s: &[twbr_model::Symbol]| {
            if s.is_empty() {
                return "none".to_string();
            }
            s.iter().map(|s| s.name).collect::<Vec<_>>().join(", ")
        };
        let _ = writeln!(out, "  coordinates q:       {}", names(i.coordinates));
        let _ = writeln!(out, "  quasi-velocities q̇r: {}", names(i.quasi_velocities));
        let _ = writeln!(out, "  inputs u:            {}", names(i.inputs));
        let _ = writeln!(out, "  parameters:");
        for p in i.parameters {
            let _ = writeln!(
                out,
                "    {:<8} {:>10} {:<8} {}",
                p.name,
                format!("{}", p.default),
                p.unit,
                p.meaning
            );
        }
        let _ = writeln!(out);
    }
    print(&out)
}
