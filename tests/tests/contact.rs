//! The contact forces of the rolling discs (`DynModel::contact_forces`) against Newton's
//! laws for the whole system, computed independently of the derivation: from the bodies'
//! centroids, rotations, masses and inertias (`DynModel::body_poses`, the IR's drawing
//! tape) along the path q(t) = q + q̇ t + ½ q̈ t² of the model's own motion (q̈ from its
//! state derivative), by Richardson-extrapolated central differences. Judged relative to
//! the weight M·g. Also: equal normal loads driving straight, the outer wheel loaded more
//! in a turn, the coin's normal force m·g + m·z̈, and the refusal of a typed A that
//! disagrees with the discs.

mod common;

use nalgebra::{DVector, Matrix3, Vector3};
use twbr_model::{model, BodyPoses, ContactError, DynModel, WheelForce, MODELS};

/// A state, input and parameters, and the motion through it.
struct Point {
    q: Vec<f64>,
    qr: Vec<f64>,
    u: Vec<f64>,
    p: Vec<f64>,
    q_dot: DVector<f64>,
    q_ddot: DVector<f64>,
    qr_ddot: Vec<f64>,
}

impl Point {
    fn new(m: &dyn DynModel, q: Vec<f64>, qr: Vec<f64>, u: Vec<f64>, p: Vec<f64>) -> Point {
        let (q_dot, qr_ddot) = m.state_derivative(&q, &qr, &u, &p).unwrap();
        // q̈ = d/dt (Sᵀ(q) q̇r) = ∂(Sᵀq̇r)/∂q · q̇ + Sᵀ q̈r (21).
        let lin = m.linearize(&q, &qr, &u, &p).unwrap();
        let nq = q.len();
        let st = m.velocity_map(&q, &p).unwrap();
        let q_ddot = lin.a.view((0, 0), (nq, nq)) * &q_dot + &st * &qr_ddot;
        Point {
            q,
            qr,
            u,
            p,
            q_dot,
            q_ddot,
            qr_ddot: qr_ddot.as_slice().to_vec(),
        }
    }

    fn forces(&self, m: &dyn DynModel) -> Vec<WheelForce> {
        m.contact_forces(&self.q, &self.qr, &self.qr_ddot, &self.u, &self.p)
            .unwrap()
    }

    /// The poses at q(t) + s·q̇(t), q(t) = q + q̇ t + ½ q̈ t².
    fn poses(&self, m: &dyn DynModel, t: f64, s: f64) -> BodyPoses {
        let q: Vec<f64> = (0..self.q.len())
            .map(|i| {
                let rate = self.q_dot[i] + self.q_ddot[i] * t;
                self.q[i] + self.q_dot[i] * t + 0.5 * self.q_ddot[i] * t * t + s * rate
            })
            .collect();
        m.body_poses(&q, &self.p).unwrap()
    }
}

/// d/dx of f at 0 by central differences, Richardson-extrapolated twice (error O(h⁶)).
fn derivative<const N: usize>(f: impl Fn(f64) -> [f64; N], h: f64) -> [f64; N] {
    let central = |h: f64| {
        let (a, b) = (f(h), f(-h));
        core::array::from_fn::<f64, N, _>(|i| (a[i] - b[i]) / (2.0 * h))
    };
    richardson(central(h), central(h / 2.0), central(h / 4.0))
}

/// d²/dx² of f at 0, likewise.
fn second_derivative<const N: usize>(f: impl Fn(f64) -> [f64; N], h: f64) -> [f64; N] {
    let f0 = f(0.0);
    let central = |h: f64| {
        let (a, b) = (f(h), f(-h));
        core::array::from_fn::<f64, N, _>(|i| (a[i] - 2.0 * f0[i] + b[i]) / (h * h))
    };
    richardson(central(h), central(h / 2.0), central(h / 4.0))
}

