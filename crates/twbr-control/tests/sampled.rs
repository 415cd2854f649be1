//! The sampled closed loop on the nonlinear robots: at a high rate it follows the
//! continuous loop, at a low rate with delay it is worse, noise is seeded, and bad
//! specifications are refused.

use twbr_control::closed_loop::{self, BalanceRun, Criteria, Pitch, Push, Verdict};
use twbr_control::law::LqrLaw;
use twbr_control::lqr::{self, LqrDesign};
use twbr_control::sampled::{Gain, SampledLoop, SampledSpec};
use twbr_control::trim::{trim, TrimSpec};
use twbr_model::DynModel;
use twbr_sim::integrate::dopri5::Tolerances;
use twbr_sim::run::{Method, Settings};

const DT: f64 = 1e-3;

fn settings(t_end: f64) -> Settings {
    Settings {
        method: Method::Dopri5(Tolerances {
            rtol: 1e-9,
            atol: 1e-9,
            ..Tolerances::default()
        }),
        dt: DT,
        t_end,
    }
}

struct Setup {
    m: &'static dyn DynModel,
    p: Vec<f64>,
    d: LqrDesign,
    pitch: Pitch,
    pitch_idx: Vec<usize>,
    q0: Vec<f64>,
    qr0: Vec<f64>,
}

fn setup(name: &str) -> Setup {
    let m = twbr_model::model(name).unwrap();
    let p = m.info().default_params();
    let (nq, nk, _, _) = m.info().sizes();
    let t = trim(
        m,
        &p,
        &TrimSpec::defaults(m, &p).unwrap(),
        Default::default(),
    )
    .unwrap();
    let d = lqr::design(m, &p, &t.point, &Default::default(), &[]).unwrap();
    let pitch_idx: Vec<usize> = d.model.kept.iter().copied().filter(|&i| i < nq).collect();
    let pitch = Pitch::new(m, &pitch_idx, &t.point.q);
    let mut q0 = vec![0.0; nq];
    for &i in &pitch_idx {
        q0[i] = 0.1;
    }
    Setup {
        m,
        p,
        d,
        pitch,
        pitch_idx,
        q0,
        qr0: vec![0.0; nk],
    }
}

fn spec(rate: f64, delay: usize) -> SampledSpec {
    SampledSpec {
        rate,
        delay,
        sensor_noise: Vec::new(),
        quantize: Vec::new(),
        estimator: false,
        gain: Gain::Discrete,
        seed: 1,
    }
}

impl Setup {
    fn sampled(&self, spec: SampledSpec) -> twbr_control::Result<SampledLoop> {
        SampledLoop::new(self.m, &self.p, &self.d, &Default::default(), &[], spec, DT)
    }

    fn run(&self, spec: SampledSpec, t_end: f64, push: Option<Push>) -> BalanceRun {
        self.sampled(spec)
            .unwrap()
            .run(
                self.m,
                &self.p,
                (&self.q0, &self.qr0),
                &settings(t_end),
                push,
                None,
            )
            .unwrap()
    }

    /// Largest |θ − θ*| over the pitch angles in rows with t ≥ from.
    fn peak(&self, run: &BalanceRun, from: f64) -> f64 {
        run.traj
            .t
            .iter()
            .zip(&run.traj.states)
            .filter(|(t, _)| **t >= from)
            .flat_map(|(_, x)| {
                self.pitch
                    .angles
                    .iter()
                    .map(move |&(i, s)| (x[i] - s).abs())
            })
            .fold(0.0, f64::max)
    }
}

fn judge(run: &BalanceRun, pitch: &Pitch) -> Verdict {
    closed_loop::judge(run, pitch, &Criteria::default())
}

/// Largest difference of the pitch angles between two runs on the same grid.
fn distance(a: &BalanceRun, b: &BalanceRun, idx: &[usize]) -> f64 {
    assert_eq!(a.traj.t, b.traj.t);
    a.traj
        .states
        .iter()
        .zip(&b.traj.states)
        .flat_map(|(x, y)| idx.iter().map(move |&i| (x[i] - y[i]).abs()))
        .fold(0.0, f64::max)
}

/// Tolerance of the 1 kHz sampled run against the continuous one (pitch angles, rad),
/// from an initial tilt of 0.1 rad over 5 s (measured: about 4e-6 with the discrete gain,
/// 3e-4 with the continuous gain held).
const HIGH_RATE_TOL: f64 = 1e-3;

#[test]
fn at_1_khz_the_sampled_loop_follows_the_continuous_one() {
    for name in ["flexible_twbr", "rigid_twbr"] {
        let s = setup(name);
        let law = LqrLaw::new(&s.d, None).unwrap();
        let cont = closed_loop::run(s.m, &s.p, &law, &s.q0, &s.qr0, &settings(5.0), None).unwrap();
        let run = s.run(spec(1000.0, 0), 5.0, None);
        assert_eq!(run.traj.t.len(), 5001);
        assert_eq!(judge(&run, &s.pitch), Verdict::Recovered);
        let dist = distance(&run, &cont, &s.pitch_idx);
        eprintln!("{name}: 1 kHz discrete vs continuous: {dist:.3e} rad");
        assert!(dist < HIGH_RATE_TOL, "{name}: {dist}");
        // The continuous gain sampled at 1 kHz is as close.
        let cg = s.run(
            SampledSpec {
                gain: Gain::Continuous,
                ..spec(1000.0, 0)
            },
            5.0,
            None,
        );
        let dist_c = distance(&cg, &cont, &s.pitch_idx);
        eprintln!("{name}: 1 kHz continuous gain vs continuous: {dist_c:.3e} rad");
        assert!(dist_c < HIGH_RATE_TOL, "{name}: {dist_c}");
        // The torque is held: constant between samples, and the row inputs are it.
        assert_eq!(run.inputs.len(), run.traj.t.len());
    }
}

