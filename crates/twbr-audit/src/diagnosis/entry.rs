//! Auditing one entry: comparison, dimensions, fits, conditions, the
//! missing term and when the printed entry is right (see the module docs of
//! [`crate::diagnosis`] for the steps).

use super::finding::{cond_list, Cond, Finding};
use super::fit::{coefficient_text, is_one, simple_fraction};
use super::fitting::{agree_rel, fit_with_repairs, Configured, Loaded, Mult, Setting};
use super::probe::{self, Eval, UnitReading};
use super::{Config, EntryReport, EntrySpec, Part, PartReport, Verdict};
use crate::sampling::{Condition, Sampler, Space};
use std::sync::Arc;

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

/// Step (1): a finding for every printed term whose dimension is not the
/// entry's, and the repair candidates for each such term.
fn unit_step(
    space: &Space,
    report: &EntryReport,
    findings: &mut Vec<Finding>,
    summary: &mut Vec<String>,
) -> Vec<(usize, Vec<Mult>)> {
    let mut repairable = Vec::new();
    for (k, p) in report.parts.iter().enumerate() {
        match (p.unit, report.unit) {
            (UnitReading::Dim(pu), UnitReading::Dim(eu)) if pu != eu => {
                findings.push(Finding::UnitMismatch {
                    part: p.label.clone(),
                    part_unit: pu,
                    entry_unit: eu,
                });
                summary.push(format!(
                    "unit error in term {} ({} for {})",
                    p.label,
                    pu.name(),
                    eu.name()
                ));
                repairable.push((k, Mult::candidates(space, eu.per(pu))));
            }
            (UnitReading::NotHomogeneous, _) => {
                findings.push(Finding::NotHomogeneous {
                    part: p.label.clone(),
                });
                summary.push(format!("term {} mixes dimensions", p.label));
            }
            _ => {}
        }
    }
    repairable
}

