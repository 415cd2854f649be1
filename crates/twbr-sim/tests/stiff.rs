//! The implicit method sdirk4 on ODEs with known solutions (a stiff linear
//! system, Robertson's chemical kinetics), its order of accuracy, its faults,
//! and on the robot: agreement with dopri5, the Jacobian it is given, and far
//! fewer steps than dopri5 on a stiff trunk. Every expectation is computed
//! from runs or closed forms; nothing is a stored result but Robertson's
//! published reference values.

use nalgebra::DMatrix;
use twbr_model::DynModel;
use twbr_sim::integrate::{
    dopri5, fd_jacobian, sdirk4, FnSystem, Grid, OdeSystem, Stats, StopCause, Tolerances,
};
use twbr_sim::run::{simulate, Method, Settings};
use twbr_sim::scenario::{Scenario, ScenarioKind};
use twbr_sim::system::{ConstantTorque, RobotSystem};
use twbr_sim::trajectory::Trajectory;

fn tol(rtol: f64, atol: f64) -> Tolerances {
    Tolerances {
        rtol,
        atol,
        ..Tolerances::default()
    }
}

/// Rows of a run of `method` (sdirk4 or dopri5) on `sys`.
fn rows<S: OdeSystem<Error = String>>(
    implicit: bool,
    sys: &mut S,
    y0: &[f64],
    grid: Grid,
    tol: Tolerances,
) -> (Vec<Vec<f64>>, Stats) {
    let mut out = Vec::new();
    let observe = |k: usize, t: f64, y: &[f64]| {
        assert_eq!(k, out.len());
        assert_eq!(t, grid.time(k), "row {k} is not at k·dt");
        out.push(y.to_vec());
        Ok(())
    };
    let stats = if implicit {
        sdirk4::integrate(sys, y0, grid, tol, observe)
    } else {
        dopri5::integrate(sys, y0, grid, tol, observe)
    }
    .unwrap();
    (out, stats)
}

/// ẏ = A·y with eigenvalues −1 and −1e5 (eigenvectors [1, 1] and [1, −1]);
/// from [2, 0] the solution is e^(−t)·[1, 1] + e^(−1e5·t)·[1, −1].
fn stiff_linear() -> impl OdeSystem<Error = String> {
    let (l1, l2) = (1.0, 1e5);
    let (d, o) = (-(l1 + l2) / 2.0, (l2 - l1) / 2.0);
    FnSystem::new(2, move |_t, y: &[f64], dy: &mut [f64]| {
        dy[0] = d * y[0] + o * y[1];
        dy[1] = o * y[0] + d * y[1];
        Ok(())
    })
}

#[test]
fn stiff_linear_system_matches_the_exact_solution_with_far_fewer_steps() {
    let grid = Grid::until(0.0, 0.01, 10.0);
    let t = tol(1e-8, 1e-10);
    let (ys, implicit) = rows(true, &mut stiff_linear(), &[2.0, 0.0], grid, t);
    let (yd, explicit) = rows(false, &mut stiff_linear(), &[2.0, 0.0], grid, t);
    let mut worst: f64 = 0.0;
    for (k, (s, d)) in ys.iter().zip(&yd).enumerate() {
        let tk = grid.time(k);
        let (slow, fast) = ((-tk).exp(), (-1e5 * tk).exp());
        let exact = [slow + fast, slow - fast];
        for i in 0..2 {
            worst = worst.max((s[i] - exact[i]).abs());
            assert!((d[i] - exact[i]).abs() < 1e-7, "dopri5 at t = {tk}");
        }
    }
    assert!(worst < 1e-7, "sdirk4 max error {worst:e}");
    // dopri5 is held to h ≲ 3.3/1e5 by stability over the whole 10 s.
    assert!(
        implicit.accepted * 100 < explicit.accepted,
        "sdirk4 {implicit:?} vs dopri5 {explicit:?}"
    );
}

