//! Steps (4) and (5) of diagnosing a differing entry: the residual no
//! printed term explains (the missing term), and the conditions under which
//! the printed entry is right as printed, verified by sampling.

use super::entry::{unit_probe, Differing, Notes};
use super::finding::{Cond, Finding};
use super::fit::{is_one, simple_fraction};
use super::fitting::{agree_rel, Configured, Loaded, Mult, Setting};
use super::probe::{self, Eval};
use super::Part;
use crate::sampling::{Condition, Sampler};
use std::sync::Arc;

/// A faulty piece of the printed entry (a term, a repaired term, the whole
/// entry, the missing term) as the difference it makes.
type Fault = (String, Eval);

/// Steps (4) and (5): the missing term, if any, then when each fault
/// vanishes and whether the printed entry is right when all of them do.
pub(super) fn missing_and_right_when(
    d: &Differing,
    rng: &mut Sampler,
    chosen: &Configured,
    whole: bool,
    notes: &mut Notes,
) {
    let coeffs = read_coefficients(chosen);
    let fitted = fitted_entry(&d.loaded.parts, &coeffs, &chosen.repairs);
    let residual: Eval = {
        let (derived, fitted) = (d.loaded.derived.clone(), fitted);
        Arc::new(move |v: &[f64]| derived(v) - fitted(v))
    };
    let vanishing = Vanishing {
        loaded: &d.loaded,
        floor_abs: d.floor_abs,
        under: d
            .conditions
            .iter()
            .map(|c| (*c, rng.samples(d.space, d.cfg.condition_samples, &[*c])))
            .collect(),
    };
    let mut faults: Vec<Fault> = Vec::new();
    if let Some(missing) = note_missing_term(d, &vanishing, residual, notes) {
        faults.push(missing);
    }
    // (5) When the printed entry is right as printed.
    if whole {
        faults.insert(0, whole_entry_fault(&d.loaded));
    } else {
        faults.extend(term_faults(&d.loaded, &coeffs, &chosen.repairs));
    }
    if !faults.is_empty() {
        note_right_when(d, rng, &vanishing, &faults, notes);
    }
}

/// The chosen coefficients, read as simple fractions where they are one
/// (1 for a term that vanishes on the samples).
fn read_coefficients(chosen: &Configured) -> Vec<f64> {
    chosen
        .fit
        .coefficients
        .iter()
        .map(|c| match c {
            Some(c) => match simple_fraction(*c) {
                Some((p, q)) => p as f64 / q as f64,
                None => *c,
            },
            None => 1.0,
        })
        .collect()
}

/// The unit repair of term `k`, if it has one.
fn repair_of(repairs: &[(usize, Mult)], k: usize) -> Option<Mult> {
    repairs.iter().find(|(r, _)| *r == k).map(|(_, m)| *m)
}

/// The fit as an entry: Σ cₖ·(repair multiplier)·termₖ.
fn fitted_entry(parts: &[Part], coeffs: &[f64], repairs: &[(usize, Mult)]) -> Eval {
    let (parts, coeffs, repairs) = (parts.to_vec(), coeffs.to_vec(), repairs.to_vec());
    Arc::new(move |v: &[f64]| {
        parts
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let m = repair_of(&repairs, k).map(|m| m.eval(v)).unwrap_or(1.0);
                coeffs[k] * m * (p.eval)(v)
            })
            .sum()
    })
}

/// Samples under each single condition, to tell under which a function
/// vanishes relative to the entry's size.
struct Vanishing<'a> {
    loaded: &'a Loaded,
    floor_abs: f64,
    under: Vec<(Condition, Vec<Vec<f64>>)>,
}

impl Vanishing<'_> {
    /// The entry's size at a sample: derived, Σ|termₖ|, the floor, whichever
    /// is largest.
    fn scale(&self, v: &[f64]) -> f64 {
        let sum: f64 = self.loaded.parts.iter().map(|p| (p.eval)(v).abs()).sum();
        let floor = self
            .loaded
            .floor
            .as_ref()
            .map(|f| f(v).abs())
            .unwrap_or(0.0);
        (self.loaded.derived)(v)
            .abs()
            .max(sum)
            .max(floor)
            .max(self.floor_abs)
    }

    /// The single conditions under which `f` vanishes.
    fn when(&self, f: &Eval) -> Vec<Condition> {
        self.under
            .iter()
            .filter(|(_, s)| {
                let sc: Vec<f64> = s.iter().map(|v| self.scale(v)).collect();
                probe::vanishes(f, s, &sc, 1e-8)
            })
            .map(|(c, _)| *c)
            .collect()
    }
}

