//! The paper's three simulations (Section 4, Figs. 3–5) with the derived
//! model: the behaviour the paper describes, energy, agreement of the
//! integrators, determinism and faults. Every expectation is computed from
//! runs; nothing is a stored result.

use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;
use twbr_model::{DynModel, Energy, ModelError, ModelInfo};
use twbr_sim::integrate::dopri5::Tolerances;
use twbr_sim::run::{simulate, Method, Settings};
use twbr_sim::scenario::{Scenario, ScenarioKind};
use twbr_sim::system::{ConstantTorque, Input};
use twbr_sim::trajectory::Trajectory;
use twbr_sim::SimError;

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

fn dopri5(tol: f64) -> Method {
    Method::Dopri5(Tolerances {
        rtol: tol,
        atol: tol,
        ..Tolerances::default()
    })
}

/// Runs a scenario with its own torques and the derived equations.
fn run(kind: ScenarioKind, method: Method, dt: f64, t_end: Option<f64>, p: &[f64]) -> Trajectory {
    let sc = Scenario::new(kind, model().info()).unwrap();
    let input = ConstantTorque(sc.torque.clone());
    let settings = Settings {
        method,
        dt,
        t_end: t_end.unwrap_or(sc.t_end),
    };
    simulate(model(), p, &sc, &input, &settings, &mut |_, _| {}).unwrap()
}

fn col(t: &Trajectory, name: &str) -> Vec<f64> {
    t.column(name).unwrap_or_else(|| panic!("no column {name}"))
}

fn max_abs(v: impl Iterator<Item = f64>) -> f64 {
    v.map(f64::abs).fold(0.0, f64::max)
}

fn max_state_difference(a: &Trajectory, b: &Trajectory) -> f64 {
    assert_eq!(a.t, b.t, "the two runs must share the output grid");
    max_abs(
        a.states
            .iter()
            .zip(&b.states)
            .flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| p - q)),
    )
}

#[test]
fn csv_header_is_exactly_the_documented_one() {
    let t = run(
        ScenarioKind::Fall,
        Method::Rk4,
        1e-3,
        Some(0.01),
        &params(&[]),
    );
    let csv = twbr_sim::csv::render(&t);
    assert_eq!(
        csv.lines().next().unwrap(),
        "t,x,y,alpha,theta_b1,theta_b2,phi_l,phi_r,r0_dot,alpha_dot,theta_b1_dot,theta_b2_dot,energy"
    );
    // Rows at t = k·dt, k = 0..=10, read back exactly.
    let (_, rows) = twbr_sim::csv::parse(&csv).unwrap();
    assert_eq!(rows.len(), 11);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row[0], k as f64 * 1e-3);
        assert_eq!(row[1..12], t.states[k][..]);
        assert_eq!(row[12], t.energy[k]);
    }
}

#[test]
fn flexibility_trunk_oscillation_decays_while_the_chassis_stays_put() {
    let t = run(
        ScenarioKind::Flexibility,
        dopri5(1e-10),
        1e-3,
        None,
        &params(&[]),
    );
    // Chassis and wheels are held: every coordinate but θb2 keeps its initial
    // value bit for bit, and so do the locked rates.
    for name in [
        "x",
        "y",
        "alpha",
        "theta_b1",
        "phi_l",
        "phi_r",
        "r0_dot",
        "alpha_dot",
        "theta_b1_dot",
    ] {
        let c = col(&t, name);
        assert!(
            c.iter().all(|v| v.to_bits() == c[0].to_bits()),
            "{name} moved"
        );
    }
    // The trunk oscillates about upright: θb2 changes sign several times …
    let th = col(&t, "theta_b2");
    let crossings = th
        .windows(2)
        .filter(|w| w[0].signum() != w[1].signum())
        .count();
    assert!(crossings >= 4, "θb2 crossed 0 only {crossings} times");
    // … with decaying swings: each extreme is smaller than the one before …
    let extremes: Vec<f64> = th
        .windows(3)
        .filter(|w| (w[1] - w[0]) * (w[2] - w[1]) < 0.0)
        .map(|w| w[1].abs())
        .collect();
    assert!(extremes.len() >= 4, "{extremes:?}");
    assert!(
        extremes.windows(2).all(|e| e[1] < e[0]),
        "swings do not decay: {extremes:?}"
    );
    // … to nothing by the end.
    let th0 = th[0];
    assert!(
        th.last().unwrap().abs() < 1e-4 * th0,
        "θb2 at the end: {}",
        th.last().unwrap()
    );
}

