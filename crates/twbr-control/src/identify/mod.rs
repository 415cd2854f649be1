//! Parameter identification from a recorded trajectory: output error on short windows
//! (multiple shooting with a free initial state per window), by Levenberg–Marquardt with
//! exact sensitivities.
//!
//! - **Model of the data.** Samples y_i of some entries of x = [q, q̇r] at times t_i, with
//!   white noise of one σ per channel, and the applied torques u_i, held over
//!   [t_i, t_{i+1}) (zero-order hold: a digital controller's command).
//! - **Windows.** The record is cut into windows of about `window` seconds. In each, the
//!   state at its first sample is an unknown z_w; the model ẋ = [Sᵀ(q)q̇r, q̈r] (21), (24)
//!   is integrated from z_w under the recorded torques (classic RK4, steps of at most
//!   `max_step`). An open-loop unstable robot diverges from any error in z_w over a long
//!   run, but only by e^(λ·window) over a window, which the fit absorbs.
//! - **Sensitivities.** ∂x/∂z_w and ∂x/∂p integrate along with x: d(∂x/∂z)/dt = A·∂x/∂z,
//!   d(∂x/∂p)/dt = A·∂x/∂p + [∂(Sᵀq̇r)/∂p; m⁻¹·∂r/∂p], with A from
//!   [`DynModel::linearize`] and ∂r/∂p from [`DynModel::parameter_jacobian`] (exact for a
//!   generated model); ∂(Sᵀq̇r)/∂p (nonzero for a wheel radius, say) by central
//!   differences of Sᵀ in p.
//! - **Fit.** Weighted least squares over (p_estimated, z_1 … z_W) by Levenberg–Marquardt;
//!   each channel's σ is re-estimated from its residuals and the fit repeated until the
//!   weights settle.
//! - **Uncertainty.** cov(p̂) = s²·(Jᵀ W J)⁻¹ restricted to p (the window states
//!   eliminated, a Schur complement), s² = the weighted residual sum over its degrees of
//!   freedom.
//! - **Identifiability.** The eigen-decomposition of that information matrix with each
//!   parameter scaled by its initial value: a direction whose relative standard error
//!   exceeds `max_relative_std` is not determined by the data. The parameters in it are
//!   reported unidentifiable and kept at their initial values; for two parameters, the
//!   combination the data do determine (orthogonal to that direction) is estimated
//!   through one of them and reported.

pub mod protocol;

use crate::error::{ControlError, Result};
use nalgebra::{DMatrix, DVector};
use twbr_model::DynModel;

/// A recorded trajectory: sample times, measured entries of x = [q, q̇r], applied torques.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// Sample times, strictly increasing.
    pub t: Vec<f64>,
    /// The measured channels: indices into x = [q, q̇r].
    pub channels: Vec<usize>,
    /// Per sample, the measured values of `channels`.
    pub y: Vec<Vec<f64>>,
    /// Per sample, the applied torques u (held until the next sample).
    pub u: Vec<Vec<f64>>,
}

/// Settings of the fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Window length in seconds (the record is cut into windows of at least this).
    pub window: f64,
    /// Largest RK4 step inside a sample interval, seconds.
    pub max_step: f64,
    /// Largest number of Levenberg–Marquardt iterations per fit.
    pub max_iterations: usize,
    /// A direction of the scaled parameters with a larger relative standard error than
    /// this is unidentifiable.
    pub max_relative_std: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            window: 0.25,
            max_step: 0.005,
            max_iterations: 100,
            max_relative_std: 0.05,
        }
    }
}

/// One estimated parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// Index into the model's parameters.
    pub index: usize,
    /// The estimate.
    pub value: f64,
    /// Its standard error.
    pub std_error: f64,
}

/// A linear combination of parameters that the data determine when its members are not
/// determined one by one: Σ coefficients[i]·p[parameters[i]].
#[derive(Debug, Clone, PartialEq)]
pub struct Combination {
    /// Indices into the model's parameters.
    pub parameters: Vec<usize>,
    /// Coefficients (the first is 1).
    pub coefficients: Vec<f64>,
    /// Its estimate.
    pub value: f64,
    /// Its standard error.
    pub std_error: f64,
}