/// Step (4): the residual no printed term explains, when it is not
/// negligible at the generic samples: its size, what it depends on, its
/// dimension and when it vanishes. Returns it as a fault.
fn note_missing_term(
    d: &Differing,
    vanishing: &Vanishing,
    residual: Eval,
    notes: &mut Notes,
) -> Option<Fault> {
    let generic = &d.generic;
    let relative_size = generic
        .samples
        .iter()
        .zip(&generic.scale)
        .map(|(v, s)| residual(v).abs() / s.max(1e-300))
        .fold(0.0, f64::max);
    if relative_size <= 1e-8 {
        return None;
    }
    let van = vanishing.when(&residual);
    let deps = probe::dependence(d.space, &residual, &generic.samples, &generic.scale);
    let unit = probe::unit_of(d.space, &residual, unit_probe(&generic.samples));
    let names: Vec<String> = deps.iter().map(|d| d.name.clone()).collect();
    notes.summary.push(format!(
        "a term the appendix lacks{}",
        if names.is_empty() {
            String::new()
        } else {
            format!(" (depends on {})", names.join(", "))
        }
    ));
    notes.findings.push(Finding::MissingTerm {
        relative_size,
        depends_on: deps,
        unit,
        vanishes_when: van.iter().map(|c| Cond::of(c, d.space)).collect(),
    });
    Some(("the missing term".into(), residual))
}

/// The whole printed entry as a fault (when it is off by a factor).
fn whole_entry_fault(loaded: &Loaded) -> Fault {
    let parts = loaded.parts.clone();
    let p: Eval = Arc::new(move |v: &[f64]| parts.iter().map(|p| (p.eval)(v)).sum());
    ("the whole entry".into(), p)
}

/// Each term with a coefficient other than 1 or a unit repair, as the
/// difference (cₖ·multiplier − 1)·termₖ it makes.
fn term_faults(loaded: &Loaded, coeffs: &[f64], repairs: &[(usize, Mult)]) -> Vec<Fault> {
    let mut faults = Vec::new();
    for (k, p) in loaded.parts.iter().enumerate() {
        let c = coeffs[k];
        let m = repair_of(repairs, k);
        if m.is_none() && is_one(c) {
            continue;
        }
        let e = p.eval.clone();
        let fault: Eval = Arc::new(move |v: &[f64]| {
            let mult = m.map(|m| m.eval(v)).unwrap_or(1.0);
            (c * mult - 1.0) * e(v)
        });
        faults.push((format!("term {}", p.label), fault));
    }
    faults
}

/// Step (5): when each fault vanishes, and whether the printed entry agrees
/// with the derived one under one such condition per fault, all at once.
fn note_right_when(
    d: &Differing,
    rng: &mut Sampler,
    vanishing: &Vanishing,
    faults: &[Fault],
    notes: &mut Notes,
) {
    let found: Vec<(String, Vec<Condition>)> = faults
        .iter()
        .map(|(what, f)| (what.clone(), vanishing.when(f)))
        .collect();
    let verified = if found.iter().all(|(_, cs)| !cs.is_empty()) {
        let mut pick: Vec<Condition> = found.iter().map(|(_, cs)| cs[0]).collect();
        pick.sort();
        pick.dedup();
        let s = rng.samples(d.space, d.cfg.condition_samples, &pick);
        let st = Setting::new(&d.loaded, None, s, d.floor_abs);
        let ok = agree_rel(&st.derived, &st.printed_sum(), &st.scale) <= d.cfg.tol * 10.0;
        Some((pick.iter().map(|c| Cond::of(c, d.space)).collect(), ok))
    } else {
        None
    };
    notes.findings.push(Finding::RightWhen {
        components: found
            .into_iter()
            .map(|(w, cs)| (w, cs.iter().map(|c| Cond::of(c, d.space)).collect()))
            .collect(),
        verified,
    });
}
