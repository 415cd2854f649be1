//! Trim: an operating point (q, q̇r, u) with q̈r = 0, the steady state of (24)
//!
//! ```text
//! m(q) q̈r = f(q, q̇r) + SE(q) u = 0
//! ```
//!
//! Every coordinate, quasi-velocity and input is either fixed at a value or free; the
//! free ones are solved for by Gauss–Newton on the NK equations q̈r = 0 with the
//! Jacobian [∂q̈r/∂x, ∂q̈r/∂u] from [`DynModel::linearize`] restricted to the free
//! columns: the step is the minimum-norm least-squares solution (SVD), so the same
//! iteration serves square, over- and under-determined problems. Each step is damped:
//! its coordinate part is limited to [`MAX_ANGLE_STEP`], and a backtracking line search
//! (Armijo) on ‖q̈r‖² accepts it. A fixed q̇r ≠ 0 gives a steady motion (driving at
//! constant speed, turning on the spot); q̇ = Sᵀ(q) q̇r need not vanish.
//!
//! The defaults suit a balancing robot and any model: the coordinates the dynamics
//! depend on (those the design model keeps, see [`crate::design`]: the pitch angles)
//! and all the inputs are free, everything else is fixed at 0.

use crate::design::{kept_coordinates, linearize, OperatingPoint};
use crate::error::{ControlError, Result};
use nalgebra::{DMatrix, DVector};
use twbr_model::{DynModel, Linearization};

/// Largest change of a coordinate in one Newton step, in the coordinate's unit (rad).
pub const MAX_ANGLE_STEP: f64 = 0.5;
/// Default convergence tolerance on max |q̈r_i| (SI units: m/s², rad/s²).
pub const DEFAULT_TOL: f64 = 1e-10;
/// Default iteration limit.
pub const DEFAULT_MAX_ITERATIONS: usize = 60;

/// Which unknowns of a trim are free, and the values of all of them (the fixed values,
/// and the initial guesses of the free ones), in the order [q, q̇r, u].
#[derive(Debug, Clone, PartialEq)]
pub struct TrimSpec {
    /// Values in the order [q, q̇r, u].
    pub values: Vec<f64>,
    /// Whether each entry is free.
    pub free: Vec<bool>,
}

/// Names of the trim variables, in the order [q, q̇r, u].
pub fn variable_names(model: &dyn DynModel) -> Vec<&'static str> {
    let info = model.info();
    info.coordinates
        .iter()
        .chain(info.quasi_velocities)
        .chain(info.inputs)
        .map(|s| s.name)
        .collect()
}

impl TrimSpec {
    /// The defaults: the coordinates the dynamics depend on and all inputs free, from 0;
    /// everything else fixed at 0.
    pub fn defaults(model: &dyn DynModel, p: &[f64]) -> Result<TrimSpec> {
        let (nq, nk, nu, _) = model.info().sizes();
        let zero = OperatingPoint {
            q: vec![0.0; nq],
            qr_dot: vec![0.0; nk],
            u: vec![0.0; nu],
        };
        let (coords, _) = kept_coordinates(model, p, &zero, &[])?;
        let mut free = vec![false; nq + nk + nu];
        for i in coords {
            free[i] = true;
        }
        for f in free.iter_mut().skip(nq + nk) {
            *f = true;
        }
        Ok(TrimSpec {
            values: vec![0.0; nq + nk + nu],
            free,
        })
    }

    fn index(model: &dyn DynModel, name: &str) -> Result<usize> {
        let names = variable_names(model);
        names.iter().position(|n| *n == name).ok_or_else(|| {
            ControlError::Invalid(format!(
                "'{name}' is not a coordinate, quasi-velocity or input of model {}; valid names: {}",
                model.info().name,
                names.join(", ")
            ))
        })
    }

    /// Fixes `name` at `value`.
    pub fn fix(&mut self, model: &dyn DynModel, name: &str, value: f64) -> Result<()> {
        if !value.is_finite() {
            return Err(ControlError::Invalid(format!(
                "{name} = {value} is not finite"
            )));
        }
        let i = Self::index(model, name)?;
        self.values[i] = value;
        self.free[i] = false;
        Ok(())
    }

    /// Frees `name`, starting from `guess` (or its current value).
    pub fn release(&mut self, model: &dyn DynModel, name: &str, guess: Option<f64>) -> Result<()> {
        let i = Self::index(model, name)?;
        if let Some(g) = guess {
            if !g.is_finite() {
                return Err(ControlError::Invalid(format!(
                    "initial guess {name} = {g} is not finite"
                )));
            }
            self.values[i] = g;
        }
        self.free[i] = true;
        Ok(())
    }
}

