//! Equation-level checks of Section 3, each a named verdict with a summary,
//! all computed at random samples of the model's space:
//!
//! - `eq17-shape`: the printed rows of A (17) against the size of q (12);
//! - `eq17-rolling`: A (17) against rolling without slip of the wheels'
//!   contact points, from the wheel centres (4)–(5) and the wheels' rotation
//!   "φ about Y, then α about Z";
//! - `eq20-null-space`: A·Sᵀ = 0 for the printed S (20);
//! - `eq20-vs-derived`: the printed S (20) against the derived velocity map Sᵀ (21);
//! - `eq18-orientation`, `eq25-top-block`, `eq30-shape`: shapes and units of
//!   (18), (24)–(25) and (30);
//! - `eq30-vs-eq16`: the printed SE (30) against S (20) times E (16);
//! - `eq6-angular-velocity`: (6) against the rotation it describes;
//! - `eq26-vs-eq9`: ½ q̇rᵀ m q̇r with the printed m (27) against T (9) built
//!   from the printed (2)–(8);
//! - `eq26-positive-definite`: the printed m at every sample;
//! - `eq10-11-potential`, `eq9-model-kinetic`: the model's energies against
//!   (9)–(11) (a check of the derivation's inputs);
//! - `power-balance`: d(T + U)/dt = input power − dissipated power along the
//!   printed equations (26)–(30), and along the derived ones as a control.

use crate::claims::Claims;
use crate::compare::Layout;
use crate::paper::{section3 as s3, vars_at, Vars};
use crate::sampling::Sampler;
use crate::units::Dim;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// The model whose constraints the derivation derives from the rolling of the wheels of
/// (4)–(5) (`mdl.rolling_disc`): the reference of `eq17-rolling`.
const ROLLING_MODEL: &str = "flexible_twbr_rolling";

/// The claimed S (20), m (26)–(27) and SE (30) at one sample, as fixed-size
/// arrays (the suite is for flexible_twbr: 7 coordinates, 4 quasi-velocities,
/// 2 inputs); an entry not claimed is 0, an SE row not claimed is absent.
struct Printed {
    s: [[f64; 7]; 4],
    m: [[f64; 4]; 4],
    f: [f64; 4],
    se: Vec<[f64; 2]>,
}

fn printed(claims: &Claims, layout: &Layout, x: &[f64]) -> Printed {
    let s = claims.s_at(x).unwrap_or_default();
    let e = claims
        .evaluate(layout.q(x), layout.qr_dot(x), layout.p(x))
        .expect("a sample of the claims' own space");
    let at = |i: usize, j: usize| s.get(i).and_then(|r| r.get(j)).copied().unwrap_or(0.0);
    Printed {
        s: std::array::from_fn(|i| std::array::from_fn(|j| at(i, j))),
        m: std::array::from_fn(|i| std::array::from_fn(|j| e.m[i][j].unwrap_or(0.0))),
        f: std::array::from_fn(|i| e.f[i].unwrap_or(0.0)),
        se: e
            .se
            .iter()
            .map_while(|r| r.as_ref().map(|r| [r[0], r[1]]))
            .collect(),
    }
}

/// The verdict of a check.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CheckVerdict {
    /// The equation is consistent.
    Agrees,
    /// It is not.
    Differs,
}

impl CheckVerdict {
    /// `agrees` or `differs`.
    pub fn as_str(&self) -> &'static str {
        match self {
            CheckVerdict::Agrees => "agrees",
            CheckVerdict::Differs => "differs",
        }
    }
    fn of(ok: bool) -> Self {
        if ok {
            CheckVerdict::Agrees
        } else {
            CheckVerdict::Differs
        }
    }
}

/// One equation-level check.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// Its name, e.g. `eq17-rolling`.
    pub name: String,
    /// Its verdict.
    pub verdict: CheckVerdict,
    /// What was computed and found.
    pub summary: String,
}

/// A deviation for a summary: its value when it matters, else the bound it
/// is below (so that rounding noise does not change the report).
fn dev(x: f64, tol: f64) -> String {
    if x < tol {
        format!("below {tol:.0e}")
    } else {
        format!("{x:.2}")
    }
}

