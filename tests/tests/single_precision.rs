//! The single-precision generated code (each model's `single` module) against the
//! double-precision one:
//!
//! - every model at random states: the error of m, f, SE, q̈r and the exact A, as a
//!   table in docs/crate.md (between the markers `f32-errors`), checked against bounds;
//! - a closed loop (a PD balance controller at 1 kHz with an RK4 step, the tick of
//!   examples/embedded_loop.rs) run wholly in f32 and wholly in f64 stays close.
//!
//! Refresh the table with `TWBR_UPDATE_DOCS=1 cargo test -p twbr-tests --test single_precision`.

mod common;

use common::{root, Rng};
use nalgebra::{DMatrix, SMatrix, SVector};
use twbr_model::{apply_gain, flexible_twbr, state_vector, DynModel, MODELS};

/// The largest |a − b| over the largest |b|: the error relative to the quantity's scale.
fn scaled_error(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0f64, |s, (x, y)| s.max((x - y).abs()));
    if scale == 0.0 {
        diff
    } else {
        diff / scale
    }
}

/// The 2-norm condition number of a symmetric positive definite m.
fn condition(m: &DMatrix<f64>) -> f64 {
    let e = m.clone().symmetric_eigen().eigenvalues;
    e.max() / e.min()
}

/// The worst errors of one model over random states.
struct Errors {
    m: f64,
    f: f64,
    se: f64,
    /// Worst error of q̈r over cond(m) (the error it may have from m's rounding alone).
    qr_ddot_per_cond: f64,
    qr_ddot: f64,
    a: f64,
    worst_cond: f64,
}

const STATES: usize = 200;

fn errors(model: &dyn DynModel) -> Errors {
    let single = model
        .single_precision()
        .expect("every generated model has f32 code");
    let info = model.info();
    let (nq, nk, nu) = (
        info.coordinates.len(),
        info.quasi_velocities.len(),
        info.inputs.len(),
    );
    let p: Vec<f64> = info.parameters.iter().map(|p| p.default).collect();
    let mut rng = Rng::new(16);
    let mut e = Errors {
        m: 0.0,
        f: 0.0,
        se: 0.0,
        qr_ddot_per_cond: 0.0,
        qr_ddot: 0.0,
        a: 0.0,
        worst_cond: 0.0,
    };
    for _ in 0..STATES {
        // Angles and rates in [−1, 1], inputs in [−1, 1] N·m, rounded to f32 first so
        // that both precisions see the same state.
        let round = |v: Vec<f64>| v.into_iter().map(|x| x as f32 as f64).collect::<Vec<_>>();
        let q = round(rng.vec(nq, -1.0, 1.0));
        let qr = round(rng.vec(nk, -1.0, 1.0));
        let u = round(rng.vec(nu, -1.0, 1.0));
        let p: Vec<f64> = round(p.clone());
        let m64 = model.mass_matrix(&q, &p).unwrap();
        let m32 = single.mass_matrix(&q, &p).unwrap();
        e.m = e.m.max(scaled_error(m32.as_slice(), m64.as_slice()));
        let (f64_, f32_) = (
            model.forces(&q, &qr, &p).unwrap(),
            single.forces(&q, &qr, &p).unwrap(),
        );
        e.f = e.f.max(scaled_error(f32_.as_slice(), f64_.as_slice()));
        let (se64, se32) = (
            model.input_matrix(&q, &p).unwrap(),
            single.input_matrix(&q, &p).unwrap(),
        );
        e.se = e.se.max(scaled_error(se32.as_slice(), se64.as_slice()));
        let (_, a64) = model.state_derivative(&q, &qr, &u, &p).unwrap();
        let (_, a32) = single.state_derivative(&q, &qr, &u, &p).unwrap();
        let cond = condition(&m64);
        let err = scaled_error(a32.as_slice(), a64.as_slice());
        e.qr_ddot = e.qr_ddot.max(err);
        e.qr_ddot_per_cond = e.qr_ddot_per_cond.max(err / cond);
        e.worst_cond = e.worst_cond.max(cond);
        let l64 = model.linearize(&q, &qr, &u, &p).unwrap();
        let l32 = single.linearize(&q, &qr, &u, &p).unwrap();
        e.a = e.a.max(scaled_error(l32.a.as_slice(), l64.a.as_slice()));
    }
    e
}

