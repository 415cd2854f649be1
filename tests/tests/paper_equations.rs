//! The paper's appendix as printed (`twbr_audit::ClaimedModel`, `--source paper`): how its rows are used,
//! and what it does to the three simulations compared with the derivation.

use twbr_audit::ClaimedModel;
use twbr_model::DynModel;
use twbr_sim::integrate::dopri5::Tolerances;
use twbr_sim::run::{simulate, simulate_partial, Method, Outcome, Settings};
use twbr_sim::scenario::{Scenario, ScenarioKind};
use twbr_sim::system::ConstantTorque;
use twbr_sim::trajectory::Trajectory;

fn model() -> &'static dyn DynModel {
    twbr_model::model("flexible_twbr").expect("flexible_twbr is generated")
}

fn run(eq: &dyn DynModel, kind: ScenarioKind, t_end: f64) -> Outcome {
    let sc = Scenario::new(kind, model().info()).unwrap();
    let input = ConstantTorque(sc.torque.clone());
    let settings = Settings {
        method: Method::Dopri5(Tolerances {
            rtol: 1e-11,
            atol: 1e-11,
            ..Tolerances::default()
        }),
        dt: 1e-3,
        t_end,
    };
    let p = model().info().default_params();
    simulate_partial(eq, &p, &sc, &input, &settings, &mut |_, _| {}).unwrap()
}

fn max_difference(a: &Trajectory, b: &Trajectory) -> f64 {
    a.states
        .iter()
        .zip(&b.states)
        .flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn missing_se_row_is_zero_and_s_is_the_printed_one() {
    let paper = ClaimedModel::paper(model()).unwrap();
    assert!(paper.claims_s(), "the paper's claims give S (20)");
    let p = model().info().default_params();
    let q = [0.3, -0.2, 0.7, 0.4, -0.5, 1.0, 2.0];
    let qr = [0.5, -0.4, 0.3, 0.2];
    let t = paper.terms(&q, &qr, &p).unwrap();
    let claims = twbr_audit::paper::claims();
    let printed = claims.evaluate(&q, &qr, &p).unwrap();
    assert_eq!(t.se.nrows(), 4);
    assert_eq!(printed.se.len(), 3, "(30) prints three rows");
    for (i, row) in printed.se.iter().enumerate() {
        let row = row.as_ref().unwrap();
        assert_eq!([t.se[(i, 0)], t.se[(i, 1)]], [row[0], row[1]], "SE row {i}");
    }
    for i in printed.se.len()..4 {
        assert_eq!(
            [t.se[(i, 0)], t.se[(i, 1)]],
            [0.0, 0.0],
            "SE row {i} is not printed"
        );
    }
    let s = claims.s_matrix(&q, &p).unwrap().unwrap();
    for (i, row) in s.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            assert_eq!(t.st[(j, i)], *v);
        }
    }
    for i in 0..4 {
        for j in 0..4 {
            assert_eq!(Some(t.m[(i, j)]), printed.m[i][j]);
        }
        assert_eq!(Some(t.f[i]), printed.f[i]);
    }
}

#[test]
fn a_claims_file_without_s_moves_with_the_derived_velocity_map() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../docs/claims/rigid_twbr.toml"
    );
    let claims = std::sync::Arc::new(twbr_audit::claims::Claims::load(path, None).unwrap());
    let rigid = claims.model;
    let eq = ClaimedModel::new(claims, "claims").unwrap();
    assert!(!eq.claims_s());
    assert_eq!(eq.label(), "claims");
    let p = rigid.info().default_params();
    let (q, qr) = ([0.1, 0.2, 0.3, 0.4, 0.5, 0.6], [0.7, -0.8, 0.9]);
    let t = eq.terms(&q, &qr, &p).unwrap();
    assert_eq!(t.st, rigid.velocity_map(&q, &p).unwrap());
    // se3 is not claimed: 0; m13 is claimed (with its planted factor 2).
    assert_eq!([t.se[(2, 0)], t.se[(2, 1)]], [0.0, 0.0]);
    let m13 = p[0] * p[2] * 0.4f64.cos(); // M_b·H_b·cos θ, as claimed
    assert!((t.m[(0, 2)] - m13).abs() < 1e-12);
}

