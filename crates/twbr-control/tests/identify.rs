//! Parameter identification on synthetic data (the protocol of docs/identification.md):
//! Hominid 1 (`flexible_twbr`) with "true" k, c, j_b1yy, j_b2yy tens of percent off the
//! defaults, balanced by a discrete LQR designed at the defaults (zero-order hold at the
//! sample rate) plus a chirp torque on both wheels, integrated by a fine fixed-step RK4
//! (eight steps per sample, not the identifier's integrator); Gaussian noise on every
//! recorded channel; identified from the defaults.

use twbr_control::identify::protocol::{self, Protocol};
use twbr_control::identify::{identify, Identification, Recording, Settings};
use twbr_model::DynModel;

/// The protocol at `rate` Hz, noise σ, `seconds` long.
pub fn record(
    model: &dyn DynModel,
    rate: f64,
    sigma: f64,
    seconds: f64,
    seed: u64,
) -> (Recording, Vec<f64>) {
    let spec = Protocol {
        truth: [("k", 1.3), ("c", 0.7), ("j_b1yy", 1.25), ("j_b2yy", 0.8)]
            .iter()
            .map(|(n, f)| (n.to_string(), *f))
            .collect(),
        rate,
        sigma,
        seconds,
        chirp_amplitude: 0.4,
        chirp_hz: (0.2, 4.0),
        initial: vec![("theta_b1".into(), 0.02)],
        substeps: 8,
        seed,
    };
    protocol::record(model, &spec).unwrap()
}

fn names(model: &dyn DynModel, list: &[&str]) -> Vec<usize> {
    list.iter()
        .map(|n| model.info().param_index(n).unwrap())
        .collect()
}

/// The error table of docs/identification.md: truth, estimate, std error, for noise σ
/// and sample rate; asserts each estimate within 4 σ and a few percent of the truth.
fn check(model: &dyn DynModel, rate: f64, sigma: f64, seconds: f64, seed: u64) -> Identification {
    let (rec, truth) = record(model, rate, sigma, seconds, seed);
    let est = names(model, &["k", "c", "j_b1yy", "j_b2yy", "j_b1zz"]);
    let defaults = model.info().default_params();
    let r = identify(
        model,
        &defaults,
        &est,
        std::slice::from_ref(&rec),
        &Settings::default(),
    )
    .unwrap();
    for e in &r.estimates {
        let name = model.info().parameters[e.index].name;
        let t = truth[e.index];
        let err = e.value - t;
        println!(
            "| {rate:.0} Hz | {sigma:.0e} | {name} | {t:.6} | {:.6} | {:+.2} % | {:.2e} | {:.2} |",
            e.value,
            100.0 * err / t,
            e.std_error,
            err.abs() / e.std_error
        );
        assert!(
            err.abs() < 4.0 * e.std_error,
            "{name}: error {err:.3e} vs σ {:.3e}",
            e.std_error
        );
        assert!(
            err.abs() < 0.05 * t.abs(),
            "{name}: {:.2} % off",
            100.0 * err / t
        );
    }
    let unid: Vec<&str> = r
        .unidentifiable
        .iter()
        .map(|&i| model.info().parameters[i].name)
        .collect();
    println!("{rate:.0} Hz, σ {sigma:.0e}: unidentifiable {unid:?}, residual RMS {:.3e}, {} windows, {} iterations", r.residual_rms, r.windows, r.iterations);
    assert_eq!(
        unid,
        ["j_b1zz"],
        "straight-line driving cannot determine the yaw inertia"
    );
    r
}

#[test]
fn recovers_k_c_and_the_pitch_inertias_and_names_the_yaw_inertia() {
    let model = twbr_model::model("flexible_twbr").unwrap();
    let r = check(model, 200.0, 1e-4, 6.0, 1);
    assert_eq!(r.estimates.len(), 4);
}

/// The table of docs/identification.md (two noise levels, two rates):
/// `cargo test -p twbr-control --release --test identify -- --ignored --nocapture`.
#[test]
#[ignore = "the full table takes about a minute in release"]
fn error_table() {
    let model = twbr_model::model("flexible_twbr").unwrap();
    for (rate, sigma, seed) in [
        (100.0, 1e-4, 2),
        (100.0, 1e-3, 3),
        (500.0, 1e-4, 4),
        (500.0, 1e-3, 5),
    ] {
        check(model, rate, sigma, 10.0, seed);
    }
}

