//! The steady-state discrete Kalman filter for the design model sampled every dt:
//!
//! ```text
//! x[k+1] = A_d x[k] + B_d u[k] + w[k],   y[k] = C x[k] + v[k],
//! E w wᵀ = W,  E v vᵀ = V,
//! ```
//!
//! with x the design state (deviation from the operating point; the cyclic coordinates
//! dropped, see [`crate::design`]), (A_d, B_d) its exact ZOH discretisation
//! ([`crate::discretize`]) and C the rows of the identity that select the measured
//! design-state entries (an IMU's pitch angles and rates, wheel-encoder rates r0_dot and
//! alpha_dot, or a wheel angle kept with `keep`).
//!
//! The a-priori error covariance P = E (x[k] − x̂[k|k−1])(…)ᵀ solves the DARE dual to the
//! regulator's (Kalman 1960; Anderson & Moore, *Optimal Filtering*, 1979, §3.3–§4.4):
//!
//! ```text
//! P = A_d P A_dᵀ − A_d P Cᵀ (V + C P Cᵀ)⁻¹ C P A_dᵀ + W,
//! ```
//!
//! i.e. [`crate::dare::solve_dare`] with (A_dᵀ, Cᵀ, W, V). The gains are
//!
//! - the filter (current-estimator) gain M = P Cᵀ (C P Cᵀ + V)⁻¹:
//!   x̂[k|k] = x̂[k|k−1] + M (y[k] − C x̂[k|k−1]), x̂[k+1|k] = A_d x̂[k|k] + B_d u[k];
//! - the predictor gain L = A_d M: x̂[k+1|k] = A_d x̂[k|k−1] + B_d u[k] + L (y[k] − C x̂[k|k−1]).
//!
//! The estimator's eigenvalues are those of A_d − L C = A_d (I − M C), the predictor's
//! error dynamics; (I − M C) A_d, the current estimator's, has the same eigenvalues.
//!
//! The process noise W is built from named terms: a design-state entry NAME=σ adds σ²
//! to W's diagonal (a random walk of that entry per sample, in its units), an input
//! NAME=σ adds σ² b_d b_dᵀ with b_d its column of B_d (a random torque held over the
//! sample, in the input's units). Without terms, every input has σ = 1.
//!
//! Checked before solving, with errors naming what to change: the measured names (in
//! the design state, no repeats), a positive σ for each, (C, A_d) detectable — a mode
//! with |z| ≥ 1 the measurements cannot see is refused by the discrete PBH test, naming
//! z, s = ln z / dt and the design-state entries it moves — and (A_d, W) stabilisable
//! (the process noise must excite every mode with |z| ≥ 1).

use crate::care::{fmt_eig, stabilisability_defect_at};
use crate::dare::{eigenvalues, solve_dare, unstable_modes, DareSolution};
use crate::design::{design_model, DesignModel, OperatingPoint};
use crate::discretize::zoh;
use crate::error::{ControlError, Result};
use nalgebra::{Complex, DMatrix};
use twbr_model::DynModel;

/// What is measured and how noisy everything is.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NoiseSpec {
    /// Measured design-state entries, in the order of y.
    pub measure: Vec<String>,
    /// (measured name, σ > 0) for every measured entry: V = diag(σ²).
    pub sensor: Vec<(String, f64)>,
    /// (design-state or input name, σ > 0): the terms of W (see the module docs).
    pub process: Vec<(String, f64)>,
}

/// A steady-state Kalman filter at an operating point.
#[derive(Debug, Clone)]
pub struct KalmanDesign {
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
    /// The measured design-state entries (the rows of C).
    pub measured: Vec<&'static str>,
    /// C: selects the measured entries of the design state.
    pub c: DMatrix<f64>,
    /// Process-noise covariance W.
    pub w: DMatrix<f64>,
    /// Sensor-noise covariance V (diagonal).
    pub v: DMatrix<f64>,
    /// Filter (current-estimator) gain M = P Cᵀ (C P Cᵀ + V)⁻¹, n × (measurements).
    pub m: DMatrix<f64>,
    /// Predictor gain L = A_d M.
    pub l: DMatrix<f64>,
    /// The a-posteriori covariance P − M C P.
    pub p_filtered: DMatrix<f64>,
    /// The dual DARE: `x` is the a-priori covariance P, `closed_loop` the eigenvalues of
    /// A_d − L C (the estimator's), `residual` its relative residual.
    pub dare: DareSolution,
    /// Stable modes (|z| < 1) the measurements cannot see: allowed (their estimation
    /// error decays on its own at rate |z| per sample), listed as (z, entries it moves).
    pub unobservable_stable: Vec<(Complex<f64>, Vec<&'static str>)>,
}

impl KalmanDesign {
    /// The a-priori steady-state error covariance P.
    pub fn p(&self) -> &DMatrix<f64> {
        &self.dare.x
    }

