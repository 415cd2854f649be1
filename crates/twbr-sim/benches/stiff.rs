//! A stiff model, 10 s of the `fall` scenario with the trunk started straight
//! on the chassis (every θb_i(0) = 0.5 rad; output every 1 ms), with each
//! method: dopri5 and sdirk4 at the same tolerance 1e-8, sdirk4 at 1e-11
//! (dopri5's steps are bounded by stability, far below what 1e-8 asks, so its
//! error is far below 1e-8; sdirk4's steps are set by the tolerance), and rk4
//! at the largest stable step that divides 1 ms (bisection to 1 %).
//!
//! `cargo bench -p twbr-sim --bench stiff`
//!
//! Models: `flexible_twbr` made stiff (a stiff, light trunk: k = 1e6 N·m/rad,
//! m_b2 = 0.1 kg, j_b2xx = j_b2yy = j_b2zz = 1e-4 kg·m², c = 50 N·m·s/rad),
//! and `segmented_twbr_n8` (eight trunk segments) with its defaults and with
//! its springs 100× stiffer, when the model crate has it. Before timing it
//! prints, per model and method, the steps, evaluations, Jacobians and LU
//! factorisations, and the largest deviation of the coordinates from a
//! reference run (dopri5 at 1e-11) on the common output rows.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::Duration;
use twbr_model::DynModel;
use twbr_sim::integrate::Tolerances;
use twbr_sim::run::{simulate, simulate_partial, Method, Settings};
use twbr_sim::scenario::{Scenario, ScenarioKind};
use twbr_sim::system::ConstantTorque;
use twbr_sim::trajectory::Trajectory;

const T_END: f64 = 10.0;
const DT: f64 = 1e-3;
const TOL: f64 = 1e-8;
/// sdirk4 again at a tolerance that brings its error near dopri5's at TOL.
const TOL_TIGHT: f64 = 1e-11;

struct Case {
    label: String,
    model: &'static dyn DynModel,
    params: Vec<f64>,
}

fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    let flex = twbr_model::model("flexible_twbr").expect("flexible_twbr is generated");
    let mut p = flex.info().default_params();
    for (name, v) in [
        ("k", 1e6),
        ("m_b2", 0.1),
        ("j_b2xx", 1e-4),
        ("j_b2yy", 1e-4),
        ("j_b2zz", 1e-4),
        ("c", 50.0),
    ] {
        p[flex.info().param_index(name).expect("parameter")] = v;
    }
    out.push(Case {
        label: "flexible_twbr stiff".into(),
        model: flex,
        params: p,
    });
    if let Some(n8) = twbr_model::model("segmented_twbr_n8") {
        let info = n8.info();
        let p = info.default_params();
        out.push(Case {
            label: "segmented_twbr_n8".into(),
            model: n8,
            params: p.clone(),
        });
        let mut stiff = p;
        for (i, s) in info.parameters.iter().enumerate() {
            if s.name == "k" || s.name.starts_with("k_") {
                stiff[i] *= 100.0;
            }
        }
        out.push(Case {
            label: "segmented_twbr_n8 k×100".into(),
            model: n8,
            params: stiff,
        });
    }
    out
}

fn tol(t: f64) -> Tolerances {
    Tolerances {
        rtol: t,
        atol: t,
        ..Tolerances::default()
    }
}

/// `fall` with the trunk started straight on the chassis: every pitch
/// θb_i(0) = 0.5 rad, so the stiff springs start relaxed (the scenario's own
/// θb1(0) = 0 would start them stretched by 0.5 rad: 125 kJ at k = 1e6).
fn scenario(case: &Case) -> Scenario {
    let mut sc = Scenario::new(ScenarioKind::Fall, case.model.info()).expect("fall scenario");
    for s in case.model.info().coordinates {
        if s.name.starts_with("theta_b") {
            sc.set_initial(s.name, 0.5).expect("pitch");
        }
    }
    sc
}

fn run(case: &Case, method: Method, dt: f64) -> Result<Trajectory, twbr_sim::SimError> {
    let sc = scenario(case);
    let input = ConstantTorque(sc.torque.clone());
    let settings = Settings {
        method,
        dt,
        t_end: T_END,
    };
    simulate(
        case.model,
        &case.params,
        &sc,
        &input,
        &settings,
        &mut |_, _| {},
    )
}

/// Whether rk4 with step `dt` runs the 10 s without a fault (a non-finite
/// state: the instability blows up long before the end).
fn rk4_stable(case: &Case, dt: f64) -> bool {
    let sc = scenario(case);
    let input = ConstantTorque(sc.torque.clone());
    let settings = Settings {
        method: Method::Rk4,
        dt,
        t_end: T_END,
    };
    let o = simulate_partial(
        case.model,
        &case.params,
        &sc,
        &input,
        &settings,
        &mut |_, _| {},
    )
    .expect("settings");
    o.fault.is_none() && o.traj.energy.iter().all(|e| e.abs() < 1e6)
}

/// The largest rk4 step (to 1 %, from below) at which the run is stable.
fn largest_stable_rk4_step(case: &Case) -> f64 {
    let (mut lo, mut hi) = (2e-6, DT);
    if rk4_stable(case, hi) {
        return hi;
    }
    assert!(rk4_stable(case, lo), "rk4 unstable even at {lo} s");
    while hi / lo > 1.01 {
        let mid = (lo * hi).sqrt();
        if rk4_stable(case, mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Largest coordinate difference on the rows `a` and `reference` share.
fn deviation(a: &Trajectory, reference: &Trajectory) -> f64 {
    let nq = a.info.coordinates.len();
    let mut worst: f64 = 0.0;
    for (t, x) in a.t.iter().zip(&a.states) {
        let k = (t / reference.t[1]).round() as usize;
        if k < reference.t.len() && (reference.t[k] - t).abs() < 1e-12 {
            for (a, b) in x[..nq].iter().zip(&reference.states[k][..nq]) {
                worst = worst.max((a - b).abs());
            }
        }
    }
    worst
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("stiff 10 s fall");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(10))
        .warm_up_time(Duration::from_secs(1));
    for case in cases() {
        let reference = run(&case, Method::Dopri5(tol(1e-11)), DT).expect("reference run");
        // The largest stable step that divides the output interval, so that
        // rk4's rows include the common ones.
        let h_rk4 = DT / (DT / largest_stable_rk4_step(&case)).ceil();
        let methods = [
            (format!("dopri5 tol={TOL:e}"), Method::Dopri5(tol(TOL)), DT),
            (format!("rk4 dt={h_rk4:.3e}"), Method::Rk4, h_rk4),
            (format!("sdirk4 tol={TOL:e}"), Method::Sdirk4(tol(TOL)), DT),
            (
                format!("sdirk4 tol={TOL_TIGHT:e}"),
                Method::Sdirk4(tol(TOL_TIGHT)),
                DT,
            ),
        ];
        for (label, method, dt) in &methods {
            let traj = run(&case, *method, *dt).expect("run");
            let s = traj.stats;
            eprintln!(
                "{}: {label}: {} steps ({} rejected), {} evaluations, {} Jacobians, {} LU; max |Δq| vs dopri5 1e-11: {:.1e}",
                case.label,
                s.accepted,
                s.rejected,
                s.evaluations,
                s.jacobians,
                s.factorizations,
                deviation(&traj, &reference)
            );
        }
        for (label, method, dt) in methods {
            group.bench_function(format!("{}, {label}", case.label), |b| {
                b.iter(|| black_box(run(&case, method, dt).expect("run").energy.len()))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
