//! The N-segment trunk family through the generated crate: `segmented_twbr_n1` is
//! `flexible_twbr` (same names, defaults and outputs to 1e-12), and every member is a
//! sound mechanical model (m symmetric positive definite, the power balance, the chassis
//! and the trunk of Table 1 split consistently).

mod common;

use nalgebra::DVector;
use twbr_model::{flexible_twbr, model, segmented_twbr_n1, DynModel};

/// The members compiled into this build: N = 32 only with the feature `segments-32`
/// (`cargo test -p twbr-tests --features segments-32`).
const FAMILY: &[(usize, &str)] = &[
    (1, "segmented_twbr_n1"),
    (2, "segmented_twbr_n2"),
    (4, "segmented_twbr_n4"),
    (8, "segmented_twbr_n8"),
    (16, "segmented_twbr_n16"),
    #[cfg(feature = "segments-32")]
    (32, "segmented_twbr_n32"),
];

/// The opt-in members: generated and committed, compiled only with their feature.
const OPT_IN: &[(usize, &str, &str)] = &[(32, "segmented_twbr_n32", "segments-32")];

fn member(name: &str) -> &'static dyn DynModel {
    model(name).unwrap_or_else(|| panic!("{name} is not generated: run `cargo xtask regen`"))
}

fn defaults(info: &twbr_model::ModelInfo) -> Vec<f64> {
    info.parameters.iter().map(|p| p.default).collect()
}

fn index(info: &twbr_model::ModelInfo, name: &str) -> usize {
    info.parameters
        .iter()
        .position(|x| x.name == name)
        .unwrap_or_else(|| panic!("{} has no parameter {name}", info.name))
}

/// Largest |a − b| / max(1, |b|) over the entries.
fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / y.abs().max(1.0))
        .fold(0.0, f64::max)
}

#[test]
fn n1_has_the_names_and_defaults_of_flexible_twbr() {
    let (a, b) = (segmented_twbr_n1::INFO, flexible_twbr::INFO);
    assert_eq!(a.sizes(), b.sizes());
    let names = |s: &[twbr_model::Symbol]| s.iter().map(|x| x.name).collect::<Vec<_>>();
    assert_eq!(names(a.coordinates), names(b.coordinates));
    assert_eq!(names(a.quasi_velocities), names(b.quasi_velocities));
    assert_eq!(names(a.inputs), names(b.inputs));
    let params = |i: &twbr_model::ModelInfo| {
        i.parameters
            .iter()
            .map(|p| (p.name, p.unit, p.default))
            .collect::<Vec<_>>()
    };
    assert_eq!(params(&a), params(&b));
    assert_eq!(
        segmented_twbr_n1::Params::default().to_vector(),
        flexible_twbr::Params::default().to_vector()
    );
}

#[test]
fn n1_equals_flexible_twbr_to_1e_12() {
    let (n1, flex) = (member("segmented_twbr_n1"), model("flexible_twbr").unwrap());
    let mut rng = common::Rng::new(81);
    let mut worst = 0.0_f64;
    for _ in 0..300 {
        let (q, qr, u) = (
            rng.vec(7, -3.2, 3.2),
            rng.vec(4, -2.0, 2.0),
            rng.vec(2, -5.0, 5.0),
        );
        let p = rng.params(flex.info());
        let d = [
            rel_diff(
                n1.mass_matrix(&q, &p).unwrap().as_slice(),
                flex.mass_matrix(&q, &p).unwrap().as_slice(),
            ),
            rel_diff(
                n1.forces(&q, &qr, &p).unwrap().as_slice(),
                flex.forces(&q, &qr, &p).unwrap().as_slice(),
            ),
            rel_diff(
                n1.input_matrix(&q, &p).unwrap().as_slice(),
                flex.input_matrix(&q, &p).unwrap().as_slice(),
            ),
            rel_diff(
                n1.velocity_map(&q, &p).unwrap().as_slice(),
                flex.velocity_map(&q, &p).unwrap().as_slice(),
            ),
        ];
        let (ea, eb) = (
            n1.energy(&q, &qr, &p).unwrap(),
            flex.energy(&q, &qr, &p).unwrap(),
        );
        let e = rel_diff(
            &[ea.kinetic, ea.potential, ea.dissipation],
            &[eb.kinetic, eb.potential, eb.dissipation],
        );
        let (qd_a, qrdd_a) = n1.state_derivative(&q, &qr, &u, &p).unwrap();
        let (qd_b, qrdd_b) = flex.state_derivative(&q, &qr, &u, &p).unwrap();
        let s = rel_diff(qd_a.as_slice(), qd_b.as_slice())
            .max(rel_diff(qrdd_a.as_slice(), qrdd_b.as_slice()));
        worst = d.into_iter().chain([e, s]).fold(worst, f64::max);
    }
    assert!(
        worst <= 1e-12,
        "segmented_twbr_n1 differs from flexible_twbr by {worst:e}"
    );
}