    /// The estimator's eigenvalues, of A_d − L C.
    pub fn eigenvalues(&self) -> &[Complex<f64>] {
        &self.dare.closed_loop
    }
}

/// The design-state entries a mode z moves: the kernel vector of [A − zI; C] (the
/// unobservable eigenvector), entries of at least a tenth of the largest, largest first.
fn mode_entries(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    z: Complex<f64>,
    names: &[&'static str],
) -> Vec<&'static str> {
    let n = a.nrows();
    let mut m = DMatrix::<Complex<f64>>::zeros(n + c.nrows(), n);
    m.view_mut((0, 0), (n, n)).copy_from(
        &(a.map(|v| Complex::new(v, 0.0)) - DMatrix::<Complex<f64>>::identity(n, n) * z),
    );
    m.view_mut((n, 0), (c.nrows(), n))
        .copy_from(&c.map(|v| Complex::new(v, 0.0)));
    let svd = m.svd(false, true);
    let Some(vt) = svd.v_t else {
        return Vec::new();
    };
    let i = svd
        .singular_values
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map(|(i, _)| i)
        .unwrap_or(0);
    let v: Vec<f64> = vt.row(i).iter().map(|x| x.norm()).collect();
    let max = v.iter().copied().fold(0.0, f64::max);
    let mut idx: Vec<usize> = (0..n).filter(|&j| v[j] >= 0.1 * max).collect();
    idx.sort_by(|&x, &y| v[y].total_cmp(&v[x]));
    idx.into_iter().map(|j| names[j]).collect()
}

fn sigma(what: &str, name: &str, s: f64) -> Result<f64> {
    if s.is_finite() && s > 0.0 {
        Ok(s)
    } else {
        Err(ControlError::Invalid(format!(
            "{what} {name} = {s}: the standard deviation must be a positive finite number"
        )))
    }
}

fn describe(z: Complex<f64>, dt: f64) -> String {
    let s = z.ln() / dt;
    format!("z = {} (s = ln z / dt = {} /s)", fmt_eig(z), fmt_eig(s))
}

/// Designs the steady-state Kalman filter for sampling period `dt` at `point`, keeping
/// the coordinates `keep` (indices) in the design state.
pub fn design(
    model: &dyn DynModel,
    p: &[f64],
    point: &OperatingPoint,
    keep: &[usize],
    dt: f64,
    noise: &NoiseSpec,
) -> Result<KalmanDesign> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(ControlError::Invalid(format!(
            "--dt {dt}: the sampling period must be a positive finite number of seconds"
        )));
    }
    let info = model.info();
    let dm = design_model(model, p, point, keep)?;
    let names = dm.names.clone();
    let inputs: Vec<&'static str> = info.inputs.iter().map(|s| s.name).collect();
    let n = names.len();
    if noise.measure.is_empty() {
        return Err(ControlError::Invalid(format!(
            "no measurement: name at least one design-state entry to measure ({})",
            names.join(", ")
        )));
    }
    let mut measured: Vec<&'static str> = Vec::new();
    for name in &noise.measure {
        let Some(&found) = names.iter().find(|n| *n == name) else {
            let hint = if info.coordinates.iter().any(|c| c.name == name) {
                format!(" (a coordinate dropped as cyclic; keep it in the design state with --keep {name})")
            } else {
                String::new()
            };
            return Err(ControlError::Invalid(format!(
                "measurement '{name}' is not in the design state ({}){hint}",
                names.join(", ")
            )));
        };
        if measured.contains(&found) {
            return Err(ControlError::Invalid(format!(
                "measurement '{name}' is given twice"
            )));
        }
        measured.push(found);
    }
    let mut v = DMatrix::<f64>::zeros(measured.len(), measured.len());
    for (name, s) in &noise.sensor {
        let Some(i) = measured.iter().position(|m| m == name) else {
            return Err(ControlError::Invalid(format!(
                "sensor noise for '{name}': not a measured entry ({})",
                measured.join(", ")
            )));
        };
        if v[(i, i)] != 0.0 {
            return Err(ControlError::Invalid(format!(
                "sensor noise for '{name}' is given twice"
            )));
        }
        v[(i, i)] = sigma("sensor noise", name, *s)?.powi(2);
    }
    if let Some(i) = (0..measured.len()).find(|&i| v[(i, i)] == 0.0) {
        return Err(ControlError::Invalid(format!(
            "no sensor noise for the measured '{}': give NAME=SIGMA for every measurement",
            measured[i]
        )));
    }
    let c = DMatrix::from_fn(measured.len(), n, |i, j| {
        if names[j] == measured[i] {
            1.0
        } else {
            0.0
        }
    });
    let (a_d, b_d) = zoh(&dm.a, &dm.b, dt)?;
    let default_terms: Vec<(String, f64)> = inputs.iter().map(|u| (u.to_string(), 1.0)).collect();
    let terms = if noise.process.is_empty() {
        &default_terms
    } else {
        &noise.process
    };
    let mut w = DMatrix::<f64>::zeros(n, n);
    for (name, s) in terms {
        let s2 = sigma("process noise", name, *s)?.powi(2);
        if let Some(i) = names.iter().position(|m| m == name) {
            w[(i, i)] += s2;
        } else if let Some(j) = inputs.iter().position(|m| m == name) {
            let col = b_d.column(j);
            w += col * col.transpose() * s2;
        } else {
            return Err(ControlError::Invalid(format!(
                "process noise for '{name}': not a design-state entry ({}) or an input ({})",
                names.join(", "),
                inputs.join(", ")
            )));
        }
    }
    let w = (&w + w.transpose()) * 0.5;
    if let Some(z) = crate::dare::detectability_defect(&a_d, &c) {
        return Err(ControlError::Invalid(format!(
            "the measurements ({}) cannot observe the mode at {} of the design model, which \
             moves {}: measure such an entry, or one coupled to it",
            measured.join(", "),
            describe(z, dt),
            mode_entries(&a_d, &c, z, &names).join(", ")
        )));
    }
    if let Some(z) = stabilisability_defect_at(&a_d, &w, &unstable_modes(&a_d)) {
        return Err(ControlError::Invalid(format!(
            "the process noise does not excite the mode at {} (|z| ≥ 1): add \
             --process-noise on an entry it moves or on an input that drives it",
            describe(z, dt),
        )));
    }
    let mut unobservable_stable: Vec<(Complex<f64>, Vec<&'static str>)> = Vec::new();
    for z in eigenvalues(&a_d) {
        if z.norm() < 1.0 - crate::dare::UNIT_CIRCLE_TOL
            && !unobservable_stable
                .iter()
                .any(|(o, _)| (o - z).norm() == 0.0)
            && crate::care::detectability_defect_at(&a_d, &c, &[z]).is_some()
        {
            unobservable_stable.push((z, mode_entries(&a_d, &c, z, &names)));
        }
    }
    let dare = solve_dare(&a_d.transpose(), &c.transpose(), &w, &v)?;
    let pmat = &dare.x;
    let s = &c * pmat * c.transpose() + &v;
    let s = (&s + s.transpose()) * 0.5;
    let chol = s
        .cholesky()
        .ok_or_else(|| ControlError::Numerical("C P Cᵀ + V is not positive definite".into()))?;
    // M = P Cᵀ S⁻¹ = (S⁻¹ C P)ᵀ.
    let m = chol.solve(&(&c * pmat)).transpose();
    let l = &a_d * &m;
    let p_filtered = pmat - &m * &c * pmat;
    let p_filtered = (&p_filtered + p_filtered.transpose()) * 0.5;
    if !m.iter().chain(p_filtered.iter()).all(|x| x.is_finite()) {
        return Err(ControlError::Numerical(
            "the Kalman gain is not finite".into(),
        ));
    }
    Ok(KalmanDesign {
        point: point.clone(),
        model: dm,
        inputs,
        dt,
        a_d,
        b_d,
        measured,
        c,
        w,
        v,
        m,
        l,
        p_filtered,
        dare,
        unobservable_stable,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rigid() -> (&'static dyn DynModel, Vec<f64>, OperatingPoint) {
        let model = twbr_model::model("rigid_twbr").unwrap();
        let p = model.info().default_params();
        let spec = crate::trim::TrimSpec::defaults(model, &p).unwrap();
        let t = crate::trim::trim(model, &p, &spec, Default::default()).unwrap();
        (model, p, t.point)
    }

    fn spec(measure: &[(&str, f64)]) -> NoiseSpec {
        NoiseSpec {
            measure: measure.iter().map(|(n, _)| n.to_string()).collect(),
            sensor: measure.iter().map(|(n, s)| (n.to_string(), *s)).collect(),
            process: Vec::new(),
        }
    }

    #[test]
    fn imu_and_encoders_give_a_stable_estimator() {
        let (model, p, op) = rigid();
        let noise = spec(&[
            ("theta_b", 0.002),
            ("theta_b_dot", 0.01),
            ("r0_dot", 0.005),
            ("alpha_dot", 0.01),
        ]);
        let k = design(model, &p, &op, &[], 0.005, &noise).unwrap();
        assert!(k.eigenvalues().iter().all(|z| z.norm() < 1.0));
        assert!(k.dare.residual < 1e-13, "{}", k.dare.residual);
        // L = A_d M, and the eigenvalues of A_d − L C are those of (I − M C) A_d.
        assert!((&k.l - &k.a_d * &k.m).norm() < 1e-15 * k.l.norm().max(1.0));
        let n = k.a_d.nrows();
        let cur = (DMatrix::identity(n, n) - &k.m * &k.c) * &k.a_d;
        let mut e1: Vec<f64> = cur.complex_eigenvalues().iter().map(|z| z.norm()).collect();
        let mut e2: Vec<f64> = k.eigenvalues().iter().map(|z| z.norm()).collect();
        e1.sort_by(f64::total_cmp);
        e2.sort_by(f64::total_cmp);
        for (a, b) in e1.iter().zip(&e2) {
            assert!((a - b).abs() < 1e-9, "{e1:?} {e2:?}");
        }
        // The a-posteriori covariance is smaller than the a-priori one.
        let gap = (k.p() - &k.p_filtered).symmetric_eigenvalues();
        assert!(gap.iter().all(|&g| g > -1e-15), "{gap}");
    }

    #[test]
    fn pitch_alone_cannot_observe_the_wheel_speed() {
        let (model, p, op) = rigid();
        let e = design(model, &p, &op, &[], 0.01, &spec(&[("theta_b", 0.002)])).unwrap_err();
        let text = e.to_string();
        assert!(e.is_user_error(), "{e}");
        assert!(
            text.contains("cannot observe the mode at z = 1.000000"),
            "{e}"
        );
        assert!(text.contains("r0_dot") || text.contains("alpha_dot"), "{e}");
    }

    #[test]
    fn bad_specifications_are_named() {
        let (model, p, op) = rigid();
        let run = |noise: &NoiseSpec| {
            design(model, &p, &op, &[], 0.01, noise)
                .unwrap_err()
                .to_string()
        };
        assert!(run(&spec(&[("phi_l", 1e-3)])).contains("--keep phi_l"));
        assert!(run(&spec(&[("nope", 1e-3)])).contains("'nope' is not in the design state"));
        let mut s = spec(&[("theta_b", 1e-3)]);
        s.sensor.clear();
        assert!(run(&s).contains("no sensor noise for the measured 'theta_b'"));
        let mut s = spec(&[("theta_b", 1e-3), ("r0_dot", 1e-3), ("alpha_dot", 1e-3)]);
        s.process = vec![("tau_x".into(), 1.0)];
        assert!(run(&s).contains("process noise for 'tau_x'"));
        s.process = vec![("theta_b".into(), 1e-3)];
        assert!(run(&s).contains("does not excite the mode"), "{}", run(&s));
        assert!(design(model, &p, &op, &[], 0.0, &s)
            .unwrap_err()
            .to_string()
            .contains("dt"));
        // Keeping a wheel angle makes it measurable: an encoder.
        let phi = model
            .info()
            .coordinates
            .iter()
            .position(|c| c.name == "phi_l")
            .unwrap();
        let s = spec(&[
            ("theta_b", 1e-3),
            ("phi_l", 1e-3),
            ("alpha_dot", 1e-3),
            ("r0_dot", 1e-3),
        ]);
        let k = design(model, &p, &op, &[phi], 0.01, &s).unwrap();
        assert!(k.model.names.contains(&"phi_l"));
    }
}
