//! The type-erased, heap-using layer (feature `std`): [`DynModel`] over slices and
//! dynamic matrices, its adapter [`Erased`], and finite-difference linearization.

use crate::bodies::{Bodies, BodyInfo, BodyPoses};
use crate::contact::{self, Contact, ContactError, ContactProblem, WheelForce};
use crate::info::ModelInfo;
use crate::model::{linearization_blocks, Energy, Model, ModelError};
use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use std::marker::PhantomData;
use std::vec::Vec;

/// The linearization of the state equation ẋ = F(x, u) at one state and input, with
/// x = [q, q̇r] and ẋ = [Sᵀ(q) q̇r, q̈r] (21), (24): `a` = ∂ẋ/∂x, `b` = ∂ẋ/∂u.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    /// ∂ẋ/∂x, (NQ + NK) × (NQ + NK); state order q, then q̇r.
    pub a: DMatrix<f64>,
    /// ∂ẋ/∂u, (NQ + NK) × NU (zero columns for a model without inputs).
    pub b: DMatrix<f64>,
    /// ẋ at the point itself.
    pub x_dot: DVector<f64>,
}

/// Central finite differences of [`DynModel::state_derivative`]: the reference the exact
/// [`DynModel::linearize`] is tested and benchmarked against. Step per variable
/// h = ε^(1/3)·max(1, |x|).
pub fn linearize_fd<M: DynModel + ?Sized>(
    model: &M,
    q: &[f64],
    qr_dot: &[f64],
    u: &[f64],
    p: &[f64],
) -> Result<Linearization, ModelError> {
    let (nq, nk, nu, _) = model.info().sizes();
    let n = nq + nk;
    let f = |x: &[f64], u: &[f64]| -> Result<DVector<f64>, ModelError> {
        let (qd, qdd) = model.state_derivative(&x[..nq], &x[nq..], u, p)?;
        Ok(DVector::from_iterator(
            n,
            qd.iter().chain(qdd.iter()).copied(),
        ))
    };
    if q.len() != nq || qr_dot.len() != nk {
        model.state_derivative(q, qr_dot, u, p)?; // names the wrong length
    }
    let x: Vec<f64> = q.iter().chain(qr_dot).copied().collect();
    let x_dot = f(&x, u)?;
    let step = |v: f64| f64::EPSILON.cbrt() * v.abs().max(1.0);
    let mut a = DMatrix::zeros(n, n);
    for j in 0..n {
        let h = step(x[j]);
        let (mut xp, mut xm) = (x.clone(), x.clone());
        xp[j] += h;
        xm[j] -= h;
        a.set_column(j, &((f(&xp, u)? - f(&xm, u)?) / (2.0 * h)));
    }
    let mut b = DMatrix::zeros(n, nu);
    for j in 0..nu {
        let h = step(u[j]);
        let (mut up, mut um) = (u.to_vec(), u.to_vec());
        up[j] += h;
        um[j] -= h;
        b.set_column(j, &((f(&x, &up)? - f(&x, &um)?) / (2.0 * h)));
    }
    Ok(Linearization { a, b, x_dot })
}

/// The residual r = f + SE·u − m·q̈r of (24) at one point, NK.
pub fn residual<M: DynModel + ?Sized>(
    model: &M,
    q: &[f64],
    qr_dot: &[f64],
    qr_ddot: &[f64],
    u: &[f64],
    p: &[f64],
) -> Result<DVector<f64>, ModelError> {
    let (_, nk, nu, _) = model.info().sizes();
    for (what, v, n) in [("qr_ddot", qr_ddot, nk), ("u", u, nu)] {
        if v.len() != n {
            return Err(ModelError::WrongLength {
                what,
                expected: n,
                got: v.len(),
            });
        }
    }
    let t = model.terms(q, qr_dot, p)?;
    Ok(&t.f + &t.se * DVector::from_column_slice(u) - &t.m * DVector::from_column_slice(qr_ddot))
}

