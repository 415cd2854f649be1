//! The energy checks: U^G (10) against the heights of (2)–(3), Table 1's units of
//! k and d, the derived model's energies against (9)–(11), and the power balance
//! along the printed and the derived equations.

use super::kinematics::{kinetic_from_section3, q_dot_of};
use super::{dev, Samples, Verdict};
use crate::paper::section3 as s3;
use crate::units::Dim;
use nalgebra::{DMatrix, DVector};

/// `eq10-vs-positions`: (10) against the centroid heights of (2)–(3).
pub(super) fn eq10_vs_positions(c: &Samples) -> Verdict {
    let mut gdev: f64 = 0.0;
    for v in &c.vars {
        let z = v.g * (v.m_b1 * s3::r_b1(v)[2] + v.m_b2 * s3::r_b2(v)[2]);
        gdev = gdev.max((s3::u_gravity(v) - z).abs() / (1.0 + z.abs()));
    }
    (
        gdev < 1e-12,
        format!(
            "U^G (10) against g(M_b1 z_b1 + M_b2 z_b2) with the heights of (2)–(3): max relative difference {}",
            dev(gdev, 1e-12)
        ),
    )
}

/// `table1-units`: Table 1's units of k and d against the energies they enter.
pub(super) fn table1_units(c: &Samples) -> Verdict {
    let angle_rate = Dim::new(0, 0, -1); // rad/s
    let mut bad = Vec::new();
    for (symbol, name, printed, role) in s3::TABLE1_UNITS {
        let p = Dim::parse(printed).expect("Table 1 unit");
        let (got, want) = if name == "k" {
            (p, Dim::new(1, 2, -2)) // × rad² → J
        } else {
            (p.times(angle_rate).times(angle_rate), Dim::new(1, 2, -3)) // × (rad/s)² → W
        };
        if got != want {
            let model = c
                .info
                .parameters
                .iter()
                .find(|q| q.name == name)
                .map(|q| q.unit)
                .unwrap_or("?");
            let (what, kind) = role
                .split_once(", ")
                .unwrap_or((role, "a different quantity"));
            bad.push(format!(
                "Table 1 gives {symbol} in {printed}, so {what} would be in {}, but it is {kind} ({}); the model takes {name} in {model}",
                got.name(),
                want.name()
            ));
        }
    }
    (
        bad.is_empty(),
        if bad.is_empty() {
            "Table 1's units of k and d give (11) in J and (15) in W".to_string()
        } else {
            bad.join("; ")
        },
    )
}

/// `eq10-11-potential`: the derived model's U against U^G (10) + U^E (11) as printed.
pub(super) fn eq10_11_potential(c: &Samples) -> Verdict {
    let mut udev: f64 = 0.0;
    for (x, v) in c.samples.iter().zip(&c.vars) {
        let e = c
            .model
            .energy(c.layout.q(x), c.layout.qr_dot(x), c.layout.p(x))
            .expect("sizes");
        let u = s3::u_gravity(v) + s3::u_elastic(v);
        udev = udev.max((e.potential - u).abs() / (1.0 + u.abs()));
    }
    (
        udev < 1e-9,
        format!("the derived model's U against U^G (10) + U^E (11) as printed: max relative difference {}", dev(udev, 1e-9)),
    )
}

/// `eq9-model-kinetic`: the derived model's T against T (9) from the printed (2)–(8).
pub(super) fn eq9_model_kinetic(c: &Samples) -> Verdict {
    let mut kdev: f64 = 0.0;
    for ((x, v), pr) in c.samples.iter().zip(&c.vars).zip(&c.prints) {
        let e = c
            .model
            .energy(c.layout.q(x), c.layout.qr_dot(x), c.layout.p(x))
            .expect("sizes");
        let t = kinetic_from_section3(v, &q_dot_of(&pr.s, v));
        kdev = kdev.max((e.kinetic - t).abs() / (1.0 + t.abs()));
    }
    (
        kdev < 1e-6,
        format!("the derived model's T against T (9) from the printed (2)–(8) with q̇ = Sᵀ(20)q̇r: max relative difference {}", dev(kdev, 1e-6)),
    )
}

/// The largest relative error of d(T + U)/dt = q̇ᵀE(16)u − (dissipated power of (15))
/// along the printed equations (26)–(30) (`printed`), or along the derived ones.
fn power_balance_error(c: &Samples, printed: bool) -> f64 {
    let (model, layout) = (c.model, &c.layout);
    let mut worst: f64 = 0.0;
    for ((x, v), pe) in c.samples.iter().zip(&c.vars).zip(&c.prints) {
        let (q, qr, u, p) = (layout.q(x), layout.qr_dot(x), layout.u(x), layout.p(x));
        let qr_ddot: DVector<f64> = if printed {
            let m = DMatrix::from_fn(4, 4, |i, j| pe.m[i][j]);
            let rhs = DVector::from_fn(4, |i, _| {
                pe.f[i]
                    + pe.se
                        .get(i)
                        .map(|r| r[0] * u[0] + r[1] * u[1])
                        .unwrap_or(0.0)
            });
            match m.cholesky() {
                Some(c) => c.solve(&rhs),
                None => continue,
            }
        } else {
            match model.state_derivative(q, qr, u, p) {
                Ok((_, a)) => a,
                Err(_) => continue,
            }
        };
        let q_dot = q_dot_of(&pe.s, v);
        let h = 1e-6;
        let energy_at = |t: f64| {
            let qq: Vec<f64> = (0..7).map(|j| q[j] + t * q_dot[j]).collect();
            let rr: Vec<f64> = (0..4).map(|i| qr[i] + t * qr_ddot[i]).collect();
            model.energy(&qq, &rr, p).expect("sizes").total()
        };
        let de = (energy_at(h) - energy_at(-h)) / (2.0 * h);
        // Input power q̇ᵀ E u with E (16), minus the dissipated power of (15).
        let p_in: f64 = (0..7)
            .map(|j| q_dot[j] * (s3::E_PRINTED_T[0][j] * u[0] + s3::E_PRINTED_T[1][j] * u[1]))
            .sum();
        let p_d = model.energy(q, qr, p).expect("sizes").dissipation;
        let sc = de.abs() + p_in.abs() + p_d.abs();
        worst = worst.max((de - (p_in - p_d)).abs() / sc.max(1e-300));
    }
    worst
}

/// `power-balance`: along the printed equations, and along the derived ones as a control.
pub(super) fn power_balance(c: &Samples) -> Verdict {
    let (bp, bd) = (power_balance_error(c, true), power_balance_error(c, false));
    (
        bp < 1e-5,
        format!(
            "d(T+U)/dt against q̇ᵀE(16)u − (dissipated power of (15)), with T and U of (9)–(11): along the printed (26)–(30) off by up to {} of the powers involved; along the derived equations {} (the control)",
            dev(bp, 1e-5),
            dev(bd, 1e-5)
        ),
    )
}
