//! The engine on synthetic cases, independent of the paper: each case plants
//! one kind of fault and checks that the engine names it.

use super::*;
use crate::sampling::{Kind, Quantity};
use crate::units::Dim;
use std::sync::Arc;

fn space() -> Space {
    let q = |name: &str, unit: &str, kind, positive| Quantity {
        name: name.into(),
        latex: name.into(),
        unit: Dim::parse(unit).unwrap(),
        kind,
        positive,
        default: 1.0,
    };
    Space {
        quantities: vec![
            q("a", "kg", Kind::Parameter, true),      // 0
            q("b", "kg", Kind::Parameter, true),      // 1
            q("j1", "kg*m^2", Kind::Parameter, true), // 2
            q("j2", "kg*m^2", Kind::Parameter, true), // 3
            q("r", "m", Kind::Parameter, true),       // 4
            q("force", "N", Kind::Parameter, false),  // 5
            q("t", "rad", Kind::Coordinate, false),   // 6
            q("x", "m", Kind::Coordinate, false),     // 7
            q("w", "rad/s", Kind::Velocity, false),   // 8
        ],
    }
}

fn ev(f: impl Fn(&[f64]) -> f64 + Send + Sync + 'static) -> Eval {
    Arc::new(f)
}

fn part(label: &str, f: impl Fn(&[f64]) -> f64 + Send + Sync + 'static) -> Part {
    Part {
        label: label.into(),
        latex: label.into(),
        eval: ev(f),
    }
}

fn entry(derived: Eval, parts: Vec<Part>) -> EntrySpec {
    EntrySpec {
        name: "e".into(),
        derived: Some(derived),
        printed: Some(parts),
        floor: None,
    }
}

fn run(e: &EntrySpec) -> EntryReport {
    audit_entry(&space(), e, &Config::default())
}

fn has(r: &EntryReport, kind: &str) -> bool {
    r.diagnosis.iter().any(|f| f.kind() == kind)
}

#[test]
fn agreement_is_recognised() {
    // a·x·w² (kg·m/s², N) printed in two pieces that add up.
    let r = run(&entry(
        ev(|v| v[0] * v[7] * v[8] * v[8] + v[5]),
        vec![
            part("1", |v| v[0] * v[7] * v[8] * v[8]),
            part("2", |v| v[5]),
        ],
    ));
    assert_eq!(r.verdict, Verdict::Agrees, "{}", r.summary);
    assert!(r.diagnosis.is_empty());
}

#[test]
fn factor_error_of_the_whole_entry() {
    // derived 2·a·r·cos t, printed a·r·cos t.
    let r = run(&entry(
        ev(|v| 2.0 * v[0] * v[4] * v[6].cos()),
        vec![part("1", |v| v[0] * v[4] * v[6].cos())],
    ));
    assert_eq!(r.verdict, Verdict::Differs);
    assert_eq!(r.diagnosis[0], Finding::WholeFactor { factor: 2.0 });
    assert!(r.summary.contains("factor 2"), "{}", r.summary);
}

#[test]
fn sign_error_of_one_term() {
    // derived a·r² + j1·sin t, printed a·r² − j1·sin t: term 2 has coefficient −1.
    let r = run(&entry(
        ev(|v| v[0] * v[4] * v[4] + v[2] * v[6].sin()),
        vec![
            part("1", |v| v[0] * v[4] * v[4]),
            part("2", |v| -v[2] * v[6].sin()),
        ],
    ));
    assert_eq!(r.verdict, Verdict::Differs);
    assert!(
        r.summary.contains("term 2 has the wrong sign"),
        "{}",
        r.summary
    );
    let c: Vec<_> = r
        .parts
        .iter()
        .map(|p| p.coefficient.map(coefficient_text))
        .collect();
    assert_eq!(c, vec![Some("1".into()), Some("-1".into())]);
    // The sign error is harmless where its term vanishes: t = 0.
    let right = r
        .diagnosis
        .iter()
        .find(|f| f.kind() == "right_when")
        .unwrap();
    match right {
        Finding::RightWhen {
            components,
            verified,
        } => {
            assert_eq!(components[0].0, "term 2");
            assert!(components[0].1.iter().any(|c| c.text == "t = 0"));
            assert!(verified.as_ref().unwrap().1);
        }
        _ => unreachable!(),
    }
}

#[test]
fn half_coefficient_names_the_faulty_term() {
    let r = run(&entry(
        ev(|v| v[0] * v[4] * v[4] / 2.0 + v[2]),
        vec![part("1a", |v| v[0] * v[4] * v[4]), part("1b", |v| v[2])],
    ));
    assert!(r.summary.contains("term 1a ×1/2"), "{}", r.summary);
    assert!(!r.summary.contains("1b"), "{}", r.summary);
}

#[test]
fn missing_term_and_what_it_depends_on() {
    // derived a·r² + b·r²·w² ... printed only a·r²; residual ∝ b, r², w².
    let r = run(&entry(
        ev(|v| v[0] * v[4] * v[4] + v[1] * v[4] * v[4] * v[8] * v[8]),
        vec![part("1", |v| v[0] * v[4] * v[4])],
    ));
    assert_eq!(r.verdict, Verdict::Differs);
    let m = r
        .diagnosis
        .iter()
        .find(|f| f.kind() == "missing_term")
        .expect("missing term");
    match m {
        Finding::MissingTerm {
            depends_on,
            unit,
            vanishes_when,
            ..
        } => {
            let d: Vec<String> = depends_on.iter().map(|d| d.text()).collect();
            assert_eq!(d, vec!["b (degree 1)", "r (degree 2)", "w (degree 2)"]);
            assert_eq!(*unit, UnitReading::Dim(Dim::new(1, 2, -2)));
            assert!(vanishes_when.iter().any(|c| c.text == "w = 0"));
        }
        _ => unreachable!(),
    }
}

