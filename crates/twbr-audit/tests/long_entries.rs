//! Long entries: an N-segment model's entries are sums of hundreds of terms. A sum or a
//! product of any length is not nesting and is audited end to end; nesting (here 10 000
//! parentheses) is still refused, with its own message naming the file and the entry.

use std::sync::Arc;
use twbr_audit::claims::Claims;
use twbr_audit::diagnosis::Verdict;

/// The example claims file for rigid_twbr with its m11 line replaced by `m11`.
fn example_with_m11(m11: &str) -> String {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text = std::fs::read_to_string(root.join("docs/claims/rigid_twbr.toml")).unwrap();
    let line = "m11 = \"M_b + 2*M_w + 2*J_wyy/R_w^2\"";
    assert!(text.contains(line), "the example's m11 changed");
    text.replace(line, &format!("m11 = \"{m11}\""))
}

#[test]
fn a_flat_sum_of_250_terms_is_audited() {
    let sum = vec!["M_b/250"; 250].join(" + ");
    let text = example_with_m11(&format!("{sum} + 2*M_w + 2*J_wyy/R_w^2"));
    let claims = Claims::parse("long.toml", &text, None).unwrap();
    let entry = claims.entry("m11").unwrap();
    assert_eq!(entry.terms.len(), 252);
    assert!(entry
        .latex
        .starts_with("\\frac{M_{b}}{250} + \\frac{M_{b}}{250} + "));
    let audit = twbr_audit::run_claims(Arc::new(claims), &Default::default());
    let m11 = audit.entries.iter().find(|e| e.name == "m11").unwrap();
    assert_eq!(m11.verdict, Verdict::Agrees, "{}", m11.summary);
    twbr_audit::report::markdown::render(&audit);
    twbr_audit::report::latex::render(&audit);
    twbr_audit::report::json::render(&audit);
}

#[test]
fn a_long_product_in_one_term_is_audited() {
    let one = vec!["(M_b/M_b)"; 500].join("*");
    let text = example_with_m11(&format!("{one}*M_b + 2*M_w + 2*J_wyy/R_w^2"));
    let claims = Claims::parse("long.toml", &text, None).unwrap();
    let audit = twbr_audit::run_claims(Arc::new(claims), &Default::default());
    let m11 = audit.entries.iter().find(|e| e.name == "m11").unwrap();
    assert_eq!(m11.verdict, Verdict::Agrees, "{}", m11.summary);
}

#[test]
fn ten_thousand_parentheses_are_refused_with_a_clear_message() {
    let deep = format!("{}M_b{}", "(".repeat(10_000), ")".repeat(10_000));
    let err = Claims::parse("deep.toml", &example_with_m11(&deep), None)
        .unwrap_err()
        .to_string();
    assert_eq!(
        err,
        "deep.toml: m11: expression nested too deeply (more than 200 levels of parentheses, signs, powers or function calls) at column 201"
    );
}
