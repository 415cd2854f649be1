//! Simulation of the generated two-wheeled-robot models, and the paper's three
//! simulations (Section 4, Figs. 3–5).
//!
//! The state is X = [q, q̇r] — all NQ coordinates (12) and the NK independent
//! quasi-velocities (22) — moved by
//!
//! ```text
//! q̇  = Sᵀ(q) · q̇r                               (21)
//! m(q) · q̈r = f(q, q̇r) + SE(q) · u(t, X)        (24)–(25)
//! ```
//!
//! Layers, bottom up:
//!
//! - [`integrate`]: RK4 and Dormand–Prince 5(4) for any [`integrate::OdeSystem`],
//!   with output on an exact grid t_k = k·dt and faults that carry (t, state);
//! - [`system`]: the robot as an ODE system on any `&dyn twbr_model::DynModel` (a
//!   generated model, or printed equations from a claims file — the simulator does not
//!   know which), with pluggable torques ([`system::Input`]) and locked quasi-velocities;
//! - [`scenario`]: the paper's three simulations with their defaults, and the
//!   free run of any model ([`scenario::Scenario::free`]);
//! - [`run`]: [`run::simulate`] records a [`trajectory::Trajectory`] with its energy;
//! - [`csv`], [`plot`], [`output`], [`progress`]: what the `twbr simulate`
//!   command writes and shows.
//!
//! ```no_run
//! use twbr_sim::run::{simulate, Method, Settings};
//! use twbr_sim::scenario::{Scenario, ScenarioKind};
//! use twbr_sim::system::ConstantTorque;
//!
//! let model = twbr_model::model("flexible_twbr").unwrap();
//! let params = model.info().default_params();
//! let sc = Scenario::new(ScenarioKind::Fall, model.info()).unwrap();
//! let input = ConstantTorque(sc.torque.clone());
//! let settings = Settings { method: Method::Rk4, dt: sc.dt, t_end: sc.t_end };
//! let traj = simulate(model, &params, &sc, &input, &settings, &mut |_, _| {}).unwrap();
//! println!("{}", twbr_sim::csv::render(&traj));
//! ```

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod contact;
pub mod csv;
mod error;
pub mod integrate;
pub mod output;
pub mod plot;
pub mod progress;
pub mod run;
pub mod scenario;
pub mod schedule;
pub mod system;
pub mod trajectory;

pub use error::SimError;

use std::path::{Path, PathBuf};

/// The CSV file name of trajectory `index` of a run of `scenario`: the first
/// `<scenario>.csv`, any further one `<scenario>-<equations>.csv` (so
/// `--compare` gives `fall.csv` and `fall-paper.csv`); a free run is named
/// after its model (`rigid_twbr.csv`).
pub fn csv_name(
    scenario: &scenario::Scenario,
    index: usize,
    traj: &trajectory::Trajectory,
) -> String {
    if index == 0 {
        format!("{}.csv", scenario.name())
    } else {
        format!("{}-{}.csv", scenario.name(), traj.equations)
    }
}

/// The files a run writes for `scenario` into `dir`: one figure with all the
/// trajectories, `<scenario>.svg` and `<scenario>.png` (`<model>.…` for a free
/// run; what it shows: [`scenario::Scenario::plot`] of the first trajectory), and a CSV (see
/// [`csv_name`]) for each trajectory that ran to the end — one that stopped at
/// a fault is drawn up to the fault but gets no CSV. Rendered in memory;
/// write them with [`output::write_files`] (the CSVs come last).
pub fn render_outputs(
    dir: &Path,
    scenario: &scenario::Scenario,
    trajs: &[&trajectory::Trajectory],
) -> Result<Vec<(PathBuf, Vec<u8>)>, SimError> {
    let name = scenario.name();
    let first = trajs
        .first()
        .ok_or_else(|| SimError::Plot("no trajectory to draw".into()))?;
    let spec = scenario.plot(first);
    let mut files = vec![
        (
            dir.join(format!("{name}.svg")),
            plot::render_svg(&spec, trajs)?.into_bytes(),
        ),
        (
            dir.join(format!("{name}.png")),
            plot::render_png(&spec, trajs)?,
        ),
    ];
    for (i, traj) in trajs.iter().enumerate() {
        if traj.stopped_at.is_none() {
            files.push((
                dir.join(csv_name(scenario, i, traj)),
                csv::render(traj).into_bytes(),
            ));
        }
    }
    Ok(files)
}