#[test]
fn unit_error_is_flagged_and_repaired() {
    // derived −2·force (N); printed −2·force/r (N/m): off by a metre, repaired by × r.
    let r = run(&entry(
        ev(|v| v[0] * v[7] * v[8] * v[8] - 2.0 * v[5]),
        vec![
            part("1", |v| v[0] * v[7] * v[8] * v[8]),
            part("2", |v| -2.0 * v[5] / v[4]),
        ],
    ));
    assert_eq!(r.verdict, Verdict::Differs);
    assert!(r.diagnosis.iter().any(|f| matches!(f,
        Finding::UnitMismatch { part, part_unit, entry_unit }
            if part == "2" && *part_unit == Dim::new(1, 0, -2) && *entry_unit == Dim::new(1, 1, -2))));
    let rep = r
        .diagnosis
        .iter()
        .find(|f| f.kind() == "unit_repair")
        .expect("repair");
    match rep {
        Finding::Repair {
            part,
            multiplier,
            coefficient,
            ..
        } => {
            assert_eq!(part, "2");
            assert_eq!(multiplier, "r");
            assert_eq!(coefficient_text(*coefficient), "1");
        }
        _ => unreachable!(),
    }
    assert!(!has(&r, "missing_term"), "{:?}", r.diagnosis);
}

#[test]
fn condition_dependent_agreement() {
    // derived a·r² + (j1 − j2)·w²: printed a·r² is right exactly when j1 = j2 (or w = 0).
    let r = run(&entry(
        ev(|v| v[0] * v[4] * v[4] + (v[2] - v[3]) * v[8] * v[8]),
        vec![part("1", |v| v[0] * v[4] * v[4])],
    ));
    assert_eq!(r.verdict, Verdict::Differs);
    let m = r
        .diagnosis
        .iter()
        .find(|f| f.kind() == "missing_term")
        .unwrap();
    match m {
        Finding::MissingTerm { vanishes_when, .. } => {
            let t: Vec<&str> = vanishes_when.iter().map(|c| c.text.as_str()).collect();
            assert_eq!(t, vec!["w = 0", "j1 = j2"]);
        }
        _ => unreachable!(),
    }
    match r
        .diagnosis
        .iter()
        .find(|f| f.kind() == "right_when")
        .unwrap()
    {
        Finding::RightWhen { verified, .. } => assert!(verified.as_ref().unwrap().1),
        _ => unreachable!(),
    }
}

#[test]
fn coefficients_exact_only_under_a_condition() {
    // derived ½·a·r² + j1·cos²t + j2·sin²t; printed a·r² + j1: exact under j1 = j2 with ½ and 1.
    let r = run(&entry(
        ev(|v| 0.5 * v[0] * v[4] * v[4] + v[2] * v[6].cos().powi(2) + v[3] * v[6].sin().powi(2)),
        vec![part("1", |v| v[0] * v[4] * v[4]), part("2", |v| v[2])],
    ));
    let ex = r
        .diagnosis
        .iter()
        .find(|f| f.kind() == "exact_under")
        .expect("exact_under");
    match ex {
        Finding::ExactUnder { conditions } => {
            assert!(
                conditions.iter().any(|c| c.text == "j1 = j2"),
                "{conditions:?}"
            );
        }
        _ => unreachable!(),
    }
    assert_eq!(
        r.parts[0].coefficient.map(coefficient_text),
        Some("1/2".into())
    );
    assert!(r.summary.contains("term 1 ×1/2"), "{}", r.summary);
    assert!(has(&r, "missing_term"));
}

#[test]
fn not_homogeneous_term_is_flagged() {
    let r = run(&entry(
        ev(|v| v[0] + v[1]),
        vec![part("1", |v| v[0] + v[4])],
    ));
    assert!(has(&r, "not_homogeneous"), "{:?}", r.diagnosis);
}

#[test]
fn missing_and_extra_entries() {
    let s = space();
    let missing = EntrySpec {
        name: "se4".into(),
        derived: Some(ev(|_| 0.0)),
        printed: None,
        floor: None,
    };
    let r = audit_entry(&s, &missing, &Config::default());
    assert_eq!(r.verdict, Verdict::Missing);
    assert!(r.summary.contains("identically zero"));
    let extra = EntrySpec {
        name: "x".into(),
        derived: None,
        printed: Some(vec![part("1", |v| v[0])]),
        floor: None,
    };
    assert_eq!(
        audit_entry(&s, &extra, &Config::default()).verdict,
        Verdict::Extra
    );
}

#[test]
fn printed_zero_against_a_derived_term() {
    // Printed 0 (no terms), derived −(x + w·r): a missing term, affine in x.
    let r = run(&entry(ev(|v| -(v[7] + v[8] * v[4])), vec![]));
    assert_eq!(r.verdict, Verdict::Differs);
    match r
        .diagnosis
        .iter()
        .find(|f| f.kind() == "missing_term")
        .unwrap()
    {
        Finding::MissingTerm { depends_on, .. } => {
            assert!(
                depends_on.iter().any(|d| d.text() == "x (affine)"),
                "{depends_on:?}"
            );
        }
        _ => unreachable!(),
    }
}