fn richardson<const N: usize>(d1: [f64; N], d2: [f64; N], d4: [f64; N]) -> [f64; N] {
    core::array::from_fn(|i| {
        let e1 = (4.0 * d2[i] - d1[i]) / 3.0;
        let e2 = (4.0 * d4[i] - d2[i]) / 3.0;
        (16.0 * e2 - e1) / 15.0
    })
}

/// The step of the differences along the path: truncation (h⁶) and rounding (ε/h²) balance
/// near 2e-3 s for these models (measured: 4e-2 gives 2e-3 of the weight, 2e-2 4e-5,
/// 2e-3 5e-10, 5e-4 9e-9).
const STEP: f64 = 2e-3;

fn rotation(p: &BodyPoses, j: usize) -> Matrix3<f64> {
    let r = p.bodies[j].rotation;
    Matrix3::from_fn(|i, k| r[i][k])
}

/// The state's gravity g: the parameter named `g` (every model with discs has one).
fn gravity(m: &dyn DynModel, p: &[f64]) -> f64 {
    let i = m
        .info()
        .parameters
        .iter()
        .position(|x| x.name == "g")
        .expect("parameter g");
    p[i]
}

/// The heading f and the across direction l = e_z × f of disc body `j` at q.
fn frame(m: &dyn DynModel, poses: &BodyPoses, j: usize) -> (Vector3<f64>, Vector3<f64>) {
    let axle = rotation(poses, j) * Vector3::ith(m.bodies()[j].axis, 1.0);
    let f = axle.cross(&Vector3::z()).normalize();
    (f, Vector3::z().cross(&f))
}

/// The residuals of Newton's laws for the whole system, relative to M·g (force) and M·g·ℓ
/// (moment, ℓ the largest distance of a centroid from the first contact point):
/// Σ F_i − (Σ m_j a_j − M g) and the same for the moments about the first contact point.
fn newton_residuals(m: &dyn DynModel, pt: &Point) -> (f64, f64) {
    let forces = pt.forces(m);
    let poses = pt.poses(m, 0.0, 0.0);
    let nb = poses.bodies.len();
    let g = gravity(m, &pt.p);
    let disc_bodies: Vec<usize> = (0..nb)
        .filter(|&j| m.wheels().contains(&m.bodies()[j].name))
        .collect();
    let origin = Vector3::from(poses.contacts[0]);
    let weight: f64 = poses.bodies.iter().map(|b| b.mass * g).sum();
    // The ground's forces and moments.
    let (mut force, mut moment) = (Vector3::zeros(), Vector3::zeros());
    for (i, w) in forces.iter().enumerate() {
        let j = disc_bodies[i];
        assert_eq!(m.bodies()[j].name, w.name);
        let (f, l) = frame(m, &poses, j);
        let fi = Vector3::z() * w.normal + f * w.longitudinal + l * w.lateral;
        let axle = rotation(&poses, j) * Vector3::ith(m.bodies()[j].axis, 1.0);
        force += fi;
        moment += (Vector3::from(poses.contacts[i]) - origin).cross(&fi) + axle * w.moment;
    }
    // Σ m a − M g, and d/dt of the angular momentum about the fixed point `origin` minus
    // the moment of gravity.
    let accelerations = second_derivative::<{ 3 * 8 }>(
        |t| {
            let p = pt.poses(m, t, 0.0);
            core::array::from_fn(|k| p.bodies.get(k / 3).map_or(0.0, |b| b.position[k % 3]))
        },
        STEP,
    );
    let momentum = |t: f64| -> [f64; 3] {
        let at = pt.poses(m, t, 0.0);
        let v = derivative::<{ 3 * 8 }>(
            |s| {
                let p = pt.poses(m, t, s);
                core::array::from_fn(|k| p.bodies.get(k / 3).map_or(0.0, |b| b.position[k % 3]))
            },
            1e-3,
        );
        let r_dot = derivative::<{ 9 * 8 }>(
            |s| {
                let p = pt.poses(m, t, s);
                core::array::from_fn(|k| {
                    p.bodies
                        .get(k / 9)
                        .map_or(0.0, |b| b.rotation[(k % 9) / 3][k % 3])
                })
            },
            1e-3,
        );
        let mut h = Vector3::zeros();
        for (j, b) in at.bodies.iter().enumerate() {
            let rot = rotation(&at, j);
            let rot_dot = Matrix3::from_fn(|i, k| r_dot[9 * j + 3 * i + k]);
            let w = rot_dot * rot.transpose(); // [ω]×
            let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
            let inertia = Matrix3::from_diagonal(&Vector3::from(b.inertia));
            let vel = Vector3::new(v[3 * j], v[3 * j + 1], v[3 * j + 2]);
            let r = Vector3::from(b.position) - origin;
            h += r.cross(&(vel * b.mass)) + rot * inertia * rot.transpose() * omega;
        }
        [h.x, h.y, h.z]
    };
    let h_dot = Vector3::from(derivative(momentum, STEP));
    let (mut ma, mut gravity_moment, mut reach) = (Vector3::zeros(), Vector3::zeros(), 0.0_f64);
    for (j, b) in poses.bodies.iter().enumerate() {
        let a = Vector3::new(
            accelerations[3 * j],
            accelerations[3 * j + 1],
            accelerations[3 * j + 2],
        );
        let gravity_force = Vector3::new(0.0, 0.0, -b.mass * g);
        let r = Vector3::from(b.position) - origin;
        ma += a * b.mass - gravity_force;
        gravity_moment += r.cross(&gravity_force);
        reach = reach.max(r.norm());
    }
    let force_miss = (force - ma).norm() / weight;
    let moment_miss = (moment - (h_dot - gravity_moment)).norm() / (weight * reach);
    (force_miss, moment_miss)
}

