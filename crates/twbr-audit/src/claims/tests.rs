//! Reading claims files: the format, and one clear line for every mistake.

use super::*;

const HEAD: &str = "model = \"rigid_twbr\"\ntitle = \"t\"\n[symbols]\nM_b = \"m_b\"\nH_b = \"h_b\"\ntheta = \"theta_b\"\n";

fn parse(body: &str) -> Result<Claims, ClaimsError> {
    Claims::parse("c.toml", &format!("{HEAD}{body}"), None)
}

fn err(body: &str) -> String {
    parse(body).unwrap_err().to_string()
}

#[test]
fn entries_split_into_top_level_terms() {
    let c =
        parse("[entries]\nm13 = \"M_b*H_b/2*cos(theta) - (M_b + H_b)\"\nm12 = \"0\"\n").unwrap();
    let m13 = c.entry("m13").unwrap();
    assert_eq!(m13.terms.len(), 2);
    assert_eq!(m13.terms[1].label, "2");
    assert_eq!(m13.terms[1].latex, "-\\left(M_{b} + H_{b}\\right)");
    assert_eq!(c.entry("m12").unwrap().terms.len(), 0, "0 has no terms");
    assert_eq!(c.entries[0].name, "m12", "entries in the model's order");
    // The value is the sum of the terms, at a sample [q (6), q̇r (3), u (2), p (13)].
    let mut v = vec![0.0; 24];
    v[3] = 0.0; // theta_b
    v[11] = 2.0; // m_b
    v[13] = 0.5; // h_b
    assert_eq!(m13.value(&v), 2.0 * 0.5 / 2.0 - 2.5);
}

#[test]
fn labelled_terms_tables_and_model_names() {
    let c = parse(
        "[equations]\nm = \"(26)\"\n[entries]\nm33 = [{ label = \"1a\", expr = \"M_b*H_b^2/4\", latex = \"X\" }, \"j_byy\"]\n\
         [entries.f3]\nexpr = \"g*H_b*M_b/2*sin(theta)\"\nequation = \"(29)\"\nlatex = \"L\"\n",
    )
    .unwrap();
    let m33 = c.entry("m33").unwrap();
    assert_eq!(
        m33.terms
            .iter()
            .map(|t| t.label.as_str())
            .collect::<Vec<_>>(),
        ["1a", "2"]
    );
    assert_eq!(m33.terms[0].latex, "X");
    assert_eq!(c.equation_of("m33"), Some("(26)"));
    assert_eq!(c.equation_of("f3"), Some("(29)"));
    assert_eq!(c.equation_of("f1"), None);
    assert_eq!(c.entry("f3").unwrap().latex, "L");
}

#[test]
fn syntax_errors_name_file_entry_and_column() {
    assert_eq!(
        err("[entries]\nm33 = \"M_b*H_b^2/4 + * J_byy\"\n"),
        "c.toml: m33: expected an operand, found '*' at column 15"
    );
    assert_eq!(
        err("[entries]\nm33 = \"M_b*H_b^2/4 + J_byy +\"\n"),
        "c.toml: m33: expected an operand at column 22"
    );
    assert_eq!(
        err("[entries]\nm13 = \"(M_b*H_b/2*cos(theta)\"\n"),
        "c.toml: m13: unclosed '(': it is never closed at column 1"
    );
    assert_eq!(
        err("[entries]\nm13 = \"M_b*H_b)\"\n"),
        "c.toml: m13: unmatched ')' at column 8"
    );
    assert_eq!(
        err("[entries]\nm13 = [{ label = \"2b\", expr = \"M_b H_b\" }]\n"),
        "c.toml: m13 term 2b: expected an operator, found 'H_b' (there is no implicit multiplication: write a*b) at column 5"
    );
}

#[test]
fn unknown_symbols_and_bad_mappings() {
    assert_eq!(
        err("[entries]\nm33 = \"M_b*H_b^2/4 + J_b1y\"\n"),
        "c.toml: m33: unknown symbol 'J_b1y' at column 15 (not in [symbols] and not a name of model rigid_twbr)"
    );
    let e = Claims::parse(
        "c.toml",
        "model = \"rigid_twbr\"\ntitle = \"t\"\n[symbols]\nM = \"m_b1\"\n",
        None,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("c.toml: [symbols] M = \"m_b1\": model rigid_twbr has no quantity 'm_b1'; its names: x, y, alpha, theta_b, phi_l, phi_r, r0_dot,"),
        "{e}"
    );
    assert!(e.ends_with("j_wzz"), "{e}");
    let e = Claims::parse(
        "c.toml",
        "model = \"rigid_twbr\"\ntitle = \"t\"\n[symbols]\nsin = \"m_b\"\n",
        None,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("[symbols] sin: not a usable symbol"), "{e}");
}

#[test]
fn entries_the_model_does_not_have() {
    assert_eq!(
        err("[entries]\nm99 = \"1\"\n"),
        "c.toml: [entries] m99: model rigid_twbr has no entry m99; model rigid_twbr has m11…m33 (i ≤ j), f1…f3 and se1…se3, one per quasi-velocity"
    );
    assert!(err("[entries]\nf4 = \"1\"\n").contains("has no entry f4"));
    assert!(err("[entries]\nm21 = \"1\"\n").contains("write m12 (i ≤ j)"));
    assert!(err("[entries]\nq1 = \"1\"\n").contains("[entries] q1: not an entry name"));
    assert!(err("[entries]\nf01 = \"1\"\n").contains("write it as f1"));
}

