//! What every generated model module has in common, written once: `model_glue!()`,
//! invoked at the end of each module under `generated/`.
//!
//! The macro expands in the generated module and reads its model-specific items by name:
//! the sizes `NQ NK NU NP NC`, `INFO`, `Params`, the seven functions of the IR's tapes
//! (`mass_matrix` … `velocity_jacobian`), `Coefficients::new`, `dynamics` and the unrolled
//! `MassFactor::new`/`MassFactor::solve`. It defines `NX`, the structs `Coefficients`,
//! `Dynamics`, `MassFactor` and `Model` (with its [`crate::Model`] impl), and the free
//! functions `state_derivative_with`, `state_derivative` and `linearize`.

/// The items common to every generated model (see the module doc).
macro_rules! model_glue {
    () => {
        /// Number of states x = [q, q̇r].
        pub const NX: usize = NQ + NK;

        /// The parameter-only subexpressions of m, f, SE and Sᵀ, computed once per
        /// parameter set by `Coefficients::new` and read by `dynamics`.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Coefficients {
            k: [f64; NC],
        }

        impl From<&Params> for Coefficients {
            fn from(p: &Params) -> Self {
                Coefficients::new(p)
            }
        }

        /// m(q) (26), f(q, q̇r) (28), SE(q) (30) and Sᵀ(q) (21) from one pass (`dynamics`).
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Dynamics {
            /// The reduced mass matrix m(q).
            pub m: nalgebra::SMatrix<f64, NK, NK>,
            /// The force vector f(q, q̇r).
            pub f: nalgebra::SVector<f64, NK>,
            /// The input matrix SE(q).
            pub se: nalgebra::SMatrix<f64, NK, NU>,
            /// The velocity map Sᵀ(q).
            pub s_t: nalgebra::SMatrix<f64, NQ, NK>,
        }

        /// The Cholesky factorisation m = L·Lᵀ of the mass matrix, unrolled over m's zero
        /// pattern (and its fill-in).
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct MassFactor {
            l: nalgebra::SMatrix<f64, NK, NK>,
            inv: nalgebra::SVector<f64, NK>,
        }

        /// Forward dynamics with precomputed coefficients: q̇ = Sᵀ q̇r (21) and q̈r from
        /// m q̈r = f + SE u (24) through `dynamics` and `MassFactor`. Allocation-free;
        /// an error only when m(q) is not positive definite.
        #[inline]
        pub fn state_derivative_with(
            q: &nalgebra::SVector<f64, NQ>,
            qr_dot: &nalgebra::SVector<f64, NK>,
            u: &nalgebra::SVector<f64, NU>,
            coefficients: &Coefficients,
        ) -> Result<$crate::StateDerivative<NQ, NK>, $crate::ModelError> {
            let d = dynamics(q, qr_dot, coefficients);
            let qr_ddot = MassFactor::new(&d.m)?.solve(&(d.f + d.se * u));
            if !qr_ddot.iter().all(|v| v.is_finite()) {
                return Err($crate::ModelError::SingularMassMatrix);
            }
            Ok($crate::StateDerivative {
                q_dot: d.s_t * qr_dot,
                qr_ddot,
            })
        }

        /// Forward dynamics: q̇ = Sᵀ q̇r (21) and q̈r from m q̈r = f + SE u (24).
        /// Allocation-free; an error only when m(q) is not positive definite.
        pub fn state_derivative(
            q: &nalgebra::SVector<f64, NQ>,
            qr_dot: &nalgebra::SVector<f64, NK>,
            u: &nalgebra::SVector<f64, NU>,
            p: &Params,
        ) -> Result<$crate::StateDerivative<NQ, NK>, $crate::ModelError> {
            state_derivative_with(q, qr_dot, u, &Coefficients::new(p))
        }

        /// The exact linearization of ẋ = [Sᵀ(q)q̇r, q̈r] at any state x = [q, q̇r] and
        /// input u: `(A, B)` with A = ∂ẋ/∂x = [[∂(Sᵀq̇r)/∂q, Sᵀ], [m⁻¹∂r/∂q, m⁻¹∂r/∂q̇r]]
        /// and B = ∂ẋ/∂u = [[0], [m⁻¹SE]], from `residual_jacobian` and
        /// `velocity_jacobian` at q̈r = m⁻¹(f + SE u), with one factorisation of m.
        /// Allocation-free; an error only when m(q) is not positive definite.
        #[allow(clippy::type_complexity)]
        pub fn linearize(
            q: &nalgebra::SVector<f64, NQ>,
            qr_dot: &nalgebra::SVector<f64, NK>,
            u: &nalgebra::SVector<f64, NU>,
            p: &Params,
        ) -> Result<
            (
                nalgebra::SMatrix<f64, NX, NX>,
                nalgebra::SMatrix<f64, NX, NU>,
            ),
            $crate::ModelError,
        > {
            let d = dynamics(q, qr_dot, &Coefficients::new(p));
            let m = MassFactor::new(&d.m)?;
            let qr_ddot = m.solve(&(d.f + d.se * u));
            let (dr_dq, dr_dqr) = residual_jacobian(q, qr_dot, &qr_ddot, u, p);
            let mut a = nalgebra::SMatrix::<f64, NX, NX>::zeros();
            let mut b = nalgebra::SMatrix::<f64, NX, NU>::zeros();
            a.fixed_view_mut::<NQ, NQ>(0, 0)
                .copy_from(&velocity_jacobian(q, qr_dot, p));
            a.fixed_view_mut::<NQ, NK>(0, NQ).copy_from(&d.s_t);
            a.fixed_view_mut::<NK, NQ>(NQ, 0)
                .copy_from(&m.solve(&dr_dq));
            a.fixed_view_mut::<NK, NK>(NQ, NQ)
                .copy_from(&m.solve(&dr_dqr));
            b.fixed_view_mut::<NK, NU>(NQ, 0).copy_from(&m.solve(&d.se));
            if !(a.iter().all(|v| v.is_finite()) && b.iter().all(|v| v.is_finite())) {
                return Err($crate::ModelError::SingularMassMatrix);
            }
            Ok((a, b))
        }

        /// This model as a [`crate::Model`] (statically sized) and, through
        /// `crate::Erased`, a `crate::DynModel`.
        #[derive(Debug, Clone, Copy, Default)]
        pub struct Model;

        impl $crate::Model<NQ, NK, NU, NP> for Model {
            const INFO: &'static $crate::ModelInfo = &INFO;
            fn mass_matrix(
                q: &nalgebra::SVector<f64, NQ>,
                p: &nalgebra::SVector<f64, NP>,
            ) -> nalgebra::SMatrix<f64, NK, NK> {
                mass_matrix(q, &Params::from_vector(p))
            }
            fn forces(
                q: &nalgebra::SVector<f64, NQ>,
                qr_dot: &nalgebra::SVector<f64, NK>,
                p: &nalgebra::SVector<f64, NP>,
            ) -> nalgebra::SVector<f64, NK> {
                forces(q, qr_dot, &Params::from_vector(p))
            }
            fn input_matrix(
                q: &nalgebra::SVector<f64, NQ>,
                p: &nalgebra::SVector<f64, NP>,
            ) -> nalgebra::SMatrix<f64, NK, NU> {
                input_matrix(q, &Params::from_vector(p))
            }
            fn velocity_map(
                q: &nalgebra::SVector<f64, NQ>,
                p: &nalgebra::SVector<f64, NP>,
            ) -> nalgebra::SMatrix<f64, NQ, NK> {
                velocity_map(q, &Params::from_vector(p))
            }
            fn energy(
                q: &nalgebra::SVector<f64, NQ>,
                qr_dot: &nalgebra::SVector<f64, NK>,
                p: &nalgebra::SVector<f64, NP>,
            ) -> $crate::Energy {
                energy(q, qr_dot, &Params::from_vector(p))
            }
            fn residual_jacobian(
                q: &nalgebra::SVector<f64, NQ>,
                qr_dot: &nalgebra::SVector<f64, NK>,
                qr_ddot: &nalgebra::SVector<f64, NK>,
                u: &nalgebra::SVector<f64, NU>,
                p: &nalgebra::SVector<f64, NP>,
            ) -> (
                nalgebra::SMatrix<f64, NK, NQ>,
                nalgebra::SMatrix<f64, NK, NK>,
            ) {
                residual_jacobian(q, qr_dot, qr_ddot, u, &Params::from_vector(p))
            }
            fn velocity_jacobian(
                q: &nalgebra::SVector<f64, NQ>,
                qr_dot: &nalgebra::SVector<f64, NK>,
                p: &nalgebra::SVector<f64, NP>,
            ) -> nalgebra::SMatrix<f64, NQ, NQ> {
                velocity_jacobian(q, qr_dot, &Params::from_vector(p))
            }
            fn state_derivative(
                q: &nalgebra::SVector<f64, NQ>,
                qr_dot: &nalgebra::SVector<f64, NK>,
                u: &nalgebra::SVector<f64, NU>,
                p: &nalgebra::SVector<f64, NP>,
            ) -> Result<$crate::StateDerivative<NQ, NK>, $crate::ModelError> {
                state_derivative(q, qr_dot, u, &Params::from_vector(p))
            }
        }
    };
}

pub(crate) use model_glue;
