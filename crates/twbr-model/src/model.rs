//! The model-independent, allocation-free layer over the generated functions: the
//! statically sized [`Model`] trait, forward dynamics, the exact linearization's blocks and
//! gain application (all `no_std`).

use crate::info::ModelInfo;
use nalgebra::{RealField, SMatrix, SVector};

/// Energies and dissipated power of a state, (9)–(11) and (15), in double precision
/// (`T = f32` for the generated `single` modules).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy<T = f64> {
    /// Kinetic energy T (9), in J.
    pub kinetic: T,
    /// Potential energy U = U^G + U^E (10)–(11), in J.
    pub potential: T,
    /// Dissipated power q̇ᵀ·∂D/∂q̇ from the dissipation function (15), in W.
    pub dissipation: T,
}

impl<T: Copy + core::ops::Add<Output = T>> Energy<T> {
    /// Total mechanical energy T + U, in J.
    pub fn total(&self) -> T {
        self.kinetic + self.potential
    }
}

/// A generated model with statically sized arguments: `NQ` coordinates,
/// `NK` quasi-velocities, `NU` inputs and `NP` parameters.
///
/// All methods are generated straight-line code: they never allocate and
/// never panic.
pub trait Model<const NQ: usize, const NK: usize, const NU: usize, const NP: usize> {
    /// The model's self-description.
    const INFO: &'static ModelInfo;
    /// The same model in single precision behind the one model interface (a generated
    /// model's `single` module); `None` for a model without one.
    #[cfg(feature = "std")]
    const SINGLE_PRECISION: Option<&'static dyn crate::DynModel> = None;
    /// The reduced mass matrix m(q) = S M Sᵀ (26).
    fn mass_matrix(q: &SVector<f64, NQ>, p: &SVector<f64, NP>) -> SMatrix<f64, NK, NK>;
    /// The force vector f(q, q̇r) = −S(M Ṡᵀ q̇r + V) (28).
    fn forces(
        q: &SVector<f64, NQ>,
        qr_dot: &SVector<f64, NK>,
        p: &SVector<f64, NP>,
    ) -> SVector<f64, NK>;
    /// The input matrix SE(q) (30).
    fn input_matrix(q: &SVector<f64, NQ>, p: &SVector<f64, NP>) -> SMatrix<f64, NK, NU>;
    /// The velocity map Sᵀ(q) of (21): q̇ = Sᵀ(q) q̇r.
    fn velocity_map(q: &SVector<f64, NQ>, p: &SVector<f64, NP>) -> SMatrix<f64, NQ, NK>;
    /// Energies and dissipated power (9)–(11), (15).
    fn energy(q: &SVector<f64, NQ>, qr_dot: &SVector<f64, NK>, p: &SVector<f64, NP>) -> Energy;
    /// (∂r/∂q, ∂r/∂q̇r) of the residual r = f + SE·u − m·q̈r of (24).
    fn residual_jacobian(
        q: &SVector<f64, NQ>,
        qr_dot: &SVector<f64, NK>,
        qr_ddot: &SVector<f64, NK>,
        u: &SVector<f64, NU>,
        p: &SVector<f64, NP>,
    ) -> (SMatrix<f64, NK, NQ>, SMatrix<f64, NK, NK>);
    /// ∂(Sᵀ(q)·q̇r)/∂q of (21).
    fn velocity_jacobian(
        q: &SVector<f64, NQ>,
        qr_dot: &SVector<f64, NK>,
        p: &SVector<f64, NP>,
    ) -> SMatrix<f64, NQ, NQ>;
    /// ∂r/∂p of the residual r = f + SE·u − m·q̈r of (24): with r = 0 along a solution,
    /// ∂q̈r/∂p = m⁻¹·∂r/∂p.
    fn parameter_jacobian(
        q: &SVector<f64, NQ>,
        qr_dot: &SVector<f64, NK>,
        qr_ddot: &SVector<f64, NK>,
        u: &SVector<f64, NU>,
        p: &SVector<f64, NP>,
    ) -> SMatrix<f64, NK, NP>;
    /// m (26), f (28), SE (30) and Sᵀ (21) at once; the default calls the four separate
    /// functions, generated models their fused `dynamics`.
    #[allow(clippy::type_complexity)]
    fn terms(
        q: &SVector<f64, NQ>,
        qr_dot: &SVector<f64, NK>,
        p: &SVector<f64, NP>,
    ) -> (
        SMatrix<f64, NK, NK>,
        SVector<f64, NK>,
        SMatrix<f64, NK, NU>,
        SMatrix<f64, NQ, NK>,
    ) {
        (
            Self::mass_matrix(q, p),
            Self::forces(q, qr_dot, p),
            Self::input_matrix(q, p),
            Self::velocity_map(q, p),
        )
    }
    /// The exact linearization's blocks ([`linearization_blocks`]); the default is built
    /// from the separate functions and nalgebra's Cholesky factorisation, generated
    /// models use their fused `dynamics` and unrolled `MassFactor`.
    fn linearization(
        q: &SVector<f64, NQ>,
        qr_dot: &SVector<f64, NK>,
        u: &SVector<f64, NU>,
        p: &SVector<f64, NP>,
    ) -> Result<LinearizationBlocks<NQ, NK, NU>, ModelError> {
        blocks_from_separate::<Self, NQ, NK, NU, NP>(q, qr_dot, u, p)
    }
    /// Forward dynamics (21), (24); the default is [`state_derivative`], generated models
    /// use their fused, unrolled version.
    fn state_derivative(
        q: &SVector<f64, NQ>,
        qr_dot: &SVector<f64, NK>,
        u: &SVector<f64, NU>,
        p: &SVector<f64, NP>,
    ) -> Result<StateDerivative<NQ, NK>, ModelError> {
        state_derivative::<Self, NQ, NK, NU, NP>(q, qr_dot, u, p)
    }
    /// One parameter set with its parameter-only work done once (a generated model's
    /// `Evaluator`: the parameters and their coefficients), for many states at the same
    /// parameters ([`crate::DynModel::prepare`]).
    type Prepared: Send + Sync + 'static;
    /// The parameters `p`, prepared.
    fn prepare(p: &SVector<f64, NP>) -> Self::Prepared;
    /// [`Model::state_derivative`] at prepared parameters: the same numbers, without
    /// recomputing the coefficients.
    fn state_derivative_prepared(
        q: &SVector<f64, NQ>,
        qr_dot: &SVector<f64, NK>,
        u: &SVector<f64, NU>,
        prepared: &Self::Prepared,
    ) -> Result<StateDerivative<NQ, NK>, ModelError>;
    /// [`Model::linearization`] at prepared parameters.
    fn linearization_prepared(
        q: &SVector<f64, NQ>,
        qr_dot: &SVector<f64, NK>,
        u: &SVector<f64, NU>,
        prepared: &Self::Prepared,
    ) -> Result<LinearizationBlocks<NQ, NK, NU>, ModelError>;
    /// [`Model::linearization_prepared`] written row-major into `a` ((NQ + NK)², A =
    /// ∂ẋ/∂x) and `b` ((NQ + NK)·NU, B = ∂ẋ/∂u), numpy's layout: the same numbers and
    /// errors, and an error naming a slice of the wrong length. The default copies the
    /// blocks ([`linearization_rows`]); generated models write the rows as they compute
    /// them, without the blocks in between.
    fn linearization_prepared_into(
        q: &SVector<f64, NQ>,
        qr_dot: &SVector<f64, NK>,
        u: &SVector<f64, NU>,
        prepared: &Self::Prepared,
        a: &mut [f64],
        b: &mut [f64],
    ) -> Result<(), ModelError> {
        linearization_rows(&Self::linearization_prepared(q, qr_dot, u, prepared)?, a, b)
    }
}

