//! The synthetic records of the identification protocol (docs/identification.md): a robot
//! whose "true" parameters differ from the defaults, balanced by the LQR designed at the
//! defaults — computed at each sample from noisy measurements and held until the next
//! (zero-order hold) — plus a chirp torque on every input, integrated by a fixed-step RK4
//! with `substeps` steps per sample (not the identifier's integrator), with Gaussian
//! noise on every recorded channel.

use super::{Channel, Recording};
use crate::error::{ControlError, Result};
use crate::lqr::{self, Weights};
use crate::trim::{trim, TrimSpec};
use twbr_model::DynModel;

/// What to record.
#[derive(Debug, Clone, PartialEq)]
pub struct Protocol {
    /// (parameter name, factor on its default): the true robot.
    pub truth: Vec<(String, f64)>,
    /// Sample rate, Hz.
    pub rate: f64,
    /// Noise σ on each coordinate (its unit); 10·σ on each quasi-velocity.
    pub sigma: f64,
    /// Length of the record, seconds.
    pub seconds: f64,
    /// Chirp amplitude (input units), added to every input.
    pub chirp_amplitude: f64,
    /// Chirp start and end frequency, Hz (linear sweep over the record).
    pub chirp_hz: (f64, f64),
    /// Initial tilt: (coordinate name, value).
    pub initial: Vec<(String, f64)>,
    /// RK4 steps per sample of the plant.
    pub substeps: usize,
    /// Seed of the noise.
    pub seed: u64,
}

/// A deterministic Gaussian source (xorshift64*, Box–Muller).
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }
}

/// The record of `spec` on `model` and the true parameter vector. Errors: an unknown
/// name, or a trim or design that fails at the defaults.
pub fn record(model: &dyn DynModel, spec: &Protocol) -> Result<(Recording, Vec<f64>)> {
    let info = model.info();
    let (nq, nk, nu, _) = info.sizes();
    let defaults = info.default_params();
    let mut truth = defaults.clone();
    for (name, f) in &spec.truth {
        let i = info
            .param_index(name)
            .ok_or_else(|| ControlError::Invalid(format!("unknown parameter '{name}'")))?;
        truth[i] *= f;
    }
    // The controller is designed at the defaults: the engineer's model before the fit.
    let trim_spec = TrimSpec::defaults(model, &defaults)?;
    let point = trim(model, &defaults, &trim_spec, Default::default())?.point;
    let design = lqr::design(model, &defaults, &point, &Weights::default(), &[])?;
    let x_star = point.x();
    let mut x = x_star.clone();
    for (name, v) in &spec.initial {
        let i = info
            .coordinates
            .iter()
            .position(|c| c.name == name)
            .ok_or_else(|| ControlError::Invalid(format!("unknown coordinate '{name}'")))?;
        x[i] = *v;
    }
    let dt = 1.0 / spec.rate;
    let n = (spec.seconds * spec.rate).round() as usize;
    let mut noise = Noise(spec.seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let mut rec = Recording {
        t: Vec::with_capacity(n),
        channels: (0..nq + nk).map(Channel::state).collect(),
        y: Vec::with_capacity(n),
        u: Vec::with_capacity(n),
    };
    let f = |x: &[f64], u: &[f64]| -> Result<Vec<f64>> {
        let (qd, qdd) = model.state_derivative(&x[..nq], &x[nq..], u, &truth)?;
        Ok(qd.iter().chain(qdd.iter()).copied().collect())
    };
    let (f0, f1) = spec.chirp_hz;
    for i in 0..n {
        let t = i as f64 * dt;
        let y: Vec<f64> = x
            .iter()
            .enumerate()
            .map(|(j, v)| v + noise.normal() * spec.sigma * if j < nq { 1.0 } else { 10.0 })
            .collect();
        // u = u* − K (y_d − x*_d) + chirp, held for one sample.
        let phase =
            2.0 * std::f64::consts::PI * (f0 * t + (f1 - f0) * t * t / (2.0 * spec.seconds));
        let chirp = spec.chirp_amplitude * phase.sin();
        let u: Vec<f64> = (0..nu)
            .map(|a| {
                let fb: f64 = design
                    .model
                    .kept
                    .iter()
                    .enumerate()
                    .map(|(c, &j)| design.k[(a, c)] * (y[j] - x_star[j]))
                    .sum();
                point.u[a] - fb + chirp
            })
            .collect();
        rec.t.push(t);
        rec.y.push(y.iter().copied().map(Some).collect());
        rec.u.push(u.clone());
        let h = dt / spec.substeps as f64;
        for _ in 0..spec.substeps {
            let at = |k: &[f64], s: f64| -> Vec<f64> {
                x.iter().zip(k).map(|(a, b)| a + s * b).collect()
            };
            let k1 = f(&x, &u)?;
            let k2 = f(&at(&k1, h / 2.0), &u)?;
            let k3 = f(&at(&k2, h / 2.0), &u)?;
            let k4 = f(&at(&k3, h), &u)?;
            for j in 0..x.len() {
                x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
        }
    }
    Ok((rec, truth))
}

impl Recording {
    /// The record as the CSV `twbr identify` reads: `t`, the channels' names, the inputs'
    /// names; numbers in Rust's shortest round-trip form.
    pub fn csv(&self, model: &dyn DynModel) -> String {
        let info = model.info();
        let states: Vec<&str> = info
            .coordinates
            .iter()
            .chain(info.quasi_velocities)
            .map(|s| s.name)
            .collect();
        let mut header = vec!["t".to_string()];
        header.extend(self.channels.iter().map(|c| c.name(&states)));
        header.extend(info.inputs.iter().map(|s| s.name.to_string()));
        let mut out = header.join(",");
        out.push('\n');
        for ((t, y), u) in self.t.iter().zip(&self.y).zip(&self.u) {
            // An unmeasured cell is empty.
            let row: Vec<String> = std::iter::once(Some(t))
                .chain(y.iter().map(Option::as_ref))
                .chain(u.iter().map(Some))
                .map(|v| v.map_or(String::new(), |v| format!("{v:?}")))
                .collect();
            out.push_str(&row.join(","));
            out.push('\n');
        }
        out
    }
}