/// Settings of the Newton iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrimOptions {
    /// Convergence when max |q̈r_i| ≤ tol.
    pub tol: f64,
    /// Most iterations.
    pub max_iterations: usize,
}

impl Default for TrimOptions {
    fn default() -> Self {
        TrimOptions {
            tol: DEFAULT_TOL,
            max_iterations: DEFAULT_MAX_ITERATIONS,
        }
    }
}

/// A trimmed operating point.
#[derive(Debug, Clone, PartialEq)]
pub struct Trim {
    /// The point.
    pub point: OperatingPoint,
    /// max |q̈r_i| at the point.
    pub residual: f64,
    /// Newton iterations used.
    pub iterations: usize,
    /// Names of the free variables.
    pub free: Vec<&'static str>,
}

fn split(nq: usize, nk: usize, z: &[f64]) -> OperatingPoint {
    OperatingPoint {
        q: z[..nq].to_vec(),
        qr_dot: z[nq..nq + nk].to_vec(),
        u: z[nq + nk..].to_vec(),
    }
}

fn accel(model: &dyn DynModel, p: &[f64], op: &OperatingPoint) -> Option<DVector<f64>> {
    let (_, qdd) = model.state_derivative(&op.q, &op.qr_dot, &op.u, p).ok()?;
    qdd.iter().all(|v| v.is_finite()).then_some(qdd)
}

fn max_abs(v: &DVector<f64>) -> f64 {
    v.iter().map(|x| x.abs()).fold(0.0, f64::max)
}

/// Solves for the free variables of `spec` so that q̈r = 0 (see the module documentation).
pub fn trim(model: &dyn DynModel, p: &[f64], spec: &TrimSpec, opts: TrimOptions) -> Result<Trim> {
    let (nq, nk, _, _) = model.info().sizes();
    check_spec(model, spec)?;
    let names = variable_names(model);
    let free: Vec<usize> = (0..spec.free.len()).filter(|&i| spec.free[i]).collect();
    let free_names: Vec<&'static str> = free.iter().map(|&i| names[i]).collect();
    let mut z = spec.values.clone();
    let mut r = accel(model, p, &split(nq, nk, &z)).ok_or_else(|| {
        ControlError::Invalid(
            "the model cannot be evaluated at the initial point (is m(q) positive definite?)"
                .into(),
        )
    })?;
    let no_point = |res: f64, why: &str| no_operating_point(res, why, &free_names);
    // The largest Jacobian norm met: the scale of a stationary gradient (at a minimum
    // of ‖q̈r‖ with q̈r ≠ 0 the Jacobian itself may vanish, as at a fold).
    let mut j_scale: f64 = 0.0;
    let mut history: Vec<f64> = Vec::new();
    // A residual this small next to the initial one is the round-off floor of the
    // model's evaluation, not a missing operating point: the tolerance is too tight.
    let initial = max_abs(&r).max(1.0);
    let round_off = |res: f64| res <= 1e-8 * initial;
    for it in 0..=opts.max_iterations {
        let res = max_abs(&r);
        history.push(res);
        if res <= opts.tol {
            return Ok(Trim {
                point: split(nq, nk, &z),
                residual: res,
                iterations: it,
                free: free_names,
            });
        }
        if it == opts.max_iterations {
            break;
        }
        if free.is_empty() {
            return Err(no_point(res, "nothing is free and q̈r ≠ 0"));
        }
        let lin = linearize(model, p, &split(nq, nk, &z))?;
        let j = free_jacobian(&lin, &free, nq, nk);
        let grad = j.transpose() * &r;
        j_scale = j_scale.max(j.norm());
        // A least-squares minimum with r ≠ 0: the equations have no solution here.
        if grad.norm() <= 1e-8 * j_scale * r.norm() && !round_off(res) {
            return Err(no_point(res, "the least-squares residual is stationary"));
        }
        let step = gauss_newton_step(j, &r, &free, nq)?;
        match line_search(model, p, &z, &r, &free, &step, &grad) {
            Some((zt, rt)) => {
                z = zt;
                r = rt;
            }
            None if round_off(res) => {
                return Err(ControlError::Numerical(format!(
                    "trim cannot reach the tolerance {:.1e}: max |q̈r| = {res:.3e} is at the \
                     round-off floor of the model's evaluation (use a larger --tol)",
                    opts.tol
                )))
            }
            None if grad.norm() <= 1e-6 * j_scale * r.norm() => {
                return Err(no_point(res, "the least-squares residual is stationary"))
            }
            None => {
                return Err(ControlError::Numerical(format!(
                    "trim did not converge: the line search found no decrease after {it} \
                     iterations (max |q̈r| = {res:.3e}); try another initial guess (--free NAME=GUESS)"
                )))
            }
        }
    }
    let res = max_abs(&r);
    let earlier = history[history.len().saturating_sub(11)];
    if res >= 0.9 * earlier && !round_off(res) {
        return Err(no_point(res, "the residual stalls"));
    }
    Err(ControlError::Numerical(format!(
        "trim did not converge in {} iterations (max |q̈r| = {:.3e} > {:.1e})",
        opts.max_iterations,
        max_abs(&r),
        opts.tol
    )))
}