#[test]
fn flexibility_energy_never_increases_with_damping() {
    for method in [Method::Rk4, dopri5(1e-12)] {
        let t = run(ScenarioKind::Flexibility, method, 1e-3, None, &params(&[]));
        let e = &t.energy;
        let worst = e
            .windows(2)
            .map(|w| (w[1] - w[0]) / e[0].abs())
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(
            worst <= 1e-12,
            "{}: energy rose by {worst:e} (relative) in one row",
            method.name()
        );
        // It does decrease: the damper takes the spring's energy.
        assert!(
            e.last().unwrap() < &(e[0] - 0.1),
            "{} → {}",
            e[0],
            e.last().unwrap()
        );
    }
}

#[test]
fn fall_energy_is_conserved_without_dissipation() {
    let p = params(&[("c", 0.0), ("f_roll", 0.0)]);
    let t = run(ScenarioKind::Fall, dopri5(1e-12), 1e-3, Some(10.0), &p);
    let drift = t.energy_drift();
    eprintln!("fall, c = 0, f_roll = 0, dopri5 rtol = atol = 1e-12, 10 s: energy drift {drift:e}");
    assert!(drift <= 1e-9, "relative energy drift {drift:e}");
    // The robot really moved: the energy is traded between T and U.
    let th = col(&t, "theta_b1");
    assert!(th.iter().cloned().fold(0.0, f64::max) > 3.0);
}

#[test]
fn fall_both_bodies_swing_about_pi_trunk_wider_and_alpha_stays_zero() {
    let t = run(ScenarioKind::Fall, dopri5(1e-10), 1e-3, None, &params(&[]));
    // α is exactly 0 (no torque about Z): bit for bit, and so are y and α̇.
    for name in ["alpha", "alpha_dot", "y"] {
        assert!(
            col(&t, name).iter().all(|v| v.to_bits() == 0),
            "{name} is not exactly +0"
        );
    }
    let (th1, th2) = (col(&t, "theta_b1"), col(&t, "theta_b2"));
    // After the first second (the fall), both swing about π: their means are
    // near π and both pass π many times.
    let late = |v: &[f64]| v[1000..].to_vec();
    let (l1, l2) = (late(&th1), late(&th2));
    for (name, v) in [("θb1", &l1), ("θb2", &l2)] {
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        assert!((mean - PI).abs() < 0.1, "{name} swings about {mean}, not π");
        let passes = v
            .windows(2)
            .filter(|w| (w[0] - PI) * (w[1] - PI) < 0.0)
            .count();
        assert!(passes >= 6, "{name} passed π {passes} times");
    }
    // θb2 swings wider than θb1 (the elastic waist), …
    let swing = |v: &[f64]| max_abs(v.iter().map(|x| x - PI));
    assert!(
        swing(&l2) > swing(&l1),
        "θb2 {} vs θb1 {}",
        swing(&l2),
        swing(&l1)
    );
    // … they move relative to each other, …
    let rel = max_abs(th1.iter().zip(&th2).map(|(a, b)| b - a).skip(1000));
    assert!(rel > 0.05, "relative swing {rel}");
    // … and the swings shrink (towards π, the minimum of the energy).
    let early = swing(&th1[1000..4000]);
    let end = swing(&th1[th1.len() - 2000..]);
    assert!(end < early, "θb1 swing {early} then {end}");
}

#[test]
fn yaw_angle_changes_monotonically_nonlinearly_at_first() {
    let t = run(ScenarioKind::Yaw, dopri5(1e-10), 1e-3, None, &params(&[]));
    let alpha = col(&t, "alpha");
    // τr > τl turns the robot clockwise: α decreases, strictly, all the time.
    assert!(
        alpha.windows(2).all(|w| w[1] < w[0]),
        "α is not strictly decreasing"
    );
    assert!(*alpha.last().unwrap() < -1.0);
    // Non-linear at first, while the body swings: the yaw rate changes by
    // more than half its size in the first two seconds, and the chassis tilts.
    let rate = col(&t, "alpha_dot");
    let first = &rate[..2000];
    let (lo, hi) = first
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(*v), h.max(*v))
        });
    assert!(
        hi - lo > 0.5 * max_abs(first.iter().copied()),
        "α̇ in [{lo}, {hi}]"
    );
    let tilt = max_abs(col(&t, "theta_b1")[..2000].iter().copied());
    assert!(tilt > 0.1, "the chassis tilts only {tilt} rad");
}

