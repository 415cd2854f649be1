//! The quantities the appendix is written in, by the paper's names, mapped to
//! the model's: M_b1 → m_b1, H_b1 → h_b1, L_b1 → l_b1, R_w → r_w, F → f_roll,
//! J_b1xx → j_b1xx, …; q (12), q̇r (22) and u = (τ_l, τ_r) (16).

use crate::compare::Layout;
use twbr_model::ModelInfo;

/// The parameter names of flexible_twbr the appendix uses, in the order of
/// the model's parameter vector (docs/INTERFACES.md); a test checks this
/// against the generated `INFO`.
pub const PARAMETERS: [&str; 20] = [
    "m_b1", "m_b2", "m_w", "h_b1", "h_b2", "l_b1", "r_w", "k", "c", "g", "f_roll", "j_b1xx",
    "j_b1yy", "j_b1zz", "j_b2xx", "j_b2yy", "j_b2zz", "j_wxx", "j_wyy", "j_wzz",
];

/// Every symbol of (26)–(30), by the model's name.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[allow(missing_docs)]
pub struct Vars {
    // Table 1 and the inertias (7).
    pub m_b1: f64,
    pub m_b2: f64,
    pub m_w: f64,
    pub h_b1: f64,
    pub h_b2: f64,
    pub l_b1: f64,
    pub r_w: f64,
    pub k: f64,
    /// The waist damping: (15) and the appendix call it c, Table 1 calls it d.
    pub c: f64,
    pub g: f64,
    /// Table 1's roll friction force F.
    pub f_roll: f64,
    pub j_b1xx: f64,
    pub j_b1yy: f64,
    pub j_b1zz: f64,
    pub j_b2xx: f64,
    pub j_b2yy: f64,
    pub j_b2zz: f64,
    pub j_wxx: f64,
    pub j_wyy: f64,
    pub j_wzz: f64,
    // q (12).
    pub x: f64,
    pub y: f64,
    pub alpha: f64,
    pub theta_b1: f64,
    pub theta_b2: f64,
    pub phi_l: f64,
    pub phi_r: f64,
    // q̇r (22).
    pub r0_dot: f64,
    pub alpha_dot: f64,
    pub theta_b1_dot: f64,
    pub theta_b2_dot: f64,
    // u (16).
    pub tau_l: f64,
    pub tau_r: f64,
}

impl Vars {
    /// From q (7), q̇r (4), u (2) and the parameters given by name.
    ///
    /// # Panics
    /// When a slice is shorter than stated.
    pub fn new(q: &[f64], qr_dot: &[f64], u: &[f64], param: impl Fn(&str) -> f64) -> Vars {
        assert!(
            q.len() >= 7 && qr_dot.len() >= 4 && u.len() >= 2,
            "q needs 7, q̇r 4 and u 2 numbers"
        );
        Vars {
            m_b1: param("m_b1"),
            m_b2: param("m_b2"),
            m_w: param("m_w"),
            h_b1: param("h_b1"),
            h_b2: param("h_b2"),
            l_b1: param("l_b1"),
            r_w: param("r_w"),
            k: param("k"),
            c: param("c"),
            g: param("g"),
            f_roll: param("f_roll"),
            j_b1xx: param("j_b1xx"),
            j_b1yy: param("j_b1yy"),
            j_b1zz: param("j_b1zz"),
            j_b2xx: param("j_b2xx"),
            j_b2yy: param("j_b2yy"),
            j_b2zz: param("j_b2zz"),
            j_wxx: param("j_wxx"),
            j_wyy: param("j_wyy"),
            j_wzz: param("j_wzz"),
            x: q[0],
            y: q[1],
            alpha: q[2],
            theta_b1: q[3],
            theta_b2: q[4],
            phi_l: q[5],
            phi_r: q[6],
            r0_dot: qr_dot[0],
            alpha_dot: qr_dot[1],
            theta_b1_dot: qr_dot[2],
            theta_b2_dot: qr_dot[3],
            tau_l: u[0],
            tau_r: u[1],
        }
    }
}

/// Where each parameter of [`PARAMETERS`] sits in the model's parameter
/// vector, looked up by name (flexible_twbr only).
pub fn param_indices(info: &ModelInfo) -> Vec<(&'static str, usize)> {
    PARAMETERS
        .iter()
        .map(|&n| {
            let i = info
                .param_index(n)
                .unwrap_or_else(|| panic!("{} has no parameter {n}", info.name));
            (n, i)
        })
        .collect()
}

/// The paper's variables at a sample, with the indices of [`param_indices`].
pub fn vars_with(layout: &Layout, idx: &[(&'static str, usize)], v: &[f64]) -> Vars {
    let p = layout.p(v);
    Vars::new(layout.q(v), layout.qr_dot(v), layout.u(v), |name| {
        let (_, i) = idx
            .iter()
            .find(|(n, _)| *n == name)
            .expect("known parameter");
        p[*i]
    })
}

/// The paper's variables at a sample of flexible_twbr's space.
pub fn vars_at(info: &'static ModelInfo, v: &[f64]) -> Vars {
    vars_with(&Layout::of(info), &param_indices(info), v)
}
