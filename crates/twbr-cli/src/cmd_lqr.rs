//! `twbr lqr`: the LQR gain on the design model (cyclic coordinates dropped) at one
//! operating point, with the closed-loop eigenvalues and the Riccati residual, as JSON.

use crate::args::{DesignArgs, ModelArgs, PointArgs};
use crate::error::{CliError, CliResult};
use crate::output::{check_json, eigen_json, rows};
use clap::Args;
use serde_json::json;
use twbr_control::lqr::LqrDesign;
use twbr_model::DynModel;

/// Arguments of `twbr lqr`.
#[derive(Args, Debug)]
pub struct LqrArgs {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    point: PointArgs,
    /// Design at the point `twbr trim` finds with its defaults, instead of --q/--qr-dot/--u.
    #[arg(long)]
    trimmed: bool,
    #[command(flatten)]
    design: DesignArgs,
}

/// The design as JSON.
pub fn design_json(model: &dyn DynModel, d: &LqrDesign) -> serde_json::Value {
    let info = model.info();
    json!({
        "model": info.name,
        "state": d.model.names,
        "dropped": d.model.dropped.iter().map(|&i| info.coordinates[i].name).collect::<Vec<_>>(),
        "inputs": d.inputs,
        "point": {"q": d.point.q, "qr_dot": d.point.qr_dot, "u": d.point.u},
        "k": rows(&d.k),
        "closed_loop_eigenvalues": eigen_json(d.closed_loop()),
        "riccati_residual": d.care.residual,
        "q_weights": d.q.diagonal().as_slice(),
        "r_weights": d.r.diagonal().as_slice(),
    })
}

/// Runs `twbr lqr`.
pub fn run(a: LqrArgs) -> CliResult {
    let (model, p) = a.model.load()?;
    let op = if a.trimmed {
        if a.point.q.is_some() || a.point.qr_dot.is_some() || a.point.u.is_some() {
            return Err(CliError::usage(
                "--trimmed designs at the trimmed point; do not give --q, --qr-dot or --u",
            ));
        }
        crate::cmd_trim::solve(model, p.values(), &[], &[], None)?.point
    } else {
        a.point.parse(model)?
    };
    let d = a.design.design(model, p.values(), &op)?;
    let out = design_json(model, &d);
    check_json("lqr", &out)?;
    crate::output::print(&format!("{out}\n"))
}
