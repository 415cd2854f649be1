//! Evaluation cost of the N-segment trunk family against N: `state_derivative` (m, f, SE,
//! the Cholesky solve and q̇ = Sᵀq̇r) of each generated member `segmented_twbr_n{N}`, and
//! of `flexible_twbr` in the same run for reference.
//!
//! Group `recursion` (N = 16 and 32, where `state_derivative` uses the articulated-body
//! recursion): `state_derivative_with` against the Cholesky path it replaces (`dynamics`,
//! `MassFactor`, q̇ = Sᵀq̇r), as a caller uses them: 256 random states per iteration,
//! coefficients from parameters the compiler cannot see, both checked to solve
//! m q̈r = f + SE u first.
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

#[path = "common/uniform.rs"]
mod uniform;
use uniform::Uniform;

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

/// Random states per iteration of the `recursion` group.
const STATES: usize = 256;

/// |m a − r| over |m| |a| + |r|: how well `a` solves m a = r.
fn backward_error<const K: usize>(
    m: &nalgebra::SMatrix<f64, K, K>,
    a: &SVector<f64, K>,
    r: &SVector<f64, K>,
) -> f64 {
    (m * a - r).amax() / (m.amax() * a.amax() + r.amax())
}

macro_rules! recursion_vs_cholesky {
    ($group:expr, $n:expr, $m:ident) => {{
        use $m::*;
        let mut rng = Uniform(u64::from($n as u32));
        let states: Vec<_> = (0..STATES)
            .map(|_| (rng.vector::<NQ>(), rng.vector::<NK>(), rng.vector::<NU>()))
            .collect();
        let c = Coefficients::new(&black_box(Params::default()));
        let cholesky = |q: &SVector<f64, NQ>, qr: &SVector<f64, NK>, u: &SVector<f64, NU>| {
            let d = dynamics(q, qr, &c);
            let a = MassFactor::new(&d.m).unwrap().solve(&(d.f + d.se * u));
            (d.s_t * qr, a)
        };
        for (q, qr, u) in &states {
            let d = dynamics(q, qr, &c);
            let rhs = d.f + d.se * u;
            let fast = state_derivative_with(q, qr, u, &c).unwrap();
            let (q_dot, slow) = cholesky(q, qr, u);
            assert_eq!(fast.q_dot, q_dot);
            for a in [&fast.qr_ddot, &slow] {
                let e = backward_error(&d.m, a, &rhs);
                assert!(e < 1e-13, "N = {}: backward error {e:e}", $n);
            }
        }
        $group.bench_function(BenchmarkId::new("cholesky", $n), |b| {
            b.iter(|| {
                for (q, qr, u) in &states {
                    black_box(cholesky(black_box(q), black_box(qr), black_box(u)));
                }
            })
        });
        $group.bench_function(BenchmarkId::new("recursion", $n), |b| {
            b.iter(|| {
                for (q, qr, u) in &states {
                    black_box(
                        state_derivative_with(black_box(q), black_box(qr), black_box(u), &c)
                            .unwrap(),
                    );
                }
            })
        });
    }};
}

fn recursion(c: &mut Criterion) {
    let mut g = c.benchmark_group("recursion");
    recursion_vs_cholesky!(g, 16, segmented_twbr_n16);
    #[cfg(feature = "segments-32")]
    recursion_vs_cholesky!(g, 32, segmented_twbr_n32);
    g.finish();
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

criterion_group!(benches, segments, recursion);
criterion_main!(benches);
