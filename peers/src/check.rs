//! Before anything is timed: every implementation's outputs against twbr's separate
//! generated functions (`mass_matrix`, `forces`, `input_matrix`, `velocity_map`; q̈r by
//! nalgebra's Cholesky of that m) at every state, each output within [`TOLERANCE`] of its
//! scale (its largest entry in magnitude at that state).
//!
//! The hand-written transcription (`appendix.rs`) is the appendix as printed, which the
//! audit (docs/audit/audit.md) finds wrong in places: it is compared entry by entry, and
//! the entries where it differs must be exactly [`HANDWRITTEN_DIFFERS`] (on the default
//! parameters, which have j_wzz = j_wxx as the appendix assumes); its q̈r then differs
//! too, and its q̇ must agree.

use crate::c::{self, Derivative, Terms};
use crate::{appendix, State, STATES};
use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use twbr_model::flexible_twbr::{self as fx, NK, NP, NQ, NU};

/// Largest difference allowed, relative to each output's scale.
pub const TOLERANCE: f64 = 1e-12;

/// The entries of m, f, SE where the appendix as printed differs from the derivation (with
/// j_wzz = j_wxx): the audit's findings (m13, m14, m34 ×2; m22, f3, f4 terms; f1, f2
/// units; se3 lacks the motors' reaction; se4 is not printed).
pub const HANDWRITTEN_DIFFERS: &[&str] = &[
    "m13", "m14", "m22", "m34", "f1", "f2", "f3", "f4", "se31", "se32",
];

/// The largest relative difference of each (implementation, output) over the states.
pub struct Report {
    worst: Vec<(&'static str, &'static str, f64)>,
    /// Entries of m, f, SE where the hand-written transcription differs.
    handwritten_differs: Vec<String>,
}

fn scale(x: &[f64]) -> f64 {
    x.iter()
        .fold(0.0_f64, |a, v| a.max(v.abs()))
        .max(f64::MIN_POSITIVE)
}

fn rel(a: &[f64], reference: &[f64]) -> f64 {
    assert_eq!(a.len(), reference.len());
    let s = scale(reference);
    a.iter().zip(reference).fold(0.0_f64, |w, (x, r)| {
        // NaN never agrees.
        let d = (x - r).abs() / s;
        if d.is_nan() {
            f64::INFINITY
        } else {
            w.max(d)
        }
    })
}

impl Report {
    fn record(
        &mut self,
        implementation: &'static str,
        output: &'static str,
        state: usize,
        a: &[f64],
        reference: &[f64],
    ) -> Result<(), String> {
        let d = rel(a, reference);
        if d > TOLERANCE {
            return Err(format!(
                "{implementation}: {output} differs from twbr's by {d:.2e} of its scale at \
                 state {state} (tolerance {TOLERANCE:e})"
            ));
        }
        match self
            .worst
            .iter_mut()
            .find(|(i, o, _)| *i == implementation && *o == output)
        {
            Some(w) => w.2 = w.2.max(d),
            None => self.worst.push((implementation, output, d)),
        }
        Ok(())
    }

    /// m, f, SE of an implementation against the reference.
    fn terms(&mut self, name: &'static str, i: usize, t: &Terms, r: &Terms) -> Result<(), String> {
        self.record(name, "m", i, t.0.as_slice(), r.0.as_slice())?;
        self.record(name, "f", i, t.1.as_slice(), r.1.as_slice())?;
        self.record(name, "SE", i, t.2.as_slice(), r.2.as_slice())
    }

    /// q̇, q̈r of an implementation against the reference.
    fn derivative(
        &mut self,
        name: &'static str,
        i: usize,
        d: &Derivative,
        r: &Derivative,
    ) -> Result<(), String> {
        self.record(name, "q̇", i, d.0.as_slice(), r.0.as_slice())?;
        self.record(name, "q̈r", i, d.1.as_slice(), r.1.as_slice())
    }

    /// What was checked, for stdout.
    pub fn text(&self) -> String {
        let mut s = format!(
            "twbr-peers: outputs agree with twbr's generated mass_matrix, forces, \
             input_matrix, velocity_map at {STATES} states (largest difference / scale):\n"
        );
        for (i, o, d) in &self.worst {
            s.push_str(&format!("  {i:<32} {o:<4} {d:.1e}\n"));
        }
        s.push_str(&format!(
            "  hand-written (appendix as printed): differs on {}, as the audit finds; \
             agrees on the other entries of m, f, SE and on q̇\n",
            self.handwritten_differs.join(", ")
        ));
        s
    }

