//! The exact linearization (generated Jacobians) against central finite differences of the
//! generated state derivative, on every model, at random states, inputs and parameters;
//! the statically sized `linearize` against the type-erased one and against the separate
//! functions solved with nalgebra's Cholesky (the unrolled and the looped `solve_rows`);
//! a model without inputs;
//! the exact parameter Jacobian ∂r/∂p against central differences of the residual.

mod common;

use nalgebra::{DMatrix, SMatrix, SVector};
use twbr_model::{
    double_pendulum, flexible_twbr, linearize_fd, parameter_jacobian_fd, rigid_twbr,
    segmented_twbr_n16, DynModel, Energy, Erased, Model, ModelError, StateDerivative, MODELS,
};

/// Largest error of `exact` against `fd`, each column judged relative to its conditioning:
/// central differences with step h ≈ ε^(1/3)·max(1, |x_j|) are accurate to about
/// ε^(2/3)·(the size of ẋ and of that column), so the error of column j is divided by
/// max(‖column j‖∞, ‖ẋ‖∞, 1). Returns (error, row, column).
fn column_error(exact: &DMatrix<f64>, fd: &DMatrix<f64>, x_dot_scale: f64) -> (f64, usize, usize) {
    let mut worst = (0.0, 0, 0);
    for j in 0..exact.ncols() {
        let scale = fd
            .column(j)
            .amax()
            .max(exact.column(j).amax())
            .max(x_dot_scale)
            .max(1.0);
        for i in 0..exact.nrows() {
            let e = (exact[(i, j)] - fd[(i, j)]).abs() / scale;
            if e > worst.0 {
                worst = (e, i, j);
            }
        }
    }
    worst
}

fn check_against_fd(model: &dyn DynModel, seed: u64, samples: usize) -> f64 {
    let info = model.info();
    let (nq, nk, nu, _) = info.sizes();
    let names: Vec<&str> = info
        .coordinates
        .iter()
        .chain(info.quasi_velocities)
        .map(|s| s.name)
        .collect();
    let mut rng = common::Rng::new(seed);
    let mut worst = 0.0f64;
    let mut ill_conditioned = 0usize;
    for s in 0..samples {
        let q = rng.vec(nq, -3.2, 3.2);
        let qr = rng.vec(nk, -3.0, 3.0);
        let u = rng.vec(nu, -5.0, 5.0);
        let p = rng.params(info);
        let exact = model.linearize(&q, &qr, &u, &p).unwrap();
        let fd = linearize_fd(model, &q, &qr, &u, &p).unwrap();
        assert_eq!(exact.a.shape(), (nq + nk, nq + nk));
        assert_eq!(exact.b.shape(), (nq + nk, nu));
        let scale = fd.x_dot.amax();
        // Near a coordinate singularity (the coin lying almost flat) m is ill-conditioned,
        // ẋ and A are huge and central differences lose their accuracy (truncation error
        // grows with the derivatives): such samples are counted, not compared.
        let eig = model.mass_matrix(&q, &p).unwrap().symmetric_eigenvalues();
        let cond = eig.amax() / eig.iter().fold(f64::INFINITY, |a, &b| a.min(b.abs()));
        if cond > 1e6 {
            ill_conditioned += 1;
            continue;
        }
        // The differences' error grows with the conditioning too.
        let tol = 1e-6 * (cond / 1e4).max(1.0);
        let diff = (&exact.x_dot - &fd.x_dot).amax();
        assert!(
            diff <= 1e-13 * cond.max(1.0) * scale.max(1.0),
            "{} sample {s}: ẋ differs by {diff:.3e} (cond m = {cond:.3e})",
            info.name
        );
        let (ea, i, j) = column_error(&exact.a, &fd.a, scale);
        assert!(
            ea < tol,
            "{} sample {s}: A[{i},{j}] (∂ẋ_{}/∂{}) = {} exact vs {} by differences (relative {ea:.1e})",
            info.name,
            names[i],
            names[j],
            exact.a[(i, j)],
            fd.a[(i, j)]
        );
        let (eb, i, j) = column_error(&exact.b, &fd.b, scale);
        assert!(
            eb < tol,
            "{} sample {s}: B[{i},{j}] = {} exact vs {} (relative {eb:.1e})",
            info.name,
            exact.b[(i, j)],
            fd.b[(i, j)]
        );
        worst = worst.max(ea).max(eb);
    }
    assert!(
        4 * ill_conditioned < samples,
        "{}: m ill-conditioned (cond > 1e6) at {ill_conditioned} of {samples} samples",
        info.name
    );
    if ill_conditioned > 0 {
        println!(
            "{}: {ill_conditioned} of {samples} samples skipped, m ill-conditioned (cond > 1e6)",
            info.name
        );
    }
    worst
}

