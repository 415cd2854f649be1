//! Auditing one entry: comparison, dimensions, fits, conditions, the
//! missing term and when the printed entry is right (see the module docs of
//! [`crate::diagnosis`] for the steps; steps (4) and (5) are in
//! [`super::residual`]).

use super::finding::{cond_list, Cond, Finding};
use super::fit::{coefficient_text, is_one, simple_fraction};
use super::fitting::{agree_rel, fit_with_repairs, Configured, Loaded, Mult, Setting};
use super::probe::{self, Eval, UnitReading};
use super::residual;
use super::{Config, EntryReport, EntrySpec, Part, PartReport, Verdict};
use crate::sampling::{Condition, Sampler, Space};
use std::cmp::Reverse;

/// How many of the first samples the dimensions are read on.
const UNIT_PROBE: usize = 12;

/// Audits one entry.
pub fn audit_entry(space: &Space, spec: &EntrySpec, cfg: &Config) -> EntryReport {
    let mut rng = Sampler::for_label(cfg.seed, &spec.name);
    let samples = rng.samples(space, cfg.samples, &[]);
    let mut report = blank_report(spec, samples.len());
    match (&spec.derived, &spec.printed) {
        (None, printed) => extra_entry(
            space,
            &mut report,
            printed.as_deref().unwrap_or(&[]),
            &samples,
        ),
        (Some(d), None) => missing_entry(space, spec, cfg, &mut report, d, &samples),
        (Some(d), Some(p)) => {
            let loaded = Loaded {
                derived: d.clone(),
                parts: p.clone(),
                floor: spec.floor.clone(),
            };
            compare_entry(space, cfg, &mut rng, &mut report, loaded, samples);
        }
    }
    report
}

/// The report of an entry before any step: no verdict yet, no findings.
fn blank_report(spec: &EntrySpec, samples: usize) -> EntryReport {
    EntryReport {
        name: spec.name.clone(),
        verdict: Verdict::Agrees,
        summary: String::new(),
        samples,
        max_relative_deviation: None,
        unit: UnitReading::Zero,
        parts: Vec::new(),
        diagnosis: Vec::new(),
    }
}

/// The samples the dimensions are read on (the first few).
pub(super) fn unit_probe(samples: &[Vec<f64>]) -> &[Vec<f64>] {
    &samples[..samples.len().min(UNIT_PROBE)]
}

/// Each printed term with its dimension, before any fit.
fn part_reports(space: &Space, parts: &[Part], probe: &[Vec<f64>]) -> Vec<PartReport> {
    parts
        .iter()
        .map(|p| PartReport {
            label: p.label.clone(),
            latex: p.latex.clone(),
            unit: probe::unit_of(space, &p.eval, probe),
            coefficient: None,
            repair: None,
        })
        .collect()
}

/// A printed entry the derivation does not have.
fn extra_entry(space: &Space, report: &mut EntryReport, printed: &[Part], samples: &[Vec<f64>]) {
    report.verdict = Verdict::Extra;
    report.parts = part_reports(space, printed, unit_probe(samples));
    report.diagnosis.push(Finding::NotDerived);
    report.summary = Finding::NotDerived.text();
}

/// A derived entry that is not printed.
fn missing_entry(
    space: &Space,
    spec: &EntrySpec,
    cfg: &Config,
    report: &mut EntryReport,
    derived: &Eval,
    samples: &[Vec<f64>],
) {
    report.verdict = Verdict::Missing;
    report.unit = probe::unit_of(space, derived, unit_probe(samples));
    let f = not_printed(space, spec, derived, samples, report.unit, cfg.tol);
    report.summary = f.text();
    report.diagnosis.push(f);
}

/// A derived entry with no printed counterpart: is it zero, and if not,
/// what does it depend on?
fn not_printed(
    space: &Space,
    spec: &EntrySpec,
    d: &Eval,
    samples: &[Vec<f64>],
    unit: UnitReading,
    tol: f64,
) -> Finding {
    let values: Vec<f64> = samples.iter().map(|v| d(v)).collect();
    let floor: Vec<f64> = samples
        .iter()
        .zip(&values)
        .map(|(v, x)| {
            x.abs()
                .max(spec.floor.as_ref().map(|f| f(v).abs()).unwrap_or(0.0))
        })
        .collect();
    let zero = values
        .iter()
        .zip(&floor)
        .all(|(x, f)| x.abs() <= tol * f.max(1e-300));
    Finding::NotPrinted {
        derived_zero: zero,
        depends_on: if zero {
            Vec::new()
        } else {
            probe::dependence(space, d, samples, &floor)
        },
        unit,
    }
}

