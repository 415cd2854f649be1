//! The kinematics of Section 3 the checks compute with: the rotation "θ about Y,
//! then α about Z", angular and contact-point velocities from the printed positions
//! (2)–(5), the null space of A (17), T (8)–(9) from the printed parts, q̇ = Sᵀq̇r.

use crate::paper::{section3 as s3, Vars};
use nalgebra::{DMatrix, Matrix3, Vector3};

/// A printed position of Section 3, e.g. a wheel centre (4): r(q, p).
pub(super) type Position = fn(&Vars) -> [f64; 3];

/// R = Rz(α)·Ry(θ): "θ about Y, then α about Z".
fn rotation(alpha: f64, theta: f64) -> Matrix3<f64> {
    let (sa, ca) = alpha.sin_cos();
    let (st, ct) = theta.sin_cos();
    let rz = Matrix3::new(ca, -sa, 0.0, sa, ca, 0.0, 0.0, 0.0, 1.0);
    let ry = Matrix3::new(ct, 0.0, st, 0.0, 1.0, 0.0, -st, 0.0, ct);
    rz * ry
}

/// Angular velocity of R(α + α̇t, θ + θ̇t) at t = 0, (world, body) frame,
/// from a central difference of R.
pub(super) fn angular_velocity(
    alpha: f64,
    theta: f64,
    alpha_dot: f64,
    theta_dot: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    let h = 1e-6;
    let r = rotation(alpha, theta);
    let rd = (rotation(alpha + h * alpha_dot, theta + h * theta_dot)
        - rotation(alpha - h * alpha_dot, theta - h * theta_dot))
        / (2.0 * h);
    let vee = |w: Matrix3<f64>| Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
    (vee(rd * r.transpose()), vee(r.transpose() * rd))
}

/// The variables moved along q̇ by `t` (q only).
fn moved(v: &Vars, q_dot: &[f64; 7], t: f64) -> Vars {
    Vars {
        x: v.x + t * q_dot[0],
        y: v.y + t * q_dot[1],
        alpha: v.alpha + t * q_dot[2],
        theta_b1: v.theta_b1 + t * q_dot[3],
        theta_b2: v.theta_b2 + t * q_dot[4],
        phi_l: v.phi_l + t * q_dot[5],
        phi_r: v.phi_r + t * q_dot[6],
        ..*v
    }
}

fn velocity(pos: Position, v: &Vars, q_dot: &[f64; 7]) -> Vector3<f64> {
    let h = 1e-6;
    let (a, b) = (pos(&moved(v, q_dot, h)), pos(&moved(v, q_dot, -h)));
    Vector3::new(a[0] - b[0], a[1] - b[1], a[2] - b[2]) / (2.0 * h)
}

/// The wheels: the centre position (4)–(5) and the index of the wheel's angle in q.
pub(super) const WHEELS: [(Position, usize); 2] = [(s3::r_wl, 5), (s3::r_wr, 6)];

/// Velocity of a wheel's contact point: centre velocity + ω × (−R_w ẑ).
pub(super) fn contact_velocity(
    pos: Position,
    phi_index: usize,
    v: &Vars,
    q_dot: &[f64; 7],
) -> Vector3<f64> {
    let phi = if phi_index == 5 { v.phi_l } else { v.phi_r };
    let (w, _) = angular_velocity(v.alpha, phi, q_dot[2], q_dot[phi_index]);
    velocity(pos, v, q_dot) + w.cross(&Vector3::new(0.0, 0.0, -v.r_w))
}

pub(super) fn unit_vector(j: usize) -> [f64; 7] {
    let mut e = [0.0; 7];
    e[j] = 1.0;
    e
}

/// A basis of the null space of a 3×7 matrix (eigenvectors of AᵀA with
/// eigenvalue ≈ 0).
pub(super) fn null_space(a: &[[f64; 7]; 3]) -> Vec<[f64; 7]> {
    let m = DMatrix::from_fn(3, 7, |i, j| a[i][j]);
    let ata = m.transpose() * &m;
    let eig = ata.symmetric_eigen();
    let top = eig.eigenvalues.iter().cloned().fold(0.0, f64::max);
    (0..7)
        .filter(|&k| eig.eigenvalues[k].abs() <= 1e-10 * top)
        .map(|k| {
            let mut n = [0.0; 7];
            for (j, x) in n.iter_mut().enumerate() {
                *x = eig.eigenvectors[(j, k)];
            }
            n
        })
        .collect()
}

/// Kinetic energy (8)–(9) from the printed positions (2)–(5), the printed
/// angular velocity (6) for every part (θ = φ for a wheel) and the diagonal
/// inertias (7).
pub(super) fn kinetic_from_section3(v: &Vars, q_dot: &[f64; 7]) -> f64 {
    let tt = |m: f64, pos: Position| 0.5 * m * velocity(pos, v, q_dot).norm_squared();
    let tr = |theta: f64, theta_dot: f64, j: [f64; 3]| {
        let w = s3::omega(theta, q_dot[2], theta_dot);
        0.5 * (j[0] * w[0] * w[0] + j[1] * w[1] * w[1] + j[2] * w[2] * w[2])
    };
    let jb1 = [v.j_b1xx, v.j_b1yy, v.j_b1zz];
    let jb2 = [v.j_b2xx, v.j_b2yy, v.j_b2zz];
    let jw = [v.j_wxx, v.j_wyy, v.j_wzz];
    tt(v.m_w, s3::r_wl)
        + tr(v.phi_l, q_dot[5], jw)
        + tt(v.m_w, s3::r_wr)
        + tr(v.phi_r, q_dot[6], jw)
        + tt(v.m_b1, s3::r_b1)
        + tr(v.theta_b1, q_dot[3], jb1)
        + tt(v.m_b2, s3::r_b2)
        + tr(v.theta_b2, q_dot[4], jb2)
}

/// q̇ = Sᵀ q̇r with the printed S (20).
pub(super) fn q_dot_of(s: &[[f64; 7]; 4], v: &Vars) -> [f64; 7] {
    let qr = [v.r0_dot, v.alpha_dot, v.theta_b1_dot, v.theta_b2_dot];
    let mut q = [0.0; 7];
    for (j, x) in q.iter_mut().enumerate() {
        *x = (0..4).map(|i| s[i][j] * qr[i]).sum();
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angular_velocity_of_yaw_then_pitch() {
        // Pure yaw: ω = α̇ ẑ in both frames when θ = 0.
        let (w, b) = angular_velocity(0.3, 0.0, 2.0, 0.0);
        assert!((w - Vector3::new(0.0, 0.0, 2.0)).norm() < 1e-8);
        assert!((b - Vector3::new(0.0, 0.0, 2.0)).norm() < 1e-8);
        // Body frame of Rz(α)Ry(θ): [−α̇ sθ, θ̇, α̇ cθ].
        let (t, ad, td) = (0.7f64, 1.5, -0.4);
        let (_, b) = angular_velocity(0.2, t, ad, td);
        assert!((b - Vector3::new(-ad * t.sin(), td, ad * t.cos())).norm() < 1e-8);
    }

    #[test]
    fn null_space_of_the_printed_a() {
        let v = Vars {
            alpha: 0.4,
            l_b1: 0.4,
            r_w: 0.15,
            ..Vars::default()
        };
        let a = s3::a_matrix(&v);
        let n = null_space(&a);
        assert_eq!(n.len(), 4);
        for x in &n {
            for row in &a {
                let d: f64 = row.iter().zip(x).map(|(p, q)| p * q).sum();
                assert!(d.abs() < 1e-12);
            }
        }
    }
}
