//! Fitting printed terms to a derived entry in one setting (generic
//! samples or samples under a condition), with unit repairs: a term of the
//! wrong dimension multiplied by a quantity, a ratio or a product of
//! quantities that has the missing dimension.

use super::fit;
use super::{Eval, Part};
use crate::sampling::{Condition, Space};
use crate::units::Dim;

/// A multiplier candidate for a unit repair: a quantity, a ratio or a product.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Mult {
    One(usize),
    Ratio(usize, usize),
    Product(usize, usize),
}

impl Mult {
    /// Its value at a sample.
    pub(crate) fn eval(&self, v: &[f64]) -> f64 {
        match *self {
            Mult::One(i) => v[i],
            Mult::Ratio(i, j) => v[i] / v[j],
            Mult::Product(i, j) => v[i] * v[j],
        }
    }
    /// Plain text with the quantities' names, e.g. `r0_dot/alpha_dot`.
    pub(crate) fn text(&self, s: &Space) -> String {
        let n = |i: usize| s.quantities[i].name.clone();
        match *self {
            Mult::One(i) => n(i),
            Mult::Ratio(i, j) => format!("{}/{}", n(i), n(j)),
            Mult::Product(i, j) => format!("{}·{}", n(i), n(j)),
        }
    }
    /// LaTeX with the quantities' symbols.
    pub(crate) fn latex(&self, s: &Space) -> String {
        let n = |i: usize| s.quantities[i].latex.clone();
        match *self {
            Mult::One(i) => n(i),
            Mult::Ratio(i, j) => format!("\\frac{{{}}}{{{}}}", n(i), n(j)),
            Mult::Product(i, j) => format!("{}\\,{}", n(i), n(j)),
        }
    }
    /// Every candidate of dimension `want` built from dimensional quantities.
    pub(crate) fn candidates(s: &Space, want: Dim) -> Vec<Mult> {
        let dims: Vec<usize> = (0..s.len())
            .filter(|&i| s.quantities[i].unit != Dim::ONE)
            .collect();
        let u = |i: usize| s.quantities[i].unit;
        let mut out: Vec<Mult> = dims
            .iter()
            .filter(|&&i| u(i) == want)
            .map(|&i| Mult::One(i))
            .collect();
        for &i in &dims {
            for &j in &dims {
                if i != j && u(i).per(u(j)) == want {
                    out.push(Mult::Ratio(i, j));
                }
                if i <= j && u(i).times(u(j)) == want {
                    out.push(Mult::Product(i, j));
                }
            }
        }
        out
    }
}

/// The evaluated columns of one configuration (a condition, or none).
pub(crate) struct Setting {
    pub(crate) cond: Option<Condition>,
    pub(crate) samples: Vec<Vec<f64>>,
    pub(crate) derived: Vec<f64>,
    pub(crate) columns: Vec<Vec<f64>>,
    pub(crate) scale: Vec<f64>,
}

impl Setting {
    /// `floor_abs`: an absolute magnitude below which values count as zero
    /// (a small fraction of the entry's typical size), so that rounding
    /// noise of a derived value that vanishes under a condition is not
    /// taken for a difference.
    pub(crate) fn new(
        spec: &Loaded,
        cond: Option<Condition>,
        samples: Vec<Vec<f64>>,
        floor_abs: f64,
    ) -> Setting {
        let derived: Vec<f64> = samples.iter().map(|v| (spec.derived)(v)).collect();
        let columns: Vec<Vec<f64>> = spec
            .parts
            .iter()
            .map(|p| samples.iter().map(|v| (p.eval)(v)).collect())
            .collect();
        let scale = (0..samples.len())
            .map(|s| {
                let sum: f64 = columns.iter().map(|c| c[s].abs()).sum();
                let floor = spec
                    .floor
                    .as_ref()
                    .map(|f| f(&samples[s]).abs())
                    .unwrap_or(0.0);
                derived[s].abs().max(sum).max(floor).max(floor_abs)
            })
            .collect();
        Setting {
            cond,
            samples,
            derived,
            columns,
            scale,
        }
    }

    /// The printed entry (the sum of its terms) at each sample.
    pub(crate) fn printed_sum(&self) -> Vec<f64> {
        (0..self.samples.len())
            .map(|s| self.columns.iter().map(|c| c[s]).sum())
            .collect()
    }
}

