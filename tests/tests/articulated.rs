//! The articulated-body recursion of the tree models (derive's `articulated.py`), through
//! the generated crate: where `state_derivative` uses it (segmented_twbr_n16, and n32 with
//! the feature `segments-32`), its q̈r solves Routh's m q̈r = f + SE u to rounding at
//! random states and parameters, in f64 and in f32; its pivots are positive exactly when
//! m is positive definite; and `state_derivative` is that recursion.

mod common;

use nalgebra::SVector;
use twbr_model::segmented_twbr_n16;
#[cfg(feature = "segments-32")]
use twbr_model::segmented_twbr_n32;

/// |m q̈r − (f + SE u)| over the size of its terms, |m| |q̈r| + |f + SE u| (a backward error
/// that does not grow with m's condition number).
fn backward_error<const K: usize>(
    m: &nalgebra::SMatrix<f64, K, K>,
    qr_ddot: &SVector<f64, K>,
    rhs: &SVector<f64, K>,
) -> f64 {
    let r = m * qr_ddot - rhs;
    r.amax() / (m.amax() * qr_ddot.amax() + rhs.amax())
}

macro_rules! recursion_tests {
    ($m:ident, $double:ident, $single:ident, $pivots:ident) => {
        #[test]
        fn $double() {
            use $m::*;
            let mut rng = common::Rng::new(11);
            let (mut worst, mut worst_state) = (0.0f64, 0.0f64);
            for _ in 0..200 {
                let p = Params::from_vector(&SVector::from_column_slice(&rng.params(&INFO)));
                let q = SVector::<f64, NQ>::from_column_slice(&rng.vec(NQ, -1.0, 1.0));
                let qr = SVector::<f64, NK>::from_column_slice(&rng.vec(NK, -1.0, 1.0));
                let u = SVector::<f64, NU>::from_column_slice(&rng.vec(NU, -5.0, 5.0));
                let c = Coefficients::new(&p);
                let fd = forward_dynamics(&q, &qr, &u, &c);
                let d = dynamics(&q, &qr, &c);
                assert!(fd.pivots.iter().all(|v| *v > 0.0), "pivots {:?}", fd.pivots);
                assert_eq!(fd.s_t, d.s_t, "Sᵀ is the fused pass's");
                let rhs = d.f + d.se * u;
                worst = worst.max(backward_error(&d.m, &fd.qr_ddot, &rhs));
                // state_derivative is the recursion (the same bits), and q̇ = Sᵀq̇r.
                let sd = state_derivative(&q, &qr, &u, &p).unwrap();
                assert_eq!(sd.qr_ddot, fd.qr_ddot);
                assert_eq!(sd.q_dot, d.s_t * qr);
                // The Cholesky solve of the same equations agrees, to m's conditioning.
                let lagrange = MassFactor::new(&d.m).unwrap().solve(&rhs);
                worst_state = worst_state.max(backward_error(&d.m, &lagrange, &rhs));
            }
            assert!(worst < 1e-13, "recursion's backward error {worst:e}");
            assert!(
                worst_state < 1e-13,
                "Cholesky's backward error {worst_state:e}"
            );
        }

        #[test]
        fn $single() {
            use $m::*;
            let mut rng = common::Rng::new(12);
            let mut worst = 0.0f64;
            for _ in 0..100 {
                let p64 = Params::from_vector(&SVector::from_column_slice(&rng.params(&INFO)));
                let q = SVector::<f64, NQ>::from_column_slice(&rng.vec(NQ, -1.0, 1.0));
                let qr = SVector::<f64, NK>::from_column_slice(&rng.vec(NK, -1.0, 1.0));
                let u = SVector::<f64, NU>::from_column_slice(&rng.vec(NU, -5.0, 5.0));
                let p32 = single::Params::from_vector(&p64.to_vector().cast::<f32>());
                let fd = single::forward_dynamics(
                    &q.cast(),
                    &qr.cast(),
                    &u.cast(),
                    &single::Coefficients::new(&p32),
                );
                // Judged on the f64 equations at the f32-rounded inputs.
                let p = Params::from_vector(&p32.to_vector().cast::<f64>());
                let (q, qr, u) = (
                    q.cast::<f32>().cast(),
                    qr.cast::<f32>().cast(),
                    u.cast::<f32>().cast(),
                );
                let d = dynamics(&q, &qr, &Coefficients::new(&p));
                let rhs = d.f + d.se * u;
                worst = worst.max(backward_error(&d.m, &fd.qr_ddot.cast(), &rhs));
            }
            assert!(worst < 1e-4, "f32 recursion's backward error {worst:e}");
        }

        #[test]
        fn $pivots() {
            use $m::*;
            // The top segment's mass and pitch inertia negative: m's diagonal entry of its
            // pitch rate is negative, m is not positive definite, and both ways say so.
            let top = INFO.coordinates[NQ - 3].name.trim_start_matches("theta_");
            let mut v = Params::default().to_vector();
            for name in [format!("m_{top}"), format!("j_{top}yy")] {
                let i = INFO.parameters.iter().position(|x| x.name == name).unwrap();
                v[i] = -v[i];
            }
            let p = Params::from_vector(&v);
            let q = SVector::<f64, NQ>::zeros();
            let (qr, u) = (SVector::<f64, NK>::zeros(), SVector::<f64, NU>::zeros());
            let c = Coefficients::new(&p);
            assert!(forward_dynamics(&q, &qr, &u, &c)
                .pivots
                .iter()
                .any(|v| *v <= 0.0));
            assert!(MassFactor::new(&dynamics(&q, &qr, &c).m).is_err());
            assert_eq!(
                state_derivative(&q, &qr, &u, &p),
                Err(twbr_model::ModelError::SingularMassMatrix)
            );
        }
    };
}

recursion_tests!(
    segmented_twbr_n16,
    n16_recursion_solves_rouths_equations,
    n16_single_precision_recursion_solves_them_too,
    n16_pivots_see_an_indefinite_mass_matrix
);

#[cfg(feature = "segments-32")]
recursion_tests!(
    segmented_twbr_n32,
    n32_recursion_solves_rouths_equations,
    n32_single_precision_recursion_solves_them_too,
    n32_pivots_see_an_indefinite_mass_matrix
);
