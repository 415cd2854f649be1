//! The generated crate's public API as a dependent crate uses it: every item of a model
//! module named with its full type (so a changed signature fails to compile), for a model
//! with inputs (`flexible_twbr`) and one without (`double_pendulum`), and a few values:
//! `state_derivative` is `state_derivative_with` at `Coefficients::new`, `Model` and
//! `Erased` give the free functions' values (its `terms` the fused pass's,
//! `state_derivative_into` `state_derivative`'s), `dynamics` gives the separate functions'
//! values up to rounding, `MassFactor` solves with m.

use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use std::fmt::Debug;
use twbr_model::{
    double_pendulum, flexible_twbr, model, DynModel, Energy, Erased, ModelError, ModelInfo,
    StateDerivative, MODELS,
};

fn value_type<T: Debug + Clone + Copy + PartialEq>() {}
fn default_type<T: Default>() {}

/// Pins the type of every public item of a model module and returns nothing: this
/// function compiles only while the API is unchanged.
macro_rules! pin_api {
    ($m:ident) => {{
        use $m::{
            Coefficients, Configuration, Dynamics, Equations, Evaluator, MassFactor, Model, Params,
            NC, NK, NP, NQ, NT, NU, NX,
        };
        type Q = SVector<f64, NQ>;
        type Qr = SVector<f64, NK>;
        type U = SVector<f64, NU>;
        type Sd = Result<StateDerivative<NQ, NK>, ModelError>;
        type Lin = Result<(SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>), ModelError>;
        let _: fn(&Q, &Params) -> SMatrix<f64, NK, NK> = $m::mass_matrix;
        let _: fn(&Q, &Qr, &Params) -> SVector<f64, NK> = $m::forces;
        let _: fn(&Q, &Params) -> SMatrix<f64, NK, NU> = $m::input_matrix;
        let _: fn(&Q, &Params) -> SMatrix<f64, NQ, NK> = $m::velocity_map;
        let _: fn(&Q, &Qr, &Params) -> Energy = $m::energy;
        let _: fn(&Q, &Qr, &Qr, &U, &Params) -> (SMatrix<f64, NK, NQ>, SMatrix<f64, NK, NK>) =
            $m::residual_jacobian;
        let _: fn(&Q, &Qr, &Params) -> SMatrix<f64, NQ, NQ> = $m::velocity_jacobian;
        let _: fn(&Q, &Qr, &Coefficients) -> Dynamics = $m::dynamics;
        let _: fn(&Q, &Qr, &U, &Params) -> Sd = $m::state_derivative;
        let _: fn(&Q, &Qr, &U, &Coefficients) -> Sd = $m::state_derivative_with;
        let _: fn(&Q, &Qr, &U, &Params) -> Lin = $m::linearize;
        let _: fn(&SVector<f64, NP>) -> Params = Params::from_vector;
        let _: fn(&Params) -> SVector<f64, NP> = Params::to_vector;
        let _: fn(&Params) -> Evaluator = Evaluator::new;
        let _: fn(&Evaluator) -> &Params = Evaluator::params;
        let _: fn(&Evaluator) -> &Coefficients = Evaluator::coefficients;
        let _: for<'a> fn(&'a Evaluator, &'a Q) -> Configuration<'a> = Evaluator::at;
        let _: fn(&Evaluator, &Q, &Qr) -> Equations = Evaluator::equations;
        let _: fn(&Evaluator, &Q, &Qr) -> Dynamics = Evaluator::dynamics;
        let _: fn(&Evaluator, &Q, &Qr, &U) -> Sd = Evaluator::state_derivative;
        let _: fn(&Evaluator, &Q, &Qr, &U) -> Lin = Evaluator::linearize;
        let _: fn(&'static Q, &'static Coefficients) -> Configuration<'static> = Configuration::new;
        let _: fn(&Configuration<'static>) -> SMatrix<f64, NK, NK> =
            Configuration::<'static>::mass_matrix;
        let _: fn(&Configuration<'static>, &Qr) -> SVector<f64, NK> =
            Configuration::<'static>::forces;
        let _: fn(&Configuration<'static>) -> SMatrix<f64, NK, NU> =
            Configuration::<'static>::input_matrix;
        let _: fn(&Configuration<'static>) -> SMatrix<f64, NQ, NK> =
            Configuration::<'static>::velocity_map;
        let _: fn(&Q, &Qr, &Coefficients) -> Equations = $m::equations;
        let _: fn(&Params) -> Coefficients = Coefficients::new;
        let _: Coefficients = Coefficients::from(&Params::default());
        let _: fn(&SMatrix<f64, NK, NK>) -> Result<MassFactor, ModelError> = MassFactor::new;
        let _: fn(&MassFactor, &SMatrix<f64, NK, 3>) -> SMatrix<f64, NK, 3> =
            MassFactor::solve::<3>;
        let d: Dynamics = $m::dynamics(
            &Q::zeros(),
            &Qr::zeros(),
            &Coefficients::new(&Params::default()),
        );
        let _: (
            SMatrix<f64, NK, NK>,
            SVector<f64, NK>,
            SMatrix<f64, NK, NU>,
            SMatrix<f64, NQ, NK>,
        ) = (d.m, d.f, d.se, d.s_t);
        let _: &'static ModelInfo = <Model as twbr_model::Model<NQ, NK, NU, NP>>::INFO;
        let _: &'static ModelInfo = &$m::INFO;
        let _: &'static [(&'static str, &'static str)] = $m::DERIVED_LATEX;
        let _: &'static [&'static str] = $m::NOTES;
        let _: [usize; 8] = [NQ, NK, NU, NP, NX, NC, NT, NX - NQ - NK];
        value_type::<Params>();
        value_type::<Evaluator>();
        value_type::<Configuration<'static>>();
        value_type::<Equations>();
        value_type::<Coefficients>();
        value_type::<Dynamics>();
        value_type::<MassFactor>();
        default_type::<Params>();
        default_type::<Model>();
        let _: Model = Model;
        let _: &dyn DynModel = &Erased::<Model, NQ, NK, NU, NP>::NEW;
    }};
}

#[test]
fn the_api_of_a_model_module_is_unchanged() {
    pin_api!(flexible_twbr);
    pin_api!(double_pendulum);
    let _: &'static [&'static dyn DynModel] = MODELS;
    let _: fn(&str) -> Option<&'static dyn DynModel> = model;
    // Public fields, by name.
    let p = flexible_twbr::Params {
        m_b1: 3.0,
        ..flexible_twbr::Params::default()
    };
    let _: [f64; 3] = [p.m_b1, p.r_w, p.f_roll];
    let p = double_pendulum::Params {
        l_2: 0.5,
        ..double_pendulum::Params::default()
    };
    let _: [f64; 3] = [p.m_1, p.l_2, p.g];
}

#[test]
fn a_tree_model_that_uses_the_recursion_has_forward_dynamics() {
    use twbr_model::segmented_twbr_n16::{forward_dynamics, Coefficients, Forward, NK, NQ, NU};
    type Q = SVector<f64, NQ>;
    let _: fn(&Q, &SVector<f64, NK>, &SVector<f64, NU>, &Coefficients) -> Forward =
        forward_dynamics;
    value_type::<Forward>();
    let f = Forward {
        s_t: SMatrix::<f64, NQ, NK>::zeros(),
        qr_ddot: SVector::<f64, NK>::zeros(),
        pivots: SVector::<f64, NK>::zeros(),
    };
    let _: [f64; 3] = [f.s_t[(0, 0)], f.qr_ddot[0], f.pivots[0]];
}

#[test]
fn sizes_match_info() {
    use twbr_model::{double_pendulum as dp, flexible_twbr as ft};
    assert_eq!(ft::INFO.sizes(), (ft::NQ, ft::NK, ft::NU, ft::NP));
    assert_eq!((ft::NQ, ft::NK, ft::NU, ft::NP, ft::NX), (7, 4, 2, 20, 11));
    assert_eq!(dp::INFO.sizes(), (dp::NQ, dp::NK, dp::NU, dp::NP));
    assert_eq!((dp::NQ, dp::NK, dp::NU, dp::NP, dp::NX), (2, 2, 0, 6, 4));
    assert_eq!(
        model("double_pendulum").unwrap().info().name,
        "double_pendulum"
    );
    assert!(MODELS.iter().any(|m| m.info().name == "flexible_twbr"));
}

/// `a` equals `b` to `tol` relative to the largest entry (and 1).
fn close_to(a: &[f64], b: &[f64], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let scale = a.iter().chain(b).fold(1.0f64, |s, v| s.max(v.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!((x - y).abs() <= tol * scale, "{what}[{i}]: {x} vs {y}");
    }
}

fn close(a: &[f64], b: &[f64], what: &str) {
    close_to(a, b, 1e-12, what);
}

/// The value checks of one model at one state: (q, q̇r, u) as slices.
macro_rules! check_values {
    ($m:ident, $q:expr, $qr:expr, $u:expr) => {{
        use $m::{Coefficients, MassFactor, Model, Params, NK, NP, NQ, NU};
        let q = SVector::<f64, NQ>::from_column_slice($q);
        let qr = SVector::<f64, NK>::from_column_slice($qr);
        let u = SVector::<f64, NU>::from_column_slice($u);
        let p = Params::default();
        let pv: SVector<f64, NP> = p.to_vector();
        assert_eq!(Params::from_vector(&pv), p);
        assert_eq!(Coefficients::from(&p), Coefficients::new(&p));

        // state_derivative = state_derivative_with at Coefficients::new, bit for bit.
        let sd = $m::state_derivative(&q, &qr, &u, &p).unwrap();
        let sd_with = $m::state_derivative_with(&q, &qr, &u, &Coefficients::new(&p)).unwrap();
        assert_eq!(sd, sd_with);

        // Model (statically sized) and Erased (type-erased) give the free functions' values.
        use twbr_model::Model as _;
        assert_eq!(Model::mass_matrix(&q, &pv), $m::mass_matrix(&q, &p));
        assert_eq!(Model::forces(&q, &qr, &pv), $m::forces(&q, &qr, &p));
        assert_eq!(Model::input_matrix(&q, &pv), $m::input_matrix(&q, &p));
        assert_eq!(Model::velocity_map(&q, &pv), $m::velocity_map(&q, &p));
        assert_eq!(Model::energy(&q, &qr, &pv), $m::energy(&q, &qr, &p));
        assert_eq!(Model::state_derivative(&q, &qr, &u, &pv).unwrap(), sd);
        let erased: &dyn DynModel = &Erased::<Model, NQ, NK, NU, NP>::NEW;
        let (qs, qrs, us, ps) = (q.as_slice(), qr.as_slice(), u.as_slice(), pv.as_slice());
        let dm = |m: DMatrix<f64>| m.as_slice().to_vec();
        assert_eq!(
            dm(erased.mass_matrix(qs, ps).unwrap()),
            $m::mass_matrix(&q, &p).as_slice()
        );
        let f: DVector<f64> = erased.forces(qs, qrs, ps).unwrap();
        assert_eq!(f.as_slice(), $m::forces(&q, &qr, &p).as_slice());
        assert_eq!(
            dm(erased.input_matrix(qs, ps).unwrap()),
            $m::input_matrix(&q, &p).as_slice()
        );
        assert_eq!(
            dm(erased.velocity_map(qs, ps).unwrap()),
            $m::velocity_map(&q, &p).as_slice()
        );
        assert_eq!(erased.energy(qs, qrs, ps).unwrap(), $m::energy(&q, &qr, &p));
        let (q_dot, qr_ddot) = erased.state_derivative(qs, qrs, us, ps).unwrap();
        assert_eq!(q_dot.as_slice(), sd.q_dot.as_slice());
        assert_eq!(qr_ddot.as_slice(), sd.qr_ddot.as_slice());
        let registered = model(stringify!($m)).unwrap();
        assert_eq!(
            registered.state_derivative(qs, qrs, us, ps).unwrap().1,
            qr_ddot
        );
        // Allocation-free into a slice: the same bits; a slice of the wrong length is
        // refused before anything is written.
        let mut x_dot = vec![f64::NAN; NQ + NK];
        erased
            .state_derivative_into(qs, qrs, us, ps, &mut x_dot)
            .unwrap();
        assert_eq!(&x_dot[..NQ], q_dot.as_slice());
        assert_eq!(&x_dot[NQ..], qr_ddot.as_slice());
        let mut short = vec![7.0; NQ + NK - 1];
        assert_eq!(
            erased.state_derivative_into(qs, qrs, us, ps, &mut short),
            Err(ModelError::WrongLength {
                what: "x_dot",
                expected: NQ + NK,
                got: NQ + NK - 1
            })
        );
        assert!(short.iter().all(|v| *v == 7.0));
        // `terms` is the fused pass: `dynamics`' bits.
        let t = erased.terms(qs, qrs, ps).unwrap();
        let fused = $m::dynamics(&q, &qr, &Coefficients::new(&p));
        assert_eq!(t.m.as_slice(), fused.m.as_slice());
        assert_eq!(t.f.as_slice(), fused.f.as_slice());
        assert_eq!(t.se.as_slice(), fused.se.as_slice());
        assert_eq!(t.st.as_slice(), fused.s_t.as_slice());

        // The fused pass gives the separate functions' values up to rounding.
        let d = $m::dynamics(&q, &qr, &Coefficients::new(&p));
        let m = $m::mass_matrix(&q, &p);
        close(d.m.as_slice(), m.as_slice(), "m");
        close(d.f.as_slice(), $m::forces(&q, &qr, &p).as_slice(), "f");
        close(d.se.as_slice(), $m::input_matrix(&q, &p).as_slice(), "se");
        close(d.s_t.as_slice(), $m::velocity_map(&q, &p).as_slice(), "s_t");

        // MassFactor solves m·X = B; linearize's blocks hold Sᵀ and ẋ's Jacobian sizes.
        let b = SMatrix::<f64, NK, 2>::from_fn(|i, j| (i + 2 * j) as f64 - 1.5);
        let x = MassFactor::new(&m).unwrap().solve(&b);
        close((m * x).as_slice(), b.as_slice(), "m·solve(b)");
        let (a, bm) = $m::linearize(&q, &qr, &u, &p).unwrap();
        let st = a.fixed_view::<NQ, NK>(0, NQ).into_owned();
        assert_eq!(st, d.s_t);
        let lin = erased.linearize(qs, qrs, us, ps).unwrap();
        close_to(a.as_slice(), lin.a.as_slice(), 1e-10, "A");
        close_to(bm.as_slice(), lin.b.as_slice(), 1e-10, "B");
        // Row-major into slices, and prepared once for many states: the same bits as the
        // heap matrices and as the unprepared calls; a wrong length is refused.
        let (nx, nu) = (NQ + NK, NU);
        let row_major = |m: &DMatrix<f64>| {
            (0..m.nrows())
                .flat_map(|i| (0..m.ncols()).map(move |j| (i, j)))
                .map(|(i, j)| m[(i, j)])
                .collect::<Vec<f64>>()
        };
        let (mut ra, mut rb) = (vec![f64::NAN; nx * nx], vec![f64::NAN; nx * nu]);
        erased
            .linearize_into(qs, qrs, us, ps, &mut ra, &mut rb)
            .unwrap();
        assert_eq!(ra, row_major(&lin.a));
        assert_eq!(rb, row_major(&lin.b));
        let prepared = erased.prepare(ps).unwrap();
        let (mut pa, mut pb) = (vec![f64::NAN; nx * nx], vec![f64::NAN; nx * nu]);
        prepared
            .linearize_into(qs, qrs, us, &mut pa, &mut pb)
            .unwrap();
        assert_eq!((pa, pb), (ra.clone(), rb.clone()));
        let mut px = vec![f64::NAN; nx];
        prepared
            .state_derivative_into(qs, qrs, us, &mut px)
            .unwrap();
        assert_eq!(px, x_dot);
        assert!(erased.prepare(&ps[1..]).is_err());
        let mut short_a = vec![0.0; nx * nx - 1];
        assert!(prepared
            .linearize_into(qs, qrs, us, &mut short_a, &mut rb)
            .is_err());
        // The default of a source without prepared code (the single-precision model):
        // its own slice functions at the kept parameters.
        let single = registered.single_precision().unwrap();
        let mut sx = vec![f64::NAN; nx];
        let mut dx = vec![f64::NAN; nx];
        single
            .prepare(ps)
            .unwrap()
            .state_derivative_into(qs, qrs, us, &mut sx)
            .unwrap();
        single
            .state_derivative_into(qs, qrs, us, ps, &mut dx)
            .unwrap();
        assert_eq!(sx, dx);
        assert_eq!(
            MassFactor::new(&SMatrix::<f64, NK, NK>::zeros()),
            Err(ModelError::SingularMassMatrix)
        );
    }};
}

#[test]
fn the_free_functions_agree_with_model_and_erased() {
    check_values!(
        flexible_twbr,
        &[0.1, -0.2, 0.3, 0.05, -0.15, 0.7, -0.4],
        &[0.5, -0.3, 0.2, 0.1],
        &[0.4, -0.6]
    );
    check_values!(double_pendulum, &[0.3, -0.8], &[1.1, -0.4], &[]);
}
