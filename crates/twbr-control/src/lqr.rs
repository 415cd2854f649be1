//! LQR on the design model: the gain K = R⁻¹ Bᵀ X of the CARE solution X for
//! ẋ_d = A_d x_d + B_d u (the cyclic coordinates dropped, see [`crate::design`]),
//! minimising ∫ x_dᵀ Q x_d + uᵀ R u dt with diagonal weights Q, R.

use crate::care::{solve_care, CareSolution};
use crate::design::{design_model, DesignModel, OperatingPoint};
use crate::error::{ControlError, Result};
use nalgebra::{Complex, DMatrix};
use twbr_model::DynModel;

/// Diagonal weights by name; every name not given weighs 1.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Weights {
    /// (design-state name, weight > 0).
    pub state: Vec<(String, f64)>,
    /// (input name, weight > 0).
    pub input: Vec<(String, f64)>,
}

/// An LQR design at an operating point.
#[derive(Debug, Clone)]
pub struct LqrDesign {
    /// The operating point the design linearises at.
    pub point: OperatingPoint,
    /// The design model (its `names` are the design state).
    pub model: DesignModel,
    /// Names of the inputs.
    pub inputs: Vec<&'static str>,
    /// Q (diagonal).
    pub q: DMatrix<f64>,
    /// R (diagonal).
    pub r: DMatrix<f64>,
    /// The gain, NU × (design state): u = u* − K (x_d − x_d*).
    pub k: DMatrix<f64>,
    /// The CARE solution (X, residual, closed-loop eigenvalues of A_d − B_d K).
    pub care: CareSolution,
}

impl LqrDesign {
    /// Eigenvalues of A_d − B_d K.
    pub fn closed_loop(&self) -> &[Complex<f64>] {
        &self.care.closed_loop
    }
}

pub(crate) fn diagonal(
    what: &str,
    names: &[&'static str],
    given: &[(String, f64)],
) -> Result<DMatrix<f64>> {
    let mut d = vec![1.0; names.len()];
    for (name, w) in given {
        let i = names.iter().position(|n| n == name).ok_or_else(|| {
            ControlError::Invalid(format!(
                "{what} weight for '{name}': not in the design {what}s ({})",
                names.join(", ")
            ))
        })?;
        if !(w.is_finite() && *w > 0.0) {
            return Err(ControlError::Invalid(format!(
                "{what} weight {name} = {w} must be a positive finite number"
            )));
        }
        d[i] = *w;
    }
    Ok(DMatrix::from_diagonal(&nalgebra::DVector::from_vec(d)))
}

/// Designs the LQR at `point` with `weights`, keeping the coordinates `keep` (indices)
/// in the design state besides those the dynamics depend on.
pub fn design(
    model: &dyn DynModel,
    p: &[f64],
    point: &OperatingPoint,
    weights: &Weights,
    keep: &[usize],
) -> Result<LqrDesign> {
    let info = model.info();
    if info.inputs.is_empty() {
        return Err(ControlError::Invalid(format!(
            "model {} has no inputs: there is nothing to design a controller for",
            info.name
        )));
    }
    let dm = design_model(model, p, point, keep)?;
    let inputs: Vec<&'static str> = info.inputs.iter().map(|s| s.name).collect();
    let q = diagonal("state", &dm.names, &weights.state)?;
    let r = diagonal("input", &inputs, &weights.input)?;
    let care = solve_care(&dm.a, &dm.b, &q, &r).map_err(|e| match e {
        ControlError::Invalid(m) => {
            ControlError::Invalid(format!("design model ({}): {m}", dm.names.join(", ")))
        }
        other => other,
    })?;
    let chol = r
        .clone()
        .cholesky()
        .ok_or_else(|| ControlError::Invalid("R is not positive definite".into()))?;
    let k = chol.solve(&(dm.b.transpose() * &care.x));
    if !k.iter().all(|v| v.is_finite()) {
        return Err(ControlError::Numerical("the gain K is not finite".into()));
    }
    Ok(LqrDesign {
        point: point.clone(),
        model: dm,
        inputs,
        q,
        r,
        k,
        care,
    })
}
