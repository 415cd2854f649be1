//! Printed equations as a model: [`ClaimedModel`], the [`DynModel`] of a claims file
//! (by default the paper's appendix (26)–(30) with S (20)), for `eval`, `simulate` and
//! control design on the equations as printed.

use crate::claims::{entry_names, Claims};
use nalgebra::{DMatrix, DVector};
use std::sync::Arc;
use twbr_model::{DynModel, Energy, ModelError, ModelInfo, Terms};

/// m, f and SE at one state.
type MFSe = (DMatrix<f64>, DVector<f64>, DMatrix<f64>);

/// The equations of motion a claims file prints, as a [`DynModel`] of the claims'
/// model (same coordinates, quasi-velocities, inputs and parameters):
///
/// - m (26) and f (28): the claimed entries; every entry of m and f must be claimed.
/// - SE (30): rows not claimed are 0. The paper's (30) prints three rows for four
///   quasi-velocities; the missing fourth row (θb2, the trunk, which no motor drives)
///   is 0 — as it is in the derivation, since E (16) puts no torque on θb2.
/// - Sᵀ (21): the claims' `[S]` as printed (the paper's (20)); a claims file without an
///   `[S]` table uses the model's derived velocity map.
/// - The bodies and their poses (for drawing) are the derived model's.
/// - The energy (9)–(11), (15) is the derived model's (a paper prints none; T + U is a
///   property of the robot, not of the equations used to move it).
///
/// [`terms`](DynModel::terms) evaluates the claims once at (q, q̇r); the separate
/// [`mass_matrix`](DynModel::mass_matrix) and [`input_matrix`](DynModel::input_matrix),
/// which take no q̇r, evaluate the claimed entries at q̇r = 0. `linearize` is the trait's
/// default (central differences of the state derivative): printed equations have no
/// exact Jacobians.
#[derive(Clone)]
pub struct ClaimedModel {
    claims: Arc<Claims>,
    label: &'static str,
}

impl std::fmt::Debug for ClaimedModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClaimedModel")
            .field("claims", &self.claims)
            .field("label", &self.label)
            .finish()
    }
}

impl ClaimedModel {
    /// The equations of any claims file, labelled `label` in file names, legends and
    /// messages; an error names the first entry of m or f that is not claimed.
    pub fn new(claims: Arc<Claims>, label: &'static str) -> Result<ClaimedModel, String> {
        let info = claims.model.info();
        let nk = info.quasi_velocities.len();
        if let Some(name) = entry_names(info)
            .into_iter()
            .find(|n| !n.starts_with("se") && claims.entry(n).is_none())
        {
            return Err(format!(
                "{}: {name} is not claimed; simulating needs every entry of m and f (model {} has {nk} quasi-velocities)",
                claims.path, info.name
            ));
        }
        Ok(ClaimedModel { claims, label })
    }

    /// The paper's appendix (the embedded [`crate::paper::claims`]), labelled `paper`,
    /// for `model`, which must be the model it transcribes ([`crate::paper::MODEL`]).
    pub fn paper(model: &'static dyn DynModel) -> Result<ClaimedModel, String> {
        if model.info().name != crate::paper::MODEL {
            return Err(format!(
                "the paper's appendix is a transcription of model {}, not {}",
                crate::paper::MODEL,
                model.info().name
            ));
        }
        ClaimedModel::new(crate::paper::claims(), "paper")
    }

    /// The claims these equations come from.
    pub fn claims(&self) -> &Arc<Claims> {
        &self.claims
    }

    /// Whether q̇ = Sᵀq̇r uses the claimed S (else the derived velocity map).
    pub fn claims_s(&self) -> bool {
        self.claims.s.is_some()
    }

    /// Checks the lengths of the given slices against the model.
    fn check(&self, given: &[(&'static str, &[f64])]) -> Result<(), ModelError> {
        let (nq, nk, nu, np) = self.info().sizes();
        for &(what, v) in given {
            let expected = match what {
                "q" => nq,
                "qr_dot" => nk,
                "u" => nu,
                _ => np,
            };
            if v.len() != expected {
                return Err(ModelError::WrongLength {
                    what,
                    expected,
                    got: v.len(),
                });
            }
        }
        Ok(())
    }

    /// m, f and SE as claimed at (q, q̇r) (lengths checked by the caller).
    fn evaluate(&self, q: &[f64], qr_dot: &[f64], p: &[f64]) -> Result<MFSe, ModelError> {
        let (_, nk, nu, _) = self.info().sizes();
        let e = self
            .claims
            .evaluate(q, qr_dot, p)
            .map_err(|_| self.wrong_state(q, qr_dot, p))?;
        // Every entry of m and f is claimed (checked in `new`).
        let m = DMatrix::from_fn(nk, nk, |i, j| e.m[i][j].unwrap_or(f64::NAN));
        let f = DVector::from_fn(nk, |i, _| e.f[i].unwrap_or(f64::NAN));
        // Rows the claims do not give are zero (see the type's docs).
        let se = DMatrix::from_fn(nk, nu, |i, j| {
            e.se.get(i)
                .and_then(|r| r.as_ref())
                .map_or(0.0, |row| row[j])
        });
        Ok((m, f, se))
    }

    fn wrong_state(&self, q: &[f64], qr_dot: &[f64], p: &[f64]) -> ModelError {
        let (nq, nk, _, np) = self.info().sizes();
        ModelError::WrongLength {
            what: "state",
            expected: nq + nk + np,
            got: q.len() + qr_dot.len() + p.len(),
        }
    }
}

impl DynModel for ClaimedModel {
    fn info(&self) -> &'static ModelInfo {
        self.claims.model.info()
    }

    fn label(&self) -> &'static str {
        self.label
    }

