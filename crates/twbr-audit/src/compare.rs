//! The audit's subject: the sample space of flexible_twbr (from its
//! `ModelInfo`) and, for every entry of (26)–(30), the derived value (from
//! the generated model) next to the printed terms (from [`crate::paper`]).
//!
//! A sample is `[q (7), q̇r (4), u (2), p (20)]`, names and units as in the
//! model.

use crate::diagnosis::{EntrySpec, Eval, Part};
use crate::paper::{appendix, vars::latex_symbol, Vars};
use crate::sampling::{Kind, Quantity, Space};
use crate::units::Dim;
use std::sync::Arc;
use twbr_model::{DynModel, ModelInfo};

/// The entries the audit compares, in report order: the upper triangle of m
/// (26), f (28), and the rows of SE·u (30).
pub const ENTRY_NAMES: [&str; 18] = [
    "m11", "m12", "m13", "m14", "m22", "m23", "m24", "m33", "m34", "m44", "f1", "f2", "f3", "f4",
    "se1", "se2", "se3", "se4",
];

/// The derived model the appendix is compared with.
pub fn model() -> &'static dyn DynModel {
    twbr_model::model(crate::paper::MODEL).expect("the generated crate has flexible_twbr")
}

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

fn unit(text: &str) -> Dim {
    Dim::parse(text).unwrap_or_else(|e| panic!("model unit: {e}"))
}

/// The sample space of a model: q, q̇r, u and p with their units.
pub fn space(info: &ModelInfo) -> Space {
    let mut quantities = Vec::new();
    let sym = |name: &str| {
        latex_symbol(name)
            .map(str::to_string)
            .unwrap_or_else(|| name.replace('_', "\\_"))
    };
    for (list, kind) in [
        (info.coordinates, Kind::Coordinate),
        (info.quasi_velocities, Kind::Velocity),
        (info.inputs, Kind::Input),
    ] {
        for s in list {
            quantities.push(Quantity {
                name: s.name.to_string(),
                latex: sym(s.name),
                unit: unit(s.unit),
                kind,
                positive: false,
                default: 0.0,
            });
        }
    }
    for p in info.parameters {
        quantities.push(Quantity {
            name: p.name.to_string(),
            latex: sym(p.name),
            unit: unit(p.unit),
            kind: Kind::Parameter,
            positive: p.positive,
            default: p.default,
        });
    }
    Space { quantities }
}

/// Where each parameter of [`crate::paper::vars::PARAMETERS`] sits in the
/// model's parameter vector, looked up by name.
pub fn param_indices(info: &ModelInfo) -> Vec<(&'static str, usize)> {
    crate::paper::vars::PARAMETERS
        .iter()
        .map(|&n| {
            let i = info
                .param_index(n)
                .unwrap_or_else(|| panic!("{} has no parameter {n}", info.name));
            (n, i)
        })
        .collect()
}

/// The appendix's variables at a sample, with the indices of [`param_indices`].
pub fn vars_with(layout: &Layout, idx: &[(&'static str, usize)], v: &[f64]) -> Vars {
    let p = layout.p(v);
    Vars::new(layout.q(v), layout.qr_dot(v), layout.u(v), |name| {
        let (_, i) = idx
            .iter()
            .find(|(n, _)| *n == name)
            .expect("known parameter");
        p[*i]
    })
}

/// The appendix's variables at a sample of flexible_twbr's space.
pub fn vars_at(info: &'static ModelInfo, v: &[f64]) -> Vars {
    vars_with(&Layout::of(info), &param_indices(info), v)
}

/// The derived value of an entry at a sample.
pub fn derived_value(model: &'static dyn DynModel, name: &str, v: &[f64]) -> f64 {
    let l = Layout::of(model.info());
    let (q, qr, u, p) = (l.q(v), l.qr_dot(v), l.u(v), l.p(v));
    let idx = |c: char| c.to_digit(10).expect("entry index") as usize - 1;
    let head = name.trim_end_matches(|c: char| c.is_ascii_digit());
    let digits: Vec<char> = name.chars().filter(|c| c.is_ascii_digit()).collect();
    match head {
        "m" => model.mass_matrix(q, p).expect("sizes")[(idx(digits[0]), idx(digits[1]))],
        "f" => model.forces(q, qr, p).expect("sizes")[idx(digits[0])],
        "se" => {
            let se = model.input_matrix(q, p).expect("sizes");
            let i = idx(digits[0]);
            (0..se.ncols()).map(|j| se[(i, j)] * u[j]).sum()
        }
        _ => panic!("unknown entry {name}"),
    }
}

/// Whether the derivation has this entry (its sizes cover it).
fn derived_has(model: &'static dyn DynModel, name: &str) -> bool {
    let nk = model.info().quasi_velocities.len();
    name.chars()
        .filter(|c| c.is_ascii_digit())
        .all(|c| (c.to_digit(10).unwrap_or(99) as usize) <= nk)
}

/// The audit's entries: derived from the model, printed from the appendix.
pub fn entries(model: &'static dyn DynModel) -> Vec<EntrySpec> {
    let info = model.info();
    let layout = Layout::of(info);
    let idx = Arc::new(param_indices(info));
    ENTRY_NAMES
        .iter()
        .map(|&name| {
            let printed = appendix::ENTRIES.iter().any(|e| e.name == name).then(|| {
                appendix::terms_of(name)
                    .into_iter()
                    .map(|t| {
                        let f = t.eval;
                        let idx = idx.clone();
                        Part {
                            label: t.label.to_string(),
                            latex: t.latex.to_string(),
                            eval: Arc::new(move |v: &[f64]| f(&vars_with(&layout, &idx, v)))
                                as Eval,
                        }
                    })
                    .collect()
            });
            let derived = derived_has(model, name).then(|| {
                let n = name.to_string();
                Arc::new(move |v: &[f64]| derived_value(model, &n, v)) as Eval
            });
            // m_ij is compared against sqrt(|m_ii m_jj|), of the same unit.
            let floor = name.strip_prefix('m').map(|ij| {
                let d: Vec<char> = ij.chars().collect();
                let (ii, jj) = (format!("m{}{}", d[0], d[0]), format!("m{}{}", d[1], d[1]));
                Arc::new(move |v: &[f64]| {
                    (derived_value(model, &ii, v) * derived_value(model, &jj, v))
                        .abs()
                        .sqrt()
                }) as Eval
            });
            EntrySpec {
                name: name.to_string(),
                derived,
                printed,
                floor,
            }
        })
        .collect()
}