    /// The report as a JSON value.
    pub fn json(&self) -> String {
        let rows: Vec<String> = self
            .worst
            .iter()
            .map(|(i, o, d)| {
                format!("{{\"implementation\": \"{i}\", \"output\": \"{o}\", \"max\": {d:e}}}")
            })
            .collect();
        let differs: Vec<String> = self
            .handwritten_differs
            .iter()
            .map(|e| format!("\"{e}\""))
            .collect();
        format!(
            "{{\"checked\": [{}], \"handwritten_differs\": [{}]}}",
            rows.join(", "),
            differs.join(", ")
        )
    }
}

/// The names of m's upper triangle, f's and SE's entries, with their values.
fn entries(t: &Terms) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    for i in 0..NK {
        for j in i..NK {
            out.push((format!("m{}{}", i + 1, j + 1), t.0[(i, j)]));
        }
    }
    for i in 0..NK {
        out.push((format!("f{}", i + 1), t.1[i]));
    }
    for i in 0..NK {
        for j in 0..NU {
            out.push((format!("se{}{}", i + 1, j + 1), t.2[(i, j)]));
        }
    }
    out
}

/// The hand-written transcription's entries that differ from the reference's at any state
/// (relative to the scale of the output they belong to).
fn handwritten_differs(states: &[State], p: &fx::Params) -> Vec<String> {
    let mut differs = Vec::new();
    for (q, qr, _) in states {
        let r: Terms = (
            fx::mass_matrix(q, p),
            fx::forces(q, qr, p),
            fx::input_matrix(q, p),
        );
        let h = appendix::m_f_se(q, qr, p);
        let scales = [
            scale(r.0.as_slice()),
            scale(r.1.as_slice()),
            scale(r.2.as_slice()),
        ];
        for ((name, a), (_, b)) in entries(&h).into_iter().zip(entries(&r)) {
            let s = match name.as_bytes()[0] {
                b'm' => scales[0],
                b'f' => scales[1],
                _ => scales[2],
            };
            // A NaN differs.
            let agrees = (a - b).abs() <= TOLERANCE * s;
            if !agrees && !differs.contains(&name) {
                differs.push(name);
            }
        }
    }
    // In the order of the entries, not of the states where they first differ.
    let order: Vec<String> = entries(&(SMatrix::zeros(), SVector::zeros(), SMatrix::zeros()))
        .into_iter()
        .map(|(n, _)| n)
        .collect();
    differs.sort_by_key(|n| order.iter().position(|o| o == n));
    differs
}

