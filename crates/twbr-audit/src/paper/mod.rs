//! The paper's appendix (26)–(30), and the parts of Section 3 the audit
//! checks, transcribed *as printed*: see [`appendix`] for the term-by-term
//! transcription, [`section3`] for (2)–(25), and [`readings`] for every
//! reading of a misprint.

pub mod appendix;
pub mod readings;
pub mod section3;
pub mod vars;

pub use vars::Vars;

/// The model the appendix is a transcription of.
pub const MODEL: &str = "flexible_twbr";

/// The appendix evaluated at one state.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperEval {
    /// m (26), 4×4, rows.
    pub m: [[f64; 4]; 4],
    /// f (28)–(29).
    pub f: [f64; 4],
    /// SE (30), as many rows as printed (three), each `[coefficient of τ_l, of τ_r]`.
    pub se: Vec<[f64; 2]>,
}

/// The parameters from a vector in flexible_twbr's order, looked up by name.
fn vars(q: &[f64], qr_dot: &[f64], u: &[f64], p: &[f64]) -> Vars {
    let info = twbr_model::flexible_twbr::INFO;
    Vars::new(q, qr_dot, u, |name| {
        let i = info
            .param_index(name)
            .unwrap_or_else(|| panic!("flexible_twbr has no parameter {name}"));
        p[i]
    })
}

/// The appendix at the printed entries' values from the variables.
pub fn evaluate_vars(v: &Vars) -> PaperEval {
    use appendix::entry_value as e;
    // (26): symmetric, the upper triangle as printed (m12, m23, m24 are 0).
    let m: [[f64; 4]; 4] = std::array::from_fn(|i| {
        std::array::from_fn(|j| e(&format!("m{}{}", i.min(j) + 1, i.max(j) + 1), v))
    });
    let f = [e("f1", v), e("f2", v), e("f3", v), e("f4", v)];
    let rows = appendix::ENTRIES
        .iter()
        .filter(|x| x.name.starts_with("se"))
        .count();
    let se = (1..=rows)
        .map(|i| {
            let name = format!("se{i}");
            let at = |tl: f64, tr: f64| {
                e(
                    &name,
                    &Vars {
                        tau_l: tl,
                        tau_r: tr,
                        ..*v
                    },
                )
            };
            [at(1.0, 0.0), at(0.0, 1.0)]
        })
        .collect();
    PaperEval { m, f, se }
}

/// Evaluates the appendix; `p` in the order of flexible_twbr's parameters.
///
/// # Panics
/// When `q` has fewer than 7, `qr_dot` fewer than 4 or `p` fewer than the
/// model's parameters (the CLI checks the lengths first).
pub fn evaluate(q: &[f64], qr_dot: &[f64], p: &[f64]) -> PaperEval {
    evaluate_vars(&vars(q, qr_dot, &[0.0, 0.0], p))
}

/// S(q) (20) as printed, 4×7; `p` in flexible_twbr's order.
pub fn s_matrix(q: &[f64], p: &[f64]) -> [[f64; 7]; 4] {
    section3::s_matrix(&vars(q, &[0.0; 4], &[0.0, 0.0], p))
}

/// A(q) (17) as printed with its first row read as [−sα, cα, 0, 0, 0, 0, 0], 3×7.
pub fn a_matrix(q: &[f64], p: &[f64]) -> [[f64; 7]; 3] {
    section3::a_matrix(&vars(q, &[0.0; 4], &[0.0, 0.0], p))
}
