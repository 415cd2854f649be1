//! Trim, design model and LQR on the generated models and on a model written here.

use nalgebra::{SMatrix, SVector};
use twbr_control::closed_loop::{self, Criteria, Pitch, Push, Verdict};
use twbr_control::design::{design_model, OperatingPoint};
use twbr_control::law::{LqrLaw, PdLaw};
use twbr_control::trim::{trim, TrimSpec};
use twbr_control::{lqr, ControlError};
use twbr_model::{DynModel, Energy, Erased, Model, ModelInfo, Parameter, Symbol};
use twbr_sim::integrate::dopri5::Tolerances;
use twbr_sim::run::{Method, Settings};

fn model(name: &str) -> &'static dyn DynModel {
    twbr_model::model(name).unwrap()
}

fn param(m: &dyn DynModel, p: &[f64], name: &str) -> f64 {
    p[m.info().param_index(name).unwrap()]
}

fn default_trim(m: &'static dyn DynModel, p: &[f64]) -> twbr_control::trim::Trim {
    trim(m, p, &TrimSpec::defaults(m, p).unwrap(), Default::default()).unwrap()
}

/// The rigid robot at rest with roll friction: the dissipation D = F·r_w·(φ̇l + φ̇r) is
/// a torque F·r_w on each wheel. At rest (no velocity terms), the generalized forces of
/// the quasi-velocities vanish:
///   r0:  (τl − F r_w)/r_w + (τr − F r_w)/r_w = 0
///   α:   (τl − F r_w)·l_b/(2 r_w) − (τr − F r_w)·l_b/(2 r_w) = 0
///   θb:  m_b g (h_b/2) sin θ − (τl + τr) = 0   (motor reaction on the body)
/// so τl = τr = F r_w and sin θ = 2 F r_w / (m_b g h_b/2): the body leans forward until
/// gravity balances the motors' reaction to the friction torque.
#[test]
fn rigid_trim_matches_the_moment_balance() {
    let m = model("rigid_twbr");
    for (f_roll, m_b) in [(5.0, 20.0), (12.0, 15.0), (0.0, 20.0)] {
        let mut p = m.info().default_params();
        p[m.info().param_index("f_roll").unwrap()] = f_roll;
        p[m.info().param_index("m_b").unwrap()] = m_b;
        let t = default_trim(m, &p);
        let (r_w, g, h_b) = (param(m, &p, "r_w"), param(m, &p, "g"), param(m, &p, "h_b"));
        let theta = (2.0 * f_roll * r_w / (m_b * g * h_b / 2.0)).asin();
        let i = m
            .info()
            .coordinates
            .iter()
            .position(|s| s.name == "theta_b")
            .unwrap();
        assert!(
            (t.point.q[i] - theta).abs() < 1e-9,
            "{} vs {theta}",
            t.point.q[i]
        );
        for u in &t.point.u {
            assert!((u - f_roll * r_w).abs() < 1e-8, "{u}");
        }
        let (_, qdd) = m
            .state_derivative(&t.point.q, &t.point.qr_dot, &t.point.u, &p)
            .unwrap();
        assert!(qdd.amax() < 1e-10, "{qdd}");
        assert_eq!(t.free, vec!["theta_b", "tau_l", "tau_r"]);
    }
}

#[test]
fn flexible_trim_leans_and_holds_the_friction() {
    let m = model("flexible_twbr");
    let p = m.info().default_params();
    let t = default_trim(m, &p);
    assert_eq!(t.free, vec!["theta_b1", "theta_b2", "tau_l", "tau_r"]);
    let fr = param(m, &p, "f_roll") * param(m, &p, "r_w");
    assert!(t.point.u.iter().all(|u| (u - fr).abs() < 1e-8));
    // Both bodies lean forward; the upright point is not an equilibrium.
    assert!(
        t.point.q[3] > 0.01 && t.point.q[4] > t.point.q[3],
        "{:?}",
        t.point.q
    );
    let (_, qdd) = m
        .state_derivative(&t.point.q, &t.point.qr_dot, &t.point.u, &p)
        .unwrap();
    assert!(qdd.amax() < 1e-10);
    let (_, upright) = m
        .state_derivative(&[0.0; 7], &[0.0; 4], &t.point.u, &p)
        .unwrap();
    assert!(upright.amax() > 1e-2);
    // The spring holds the trunk against the chassis: k (θb2 − θb1) balances the trunk's
    // gravity moment about the waist, so a stiffer spring narrows the gap.
    let mut stiff = p.clone();
    stiff[m.info().param_index("k").unwrap()] = 250.0;
    let ts = default_trim(m, &stiff);
    assert!(ts.point.q[4] - ts.point.q[3] < 0.2 * (t.point.q[4] - t.point.q[3]));
}

