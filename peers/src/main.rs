//! `cargo xtask bench-peers`: flexible_twbr's generated code against the code a user would
//! generate with another tool, in one binary, as a user calls it: 1,024 random states
//! (angles, rates and torques in [−1, 1]), the default parameters passed through
//! `black_box` (as a program reads them from a file) at every call, the best of 15 runs (in rounds that time every path in turn).
//!
//! First every implementation's m, f, SE, q̇ and q̈r are checked against twbr's separate
//! generated functions at every state (within 1e-12 of each output's scale); a
//! disagreement names the implementation, the output, the state and exits non-zero. Then
//! each path is timed; the table (ns per state and ratios) goes to stdout and the results
//! to the JSON file given as the first argument.

mod c;
mod check;

#[path = "../../crates/twbr-model/benches/common/appendix.rs"]
mod appendix;

use nalgebra::SVector;
use std::hint::black_box;
use std::time::Instant;
use twbr_model::flexible_twbr::{self as fx, NK, NP, NQ, NU};

/// States per run.
pub const STATES: usize = 1024;
/// Timed runs per path; the best is reported.
pub const RUNS: usize = 15;

// The benches' fixed-seed random states (the precision and segments benches use the same).
#[path = "../../crates/twbr-model/benches/common/uniform.rs"]
mod uniform;
use uniform::Uniform;

/// q, q̇r, u.
pub type State = (SVector<f64, NQ>, SVector<f64, NK>, SVector<f64, NU>);

fn states() -> Vec<State> {
    let mut rng = Uniform(18);
    (0..STATES)
        .map(|_| (rng.vector(), rng.vector(), rng.vector()))
        .collect()
}

/// One timed path.
struct Row {
    group: &'static str,
    id: &'static str,
    label: &'static str,
    ns: f64,
}

/// A path to time: one call of `run` evaluates it at every state.
struct Path<'a> {
    group: &'static str,
    id: &'static str,
    label: &'static str,
    run: Box<dyn FnMut() + 'a>,
}

/// A path over every state from a function of one state.
fn over<'a>(
    group: &'static str,
    id: &'static str,
    label: &'static str,
    states: &'a [State],
    mut f: impl FnMut(&State) + 'a,
) -> Path<'a> {
    Path {
        group,
        id,
        label,
        run: Box::new(move || {
            for s in black_box(states) {
                f(s);
            }
        }),
    }
}

/// Each path once untimed, then [`RUNS`] rounds that time every path in turn (so that a
/// busy moment of the machine falls on all paths alike); the best run of each, in ns per
/// state.
fn best_of(mut paths: Vec<Path>) -> Vec<Row> {
    let mut best = vec![f64::INFINITY; paths.len()];
    for p in paths.iter_mut() {
        (p.run)();
    }
    for _ in 0..RUNS {
        for (p, b) in paths.iter_mut().zip(best.iter_mut()) {
            let t0 = Instant::now();
            (p.run)();
            *b = b.min(t0.elapsed().as_secs_f64());
        }
    }
    paths
        .iter()
        .zip(best)
        .map(|(p, b)| Row {
            group: p.group,
            id: p.id,
            label: p.label,
            ns: b * 1e9 / STATES as f64,
        })
        .collect()
}

