//! `twbr kalman`: the steady-state discrete Kalman filter for the design model at one
//! operating point, from chosen design-state measurements, as JSON.

use crate::args::{keep_indices, named_positive, ModelArgs, PointArgs};
use crate::cmd_lqr::parse_dt;
use crate::error::{control_error, CliResult};
use crate::output::{check_json, eigen_json, magnitudes_json, rows};
use clap::Args;
use serde_json::json;
use twbr_control::kalman::{self, KalmanDesign, NoiseSpec};
use twbr_model::DynModel;

/// Arguments of `twbr kalman`.
#[derive(Args, Debug)]
pub struct KalmanArgs {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    point: PointArgs,
    /// Design at the point `twbr trim` finds with its defaults, instead of --q/--qr-dot/--u.
    #[arg(long)]
    trimmed: bool,
    /// Keep a coordinate in the design state although the dynamics do not depend on it
    /// (repeatable), e.g. phi_l to measure a wheel angle.
    #[arg(long = "keep", value_name = "NAME")]
    keep: Vec<String>,
    /// The sampling period in seconds (required).
    #[arg(long, value_name = "DT", allow_hyphen_values = true)]
    dt: String,
    /// Measured design-state entries, comma-separated or repeated, e.g.
    /// theta_b1,theta_b1_dot (an IMU) or r0_dot,alpha_dot (wheel encoders).
    #[arg(long, value_name = "NAME[,NAME…]", required = true)]
    measure: Vec<String>,
    /// Standard deviation of a measurement's noise (repeatable; one for every measured
    /// entry, in its units), e.g. theta_b1=0.002.
    #[arg(
        long = "sensor-noise",
        value_name = "NAME=SIGMA",
        allow_hyphen_values = true
    )]
    sensor_noise: Vec<String>,
    /// Process noise per sample (repeatable): a design-state entry NAME=SIGMA adds SIGMA²
    /// to that entry's variance each sample; an input NAME=SIGMA is a random torque of
    /// that standard deviation held over the sample (SIGMA² b_d b_dᵀ). Default: every
    /// input with SIGMA = 1.
    #[arg(
        long = "process-noise",
        value_name = "NAME=SIGMA",
        allow_hyphen_values = true
    )]
    process_noise: Vec<String>,
}

/// The filter as JSON.
pub fn kalman_json(model: &dyn DynModel, d: &KalmanDesign) -> serde_json::Value {
    let info = model.info();
    json!({
        "model": info.name,
        "state": d.model.names,
        "dropped": d.model.dropped.iter().map(|&i| info.coordinates[i].name).collect::<Vec<_>>(),
        "inputs": d.inputs,
        "point": {"q": d.point.q, "qr_dot": d.point.qr_dot, "u": d.point.u},
        "dt": d.dt,
        "measured": d.measured,
        "a": rows(&d.model.a),
        "b": rows(&d.model.b),
        "a_d": rows(&d.a_d),
        "b_d": rows(&d.b_d),
        "c": rows(&d.c),
        "process_noise_covariance": rows(&d.w),
        "sensor_noise_covariance": rows(&d.v),
        "m": rows(&d.m),
        "l": rows(&d.l),
        "p": rows(d.p()),
        "p_filtered": rows(&d.p_filtered),
        "estimator_eigenvalues": eigen_json(d.eigenvalues()),
        "estimator_magnitudes": magnitudes_json(d.eigenvalues()),
        "estimator_form": "eigenvalues of A_d - L C, L = A_d M (predictor); (I - M C) A_d of the current estimator has the same",
        "unobservable_stable_modes": d.unobservable_stable.iter()
            .map(|(z, moves)| json!({"z": [z.re, z.im], "moves": moves}))
            .collect::<Vec<_>>(),
        "riccati_residual": d.dare.residual,
    })
}

/// Runs `twbr kalman`.
pub fn run(a: KalmanArgs) -> CliResult {
    let dt = parse_dt(&a.dt)?;
    let (model, p) = a.model.load()?;
    let noise = NoiseSpec {
        measure: a
            .measure
            .iter()
            .flat_map(|m| m.split(','))
            .map(|m| m.trim().to_string())
            .filter(|m| !m.is_empty())
            .collect(),
        sensor: named_positive("--sensor-noise", &a.sensor_noise, "SIGMA", "SIGMA")?,
        process: named_positive("--process-noise", &a.process_noise, "SIGMA", "SIGMA")?,
    };
    let keep = keep_indices(model, &a.keep)?;
    let op = a.point.or_trimmed(a.trimmed, model, p.values())?;
    let d = kalman::design(model, p.values(), &op, &keep, dt, &noise).map_err(control_error)?;
    let out = kalman_json(model, &d);
    check_json("kalman", &out)?;
    crate::output::print(&format!("{out}\n"))
}