fn with_contact() -> Vec<&'static dyn DynModel> {
    MODELS
        .iter()
        .copied()
        .filter(|m| !m.wheels().is_empty() && m.contact_refused().is_none())
        .collect()
}

#[test]
fn the_summed_contact_forces_obey_newtons_laws_at_random_states_and_parameters() {
    let mut rng = common::Rng::new(15);
    let models = with_contact();
    let names: Vec<&str> = models.iter().map(|m| m.info().name).collect();
    assert_eq!(names, ["flexible_twbr_rolling", "rolling_disc"]);
    for m in models {
        assert!(m.bodies().len() <= 8, "the test's buffers hold 8 bodies");
        let (nq, nk, nu, _) = m.info().sizes();
        let (mut worst_force, mut worst_moment) = (0.0_f64, 0.0_f64);
        for _ in 0..50 {
            let p = rng.params(m.info());
            let pt = Point::new(
                m,
                rng.vec(nq, -1.0, 1.0),
                rng.vec(nk, -2.0, 2.0),
                rng.vec(nu, -3.0, 3.0),
                p,
            );
            let (f, mo) = newton_residuals(m, &pt);
            worst_force = worst_force.max(f);
            worst_moment = worst_moment.max(mo);
        }
        println!(
            "{}: 50 random states and parameters: |ΣF − (Σma − Mg)|/(Mg) ≤ {worst_force:.1e}, \
             moments ≤ {worst_moment:.1e} of M·g·reach",
            m.info().name
        );
        assert!(
            worst_force < 1e-9,
            "{}: force {worst_force:e}",
            m.info().name
        );
        assert!(
            worst_moment < 1e-8,
            "{}: moment {worst_moment:e}",
            m.info().name
        );
    }
}

fn hominid() -> &'static dyn DynModel {
    model("flexible_twbr_rolling").unwrap()
}