const START: &str = "<!-- f32-errors:start -->\n";
const END: &str = "<!-- f32-errors:end -->\n";

#[test]
fn single_precision_is_close_to_double_at_random_states() {
    let mut table = String::from(
        "| model | m | f | SE | q̈r | q̈r / cond(m) | worst cond(m) | A |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    for model in MODELS {
        let e = errors(*model);
        let name = model.info().name;
        // The entries of m, f and SE are sums of products of rounded numbers: a few
        // f32 epsilons (6e-8) of their scale, times the number of terms at worst.
        for (what, err) in [("m", e.m), ("f", e.f), ("SE", e.se)] {
            assert!(err < 1e-5, "{name}: {what} in f32 is {err:e} off (scaled)");
        }
        // q̈r solves m q̈r = f + SE u: its rounding error grows with cond(m).
        assert!(
            e.qr_ddot_per_cond < 1e-5,
            "{name}: q̈r in f32 is {:e} × cond(m) off",
            e.qr_ddot_per_cond
        );
        assert!(
            e.a < 1e-5 * e.worst_cond.max(1.0),
            "{name}: A in f32 is {:e} off (scaled)",
            e.a
        );
        table.push_str(&format!(
            "| `{name}` | {:.1e} | {:.1e} | {:.1e} | {:.1e} | {:.1e} | {:.0} | {:.1e} |\n",
            e.m, e.f, e.se, e.qr_ddot, e.qr_ddot_per_cond, e.worst_cond, e.a
        ));
    }
    // The table of docs/crate.md is that of the default build: with an opt-in member
    // compiled in (feature segments-32) it has one more row, printed, not compared.
    if cfg!(feature = "segments-32") {
        println!("{table}");
        return;
    }
    let path = root().join("docs/crate.md");
    let doc = std::fs::read_to_string(&path).unwrap();
    let (Some(s), Some(t)) = (doc.find(START), doc.find(END)) else {
        panic!("docs/crate.md has no {START:?} … {END:?} markers");
    };
    let wanted = format!("{}{START}{table}{}", &doc[..s], &doc[t..]);
    if std::env::var_os("TWBR_UPDATE_DOCS").is_some() {
        std::fs::write(&path, &wanted).unwrap();
    }
    assert!(
        std::fs::read_to_string(&path).unwrap() == wanted,
        "docs/crate.md's f32 error table is not what this test measures:\n{table}\n\
         refresh it with TWBR_UPDATE_DOCS=1 cargo test -p twbr-tests --test single_precision"
    );
}

/// The LQR gain of flexible_twbr upright (unit weights, the cyclic coordinates
/// dropped), as NU × NX over the whole state.
fn upright_gain() -> SMatrix<f64, { flexible_twbr::NU }, { flexible_twbr::NX }> {
    let model = twbr_model::model("flexible_twbr").unwrap();
    let p: Vec<f64> = flexible_twbr::Params::default()
        .to_vector()
        .as_slice()
        .to_vec();
    let point = twbr_control::design::OperatingPoint {
        q: vec![0.0; flexible_twbr::NQ],
        qr_dot: vec![0.0; flexible_twbr::NK],
        u: vec![0.0; flexible_twbr::NU],
    };
    let weights = twbr_control::lqr::Weights {
        state: vec![],
        input: vec![],
    };
    let design = twbr_control::lqr::design(model, &p, &point, &weights, &[]).unwrap();
    let mut k = SMatrix::zeros();
    for (j, &i) in design.model.kept.iter().enumerate() {
        for r in 0..flexible_twbr::NU {
            k[(r, i)] = design.k[(r, j)];
        }
    }
    k
}

