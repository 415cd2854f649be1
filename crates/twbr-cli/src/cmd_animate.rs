//! `twbr animate FILE.csv`: the 3-D animation of a `twbr simulate` run as a self-contained
//! HTML page (and, with `--gif`, an animated GIF), through twbr-anim. The model and its
//! parameters come from the run's sidecar `FILE.run.json`, which `twbr simulate` writes
//! next to each CSV, or from `--model` (then the defaults).

use crate::args::find_model;
use crate::error::{CliError, CliResult};
use crate::params::ParamSet;
use clap::Args;
use std::path::{Path, PathBuf};
use twbr_model::{DynModel, ModelInfo};

/// Default frames per second (of simulated time in the page, of playback in the GIF).
pub const DEFAULT_FPS: f64 = 25.0;

/// Arguments of `twbr animate`.
#[derive(Args, Debug)]
pub struct AnimateArgs {
    /// The CSV of a `twbr simulate` run.
    #[arg(value_name = "FILE.csv")]
    csv: PathBuf,
    /// The model of the run [default: the one named in FILE.run.json].
    #[arg(long, value_name = "NAME")]
    model: Option<String>,
    /// The page [default: FILE.html next to the CSV].
    #[arg(long, value_name = "FILE.html")]
    out: Option<PathBuf>,
    /// Also render an animated GIF (no browser needed).
    #[arg(long, value_name = "FILE.gif")]
    gif: Option<PathBuf>,
    /// Frames per second [default: 25].
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    fps: Option<String>,
    /// Playback speed, simulated seconds per second [default: 1].
    #[arg(long, value_name = "X", allow_hyphen_values = true)]
    speed: Option<String>,
}

/// The sidecar of a CSV: `fall.csv` → `fall.run.json`.
pub fn sidecar_path(csv: &Path) -> PathBuf {
    csv.with_extension("run.json")
}

/// The sidecar of a run: the model, which equations ran, every parameter's value.
pub fn sidecar(
    csv: &Path,
    info: &ModelInfo,
    equations: &str,
    params: &[f64],
) -> (PathBuf, Vec<u8>) {
    let parameters: serde_json::Map<String, serde_json::Value> = info
        .parameters
        .iter()
        .zip(params)
        .map(|(p, v)| (p.name.to_string(), serde_json::json!(v)))
        .collect();
    let doc = serde_json::json!({
        "csv": csv.file_name().map(|n| n.to_string_lossy().into_owned()),
        "model": info.name,
        "equations": equations,
        "parameters": parameters,
    });
    let mut text = serde_json::to_string_pretty(&doc).unwrap_or_default();
    text.push('\n');
    (sidecar_path(csv), text.into_bytes())
}

fn display(p: &Path) -> String {
    p.display().to_string()
}

/// The model and parameters of a run: `--model` (checked against the sidecar if there is
/// one) or the sidecar's.
fn model_of(csv: &Path, model: Option<&str>) -> CliResult<(&'static dyn DynModel, Vec<f64>)> {
    let side = sidecar_path(csv);
    let at = display(&side);
    let doc: Option<serde_json::Value> = match std::fs::read_to_string(&side) {
        Ok(text) => Some(
            serde_json::from_str(&text)
                .map_err(|e| CliError::usage(format!("{at}: not valid JSON: {e}")))?,
        ),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(e) => return Err(CliError::usage(format!("{at}: {e}"))),
    };
    let named = match &doc {
        Some(d) => Some(
            d.get("model")
                .and_then(|m| m.as_str())
                .ok_or_else(|| CliError::usage(format!("{at}: no \"model\" name")))?,
        ),
        None => None,
    };
    let name = match (model, named) {
        (Some(m), Some(n)) if m != n => {
            return Err(CliError::usage(format!(
                "--model {m}: {} is a run of model {n} ({at})",
                display(csv)
            )))
        }
        (Some(m), _) => m,
        (None, Some(n)) => n,
        (None, None) => {
            return Err(CliError::usage(format!(
                "{}: no sidecar {at} naming its model; give --model NAME",
                display(csv)
            )))
        }
    };
    let model = find_model(name)?;
    let mut params = ParamSet::defaults(model.info());
    if let Some(values) = doc.as_ref().and_then(|d| d.get("parameters")) {
        let values = values
            .as_object()
            .ok_or_else(|| CliError::usage(format!("{at}: \"parameters\" is not an object")))?;
        for (k, v) in values {
            let v = v
                .as_f64()
                .ok_or_else(|| CliError::usage(format!("{at}: parameter {k} is not a number")))?;
            params.set(&at, k, v)?;
        }
    }
    Ok((model, params.values().to_vec()))
}

/// The scene of CSV text `text` of `model`; `source` names the CSV in errors and on the page.
pub fn scene(
    model: &dyn DynModel,
    params: &[f64],
    text: &str,
    source: &str,
    fps: f64,
) -> CliResult<twbr_anim::Scene> {
    let bad = |e: String| CliError::usage(format!("{source}: {e}"));
    let (header, rows) = twbr_sim::csv::parse(text).map_err(bad)?;
    let run = twbr_anim::Run::new(model, header, rows).map_err(|e| bad(e.0))?;
    twbr_anim::Scene::new(model, params, &run, source, fps).map_err(|e| bad(e.0))
}

fn positive_number(flag: &str, text: Option<&str>, default: f64) -> CliResult<f64> {
    crate::params::positive(flag, crate::params::number(flag, text, default)?)
}

/// Runs `twbr animate`.
pub fn run(a: AnimateArgs) -> CliResult {
    let fps = positive_number("--fps", a.fps.as_deref(), DEFAULT_FPS)?;
    let speed = positive_number("--speed", a.speed.as_deref(), 1.0)?;
    let source = display(&a.csv);
    let text =
        std::fs::read_to_string(&a.csv).map_err(|e| CliError::usage(format!("{source}: {e}")))?;
    let (model, params) = model_of(&a.csv, a.model.as_deref())?;
    let scene = scene(model, &params, &text, &source, fps)?;
    let page = a.out.unwrap_or_else(|| a.csv.with_extension("html"));
    let mut files = vec![(page, twbr_anim::html::page(&scene, speed).into_bytes())];
    if let Some(g) = a.gif {
        let bytes = twbr_anim::gif::render(&scene, fps, speed)
            .map_err(|e| CliError::usage(format!("{source}: {}", e.0)))?;
        files.push((g, bytes));
    }
    twbr_sim::output::write_files(&files).map_err(crate::error::sim_error)?;
    for w in &scene.warnings {
        eprintln!("twbr: warning: {w}");
    }
    let names: Vec<String> = files.iter().map(|(p, _)| display(p)).collect();
    crate::output::print(&format!(
        "{} ({}, {} frames, t = {}…{} s): wrote {}\n",
        source,
        scene.model,
        scene.frames.len(),
        scene.frames[0].t,
        scene.frames[scene.frames.len() - 1].t,
        names.join(", ")
    ))
}
