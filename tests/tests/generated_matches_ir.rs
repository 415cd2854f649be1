//! The generated Rust computes exactly (bit for bit) what the IR tape says, for every
//! function of every model (the body poses too), at random states and parameters.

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
        let (nq, nk, nu, _) = info.sizes();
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
            // ∂r/∂p, through the type-erased interface (the generated tape, column-major).
            let (qdd, u) = (rng.vec(nk, -10.0, 10.0), rng.vec(nu, -5.0, 5.0));
            let pargs: [(&str, &[f64]); 5] = [
                ("q", &q),
                ("qr_dot", &qr),
                ("qr_ddot", &qdd),
                ("u", &u),
                ("p", &p),
            ];
            same(
                "dr_dp",
                model
                    .parameter_jacobian(&q, &qr, &qdd, &u, &p)
                    .unwrap()
                    .as_slice(),
                &interpret(ir.function("parameter_jacobian").unwrap(), &pargs)[0],
            );
            let poses = model.body_poses(&q, &p).unwrap();
            let ib = eval("body_poses");
            let nb = poses.bodies.len();
            assert_eq!(nb, ir.bodies.len(), "{}: bodies", info.name);
            assert_eq!(model.bodies().len(), nb, "{}: BODIES", info.name);
            for (j, b) in poses.bodies.iter().enumerate() {
                assert_eq!(model.bodies()[j].name, ir.bodies[j].name);
                same("position", &b.position, &ib[0][3 * j..3 * j + 3]);
                let rot: Vec<f64> = (0..3)
                    .flat_map(|k| (0..3).map(move |i| b.rotation[i][k]))
                    .collect();
                same("rotation", &rot, &ib[1][9 * j..9 * j + 9]);
                let inertia = [b.mass, b.inertia[0], b.inertia[1], b.inertia[2]];
                same("inertias", &inertia, &ib[3][4 * j..4 * j + 4]);
                same("dims", &b.dims, &ib[4][3 * j..3 * j + 3]);
            }
            let contacts: Vec<f64> = poses.contacts.iter().flatten().copied().collect();
            same("contacts", &contacts, &ib[2]);
        }
    }
}

/// The contact problem of each model that has one (`contact_problem`), bit for bit.
#[test]
fn the_contact_problem_equals_the_ir_interpreter_bit_for_bit() {
    use nalgebra::SVector;
    use twbr_model::{flexible_twbr_rolling as hominid, rolling_disc as coin};
    let root = common::root();
    let mut rng = common::Rng::new(11);
    let names: Vec<&str> = MODELS
        .iter()
        .filter(|m| !m.wheels().is_empty() && m.contact_refused().is_none())
        .map(|m| m.info().name)
        .collect();
    assert_eq!(names, ["flexible_twbr_rolling", "rolling_disc"]);
    for name in names {
        let path = root.join(format!("crates/twbr-model/ir/{name}.json"));
        let ir = Ir::parse(name, &std::fs::read_to_string(&path).unwrap()).unwrap();
        let info = twbr_model::model(name).unwrap().info();
        let (nq, nk, nu, _) = info.sizes();
        for _ in 0..100 {
            let (q, qr, qdd) = (
                rng.vec(nq, -3.2, 3.2),
                rng.vec(nk, -3.0, 3.0),
                rng.vec(nk, -10.0, 10.0),
            );
            let (u, p) = (rng.vec(nu, -5.0, 5.0), rng.params(info));
            let args: [(&str, &[f64]); 5] = [
                ("q", &q),
                ("qr_dot", &qr),
                ("qr_ddot", &qdd),
                ("u", &u),
                ("p", &p),
            ];
            let want = interpret(ir.function("contact_problem").unwrap(), &args);
            let got: [Vec<f64>; 2] = match name {
                "rolling_disc" => {
                    let (jt, r) = coin::contact_problem(
                        &SVector::from_column_slice(&q),
                        &SVector::from_column_slice(&qr),
                        &SVector::from_column_slice(&qdd),
                        &SVector::from_column_slice(&u),
                        &coin::Params::from_vector(&SVector::from_column_slice(&p)),
                    );
                    [jt.as_slice().to_vec(), r.as_slice().to_vec()]
                }
                _ => {
                    let (jt, r) = hominid::contact_problem(
                        &SVector::from_column_slice(&q),
                        &SVector::from_column_slice(&qr),
                        &SVector::from_column_slice(&qdd),
                        &SVector::from_column_slice(&u),
                        &hominid::Params::from_vector(&SVector::from_column_slice(&p)),
                    );
                    [jt.as_slice().to_vec(), r.as_slice().to_vec()]
                }
            };
            for (o, (a, b)) in got.iter().zip(&want).enumerate() {
                assert_eq!(a.len(), b.len(), "{name}: output {o} size");
                for (i, (x, y)) in a.iter().zip(b).enumerate() {
                    assert_eq!(
                        x.to_bits(),
                        y.to_bits(),
                        "{name}: output {o}[{i}]: {x} vs {y}"
                    );
                }
            }
        }
    }
}