#[test]
fn rk4_and_dopri5_agree_and_rk4_converges_with_order_four() {
    let p = params(&[]);
    for kind in ScenarioKind::ALL {
        let reference = run(kind, dopri5(1e-12), 1e-3, Some(2.0), &p);
        let fine = run(kind, Method::Rk4, 1e-3, Some(2.0), &p);
        let err_fine = max_state_difference(&fine, &reference);
        assert!(
            err_fine < 1e-6,
            "{kind}: rk4 vs dopri5 differ by {err_fine:e}"
        );
        if kind == ScenarioKind::Flexibility {
            continue; // too accurate to see the order above round-off
        }
        // Halving the step divides the error by about 2⁴ = 16.
        let coarse = run(kind, Method::Rk4, 2e-3, Some(2.0), &p);
        let err_coarse = max_abs(
            coarse
                .states
                .iter()
                .enumerate()
                .flat_map(|(k, x)| x.iter().zip(&reference.states[2 * k]).map(|(a, b)| a - b)),
        );
        let ratio = err_coarse / err_fine;
        assert!((12.0..20.0).contains(&ratio), "{kind}: error ratio {ratio}");
    }
}

#[test]
fn same_run_twice_gives_identical_bytes() {
    let p = params(&[]);
    for kind in ScenarioKind::ALL {
        for method in [Method::Rk4, dopri5(1e-9)] {
            let render = || {
                let t = run(kind, method, 1e-3, Some(2.0), &p);
                let sc = Scenario::new(kind, model().info()).unwrap();
                twbr_sim::render_outputs(std::path::Path::new("d"), &sc, &[&t]).unwrap()
            };
            let (a, b) = (render(), render());
            assert_eq!(a.len(), 3);
            for ((pa, ba), (pb, bb)) in a.iter().zip(&b) {
                assert_eq!(pa, pb);
                assert!(ba == bb, "{} differs between two runs", pa.display());
            }
        }
    }
}

#[test]
fn a_closure_controller_is_called_with_time_and_state() {
    // The same constant torque as a closure gives the same trajectory bit for bit.
    let sc = Scenario::new(ScenarioKind::Yaw, model().info()).unwrap();
    let settings = Settings {
        method: Method::Rk4,
        dt: 1e-3,
        t_end: 1.0,
    };
    let p = params(&[]);
    let constant = ConstantTorque(vec![0.0, 1.0]);
    let closure = |_t: f64, _q: &[f64], _qr: &[f64], u: &mut [f64]| {
        u[0] = 0.0;
        u[1] = 1.0;
    };
    let a = simulate(model(), &p, &sc, &constant, &settings, &mut |_, _| {}).unwrap();
    let b = simulate(model(), &p, &sc, &closure, &settings, &mut |_, _| {}).unwrap();
    assert_eq!(a.states, b.states);
    // A state-feedback law changes the motion: damping the chassis pitch rate
    // through both wheels (u = K·θ̇b1) keeps the chassis nearer upright.
    let feedback = |_t: f64, _q: &[f64], qr: &[f64], u: &mut [f64]| {
        u[0] = 5.0 * qr[2];
        u[1] = 5.0 * qr[2] + 1.0;
    };
    let c = simulate(model(), &p, &sc, &feedback, &settings, &mut |_, _| {}).unwrap();
    assert_ne!(a.states, c.states);
}

#[test]
fn a_non_finite_initial_state_is_refused() {
    let mut sc = Scenario::new(ScenarioKind::Fall, model().info()).unwrap();
    let err = sc.set_initial("theta_b2", f64::NAN).unwrap_err();
    assert!(err.to_string().contains("theta_b2"), "{err}");
    // Set behind set_initial's back, it stops the run at t = 0 with the state.
    sc.q0[4] = f64::INFINITY;
    let input = ConstantTorque(sc.torque.clone());
    let settings = Settings {
        method: Method::Rk4,
        dt: 1e-3,
        t_end: 1.0,
    };
    let err = simulate(
        model(),
        &params(&[]),
        &sc,
        &input,
        &settings,
        &mut |_, _| {},
    )
    .unwrap_err();
    let msg = err.to_string();
    assert!(
        matches!(err, SimError::Fault { t, .. } if t == 0.0),
        "{msg}"
    );
    assert!(
        msg.contains("t = 0 s") && msg.contains("theta_b2=inf"),
        "{msg}"
    );
}

