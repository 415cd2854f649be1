//! The optimised generated code and the generated Jacobians against the IR interpreter.
//!
//! The Jacobians (and the separate functions, see `generated_matches_ir.rs`) are emitted
//! with exact optimisations only (shared subexpressions, `sin_cos` pairs, folded
//! constants: same operations in the same order), so they must agree bit for bit. The
//! fused `dynamics` also rewrites sin/cos of 2x and x ± y by the double-angle and addition
//! theorems, which changes rounding: it must agree to 1e-13 relative to the largest entry
//! of each output (a few ulps of the largest term; a wrong term would be off by O(1)).
//! `equations` (m, f, SE without Sᵀ) and the methods of `Evaluator::at(q)` (m, f, SE and
//! Sᵀ one at a time) must give `dynamics`' bits.

mod common;

use nalgebra::SVector;
use twbr_codegen::ir::{interpret, Ir};
use twbr_model::{double_pendulum, flexible_twbr, rigid_twbr, rolling_disc};

fn close(model: &str, what: &str, a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len(), "{model}: {what} size");
    let scale = b.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= 1e-13 * scale,
            "{model}: {what}[{i}]: {x} vs {y} (scale {scale})"
        );
    }
}

fn same(model: &str, what: &str, a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len(), "{model}: {what} size");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert_eq!(x.to_bits(), y.to_bits(), "{model}: {what}[{i}]: {x} vs {y}");
    }
}

macro_rules! fused_matches_ir {
    ($name:ident, $m:ident) => {
        #[test]
        fn $name() {
            let info = &$m::INFO;
            let path = common::root().join(format!("crates/twbr-model/ir/{}.json", info.name));
            let ir = Ir::parse(
                &path.display().to_string(),
                &std::fs::read_to_string(&path).unwrap(),
            )
            .unwrap();
            let mut rng = common::Rng::new(11);
            for _ in 0..200 {
                let q = rng.vec($m::NQ, -3.2, 3.2);
                let qr = rng.vec($m::NK, -3.0, 3.0);
                let qrdd = rng.vec($m::NK, -9.0, 9.0);
                let u = rng.vec($m::NU, -5.0, 5.0);
                let p = rng.params(info);
                let args: [(&str, &[f64]); 5] = [
                    ("q", &q),
                    ("qr_dot", &qr),
                    ("qr_ddot", &qrdd),
                    ("u", &u),
                    ("p", &p),
                ];
                let eval = |name: &str| interpret(ir.function(name).unwrap(), &args);
                let (sq, sqr, sqrdd, su) = (
                    SVector::<f64, { $m::NQ }>::from_column_slice(&q),
                    SVector::<f64, { $m::NK }>::from_column_slice(&qr),
                    SVector::<f64, { $m::NK }>::from_column_slice(&qrdd),
                    SVector::<f64, { $m::NU }>::from_column_slice(&u),
                );
                let params = $m::Params::from_vector(&SVector::from_column_slice(&p));
                let d = $m::dynamics(&sq, &sqr, &$m::Coefficients::new(&params));
                let n = info.name;
                close(n, "dynamics.m", d.m.as_slice(), &eval("mass_matrix")[0]);
                close(n, "dynamics.f", d.f.as_slice(), &eval("forces")[0]);
                close(n, "dynamics.se", d.se.as_slice(), &eval("input_matrix")[0]);
                close(
                    n,
                    "dynamics.s_t",
                    d.s_t.as_slice(),
                    &eval("velocity_map")[0],
                );
                // `equations` is `dynamics` without Sᵀ: the same operations, the same bits.
                let e = $m::equations(&sq, &sqr, &$m::Coefficients::new(&params));
                same(n, "equations.m", e.m.as_slice(), d.m.as_slice());
                same(n, "equations.f", e.f.as_slice(), d.f.as_slice());
                same(n, "equations.se", e.se.as_slice(), d.se.as_slice());
                // `Evaluator::at(q)` evaluates `dynamics`' outputs one at a time from one
                // set of sines and cosines: the same operations, the same bits.
                let ev = $m::Evaluator::new(&params);
                let at = ev.at(&sq);
                same(
                    n,
                    "at.mass_matrix",
                    at.mass_matrix().as_slice(),
                    d.m.as_slice(),
                );
                same(n, "at.forces", at.forces(&sqr).as_slice(), d.f.as_slice());
                same(
                    n,
                    "at.input_matrix",
                    at.input_matrix().as_slice(),
                    d.se.as_slice(),
                );
                same(
                    n,
                    "at.velocity_map",
                    at.velocity_map().as_slice(),
                    d.s_t.as_slice(),
                );
                // The same in single precision.
                let (q32, qr32) = (sq.map(|v| v as f32), sqr.map(|v| v as f32));
                let p32 = $m::single::Params::from_vector(&params.to_vector().map(|v| v as f32));
                let ev32 = $m::single::Evaluator::new(&p32);
                let (at32, d32) = (ev32.at(&q32), ev32.dynamics(&q32, &qr32));
                assert_eq!(at32.mass_matrix(), d32.m, "{n}: f32 at.mass_matrix");
                assert_eq!(at32.forces(&qr32), d32.f, "{n}: f32 at.forces");
                assert_eq!(at32.input_matrix(), d32.se, "{n}: f32 at.input_matrix");
                assert_eq!(at32.velocity_map(), d32.s_t, "{n}: f32 at.velocity_map");
                assert_eq!(
                    d32,
                    $m::single::dynamics(&q32, &qr32, &$m::single::Coefficients::new(&p32))
                );
                // The evaluator's other methods are the free functions at its coefficients.
                assert_eq!(ev.dynamics(&sq, &sqr), d, "{n}: Evaluator::dynamics");
                assert_eq!(ev.equations(&sq, &sqr), e, "{n}: Evaluator::equations");
                assert_eq!(ev.params(), &params);
                match (
                    $m::state_derivative(&sq, &sqr, &su, &params),
                    ev.state_derivative(&sq, &sqr, &su),
                ) {
                    (Ok(a), Ok(b)) => assert_eq!(a, b, "{n}: Evaluator::state_derivative"),
                    (Err(_), Err(_)) => {}
                    (a, b) => panic!("{n}: state_derivative {a:?} but the evaluator's {b:?}"),
                }
                match (
                    $m::linearize(&sq, &sqr, &su, &params),
                    ev.linearize(&sq, &sqr, &su),
                ) {
                    (Ok(a), Ok(b)) => assert_eq!(a, b, "{n}: Evaluator::linearize"),
                    (Err(_), Err(_)) => {}
                    (a, b) => panic!("{n}: linearize {a:?} but the evaluator's {b:?}"),
                }
                let (dq, dqr) = $m::residual_jacobian(&sq, &sqr, &sqrdd, &su, &params);
                let rj = eval("residual_jacobian");
                same(n, "dr_dq", dq.as_slice(), &rj[0]);
                same(n, "dr_dqr", dqr.as_slice(), &rj[1]);
                let vj = $m::velocity_jacobian(&sq, &sqr, &params);
                same(n, "dqdot_dq", vj.as_slice(), &eval("velocity_jacobian")[0]);
            }
        }
    };
}

fused_matches_ir!(flexible_fused_and_jacobians_equal_the_ir, flexible_twbr);
fused_matches_ir!(rigid_fused_and_jacobians_equal_the_ir, rigid_twbr);
fused_matches_ir!(coin_fused_and_jacobians_equal_the_ir, rolling_disc);
fused_matches_ir!(pendulum_fused_and_jacobians_equal_the_ir, double_pendulum);