#[test]
fn steady_motion_and_impossible_points() {
    let m = model("flexible_twbr");
    let p = m.info().default_params();
    // Driving at 0.5 m/s: the same lean and torques (no viscous term), q̇ ≠ 0.
    let mut spec = TrimSpec::defaults(m, &p).unwrap();
    spec.fix(m, "r0_dot", 0.5).unwrap();
    let t = trim(m, &p, &spec, Default::default()).unwrap();
    assert!(t.residual < 1e-10);
    // Motors off: nothing holds the friction, no equilibrium exists.
    let mut spec = TrimSpec::defaults(m, &p).unwrap();
    spec.fix(m, "tau_l", 0.0).unwrap();
    spec.fix(m, "tau_r", 0.0).unwrap();
    let e = trim(m, &p, &spec, Default::default()).unwrap_err();
    assert!(matches!(e, ControlError::Invalid(_)), "{e}");
    assert!(e.to_string().contains("no operating point"), "{e}");
    // Unknown names are named.
    let e = spec.fix(m, "theta", 0.0).unwrap_err();
    assert!(e.to_string().contains("'theta' is not a coordinate"), "{e}");
}

#[test]
fn cyclic_coordinates_are_dropped_after_the_check() {
    for (name, kept) in [
        ("flexible_twbr", vec!["theta_b1", "theta_b2"]),
        ("rigid_twbr", vec!["theta_b"]),
    ] {
        let m = model(name);
        let p = m.info().default_params();
        let t = default_trim(m, &p);
        let d = design_model(m, &p, &t.point, &[]).unwrap();
        let qr: Vec<&str> = m.info().quasi_velocities.iter().map(|s| s.name).collect();
        assert_eq!(d.names, kept.iter().copied().chain(qr).collect::<Vec<_>>());
        let dropped: Vec<&str> = d
            .dropped
            .iter()
            .map(|&i| m.info().coordinates[i].name)
            .collect();
        assert_eq!(dropped, ["x", "y", "alpha", "phi_l", "phi_r"]);
        // Keeping x needs α too (ẋ = cos α · ṙ0).
        let x = 0;
        let d = design_model(m, &p, &t.point, &[x]).unwrap();
        assert!(
            d.names.contains(&"x") && d.names.contains(&"alpha"),
            "{:?}",
            d.names
        );
    }
}

#[test]
fn lqr_stabilises_the_design_model_and_rejects_uncontrollable_ones() {
    for name in ["flexible_twbr", "rigid_twbr"] {
        let m = model(name);
        let p = m.info().default_params();
        let t = default_trim(m, &p);
        let d = lqr::design(m, &p, &t.point, &Default::default(), &[]).unwrap();
        assert!(
            d.closed_loop().iter().all(|l| l.re < -0.1),
            "{:?}",
            d.closed_loop()
        );
        assert!(d.care.residual < 1e-12);
        // The open loop is unstable (it falls).
        let open = d.model.a.clone().complex_eigenvalues();
        assert!(open.iter().any(|l| l.re > 1.0), "{open}");
        // Position regulation: keep x (and α follows).
        let dx = lqr::design(m, &p, &t.point, &Default::default(), &[0]).unwrap();
        assert!(dx.closed_loop().iter().all(|l| l.re < 0.0));
        // x and both wheel angles: x − r_w(φl + φr)/2 is constant, an uncontrollable mode.
        let nq = m.info().coordinates.len();
        let e =
            lqr::design(m, &p, &t.point, &Default::default(), &[0, nq - 2, nq - 1]).unwrap_err();
        assert!(e.to_string().contains("not stabilisable"), "{e}");
        // Weights are checked.
        let w = lqr::Weights {
            state: vec![("x".into(), 1.0)],
            input: vec![],
        };
        let e = lqr::design(m, &p, &t.point, &w, &[]).unwrap_err();
        assert!(e.to_string().contains("not in the design states"), "{e}");
        let w = lqr::Weights {
            state: vec![],
            input: vec![("tau_l".into(), 0.0)],
        };
        let e = lqr::design(m, &p, &t.point, &w, &[]).unwrap_err();
        assert!(e.to_string().contains("must be a positive"), "{e}");
    }
}

