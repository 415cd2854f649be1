//! The generated docs of a small model (a pendulum, one coordinate, no inputs) cite
//! equation numbers only where the IR's optional `model.equations` gives them, and every
//! output assignment is labelled with its entry name.

use serde_json::{json, Value};
use twbr_codegen::{generate, ir::Ir};

/// A pendulum m·θ̈ = −m·g·sin θ: q = [theta], p = [m, g].
fn pendulum(equations: Option<Value>) -> String {
    let mut model = json!({
        "name": "pendulum",
        "title": "Pendulum",
        "description": "",
        "source": "derive/models/pendulum.py",
        "source_sha256": "0",
    });
    if let Some(e) = equations {
        model["equations"] = e;
    }
    let p = |i: usize| json!(["input", "p", i]);
    let scalar = |name: &str| json!({"name": name, "rows": 1, "cols": 1, "entries": [[0, 0, 0]]});
    let function = |name: &str, args: Value, tape: Value, outputs: Value| json!({"name": name, "arguments": args, "tape": tape, "outputs": outputs});
    let entry = |name: &str, rows: usize, cols: usize, k: usize| json!({"name": name, "rows": rows, "cols": cols, "entries": [[0, 0, k]]});
    let quantity = |name: &str| json!({"name": name, "unit": "1", "meaning": name, "latex": name});
    let parameter = |name: &str, d: f64| json!({"name": name, "unit": "1", "meaning": name, "latex": name, "default": d, "positive": true});
    json!({
        "ir_version": 1,
        "model": model,
        "generator": {},
        "sizes": {"q": 1, "qr_dot": 1, "u": 0, "p": 2},
        "coordinates": [quantity("theta")],
        "quasi_velocities": [quantity("theta_dot")],
        "inputs": [],
        "parameters": [parameter("m", 1.0), parameter("g", 9.81)],
        "notes": [],
        "functions": [
            function("mass_matrix", json!(["q", "p"]), json!([p(0)]), json!([entry("m", 1, 1, 0)])),
            function("forces", json!(["q", "qr_dot", "p"]),
                json!([["input", "q", 0], ["sin", 0], p(0), p(1), ["mul", 2, 3], ["mul", 4, 1], ["neg", 5]]),
                json!([entry("f", 1, 1, 6)])),
            function("input_matrix", json!(["q", "p"]), json!([]),
                json!([{"name": "se", "rows": 1, "cols": 0, "entries": []}])),
            function("velocity_map", json!(["q", "p"]), json!([["const", 1.0]]),
                json!([entry("s_t", 1, 1, 0)])),
            function("energy", json!(["q", "qr_dot", "p"]), json!([["const", 0.0]]),
                json!([scalar("kinetic"), scalar("potential"), scalar("dissipation")])),
            function("residual_jacobian", json!(["q", "qr_dot", "qr_ddot", "u", "p"]),
                json!([["input", "q", 0], ["cos", 0], p(0), p(1), ["mul", 2, 3], ["mul", 4, 1], ["neg", 5], ["const", 0.0]]),
                json!([entry("dr_dq", 1, 1, 6), entry("dr_dqr", 1, 1, 2)])),
            function("velocity_jacobian", json!(["q", "qr_dot", "p"]), json!([]),
                json!([{"name": "dqdot_dq", "rows": 1, "cols": 1, "entries": []}])),
            function("parameter_jacobian", json!(["q", "qr_dot", "qr_ddot", "u", "p"]),
                json!([["input", "q", 0], ["sin", 0], p(1), ["mul", 1, 2], ["neg", 3]]),
                json!([{"name": "dr_dp", "rows": 1, "cols": 2, "entries": [[0, 0, 4]]}])),
        ],
        "latex": {"m11": "m", "f1": "- m g \\sin{\\left(\\theta \\right)}"},
    })
    .to_string()
}

fn module(equations: Option<Value>) -> String {
    let files = generate(&[("pendulum.json".into(), pendulum(equations))]).unwrap();
    let (_, code) = files
        .iter()
        .find(|(path, _)| path.ends_with("pendulum.rs"))
        .unwrap();
    // Without the stamp, which records the hash of the IR text (here the variants' texts differ).
    twbr_codegen::stamp::without_stamp(code)
}

/// The doc lines of the generated code.
fn docs(code: &str) -> Vec<&str> {
    code.lines()
        .filter(|l| l.trim_start().starts_with("///") || l.trim_start().starts_with("//!"))
        .collect()
}

#[test]
fn without_equations_the_docs_cite_no_numbers() {
    let code = module(None);
    for line in docs(&code) {
        assert!(
            !line.contains("Equation") && !line.contains("(2") && !line.contains("(1"),
            "{line}"
        );
    }
    assert_eq!(module(Some(json!({}))), code, "an empty map is no map");
}