/// Robertson's kinetics (HW II §IV.1, (1.4)): stiff, with the linear
/// invariant y1 + y2 + y3 = 1, which every Runge–Kutta method keeps.
fn robertson() -> impl OdeSystem<Error = String> {
    FnSystem::new(3, |_t, y: &[f64], dy: &mut [f64]| {
        dy[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
        dy[2] = 3e7 * y[1] * y[1];
        dy[1] = -dy[0] - dy[2];
        Ok(())
    })
}

#[test]
fn robertson_reaches_the_reference_values_at_t_40() {
    let grid = Grid::until(0.0, 0.5, 40.0);
    let (ys, implicit) = rows(
        true,
        &mut robertson(),
        &[1.0, 0.0, 0.0],
        grid,
        tol(1e-8, 1e-12),
    );
    let end = ys.last().unwrap();
    // Reference solution at t = 40 (Hairer & Wanner; also SUNDIALS' cvRoberts).
    let reference = [0.715_827_068_7, 9.185_534_765e-6, 0.284_163_745_7];
    for i in 0..3 {
        let rel = (end[i] - reference[i]).abs() / reference[i];
        assert!(rel < 1e-5, "y{} = {} vs {}", i + 1, end[i], reference[i]);
    }
    for y in &ys {
        assert!((y.iter().sum::<f64>() - 1.0).abs() < 1e-10, "{y:?}");
    }
    let (_, explicit) = rows(
        false,
        &mut robertson(),
        &[1.0, 0.0, 0.0],
        grid,
        tol(1e-8, 1e-12),
    );
    assert!(
        implicit.accepted * 20 < explicit.accepted,
        "sdirk4 {implicit:?} vs dopri5 {explicit:?}"
    );
}

/// The harmonic oscillator with its exact Jacobian: a linear problem, so each
/// stage's Newton iteration is exact and the run is the Runge–Kutta method
/// itself. With a tolerance no step can fail and h_max fixing the step, the
/// end error must fall as h⁴.
struct Oscillator;

impl OdeSystem for Oscillator {
    type Error = String;
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
        dy[0] = y[1];
        dy[1] = -y[0];
        Ok(())
    }
    fn jacobian(
        &mut self,
        _t: f64,
        _y: &[f64],
        _dy: &[f64],
        jac: &mut DMatrix<f64>,
    ) -> Result<(), String> {
        jac.copy_from(&DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, 0.0]));
        Ok(())
    }
}

#[test]
fn order_of_accuracy_is_four() {
    let end_error = |h: f64| {
        let t = Tolerances {
            h_max: Some(h),
            ..tol(1e3, 1e3)
        };
        let grid = Grid::until(0.0, 1.0, 10.0);
        let (ys, _) = rows(true, &mut Oscillator, &[1.0, 0.0], grid, t);
        let end = ys.last().unwrap();
        ((end[0] - 10f64.cos()).powi(2) + (end[1] + 10f64.sin()).powi(2)).sqrt()
    };
    let errors: Vec<f64> = [0.2, 0.1, 0.05].iter().map(|&h| end_error(h)).collect();
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!((3.7..4.3).contains(&order), "order {order} from {errors:?}");
    }
}

/// ẏ = 1 while y ≤ 1, NaN beyond (with its exact Jacobian, 0), while the
/// solution y = t runs into y = 1: every stage that crosses 1 fails, the step
/// halves to nothing, and the run stops with the Newton fault at t ≈ 1 — not
/// a hang, not a panic.
struct Wall;

impl OdeSystem for Wall {
    type Error = String;
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
        dy[0] = if y[0] <= 1.0 { 1.0 } else { f64::NAN };
        Ok(())
    }
    fn jacobian(
        &mut self,
        _t: f64,
        _y: &[f64],
        _dy: &[f64],
        jac: &mut DMatrix<f64>,
    ) -> Result<(), String> {
        jac[(0, 0)] = 0.0;
        Ok(())
    }
}

#[test]
fn newton_failure_at_the_smallest_step_is_a_fault() {
    let err = sdirk4::integrate(
        &mut Wall,
        &[0.0],
        Grid::until(0.0, 0.1, 3.0),
        tol(1e-8, 1e-8),
        |_, _, _| Ok(()),
    )
    .unwrap_err();
    assert!(
        matches!(err.cause, StopCause::NewtonFailed { .. }),
        "{err:?}"
    );
    assert!((err.t - 1.0).abs() < 1e-6 && err.state[0] <= 1.0, "{err:?}");
    assert!(err.cause.to_string().contains("Newton"), "{}", err.cause);
}

// ---- the robot -------------------------------------------------------------

fn model() -> &'static dyn DynModel {
    twbr_model::model("flexible_twbr").expect("flexible_twbr is generated")
}

fn params(sets: &[(&str, f64)]) -> Vec<f64> {
    let info = model().info();
    let mut p = info.default_params();
    for (name, v) in sets {
        p[info.param_index(name).expect("known parameter")] = *v;
    }
    p
}

/// A stiff, light trunk: the waist spring's frequency is ~1e4 rad/s.
const STIFF: [(&str, f64); 6] = [
    ("k", 1e6),
    ("m_b2", 0.1),
    ("j_b2xx", 1e-4),
    ("j_b2yy", 1e-4),
    ("j_b2zz", 1e-4),
    ("c", 50.0),
];

fn run(sc: &Scenario, method: Method, t_end: f64, p: &[f64]) -> Trajectory {
    let input = ConstantTorque(sc.torque.clone());
    let settings = Settings {
        method,
        dt: 1e-3,
        t_end,
    };
    simulate(model(), p, sc, &input, &settings, &mut |_, _| {}).unwrap()
}