/// The result of [`identify`].
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    /// The parameter vector with the estimates in place (the others as given).
    pub params: Vec<f64>,
    /// The identifiable requested parameters, in the order requested.
    pub estimates: Vec<Estimate>,
    /// Requested parameters the data do not determine (kept at their initial values).
    pub unidentifiable: Vec<usize>,
    /// The combinations of unidentifiable parameters that the data determine.
    pub combinations: Vec<Combination>,
    /// Correlation matrix of `estimates`.
    pub correlation: DMatrix<f64>,
    /// RMS of the residuals y − x(t) over all channels and samples, in their units.
    pub residual_rms: f64,
    /// Each channel's noise σ as estimated from its residuals.
    pub channel_std: Vec<f64>,
    /// Samples used.
    pub samples: usize,
    /// Number of windows.
    pub windows: usize,
    /// Levenberg–Marquardt iterations in all fits.
    pub iterations: usize,
}

/// The relative standard error, with the residuals at the initial parameters, above which
/// a direction is left out before the fit.
const PRESCREEN_RELATIVE_STD: f64 = 1.0;

/// The windows of a record: (first sample, last sample) inclusive, consecutive, each at
/// least `window` seconds (the last one may be longer).
fn windows(t: &[f64], window: f64) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..t.len() {
        if t[i] - t[start] >= window {
            out.push((start, i));
            start = i + 1;
        }
    }
    if start < t.len() {
        match out.last_mut() {
            Some(last) if t.len() - start < 3 => last.1 = t.len() - 1,
            _ if t.len() - start >= 2 => out.push((start, t.len() - 1)),
            Some(last) => last.1 = t.len() - 1,
            None => {}
        }
    }
    out
}

/// The state and its sensitivities along one window.
struct Trace {
    /// Per sample of the window: x, ∂x/∂z (NX×NX), ∂x/∂p (NX×ne).
    points: Vec<(DVector<f64>, DMatrix<f64>, DMatrix<f64>)>,
}

/// ẋ, d(∂x/∂z)/dt and d(∂x/∂p)/dt at one point.
fn rates(
    model: &dyn DynModel,
    p: &[f64],
    est: &[usize],
    x: &DVector<f64>,
    sz: &DMatrix<f64>,
    sp: &DMatrix<f64>,
    u: &[f64],
) -> Result<(DVector<f64>, DMatrix<f64>, DMatrix<f64>)> {
    let (nq, nk, _, _) = model.info().sizes();
    let (q, qr) = (&x.as_slice()[..nq], &x.as_slice()[nq..]);
    let lin = model.linearize(q, qr, u, p)?;
    let qdd: Vec<f64> = lin.x_dot.as_slice()[nq..].to_vec();
    let dr_dp = model.parameter_jacobian(q, qr, &qdd, u, p)?;
    let m = model.mass_matrix(q, p)?;
    let chol = m
        .cholesky()
        .ok_or(twbr_model::ModelError::SingularMassMatrix)?;
    let mut g = DMatrix::zeros(nq + nk, est.len());
    let qr_v = DVector::from_column_slice(qr);
    for (c, &j) in est.iter().enumerate() {
        // ∂q̈r/∂p_j = m⁻¹·∂r/∂p_j (implicit function theorem on r = 0, (24)).
        let col = chol.solve(&dr_dp.column(j).into_owned());
        g.view_mut((nq, c), (nk, 1)).copy_from(&col);
        // ∂q̇/∂p_j = ∂Sᵀ/∂p_j·q̇r (21).
        let h = f64::EPSILON.cbrt() * p[j].abs().max(1e-3);
        let (mut pp, mut pm) = (p.to_vec(), p.to_vec());
        pp[j] += h;
        pm[j] -= h;
        let ds = (model.velocity_map(q, &pp)? - model.velocity_map(q, &pm)?) / (2.0 * h);
        g.view_mut((0, c), (nq, 1)).copy_from(&(ds * &qr_v));
    }
    let dsz = &lin.a * sz;
    let dsp = &lin.a * sp + g;
    Ok((lin.x_dot, dsz, dsp))
}

