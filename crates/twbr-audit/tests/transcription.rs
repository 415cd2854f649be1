//! The paper's claims file (crates/twbr-audit/src/paper/appendix.toml) against values
//! computed by hand (and independently in Python) at one state, term by term.
//!
//! State: θb1 = π/6, θb2 = π/2, ṙ0 = 1.5, α̇ = 2, θ̇b1 = 1, θ̇b2 = 3, τl = 2,
//! τr = 1; parameters: Table 1 (M_b1 = M_b2 = 10, M_w = 1.5, H_b1 = 0.4,
//! H_b2 = 0.25, L_b1 = 0.4, R_w = 0.15, k = 25, c = 1, g = 9.8, F = 5) and
//! J_b1 = (0.3, 0.2, 0.1), J_b2 = (0.06, 0.05, 0.04), J_w = (0.01, 0.02, 0.03).
//!
//! Two by hand, for the reviewer:
//! - f3 term 3, (M_b1 + 2M_b2)/2 · g·H_b1·sin θb1 = 30/2 · 9.8 · 0.4 · 0.5 = 29.4;
//! - m13, (M_b1 H_b1 + 2 M_b2 H_b1)/4 · cos θb1 = (4 + 8)/4 · √3/2 = 3·0.8660… = 2.5981.

use twbr_audit::claims::Claims;
use twbr_audit::paper::Vars;

/// The state as a sample [q, q̇r, u, p] of flexible_twbr's space.
fn sample(v: &Vars) -> Vec<f64> {
    let info = &twbr_model::flexible_twbr::INFO;
    let mut p = vec![0.0; info.parameters.len()];
    let named = [
        ("m_b1", v.m_b1),
        ("m_b2", v.m_b2),
        ("m_w", v.m_w),
        ("h_b1", v.h_b1),
        ("h_b2", v.h_b2),
        ("l_b1", v.l_b1),
        ("r_w", v.r_w),
        ("k", v.k),
        ("c", v.c),
        ("g", v.g),
        ("f_roll", v.f_roll),
        ("j_b1xx", v.j_b1xx),
        ("j_b1yy", v.j_b1yy),
        ("j_b1zz", v.j_b1zz),
        ("j_b2xx", v.j_b2xx),
        ("j_b2yy", v.j_b2yy),
        ("j_b2zz", v.j_b2zz),
        ("j_wxx", v.j_wxx),
        ("j_wyy", v.j_wyy),
        ("j_wzz", v.j_wzz),
    ];
    for (n, x) in named {
        p[info.param_index(n).unwrap()] = x;
    }
    let q = [v.x, v.y, v.alpha, v.theta_b1, v.theta_b2, v.phi_l, v.phi_r];
    let qr = [v.r0_dot, v.alpha_dot, v.theta_b1_dot, v.theta_b2_dot];
    [&q[..], &qr, &[v.tau_l, v.tau_r], &p].concat()
}

fn claims() -> std::sync::Arc<Claims> {
    twbr_audit::paper::claims()
}

fn state() -> Vars {
    Vars {
        m_b1: 10.0,
        m_b2: 10.0,
        m_w: 1.5,
        h_b1: 0.4,
        h_b2: 0.25,
        l_b1: 0.4,
        r_w: 0.15,
        k: 25.0,
        c: 1.0,
        g: 9.8,
        f_roll: 5.0,
        j_b1xx: 0.3,
        j_b1yy: 0.2,
        j_b1zz: 0.1,
        j_b2xx: 0.06,
        j_b2yy: 0.05,
        j_b2zz: 0.04,
        j_wxx: 0.01,
        j_wyy: 0.02,
        j_wzz: 0.03,
        theta_b1: std::f64::consts::FRAC_PI_6,
        theta_b2: std::f64::consts::FRAC_PI_2,
        r0_dot: 1.5,
        alpha_dot: 2.0,
        theta_b1_dot: 1.0,
        theta_b2_dot: 3.0,
        tau_l: 2.0,
        tau_r: 1.0,
        ..Vars::default()
    }
}

/// (entry, term, value), one row per printed term, in print order.
const EXPECTED: &[(&str, &str, f64)] = &[
    ("m11", "1", 10.0),
    ("m11", "2", 10.0),
    ("m11", "3", 3.0),
    ("m11", "4", 1.777777777777778),
    ("m13", "1", 2.598076211353316),
    ("m14", "1", 3.827021247335479e-17),
    ("m22", "1a", 0.24000000000000005),
    ("m22", "1b", 0.01),
    ("m22", "1c", 0.1),
    ("m22", "1d", 0.04),
    ("m22", "1e", 0.07111111111111112),
    ("m22", "2", 0.17625),
    ("m22", "3", 0.5499999999999999),
    ("m22", "4", 0.24999999999999997),
    ("m33", "1", 0.4000000000000001),
    ("m33", "2", 0.2),
    ("m33", "3", 1.6000000000000003),
    ("m34", "1", 0.12499999999999997),
    ("m44", "1", 0.20625),
    ("f1", "1a", 1.4999999999999998),
    ("f1", "1b", 5.999999999999999),
    ("f1", "2a", 5.625),
    ("f1", "2b", 2.5),
    ("f1", "3", -66.66666666666667),
    ("f2", "1", -3.81051177665153),
    ("f2", "2", -0.8660254037844387),
    ("f2", "3", -1.2950639900983258e-16),
    ("f2", "4", -9.184850993605147e-17),
    ("f2", "5a", -5.999999999999999),
    ("f2", "5b", -2.5),
    ("f3", "1", 1.948557158514987),
    ("f3", "2a", 3.8105117766515297),
    ("f3", "2b", 0.8660254037844387),
    ("f3", "3", 29.4),
    ("f3", "4", 26.179938779914945),
    ("f3", "5", -2.0),
    ("f4", "1a", 4.31687996699442e-17),
    ("f4", "1b", 3.0616169978683824e-17),
    ("f4", "2", 12.25),
    ("f4", "3", -26.179938779914945),
    ("f4", "4", -2.0),
    ("f4", "5", -0.21650635094610968),
    ("se1", "1", 20.0),
    ("se2", "1", 2.666666666666667),
    ("se2", "2", -1.3333333333333335),
];

