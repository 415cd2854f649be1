//! The former Rust transcription of the appendix (26)–(30), term by term —
//! retired: the appendix is now `crates/twbr-audit/src/paper/appendix.toml`. It is kept here,
//! test-only, so that `tests/claims_vs_rust.rs` can show the claims file and
//! it agree term by term at random states; it is not a source of truth.
//!
//! Each [`Term`] is one labelled unit of a printed entry: the printed
//! summands are numbered 1, 2, … in print order; a printed bracket of terms
//! with different state dependence that multiplies a common factor is split
//! into parts a, b, … with the factor distributed (f3 term 2 is
//! "[(…)sθb1 + (…)sθb2]·α̇²cθb1", parts 2a and 2b), and f2, printed as one
//! bracket times α̇, has the α̇ distributed over its five summands. Sums of
//! parameters that multiply one state function stay one term. Nothing is
//! corrected: every reading of a misprint is marked `READING` here and listed
//! in the claims file's `[[readings]]`.

use twbr_audit::paper::Vars;

/// One printed term.
#[derive(Clone, Copy)]
pub struct Term {
    /// The entry it belongs to, e.g. `f3`.
    pub entry: &'static str,
    /// Its label within the entry, e.g. `5` or `2b`.
    pub label: &'static str,
    /// Its LaTeX, as printed (with the factor distributed for a part).
    pub latex: &'static str,
    /// Its value.
    pub eval: fn(&Vars) -> f64,
}

impl std::fmt::Debug for Term {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} term {}: {}", self.entry, self.label, self.latex)
    }
}

/// One printed entry of (26)–(30).
#[derive(Debug, Clone, Copy)]
pub struct PrintedEntry {
    /// Entry name, e.g. `m13`.
    pub name: &'static str,
    /// The equation it is printed in.
    pub equation: &'static str,
    /// The whole entry as printed (LaTeX, line breaks removed).
    pub latex: &'static str,
}

