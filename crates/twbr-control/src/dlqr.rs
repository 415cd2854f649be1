//! Discrete-time LQR on the design model: the controller samples the design state every
//! dt and holds u constant in between (zero-order hold). The design model (cyclic
//! coordinates dropped, see [`crate::design`]) is discretised exactly
//! ([`crate::discretize::zoh`]) and the gain K = (R + B_dᵀXB_d)⁻¹B_dᵀXA_d comes from the
//! DARE ([`crate::dare`]), minimising Σ_k x_kᵀ Q x_k + u_kᵀ R u_k with the same diagonal
//! weights as the continuous design. Q and R weigh every sample alike, so as dt → 0 the
//! gain tends to the continuous one (the sum tends to ∫ …dt / dt).

use crate::dare::{solve_dare, DareSolution};
use crate::design::{design_model, DesignModel, OperatingPoint};
use crate::discretize::zoh;
use crate::error::{ControlError, Result};
use crate::lqr::{diagonal, Weights};
use nalgebra::{Complex, DMatrix};
use twbr_model::DynModel;

/// A discrete-time LQR design at an operating point.
#[derive(Debug, Clone)]
pub struct DlqrDesign {
    /// The operating point the design linearises at.
    pub point: OperatingPoint,
    /// The continuous design model (its `names` are the design state).
    pub model: DesignModel,
    /// Names of the inputs.
    pub inputs: Vec<&'static str>,
    /// The sampling period (s).
    pub dt: f64,
    /// A_d = e^{A dt}.
    pub a_d: DMatrix<f64>,
    /// B_d = ∫₀^dt e^{Aτ} dτ B.
    pub b_d: DMatrix<f64>,
    /// Q (diagonal).
    pub q: DMatrix<f64>,
    /// R (diagonal).
    pub r: DMatrix<f64>,
    /// The DARE solution: X, the gain K (u[k] = u* − K (x_d[k] − x_d*)), the residual and
    /// the eigenvalues of A_d − B_d K.
    pub dare: DareSolution,
}

impl DlqrDesign {
    /// The gain K.
    pub fn k(&self) -> &DMatrix<f64> {
        &self.dare.k
    }

    /// Eigenvalues of A_d − B_d K (inside the unit circle).
    pub fn closed_loop(&self) -> &[Complex<f64>] {
        &self.dare.closed_loop
    }
}

/// Designs the discrete LQR for sampling period `dt` at `point` with `weights`,
/// keeping the coordinates `keep` (indices) in the design state.
pub fn design(
    model: &dyn DynModel,
    p: &[f64],
    point: &OperatingPoint,
    weights: &Weights,
    keep: &[usize],
    dt: f64,
) -> Result<DlqrDesign> {
    let info = model.info();
    if info.inputs.is_empty() {
        return Err(ControlError::Invalid(format!(
            "model {} has no inputs: there is nothing to design a controller for",
            info.name
        )));
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(ControlError::Invalid(format!(
            "--dt {dt}: the sampling period must be a positive finite number of seconds"
        )));
    }
    let dm = design_model(model, p, point, keep)?;
    let inputs: Vec<&'static str> = info.inputs.iter().map(|s| s.name).collect();
    let q = diagonal("state", &dm.names, &weights.state)?;
    let r = diagonal("input", &inputs, &weights.input)?;
    let (a_d, b_d) = zoh(&dm.a, &dm.b, dt)?;
    let dare = solve_dare(&a_d, &b_d, &q, &r).map_err(|e| match e {
        ControlError::Invalid(m) => ControlError::Invalid(format!(
            "discrete design model ({}, dt = {dt}): {m}",
            dm.names.join(", ")
        )),
        other => other,
    })?;
    Ok(DlqrDesign {
        point: point.clone(),
        model: dm,
        inputs,
        dt,
        a_d,
        b_d,
        q,
        r,
        dare,
    })
}
