//! What every generated model module has in common, written once: `model_glue!(cholesky)`
//! or `model_glue!(recursion)`, invoked at the end of each module under `generated/`.
//!
//! The macro expands in the generated module and reads its model-specific items by name:
//! the sizes `NQ NK NU NP NC`, `INFO`, `Params`, the eight functions of the IR's tapes
//! (`mass_matrix` … `velocity_jacobian`), `Coefficients::new`, `dynamics`, `equations` and
//! the unrolled `MassFactor::new`/`MassFactor::solve`, and `NT` with `Configuration`'s
//! `new` and four methods; with `recursion`, also `forward_dynamics` (the articulated-body
//! recursion, which codegen emits where it has fewer operations than m, f, SE and the
//! factorisation of m). It defines `NX`, the structs `Coefficients`, `Dynamics`,
//! `Equations`, `Configuration`, `Evaluator`, `MassFactor` and `Model` (with its
//! [`crate::Model`] impl), and the free functions `state_derivative_with`,
//! `state_derivative` and `linearize`; `state_derivative_with` takes q̈r from
//! `forward_dynamics` (`recursion`) or from `dynamics` and `MassFactor` (`cholesky`).
//!
//! Each generated module also has a submodule `single` with the same tape functions,
//! `Params`, `Coefficients::new`, `dynamics`, `MassFactor` (and `forward_dynamics`) in f32,
//! ending in `model_glue!(single, cholesky)` or `model_glue!(single, recursion)`: the same
//! items in single precision (`@scalar f32`), and a unit struct `Model` that is the
//! single-precision model as a [`crate::DynModel`] (what `twbr eval --precision f32`
//! evaluates).