/// Audits one entry.
pub fn audit_entry(space: &Space, spec: &EntrySpec, cfg: &Config) -> EntryReport {
    let mut rng = Sampler::for_label(cfg.seed, &spec.name);
    let samples = rng.samples(space, cfg.samples, &[]);
    let unit_probe_owned: Vec<Vec<f64>> = samples.iter().take(12).cloned().collect();
    let unit_probe = &unit_probe_owned[..];
    let mut report = EntryReport {
        name: spec.name.clone(),
        verdict: Verdict::Agrees,
        summary: String::new(),
        samples: samples.len(),
        max_relative_deviation: None,
        unit: UnitReading::Zero,
        parts: Vec::new(),
        diagnosis: Vec::new(),
    };
    let parts_report = |parts: &[Part]| -> Vec<PartReport> {
        parts
            .iter()
            .map(|p| PartReport {
                label: p.label.clone(),
                latex: p.latex.clone(),
                unit: probe::unit_of(space, &p.eval, unit_probe),
                coefficient: None,
                repair: None,
            })
            .collect()
    };
    let (derived, parts) = match (&spec.derived, &spec.printed) {
        (None, printed) => {
            report.verdict = Verdict::Extra;
            report.parts = parts_report(printed.as_deref().unwrap_or(&[]));
            report.diagnosis.push(Finding::NotDerived);
            report.summary = Finding::NotDerived.text();
            return report;
        }
        (Some(d), None) => {
            report.verdict = Verdict::Missing;
            report.unit = probe::unit_of(space, d, unit_probe);
            let f = not_printed(space, spec, d, &samples, report.unit, cfg.tol);
            report.summary = f.text();
            report.diagnosis.push(f);
            return report;
        }
        (Some(d), Some(p)) => (d.clone(), p.clone()),
    };
    let loaded = Loaded {
        derived: derived.clone(),
        parts: parts.clone(),
        floor: spec.floor.clone(),
    };
    report.parts = parts_report(&parts);
    report.unit = probe::unit_of(space, &derived, unit_probe);
    let generic = Setting::new(&loaded, None, samples, 0.0);
    // A hundred-thousandth of the entry's typical size counts as zero.
    let floor_abs = 1e-5 * generic.scale.iter().cloned().fold(0.0, f64::max);
    let printed_sum: Vec<f64> = (0..generic.samples.len())
        .map(|s| generic.columns.iter().map(|c| c[s]).sum())
        .collect();
    let dev = agree_rel(&generic.derived, &printed_sum, &generic.scale);
    report.max_relative_deviation = Some(dev);
    if dev <= cfg.tol {
        report.verdict = Verdict::Agrees;
        report.summary = format!(
            "agrees at {} random states and parameter sets",
            generic.samples.len()
        );
        return report;
    }
    report.verdict = Verdict::Differs;
    let mut findings = Vec::new();
    let mut summary: Vec<String> = Vec::new();

    // (1) Dimensions, term by term.
    let repairable = unit_step(space, &report, &mut findings, &mut summary);

    // (2) Whole-entry factor.
    let ratios: Vec<f64> = generic
        .derived
        .iter()
        .zip(&printed_sum)
        .zip(&generic.scale)
        .filter(|((_, p), s)| p.abs() > 1e-6 * **s)
        .map(|((d, p), _)| d / p)
        .collect();
    let whole = if ratios.len() * 2 >= generic.samples.len()
        && ratios
            .iter()
            .all(|r| (r - ratios[0]).abs() <= 1e-9 * ratios[0].abs().max(1e-300))
    {
        Some(ratios[0])
    } else {
        None
    };

    // (3) Fits: unconditioned, then under each single condition if needed.
    let plain = fit_with_repairs(&generic, &repairable, cfg.tol);
    let conditions = space.conditions();
    let mut exact_conds: Vec<Configured> = Vec::new();
    if !plain.fit.exact {
        for c in &conditions {
            let s = rng.samples(space, cfg.condition_samples, &[*c]);
            let st = Setting::new(&loaded, Some(*c), s, floor_abs);
            let f = fit_with_repairs(&st, &repairable, cfg.tol);
            // A condition under which every printed term vanishes explains nothing.
            if f.fit.exact && f.fit.coefficients.iter().any(|c| c.is_some()) {
                exact_conds.push(f);
            }
        }
    }
    let live = |c: &Configured| c.fit.coefficients.iter().filter(|x| x.is_some()).count();
    let chosen: &Configured = if plain.fit.exact {
        &plain
    } else {
        exact_conds
            .iter()
            .enumerate()
            .max_by_key(|(i, c)| {
                (
                    live(c),
                    std::cmp::Reverse(c.repairs.len()),
                    std::cmp::Reverse(*i),
                )
            })
            .map(|(_, c)| c)
            .unwrap_or(&plain)
    };
    let under = chosen.cond.map(|c| Cond::of(&c, space));
    if let Some(f) = whole {
        findings.insert(0, Finding::WholeFactor { factor: f });
        summary.insert(
            0,
            format!(
                "whole entry off by a factor {} (derived = {} × printed)",
                coefficient_text(f),
                coefficient_text(f)
            ),
        );
    }
    findings.push(Finding::Coefficients {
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
        report.parts[*k].repair = Some(m.text(space));
        findings.push(Finding::Repair {
            under: under.clone(),
            part: report.parts[*k].label.clone(),
            multiplier: m.text(space),
            multiplier_latex: m.latex(space),
            coefficient,
        });
        let factor = match simple_fraction(coefficient) {
            Some((1, 1)) => String::new(),
            _ => format!("{}·", coefficient_text(coefficient)),
        };
        summary.push(format!(
            "term {} should be multiplied by {factor}{}",
            report.parts[*k].label,
            m.text(space)
        ));
    }
    if whole.is_none() && chosen.fit.exact {
        for (k, c) in chosen.fit.coefficients.iter().enumerate() {
            if chosen.repairs.iter().any(|(r, _)| *r == k) {
                continue;
            }
            if let Some(c) = c {
                if !is_one(*c) {
                    summary.push(match simple_fraction(*c) {
                        Some((0, _)) => {
                            format!("term {} should not be there", report.parts[k].label)
                        }
                        Some((-1, 1)) => {
                            format!("term {} has the wrong sign", report.parts[k].label)
                        }
                        _ => format!("term {} ×{}", report.parts[k].label, coefficient_text(*c)),
                    });
                }
            }
        }
    }
    if !plain.fit.exact && !exact_conds.is_empty() {
        let conds: Vec<Cond> = exact_conds
            .iter()
            .filter_map(|c| c.cond.map(|c| Cond::of(&c, space)))
            .collect();
        summary.push(format!(
            "(coefficients exact only when {})",
            cond_list(&conds[..conds.len().min(3)])
        ));
        findings.push(Finding::ExactUnder { conditions: conds });
    }

    // (4) The residual no printed term explains, at generic samples, with the
    // chosen coefficients (read as simple fractions where they are one).
    let coeffs: Vec<f64> = chosen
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
        .collect();
    let repairs = chosen.repairs.clone();
    let fitted: Eval = {
        let parts = parts.clone();
        let coeffs = coeffs.clone();
        Arc::new(move |v: &[f64]| {
            parts
                .iter()
                .enumerate()
                .map(|(k, p)| {
                    let m = repairs
                        .iter()
                        .find(|(r, _)| *r == k)
                        .map(|(_, m)| m.eval(v))
                        .unwrap_or(1.0);
                    coeffs[k] * m * (p.eval)(v)
                })
                .sum()
        })
    };
    let residual: Eval = {
        let (d, f) = (derived.clone(), fitted.clone());
        Arc::new(move |v: &[f64]| d(v) - f(v))
    };
    let cond_samples: Vec<(Condition, Vec<Vec<f64>>)> = conditions
        .iter()
        .map(|c| (*c, rng.samples(space, cfg.condition_samples, &[*c])))
        .collect();
    let scale_of = |v: &[f64]| -> f64 {
        let sum: f64 = parts.iter().map(|p| (p.eval)(v).abs()).sum();
        let floor = spec.floor.as_ref().map(|f| f(v).abs()).unwrap_or(0.0);
        derived(v).abs().max(sum).max(floor).max(floor_abs)
    };
    let vanishing = |f: &Eval| -> Vec<Condition> {
        cond_samples
            .iter()
            .filter(|(_, s)| {
                let sc: Vec<f64> = s.iter().map(|v| scale_of(v)).collect();
                probe::vanishes(f, s, &sc, 1e-8)
            })
            .map(|(c, _)| *c)
            .collect()
    };
    let generic_res_rel = generic
        .samples
        .iter()
        .zip(&generic.scale)
        .map(|(v, s)| residual(v).abs() / s.max(1e-300))
        .fold(0.0, f64::max);
    let mut components: Vec<(String, Eval)> = Vec::new();
    if generic_res_rel > 1e-8 {
        let van = vanishing(&residual);
        let deps = probe::dependence(space, &residual, &generic.samples, &generic.scale);
        let unit = probe::unit_of(space, &residual, unit_probe);
        let names: Vec<String> = deps.iter().map(|d| d.name.clone()).collect();
        summary.push(format!(
            "a term the appendix lacks{}",
            if names.is_empty() {
                String::new()
            } else {
                format!(" (depends on {})", names.join(", "))
            }
        ));
        findings.push(Finding::MissingTerm {
            relative_size: generic_res_rel,
            depends_on: deps,
            unit,
            vanishes_when: van.iter().map(|c| Cond::of(c, space)).collect(),
        });
        components.push(("the missing term".into(), residual.clone()));
    }

    // (5) When the printed entry is right as printed.
    if whole.is_some() {
        let p: Eval = {
            let parts = parts.clone();
            Arc::new(move |v: &[f64]| parts.iter().map(|p| (p.eval)(v)).sum())
        };
        components.insert(0, ("the whole entry".into(), p));
    } else {
        for (k, p) in parts.iter().enumerate() {
            let c = coeffs[k];
            let m = chosen
                .repairs
                .iter()
                .find(|(r, _)| *r == k)
                .map(|(_, m)| *m);
            if m.is_none() && is_one(c) {
                continue;
            }
            let e = p.eval.clone();
            let comp: Eval = Arc::new(move |v: &[f64]| {
                let mult = m.map(|m| m.eval(v)).unwrap_or(1.0);
                (c * mult - 1.0) * e(v)
            });
            components.push((format!("term {}", p.label), comp));
        }
    }
    if !components.is_empty() {
        let found: Vec<(String, Vec<Condition>)> = components
            .iter()
            .map(|(what, f)| (what.clone(), vanishing(f)))
            .collect();
        let verified = if found.iter().all(|(_, cs)| !cs.is_empty()) {
            let mut pick: Vec<Condition> = found.iter().map(|(_, cs)| cs[0]).collect();
            pick.sort();
            pick.dedup();
            let s = rng.samples(space, cfg.condition_samples, &pick);
            let st = Setting::new(&loaded, None, s, floor_abs);
            let sum: Vec<f64> = (0..st.samples.len())
                .map(|s| st.columns.iter().map(|c| c[s]).sum())
                .collect();
            let ok = agree_rel(&st.derived, &sum, &st.scale) <= cfg.tol * 10.0;
            Some((pick.iter().map(|c| Cond::of(c, space)).collect(), ok))
        } else {
            None
        };
        findings.push(Finding::RightWhen {
            components: found
                .into_iter()
                .map(|(w, cs)| (w, cs.iter().map(|c| Cond::of(c, space)).collect()))
                .collect(),
            verified,
        });
    }
    report.summary = summary.join("; ");
    report.diagnosis = findings;
    report
}