/// An entry both printed and derived: agrees, or differs and is diagnosed.
fn compare_entry(
    space: &Space,
    cfg: &Config,
    rng: &mut Sampler,
    report: &mut EntryReport,
    loaded: Loaded,
    samples: Vec<Vec<f64>>,
) {
    report.parts = part_reports(space, &loaded.parts, unit_probe(&samples));
    report.unit = probe::unit_of(space, &loaded.derived, unit_probe(&samples));
    let generic = Setting::new(&loaded, None, samples, 0.0);
    let printed_sum = generic.printed_sum();
    let dev = agree_rel(&generic.derived, &printed_sum, &generic.scale);
    report.max_relative_deviation = Some(dev);
    if dev <= cfg.tol {
        report.verdict = Verdict::Agrees;
        report.summary = format!(
            "agrees at {} random states and parameter sets",
            generic.samples.len()
        );
        return;
    }
    report.verdict = Verdict::Differs;
    let differing = Differing {
        space,
        cfg,
        // A hundred-thousandth of the entry's typical size counts as zero.
        floor_abs: 1e-5 * generic.scale.iter().cloned().fold(0.0, f64::max),
        conditions: space.conditions(),
        loaded,
        generic,
    };
    differing.diagnose(rng, report, &printed_sum);
}

/// What the steps of diagnosing a differing entry share.
pub(super) struct Differing<'a> {
    pub(super) space: &'a Space,
    pub(super) cfg: &'a Config,
    /// The derived entry and its printed terms.
    pub(super) loaded: Loaded,
    /// The entry at the generic samples.
    pub(super) generic: Setting,
    /// An absolute size below which values count as zero.
    pub(super) floor_abs: f64,
    /// The single conditions tried.
    pub(super) conditions: Vec<Condition>,
}

/// The findings and the summary's phrases, in the order they are reported.
#[derive(Default)]
pub(super) struct Notes {
    pub(super) findings: Vec<Finding>,
    pub(super) summary: Vec<String>,
}

/// The unconditioned fit, and the fits that are exact under a single
/// condition (tried only when the unconditioned one is not exact).
struct Fits {
    plain: Configured,
    exact_under: Vec<Configured>,
}

impl Differing<'_> {
    /// Steps (1)–(5) on an entry that differs; fills in its summary and
    /// findings.
    fn diagnose(&self, rng: &mut Sampler, report: &mut EntryReport, printed_sum: &[f64]) {
        let mut notes = Notes::default();
        // (1) Dimensions, term by term.
        let repairable = unit_step(self.space, report, &mut notes);
        // (2) Whole-entry factor.
        let whole = whole_factor(&self.generic, printed_sum);
        // (3) Fits: unconditioned, then under each single condition if needed.
        let fits = self.fits(rng, &repairable);
        let chosen = fits.chosen();
        if let Some(f) = whole {
            note_whole_factor(f, &mut notes);
        }
        self.note_fit(report, chosen, &mut notes);
        if whole.is_none() && chosen.fit.exact {
            note_term_faults(report, chosen, &mut notes.summary);
        }
        if !fits.plain.fit.exact && !fits.exact_under.is_empty() {
            self.note_exact_under(&fits.exact_under, &mut notes);
        }
        // (4) The missing term, (5) when the printed entry is right.
        residual::missing_and_right_when(self, rng, chosen, whole.is_some(), &mut notes);
        report.summary = notes.summary.join("; ");
        report.diagnosis = notes.findings;
    }

    /// Step (3): the unconditioned fit, then the fits under each single
    /// condition that are exact and explain something.
    fn fits(&self, rng: &mut Sampler, repairable: &[(usize, Vec<Mult>)]) -> Fits {
        let plain = fit_with_repairs(&self.generic, repairable, self.cfg.tol);
        let mut exact_under: Vec<Configured> = Vec::new();
        if !plain.fit.exact {
            for c in &self.conditions {
                let s = rng.samples(self.space, self.cfg.condition_samples, &[*c]);
                let st = Setting::new(&self.loaded, Some(*c), s, self.floor_abs);
                let f = fit_with_repairs(&st, repairable, self.cfg.tol);
                // A condition under which every printed term vanishes explains nothing.
                if f.fit.exact && f.fit.coefficients.iter().any(|c| c.is_some()) {
                    exact_under.push(f);
                }
            }
        }
        Fits { plain, exact_under }
    }

    /// The chosen fit as a finding, its coefficients and unit repairs on the
    /// terms, and a phrase for each repair.
    fn note_fit(&self, report: &mut EntryReport, chosen: &Configured, notes: &mut Notes) {
        let under = chosen.cond.map(|c| Cond::of(&c, self.space));
        notes.findings.push(Finding::Coefficients {
            under: under.clone(),
            coefficients: report
                .parts
                .iter()
                .zip(&chosen.fit.coefficients)
                .map(|(p, c)| (p.label.clone(), *c))
                .collect(),
            exact: chosen.fit.exact,
            separable: chosen.fit.separable,
            relative_residual: chosen.fit.relative_residual,
        });
        for (k, c) in chosen.fit.coefficients.iter().enumerate() {
            report.parts[k].coefficient = *c;
        }
        for (k, m) in &chosen.repairs {
            let coefficient = chosen.fit.coefficients[*k].unwrap_or(f64::NAN);
            report.parts[*k].repair = Some(m.text(self.space));
            notes.findings.push(Finding::Repair {
                under: under.clone(),
                part: report.parts[*k].label.clone(),
                multiplier: m.text(self.space),
                multiplier_latex: m.latex(self.space),
                coefficient,
            });
            notes.summary.push(repair_phrase(
                &report.parts[*k].label,
                coefficient,
                &m.text(self.space),
            ));
        }
    }

    /// The conditions under which the fit is exact, when it is not in general.
    fn note_exact_under(&self, exact_under: &[Configured], notes: &mut Notes) {
        let conds: Vec<Cond> = exact_under
            .iter()
            .filter_map(|c| c.cond.map(|c| Cond::of(&c, self.space)))
            .collect();
        notes.summary.push(format!(
            "(coefficients exact only when {})",
            cond_list(&conds[..conds.len().min(3)])
        ));
        notes
            .findings
            .push(Finding::ExactUnder { conditions: conds });
    }
}

