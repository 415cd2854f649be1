//! The audit's subject: for every entry of a model's (26)–(30), the derived
//! value (from the generated model) next to the claimed terms (from a
//! [`Claims`] file), as functions of a sample of the claims' space.
//!
//! A sample is `[q, q̇r, u, p]`, names and units as in the model.

use crate::claims::{entry_kinds, entry_name, Claims, EntryKind};
use crate::diagnosis::{EntrySpec, Eval, Part};
use std::sync::Arc;
use twbr_model::{DynModel, ModelInfo};

/// Where each block of a sample lives.
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    /// Number of coordinates q.
    pub nq: usize,
    /// Number of quasi-velocities q̇r.
    pub nk: usize,
    /// Number of inputs u.
    pub nu: usize,
    /// Number of parameters p.
    pub np: usize,
}

impl Layout {
    /// The layout of a model.
    pub fn of(info: &ModelInfo) -> Layout {
        let (nq, nk, nu, np) = info.sizes();
        Layout { nq, nk, nu, np }
    }
    /// q of a sample.
    pub fn q<'a>(&self, v: &'a [f64]) -> &'a [f64] {
        &v[..self.nq]
    }
    /// q̇r of a sample.
    pub fn qr_dot<'a>(&self, v: &'a [f64]) -> &'a [f64] {
        &v[self.nq..self.nq + self.nk]
    }
    /// u of a sample.
    pub fn u<'a>(&self, v: &'a [f64]) -> &'a [f64] {
        &v[self.nq + self.nk..self.nq + self.nk + self.nu]
    }
    /// p of a sample.
    pub fn p<'a>(&self, v: &'a [f64]) -> &'a [f64] {
        &v[self.nq + self.nk + self.nu..]
    }
}

/// The derived value of an entry at a sample.
pub fn derived_value(model: &'static dyn DynModel, kind: EntryKind, v: &[f64]) -> f64 {
    let l = Layout::of(model.info());
    let (q, qr, u, p) = (l.q(v), l.qr_dot(v), l.u(v), l.p(v));
    // The sizes are the model's own (the sample is of its space).
    match kind {
        EntryKind::M(i, j) => model.mass_matrix(q, p).map_or(f64::NAN, |m| m[(i, j)]),
        EntryKind::F(i) => model.forces(q, qr, p).map_or(f64::NAN, |f| f[i]),
        EntryKind::Se(i) => model.input_matrix(q, p).map_or(f64::NAN, |se| {
            (0..se.ncols()).map(|j| se[(i, j)] * u[j]).sum()
        }),
    }
}

/// The derived entries of a model in LaTeX, from the generated crate.
pub fn derived_latex(model: &str) -> &'static [(&'static str, &'static str)] {
    match model {
        "flexible_twbr" => twbr_model::flexible_twbr::DERIVED_LATEX,
        "rigid_twbr" => twbr_model::rigid_twbr::DERIVED_LATEX,
        _ => &[],
    }
}

/// The audit's entries: every entry of the model, derived from the model,
/// printed from the claims (`None` where not claimed).
pub fn entries(claims: &Claims) -> Vec<EntrySpec> {
    let model = claims.model;
    let nk = model.info().quasi_velocities.len();
    entry_kinds(nk)
        .into_iter()
        .map(|kind| {
            let name = entry_name(kind, nk);
            let printed = claims.entry(&name).map(|e| {
                e.terms
                    .iter()
                    .map(|t| {
                        let expr = Arc::new(t.expr.clone());
                        Part {
                            label: t.label.clone(),
                            latex: t.latex.clone(),
                            eval: Arc::new(move |v: &[f64]| expr.eval(v)) as Eval,
                        }
                    })
                    .collect()
            });
            let derived = Some(Arc::new(move |v: &[f64]| derived_value(model, kind, v)) as Eval);
            // m_ij is compared against sqrt(|m_ii m_jj|), of the same unit.
            let floor = match kind {
                EntryKind::M(i, j) => Some(Arc::new(move |v: &[f64]| {
                    (derived_value(model, EntryKind::M(i, i), v)
                        * derived_value(model, EntryKind::M(j, j), v))
                    .abs()
                    .sqrt()
                }) as Eval),
                _ => None,
            };
            EntrySpec {
                name,
                derived,
                printed,
                floor,
            }
        })
        .collect()
}