/// The entries the appendix prints, in the audit's order. m12, m23 and m24
/// are printed as 0 in (26); se3 is the third (last) printed row of (30); se4
/// is not printed, so it is absent here.
pub const ENTRIES: &[PrintedEntry] = &[
    PrintedEntry {
        name: "m11",
        equation: "(27)",
        latex: r"M_{b_1} + M_{b_2} + 2M_w + 2J_{wyy} / R_w^{2}",
    },
    PrintedEntry {
        name: "m12",
        equation: "(26)",
        latex: "0",
    },
    // READING: printed "m_{13} \frac{…}{4}c\theta_{b_1}" without "=".
    PrintedEntry {
        name: "m13",
        equation: "(27)",
        latex: r"\frac{M_{b_1} H_{b_1} + 2M_{b_2} H_{b_1}}{4} c\theta_{b_1}",
    },
    PrintedEntry {
        name: "m14",
        equation: "(27)",
        latex: r"\frac{M_{b_2}H_{b_2}}{4}c\theta_{b_2}",
    },
    PrintedEntry {
        name: "m22",
        equation: "(27)",
        latex: r"(M_{w}L_{b_1}^2 + J_{wxx} + J_{b_1zz} + J_{b_2zz} + \frac{J_{wyy}L_{b_1}^2}{2R_w^2}) + (\frac{M_{b_2}H_{b_2}^2}{4} + J_{b_2xx} - J_{b_2zz})\sin^2\theta_{b_2} + (\frac{M_{b_1}H_{b_1}^2}{4} + J_{b_1xx} + M_{b_2}H_{b_1}^2 - J_{b_1zz})\sin^2\theta_{b_1} + \frac{M_{b_2}H_{b_1}H_{b_2}}{2}\sin\theta_{b_1}\sin\theta_{b_2}",
    },
    PrintedEntry {
        name: "m23",
        equation: "(26)",
        latex: "0",
    },
    PrintedEntry {
        name: "m24",
        equation: "(26)",
        latex: "0",
    },
    // READING: printed "J_{b_1y}", read as J_{b_1yy}.
    PrintedEntry {
        name: "m33",
        equation: "(27)",
        latex: r"\frac{M_{b_1}H_{b_1}^2}{4} + J_{b_1y} + M_{b_2}H_{b_1}^2",
    },
    PrintedEntry {
        name: "m34",
        equation: "(27)",
        latex: r"\frac{M_{b_2}H_{b_1}H_{b_2}}{4}c(\theta_{b_2}-\theta_{b_1})",
    },
    PrintedEntry {
        name: "m44",
        equation: "(27)",
        latex: r"\frac{M_{b_2}H_{b_2}^2+4J_{b_2yy}}{4}",
    },
    PrintedEntry {
        name: "f1",
        equation: "(29)",
        latex: r"\frac{M_{b_1}H_{b_1} + 2M_{b_2}H_{b_1}}{4}(\dot{\theta}_{b_1}^2 s\theta_{b_1} + \dot{\alpha}^2 s\theta_{b_1}) + \frac{M_{b_2}H_{b_2}}{4}(\dot{\theta}_{b_2}^2 s\theta_{b_2} + \dot{\alpha}^2 s\theta_{b_2}) - \frac{2F}{R_w}",
    },
    // READING: the printed "\n" inside f2 are line breaks of the typesetting.
    PrintedEntry {
        name: "f2",
        equation: "(29)",
        latex: r"[(-\frac{M_{b_1} + 4M_{b_2}}{4}H_{b_1}^2 - J_{b_1xx} + J_{b_1zz})\dot{\theta}_{b_1}\sin 2\theta_{b_1} - \frac{M_{b_2}H_{b_1}H_{b_2}}{2}\dot{\theta}_{b_1}\cos \theta_{b_1}\sin \theta_{b_2} - (\frac{M_{b_2}H_{b_2}^2}{4} + J_{b_2xx} - J_{b_2zz})\dot{\theta}_{b_2}\sin 2\theta_{b_2} - \frac{M_{b_2}H_{b_1}H_{b_2}}{2}\dot{\theta}_{b_2}\sin \theta_{b_1}\cos \theta_{b_2} - \dot{\alpha}(\frac{M_{b_1}H_{b_1} + 2M_{b_2}H_{b_1}}{4}s\theta_{b_1} + \frac{M_{b_2}H_{b_2}}{4}s\theta_{b_2})]\dot{\alpha}",
    },
    PrintedEntry {
        name: "f3",
        equation: "(29)",
        latex: r"\frac{M_{b_{2}}H_{b_{1}}H_{b_{2}}}{4}\dot{\theta}_{b_{2}}^{2}\sin(\theta_{b_{2}}-\theta_{b_{1}})+[(\frac{M_{b_{1}}H_{b_{1}}^{2}}{4}+J_{b_{1}xx}+M_{b_{2}}H_{b_{1}}^{2}-J_{b_{1}zz})\sin\theta_{b_{1}} + \frac{M_{b_{2}}H_{b_{1}}H_{b_{2}}}{4}\sin\theta_{b_{2}}]\dot{\alpha}^{2}\cos\theta_{b_{1}} + \frac{M_{b_{1}}+2M_{b_{2}}}{2}gH_{b_{1}}\sin\theta_{b_{1}}-k(\theta_{b_{1}}-\theta_{b_{2}})-c(\dot{\theta}_{b_{2}}-\dot{\theta}_{b_{1}})",
    },
    PrintedEntry {
        name: "f4",
        equation: "(29)",
        latex: r"[(\frac{M_{b_{2}}H_{b_{2}}^{2}}{4} + J_{b_{2}xx} - J_{b_{2}zz}) \sin \theta_{b_{2}} + \frac{M_{b_{2}}H_{b_{1}}H_{b_{2}}}{4} \sin \theta_{b_{1}}] \dot{\alpha}^{2} \cos \theta_{b_{2}} + \frac{M_{b_{2}}gH_{b_{2}}}{2} \sin \theta_{b_{2}} - k(\theta_{b_{2}} - \theta_{b_{1}}) - c(\dot{\theta}_{b_{2}} - \dot{\theta}_{b_{1}}) - \frac{M_{b_{2}}H_{b_{1}}H_{b_{2}}}{4} \dot{\theta}_{b_{1}}^{2} \sin(\theta_{b_{2}} - \theta_{b_{1}})",
    },
    // READING: τ_1 is read as τ_l; L_{b_1}/2R_w as L_{b_1}/(2R_w).
    PrintedEntry {
        name: "se1",
        equation: "(30)",
        latex: r"(1/R_{w})(\tau_{1} + \tau_{r})",
    },
    PrintedEntry {
        name: "se2",
        equation: "(30)",
        latex: r"(L_{b_1}/2R_{w})\tau_{1} - (L_{b_1}/2R_{w})\tau_{r}",
    },
    // READING: (30) prints three rows for a 4-row SE; the third, "0", is read as se3.
    PrintedEntry {
        name: "se3",
        equation: "(30)",
        latex: "0",
    },
];

