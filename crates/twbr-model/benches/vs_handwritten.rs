//! Generated code against a plain hand-written transcription of the appendix (26)–(30)
//! (`common/appendix.rs`), in one run so the ratios are comparable:
//! (a) m, f, SE; (b) the state derivative; (c) 10 s at 1 kHz with RK4.
//! Run: `cargo bench -p twbr-model --bench vs_handwritten` (or `cargo xtask benchmarks`).
//! Compare with an earlier version of the generated code through criterion baselines:
//! `-- --save-baseline NAME` on that version, `-- --baseline NAME` on this one.

#[path = "common/appendix.rs"]
mod appendix;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::SVector;
use std::hint::black_box;
use twbr_model::flexible_twbr as fx;

fn point() -> (
    SVector<f64, 7>,
    SVector<f64, 4>,
    SVector<f64, 2>,
    fx::Params,
) {
    (
        SVector::from([0.1, -0.2, 0.3, 0.4, -0.5, 0.6, 0.7]),
        SVector::from([0.5, -0.4, 0.3, 0.2]),
        SVector::from([0.3, -0.7]),
        fx::Params::default(),
    )
}

fn m_f_se(c: &mut Criterion) {
    let (q, qr, _, p) = point();
    let coef = fx::Coefficients::new(&p);
    let mut g = c.benchmark_group("a_m_f_se");
    g.bench_function("handwritten", |b| {
        b.iter(|| appendix::m_f_se(black_box(&q), black_box(&qr), black_box(&p)))
    });
    g.bench_function("generated_separate", |b| {
        b.iter(|| {
            let (q, qr, p) = (black_box(&q), black_box(&qr), black_box(&p));
            (
                fx::mass_matrix(q, p),
                fx::forces(q, qr, p),
                fx::input_matrix(q, p),
            )
        })
    });
    g.bench_function("generated_dynamics_from_params", |b| {
        b.iter(|| {
            fx::dynamics(
                black_box(&q),
                black_box(&qr),
                &fx::Coefficients::new(black_box(&p)),
            )
        })
    });
    g.bench_function("generated_dynamics_precomputed", |b| {
        b.iter(|| fx::dynamics(black_box(&q), black_box(&qr), black_box(&coef)))
    });
    g.finish();
}

fn state_derivative(c: &mut Criterion) {
    let (q, qr, u, p) = point();
    let coef = fx::Coefficients::new(&p);
    let mut g = c.benchmark_group("b_state_derivative");
    g.bench_function("handwritten_cholesky", |b| {
        b.iter(|| {
            appendix::state_derivative(black_box(&q), black_box(&qr), black_box(&u), black_box(&p))
        })
    });
    g.bench_function("generated_from_params", |b| {
        b.iter(|| fx::state_derivative(black_box(&q), black_box(&qr), black_box(&u), black_box(&p)))
    });
    g.bench_function("generated_precomputed", |b| {
        b.iter(|| {
            fx::state_derivative_with(
                black_box(&q),
                black_box(&qr),
                black_box(&u),
                black_box(&coef),
            )
        })
    });
    g.finish();
}

/// Classic RK4 on x = [q, q̇r], 10 s at 1 kHz (10 000 steps, 40 000 evaluations).
fn rk4<F>(q0: SVector<f64, 7>, qr0: SVector<f64, 4>, f: F) -> (SVector<f64, 7>, SVector<f64, 4>)
where
    F: Fn(&SVector<f64, 7>, &SVector<f64, 4>) -> (SVector<f64, 7>, SVector<f64, 4>),
{
    let h = 1e-3;
    let (mut q, mut qr) = (q0, qr0);
    for _ in 0..10_000 {
        let (k1q, k1r) = f(&q, &qr);
        let (k2q, k2r) = f(&(q + k1q * (h / 2.0)), &(qr + k1r * (h / 2.0)));
        let (k3q, k3r) = f(&(q + k2q * (h / 2.0)), &(qr + k2r * (h / 2.0)));
        let (k4q, k4r) = f(&(q + k3q * h), &(qr + k3r * h));
        q += (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (h / 6.0);
        qr += (k1r + k2r * 2.0 + k3r * 2.0 + k4r) * (h / 6.0);
    }
    (q, qr)
}

fn simulate(c: &mut Criterion) {
    // From a tilt of 0.1 rad, at rest, motors off: the robot falls and swings (the
    // transcription's misprints make it gain energy from a moving start, so start at rest).
    let (_, _, _, p) = point();
    let q = SVector::<f64, 7>::from([0.0, 0.0, 0.0, 0.1, 0.1, 0.0, 0.0]);
    let qr = SVector::<f64, 4>::zeros();
    let u = SVector::<f64, 2>::zeros();
    let hand = |q: &SVector<f64, 7>, qr: &SVector<f64, 4>| {
        appendix::state_derivative(q, qr, &u, &p).expect("positive definite")
    };
    let end = rk4(q, qr, hand);
    assert!(end.0.iter().chain(end.1.iter()).all(|v| v.is_finite()));
    let mut g = c.benchmark_group("c_rk4_10s_1khz");
    g.sample_size(20);
    g.bench_function("handwritten_cholesky", |b| {
        b.iter(|| rk4(black_box(q), black_box(qr), hand))
    });
    g.bench_function("generated", |b| {
        b.iter(|| {
            let coef = fx::Coefficients::new(black_box(&p));
            rk4(black_box(q), black_box(qr), |q, qr| {
                let d = fx::state_derivative_with(q, qr, &u, &coef).expect("positive definite");
                (d.q_dot, d.qr_ddot)
            })
        })
    });
    g.finish();
}

criterion_group!(benches, m_f_se, state_derivative, simulate);
criterion_main!(benches);