#[test]
fn simulating_claims_needs_every_entry_of_m_and_f() {
    let text = "model = \"rigid_twbr\"\ntitle = \"t\"\n[entries]\nm11 = \"m_b\"\n";
    let claims = twbr_audit::claims::Claims::parse("few.toml", text, None).unwrap();
    let e = ClaimedModel::new(std::sync::Arc::new(claims), "claims")
        .err()
        .unwrap();
    assert!(e.starts_with("few.toml: m12 is not claimed"), "{e}");
}

#[test]
fn the_energy_column_is_the_derived_energy_for_both_sources() {
    let d = run(model(), ScenarioKind::Fall, 0.5).traj;
    let p = run(
        &ClaimedModel::paper(model()).unwrap(),
        ScenarioKind::Fall,
        0.5,
    )
    .traj;
    let q: Vec<f64> = p.states[100][..7].to_vec();
    let qr: Vec<f64> = p.states[100][7..].to_vec();
    let e = model()
        .energy(&q, &qr, &model().info().default_params())
        .unwrap();
    assert_eq!(p.energy[100], e.total());
    assert_eq!(d.energy[0], p.energy[0]);
}

#[test]
fn with_the_chassis_held_the_appendix_gives_the_derived_motion() {
    // Only m44 and f4 act when r0, α and θb1 are locked; they are printed right.
    let d = run(model(), ScenarioKind::Flexibility, 5.0);
    let p = run(
        &ClaimedModel::paper(model()).unwrap(),
        ScenarioKind::Flexibility,
        5.0,
    );
    assert!(d.fault.is_none() && p.fault.is_none());
    let diff = max_difference(&d.traj, &p.traj);
    assert!(diff < 1e-8, "paper and derived differ by {diff:e}");
}

#[test]
fn in_the_free_fall_the_appendix_departs_from_the_derivation() {
    let d = run(model(), ScenarioKind::Fall, 10.0);
    let p = run(
        &ClaimedModel::paper(model()).unwrap(),
        ScenarioKind::Fall,
        10.0,
    );
    assert!(d.fault.is_none());
    // α stays exactly 0 with the appendix too (f2 carries a factor α̇).
    let alpha = p.traj.column("alpha").unwrap();
    assert!(alpha.iter().all(|a| *a == 0.0));
    let n = d.traj.t.len().min(p.traj.t.len());
    let th = |t: &Trajectory| t.column("theta_b1").unwrap()[..n].to_vec();
    let gap = th(&d.traj)
        .iter()
        .zip(th(&p.traj))
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(gap > 0.1, "θb1 of paper and derived differ by only {gap}");
}

#[test]
fn under_yaw_torques_the_appendix_blows_up_and_partial_keeps_the_rows() {
    // The appendix's yaw run leaves the derived one and diverges in finite
    // time (see docs/simulation): `simulate` reports it as an error, while
    // `simulate_partial` keeps the rows before the fault.
    let paper = ClaimedModel::paper(model()).unwrap();
    let outcome = run(&paper, ScenarioKind::Yaw, 10.0);
    let fault = outcome
        .fault
        .as_ref()
        .expect("the appendix's yaw run stops");
    {
        let t = outcome.traj.stopped_at.unwrap();
        assert!(outcome.traj.t.len() > 100, "stopped at once");
        assert!(fault.to_string().contains("paper equations"), "{fault}");
        assert!(*outcome.traj.t.last().unwrap() <= t);
        let sc = Scenario::new(ScenarioKind::Yaw, model().info()).unwrap();
        let input = ConstantTorque(sc.torque.clone());
        let settings = Settings {
            method: Method::Rk4,
            dt: 1e-3,
            t_end: 10.0,
        };
        let p = model().info().default_params();
        let strict = simulate(&paper, &p, &sc, &input, &settings, &mut |_, _| {});
        assert!(strict.is_err());
    }
}