#[test]
fn the_comparison_sees_a_changed_stiffness() {
    let (n1, flex) = (member("segmented_twbr_n1"), model("flexible_twbr").unwrap());
    let q = [0.0, 0.0, 0.3, 0.1, 0.4, 0.0, 0.0];
    let qr = [0.2, 0.1, 0.0, 0.0];
    let p = defaults(flex.info());
    let mut stiffer = p.clone();
    stiffer[index(flex.info(), "k")] *= 1.0 + 1e-9;
    let a = n1.forces(&q, &qr, &stiffer).unwrap();
    let b = flex.forces(&q, &qr, &p).unwrap();
    assert!(rel_diff(a.as_slice(), b.as_slice()) > 1e-12);
}

#[test]
fn every_member_is_generated_with_the_family_names() {
    for &(n, name) in FAMILY {
        let info = member(name).info();
        assert_eq!(info.sizes(), (6 + n, 3 + n, 2, 13 + 7 * n), "{name}");
        let q: Vec<_> = info
            .coordinates
            .iter()
            .map(|c| c.name.to_string())
            .collect();
        let mut want = vec![
            "x".to_string(),
            "y".into(),
            "alpha".into(),
            "theta_b1".into(),
        ];
        want.extend((2..n + 2).map(|i| format!("theta_b{i}")));
        want.extend(["phi_l".into(), "phi_r".into()]);
        assert_eq!(q, want, "{name}");
    }
}

#[test]
fn opt_in_members_are_generated_and_compiled_exactly_with_their_feature() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    for &(n, name, feature) in OPT_IN {
        for file in [
            format!("crates/twbr-model/ir/{name}.json"),
            format!("crates/twbr-model/src/generated/{name}.rs"),
            format!("crates/twbr-model/c/twbr_{name}.c"),
        ] {
            assert!(
                std::path::Path::new(root).join(&file).is_file(),
                "{file} is missing: run `cargo xtask regen`"
            );
        }
        let ir =
            std::fs::read_to_string(format!("{root}/crates/twbr-model/ir/{name}.json")).unwrap();
        let ir: serde_json::Value = serde_json::from_str(&ir).unwrap();
        assert_eq!(ir["model"]["cargo_feature"], feature, "{name}");
        let compiled = model(name).is_some();
        assert_eq!(
            compiled,
            FAMILY.contains(&(n, name)),
            "{name}: compiled in {compiled}, but FAMILY disagrees (feature {feature})"
        );
    }
}

#[test]
fn defaults_split_the_trunk_of_table_1() {
    for &(n, name) in FAMILY {
        let info = member(name).info();
        let p = |x: &str| info.parameters[index(info, x)].default;
        let mass: f64 = (2..n + 2).map(|i| p(&format!("m_b{i}"))).sum();
        let height: f64 = (2..n + 2).map(|i| p(&format!("h_b{i}"))).sum();
        let compliance: f64 = std::iter::once(1.0 / p("k"))
            .chain((2..=n).map(|i| 1.0 / p(&format!("k_{i}"))))
            .sum();
        assert!((mass - 10.0).abs() < 1e-12, "{name}: trunk mass {mass}");
        assert!(
            (height - 0.25).abs() < 1e-12,
            "{name}: trunk height {height}"
        );
        assert!(
            (compliance - 1.0 / 25.0).abs() < 1e-15,
            "{name}: compliance {compliance}"
        );
    }
}

