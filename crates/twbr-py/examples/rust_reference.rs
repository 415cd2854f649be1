//! The Rust side of `cargo xtask bench-python`: ns per state of flexible_twbr's
//! `Evaluator::state_derivative` and `Evaluator::linearize` (parameters built once, the
//! fastest Rust path), and of the `DynModel` calls the binding makes (the model prepared
//! at its defaults once, `DynModel::prepare`, then `PreparedModel::state_derivative_into`
//! and `PreparedModel::linearize_into`, row-major into slices), over 10 000 random states,
//! best of 15 runs. One JSON line on stdout. Built only with the feature `bench` (not by the test build).

use nalgebra::{SVector, Vector2};
use std::hint::black_box;
use std::time::Instant;
use twbr_model::flexible_twbr::{Evaluator, Params};

const STATES: usize = 10_000;
const RUNS: usize = 15;

/// A small xorshift generator: the same states on every run, no dependency.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// The best of `RUNS` runs of `f` over every state, in ns per state.
fn best(mut f: impl FnMut()) -> f64 {
    (0..RUNS)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e9 / STATES as f64
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let xs: Vec<[f64; 11]> = (0..STATES)
        .map(|_| std::array::from_fn(|i| rng.uniform(-0.5, 0.5) * if i < 7 { 1.0 } else { 2.0 }))
        .collect();
    let us: Vec<[f64; 2]> = (0..STATES)
        .map(|_| [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)])
        .collect();
    let ev = Evaluator::new(&Params::default());
    let model = twbr_model::model("flexible_twbr").expect("flexible_twbr is generated");
    let prepared = model
        .prepare(&model.info().default_params())
        .expect("the defaults are valid");
    let evaluator_sd = best(|| {
        for (x, u) in xs.iter().zip(&us) {
            let q = SVector::<f64, 7>::from_column_slice(&x[..7]);
            let qr = SVector::<f64, 4>::from_column_slice(&x[7..]);
            let _ = black_box(ev.state_derivative(&q, &qr, &Vector2::new(u[0], u[1])));
        }
    });
    let evaluator_lin = best(|| {
        for (x, u) in xs.iter().zip(&us) {
            let q = SVector::<f64, 7>::from_column_slice(&x[..7]);
            let qr = SVector::<f64, 4>::from_column_slice(&x[7..]);
            let _ = black_box(ev.linearize(&q, &qr, &Vector2::new(u[0], u[1])));
        }
    });
    let mut out = [0.0; 11];
    let dyn_sd = best(|| {
        for (x, u) in xs.iter().zip(&us) {
            let _ = black_box(prepared.state_derivative_into(&x[..7], &x[7..], u, &mut out));
        }
    });
    let (mut a, mut b) = ([0.0; 121], [0.0; 22]);
    let dyn_lin = best(|| {
        for (x, u) in xs.iter().zip(&us) {
            let _ = black_box(prepared.linearize_into(&x[..7], &x[7..], u, &mut a, &mut b));
        }
    });
    println!(
        "{{\"evaluator_state_derivative_ns\": {evaluator_sd}, \"evaluator_linearize_ns\": \
         {evaluator_lin}, \"dyn_state_derivative_ns\": {dyn_sd}, \"dyn_linearize_ns\": {dyn_lin}}}"
    );
}
