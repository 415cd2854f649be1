//! Parameter identification from a recorded trajectory: output error on short windows
//! (multiple shooting with a free initial state per window), by Levenberg–Marquardt with
//! exact sensitivities.
//!
//! - **Model of the data.** Samples y_i of some entries of x = [q, q̇r] at times t_i, with
//!   white noise of one σ per channel (plus, for the channels of [`Settings::bias`], a
//!   constant offset), and the applied torques u_i, held over [t_i, t_{i+1}) (zero-order
//!   hold: a digital controller's command) or interpolated linearly between samples
//!   ([`Settings::hold`]).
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
//! - **Diagnostics.** Per channel, a Ljung–Box whiteness test of the residuals (corrected
//!   for the correlation the fit itself leaves) and a σ far above its kind's
//!   ([`diagnostics`]); next to s²·F⁻¹, a Newey–West sandwich covariance that stays
//!   honest when the residuals are coloured.

pub mod diagnostics;
pub mod protocol;

use crate::error::{ControlError, Result};
use nalgebra::{DMatrix, DVector};
use twbr_model::DynModel;
pub use twbr_sim::schedule::Hold;

pub use diagnostics::ChannelDiagnostics;

/// A recorded trajectory: sample times, measured entries of x = [q, q̇r], applied torques.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// Sample times, strictly increasing.
    pub t: Vec<f64>,
    /// The measured channels: indices into x = [q, q̇r].
    pub channels: Vec<usize>,
    /// Per sample, the measured values of `channels`.
    pub y: Vec<Vec<f64>>,
    /// Per sample, the applied torques u (between samples as [`Settings::hold`] says).
    pub u: Vec<Vec<f64>>,
}

/// Settings of the fit.
#[derive(Debug, Clone)]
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
    /// How the recorded torques are held between samples: zero-order hold (each sample's
    /// torque until the next: a digital controller's command) or linear interpolation
    /// (torques logged at the sample instants of a torque that varies continuously).
    pub hold: Hold,
    /// Ljung–Box lags of the whiteness diagnostic.
    pub lags: usize,
    /// Called after each accepted Levenberg–Marquardt step (None: nothing is reported).
    pub progress: Option<fn(&Progress)>,
    /// Measured channels (indices into x = [q, q̇r]) with a constant offset to estimate:
    /// the measurement is x + b + noise.
    pub bias: Vec<usize>,
}

/// The estimated constant offset of a measured channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Bias {
    /// The channel: an index into x = [q, q̇r].
    pub channel: usize,
    /// The offset (the channel's unit).
    pub value: f64,
    /// Its standard error (white residuals).
    pub std_error: f64,
    /// Its Newey–West standard error.
    pub robust_std_error: f64,
}

/// One accepted Levenberg–Marquardt step, for [`Settings::progress`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Iterations so far, over all the fits of [`identify`].
    pub iteration: usize,
    /// The weighted cost Σ ((y − x)/σ)² after the step.
    pub cost: f64,
    /// The largest relative change of an estimated parameter in the step (0 while only
    /// the window states are fitted).
    pub step: f64,
    /// The parameters being estimated in this fit.
    pub estimated: usize,
}

