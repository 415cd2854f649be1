//! Malformed IR gets an error naming what and where; never a panic.

use twbr_codegen::ir::Ir;

fn valid() -> String {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap();
    std::fs::read_to_string(root.join("crates/twbr-model/ir/rigid_twbr.json")).unwrap()
}

fn error_of(text: &str) -> String {
    match Ir::parse("m.json", text) {
        Ok(_) => panic!("accepted malformed IR"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn the_committed_ir_parses() {
    Ir::parse("rigid_twbr.json", &valid()).unwrap();
}

#[test]
fn malformed_json() {
    assert!(error_of("{\"ir_version\": 1,").contains("not valid JSON"));
}

#[test]
fn wrong_version() {
    let e = error_of(&valid().replacen("\"ir_version\": 1", "\"ir_version\": 99", 1));
    assert!(
        e.contains("ir_version") && e.contains("version 99 is not supported"),
        "{e}"
    );
}

#[test]
fn missing_version() {
    assert!(error_of("{}").contains("no ir_version"));
}

#[test]
fn unknown_operation() {
    let text = valid();
    let i = text.find("[\"sin\"").expect("the rigid model uses sin");
    let e = error_of(&format!("{}[\"sinh\"{}", &text[..i], &text[i + 6..]));
    assert!(
        e.contains("unknown operation 'sinh'") && e.contains(".tape["),
        "{e}"
    );
}

#[test]
fn forward_reference() {
    let text = valid();
    let i = text.find("[\"mul\", ").unwrap() + 8;
    let j = i + text[i..].find(',').unwrap();
    let e = error_of(&format!("{}999999{}", &text[..i], &text[j..]));
    assert!(e.contains("refers to a later instruction"), "{e}");
}

#[test]
fn input_out_of_range() {
    let e = error_of(&valid().replacen("[\"input\", \"q\", 3]", "[\"input\", \"q\", 30]", 1));
    assert!(e.contains("q[30] is out of range"), "{e}");
}

#[test]
fn size_mismatch() {
    let e = error_of(&valid().replacen("\"q\": 6,", "\"q\": 5,", 1));
    assert!(
        e.contains("coordinates") && e.contains("sizes say 5"),
        "{e}"
    );
}

#[test]
fn output_entry_outside_its_matrix() {
    let text = valid();
    let i = text.find("\"entries\": [").unwrap();
    let e = error_of(&format!(
        "{}\"entries\": [[9, 9, 0], {}",
        &text[..i],
        &text[i + 12..]
    ));
    assert!(e.contains("outside"), "{e}");
}

#[test]
fn missing_function() {
    let e = error_of(&valid().replacen("\"name\": \"energy\"", "\"name\": \"energies\"", 1));
    assert!(e.contains("function 'energy' is missing"), "{e}");
}

#[test]
fn non_identifier_names() {
    let e = error_of(&valid().replacen("\"name\": \"m_b\"", "\"name\": \"m b\"", 1));
    assert!(e.contains("parameters[0].name"), "{e}");
}

#[test]
fn file_named_after_another_model() {
    let e = twbr_codegen::generate(&[("crates/twbr-model/ir/other.json".into(), valid())])
        .unwrap_err()
        .to_string();
    assert!(e.contains("must be named rigid_twbr.json"), "{e}");
}

/// The IR without its optional `bodies` and `body_poses` (as before they existed).
fn without_bodies() -> String {
    let mut v: serde_json::Value = serde_json::from_str(&valid()).unwrap();
    v.as_object_mut().unwrap().remove("bodies");
    let fns = v["functions"].as_array_mut().unwrap();
    fns.retain(|f| f["name"] != "body_poses");
    serde_json::to_string(&v).unwrap()
}

#[test]
fn bodies_are_optional_but_come_with_body_poses() {
    let ir = Ir::parse("m.json", &without_bodies()).unwrap();
    assert!(ir.bodies.is_empty());
    let mut v: serde_json::Value = serde_json::from_str(&valid()).unwrap();
    v["functions"]
        .as_array_mut()
        .unwrap()
        .retain(|f| f["name"] != "body_poses");
    let e = error_of(&v.to_string());
    assert!(
        e.contains("bodies: listed without the function body_poses"),
        "{e}"
    );
}

#[test]
fn a_body_drawn_as_an_unknown_shape_is_refused() {
    let e = error_of(&valid().replacen("\"drawn_as\": \"cylinder\"", "\"drawn_as\": \"cone\"", 1));
    assert!(e.contains("bodies[1] (wheel_l): drawn_as 'cone'"), "{e}");
    let e = error_of(&valid().replacen("\"axis\": \"y\"", "\"axis\": null", 1));
    assert!(e.contains("axis must be x, y or z"), "{e}");
}
