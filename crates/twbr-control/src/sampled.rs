//! The sampled closed loop: the LQR as a real controller runs it, on the nonlinear model.
//!
//! - **Sampling.** The controller runs only at t_k = k·T, T = 1/rate, which must be a
//!   whole number of output intervals dt. At t_k it reads the design state (cyclic
//!   coordinates dropped, see [`crate::design`]): exactly, or with Gaussian noise and
//!   quantization on the entries named, or — with the estimator — the estimate of the
//!   steady-state Kalman filter of [`crate::kalman`] fed with the noisy, quantized
//!   measurements of those entries only.
//! - **Law.** u_k = sat(u* − K (x̂_k − x*)), with K the discrete LQR for dt = T
//!   ([`crate::dlqr`], [`Gain::Discrete`]) or the continuous LQR gain used as it is
//!   ([`Gain::Continuous`], an emulated design).
//! - **Hold and delay.** The command u_k is applied `delay` samples late, over
//!   [t_{k+delay}, t_{k+delay+1}), held constant (zero-order hold); before the first
//!   delayed command arrives the motors hold the trimmed u*.
//! - **Plant.** Between samples (and at a push, see [`crate::closed_loop`]) the nonlinear
//!   model is integrated from the state reached, with that constant torque — the
//!   integrator restarts at every sample. The rows stay on the grid of dt.
//! - **Measurements.** y = round((x + σ·n) / step)·step, n ~ N(0, 1) from ChaCha8 seeded
//!   with `seed` (Box–Muller), so runs are deterministic; no noise when σ is not given,
//!   no rounding when step is not.
//! - **Estimator.** The current estimator x̂[k|k] = x̂[k|k−1] + M (y_k − C x̂[k|k−1]),
//!   then x̂[k+1|k] = A_d x̂[k|k] + B_d (ū_k − u*) with ū_k the torque actually applied
//!   over the sample (the delayed, saturated command, which the controller knows). It
//!   starts at x̂[0|−1] = x* (it does not know the initial tilt). The filter's sensor
//!   noise is the σ of each measured entry; its process noise the default of
//!   [`crate::kalman`] (σ = 1 per input).

use crate::closed_loop::{push_velocity, BalanceRun, Push};
use crate::design::DesignModel;
use crate::dlqr;
use crate::error::{ControlError, Result};
use crate::kalman::{self, KalmanDesign, NoiseSpec};
use crate::law::check_limit;
use crate::lqr::{LqrDesign, Weights};
use nalgebra::{DMatrix, DVector};
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};
use std::collections::VecDeque;
use twbr_model::DynModel;
use twbr_sim::run::{simulate_partial, Settings};
use twbr_sim::scenario::Scenario;
use twbr_sim::system::ConstantTorque;
use twbr_sim::SimError;

/// The default seed of the measurement noise.
pub const DEFAULT_SEED: u64 = 1;

/// Which gain the sampled controller applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Gain {
    /// The discrete LQR designed for the sample period (same weights).
    #[default]
    Discrete,
    /// The continuous LQR gain, applied at the samples as it is.
    Continuous,
}

impl Gain {
    /// `discrete` or `continuous`.
    pub fn name(self) -> &'static str {
        match self {
            Gain::Discrete => "discrete",
            Gain::Continuous => "continuous",
        }
    }
}

/// How the controller is sampled and what it measures.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledSpec {
    /// Control rate, Hz.
    pub rate: f64,
    /// Delay of the applied torque, in samples.
    pub delay: usize,
    /// (design-state name, σ > 0): Gaussian noise on that measurement.
    pub sensor_noise: Vec<(String, f64)>,
    /// (design-state name, step > 0): the measurement is rounded to a multiple of step.
    pub quantize: Vec<(String, f64)>,
    /// Feed the Kalman filter with the measurements of the `sensor_noise` entries.
    pub estimator: bool,
    /// Discrete or continuous gain.
    pub gain: Gain,
    /// Seed of the noise.
    pub seed: u64,
}

