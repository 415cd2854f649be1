//! `twbr contact`: the ground's force on each rolling disc at one state and input, with
//! q̈r from the model's state derivative (24), as JSON (see `twbr_model::contact`).

use crate::args::{ModelArgs, PointArgs};
use crate::error::{CliError, CliResult};
use crate::output::check_json;
use clap::Args;
use serde_json::json;
use twbr_model::{ContactError, DynModel, WheelForce};

/// Arguments of `twbr contact`.
#[derive(Args, Debug)]
pub struct ContactArgs {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    point: PointArgs,
}

/// A contact error as the CLI's: a model without forces is the user's choice (exit 2), a
/// failed evaluation or solve a failure (exit 1).
pub fn contact_error(model: &dyn DynModel, e: ContactError) -> CliError {
    let name = model.info().name;
    match e {
        ContactError::NoDiscs => CliError::usage(format!(
            "model {name} has no contact forces: it declares no rolling disc (mdl.rolling_disc)"
        )),
        ContactError::Refused(reason) => {
            CliError::usage(format!("model {name} has no contact forces: {reason}"))
        }
        ContactError::Model(e) => CliError::failure(format!("model {name}: {e}")),
        ContactError::Numerical(what) => CliError::failure(format!("model {name}: {what}")),
    }
}

/// Refuses a model whose contact forces are not derived, before anything is evaluated.
pub fn require_contact(model: &dyn DynModel) -> CliResult {
    if model.wheels().is_empty() {
        return Err(contact_error(model, ContactError::NoDiscs));
    }
    match model.contact_refused() {
        Some(reason) => Err(contact_error(model, ContactError::Refused(reason))),
        None => Ok(()),
    }
}

/// The forces as JSON objects `{"name", "normal", "longitudinal", "lateral"}`.
pub fn wheels_json(forces: &[WheelForce]) -> Vec<serde_json::Value> {
    forces
        .iter()
        .map(|w| {
            json!({
                "name": w.name,
                "normal": w.normal,
                "longitudinal": w.longitudinal,
                "lateral": w.lateral,
            })
        })
        .collect()
}

/// Runs `twbr contact`.
pub fn run(a: ContactArgs) -> CliResult {
    let (model, p) = a.model.load()?;
    require_contact(model)?;
    let op = a.point.parse(model)?;
    let name = model.info().name;
    let (_, qr_ddot) = model
        .state_derivative(&op.q, &op.qr_dot, &op.u, p.values())
        .map_err(|e| CliError::failure(format!("model {name}: {e}")))?;
    let forces = model
        .contact_forces(&op.q, &op.qr_dot, qr_ddot.as_slice(), &op.u, p.values())
        .map_err(|e| contact_error(model, e))?;
    let out = json!({
        "model": name,
        "qr_ddot": qr_ddot.as_slice(),
        "wheels": wheels_json(&forces),
    });
    check_json("contact", &out)?;
    crate::output::print(&format!("{out}\n"))
}