/// Equal when every setting but `progress` (a function, not comparable) is.
impl PartialEq for Settings {
    fn eq(&self, o: &Self) -> bool {
        self.window == o.window
            && self.max_step == o.max_step
            && self.max_iterations == o.max_iterations
            && self.max_relative_std == o.max_relative_std
            && self.hold == o.hold
            && self.lags == o.lags
            && self.bias == o.bias
    }
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            window: 0.25,
            max_step: 0.005,
            max_iterations: 100,
            max_relative_std: 0.05,
            hold: Hold::Zoh,
            lags: diagnostics::DEFAULT_LAGS,
            progress: None,
            bias: Vec::new(),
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
    /// Its standard error, s²·F⁻¹ (white residuals).
    pub std_error: f64,
    /// Its standard error from the Newey–West sandwich F⁻¹·S·F⁻¹, which stays honest when
    /// the residuals are coloured (see [`identify`]).
    pub robust_std_error: f64,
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
    /// Per measured channel (in the order of `Recording::channels`): is its residual
    /// white noise?
    pub diagnostics: Vec<ChannelDiagnostics>,
    /// The Newey–West lag truncation of the robust standard errors (samples).
    pub newey_west_lags: usize,
    /// The channel offsets of [`Settings::bias`], in its order.
    pub biases: Vec<Bias>,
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
    // Entries of p past the model's parameters are channel offsets: the dynamics do not
    // depend on them.
    let p = &p[..model.info().parameters.len()];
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
        if j >= p.len() {
            continue;
        }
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

/// Integrates one window from z under the recorded torques (RK4; the torques held as
/// `hold` says between samples), with sensitivities.
#[allow(clippy::too_many_arguments)]
fn trace(
    model: &dyn DynModel,
    p: &[f64],
    est: &[usize],
    rec: &Recording,
    (first, last): (usize, usize),
    z: &DVector<f64>,
    max_step: f64,
    hold: Hold,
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
        let (ua, ub) = (&rec.u[i], &rec.u[i + 1]);
        // The torque at fraction s of the sample interval.
        let u_at = |s: f64| -> Vec<f64> {
            match hold {
                Hold::Zoh => ua.clone(),
                Hold::Linear => ua.iter().zip(ub).map(|(a, b)| a + s * (b - a)).collect(),
            }
        };
        for step in 0..n {
            let s0 = step as f64 / n as f64;
            let (u0, um, u1) = (
                u_at(s0),
                u_at(s0 + 0.5 / n as f64),
                u_at(s0 + 1.0 / n as f64),
            );
            let k1 = rates(model, p, est, &x, &sz, &sp, &u0)?;
            let mid = |k: &(DVector<f64>, DMatrix<f64>, DMatrix<f64>), s: f64| {
                (&x + &k.0 * s, &sz + &k.1 * s, &sp + &k.2 * s)
            };
            let a = mid(&k1, h / 2.0);
            let k2 = rates(model, p, est, &a.0, &a.1, &a.2, &um)?;
            let b = mid(&k2, h / 2.0);
            let k3 = rates(model, p, est, &b.0, &b.1, &b.2, &um)?;
            let c = mid(&k3, h);
            let k4 = rates(model, p, est, &c.0, &c.1, &c.2, &u1)?;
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
    hold: Hold,
    nx: usize,
    /// The model's parameter count: entries of p past it are channel offsets.
    np: usize,
    /// Per offset, the channel it is added to (a position in `rec.channels`).
    bias: Vec<usize>,
}

impl Problem<'_> {
    /// The offset added to channel position `c` at parameters `p`.
    fn offset(&self, p: &[f64], c: usize) -> f64 {
        self.bias
            .iter()
            .enumerate()
            .filter(|(_, &b)| b == c)
            .map(|(k, _)| p[self.np + k])
            .sum()
    }

    /// ∂(offset of channel c)/∂p[j]: 1 for the channel's own offset.
    fn offset_rate(&self, j: usize, c: usize) -> f64 {
        if j >= self.np && self.bias[j - self.np] == c {
            1.0
        } else {
            0.0
        }
    }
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
            let tr = trace(
                self.model,
                p,
                est,
                self.rec,
                win,
                &z[w],
                self.max_step,
                self.hold,
            )?;
            let off = ne + w * self.nx;
            let idx: Vec<usize> = (0..ne).chain(off..off + self.nx).collect();
            for (k, (x, sz, sp)) in tr.points.iter().enumerate() {
                let i = win.0 + k;
                for (c, &ch) in self.rec.channels.iter().enumerate() {
                    let e = self.rec.y[i][c] - x[ch] - self.offset(p, c);
                    residuals[c].push(e);
                    let wgt = 1.0 / sigma[c];
                    for j in 0..ne {
                        row[j] = (sp[(ch, j)] + self.offset_rate(est[j], c)) * wgt;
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

/// What the last pass over the windows gives: the per-sample parameter scores (window
/// states eliminated) and, per channel, the lag sums of the hat matrix the Ljung–Box
/// statistic is corrected by.
struct FinalPass {
    /// Per sample: gᵢ = Σ_c (∂ŷ/∂p − H_pz·H_zz⁻¹·∂ŷ/∂z)ᵀ·w_c²·e (ne).
    scores: Vec<DVector<f64>>,
    /// Per channel: (Σᵢ P_{i,i+k} for k = 1..=lags, Σᵢ P_{i,i}), P the hat matrix of the
    /// window states (in weighted units) restricted to the channel.
    hat: Vec<(Vec<f64>, f64)>,
}

impl Problem<'_> {
    /// One more pass at the final point (see [`FinalPass`]).
    #[allow(clippy::too_many_arguments)]
    fn final_pass(
        &self,
        nm: &Normal,
        p: &[f64],
        est: &[usize],
        z: &[DVector<f64>],
        sigma: &[f64],
        lags: usize,
    ) -> Result<FinalPass> {
        let ne = est.len();
        let nx = self.nx;
        let nc = self.rec.channels.len();
        let mut scores: Vec<DVector<f64>> = Vec::with_capacity(self.rec.t.len());
        let mut hat = vec![(vec![0.0; lags], 0.0); nc];
        for (w, &win) in self.wins.iter().enumerate() {
            let o = ne + w * nx;
            let mut zz = nm.jtj.view((o, o), (nx, nx)).into_owned();
            let scale = zz.diagonal().amax().max(f64::MIN_POSITIVE);
            for i in 0..nx {
                zz[(i, i)] += 1e-12 * scale;
            }
            let pz = nm.jtj.view((0, o), (ne, nx)).into_owned();
            let chol = zz.cholesky();
            let b = match &chol {
                Some(c) => c.solve(&pz.transpose()).transpose(),
                None => DMatrix::zeros(ne, nx),
            };
            let tr = trace(
                self.model,
                p,
                est,
                self.rec,
                win,
                &z[w],
                self.max_step,
                self.hold,
            )?;
            // Per channel, the weighted state rows of the window and H_zz⁻¹ times them.
            let mut rows: Vec<Vec<(DVector<f64>, DVector<f64>)>> = vec![Vec::new(); nc];
            for (k, (x, sz, sp)) in tr.points.iter().enumerate() {
                let i = win.0 + k;
                let mut gi = DVector::zeros(ne);
                for (c, &ch) in self.rec.channels.iter().enumerate() {
                    let wgt = 1.0 / sigma[c];
                    let ew = (self.rec.y[i][c] - x[ch] - self.offset(p, c)) * wgt;
                    let rz = sz.row(ch).transpose() * wgt;
                    let elim = &b * &rz;
                    for j in 0..ne {
                        gi[j] += ((sp[(ch, j)] + self.offset_rate(est[j], c)) * wgt - elim[j]) * ew;
                    }
                    let v = match &chol {
                        Some(c) => c.solve(&rz),
                        None => DVector::zeros(nx),
                    };
                    rows[c].push((rz, v));
                }
                scores.push(gi);
            }
            for (c, r) in rows.iter().enumerate() {
                for a in 0..r.len() {
                    hat[c].1 += r[a].0.dot(&r[a].1);
                    for k in 1..=lags {
                        if a + k < r.len() {
                            hat[c].0[k - 1] += r[a].0.dot(&r[a + k].1);
                        }
                    }
                }
            }
        }
        Ok(FinalPass { scores, hat })
    }

    /// The Newey–West (Bartlett kernel, `lags` samples) sandwich covariance of the
    /// parameters from the scores gᵢ of [`FinalPass`]: F⁻¹·S·F⁻¹, S the long-run
    /// covariance of gᵢ. For white residuals S ≈ s²·F and this is s²·F⁻¹; for coloured
    /// ones it counts the correlation of neighbouring samples' scores that s²·F⁻¹ ignores.
    fn robust_covariance(
        &self,
        g: &[DVector<f64>],
        ne: usize,
        finv: &DMatrix<f64>,
        lags: usize,
    ) -> DMatrix<f64> {
        let n = g.len();
        let mut s = DMatrix::zeros(ne, ne);
        for gi in g {
            s += gi * gi.transpose();
        }
        for l in 1..=lags.min(n.saturating_sub(1)) {
            let wl = 1.0 - l as f64 / (lags as f64 + 1.0);
            let mut c = DMatrix::zeros(ne, ne);
            for i in l..n {
                c += &g[i] * g[i - l].transpose();
            }
            s += (&c + c.transpose()) * wl;
        }
        // The degrees of freedom, as in s².
        let n_res = (n * self.rec.channels.len()) as f64;
        let dof = n_res - (ne + self.wins.len() * self.nx) as f64;
        finv * s * finv * (n_res / dof)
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
/// Returns the final normal equations and the number of iterations; `done` is the number
/// of earlier iterations (for the progress report).
#[allow(clippy::too_many_arguments)]
fn fit(
    prob: &Problem<'_>,
    p: &mut [f64],
    est: &[usize],
    z: &mut [DVector<f64>],
    sigma: &[f64],
    settings: &Settings,
    positive: &[bool],
    done: usize,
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
                    let settled = est.iter().enumerate().all(|(c, &j)| {
                        // An offset starts at 0: its scale is a small angle.
                        let floor = if j >= prob.np { 1e-6 } else { 1e-12 };
                        d[c].abs() <= 1e-9 * p[j].abs().max(floor)
                    });
                    let drop = nm.cost - t.cost;
                    let floor = nm.cost.max(f64::MIN_POSITIVE);
                    let small = (settled && drop <= 1e-12 * floor) || drop <= 1e-10 * floor;
                    if let Some(report) = settings.progress {
                        let step = est
                            .iter()
                            .enumerate()
                            .filter(|(_, &j)| j < prob.np)
                            .map(|(c, &j)| d[c].abs() / p[j].abs().max(1e-12))
                            .fold(0.0, f64::max);
                        report(&Progress {
                            iteration: done + it + 1,
                            cost: t.cost,
                            step,
                            estimated: ne,
                        });
                    }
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
    est_out: &mut Vec<usize>,
    p: &mut [f64],
    p0: &[f64],
    found: &mut Undetermined,
    n_res: usize,
    nx: usize,
    max_relative_std: f64,
    singles_only: bool,
    np: usize,
) -> bool {
    let n_all = est_out.len();
    // Channel offsets (entries past the model's np) are always kept: they are eliminated
    // from the information (a Schur complement) and only the model's parameters screened.
    let mi: Vec<usize> = (0..n_all).filter(|&a| est_out[a] < np).collect();
    let bi: Vec<usize> = (0..n_all).filter(|&a| est_out[a] >= np).collect();
    let ne = mi.len();
    if ne == 0 {
        return false;
    }
    let windows = (nm.jtj.nrows() - n_all) / nx;
    let f_all = parameter_information(nm, n_all, nx);
    let mut f = DMatrix::from_fn(ne, ne, |a, b| f_all[(mi[a], mi[b])]);
    if !bi.is_empty() {
        let fbb = DMatrix::from_fn(bi.len(), bi.len(), |a, b| f_all[(bi[a], bi[b])]);
        let fmb = DMatrix::from_fn(ne, bi.len(), |a, b| f_all[(mi[a], bi[b])]);
        if let Some(c) = fbb.cholesky() {
            f -= &fmb * c.solve(&fmb.transpose());
        }
    }
    let est_all = est_out.clone();
    let est: Vec<usize> = mi.iter().map(|&a| est_all[a]).collect();
    let s2 = nm.cost / (n_res - (n_all + windows * nx)) as f64;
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
    let dropped: Vec<usize> = drop.iter().map(|&a| est[a]).collect();
    *est_out = est_all
        .into_iter()
        .filter(|j| !dropped.contains(j))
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
    let np = info.parameters.len();
    // The offsets: positions in rec.channels, appended to p after the model's parameters.
    let mut bias = Vec::new();
    for &b in &settings.bias {
        let pos = rec.channels.iter().position(|&c| c == b).ok_or_else(|| {
            ControlError::Invalid(format!("an offset of state {b}, which is not measured"))
        })?;
        if bias.contains(&pos) {
            return Err(ControlError::Invalid(format!(
                "the offset of state {b} is asked for twice"
            )));
        }
        bias.push(pos);
    }
    let nb = bias.len();
    let n_res = rec.t.len() * rec.channels.len();
    let n_unknowns = estimate.len() + nb + wins.len() * nx;
    if n_res <= n_unknowns {
        return Err(ControlError::Invalid(format!(
            "{n_res} measurements cannot determine {n_unknowns} unknowns \
             ({} parameters and {nx} states per window)",
            estimate.len()
        )));
    }
    let positive: Vec<bool> = info
        .parameters
        .iter()
        .map(|p| p.positive)
        .chain(std::iter::repeat_n(false, nb))
        .collect();
    let p0: Vec<f64> = p0
        .iter()
        .copied()
        .chain(std::iter::repeat_n(0.0, nb))
        .collect();
    let p0 = &p0[..];
    let prob = Problem {
        np,
        bias: bias.clone(),
        model,
        rec,
        wins: wins.clone(),
        max_step: settings.max_step,
        hold: settings.hold,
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
    let mut est: Vec<usize> = estimate.iter().copied().chain(np..np + nb).collect();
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
    let (_, mut iterations) = fit(&prob, &mut p, &[], &mut z, &sigma, settings, &positive, 0)?;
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
        np,
    );
    let mut rounds = 0;
    let nm = loop {
        rounds += 1;
        let (nm, it) = fit(
            &prob, &mut p, &est, &mut z, &sigma, settings, &positive, iterations,
        )?;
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
            &nm, &mut est, &mut p, p0, &mut found, n_res, nx, limit, false, np,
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
    // Newey–West over about one window of samples: the span over which a model error
    // the window states cannot absorb stays correlated.
    let newey_west_lags = (rec.t.len() as f64 / wins.len() as f64).round() as usize;
    let pass = prob.final_pass(&nm, &p, &est, &z, &sigma, settings.lags)?;
    let robust = if ne > 0 {
        let finv = f
            .clone()
            .try_inverse()
            .unwrap_or_else(|| DMatrix::zeros(ne, ne));
        prob.robust_covariance(&pass.scores, ne, &finv, newey_west_lags)
    } else {
        DMatrix::zeros(0, 0)
    };
    let robust_std: Vec<f64> = (0..ne).map(|a| robust[(a, a)].max(0.0).sqrt()).collect();
    let correlation = DMatrix::from_fn(ne, ne, |a, b| cov[(a, b)] / (std[a] * std[b]));
    // A combination's kept member carries it: value = Σ cᵢ pᵢ, σ = σ of the kept one.
    let Undetermined {
        mut unidentifiable,
        combined,
    } = found;
    let mut combinations = Vec::new();
    let mut estimates = Vec::new();
    let mut biases = Vec::new();
    for (a, &j) in est.iter().enumerate() {
        if j >= np {
            biases.push(Bias {
                channel: rec.channels[bias[j - np]],
                value: p[j],
                std_error: std[a],
                robust_std_error: robust_std[a],
            });
        } else if let Some((ids, coeffs)) = combined.iter().find(|(ids, _)| ids[0] == j) {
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
                robust_std_error: robust_std[a],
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
    let diagnostics = diagnostics::diagnose(
        &rec.channels,
        &nm.residuals,
        &sigma,
        nq,
        settings.lags,
        Some(&pass.hat),
        None,
    );
    p.truncate(np);
    Ok(Identification {
        diagnostics,
        newey_west_lags,
        biases,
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