#[test]
fn a_slow_delayed_loop_is_worse_and_the_hold_is_visible() {
    let s = setup("flexible_twbr");
    let slow = s.run(spec(50.0, 1), 2.0, None);
    // 20 rows per sample: the applied torque changes only at multiples of 20 rows.
    for (i, w) in slow.inputs.windows(2).enumerate() {
        if (i + 1) % 20 != 0 {
            assert_eq!(w[0], w[1], "row {}", i + 1);
        }
    }
    // One sample of delay: the first 20 rows hold the trimmed torque.
    assert!(slow.inputs[..20].iter().all(|u| *u == s.d.point.u));
    assert_ne!(slow.inputs[20], s.d.point.u);
    // Far from the continuous run, where the 1 kHz loop is close to it.
    let law = LqrLaw::new(&s.d, None).unwrap();
    let cont = closed_loop::run(s.m, &s.p, &law, &s.q0, &s.qr0, &settings(2.0), None).unwrap();
    let fast = s.run(spec(1000.0, 0), 2.0, None);
    let (df, ds) = (
        distance(&fast, &cont, &s.pitch_idx),
        distance(&slow, &cont, &s.pitch_idx),
    );
    eprintln!("distance to the continuous run: 1 kHz {df:.3e}, 50 Hz + 1 sample {ds:.3e} rad");
    assert!(ds > 10.0 * df, "{df} {ds}");
    // From a tilt of 1 rad the 1 kHz loop recovers, the 20 Hz loop one sample late falls.
    let big = Setup {
        q0: s
            .q0
            .iter()
            .map(|&q| if q != 0.0 { 1.0 } else { 0.0 })
            .collect(),
        ..setup("flexible_twbr")
    };
    let v = judge(&big.run(spec(1000.0, 0), 10.0, None), &s.pitch);
    assert_eq!(v, Verdict::Recovered);
    let v = judge(&big.run(spec(20.0, 1), 10.0, None), &s.pitch);
    assert!(matches!(v, Verdict::Fell { .. }), "{v:?}");
    // The continuous gain at 20 Hz one sample late does not even settle from 0.1 rad.
    let bad = s.run(
        SampledSpec {
            gain: Gain::Continuous,
            ..spec(20.0, 1)
        },
        10.0,
        None,
    );
    let v = judge(&bad, &s.pitch);
    assert!(v != Verdict::Recovered, "{v:?}");
}

fn noisy(seed: u64, estimator: bool) -> SampledSpec {
    SampledSpec {
        sensor_noise: [
            "theta_b1",
            "theta_b2",
            "theta_b1_dot",
            "theta_b2_dot",
            "r0_dot",
            "alpha_dot",
        ]
        .iter()
        .map(|n| (n.to_string(), 1e-3))
        .collect(),
        quantize: vec![("theta_b1".into(), 1e-3)],
        estimator,
        seed,
        ..spec(200.0, 1)
    }
}

#[test]
fn noise_is_seeded_and_the_estimator_balances() {
    let s = setup("flexible_twbr");
    for estimator in [false, true] {
        let a = s.run(noisy(7, estimator), 6.0, None);
        let b = s.run(noisy(7, estimator), 6.0, None);
        let c = s.run(noisy(8, estimator), 6.0, None);
        assert_eq!(a.traj.states, b.traj.states);
        assert_eq!(a.inputs, b.inputs);
        assert_ne!(a.traj.states, c.traj.states);
        let late = s.peak(&a, 5.0);
        eprintln!(
            "{:.4} {:.4} {:.4}",
            s.peak(&a, 2.0),
            s.peak(&a, 3.0),
            s.peak(&a, 4.0)
        );
        eprintln!("estimator {estimator}: peak |θ − θ*| over the last second {late:.4}");
        assert!(!matches!(judge(&a, &s.pitch), Verdict::Fell { .. }));
        assert!(late < 0.02, "{late}");
    }
}

#[test]
fn a_push_splits_the_sample_and_is_survived() {
    let s = setup("flexible_twbr");
    let push = Push {
        t: 1.005,
        impulse: 0.5,
        along: s.qr0.len() - 1,
    };
    let run = s.run(spec(100.0, 1), 4.0, Some(push));
    assert_eq!(run.push_time, Some(1005.0 * DT));
    assert_eq!(run.traj.t.len(), 4001);
    assert_eq!(judge(&run, &s.pitch), Verdict::Recovered);
}

#[test]
fn bad_specifications_are_refused() {
    let s = setup("flexible_twbr");
    let err = |sp: SampledSpec| s.sampled(sp).unwrap_err().to_string();
    assert!(err(spec(0.0, 0)).contains("positive"));
    assert!(err(spec(300.0, 0)).contains("whole number"));
    assert!(err(SampledSpec {
        estimator: true,
        ..spec(100.0, 0)
    })
    .contains("--sensor-noise"));
    assert!(err(SampledSpec {
        sensor_noise: vec![("x".into(), 0.1)],
        ..spec(100.0, 0)
    })
    .contains("not in the design state"));
    assert!(err(SampledSpec {
        quantize: vec![("theta_b2".into(), 0.1)],
        sensor_noise: vec![("theta_b1".into(), 0.1)],
        estimator: true,
        ..spec(100.0, 0)
    })
    .contains("not measured"));
}