fn max_q_difference(a: &Trajectory, b: &Trajectory) -> f64 {
    assert_eq!(a.t, b.t);
    let nq = a.info.coordinates.len();
    a.states
        .iter()
        .zip(&b.states)
        .flat_map(|(x, y)| (0..nq).map(move |i| (x[i] - y[i]).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn agrees_with_dopri5_on_the_paper_robot() {
    let sc = Scenario::new(ScenarioKind::Fall, model().info()).unwrap();
    let p = model().info().default_params();
    let implicit = run(&sc, Method::Sdirk4(tol(1e-10, 1e-10)), 2.0, &p);
    let explicit = run(&sc, Method::Dopri5(tol(1e-12, 1e-12)), 2.0, &p);
    let d = max_q_difference(&implicit, &explicit);
    assert!(d < 1e-6, "max |Δq| = {d:e}");
    assert!(implicit.energy_drift() < 1.0);
}

#[test]
fn stiff_trunk_takes_far_fewer_steps_than_dopri5_and_agrees() {
    // Trunk and chassis start aligned, so the stiff spring starts relaxed.
    let mut sc = Scenario::new(ScenarioKind::Fall, model().info()).unwrap();
    sc.set_initial("theta_b1", 0.5).unwrap();
    let p = params(&STIFF);
    let implicit = run(&sc, Method::Sdirk4(tol(1e-8, 1e-8)), 1.0, &p);
    let explicit = run(&sc, Method::Dopri5(tol(1e-8, 1e-8)), 1.0, &p);
    let (si, se) = (implicit.stats, explicit.stats);
    assert!(
        si.accepted * 10 < se.accepted,
        "sdirk4 {si:?} vs dopri5 {se:?}"
    );
    assert!(
        si.evaluations * 5 < se.evaluations,
        "sdirk4 {si:?} vs dopri5 {se:?}"
    );
    let d = max_q_difference(&implicit, &explicit);
    assert!(d < 1e-5, "max |Δq| = {d:e}");
}

#[test]
fn locked_coordinates_work_with_the_implicit_method() {
    // Fig. 3: chassis and wheels held; the Jacobian is then differenced
    // through the reduced solve m_FF.
    let sc = Scenario::new(ScenarioKind::Flexibility, model().info()).unwrap();
    let p = params(&STIFF);
    let implicit = run(&sc, Method::Sdirk4(tol(1e-8, 1e-8)), 0.5, &p);
    let explicit = run(&sc, Method::Dopri5(tol(1e-8, 1e-8)), 0.5, &p);
    let d = max_q_difference(&implicit, &explicit);
    assert!(d < 1e-6, "max |Δq| = {d:e}");
    let nq = model().info().coordinates.len();
    for x in &implicit.states {
        for &i in &sc.locked {
            assert_eq!(x[nq + i], 0.0, "locked quasi-velocity {i} moved");
        }
    }
    let (si, se) = (implicit.stats, explicit.stats);
    assert!(
        si.accepted * 5 < se.accepted,
        "sdirk4 {si:?} vs dopri5 {se:?}"
    );
}

/// The robot's Jacobian (the model's `linearize`, plus B·∂u/∂x of a
/// state-dependent torque) against plain differences of its right-hand side.
#[test]
fn robot_jacobian_matches_differences_of_the_rhs() {
    let info = model().info();
    let p = info.default_params();
    let i_theta = info
        .coordinates
        .iter()
        .position(|s| s.name == "theta_b1")
        .unwrap();
    let nq = info.coordinates.len();
    // A PD law on the chassis pitch: u = −(40·θb1 + 3·θ̇b1)·[1, 1].
    let input = move |_t: f64, q: &[f64], qr_dot: &[f64], u: &mut [f64]| {
        let v = -(40.0 * q[i_theta] + 3.0 * qr_dot[2]);
        u.iter_mut().for_each(|x| *x = v);
    };
    let eq = model();
    let mut sys = RobotSystem::new(eq, &p, &input, &[]);
    let n = sys.dim();
    let y: Vec<f64> = (0..n).map(|i| 0.1 + 0.05 * i as f64).collect();
    let mut dy = vec![0.0; n];
    sys.rhs(0.0, &y, &mut dy).unwrap();
    let (mut jac, mut fd) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
    sys.jacobian(0.0, &y, &dy, &mut jac).unwrap();
    fd_jacobian(&mut sys, 0.0, &y, &dy, &mut fd).unwrap();
    let scale = fd.amax();
    let diff = (&jac - &fd).amax();
    assert!(diff <= 1e-6 * scale, "|J − J_fd| = {diff:e} of {scale:e}");
    // The torque's own term is there: columns θb1 and θ̇b1 differ from the
    // constant-torque Jacobian.
    let zero = ConstantTorque(vec![0.0; 2]);
    let mut sys0 = RobotSystem::new(eq, &p, &zero, &[]);
    let mut jac0 = DMatrix::zeros(n, n);
    sys0.rhs(0.0, &y, &mut dy).unwrap();
    sys0.jacobian(0.0, &y, &dy, &mut jac0).unwrap();
    assert!((jac.column(i_theta) - jac0.column(i_theta)).amax() > 1e-3 * scale);
    assert!((jac.column(nq + 2) - jac0.column(nq + 2)).amax() > 1e-6 * scale);
}
