//! The constraint checks: A (17) against q (12) and against rolling without slip
//! at the wheels' contact points of (4)–(5), the printed S (20) against A (17) and
//! against the derived Sᵀ (21), and the orientation of (18).

use super::kinematics::{contact_velocity, null_space, unit_vector, WHEELS};
use super::{dev, Samples, Verdict};
use crate::paper::section3 as s3;
use nalgebra::Vector3;

/// The model whose constraints the derivation derives from the rolling of the wheels of
/// (4)–(5) (`mdl.rolling_disc`): the reference of `eq17-rolling`.
const ROLLING_MODEL: &str = "flexible_twbr_rolling";

/// `eq17-shape`: every printed row of A (17) has one entry per coordinate of q (12).
pub(super) fn eq17_shape(c: &Samples) -> Verdict {
    let nq = c.info.coordinates.len();
    let short: Vec<String> = s3::A_PRINTED_ROW_LENGTHS
        .iter()
        .enumerate()
        .filter(|(_, &l)| l != nq)
        .map(|(i, l)| format!("row {} has {l}", i + 1))
        .collect();
    (
        short.is_empty(),
        if short.is_empty() {
            format!("every row of A (17) has {nq} entries, one per coordinate of q (12)")
        } else {
            format!(
                "A (17) multiplies q̇ with {nq} entries, but {}; read as [−sα, cα, 0, 0, 0, 0, 0]",
                short.join(", ")
            )
        },
    )
}

/// The largest slip of the wheels' contact points per unit q̇ over the null space of
/// A (17); the α̇ coefficient (in units of L_b1/2) of each wheel's forward rolling
/// condition; whether the lateral rows agree with row 1 of (17).
fn rolling_of_a(c: &Samples) -> (f64, [f64; 2], bool) {
    let mut slip: f64 = 0.0;
    let mut alpha_coef = [0.0f64; 2];
    let mut lateral_ok = true;
    for v in &c.vars {
        for n in null_space(&s3::a_matrix(v)) {
            for (pos, k) in WHEELS {
                slip = slip.max(contact_velocity(pos, k, v, &n).norm() / (1.0 + v.l_b1 + v.r_w));
            }
        }
        // The forward rolling condition of each wheel: e·v_c(q̇) = 0, e = (cα, sα, 0);
        // its α̇ coefficient in units of L_b1/2, normalised so the φ̇ coefficient is −R_w.
        let e = Vector3::new(v.alpha.cos(), v.alpha.sin(), 0.0);
        let nrm = Vector3::new(-v.alpha.sin(), v.alpha.cos(), 0.0);
        for (w, (pos, k)) in WHEELS.into_iter().enumerate() {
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
    (slip, alpha_coef, lateral_ok)
}

/// The largest slip per unit q̇ along the columns of the derived velocity map Sᵀ (21).
fn slip_of_derived(c: &Samples) -> f64 {
    let mut slip_derived: f64 = 0.0;
    for (x, v) in c.samples.iter().zip(&c.vars) {
        let st = c
            .model
            .velocity_map(c.layout.q(x), c.layout.p(x))
            .expect("sizes");
        for k in 0..st.ncols() {
            let col: [f64; 7] = std::array::from_fn(|j| st[(j, k)]);
            let n = col.iter().map(|c| c * c).sum::<f64>().sqrt().max(1e-300);
            let unit: [f64; 7] = std::array::from_fn(|j| col[j] / n);
            for (pos, w) in WHEELS {
                slip_derived = slip_derived
                    .max(contact_velocity(pos, w, v, &unit).norm() / (1.0 + v.l_b1 + v.r_w));
            }
        }
    }
    slip_derived
}

/// The same against the rolling constraints the derivation itself derives from (4)–(5)
/// (`mdl.rolling_disc`, model flexible_twbr_rolling): A (17) must annihilate that
/// model's velocity map Sᵀ if (17) is the rolling condition. None without that model.
fn a_against_rolling_model(c: &Samples) -> Option<f64> {
    twbr_model::model(ROLLING_MODEL).map(|rm| {
        let mut worst: f64 = 0.0;
        for (x, v) in c.samples.iter().zip(&c.vars) {
            let st = rm
                .velocity_map(c.layout.q(x), c.layout.p(x))
                .expect("sizes");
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
    })
}

/// `eq17-rolling`: A (17) against rolling without slip at the contact points of (4)–(5).
pub(super) fn eq17_rolling(c: &Samples) -> Verdict {
    let n = c.n;
    let (slip, alpha_coef, lateral_ok) = rolling_of_a(c);
    let slip_derived = slip_of_derived(c);
    let rolling = a_against_rolling_model(c);
    let printed_alpha = c
        .vars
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
    (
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
    )
}

/// `eq20-null-space`: A·Sᵀ = 0 for the printed S (20).
pub(super) fn eq20_null_space(c: &Samples) -> Verdict {
    let mut ast: f64 = 0.0;
    for (v, pr) in c.vars.iter().zip(&c.prints) {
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
    (
        ast < 1e-12,
        format!(
            "max |A(17)·Sᵀ(20)| relative to |A||S| over {} samples: {}",
            c.n,
            dev(ast, 1e-12)
        ),
    )
}

/// `eq20-vs-derived`: the printed S (20) against the derived velocity map Sᵀ (21).
pub(super) fn eq20_vs_derived(c: &Samples) -> Verdict {
    let mut sdev: f64 = 0.0;
    for (x, pr) in c.samples.iter().zip(&c.prints) {
        let st = c
            .model
            .velocity_map(c.layout.q(x), c.layout.p(x))
            .expect("sizes");
        let s = pr.s;
        for i in 0..4 {
            for j in 0..7 {
                sdev = sdev.max((st[(j, i)] - s[i][j]).abs() / (1.0 + s[i][j].abs()));
            }
        }
    }
    (
        sdev < 1e-12,
        format!("max relative difference between the printed S (20) and the derived Sᵀ (21) over {} samples: {}", c.n, dev(sdev, 1e-12)),
    )
}

/// `eq18-orientation`: Aᵀ q̇ (18) is only defined when the inner sizes match.
pub(super) fn eq18_orientation(_: &Samples) -> Verdict {
    let [lhs, rhs] = s3::EQ18_PRINTED;
    let defined = lhs.cols == rhs.rows;
    (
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
    )
}
