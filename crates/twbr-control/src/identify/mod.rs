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

/// A measured quantity: Σ weight·x[state] over `terms` — a state itself
/// ([`Channel::state`]), or a combination such as a wheel encoder's φ − θ (the wheel's
/// angle relative to the chassis that carries the encoder).
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// (index into x = [q, q̇r], weight).
    pub terms: Vec<(usize, f64)>,
}

impl Channel {
    /// The channel that measures state `i`.
    pub fn state(i: usize) -> Self {
        Channel {
            terms: vec![(i, 1.0)],
        }
    }

    /// The state it is, when it is one state with weight 1.
    pub fn as_state(&self) -> Option<usize> {
        match self.terms[..] {
            [(i, 1.0)] => Some(i),
            _ => None,
        }
    }

    /// A coordinate-kind channel (its first term a coordinate) or a quasi-velocity one.
    pub fn is_coordinate(&self, nq: usize) -> bool {
        self.terms.first().is_some_and(|&(i, _)| i < nq)
    }

    /// Its name: the state's name, or the combination written out (`phi_l-theta_b1`,
    /// `0.5*phi_l+0.5*phi_r`), with `states[i]` the name of state i.
    pub fn name(&self, states: &[&str]) -> String {
        if let Some(i) = self.as_state() {
            return states[i].to_string();
        }
        let mut out = String::new();
        for (k, &(i, w)) in self.terms.iter().enumerate() {
            let sign = if w < 0.0 {
                "-"
            } else if k > 0 {
                "+"
            } else {
                ""
            };
            let mag = w.abs();
            if mag == 1.0 {
                out.push_str(&format!("{sign}{}", states[i]));
            } else {
                out.push_str(&format!("{sign}{mag:?}*{}", states[i]));
            }
        }
        out
    }

    /// Its value at the state x.
    fn at(&self, x: &DVector<f64>) -> f64 {
        self.terms.iter().map(|&(i, w)| w * x[i]).sum()
    }

    /// Entry j of its row of a sensitivity matrix ∂x/∂(·): Σ w·s[(i, j)].
    fn rate(&self, s: &DMatrix<f64>, j: usize) -> f64 {
        self.terms.iter().map(|&(i, w)| w * s[(i, j)]).sum()
    }
}

/// A recorded trajectory: sample times, measured channels, applied torques.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// Sample times, strictly increasing.
    pub t: Vec<f64>,
    /// The measured channels.
    pub channels: Vec<Channel>,
    /// Per sample, the measured values of `channels`; None where a channel was not
    /// measured at that sample (a multi-rate log).
    pub y: Vec<Vec<Option<f64>>>,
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
    /// Measured channels with a constant offset to estimate: the measurement is the
    /// channel's value + b + noise. One offset per channel over all the records that
    /// measure it (the same sensor).
    pub bias: Vec<Channel>,
    /// The expected noise σ of some channels (a sensor's datasheet): a channel whose
    /// residual σ exceeds 1.5 times it is flagged in the diagnostics.
    pub noise: Vec<(Channel, f64)>,
}

/// The estimated constant offset of a measured channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Bias {
    /// The channel.
    pub channel: Channel,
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
            && self.noise == o.noise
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
            noise: Vec::new(),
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
    /// Per record, in the order given: its samples, windows, channel σ and diagnostics.
    pub records: Vec<RecordFit>,
    /// Samples used, over all records.
    pub samples: usize,
    /// Number of windows, over all records.
    pub windows: usize,
    /// Levenberg–Marquardt iterations in all fits.
    pub iterations: usize,
    /// The Newey–West lag truncation of the robust standard errors (samples).
    pub newey_west_lags: usize,
    /// The channel offsets of [`Settings::bias`], in its order.
    pub biases: Vec<Bias>,
}

/// What the fit says of one record.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordFit {
    /// Its samples (rows).
    pub samples: usize,
    /// Its windows.
    pub windows: usize,
    /// Each channel's noise σ as estimated from its residuals (in the order of
    /// `Recording::channels`).
    pub channel_std: Vec<f64>,
    /// Per channel (in the same order): is its residual white noise?
    pub diagnostics: Vec<ChannelDiagnostics>,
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
/// the raw residuals per record and channel (the measured samples only, in order).
struct Normal {
    jtj: DMatrix<f64>,
    jte: DVector<f64>,
    cost: f64,
    residuals: Vec<Vec<Vec<f64>>>,
}