/// A sampled controller, designed: gains, what it measures, and the filter.
#[derive(Debug, Clone)]
pub struct SampledLoop {
    /// The specification it was built from.
    pub spec: SampledSpec,
    /// The sample period, s.
    pub period: f64,
    /// Output rows per sample.
    pub rows_per_sample: usize,
    kept: Vec<usize>,
    x_star: Vec<f64>,
    u_star: Vec<f64>,
    k: DMatrix<f64>,
    /// Per design-state entry: (σ, step), 0 for none.
    noise: Vec<(f64, f64)>,
    /// The filter, with the design-state indices it measures.
    pub kalman: Option<(KalmanDesign, Vec<usize>)>,
}

fn index_of(dm: &DesignModel, flag: &str, name: &str) -> Result<usize> {
    dm.names.iter().position(|n| *n == name).ok_or_else(|| {
        ControlError::Invalid(format!(
            "{flag} {name}: not in the design state ({})",
            dm.names.join(", ")
        ))
    })
}

fn positive_entries(
    dm: &DesignModel,
    flag: &str,
    list: &[(String, f64)],
) -> Result<Vec<(usize, f64)>> {
    let mut out: Vec<(usize, f64)> = Vec::new();
    for (name, v) in list {
        let i = index_of(dm, flag, name)?;
        if !(v.is_finite() && *v > 0.0) {
            return Err(ControlError::Invalid(format!(
                "{flag} {name}: must be a positive finite number, got {v}"
            )));
        }
        if out.iter().any(|(j, _)| *j == i) {
            return Err(ControlError::Invalid(format!("{flag} {name}: given twice")));
        }
        out.push((i, *v));
    }
    Ok(out)
}

impl SampledLoop {
    /// Designs the sampled controller about `design`'s point (its design state and, for
    /// [`Gain::Continuous`], its gain), with `weights` and `keep` for the discrete design,
    /// for output interval `dt`.
    pub fn new(
        model: &dyn DynModel,
        p: &[f64],
        design: &LqrDesign,
        weights: &Weights,
        keep: &[usize],
        spec: SampledSpec,
        dt: f64,
    ) -> Result<SampledLoop> {
        let rate = spec.rate;
        if !(rate.is_finite() && rate > 0.0) {
            return Err(ControlError::Invalid(format!(
                "--control-rate {rate}: the control rate must be a positive finite number of Hz"
            )));
        }
        let period = 1.0 / rate;
        let n = (period / dt).round();
        if !(n >= 1.0 && (n * dt - period).abs() <= 1e-9 * period) {
            return Err(ControlError::Invalid(format!(
                "--control-rate {rate}: the sample period 1/{rate} s must be a whole number of \
                 output intervals --dt {dt} s"
            )));
        }
        let dm = &design.model;
        let sensors = positive_entries(dm, "--sensor-noise", &spec.sensor_noise)?;
        let steps = positive_entries(dm, "--quantize", &spec.quantize)?;
        let mut noise = vec![(0.0, 0.0); dm.names.len()];
        for &(i, s) in &sensors {
            noise[i].0 = s;
        }
        for &(i, q) in &steps {
            noise[i].1 = q;
        }
        let kalman = if spec.estimator {
            if sensors.is_empty() {
                return Err(ControlError::Invalid(
                    "--estimator kalman needs the measurements: give --sensor-noise NAME=SIGMA \
                     for each measured entry"
                        .into(),
                ));
            }
            if let Some(&(i, _)) = steps
                .iter()
                .find(|(i, _)| !sensors.iter().any(|(j, _)| j == i))
            {
                return Err(ControlError::Invalid(format!(
                    "--quantize {}: not measured; with --estimator kalman only the \
                     --sensor-noise entries are measured",
                    dm.names[i]
                )));
            }
            let noise_spec = NoiseSpec {
                measure: spec.sensor_noise.iter().map(|(n, _)| n.clone()).collect(),
                sensor: spec.sensor_noise.clone(),
                process: Vec::new(),
            };
            let kd = kalman::design(model, p, &design.point, keep, period, &noise_spec)?;
            Some((kd, sensors.iter().map(|(i, _)| *i).collect()))
        } else {
            None
        };
        let k = match spec.gain {
            Gain::Continuous => design.k.clone(),
            Gain::Discrete => {
                dlqr::design(model, p, &design.point, weights, keep, period)?
                    .dare
                    .k
            }
        };
        let x = design.point.x();
        Ok(SampledLoop {
            period,
            rows_per_sample: n as usize,
            kept: dm.kept.clone(),
            x_star: dm.kept.iter().map(|&i| x[i]).collect(),
            u_star: design.point.u.clone(),
            k,
            noise,
            kalman,
            spec,
        })
    }

