//! Bounded fuzzing of the IR reader and codegen (proptest, stable Rust): arbitrary bytes
//! and mutated valid IR must give `Ok` or an `IrError`, never a panic. The number of cases
//! is fixed here (10 000 per target: 20 000 inputs in each `cargo xtask test`).

use proptest::prelude::*;
use twbr_codegen::ir::Ir;

fn valid() -> String {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap();
    std::fs::read_to_string(root.join("crates/twbr-model/ir/rigid_twbr.json")).unwrap()
}

/// One edit of a text: delete, duplicate or overwrite a span, or replace a number.
#[derive(Debug, Clone)]
enum Mutation {
    Delete(usize, usize),
    Duplicate(usize, usize),
    Overwrite(usize, Vec<u8>),
    Number(usize, i64),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 0usize..64).prop_map(|(a, n)| Mutation::Delete(a, n)),
        (any::<usize>(), 0usize..64).prop_map(|(a, n)| Mutation::Duplicate(a, n)),
        (any::<usize>(), prop::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(a, b)| Mutation::Overwrite(a, b)),
        (any::<usize>(), any::<i64>()).prop_map(|(a, v)| Mutation::Number(a, v)),
    ]
}

fn apply(text: &str, muts: &[Mutation]) -> String {
    let mut b = text.as_bytes().to_vec();
    for m in muts {
        let len = b.len().max(1);
        match m {
            Mutation::Delete(a, n) => {
                let a = a % len;
                let e = (a + n).min(b.len());
                b.drain(a.min(b.len())..e);
            }
            Mutation::Duplicate(a, n) => {
                let a = (a % len).min(b.len());
                let e = (a + n).min(b.len());
                let span = b[a..e].to_vec();
                b.splice(a..a, span);
            }
            Mutation::Overwrite(a, bytes) => {
                let a = (a % len).min(b.len());
                for (i, x) in bytes.iter().enumerate() {
                    if a + i < b.len() {
                        b[a + i] = *x;
                    }
                }
            }
            Mutation::Number(a, v) => {
                // Replace the first number at or after the position.
                let start = (a % len..b.len()).find(|&i| b[i].is_ascii_digit());
                if let Some(s) = start {
                    let e = (s..b.len())
                        .find(|&i| !b[i].is_ascii_digit())
                        .unwrap_or(b.len());
                    b.splice(s..e, v.to_string().into_bytes());
                }
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

fn exercise(text: &str) {
    if let Ok(ir) = Ir::parse("fuzz.json", text) {
        // A document the reader accepts must also generate without panicking.
        let name = format!("crates/twbr-model/ir/{}.json", ir.model.name);
        let _ = twbr_codegen::generate(&[(name, text.to_string())]);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..512)) {
        exercise(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn mutated_ir_never_panics(muts in prop::collection::vec(mutation(), 1..6)) {
        let text = apply(&valid(), &muts);
        exercise(&text);
    }
}
