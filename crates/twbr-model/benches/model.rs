//! Speed of the generated functions (statically sized, allocation-free).
//! Run: `cargo bench -p twbr-model`

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::SVector;
use std::hint::black_box;
use twbr_model::{flexible_twbr, rigid_twbr};

fn flexible(c: &mut Criterion) {
    let p = flexible_twbr::Params::default();
    let q = SVector::<f64, 7>::from([0.1, -0.2, 0.3, 0.4, -0.5, 0.6, 0.7]);
    let qr = SVector::<f64, 4>::from([0.5, -0.4, 0.3, 0.2]);
    let u = SVector::<f64, 2>::from([0.3, -0.7]);
    let mut g = c.benchmark_group("flexible_twbr");
    g.bench_function("mass_matrix", |b| {
        b.iter(|| flexible_twbr::mass_matrix(black_box(&q), black_box(&p)))
    });
    g.bench_function("forces", |b| {
        b.iter(|| flexible_twbr::forces(black_box(&q), black_box(&qr), black_box(&p)))
    });
    g.bench_function("input_matrix", |b| {
        b.iter(|| flexible_twbr::input_matrix(black_box(&q), black_box(&p)))
    });
    g.bench_function("state_derivative", |b| {
        b.iter(|| {
            flexible_twbr::state_derivative(
                black_box(&q),
                black_box(&qr),
                black_box(&u),
                black_box(&p),
            )
        })
    });
    g.finish();
}

fn rigid(c: &mut Criterion) {
    let p = rigid_twbr::Params::default();
    let q = SVector::<f64, 6>::from([0.1, -0.2, 0.3, 0.4, 0.6, 0.7]);
    let qr = SVector::<f64, 3>::from([0.5, -0.4, 0.3]);
    let u = SVector::<f64, 2>::from([0.3, -0.7]);
    c.bench_function("rigid_twbr/state_derivative", |b| {
        b.iter(|| {
            rigid_twbr::state_derivative(
                black_box(&q),
                black_box(&qr),
                black_box(&u),
                black_box(&p),
            )
        })
    });
}

criterion_group!(benches, flexible, rigid);
criterion_main!(benches);