/// Central finite differences of [`residual`] in the parameters: the reference the exact
/// [`DynModel::parameter_jacobian`] is tested against, and the default for sources
/// without the tape. Step per parameter h = ε^(1/3)·max(1, |p|).
pub fn parameter_jacobian_fd<M: DynModel + ?Sized>(
    model: &M,
    q: &[f64],
    qr_dot: &[f64],
    qr_ddot: &[f64],
    u: &[f64],
    p: &[f64],
) -> Result<DMatrix<f64>, ModelError> {
    let (_, nk, _, np) = model.info().sizes();
    if p.len() != np {
        model.terms(q, qr_dot, p)?; // names the wrong length
    }
    let mut d = DMatrix::zeros(nk, p.len());
    for j in 0..p.len() {
        let h = f64::EPSILON.cbrt() * p[j].abs().max(1.0);
        let (mut pp, mut pm) = (p.to_vec(), p.to_vec());
        pp[j] += h;
        pm[j] -= h;
        let col = (residual(model, q, qr_dot, qr_ddot, u, &pp)?
            - residual(model, q, qr_dot, qr_ddot, u, &pm)?)
            / (2.0 * h);
        d.set_column(j, &col);
    }
    Ok(d)
}

/// The terms of the input-affine form (24)–(25) at one state.
#[derive(Debug, Clone, PartialEq)]
pub struct Terms {
    /// m(q), NK×NK (26).
    pub m: DMatrix<f64>,
    /// f(q, q̇r), NK (28).
    pub f: DVector<f64>,
    /// SE(q), NK×NU (30).
    pub se: DMatrix<f64>,
    /// Sᵀ(q), NQ×NK (21).
    pub st: DMatrix<f64>,
}

