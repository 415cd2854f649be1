//! The checks of the equations of motion as printed: the shapes and units of
//! (24)–(25) and (30), SE (30) against S (20)·E (16), the angular velocity (6), and
//! the printed m (26)–(27) against T (9) and for definiteness.

use super::kinematics::{angular_velocity, kinetic_from_section3, q_dot_of};
use super::{dev, Samples, Verdict};
use crate::paper::section3 as s3;
use crate::units::Dim;
use nalgebra::{DMatrix, Vector3};

/// `eq25-top-block`: the top block of M(X)Ẋ (24) is I·q̇r; F(X)'s (25) is printed q_r.
pub(super) fn eq25_top_block(c: &Samples) -> Verdict {
    let qr_units: Vec<Dim> = c
        .info
        .quasi_velocities
        .iter()
        .map(|s| Dim::parse(s.unit).expect("unit"))
        .collect();
    let second = Dim::new(0, 0, 1);
    let units_of = |b: &str| -> Vec<Dim> {
        match b {
            "qr_dot" => qr_units.clone(),
            _ => qr_units.iter().map(|d| d.times(second)).collect(),
        }
    };
    let [top_lhs, top_rhs] = s3::EQ25_TOP_BLOCKS;
    let (ul, ur) = (units_of(top_lhs), units_of(top_rhs));
    let fmt = |u: &[Dim]| {
        u.iter()
            .map(|d| d.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    (
        ul == ur,
        format!(
            "the top block of M(X)Ẋ in (24) is I₄ₓ₄·q̇r, in [{}]; (25) prints F(X)'s top block as q_r, in [{}]{}",
            fmt(&ul),
            fmt(&ur),
            if ul == ur { "" } else { ": it must be q̇r" }
        ),
    )
}

/// `eq30-shape`: (25) G = [0₄ₓ₂; SE] is 8×2, so SE must have 8 − 4 rows; (30) prints 3.
pub(super) fn eq30_shape(c: &Samples) -> Verdict {
    let nk = c.info.quasi_velocities.len();
    let needed = s3::EQ25_G_ROWS - nk;
    (
        needed == s3::EQ30_ROWS && needed == nk,
        format!(
            "G(X) (25) is {}×2 with SE(q) below a 4×2 zero block, so SE needs {needed} rows (one per q̇r, as m is {nk}×{nk}); (30) prints SE(q)u with {} rows",
            s3::EQ25_G_ROWS,
            s3::EQ30_ROWS
        ),
    )
}

/// `eq30-vs-eq16`: the printed SE (30) against S (20)·E (16).
pub(super) fn eq30_vs_eq16(c: &Samples) -> Verdict {
    let mut worst: Vec<(usize, f64)> = Vec::new();
    for pe in &c.prints {
        let s = pe.s;
        for (i, srow) in s.iter().enumerate() {
            for (u, col) in [(0usize, 0usize), (1, 1)] {
                let se: f64 = (0..7).map(|j| srow[j] * s3::E_PRINTED_T[col][j]).sum();
                let printed = pe.se.get(i).map(|r| r[u]);
                let d = match printed {
                    Some(p) => (se - p).abs() / (1.0 + se.abs()),
                    None => se.abs().max(1e-300),
                };
                if d > 1e-12 || printed.is_none() {
                    worst.push((i + 1, d));
                }
            }
        }
    }
    let mut rows: Vec<usize> = worst.iter().map(|(i, _)| *i).collect();
    rows.sort();
    rows.dedup();
    let row3 = c.prints.first().map(|pe| {
        let s = pe.s;
        (0..7).map(|j| s[2][j] * s3::E_PRINTED_T[0][j]).sum::<f64>()
    });
    let nonzero_differs: Vec<usize> = worst
        .iter()
        .filter(|(_, d)| *d > 1e-12)
        .map(|(i, _)| *i)
        .collect();
    (
        nonzero_differs.is_empty() && rows.iter().all(|&i| i <= s3::EQ30_ROWS),
        format!(
            "S (20)·E (16) has 4 rows; the printed (30) {}{}",
            if rows.is_empty() { "matches every row".to_string() } else { format!("differs in or lacks row(s) {:?}", rows) },
            match row3 {
                Some(c) if nonzero_differs.contains(&3) => format!(
                    "; row 3 of S·E is {}(τ_l + τ_r) — the motors' reaction torque on body1 that E (16) puts on θ_b1 — where (30) prints 0; row 4 (zero) is not printed",
                    if c < 0.0 { "−" } else { "+" }
                ),
                _ => String::new(),
            }
        ),
    )
}

/// `eq6-angular-velocity`: (6) against the rotation "θ about Y, then α about Z".
pub(super) fn eq6_angular_velocity(c: &Samples) -> Verdict {
    let mut world_dev: f64 = 0.0;
    let mut body_dev: f64 = 0.0;
    let mut body_dev_x: f64 = 0.0;
    let mut body_dev_flip: f64 = 0.0;
    let mut energy_dev: f64 = 0.0;
    for v in &c.vars {
        let (w, b) = angular_velocity(v.alpha, v.theta_b1, v.alpha_dot, v.theta_b1_dot);
        let p = s3::omega(v.theta_b1, v.alpha_dot, v.theta_b1_dot);
        let p = Vector3::new(p[0], p[1], p[2]);
        let sc = 1.0 + p.norm();
        world_dev = world_dev.max((w - p).norm() / sc);
        body_dev = body_dev.max((b - p).norm() / sc);
        body_dev_x = body_dev_x.max((b[0] - p[0]).abs() / sc);
        body_dev_flip = body_dev_flip.max((Vector3::new(-b[0], b[1], b[2]) - p).norm() / sc);
        let j = Vector3::new(v.j_b1xx, v.j_b1yy, v.j_b1zz);
        let e = |x: Vector3<f64>| 0.5 * x.component_mul(&x).dot(&j);
        energy_dev = energy_dev.max((e(b) - e(p)).abs() / (1.0 + e(b).abs()));
    }
    let tol = 1e-7;
    (
        world_dev < tol || body_dev < tol,
        if world_dev < tol || body_dev < tol {
            "(6) equals the angular velocity of R = Rz(α)·Ry(θ)".to_string()
        } else {
            format!(
                "for R = Rz(α)·Ry(θ) the body-frame angular velocity is [−α̇sθ, θ̇, α̇cθ]{}; (6) prints [α̇sθ, θ̇, α̇cθ] \
                 (max deviation {}, all in the x component: {}; world frame: {}). \
                 ½ωᵀJω with the diagonal J (7) is {}, so T (8) is {}",
                if body_dev_flip < tol { "" } else { " (numerically not confirmed)" },
                dev(body_dev, tol),
                if (body_dev_x - body_dev).abs() < tol { "yes" } else { "no" },
                dev(world_dev, tol),
                if energy_dev < 1e-8 { "unchanged".to_string() } else { format!("changed by up to {energy_dev:.2}") },
                if energy_dev < 1e-8 { "not affected" } else { "affected" }
            )
        },
    )
}

/// `eq26-vs-eq9`: ½ q̇rᵀ m q̇r with the printed m (27) against T (9) from (2)–(8).
pub(super) fn eq26_vs_eq9(c: &Samples) -> Verdict {
    let mut tdev: f64 = 0.0;
    for (v, pe) in c.vars.iter().zip(&c.prints) {
        let q_dot = q_dot_of(&pe.s, v);
        let t = kinetic_from_section3(v, &q_dot);
        let m = pe.m;
        let qr = [v.r0_dot, v.alpha_dot, v.theta_b1_dot, v.theta_b2_dot];
        let tp: f64 = 0.5
            * (0..4)
                .map(|i| (0..4).map(|j| qr[i] * m[i][j] * qr[j]).sum::<f64>())
                .sum::<f64>();
        tdev = tdev.max((t - tp).abs() / t.abs().max(1e-300));
    }
    (
        tdev < 1e-6,
        format!(
            "T (9) from the printed positions (2)–(5), angular velocity (6) and inertias (7), with q̇ = Sᵀ(20)q̇r, against ½q̇rᵀ m q̇r with the printed m (27): max relative difference {} over {} samples", dev(tdev, 1e-6), c.n
        ),
    )
}

/// `eq26-positive-definite`: the printed m at every sample.
pub(super) fn eq26_positive_definite(c: &Samples) -> Verdict {
    let n = c.n;
    let not_pd = c
        .prints
        .iter()
        .filter(|pe| {
            DMatrix::from_fn(4, 4, |i, j| pe.m[i][j])
                .cholesky()
                .is_none()
        })
        .count();
    (
        not_pd == 0,
        format!(
            "the printed m (26)–(27) is positive definite at {} of {n} samples",
            n - not_pd
        ),
    )
}