/// The four [`Model`] items of a hand-written model with nothing to precompute per
/// parameter set: its prepared parameters are the parameters, and the prepared functions
/// are [`Model::state_derivative`] and [`Model::linearization`]. Inside `impl Model<NQ, NK,
/// NU, NP> for …`: `twbr_model::unprepared!(NQ, NK, NU, NP);`.
#[macro_export]
macro_rules! unprepared {
    ($nq:expr, $nk:expr, $nu:expr, $np:expr) => {
        type Prepared = $crate::nalgebra::SVector<f64, { $np }>;
        fn prepare(p: &$crate::nalgebra::SVector<f64, { $np }>) -> Self::Prepared {
            *p
        }
        fn state_derivative_prepared(
            q: &$crate::nalgebra::SVector<f64, { $nq }>,
            qr_dot: &$crate::nalgebra::SVector<f64, { $nk }>,
            u: &$crate::nalgebra::SVector<f64, { $nu }>,
            prepared: &Self::Prepared,
        ) -> Result<$crate::StateDerivative<{ $nq }, { $nk }>, $crate::ModelError> {
            <Self as $crate::Model<{ $nq }, { $nk }, { $nu }, { $np }>>::state_derivative(
                q, qr_dot, u, prepared,
            )
        }
        fn linearization_prepared(
            q: &$crate::nalgebra::SVector<f64, { $nq }>,
            qr_dot: &$crate::nalgebra::SVector<f64, { $nk }>,
            u: &$crate::nalgebra::SVector<f64, { $nu }>,
            prepared: &Self::Prepared,
        ) -> Result<$crate::LinearizationBlocks<{ $nq }, { $nk }, { $nu }>, $crate::ModelError> {
            <Self as $crate::Model<{ $nq }, { $nk }, { $nu }, { $np }>>::linearization(
                q, qr_dot, u, prepared,
            )
        }
    };
}