#[test]
fn a_non_finite_torque_stops_the_run_at_its_time() {
    let sc = Scenario::new(ScenarioKind::Yaw, model().info()).unwrap();
    let input = |t: f64, _q: &[f64], _qr: &[f64], u: &mut [f64]| {
        u[0] = 0.0;
        u[1] = if t >= 0.25 { f64::NAN } else { 1.0 };
    };
    let settings = Settings {
        method: Method::Rk4,
        dt: 1e-3,
        t_end: 1.0,
    };
    let mut rows = 0;
    let err = simulate(
        model(),
        &params(&[]),
        &sc,
        &input,
        &settings,
        &mut |_, _| rows += 1,
    )
    .unwrap_err();
    match &err {
        SimError::Fault {
            t, cause, state, ..
        } => {
            assert!((0.249..0.2501).contains(t), "t = {t}");
            assert!(cause.contains("torque"), "{cause}");
            assert!(state.starts_with("x="), "{state}");
        }
        other => panic!("{other}"),
    }
    assert!(rows <= 251, "{rows} rows recorded");
}

/// The derived equations, except that m(q) is singular once θb2 > 0.3.
struct SingularAbove(&'static dyn DynModel);

impl DynModel for SingularAbove {
    fn info(&self) -> &'static ModelInfo {
        self.0.info()
    }
    fn label(&self) -> &'static str {
        "test"
    }
    fn mass_matrix(&self, q: &[f64], p: &[f64]) -> Result<DMatrix<f64>, ModelError> {
        let mut m = self.0.mass_matrix(q, p)?;
        if q[4] > 0.3 {
            m.fill(0.0);
        }
        Ok(m)
    }
    fn forces(&self, q: &[f64], qr_dot: &[f64], p: &[f64]) -> Result<DVector<f64>, ModelError> {
        self.0.forces(q, qr_dot, p)
    }
    fn input_matrix(&self, q: &[f64], p: &[f64]) -> Result<DMatrix<f64>, ModelError> {
        self.0.input_matrix(q, p)
    }
    fn velocity_map(&self, q: &[f64], p: &[f64]) -> Result<DMatrix<f64>, ModelError> {
        self.0.velocity_map(q, p)
    }
    fn energy(&self, q: &[f64], qr_dot: &[f64], p: &[f64]) -> Result<Energy, ModelError> {
        self.0.energy(q, qr_dot, p)
    }
}

#[test]
fn a_singular_mass_matrix_stops_the_run_naming_time_and_state() {
    let mut sc = Scenario::new(ScenarioKind::Fall, model().info()).unwrap();
    sc.set_initial("theta_b2", 0.2).unwrap();
    sc.set_initial("theta_b2_dot", 1.0).unwrap();
    let input = ConstantTorque(sc.torque.clone());
    for method in [Method::Rk4, dopri5(1e-9)] {
        let settings = Settings {
            method,
            dt: 1e-3,
            t_end: 1.0,
        };
        let err = simulate(
            &SingularAbove(model()),
            &params(&[]),
            &sc,
            &input,
            &settings,
            &mut |_, _| {},
        )
        .unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("not positive definite"), "{msg}");
        match err {
            SimError::Fault { t, state, .. } => {
                assert!(t > 0.0 && t < 0.5, "t = {t}");
                let th2: f64 = state
                    .split(", ")
                    .find_map(|kv| kv.strip_prefix("theta_b2="))
                    .unwrap()
                    .parse()
                    .unwrap();
                assert!(th2 > 0.3, "reported θb2 = {th2}");
            }
            other => panic!("{other}"),
        }
    }
}

#[test]
fn locked_velocities_cannot_be_given_a_value() {
    let mut sc = Scenario::new(ScenarioKind::Flexibility, model().info()).unwrap();
    assert_eq!(sc.locked_names(), ["r0_dot", "alpha_dot", "theta_b1_dot"]);
    let err = sc.set_initial("alpha_dot", 0.1).unwrap_err().to_string();
    assert!(
        err.contains("alpha_dot") && err.contains("held at 0"),
        "{err}"
    );
    assert!(sc.set_initial("theta_b2_dot", 0.1).is_ok());
    let err = sc.set_initial("nope", 1.0).unwrap_err().to_string();
    assert!(err.contains("valid names: x, y, alpha"), "{err}");
}

