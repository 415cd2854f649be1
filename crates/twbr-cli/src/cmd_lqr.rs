//! `twbr lqr`: the LQR gain on the design model (cyclic coordinates dropped) at one
//! operating point, with the closed-loop eigenvalues and the Riccati residual, as JSON;
//! with `--dt`, the discrete-time LQR for a controller sampled every dt (ZOH).

use crate::args::{DesignArgs, ModelArgs, PointArgs};
use crate::error::{CliError, CliResult};
use crate::output::{check_json, eigen_json, magnitudes_json, rows};
use clap::Args;
use serde_json::json;
use twbr_control::dlqr::DlqrDesign;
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
    /// Design for a controller sampled every DT seconds with a zero-order hold
    /// (discrete-time LQR on the exactly discretised design model).
    #[arg(long, value_name = "DT", allow_hyphen_values = true)]
    dt: Option<String>,
    /// Also write the gain, the operating point and the design state's indices as a C99
    /// header for firmware that calls the generated C library (replaced atomically).
    #[arg(long, value_name = "FILE.h")]
    c_header: Option<String>,
    /// Also print the derivative of each closed-loop eigenvalue with respect to each named
    /// parameter (the gain held fixed) and the largest relative change of each, up or
    /// down, that keeps the loop stable (continuous design only).
    #[arg(long, value_name = "NAME[,NAME…]")]
    sensitivity: Option<String>,
}

use twbr_control::sensitivity::{DOWN_LIMIT, UP_LIMIT};

/// A stable range's end: `{"change": δ, "unstable_beyond": true}`, or the end of the search
/// with `false` when the loop stays stable all the way.
fn range_json(found: Option<f64>, limit: f64) -> serde_json::Value {
    match found {
        Some(d) => json!({"change": d, "unstable_beyond": true}),
        None => json!({"change": limit, "unstable_beyond": false}),
    }
}

/// The sensitivity as JSON: the eigenvalues in the order of `closed_loop_eigenvalues`,
/// and per parameter the derivatives of each and the stable range.
fn sensitivity_json(
    model: &dyn DynModel,
    p: &[f64],
    s: &twbr_control::sensitivity::Sensitivity,
) -> serde_json::Value {
    let info = model.info();
    let mut order: Vec<usize> = (0..s.eigenvalues.len()).collect();
    let e = &s.eigenvalues;
    order.sort_by(|&a, &b| {
        e[b].re
            .total_cmp(&e[a].re)
            .then(e[b].im.total_cmp(&e[a].im))
    });
    let mut params = serde_json::Map::new();
    for ps in &s.parameters {
        let d: Vec<[f64; 2]> = order
            .iter()
            .map(|&i| [ps.derivatives[i].re, ps.derivatives[i].im])
            .collect();
        params.insert(
            info.parameters[ps.index].name.into(),
            json!({
                "value": p[ps.index],
                "d_eigenvalues": d,
                "stable_change": {
                    "up": range_json(ps.up, UP_LIMIT),
                    "down": range_json(ps.down, DOWN_LIMIT),
                },
            }),
        );
    }
    json!({
        "eigenvalues": order.iter().map(|&i| [e[i].re, e[i].im]).collect::<Vec<_>>(),
        "parameters": params,
    })
}

/// Parses `--dt`: a positive finite number of seconds.
pub fn parse_dt(text: &str) -> CliResult<f64> {
    let dt = crate::params::parse_number("--dt", text)?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(CliError::usage(format!(
            "--dt {text}: the sampling period must be a positive finite number of seconds"
        )));
    }
    Ok(dt)
}

/// The discrete design as JSON: the continuous design's fields plus `dt`, the design
/// model `a`, `b` (continuous), `a_d`, `b_d`, and the closed-loop eigenvalues of
/// A_d − B_d K with their magnitudes.
pub fn discrete_json(model: &dyn DynModel, d: &DlqrDesign) -> serde_json::Value {
    let info = model.info();
    let cl = d.closed_loop();
    json!({
        "model": info.name,
        "state": d.model.names,
        "dropped": d.model.dropped.iter().map(|&i| info.coordinates[i].name).collect::<Vec<_>>(),
        "inputs": d.inputs,
        "point": {"q": d.point.q, "qr_dot": d.point.qr_dot, "u": d.point.u},
        "dt": d.dt,
        "a": rows(&d.model.a),
        "b": rows(&d.model.b),
        "a_d": rows(&d.a_d),
        "b_d": rows(&d.b_d),
        "k": rows(d.k()),
        "closed_loop_eigenvalues": eigen_json(cl),
        "closed_loop_magnitudes": magnitudes_json(cl),
        "riccati_residual": d.dare.residual,
        "q_weights": d.q.diagonal().as_slice(),
        "r_weights": d.r.diagonal().as_slice(),
    })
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
    if let Some(dt) = &a.dt {
        parse_dt(dt)?;
    }
    let sens = a
        .sensitivity
        .as_deref()
        .map(|list| crate::args::parameter_list("--sensitivity", model, list))
        .transpose()?;
    if sens.is_some() && a.dt.is_some() {
        return Err(CliError::usage(
            "--sensitivity: only for the continuous design (without --dt)",
        ));
    }
    let op = a.point.or_trimmed(a.trimmed, model, p.values())?;
    let (out, kept, k) = match &a.dt {
        Some(dt) => {
            let d = a
                .design
                .design_discrete(model, p.values(), &op, parse_dt(dt)?)?;
            (
                discrete_json(model, &d),
                d.model.kept.clone(),
                d.k().clone(),
            )
        }
        None => {
            let d = a.design.design(model, p.values(), &op)?;
            let mut out = design_json(model, &d);
            if let Some(which) = &sens {
                let s = twbr_control::sensitivity::sensitivity(model, p.values(), &d, which)
                    .map_err(crate::error::control_error)?;
                out["sensitivity"] = sensitivity_json(model, p.values(), &s);
            }
            (out, d.model.kept.clone(), d.k.clone())
        }
    };
    check_json("lqr", &out)?;
    if let Some(path) = &a.c_header {
        let info = model.info();
        let state = twbr_control::design::state_names(model);
        let inputs: Vec<&str> = info.inputs.iter().map(|s| s.name).collect();
        let command: Vec<String> = std::env::args().skip(1).collect();
        let header = crate::gain_header::render(&crate::gain_header::Gain {
            model: info.name,
            state: &state,
            design: &kept,
            x0: &op.x(),
            u0: &op.u,
            inputs: &inputs,
            k: &k,
            dt: a.dt.as_deref().map(parse_dt).transpose()?,
            command: &format!("twbr {}", command.join(" ")),
        });
        crate::output::write_atomically("--c-header", path, &header)?;
    }
    crate::output::print(&format!("{out}\n"))
}