#[test]
fn exact_linearization_matches_central_differences_on_every_model() {
    for (i, model) in MODELS.iter().enumerate() {
        let worst = check_against_fd(*model, 100 + i as u64, 200);
        println!(
            "{}: max column-relative |A, B exact − FD| = {worst:.2e}",
            model.info().name
        );
    }
}

/// ∂r/∂p of r = f + SE·u − m·q̈r: the generated tape against central differences of the
/// residual in each parameter, at random states, accelerations, inputs and parameters
/// (defaults scaled by 0.3…3), on every model; each column judged relative to its size
/// and the residual's. Returns the worst column-relative error.
fn check_parameter_jacobian(model: &dyn DynModel, seed: u64, samples: usize) -> f64 {
    let info = model.info();
    let (nq, nk, nu, np) = info.sizes();
    let mut rng = common::Rng::new(seed);
    let mut worst = 0.0f64;
    for s in 0..samples {
        let q = rng.vec(nq, -3.2, 3.2);
        let qr = rng.vec(nk, -3.0, 3.0);
        let qdd = rng.vec(nk, -10.0, 10.0);
        let u = rng.vec(nu, -5.0, 5.0);
        let p = rng.params(info);
        let exact = model.parameter_jacobian(&q, &qr, &qdd, &u, &p).unwrap();
        let fd = parameter_jacobian_fd(model, &q, &qr, &qdd, &u, &p).unwrap();
        assert_eq!(exact.shape(), (nk, np));
        let r = twbr_model::residual(model, &q, &qr, &qdd, &u, &p).unwrap();
        let (e, i, j) = column_error(&exact, &fd, r.amax());
        assert!(
            e < 1e-6,
            "{} sample {s}: ∂r{}/∂{} = {} exact vs {} by differences (relative {e:.1e})",
            info.name,
            i + 1,
            info.parameters[j].name,
            exact[(i, j)],
            fd[(i, j)]
        );
        worst = worst.max(e);
    }
    worst
}

#[test]
fn exact_parameter_jacobian_matches_central_differences_on_every_model() {
    for (i, model) in MODELS.iter().enumerate() {
        let worst = check_parameter_jacobian(*model, 300 + i as u64, 200);
        println!(
            "{}: max column-relative |∂r/∂p exact − FD| = {worst:.2e}",
            model.info().name
        );
    }
    let worst = check_parameter_jacobian(&Erased::<Unactuated, RQ, RK, 0, RP>::NEW, 7, 50);
    println!("rigid_twbr without inputs: ∂r/∂p max column-relative error {worst:.2e}");
}

/// A wrong entry of ∂r/∂p is caught by the same comparison.
#[test]
fn the_parameter_comparison_detects_a_wrong_entry() {
    let model = MODELS[1];
    let info = model.info();
    let (nq, nk, nu, _) = info.sizes();
    let mut rng = common::Rng::new(11);
    let (q, qr, qdd, u, p) = (
        rng.vec(nq, -1.0, 1.0),
        rng.vec(nk, -1.0, 1.0),
        rng.vec(nk, -1.0, 1.0),
        rng.vec(nu, -1.0, 1.0),
        info.default_params(),
    );
    let mut exact = model.parameter_jacobian(&q, &qr, &qdd, &u, &p).unwrap();
    let fd = parameter_jacobian_fd(model, &q, &qr, &qdd, &u, &p).unwrap();
    assert!(column_error(&exact, &fd, 1.0).0 < 1e-6);
    let j = exact.column(0).iamax();
    exact[(j, 0)] *= 1.001;
    assert!(column_error(&exact, &fd, 1.0).0 > 1e-6);
}

/// The exact Jacobians are not the differences: a wrong sign or a missing term in one
/// entry is caught (the comparison can fail).
#[test]
fn the_comparison_detects_a_wrong_entry() {
    let model = MODELS[0];
    let info = model.info();
    let (nq, nk, nu, _) = info.sizes();
    let mut rng = common::Rng::new(9);
    let (q, qr, u, p) = (
        rng.vec(nq, -1.0, 1.0),
        rng.vec(nk, -1.0, 1.0),
        rng.vec(nu, -1.0, 1.0),
        info.default_params(),
    );
    let mut exact = model.linearize(&q, &qr, &u, &p).unwrap();
    let fd = linearize_fd(model, &q, &qr, &u, &p).unwrap();
    let (i, j) = (nq, nq - 1);
    exact.a[(i, j)] += 1e-3 * exact.a.column(j).amax().max(1.0);
    assert!(column_error(&exact.a, &fd.a, fd.x_dot.amax()).0 > 1e-6);
}

