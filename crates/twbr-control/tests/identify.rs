//! Parameter identification on synthetic data (the protocol of docs/identification.md):
//! Hominid 1 (`flexible_twbr`) with "true" k, c, j_b1yy, j_b2yy tens of percent off the
//! defaults, balanced by a discrete LQR designed at the defaults (zero-order hold at the
//! sample rate) plus a chirp torque on both wheels, integrated by a fine fixed-step RK4
//! (eight steps per sample, not the identifier's integrator); Gaussian noise on every
//! recorded channel; identified from the defaults.

use twbr_control::identify::{identify, Identification, Recording, Settings};
use twbr_control::lqr::{self, Weights};
use twbr_control::trim::{trim, TrimSpec};
use twbr_model::DynModel;

/// The truth: defaults times these factors.
pub const TRUTH: [(&str, f64); 4] = [("k", 1.3), ("c", 0.7), ("j_b1yy", 1.25), ("j_b2yy", 0.8)];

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

/// A closed-loop record of `seconds` at `rate` Hz with noise σ (rad on coordinates, 10·σ
/// rad/s on quasi-velocities); the chirp goes from 0.2 to 4 Hz on both wheels (straight
/// line). Returns the record and the true parameters.
pub fn record(
    model: &dyn DynModel,
    rate: f64,
    sigma: f64,
    seconds: f64,
    seed: u64,
) -> (Recording, Vec<f64>) {
    let info = model.info();
    let (nq, nk, nu, _) = info.sizes();
    let defaults = info.default_params();
    let mut truth = defaults.clone();
    for (name, f) in TRUTH {
        truth[info.param_index(name).unwrap()] *= f;
    }
    // The controller is designed at the defaults: the engineer's model before the fit.
    let spec = TrimSpec::defaults(model, &defaults).unwrap();
    let point = trim(model, &defaults, &spec, Default::default())
        .unwrap()
        .point;
    let design = lqr::design(model, &defaults, &point, &Weights::default(), &[]).unwrap();
    let kept = design.model.kept.clone();
    let x_star = point.x();
    let dt = 1.0 / rate;
    let n = (seconds * rate).round() as usize;
    let mut noise = Noise(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let mut x: Vec<f64> = x_star.clone();
    x[nq] = 0.0;
    x[3] = 0.02; // a small initial tilt of the lower body
    let mut rec = Recording {
        t: Vec::new(),
        channels: (0..nq + nk).collect(),
        y: Vec::new(),
        u: Vec::new(),
    };
    let f = |x: &[f64], u: &[f64]| -> Vec<f64> {
        let (qd, qdd) = model
            .state_derivative(&x[..nq], &x[nq..], u, &truth)
            .unwrap();
        qd.iter().chain(qdd.iter()).copied().collect()
    };
    for i in 0..n {
        let t = i as f64 * dt;
        let y: Vec<f64> = x
            .iter()
            .enumerate()
            .map(|(j, v)| v + noise.normal() * if j < nq { sigma } else { 10.0 * sigma })
            .collect();
        // u = u* − K (ŷ_d − x*_d) + chirp, held for one sample.
        let phase = 2.0 * std::f64::consts::PI * (0.2 * t + (4.0 - 0.2) * t * t / (2.0 * seconds));
        let chirp = 0.4 * phase.sin();
        let u: Vec<f64> = (0..nu)
            .map(|a| {
                let fb: f64 = kept
                    .iter()
                    .enumerate()
                    .map(|(c, &j)| design.k[(a, c)] * (y[j] - x_star[j]))
                    .sum();
                point.u[a] - fb + chirp
            })
            .collect();
        rec.t.push(t);
        rec.y.push(y);
        rec.u.push(u.clone());
        let h = dt / 8.0;
        for _ in 0..8 {
            let k1 = f(&x, &u);
            let at = |k: &[f64], s: f64| -> Vec<f64> {
                x.iter().zip(k).map(|(a, b)| a + s * b).collect()
            };
            let k2 = f(&at(&k1, h / 2.0), &u);
            let k3 = f(&at(&k2, h / 2.0), &u);
            let k4 = f(&at(&k3, h), &u);
            for j in 0..x.len() {
                x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
        }
    }
    (rec, truth)
}

fn names(model: &dyn DynModel, list: &[&str]) -> Vec<usize> {
    list.iter()
        .map(|n| model.info().param_index(n).unwrap())
        .collect()
}

/// The error table of docs/identification.md: truth, estimate, std error, for noise σ
/// and sample rate; asserts each estimate within 4 σ and a few percent of the truth.
fn check(model: &dyn DynModel, rate: f64, sigma: f64, seconds: f64, seed: u64) -> Identification {
    let (rec, truth) = record(model, rate, sigma, seconds, seed);
    let est = names(model, &["k", "c", "j_b1yy", "j_b2yy", "j_b1zz"]);
    let defaults = model.info().default_params();
    let r = identify(model, &defaults, &est, &rec, &Settings::default()).unwrap();
    for e in &r.estimates {
        let name = model.info().parameters[e.index].name;
        let t = truth[e.index];
        let err = e.value - t;
        println!(
            "| {rate:.0} Hz | {sigma:.0e} | {name} | {t:.6} | {:.6} | {:+.2} % | {:.2e} | {:.2} |",
            e.value,
            100.0 * err / t,
            e.std_error,
            err.abs() / e.std_error
        );
        assert!(
            err.abs() < 4.0 * e.std_error,
            "{name}: error {err:.3e} vs σ {:.3e}",
            e.std_error
        );
        assert!(
            err.abs() < 0.05 * t.abs(),
            "{name}: {:.2} % off",
            100.0 * err / t
        );
    }
    let unid: Vec<&str> = r
        .unidentifiable
        .iter()
        .map(|&i| model.info().parameters[i].name)
        .collect();
    println!("{rate:.0} Hz, σ {sigma:.0e}: unidentifiable {unid:?}, residual RMS {:.3e}, {} windows, {} iterations", r.residual_rms, r.windows, r.iterations);
    assert_eq!(
        unid,
        ["j_b1zz"],
        "straight-line driving cannot determine the yaw inertia"
    );
    r
}

#[test]
fn recovers_k_c_and_the_pitch_inertias_and_names_the_yaw_inertia() {
    let model = twbr_model::model("flexible_twbr").unwrap();
    let r = check(model, 200.0, 1e-4, 6.0, 1);
    assert_eq!(r.estimates.len(), 4);
}

/// The table of docs/identification.md (two noise levels, two rates):
/// `cargo test -p twbr-control --release --test identify -- --ignored --nocapture`.
#[test]
#[ignore = "the full table takes about a minute in release"]
fn error_table() {
    let model = twbr_model::model("flexible_twbr").unwrap();
    for (rate, sigma, seed) in [
        (100.0, 1e-4, 2),
        (100.0, 1e-3, 3),
        (500.0, 1e-4, 4),
        (500.0, 1e-3, 5),
    ] {
        check(model, rate, sigma, 10.0, seed);
    }
}