/// m, f, SE: every path.
fn m_f_se_paths<'a>(
    s: &'a [State],
    p: &'a fx::Params,
    pv: &'a [f64; NP],
    coef: &'a fx::Coefficients,
    ev: &'a fx::Evaluator,
    dm: &'a dyn twbr_model::DynModel,
) -> Vec<Path<'a>> {
    vec![
        over(
            "m_f_se",
            "handwritten",
            "hand-written transcription (appendix.rs)",
            s,
            move |(q, qr, _)| {
                black_box(appendix::m_f_se(q, qr, black_box(p)));
            },
        ),
        over(
            "m_f_se",
            "sympy",
            "sympy-C: `cse` + `ccode` of the Kane derivation",
            s,
            move |(q, qr, _)| {
                black_box(c::sympy_m_f_se(q, qr, black_box(pv)));
            },
        ),
        over(
            "m_f_se",
            "casadi",
            "CasADi-C: `Function.generate`, default options",
            s,
            move |(q, qr, _)| {
                black_box(c::CASADI.m_f_se(q, qr, black_box(pv)));
            },
        ),
        over(
            "m_f_se",
            "casadi_cse",
            "CasADi-C: `Function.generate`, option `cse`",
            s,
            move |(q, qr, _)| {
                black_box(c::CASADI_CSE.m_f_se(q, qr, black_box(pv)));
            },
        ),
        over(
            "m_f_se",
            "twbr_separate",
            "twbr `mass_matrix` + `forces` + `input_matrix`",
            s,
            move |(q, qr, _)| {
                let p = black_box(p);
                black_box((
                    fx::mass_matrix(q, p),
                    fx::forces(q, qr, p),
                    fx::input_matrix(q, p),
                ));
            },
        ),
        over(
            "m_f_se",
            "twbr_evaluator",
            "twbr `Evaluator::at(q)`: `mass_matrix` + `forces` + `input_matrix`",
            s,
            move |(q, qr, _)| {
                let at = black_box(ev).at(q);
                black_box((at.mass_matrix(), at.forces(qr), at.input_matrix()));
            },
        ),
        over(
            "m_f_se",
            "twbr_dynamics",
            "twbr `dynamics`, `Coefficients` precomputed (also Sᵀ)",
            s,
            move |(q, qr, _)| {
                black_box(fx::dynamics(q, qr, black_box(coef)));
            },
        ),
        over(
            "m_f_se",
            "twbr_equations",
            "twbr `equations`, `Coefficients` precomputed",
            s,
            move |(q, qr, _)| {
                black_box(fx::equations(q, qr, black_box(coef)));
            },
        ),
        over(
            "m_f_se",
            "twbr_dyn",
            "twbr `DynModel`: `mass_matrix` + `forces` + `input_matrix` (heap)",
            s,
            move |(q, qr, _)| {
                let p = black_box(&pv[..]);
                black_box((
                    dm.mass_matrix(q.as_slice(), p).ok(),
                    dm.forces(q.as_slice(), qr.as_slice(), p).ok(),
                    dm.input_matrix(q.as_slice(), p).ok(),
                ));
            },
        ),
        over(
            "m_f_se",
            "twbr_dyn_terms",
            "twbr `DynModel::terms` (heap, also Sᵀ)",
            s,
            move |(q, qr, _)| {
                black_box(
                    dm.terms(q.as_slice(), qr.as_slice(), black_box(&pv[..]))
                        .ok(),
                );
            },
        ),
        over(
            "m_f_se",
            "floor_trig",
            "floor: the 4 `sin_cos` calls alone (θ_b1, θ_b2, φ_l, φ_r)",
            s,
            move |(q, _, _)| {
                black_box([3, 4, 5, 6].map(|i| twbr_model::math::sin_cos(q[i])));
            },
        ),
    ]
}

/// The state derivative: every path.
fn state_derivative_paths<'a>(
    s: &'a [State],
    p: &'a fx::Params,
    pv: &'a [f64; NP],
    coef: &'a fx::Coefficients,
    ev: &'a fx::Evaluator,
    dm: &'a dyn twbr_model::DynModel,
) -> Vec<Path<'a>> {
    vec![
        over(
            "state_derivative",
            "handwritten",
            "hand-written + nalgebra Cholesky + q̇ = Sᵀq̇r",
            s,
            move |(q, qr, u)| {
                black_box(appendix::state_derivative(q, qr, u, black_box(p)));
            },
        ),
        over(
            "state_derivative",
            "sympy",
            "sympy-C + unrolled dense Cholesky in C",
            s,
            move |(q, qr, u)| {
                black_box(c::sympy_state_derivative(q, qr, u, black_box(pv)));
            },
        ),
        over(
            "state_derivative",
            "casadi",
            "CasADi-C: `ca.solve` in the graph, default options",
            s,
            move |(q, qr, u)| {
                black_box(c::CASADI.state_derivative(q, qr, u, black_box(pv)));
            },
        ),
        over(
            "state_derivative",
            "casadi_cse",
            "CasADi-C: `ca.solve` in the graph, option `cse`",
            s,
            move |(q, qr, u)| {
                black_box(c::CASADI_CSE.state_derivative(q, qr, u, black_box(pv)));
            },
        ),
        over(
            "state_derivative",
            "twbr_params",
            "twbr `state_derivative(&Params)`",
            s,
            move |(q, qr, u)| {
                black_box(fx::state_derivative(q, qr, u, black_box(p)).ok());
            },
        ),
        over(
            "state_derivative",
            "twbr_with",
            "twbr `state_derivative_with(&Coefficients)`",
            s,
            move |(q, qr, u)| {
                black_box(fx::state_derivative_with(q, qr, u, black_box(coef)).ok());
            },
        ),
        over(
            "state_derivative",
            "twbr_evaluator",
            "twbr `Evaluator::state_derivative`",
            s,
            move |(q, qr, u)| {
                black_box(black_box(ev).state_derivative(q, qr, u).ok());
            },
        ),
        over(
            "state_derivative",
            "twbr_dyn",
            "twbr `DynModel::state_derivative` (heap)",
            s,
            move |(q, qr, u)| {
                let p = black_box(&pv[..]);
                black_box(
                    dm.state_derivative(q.as_slice(), qr.as_slice(), u.as_slice(), p)
                        .ok(),
                );
            },
        ),
        over(
            "state_derivative",
            "twbr_dyn_into",
            "twbr `DynModel::state_derivative_into` (a slice)",
            s,
            move |(q, qr, u)| {
                let mut x_dot = [0.0; NQ + NK];
                let p = black_box(&pv[..]);
                black_box(
                    dm.state_derivative_into(
                        q.as_slice(),
                        qr.as_slice(),
                        u.as_slice(),
                        p,
                        &mut x_dot,
                    )
                    .ok(),
                );
                black_box(x_dot);
            },
        ),
    ]
}