/// Integrates one window from z under the recorded torques (RK4, ZOH), with sensitivities.
fn trace(
    model: &dyn DynModel,
    p: &[f64],
    est: &[usize],
    rec: &Recording,
    (first, last): (usize, usize),
    z: &DVector<f64>,
    max_step: f64,
) -> Result<Trace> {
    let nx = z.len();
    let mut x = z.clone();
    let mut sz = DMatrix::identity(nx, nx);
    let mut sp = DMatrix::zeros(nx, est.len());
    let mut points = vec![(x.clone(), sz.clone(), sp.clone())];
    for i in first..last {
        let dt = rec.t[i + 1] - rec.t[i];
        let n = (dt / max_step).ceil().max(1.0) as usize;
        let h = dt / n as f64;
        let u = &rec.u[i];
        for _ in 0..n {
            let k1 = rates(model, p, est, &x, &sz, &sp, u)?;
            let mid = |k: &(DVector<f64>, DMatrix<f64>, DMatrix<f64>), s: f64| {
                (&x + &k.0 * s, &sz + &k.1 * s, &sp + &k.2 * s)
            };
            let a = mid(&k1, h / 2.0);
            let k2 = rates(model, p, est, &a.0, &a.1, &a.2, u)?;
            let b = mid(&k2, h / 2.0);
            let k3 = rates(model, p, est, &b.0, &b.1, &b.2, u)?;
            let c = mid(&k3, h);
            let k4 = rates(model, p, est, &c.0, &c.1, &c.2, u)?;
            x += (&k1.0 + &k2.0 * 2.0 + &k3.0 * 2.0 + &k4.0) * (h / 6.0);
            sz += (&k1.1 + &k2.1 * 2.0 + &k3.1 * 2.0 + &k4.1) * (h / 6.0);
            sp += (&k1.2 + &k2.2 * 2.0 + &k3.2 * 2.0 + &k4.2) * (h / 6.0);
        }
        if !x.iter().all(|v| v.is_finite()) {
            return Err(ControlError::Numerical(format!(
                "the model diverged in the window from t = {} s",
                rec.t[first]
            )));
        }
        points.push((x.clone(), sz.clone(), sp.clone()));
    }
    Ok(Trace { points })
}

/// The linearised least-squares problem at one point: JᵀWJ, JᵀWe, the weighted cost and
/// the raw residuals per channel.
struct Normal {
    jtj: DMatrix<f64>,
    jte: DVector<f64>,
    cost: f64,
    residuals: Vec<Vec<f64>>,
}

struct Problem<'a> {
    model: &'a dyn DynModel,
    rec: &'a Recording,
    wins: Vec<(usize, usize)>,
    max_step: f64,
    nx: usize,
}

impl Problem<'_> {
    fn normal(
        &self,
        p: &[f64],
        est: &[usize],
        z: &[DVector<f64>],
        sigma: &[f64],
    ) -> Result<Normal> {
        let ne = est.len();
        let n = ne + self.wins.len() * self.nx;
        let mut jtj = DMatrix::zeros(n, n);
        let mut jte = DVector::zeros(n);
        let mut cost = 0.0;
        let mut residuals = vec![Vec::new(); self.rec.channels.len()];
        let mut row = DVector::zeros(ne + self.nx);
        for (w, &win) in self.wins.iter().enumerate() {
            let tr = trace(self.model, p, est, self.rec, win, &z[w], self.max_step)?;
            let off = ne + w * self.nx;
            let idx: Vec<usize> = (0..ne).chain(off..off + self.nx).collect();
            for (k, (x, sz, sp)) in tr.points.iter().enumerate() {
                let i = win.0 + k;
                for (c, &ch) in self.rec.channels.iter().enumerate() {
                    let e = self.rec.y[i][c] - x[ch];
                    residuals[c].push(e);
                    let wgt = 1.0 / sigma[c];
                    for j in 0..ne {
                        row[j] = sp[(ch, j)] * wgt;
                    }
                    for j in 0..self.nx {
                        row[ne + j] = sz[(ch, j)] * wgt;
                    }
                    let ew = e * wgt;
                    cost += ew * ew;
                    for (a, &ia) in idx.iter().enumerate() {
                        if row[a] == 0.0 {
                            continue;
                        }
                        jte[ia] += row[a] * ew;
                        for (b, &ib) in idx.iter().enumerate() {
                            jtj[(ia, ib)] += row[a] * row[b];
                        }
                    }
                }
            }
        }
        Ok(Normal {
            jtj,
            jte,
            cost,
            residuals,
        })
    }
}