fn check(name: &str, ok: bool, summary: String) -> Check {
    Check {
        name: name.to_string(),
        verdict: CheckVerdict::of(ok),
        summary,
    }
}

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
fn angular_velocity(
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

fn velocity(pos: fn(&Vars) -> [f64; 3], v: &Vars, q_dot: &[f64; 7]) -> Vector3<f64> {
    let h = 1e-6;
    let (a, b) = (pos(&moved(v, q_dot, h)), pos(&moved(v, q_dot, -h)));
    Vector3::new(a[0] - b[0], a[1] - b[1], a[2] - b[2]) / (2.0 * h)
}

/// Velocity of a wheel's contact point: centre velocity + ω × (−R_w ẑ).
fn contact_velocity(
    pos: fn(&Vars) -> [f64; 3],
    phi_index: usize,
    v: &Vars,
    q_dot: &[f64; 7],
) -> Vector3<f64> {
    let phi = if phi_index == 5 { v.phi_l } else { v.phi_r };
    let (w, _) = angular_velocity(v.alpha, phi, q_dot[2], q_dot[phi_index]);
    velocity(pos, v, q_dot) + w.cross(&Vector3::new(0.0, 0.0, -v.r_w))
}

fn unit_vector(j: usize) -> [f64; 7] {
    let mut e = [0.0; 7];
    e[j] = 1.0;
    e
}

/// A basis of the null space of a 3×7 matrix (eigenvectors of AᵀA with
/// eigenvalue ≈ 0).
fn null_space(a: &[[f64; 7]; 3]) -> Vec<[f64; 7]> {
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
fn kinetic_from_section3(v: &Vars, q_dot: &[f64; 7]) -> f64 {
    let tt = |m: f64, pos: fn(&Vars) -> [f64; 3]| 0.5 * m * velocity(pos, v, q_dot).norm_squared();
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
fn q_dot_of(s: &[[f64; 7]; 4], v: &Vars) -> [f64; 7] {
    let qr = [v.r0_dot, v.alpha_dot, v.theta_b1_dot, v.theta_b2_dot];
    let mut q = [0.0; 7];
    for (j, x) in q.iter_mut().enumerate() {
        *x = (0..4).map(|i| s[i][j] * qr[i]).sum();
    }
    q
}

/// Runs every check at `n` samples of the claims' space (from `seed`), with
/// the claimed S (20), m (26)–(27) and SE (30).
pub fn run(claims: &Claims, seed: u64, n: usize) -> Vec<Check> {
    let model = claims.model;
    let space = &claims.space;
    let info = model.info();
    let layout = Layout::of(info);
    let mut rng = Sampler::for_label(seed, "checks");
    let samples = rng.samples(space, n, &[]);
    let vars: Vec<Vars> = samples.iter().map(|x| vars_at(info, x)).collect();
    let prints: Vec<Printed> = samples
        .iter()
        .map(|x| printed(claims, &layout, x))
        .collect();
    let mut out = Vec::new();

    // (17): shape.
    let nq = info.coordinates.len();
    let short: Vec<String> = s3::A_PRINTED_ROW_LENGTHS
        .iter()
        .enumerate()
        .filter(|(_, &l)| l != nq)
        .map(|(i, l)| format!("row {} has {l}", i + 1))
        .collect();
    out.push(check(
        "eq17-shape",
        short.is_empty(),
        if short.is_empty() {
            format!("every row of A (17) has {nq} entries, one per coordinate of q (12)")
        } else {
            format!(
                "A (17) multiplies q̇ with {nq} entries, but {}; read as [−sα, cα, 0, 0, 0, 0, 0]",
                short.join(", ")
            )
        },
    ));

    // (17) vs rolling without slip at the contact points of (4)–(5).
    let mut slip: f64 = 0.0;
    let mut alpha_coef = [0.0f64; 2];
    let mut lateral_ok = true;
    for v in &vars {
        for n in null_space(&s3::a_matrix(v)) {
            for (pos, k) in [(s3::r_wl as fn(&Vars) -> [f64; 3], 5), (s3::r_wr, 6)] {
                slip = slip.max(contact_velocity(pos, k, v, &n).norm() / (1.0 + v.l_b1 + v.r_w));
            }
        }
        // The forward rolling condition of each wheel: e·v_c(q̇) = 0, e = (cα, sα, 0);
        // its α̇ coefficient in units of L_b1/2, normalised so the φ̇ coefficient is −R_w.
        let e = Vector3::new(v.alpha.cos(), v.alpha.sin(), 0.0);
        let nrm = Vector3::new(-v.alpha.sin(), v.alpha.cos(), 0.0);
        for (w, (pos, k)) in [(s3::r_wl as fn(&Vars) -> [f64; 3], 5), (s3::r_wr, 6)]
            .into_iter()
            .enumerate()
        {
            let row: Vec<f64> = (0..7)
                .map(|j| e.dot(&contact_velocity(pos, k, v, &unit_vector(j))))
                .collect();
            let scale = -v.r_w / row[k];
            alpha_coef[w] = row[2] * scale / (v.l_b1 / 2.0);
            let lat: Vec<f64> = (0..7)
                .map(|j| nrm.dot(&contact_velocity(pos, k, v, &unit_vector(j))))
                .collect();
            let a1 = s3::a_matrix(v)[0];
            lateral_ok &= lat.iter().zip(a1).all(|(x, y)| (x - y).abs() < 1e-6);
        }
    }
    // The derived velocity map Sᵀ (21): do its columns roll without slip?
    let mut slip_derived: f64 = 0.0;
    for (x, v) in samples.iter().zip(&vars) {
        let st = model.velocity_map(layout.q(x), layout.p(x)).expect("sizes");
        for k in 0..st.ncols() {
            let col: [f64; 7] = std::array::from_fn(|j| st[(j, k)]);
            let n = col.iter().map(|c| c * c).sum::<f64>().sqrt().max(1e-300);
            let unit: [f64; 7] = std::array::from_fn(|j| col[j] / n);
            for (pos, w) in [(s3::r_wl as fn(&Vars) -> [f64; 3], 5), (s3::r_wr, 6)] {
                slip_derived = slip_derived
                    .max(contact_velocity(pos, w, v, &unit).norm() / (1.0 + v.l_b1 + v.r_w));
            }
        }
    }
    // The same against the rolling constraints the derivation itself derives from (4)–(5)
    // (`mdl.rolling_disc`, model flexible_twbr_rolling): A (17) must annihilate that
    // model's velocity map Sᵀ if (17) is the rolling condition.
    let rolling = twbr_model::model(ROLLING_MODEL).map(|rm| {
        let mut worst: f64 = 0.0;
        for (x, v) in samples.iter().zip(&vars) {
            let st = rm.velocity_map(layout.q(x), layout.p(x)).expect("sizes");
            for ar in &s3::a_matrix(v) {
                for k in 0..st.ncols() {
                    let dot: f64 = (0..7).map(|j| ar[j] * st[(j, k)]).sum();
                    let norm = ar.iter().map(|x| x.abs()).sum::<f64>()
                        * (0..7).map(|j| st[(j, k)].abs()).sum::<f64>();
                    worst = worst.max(dot.abs() / norm.max(1e-300));
                }
            }
        }
        worst
    });
    let printed_alpha = vars
        .first()
        .map(|v| {
            let a = s3::a_matrix(v);
            [a[1][2] / (v.l_b1 / 2.0), a[2][2] / (v.l_b1 / 2.0)]
        })
        .unwrap_or([0.0; 2]);
    let swapped = alpha_coef[0] * printed_alpha[0] < 0.0 && alpha_coef[1] * printed_alpha[1] < 0.0;
    let sgn = |x: f64| if x >= 0.0 { "+ " } else { "− " };
    let rolling_ok = rolling.is_none_or(|r| r < 1e-12);
    let rolling_text = match rolling {
        Some(r) => format!(
            "against the rolling constraints derived from (4)–(5) by the derivation (the velocity map Sᵀ of model {ROLLING_MODEL}, mdl.rolling_disc), max |A(17)·Sᵀ| relative to |A||S| over {n} samples: {}; ",
            dev(r, 1e-12)
        ),
        None => String::new(),
    };
    out.push(check(
        "eq17-rolling",
        slip < 1e-6 && rolling_ok,
        format!(
            "{rolling_text}with q̇ in the null space of A (17), the wheel contact points of (4)–(5) slip at up to {} m/s per unit q̇; \
             rolling without slip gives cα ẋ + sα ẏ {}(L_b1/2)α̇ − R_w φ̇_l = 0 and cα ẋ + sα ẏ {}(L_b1/2)α̇ − R_w φ̇_r = 0, \
             while (17) prints {}(L_b1/2)α̇ with φ̇_l and {}(L_b1/2)α̇ with φ̇_r{}; lateral rows {}",
            dev(slip, 1e-6),
            sgn(alpha_coef[0]),
            sgn(alpha_coef[1]),
            sgn(printed_alpha[0]),
            sgn(printed_alpha[1]),
            if slip < 1e-6 { String::new() } else {
                format!(
                    ": {}; the derived velocity map Sᵀ (21), built from (17), {}",
                    if swapped {
                        "rows 2 and 3 of A (17) swap the wheels of (4)–(5) (equivalently, (4) and (5) swap l and r)"
                    } else {
                        "rows 2 and 3 of A (17) are not the rolling conditions of (4)–(5)"
                    },
                    if slip_derived < 1e-6 { "rolls without slip".to_string() } else { format!("slips likewise (up to {} m/s per unit q̇)", dev(slip_derived, 1e-6)) }
                )
            },
            if lateral_ok { "agree with row 1 of (17)" } else { "differ from row 1 of (17)" },
        ),
    ));

    // A·Sᵀ = 0 for the printed S (20).
    let mut ast: f64 = 0.0;
    for (v, pr) in vars.iter().zip(&prints) {
        let (a, s) = (s3::a_matrix(v), pr.s);
        for ar in &a {
            for sr in &s {
                let dot: f64 = (0..7).map(|j| ar[j] * sr[j]).sum();
                let norm = ar.iter().map(|x| x.abs()).sum::<f64>()
                    * sr.iter().map(|x| x.abs()).sum::<f64>();
                ast = ast.max(dot.abs() / norm);
            }
        }
    }
    out.push(check(
        "eq20-null-space",
        ast < 1e-12,
        format!(
            "max |A(17)·Sᵀ(20)| relative to |A||S| over {n} samples: {}",
            dev(ast, 1e-12)
        ),
    ));

    // Printed S (20) vs the derived velocity map Sᵀ (21).
    let mut sdev: f64 = 0.0;
    for (x, pr) in samples.iter().zip(&prints) {
        let st = model.velocity_map(layout.q(x), layout.p(x)).expect("sizes");
        let s = pr.s;
        for i in 0..4 {
            for j in 0..7 {
                sdev = sdev.max((st[(j, i)] - s[i][j]).abs() / (1.0 + s[i][j].abs()));
            }
        }
    }
    out.push(check(
        "eq20-vs-derived",
        sdev < 1e-12,
        format!("max relative difference between the printed S (20) and the derived Sᵀ (21) over {n} samples: {}", dev(sdev, 1e-12)),
    ));

    // (18): Aᵀ q̇ is only defined when the inner sizes match.
    let [lhs, rhs] = s3::EQ18_PRINTED;
    let defined = lhs.cols == rhs.rows;
    out.push(check(
        "eq18-orientation",
        defined,
        format!(
            "(18) prints {}·{}: a {}×{} times a {}×{} matrix is {}; A q̇ (3×7 times 7×1) is the constraint (13)'s Aᵀλ goes with",
            lhs.name,
            rhs.name,
            lhs.rows,
            lhs.cols,
            rhs.rows,
            rhs.cols,
            if defined { "defined" } else { "not defined" }
        ),
    ));

    // (24)–(25): the top block of M(X)Ẋ is I·q̇r; F(X)'s is printed q_r.
    let qr_units: Vec<Dim> = info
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
    out.push(check(
        "eq25-top-block",
        ul == ur,
        format!(
            "the top block of M(X)Ẋ in (24) is I₄ₓ₄·q̇r, in [{}]; (25) prints F(X)'s top block as q_r, in [{}]{}",
            fmt(&ul),
            fmt(&ur),
            if ul == ur { "" } else { ": it must be q̇r" }
        ),
    ));

    // (25) G = [0₄ₓ₂; SE] is 8×2, so SE must have 8 − 4 rows; (30) prints 3.
    let nk = info.quasi_velocities.len();
    let needed = s3::EQ25_G_ROWS - nk;
    out.push(check(
        "eq30-shape",
        needed == s3::EQ30_ROWS && needed == nk,
        format!(
            "G(X) (25) is {}×2 with SE(q) below a 4×2 zero block, so SE needs {needed} rows (one per q̇r, as m is {nk}×{nk}); (30) prints SE(q)u with {} rows",
            s3::EQ25_G_ROWS,
            s3::EQ30_ROWS
        ),
    ));

    // (30) vs S (20)·E (16).
    let mut worst: Vec<(usize, f64)> = Vec::new();
    for pe in &prints {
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
    let row3 = prints.first().map(|pe| {
        let s = pe.s;
        (0..7).map(|j| s[2][j] * s3::E_PRINTED_T[0][j]).sum::<f64>()
    });
    let nonzero_differs: Vec<usize> = worst
        .iter()
        .filter(|(_, d)| *d > 1e-12)
        .map(|(i, _)| *i)
        .collect();
    out.push(check(
        "eq30-vs-eq16",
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
    ));

    // (6) vs the rotation "θ about Y, then α about Z".
    let mut world_dev: f64 = 0.0;
    let mut body_dev: f64 = 0.0;
    let mut body_dev_x: f64 = 0.0;
    let mut body_dev_flip: f64 = 0.0;
    let mut energy_dev: f64 = 0.0;
    for v in &vars {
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
    out.push(check(
        "eq6-angular-velocity",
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
    ));

    // ½ q̇rᵀ m q̇r with the printed m (27) vs T (9) from (2)–(8).
    let mut tdev: f64 = 0.0;
    for (v, pe) in vars.iter().zip(&prints) {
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
    out.push(check(
        "eq26-vs-eq9",
        tdev < 1e-6,
        format!(
            "T (9) from the printed positions (2)–(5), angular velocity (6) and inertias (7), with q̇ = Sᵀ(20)q̇r, against ½q̇rᵀ m q̇r with the printed m (27): max relative difference {} over {n} samples", dev(tdev, 1e-6)
        ),
    ));

    // Printed m positive definite.
    let mut not_pd = 0;
    for pe in &prints {
        let m = pe.m;
        let mm = DMatrix::from_fn(4, 4, |i, j| m[i][j]);
        if mm.cholesky().is_none() {
            not_pd += 1;
        }
    }
    out.push(check(
        "eq26-positive-definite",
        not_pd == 0,
        format!(
            "the printed m (26)–(27) is positive definite at {} of {n} samples",
            n - not_pd
        ),
    ));

    // (10) against the centroid heights of (2)–(3).
    let mut gdev: f64 = 0.0;
    for v in &vars {
        let z = v.g * (v.m_b1 * s3::r_b1(v)[2] + v.m_b2 * s3::r_b2(v)[2]);
        gdev = gdev.max((s3::u_gravity(v) - z).abs() / (1.0 + z.abs()));
    }
    out.push(check(
        "eq10-vs-positions",
        gdev < 1e-12,
        format!(
            "U^G (10) against g(M_b1 z_b1 + M_b2 z_b2) with the heights of (2)–(3): max relative difference {}",
            dev(gdev, 1e-12)
        ),
    ));

    // Table 1's units of k and d against the energies they enter.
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
            let model = info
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
    out.push(check(
        "table1-units",
        bad.is_empty(),
        if bad.is_empty() {
            "Table 1's units of k and d give (11) in J and (15) in W".to_string()
        } else {
            bad.join("; ")
        },
    ));

    // The model's energies against (9)–(11).
    let mut udev: f64 = 0.0;
    let mut kdev: f64 = 0.0;
    for ((x, v), pr) in samples.iter().zip(&vars).zip(&prints) {
        let e = model
            .energy(layout.q(x), layout.qr_dot(x), layout.p(x))
            .expect("sizes");
        let u = s3::u_gravity(v) + s3::u_elastic(v);
        udev = udev.max((e.potential - u).abs() / (1.0 + u.abs()));
        let t = kinetic_from_section3(v, &q_dot_of(&pr.s, v));
        kdev = kdev.max((e.kinetic - t).abs() / (1.0 + t.abs()));
    }
    out.push(check(
        "eq10-11-potential",
        udev < 1e-9,
        format!("the derived model's U against U^G (10) + U^E (11) as printed: max relative difference {}", dev(udev, 1e-9)),
    ));
    out.push(check(
        "eq9-model-kinetic",
        kdev < 1e-6,
        format!("the derived model's T against T (9) from the printed (2)–(8) with q̇ = Sᵀ(20)q̇r: max relative difference {}", dev(kdev, 1e-6)),
    ));

    // Power balance along the printed and the derived equations.
    let balance = |printed: bool| -> f64 {
        let mut worst: f64 = 0.0;
        for ((x, v), pe) in samples.iter().zip(&vars).zip(&prints) {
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
    };
    let (bp, bd) = (balance(true), balance(false));
    out.push(check(
        "power-balance",
        bp < 1e-5,
        format!(
            "d(T+U)/dt against q̇ᵀE(16)u − (dissipated power of (15)), with T and U of (9)–(11): along the printed (26)–(30) off by up to {} of the powers involved; along the derived equations {} (the control)",
            dev(bp, 1e-5),
            dev(bd, 1e-5)
        ),
    ));
    out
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
