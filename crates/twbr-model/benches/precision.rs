//! Single-precision generated code (`flexible_twbr::single`) against the double-precision
//! code it is retyped from, as a caller uses them: 1,024 random states (angles and rates in
//! [−1, 1], torques in [−1, 1] N·m), coefficients from parameters the compiler cannot see
//! (`black_box`), the outputs of both checked close first.
//! Run: `cargo bench -p twbr-model --bench precision` (or `cargo xtask benchmarks`).

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::SVector;
use std::hint::black_box;
use twbr_model::flexible_twbr::{self as fx, single as fx32, NK, NQ, NU};

#[path = "common/uniform.rs"]
mod uniform;
use uniform::Uniform;

const STATES: usize = 1024;

type State<T> = (SVector<T, NQ>, SVector<T, NK>, SVector<T, NU>);

fn states() -> (Vec<State<f64>>, Vec<State<f32>>) {
    let mut rng = Uniform(16);
    let double: Vec<State<f64>> = (0..STATES)
        .map(|_| (rng.vector(), rng.vector(), rng.vector()))
        .collect();
    let single = double
        .iter()
        .map(|(q, qr, u)| (q.cast(), qr.cast(), u.cast()))
        .collect();
    (double, single)
}

fn precision(c: &mut Criterion) {
    let (double, single) = states();
    let p64 = black_box(fx::Params::default());
    let p32 = black_box(fx32::Params::from(&p64));
    let (c64, c32) = (fx::Coefficients::new(&p64), fx32::Coefficients::new(&p32));
    // Both compute the same thing: q̈r within 1e-4 of its scale at every state.
    for (d, s) in double.iter().zip(&single) {
        let a = fx::state_derivative_with(&d.0, &d.1, &d.2, &c64).unwrap();
        let b = fx32::state_derivative_with(&s.0, &s.1, &s.2, &c32).unwrap();
        let scale = a.qr_ddot.amax().max(1.0);
        let err = (a.qr_ddot - b.qr_ddot.cast::<f64>()).amax();
        assert!(err < 1e-4 * scale, "f32 and f64 disagree by {err:e}");
    }
    let mut g = c.benchmark_group("precision_state_derivative");
    g.bench_function("f64", |b| {
        b.iter(|| {
            for (q, qr, u) in black_box(&double) {
                black_box(fx::state_derivative_with(q, qr, u, black_box(&c64)).ok());
            }
        })
    });
    g.bench_function("f32", |b| {
        b.iter(|| {
            for (q, qr, u) in black_box(&single) {
                black_box(fx32::state_derivative_with(q, qr, u, black_box(&c32)).ok());
            }
        })
    });
    g.finish();
    let mut g = c.benchmark_group("precision_m_f_se");
    g.bench_function("f64", |b| {
        b.iter(|| {
            for (q, qr, _) in black_box(&double) {
                black_box(fx::dynamics(q, qr, black_box(&c64)));
            }
        })
    });
    g.bench_function("f32", |b| {
        b.iter(|| {
            for (q, qr, _) in black_box(&single) {
                black_box(fx32::dynamics(q, qr, black_box(&c32)));
            }
        })
    });
    g.finish();
}

criterion_group!(benches, precision);
criterion_main!(benches);