/// The Levenberg–Marquardt step for damping `lambda`: (JᵀJ + (λ + ε)·diag(JᵀJ))·δ = Jᵀe,
/// solved in Jacobi-scaled unknowns (D = diag(JᵀJ)^(−1/2), so DJᵀJD has a unit diagonal)
/// with ε = 1e-12 against exact rank loss.
///
/// Why scaled: the channel weights 1/σ can span twenty orders of magnitude (a channel that
/// stays exactly 0 in a noise-free record has σ at its floor), and a ridge relative to the
/// largest diagonal entry then swamps every weakly weighted direction, which slows
/// Levenberg–Marquardt to a crawl. A ridge relative to each entry is invariant to the
/// weights.
fn step(nm: &Normal, lambda: f64) -> Option<DVector<f64>> {
    let n = nm.jtj.nrows();
    let d: Vec<f64> = (0..n)
        .map(|i| {
            let v = nm.jtj[(i, i)].sqrt();
            if v > 0.0 {
                1.0 / v
            } else {
                1.0
            }
        })
        .collect();
    let mut a = DMatrix::from_fn(n, n, |i, j| nm.jtj[(i, j)] * d[i] * d[j]);
    for i in 0..n {
        a[(i, i)] += lambda + 1e-12;
    }
    let b = DVector::from_fn(n, |i, _| nm.jte[i] * d[i]);
    a.cholesky().map(|c| {
        let x = c.solve(&b);
        DVector::from_fn(n, |i, _| x[i] * d[i])
    })
}

/// The information matrix of the parameters with the window states eliminated (Schur
/// complement of JᵀJ), ne × ne.
fn parameter_information(nm: &Normal, ne: usize, nx: usize) -> DMatrix<f64> {
    let mut f = nm.jtj.view((0, 0), (ne, ne)).into_owned();
    let windows = (nm.jtj.nrows() - ne) / nx;
    for w in 0..windows {
        let o = ne + w * nx;
        let mut zz = nm.jtj.view((o, o), (nx, nx)).into_owned();
        let scale = zz.diagonal().amax().max(f64::MIN_POSITIVE);
        for i in 0..nx {
            zz[(i, i)] += 1e-12 * scale; // an unobservable state component: a zero column
        }
        let pz = nm.jtj.view((0, o), (ne, nx)).into_owned();
        if let Some(c) = zz.cholesky() {
            f -= &pz * c.solve(&pz.transpose());
        }
    }
    f
}

