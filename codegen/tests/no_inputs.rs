//! A model with no inputs (NU = 0) goes through parse and generation: the rigid robot's IR
//! with its motors removed (no inputs, SE with zero columns, u dropped from the residual).

use twbr_codegen::{generate, ir::Ir};

fn unactuated() -> String {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap();
    let text = std::fs::read_to_string(root.join("crates/twbr-model/ir/rigid_twbr.json")).unwrap();
    let mut doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    doc["sizes"]["u"] = 0.into();
    doc["inputs"] = serde_json::json!([]);
    for f in doc["functions"].as_array_mut().unwrap() {
        for ins in f["tape"].as_array_mut().unwrap() {
            if ins[0] == "input" && ins[1] == "u" {
                *ins = serde_json::json!(["const", 0.0]);
            }
        }
        if f["name"] == "input_matrix" {
            f["outputs"][0]["cols"] = 0.into();
            f["outputs"][0]["entries"] = serde_json::json!([]);
        }
    }
    doc.to_string()
}

#[test]
fn a_model_without_inputs_generates() {
    let text = unactuated();
    let ir = Ir::parse("rigid_twbr.json", &text).unwrap();
    assert_eq!(ir.sizes.u, 0);
    let files = generate(&[("rigid_twbr.json".into(), text)]).unwrap();
    let (_, code) = files
        .iter()
        .find(|(p, _)| p.ends_with("rigid_twbr.rs"))
        .unwrap();
    assert!(code.contains("pub const NU: usize = 0;"));
    assert!(
        code.contains("crate::glue::model_glue!(cholesky);"),
        "linearize, B NX×NU"
    );
    assert!(
        code.contains("<SMatrix<f64, NK, NU>>::zeros()"),
        "SE is NK×0"
    );
}