/// The one model interface: a model behind a trait object, with slices in and heap
/// matrices out. A generated model ([`Erased`]) is one source of a `DynModel`; printed
/// equations (a claims file, `twbr_audit::ClaimedModel`) are another. Simulation,
/// control and the audit take `&dyn DynModel` and know nothing of where it came from.
pub trait DynModel: Sync + Send {
    /// The model's self-description: names, units, defaults (of the derived model for
    /// printed equations, whose coordinates and parameters are the same).
    fn info(&self) -> &'static ModelInfo;
    /// Where the equations come from, as a short name for file names, legends and
    /// messages: `derived` for a generated model.
    fn label(&self) -> &'static str {
        "derived"
    }
    /// m, f, SE and Sᵀ at (q, q̇r) at once (a source that evaluates them together
    /// overrides this).
    fn terms(&self, q: &[f64], qr_dot: &[f64], p: &[f64]) -> Result<Terms, ModelError> {
        Ok(Terms {
            m: self.mass_matrix(q, p)?,
            f: self.forces(q, qr_dot, p)?,
            se: self.input_matrix(q, p)?,
            st: self.velocity_map(q, p)?,
        })
    }
    /// m(q) (26), NK×NK.
    fn mass_matrix(&self, q: &[f64], p: &[f64]) -> Result<DMatrix<f64>, ModelError>;
    /// f(q, q̇r) (28), NK.
    fn forces(&self, q: &[f64], qr_dot: &[f64], p: &[f64]) -> Result<DVector<f64>, ModelError>;
    /// SE(q) (30), NK×NU.
    fn input_matrix(&self, q: &[f64], p: &[f64]) -> Result<DMatrix<f64>, ModelError>;
    /// Sᵀ(q) (21), NQ×NK.
    fn velocity_map(&self, q: &[f64], p: &[f64]) -> Result<DMatrix<f64>, ModelError>;
    /// Energies (9)–(11) and dissipated power (15).
    fn energy(&self, q: &[f64], qr_dot: &[f64], p: &[f64]) -> Result<Energy, ModelError>;
    /// (q̇, q̈r) of (21), (24). The default solves m·q̈r = f + SE·u from [`terms`]
    /// (Cholesky); generated models override it with their fused, allocation-free code.
    /// An error when m is not positive definite or q̈r is not finite.
    ///
    /// [`terms`]: DynModel::terms
    fn state_derivative(
        &self,
        q: &[f64],
        qr_dot: &[f64],
        u: &[f64],
        p: &[f64],
    ) -> Result<(DVector<f64>, DVector<f64>), ModelError> {
        let nu = self.info().inputs.len();
        if u.len() != nu {
            return Err(ModelError::WrongLength {
                what: "u",
                expected: nu,
                got: u.len(),
            });
        }
        let t = self.terms(q, qr_dot, p)?;
        let rhs = &t.f + &t.se * DVector::from_column_slice(u);
        let qr_ddot =
            t.m.cholesky()
                .map(|c| c.solve(&rhs))
                .filter(|x| x.iter().all(|v| v.is_finite()))
                .ok_or(ModelError::SingularMassMatrix)?;
        Ok((&t.st * DVector::from_column_slice(qr_dot), qr_ddot))
    }
    /// [`state_derivative`] written into `x_dot` = [q̇, q̈r] (NQ + NK entries), for a
    /// loop that must not allocate (the simulator's right-hand side). The default copies
    /// the result of [`state_derivative`]; generated models override it allocation-free.
    ///
    /// [`state_derivative`]: DynModel::state_derivative
    fn state_derivative_into(
        &self,
        q: &[f64],
        qr_dot: &[f64],
        u: &[f64],
        p: &[f64],
        x_dot: &mut [f64],
    ) -> Result<(), ModelError> {
        let (nq, nk) = (
            self.info().coordinates.len(),
            self.info().quasi_velocities.len(),
        );
        check_x_dot(x_dot, nq + nk)?;
        let (q_dot, qr_ddot) = self.state_derivative(q, qr_dot, u, p)?;
        x_dot[..nq].copy_from_slice(q_dot.as_slice());
        x_dot[nq..].copy_from_slice(qr_ddot.as_slice());
        Ok(())
    }
    /// The same model evaluated in single precision (f32 inside, f64 at this interface),
    /// where there is one: a generated model's `single` module. `None` by default.
    fn single_precision(&self) -> Option<&'static dyn DynModel> {
        None
    }
    /// A = ∂ẋ/∂x and B = ∂ẋ/∂u of x = [q, q̇r] at any state and input (see
    /// [`Linearization`]). The default is [`linearize_fd`]; generated models override it
    /// with their exact Jacobians.
    fn linearize(
        &self,
        q: &[f64],
        qr_dot: &[f64],
        u: &[f64],
        p: &[f64],
    ) -> Result<Linearization, ModelError> {
        linearize_fd(self, q, qr_dot, u, p)
    }
    /// [`linearize`] written row-major into `a` ((NQ + NK)², A = ∂ẋ/∂x) and `b`
    /// ((NQ + NK)·NU, B = ∂ẋ/∂u): numpy's layout, and no allocation in a generated
    /// model. The default copies the result of [`linearize`].
    ///
    /// [`linearize`]: DynModel::linearize
    fn linearize_into(
        &self,
        q: &[f64],
        qr_dot: &[f64],
        u: &[f64],
        p: &[f64],
        a: &mut [f64],
        b: &mut [f64],
    ) -> Result<(), ModelError> {
        let (nq, nk, nu, _) = self.info().sizes();
        check_out("a", a, (nq + nk) * (nq + nk))?;
        check_out("b", b, (nq + nk) * nu)?;
        let l = self.linearize(q, qr_dot, u, p)?;
        row_major(&l.a, a);
        row_major(&l.b, b);
        Ok(())
    }
    /// The model at the parameters `p`, its parameter-only work done once: the fast path
    /// for many states at one parameter set (a batch, a rollout). A generated model
    /// prepares its `Evaluator` (parameters and coefficients); the default keeps `p` and
    /// calls this model's slice functions. An error when `p` has the wrong length.
    fn prepare(&self, p: &[f64]) -> Result<Box<dyn PreparedModel + '_>, ModelError> {
        check_out("params", p, self.info().parameters.len())?;
        Ok(Box::new(AtParams {
            model: self,
            p: p.to_vec(),
        }))
    }
    /// ∂r/∂p, NK×NP, of the residual r(q, q̇r, q̈r, u, p) = f + SE·u − m·q̈r of (24); at
    /// q̈r = m⁻¹(f + SE·u), ∂q̈r/∂p = m⁻¹·∂r/∂p. The default is [`parameter_jacobian_fd`]
    /// (central differences); generated models override it with their exact tape.
    fn parameter_jacobian(
        &self,
        q: &[f64],
        qr_dot: &[f64],
        qr_ddot: &[f64],
        u: &[f64],
        p: &[f64],
    ) -> Result<DMatrix<f64>, ModelError> {
        parameter_jacobian_fd(self, q, qr_dot, qr_ddot, u, p)
    }
    /// The model's bodies and how each is drawn (none by default: a source without
    /// bodies cannot be drawn).
    fn bodies(&self) -> &'static [BodyInfo] {
        &[]
    }
    /// Every body's centroid, rotation, mass, inertias and dims at q, and the contact
    /// point of each rolling disc (for drawing; see [`BodyPoses`]). Empty by default.
    fn body_poses(&self, q: &[f64], p: &[f64]) -> Result<BodyPoses, ModelError> {
        let _ = (q, p);
        Ok(BodyPoses::default())
    }
    /// The bodies declared as rolling discs, in body order (none by default).
    fn wheels(&self) -> &'static [&'static str] {
        &[]
    }
    /// Why the model has no contact forces although it has rolling discs (e.g. a typed A
    /// that disagrees with them), one line; `None` by default.
    fn contact_refused(&self) -> Option<&'static str> {
        None
    }
    /// The ground's force on each rolling disc at (q, q̇r, q̈r, u, p), in the order of
    /// [`DynModel::wheels`] (see [`crate::contact`]); q̈r is the model's at (q, q̇r, u) for
    /// the forces of the motion. [`ContactError::NoDiscs`] by default.
    fn contact_forces(
        &self,
        q: &[f64],
        qr_dot: &[f64],
        qr_ddot: &[f64],
        u: &[f64],
        p: &[f64],
    ) -> Result<Vec<WheelForce>, ContactError> {
        let _ = (q, qr_dot, qr_ddot, u, p);
        Err(ContactError::NoDiscs)
    }
}