/// Without roll friction (whose (15) term is a constant torque F·R_w on each wheel), the
/// upright robot at rest with relaxed springs is an equilibrium of every member, and a lean
/// of the top segment alone pulls it back through the spring of its joint.
#[test]
fn upright_is_an_equilibrium_and_springs_pull_back() {
    for &(n, name) in FAMILY {
        let m = member(name);
        let (nq, nk, nu, _) = m.info().sizes();
        let mut p = defaults(m.info());
        p[index(m.info(), "f_roll")] = 0.0;
        let (q, qr, u) = (vec![0.0; nq], vec![0.0; nk], vec![0.0; nu]);
        let (_, acc) = m.state_derivative(&q, &qr, &u, &p).unwrap();
        assert!(acc.iter().all(|a| a.abs() < 1e-12), "{name}: {acc:?}");
        // Gravity off: only the springs act. Lean the top segment by 0.01 rad.
        let mut p0 = p.clone();
        p0[index(m.info(), "g")] = 0.0;
        let mut lean = q.clone();
        lean[3 + n] = 0.01;
        let f = m.forces(&lean, &qr, &p0).unwrap();
        let top_joint = if n == 1 {
            "k".to_string()
        } else {
            format!("k_{n}")
        };
        let k_top = p[index(m.info(), &top_joint)];
        assert!(
            (f[2 + n] + k_top * 0.01).abs() < 1e-12 * k_top,
            "{name}: top pitch force {} against −k·0.01 = {}",
            f[2 + n],
            -k_top * 0.01
        );
    }
}

#[test]
fn every_member_has_a_positive_definite_mass_matrix_and_keeps_the_power_balance() {
    let mut rng = common::Rng::new(82);
    for &(_, name) in FAMILY {
        let m = member(name);
        let (nq, nk, nu, _) = m.info().sizes();
        for _ in 0..50 {
            let (q, qr, u, p) = (
                rng.vec(nq, -3.0, 3.0),
                rng.vec(nk, -2.0, 2.0),
                rng.vec(nu, -3.0, 3.0),
                rng.params(m.info()),
            );
            let mm = m.mass_matrix(&q, &p).unwrap();
            assert!(
                mm.clone().cholesky().is_some(),
                "{name}: m not positive definite"
            );
            let (qd, qrdd) = m.state_derivative(&q, &qr, &u, &p).unwrap();
            let total = |h: f64| {
                let q: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + h * b).collect();
                let qr: Vec<f64> = qr.iter().zip(&qrdd).map(|(a, b)| a + h * b).collect();
                m.energy(&q, &qr, &p).unwrap().total()
            };
            // Fourth-order central differences at h and h/2, Richardson-extrapolated; their
            // difference bounds the error of the difference quotient, which grows with the
            // fast motion of stiff models (segmented_twbr_n8: light segments, stiff joints).
            let quotient = |h: f64| {
                (-total(2.0 * h) + 8.0 * total(h) - 8.0 * total(-h) + total(-2.0 * h)) / (12.0 * h)
            };
            let (coarse, fine) = (quotient(1e-4), quotient(5e-5));
            let de_dt = (16.0 * fine - coarse) / 15.0;
            let fd_error = (coarse - fine).abs();
            let supplied = (DVector::from_column_slice(&qr).transpose()
                * m.input_matrix(&q, &p).unwrap()
                * DVector::from_column_slice(&u))[0];
            let lost = m.energy(&q, &qr, &p).unwrap().dissipation;
            let scale = de_dt.abs().max(supplied.abs()).max(lost.abs()).max(1.0);
            assert!(
                (de_dt - (supplied - lost)).abs() < 1e-8 * scale + fd_error,
                "{name}: dE/dt = {de_dt}, supplied − lost = {}",
                supplied - lost
            );
        }
    }
}