/// A fit stopped before it converges is a numerical failure naming the reason (the CLI's
/// exit code 1), not a result.
#[test]
fn a_fit_that_does_not_converge_is_refused() {
    let model = twbr_model::model("flexible_twbr").unwrap();
    let (rec, _) = record(model, 100.0, 1e-4, 1.0, 3);
    let settings = Settings {
        max_iterations: 1,
        ..Settings::default()
    };
    let est = names(model, &["k", "c"]);
    let e = identify(
        model,
        &model.info().default_params(),
        &est,
        std::slice::from_ref(&rec),
        &settings,
    )
    .unwrap_err();
    assert!(!e.is_user_error(), "{e}");
    assert!(e.to_string().contains("did not converge"), "{e}");
}

/// A noise-free record in which y, α and α̇ stay at 0 to rounding (both wheels get the
/// same torque, to the last bits of the gain): those channels' σ fall to their floor, twenty orders of magnitude below the
/// others' weights, and the fit must still converge, to the truth. (With a ridge relative
/// to the largest diagonal entry it crept at 15 % per iteration and gave up.)
#[test]
fn a_noise_free_record_with_channels_at_zero_converges() {
    let model = twbr_model::model("flexible_twbr").unwrap();
    let spec = Protocol {
        truth: vec![("k".into(), 1.3), ("c".into(), 0.7)],
        rate: 100.0,
        sigma: 0.0,
        seconds: 2.0,
        chirp_amplitude: 0.4,
        chirp_hz: (0.2, 4.0),
        initial: vec![("theta_b1".into(), 0.02)],
        substeps: 8,
        seed: 6,
    };
    let (rec, truth) = protocol::record(model, &spec).unwrap();
    let zero: Vec<&str> = rec
        .channels
        .iter()
        .enumerate()
        .filter(|(c, _)| rec.y.iter().all(|y| y[*c].is_some_and(|v| v.abs() < 1e-12)))
        .map(|(_, ch)| {
            let info = model.info();
            let nq = info.coordinates.len();
            let i = ch.as_state().expect("the protocol measures states");
            if i < nq {
                info.coordinates[i].name
            } else {
                info.quasi_velocities[i - nq].name
            }
        })
        .collect();
    assert_eq!(
        zero,
        ["y", "alpha", "alpha_dot"],
        "the record this test is about"
    );
    let est = names(model, &["k", "c"]);
    let r = identify(
        model,
        &model.info().default_params(),
        &est,
        std::slice::from_ref(&rec),
        &Settings::default(),
    )
    .unwrap();
    for e in &r.estimates {
        let t = truth[e.index];
        let rel = (e.value - t).abs() / t;
        println!(
            "{}: {:.10} (truth {t:.10}, relative error {rel:.1e}), {} iterations",
            model.info().parameters[e.index].name,
            e.value,
            r.iterations
        );
        // What is left is the identifier's RK4 (two steps per sample) against the
        // plant's (eight): far below any noise-limited estimate.
        assert!(rel < 1e-4, "{rel:e}");
    }
}

/// Records a library caller builds by hand: no record, rows of the wrong width, a channel
/// never measured, a state index past the model's, a non-finite value — each an
/// `Invalid` error (a user's mistake), never a panic.
#[test]
fn malformed_records_are_refused_without_a_panic() {
    use twbr_control::identify::Channel;
    let model = twbr_model::model("flexible_twbr").unwrap();
    let (good, _) = record(model, 100.0, 1e-4, 1.0, 3);
    let est = names(model, &["k"]);
    let p = model.info().default_params();
    let run = |recs: &[Recording]| identify(model, &p, &est, recs, &Settings::default());
    let mut cases: Vec<(&str, Vec<Recording>)> = vec![("no record", vec![])];
    let mut r = good.clone();
    r.y[3].pop();
    cases.push(("a short row", vec![r]));
    let mut r = good.clone();
    r.u.pop();
    cases.push(("fewer input rows", vec![r]));
    let mut r = good.clone();
    for y in &mut r.y {
        y[2] = None;
    }
    cases.push(("a channel never measured", vec![r]));
    let mut r = good.clone();
    r.channels[0] = Channel::state(99);
    cases.push(("a state past the model's", vec![r]));
    let mut r = good.clone();
    r.u[5][0] = f64::NAN;
    cases.push(("a non-finite torque", vec![good.clone(), r]));
    for (what, recs) in cases {
        let e = run(&recs).unwrap_err();
        assert!(e.is_user_error(), "{what}: {e}");
    }
}