fn sq(x: f64) -> f64 {
    x * x
}

/// Every printed term, entry by entry, in print order.
pub const TERMS: &[Term] = &[
    // ---- (27) m11 -------------------------------------------------------------------------
    Term {
        entry: "m11",
        label: "1",
        latex: r"M_{b_1}",
        eval: |v| v.m_b1,
    },
    Term {
        entry: "m11",
        label: "2",
        latex: r"M_{b_2}",
        eval: |v| v.m_b2,
    },
    Term {
        entry: "m11",
        label: "3",
        latex: r"2M_w",
        eval: |v| 2.0 * v.m_w,
    },
    Term {
        entry: "m11",
        label: "4",
        latex: r"2J_{wyy}/R_w^{2}",
        eval: |v| 2.0 * v.j_wyy / sq(v.r_w),
    },
    // ---- (27) m13 (READING: "=" missing after m13) -------------------------------------------
    Term {
        entry: "m13",
        label: "1",
        latex: r"\frac{M_{b_1}H_{b_1}+2M_{b_2}H_{b_1}}{4}c\theta_{b_1}",
        eval: |v| (v.m_b1 * v.h_b1 + 2.0 * v.m_b2 * v.h_b1) / 4.0 * v.theta_b1.cos(),
    },
    // ---- (27) m14 ---------------------------------------------------------------------------
    Term {
        entry: "m14",
        label: "1",
        latex: r"\frac{M_{b_2}H_{b_2}}{4}c\theta_{b_2}",
        eval: |v| v.m_b2 * v.h_b2 / 4.0 * v.theta_b2.cos(),
    },
    // ---- (27) m22: term 1 is a parenthesised group of five constants -------------------------
    Term {
        entry: "m22",
        label: "1a",
        latex: r"M_{w}L_{b_1}^2",
        eval: |v| v.m_w * sq(v.l_b1),
    },
    Term {
        entry: "m22",
        label: "1b",
        latex: r"J_{wxx}",
        eval: |v| v.j_wxx,
    },
    Term {
        entry: "m22",
        label: "1c",
        latex: r"J_{b_1zz}",
        eval: |v| v.j_b1zz,
    },
    Term {
        entry: "m22",
        label: "1d",
        latex: r"J_{b_2zz}",
        eval: |v| v.j_b2zz,
    },
    Term {
        entry: "m22",
        label: "1e",
        latex: r"\frac{J_{wyy}L_{b_1}^2}{2R_w^2}",
        eval: |v| v.j_wyy * sq(v.l_b1) / (2.0 * sq(v.r_w)),
    },
    Term {
        entry: "m22",
        label: "2",
        latex: r"(\frac{M_{b_2}H_{b_2}^2}{4}+J_{b_2xx}-J_{b_2zz})\sin^2\theta_{b_2}",
        eval: |v| (v.m_b2 * sq(v.h_b2) / 4.0 + v.j_b2xx - v.j_b2zz) * sq(v.theta_b2.sin()),
    },
    Term {
        entry: "m22",
        label: "3",
        latex: r"(\frac{M_{b_1}H_{b_1}^2}{4}+J_{b_1xx}+M_{b_2}H_{b_1}^2-J_{b_1zz})\sin^2\theta_{b_1}",
        eval: |v| {
            (v.m_b1 * sq(v.h_b1) / 4.0 + v.j_b1xx + v.m_b2 * sq(v.h_b1) - v.j_b1zz)
                * sq(v.theta_b1.sin())
        },
    },
    Term {
        entry: "m22",
        label: "4",
        latex: r"\frac{M_{b_2}H_{b_1}H_{b_2}}{2}\sin\theta_{b_1}\sin\theta_{b_2}",
        eval: |v| v.m_b2 * v.h_b1 * v.h_b2 / 2.0 * v.theta_b1.sin() * v.theta_b2.sin(),
    },
    // ---- (27) m33 (READING: "J_{b_1y}" read as J_{b_1yy}) ------------------------------------
    Term {
        entry: "m33",
        label: "1",
        latex: r"\frac{M_{b_1}H_{b_1}^2}{4}",
        eval: |v| v.m_b1 * sq(v.h_b1) / 4.0,
    },
    Term {
        entry: "m33",
        label: "2",
        latex: r"J_{b_1y}",
        eval: |v| v.j_b1yy,
    },
    Term {
        entry: "m33",
        label: "3",
        latex: r"M_{b_2}H_{b_1}^2",
        eval: |v| v.m_b2 * sq(v.h_b1),
    },
    // ---- (27) m34, m44 ----------------------------------------------------------------------
    Term {
        entry: "m34",
        label: "1",
        latex: r"\frac{M_{b_2}H_{b_1}H_{b_2}}{4}c(\theta_{b_2}-\theta_{b_1})",
        eval: |v| v.m_b2 * v.h_b1 * v.h_b2 / 4.0 * (v.theta_b2 - v.theta_b1).cos(),
    },
    Term {
        entry: "m44",
        label: "1",
        latex: r"\frac{M_{b_2}H_{b_2}^2+4J_{b_2yy}}{4}",
        eval: |v| (v.m_b2 * sq(v.h_b2) + 4.0 * v.j_b2yy) / 4.0,
    },
    // ---- (29) f1 ----------------------------------------------------------------------------
    Term {
        entry: "f1",
        label: "1a",
        latex: r"\frac{M_{b_1}H_{b_1}+2M_{b_2}H_{b_1}}{4}\dot{\theta}_{b_1}^2 s\theta_{b_1}",
        eval: |v| {
            (v.m_b1 * v.h_b1 + 2.0 * v.m_b2 * v.h_b1) / 4.0 * sq(v.theta_b1_dot) * v.theta_b1.sin()
        },
    },
    Term {
        entry: "f1",
        label: "1b",
        latex: r"\frac{M_{b_1}H_{b_1}+2M_{b_2}H_{b_1}}{4}\dot{\alpha}^2 s\theta_{b_1}",
        eval: |v| {
            (v.m_b1 * v.h_b1 + 2.0 * v.m_b2 * v.h_b1) / 4.0 * sq(v.alpha_dot) * v.theta_b1.sin()
        },
    },
    Term {
        entry: "f1",
        label: "2a",
        latex: r"\frac{M_{b_2}H_{b_2}}{4}\dot{\theta}_{b_2}^2 s\theta_{b_2}",
        eval: |v| v.m_b2 * v.h_b2 / 4.0 * sq(v.theta_b2_dot) * v.theta_b2.sin(),
    },
    Term {
        entry: "f1",
        label: "2b",
        latex: r"\frac{M_{b_2}H_{b_2}}{4}\dot{\alpha}^2 s\theta_{b_2}",
        eval: |v| v.m_b2 * v.h_b2 / 4.0 * sq(v.alpha_dot) * v.theta_b2.sin(),
    },
    Term {
        entry: "f1",
        label: "3",
        latex: r"-\frac{2F}{R_w}",
        eval: |v| -2.0 * v.f_roll / v.r_w,
    },
    // ---- (29) f2 = [five summands]·α̇, the α̇ distributed (READING: "\n" are line breaks) ------
    Term {
        entry: "f2",
        label: "1",
        latex: r"(-\frac{M_{b_1}+4M_{b_2}}{4}H_{b_1}^2-J_{b_1xx}+J_{b_1zz})\dot{\theta}_{b_1}\sin 2\theta_{b_1}\,\dot{\alpha}",
        eval: |v| {
            (-(v.m_b1 + 4.0 * v.m_b2) / 4.0 * sq(v.h_b1) - v.j_b1xx + v.j_b1zz)
                * v.theta_b1_dot
                * (2.0 * v.theta_b1).sin()
                * v.alpha_dot
        },
    },
    Term {
        entry: "f2",
        label: "2",
        latex: r"-\frac{M_{b_2}H_{b_1}H_{b_2}}{2}\dot{\theta}_{b_1}\cos\theta_{b_1}\sin\theta_{b_2}\,\dot{\alpha}",
        eval: |v| {
            -v.m_b2 * v.h_b1 * v.h_b2 / 2.0
                * v.theta_b1_dot
                * v.theta_b1.cos()
                * v.theta_b2.sin()
                * v.alpha_dot
        },
    },
    Term {
        entry: "f2",
        label: "3",
        latex: r"-(\frac{M_{b_2}H_{b_2}^2}{4}+J_{b_2xx}-J_{b_2zz})\dot{\theta}_{b_2}\sin 2\theta_{b_2}\,\dot{\alpha}",
        eval: |v| {
            -(v.m_b2 * sq(v.h_b2) / 4.0 + v.j_b2xx - v.j_b2zz)
                * v.theta_b2_dot
                * (2.0 * v.theta_b2).sin()
                * v.alpha_dot
        },
    },
    Term {
        entry: "f2",
        label: "4",
        latex: r"-\frac{M_{b_2}H_{b_1}H_{b_2}}{2}\dot{\theta}_{b_2}\sin\theta_{b_1}\cos\theta_{b_2}\,\dot{\alpha}",
        eval: |v| {
            -v.m_b2 * v.h_b1 * v.h_b2 / 2.0
                * v.theta_b2_dot
                * v.theta_b1.sin()
                * v.theta_b2.cos()
                * v.alpha_dot
        },
    },
    Term {
        entry: "f2",
        label: "5a",
        latex: r"-\dot{\alpha}\,\frac{M_{b_1}H_{b_1}+2M_{b_2}H_{b_1}}{4}s\theta_{b_1}\,\dot{\alpha}",
        eval: |v| {
            -v.alpha_dot * (v.m_b1 * v.h_b1 + 2.0 * v.m_b2 * v.h_b1) / 4.0
                * v.theta_b1.sin()
                * v.alpha_dot
        },
    },
    Term {
        entry: "f2",
        label: "5b",
        latex: r"-\dot{\alpha}\,\frac{M_{b_2}H_{b_2}}{4}s\theta_{b_2}\,\dot{\alpha}",
        eval: |v| -v.alpha_dot * v.m_b2 * v.h_b2 / 4.0 * v.theta_b2.sin() * v.alpha_dot,
    },
    // ---- (29) f3 ----------------------------------------------------------------------------
    Term {
        entry: "f3",
        label: "1",
        latex: r"\frac{M_{b_2}H_{b_1}H_{b_2}}{4}\dot{\theta}_{b_2}^{2}\sin(\theta_{b_2}-\theta_{b_1})",
        eval: |v| {
            v.m_b2 * v.h_b1 * v.h_b2 / 4.0 * sq(v.theta_b2_dot) * (v.theta_b2 - v.theta_b1).sin()
        },
    },
    Term {
        entry: "f3",
        label: "2a",
        latex: r"(\frac{M_{b_1}H_{b_1}^{2}}{4}+J_{b_1xx}+M_{b_2}H_{b_1}^{2}-J_{b_1zz})\sin\theta_{b_1}\,\dot{\alpha}^{2}\cos\theta_{b_1}",
        eval: |v| {
            (v.m_b1 * sq(v.h_b1) / 4.0 + v.j_b1xx + v.m_b2 * sq(v.h_b1) - v.j_b1zz)
                * v.theta_b1.sin()
                * sq(v.alpha_dot)
                * v.theta_b1.cos()
        },
    },
    Term {
        entry: "f3",
        label: "2b",
        latex: r"\frac{M_{b_2}H_{b_1}H_{b_2}}{4}\sin\theta_{b_2}\,\dot{\alpha}^{2}\cos\theta_{b_1}",
        eval: |v| {
            v.m_b2 * v.h_b1 * v.h_b2 / 4.0 * v.theta_b2.sin() * sq(v.alpha_dot) * v.theta_b1.cos()
        },
    },
    Term {
        entry: "f3",
        label: "3",
        latex: r"\frac{M_{b_1}+2M_{b_2}}{2}gH_{b_1}\sin\theta_{b_1}",
        eval: |v| (v.m_b1 + 2.0 * v.m_b2) / 2.0 * v.g * v.h_b1 * v.theta_b1.sin(),
    },
    Term {
        entry: "f3",
        label: "4",
        latex: r"-k(\theta_{b_1}-\theta_{b_2})",
        eval: |v| -v.k * (v.theta_b1 - v.theta_b2),
    },
    Term {
        entry: "f3",
        label: "5",
        latex: r"-c(\dot{\theta}_{b_2}-\dot{\theta}_{b_1})",
        eval: |v| -v.c * (v.theta_b2_dot - v.theta_b1_dot),
    },
    // ---- (29) f4 ----------------------------------------------------------------------------
    Term {
        entry: "f4",
        label: "1a",
        latex: r"(\frac{M_{b_2}H_{b_2}^{2}}{4}+J_{b_2xx}-J_{b_2zz})\sin\theta_{b_2}\,\dot{\alpha}^{2}\cos\theta_{b_2}",
        eval: |v| {
            (v.m_b2 * sq(v.h_b2) / 4.0 + v.j_b2xx - v.j_b2zz)
                * v.theta_b2.sin()
                * sq(v.alpha_dot)
                * v.theta_b2.cos()
        },
    },
    Term {
        entry: "f4",
        label: "1b",
        latex: r"\frac{M_{b_2}H_{b_1}H_{b_2}}{4}\sin\theta_{b_1}\,\dot{\alpha}^{2}\cos\theta_{b_2}",
        eval: |v| {
            v.m_b2 * v.h_b1 * v.h_b2 / 4.0 * v.theta_b1.sin() * sq(v.alpha_dot) * v.theta_b2.cos()
        },
    },
    Term {
        entry: "f4",
        label: "2",
        latex: r"\frac{M_{b_2}gH_{b_2}}{2}\sin\theta_{b_2}",
        eval: |v| v.m_b2 * v.g * v.h_b2 / 2.0 * v.theta_b2.sin(),
    },
    Term {
        entry: "f4",
        label: "3",
        latex: r"-k(\theta_{b_2}-\theta_{b_1})",
        eval: |v| -v.k * (v.theta_b2 - v.theta_b1),
    },
    Term {
        entry: "f4",
        label: "4",
        latex: r"-c(\dot{\theta}_{b_2}-\dot{\theta}_{b_1})",
        eval: |v| -v.c * (v.theta_b2_dot - v.theta_b1_dot),
    },
    Term {
        entry: "f4",
        label: "5",
        latex: r"-\frac{M_{b_2}H_{b_1}H_{b_2}}{4}\dot{\theta}_{b_1}^{2}\sin(\theta_{b_2}-\theta_{b_1})",
        eval: |v| {
            -v.m_b2 * v.h_b1 * v.h_b2 / 4.0 * sq(v.theta_b1_dot) * (v.theta_b2 - v.theta_b1).sin()
        },
    },
    // ---- (30) SE(q)u, rows 1–3 as printed (READING: τ_1 is τ_l) ------------------------------
    Term {
        entry: "se1",
        label: "1",
        latex: r"(1/R_{w})(\tau_{1}+\tau_{r})",
        eval: |v| (v.tau_l + v.tau_r) / v.r_w,
    },
    Term {
        entry: "se2",
        label: "1",
        latex: r"(L_{b_1}/2R_{w})\tau_{1}",
        eval: |v| v.l_b1 / (2.0 * v.r_w) * v.tau_l,
    },
    Term {
        entry: "se2",
        label: "2",
        latex: r"-(L_{b_1}/2R_{w})\tau_{r}",
        eval: |v| -v.l_b1 / (2.0 * v.r_w) * v.tau_r,
    },
];

/// The printed terms of one entry, in print order (empty for a printed 0).
pub fn terms_of(entry: &str) -> Vec<&'static Term> {
    TERMS.iter().filter(|t| t.entry == entry).collect()
}

/// The value of a printed entry: the sum of its terms.
pub fn entry_value(entry: &str, v: &Vars) -> f64 {
    // A fold from +0.0: an entry printed as 0 is +0.0 (an empty f64 sum is −0.0).
    TERMS
        .iter()
        .filter(|t| t.entry == entry)
        .fold(0.0, |acc, t| acc + (t.eval)(v))
}
