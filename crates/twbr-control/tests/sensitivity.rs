//! `sensitivity`: the eigenvalue derivatives against central differences of the
//! eigenvalues of A(p) − B(p)·K (re-linearised, K fixed), and the stable range at its
//! edges, on the rigid and the flexible robot.

use nalgebra::Complex;
use twbr_control::care::eigenvalues;
use twbr_control::lqr::{self, Weights};
use twbr_control::sensitivity::sensitivity;
use twbr_control::trim::{trim, TrimSpec};
use twbr_model::DynModel;

fn closed_loop_eigs(model: &dyn DynModel, p: &[f64], d: &lqr::LqrDesign) -> Vec<Complex<f64>> {
    let lin = model
        .linearize(&d.point.q, &d.point.qr_dot, &d.point.u, p)
        .unwrap();
    let k = &d.model.kept;
    let a = lin.a.select_rows(k).select_columns(k) - lin.b.select_rows(k) * &d.k;
    eigenvalues(&a)
}

fn nearest(list: &[Complex<f64>], l: Complex<f64>) -> Complex<f64> {
    *list
        .iter()
        .min_by(|a, b| (*a - l).norm().total_cmp(&(*b - l).norm()))
        .unwrap()
}

#[test]
fn eigenvalue_derivatives_match_differences_and_the_range_ends_at_instability() {
    for name in ["rigid_twbr", "flexible_twbr"] {
        let model = twbr_model::model(name).unwrap();
        let info = model.info();
        let p = info.default_params();
        let spec = TrimSpec::defaults(model, &p).unwrap();
        let point = trim(model, &p, &spec, Default::default()).unwrap().point;
        let d = lqr::design(model, &p, &point, &Weights::default(), &[]).unwrap();
        let which: Vec<usize> = ["m_w", "r_w", "g"]
            .iter()
            .chain(if name == "flexible_twbr" {
                &["k", "c", "j_b1yy"][..]
            } else {
                &[][..]
            })
            .map(|n| info.param_index(n).unwrap())
            .collect();
        let s = sensitivity(model, &p, &d, &which).unwrap();
        for ps in &s.parameters {
            let j = ps.index;
            let h = 1e-5 * p[j].abs();
            let (mut pp, mut pm) = (p.clone(), p.clone());
            pp[j] += h;
            pm[j] -= h;
            let (ep, em) = (
                closed_loop_eigs(model, &pp, &d),
                closed_loop_eigs(model, &pm, &d),
            );
            let scale = s.eigenvalues.iter().map(|l| l.norm()).fold(0.0, f64::max) / p[j].abs();
            for (l, dl) in s.eigenvalues.iter().zip(&ps.derivatives) {
                let fd = (nearest(&ep, *l) - nearest(&em, *l)) / (2.0 * h);
                assert!(
                    (fd - dl).norm() <= 1e-5 * scale.max(dl.norm()),
                    "{name} {}: ∂λ/∂p at λ = {l}: {dl} vs differences {fd}",
                    info.parameters[j].name
                );
            }
            // Just inside the stable range the loop is stable, just outside it is not.
            let max_re = |f: f64| {
                let mut q = p.clone();
                q[j] *= f;
                closed_loop_eigs(model, &q, &d)
                    .iter()
                    .map(|l| l.re)
                    .fold(f64::NEG_INFINITY, f64::max)
            };
            if let Some(up) = ps.up {
                assert!(
                    max_re(1.0 + up * 0.99) < 0.0 && max_re(1.0 + up * 1.01 + 1e-3) >= 0.0,
                    "{name} up {up}"
                );
            }
            if let Some(down) = ps.down {
                assert!(
                    max_re(1.0 - down * 0.99) < 0.0 && max_re(1.0 - down * 1.01 - 1e-3) >= 0.0,
                    "{name} down {down}"
                );
            }
            println!(
                "{name} {}: up {:?} down {:?}",
                info.parameters[j].name, ps.up, ps.down
            );
        }
    }
}