/// The items common to every generated model (see the module doc).
macro_rules! model_glue {
    // A model module: the double-precision items and the statically sized `Model`.
    // `$path` is how `state_derivative_with` gets q̈r (see the `@accelerations` arms).
    ($path:ident) => {
        /// Number of states x = [q, q̇r].
        pub const NX: usize = NQ + NK;

        $crate::glue::model_glue!(@scalar f64, $path);

        /// This model as a [`crate::Model`] (statically sized) and, through
        /// `crate::Erased`, a `crate::DynModel`.
        #[derive(Debug, Clone, Copy, Default)]
        pub struct Model;

        impl $crate::Model<NQ, NK, NU, NP> for Model {
            const INFO: &'static $crate::ModelInfo = &INFO;
            #[cfg(feature = "std")]
            const SINGLE_PRECISION: Option<&'static dyn $crate::DynModel> = Some(&single::Model);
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
            fn parameter_jacobian(
                q: &nalgebra::SVector<f64, NQ>,
                qr_dot: &nalgebra::SVector<f64, NK>,
                qr_ddot: &nalgebra::SVector<f64, NK>,
                u: &nalgebra::SVector<f64, NU>,
                p: &nalgebra::SVector<f64, NP>,
            ) -> nalgebra::SMatrix<f64, NK, NP> {
                parameter_jacobian(q, qr_dot, qr_ddot, u, &Params::from_vector(p))
            }
            fn terms(
                q: &nalgebra::SVector<f64, NQ>,
                qr_dot: &nalgebra::SVector<f64, NK>,
                p: &nalgebra::SVector<f64, NP>,
            ) -> (
                nalgebra::SMatrix<f64, NK, NK>,
                nalgebra::SVector<f64, NK>,
                nalgebra::SMatrix<f64, NK, NU>,
                nalgebra::SMatrix<f64, NQ, NK>,
            ) {
                let d = dynamics(q, qr_dot, &Coefficients::new(&Params::from_vector(p)));
                (d.m, d.f, d.se, d.s_t)
            }
            fn linearization(
                q: &nalgebra::SVector<f64, NQ>,
                qr_dot: &nalgebra::SVector<f64, NK>,
                u: &nalgebra::SVector<f64, NU>,
                p: &nalgebra::SVector<f64, NP>,
            ) -> Result<$crate::LinearizationBlocks<NQ, NK, NU>, $crate::ModelError> {
                let p = Params::from_vector(p);
                linearization_with(q, qr_dot, u, &p, &Coefficients::new(&p))
            }
            fn state_derivative(
                q: &nalgebra::SVector<f64, NQ>,
                qr_dot: &nalgebra::SVector<f64, NK>,
                u: &nalgebra::SVector<f64, NU>,
                p: &nalgebra::SVector<f64, NP>,
            ) -> Result<$crate::StateDerivative<NQ, NK>, $crate::ModelError> {
                state_derivative(q, qr_dot, u, &Params::from_vector(p))
            }
            type Prepared = Evaluator;
            fn prepare(p: &nalgebra::SVector<f64, NP>) -> Evaluator {
                Evaluator::new(&Params::from_vector(p))
            }
            fn state_derivative_prepared(
                q: &nalgebra::SVector<f64, NQ>,
                qr_dot: &nalgebra::SVector<f64, NK>,
                u: &nalgebra::SVector<f64, NU>,
                prepared: &Evaluator,
            ) -> Result<$crate::StateDerivative<NQ, NK>, $crate::ModelError> {
                prepared.state_derivative(q, qr_dot, u)
            }
            fn linearization_prepared(
                q: &nalgebra::SVector<f64, NQ>,
                qr_dot: &nalgebra::SVector<f64, NK>,
                u: &nalgebra::SVector<f64, NU>,
                prepared: &Evaluator,
            ) -> Result<$crate::LinearizationBlocks<NQ, NK, NU>, $crate::ModelError> {
                linearization_with(q, qr_dot, u, prepared.params(), prepared.coefficients())
            }
            fn linearization_prepared_into(
                q: &nalgebra::SVector<f64, NQ>,
                qr_dot: &nalgebra::SVector<f64, NK>,
                u: &nalgebra::SVector<f64, NU>,
                prepared: &Evaluator,
                a: &mut [f64],
                b: &mut [f64],
            ) -> Result<(), $crate::ModelError> {
                linearization_rows_with(
                    q,
                    qr_dot,
                    u,
                    (prepared.params(), prepared.coefficients()),
                    a,
                    b,
                )
            }
        }

        /// `linearization_with` written row-major into `a` (A, NX·NX) and `b` (B, NX·NU):
        /// the rows `solved_rows` computes are those of A's and B's lower blocks already,
        /// so they are copied as they are (no blocks in between); the same numbers and
        /// errors, and an error naming a slice of the wrong length.
        #[inline]
        fn linearization_rows_with(
            q: &nalgebra::SVector<f64, NQ>,
            qr_dot: &nalgebra::SVector<f64, NK>,
            u: &nalgebra::SVector<f64, NU>,
            (p, coefficients): (&Params, &Coefficients),
            a: &mut [f64],
            b: &mut [f64],
        ) -> Result<(), $crate::ModelError> {
            $crate::model::check_rows::<NQ, NK, NU>(a, b)?;
            let mut rows = [[0.0; NJ]; NK];
            let (dqdot_dq, s_t, _) = solved_rows(q, qr_dot, u, p, coefficients, &mut rows)?;
            let (a_q, a_qr) = a.split_at_mut(NQ * NX);
            for (i, row) in a_q.chunks_exact_mut(NX).enumerate() {
                let (left, right) = row.split_at_mut(NQ);
                for (o, v) in left.iter_mut().zip(dqdot_dq.row(i).iter()) {
                    *o = *v;
                }
                for (o, v) in right.iter_mut().zip(s_t.row(i).iter()) {
                    *o = *v;
                }
            }
            let (b_q, b_qr) = b.split_at_mut(NQ * NU);
            b_q.fill(0.0);
            for (i, (row, solved)) in a_qr.chunks_exact_mut(NX).zip(rows.iter()).enumerate() {
                let (x, du) = solved.split_at(NX);
                row.copy_from_slice(x);
                b_qr[i * NU..(i + 1) * NU].copy_from_slice(du);
            }
            Ok(())
        }
    };
    // Its `single` submodule: the same items in f32, and `Model` as a `DynModel`.
    (single, $path:ident) => {
        $crate::glue::model_glue!(@scalar f32, $path);

        /// A = [[∂(Sᵀq̇r)/∂q, Sᵀ], [∂q̈r/∂q, ∂q̈r/∂q̇r]] and B = [[0], [∂q̈r/∂u]] from the
        /// blocks.
        #[allow(clippy::type_complexity)]
        #[inline]
        fn assemble(
            l: &$crate::LinearizationBlocks<NQ, NK, NU, f32>,
        ) -> (
            nalgebra::SMatrix<f32, NX, NX>,
            nalgebra::SMatrix<f32, NX, NU>,
        ) {
            let mut a = nalgebra::SMatrix::<f32, NX, NX>::zeros();
            let mut b = nalgebra::SMatrix::<f32, NX, NU>::zeros();
            a.fixed_view_mut::<NQ, NQ>(0, 0).copy_from(&l.dqdot_dq);
            a.fixed_view_mut::<NQ, NK>(0, NQ).copy_from(&l.s_t);
            a.fixed_view_mut::<NK, NQ>(NQ, 0).copy_from(&l.dqrddot_dq);
            a.fixed_view_mut::<NK, NK>(NQ, NQ).copy_from(&l.dqrddot_dqr);
            b.fixed_view_mut::<NK, NU>(NQ, 0).copy_from(&l.dqrddot_du);
            (a, b)
        }

        /// This model in single precision behind the one model interface: f64 slices in,
        /// converted to f32, evaluated by this module's functions, widened back.
        #[derive(Debug, Clone, Copy, Default)]
        pub struct Model;

        /// The parameters of an f64 slice, rounded to f32.
        #[cfg(feature = "std")]
        fn params(p: &[f64]) -> Result<Params, $crate::ModelError> {
            Ok(Params::from_vector(&$crate::erased::narrow::<NP>("params", p)?))
        }

        #[cfg(feature = "std")]
        impl $crate::DynModel for Model {
            fn info(&self) -> &'static $crate::ModelInfo {
                &INFO
            }
            fn label(&self) -> &'static str {
                "f32"
            }
            fn mass_matrix(
                &self,
                q: &[f64],
                p: &[f64],
            ) -> Result<nalgebra::DMatrix<f64>, $crate::ModelError> {
                let q = $crate::erased::narrow::<NQ>("q", q)?;
                let p = params(p)?;
                Ok($crate::erased::widen(&mass_matrix(&q, &p)))
            }
            fn forces(
                &self,
                q: &[f64],
                qr_dot: &[f64],
                p: &[f64],
            ) -> Result<nalgebra::DVector<f64>, $crate::ModelError> {
                let q = $crate::erased::narrow::<NQ>("q", q)?;
                let qr_dot = $crate::erased::narrow::<NK>("qr_dot", qr_dot)?;
                let p = params(p)?;
                Ok($crate::erased::widen_vector(&forces(&q, &qr_dot, &p)))
            }
            fn input_matrix(
                &self,
                q: &[f64],
                p: &[f64],
            ) -> Result<nalgebra::DMatrix<f64>, $crate::ModelError> {
                let q = $crate::erased::narrow::<NQ>("q", q)?;
                let p = params(p)?;
                Ok($crate::erased::widen(&input_matrix(&q, &p)))
            }
            fn velocity_map(
                &self,
                q: &[f64],
                p: &[f64],
            ) -> Result<nalgebra::DMatrix<f64>, $crate::ModelError> {
                let q = $crate::erased::narrow::<NQ>("q", q)?;
                let p = params(p)?;
                Ok($crate::erased::widen(&velocity_map(&q, &p)))
            }
            fn energy(
                &self,
                q: &[f64],
                qr_dot: &[f64],
                p: &[f64],
            ) -> Result<$crate::Energy, $crate::ModelError> {
                let q = $crate::erased::narrow::<NQ>("q", q)?;
                let qr_dot = $crate::erased::narrow::<NK>("qr_dot", qr_dot)?;
                let p = params(p)?;
                let e = energy(&q, &qr_dot, &p);
                Ok($crate::Energy {
                    kinetic: f64::from(e.kinetic),
                    potential: f64::from(e.potential),
                    dissipation: f64::from(e.dissipation),
                })
            }
            fn state_derivative(
                &self,
                q: &[f64],
                qr_dot: &[f64],
                u: &[f64],
                p: &[f64],
            ) -> Result<(nalgebra::DVector<f64>, nalgebra::DVector<f64>), $crate::ModelError> {
                let q = $crate::erased::narrow::<NQ>("q", q)?;
                let qr_dot = $crate::erased::narrow::<NK>("qr_dot", qr_dot)?;
                let u = $crate::erased::narrow::<NU>("u", u)?;
                let p = params(p)?;
                let d = state_derivative(&q, &qr_dot, &u, &p)?;
                Ok((
                    $crate::erased::widen_vector(&d.q_dot),
                    $crate::erased::widen_vector(&d.qr_ddot),
                ))
            }
            fn linearize(
                &self,
                q: &[f64],
                qr_dot: &[f64],
                u: &[f64],
                p: &[f64],
            ) -> Result<$crate::Linearization, $crate::ModelError> {
                let q = $crate::erased::narrow::<NQ>("q", q)?;
                let qr_dot = $crate::erased::narrow::<NK>("qr_dot", qr_dot)?;
                let u = $crate::erased::narrow::<NU>("u", u)?;
                let p = params(p)?;
                // One pass for A, B and ẋ (the blocks hold ẋ at the point).
                let l = linearization_with(&q, &qr_dot, &u, &p, &Coefficients::new(&p))?;
                let (a, b) = assemble(&l);
                let x_dot = l.x_dot.q_dot.iter().chain(l.x_dot.qr_ddot.iter());
                Ok($crate::Linearization {
                    a: $crate::erased::widen(&a),
                    b: $crate::erased::widen(&b),
                    x_dot: nalgebra::DVector::from_iterator(
                        NX,
                        x_dot.map(|v| f64::from(*v)),
                    ),
                })
            }
        }
    };
    // What both precisions have, over the scalar type `$t`.
    (@scalar $t:ty, $path:ident) => {
        /// The parameter-only subexpressions of m, f, SE and Sᵀ, computed once per
        /// parameter set by `Coefficients::new` and read by `dynamics` and `equations`.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Coefficients {
            k: [$t; NC],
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
            pub m: nalgebra::SMatrix<$t, NK, NK>,
            /// The force vector f(q, q̇r).
            pub f: nalgebra::SVector<$t, NK>,
            /// The input matrix SE(q).
            pub se: nalgebra::SMatrix<$t, NK, NU>,
            /// The velocity map Sᵀ(q).
            pub s_t: nalgebra::SMatrix<$t, NQ, NK>,
        }

        /// m(q) (26), f(q, q̇r) (28) and SE(q) (30) from one pass (`equations`).
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Equations {
            /// The reduced mass matrix m(q).
            pub m: nalgebra::SMatrix<$t, NK, NK>,
            /// The force vector f(q, q̇r).
            pub f: nalgebra::SVector<$t, NK>,
            /// The input matrix SE(q).
            pub se: nalgebra::SMatrix<$t, NK, NU>,
        }

        /// A configuration q at one parameter set, with the sines and cosines of its
        /// coordinates computed once (`Configuration::new`, or [`Evaluator::at`]): its
        /// methods `mass_matrix`, `forces`, `input_matrix` and `velocity_map` each
        /// evaluate one output of [`dynamics`] — the same operations, the same bits —
        /// sharing those sines and cosines and the parameter-only [`Coefficients`].
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Configuration<'a> {
            q: &'a nalgebra::SVector<$t, NQ>,
            coefficients: &'a Coefficients,
            sin: [$t; NT],
            cos: [$t; NT],
        }

        /// The model at one parameter set, the fast path of every call in a loop: the
        /// parameters and their [`Coefficients`], computed once by `Evaluator::new`.
        /// `at(q)` gives m, f, SE and Sᵀ one at a time from one set of sines and cosines;
        /// `equations`, `dynamics`, `state_derivative` and `linearize` are the free
        /// functions of the same names without recomputing the coefficients.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Evaluator {
            params: Params,
            coefficients: Coefficients,
        }

        impl Evaluator {
            /// The evaluator of the parameters `p` (their coefficients computed here, once).
            #[inline]
            pub fn new(p: &Params) -> Self {
                Evaluator {
                    params: *p,
                    coefficients: Coefficients::new(p),
                }
            }

            /// The parameters it was built from.
            #[inline]
            pub fn params(&self) -> &Params {
                &self.params
            }

            /// Their parameter-only coefficients.
            #[inline]
            pub fn coefficients(&self) -> &Coefficients {
                &self.coefficients
            }

            /// The configuration `q`: its sines and cosines computed once, for
            /// `mass_matrix`, `forces`, `input_matrix` and `velocity_map`.
            #[inline]
            pub fn at<'a>(&'a self, q: &'a nalgebra::SVector<$t, NQ>) -> Configuration<'a> {
                Configuration::new(q, &self.coefficients)
            }

            /// m, f and SE in one pass ([`equations`]).
            #[inline]
            pub fn equations(
                &self,
                q: &nalgebra::SVector<$t, NQ>,
                qr_dot: &nalgebra::SVector<$t, NK>,
            ) -> Equations {
                equations(q, qr_dot, &self.coefficients)
            }

            /// m, f, SE and Sᵀ in one pass ([`dynamics`]).
            #[inline]
            pub fn dynamics(
                &self,
                q: &nalgebra::SVector<$t, NQ>,
                qr_dot: &nalgebra::SVector<$t, NK>,
            ) -> Dynamics {
                dynamics(q, qr_dot, &self.coefficients)
            }

            /// Forward dynamics ([`state_derivative_with`]).
            #[inline]
            pub fn state_derivative(
                &self,
                q: &nalgebra::SVector<$t, NQ>,
                qr_dot: &nalgebra::SVector<$t, NK>,
                u: &nalgebra::SVector<$t, NU>,
            ) -> Result<$crate::StateDerivative<NQ, NK, $t>, $crate::ModelError> {
                state_derivative_with(q, qr_dot, u, &self.coefficients)
            }

            /// The exact linearization ([`linearize`]).
            #[allow(clippy::type_complexity)]
            #[inline]
            pub fn linearize(
                &self,
                q: &nalgebra::SVector<$t, NQ>,
                qr_dot: &nalgebra::SVector<$t, NK>,
                u: &nalgebra::SVector<$t, NU>,
            ) -> Result<
                (
                    nalgebra::SMatrix<$t, NX, NX>,
                    nalgebra::SMatrix<$t, NX, NU>,
                ),
                $crate::ModelError,
            > {
                linearize_with(q, qr_dot, u, &self.params, &self.coefficients)
            }

            /// The exact linearization into `a` and `b` (every entry written; no copy of
            /// A out of a return value, which for a large model costs as much as a
            /// fifth of the call); on an error they hold partial values.
            #[inline]
            pub fn linearize_into(
                &self,
                q: &nalgebra::SVector<$t, NQ>,
                qr_dot: &nalgebra::SVector<$t, NK>,
                u: &nalgebra::SVector<$t, NU>,
                a: &mut nalgebra::SMatrix<$t, NX, NX>,
                b: &mut nalgebra::SMatrix<$t, NX, NU>,
            ) -> Result<(), $crate::ModelError> {
                linearize_into_with(q, qr_dot, u, (&self.params, &self.coefficients), a, b)
            }
        }

        /// The Cholesky factorisation m = L·Lᵀ of the mass matrix, unrolled over m's zero
        /// pattern (and its fill-in).
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct MassFactor {
            l: nalgebra::SMatrix<$t, NK, NK>,
            inv: nalgebra::SVector<$t, NK>,
        }

        /// Forward dynamics with precomputed coefficients: q̇ = Sᵀ q̇r (21) and q̈r from
        /// m q̈r = f + SE u (24), through `dynamics` and `MassFactor`, or through the
        /// articulated-body recursion `forward_dynamics` where the model has one and it
        /// is the cheaper. Allocation-free; an error only when m(q) is not positive
        /// definite.
        #[inline]
        pub fn state_derivative_with(
            q: &nalgebra::SVector<$t, NQ>,
            qr_dot: &nalgebra::SVector<$t, NK>,
            u: &nalgebra::SVector<$t, NU>,
            coefficients: &Coefficients,
        ) -> Result<$crate::StateDerivative<NQ, NK, $t>, $crate::ModelError> {
            let (q_dot, qr_ddot) =
                $crate::glue::model_glue!(@accelerations $path, q, qr_dot, u, coefficients);
            if !qr_ddot.iter().all(|v| v.is_finite()) {
                return Err($crate::ModelError::SingularMassMatrix);
            }
            Ok($crate::StateDerivative { q_dot, qr_ddot })
        }

        /// Forward dynamics: q̇ = Sᵀ q̇r (21) and q̈r from m q̈r = f + SE u (24).
        /// Allocation-free; an error only when m(q) is not positive definite.
        #[inline]
        pub fn state_derivative(
            q: &nalgebra::SVector<$t, NQ>,
            qr_dot: &nalgebra::SVector<$t, NK>,
            u: &nalgebra::SVector<$t, NU>,
            p: &Params,
        ) -> Result<$crate::StateDerivative<NQ, NK, $t>, $crate::ModelError> {
            state_derivative_with(q, qr_dot, u, &Coefficients::new(p))
        }

        /// The exact linearization of ẋ = [Sᵀ(q)q̇r, q̈r] at any state x = [q, q̇r] and
        /// input u: `(A, B)` with A = ∂ẋ/∂x = [[∂(Sᵀq̇r)/∂q, Sᵀ], [m⁻¹∂r/∂q, m⁻¹∂r/∂q̇r]]
        /// and B = ∂ẋ/∂u = [[0], [m⁻¹SE]], from `residual_jacobian` and
        /// `velocity_jacobian` at q̈r = m⁻¹(f + SE u), with one factorisation of m.
        /// Allocation-free; an error only when m(q) is not positive definite.
        #[allow(clippy::type_complexity)]
        #[inline]
        pub fn linearize(
            q: &nalgebra::SVector<$t, NQ>,
            qr_dot: &nalgebra::SVector<$t, NK>,
            u: &nalgebra::SVector<$t, NU>,
            p: &Params,
        ) -> Result<
            (
                nalgebra::SMatrix<$t, NX, NX>,
                nalgebra::SMatrix<$t, NX, NU>,
            ),
            $crate::ModelError,
        > {
            linearize_with(q, qr_dot, u, p, &Coefficients::new(p))
        }

        /// [`linearize`] with the coefficients of `p` precomputed: A and B written straight
        /// from the solved rows (`solved_rows`), without the blocks in between.
        #[allow(clippy::type_complexity)]
        #[inline]
        fn linearize_with(
            q: &nalgebra::SVector<$t, NQ>,
            qr_dot: &nalgebra::SVector<$t, NK>,
            u: &nalgebra::SVector<$t, NU>,
            p: &Params,
            coefficients: &Coefficients,
        ) -> Result<
            (
                nalgebra::SMatrix<$t, NX, NX>,
                nalgebra::SMatrix<$t, NX, NU>,
            ),
            $crate::ModelError,
        > {
            let mut a = nalgebra::SMatrix::<$t, NX, NX>::zeros();
            let mut b = nalgebra::SMatrix::<$t, NX, NU>::zeros();
            linearize_into_with(q, qr_dot, u, (p, coefficients), &mut a, &mut b)?;
            Ok((a, b))
        }

        /// [`linearize`] into `a` and `b`, every entry written (whatever they held before);
        /// on an error they hold partial values.
        #[inline]
        fn linearize_into_with(
            q: &nalgebra::SVector<$t, NQ>,
            qr_dot: &nalgebra::SVector<$t, NK>,
            u: &nalgebra::SVector<$t, NU>,
            (p, coefficients): (&Params, &Coefficients),
            a: &mut nalgebra::SMatrix<$t, NX, NX>,
            b: &mut nalgebra::SMatrix<$t, NX, NU>,
        ) -> Result<(), $crate::ModelError> {
            let mut rows = [[0.0; NJ]; NK];
            let (dqdot_dq, s_t, _) = solved_rows(q, qr_dot, u, p, coefficients, &mut rows)?;
            a.fixed_view_mut::<NQ, NQ>(0, 0).copy_from(&dqdot_dq);
            a.fixed_view_mut::<NQ, NK>(0, NQ).copy_from(&s_t);
            b.fixed_view_mut::<NQ, NU>(0, 0).fill(0.0);
            for (i, row) in rows.iter().enumerate() {
                let (x, u) = row.split_at(NX);
                for (k, v) in x.iter().enumerate() {
                    a[(NQ + i, k)] = *v;
                }
                for (k, v) in u.iter().enumerate() {
                    b[(NQ + i, k)] = *v;
                }
            }
            Ok(())
        }

        /// The number of right-hand sides m⁻¹ is applied to: the columns of ∂r/∂q,
        /// ∂r/∂q̇r and SE.
        const NJ: usize = NQ + NK + NU;

        /// The rows of [∂q̈r/∂q, ∂q̈r/∂q̇r, ∂q̈r/∂u] = m⁻¹[∂r/∂q, ∂r/∂q̇r, SE] into `rows`
        /// (row i of the three blocks side by side; zero on entry), from `dynamics`, one
        /// `MassFactor` and `residual_jacobian_rows` at q̈r = m⁻¹(f + SE u) (24), with m⁻¹
        /// applied to all the right-hand sides at once (`MassFactor::solve_rows`);
        /// returns ∂(Sᵀq̇r)/∂q (`velocity_jacobian`), Sᵀ and q̈r, the rest of A and ẋ. An
        /// error when m(q) is not positive definite or a value is not finite.
        #[allow(clippy::type_complexity)]
        #[inline]
        fn solved_rows(
            q: &nalgebra::SVector<$t, NQ>,
            qr_dot: &nalgebra::SVector<$t, NK>,
            u: &nalgebra::SVector<$t, NU>,
            p: &Params,
            coefficients: &Coefficients,
            rows: &mut [[$t; NJ]; NK],
        ) -> Result<
            (
                nalgebra::SMatrix<$t, NQ, NQ>,
                nalgebra::SMatrix<$t, NQ, NK>,
                nalgebra::SVector<$t, NK>,
            ),
            $crate::ModelError,
        > {
            let d = dynamics(q, qr_dot, coefficients);
            let m = MassFactor::new(&d.m)?;
            let qr_ddot = m.solve(&(d.f + d.se * u));
            residual_jacobian_rows(q, qr_dot, &qr_ddot, u, p, rows);
            for (i, row) in rows.iter_mut().enumerate() {
                for (v, se) in row[NX..].iter_mut().zip(d.se.row(i).iter()) {
                    *v = *se;
                }
            }
            m.solve_rows(rows);
            let finite = |s: &[$t]| s.iter().all(|v| v.is_finite());
            if !(rows.iter().all(|r| finite(r))
                && finite(d.s_t.as_slice())
                && finite(qr_ddot.as_slice()))
            {
                return Err($crate::ModelError::SingularMassMatrix);
            }
            let dqdot_dq = velocity_jacobian(q, qr_dot, p);
            if !dqdot_dq.iter().all(|v| v.is_finite()) {
                return Err($crate::ModelError::SingularMassMatrix);
            }
            Ok((dqdot_dq, d.s_t, qr_ddot))
        }

        /// The blocks of the exact linearization (`crate::LinearizationBlocks`) from
        /// `solved_rows`; an error when m(q) is not positive
        /// definite or a block is not finite.
        #[inline]
        fn linearization_with(
            q: &nalgebra::SVector<$t, NQ>,
            qr_dot: &nalgebra::SVector<$t, NK>,
            u: &nalgebra::SVector<$t, NU>,
            p: &Params,
            coefficients: &Coefficients,
        ) -> Result<$crate::LinearizationBlocks<NQ, NK, NU, $t>, $crate::ModelError> {
            let mut rows = [[0.0; NJ]; NK];
            let (dqdot_dq, s_t, qr_ddot) = solved_rows(q, qr_dot, u, p, coefficients, &mut rows)?;
            Ok($crate::LinearizationBlocks {
                dqdot_dq,
                dqrddot_dq: nalgebra::SMatrix::from_fn(|i, k| rows[i][k]),
                dqrddot_dqr: nalgebra::SMatrix::from_fn(|i, k| rows[i][NQ + k]),
                dqrddot_du: nalgebra::SMatrix::from_fn(|i, k| rows[i][NX + k]),
                x_dot: $crate::StateDerivative {
                    q_dot: s_t * qr_dot,
                    qr_ddot,
                },
                s_t,
            })
        }

    };
    // q̇ = Sᵀq̇r and q̈r of m q̈r = f + SE u, in `state_derivative_with`: from `dynamics` and
    // the Cholesky factorisation of m (`MassFactor`)…
    (@accelerations cholesky, $q:ident, $qr_dot:ident, $u:ident, $coefficients:ident) => {{
        let d = dynamics($q, $qr_dot, $coefficients);
        let qr_ddot = MassFactor::new(&d.m)?.solve(&(d.f + d.se * $u));
        (d.s_t * $qr_dot, qr_ddot)
    }};
    // … or by the module's articulated-body recursion, where codegen found it has fewer
    // operations than m, f, SE and the factorisation; m(q) is positive definite exactly
    // when every pivot is positive.
    (@accelerations recursion, $q:ident, $qr_dot:ident, $u:ident, $coefficients:ident) => {{
        let d = forward_dynamics($q, $qr_dot, $u, $coefficients);
        if !d.pivots.iter().all(|v| *v > 0.0 && v.is_finite()) {
            return Err($crate::ModelError::SingularMassMatrix);
        }
        (d.s_t * $qr_dot, d.qr_ddot)
    }};
}

pub(crate) use model_glue;
