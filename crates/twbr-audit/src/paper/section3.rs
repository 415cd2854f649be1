//! The parts of Section 3 the audit checks beyond the appendix, as printed
//! (S (20) is in the claims file, `paper/appendix.toml`):
//! positions (2)–(5), angular velocity (6), gravity (10), E (16), A (17),
//! and the printed shapes of (18), (24)–(25) and (30).

use super::vars::Vars;

/// Centroid of body1 (2), with z = 0 (READING: (1)'s z is the constant axle
/// height; (4)–(5) put the wheel centres at 0).
pub fn r_b1(v: &Vars) -> [f64; 3] {
    let (sa, ca) = v.alpha.sin_cos();
    let (s1, c1) = v.theta_b1.sin_cos();
    [
        v.x + v.h_b1 / 2.0 * s1 * ca,
        v.y + v.h_b1 / 2.0 * s1 * sa,
        v.h_b1 / 2.0 * c1,
    ]
}

/// Centroid of body2 (3), z = 0 as in [`r_b1`].
pub fn r_b2(v: &Vars) -> [f64; 3] {
    let (sa, ca) = v.alpha.sin_cos();
    let (s1, c1) = v.theta_b1.sin_cos();
    let (s2, c2) = v.theta_b2.sin_cos();
    [
        v.x + v.h_b1 * s1 * ca + v.h_b2 / 2.0 * s2 * ca,
        v.y + v.h_b1 * s1 * sa + v.h_b2 / 2.0 * s2 * sa,
        v.h_b1 * c1 + v.h_b2 / 2.0 * c2,
    ]
}

/// Left wheel centre (4). READING: printed as r_wi with L_bi; read as r_wl
/// with L_b1, the mirror image of (5).
pub fn r_wl(v: &Vars) -> [f64; 3] {
    let (sa, ca) = v.alpha.sin_cos();
    [v.x - v.l_b1 / 2.0 * sa, v.y + v.l_b1 / 2.0 * ca, 0.0]
}

/// Right wheel centre (5).
pub fn r_wr(v: &Vars) -> [f64; 3] {
    let (sa, ca) = v.alpha.sin_cos();
    [v.x + v.l_b1 / 2.0 * sa, v.y - v.l_b1 / 2.0 * ca, 0.0]
}

/// The angular velocity (6) of a part turned θ about Y, then α about Z:
/// `[α̇ sθ, θ̇, α̇ cθ]` as printed (the paper does not say in which frame).
pub fn omega(theta: f64, alpha_dot: f64, theta_dot: f64) -> [f64; 3] {
    [alpha_dot * theta.sin(), theta_dot, alpha_dot * theta.cos()]
}

/// Gravitational potential energy (10).
pub fn u_gravity(v: &Vars) -> f64 {
    v.m_b1 * v.g * v.h_b1 / 2.0 * v.theta_b1.cos()
        + v.m_b2 * v.g * (v.h_b1 * v.theta_b1.cos() + v.h_b2 / 2.0 * v.theta_b2.cos())
}

/// Elastic potential energy (11).
pub fn u_elastic(v: &Vars) -> f64 {
    v.k / 2.0 * (v.theta_b2 - v.theta_b1).powi(2)
}

/// E(q) (16): printed as a 2×7 matrix followed by ᵀ; this is that printed
/// 2×7 block (E itself is its transpose, 7×2).
pub const E_PRINTED_T: [[f64; 7]; 2] = [
    [0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 1.0],
];

/// How many entries each printed row of A (17) has: the first is one short.
pub const A_PRINTED_ROW_LENGTHS: [usize; 3] = [6, 7, 7];

/// A(q) (17), 3×7. READING: the first row is printed with six entries
/// `[−sα, cα, 0, 0, 0, 0]`; it is read as `[−sα, cα, 0, 0, 0, 0, 0]` (no
/// lateral slip of the axle centre), the only completion that is a
/// constraint on (ẋ, ẏ) alone.
pub fn a_matrix(v: &Vars) -> [[f64; 7]; 3] {
    let (sa, ca) = v.alpha.sin_cos();
    let (l, r) = (v.l_b1, v.r_w);
    [
        [-sa, ca, 0.0, 0.0, 0.0, 0.0, 0.0],
        [ca, sa, l / 2.0, 0.0, 0.0, -r, 0.0],
        [ca, sa, -l / 2.0, 0.0, 0.0, 0.0, -r],
    ]
}

/// A printed block of a block matrix or vector: its name and size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Block {
    /// What the paper writes, e.g. `q_r` or `m(q)`.
    pub name: &'static str,
    /// Rows.
    pub rows: usize,
    /// Columns.
    pub cols: usize,
}

/// (18) as printed: `A(q)ᵀ q̇ = 0`, the transposed A times q̇ (7×1).
pub const EQ18_PRINTED: [Block; 2] = [
    Block {
        name: "A(q)ᵀ",
        rows: 7,
        cols: 3,
    },
    Block {
        name: "q̇",
        rows: 7,
        cols: 1,
    },
];

/// (25) as printed: the top blocks of M(X)Ẋ (from X (23)) and of F(X).
/// `M(X)Ẋ`'s top block is I₄ₓ₄·q̇r; `F(X)`'s top block is printed `q_r`.
pub const EQ25_TOP_BLOCKS: [&str; 2] = ["qr_dot", "q_r"];

/// (25)'s stated size of G(X) (8×2, with SE(q) as its lower 4×2 block), and
/// the number of rows (30) prints for SE(q)u.
pub const EQ25_G_ROWS: usize = 8;
/// Rows of SE(q)u printed in (30).
pub const EQ30_ROWS: usize = 3;

/// Units of Table 1 as printed, for the parameters whose unit the energy
/// functions fix: (symbol, model name, printed unit, where it enters).
/// READING: Table 1's "Ns^2/rad^2" is written `N*s^2/rad^2`.
pub const TABLE1_UNITS: [(&str, &str, &str, &str); 2] = [
    (
        "k",
        "k",
        "N/rad",
        "U^E = k/2 (θ_b2 − θ_b1)² (11), an energy",
    ),
    (
        "d",
        "c",
        "N*s^2/rad^2",
        "D = c/2 (θ̇_b2 − θ̇_b1)² (15), a power",
    ),
];
