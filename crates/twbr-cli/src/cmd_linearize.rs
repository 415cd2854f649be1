//! `twbr linearize`: A = ∂ẋ/∂x and B = ∂ẋ/∂u of x = [q, q̇r] (21), (24) at one state and
//! input, from the model's `linearize`, with the eigenvalues of A, as JSON.

use crate::args::{names, ModelArgs, PointArgs};
use crate::error::{control_error, CliResult};
use crate::output::{check_json, eigen_json, rows};
use clap::Args;
use nalgebra::Complex;
use serde_json::json;
use twbr_control::design;

/// Arguments of `twbr linearize`.
#[derive(Args, Debug)]
pub struct LinearizeArgs {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    point: PointArgs,
}

/// Runs `twbr linearize`.
pub fn run(a: LinearizeArgs) -> CliResult {
    let (model, p) = a.model.load()?;
    let op = a.point.parse(model)?;
    let lin = design::linearize(model, p.values(), &op).map_err(control_error)?;
    let eig: Vec<Complex<f64>> = lin
        .a
        .clone()
        .complex_eigenvalues()
        .iter()
        .copied()
        .collect();
    let info = model.info();
    let out = json!({
        "model": info.name,
        "state": design::state_names(model),
        "inputs": names(info.inputs),
        "a": rows(&lin.a),
        "b": rows(&lin.b),
        "eigenvalues": eigen_json(&eig),
    });
    check_json("linearize", &out)?;
    crate::output::print(&format!("{out}\n"))
}
