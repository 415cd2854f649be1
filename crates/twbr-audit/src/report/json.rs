//! The JSON report: `{"entries": [{"name", "verdict", "summary",
//! "diagnosis": [{"kind", "text", …}]}], "checks": [{"name", "verdict",
//! "summary"}]}`.

use crate::diagnosis::{Cond, Finding, UnitReading};
use crate::Audit;
use serde_json::{json, Map, Value};

/// Conditions as an array of their texts.
fn conds(cs: &[Cond]) -> Value {
    Value::Array(cs.iter().map(|c| Value::String(c.text.clone())).collect())
}

/// A dimension as its text.
fn unit(u: &UnitReading) -> Value {
    Value::String(u.text())
}

/// The data of a finding, besides its kind and text.
fn data(f: &Finding) -> Map<String, Value> {
    let v = match f {
        Finding::WholeFactor { factor } => json!({ "factor": factor }),
        Finding::Coefficients {
            under,
            coefficients,
            exact,
            ..
        } => json!({
            "under": under.as_ref().map(|c| c.text.clone()),
            "exact": exact,
            "coefficients": coefficients.iter().map(|(l, c)| json!({"term": l, "coefficient": c})).collect::<Vec<_>>(),
        }),
        Finding::Repair {
            under,
            part,
            multiplier,
            coefficient,
            ..
        } => json!({
            "under": under.as_ref().map(|c| c.text.clone()),
            "term": part,
            "multiplier": multiplier,
            "coefficient": coefficient,
        }),
        Finding::ExactUnder { conditions } => json!({ "conditions": conds(conditions) }),
        Finding::MissingTerm {
            depends_on,
            unit: u,
            vanishes_when,
            ..
        } => json!({
            "depends_on": depends_on.iter().map(|d| d.name.clone()).collect::<Vec<_>>(),
            "unit": unit(u),
            "vanishes_when": conds(vanishes_when),
        }),
        Finding::UnitMismatch {
            part,
            part_unit,
            entry_unit,
        } => json!({
            "term": part,
            "term_unit": part_unit.name(),
            "entry_unit": entry_unit.name(),
        }),
        Finding::NotHomogeneous { part } => json!({ "term": part }),
        Finding::RightWhen {
            components,
            verified,
        } => json!({
            "faults": components.iter().map(|(w, cs)| json!({"fault": w, "harmless_when": conds(cs)})).collect::<Vec<_>>(),
            "verified_when": verified.as_ref().map(|(cs, ok)| json!({"conditions": conds(cs), "agrees": ok})),
        }),
        Finding::NotPrinted {
            derived_zero,
            depends_on,
            unit: u,
        } => json!({
            "derived_zero": derived_zero,
            "depends_on": depends_on.iter().map(|d| d.name.clone()).collect::<Vec<_>>(),
            "unit": unit(u),
        }),
        Finding::NotDerived => json!({}),
    };
    match v {
        Value::Object(m) => m,
        _ => Map::new(),
    }
}

/// The report as a JSON value.
pub fn to_value(audit: &Audit) -> Value {
    let entries: Vec<Value> = audit
        .entries
        .iter()
        .map(|e| {
            let diagnosis: Vec<Value> = e
                .diagnosis
                .iter()
                .map(|f| {
                    let mut m = Map::new();
                    m.insert("kind".into(), Value::String(f.kind().into()));
                    m.insert("text".into(), Value::String(f.text()));
                    m.extend(data(f));
                    Value::Object(m)
                })
                .collect();
            json!({
                "name": e.name,
                "verdict": e.verdict.as_str(),
                "summary": e.summary,
                "diagnosis": diagnosis,
            })
        })
        .collect();
    let checks: Vec<Value> = audit
        .checks
        .iter()
        .map(|c| json!({"name": c.name, "verdict": c.verdict.as_str(), "summary": c.summary}))
        .collect();
    json!({ "entries": entries, "checks": checks })
}

/// The report as pretty-printed JSON, with a final newline.
pub fn render(audit: &Audit) -> String {
    let mut s = serde_json::to_string_pretty(&to_value(audit)).expect("JSON of plain values");
    s.push('\n');
    s
}
