//! `cargo xtask bench-peers`: flexible_twbr's generated code against the code a user would
//! generate with another tool, in one binary, as a user calls it: 1,024 random states
//! (angles, rates and torques in [−1, 1]), the default parameters passed through
//! `black_box` (as a program reads them from a file) at every call, the best of 15 runs.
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

/// A fixed-seed splitmix64 stream, uniform in [−1, 1) (as the precision bench).
struct Uniform(u64);

impl Uniform {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        2.0 * ((z >> 11) as f64 / (1u64 << 53) as f64) - 1.0
    }

    fn vector<const N: usize>(&mut self) -> SVector<f64, N> {
        SVector::from_fn(|_, _| self.next())
    }
}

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

/// Best of [`RUNS`] runs of `f` over every state (after one untimed run), ns per state.
fn best_of(states: &[State], mut f: impl FnMut(&State)) -> f64 {
    for s in states {
        f(s);
    }
    let mut best = f64::INFINITY;
    for _ in 0..RUNS {
        let t0 = Instant::now();
        for s in black_box(states) {
            f(s);
        }
        best = best.min(t0.elapsed().as_secs_f64());
    }
    best * 1e9 / states.len() as f64
}

fn time_m_f_se(s: &[State], p: &fx::Params, pv: &[f64; NP], rows: &mut Vec<Row>) {
    let coef = fx::Coefficients::new(p);
    let dm = twbr_model::model("flexible_twbr").expect("flexible_twbr is generated");
    let mut row = |id, label, ns| {
        rows.push(Row {
            group: "m_f_se",
            id,
            label,
            ns,
        })
    };
    row(
        "handwritten",
        "hand-written transcription (appendix.rs)",
        best_of(s, |(q, qr, _)| {
            black_box(appendix::m_f_se(q, qr, black_box(p)));
        }),
    );
    row(
        "sympy",
        "sympy-C: `cse` + `ccode` of the Kane derivation",
        best_of(s, |(q, qr, _)| {
            black_box(c::sympy_m_f_se(q, qr, black_box(pv)));
        }),
    );
    row(
        "casadi",
        "CasADi-C: `Function.generate`, default options",
        best_of(s, |(q, qr, _)| {
            black_box(c::CASADI.m_f_se(q, qr, black_box(pv)));
        }),
    );
    row(
        "casadi_cse",
        "CasADi-C: `Function.generate`, option `cse`",
        best_of(s, |(q, qr, _)| {
            black_box(c::CASADI_CSE.m_f_se(q, qr, black_box(pv)));
        }),
    );
    row(
        "twbr_separate",
        "twbr `mass_matrix` + `forces` + `input_matrix`",
        best_of(s, |(q, qr, _)| {
            let p = black_box(p);
            black_box((
                fx::mass_matrix(q, p),
                fx::forces(q, qr, p),
                fx::input_matrix(q, p),
            ));
        }),
    );
    row(
        "twbr_dynamics",
        "twbr `dynamics`, `Coefficients` precomputed (also Sᵀ)",
        best_of(s, |(q, qr, _)| {
            black_box(fx::dynamics(q, qr, black_box(&coef)));
        }),
    );
    row(
        "twbr_dyn",
        "twbr `DynModel`: `mass_matrix` + `forces` + `input_matrix` (heap)",
        best_of(s, |(q, qr, _)| {
            let p = black_box(&pv[..]);
            black_box((
                dm.mass_matrix(q.as_slice(), p).ok(),
                dm.forces(q.as_slice(), qr.as_slice(), p).ok(),
                dm.input_matrix(q.as_slice(), p).ok(),
            ));
        }),
    );
}

fn time_state_derivative(s: &[State], p: &fx::Params, pv: &[f64; NP], rows: &mut Vec<Row>) {
    let coef = fx::Coefficients::new(p);
    let dm = twbr_model::model("flexible_twbr").expect("flexible_twbr is generated");
    let mut row = |id, label, ns| {
        rows.push(Row {
            group: "state_derivative",
            id,
            label,
            ns,
        })
    };
    row(
        "handwritten",
        "hand-written + nalgebra Cholesky + q̇ = Sᵀq̇r",
        best_of(s, |(q, qr, u)| {
            black_box(appendix::state_derivative(q, qr, u, black_box(p)));
        }),
    );
    row(
        "sympy",
        "sympy-C + unrolled dense Cholesky in C",
        best_of(s, |(q, qr, u)| {
            black_box(c::sympy_state_derivative(q, qr, u, black_box(pv)));
        }),
    );
    row(
        "casadi",
        "CasADi-C: `ca.solve` in the graph, default options",
        best_of(s, |(q, qr, u)| {
            black_box(c::CASADI.state_derivative(q, qr, u, black_box(pv)));
        }),
    );
    row(
        "casadi_cse",
        "CasADi-C: `ca.solve` in the graph, option `cse`",
        best_of(s, |(q, qr, u)| {
            black_box(c::CASADI_CSE.state_derivative(q, qr, u, black_box(pv)));
        }),
    );
    row(
        "twbr_params",
        "twbr `state_derivative(&Params)`",
        best_of(s, |(q, qr, u)| {
            black_box(fx::state_derivative(q, qr, u, black_box(p)).ok());
        }),
    );
    row(
        "twbr_with",
        "twbr `state_derivative_with(&Coefficients)`",
        best_of(s, |(q, qr, u)| {
            black_box(fx::state_derivative_with(q, qr, u, black_box(&coef)).ok());
        }),
    );
    row(
        "twbr_dyn",
        "twbr `DynModel::state_derivative` (heap)",
        best_of(s, |(q, qr, u)| {
            let p = black_box(&pv[..]);
            black_box(
                dm.state_derivative(q.as_slice(), qr.as_slice(), u.as_slice(), p)
                    .ok(),
            );
        }),
    );
}

fn time_linearize(s: &[State], p: &fx::Params, pv: &[f64; NP], rows: &mut Vec<Row>) {
    let dm = twbr_model::model("flexible_twbr").expect("flexible_twbr is generated");
    rows.push(Row {
        group: "linearize",
        id: "twbr_static",
        label: "twbr `linearize` (exact A 11×11, B 11×2)",
        ns: best_of(s, |(q, qr, u)| {
            black_box(fx::linearize(q, qr, u, black_box(p)).ok());
        }),
    });
    rows.push(Row {
        group: "linearize",
        id: "twbr_dyn",
        label: "twbr `DynModel::linearize` (heap)",
        ns: best_of(s, |(q, qr, u)| {
            let p = black_box(&pv[..]);
            black_box(
                dm.linearize(q.as_slice(), qr.as_slice(), u.as_slice(), p)
                    .ok(),
            );
        }),
    });
}

/// The reference of a group's ratios: hand-written, sympy-C, CasADi-C.
const REFERENCES: [&str; 3] = ["handwritten", "sympy", "casadi"];

fn table(rows: &[Row]) -> String {
    let mut s = format!(
        "{:<66} {:>10} {:>8} {:>8} {:>8}\n",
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
            "{:<66} {:>10.1} {:>8} {:>8} {:>8}\n",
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
    let mut rows = Vec::new();
    time_m_f_se(&states, &p, &pv, &mut rows);
    time_state_derivative(&states, &p, &pv, &mut rows);
    time_linearize(&states, &p, &pv, &mut rows);
    print!("{}", table(&rows));
    if let Some(path) = out {
        if let Err(e) = std::fs::write(&path, json(&rows, &report)) {
            eprintln!("twbr-peers: writing {path}: {e}");
            std::process::exit(1);
        }
        println!("twbr-peers: wrote {path}");
    }
}
