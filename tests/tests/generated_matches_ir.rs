//! The generated Rust computes exactly (bit for bit) what the IR tape says, for every
//! function of every model, at random states and parameters.

mod common;

use twbr_codegen::ir::{interpret, Ir};
use twbr_model::MODELS;

#[test]
fn generated_functions_equal_the_ir_interpreter_bit_for_bit() {
    let root = common::root();
    let mut rng = common::Rng::new(7);
    for model in MODELS {
        let info = model.info();
        let path = root.join(format!("crates/twbr-model/ir/{}.json", info.name));
        let ir = Ir::parse(
            &path.display().to_string(),
            &std::fs::read_to_string(&path).unwrap(),
        )
        .unwrap();
        let (nq, nk, _, _) = info.sizes();
        for _ in 0..200 {
            let q = rng.vec(nq, -3.2, 3.2);
            let qr = rng.vec(nk, -3.0, 3.0);
            let p = rng.params(info);
            let args: [(&str, &[f64]); 3] = [("q", &q), ("qr_dot", &qr), ("p", &p)];
            let eval = |name: &str| interpret(ir.function(name).unwrap(), &args);
            let same = |what: &str, a: &[f64], b: &[f64]| {
                assert_eq!(a.len(), b.len(), "{}: {what} size", info.name);
                for (i, (x, y)) in a.iter().zip(b).enumerate() {
                    assert_eq!(
                        x.to_bits(),
                        y.to_bits(),
                        "{}: {what}[{i}]: {x} vs {y}",
                        info.name
                    );
                }
            };
            same(
                "m",
                model.mass_matrix(&q, &p).unwrap().as_slice(),
                &eval("mass_matrix")[0],
            );
            same(
                "f",
                model.forces(&q, &qr, &p).unwrap().as_slice(),
                &eval("forces")[0],
            );
            same(
                "se",
                model.input_matrix(&q, &p).unwrap().as_slice(),
                &eval("input_matrix")[0],
            );
            same(
                "s_t",
                model.velocity_map(&q, &p).unwrap().as_slice(),
                &eval("velocity_map")[0],
            );
            let e = model.energy(&q, &qr, &p).unwrap();
            let ie = eval("energy");
            same(
                "energy",
                &[e.kinetic, e.potential, e.dissipation],
                &[ie[0][0], ie[1][0], ie[2][0]],
            );
        }
    }
}