macro_rules! static_equals_dynamic {
    ($name:ident, $m:ident) => {
        #[test]
        fn $name() {
            let info = &$m::INFO;
            let dynm = twbr_model::model(info.name).unwrap();
            let mut rng = common::Rng::new(5);
            for _ in 0..100 {
                let q = SVector::<f64, { $m::NQ }>::from_column_slice(&rng.vec($m::NQ, -3.0, 3.0));
                let qr = SVector::<f64, { $m::NK }>::from_column_slice(&rng.vec($m::NK, -3.0, 3.0));
                let u = SVector::<f64, { $m::NU }>::from_column_slice(&rng.vec($m::NU, -5.0, 5.0));
                let pv = rng.params(info);
                let p = $m::Params::from_vector(&SVector::from_column_slice(&pv));
                let (a, b) = $m::linearize(&q, &qr, &u, &p).unwrap();
                // In place, whatever the matrices held: the same bits.
                let mut into = (
                    SMatrix::<f64, { $m::NX }, { $m::NX }>::from_element(f64::NAN),
                    SMatrix::<f64, { $m::NX }, { $m::NU }>::from_element(f64::NAN),
                );
                $m::Evaluator::new(&p)
                    .linearize_into(&q, &qr, &u, &mut into.0, &mut into.1)
                    .unwrap();
                assert_eq!((into.0, into.1), (a, b), "{}: linearize_into", info.name);
                let l = dynm
                    .linearize(q.as_slice(), qr.as_slice(), u.as_slice(), &pv)
                    .unwrap();
                let tol = |m: &DMatrix<f64>| 1e-11 * m.amax().max(1.0);
                let da = DMatrix::from_column_slice($m::NX, $m::NX, a.as_slice());
                let db = DMatrix::from_column_slice($m::NX, $m::NU, b.as_slice());
                assert!((&da - &l.a).amax() <= tol(&l.a), "{}: A", info.name);
                assert!((&db - &l.b).amax() <= tol(&l.b), "{}: B", info.name);
                // The same from the separate functions, with nalgebra's Cholesky of m in
                // place of the generated `MassFactor` and its row-wise solve.
                let chol = $m::mass_matrix(&q, &p).cholesky().unwrap();
                let se = $m::input_matrix(&q, &p);
                let qr_ddot = chol.solve(&($m::forces(&q, &qr, &p) + se * u));
                let (dr_dq, dr_dqr) = $m::residual_jacobian(&q, &qr, &qr_ddot, &u, &p);
                let lower = a.fixed_view::<{ $m::NK }, { $m::NX }>($m::NQ, 0);
                let want_q = chol.solve(&dr_dq);
                let want_qr = chol.solve(&dr_dqr);
                let want_u = chol.solve(&se);
                let scale = |m: f64| 1e-10 * m.max(1.0);
                let got_q = lower.fixed_view::<{ $m::NK }, { $m::NQ }>(0, 0);
                let got_qr = lower.fixed_view::<{ $m::NK }, { $m::NK }>(0, $m::NQ);
                let got_u = b.fixed_view::<{ $m::NK }, { $m::NU }>($m::NQ, 0);
                assert!(
                    (got_q - &want_q).amax() <= scale(want_q.amax()),
                    "{}: ∂q̈r/∂q",
                    info.name
                );
                assert!(
                    (got_qr - &want_qr).amax() <= scale(want_qr.amax()),
                    "{}: ∂q̈r/∂q̇r",
                    info.name
                );
                assert!(
                    (got_u - &want_u).amax() <= scale(want_u.amax()),
                    "{}: ∂q̈r/∂u",
                    info.name
                );
                // The fused, unrolled state derivative agrees with the generic one.
                let d = $m::state_derivative(&q, &qr, &u, &p).unwrap();
                let g = twbr_model::state_derivative::<
                    $m::Model,
                    { $m::NQ },
                    { $m::NK },
                    { $m::NU },
                    { $m::NP },
                >(&q, &qr, &u, &p.to_vector())
                .unwrap();
                assert!((d.q_dot - g.q_dot).amax() <= 1e-14 * g.q_dot.amax().max(1.0));
                assert!(
                    (d.qr_ddot - g.qr_ddot).amax() <= 1e-11 * g.qr_ddot.amax().max(1.0),
                    "{}: q̈r {} vs {}",
                    info.name,
                    d.qr_ddot,
                    g.qr_ddot
                );
            }
        }
    };
}

static_equals_dynamic!(static_linearize_equals_dynamic_flexible, flexible_twbr);
static_equals_dynamic!(static_linearize_equals_dynamic_rigid, rigid_twbr);
// No inputs (NU = 0).
static_equals_dynamic!(
    static_linearize_equals_dynamic_double_pendulum,
    double_pendulum
);
// NK = 19: `MassFactor::solve_rows` as loops rather than unrolled.
static_equals_dynamic!(
    static_linearize_equals_dynamic_segmented_n16,
    segmented_twbr_n16
);