/// The exact linearization: every path.
fn linearize_paths<'a>(
    s: &'a [State],
    p: &'a fx::Params,
    pv: &'a [f64; NP],
    ev: &'a fx::Evaluator,
    dm: &'a dyn twbr_model::DynModel,
) -> Vec<Path<'a>> {
    vec![
        over(
            "linearize",
            "twbr_static",
            "twbr `linearize` (exact A 11×11, B 11×2)",
            s,
            move |(q, qr, u)| {
                black_box(fx::linearize(q, qr, u, black_box(p)).ok());
            },
        ),
        over(
            "linearize",
            "twbr_evaluator",
            "twbr `Evaluator::linearize`",
            s,
            move |(q, qr, u)| {
                black_box(black_box(ev).linearize(q, qr, u).ok());
            },
        ),
        over(
            "linearize",
            "twbr_dyn",
            "twbr `DynModel::linearize` (heap)",
            s,
            move |(q, qr, u)| {
                let p = black_box(&pv[..]);
                black_box(
                    dm.linearize(q.as_slice(), qr.as_slice(), u.as_slice(), p)
                        .ok(),
                );
            },
        ),
    ]
}

/// Every timed path, in the order of the table.
fn paths<'a>(
    s: &'a [State],
    p: &'a fx::Params,
    pv: &'a [f64; NP],
    coef: &'a fx::Coefficients,
    ev: &'a fx::Evaluator,
    dm: &'a dyn twbr_model::DynModel,
) -> Vec<Path<'a>> {
    let mut all = m_f_se_paths(s, p, pv, coef, ev, dm);
    all.extend(state_derivative_paths(s, p, pv, coef, ev, dm));
    all.extend(linearize_paths(s, p, pv, ev, dm));
    all
}

/// The reference of a group's ratios: hand-written, sympy-C, CasADi-C.
const REFERENCES: [&str; 3] = ["handwritten", "sympy", "casadi"];

fn table(rows: &[Row]) -> String {
    let mut s = format!(
        "{:<72} {:>8} {:>7} {:>7} {:>7}\n",
        "ns per state (best of 15 runs over 1,024 states)", "ns", "/hand", "/sympy", "/casadi"
    );
    for r in rows {
        let ratio = |id: &str| {
            rows.iter()
                .find(|x| x.group == r.group && x.id == id)
                .map(|x| format!("{:.2}", r.ns / x.ns))
                .unwrap_or_else(|| "–".into())
        };
        s.push_str(&format!(
            "{:<72} {:>8.1} {:>7} {:>7} {:>7}\n",
            format!("{}: {}", r.group, r.label),
            r.ns,
            ratio(REFERENCES[0]),
            ratio(REFERENCES[1]),
            ratio(REFERENCES[2]),
        ));
    }
    s
}

/// A JSON string literal (labels hold only printable text, quotes and backslashes escaped).
fn json_str(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

fn json(rows: &[Row], agreement: &check::Report) -> String {
    let rows: Vec<String> = rows
        .iter()
        .map(|r| {
            format!(
                "    {{\"group\": {}, \"id\": {}, \"label\": {}, \"ns\": {:e}}}",
                json_str(r.group),
                json_str(r.id),
                json_str(r.label),
                r.ns
            )
        })
        .collect();
    format!(
        "{{\n  \"model\": \"flexible_twbr\",\n  \"states\": {STATES},\n  \"runs\": {RUNS},\n  \
         \"tolerance\": {:e},\n  \"agreement\": {},\n  \"rows\": [\n{}\n  ]\n}}\n",
        check::TOLERANCE,
        agreement.json(),
        rows.join(",\n")
    )
}

fn main() {
    let out = std::env::args().nth(1);
    if let Err(e) = c::check_casadi_layout() {
        eprintln!("twbr-peers: {e}");
        std::process::exit(1);
    }
    let states = states();
    let p = black_box(fx::Params::default());
    let pv: [f64; NP] = black_box(p.to_vector().into());
    let report = match check::all(&states, &p, &pv) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("twbr-peers: outputs disagree: {e}");
            std::process::exit(1);
        }
    };
    print!("{}", report.text());
    let coef = fx::Coefficients::new(&p);
    let ev = fx::Evaluator::new(&p);
    let dm = twbr_model::model("flexible_twbr").expect("flexible_twbr is generated");
    let rows = best_of(paths(&states, &p, &pv, &coef, &ev, dm));
    print!("{}", table(&rows));
    if let Some(path) = out {
        if let Err(e) = std::fs::write(&path, json(&rows, &report)) {
            eprintln!("twbr-peers: writing {path}: {e}");
            std::process::exit(1);
        }
        println!("twbr-peers: wrote {path}");
    }
}