/// Adapts a statically sized [`Model`] to [`DynModel`]; [`Erased::DRAWN`] also gives its
/// bodies ([`Bodies`]), as every generated model in [`crate::MODELS`] does.
pub struct Erased<M, const NQ: usize, const NK: usize, const NU: usize, const NP: usize>(
    PhantomData<fn() -> M>,
    Option<BodyFns<NQ, NP>>,
    Option<ContactFns<NQ, NK, NU, NP>>,
);

/// A model's rolling discs and its contact problem, for [`Erased::DRAWN`].
struct ContactFns<const NQ: usize, const NK: usize, const NU: usize, const NP: usize> {
    wheels: &'static [&'static str],
    refused: Option<&'static str>,
    #[allow(clippy::type_complexity)]
    problem: fn(
        &SVector<f64, NQ>,
        &SVector<f64, NK>,
        &SVector<f64, NK>,
        &SVector<f64, NU>,
        &SVector<f64, NP>,
    ) -> Option<ContactProblem>,
}

/// A model's bodies and its pose function, for [`Erased::DRAWN`].
struct BodyFns<const NQ: usize, const NP: usize> {
    bodies: &'static [BodyInfo],
    poses: fn(&SVector<f64, NQ>, &SVector<f64, NP>) -> BodyPoses,
}

impl<M, const NQ: usize, const NK: usize, const NU: usize, const NP: usize>
    Erased<M, NQ, NK, NU, NP>
{
    /// The adapter value, without bodies ([`DynModel::bodies`] is empty).
    pub const NEW: Self = Erased(PhantomData, None, None);
}