#[test]
fn every_printed_term_matches_the_hand_computed_value() {
    let v = sample(&state());
    let c = claims();
    let terms: Vec<_> = c
        .entries
        .iter()
        .flat_map(|e| e.terms.iter().map(move |t| (e.name.as_str(), t)))
        .collect();
    assert_eq!(
        terms.len(),
        EXPECTED.len(),
        "one expected value per printed term"
    );
    for ((entry, t), (want_entry, label, want)) in terms.iter().zip(EXPECTED) {
        assert_eq!(
            (*entry, t.label.as_str()),
            (*want_entry, *label),
            "terms in print order"
        );
        let got = t.expr.eval(&v);
        assert!(
            (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
            "{entry} term {label}: {got} ≠ {want}"
        );
    }
}

#[test]
fn evaluate_assembles_the_entries_as_printed() {
    let x = sample(&state());
    let (q, qr, p) = (&x[..7], &x[7..11], &x[13..]);
    let e = claims().evaluate(q, qr, p).unwrap();
    let m = |i: usize, j: usize| e.m[i][j].unwrap();
    // m is symmetric with the printed zeros of (26).
    for i in 0..4 {
        for j in 0..4 {
            assert_eq!(m(i, j), m(j, i));
        }
    }
    assert_eq!([m(0, 1), m(1, 2), m(1, 3)], [0.0; 3]);
    let se: Vec<Vec<f64>> = e.se.iter().map(|r| r.clone().unwrap()).collect();
    assert!(
        m(0, 1).is_sign_positive() && se[2][0].is_sign_positive(),
        "printed zeros are +0"
    );
    let sum = |entry: &str| -> f64 { EXPECTED.iter().filter(|x| x.0 == entry).map(|x| x.2).sum() };
    assert!((m(0, 0) - sum("m11")).abs() < 1e-12);
    assert!((e.f[2].unwrap() - sum("f3")).abs() < 1e-12);
    // SE (30) has three printed rows of [τl, τr] coefficients; the third is 0.
    assert_eq!(se.len(), 3);
    assert!((se[0][0] - 1.0 / 0.15).abs() < 1e-12 && (se[0][1] - 1.0 / 0.15).abs() < 1e-12);
    assert!((se[1][0] - 0.4 / 0.3).abs() < 1e-12 && (se[1][1] + 0.4 / 0.3).abs() < 1e-12);
    assert_eq!(se[2], [0.0, 0.0]);
}

#[test]
fn parameter_order_is_the_models() {
    let names: Vec<&str> = twbr_model::flexible_twbr::INFO
        .parameters
        .iter()
        .map(|p| p.name)
        .collect();
    assert_eq!(names, twbr_audit::paper::vars::PARAMETERS.to_vec());
}

#[test]
fn evaluate_reads_the_parameter_vector_by_name() {
    let info = &twbr_model::flexible_twbr::INFO;
    let mut p = info.default_params();
    p[info.param_index("f_roll").unwrap()] = 3.0;
    p[info.param_index("r_w").unwrap()] = 0.5;
    let q = [0.0, 0.0, 0.3, 0.0, 0.0, 0.0, 0.0];
    let e = claims().evaluate(&q, &[0.0; 4], &p).unwrap();
    // f1 at rest upright is the printed friction term −2F/R_w alone.
    assert!((e.f[0].unwrap() + 2.0 * 3.0 / 0.5).abs() < 1e-12);
    let s = claims().s_matrix(&q, &p).unwrap().unwrap();
    let l_b1 = p[info.param_index("l_b1").unwrap()];
    assert!((s[0][0] - 0.3f64.cos()).abs() < 1e-15 && (s[1][5] - l_b1 / (2.0 * 0.5)).abs() < 1e-12);
    assert_eq!((s.len(), s[0].len()), (4, 7));
}

#[test]
fn the_embedded_file_is_the_committed_one() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let on_disk = std::fs::read_to_string(root.join(twbr_audit::paper::APPENDIX_PATH)).unwrap();
    assert_eq!(on_disk, twbr_audit::paper::APPENDIX_TOML);
    let c = claims();
    assert_eq!(
        c.entries.len(),
        17,
        "every printed entry; se4 is not printed"
    );
    assert!(c.entry("se4").is_none());
    assert_eq!(c.readings.len(), 15);
}