/// The time derivative of the state [q, q̇r], in double precision (`T = f32` for the
/// generated `single` modules).
#[derive(Debug, Clone, PartialEq)]
pub struct StateDerivative<const NQ: usize, const NK: usize, T = f64> {
    /// q̇ = Sᵀ(q) q̇r (21).
    pub q_dot: SVector<T, NQ>,
    /// q̈r = m(q)⁻¹ (f(q, q̇r) + SE(q) u) (24).
    pub qr_ddot: SVector<T, NK>,
}

/// Why a model could not be evaluated.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelError {
    /// An argument had the wrong number of entries.
    WrongLength {
        /// Which argument (`q`, `qr_dot`, `u` or `params`).
        what: &'static str,
        /// How many entries the model needs.
        expected: usize,
        /// How many were given.
        got: usize,
    },
    /// m(q) is not positive definite at this state, so q̈r is undefined.
    SingularMassMatrix,
}

impl core::fmt::Display for ModelError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ModelError::WrongLength {
                what,
                expected,
                got,
            } => {
                write!(f, "{what} needs {expected} numbers, got {got}")
            }
            ModelError::SingularMassMatrix => {
                write!(
                    f,
                    "the mass matrix m(q) is not positive definite at this state"
                )
            }
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for ModelError {}

/// Forward dynamics (21), (24): q̇ = Sᵀ q̇r and q̈r solved from
/// m(q) q̈r = f(q, q̇r) + SE(q) u by Cholesky factorisation. Allocation-free.
pub fn state_derivative<M, const NQ: usize, const NK: usize, const NU: usize, const NP: usize>(
    q: &SVector<f64, NQ>,
    qr_dot: &SVector<f64, NK>,
    u: &SVector<f64, NU>,
    p: &SVector<f64, NP>,
) -> Result<StateDerivative<NQ, NK>, ModelError>
where
    M: Model<NQ, NK, NU, NP> + ?Sized,
{
    let m = M::mass_matrix(q, p);
    let rhs = M::forces(q, qr_dot, p) + M::input_matrix(q, p) * u;
    let chol = m.cholesky().ok_or(ModelError::SingularMassMatrix)?;
    let qr_ddot = chol.solve(&rhs);
    if !qr_ddot.iter().all(|v| v.is_finite()) {
        return Err(ModelError::SingularMassMatrix);
    }
    Ok(StateDerivative {
        q_dot: M::velocity_map(q, p) * qr_dot,
        qr_ddot,
    })
}