fn settings(t_end: f64) -> Settings {
    Settings {
        method: Method::Dopri5(Tolerances {
            rtol: 1e-9,
            atol: 1e-9,
            ..Tolerances::default()
        }),
        dt: 1e-3,
        t_end,
    }
}

#[test]
fn lqr_returns_the_nonlinear_robot_upright_and_survives_a_push() {
    for name in ["flexible_twbr", "rigid_twbr"] {
        let m = model(name);
        let p = m.info().default_params();
        let (nq, nk, _, _) = m.info().sizes();
        let t = default_trim(m, &p);
        let d = lqr::design(m, &p, &t.point, &Default::default(), &[]).unwrap();
        let pitch_idx: Vec<usize> = d.model.kept.iter().copied().filter(|&i| i < nq).collect();
        let pitch = Pitch::new(m, &pitch_idx, &t.point.q);
        let mut q0 = vec![0.0; nq];
        for &i in &pitch_idx {
            q0[i] = 0.1;
        }
        let law = LqrLaw::new(&d, None).unwrap();
        let along = nk - 1; // the top body's pitch rate
        let push = Push {
            t: 3.0,
            impulse: 1.0,
            along,
        };
        let run = closed_loop::run(
            m,
            &p,
            &law,
            &q0,
            &vec![0.0; nk],
            &settings(10.0),
            Some(push),
        )
        .unwrap();
        assert_eq!(run.push_time, Some(3.0));
        assert_eq!(run.traj.t.len(), 10001);
        assert_eq!(judge(&run, &pitch), Verdict::Recovered);
        // The push: at t = 3 s the generalized momentum m(q)·q̇r jumps by impulse·e_j,
        // q unchanged. The state just before it is the end of the same run stopped at 3 s.
        let pre = closed_loop::run(m, &p, &law, &q0, &vec![0.0; nk], &settings(3.0), None).unwrap();
        let before = pre.traj.states.last().unwrap();
        let after = &run.traj.states[3000];
        assert_eq!(run.traj.t[3000], 3.0);
        assert_eq!(&before[..nq], &after[..nq]);
        let mass = m.mass_matrix(&before[..nq], &p).unwrap();
        let dqr =
            nalgebra::DVector::from_iterator(nk, (0..nk).map(|i| after[nq + i] - before[nq + i]));
        let jump = mass * dqr;
        for i in 0..nk {
            let want = if i == along { 1.0 } else { 0.0 };
            assert!((jump[i] - want).abs() < 1e-12, "{jump}");
        }
        // Without a controller the robot falls.
        let off = twbr_sim::system::ConstantTorque(t.point.u.clone());
        let run = closed_loop::run(m, &p, &off, &q0, &vec![0.0; nk], &settings(5.0), None).unwrap();
        assert!(matches!(judge(&run, &pitch), Verdict::Fell { .. }));
        // The PD law of examples/balance.rs also recovers from 0.1 rad.
        let pd = PdLaw::new(m, m.info().coordinates[pitch_idx[0]].name, None).unwrap();
        let run = closed_loop::run(m, &p, &pd, &q0, &vec![0.0; nk], &settings(10.0), None).unwrap();
        assert_eq!(judge(&run, &pitch), Verdict::Recovered);
    }
}

fn judge(run: &closed_loop::BalanceRun, pitch: &Pitch) -> Verdict {
    closed_loop::judge(run, pitch, &Criteria::default())
}

#[test]
fn bisection_brackets_the_largest_recovered_tilt() {
    let (lo, hi) = closed_loop::max_tilt(&mut |t| Ok(t <= 0.3), 1.5, 1e-4).unwrap();
    assert!(lo <= 0.3 && hi.unwrap() > 0.3 && hi.unwrap() - lo <= 1e-4);
    assert_eq!(
        closed_loop::max_tilt(&mut |_| Ok(true), 1.0, 1e-3).unwrap(),
        (1.0, None)
    );
}