    fn terms(&self, q: &[f64], qr_dot: &[f64], p: &[f64]) -> Result<Terms, ModelError> {
        self.check(&[("q", q), ("qr_dot", qr_dot), ("params", p)])?;
        let (m, f, se) = self.evaluate(q, qr_dot, p)?;
        Ok(Terms {
            m,
            f,
            se,
            st: self.velocity_map(q, p)?,
        })
    }

    fn mass_matrix(&self, q: &[f64], p: &[f64]) -> Result<DMatrix<f64>, ModelError> {
        self.check(&[("q", q), ("params", p)])?;
        let nk = self.info().quasi_velocities.len();
        Ok(self.evaluate(q, &vec![0.0; nk], p)?.0)
    }

    fn forces(&self, q: &[f64], qr_dot: &[f64], p: &[f64]) -> Result<DVector<f64>, ModelError> {
        self.check(&[("q", q), ("qr_dot", qr_dot), ("params", p)])?;
        Ok(self.evaluate(q, qr_dot, p)?.1)
    }

    fn input_matrix(&self, q: &[f64], p: &[f64]) -> Result<DMatrix<f64>, ModelError> {
        self.check(&[("q", q), ("params", p)])?;
        let nk = self.info().quasi_velocities.len();
        Ok(self.evaluate(q, &vec![0.0; nk], p)?.2)
    }

    fn velocity_map(&self, q: &[f64], p: &[f64]) -> Result<DMatrix<f64>, ModelError> {
        self.check(&[("q", q), ("params", p)])?;
        let (nq, nk, _, _) = self.info().sizes();
        match self
            .claims
            .s_matrix(q, p)
            .map_err(|_| self.wrong_state(q, &vec![0.0; nk], p))?
        {
            Some(s) => Ok(DMatrix::from_fn(nq, nk, |i, j| s[j][i])),
            None => self.claims.model.velocity_map(q, p),
        }
    }

    fn energy(&self, q: &[f64], qr_dot: &[f64], p: &[f64]) -> Result<Energy, ModelError> {
        self.claims.model.energy(q, qr_dot, p)
    }