impl<M, const NQ: usize, const NK: usize, const NU: usize, const NP: usize>
    Erased<M, NQ, NK, NU, NP>
where
    M: Bodies<NQ, NP> + Contact<NQ, NK, NU, NP>,
{
    /// The adapter value with the model's bodies, their poses and its contact forces.
    pub const DRAWN: Self = Erased(
        PhantomData,
        Some(BodyFns {
            bodies: M::BODIES,
            poses: M::body_poses,
        }),
        Some(ContactFns {
            wheels: M::WHEELS,
            refused: M::REFUSED,
            problem: M::contact_problem,
        }),
    );
}

/// A model at one parameter set ([`DynModel::prepare`]): ẋ and the exact linearization
/// at many states without redoing the parameters' work, written into the caller's
/// slices.
pub trait PreparedModel: Send + Sync {
    /// [`DynModel::state_derivative_into`] at the prepared parameters.
    fn state_derivative_into(
        &self,
        q: &[f64],
        qr_dot: &[f64],
        u: &[f64],
        x_dot: &mut [f64],
    ) -> Result<(), ModelError>;
    /// [`DynModel::linearize_into`] at the prepared parameters (A and B row-major).
    fn linearize_into(
        &self,
        q: &[f64],
        qr_dot: &[f64],
        u: &[f64],
        a: &mut [f64],
        b: &mut [f64],
    ) -> Result<(), ModelError>;
}

/// The default [`PreparedModel`]: the parameters kept, the model's slice functions called.
struct AtParams<'a, M: ?Sized> {
    model: &'a M,
    p: Vec<f64>,
}

impl<M: DynModel + ?Sized> PreparedModel for AtParams<'_, M> {
    fn state_derivative_into(
        &self,
        q: &[f64],
        qr_dot: &[f64],
        u: &[f64],
        x_dot: &mut [f64],
    ) -> Result<(), ModelError> {
        self.model
            .state_derivative_into(q, qr_dot, u, &self.p, x_dot)
    }
    fn linearize_into(
        &self,
        q: &[f64],
        qr_dot: &[f64],
        u: &[f64],
        a: &mut [f64],
        b: &mut [f64],
    ) -> Result<(), ModelError> {
        self.model.linearize_into(q, qr_dot, u, &self.p, a, b)
    }
}

/// A generated model's [`PreparedModel`]: its `Evaluator` ([`Model::prepare`]).
struct PreparedErased<M, const NQ: usize, const NK: usize, const NU: usize, const NP: usize>
where
    M: Model<NQ, NK, NU, NP>,
{
    prepared: M::Prepared,
    model: PhantomData<fn() -> M>,
}

impl<M, const NQ: usize, const NK: usize, const NU: usize, const NP: usize> PreparedModel
    for PreparedErased<M, NQ, NK, NU, NP>
where
    M: Model<NQ, NK, NU, NP>,
{
    fn state_derivative_into(
        &self,
        q: &[f64],
        qr_dot: &[f64],
        u: &[f64],
        x_dot: &mut [f64],
    ) -> Result<(), ModelError> {
        check_x_dot(x_dot, NQ + NK)?;
        let q = fixed::<NQ>("q", q)?;
        let qr_dot = fixed::<NK>("qr_dot", qr_dot)?;
        let u = fixed::<NU>("u", u)?;
        let d = M::state_derivative_prepared(&q, &qr_dot, &u, &self.prepared)?;
        x_dot[..NQ].copy_from_slice(d.q_dot.as_slice());
        x_dot[NQ..].copy_from_slice(d.qr_ddot.as_slice());
        Ok(())
    }
    fn linearize_into(
        &self,
        q: &[f64],
        qr_dot: &[f64],
        u: &[f64],
        a: &mut [f64],
        b: &mut [f64],
    ) -> Result<(), ModelError> {
        let q = fixed::<NQ>("q", q)?;
        let qr_dot = fixed::<NK>("qr_dot", qr_dot)?;
        let u = fixed::<NU>("u", u)?;
        M::linearization_prepared_into(&q, &qr_dot, &u, &self.prepared, a, b)
    }
}