/// Checks every implementation at every state; an error names the first disagreement.
pub fn all(states: &[State], p: &fx::Params, pv: &[f64; NP]) -> Result<Report, String> {
    let mut report = Report {
        worst: Vec::new(),
        handwritten_differs: handwritten_differs(states, p),
    };
    let expected: Vec<String> = HANDWRITTEN_DIFFERS.iter().map(|s| s.to_string()).collect();
    if report.handwritten_differs != expected {
        return Err(format!(
            "hand-written: differs on {:?}, expected exactly {:?} (the audit's findings)",
            report.handwritten_differs, expected
        ));
    }
    let coef = fx::Coefficients::new(p);
    let ev = fx::Evaluator::new(p);
    let dm = twbr_model::model("flexible_twbr").ok_or("flexible_twbr is not generated")?;
    let dyn_terms = |q: &[f64], qr: &[f64]| -> Result<Terms, String> {
        let fixed = |m: DMatrix<f64>| m.fixed_view::<NK, NK>(0, 0).into_owned();
        let e = |e: twbr_model::ModelError| e.to_string();
        let f: DVector<f64> = dm.forces(q, qr, pv).map_err(e)?;
        let se = dm.input_matrix(q, pv).map_err(e)?;
        Ok((
            fixed(dm.mass_matrix(q, pv).map_err(e)?),
            f.fixed_rows::<NK>(0).into_owned(),
            se.fixed_view::<NK, NU>(0, 0).into_owned(),
        ))
    };
    for (i, (q, qr, u)) in states.iter().enumerate() {
        let r: Terms = (
            fx::mass_matrix(q, p),
            fx::forces(q, qr, p),
            fx::input_matrix(q, p),
        );
        let s_t = fx::velocity_map(q, p);
        let chol =
            r.0.cholesky()
                .ok_or(format!("state {i}: m is not positive definite"))?;
        let rd: Derivative = (s_t * qr, chol.solve(&(r.1 + r.2 * u)));
        let d = fx::dynamics(q, qr, &coef);
        report.terms("twbr dynamics", i, &(d.m, d.f, d.se), &r)?;
        report.record("twbr dynamics", "Sᵀ", i, d.s_t.as_slice(), s_t.as_slice())?;
        let e = fx::equations(q, qr, &coef);
        report.terms("twbr equations", i, &(e.m, e.f, e.se), &r)?;
        let at = ev.at(q);
        let sep = (at.mass_matrix(), at.forces(qr), at.input_matrix());
        report.terms("twbr Evaluator::at", i, &sep, &r)?;
        report.record(
            "twbr Evaluator::at",
            "Sᵀ",
            i,
            at.velocity_map().as_slice(),
            s_t.as_slice(),
        )?;
        report.terms(
            "twbr DynModel",
            i,
            &dyn_terms(q.as_slice(), qr.as_slice())?,
            &r,
        )?;
        let t = dm
            .terms(q.as_slice(), qr.as_slice(), pv)
            .map_err(|e| e.to_string())?;
        let fixed = (
            t.m.fixed_view::<NK, NK>(0, 0).into_owned(),
            t.f.fixed_rows::<NK>(0).into_owned(),
            t.se.fixed_view::<NK, NU>(0, 0).into_owned(),
        );
        report.terms("twbr DynModel terms", i, &fixed, &r)?;
        report.record(
            "twbr DynModel terms",
            "Sᵀ",
            i,
            t.st.as_slice(),
            s_t.as_slice(),
        )?;
        report.terms("CasADi-C", i, &c::CASADI.m_f_se(q, qr, pv), &r)?;
        report.terms("CasADi-C cse", i, &c::CASADI_CSE.m_f_se(q, qr, pv), &r)?;
        report.terms("sympy-C", i, &c::sympy_m_f_se(q, qr, pv), &r)?;

        let twbr = |e: twbr_model::ModelError| format!("state {i}: {e}");
        let sd = fx::state_derivative(q, qr, u, p).map_err(twbr)?;
        report.derivative("twbr state_derivative", i, &(sd.q_dot, sd.qr_ddot), &rd)?;
        let sd = fx::state_derivative_with(q, qr, u, &coef).map_err(twbr)?;
        report.derivative(
            "twbr state_derivative_with",
            i,
            &(sd.q_dot, sd.qr_ddot),
            &rd,
        )?;
        let (qd, qrdd) = dm
            .state_derivative(q.as_slice(), qr.as_slice(), u.as_slice(), pv)
            .map_err(twbr)?;
        report.record("twbr DynModel", "q̇", i, qd.as_slice(), rd.0.as_slice())?;
        report.record("twbr DynModel", "q̈r", i, qrdd.as_slice(), rd.1.as_slice())?;
        let mut x_dot = [0.0; NQ + NK];
        dm.state_derivative_into(q.as_slice(), qr.as_slice(), u.as_slice(), pv, &mut x_dot)
            .map_err(twbr)?;
        report.record("twbr DynModel into", "q̇", i, &x_dot[..NQ], rd.0.as_slice())?;
        report.record("twbr DynModel into", "q̈r", i, &x_dot[NQ..], rd.1.as_slice())?;
        report.derivative(
            "CasADi-C",
            i,
            &c::CASADI.state_derivative(q, qr, u, pv),
            &rd,
        )?;
        let cse = c::CASADI_CSE.state_derivative(q, qr, u, pv);
        report.derivative("CasADi-C cse", i, &cse, &rd)?;
        let sy = c::sympy_state_derivative(q, qr, u, pv)
            .ok_or(format!("sympy-C: state {i}: m is not positive definite"))?;
        report.derivative("sympy-C", i, &sy, &rd)?;
        let hand = appendix::state_derivative(q, qr, u, p).ok_or(format!(
            "hand-written: state {i}: m is not positive definite"
        ))?;
        report.record("hand-written", "q̇", i, hand.0.as_slice(), rd.0.as_slice())?;

        let sd = ev.state_derivative(q, qr, u).map_err(twbr)?;
        report.derivative("twbr Evaluator", i, &(sd.q_dot, sd.qr_ddot), &rd)?;
        let (a, b) = fx::linearize(q, qr, u, p).map_err(twbr)?;
        let (ea, eb) = ev.linearize(q, qr, u).map_err(twbr)?;
        report.record(
            "twbr Evaluator linearize",
            "A",
            i,
            ea.as_slice(),
            a.as_slice(),
        )?;
        report.record(
            "twbr Evaluator linearize",
            "B",
            i,
            eb.as_slice(),
            b.as_slice(),
        )?;
        let l = dm
            .linearize(q.as_slice(), qr.as_slice(), u.as_slice(), pv)
            .map_err(twbr)?;
        let x_dot: Vec<f64> = rd.0.iter().chain(rd.1.iter()).copied().collect();
        report.record(
            "twbr DynModel linearize",
            "ẋ",
            i,
            l.x_dot.as_slice(),
            &x_dot,
        )?;
        report.record(
            "twbr DynModel linearize",
            "A",
            i,
            l.a.as_slice(),
            a.as_slice(),
        )?;
        report.record(
            "twbr DynModel linearize",
            "B",
            i,
            l.b.as_slice(),
            b.as_slice(),
        )?;
    }
    Ok(report)
}