    fn bodies(&self) -> &'static [twbr_model::BodyInfo] {
        self.claims.model.bodies()
    }

    fn body_poses(&self, q: &[f64], p: &[f64]) -> Result<twbr_model::BodyPoses, ModelError> {
        self.claims.model.body_poses(q, p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnosis::Verdict;
    use crate::sampling::Sampler;

    fn example_text() -> String {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        std::fs::read_to_string(root.join("docs/claims/rigid_twbr.toml")).unwrap()
    }

    fn example() -> ClaimedModel {
        let claims = Claims::parse("rigid.toml", &example_text(), None).unwrap();
        ClaimedModel::new(Arc::new(claims), "claims").unwrap()
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()))
    }

    /// At random samples, every entry the audit finds agreeing has the derived
    /// model's value, through `terms` and through the separate functions.
    fn agreeing_entries_match_the_derived_model(claimed: &ClaimedModel) {
        let claims = claimed.claims().clone();
        let derived = claims.model;
        let audit = crate::run_claims(claims.clone(), &Default::default());
        let agrees: Vec<&str> = audit
            .entries
            .iter()
            .filter(|e| e.verdict == Verdict::Agrees)
            .map(|e| e.name.as_str())
            .collect();
        assert!(agrees.len() >= 5, "{agrees:?}");
        let (nq, nk, _, _) = claimed.info().sizes();
        let mut rng = Sampler::new(14);
        for _ in 0..50 {
            let v = rng.sample(&claims.space);
            let l = crate::compare::Layout::of(claimed.info());
            let (q, qr, p) = (l.q(&v), l.qr_dot(&v), l.p(&v));
            let t = claimed.terms(q, qr, p).unwrap();
            let d = derived.terms(q, qr, p).unwrap();
            let names = crate::claims::entry_names(claimed.info());
            for (name, kind) in names.iter().zip(crate::claims::entry_kinds(nk)) {
                if !agrees.contains(&name.as_str()) {
                    continue;
                }
                let (got, want) = match kind {
                    crate::claims::EntryKind::M(i, j) => (t.m[(i, j)], d.m[(i, j)]),
                    crate::claims::EntryKind::F(i) => (t.f[i], d.f[i]),
                    crate::claims::EntryKind::Se(i) => {
                        assert_eq!(t.se.row(i), d.se.row(i), "{name}");
                        continue;
                    }
                };
                assert!(close(got, want), "{name}: {got} against {want}");
            }
            assert_eq!(t.m, t.m.transpose());
            let m0 = claimed.mass_matrix(q, p).unwrap();
            let with_qr = t.m.clone();
            // m of a claims file depends on q only, so q̇r = 0 gives the same m.
            assert_eq!(m0, with_qr);
            assert_eq!(claimed.forces(q, qr, p).unwrap(), t.f);
            assert_eq!(claimed.input_matrix(q, p).unwrap(), t.se);
            assert_eq!(claimed.velocity_map(q, p).unwrap(), t.st);
            assert_eq!(t.st.shape(), (nq, nk));
            let u = vec![0.0; claimed.info().inputs.len()];
            assert_eq!(
                claimed.energy(q, qr, p).unwrap(),
                derived.energy(q, qr, p).unwrap()
            );
            // The default state derivative solves with these terms.
            if let Ok((qd, _)) = claimed.state_derivative(q, qr, &u, p) {
                assert_eq!(qd, &t.st * DVector::from_column_slice(qr));
            }
        }
    }

    #[test]
    fn the_rigid_example_agrees_with_the_derived_model_where_the_audit_says_so() {
        let c = example();
        assert_eq!(c.label(), "claims");
        assert!(!c.claims_s());
        agreeing_entries_match_the_derived_model(&c);
        // Without [S], Sᵀ is the derived velocity map; se3, not claimed, is 0.
        let info = c.info();
        let (q, p) = (vec![0.2; info.coordinates.len()], info.default_params());
        assert_eq!(
            c.velocity_map(&q, &p).unwrap(),
            c.claims().model.velocity_map(&q, &p).unwrap()
        );
        let se = c.input_matrix(&q, &p).unwrap();
        assert!(se.row(2).iter().all(|x| *x == 0.0));
        assert!(se.row(0).iter().all(|x| *x != 0.0));
    }

    #[test]
    fn the_paper_agrees_with_the_derived_model_where_the_audit_says_so() {
        let flexible = twbr_model::model(crate::paper::MODEL).unwrap();
        let c = ClaimedModel::paper(flexible).unwrap();
        assert_eq!(c.label(), "paper");
        assert!(c.claims_s());
        assert_eq!(c.info().name, "flexible_twbr");
        agreeing_entries_match_the_derived_model(&c);
        // S (20) as printed: row 1 is [cα, sα, 0, …].
        let info = c.info();
        let mut q = vec![0.0; info.coordinates.len()];
        q[2] = 0.3;
        let st = c.velocity_map(&q, &info.default_params()).unwrap();
        assert!(close(st[(0, 0)], 0.3f64.cos()) && close(st[(1, 0)], 0.3f64.sin()));
    }

    #[test]
    fn errors() {
        let rigid = twbr_model::model("rigid_twbr").unwrap();
        assert_eq!(
            ClaimedModel::paper(rigid).unwrap_err(),
            "the paper's appendix is a transcription of model flexible_twbr, not rigid_twbr"
        );
        let text = example_text()
            .replace("m22 = ", "# m22 = ")
            .replace("f2 = ", "# f2 = ");
        let claims = Arc::new(Claims::parse("few.toml", &text, None).unwrap());
        assert_eq!(
            ClaimedModel::new(claims, "claims").unwrap_err(),
            "few.toml: m22 is not claimed; simulating needs every entry of m and f (model rigid_twbr has 3 quasi-velocities)"
        );
        let c = example();
        let info = c.info();
        let (nq, nk, nu, _) = info.sizes();
        let p = info.default_params();
        let wrong = |what, expected, got| ModelError::WrongLength {
            what,
            expected,
            got,
        };
        assert_eq!(c.mass_matrix(&[0.0; 2], &p).unwrap_err(), wrong("q", nq, 2));
        assert_eq!(
            c.terms(&vec![0.0; nq], &[0.0; 1], &p).unwrap_err(),
            wrong("qr_dot", nk, 1)
        );
        assert_eq!(
            c.velocity_map(&vec![0.0; nq], &p[1..]).unwrap_err(),
            wrong("params", p.len(), p.len() - 1)
        );
        assert_eq!(
            c.state_derivative(&vec![0.0; nq], &vec![0.0; nk], &vec![0.0; nu + 1], &p)
                .unwrap_err(),
            wrong("u", nu, nu + 1)
        );
        // The example's planted m13 makes m indefinite: the default solve says so.
        assert_eq!(
            c.state_derivative(&vec![0.1; nq], &vec![0.0; nk], &vec![0.0; nu], &p)
                .unwrap_err(),
            ModelError::SingularMassMatrix
        );
        // The paper's m is positive definite upright: central differences work.
        let paper = ClaimedModel::paper(twbr_model::model("flexible_twbr").unwrap()).unwrap();
        let (nq, nk, nu, _) = paper.info().sizes();
        let lin = paper
            .linearize(
                &vec![0.0; nq],
                &vec![0.0; nk],
                &vec![0.0; nu],
                &paper.info().default_params(),
            )
            .unwrap();
        assert_eq!(lin.a.shape(), (nq + nk, nq + nk));
    }
}