#[test]
fn not_toml_and_wrong_shapes() {
    let e = Claims::parse("c.toml", "model = \"rigid_twbr\"\ntitle = \n", None)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("c.toml: not a valid claims file (TOML): "),
        "{e}"
    );
    assert!(e.contains("at line 2, column"), "{e}");
    assert!(!e.contains('\n'), "one line: {e}");
    let e = Claims::parse("c.toml", "title = \"t\"\n", None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing field `model`"), "{e}");
    let e = Claims::parse("c.toml", "model = \"segway\"\ntitle = \"t\"\n", None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown model; known models: ")
            && e.contains("flexible_twbr, ")
            && e.contains("rigid_twbr"),
        "{e}"
    );
    assert!(err("[entries]\nm11 = 3\n").contains("expected an expression"));
    assert!(err("[entries]\nm11 = { expr = \"1\", note = \"x\" }\n").contains("unknown key 'note'"));
    assert!(
        err("[entries]\nm11 = [{ expr = \"1\" }, { label = \"1\", expr = \"2\" }]\n")
            .contains("label '1' is empty or used twice")
    );
    let top = |line: &str| {
        Claims::parse(
            "c.toml",
            &format!("model = \"rigid_twbr\"\ntitle = \"t\"\n{line}\n"),
            None,
        )
        .unwrap_err()
        .to_string()
    };
    assert!(top("checks = [\"everything\"]").contains("unknown check suite 'everything'"));
    assert!(
        top("checks = [\"paper-section3\"]").contains("about model flexible_twbr, not rigid_twbr")
    );
    assert!(top("colour = 1").contains("unknown field `colour`"));
    assert!(err("[S]\ns99 = \"1\"\n").contains("[S] s99: S is 3×6"));
    let e = Claims::parse("c.toml", HEAD, Some("flexible_twbr"))
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "c.toml: the claims are about model rigid_twbr, but --model is flexible_twbr (give --model rigid_twbr)"
    );
}

#[test]
fn evaluation_gives_nones_where_not_claimed() {
    let c = parse("[entries]\nm11 = \"M_b\"\nse2 = \"2*tau_l - tau_r\"\n").unwrap();
    let mut p = c.model.info().default_params();
    p[0] = 3.0;
    let e = c.evaluate(&[0.0; 6], &[0.0; 3], &p).unwrap();
    assert_eq!(e.m[0][0], Some(3.0));
    assert_eq!(e.m[0][1], None);
    assert_eq!(e.f, vec![None; 3]);
    assert_eq!(e.se, vec![None, Some(vec![2.0, -1.0])]);
    assert!(c.evaluate(&[0.0; 5], &[0.0; 3], &p).is_err());
    assert!(c.s_matrix(&[0.0; 6], &p).unwrap().is_none());
}

#[test]
fn pi_is_a_constant_unless_mapped() {
    let c = parse("[entries]\nm11 = \"pi\"\n").unwrap();
    let v = vec![0.0; 24];
    assert_eq!(c.entry("m11").unwrap().value(&v), std::f64::consts::PI);
}

#[test]
fn check_suites_come_from_the_registry_and_check_their_own_requirements() {
    assert_eq!(crate::checks::known(), "paper-section3");
    let paper = crate::paper::APPENDIX_TOML;
    let c = Claims::parse("a.toml", paper, None).unwrap();
    let names: Vec<&str> = c.checks.iter().map(|s| s.name).collect();
    assert_eq!(names, ["paper-section3"]);
    // The paper's suite needs S (20): the appendix without its [S] table is refused.
    let (head, rest) = paper.split_once("\n[S]\n").unwrap();
    let tail = &rest[rest.find("[[readings]]").unwrap()..];
    let e = Claims::parse("a.toml", &format!("{head}\n{tail}"), None)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "a.toml: checks: paper-section3 needs S (20) as printed, in a [S] table"
    );
}

#[test]
fn a_100000_term_sum_parses_and_evaluates() {
    let sum = vec!["M_b/100000"; 100_000].join(" + ");
    let c = parse(&format!("[entries]\nm11 = \"{sum}\"\n")).unwrap();
    let m11 = c.entry("m11").unwrap();
    assert_eq!(m11.terms.len(), 100_000);
    let mut p = c.model.info().default_params();
    p[0] = 3.0;
    let e = c.evaluate(&[0.0; 6], &[0.0; 3], &p).unwrap();
    assert!((e.m[0][0].unwrap() - 3.0).abs() < 1e-9);
    // One term that is itself a 100 000-operand product and sum.
    let one = format!("({})*M_b", vec!["M_b/M_b"; 100_000].join(" * "));
    let c = parse(&format!("[entries]\nm11 = \"{one}\"\n")).unwrap();
    let e = c.evaluate(&[0.0; 6], &[0.0; 3], &p).unwrap();
    assert_eq!(e.m[0][0], Some(3.0));
}