/// The blocks of the exact linearization of ẋ = [Sᵀ(q)q̇r, q̈r] at x = [q, q̇r] and u:
/// A = [[`dqdot_dq`, `s_t`], [`dqrddot_dq`, `dqrddot_dqr`]], B = [[0], [`dqrddot_du`]].
/// (`T = f32` for the generated `single` modules.)
#[derive(Debug, Clone, PartialEq)]
pub struct LinearizationBlocks<const NQ: usize, const NK: usize, const NU: usize, T = f64> {
    /// ∂(Sᵀq̇r)/∂q (21).
    pub dqdot_dq: SMatrix<T, NQ, NQ>,
    /// Sᵀ(q) = ∂q̇/∂q̇r (21).
    pub s_t: SMatrix<T, NQ, NK>,
    /// ∂q̈r/∂q = m⁻¹·∂r/∂q.
    pub dqrddot_dq: SMatrix<T, NK, NQ>,
    /// ∂q̈r/∂q̇r = m⁻¹·∂r/∂q̇r.
    pub dqrddot_dqr: SMatrix<T, NK, NK>,
    /// ∂q̈r/∂u = m⁻¹·SE.
    pub dqrddot_du: SMatrix<T, NK, NU>,
    /// ẋ at the point: q̇ = Sᵀq̇r and q̈r.
    pub x_dot: StateDerivative<NQ, NK, T>,
}

/// An output slice has the `n` entries it must hold.
fn check_len(what: &'static str, v: &[f64], n: usize) -> Result<(), ModelError> {
    if v.len() != n {
        return Err(ModelError::WrongLength {
            what,
            expected: n,
            got: v.len(),
        });
    }
    Ok(())
}

/// The lengths of the row-major `a` ((NQ + NK)²) and `b` ((NQ + NK)·NU) of a
/// linearization, or an error naming the slice of the wrong length.
pub(crate) fn check_rows<const NQ: usize, const NK: usize, const NU: usize>(
    a: &[f64],
    b: &[f64],
) -> Result<(), ModelError> {
    let n = NQ + NK;
    check_len("a", a, n * n)?;
    check_len("b", b, n * NU)
}

/// The blocks of a linearization row-major into `a` ((NQ + NK)², A = [[`dqdot_dq`, `s_t`],
/// [`dqrddot_dq`, `dqrddot_dqr`]]) and `b` ((NQ + NK)·NU, B = [[0], [`dqrddot_du`]]); an
/// error naming a slice of the wrong length.
pub(crate) fn linearization_rows<const NQ: usize, const NK: usize, const NU: usize>(
    l: &LinearizationBlocks<NQ, NK, NU>,
    a: &mut [f64],
    b: &mut [f64],
) -> Result<(), ModelError> {
    check_rows::<NQ, NK, NU>(a, b)?;
    let n = (NQ + NK).max(1);
    let (a_q, a_qr) = a.split_at_mut((NQ * n).min(a.len()));
    for (i, row) in a_q.chunks_exact_mut(n).enumerate() {
        let (left, right) = row.split_at_mut(NQ);
        left.iter_mut()
            .zip(l.dqdot_dq.row(i).iter())
            .for_each(|(o, v)| *o = *v);
        right
            .iter_mut()
            .zip(l.s_t.row(i).iter())
            .for_each(|(o, v)| *o = *v);
    }
    for (k, row) in a_qr.chunks_exact_mut(n).enumerate() {
        let (left, right) = row.split_at_mut(NQ);
        left.iter_mut()
            .zip(l.dqrddot_dq.row(k).iter())
            .for_each(|(o, v)| *o = *v);
        right
            .iter_mut()
            .zip(l.dqrddot_dqr.row(k).iter())
            .for_each(|(o, v)| *o = *v);
    }
    let (b_q, b_qr) = b.split_at_mut((NQ * NU).min(b.len()));
    b_q.fill(0.0);
    for (k, row) in b_qr.chunks_exact_mut(NU.max(1)).enumerate() {
        row.iter_mut()
            .zip(l.dqrddot_du.row(k).iter())
            .for_each(|(o, v)| *o = *v);
    }
    Ok(())
}