/// An output slice has the `n` entries it must hold.
fn check_out(what: &'static str, v: &[f64], n: usize) -> Result<(), ModelError> {
    if v.len() != n {
        return Err(ModelError::WrongLength {
            what,
            expected: n,
            got: v.len(),
        });
    }
    Ok(())
}

/// A heap matrix written row-major into `out` (its rows·cols entries).
fn row_major(m: &DMatrix<f64>, out: &mut [f64]) {
    let c = m.ncols();
    for ((i, j), v) in (0..m.nrows())
        .flat_map(|i| (0..c).map(move |j| (i, j)))
        .zip(out.iter_mut())
    {
        *v = m[(i, j)];
    }
}

/// The output slice of `state_derivative_into` has the `n` = NQ + NK entries of ẋ.
fn check_x_dot(x_dot: &[f64], n: usize) -> Result<(), ModelError> {
    if x_dot.len() != n {
        return Err(ModelError::WrongLength {
            what: "x_dot",
            expected: n,
            got: x_dot.len(),
        });
    }
    Ok(())
}

/// `M::state_derivative` of slices, each checked to have its length.
fn derivative<M, const NQ: usize, const NK: usize, const NU: usize, const NP: usize>(
    q: &[f64],
    qr_dot: &[f64],
    u: &[f64],
    p: &[f64],
) -> Result<crate::StateDerivative<NQ, NK>, ModelError>
where
    M: Model<NQ, NK, NU, NP>,
{
    let q = fixed::<NQ>("q", q)?;
    let qr_dot = fixed::<NK>("qr_dot", qr_dot)?;
    let u = fixed::<NU>("u", u)?;
    let p = fixed::<NP>("params", p)?;
    M::state_derivative(&q, &qr_dot, &u, &p)
}

fn fixed<const N: usize>(what: &'static str, v: &[f64]) -> Result<SVector<f64, N>, ModelError> {
    if v.len() != N {
        return Err(ModelError::WrongLength {
            what,
            expected: N,
            got: v.len(),
        });
    }
    Ok(SVector::<f64, N>::from_column_slice(v))
}

/// `v` in single precision, checked to have `N` entries (the generated `single` models'
/// `DynModel`); an entry beyond f32's range becomes ±∞, which the results then show.
pub(crate) fn narrow<const N: usize>(
    what: &'static str,
    v: &[f64],
) -> Result<SVector<f32, N>, ModelError> {
    Ok(fixed::<N>(what, v)?.map(|x| x as f32))
}

/// A single-precision matrix as a heap matrix of f64 (exact: every f32 is an f64).
pub(crate) fn widen<const R: usize, const C: usize>(m: &SMatrix<f32, R, C>) -> DMatrix<f64> {
    DMatrix::from_iterator(R, C, m.iter().map(|v| f64::from(*v)))
}

/// A single-precision vector as a heap vector of f64.
pub(crate) fn widen_vector<const N: usize>(v: &SVector<f32, N>) -> DVector<f64> {
    DVector::from_iterator(N, v.iter().map(|x| f64::from(*x)))
}

fn dynamic<const R: usize, const C: usize>(m: SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_column_slice(R, C, m.as_slice())
}

impl<M, const NQ: usize, const NK: usize, const NU: usize, const NP: usize> DynModel
    for Erased<M, NQ, NK, NU, NP>
