//! The paper's claims file (crates/twbr-audit/src/paper/appendix.toml) against the former Rust
//! transcription (tests/rust_transcription/appendix.rs, test-only): the same
//! entries, the same terms with the same labels and LaTeX, and the same
//! values to 1e-15 (relative) at 2000 random states and parameter sets.

#[allow(dead_code)]
#[path = "rust_transcription/appendix.rs"]
mod appendix;

use twbr_audit::paper::vars_at;
use twbr_audit::sampling::Sampler;

#[test]
fn the_claims_file_and_the_rust_transcription_agree() {
    let claims = twbr_audit::paper::claims();
    let info = claims.model.info();
    let printed: Vec<&str> = appendix::ENTRIES.iter().map(|e| e.name).collect();
    let claimed: Vec<&str> = claims.entries.iter().map(|e| e.name.as_str()).collect();
    assert_eq!(claimed, printed);
    for e in appendix::ENTRIES {
        let c = claims.entry(e.name).unwrap();
        assert_eq!(c.latex, e.latex, "{} LaTeX", e.name);
        assert_eq!(Some(e.equation), claims.equation_of(e.name), "{}", e.name);
        let terms = appendix::terms_of(e.name);
        let labels: Vec<(&str, &str)> = terms.iter().map(|t| (t.label, t.latex)).collect();
        let got: Vec<(&str, &str)> = c
            .terms
            .iter()
            .map(|t| (t.label.as_str(), t.latex.as_str()))
            .collect();
        assert_eq!(got, labels, "{} terms", e.name);
    }
    let mut rng = Sampler::new(20261214);
    let mut worst: f64 = 0.0;
    for _ in 0..2000 {
        let x = rng.sample(&claims.space);
        let v = vars_at(info, &x);
        for e in appendix::ENTRIES {
            let c = claims.entry(e.name).unwrap();
            for (t, r) in c.terms.iter().zip(appendix::terms_of(e.name)) {
                let (a, b) = (t.expr.eval(&x), (r.eval)(&v));
                let d = (a - b).abs() / a.abs().max(b.abs()).max(1e-300);
                assert!(d <= 1e-15, "{} term {}: {a} vs {b}", e.name, t.label);
                worst = worst.max(d);
            }
            let (a, b) = (c.value(&x), appendix::entry_value(e.name, &v));
            assert!((a - b).abs() <= 1e-15 * a.abs().max(b.abs()), "{}", e.name);
        }
    }
    eprintln!("largest relative difference of a term: {worst:e}");
}