// A model written here, with no inputs: a pendulum of length l under gravity with a
// constant torque c on its joint, q = [θ], q̇r = [θ̇]: m = l², f = −g l sin θ + c.
struct Pendulum;
static PENDULUM: ModelInfo = ModelInfo {
    name: "pendulum",
    title: "pendulum with a constant joint torque",
    source: "tests/trim_lqr.rs",
    source_sha256: "",
    ir_version: 1,
    coordinates: &[Symbol {
        name: "theta",
        unit: "rad",
        meaning: "angle from the bottom",
    }],
    quasi_velocities: &[Symbol {
        name: "theta_dot",
        unit: "rad/s",
        meaning: "rate",
    }],
    inputs: &[],
    parameters: &[
        Parameter {
            name: "l",
            unit: "m",
            meaning: "length",
            default: 0.5,
            positive: true,
        },
        Parameter {
            name: "c",
            unit: "N*m/kg",
            meaning: "torque",
            default: 2.0,
            positive: false,
        },
    ],
};
impl Model<1, 1, 0, 2> for Pendulum {
    const INFO: &'static ModelInfo = &PENDULUM;
    fn mass_matrix(_q: &SVector<f64, 1>, p: &SVector<f64, 2>) -> SMatrix<f64, 1, 1> {
        SMatrix::from_element(p[0] * p[0])
    }
    fn forces(q: &SVector<f64, 1>, _v: &SVector<f64, 1>, p: &SVector<f64, 2>) -> SVector<f64, 1> {
        SVector::from_element(-9.8 * p[0] * q[0].sin() + p[1])
    }
    fn input_matrix(_q: &SVector<f64, 1>, _p: &SVector<f64, 2>) -> SMatrix<f64, 1, 0> {
        SMatrix::zeros()
    }
    fn velocity_map(_q: &SVector<f64, 1>, _p: &SVector<f64, 2>) -> SMatrix<f64, 1, 1> {
        SMatrix::identity()
    }
    fn energy(q: &SVector<f64, 1>, v: &SVector<f64, 1>, p: &SVector<f64, 2>) -> Energy {
        Energy {
            kinetic: 0.5 * p[0] * p[0] * v[0] * v[0],
            potential: -9.8 * p[0] * q[0].cos(),
            dissipation: 0.0,
        }
    }
    fn residual_jacobian(
        q: &SVector<f64, 1>,
        _v: &SVector<f64, 1>,
        _a: &SVector<f64, 1>,
        _u: &SVector<f64, 0>,
        p: &SVector<f64, 2>,
    ) -> (SMatrix<f64, 1, 1>, SMatrix<f64, 1, 1>) {
        // r = f − m·q̈r with m = l² constant: ∂r/∂θ = −9.8·l·cos θ, ∂r/∂θ̇ = 0.
        (
            SMatrix::from_element(-9.8 * p[0] * q[0].cos()),
            SMatrix::zeros(),
        )
    }
    fn velocity_jacobian(
        _q: &SVector<f64, 1>,
        _v: &SVector<f64, 1>,
        _p: &SVector<f64, 2>,
    ) -> SMatrix<f64, 1, 1> {
        SMatrix::zeros()
    }
    fn parameter_jacobian(
        q: &SVector<f64, 1>,
        _v: &SVector<f64, 1>,
        a: &SVector<f64, 1>,
        _u: &SVector<f64, 0>,
        p: &SVector<f64, 2>,
    ) -> SMatrix<f64, 1, 2> {
        // r = −9.8·l·sin θ + c − l²·q̈r: ∂r/∂l = −9.8·sin θ − 2·l·q̈r, ∂r/∂c = 1.
        SMatrix::from_row_slice(&[-9.8 * q[0].sin() - 2.0 * p[0] * a[0], 1.0])
    }
    twbr_model::unprepared!(1, 1, 0, 2);
}
static PENDULUM_DYN: Erased<Pendulum, 1, 1, 0, 2> = Erased::NEW;

#[test]
fn a_model_without_inputs_trims_and_refuses_lqr() {
    let m: &'static dyn DynModel = &PENDULUM_DYN;
    let p = [0.5, 2.0];
    let spec = TrimSpec::defaults(m, &p).unwrap();
    assert_eq!(spec.free, vec![true, false]);
    let t = trim(m, &p, &spec, Default::default()).unwrap();
    assert!((t.point.q[0] - (2.0f64 / (9.8 * 0.5)).asin()).abs() < 1e-10);
    let e = trim(m, &[0.5, 10.0], &spec, Default::default()).unwrap_err();
    assert!(e.to_string().contains("no operating point"), "{e}");
    let op = OperatingPoint {
        q: t.point.q.clone(),
        qr_dot: vec![0.0],
        u: vec![],
    };
    let e = lqr::design(m, &p, &op, &Default::default(), &[]).unwrap_err();
    assert!(e.to_string().contains("no inputs"), "{e}");
}