where
    M: Model<NQ, NK, NU, NP>,
{
    fn info(&self) -> &'static ModelInfo {
        M::INFO
    }
    fn single_precision(&self) -> Option<&'static dyn DynModel> {
        M::SINGLE_PRECISION
    }
    fn bodies(&self) -> &'static [BodyInfo] {
        self.1.as_ref().map_or(&[], |b| b.bodies)
    }
    fn body_poses(&self, q: &[f64], p: &[f64]) -> Result<BodyPoses, ModelError> {
        let (q, p) = (fixed::<NQ>("q", q)?, fixed::<NP>("params", p)?);
        Ok(self
            .1
            .as_ref()
            .map_or_else(BodyPoses::default, |b| (b.poses)(&q, &p)))
    }
    fn wheels(&self) -> &'static [&'static str] {
        self.2.as_ref().map_or(&[], |c| c.wheels)
    }
    fn contact_refused(&self) -> Option<&'static str> {
        self.2.as_ref().and_then(|c| c.refused)
    }
    fn contact_forces(
        &self,
        q: &[f64],
        qr_dot: &[f64],
        qr_ddot: &[f64],
        u: &[f64],
        p: &[f64],
    ) -> Result<Vec<WheelForce>, ContactError> {
        let Some(c) = self.2.as_ref().filter(|c| !c.wheels.is_empty()) else {
            return Err(ContactError::NoDiscs);
        };
        if let Some(reason) = c.refused {
            return Err(ContactError::Refused(reason));
        }
        let q = fixed::<NQ>("q", q)?;
        let qr_dot = fixed::<NK>("qr_dot", qr_dot)?;
        let qr_ddot = fixed::<NK>("qr_ddot", qr_ddot)?;
        let u = fixed::<NU>("u", u)?;
        let p = fixed::<NP>("params", p)?;
        let problem = (c.problem)(&q, &qr_dot, &qr_ddot, &u, &p).ok_or(ContactError::NoDiscs)?;
        contact::solve(&problem, c.wheels)
    }
    fn terms(&self, q: &[f64], qr_dot: &[f64], p: &[f64]) -> Result<Terms, ModelError> {
        let q = fixed::<NQ>("q", q)?;
        let qr_dot = fixed::<NK>("qr_dot", qr_dot)?;
        let p = fixed::<NP>("params", p)?;
        let (m, f, se, st) = M::terms(&q, &qr_dot, &p);
        Ok(Terms {
            m: dynamic(m),
            f: DVector::from_column_slice(f.as_slice()),
            se: dynamic(se),
            st: dynamic(st),
        })
    }
    fn mass_matrix(&self, q: &[f64], p: &[f64]) -> Result<DMatrix<f64>, ModelError> {
        let (q, p) = (fixed::<NQ>("q", q)?, fixed::<NP>("params", p)?);
        Ok(dynamic(M::mass_matrix(&q, &p)))
    }
    fn forces(&self, q: &[f64], qr_dot: &[f64], p: &[f64]) -> Result<DVector<f64>, ModelError> {
        let q = fixed::<NQ>("q", q)?;
        let qr_dot = fixed::<NK>("qr_dot", qr_dot)?;
        let p = fixed::<NP>("params", p)?;
        Ok(DVector::from_column_slice(
            M::forces(&q, &qr_dot, &p).as_slice(),
        ))
    }
    fn input_matrix(&self, q: &[f64], p: &[f64]) -> Result<DMatrix<f64>, ModelError> {
        let (q, p) = (fixed::<NQ>("q", q)?, fixed::<NP>("params", p)?);
        Ok(dynamic(M::input_matrix(&q, &p)))
    }
    fn velocity_map(&self, q: &[f64], p: &[f64]) -> Result<DMatrix<f64>, ModelError> {
        let (q, p) = (fixed::<NQ>("q", q)?, fixed::<NP>("params", p)?);
        Ok(dynamic(M::velocity_map(&q, &p)))
    }
    fn energy(&self, q: &[f64], qr_dot: &[f64], p: &[f64]) -> Result<Energy, ModelError> {
        let q = fixed::<NQ>("q", q)?;
        let qr_dot = fixed::<NK>("qr_dot", qr_dot)?;
        let p = fixed::<NP>("params", p)?;
        Ok(M::energy(&q, &qr_dot, &p))
    }
    fn state_derivative(
        &self,
        q: &[f64],
        qr_dot: &[f64],
        u: &[f64],
        p: &[f64],
    ) -> Result<(DVector<f64>, DVector<f64>), ModelError> {
        let d = derivative::<M, NQ, NK, NU, NP>(q, qr_dot, u, p)?;
        Ok((
            DVector::from_column_slice(d.q_dot.as_slice()),
            DVector::from_column_slice(d.qr_ddot.as_slice()),
        ))
    }
    fn state_derivative_into(
        &self,
        q: &[f64],
        qr_dot: &[f64],
        u: &[f64],
        p: &[f64],
        x_dot: &mut [f64],
    ) -> Result<(), ModelError> {
        check_x_dot(x_dot, NQ + NK)?;
        let d = derivative::<M, NQ, NK, NU, NP>(q, qr_dot, u, p)?;
        x_dot[..NQ].copy_from_slice(d.q_dot.as_slice());
        x_dot[NQ..].copy_from_slice(d.qr_ddot.as_slice());
        Ok(())
    }
    fn parameter_jacobian(
        &self,
        q: &[f64],
        qr_dot: &[f64],
        qr_ddot: &[f64],
        u: &[f64],
        p: &[f64],
    ) -> Result<DMatrix<f64>, ModelError> {
        let q = fixed::<NQ>("q", q)?;
        let qr_dot = fixed::<NK>("qr_dot", qr_dot)?;
        let qr_ddot = fixed::<NK>("qr_ddot", qr_ddot)?;
        let u = fixed::<NU>("u", u)?;
        let p = fixed::<NP>("params", p)?;
        Ok(dynamic(M::parameter_jacobian(
            &q, &qr_dot, &qr_ddot, &u, &p,
        )))
    }
    fn linearize(
        &self,
        q: &[f64],
        qr_dot: &[f64],
        u: &[f64],
        p: &[f64],
    ) -> Result<Linearization, ModelError> {
        let q = fixed::<NQ>("q", q)?;
        let qr_dot = fixed::<NK>("qr_dot", qr_dot)?;
        let u = fixed::<NU>("u", u)?;
        let p = fixed::<NP>("params", p)?;
        let l = linearization_blocks::<M, NQ, NK, NU, NP>(&q, &qr_dot, &u, &p)?;
        let n = NQ + NK;
        let mut a = DMatrix::zeros(n, n);
        a.view_mut((0, 0), (NQ, NQ)).copy_from(&l.dqdot_dq);
        a.view_mut((0, NQ), (NQ, NK)).copy_from(&l.s_t);
        a.view_mut((NQ, 0), (NK, NQ)).copy_from(&l.dqrddot_dq);
        a.view_mut((NQ, NQ), (NK, NK)).copy_from(&l.dqrddot_dqr);
        let mut b = DMatrix::zeros(n, NU);
        b.view_mut((NQ, 0), (NK, NU)).copy_from(&l.dqrddot_du);
        let x_dot = DVector::from_iterator(
            n,
            l.x_dot.q_dot.iter().chain(l.x_dot.qr_ddot.iter()).copied(),
        );
        Ok(Linearization { a, b, x_dot })
    }
    fn linearize_into(
        &self,
        q: &[f64],
        qr_dot: &[f64],
        u: &[f64],
        p: &[f64],
        a: &mut [f64],
        b: &mut [f64],
    ) -> Result<(), ModelError> {
        let q = fixed::<NQ>("q", q)?;
        let qr_dot = fixed::<NK>("qr_dot", qr_dot)?;
        let u = fixed::<NU>("u", u)?;
        let p = fixed::<NP>("params", p)?;
        M::linearization_prepared_into(&q, &qr_dot, &u, &M::prepare(&p), a, b)
    }
    fn prepare(&self, p: &[f64]) -> Result<Box<dyn PreparedModel + '_>, ModelError> {
        let p = fixed::<NP>("params", p)?;
        Ok(Box::new(PreparedErased::<M, NQ, NK, NU, NP> {
            prepared: M::prepare(&p),
            model: PhantomData,
        }))
    }
}
