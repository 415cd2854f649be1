//! Wall time of the paper's simulations (one second of simulated time each).
//!
//! `cargo bench -p twbr-sim --bench simulate`

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use twbr_sim::integrate::dopri5::Tolerances;
use twbr_sim::run::{simulate, Method, Settings};
use twbr_sim::scenario::{Scenario, ScenarioKind};
use twbr_sim::system::ConstantTorque;

fn bench(c: &mut Criterion) {
    let model = twbr_model::model("flexible_twbr").expect("flexible_twbr is generated");
    let eq = model;
    let params = model.info().default_params();
    let methods = [
        ("rk4 dt=1ms", Method::Rk4),
        (
            "dopri5 tol=1e-9",
            Method::Dopri5(Tolerances {
                rtol: 1e-9,
                atol: 1e-9,
                ..Tolerances::default()
            }),
        ),
    ];
    for kind in ScenarioKind::ALL {
        let sc = Scenario::new(kind, model.info()).expect("scenario");
        let input = ConstantTorque(sc.torque.clone());
        for (label, method) in methods {
            c.bench_function(&format!("{kind} 1 s, {label}"), |b| {
                b.iter(|| {
                    let settings = Settings {
                        method,
                        dt: 1e-3,
                        t_end: 1.0,
                    };
                    simulate(eq, &params, &sc, &input, &settings, &mut |_, _| {})
                        .map(|t| black_box(t.energy.len()))
                        .expect("simulation")
                })
            });
        }
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