/// One window: its record and its (first, last) samples, inclusive.
#[derive(Debug, Clone, Copy)]
struct Win {
    rec: usize,
    first: usize,
    last: usize,
}

struct Problem<'a> {
    model: &'a dyn DynModel,
    recs: &'a [Recording],
    wins: Vec<Win>,
    max_step: f64,
    hold: Hold,
    nx: usize,
    /// The model's parameter count: entries of p past it are channel offsets.
    np: usize,
    /// Per record and channel, the offset it carries: p[np + k].
    bias_of: Vec<Vec<Option<usize>>>,
    /// Measured entries over all records (the residuals).
    n_res: usize,
}

/// Per record and channel, a value (σ, a residual list, …).
type PerChannel<T> = Vec<Vec<T>>;

impl Problem<'_> {
    /// The offset added to channel `c` of record `r` at parameters `p`.
    fn offset(&self, p: &[f64], r: usize, c: usize) -> f64 {
        self.bias_of[r][c].map_or(0.0, |k| p[self.np + k])
    }

    /// ∂(offset of channel c of record r)/∂p[j]: 1 for the channel's own offset.
    fn offset_rate(&self, j: usize, r: usize, c: usize) -> f64 {
        if j >= self.np && self.bias_of[r][c] == Some(j - self.np) {
            1.0
        } else {
            0.0
        }
    }

    /// The state and sensitivities along window `w`.
    fn trace(&self, p: &[f64], est: &[usize], w: usize, z: &DVector<f64>) -> Result<Trace> {
        let win = self.wins[w];
        trace(
            self.model,
            p,
            est,
            &self.recs[win.rec],
            (win.first, win.last),
            z,
            self.max_step,
            self.hold,
        )
    }

    fn normal(
        &self,
        p: &[f64],
        est: &[usize],
        z: &[DVector<f64>],
        sigma: &PerChannel<f64>,
    ) -> Result<Normal> {
        let ne = est.len();
        let n = ne + self.wins.len() * self.nx;
        let mut jtj = DMatrix::zeros(n, n);
        let mut jte = DVector::zeros(n);
        let mut cost = 0.0;
        let mut residuals: PerChannel<Vec<f64>> = self
            .recs
            .iter()
            .map(|r| vec![Vec::new(); r.channels.len()])
            .collect();
        let mut row = DVector::zeros(ne + self.nx);
        for (w, win) in self.wins.iter().enumerate() {
            let rec = &self.recs[win.rec];
            let tr = self.trace(p, est, w, &z[w])?;
            let off = ne + w * self.nx;
            let idx: Vec<usize> = (0..ne).chain(off..off + self.nx).collect();
            for (k, (x, sz, sp)) in tr.points.iter().enumerate() {
                let i = win.first + k;
                for (c, ch) in rec.channels.iter().enumerate() {
                    let Some(y) = rec.y[i][c] else { continue };
                    let e = y - ch.at(x) - self.offset(p, win.rec, c);
                    residuals[win.rec][c].push(e);
                    let wgt = 1.0 / sigma[win.rec][c];
                    for j in 0..ne {
                        row[j] = (ch.rate(sp, j) + self.offset_rate(est[j], win.rec, c)) * wgt;
                    }
                    for j in 0..self.nx {
                        row[ne + j] = ch.rate(sz, j) * wgt;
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
    /// Per record and sample: gᵢ = Σ_c (∂ŷ/∂p − H_pz·H_zz⁻¹·∂ŷ/∂z)ᵀ·w_c²·e (ne).
    scores: Vec<Vec<DVector<f64>>>,
    /// Per record and channel: (Σᵢ P_{i,i+k} for k = 1..=lags, Σᵢ P_{i,i}), P the hat
    /// matrix of the window states (in weighted units) restricted to the channel's
    /// measured samples.
    hat: PerChannel<(Vec<f64>, f64)>,
}

impl Problem<'_> {
    /// One more pass at the final point (see [`FinalPass`]).
    fn final_pass(
        &self,
        nm: &Normal,
        p: &[f64],
        est: &[usize],
        z: &[DVector<f64>],
        sigma: &PerChannel<f64>,
        lags: usize,
    ) -> Result<FinalPass> {
        let ne = est.len();
        let nx = self.nx;
        let mut scores: Vec<Vec<DVector<f64>>> = vec![Vec::new(); self.recs.len()];
        let mut hat: PerChannel<(Vec<f64>, f64)> = self
            .recs
            .iter()
            .map(|r| vec![(vec![0.0; lags], 0.0); r.channels.len()])
            .collect();
        for (w, win) in self.wins.iter().enumerate() {
            let rec = &self.recs[win.rec];
            let nc = rec.channels.len();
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
            let tr = self.trace(p, est, w, &z[w])?;
            // Per channel, the weighted state rows of the window and H_zz⁻¹ times them.
            let mut rows: Vec<Vec<(DVector<f64>, DVector<f64>)>> = vec![Vec::new(); nc];
            for (k, (x, sz, sp)) in tr.points.iter().enumerate() {
                let i = win.first + k;
                let mut gi = DVector::zeros(ne);
                for (c, ch) in rec.channels.iter().enumerate() {
                    let Some(y) = rec.y[i][c] else { continue };
                    let wgt = 1.0 / sigma[win.rec][c];
                    let ew = (y - ch.at(x) - self.offset(p, win.rec, c)) * wgt;
                    let rz = DVector::from_fn(nx, |j, _| ch.rate(sz, j) * wgt);
                    let elim = &b * &rz;
                    for j in 0..ne {
                        let dp = (ch.rate(sp, j) + self.offset_rate(est[j], win.rec, c)) * wgt;
                        gi[j] += (dp - elim[j]) * ew;
                    }
                    let v = match &chol {
                        Some(c) => c.solve(&rz),
                        None => DVector::zeros(nx),
                    };
                    rows[c].push((rz, v));
                }
                scores[win.rec].push(gi);
            }
            for (c, r) in rows.iter().enumerate() {
                let h = &mut hat[win.rec][c];
                for a in 0..r.len() {
                    h.1 += r[a].0.dot(&r[a].1);
                    for k in 1..=lags {
                        if a + k < r.len() {
                            h.0[k - 1] += r[a].0.dot(&r[a + k].1);
                        }
                    }
                }
            }
        }
        Ok(FinalPass { scores, hat })
    }

    /// The Newey–West (Bartlett kernel, `lags` samples) sandwich covariance of the
    /// parameters from the scores gᵢ of [`FinalPass`]: F⁻¹·S·F⁻¹, S the long-run
    /// covariance of gᵢ, summed over the records (independent of each other). For white
    /// residuals S ≈ s²·F and this is s²·F⁻¹; for coloured ones it counts the correlation
    /// of neighbouring samples' scores that s²·F⁻¹ ignores.
    fn robust_covariance(
        &self,
        scores: &[Vec<DVector<f64>>],
        ne: usize,
        finv: &DMatrix<f64>,
        lags: usize,
    ) -> DMatrix<f64> {
        let mut s = DMatrix::zeros(ne, ne);
        for g in scores {
            let n = g.len();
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
        }
        // The degrees of freedom, as in s².
        let n_res = self.n_res as f64;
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
    sigma: &PerChannel<f64>,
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
        "the fit did not converge in {} Levenberg–Marquardt iterations (weighted cost \
         {:.6e}): the data determine some direction of the parameters and window states \
         poorly; start nearer the truth, estimate fewer parameters, add records, or allow \
         more iterations",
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
/// from the records `recs` jointly (one parameter set; each record with its own windows,
/// window states and channel σ), starting from `p0` (the others stay fixed). Errors: no
/// record, a record too short for one window, an offset or noise level of a channel no
/// record measures, or more unknowns than measurements, is [`ControlError::Invalid`]; a
/// fit that does not converge, or a model that diverges inside a window from the start,
/// is [`ControlError::Numerical`].
pub fn identify(
    model: &dyn DynModel,
    p0: &[f64],
    estimate: &[usize],
    recs: &[Recording],
    settings: &Settings,
) -> Result<Identification> {
    let info = model.info();
    let (nq, nk, _, _) = info.sizes();
    let nx = nq + nk;
    if recs.is_empty() {
        return Err(ControlError::Invalid("no record to fit".into()));
    }
    let mut wins = Vec::new();
    let mut per_record_windows = Vec::new();
    for (r, rec) in recs.iter().enumerate() {
        let w = windows(&rec.t, settings.window);
        if w.is_empty() {
            return Err(ControlError::Invalid(format!(
                "record {} is too short for one window",
                r + 1
            )));
        }
        let nu = info.inputs.len();
        let widths_ok = rec.y.len() == rec.t.len()
            && rec.u.len() == rec.t.len()
            && rec.y.iter().all(|y| y.len() == rec.channels.len())
            && rec.u.iter().all(|u| u.len() == nu);
        if !widths_ok {
            return Err(ControlError::Invalid(format!(
                "record {}: every sample needs one value (or None) per channel and {nu} inputs",
                r + 1
            )));
        }
        let terms_ok = rec
            .channels
            .iter()
            .all(|c| !c.terms.is_empty() && c.terms.iter().all(|&(i, w)| i < nx && w.is_finite()));
        let finite = rec.t.iter().all(|v| v.is_finite())
            && rec.y.iter().flatten().flatten().all(|v| v.is_finite())
            && rec.u.iter().flatten().all(|v| v.is_finite());
        if !terms_ok || !finite {
            return Err(ControlError::Invalid(format!(
                "record {}: a channel names no state or a state past the model's {nx}, or a \
                 value is not finite",
                r + 1
            )));
        }
        if let Some(c) = (0..rec.channels.len()).find(|&c| rec.y.iter().all(|y| y[c].is_none())) {
            return Err(ControlError::Invalid(format!(
                "record {}: channel {c} has no measurement",
                r + 1
            )));
        }
        per_record_windows.push(w.len());
        wins.extend(w.into_iter().map(|(first, last)| Win {
            rec: r,
            first,
            last,
        }));
    }
    let np = info.parameters.len();
    // The offsets, appended to p after the model's parameters: one per --bias channel,
    // shared by every record that measures it.
    let mut bias_of: PerChannel<Option<usize>> =
        recs.iter().map(|r| vec![None; r.channels.len()]).collect();
    for (k, b) in settings.bias.iter().enumerate() {
        if settings.bias[..k].contains(b) {
            return Err(ControlError::Invalid(format!(
                "the offset of channel {:?} is asked for twice",
                b.terms
            )));
        }
        let mut found = false;
        for (r, rec) in recs.iter().enumerate() {
            if let Some(c) = rec.channels.iter().position(|c| c == b) {
                bias_of[r][c] = Some(k);
                found = true;
            }
        }
        if !found {
            return Err(ControlError::Invalid(format!(
                "an offset of channel {:?}, which no record measures",
                b.terms
            )));
        }
    }
    let mut noise: PerChannel<Option<f64>> =
        recs.iter().map(|r| vec![None; r.channels.len()]).collect();
    for (b, sigma) in &settings.noise {
        let mut found = false;
        for (r, rec) in recs.iter().enumerate() {
            if let Some(c) = rec.channels.iter().position(|c| c == b) {
                noise[r][c] = Some(*sigma);
                found = true;
            }
        }
        if !found {
            return Err(ControlError::Invalid(format!(
                "a noise level of channel {:?}, which no record measures",
                b.terms
            )));
        }
    }
    let nb = settings.bias.len();
    let n_res: usize = recs
        .iter()
        .map(|r| r.y.iter().flatten().filter(|v| v.is_some()).count())
        .sum();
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
        bias_of,
        model,
        recs,
        wins: wins.clone(),
        max_step: settings.max_step,
        hold: settings.hold,
        nx,
        n_res,
    };
    // Window states start at the measurements: a state measured as itself at its first
    // measured sample of the window; the other entries at 0.
    let mut z: Vec<DVector<f64>> = wins
        .iter()
        .map(|win| {
            let rec = &recs[win.rec];
            let mut v = DVector::zeros(nx);
            for (c, ch) in rec.channels.iter().enumerate() {
                if let Some(s) = ch.as_state() {
                    if let Some(y) = (win.first..=win.last).find_map(|i| rec.y[i][c]) {
                        v[s] = y;
                    }
                }
            }
            v
        })
        .collect();
    let mut p = p0.to_vec();
    let mut est: Vec<usize> = estimate.iter().copied().chain(np..np + nb).collect();
    let mut found = Undetermined::default();
    // Channel σ: start from each channel's spread, then from the residuals.
    let mut sigma: PerChannel<f64> = recs
        .iter()
        .map(|rec| {
            (0..rec.channels.len())
                .map(|c| {
                    let v: Vec<f64> = rec.y.iter().filter_map(|y| y[c]).collect();
                    let n = v.len().max(1) as f64;
                    let mean = v.iter().sum::<f64>() / n;
                    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
                    var.sqrt().max(1e-9) * 1e-2
                })
                .collect()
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
    // What the prescreen left out, to be judged again at the estimate.
    let mut prescreened: Vec<usize> = found.unidentifiable.clone();
    let mut rounds = 0;
    let nm = loop {
        rounds += 1;
        let (nm, it) = fit(
            &prob, &mut p, &est, &mut z, &sigma, settings, &positive, iterations,
        )?;
        iterations += it;
        // Re-weight: each channel's σ from its residuals.
        let dof = (n_res - (est.len() + wins.len() * nx)) as f64 / n_res as f64;
        let new: PerChannel<f64> = nm
            .residuals
            .iter()
            .map(|rec| {
                rec.iter()
                    .map(|r| {
                        let ms = r.iter().map(|e| e * e).sum::<f64>() / r.len().max(1) as f64;
                        (ms / dof).sqrt().max(1e-15)
                    })
                    .collect()
            })
            .collect();
        let changed = new
            .iter()
            .flatten()
            .zip(sigma.iter().flatten())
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
            // The prescreen's s² is an upper bound, far above the final one when the
            // initial parameters are far off or states go unmeasured: a parameter it left
            // out is tried again with the s² of the estimate, and fitted if the same
            // screen as the others' keeps it.
            if !prescreened.is_empty() {
                let mut trial: Vec<usize> =
                    est.iter().copied().chain(prescreened.clone()).collect();
                let mut again = Undetermined::default();
                let mut p_trial = p.clone();
                let nm_trial = prob.normal(&p_trial, &trial, &z, &sigma)?;
                screen(
                    &nm_trial,
                    &mut trial,
                    &mut p_trial,
                    p0,
                    &mut again,
                    n_res,
                    nx,
                    limit,
                    true,
                    np,
                );
                let back: Vec<usize> = prescreened
                    .iter()
                    .copied()
                    .filter(|j| trial.contains(j))
                    .collect();
                prescreened.clear();
                if !back.is_empty() {
                    found.unidentifiable.retain(|j| !back.contains(j));
                    est = trial;
                    rounds = 0;
                    continue;
                }
            }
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
    let samples: usize = recs.iter().map(|r| r.t.len()).sum();
    let newey_west_lags = (samples as f64 / wins.len() as f64).round() as usize;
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
                channel: settings.bias[j - np].clone(),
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
    let all: Vec<f64> = nm.residuals.iter().flatten().flatten().copied().collect();
    let residual_rms = (all.iter().map(|e| e * e).sum::<f64>() / all.len() as f64).sqrt();
    let records = recs
        .iter()
        .enumerate()
        .map(|(r, rec)| {
            let kinds: Vec<bool> = rec.channels.iter().map(|c| c.is_coordinate(nq)).collect();
            RecordFit {
                samples: rec.t.len(),
                windows: per_record_windows[r],
                diagnostics: diagnostics::diagnose(
                    &kinds,
                    &nm.residuals[r],
                    &sigma[r],
                    settings.lags,
                    Some(&pass.hat[r]),
                    &noise[r],
                ),
                channel_std: sigma[r].clone(),
            }
        })
        .collect();
    p.truncate(np);
    Ok(Identification {
        newey_west_lags,
        biases,
        params: p,
        estimates,
        unidentifiable,
        combinations,
        correlation,
        residual_rms,
        records,
        samples,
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