#[test]
fn driving_straight_loads_both_wheels_equally_and_a_turn_loads_the_outer_wheel() {
    let m = hominid();
    let p: Vec<f64> = m.info().parameters.iter().map(|x| x.default).collect();
    let q = vec![0.4, -1.0, 0.7, 0.1, 0.15, 0.3, -0.2];
    let straight = Point::new(
        m,
        q.clone(),
        vec![1.5, 0.0, 0.3, -0.2],
        vec![0.4, 0.4],
        p.clone(),
    );
    let w = straight.forces(m);
    let total = w[0].normal + w[1].normal;
    println!(
        "straight: normal {} and {} N, lateral {:e} and {:e} N",
        w[0].normal, w[1].normal, w[0].lateral, w[1].lateral
    );
    assert!((w[0].normal - w[1].normal).abs() < 1e-12 * total);
    assert!((w[0].longitudinal - w[1].longitudinal).abs() < 1e-12 * total);
    assert!(w[0].lateral.abs() < 1e-12 * total && w[1].lateral.abs() < 1e-12 * total);
    // Forward at 1.5 m/s turning left (α̇ > 0): the right wheel is the outer one; the
    // lateral forces point to the centre of the turn (+l), split as the normal loads.
    let turn = Point::new(m, q, vec![1.5, 0.8, 0.0, 0.0], vec![0.4, 0.4], p);
    let w = turn.forces(m);
    println!(
        "turn: inner (left) {} N, outer (right) {} N; lateral {} and {} N",
        w[0].normal, w[1].normal, w[0].lateral, w[1].lateral
    );
    assert!(w[1].normal > w[0].normal + 1.0, "{w:?}");
    assert!(w[0].lateral > 0.0 && w[1].lateral > 0.0, "{w:?}");
    let use_l = w[0].lateral / w[0].normal;
    let use_r = w[1].lateral / w[1].normal;
    assert!(
        (use_l - use_r).abs() < 1e-12,
        "equal friction use: {use_l} vs {use_r}"
    );
}

#[test]
fn the_coins_normal_force_is_its_weight_plus_its_mass_times_its_vertical_acceleration() {
    let m = model("rolling_disc").unwrap();
    let mut rng = common::Rng::new(5);
    let mut worst = 0.0_f64;
    for _ in 0..50 {
        let p = rng.params(m.info());
        let pt = Point::new(m, rng.vec(5, -1.0, 1.0), rng.vec(3, -4.0, 4.0), vec![], p);
        let w = pt.forces(m);
        let mass = pt.poses(m, 0.0, 0.0).bodies[0].mass;
        let z_ddot =
            second_derivative::<1>(|t| [pt.poses(m, t, 0.0).bodies[0].position[2]], STEP)[0];
        let g = gravity(m, &pt.p);
        let miss = (w[0].normal - mass * (g + z_ddot)).abs() / (mass * g);
        worst = worst.max(miss);
        assert!(
            w[0].moment.abs() < 1e-9 * mass * g,
            "no rolling moment: {w:?}"
        );
    }
    println!("coin: |N − m(g + z̈)|/(m g) ≤ {worst:.1e} at 50 random states and parameters");
    assert!(worst < 1e-9);
}

#[test]
fn a_typed_a_that_disagrees_with_its_discs_is_refused_with_the_reason() {
    let m = model("flexible_twbr").unwrap();
    assert_eq!(m.wheels(), ["wheel_l", "wheel_r"]);
    let reason = m.contact_refused().unwrap();
    assert!(reason.contains("typed constraints A disagree"), "{reason}");
    let p: Vec<f64> = m.info().parameters.iter().map(|x| x.default).collect();
    let e = m
        .contact_forces(&[0.0; 7], &[0.0; 4], &[0.0; 4], &[0.0; 2], &p)
        .unwrap_err();
    assert_eq!(e, ContactError::Refused(reason));
    let pendulum = model("double_pendulum").unwrap();
    assert!(pendulum.wheels().is_empty());
    let p: Vec<f64> = pendulum
        .info()
        .parameters
        .iter()
        .map(|x| x.default)
        .collect();
    let e = pendulum
        .contact_forces(&[0.0; 2], &[0.0; 2], &[0.0; 2], &[], &p)
        .unwrap_err();
    assert_eq!(e, ContactError::NoDiscs);
}
