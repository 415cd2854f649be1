//! Evaluation cost of the N-segment trunk family against N: `state_derivative` (m, f, SE,
//! the Cholesky solve and q̇ = Sᵀq̇r) of each generated member `segmented_twbr_n{N}`, and
//! of `flexible_twbr` in the same run for reference.
//!
//! Run: `cargo bench -p twbr-model --bench segments` (add `--features segments-32` for
//! N = 32, the opt-in member; `cargo xtask scale-report --bench` does). Criterion writes
//! `target/criterion/segments/state_derivative/<N>/new/estimates.json`, which
//! `cargo xtask scale-report` reads for its table and plot.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::SVector;
use std::hint::black_box;
#[cfg(feature = "segments-32")]
use twbr_model::segmented_twbr_n32;
use twbr_model::{
    flexible_twbr, segmented_twbr_n1, segmented_twbr_n16, segmented_twbr_n2, segmented_twbr_n4,
    segmented_twbr_n8,
};

/// A fixed, generic state: every angle and rate nonzero and different.
fn state<const N: usize>(scale: f64, phase: f64) -> SVector<f64, N> {
    SVector::from_fn(|i, _| scale * ((i as f64) * 1.3 + phase).sin())
}

macro_rules! bench_member {
    ($group:expr, $id:expr, $m:ident) => {{
        let p = $m::Params::default();
        let q = state::<{ $m::NQ }>(0.5, 0.2);
        let qr = state::<{ $m::NK }>(0.8, 1.1);
        let u = state::<{ $m::NU }>(0.5, 0.7);
        $group.bench_function($id, |b| {
            b.iter(|| {
                $m::state_derivative(black_box(&q), black_box(&qr), black_box(&u), black_box(&p))
            })
        });
    }};
}

fn segments(c: &mut Criterion) {
    let mut g = c.benchmark_group("segments");
    bench_member!(
        g,
        BenchmarkId::new("state_derivative", 1),
        segmented_twbr_n1
    );
    bench_member!(
        g,
        BenchmarkId::new("state_derivative", 2),
        segmented_twbr_n2
    );
    bench_member!(
        g,
        BenchmarkId::new("state_derivative", 4),
        segmented_twbr_n4
    );
    bench_member!(
        g,
        BenchmarkId::new("state_derivative", 8),
        segmented_twbr_n8
    );
    bench_member!(
        g,
        BenchmarkId::new("state_derivative", 16),
        segmented_twbr_n16
    );
    #[cfg(feature = "segments-32")]
    bench_member!(
        g,
        BenchmarkId::new("state_derivative", 32),
        segmented_twbr_n32
    );
    bench_member!(g, "flexible_twbr_state_derivative", flexible_twbr);
    g.finish();
}

criterion_group!(benches, segments);
criterion_main!(benches);