/// `input` is only used through the trait object in `simulate`; make sure
/// plain functions fit the trait too.
#[test]
fn input_trait_accepts_functions() {
    fn zero(_t: f64, _q: &[f64], _qr: &[f64], u: &mut [f64]) {
        u.fill(0.0);
    }
    let mut u = [1.0, 1.0];
    Input::torque(&zero, 0.0, &[], &[], &mut u);
    assert_eq!(u, [0.0, 0.0]);
}

fn rigid() -> &'static dyn DynModel {
    twbr_model::model("rigid_twbr").expect("rigid_twbr is generated")
}

#[test]
fn a_free_run_starts_at_rest_plus_init_and_is_named_after_its_model() {
    let info = rigid().info();
    let mut sc = Scenario::free(info);
    assert_eq!((sc.kind, sc.name()), (None, "rigid_twbr"));
    assert_eq!(sc.initial_state(), vec![0.0; 9]);
    assert_eq!(sc.torque, vec![0.0, 0.0]);
    sc.set_initial("theta_b", 0.2).unwrap();
    let settings = Settings {
        method: dopri5(1e-10),
        dt: 0.01,
        t_end: 0.3,
    };
    let p = info.default_params();
    let input = ConstantTorque(sc.torque.clone());
    let t = simulate(rigid(), &p, &sc, &input, &settings, &mut |_, _| {}).unwrap();
    assert_eq!(t.states[0][3], 0.2);
    let files = twbr_sim::render_outputs(std::path::Path::new("d"), &sc, &[&t]).unwrap();
    let names: Vec<String> = files.iter().map(|(p, _)| p.display().to_string()).collect();
    assert_eq!(
        names,
        ["d/rigid_twbr.svg", "d/rigid_twbr.png", "d/rigid_twbr.csv"]
    );
    // The plot shows what moves: the tilt falls, the wheels turn, the robot rolls in x;
    // it does not yaw, so y and α stay 0 and are left out.
    let spec = sc.plot(&t);
    assert_eq!(spec.columns, ["x", "theta_b", "phi_l", "phi_r"]);
    assert_eq!(spec.column_units, ["m", "rad", "rad", "rad"]);
    assert!(
        spec.title.starts_with("rigid_twbr: from θb(0) = 0.2"),
        "{}",
        spec.title
    );
    sc.set_plot_columns(&["theta_b", "alpha"]).unwrap();
    let spec = sc.plot(&t);
    assert_eq!(spec.columns, ["theta_b", "alpha"]);
    assert_eq!(
        (spec.y_label.as_str(), spec.column_units.len()),
        ("angle (rad)", 0)
    );
}

#[test]
fn a_scenario_names_the_names_a_model_lacks() {
    let info = rigid().info();
    let e = Scenario::new(ScenarioKind::Flexibility, info)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with(
            "scenario flexibility needs theta_b1, theta_b2, theta_b1_dot, which model rigid_twbr does not have"
        ),
        "{e}"
    );
    // The yaw uses alpha, tau_l and tau_r only, which the rigid robot has.
    let yaw = Scenario::new(ScenarioKind::Yaw, info).unwrap();
    assert_eq!(
        (yaw.torque.as_slice(), yaw.name()),
        ([0.0, 1.0].as_slice(), "yaw")
    );
}

#[test]
fn plot_columns_must_be_known_and_distinct() {
    let mut sc = Scenario::free(model().info());
    for (cols, needle) in [
        (
            vec!["theta"],
            "unknown column 'theta' for model flexible_twbr; valid names: x,",
        ),
        (vec!["x", "x"], "column 'x' given twice"),
        (vec![], "no column to plot"),
    ] {
        let e = sc.set_plot_columns(&cols).unwrap_err().to_string();
        assert!(e.contains(needle), "{e}");
    }
    sc.set_plot_columns(&["energy", "theta_b2_dot"]).unwrap();
    assert_eq!(
        sc.plot_columns.as_deref(),
        Some(&["energy", "theta_b2_dot"][..])
    );
}

#[test]
fn column_symbols_follow_the_papers_notation() {
    use twbr_sim::plot::symbol;
    for (name, sym) in [
        ("theta_b1", "θb1"),
        ("alpha", "α"),
        ("phi_l", "φl"),
        ("theta_1", "θ1"),
        ("psi", "ψ"),
        ("alpha_dot", "dα/dt"),
        ("r0_dot", "dr0/dt"),
        ("x", "x"),
        ("energy", "energy"),
        ("thetas", "thetas"),
    ] {
        assert_eq!(symbol(name), sym, "{name}");
    }
}