/// Fits p[est] and the window states by Levenberg–Marquardt at fixed channel weights.
/// Returns the final normal equations and the number of iterations.
fn fit(
    prob: &Problem<'_>,
    p: &mut [f64],
    est: &[usize],
    z: &mut [DVector<f64>],
    sigma: &[f64],
    settings: &Settings,
    positive: &[bool],
) -> Result<(Normal, usize)> {
    let ne = est.len();
    let nx = prob.nx;
    let mut nm = prob.normal(p, est, z, sigma)?;
    let mut lambda = 1e-3;
    for it in 0..settings.max_iterations {
        let mut accepted = false;
        while lambda < 1e12 {
            let Some(d) = step(&nm, lambda) else {
                lambda *= 10.0;
                continue;
            };
            let mut p2 = p.to_vec();
            let mut ok = true;
            for (c, &j) in est.iter().enumerate() {
                p2[j] += d[c];
                ok &= p2[j].is_finite() && (!positive[j] || p2[j] > 0.0);
            }
            let z2: Vec<DVector<f64>> = z
                .iter()
                .enumerate()
                .map(|(w, zw)| zw + d.rows(ne + w * nx, nx))
                .collect();
            let trial = if ok {
                prob.normal(&p2, est, &z2, sigma).ok()
            } else {
                None
            };
            match trial {
                Some(t) if t.cost <= nm.cost => {
                    // Converged when the parameters stop moving and the cost stops
                    // falling, or when the cost falls by less than 1e-10 of itself: at
                    // the rounding floor of a noise-free record the window states keep
                    // taking steps that change nothing the data can see.
                    let settled = est
                        .iter()
                        .enumerate()
                        .all(|(c, &j)| d[c].abs() <= 1e-9 * p[j].abs().max(1e-12));
                    let drop = nm.cost - t.cost;
                    let floor = nm.cost.max(f64::MIN_POSITIVE);
                    let small = (settled && drop <= 1e-12 * floor) || drop <= 1e-10 * floor;
                    p.copy_from_slice(&p2);
                    z.clone_from_slice(&z2);
                    nm = t;
                    lambda = (lambda / 10.0).max(1e-9);
                    accepted = true;
                    if small {
                        return Ok((nm, it + 1));
                    }
                    break;
                }
                _ => lambda *= 10.0,
            }
        }
        if !accepted {
            // No step lowers the cost: a minimum (to the damping's resolution).
            return Ok((nm, it + 1));
        }
    }
    Err(ControlError::Numerical(format!(
        "the fit did not converge in {} Levenberg–Marquardt iterations (weighted cost {:.6e})",
        settings.max_iterations, nm.cost
    )))
}

/// What the screens found: parameters the data do not determine, and the two-parameter
/// combinations they do.
#[derive(Default)]
struct Undetermined {
    unidentifiable: Vec<usize>,
    combined: Vec<(Vec<usize>, Vec<f64>)>,
}

/// The identifiability screen of the parameters `est` at the normal equations `nm`: the
/// eigen-decomposition of their information matrix (window states eliminated), each
/// parameter scaled by its initial value; a direction with a relative standard error above
/// `max_relative_std` is not determined. Its parameters leave `est` and go back to their
/// initial values (for two of them, the determined combination is kept through one).
/// With `singles_only`, only directions of a single parameter are considered: a
/// combination is local, and must be taken at the estimate. Returns whether any left.
#[allow(clippy::too_many_arguments)]
fn screen(
    nm: &Normal,
    est: &mut Vec<usize>,
    p: &mut [f64],
    p0: &[f64],
    found: &mut Undetermined,
    n_res: usize,
    nx: usize,
    max_relative_std: f64,
    singles_only: bool,
) -> bool {
    let ne = est.len();
    if ne == 0 {
        return false;
    }
    let windows = (nm.jtj.nrows() - ne) / nx;
    let f = parameter_information(nm, ne, nx);
    let s2 = nm.cost / (n_res - (ne + windows * nx)) as f64;
    let d: Vec<f64> = est.iter().map(|&j| p0[j].abs().max(1e-12)).collect();
    let fs = DMatrix::from_fn(ne, ne, |a, b| f[(a, b)] * d[a] * d[b]);
    let eig = fs.symmetric_eigen();
    let mut drop: Vec<usize> = Vec::new();
    for k in 0..ne {
        let lam = eig.eigenvalues[k].max(0.0);
        let rel = if lam > 0.0 {
            (s2 / lam).sqrt()
        } else {
            f64::INFINITY
        };
        if rel <= max_relative_std {
            continue;
        }
        let v = eig.eigenvectors.column(k);
        let members: Vec<usize> = (0..ne).filter(|&a| v[a].abs() > 0.2).collect();
        if singles_only && members.len() != 1 {
            continue;
        }
        if members.len() == 2 {
            // The determined combination is orthogonal to v: w = (v₂, −v₁) in scaled
            // units, carried by the first member in the order requested (both weigh
            // more than 0.2 in v, so either can be divided by).
            let (a, b) = (members[0], members[1]);
            let w = [v[b] / d[a], -v[a] / d[b]];
            found
                .combined
                .push((vec![est[a], est[b]], vec![1.0, w[1] / w[0]]));
            drop.push(b);
            found.unidentifiable.push(est[b]);
        } else {
            for &a in &members {
                if !drop.contains(&a) {
                    drop.push(a);
                    found.unidentifiable.push(est[a]);
                }
            }
        }
    }
    if drop.is_empty() {
        return false;
    }
    for &a in &drop {
        p[est[a]] = p0[est[a]];
    }
    *est = (0..ne)
        .filter(|a| !drop.contains(a))
        .map(|a| est[a])
        .collect();
    true
}