impl Fits {
    /// The fit the diagnosis reports: the unconditioned one when it is
    /// exact, else the exact one under a condition that keeps the most
    /// terms with the fewest repairs (the first such), else the
    /// unconditioned one.
    fn chosen(&self) -> &Configured {
        if self.plain.fit.exact {
            return &self.plain;
        }
        let live = |c: &Configured| c.fit.coefficients.iter().filter(|x| x.is_some()).count();
        self.exact_under
            .iter()
            .enumerate()
            .max_by_key(|(i, c)| (live(c), Reverse(c.repairs.len()), Reverse(*i)))
            .map(|(_, c)| c)
            .unwrap_or(&self.plain)
    }
}

/// Step (1): a finding for every printed term whose dimension is not the
/// entry's, and the repair candidates for each such term.
fn unit_step(space: &Space, report: &EntryReport, notes: &mut Notes) -> Vec<(usize, Vec<Mult>)> {
    let mut repairable = Vec::new();
    for (k, p) in report.parts.iter().enumerate() {
        match (p.unit, report.unit) {
            (UnitReading::Dim(pu), UnitReading::Dim(eu)) if pu != eu => {
                notes.findings.push(Finding::UnitMismatch {
                    part: p.label.clone(),
                    part_unit: pu,
                    entry_unit: eu,
                });
                notes.summary.push(format!(
                    "unit error in term {} ({} for {})",
                    p.label,
                    pu.name(),
                    eu.name()
                ));
                repairable.push((k, Mult::candidates(space, eu.per(pu))));
            }
            (UnitReading::NotHomogeneous, _) => {
                notes.findings.push(Finding::NotHomogeneous {
                    part: p.label.clone(),
                });
                notes
                    .summary
                    .push(format!("term {} mixes dimensions", p.label));
            }
            _ => {}
        }
    }
    repairable
}

/// Step (2): the constant ratio derived / printed, when it is the same at
/// (at least half of) the samples where the printed entry is not negligible.
fn whole_factor(generic: &Setting, printed_sum: &[f64]) -> Option<f64> {
    let ratios: Vec<f64> = generic
        .derived
        .iter()
        .zip(printed_sum)
        .zip(&generic.scale)
        .filter(|((_, p), s)| p.abs() > 1e-6 * **s)
        .map(|((d, p), _)| d / p)
        .collect();
    if ratios.len() * 2 >= generic.samples.len()
        && ratios
            .iter()
            .all(|r| (r - ratios[0]).abs() <= 1e-9 * ratios[0].abs().max(1e-300))
    {
        Some(ratios[0])
    } else {
        None
    }
}

/// The whole-entry factor, first among the findings and the phrases.
fn note_whole_factor(factor: f64, notes: &mut Notes) {
    notes.findings.insert(0, Finding::WholeFactor { factor });
    notes.summary.insert(
        0,
        format!(
            "whole entry off by a factor {} (derived = {} × printed)",
            coefficient_text(factor),
            coefficient_text(factor)
        ),
    );
}

/// "term 3 should be multiplied by r_w" (with the fitted factor unless 1).
fn repair_phrase(label: &str, coefficient: f64, multiplier: &str) -> String {
    let factor = match simple_fraction(coefficient) {
        Some((1, 1)) => String::new(),
        _ => format!("{}·", coefficient_text(coefficient)),
    };
    format!("term {label} should be multiplied by {factor}{multiplier}")
}

/// A phrase for each unrepaired term whose exact coefficient is not 1: it
/// should not be there, has the wrong sign, or is off by a factor.
fn note_term_faults(report: &EntryReport, chosen: &Configured, summary: &mut Vec<String>) {
    for (k, c) in chosen.fit.coefficients.iter().enumerate() {
        if chosen.repairs.iter().any(|(r, _)| *r == k) {
            continue;
        }
        if let Some(c) = c {
            if !is_one(*c) {
                summary.push(term_fault(&report.parts[k].label, *c));
            }
        }
    }
}

/// How a term with the exact coefficient `c` ≠ 1 is wrong.
fn term_fault(label: &str, c: f64) -> String {
    match simple_fraction(c) {
        Some((0, _)) => format!("term {label} should not be there"),
        Some((-1, 1)) => format!("term {label} has the wrong sign"),
        _ => format!("term {label} ×{}", coefficient_text(c)),
    }
}
