//! The `paper-section3` check suite: equation-level checks of Section 3, each a
//! named verdict with a summary, all computed at random samples of the model's
//! space, one function per check ([`CHECKS`]):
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
//! - `eq10-vs-positions`, `table1-units`: (10) against (2)–(3), and Table 1's units;
//! - `eq10-11-potential`, `eq9-model-kinetic`: the model's energies against
//!   (9)–(11) (a check of the derivation's inputs);
//! - `power-balance`: d(T + U)/dt = input power − dissipated power along the
//!   printed equations (26)–(30), and along the derived ones as a control.

mod constraints;
mod energy;
mod equations;
mod kinematics;

use crate::checks::{Check, CheckVerdict, Suite};
use crate::claims::Claims;
use crate::compare::Layout;
use crate::paper::{vars_at, Vars};
use crate::sampling::Sampler;
use twbr_model::{DynModel, ModelInfo};

/// The suite, as registered in [`crate::checks::SUITES`].
pub const SECTION3: Suite = Suite {
    name: "paper-section3",
    requires,
    run,
};

/// Every check of the suite, in report order: its name and what computes it.
pub const CHECKS: &[(&str, CheckFn)] = &[
    ("eq17-shape", constraints::eq17_shape),
    ("eq17-rolling", constraints::eq17_rolling),
    ("eq20-null-space", constraints::eq20_null_space),
    ("eq20-vs-derived", constraints::eq20_vs_derived),
    ("eq18-orientation", constraints::eq18_orientation),
    ("eq25-top-block", equations::eq25_top_block),
    ("eq30-shape", equations::eq30_shape),
    ("eq30-vs-eq16", equations::eq30_vs_eq16),
    ("eq6-angular-velocity", equations::eq6_angular_velocity),
    ("eq26-vs-eq9", equations::eq26_vs_eq9),
    ("eq26-positive-definite", equations::eq26_positive_definite),
    ("eq10-vs-positions", energy::eq10_vs_positions),
    ("table1-units", energy::table1_units),
    ("eq10-11-potential", energy::eq10_11_potential),
    ("eq9-model-kinetic", energy::eq9_model_kinetic),
    ("power-balance", energy::power_balance),
];

/// What a check finds: whether the equation is consistent, and the summary.
pub type Verdict = (bool, String);

/// One check of the suite.
pub type CheckFn = fn(&Samples) -> Verdict;

/// The suite is about Section 3 of the paper: model flexible_twbr, with S (20)
/// as printed.
fn requires(claims: &Claims) -> Result<(), String> {
    let name = claims.model.info().name;
    if name != crate::paper::MODEL {
        return Err(format!(
            "paper-section3 checks Section 3 of the paper, which is about model {}, not {name}",
            crate::paper::MODEL
        ));
    }
    if claims.s.is_none() {
        return Err("paper-section3 needs S (20) as printed, in a [S] table".into());
    }
    Ok(())
}

/// Runs every check at `n` samples of the claims' space (from `seed`), with
/// the claimed S (20), m (26)–(27) and SE (30).
pub fn run(claims: &Claims, seed: u64, n: usize) -> Vec<Check> {
    let s = Samples::new(claims, seed, n);
    CHECKS
        .iter()
        .map(|(name, check)| {
            let (ok, summary) = check(&s);
            Check {
                name: name.to_string(),
                verdict: CheckVerdict::of(ok),
                summary,
            }
        })
        .collect()
}

/// The samples every check of the suite uses, with the paper's variables and
/// the printed equations at each.
pub struct Samples {
    /// The derived model (flexible_twbr).
    model: &'static dyn DynModel,
    info: &'static ModelInfo,
    layout: Layout,
    /// The samples [q, q̇r, u, p].
    samples: Vec<Vec<f64>>,
    /// The paper's variables at each sample.
    vars: Vec<Vars>,
    /// The printed S, m, f, SE at each sample.
    prints: Vec<Printed>,
    /// The number of samples.
    n: usize,
}

impl Samples {
    fn new(claims: &Claims, seed: u64, n: usize) -> Samples {
        let model = claims.model;
        let info = model.info();
        let layout = Layout::of(info);
        let mut rng = Sampler::for_label(seed, "checks");
        let samples = rng.samples(&claims.space, n, &[]);
        let vars = samples.iter().map(|x| vars_at(info, x)).collect();
        let prints = samples
            .iter()
            .map(|x| printed(claims, &layout, x))
            .collect();
        Samples {
            model,
            info,
            layout,
            samples,
            vars,
            prints,
            n,
        }
    }
}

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

/// A deviation for a summary: its value when it matters, else the bound it
/// is below (so that rounding noise does not change the report).
fn dev(x: f64, tol: f64) -> String {
    if x < tol {
        format!("below {tol:.0e}")
    } else {
        format!("{x:.2}")
    }
}