    /// One line for titles and tables, e.g. `discrete gain at 200 Hz, delay 1 sample`.
    pub fn describe(&self) -> String {
        let s = &self.spec;
        let mut out = format!(
            "{} gain at {} Hz, delay {} sample{}",
            s.gain.name(),
            s.rate,
            s.delay,
            if s.delay == 1 { "" } else { "s" }
        );
        let list = |v: &[(String, f64)]| {
            v.iter()
                .map(|(n, x)| format!("{n} {x}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        if !s.sensor_noise.is_empty() {
            out.push_str(&format!(", sensor noise σ: {}", list(&s.sensor_noise)));
        }
        if !s.quantize.is_empty() {
            out.push_str(&format!(", quantized: {}", list(&s.quantize)));
        }
        if s.estimator {
            out.push_str(", Kalman estimate");
        }
        if !s.sensor_noise.is_empty() {
            out.push_str(&format!(", seed {}", s.seed));
        }
        out
    }

    fn measure(&self, x: &[f64], rng: &mut ChaCha8Rng, j: usize) -> f64 {
        let (sigma, step) = self.noise[j];
        let mut y = x[self.kept[j]];
        if sigma > 0.0 {
            y += sigma * gaussian(rng);
        }
        if step > 0.0 {
            y = (y / step).round() * step;
        }
        y - self.x_star[j]
    }

    /// Runs the sampled loop on the nonlinear `model` from `initial` = (q0, q̇r0) with `settings`
    /// (its dt must be the one the loop was built for), pushed by `push`, with torque
    /// saturation `limit`. `inputs` holds the torque applied from each row on.
    pub fn run(
        &self,
        model: &'static dyn DynModel,
        p: &[f64],
        initial: (&[f64], &[f64]),
        settings: &Settings,
        push: Option<Push>,
        limit: Option<f64>,
    ) -> std::result::Result<BalanceRun, SimError> {
        check_limit(limit).map_err(|e| SimError::Config(e.to_string()))?;
        let (nq, nk, nu, _) = model.info().sizes();
        let dt = settings.dt;
        let n = self.rows_per_sample;
        if ((n as f64) * dt - self.period).abs() > 1e-9 * self.period {
            return Err(SimError::Config(format!(
                "the sampled loop was built for another output interval than dt = {dt}"
            )));
        }
        let last_row = twbr_sim::run::check_settings(settings)?.n;
        let push_row = crate::closed_loop::push_row(push, settings, nk)?;
        let nx = self.kept.len();
        let mut rng = ChaCha8Rng::seed_from_u64(self.spec.seed);
        let mut pending: VecDeque<Vec<f64>> =
            std::iter::repeat_n(self.u_star.clone(), self.spec.delay).collect();
        let mut u_apply = self.u_star.clone();
        let mut prior = DVector::<f64>::zeros(nx);
        let (q0, qr0) = initial;
        let mut x: Vec<f64> = q0.iter().chain(qr0).copied().collect();
        let mut traj: Option<twbr_sim::trajectory::Trajectory> = None;
        let mut inputs: Vec<Vec<f64>> = Vec::new();
        let mut fault = None;
        let mut push_time = None;
        let mut r = 0usize;
        let quiet = &mut |_: usize, _: usize| {};
        loop {
            if let Some((k, pu)) = push_row {
                if k == r {
                    let qr1 = push_velocity(model, p, &x[..nq], &x[nq..], &pu)?;
                    x[nq..].copy_from_slice(&qr1);
                    push_time = Some(r as f64 * dt);
                }
            }
            if r.is_multiple_of(n) {
                // The sample: measure, estimate, command; the torque applied from now on.
                let xhat = match &self.kalman {
                    None => {
                        DVector::from_iterator(nx, (0..nx).map(|j| self.measure(&x, &mut rng, j)))
                    }
                    Some((kd, measured)) => {
                        let y = DVector::from_iterator(
                            measured.len(),
                            measured.iter().map(|&j| self.measure(&x, &mut rng, j)),
                        );
                        let innovation = &y - &kd.c * &prior;
                        &prior + &kd.m * innovation
                    }
                };
                let mut u = self.u_star.clone();
                let du = &self.k * &xhat;
                for (i, ui) in u.iter_mut().enumerate() {
                    *ui -= du[i];
                    if let Some(l) = limit {
                        *ui = ui.clamp(-l, l);
                    }
                }
                pending.push_back(u);
                u_apply = pending
                    .pop_front()
                    .expect("the queue holds delay + 1 commands");
                if let Some((kd, _)) = &self.kalman {
                    let dv = DVector::from_iterator(
                        nu,
                        u_apply.iter().zip(&self.u_star).map(|(a, b)| a - b),
                    );
                    prior = &kd.a_d * &xhat + &kd.b_d * dv;
                }
            }
            let mut end = ((r / n) + 1) * n;
            end = end.min(last_row);
            if let Some((k, _)) = push_row {
                if k > r && k < end {
                    end = k;
                }
            }
            let rows = end.saturating_sub(r);
            let s = Settings {
                t_end: rows as f64 * dt,
                ..*settings
            };
            let scenario = Scenario {
                q0: x[..nq].to_vec(),
                qr_dot0: x[nq..].to_vec(),
                t_end: s.t_end,
                dt,
                ..Scenario::free(model.info())
            };
            let law = ConstantTorque(u_apply.clone());
            let out = simulate_partial(model, p, &scenario, &law, &s, quiet)?;
            let seg = out.traj;
            match &mut traj {
                None => {
                    inputs.extend(std::iter::repeat_n(u_apply.clone(), seg.t.len()));
                    traj = Some(seg.clone());
                }
                Some(t) => {
                    // The segment's first row replaces the previous segment's last one
                    // (the same state, or the state just after a push).
                    t.t.pop();
                    t.states.pop();
                    t.energy.pop();
                    inputs.pop();
                    t.t.extend((0..seg.t.len()).map(|i| (r + i) as f64 * dt));
                    t.states.extend(seg.states.iter().cloned());
                    t.energy.extend(seg.energy.iter().copied());
                    inputs.extend(std::iter::repeat_n(u_apply.clone(), seg.t.len()));
                    t.stats.evaluations += seg.stats.evaluations;
                    t.stats.accepted += seg.stats.accepted;
                    t.stats.rejected += seg.stats.rejected;
                    t.stopped_at = seg.stopped_at.map(|s| s + r as f64 * dt);
                }
            }
            if out.fault.is_some() {
                fault = out.fault;
                break;
            }
            x = seg.states.last().expect("a run has its first row").clone();
            r = end;
            if r >= last_row {
                break;
            }
        }
        Ok(BalanceRun {
            traj: traj.expect("at least one segment runs"),
            inputs,
            fault,
            push_time,
        })
    }
}

/// A standard normal deviate (Box–Muller, the cosine branch), from two uniforms in (0, 1].
fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let uniform =
        |rng: &mut ChaCha8Rng| ((rng.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64);
    let u1 = uniform(rng);
    let u2 = uniform(rng);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_has_unit_variance_and_is_seeded() {
        let mut a = ChaCha8Rng::seed_from_u64(7);
        let mut b = ChaCha8Rng::seed_from_u64(7);
        let n = 20_000;
        let xs: Vec<f64> = (0..n).map(|_| gaussian(&mut a)).collect();
        assert!(xs.iter().all(|x| x.is_finite()));
        assert_eq!(
            xs[..10],
            (0..10).map(|_| gaussian(&mut b)).collect::<Vec<_>>()[..]
        );
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(
            mean.abs() < 0.03 && (var - 1.0).abs() < 0.05,
            "{mean} {var}"
        );
    }
}