/// Refuses a spec of the wrong size or with a value that is not finite.
fn check_spec(model: &dyn DynModel, spec: &TrimSpec) -> Result<()> {
    let (nq, nk, nu, _) = model.info().sizes();
    let n = nq + nk + nu;
    if spec.values.len() != n || spec.free.len() != n {
        return Err(ControlError::Invalid(format!(
            "a trim of model {} has {n} variables, got {}",
            model.info().name,
            spec.values.len()
        )));
    }
    if let Some(v) = spec.values.iter().find(|v| !v.is_finite()) {
        return Err(ControlError::Invalid(format!(
            "trim value {v} is not finite"
        )));
    }
    Ok(())
}

/// "No operating point" (the user's fixed values admit none), with the residual reached.
fn no_operating_point(res: f64, why: &str, free_names: &[&str]) -> ControlError {
    ControlError::Invalid(format!(
        "no operating point with these fixed values: {why}; the smallest max |q̈r| \
         reached is {res:.3e} (free: {}); free more variables or change the fixed values",
        if free_names.is_empty() {
            "none".to_string()
        } else {
            free_names.join(", ")
        }
    ))
}

/// J = ∂q̈r/∂z on the free columns: rows nq.. of [A, B].
fn free_jacobian(lin: &Linearization, free: &[usize], nq: usize, nk: usize) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(nk, free.len());
    for (c, &i) in free.iter().enumerate() {
        let col = if i < nq + nk {
            lin.a.view((nq, i), (nk, 1)).clone_owned()
        } else {
            lin.b.view((nq, i - nq - nk), (nk, 1)).clone_owned()
        };
        j.set_column(c, &col.column(0));
    }
    j
}

/// The minimum-norm Gauss–Newton step J⁺(−r) (SVD), its coordinate part capped at
/// [`MAX_ANGLE_STEP`].
fn gauss_newton_step(
    j: DMatrix<f64>,
    r: &DVector<f64>,
    free: &[usize],
    nq: usize,
) -> Result<DVector<f64>> {
    let svd = j.svd(true, true);
    let smax = svd.singular_values.max();
    let mut step = svd
        .solve(&(-r), 1e-12 * smax)
        .map_err(|e| ControlError::Numerical(format!("trim step: {e}")))?;
    let coord_step = free
        .iter()
        .zip(step.iter())
        .filter(|(&i, _)| i < nq)
        .map(|(_, s)| s.abs())
        .fold(0.0, f64::max);
    if coord_step > MAX_ANGLE_STEP {
        step *= MAX_ANGLE_STEP / coord_step;
    }
    Ok(step)
}

/// Armijo backtracking along `step` from z: the first α = 1, ½, ¼, … ≥ 1e-8 whose
/// residual decreases ‖r‖² enough, with the point and its residual; `None` if none does.
fn line_search(
    model: &dyn DynModel,
    p: &[f64],
    z: &[f64],
    r: &DVector<f64>,
    free: &[usize],
    step: &DVector<f64>,
    grad: &DVector<f64>,
) -> Option<(Vec<f64>, DVector<f64>)> {
    let (nq, nk, _, _) = model.info().sizes();
    let r2 = r.norm_squared();
    let slope = 2.0 * grad.dot(step); // d/dα ‖r(z + α·step)‖² at α = 0
    let mut alpha = 1.0;
    while alpha >= 1e-8 {
        let mut trial = z.to_vec();
        for (&i, s) in free.iter().zip(step.iter()) {
            trial[i] += alpha * s;
        }
        if let Some(rt) = accel(model, p, &split(nq, nk, &trial)) {
            if rt.norm_squared() <= r2 + 1e-4 * alpha * slope.min(0.0) {
                return Some((trial, rt));
            }
        }
        alpha *= 0.5;
    }
    None
}