/// The controller tick of examples/embedded_loop.rs in either precision, with the gain
/// `gain`: u = −K x, then one RK4 step of the model, for `steps` ticks of 1 ms from a
/// 0.05 rad tilt of both trunk bodies; the state at every tick.
macro_rules! closed_loop {
    ($module:path, $t:ty, $gain:expr, $steps:expr) => {{
        use $module as model;
        let c = model::Coefficients::new(&model::Params::default());
        let k: SMatrix<$t, { model::NU }, { model::NX }> = $gain.map(|v| v as $t);
        let mut q = SVector::<$t, { model::NQ }>::zeros();
        q[3] = 0.05;
        q[4] = 0.05;
        let mut x: SVector<$t, { model::NX }> =
            state_vector(&q, &SVector::<$t, { model::NK }>::zeros()).expect("NX = NQ + NK");
        let dt: $t = 1e-3;
        let mut path = Vec::new();
        for _ in 0..$steps {
            let u = apply_gain(&SVector::zeros(), &k, &x, &SVector::zeros());
            let f = |x: &SVector<$t, { model::NX }>| {
                let q = x.fixed_rows::<{ model::NQ }>(0).into_owned();
                let qr = x.fixed_rows::<{ model::NK }>(model::NQ).into_owned();
                let d = model::state_derivative_with(&q, &qr, &u, &c).unwrap();
                state_vector::<$t, { model::NQ }, { model::NK }, { model::NX }>(
                    &d.q_dot, &d.qr_ddot,
                )
                .unwrap()
            };
            let k1 = f(&x);
            let k2 = f(&(x + k1 * (dt / 2.0)));
            let k3 = f(&(x + k2 * (dt / 2.0)));
            let k4 = f(&(x + k3 * dt));
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
            path.push(x.map(f64::from));
        }
        path
    }};
}

#[test]
fn single_precision_closed_loop_stays_with_the_double_one() {
    const STEPS: usize = 10_000;
    let gain = upright_gain();
    let double = closed_loop!(flexible_twbr, f64, gain, STEPS);
    let single = closed_loop!(flexible_twbr::single, f32, gain, STEPS);
    let names: Vec<&str> = flexible_twbr::INFO
        .coordinates
        .iter()
        .chain(flexible_twbr::INFO.quasi_velocities)
        .map(|s| s.name)
        .collect();
    // The loop is stable: it ends with the trunk at rest (it rolls on at a constant
    // speed, the steady state of this design, which leaves position out).
    let last = double.last().unwrap();
    let trunk_rates = [flexible_twbr::NQ + 2, flexible_twbr::NQ + 3];
    assert!(trunk_rates.iter().all(|&i| last[i].abs() < 1e-3), "{last}");
    // Each variable's difference, over max(1, its largest magnitude in the f64 run).
    let mut worst = vec![0.0f64; names.len()];
    let mut scale = vec![1.0f64; names.len()];
    for (d, s) in double.iter().zip(&single) {
        for i in 0..names.len() {
            worst[i] = worst[i].max((d[i] - s[i]).abs());
            scale[i] = scale[i].max(d[i].abs());
        }
    }
    for (w, s) in worst.iter_mut().zip(&scale) {
        *w /= s;
    }
    let report: Vec<String> = names
        .iter()
        .zip(&worst)
        .map(|(n, w)| format!("{n} {w:.1e}"))
        .collect();
    println!(
        "largest |x_f32 − x_f64| / max(1, |x_f64|) over 10 s: {}",
        report.join(", ")
    );
    // The stated distance (docs/crate.md): 1e-5 for the coordinates and 1e-4 for the
    // rates, relative to max(1, the variable's largest magnitude), over 10 s at 1 kHz.
    for (i, (n, w)) in names.iter().zip(&worst).enumerate() {
        let bound = if i < flexible_twbr::NQ { 1e-5 } else { 1e-4 };
        assert!(*w < bound, "{n}: the f32 loop is {w:e} from the f64 one");
    }
}