/// Identifies the parameters `estimate` (indices into the model's parameters) of `model`
/// from `rec`, starting from `p0` (the others stay fixed). Errors: a record too short
/// for one window, or more unknowns than residuals, is [`ControlError::Invalid`]; a fit
/// that does not converge, or a model that diverges inside a window from the start, is
/// [`ControlError::Numerical`].
pub fn identify(
    model: &dyn DynModel,
    p0: &[f64],
    estimate: &[usize],
    rec: &Recording,
    settings: &Settings,
) -> Result<Identification> {
    let info = model.info();
    let (nq, nk, _, _) = info.sizes();
    let nx = nq + nk;
    let wins = windows(&rec.t, settings.window);
    if wins.is_empty() {
        return Err(ControlError::Invalid(
            "the record is too short for one window".into(),
        ));
    }
    let n_res = rec.t.len() * rec.channels.len();
    let n_unknowns = estimate.len() + wins.len() * nx;
    if n_res <= n_unknowns {
        return Err(ControlError::Invalid(format!(
            "{n_res} measurements cannot determine {n_unknowns} unknowns \
             ({} parameters and {nx} states per window)",
            estimate.len()
        )));
    }
    let positive: Vec<bool> = info.parameters.iter().map(|p| p.positive).collect();
    let prob = Problem {
        model,
        rec,
        wins: wins.clone(),
        max_step: settings.max_step,
        nx,
    };
    // Window states start at the measurements (unmeasured entries at 0).
    let mut z: Vec<DVector<f64>> = wins
        .iter()
        .map(|&(s, _)| {
            let mut v = DVector::zeros(nx);
            for (c, &ch) in rec.channels.iter().enumerate() {
                v[ch] = rec.y[s][c];
            }
            v
        })
        .collect();
    let mut p = p0.to_vec();
    let mut est: Vec<usize> = estimate.to_vec();
    let mut found = Undetermined::default();
    // Channel σ: start from each channel's spread, then from the residuals.
    let mut sigma: Vec<f64> = (0..rec.channels.len())
        .map(|c| {
            let v: Vec<f64> = rec.y.iter().map(|y| y[c]).collect();
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64;
            var.sqrt().max(1e-9) * 1e-2
        })
        .collect();
    // Window states alone first: the parameters' sensitivities are then evaluated near
    // the data.
    let (_, mut iterations) = fit(&prob, &mut p, &[], &mut z, &sigma, settings, &positive)?;
    // Screen the requested parameters before fitting them: a direction the data do not
    // determine would otherwise let Levenberg–Marquardt (whose damping scales with the
    // information itself) wander along it, fitting noise. The residuals still carry the
    // parameters' initial error here, so s² is an upper bound (about 3000 times the final
    // one for the protocol's 30 % errors); this screen leaves out only a single parameter
    // whose standard error exceeds the parameter itself, and the screen after each fit
    // decides on the rest (combinations included: they are local, taken at the estimate).
    let nm = prob.normal(&p, &est, &z, &sigma)?;
    screen(
        &nm,
        &mut est,
        &mut p,
        p0,
        &mut found,
        n_res,
        nx,
        PRESCREEN_RELATIVE_STD,
        true,
    );
    let mut rounds = 0;
    let nm = loop {
        rounds += 1;
        let (nm, it) = fit(&prob, &mut p, &est, &mut z, &sigma, settings, &positive)?;
        iterations += it;
        // Re-weight: each channel's σ from its residuals.
        let dof = (n_res - (est.len() + wins.len() * nx)) as f64 / n_res as f64;
        let new: Vec<f64> = nm
            .residuals
            .iter()
            .map(|r| {
                let ms = r.iter().map(|e| e * e).sum::<f64>() / r.len() as f64;
                (ms / dof).sqrt().max(1e-15)
            })
            .collect();
        let changed = new
            .iter()
            .zip(&sigma)
            .any(|(a, b)| (a / b - 1.0).abs() > 0.05);
        sigma = new;
        // Identifiability of the current set, with the new weights.
        let nm = prob.normal(&p, &est, &z, &sigma)?;
        let limit = settings.max_relative_std;
        if screen(
            &nm, &mut est, &mut p, p0, &mut found, n_res, nx, limit, false,
        ) {
            continue;
        }
        if !changed || rounds >= 8 {
            break nm;
        }
    };
    let ne = est.len();
    let dof = (n_res - (ne + wins.len() * nx)) as f64;
    let s2 = nm.cost / dof;
    let f = parameter_information(&nm, ne, nx);
    let cov = f
        .clone()
        .try_inverse()
        .ok_or_else(|| ControlError::Numerical("the information matrix is singular".into()))?
        * s2;
    let std: Vec<f64> = (0..ne).map(|a| cov[(a, a)].max(0.0).sqrt()).collect();
    let correlation = DMatrix::from_fn(ne, ne, |a, b| cov[(a, b)] / (std[a] * std[b]));
    // A combination's kept member carries it: value = Σ cᵢ pᵢ, σ = σ of the kept one.
    let Undetermined {
        mut unidentifiable,
        combined,
    } = found;
    let mut combinations = Vec::new();
    let mut estimates = Vec::new();
    for (a, &j) in est.iter().enumerate() {
        if let Some((ids, coeffs)) = combined.iter().find(|(ids, _)| ids[0] == j) {
            let value = ids.iter().zip(coeffs).map(|(&i, c)| c * p[i]).sum();
            combinations.push(Combination {
                parameters: ids.clone(),
                coefficients: coeffs.clone(),
                value,
                std_error: std[a],
            });
            unidentifiable.push(j);
        } else {
            estimates.push(Estimate {
                index: j,
                value: p[j],
                std_error: std[a],
            });
        }
    }
    let keep: Vec<usize> = est
        .iter()
        .enumerate()
        .filter(|(_, j)| estimates.iter().any(|e| e.index == **j))
        .map(|(a, _)| a)
        .collect();
    let correlation = DMatrix::from_fn(keep.len(), keep.len(), |a, b| {
        correlation[(keep[a], keep[b])]
    });
    let order = |i: &usize| estimate.iter().position(|j| j == i).unwrap_or(usize::MAX);
    unidentifiable.sort_by_key(order);
    unidentifiable.dedup();
    let all: Vec<f64> = nm.residuals.iter().flatten().copied().collect();
    let residual_rms = (all.iter().map(|e| e * e).sum::<f64>() / all.len() as f64).sqrt();
    Ok(Identification {
        params: p,
        estimates,
        unidentifiable,
        combinations,
        correlation,
        residual_rms,
        channel_std: sigma,
        samples: rec.t.len(),
        windows: wins.len(),
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::windows;

    #[test]
    fn windows_cover_the_record_once() {
        let t: Vec<f64> = (0..101).map(|i| i as f64 * 0.01).collect();
        let w = windows(&t, 0.25);
        assert_eq!(w.first().unwrap().0, 0);
        assert_eq!(w.last().unwrap().1, 100);
        for pair in w.windows(2) {
            assert_eq!(pair[0].1 + 1, pair[1].0);
        }
        assert!(windows(&t[..2], 0.25).len() <= 1);
    }
}