/// A fit in one setting, with the unit repairs it used.
pub(crate) struct Configured {
    pub(crate) cond: Option<Condition>,
    pub(crate) fit: fit::Fit,
    pub(crate) repairs: Vec<(usize, Mult)>,
}

/// The spec with both sides present.
pub(crate) struct Loaded {
    pub(crate) derived: Eval,
    pub(crate) parts: Vec<Part>,
    pub(crate) floor: Option<Eval>,
}

/// Fits the setting's columns, then tries unit repairs on the mismatched
/// parts: first one multiplier for all parts that lack the same dimension
/// (a misprinted common factor), then part by part (greedy). Repairs are kept
/// only when they make the fit exact.
pub(crate) fn fit_with_repairs(
    st: &Setting,
    repairable: &[(usize, Vec<Mult>)],
    tol: f64,
) -> Configured {
    let base = fit::fit(&st.columns, &st.derived, &st.scale, tol);
    let plain = Configured {
        cond: st.cond,
        fit: base,
        repairs: Vec::new(),
    };
    if plain.fit.exact || repairable.is_empty() {
        return plain;
    }
    if let Some(shared) = shared_repair(st, repairable, tol) {
        return shared;
    }
    match greedy_repairs(st, repairable, plain.fit.relative_residual, tol) {
        Some((f, repairs)) if f.exact => Configured {
            cond: st.cond,
            fit: f,
            repairs,
        },
        _ => plain,
    }
}

/// Column `k` of the setting multiplied by the repair `m`.
fn repaired_column(st: &Setting, k: usize, m: &Mult) -> Vec<f64> {
    st.columns[k]
        .iter()
        .zip(&st.samples)
        .map(|(t, v)| t * m.eval(v))
        .collect()
}

/// One multiplier shared by every part with the same candidates as the
/// first mismatched part (when there are several): the first that makes the
/// fit exact.
fn shared_repair(st: &Setting, repairable: &[(usize, Vec<Mult>)], tol: f64) -> Option<Configured> {
    let c0 = &repairable[0].1;
    let shared: Vec<usize> = repairable
        .iter()
        .filter(|(_, c)| c == c0)
        .map(|(k, _)| *k)
        .collect();
    if shared.len() <= 1 {
        return None;
    }
    for m in c0 {
        let mut cols = st.columns.clone();
        for &k in &shared {
            cols[k] = repaired_column(st, k, m);
        }
        let f = fit::fit(&cols, &st.derived, &st.scale, tol);
        if f.exact {
            return Some(Configured {
                cond: st.cond,
                fit: f,
                repairs: shared.iter().map(|&k| (k, *m)).collect(),
            });
        }
    }
    None
}

/// Part by part, the candidate that lowers the residual (from `current`)
/// most, keeping earlier choices: the last improved fit and the repairs, or
/// `None` when no candidate improves it.
fn greedy_repairs(
    st: &Setting,
    repairable: &[(usize, Vec<Mult>)],
    mut current: f64,
    tol: f64,
) -> Option<(fit::Fit, Vec<(usize, Mult)>)> {
    let mut columns = st.columns.clone();
    let mut repairs = Vec::new();
    let mut last = None;
    for (k, cands) in repairable {
        let mut choice: Option<(Mult, fit::Fit)> = None;
        for m in cands {
            let mut cols = columns.clone();
            cols[*k] = repaired_column(st, *k, m);
            let f = fit::fit(&cols, &st.derived, &st.scale, tol);
            let best = choice
                .as_ref()
                .map(|(_, c)| c.relative_residual)
                .unwrap_or(current);
            if f.relative_residual < best {
                choice = Some((*m, f));
            }
        }
        if let Some((m, f)) = choice {
            columns[*k] = repaired_column(st, *k, &m);
            current = f.relative_residual;
            repairs.push((*k, m));
            last = Some(f);
        }
    }
    last.map(|f| (f, repairs))
}

/// The largest |derived − printed| relative to `scale` (0 where they are
/// equal, infinite where they differ at zero scale).
pub(crate) fn agree_rel(derived: &[f64], printed: &[f64], scale: &[f64]) -> f64 {
    derived
        .iter()
        .zip(printed)
        .zip(scale)
        .map(|((d, p), s)| {
            let dev = (d - p).abs();
            if dev == 0.0 {
                0.0
            } else if *s > 0.0 {
                dev / s
            } else {
                f64::INFINITY
            }
        })
        .fold(0.0, f64::max)
}