/// The exact linearization's blocks from the generated Jacobians, with one Cholesky
/// factorisation of m: r(q, q̇r, q̈r, u) = f + SE·u − m·q̈r vanishes along the motion, so
/// ∂q̈r/∂(q, q̇r) = m⁻¹·∂r/∂(q, q̇r) at q̈r = m⁻¹(f + SE·u), and ∂q̈r/∂u = m⁻¹·SE
/// ([`Model::linearization`]). Allocation-free.
pub fn linearization_blocks<M, const NQ: usize, const NK: usize, const NU: usize, const NP: usize>(
    q: &SVector<f64, NQ>,
    qr_dot: &SVector<f64, NK>,
    u: &SVector<f64, NU>,
    p: &SVector<f64, NP>,
) -> Result<LinearizationBlocks<NQ, NK, NU>, ModelError>
where
    M: Model<NQ, NK, NU, NP> + ?Sized,
{
    M::linearization(q, qr_dot, u, p)
}

/// The default of [`Model::linearization`]: from the separate functions.
fn blocks_from_separate<M, const NQ: usize, const NK: usize, const NU: usize, const NP: usize>(
    q: &SVector<f64, NQ>,
    qr_dot: &SVector<f64, NK>,
    u: &SVector<f64, NU>,
    p: &SVector<f64, NP>,
) -> Result<LinearizationBlocks<NQ, NK, NU>, ModelError>
where
    M: Model<NQ, NK, NU, NP> + ?Sized,
{
    let chol = M::mass_matrix(q, p)
        .cholesky()
        .ok_or(ModelError::SingularMassMatrix)?;
    let se = M::input_matrix(q, p);
    let qr_ddot = chol.solve(&(M::forces(q, qr_dot, p) + se * u));
    let (dr_dq, dr_dqr) = M::residual_jacobian(q, qr_dot, &qr_ddot, u, p);
    let s_t = M::velocity_map(q, p);
    let blocks = LinearizationBlocks {
        dqdot_dq: M::velocity_jacobian(q, qr_dot, p),
        dqrddot_dq: chol.solve(&dr_dq),
        dqrddot_dqr: chol.solve(&dr_dqr),
        dqrddot_du: chol.solve(&se),
        x_dot: StateDerivative {
            q_dot: s_t * qr_dot,
            qr_ddot,
        },
        s_t,
    };
    let finite = |s: &[f64]| s.iter().all(|v| v.is_finite());
    if !(finite(blocks.dqrddot_dq.as_slice())
        && finite(blocks.dqrddot_dqr.as_slice())
        && finite(blocks.dqrddot_du.as_slice())
        && finite(blocks.x_dot.qr_ddot.as_slice()))
    {
        return Err(ModelError::SingularMassMatrix);
    }
    Ok(blocks)
}

/// State feedback u = u0 − K·(x − x0) (e.g. an LQR gain about an operating point x0, u0),
/// allocation-free for a controller loop, in either precision.
pub fn apply_gain<T: RealField + Copy, const NX: usize, const NU: usize>(
    u0: &SVector<T, NU>,
    k: &SMatrix<T, NU, NX>,
    x: &SVector<T, NX>,
    x0: &SVector<T, NX>,
) -> SVector<T, NU> {
    u0 - k * (x - x0)
}

/// The state x = [q, q̇r] as one vector (`NX` must be `NQ + NK`; `None` otherwise), in
/// either precision.
pub fn state_vector<T: RealField + Copy, const NQ: usize, const NK: usize, const NX: usize>(
    q: &SVector<T, NQ>,
    qr_dot: &SVector<T, NK>,
) -> Option<SVector<T, NX>> {
    if NQ + NK != NX {
        return None;
    }
    let mut x = SVector::<T, NX>::zeros();
    x.as_mut_slice()[..NQ].copy_from_slice(q.as_slice());
    x.as_mut_slice()[NQ..].copy_from_slice(qr_dot.as_slice());
    Some(x)
}