/// A model with no inputs (NU = 0): the rigid robot with its motors removed. The generic
/// exact linearization and the differences agree, and B has no columns.
struct Unactuated;

const RQ: usize = rigid_twbr::NQ;
const RK: usize = rigid_twbr::NK;
const RP: usize = rigid_twbr::NP;

impl Model<RQ, RK, 0, RP> for Unactuated {
    const INFO: &'static twbr_model::ModelInfo = &UNACTUATED;
    fn mass_matrix(q: &SVector<f64, RQ>, p: &SVector<f64, RP>) -> SMatrix<f64, RK, RK> {
        <rigid_twbr::Model as Model<RQ, RK, 2, RP>>::mass_matrix(q, p)
    }
    fn forces(
        q: &SVector<f64, RQ>,
        qr_dot: &SVector<f64, RK>,
        p: &SVector<f64, RP>,
    ) -> SVector<f64, RK> {
        <rigid_twbr::Model as Model<RQ, RK, 2, RP>>::forces(q, qr_dot, p)
    }
    fn input_matrix(_q: &SVector<f64, RQ>, _p: &SVector<f64, RP>) -> SMatrix<f64, RK, 0> {
        SMatrix::zeros()
    }
    fn velocity_map(q: &SVector<f64, RQ>, p: &SVector<f64, RP>) -> SMatrix<f64, RQ, RK> {
        <rigid_twbr::Model as Model<RQ, RK, 2, RP>>::velocity_map(q, p)
    }
    fn energy(q: &SVector<f64, RQ>, qr_dot: &SVector<f64, RK>, p: &SVector<f64, RP>) -> Energy {
        <rigid_twbr::Model as Model<RQ, RK, 2, RP>>::energy(q, qr_dot, p)
    }
    fn residual_jacobian(
        q: &SVector<f64, RQ>,
        qr_dot: &SVector<f64, RK>,
        qr_ddot: &SVector<f64, RK>,
        _u: &SVector<f64, 0>,
        p: &SVector<f64, RP>,
    ) -> (SMatrix<f64, RK, RQ>, SMatrix<f64, RK, RK>) {
        <rigid_twbr::Model as Model<RQ, RK, 2, RP>>::residual_jacobian(
            q,
            qr_dot,
            qr_ddot,
            &SVector::zeros(),
            p,
        )
    }
    fn velocity_jacobian(
        q: &SVector<f64, RQ>,
        qr_dot: &SVector<f64, RK>,
        p: &SVector<f64, RP>,
    ) -> SMatrix<f64, RQ, RQ> {
        <rigid_twbr::Model as Model<RQ, RK, 2, RP>>::velocity_jacobian(q, qr_dot, p)
    }
    fn parameter_jacobian(
        q: &SVector<f64, RQ>,
        qr_dot: &SVector<f64, RK>,
        qr_ddot: &SVector<f64, RK>,
        _u: &SVector<f64, 0>,
        p: &SVector<f64, RP>,
    ) -> SMatrix<f64, RK, RP> {
        <rigid_twbr::Model as Model<RQ, RK, 2, RP>>::parameter_jacobian(
            q,
            qr_dot,
            qr_ddot,
            &SVector::zeros(),
            p,
        )
    }
    fn state_derivative(
        q: &SVector<f64, RQ>,
        qr_dot: &SVector<f64, RK>,
        _u: &SVector<f64, 0>,
        p: &SVector<f64, RP>,
    ) -> Result<StateDerivative<RQ, RK>, ModelError> {
        <rigid_twbr::Model as Model<RQ, RK, 2, RP>>::state_derivative(
            q,
            qr_dot,
            &SVector::zeros(),
            p,
        )
    }
    twbr_model::unprepared!(RQ, RK, 0, RP);
}

static UNACTUATED: twbr_model::ModelInfo = twbr_model::ModelInfo {
    name: "rigid_twbr_unactuated",
    inputs: &[],
    ..rigid_twbr::INFO
};

#[test]
fn a_model_without_inputs_linearizes() {
    let model = Erased::<Unactuated, RQ, RK, 0, RP>::NEW;
    let worst = check_against_fd(&model, 3, 50);
    let l = model
        .linearize(
            &[0.0; RQ],
            &[0.1, 0.2, 0.3],
            &[],
            &UNACTUATED.default_params(),
        )
        .unwrap();
    assert_eq!(l.b.shape(), (RQ + RK, 0));
    println!("rigid_twbr without inputs: max column-relative error {worst:.2e}");
}