#[test]
fn equations_given_are_cited_in_their_functions_docs() {
    let code = module(Some(json!({
        "mass_matrix": "(26)",
        "forces": "(28)–(29)",
        "energy": "(8)–(11), (15)",
    })));
    let doc_before = |function: &str| {
        let i = code.find(&format!("pub fn {function}(")).unwrap();
        let start = code[..i].rfind("\n}\n").map_or(0, |j| j + 3);
        code[start..i].to_string()
    };
    assert!(doc_before("mass_matrix").contains("/// Equation (26) of the model's source."));
    assert!(doc_before("forces").contains("/// Equations (28)–(29) of the model's source."));
    assert!(doc_before("energy").contains("/// Equations (8)–(11), (15) of the model's source."));
    for function in ["input_matrix", "velocity_map", "residual_jacobian"] {
        assert!(!doc_before(function).contains("Equation"), "{function}");
    }
}

#[test]
fn equations_of_an_unknown_function_are_refused() {
    let text = pendulum(Some(json!({"mass_matrx": "(26)"})));
    let e = Ir::parse("pendulum.json", &text).unwrap_err().to_string();
    assert!(
        e.contains("model.equations.mass_matrx") && e.contains("not a function of the IR"),
        "{e}"
    );
    let text = pendulum(Some(json!({"forces": " "})));
    let e = Ir::parse("pendulum.json", &text).unwrap_err().to_string();
    assert!(e.contains("model.equations.forces"), "{e}");
}

#[test]
fn output_assignments_are_labelled_with_their_entry() {
    let code = module(None);
    for (assignment, label) in [
        ("tw_out0[(0, 0)] = p.m;", "m11"),
        ("tw_out0[(0, 0)] = t3;", "f1"),
        ("tw_out0[(0, 0)] = 1.0;", "st11"),
        ("tw_rows[0][0] = t3;", "dr1/dtheta"),
        ("tw_rows[0][1] = p.m;", "dr1/dtheta_dot"),
        ("tw_d.m[(0, 0)] = coefficients.k[0];", "m11"),
        ("tw_d.s_t[(0, 0)] = 1.0;", "st11"),
    ] {
        let line = format!("{assignment} // {label}");
        assert!(code.contains(&line), "no `{line}` in\n{code}");
    }
    let unlabelled = code
        .lines()
        .filter(|l| {
            let l = l.trim_start();
            ((l.starts_with("tw_out") || l.starts_with("tw_d.")) && l.contains(")] = ")
                || l.starts_with("tw_rows[") && l.contains("] = "))
                && !l.contains(" // ")
        })
        .count();
    assert_eq!(unlabelled, 0);
}

/// The pendulum with `model.cargo_feature` set.
fn gated(feature: &str) -> String {
    let mut ir: Value = serde_json::from_str(&pendulum(None)).unwrap();
    ir["model"]["cargo_feature"] = json!(feature);
    ir.to_string()
}

#[test]
fn a_model_with_a_cargo_feature_is_gated_in_mod_rs_only() {
    let files = generate(&[("pendulum.json".into(), gated("segments-32"))]).unwrap();
    let file = |end: &str| &files.iter().find(|(p, _)| p.ends_with(end)).unwrap().1;
    let mod_rs = file("generated/mod.rs");
    assert!(
        mod_rs.contains("#[cfg(feature = \"segments-32\")]\npub mod pendulum;"),
        "{mod_rs}"
    );
    assert!(
        mod_rs.contains(
            "    #[cfg(feature = \"segments-32\")]\n    &crate::Erased::<pendulum::Model"
        ),
        "{mod_rs}"
    );
    // The module itself and the C library are the same as without the feature.
    let unstamped = twbr_codegen::stamp::without_stamp;
    assert_eq!(unstamped(file("pendulum.rs")), module(None));
    let plain = generate(&[("pendulum.json".into(), pendulum(None))]).unwrap();
    for (path, text) in plain.iter().filter(|(p, _)| !p.ends_with("mod.rs")) {
        assert_eq!(unstamped(file(path)), unstamped(text), "{path}");
    }
    assert!(!plain.iter().any(|(_, text)| text.contains("segments-32")));
}

#[test]
fn a_cargo_feature_must_be_a_kebab_case_name_other_than_the_defaults() {
    for bad in [
        "std",
        "default",
        "Segments",
        "segments_32",
        "-x",
        "x-",
        "a--b",
        "",
    ] {
        let e = Ir::parse("pendulum.json", &gated(bad))
            .unwrap_err()
            .to_string();
        assert!(e.contains("model.cargo_feature"), "{bad}: {e}");
    }
    for good in ["segments-32", "big", "n32"] {
        Ir::parse("pendulum.json", &gated(good)).unwrap();
    }
}
